//! Tracking studies (paper §4, dynamic conditions): a work unit is one run,
//! a design × trajectory × speed × formulation × method × predictor.
//! Tables: one row per sample (`track_samples`) and one per run
//! (`track_summary`); pictures: the error plots of each run and, with
//! `modes_every`, the assembly-mode margin.

pub(crate) mod evaluate;
pub(crate) mod page;
pub(crate) mod report;
pub(crate) mod settings;

use std::path::Path;

pub use evaluate::trajectory;
pub(crate) use evaluate::TrackRun;
pub(crate) use report::max_errors;
pub use settings::{TrackSettings, DEFAULT_MAX_SAMPLES};

use super::StudyKindDef;
use crate::error::Result;
use crate::study::{Study, StudyFileSchema};

/// The tracking study kind.
pub(crate) struct TrackStudy;

impl StudyKindDef for TrackStudy {
    type Settings = TrackSettings;
    type Row = TrackRun;
    type Evaluation<'a> = evaluate::TrackEvaluation<'a>;
    type Report<'a> = report::TrackReport<'a>;
    const SECTIONS: &'static [&'static str] = settings::SECTIONS;

    fn settings(file: &StudyFileSchema, _src: &str) -> Result<Self::Settings> {
        Ok(file.track.clone().unwrap_or_default())
    }

    fn units(study: &Study, settings: &Self::Settings) -> usize {
        evaluate::run_count(study.designs.len(), settings)
    }

    fn evaluation<'a>(
        study: &'a Study,
        settings: &'a Self::Settings,
        base_dir: &Path,
    ) -> Result<Self::Evaluation<'a>> {
        evaluate::TrackEvaluation::new(study, settings, base_dir)
    }

    fn report<'a>(_study: &'a Study, settings: &'a Self::Settings) -> Self::Report<'a> {
        report::TrackReport::new(settings)
    }
}
