//! The integration tests: one test binary (so the library and polars are
//! linked once), one module per area.
//!
//! Adding an area is one file and one line: write `tests/it/<area>.rs`
//! (its `//!` doc says what it covers) and add `mod <area>;` below. Helpers
//! and fixtures used by more than one area live in [`common`]
//! (`use crate::common::{...}`); each area gets its own scratch folder,
//! `target/tmp/<area>`, without asking. Snapshots of an area are
//! `snapshots/it__<area>__<name>.snap`.
//!
//! Run one area with `cargo test --release --test it <area>::` (the filter
//! is a substring: `cli::` runs `fk_cli::` too).

mod common;

mod batch_files;
mod certify;
mod certify_struts;
mod cli;
mod distance_agreement;
mod docs;
mod engine;
mod exact_columns;
mod fk_all;
mod fk_all_complete;
mod fk_cli;
mod fk_recovery;
mod fuzz_parsers;
mod hardening;
mod ik_properties;
mod limits;
mod messages;
mod optimize;
mod optimize_cluster;
mod optimize_restarts;
mod pictures;
mod report;
mod report_solid;
mod required_statics;
mod shared_joints;
mod statics;
mod statics_inputs;
mod study;
mod study_outputs;
mod sweeps;
mod track;
mod track_dynamics;
mod workspace;
mod workspace_statics;
