//! Newton–Raphson method for the square systems of paper §2 (F1, F5 and F3:
//! 6 × 6, F2: 9 × 9), paper §3.
//!
//! Reference: J. M. Ortega and W. C. Rheinboldt, *Iterative Solution of
//! Nonlinear Equations in Several Variables*, Academic Press, 1970, §7.1.
//!
//! Each iteration evaluates `r(x)` and `J(x)`, inverts `J` (Gauss–Jordan
//! with partial pivoting on the fixed-size nalgebra matrix, on the stack;
//! see the `lu` module for why an inverse rather than LU factors) and
//! steps `x ← x − J⁻¹ r`.
//!
//! **Chord refinement.** After each Newton step the current inverse
//! is reused for further steps `x ← x − J(x_k)⁻¹ r(x)` (simplified-Newton
//! or chord steps) for as long as they contract fast: a chord step `c_m`
//! is accepted while `|c_m| ≤ CHORD_RATIO · |c_{m−1}|` (the first compared
//! with the Newton step), at most `MAX_CHORD_STEPS` per Newton step. They
//! are tried after the first Newton step and after any Newton step at most
//! `CHORD_RATIO` times the one before (Newton already converging fast). Near the solution the chord iteration contracts
//! the error by about `|x_k − x*|` per step (the Jacobian barely changes
//! over the last Newton step), so from a guess within 1e-3 of the solution
//! one Newton step and three or four chord steps reach rounding level; a
//! chord step costs a residual and a matrix–vector product instead of a
//! Jacobian evaluation and inversion. When a chord step contracts too
//! slowly the Jacobian is re-evaluated at the current point (a plain
//! Newton step follows), so far from the solution the method is ordinary
//! Newton–Raphson. This is Shamanskii's variant of Newton's method with an
//! adaptive refresh (Kelley, *Iterative Methods for Linear and Nonlinear
//! Equations*, SIAM, 1995, §5.7).
//!
//! Termination (with `F = |r|²`, steps `s` measured in the max norm,
//! `tiny = step_tol · (1 + |x|)`):
//!
//! * **Converged** when the objective at the returned point is `≤ tol`
//!   and the iteration has reached machine precision, detected by one of
//!   - `F ≤ tol` where the next (Newton or chord) step was computed and
//!     that step is tiny (the point is returned without taking it);
//!   - after a chord step `s` with contraction `ρ` (the larger of the last
//!     two ratios `s / s_prev`), the predicted remaining error
//!     `s ρ / (1 − ρ)` is tiny and `F ≤ tol` at the new point;
//!   - `F ≤ tol` and a fresh Newton step no longer shrinks (is at least
//!     half the previous step): the rounding-error floor, where further
//!     steps are noise; the point before that step is returned.
//!
//!   So the iteration always runs past `F ≤ tol` to machine precision.
//! * **SingularJacobian** when the elimination meets a pivot below
//!   `singular_tol` times the largest one (or a non-finite entry).
//! * **Diverged** when `F` or `x` becomes non-finite or `|x|` exceeds
//!   `divergence_limit`.
//! * **IterationLimit** after `max_iter` Newton steps otherwise.
//!
//! An iteration is one Jacobian evaluation, inversion and Newton
//! step, with the chord steps that follow it.

use nalgebra::SVector;

use super::lu::Inverse;
use super::system::{start, Outcome, System};
use super::{FkSettings, FkStatus};

/// A chord step is accepted while it is at most this fraction of the step
/// before it; otherwise the Jacobian is refreshed.
pub(crate) const CHORD_RATIO: f64 = 0.125;

/// At most this many chord steps follow one Newton step.
pub(crate) const MAX_CHORD_STEPS: usize = 16;

/// Largest absolute component.
#[inline(always)]
fn max_abs<const N: usize>(v: &SVector<f64, N>) -> f64 {
    v.iter().fold(0.0, |m: f64, e| m.max(e.abs()))
}

/// Runs Newton–Raphson from `x0`.
///
/// Not inlined: one stable copy per formulation (inlining it into
/// [`super::Prepared::solve`] made the tracking step slower).
#[inline(never)]
pub(crate) fn solve<const N: usize, S: System<N>>(
    sys: &S,
    x0: SVector<f64, N>,
    s: &FkSettings,
) -> Outcome<N> {
    let mut prev_step = f64::INFINITY;
    let mut iter = 0;
    let mut x = x0;
    let (mut f, mut r, mut j) = start!(x, sys.objective_residual_jacobian(&x));
    loop {
        if iter >= s.max_iter {
            return Outcome::new(x, FkStatus::IterationLimit, iter, f);
        }
        let Some(inv) = Inverse::factor(&j, s.singular_tol) else {
            return Outcome::new(x, FkStatus::SingularJacobian, iter, f);
        };
        let dx = inv.solve(&(-r));
        let step = max_abs(&dx);
        if f <= s.tol && (step >= 0.5 * prev_step || step <= s.step_tol * (1.0 + max_abs(&x))) {
            // At the rounding floor (further steps are noise), or the step is tiny.
            return Outcome::new(x, FkStatus::Converged, iter, f);
        }
        iter += 1;
        x += dx;
        // A non-finite `x` gives a non-finite residual below.
        let x_max = max_abs(&x);
        if x_max > s.divergence_limit {
            return Outcome::new(x, FkStatus::Diverged, iter, f);
        }
        let tiny = s.step_tol * (1.0 + x_max);
        // Chord steps with the current inverse, once Newton converges fast
        // (or from the first step): far from the solution they would not
        // contract and a fresh Jacobian is cheaper than a rejected step.
        let mut last = step;
        let mut rho_prev = 0.0f64;
        let chord_steps = if step <= CHORD_RATIO * prev_step {
            MAX_CHORD_STEPS
        } else {
            0
        };
        for _ in 0..chord_steps {
            r = sys.residual(&x);
            f = r.norm_squared();
            if !f.is_finite() {
                return Outcome::new(x, FkStatus::Diverged, iter, f);
            }
            let dc = inv.solve(&(-r));
            let sc = max_abs(&dc);
            if f <= s.tol && sc <= tiny {
                return Outcome::new(x, FkStatus::Converged, iter, f);
            }
            let rho = sc / last;
            if rho.is_nan() || rho > CHORD_RATIO {
                // Too slow: refresh the Jacobian here.
                break;
            }
            // Contracting chord steps move `x` by less than a seventh of
            // the Newton step in all, so `|x|` (for `tiny` and the
            // divergence test) is taken after the Newton step.
            x += dc;
            // Conservative contraction estimate: the larger of the last two.
            let rho_max = rho.max(rho_prev);
            if sc * rho_max <= tiny * (1.0 - rho_max) {
                let fc = sys.objective(&x);
                if fc <= s.tol {
                    return Outcome::new(x, FkStatus::Converged, iter, fc);
                }
            }
            last = sc;
            rho_prev = rho;
        }
        prev_step = last;
        (f, r, j) = sys.objective_residual_jacobian(&x);
        if !f.is_finite() {
            return Outcome::new(x, FkStatus::Diverged, iter, f);
        }
    }
}
