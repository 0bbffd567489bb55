//! Conditioning of the kinematics at a pose: the condition number of the
//! 6×6 matrix of the strut lines in unit Plücker coordinates.
//!
//! Items: [`plucker_condition`], [`Moments`].
//!
//! Row `i` of the matrix is the line of strut `i`, `[u_i, m_i]`: `u_i` the
//! unit vector from the base joint `b_i` to the platform joint
//! `a_i = t + R p_i`, and `m_i` its moment. The matrix is the Jacobian of
//! the strut lengths with respect to the platform twist (velocity and
//! angular velocity), so it is singular exactly where two assembly modes of
//! the forward kinematics merge (Merlet, "Parallel Robots", 2nd ed., 2006,
//! §6). Its condition number depends on the point the moments are taken
//! about and on the length unit of the moments ([`Moments`]).

use nalgebra::{Matrix6, Vector3};

use crate::pose::Pose;

/// Reference point and length unit of the moment half `m_i` of the strut
/// lines in [`plucker_condition`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Moments {
    /// `m_i = a_i × u_i`: about the base frame origin, in the design's
    /// length unit.
    BaseOrigin,
    /// `m_i = (R p_i) × u_i / scale`: about the platform frame origin (the
    /// tool point), divided by a characteristic length `scale > 0` so both
    /// halves of a row are dimensionless.
    PlatformOrigin {
        /// The length the moments are divided by.
        scale: f64,
    },
}

/// Condition number `σmax / σmin ≥ 1` of the 6×6 matrix whose rows are the
/// unit Plücker line coordinates `[u_i, m_i]` of the six struts at `pose`
/// (see the module docs), with moments as `moments` says.
///
/// `∞` at a singularity: when the matrix is singular, a strut has zero
/// length or a value is not finite. Callers that want a measure in
/// `[0, 1]` with `0` at a singularity take the reciprocal.
pub fn plucker_condition(
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
    pose: &Pose,
    moments: Moments,
) -> f64 {
    let mut m = Matrix6::zeros();
    for i in 0..6 {
        let rp = pose.r * platform[i];
        let a = pose.t + rp;
        let d = a - base[i];
        let n = d.norm();
        if n.is_nan() || n <= 0.0 {
            return f64::INFINITY;
        }
        let u = d / n;
        let mo = match moments {
            Moments::BaseOrigin => a.cross(&u),
            Moments::PlatformOrigin { scale } => rp.cross(&u) / scale,
        };
        for k in 0..3 {
            m[(i, k)] = u[k];
            m[(i, k + 3)] = mo[k];
        }
    }
    let sv = m.singular_values();
    let (mx, mn) = (sv.max(), sv.min());
    if mn > 0.0 && mx.is_finite() {
        mx / mn
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::rot_rpy;

    /// The joints of the paper's Table 1 design.
    fn table1() -> ([Vector3<f64>; 6], [Vector3<f64>; 6]) {
        let d = crate::geometry::StewartDesign::table1();
        (d.base, d.platform)
    }

    #[test]
    fn finite_at_a_regular_pose_and_infinite_at_singular_ones() {
        let (base, platform) = table1();
        let pose = Pose {
            t: Vector3::new(1.0, -2.0, 70.0),
            r: rot_rpy(0.05, -0.03, 0.1),
        };
        for m in [Moments::BaseOrigin, Moments::PlatformOrigin { scale: 50.0 }] {
            let c = plucker_condition(&base, &platform, &pose, m);
            assert!(c.is_finite() && c >= 1.0, "{m:?}: {c}");
        }
        // Platform in the base plane, level, centred: every line lies in
        // the plane z = 0, so the matrix has rank 3.
        let flat = platform.map(|p| Vector3::new(p.x, p.y, 0.0));
        let level = Pose {
            t: Vector3::zeros(),
            r: nalgebra::Matrix3::identity(),
        };
        let c = plucker_condition(&base, &flat, &level, Moments::BaseOrigin);
        assert!(c > 1e12, "{c}");
        // A strut of zero length.
        let mut touching = platform;
        touching[0] = base[0];
        assert_eq!(
            plucker_condition(&base, &touching, &level, Moments::BaseOrigin),
            f64::INFINITY
        );
    }

    /// About the tool point with moments in units of `s`, the number is
    /// invariant under a translation of the whole machine (base and pose).
    #[test]
    fn platform_moments_do_not_depend_on_the_base_origin() {
        let (base, platform) = table1();
        let pose = Pose {
            t: Vector3::new(3.0, 1.0, 72.0),
            r: rot_rpy(0.1, 0.2, -0.1),
        };
        let shift = Vector3::new(10.0, -20.0, 5.0);
        let moved = Pose {
            t: pose.t + shift,
            r: pose.r,
        };
        let m = Moments::PlatformOrigin { scale: 50.0 };
        let a = plucker_condition(&base, &platform, &pose, m);
        let b = plucker_condition(&base.map(|b| b + shift), &platform, &moved, m);
        assert!((a - b).abs() <= 1e-9 * a, "{a} {b}");
    }
}
