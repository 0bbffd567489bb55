//! Writing results: Parquet/CSV tables (polars), per-point workspace
//! tables, pictures ([`plot`]), VTK/PLY solids ([`vtk`]), and atomic file
//! writes. Everything here writes to a temporary file first and renames it
//! into place, so an interrupted run never leaves a half-written table
//! behind.

pub(crate) mod boxes;
pub mod design_json;
pub mod pictures;
pub mod plot;
pub(crate) mod points;
pub(crate) mod tables;
pub mod vtk;

pub use tables::Format;

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Suffix of every temporary file of an atomic write (`.NAME.PID.N.tmp`).
pub(crate) const TMP_SUFFIX: &str = ".tmp";

/// The temporary path for an atomic write of `path`: hidden, in the same
/// directory, unique per process and call. The temporaries of `path` that
/// killed processes left behind are removed first
/// ([`remove_dead_temporaries_of`]), so a later write of the same output
/// cleans up after an interrupted one.
pub(crate) fn tmp_path(path: &Path) -> std::io::Result<PathBuf> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path.file_name().and_then(|n| n.to_str()).ok_or_else(|| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "the path has no file name",
        )
    })?;
    remove_dead_temporaries_of(path);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    Ok(parent_dir(path).join(format!(".{name}.{}.{n}{TMP_SUFFIX}", std::process::id())))
}

/// The process id of a temporary file name of an atomic write of the
/// file named `name` (`.NAME.PID.N.tmp`), or `None` for any other name.
fn temporary_pid(tmp_name: &str, name: &str) -> Option<u32> {
    let rest = tmp_name
        .strip_prefix('.')?
        .strip_prefix(name)?
        .strip_prefix('.')?
        .strip_suffix(TMP_SUFFIX)?;
    let (pid, n) = rest.split_once('.')?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    (digits(pid) && digits(n)).then(|| pid.parse().ok())?
}

/// Whether process `pid` is running, if this system can tell (Linux's
/// `/proc`); `None` where it cannot, so that nothing is removed there.
fn process_alive(pid: u32) -> Option<bool> {
    let proc = Path::new("/proc");
    proc.join("self")
        .exists()
        .then(|| proc.join(pid.to_string()).exists())
}

/// Removes the temporary files of atomic writes of `path`
/// (`.NAME.PID.N.tmp` beside it) whose process is no longer running: what
/// a write killed before its rename (`kill -9`, a power cut) left behind.
/// Temporaries of running processes (another write of the same file in
/// progress, this process's own) and of other names are kept. Best effort:
/// a file that cannot be removed is left. Returns how many were removed.
pub(crate) fn remove_dead_temporaries_of(path: &Path) -> usize {
    let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
        return 0;
    };
    let Ok(entries) = std::fs::read_dir(parent_dir(path)) else {
        return 0;
    };
    let mut removed = 0;
    for e in entries.flatten() {
        let file_name = e.file_name();
        let Some(pid) = file_name.to_str().and_then(|t| temporary_pid(t, name)) else {
            continue;
        };
        let is_file = e.file_type().is_ok_and(|t| t.is_file());
        if is_file && process_alive(pid) == Some(false) && std::fs::remove_file(e.path()).is_ok() {
            removed += 1;
        }
    }
    removed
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
///
/// A symlink is written through: its target is replaced (the link stays);
/// a link that leads nowhere is refused ([`output_target`]). Anything that is not a regular file or a new path (a directory, a
/// device such as `/dev/full`, a pipe) is refused with `InvalidInput`, so
/// the rename never replaces it.
pub(crate) fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let target = output_target(path)?;
    let path = target.as_path();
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

/// The file an atomic write of `path` replaces: `path` itself, or for a
/// symlink the file it points to. This is the one check of every output
/// file (tables, `--out`, `--points`, `--boxes`, pictures): it refuses an
/// existing path that is not a regular file, a symlink that leads nowhere
/// (its target missing: a write would create it, and its directories,
/// somewhere the link only names), and a parent that cannot be created
/// ([`check_output_dir`]: under a regular file or a dangling link).
pub(crate) fn output_target(path: &Path) -> std::io::Result<PathBuf> {
    let refuse = |why: &str| std::io::Error::new(std::io::ErrorKind::InvalidInput, why.to_string());
    // What the path finally is (links followed): a pipe behind
    // `/dev/stdout`, a device behind a link, a directory.
    if let Ok(m) = std::fs::metadata(path) {
        if m.is_dir() {
            return Err(refuse("is a directory, not a file"));
        }
        if !m.is_file() {
            return Err(refuse(
                "is not a regular file (a device, pipe or socket); give a file path",
            ));
        }
    }
    let mut target = path.to_path_buf();
    let mut followed = false;
    // Follow a chain of links (at most 40, as the kernel does).
    for _ in 0..40 {
        match std::fs::symlink_metadata(&target) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&target)?;
                target = parent_dir(&target).join(link);
                followed = true;
            }
            Ok(m) if m.is_file() => return Ok(target),
            Ok(m) if m.is_dir() => return Err(refuse("is a directory, not a file")),
            Ok(_) => {
                return Err(refuse(
                    "is not a regular file (a device, pipe or socket); give a file path",
                ))
            }
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory
                ) =>
            {
                if followed {
                    return Err(refuse(&format!(
                        "is a symbolic link that leads nowhere ({} does not exist); a dangling link is refused: remove it or create its target",
                        target.display()
                    )));
                }
                // A new file: its directory must exist or be creatable.
                return match check_output_dir(parent_dir(&target)) {
                    Ok(()) => Ok(target),
                    Err(e) if e.kind() == std::io::ErrorKind::InvalidInput => {
                        let why = e.to_string();
                        let why = why.strip_prefix("exists and ").unwrap_or(&why);
                        Err(refuse(&match why.strip_prefix("cannot be created: ") {
                            Some(why) => format!("cannot be created: {why}"),
                            // The parent itself exists and is not a directory.
                            None => format!(
                                "cannot be created: {} {why}",
                                parent_dir(&target).display()
                            ),
                        }))
                    }
                    Err(e) => Err(e),
                };
            }
            Err(e) => return Err(e),
        }
    }
    Err(refuse("is a chain of more than 40 symbolic links"))
}

/// Where the file an atomic write of `path` replaces finally is: its
/// [`output_target`] with the existing part of the path resolved
/// (`std::fs::canonicalize`), so that two spellings of one file (`a.csv`,
/// `./d/../a.csv`, a link to it) give the same path.
pub(crate) fn resolved_output(path: &Path) -> std::io::Result<PathBuf> {
    resolved_path(&output_target(path)?)
}

/// `path` made absolute with its longest existing part resolved
/// (`std::fs::canonicalize`: links and `..`), the rest appended as written.
pub(crate) fn resolved_path(path: &Path) -> std::io::Result<PathBuf> {
    let target = std::path::absolute(path)?;
    let mut existing = target.as_path();
    let mut rest = Vec::new();
    loop {
        if let Ok(c) = std::fs::canonicalize(existing) {
            return Ok(rest.iter().rev().fold(c, |p: PathBuf, n| p.join(n)));
        }
        match (existing.parent(), existing.file_name()) {
            (Some(p), Some(n)) => {
                rest.push(n.to_os_string());
                existing = p;
            }
            _ => return Ok(target),
        }
    }
}

/// Refuses, before any work, two outputs of one command that are one file
/// (after links and `..`): the later write would silently replace the
/// earlier. `outputs` are (field, path) pairs; the error names both fields.
pub(crate) fn check_distinct_outputs(outputs: &[(&str, &Path)]) -> crate::error::Result<()> {
    let mut seen: Vec<(&str, &Path, PathBuf)> = Vec::new();
    for &(field, path) in outputs {
        let Ok(r) = resolved_output(path) else {
            continue; // refused by the output's own check
        };
        if let Some((other, other_path, _)) = seen.iter().find(|(_, _, q)| *q == r) {
            return Err(crate::error::Error::invalid(
                field,
                path.display(),
                format!(
                    "a file other than that of `{other}` ({}): both would be written to {}, the later replacing the earlier",
                    other_path.display(),
                    r.display()
                ),
            ));
        }
        seen.push((field, path, r));
    }
    Ok(())
}

/// Checks a directory for outputs before any work: it exists as a
/// directory, or can be created (every existing ancestor is a directory).
pub(crate) fn check_output_dir(dir: &Path) -> std::io::Result<()> {
    let refuse = |why: String| std::io::Error::new(std::io::ErrorKind::InvalidInput, why);
    let is_link = |p: &Path| std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_symlink());
    let mut d = dir;
    loop {
        match std::fs::metadata(d) {
            Ok(m) if m.is_dir() => return Ok(()),
            Ok(_) if d == dir => return Err(refuse("exists and is not a directory".into())),
            Ok(_) => {
                return Err(refuse(format!(
                    "cannot be created: {} is not a directory",
                    d.display()
                )))
            }
            // A link that leads nowhere (dangling, or a loop) cannot be created through.
            Err(_) if is_link(d) => {
                return Err(refuse(format!(
                "cannot be created: {} is a symbolic link that leads nowhere (dangling or a loop)",
                d.display()
            )))
            }
            Err(_) => match d.parent().filter(|p| !p.as_os_str().is_empty()) {
                Some(p) => d = p,
                None => return Ok(()),
            },
        }
    }
}

/// Writes `bytes` to `path` atomically (see `write_atomic_with`).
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

    #[test]
    fn outputs_refuse_devices_and_directories_and_write_through_links() {
        let dir = std::env::temp_dir().join(format!("stewart-targets-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let kind = |p: &Path| write_atomic(p, b"x").unwrap_err().kind();
        assert_eq!(
            kind(Path::new("/dev/null")),
            std::io::ErrorKind::InvalidInput
        );
        assert_eq!(kind(&dir), std::io::ErrorKind::InvalidInput);
        std::fs::write(dir.join("file"), b"f").unwrap();
        assert_eq!(
            kind(&dir.join("file/sub.csv")),
            std::io::ErrorKind::InvalidInput
        );
        assert!(check_output_dir(&dir.join("file")).is_err());
        assert!(check_output_dir(&dir.join("file/out")).is_err());
        assert!(check_output_dir(&dir.join("new/out")).is_ok());
        std::os::unix::fs::symlink("loop", dir.join("loop")).unwrap();
        assert!(check_output_dir(&dir.join("loop")).is_err());
        assert!(check_output_dir(&dir.join("loop/sub")).is_err());
        // A symlink: its target is replaced, the link stays.
        std::fs::write(dir.join("target.csv"), b"old").unwrap();
        std::os::unix::fs::symlink("target.csv", dir.join("link.csv")).unwrap();
        write_atomic(&dir.join("link.csv"), b"new").unwrap();
        assert_eq!(std::fs::read(dir.join("target.csv")).unwrap(), b"new");
        assert!(std::fs::symlink_metadata(dir.join("link.csv"))
            .unwrap()
            .file_type()
            .is_symlink());
        // A link that leads nowhere is refused, and nothing is created.
        std::os::unix::fs::symlink("gone/deep/x.csv", dir.join("dangling.csv")).unwrap();
        assert_eq!(
            kind(&dir.join("dangling.csv")),
            std::io::ErrorKind::InvalidInput
        );
        assert!(!dir.join("gone").exists());
        std::os::unix::fs::symlink("gone", dir.join("dlink")).unwrap();
        assert_eq!(
            kind(&dir.join("dlink/x.csv")),
            std::io::ErrorKind::InvalidInput
        );
        assert!(!dir.join("gone").exists());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn temporary_names_give_their_process() {
        assert_eq!(temporary_pid(".a.csv.123.0.tmp", "a.csv"), Some(123));
        assert_eq!(temporary_pid(".a.b.c.9.12.tmp", "a.b.c"), Some(9));
        for (t, name) in [
            (".a.csv.123.0.tmp", "csv"),
            (".a.csv.123.0.tmp", "b.csv"),
            (".a.csv.x.0.tmp", "a.csv"),
            (".a.csv.123.tmp", "a.csv"),
            (".a.csv.123..tmp", "a.csv"),
            ("a.csv.123.0.tmp", "a.csv"),
            (".a.csv.123.0.tmpx", "a.csv"),
        ] {
            assert_eq!(temporary_pid(t, name), None, "{t} of {name}");
        }
    }

    #[test]
    fn one_file_spelled_two_ways_is_refused() {
        let dir = std::env::temp_dir().join(format!("stewart-distinct-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        let (a, b) = (dir.join("a.csv"), dir.join("sub/../a.csv"));
        let e = check_distinct_outputs(&[("points", &a), ("boxes", &b)]).unwrap_err();
        assert_eq!(e.field(), Some("boxes"));
        assert!(e.to_string().contains("`points`"), "{e}");
        let c = dir.join("sub/a.csv");
        assert!(check_distinct_outputs(&[("points", &a), ("boxes", &c)]).is_ok());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
