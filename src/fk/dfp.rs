//! Fletcher–Powell method, i.e. the Davidon–Fletcher–Powell (DFP)
//! quasi-Newton method, paper §3.
//!
//! Reference: R. Fletcher and M. J. D. Powell, "A rapidly convergent descent
//! method for minimization", *The Computer Journal* 6(2), 163–168, 1963
//! (after W. C. Davidon, 1959).
//!
//! The method keeps an approximation `H` of the inverse Hessian of the sum of
//! squares `F` (initially the identity), searches along `d = −H ∇F` with the
//! Brent line search (trial step 1, the quasi-Newton step), and updates, with
//! `s = x_{k+1} − x_k` and `y = ∇F_{k+1} − ∇F_k`,
//!
//! `H ← H + s sᵀ / (sᵀ y) − (H y)(H y)ᵀ / (yᵀ H y)`.
//!
//! `H` is reset to the identity when `d` is not a descent direction, when
//! the curvature condition `sᵀ y > 0` (or `yᵀ H y > 0`) fails, or when a line
//! search along a quasi-Newton direction finds no decrease.
//!
//! Termination: **Converged** as soon as `F ≤ tol`; **Stalled** when a line
//! search along `−∇F` finds no decrease with `F > tol`; **Diverged** on
//! non-finite values or `|x| > divergence_limit`; **IterationLimit** after
//! `max_iter` iterations.

use nalgebra::{SMatrix, SVector};

use super::line_search::minimize;
use super::system::{start, within, Outcome, System};
use super::{FkSettings, FkStatus};

/// Runs the DFP method from `x0`.
pub(crate) fn solve<const N: usize, S: System<N>>(
    sys: &S,
    x0: SVector<f64, N>,
    s: &FkSettings,
) -> Outcome<N> {
    let mut h = SMatrix::<f64, N, N>::identity();
    let mut is_identity = true;
    let mut x = x0;
    let (mut f, mut g) = start!(x, sys.objective_gradient(&x));
    for iter in 0..s.max_iter {
        if f <= s.tol {
            return Outcome::new(x, FkStatus::Converged, iter, f);
        }
        let mut d = -(h * g);
        let slope = d.dot(&g);
        if slope.is_nan() || slope >= 0.0 {
            h = SMatrix::identity();
            is_identity = true;
            d = -g;
        }
        let lm = minimize(|a| sys.objective(&(x + d * a)), f, 1.0, s.line_tol);
        if lm.f.is_nan() || lm.f >= f {
            if is_identity {
                return Outcome::new(x, FkStatus::Stalled, iter + 1, f);
            }
            h = SMatrix::identity();
            is_identity = true;
            continue;
        }
        let step = d * lm.alpha;
        x += step;
        if !within(&x, s.divergence_limit) {
            return Outcome::new(x, FkStatus::Diverged, iter + 1, lm.f);
        }
        let (f_new, g_new) = sys.objective_gradient(&x);
        let y = g_new - g;
        let sy = step.dot(&y);
        let hy = h * y;
        let yhy = y.dot(&hy);
        if sy > f64::EPSILON * step.norm() * y.norm() && yhy > 0.0 {
            h += step * step.transpose() / sy - hy * hy.transpose() / yhy;
            is_identity = false;
        } else {
            h = SMatrix::identity();
            is_identity = true;
        }
        f = f_new;
        g = g_new;
    }
    Outcome::unless_converged(x, FkStatus::IterationLimit, s.max_iter, f, s.tol)
}
