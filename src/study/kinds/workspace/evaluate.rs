//! The evaluation of a workspace study: one work unit per design, one row
//! per design (volumes per ϑ level, limiting constraints, conditioning, the
//! required workspace), drawing each design's section pictures as its
//! slabs stream past.

use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use super::settings::WorkspaceStudySettings;
use crate::error::{Error, Result};
use crate::statics::Figure;
use crate::study::design_spec::param_values;
use crate::study::kinds::required_task::{RequiredTask, WorstPose};
use crate::study::runner::{KindEvaluation, UnitContext};
use crate::study::{DesignPoint, Model, Study};
use crate::tasks::workspace::{WorkspaceObserver, WorkspaceOutputs, WorkspaceRequest};
use crate::workspace::required_statics::{required_name, RequiredFigures, RequiredStatics};
use crate::workspace::{WorkspaceSettings, WorkspaceSummary};

/// One design's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct DesignRow {
    /// Position in expansion order.
    pub design_id: usize,
    /// Design name.
    pub name: String,
    /// `stewart` or `guideway`.
    pub model: String,
    /// The model's parameters (see [`param_columns`]); `None` for explicit designs.
    pub params: Vec<Option<f64>>,
    /// Joint-axis convention.
    pub joint_axis: String,
    /// V(ϑ_k) per ring (empty on error).
    pub volumes: Vec<f64>,
    /// V(ϑmax).
    pub volume: Option<f64>,
    /// Certified lower bounds of V(ϑ_k) per ring (with `certify`).
    #[serde(default)]
    pub volumes_inner: Vec<f64>,
    /// Certified upper bounds of V(ϑ_k) per ring (with `certify`).
    #[serde(default)]
    pub volumes_outer: Vec<f64>,
    /// Grid nodes evaluated.
    pub grid_points: u64,
    /// Grid points below ϑmax by first failed constraint (index = failure code).
    pub limits: [u64; 7],
    /// Lowest full-level workspace point.
    pub lowest_point: Option<[f64; 3]>,
    /// Condition number over the workspace: min, median, max (when computed).
    #[serde(default)]
    pub condition: Option<[f64; 3]>,
    /// The study's required workspace, when it has one.
    #[serde(default)]
    pub required: Option<RequiredRow>,
    /// With `workspace.statics`: the statics figures at ϑmax.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub statics: Option<StaticsRow>,
    /// `ok` or `error`.
    pub status: String,
    /// The error, when `status` is `error`.
    pub error: Option<String>,
    /// Wall time of the evaluation, seconds.
    pub eval_seconds: f64,
}

/// What a design achieves on the study's required workspace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct RequiredRow {
    /// Sample points.
    pub points: usize,
    /// Fraction of point × direction pairs that pass.
    pub coverage: f64,
    /// The constraint that fails most (`none`).
    pub first_failure: String,
    /// Worst condition number at the vertical direction over the points.
    pub condition_max: f64,
    /// The statics figures over the reachable required poses, by
    /// [`required_name`] (empty without datasheet inputs).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub statics: Vec<(String, Option<f64>)>,
    /// Where each of those figures attains its worst (the table
    /// `required_worst`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub worst: Vec<WorstPose>,
}

impl RequiredRow {
    /// The row of a summary and its statics figures.
    pub(crate) fn new(
        s: &crate::workspace::required::RequiredSummary,
        figures: Option<&RequiredFigures>,
    ) -> Self {
        Self {
            points: s.points,
            coverage: s.coverage,
            first_failure: s.most_failed().name().into(),
            condition_max: s.condition_max,
            statics: figures
                .map(|f| {
                    f.worst
                        .iter()
                        .map(|w| (required_name(w.figure).to_string(), w.value))
                        .collect()
                })
                .unwrap_or_default(),
            worst: figures.map(WorstPose::all).unwrap_or_default(),
        }
    }

    /// The worst value of figure `f` over the required poses.
    pub(crate) fn statics_value(&self, f: Figure) -> Option<f64> {
        let name = required_name(f);
        self.statics
            .iter()
            .find(|(n, _)| n == name)
            .and_then(|(_, v)| *v)
    }
}

/// The statics figures of a design over its workspace at ϑmax
/// (`workspace.statics`): per computed figure its summary column
/// ([`crate::workspace::statics_levels::level_column`]) and value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct StaticsRow {
    /// `(column, value)` in [`crate::statics::Figure::ALL`] order; `None`
    /// when no point reaches ϑmax.
    pub values: Vec<(String, Option<f64>)>,
}

impl StaticsRow {
    /// The row of a run's per-level figures: the top level's.
    pub(crate) fn new(l: &crate::workspace::statics_levels::LevelFigures) -> Self {
        Self {
            values: l
                .top()
                .into_iter()
                .map(|(f, v)| (crate::workspace::statics_levels::level_column(f), v))
                .collect(),
        }
    }
}

impl DesignRow {
    /// The row of design `point` before its evaluation: its parameters,
    /// no volumes, status `ok`.
    fn new(point: &DesignPoint) -> Self {
        let spec = &point.spec;
        let filled = spec.resolved();
        let model = filled.model.unwrap_or(Model::Stewart);
        let joint_axis = match &spec.joint_axis {
            None => "home-strut".to_string(),
            Some(crate::study::JointAxisSpec::Named(n)) => n.clone(),
            Some(crate::study::JointAxisSpec::Explicit { .. }) => "explicit".to_string(),
        };
        Self {
            design_id: point.design_id,
            name: spec.display_name(),
            model: match model {
                Model::Stewart => "stewart".into(),
                Model::Guideway => "guideway".into(),
            },
            params: param_values(&filled, model),
            joint_axis,
            volumes: Vec::new(),
            volume: None,
            volumes_inner: Vec::new(),
            volumes_outer: Vec::new(),
            grid_points: 0,
            limits: [0; 7],
            lowest_point: None,
            condition: None,
            required: None,
            statics: None,
            status: "ok".into(),
            error: None,
            eval_seconds: 0.0,
        }
    }

    /// The figures of an evaluation.
    fn fill(&mut self, s: &WorkspaceSummary) {
        self.volumes = s.volumes.clone();
        self.volume = Some(s.volume);
        if let Some(c) = &s.certificate {
            self.volumes_inner = c.levels.iter().map(|l| l.volume_inner).collect();
            self.volumes_outer = c.levels.iter().map(|l| l.volume_outer).collect();
        }
        self.grid_points = s.grid_points;
        self.limits = s.failure_counts;
        self.lowest_point = s.lowest_point;
        self.condition = s.condition;
    }

    /// The row of a design that could not be built or evaluated.
    fn failed(&mut self, e: &Error) {
        self.status = "error".into();
        self.error = Some(e.to_string());
    }
}

/// Whether an error came from writing a file or from a stop (the unit
/// fails and a rerun retries it) rather than from the design (the row
/// records it).
fn is_write_error(e: &Error) -> bool {
    matches!(
        e,
        Error::Io { .. } | Error::Table { .. } | Error::Plot(_) | Error::Interrupted(_)
    )
}

/// Passes a workspace request's progress to the unit's context as work
/// done, and keeps its notes for the end of the unit.
struct UnitObserver<'a, 'c> {
    ctx: &'a UnitContext<'c>,
    design_id: usize,
    reported: AtomicU64,
    notes: Mutex<Vec<String>>,
}

impl WorkspaceObserver for UnitObserver<'_, '_> {
    fn grid(&self, done: u64, _total: u64) {
        let before = self.reported.swap(done, Ordering::Relaxed);
        self.ctx.work(done.saturating_sub(before));
    }

    fn certify(&self, p: &crate::workspace::certify::CertifyProgress) {
        self.ctx
            .status(&format!("design {}: {}", self.design_id, p.line()));
    }

    fn cancelled(&self) -> bool {
        self.ctx.cancelled()
    }

    fn note(&self, message: &str) {
        if let Ok(mut n) = self.notes.lock() {
            n.push(message.to_string());
        }
    }
}

/// The statics figures over a study's required workspace whose inputs
/// (the design's datasheet sections, the required twist) are given.
pub(crate) fn required_statics(
    study: &Study,
    required: Option<&RequiredTask>,
) -> Result<Option<RequiredStatics>> {
    let Some(task) = required else {
        return Ok(None);
    };
    Ok(RequiredStatics::given(&study.statics_inputs()?, task.twist))
}

/// Refuses a `workspace.color_by` the study cannot draw: without
/// `output.pictures`, or a figure whose inputs the design (or
/// `workspace.statics_twist`) lacks; the error names the key and its line.
fn check_color_by(
    study: &Study,
    settings: &WorkspaceSettings,
    inputs: &crate::statics::StaticsInputs,
) -> Result<()> {
    let Some(f) = settings.color_by_figure() else {
        return Ok(());
    };
    let allowed = if !study.file.output.pictures {
        "a figure only with output.pictures: true (the coloured section is drawn beside each design's section pictures)".to_string()
    } else if !f.available(inputs, settings.statics_twist.is_some()) {
        let needs = match f {
            Figure::StrutSpeedMax => "workspace.statics_twist: {speed_mm_s, rate_deg_s}",
            f => f.needs(),
        };
        format!(
            "a figure the design's inputs give: {} needs {needs}",
            f.key()
        )
    } else {
        return Ok(());
    };
    Err(Error::Invalid {
        field: "workspace.color_by".into(),
        value: settings.color_by.clone().unwrap_or_default(),
        allowed,
        line: crate::study::design_inputs::find_nested_key_line(
            &study.source,
            "workspace.color_by",
        ),
    })
}

/// The evaluation half of a workspace study.
pub(crate) struct WorkspaceEvaluation<'a> {
    study: &'a Study,
    settings: &'a WorkspaceSettings,
    /// The required workspace, prepared (`None` without one).
    required: Option<RequiredTask>,
    /// The statics figures over it whose inputs are given.
    statics: Option<RequiredStatics>,
}

impl<'a> WorkspaceEvaluation<'a> {
    /// The evaluation of a workspace study: the required workspace's points
    /// file is read relative to `base_dir`, and every design's grid is
    /// checked against the work limit before any work starts.
    pub(crate) fn new(
        study: &'a Study,
        settings: &'a WorkspaceStudySettings,
        base_dir: &Path,
    ) -> Result<Self> {
        let required =
            RequiredTask::load(settings.required.as_ref(), &settings.workspace, base_dir)?;
        let settings = &settings.workspace;
        settings.validate()?;
        settings.check_grid_levels()?;
        // The work of every design, estimated before any work starts.
        for d in &study.designs {
            let Ok(design) = d.spec.build(None) else {
                continue; // an infeasible design is its row's result
            };
            let certifies = settings.certify || settings.certify_boxes;
            crate::workspace::check_grid_size(&design, settings)
                .and_then(|()| match certifies {
                    true => crate::workspace::certify::check_budget(
                        &crate::workspace::grid_box(&design, settings),
                        settings,
                    ),
                    false => Ok(()),
                })
                .map_err(|e| match e {
                    Error::Invalid {
                        field,
                        value,
                        allowed,
                        ..
                    } => Error::Invalid {
                        field: format!("workspace.{field} (design {})", d.design_id),
                        value,
                        line: crate::study::find_key_line(
                            &study.source,
                            if field == "certify_max_boxes" {
                                "certify_max_boxes"
                            } else {
                                "grid_step"
                            },
                        ),
                        allowed: allowed
                            .replace("raise max_points", "raise workspace.max_points")
                            .replace(
                                "raise certify_max_boxes",
                                "raise workspace.certify_max_boxes",
                            ),
                    },
                    e => e,
                })?;
        }
        if settings.statics {
            let inputs = study.statics_inputs()?;
            if !inputs.has_any() {
                return Err(Error::Invalid {
                    field: "workspace.statics".into(),
                    value: "true".into(),
                    allowed: "false for a design without a load or actuators section (the statics figures need them; see docs/design-files.md)".into(),
                    line: crate::study::find_key_line(&study.source, "statics"),
                });
            }
            check_color_by(study, settings, &inputs)?;
        }
        let statics = required_statics(study, required.as_ref())?;
        Ok(Self {
            study,
            settings,
            required,
            statics,
        })
    }

    /// The statics of a design with `inputs`: with `workspace.statics` and
    /// a design that has a load or actuators.
    fn statics_of(
        &self,
        inputs: &crate::statics::StaticsInputs,
    ) -> Option<crate::tasks::workspace::WorkspaceStatics> {
        (self.settings.statics && inputs.has_any()).then(|| {
            crate::tasks::workspace::WorkspaceStatics {
                inputs: *inputs,
                twist: self.settings.statics_twist.map(|t| t.tool_twist()),
                color_by: self.settings.color_by_figure(),
            }
        })
    }

    /// Evaluates one design through the workspace request every front-end
    /// uses: its section pictures into `pictures_dir/design_<id>`, its
    /// boxes (with `certify_boxes`) into `boxes/design_<id>.parquet`, then
    /// its required workspace. A design that cannot be built or evaluated
    /// gives a row with its error; a file that cannot be written fails the
    /// unit.
    fn design_row(&self, d: &DesignPoint, ctx: &UnitContext) -> Result<DesignRow> {
        let t0 = std::time::Instant::now();
        let mut row = DesignRow::new(d);
        let (design, inputs) = match d.spec.build_with_inputs(None) {
            Ok(built) => built,
            Err(e) => {
                row.failed(&e);
                row.eval_seconds = t0.elapsed().as_secs_f64();
                return Ok(row);
            }
        };
        let out = &self.study.file.output;
        let tag = format!("design_{}", d.design_id);
        let request = WorkspaceRequest {
            design: &design,
            name: &row.name,
            settings: self.settings.clone(),
            outputs: WorkspaceOutputs {
                pictures: ctx.pictures_dir.map(|dir| dir.join(&tag)),
                boxes: self
                    .settings
                    .certify_boxes
                    .then(|| ctx.out_dir.join("boxes").join(format!("{tag}.parquet"))),
                section: (out.section_axis, out.section_value),
                ..Default::default()
            },
            statics: self.statics_of(&inputs),
        };
        let observer = UnitObserver {
            ctx,
            design_id: d.design_id,
            reported: AtomicU64::new(0),
            notes: Mutex::new(Vec::new()),
        };
        let answer = match request.run(&observer) {
            Ok(a) => Some(a),
            Err(e) if is_write_error(&e) => return Err(e),
            Err(e) => {
                row.failed(&e);
                None
            }
        };
        if let Some(a) = &answer {
            row.fill(&a.summary);
            row.statics = a.statics.as_ref().map(StaticsRow::new);
            if let Some(cert) = a.summary.certificate.as_ref().filter(|c| !c.gap_reached) {
                ctx.note(format!(
                    "design {}: certified bounds not within the gap {} ({})",
                    d.design_id,
                    cert.gap_target,
                    cert.stopped.as_deref().unwrap_or("refinement stopped")
                ));
            }
        }
        row.eval_seconds = t0.elapsed().as_secs_f64();
        if let (Some(task), Some(_)) = (&self.required, &answer) {
            let t0 = std::time::Instant::now();
            match task.evaluate_statics(&design, false, self.statics.as_ref()) {
                Ok((s, f)) => row.required = Some(RequiredRow::new(&s, f.as_ref())),
                Err(e) => {
                    row.status = "error".into();
                    row.error = Some(format!("required workspace: {e}"));
                }
            }
            row.eval_seconds += t0.elapsed().as_secs_f64();
        }
        for why in observer.notes.into_inner().unwrap_or_default() {
            ctx.note(format!("design {}: {why}", d.design_id));
        }
        Ok(row)
    }
}

impl KindEvaluation for WorkspaceEvaluation<'_> {
    type Row = DesignRow;

    fn name(&self) -> &'static str {
        "workspace"
    }

    fn unit_count(&self) -> usize {
        self.study.designs.len()
    }

    fn labels(&self) -> (&'static str, &'static str) {
        ("designs", "points")
    }

    fn evaluate(&self, unit: usize, ctx: &UnitContext) -> Result<Vec<DesignRow>> {
        Ok(vec![self.design_row(&self.study.designs[unit], ctx)?])
    }

    fn inputs_sha256(&self) -> String {
        self.required
            .as_ref()
            .map(|r| r.digest.clone())
            .unwrap_or_default()
    }

    fn failed(&self, row: &DesignRow) -> bool {
        row.status != "ok"
    }
}
