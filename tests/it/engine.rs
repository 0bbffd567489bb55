//! The study engine through the library, for every kind: shards merge into
//! the unsharded tables, resume after a kill gives the same tables, the
//! thread count changes nothing, `output.formats` is honoured, a held
//! output directory is refused, an untrustworthy journal is refused naming
//! the line, and a merge with a missing or unfinished shard fails unless
//! partial.

use std::path::{Path, PathBuf};

use polars::prelude::*;
use stewart::study::runner::{merge, run_study, DirLock, NoProgress, RunOptions, Shard};
use stewart::study::Study;

use crate::common::{read_parquet, tmpdir, SWEEP};

/// A small sweep of each kind (coarse so the tests are quick).
const WORKSPACE: &str = SWEEP;

const FK_STATIC: &str = "schema: 1
name: fks
kind: fk_static
seed: 7
design:
  preset: table1
sweep:
  product:
    r2: [20, 25]
fk_static:
  poses: 45
  formulations: [f1, f3]
  methods: [nr, dfp]
output:
  pictures: false
";

const TRACK: &str = "schema: 1
name: tr
kind: track
design:
  preset: table1
track:
  trajectories: [A]
  speeds: [1, 2]
  predictors: [none, linear]
  period_s: 0.02
  modes_every: 25
";

/// Columns that hold timings: they differ between runs.
const TIMINGS: [&str; 6] = [
    "eval_seconds",
    "solve_ns",
    "median_us",
    "p99_us",
    "median_solve_ns",
    "p99_solve_ns",
];

/// The tables each kind writes.
fn table_names(kind: &str) -> &'static [&'static str] {
    match kind {
        "ws" => &["designs"],
        "fks" => &["fk_static", "fk_static_summary"],
        _ => &["track_samples", "track_summary"],
    }
}

fn study(text: &str) -> Study {
    Study::from_yaml(text).expect("valid study")
}

fn run_into(s: &Study, out: &Path, shard: Option<Shard>, threads: Option<usize>) -> PathBuf {
    let opts = RunOptions {
        out: Some(out.to_path_buf()),
        shard,
        threads,
        ..RunOptions::default()
    };
    run_study(s, &opts, &NoProgress).expect("run").dir
}

fn read(path: &Path) -> DataFrame {
    let df = read_parquet(path);
    let drop: Vec<&str> = TIMINGS
        .iter()
        .copied()
        .filter(|c| df.get_column_names().iter().any(|n| n.as_str() == *c))
        .collect();
    df.drop_many(drop)
}

/// Asserts that two output directories hold the same tables (but timings).
fn same_tables(name: &str, a: &Path, b: &Path) {
    for t in table_names(name) {
        let (x, y) = (
            read(&a.join(format!("{t}.parquet"))),
            read(&b.join(format!("{t}.parquet"))),
        );
        assert!(x.height() > 0, "{t} is empty");
        assert!(x.equals_missing(&y), "{t} differs:\n{x}\n{y}");
    }
}

const ALL: [(&str, &str); 3] = [("ws", WORKSPACE), ("fks", FK_STATIC), ("tr", TRACK)];

#[test]
fn every_kind_shards_and_merges_into_the_unsharded_tables() {
    for (name, text) in ALL {
        let d = tmpdir(&format!("engine-shards-{name}"));
        let s = study(text);
        let full = run_into(&s, &d.join("full"), None, None);
        let dirs: Vec<PathBuf> = (0..3)
            .map(|k| {
                run_into(
                    &s,
                    &d.join("sharded"),
                    Some(Shard::new(k, 3, "shard").unwrap()),
                    None,
                )
            })
            .collect();
        assert_eq!(dirs[1], d.join("sharded/shard-1-of-3"));
        let r = merge(&dirs, &d.join("merged"), false).expect("merge");
        assert_eq!(r.units, r.study_units);
        same_tables(name, &full, &d.join("merged"));
        // A missing shard is refused unless the merge is partial.
        let e = merge(&dirs[..2], &d.join("m2"), false).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("shard 2/3 is missing"), "{e}");
        let r = merge(&dirs[..2], &d.join("m2"), true).expect("partial merge");
        assert!(r.units < r.study_units);
        // A shard given twice is refused.
        let e = merge(&[dirs[0].clone(), dirs[0].clone()], &d.join("m3"), true).unwrap_err();
        assert!(e.to_string().contains("given twice"), "{e}");
    }
}

#[test]
fn every_kind_resumes_a_killed_run_to_the_same_tables() {
    for (name, text) in ALL {
        let d = tmpdir(&format!("engine-resume-{name}"));
        let s = study(text);
        let full = run_into(&s, &d.join("full"), None, None);
        // A run killed after two units, in the middle of writing the third,
        // leaving a temporary file of an atomic write behind.
        let killed = d.join("killed");
        std::fs::create_dir_all(killed.join("pictures")).unwrap();
        let journal = std::fs::read_to_string(full.join("journal.jsonl")).unwrap();
        let lines: Vec<&str> = journal.lines().collect();
        let mut partial = lines[..3].join("\n");
        partial.push('\n');
        partial.push_str(&lines[3][..lines[3].len() / 2]);
        std::fs::write(killed.join("journal.jsonl"), partial).unwrap();
        let stale = killed.join("pictures/.section_x0.parquet.999.0.tmp");
        std::fs::write(&stale, b"torn").unwrap();
        let opts = RunOptions {
            out: Some(killed.clone()),
            ..RunOptions::default()
        };
        let r = run_study(&s, &opts, &NoProgress).expect("resume");
        assert_eq!(r.skipped, 2, "{name}");
        assert_eq!(r.evaluated, r.units - 2);
        assert!(!stale.exists(), "stale temporary left");
        same_tables(name, &full, &killed);
        // A finished run resumed again evaluates nothing.
        let r = run_study(&s, &opts, &NoProgress).expect("rerun");
        assert_eq!(r.evaluated, 0);
    }
}

#[test]
fn every_kind_gives_the_same_tables_on_one_and_two_threads() {
    for (name, text) in ALL {
        let d = tmpdir(&format!("engine-threads-{name}"));
        let s = study(text);
        let one = run_into(&s, &d.join("t1"), None, Some(1));
        let two = run_into(&s, &d.join("t2"), None, Some(2));
        same_tables(name, &one, &two);
    }
}

#[test]
fn every_kind_writes_only_the_formats_asked_for() {
    for (name, text) in ALL {
        let d = tmpdir(&format!("engine-formats-{name}"));
        let text = text.replace("output:\n  pictures: false\n", "");
        let s = study(&format!(
            "{text}output:\n  formats: [csv]\n  pictures: false\n"
        ));
        let out = run_into(&s, &d.join("csv"), None, None);
        for t in table_names(name) {
            assert!(out.join(format!("{t}.csv")).exists(), "{name}: {t}.csv");
            assert!(
                !out.join(format!("{t}.parquet")).exists(),
                "{name}: {t}.parquet"
            );
        }
        assert!(out.join("run.json").exists());
    }
}

#[test]
fn a_held_output_directory_is_refused() {
    let d = tmpdir("engine-lock");
    let s = study(WORKSPACE);
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let held = DirLock::acquire(&out).unwrap();
    let opts = RunOptions {
        out: Some(out.clone()),
        ..RunOptions::default()
    };
    let e = run_study(&s, &opts, &NoProgress).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(e.to_string().contains("in use by another run"), "{e}");
    drop(held);
    run_study(&s, &opts, &NoProgress).expect("free again");
}

#[test]
fn an_untrustworthy_journal_is_refused_naming_the_line() {
    let d = tmpdir("engine-journal");
    let s = study(WORKSPACE);
    let full = run_into(&s, &d.join("full"), None, None);
    let journal = std::fs::read_to_string(full.join("journal.jsonl")).unwrap();
    let lines: Vec<&str> = journal.lines().collect();
    let rest = lines[1].split_once(',').expect("an entry").1;
    let foreign = format!("{{\"unit\":9999,{rest}");
    let cases = [
        (
            format!("{}\n{}\n{}\n", lines[0], lines[1], lines[1]),
            "line 3",
            "appears twice",
        ),
        (
            format!("{}\n{foreign}\n", lines[0]),
            "line 2",
            "not in the study",
        ),
        (
            format!("{}\ngarbage\n{}\n", lines[0], lines[2]),
            "line 2",
            "not a journal entry",
        ),
    ];
    for (i, (text, line, what)) in cases.iter().enumerate() {
        let out = d.join(format!("case{i}"));
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("journal.jsonl"), text).unwrap();
        let opts = RunOptions {
            out: Some(out.clone()),
            ..RunOptions::default()
        };
        let e = run_study(&s, &opts, &NoProgress).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        let msg = e.to_string();
        assert!(msg.contains(line) && msg.contains(what), "{msg}");
        // The journal is left as it was.
        assert_eq!(
            &std::fs::read_to_string(out.join("journal.jsonl")).unwrap(),
            text
        );
    }
}
