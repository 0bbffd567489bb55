//! Design parameters → joint coordinates, for both hexapod models of the paper.
//!
//! * [`StewartDesign`]: model 1, the standard 6-6 Stewart platform with
//!   variable-length struts (paper §5, Fig. 6, eq. 16–17);
//! * [`GuidewayDesign`]: model 2, fixed-length struts whose base joints slide
//!   on guideways (paper §5, Fig. 7, eq. 18).
//!
//! Frames: the base frame has its origin at the centre of the base joint
//! circle, z up. The platform frame's origin is the tool point, `l_tool`
//! above the centre of the platform joints (paper §5: "origin of local
//! coordinate system of mobile platform is placed in that point"), so the
//! platform joints sit at `z = −l_tool` in the platform frame.

mod guideway;
pub(crate) mod joint_values;
mod stewart;

pub use guideway::{GuidewayDesign, GuidewayParams, RootRule};
pub use stewart::{StewartDesign, StewartParams};

use nalgebra::Vector3;

use crate::error::{Error, Result};
use crate::pose::Pose;

/// Six 3-D points (joint coordinates).
pub type Joints = [Vector3<f64>; 6];

/// The initial (neutral) directions of the spherical joints, against which the
/// joint-cone limit ψ is measured (paper §6, "some initial direction and a
/// maximal angle which strut can have regarding this direction").
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // built once per design
pub enum JointAxis {
    /// The strut direction at the home pose (tool centred on the axis,
    /// platform level, mid-stroke lengths for model 1, s = 0.5 for model 2).
    /// This is the reading used for the paper's tables.
    HomeStrut,
    /// Base joints point up (+z), platform joints point down (−z, in the
    /// platform frame).
    Vertical,
    /// Explicit unit vectors per joint: base joints in the base frame and
    /// platform joints in the platform frame, both pointing along the strut
    /// from base to platform.
    Explicit {
        /// Base joint axes (base frame).
        base: Joints,
        /// Platform joint axes (platform frame).
        platform: Joints,
    },
}

/// Resolved joint axes: unit vectors pointing along the strut, base to platform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointAxes {
    /// Base joint axes in the base frame.
    pub base: Joints,
    /// Platform joint axes in the platform frame (they turn with the platform).
    pub platform: Joints,
}

/// Either hexapod model.
#[derive(Debug, Clone, PartialEq)]
pub enum Design {
    /// Model 1: variable-length struts.
    Stewart(StewartDesign),
    /// Model 2: fixed-length struts on guideways.
    Guideway(GuidewayDesign),
}

impl Design {
    /// The model's name as used in files: `stewart` or `guideway`.
    pub fn model_name(&self) -> &'static str {
        match self {
            Design::Stewart(_) => "stewart",
            Design::Guideway(_) => "guideway",
        }
    }

    /// The home pose (tool centred, platform level, mid-stroke).
    pub fn home_pose(&self) -> Pose {
        match self {
            Design::Stewart(d) => d.home_pose(),
            Design::Guideway(d) => d.home_pose(),
        }
    }

    /// Platform joints in the platform frame.
    pub fn platform_joints(&self) -> &Joints {
        match self {
            Design::Stewart(d) => &d.platform,
            Design::Guideway(d) => &d.platform,
        }
    }

    /// Spherical-joint cone half-angle ψ in radians (`None`: unlimited).
    pub fn psi_rad(&self) -> Option<f64> {
        match self {
            Design::Stewart(d) => d.psi_rad,
            Design::Guideway(d) => d.psi_rad,
        }
    }

    /// The end struts `i` and `j` share by construction, if any: their
    /// design joints coincide (a 3-6, 6-3 or 3-3 layout). Model-2 base joints
    /// are sliders and are never shared.
    pub fn shared_end(&self, i: usize, j: usize) -> Option<SharedEnd> {
        let p = self.platform_joints();
        match self {
            Design::Stewart(d) if same_joint(&d.base[i], &d.base[j]) => Some(SharedEnd::Base),
            _ if same_joint(&p[i], &p[j]) => Some(SharedEnd::Platform),
            _ => None,
        }
    }

    /// Every pair of struts `(i, j)`, `i < j`, that shares an end.
    pub fn shared_pairs(&self) -> Vec<(usize, usize, SharedEnd)> {
        (0..6)
            .flat_map(|i| (i + 1..6).map(move |j| (i, j)))
            .filter_map(|(i, j)| self.shared_end(i, j).map(|e| (i, j, e)))
            .collect()
    }

    /// The joint layout, distinct base joints then distinct platform joints:
    /// `"6-6"`, `"3-6"` (base joints shared in pairs), `"6-3"`, `"3-3"`, ….
    /// A model-2 base joint is counted per guideway.
    pub fn layout(&self) -> String {
        match self {
            Design::Stewart(d) => layout_name(&d.base, &d.platform),
            Design::Guideway(d) => format!("6-{}", distinct_points(&d.platform)),
        }
    }

    /// Resolved joint axes.
    pub fn joint_axes(&self) -> &JointAxes {
        match self {
            Design::Stewart(d) => &d.axes,
            Design::Guideway(d) => &d.axes,
        }
    }

    /// A conservative bound on the horizontal and vertical reach of the tool
    /// point: `(r_max, z_min, z_max)` such that every pose the struts can
    /// reach has `|t_xy| ≤ r_max` and `z_min ≤ t_z ≤ z_max`.
    pub(crate) fn reach_bound(&self) -> (f64, f64, f64) {
        match self {
            Design::Stewart(d) => d.reach_bound(),
            Design::Guideway(d) => d.reach_bound(),
        }
    }
}

/// Resolves a [`JointAxis`] setting given the home strut directions.
pub(crate) fn resolve_axes(
    axis: &JointAxis,
    home_base: &Joints,
    home_platform_world: &Joints,
    home: &Pose,
) -> Result<JointAxes> {
    match axis {
        JointAxis::HomeStrut => {
            let mut base = [Vector3::zeros(); 6];
            let mut platform = [Vector3::zeros(); 6];
            for i in 0..6 {
                let w = home_platform_world[i] - home_base[i];
                let n = w.norm();
                if n.is_nan() || n <= 0.0 {
                    return Err(Error::Infeasible(format!(
                        "base and platform joint {} coincide at the home pose",
                        i + 1
                    )));
                }
                base[i] = w / n;
                platform[i] = home.r.transpose() * base[i];
            }
            Ok(JointAxes { base, platform })
        }
        JointAxis::Vertical => Ok(JointAxes {
            base: [Vector3::z(); 6],
            platform: [Vector3::z(); 6],
        }),
        JointAxis::Explicit { base, platform } => {
            let mut b = *base;
            let mut p = *platform;
            for i in 0..6 {
                for (name, v) in [
                    ("joint_axis.base", &mut b[i]),
                    ("joint_axis.platform", &mut p[i]),
                ] {
                    let n = v.norm();
                    if !(n.is_finite() && n > 0.0) {
                        return Err(Error::invalid(
                            format!("{name}[{i}]"),
                            format!("{:?}", [v.x, v.y, v.z]),
                            "a finite non-zero vector",
                        ));
                    }
                    *v /= n;
                }
            }
            Ok(JointAxes {
                base: b,
                platform: p,
            })
        }
    }
}

/// Distance below which two joints count as one shared joint (length units).
pub(crate) const SAME_JOINT: f64 = 1e-9;

/// Checks that six joints have finite coordinates and do not all lie on one
/// line. Joints may coincide: struts that share a joint (3-6, 6-3 and 3-3
/// layouts) are allowed, but with every joint on one line the platform
/// could turn about that line at any strut lengths.
pub(crate) fn check_joints(field: &str, pts: &Joints) -> Result<()> {
    check_finite(field, pts)?;
    if collinear(pts) {
        let distinct = distinct_points(pts);
        let what = if distinct == 1 {
            "all six joints at one point".to_string()
        } else {
            format!("all six joints on one line ({distinct} distinct points)")
        };
        return Err(Error::invalid(
            field,
            what,
            "joints not all on one line (the platform could turn about it at any strut lengths)",
        ));
    }
    Ok(())
}

/// Checks that six points have finite coordinates of magnitude at most
/// [`MAX_LENGTH`].
pub(crate) fn check_finite(field: &str, pts: &Joints) -> Result<()> {
    for (i, p) in pts.iter().enumerate() {
        if !p.iter().all(|c| c.abs() <= MAX_LENGTH) {
            return Err(Error::invalid(
                format!("{field}[{i}]"),
                format!("{:?}", [p.x, p.y, p.z]),
                format!("finite coordinates from -{MAX_LENGTH:e} to {MAX_LENGTH:e}"),
            ));
        }
    }
    Ok(())
}

/// Whether all six points lie on one line (within [`SAME_JOINT`], relative
/// to their spread when that is larger than one length unit).
fn collinear(pts: &Joints) -> bool {
    all_collinear(pts)
}

/// Number of distinct points among six (joints within [`SAME_JOINT`] count once).
pub(crate) fn distinct_points(pts: &Joints) -> usize {
    (0..6)
        .filter(|&i| (0..i).all(|j| !same_joint(&pts[i], &pts[j])))
        .count()
}

/// Whether two joints coincide (one shared joint).
#[inline]
pub(crate) fn same_joint(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    (a - b).norm() <= SAME_JOINT
}

/// Refuses a joint that carries four or more struts: the platform keeps
/// that point fixed and turns about it, with at most two other struts left
/// to hold three rotations (a self-motion at any lengths).
pub(crate) fn check_joint_load(field: &str, pts: &Joints) -> Result<()> {
    for i in 0..6 {
        let on: Vec<usize> = (0..6).filter(|&j| same_joint(&pts[i], &pts[j])).collect();
        if on.len() >= 4 {
            let struts: Vec<String> = on.iter().map(|j| (j + 1).to_string()).collect();
            return Err(Error::invalid(
                format!("{field}[{}]", on[3]),
                format!(
                    "{:?}: struts {} would share one joint",
                    [pts[i].x, pts[i].y, pts[i].z],
                    struts.join(", ")
                ),
                "at most three struts per joint (with four the platform turns about it at any lengths)",
            ));
        }
    }
    Ok(())
}

/// Whether all points lie on one line (see [`check_joints`]).
pub(crate) fn all_collinear(pts: &[Vector3<f64>]) -> bool {
    let p0 = pts[0];
    let far =
        pts.iter().map(|p| p - p0).fold(
            Vector3::zeros(),
            |a: Vector3<f64>, b| if b.norm() > a.norm() { b } else { a },
        );
    let span = far.norm();
    if span <= SAME_JOINT {
        return true;
    }
    let u = far / span;
    let tol = SAME_JOINT * span.max(1.0);
    pts.iter().all(|p| u.cross(&(p - p0)).norm() <= tol)
}

/// Refuses two struts that join the same two joints (`end_a`/`end_b` name
/// the two ends' fields): they would be one strut twice, singular at every pose.
pub(crate) fn check_struts_distinct(end_a: (&str, &Joints), end_b: (&str, &Joints)) -> Result<()> {
    for i in 0..6 {
        for j in i + 1..6 {
            if same_joint(&end_a.1[i], &end_a.1[j]) && same_joint(&end_b.1[i], &end_b.1[j]) {
                return Err(Error::invalid(
                    format!("{}[{j}]", end_b.0),
                    format!(
                        "{:?}: strut {} would join the same {} and {} as strut {}",
                        [end_b.1[j].x, end_b.1[j].y, end_b.1[j].z],
                        j + 1,
                        end_a.0,
                        end_b.0,
                        i + 1
                    ),
                    "struts that share a joint at one end only (two struts on the same two joints are one strut twice)",
                ));
            }
        }
    }
    Ok(())
}

/// Which end two struts share by construction (coincident design joints).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SharedEnd {
    /// The base joints coincide (model 1 only: a model-2 slider moves).
    Base,
    /// The platform joints coincide.
    Platform,
}

/// The joint layout: distinct base and platform joints, `"6-6"`, `"3-6"`,
/// `"6-3"`, `"3-3"`, … (base count first).
pub(crate) fn layout_name(base: &Joints, platform: &Joints) -> String {
    format!("{}-{}", distinct_points(base), distinct_points(platform))
}

/// Point on a circle of radius `r` at angle `deg` (degrees), height `z`.
#[inline]
pub(crate) fn on_circle(r: f64, deg: f64, z: f64) -> Vector3<f64> {
    let a = deg.to_radians();
    Vector3::new(r * a.cos(), r * a.sin(), z)
}

/// The largest magnitude of a length or coordinate of a design, in its
/// length unit: far beyond any machine (10⁹ mm is 1000 km), and small
/// enough that the products of coordinates the geometry checks form stay
/// finite (a radius of 1e300 would overflow them).
pub(crate) const MAX_LENGTH: f64 = 1e9;

/// The range a design parameter may take on its own (relations between
/// parameters, such as `lmin ≤ lmax`, are checked when the design is
/// built).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum ParamRange {
    /// A number in `(0, MAX_LENGTH]`.
    Positive,
    /// A finite number in `[lo, hi]`.
    Closed(f64, f64),
    /// A number in `[−MAX_LENGTH, MAX_LENGTH]`.
    Finite,
}

impl ParamRange {
    /// The range of the paper's parameter `name` (both models), if it is
    /// one: lengths positive, φ and θ in [0°, 120°] (the ends are the
    /// shared-joint layouts), ψ in [0°, 180°], the platform offset in
    /// [−180°, 180°], `h` and `l_tool` any finite number.
    pub(crate) fn of(name: &str) -> Option<Self> {
        Some(match name {
            "r1" | "r2" | "lmin" | "lmax" | "d" | "r11" | "r12" | "l" => Self::Positive,
            "phi_deg" | "theta_deg" => Self::Closed(0.0, 120.0),
            "psi_deg" => Self::Closed(0.0, 180.0),
            "platform_offset_deg" => Self::Closed(-180.0, 180.0),
            "h" | "l_tool" => Self::Finite,
            _ => return None,
        })
    }

    /// Whether `v` is in the range.
    pub(crate) fn contains(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Self::Positive => v > 0.0 && v <= MAX_LENGTH,
                Self::Closed(lo, hi) => (lo..=hi).contains(&v),
                Self::Finite => v.abs() <= MAX_LENGTH,
            }
    }

    /// The range as a message says it.
    pub(crate) fn text(self) -> String {
        match self {
            Self::Positive => format!("a number > 0 and at most {MAX_LENGTH:e}"),
            Self::Closed(lo, hi) => format!("[{lo}, {hi}]"),
            Self::Finite => format!("a number from -{MAX_LENGTH:e} to {MAX_LENGTH:e}"),
        }
    }
}

/// Checks the paper's parameter `name` against its [`ParamRange`].
pub(crate) fn check_param(name: &str, v: f64) -> Result<()> {
    match ParamRange::of(name) {
        Some(r) if !r.contains(v) => Err(Error::invalid(name, crate::numbers::number(v), r.text())),
        _ => Ok(()),
    }
}
