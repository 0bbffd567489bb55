//! Optimisation studies (`kind: optimize`): one work unit per generation
//! of candidate designs. A generation's candidates come from the optimiser
//! ([`crate::optimize`]) on the unit box, are mapped onto the `search`
//! ranges, evaluated in parallel (each design's metrics, constraint
//! violations and feasibility), journaled, and told back. Generations run
//! one after the other; on resume the journaled generations are replayed
//! into the optimiser (their candidates regenerated from the seed and
//! checked against the journal bit for bit), so a resumed run ends with
//! the same tables as an uninterrupted one, whatever the thread count.
//!
//! Tables: `evaluations` (every design evaluated) and `pareto` (the
//! non-dominated feasible designs; for one objective, the best). Files:
//! `best.yaml` (a design file of the best design: for one objective the
//! best feasible, for more the front's design closest to the ideal point
//! in objectives scaled to the front's range), the convergence plot, the
//! Pareto scatter plot (two objectives) and the best design's workspace
//! section pictures.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::required_task::RequiredTask;
use crate::error::{Error, Result};
use crate::geometry::Design;
use crate::optimize::pareto::{hypervolume, pareto_set};
use crate::optimize::{cmaes::CmaEs, feasibility_order, grid, nsga2::Nsga2, Fitness, Optimizer};
use crate::study::design_spec::{param_columns, param_values};
use crate::study::optimize_spec::{Algorithm, Domain, Metric, OptimizePlan};
use crate::study::runner::{Kind, UnitContext};
use crate::study::{DesignSpec, Model, Study};
use crate::table::Table;
use crate::workspace::WorkspaceSettings;

/// One evaluated candidate design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct EvalRow {
    /// Evaluation number, from 0, in generation order.
    pub eval_id: usize,
    /// Generation, from 0.
    pub generation: usize,
    /// The candidate on the optimiser's unit box (replayed on resume).
    pub u: Vec<f64>,
    /// The model's parameters (see [`param_columns`]).
    pub params: Vec<Option<f64>>,
    /// The study's metric columns (see [`OptimizeKind::metric_columns`]).
    pub metrics: Vec<f64>,
    /// The constraint that fails most on the required workspace.
    pub required_first_failure: Option<String>,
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
    optimizer: Box<dyn Optimizer>,
    /// The next generation to ask for.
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

/// The optimisation study kind.
pub(crate) struct OptimizeKind<'a> {
    study: &'a Study,
    plan: &'a OptimizePlan,
    workspace: WorkspaceSettings,
    required: Option<RequiredTask>,
    /// Evaluations of the whole run (the budget; for the grid, its size).
    total: usize,
    metrics: Vec<Metric>,
    state: Mutex<State>,
}

/// Column names of the evaluations table that are not metrics or parameters.
const HEAD: [&str; 2] = ["eval_id", "generation"];

impl<'a> OptimizeKind<'a> {
    /// The kind of an optimisation study; a required workspace's points
    /// file is read relative to `base_dir`.
    pub fn new(study: &'a Study, base_dir: &Path) -> Result<Self> {
        let plan = study
            .optimize
            .as_ref()
            .ok_or_else(|| Error::Internal("not an optimisation study".into()))?;
        let workspace = study.workspace_settings();
        workspace.validate()?;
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
        if plan.uses(Metric::VolumeInner) && workspace.max_condition.is_some() {
            return Err(Error::invalid(
                "workspace.max_condition",
                crate::numbers::number(workspace.max_condition.unwrap_or_default()),
                "unset when an objective or a constraint names volume_inner: a condition-number limit is not bounded over a box of positions",
            ));
        }
        let required = RequiredTask::load(study, base_dir)?;
        let n = plan.vars.len();
        let optimizer: Box<dyn Optimizer> = match plan.optimizer.algorithm {
            Algorithm::Cmaes | Algorithm::Auto => Box::new(CmaEs::new(
                n,
                plan.optimizer.population,
                plan.optimizer.sigma0,
                plan.optimizer.seed,
            )),
            Algorithm::Nsga2 => Box::new(Nsga2::new(
                n,
                plan.optimizer.population,
                plan.optimizer.seed,
            )),
            Algorithm::Grid => Box::new(Self::grid(plan)),
        };
        let total = match plan.optimizer.algorithm {
            Algorithm::Grid => Self::grid(plan).len(),
            _ => plan.optimizer.evaluations,
        };
        Ok(Self {
            study,
            plan,
            workspace,
            metrics: Self::metric_columns(plan, required.is_some()),
            required,
            total,
            state: Mutex::new(State {
                optimizer,
                next: 0,
                front: Vec::new(),
            }),
        })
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

    /// The metric columns: `stroke` and `stroke_ratio` (model 1),
    /// `footprint`, the required-workspace metrics when the study has one
    /// (`min_strut_distance_required` only when used), `volume` and
    /// `volume_inner` when used.
    fn metric_columns(plan: &OptimizePlan, required: bool) -> Vec<Metric> {
        let mut m = Vec::new();
        if plan.model == Model::Stewart {
            m.extend([Metric::Stroke, Metric::StrokeRatio]);
        }
        m.push(Metric::Footprint);
        if required {
            m.extend([Metric::RequiredCoverage, Metric::ConditionMaxRequired]);
            if plan.uses(Metric::MinStrutDistanceRequired) {
                m.push(Metric::MinStrutDistanceRequired);
            }
        }
        for v in [Metric::Volume, Metric::VolumeInner] {
            if plan.uses(v) {
                m.push(v);
            }
        }
        m
    }

    /// Candidates in generation `g`.
    fn generation_size(&self, g: usize) -> usize {
        let pop = self.plan.optimizer.population;
        self.total.saturating_sub(g * pop).min(pop)
    }

    /// A metric's value in a row (NaN when the design was not evaluated).
    fn value(&self, row: &EvalRow, m: Metric) -> f64 {
        if let Metric::Param(p) = m {
            let cols = param_columns(self.plan.model);
            return cols
                .iter()
                .position(|c| *c == p)
                .and_then(|i| row.params[i])
                .unwrap_or(f64::NAN);
        }
        self.metrics
            .iter()
            .position(|x| *x == m)
            .map_or(f64::NAN, |i| row.metrics[i])
    }

    /// What the optimiser sees of a row: objectives in minimised form.
    fn fitness(&self, row: &EvalRow) -> Fitness {
        Fitness {
            objectives: self
                .plan
                .objectives
                .iter()
                .map(|o| {
                    let v = if row.status == "ok" {
                        self.value(row, o.metric)
                    } else {
                        f64::NAN
                    };
                    // The minimised form is the user's value with the sign flipped for a maximum.
                    o.user_value(v)
                })
                .collect(),
            violation: row.violation,
        }
    }

    /// The design spec of a candidate: the base design with the searched values.
    fn spec(&self, u: &[f64]) -> Result<DesignSpec> {
        let mut spec = self.study.file.design.clone();
        for (k, v) in self.plan.values(u) {
            spec.set(k, v)?;
        }
        Ok(spec)
    }

    /// Evaluates one candidate. Never fails: a design that cannot be built
    /// or evaluated is a row with `status: error` and violation ∞.
    fn evaluate_one(&self, eval_id: usize, generation: usize, u: &[f64]) -> EvalRow {
        let t0 = std::time::Instant::now();
        let mut row = EvalRow {
            eval_id,
            generation,
            u: u.to_vec(),
            params: Vec::new(),
            metrics: vec![f64::NAN; self.metrics.len()],
            required_first_failure: None,
            violations: vec![f64::INFINITY; self.plan.constraints.len()],
            violation: f64::INFINITY,
            feasible: false,
            status: "ok".into(),
            error: None,
            eval_seconds: 0.0,
        };
        let result = self.spec(u).and_then(|spec| {
            let filled = spec.resolved();
            row.params = param_values(&filled, self.plan.model);
            let design = spec.build(None)?;
            self.measure(&design, &filled, &mut row)
        });
        match result {
            Ok(()) => {
                for (i, c) in self.plan.constraints.iter().enumerate() {
                    row.violations[i] = c.violation(self.value(&row, c.metric));
                }
                row.violation = row.violations.iter().sum();
                let objectives_ok = self
                    .plan
                    .objectives
                    .iter()
                    .all(|o| !self.value(&row, o.metric).is_nan());
                row.feasible = row.violation == 0.0 && objectives_ok;
            }
            Err(e) => {
                row.status = "error".into();
                row.error = Some(e.to_string());
            }
        }
        row.eval_seconds = t0.elapsed().as_secs_f64();
        row
    }

    /// Fills the metric columns of a built design.
    fn measure(&self, design: &Design, spec: &DesignSpec, row: &mut EvalRow) -> Result<()> {
        let mut required = None;
        if let Some(task) = &self.required {
            let s = task.evaluate(design, self.plan.uses(Metric::MinStrutDistanceRequired))?;
            row.required_first_failure = Some(s.most_failed().name().into());
            required = Some(s);
        }
        for (i, m) in self.metrics.iter().enumerate() {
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
                Metric::Volume => crate::workspace::volume(design, &self.workspace)?.volume,
                Metric::VolumeInner => {
                    let c = crate::workspace::certify::certify(
                        design,
                        &self.workspace,
                        crate::workspace::certify::KeepBoxes::None,
                        |_, _| {},
                    )?;
                    c.levels.last().map_or(f64::NAN, |l| l.volume_inner)
                }
                Metric::Param(_) => f64::NAN,
            };
        }
        Ok(())
    }

    /// The best so far, as a short text (`best lmax 71.2`), from the
    /// feasible front.
    fn status_text(&self, front: &[Fitness]) -> String {
        match (&self.plan.reference, front.first()) {
            (_, None) => "no feasible design yet".into(),
            (None, Some(f)) => {
                let o = &self.plan.objectives[0];
                format!(
                    "best {} {}",
                    o.metric.name(),
                    fmt6(o.user_value(f.objectives[0]))
                )
            }
            (Some(r), Some(_)) => {
                let pts: Vec<Vec<f64>> = front.iter().map(|f| f.objectives.clone()).collect();
                format!(
                    "front of {}, hypervolume {}",
                    front.len(),
                    fmt6(hypervolume(&pts, r))
                )
            }
        }
    }

    /// The index (into `rows`) of the best design: for one objective the
    /// best feasible; for more, the front's member closest to the ideal
    /// point with each objective scaled to the front's range.
    fn best(&self, rows: &[EvalRow], front: &[usize]) -> Option<usize> {
        let fits: Vec<Fitness> = front.iter().map(|&i| self.fitness(&rows[i])).collect();
        if self.plan.objectives.len() == 1 {
            return (0..front.len())
                .min_by(|&a, &b| feasibility_order(&fits[a], &fits[b]).then(a.cmp(&b)))
                .map(|k| front[k]);
        }
        let k = self.plan.objectives.len();
        let lo: Vec<f64> = (0..k)
            .map(|j| {
                fits.iter()
                    .map(|f| f.objectives[j])
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let hi: Vec<f64> = (0..k)
            .map(|j| {
                fits.iter()
                    .map(|f| f.objectives[j])
                    .fold(f64::NEG_INFINITY, f64::max)
            })
            .collect();
        let dist = |f: &Fitness| -> f64 {
            (0..k)
                .map(|j| {
                    let span = hi[j] - lo[j];
                    if span > 0.0 {
                        ((f.objectives[j] - lo[j]) / span).powi(2)
                    } else {
                        0.0
                    }
                })
                .sum()
        };
        (0..front.len())
            .min_by(|&a, &b| dist(&fits[a]).total_cmp(&dist(&fits[b])).then(a.cmp(&b)))
            .map(|k| front[k])
    }

    /// `best.yaml`: the design file of a row.
    fn best_yaml(&self, row: &EvalRow) -> Result<String> {
        let mut spec = self.spec(&row.u)?.resolved();
        spec.preset = None;
        spec.name = Some(format!("{} best", self.study.file.name));
        let body = serde_yaml::to_string(&spec).map_err(|e| Error::Internal(e.to_string()))?;
        let objectives: Vec<String> = self
            .plan
            .objectives
            .iter()
            .map(|o| format!("{} = {}", o.metric.name(), self.value(row, o.metric)))
            .collect();
        Ok(format!(
            "# The best design of optimisation study {} (evaluation {}, generation {}): {}.\n# A design file: stewart ik|fk|workspace|show --design best.yaml\n{body}",
            self.study.file.name,
            row.eval_id,
            row.generation,
            objectives.join(", ")
        ))
    }

    fn table(&self, name: &str, rows: &[&EvalRow]) -> Table {
        let mut t = Table::new(name);
        t.col(HEAD[0], rows.iter().map(|r| r.eval_id));
        t.col(HEAD[1], rows.iter().map(|r| r.generation));
        for (c, key) in param_columns(self.plan.model).iter().enumerate() {
            t.col(
                *key,
                rows.iter().map(|r| r.params.get(c).copied().flatten()),
            );
        }
        for (c, m) in self.metrics.iter().enumerate() {
            t.col(m.name(), rows.iter().map(|r| r.metrics[c]));
            if *m == Metric::ConditionMaxRequired {
                t.col(
                    "required_first_failure",
                    rows.iter().map(|r| r.required_first_failure.clone()),
                );
            }
        }
        let mut names: Vec<String> = Vec::new();
        for (c, k) in self.plan.constraints.iter().enumerate() {
            let mut name = k.column();
            if names.contains(&name) {
                name = format!("{name}_{c}");
            }
            t.col(name.clone(), rows.iter().map(|r| r.violations[c]));
            names.push(name);
        }
        t.col("violation", rows.iter().map(|r| r.violation));
        t.col("feasible", rows.iter().map(|r| r.feasible));
        t.col("status", rows.iter().map(|r| r.status.as_str()));
        t.col("error", rows.iter().map(|r| r.error.clone()));
        t.col("eval_seconds", rows.iter().map(|r| r.eval_seconds));
        t
    }

    /// Indices of the pareto rows (the non-dominated feasible designs).
    fn front(&self, rows: &[EvalRow]) -> Vec<usize> {
        let fits: Vec<Fitness> = rows.iter().map(|r| self.fitness(r)).collect();
        pareto_set(&fits)
    }
}

/// The best objective (one objective) or the hypervolume of the feasible
/// front (more) after each generation, against evaluations: the
/// convergence curve of evaluations given by generation and fitness.
fn convergence(plan: &OptimizePlan, gens: &[usize], fits: &[Fitness]) -> (Vec<f64>, Vec<f64>) {
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    let mut front: Vec<Fitness> = Vec::new();
    let mut start = 0;
    while start < gens.len() {
        let end = gens[start..]
            .iter()
            .position(|g| *g != gens[start])
            .map_or(gens.len(), |p| start + p);
        front.extend(fits[start..end].iter().cloned());
        let keep = pareto_set(&front);
        front = keep.into_iter().map(|i| front[i].clone()).collect();
        xs.push(end as f64);
        ys.push(match (&plan.reference, front.first()) {
            (_, None) => f64::NAN,
            (None, Some(f)) => plan.objectives[0].user_value(f.objectives[0]),
            (Some(r), Some(_)) => {
                let pts: Vec<Vec<f64>> = front.iter().map(|f| f.objectives.clone()).collect();
                hypervolume(&pts, r)
            }
        });
        start = end;
    }
    (xs, ys)
}

/// Draws the convergence plot and, for two objectives, the Pareto scatter
/// plot of a study's evaluations (generation and fitness of each, in
/// evaluation order) into `dir`; also used to redraw them from the table.
pub(crate) fn draw_plots(
    dir: &Path,
    study: &Study,
    gens: &[usize],
    fits: &[Fitness],
) -> Result<Vec<PathBuf>, crate::output::plot::PlotError> {
    let Some(plan) = &study.optimize else {
        return Ok(Vec::new());
    };
    let (xs, ys) = convergence(plan, gens, fits);
    let objectives: Vec<(String, bool)> = plan
        .objectives
        .iter()
        .map(|o| (o.metric.name().to_string(), o.maximize))
        .collect();
    let scatter = (objectives.len() == 2).then(|| {
        let user = |f: &Fitness| {
            (
                plan.objectives[0].user_value(f.objectives[0]),
                plan.objectives[1].user_value(f.objectives[1]),
            )
        };
        let feasible: Vec<(f64, f64)> = fits.iter().filter(|f| f.feasible()).map(user).collect();
        let mut front: Vec<(f64, f64)> = pareto_set(fits)
            .into_iter()
            .map(|i| user(&fits[i]))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        (feasible, front)
    });
    let title = format!(
        "{} ({}, {} evaluations)",
        study.file.name,
        plan.optimizer.algorithm.name(),
        fits.len()
    );
    crate::output::pictures::optimisation_plots(
        dir,
        &title,
        &objectives,
        &xs,
        &ys,
        scatter.as_ref(),
    )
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

fn fmt6(v: f64) -> String {
    format!("{}", (v * 1e6).round() / 1e6)
}

impl Kind for OptimizeKind<'_> {
    type Row = EvalRow;

    fn name(&self) -> &'static str {
        "optimize"
    }

    fn unit_count(&self) -> usize {
        self.total.div_ceil(self.plan.optimizer.population)
    }

    fn labels(&self) -> (&'static str, &'static str) {
        ("generations", "evaluations")
    }

    fn parallel_units(&self) -> bool {
        false
    }

    fn shardable(&self) -> bool {
        false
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
        let asked = st.optimizer.ask(self.generation_size(unit));
        let same = asked.len() == rows.len()
            && asked.iter().zip(rows).enumerate().all(|(k, (u, r))| {
                r.eval_id == unit * self.plan.optimizer.population + k
                    && r.generation == unit
                    && u.len() == r.u.len()
                    && u.iter().zip(&r.u).all(|(a, b)| a.to_bits() == b.to_bits())
            });
        if !same {
            return Err(format!(
                "the candidates of generation {unit} are not the ones this optimiser draws from its seed (written by another version?); remove the journal to start again"
            ));
        }
        let fits: Vec<Fitness> = rows.iter().map(|r| self.fitness(r)).collect();
        st.optimizer.tell(&fits);
        st.absorb(fits);
        st.next += 1;
        Ok(())
    }

    fn evaluate(&self, unit: usize, ctx: &UnitContext) -> Result<Vec<EvalRow>> {
        let mut st = self
            .state
            .lock()
            .map_err(|_| Error::Internal("the optimiser lock is poisoned".into()))?;
        if unit != st.next {
            return Err(Error::Internal(format!(
                "generation {unit} asked for before generation {}",
                st.next
            )));
        }
        let asked = st.optimizer.ask(self.generation_size(unit));
        let first = unit * self.plan.optimizer.population;
        let rows: Vec<EvalRow> = asked
            .par_iter()
            .enumerate()
            .map(|(k, u)| {
                let r = self.evaluate_one(first + k, unit, u);
                ctx.work(1);
                r
            })
            .collect();
        let fits: Vec<Fitness> = rows.iter().map(|r| self.fitness(r)).collect();
        st.optimizer.tell(&fits);
        st.absorb(fits);
        st.next += 1;
        ctx.status(&self.status_text(&st.front));
        Ok(rows)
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

    fn tables(&self, rows: &[EvalRow]) -> Vec<Table> {
        let all: Vec<&EvalRow> = rows.iter().collect();
        let front: Vec<&EvalRow> = self.front(rows).into_iter().map(|i| &rows[i]).collect();
        vec![
            self.table("evaluations", &all),
            self.table("pareto", &front),
        ]
    }

    fn extra_files(&self, rows: &[EvalRow], dir: &Path) -> Result<Vec<PathBuf>> {
        let front = self.front(rows);
        let path = dir.join("best.yaml");
        match self.best(rows, &front) {
            Some(b) => {
                let text = self.best_yaml(&rows[b])?;
                crate::output::write_atomic(&path, text.as_bytes())
                    .map_err(|e| Error::io("write", &path, e))?;
                Ok(vec![path])
            }
            None => {
                // No feasible design: no best.yaml (an old one would mislead).
                match std::fs::remove_file(&path) {
                    Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                        Err(Error::io("remove", &path, e))
                    }
                    _ => Ok(Vec::new()),
                }
            }
        }
    }

    fn pictures(
        &self,
        rows: &[EvalRow],
        _tables: &[Table],
        dir: &Path,
        _partial: bool,
    ) -> Result<Vec<PathBuf>> {
        let pdir = dir.join("pictures");
        std::fs::create_dir_all(&pdir).map_err(|e| Error::io("create", &pdir, e))?;
        let gens: Vec<usize> = rows.iter().map(|r| r.generation).collect();
        let fits: Vec<Fitness> = rows.iter().map(|r| self.fitness(r)).collect();
        let mut files = draw_plots(&pdir, self.study, &gens, &fits)?;
        let front = self.front(rows);
        if let Some(b) = self.best(rows, &front) {
            let spec = self.spec(&rows[b].u)?;
            let out = &self.study.file.output;
            let design = spec.build(None)?;
            let ev = crate::workspace::Evaluator::new(&design, &self.workspace)?;
            let mut pics = crate::output::pictures::WorkspacePictures::new(
                ev.grid(),
                out.section_axis,
                out.section_value,
            );
            let summary = crate::workspace::evaluate(
                &design,
                &self.workspace,
                |s| {
                    pics.push(s);
                    Ok(())
                },
                |_, _| {},
            )?;
            let bdir = pdir.join("best");
            files.extend(pics.finish(
                &bdir,
                &design,
                &summary,
                &format!("{} best", self.study.file.name),
            )?);
        }
        Ok(files)
    }

    fn summary(&self, rows: &[EvalRow]) -> String {
        use std::fmt::Write;
        let front = self.front(rows);
        let feasible = rows.iter().filter(|r| r.feasible).count();
        let mut s = format!(
            "{} evaluations ({} feasible, {} errors) by {}; ",
            rows.len(),
            feasible,
            rows.iter().filter(|r| r.status != "ok").count(),
            self.plan.optimizer.algorithm.name()
        );
        let front_fits: Vec<Fitness> = front.iter().map(|&i| self.fitness(&rows[i])).collect();
        let _ = writeln!(s, "{}", self.status_text(&front_fits));
        let names: Vec<&str> = self.plan.vars.iter().map(|v| v.name).collect();
        let _ = write!(s, "{:>8}", "eval_id");
        for n in &names {
            let _ = write!(s, " {n:>11}");
        }
        // Objectives that are not searched parameters (those are shown already).
        let shown: Vec<Metric> = self
            .plan
            .objectives
            .iter()
            .map(|o| o.metric)
            .filter(|m| !matches!(m, Metric::Param(p) if names.contains(p)))
            .collect();
        for m in &shown {
            let _ = write!(s, " {:>14}", m.name());
        }
        let _ = writeln!(s);
        let cols = param_columns(self.plan.model);
        // The front by its first objective, best first.
        let mut front = front;
        let first = |i: usize| self.fitness(&rows[i]).objectives[0];
        front.sort_by(|&a, &b| first(a).total_cmp(&first(b)).then(a.cmp(&b)));
        for &i in front.iter().take(20) {
            let r = &rows[i];
            let _ = write!(s, "{:>8}", r.eval_id);
            for n in &names {
                let c = cols.iter().position(|c| c == n).unwrap_or(0);
                let _ = write!(s, " {:>11}", fmt6(r.params[c].unwrap_or(f64::NAN)));
            }
            for m in &shown {
                let _ = write!(s, " {:>14}", fmt6(self.value(r, *m)));
            }
            let _ = writeln!(s);
        }
        if front.len() > 20 {
            let _ = writeln!(s, "… {} more in pareto.parquet", front.len() - 20);
        }
        s
    }
}
