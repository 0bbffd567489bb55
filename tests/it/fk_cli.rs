//! `stewart fk` recovers poses from IK lengths (Table 1 and general 6-6
//! designs with explicit, also non-planar, joints), and reports failure
//! honestly.

use crate::common::{json_output, stewart, table1, table2, write};
use nalgebra::Vector3;
use predicates::prelude::*;
use stewart::conditioning::{plucker_condition, Moments};
use stewart::geometry::{Design, JointAxis, StewartDesign};
use stewart::ik::ik;
use stewart::pose::{rotation_distance, PoseDeg};
use stewart::rng::SplitMix64;

fn list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.17e}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// Runs `stewart fk` and returns the pose error against the truth.
fn recover(
    design_args: &[&str],
    design: &Design,
    truth: &PoseDeg,
    extra: &[&str],
) -> (f64, f64, serde_json::Value) {
    let r = ik(design, &truth.to_pose());
    let lengths: Vec<f64> = r.struts.iter().map(|s| s.length).collect();
    let v = json_output(
        stewart()
            .arg("fk")
            .args(design_args)
            .args(["--lengths", &list(&lengths), "--json"])
            .args(extra),
    );
    let p = &v["pose"];
    let got = PoseDeg {
        x: p["x"].as_f64().unwrap(),
        y: p["y"].as_f64().unwrap(),
        z: p["z"].as_f64().unwrap(),
        roll: p["roll"].as_f64().unwrap(),
        pitch: p["pitch"].as_f64().unwrap(),
        yaw: p["yaw"].as_f64().unwrap(),
    };
    let dp = (got.to_pose().t - truth.to_pose().t).norm();
    let da = rotation_distance(&got.to_pose().r, &truth.to_pose().r).to_degrees();
    (dp, da, v)
}

#[test]
fn recovers_random_table1_poses_to_1e_10() {
    let d = table1();
    let home = d.home_pose();
    let mut rng = SplitMix64::new(11);
    for _ in 0..12 {
        let truth = PoseDeg {
            x: rng.sym(6.0),
            y: rng.sym(6.0),
            z: home.t.z + rng.sym(6.0),
            roll: rng.sym(10.0),
            pitch: rng.sym(10.0),
            yaw: rng.sym(10.0),
        };
        let (dp, da, v) = recover(&["--preset", "table1"], &d, &truth, &[]);
        assert_eq!(v["converged"], true);
        assert_eq!(v["formulation"], "f3", "planar design defaults to F3");
        assert!(dp <= 1e-10 && da <= 1e-10, "{truth:?}: {dp:e} {da:e}");
        assert!(v["max_length_error"].as_f64().unwrap() <= 1e-10);
    }
}

/// Condition number of the Jacobian whose rows are the strut lines
/// (unit direction, moment about the tool point in units of the platform
/// size r2 = 25, so both halves weigh alike).
fn condition(d: &Design, p: &PoseDeg) -> f64 {
    let pose = p.to_pose();
    let base = ik(d, &pose).struts.map(|s| s.base_joint);
    plucker_condition(
        &base,
        d.platform_joints(),
        &pose,
        Moments::PlatformOrigin { scale: 25.0 },
    )
}

fn write_design(
    name: &str,
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
) -> std::path::PathBuf {
    let f = |p: &[Vector3<f64>; 6]| {
        p.iter()
            .map(|v| format!("[{:.17e}, {:.17e}, {:.17e}]", v.x, v.y, v.z))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let text = format!(
        "model: stewart\nbase_joints: [{}]\nplatform_joints: [{}]\nlmin: 50\nlmax: 90\n",
        f(base),
        f(platform)
    );
    write(name, &text)
}

#[test]
fn recovers_poses_of_general_explicit_designs() {
    let mut rng = SplitMix64::new(5);
    for (k, planar) in [(0, true), (1, false), (2, true), (3, false)] {
        // The Table 1 layout with every joint displaced at random (up to 5
        // units sideways; non-planar: up to 4 units in z as well).
        let t1 = StewartDesign::table1();
        let base: [Vector3<f64>; 6] = std::array::from_fn(|i| {
            t1.base[i]
                + Vector3::new(
                    rng.sym(5.0),
                    rng.sym(5.0),
                    if planar { 0.0 } else { rng.sym(4.0) },
                )
        });
        let platform: [Vector3<f64>; 6] = std::array::from_fn(|i| {
            t1.platform[i]
                + Vector3::new(
                    rng.sym(5.0),
                    rng.sym(5.0),
                    if planar { 0.0 } else { rng.sym(4.0) },
                )
        });
        let path = write_design(&format!("general{k}.yaml"), &base, &platform);
        let d = Design::Stewart(
            StewartDesign::from_joints(base, platform, 50.0, 90.0, None, JointAxis::Vertical)
                .unwrap(),
        );
        let home = d.home_pose();
        let (mut tested, mut tries) = (0, 0);
        while tested < 5 {
            tries += 1;
            assert!(tries < 500, "design {k}: no well-conditioned poses");
            let truth = PoseDeg {
                x: rng.sym(4.0),
                y: rng.sym(4.0),
                z: home.t.z + rng.sym(4.0),
                roll: rng.sym(8.0),
                pitch: rng.sym(8.0),
                yaw: rng.sym(8.0),
            };
            // Near a singularity other assembly modes come arbitrarily close,
            // and no local method can tell them apart: keep well-conditioned poses.
            if condition(&d, &truth) > 30.0 {
                continue;
            }
            tested += 1;
            // A local method needs a guess near the pose: 1 unit and 2° off.
            let g = [
                truth.x + 0.6,
                truth.y - 0.6,
                truth.z + 0.5,
                truth.roll + 2.0,
                truth.pitch - 2.0,
                truth.yaw + 2.0,
            ];
            let guess = list(&g);
            let (dp, da, v) = recover(
                &["--design", path.to_str().unwrap()],
                &d,
                &truth,
                &["--guess", &guess],
            );
            assert_eq!(v["formulation"], if planar { "f3" } else { "f1" });
            assert!(
                dp <= 1e-10 && da <= 1e-10,
                "design {k} {truth:?}: {dp:e} {da:e}"
            );
        }
    }
}

#[test]
fn every_method_and_formulation_from_the_cli() {
    let d = table1();
    let truth = PoseDeg::from_array([2.0, -1.0, 72.0, 3.0, -2.0, 4.0]);
    for f in ["f1", "f2", "f3", "f5"] {
        for m in [
            "nr",
            "nr-const",
            "powell",
            "hooke-jeeves",
            "steepest",
            "dfp",
        ] {
            let (dp, _, v) = recover(
                &["--preset", "table1"],
                &d,
                &truth,
                &[
                    "--formulation",
                    f,
                    "--method",
                    m,
                    "--guess",
                    "2.5,-1.5,72.5,4,-1,5",
                ],
            );
            assert_eq!(v["converged"], true, "{f} {m}");
            let tol = if m.starts_with("nr") { 1e-10 } else { 1e-6 };
            assert!(dp <= tol, "{f} {m}: {dp:e}");
        }
    }
}

#[test]
fn guideway_model_takes_sliders() {
    let v = json_output(stewart().args([
        "fk",
        "--preset",
        "table2",
        "--sliders",
        "0.5,0.5,0.5,0.5,0.5,0.5",
        "--json",
    ]));
    assert_eq!(v["converged"], true);
    let home = table2().home_pose();
    assert!((v["pose"]["z"].as_f64().unwrap() - home.t.z).abs() < 1e-9);
    stewart()
        .args(["fk", "--preset", "table2", "--lengths", "1,1,1,1,1,1"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--sliders"));
}

#[test]
fn non_convergence_is_reported_not_hidden() {
    let v = json_output(stewart().args([
        "fk",
        "--preset",
        "table1",
        "--lengths",
        "60,80,60,80,60,80",
        "--max-iter",
        "2",
        "--json",
    ]));
    assert_eq!(v["converged"], false);
    assert_ne!(v["status"], "converged");
    stewart()
        .args([
            "fk",
            "--preset",
            "table1",
            "--lengths",
            "60,80,60,80,60",
            "--json",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("exactly 6"));
    stewart()
        .args([
            "fk",
            "--preset",
            "table1",
            "--lengths",
            "60,80,60,80,60,80",
            "--method",
            "newton",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("hooke-jeeves"));
}

/// `stewart fk --all --json`: every real assembly mode of the Table 1
/// design at the IK lengths of a tilted pose, sorted by distance to the
/// guess; the pose itself comes first. The Table 1 design is special (28
/// complex solutions for generic lengths), and the output says so.
#[test]
fn all_assembly_modes_from_the_cli() {
    let design = table1();
    let truth = PoseDeg {
        x: 1.5,
        y: -2.0,
        z: design.home_pose().t.z + 3.0,
        roll: 4.0,
        pitch: -3.0,
        yaw: 6.0,
    };
    let r = ik(&design, &truth.to_pose());
    let lengths: Vec<f64> = r.struts.iter().map(|s| s.length).collect();
    let guess = list(&[
        truth.x,
        truth.y,
        truth.z,
        truth.roll,
        truth.pitch,
        truth.yaw,
    ]);
    let v = json_output(
        stewart()
            .args([
                "fk",
                "--all",
                "--preset",
                "table1",
                "--lengths",
                &list(&lengths),
            ])
            .args(["--guess", &guess, "--json"]),
    );
    let sols = v["solutions"].as_array().unwrap();
    assert_eq!(v["real"].as_u64().unwrap() as usize, sols.len());
    assert!(!sols.is_empty());
    assert_eq!(v["finite"], 28);
    assert_eq!(v["paths"], 28);
    assert_eq!(v["failed"], 0);
    assert_eq!(v["deficient"], true);
    assert_eq!(v["degenerate"], false);
    let d: Vec<f64> = sols
        .iter()
        .map(|s| s["distance"].as_f64().unwrap())
        .collect();
    assert!(d.windows(2).all(|w| w[0] <= w[1]), "sorted by distance");
    assert!(d[0] < 1e-8, "the true pose first: {}", d[0]);
    for s in sols {
        assert!(s["max_length_error"].as_f64().unwrap() <= 1e-10 * 60.0);
        assert!(s["condition"].as_f64().is_none_or(|c| c >= 1.0));
    }
    assert!(v["notes"]
        .as_array()
        .unwrap()
        .iter()
        .any(|n| n.as_str().unwrap().contains("28 complex solutions")));
    stewart()
        .args([
            "fk",
            "--all",
            "--preset",
            "table1",
            "--lengths",
            "60,80,-1,80,60,80",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "value 3 is -1 (allowed: a length in (0, 1e9])",
        ));
}

/// One definition of `converged` (the lengths of the solved pose within
/// the residual), whether the lengths come from `--lengths` or a lengths
/// file: here a steepest-descent solve whose objective is within `--tol`
/// while its lengths are off by 3e-2 is not converged in either.
#[test]
fn converged_means_the_same_for_one_pose_and_a_lengths_file() {
    let lengths = "68.26780494066118,75.22296569970833,76.74908092417917,74.65433397998447,68.29098734736895,72.99993694530342";
    let solver = [
        "--formulation",
        "f2",
        "--method",
        "steepest",
        "--tol",
        "1e-6",
    ];
    let one = json_output(
        stewart()
            .args(["fk", "--preset", "table1", "--lengths", lengths, "--json"])
            .args(solver),
    );
    let dir = crate::common::tmpdir("converged");
    let file = write(
        "converged_lengths.csv",
        &format!("l1,l2,l3,l4,l5,l6\n{lengths}\n"),
    );
    let out = dir.join("poses.csv");
    crate::common::succeeds(
        stewart()
            .args(["fk", "--preset", "table1", "--lengths-file"])
            .arg(&file)
            .arg("--out")
            .arg(&out)
            .args(solver),
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
    let residual: f64 = at("max_length_error").parse().unwrap();
    assert!(residual > 1e-3, "{residual}");
    assert_eq!(one["converged"], serde_json::json!(false));
    assert_eq!(at("converged"), "false");
    assert_eq!(one["max_length_error"].as_f64().unwrap(), residual);
}
