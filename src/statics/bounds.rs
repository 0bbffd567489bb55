//! Proven bounds on the two figures that need an eigenvalue or the
//! duality search (the smallest stiffness and the worst process
//! deflection), for the thresholds of a search over many poses
//! ([`super::Beyond`]): a pose whose bound is no worse than the threshold
//! skips the exact value. Written once over [`LaneOps`], so the one-pose
//! path ([`Scalar`]) and the eight-pose kernel ([`super::lanes`]) decide
//! alike, bit for bit.
//!
//! Items: [`Scalar`], [`M3`], [`stiffness_floor_cheap`], [`stiffness_floor`],
//! [`process_ceiling_cheap`], [`process_ceiling`].
//!
//! **λmax from above.** For a symmetric 3×3 matrix `C`, Newton's method on
//! `p(λ) = det(λI − C)` started at an upper bound (the smaller of the
//! trace and the largest Gershgorin row sum) decreases towards `λmax`
//! and stays above it: on `[λmax, ∞)` the cubic is increasing and convex
//! (`p″ = 6λ − 2 tr C ≥ 0` there, since `λmax ≥ tr C / 3`). Rounding can
//! end it just below, so the result `μ` (with a relative 1e-10 added) is
//! proven: the `LDLᵀ` factorisation of `μI − C` with positive pivots
//! makes `μI − C + E` positive definite, with `‖E‖₂ ≤ 3γ₃ tr(μI − C) ≤
//! 3·10⁻¹⁵ μ` for a positive semi-definite `C` (N. J. Higham, *Accuracy and Stability of Numerical
//! Algorithms*, 2nd ed., 2002, th. 10.3 and its `LDLᵀ` form), so `λmax ≤
//! μ (1 + 10⁻¹³)`. Where a pivot is not positive (or not a number) the
//! starting bound stands.
//!
//! **The worst deflection from above.** Every `t ∈ (0, 1)` gives `δ² ≤
//! λmax(F² AAᵀ/t + M² BBᵀ/(1 − t))` (the weak duality of
//! [`super::worst_case`]); `t = σ_A F / (σ_A F + σ_B M)`, from Newton
//! estimates of `σ²`, is the minimiser when the top singular vectors
//! coincide and near it otherwise, where the dual function is flat. The
//! exact path's value is within its search's accuracy of the minimum over
//! `t` (1e-12 where the ascent certifies it; where Brent's method decides,
//! about one pose in a hundred, its bracket of about 6e-8 in `t` keeps the
//! excess near 1e-7 even at a kink of the dual function: an estimate of
//! that method's accuracy, not a proof), so this bound counts only with a
//! relative margin of 1e-6, and never above the
//! Frobenius bound `F ‖A‖_F + M ‖B‖_F` that the exact path never exceeds.
//!
//! Each bound has a cheap form (the Gershgorin–trace bound, the Frobenius
//! bound), never tighter: a caller tries it first and computes the tight
//! one only where the cheap one does not skip, which decides the same.

use super::lane_ops::{LaneOps, L};
use super::stiffness::PER_UM;

/// One lane at a time: the one-pose path's form of the bounds.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Scalar;

impl LaneOps for Scalar {
    type V = f64;
    type K = bool;
    const W: usize = 1;

    #[inline(always)]
    fn ld(self, x: &L, at: usize) -> f64 {
        x[at]
    }
    #[inline(always)]
    fn st(self, x: &mut L, at: usize, v: f64) {
        x[at] = v;
    }
    #[inline(always)]
    fn splat(self, a: f64) -> f64 {
        a
    }
    #[inline(always)]
    fn add(self, a: f64, b: f64) -> f64 {
        a + b
    }
    #[inline(always)]
    fn sub(self, a: f64, b: f64) -> f64 {
        a - b
    }
    #[inline(always)]
    fn mul(self, a: f64, b: f64) -> f64 {
        a * b
    }
    #[inline(always)]
    fn div(self, a: f64, b: f64) -> f64 {
        a / b
    }
    #[inline(always)]
    fn sqrt(self, a: f64) -> f64 {
        a.sqrt()
    }
    #[inline(always)]
    fn abs(self, a: f64) -> f64 {
        a.abs()
    }
    #[inline(always)]
    fn max(self, a: f64, b: f64) -> f64 {
        if a > b {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn min(self, a: f64, b: f64) -> f64 {
        if a < b {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn gt(self, a: f64, b: f64) -> bool {
        a > b
    }
    #[inline(always)]
    fn ge(self, a: f64, b: f64) -> bool {
        a >= b
    }
    #[inline(always)]
    fn lt(self, a: f64, b: f64) -> bool {
        a < b
    }
    #[inline(always)]
    fn le(self, a: f64, b: f64) -> bool {
        a <= b
    }
    #[inline(always)]
    fn eq(self, a: f64, b: f64) -> bool {
        a == b
    }
    #[inline(always)]
    fn and(self, a: bool, b: bool) -> bool {
        a & b
    }
    #[inline(always)]
    fn or(self, a: bool, b: bool) -> bool {
        a | b
    }
    #[inline(always)]
    fn not(self, a: bool) -> bool {
        !a
    }
    #[inline(always)]
    fn sel(self, k: bool, yes: f64, no: f64) -> f64 {
        if k {
            yes
        } else {
            no
        }
    }
    #[inline(always)]
    fn bits(self, k: bool) -> u32 {
        k as u32
    }
}

/// A 3×3 block, `m[row][col]`, `W` lanes per entry.
pub(crate) type M3<S> = [[<S as LaneOps>::V; 3]; 3];

/// Newton steps from the starting bound.
const NEWTON_STEPS: usize = 8;

/// The upper triangle's entries `(c00, c01, c02, c11, c12, c22)`.
#[inline(always)]
fn upper<S: LaneOps>(c: &M3<S>) -> [S::V; 6] {
    [c[0][0], c[0][1], c[0][2], c[1][1], c[1][2], c[2][2]]
}

/// The smaller of the trace and the largest Gershgorin row sum of the
/// symmetric `c` (upper triangle): at least `λmax` for a positive
/// semi-definite `c`.
#[inline(always)]
fn gershgorin_trace<S: LaneOps>(s: S, c: &M3<S>) -> S::V {
    let [c00, c01, c02, c11, c12, c22] = upper::<S>(c);
    let row = |a: S::V, b: S::V, c: S::V| s.add(s.add(s.abs(a), s.abs(b)), s.abs(c));
    let trace = s.add(s.add(c00, c11), c22);
    let (r0, r1, r2) = (row(c00, c01, c02), row(c01, c11, c12), row(c02, c12, c22));
    let bound = s.min(trace, s.max(r2, s.max(r1, r0)));
    // `max` and `min` would drop a NaN operand: NaN (no bound) then.
    let numbers = s.and(
        s.and(s.eq(trace, trace), s.eq(r0, r0)),
        s.and(s.eq(r1, r1), s.eq(r2, r2)),
    );
    s.sel(numbers, bound, s.splat(f64::NAN))
}

/// Newton's iterate from the Gershgorin–trace bound towards `λmax` of the
/// symmetric `c` (only its upper triangle is read), and that bound.
#[inline(always)]
fn newton_lambda<S: LaneOps>(s: S, c: &M3<S>) -> (S::V, S::V) {
    let [c00, c01, c02, c11, c12, c22] = upper::<S>(c);
    let trace = s.add(s.add(c00, c11), c22);
    let start = gershgorin_trace(s, c);
    let minors = s.add(
        s.add(
            s.sub(s.mul(c00, c11), s.mul(c01, c01)),
            s.sub(s.mul(c00, c22), s.mul(c02, c02)),
        ),
        s.sub(s.mul(c11, c22), s.mul(c12, c12)),
    );
    let det = s.add(
        s.sub(
            s.mul(c00, s.sub(s.mul(c11, c22), s.mul(c12, c12))),
            s.mul(c01, s.sub(s.mul(c01, c22), s.mul(c12, c02))),
        ),
        s.mul(c02, s.sub(s.mul(c01, c12), s.mul(c11, c02))),
    );
    let (zero, three, two) = (s.splat(0.0), s.splat(3.0), s.splat(2.0));
    let mut lambda = start;
    for _ in 0..NEWTON_STEPS {
        let p = s.sub(
            s.mul(s.add(s.mul(s.sub(lambda, trace), lambda), minors), lambda),
            det,
        );
        let dp = s.add(
            s.mul(s.sub(s.mul(three, lambda), s.mul(two, trace)), lambda),
            minors,
        );
        let next = s.sub(lambda, s.div(p, dp));
        lambda = s.sel(s.gt(dp, zero), next, lambda);
    }
    (lambda, start)
}

/// A proven upper bound on `λmax` of the symmetric `c` (module docs).
#[inline(always)]
pub(crate) fn lambda_max_upper<S: LaneOps>(s: S, c: &M3<S>) -> S::V {
    let (lambda, start) = newton_lambda(s, c);
    let mu = s.mul(lambda, s.splat(1.0 + 1e-10));
    let bound = s.min(s.mul(mu, s.splat(1.0 + 1e-13)), start);
    s.sel(certified(s, c, mu), bound, start)
}

/// Whether the `LDLᵀ` factorisation of `μI − C` has positive pivots, which
/// proves `λmax(C) ≤ μ (1 + 10⁻¹³)` (module docs).
#[inline(always)]
fn certified<S: LaneOps>(s: S, c: &M3<S>, mu: S::V) -> S::K {
    let [c00, c01, c02, c11, c12, c22] = upper::<S>(c);
    let zero = s.splat(0.0);
    // LDLᵀ of μI − C.
    let d0 = s.sub(mu, c00);
    let d1 = s.sub(s.sub(mu, c11), s.div(s.mul(c01, c01), d0));
    let e = s.sub(s.sub(zero, c12), s.div(s.mul(c02, c01), d0));
    let d2 = s.sub(
        s.sub(s.sub(mu, c22), s.div(s.mul(c02, c02), d0)),
        s.div(s.mul(e, e), d1),
    );
    s.and(s.and(s.gt(d0, zero), s.gt(d1, zero)), s.gt(d2, zero))
}

/// `1/(λ (1 + 1e-12))/PER_UM`: the stiffness bound of a bound `λ` on
/// `λmax`, with a margin of 1e-12 for the rounding of the exact eigenvalue.
#[inline(always)]
fn floor_of<S: LaneOps>(s: S, lambda: S::V) -> S::V {
    let upper = s.mul(lambda, s.splat(1.0 + 1e-12));
    s.div(s.div(s.splat(1.0), upper), s.splat(PER_UM))
}

/// A lower bound on `1/λmax(c)/PER_UM`, the smallest stiffness of the
/// compliance block `c` (`super::stiffness::smallest_stiffness`): from
/// the Gershgorin–trace bound alone (cheap), or from the proven Newton
/// bound ([`stiffness_floor`], never lower).
#[inline(always)]
pub(crate) fn stiffness_floor_cheap<S: LaneOps>(s: S, c: &M3<S>) -> S::V {
    floor_of(s, gershgorin_trace(s, c))
}

/// The tight form of [`stiffness_floor_cheap`] (module docs).
#[inline(always)]
pub(crate) fn stiffness_floor<S: LaneOps>(s: S, c: &M3<S>) -> S::V {
    floor_of(s, lambda_max_upper(s, c))
}

/// `m mᵀ · k²` (a positive semi-definite block).
#[inline(always)]
fn gram<S: LaneOps>(s: S, m: &M3<S>, k: f64) -> M3<S> {
    let k2 = s.splat(k * k);
    let zero = s.splat(0.0);
    let mut out = [[zero; 3]; 3];
    for i in 0..3 {
        for j in i..3 {
            let mut sum = zero;
            for x in 0..3 {
                sum = s.add(sum, s.mul(m[i][x], m[j][x]));
            }
            out[i][j] = s.mul(sum, k2);
            out[j][i] = out[i][j];
        }
    }
    out
}

/// The Frobenius norm of `m`.
#[inline(always)]
fn frobenius<S: LaneOps>(s: S, m: &M3<S>) -> S::V {
    let mut sum = s.splat(0.0);
    for row in m {
        for &x in row {
            sum = s.add(sum, s.mul(x, x));
        }
    }
    s.sqrt(sum)
}

/// An upper bound on the worst process deflection `max |A f + B m|` over
/// `|f| ≤ F`, `|m| ≤ M` in µm (or µrad) as the exact path
/// (`super::worst_case::worst_deflection`) computes it: the dual bound
/// with a margin of 1e-6 for the exact path's search, capped by the
/// Frobenius bound, then a margin of 1e-12 for its rounding (module docs).
#[inline(always)]
pub(crate) fn process_ceiling<S: LaneOps>(
    s: S,
    a: &M3<S>,
    b: &M3<S>,
    f_max: f64,
    m_max: f64,
) -> S::V {
    let frob = frobenius_sum(s, a, b, f_max, m_max);
    let (p, q) = (gram(s, a, f_max), gram(s, b, m_max));
    let dual_sq = if f_max == 0.0 || m_max == 0.0 {
        // One load is zero: F σmax(A) or M σmax(B).
        s.add(lambda_max_upper(s, &p), lambda_max_upper(s, &q))
    } else {
        let (sp, sq) = (
            s.sqrt(s.max(newton_lambda(s, &p).0, s.splat(0.0))),
            s.sqrt(s.max(newton_lambda(s, &q).0, s.splat(0.0))),
        );
        let t = s.div(sp, s.add(sp, sq));
        let (it, iu) = (
            s.div(s.splat(1.0), t),
            s.div(s.splat(1.0), s.sub(s.splat(1.0), t)),
        );
        let mut m = p;
        for (row, qr) in m.iter_mut().zip(&q) {
            for (x, y) in row.iter_mut().zip(qr) {
                *x = s.add(s.mul(*x, it), s.mul(*y, iu));
            }
        }
        lambda_max_upper(s, &m)
    };
    let dual = s.mul(s.sqrt(dual_sq), s.splat(1.0 + 1e-6));
    // NaN (a zero block, say) leaves the Frobenius bound.
    ceiling_of(s, s.min(dual, frob))
}

/// `F ‖A‖_F + M ‖B‖_F`.
#[inline(always)]
fn frobenius_sum<S: LaneOps>(s: S, a: &M3<S>, b: &M3<S>, f_max: f64, m_max: f64) -> S::V {
    s.add(
        s.mul(s.splat(f_max), frobenius(s, a)),
        s.mul(s.splat(m_max), frobenius(s, b)),
    )
}

/// A bound in µm (or µrad) with a margin of 1e-12 for the exact path's
/// rounding.
#[inline(always)]
fn ceiling_of<S: LaneOps>(s: S, bound: S::V) -> S::V {
    s.mul(s.mul(bound, s.splat(PER_UM)), s.splat(1.0 + 1e-12))
}

/// [`process_ceiling`] from the Frobenius bound alone (cheap, never
/// lower).
#[inline(always)]
pub(crate) fn process_ceiling_cheap<S: LaneOps>(
    s: S,
    a: &M3<S>,
    b: &M3<S>,
    f_max: f64,
    m_max: f64,
) -> S::V {
    ceiling_of(s, frobenius_sum(s, a, b, f_max, m_max))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use crate::statics::worst_case::worst_deflection;
    use nalgebra::Matrix3;

    fn sym3(m: &Matrix3<f64>) -> M3<Scalar> {
        [0, 1, 2].map(|i| [0, 1, 2].map(|j| m[(i, j)]))
    }

    /// A random symmetric positive semi-definite matrix with eigenvalues
    /// of the given sizes.
    fn with_eigenvalues(rng: &mut SplitMix64, l: [f64; 3]) -> Matrix3<f64> {
        let axis = nalgebra::Vector3::new(rng.sym(1.0), rng.sym(1.0), rng.sym(1.0));
        let r = nalgebra::Rotation3::new(axis * 2.0).into_inner();
        r * Matrix3::from_diagonal(&nalgebra::Vector3::from(l)) * r.transpose()
    }

    /// The bound is never below the largest eigenvalue (nalgebra's
    /// symmetric eigensolver and the exact path's closed form) beyond the
    /// margin of a few units in the last place, whether the eigenvalues are apart, two or
    /// three equal, or zero, and within 0.1 % of it for most matrices.
    #[test]
    fn lambda_max_upper_is_above_and_near_the_largest_eigenvalue() {
        let mut rng = SplitMix64::new(3);
        let mut near = 0;
        let n = 4000;
        for i in 0..n {
            let top = rng.range(1e-9, 1e3);
            let l = match i % 5 {
                0 => [top, top, top],
                1 => [top, top * (1.0 - 1e-9), rng.range(0.0, top)],
                2 => [top, 0.0, 0.0],
                3 => [top, rng.range(0.0, top), rng.range(0.0, top)],
                _ => [top, top * rng.range(0.9, 1.0), top * rng.range(0.0, 0.1)],
            };
            let c = with_eigenvalues(&mut rng, l);
            // The exact path's eigenvalue and nalgebra's: the bound with
            // the margin of `stiffness_floor` is above both.
            let exact = c
                .symmetric_eigenvalues()
                .max()
                .max(crate::statics::worst_case::lambda_max_sym3(&c));
            let ub = lambda_max_upper(Scalar, &sym3(&c));
            assert!(ub * (1.0 + 1e-12) >= exact, "{i}: {ub} < {exact} ({l:?})");
            if ub <= exact * (1.0 + 1e-3) {
                near += 1;
            }
        }
        assert!(near > n * 9 / 10, "{near} of {n} within 0.1 %");
    }

    /// The certificate accepts `μ` just above the largest eigenvalue and
    /// refuses it just below, so the bound's proof can fail.
    #[test]
    fn the_certificate_refuses_a_value_below_the_largest_eigenvalue() {
        let mut rng = SplitMix64::new(17);
        for i in 0..2000 {
            let top = rng.range(1e-6, 1e3);
            let l = [top, top * rng.range(0.0, 0.99), top * rng.range(0.0, 0.5)];
            let c = with_eigenvalues(&mut rng, l);
            let exact = c.symmetric_eigenvalues().max();
            assert!(certified(Scalar, &sym3(&c), exact * (1.0 + 1e-8)), "{i}");
            assert!(!certified(Scalar, &sym3(&c), exact * (1.0 - 1e-8)), "{i}");
        }
    }

    /// The process ceiling is never below the exact worst deflection and
    /// is within 1 % of it for most blocks.
    #[test]
    fn process_ceiling_is_above_and_near_the_worst_deflection() {
        let mut rng = SplitMix64::new(9);
        let mut near = 0;
        let n = 2000;
        for i in 0..n {
            let mut a = Matrix3::from_fn(|_, _| rng.sym(1.0)) * rng.range(1e-8, 1e-5);
            let b = Matrix3::from_fn(|_, _| rng.sym(1.0)) * rng.range(1e-8, 1e-5);
            let (f, m) = match i % 4 {
                0 => (0.0, 5.0),
                1 => (100.0, 0.0),
                2 if i % 8 == 2 => {
                    // A zero block with both loads.
                    a = Matrix3::zeros();
                    (50.0, 2.0)
                }
                _ => (rng.range(1.0, 200.0), rng.range(0.1, 20.0)),
            };
            let exact = worst_deflection(&a, &b, f, m) * PER_UM;
            let ub = process_ceiling(Scalar, &sym3(&a), &sym3(&b), f, m);
            assert!(ub >= exact, "{i}: {ub} < {exact}");
            if ub <= exact * 1.01 {
                near += 1;
            }
        }
        assert!(near > n * 8 / 10, "{near} of {n} within 1 %");
    }
}
