//! Length homotopy: the assembly modes of one design for many sets of
//! strut lengths, with a Taylor-series predictor; the same tracker on a
//! segment of the whole parameter space prepares a design.
//!
//! Items: [`RealLegs`], [`LengthSystem`], [`AtEnd`], [`Taylor`],
//! [`TaylorHomotopy`], [`SegmentSystem`], [`TaylorSettings`], [`track_taylor`].
//!
//! For a fixed design the leg quadrics of [`super::formulation`] depend on
//! the squared lengths only through the term `−q²·(x·x)`:
//!
//! ```text
//! L_i(z; q) = zᵀ A_i z − q_i² (x·x),    A_i = leg matrix with q_i = 0,
//! ```
//!
//! and, with the leg quaternion `r_i(z) = y + x p_i − b_i x` (linear in
//! `z`; `zᵀ A_i z = r_i·r_i`, see the derivation in
//! [`super::formulation`]), `L_i = r_i·r_i − q_i² (x·x)`: evaluating a leg
//! costs two sparse 4×4 products instead of a dense 8×8 one. The straight
//! segment `q²(s) = q²₀ + s (q²₁ − q²₀)` from a generic
//! complex start `q²₀` (solved once per design, see `DesignStart` in the
//! parent module) to the target `q²₁` is a coefficient-parameter homotopy
//! (Morgan & Sommese 1989) in six parameters, linear in `s`. Because the
//! segment is complex and the start generic, it avoids the discriminant
//! with probability one; no gamma is needed.
//!
//! # Taylor predictor
//!
//! `H(z, s)` is quadratic in `z` and linear in `s`, so the Taylor
//! coefficients of the path `z(s + σ) = Σ z_k σ^k` follow exactly from one
//! factorisation of `J = H_z(z₀, s)`. With the symmetric bilinear forms
//! `B(u, v)_i = r_i(u)·r_i(v) − q_i²(s) u_x·v_x` (legs), `B(u, v)_6 = ½(u_x·v_y +
//! u_y·v_x)` (Study quadric), `D(u, v)_i = Δq²_i u_x·v_x` and the chart row
//! zero, the coefficient of `σ^k` in `H(z(s+σ), s+σ) = 0` gives
//!
//! ```text
//! J z_k = −Σ_{a+b=k; a,b≥1} B(z_a, z_b) + Σ_{a+b=k−1} D(z_a, z_b).
//! ```
//!
//! On a segment of the whole parameter space ([`SegmentSystem`], the
//! preparation of a design) the joints move too, `r_i(s + σ) = r_i + σ M₁ᵢ x`,
//! which subtracts `2 Σ_{a+b=k−1} r_i(z_a)·M₁ᵢ x_b + Σ_{a+b=k−2} M₁ᵢ x_a·M₁ᵢ x_b`
//! from leg row `i` of the right-hand side (`taylor_coefficients`); the
//! factorisation is still the one of `J`.
//!
//! The predictor is the Taylor polynomial of degree 4. Its error at step
//! `h` is estimated as `|z₅| h⁵` with `|z₅| ≈ |z₄|²/|z₃|` (ratio test; the
//! same ratio `ρ = |z₃|/|z₄|` estimates the distance to the nearest
//! singularity of the path in the complex `s`-plane, and steps stay below
//! `ρ/2`). A rejected step is halved and re-predicted from the same
//! coefficients, so rejections cost only corrector evaluations. (Cf.
//! S. Telen, M. Van Barel, J. Verschelde, "A robust numerical path tracking
//! algorithm for polynomial homotopy continuation", SIAM J. Sci. Comput. 42
//! (2020), and S. Timme, "Mixed precision path tracking for polynomial
//! homotopy continuation", Adv. Comput. Math. 47 (2021), who use Padé
//! approximants on the same coefficients.)

use nalgebra::Vector3;

use super::complex::{Mat8, Vec8, C};
use super::formulation::{dot4, eval_legs, leg_r, Params};
use super::lu8::Lu8;
use super::tracker::{PathEnd, PathStatus};

/// `u_x · v_x` (bilinear, no conjugation).
#[inline(always)]
fn dot_x(u: &Vec8, v: &Vec8) -> C {
    u[0] * v[0] + u[1] * v[1] + u[2] * v[2] + u[3] * v[3]
}

/// The legs of a real design (internal units): `d_i = b_i − p_i` and
/// `e_i = b_i + p_i`, so that `r_i(v) = v_y + M_i v_x` with
/// `M_i x = x p_i − b_i x = (d_i·x_v, −d_i x₀ − e_i × x_v)`; `M_i` is
/// antisymmetric.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RealLegs {
    d: [[f64; 3]; 6],
    e: [[f64; 3]; 6],
}

impl RealLegs {
    /// Legs with base joints `b` and platform joints `p`.
    pub(crate) fn new(b: &[Vector3<f64>; 6], p: &[Vector3<f64>; 6]) -> Self {
        Self {
            d: std::array::from_fn(|i| std::array::from_fn(|k| b[i][k] - p[i][k])),
            e: std::array::from_fn(|i| std::array::from_fn(|k| b[i][k] + p[i][k])),
        }
    }
}

/// The homotopy `H(z, s)`: six legs with `q²(s) = q²₀ + s Δq²`, the Study
/// quadric and the chart `c·z = 1`.
#[derive(Debug, Clone)]
pub(crate) struct LengthSystem {
    /// Leg quadrics at zero length.
    pub legs: RealLegs,
    /// Start squared lengths.
    pub q0: [C; 6],
    /// Target minus start squared lengths.
    pub dq: [C; 6],
    /// Chart vector.
    pub patch: Vec8,
}

impl LengthSystem {
    fn q(&self, s: f64) -> [C; 6] {
        std::array::from_fn(|i| self.q0[i] + self.dq[i] * s)
    }
}

/// A homotopy `H(z, s)` linear in `s` in its parameters, whose paths
/// [`track_taylor`] follows: value, Jacobian and the Taylor coefficients of
/// the path from one factorisation of the Jacobian.
pub(crate) trait TaylorHomotopy {
    /// `H` at `(z, s)`.
    fn value(&self, z: &Vec8, s: f64) -> Vec8;
    /// `H` and `H_z` at `(z, s)`: leg row `i` is `2 (M_iᵀ r_i − q_i² x, r_i)`.
    fn eval(&self, z: &Vec8, s: f64) -> (Vec8, Mat8);
    /// The coefficients `z₁ … z₄` of the path through `(z0, s)`, with `lu`
    /// the factorisation of `H_z` at `z0` or at a point within the corrector
    /// tolerance of it; `None` if they are not finite.
    fn taylor(&self, lu: &Lu8, z0: &Vec8, s: f64) -> Option<Taylor>;
}

impl TaylorHomotopy for LengthSystem {
    fn value(&self, z: &Vec8, s: f64) -> Vec8 {
        legs_value(&self.legs.d, &self.legs.e, &self.q(s), &self.patch, z)
    }

    fn eval(&self, z: &Vec8, s: f64) -> (Vec8, Mat8) {
        eval_legs(&self.legs.d, &self.legs.e, &self.q(s), &self.patch, z)
    }

    fn taylor(&self, lu: &Lu8, z0: &Vec8, s: f64) -> Option<Taylor> {
        let legs = Legs {
            d: &self.legs.d,
            e: &self.legs.e,
            q: self.q(s),
            dq: self.dq,
            moving: None,
        };
        legs.taylor(lu, z0)
    }
}

/// The parameter homotopy on a straight segment of the parameter space,
/// `P(s) = P₀ + s (P₁ − P₀)` (joints and squared lengths, complex): leg
/// data `d(s) = d₀ + s d₁`, `e(s) = e₀ + s e₁`, `q²(s) = q²₀ + s q²₁` (see
/// [`leg_r`]). From a generic complex `P₀` the complex line through `P₀`
/// and `P₁` meets the discriminant at finitely many points, none of them on
/// the real segment with probability one (Morgan & Sommese 1989), so no
/// gamma is needed; a different route goes through a second generic point.
#[derive(Debug, Clone)]
pub(crate) struct SegmentSystem {
    d: [[[C; 3]; 6]; 2],
    e: [[[C; 3]; 6]; 2],
    q: [[C; 6]; 2],
    patch: Vec8,
}

impl SegmentSystem {
    /// The segment from `start` to `target` in the chart `patch·z = 1`.
    pub(crate) fn new(start: &Params, target: &Params, patch: &Vec8) -> Self {
        let d0: [[C; 3]; 6] = std::array::from_fn(|i| (start.b[i] - start.p[i]).into());
        let e0: [[C; 3]; 6] = std::array::from_fn(|i| (start.b[i] + start.p[i]).into());
        let d1: [[C; 3]; 6] =
            std::array::from_fn(|i| (target.b[i] - target.p[i] - start.b[i] + start.p[i]).into());
        let e1: [[C; 3]; 6] =
            std::array::from_fn(|i| (target.b[i] + target.p[i] - start.b[i] - start.p[i]).into());
        Self {
            d: [d0, d1],
            e: [e0, e1],
            q: [
                start.q2,
                std::array::from_fn(|i| target.q2[i] - start.q2[i]),
            ],
            patch: *patch,
        }
    }

    /// Leg data `d(s)`, `e(s)`, `q²(s)`.
    #[inline(always)]
    fn at(&self, s: f64) -> ([[C; 3]; 6], [[C; 3]; 6], [C; 6]) {
        let lerp = |a: &[[[C; 3]; 6]; 2]| -> [[C; 3]; 6] {
            std::array::from_fn(|k| std::array::from_fn(|m| a[0][k][m] + a[1][k][m] * s))
        };
        (
            lerp(&self.d),
            lerp(&self.e),
            std::array::from_fn(|k| self.q[0][k] + self.q[1][k] * s),
        )
    }
}

impl TaylorHomotopy for SegmentSystem {
    fn value(&self, z: &Vec8, s: f64) -> Vec8 {
        let (d, e, q) = self.at(s);
        legs_value(&d, &e, &q, &self.patch, z)
    }

    fn eval(&self, z: &Vec8, s: f64) -> (Vec8, Mat8) {
        let (d, e, q) = self.at(s);
        eval_legs(&d, &e, &q, &self.patch, z)
    }

    fn taylor(&self, lu: &Lu8, z0: &Vec8, s: f64) -> Option<Taylor> {
        let (d, e, q) = self.at(s);
        let legs = Legs {
            d: &d,
            e: &e,
            q,
            dq: self.q[1],
            moving: Some((&self.d[1], &self.e[1])),
        };
        legs.taylor(lu, z0)
    }
}

/// `H` alone (six legs `r_i·r_i − q_i² x·x`, the Study quadric, the chart).
#[inline(always)]
fn legs_value<T: Copy>(d: &[[T; 3]; 6], e: &[[T; 3]; 6], q: &[C; 6], patch: &Vec8, z: &Vec8) -> Vec8
where
    C: std::ops::Mul<T, Output = C>,
{
    values_of(
        &std::array::from_fn(|i| leg_r(&d[i], &e[i], z)),
        q,
        patch,
        z,
    )
}

/// [`legs_value`] from the leg quaternions `r` at `z`.
#[inline(always)]
fn values_of(r: &[[C; 4]; 6], q: &[C; 6], patch: &Vec8, z: &Vec8) -> Vec8 {
    let xx = dot_x(z, z);
    let mut f = Vec8::zeros();
    for i in 0..6 {
        f[i] = dot4(&r[i], &r[i]) - q[i] * xx;
    }
    f[6] = (0..4).map(|i| z[i] * z[i + 4]).sum();
    f[7] = patch.dot(z) - C::new(1.0, 0.0);
    f
}

/// The legs at one point of a homotopy linear in `s`: data `d`, `e` of the
/// leg maps `r_i`, squared lengths `q` and their rate `dq`, and the rates
/// `(d₁, e₁)` of the leg data when the joints move (then `r_i(s + σ)(v) =
/// r_i(v) + σ M₁ᵢ v_x`).
struct Legs<'a, T> {
    d: &'a [[T; 3]; 6],
    e: &'a [[T; 3]; 6],
    q: [C; 6],
    dq: [C; 6],
    moving: Option<(&'a [[C; 3]; 6], &'a [[C; 3]; 6])>,
}

impl<T: Copy> Legs<'_, T>
where
    C: std::ops::Mul<T, Output = C>,
{
    /// The Taylor coefficients `z₁ … z₄` (see the module docs).
    #[inline(always)]
    fn taylor(&self, lu: &Lu8, z0: &Vec8) -> Option<Taylor> {
        let rs =
            |v: &Vec8| -> [[C; 4]; 6] { std::array::from_fn(|i| leg_r(&self.d[i], &self.e[i], v)) };
        let ms = self
            .moving
            .map(|(d1, e1)| move |v: &Vec8| leg_rates(d1, e1, v));
        taylor_coefficients(rs, ms, &self.q, &self.dq, lu, z0)
    }
}

/// `M₁ᵢ v_x` for the leg-data rates `d1`, `e1` (see [`leg_r`]).
#[inline(always)]
fn leg_rates(d1: &[[C; 3]; 6], e1: &[[C; 3]; 6], v: &Vec8) -> [[C; 4]; 6] {
    let mut x = *v;
    for c in 4..8 {
        x[c] = C::default();
    }
    std::array::from_fn(|i| leg_r(&d1[i], &e1[i], &x))
}

/// The Taylor coefficients `z₁ … z₄` of the path through `z0` (see the
/// module docs) with the leg quaternions `rs(v) = (r_i(v))_i`, for moving
/// joints their rates `ms(v) = (M₁ᵢ v_x)_i`, the squared lengths `q` and
/// their rates `dq`: the coefficient of `σ^k` of leg `i` is
///
/// ```text
/// Σ_{a+b=k} (r_a·r_b − q x_a·x_b) + 2 Σ_{a+b=k−1} r_a·m_b + Σ_{a+b=k−2} m_a·m_b − dq Σ_{a+b=k−1} x_a·x_b = 0
/// ```
///
/// (`r_a = r_i(z_a)`, `m_a = M₁ᵢ x_a`); the terms in `z_k` are `(J z_k)_i`.
#[inline(always)]
fn taylor_coefficients<R, M>(
    rs: R,
    ms: Option<M>,
    q: &[C; 6],
    dq: &[C; 6],
    lu: &Lu8,
    z0: &Vec8,
) -> Option<Taylor>
where
    R: Fn(&Vec8) -> [[C; 4]; 6],
    M: Fn(&Vec8) -> [[C; 4]; 6],
{
    let zero = [[C::default(); 4]; 6];
    let mut z = [*z0; 5];
    // `r_i(z_a)` and, for moving joints, `M₁ᵢ x_a`, for `a < 4`.
    let mut r0 = [zero; 4];
    let mut r1 = [zero; 4];
    r0[0] = rs(z0);
    if let Some(m) = &ms {
        r1[0] = m(z0);
    }
    for k in 1..5 {
        // Pairs `(a, k − a)` with `a, k − a ≥ 1`, once each by symmetry.
        let mut sxx = C::default();
        let mut sxy = C::default();
        let mut pairs = [C::default(); 6];
        for a in 1..=k / 2 {
            let w = if 2 * a == k { 1.0 } else { 2.0 };
            let (za, zb) = (&z[a], &z[k - a]);
            sxx += dot_x(za, zb) * w;
            sxy += (0..4)
                .map(|c| za[c] * zb[c + 4] + zb[c] * za[c + 4])
                .sum::<C>()
                * (0.5 * w);
            for i in 0..6 {
                pairs[i] += dot4(&r0[a][i], &r0[k - a][i]) * w;
            }
        }
        let sdx: C = (0..k).map(|a| dot_x(&z[a], &z[k - 1 - a])).sum();
        let mut rhs = Vec8::zeros();
        for i in 0..6 {
            let mut acc = pairs[i] - q[i] * sxx - dq[i] * sdx;
            if ms.is_some() {
                for a in 0..k {
                    acc += dot4(&r0[a][i], &r1[k - 1 - a][i]) * 2.0;
                }
                for a in 0..k.saturating_sub(1) {
                    acc += dot4(&r1[a][i], &r1[k - 2 - a][i]);
                }
            }
            rhs[i] = -acc;
        }
        rhs[6] = -sxy;
        z[k] = lu.solve(&rhs);
        if k < 4 {
            r0[k] = rs(&z[k]);
            if let Some(m) = &ms {
                r1[k] = m(&z[k]);
            }
        }
    }
    let c = [z[1], z[2], z[3], z[4]];
    c.iter()
        .all(|v| v.iter().all(|e| e.re.is_finite() && e.im.is_finite()))
        .then_some(Taylor { c })
}

/// The target system of a [`LengthSystem`] (`s = 1`), for the end game.
pub(crate) struct AtEnd<'a>(pub &'a LengthSystem);

impl super::endgame::Target for AtEnd<'_> {
    fn eval(&self, z: &Vec8) -> (Vec8, Mat8) {
        TaylorHomotopy::eval(self.0, z, 1.0)
    }
}

/// Taylor coefficients `z₁ … z₄` of the path through `(z₀, s)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Taylor {
    /// `z₁ … z₄`.
    pub c: [Vec8; 4],
}

impl Taylor {
    /// `z₀ + Σ z_k h^k`.
    pub(crate) fn predict(&self, z0: &Vec8, h: f64) -> Vec8 {
        let [z1, z2, z3, z4] = &self.c;
        let h = C::from(h);
        z0 + (z1 + (z2 + (z3 + z4 * h) * h) * h) * h
    }
}

/// Step control of [`track_taylor`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct TaylorSettings {
    /// Predictor error the step aims at (relative to `1 + |z|`).
    pub target_err: f64,
    /// Largest accepted first corrector update (relative).
    pub accept_err: f64,
    /// Relative corrector tolerance.
    pub tol: f64,
    /// Steps at most this fraction of the estimated convergence radius.
    pub radius_frac: f64,
    /// Smallest step before the path is declared stalled.
    pub hmin: f64,
    /// Step budget (accepted and rejected).
    pub max_tries: usize,
    /// `|z|` beyond which the path is declared divergent.
    pub blowup: f64,
}

impl Default for TaylorSettings {
    fn default() -> Self {
        Self {
            target_err: 1e-4,
            accept_err: 1e-3,
            tol: 1e-8,
            radius_frac: 0.5,
            hmin: 1e-12,
            max_tries: 2000,
            blowup: 1e8,
        }
    }
}

/// Corrector at fixed `s` from the predicted point `z`: one Newton step,
/// then at most two chord steps with the same factorisation while the
/// updates contract. Returns the point, the factorisation (for the next
/// Taylor coefficients) and the first update relative to `1 + |z|` (the
/// predictor error), or `None` when it does not converge to `tol`.
fn correct<H: TaylorHomotopy>(sys: &H, z: &Vec8, s: f64, tol: f64) -> (Option<(Vec8, Lu8)>, f64) {
    let (f, j) = sys.eval(z, s);
    let Some(lu) = Lu8::factor(&j) else {
        return (None, f64::INFINITY);
    };
    let dz = lu.solve(&f);
    let mut z = z - dz;
    let mut last = dz.norm();
    let first = last / (1.0 + z.norm());
    if !first.is_finite() {
        return (None, f64::INFINITY);
    }
    if first <= tol {
        return (Some((z, lu)), first);
    }
    for _ in 0..2 {
        let dz = lu.solve(&sys.value(&z, s));
        let n = dz.norm();
        if !n.is_finite() || n > 0.25 * last {
            return (None, first);
        }
        z -= dz;
        if n <= tol * (1.0 + z.norm()) {
            return (Some((z, lu)), first);
        }
        last = n;
    }
    (None, first)
}

/// Tracks the path from `(z0, 0)` to `s = 1` (see the module docs).
pub(crate) fn track_taylor<H: TaylorHomotopy>(sys: &H, z0: &Vec8, set: &TaylorSettings) -> PathEnd {
    let mut z = *z0;
    let mut s = 0.0f64;
    let mut steps = 0usize;
    let mut tries = 0usize;
    let end = |z, s, status, steps| PathEnd {
        z,
        s,
        status,
        steps,
    };
    let Some(mut lu) = Lu8::factor(&sys.eval(&z, s).1) else {
        return end(z, s, PathStatus::Stalled, steps);
    };
    while s < 1.0 {
        let Some(tay) = sys.taylor(&lu, &z, s) else {
            return end(z, s, PathStatus::Stalled, steps);
        };
        let zn = 1.0 + z.norm();
        let n3 = tay.c[2].norm();
        let n4 = tay.c[3].norm();
        let mut h = if n4 > 0.0 && n3 > 0.0 {
            let radius = n3 / n4;
            let err_h = (set.target_err * zn * n3 / (n4 * n4)).powf(0.2);
            err_h.min(set.radius_frac * radius)
        } else {
            1.0
        };
        loop {
            if tries >= set.max_tries || h < set.hmin {
                return end(z, s, PathStatus::Stalled, steps);
            }
            tries += 1;
            let last = h >= 1.0 - s;
            let s1 = if last { 1.0 } else { s + h };
            let zp = tay.predict(&z, s1 - s);
            match correct(sys, &zp, s1, set.tol) {
                (Some((zc, lc)), err) if err <= set.accept_err => {
                    z = zc;
                    lu = lc;
                    s = s1;
                    steps += 1;
                    break;
                }
                _ => h *= 0.5,
            }
        }
        if z.norm() > set.blowup {
            return end(z, s, PathStatus::Diverged, steps);
        }
    }
    end(z, 1.0, PathStatus::Reached, steps)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk_all::complex::{random_patch, NV};
    use crate::rng::SplitMix64;

    /// A random real design with complex start and target squared lengths,
    /// and its leg matrices.
    fn random_system(rng: &mut SplitMix64) -> (LengthSystem, [Mat8; 6]) {
        let mut v = || Vector3::new(rng.normal(), rng.normal(), rng.normal());
        let b: [Vector3<f64>; 6] = std::array::from_fn(|_| v());
        let p: [Vector3<f64>; 6] = std::array::from_fn(|_| v());
        let a: [Mat8; 6] = std::array::from_fn(|i| {
            crate::fk_all::formulation::leg_matrix(
                &b[i].map(C::from),
                &p[i].map(C::from),
                C::default(),
            )
        });
        let sys = LengthSystem {
            legs: RealLegs::new(&b, &p),
            q0: std::array::from_fn(|_| rng.complex()),
            dq: std::array::from_fn(|_| rng.complex()),
            patch: random_patch(rng),
        };
        (sys, a)
    }

    #[test]
    fn eval_matches_quadrics_and_jacobian_matches_differences() {
        let mut rng = SplitMix64::new(5);
        let (sys, a) = random_system(&mut rng);
        let z = random_patch(&mut rng);
        let s = 0.3;
        let (f, j) = sys.eval(&z, s);
        let q = sys.q(s);
        for i in 0..6 {
            let direct = z.dot(&(a[i] * z)) - q[i] * dot_x(&z, &z);
            assert!((direct - f[i]).norm() < 1e-12);
        }
        let e = 1e-6;
        for c in 0..NV {
            let mut zp = z;
            let mut zm = z;
            zp[c] += C::from(e);
            zm[c] -= C::from(e);
            let fd = (sys.eval(&zp, s).0 - sys.eval(&zm, s).0) / C::from(2.0 * e);
            assert!((fd - j.column(c)).norm() < 1e-7);
        }
    }

    /// Newton's method to full precision, `None` without convergence.
    fn newton<H: TaylorHomotopy>(sys: &H, z: &Vec8, s: f64) -> Option<Vec8> {
        let mut z = *z;
        for _ in 0..40 {
            let (f, j) = sys.eval(&z, s);
            let dz = Lu8::factor(&j)?.solve(&f);
            z -= dz;
            if dz.norm() <= 1e-15 * (1.0 + z.norm()) {
                return Some(z);
            }
        }
        (sys.value(&z, s).norm() <= 1e-13).then_some(z)
    }

    fn taylor_at<H: TaylorHomotopy>(sys: &H, z: &Vec8, s: f64) -> Taylor {
        let lu = Lu8::factor(&sys.eval(z, s).1).unwrap();
        sys.taylor(&lu, z, s).unwrap()
    }

    /// The Taylor coefficients against derivatives of the path computed by
    /// Newton at nearby `s` (finite differences of order 2 and 4).
    #[test]
    fn taylor_coefficients_match_the_path() {
        let mut rng = SplitMix64::new(11);
        let (sys, _) = random_system(&mut rng);
        coefficients_match_the_path(&sys, &mut rng);
    }

    /// The same for a segment in parameter space (moving joints, complex).
    #[test]
    fn segment_taylor_coefficients_match_the_path() {
        let mut rng = SplitMix64::new(12);
        let start = crate::fk_all::formulation::generic_params(&mut rng);
        let target = crate::fk_all::formulation::generic_params(&mut rng);
        let sys = SegmentSystem::new(&start, &target, &random_patch(&mut rng));
        coefficients_match_the_path(&sys, &mut rng);
        // Its value and Jacobian are those of the target system at `s = 1`
        // and of the parameters in between elsewhere.
        let z = random_patch(&mut rng);
        let at = |p: &Params| crate::fk_all::formulation::QuadSystem::new(p, &sys.patch).eval(&z);
        let (f1, j1) = sys.eval(&z, 1.0);
        let (ft, jt) = at(&target);
        assert!((f1 - ft).norm() < 1e-12 && (j1 - jt).norm() < 1e-12);
        let mid = start.lerp(&target, C::from(0.3));
        let (fm, jm) = at(&mid);
        let (f3, j3) = sys.eval(&z, 0.3);
        assert!((f3 - fm).norm() < 1e-12 && (j3 - jm).norm() < 1e-12);
        assert!((sys.value(&z, 0.3) - fm).norm() < 1e-12);
    }

    fn coefficients_match_the_path<H: TaylorHomotopy>(sys: &H, rng: &mut SplitMix64) {
        // A point on the path: Newton on H(·, s) from random starts.
        let s = 0.4;
        let z0 = (0..200)
            .find_map(|_| newton(sys, &random_patch(rng), s))
            .expect("a solution of the random system");
        let tay = taylor_at(sys, &z0, s);
        let on_path = |t: f64| newton(sys, &tay.predict(&z0, t - s), t).expect("converges");
        // Steps well inside the convergence radius `|z₃|/|z₄|` of the series.
        let radius = tay.c[2].norm() / tay.c[3].norm();
        let e = (0.01 * radius).min(1e-3);
        let (zp, zm) = (on_path(s + e), on_path(s - e));
        let (zp2, zm2) = (on_path(s + 2.0 * e), on_path(s - 2.0 * e));
        // Central differences of order 4, 4 and 2 (z₂ = z''/2, z₃ = z'''/6).
        let d1 = ((zp - zm) * C::from(8.0) - zp2 + zm2) / C::from(12.0 * e);
        let d2 =
            ((zp + zm) * C::from(16.0) - z0 * C::from(30.0) - zp2 - zm2) / C::from(24.0 * e * e);
        let d3 = (zp2 - zp * C::from(2.0) + zm * C::from(2.0) - zm2) / C::from(12.0 * e * e * e);
        // Errors relative to the size of the path point and the coefficient.
        let scale = 1.0 + z0.norm();
        let rel = |d: Vec8, c: &Vec8| (d - c).norm() / (scale + c.norm());
        let err = [rel(d1, &tay.c[0]), rel(d2, &tay.c[1]), rel(d3, &tay.c[2])];
        assert!(err[0] < 1e-6, "z1 {err:?}");
        assert!(err[1] < 1e-5, "z2 {err:?}");
        assert!(err[2] < 1e-2, "z3 {err:?}");
        // The degree-4 prediction beats the degree-3 one at a small step.
        let h = (0.4 * radius).min(0.02);
        let exact = on_path(s + h);
        let p4 = tay.predict(&z0, h);
        let p3 = {
            let [z1, z2, z3, _] = &tay.c;
            let hc = C::from(h);
            z0 + (z1 + (z2 + z3 * hc) * hc) * hc
        };
        assert!((exact - p4).norm() < (exact - p3).norm());
    }
}
