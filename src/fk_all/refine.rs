//! Realness test and Newton refinement in pose coordinates.
//!
//! Items: [`real_study`], [`refine_pose`], [`max_length_error`].
//!
//! * **Realness.** A chart point `z` is a complex multiple of its real
//!   Study parameters. Dividing by `n = √(x·x)` (bilinear) gives a
//!   representative with `x·x = 1` that is real up to sign when the
//!   solution is real. The solution counts as real when
//!   `max |Im| ≤ tol · max(1, max |z|)` (default `tol = 1e-8`).
//! * **Refinement.** Real Newton on the F1 residuals
//!   `r_i = |t + R p_i − b_i|² − q_i²` with unknowns `δt` and a rotation
//!   increment `ω` (`R ← exp([ω]×) R`): `∂r_i/∂t = 2 d_iᵀ`,
//!   `∂r_i/∂ω = 2 (R p_i × d_i)ᵀ`, `d_i = t + R p_i − b_i`.

use nalgebra::{Matrix6, Rotation3, Vector3, Vector6};

use super::complex::Vec8;
use super::formulation::study_to_pose;
use crate::pose::Pose;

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
    // Re-orthonormalise the rotation first.
    let mut r = Rotation3::from_matrix(&pose.r).into_inner();
    let s2 = scale * scale;
    for _ in 0..12 {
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
        if res.amax() <= 1e-15 * s2 {
            break;
        }
        let dx = j.lu().solve(&res)?;
        if !dx.iter().all(|v| v.is_finite()) {
            return None;
        }
        t -= Vector3::new(dx[0], dx[1], dx[2]);
        let w = -Vector3::new(dx[3], dx[4], dx[5]);
        r = Rotation3::new(w).into_inner() * r;
        if dx.amax() <= 1e-15 * scale.max(1.0) {
            break;
        }
    }
    Some(Pose { t, r })
}

/// Distance between poses used for deduplication: `|Δt| + scale·|ΔR|_F`.
pub(crate) fn pose_distance(a: &Pose, b: &Pose, scale: f64) -> f64 {
    (a.t - b.t).norm() + scale * (a.r - b.r).norm()
}
