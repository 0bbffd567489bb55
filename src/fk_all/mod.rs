//! All forward-kinematics solutions (assembly modes) of a general 6-6
//! Stewart–Gough platform by polynomial homotopy continuation.
//!
//! Items: [`solve_all`], [`max_length_error`],
//! [`generic_complex_counts`], [`start_system_info`], [`HomotopyOptions`],
//! [`Method`], [`AllSolutions`], [`Assembly`], [`PathCounts`],
//! [`FkAllError`], [`PreparedDesign`], [`SplitMix64`], [`GENERIC_COUNT`].
//!
//! A general 6-6 platform has 40 complex assembly modes (Raghavan 1993;
//! Husty 1996; Wampler 1996). The pipeline:
//!
//! 1. `formulation`: Study parameters `(x, y)`, six quadratic leg
//!    equations, the Study quadric and a random linear chart `c·z = 1`;
//! 2. `start`: once per process, a total-degree homotopy (128 paths,
//!    gamma trick) solves one seeded random complex instance; its 40
//!    solutions are cached;
//! 3. `design`: once per design (cached), a parameter homotopy tracks those
//!    40 paths from the generic parameters to the design's joints with
//!    seeded random complex squared lengths, along
//!    `P(τ) = (1 − τ) P0 + τ P1`, `τ = γ s / (1 + (γ − 1) s)` (`tracker`,
//!    RK4 predictor); its finite solutions (40 for a general design, fewer
//!    for special ones) start every problem of that design;
//! 4. `lengths`: for each set of strut lengths the length homotopy tracks
//!    the design's paths from the start lengths to the target (only the
//!    squared lengths move, linearly), with a degree-4 Taylor predictor
//!    whose coefficients follow exactly from one factorisation per step.
//!    If a path fails or two paths meet, the problem is solved again with
//!    the parameter homotopy of step 3 applied to the target itself
//!    ([`Method::Parameter`], with retries under fresh gammas);
//! 5. `endgame`: endpoints are polished and classified (finite, at
//!    infinity, failed), singular finite endpoints are tested for
//!    positive-dimensional solution sets (self-motion → `degenerate`);
//! 6. `refine`: realness test, pose recovery and real Newton refinement
//!    on the strut lengths, Plücker condition numbers, deduplication.
//!
//! [`Method::Parameter`] runs steps 1–3 on the target itself (40 paths per
//! problem, no per-design cache) and [`Method::TotalDegree`] 128 paths from
//! the total-degree start system: both are slower and serve as checks.
//!
//! Internally the problem is centred (base and platform centroids) and
//! divided by its characteristic length, so all unknowns are O(1).

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::conditioning::{plucker_condition, Moments};
use crate::pose::Pose;

mod complex;
mod endgame;
mod formulation;
mod lengths;
mod lu8;
mod prepared;
mod refine;
mod start;
mod tracker;

use crate::rng::SplitMix64;
pub use prepared::PreparedDesign;
pub use refine::max_length_error;
pub use start::GENERIC_COUNT;

use complex::{random_patch, Vec8};
use endgame::{classify, local_dimension, Endpoint, Local};
use formulation::{generic_params, ParamSystem, Params, QuadSystem};
use start::{run_total_degree, start_data};
use tracker::{track, PathTracking};

/// Which homotopy [`solve_all`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Per-design start solutions (solved once per design with the
    /// parameter homotopy, cached) and a homotopy in the six squared
    /// lengths with a Taylor predictor; falls back to [`Method::Parameter`]
    /// when a path fails (default).
    #[default]
    Lengths,
    /// 40 paths from the cached generic instance.
    Parameter,
    /// 128 paths from the total-degree start system (slow; for checking).
    TotalDegree,
}

impl Method {
    /// Every homotopy, in the order the messages list them.
    pub const ALL: [Method; 3] = [Method::Lengths, Method::Parameter, Method::TotalDegree];

    /// The name front-ends use: `lengths`, `parameter`, `total-degree`.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Method::Lengths => "lengths",
            Method::Parameter => "parameter",
            Method::TotalDegree => "total-degree",
        }
    }
}

/// Options of [`solve_all`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HomotopyOptions {
    /// Homotopy to run.
    pub method: Method,
    /// Seed of the random gamma (and of the chart for [`Method::TotalDegree`]).
    pub seed: u64,
    /// Realness tolerance: max |Im| of the normalised Study parameters,
    /// relative to their largest modulus.
    pub real_tol: f64,
    /// Tolerance on the strut lengths of returned poses, relative to the
    /// design's characteristic length (floored at 1 length unit).
    pub length_tol: f64,
    /// Extra runs with fresh gammas when paths fail or fewer than 40
    /// finite endpoints are found.
    pub retries: usize,
}

impl Default for HomotopyOptions {
    fn default() -> Self {
        Self {
            method: Method::Lengths,
            seed: 0x0005_7E3A_6A7E,
            real_tol: 1e-8,
            length_tol: 1e-10,
            retries: 2,
        }
    }
}

/// One real assembly mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assembly {
    /// The pose.
    pub pose: Pose,
    /// Condition number of the strut lines at the pose,
    /// [`crate::conditioning::plucker_condition`] with moments about the
    /// base origin ([`Moments::BaseOrigin`]; ∞ at a singularity).
    pub condition: f64,
    /// `max_i | |t + R p_i − b_i| − q_i |`, length units.
    pub max_length_error: f64,
    /// A double (or near-double) root: the Jacobian of the six length
    /// equations at the pose has `σ_min/σ_max ≤` [`SINGULAR_RCOND`]
    /// (rotation columns divided by the design's characteristic length),
    /// or the homotopy path ended there singular. Such a pose lies on (or
    /// within about `1e-6` of) a singularity of the platform, and two
    /// modes meet there.
    pub singular: bool,
}

/// Relative conditioning below which a mode is flagged
/// [`Assembly::singular`].
pub const SINGULAR_RCOND: f64 = 1e-6;

/// Result of [`solve_all`].
#[derive(Debug, Clone, PartialEq)]
pub struct AllSolutions {
    /// Real, pairwise distinct, refined assembly modes.
    pub solutions: Vec<Assembly>,
    /// Paths tracked per run (40 or 128).
    pub paths: usize,
    /// Distinct finite endpoints (complex solutions), over all runs.
    pub finite: usize,
    /// Paths of the last run that ended at infinity.
    pub at_infinity: usize,
    /// Paths of the last run that failed.
    pub failed: usize,
    /// Number of real solutions (`solutions.len()`).
    pub real: usize,
    /// Complex solution count of the general platform (40).
    pub generic_count: usize,
    /// `finite < generic_count`: some solutions are missing or the design is special.
    pub deficient: bool,
    /// The design's own number of complex solutions for generic lengths,
    /// when its start solutions were prepared (40 for a general 6-6
    /// platform, 16 for a 3-6 or 6-3 layout, fewer for special geometry):
    /// the number of paths the length homotopy tracks.
    pub design_count: Option<usize>,
    /// A positive-dimensional solution set (self-motion) was detected; the
    /// poses on it are not reported.
    pub degenerate: bool,
    /// Runs made (1 + retries used).
    pub runs: usize,
    /// Accepted predictor–corrector steps over all paths and runs.
    pub steps: usize,
    /// Every finite solution of the design is accounted for: the finite
    /// endpoints, counted with multiplicity (a double root is the end of
    /// two paths) and with the partners of near-double roots, number the
    /// design's own count ([`AllSolutions::design_count`]), no path failed,
    /// and no near-real endpoint was lost in refinement or merged into
    /// another mode. When `false`, [`AllSolutions::complete_reason`] says
    /// why, and a real mode may be missing.
    pub complete: bool,
    /// Why the answer is not complete (`None` when it is).
    pub complete_reason: Option<String>,
    /// Human-readable remarks.
    pub notes: Vec<String>,
}

/// The assembly-mode margin at `reference`, a pose that is itself one of
/// the modes (the true pose of a simulation, the tracked pose of a replay):
/// the distance ([`crate::fk::mode_distance`] with `radius`, normally the
/// platform radius) to the nearest other real mode; `None` when there is
/// none. A mode within `1e-6` of `reference` is `reference` itself. When
/// the margin is small, a solver started from the last solution may jump
/// to that other mode.
pub(crate) fn mode_margin(all: &AllSolutions, reference: &Pose, radius: f64) -> Option<f64> {
    let mut d: Vec<f64> = all
        .solutions
        .iter()
        .map(|a| crate::fk::mode_distance(&a.pose, reference, radius))
        .collect();
    d.sort_by(f64::total_cmp);
    if d.first().is_some_and(|&x| x < 1e-6) {
        d.get(1).copied()
    } else {
        d.first().copied()
    }
}

/// Errors of [`solve_all`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FkAllError {
    /// A coordinate or length is NaN or infinite.
    #[error("non-finite input")]
    NonFinite,
    /// A strut length is negative.
    #[error("strut {0} has a negative length")]
    NegativeLength(usize),
    /// All base joints coincide and all platform joints coincide.
    #[error("all joints coincide: no characteristic length")]
    CoincidentJoints,
    /// The start system could not be solved.
    #[error("start system: {0}")]
    StartSystem(String),
}

/// Path counts of one homotopy run (see [`generic_complex_counts`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PathCounts {
    /// Paths tracked.
    pub paths: usize,
    /// Distinct finite nonsingular endpoints.
    pub finite: usize,
    /// Finite endpoints with a singular Jacobian.
    pub singular: usize,
    /// Paths at infinity.
    pub at_infinity: usize,
    /// Failed paths.
    pub failed: usize,
}

/// Parameter homotopy: largest accepted predictor error (relative first
/// corrector update) and the error the step control aims at. Ten times
/// the total-degree defaults: the 40 paths from the generic instance are
/// well separated, and on 60 random real instances (planar and not) these
/// give the same real and finite counts as the conservative total-degree
/// run and always contain the pose the lengths came from, with 30 % fewer
/// steps.
const ACCEPT: f64 = 1e-2;
const TARGET: f64 = 1e-3;

fn settings(method: Method) -> PathTracking {
    match method {
        Method::Lengths | Method::Parameter => PathTracking {
            h0: 0.05,
            hmax: 0.25,
            // Endpoints are polished at s = 1 anyway, so the corrector
            // only needs to keep the path.
            tol: 1e-6,
            accept_err: ACCEPT,
            target_err: TARGET,
            ..PathTracking::default()
        },
        Method::TotalDegree => PathTracking::default(),
    }
}

fn count(ends: &[Endpoint], paths: usize) -> PathCounts {
    let mut distinct = Vec::new();
    start::distinct_finite(ends, &mut distinct);
    PathCounts {
        paths,
        finite: distinct.len(),
        singular: ends
            .iter()
            .filter(|e| matches!(e, Endpoint::Finite { rcond, .. } if *rcond <= 1e-10))
            .count(),
        at_infinity: ends
            .iter()
            .filter(|e| matches!(e, Endpoint::AtInfinity))
            .count(),
        failed: ends
            .iter()
            .filter(|e| matches!(e, Endpoint::Failed))
            .count(),
    }
}

/// Solves a seeded random **complex** instance with `method` and returns the
/// path counts (diagnostic: both methods should report 40 finite endpoints).
pub fn generic_complex_counts(seed: u64, method: Method) -> Result<PathCounts, FkAllError> {
    let mut rng = SplitMix64::new(seed);
    let target = generic_params(&mut rng);
    let gamma = rng.unit_complex();
    let set = settings(method);
    match method {
        Method::Lengths | Method::Parameter => {
            let sd = start_data().map_err(FkAllError::StartSystem)?;
            let sys = QuadSystem::new(&target, &sd.patch);
            let hom = ParamSystem::new(&sd.params, &target, &sd.patch, gamma);
            let ends: Vec<_> = sd
                .solutions
                .par_iter()
                .map(|z| classify(&sys, &track(&hom, z, &set)))
                .collect();
            Ok(count(&ends, sd.solutions.len()))
        }
        Method::TotalDegree => {
            let patch = random_patch(&mut rng);
            let sys = QuadSystem::new(&target, &patch);
            let (ends, _) = run_total_degree(&sys, gamma, &set);
            Ok(count(&ends, ends.len()))
        }
    }
}

/// Number of cached start solutions and the total-degree runs it took
/// (computes the cache on first call).
pub fn start_system_info() -> Result<(usize, usize), FkAllError> {
    let sd = start_data().map_err(FkAllError::StartSystem)?;
    Ok((sd.solutions.len(), sd.runs))
}

/// Counts of one run.
#[derive(Debug, Clone, Copy, Default)]
struct RunCounts {
    at_infinity: usize,
    failed: usize,
    collisions: usize,
    /// Paths that ended at a regular finite root (two at one root count twice).
    regular_paths: usize,
    /// Paths that ended at a singular isolated root (a multiple root).
    singular_paths: usize,
}

/// Isolated finite endpoints and singular-endpoint statistics over all runs.
#[derive(Debug, Default)]
struct Collected {
    isolated: Vec<Vec8>,
    /// Per isolated endpoint: it was singular (a multiple root).
    singular: Vec<bool>,
    multiple: usize,
    positive_dim: usize,
    unresolved: usize,
}

/// Endpoints closer than this (relative) are one root (see [`Collected::add`]).
const SAME_ROOT: f64 = 1e-6;

impl Collected {
    /// Adds the endpoints of one run.
    fn add(&mut self, sys: &QuadSystem, ends: &[Endpoint]) -> RunCounts {
        let mut rc = RunCounts::default();
        let mut this_run: Vec<Vec8> = Vec::new();
        let same = |a: &Vec8, b: &Vec8| (a - b).norm() <= SAME_ROOT * (1.0 + b.norm());
        for e in ends {
            match e {
                Endpoint::Finite { z, rcond, reached } => {
                    if *reached && *rcond > 1e-8 {
                        rc.regular_paths += 1;
                        if this_run.iter().any(|w| same(w, z)) {
                            rc.collisions += 1;
                        }
                        this_run.push(*z);
                        if !self.isolated.iter().any(|w| same(w, z)) {
                            self.isolated.push(*z);
                            self.singular.push(false);
                        }
                        continue;
                    }
                    match local_dimension(sys, z) {
                        Local::Isolated => {
                            self.multiple += 1;
                            rc.singular_paths += 1;
                            match self.isolated.iter().position(|w| same(w, z)) {
                                Some(k) => self.singular[k] = true,
                                None => {
                                    self.isolated.push(*z);
                                    self.singular.push(true);
                                }
                            }
                        }
                        Local::PositiveDimensional => self.positive_dim += 1,
                        Local::Unresolved => self.unresolved += 1,
                    }
                }
                Endpoint::AtInfinity => rc.at_infinity += 1,
                Endpoint::Failed => rc.failed += 1,
            }
        }
        rc
    }
}

fn centroid(v: &[Vector3<f64>; 6]) -> Vector3<f64> {
    v.iter().sum::<Vector3<f64>>() / 6.0
}

/// A design reduced to the internal units: joints relative to their
/// centroids, divided by the characteristic length `scale`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Normalized {
    cb: Vector3<f64>,
    cp: Vector3<f64>,
    scale: f64,
    bn: [Vector3<f64>; 6],
    pn: [Vector3<f64>; 6],
}

impl Normalized {
    fn new(base: &[Vector3<f64>; 6], platform: &[Vector3<f64>; 6]) -> Result<Self, FkAllError> {
        let finite_in = base
            .iter()
            .chain(platform.iter())
            .all(|v| v.iter().all(|c| c.is_finite()));
        if !finite_in {
            return Err(FkAllError::NonFinite);
        }
        let cb = centroid(base);
        let cp = centroid(platform);
        let scale = base
            .iter()
            .map(|b| (b - cb).norm())
            .chain(platform.iter().map(|p| (p - cp).norm()))
            .fold(0.0, f64::max);
        if !scale.is_finite() || scale <= 0.0 {
            return Err(FkAllError::CoincidentJoints);
        }
        Ok(Self {
            cb,
            cp,
            scale,
            bn: std::array::from_fn(|i| (base[i] - cb) / scale),
            pn: std::array::from_fn(|i| (platform[i] - cp) / scale),
        })
    }

    /// The real target instance of `lengths` in internal units.
    fn target(&self, lengths: &[f64; 6]) -> Params {
        let qn: [f64; 6] = std::array::from_fn(|i| lengths[i] / self.scale);
        Params::from_real(&self.bn, &self.pn, &qn)
    }
}

fn check_lengths(lengths: &[f64; 6]) -> Result<(), FkAllError> {
    if !lengths.iter().all(|q| q.is_finite()) {
        return Err(FkAllError::NonFinite);
    }
    if let Some(i) = lengths.iter().position(|&q| q < 0.0) {
        return Err(FkAllError::NegativeLength(i));
    }
    Ok(())
}

/// All real assembly modes of the platform with base joints `base`,
/// platform joints `platform` and strut lengths `lengths`.
///
/// See the module docs for the method. Every returned pose satisfies all six
/// lengths to `opts.length_tol` (relative), poses are pairwise distinct.
/// Path counts, the `deficient` and `degenerate` flags and notes tell how
/// certain the answer is. With [`Method::Lengths`] (the default) the
/// per-design start solutions are computed on the first call for a design
/// and kept in a small process-wide cache (see [`PreparedDesign`]).
pub fn solve_all(
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
    lengths: &[f64; 6],
    opts: &HomotopyOptions,
) -> Result<AllSolutions, FkAllError> {
    let norm = Normalized::new(base, platform)?;
    check_lengths(lengths)?;
    let design = prepared::cached(base, platform)?;
    match opts.method {
        Method::Lengths => design.solve(lengths, opts),
        _ => {
            let count = design.start_solutions();
            let general =
                |q: &[f64; 6]| solve_general(&norm, base, platform, q, opts, count, Vec::new());
            let all = general(lengths)?;
            check_perturbed(all, &norm, base, platform, lengths, opts, general)
        }
    }
}

/// The parameter or total-degree homotopy (`opts.method`; `Lengths` is
/// read as `Parameter`), with retries; `design_count` is the design's own
/// solution count when known (for the completeness check).
pub(crate) fn solve_general(
    norm: &Normalized,
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
    lengths: &[f64; 6],
    opts: &HomotopyOptions,
    design_count: Option<usize>,
    mut notes: Vec<String>,
) -> Result<AllSolutions, FkAllError> {
    let target = norm.target(lengths);
    let method = match opts.method {
        Method::TotalDegree => Method::TotalDegree,
        _ => Method::Parameter,
    };
    let mut rng = SplitMix64::new(opts.seed);
    let set = settings(method);
    // Chart shared by all runs so that endpoints of different runs compare.
    let patch = match method {
        Method::TotalDegree => random_patch(&mut rng),
        _ => start_data().map_err(FkAllError::StartSystem)?.patch,
    };
    let sys = QuadSystem::new(&target, &patch);
    let mut acc = Collected::default();
    let (mut paths, mut runs, mut steps) = (0, 0, 0);
    let mut last = RunCounts::default();
    for run in 0..=opts.retries {
        let gamma = rng.unit_complex();
        let ends: Vec<Endpoint> = match method {
            Method::TotalDegree => {
                let (ends, n) = run_total_degree(&sys, gamma, &set);
                steps += n;
                ends
            }
            _ => {
                let sd = start_data().map_err(FkAllError::StartSystem)?;
                let hom = ParamSystem::new(&sd.params, &target, &sd.patch, gamma);
                // Paths are independent: rayon tracks them in parallel
                // (order, and so the result, as in a sequential run).
                let tracked: Vec<(usize, Endpoint)> = sd
                    .solutions
                    .par_iter()
                    .map(|z| {
                        let end = track(&hom, z, &set);
                        (end.steps, classify(&sys, &end))
                    })
                    .collect();
                steps += tracked.iter().map(|(n, _)| n).sum::<usize>();
                tracked.into_iter().map(|(_, e)| e).collect()
            }
        };
        runs = run + 1;
        paths = ends.len();
        last = acc.add(&sys, &ends);
        // Every isolated solution is the end of some path (Morgan–Sommese):
        // with no failed path and no two paths at one regular root, the
        // run is complete.
        if last.failed == 0 && last.collisions == 0 {
            break;
        }
        if acc.positive_dim > 0 {
            // Self-motion established: fresh gammas cannot make it isolated.
            break;
        }
    }
    if runs > 1 {
        notes.push(format!(
            "{runs} runs with different gammas were needed (last run: {} failed, {} path collisions)",
            last.failed, last.collisions
        ));
    }
    Ok(finish(
        norm,
        base,
        platform,
        lengths,
        opts,
        Run {
            acc,
            last,
            paths,
            runs,
            steps,
            design_count,
        },
        notes,
    ))
}

/// What the homotopy runs of one problem produced.
#[derive(Debug, Default)]
pub(crate) struct Run {
    acc: Collected,
    last: RunCounts,
    paths: usize,
    runs: usize,
    steps: usize,
    /// The design's own count of complex solutions, when known.
    design_count: Option<usize>,
}

/// Refined real modes of one problem, with the start (endpoint pose) of each.
struct Modes<'a> {
    base: &'a [Vector3<f64>; 6],
    platform: &'a [Vector3<f64>; 6],
    lengths: &'a [f64; 6],
    scale: f64,
    /// Length tolerance, length units.
    tol: f64,
    list: Vec<Assembly>,
    /// The scaled conditioning of each mode ([`refine::scaled_rcond`]).
    rconds: Vec<f64>,
    /// The accuracy of each mode ([`refine::newton_correction`]).
    accs: Vec<f64>,
}

/// What became of a candidate mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Added {
    /// A new mode.
    New,
    /// The same root as a listed mode.
    Same,
    /// Refinement did not meet the lengths.
    Rejected,
    /// Refinement left the start for a listed mode.
    Merged,
}

/// Scaled conditioning below which the partner of a near-double root is
/// looked for ([`refine::fold_partner`]).
const PARTNER_RCOND: f64 = 1e-4;

/// A polished pose that moved from its start by more than this (relative)
/// left the start's root (see [`Modes::polish`]).
const MOVED: f64 = 1e-6;

impl Modes<'_> {
    /// The root of `pose0` refined to the length tolerance: Newton, or when
    /// that fails, does not meet the tolerance or leaves the start (which
    /// the homotopy already put on a root), Gauss–Newton with a truncated
    /// pseudo-inverse (see [`refine`]). `Err(left)` when neither works;
    /// `left` says that Newton met the lengths at another root.
    fn polish(&self, pose0: &Pose, singular: bool, near_real: bool) -> Result<Pose, bool> {
        let ok = |p: &Pose| {
            let e = max_length_error(self.base, self.platform, self.lengths, p);
            e.is_finite() && e <= self.tol
        };
        let moved = if near_real {
            10.0 * refine::SINGULAR_REAL_TOL
        } else {
            MOVED
        };
        let near = |p: &Pose| refine::pose_distance(p, pose0, self.scale) <= moved * self.scale;
        let mut left = false;
        if !singular {
            if let Some(p) =
                refine::refine_pose(self.base, self.platform, self.lengths, pose0, self.scale)
            {
                if ok(&p) && near(&p) {
                    return Ok(p);
                }
                left = ok(&p);
            }
        }
        let q = refine::refine_singular(self.base, self.platform, self.lengths, pose0, self.scale);
        if ok(&q) && (singular || near(&q)) {
            Ok(q)
        } else {
            Err(left)
        }
    }

    /// The listed mode that is the same root as `pose` (scaled conditioning
    /// `rcond`, Newton correction `acc`): closer than the accuracy either is
    /// known to, the larger of four times the sum of their Newton
    /// corrections ([`refine::newton_correction`]; at a double root, where
    /// Newton halves the error, twice the distance of either point from
    /// it) and `10 ε κ` (ε the machine epsilon, κ the larger of the two
    /// condition numbers, capped at `1e-6`), and at least `1e-10`, relative
    /// to the characteristic length.
    fn same_as(&self, pose: &Pose, rcond: f64, acc: f64) -> Option<usize> {
        let s = self.scale;
        (0..self.list.len()).find(|&k| {
            let kappa = 1.0 / rcond.min(self.rconds[k]).max(f64::MIN_POSITIVE);
            let tol = (4.0 * (acc + self.accs[k]))
                .max((10.0 * f64::EPSILON * kappa).min(1e-6) * s)
                .max(1e-10 * s);
            refine::pose_distance(&self.list[k].pose, pose, s) <= tol
        })
    }

    /// Adds the refined root of `pose0` unless it is listed; `near_real`:
    /// the start is real only to [`refine::SINGULAR_REAL_TOL`], so it may
    /// be up to `1e-5` (relative) from its root.
    fn add(&mut self, pose0: &Pose, singular: bool, near_real: bool) -> Added {
        let pose = match self.polish(pose0, singular, near_real) {
            Ok(p) => p,
            Err(true) => return Added::Merged,
            Err(false) => return Added::Rejected,
        };
        self.push(pose, singular)
    }

    /// Lists a refined `pose` unless it is the same root as a listed mode.
    fn push(&mut self, pose: Pose, singular: bool) -> Added {
        let rc = refine::scaled_rcond(self.base, self.platform, &pose, self.scale);
        let acc =
            refine::newton_correction(self.base, self.platform, self.lengths, &pose, self.scale);
        if let Some(k) = self.same_as(&pose, rc, acc) {
            self.list[k].singular |= singular;
            return Added::Same;
        }
        self.list.push(Assembly {
            pose,
            condition: plucker_condition(self.base, self.platform, &pose, Moments::BaseOrigin),
            max_length_error: max_length_error(self.base, self.platform, self.lengths, &pose),
            singular: singular || rc <= SINGULAR_RCOND,
        });
        self.rconds.push(rc);
        self.accs.push(acc);
        Added::New
    }

    /// The partners of the near-double roots among the modes `range`
    /// ([`refine::fold_partner`]) that are not listed yet; returns how many
    /// were added.
    fn add_partners(&mut self, range: std::ops::Range<usize>) -> usize {
        let mut added = 0;
        for k in range {
            if self.rconds[k] > PARTNER_RCOND {
                continue;
            }
            let pose = self.list[k].pose;
            let Some(p) =
                refine::fold_partner(self.base, self.platform, self.lengths, &pose, self.scale)
            else {
                continue;
            };
            let e = max_length_error(self.base, self.platform, self.lengths, &p);
            if e.is_finite() && e <= self.tol && self.push(p, false) == Added::New {
                added += 1;
            }
        }
        added
    }
}

/// Realness test, pose refinement, deduplication, the partners of
/// near-double roots, and the certainty report.
fn finish(
    norm: &Normalized,
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
    lengths: &[f64; 6],
    opts: &HomotopyOptions,
    run: Run,
    mut notes: Vec<String>,
) -> AllSolutions {
    let Run {
        acc,
        last,
        paths,
        runs,
        steps,
        design_count,
    } = run;
    let (cb, cp, scale) = (norm.cb, norm.cp, norm.scale);
    let degenerate = acc.positive_dim > 0;
    let mut modes = Modes {
        base,
        platform,
        lengths,
        scale,
        tol: opts.length_tol * scale.max(1.0),
        list: Vec::new(),
        rconds: Vec::new(),
        accs: Vec::new(),
    };
    let (mut rejected, mut merged) = (0, 0);
    // Regular endpoints first: a singular one then only marks a listed mode.
    let mut order: Vec<usize> = (0..acc.isolated.len()).collect();
    order.sort_by_key(|&k| acc.singular[k]);
    let mut regular_modes = 0;
    for &k in &order {
        let singular = acc.singular[k];
        // Near-real: an ill-conditioned root is real only to about `ε κ`;
        // treated as a singular endpoint (a candidate that must meet the
        // lengths, not a lost mode when it does not).
        let (w, near_real) = match refine::real_study(&acc.isolated[k], opts.real_tol) {
            Some(w) => (w, singular),
            None => match refine::real_study(
                &acc.isolated[k],
                opts.real_tol.max(refine::SINGULAR_REAL_TOL),
            ) {
                Some(w) => (w, true),
                None => continue,
            },
        };
        let pn = refine::pose_of(&w);
        let pose0 = Pose {
            t: pn.t * scale + cb - pn.r * cp,
            r: pn.r,
        };
        match modes.add(&pose0, singular, near_real) {
            Added::New | Added::Same => {}
            // A singular or near-real endpoint that is not real to the
            // length tolerance is a complex pair near a real fold, not a
            // lost mode.
            Added::Rejected | Added::Merged if near_real => {}
            Added::Rejected => rejected += 1,
            Added::Merged => merged += 1,
        }
        if !singular {
            regular_modes = modes.list.len();
        }
    }
    // Partners of near-double regular roots count as found solutions; those
    // of singular endpoints are the endpoint's own multiplicity.
    let listed = modes.list.len();
    let partners = modes.add_partners(0..regular_modes);
    let singular_partners = modes.add_partners(regular_modes..listed);
    let solutions = modes.list;
    let multiple = acc.multiple;
    let finite = acc.isolated.len();
    let (at_inf, failed) = (last.at_infinity, last.failed);
    if degenerate {
        notes.push(
            format!(
                "positive-dimensional solution set (self-motion): {} path(s) ended on it; those poses are not reported",
                acc.positive_dim
            ),
        );
    }
    if acc.unresolved > 0 {
        notes.push(format!(
            "{} singular endpoint(s) could not be resolved",
            acc.unresolved
        ));
    }
    if multiple > 0 {
        notes.push(format!(
            "{multiple} singular isolated endpoint(s) (multiple roots)"
        ));
    }
    if partners + singular_partners > 0 {
        notes.push(format!(
            "{} real mode(s) found as the partner of a near-double root",
            partners + singular_partners
        ));
    }
    if rejected > 0 {
        notes.push(format!(
            "{rejected} near-real endpoint(s) failed pose refinement to the length tolerance"
        ));
    }
    if merged > 0 {
        notes.push(format!(
            "{merged} real endpoint(s) refined onto another mode"
        ));
    }
    let deficient = finite < GENERIC_COUNT;
    if deficient && design_count.is_none() {
        notes.push(format!(
            "only {finite} of {GENERIC_COUNT} isolated finite solutions ({at_inf} paths at infinity, {failed} failed)"
        ));
    }
    let regular_distinct = acc.singular.iter().filter(|s| !**s).count();
    let counted = regular_distinct + last.singular_paths + partners;
    let complete_reason = completeness(&Completeness {
        degenerate,
        unresolved: acc.unresolved,
        failed,
        rejected,
        merged,
        counted,
        expected: design_count,
        at_infinity: at_inf,
    });
    AllSolutions {
        real: solutions.len(),
        solutions,
        paths,
        finite,
        at_infinity: at_inf,
        failed,
        generic_count: GENERIC_COUNT,
        deficient,
        design_count,
        degenerate,
        runs,
        steps,
        complete: complete_reason.is_none(),
        complete_reason,
        notes,
    }
}

/// Relative size of the length perturbations of [`check_perturbed`].
const CHECK_PERTURBATION: f64 = 1e-6;

/// Perturbed problems [`check_perturbed`] solves.
const CHECK_RUNS: usize = 2;

/// The check of an answer that is not complete: the problem is solved
/// again (by `solve`, without this check) at [`CHECK_RUNS`] sets of lengths
/// perturbed by up to [`CHECK_PERTURBATION`] (relative, seeded), where the
/// coincidence that lost endpoints is broken, and each real mode found
/// there is polished back at the exact lengths (Newton, else Gauss–Newton
/// with a truncated pseudo-inverse) and added when it is new. A complete
/// answer is returned unchanged: the check costs nothing on ordinary poses.
pub(crate) fn check_perturbed(
    mut all: AllSolutions,
    norm: &Normalized,
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
    lengths: &[f64; 6],
    opts: &HomotopyOptions,
    solve: impl Fn(&[f64; 6]) -> Result<AllSolutions, FkAllError>,
) -> Result<AllSolutions, FkAllError> {
    if all.complete || all.degenerate {
        return Ok(all);
    }
    let scale = norm.scale;
    let mut modes = Modes {
        base,
        platform,
        lengths,
        scale,
        tol: opts.length_tol * scale.max(1.0),
        rconds: all
            .solutions
            .iter()
            .map(|a| refine::scaled_rcond(base, platform, &a.pose, scale))
            .collect(),
        accs: all
            .solutions
            .iter()
            .map(|a| refine::newton_correction(base, platform, lengths, &a.pose, scale))
            .collect(),
        list: std::mem::take(&mut all.solutions),
    };
    let before = modes.list.len();
    let mut rng = SplitMix64::new(opts.seed ^ 0xC4EC_0000_0001);
    for _ in 0..CHECK_RUNS {
        let q: [f64; 6] =
            std::array::from_fn(|i| lengths[i] * (1.0 + CHECK_PERTURBATION * rng.range(-1.0, 1.0)));
        let Ok(near) = solve(&q) else { continue };
        for a in &near.solutions {
            let ok = |p: &Pose| {
                let e = max_length_error(base, platform, lengths, p);
                e.is_finite() && e <= modes.tol
            };
            let p = refine::refine_pose(base, platform, lengths, &a.pose, scale)
                .filter(|p| ok(p))
                .or_else(|| {
                    Some(refine::refine_singular(
                        base, platform, lengths, &a.pose, scale,
                    ))
                    .filter(|p| ok(p))
                });
            if let Some(p) = p {
                modes.push(p, false);
            }
        }
    }
    let found = modes.list.len() - before;
    let partners = modes.add_partners(before..modes.list.len());
    if found + partners > 0 {
        all.notes.push(format!(
            "{} further real mode(s) found by the completeness check (the lengths perturbed by {CHECK_PERTURBATION:e}, each mode polished back)",
            found + partners
        ));
    }
    all.solutions = modes.list;
    all.real = all.solutions.len();
    Ok(all)
}

/// What the completeness check of [`finish`] looks at.
struct Completeness {
    degenerate: bool,
    unresolved: usize,
    failed: usize,
    rejected: usize,
    merged: usize,
    /// Finite endpoints with multiplicity, plus partners of near-double roots.
    counted: usize,
    /// The design's count, when known.
    expected: Option<usize>,
    at_infinity: usize,
}

/// `None` when the answer is complete, else the reasons, joined by `; `.
fn completeness(c: &Completeness) -> Option<String> {
    let mut why = Vec::new();
    if c.degenerate {
        why.push("a positive-dimensional solution set (self-motion)".to_string());
    }
    if c.unresolved > 0 {
        why.push(format!("{} unresolved singular endpoint(s)", c.unresolved));
    }
    match c.expected {
        None => why.push(
            "the design's solution count is unknown (it is special at generic lengths)".into(),
        ),
        Some(n) if c.counted != n => why.push(format!(
            "{} of the design's {n} finite solutions accounted for ({} paths at infinity, {} failed)",
            c.counted, c.at_infinity, c.failed
        )),
        Some(_) => {}
    }
    if c.rejected > 0 {
        why.push(format!(
            "{} near-real endpoint(s) failed refinement",
            c.rejected
        ));
    }
    if c.merged > 0 {
        why.push(format!(
            "{} real endpoint(s) merged into another mode",
            c.merged
        ));
    }
    (!why.is_empty()).then(|| why.join("; "))
}

/// A random general 6-6 design (base joints in a cube of half-width 1,
/// platform joints of 0.6, both flattened to ±0.3 of that in z) and the
/// lengths of one ordinary pose, for the solver's unit tests.
#[cfg(test)]
pub(crate) fn random_problem(seed: u64) -> ([Vector3<f64>; 6], [Vector3<f64>; 6], [f64; 6]) {
    let mut rng = SplitMix64::new(seed);
    let mut pt =
        |r: f64| Vector3::new(rng.range(-r, r), rng.range(-r, r), rng.range(-0.3, 0.3) * r);
    let b: [Vector3<f64>; 6] = std::array::from_fn(|_| pt(1.0));
    let p: [Vector3<f64>; 6] = std::array::from_fn(|_| pt(0.6));
    let pose = Pose {
        t: Vector3::new(0.1, -0.05, 1.2),
        r: crate::pose::rot_rpy(0.1, 0.2, -0.3),
    };
    let q: [f64; 6] = std::array::from_fn(|i| (pose.apply(&p[i]) - b[i]).norm());
    (b, p, q)
}

#[cfg(test)]
mod completeness_check_tests {
    use super::*;

    /// The completeness check, given an answer with one real mode taken
    /// out and marked incomplete, finds that mode again (from perturbed
    /// lengths, polished back) and leaves the others as they were; a
    /// complete answer is returned unchanged.
    #[test]
    fn the_check_finds_a_mode_missing_from_an_incomplete_answer() {
        let (b, p, q) = random_problem(2024);
        let opts = HomotopyOptions::default();
        let full = solve_all(&b, &p, &q, &opts).unwrap();
        assert!(full.complete && full.solutions.len() >= 2, "{full:?}");
        let norm = Normalized::new(&b, &p).unwrap();
        let solve = |l: &[f64; 6]| solve_all(&b, &p, l, &opts);
        let same = check_perturbed(full.clone(), &norm, &b, &p, &q, &opts, solve).unwrap();
        assert_eq!(same, full);
        for k in [0, full.solutions.len() - 1] {
            let mut cut = full.clone();
            let gone = cut.solutions.remove(k);
            cut.complete = false;
            let back = check_perturbed(cut, &norm, &b, &p, &q, &opts, solve).unwrap();
            assert_eq!(back.solutions.len(), full.solutions.len(), "{back:?}");
            let close = |a: &Assembly| {
                (a.pose.t - gone.pose.t).norm() < 1e-7 && (a.pose.r - gone.pose.r).norm() < 1e-7
            };
            assert_eq!(back.solutions.iter().filter(|a| close(a)).count(), 1);
            assert!(
                back.notes.iter().any(|n| n.contains("completeness check")),
                "{:?}",
                back.notes
            );
        }
    }
}
