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
    /// Every actuator inside its range (see [`StrutIk::in_range`]) and,
    /// model 1, no platform joint below the base plane.
    pub reachable: bool,
    /// Model 1: a platform joint lies below the base plane (the plane of
    /// the lowest base joint): the platform would pass through its base, so
    /// the pose is not reachable whatever the strut lengths (the mirror
    /// image of a reachable pose below the base has the same lengths).
    pub below_base: bool,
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

/// Model-1 strut lengths of many poses `[x, y, z, roll, pitch, yaw]`
/// (angles in degrees) into `out`: bit for bit
/// `stewart_lengths(d, &PoseDeg::from_array(p).to_pose())`, in blocks of
/// poses laid out by coordinate so that the sines, cosines and lengths of
/// a block vectorise (AVX-512 or AVX2 where the CPU has them; same operations in the
/// same order either way, no fused multiply–add, so the results do not
/// depend on the CPU). Returns whether every pose was within the limits
/// of [`crate::pose::check_pose_deg`] (a NaN is not); the lengths of the
/// others are computed all the same.
///
/// # Panics
/// If `out` is not as long as `poses`.
pub(crate) fn stewart_lengths_many(
    d: &StewartDesign,
    poses: &[[f64; 6]],
    out: &mut [[f64; 6]],
) -> bool {
    assert_eq!(poses.len(), out.len(), "one output row per pose");
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F, checked just above.
            return unsafe { lengths_many_avx512(d, poses, out) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { lengths_many_avx2(d, poses, out) };
        }
    }
    lengths_many(d, poses, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn lengths_many_avx512(d: &StewartDesign, poses: &[[f64; 6]], out: &mut [[f64; 6]]) -> bool {
    lengths_many(d, poses, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn lengths_many_avx2(d: &StewartDesign, poses: &[[f64; 6]], out: &mut [[f64; 6]]) -> bool {
    lengths_many(d, poses, out)
}

/// Poses per block of [`stewart_lengths_many`].
const BLOCK: usize = 8;

#[inline(always)]
fn lengths_many(d: &StewartDesign, poses: &[[f64; 6]], out: &mut [[f64; 6]]) -> bool {
    let mut ok = true;
    let mut p_block = poses.chunks_exact(BLOCK);
    let mut o_block = out.chunks_exact_mut(BLOCK);
    for (p, o) in (&mut p_block).zip(&mut o_block) {
        ok &= lengths_block::<BLOCK>(d, p, o);
    }
    for (p, o) in p_block.remainder().iter().zip(o_block.into_remainder()) {
        ok &= lengths_block::<1>(d, std::slice::from_ref(p), std::slice::from_mut(o));
    }
    ok
}

/// `N` poses: the arithmetic of [`rot_rpy_deg`](crate::pose::rot_rpy_deg)
/// and of [`stewart_lengths`] (`t + R·p − b`, then the norm), coordinate
/// by coordinate.
#[inline(always)]
fn lengths_block<const N: usize>(d: &StewartDesign, p: &[[f64; 6]], o: &mut [[f64; 6]]) -> bool {
    use crate::pose::{sincos_deg, MAX_ANGLE_DEG, MAX_COORDINATE};
    let col = |k: usize| -> [f64; N] { std::array::from_fn(|j| p[j][k]) };
    let (x, y, z) = (col(0), col(1), col(2));
    let ang = [col(3), col(4), col(5)];
    let mut ok = true;
    for j in 0..N {
        ok &= x[j].abs() <= MAX_COORDINATE
            && y[j].abs() <= MAX_COORDINATE
            && z[j].abs() <= MAX_COORDINATE
            && ang[0][j].abs() <= MAX_ANGLE_DEG
            && ang[1][j].abs() <= MAX_ANGLE_DEG
            && ang[2][j].abs() <= MAX_ANGLE_DEG;
    }
    let mut sin = [[0.0; N]; 3];
    let mut cos = [[0.0; N]; 3];
    for a in 0..3 {
        for j in 0..N {
            (sin[a][j], cos[a][j]) = sincos_deg(ang[a][j]);
        }
    }
    let (sa, sb, sg) = (&sin[0], &sin[1], &sin[2]);
    let (ca, cb, cg) = (&cos[0], &cos[1], &cos[2]);
    let mut r = [[0.0; N]; 9];
    for j in 0..N {
        r[0][j] = cg[j] * cb[j];
        r[1][j] = cg[j] * sb[j] * sa[j] - sg[j] * ca[j];
        r[2][j] = cg[j] * sb[j] * ca[j] + sg[j] * sa[j];
        r[3][j] = sg[j] * cb[j];
        r[4][j] = sg[j] * sb[j] * sa[j] + cg[j] * ca[j];
        r[5][j] = sg[j] * sb[j] * ca[j] - cg[j] * sa[j];
        r[6][j] = -sb[j];
        r[7][j] = cb[j] * sa[j];
        r[8][j] = cb[j] * ca[j];
    }
    let mut len = [[0.0; N]; 6];
    for i in 0..6 {
        let (q, b) = (d.platform[i], d.base[i]);
        for j in 0..N {
            let wx = x[j] + (r[0][j] * q.x + r[1][j] * q.y + r[2][j] * q.z) - b.x;
            let wy = y[j] + (r[3][j] * q.x + r[4][j] * q.y + r[5][j] * q.z) - b.y;
            let wz = z[j] + (r[6][j] * q.x + r[7][j] * q.y + r[8][j] * q.z) - b.z;
            len[i][j] = (wx * wx + wy * wy + wz * wz).sqrt();
        }
    }
    // Back to rows, pose by pose: written straight into `o` strut by strut,
    // the lengths went out through scatter instructions, about half of
    // the kernel's time on AVX-512.
    for (j, o) in o.iter_mut().enumerate() {
        *o = std::array::from_fn(|i| len[i][j]);
    }
    ok
}

/// IK of model 1.
pub fn ik_stewart(d: &StewartDesign, pose: &Pose) -> IkResult {
    let mut r = IkResult {
        reachable: true,
        ..Default::default()
    };
    let base_z = d.base_plane_z();
    for i in 0..6 {
        let a = pose.apply(&d.platform[i]);
        let w = a - d.base[i];
        let len = w.norm();
        let in_range = len >= d.lmin && len <= d.lmax;
        r.below_base |= a.z < base_z;
        r.reachable &= in_range && a.z >= base_z;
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
    fn sincos_deg_is_exact_at_right_angles_and_within_an_ulp_elsewhere() {
        use crate::pose::sincos_deg;
        for k in -8i32..=8 {
            let x = 90.0 * k as f64;
            let (s, c) = sincos_deg(x);
            let want = [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0)][k.rem_euclid(4) as usize];
            assert_eq!((s, c), want, "x = {x}");
            let (s, c) = sincos_deg(x + 30.0);
            let (ws, wc) = (x + 30.0).to_radians().sin_cos();
            let tol = 2.3e-16 + 1.2e-16 * (x + 30.0).to_radians().abs();
            assert!(
                (s - ws).abs() <= tol && (c - wc).abs() <= tol,
                "x = {}",
                x + 30.0
            );
        }
        for i in -200_000..=200_000 {
            let x = i as f64 * 0.0037 + 0.001;
            let (s, c) = sincos_deg(x);
            let (ws, wc) = x.to_radians().sin_cos();
            // the reference's own error: to_radians rounds x·π/180
            let tol = 2.3e-16 + 1.2e-16 * x.to_radians().abs();
            assert!(
                (s - ws).abs() <= tol && (c - wc).abs() <= tol,
                "x = {x}: {s} {ws} {c} {wc}"
            );
            assert!((s * s + c * c - 1.0).abs() < 4.5e-16);
        }
        assert!(sincos_deg(f64::NAN).0.is_nan() && sincos_deg(f64::NAN).1.is_nan());
    }

    #[test]
    fn batch_lengths_are_the_lengths_of_each_pose_bit_for_bit() {
        use crate::pose::PoseDeg;
        let d = StewartDesign::table1();
        let mut rng = crate::rng::SplitMix64::new(7);
        let mut poses: Vec<[f64; 6]> = (0..1003)
            .map(|_| {
                let mut p = [0.0; 6];
                for (k, v) in p.iter_mut().enumerate() {
                    let u = rng.sym(1.0);
                    *v = if k < 3 { 20.0 * u } else { 400.0 * u };
                }
                p[2] += 70.0;
                p
            })
            .collect();
        poses[5][3] = 90.0;
        poses[6][5] = -180.0;
        let mut out = vec![[0.0; 6]; poses.len()];
        assert!(stewart_lengths_many(&d, &poses, &mut out));
        for (p, o) in poses.iter().zip(&out) {
            let want = stewart_lengths(&d, &PoseDeg::from_array(*p).to_pose());
            assert_eq!(o.map(f64::to_bits), want.map(f64::to_bits), "pose {p:?}");
        }
        // every instruction set this CPU has gives the same bits
        let mut other = vec![[0.0; 6]; poses.len()];
        assert!(lengths_many(&d, &poses, &mut other));
        assert_eq!(other, out);
        #[cfg(target_arch = "x86_64")]
        for (feature, f) in [
            (
                "avx2",
                lengths_many_avx2 as unsafe fn(&_, &_, &mut _) -> bool,
            ),
            ("avx512f", lengths_many_avx512),
        ] {
            if std::arch::is_x86_feature_detected!("avx2") && feature == "avx2"
                || std::arch::is_x86_feature_detected!("avx512f") && feature == "avx512f"
            {
                other.fill([0.0; 6]);
                // SAFETY: the CPU has the feature, checked just above.
                assert!(unsafe { f(&d, &poses, &mut other) });
                assert_eq!(other, out, "{feature}");
            }
        }
        poses[1000][4] = f64::NAN;
        assert!(!stewart_lengths_many(&d, &poses, &mut out));
        poses[1000][4] = 0.0;
        poses[3][0] = 2e9;
        assert!(!stewart_lengths_many(&d, &poses, &mut out));
    }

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
