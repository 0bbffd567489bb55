//! One design's workspace as a front-end asks for it: the grid evaluation
//! (paper §6), its certified bounds, and the files that go with it (the
//! per-node points table, the section pictures and solids, the certified
//! section, the boxes table), in one flow.
//!
//! [`WorkspaceRequest::check`] refuses bad settings and unusable output
//! paths before any work; [`WorkspaceRequest::run`] evaluates the grid,
//! streaming slabs into the points table and the pictures (and keeping
//! them in memory when asked, for the Python arrays), then certifies when
//! `certify` or `certify_boxes` is on, keeping the boxes the boxes table
//! (all) or the certified section picture (those its plane cuts) need.
//!
//! With [`WorkspaceRequest::statics`] the grid pass also computes the
//! statics figures (issue #27) per ϑ level over the reachable nodes
//! ([`crate::workspace::statics_levels`]), their per-node columns in the
//! points table and, with `color_by`, the section coloured by one figure.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::geometry::Design;
use crate::output::pictures::WorkspacePictures;
use crate::output::points::PointsWriter;
use crate::statics::{Figure, StaticsInputs, ToolTwist};
use crate::workspace::certify::{CertifyProgress, CertifyWatch, KeepBoxes};
use crate::workspace::statics_levels::{LevelFigures, SlabStatics, StaticsPlan};
use crate::workspace::{Slab, WorkspaceSettings, WorkspaceSummary};

/// The statics figures over the workspace (issue #27).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WorkspaceStatics {
    /// The design's datasheet inputs (load, actuators, length unit).
    pub inputs: StaticsInputs,
    /// A tool twist for the actuator-speed figure (`strut_speed_max`).
    pub twist: Option<ToolTwist>,
    /// Colour the section plane by this figure (needs `pictures`).
    pub color_by: Option<Figure>,
}

impl WorkspaceStatics {
    /// Refuses a twist with negative or non-finite sizes (naming `twist`),
    /// and a `color_by` figure whose inputs are missing (naming `color_by`,
    /// the figure and what it needs).
    pub fn check(&self) -> Result<()> {
        if let Some(t) = &self.twist {
            let ok = |v: f64| v.is_finite() && v >= 0.0;
            if !(ok(t.speed_mm_s) && ok(t.rate_deg_s)) {
                return Err(Error::invalid(
                    "twist",
                    format!(
                        "{},{}",
                        crate::numbers::number(t.speed_mm_s),
                        crate::numbers::number(t.rate_deg_s)
                    ),
                    "SPEED_MM_S,RATE_DEG_S: two finite numbers ≥ 0",
                ));
            }
        }
        if let Some(f) = self.color_by {
            let given = f.available(&self.inputs, self.twist.is_some());
            if !given {
                return Err(Error::invalid(
                    "color_by",
                    f.column(),
                    format!(
                        "a figure the design's inputs give: {} needs {}",
                        f.key(),
                        f.needs()
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// What to write besides the summary; all off by default.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkspaceOutputs {
    /// The per-node table (Parquet).
    pub points: Option<PathBuf>,
    /// The folder of section pictures, solids and the certified section.
    pub pictures: Option<PathBuf>,
    /// The certified boxes table (certifies even without `certify`).
    pub boxes: Option<PathBuf>,
    /// The section plane: `x`, `y` or `z`, and its coordinate (default
    /// `x = 0`, as Fig. 10).
    pub section: (char, f64),
    /// Keep every slab in the answer (for per-node arrays).
    pub keep_slabs: bool,
}

impl Default for WorkspaceOutputs {
    fn default() -> Self {
        Self {
            points: None,
            pictures: None,
            boxes: None,
            section: ('x', 0.0),
            keep_slabs: false,
        }
    }
}

/// Watches a workspace run; every method has an empty default.
pub trait WorkspaceObserver: Sync {
    /// `done` of `total` grid nodes are evaluated.
    fn grid(&self, _done: u64, _total: u64) {}
    /// The certification's progress: its round, the largest undecided
    /// share of a level's inner volume, the boxes classified of the budget
    /// (after every round and about every half second within one).
    fn certify(&self, _progress: &CertifyProgress) {}
    /// The grid is evaluated and its pictures (if any) written; the
    /// certification, if any, follows.
    fn grid_done(&self, _picture_files: &[PathBuf]) {}
    /// Something the user should know (skipped solids).
    fn note(&self, _message: &str) {}
    /// Whether to stop: checked after each slab batch and every few
    /// hundred certified boxes; the run then ends with
    /// [`Error::Interrupted`].
    fn cancelled(&self) -> bool {
        false
    }
}

/// The observer that shows nothing.
pub(crate) struct Quiet;
impl WorkspaceObserver for Quiet {}

/// A workspace observer as the certification's watch.
struct Watch<'a>(&'a dyn WorkspaceObserver);

impl CertifyWatch for Watch<'_> {
    fn progress(&self, p: &CertifyProgress) {
        self.0.certify(p)
    }
    fn cancelled(&self) -> bool {
        self.0.cancelled()
    }
}

/// One design's workspace request.
#[derive(Debug, Clone)]
pub struct WorkspaceRequest<'a> {
    /// The design.
    pub design: &'a Design,
    /// Its name (titles of pictures, metadata of tables).
    pub name: &'a str,
    /// The grid, the cone and the constraints; `certify` and
    /// `certify_boxes` as in a study file.
    pub settings: WorkspaceSettings,
    /// The files to write.
    pub outputs: WorkspaceOutputs,
    /// The statics figures over the workspace (`None`: off, the default).
    pub statics: Option<WorkspaceStatics>,
}

/// What a workspace run found and wrote.
#[derive(Debug)]
pub struct WorkspaceAnswer {
    /// Volumes per level, counts, failures, the lowest point, condition
    /// numbers and (when certified) the certificate.
    pub summary: WorkspaceSummary,
    /// Every slab in x order (with `keep_slabs`), else empty.
    pub slabs: Vec<Slab>,
    /// Seconds of the grid evaluation (without the certification).
    pub grid_seconds: f64,
    /// The section pictures and solids written.
    pub picture_files: Vec<PathBuf>,
    /// The certified section pictures written.
    pub certified_files: Vec<PathBuf>,
    /// With `statics`: the figures per ϑ level.
    pub statics: Option<LevelFigures>,
}

impl WorkspaceRequest<'_> {
    /// Whether the run certifies.
    fn certifies(&self) -> bool {
        self.settings.certify || self.settings.certify_boxes || self.outputs.boxes.is_some()
    }

    /// Refuses, before any work, settings out of range (a certification
    /// with a condition-number limit among them), a grid or cone too fine
    /// (`max_points`), and output paths that cannot be written (errors name the setting,
    /// or the output as `points`, `pictures`, `boxes`).
    pub fn check(&self) -> Result<()> {
        if let (Some(p), Some(_)) = (&self.outputs.boxes, self.settings.max_condition) {
            return Err(Error::invalid(
                "boxes",
                p.display(),
                "no boxes table with max_condition: a condition-number limit is not bounded over a box",
            ));
        }
        // A boxes table certifies: checked as `certify` is.
        let s = WorkspaceSettings {
            certify: self.certifies(),
            ..self.settings.clone()
        };
        crate::workspace::check_work(self.design, &s)?;
        crate::conditioning::check_architecture(self.design)?;
        let (axis, value) = self.outputs.section;
        if !(matches!(axis, 'x' | 'y' | 'z') && value.is_finite()) {
            return Err(Error::invalid(
                "section",
                format!("{axis}={value}"),
                "x=V, y=V or z=V with a finite V",
            ));
        }
        if let Some(p) = &self.outputs.points {
            crate::output::output_target(p).map_err(|e| Error::input(p, format!("points: {e}")))?;
            let parquet = p
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("parquet"));
            if !parquet {
                return Err(Error::invalid(
                    "points",
                    p.display(),
                    "a .parquet file (the per-point table is written as Parquet)",
                ));
            }
        }
        if let Some(d) = &self.outputs.pictures {
            crate::output::check_output_dir(d)
                .map_err(|e| Error::input(d, format!("pictures: {e}")))?;
        }
        if let Some(p) = &self.outputs.boxes {
            crate::output::output_target(p).map_err(|e| Error::input(p, format!("boxes: {e}")))?;
        }
        self.check_distinct_outputs()?;
        if let Some(st) = &self.statics {
            st.check()?;
            if let (Some(f), None) = (st.color_by, &self.outputs.pictures) {
                return Err(Error::invalid(
                    "color_by",
                    f.column(),
                    "a figure only with pictures (a folder): the coloured section is drawn beside the section pictures",
                ));
            }
        }
        Ok(())
    }

    /// Refuses `points` and `boxes` that are one file, and either of them
    /// where the pictures write one of theirs (`section_x0.parquet` in the
    /// pictures folder): the later write would replace the earlier.
    fn check_distinct_outputs(&self) -> Result<()> {
        let files: Vec<(&str, &std::path::Path)> = [
            ("points", &self.outputs.points),
            ("boxes", &self.outputs.boxes),
        ]
        .into_iter()
        .filter_map(|(f, p)| Some((f, p.as_deref()?)))
        .collect();
        crate::output::check_distinct_outputs(&files)?;
        let Some(dir) = &self.outputs.pictures else {
            return Ok(());
        };
        let Ok(pictures) = crate::output::resolved_path(dir) else {
            return Ok(());
        };
        for (field, p) in files {
            let Ok(r) = crate::output::resolved_output(p) else {
                continue;
            };
            let name = r.file_name().and_then(|n| n.to_str()).unwrap_or_default();
            if r.parent() == Some(pictures.as_path())
                && crate::output::pictures::is_picture_name(name)
            {
                return Err(Error::invalid(
                    field,
                    p.display(),
                    format!(
                        "a file the pictures of `pictures` ({}) do not write: they write section_*, failures_*, certified_*, workspace.vtk/.ply and hexapod.vtk there",
                        dir.display()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Checks ([`WorkspaceRequest::check`]), evaluates, certifies and
    /// writes.
    pub fn run(&self, observer: &dyn WorkspaceObserver) -> Result<WorkspaceAnswer> {
        self.check()?;
        let t0 = std::time::Instant::now();
        let (summary, slabs, picture_files, statics) = self.grid(observer)?;
        observer.grid_done(&picture_files);
        let mut answer = WorkspaceAnswer {
            summary,
            slabs,
            grid_seconds: t0.elapsed().as_secs_f64(),
            picture_files,
            certified_files: Vec::new(),
            statics,
        };
        if self.certifies() {
            self.certify(&mut answer, observer)?;
        }
        Ok(answer)
    }

    /// The grid evaluation, streaming into the points table and pictures.
    #[allow(clippy::type_complexity)]
    fn grid(
        &self,
        observer: &dyn WorkspaceObserver,
    ) -> Result<(
        WorkspaceSummary,
        Vec<Slab>,
        Vec<PathBuf>,
        Option<LevelFigures>,
    )> {
        let o = &self.outputs;
        // Per-node figures only for the points table and a coloured section.
        let node_values = |st: &WorkspaceStatics| o.points.is_some() || st.color_by.is_some();
        let plan = self.statics.as_ref().map(|st| {
            StaticsPlan::new(self.design, &st.inputs, st.twist).keep_node_values(node_values(st))
        });
        let streams = o.points.is_some() || o.pictures.is_some();
        let ev = match streams {
            true => Some(crate::workspace::Evaluator::new(
                self.design,
                &self.settings,
            )?),
            false => None,
        };
        let mut writer = match (&o.points, &ev) {
            (Some(p), Some(ev)) => {
                let figures = plan.as_ref().map(|p| p.figures()).unwrap_or(&[]);
                Some((self.points_writer(p, ev, figures)?, p))
            }
            _ => None,
        };
        let mut pics = match (&o.pictures, &ev) {
            (Some(_), Some(ev)) => {
                Some(WorkspacePictures::new(ev.grid(), o.section.0, o.section.1))
            }
            _ => None,
        };
        let color_by = self.statics.as_ref().and_then(|s| s.color_by);
        if let (Some(p), Some(f), Some(plan)) = (pics.as_mut(), color_by, &plan) {
            if let Some(i) = plan.figures().iter().position(|&g| g == f) {
                p.color_by(f, i);
            }
        }
        if let Some(why) = pics.as_ref().and_then(|p| p.solids_skipped()) {
            observer.note(&why);
        }
        let nodes_needed = writer.is_some() || pics.is_some() || o.keep_slabs;
        let mut slabs = Vec::new();
        // The grid pass alone: certification follows with its own progress.
        let grid_only = WorkspaceSettings {
            certify: false,
            certify_boxes: false,
            ..self.settings.clone()
        };
        let mut sink = |slab: &Slab, st: Option<&SlabStatics>| {
            if observer.cancelled() {
                return Err(Error::Interrupted("workspace".into()));
            }
            if let Some(p) = pics.as_mut() {
                p.push(slab);
                if let Some(st) = st {
                    p.push_statics(slab, st);
                }
            }
            if let Some((w, _)) = writer.as_mut() {
                w.push(slab, st)
                    .map_err(|e| Error::Internal(format!("writing points: {e}")))?;
            }
            if o.keep_slabs {
                slabs.push(slab.clone());
            }
            Ok(())
        };
        let progress = |done, total| observer.grid(done, total);
        let (summary, levels) = match &plan {
            // Nothing needs the nodes: the summary alone, counted by runs.
            None if !nodes_needed => (
                crate::workspace::evaluate_summary(
                    self.design,
                    &grid_only,
                    crate::workspace::certify::KeepBoxes::None,
                    || match observer.cancelled() {
                        true => Err(Error::Interrupted("workspace".into())),
                        false => Ok(()),
                    },
                    progress,
                )?,
                None,
            ),
            None => (
                crate::workspace::evaluate(
                    self.design,
                    &grid_only,
                    |slab| sink(slab, None),
                    progress,
                )?,
                None,
            ),
            Some(plan) => {
                let (s, l) = crate::workspace::statics_levels::evaluate_statics(
                    self.design,
                    &grid_only,
                    plan,
                    |slab, st| sink(slab, Some(st)),
                    progress,
                )?;
                (s, Some(l))
            }
        };
        if let Some((w, p)) = writer {
            w.finish().map_err(|e| Error::Table {
                path: p.clone(),
                message: e.to_string(),
            })?;
        }
        let mut files = Vec::new();
        if let (Some(p), Some(dir)) = (pics, &o.pictures) {
            files = p.finish(dir, self.design, &summary, self.name)?;
        }
        Ok((summary, slabs, files, levels))
    }

    /// The points table, with the run's metadata and a column per figure.
    fn points_writer(
        &self,
        p: &Path,
        ev: &crate::workspace::Evaluator,
        figures: &[Figure],
    ) -> Result<PointsWriter> {
        let meta = vec![
            (
                "stewart_version".to_string(),
                env!("CARGO_PKG_VERSION").to_string(),
            ),
            ("design".to_string(), self.name.to_string()),
            ("grid_step".to_string(), self.settings.grid_step.to_string()),
        ];
        PointsWriter::create(p, ev.grid(), ev.cone().rings_deg.clone(), &meta, figures).map_err(
            |e| Error::Table {
                path: p.to_path_buf(),
                message: e.to_string(),
            },
        )
    }

    /// The certification, its section picture and its boxes table.
    fn certify(
        &self,
        answer: &mut WorkspaceAnswer,
        observer: &dyn WorkspaceObserver,
    ) -> Result<()> {
        let o = &self.outputs;
        let (axis, value) = o.section;
        let grid = answer.summary.grid;
        let keep = if o.boxes.is_some() || self.settings.certify_boxes {
            KeepBoxes::All
        } else if o.pictures.is_some() {
            KeepBoxes::plane(&grid, axis, value)
        } else {
            KeepBoxes::None
        };
        let cert = crate::workspace::certify::certify(
            self.design,
            &self.settings,
            keep,
            &Watch(observer),
        )?;
        if let Some(dir) = &o.pictures {
            answer.certified_files = crate::output::pictures::certified_pictures(
                dir, &cert, &grid, axis, value, self.name,
            )?;
        }
        if let Some(p) = &o.boxes {
            crate::output::boxes::write_boxes(p, &cert, self.name)?;
        }
        answer.summary.certificate = Some(cert);
        Ok(())
    }
}
