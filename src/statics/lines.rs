//! The actuator lines of both models at a pose: the line matrix `J`, its
//! one factorisation, and the guideway cosines of model 2.
//!
//! Items: [`PoseLines`], [`SINGULAR_CONDITION`].
//!
//! Row `i` of `J` is the line of strut `i` in Plücker coordinates about the
//! tool point, in SI units: `J_i = [u_i, r_i × u_i]` with `u_i` the unit
//! vector from the base joint to the platform joint and `r_i = R p_i` the
//! platform joint seen from the tool point, in metres (Merlet, *Parallel
//! Robots*, 2nd ed., 2006, ch. 5 "Velocity and accuracy analysis"). It maps
//! the tool twist `(v, ω)` (m/s, rad/s, base frame) to the rates of the
//! distances between the joints, `l̇_i = J_i·(v, ω)`, and by virtual work the
//! tension forces `τ` of the struts to the wrench they balance,
//! `Jᵀ τ = w_ext`.
//!
//! The actuator coordinate is the strut length for model 1 and the slider
//! position `σ_i` along its guideway (length units) for model 2. The
//! strut length is fixed there, so `0 = u_i·(Ȧ_i − σ̇_i ĝ_i)` and
//! `σ̇_i = J_i·(v, ω) / c_i` with `c_i = u_i·ĝ_i`, `ĝ_i` the unit direction
//! of the guideway from `B_p` to `B_k`: the actuator Jacobian is
//! `J_act = diag(1/c) J` (`c_i = 1` for model 1). Every figure is computed
//! from `J`, `c` and `G = J⁻¹`; `J_act⁻¹ = G diag(c)` and
//! `J_act⁻ᵀ = diag(c) Gᵀ` need no second factorisation.

use nalgebra::{Matrix3, Matrix6, Vector6};

use super::LengthUnit;
use crate::fk::lu::Inverse;
use crate::geometry::Design;
use crate::ik::ik;
use crate::pose::Pose;

/// The largest condition number `κ₁ = ‖J‖₁ ‖J⁻¹‖₁` of the SI line matrix
/// (moments in metres) for which a pose counts as regular. Beyond it a
/// relative rounding error of 1e-16 in `J` could change the figures that
/// need `J⁻¹` by more than 1e-4, and they are not computed.
pub const SINGULAR_CONDITION: f64 = 1e12;

/// The strut lines of a design at one pose, factorised once, from which
/// every statics figure of [`crate::statics`] is computed.
///
/// Build it with [`PoseLines::at`]; it is `Copy` and allocation-free.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseLines {
    /// Rows `[u_i, r_i × u_i]`, `r_i = R p_i` in metres.
    jacobian: Matrix6<f64>,
    /// `J⁻¹` (`None`: singular, see [`SINGULAR_CONDITION`]).
    inverse: Option<Matrix6<f64>>,
    /// `c_i = u_i·ĝ_i` for model 2, 1 for model 1.
    drive_cosine: [f64; 6],
    /// Distance between the joints of each strut, metres.
    length_m: [f64; 6],
    /// The platform's rotation `R`.
    rotation: Matrix3<f64>,
    /// Metres in one length unit of the design.
    metres: f64,
}

impl PoseLines {
    /// The lines of `design` at `pose` (its position in the design's length
    /// unit `unit`), from the inverse kinematics of [`crate::ik::ik`].
    ///
    /// `None` when the struts cannot be assembled at the pose: a model-2
    /// guideway equation without a real root, a strut of zero length, or a
    /// value that is not finite. Whether the actuators are within their
    /// ranges is not checked (the caller decides which poses count).
    pub fn at(design: &Design, pose: &Pose, unit: LengthUnit) -> Option<Self> {
        let mut lines = Self::unfactored(design, pose, unit)?;
        // One factorisation per pose (Gauss–Jordan with partial pivoting),
        // then the condition number from the two 1-norms.
        lines.inverse = Inverse::factor(&lines.jacobian, 0.0)
            .map(|inv| inv.matrix())
            .filter(|g| norm1(&lines.jacobian) * norm1(g) <= SINGULAR_CONDITION);
        Some(lines)
    }

    /// [`PoseLines::at`] without the factorisation (`J⁻¹` left out, as for
    /// a singular pose): the lines for [`super::lanes`], which inverts
    /// eight poses at once.
    pub(crate) fn unfactored(design: &Design, pose: &Pose, unit: LengthUnit) -> Option<Self> {
        let metres = unit.metres();
        let kin = ik(design, pose);
        let platform = design.platform_joints();
        let mut jacobian = Matrix6::zeros();
        let mut drive_cosine = [1.0; 6];
        let mut length_m = [0.0; 6];
        for i in 0..6 {
            let strut = &kin.struts[i];
            let assembled = match design {
                Design::Stewart(_) => true,
                Design::Guideway(_) => strut.s.is_some(),
            };
            if !(assembled && strut.length.is_finite() && strut.length > 0.0) {
                return None;
            }
            let u = strut.direction;
            let moment = (pose.r * platform[i] * metres).cross(&u);
            for k in 0..3 {
                jacobian[(i, k)] = u[k];
                jacobian[(i, k + 3)] = moment[k];
            }
            length_m[i] = strut.length * metres;
            if let Design::Guideway(g) = design {
                let along = g.bk[i] - g.bp[i];
                drive_cosine[i] = u.dot(&along) / along.norm();
            }
        }
        if !(jacobian.iter().all(|v| v.is_finite()) && drive_cosine.iter().all(|c| c.is_finite())) {
            return None;
        }
        Some(Self {
            jacobian,
            inverse: None,
            drive_cosine,
            length_m,
            rotation: pose.r,
            metres,
        })
    }

    /// Whether `J` is invertible (`κ₁ ≤` [`SINGULAR_CONDITION`]).
    pub fn is_regular(&self) -> bool {
        self.inverse.is_some()
    }

    /// The line matrix `J` (rows `[u_i, r_i × u_i]`, moments in metres).
    pub fn jacobian_si(&self) -> &Matrix6<f64> {
        &self.jacobian
    }

    /// `J⁻¹`, when the pose is regular: it maps the rates of the joint
    /// distances (m/s) to the tool twist (m/s, rad/s).
    pub fn inverse_si(&self) -> Option<&Matrix6<f64>> {
        self.inverse.as_ref()
    }

    /// `c_i = u_i·ĝ_i`, the cosine between strut `i` and its guideway
    /// (model 2); 1 for every strut of model 1.
    pub fn drive_cosines(&self) -> &[f64; 6] {
        &self.drive_cosine
    }

    /// Distance between the joints of each strut, metres.
    pub fn strut_lengths_m(&self) -> &[f64; 6] {
        &self.length_m
    }

    /// Strut forces `τ = J⁻ᵀ w`, N, tension positive, that hold the
    /// platform against the wrench `w = (f, m)` (N, N·m, base frame, at the
    /// tool point); `None` at a singular pose.
    pub fn strut_forces_n(&self, wrench: &Vector6<f64>) -> Option<[f64; 6]> {
        let g = self.inverse.as_ref()?;
        Some(std::array::from_fn(|i| g.column(i).dot(wrench)))
    }

    /// Actuator forces `J_act⁻ᵀ w = c_i τ_i`, N: the strut forces for model
    /// 1; for model 2 the guideway component of the force each strut puts
    /// on its slider, positive towards `B_k` (see the module docs of
    /// [`crate::statics`]); `None` at a singular pose.
    pub fn actuator_forces_n(&self, wrench: &Vector6<f64>) -> Option<[f64; 6]> {
        let tau = self.strut_forces_n(wrench)?;
        Some(std::array::from_fn(|i| self.drive_cosine[i] * tau[i]))
    }

    /// The platform's rotation at the pose.
    pub(crate) fn rotation(&self) -> &Matrix3<f64> {
        &self.rotation
    }

    /// Metres in one length unit of the design.
    pub(crate) fn metres(&self) -> f64 {
        self.metres
    }
}

/// `‖a‖₁`, the largest column sum of magnitudes.
fn norm1(a: &Matrix6<f64>) -> f64 {
    a.column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{JointAxis, StewartDesign};
    use crate::statics::test_support::{actuator_jacobian_fd, cases, near_home, UNIT};
    use nalgebra::Vector3;

    /// `J_act = diag(1/c) J` against central differences of the tool's own
    /// inverse kinematics (strut lengths; slider positions `s·|B_k − B_p|`).
    #[test]
    fn actuator_jacobian_is_the_derivative_of_the_inverse_kinematics() {
        let mut rng = crate::rng::SplitMix64::new(11);
        for (name, design) in cases() {
            for _ in 0..4 {
                let pose = near_home(&design, &mut rng);
                let lines = PoseLines::at(&design, &pose, UNIT).expect("assembled");
                let fd = actuator_jacobian_fd(&design, &pose);
                for i in 0..6 {
                    let c = lines.drive_cosines()[i];
                    for k in 0..6 {
                        let mine = lines.jacobian_si()[(i, k)] / c;
                        let want = fd[(i, k)];
                        assert!(
                            (mine - want).abs() <= 1e-7 * (1.0 + want.abs()),
                            "{name} ({i}, {k}): {mine} vs {want}"
                        );
                    }
                }
                let g = lines.inverse_si().expect("regular near home");
                assert!((g * lines.jacobian_si() - Matrix6::identity()).amax() < 1e-10);
            }
        }
    }

    /// Six vertical struts: every line is parallel to z, rank 3.
    #[test]
    fn parallel_struts_are_singular_and_an_unreachable_pose_has_no_lines() {
        let base: [Vector3<f64>; 6] =
            std::array::from_fn(|i| crate::geometry::on_circle(50.0, 60.0 * i as f64 + 7.0, 0.0));
        let platform = base.map(|b| Vector3::new(b.x, b.y, -10.0));
        let d = StewartDesign::from_joints(base, platform, 50.0, 90.0, None, JointAxis::Vertical)
            .expect("valid");
        let design = Design::Stewart(d);
        let lines = PoseLines::at(&design, &design.home_pose(), UNIT).expect("assembled");
        assert!(!lines.is_regular());
        assert_eq!(lines.strut_forces_n(&Vector6::repeat(1.0)), None);
        let g = Design::Guideway(crate::geometry::GuidewayDesign::table2());
        let mut far = g.home_pose();
        far.t.z += 500.0;
        assert_eq!(PoseLines::at(&g, &far, UNIT), None);
    }
}
