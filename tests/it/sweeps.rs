//! Sweeps with designs that cannot be built: the valid ones run and each
//! invalid one is a row with `status: error` and its reason, said at the
//! end of the run and by `stewart validate` (grouped by reason);
//! `on_invalid_design: refuse` stops the study instead; resume, shards and
//! merge keep the error rows. Architecturally singular designs are refused
//! by the single-design commands and are error rows in a sweep.

use std::path::{Path, PathBuf};

use polars::prelude::*;
use stewart::study::runner::{merge, run_study, NoProgress, RunOptions, Shard};
use stewart::study::Study;

use crate::common::{read_parquet, stewart, succeeds, tmpdir, validate_error, write, write_study};

/// A product sweep of four designs, two of them with lmin > lmax
/// (designs 2 and 3: lmin = 95).
const MIXED: &str = "schema: 1
name: mixed
kind: workspace
design:
  preset: table1
sweep:
  product:
    lmin: [50, 95]
    lmax: [90, 85]
workspace:
  grid_step: 6.0
  theta_max_deg: 10
  theta_step_deg: 5
  azimuths: 6
output:
  pictures: false
";

/// The designs table of a run, without its timings.
fn designs(dir: &Path) -> DataFrame {
    read_parquet(&dir.join("designs.parquet"))
        .drop("eval_seconds")
        .unwrap()
}

fn texts(df: &DataFrame, col: &str) -> Vec<Option<String>> {
    df.column(col)
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .map(|s| s.map(str::to_string))
        .collect()
}

fn run_into(s: &Study, out: &Path, shard: Option<Shard>) -> stewart::study::runner::RunReport {
    let opts = RunOptions {
        out: Some(out.to_path_buf()),
        shard,
        ..RunOptions::default()
    };
    run_study(s, &opts, &NoProgress).expect("run")
}

#[test]
fn a_sweep_runs_its_valid_designs_and_records_the_invalid_ones() {
    let d = tmpdir("mixed");
    let study = write_study(&d, MIXED);
    let out = d.join("out");
    let o = succeeds(
        stewart()
            .arg("run")
            .arg(&study)
            .arg("--out")
            .arg(&out)
            .args(["--progress", "none"]),
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("2 of 4 designs cannot be built")
            && stderr.contains("`lmin`: 2 designs (2, 3)"),
        "{stderr}"
    );
    let df = designs(&out);
    assert_eq!(df.height(), 4);
    let status = texts(&df, "status");
    assert_eq!(
        status,
        ["ok", "ok", "error", "error"].map(|s| Some(s.to_string()))
    );
    let errors = texts(&df, "error");
    for (i, lmax) in [(2, "90"), (3, "85")] {
        let e = errors[i].as_deref().unwrap();
        assert!(
            e.contains("`lmin`: 95") && e.contains(&format!("lmin ≤ lmax = {lmax}")),
            "{e}"
        );
    }
    // The valid designs' rows are those of a sweep of them alone.
    let alone = MIXED.replace(
        "  product:\n    lmin: [50, 95]\n    lmax: [90, 85]\n",
        "  product:\n    lmin: [50]\n    lmax: [90, 85]\n",
    );
    let d2 = tmpdir("mixed-alone");
    let s2 = write_study(&d2, &alone);
    succeeds(
        stewart()
            .arg("run")
            .arg(&s2)
            .arg("--out")
            .arg(d2.join("out"))
            .args(["--progress", "none"]),
    );
    let valid = designs(&d2.join("out"));
    let head = df.head(Some(2));
    for c in ["volume", "grid_points", "lmin", "lmax"] {
        assert!(
            head.column(c)
                .unwrap()
                .equals_missing(valid.column(c).unwrap()),
            "{c}"
        );
    }
    assert!(
        valid
            .column("volume")
            .unwrap()
            .f64()
            .unwrap()
            .get(0)
            .unwrap()
            > 0.0
    );
    // run.json keeps the note.
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let notes = meta["notes"].as_array().unwrap();
    assert!(
        notes.iter().any(|n| n
            .as_str()
            .unwrap()
            .contains("2 of 4 designs cannot be built")),
        "{notes:?}"
    );
}

#[test]
fn validate_counts_the_invalid_designs_by_reason() {
    let d = tmpdir("validate");
    let study = write_study(
        &d,
        &MIXED.replace(
            "    lmax: [90, 85]\n",
            "    lmax: [90, 85]\n    phi_deg: [30, 0]\n    theta_deg: [120, 30]\n",
        ),
    );
    let o = succeeds(stewart().arg("validate").arg(&study));
    let text = String::from_utf8_lossy(&o.stdout);
    // φ = 0° with θ = 120° (checked first): designs 2, 6, 10 and 14;
    // lmin = 95 > lmax: designs 8 to 15 but those.
    assert!(text.contains("10 of 16 designs cannot be built"), "{text}");
    assert!(
        text.contains("`theta_deg`: 4 designs (2, 6, 10, 14), e.g. design 2: invalid value for `theta_deg`: 120"),
        "{text}"
    );
    assert!(
        text.contains(
            "`lmin`: 6 designs (8, 9, 11, 12, 13, 15), e.g. design 8: invalid value for `lmin`: 95"
        ),
        "{text}"
    );
}

#[test]
fn on_invalid_design_refuse_stops_the_study_naming_the_field_alone() {
    let e = validate_error(&format!("{MIXED}on_invalid_design: refuse\n"));
    assert_eq!(
        e,
        "line 8: invalid value for `lmin`: 95 (allowed: lmin ≤ lmax = 90; in design 2 of the sweep: lmin = 95, lmax = 90)"
    );
    let e = validate_error(&format!("{MIXED}on_invalid_design: skip\n"));
    assert!(
        e.starts_with("line 17: invalid value for `on_invalid_design`: \"skip\" (allowed: record")
            && e.contains("or refuse"),
        "{e}"
    );
    // A swept value outside its own range is a mistake in the sweep.
    let e = validate_error(&MIXED.replace("lmin: [50, 95]", "lmin: [50, -5]"));
    assert_eq!(
        e,
        "line 8: invalid value for `sweep.product.lmin`: -5 (allowed: a number > 0 and at most 1e9)"
    );
    // A sweep none of whose designs can be built is refused.
    let e = validate_error(&MIXED.replace("lmin: [50, 95]", "lmin: [95]"));
    assert!(
        e.starts_with(
            "line 8: invalid value for `lmin`: 95 (allowed: lmin ≤ lmax = 90; in design 0"
        ) && e.contains("none can"),
        "{e}"
    );
    // A kind whose rows cannot record an invalid design refuses it.
    let fks = "schema: 1
name: fks
kind: fk_static
design:
  preset: table1
sweep:
  product:
    lmin: [50, 95]
fk_static: {poses: 5}
";
    let e = validate_error(fks);
    assert!(
        e.contains("invalid value for `lmin`: 95") && e.contains("only kind: workspace can"),
        "{e}"
    );
}

#[test]
fn error_rows_resume_and_merge_into_the_unsharded_tables() {
    let d = tmpdir("shards");
    let s = Study::from_yaml(MIXED).unwrap();
    let full = run_into(&s, &d.join("full"), None);
    assert_eq!((full.units, full.failed), (4, 2));
    let dirs: Vec<PathBuf> = (0..2)
        .map(|k| {
            run_into(
                &s,
                &d.join("sharded"),
                Some(Shard::new(k, 2, "shard").unwrap()),
            )
            .dir
        })
        .collect();
    merge(&dirs, &d.join("merged"), false).expect("merge");
    let want = designs(&d.join("full"));
    assert!(want.equals_missing(&designs(&d.join("merged"))));
    let meta = std::fs::read_to_string(d.join("merged/run.json")).unwrap();
    assert!(meta.contains("2 of 4 designs cannot be built"), "{meta}");
    // A run killed after two units (one valid, one error row: units 0 and 2
    // of the journal's order are not known, so keep the first two lines).
    let killed = d.join("killed");
    std::fs::create_dir_all(&killed).unwrap();
    let journal = std::fs::read_to_string(d.join("full/journal.jsonl")).unwrap();
    let lines: Vec<&str> = journal.lines().collect();
    let mut partial = lines[..3].join("\n");
    partial.push('\n');
    std::fs::write(killed.join("journal.jsonl"), partial).unwrap();
    let r = run_into(&s, &killed, None);
    assert_eq!((r.skipped, r.evaluated, r.failed), (2, 2, 2));
    assert!(want.equals_missing(&designs(&killed)));
}

/// A 6-6 design whose platform joints are the base joints scaled by ½
/// (same angles): an affine image of the base, architecturally singular.
fn scaled_copy() -> String {
    let angles = [-15.0f64, 15.0, 105.0, 135.0, 225.0, 255.0];
    let ring = |r: f64, z: f64| {
        angles
            .iter()
            .map(|a| {
                let (s, c) = a.to_radians().sin_cos();
                format!("[{:.12}, {:.12}, {z}]", r * c, r * s)
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        "model: stewart\nbase_joints: [{}]\nplatform_joints: [{}]\nlmin: 50\nlmax: 90\npsi_deg: 45\n",
        ring(50.0, 0.0),
        ring(25.0, -10.0)
    )
}

#[test]
fn an_architecturally_singular_design_is_refused_by_workspace_and_fk_all() {
    let p = write("scaled_copy.yaml", &scaled_copy());
    // The design itself is fine for show and ik.
    succeeds(stewart().args(["show", "--design"]).arg(&p));
    let o = stewart()
        .args([
            "workspace",
            "--grid-step",
            "6",
            "--theta-max",
            "10",
            "--design",
        ])
        .arg(&p)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("architecturally singular"), "{e}");
    // Lengths of a real pose: the home pose's.
    let ik = crate::common::json_output(
        stewart()
            .args(["ik", "--json", "--pose", "0,0,70,0,0,0", "--design"])
            .arg(&p),
    );
    let lengths: Vec<String> = (0..6)
        .map(|i| ik["struts"][i]["length"].as_f64().unwrap().to_string())
        .collect();
    let o = stewart()
        .args(["fk", "--all", "--lengths", &lengths.join(","), "--design"])
        .arg(&p)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("architecturally singular"), "{e}");
}

#[test]
fn architecturally_singular_designs_of_a_sweep_are_error_rows() {
    // φ = θ = 60°: the platform joints at the base joints' angles.
    let text = MIXED.replace(
        "    lmin: [50, 95]\n    lmax: [90, 85]\n",
        "    phi_deg: [30, 60]\n    theta_deg: [60]\n",
    );
    let d = tmpdir("singular-sweep");
    let r = run_into(&Study::from_yaml(&text).unwrap(), &d.join("out"), None);
    assert_eq!(r.failed, 1);
    let df = designs(&d.join("out"));
    let status = texts(&df, "status");
    assert_eq!(status, [Some("ok".to_string()), Some("error".to_string())]);
    let e = texts(&df, "error")[1].clone().unwrap();
    assert!(e.contains("architecturally singular"), "{e}");
}

#[test]
fn refuse_stops_a_sweep_with_an_architecturally_singular_design_before_any_work() {
    let text = MIXED
        .replace(
            "    lmin: [50, 95]\n    lmax: [90, 85]\n",
            "    phi_deg: [30, 60]\n    theta_deg: [60]\n",
        )
        .replace(
            "kind: workspace\n",
            "kind: workspace\non_invalid_design: refuse\n",
        );
    let e = validate_error(&text);
    assert!(e.contains("architecturally singular"), "{e}");
    assert!(e.contains("design 1"), "{e}");
    // Recorded instead: validate counts it among the invalid designs.
    let d = tmpdir("singular-validate");
    let s = write_study(&d, &text.replace("on_invalid_design: refuse\n", ""));
    let o = succeeds(stewart().arg("validate").arg(&s));
    let all = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(all.contains("1 of 2 designs"), "{all}");
    assert!(all.contains("architecturally singular"), "{all}");
}
