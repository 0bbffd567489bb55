//! A study's `required_workspace`, ready to evaluate: the evaluator
//! settings (the study's workspace settings at the required tilt) and the
//! sample points (generated, or read from the points file), and the table
//! of where each worst required figure occurs. Shared by the workspace and
//! optimisation kinds.

use std::path::Path;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::geometry::Design;
use crate::statics::Figure;
use crate::statics::ToolTwist;
use crate::table::Table;
use crate::workspace::required::{
    evaluate_required_statics, points_from_csv, required_settings, RequiredSummary,
    RequiredWorkspace, Shape,
};
use crate::workspace::required_statics::{required_name, RequiredFigures, RequiredStatics};
use crate::workspace::WorkspaceSettings;

/// The required workspace of a study, prepared.
#[derive(Debug, Clone)]
pub(crate) struct RequiredTask {
    settings: WorkspaceSettings,
    points: Vec<Vector3<f64>>,
    /// The required tool twist (`required_workspace.required_twist`).
    pub twist: Option<ToolTwist>,
    /// SHA-256 of the points file's text (empty for a generated shape).
    pub digest: String,
}

impl RequiredTask {
    /// A study's required workspace `req` (`None` without the block) with
    /// its workspace settings; a points file is read relative to `base_dir`.
    pub(crate) fn load(
        req: Option<&RequiredWorkspace>,
        workspace: &WorkspaceSettings,
        base_dir: &Path,
    ) -> Result<Option<Self>> {
        let Some(req) = req else {
            return Ok(None);
        };
        let mut digest = String::new();
        let points = match req.shape {
            Shape::Points => {
                let name = req.file.as_deref().unwrap_or_default();
                let path = base_dir.join(name);
                let text = crate::io::read_text_capped(
                    &path,
                    "the required_workspace.file",
                    crate::io::MAX_POINTS_FILE_BYTES,
                    &format!(
                        "a required workspace has at most {} points",
                        crate::workspace::required::MAX_REQUIRED_POINTS
                    ),
                )?;
                digest = crate::study::run_meta::sha256_hex(&text);
                points_from_csv(&text, &format!("required_workspace.file {name}"))?
            }
            _ => req.sample_points()?,
        };
        Ok(Some(Self {
            settings: required_settings(workspace, req),
            points,
            twist: req.required_twist.map(|t| t.tool_twist()),
            digest,
        }))
    }

    /// Evaluates a design on it (`distance`: also the smallest strut
    /// distance), with the statics figures of `statics` over the reachable
    /// required poses (none without `statics`).
    pub(crate) fn evaluate_statics(
        &self,
        design: &Design,
        distance: bool,
        statics: Option<&RequiredStatics>,
    ) -> Result<(RequiredSummary, Option<RequiredFigures>)> {
        evaluate_required_statics(design, &self.settings, &self.points, distance, statics)
    }
}

/// The name of the table of where the worst required figures occur.
pub(crate) const REQUIRED_WORST_TABLE: &str = "required_worst";

/// Where one statics figure attains its worst over the required poses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct WorstPose {
    /// The figure's metric name, [`required_name`] (`force_worst_max_required`).
    pub figure: String,
    /// Its worst value, in the figure's unit ([`Figure::unit`]).
    pub value: f64,
    /// The pose `[x, y, z, roll, pitch, yaw]`: position in the design's
    /// length unit, angles in degrees about the fixed x, y, z axes (as
    /// `stewart statics --pose` reads it).
    pub pose: [f64; 6],
}

impl WorstPose {
    /// Every figure of `figures` with a pose, in its order.
    pub(crate) fn all(figures: &RequiredFigures) -> Vec<Self> {
        figures
            .worst
            .iter()
            .zip(&figures.worst_pose)
            .filter_map(|(w, p)| {
                Some(Self {
                    figure: required_name(w.figure).to_string(),
                    value: w.value?,
                    pose: p.as_ref()?.to_deg().to_array(),
                })
            })
            .collect()
    }
}

/// The long table `required_worst`: one row per design and figure, the
/// design's id in column `id` (`design_id`, `eval_id`), then `figure`,
/// `value`, `unit` (`N`, `N/µm`, …) and the pose in the columns of a poses
/// file (`x, y, z` in the design's length unit, `roll, pitch, yaw` in
/// degrees), so that the table is itself a poses file for
/// `stewart ik --poses`.
pub(crate) fn required_worst_table<'r>(
    id: &str,
    rows: impl Iterator<Item = (usize, &'r [WorstPose])>,
) -> Table {
    let cells: Vec<(usize, &WorstPose)> = rows
        .flat_map(|(i, w)| w.iter().map(move |w| (i, w)))
        .collect();
    let unit = |name: &str| {
        Figure::ALL
            .into_iter()
            .find(|f| required_name(*f) == name)
            .map(Figure::unit)
    };
    let mut t = Table::new(REQUIRED_WORST_TABLE);
    t.col(id, cells.iter().map(|(i, _)| *i));
    t.col("figure", cells.iter().map(|(_, w)| w.figure.as_str()));
    t.col("value", cells.iter().map(|(_, w)| w.value));
    t.col("unit", cells.iter().map(|(_, w)| unit(&w.figure)));
    for (c, name) in crate::io::batch_files::POSE_COLUMNS.iter().enumerate() {
        t.col(*name, cells.iter().map(|(_, w)| w.pose[c]));
    }
    t
}
