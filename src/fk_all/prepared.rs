//! Per-design start solutions for the length homotopy, and their cache.
//!
//! Items: [`PreparedDesign`], [`cached`].
//!
//! A design is prepared once: the generic parameter homotopy (40 paths
//! from the cached generic instance) solves the design at seeded random
//! **complex** squared lengths `q²₀`. The finite solutions found there are
//! every isolated solution of the design's family (for a general design
//! 40; fewer for special ones, e.g. 16 for the 3-6 platform), so each new
//! set of lengths needs only those paths, tracked along the length
//! homotopy of [`super::lengths`].
//!
//! Certainty of the preparation: a run counts only without failed paths and
//! without two paths at one root; when fewer than 40 solutions are found a
//! second run with a fresh gamma must find no new one. A design with a
//! singular endpoint at generic lengths (a positive-dimensional solution
//! set, or multiple roots for every length) is not prepared: its problems
//! go to the parameter homotopy, which reports the degeneracy.

use std::sync::{Arc, Mutex};

use nalgebra::Vector3;
use rayon::prelude::*;

use super::complex::{Vec8, C};
use super::endgame::{classify, Endpoint};
use super::formulation::{ParamSystem, Params, QuadSystem};
use super::lengths::{track_lengths, AtEnd, LengthSystem, RealLegs, TaylorSettings};
use super::start::start_data;
use super::tracker::track;
use super::{
    check_lengths, check_perturbed, finish, settings, solve_general, AllSolutions, Collected,
    FkAllError, HomotopyOptions, Method, Normalized, Run, GENERIC_COUNT,
};
use crate::rng::SplitMix64;

/// Seed of the start lengths and gammas of a preparation (fixed for
/// reproducibility; any value works).
const DESIGN_SEED: u64 = 0xD35_1607_0040;

/// Preparation runs at most.
const PREP_RUNS: usize = 4;

/// Paths per rayon task of a prepared solve.
const PATHS_PER_TASK: usize = 5;

/// A design with its start solutions: solves many sets of lengths quickly.
#[derive(Debug, Clone)]
pub struct PreparedDesign {
    base: [Vector3<f64>; 6],
    platform: [Vector3<f64>; 6],
    norm: Normalized,
    start: Option<LengthStart>,
}

/// Start of the length homotopy.
#[derive(Debug, Clone)]
struct LengthStart {
    legs: RealLegs,
    q0: [C; 6],
    patch: Vec8,
    solutions: Vec<Vec8>,
}

impl PreparedDesign {
    /// Prepares the design with base joints `base` and platform joints
    /// `platform` (see the module docs). Costs about one parameter
    /// homotopy run (two for special designs).
    pub fn new(base: &[Vector3<f64>; 6], platform: &[Vector3<f64>; 6]) -> Result<Self, FkAllError> {
        let norm = Normalized::new(base, platform)?;
        let sd = start_data().map_err(FkAllError::StartSystem)?;
        let mut rng = SplitMix64::new(DESIGN_SEED);
        let q0: [C; 6] = std::array::from_fn(|_| C::new(1.0, 0.0) + rng.complex());
        let c3 = |v: &Vector3<f64>| v.map(|e| C::new(e, 0.0));
        let params = Params {
            b: std::array::from_fn(|i| c3(&norm.bn[i])),
            p: std::array::from_fn(|i| c3(&norm.pn[i])),
            q2: q0,
        };
        let sys = QuadSystem::new(&params, &sd.patch);
        let set = settings(Method::Parameter);
        let mut acc = Collected::default();
        let mut clean_runs = 0;
        let mut start = None;
        for _ in 0..PREP_RUNS {
            let hom = ParamSystem::new(&sd.params, &params, &sd.patch, rng.unit_complex());
            let ends: Vec<Endpoint> = sd
                .solutions
                .par_iter()
                .map(|z| classify(&sys, &track(&hom, z, &set)))
                .collect();
            let before = acc.isolated.len();
            let rc = acc.add(&sys, &ends);
            if acc.multiple + acc.positive_dim + acc.unresolved > 0 {
                // Singular endpoints at generic lengths: special for every
                // length, left to the general solver.
                break;
            }
            if rc.failed > 0 || rc.collisions > 0 {
                continue;
            }
            let new = acc.isolated.len() - before;
            clean_runs += 1;
            if acc.isolated.len() == GENERIC_COUNT || (clean_runs >= 2 && new == 0) {
                start = Some(LengthStart {
                    legs: RealLegs::new(&norm.bn, &norm.pn),
                    q0,
                    patch: sd.patch,
                    solutions: acc.isolated,
                });
                break;
            }
        }
        Ok(Self {
            base: *base,
            platform: *platform,
            norm,
            start,
        })
    }

    /// Number of start solutions (paths per problem), `None` when the
    /// design could not be prepared and problems go to the parameter homotopy.
    pub fn start_solutions(&self) -> Option<usize> {
        self.start.as_ref().map(|s| s.solutions.len())
    }

    /// All real assembly modes for `lengths` (as [`super::solve_all`] with
    /// [`Method::Lengths`]). When a path of the length homotopy fails or two
    /// paths meet, the problem is solved again with the parameter homotopy
    /// and a note says so.
    pub fn solve(
        &self,
        lengths: &[f64; 6],
        opts: &HomotopyOptions,
    ) -> Result<AllSolutions, FkAllError> {
        let set = TaylorSettings::default();
        let all = self.solve_with(lengths, opts, &set)?;
        check_perturbed(
            all,
            &self.norm,
            &self.base,
            &self.platform,
            lengths,
            opts,
            |q| self.solve_with(q, opts, &set),
        )
    }

    /// [`Self::solve`] with the given step control, without the check of
    /// an incomplete answer at perturbed lengths.
    fn solve_with(
        &self,
        lengths: &[f64; 6],
        opts: &HomotopyOptions,
        set: &TaylorSettings,
    ) -> Result<AllSolutions, FkAllError> {
        check_lengths(lengths)?;
        let fallback = |note: String| {
            let opts = HomotopyOptions {
                method: Method::Parameter,
                ..*opts
            };
            solve_general(
                &self.norm,
                &self.base,
                &self.platform,
                lengths,
                &opts,
                self.start_solutions(),
                vec![note],
            )
        };
        let Some(st) = &self.start else {
            return fallback(
                "design special at generic lengths: solved with the parameter homotopy".into(),
            );
        };
        let target = self.norm.target(lengths);
        let hom = LengthSystem {
            legs: st.legs,
            q0: st.q0,
            dq: std::array::from_fn(|i| target.q2[i] - st.q0[i]),
            patch: st.patch,
        };
        let sys = QuadSystem::new(&target, &st.patch);
        // Short paths (4–30 steps): rayon tasks of a few paths each
        // rather than one per path.
        let tracked: Vec<(usize, Endpoint)> = st
            .solutions
            .par_iter()
            .with_min_len(PATHS_PER_TASK)
            .map(|z| {
                let end = track_lengths(&hom, z, set);
                (end.steps, classify(&AtEnd(&hom), &end))
            })
            .collect();
        let steps = tracked.iter().map(|(n, _)| n).sum::<usize>();
        let ends: Vec<Endpoint> = tracked.into_iter().map(|(_, e)| e).collect();
        let mut acc = Collected::default();
        let last = acc.add(&sys, &ends);
        let mut notes = Vec::new();
        let count = st.solutions.len();
        if count < GENERIC_COUNT {
            let layout = crate::geometry::layout_name(&self.base, &self.platform);
            notes.push(if layout == "6-6" {
                format!("special design: {count} complex solutions for generic lengths (a general 6-6 platform has {GENERIC_COUNT}), so {count} paths were tracked")
            } else {
                format!("{layout} layout: {count} complex solutions for generic lengths (a general 6-6 platform has {GENERIC_COUNT}), so {count} paths were tracked")
            });
        }
        if last.failed > 0 || last.collisions > 0 {
            return fallback(format!(
                "length homotopy: {} failed path(s), {} collision(s); solved again with the parameter homotopy",
                last.failed, last.collisions
            ));
        }
        Ok(finish(
            &self.norm,
            &self.base,
            &self.platform,
            lengths,
            opts,
            Run {
                acc,
                last,
                paths: ends.len(),
                runs: 1,
                steps,
                design_count: Some(count),
            },
            notes,
        ))
    }
}

type Key = [u64; 36];

fn key(base: &[Vector3<f64>; 6], platform: &[Vector3<f64>; 6]) -> Key {
    let mut k = [0u64; 36];
    for (slot, v) in k
        .iter_mut()
        .zip(base.iter().chain(platform.iter()).flat_map(|v| v.iter()))
    {
        *slot = v.to_bits();
    }
    k
}

/// Designs kept at most.
const CACHE_SIZE: usize = 16;

static CACHE: Mutex<Vec<(Key, Arc<PreparedDesign>)>> = Mutex::new(Vec::new());

/// The prepared design for `base`/`platform`, from the cache or prepared now
/// (the oldest entry is dropped when the cache is full).
pub(crate) fn cached(
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
) -> Result<Arc<PreparedDesign>, FkAllError> {
    let k = key(base, platform);
    if let Some((_, d)) = CACHE
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .iter()
        .find(|(kk, _)| *kk == k)
    {
        return Ok(Arc::clone(d));
    }
    // Prepared outside the lock: other designs are not held up.
    let d = Arc::new(PreparedDesign::new(base, platform)?);
    let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    if !cache.iter().any(|(kk, _)| *kk == k) {
        if cache.len() >= CACHE_SIZE {
            cache.remove(0);
        }
        cache.push((k, Arc::clone(&d)));
    }
    Ok(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A general design is prepared with 40 start solutions: each a root of
    /// the design's system at the start lengths (residual of the
    /// independent quadric form), pairwise distinct, so every root.
    #[test]
    fn preparation_finds_every_root_at_the_start_lengths() {
        for seed in [5u64, 2024] {
            let (b, p, _) = crate::fk_all::random_problem(seed);
            let design = PreparedDesign::new(&b, &p).unwrap();
            let st = design.start.as_ref().expect("prepared");
            assert_eq!(st.solutions.len(), GENERIC_COUNT);
            let c3 = |v: &Vector3<f64>| v.map(|e| C::new(e, 0.0));
            let params = Params {
                b: std::array::from_fn(|i| c3(&design.norm.bn[i])),
                p: std::array::from_fn(|i| c3(&design.norm.pn[i])),
                q2: st.q0,
            };
            let a = crate::fk_all::formulation::quadrics(&params);
            for (k, z) in st.solutions.iter().enumerate() {
                let scale = 1.0 + z.norm_squared();
                for m in &a {
                    assert!((z.transpose() * m * z)[0].norm() < 1e-10 * scale);
                }
                assert!((st.patch.dot(z) - C::new(1.0, 0.0)).norm() < 1e-12);
                for w in &st.solutions[..k] {
                    assert!((z - w).norm() > 1e-6 * (1.0 + z.norm()));
                }
            }
        }
    }

    /// When the length homotopy fails (here: a step budget of one try per
    /// path), the problem is solved again by the parameter homotopy.
    #[test]
    fn failed_length_homotopy_falls_back_to_the_parameter_homotopy() {
        let (b, p, q) = crate::fk_all::random_problem(77);
        let design = PreparedDesign::new(&b, &p).unwrap();
        let opts = HomotopyOptions::default();
        let starved = TaylorSettings {
            max_tries: 1,
            ..TaylorSettings::default()
        };
        let res = design.solve_with(&q, &opts, &starved).unwrap();
        assert!(
            res.notes
                .iter()
                .any(|n| n.contains("solved again with the parameter homotopy")),
            "{:?}",
            res.notes
        );
        let normal = design.solve(&q, &opts).unwrap();
        assert!(normal.notes.is_empty());
        assert_eq!((res.finite, res.real), (normal.finite, normal.real));
        for a in &normal.solutions {
            assert!(res.solutions.iter().any(
                |c| (c.pose.t - a.pose.t).norm() < 1e-8 && (c.pose.r - a.pose.r).norm() < 1e-8
            ));
        }
    }
}
