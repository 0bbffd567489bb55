//! Batch kinematics over many rows of data: the inverse kinematics of a
//! tool path with every workspace constraint (`ik_rows`), and the
//! forward-kinematics replay of a measured strut-length log
//! (`fk_replay`).
//!
//! Both work on plain arrays (poses as `[x, y, z, roll, pitch, yaw]` in
//! degrees, lengths as six numbers); reading and writing the data files is
//! [`crate::io`]'s business.

pub(crate) mod fk_replay;
pub(crate) mod ik_rows;

pub use fk_replay::{check_row, replay, Replay, ReplayRow, ReplaySettings, ReplaySummary};
pub use ik_rows::{BatchIk, BatchIkSettings, IkRow, INLINE_MAX};
