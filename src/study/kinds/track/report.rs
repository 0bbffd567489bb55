//! The report of a tracking study: one row per sample (`track_samples`)
//! and one per run (`track_summary`); pictures, drawn from the samples
//! table: the error plots of each run (Figs. 2–5) and, with `modes_every`,
//! the assembly-mode margin; and the summary as a text table.

use std::ops::Range;
use std::path::{Path, PathBuf};

use super::evaluate::{RunInfo, TrackRun};
use super::settings::TrackSettings;
use crate::error::{Error, Result};
use crate::output::pictures::write_png_and_svg;
use crate::output::plot::{write_error_plot, write_line_plot, PlotError, DEFAULT_SIZE};
use crate::study::runner::KindReport;
use crate::table::Table;
use crate::track::{window_samples, windowed_max, TrackSummary, PLOT_WINDOW_S};

/// The table of every sample of every run.
pub(crate) const SAMPLES_TABLE: &str = "track_samples";
/// The table of one row per run.
pub(crate) const SUMMARY_TABLE: &str = "track_summary";
/// Columns of the samples table the pictures read.
const RUN_ID: &str = "run_id";
const TRAJECTORY: &str = "trajectory";
const SPEED: &str = "speed";
const FORMULATION: &str = "formulation";
const METHOD: &str = "method";
const PREDICTOR: &str = "predictor";
const T: &str = "t";
const REAL_MODES: &str = "real_modes";
const MODE_MARGIN: &str = "mode_margin";

/// The error columns of a tracking sample, in order.
pub(crate) const ERROR_COLUMNS: [&str; 6] = [
    "err_x",
    "err_y",
    "err_z",
    "err_roll_deg",
    "err_pitch_deg",
    "err_yaw_deg",
];

/// The report half of a tracking study.
pub(crate) struct TrackReport<'a> {
    settings: &'a TrackSettings,
}

impl<'a> TrackReport<'a> {
    /// The report of a tracking study.
    pub(crate) fn new(settings: &'a TrackSettings) -> Self {
        Self { settings }
    }
}

impl KindReport for TrackReport<'_> {
    fn page(
        &self,
        study: &crate::study::Study,
        results: &crate::report::ResultsDir,
    ) -> Result<crate::report::Page> {
        super::page::page(study, results)
    }

    type Row = TrackRun;

    fn tables(&self, runs: &[TrackRun]) -> Vec<Table> {
        vec![samples_table(runs), summary_table(runs)]
    }

    fn picture_tables(&self) -> &'static [&'static str] {
        &[SAMPLES_TABLE]
    }

    fn pictures(&self, tables: &[Table], dir: &Path, _partial: bool) -> Result<Vec<PathBuf>> {
        let Some(table) = tables.iter().find(|t| t.name == SAMPLES_TABLE) else {
            return Ok(Vec::new());
        };
        let pdir = dir.join("pictures");
        let samples = Samples::new(table).map_err(|e| Error::Table {
            path: pdir.clone(),
            message: format!("drawing the tracking plots: {e}"),
        })?;
        let mut files = Vec::new();
        let n = samples.run_id.len();
        let mut start = 0;
        while start < n {
            let id = samples.run_id[start];
            let end = (start..n).find(|&i| samples.run_id[i] != id).unwrap_or(n);
            files.extend(self.run_plots(&pdir, &samples, start..end)?);
            start = end;
        }
        Ok(files)
    }

    fn summary(&self, runs: &[TrackRun]) -> String {
        use std::fmt::Write;
        let mut out = format!(
            "{:>4} {:>5} {:>5} {:>4} {:>8} {:<9} {:>10} {:>10} {:>7} {:>8} {:>8} {:>8}\n",
            "run",
            "traj",
            "speed",
            "form",
            "method",
            "predictor",
            "max_pos",
            "max_ang°",
            "mean_it",
            "med_ns",
            "p99_ns",
            "switches"
        );
        for r in runs {
            let (info, s) = (&r.info, &r.summary);
            let (mp, ma) = max_errors(s);
            let _ = writeln!(
                out,
                "{:>4} {:>5} {:>5} {:>4} {:>8} {:<9} {:>10.2e} {:>10.2e} {:>7.2} {:>8} {:>8} {:>8}",
                info.run_id,
                info.trajectory,
                info.speed,
                info.formulation.name(),
                info.method.name(),
                info.predictor.name(),
                mp,
                ma,
                s.mean_iterations,
                s.median_solve_ns,
                s.p99_solve_ns,
                s.branch_switches
            );
        }
        for r in runs {
            if let Some(d) = &r.dynamics {
                let shown =
                    |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| format!("{v:.1}"));
                let _ = writeln!(
                    out,
                    "run {}: dynamic actuator force up to {} N, power up to {} W per actuator, {} W in total",
                    r.info.run_id,
                    shown(d.force_max_n()),
                    shown(d.power_max_w()),
                    shown(d.power_total_max_w())
                );
            }
        }
        out
    }
}

impl TrackReport<'_> {
    /// The pictures of one run (the samples `rows` of the table) into
    /// `dir`: the error plots ([`track_plots`], windowed over
    /// [`PLOT_WINDOW_S`] at the study's sampling period) and, when the
    /// assembly modes were counted, the margin plot ([`margin_plot`]).
    fn run_plots(&self, dir: &Path, s: &Samples, rows: Range<usize>) -> Result<Vec<PathBuf>> {
        let i0 = rows.start;
        let run_id = s.run_id[i0].unwrap_or_default();
        std::fs::create_dir_all(dir).map_err(|e| Error::io("create", dir, e))?;
        let stem = format!("run_{run_id}");
        let text = |c: usize| s.names[c][i0].as_deref().unwrap_or("");
        let title = title(
            text(0),
            s.speed[i0].unwrap_or(f64::NAN),
            text(2),
            text(1),
            text(3),
        );
        let value = |v: Option<f64>| v.unwrap_or(f64::NAN);
        let errors: Vec<[f64; 6]> = rows
            .clone()
            .map(|i| std::array::from_fn(|k| value(s.errors[k][i])))
            .collect();
        let w = windowed_max(
            &errors,
            window_samples(PLOT_WINDOW_S, self.settings.period_s),
        );
        let t: Vec<f64> = rows.clone().map(|i| value(s.t[i])).collect();
        let mut files = track_plots(dir, &stem, &title, &t, &w)?;
        // The modes, at the samples where they were counted.
        let counted: Vec<usize> = rows.filter(|&i| s.real_modes[i].is_some()).collect();
        if !counted.is_empty() {
            let mt: Vec<f64> = counted.iter().map(|&i| value(s.t[i])).collect();
            let margin: Vec<f64> = counted.iter().map(|&i| value(s.mode_margin[i])).collect();
            let count: Vec<f64> = counted
                .iter()
                .map(|&i| s.real_modes[i].unwrap_or_default() as f64)
                .collect();
            files.extend(margin_plot(dir, &stem, &title, &mt, &margin, &count)?);
        }
        Ok(files)
    }
}

/// The columns of a samples table the pictures read.
struct Samples<'t> {
    run_id: Vec<Option<u64>>,
    t: &'t [Option<f64>],
    speed: &'t [Option<f64>],
    /// Trajectory, formulation, method and predictor.
    names: [&'t [Option<String>]; 4],
    errors: [&'t [Option<f64>]; 6],
    /// Empty (no modes) in a table without the modes columns.
    real_modes: Vec<Option<u64>>,
    mode_margin: Vec<Option<f64>>,
}

impl<'t> Samples<'t> {
    fn new(table: &'t Table) -> std::result::Result<Self, String> {
        let missing =
            |c: &str| format!("the {SAMPLES_TABLE} table has no column {c:?} of its type");
        let floats = |c: &str| table.floats(c).ok_or_else(|| missing(c));
        let texts = |c: &str| table.texts(c).ok_or_else(|| missing(c));
        let mut errors: [&[Option<f64>]; 6] = [&[]; 6];
        for (slot, c) in errors.iter_mut().zip(ERROR_COLUMNS) {
            *slot = floats(c)?;
        }
        let n = table.height();
        Ok(Self {
            run_id: table.unsigned(RUN_ID).ok_or_else(|| missing(RUN_ID))?,
            t: floats(T)?,
            speed: floats(SPEED)?,
            names: [
                texts(TRAJECTORY)?,
                texts(FORMULATION)?,
                texts(METHOD)?,
                texts(PREDICTOR)?,
            ],
            errors,
            real_modes: table.unsigned(REAL_MODES).unwrap_or_else(|| vec![None; n]),
            mode_margin: table
                .floats(MODE_MARGIN)
                .map_or_else(|| vec![None; n], <[_]>::to_vec),
        })
    }
}

/// A run's largest position error and largest angle error (degrees).
pub(crate) fn max_errors(s: &TrackSummary) -> (f64, f64) {
    (
        s.max_error[..3].iter().cloned().fold(0.0, f64::max),
        s.max_error[3..].iter().cloned().fold(0.0, f64::max),
    )
}

/// The title of a run's plots from its names (as the tables store them).
pub(crate) fn title(
    trajectory: &str,
    speed: f64,
    method: &str,
    formulation: &str,
    predictor: &str,
) -> String {
    format!(
        "movement {trajectory}, ×{speed}, {} + {}, predictor {predictor}",
        method.to_uppercase(),
        formulation.to_uppercase()
    )
}

/// The run-description columns shared by both tables.
fn info_columns<'r>(t: &mut Table, infos: impl Iterator<Item = &'r RunInfo> + Clone) {
    t.col(RUN_ID, infos.clone().map(|i| i.run_id));
    t.col("design_id", infos.clone().map(|i| i.design_id));
    t.col(TRAJECTORY, infos.clone().map(|i| i.trajectory.as_str()));
    t.col(SPEED, infos.clone().map(|i| i.speed));
    t.col(FORMULATION, infos.clone().map(|i| i.formulation.name()));
    t.col(METHOD, infos.clone().map(|i| i.method.name()));
    t.col(PREDICTOR, infos.map(|i| i.predictor.name()));
}

/// `track_samples`: one row per sample of every run.
fn samples_table(runs: &[TrackRun]) -> Table {
    let samples = || runs.iter().flat_map(|r| r.samples.iter());
    let mut t = Table::new(SAMPLES_TABLE);
    info_columns(
        &mut t,
        runs.iter()
            .flat_map(|r| std::iter::repeat_n(&r.info, r.samples.len())),
    );
    t.col(T, samples().map(|s| s.t));
    t.col("iterations", samples().map(|s| s.iterations));
    t.col("objective", samples().map(|s| s.objective));
    t.col("converged", samples().map(|s| s.converged));
    t.col("off_branch", samples().map(|s| s.off_branch));
    t.col("reachable", samples().map(|s| s.reachable));
    for (k, name) in ERROR_COLUMNS.iter().enumerate() {
        t.col(*name, samples().map(|s| s.error[k]));
    }
    t.col("solve_ns", samples().map(|s| s.solve_ns));
    // The modes, at the samples where they were computed.
    let mut real = Vec::new();
    let mut margin = Vec::new();
    for r in runs {
        let mut at = vec![None; r.samples.len()];
        for (k, &i) in r.modes.index.iter().enumerate() {
            at[i] = Some((r.modes.real[k] as u32, r.modes.margin[k]));
        }
        real.extend(at.iter().map(|m| m.map(|m| m.0)));
        margin.extend(at.iter().map(|m| m.and_then(|m| m.1)));
    }
    t.col(REAL_MODES, real);
    t.col(MODE_MARGIN, margin);
    if runs.iter().any(|r| r.dynamics.is_some()) {
        dynamics_columns(&mut t, runs);
    }
    t
}

/// The dynamic columns of `track_samples` (every run with a load with an
/// inertia; null for the others and at singular poses): the actuator
/// forces `force_1_n..force_6_n`, the powers `power_1_w..power_6_w` and
/// `power_total_w`.
fn dynamics_columns(t: &mut Table, runs: &[TrackRun]) {
    let per_sample = || {
        runs.iter().flat_map(|r| {
            (0..r.samples.len()).map(move |i| {
                r.dynamics
                    .as_ref()
                    .and_then(|d| d.samples.get(i).copied().flatten())
            })
        })
    };
    for k in 0..6 {
        t.col(
            format!("force_{}_n", k + 1),
            per_sample().map(|d| d.map(|d| d.force_n[k])),
        );
    }
    for k in 0..6 {
        t.col(
            format!("power_{}_w", k + 1),
            per_sample().map(|d| d.map(|d| d.power_w[k])),
        );
    }
    t.col(
        "power_total_w",
        per_sample().map(|d| d.map(|d| d.power_total_w)),
    );
}

/// `track_summary`: one row per run.
fn summary_table(runs: &[TrackRun]) -> Table {
    let s = || runs.iter().map(|r| &r.summary);
    let mut t = Table::new(SUMMARY_TABLE);
    info_columns(&mut t, runs.iter().map(|r| &r.info));
    t.col("samples", s().map(|s| s.samples));
    t.col("converged_samples", s().map(|s| s.converged));
    for (k, name) in ERROR_COLUMNS.iter().enumerate() {
        t.col(format!("max_{name}"), s().map(|s| s.max_error[k]));
    }
    t.col("mean_iterations", s().map(|s| s.mean_iterations));
    t.col("max_iterations", s().map(|s| s.max_iterations));
    t.col("median_solve_ns", s().map(|s| s.median_solve_ns));
    t.col("p99_solve_ns", s().map(|s| s.p99_solve_ns));
    t.col("branch_switches", s().map(|s| s.branch_switches));
    t.col("off_branch_samples", s().map(|s| s.off_branch_samples));
    t.col("unreachable_samples", s().map(|s| s.unreachable_samples));
    t.col(
        "mode_count_changes",
        runs.iter().map(|r| {
            r.modes
                .changes
                .iter()
                .map(|(t, a, b)| format!("t={t:.3}: {a}→{b}"))
                .collect::<Vec<_>>()
                .join("; ")
        }),
    );
    t.col(
        "min_mode_margin",
        runs.iter()
            .map(|r| r.modes.margin.iter().flatten().cloned().reduce(f64::min)),
    );
    t.col(
        "switches",
        s().map(|s| {
            s.switches
                .iter()
                .map(|w| {
                    let p = w.true_pose;
                    format!(
                        "t={:.3} at ({:.4}, {:.4}, {:.4}, {:.3}°, {:.3}°, {:.3}°)",
                        w.t, p.x, p.y, p.z, p.roll, p.pitch, p.yaw
                    )
                })
                .collect::<Vec<_>>()
                .join("; ")
        }),
    );
    if runs.iter().any(|r| r.dynamics.is_some()) {
        let d = || runs.iter().map(|r| r.dynamics.as_ref());
        t.col(
            "force_dynamic_max_n",
            d().map(|d| d.and_then(|d| d.force_max_n())),
        );
        t.col("power_max_w", d().map(|d| d.and_then(|d| d.power_max_w())));
        t.col(
            "power_total_max_w",
            d().map(|d| d.and_then(|d| d.power_total_max_w())),
        );
    }
    t
}

/// Error plots of one tracking run (Figs. 2–5): the largest absolute error
/// of the last `window` samples, angles (degrees) and coordinates separately.
pub(crate) fn track_plots(
    dir: &Path,
    stem: &str,
    title: &str,
    t: &[f64],
    windowed: &[[f64; 6]],
) -> std::result::Result<Vec<PathBuf>, PlotError> {
    let mut out = Vec::new();
    let names = ["x", "y", "z", "α (roll)", "β (pitch)", "γ (yaw)"];
    for (kind, range, ylab) in [
        (
            "angles",
            3..6,
            "absolute angle error, degrees (max of last 100 ms)",
        ),
        (
            "coordinates",
            0..3,
            "absolute coordinate error (max of last 100 ms)",
        ),
    ] {
        let series: Vec<(String, Vec<f64>)> = range
            .map(|c| {
                (
                    names[c].to_string(),
                    windowed.iter().map(|e| e[c]).collect(),
                )
            })
            .collect();
        let full_title = format!("{title}: {kind}");
        let kind_stem = format!("{stem}_{kind}");
        out.extend(write_png_and_svg(dir, &kind_stem, |p, format| {
            write_error_plot(p, format, &full_title, t, &series, ylab, DEFAULT_SIZE)
        })?);
    }
    Ok(out)
}

/// The assembly-mode margin of a tracking run against time (distance from
/// the true pose to the nearest other real assembly mode), and the number
/// of real modes.
pub(crate) fn margin_plot(
    dir: &Path,
    stem: &str,
    title: &str,
    t: &[f64],
    margin: &[f64],
    count: &[f64],
) -> std::result::Result<Vec<PathBuf>, PlotError> {
    let series = vec![
        (
            "margin to the nearest other mode".to_string(),
            margin.to_vec(),
        ),
        ("real assembly modes".to_string(), count.to_vec()),
    ];
    let full = format!("{title}: assembly modes");
    let (x_label, y_label) = (
        "time t [s]",
        "margin (length + angle × platform radius) / count",
    );
    write_png_and_svg(dir, &format!("{stem}_modes"), |p, format| {
        write_line_plot(p, format, &full, x_label, t, &series, y_label, DEFAULT_SIZE)
    })
}
