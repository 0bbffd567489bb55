//! Formulation F1 (paper eq. 5): unknowns `X₁ = (t_x, t_y, t_z, α, β, γ)`,
//! position and roll–pitch–yaw angles with `R = Rz(γ)·Ry(β)·Rx(α)`.
//!
//! Residuals `r_i = |t + R p_i − b_i|² − q_i²`, `i = 0..5`, so that
//! `F₁ = Σ r_i²`. Valid for any geometry (planar or not).
//!
//! Jacobian: with `w_i = R p_i` and `d_i = t + w_i − b_i`,
//! `∂r_i/∂t = 2 d_iᵀ`. Rotating about the fixed axes, a change of angle
//! `θ_k` turns the platform about the base-frame axis `u_k`:
//! `u_α = Rz Ry e_x` (first column of `R`), `u_β = Rz e_y = (−sin γ, cos γ, 0)`,
//! `u_γ = e_z`; then `∂(R p_i)/∂θ_k = u_k × w_i` and
//! `∂r_i/∂θ_k = 2 d_i·(u_k × w_i) = 2 u_k·(w_i × d_i)`.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::system::System;
use crate::pose::{rot_rpy, rpy_from_rot};

/// F1 for one set of (scaled) squared lengths.
pub(crate) struct F1<'a> {
    /// Base joints (base frame, scaled).
    pub base: &'a [Vector3<f64>; 6],
    /// Platform joints (platform frame, scaled).
    pub platform: &'a [Vector3<f64>; 6],
    /// Squared strut lengths (scaled).
    pub q2: &'a [f64; 6],
}

/// Unknowns `X₁` of a (scaled) pose.
pub(crate) fn unknowns(t: &Vector3<f64>, r: &Matrix3<f64>) -> SVector<f64, 6> {
    let a = rpy_from_rot(r);
    SVector::<f64, 6>::new(t.x, t.y, t.z, a.roll_rad, a.pitch_rad, a.yaw_rad)
}

/// The (scaled) pose of unknowns `X₁`.
pub(crate) fn pose(x: &SVector<f64, 6>) -> (Vector3<f64>, Matrix3<f64>) {
    (Vector3::new(x[0], x[1], x[2]), rot_rpy(x[3], x[4], x[5]))
}

/// The residuals of eq. 5 at a position and rotation, shared by F1 and F5
/// (which differ only in how the unknowns give the rotation).
impl F1<'_> {
    /// `|t + R·p_i − b_i|² − q_i²`.
    #[inline]
    pub(crate) fn residuals_at(&self, t: &Vector3<f64>, r: &Matrix3<f64>) -> SVector<f64, 6> {
        SVector::<f64, 6>::from_fn(|i, _| {
            (t + r * self.platform[i] - self.base[i]).norm_squared() - self.q2[i]
        })
    }

    /// The residuals and their Jacobian: with `w_i = R p_i` and
    /// `d_i = t + w_i − b_i`, `∂r_i/∂t = 2 d_iᵀ`, and the derivatives by the
    /// three rotation unknowns are `2 rotation(w_i × d_i)`.
    #[inline]
    pub(crate) fn residuals_jacobian_at(
        &self,
        t: &Vector3<f64>,
        r: &Matrix3<f64>,
        rotation: impl Fn(Vector3<f64>) -> Vector3<f64>,
    ) -> (SVector<f64, 6>, SMatrix<f64, 6, 6>) {
        let mut res = SVector::<f64, 6>::zeros();
        let mut jac = SMatrix::<f64, 6, 6>::zeros();
        for i in 0..6 {
            let w = r * self.platform[i];
            let d = t + w - self.base[i];
            res[i] = d.norm_squared() - self.q2[i];
            let g = rotation(w.cross(&d));
            jac[(i, 0)] = 2.0 * d.x;
            jac[(i, 1)] = 2.0 * d.y;
            jac[(i, 2)] = 2.0 * d.z;
            jac[(i, 3)] = 2.0 * g.x;
            jac[(i, 4)] = 2.0 * g.y;
            jac[(i, 5)] = 2.0 * g.z;
        }
        (res, jac)
    }
}

impl System<6> for F1<'_> {
    #[inline]
    fn residual(&self, x: &SVector<f64, 6>) -> SVector<f64, 6> {
        let (t, r) = pose(x);
        self.residuals_at(&t, &r)
    }

    #[inline]
    fn residual_jacobian(&self, x: &SVector<f64, 6>) -> (SVector<f64, 6>, SMatrix<f64, 6, 6>) {
        let (t, r) = pose(x);
        let (sg, cg) = x[5].sin_cos();
        let u_a = r.column(0).into_owned();
        let u_b = Vector3::new(-sg, cg, 0.0);
        // `∂r_i/∂θ_k = 2 u_k·(w_i × d_i)`, with `u_γ = e_z`.
        self.residuals_jacobian_at(&t, &r, |m| Vector3::new(u_a.dot(&m), u_b.dot(&m), m.z))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk::test_support::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn residual_vanishes_and_jacobian_matches(design in any_design(true, true), pose in any_pose(), dx in small_offset::<6>(0.05)) {
            let sys = F1 { base: &design.base, platform: &design.platform, q2: &squared_lengths(&design, &pose) };
            check_at_solution(&sys, &unknowns(&pose.t, &pose.r), &dx)?;
        }
    }
}
