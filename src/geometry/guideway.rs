//! Model 2: fixed-length struts whose base joints slide on guideways
//! (paper §5, Fig. 7, eq. 18).

use nalgebra::Vector3;

use super::{
    all_collinear, check_finite, check_joint_load, check_joints, check_param, on_circle,
    resolve_axes, same_joint, JointAxes, JointAxis, Joints,
};
use crate::error::{Error, Result};
use crate::pose::Pose;

/// The paper's parameters of model 2 (Table 2). Angles in degrees.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GuidewayParams {
    /// Distance between the two parallel guideways of a pair.
    pub d: f64,
    /// Radius of the circle holding the guideways' lower (outer) ends, `B_p`.
    pub r11: f64,
    /// Radius of the circle holding the guideways' upper (inner) ends, `B_k`.
    pub r12: f64,
    /// Height of the `B_k` ends above the `B_p` ends.
    pub h: f64,
    /// Radius of the platform joint circle.
    pub r2: f64,
    /// Length of every strut.
    pub l: f64,
    /// θ: angle between the two closest platform joints, degrees, in (0°, 120°).
    pub theta_deg: f64,
    /// ψ: half-angle of the spherical joints' cone, degrees.
    pub psi_deg: f64,
    /// Height of the tool point above the centre of the platform joints.
    pub l_tool: f64,
    /// Azimuth from a guideway pair's centre to the centre of the platform
    /// pair that its +side strut reaches, degrees. 60° (the default) is the
    /// zig-zag of model 1.
    #[serde(default = "default_offset")]
    pub platform_offset_deg: f64,
}

fn default_offset() -> f64 {
    60.0
}

impl GuidewayParams {
    /// The design of the paper's Table 2.
    pub fn table2() -> Self {
        Self {
            d: 10.0,
            r11: 75.0,
            r12: 10.0,
            h: 45.0,
            r2: 10.0,
            l: 70.0,
            theta_deg: 30.0,
            psi_deg: 45.0,
            l_tool: 10.0,
            platform_offset_deg: 60.0,
        }
    }
}

/// Which of the two roots of the guideway quadratic the mechanism uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RootRule {
    /// The smaller guideway parameter s (in the parametric layout: the slider
    /// position nearer the lower, outer end `B_p`). The default.
    #[default]
    LowS,
    /// The larger guideway parameter s.
    HighS,
}

impl RootRule {
    /// Picks the root from `(s_low, s_high)`.
    #[inline]
    pub(crate) fn pick(self, lo: f64, hi: f64) -> f64 {
        match self {
            RootRule::LowS => lo,
            RootRule::HighS => hi,
        }
    }

    /// The name used in files.
    pub fn name(self) -> &'static str {
        match self {
            RootRule::LowS => "low-s",
            RootRule::HighS => "high-s",
        }
    }
}

/// A hexapod with six struts of fixed length `l` whose base joints slide on
/// straight guideways `B_i = B_p,i + s_i·(B_k,i − B_p,i)`, `s_i ∈ [0, 1]` (eq. 18).
///
/// # Layout of the parametric constructor ([`GuidewayDesign::from_params`])
///
/// Three pairs of parallel guideways. Pair k (k = 0, 1, 2) lies along the
/// radial direction at azimuth 120°·k; its two guideways are offset by ∓d/2
/// sideways (guideway 2k on the −azimuth side, 2k+1 on the +azimuth side).
/// Each guideway runs from its lower, outer end `B_p` on the circle of radius
/// r11 in the plane z = 0 to its upper, inner end `B_k` on the circle r12 in
/// the plane z = h ("radii of circles where guide ways ends are placed with
/// height difference h"); "on the circle" is taken literally, so the radial
/// coordinate of an end is √(r² − d²/4). Platform joints: pairs on the
/// circle r2 at z = −l_tool of the platform frame, θ apart, connected as in
/// model 1: strut 2k+1 reaches the platform joint at azimuth
/// 120°·k + offset − θ/2 and strut 2k the one at 120°·k − offset + θ/2,
/// with `offset = platform_offset_deg` (60°: the zig-zag of model 1).
#[derive(Debug, Clone, PartialEq)]
pub struct GuidewayDesign {
    /// Guideway start points `B_p,i` (s = 0), base frame.
    pub bp: Joints,
    /// Guideway end points `B_k,i` (s = 1), base frame.
    pub bk: Joints,
    /// Platform joints `a_i` in the platform frame (origin at the tool point).
    pub platform: Joints,
    /// Strut length.
    pub l: f64,
    /// Joint cone half-angle ψ, radians (`None`: no joint limit).
    pub psi_rad: Option<f64>,
    /// Root rule for the guideway quadratic.
    pub root: RootRule,
    /// The joint-axis setting the design was built with.
    pub joint_axis: JointAxis,
    /// Resolved joint axes (base axes are those of the sliders at the home pose).
    pub axes: JointAxes,
    /// The paper's parameters, when the design was built from them.
    pub params: Option<GuidewayParams>,
}

impl GuidewayDesign {
    /// Builds the design from the paper's parameters (layout above).
    pub fn from_params(p: &GuidewayParams, root: RootRule, joint_axis: JointAxis) -> Result<Self> {
        // θ = 0° or 120°: platform joints shared in pairs (a 6-3 layout).
        for (name, v) in [
            ("d", p.d),
            ("r11", p.r11),
            ("r12", p.r12),
            ("r2", p.r2),
            ("l", p.l),
            ("theta_deg", p.theta_deg),
            ("psi_deg", p.psi_deg),
            ("platform_offset_deg", p.platform_offset_deg),
            ("h", p.h),
            ("l_tool", p.l_tool),
        ] {
            check_param(name, v)?;
        }
        let half = p.d / 2.0;
        for (name, r) in [("r11", p.r11), ("r12", p.r12)] {
            if r <= half {
                return Err(Error::invalid(name, r, format!("> d/2 = {half}")));
            }
        }
        let mut bp = [Vector3::zeros(); 6];
        let mut bk = [Vector3::zeros(); 6];
        let mut platform = [Vector3::zeros(); 6];
        for k in 0..3 {
            let c = (120.0 * k as f64).to_radians();
            let radial = Vector3::new(c.cos(), c.sin(), 0.0);
            let side = Vector3::new(-c.sin(), c.cos(), 0.0);
            let (ro, ri) = (
                (p.r11 * p.r11 - half * half).sqrt(),
                (p.r12 * p.r12 - half * half).sqrt(),
            );
            for (j, sgn) in [(2 * k, -1.0), (2 * k + 1, 1.0)] {
                bp[j] = radial * ro + side * (sgn * half);
                bk[j] = radial * ri + side * (sgn * half) + Vector3::new(0.0, 0.0, p.h);
            }
            let cd = 120.0 * k as f64;
            platform[2 * k] = on_circle(
                p.r2,
                cd - p.platform_offset_deg + p.theta_deg / 2.0,
                -p.l_tool,
            );
            platform[2 * k + 1] = on_circle(
                p.r2,
                cd + p.platform_offset_deg - p.theta_deg / 2.0,
                -p.l_tool,
            );
        }
        let mut g = Self::from_joints(bp, bk, platform, p.l, Some(p.psi_deg), root, joint_axis)?;
        g.params = Some(*p);
        Ok(g)
    }

    /// Builds a design from explicit guideway end points `B_p,i` (s = 0) and
    /// `B_k,i` (s = 1) and platform joints (platform frame).
    pub fn from_joints(
        bp: Joints,
        bk: Joints,
        platform: Joints,
        l: f64,
        psi_deg: Option<f64>,
        root: RootRule,
        joint_axis: JointAxis,
    ) -> Result<Self> {
        // Guideways may start or end at one point (and be parallel, or
        // start on one line); only the platform joints must span a plane.
        check_finite("guideway_start", &bp)?;
        check_finite("guideway_end", &bk)?;
        check_joints("platform_joints", &platform)?;
        check_joint_load("platform_joints", &platform)?;
        let ends: Vec<Vector3<f64>> = bp.iter().chain(bk.iter()).copied().collect();
        if all_collinear(&ends) {
            return Err(Error::invalid(
                "guideway_end",
                "all six guideways on one line",
                "guideways not all on one line (the sliders would stay on it and the platform could turn about it)",
            ));
        }
        check_param("l", l)?;
        if let Some(psi) = psi_deg {
            check_param("psi_deg", psi)?;
        }
        for i in 0..6 {
            if (bk[i] - bp[i]).norm() < 1e-9 {
                return Err(Error::invalid(
                    format!("guideway_end[{i}]"),
                    format!(
                        "{:?} (same as guideway_start[{i}])",
                        [bk[i].x, bk[i].y, bk[i].z]
                    ),
                    "a guideway of non-zero length",
                ));
            }
            for j in 0..i {
                if same_joint(&bp[i], &bp[j])
                    && same_joint(&bk[i], &bk[j])
                    && same_joint(&platform[i], &platform[j])
                {
                    return Err(Error::invalid(
                        format!("platform_joints[{i}]"),
                        format!(
                            "{:?}: strut {} would join the same guideway and platform joint as strut {}",
                            [platform[i].x, platform[i].y, platform[i].z],
                            i + 1,
                            j + 1
                        ),
                        "struts that differ in their guideway or their platform joint",
                    ));
                }
            }
        }
        let mut g = Self {
            bp,
            bk,
            platform,
            l,
            psi_rad: psi_deg.map(f64::to_radians),
            root,
            joint_axis: joint_axis.clone(),
            axes: JointAxes {
                base: [Vector3::z(); 6],
                platform: [Vector3::z(); 6],
            },
            params: None,
        };
        let home = g.home_pose_checked()?;
        let world = g.platform.map(|a| home.apply(&a));
        let sliders = g.slider_positions(&[0.5; 6]);
        g.axes = resolve_axes(&joint_axis, &sliders, &world, &home)?;
        Ok(g)
    }

    /// The paper's Table 2 design (layout above) with home-strut joint axes
    /// and the low-s root rule.
    pub fn table2() -> Self {
        Self::from_params(
            &GuidewayParams::table2(),
            RootRule::LowS,
            JointAxis::HomeStrut,
        )
        .expect("Table 2 is valid")
    }

    /// Slider (base joint) positions for guideway parameters `s`.
    pub(crate) fn slider_positions(&self, s: &[f64; 6]) -> Joints {
        std::array::from_fn(|i| self.bp[i] + s[i] * (self.bk[i] - self.bp[i]))
    }

    /// The home pose: level, tool on the z axis, every slider at s = 0.5 and
    /// the platform above the sliders (for an asymmetric design, the mean of
    /// the six per-strut heights).
    pub(crate) fn home_pose(&self) -> Pose {
        self.home_pose_checked().expect("validated at construction")
    }

    fn home_pose_checked(&self) -> Result<Pose> {
        let b = self.slider_positions(&[0.5; 6]);
        let mut z = 0.0;
        for i in 0..6 {
            let h = (self.platform[i].xy() - b[i].xy()).norm();
            if h > self.l {
                return Err(Error::Infeasible(format!(
                    "the strut length l = {} is shorter than the horizontal offset {h:.6} of strut {} at the level home pose (s = 0.5)",
                    self.l,
                    i + 1
                )));
            }
            z += b[i].z - self.platform[i].z + (self.l * self.l - h * h).sqrt();
        }
        Ok(Pose {
            t: Vector3::new(0.0, 0.0, z / 6.0),
            r: nalgebra::Matrix3::identity(),
        })
    }

    /// Conservative bound on the tool point: within `l + |a_i|` of guideway i.
    pub(crate) fn reach_bound(&self) -> (f64, f64, f64) {
        let mut rho = f64::INFINITY;
        let mut zmin = f64::NEG_INFINITY;
        let mut zmax = f64::INFINITY;
        for i in 0..6 {
            let reach = self.l + self.platform[i].norm();
            rho = rho.min(self.bp[i].xy().norm().max(self.bk[i].xy().norm()) + reach);
            zmin = zmin.max(self.bp[i].z.min(self.bk[i].z) - reach);
            zmax = zmax.min(self.bp[i].z.max(self.bk[i].z) + reach);
        }
        (rho, zmin, zmax)
    }
}
