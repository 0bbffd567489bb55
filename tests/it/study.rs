//! Studies from the command line: validation messages, expansion, runs,
//! resume, shards and merge, thread-count independence.

use std::path::Path;

use crate::common::{read_parquet, stewart, tmpdir, validate_error, write_study, SWEEP};
use polars::prelude::*;
use predicates::prelude::*;

fn table(dir: &Path) -> DataFrame {
    let df = read_parquet(&dir.join("designs.parquet"));
    // Timing differs between runs; everything else must not.
    df.drop("eval_seconds").unwrap()
}

fn run(study: &Path, out: &Path, extra: &[&str]) {
    stewart()
        .arg("run")
        .arg(study)
        .arg("--out")
        .arg(out)
        .args(["--progress", "none"])
        .args(extra)
        .assert()
        .success();
}

#[test]
fn validate_and_expand() {
    let d = tmpdir("validate");
    let s = write_study(&d, SWEEP);
    stewart()
        .arg("validate")
        .arg(&s)
        .assert()
        .success()
        .stdout(predicate::str::contains("6 designs"));
    let out = stewart().arg("expand").arg(&s).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 7, "{text}");
    assert!(
        lines[0].contains("design_id") && lines[0].contains("r2") && lines[0].contains("phi_deg")
    );
    assert!(
        lines[2].split_whitespace().eq(["1", "20", "40"]),
        "{}",
        lines[2]
    );
}

#[test]
fn bad_study_messages() {
    insta::assert_snapshot!(
        "unknown_key",
        validate_error(&SWEEP.replace("azimuths: 6", "azimuth: 6"))
    );
    insta::assert_snapshot!(
        "wrong_type",
        validate_error(&SWEEP.replace("azimuths: 6", "azimuths: many"))
    );
    insta::assert_snapshot!(
        "bad_schema",
        validate_error(&SWEEP.replace("schema: 1", "schema: 2"))
    );
    insta::assert_snapshot!(
        "bad_kind",
        validate_error(&SWEEP.replace("kind: workspace", "kind: volumes"))
    );
    insta::assert_snapshot!(
        "empty_sweep_values",
        validate_error(&SWEEP.replace("r2: [20, 25, 30]", "r2: []"))
    );
    insta::assert_snapshot!(
        "unknown_sweep_key",
        validate_error(&SWEEP.replace("r2: [20, 25, 30]", "radius: [20, 25, 30]"))
    );
    insta::assert_snapshot!(
        "zip_mismatch",
        validate_error(&SWEEP.replace(
            "    phi_deg: [20, 40]\n",
            "    phi_deg: [20, 40]\n  zip:\n    lmin: [45, 50]\n    lmax: [85, 90, 95]\n"
        ))
    );
    insta::assert_snapshot!(
        "out_of_range",
        validate_error(&SWEEP.replace("phi_deg: [20, 40]", "phi_deg: [20, 140]"))
    );
    insta::assert_snapshot!(
        "bad_setting",
        validate_error(&SWEEP.replace("grid_step: 4.0", "grid_step: -1"))
    );
    insta::assert_snapshot!(
        "empty_sweep",
        validate_error(&SWEEP.replace(
            "sweep:\n  product:\n    r2: [20, 25, 30]\n    phi_deg: [20, 40]\n",
            "sweep: {}\n"
        ))
    );
}

#[test]
fn run_writes_tidy_tables_with_metadata() {
    let d = tmpdir("run");
    let s = write_study(&d, SWEEP);
    let out = d.join("out");
    run(&s, &out, &[]);
    let df = table(&out);
    assert_eq!(df.height(), 6);
    for c in [
        "design_id",
        "r1",
        "r2",
        "phi_deg",
        "theta_deg",
        "lmin",
        "lmax",
        "psi_deg",
        "l_tool",
        "volume",
        "volume_theta_0_deg",
        "volume_theta_5_deg",
        "volume_theta_10_deg",
        "limit_strut_length",
        "limit_joint_cone",
        "limit_strut_collision",
        "status",
        "error",
    ] {
        assert!(df.column(c).is_ok(), "missing column {c}");
    }
    let ids: Vec<u64> = df
        .column("design_id")
        .unwrap()
        .u64()
        .unwrap()
        .into_no_null_iter()
        .collect();
    assert_eq!(ids, (0..6).collect::<Vec<u64>>());
    let r2: Vec<f64> = df
        .column("r2")
        .unwrap()
        .f64()
        .unwrap()
        .into_no_null_iter()
        .collect();
    assert_eq!(r2, vec![20.0, 20.0, 25.0, 25.0, 30.0, 30.0]);
    // Key–value metadata: version, study hash, verbatim YAML, shard, time.
    let mut f = std::fs::File::open(out.join("designs.parquet")).unwrap();
    let mut reader = ParquetReader::new(&mut f);
    let md = reader.get_metadata().unwrap().clone();
    let kv = md.key_value_metadata().clone().unwrap();
    let get = |k: &str| kv.iter().find(|x| x.key == k).and_then(|x| x.value.clone());
    assert_eq!(get("study_yaml").as_deref(), Some(SWEEP));
    assert_eq!(get("shard").as_deref(), Some("all"));
    assert_eq!(get("study_sha256").unwrap().len(), 64);
    assert!(get("stewart_version").is_some() && get("created").unwrap().ends_with('Z'));
    let run_json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(
        run_json["study_sha256"].as_str(),
        get("study_sha256").as_deref()
    );
    let csv = std::fs::read_to_string(out.join("designs.csv")).unwrap();
    assert_eq!(csv.lines().count(), 7);
}

#[test]
fn identical_for_one_and_two_threads() {
    let d = tmpdir("threads");
    let s = write_study(&d, SWEEP);
    run(&s, &d.join("t1"), &["--threads", "1"]);
    run(&s, &d.join("t2"), &["--threads", "2"]);
    assert!(table(&d.join("t1")).equals_missing(&table(&d.join("t2"))));
}

#[test]
fn kill_and_resume_equals_uninterrupted() {
    let d = tmpdir("resume");
    let s = write_study(&d, SWEEP);
    let full = d.join("full");
    run(&s, &full, &[]);
    // A run killed after three designs, in the middle of writing the fourth:
    // its journal holds the header, three rows and a torn line.
    let killed = d.join("killed");
    std::fs::create_dir_all(&killed).unwrap();
    let journal = std::fs::read_to_string(full.join("journal.jsonl")).unwrap();
    let lines: Vec<&str> = journal.lines().collect();
    let mut partial = lines[..4].join("\n");
    partial.push('\n');
    partial.push_str(&lines[4][..lines[4].len() / 2]);
    std::fs::write(killed.join("journal.jsonl"), partial).unwrap();
    stewart()
        .arg("run")
        .arg(&s)
        .arg("--out")
        .arg(&killed)
        .args(["--progress", "none"])
        .assert()
        .success()
        .stderr(predicate::str::contains("3 of 6 designs already done"));
    assert!(table(&full).equals_missing(&table(&killed)));
}

#[test]
fn shards_merge_to_the_unsharded_run() {
    let d = tmpdir("shards");
    let s = write_study(&d, SWEEP);
    let full = d.join("full");
    run(&s, &full, &[]);
    // Shards of one --out go into their own folders inside it.
    let mut dirs = Vec::new();
    for k in 0..3 {
        run(&s, &d.join("sharded"), &["--shard", &format!("{k}/3")]);
        let out = d.join(format!("sharded/shard-{k}-of-3"));
        assert_eq!(table(&out).height(), 2);
        dirs.push(out);
    }
    let merged = d.join("merged");
    stewart()
        .arg("merge")
        .args(&dirs)
        .arg("--out")
        .arg(&merged)
        .assert()
        .success();
    assert!(table(&full).equals_missing(&table(&merged)));
    // The cluster environment picks the shard too.
    let env = d.join("env");
    stewart()
        .arg("run")
        .arg(&s)
        .arg("--out")
        .arg(&env)
        .args(["--progress", "none"])
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .assert()
        .success();
    assert!(table(&env.join("shard-1-of-3")).equals_missing(&table(&dirs[1])));
    // Merging a shard twice is an error.
    stewart()
        .arg("merge")
        .args([&dirs[0], &dirs[0]])
        .arg("--out")
        .arg(d.join("bad"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("given twice"));
    // A missing shard is refused unless the merge is partial.
    stewart()
        .arg("merge")
        .args(&dirs[..2])
        .arg("--out")
        .arg(d.join("two"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("shard 2/3 is missing"));
    stewart()
        .arg("merge")
        .args(&dirs[..2])
        .args(["--partial", "--out"])
        .arg(d.join("two"))
        .assert()
        .success()
        .stdout(predicate::str::contains("merged 4 of 6 units"));
}

#[test]
fn an_infeasible_design_is_a_row_not_a_crash() {
    let d = tmpdir("fail");
    // r2 = 200 is a valid radius, but the struts' mid-stroke cannot span the
    // offset to the base joints at the home pose.
    let s = write_study(&d, &SWEEP.replace("r2: [20, 25, 30]", "r2: [20, 200]"));
    run(&s, &d.join("o"), &[]);
    let df = table(&d.join("o"));
    let st: Vec<&str> = df
        .column("status")
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .map(|x| x.unwrap())
        .collect();
    assert_eq!(st, vec!["ok", "ok", "error", "error"]);
    let err = df
        .column("error")
        .unwrap()
        .str()
        .unwrap()
        .get(2)
        .unwrap()
        .to_string();
    assert!(
        err.contains("infeasible") && err.contains("home pose"),
        "{err}"
    );
    assert!(df.column("volume").unwrap().f64().unwrap().get(2).is_none());
}

/// Every input a tracking study names is read and checked by `validate`,
/// before any work: `run` never starts on what `validate` accepts and then
/// fails.
#[test]
fn validate_checks_every_input_a_study_names() {
    let d = tmpdir("inputs");
    std::fs::write(
        d.join("bad_row.csv"),
        "t,x,y,z,roll,pitch,yaw\n0,0,0,70,0,0,0\n0.1,0,zero,70,0,0,0\n",
    )
    .unwrap();
    let base = "schema: 1\nname: tr\nkind: track\ndesign:\n  preset: track\ntrack:\n";
    for (track, what) in [
        ("  trajectories: [missing.csv]\n", "missing.csv"),
        ("  trajectories: [C]\n", "`trajectories`: C"),
        ("  trajectories: [bad_row.csv]\n", "bad_row.csv"),
        ("  trajectories: [A]\n  period_s: 1e-9\n", "period_s"),
    ] {
        let s = d.join("study.yaml");
        std::fs::write(&s, format!("{base}{track}")).unwrap();
        let runs = [
            stewart().arg("validate").arg(&s).output().unwrap(),
            stewart()
                .arg("run")
                .arg(&s)
                .arg("--out")
                .arg(d.join("out"))
                .output()
                .unwrap(),
        ];
        for (cmd, out) in ["validate", "run"].iter().zip(runs) {
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{cmd} {track}: {err}");
            assert!(err.contains(what), "{cmd} {track}: {err}");
        }
        assert!(
            !d.join("out/journal.jsonl").exists(),
            "work started: {track}"
        );
    }
}

/// Two runs on one output directory: the second is refused (exit 2, naming
/// the holder) and the first finishes with a clean journal.
#[test]
fn a_second_run_on_the_same_directory_is_refused() {
    let d = tmpdir("concurrent");
    let slow = SWEEP
        .replace("grid_step: 4.0", "grid_step: 1.0")
        .replace("r2: [20, 25, 30]", "r2: [20, 22, 24, 26, 28, 30]");
    let s = write_study(&d, &slow);
    let out = d.join("out");
    let mut first = std::process::Command::new(env!("CARGO_BIN_EXE_stewart"))
        .arg("run")
        .arg(&s)
        .arg("--out")
        .arg(&out)
        .args(["--progress", "none", "--threads", "1"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let lock = out.join(".stewart.lock");
    for _ in 0..500 {
        if std::fs::read_to_string(&lock).is_ok_and(|t| t.contains("process")) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    stewart()
        .arg("run")
        .arg(&s)
        .arg("--out")
        .arg(&out)
        .args(["--progress", "none"])
        .assert()
        .code(2)
        .stderr(
            predicate::str::contains("in use by another run")
                .and(predicate::str::contains(format!("process {}", first.id()))),
        );
    assert!(first.wait().unwrap().success());
    let journal = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    assert_eq!(journal.lines().count(), 1 + 12, "{journal}");
    let mut ids: Vec<u64> = journal
        .lines()
        .skip(1)
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["unit"]
                .as_u64()
                .unwrap()
        })
        .collect();
    ids.sort();
    assert_eq!(ids, (0..12).collect::<Vec<_>>());
    // The finished directory is free again and complete.
    stewart()
        .arg("run")
        .arg(&s)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stderr(predicate::str::contains("12 of 12 designs already done"));
}
