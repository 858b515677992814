//! The binaries' command line, checked before anything is computed: `--help`
//! prints usage to stdout and exits 0, bad flags and out-of-range values
//! are usage errors (exit 2), and an output directory or checkpoint that
//! cannot be written is refused at once with its path named (exit 1). Each
//! of these runs returns in well under a second; a start homotopy takes
//! seconds (the disk) to minutes (the ball), so a run that got as far as
//! computing shows in its time and its progress lines.

use crate::common::*;

/// Any run that computed would print the start homotopy's line and take
/// seconds.
fn computed_nothing(r: &Run) -> bool {
    r.seconds < 3.0 && !r.stderr.contains("start:")
}

#[test]
fn help_prints_usage_to_stdout_and_exits_0() {
    for bin in [DISK, BALL] {
        for flag in ["--help", "-h"] {
            let r = run(bin, &[flag]);
            assert_eq!(r.code, Some(0), "{bin} {flag}: {}", r.describe());
            assert!(r.stdout.contains("usage: rolling-"), "{}", r.describe());
            for documented in [
                "--checkpoint FILE",
                "--resume FILE",
                "1000",
                "1e-10",
                "exit status",
            ] {
                assert!(
                    r.stdout.contains(documented),
                    "{documented}: {}",
                    r.describe()
                );
            }
            assert!(r.stderr.is_empty(), "{}", r.describe());
        }
    }
}

#[test]
fn bad_flags_and_out_of_range_values_are_usage_errors() {
    let cases: [(&[&str], &str); 11] = [
        (&["--bogus"], "unknown flag --bogus"),
        (&["--steps", "100000000000"], "1 <= N <= 1000"),
        (&["--steps", "1001"], "1 <= N <= 1000"),
        (&["--steps", "0"], "1 <= N <= 1000"),
        (&["--steps", "-1"], "--steps"),
        (&["--rtol", "1e-20"], "1e-10 <= TOL <= 1e-2"),
        (&["--rtol", "1"], "1e-10 <= TOL <= 1e-2"),
        (&["--rtol", "nan"], "--rtol"),
        (&["--order", "5"], "--order 5"),
        (&["--scenario", "nope"], "unknown scenario nope"),
        (&["--out", "--quiet"], "--out needs a value"),
    ];
    for bin in [DISK, BALL] {
        for (args, message) in cases {
            let r = run(bin, args);
            assert_eq!(r.code, Some(2), "{bin} {args:?}: {}", r.describe());
            assert!(
                r.stderr.contains(message) && r.stderr.contains("usage:"),
                "{bin} {args:?}: {}",
                r.describe()
            );
            assert!(computed_nothing(&r), "{bin} {args:?}: {}", r.describe());
        }
    }
}

#[test]
fn an_unwritable_output_directory_is_refused_before_computing() {
    let dir = scratch("cli-unwritable");
    let plain = dir.join("plain-file");
    std::fs::write(&plain, "x").unwrap_or_else(|e| panic!("{e}"));
    let under_file = plain.join("out");
    let mut targets = vec![under_file.display().to_string()];
    if cfg!(target_os = "linux") {
        // /proc exists and takes no new files, even from root; nothing can
        // be created under it.
        targets.extend(["/proc".to_string(), "/proc/contbvp-out".to_string()]);
    }
    for bin in [DISK, BALL] {
        for out in &targets {
            let r = run(bin, &["--out", out.as_str(), "--quiet"]);
            assert_eq!(r.code, Some(1), "{bin} --out {out}: {}", r.describe());
            assert!(
                r.stderr.contains(&format!("output directory {out}")),
                "{bin} --out {out}: {}",
                r.describe()
            );
            assert!(computed_nothing(&r), "{bin} --out {out}: {}", r.describe());
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_unusable_checkpoint_is_refused_before_computing() {
    let dir = scratch("cli-checkpoint");
    let out = dir.join("out");
    let out_s = out.display().to_string();
    let clash = out.join("summary.json").display().to_string();
    let plain = dir.join("plain-file");
    std::fs::write(&plain, "x").unwrap_or_else(|e| panic!("{e}"));
    let under_file = plain.join("ck.json").display().to_string();
    let mut cases = vec![
        (
            vec!["--out", out_s.as_str(), "--checkpoint", under_file.as_str()],
            format!("checkpoint {under_file}"),
        ),
        (
            vec!["--out", out_s.as_str(), "--checkpoint", clash.as_str()],
            "is the name of an output".to_string(),
        ),
        (
            vec!["--out", out_s.as_str(), "--resume", "/nonexistent/ck.json"],
            "/nonexistent/ck.json.run.json".to_string(),
        ),
    ];
    if cfg!(target_os = "linux") {
        cases.push((
            vec!["--out", out_s.as_str(), "--checkpoint", "/proc/ck.json"],
            "checkpoint /proc/ck.json".to_string(),
        ));
    }
    for bin in [DISK, BALL] {
        for (args, message) in &cases {
            let r = run(bin, args);
            assert_eq!(r.code, Some(1), "{bin} {args:?}: {}", r.describe());
            assert!(
                r.stderr.contains(message),
                "{bin} {args:?}: {}",
                r.describe()
            );
            assert!(computed_nothing(&r), "{bin} {args:?}: {}", r.describe());
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
