//! Newton–Raphson method with a constant Jacobian (the chord or
//! simplified Newton method), paper §3.
//!
//! Reference: J. M. Ortega and W. C. Rheinboldt, *Iterative Solution of
//! Nonlinear Equations in Several Variables*, Academic Press, 1970, §7.1
//! (chord method).
//!
//! The Jacobian is evaluated and LU-factorised at the starting point and
//! reused for the following steps `x ← x − J₀⁻¹ r(x)`, which cost one
//! residual evaluation and one triangular solve each.
//!
//! **Refresh rule.** A step is accepted if it reduces the residual norm by
//! at least the factor `refresh_ratio` (`|r(x + dx)| ≤ refresh_ratio · |r(x)|`,
//! default 0.5). Otherwise the trial point is discarded, the Jacobian is
//! re-evaluated and re-factorised at the current point and the step is
//! recomputed; a step computed with a freshly evaluated Jacobian is always
//! accepted (it is a plain Newton step). `refresh_ratio = 1` refreshes only
//! when the residual fails to decrease at all.
//!
//! Termination is as for Newton–Raphson: **Converged** when `F ≤ tol` and
//! the step is tiny (`≤ step_tol · (1 + |x|)`) or no longer shrinks;
//! **SingularJacobian**, **Diverged** and **IterationLimit** likewise. An
//! iteration is one pass of the loop (a step attempt or a refresh).

use nalgebra::SVector;

use super::lu::Lu;
use super::system::{start, within, Outcome, System};
use super::{FkSettings, FkStatus};

/// Runs the constant-Jacobian Newton method from `x0`.
pub(crate) fn solve<const N: usize, S: System<N>>(
    sys: &S,
    x0: SVector<f64, N>,
    s: &FkSettings,
) -> Outcome<N> {
    let ratio2 = s.refresh_ratio * s.refresh_ratio;
    let mut fresh = true;
    let mut prev_step = f64::INFINITY;
    let mut x = x0;
    let (mut f, mut r, j) = start!(x, sys.objective_residual_jacobian(&x));
    let Some(mut lu) = Lu::factor(&j, s.singular_tol) else {
        return Outcome::new(x, FkStatus::SingularJacobian, 0, f);
    };
    for iter in 0..s.max_iter {
        let dx = lu.solve(&(-r));
        let step = dx.amax();
        if f <= s.tol && step >= 0.5 * prev_step {
            return Outcome::new(x, FkStatus::Converged, iter, f);
        }
        let xt = x + dx;
        if !within(&xt, s.divergence_limit) {
            return Outcome::new(xt, FkStatus::Diverged, iter + 1, f);
        }
        let rt = sys.residual(&xt);
        let ft = rt.norm_squared();
        if !ft.is_finite() {
            return Outcome::new(xt, FkStatus::Diverged, iter + 1, ft);
        }
        if fresh || ft <= ratio2 * f {
            x = xt;
            r = rt;
            f = ft;
            fresh = false;
            if f <= s.tol && step <= s.step_tol * (1.0 + x.amax()) {
                return Outcome::new(x, FkStatus::Converged, iter + 1, f);
            }
            prev_step = step;
        } else {
            let (r_new, j_new) = sys.residual_jacobian(&x);
            let Some(lu_new) = Lu::factor(&j_new, s.singular_tol) else {
                return Outcome::new(x, FkStatus::SingularJacobian, iter + 1, f);
            };
            r = r_new;
            lu = lu_new;
            fresh = true;
        }
    }
    Outcome::new(x, FkStatus::IterationLimit, s.max_iter, f)
}
