//! Tracking in dynamic conditions (paper §4): movements A and B (eq. 11,
//! 12), the eq. 15 predictors, the acceleration test, the tracking design's
//! limits, trajectory input and the error window of Fig. 2–5.

use nalgebra::Vector3;
use proptest::prelude::*;
use stewart::constraints::distance::segment_distance;
use stewart::fk::{strut_lengths, FkError, Formulation, Method};
use stewart::pose::PoseDeg;
use stewart::track::{
    check_limits, conditioning, movement_a, parse_trajectory_csv, run, tracking_design,
    window_samples, windowed_max, DesignParams, Predictor, TrackConfig, TrackError, TrackSummary,
    Trajectory, DEFAULT_PERIOD_S, PLOT_WINDOW_S,
};

const NAMES: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];

fn worst(s: &TrackSummary) -> f64 {
    s.max_error.iter().copied().fold(0.0, f64::max)
}

fn describe(label: &str, s: &TrackSummary) {
    eprintln!(
        "{label}: {} samples, {} converged, max error {:.2e} (x {:.1e} y {:.1e} z {:.1e} roll {:.1e}° pitch {:.1e}° yaw {:.1e}°), \
         iterations mean {:.2} max {}, solve median {} ns p99 {} ns, branch switches {}, off-branch samples {}",
        s.samples,
        s.converged,
        worst(s),
        s.max_error[0],
        s.max_error[1],
        s.max_error[2],
        s.max_error[3],
        s.max_error[4],
        s.max_error[5],
        s.mean_iterations,
        s.max_iterations,
        s.median_solve_ns,
        s.p99_solve_ns,
        s.branch_switches,
        s.off_branch_samples
    );
    for w in &s.switches {
        eprintln!(
            "    switch at t = {:.3} s: true {:?}, solved {:?}",
            w.t, w.true_pose, w.solved_pose
        );
    }
}

fn run_on_design(cfg: &TrackConfig) -> TrackSummary {
    let (base, platform, _) = tracking_design();
    let (samples, summary) = run(&base, &platform, cfg).expect("valid run");
    assert_eq!(samples.len(), summary.samples);
    summary
}

#[test]
fn movement_a_nr_f3_without_predictor_is_exact_to_1e_12() {
    let cfg = TrackConfig::new(Trajectory::a());
    assert_eq!(cfg.sample_count().expect("valid"), 2000);
    let s = run_on_design(&cfg);
    describe("A, NR+F3, no predictor, k = 1", &s);
    assert_eq!(s.samples, 2000);
    assert_eq!(s.converged, s.samples);
    for (k, e) in s.max_error.iter().enumerate() {
        assert!(*e <= 1e-12, "{}: max error {e:e}", NAMES[k]);
    }
    assert_eq!(s.branch_switches, 0);
}

#[test]
fn movement_b_with_each_predictor_stays_on_the_true_branch() {
    for predictor in Predictor::EQ15 {
        for k in [1.0, 2.0, 4.0] {
            let cfg = TrackConfig::new(Trajectory::b())
                .with_predictor(predictor)
                .with_speed(k);
            let s = run_on_design(&cfg);
            describe(&format!("B, {predictor}, k = {k}"), &s);
            assert_eq!(s.branch_switches, 0, "{predictor} k = {k}");
            assert_eq!(s.off_branch_samples, 0, "{predictor} k = {k}");
            assert_eq!(s.converged, s.samples, "{predictor} k = {k}");
            for (c, e) in s.max_error.iter().enumerate() {
                assert!(*e <= 1e-11, "{predictor} k = {k}: {} error {e:e}", NAMES[c]);
            }
        }
    }
}

#[test]
fn movement_b_without_predictor_is_recorded() {
    // The paper (Fig. 5) sees the solver follow an equivalent trajectory
    // at random; whether that happens depends on the design. Recorded, not
    // asserted.
    for k in [1.0, 2.0, 4.0, 8.0] {
        let s = run_on_design(&TrackConfig::new(Trajectory::b()).with_speed(k));
        describe(&format!("B, no predictor, k = {k}"), &s);
    }
}

/// The paper's Fig. 5 on a conventional, badly conditioned design (tool
/// above the platform joints, joints beyond any realistic cone along B):
/// without a predictor the solver follows an equivalent trajectory, with
/// the linear predictor it does not. Checks the branch bookkeeping.
#[test]
fn equivalent_trajectories_are_detected_on_a_conventional_design() {
    let conventional = DesignParams {
        r1: 6.0,
        r2: 3.0,
        phi_deg: 20.0,
        theta_deg: 60.0,
        lmin: 4.5,
        lmax: 13.8,
        psi_deg: 90.0,
        l_tool: 2.0,
    };
    let (base, platform) = conventional.joints();
    let cfg = TrackConfig::new(Trajectory::b());
    let (samples, s) = run(&base, &platform, &cfg).expect("runs");
    describe("conventional design, B, no predictor, k = 1", &s);
    assert!(s.branch_switches >= 1);
    assert_eq!(s.switches.len(), s.branch_switches);
    assert!(s.off_branch_samples >= s.branch_switches);
    for sample in samples.iter().filter(|x| x.off_branch) {
        assert!(sample.objective <= cfg.settings.tol);
        assert!(sample.error.iter().any(|e| *e > 1e-6));
    }
    for w in &s.switches {
        let at = samples.iter().find(|x| x.t == w.t).expect("switch sample");
        assert!(at.off_branch);
        let (a, b) = (w.true_pose.to_array(), w.solved_pose.to_array());
        assert!(a.iter().zip(&b).any(|(u, v)| (u - v).abs() > 1e-6));
    }
    let (_, s) = run(
        &base,
        &platform,
        &cfg.clone().with_predictor(Predictor::Linear),
    )
    .expect("runs");
    describe("conventional design, B, linear predictor, k = 1", &s);
    assert_eq!(s.branch_switches, 0);
}

#[test]
fn acceleration_by_8_with_each_predictor_runs() {
    for predictor in Predictor::ALL {
        let s = run_on_design(
            &TrackConfig::new(Trajectory::b())
                .with_predictor(predictor)
                .with_speed(8.0),
        );
        describe(&format!("B, {predictor}, k = 8"), &s);
        assert_eq!(s.samples, 250);
    }
}

#[test]
fn both_movements_stay_within_the_design_limits() {
    let (base, platform, p) = tracking_design();
    assert_eq!((base, platform), p.joints());
    assert!(p.psi_deg <= 60.0 && p.lmax / p.lmin <= 2.5);
    assert!(stewart::fk::is_planar(&base, 1e-12) && stewart::fk::is_planar(&platform, 1e-12));
    let limits = p.limits().expect("valid design");
    for traj in [Trajectory::a(), Trajectory::b()] {
        let rep = check_limits(&limits, traj.timed_poses(1.0, DEFAULT_PERIOD_S));
        let cond = traj
            .timed_poses(1.0, DEFAULT_PERIOD_S)
            .map(|(_, q)| conditioning(&base, &platform, &q.to_pose()))
            .fold(f64::INFINITY, f64::min);
        eprintln!(
            "{}: {} samples, struts {:.3} (strut {} at t = {:.3}) .. {:.3} (strut {} at t = {:.3}) in [{}, {}], \
             base joint ≤ {:.2}° (t = {:.3}), platform joint ≤ {:.2}° (t = {:.3}), ψ = {}°, \
             margins {:.3} length, {:.2}°, min conditioning {cond:.4}",
            traj.name(),
            rep.samples,
            rep.min_length.value,
            rep.min_length.strut,
            rep.min_length.t,
            rep.max_length.value,
            rep.max_length.strut,
            rep.max_length.t,
            p.lmin,
            p.lmax,
            rep.max_base_angle_deg.value,
            rep.max_base_angle_deg.t,
            rep.max_platform_angle_deg.value,
            rep.max_platform_angle_deg.t,
            p.psi_deg,
            rep.length_margin,
            rep.joint_margin_deg,
        );
        // Struts must not cross (paper §6, third constraint); printed, with
        // the clearance left for strut thickness.
        let mut clearance = (f64::INFINITY, 0, 0, 0.0);
        for (t, q) in traj.timed_poses(1.0, DEFAULT_PERIOD_S) {
            let pose = q.to_pose();
            let top = platform.map(|a| pose.apply(&a));
            for i in 0..6 {
                for j in i + 1..6 {
                    let d = segment_distance(&base[i], &top[i], &base[j], &top[j]);
                    if d < clearance.0 {
                        clearance = (d, i + 1, j + 1, t);
                    }
                }
            }
        }
        eprintln!(
            "{}: smallest strut-strut distance {:.3} (struts {} and {}, t = {:.3})",
            traj.name(),
            clearance.0,
            clearance.1,
            clearance.2,
            clearance.3
        );
        assert!(clearance.0 > 0.5);
        assert_eq!(rep.samples, 2001);
        assert!(rep.within(), "{}: {rep:?}", traj.name());
        assert!(rep.length_margin >= 0.3, "{}: {rep:?}", traj.name());
        assert!(rep.joint_margin_deg >= 5.0, "{}: {rep:?}", traj.name());
    }
}

#[test]
fn limit_checker_reports_violations() {
    let (_, _, p) = tracking_design();
    let tight = DesignParams {
        lmax: 20.0,
        psi_deg: 30.0,
        ..p
    };
    let rep = check_limits(
        &tight.limits().expect("valid"),
        Trajectory::b().timed_poses(1.0, DEFAULT_PERIOD_S),
    );
    assert!(!rep.within());
    assert!(rep.length_violations > 0 && rep.joint_violations > 0);
    assert!(rep.length_margin < 0.0 && rep.joint_margin_deg < 0.0);
    assert!(rep.first_violation.is_some());
    let bad = DesignParams { lmin: -1.0, ..p };
    assert!(matches!(
        bad.limits(),
        Err(TrackError::InvalidDesign { field: "lmin", .. })
    ));
}

/// The paper's Table 1 machine (radius 50 base) with movement A raised to
/// its home height: the run works on any planar design, and F1 on a
/// non-planar one.
#[test]
fn tracking_works_on_other_designs() {
    let on = |r: f64, deg: f64, z: f64| {
        let a = f64::to_radians(deg);
        Vector3::new(r * a.cos(), r * a.sin(), z)
    };
    let base = [-15.0, 15.0, 105.0, 135.0, 225.0, 255.0].map(|a| on(50.0, a, 0.0));
    let mut platform = [-45.0, 45.0, 75.0, 165.0, 195.0, 285.0].map(|a| on(25.0, a, -10.0));
    let raised: Vec<(f64, PoseDeg)> = (0..=400)
        .map(|k| {
            let t = 0.01 * k as f64;
            let p = movement_a(t);
            (t, PoseDeg { z: p.z + 65.0, ..p })
        })
        .collect();
    let traj = Trajectory::from_samples(raised).expect("valid samples");
    let (_, s) = run(&base, &platform, &TrackConfig::new(traj.clone())).expect("runs");
    describe("Table 1 machine, raised A, F3", &s);
    assert_eq!(s.converged, s.samples);
    assert!(worst(&s) <= 1e-10);

    platform[3].z += 0.5;
    assert!(matches!(
        run(&base, &platform, &TrackConfig::new(traj.clone())),
        Err(TrackError::Fk(FkError::NonPlanarPlatform { .. }))
    ));
    let f1 = TrackConfig::new(traj).with_solver(Formulation::F1, Method::Nr);
    let (_, s) = run(&base, &platform, &f1).expect("runs");
    describe("Table 1 machine, non-planar platform, raised A, F1", &s);
    assert_eq!(s.converged, s.samples);
    assert!(worst(&s) <= 1e-9);
}

#[test]
fn invalid_settings_are_errors() {
    let (base, platform, _) = tracking_design();
    for speed in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let cfg = TrackConfig::new(Trajectory::a()).with_speed(speed);
        assert!(matches!(
            run(&base, &platform, &cfg),
            Err(TrackError::InvalidConfig { field: "speed", .. })
        ));
    }
    let mut cfg = TrackConfig::new(Trajectory::a());
    cfg.period_s = 0.0;
    assert!(matches!(
        run(&base, &platform, &cfg),
        Err(TrackError::InvalidConfig {
            field: "period_s",
            ..
        })
    ));
    let mut cfg = TrackConfig::new(Trajectory::a());
    cfg.settings.tol = -1.0;
    assert!(matches!(
        run(&base, &platform, &cfg),
        Err(TrackError::Fk(FkError::InvalidSettings(_)))
    ));
}

#[test]
fn speed_factor_compresses_time() {
    let traj = Trajectory::b();
    for k in [1.0, 2.0, 4.0, 8.0] {
        let poses: Vec<_> = traj.timed_poses(k, DEFAULT_PERIOD_S).collect();
        assert_eq!(poses.len(), (2000.0 / k) as usize + 1);
        let (t_end, last) = poses[poses.len() - 1];
        assert!((t_end - 4.0 / k).abs() < 1e-12);
        assert_eq!(last, traj.pose_at(4.0));
    }
}

#[test]
fn sampled_movement_a_tracks_like_movement_a() {
    let samples: Vec<_> = Trajectory::a().timed_poses(1.0, 0.01).collect();
    let traj = Trajectory::from_samples(samples).expect("valid");
    assert_eq!(traj.duration(), 4.0);
    // Linear interpolation between 10 ms samples.
    let mid = traj.pose_at(0.005);
    let (a, b) = (movement_a(0.0).to_array(), movement_a(0.01).to_array());
    for (k, v) in mid.to_array().iter().enumerate() {
        assert!((v - 0.5 * (a[k] + b[k])).abs() < 1e-12);
    }
    assert_eq!(traj.pose_at(-1.0), movement_a(0.0));
    let s = run_on_design(&TrackConfig::new(traj).with_predictor(Predictor::Linear));
    assert_eq!(s.samples, 2000);
    assert!(worst(&s) <= 1e-12);
}

#[test]
fn from_samples_names_the_bad_sample_and_field() {
    let p = PoseDeg {
        z: 14.0,
        ..Default::default()
    };
    assert!(matches!(
        Trajectory::from_samples(vec![(0.0, p)]),
        Err(TrackError::TooFewSamples(1))
    ));
    let nan_roll = PoseDeg {
        roll: f64::NAN,
        ..p
    };
    match Trajectory::from_samples(vec![(0.0, p), (1.0, p), (2.0, nan_roll)]) {
        Err(TrackError::InvalidSample { index, field, .. }) => {
            assert_eq!((index, field), (2, "roll"))
        }
        other => panic!("{other:?}"),
    }
    match Trajectory::from_samples(vec![(0.0, p), (1.0, p), (1.0, p)]) {
        Err(e @ TrackError::InvalidSample { .. }) => {
            assert!(matches!(
                e,
                TrackError::InvalidSample {
                    index: 2,
                    field: "t",
                    ..
                }
            ));
            assert!(e.to_string().contains("sample 2, field t"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    match Trajectory::from_samples(vec![(f64::INFINITY, p), (1.0, p)]) {
        Err(TrackError::InvalidSample { index, field, .. }) => {
            assert_eq!((index, field), (0, "t"))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn csv_trajectory_parses() {
    let text = "# a user trajectory\n\
                t, x, y, z, roll, pitch, yaw\n\
                0, 0, 0, 14, 0, 0, 0\n\
                1.0, 1, -0.5, 14, 10, 0, -20\r\n\
                \n\
                2, 2, -1, 15, 20, 5, -40\n";
    let traj = parse_trajectory_csv(text).expect("valid CSV");
    assert_eq!(traj.samples().map(<[_]>::len), Some(3));
    assert_eq!((traj.start_time(), traj.end_time()), (0.0, 2.0));
    let p = traj.pose_at(0.5);
    assert_eq!(p.to_array(), [0.5, -0.25, 14.0, 5.0, 0.0, -10.0], "{p:?}");
    let p = traj.pose_at(1.5);
    assert_eq!(p.to_array(), [1.5, -0.75, 14.5, 15.0, 2.5, -30.0]);

    // Columns in another order.
    let shuffled = "yaw,t,x,y,z,roll,pitch\n-5,0,0,0,14,0,1\n5,2,1,0,14,0,1\n";
    let traj = parse_trajectory_csv(shuffled).expect("valid CSV");
    let p = traj.pose_at(1.0);
    assert_eq!(p.to_array(), [0.5, 0.0, 14.0, 0.0, 1.0, 0.0]);
}

#[test]
fn csv_errors_name_line_and_column() {
    let header = "t,x,y,z,roll,pitch,yaw\n";
    let row = "0,0,0,14,0,0,0\n";
    let cases: Vec<(String, usize, usize, &str)> = vec![
        (String::new(), 1, 1, "header"),
        ("t,x,y,z,roll,pitch,jaw\n".to_string() + row, 1, 7, "jaw"),
        ("t,x,y,z,roll,pitch\n".to_string(), 1, 7, "yaw"),
        ("t,x,y,z,roll,pitch,yaw,x\n".to_string(), 1, 8, "twice"),
        (format!("{header}{row}1,0,0,14,0,abc,0\n"), 3, 6, "pitch"),
        (format!("{header}{row}1,0,0,14,0,0\n"), 3, 7, "yaw"),
        (format!("{header}{row}1,0,0,14,0,0,0,9\n"), 3, 8, "extra"),
        (format!("{header}{row}1,0,0,14,NaN,0,0\n"), 3, 5, "roll"),
        (
            format!("{header}{row}# note\n0,0,0,14,0,0,0\n"),
            4,
            1,
            "previous",
        ),
        (format!("{header}{row}"), 2, 1, "at least 2"),
        (
            format!("{header}{row}2,0,0,14,0,0,0\n1,0,0,14,0,0,0\n"),
            4,
            1,
            "t:",
        ),
    ];
    for (text, line, column, needle) in cases {
        match parse_trajectory_csv(&text) {
            Err(e @ TrackError::Csv { .. }) => {
                let TrackError::Csv {
                    line: l,
                    column: c,
                    ref message,
                } = e
                else {
                    unreachable!()
                };
                assert_eq!((l, c), (line, column), "{text:?}: {e}");
                assert!(message.contains(needle), "{text:?}: {e}");
                assert!(
                    e.to_string()
                        .starts_with(&format!("line {line}, column {column}:")),
                    "{e}"
                );
            }
            other => panic!("{text:?}: {other:?}"),
        }
    }
}

#[test]
fn windowed_max_by_hand() {
    let e = |a: f64, b: f64| [a, b, 0.0, 0.0, 0.0, a + b];
    let errors = [
        e(1.0, 0.0),
        e(3.0, 0.5),
        e(2.0, 0.0),
        e(0.0, 4.0),
        e(0.0, 0.0),
    ];
    let w2 = windowed_max(&errors, 2);
    let col = |w: &[[f64; 6]], c: usize| w.iter().map(|r| r[c]).collect::<Vec<_>>();
    assert_eq!(col(&w2, 0), [1.0, 3.0, 3.0, 2.0, 0.0]);
    assert_eq!(col(&w2, 1), [0.0, 0.5, 0.5, 4.0, 4.0]);
    assert_eq!(col(&w2, 5), [1.0, 3.5, 3.5, 4.0, 4.0]);
    let w3 = windowed_max(&errors, 3);
    assert_eq!(col(&w3, 0), [1.0, 3.0, 3.0, 3.0, 2.0]);
    assert_eq!(windowed_max(&errors, 1), errors.to_vec());
    assert_eq!(windowed_max(&errors, 0), errors.to_vec());
    assert_eq!(
        col(&windowed_max(&errors, 100), 1),
        [0.0, 0.5, 0.5, 4.0, 4.0]
    );
    assert!(windowed_max(&[], 5).is_empty());
    let with_nan = [e(1.0, 0.0), e(f64::NAN, 0.0), e(0.0, 0.0)];
    assert_eq!(
        col(&windowed_max(&with_nan, 2), 0),
        [1.0, f64::INFINITY, f64::INFINITY]
    );
    assert_eq!(window_samples(PLOT_WINDOW_S, DEFAULT_PERIOD_S), 50);
    assert_eq!(window_samples(0.0, DEFAULT_PERIOD_S), 1);
}

#[test]
fn predictor_names() {
    use serde::de::{value::Error, IntoDeserializer};
    use serde::Deserialize;
    for (p, name) in Predictor::ALL
        .into_iter()
        .zip(["none", "linear", "damped", "midpoint"])
    {
        assert_eq!(p.to_string(), name);
        assert_eq!(name.parse::<Predictor>().expect("known"), p);
        assert_eq!(name.to_uppercase().parse::<Predictor>().expect("known"), p);
        let de: serde::de::value::StrDeserializer<'_, Error> = name.into_deserializer();
        assert_eq!(Predictor::deserialize(de).expect("known"), p);
    }
    assert!(matches!(
        "quadratic".parse::<Predictor>(),
        Err(TrackError::UnknownPredictor(_))
    ));
}

#[test]
fn predictors_follow_eq_15() {
    let (p0, p1, p2) = ([3.0; 6], [2.0; 6], [0.0; 6]);
    assert_eq!(Predictor::None.extrapolate(&p0, &p1, &p2, 3), [3.0; 6]);
    assert_eq!(Predictor::Linear.extrapolate(&p0, &p1, &p2, 3), [4.0; 6]);
    assert_eq!(Predictor::Damped.extrapolate(&p0, &p1, &p2, 3), [4.5; 6]);
    // T1 = 2.5, T2 = 1, X0 = 6.25 − 1.5.
    assert_eq!(Predictor::Midpoint.extrapolate(&p0, &p1, &p2, 3), [4.75; 6]);
    // Not enough history: the previous solution.
    assert_eq!(Predictor::Linear.extrapolate(&p0, &p1, &p2, 1), p0);
    assert_eq!(Predictor::Midpoint.extrapolate(&p0, &p1, &p2, 2), p0);
}

#[test]
fn strut_lengths_of_the_design_at_home_are_mid_stroke() {
    let (base, platform, p) = tracking_design();
    let limits = p.limits().expect("valid");
    for q in strut_lengths(&base, &platform, &limits.home) {
        assert!((q - 0.5 * (p.lmin + p.lmax)).abs() < 1e-12);
    }
    for s in limits.strut_state(&limits.home) {
        assert!(s.base_angle_deg.abs() < 1e-6 && s.platform_angle_deg.abs() < 1e-6);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn windowed_max_matches_brute_force(
        errors in prop::collection::vec(prop::array::uniform6(0.0f64..1.0), 0..60),
        w in 0usize..20,
    ) {
        let fast = windowed_max(&errors, w);
        let w = w.max(1);
        for i in 0..errors.len() {
            for c in 0..6 {
                let lo = (i + 1).saturating_sub(w);
                let m = errors[lo..=i].iter().map(|r| r[c]).fold(0.0, f64::max);
                prop_assert_eq!(fast[i][c], m);
            }
        }
    }
}

/// The grid search behind the tracking design (see the design module's
/// documentation). Ignored by default: it prints the tables when run on
/// its own.
#[test]
#[ignore]
fn design_grid_search() {
    let screen = |traj: Trajectory| traj.timed_poses(1.0, 0.02).collect::<Vec<_>>();
    let (a, b) = (screen(Trajectory::a()), screen(Trajectory::b()));
    struct Row {
        p: DesignParams,
        angle: f64,
        cond: f64,
    }
    let mut rows = Vec::new();
    let mut best_by_tool: Vec<(f64, f64)> = Vec::new();
    for lt in (-12..=6).map(f64::from) {
        let mut best = f64::INFINITY;
        for r1 in (2..=10).map(f64::from) {
            for r2 in (2..=10).map(|k| 0.5 * f64::from(k)) {
                for phi in [20.0, 40.0, 60.0, 80.0, 100.0] {
                    for theta in [20.0, 40.0, 60.0, 80.0, 100.0] {
                        let mut p = DesignParams {
                            r1,
                            r2,
                            phi_deg: phi,
                            theta_deg: theta,
                            lmin: 1.0,
                            lmax: 1.0,
                            psi_deg: 179.0,
                            l_tool: lt,
                        };
                        let (base, platform) = p.joints();
                        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
                        for (_, q) in a.iter().chain(&b) {
                            for l in strut_lengths(&base, &platform, &q.to_pose()) {
                                lo = lo.min(l);
                                hi = hi.max(l);
                            }
                        }
                        p.lmin = ((lo - 0.3) * 10.0).floor() / 10.0;
                        p.lmax = ((hi + 0.3) * 10.0).ceil() / 10.0;
                        if p.lmin <= 0.0 || p.lmax / p.lmin > 2.5 {
                            continue;
                        }
                        let Ok(limits) = p.limits() else { continue };
                        let angle = [&a, &b]
                            .iter()
                            .map(|poses| {
                                let r = check_limits(&limits, poses.iter().copied());
                                r.max_base_angle_deg
                                    .value
                                    .max(r.max_platform_angle_deg.value)
                            })
                            .fold(0.0, f64::max);
                        best = best.min(angle);
                        if angle <= 60.0 {
                            let cond = a
                                .iter()
                                .chain(&b)
                                .map(|(_, q)| conditioning(&base, &platform, &q.to_pose()))
                                .fold(f64::INFINITY, f64::min);
                            rows.push(Row { p, angle, cond });
                        }
                    }
                }
            }
        }
        best_by_tool.push((lt, best));
    }
    for (lt, best) in &best_by_tool {
        eprintln!("l_tool {lt:5.1}: smallest largest joint angle {best:.1}° (lmax/lmin ≤ 2.5)");
    }
    // Pareto front: smaller joint angle, better conditioning.
    rows.sort_by(|x, y| x.angle.total_cmp(&y.angle));
    let mut best_cond = 0.0;
    eprintln!(
        "Pareto front (joint angle vs conditioning), {} designs with ψ ≤ 60°:",
        rows.len()
    );
    for r in &rows {
        if r.cond > best_cond {
            best_cond = r.cond;
            eprintln!(
                "  angle {:5.1}° cond {:.4}: r1 {} r2 {} φ {} θ {} l_tool {} lmin {} lmax {} (ratio {:.2})",
                r.angle,
                r.cond,
                r.p.r1,
                r.p.r2,
                r.p.phi_deg,
                r.p.theta_deg,
                r.p.l_tool,
                r.p.lmin,
                r.p.lmax,
                r.p.lmax / r.p.lmin
            );
        }
    }
}
