//! Realness test, Newton refinement in pose coordinates, and the search for
//! the partner of a near-double root.
//!
//! Items: [`real_study`], [`orthonormalize`], [`refine_pose`],
//! [`refine_singular`], [`scaled_rcond`], [`fold_partner`],
//! [`max_length_error`].
//!
//! * **Realness.** A chart point `z` is a complex multiple of its real
//!   Study parameters. Dividing by `n = √(x·x)` (bilinear) gives a
//!   representative with `x·x = 1` that is real up to sign when the
//!   solution is real. The solution counts as real when
//!   `max |Im| ≤ tol · max(1, max |z|)` (default `tol = 1e-8`; a singular
//!   endpoint is only accurate to about the square root of the working
//!   precision, so it is tested with [`SINGULAR_REAL_TOL`] and then has
//!   to meet the lengths as a real pose).
//! * **Orthonormalisation.** The rotation of a pose is replaced by the
//!   nearest rotation matrix (polar decomposition by SVD,
//!   `R = U diag(1, 1, det(U Vᵀ)) Vᵀ`, Higham, "Functions of Matrices",
//!   2008, §8.1), which is exact for every angle, half-turns included.
//! * **Refinement.** Real Newton on the F1 residuals
//!   `r_i = |t + R p_i − b_i|² − q_i²` with unknowns `δt` and a rotation
//!   increment `ω` (`R ← exp([ω]×) R`): `∂r_i/∂t = 2 d_iᵀ`,
//!   `∂r_i/∂ω = 2 (R p_i × d_i)ᵀ`, `d_i = t + R p_i − b_i`. At a (nearly)
//!   singular Jacobian, [`refine_singular`] takes Gauss–Newton steps with a
//!   truncated pseudo-inverse instead (linear convergence to a double root,
//!   whose residual is then quadratic in the remaining error).
//! * **Fold partner.** Near a simple fold (two real roots `ε` apart) the
//!   residual along the Jacobian's near-null direction `v` is
//!   `uᵀ r(x + s v) ≈ σ s + ½ uᵀ H(v, v) s²` (`σ, u, v` the smallest
//!   singular triple, `H` the second derivative, by a central difference
//!   of the Jacobian), so the other root is near `s* = −2σ / uᵀH(v, v)`;
//!   Newton from `x + s* v` converges to it ([`fold_partner`]).

use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};

use super::complex::Vec8;
use super::formulation::study_to_pose;
use crate::pose::Pose;

/// Realness tolerance of a singular endpoint (see the module docs).
pub(crate) const SINGULAR_REAL_TOL: f64 = 1e-5;

/// Real Study parameters of a chart point, or `None` when it is not real
/// within `tol` (or has `x·x = 0`).
pub(crate) fn real_study(z: &Vec8, tol: f64) -> Option<[f64; 8]> {
    let nn = (0..4).map(|i| z[i] * z[i]).sum::<nalgebra::Complex<f64>>();
    let scale = z.norm();
    if nn.norm().is_nan() || nn.norm() <= 1e-12 * scale * scale {
        return None;
    }
    let n = nn.sqrt();
    let w = z / n;
    let mx = w.iter().map(|c| c.norm()).fold(0.0, f64::max);
    let im = w.iter().map(|c| c.im.abs()).fold(0.0, f64::max);
    (im <= tol * mx.max(1.0)).then(|| std::array::from_fn(|i| w[i].re))
}

/// Pose of real Study parameters.
pub(crate) fn pose_of(z: &[f64; 8]) -> Pose {
    let (t, r) = study_to_pose(z);
    Pose { t, r }
}

/// `max_i | |t + R p_i − b_i| − q_i |`.
pub fn max_length_error(
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
    lengths: &[f64; 6],
    pose: &Pose,
) -> f64 {
    (0..6)
        .map(|i| ((pose.apply(&platform[i]) - base[i]).norm() - lengths[i]).abs())
        .fold(0.0, f64::max)
}

/// The rotation nearest to `m` in the Frobenius norm (see the module docs);
/// `m` itself when the SVD does not converge.
pub(crate) fn orthonormalize(m: &Matrix3<f64>) -> Matrix3<f64> {
    let svd = m.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return *m;
    };
    let d = (u * v_t).determinant().signum();
    u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * v_t
}

/// The residuals `r_i` and their Jacobian (columns `δt`, then `ω`).
fn residuals(
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
    lengths: &[f64; 6],
    t: &Vector3<f64>,
    r: &Matrix3<f64>,
) -> (Vector6<f64>, Matrix6<f64>) {
    let mut res = Vector6::zeros();
    let mut j = Matrix6::zeros();
    for i in 0..6 {
        let rp = r * platform[i];
        let d = t + rp - base[i];
        res[i] = d.norm_squared() - lengths[i] * lengths[i];
        let g = rp.cross(&d);
        for k in 0..3 {
            j[(i, k)] = 2.0 * d[k];
            j[(i, k + 3)] = 2.0 * g[k];
        }
    }
    (res, j)
}

/// `(t, R) ⊕ δ`: `t − δ_t`, `exp(−[δ_ω]×) R` (a Newton update `δ`).
fn step(t: &Vector3<f64>, r: &Matrix3<f64>, dx: &Vector6<f64>) -> (Vector3<f64>, Matrix3<f64>) {
    let w = -Vector3::new(dx[3], dx[4], dx[5]);
    (
        t - Vector3::new(dx[0], dx[1], dx[2]),
        Rotation3::new(w).into_inner() * r,
    )
}

/// Newton refinement in pose coordinates (see the module docs). Returns the
/// refined pose, or `None` if the iteration diverges or the Jacobian is singular.
pub(crate) fn refine_pose(
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
    lengths: &[f64; 6],
    pose: &Pose,
    scale: f64,
) -> Option<Pose> {
    let mut t = pose.t;
    let mut r = orthonormalize(&pose.r);
    let s2 = scale * scale;
    for _ in 0..12 {
        let (res, j) = residuals(base, platform, lengths, &t, &r);
        if res.amax() <= 1e-15 * s2 {
            break;
        }
        let dx = j.lu().solve(&res)?;
        if !dx.iter().all(|v| v.is_finite()) {
            return None;
        }
        (t, r) = step(&t, &r, &dx);
        if dx.amax() <= 1e-15 * scale.max(1.0) {
            break;
        }
    }
    Some(Pose { t, r })
}

/// Gauss–Newton with a truncated pseudo-inverse (singular values below
/// `1e-12 σ_max` dropped), for roots with a (nearly) singular Jacobian.
/// Returns the last pose; the caller checks its length error.
pub(crate) fn refine_singular(
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
    lengths: &[f64; 6],
    pose: &Pose,
    scale: f64,
) -> Pose {
    let mut t = pose.t;
    let mut r = orthonormalize(&pose.r);
    let s2 = scale * scale;
    let mut best = (f64::INFINITY, t, r);
    for _ in 0..60 {
        let (res, j) = residuals(base, platform, lengths, &t, &r);
        let size = res.amax();
        if !size.is_finite() || size > 1e3 * best.0 {
            break;
        }
        if size < best.0 {
            best = (size, t, r);
        }
        if size <= 1e-15 * s2 {
            break;
        }
        let svd = j.svd(true, true);
        let eps = 1e-12 * svd.singular_values.max();
        let Ok(dx) = svd.solve(&res, eps) else { break };
        if !dx.iter().all(|v| v.is_finite()) {
            break;
        }
        (t, r) = step(&t, &r, &dx);
        if dx.amax() <= 1e-15 * scale.max(1.0) {
            break;
        }
    }
    let (_, t, r) = best;
    Pose { t, r }
}

/// The Jacobian of the residuals with the rotation columns divided by
/// `scale` (so that both halves carry the same unit).
fn scaled_jacobian(
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
    lengths: &[f64; 6],
    pose: &Pose,
    scale: f64,
) -> (Vector6<f64>, Matrix6<f64>) {
    let (res, mut j) = residuals(base, platform, lengths, &pose.t, &pose.r);
    for i in 0..6 {
        for k in 3..6 {
            j[(i, k)] /= scale;
        }
    }
    (res, j)
}

/// `σ_min/σ_max` of the residual Jacobian at `pose`, rotation columns
/// divided by `scale`: near zero at a double root.
pub(crate) fn scaled_rcond(
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
    pose: &Pose,
    scale: f64,
) -> f64 {
    let (_, j) = scaled_jacobian(base, platform, &[0.0; 6], pose, scale);
    let sv = j.singular_values();
    let mx = sv.max();
    if mx > 0.0 && mx.is_finite() {
        sv.min() / mx
    } else {
        0.0
    }
}

/// The size of the Newton correction at `pose` (scaled coordinates,
/// least squares through the SVD): how far `pose` is from the root of its
/// linearisation, the accuracy to which it is known.
pub(crate) fn newton_correction(
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
    lengths: &[f64; 6],
    pose: &Pose,
    scale: f64,
) -> f64 {
    let (res, j) = scaled_jacobian(base, platform, lengths, pose, scale);
    let svd = j.svd(true, true);
    let eps = 1e-14 * svd.singular_values.max();
    svd.solve(&res, eps)
        .map(|dx| dx.norm())
        .unwrap_or(f64::INFINITY)
}

/// The other root of a near-fold pair at the root `pose` (see the module
/// docs), refined by Newton; `None` when the model gives no finite step or
/// Newton does not converge. The caller checks that the result is new.
pub(crate) fn fold_partner(
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
    lengths: &[f64; 6],
    pose: &Pose,
    scale: f64,
) -> Option<Pose> {
    let (_, j) = scaled_jacobian(base, platform, lengths, pose, scale);
    let svd = j.svd(true, true);
    let (u, v_t) = (svd.u?, svd.v_t?);
    let k = svd.singular_values.imin();
    let sigma = svd.singular_values[k];
    let uk = u.column(k).into_owned();
    let vk: Vector6<f64> = v_t.row(k).transpose();
    // A move `s·v` in scaled coordinates: δt = s v_t, ω = s v_ω / scale.
    let moved = |s: f64| {
        let dx = -Vector6::new(
            s * vk[0],
            s * vk[1],
            s * vk[2],
            s * vk[3] / scale,
            s * vk[4] / scale,
            s * vk[5] / scale,
        );
        let (t, r) = step(&pose.t, &pose.r, &dx);
        Pose { t, r }
    };
    let h = 1e-4 * scale;
    let jp = scaled_jacobian(base, platform, lengths, &moved(h), scale).1;
    let jm = scaled_jacobian(base, platform, lengths, &moved(-h), scale).1;
    let curvature = uk.dot(&((jp - jm) * vk)) / (2.0 * h);
    let s = -2.0 * sigma / curvature;
    if !s.is_finite() || s.abs() > 0.1 * scale {
        return None;
    }
    refine_pose(base, platform, lengths, &moved(s), scale)
}

/// Distance between poses used for deduplication: `|Δt| + scale·|ΔR|_F`.
pub(crate) fn pose_distance(a: &Pose, b: &Pose, scale: f64) -> f64 {
    (a.t - b.t).norm() + scale * (a.r - b.r).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::rot_rpy;

    /// Half-turns about every axis (where an iteration started from the
    /// identity stalls) come back unchanged; a perturbed rotation comes back
    /// orthonormal with determinant 1.
    #[test]
    fn orthonormalize_keeps_half_turns() {
        let pi = std::f64::consts::PI;
        for (r, p, y) in [
            (0.0, 0.0, pi),
            (pi, 0.0, 0.0),
            (0.0, pi, 0.0),
            (0.3, -0.2, pi),
        ] {
            let m = rot_rpy(r, p, y);
            assert!((orthonormalize(&m) - m).norm() < 1e-14, "{r} {p} {y}");
        }
        let m = rot_rpy(0.1, 0.2, pi) + Matrix3::from_element(1e-6);
        let o = orthonormalize(&m);
        assert!((o.transpose() * o - Matrix3::identity()).norm() < 1e-14);
        assert!((o.determinant() - 1.0).abs() < 1e-14);
        assert!((o - m).norm() < 1e-5);
    }
}
