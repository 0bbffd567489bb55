//! Model 1: the standard 6-6 Stewart platform (paper §5, Fig. 6, eq. 16–17).

use nalgebra::Vector3;

use super::{
    check_joint_load, check_joints, check_param, check_struts_distinct, on_circle, resolve_axes,
    JointAxes, JointAxis, Joints,
};
use crate::error::{Error, Result};
use crate::pose::Pose;

/// The paper's parameters of model 1 (Table 1). Angles in degrees.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StewartParams {
    /// Radius of the base joint circle.
    pub r1: f64,
    /// Radius of the platform joint circle.
    pub r2: f64,
    /// φ: angle between the two closest base joints, degrees, in [0°, 120°]
    /// (0°: the pair shares one joint, a 3-6 layout).
    pub phi_deg: f64,
    /// θ: angle between the two closest platform joints, degrees, in
    /// [0°, 120°] (0° or 120°: platform joints shared in pairs, a 6-3 layout).
    pub theta_deg: f64,
    /// Minimum strut length.
    pub lmin: f64,
    /// Maximum strut length.
    pub lmax: f64,
    /// ψ: half-angle of the spherical joints' cone, degrees.
    pub psi_deg: f64,
    /// Height of the tool point above the centre of the platform joints.
    pub l_tool: f64,
}

impl StewartParams {
    /// Base joints (base frame) and platform joints (platform frame) of the
    /// model-1 layout (see [`StewartDesign`]); no validation.
    pub fn joints(&self) -> (Joints, Joints) {
        let mut base = [Vector3::zeros(); 6];
        let mut platform = [Vector3::zeros(); 6];
        for k in 0..3 {
            let c = 120.0 * k as f64;
            base[2 * k] = on_circle(self.r1, c - self.phi_deg / 2.0, 0.0);
            base[2 * k + 1] = on_circle(self.r1, c + self.phi_deg / 2.0, 0.0);
            platform[2 * k] = on_circle(self.r2, c - 60.0 + self.theta_deg / 2.0, -self.l_tool);
            platform[2 * k + 1] = on_circle(self.r2, c + 60.0 - self.theta_deg / 2.0, -self.l_tool);
        }
        (base, platform)
    }

    /// The design of the paper's Table 1.
    pub fn table1() -> Self {
        Self {
            r1: 50.0,
            r2: 25.0,
            phi_deg: 30.0,
            theta_deg: 30.0,
            lmin: 50.0,
            lmax: 90.0,
            psi_deg: 45.0,
            l_tool: 10.0,
        }
    }
}

/// A 6-6 Stewart platform with variable-length struts.
///
/// # Joint layout of the parametric constructor ([`StewartDesign::from_params`])
///
/// Joints come in three pairs on each platform. Base pair k (k = 0, 1, 2) is
/// centred at azimuth 120°·k, its joints at ±φ/2 about that centre. Platform
/// pairs are turned by 60° against the base pairs (centred at 60°, 180°,
/// 300°), their joints at ±θ/2 about the centre. Strut i joins base joint i to
/// platform joint i, and the two struts of a base pair go to the nearest
/// joints of the two neighbouring platform pairs (the usual zig-zag, Fig. 6):
///
/// | strut i | base joint azimuth | platform joint azimuth |
/// |---|---|---|
/// | 1 | −φ/2 | −60° + θ/2 |
/// | 2 | +φ/2 | 60° − θ/2 |
/// | 3 | 120° − φ/2 | 60° + θ/2 |
/// | 4 | 120° + φ/2 | 180° − θ/2 |
/// | 5 | 240° − φ/2 | 180° + θ/2 |
/// | 6 | 240° + φ/2 | 300° − θ/2 |
///
/// Base joints lie on the circle r1 in the plane z = 0; platform joints on the
/// circle r2 in the plane z = −l_tool of the platform frame, whose origin is
/// the tool point (paper §5). For Table 1 (φ = θ = 30°) this is base joints
/// at −15°, 15°, 105°, 135°, 225°, 255° and platform joints at −45°, 45°, 75°,
/// 165°, 195°, 285°.
#[derive(Debug, Clone, PartialEq)]
pub struct StewartDesign {
    /// Base joints `B_i` in the base frame.
    pub base: Joints,
    /// Platform joints `a_i` in the platform frame (origin at the tool point).
    pub platform: Joints,
    /// Minimum strut length.
    pub lmin: f64,
    /// Maximum strut length.
    pub lmax: f64,
    /// Joint cone half-angle ψ, radians (`None`: no joint limit).
    pub psi_rad: Option<f64>,
    /// The joint-axis setting the design was built with.
    pub joint_axis: JointAxis,
    /// Resolved joint axes.
    pub axes: JointAxes,
    /// The paper's parameters, when the design was built from them.
    pub params: Option<StewartParams>,
}

impl StewartDesign {
    /// The base plane: the height of the lowest base joint (0 for the
    /// paper's layouts, whose base joints lie in z = 0). A platform joint
    /// below it would have passed through the base.
    pub fn base_plane_z(&self) -> f64 {
        self.base.iter().map(|b| b.z).fold(f64::INFINITY, f64::min)
    }

    /// Builds the design from the paper's parameters (see the layout table above).
    pub fn from_params(p: &StewartParams, joint_axis: JointAxis) -> Result<Self> {
        // The closed ends of φ and θ are shared-joint layouts: φ = 0 pairs
        // the base joints (3-6), θ = 0 and θ = 120° pair the platform joints
        // (6-3), φ = 120° pairs base joints of neighbouring pairs.
        for (name, v) in [
            ("r1", p.r1),
            ("r2", p.r2),
            ("phi_deg", p.phi_deg),
            ("theta_deg", p.theta_deg),
            ("psi_deg", p.psi_deg),
            ("l_tool", p.l_tool),
        ] {
            check_param(name, v)?;
        }
        // φ = 0° with θ = 120° (or φ = 120° with θ = 0°) puts both struts of
        // a pair on the same two joints: one strut twice.
        if (p.phi_deg == 0.0 && p.theta_deg == 120.0) || (p.phi_deg == 120.0 && p.theta_deg == 0.0)
        {
            return Err(Error::invalid(
                "theta_deg",
                p.theta_deg,
                format!(
                    "θ ≠ {}° when φ = {}°: both struts of a pair would join the same two joints",
                    p.theta_deg, p.phi_deg
                ),
            ));
        }
        let (base, platform) = p.joints();
        let mut d = Self::from_joints(base, platform, p.lmin, p.lmax, Some(p.psi_deg), joint_axis)?;
        d.params = Some(*p);
        Ok(d)
    }

    /// Builds a design from explicit joints: six base joints (base frame) and
    /// six platform joints (platform frame, origin at the tool point), not
    /// necessarily planar. `psi_deg = None` means no joint-cone limit.
    pub fn from_joints(
        base: Joints,
        platform: Joints,
        lmin: f64,
        lmax: f64,
        psi_deg: Option<f64>,
        joint_axis: JointAxis,
    ) -> Result<Self> {
        check_joints("base_joints", &base)?;
        check_joints("platform_joints", &platform)?;
        check_joint_load("base_joints", &base)?;
        check_joint_load("platform_joints", &platform)?;
        check_struts_distinct(("base_joints", &base), ("platform_joints", &platform))?;
        check_param("lmin", lmin)?;
        check_param("lmax", lmax)?;
        if lmin > lmax {
            return Err(Error::invalid(
                "lmin",
                lmin,
                format!("lmin ≤ lmax = {lmax}"),
            ));
        }
        if let Some(psi) = psi_deg {
            check_param("psi_deg", psi)?;
        }
        let mut d = Self {
            base,
            platform,
            lmin,
            lmax,
            psi_rad: psi_deg.map(f64::to_radians),
            joint_axis: joint_axis.clone(),
            axes: JointAxes {
                base: [Vector3::z(); 6],
                platform: [Vector3::z(); 6],
            },
            params: None,
        };
        let home = d.home_pose_checked()?;
        let world = d.platform.map(|a| home.apply(&a));
        d.axes = resolve_axes(&joint_axis, &d.base, &world, &home)?;
        Ok(d)
    }

    /// The paper's Table 1 design with home-strut joint axes.
    pub fn table1() -> Self {
        Self::from_params(&StewartParams::table1(), JointAxis::HomeStrut).expect("Table 1 is valid")
    }

    /// The home pose: platform level, tool on the z axis, at the height where
    /// the struts are at mid-stroke `(lmin + lmax)/2` (for a design without
    /// the paper's symmetry: the mean of the six per-strut heights).
    pub(crate) fn home_pose(&self) -> Pose {
        self.home_pose_checked().expect("validated at construction")
    }

    fn home_pose_checked(&self) -> Result<Pose> {
        let mid = 0.5 * (self.lmin + self.lmax);
        let mut z = 0.0;
        for i in 0..6 {
            let h = (self.platform[i].xy() - self.base[i].xy()).norm();
            if h > mid {
                return Err(Error::Infeasible(format!(
                    "the mid-stroke length (lmin+lmax)/2 = {mid} is shorter than the horizontal offset {h:.6} of strut {} at the level home pose",
                    i + 1
                )));
            }
            z += self.base[i].z - self.platform[i].z + (mid * mid - h * h).sqrt();
        }
        Ok(Pose {
            t: Vector3::new(0.0, 0.0, z / 6.0),
            r: nalgebra::Matrix3::identity(),
        })
    }

    /// Conservative bounding box of every tool-point position the struts can
    /// reach in any orientation: `|t − B_i| ≤ lmax + |a_i|` for every i.
    pub(crate) fn reach_bound(&self) -> (f64, f64, f64) {
        let rho = (0..6)
            .map(|i| self.base[i].xy().norm() + self.lmax + self.platform[i].norm())
            .fold(f64::INFINITY, f64::min);
        let zmin = (0..6)
            .map(|i| self.base[i].z - self.lmax - self.platform[i].norm())
            .fold(f64::NEG_INFINITY, f64::max);
        let zmax = (0..6)
            .map(|i| self.base[i].z + self.lmax + self.platform[i].norm())
            .fold(f64::INFINITY, f64::min);
        (rho, zmin, zmax)
    }
}
