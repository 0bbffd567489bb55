//! End game: classification of path endpoints as finite, at infinity or
//! failed, and the test for positive-dimensional solution sets.
//!
//! Items: [`Target`], [`Endpoint`], [`classify`], [`local_dimension`], [`Local`], [`rcond`],
//! [`rcond_bound`], [`polish`].
//!
//! Paths are tracked in the affine chart `c·z = 1` of `P⁷` (see
//! [`super::formulation`]), so no path needs to leave a bounded region: a
//! pose "at infinity" is a chart point with rotation part `x → 0` (the
//! spurious surface `x = 0, y·y = 0`). Every endpoint is polished by Newton
//! at `s = 1`; then
//!
//! * `|x| / |z| < 1e-6`, `|x·x|/|x|² < 1e-8` (the pose `R = NR(x)/N`,
//!   `t = y x̄/N` is at infinity) or divergence → at infinity;
//! * a path that stalled near `s = 1` with `|x|/|z| < 1e-2` or
//!   `|x·x|/|x|² < 1e-3` → at infinity:
//!   paths to the spurious surface approach it like `|x| ~ (1 − s)^(1/2)`,
//!   the tracker stalls at `1 − s ≈ 1e-6…1e-8` with `|x|/|z| ≈ 1e-4`,
//!   while genuine endpoints have `|x|/|z| = O(1)`;
//! * Newton at `s = 1` converged (residual `≤ 1e-9`) → finite, with the
//!   reciprocal condition number `σ_min/σ_max` of the Jacobian (or a bound
//!   within a factor 8 of it when the Jacobian is far from singular);
//! * `s ≈ 1` reached with a small residual but no Newton convergence →
//!   finite and singular;
//! * anything else → failed.
//!
//! A finite endpoint with a singular Jacobian is either a multiple isolated
//! root or a point of a positive-dimensional component (self-motion). The
//! two are told apart by [`local_dimension`]: project the endpoint onto
//! `F = 0` (Gauss–Newton, truncated pseudo-inverse), step `ε` along the
//! null vector `v` of the Jacobian and project back with the extra condition
//! `vᴴ(z' − z) = ε`; success for `ε = 1e-3` and `1e-4` means a curve of
//! solutions passes through `z` (a simplified local dimension test, cf.
//! Sommese & Wampler 2005, ch. 13).

use nalgebra::SMatrix;

use super::complex::{Mat8, Vec8, C, NV};
use super::formulation::QuadSystem;
use super::lu8::{solve8, Lu8};
use super::tracker::{PathEnd, PathStatus};

/// Classified endpoint.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Endpoint {
    /// A finite solution of the target system.
    Finite {
        /// The point of the chart.
        z: Vec8,
        /// `σ_min/σ_max` of the Jacobian (a lower bound within a factor 8
        /// when above `1e-6`, see [`rcond_bound`]).
        rcond: f64,
        /// The path reached `s = 1` (a stalled path ends near a singular point).
        reached: bool,
    },
    /// On the spurious surface `x = 0` (the pose is at infinity).
    AtInfinity,
    /// Tracking failed.
    Failed,
}

/// A target system `F(z)` at `s = 1`: value and Jacobian.
pub(crate) trait Target {
    /// `F` and `F_z` at `z`.
    fn eval(&self, z: &Vec8) -> (Vec8, Mat8);
}

impl Target for QuadSystem {
    fn eval(&self, z: &Vec8) -> (Vec8, Mat8) {
        QuadSystem::eval(self, z)
    }
}

/// `σ_min/σ_max` of a complex 8×8 matrix.
pub(crate) fn rcond(j: &Mat8) -> f64 {
    let sv = j.singular_values();
    let mx = sv.max();
    if mx > 0.0 {
        sv.min() / mx
    } else {
        0.0
    }
}

/// `|x·x| / |x|²`: zero on the cone where the pose is at infinity.
fn n_ratio(z: &Vec8) -> f64 {
    let nn: C = (0..4).map(|i| z[i] * z[i]).sum();
    let n2: f64 = (0..4).map(|i| z[i].norm_sqr()).sum();
    nn.norm() / n2.max(f64::MIN_POSITIVE)
}

fn x_ratio(z: &Vec8) -> f64 {
    let x = (0..4).map(|i| z[i].norm_sqr()).sum::<f64>().sqrt();
    x / z.norm().max(f64::MIN_POSITIVE)
}

/// `σ_min/σ_max` of `j`, or a lower bound within a factor 8 of it when
/// that bound exceeds `1e-6` (far above every singularity threshold used
/// here): `1/(|J|_F |J⁻¹|_F)` from one LU factorisation, since
/// `κ₂ ≤ |J|_F |J⁻¹|_F ≤ 8 κ₂` for 8×8 matrices. The singular values are
/// computed only for nearly singular Jacobians.
pub(crate) fn rcond_bound(j: &Mat8) -> f64 {
    if let Some(lu) = Lu8::factor(j) {
        let inv2: f64 = (0..NV)
            .map(|c| {
                let mut e = Vec8::zeros();
                e[c] = C::new(1.0, 0.0);
                lu.solve(&e).norm_squared()
            })
            .sum();
        let est = 1.0 / (j.norm() * inv2.sqrt());
        if est.is_finite() && est > 1e-6 {
            return est;
        }
    }
    rcond(j)
}

/// Newton on the target system; returns the point, its residual and convergence.
pub(crate) fn polish<T: Target>(sys: &T, z: &Vec8, iters: usize) -> (Vec8, f64, bool) {
    let mut z = *z;
    let mut conv = false;
    for _ in 0..iters {
        let (f, j) = sys.eval(&z);
        let Some(dz) = solve8(&j, &f) else { break };
        if !dz.norm().is_finite() {
            break;
        }
        z -= dz;
        if dz.norm() <= 1e-14 * (1.0 + z.norm()) {
            conv = true;
            break;
        }
    }
    let res = sys.eval(&z).0.norm();
    (z, res, conv || res <= 1e-13 * (1.0 + z.norm_squared()))
}

/// Classifies a tracked path at the target system `sys`.
pub(crate) fn classify<T: Target>(sys: &T, end: &PathEnd) -> Endpoint {
    let stalled = end.status != PathStatus::Reached;
    if end.status == PathStatus::Diverged || x_ratio(&end.z) < 1e-6 || n_ratio(&end.z) < 1e-8 {
        return Endpoint::AtInfinity;
    }
    if stalled && end.s > 0.9 && (x_ratio(&end.z) < 1e-2 || n_ratio(&end.z) < 1e-3) {
        // Converging to the spurious surface x = 0 (in all our runs |x|
        // decays like (1 − s)^(1/2), stalled paths show |x|/|z| ~ 1e-4) or
        // to the cone x·x = 0, where R = NR(x)/N and t blow up.
        return Endpoint::AtInfinity;
    }
    let (z, res, _) = polish(sys, &end.z, 8);
    let zn = 1.0 + z.norm_squared();
    if x_ratio(&z) < 1e-6 || n_ratio(&z) < 1e-8 {
        return Endpoint::AtInfinity;
    }
    if res.is_finite() && res <= 1e-9 * zn && (z - end.z).norm() <= 1e-3 * (1.0 + z.norm()) {
        let rc = rcond_bound(&sys.eval(&z).1);
        return Endpoint::Finite {
            z,
            rcond: rc,
            reached: !stalled,
        };
    }
    if !stalled || end.s > 1.0 - 1e-5 {
        // Reached s ≈ 1 but Newton does not settle: singular endpoint.
        let r0 = sys.eval(&end.z).0.norm();
        if r0 <= 1e-5 * (1.0 + end.z.norm_squared()) {
            return Endpoint::Finite {
                z: end.z,
                rcond: rcond(&sys.eval(&end.z).1),
                reached: false,
            };
        }
    }
    Endpoint::Failed
}

/// Least-squares solve of the 9×8 system `a·d = r`, singular values below
/// `rel·σ_max` dropped.
fn lsq(a: &SMatrix<C, 9, NV>, r: &SMatrix<C, 9, 1>, rel: f64) -> Option<Vec8> {
    let svd = a.svd(true, true);
    let eps = rel * svd.singular_values.max();
    svd.solve(r, eps).ok()
}

/// [`lsq`] for a square system (padded with a zero row).
fn lsq8(a: &Mat8, r: &Vec8, rel: f64) -> Option<Vec8> {
    let mut a9 = SMatrix::<C, 9, NV>::zeros();
    let mut r9 = SMatrix::<C, 9, 1>::zeros();
    a9.fixed_view_mut::<8, 8>(0, 0).copy_from(a);
    r9.fixed_view_mut::<8, 1>(0, 0).copy_from(r);
    lsq(&a9, &r9, rel)
}

/// Gauss–Newton projection of `z` onto `F = 0` (truncated pseudo-inverse).
fn project(sys: &QuadSystem, z: &Vec8) -> Option<Vec8> {
    let mut w = *z;
    let scale = 1.0 + z.norm();
    for _ in 0..40 {
        let (f, j) = sys.eval(&w);
        if f.norm() <= 1e-14 * scale * scale {
            return Some(w);
        }
        let dw = lsq8(&j, &f, 1e-7)?;
        w -= dw;
        if !(w.norm().is_finite()) || (w - z).norm() > 1e-2 * scale {
            return None;
        }
    }
    (sys.eval(&w).0.norm() <= 1e-12 * scale * scale).then_some(w)
}

/// Local nature of a singular finite endpoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Local {
    /// An isolated (multiple) root.
    Isolated,
    /// A curve of solutions passes through it.
    PositiveDimensional,
    /// It could not be put on `F = 0` accurately.
    Unresolved,
}

/// Whether a curve of solutions of `sys` passes through the endpoint `z`.
pub(crate) fn local_dimension(sys: &QuadSystem, z: &Vec8) -> Local {
    let Some(z) = project(sys, z) else {
        return Local::Unresolved;
    };
    let j = sys.eval(&z).1;
    let svd = j.svd(false, true);
    let Some(vt) = svd.v_t else {
        return Local::Unresolved;
    };
    let (imin, _) =
        svd.singular_values
            .iter()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |a, (i, &v)| if v < a.1 { (i, v) } else { a },
            );
    let v = Vec8::from_fn(|k, _| vt[(imin, k)].conj());
    let scale = 1.0 + z.norm();
    for &eps in &[1e-3, 1e-4] {
        let eps = eps * scale;
        let mut w = z + v * C::from(eps);
        for _ in 0..40 {
            let (f, jf) = sys.eval(&w);
            let mut a = SMatrix::<C, 9, NV>::zeros();
            let mut r = SMatrix::<C, 9, 1>::zeros();
            a.fixed_view_mut::<8, 8>(0, 0).copy_from(&jf);
            r.fixed_view_mut::<8, 1>(0, 0).copy_from(&f);
            for k in 0..NV {
                a[(8, k)] = v[k].conj();
            }
            r[8] = v.dotc(&(w - z)) - C::from(eps);
            let Some(dw) = lsq(&a, &r, 1e-9) else { break };
            w -= dw;
            if dw.norm() <= 1e-14 * scale {
                break;
            }
        }
        let (f, _) = sys.eval(&w);
        let on_curve = f.norm() <= 1e-12 * scale * scale
            && (v.dotc(&(w - z)) - C::from(eps)).norm() <= 1e-8 * eps
            && (w - z).norm() <= 10.0 * eps;
        if !on_curve {
            return Local::Isolated;
        }
    }
    Local::PositiveDimensional
}
