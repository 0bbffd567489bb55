//! Inverse kinematics of both models (paper §5, eq. 16–18).
//!
//! Model 1: `A_i = t + R·a_i`, `q_i = |A_i − B_i|` (eq. 16–17).
//! Model 2: `A_i = t + R·a_i`, `B_i = B_p,i + s_i·(B_k,i − B_p,i)` and
//! `|A_i − B_i| = l` (eq. 18). With `u = B_k − B_p` and `w = A − B_p` the
//! last equation is the quadratic `|u|²·s² − 2(w·u)·s + |w|² − l² = 0`,
//! whose two real roots (when they exist) are both reported; the design's
//! [`RootRule`](crate::geometry::RootRule) says which one the mechanism uses.
//!
//! Nothing here allocates: results are fixed-size arrays, and
//! [`ik_batch`] writes into a caller-provided slice.

use nalgebra::Vector3;

use crate::geometry::{Design, GuidewayDesign, StewartDesign};
use crate::pose::Pose;

/// Inverse kinematics of one strut.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrutIk {
    /// Distance between the joints: the strut length (model 1), or `l` when
    /// the guideway equation has the chosen root (model 2).
    pub length: f64,
    /// Model 2: the chosen guideway parameter s (`None`: no real root).
    pub s: Option<f64>,
    /// Model 2: both real roots `(s_low, s_high)`, when they exist.
    pub s_roots: Option<(f64, f64)>,
    /// Unit vector along the strut, from base joint to platform joint.
    pub direction: Vector3<f64>,
    /// The base joint (model 2: the slider at the chosen root; when there is
    /// no real root, the point of the guideway nearest the platform joint).
    pub base_joint: Vector3<f64>,
    /// The platform joint in the base frame.
    pub platform_joint: Vector3<f64>,
    /// Whether the actuator is inside its range: `lmin ≤ length ≤ lmax`
    /// (model 1) or a real chosen root with `0 ≤ s ≤ 1` (model 2).
    pub in_range: bool,
}

impl Default for StrutIk {
    fn default() -> Self {
        Self {
            length: 0.0,
            s: None,
            s_roots: None,
            direction: Vector3::z(),
            base_joint: Vector3::zeros(),
            platform_joint: Vector3::zeros(),
            in_range: false,
        }
    }
}

/// Inverse kinematics of a pose.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IkResult {
    /// Per strut.
    pub struts: [StrutIk; 6],
    /// Every actuator inside its range (see [`StrutIk::in_range`]).
    pub reachable: bool,
}

/// IK of either model.
pub fn ik(design: &Design, pose: &Pose) -> IkResult {
    match design {
        Design::Stewart(d) => ik_stewart(d, pose),
        Design::Guideway(d) => ik_guideway(d, pose),
    }
}

/// IK of many poses into `out` (same length as `poses`), without allocating.
///
/// # Panics
/// If `out.len() != poses.len()`.
pub fn ik_batch(design: &Design, poses: &[Pose], out: &mut [IkResult]) {
    assert_eq!(
        poses.len(),
        out.len(),
        "ik_batch: output length must equal input length"
    );
    for (p, o) in poses.iter().zip(out.iter_mut()) {
        *o = ik(design, p);
    }
}

/// Strut lengths of model 1 (eq. 16–17), the hot path.
#[inline]
pub fn stewart_lengths(d: &StewartDesign, pose: &Pose) -> [f64; 6] {
    std::array::from_fn(|i| (pose.apply(&d.platform[i]) - d.base[i]).norm())
}

/// IK of model 1.
pub fn ik_stewart(d: &StewartDesign, pose: &Pose) -> IkResult {
    let mut r = IkResult {
        reachable: true,
        ..Default::default()
    };
    for i in 0..6 {
        let a = pose.apply(&d.platform[i]);
        let w = a - d.base[i];
        let len = w.norm();
        let in_range = len >= d.lmin && len <= d.lmax;
        r.reachable &= in_range;
        r.struts[i] = StrutIk {
            length: len,
            s: None,
            s_roots: None,
            direction: if len > 0.0 { w / len } else { Vector3::z() },
            base_joint: d.base[i],
            platform_joint: a,
            in_range,
        };
    }
    r
}

/// Real roots `(s_low, s_high)` of `|B_p + s·u − A| = l`, if any (eq. 18).
///
/// Uses the cancellation-free form of the quadratic formula.
#[inline]
pub(crate) fn guideway_roots(
    bp: &Vector3<f64>,
    u: &Vector3<f64>,
    a: &Vector3<f64>,
    l: f64,
) -> Option<(f64, f64)> {
    let w = a - bp;
    let qa = u.norm_squared();
    let qb = w.dot(u); // half of the linear coefficient, sign flipped
    let qc = w.norm_squared() - l * l;
    let disc = qb * qb - qa * qc;
    if disc.is_nan() || disc < 0.0 || qa.is_nan() || qa <= 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    let q = if qb >= 0.0 { qb + sq } else { qb - sq };
    let (r1, r2) = if q == 0.0 {
        (0.0, 0.0)
    } else {
        (q / qa, qc / q)
    };
    Some(if r1 <= r2 { (r1, r2) } else { (r2, r1) })
}

/// IK of model 2.
pub fn ik_guideway(d: &GuidewayDesign, pose: &Pose) -> IkResult {
    let mut r = IkResult {
        reachable: true,
        ..Default::default()
    };
    for i in 0..6 {
        let a = pose.apply(&d.platform[i]);
        let u = d.bk[i] - d.bp[i];
        let roots = guideway_roots(&d.bp[i], &u, &a, d.l);
        let (s, b) = match roots {
            Some((lo, hi)) => {
                let s = d.root.pick(lo, hi);
                (Some(s), d.bp[i] + s * u)
            }
            None => {
                let sc = ((a - d.bp[i]).dot(&u) / u.norm_squared()).clamp(0.0, 1.0);
                (None, d.bp[i] + sc * u)
            }
        };
        let w = a - b;
        let len = w.norm();
        let in_range = matches!(s, Some(s) if (0.0..=1.0).contains(&s));
        r.reachable &= in_range;
        r.struts[i] = StrutIk {
            length: len,
            s,
            s_roots: roots,
            direction: if len > 0.0 { w / len } else { Vector3::z() },
            base_joint: b,
            platform_joint: a,
            in_range,
        };
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{GuidewayDesign, StewartDesign};

    #[test]
    fn table1_centred_level_pose_gives_six_equal_lengths() {
        let d = StewartDesign::table1();
        let r = ik_stewart(
            &d,
            &Pose::from_rpy(Vector3::new(0.0, 0.0, 70.0), Default::default()),
        );
        let l0 = r.struts[0].length;
        for s in &r.struts {
            assert!((s.length - l0).abs() < 1e-12, "{} vs {}", s.length, l0);
        }
        // Hand computation: horizontal offset² = 50² + 25² − 2·50·25·cos 30°, height 60.
        let h2 = 2500.0 + 625.0 - 2500.0 * 30f64.to_radians().cos();
        assert!((l0 - (h2 + 3600.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn home_pose_is_mid_stroke() {
        let d = StewartDesign::table1();
        let r = ik_stewart(&d, &d.home_pose());
        for s in &r.struts {
            assert!((s.length - 70.0).abs() < 1e-12);
        }
        let g = GuidewayDesign::table2();
        let r = ik_guideway(&g, &g.home_pose());
        assert!(r.reachable);
        for s in &r.struts {
            assert!((s.s.unwrap() - 0.5).abs() < 1e-12, "{:?}", s.s);
        }
    }

    #[test]
    fn roots_are_stable_for_tangent_and_missing_cases() {
        let bp = Vector3::new(0.0, 0.0, 0.0);
        let u = Vector3::new(1.0, 0.0, 0.0);
        // Sphere of radius 1 around (0.5, 1, 0) touches the line at s = 0.5.
        let (lo, hi) = guideway_roots(&bp, &u, &Vector3::new(0.5, 1.0, 0.0), 1.0).unwrap();
        assert!((lo - 0.5).abs() < 1e-12 && (hi - 0.5).abs() < 1e-12);
        assert!(guideway_roots(&bp, &u, &Vector3::new(0.5, 1.5, 0.0), 1.0).is_none());
    }
}
