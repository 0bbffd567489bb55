//! The study kinds, one folder each: its checked settings (`settings.rs`),
//! its evaluation (`evaluate.rs`, a [`KindEvaluation`]: what a work unit is
//! and how it is evaluated into rows) and its report (`report.rs`, a
//! [`KindReport`]: tables, pictures drawn from the tables alone, other
//! files, summary). Its `mod.rs` ties them together as a `StudyKindDef`.
//!
//! | kind | work unit | tables |
//! |---|---|---|
//! | [`workspace`] | a design | `designs` |
//! | [`fk_static`] | a batch of random poses of a design | `fk_static`, `fk_static_summary` |
//! | [`track`] | a run (design × trajectory × speed × formulation × method × predictor) | `track_samples`, `track_summary` |
//! | [`optimize`] | a generation of candidate designs | `evaluations`, `pareto` |
//!
//! The registration below (`study_kinds!`) is the one place that lists
//! the kinds: it makes the `kind:` names ([`StudyKind`]), the checked
//! settings of a study ([`KindSettings`], one variant per kind) and the one
//! dispatch from a study to its kind (`dispatch`) that running, checking,
//! merging and redrawing go through. A new kind is a folder here whose
//! `mod.rs` implements `StudyKindDef`, and one registration line (and,
//! when it reads a section of the study file of its own, that section's
//! field in `StudyFileSchema`).

pub mod fk_static;
pub mod optimize;
pub(crate) mod required_task;
pub mod track;
pub mod workspace;

use std::path::Path;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::runner::{KindEvaluation, KindReport};
use super::{DesignPoint, Study, StudyFileSchema};
use crate::error::Result;

/// A study kind: its settings, its rows and its two halves, each built
/// honestly for what its caller does (the evaluation reads the inputs the
/// study names; the report needs only the study).
pub(crate) trait StudyKindDef {
    /// The kind's checked settings (its variant of [`KindSettings`]).
    type Settings;
    /// One row of its main table (stored in the journal).
    type Row: Serialize + DeserializeOwned + Send + Sync;
    /// Its evaluation half.
    type Evaluation<'a>: KindEvaluation<Row = Self::Row>;
    /// Its report half.
    type Report<'a>: KindReport<Row = Self::Row>;
    /// The optional sections of a study file it reads (any other present
    /// is refused).
    const SECTIONS: &'static [&'static str];
    /// Why a study of this kind has no shards to merge (`None`: it has).
    const UNMERGEABLE: Option<&'static str> = None;
    /// Whether its shards share one unit at a time
    /// ([`crate::study::runner::Sharding::Shares`]), so that a merge adds
    /// that unit to the journal of the shards' parent directory.
    const MERGES_SHARES: bool = false;
    /// Whether a design of its sweep that cannot be built becomes a row
    /// with `status: error` (`on_invalid_design: record`); a kind whose rows
    /// cannot say so refuses such a study when it is loaded.
    const RECORDS_INVALID_DESIGNS: bool = false;
    /// Its settings from a study file whose sections are checked (`src`:
    /// the file's text, for the lines of errors).
    fn settings(file: &StudyFileSchema, src: &str) -> Result<Self::Settings>;
    /// The designs of the study: by default every design of the sweep.
    fn designs(
        file: &StudyFileSchema,
        src: &str,
        _settings: &Self::Settings,
    ) -> Result<Vec<DesignPoint>> {
        super::sweep_designs(file, src)
    }
    /// Number of work units of the study.
    fn units(study: &Study, settings: &Self::Settings) -> usize;
    /// The evaluation half: everything checked and every input read
    /// (relative to `base_dir`) before any work.
    fn evaluation<'a>(
        study: &'a Study,
        settings: &'a Self::Settings,
        base_dir: &Path,
    ) -> Result<Self::Evaluation<'a>>;
    /// The report half.
    fn report<'a>(study: &'a Study, settings: &'a Self::Settings) -> Self::Report<'a>;
    /// What `stewart validate` says of the study after `ok`.
    fn description(study: &Study, _settings: &Self::Settings, units: usize) -> String {
        let n = study.designs.len();
        format!(
            "{} study \"{}\", {n} design{}, {units} work units",
            study.file.kind().name(),
            study.file.name,
            if n == 1 { "" } else { "s" }
        )
    }
    /// What `stewart expand` prints: by default the designs with their
    /// swept values.
    fn expansion(study: &Study, _settings: &Self::Settings) -> String {
        use std::fmt::Write;
        let mut s = format!("{:>9}", "design_id");
        for k in study.swept_keys() {
            let _ = write!(s, " {k:>12}");
        }
        s.push('\n');
        for d in &study.designs {
            let _ = write!(s, "{:>9}", d.design_id);
            for (_, v) in &d.values {
                let _ = write!(s, " {v:>12}");
            }
            s.push('\n');
        }
        s
    }
}

/// Something done with a study's kind, generic over it: [`dispatch`]
/// calls `visit` with the study's kind and its checked settings.
pub(crate) trait KindVisitor {
    /// What it gives.
    type Output;
    /// Does it for kind `K`.
    fn visit<K: StudyKindDef>(self, study: &Study, settings: &K::Settings) -> Self::Output;
}

impl Study {
    /// What the study is and how much work it holds (`units` work units),
    /// as `stewart validate` says it.
    pub fn description(&self, units: usize) -> String {
        struct Describe(usize);
        impl KindVisitor for Describe {
            type Output = String;
            fn visit<K: StudyKindDef>(self, study: &Study, s: &K::Settings) -> String {
                K::description(study, s, self.0)
            }
        }
        dispatch(self, Describe(units))
    }

    /// The study's designs (or an optimisation's search space) as a text
    /// table, as `stewart expand` prints it.
    pub fn expansion(&self) -> String {
        struct Expand;
        impl KindVisitor for Expand {
            type Output = String;
            fn visit<K: StudyKindDef>(self, study: &Study, s: &K::Settings) -> String {
                K::expansion(study, s)
            }
        }
        dispatch(self, Expand)
    }
}

/// The registration of the study kinds: one line per kind,
/// `Variant = "name", SettingsType => KindDefType,` with its documentation.
/// It makes [`StudyKind`] (the names, in this order), [`KindSettings`] and
/// [`dispatch`].
macro_rules! study_kinds {
    ($($(#[doc = $doc:literal])* $variant:ident = $name:literal, $settings:ty => $def:ty,)+) => {
        /// What a study evaluates: the `kind` of a study file.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
        pub enum StudyKind {
            $($(#[doc = $doc])* #[serde(rename = $name)] $variant,)+
        }

        impl StudyKind {
            /// Every kind, in registration order.
            pub(crate) const ALL: &'static [StudyKind] = &[$(StudyKind::$variant),+];

            /// The name used in files.
            pub(crate) fn name(self) -> &'static str {
                match self {
                    $(StudyKind::$variant => $name,)+
                }
            }

            /// The optional sections of a study file this kind reads.
            pub(crate) fn sections(self) -> &'static [&'static str] {
                match self {
                    $(StudyKind::$variant => <$def as StudyKindDef>::SECTIONS,)+
                }
            }

            /// Whether an invalid design of the sweep can be a row of
            /// this kind (see `StudyKindDef::RECORDS_INVALID_DESIGNS`).
            pub(crate) fn records_invalid_designs(self) -> bool {
                match self {
                    $(StudyKind::$variant => <$def as StudyKindDef>::RECORDS_INVALID_DESIGNS,)+
                }
            }
        }

        /// The checked kind-specific settings of a study, built once when
        /// its file is loaded: one variant per kind.
        #[derive(Debug, Clone, PartialEq)]
        pub enum KindSettings {
            $($(#[doc = $doc])* $variant($settings),)+
        }

        impl KindSettings {
            /// The kind.
            pub(crate) fn kind(&self) -> StudyKind {
                match self {
                    $(KindSettings::$variant(_) => StudyKind::$variant,)+
                }
            }

            /// The settings and designs of a study file of kind `kind`
            /// whose sections are checked.
            pub(crate) fn load(
                kind: StudyKind,
                file: &StudyFileSchema,
                src: &str,
            ) -> Result<(Self, Vec<DesignPoint>)> {
                match kind {
                    $(StudyKind::$variant => {
                        let s = <$def as StudyKindDef>::settings(file, src)?;
                        let designs = <$def as StudyKindDef>::designs(file, src, &s)?;
                        Ok((KindSettings::$variant(s), designs))
                    })+
                }
            }
        }

        /// Calls `visitor` with the study's kind and its settings: the one
        /// dispatch from a study to its kind.
        pub(crate) fn dispatch<V: KindVisitor>(study: &Study, visitor: V) -> V::Output {
            match &study.file.settings {
                $(KindSettings::$variant(s) => visitor.visit::<$def>(study, s),)+
            }
        }
    };
}

study_kinds! {
    /// Workspace volumes (paper §6).
    Workspace = "workspace", workspace::WorkspaceStudySettings => workspace::WorkspaceStudy,
    /// Static forward-kinematics comparison (paper §4).
    FkStatic = "fk_static", fk_static::FkStaticSettings => fk_static::FkStaticStudy,
    /// Real-time tracking (paper §4, trajectories A and B).
    Track = "track", track::TrackSettings => track::TrackStudy,
    /// Design optimisation: the designs that best meet objectives under
    /// constraints (CMA-ES, NSGA-II).
    Optimize = "optimize", optimize::OptimizeSettings => optimize::OptimizeStudy,
}

impl KindSettings {
    /// The workspace settings of the study and whether they are its own:
    /// its `workspace` section for the kinds that read one, the defaults
    /// for the others (the report page's workspace solid uses them).
    pub(crate) fn workspace(&self) -> (crate::workspace::WorkspaceSettings, bool) {
        match self {
            KindSettings::Workspace(s) => (s.workspace.clone(), true),
            KindSettings::Optimize(s) => (s.workspace.clone(), true),
            KindSettings::FkStatic(_) | KindSettings::Track(_) => (Default::default(), false),
        }
    }
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;
    use std::path::PathBuf;

    use super::*;
    use crate::study::runner::{redraw, run_study, NoProgress, RunOptions};

    #[test]
    fn every_section_is_read_by_a_kind_and_the_names_stay() {
        let names: Vec<&str> = StudyKind::ALL.iter().map(|k| k.name()).collect();
        assert_eq!(names, ["workspace", "fk_static", "track", "optimize"]);
        let src = "schema: 1\nname: t\nkind: workspace\ndesign: {preset: table1}\n";
        let file: StudyFileSchema = serde_yaml::from_str(src).unwrap();
        for (section, _) in file.sections() {
            assert!(
                StudyKind::ALL
                    .iter()
                    .any(|k| k.sections().contains(&section)),
                "{section}"
            );
        }
        for k in StudyKind::ALL {
            assert!(k
                .sections()
                .iter()
                .all(|s| file.sections().iter().any(|(f, _)| f == s)));
        }
    }

    /// Every picture file (PNG, SVG) under `dir`, with its bytes.
    fn pictures(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
        let mut out = BTreeMap::new();
        let mut todo = vec![dir.to_path_buf()];
        while let Some(d) = todo.pop() {
            for e in std::fs::read_dir(&d).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    todo.push(p);
                } else if p.extension().is_some_and(|x| x == "png" || x == "svg") {
                    out.insert(p.clone(), std::fs::read(&p).unwrap());
                }
            }
        }
        out
    }

    /// Runs `yaml`, removes its pictures, redraws them, and checks that the
    /// redraw wrote the same files, byte for byte.
    fn redraws_as_run(name: &str, yaml: &str) {
        let dir =
            std::env::temp_dir().join(format!("stewart-redraw-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let study = Study::from_yaml(yaml).unwrap();
        let opts = RunOptions {
            out: Some(dir.clone()),
            ..RunOptions::default()
        };
        run_study(&study, &opts, &NoProgress).unwrap();
        let drawn = pictures(&dir);
        assert!(!drawn.is_empty(), "{name}: no pictures");
        for p in drawn.keys() {
            std::fs::remove_file(p).unwrap();
        }
        let n = redraw(&dir).unwrap();
        let redrawn = pictures(&dir);
        assert_eq!(n, redrawn.len(), "{name}");
        assert_eq!(
            drawn.keys().collect::<Vec<_>>(),
            redrawn.keys().collect::<Vec<_>>(),
            "{name}"
        );
        for (p, bytes) in &drawn {
            assert!(redrawn[p] == *bytes, "{name}: {} differs", p.display());
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_redraw_draws_the_pictures_of_the_run() {
        // A tracking study at a speed other than 1, with the mode margin.
        redraws_as_run(
            "track",
            "schema: 1\nname: t\nkind: track\ndesign: {preset: table1}\ntrack: {trajectories: [A], speeds: [2], period_s: 0.01, modes_every: 100}\n",
        );
        redraws_as_run(
            "workspace",
            "schema: 1\nname: w\nkind: workspace\ndesign: {preset: table1}\nsweep:\n  product:\n    r2: [20, 25]\nworkspace: {grid_step: 6.0, theta_max_deg: 10, azimuths: 6}\n",
        );
        redraws_as_run(
            "optimize",
            "schema: 1\nname: o\nkind: optimize\ndesign: {preset: table1}\nsearch:\n  lmax: [80, 100]\nobjectives:\n  - minimize: lmax\nconstraints:\n  - stroke >= 20\noptimizer: {evaluations: 8, population: 4, seed: 1}\nworkspace: {grid_step: 6.0, theta_max_deg: 10, azimuths: 6}\n",
        );
    }
}
