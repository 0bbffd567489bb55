//! CMA-ES, the covariance matrix adaptation evolution strategy with
//! weighted recombination, cumulative step-size adaptation and rank-one +
//! rank-μ covariance updates, with the active (negative-weight) update, of
//! N. Hansen, "The CMA Evolution Strategy: A Tutorial", arXiv:1604.00772
//! (2016), Table 1 (eq. 49–58) and Fig. 7, with the constants of Hansen's
//! pycma 4 where they differ (the step-size constants and the learning
//! rates, those of pycma for λ ≥ 6, below which pycma samples in mirrored
//! pairs; a change of log σ clipped to ±1; no coordinate's standard
//! deviation beyond a third of the box), and
//! IPOP restarts (A. Auger, N. Hansen, "A restart CMA evolution strategy
//! with increasing population size", CEC 2005).
//!
//! Constraints: candidates are ranked by Deb's feasibility rules
//! ([`super::feasibility_order`]), which is all CMA-ES needs, being
//! rank-based. Bounds: the distribution lives on the unbounded genotype
//! `x`; a candidate is evaluated at its phenotype, `x` folded periodically
//! into `[−w, 1 + w]` (mirrored at its ends) and then projected onto
//! `[0, 1]`, with `w` = [`BOUND_PLATEAU`]. The genotype–phenotype map is
//! continuous and the identity inside the box, as pycma's `BoundTransform`
//! (N. Hansen, pycma, `cma.transformations.BoxConstraintsLinQuadTransformation`),
//! whose quadratic transition zones are here flat: every genotype within
//! `2w` outside a bound (the `w` of the widened box and its mirror image)
//! is evaluated exactly on it, so a
//! design can sit exactly on a bound with positive probability. The update
//! uses the genotype throughout (never a repaired point), so no repair
//! distorts the distribution, and the fold makes the landscape periodic
//! (period `2 + 4w`): a mean that leaves the box sees mirror images of the
//! box, never a flat region.
//!
//! Restarts (IPOP): when a run stops (TolX, TolFun, NoEffectAxis,
//! NoEffectCoord or ConditionCov of the tutorial's Appendix B.3, with
//! pycma's tolerances `1e-11`), it starts again from a uniform random point
//! of the box with the initial step and twice the population, up to a
//! given number of restarts.

use std::collections::VecDeque;

use nalgebra::{DMatrix, DVector};

use super::{feasibility_order, Fitness, Optimizer};
use crate::rng::SplitMix64;

/// pycma's `tolx`: a run stops when every coordinate's standard deviation
/// (and its evolution path) is below this, on the unit box.
const TOL_X: f64 = 1e-11;
/// pycma's `tolfun`: a run stops when the objective values of a feasible
/// generation, and the best of the recent ones, span less than this.
const TOL_FUN: f64 = 1e-11;
/// A run stops when the condition number of C exceeds this.
const MAX_CONDITION: f64 = 1e14;
/// The widening of the box, as a fraction of its width, before the fold
/// (pycma's transition zone at a lower bound of 0, `(1 + |lb|)/20`); with
/// its mirror image the plateau of genotypes evaluated on a bound is
/// `2w` wide.
const BOUND_PLATEAU: f64 = 0.05;

/// The largest standard deviation of a coordinate, a fraction of the box
/// width (pycma's `maxstd_boundrange`; see [`CmaEs::cap_deviations`]).
const MAX_STD: f64 = 1.0 / 3.0;

/// The default population for `n` parameters, `4 + ⌊3 ln n⌋` (the tutorial's
/// Table 1).
pub(crate) fn default_population(n: usize) -> usize {
    4 + (3.0 * (n.max(1) as f64).ln()).floor() as usize
}

/// The strategy parameters of one population size (the tutorial's
/// Table 1, eq. 49–58, with `α_cov = 2`), with pycma 4's step-size
/// constants and learning rates where they differ (noted below): on the
/// optimiser benchmark (`benches/optimizers/`) they lowered the median best
/// over 30 seeds on each problem.
#[derive(Debug, Clone)]
struct Params {
    lambda: usize,
    /// Recombination weights of all `λ` ranks: positive for the best `μ`,
    /// summing to 1 (eq. 53); negative for the rest, summing to
    /// `−min(α_μ⁻, α_μeff⁻, α_posdef⁻)` (eq. 50–53), for the active update.
    weights: Vec<f64>,
    mu: usize,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    chi_n: f64,
}

impl Params {
    fn new(n: usize, lambda: usize) -> Self {
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=lambda)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let pos_sum: f64 = raw[..mu].iter().sum();
        let pos_sq: f64 = raw[..mu].iter().map(|w| w * w).sum();
        let mu_eff = pos_sum * pos_sum / pos_sq;
        let neg: Vec<f64> = raw[mu..].iter().copied().filter(|w| *w < 0.0).collect();
        let neg_sum: f64 = neg.iter().map(|w| w.abs()).sum();
        let neg_sq: f64 = neg.iter().map(|w| w * w).sum();
        let mu_eff_neg = if neg_sq > 0.0 {
            neg_sum * neg_sum / neg_sq
        } else {
            0.0
        };
        // pycma 4's step-size constants: c_σ = min(1/2, (μ_eff + 2) /
        // (n + μ_eff + 3)) and d_σ with its small-dimension factor
        // (`cma.sigma_adaptation.CMAAdaptSigmaCSA.compute_cs`/`compute_damps`,
        // where the tutorial has `n + μ_eff + 5` and no factor).
        let c_sigma = ((mu_eff + 2.0) / (nf + mu_eff + 3.0)).min(0.5);
        let damp_factor = (3.0 * (1.0 - 0.5f64.powf(nf / 9.0))).max(1.0);
        let d_sigma = 1.0
            + 2.0 * (damp_factor * ((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0)
            + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        // pycma's learning rates: c₁ scaled by min(1, λ/6), and c_μ with
        // its rank-μ offset 1/4 (`cma.options_parameters.CMAParameters`).
        let c_1 = (lambda as f64 / 6.0).min(1.0) * 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu = (1.0 - c_1)
            .min(2.0 * (0.25 + mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        // eq. 50–52: the negative weights' total.
        let alpha_mu = 1.0 + c_1 / c_mu;
        let alpha_mu_eff = 1.0 + 2.0 * mu_eff_neg / (mu_eff + 2.0);
        let alpha_posdef = (1.0 - c_1 - c_mu) / (nf * c_mu);
        let neg_total = alpha_mu.min(alpha_mu_eff).min(alpha_posdef);
        let weights = raw
            .iter()
            .map(|&w| {
                if w >= 0.0 {
                    w / pos_sum
                } else {
                    neg_total * w / neg_sum
                }
            })
            .collect();
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Self {
            lambda,
            weights,
            mu,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
        }
    }

    /// Generations of the TolFun history, `10 + ⌈30n/λ⌉`.
    fn history(&self, n: usize) -> usize {
        10 + (30 * n).div_ceil(self.lambda)
    }
}

/// CMA-ES state.
#[derive(Debug, Clone)]
pub(crate) struct CmaEs {
    n: usize,
    sigma0: f64,
    /// Restarts still allowed.
    restarts_left: usize,
    p: Params,
    mean: DVector<f64>,
    sigma: f64,
    p_sigma: DVector<f64>,
    p_c: DVector<f64>,
    c: DMatrix<f64>,
    /// Eigenvectors of C (columns) and the square roots of its eigenvalues.
    b: DMatrix<f64>,
    d: DVector<f64>,
    /// Generations since the (re)start.
    generation: usize,
    /// The best objective of each recent all-feasible generation (TolFun);
    /// emptied by a generation with an infeasible candidate.
    best_history: VecDeque<f64>,
    rng: SplitMix64,
    /// The last generation's candidates (genotypes).
    asked: Vec<DVector<f64>>,
}

/// The phenotype of one coordinate of a genotype: folded into
/// `[−w, 1 + w]` (a mirror at each end, period `2 + 4w`), then projected
/// onto `[0, 1]` (a non-finite value goes to the middle).
fn phenotype(x: f64) -> f64 {
    if !x.is_finite() {
        return 0.5;
    }
    let w = BOUND_PLATEAU;
    let span = 1.0 + 2.0 * w;
    let mut t = (x + w).rem_euclid(2.0 * span);
    if t > span {
        t = 2.0 * span - t;
    }
    (t - w).clamp(0.0, 1.0)
}

impl CmaEs {
    /// A run in `n` dimensions with `lambda` candidates per generation
    /// (≥ 4), starting from the centre of the box with step size `sigma0`
    /// (a fraction of the box width; 0.3 suits most searches), restarting
    /// at most `restarts` times with a doubled population.
    pub(crate) fn new(n: usize, lambda: usize, sigma0: f64, restarts: usize, seed: u64) -> Self {
        let mut o = Self {
            n,
            sigma0,
            restarts_left: restarts,
            p: Params::new(n, lambda.max(4)),
            mean: DVector::from_element(n, 0.5),
            sigma: sigma0,
            p_sigma: DVector::zeros(n),
            p_c: DVector::zeros(n),
            c: DMatrix::identity(n, n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            generation: 0,
            best_history: VecDeque::new(),
            rng: SplitMix64::new(seed),
            asked: Vec::new(),
        };
        o.cap_deviations();
        o
    }

    /// No coordinate's standard deviation `σ·√C_ii` beyond [`MAX_STD`]: a
    /// wider step only folds back into the box. pycma caps each coordinate
    /// on its own (`_stds_into_limits`, through its `sigma_vec`); here σ is
    /// lowered until the widest coordinate meets the cap, which did better
    /// on the optimiser benchmark (median best over 30 seeds of
    /// `sphere` 83.712 against 83.754 per coordinate, the other two
    /// problems within 0.02).
    fn cap_deviations(&mut self) {
        let widest = (0..self.n)
            .map(|i| self.c[(i, i)].sqrt())
            .fold(0.0f64, f64::max);
        if self.sigma * widest > MAX_STD {
            self.sigma = MAX_STD / widest;
        }
    }

    /// C made symmetric, then its eigenvectors B and the square roots D of
    /// its eigenvalues.
    fn refresh_eigen(&mut self) {
        self.c = 0.5 * (&self.c + self.c.transpose());
        let eig = nalgebra::SymmetricEigen::new(self.c.clone());
        self.b = eig.eigenvectors;
        self.d = eig.eigenvalues.map(|v| v.max(1e-300).sqrt());
        if eig.eigenvalues.min() <= 0.0 {
            // Rounding in a run near ConditionCov: C from its clamped spectrum.
            self.c = &self.b * DMatrix::from_diagonal(&self.d.map(|v| v * v)) * self.b.transpose();
        }
    }

    /// Candidates per generation now (doubled at each restart).
    #[cfg(test)]
    fn lambda(&self) -> usize {
        self.p.lambda
    }

    /// Ranks of Deb's order, ties sharing the smallest (0 = best).
    fn ranks(fitness: &[Fitness]) -> Vec<f64> {
        let mut order: Vec<usize> = (0..fitness.len()).collect();
        order.sort_by(|&i, &j| feasibility_order(&fitness[i], &fitness[j]).then(i.cmp(&j)));
        let mut rank = vec![0.0; fitness.len()];
        for (pos, &i) in order.iter().enumerate() {
            rank[i] = match pos {
                0 => 0.0,
                _ if feasibility_order(&fitness[order[pos - 1]], &fitness[i]).is_eq() => {
                    rank[order[pos - 1]]
                }
                _ => pos as f64,
            };
        }
        rank
    }

    /// Whether the run has converged or degenerated (the tutorial's
    /// Appendix B.3 termination criteria).
    fn should_stop(&self, fitness: &[Fitness]) -> bool {
        let s = self.sigma;
        let tol_x = (0..self.n).all(|i| s * self.p_c[i].abs().max(self.c[(i, i)].sqrt()) < TOL_X);
        let tol_fun = fitness.iter().all(Fitness::feasible)
            && self.best_history.len() >= self.p.history(self.n)
            && {
                let vals = fitness
                    .iter()
                    .map(|f| f.objectives[0])
                    .chain(self.best_history.iter().copied());
                let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v), hi.max(v))
                });
                hi - lo < TOL_FUN
            };
        let axis = self.generation % self.n;
        let shift = 0.1 * s * self.d[axis] * self.b.column(axis);
        let no_effect_axis = (&self.mean + shift) == self.mean;
        let no_effect_coord =
            (0..self.n).any(|i| self.mean[i] + 0.2 * s * self.c[(i, i)].sqrt() == self.mean[i]);
        let (dmin, dmax) = self.d.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
        let condition = (dmax / dmin).powi(2);
        let ill = condition.is_nan() || condition > MAX_CONDITION;
        tol_x || tol_fun || no_effect_axis || no_effect_coord || ill
    }

    /// IPOP: a fresh run from a uniform random point with twice the
    /// population.
    fn restart(&mut self) {
        self.restarts_left -= 1;
        self.p = Params::new(self.n, 2 * self.p.lambda);
        self.mean = DVector::from_fn(self.n, |_, _| self.rng.uniform());
        self.sigma = self.sigma0;
        self.p_sigma = DVector::zeros(self.n);
        self.p_c = DVector::zeros(self.n);
        self.c = DMatrix::identity(self.n, self.n);
        self.b = DMatrix::identity(self.n, self.n);
        self.d = DVector::from_element(self.n, 1.0);
        self.generation = 0;
        self.best_history.clear();
        self.cap_deviations();
    }
}

impl Optimizer for CmaEs {
    fn ask(&mut self, max: usize) -> Vec<Vec<f64>> {
        let m = self.p.lambda.min(max);
        self.asked = (0..m)
            .map(|_| {
                let z = DVector::from_fn(self.n, |_, _| self.rng.normal());
                let y = &self.b * z.component_mul(&self.d);
                &self.mean + self.sigma * y
            })
            .collect();
        self.asked
            .iter()
            .map(|x| x.iter().map(|v| phenotype(*v)).collect())
            .collect()
    }

    fn tell(&mut self, fitness: &[Fitness]) {
        let lambda = self.p.lambda;
        // A short last generation (or a mismatched call) does not update.
        if fitness.len() != lambda || self.asked.len() != lambda {
            return;
        }
        let key = Self::ranks(fitness);
        let mut order: Vec<usize> = (0..lambda).collect();
        order.sort_by(|&i, &j| key[i].total_cmp(&key[j]).then(i.cmp(&j)));
        let sigma = self.sigma;
        let ys: Vec<DVector<f64>> = order
            .iter()
            .map(|&i| (&self.asked[i] - &self.mean) / sigma)
            .collect();
        let p = self.p.clone();
        let mut y_w = DVector::zeros(self.n);
        for (w, y) in p.weights[..p.mu].iter().zip(&ys) {
            y_w += *w * y;
        }
        self.mean += sigma * &y_w;
        // C^{-1/2} v = B D⁻¹ Bᵀ v, with the C of the generation's samples.
        let inv_sqrt = |v: &DVector<f64>| &self.b * (self.b.transpose() * v).component_div(&self.d);
        let cs = p.c_sigma;
        self.p_sigma =
            (1.0 - cs) * &self.p_sigma + (cs * (2.0 - cs) * p.mu_eff).sqrt() * inv_sqrt(&y_w);
        self.generation += 1;
        let ps_norm = self.p_sigma.norm();
        let h_sigma = ps_norm / (1.0 - (1.0 - cs).powi(2 * self.generation as i32)).sqrt()
            < (1.4 + 2.0 / (self.n as f64 + 1.0)) * p.chi_n;
        let hs = if h_sigma { 1.0 } else { 0.0 };
        let cc = p.c_c;
        self.p_c = (1.0 - cc) * &self.p_c + hs * (cc * (2.0 - cc) * p.mu_eff).sqrt() * &y_w;
        // Rank-μ with the active part: a negative weight is scaled by
        // n / ‖C^{-1/2} y‖² (eq. 46), which keeps C positive definite.
        let mut rank_mu = DMatrix::zeros(self.n, self.n);
        for (w, y) in p.weights.iter().zip(&ys) {
            let w = if *w < 0.0 {
                let norm2 = inv_sqrt(y).norm_squared();
                if norm2 > 0.0 {
                    *w * self.n as f64 / norm2
                } else {
                    0.0
                }
            } else {
                *w
            };
            rank_mu += w * y * y.transpose();
        }
        let w_sum: f64 = p.weights.iter().sum();
        let delta = (1.0 - hs) * cc * (2.0 - cc);
        self.c = (1.0 + p.c_1 * delta - p.c_1 - p.c_mu * w_sum) * &self.c
            + p.c_1 * &self.p_c * self.p_c.transpose()
            + p.c_mu * rank_mu;
        // The change of log σ is clipped to ±1, as pycma does.
        self.sigma *= ((cs / p.d_sigma) * (ps_norm / p.chi_n - 1.0))
            .clamp(-1.0, 1.0)
            .exp();
        self.cap_deviations();
        self.refresh_eigen();
        if fitness.iter().all(Fitness::feasible) {
            let best = fitness
                .iter()
                .map(|f| f.objectives[0])
                .fold(f64::INFINITY, f64::min);
            self.best_history.push_back(best);
            while self.best_history.len() > p.history(self.n) {
                self.best_history.pop_front();
            }
        } else {
            self.best_history.clear();
        }
        if self.restarts_left > 0 && self.should_stop(fitness) {
            self.restart();
        }
        self.asked.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The best candidate of `evaluations` (Deb's order), and the sizes of
    /// the generations asked.
    fn run_budget(
        o: &mut CmaEs,
        f: impl Fn(&[f64]) -> Fitness,
        evaluations: usize,
    ) -> ((Vec<f64>, Fitness), Vec<usize>) {
        let mut best: Option<(Vec<f64>, Fitness)> = None;
        let mut sizes = Vec::new();
        let mut used = 0;
        while used < evaluations {
            let xs = o.ask(evaluations - used);
            used += xs.len();
            sizes.push(xs.len());
            let fit: Vec<Fitness> = xs.iter().map(|x| f(x)).collect();
            for (x, ft) in xs.iter().zip(&fit) {
                if best
                    .as_ref()
                    .is_none_or(|b| feasibility_order(ft, &b.1).is_lt())
                {
                    best = Some((x.clone(), ft.clone()));
                }
            }
            o.tell(&fit);
        }
        (best.unwrap(), sizes)
    }

    fn run(f: impl Fn(&[f64]) -> Fitness, n: usize, gens: usize, seed: u64) -> (Vec<f64>, Fitness) {
        let mut o = CmaEs::new(n, 12, 0.3, 0, seed);
        run_budget(&mut o, f, 12 * gens).0
    }

    fn fit(v: f64, violation: f64) -> Fitness {
        Fitness {
            objectives: vec![v],
            violation,
        }
    }

    #[test]
    fn the_phenotype_is_the_identity_inside_flat_on_the_plateaus_and_mirrored_beyond() {
        for x in [0.0, 0.25, 0.5, 1.0] {
            assert_eq!(phenotype(x), x);
        }
        // Within w beyond a bound: the bound itself.
        let w = BOUND_PLATEAU;
        for (x, p) in [
            (-0.01, 0.0),
            (-w, 0.0),
            (1.0 + 1e-9, 1.0),
            (1.0 + 0.99 * w, 1.0),
        ] {
            assert_eq!(phenotype(x), p, "{x}");
        }
        // Beyond a plateau, the mirror image about its far end (−w or
        // 1 + w), and the fold repeats with period 2 + 4w.
        let period = 2.0 + 4.0 * w;
        for (x, p) in [
            (-w - 0.2, 0.2 - w),
            (1.0 + w + 0.3, 0.7 + w),
            (-w - 0.2 + period, 0.2 - w),
            (1.0 + w + 0.3 - 2.0 * period, 0.7 + w),
        ] {
            assert!((phenotype(x) - p).abs() < 1e-12, "{x}: {}", phenotype(x));
        }
        assert_eq!(phenotype(f64::NAN), 0.5);
    }

    #[test]
    fn the_parameters_are_pycma_4s() {
        // pycma 4.6's `CMAEvolutionStrategy([0.5] * 5, 0.3)`: `es.sp` and
        // `es.adapt_sigma` for n = 5, λ = 8.
        let p = Params::new(5, 8);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(p.mu_eff, 2.60017882611318), "{}", p.mu_eff);
        assert!(close(p.c_sigma, 0.43397181326609285), "{}", p.c_sigma);
        assert!(close(p.d_sigma, 1.4339718132660928), "{}", p.d_sigma);
        assert!(close(p.c_c, 0.45019955799280803), "{}", p.c_c);
        assert!(close(p.c_1, 0.047292304159400896), "{}", p.c_1);
        assert!(close(p.c_mu, 0.04785904960298248), "{}", p.c_mu);
        let pycma = [
            0.5299, 0.2857, 0.1429, 0.0415, -0.1485, -0.4056, -0.6229, -0.8111,
        ];
        for (w, r) in p.weights.iter().zip(pycma) {
            assert!((w - r).abs() < 5e-5, "{:?}", p.weights);
        }
        // (n, λ): μ_eff, c_σ, d_σ, c_c, c₁, c_μ of pycma 4.6 with `popsize: λ`.
        for (n, lambda, want) in [
            (
                10,
                20,
                [
                    5.938804235601242,
                    0.4191819154388768,
                    1.578371413591762,
                    0.30247252836030597,
                    0.014966833022570458,
                    0.058119555148900964,
                ],
            ),
            (
                2,
                6,
                [
                    2.0286114646100617,
                    0.5,
                    1.5,
                    0.6245545390268264,
                    0.1548153998964136,
                    0.08559277942666424,
                ],
            ),
            (
                20,
                16,
                [
                    4.840914500901174,
                    0.24571443228561124,
                    1.2618029592519182,
                    0.1732572243365577,
                    0.004361756070857179,
                    0.01349104357749723,
                ],
            ),
        ] {
            let p = Params::new(n, lambda);
            let got = [p.mu_eff, p.c_sigma, p.d_sigma, p.c_c, p.c_1, p.c_mu];
            for (g, w) in got.iter().zip(want) {
                assert!((g - w).abs() < 1e-12 * w, "n {n}, λ {lambda}: {got:?}");
            }
        }
    }

    #[test]
    fn no_coordinate_deviates_beyond_a_third_of_the_box() {
        // A slope along x0 only: σ grows until the cap holds it, from the
        // start (σ0 = 0.9) on.
        let mut o = CmaEs::new(3, 8, 0.9, 0, 4);
        let sd = |o: &CmaEs, i: usize| o.sigma * o.c[(i, i)].sqrt();
        for i in 0..3 {
            assert!(sd(&o, i) <= MAX_STD * (1.0 + 1e-12), "start: {}", sd(&o, i));
        }
        for _ in 0..60 {
            let xs = o.ask(usize::MAX);
            let f: Vec<Fitness> = xs.iter().map(|x| fit(-x[0], 0.0)).collect();
            o.tell(&f);
            for i in 0..3 {
                assert!(sd(&o, i) <= MAX_STD * (1.0 + 1e-9), "{i}: {}", sd(&o, i));
            }
        }
    }

    #[test]
    fn the_default_population_follows_the_tutorial() {
        // 4 + ⌊3 ln n⌋: 7 for n = 3, 8 for n = 5, 10 for n = 10, 17 for n = 100.
        let got: Vec<usize> = [3, 5, 10, 100].map(default_population).to_vec();
        assert_eq!(got, vec![7, 8, 10, 17]);
    }

    #[test]
    fn finds_the_minimum_of_a_shifted_sphere() {
        let target = [0.2, 0.7, 0.55, 0.31];
        let f = |x: &[f64]| {
            fit(
                x.iter().zip(&target).map(|(a, b)| (a - b).powi(2)).sum(),
                0.0,
            )
        };
        let (x, b) = run(f, 4, 120, 7);
        assert!(b.objectives[0] < 1e-12, "{b:?} at {x:?}");
    }

    #[test]
    fn minimises_rosenbrock_in_the_box() {
        // Rosenbrock on [-2, 2]^3 mapped from the unit box: minimum at (1, 1, 1).
        let f = |x: &[f64]| {
            let v: Vec<f64> = x.iter().map(|u| 4.0 * u - 2.0).collect();
            let s = (0..2)
                .map(|i| 100.0 * (v[i + 1] - v[i] * v[i]).powi(2) + (1.0 - v[i]).powi(2))
                .sum();
            fit(s, 0.0)
        };
        let (_, b) = run(f, 3, 400, 1);
        assert!(b.objectives[0] < 1e-8, "{b:?}");
    }

    #[test]
    fn a_bound_optimum_and_a_constraint_are_found_exactly() {
        // min x0 + x1 subject to x0 + 2 x1 ≥ 1: optimum (0, 0.5) with f = 0.5,
        // on the lower bound of x0, which the plateau reaches exactly.
        let f = |x: &[f64]| fit(x[0] + x[1], (1.0 - x[0] - 2.0 * x[1]).max(0.0));
        let (x, b) = run(f, 2, 150, 3);
        assert!(
            b.feasible() && (b.objectives[0] - 0.5).abs() < 1e-6 && x[0] == 0.0,
            "{b:?} at {x:?}"
        );
    }

    #[test]
    fn an_ellipsoid_whose_minimum_is_outside_the_box_ends_exactly_on_its_bounds() {
        // A separable convex quadratic: its minimum over the box is the
        // projection of the unconstrained one, (1, 0.3, 0, 0.6, 1), with
        // three coordinates on a bound. Axis scales 1 to 1000.
        let target = [1.4, 0.3, -0.5, 0.6, 1.2];
        let f = |x: &[f64]| {
            let v = (0..5)
                .map(|i| 10f64.powf(3.0 * i as f64 / 4.0) * (x[i] - target[i]).powi(2))
                .sum();
            fit(v, 0.0)
        };
        let min: f64 = 10f64.powf(0.0) * 0.16 + 10f64.powf(1.5) * 0.25 + 1000.0 * 0.04;
        for seed in [1, 2, 3] {
            let mut o = CmaEs::new(5, default_population(5), 0.3, 0, seed);
            let ((x, b), _) = run_budget(&mut o, f, 3000);
            assert_eq!((x[0], x[2], x[4]), (1.0, 0.0, 1.0), "seed {seed}: {x:?}");
            assert!(
                (x[1] - 0.3).abs() < 1e-6 && (x[3] - 0.6).abs() < 1e-6,
                "{x:?}"
            );
            assert!((b.objectives[0] - min).abs() < 1e-9, "{b:?} vs {min}");
        }
    }

    #[test]
    fn the_active_update_keeps_c_positive_definite() {
        // Three landscapes that feed the negative weights long, large
        // steps: random ranks, a linear slope into a bound, and the
        // negated sphere (the worst samples are the shortest steps).
        let mut rng = SplitMix64::new(11);
        for case in 0..3 {
            let mut o = CmaEs::new(5, 8, 0.3, 0, 5 + case);
            assert!(o.p.weights.iter().any(|w| *w < 0.0));
            let mut checked = 0;
            for _ in 0..400 {
                // Past a condition number of 10¹² rounding, not the update,
                // decides the sign of the smallest eigenvalue (a run restarts
                // at 10¹⁴).
                if (o.d.max() / o.d.min()).powi(2) > 1e12 {
                    break;
                }
                checked += 1;
                let xs = o.ask(usize::MAX);
                let fit: Vec<Fitness> = xs
                    .iter()
                    .map(|x| match case {
                        0 => fit(rng.uniform(), 0.0),
                        1 => fit(x[0] - 0.3 * x[1], 0.0),
                        _ => fit(-x.iter().map(|v| (v - 0.5).powi(2)).sum::<f64>(), 0.0),
                    })
                    .collect();
                o.tell(&fit);
                let eig = nalgebra::SymmetricEigen::new(o.c.clone());
                let min = eig.eigenvalues.min();
                assert!(min > 0.0, "case {case}: C has eigenvalue {min}");
                assert!(o.c.clone().cholesky().is_some(), "case {case}");
            }
            assert!(checked >= 100, "case {case}: {checked} generations");
        }
    }

    #[test]
    fn restarts_double_the_population() {
        // A sphere converges (TolFun) within a few hundred evaluations; each
        // restart doubles λ until the restarts run out.
        let f = |x: &[f64]| fit((x[0] - 0.3).powi(2) + (x[1] - 0.6).powi(2), 0.0);
        let mut o = CmaEs::new(2, 6, 0.3, 3, 9);
        let ((x, b), sizes) = run_budget(&mut o, f, 20_000);
        let mut distinct = sizes.clone();
        distinct.dedup();
        // The last generation may be cut short by the budget.
        if *sizes.last().unwrap() < o.lambda() {
            distinct.pop();
        }
        assert_eq!(distinct, vec![6, 12, 24, 48], "{sizes:?}");
        assert!(b.objectives[0] < 1e-12, "{b:?} at {x:?}");
        // Without restarts the population stays.
        let mut o = CmaEs::new(2, 6, 0.3, 0, 9);
        let (_, sizes) = run_budget(&mut o, f, 3_000);
        assert!(sizes.iter().all(|s| *s == 6), "{sizes:?}");
    }

    #[test]
    fn same_seed_same_run_and_samples_stay_in_the_box() {
        let mut a = CmaEs::new(5, 10, 0.9, 2, 42);
        let mut b = CmaEs::new(5, 10, 0.9, 2, 42);
        for g in 0..5 {
            let (xa, xb) = (a.ask(10), b.ask(10));
            assert_eq!(xa, xb);
            assert!(xa.iter().flatten().all(|v| (0.0..=1.0).contains(v)));
            let fit: Vec<Fitness> = xa
                .iter()
                .map(|x| fit(x[0] - x[1] * g as f64, 0.0))
                .collect();
            a.tell(&fit);
            b.tell(&fit);
        }
    }
}
