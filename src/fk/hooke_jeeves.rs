//! Hooke–Jeeves pattern search (derivative-free), paper §3.
//!
//! Reference: R. Hooke and T. A. Jeeves, "'Direct search' solution of
//! numerical and statistical problems", *Journal of the ACM* 8(2),
//! 212–229, 1961.
//!
//! An exploratory move tries `x_k ± h` for each unknown in turn and keeps
//! every change that lowers the sum of squares `F`. After a successful
//! exploration from the base point, pattern moves jump to
//! `2 x_new − x_base` and explore there, for as long as this keeps
//! improving on the base point and moves it by at least `h/2` (a pattern
//! step cancelled by the exploration would otherwise creep on rounding
//! noise). When an exploration from the base point fails, the step `h` is
//! halved (starting from `initial_step`).
//!
//! Termination: **Converged** as soon as `F ≤ tol`; **Stalled** when `h`
//! falls below `min_step` with `F > tol`; **Diverged** on non-finite values
//! or `|x| > divergence_limit`; **IterationLimit** after `max_iter`
//! exploratory moves (one iteration = one exploration, `2N` evaluations at
//! most).

use nalgebra::SVector;

use super::system::{start, within, Outcome, System};
use super::{FkSettings, FkStatus};

/// Coordinate-wise exploration around `x` with step `h`.
#[inline]
fn explore<const N: usize, S: System<N>>(
    sys: &S,
    x: &SVector<f64, N>,
    fx: f64,
    h: f64,
) -> (SVector<f64, N>, f64) {
    let mut x = *x;
    let mut fx = fx;
    for i in 0..N {
        let xi = x[i];
        x[i] = xi + h;
        let fp = sys.objective(&x);
        if fp < fx {
            fx = fp;
            continue;
        }
        x[i] = xi - h;
        let fm = sys.objective(&x);
        if fm < fx {
            fx = fm;
            continue;
        }
        x[i] = xi;
    }
    (x, fx)
}

/// Runs the Hooke–Jeeves search from `x0`.
pub(crate) fn solve<const N: usize, S: System<N>>(
    sys: &S,
    x0: SVector<f64, N>,
    s: &FkSettings,
) -> Outcome<N> {
    let mut h = s.initial_step;
    let mut iter = 0;
    let mut base = x0;
    let mut fb = start!(base, sys.objective(&base));
    while iter < s.max_iter {
        if fb <= s.tol {
            return Outcome::new(base, FkStatus::Converged, iter, fb);
        }
        iter += 1;
        let (xe, fe) = explore(sys, &base, fb, h);
        if fe < fb {
            let mut prev = base;
            base = xe;
            fb = fe;
            while fb > s.tol && iter < s.max_iter {
                let xp = base + (base - prev);
                let fp = sys.objective(&xp);
                iter += 1;
                let (xe, fe) = explore(sys, &xp, fp, h);
                // A genuine move displaces the base by at least about h; a
                // pattern step cancelled by the exploration leaves only
                // rounding noise, on which the walk would creep forever.
                if fe < fb && (xe - base).amax() >= 0.5 * h {
                    prev = base;
                    base = xe;
                    fb = fe;
                } else {
                    break;
                }
            }
            if !within(&base, s.divergence_limit) || !fb.is_finite() {
                return Outcome::new(base, FkStatus::Diverged, iter, fb);
            }
        } else {
            h *= 0.5;
            if h < s.min_step {
                return Outcome::unless_converged(base, FkStatus::Stalled, iter, fb, s.tol);
            }
        }
    }
    Outcome::unless_converged(base, FkStatus::IterationLimit, iter, fb, s.tol)
}
