//! The evaluation of a tracking study: a work unit is one run, a design ×
//! trajectory × speed × formulation × method × predictor, in that order
//! (the last fastest), evaluated into one row with every sample and, with
//! `modes_every`, the assembly modes along it. Runs are evaluated one after
//! the other so that their solve times are not disturbed by each other.
//!
//! Reading a user trajectory CSV named in the study is its only file input.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use super::settings::TrackSettings;
use crate::error::{Error, Result};
use crate::fk::{FkSettings, Formulation, Method};
use crate::geometry::{Design, Joints};
use crate::study::runner::{KindEvaluation, UnitContext};
use crate::study::Study;
use crate::track::{Predictor, TrackConfig, TrackSample, TrackSummary, Trajectory};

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
            crate::io::check_file_size(
                &p,
                "the trajectory file",
                crate::io::MAX_CSV_BYTES,
                "a timed-pose CSV is read whole",
            )?;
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

/// The dynamic actuator forces and powers of one sample at a regular pose
/// (see [`crate::statics::dynamics`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct SampleDynamics {
    /// Actuator forces, N, tension positive.
    pub force_n: [f64; 6],
    /// Power each actuator delivers to the platform, W.
    pub power_w: [f64; 6],
    /// Their sum, W.
    pub power_total_w: f64,
}

/// The dynamics of a run along its true poses, one entry per sample.
///
/// At a singular pose (`J` not invertible, [`crate::statics::PoseLines::is_regular`])
/// the signed forces and powers are undetermined (the sample has none, as
/// `force_1_n` of a static table) and unbounded: the run's maxima are
/// infinite. At a pose where the struts cannot be assembled there is no
/// platform to load, and the sample is left out of the maxima.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub(crate) struct RunDynamics {
    /// Per sample (`None`: singular or unassembled pose).
    pub samples: Vec<Option<SampleDynamics>>,
    /// How many of them are at a singular pose.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub singular: u64,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

impl RunDynamics {
    /// The largest `|force|` of any actuator at any sample, N (∞ with a
    /// singular sample).
    pub(crate) fn force_max_n(&self) -> Option<f64> {
        self.largest(|d| d.force_n.iter().map(|f| f.abs()).fold(0.0, f64::max))
    }

    /// The largest `|power|` of any actuator at any sample, W (∞ with a
    /// singular sample).
    pub(crate) fn power_max_w(&self) -> Option<f64> {
        self.largest(|d| d.power_w.iter().map(|p| p.abs()).fold(0.0, f64::max))
    }

    /// The largest `|Σ power|` at any sample, W (∞ with a singular sample).
    pub(crate) fn power_total_max_w(&self) -> Option<f64> {
        self.largest(|d| d.power_total_w.abs())
    }

    fn largest(&self, f: impl Fn(&SampleDynamics) -> f64) -> Option<f64> {
        if self.singular > 0 {
            return Some(f64::INFINITY);
        }
        self.samples.iter().flatten().map(f).reduce(f64::max)
    }
}

/// The dynamics of a run of `cfg` along its samples' true poses.
fn run_dynamics(
    design: &Design,
    load: &crate::statics::Load,
    unit: crate::statics::LengthUnit,
    cfg: &TrackConfig,
    samples: &[TrackSample],
) -> RunDynamics {
    let metres = unit.metres();
    let mut singular = 0;
    let samples = samples
        .iter()
        .map(|s| {
            let (pose, motion) = cfg
                .trajectory
                .motion_at(cfg.speed, s.t, cfg.period_s, metres);
            let lines = crate::statics::PoseLines::at(design, &pose, unit)?;
            let d = lines.dynamic_forces(load, &motion);
            singular += u64::from(d.is_none());
            d.map(|d| SampleDynamics {
                force_n: d.actuator_n,
                power_w: d.power_w,
                power_total_w: d.power_total_w,
            })
        })
        .collect();
    RunDynamics { samples, singular }
}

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
    /// The dynamic forces and powers along the run (`None` without a
    /// design `load` with an inertia).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dynamics: Option<RunDynamics>,
}

/// A design's load for the dynamics of its runs.
struct DesignLoad {
    design: Design,
    unit: crate::statics::LengthUnit,
    /// The load, when it has an inertia.
    load: Option<crate::statics::Load>,
    /// A load without an inertia: no dynamics, a note.
    without_inertia: bool,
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

/// The evaluation half of a tracking study.
pub(crate) struct TrackEvaluation<'a> {
    settings: &'a TrackSettings,
    plans: Vec<Plan>,
    /// Per design: base and platform joints (model 1 only).
    joints: Vec<(Joints, Joints)>,
    /// Per design: the strut length range `[lmin, lmax]`.
    ranges: Vec<(f64, f64)>,
    /// Per design: the design, its length unit and its `load`, when the
    /// load has an inertia (the dynamics are computed), and whether the
    /// load lacks one (a note says so).
    loads: Vec<DesignLoad>,
    /// The trajectories, read and checked, in the settings' order.
    trajectories: Vec<Trajectory>,
    /// SHA-256 of the trajectory files' texts (empty without files).
    inputs: String,
    /// Assembly modes per design × trajectory × speed: they depend on the
    /// true poses only, so the runs of one group share them.
    modes: Mutex<HashMap<(usize, usize, usize), ModesAlong>>,
}

impl<'a> TrackEvaluation<'a> {
    /// The evaluation of a tracking study: every design is built and every
    /// trajectory read and checked (files relative to `base_dir`) before
    /// any work starts, and the study's samples are counted against
    /// `max_samples`.
    pub(crate) fn new(study: &Study, settings: &'a TrackSettings, base_dir: &Path) -> Result<Self> {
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
        let loads: Vec<DesignLoad> = study
            .designs
            .iter()
            .zip(&built)
            .map(|(d, s)| {
                let inputs = d.statics_inputs()?;
                let load = inputs.load.filter(|l| l.inertia_kg_m2.is_some());
                Ok(DesignLoad {
                    design: Design::Stewart(s.clone()),
                    unit: inputs.unit,
                    load,
                    without_inertia: inputs.load.is_some() && load.is_none(),
                })
            })
            .collect::<Result<_>>()?;
        let trajectories: Vec<Trajectory> = settings
            .trajectories
            .iter()
            .map(|name| trajectory(name, base_dir))
            .collect::<Result<_>>()?;
        let files: Vec<String> = settings
            .trajectories
            .iter()
            .filter(|n| !matches!(n.as_str(), "A" | "a" | "B" | "b"))
            .map(|n| {
                let text = std::fs::read_to_string(base_dir.join(n)).unwrap_or_default();
                format!("{n}\0{text}\0")
            })
            .collect();
        let inputs = if files.is_empty() {
            String::new()
        } else {
            crate::study::run_meta::sha256_hex(&files.concat())
        };
        check_samples(study, settings, &trajectories)?;
        Ok(Self {
            settings,
            plans: plans(study.designs.len(), settings),
            joints: built.iter().map(|s| (s.base, s.platform)).collect(),
            ranges: built.iter().map(|s| (s.lmin, s.lmax)).collect(),
            loads,
            trajectories,
            inputs,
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

/// The runs of a study of `designs` designs, in unit order: design ×
/// trajectory × speed × formulation × method × predictor (the last fastest).
fn plans(designs: usize, settings: &TrackSettings) -> Vec<Plan> {
    let mut plans = Vec::new();
    for design in 0..designs {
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
    plans
}

/// The number of runs of a study (its work units).
pub(crate) fn run_count(designs: usize, s: &TrackSettings) -> usize {
    designs
        * s.trajectories.len()
        * s.speeds.len()
        * s.formulations.len()
        * s.methods.len()
        * s.predictors.len()
}

/// The samples of the whole study, estimated before any work: refused past
/// `track.max_samples`.
fn check_samples(study: &Study, s: &TrackSettings, trajectories: &[Trajectory]) -> Result<()> {
    let mut per_design = 0u64;
    for t in trajectories {
        for &speed in &s.speeds {
            let mut cfg = TrackConfig::new(t.clone()).with_speed(speed);
            cfg.period_s = s.period_s;
            per_design += cfg.sample_count()? as u64;
        }
    }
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
    Ok(())
}

impl KindEvaluation for TrackEvaluation<'_> {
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
        let traj = &self.trajectories[p.trajectory];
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
        let load = &self.loads[p.design];
        let dynamics = load
            .load
            .as_ref()
            .map(|l| run_dynamics(&load.design, l, load.unit, &cfg, &samples));
        let per_design = self.plans.len() / self.loads.len().max(1);
        if load.without_inertia && unit.is_multiple_of(per_design.max(1)) {
            ctx.note(format!(
                "design {}: its load has no inertia_kg_m2, so the tracking runs report no dynamic forces or powers (give load.inertia_kg_m2, [[0,0,0],[0,0,0],[0,0,0]] for a point mass)",
                p.design
            ));
        }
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
            dynamics,
        }])
    }

    fn inputs_sha256(&self) -> String {
        self.inputs.clone()
    }
}
