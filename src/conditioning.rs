//! Conditioning of the kinematics at a pose: the condition number of the
//! 6×6 matrix of the strut lines in unit Plücker coordinates.
//!
//! Items: [`plucker_condition`], [`Moments`], [`architecture_singularity`].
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

/// The relative tolerance of [`architecture_singularity`]: a matrix of
/// strut lines whose smallest singular value is below this fraction of its
/// largest counts as rank-deficient.
pub const ARCHITECTURE_SINGULAR_RATIO: f64 = 1e-9;

/// The probe poses of [`architecture_singularity`], offsets from the home
/// pose: the translation in units of the platform's size, then roll, pitch
/// and yaw in degrees. Unrelated small numbers, so that no symmetry of a
/// design's layout puts every probe on its singularity locus.
const PROBES: [([f64; 3], [f64; 3]); 3] = [
    ([0.11, -0.07, 0.05], [4.3, -3.1, 7.7]),
    ([-0.09, 0.13, -0.04], [-6.1, 5.3, -2.9]),
    ([0.05, 0.08, 0.09], [2.7, 6.9, -5.3]),
];

/// Whether the design is *architecturally singular*: its six strut lines
/// are linearly dependent at every pose, so the forward kinematics is
/// singular everywhere (every assembly mode is degenerate and the
/// workspace has no point of finite condition number). Merlet, "Parallel
/// Robots", 2nd ed., 2006, §6.4 (architecture singularity); the planar
/// 6-6 platforms affinely equivalent to their base are the classic case
/// (Röschel and Mick, 1998; Karger, 2003), but the test is general: the
/// matrix of strut lines of [`plucker_condition`] (moments about the tool
/// point in units of the platform's size) is computed at three generic
/// poses near home ([`PROBES`]; for model 2 with the sliders where the
/// inverse kinematics puts them), and the design is architecturally
/// singular when its smallest singular value is below
/// [`ARCHITECTURE_SINGULAR_RATIO`] times its largest at each of them.
/// A design that is singular only at some poses is regular at generic
/// ones and passes. Returns the largest of the probes' ratios σmin/σmax
/// when the design is architecturally singular, `None` otherwise (or when
/// no probe pose can be assembled, which proves nothing).
pub fn architecture_singularity(design: &crate::geometry::Design) -> Option<f64> {
    let platform = design.platform_joints();
    let centre = platform.iter().sum::<Vector3<f64>>() / 6.0;
    let size = platform
        .iter()
        .map(|p| (p - centre).norm())
        .fold(0.0, f64::max)
        .max(1e-12);
    let home = design.home_pose();
    let mut worst: Option<f64> = None;
    for (dt, rpy) in PROBES {
        let pose = Pose {
            t: home.t + Vector3::from(dt) * size,
            r: home.r
                * crate::pose::rot_rpy(
                    rpy[0].to_radians(),
                    rpy[1].to_radians(),
                    rpy[2].to_radians(),
                ),
        };
        let ik = crate::ik::ik(design, &pose);
        let assembled = match design {
            crate::geometry::Design::Stewart(_) => true,
            crate::geometry::Design::Guideway(_) => ik.struts.iter().all(|s| s.s.is_some()),
        };
        if !assembled {
            continue;
        }
        let base = ik.struts.map(|s| s.base_joint);
        let c = plucker_condition(
            &base,
            platform,
            &pose,
            Moments::PlatformOrigin { scale: size },
        );
        let ratio = if c.is_finite() { 1.0 / c } else { 0.0 };
        if ratio >= ARCHITECTURE_SINGULAR_RATIO {
            return None;
        }
        worst = Some(worst.map_or(ratio, |w: f64| w.max(ratio)));
    }
    worst
}

/// Refuses an architecturally singular design (see
/// [`architecture_singularity`]) with an [`crate::Error::Infeasible`]
/// that says what it means: the single-design commands that need a regular
/// mechanism (the workspace, every assembly mode) stop with exit status 2,
/// and a study's design or candidate becomes a row with `status: error`.
pub fn check_architecture(design: &crate::geometry::Design) -> crate::error::Result<()> {
    match architecture_singularity(design) {
        None => Ok(()),
        Some(ratio) => Err(crate::Error::Infeasible(format!(
            "architecturally singular: the six strut lines are linearly dependent at every pose \
             (smallest/largest singular value {} at three generic poses near home, \
             allowed: at least {ARCHITECTURE_SINGULAR_RATIO:e}), so the platform can move at any \
             strut lengths and its forward kinematics is singular everywhere; a platform that is \
             an affine image of the base with corresponding joints (in the paper's parameters: \
             phi_deg + theta_deg = 120, with any radii) is such a design: change the joint layout",
            crate::numbers::number_up(ratio, 2)
        ))),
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

    /// |det M| / Π‖row_i‖ of the strut-line matrix at `pose` (Hadamard's
    /// ratio, in [0, 1]; 0 exactly when the lines are dependent), by LU:
    /// an independent measure of the rank that [`architecture_singularity`]
    /// reads from the singular values.
    fn hadamard_ratio(design: &crate::geometry::Design, pose: &Pose) -> f64 {
        let r = crate::ik::ik(design, pose);
        let mut m = Matrix6::zeros();
        let mut norms = 1.0;
        for (i, s) in r.struts.iter().enumerate() {
            let a = s.platform_joint;
            let u = (a - s.base_joint).normalize();
            let mo = (a - pose.t).cross(&u) / 25.0;
            for k in 0..3 {
                m[(i, k)] = u[k];
                m[(i, k + 3)] = mo[k];
            }
            norms *= m.row(i).norm();
        }
        m.determinant().abs() / norms
    }

    /// Poses other than the probes: the home pose moved by a few units and
    /// turned by a few degrees.
    fn other_poses(design: &crate::geometry::Design) -> Vec<Pose> {
        let home = design.home_pose();
        (0..8)
            .map(|k| {
                let t = k as f64;
                Pose {
                    t: home.t
                        + Vector3::new(
                            3.0 * (1.7 * t).sin(),
                            -2.0 * t.cos(),
                            1.5 * (0.3 * t).sin(),
                        ),
                    r: rot_rpy(
                        0.06 * (t + 0.5).sin(),
                        -0.05 * (2.1 * t).cos(),
                        0.08 * (0.7 * t).sin(),
                    ),
                }
            })
            .collect()
    }

    fn params(phi_deg: f64, theta_deg: f64, r2: f64) -> crate::geometry::Design {
        let p = crate::geometry::StewartParams {
            phi_deg,
            theta_deg,
            r2,
            ..crate::geometry::StewartParams::table1()
        };
        crate::geometry::Design::Stewart(
            crate::geometry::StewartDesign::from_params(&p, crate::geometry::JointAxis::HomeStrut)
                .unwrap(),
        )
    }

    #[test]
    fn architecture_singularity_is_found_where_the_lines_are_dependent_everywhere() {
        use crate::geometry::{Design, GuidewayDesign, JointAxis, StewartDesign};
        // The platform the base scaled by ½ with the same angles (an affine
        // image with corresponding joints), and the same in the paper's
        // parameters: φ + θ = 120° puts platform joint i at base joint i's
        // azimuth (−φ/2 = −60° + θ/2), for any radii.
        let t1 = StewartDesign::table1();
        let scaled = Design::Stewart(
            StewartDesign::from_joints(
                t1.base,
                t1.base.map(|b| Vector3::new(b.x / 2.0, b.y / 2.0, -10.0)),
                50.0,
                90.0,
                Some(45.0),
                JointAxis::HomeStrut,
            )
            .unwrap(),
        );
        let singular = [
            scaled,
            params(60.0, 60.0, 25.0),
            params(60.0, 60.0, 40.0),
            params(30.0, 90.0, 25.0),
            params(100.0, 20.0, 45.0),
        ];
        for d in &singular {
            let ratio = architecture_singularity(d);
            assert!(ratio.is_some_and(|r| r < 1e-12), "{ratio:?}");
            for pose in other_poses(d) {
                let h = hadamard_ratio(d, &pose);
                assert!(h < 1e-12, "{h}");
            }
            assert!(check_architecture(d)
                .unwrap_err()
                .to_string()
                .contains("architecturally singular"));
        }
        // Table 1 (φ = θ = 30°), φ = θ = 45°, φ + θ near 120°, the
        // shared-joint layouts 3-6, 6-3 and 3-3, and Table 2: regular.
        let regular = [
            Design::Stewart(t1.clone()),
            params(30.0, 60.0, 25.0),
            params(59.0, 60.0, 25.0),
            params(45.0, 45.0, 25.0),
            params(0.0, 30.0, 25.0),
            params(30.0, 0.0, 25.0),
            params(0.0, 0.0, 25.0),
            Design::Guideway(GuidewayDesign::table2()),
        ];
        for d in &regular {
            assert_eq!(architecture_singularity(d), None, "{d:?}");
            check_architecture(d).unwrap();
            for pose in other_poses(d) {
                let h = hadamard_ratio(d, &pose);
                assert!(h > 1e-7, "{h}");
            }
        }
    }
}
