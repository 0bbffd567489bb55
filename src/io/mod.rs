//! Data files in and out: rows of poses or strut lengths in CSV or Parquet
//! ([`rows`]), and the batch commands over them (`batch_files`): the
//! inverse kinematics of a tool path and the forward-kinematics replay of
//! a length log. The kinematics itself is [`crate::batch`]'s.

pub(crate) mod batch_files;
pub mod rows;

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};

/// The largest points file of a required workspace: 128 MiB (10⁶ points,
/// the most a required workspace may have, take about 60 MB at full
/// precision).
pub const MAX_POINTS_FILE_BYTES: u64 = 128 << 20;

/// The largest CSV data file (poses, lengths, timed poses) read: 1 GiB.
/// CSV is read whole; a longer table goes in Parquet, read a chunk of rows
/// at a time.
pub const MAX_CSV_BYTES: u64 = 1 << 30;

/// A size in messages: `3221225472 bytes (3.0 GiB)`.
fn bytes_text(n: u64) -> String {
    let mib = n as f64 / f64::from(1u32 << 20);
    if mib >= 1024.0 {
        format!("{n} bytes ({:.1} GiB)", mib / 1024.0)
    } else {
        format!("{n} bytes ({mib:.1} MiB)")
    }
}

/// Refuses a data file larger than `cap` bytes before reading it (exit 2,
/// naming the file, its size, the cap and `hint`, what to do instead).
/// The size is the file system's: a sparse file counts its full length.
pub(crate) fn check_file_size(path: &Path, what: &str, cap: u64, hint: &str) -> Result<()> {
    let Ok(meta) = std::fs::metadata(path) else {
        return Ok(()); // the read that follows names the problem
    };
    if meta.is_file() && meta.len() > cap {
        return Err(too_large(path, what, meta.len(), cap, hint));
    }
    Ok(())
}

fn too_large(path: &Path, what: &str, size: u64, cap: u64, hint: &str) -> Error {
    Error::input(
        path,
        format!(
            "{what} has {}, more than the {} allowed; {hint}",
            bytes_text(size),
            bytes_text(cap)
        ),
    )
}

/// The text of a data file of at most `cap` bytes: refused by its size
/// before reading ([`check_file_size`]), and read at most one byte past
/// the cap (a device or FIFO that never ends stops there). `what` names
/// the file's role in messages (`the required_workspace.file`).
pub(crate) fn read_text_capped(path: &Path, what: &str, cap: u64, hint: &str) -> Result<String> {
    check_file_size(path, what, cap, hint)?;
    let cannot = |e: std::io::Error| Error::input(path, format!("cannot read {what}: {e}"));
    let file = std::fs::File::open(path).map_err(cannot)?;
    let mut bytes = Vec::new();
    file.take(cap + 1).read_to_end(&mut bytes).map_err(cannot)?;
    if bytes.len() as u64 > cap {
        return Err(Error::input(
            path,
            format!(
                "{what} is longer than the {} allowed; {hint}",
                bytes_text(cap)
            ),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        Error::input(
            path,
            format!(
                "cannot read {what}: it is not UTF-8 text (byte {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

pub use batch_files::{
    fk_file, ik_file, FileOptions, FileReport, FkFileReport, IkFileReport, POSE_COLUMNS,
};
