//! Optimisation studies (`kind: optimize`): one work unit per generation
//! of candidate designs. A generation's candidates come from the optimiser
//! (`crate::optimize`) on the unit box, are mapped onto the `search`
//! ranges, evaluated in parallel (each design's metrics, constraint
//! violations and feasibility), journaled, and told back. Generations run
//! one after the other; on resume the journaled generations are replayed
//! into the optimiser (their candidates regenerated from the seed and
//! checked against the journal bit for bit), so a resumed run ends with
//! the same tables as an uninterrupted one, whatever the thread count.
//!
//! Tables: `evaluations` (every design evaluated), `pareto` (the
//! non-dominated feasible designs; for one objective, the best) and, when
//! a metric is a statics figure over the required workspace,
//! `required_worst` (for each pareto design, the pose where each such
//! figure is worst). Files:
//! `best.yaml` (a design file of the best design: for one objective the
//! best feasible, for more the front's design closest to the ideal point
//! in objectives scaled to the front's range), the convergence plot, the
//! Pareto scatter plot (two objectives) and the best design's workspace
//! section pictures.

pub(crate) mod evaluate;
pub(crate) mod page;
pub(crate) mod report;
pub mod settings;

use std::path::Path;

pub(crate) use evaluate::EvalRow;
pub use settings::OptimizeSettings;

use super::StudyKindDef;
use crate::error::Result;
use crate::optimize::pareto::{hypervolume, pareto_set};
use crate::optimize::{feasibility_order, Fitness};
use crate::study::design_spec::param_columns;
use crate::study::{DesignPoint, DesignSpec, Model, Study, StudyFileSchema};
use settings::{Domain, Metric, OptimizePlan};

/// The optimisation study kind.
pub(crate) struct OptimizeStudy;

impl StudyKindDef for OptimizeStudy {
    type Settings = OptimizeSettings;
    type Row = EvalRow;
    type Evaluation<'a> = evaluate::OptimizeEvaluation<'a>;
    type Report<'a> = report::OptimizeReport<'a>;
    const SECTIONS: &'static [&'static str] = settings::SECTIONS;
    const MERGES_SHARES: bool = true;

    fn settings(file: &StudyFileSchema, src: &str) -> Result<Self::Settings> {
        OptimizeSettings::from_file(file, src)
    }

    /// An optimisation has no list of designs: its base design.
    fn designs(
        file: &StudyFileSchema,
        _src: &str,
        _settings: &Self::Settings,
    ) -> Result<Vec<DesignPoint>> {
        Ok(vec![DesignPoint {
            design_id: 0,
            values: Vec::new(),
            spec: file.design.clone(),
            invalid: None,
        }])
    }

    fn units(_study: &Study, settings: &Self::Settings) -> usize {
        evaluate::generations(&settings.plan)
    }

    fn evaluation<'a>(
        study: &'a Study,
        settings: &'a Self::Settings,
        base_dir: &Path,
    ) -> Result<Self::Evaluation<'a>> {
        evaluate::OptimizeEvaluation::new(study, settings, base_dir)
    }

    fn report<'a>(study: &'a Study, settings: &'a Self::Settings) -> Self::Report<'a> {
        report::OptimizeReport::new(Scoring::new(study, settings))
    }

    fn description(study: &Study, settings: &Self::Settings, units: usize) -> String {
        let plan = &settings.plan;
        format!(
            "optimize study \"{}\", {} searched parameters, {} evaluations in {units} generations",
            study.file.name,
            plan.vars.len(),
            plan.optimizer.evaluations,
        )
    }

    /// The search space: each parameter's bounds, then the objectives,
    /// constraints and budget.
    fn expansion(_study: &Study, settings: &Self::Settings) -> String {
        use std::fmt::Write;
        let plan = &settings.plan;
        let mut s = format!(
            "{:>14} {:>12} {:>12}  values\n",
            "parameter", "lower", "upper"
        );
        for v in &plan.vars {
            let (lo, hi) = v.domain.bounds();
            let kind = match &v.domain {
                Domain::Range(..) => "range".to_string(),
                Domain::Choices(c) => format!("{} choices", c.len()),
            };
            let _ = writeln!(s, "{:>14} {lo:>12} {hi:>12}  {kind}", v.name);
        }
        let objectives: Vec<String> = plan.objectives.iter().map(|o| o.label()).collect();
        let _ = writeln!(
            s,
            "{}; {} constraints; {} with {} evaluations, {} per generation",
            objectives.join(", "),
            plan.constraints.len(),
            plan.optimizer.algorithm.name(),
            plan.optimizer.evaluations,
            plan.population
        );
        s
    }
}

/// How the rows of an optimisation are read and ranked, shared by its
/// evaluation (which tells the optimiser) and its report: the metric
/// columns, each row's values and fitness, the front and the best design.
pub(crate) struct Scoring<'a> {
    study: &'a Study,
    plan: &'a OptimizePlan,
    /// The metric columns of the rows (see [`metric_columns`]).
    metrics: Vec<Metric>,
}

impl<'a> Scoring<'a> {
    /// The scoring of an optimisation study.
    fn new(study: &'a Study, settings: &'a OptimizeSettings) -> Self {
        let plan = &settings.plan;
        Self {
            study,
            plan,
            metrics: metric_columns(plan, settings.required.is_some()),
        }
    }

    /// A metric's value in a row (NaN when the design was not evaluated).
    pub(crate) fn value(&self, row: &EvalRow, m: Metric) -> f64 {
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

    /// Whether a metric is a statics figure over the required workspace
    /// (then the report has the table `required_worst`).
    pub(crate) fn uses_required_statics(&self) -> bool {
        self.metrics
            .iter()
            .any(|m| matches!(m, Metric::Required(_)))
    }

    /// What the optimiser sees of a row: objectives in minimised form.
    pub(crate) fn fitness(&self, row: &EvalRow) -> Fitness {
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
    pub(crate) fn spec(&self, u: &[f64]) -> Result<DesignSpec> {
        let mut spec = self.study.file.design.clone();
        for (k, v) in self.plan.values(u) {
            spec.set(k, v)?;
        }
        Ok(spec)
    }

    /// The best so far, as a short text (`best lmax 71.2`), from the
    /// feasible front.
    pub(crate) fn status_text(&self, front: &[Fitness]) -> String {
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
    pub(crate) fn best(&self, rows: &[EvalRow], front: &[usize]) -> Option<usize> {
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

    /// Indices of the pareto rows (the non-dominated feasible designs).
    pub(crate) fn front(&self, rows: &[EvalRow]) -> Vec<usize> {
        let fits: Vec<Fitness> = rows.iter().map(|r| self.fitness(r)).collect();
        pareto_set(&fits)
    }
}

/// The metric columns: `stroke` and `stroke_ratio` (model 1),
/// `footprint`, the required-workspace metrics when the study has one
/// (`min_strut_distance_required` and the statics figures over it only
/// when used), `volume` and `volume_inner` when used.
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
    for f in crate::statics::Figure::ALL {
        if plan.uses(Metric::Required(f)) {
            m.push(Metric::Required(f));
        }
    }
    for v in [Metric::Volume, Metric::VolumeInner] {
        if plan.uses(v) {
            m.push(v);
        }
    }
    m
}

/// A number rounded to 6 decimals, for a terminal.
fn fmt6(v: f64) -> String {
    format!("{}", (v * 1e6).round() / 1e6)
}
