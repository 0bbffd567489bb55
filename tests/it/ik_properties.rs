//! Inverse-kinematics properties of both models.

use nalgebra::{Matrix3, Rotation3, Vector3};
use proptest::prelude::*;
use stewart::geometry::{GuidewayDesign, JointAxis, Joints, StewartDesign};
use stewart::ik::{ik_guideway, ik_stewart, stewart_lengths};
use stewart::pose::{Pose, PoseDeg};

fn v3() -> impl Strategy<Value = Vector3<f64>> {
    (-60.0f64..60.0, -60.0f64..60.0, -20.0f64..20.0).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

fn joints() -> impl Strategy<Value = Joints> {
    proptest::array::uniform6(v3()).prop_filter("distinct joints", |j| {
        (0..6).all(|a| (a + 1..6).all(|b| (j[a] - j[b]).norm() > 1.0))
    })
}

fn pose() -> impl Strategy<Value = Pose> {
    (
        -10.0f64..10.0,
        -10.0f64..10.0,
        50.0f64..80.0,
        -30.0f64..30.0,
        -30.0f64..30.0,
        -60.0f64..60.0,
    )
        .prop_map(|(x, y, z, a, b, g)| {
            PoseDeg {
                x,
                y,
                z,
                roll: a,
                pitch: b,
                yaw: g,
            }
            .to_pose()
        })
}

fn rigid() -> impl Strategy<Value = (Matrix3<f64>, Vector3<f64>)> {
    (-3.0f64..3.0, -1.5f64..1.5, -3.0f64..3.0, v3())
        .prop_map(|(a, b, g, t)| (Rotation3::from_euler_angles(a, b, g).into_inner(), t))
}

fn wide(base: Joints, platform: Joints) -> StewartDesign {
    StewartDesign::from_joints(base, platform, 1.0, 1000.0, None, JointAxis::Vertical)
        .expect("valid design")
}

#[test]
fn symmetric_design_at_centred_level_pose_gives_equal_lengths() {
    let d = StewartDesign::table1();
    for z in [55.0, 70.0, 85.0] {
        let l = stewart_lengths(
            &d,
            &Pose::from_rpy(Vector3::new(0.0, 0.0, z), Default::default()),
        );
        for li in l {
            assert!((li - l[0]).abs() <= 1e-12 * l[0], "{l:?}");
        }
    }
}

#[test]
fn explicit_copy_of_parametric_design_gives_identical_lengths() {
    let d = StewartDesign::table1();
    let e = StewartDesign::from_joints(
        d.base,
        d.platform,
        d.lmin,
        d.lmax,
        Some(45.0),
        JointAxis::HomeStrut,
    )
    .unwrap();
    assert_eq!(d.axes, e.axes);
    let p = PoseDeg::from_array([3.0, -2.0, 70.0, 5.0, -7.0, 11.0]).to_pose();
    assert_eq!(stewart_lengths(&d, &p), stewart_lengths(&e, &p));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// A rigid motion applied to the base and to the pose together changes no length.
    #[test]
    fn rigid_motion_changes_no_length(base in joints(), platform in joints(), p in pose(), (r0, t0) in rigid()) {
        let d = wide(base, platform);
        let moved_base: Joints = std::array::from_fn(|i| r0 * base[i] + t0);
        let m = wide(moved_base, platform);
        let moved_pose = Pose { t: r0 * p.t + t0, r: r0 * p.r };
        let a = stewart_lengths(&d, &p);
        let b = stewart_lengths(&m, &moved_pose);
        for i in 0..6 {
            prop_assert!((a[i] - b[i]).abs() <= 1e-9 * a[i].max(1.0), "{} vs {}", a[i], b[i]);
        }
    }

    /// IK agrees with an independent computation (nalgebra's Euler angles,
    /// explicit differences) for explicit-joint designs at random poses.
    #[test]
    fn ik_matches_independent_computation(base in joints(), platform in joints(),
            x in -10.0f64..10.0, y in -10.0f64..10.0, z in 40.0f64..90.0,
            a in -40.0f64..40.0, b in -40.0f64..40.0, g in -90.0f64..90.0) {
        let d = wide(base, platform);
        let pose = PoseDeg { x, y, z, roll: a, pitch: b, yaw: g }.to_pose();
        let rot = Rotation3::from_euler_angles(a.to_radians(), b.to_radians(), g.to_radians());
        let r = ik_stewart(&d, &pose);
        for i in 0..6 {
            let world = Vector3::new(x, y, z) + rot * platform[i];
            let diff = world - base[i];
            let len = (diff.x * diff.x + diff.y * diff.y + diff.z * diff.z).sqrt();
            prop_assert!((r.struts[i].length - len).abs() <= 1e-9);
            prop_assert!((r.struts[i].platform_joint - world).norm() <= 1e-9);
            prop_assert!((r.struts[i].direction - diff / len).norm() <= 1e-9);
        }
    }

    /// Model 2: both roots satisfy |A_i − B_i| = l; the reported root is the
    /// rule's and lies in [0, 1] when the pose is reachable.
    #[test]
    fn guideway_roots_satisfy_the_strut_length(x in -15.0f64..15.0, y in -15.0f64..15.0, z in 40.0f64..110.0,
            a in -20.0f64..20.0, b in -20.0f64..20.0, g in -20.0f64..20.0) {
        let d = GuidewayDesign::table2();
        let pose = PoseDeg { x, y, z, roll: a, pitch: b, yaw: g }.to_pose();
        let r = ik_guideway(&d, &pose);
        for i in 0..6 {
            let s = &r.struts[i];
            prop_assert!(s.length.is_finite() && s.direction.iter().all(|c| c.is_finite()));
            if let Some((lo, hi)) = s.s_roots {
                prop_assert!(lo <= hi);
                for root in [lo, hi] {
                    let bj = d.bp[i] + root * (d.bk[i] - d.bp[i]);
                    prop_assert!(((s.platform_joint - bj).norm() - d.l).abs() <= 1e-12 * d.l.max(1.0) * 10.0,
                        "root {root}: |A-B| = {}", (s.platform_joint - bj).norm());
                }
                prop_assert_eq!(s.s, Some(lo));
                prop_assert_eq!(s.in_range, (0.0..=1.0).contains(&lo));
            } else {
                prop_assert!(s.s.is_none() && !s.in_range && !r.reachable);
            }
        }
        if r.reachable {
            for s in &r.struts {
                let v = s.s.unwrap();
                prop_assert!((0.0..=1.0).contains(&v));
            }
        }
    }
}

#[test]
fn unreachable_guideway_pose_reports_no_root_without_nan() {
    let d = GuidewayDesign::table2();
    let far = Pose::from_rpy(Vector3::new(0.0, 0.0, 500.0), Default::default());
    let r = ik_guideway(&d, &far);
    assert!(!r.reachable);
    for s in &r.struts {
        assert!(s.s.is_none() && s.s_roots.is_none());
        assert!(s.length.is_finite() && s.base_joint.iter().all(|c| c.is_finite()));
    }
}
