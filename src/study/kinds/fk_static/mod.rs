//! Static FK comparison studies (paper §4, static conditions): a work unit
//! is a batch of random poses of one design, solved with every formulation
//! × method × start. Tables: one row per solve (`fk_static`) and one per
//! formulation × method × start (`fk_static_summary`, over all units).

pub(crate) mod evaluate;
pub(crate) mod page;
pub(crate) mod report;
pub(crate) mod settings;

use std::path::Path;

pub use evaluate::{run, FkStaticRow};
pub use settings::FkStaticSettings;

use super::StudyKindDef;
use crate::error::Result;
use crate::study::{Study, StudyFileSchema};

/// The static FK comparison kind.
pub(crate) struct FkStaticStudy;

impl StudyKindDef for FkStaticStudy {
    type Settings = FkStaticSettings;
    type Row = FkStaticRow;
    type Evaluation<'a> = evaluate::FkStaticEvaluation<'a>;
    type Report<'a> = report::FkStaticReport;
    const SECTIONS: &'static [&'static str] = settings::SECTIONS;

    fn settings(file: &StudyFileSchema, _src: &str) -> Result<Self::Settings> {
        Ok(file.fk_static.clone().unwrap_or_default())
    }

    fn units(study: &Study, settings: &Self::Settings) -> usize {
        study.designs.len() * evaluate::batches(settings)
    }

    fn evaluation<'a>(
        study: &'a Study,
        settings: &'a Self::Settings,
        _base_dir: &Path,
    ) -> Result<Self::Evaluation<'a>> {
        settings.validate()?;
        Ok(evaluate::FkStaticEvaluation::new(study, settings))
    }

    fn report<'a>(_study: &'a Study, _settings: &'a Self::Settings) -> Self::Report<'a> {
        report::FkStaticReport
    }
}
