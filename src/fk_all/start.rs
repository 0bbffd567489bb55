//! Start systems: the total-degree homotopy with the gamma trick, the
//! seeded random generic complex instance and the cached 40 start
//! solutions of the parameter homotopy.
//!
//! Items: [`TotalDegree`], [`total_degree_starts`], [`StartData`],
//! [`start_data`] (random numbers from [`crate::rng::SplitMix64`]).
//!
//! References: Morgan & Sommese, "Coefficient-parameter polynomial
//! continuation", Appl. Math. Comput. 29 (1989) (parameter homotopy);
//! Sommese & Wampler (2005), §8.4 (gamma trick).
//!
//! The total-degree homotopy is `H(z, s) = (1 − s)·γ·G(z) + s·F(z)` with
//! `G_j = z_j² − 1` for the seven quadrics and `G_7 = z_7 − 1` for the
//! patch: 2⁷ = 128 start points `z_j = ±1`.

use std::sync::OnceLock;

use rayon::prelude::*;

use super::complex::{random_patch, Mat8, Vec8, C, NV};
use super::endgame::{classify, Endpoint};
use super::formulation::{generic_params, Params, QuadSystem};
use super::tracker::{track, Homotopy, PathTracking};
use crate::rng::SplitMix64;

/// Total-degree homotopy `(1 − s)·γ·G + s·F`.
pub(crate) struct TotalDegree<'a> {
    /// Target system.
    pub target: &'a QuadSystem,
    /// The gamma constant.
    pub gamma: C,
}

impl Homotopy for TotalDegree<'_> {
    fn eval(&self, z: &Vec8, s: f64, want_ds: bool) -> (Vec8, Mat8, Vec8) {
        let (f, jf) = self.target.eval(z);
        let mut g = Vec8::zeros();
        let mut jg = Mat8::zeros();
        for k in 0..7 {
            g[k] = z[k] * z[k] - 1.0;
            jg[(k, k)] = z[k] * 2.0;
        }
        g[7] = z[7] - 1.0;
        jg[(7, 7)] = C::new(1.0, 0.0);
        let a = self.gamma * (1.0 - s);
        let h = g * a + f * C::from(s);
        let hz = jg * a + jf * C::from(s);
        let hs = if want_ds {
            f - g * self.gamma
        } else {
            Vec8::zeros()
        };
        (h, hz, hs)
    }
}

/// The 128 start points of [`TotalDegree`].
pub(crate) fn total_degree_starts() -> Vec<Vec8> {
    (0..128u32)
        .map(|mask| {
            Vec8::from_fn(|k, _| {
                if k < 7 && mask & (1 << k) != 0 {
                    C::new(-1.0, 0.0)
                } else {
                    C::new(1.0, 0.0)
                }
            })
        })
        .collect()
}

/// Runs the total-degree homotopy on `target` and classifies every
/// endpoint; also returns the accepted steps.
pub(crate) fn run_total_degree(
    target: &QuadSystem,
    gamma: C,
    set: &PathTracking,
) -> (Vec<Endpoint>, usize) {
    let hom = TotalDegree { target, gamma };
    // Paths are independent: rayon tracks them in parallel (order, and so
    // the result, as in a sequential run).
    let tracked: Vec<(usize, Endpoint)> = total_degree_starts()
        .par_iter()
        .map(|z0| {
            let end = track(&hom, z0, set);
            (end.steps, classify(target, &end))
        })
        .collect();
    let steps = tracked.iter().map(|(n, _)| n).sum();
    (tracked.into_iter().map(|(_, e)| e).collect(), steps)
}

/// The generic instance and its 40 solutions, the start of every parameter homotopy.
#[derive(Debug, Clone)]
pub(crate) struct StartData {
    /// Generic complex parameters.
    pub params: Params,
    /// Patch of the chart.
    pub patch: Vec8,
    /// The finite, nonsingular, pairwise distinct solutions.
    pub solutions: Vec<Vec8>,
    /// Total-degree runs that were needed.
    pub runs: usize,
}

/// Seed of the generic instance (any value works; fixed for reproducibility).
const START_SEED: u64 = 0x5EED_0040_57E9_A27D;

/// Distinct finite nonsingular endpoints (relative distance `1e-6`).
pub(crate) fn distinct_finite(ends: &[Endpoint], into: &mut Vec<Vec8>) {
    for e in ends {
        if let Endpoint::Finite { z, rcond, reached } = e {
            if *reached
                && *rcond > 1e-10
                && !into
                    .iter()
                    .any(|w| (w - z).norm() <= 1e-6 * (1.0 + z.norm()))
            {
                into.push(*z);
            }
        }
    }
}

/// Computes the start data: total-degree runs with fresh gammas until the
/// 40 solutions are found (at most eight runs).
pub(crate) fn compute_start_data(seed: u64) -> Result<StartData, String> {
    let mut rng = SplitMix64::new(seed);
    let params = generic_params(&mut rng);
    let patch = random_patch(&mut rng);
    let sys = QuadSystem::new(&params, &patch);
    let mut sols = Vec::new();
    let set = PathTracking::default();
    for run in 1..=8 {
        let (ends, _) = run_total_degree(&sys, rng.unit_complex(), &set);
        distinct_finite(&ends, &mut sols);
        if sols.len() >= GENERIC_COUNT {
            if sols.len() > GENERIC_COUNT {
                return Err(format!(
                    "{} generic solutions, expected {GENERIC_COUNT}",
                    sols.len()
                ));
            }
            return Ok(StartData {
                params,
                patch,
                solutions: sols,
                runs: run,
            });
        }
    }
    Err(format!(
        "total-degree homotopy found {} of {GENERIC_COUNT} generic solutions",
        sols.len()
    ))
}

/// Complex solution count of a general 6-6 platform.
pub const GENERIC_COUNT: usize = 40;

static START: OnceLock<Result<StartData, String>> = OnceLock::new();

/// The cached start data (computed on first use).
pub(crate) fn start_data() -> Result<&'static StartData, String> {
    START
        .get_or_init(|| compute_start_data(START_SEED))
        .as_ref()
        .map_err(|e| e.clone())
}

// Keep the constant in one place for the dimension checks above.
const _: () = assert!(NV == 8);
