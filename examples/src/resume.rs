//! Checkpointed continuation rounds. The continuation library writes its
//! checkpoint `FILE` after every accepted point; beside it the binaries
//! write `FILE.run.json`, a [`RoundRecord`]: the flags of the run, which
//! round the checkpoint belongs to and how that round ended. `--resume`
//! reads it to refuse a checkpoint of another scenario or other flags, and
//! to know that a round has ended (a checkpoint alone cannot tell a round
//! that stopped at its target event from one still under way).

use std::fs::{self, OpenOptions};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use continuation::write_atomically;
use serde::{Deserialize, Serialize};

use crate::cli::Args;
use crate::output::is_output_name;

/// Failures of checkpointing and resuming, each naming its file.
#[derive(Debug, thiserror::Error)]
pub enum ResumeError {
    /// A record could not be read or written.
    #[error("{path}: {message}")]
    Record {
        /// The record (or checkpoint) file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// The checkpoint belongs to a run with other flags.
    #[error("{path} was written by a run with other flags: {differences}; resume with the flags it was started with")]
    Mismatch {
        /// The record file.
        path: String,
        /// Which flags differ, and how.
        differences: String,
    },
    /// The checkpoint's location cannot be used.
    #[error("checkpoint {path}: {message}")]
    Location {
        /// The checkpoint file.
        path: String,
        /// Why.
        message: String,
    },
}

/// The flags that decide a run's branch: a checkpoint can only be resumed
/// with the same.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunFlags {
    /// The binary.
    pub binary: String,
    /// `--scenario`.
    pub scenario: String,
    /// `--start`.
    pub start: String,
    /// The relative tolerance in effect (`--rtol` or the scenario's).
    pub rtol: f64,
    /// `--order`.
    pub order: u32,
    /// `--steps`.
    pub steps: Option<usize>,
    /// Not `--no-continuity-checks`.
    pub continuity_checks: bool,
    /// `--branch-points`.
    #[serde(default)]
    pub branch_points: bool,
}

impl RunFlags {
    /// The flags of `args` for `binary` with the tolerance `rtol` in effect.
    pub fn of(binary: &str, args: &Args, rtol: f64) -> Self {
        Self {
            binary: binary.to_string(),
            scenario: args.scenario.clone(),
            start: args.start.clone(),
            rtol,
            order: args.scheme.order() as u32,
            steps: args.steps,
            continuity_checks: !args.unchecked,
            branch_points: args.branch_points,
        }
    }

    /// How `self` (the record's) differs from `now`, as flags.
    fn differences(&self, now: &RunFlags) -> Vec<String> {
        let mut d = Vec::new();
        let mut differ = |flag: &str, then: String, now: String| {
            if then != now {
                d.push(format!("{flag} {then} (this run: {now})"));
            }
        };
        differ("binary", self.binary.clone(), now.binary.clone());
        differ("--scenario", self.scenario.clone(), now.scenario.clone());
        differ("--start", self.start.clone(), now.start.clone());
        differ(
            "--rtol",
            format!("{:e}", self.rtol),
            format!("{:e}", now.rtol),
        );
        differ("--order", self.order.to_string(), now.order.to_string());
        let steps = |s: Option<usize>| s.map_or("(the paper's)".to_string(), |n| n.to_string());
        differ("--steps", steps(self.steps), steps(now.steps));
        let checks = |c: bool| if c { "on" } else { "off" }.to_string();
        differ(
            "continuity checks",
            checks(self.continuity_checks),
            checks(now.continuity_checks),
        );
        differ(
            "branch points",
            checks(self.branch_points),
            checks(now.branch_points),
        );
        d
    }
}

/// How a round ended, once it has.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ended {
    /// Why the continuation stopped ([`continuation::StopReason`]'s
    /// message).
    pub stop: String,
    /// That message again when the stop was early, else null.
    pub failure: Option<String>,
}

/// What the binaries write beside a checkpoint `FILE`, as `FILE.run.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoundRecord {
    /// Identifies the run: the rounds of one run share it.
    pub run: String,
    /// The run's flags.
    pub flags: RunFlags,
    /// The round (its scenario name in `summary.json`).
    pub round: String,
    /// Wall time of the start homotopy, s.
    pub start_seconds: f64,
    /// How the round ended; null while it runs.
    pub ended: Option<Ended>,
}

/// The record file of the checkpoint `checkpoint`: `<checkpoint>.run.json`.
pub fn record_path(checkpoint: &Path) -> PathBuf {
    let mut p = checkpoint.as_os_str().to_owned();
    p.push(".run.json");
    PathBuf::from(p)
}

/// The checkpoint of a scenario's earlier round `round` beside `file`, the
/// last round's: `ck.json` gives `ck-<round>.json`.
pub fn round_path(file: &Path, round: &str) -> PathBuf {
    let stem = file
        .file_stem()
        .map_or_else(|| "checkpoint".into(), |s| s.to_string_lossy().into_owned());
    let name = match file.extension() {
        Some(ext) => format!("{stem}-{round}.{}", ext.to_string_lossy()),
        None => format!("{stem}-{round}"),
    };
    file.with_file_name(name)
}

impl RoundRecord {
    /// Reads the record beside `checkpoint`.
    pub fn read(checkpoint: &Path) -> Result<Self, ResumeError> {
        let path = record_path(checkpoint);
        let bad = |message: String| ResumeError::Record {
            path: path.display().to_string(),
            message,
        };
        let text = fs::read_to_string(&path).map_err(|e| {
            bad(format!(
                "cannot be read ({e}): --resume needs the checkpoint and the record the binary writes beside it"
            ))
        })?;
        serde_json::from_str(&text).map_err(|e| bad(format!("is not a run record: {e}")))
    }

    /// Reads the record beside `checkpoint` if both exist, else `None`.
    pub fn read_if_present(checkpoint: &Path) -> Result<Option<Self>, ResumeError> {
        if checkpoint.exists() && record_path(checkpoint).exists() {
            Self::read(checkpoint).map(Some)
        } else {
            Ok(None)
        }
    }

    /// Writes the record beside `checkpoint`, atomically.
    pub fn write(&self, checkpoint: &Path) -> Result<(), ResumeError> {
        let path = record_path(checkpoint);
        let text = serde_json::to_string_pretty(self).map_err(|e| ResumeError::Record {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        write_atomically(&path, text.as_bytes()).map_err(|e| ResumeError::Record {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// Checks that the record (beside `checkpoint`) is of round `round`
    /// of a run with the flags `now`.
    pub fn check(&self, checkpoint: &Path, round: &str, now: &RunFlags) -> Result<(), ResumeError> {
        let path = record_path(checkpoint).display().to_string();
        let differences = self.flags.differences(now);
        if !differences.is_empty() {
            return Err(ResumeError::Mismatch {
                path,
                differences: differences.join(", "),
            });
        }
        if self.round != round {
            return Err(ResumeError::Record {
                path,
                message: format!("is of the round {:?}, not {round:?}", self.round),
            });
        }
        Ok(())
    }
}

/// A new run identifier: the process and the time.
pub fn new_run_id() -> String {
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    format!("{}-{nanos}", std::process::id())
}

/// Checks, before anything is computed, that the checkpoint `path` can be
/// written: its directory is created if missing and a probe file written
/// and removed there; the path must not be a directory, nor a file name
/// the binaries write into the output directory `out` (or a subdirectory
/// of it), which would overwrite each other.
pub fn check_checkpoint_location(path: &Path, out: &Path) -> Result<(), ResumeError> {
    let bad = |message: String| ResumeError::Location {
        path: path.display().to_string(),
        message,
    };
    let Some(name) = path.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return Err(bad("names no file".into()));
    };
    if path.is_dir() {
        return Err(bad("is a directory".into()));
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&dir).map_err(|e| {
        bad(format!(
            "its directory {} cannot be created: {e}",
            dir.display()
        ))
    })?;
    let probe = dir.join(format!(".contbvp-probe-{}", crate::resume::new_run_id()));
    let written = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .and_then(|mut f| f.write_all(b"probe"));
    let _ = fs::remove_file(&probe);
    written.map_err(|e| {
        bad(format!(
            "its directory {} is not writable: {e}",
            dir.display()
        ))
    })?;
    if is_output_name(&name) {
        // The output directory may not exist yet: then as written.
        let odir = fs::canonicalize(out).or_else(|_| std::path::absolute(out));
        let (Ok(cdir), Ok(odir)) = (fs::canonicalize(&dir), odir) else {
            return Ok(());
        };
        if cdir.starts_with(&odir) {
            return Err(bad(format!(
                "{name} is the name of an output in {}; choose another name",
                out.display()
            )));
        }
    }
    Ok(())
}

/// Reads the bytes of `from` and writes them atomically to `to` (a
/// checkpoint and its record carried over to the file a resumed run
/// checkpoints to).
pub fn copy_checkpoint(from: &Path, to: &Path) -> Result<(), ResumeError> {
    for (a, b) in [
        (from.to_path_buf(), to.to_path_buf()),
        (record_path(from), record_path(to)),
    ] {
        let bytes = fs::read(&a).map_err(|e| ResumeError::Record {
            path: a.display().to_string(),
            message: format!("cannot be read: {e}"),
        })?;
        write_atomically(&b, &bytes).map_err(|e| ResumeError::Record {
            path: b.display().to_string(),
            message: e.to_string(),
        })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_paths() {
        assert_eq!(
            record_path(Path::new("a/ck.json")),
            PathBuf::from("a/ck.json.run.json")
        );
        assert_eq!(
            round_path(Path::new("a/ck.json"), "heights"),
            PathBuf::from("a/ck-heights.json")
        );
        assert_eq!(
            round_path(Path::new("ck"), "heights"),
            PathBuf::from("ck-heights")
        );
    }

    #[test]
    fn differing_flags_are_listed() {
        let a = RunFlags {
            binary: "rolling-disk".into(),
            scenario: "tracking".into(),
            start: "rest".into(),
            rtol: 1e-4,
            order: 6,
            steps: Some(2),
            continuity_checks: true,
            branch_points: false,
        };
        let b = RunFlags {
            rtol: 1e-8,
            steps: None,
            ..a.clone()
        };
        assert!(a.differences(&a).is_empty());
        let d = a.differences(&b).join(", ");
        assert!(d.contains("--rtol 1e-4") && d.contains("--steps 2"), "{d}");
    }
}
