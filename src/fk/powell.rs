//! Powell's conjugate-direction method (derivative-free), paper §3.
//!
//! Reference: M. J. D. Powell, "An efficient method for finding the minimum
//! of a function of several variables without calculating derivatives",
//! *The Computer Journal* 7(2), 155–162, 1964.
//!
//! One iteration minimises the sum of squares `F` along each of the `N`
//! current directions in turn (Brent line search, see the line-search
//! module), starting from the coordinate axes. Then the net displacement
//! `x − x_start` becomes a new direction, replacing the direction of largest
//! decrease, unless Powell's test says that this would make the set more
//! nearly dependent: with `F₀ = F(x_start)`, `F₁ = F(x)`,
//! `F_e = F(2x − x_start)` and `Δ` the largest single decrease, the
//! direction is replaced only if `F_e < F₀` and
//! `2(F₀ − 2F₁ + F_e)(F₀ − F₁ − Δ)² < Δ (F₀ − F_e)²`; then a line search along
//! the new direction follows.
//!
//! Termination: **Converged** as soon as `F ≤ tol`; **Stalled** when a whole
//! iteration fails to decrease `F`; **Diverged** on non-finite values or
//! `|x| > divergence_limit`; **IterationLimit** after `max_iter` iterations.

use nalgebra::SVector;

use super::line_search::minimize;
use super::system::{start, within, Outcome, System};
use super::{FkSettings, FkStatus};

/// Smallest trial step of a line search.
const MIN_TRIAL: f64 = 1e-12;

/// Runs Powell's method from `x0`.
pub(crate) fn solve<const N: usize, S: System<N>>(
    sys: &S,
    x0: SVector<f64, N>,
    s: &FkSettings,
) -> Outcome<N> {
    let mut trial = [s.initial_step; N];
    let mut x = x0;
    let mut f = start!(x, sys.objective(&x));
    let mut dirs: [SVector<f64, N>; N] = std::array::from_fn(|i| {
        let mut e = SVector::<f64, N>::zeros();
        e[i] = 1.0;
        e
    });
    let along = |x: &SVector<f64, N>, f: f64, d: &SVector<f64, N>, h: f64| {
        let lm = minimize(
            |a| sys.objective(&(x + d * a)),
            f,
            h.max(MIN_TRIAL),
            s.line_tol,
        );
        (x + d * lm.alpha, lm.f, lm.alpha.abs())
    };
    for iter in 0..s.max_iter {
        if f <= s.tol {
            return Outcome::new(x, FkStatus::Converged, iter, f);
        }
        let (x_start, f_start) = (x, f);
        let (mut biggest, mut ibig) = (0.0, 0);
        for i in 0..N {
            let (xn, fnew, a) = along(&x, f, &dirs[i], trial[i]);
            if f - fnew > biggest {
                biggest = f - fnew;
                ibig = i;
            }
            if fnew < f {
                x = xn;
                f = fnew;
                trial[i] = a;
            } else {
                trial[i] *= 0.1;
            }
        }
        if !within(&x, s.divergence_limit) || !f.is_finite() {
            return Outcome::new(x, FkStatus::Diverged, iter + 1, f);
        }
        if f <= s.tol {
            return Outcome::new(x, FkStatus::Converged, iter + 1, f);
        }
        if f >= f_start {
            return Outcome::new(x, FkStatus::Stalled, iter + 1, f);
        }
        let disp = x - x_start;
        let len = disp.norm();
        if len > 0.0 {
            let fe = sys.objective(&(x + disp));
            if fe < f_start {
                let a = f_start - f - biggest;
                let test = 2.0 * (f_start - 2.0 * f + fe) * a * a
                    - biggest * (f_start - fe) * (f_start - fe);
                if test < 0.0 {
                    let d = disp / len;
                    let (xn, fnew, a) = along(&x, f, &d, len);
                    if fnew < f {
                        x = xn;
                        f = fnew;
                    }
                    dirs[ibig] = dirs[N - 1];
                    trial[ibig] = trial[N - 1];
                    dirs[N - 1] = d;
                    trial[N - 1] = a.max(MIN_TRIAL);
                }
            }
        }
    }
    Outcome::unless_converged(x, FkStatus::IterationLimit, s.max_iter, f, s.tol)
}
