//! What the binaries' tests share: running a binary, scratch directories,
//! reading JSON outputs, comparing branches without their wall times.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use serde_json::Value;

pub const DISK: &str = env!("CARGO_BIN_EXE_rolling-disk");
pub const BALL: &str = env!("CARGO_BIN_EXE_rolling-ball");

/// The smallest disk run: a loose tolerance (the start homotopy takes a few
/// seconds instead of tens) and the given number of steps.
pub fn quick_disk(steps: usize) -> Vec<String> {
    ["--rtol", "1e-4", "--steps", &steps.to_string(), "--quiet"]
        .iter()
        .map(|s| s.to_string())
        .collect()
}

/// Serializes the tests of a file that run the continuation: one heavy job
/// at a time on a small machine.
pub static HEAVY: Mutex<()> = Mutex::new(());

/// Takes [`HEAVY`], whether or not a test that held it panicked.
pub fn heavy() -> std::sync::MutexGuard<'static, ()> {
    HEAVY
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// A fresh scratch directory for the test `name`.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("contbvp-examples-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    dir
}

/// A finished run: its status code, stdout, stderr and wall time.
pub struct Run {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
    pub seconds: f64,
}

impl Run {
    pub fn describe(&self) -> String {
        format!(
            "exit {:?} after {:.1} s\n--- stdout\n{}\n--- stderr\n{}",
            self.code, self.seconds, self.stdout, self.stderr
        )
    }
}

/// Runs `binary` with `args` to its end.
pub fn run<S: AsRef<std::ffi::OsStr>>(binary: &str, args: &[S]) -> Run {
    let begin = Instant::now();
    let Output {
        status,
        stdout,
        stderr,
    } = Command::new(binary)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{binary}: {e}"));
    Run {
        code: status.code(),
        stdout: String::from_utf8_lossy(&stdout).into_owned(),
        stderr: String::from_utf8_lossy(&stderr).into_owned(),
        seconds: begin.elapsed().as_secs_f64(),
    }
}

/// Reads a JSON file.
pub fn json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `v` without its wall times: every member called `seconds`, at any depth
/// (a branch point's and its solution's statistics'), the only parts of a
/// branch that differ between two runs of the same computation.
pub fn without_seconds(v: &Value) -> Value {
    match v {
        Value::Object(m) => Value::Object(
            m.iter()
                .filter(|(k, _)| k.as_str() != "seconds")
                .map(|(k, v)| (k.clone(), without_seconds(v)))
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.iter().map(without_seconds).collect()),
        other => other.clone(),
    }
}

/// The number of regular points of the branch in a checkpoint file, or
/// `None` while it does not exist (or is being replaced).
pub fn checkpoint_points(path: &Path) -> Option<usize> {
    let text = std::fs::read_to_string(path).ok()?;
    let v: Value = serde_json::from_str(&text).ok()?;
    v["branch"]["points"].as_array().map(Vec::len)
}

/// Polls `ready` every 20 ms until it holds or `limit` passes.
pub fn wait_for(limit: Duration, mut ready: impl FnMut() -> bool) -> bool {
    let begin = Instant::now();
    while begin.elapsed() < limit {
        if ready() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    ready()
}

/// The names of the entries of `dir`, sorted.
pub fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}
