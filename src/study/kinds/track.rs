//! Tracking studies (paper §4, dynamic conditions): a work unit is one run,
//! a design × trajectory × speed × formulation × method × predictor, in
//! that order (the last fastest). Runs are evaluated one after the other so
//! that their solve times are not disturbed by each other. Tables: one row
//! per sample (`track_samples`) and one per run (`track_summary`);
//! pictures: the error plots of each run and, with `modes_every`, the
//! assembly-mode margin.
//!
//! Reading a user trajectory CSV named in the study is its only file input.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::fk::{FkSettings, Formulation, Method};
use crate::geometry::{Design, Joints};
use crate::study::runner::{Kind, UnitContext};
use crate::study::Study;
use crate::table::Table;
use crate::track::{Predictor, TrackConfig, TrackSample, TrackSummary, Trajectory};

/// The `track:` section of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackSettings {
    /// Trajectories: `A` (eq. 11), `B` (eq. 12), or a CSV file of timed
    /// poses (`t,x,y,z,roll,pitch,yaw`, path relative to the study file).
    pub trajectories: Vec<String>,
    /// Speed factors k: the same motion in 4/k s at the same period.
    pub speeds: Vec<f64>,
    /// Predictors (eq. 15): none, linear, damped, midpoint.
    pub predictors: Vec<Predictor>,
    /// Formulations.
    pub formulations: Vec<Formulation>,
    /// Methods.
    pub methods: Vec<Method>,
    /// Sampling period, seconds (2 ms: 500 Hz).
    pub period_s: f64,
    /// Every this many samples, count all real assembly modes of the true
    /// pose's strut lengths (polynomial homotopy) and the distance to the
    /// nearest other one, the assembly-mode margin (0: off).
    pub modes_every: usize,
    /// The most samples the whole study may have (every run's samples are
    /// rows of `track_samples`); more is refused before any work, with the
    /// estimate (raise it to allow more).
    pub max_samples: u64,
}

/// Default [`TrackSettings::max_samples`]: 20 million rows of `track_samples`.
pub const DEFAULT_MAX_SAMPLES: u64 = 20_000_000;

impl Default for TrackSettings {
    fn default() -> Self {
        Self {
            trajectories: vec!["A".into()],
            speeds: vec![1.0],
            predictors: vec![Predictor::None],
            formulations: vec![Formulation::F3],
            methods: vec![Method::Nr],
            period_s: 0.002,
            modes_every: 0,
            max_samples: DEFAULT_MAX_SAMPLES,
        }
    }
}

impl TrackSettings {
    /// Checks every value.
    pub fn validate(&self) -> Result<()> {
        for (k, empty) in [
            ("trajectories", self.trajectories.is_empty()),
            ("speeds", self.speeds.is_empty()),
            ("predictors", self.predictors.is_empty()),
            ("formulations", self.formulations.is_empty()),
            ("methods", self.methods.is_empty()),
        ] {
            if empty {
                return Err(Error::invalid(k, "[]", "at least one entry"));
            }
        }
        for (i, s) in self.speeds.iter().enumerate() {
            if !(s.is_finite() && *s > 0.0 && *s <= 1000.0) {
                return Err(Error::invalid(format!("speeds[{i}]"), s, "(0, 1000]"));
            }
        }
        if !(self.period_s.is_finite() && self.period_s > 0.0 && self.period_s <= 1.0) {
            return Err(Error::invalid("period_s", self.period_s, "(0, 1] seconds"));
        }
        Ok(())
    }
}

/// The assembly modes along a run, at every `modes_every`-th sample.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub(crate) struct ModesAlong {
    /// Sample index (into the run's samples).
    pub index: Vec<usize>,
    /// Number of real assembly modes.
    pub real: Vec<usize>,
    /// Distance from the true pose to the nearest other real mode: position
    /// distance plus rotation angle × platform radius (`None`: no other mode).
    pub margin: Vec<Option<f64>>,
    /// The instants where the number of real modes changes (the paper's
    /// division points), as (t, count before, count after).
    pub changes: Vec<(f64, usize, usize)>,
    /// Evaluations that were flagged deficient or degenerate.
    pub deficient: usize,
}

/// Counts the real assembly modes at every `every`-th sample of a run and
/// the margin from the true pose to the nearest other one.
pub(crate) fn modes_along(
    base: &Joints,
    platform: &Joints,
    cfg: &TrackConfig,
    samples: &[TrackSample],
    every: usize,
) -> Result<ModesAlong> {
    use crate::fk_all::{HomotopyOptions, PreparedDesign};
    use rayon::prelude::*;
    let mut out = ModesAlong::default();
    if every == 0 {
        return Ok(out);
    }
    let radius = crate::fk::platform_radius(platform);
    // One preparation for the whole run: every sample only moves the lengths.
    let design = PreparedDesign::new(base, platform)
        .map_err(|e| Error::Unsupported(format!("assembly modes: {e}")))?;
    let t0 = cfg.trajectory.start_time();
    let picked: Vec<(usize, &TrackSample)> = samples
        .iter()
        .enumerate()
        .filter(|(i, _)| i % every == 0)
        .collect();
    // Samples are independent: solved in parallel, collected in order.
    let solved: Vec<(usize, f64, usize, bool, Option<f64>)> = picked
        .par_iter()
        .map(|&(i, s)| {
            let truth = cfg.trajectory.pose_at(t0 + cfg.speed * s.t).to_pose();
            let lengths = crate::fk::strut_lengths(base, platform, &truth);
            let all = design
                .solve(&lengths, &HomotopyOptions::default())
                .map_err(|e| Error::Unsupported(format!("assembly modes at t = {}: {e}", s.t)))?;
            let margin = crate::fk_all::mode_margin(&all, &truth, radius);
            Ok((i, s.t, all.real, all.deficient || all.degenerate, margin))
        })
        .collect::<Result<_>>()?;
    for (i, t, real, flagged, margin) in solved {
        if flagged {
            out.deficient += 1;
        }
        if let Some(&prev) = out.real.last() {
            if prev != real {
                out.changes.push((t, prev, real));
            }
        }
        out.index.push(i);
        out.real.push(real);
        out.margin.push(margin);
    }
    Ok(out)
}

/// One tracking run's description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct RunInfo {
    /// Run id, in expansion order.
    pub run_id: usize,
    /// Design id in the study.
    pub design_id: usize,
    /// Trajectory name.
    pub trajectory: String,
    /// Speed factor.
    pub speed: f64,
    /// Formulation.
    pub formulation: Formulation,
    /// Method.
    pub method: Method,
    /// Predictor.
    pub predictor: Predictor,
}

/// Resolves a trajectory name: `A`, `B`, or a CSV file relative to `base_dir`.
pub fn trajectory(name: &str, base_dir: &std::path::Path) -> Result<Trajectory> {
    match name {
        "A" | "a" => Ok(Trajectory::a()),
        "B" | "b" => Ok(Trajectory::b()),
        path => {
            let p = base_dir.join(path);
            let text = std::fs::read_to_string(&p).map_err(|e| {
                Error::invalid(
                    "trajectories",
                    path,
                    format!("A, B or a readable CSV file ({e})"),
                )
            })?;
            crate::track::parse_trajectory_csv(&text).map_err(|e| {
                Error::invalid("trajectories", path, format!("a valid trajectory CSV: {e}"))
            })
        }
    }
}

/// The error columns of a tracking sample, in order.
pub(crate) const ERROR_COLUMNS: [&str; 6] = [
    "err_x",
    "err_y",
    "err_z",
    "err_roll_deg",
    "err_pitch_deg",
    "err_yaw_deg",
];

/// One tracking run: what was run and what came of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct TrackRun {
    /// The run.
    pub info: RunInfo,
    /// Every sample.
    pub samples: Vec<TrackSample>,
    /// The run's summary.
    pub summary: TrackSummary,
    /// Assembly modes along the run (empty without `modes_every`).
    pub modes: ModesAlong,
}

/// A run's place in the study: indices into the settings' lists.
#[derive(Debug, Clone, Copy)]
struct Plan {
    design: usize,
    trajectory: usize,
    speed: usize,
    formulation: Formulation,
    method: Method,
    predictor: Predictor,
}

/// The tracking study kind.
pub(crate) struct TrackKind {
    settings: TrackSettings,
    plans: Vec<Plan>,
    /// Per design: base and platform joints (model 1 only).
    joints: Vec<(Joints, Joints)>,
    /// Per design: the strut length range `[lmin, lmax]`.
    ranges: Vec<(f64, f64)>,
    /// The trajectories, loaded and checked (empty for [`TrackKind::plan`]).
    trajectories: Vec<Trajectory>,
    /// SHA-256 of the trajectory files' texts (empty without files).
    inputs: String,
    /// Assembly modes per design × trajectory × speed: they depend on the
    /// true poses only, so the runs of one group share them.
    modes: Mutex<HashMap<(usize, usize, usize), ModesAlong>>,
}

impl TrackKind {
    /// The kind for a tracking study: every design is built and every
    /// trajectory read and checked (files relative to `base_dir`) before any
    /// work starts.
    pub fn new(study: &Study, base_dir: &Path) -> Result<Self> {
        let mut kind = Self::plan(study)?;
        kind.trajectories = kind
            .settings
            .trajectories
            .iter()
            .map(|name| trajectory(name, base_dir))
            .collect::<Result<_>>()?;
        let files: Vec<String> = kind
            .settings
            .trajectories
            .iter()
            .filter(|n| !matches!(n.as_str(), "A" | "a" | "B" | "b"))
            .map(|n| {
                let text = std::fs::read_to_string(base_dir.join(n)).unwrap_or_default();
                format!("{n}\0{text}\0")
            })
            .collect();
        if !files.is_empty() {
            kind.inputs = crate::study::run_meta::sha256_hex(&files.concat());
        }
        // The samples of the whole study, estimated before any work.
        let mut per_design = 0u64;
        for t in &kind.trajectories {
            for &speed in &kind.settings.speeds {
                let mut cfg = TrackConfig::new(t.clone()).with_speed(speed);
                cfg.period_s = kind.settings.period_s;
                per_design += cfg.sample_count()? as u64;
            }
        }
        let s = &kind.settings;
        let runs_per_sample = (s.predictors.len() * s.formulations.len() * s.methods.len()) as u64;
        let total = per_design
            .saturating_mul(runs_per_sample)
            .saturating_mul(study.designs.len() as u64);
        if total > s.max_samples {
            return Err(Error::Invalid {
                field: "track.period_s".into(),
                value: s.period_s.to_string(),
                allowed: format!(
                    "a longer period, fewer trajectories, speeds or runs: the study would have {total} samples, more than track.max_samples = {} (raise it to allow more)",
                    s.max_samples
                ),
                line: crate::study::find_key_line(&study.source, "period_s"),
            });
        }
        Ok(kind)
    }

    /// The runs of a tracking study, without reading its trajectories (for
    /// tables and pictures of finished runs, e.g. a merge).
    pub(crate) fn plan(study: &Study) -> Result<Self> {
        let settings = study.file.track.clone().unwrap_or_default();
        settings.validate()?;
        let built: Vec<crate::geometry::StewartDesign> = study
            .designs
            .iter()
            .map(|d| match d.spec.build(None)? {
                Design::Stewart(s) => Ok(s),
                Design::Guideway(_) => Err(Error::invalid(
                    "design.model",
                    "guideway",
                    "stewart: a tracking study needs fixed base joints",
                )),
            })
            .collect::<Result<_>>()?;
        let joints = built.iter().map(|s| (s.base, s.platform)).collect();
        let ranges = built.iter().map(|s| (s.lmin, s.lmax)).collect();
        let mut plans = Vec::new();
        for design in 0..study.designs.len() {
            for trajectory in 0..settings.trajectories.len() {
                for speed in 0..settings.speeds.len() {
                    for &formulation in &settings.formulations {
                        for &method in &settings.methods {
                            for &predictor in &settings.predictors {
                                plans.push(Plan {
                                    design,
                                    trajectory,
                                    speed,
                                    formulation,
                                    method,
                                    predictor,
                                });
                            }
                        }
                    }
                }
            }
        }
        Ok(Self {
            settings,
            plans,
            joints,
            ranges,
            trajectories: Vec::new(),
            inputs: String::new(),
            modes: Mutex::new(HashMap::new()),
        })
    }

    /// The modes of a run's group, computed by its first run.
    fn modes(&self, p: &Plan, cfg: &TrackConfig, samples: &[TrackSample]) -> Result<ModesAlong> {
        let key = (p.design, p.trajectory, p.speed);
        let poisoned = || Error::Internal("the modes cache lock is poisoned".into());
        if let Some(m) = self.modes.lock().map_err(|_| poisoned())?.get(&key) {
            return Ok(m.clone());
        }
        let (base, platform) = &self.joints[p.design];
        let m = modes_along(base, platform, cfg, samples, self.settings.modes_every)?;
        self.modes
            .lock()
            .map_err(|_| poisoned())?
            .insert(key, m.clone());
        Ok(m)
    }
}

impl Kind for TrackKind {
    type Row = TrackRun;

    fn name(&self) -> &'static str {
        "track"
    }

    fn unit_count(&self) -> usize {
        self.plans.len()
    }

    fn labels(&self) -> (&'static str, &'static str) {
        ("runs", "samples")
    }

    fn parallel_units(&self) -> bool {
        false
    }

    fn evaluate(&self, unit: usize, ctx: &UnitContext) -> Result<Vec<TrackRun>> {
        let p = self.plans[unit];
        let traj = self.trajectories.get(p.trajectory).ok_or_else(|| {
            Error::Internal("tracking runs evaluated without their trajectories".into())
        })?;
        let speed = self.settings.speeds[p.speed];
        let cfg = TrackConfig {
            trajectory: traj.clone(),
            speed,
            period_s: self.settings.period_s,
            formulation: p.formulation,
            method: p.method,
            predictor: p.predictor,
            settings: FkSettings::for_method(p.method),
            strut_range: Some(self.ranges[p.design]),
        };
        let (base, platform) = &self.joints[p.design];
        let (samples, summary) = crate::track::run(base, platform, &cfg)
            .map_err(|e| Error::Unsupported(format!("tracking run {unit}: {e}")))?;
        ctx.work(samples.len() as u64);
        if summary.unreachable_samples > 0 {
            let (lo, hi) = self.ranges[p.design];
            ctx.note(format!(
                "run {unit}: {} of {} samples of trajectory {} need a strut outside [{lo}, {hi}] (reachable: false); their errors are of the kinematics alone",
                summary.unreachable_samples,
                summary.samples,
                self.settings.trajectories[p.trajectory]
            ));
        }
        let modes = self.modes(&p, &cfg, &samples)?;
        let info = RunInfo {
            run_id: unit,
            design_id: p.design,
            trajectory: self.settings.trajectories[p.trajectory].clone(),
            speed,
            formulation: p.formulation,
            method: p.method,
            predictor: p.predictor,
        };
        Ok(vec![TrackRun {
            info,
            samples,
            summary,
            modes,
        }])
    }

    fn inputs_sha256(&self) -> String {
        self.inputs.clone()
    }

    fn tables(&self, runs: &[TrackRun]) -> Vec<Table> {
        vec![samples_table(runs), summary_table(runs)]
    }

    fn pictures(
        &self,
        runs: &[TrackRun],
        _: &[Table],
        dir: &Path,
        _partial: bool,
    ) -> Result<Vec<PathBuf>> {
        let pdir = dir.join("pictures");
        let mut files = Vec::new();
        for r in runs {
            files.extend(crate::output::pictures::track_run_plots(
                &pdir,
                r,
                self.settings.period_s,
            )?);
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
        out
    }
}

/// A run's largest position error and largest angle error (degrees).
pub(crate) fn max_errors(s: &TrackSummary) -> (f64, f64) {
    (
        s.max_error[..3].iter().cloned().fold(0.0, f64::max),
        s.max_error[3..].iter().cloned().fold(0.0, f64::max),
    )
}

/// The title of a run's plots.
pub(crate) fn run_title(info: &RunInfo) -> String {
    title(
        &info.trajectory,
        info.speed,
        info.method.name(),
        info.formulation.name(),
        info.predictor.name(),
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
    t.col("run_id", infos.clone().map(|i| i.run_id));
    t.col("design_id", infos.clone().map(|i| i.design_id));
    t.col("trajectory", infos.clone().map(|i| i.trajectory.as_str()));
    t.col("speed", infos.clone().map(|i| i.speed));
    t.col("formulation", infos.clone().map(|i| i.formulation.name()));
    t.col("method", infos.clone().map(|i| i.method.name()));
    t.col("predictor", infos.map(|i| i.predictor.name()));
}

/// `track_samples`: one row per sample of every run.
fn samples_table(runs: &[TrackRun]) -> Table {
    let samples = || runs.iter().flat_map(|r| r.samples.iter());
    let mut t = Table::new("track_samples");
    info_columns(
        &mut t,
        runs.iter()
            .flat_map(|r| std::iter::repeat_n(&r.info, r.samples.len())),
    );
    t.col("t", samples().map(|s| s.t));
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
    t.col("real_modes", real);
    t.col("mode_margin", margin);
    t
}

/// `track_summary`: one row per run.
fn summary_table(runs: &[TrackRun]) -> Table {
    let s = || runs.iter().map(|r| &r.summary);
    let mut t = Table::new("track_summary");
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
    t
}
