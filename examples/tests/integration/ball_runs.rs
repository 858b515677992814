//! `rolling-ball` checkpointed and resumed: the ball's start homotopy
//! takes minutes, so each test runs it once and takes the interrupted
//! runs' checkpoints as copies made part-way through the uninterrupted
//! one.
//!
//! Slow (tens of seconds each on two cores; CI runs them in a step of
//! their own): `cargo test --profile quick -p contbvp-examples --test
//! integration ball_runs:: -- --ignored`. Unlike the other tests of the
//! binary, they do not take [`HEAVY`]: each runs the binary in processes of
//! its own, which leave a core idle between their parallel passes, so two
//! side by side finish sooner than one after the other.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use crate::common::*;
use contbvp_examples::resume::record_path;

fn s(p: &Path) -> String {
    p.display().to_string()
}

/// Copies the checkpoint `from` and its record to `to`.
fn copy_checkpoint(from: &Path, to: &Path) {
    for (a, b) in [
        (from.to_path_buf(), to.to_path_buf()),
        (record_path(from), record_path(to)),
    ] {
        let bytes = std::fs::read(&a).unwrap_or_else(|e| panic!("{}: {e}", a.display()));
        std::fs::write(&b, bytes).unwrap_or_else(|e| panic!("{}: {e}", b.display()));
    }
}

fn args(flags: &[&str], more: &[String]) -> Vec<String> {
    flags
        .iter()
        .map(|f| f.to_string())
        .chain(more.iter().cloned())
        .collect()
}

/// The branch files `a/<name>` and `b/<name>` hold the same branch, wall
/// times aside.
fn same_branch(a: &Path, b: &Path, name: &str) {
    let (x, y) = (json(&a.join(name)), json(&b.join(name)));
    assert!(
        x["points"].as_array().is_some_and(|p| !p.is_empty()),
        "{name}: no points"
    );
    assert!(
        without_seconds(&x) == without_seconds(&y),
        "{name}: the resumed branch differs from the uninterrupted one"
    );
}

#[test]
#[ignore = "slow: runs the ball's start homotopy (minutes)"]
fn a_resumed_sigmoid_run_gives_the_uninterrupted_branch() {
    let dir = scratch("ball-resume");
    let (a_out, a_ck) = (dir.join("a"), dir.join("a.ckpt"));
    let (b_out, b_ck) = (dir.join("b"), dir.join("b.ckpt"));
    let flags = ["--rtol", "1e-4", "--steps", "2", "--quiet"];
    let mut args: Vec<String> = flags.iter().map(|f| f.to_string()).collect();
    args.extend(["--out".into(), s(&a_out), "--checkpoint".into(), s(&a_ck)]);
    let child = Command::new(BALL)
        .args(&args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{e}"));
    // The checkpoint after the first step, as a run killed then would have
    // left it.
    let reached = wait_for(Duration::from_secs(1800), || {
        checkpoint_points(&a_ck).is_some_and(|n| n >= 2)
    });
    assert!(reached, "no checkpoint with a first step");
    copy_checkpoint(&a_ck, &b_ck);
    assert_eq!(
        checkpoint_points(&b_ck),
        Some(2),
        "the copy is not of the first step"
    );
    assert!(json(&record_path(&b_ck))["ended"].is_null());
    let a = child.wait_with_output().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        a.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&a.stderr)
    );

    let mut args: Vec<String> = flags.iter().map(|f| f.to_string()).collect();
    args.extend(["--out".into(), s(&b_out), "--resume".into(), s(&b_ck)]);
    let b = run(BALL, &args);
    assert_eq!(b.code, Some(0), "{}", b.describe());
    let (ba, bb) = (
        json(&a_out.join("branch.json")),
        json(&b_out.join("branch.json")),
    );
    assert_eq!(ba["points"].as_array().map(Vec::len), Some(3));
    assert!(
        without_seconds(&ba) == without_seconds(&bb),
        "the resumed branch differs from the uninterrupted one"
    );
    for file in ["start_solution.json", "end_solution.json"] {
        let read = |d: &Path| std::fs::read(d.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(read(&a_out) == read(&b_out), "{file} differs");
    }
    assert!(json(&b_out.join("summary.json"))["failure"].is_null());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
#[ignore = "slow: runs the ball's start homotopy (minutes) and both ReLU⁴ rounds"]
fn a_resumed_relu_run_gives_the_uninterrupted_branches_from_either_round() {
    let dir = scratch("ball-relu-resume");
    let flags = [
        "--scenario",
        "relu",
        "--rtol",
        "1e-4",
        "--steps",
        "1",
        "--quiet",
    ];
    let (a_out, a_ck) = (dir.join("a"), dir.join("a.ckpt"));
    let heights = |ck: &Path| contbvp_examples::resume::round_path(ck, "heights");
    let child = Command::new(BALL)
        .args(args(
            &flags,
            &["--out".into(), s(&a_out), "--checkpoint".into(), s(&a_ck)],
        ))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{e}"));
    // b: interrupted after the first step of round 1.
    let (b_out, b_ck) = (dir.join("b"), dir.join("b.ckpt"));
    let reached = wait_for(Duration::from_secs(3600), || {
        checkpoint_points(&heights(&a_ck)).is_some_and(|n| n >= 2)
    });
    assert!(reached, "no checkpoint of round 1 with a first step");
    copy_checkpoint(&heights(&a_ck), &heights(&b_ck));
    // c: interrupted once round 2 has begun.
    let (c_out, c_ck) = (dir.join("c"), dir.join("c.ckpt"));
    let reached = wait_for(Duration::from_secs(3600), || {
        checkpoint_points(&a_ck).is_some_and(|n| n >= 1)
    });
    assert!(reached, "no checkpoint of round 2");
    copy_checkpoint(&heights(&a_ck), &heights(&c_ck));
    copy_checkpoint(&a_ck, &c_ck);
    let a = child.wait_with_output().unwrap_or_else(|e| panic!("{e}"));
    let code = a.status.code();
    assert!(
        matches!(code, Some(0) | Some(3)),
        "{code:?}: {}",
        String::from_utf8_lossy(&a.stderr)
    );
    // The two resumes are independent runs: side by side, they fill the
    // cores that one run leaves idle between its parallel passes.
    let resumed = std::thread::scope(|scope| {
        let resume = |out: &Path, ck: &Path| {
            let more = ["--out".into(), s(out), "--resume".into(), s(ck)];
            let flags = args(&flags, &more);
            scope.spawn(move || run(BALL, &flags))
        };
        [resume(&b_out, &b_ck), resume(&c_out, &c_ck)].map(|handle| {
            handle
                .join()
                .unwrap_or_else(|e| std::panic::resume_unwind(e))
        })
    });
    for (out, r) in [&b_out, &c_out].into_iter().zip(resumed) {
        assert_eq!(r.code, code, "{}", r.describe());
        same_branch(&a_out, out, "heights/branch.json");
        same_branch(&a_out, out, "branch.json");
        let (sa, so) = (
            json(&a_out.join("summary.json")),
            json(&out.join("summary.json")),
        );
        assert_eq!(sa["failure"], so["failure"]);
        assert_eq!(without_seconds(&sa["steps"]), without_seconds(&so["steps"]));
    }
    let _ = std::fs::remove_dir_all(&dir);
}
