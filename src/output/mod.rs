//! Writing results: Parquet/CSV tables (polars), per-point workspace
//! tables, pictures, and atomic file writes. Everything here writes to a
//! temporary file first and renames it into place, so an interrupted run
//! never leaves a half-written table behind.

pub mod pictures;
pub mod plots;
pub mod points;
pub mod progress;
pub mod redraw;
pub mod study;
pub(crate) mod tables;
pub mod vtk;

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Suffix of every temporary file of an atomic write (`.NAME.PID.N.tmp`).
pub(crate) const TMP_SUFFIX: &str = ".tmp";

/// The temporary path for an atomic write of `path`: hidden, in the same
/// directory, unique per process and call.
fn tmp_path(path: &Path) -> std::io::Result<PathBuf> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path.file_name().and_then(|n| n.to_str()).ok_or_else(|| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "the path has no file name",
        )
    })?;
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    Ok(parent_dir(path).join(format!(".{name}.{}.{n}{TMP_SUFFIX}", std::process::id())))
}

/// The directory a file goes into (`.` for a bare name).
pub(crate) fn parent_dir(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// Writes a file atomically: `fill` writes the contents into a temporary
/// file in the target's directory, which is flushed, synced and renamed
/// over `path`. The temporary file is removed if anything fails. This is
/// the one atomic write of the crate: tables, pictures, solids and
/// `run.json` all go through it.
pub(crate) fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    std::fs::create_dir_all(parent_dir(path))?;
    let tmp = tmp_path(path)?;
    let result = (|| {
        let mut w = BufWriter::new(File::create(&tmp)?);
        fill(&mut w)?;
        let f = w.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Writes `bytes` to `path` atomically (see [`write_atomic_with`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Removes the temporary files that killed runs left in `dir` and its
/// subdirectories (hidden files ending in [`TMP_SUFFIX`]); returns how
/// many. Call it only while holding the directory's lock.
pub(crate) fn remove_stale_temporaries(dir: &Path) -> std::io::Result<usize> {
    let mut removed = 0;
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(0);
    };
    for e in entries {
        let e = e?;
        let ty = e.file_type()?;
        let name = e.file_name();
        let name = name.to_string_lossy();
        if ty.is_dir() {
            removed += remove_stale_temporaries(&e.path())?;
        } else if ty.is_file() && name.starts_with('.') && name.ends_with(TMP_SUFFIX) {
            std::fs::remove_file(e.path())?;
            removed += 1;
        }
    }
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_leaves_no_temporary_and_cleanup_finds_stale_ones() {
        let dir = std::env::temp_dir().join(format!("stewart-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        write_atomic(&dir.join("sub/a.txt"), b"hello").unwrap();
        assert_eq!(std::fs::read(dir.join("sub/a.txt")).unwrap(), b"hello");
        assert_eq!(remove_stale_temporaries(&dir).unwrap(), 0);
        std::fs::write(dir.join("sub/.b.parquet.123.0.tmp"), b"torn").unwrap();
        std::fs::write(dir.join("keep.tmp"), b"not hidden").unwrap();
        assert_eq!(remove_stale_temporaries(&dir).unwrap(), 1);
        assert!(dir.join("keep.tmp").exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
