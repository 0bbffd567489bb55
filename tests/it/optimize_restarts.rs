//! CMA-ES's population and restarts in a study: without a `population` the
//! first generation has `4 + ⌊3 ln n⌋` candidates and an explicit one is
//! honoured; IPOP restarts double the population, a generation then spans
//! several journal lines, and a run killed inside such a generation
//! resumes to the tables of an unbroken one; bad `restarts` and
//! `population` settings exit 2 naming the field, the value and the range.

use std::collections::BTreeMap;
use std::path::Path;

use polars::prelude::*;
use stewart::study::runner::{run_study, NoProgress, RunOptions};
use stewart::study::Study;

use crate::common::{read_parquet, tmpdir, validate_error};

/// One searched parameter whose optimum is on a bound (the shortest
/// lmax with a stroke of at least 20 from lmin = 60): the plateau beyond
/// the bound makes whole generations equal, so TolFun stops each run
/// early and the budget allows restarts.
const BOUND: &str = "schema: 1
name: bound
kind: optimize
design: {preset: table1}
search:
  lmax: [80, 100]
objectives:
  - minimize: lmax
constraints:
  - stroke >= 20
optimizer: {evaluations: 400, seed: 2}
workspace: {grid_step: 6.0, theta_max_deg: 10, azimuths: 6}
output: {pictures: false}
";

fn run(text: &str, out: &Path) -> stewart::RunReport {
    let s = Study::from_yaml(text).expect("valid study");
    let opts = RunOptions {
        out: Some(out.to_path_buf()),
        ..RunOptions::default()
    };
    run_study(&s, &opts, &NoProgress).expect("run")
}

fn table(dir: &Path, t: &str) -> DataFrame {
    read_parquet(&dir.join(format!("{t}.parquet")))
        .drop("eval_seconds")
        .unwrap()
}

/// Candidates per generation, in generation order.
fn generation_sizes(dir: &Path) -> Vec<usize> {
    let e = table(dir, "evaluations");
    let mut sizes: BTreeMap<u64, usize> = BTreeMap::new();
    for g in e
        .column("generation")
        .unwrap()
        .u64()
        .unwrap()
        .into_no_null_iter()
    {
        *sizes.entry(g).or_default() += 1;
    }
    sizes.into_values().collect()
}

#[test]
fn restarts_double_the_population_and_a_run_killed_inside_a_generation_resumes() {
    let d = tmpdir("restarts");
    let full = d.join("full");
    let r = run(BOUND, &full);
    // One parameter: λ = 4 + ⌊3 ln 1⌋ = 4, and 400 / 4 journal lines.
    assert_eq!(r.units, 100);
    let sizes = generation_sizes(&full);
    assert_eq!(sizes[0], 4, "{sizes:?}");
    let mut distinct = sizes[..sizes.len() - 1].to_vec();
    distinct.dedup();
    assert!(
        distinct.len() >= 3 && distinct.windows(2).all(|w| w[1] == 2 * w[0]),
        "{sizes:?}"
    );
    assert_eq!(sizes.iter().sum::<usize>(), 400);
    // The best is on the bound, exactly.
    let p = table(&full, "pareto");
    let lmax = p.column("lmax").unwrap().f64().unwrap().get(0);
    assert_eq!(lmax, Some(80.0));

    // A journal line of 4 inside a generation of 8 or more: cut after it.
    let e = table(&full, "evaluations");
    let gens: Vec<u64> = e
        .column("generation")
        .unwrap()
        .u64()
        .unwrap()
        .into_no_null_iter()
        .collect();
    let unit = (0..99)
        .find(|&k| gens[4 * k] == gens[4 * k + 4])
        .expect("a generation that spans journal lines");
    let killed = d.join("killed");
    std::fs::create_dir_all(&killed).unwrap();
    let journal = std::fs::read_to_string(full.join("journal.jsonl")).unwrap();
    let lines: Vec<&str> = journal.lines().collect();
    std::fs::write(
        killed.join("journal.jsonl"),
        lines[..unit + 2].join("\n") + "\n",
    )
    .unwrap();
    let r = run(BOUND, &killed);
    assert_eq!((r.skipped, r.evaluated), (unit + 1, 100 - unit - 1));
    for t in ["evaluations", "pareto"] {
        let (a, b) = (table(&full, t), table(&killed, t));
        assert!(a.equals_missing(&b), "{t} differs after the resume");
    }
}

#[test]
fn without_restarts_or_with_a_population_the_generations_keep_their_size() {
    let d = tmpdir("no-restarts");
    let text = BOUND.replace("seed: 2}", "seed: 2, restarts: 0}");
    run(&text, &d.join("none"));
    let sizes = generation_sizes(&d.join("none"));
    assert!(sizes.iter().all(|s| *s == 4), "{sizes:?}");
    let text = BOUND.replace("seed: 2}", "seed: 2, population: 10, restarts: 0}");
    let r = run(&text, &d.join("ten"));
    assert_eq!(r.units, 40);
    let sizes = generation_sizes(&d.join("ten"));
    assert!(sizes.iter().all(|s| *s == 10), "{sizes:?}");
}

#[test]
fn bad_restarts_and_populations_name_the_field_the_value_and_the_range() {
    for (to, expect) in [
        (
            "seed: 2, restarts: 21}",
            "invalid value for `optimizer.restarts`: 21 (allowed: 0 to 20)",
        ),
        (
            "seed: 2, restarts: 2, algorithm: grid}",
            "invalid value for `optimizer.restarts`: 2 (allowed: unset for algorithm grid: restarts are CMA-ES's)",
        ),
        (
            "seed: 2, population: 3}",
            "invalid value for `optimizer.population`: 3 (allowed: 4 to 100000)",
        ),
    ] {
        let e = validate_error(&BOUND.replace("seed: 2}", to));
        assert!(e.contains(expect), "{to}: {e}");
    }
    // The budget is checked against the default population too.
    let e = validate_error(&BOUND.replace("evaluations: 400", "evaluations: 3"));
    assert!(
        e.contains("`optimizer.evaluations`: 3 (allowed: 4 (the default population) to 10000000)"),
        "{e}"
    );
}
