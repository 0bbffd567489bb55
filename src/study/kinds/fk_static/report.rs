//! The report of a static FK comparison: one row per solve (`fk_static`)
//! and one per formulation × method × start (`fk_static_summary`, over all
//! units), and the summary as a text table. It draws no pictures.

use serde::Serialize;

use super::evaluate::FkStaticRow;
use crate::study::runner::KindReport;
use crate::table::Table;

/// The report half of a static FK comparison.
pub(crate) struct FkStaticReport;

impl KindReport for FkStaticReport {
    fn page(
        &self,
        study: &crate::study::Study,
        results: &crate::report::ResultsDir,
    ) -> crate::error::Result<crate::report::Page> {
        super::page::page(study, results)
    }

    type Row = FkStaticRow;

    fn tables(&self, rows: &[FkStaticRow]) -> Vec<Table> {
        let mut t = Table::new("fk_static");
        t.col("design_id", rows.iter().map(|r| r.design_id));
        t.col("pose_id", rows.iter().map(|r| r.pose_id));
        t.col("formulation", rows.iter().map(|r| r.formulation.as_str()));
        t.col("method", rows.iter().map(|r| r.method.as_str()));
        t.col("start", rows.iter().map(|r| r.start.as_str()));
        t.col("status", rows.iter().map(|r| r.status.as_str()));
        t.col("converged", rows.iter().map(|r| r.converged));
        t.col("iterations", rows.iter().map(|r| r.iterations));
        t.col("solve_ns", rows.iter().map(|r| r.solve_ns));
        t.col("objective", rows.iter().map(|r| r.objective));
        t.col("position_error", rows.iter().map(|r| r.position_error));
        t.col("angle_error_deg", rows.iter().map(|r| r.angle_error_deg));
        t.col("wrong_mode", rows.iter().map(|r| r.wrong_mode));
        let sum = summarise(rows);
        let mut s = Table::new("fk_static_summary");
        s.col("formulation", sum.iter().map(|s| s.formulation.as_str()));
        s.col("method", sum.iter().map(|s| s.method.as_str()));
        s.col("start", sum.iter().map(|s| s.start.as_str()));
        s.col("solves", sum.iter().map(|s| s.solves));
        s.col("success_rate", sum.iter().map(|s| s.success_rate));
        s.col("wrong_mode_rate", sum.iter().map(|s| s.wrong_mode_rate));
        s.col("median_iterations", sum.iter().map(|s| s.median_iterations));
        s.col("p99_iterations", sum.iter().map(|s| s.p99_iterations));
        s.col("median_us", sum.iter().map(|s| s.median_us));
        s.col("p99_us", sum.iter().map(|s| s.p99_us));
        s.col(
            "max_position_error",
            sum.iter().map(|s| s.max_position_error),
        );
        s.col(
            "max_angle_error_deg",
            sum.iter().map(|s| s.max_angle_error_deg),
        );
        vec![t, s]
    }

    fn summary(&self, rows: &[FkStaticRow]) -> String {
        use std::fmt::Write;
        let mut out = format!(
            "{:<4} {:<13} {:<9} {:>6} {:>8} {:>8} {:>8} {:>8} {:>10} {:>10} {:>10} {:>10}\n",
            "form",
            "method",
            "start",
            "solves",
            "success",
            "wrong",
            "med_it",
            "p99_it",
            "med_us",
            "p99_us",
            "max_pos",
            "max_ang°"
        );
        for s in summarise(rows) {
            let _ = writeln!(
                out,
                "{:<4} {:<13} {:<9} {:>6} {:>7.1}% {:>7.1}% {:>8.0} {:>8.0} {:>10.2} {:>10.2} {:>10.1e} {:>10.1e}",
                s.formulation,
                s.method,
                s.start,
                s.solves,
                100.0 * s.success_rate,
                100.0 * s.wrong_mode_rate,
                s.median_iterations,
                s.p99_iterations,
                s.median_us,
                s.p99_us,
                s.max_position_error,
                s.max_angle_error_deg
            );
        }
        out
    }
}

/// One summary row per formulation × method × start.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct FkStaticSummary {
    /// Formulation.
    pub formulation: String,
    /// Method.
    pub method: String,
    /// `home` or `perturbed`.
    pub start: String,
    /// Solves.
    pub solves: usize,
    /// Converged to the true pose (error ≤ 1e-6).
    pub success_rate: f64,
    /// Converged to another assembly mode.
    pub wrong_mode_rate: f64,
    /// Median iterations of converged solves.
    pub median_iterations: f64,
    /// 99th percentile iterations of converged solves.
    pub p99_iterations: f64,
    /// Median solve time of converged solves, µs.
    pub median_us: f64,
    /// 99th percentile solve time of converged solves, µs.
    pub p99_us: f64,
    /// Largest position error of the successful solves.
    pub max_position_error: f64,
    /// Largest angle error of the successful solves, degrees.
    pub max_angle_error_deg: f64,
}

fn quantile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let i = ((v.len() - 1) as f64 * q).round() as usize;
    v[i]
}

/// Summarises rows per formulation × method × start (in first-seen order).
pub(crate) fn summarise(rows: &[FkStaticRow]) -> Vec<FkStaticSummary> {
    let mut keys: Vec<(String, String, String)> = Vec::new();
    for r in rows {
        let k = (r.formulation.clone(), r.method.clone(), r.start.clone());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.sort();
    keys.into_iter()
        .map(|(f, m, st)| {
            let sel: Vec<&FkStaticRow> = rows
                .iter()
                .filter(|r| r.formulation == f && r.method == m && r.start == st)
                .collect();
            let ok: Vec<&&FkStaticRow> = sel
                .iter()
                .filter(|r| r.converged && !r.wrong_mode)
                .collect();
            let conv: Vec<&&FkStaticRow> = sel.iter().filter(|r| r.converged).collect();
            let mut it: Vec<f64> = conv.iter().map(|r| r.iterations as f64).collect();
            let mut us: Vec<f64> = conv.iter().map(|r| r.solve_ns as f64 / 1000.0).collect();
            let n = sel.len().max(1) as f64;
            FkStaticSummary {
                formulation: f,
                method: m,
                start: st,
                solves: sel.len(),
                success_rate: ok.len() as f64 / n,
                wrong_mode_rate: sel.iter().filter(|r| r.wrong_mode).count() as f64 / n,
                median_iterations: quantile(&mut it.clone(), 0.5),
                p99_iterations: quantile(&mut it, 0.99),
                median_us: quantile(&mut us.clone(), 0.5),
                p99_us: quantile(&mut us, 0.99),
                max_position_error: ok.iter().map(|r| r.position_error).fold(0.0, f64::max),
                max_angle_error_deg: ok.iter().map(|r| r.angle_error_deg).fold(0.0, f64::max),
            }
        })
        .collect()
}
