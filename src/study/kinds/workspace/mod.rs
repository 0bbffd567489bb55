//! Workspace studies (paper §6): one work unit per design, one tidy row
//! per design (volumes per ϑ level, limiting constraints, conditioning),
//! with the section pictures of each design and the sweep plots.

pub(crate) mod evaluate;
pub(crate) mod page;
pub(crate) mod report;
pub(crate) mod settings;

use std::path::Path;

pub(crate) use evaluate::DesignRow;
pub use settings::WorkspaceStudySettings;

use super::StudyKindDef;
use crate::error::Result;
use crate::study::{Study, StudyFileSchema};

/// The workspace study kind.
pub(crate) struct WorkspaceStudy;

impl StudyKindDef for WorkspaceStudy {
    type Settings = WorkspaceStudySettings;
    type Row = DesignRow;
    type Evaluation<'a> = evaluate::WorkspaceEvaluation<'a>;
    type Report<'a> = report::WorkspaceReport<'a>;
    const SECTIONS: &'static [&'static str] = settings::SECTIONS;
    const RECORDS_INVALID_DESIGNS: bool = true;

    fn settings(file: &StudyFileSchema, _src: &str) -> Result<Self::Settings> {
        Ok(WorkspaceStudySettings::from_file(file))
    }

    fn units(study: &Study, _settings: &Self::Settings) -> usize {
        study.designs.len()
    }

    fn evaluation<'a>(
        study: &'a Study,
        settings: &'a Self::Settings,
        base_dir: &Path,
    ) -> Result<Self::Evaluation<'a>> {
        evaluate::WorkspaceEvaluation::new(study, settings, base_dir)
    }

    fn report<'a>(study: &'a Study, settings: &'a Self::Settings) -> Self::Report<'a> {
        report::WorkspaceReport::new(study, settings)
    }
}
