//! The statics figures over the workspace (`stewart workspace --statics`,
//! `WorkspaceRequest::statics`): the per-level worst against a brute force
//! of our own (every reachable node by `Evaluator::point`, the cone's
//! orientations enumerated here, `statics::pose_figures` at each); per point
//! the worst over the full cone is no better than at the vertical alone;
//! the CLI's table, JSON and points columns; the coloured section and its
//! colour bar; the messages of bad requests.

use std::path::PathBuf;

use nalgebra::Vector3;
use stewart::pose::{rot_rpy, Pose};
use stewart::statics::{pose_figures, Figure, ToolTwist};
use stewart::study::DesignSpec;
use stewart::tasks::workspace::{WorkspaceOutputs, WorkspaceRequest, WorkspaceStatics};
use stewart::workspace::{Evaluator, WorkspaceSettings};

use crate::common::{json_output, read_parquet, stewart, tmpdir};

/// Shows nothing.
struct Quiet;
impl stewart::tasks::workspace::WorkspaceObserver for Quiet {}

fn payload() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/payload.yaml")
}

/// A coarse Table 1 grid: step 6, rings 0, 5, 10, 15, 20°, 6 azimuths.
fn coarse() -> WorkspaceSettings {
    WorkspaceSettings {
        grid_step: 6.0,
        azimuths: 6,
        ..Default::default()
    }
}

const TWIST: ToolTwist = ToolTwist {
    speed_mm_s: 10.0,
    rate_deg_s: 5.0,
};

/// Whether `a` is worse than or as bad as `b` for figure `f`.
fn no_better(f: Figure, a: f64, b: f64) -> bool {
    if f.worst_is_largest() {
        a >= b
    } else {
        a <= b
    }
}

/// The rotations of ring ϑ with `n` azimuths, yaw 0: roll and pitch that
/// turn the platform's z axis onto the tool direction.
fn ring_rotations(theta_deg: f64, n: usize) -> Vec<nalgebra::Matrix3<f64>> {
    let count = if theta_deg == 0.0 { 1 } else { n };
    (0..count)
        .map(|j| {
            let (th, az) = (
                theta_deg.to_radians(),
                (360.0 * j as f64 / n as f64).to_radians(),
            );
            let d = Vector3::new(th.sin() * az.cos(), th.sin() * az.sin(), th.cos());
            let r = rot_rpy(-d.y.asin(), d.x.atan2(d.z), 0.0);
            assert!((r * Vector3::z() - d).norm() < 1e-12);
            r
        })
        .collect()
}

#[test]
fn per_level_worst_matches_a_brute_force() {
    let file = DesignSpec::load_file_with_inputs(&payload()).unwrap();
    let s = coarse();
    let request = WorkspaceRequest {
        design: &file.design,
        name: &file.name,
        settings: s.clone(),
        outputs: WorkspaceOutputs::default(),
        statics: Some(WorkspaceStatics {
            inputs: file.inputs,
            twist: Some(TWIST),
            color_by: None,
        }),
    };
    let answer = request.run(&Quiet).unwrap();
    let got = answer.statics.expect("statics asked for");
    assert_eq!(got.figures, Figure::ALL.to_vec(), "every input is given");
    // The brute force.
    let rings: Vec<f64> = vec![0.0, 5.0, 10.0, 15.0, 20.0];
    let rots: Vec<_> = rings.iter().map(|&t| ring_rotations(t, 6)).collect();
    let ev = Evaluator::new(&file.design, &s).unwrap();
    let g = ev.grid();
    let mut want: Vec<Vec<Option<f64>>> = vec![vec![None; Figure::ALL.len()]; rings.len()];
    let mut nodes = 0;
    for ix in g.ix.0..=g.ix.1 {
        for iy in g.iy.0..=g.iy.1 {
            for iz in g.iz.0..=g.iz.1 {
                let t = Vector3::new(ix as f64, iy as f64, iz as f64) * g.step;
                let (level, _) = ev.point(&t);
                if level < 0 {
                    continue;
                }
                nodes += 1;
                let mut prefix: Vec<Option<f64>> = vec![None; Figure::ALL.len()];
                for k in 0..=level as usize {
                    for r in &rots[k] {
                        let pf = pose_figures(&file.design, &Pose { t, r: *r }, &file.inputs);
                        for (i, f) in Figure::ALL.into_iter().enumerate() {
                            let v = f.value(&pf, Some(&TWIST)).unwrap();
                            prefix[i] = Some(match prefix[i] {
                                Some(p) if no_better(f, p, v) => p,
                                _ => v,
                            });
                        }
                    }
                    for (i, f) in Figure::ALL.into_iter().enumerate() {
                        let v = prefix[i].unwrap();
                        want[k][i] = Some(match want[k][i] {
                            Some(w) if no_better(f, w, v) => w,
                            _ => v,
                        });
                    }
                }
            }
        }
    }
    assert!(nodes > 500, "{nodes} reachable nodes");
    assert_eq!(answer.summary.counts[0], nodes);
    for (k, row) in want.iter().enumerate() {
        for (i, f) in Figure::ALL.into_iter().enumerate() {
            let (a, b) = (got.get(k, f).unwrap(), row[i].unwrap());
            assert!(
                (a - b).abs() <= 1e-12 * b.abs(),
                "level {k}, {}: {a} vs brute force {b}",
                f.column()
            );
        }
    }
}

/// Per point, the worst over its level's cone is no better than the value
/// at the vertical alone (a run with ϑmax = 0); the points table has every
/// figure's column, null exactly at the unreachable points.
#[test]
fn per_point_worst_is_no_better_than_at_the_vertical() {
    let dir = tmpdir("per_point");
    let run = |theta: f64, name: &str| {
        let p = dir.join(name);
        crate::common::succeeds(
            stewart()
                .args(["workspace", "--design"])
                .arg(payload())
                .args(["--grid-step", "6", "--azimuths", "6", "--statics"])
                .args(["--theta-max", &theta.to_string(), "--points"])
                .arg(&p),
        );
        read_parquet(&p)
    };
    let (full, vertical) = (run(20.0, "full.parquet"), run(0.0, "vertical.parquet"));
    assert_eq!(full.height(), vertical.height());
    let level: Vec<i32> = full
        .column("level")
        .unwrap()
        .i32()
        .unwrap()
        .into_no_null_iter()
        .collect();
    let mut compared = 0;
    for f in Figure::ALL {
        if f == Figure::StrutSpeedMax {
            assert!(full.column(&f.column()).is_err(), "no twist, no column");
            continue;
        }
        let col = |df: &polars::prelude::DataFrame| -> Vec<Option<f64>> {
            df.column(&f.column())
                .unwrap()
                .f64()
                .unwrap()
                .iter()
                .collect()
        };
        let (a, b) = (col(&full), col(&vertical));
        for n in 0..a.len() {
            assert_eq!(a[n].is_some(), level[n] >= 0, "{} at row {n}", f.column());
            if let (Some(a), Some(b)) = (a[n], b[n]) {
                assert!(no_better(f, a, b), "{}: {a} vs vertical {b}", f.column());
                compared += 1;
            }
        }
    }
    assert!(compared > 5_000, "{compared}");
}

#[test]
fn the_cli_prints_the_per_level_table_and_json() {
    let base = |cmd: &mut assert_cmd::Command| {
        cmd.args(["workspace", "--design"]).arg(payload()).args([
            "--grid-step",
            "6",
            "--azimuths",
            "6",
            "--statics",
            "--twist",
            "10,5",
        ]);
    };
    let mut c = stewart();
    base(&mut c);
    let v = json_output(c.arg("--json"));
    let levels = v["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 5);
    // The request's own answer, through the library.
    let file = DesignSpec::load_file_with_inputs(&payload()).unwrap();
    let answer = WorkspaceRequest {
        design: &file.design,
        name: &file.name,
        settings: coarse(),
        outputs: WorkspaceOutputs::default(),
        statics: Some(WorkspaceStatics {
            inputs: file.inputs,
            twist: Some(TWIST),
            color_by: None,
        }),
    }
    .run(&Quiet)
    .unwrap();
    let got = answer.statics.unwrap();
    for (k, l) in levels.iter().enumerate() {
        for (name, f) in [
            ("force_worst_max_n", Figure::ForceWorstMax),
            ("stiffness_min_n_per_um", Figure::StiffnessMin),
            ("deflection_max_um", Figure::Deflection),
            ("pose_error_max_um", Figure::PoseError),
            ("strut_speed_max_mm_s", Figure::StrutSpeedMax),
            ("payload_max_kg", Figure::PayloadMax),
        ] {
            let j = l[name].as_f64().unwrap_or_else(|| panic!("{name}: {l}"));
            assert_eq!(Some(j), got.get(k, f), "{name} at level {k}");
        }
    }
    let figs = v["statics"]["figures"].as_array().unwrap();
    assert_eq!(figs.len(), Figure::ALL.len());
    assert_eq!(figs[1]["unit"], "N");
    // The table: a header with every column and a row per level.
    let mut c = stewart();
    base(&mut c);
    let out = c.output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let at = text.find("statics per level").expect(&text);
    let lines: Vec<&str> = text[at..].lines().skip(1).collect();
    let header: Vec<&str> = lines[0].split_whitespace().collect();
    assert_eq!(header[0], "theta_deg");
    assert!(header.contains(&"force_worst_max_n") && header.contains(&"deflection_max_um"));
    assert_eq!(header.len(), 1 + Figure::ALL.len());
    for (k, row) in lines[1..6].iter().enumerate() {
        let cells: Vec<&str> = row.split_whitespace().collect();
        assert_eq!(cells.len(), header.len(), "{row}");
        assert_eq!(cells[0].parse::<f64>().unwrap(), 5.0 * k as f64);
        let i = header
            .iter()
            .position(|h| *h == "force_worst_max_n")
            .unwrap();
        let v: f64 = cells[i].parse().unwrap();
        let want = got.get(k, Figure::ForceWorstMax).unwrap();
        assert!((v - want).abs() <= 5e-4 * want, "{v} vs {want}");
    }
    // Without --statics nothing changes.
    let plain = json_output(
        stewart()
            .args(["workspace", "--design"])
            .arg(payload())
            .args(["--grid-step", "6", "--azimuths", "6", "--json"]),
    );
    assert!(plain.get("statics").is_none());
    assert!(plain["levels"][0].get("force_worst_max_n").is_none());
}

#[test]
fn the_coloured_section_is_drawn_with_its_colour_bar() {
    let dir = tmpdir("colour");
    crate::common::succeeds(
        stewart()
            .args(["workspace", "--design"])
            .arg(payload())
            .args([
                "--grid-step",
                "4",
                "--color-by",
                "force_worst_max",
                "--pictures",
            ])
            .arg(&dir),
    );
    for ext in ["png", "svg"] {
        let p = dir.join(format!("section_x0_force_worst_max_n.{ext}"));
        assert!(p.is_file(), "{}", p.display());
    }
    assert!(dir.join("section_x0.png").is_file());
    let svg = std::fs::read_to_string(dir.join("section_x0_force_worst_max_n.svg")).unwrap();
    assert!(
        svg.contains("force_worst_max [N]"),
        "the colour bar's label"
    );
    assert!(svg.contains("largest worst-case actuator force"));
    // The picture has the colour map's ends (dark blue and yellow cells).
    let png = crate::common::read_png(&dir.join("section_x0_force_worst_max_n.png"));
    let (mut dark, mut yellow) = (0, 0);
    for y in 0..png.height as i32 {
        for x in 0..png.width as i32 {
            let c = png.at(x, y);
            dark += (c.0 < 90 && c.1 < 40 && c.2 > 70) as usize;
            yellow += (c.0 > 200 && c.1 > 200 && c.2 < 80) as usize;
        }
    }
    assert!(dark > 50 && yellow > 50, "dark {dark}, yellow {yellow}");
}

/// `stewart workspace ARGS`: exit 2, the message.
#[track_caller]
fn error(args: &[&str]) -> String {
    let out = stewart().arg("workspace").args(args).output().unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{err}");
    err.trim().to_string()
}

#[test]
fn bad_requests_are_refused_before_any_work() {
    let pics = tmpdir("bad").join("pics");
    let p = pics.to_str().unwrap();
    let d = payload();
    let d = d.to_str().unwrap();
    insta::assert_snapshot!(
        "color_by_missing_inputs",
        error(&[
            "--preset",
            "table1",
            "--color-by",
            "deflection_um",
            "--pictures",
            p
        ])
    );
    insta::assert_snapshot!(
        "color_by_unknown",
        error(&["--design", d, "--color-by", "torque", "--pictures", p])
    );
    insta::assert_snapshot!(
        "color_by_twist_missing",
        error(&[
            "--design",
            d,
            "--color-by",
            "strut_speed_max",
            "--pictures",
            p
        ])
    );
    insta::assert_snapshot!(
        "color_by_without_pictures",
        error(&["--design", d, "--color-by", "force_worst_max_n"])
    );
    insta::assert_snapshot!(
        "statics_without_inputs",
        error(&["--preset", "table1", "--statics"])
    );
    insta::assert_snapshot!(
        "twist_negative",
        error(&["--design", d, "--statics", "--twist", "-1,5"])
    );
    insta::assert_snapshot!(
        "twist_without_statics",
        error(&["--design", d, "--twist", "10,5"])
    );
    assert!(!pics.exists(), "nothing written");
}

/// A workspace study with `workspace.statics: true` gains the summary
/// columns at ϑmax, equal to the request's top level; without the key the
/// table has none of them.
#[test]
fn a_workspace_study_gains_the_summary_columns() {
    let dir = tmpdir("study");
    // The example design, inline as the study's design.
    let design: String = std::fs::read_to_string(payload())
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| format!("  {l}\n"))
        .collect();
    let study = |statics: bool| {
        format!(
            "schema: 1\nname: ws_statics\nkind: workspace\ndesign:\n{design}workspace: {{grid_step: 6, azimuths: 6{}}}\noutput:\n  formats: [parquet]\n",
            if statics { ", statics: true" } else { "" }
        )
    };
    let columns = [
        ("force_worst_max_n", Figure::ForceWorstMax),
        ("stiffness_min_n_per_um", Figure::StiffnessMin),
        ("deflection_max_um", Figure::Deflection),
        ("pose_error_max_um", Figure::PoseError),
        ("payload_max_kg", Figure::PayloadMax),
    ];
    let file = DesignSpec::load_file_with_inputs(&payload()).unwrap();
    let answer = WorkspaceRequest {
        design: &file.design,
        name: &file.name,
        settings: coarse(),
        outputs: WorkspaceOutputs::default(),
        statics: Some(WorkspaceStatics {
            inputs: file.inputs,
            ..Default::default()
        }),
    }
    .run(&Quiet)
    .unwrap();
    let got = answer.statics.unwrap();
    for statics in [true, false] {
        let p = crate::common::write_study(&dir, &study(statics));
        let out_dir = dir.join(format!("out_{statics}"));
        let out = crate::common::run_cli(&p, &out_dir, &[]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let t = read_parquet(&out_dir.join("designs.parquet"));
        for (name, f) in columns {
            match statics {
                true => {
                    let v = t.column(name).unwrap().f64().unwrap().get(0);
                    assert_eq!(v, got.get(4, f), "{name}");
                }
                false => assert!(t.column(name).is_err(), "{name}"),
            }
        }
        assert!(t.column("strut_speed_max_mm_s").is_err(), "no twist");
    }
}

/// The example design, inline as a study's `design:` (comments dropped),
/// without its lines that contain any of `drop`.
fn payload_inline(drop: &[&str]) -> String {
    std::fs::read_to_string(payload())
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .filter(|l| !drop.iter().any(|d| l.contains(d)))
        .map(|l| format!("  {l}\n"))
        .collect()
}

/// A workspace study of the example design with the `workspace:` block
/// `workspace` (its lines, indented by the caller) and `tail` after it.
fn payload_study(workspace: &str, tail: &str) -> String {
    format!(
        "schema: 1\nname: ws_statics\nkind: workspace\ndesign:\n{}workspace:\n{workspace}{tail}",
        payload_inline(&[])
    )
}

/// `workspace.statics_twist` gives the actuator-speed column, and
/// `workspace.color_by` each design's coloured section: the figures equal
/// those `stewart workspace --statics --twist` prints for the same design
/// and grid (the CLI, another front-end), and the picture is the one the
/// CLI's `--color-by` draws.
#[test]
fn a_workspace_study_takes_a_twist_and_colours_its_sections() {
    let dir = tmpdir("study_twist");
    let study = payload_study(
        "  grid_step: 6\n  azimuths: 6\n  statics: true\n  statics_twist: {speed_mm_s: 10, rate_deg_s: 5}\n  color_by: force_worst_max\n",
        "output:\n  formats: [parquet]\n",
    );
    let p = crate::common::write_study(&dir, &study);
    let out_dir = dir.join("out");
    let out = crate::common::run_cli(&p, &out_dir, &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let t = read_parquet(&out_dir.join("designs.parquet"));
    // The CLI on the design file: its top level (ϑmax = 20°, level 4).
    let cli_pics = dir.join("cli_pics");
    let v = json_output(
        stewart()
            .args(["workspace", "--design"])
            .arg(payload())
            .args(["--grid-step", "6", "--azimuths", "6", "--statics"])
            .args(["--twist", "10,5", "--color-by", "force_worst_max"])
            .arg("--pictures")
            .arg(&cli_pics)
            .arg("--json"),
    );
    let top = &v["levels"][4];
    assert_eq!(top["theta_deg"].as_f64(), Some(20.0));
    let speed = t
        .column("strut_speed_max_mm_s")
        .expect("the twist gives the speed column")
        .f64()
        .unwrap()
        .get(0)
        .unwrap();
    assert!(speed > 0.0 && speed.is_finite(), "{speed}");
    // Every statics column of the table, the speed among them, as the CLI.
    let mut compared = 0;
    for f in Figure::ALL {
        let name = stewart::workspace::statics_levels::level_column(f);
        let col = t.column(&name).unwrap_or_else(|_| panic!("{name}"));
        let got = col.f64().unwrap().get(0).unwrap();
        let want = top[&name]
            .as_f64()
            .unwrap_or_else(|| panic!("{name}: {top}"));
        assert!(
            (got - want).abs() <= 1e-12 * want.abs(),
            "{name}: study {got}, CLI {want}"
        );
        compared += 1;
    }
    assert_eq!(compared, 14);
    // The coloured section, beside the design's other section pictures,
    // drawn as the CLI draws it.
    let pics = out_dir.join("pictures").join("design_0");
    assert!(pics.join("section_x0.png").is_file());
    for ext in ["png", "svg"] {
        let name = format!("section_x0_force_worst_max_n.{ext}");
        let (a, b) = (
            std::fs::read(pics.join(&name)).unwrap(),
            std::fs::read(cli_pics.join(&name)).unwrap(),
        );
        assert!(a == b, "{name}: the study's picture differs from the CLI's");
    }
    let svg = std::fs::read_to_string(pics.join("section_x0_force_worst_max_n.svg")).unwrap();
    assert!(
        svg.contains("force_worst_max [N]"),
        "the colour bar's label"
    );
    // Colouring by the speed figure uses the twist.
    let study = study.replace(
        "color_by: force_worst_max",
        "color_by: strut_speed_max_mm_s",
    );
    let p = crate::common::write_study(&dir, &study);
    let out_dir = dir.join("out_speed");
    let out = crate::common::run_cli(&p, &out_dir, &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = out_dir.join("pictures/design_0/section_x0_strut_speed_max_mm_s.svg");
    let svg = std::fs::read_to_string(&svg).unwrap();
    assert!(
        svg.contains("strut_speed_max [mm/s]"),
        "the colour bar's label"
    );
}

/// Bad `workspace.statics_twist` and `workspace.color_by` values are
/// refused before any work, naming the key, the value, what is allowed and
/// the key's line.
#[test]
fn bad_statics_twist_and_color_by_are_refused_with_the_line() {
    use crate::common::validate_error;
    // A required twist above the workspace block: the line is the
    // workspace block's key, not the first `speed_mm_s`.
    let required = "required_workspace:\n  shape: sphere\n  center: [0, 0, 60]\n  radius: 4\n  step: 4\n  theta_max_deg: 5\n  required_twist:\n    speed_mm_s: 1\n";
    let twist = "  grid_step: 6\n  statics: true\n  statics_twist:\n    speed_mm_s: -1\n    rate_deg_s: 5\n";
    let study = format!(
        "schema: 1\nname: ws_statics\nkind: workspace\ndesign:\n{}{required}workspace:\n{twist}",
        payload_inline(&[])
    );
    let msg = validate_error(&study);
    let line = study
        .lines()
        .position(|l| l.contains("speed_mm_s: -1"))
        .unwrap()
        + 1;
    assert!(msg.starts_with(&format!("line {line}: ")), "{msg}");
    insta::assert_snapshot!("study_twist_negative", msg);
    insta::assert_snapshot!(
        "study_twist_not_finite",
        validate_error(&payload_study(
            "  statics: true\n  statics_twist: {speed_mm_s: 10, rate_deg_s: .nan}\n",
            ""
        ))
    );
    insta::assert_snapshot!(
        "study_twist_without_statics",
        validate_error(&payload_study(
            "  grid_step: 6\n  statics_twist: {speed_mm_s: 10, rate_deg_s: 5}\n",
            ""
        ))
    );
    insta::assert_snapshot!(
        "study_twist_unknown_key",
        validate_error(&payload_study(
            "  statics: true\n  statics_twist: {speed: 10}\n",
            ""
        ))
    );
    insta::assert_snapshot!(
        "study_color_by_unknown",
        validate_error(&payload_study("  statics: true\n  color_by: torque\n", ""))
    );
    insta::assert_snapshot!(
        "study_color_by_without_statics",
        validate_error(&payload_study(
            "  grid_step: 6\n  color_by: force_worst_max\n",
            ""
        ))
    );
    insta::assert_snapshot!(
        "study_color_by_twist_missing",
        validate_error(&payload_study(
            "  grid_step: 6\n  statics: true\n  color_by: strut_speed_max\n",
            ""
        ))
    );
    // A design without the actuators' resolution has no pose error.
    let study = format!(
        "schema: 1\nname: ws_statics\nkind: workspace\ndesign:\n{}workspace:\n  statics: true\n  color_by: pose_error_um\n",
        payload_inline(&["resolution_um"])
    );
    insta::assert_snapshot!("study_color_by_missing_inputs", validate_error(&study));
    insta::assert_snapshot!(
        "study_color_by_without_pictures",
        validate_error(&payload_study(
            "  statics: true\n  color_by: force_worst_max\n",
            "output:\n  pictures: false\n"
        ))
    );
}
