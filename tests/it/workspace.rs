//! Workspace evaluation: the regression to the paper's Table 1 and Table 2
//! and the evaluator's own guarantees.

use crate::common::{table1, table2};
use stewart::constraints::Failure;
use stewart::geometry::{Design, GuidewayDesign};
use stewart::workspace::{evaluate, volume, DistanceSolver, Evaluator, WorkspaceSettings};

/// Paper Table 1: V = 30099. Our reading (README, "Workspace conventions")
/// gives 30827, +2.4 %; the per-level counts agree exactly with an
/// independent vectorised implementation of the same reading
/// (`benches/reference/workspace_numpy.py`).
#[test]
fn table1_volume_within_3_percent_of_the_paper() {
    let s = volume(&table1(), &WorkspaceSettings::default()).unwrap();
    let rel = (s.volume - 30099.0) / 30099.0;
    assert!(
        rel.abs() <= 0.03,
        "V = {} ({:+.2} %)",
        s.volume,
        rel * 100.0
    );
    assert_eq!(s.counts, vec![127638, 97257, 71252, 49479, 30827]);
    assert_eq!(s.face_points, 0, "the grid box must contain the workspace");
}

/// Strut diameter 2 (the benchmark setting) does not bind for Table 1; a
/// diameter beyond the platform joint spacing (2·25·sin 15° ≈ 12.94) does.
#[test]
fn strut_collisions_bind_only_beyond_the_joint_spacing() {
    let mut s = WorkspaceSettings {
        strut_diameter: 2.0,
        ..Default::default()
    };
    assert_eq!(volume(&table1(), &s).unwrap().volume, 30827.0);
    s.strut_diameter = 13.5;
    s.grid_step = 2.0;
    let v = volume(&table1(), &s).unwrap();
    assert!(v.counts[0] < 127638 / 8, "{:?}", v.counts);
    assert!(v.failure_counts[Failure::StrutCollision as usize] > 0);
}

/// The closed form with its separating-axis shortcut and the Clarabel
/// reference give the same workspace where collisions bind.
#[test]
fn closed_form_and_clarabel_give_the_same_workspace() {
    let mut s = WorkspaceSettings {
        grid_step: 6.0,
        theta_max_deg: 10.0,
        azimuths: 6,
        strut_diameter: 12.9,
        ..Default::default()
    };
    let a = volume(&table1(), &s).unwrap();
    s.distance_solver = DistanceSolver::Clarabel;
    let b = volume(&table1(), &s).unwrap();
    assert_eq!(a.counts, b.counts);
    assert_eq!(a.failure_counts, b.failure_counts);
    assert!(
        a.failure_counts[Failure::StrutCollision as usize] > 0,
        "collisions must bind in this case"
    );
}

/// The column prefilter and every shortcut leave each node's result equal to
/// the plain per-point evaluation.
#[test]
fn slabs_equal_pointwise_evaluation() {
    for design in [table1(), table2()] {
        let s = WorkspaceSettings {
            grid_step: 3.0,
            strut_diameter: 1.0,
            ..Default::default()
        };
        let ev = Evaluator::new(&design, &s).unwrap();
        let g = ev.grid();
        let (_, _, nz) = g.dims();
        for ix in (g.ix.0..=g.ix.1).step_by(3) {
            let slab = ev.slab(ix);
            for (idx, (&lev, &f)) in slab.levels.iter().zip(&slab.failures).enumerate() {
                let (j, k) = (idx / nz, idx % nz);
                let t = nalgebra::Vector3::new(
                    ix as f64 * g.step,
                    (g.iy.0 + j as i64) as f64 * g.step,
                    (g.iz.0 + k as i64) as f64 * g.step,
                );
                let (l2, f2) = ev.point(&t);
                assert_eq!((lev, f), (l2, f2 as u8), "at {t:?}");
            }
        }
    }
}

/// The box faces hold no workspace point, also with spin search (general
/// reach bound) and for model 2.
#[test]
fn grid_box_contains_the_workspace() {
    let mut s = WorkspaceSettings {
        grid_step: 2.0,
        ..Default::default()
    };
    assert_eq!(volume(&table2(), &s).unwrap().face_points, 0);
    s.spin_search_deg = vec![-30.0, 30.0];
    s.grid_step = 4.0;
    let v = volume(&table1(), &s).unwrap();
    assert_eq!(v.face_points, 0);
    assert!(v.counts[0] > 0);
}

/// Results do not depend on the thread count.
#[test]
fn identical_for_one_and_two_threads() {
    let s = WorkspaceSettings {
        grid_step: 2.0,
        strut_diameter: 2.0,
        ..Default::default()
    };
    let run = |n: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap();
        pool.install(|| {
            let mut slabs = Vec::new();
            let sum = evaluate(
                &table2(),
                &s,
                |sl| {
                    slabs.push(sl.clone());
                    Ok(())
                },
                |_, _| {},
            )
            .unwrap();
            (sum, slabs)
        })
    };
    let (a, sa) = run(1);
    let (b, sb) = run(2);
    assert_eq!(a, b);
    assert_eq!(sa, sb);
}

/// Levels are nested: V(ϑ) never grows with ϑ, and a coarser ring spacing
/// with the same ϑmax gives the same V(ϑmax) here (the notes' observation).
#[test]
fn levels_are_monotone() {
    let s = WorkspaceSettings {
        grid_step: 2.0,
        ..Default::default()
    };
    let a = volume(&table1(), &s).unwrap();
    assert!(a.counts.windows(2).all(|w| w[0] >= w[1]));
    let b = volume(
        &table1(),
        &WorkspaceSettings {
            theta_step_deg: 20.0,
            ..s.clone()
        },
    )
    .unwrap();
    assert_eq!(a.counts.last(), b.counts.last());
}

#[test]
fn settings_errors_name_the_field() {
    let s = WorkspaceSettings {
        azimuths: 0,
        ..Default::default()
    };
    let e = volume(&table1(), &s).unwrap_err().to_string();
    assert!(e.contains("`azimuths`") && e.contains("1 to 3600"), "{e}");
}

/// Paper Table 2: V = 108060. No reading consistent with the text comes
/// within 5 % (see `results/table2-readings.csv`, regenerated by
/// `cargo run --release --example table2_readings`): the chosen reading
/// (model 1's platform and zig-zag connection, β = 45°) gives 71830. The
/// only layout near the figure, β = 105°, has struts of neighbouring pairs
/// that intersect at the home pose (mirror symmetry about the plane between
/// the pairs), so any strut thickness removes it.
/// The second reading, one word away: `preset: table2-beta105` gives the
/// β = 105° row of `results/table2-readings.csv` at every level.
#[test]
fn table2_beta105_preset_is_the_readings_row() {
    let spec = stewart::study::DesignSpec::preset("table2-beta105").unwrap();
    let d = spec.build(None).unwrap();
    let s = volume(&d, &WorkspaceSettings::default()).unwrap();
    assert_eq!(s.counts, vec![402491, 335435, 261638, 179732, 107646]);
    let csv = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/results/table2-readings.csv"
    ))
    .unwrap();
    let row = csv.lines().find(|l| l.starts_with("\"beta 105 (")).unwrap();
    assert!(
        row.contains(",402491,335435,261638,179732,107646,"),
        "{row}"
    );
}

#[test]
fn table2_pinned_to_the_chosen_reading() {
    let s = volume(&table2(), &WorkspaceSettings::default()).unwrap();
    assert_eq!(s.counts, vec![380665, 303352, 220770, 136735, 71830]);
    assert_eq!(s.face_points, 0);
    let csv = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/results/table2-readings.csv"
    ))
    .unwrap();
    let chosen = csv.lines().nth(1).unwrap();
    assert!(
        chosen.starts_with("\"chosen") && chosen.contains(",71830,"),
        "{chosen}"
    );
}

#[test]
fn table2_beta_105_struts_intersect_at_home() {
    use stewart::geometry::{GuidewayParams, JointAxis, RootRule};
    let p = GuidewayParams {
        platform_offset_deg: 120.0,
        ..GuidewayParams::table2()
    };
    let g = Design::Guideway(
        GuidewayDesign::from_params(&p, RootRule::LowS, JointAxis::HomeStrut).unwrap(),
    );
    let r = stewart::ik::ik(&g, &g.home_pose());
    // Strut 2 (pair 0, +side) and strut 3 (pair 1, −side) are mirror images.
    let (a, b) = (&r.struts[1], &r.struts[2]);
    let d = stewart::constraints::distance::segment_distance(
        &a.base_joint,
        &a.platform_joint,
        &b.base_joint,
        &b.platform_joint,
    );
    assert!(d < 1e-9, "{d}");
}

/// The Jacobian condition number over the workspace, and `max_condition`
/// as a constraint.
#[test]
fn condition_numbers_and_the_max_condition_constraint() {
    let s = WorkspaceSettings {
        grid_step: 3.0,
        condition: true,
        ..Default::default()
    };
    let a = volume(&table1(), &s).unwrap();
    let plain = volume(
        &table1(),
        &WorkspaceSettings {
            condition: false,
            ..s.clone()
        },
    )
    .unwrap();
    assert_eq!(
        a.counts, plain.counts,
        "computing the condition changes nothing"
    );
    let [lo, med, hi] = a.condition.unwrap();
    assert!(
        1.0 <= lo && lo <= med && med <= hi && hi.is_finite(),
        "{lo} {med} {hi}"
    );
    let b = volume(
        &table1(),
        &WorkspaceSettings {
            max_condition: Some(med),
            ..s.clone()
        },
    )
    .unwrap();
    assert!(b.counts[0] < a.counts[0] && b.counts[0] > 0);
    assert!(b.failure_counts[Failure::Singularity as usize] > 0);
    assert!(b.condition.unwrap()[2] <= med * (1.0 + 1e-6));
    let c = volume(
        &table1(),
        &WorkspaceSettings {
            max_condition: Some(hi * 1.001),
            ..s
        },
    )
    .unwrap();
    assert_eq!(c.counts, a.counts);
}
