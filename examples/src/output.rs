//! The output directory of a run. It is created and checked to be
//! writable before anything is computed; every file is listed in
//! `manifest.json` before it is written and written atomically (a reader
//! sees a file's old content or its new, never a part); and a new run into
//! the directory first removes the files that the previous run's manifest
//! lists, and nothing else, so that the directory holds one run's outputs,
//! never a mix of two. A run killed part-way leaves a manifest listing what
//! it wrote, with `"finished": false`.

use std::collections::BTreeSet;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write as _};
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};

use continuation::write_atomically;
use serde::{Deserialize, Serialize};

/// The manifest's file name.
pub const MANIFEST: &str = "manifest.json";

/// Distinguishes the temporary figure files of one process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Failures of the output directory, each naming the path.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The directory cannot be created, or is not a writable directory.
    #[error("output directory {path}: {message}")]
    Directory {
        /// The directory.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The previous run's manifest cannot be read or cannot be trusted.
    #[error("{path}: {message}; remove it (and the files it lists) or choose another --out")]
    Manifest {
        /// The manifest file.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// A file could not be written ([`write_atomically`]'s error names it).
    #[error(transparent)]
    Write(io::Error),
    /// A file system operation on `path` failed.
    #[error("{what} {path}: {source}")]
    Io {
        /// The operation.
        what: &'static str,
        /// Its path.
        path: String,
        /// The error.
        #[source]
        source: io::Error,
    },
    /// Data could not be encoded for `path`.
    #[error("encoding {path}: {message}")]
    Encode {
        /// The file.
        path: String,
        /// Why.
        message: String,
    },
}

fn io_error(what: &'static str, path: &Path) -> impl FnOnce(io::Error) -> OutputError {
    let path = path.display().to_string();
    move |source| OutputError::Io { what, path, source }
}

/// What `manifest.json` holds.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Manifest {
    /// The binary whose run wrote the files.
    pub written_by: String,
    /// Whether the run got to its end (false while it runs, and after a
    /// run that was killed or failed with an error).
    pub finished: bool,
    /// The subdirectories the run created, relative to the directory.
    pub dirs: BTreeSet<String>,
    /// The files the run wrote (or was about to write), relative to the
    /// directory, `/`-separated.
    pub files: BTreeSet<String>,
}

impl Manifest {
    /// Reads the manifest at `path`, if there is one.
    pub fn read(path: &Path) -> Result<Option<Self>, OutputError> {
        let text = match fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(None),
            Err(e) => {
                return Err(OutputError::Manifest {
                    path: path.display().to_string(),
                    message: format!("cannot be read: {e}"),
                })
            }
        };
        let m: Manifest = serde_json::from_str(&text).map_err(|e| OutputError::Manifest {
            path: path.display().to_string(),
            message: format!("is not a manifest of these binaries: {e}"),
        })?;
        for entry in m.files.iter().chain(&m.dirs) {
            if !is_inside(entry) {
                return Err(OutputError::Manifest {
                    path: path.display().to_string(),
                    message: format!("lists {entry:?}, which is not a path inside the directory"),
                });
            }
        }
        Ok(Some(m))
    }
}

/// Whether `rel` is a relative path of plain names (no root, `.` or `..`).
fn is_inside(rel: &str) -> bool {
    !rel.is_empty()
        && Path::new(rel)
            .components()
            .all(|c| matches!(c, Component::Normal(_)))
}

/// Whether `name` is a file name the binaries write into an output
/// directory (a checkpoint must not be one of them).
pub fn is_output_name(name: &str) -> bool {
    name == MANIFEST
        || name.ends_with(".png")
        || name.ends_with("_solution.json")
        || ["summary.json", "steps.csv", "branch.json"].contains(&name)
}

/// A directory of a run's outputs (the root, or a subdirectory of it),
/// sharing the root's manifest.
#[derive(Clone, Debug)]
pub struct OutDir {
    root: PathBuf,
    /// This directory, relative to the root (empty for the root).
    rel: PathBuf,
    manifest: Arc<Mutex<Manifest>>,
}

impl OutDir {
    /// Creates `root` if needed, checks that it is a writable directory
    /// (writing and removing a probe file), removes the files the previous
    /// run's manifest lists (and the temporary files of their atomic
    /// writes), and starts a new manifest for `binary`. Nothing else in the
    /// directory is touched.
    pub fn prepare(root: &Path, binary: &str) -> Result<Self, OutputError> {
        let dir_error = |message: String| OutputError::Directory {
            path: root.display().to_string(),
            message,
        };
        fs::create_dir_all(root).map_err(|e| dir_error(format!("cannot be created: {e}")))?;
        match fs::metadata(root) {
            Ok(m) if m.is_dir() => {}
            Ok(_) => return Err(dir_error("is not a directory".into())),
            Err(e) => return Err(dir_error(format!("cannot be read: {e}"))),
        }
        let probe = root.join(format!(".contbvp-probe-{}", crate::resume::new_run_id()));
        let written = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&probe)
            .and_then(|mut f| f.write_all(b"probe"));
        let removed = fs::remove_file(&probe);
        written.map_err(|e| dir_error(format!("is not writable: {e}")))?;
        removed.map_err(|e| dir_error(format!("a probe file could not be removed: {e}")))?;

        let manifest_path = root.join(MANIFEST);
        match Manifest::read(&manifest_path)? {
            Some(old) => remove_listed(root, &old)?,
            None => {
                let others = fs::read_dir(root).map_or(0, |d| d.count());
                if others > 0 {
                    crate::note(&format!(
                        "{binary}: {} has {others} entries and no {MANIFEST}: they are left as they are",
                        root.display()
                    ));
                }
            }
        }
        let out = Self {
            root: root.to_path_buf(),
            rel: PathBuf::new(),
            manifest: Arc::new(Mutex::new(Manifest {
                written_by: binary.to_string(),
                ..Manifest::default()
            })),
        };
        out.save_manifest()?;
        Ok(out)
    }

    /// This directory.
    pub fn dir(&self) -> PathBuf {
        self.root.join(&self.rel)
    }

    /// The path of the file `name` in this directory.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir().join(name)
    }

    fn relative(&self, name: &str) -> String {
        let mut parts: Vec<String> = self
            .rel
            .components()
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect();
        parts.push(name.to_string());
        parts.join("/")
    }

    fn save_manifest(&self) -> Result<(), OutputError> {
        let path = self.root.join(MANIFEST);
        let text = {
            let m = self.manifest.lock().unwrap_or_else(PoisonError::into_inner);
            serde_json::to_string_pretty(&*m).map_err(|e| OutputError::Encode {
                path: path.display().to_string(),
                message: e.to_string(),
            })?
        };
        write_atomically(&path, text.as_bytes()).map_err(OutputError::Write)
    }

    /// Lists `name` (in this directory) in the manifest, saving it if the
    /// name is new.
    fn record(&self, name: &str, dir: bool) -> Result<(), OutputError> {
        let rel = self.relative(name);
        let new = {
            let mut m = self.manifest.lock().unwrap_or_else(PoisonError::into_inner);
            if dir {
                m.dirs.insert(rel)
            } else {
                m.files.insert(rel)
            }
        };
        if new {
            self.save_manifest()?;
        }
        Ok(())
    }

    /// The subdirectory `name`, created and listed.
    pub fn sub(&self, name: &str) -> Result<OutDir, OutputError> {
        self.record(name, true)?;
        let path = self.path(name);
        fs::create_dir_all(&path).map_err(io_error("creating", &path))?;
        Ok(Self {
            root: self.root.clone(),
            rel: self.rel.join(name),
            manifest: Arc::clone(&self.manifest),
        })
    }

    /// Writes `bytes` to the file `name`, atomically.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<(), OutputError> {
        self.record(name, false)?;
        write_atomically(&self.path(name), bytes).map_err(OutputError::Write)
    }

    /// Lists the file `name` and has `write` write it at its path (a
    /// writer that is atomic itself, such as
    /// [`continuation::Branch::write_json`]).
    pub fn write_with(
        &self,
        name: &str,
        write: impl FnOnce(&Path) -> io::Result<()>,
    ) -> Result<(), OutputError> {
        self.record(name, false)?;
        write(&self.path(name)).map_err(OutputError::Write)
    }

    /// Lists the figure `name` (a `.png`), has `draw` draw it to a
    /// temporary file in the same directory, then syncs that file and
    /// renames it over `name`. On failure the temporary file is removed.
    pub fn draw<E: From<OutputError>>(
        &self,
        name: &str,
        draw: impl FnOnce(&Path) -> Result<(), E>,
    ) -> Result<(), E> {
        self.record(name, false)?;
        let path = self.path(name);
        // The backend picks the format from the extension: keep `.png`.
        let tmp = self.path(&format!(
            ".{name}.{}.{}.tmp.png",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let committed = draw(&tmp).and_then(|()| {
            File::open(&tmp)
                .and_then(|f| f.sync_all())
                .map_err(io_error("syncing", &tmp))?;
            fs::rename(&tmp, &path).map_err(io_error("renaming into place", &path))?;
            Ok(())
        });
        if committed.is_err() {
            let _ = fs::remove_file(&tmp);
        }
        committed?;
        if let Ok(d) = File::open(self.dir()) {
            let _ = d.sync_all();
        }
        Ok(())
    }

    /// Marks the run as finished in the manifest.
    pub fn finish(&self) -> Result<(), OutputError> {
        self.manifest
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .finished = true;
        self.save_manifest()
    }

    /// A copy of the manifest as it stands.
    pub fn manifest(&self) -> Manifest {
        self.manifest
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }
}

/// Removes the regular files `old` lists under `root` (a listed path that
/// is now something else, a directory or a link, is left alone), the
/// temporary files of their atomic writes, then the listed directories
/// that are left empty.
fn remove_listed(root: &Path, old: &Manifest) -> Result<(), OutputError> {
    for rel in &old.files {
        let path = root.join(rel);
        match fs::symlink_metadata(&path) {
            Ok(m) if m.file_type().is_file() => {
                fs::remove_file(&path).map_err(io_error("removing the previous run's", &path))?;
            }
            _ => {}
        }
        remove_temporaries(&path);
    }
    let mut dirs: Vec<&String> = old.dirs.iter().collect();
    // Deepest first, so that a parent is empty once its children are gone.
    dirs.sort_by_key(|d| std::cmp::Reverse(d.matches('/').count()));
    for rel in dirs {
        let _ = fs::remove_dir(root.join(rel));
    }
    Ok(())
}

/// Removes the temporary files an interrupted atomic write of `path` may
/// have left beside it: `.<name>.<pid>.….tmp` ([`write_atomically`]) and
/// `.<name>.<pid>.<n>.tmp.png` ([`OutDir::draw`]).
fn remove_temporaries(path: &Path) {
    let (Some(dir), Some(name)) = (path.parent(), path.file_name()) else {
        return;
    };
    let prefix = format!(".{}.", name.to_string_lossy());
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let n = entry.file_name().to_string_lossy().into_owned();
        let ours = n.starts_with(&prefix) && (n.ends_with(".tmp") || n.ends_with(".tmp.png"));
        if ours && entry.file_type().is_ok_and(|t| t.is_file()) {
            let _ = fs::remove_file(entry.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("contbvp-output-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn a_rerun_removes_exactly_the_previous_run_s_files() {
        let root = scratch("rerun");
        let out = OutDir::prepare(&root, "t").unwrap_or_else(|e| panic!("{e}"));
        out.write("summary.json", b"{}")
            .unwrap_or_else(|e| panic!("{e}"));
        out.write("located0_gc_path.png", b"old")
            .unwrap_or_else(|e| panic!("{e}"));
        let sub = out.sub("heights").unwrap_or_else(|e| panic!("{e}"));
        sub.write("summary.json", b"{}")
            .unwrap_or_else(|e| panic!("{e}"));
        fs::write(root.join("notes.txt"), "mine").unwrap_or_else(|e| panic!("{e}"));
        fs::write(root.join(".located0_gc_path.png.1.2.tmp.png"), "x")
            .unwrap_or_else(|e| panic!("{e}"));
        out.finish().unwrap_or_else(|e| panic!("{e}"));

        let again = OutDir::prepare(&root, "t").unwrap_or_else(|e| panic!("{e}"));
        again
            .write("summary.json", b"{\"new\": 1}")
            .unwrap_or_else(|e| panic!("{e}"));
        let mut left: Vec<String> = fs::read_dir(&root)
            .unwrap_or_else(|e| panic!("{e}"))
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, ["manifest.json", "notes.txt", "summary.json"]);
        let m = Manifest::read(&root.join(MANIFEST))
            .unwrap_or_else(|e| panic!("{e}"))
            .unwrap_or_else(|| panic!("no manifest"));
        assert!(!m.finished);
        assert_eq!(m.files.iter().collect::<Vec<_>>(), ["summary.json"]);
        let _ = fs::remove_dir_all(&root);
    }

    #[test]
    fn a_manifest_pointing_outside_is_refused() {
        let root = scratch("outside");
        fs::create_dir_all(&root).unwrap_or_else(|e| panic!("{e}"));
        let m = Manifest {
            files: ["../escape.txt".to_string()].into(),
            ..Manifest::default()
        };
        fs::write(
            root.join(MANIFEST),
            serde_json::to_string(&m).unwrap_or_default(),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let e = OutDir::prepare(&root, "t").err().map(|e| e.to_string());
        assert!(e.as_deref().is_some_and(|e| e.contains("escape")), "{e:?}");
        let _ = fs::remove_dir_all(&root);
    }

    #[test]
    fn an_uncreatable_directory_is_named() {
        let root = scratch("file");
        fs::create_dir_all(&root).unwrap_or_else(|e| panic!("{e}"));
        let file = root.join("plain");
        fs::write(&file, "x").unwrap_or_else(|e| panic!("{e}"));
        let target = file.join("out");
        let e = OutDir::prepare(&target, "t").err().map(|e| e.to_string());
        let name = target.display().to_string();
        assert!(e.as_deref().is_some_and(|e| e.contains(&name)), "{e:?}");
        let _ = fs::remove_dir_all(&root);
    }
}
