//! Forward kinematics recovers poses from strut lengths: every formulation
//! (paper §2) with every algorithm (§3), on the paper's Table 1 machine and
//! on random general 6-6 designs, plus honest failure reporting and input
//! validation.

use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use stewart::conditioning::{plucker_condition, Moments};
use stewart::fk::{
    is_planar, pose_error, solve, strut_lengths, FkError, FkProblem, FkSettings, FkStatus,
    Formulation, Method, Prepared,
};
use stewart::pose::{rot_rpy, Pose, PoseDeg};

type Joints = [Vector3<f64>; 6];

fn on_circle(r: f64, deg: f64, z: f64) -> Vector3<f64> {
    let a = deg.to_radians();
    Vector3::new(r * a.cos(), r * a.sin(), z)
}

/// Table 1 machine: base joints on r1 = 50, platform joints on r2 = 25,
/// 10 below the tool point (the platform frame origin).
fn reference_design() -> (Joints, Joints) {
    let base = [-15.0, 15.0, 105.0, 135.0, 225.0, 255.0].map(|a| on_circle(50.0, a, 0.0));
    let platform = [-45.0, 45.0, 75.0, 165.0, 195.0, 285.0].map(|a| on_circle(25.0, a, -10.0));
    (base, platform)
}

fn deg_pose(x: f64, y: f64, z: f64, roll: f64, pitch: f64, yaw: f64) -> Pose {
    PoseDeg {
        x,
        y,
        z,
        roll,
        pitch,
        yaw,
    }
    .to_pose()
}

/// Trajectory A (eq. 11) with the height taken about this machine's home
/// height 72 instead of the paper's 7.
fn trajectory_a(t: f64) -> Pose {
    use std::f64::consts::FRAC_PI_2;
    deg_pose(
        2.0 * (t * FRAC_PI_2).sin(),
        2.2 * (t * FRAC_PI_2).cos(),
        72.0 + 1.5 * (2.0 * t).sin(),
        25.0 * (1.8 * t).sin(),
        20.0 * (t / 2.0).sin() + 5.0 * (4.0 * t).cos(),
        15.0 * (2.0 * t - 4.0).atan(),
    )
}

/// Largest roll/pitch/yaw difference in degrees.
fn angle_error_deg(a: &Pose, b: &Pose) -> f64 {
    let (a, b) = (a.to_deg(), b.to_deg());
    let wrap = |d: f64| (d + 180.0).rem_euclid(360.0) - 180.0;
    wrap(a.roll - b.roll)
        .abs()
        .max(wrap(a.pitch - b.pitch).abs())
        .max(wrap(a.yaw - b.yaw).abs())
}

/// Condition number of the inverse-kinematics Jacobian (rows: unit strut
/// direction and moment about the tool point in units of 50), to keep
/// random cases away from singularities.
fn condition(base: &Joints, platform: &Joints, pose: &Pose) -> f64 {
    plucker_condition(
        base,
        platform,
        pose,
        Moments::PlatformOrigin { scale: 50.0 },
    )
}

/// Joints 0, 1, 2 of both sides are not nearly collinear (the canonical
/// frames of F2/F3 are built on them).
fn well_shaped(base: &Joints, platform: &Joints) -> bool {
    let ok = |p: &Joints| {
        let (u, v) = (p[1] - p[0], p[2] - p[0]);
        u.cross(&v).norm() >= 0.25 * u.norm() * v.norm()
    };
    ok(base) && ok(platform)
}

/// Random general 6-6 designs about the size of the Table 1 machine: joints
/// spread around circles with jitter; the base is planar unless
/// `bend_base`, the platform lies in a random tilted plane unless
/// `bend_platform`, in which case each joint gets its own offset.
fn random_design(bend_base: bool, bend_platform: bool) -> impl Strategy<Value = (Joints, Joints)> {
    let joint = |r: std::ops::Range<f64>, z: f64| (-18.0f64..18.0, r, -z..z);
    (
        prop::array::uniform6(joint(38.0..55.0, 8.0)),
        prop::array::uniform6(joint(15.0..30.0, 5.0)),
        (-12.0f64..12.0, -12.0f64..12.0, -15.0f64..-2.0),
    )
        .prop_map(move |(bj, pj, (tilt_a, tilt_b, height))| {
            let tilt = rot_rpy(tilt_a.to_radians(), tilt_b.to_radians(), 0.0);
            let base = std::array::from_fn(|i| {
                let (da, r, z) = bj[i];
                on_circle(r, 60.0 * i as f64 + da, if bend_base { z } else { 0.0 })
            });
            let platform = std::array::from_fn(|i| {
                let (da, r, z) = pj[i];
                let p = on_circle(
                    r,
                    60.0 * i as f64 + 30.0 + da,
                    if bend_platform { z } else { 0.0 },
                );
                tilt * p + Vector3::new(0.0, 0.0, height)
            });
            (base, platform)
        })
}

/// Random poses about the home pose `(0, 0, 72)`.
fn random_pose() -> impl Strategy<Value = Pose> {
    (
        -8.0f64..8.0,
        -8.0f64..8.0,
        62.0f64..82.0,
        -12.0f64..12.0,
        -12.0f64..12.0,
        -20.0f64..20.0,
    )
        .prop_map(|(x, y, z, a, b, g)| deg_pose(x, y, z, a, b, g))
}

/// A perturbation of a pose: `dp` length units on each axis, `da` degrees on each angle.
fn perturbed(p: &Pose, dp: [f64; 3], da: [f64; 3]) -> Pose {
    let d = p.to_deg();
    deg_pose(
        d.x + dp[0],
        d.y + dp[1],
        d.z + dp[2],
        d.roll + da[0],
        d.pitch + da[1],
        d.yaw + da[2],
    )
}

fn offsets(dp: f64, da: f64) -> impl Strategy<Value = ([f64; 3], [f64; 3])> {
    (
        prop::array::uniform3(-dp..dp),
        prop::array::uniform3(-da..da),
    )
}

/// The formulations usable for a design.
fn formulations_for(platform_planar: bool) -> &'static [Formulation] {
    if platform_planar {
        &Formulation::ALL
    } else {
        &[Formulation::F1, Formulation::F5]
    }
}

/// Sum of squared scaled residuals at the true pose, for each usable formulation.
fn residuals_at_truth(
    base: &Joints,
    platform: &Joints,
    pose: &Pose,
    fs: &[Formulation],
) -> Vec<(Formulation, f64)> {
    let lengths = strut_lengths(base, platform, pose);
    fs.iter()
        .map(|&f| {
            let mut p = Prepared::new(base, platform, f).expect("usable formulation");
            p.set_lengths(&lengths).expect("valid lengths");
            (f, p.objective_at(pose).expect("ready").sqrt())
        })
        .collect()
}

// ---------------------------------------------------------------------------
// Residuals vanish at true poses.

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, max_global_rejects: 100_000, ..ProptestConfig::default() })]

    #[test]
    fn residuals_vanish_at_true_poses_of_the_reference_design(pose in random_pose()) {
        let (base, platform) = reference_design();
        for (f, r) in residuals_at_truth(&base, &platform, &pose, &Formulation::ALL) {
            prop_assert!(r <= 1e-12, "{f}: residual {r:e}");
        }
    }

    #[test]
    fn residuals_vanish_for_planar_general_designs((base, platform) in random_design(false, false), pose in random_pose()) {
        prop_assume!(well_shaped(&base, &platform));
        for (f, r) in residuals_at_truth(&base, &platform, &pose, &Formulation::ALL) {
            prop_assert!(r <= 1e-12, "{f}: residual {r:e}");
        }
    }

    #[test]
    fn residuals_vanish_with_a_non_planar_base((base, platform) in random_design(true, false), pose in random_pose()) {
        prop_assume!(well_shaped(&base, &platform));
        for (f, r) in residuals_at_truth(&base, &platform, &pose, &Formulation::ALL) {
            prop_assert!(r <= 1e-12, "{f}: residual {r:e}");
        }
    }

    #[test]
    fn residuals_vanish_with_a_non_planar_platform((base, platform) in random_design(true, true), pose in random_pose()) {
        for (f, r) in residuals_at_truth(&base, &platform, &pose, formulations_for(false)) {
            prop_assert!(r <= 1e-12, "{f}: residual {r:e}");
        }
    }
}

// ---------------------------------------------------------------------------
// Every algorithm with every formulation from a nearby guess.

/// Pose-error bound for a converged minimiser with objective tolerance `tol`
/// on a design of size `scale`: residuals are about `√tol` relative.
fn minimiser_bound(tol: f64, scale: f64) -> f64 {
    20.0 * tol.sqrt() * scale
}

#[test]
fn every_algorithm_and_formulation_recovers_the_pose_from_a_nearby_guess() {
    let (base, platform) = reference_design();
    let cases = [
        (
            deg_pose(3.0, -2.0, 70.0, 5.0, -4.0, 8.0),
            [0.5, -0.5, 0.5],
            [2.0, -2.0, 2.0],
        ),
        (
            deg_pose(0.0, 0.0, 72.0, 0.0, 0.0, 0.0),
            [-0.5, 0.5, -0.5],
            [-2.0, 2.0, 2.0],
        ),
        (
            deg_pose(-6.0, 4.0, 78.0, -8.0, 6.0, -15.0),
            [0.5, 0.5, -0.5],
            [2.0, 2.0, -2.0],
        ),
    ];
    let mut failures = Vec::new();
    for (truth, dp, da) in cases {
        let guess = perturbed(&truth, dp, da);
        let problem = FkProblem::from_pose(base, platform, &truth);
        for f in Formulation::ALL {
            for m in Method::ALL {
                let s = FkSettings::for_method(m);
                let r = solve(&problem, &guess, f, m, &s).expect("valid input");
                let (dpos, dang) = pose_error(&r.pose, &truth);
                let bound = if m.is_newton() {
                    1e-11
                } else {
                    minimiser_bound(s.tol, 50.0)
                };
                let ok = r.converged()
                    && r.objective <= s.tol
                    && dpos <= bound
                    && dang.to_degrees() <= bound
                    && r.max_length_error <= bound;
                if !ok {
                    failures.push(format!(
                        "{f}/{m}: {} after {} it, objective {:e}, position error {dpos:e}, angle error {:e} deg",
                        r.status,
                        r.iterations,
                        r.objective,
                        dang.to_degrees()
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

// ---------------------------------------------------------------------------
// Newton–Raphson on F3 reaches 1e-12 (paper §4).

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, max_global_rejects: 100_000, ..ProptestConfig::default() })]

    #[test]
    fn nr_on_f3_reaches_1e_12_from_a_few_percent_away(truth in random_pose(), (dp, da) in offsets(1.5, 4.0)) {
        let (base, platform) = reference_design();
        prop_assume!(condition(&base, &platform, &truth) < 100.0);
        let mut p = Prepared::new(&base, &platform, Formulation::F3).expect("planar");
        p.set_lengths(&strut_lengths(&base, &platform, &truth)).expect("valid");
        let r = p.solve(&perturbed(&truth, dp, da), Method::Nr, &FkSettings::default()).expect("valid");
        prop_assert_eq!(r.status, FkStatus::Converged);
        let (dpos, _) = pose_error(&r.pose, &truth);
        let dang = angle_error_deg(&r.pose, &truth);
        prop_assert!(dpos <= 1e-12, "position error {dpos:e}");
        prop_assert!(dang <= 1e-12, "angle error {dang:e} deg");
        prop_assert!((r.pose.t - truth.t).amax() <= 1e-12);
    }
}

#[test]
fn nr_on_f3_tracks_trajectory_a_at_500_hz_to_1e_12() {
    let (base, platform) = reference_design();
    let mut p = Prepared::new(&base, &platform, Formulation::F3).expect("planar");
    let settings = FkSettings::default();
    let mut previous = trajectory_a(0.0);
    let (mut worst_pos, mut worst_ang, mut max_it) = (0.0f64, 0.0f64, 0);
    for k in 1..=2000 {
        let truth = trajectory_a(k as f64 * 0.002);
        p.set_lengths(&strut_lengths(&base, &platform, &truth))
            .expect("valid");
        let r = p.solve(&previous, Method::Nr, &settings).expect("valid");
        assert!(r.converged(), "sample {k}: {}", r.status);
        worst_pos = worst_pos.max((r.pose.t - truth.t).amax());
        worst_ang = worst_ang.max(angle_error_deg(&r.pose, &truth));
        max_it = max_it.max(r.iterations);
        previous = r.pose;
    }
    assert!(worst_pos <= 1e-12, "position error {worst_pos:e}");
    assert!(worst_ang <= 1e-12, "angle error {worst_ang:e} deg");
    assert!(max_it <= 5, "{max_it} iterations");
}

// ---------------------------------------------------------------------------
// Failures are reported as failures.

#[test]
fn too_few_iterations_from_far_away_is_not_converged() {
    let (base, platform) = reference_design();
    let truth = deg_pose(3.0, -2.0, 70.0, 5.0, -4.0, 8.0);
    let far = deg_pose(-5.0, 6.0, 60.0, -10.0, 10.0, 25.0);
    let problem = FkProblem::from_pose(base, platform, &truth);
    for f in Formulation::ALL {
        for m in Method::ALL {
            let s = FkSettings {
                max_iter: 2,
                ..FkSettings::for_method(m)
            };
            let r = solve(&problem, &far, f, m, &s).expect("valid input");
            assert_ne!(r.status, FkStatus::Converged, "{f}/{m}");
            assert!(r.iterations <= 2, "{f}/{m}: {} iterations", r.iterations);
            assert!(r.max_length_error > 1e-3, "{f}/{m}");
        }
    }
}

#[test]
fn inconsistent_lengths_never_converge() {
    // Lengths of 1 cannot be realised: base joints are 50 from the centre, platform joints 25.
    let (base, platform) = reference_design();
    let problem = FkProblem {
        base,
        platform,
        lengths: [1.0; 6],
    };
    let guess = deg_pose(0.0, 0.0, 72.0, 0.0, 0.0, 0.0);
    for f in Formulation::ALL {
        for m in Method::ALL {
            let s = FkSettings {
                max_iter: FkSettings::for_method(m).max_iter.min(2000),
                ..FkSettings::for_method(m)
            };
            let r = solve(&problem, &guess, f, m, &s).expect("valid input");
            assert_ne!(
                r.status,
                FkStatus::Converged,
                "{f}/{m}: objective {:e}",
                r.objective
            );
            assert!(r.objective > s.tol, "{f}/{m}");
        }
    }
}

#[test]
fn singular_configuration_is_reported() {
    // Platform joints in the base plane with the platform centred: every
    // strut lies in the plane z = 0, so no length depends on z to first order.
    let (base, platform) = reference_design();
    let flat = deg_pose(0.0, 0.0, 10.0, 0.0, 0.0, 0.0);
    let problem = FkProblem::from_pose(base, platform, &flat);
    let r = solve(
        &problem,
        &flat,
        Formulation::F1,
        Method::Nr,
        &FkSettings::default(),
    )
    .expect("valid");
    assert_eq!(r.status, FkStatus::SingularJacobian);
}

// ---------------------------------------------------------------------------
// Planarity.

#[test]
fn non_planar_platform_is_refused_by_f2_f3_and_solved_by_f1_f5() {
    let (base, mut platform) = reference_design();
    platform[4].z += 0.5;
    assert!(!is_planar(&platform, 1e-6));
    let truth = deg_pose(1.0, -1.0, 71.0, 3.0, -2.0, 5.0);
    let problem = FkProblem::from_pose(base, platform, &truth);
    let guess = perturbed(&truth, [0.5, -0.5, 0.5], [2.0, -2.0, 2.0]);
    for f in [Formulation::F2, Formulation::F3] {
        let err =
            solve(&problem, &guess, f, Method::Nr, &FkSettings::default()).expect_err("non-planar");
        match err {
            FkError::NonPlanarPlatform {
                formulation,
                joint,
                distance,
            } => {
                assert_eq!(formulation, f);
                assert_eq!(joint, 4);
                assert!((distance - 0.5).abs() < 1e-9, "distance {distance}");
            }
            other => panic!("unexpected error {other}"),
        }
        // Messages count joints from 1.
        assert!(err.to_string().contains("platform joint 5"), "{err}");
    }
    for f in [Formulation::F1, Formulation::F5] {
        let r = solve(&problem, &guess, f, Method::Nr, &FkSettings::default())
            .expect("general geometry");
        assert!(r.converged());
        let (dpos, dang) = pose_error(&r.pose, &truth);
        assert!(dpos <= 1e-11 && dang <= 1e-13, "{f}: {dpos:e} {dang:e}");
    }
}

#[test]
fn is_planar_detects_planes_in_any_orientation() {
    let (base, platform) = reference_design();
    assert!(is_planar(&base, 1e-12));
    assert!(is_planar(&platform, 1e-12));
    let tilt = rot_rpy(0.4, -0.3, 1.0);
    let tilted = platform.map(|p| tilt * p + Vector3::new(3.0, -2.0, 7.0));
    assert!(is_planar(&tilted, 1e-12));
    let mut bent = tilted;
    bent[2] += tilt * Vector3::new(0.0, 0.0, 1e-3);
    assert!(!is_planar(&bent, 1e-6));
    assert!(is_planar(&bent, 1e-2));
    assert!(is_planar(&[Vector3::new(1.0, 2.0, 3.0); 6], 0.0));
}

// ---------------------------------------------------------------------------
// Exact lengths give the pose back to 1e-10.

/// Newton–Raphson from the guess `truth` offset by `(dp, da)` converges to
/// `truth` within 1e-10 with each of `formulations`.
fn recovers(
    base: Joints,
    platform: Joints,
    truth: &Pose,
    (dp, da): ([f64; 3], [f64; 3]),
    formulations: &[Formulation],
) -> Result<(), TestCaseError> {
    let problem = FkProblem::from_pose(base, platform, truth);
    let guess = perturbed(truth, dp, da);
    for &f in formulations {
        let r = solve(&problem, &guess, f, Method::Nr, &FkSettings::default()).expect("valid");
        prop_assert_eq!(r.status, FkStatus::Converged, "{}", f);
        let (dpos, dang) = pose_error(&r.pose, truth);
        prop_assert!(dpos <= 1e-10 && dang <= 1e-10, "{f}: {dpos:e} {dang:e}");
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, max_global_rejects: 100_000, ..ProptestConfig::default() })]

    #[test]
    fn recovers_random_poses_of_the_reference_design(truth in random_pose(), (dp, da) in offsets(1.0, 3.0)) {
        let (base, platform) = reference_design();
        prop_assume!(condition(&base, &platform, &truth) < 100.0);
        recovers(base, platform, &truth, (dp, da), &Formulation::ALL)?;
    }

    #[test]
    fn recovers_random_poses_of_planar_general_designs((base, platform) in random_design(false, false), truth in random_pose(), (dp, da) in offsets(1.0, 3.0)) {
        prop_assume!(well_shaped(&base, &platform));
        prop_assume!(condition(&base, &platform, &truth) < 100.0);
        recovers(base, platform, &truth, (dp, da), &Formulation::ALL)?;
    }

    #[test]
    fn recovers_random_poses_with_a_non_planar_base((base, platform) in random_design(true, false), truth in random_pose(), (dp, da) in offsets(1.0, 3.0)) {
        prop_assume!(well_shaped(&base, &platform));
        prop_assume!(condition(&base, &platform, &truth) < 100.0);
        recovers(base, platform, &truth, (dp, da), &Formulation::ALL)?;
    }

    #[test]
    fn recovers_random_poses_of_non_planar_designs_with_f1((base, platform) in random_design(true, true), truth in random_pose(), (dp, da) in offsets(1.0, 3.0)) {
        prop_assume!(condition(&base, &platform, &truth) < 100.0);
        recovers(base, platform, &truth, (dp, da), &[Formulation::F1, Formulation::F5])?;
    }
}

#[test]
fn fixed_length_struts_on_guideways_reduce_to_the_same_problem() {
    // Model 2 (paper §5): all struts have length l; the base joints are the
    // slider positions, here placed at distance l below-outwards of each
    // platform joint of the true pose.
    let l = 70.0;
    let platform = [-10.0, 10.0, 110.0, 130.0, 230.0, 250.0].map(|a| on_circle(10.0, a, -10.0));
    let truth = deg_pose(2.0, -3.0, 60.0, 4.0, -3.0, 6.0);
    let base: Joints = std::array::from_fn(|i| {
        let a = truth.apply(&platform[i]);
        let out = Vector3::new(a.x, a.y, 0.0).normalize();
        let tangent = Vector3::z().cross(&out) * if i % 2 == 0 { 1.0 } else { -1.0 };
        let dir = (out * 0.5 + tangent * 0.45 - Vector3::z() * 0.75).normalize();
        a + dir * l
    });
    assert!(condition(&base, &platform, &truth) < 1e3);
    let problem = FkProblem {
        base,
        platform,
        lengths: [l; 6],
    };
    let guess = perturbed(&truth, [0.5, 0.5, -0.5], [1.0, -1.0, 1.0]);
    let r = solve(
        &problem,
        &guess,
        Formulation::F1,
        Method::Nr,
        &FkSettings::default(),
    )
    .expect("valid");
    assert!(r.converged(), "{}", r.status);
    let (dpos, dang) = pose_error(&r.pose, &truth);
    assert!(dpos <= 1e-10 && dang <= 1e-10, "{dpos:e} {dang:e}");
    assert!(r.max_length_error <= 1e-10);
}

// ---------------------------------------------------------------------------
// Prepared path, names and input validation.

#[test]
fn prepared_solver_is_reusable_and_matches_the_one_shot_function() {
    let (base, platform) = reference_design();
    let mut p = Prepared::new(&base, &platform, Formulation::F3).expect("planar");
    assert_eq!(p.formulation(), Formulation::F3);
    assert!((p.scale() - 50.0).abs() < 1e-12);
    let elim = p.eliminated().expect("F3 eliminates three unknowns");
    assert_eq!(elim.len(), 3);
    assert!(elim.iter().all(|n| !n.ends_with("_z")), "{elim:?}");
    let guess = deg_pose(0.0, 0.0, 72.0, 0.0, 0.0, 0.0);
    assert_eq!(
        p.solve(&guess, Method::Nr, &FkSettings::default()),
        Err(FkError::LengthsNotSet)
    );
    for truth in [
        deg_pose(1.0, 2.0, 70.0, 3.0, 4.0, 5.0),
        deg_pose(-2.0, 1.0, 75.0, -5.0, 2.0, -8.0),
    ] {
        let lengths = strut_lengths(&base, &platform, &truth);
        p.set_lengths(&lengths).expect("valid");
        assert_eq!(p.lengths(), Some(&lengths));
        let a = p
            .solve(&guess, Method::Nr, &FkSettings::default())
            .expect("valid");
        let problem = FkProblem {
            base,
            platform,
            lengths,
        };
        let b = solve(
            &problem,
            &guess,
            Formulation::F3,
            Method::Nr,
            &FkSettings::default(),
        )
        .expect("valid");
        assert_eq!(a, b);
        assert!(a.converged() && pose_error(&a.pose, &truth).0 < 1e-11);
        assert!(p.objective_at(&truth).expect("ready") < 1e-28);
    }
    assert!(Prepared::new(&base, &platform, Formulation::F1)
        .expect("any")
        .eliminated()
        .is_none());
}

#[test]
fn invalid_inputs_are_errors() {
    let (base, platform) = reference_design();
    let pose = deg_pose(0.0, 0.0, 72.0, 0.0, 0.0, 0.0);
    let good = FkProblem::from_pose(base, platform, &pose);
    let s = FkSettings::default();

    let mut bad = good;
    bad.lengths[3] = f64::NAN;
    assert_eq!(
        solve(&bad, &pose, Formulation::F1, Method::Nr, &s),
        Err(FkError::NonFinite {
            what: "strut length",
            index: 3
        })
    );
    bad.lengths[3] = -1.0;
    assert!(matches!(
        solve(&bad, &pose, Formulation::F1, Method::Nr, &s),
        Err(FkError::NegativeLength { index: 3, .. })
    ));
    let mut bad = good;
    bad.base[2].y = f64::INFINITY;
    assert_eq!(
        solve(&bad, &pose, Formulation::F3, Method::Nr, &s),
        Err(FkError::NonFinite {
            what: "base joint",
            index: 2
        })
    );
    let nan_guess = Pose {
        t: Vector3::new(f64::NAN, 0.0, 0.0),
        r: Matrix3::identity(),
    };
    assert!(matches!(
        solve(&good, &nan_guess, Formulation::F5, Method::Nr, &s),
        Err(FkError::NonFinite { what: "guess", .. })
    ));
    // Joints 0, 1, 2 collinear: F2 takes another triple; with every
    // platform joint on one line no triple works.
    let mut collinear = good;
    collinear.platform[2] = (platform[0] + platform[1]) * 0.5;
    assert!(solve(&collinear, &pose, Formulation::F2, Method::Nr, &s).is_ok());
    for i in 2..6 {
        collinear.platform[i] = platform[0] + (platform[1] - platform[0]) * (i as f64 * 0.3);
    }
    assert!(matches!(
        solve(&collinear, &pose, Formulation::F2, Method::Nr, &s),
        Err(FkError::DegenerateGeometry(_))
    ));
    let bad_settings = FkSettings {
        refresh_ratio: 0.0,
        ..FkSettings::default()
    };
    assert!(matches!(
        solve(
            &good,
            &pose,
            Formulation::F1,
            Method::NrConst,
            &bad_settings
        ),
        Err(FkError::InvalidSettings(_))
    ));
}

#[test]
fn names_round_trip() {
    for f in Formulation::ALL {
        assert_eq!(f.to_string().parse::<Formulation>(), Ok(f));
    }
    for m in Method::ALL {
        assert_eq!(m.to_string().parse::<Method>(), Ok(m));
    }
    let names: Vec<String> = Method::ALL.iter().map(|m| m.to_string()).collect();
    assert_eq!(
        names,
        [
            "nr",
            "nr-const",
            "powell",
            "hooke-jeeves",
            "steepest",
            "dfp"
        ]
    );
    assert_eq!("F3".parse::<Formulation>(), Ok(Formulation::F3));
    assert!(matches!(
        "f4".parse::<Formulation>(),
        Err(FkError::UnknownFormulation(_))
    ));
    assert!(matches!(
        "newton".parse::<Method>(),
        Err(FkError::UnknownMethod(_))
    ));

    use serde::de::{value::Error, IntoDeserializer};
    use serde::Deserialize;
    let f = Formulation::deserialize(IntoDeserializer::<Error>::into_deserializer("f5"))
        .expect("lowercase");
    assert_eq!(f, Formulation::F5);
    let m = Method::deserialize(IntoDeserializer::<Error>::into_deserializer("hooke-jeeves"))
        .expect("kebab");
    assert_eq!(m, Method::HookeJeeves);
}

#[test]
fn default_settings_are_the_newton_settings_and_valid() {
    assert_eq!(FkSettings::default(), FkSettings::for_method(Method::Nr));
    for m in Method::ALL {
        FkSettings::for_method(m)
            .validate()
            .expect("valid defaults");
    }
}
