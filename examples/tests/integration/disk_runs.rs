//! `rolling-disk` runs end to end, in their smallest form (relative
//! tolerance 1e-4, one to three steps; a few seconds each): nothing a run
//! computed is lost to an interruption, a resumed run gives the branch of
//! an uninterrupted one bit for bit, an early stop is reported in the
//! summary and the exit status, and a rerun replaces the previous run's
//! outputs as a whole.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use crate::common::*;

fn disk(steps: usize, extra: &[&str]) -> Vec<String> {
    let mut args = quick_disk(steps);
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

/// The manifest lists exactly the files in the directory (besides itself).
fn manifest_matches_directory(out: &Path) {
    let m = json(&out.join("manifest.json"));
    let listed: BTreeSet<String> = m["files"]
        .as_array()
        .unwrap_or_else(|| panic!("no files in the manifest: {m}"))
        .iter()
        .filter_map(|f| f.as_str().map(str::to_string))
        .collect();
    let present: BTreeSet<String> = listing(out)
        .into_iter()
        .filter(|n| n != "manifest.json")
        .collect();
    assert_eq!(listed, present, "manifest against the directory");
}

#[test]
fn a_resumed_run_gives_the_uninterrupted_branch_and_a_kill_loses_nothing() {
    let _heavy = heavy();
    let dir = scratch("disk-resume");
    let steps = 3;

    // The reference: three steps uninterrupted, checkpointing.
    let (a_out, a_ck) = (dir.join("a"), dir.join("a.ckpt"));
    let a = run(
        DISK,
        &disk(steps, &["--out", &s(&a_out), "--checkpoint", &s(&a_ck)]),
    );
    assert_eq!(a.code, Some(0), "{}", a.describe());
    let summary = json(&a_out.join("summary.json"));
    assert!(summary["failure"].is_null(), "{summary}");
    assert_eq!(summary["stop"], "completed 3 steps");
    assert_eq!(checkpoint_points(&a_ck), Some(steps + 1));
    manifest_matches_directory(&a_out);

    // The same run killed (SIGKILL) once its checkpoint holds the first
    // step: the start solution is already in the output directory, listed
    // in a manifest that says the run did not finish.
    let (b_out, b_ck) = (dir.join("b"), dir.join("b.ckpt"));
    let mut child = Command::new(DISK)
        .args(disk(
            steps,
            &["--out", &s(&b_out), "--checkpoint", &s(&b_ck)],
        ))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| panic!("{e}"));
    let reached = wait_for(Duration::from_secs(120), || {
        checkpoint_points(&b_ck).is_some_and(|n| n >= 2)
    });
    let _ = child.kill();
    let status = child.wait().unwrap_or_else(|e| panic!("{e}"));
    assert!(reached, "no checkpoint with a first step");
    assert!(!status.success(), "the run ended before it was killed");
    let at_kill = checkpoint_points(&b_ck).unwrap_or(0);
    assert!(
        (2..=steps).contains(&at_kill),
        "killed with {at_kill} points in the checkpoint: nothing left to resume"
    );
    assert!(b_out.join("start_solution.json").is_file());
    let m = json(&b_out.join("manifest.json"));
    assert_eq!(m["finished"], false, "{m}");
    assert!(
        m["files"]
            .as_array()
            .is_some_and(|f| f.iter().any(|f| f == "start_solution.json")),
        "{m}"
    );

    // Resumed into the same directory: the same branch bit for bit (wall
    // times aside), the same start and end solutions byte for byte.
    let c = run(
        DISK,
        &disk(steps, &["--out", &s(&b_out), "--resume", &s(&b_ck)]),
    );
    assert_eq!(c.code, Some(0), "{}", c.describe());
    assert!(
        c.seconds < a.seconds,
        "the resume ran the start homotopy again? {:.1} s against {:.1} s",
        c.seconds,
        a.seconds
    );
    let (ba, bc) = (
        json(&a_out.join("branch.json")),
        json(&b_out.join("branch.json")),
    );
    assert_eq!(
        ba["points"].as_array().map(Vec::len),
        Some(steps + 1),
        "reference branch"
    );
    assert!(
        without_seconds(&ba) == without_seconds(&bc),
        "the resumed branch differs from the uninterrupted one"
    );
    for file in ["start_solution.json", "end_solution.json"] {
        let read = |d: &Path| std::fs::read(d.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(read(&a_out) == read(&b_out), "{file} differs");
    }
    let summary = json(&b_out.join("summary.json"));
    assert!(summary["failure"].is_null(), "{summary}");
    assert_eq!(summary["resumed_from"], s(&b_ck));
    assert_eq!(
        without_seconds(&summary["steps"]),
        without_seconds(&json(&a_out.join("summary.json"))["steps"])
    );
    manifest_matches_directory(&b_out);
    assert_eq!(json(&b_out.join("manifest.json"))["finished"], true);

    // A checkpoint is only resumed by a run with its flags.
    let other = run(
        DISK,
        &[
            "--rtol",
            "1e-5",
            "--steps",
            "3",
            "--out",
            &s(&dir.join("x")),
            "--resume",
            &s(&a_ck),
        ],
    );
    assert_eq!(other.code, Some(1), "{}", other.describe());
    assert!(
        other.stderr.contains("--rtol 1e-4 (this run: 1e-5)"),
        "{}",
        other.describe()
    );
    let ball = run(BALL, &["--out", &s(&dir.join("y")), "--resume", &s(&a_ck)]);
    assert_eq!(ball.code, Some(1), "{}", ball.describe());
    assert!(
        ball.stderr.contains("binary rolling-disk"),
        "{}",
        ball.describe()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_early_stop_writes_every_output_says_why_and_exits_3() {
    let _heavy = heavy();
    let dir = scratch("disk-early");
    let out = dir.join("out");
    let ck_dir = dir.join("ck");
    let ck = ck_dir.join("run.ckpt");
    // The checkpoint's directory disappears after the start point's
    // checkpoint: the next accepted point cannot be saved, and the
    // continuation stops there (StopReason::Checkpoint).
    let child = Command::new(DISK)
        .args(disk(3, &["--out", &s(&out), "--checkpoint", &s(&ck)]))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{e}"));
    let saved = wait_for(Duration::from_secs(120), || ck.is_file());
    let _ = std::fs::remove_dir_all(&ck_dir);
    let output = child.wait_with_output().unwrap_or_else(|e| panic!("{e}"));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(saved, "no checkpoint: {stderr}");
    assert_eq!(output.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("stopped early"), "{stderr}");
    let summary = json(&out.join("summary.json"));
    let failure = summary["failure"].as_str().unwrap_or_default();
    assert!(failure.contains("checkpoint"), "{summary}");
    assert_eq!(summary["stop"].as_str(), Some(failure));
    for file in [
        "branch.json",
        "steps.csv",
        "start_solution.json",
        "end_solution.json",
        "branch_mu.png",
        "end_gc_path.png",
    ] {
        assert!(out.join(file).is_file(), "{file} missing");
    }
    assert_eq!(json(&out.join("manifest.json"))["finished"], true);
    manifest_matches_directory(&out);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_rerun_replaces_the_previous_run_s_outputs_and_nothing_else() {
    let _heavy = heavy();
    let dir = scratch("disk-rerun");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(out.join("notes.txt"), "mine").unwrap_or_else(|e| panic!("{e}"));
    // Three steps pass α = 272, where the point the paper reports is
    // located and drawn (located0_*.png); one step does not.
    let first = run(DISK, &disk(3, &["--out", &s(&out)]));
    assert_eq!(first.code, Some(0), "{}", first.describe());
    assert!(
        out.join("located0_gc_path.png").is_file(),
        "{:?}",
        listing(&out)
    );
    assert_eq!(
        json(&out.join("summary.json"))["located"]
            .as_array()
            .map(Vec::len),
        Some(1)
    );
    let second = run(DISK, &disk(1, &["--out", &s(&out)]));
    assert_eq!(second.code, Some(0), "{}", second.describe());
    let names = listing(&out);
    assert!(
        !names.iter().any(|n| n.contains("located")),
        "the previous run's figures remain beside a summary without located points: {names:?}"
    );
    assert_eq!(
        json(&out.join("summary.json"))["located"]
            .as_array()
            .map(Vec::len),
        Some(0)
    );
    // The user's file is neither removed nor listed; everything else is
    // the new run's, and listed.
    assert!(names.contains(&"notes.txt".to_string()), "{names:?}");
    std::fs::remove_file(out.join("notes.txt")).unwrap_or_else(|e| panic!("{e}"));
    manifest_matches_directory(&out);
    let _ = std::fs::remove_dir_all(&dir);
}
