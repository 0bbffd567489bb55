//! Tracking studies (paper §4, dynamic conditions): every combination of
//! trajectory × speed factor × formulation × method × predictor is one run.
//! No file I/O here except reading a user trajectory CSV named in the study.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::fk::{Formulation, Method};
use crate::track::{Predictor, TrackConfig, TrackSample, Trajectory};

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
}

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
pub struct ModesAlong {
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
pub fn modes_along(
    base: &[nalgebra::Vector3<f64>; 6],
    platform: &[nalgebra::Vector3<f64>; 6],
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
            let mut d: Vec<f64> = all
                .solutions
                .iter()
                .map(|a| crate::fk::mode_distance(&a.pose, &truth, radius))
                .collect();
            d.sort_by(f64::total_cmp);
            // The nearest solution is the true pose itself (distance ~0).
            let margin = if d.first().is_some_and(|&x| x < 1e-6) {
                d.get(1).copied()
            } else {
                d.first().copied()
            };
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
pub struct RunInfo {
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
