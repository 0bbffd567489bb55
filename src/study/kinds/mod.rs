//! The study kinds, each a [`Kind`](super::runner::Kind) of the engine in
//! [`super::runner`]: what a work unit is, how it is evaluated into rows,
//! and how rows become tables and pictures.
//!
//! | kind | work unit | tables |
//! |---|---|---|
//! | [`workspace`] | a design | `designs` |
//! | [`fk_static`] | a batch of random poses of a design | `fk_static`, `fk_static_summary` |
//! | [`track`] | a run (design × trajectory × speed × formulation × method × predictor) | `track_samples`, `track_summary` |
//! | [`optimize`] | a generation of candidate designs | `evaluations`, `pareto` |

pub mod fk_static;
pub mod optimize;
pub(crate) mod required_task;
pub mod track;
pub mod workspace;
