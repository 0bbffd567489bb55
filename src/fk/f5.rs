//! Formulation F5 (paper §2.D): unknowns `X₅ = (t_x, t_y, t_z, v_x, v_y, v_z)`,
//! position and rotation vector `v` (axis · angle), `R = exp([v]×)`.
//!
//! Residuals are those of F1: `r_i = |t + R p_i − b_i|² − q_i²`. Valid for
//! any geometry.
//!
//! Jacobian: a change `δv` of the rotation vector rotates the platform by
//! `J_l(v) δv` about base-frame axes, where `J_l` is the left Jacobian of
//! SO(3), `J_l(v) = I + (1 − cos θ)/θ² [v]× + (θ − sin θ)/θ³ [v]×²`,
//! `θ = |v|`. Hence `∂r_i/∂v = 2 J_l(v)ᵀ (w_i × d_i)` with `w_i = R p_i`,
//! `d_i = t + w_i − b_i`, and `∂r_i/∂t = 2 d_iᵀ` as in F1.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::f1::F1;
use super::system::System;
use crate::pose::rotvec_from_rot;

/// F5 for one set of (scaled) squared lengths.
pub(crate) struct F5<'a> {
    /// Base joints (base frame, scaled).
    pub base: &'a [Vector3<f64>; 6],
    /// Platform joints (platform frame, scaled).
    pub platform: &'a [Vector3<f64>; 6],
    /// Squared strut lengths (scaled).
    pub q2: &'a [f64; 6],
}

/// Skew-symmetric matrix `[v]×` with `[v]× u = v × u`.
#[inline]
fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Coefficients `(sin θ/θ, (1 − cos θ)/θ², (θ − sin θ)/θ³)` with series
/// expansions for small `θ`.
#[inline]
fn coefficients(theta2: f64) -> (f64, f64, f64) {
    if theta2 < 1e-6 {
        // Taylor series, truncation error below 1e-19 for θ² < 1e-6.
        let s = 1.0 - theta2 / 6.0 * (1.0 - theta2 / 20.0);
        let c = 0.5 - theta2 / 24.0 * (1.0 - theta2 / 30.0);
        let k = 1.0 / 6.0 - theta2 / 120.0 * (1.0 - theta2 / 42.0);
        (s, c, k)
    } else {
        let theta = theta2.sqrt();
        let (st, ct) = theta.sin_cos();
        (
            st / theta,
            (1.0 - ct) / theta2,
            (theta - st) / (theta2 * theta),
        )
    }
}

/// Rotation matrix of a rotation vector (Rodrigues) and the left Jacobian `J_l`.
#[inline]
pub(crate) fn exp_and_jacobian(v: &Vector3<f64>) -> (Matrix3<f64>, Matrix3<f64>) {
    let (s, c, k) = coefficients(v.norm_squared());
    let w = skew(v);
    let w2 = w * w;
    let id = Matrix3::identity();
    (id + w * s + w2 * c, id + w * c + w2 * k)
}

/// Rotation matrix of a rotation vector (Rodrigues' formula).
#[inline]
pub(crate) fn exp(v: &Vector3<f64>) -> Matrix3<f64> {
    let (s, c, _) = coefficients(v.norm_squared());
    let w = skew(v);
    Matrix3::identity() + w * s + w * w * c
}

/// Unknowns `X₅` of a (scaled) pose.
pub(crate) fn unknowns(t: &Vector3<f64>, r: &Matrix3<f64>) -> SVector<f64, 6> {
    let v = rotvec_from_rot(r);
    SVector::<f64, 6>::new(t.x, t.y, t.z, v.x, v.y, v.z)
}

/// The (scaled) pose of unknowns `X₅`.
pub(crate) fn pose(x: &SVector<f64, 6>) -> (Vector3<f64>, Matrix3<f64>) {
    (
        Vector3::new(x[0], x[1], x[2]),
        exp(&Vector3::new(x[3], x[4], x[5])),
    )
}

impl F5<'_> {
    /// The same joints and lengths as F1, whose residuals F5 shares.
    #[inline(always)]
    fn legs(&self) -> F1<'_> {
        F1 {
            base: self.base,
            platform: self.platform,
            q2: self.q2,
        }
    }
}

impl System<6> for F5<'_> {
    #[inline]
    fn residual(&self, x: &SVector<f64, 6>) -> SVector<f64, 6> {
        let (t, r) = pose(x);
        self.legs().residuals_at(&t, &r)
    }

    #[inline]
    fn residual_jacobian(&self, x: &SVector<f64, 6>) -> (SVector<f64, 6>, SMatrix<f64, 6, 6>) {
        let t = Vector3::new(x[0], x[1], x[2]);
        let (r, jl) = exp_and_jacobian(&Vector3::new(x[3], x[4], x[5]));
        let jlt = jl.transpose();
        // `∂r_i/∂v = 2 J_l(v)ᵀ (w_i × d_i)`.
        self.legs().residuals_jacobian_at(&t, &r, |m| jlt * m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk::test_support::*;
    use crate::pose::rot_from_rotvec;
    use proptest::prelude::*;

    #[test]
    fn rodrigues_matches_nalgebra_including_small_angles() {
        for v in [
            Vector3::new(0.3, -0.2, 0.9),
            Vector3::new(1e-4, 2e-4, -1e-4),
            Vector3::new(1e-9, 0.0, 0.0),
            Vector3::zeros(),
        ] {
            assert!((exp(&v) - rot_from_rotvec(&v)).amax() < 1e-15);
        }
    }

    proptest! {
        #[test]
        fn residual_vanishes_and_jacobian_matches(design in any_design(true, true), pose in any_pose(), dx in small_offset::<6>(0.05)) {
            let sys = F5 { base: &design.base, platform: &design.platform, q2: &squared_lengths(&design, &pose) };
            check_at_solution(&sys, &unknowns(&pose.t, &pose.r), &dx)?;
        }

        #[test]
        fn jacobian_matches_near_zero_rotation(design in any_design(false, false), d in small_offset::<6>(1e-3)) {
            let pose = crate::pose::Pose { t: Vector3::new(0.0, 0.0, 1.2), r: Matrix3::identity() };
            let q2 = squared_lengths(&design, &pose);
            let sys = F5 { base: &design.base, platform: &design.platform, q2: &q2 };
            let x = unknowns(&pose.t, &pose.r) + d;
            check_jacobian(&sys, &x)?;
        }
    }
}
