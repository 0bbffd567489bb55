//! The report of an optimisation study: the tables `evaluations` (every
//! design evaluated), `pareto` (the non-dominated feasible designs) and,
//! with statics metrics over the required workspace, `required_worst`
//! (where each is worst, for the pareto designs),
//! `best.yaml`, the convergence and Pareto plots drawn from the
//! evaluations table, and the summary of the front as a text table.

use std::path::{Path, PathBuf};

use super::evaluate::EvalRow;
use super::settings::{Metric, OptimizePlan};
use super::{fmt6, Scoring};
use crate::error::{Error, Result};
use crate::optimize::pareto::{hypervolume, pareto_set};
use crate::optimize::Fitness;
use crate::output::pictures::write_png_and_svg;
use crate::output::plot::{write_line_plot, write_sweep_plot, PlotError, DEFAULT_SIZE};
use crate::study::design_spec::param_columns;
use crate::study::kinds::required_task::required_worst_table;
use crate::study::runner::KindReport;
use crate::study::Study;
use crate::table::Table;

/// The table of every evaluation.
pub(crate) const EVALUATIONS_TABLE: &str = "evaluations";
/// The table of the front.
pub(crate) const PARETO_TABLE: &str = "pareto";
/// Columns of the evaluations table the plots read (with the objectives').
const EVAL_ID: &str = "eval_id";
const GENERATION: &str = "generation";
const VIOLATION: &str = "violation";
const STATUS: &str = "status";

/// The report half of an optimisation study.
pub(crate) struct OptimizeReport<'a> {
    scoring: Scoring<'a>,
}

impl<'a> OptimizeReport<'a> {
    /// The report of an optimisation study.
    pub(crate) fn new(scoring: Scoring<'a>) -> Self {
        Self { scoring }
    }

    /// `best.yaml`: the design file of a row.
    fn best_yaml(&self, row: &EvalRow) -> Result<String> {
        let mut spec = self.scoring.spec(&row.u)?.resolved();
        spec.preset = None;
        spec.name = Some(format!("{} best", self.scoring.study.file.name));
        let body = serde_yaml::to_string(&spec).map_err(|e| Error::Internal(e.to_string()))?;
        let objectives: Vec<String> = self
            .scoring
            .plan
            .objectives
            .iter()
            .map(|o| {
                format!(
                    "{} = {}",
                    o.metric.name(),
                    self.scoring.value(row, o.metric)
                )
            })
            .collect();
        Ok(format!(
            "# The best design of optimisation study {} (evaluation {}, generation {}): {}.\n# A design file: stewart ik|fk|workspace|show --design best.yaml\n{body}",
            self.scoring.study.file.name,
            row.eval_id,
            row.generation,
            objectives.join(", ")
        ))
    }

    fn table(&self, name: &str, rows: &[&EvalRow]) -> Table {
        let mut t = Table::new(name);
        t.col(EVAL_ID, rows.iter().map(|r| r.eval_id));
        t.col(GENERATION, rows.iter().map(|r| r.generation));
        for (c, key) in param_columns(self.scoring.plan.model).iter().enumerate() {
            t.col(
                *key,
                rows.iter().map(|r| r.params.get(c).copied().flatten()),
            );
        }
        for (c, m) in self.scoring.metrics.iter().enumerate() {
            t.col(m.name(), rows.iter().map(|r| r.metrics[c]));
            if *m == Metric::ConditionMaxRequired {
                t.col(
                    "required_first_failure",
                    rows.iter().map(|r| r.required_first_failure.clone()),
                );
            }
        }
        let mut names: Vec<String> = Vec::new();
        for (c, k) in self.scoring.plan.constraints.iter().enumerate() {
            let mut name = k.column();
            if names.contains(&name) {
                name = format!("{name}_{c}");
            }
            t.col(name.clone(), rows.iter().map(|r| r.violations[c]));
            names.push(name);
        }
        t.col(VIOLATION, rows.iter().map(|r| r.violation));
        t.col("feasible", rows.iter().map(|r| r.feasible));
        t.col(STATUS, rows.iter().map(|r| r.status.as_str()));
        t.col("error", rows.iter().map(|r| r.error.clone()));
        t.col("eval_seconds", rows.iter().map(|r| r.eval_seconds));
        t
    }
}

impl KindReport for OptimizeReport<'_> {
    fn page(
        &self,
        study: &Study,
        results: &crate::report::ResultsDir,
    ) -> Result<crate::report::Page> {
        let objectives: Vec<super::page::PageObjective> = self
            .scoring
            .plan
            .objectives
            .iter()
            .map(|o| super::page::PageObjective {
                name: o.metric.name().to_string(),
                maximize: o.maximize,
            })
            .collect();
        let vars: Vec<&str> = self.scoring.plan.vars.iter().map(|v| v.name).collect();
        super::page::page(study, &objectives, &vars, results)
    }

    type Row = EvalRow;

    fn tables(&self, rows: &[EvalRow]) -> Vec<Table> {
        let all: Vec<&EvalRow> = rows.iter().collect();
        let front: Vec<&EvalRow> = self
            .scoring
            .front(rows)
            .into_iter()
            .map(|i| &rows[i])
            .collect();
        let mut tables = vec![
            self.table(EVALUATIONS_TABLE, &all),
            self.table(PARETO_TABLE, &front),
        ];
        if self.scoring.uses_required_statics() {
            tables.push(required_worst_table(
                EVAL_ID,
                front.iter().map(|r| (r.eval_id, &r.required_worst[..])),
            ));
        }
        tables
    }

    fn extra_files(&self, rows: &[EvalRow], dir: &Path) -> Result<Vec<PathBuf>> {
        let front = self.scoring.front(rows);
        let path = dir.join("best.yaml");
        match self.scoring.best(rows, &front) {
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

    fn picture_tables(&self) -> &'static [&'static str] {
        &[EVALUATIONS_TABLE]
    }

    fn pictures(&self, tables: &[Table], dir: &Path, _partial: bool) -> Result<Vec<PathBuf>> {
        let Some(evaluations) = tables.iter().find(|t| t.name == EVALUATIONS_TABLE) else {
            return Ok(Vec::new());
        };
        let pdir = dir.join("pictures");
        std::fs::create_dir_all(&pdir).map_err(|e| Error::io("create", &pdir, e))?;
        let (study, plan) = (self.scoring.study, self.scoring.plan);
        draw_plots(&pdir, study, plan, evaluations)
    }

    fn redraw_unit_pictures(&self, dir: &Path) -> Result<usize> {
        crate::output::pictures::redraw_sections(&dir.join("pictures"))
    }

    fn summary(&self, rows: &[EvalRow]) -> String {
        use std::fmt::Write;
        let front = self.scoring.front(rows);
        let feasible = rows.iter().filter(|r| r.feasible).count();
        let mut s = format!(
            "{} evaluations ({} feasible, {} errors) by {}; ",
            rows.len(),
            feasible,
            rows.iter().filter(|r| r.status != "ok").count(),
            self.scoring.plan.optimizer.algorithm.name()
        );
        let front_fits: Vec<Fitness> = front
            .iter()
            .map(|&i| self.scoring.fitness(&rows[i]))
            .collect();
        let _ = writeln!(s, "{}", self.scoring.status_text(&front_fits));
        let names: Vec<&str> = self.scoring.plan.vars.iter().map(|v| v.name).collect();
        let _ = write!(s, "{:>8}", "eval_id");
        for n in &names {
            let _ = write!(s, " {n:>11}");
        }
        // Objectives that are not searched parameters (those are shown already).
        let shown: Vec<Metric> = self
            .scoring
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
        let cols = param_columns(self.scoring.plan.model);
        // The front by its first objective, best first.
        let mut front = front;
        let first = |i: usize| self.scoring.fitness(&rows[i]).objectives[0];
        front.sort_by(|&a, &b| first(a).total_cmp(&first(b)).then(a.cmp(&b)));
        for &i in front.iter().take(20) {
            let r = &rows[i];
            let _ = write!(s, "{:>8}", r.eval_id);
            for n in &names {
                let c = cols.iter().position(|c| c == n).unwrap_or(0);
                let _ = write!(s, " {:>11}", fmt6(r.params[c].unwrap_or(f64::NAN)));
            }
            for m in &shown {
                let _ = write!(s, " {:>14}", fmt6(self.scoring.value(r, *m)));
            }
            let _ = writeln!(s);
        }
        if front.len() > 20 {
            let _ = writeln!(s, "… {} more in pareto.parquet", front.len() - 20);
        }
        s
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
/// plot into `dir` from the evaluations table (its generation, violation,
/// status and objective columns): the same whether the run just made the
/// table or `stewart plot` read it back.
fn draw_plots(
    dir: &Path,
    study: &Study,
    plan: &OptimizePlan,
    evaluations: &Table,
) -> Result<Vec<PathBuf>> {
    let missing = |c: &str| Error::Table {
        path: dir.join(format!("{EVALUATIONS_TABLE}.parquet")),
        message: format!("the {EVALUATIONS_TABLE} table has no column {c:?} of its type"),
    };
    let gens: Vec<usize> = evaluations
        .unsigned(GENERATION)
        .ok_or_else(|| missing(GENERATION))?
        .iter()
        .map(|g| g.unwrap_or_default() as usize)
        .collect();
    let violation = evaluations
        .f64s(VIOLATION)
        .ok_or_else(|| missing(VIOLATION))?;
    let status = evaluations.texts(STATUS).ok_or_else(|| missing(STATUS))?;
    let n = evaluations.height();
    // An objective's column: its metric's, or its parameter's (NaN when the
    // table has none, as the run's value of a metric it did not measure).
    let objectives: Vec<Vec<f64>> = plan
        .objectives
        .iter()
        .map(|o| {
            evaluations
                .f64s(o.metric.name())
                .unwrap_or_else(|| vec![f64::NAN; n])
        })
        .collect();
    let fits: Vec<Fitness> = (0..n)
        .map(|i| Fitness {
            objectives: plan
                .objectives
                .iter()
                .zip(&objectives)
                .map(|(o, v)| {
                    let ok = status[i].as_deref() == Some("ok");
                    o.user_value(if ok { v[i] } else { f64::NAN })
                })
                .collect(),
            violation: violation[i],
        })
        .collect();
    let (xs, ys) = convergence(plan, &gens, &fits);
    let names: Vec<(String, bool)> = plan
        .objectives
        .iter()
        .map(|o| (o.metric.name().to_string(), o.maximize))
        .collect();
    let scatter = (names.len() == 2).then(|| {
        let user = |f: &Fitness| {
            (
                plan.objectives[0].user_value(f.objectives[0]),
                plan.objectives[1].user_value(f.objectives[1]),
            )
        };
        let feasible: Vec<(f64, f64)> = fits.iter().filter(|f| f.feasible()).map(user).collect();
        let mut front: Vec<(f64, f64)> = pareto_set(&fits)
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
    Ok(optimisation_plots(
        dir,
        &title,
        &names,
        &xs,
        &ys,
        scatter.as_ref(),
    )?)
}

/// The objective pairs of a two-objective optimisation: every feasible
/// design, and the front sorted by the first objective.
pub(crate) type ParetoPoints = (Vec<(f64, f64)>, Vec<(f64, f64)>);

/// The plots of an optimisation, into `dir`: `convergence.{png,svg}` (the
/// best feasible objective, or for several objectives the hypervolume of
/// the feasible front, after each generation, against evaluations) and, for
/// two objectives, `pareto.{png,svg}` (every feasible design as a marker
/// and the front as a line). `objectives` are the names and whether each is
/// maximised; `scatter` holds the feasible designs' and the front's
/// objective pairs.
fn optimisation_plots(
    dir: &Path,
    title: &str,
    objectives: &[(String, bool)],
    evaluations: &[f64],
    curve: &[f64],
    scatter: Option<&ParetoPoints>,
) -> std::result::Result<Vec<PathBuf>, PlotError> {
    let label = match objectives {
        [(name, max)] => format!(
            "best feasible {name} ({})",
            if *max { "maximised" } else { "minimised" }
        ),
        _ => "hypervolume of the feasible front".to_string(),
    };
    let series = vec![(label.clone(), curve.to_vec())];
    let mut out = write_png_and_svg(dir, "convergence", |p, f| {
        write_line_plot(
            p,
            f,
            title,
            "evaluations",
            evaluations,
            &series,
            &label,
            DEFAULT_SIZE,
        )
    })?;
    if let (Some((all, front)), [(a, amax), (b, bmax)]) = (scatter, objectives) {
        // Isolated markers: a NaN between points leaves them unjoined.
        let mut pts = Vec::with_capacity(2 * all.len());
        for &p in all {
            pts.push(p);
            pts.push((f64::NAN, f64::NAN));
        }
        let series = vec![
            ("feasible designs".to_string(), pts),
            ("Pareto front".to_string(), front.clone()),
        ];
        let dir_word = |m: bool| if m { "max" } else { "min" };
        let x = format!("{a} ({})", dir_word(*amax));
        let y = format!("{b} ({})", dir_word(*bmax));
        out.extend(write_png_and_svg(dir, "pareto", |p, f| {
            write_sweep_plot(p, f, &x, &series, &y, title, DEFAULT_SIZE)
        })?);
    }
    Ok(out)
}
