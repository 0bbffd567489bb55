//! Steepest descent with an exact line search, paper §3.
//!
//! Reference: A. Cauchy, "Méthode générale pour la résolution des systèmes
//! d'équations simultanées", *C. R. Acad. Sci. Paris* 25, 536–538, 1847;
//! see also J. Nocedal and S. J. Wright, *Numerical Optimization*, 2nd ed.,
//! Springer, 2006, §3.3.
//!
//! Each iteration minimises the sum of squares `F` along `−∇F = −2 Jᵀ r`
//! (analytic gradient of the formulation) with the Brent line search; the
//! trial step is the length of the previous step.
//!
//! Termination: **Converged** as soon as `F ≤ tol`; **Stalled** when the
//! gradient vanishes or the line search finds no decrease with `F > tol`;
//! **Diverged** on non-finite values or `|x| > divergence_limit`;
//! **IterationLimit** after `max_iter` iterations.

use nalgebra::SVector;

use super::line_search::minimize;
use super::system::{start, within, Outcome, System};
use super::{FkSettings, FkStatus};

/// Runs steepest descent from `x0`.
pub(crate) fn solve<const N: usize, S: System<N>>(
    sys: &S,
    x0: SVector<f64, N>,
    s: &FkSettings,
) -> Outcome<N> {
    let mut x = x0;
    let (mut f, mut g) = start!(x, sys.objective_gradient(&x));
    let mut trial = s.initial_step;
    for iter in 0..s.max_iter {
        if f <= s.tol {
            return Outcome::new(x, FkStatus::Converged, iter, f);
        }
        let gn = g.norm();
        if gn.is_nan() || gn <= 0.0 {
            return Outcome::new(x, FkStatus::Stalled, iter, f);
        }
        let d = -g / gn;
        let lm = minimize(
            |a| sys.objective(&(x + d * a)),
            f,
            trial.max(1e-14),
            s.line_tol,
        );
        if lm.f.is_nan() || lm.f >= f {
            return Outcome::new(x, FkStatus::Stalled, iter + 1, f);
        }
        x += d * lm.alpha;
        trial = lm.alpha.abs();
        if !within(&x, s.divergence_limit) {
            return Outcome::new(x, FkStatus::Diverged, iter + 1, lm.f);
        }
        (f, g) = sys.objective_gradient(&x);
    }
    Outcome::unless_converged(x, FkStatus::IterationLimit, s.max_iter, f, s.tol)
}
