//! Real-time tracking: forward kinematics in dynamic conditions (paper §4).
//!
//! # The simulation
//!
//! The start pose of a [`Trajectory`] is known and seeds the solver. Every
//! sampling period `T` (default 2 ms, 500 Hz) the solver receives the strut
//! lengths of the true pose (inverse kinematics, eq. 3–4) and has to find
//! the new pose, starting from the previous solution or from a
//! [`Predictor`] (eq. 15) applied to the last solutions; its result seeds
//! the next cycle. [`run`] does this for movements A (eq. 11) and B
//! (eq. 12) or any user trajectory ([`Trajectory::from_samples`],
//! [`parse_trajectory_csv`]), on any design, with any formulation and
//! method of [`crate::fk`]. A speed factor `k` runs the same motion in
//! `duration / k` seconds at the same cycle (the paper's acceleration test
//! with k = 2, 4, 8).
//!
//! # Errors and equivalent trajectories
//!
//! Each sample records the absolute error of every pose coordinate
//! against the true pose: `|Δx|, |Δy|, |Δz|` in length units and
//! `|Δroll|, |Δpitch|, |Δyaw|` in degrees (the paper's Fig. 2–5).
//! The figures show, at each instant, the largest absolute error of the
//! last 100 ms: [`windowed_max`] with [`window_samples`]`(0.1, T)`.
//!
//! The FK problem of a planar 6-6 platform can have up to 40 solutions
//! (§4). A sample whose objective is below the solver's tolerance while its
//! pose error exceeds `OFF_BRANCH_ERROR` solves the FK problem exactly
//! but is another assembly mode: the solver is on an *equivalent
//! trajectory* (Fig. 5). [`TrackSummary`] counts such samples and the
//! switches from the true branch to another one, and records for each
//! switch the time, the true and the solved pose.
//!
//! # Real-time path
//!
//! [`Tracker`] is the per-cycle solver a controller would run: it builds
//! one [`Prepared`] solver and then per cycle only calls
//! [`Prepared::set_lengths`] and [`Prepared::solve`] on fixed-size data.
//! [`run`] drives it along a trajectory; its loop does not allocate except
//! to push the sample into a vector reserved beforehand (and, rarely, to
//! record a branch switch). Each solve is timed on its own with a monotonic
//! clock ([`TrackSample::solve_ns`]).
//!
//! The tracking hexapod used by the tests and benchmarks is
//! [`tracking_design()`]; the [`tracking_design`](mod@tracking_design) module says why it was chosen.

pub(crate) mod predictor;
pub mod tracking_design;
pub(crate) mod trajectory;

use std::collections::VecDeque;
use std::time::Instant;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::fk::{strut_lengths, FkError, FkResult, FkSettings, Formulation, Method, Prepared};
use crate::pose::{Pose, PoseDeg};

pub use predictor::Predictor;
pub use tracking_design::{
    check_limits, conditioning, tracking_design, DesignParams, Extreme, LimitReport, Limits,
    StrutState, TRACKING_DESIGN,
};
pub use trajectory::{movement_a, movement_b, parse_trajectory_csv, Trajectory, FIELDS};

use predictor::{unwrapped, History};

/// Default sampling period: 2 ms, i.e. 500 Hz (paper §4).
pub const DEFAULT_PERIOD_S: f64 = 0.002;

/// Window of the paper's error plots: the largest error of the last 100 ms.
pub const PLOT_WINDOW_S: f64 = 0.1;

/// A sample whose objective is below tolerance but whose largest absolute
/// pose error (length units or degrees) exceeds this is on an equivalent
/// trajectory, another assembly mode (§4, Fig. 5).
pub(crate) const OFF_BRANCH_ERROR: f64 = 1e-6;

/// Errors of the tracking module (invalid input; a solve that fails to
/// converge is a result, see [`TrackSample::converged`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackError {
    /// The FK solver rejected the design or the input.
    #[error(transparent)]
    Fk(#[from] FkError),
    /// A trajectory needs at least two samples.
    #[error("a trajectory needs at least 2 samples, got {0}")]
    TooFewSamples(usize),
    /// A bad sample of a user trajectory.
    #[error("trajectory sample {index}, field {field}: {reason}")]
    InvalidSample {
        /// 0-based sample index.
        index: usize,
        /// Field name (`t`, `x`, `y`, `z`, `roll`, `pitch` or `yaw`).
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A bad trajectory CSV file.
    #[error("line {line}, column {column}: {message}")]
    Csv {
        /// 1-based line number.
        line: usize,
        /// 1-based column (field) number.
        column: usize,
        /// What is wrong, naming the column.
        message: String,
    },
    /// A bad tracking setting.
    #[error("invalid tracking setting {field}: {reason}")]
    InvalidConfig {
        /// The [`TrackConfig`] field.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// Bad design parameters or limits.
    #[error("invalid design {field}: {reason}")]
    InvalidDesign {
        /// The parameter.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// Unrecognised predictor name.
    #[error("unknown predictor {0:?} (expected none, linear, damped or midpoint)")]
    UnknownPredictor(String),
}

/// Settings of a tracking run (paper §4).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackConfig {
    /// The true motion of the platform.
    pub trajectory: Trajectory,
    /// Speed factor k: the motion takes `duration / k` seconds at the same
    /// sampling period (§4: k = 2, 4, 8). Must be positive.
    pub speed: f64,
    /// Sampling period T in seconds (default [`DEFAULT_PERIOD_S`]).
    pub period_s: f64,
    /// FK formulation (default F3, eq. 9–10).
    pub formulation: Formulation,
    /// FK algorithm (default Newton–Raphson).
    pub method: Method,
    /// Initial guess of each cycle (eq. 15; default the previous solution).
    pub predictor: Predictor,
    /// Solver tolerances (default [`FkSettings::for_method`] of `method`).
    pub settings: FkSettings,
    /// The design's strut length range `[lmin, lmax]`: a sample whose true
    /// pose needs a strut outside it is marked unreachable (`None`: every
    /// sample counts as reachable).
    pub strut_range: Option<(f64, f64)>,
}

impl TrackConfig {
    /// The paper's setting for `trajectory`: k = 1, T = 2 ms, NR on F3,
    /// previous solution as the guess, default NR settings.
    pub fn new(trajectory: Trajectory) -> Self {
        Self {
            trajectory,
            speed: 1.0,
            period_s: DEFAULT_PERIOD_S,
            formulation: Formulation::F3,
            method: Method::Nr,
            predictor: Predictor::None,
            settings: FkSettings::for_method(Method::Nr),
            strut_range: None,
        }
    }

    /// The same with another speed factor.
    pub fn with_speed(mut self, speed: f64) -> Self {
        self.speed = speed;
        self
    }

    /// The same with another predictor.
    pub fn with_predictor(mut self, predictor: Predictor) -> Self {
        self.predictor = predictor;
        self
    }

    /// The same with another formulation and method (and that method's
    /// default settings).
    pub fn with_solver(mut self, formulation: Formulation, method: Method) -> Self {
        self.formulation = formulation;
        self.method = method;
        self.settings = FkSettings::for_method(method);
        self
    }

    /// Number of solved samples: `⌊duration / (speed · period_s)⌋`
    /// (sample 0, the start pose, is given, not solved).
    pub fn sample_count(&self) -> Result<usize, TrackError> {
        let bad = |field, reason: String| TrackError::InvalidConfig { field, reason };
        if !(self.speed.is_finite() && self.speed > 0.0) {
            return Err(bad(
                "speed",
                format!("{} is not a positive number", self.speed),
            ));
        }
        if !(self.period_s.is_finite() && self.period_s > 0.0) {
            return Err(bad(
                "period_s",
                format!("{} is not a positive number", self.period_s),
            ));
        }
        trajectory::sample_count(self.trajectory.duration(), self.speed, self.period_s).ok_or_else(
            || {
                bad(
                    "period_s",
                    format!(
                        "{} s at speed {} gives more than 10^9 samples",
                        self.period_s, self.speed
                    ),
                )
            },
        )
    }
}

/// One cycle of a tracking run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrackSample {
    /// Simulation time `n·T`, seconds (the trajectory is at
    /// `start_time + k·t`).
    pub t: f64,
    /// Solver iterations.
    pub iterations: usize,
    /// The formulation's objective at the solution (scaled, see [`crate::fk`]).
    pub objective: f64,
    /// Whether the solver reported convergence.
    pub converged: bool,
    /// Absolute errors against the true pose: `|Δx|, |Δy|, |Δz|` (length
    /// units), `|Δroll|, |Δpitch|, |Δyaw|` (degrees, wrapped to ≤ 180°);
    /// infinite if the solver produced a non-finite pose.
    pub error: [f64; 6],
    /// Wall time of the solve call alone, nanoseconds.
    pub solve_ns: u64,
    /// On an equivalent trajectory: objective ≤ tolerance but largest error
    /// above `OFF_BRANCH_ERROR`.
    pub off_branch: bool,
    /// The true pose is within the design's strut range
    /// ([`TrackConfig::strut_range`]); a sample outside it is tracked on
    /// the kinematics alone, by a machine that could not be there.
    #[serde(default = "yes")]
    pub reachable: bool,
}

fn yes() -> bool {
    true
}

/// A switch from the true solution branch to an equivalent trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BranchSwitch {
    /// Simulation time of the first off-branch sample, seconds.
    pub t: f64,
    /// The true pose there.
    pub true_pose: PoseDeg,
    /// The pose the solver found (angles unwrapped along the run).
    pub solved_pose: PoseDeg,
}

/// Totals of a tracking run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackSummary {
    /// Solved samples.
    pub samples: usize,
    /// Samples whose solve converged.
    pub converged: usize,
    /// Largest absolute error per coordinate over the run (as in
    /// [`TrackSample::error`]).
    pub max_error: [f64; 6],
    /// Mean solver iterations per sample.
    pub mean_iterations: f64,
    /// Most solver iterations in one sample.
    pub max_iterations: usize,
    /// Median solve time, nanoseconds.
    pub median_solve_ns: u64,
    /// 99th percentile of the solve time, nanoseconds.
    pub p99_solve_ns: u64,
    /// Switches from the true branch to an equivalent trajectory.
    pub branch_switches: usize,
    /// Samples on an equivalent trajectory.
    pub off_branch_samples: usize,
    /// Samples whose true pose is outside the strut range.
    #[serde(default)]
    pub unreachable_samples: usize,
    /// Each switch: time, true and solved pose.
    pub switches: Vec<BranchSwitch>,
}

/// The real-time FK tracker of paper §4: per cycle it receives the six
/// measured strut lengths and returns the pose, starting from the previous
/// solution or a [`Predictor`] (eq. 15) applied to the last solutions.
///
/// It holds one [`Prepared`] solver and a fixed-size history; nothing in
/// a cycle allocates. [`Tracker::step`] does a whole cycle;
/// [`Tracker::set_lengths`], `Tracker::guess`, [`Tracker::solve`] and
/// `Tracker::accept` are its parts (used by [`run`] to time the solve
/// alone).
///
/// ```
/// use stewart::fk::strut_lengths;
/// use stewart::track::{movement_a, tracking_design, Predictor, TrackConfig, Tracker, Trajectory};
///
/// let (base, platform, _) = tracking_design();
/// let cfg = TrackConfig::new(Trajectory::a()).with_predictor(Predictor::Linear);
/// let mut tracker = Tracker::new(&base, &platform, &cfg, &movement_a(0.0).to_pose())?;
/// for k in 1..=50 {
///     let truth = movement_a(0.002 * k as f64);
///     let result = tracker.step(&strut_lengths(&base, &platform, &truth.to_pose()))?;
///     assert!(result.converged());
///     let found = tracker.pose_vector_deg();
///     assert!((found.roll - truth.roll).abs() < 1e-12);
/// }
/// # Ok::<(), stewart::track::TrackError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Tracker {
    fk: Prepared,
    method: Method,
    settings: FkSettings,
    predictor: Predictor,
    previous: Pose,
    /// The last solutions as unwrapped pose vectors; kept only when the
    /// predictor needs them (roll/pitch/yaw cost three arctangents).
    history: History,
    /// Without a predictor: the unwrapped pose vector last reported by
    /// [`Tracker::pose_vector_deg`], the reference for the next unwrapping.
    reported: std::cell::Cell<[f64; 6]>,
}

impl Tracker {
    /// A tracker for the design with joints `base`, `platform`, using the
    /// formulation, method, settings and predictor of `cfg` (its trajectory
    /// and timing are not used), starting at the known pose `start`.
    ///
    /// Errors: invalid settings, a design the formulation rejects, or a
    /// non-finite start pose.
    pub fn new(
        base: &[Vector3<f64>; 6],
        platform: &[Vector3<f64>; 6],
        cfg: &TrackConfig,
        start: &Pose,
    ) -> Result<Self, TrackError> {
        cfg.settings.validate()?;
        if !start.is_finite() {
            return Err(TrackError::InvalidConfig {
                field: "start",
                reason: "the start pose is not finite".to_string(),
            });
        }
        Ok(Self {
            fk: Prepared::new(base, platform, cfg.formulation)?,
            method: cfg.method,
            settings: cfg.settings,
            predictor: cfg.predictor,
            previous: *start,
            history: History::new(start),
            reported: std::cell::Cell::new(History::new(start).latest()),
        })
    }

    /// This tracker started again at `start`, as [`Tracker::new`] makes it
    /// for the same joints and configuration, the prepared formulation
    /// kept (preparing it is most of the cost of a new tracker).
    pub(crate) fn restarted(&self, start: &Pose) -> Result<Self, TrackError> {
        if !start.is_finite() {
            return Err(TrackError::InvalidConfig {
                field: "start",
                reason: "the start pose is not finite".to_string(),
            });
        }
        Ok(Self {
            previous: *start,
            history: History::new(start),
            reported: std::cell::Cell::new(History::new(start).latest()),
            ..self.clone()
        })
    }

    /// Moves the base joints (model 2: the sliders of this cycle), keeping
    /// the platform, the formulation and the history.
    pub(crate) fn set_base(&mut self, base: &[Vector3<f64>; 6]) -> Result<(), TrackError> {
        let platform = *self.fk.platform();
        self.fk = Prepared::new(base, &platform, self.fk.formulation())?;
        Ok(())
    }

    /// Sets the measured strut lengths of this cycle (eq. 4).
    pub fn set_lengths(&mut self, lengths: &[f64; 6]) -> Result<(), TrackError> {
        Ok(self.fk.set_lengths(lengths)?)
    }

    /// The initial guess of this cycle: the previous solution, or the
    /// predictor's extrapolation of the last solutions (eq. 15).
    pub(crate) fn guess(&self) -> Pose {
        match self.predictor {
            Predictor::None => self.previous,
            p => self.history.predict(p),
        }
    }

    /// Solves the FK problem for the lengths last set from `guess`
    /// (does not change the tracker's state; see `Tracker::accept`).
    pub fn solve(&self, guess: &Pose) -> Result<FkResult, TrackError> {
        Ok(self.fk.solve(guess, self.method, &self.settings)?)
    }

    /// Takes `result` as this cycle's solution, seeding the next cycle, and
    /// returns `true`; a result with a non-finite pose is ignored (the
    /// last finite solution stays) and gives `false`.
    pub(crate) fn accept(&mut self, result: &FkResult) -> bool {
        let p = &result.pose;
        if !p.is_finite() {
            return false;
        }
        self.previous = *p;
        if self.predictor != Predictor::None {
            self.history.push(p);
        }
        true
    }

    /// One cycle: set the lengths, guess, solve and accept.
    pub fn step(&mut self, lengths: &[f64; 6]) -> Result<FkResult, TrackError> {
        self.set_lengths(lengths)?;
        let result = self.solve(&self.guess())?;
        self.accept(&result);
        Ok(result)
    }

    /// The last accepted solution.
    pub fn pose(&self) -> &Pose {
        &self.previous
    }

    /// The last accepted solution as position and roll/pitch/yaw in
    /// degrees, the angles unwrapped along the run (continuous, not
    /// folded into ±180°). With a predictor they come from its history;
    /// without one each angle is unwrapped against the vector this method
    /// returned last, so calling it every cycle (as [`run`] does) gives a
    /// continuous record.
    pub fn pose_vector_deg(&self) -> PoseDeg {
        let v = if self.predictor == Predictor::None {
            // No history is kept: unwrap against the last reported vector.
            let v = unwrapped(&self.previous, &self.reported.get());
            self.reported.set(v);
            v
        } else {
            self.history.latest()
        };
        PoseDeg::from_array([
            v[0],
            v[1],
            v[2],
            v[3].to_degrees(),
            v[4].to_degrees(),
            v[5].to_degrees(),
        ])
    }

    /// The objective tolerance of the solver settings.
    pub(crate) fn tolerance(&self) -> f64 {
        self.settings.tol
    }
}

/// Runs the dynamic simulation of paper §4 on the design with base joints
/// `base` and platform joints `platform`.
///
/// Sample `n = 1 ..= N` ([`TrackConfig::sample_count`]) is at simulation
/// time `n·T`: the lengths of the true pose there (eq. 3–4) are given to
/// a [`Tracker`], which starts from the previous solution or the
/// configured predictor (eq. 15) applied to the last solutions; the start
/// pose of the trajectory seeds the first cycle. A solve that does not
/// converge still seeds the next cycle (as in the paper), unless its pose
/// is not finite, in which case the last finite solution is kept.
///
/// Errors: invalid settings, or a design or formulation the FK solver
/// rejects (e.g. F3 on a non-planar platform).
pub fn run(
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
    cfg: &TrackConfig,
) -> Result<(Vec<TrackSample>, TrackSummary), TrackError> {
    let n = cfg.sample_count()?;
    let traj = &cfg.trajectory;
    let t0 = traj.start_time();
    let mut tracker = Tracker::new(base, platform, cfg, &traj.pose_at(t0).to_pose())?;
    let mut samples = Vec::with_capacity(n);
    let mut switches = Vec::with_capacity(8);
    let mut on_branch = true;
    for k in 1..=n {
        let t = k as f64 * cfg.period_s;
        let truth = traj.pose_at(t0 + cfg.speed * t);
        let lengths = strut_lengths(base, platform, &truth.to_pose());
        let reachable = cfg
            .strut_range
            .is_none_or(|(lo, hi)| lengths.iter().all(|l| (lo..=hi).contains(l)));
        tracker.set_lengths(&lengths)?;
        let guess = tracker.guess();
        let clock = Instant::now();
        let result = tracker.solve(&guess)?;
        let solve_ns = u64::try_from(clock.elapsed().as_nanos()).unwrap_or(u64::MAX);
        let finite = tracker.accept(&result);
        let (error, solved) = if finite {
            let solved = tracker.pose_vector_deg();
            (pose_errors(&solved, &truth), solved)
        } else {
            ([f64::INFINITY; 6], truth)
        };
        let worst = error.iter().copied().fold(0.0, f64::max);
        let off_branch =
            finite && result.objective <= tracker.tolerance() && worst > OFF_BRANCH_ERROR;
        if off_branch && on_branch {
            switches.push(BranchSwitch {
                t,
                true_pose: truth,
                solved_pose: solved,
            });
        }
        if off_branch {
            on_branch = false;
        } else if worst <= OFF_BRANCH_ERROR {
            on_branch = true;
        }
        samples.push(TrackSample {
            t,
            iterations: result.iterations,
            objective: result.objective,
            converged: result.converged(),
            error,
            solve_ns,
            off_branch,
            reachable,
        });
    }
    let summary = summarize(&samples, switches);
    Ok((samples, summary))
}

/// Absolute errors of `solved` against `truth`; angle differences wrapped
/// to [0°, 180°].
fn pose_errors(solved: &PoseDeg, truth: &PoseDeg) -> [f64; 6] {
    let (a, b) = (solved.to_array(), truth.to_array());
    std::array::from_fn(|k| {
        let d = a[k] - b[k];
        if k < 3 {
            d.abs()
        } else {
            (d - 360.0 * (d / 360.0).round()).abs()
        }
    })
}

fn summarize(samples: &[TrackSample], switches: Vec<BranchSwitch>) -> TrackSummary {
    let n = samples.len();
    let mut max_error = [0.0f64; 6];
    let mut iterations = 0usize;
    let mut max_iterations = 0usize;
    for s in samples {
        for (m, e) in max_error.iter_mut().zip(&s.error) {
            // NaN-proof: a NaN error counts as infinite.
            *m = if e.is_nan() { f64::INFINITY } else { m.max(*e) };
        }
        iterations += s.iterations;
        max_iterations = max_iterations.max(s.iterations);
    }
    let mut ns: Vec<u64> = samples.iter().map(|s| s.solve_ns).collect();
    ns.sort_unstable();
    let pick = |q: f64| {
        if ns.is_empty() {
            0
        } else {
            let i = ((q * n as f64).ceil() as usize).clamp(1, n) - 1;
            ns[i]
        }
    };
    let median_solve_ns = if n == 0 {
        0
    } else if n % 2 == 1 {
        ns[n / 2]
    } else {
        ((u128::from(ns[n / 2 - 1]) + u128::from(ns[n / 2])) / 2) as u64
    };
    TrackSummary {
        samples: n,
        converged: samples.iter().filter(|s| s.converged).count(),
        max_error,
        mean_iterations: if n == 0 {
            0.0
        } else {
            iterations as f64 / n as f64
        },
        max_iterations,
        median_solve_ns,
        p99_solve_ns: pick(0.99),
        branch_switches: switches.len(),
        off_branch_samples: samples.iter().filter(|s| s.off_branch).count(),
        unreachable_samples: samples.iter().filter(|s| !s.reachable).count(),
        switches,
    }
}

/// Number of samples in a window of `window_s` seconds at period
/// `period_s` (at least 1): `window_samples(0.1, 0.002) = 50`, the
/// paper's 100 ms at 500 Hz.
pub fn window_samples(window_s: f64, period_s: f64) -> usize {
    let n = (window_s / period_s * (1.0 + 1e-9)).floor();
    if n.is_finite() && n >= 1.0 {
        n.min(usize::MAX as f64) as usize
    } else {
        1
    }
}

/// The largest absolute error of the last `window_samples` samples, per
/// coordinate, at every sample: `out[i][c] = max(errors[j][c])` for
/// `j ∈ (i − window_samples, i]` (clamped at 0), as in the paper's
/// Fig. 2–5 (100 ms windows). A window of 0 is taken as 1. NaN counts as
/// infinite. Linear time (a monotone queue per coordinate).
pub fn windowed_max(errors: &[[f64; 6]], window_samples: usize) -> Vec<[f64; 6]> {
    let w = window_samples.max(1);
    let mut out = vec![[0.0f64; 6]; errors.len()];
    let mut queue: VecDeque<usize> = VecDeque::with_capacity(w.min(errors.len()) + 1);
    let value = |i: usize, c: usize| {
        let v = errors[i][c];
        if v.is_nan() {
            f64::INFINITY
        } else {
            v
        }
    };
    for c in 0..6 {
        queue.clear();
        for i in 0..errors.len() {
            // Keep indices with decreasing values; the front is the window's max.
            while queue.back().is_some_and(|&j| value(j, c) <= value(i, c)) {
                queue.pop_back();
            }
            queue.push_back(i);
            while queue.front().is_some_and(|&j| j + w <= i) {
                queue.pop_front();
            }
            if let Some(&j) = queue.front() {
                out[i][c] = value(j, c);
            }
        }
    }
    out
}
