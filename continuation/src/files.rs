//! Atomic file writes: a reader of a path sees its old content or its new
//! content, never a part, and two writers of one path never share a
//! temporary file.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

/// Distinguishes the temporary files of one process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` atomically: into a uniquely named temporary
/// file in the same directory, flushed to disk, then renamed over `path`,
/// and the directory synced so that the rename survives a crash. On
/// failure the temporary file is removed and `path` is left as it was.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{} names no file", path.display()),
        )
    })?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(
        ".{}.{}.{nanos}.tmp",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let tmp = dir.join(tmp_name);
    let written = (|| {
        let mut file = OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if let Err(e) = written {
        let _ = fs::remove_file(&tmp);
        return Err(io::Error::new(
            e.kind(),
            format!("writing {}: {e}", path.display()),
        ));
    }
    // The rename is durable once the directory entry is; where a directory
    // cannot be opened for syncing (some platforms), the write still stands.
    if let Ok(d) = File::open(&dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("contbvp-files-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
        dir
    }

    #[test]
    fn concurrent_writers_of_one_path_all_succeed_and_leave_one_whole_file() {
        let dir = scratch("concurrent");
        let path = dir.join("shared.json");
        let results: Vec<io::Result<()>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..50)
                .map(|k| {
                    let path = &path;
                    s.spawn(move || write_atomically(path, format!("{k:0>1000}").as_bytes()))
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|_| panic!("writer panicked")))
                .collect()
        });
        assert!(results.iter().all(|r| r.is_ok()), "{results:?}");
        let text = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(text.len(), 1000);
        let k: usize = text.trim_start_matches('0').parse().unwrap_or(0);
        assert!(k < 50);
        let left: Vec<_> = fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{e}"))
            .filter_map(|e| e.ok())
            .collect();
        assert_eq!(left.len(), 1, "temporary files left behind");
    }

    #[test]
    fn a_failed_write_names_the_path_and_leaves_no_temporary_file() {
        let dir = scratch("failed");
        let path = dir.join("missing-dir").join("out.json");
        let e = write_atomically(&path, b"x").err();
        let message = e.map(|e| e.to_string()).unwrap_or_default();
        assert!(message.contains("out.json"), "{message}");
        // A directory in the way: the rename fails, and it is all undone.
        let blocked = dir.join("blocked.json");
        fs::create_dir(&blocked).unwrap_or_else(|e| panic!("{e}"));
        assert!(write_atomically(&blocked, b"new").is_err());
        let left = fs::read_dir(&dir).map_or(0, |d| d.count());
        assert_eq!(left, 1, "only the blocking directory remains");
    }
}
