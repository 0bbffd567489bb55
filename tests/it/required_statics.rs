//! The statics figures over a study's required workspace: the designs
//! table's `<figure>_required_<unit>` columns against a brute force of
//! this file's own over the required poses, the optimisation metrics'
//! messages (a metric whose inputs the design lacks, a bad required
//! twist), the table `required_worst` of where each figure is worst
//! (re-checked with `stewart statics` at the written pose and against the
//! brute force), and the shipped payload study's best design re-checked
//! pose by pose.

use nalgebra::Vector3;
use stewart::pose::{Pose, Rpy};
use stewart::statics::{pose_figures, Figure, StaticsInputs, ToolTwist};
use stewart::study::runner::{run_study, NoProgress, RunOptions};
use stewart::study::Study;
use stewart::workspace::required::{RequiredWorkspace, Shape};
use stewart::DesignSpec;

use crate::common::{read_parquet, tmpdir, validate_error};

/// The required poses of a cylinder, every tool direction of the cone
/// (rings every `step_deg` up to `theta_max_deg`, `azimuths` per ring) as
/// roll and pitch with yaw 0 (the default tilt), written out here rather
/// than taken from the library.
fn required_poses(
    center: [f64; 3],
    radius: f64,
    height: f64,
    step: f64,
    theta_max_deg: f64,
) -> Vec<Pose> {
    let points = RequiredWorkspace {
        shape: Shape::Cylinder,
        center: Some(center),
        radius: Some(radius),
        height: Some(height),
        size: None,
        step: Some(step),
        file: None,
        theta_max_deg,
        required_twist: None,
    }
    .sample_points()
    .unwrap();
    let mut dirs = vec![Vector3::z()];
    let mut theta = 5.0;
    while theta <= theta_max_deg + 1e-9 {
        for j in 0..12 {
            let (th, az) = (f64::to_radians(theta), f64::to_radians(30.0 * j as f64));
            dirs.push(Vector3::new(
                th.sin() * az.cos(),
                th.sin() * az.sin(),
                th.cos(),
            ));
        }
        theta += 5.0;
    }
    let mut poses = Vec::new();
    for t in &points {
        for d in &dirs {
            let rpy = Rpy {
                roll_rad: (-d.y).asin(),
                pitch_rad: d.x.atan2(d.z),
                yaw_rad: 0.0,
            };
            poses.push(Pose::from_rpy(*t, rpy));
        }
    }
    poses
}

/// The worst of `f` over `poses`, by hand.
fn worst(
    f: Figure,
    design: &stewart::Design,
    inputs: &StaticsInputs,
    twist: Option<&ToolTwist>,
    poses: &[Pose],
) -> f64 {
    let vals = poses
        .iter()
        .map(|p| f.value(&pose_figures(design, p, inputs), twist).unwrap());
    if f.worst_is_largest() {
        vals.fold(f64::NEG_INFINITY, f64::max)
    } else {
        vals.fold(f64::INFINITY, f64::min)
    }
}

const WORKSPACE: &str = "schema: 1
name: req_statics
kind: workspace
design:
  preset: table1
  load: {mass_kg: 20, com: [0, 0, 15], force_n: 50, moment_n_m: 2}
  actuators: {stiffness_n_per_um: 50, max_force_n: 500, resolution_um: 0.5}
sweep:
  product:
    r2: [20, 25]
required_workspace: {shape: cylinder, center: [0, 0, 70], radius: 5, height: 4, step: 5, theta_max_deg: 10, required_twist: {speed_mm_s: 10, rate_deg_s: 5}}
workspace: {grid_step: 4, theta_max_deg: 10}
output: {pictures: false}
";

/// A workspace study with datasheet inputs and a required twist gains one
/// column per figure whose inputs are given, each the worst over the
/// required poses of a brute force; the figures without inputs (tool
/// speed limits: no `max_speed_mm_s`) have no column.
#[test]
fn workspace_study_columns_are_the_worst_over_the_required_poses() {
    let out = tmpdir("ws");
    let study = Study::from_yaml(WORKSPACE).unwrap();
    let opts = RunOptions {
        out: Some(out.clone()),
        ..RunOptions::default()
    };
    run_study(&study, &opts, &NoProgress).unwrap();
    let df = read_parquet(&out.join("designs.parquet"));
    let col = |name: &str| -> Vec<f64> {
        df.column(name)
            .unwrap_or_else(|_| panic!("no column {name}"))
            .f64()
            .unwrap()
            .into_no_null_iter()
            .collect()
    };
    assert!(col("required_coverage").iter().all(|c| *c == 1.0));
    for absent in [
        "tool_speed_max_required_mm_s",
        "tool_rate_max_required_deg_s",
    ] {
        assert!(df.column(absent).is_err(), "{absent}");
    }
    let poses = required_poses([0.0, 0.0, 70.0], 5.0, 4.0, 5.0, 10.0);
    let twist = ToolTwist {
        speed_mm_s: 10.0,
        rate_deg_s: 5.0,
    };
    for (k, d) in study.designs.iter().enumerate() {
        let (design, inputs) = d.spec.build_with_inputs(None).unwrap();
        for (f, name) in [
            (Figure::ForceMax, "force_max_required_n"),
            (Figure::ForceWorstMax, "force_worst_max_required_n"),
            (Figure::StiffnessMin, "stiffness_min_required_n_per_um"),
            (Figure::Deflection, "deflection_max_required_um"),
            (Figure::PoseError, "pose_error_max_required_um"),
            (Figure::StrutSpeedMax, "strut_speed_max_required_mm_s"),
            (Figure::PayloadMax, "payload_max_required_kg"),
        ] {
            let want = worst(f, &design, &inputs, Some(&twist), &poses);
            let got = col(name)[k];
            assert!(
                (got - want).abs() <= 1e-12 * want.abs(),
                "design {k} {name}: {got} vs {want}"
            );
        }
    }
}

/// The rows of a `required_worst` table: (id, figure, value, unit, pose).
type WorstRow = (u64, String, f64, String, [f64; 6]);

fn required_worst_rows(path: &std::path::Path, id: &str) -> Vec<WorstRow> {
    let df = read_parquet(path);
    let f64s = |c: &str| -> Vec<f64> {
        df.column(c)
            .unwrap_or_else(|_| panic!("no column {c}"))
            .f64()
            .unwrap()
            .into_no_null_iter()
            .collect()
    };
    let strs = |c: &str| -> Vec<String> {
        df.column(c)
            .unwrap()
            .str()
            .unwrap()
            .iter()
            .map(|v| v.unwrap().to_string())
            .collect()
    };
    let ids: Vec<u64> = df
        .column(id)
        .unwrap()
        .u64()
        .unwrap()
        .into_no_null_iter()
        .collect();
    let (figure, value, unit) = (strs("figure"), f64s("value"), strs("unit"));
    let pose: Vec<Vec<f64>> = ["x", "y", "z", "roll", "pitch", "yaw"]
        .iter()
        .map(|c| f64s(c))
        .collect();
    (0..df.height())
        .map(|i| {
            (
                ids[i],
                figure[i].clone(),
                value[i],
                unit[i].clone(),
                std::array::from_fn(|c| pose[c][i]),
            )
        })
        .collect()
}

/// `stewart statics --design FILE --pose P --json [EXTRA]`, through the binary.
fn statics_cli(design: &std::path::Path, pose: &[f64; 6], extra: &[&str]) -> serde_json::Value {
    let p = pose
        .iter()
        .map(|v| format!("{v:.17e}"))
        .collect::<Vec<_>>()
        .join(",");
    crate::common::json_output(
        crate::common::stewart()
            .args(["statics", "--design"])
            .arg(design)
            .args(["--pose", &p, "--json"])
            .args(extra),
    )
}

/// Whether `pose` is one of `poses` (to rounding: the table holds angles in
/// degrees, the poses rotation matrices).
fn is_one_of(pose: &[f64; 6], poses: &[Pose]) -> bool {
    let p = stewart::PoseDeg::from_array(*pose).to_pose();
    poses
        .iter()
        .any(|q| (p.t - q.t).norm() <= 1e-9 && stewart::pose::rotation_distance(&p.r, &q.r) <= 1e-9)
}

/// The table `required_worst` of a workspace study: for every design and
/// every figure of the designs table, the value of its column, its unit,
/// and a pose that is one of the required poses (this file's own list),
/// where `stewart statics` (the binary, the row pasted as `--pose`) gives
/// that value, and than which no required pose is worse (a brute force over
/// the list). The table is also a poses file: `stewart ik --poses … --statics`
/// gives every row's value in the figure's column.
#[test]
fn workspace_study_writes_where_each_required_figure_is_worst() {
    let out = tmpdir("ws-worst");
    let study = Study::from_yaml(WORKSPACE).unwrap();
    let opts = RunOptions {
        out: Some(out.clone()),
        ..RunOptions::default()
    };
    run_study(&study, &opts, &NoProgress).unwrap();
    let designs = read_parquet(&out.join("designs.parquet"));
    let rows = required_worst_rows(&out.join("required_worst.parquet"), "design_id");
    let figures: Vec<Figure> = Figure::ALL
        .into_iter()
        .filter(|f| !matches!(f, Figure::ToolSpeedMax | Figure::ToolRateMax))
        .collect();
    assert_eq!(rows.len(), 2 * figures.len());
    let poses = required_poses([0.0, 0.0, 70.0], 5.0, 4.0, 5.0, 10.0);
    let twist = ToolTwist {
        speed_mm_s: 10.0,
        rate_deg_s: 5.0,
    };
    let twist_flags = ["--speed-mm-s", "10", "--rate-deg-s", "5"];
    for (k, r2) in [20, 25].into_iter().enumerate() {
        let file = crate::common::write(
            &format!("ws_worst_{k}.yaml"),
            &format!(
                "preset: table1\nr2: {r2}\nload: {{mass_kg: 20, com: [0, 0, 15], force_n: 50, moment_n_m: 2}}\nactuators: {{stiffness_n_per_um: 50, max_force_n: 500, resolution_um: 0.5}}\n"
            ),
        );
        let (design, inputs) = study.designs[k].spec.build_with_inputs(None).unwrap();
        let mine: Vec<&WorstRow> = rows.iter().filter(|r| r.0 == k as u64).collect();
        assert_eq!(mine.len(), figures.len());
        for (f, (_, name, value, unit, pose)) in figures.iter().zip(&mine) {
            assert_eq!(name, &format!("{}_required", f.over_poses()));
            assert_eq!(unit, f.unit());
            let column = format!("{name}_{}", f.unit_suffix());
            let table = designs.column(&column).unwrap().f64().unwrap().get(k);
            assert_eq!(table, Some(*value), "{column}");
            assert!(is_one_of(pose, &poses), "{name} at {pose:?}");
            // No required pose is worse.
            let want = worst(*f, &design, &inputs, Some(&twist), &poses);
            assert!(
                (value - want).abs() <= 1e-12 * want.abs(),
                "design {k} {name}: {value} vs {want}"
            );
            // The binary at the written pose.
            let j = statics_cli(&file, pose, &twist_flags);
            assert_eq!(j["reachable"], true, "{name} at {pose:?}");
            let cli = j["figures"][f.column()].as_f64().unwrap();
            assert!(
                (cli - value).abs() <= 1e-9 * value.abs(),
                "design {k} {name}: statics {cli} vs table {value}"
            );
        }
        // The table as a poses file.
        let check = out.join(format!("check_{k}.parquet"));
        let mine_csv = out.join(format!("worst_{k}.csv"));
        let csv = std::fs::read_to_string(out.join("required_worst.csv")).unwrap();
        let mut lines = csv.lines();
        let mut text = format!("{}\n", lines.next().unwrap());
        for l in lines.filter(|l| l.starts_with(&format!("{k},"))) {
            text.push_str(l);
            text.push('\n');
        }
        std::fs::write(&mine_csv, text).unwrap();
        crate::common::succeeds(
            crate::common::stewart()
                .args(["ik", "--design"])
                .arg(&file)
                .arg("--poses")
                .arg(&mine_csv)
                .arg("--out")
                .arg(&check)
                .arg("--statics")
                .args(twist_flags),
        );
        let ik = read_parquet(&check);
        assert_eq!(ik.height(), figures.len());
        for (i, (f, (_, _, value, _, _))) in figures.iter().zip(&mine).enumerate() {
            let got = ik
                .column(&f.column())
                .unwrap()
                .f64()
                .unwrap()
                .get(i)
                .unwrap();
            assert!(
                (got - value).abs() <= 1e-9 * value.abs(),
                "{}: ik {got} vs table {value}",
                f.column()
            );
        }
    }
}

/// Without datasheet inputs or a twist the designs table has no statics
/// column (every shipped table stays as it was).
#[test]
fn no_inputs_no_columns() {
    let out = tmpdir("plain");
    let text = "schema: 1
name: plain
kind: workspace
design: {preset: table1}
required_workspace: {shape: cylinder, center: [0, 0, 70], radius: 5, height: 4, step: 5, theta_max_deg: 10}
workspace: {grid_step: 4, theta_max_deg: 10}
output: {pictures: false}
";
    let study = Study::from_yaml(text).unwrap();
    let opts = RunOptions {
        out: Some(out.clone()),
        ..RunOptions::default()
    };
    run_study(&study, &opts, &NoProgress).unwrap();
    let df = read_parquet(&out.join("designs.parquet"));
    let names: Vec<String> = df
        .get_column_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert!(names.iter().all(|n| !n.contains("_required_")), "{names:?}");
}

const OPT: &str = "schema: 1
name: opt
kind: optimize
design: {preset: table1}
search:
  lmax: [80, 120]
objectives:
  - minimize: lmax
constraints:
  - required_coverage >= 1
  - CONSTRAINT
required_workspace: {shape: cylinder, center: [0, 0, 70], radius: 5, height: 4, step: 5, theta_max_deg: 10}
optimizer: {evaluations: 12, population: 6}
";

/// A statics metric whose inputs the design lacks is refused before any
/// work, naming the metric and what it needs.
#[test]
fn metrics_without_their_inputs_are_refused() {
    let cases = [
        (
            "metric_force_without_load",
            "force_worst_max_required <= 500",
        ),
        ("metric_payload_without_limit", "payload_max_required >= 20"),
        (
            "metric_stiffness_without_actuators",
            "stiffness_min_required >= 1",
        ),
        (
            "metric_speed_without_twist",
            "strut_speed_max_required <= 40",
        ),
    ];
    for (name, c) in cases {
        let mut text = OPT.replace("CONSTRAINT", c);
        if name == "metric_payload_without_limit" {
            text = text.replace(
                "design: {preset: table1}",
                "design: {preset: table1, load: {mass_kg: 20}}",
            );
        }
        let msg = validate_error(&text);
        let metric = c.split_whitespace().next().unwrap();
        assert!(msg.contains(metric), "{msg}");
        insta::assert_snapshot!(name, msg);
    }
    // An unknown statics-looking name lists the statics metrics.
    let msg = validate_error(&OPT.replace("CONSTRAINT", "force_required <= 5"));
    assert!(msg.contains("force_worst_max_required"), "{msg}");
}

/// A bad required twist names its key.
#[test]
fn bad_required_twist_names_its_key() {
    for (name, twist) in [
        ("twist_speed_negative", "{speed_mm_s: -1, rate_deg_s: 5}"),
        ("twist_rate_nan", "{speed_mm_s: 1, rate_deg_s: .nan}"),
        ("twist_unknown_key", "{speed: 1}"),
    ] {
        let text = OPT.replace("  - CONSTRAINT\n", "").replace(
            "theta_max_deg: 10}",
            &format!("theta_max_deg: 10, required_twist: {twist}}}"),
        );
        let msg = validate_error(&text);
        insta::assert_snapshot!(name, msg);
    }
}

const OPT_STATICS: &str = "schema: 1
name: opt_worst
kind: optimize
design:
  preset: table1
  load: {mass_kg: 20, com: [0, 0, 15], force_n: 50, moment_n_m: 2}
  actuators: {max_force_n: 500}
search:
  lmax: [80, 120]
objectives:
  - minimize: lmax
constraints:
  - required_coverage >= 1
  - force_worst_max_required <= 500
  - payload_max_required >= 20
required_workspace: {shape: cylinder, center: [0, 0, 70], radius: 5, height: 4, step: 5, theta_max_deg: 10}
optimizer: {evaluations: 24, population: 6, seed: 3}
output: {pictures: false}
";

/// An optimisation with statics metrics writes `required_worst` for its
/// pareto designs (one objective: the best, the design of `best.yaml`):
/// the used metrics only, each with the pareto table's value, at one of the
/// required poses where `stewart statics --design best.yaml` gives that
/// value and than which no required pose is worse. A killed run resumes to
/// the same table.
#[test]
fn optimisation_writes_where_the_best_designs_metrics_are_worst() {
    let d = tmpdir("opt-worst");
    let full = d.join("full");
    let study = Study::from_yaml(OPT_STATICS).unwrap();
    let run = |out: &std::path::Path| {
        let opts = RunOptions {
            out: Some(out.to_path_buf()),
            ..RunOptions::default()
        };
        run_study(&study, &opts, &NoProgress).unwrap()
    };
    run(&full);
    let pareto = read_parquet(&full.join("pareto.parquet"));
    assert_eq!(pareto.height(), 1);
    let best_id = pareto.column("eval_id").unwrap().u64().unwrap().get(0);
    let rows = required_worst_rows(&full.join("required_worst.parquet"), "eval_id");
    let names: Vec<&str> = rows.iter().map(|r| r.1.as_str()).collect();
    assert_eq!(names, ["force_worst_max_required", "payload_max_required"]);
    let best = full.join("best.yaml");
    let text = std::fs::read_to_string(&best).unwrap();
    let (design, inputs) = DesignSpec::from_yaml(&text)
        .unwrap()
        .build_with_inputs(Some(&text))
        .unwrap();
    let poses = required_poses([0.0, 0.0, 70.0], 5.0, 4.0, 5.0, 10.0);
    for (id, name, value, unit, pose) in &rows {
        assert_eq!(Some(*id), best_id);
        let f = Figure::named(name.trim_end_matches("_required")).unwrap();
        assert_eq!(unit, f.unit());
        let table = pareto.column(name).unwrap().f64().unwrap().get(0);
        assert_eq!(table, Some(*value), "{name}");
        assert!(is_one_of(pose, &poses), "{name} at {pose:?}");
        let want = worst(f, &design, &inputs, None, &poses);
        assert!(
            (value - want).abs() <= 1e-12 * want.abs(),
            "{name}: {value} vs {want}"
        );
        let j = statics_cli(&best, pose, &[]);
        assert_eq!(j["reachable"], true, "{name} at {pose:?}");
        let cli = j["figures"][f.column()].as_f64().unwrap();
        assert!(
            (cli - value).abs() <= 1e-9 * value.abs(),
            "{name}: statics {cli} vs table {value}"
        );
    }
    // Killed after two of the four generations.
    let killed = d.join("killed");
    std::fs::create_dir_all(&killed).unwrap();
    let journal = std::fs::read_to_string(full.join("journal.jsonl")).unwrap();
    let lines: Vec<&str> = journal.lines().collect();
    assert_eq!(lines.len(), 5);
    std::fs::write(killed.join("journal.jsonl"), lines[..3].join("\n") + "\n").unwrap();
    let r = run(&killed);
    assert_eq!((r.skipped, r.evaluated), (2, 2));
    let (a, b) = (
        read_parquet(&full.join("required_worst.parquet")),
        read_parquet(&killed.join("required_worst.parquet")),
    );
    assert!(a.equals_missing(&b), "{a}\n{b}");
}

/// The shipped payload study's best design, re-evaluated pose by pose over
/// the required cylinder (its own loop, not the library's required
/// figures): every actuator's worst-case force is within the 500 N
/// actuators, and the largest equals the table's
/// `force_worst_max_required` to rounding.
#[test]
fn shipped_payload_best_design_holds_every_required_pose() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let best = root.join("results/optimize_payload/best.yaml");
    let text = std::fs::read_to_string(&best).unwrap();
    let spec = DesignSpec::from_yaml(&text).unwrap();
    let (design, inputs) = spec.build_with_inputs(Some(&text)).unwrap();
    let load = inputs.load.expect("best.yaml carries the load");
    assert_eq!(
        (load.mass_kg, load.force_n, load.moment_n_m),
        (20.0, 100.0, 5.0)
    );
    assert_eq!(inputs.actuators.max_force_n, Some(500.0));
    let poses = required_poses([0.0, 0.0, 70.0], 10.0, 10.0, 2.0, 15.0);
    let mut largest = 0.0f64;
    let mut worst_pose = poses[0];
    for p in &poses {
        let f = pose_figures(&design, p, &inputs)
            .forces
            .expect("regular pose");
        for a in f.actuator_worst_n {
            assert!(a <= 500.0, "{a} N at {:?}", p.to_deg());
            if a > largest {
                (largest, worst_pose) = (a, *p);
            }
        }
    }
    // `stewart statics` at the worst required pose: every actuator within
    // 500 N, the largest the one found above.
    let d = worst_pose.to_deg().to_array();
    let pose = d
        .iter()
        .map(|v| format!("{v:.17e}"))
        .collect::<Vec<_>>()
        .join(",");
    let j = crate::common::json_output(
        crate::common::stewart()
            .args(["statics", "--design"])
            .arg(&best)
            .args(["--pose", &pose, "--json"]),
    );
    assert_eq!(j["reachable"], true, "{pose}");
    let worst: Vec<f64> = j["actuator_force_worst_n"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(worst.iter().all(|&a| a <= 500.0), "{worst:?}");
    let cli = worst.iter().copied().fold(0.0, f64::max);
    assert!(
        (cli - largest).abs() <= 1e-9 * largest,
        "{cli} vs {largest}"
    );
    // The pareto row of the best design (one objective: the best).
    let df = read_parquet(&root.join("results/optimize_payload/pareto.parquet"));
    let get = |c: &str| df.column(c).unwrap().f64().unwrap().get(0).unwrap();
    assert_eq!(get("required_coverage"), 1.0);
    let table = get("force_worst_max_required");
    assert!(
        (table - largest).abs() <= 1e-9 * largest,
        "{table} vs {largest}"
    );
    assert!(get("payload_max_required") >= 20.0);
    // Its `required_worst` rows: the worst-case force where it is largest
    // (the pose above, or one as bad) and the load capacity where it is
    // smallest, each re-checked with `stewart statics`.
    let rows = required_worst_rows(
        &root.join("results/optimize_payload/required_worst.parquet"),
        "eval_id",
    );
    let best_id = df.column("eval_id").unwrap().u64().unwrap().get(0);
    let names: Vec<&str> = rows.iter().map(|r| r.1.as_str()).collect();
    assert_eq!(names, ["force_worst_max_required", "payload_max_required"]);
    let capacity = self::worst(Figure::PayloadMax, &design, &inputs, None, &poses);
    for (id, name, value, _, pose) in &rows {
        assert_eq!(Some(*id), best_id);
        assert_eq!(*value, get(name), "{name}");
        assert!(is_one_of(pose, &poses), "{name} at {pose:?}");
        let (f, want) = match name.as_str() {
            "force_worst_max_required" => (Figure::ForceWorstMax, largest),
            _ => (Figure::PayloadMax, capacity),
        };
        assert!(
            (value - want).abs() <= 1e-9 * want,
            "{name}: {value} vs {want}"
        );
        let j = statics_cli(&best, pose, &[]);
        let cli = j["figures"][f.column()].as_f64().unwrap();
        assert!(
            (cli - value).abs() <= 1e-9 * value,
            "{name}: {cli} vs {value}"
        );
    }
}

/// `workspace.statics` in an optimisation would be ignored: it is refused,
/// pointing at the metrics that do the job.
#[test]
fn workspace_statics_in_an_optimisation_is_refused() {
    let text = OPT
        .replace("  - CONSTRAINT\n", "")
        .replace("optimizer:", "workspace: {statics: true}\noptimizer:");
    let msg = validate_error(&text);
    assert!(
        msg.contains("workspace.statics") && msg.contains("force_worst_max_required"),
        "{msg}"
    );
}

/// `workspace.statics` on a design that gives nothing to compute is refused
/// (as `stewart workspace --statics` is), naming the key and its line.
#[test]
fn workspace_statics_without_inputs_is_refused() {
    let text = "schema: 1\nname: ws\nkind: workspace\ndesign: {preset: table1}\nworkspace:\n  grid_step: 4\n  statics: true\n";
    let msg = validate_error(text);
    assert!(
        msg.contains("line 7")
            && msg.contains("workspace.statics")
            && msg.contains("load or actuators"),
        "{msg}"
    );
}
