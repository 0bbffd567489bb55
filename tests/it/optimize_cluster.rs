//! An optimisation spread over a cluster: each shard evaluates its share
//! of the next generation (`stewart run --shard K/N`, or K and N from a
//! Slurm array or a Kubernetes Indexed Job), `stewart merge` adds the
//! generation to the journal of the shards' parent directory, and the next
//! array goes on; `stewart run` without a shard then writes the tables.
//! They must equal the run on one machine in every column but the timings.

use std::path::{Path, PathBuf};

use crate::common::{stewart, succeeds, tmpdir};

/// CMA-ES, 20 evaluations in batches of 6: four units, the last of two
/// candidates (so one of three shards has no candidate in it).
const CMAES: &str = "schema: 1
name: cluster_cmaes
kind: optimize
design: {preset: table1}
search:
  r2: [10, 40]
  phi_deg: [10, 60]
  theta_deg: [10, 60]
  lmin: [30, 80]
  lmax: [60, 130]
objectives:
  - minimize: lmax
constraints:
  - required_coverage >= 1
  - stroke_ratio <= 2
required_workspace: {shape: cylinder, center: [0, 0, 70], radius: 6, height: 4, step: 2, theta_max_deg: 10}
optimizer: {algorithm: cmaes, evaluations: 20, population: 6, seed: 3}
workspace: {grid_step: 4, theta_max_deg: 10}
output: {pictures: false, formats: [csv]}
";

/// NSGA-II on two objectives, 24 evaluations in generations of 8.
const NSGA2: &str = "schema: 1
name: cluster_nsga2
kind: optimize
design: {preset: table1}
search:
  r2: [10, 40]
  phi_deg: [10, 60]
  lmax: [60, 130]
objectives:
  - minimize: lmax
  - maximize: volume
constraints:
  - stroke_ratio <= 2
optimizer: {algorithm: nsga2, evaluations: 24, population: 8, seed: 5, reference: [130, 0]}
workspace: {grid_step: 6, theta_max_deg: 10}
output: {pictures: false, formats: [csv]}
";

fn study(dir: &Path, text: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let s = dir.join("study.yaml");
    std::fs::write(&s, text).unwrap();
    s
}

fn run(study: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut c = stewart();
    c.arg("run")
        .arg(study)
        .arg("--out")
        .arg(out)
        .args(["--progress", "none"])
        .args(extra);
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "JOB_COMPLETION_INDEX",
        "STEWART_SHARD_COUNT",
    ] {
        c.env_remove(v);
    }
    c.output().unwrap()
}

fn merge(out: &Path, n: usize) -> std::process::Output {
    let mut c = stewart();
    c.arg("merge");
    for k in 0..n {
        c.arg(out.join(format!("shard-{k}-of-{n}")));
    }
    c.arg("--out").arg(out).output().unwrap()
}

/// A CSV table without its `eval_seconds` column.
fn without_timings(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| header[i] != "eval_seconds")
        .collect();
    assert!(keep.len() < header.len() || !text.contains("eval_seconds"));
    std::iter::once(header.join(","))
        .chain(lines.map(str::to_string))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            keep.iter().map(|&i| f[i].to_string()).collect()
        })
        .collect()
}

/// The study over `n` shards, unit by unit, then the tables.
fn on_the_cluster(s: &Path, out: &Path, n: usize, units: usize) {
    for u in 0..units {
        for k in 0..n {
            let o = run(s, out, &["--shard", &format!("{k}/{n}")]);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        }
        let o = merge(out, n);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let said = String::from_utf8_lossy(&o.stdout).to_string();
        assert!(
            said.contains(&format!("merged unit {} of {units}", u + 1)),
            "{said}"
        );
    }
    let o = run(s, out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("0 evaluated now"),
        "the final run evaluates nothing: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn same_tables(a: &Path, b: &Path) {
    for t in ["evaluations.csv", "pareto.csv"] {
        assert_eq!(
            without_timings(&a.join(t)),
            without_timings(&b.join(t)),
            "{t}"
        );
    }
    let best = |d: &Path| std::fs::read_to_string(d.join("best.yaml")).ok();
    assert_eq!(best(a), best(b));
}

#[test]
fn cmaes_over_three_shards_equals_the_run_on_one_machine() {
    let d = tmpdir("cmaes");
    let s = study(&d, CMAES);
    let one = d.join("one");
    succeeds(
        stewart()
            .args(["run", "--progress", "none", "--out"])
            .arg(&one)
            .arg(&s),
    );
    let cluster = d.join("cluster");
    on_the_cluster(&s, &cluster, 3, 4);
    same_tables(&one, &cluster);
    // Every evaluation happened in a shard: the merged journal's rows are
    // the shards' rows, one line per unit.
    let journal = std::fs::read_to_string(cluster.join("journal.jsonl")).unwrap();
    assert_eq!(journal.lines().count(), 1 + 4);
}

#[test]
fn nsga2_over_two_shards_equals_the_run_on_one_machine() {
    let d = tmpdir("nsga2");
    let s = study(&d, NSGA2);
    let one = d.join("one");
    succeeds(
        stewart()
            .args(["run", "--progress", "none", "--out"])
            .arg(&one)
            .arg(&s),
    );
    let cluster = d.join("cluster");
    on_the_cluster(&s, &cluster, 2, 3);
    same_tables(&one, &cluster);
}

#[test]
fn a_share_takes_its_shard_from_a_slurm_array() {
    let d = tmpdir("slurm");
    let s = study(&d, CMAES);
    let out = d.join("out");
    for k in 0..2 {
        let o = stewart()
            .arg("run")
            .arg(&s)
            .arg("--out")
            .arg(&out)
            .args(["--progress", "none"])
            .env("SLURM_ARRAY_TASK_ID", (10 + k).to_string())
            .env("SLURM_ARRAY_TASK_MIN", "10")
            .env("SLURM_ARRAY_TASK_COUNT", "2")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(out.join(format!("shard-{k}-of-2/journal.jsonl")).exists());
    }
    let o = merge(&out, 2);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn a_rerun_share_is_not_evaluated_again_and_merges_refuse_what_is_not_there() {
    let d = tmpdir("refusals");
    let s = study(&d, CMAES);
    let out = d.join("out");
    let share = |k: usize| run(&s, &out, &["--shard", &format!("{k}/2")]);
    assert!(share(0).status.success());
    // Shard 1 has not run: its directory is missing.
    let o = merge(&out, 2);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(err.contains("shard-1-of-2"), "{err}");
    // A resubmitted task finds its share done and adds no line.
    let journal = out.join("shard-0-of-2/journal.jsonl");
    let before = std::fs::read_to_string(&journal).unwrap();
    let o = share(0);
    assert!(o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("already evaluated its share of unit 1"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(std::fs::read_to_string(&journal).unwrap(), before);
    assert!(share(1).status.success());
    // --partial does not apply.
    let mut c = stewart();
    c.arg("merge")
        .arg(out.join("shard-0-of-2"))
        .arg(out.join("shard-1-of-2"))
        .arg("--out")
        .arg(&out)
        .arg("--partial");
    let o = c.output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--partial"));
    assert!(merge(&out, 2).status.success());
    // Unit 2: shard 1 runs, shard 0 does not; the merge names the shard
    // whose share is missing.
    assert!(share(1).status.success());
    let o = merge(&out, 2);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(
        err.contains("shard 0/2") && err.contains("unit 2 of 4"),
        "{err}"
    );
    // The journal still holds one unit.
    let merged = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    assert_eq!(merged.lines().count(), 2);
}

#[test]
fn a_stale_share_is_refused_and_shares_merge_only_into_their_parent() {
    let d = tmpdir("stale");
    let s = study(&d, CMAES);
    let out = d.join("out");
    for k in 0..2 {
        assert!(run(&s, &out, &["--shard", &format!("{k}/2")])
            .status
            .success());
    }
    // Merged elsewhere than the shards' parent: refused, nothing written.
    let elsewhere = d.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let mut c = stewart();
    c.arg("merge")
        .arg(out.join("shard-0-of-2"))
        .arg(out.join("shard-1-of-2"))
        .arg("--out")
        .arg(&elsewhere);
    let o = c.output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("parent"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!elsewhere.join("journal.jsonl").exists());
    // A share whose candidate differs from the one the optimiser draws
    // (as one written by another version would): the rerun refuses it,
    // naming its folder.
    let journal = out.join("shard-0-of-2/journal.jsonl");
    let text = std::fs::read_to_string(&journal).unwrap();
    let at = text.rfind("\"u\":[").unwrap() + 5;
    let end = at + text[at..].find(',').unwrap();
    let tampered = format!("{}0.123{}", &text[..at], &text[end..]);
    assert_ne!(tampered, text);
    std::fs::write(&journal, tampered).unwrap();
    let o = run(&s, &out, &["--shard", "0/2"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(
        err.contains("shard-0-of-2") && err.contains("not the ones"),
        "{err}"
    );
}
