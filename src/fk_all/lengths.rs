//! Length homotopy: the assembly modes of one design for many sets of
//! strut lengths, with a Taylor-series predictor.
//!
//! Items: [`RealLegs`], [`LengthSystem`], [`AtEnd`], [`Taylor`],
//! [`TaylorSettings`], [`track_lengths`].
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
use super::formulation::{dot4, eval_legs, leg_r};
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

    /// `r_i(v) = v_y + M_i v_x`.
    #[inline(always)]
    fn r(&self, i: usize, v: &Vec8) -> [C; 4] {
        leg_r(&self.d[i], &self.e[i], v)
    }

    /// `r_i(v)` for the six legs.
    #[inline(always)]
    fn rs(&self, v: &Vec8) -> [[C; 4]; 6] {
        std::array::from_fn(|i| self.r(i, v))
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

    /// `H` at `(z, s)`.
    pub(crate) fn value(&self, z: &Vec8, s: f64) -> Vec8 {
        let q = self.q(s);
        let xx = dot_x(z, z);
        let mut f = Vec8::zeros();
        for i in 0..6 {
            let r = self.legs.r(i, z);
            f[i] = dot4(&r, &r) - q[i] * xx;
        }
        f[6] = (0..4).map(|i| z[i] * z[i + 4]).sum();
        f[7] = self.patch.dot(z) - C::new(1.0, 0.0);
        f
    }

    /// `H` and `H_z` at `(z, s)`: leg row `i` is `2 (M_iᵀ r_i − q_i² x, r_i)`.
    pub(crate) fn eval(&self, z: &Vec8, s: f64) -> (Vec8, Mat8) {
        eval_legs(&self.legs.d, &self.legs.e, &self.q(s), &self.patch, z)
    }
}

/// The target system of a [`LengthSystem`] (`s = 1`), for the end game.
pub(crate) struct AtEnd<'a>(pub &'a LengthSystem);

impl super::endgame::Target for AtEnd<'_> {
    fn eval(&self, z: &Vec8) -> (Vec8, Mat8) {
        self.0.eval(z, 1.0)
    }
}

/// Taylor coefficients `z₁ … z₄` of the path through `(z₀, s)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Taylor {
    /// `z₁ … z₄`.
    pub c: [Vec8; 4],
}

impl Taylor {
    /// The coefficients at a point `z0` of the path (see the module docs),
    /// with `lu` the factorisation of `H_z` at `z0` or at a point within the
    /// corrector tolerance of it; `None` if they are not finite.
    pub(crate) fn from_lu(sys: &LengthSystem, lu: &Lu8, z0: &Vec8, s: f64) -> Option<Self> {
        let q = sys.q(s);
        let d = |u: &Vec8, v: &Vec8| {
            let uv = dot_x(u, v);
            let mut r = Vec8::zeros();
            for i in 0..6 {
                r[i] = sys.dq[i] * uv;
            }
            r
        };
        // `B(u, v)` with `ru = r_i(u)`, `rv = r_i(v)`.
        let b = |u: &Vec8, v: &Vec8, ru: &[[C; 4]; 6], rv: &[[C; 4]; 6]| {
            let uv = dot_x(u, v);
            let mut r = Vec8::zeros();
            for i in 0..6 {
                r[i] = dot4(&ru[i], &rv[i]) - q[i] * uv;
            }
            r[6] = (0..4).map(|i| u[i] * v[i + 4] + u[i + 4] * v[i]).sum::<C>() * 0.5;
            r
        };
        let two = C::from(2.0);
        let z1 = lu.solve(&d(z0, z0));
        let r1 = sys.legs.rs(&z1);
        let z2 = lu.solve(&(d(z0, &z1) * two - b(&z1, &z1, &r1, &r1)));
        let r2 = sys.legs.rs(&z2);
        let z3 = lu.solve(&((d(z0, &z2) * two + d(&z1, &z1)) - b(&z1, &z2, &r1, &r2) * two));
        let r3 = sys.legs.rs(&z3);
        let z4 = lu.solve(
            &((d(z0, &z3) + d(&z1, &z2)) * two
                - b(&z1, &z3, &r1, &r3) * two
                - b(&z2, &z2, &r2, &r2)),
        );
        let c = [z1, z2, z3, z4];
        c.iter()
            .all(|v| v.iter().all(|e| e.re.is_finite() && e.im.is_finite()))
            .then_some(Self { c })
    }

    /// `z₀ + Σ z_k h^k`.
    pub(crate) fn predict(&self, z0: &Vec8, h: f64) -> Vec8 {
        let [z1, z2, z3, z4] = &self.c;
        let h = C::from(h);
        z0 + (z1 + (z2 + (z3 + z4 * h) * h) * h) * h
    }
}

/// Step control of [`track_lengths`].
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
fn correct(sys: &LengthSystem, z: &Vec8, s: f64, tol: f64) -> (Option<(Vec8, Lu8)>, f64) {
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
pub(crate) fn track_lengths(sys: &LengthSystem, z0: &Vec8, set: &TaylorSettings) -> PathEnd {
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
        let Some(tay) = Taylor::from_lu(sys, &lu, &z, s) else {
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
    fn newton(sys: &LengthSystem, z: &Vec8, s: f64) -> Option<Vec8> {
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

    fn taylor_at(sys: &LengthSystem, z: &Vec8, s: f64) -> Taylor {
        let lu = Lu8::factor(&sys.eval(z, s).1).unwrap();
        Taylor::from_lu(sys, &lu, z, s).unwrap()
    }

    /// The Taylor coefficients against derivatives of the path computed by
    /// Newton at nearby `s` (finite differences of order 2 and 4).
    #[test]
    fn taylor_coefficients_match_the_path() {
        let mut rng = SplitMix64::new(11);
        let (sys, _) = random_system(&mut rng);
        // A point on the path: Newton on H(·, s) from random starts.
        let s = 0.4;
        let z0 = (0..200)
            .find_map(|_| newton(&sys, &random_patch(&mut rng), s))
            .expect("a solution of the random system");
        let tay = taylor_at(&sys, &z0, s);
        let on_path = |t: f64| newton(&sys, &tay.predict(&z0, t - s), t).expect("converges");
        let e = 1e-3;
        let (zp, zm) = (on_path(s + e), on_path(s - e));
        let (zp2, zm2) = (on_path(s + 2.0 * e), on_path(s - 2.0 * e));
        let d1 = (zp - zm) / C::from(2.0 * e);
        let d2 = (zp - z0 * C::from(2.0) + zm) / C::from(2.0 * e * e);
        let d3 = (zp2 - zp * C::from(2.0) + zm * C::from(2.0) - zm2) / C::from(12.0 * e * e * e);
        let scale = 1.0 + z0.norm();
        assert!((d1 - tay.c[0]).norm() < 1e-5 * scale, "z1");
        assert!((d2 - tay.c[1]).norm() < 1e-4 * scale, "z2");
        // d3 = z'''/6 = z3.
        assert!((d3 - tay.c[2]).norm() < 1e-2 * scale, "z3");
        // The degree-4 prediction beats the degree-3 one at a small step.
        let h = 0.02;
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
