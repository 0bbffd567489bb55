//! The evaluation of an optimisation study: one work unit per generation,
//! its candidates asked of the optimiser, evaluated in parallel into one
//! row each, and told back (replayed from the journal on resume); once
//! every generation is done, the best design's workspace pictures. Over a
//! cluster, each shard evaluates its share of the next generation
//! ([`Sharding::Shares`]).

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::settings::{Algorithm, Domain, Metric, OptimizePlan, OptimizeSettings};
use super::Scoring;
use crate::error::{Error, Result};
use crate::geometry::Design;
use crate::optimize::pareto::pareto_set;
use crate::optimize::{cmaes::CmaEs, grid, nsga2::Nsga2, Batches, Fitness, Optimizer};
use crate::statics::Figure;
use crate::study::design_spec::param_values;
use crate::study::kinds::required_task::{RequiredTask, WorstPose};
use crate::study::runner::{KindEvaluation, Shard, Sharding, UnitContext};
use crate::study::{DesignSpec, Study};
use crate::workspace::required_statics::RequiredStatics;
use crate::workspace::WorkspaceSettings;

/// One evaluated candidate design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct EvalRow {
    /// Evaluation number, from 0, in generation order.
    pub eval_id: usize,
    /// The optimiser's generation, from 0 (with CMA-ES restarts, counted
    /// on across them; a generation larger than the population spans
    /// several journal lines).
    pub generation: usize,
    /// The candidate on the optimiser's unit box (replayed on resume).
    pub u: Vec<f64>,
    /// The model's parameters (see [`crate::study::design_spec::param_columns`]).
    pub params: Vec<Option<f64>>,
    /// The study's metric columns (see [`super::metric_columns`]).
    pub metrics: Vec<f64>,
    /// The constraint that fails most on the required workspace.
    pub required_first_failure: Option<String>,
    /// Where each statics metric over the required workspace attains its
    /// worst (the table `required_worst`, for the pareto designs).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub required_worst: Vec<WorstPose>,
    /// Per constraint, its violation (0 when it holds).
    pub violations: Vec<f64>,
    /// Sum of the violations (∞ for a design that could not be evaluated).
    pub violation: f64,
    /// Every constraint holds.
    pub feasible: bool,
    /// `ok` or `error`.
    pub status: String,
    /// The error, when `status` is `error`.
    pub error: Option<String>,
    /// Wall time of the evaluation, seconds.
    pub eval_seconds: f64,
}

/// The optimiser and what the run has found so far.
struct State {
    /// The optimiser's generations in batches of the population (the work
    /// units).
    optimizer: Batches,
    /// The next unit to ask for.
    next: usize,
    /// The feasible non-dominated fitness values so far (for one
    /// objective, the best).
    front: Vec<Fitness>,
}

impl State {
    /// Adds a generation's fitness values to the front.
    fn absorb(&mut self, fits: Vec<Fitness>) {
        self.front.extend(fits);
        let keep = pareto_set(&self.front);
        self.front = keep.into_iter().map(|i| self.front[i].clone()).collect();
    }
}

/// The evaluation half of an optimisation study.
pub(crate) struct OptimizeEvaluation<'a> {
    scoring: Scoring<'a>,
    workspace: &'a WorkspaceSettings,
    required: Option<RequiredTask>,
    /// The statics figures over the required workspace the plan uses
    /// (`None` when it uses none).
    statics: Option<RequiredStatics>,
    /// Evaluations of the whole run (the budget; for the grid, its size).
    total: usize,
    state: Mutex<State>,
}

/// The grid baseline of a plan's search and budget.
fn grid(plan: &OptimizePlan) -> grid::GridSearch {
    let choices: Vec<Option<usize>> = plan
        .vars
        .iter()
        .map(|v| match &v.domain {
            Domain::Choices(c) => Some(c.len()),
            Domain::Range(..) => None,
        })
        .collect();
    grid::GridSearch::new(&choices, plan.optimizer.evaluations)
}

/// Evaluations of the whole run: the budget (for the grid, its size).
fn total(plan: &OptimizePlan) -> usize {
    match plan.optimizer.algorithm {
        Algorithm::Grid => grid(plan).len(),
        _ => plan.optimizer.evaluations,
    }
}

/// The work units of a run: batches of the population (the optimiser's
/// generations, unless CMA-ES restarts with a larger population).
pub(crate) fn generations(plan: &OptimizePlan) -> usize {
    total(plan).div_ceil(plan.population)
}

impl<'a> OptimizeEvaluation<'a> {
    /// The evaluation of an optimisation study; a required workspace's
    /// points file is read relative to `base_dir`.
    pub(crate) fn new(
        study: &'a Study,
        settings: &'a OptimizeSettings,
        base_dir: &Path,
    ) -> Result<Self> {
        let plan = &settings.plan;
        let workspace = &settings.workspace;
        workspace.validate()?;
        if plan.uses(Metric::Volume) || plan.uses(Metric::VolumeInner) {
            workspace.check_grid_levels()?;
        }
        if workspace.certify || workspace.certify_boxes {
            let key = if workspace.certify {
                "certify"
            } else {
                "certify_boxes"
            };
            return Err(Error::invalid(
                format!("workspace.{key}"),
                "true",
                "false in an optimisation study: name the metric volume_inner (the certified lower bound of V, within workspace.certify_gap) in an objective or a constraint to certify each candidate",
            ));
        }
        if workspace.statics {
            return Err(Error::invalid(
                "workspace.statics",
                "true",
                "false in an optimisation study: name a statics metric over the required workspace (force_worst_max_required, stiffness_min_required, payload_max_required, …) in an objective or a constraint",
            ));
        }
        if plan.uses(Metric::VolumeInner) && workspace.max_condition.is_some() {
            return Err(Error::invalid(
                "workspace.max_condition",
                crate::numbers::number(workspace.max_condition.unwrap_or_default()),
                "unset when an objective or a constraint names volume_inner: a condition-number limit is not bounded over a box of positions",
            ));
        }
        let required = RequiredTask::load(settings.required.as_ref(), workspace, base_dir)?;
        let figures: Vec<Figure> = Figure::ALL
            .into_iter()
            .filter(|f| plan.uses(Metric::Required(*f)))
            .collect();
        let statics = match (&required, figures.is_empty()) {
            (Some(task), false) => Some(RequiredStatics {
                inputs: study.statics_inputs()?,
                twist: task.twist,
                figures,
            }),
            _ => None,
        };
        let n = plan.vars.len();
        let optimizer: Box<dyn Optimizer> = match plan.optimizer.algorithm {
            Algorithm::Cmaes | Algorithm::Auto => Box::new(CmaEs::new(
                n,
                plan.population,
                plan.optimizer.sigma0,
                plan.optimizer.restarts(),
                plan.optimizer.seed,
            )),
            Algorithm::Nsga2 => Box::new(Nsga2::new(n, plan.population, plan.optimizer.seed)),
            Algorithm::Grid => Box::new(grid(plan)),
        };
        Ok(Self {
            scoring: Scoring::new(study, settings),
            workspace,
            required,
            statics,
            total: total(plan),
            state: Mutex::new(State {
                optimizer: Batches::new(optimizer),
                next: 0,
                front: Vec::new(),
            }),
        })
    }

    /// The optimiser's state, which must be about to ask for `unit`.
    fn state_at(&self, unit: usize) -> Result<std::sync::MutexGuard<'_, State>> {
        let st = self
            .state
            .lock()
            .map_err(|_| Error::Internal("the optimiser lock is poisoned".into()))?;
        if unit != st.next {
            return Err(Error::Internal(format!(
                "generation {unit} asked for before generation {}",
                st.next
            )));
        }
        Ok(st)
    }

    /// Candidates in unit `g`.
    fn generation_size(&self, g: usize) -> usize {
        let pop = self.scoring.plan.population;
        self.total.saturating_sub(g * pop).min(pop)
    }

    /// The candidates of unit `g` and their generation.
    fn ask(&self, st: &mut State, g: usize) -> (usize, Vec<Vec<f64>>) {
        let left = self.total.saturating_sub(g * self.scoring.plan.population);
        st.optimizer.ask(self.generation_size(g), left)
    }

    /// Evaluates one candidate. Fails only when the run is stopped
    /// ([`Error::Interrupted`]): a design that cannot be built or evaluated
    /// is a row with `status: error` and violation ∞.
    fn evaluate_one(
        &self,
        eval_id: usize,
        generation: usize,
        u: &[f64],
        ctx: &UnitContext,
    ) -> Result<EvalRow> {
        let t0 = std::time::Instant::now();
        let mut row = EvalRow {
            eval_id,
            generation,
            u: u.to_vec(),
            params: Vec::new(),
            metrics: vec![f64::NAN; self.scoring.metrics.len()],
            required_first_failure: None,
            required_worst: Vec::new(),
            violations: vec![f64::INFINITY; self.scoring.plan.constraints.len()],
            violation: f64::INFINITY,
            feasible: false,
            status: "ok".into(),
            error: None,
            eval_seconds: 0.0,
        };
        let result = self.scoring.spec(u).and_then(|spec| {
            let filled = spec.resolved();
            row.params = param_values(&filled, self.scoring.plan.model);
            let design = spec.build(None)?;
            crate::conditioning::check_architecture(&design)?;
            self.measure(&design, &filled, &mut row, ctx)
        });
        match result {
            Ok(()) => self.judge(&mut row),
            Err(e @ Error::Interrupted(_)) => return Err(e),
            Err(e) => {
                row.status = "error".into();
                row.error = Some(e.to_string());
            }
        }
        row.eval_seconds = t0.elapsed().as_secs_f64();
        Ok(row)
    }

    /// The violations, their sum and feasibility of an evaluated row, from
    /// its metrics.
    fn judge(&self, row: &mut EvalRow) {
        for (i, c) in self.scoring.plan.constraints.iter().enumerate() {
            row.violations[i] = c.violation(self.scoring.value(row, c.metric));
        }
        row.violation = row.violations.iter().sum();
        let objectives_ok = self
            .scoring
            .plan
            .objectives
            .iter()
            .all(|o| !self.scoring.value(row, o.metric).is_nan());
        row.feasible = row.violation == 0.0 && objectives_ok;
    }

    /// Why a journaled row cannot be trusted, if it cannot: the lists must
    /// have the study's lengths, and what follows from the candidate `u`
    /// (the parameters) and from the metrics (violations, their sum,
    /// feasibility) must be what this study derives from them. The metrics
    /// themselves are what the evaluation measured and are taken as written.
    fn check_row(&self, k: usize, r: &EvalRow) -> std::result::Result<(), String> {
        let what = |field: &str, why: String| format!("row {k}: `{field}` {why}");
        let lens = [
            ("metrics", r.metrics.len(), self.scoring.metrics.len()),
            (
                "violations",
                r.violations.len(),
                self.scoring.plan.constraints.len(),
            ),
        ];
        for (field, got, want) in lens {
            if got != want {
                return Err(what(
                    field,
                    format!("has {got} entries, the study has {want}"),
                ));
            }
        }
        let ok = match (r.status.as_str(), &r.error) {
            ("ok", None) => true,
            ("error", Some(_)) => false,
            (s, e) => {
                return Err(what(
                    "status",
                    format!(
                        "is \"{s}\" with {} error: allowed \"ok\" without an error or \"error\" with one",
                        if e.is_some() { "an" } else { "no" }
                    ),
                ))
            }
        };
        if let Some(f) = &r.required_first_failure {
            if !crate::constraints::Failure::ALL
                .iter()
                .any(|x| x.name() == f)
            {
                return Err(what(
                    "required_first_failure",
                    format!("is \"{f}\", not a constraint name"),
                ));
            }
        }
        let params = self
            .scoring
            .spec(&r.u)
            .map(|s| param_values(&s.resolved(), self.scoring.plan.model))
            .unwrap_or_default();
        let same = |a: &[Option<f64>], b: &[Option<f64>]| {
            a.len() == b.len()
                && a.iter().zip(b).all(|(x, y)| match (x, y) {
                    (Some(x), Some(y)) => x.to_bits() == y.to_bits(),
                    (None, None) => true,
                    _ => false,
                })
        };
        if ok && !same(&params, &r.params) {
            return Err(what("params", "are not the design of the row's `u`".into()));
        }
        let mut judged = r.clone();
        match ok {
            true => self.judge(&mut judged),
            false => {
                judged.violations.fill(f64::INFINITY);
                judged.violation = f64::INFINITY;
                judged.feasible = false;
            }
        }
        let bits = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        if !bits(&judged.violations, &r.violations) {
            return Err(what(
                "violations",
                "do not follow from the row's metrics".into(),
            ));
        }
        if judged.violation.to_bits() != r.violation.to_bits() {
            return Err(what("violation", "is not the sum of the violations".into()));
        }
        if judged.feasible != r.feasible {
            return Err(what(
                "feasible",
                format!("is {}, the metrics say {}", r.feasible, judged.feasible),
            ));
        }
        Ok(())
    }

    /// Fills the metric columns of a built design.
    fn measure(
        &self,
        design: &Design,
        spec: &DesignSpec,
        row: &mut EvalRow,
        ctx: &UnitContext,
    ) -> Result<()> {
        let mut required = None;
        let mut figures = None;
        if let Some(task) = &self.required {
            let (s, f) = task.evaluate_statics(
                design,
                self.scoring.plan.uses(Metric::MinStrutDistanceRequired),
                self.statics.as_ref(),
            )?;
            row.required_first_failure = Some(s.most_failed().name().into());
            row.required_worst = f.as_ref().map(WorstPose::all).unwrap_or_default();
            required = Some(s);
            figures = f;
        }
        for (i, m) in self.scoring.metrics.iter().enumerate() {
            row.metrics[i] = match m {
                Metric::Stroke => spec.lmax.unwrap_or(f64::NAN) - spec.lmin.unwrap_or(f64::NAN),
                Metric::StrokeRatio => {
                    spec.lmax.unwrap_or(f64::NAN) / spec.lmin.unwrap_or(f64::NAN)
                }
                Metric::Footprint => footprint(design),
                Metric::RequiredCoverage => required.as_ref().map_or(f64::NAN, |s| s.coverage),
                Metric::ConditionMaxRequired => {
                    required.as_ref().map_or(f64::NAN, |s| s.condition_max)
                }
                Metric::MinStrutDistanceRequired => required
                    .as_ref()
                    .and_then(|s| s.min_strut_distance)
                    .unwrap_or(f64::NAN),
                Metric::Volume => crate::workspace::volume(design, self.workspace)?.volume,
                Metric::VolumeInner => {
                    let watch = UnitWatch {
                        ctx,
                        eval_id: row.eval_id,
                    };
                    let c = crate::workspace::certify::certify(
                        design,
                        self.workspace,
                        crate::workspace::certify::KeepBoxes::None,
                        &watch,
                    )?;
                    if let Some(why) = c.stopped.as_deref().filter(|_| c.budget_reached) {
                        // The inner bound stays a proven lower bound.
                        ctx.note(format!("evaluation {}: {why}", row.eval_id));
                    }
                    c.levels.last().map_or(f64::NAN, |l| l.volume_inner)
                }
                Metric::Required(f) => figures
                    .as_ref()
                    .and_then(|r| r.value(*f))
                    .unwrap_or(f64::NAN),
                Metric::Param(_) => f64::NAN,
            };
        }
        Ok(())
    }
}

/// A certification inside an evaluation: its progress as the run's
/// status line, stopped with the run.
struct UnitWatch<'a, 'c> {
    ctx: &'a UnitContext<'c>,
    eval_id: usize,
}

impl crate::workspace::certify::CertifyWatch for UnitWatch<'_, '_> {
    fn progress(&self, p: &crate::workspace::certify::CertifyProgress) {
        self.ctx
            .status(&format!("evaluation {}: {}", self.eval_id, p.line()));
    }
    fn cancelled(&self) -> bool {
        self.ctx.cancelled()
    }
}

/// Radius of the smallest base-centred circle holding every base joint
/// (model 1) or guideway end (model 2), in the xy plane.
fn footprint(design: &Design) -> f64 {
    let r = |p: &nalgebra::Vector3<f64>| p.x.hypot(p.y);
    match design {
        Design::Stewart(d) => d.base.iter().map(r).fold(0.0, f64::max),
        Design::Guideway(g) => g.bp.iter().chain(&g.bk).map(r).fold(0.0, f64::max),
    }
}

impl KindEvaluation for OptimizeEvaluation<'_> {
    type Row = EvalRow;

    fn name(&self) -> &'static str {
        "optimize"
    }

    fn unit_count(&self) -> usize {
        generations(self.scoring.plan)
    }

    fn labels(&self) -> (&'static str, &'static str) {
        ("batches", "evaluations")
    }

    fn parallel_units(&self) -> bool {
        false
    }

    fn sharding(&self) -> Sharding {
        Sharding::Shares
    }

    fn work_total(&self) -> Option<u64> {
        Some(self.total as u64)
    }

    fn unit_work(&self, unit: usize) -> u64 {
        self.generation_size(unit) as u64
    }

    fn replay(&self, unit: usize, rows: &[EvalRow]) -> std::result::Result<(), String> {
        let mut st = self
            .state
            .lock()
            .map_err(|_| "the optimiser lock is poisoned".to_string())?;
        if unit != st.next {
            return Err(format!(
                "generation {unit} follows a missing generation {}",
                st.next
            ));
        }
        let (generation, asked) = self.ask(&mut st, unit);
        let same = asked.len() == rows.len()
            && asked.iter().zip(rows).enumerate().all(|(k, (u, r))| {
                r.eval_id == unit * self.scoring.plan.population + k
                    && r.generation == generation
                    && u.len() == r.u.len()
                    && u.iter().zip(&r.u).all(|(a, b)| a.to_bits() == b.to_bits())
            });
        if !same {
            return Err(format!(
                "the candidates of generation {unit} are not the ones this optimiser draws from its seed (written by another version?); remove the journal, and any shard-K-of-N folders beside it, to start again"
            ));
        }
        for (k, r) in rows.iter().enumerate() {
            self.check_row(k, r)?;
        }
        let fits: Vec<Fitness> = rows.iter().map(|r| self.scoring.fitness(r)).collect();
        st.optimizer.tell(&fits);
        st.absorb(fits);
        st.next += 1;
        Ok(())
    }

    fn evaluate(&self, unit: usize, ctx: &UnitContext) -> Result<Vec<EvalRow>> {
        let mut st = self.state_at(unit)?;
        let (generation, asked) = self.ask(&mut st, unit);
        let first = unit * self.scoring.plan.population;
        let rows: Vec<EvalRow> = asked
            .par_iter()
            .enumerate()
            .map(|(k, u)| {
                let r = self.evaluate_one(first + k, generation, u, ctx)?;
                ctx.work(1);
                Ok(r)
            })
            .collect::<Result<_>>()?;
        let fits: Vec<Fitness> = rows.iter().map(|r| self.scoring.fitness(r)).collect();
        st.optimizer.tell(&fits);
        st.absorb(fits);
        st.next += 1;
        ctx.status(&self.scoring.status_text(&st.front));
        Ok(rows)
    }

    fn evaluate_share(
        &self,
        unit: usize,
        shard: Shard,
        earlier: Option<Vec<EvalRow>>,
        ctx: &UnitContext,
    ) -> Result<(Vec<EvalRow>, bool)> {
        let mut st = self.state_at(unit)?;
        // The whole batch is asked (the optimiser's state and random
        // stream move as in a run on one machine); this shard evaluates
        // its candidates, those whose index in the batch is K modulo N.
        let (generation, asked) = self.ask(&mut st, unit);
        let first = unit * self.scoring.plan.population;
        let mine: Vec<(usize, &Vec<f64>)> = asked
            .iter()
            .enumerate()
            .filter(|(k, _)| shard.contains(*k))
            .collect();
        if let Some(rows) = earlier {
            // A share journaled before must hold exactly these candidates.
            let same = rows.len() == mine.len()
                && rows.iter().zip(&mine).all(|(r, (k, u))| {
                    r.eval_id == first + k
                        && r.generation == generation
                        && r.u.len() == u.len()
                        && r.u
                            .iter()
                            .zip(u.iter())
                            .all(|(a, b)| a.to_bits() == b.to_bits())
                });
            if !same {
                return Err(Error::input(
                    ctx.out_dir,
                    format!(
                        "holds a share of generation {unit} whose candidates are not the ones this optimiser draws from its seed (written by another version, or for other merged generations); remove the folder and run this shard again"
                    ),
                ));
            }
            return Ok((rows, true));
        }
        let rows = mine
            .par_iter()
            .map(|&(k, u)| {
                let r = self.evaluate_one(first + k, generation, u, ctx)?;
                ctx.work(1);
                Ok(r)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok((rows, false))
    }

    fn share_work(&self, unit: usize, shard: Shard) -> u64 {
        (0..self.generation_size(unit))
            .filter(|k| shard.contains(*k))
            .count() as u64
    }

    fn inputs_sha256(&self) -> String {
        self.required
            .as_ref()
            .map(|r| r.digest.clone())
            .unwrap_or_default()
    }

    fn failed(&self, row: &EvalRow) -> bool {
        row.status != "ok"
    }

    /// The workspace pictures of the best design (`pictures/best`). A best
    /// design whose workspace the pictures cannot take (a grid beyond
    /// `max_points`: the search allows designs far larger than the
    /// workspace settings' grid) is skipped with a note, so that the
    /// finished run still writes `run.json`.
    fn final_pictures(
        &self,
        rows: &[EvalRow],
        pdir: &Path,
        notes: &mut Vec<String>,
    ) -> Result<Vec<PathBuf>> {
        let front = self.scoring.front(rows);
        let Some(b) = self.scoring.best(rows, &front) else {
            return Ok(Vec::new());
        };
        let study = self.scoring.study;
        let spec = self.scoring.spec(&rows[b].u)?;
        let out = &study.file.output;
        let design = spec.build(None)?;
        // The same request as `stewart workspace --pictures`.
        let name = format!("{} best", study.file.name);
        let request = crate::tasks::workspace::WorkspaceRequest {
            design: &design,
            name: &name,
            settings: self.workspace.clone(),
            outputs: crate::tasks::workspace::WorkspaceOutputs {
                pictures: Some(pdir.join("best")),
                section: (out.section_axis, out.section_value),
                ..Default::default()
            },
            statics: None,
        };
        if let Err(e) = request.check() {
            if e.exit_code() != 2 {
                return Err(e);
            }
            notes.push(format!(
                "the workspace pictures of the best design ({}) were skipped: {e}",
                pdir.join("best").display()
            ));
            return Ok(Vec::new());
        }
        Ok(request.run(&crate::tasks::workspace::Quiet)?.picture_files)
    }
}
