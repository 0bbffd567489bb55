//! Shared joints: 3-6 and 6-3 layouts (struts paired on one base or one
//! platform joint) work everywhere a 6-6 design does — IK, FK in every
//! formulation, every assembly mode (16 for these layouts), the workspace
//! with strut thickness, `show` — and only truly degenerate layouts are
//! refused.

use crate::common::{self, json_output, stewart, write};
use nalgebra::Vector3;
use stewart::constraints::distance::shared_end_distance_sq;
use stewart::fk::{strut_lengths, FkSettings, Formulation, Method, Prepared};
use stewart::fk_all::{solve_all, HomotopyOptions, Method as AllMethod};
use stewart::geometry::{Design, JointAxis, SharedEnd, StewartDesign, StewartParams};
use stewart::pose::PoseDeg;
use stewart::workspace::{volume as evaluate, WorkspaceSettings};

/// The Table 1 family with φ = 0 (3-6: base joints shared in pairs) or
/// θ = 0 (6-3: platform joints shared in pairs).
fn layout(phi_deg: f64, theta_deg: f64) -> Design {
    let p = StewartParams {
        phi_deg,
        theta_deg,
        ..StewartParams::table1()
    };
    Design::Stewart(StewartDesign::from_params(&p, JointAxis::HomeStrut).unwrap())
}

/// The pose at which both layouts have all 16 assembly modes real.
fn pose16() -> PoseDeg {
    PoseDeg {
        x: 3.0,
        y: -2.0,
        z: 72.0,
        roll: 2.0,
        pitch: -1.0,
        yaw: 5.0,
    }
}

fn joints(d: &Design) -> ([Vector3<f64>; 6], [Vector3<f64>; 6]) {
    match d {
        Design::Stewart(s) => (s.base, s.platform),
        Design::Guideway(_) => unreachable!(),
    }
}

#[test]
fn layouts_are_named_and_their_shared_pairs_listed() {
    let d36 = layout(0.0, 30.0);
    assert_eq!(d36.layout(), "3-6");
    let pairs: Vec<_> = d36.shared_pairs();
    assert_eq!(
        pairs,
        vec![
            (0, 1, SharedEnd::Base),
            (2, 3, SharedEnd::Base),
            (4, 5, SharedEnd::Base)
        ]
    );
    let d63 = layout(30.0, 0.0);
    assert_eq!(d63.layout(), "6-3");
    assert_eq!(
        d63.shared_pairs(),
        vec![
            (0, 5, SharedEnd::Platform),
            (1, 2, SharedEnd::Platform),
            (3, 4, SharedEnd::Platform)
        ]
    );
    assert_eq!(layout(0.0, 0.0).layout(), "3-3");
    assert_eq!(layout(30.0, 30.0).layout(), "6-6");
    assert!(layout(30.0, 30.0).shared_pairs().is_empty());
}

/// Both layouts: the length homotopy tracks the design's 16 paths and finds
/// 16 real assembly modes at `pose16`, the 40-path parameter homotopy finds
/// the same 16, and the true pose is among them.
#[test]
fn sixteen_real_assembly_modes_for_3_6_and_6_3() {
    for (phi, theta) in [(0.0, 30.0), (30.0, 0.0)] {
        let d = layout(phi, theta);
        let (b, p) = joints(&d);
        let truth = pose16().to_pose();
        let q = strut_lengths(&b, &p, &truth);
        let mut found = Vec::new();
        for (method, paths) in [(AllMethod::Lengths, 16), (AllMethod::Parameter, 40)] {
            let opts = HomotopyOptions {
                method,
                ..Default::default()
            };
            let r = solve_all(&b, &p, &q, &opts).unwrap();
            let name = d.layout();
            assert_eq!(
                (r.paths, r.finite, r.real),
                (paths, 16, 16),
                "{name} {method:?}: {:?}",
                r.notes
            );
            assert!(!r.degenerate);
            for s in &r.solutions {
                assert!(s.max_length_error < 1e-9, "{name}: {}", s.max_length_error);
            }
            assert!(r
                .solutions
                .iter()
                .any(|s| stewart::fk::pose_error(&s.pose, &truth).0 < 1e-8));
            found.push(r.solutions);
        }
        // The two homotopies agree pose by pose.
        for s in &found[0] {
            assert!(
                found[1]
                    .iter()
                    .any(|t| stewart::fk::mode_distance(&s.pose, &t.pose, 25.0) < 1e-7),
                "{phi} {theta}"
            );
        }
    }
}

/// `fk --all` on the 3-6 example: 16 paths, 16 real, the layout named.
#[test]
fn fk_all_command_tracks_the_designs_paths() {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/hexapod_3-6.yaml");
    let d = layout(0.0, 30.0);
    let (b, p) = joints(&d);
    let q = strut_lengths(&b, &p, &pose16().to_pose());
    let lengths: Vec<String> = q.iter().map(|v| format!("{v:.17e}")).collect();
    let v = json_output(stewart().args([
        "fk",
        "--all",
        "--design",
        file,
        "--lengths",
        &lengths.join(","),
        "--json",
    ]));
    assert_eq!(v["layout"], "3-6");
    assert_eq!(v["paths"], 16);
    assert_eq!(v["design_count"], 16);
    assert_eq!(v["real"], 16);
    assert_eq!(v["solutions"].as_array().unwrap().len(), 16);
    let notes: Vec<&str> = v["notes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert!(
        notes.iter().any(|n| n.starts_with("3-6 layout: 16")),
        "{notes:?}"
    );
    assert!(!notes.iter().any(|n| n.starts_with("only ")), "{notes:?}");
}

/// Every formulation and Newton–Raphson recovers the pose; F2/F3 pick a
/// leg triple with distinct joints.
#[test]
fn fk_solves_shared_layouts_in_every_formulation() {
    for (phi, theta) in [(0.0, 30.0), (30.0, 0.0), (0.0, 0.0)] {
        let d = layout(phi, theta);
        let (b, p) = joints(&d);
        let truth = pose16().to_pose();
        let q = strut_lengths(&b, &p, &truth);
        for f in Formulation::ALL {
            let mut fk = Prepared::new(&b, &p, f).unwrap();
            fk.set_lengths(&q).unwrap();
            let r = fk
                .solve(&d.home_pose(), Method::Nr, &FkSettings::default())
                .unwrap();
            assert!(r.converged(), "{} {f}", d.layout());
            let (dp, da) = stewart::fk::pose_error(&r.pose, &truth);
            assert!(dp < 1e-9 && da < 1e-11, "{} {f}: {dp} {da}", d.layout());
            if let Some(legs) = fk.canonical_legs() {
                for (x, y) in [(legs[0], legs[1]), (legs[0], legs[2]), (legs[1], legs[2])] {
                    assert!(d.shared_end(x, y).is_none(), "{} {f}: {legs:?}", d.layout());
                }
            }
        }
    }
}

/// Struts that share a joint meet there at every pose; the distance check
/// measures how far they are from closing like scissors instead, so a
/// thick-strut workspace is not empty, and shrinks only where the struts
/// close.
#[test]
fn thick_struts_on_shared_joints_keep_a_workspace() {
    for (phi, theta) in [(0.0, 30.0), (30.0, 0.0)] {
        let d = layout(phi, theta);
        let thin = evaluate(&d, &WorkspaceSettings::default()).unwrap();
        let thick = evaluate(
            &d,
            &WorkspaceSettings {
                strut_diameter: 2.0,
                ..WorkspaceSettings::default()
            },
        )
        .unwrap();
        let (v0, v2) = (thin.volume, thick.volume);
        assert!(v2 > 0.0 && v2 <= v0, "{}: {v2} vs {v0}", d.layout());
        // Thicker struts close the 3-6 workspace down further (the struts of
        // a base pair are 14–20 apart at their free ends, so the check is
        // live, not skipped); the 6-3's shared pairs are far apart.
        let fat = evaluate(
            &d,
            &WorkspaceSettings {
                strut_diameter: 20.0,
                ..WorkspaceSettings::default()
            },
        )
        .unwrap();
        if phi == 0.0 {
            assert!(fat.volume < v2, "{}: {} vs {v2}", d.layout(), fat.volume);
        } else {
            assert!(fat.volume <= v2);
        }
    }
}

/// Two struts from one joint at angle α with lengths La ≤ Lb: their free
/// ends are La·sin α from the other strut.
#[test]
fn shared_end_distance_is_the_free_end_gap() {
    let o = Vector3::new(1.0, 2.0, 3.0);
    let alpha = 0.3f64;
    let a = o + 5.0 * Vector3::new(alpha.cos(), alpha.sin(), 0.0);
    let b = o + 8.0 * Vector3::x();
    let d = shared_end_distance_sq(&o, &a, &b).sqrt();
    assert!((d - 5.0 * alpha.sin()).abs() < 1e-12, "{d}");
    // One along the other: zero.
    let c = o + 3.0 * Vector3::x();
    assert!(shared_end_distance_sq(&o, &c, &b) < 1e-24);
    // Symmetric in the two struts.
    assert_eq!(
        shared_end_distance_sq(&o, &a, &b),
        shared_end_distance_sq(&o, &b, &a)
    );
}

/// Explicit joints with coincident pairs are accepted by the command line;
/// `show` names the layout.
#[test]
fn explicit_shared_joints_are_accepted_and_shown() {
    let f = write(
        "explicit36.yaml",
        "model: stewart\n\
         base_joints: [[50,0,0],[50,0,0],[-25,43.3,0],[-25,43.3,0],[-25,-43.3,0],[-25,-43.3,0]]\n\
         platform_joints: [[21.65,-12.5,-10],[21.65,12.5,-10],[0,25,-10],[-21.65,12.5,-10],[-21.65,-12.5,-10],[0,-25,-10]]\n\
         lmin: 50\nlmax: 90\npsi_deg: 45\n",
    );
    let v = json_output(stewart().args(["show", "--design"]).arg(&f).arg("--json"));
    assert_eq!(v["layout"], "3-6");
    assert_eq!(v["shared_joints"].as_array().unwrap().len(), 3);
    assert_eq!(v["shared_joints"][0]["end"], "base");
    crate::common::succeeds(stewart().args(["ik", "--design"]).arg(&f).args([
        "--pose",
        "1,2,70,3,-2,5",
        "--json",
    ]));
}

/// Only what is truly degenerate is refused, saying why (exit 2).
#[test]
fn degenerate_layouts_are_refused_with_the_reason() {
    let cases = [
        (
            "all base joints on one line",
            "base_joints: [[0,0,0],[10,0,0],[20,0,0],[30,0,0],[40,0,0],[50,0,0]]\n\
             platform_joints: [[21.65,-12.5,-10],[21.65,12.5,-10],[0,25,-10],[-21.65,12.5,-10],[-21.65,-12.5,-10],[0,-25,-10]]\n",
            "base_joints",
            "one line",
        ),
        (
            "all platform joints at one point",
            "base_joints: [[50,0,0],[50,1,0],[-25,43.3,0],[-25,44,0],[-25,-43.3,0],[-25,-44,0]]\n\
             platform_joints: [[0,0,-10],[0,0,-10],[0,0,-10],[0,0,-10],[0,0,-10],[0,0,-10]]\n",
            "platform_joints",
            "one point",
        ),
        (
            "two struts on the same two joints",
            "base_joints: [[50,0,0],[50,0,0],[-25,43.3,0],[-25,44,0],[-25,-43.3,0],[-25,-44,0]]\n\
             platform_joints: [[21.65,-12.5,-10],[21.65,-12.5,-10],[0,25,-10],[-21.65,12.5,-10],[-21.65,-12.5,-10],[0,-25,-10]]\n",
            "platform_joints[1]",
            "same base_joints and platform_joints as strut 1",
        ),
        (
            "four struts on one joint",
            "base_joints: [[50,0,0],[50,0,0],[50,0,0],[50,0,0],[-25,-43.3,0],[-25,-44,0]]\n\
             platform_joints: [[21.65,-12.5,-10],[21.65,12.5,-10],[0,25,-10],[-21.65,12.5,-10],[-21.65,-12.5,-10],[0,-25,-10]]\n",
            "base_joints[3]",
            "at most three struts per joint",
        ),
    ];
    for (what, joints, field, why) in cases {
        let f = write(
            &format!("bad-{}.yaml", what.replace(' ', "-")),
            &format!("model: stewart\n{joints}lmin: 50\nlmax: 90\n"),
        );
        let out = stewart()
            .args(["show", "--design"])
            .arg(&f)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{what}: {err}");
        assert!(err.contains(field) && err.contains(why), "{what}: {err}");
    }
}

/// Pictures (section, failures, solids) are drawn for a shared-joint
/// design like for any other.
#[test]
fn pictures_of_a_6_3_design() {
    let dir = common::tmpdir("pictures63");
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/hexapod_6-3.yaml");
    crate::common::succeeds(
        stewart()
            .args([
                "workspace",
                "--design",
                file,
                "--grid-step",
                "4",
                "--strut-diameter",
                "2",
                "--pictures",
            ])
            .arg(&dir),
    );
    for f in [
        "section_x0.svg",
        "failures_x0.svg",
        "workspace.vtk",
        "hexapod.vtk",
    ] {
        let p = dir.join(f);
        assert!(p.metadata().map(|m| m.len() > 100).unwrap_or(false), "{f}");
    }
}

/// Parametric layouts at the ends of their ranges: the one pairing that
/// would put two struts on the same two joints is refused on `theta_deg`,
/// with its line; model 2 refuses guideways all on one line.
#[test]
fn degenerate_parameter_choices_name_the_parameter() {
    for (phi, theta) in [(0, 120), (120, 0)] {
        let f = write(
            &format!("p{phi}-{theta}.yaml"),
            &format!("preset: table1\nphi_deg: {phi}\ntheta_deg: {theta}\n"),
        );
        let out = stewart()
            .args(["show", "--design"])
            .arg(&f)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(
            err.contains("line 3") && err.contains("`theta_deg`"),
            "{err}"
        );
    }
    let f = write(
        "gline.yaml",
        "model: guideway\n\
         guideway_start: [[0,0,0],[1,0,0],[2,0,0],[3,0,0],[4,0,0],[5,0,0]]\n\
         guideway_end: [[10,0,0],[11,0,0],[12,0,0],[13,0,0],[14,0,0],[15,0,0]]\n\
         platform_joints: [[21.65,-12.5,-10],[21.65,12.5,-10],[0,25,-10],[-21.65,12.5,-10],[-21.65,-12.5,-10],[0,-25,-10]]\n\
         l: 60\n",
    );
    let out = stewart()
        .args(["show", "--design"])
        .arg(&f)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("guideway") && err.contains("one line"),
        "{err}"
    );
}
