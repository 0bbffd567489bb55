//! Integration tests of `fk_all::solve_all`: recovery of known poses,
//! generic solution counts, degenerate designs and published instances.

use nalgebra::Vector3;
use proptest::prelude::*;
use stewart::fk::strut_lengths;
use stewart::fk_all::{
    generic_complex_counts, max_length_error, solve_all, start_system_info, AllSolutions,
    FkAllError, HomotopyOptions, Method, PreparedDesign, GENERIC_COUNT,
};
use stewart::pose::{rot_rpy, rotation_distance, Pose};
use stewart::rng::SplitMix64;

/// Random design (planar: all joints in z = 0) and a random pose above the base.
fn random_instance(seed: u64, planar: bool) -> ([Vector3<f64>; 6], [Vector3<f64>; 6], Pose) {
    let mut rng = SplitMix64::new(seed);
    let mut pt = |r: f64| {
        let z = if planar {
            0.0
        } else {
            rng.range(-0.3, 0.3) * r
        };
        Vector3::new(rng.range(-r, r), rng.range(-r, r), z)
    };
    let b: [Vector3<f64>; 6] = std::array::from_fn(|_| pt(1.0));
    let p: [Vector3<f64>; 6] = std::array::from_fn(|_| pt(0.6));
    let t = Vector3::new(
        rng.range(-0.2, 0.2),
        rng.range(-0.2, 0.2),
        rng.range(0.8, 1.4),
    );
    let r = rot_rpy(
        rng.range(-0.4, 0.4),
        rng.range(-0.4, 0.4),
        rng.range(-0.8, 0.8),
    );
    (b, p, Pose { t, r })
}

fn check_solutions(b: &[Vector3<f64>; 6], p: &[Vector3<f64>; 6], q: &[f64; 6], res: &AllSolutions) {
    assert_eq!(res.real, res.solutions.len());
    for a in &res.solutions {
        let e = max_length_error(b, p, q, &a.pose);
        assert!(e <= 1e-10, "length error {e:e}");
        assert!(a.max_length_error <= 1e-10);
        let o = a.pose.r.transpose() * a.pose.r - nalgebra::Matrix3::identity();
        assert!(o.abs().max() < 1e-12);
    }
    for (i, a) in res.solutions.iter().enumerate() {
        for c in &res.solutions[..i] {
            let d = (a.pose.t - c.pose.t).norm() + rotation_distance(&a.pose.r, &c.pose.r);
            assert!(d > 1e-6, "duplicate solutions");
        }
    }
}

fn contains(res: &AllSolutions, pose: &Pose, tol: f64) -> bool {
    res.solutions
        .iter()
        .any(|a| (a.pose.t - pose.t).norm() < tol && rotation_distance(&a.pose.r, &pose.r) < tol)
}

#[test]
fn start_system_has_forty_solutions() {
    let (n, runs) = start_system_info().unwrap();
    assert_eq!(n, GENERIC_COUNT);
    assert!(runs >= 1);
}

#[test]
fn generic_complex_instances_have_forty_solutions_with_both_homotopies() {
    for seed in [11u64, 12] {
        let ph = generic_complex_counts(seed, Method::Parameter).unwrap();
        assert_eq!((ph.paths, ph.finite, ph.failed), (40, 40, 0), "{ph:?}");
        let td = generic_complex_counts(seed, Method::TotalDegree).unwrap();
        assert_eq!(td.paths, 128);
        assert_eq!(td.finite, ph.finite, "{td:?}");
        assert_eq!(td.finite + td.singular + td.at_infinity + td.failed, 128);
    }
}

#[test]
fn known_pose_is_recovered_general_designs() {
    for seed in 1..=4u64 {
        let (b, p, pose) = random_instance(seed, false);
        let q = strut_lengths(&b, &p, &pose);
        let res = solve_all(&b, &p, &q, &HomotopyOptions::default()).unwrap();
        assert_eq!(res.finite, 40, "seed {seed}: {res:?}");
        assert!(!res.deficient && !res.degenerate);
        assert!(
            res.real >= 1 && res.real & 1 == 0,
            "seed {seed}: real {}",
            res.real
        );
        assert!(contains(&res, &pose, 1e-8), "seed {seed}");
        check_solutions(&b, &p, &q, &res);
    }
}

#[test]
fn known_pose_is_recovered_planar_designs() {
    for seed in 21..=23u64 {
        let (b, p, pose) = random_instance(seed, true);
        let q = strut_lengths(&b, &p, &pose);
        let res = solve_all(&b, &p, &q, &HomotopyOptions::default()).unwrap();
        assert_eq!(res.finite, 40, "seed {seed}: {res:?}");
        assert!(contains(&res, &pose, 1e-8), "seed {seed}");
        // Planar base: the mirror image in the base plane is a solution too.
        let m = nalgebra::Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
        let mirror = Pose {
            t: m * pose.t,
            r: m * pose.r * m,
        };
        assert!(contains(&res, &mirror, 1e-8), "seed {seed}: mirror");
        check_solutions(&b, &p, &q, &res);
    }
}

#[test]
fn total_degree_agrees_with_parameter_homotopy_on_a_real_instance() {
    let (b, p, pose) = random_instance(5, false);
    let q = strut_lengths(&b, &p, &pose);
    let ph = solve_all(&b, &p, &q, &HomotopyOptions::default()).unwrap();
    let td = solve_all(
        &b,
        &p,
        &q,
        &HomotopyOptions {
            method: Method::TotalDegree,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!((td.paths, td.finite, td.at_infinity), (128, 40, 88));
    assert_eq!(td.real, ph.real);
    for a in &ph.solutions {
        assert!(contains(&td, &a.pose, 1e-8));
    }
}

/// P. Dietmaier, "The Stewart–Gough platform of general geometry can have
/// 40 real postures", ARK 1998 (data as rounded to six decimals in the
/// literature).
#[test]
fn dietmaier_instance_has_forty_real_postures() {
    let v = |a: [f64; 3]| Vector3::new(a[0], a[1], a[2]);
    let b = [
        [0.0, 0.0, 0.0],
        [1.107915, 0.0, 0.0],
        [0.549094, 0.756063, 0.0],
        [0.735077, -0.223935, 0.525991],
        [0.514188, -0.526063, -0.368418],
        [0.590473, 0.094733, -0.205018],
    ]
    .map(v);
    let p = [
        [0.0, 0.0, 0.0],
        [0.542805, 0.0, 0.0],
        [0.956919, -0.528915, 0.0],
        [0.665885, -0.353482, 1.402538],
        [0.478359, 1.158742, 0.107672],
        [-0.137087, -0.235121, 0.353913],
    ]
    .map(v);
    let q = [1.0, 0.645275, 1.086284, 1.503439, 1.281933, 0.771071];
    for method in [Method::Lengths, Method::Parameter, Method::TotalDegree] {
        let res = solve_all(
            &b,
            &p,
            &q,
            &HomotopyOptions {
                method,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(
            (res.finite, res.real),
            (40, 40),
            "{method:?}: {:?}",
            res.notes
        );
        check_solutions(&b, &p, &q, &res);
    }
}

/// 3-6 platform (platform joints coincide in pairs): 16 assembly modes
/// (e.g. Nanua, Waldron & Murthy 1990); the other paths go to infinity.
#[test]
fn three_six_platform_has_sixteen_solutions() {
    for seed in [31u64, 32] {
        let (b, p, pose) = random_instance(seed, false);
        let p36 = [p[0], p[0], p[2], p[2], p[4], p[4]];
        let q = strut_lengths(&b, &p36, &pose);
        // The length homotopy tracks only the design's 16 paths; the
        // parameter homotopy tracks 40, of which 24 go to infinity.
        for (method, paths, at_infinity) in [(Method::Lengths, 16, 0), (Method::Parameter, 40, 24)]
        {
            let opts = HomotopyOptions {
                method,
                ..Default::default()
            };
            let res = solve_all(&b, &p36, &q, &opts).unwrap();
            assert_eq!(res.finite, 16, "{:?}", res.notes);
            assert_eq!((res.paths, res.at_infinity), (paths, at_infinity));
            assert!(res.deficient && !res.degenerate);
            assert!(contains(&res, &pose, 1e-8));
            check_solutions(&b, &p36, &q, &res);
        }
    }
}

/// Platform congruent to the base, all struts equal: pure translations on a
/// sphere (self-motion). Must be flagged, not answered with isolated poses.
#[test]
fn parallel_strut_design_is_flagged_degenerate() {
    let (b, _, _) = random_instance(41, false);
    for method in [Method::Lengths, Method::Parameter, Method::TotalDegree] {
        let res = solve_all(
            &b,
            &b,
            &[1.0; 6],
            &HomotopyOptions {
                method,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(res.degenerate, "{method:?}: {:?}", res.notes);
        assert!(res.deficient);
        assert!(res.solutions.is_empty());
    }
}

#[test]
fn bad_input_is_rejected() {
    let (b, p, pose) = random_instance(1, false);
    let mut q = strut_lengths(&b, &p, &pose);
    q[2] = -1.0;
    let o = HomotopyOptions::default();
    assert_eq!(
        solve_all(&b, &p, &q, &o),
        Err(FkAllError::NegativeLength(2))
    );
    q[2] = f64::NAN;
    assert_eq!(solve_all(&b, &p, &q, &o), Err(FkAllError::NonFinite));
    let z = [Vector3::zeros(); 6];
    assert_eq!(
        solve_all(&z, &z, &[1.0; 6], &o),
        Err(FkAllError::CoincidentJoints)
    );
}

/// The length homotopy of a prepared design (one preparation, several
/// length sets, from poses and random) finds exactly the solutions of the
/// generic parameter homotopy, for general and planar designs, without
/// falling back.
#[test]
fn length_homotopy_agrees_with_parameter_homotopy() {
    let ph = HomotopyOptions {
        method: Method::Parameter,
        ..Default::default()
    };
    for seed in 61..=66u64 {
        let (b, p, _) = random_instance(seed, seed % 2 == 0);
        let design = PreparedDesign::new(&b, &p).unwrap();
        assert_eq!(design.start_solutions(), Some(GENERIC_COUNT), "seed {seed}");
        for k in 0..4u64 {
            let (_, _, pose) = random_instance(1000 * seed + k, false);
            // Three length sets of known poses, one of random lengths.
            let q = if k < 3 {
                strut_lengths(&b, &p, &pose)
            } else {
                let mut rng = SplitMix64::new(seed);
                std::array::from_fn(|_| rng.range(0.5, 2.0))
            };
            let lh = design.solve(&q, &HomotopyOptions::default()).unwrap();
            assert!(lh.notes.is_empty(), "seed {seed}/{k}: {:?}", lh.notes);
            assert_eq!((lh.paths, lh.finite, lh.failed), (40, 40, 0));
            let gen = solve_all(&b, &p, &q, &ph).unwrap();
            assert_eq!(lh.real, gen.real, "seed {seed}/{k}");
            for a in &gen.solutions {
                assert!(contains(&lh, &a.pose, 1e-8), "seed {seed}/{k}");
            }
            assert!(k == 3 || contains(&lh, &pose, 1e-8));
            check_solutions(&b, &p, &q, &lh);
        }
    }
}

/// `solve_all` keeps prepared designs: a second call gives the same answer.
#[test]
fn cached_design_gives_the_same_answer() {
    let (b, p, pose) = random_instance(71, false);
    let q = strut_lengths(&b, &p, &pose);
    let o = HomotopyOptions::default();
    let first = solve_all(&b, &p, &q, &o).unwrap();
    let again = solve_all(&b, &p, &q, &o).unwrap();
    let fresh = PreparedDesign::new(&b, &p).unwrap().solve(&q, &o).unwrap();
    assert_eq!(first, again);
    assert_eq!(first, fresh);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]
    #[test]
    fn random_instances_recover_their_pose(seed in 100u64..100_000) {
        let (b, p, pose) = random_instance(seed, seed % 2 == 0);
        let q = strut_lengths(&b, &p, &pose);
        let res = solve_all(&b, &p, &q, &HomotopyOptions::default()).unwrap();
        prop_assert!(contains(&res, &pose, 1e-8));
        for a in &res.solutions {
            prop_assert!(max_length_error(&b, &p, &q, &a.pose) <= 1e-10);
        }
    }
}
