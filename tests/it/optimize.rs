//! Optimisation studies: the result depends only on the seed (one and two
//! threads give the same evaluations), a killed run resumes to the same
//! tables, the optimiser beats the same-budget grid, `best.yaml` is a
//! design file the other commands accept, the required-workspace columns
//! of a workspace sweep agree with the optimiser's metrics, and bad
//! optimisation sections exit 2 naming the field and its line.

use std::path::Path;

use polars::prelude::*;
use stewart::study::runner::{run_study, NoProgress, RunOptions};
use stewart::study::Study;

use crate::common::{self, read_parquet, run_cli, stewart, tmpdir, validate_error, write_study};

/// A small single-objective study (the shipped one, with a smaller budget
/// and a coarser required cylinder).
const SHORT: &str = "schema: 1
name: short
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
required_workspace: {shape: cylinder, center: [0, 0, 70], radius: 10, height: 10, step: 5, theta_max_deg: 15}
optimizer: {evaluations: 120, population: 12, seed: 3}
output: {pictures: false}
";

/// Two objectives with the volume metric on a coarse grid.
const PARETO: &str = "schema: 1
name: pareto
kind: optimize
design: {preset: table1}
search:
  r2: [10, 40]
  lmax: [70, 130]
  psi_deg: {choices: [40, 45, 50]}
objectives:
  - minimize: lmax
  - maximize: volume
constraints:
  - required_coverage >= 1
required_workspace: {shape: box, center: [0, 0, 70], size: [10, 10, 6], step: 5, theta_max_deg: 10}
optimizer: {evaluations: 48, population: 12, seed: 5, reference: [130, 0]}
workspace: {grid_step: 5, theta_max_deg: 10, azimuths: 6}
";

/// The certified volume as the objective, on a coarse grid.
const PROVEN: &str = "schema: 1
name: proven
kind: optimize
design: {preset: table1}
search:
  r2: [15, 35]
  lmax: [80, 110]
objectives:
  - maximize: volume_inner
optimizer: {evaluations: 12, population: 6, seed: 4}
workspace: {grid_step: 4, theta_max_deg: 5, azimuths: 6, certify_gap: 0.2}
output: {pictures: false}
";

fn run(text: &str, out: &Path, threads: Option<usize>) -> stewart::RunReport {
    let s = Study::from_yaml(text).expect("valid study");
    let opts = RunOptions {
        out: Some(out.to_path_buf()),
        threads,
        ..RunOptions::default()
    };
    run_study(&s, &opts, &NoProgress).expect("run")
}

fn read(path: &Path) -> DataFrame {
    read_parquet(path).drop("eval_seconds").unwrap()
}

fn same_tables(a: &Path, b: &Path) {
    for t in ["evaluations", "pareto"] {
        let (x, y) = (
            read(&a.join(format!("{t}.parquet"))),
            read(&b.join(format!("{t}.parquet"))),
        );
        assert!(x.height() > 0, "{t} is empty");
        assert!(x.equals_missing(&y), "{t} differs:\n{x}\n{y}");
    }
}

#[test]
fn one_and_two_threads_give_the_same_evaluations() {
    for (name, text) in [("short", SHORT), ("pareto", PARETO), ("proven", PROVEN)] {
        let d = tmpdir(&format!("threads-{name}"));
        run(text, &d.join("one"), Some(1));
        run(text, &d.join("two"), Some(2));
        same_tables(&d.join("one"), &d.join("two"));
        let best = |dir: &Path| std::fs::read_to_string(dir.join("best.yaml")).unwrap();
        assert_eq!(best(&d.join("one")), best(&d.join("two")));
    }
}

#[test]
fn a_killed_run_resumes_to_the_same_tables() {
    for (name, text) in [("short", SHORT), ("pareto", PARETO)] {
        let d = tmpdir(&format!("resume-{name}"));
        let full = d.join("full");
        let r = run(text, &full, None);
        assert!(r.units >= 4);
        // Killed after three generations, in the middle of the fourth line.
        let killed = d.join("killed");
        std::fs::create_dir_all(&killed).unwrap();
        let journal = std::fs::read_to_string(full.join("journal.jsonl")).unwrap();
        let lines: Vec<&str> = journal.lines().collect();
        let mut partial = lines[..4].join("\n");
        partial.push('\n');
        partial.push_str(&lines[4][..lines[4].len() / 2]);
        std::fs::write(killed.join("journal.jsonl"), partial).unwrap();
        let r = run(text, &killed, Some(2));
        assert_eq!((r.skipped, r.evaluated), (3, r.units - 3), "{name}");
        same_tables(&full, &killed);
    }
}

#[test]
fn a_journal_from_another_optimiser_is_refused() {
    let d = tmpdir("foreign");
    let out = d.join("out");
    run(SHORT, &out, None);
    // The same study text with another seed has another hash: refused as
    // another study. A journal whose candidates were altered is refused too.
    let journal = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    let mut lines: Vec<String> = journal.lines().map(String::from).collect();
    lines.truncate(3);
    lines[2] = lines[2].replacen("\"u\":[0.", "\"u\":[0.1", 1);
    std::fs::write(out.join("journal.jsonl"), lines.join("\n") + "\n").unwrap();
    let s = Study::from_yaml(SHORT).unwrap();
    let opts = RunOptions {
        out: Some(out.clone()),
        ..RunOptions::default()
    };
    let e = run_study(&s, &opts, &NoProgress).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    let e = e.to_string();
    assert!(e.contains("line 3") && e.contains("generation 1"), "{e}");
}

#[test]
fn the_optimiser_beats_the_same_budget_grid_and_writes_a_design_file() {
    let d = tmpdir("beats");
    run(SHORT, &d.join("cmaes"), None);
    let grid = SHORT.replace("seed: 3}", "seed: 3, algorithm: grid}");
    run(&grid, &d.join("grid"), None);
    let best = |dir: &Path| -> (f64, usize) {
        let p = read(&dir.join("pareto.parquet"));
        let e = read(&dir.join("evaluations.parquet"));
        assert!(p.column("feasible").unwrap().bool().unwrap().all());
        // No feasible design at all counts as an infinitely long strut.
        let lmax = p
            .column("lmax")
            .unwrap()
            .f64()
            .unwrap()
            .iter()
            .next()
            .flatten();
        (lmax.unwrap_or(f64::INFINITY), e.height())
    };
    let (opt, n_opt) = best(&d.join("cmaes"));
    let (grid, n_grid) = best(&d.join("grid"));
    assert!(
        n_grid <= n_opt,
        "the grid used {n_grid} > {n_opt} evaluations"
    );
    assert!(
        opt.is_finite() && opt < grid,
        "optimiser {opt} vs grid {grid}"
    );
    // best.yaml is a design file: show and workspace accept it.
    let design = d.join("cmaes/best.yaml");
    crate::common::succeeds(stewart().arg("show").arg("--design").arg(&design));
    crate::common::succeeds(
        stewart()
            .args(["workspace", "--grid-step", "5", "--design"])
            .arg(&design),
    );
    let text = std::fs::read_to_string(&design).unwrap();
    assert!(text.contains(&format!("lmax: {opt}")), "{text}");
}

#[test]
fn a_workspace_sweep_reports_the_required_columns_the_optimiser_uses() {
    // The grid candidates of a two-parameter search, as a workspace sweep
    // with the same required workspace: the same coverage per design.
    let d = tmpdir("sweep-agrees");
    let opt = "schema: 1
name: g
kind: optimize
design: {preset: table1}
search: {r2: [15, 35], lmax: [80, 120]}
objectives: [{minimize: lmax}]
constraints: [required_coverage >= 1]
required_workspace: {shape: sphere, center: [0, 0, 72], radius: 6, step: 3, theta_max_deg: 10}
optimizer: {algorithm: grid, evaluations: 9, population: 4}
output: {pictures: false}
";
    run(opt, &d.join("opt"), None);
    let sweep = "schema: 1
name: s
kind: workspace
design: {preset: table1}
sweep: {product: {r2: [15, 25, 35], lmax: [80, 100, 120]}}
required_workspace: {shape: sphere, center: [0, 0, 72], radius: 6, step: 3, theta_max_deg: 10}
workspace: {grid_step: 6, theta_max_deg: 10}
output: {pictures: false}
";
    run(sweep, &d.join("sweep"), None);
    let e = read(&d.join("opt/evaluations.parquet"));
    let w = read_parquet(&d.join("sweep/designs.parquet"));
    for c in ["r2", "lmax", "required_coverage", "condition_max_required"] {
        assert!(
            e.column(c).unwrap().equals(w.column(c).unwrap()),
            "{c}:\n{e}\n{w}"
        );
    }
    let cov = w.column("required_coverage").unwrap().f64().unwrap();
    assert!(cov.into_no_null_iter().any(|c| c == 1.0));
    assert!(cov.into_no_null_iter().any(|c| c < 1.0));
    let ff = w.column("required_first_failure").unwrap();
    assert!(ff.str().unwrap().iter().any(|f| f == Some("none")));
    let req: stewart::workspace::required::RequiredWorkspace = serde_yaml::from_str(
        "{shape: sphere, center: [0, 0, 72], radius: 6, step: 3, theta_max_deg: 10}",
    )
    .unwrap();
    assert_eq!(
        w.column("required_points").unwrap().u64().unwrap().get(0),
        Some(req.sample_points().unwrap().len() as u64)
    );
}

#[test]
fn bad_optimisation_sections_name_the_field_and_line() {
    for (from, to, expect) in [
        ("lmax: [60, 130]", "lmax: [130, 60]", "line 10: invalid value for `search.lmax`: [130, 60]"),
        // Search values the parameter cannot take on its own.
        ("r2: [10, 40]", "r2: [-40, -10]", "line 6: invalid value for `search.r2`: [-40, -10] (allowed: values within r2's own range, a number > 0 and at most 1e9)"),
        ("r2: [10, 40]", "r2: [0, 40]", "`search.r2`: [0, 40]"),
        ("theta_deg: [10, 60]", "theta_deg: [0, 360]", "line 8: invalid value for `search.theta_deg`: [0, 360] (allowed: values within theta_deg's own range, [0, 120])"),
        ("theta_deg: [10, 60]", "theta_deg: {choices: [30, 130]}", "`search.theta_deg`: {choices: [30, 130]} (allowed: values within theta_deg's own range, [0, 120])"),
        ("r2: [10, 40]", "r2: [10, 40]\n  psi_deg: [0, 1000]", "`search.psi_deg`: [0, 1000] (allowed: values within psi_deg's own range, [0, 180])"),
        ("minimize: lmax", "minimize: reach", "line 12: invalid value for `objectives[0].minimize`: reach"),
        ("minimize: lmax", "minimize: r1", "r1 is fixed by the design"),
        ("stroke_ratio <= 2", "stroke_ratio <= 0.5", "line 15: invalid value for `constraints[1]`: stroke_ratio <= 0.5 (allowed: a bound that can hold"),
        ("required_coverage >= 1", "required_coverage >= 1.5", "line 14: invalid value for `constraints[0]`"),
        ("stroke_ratio <= 2", "lmax < 2", "\"metric >= number\""),
        ("stroke_ratio <= 2", "lmax <= 55", "lmax lies in [60, 130]"),
        ("population: 12", "population: 2", "`optimizer.population`: 2"),
        ("radius: 10", "radius: -1", "`required_workspace.radius`: -1"),
        ("output: {pictures: false}\n", "output: {pictures: false}\nsweep: {product: {r1: [40, 50]}}\n", "no sweep in an optimisation study"),
        ("output: {pictures: false}\n", "output: {pictures: false}\nworkspace: {certify: true}\n", "`workspace.certify`: true (allowed: false in an optimisation study"),
    ] {
        assert!(SHORT.contains(from), "{from}");
        let e = validate_error(&SHORT.replace(from, to));
        assert!(e.contains(expect), "{to}: {e}");
    }
    // A reference point is for a front only.
    let e = validate_error(&SHORT.replace("seed: 3}", "seed: 3, reference: [1]}"));
    assert!(
        e.contains("optimizer.reference") && e.contains("two or more"),
        "{e}"
    );
    // Two objectives need a reference point where an objective has no worst value.
    let e = validate_error(
        &PARETO
            .replace(", reference: [130, 0]", "")
            .replace("maximize: volume", "minimize: condition_max_required"),
    );
    assert!(e.contains("optimizer.reference"), "{e}");
    // A required-workspace metric without the block.
    let e = validate_error(&SHORT.replace(
        "required_workspace: {shape: cylinder, center: [0, 0, 70], radius: 10, height: 10, step: 5, theta_max_deg: 15}\n",
        "",
    ));
    assert!(
        e.contains("required_workspace") && e.contains("required_coverage"),
        "{e}"
    );
    // A condition-number limit with the certified volume.
    let e = validate_error(
        &SHORT
            .replace("minimize: lmax", "maximize: volume_inner")
            .replace(
                "output: {pictures: false}\n",
                "output: {pictures: false}\nworkspace: {max_condition: 100}\n",
            ),
    );
    assert!(
        e.contains("`workspace.max_condition`: 100") && e.contains("volume_inner"),
        "{e}"
    );
    // The sections of an optimisation study in a workspace study.
    let e = validate_error(&SHORT.replace("kind: optimize", "kind: workspace"));
    assert!(
        e.contains("`search`") && e.contains("kind: optimize"),
        "{e}"
    );
}

#[test]
fn overlapping_ranges_validate_and_their_bad_combinations_are_rows() {
    // lmin > lmax at the middle of these ranges, but many designs are valid.
    let text = SHORT
        .replace("lmin: [30, 80]", "lmin: [70, 100]")
        .replace("lmax: [60, 130]", "lmax: [60, 100]")
        .replace("  - stroke_ratio <= 2\n", "");
    let d = tmpdir("overlap");
    let r = run(&text, &d.join("out"), None);
    assert!(
        r.failed > 0 && r.failed < r.rows,
        "{} of {}",
        r.failed,
        r.rows
    );
    let e = read(&d.join("out/evaluations.parquet"));
    let err = e.column("error").unwrap().str().unwrap();
    assert!(err.iter().flatten().any(|m| m.contains("lmin")));
}

#[test]
fn the_plots_are_redrawn_from_the_tables() {
    let d = tmpdir("redraw");
    let out = d.join("out");
    run(PARETO, &out, None);
    let pics = out.join("pictures");
    let before: Vec<Vec<u8>> = ["convergence.svg", "pareto.svg"]
        .iter()
        .map(|f| std::fs::read(pics.join(f)).unwrap())
        .collect();
    for f in [
        "convergence.svg",
        "pareto.svg",
        "convergence.png",
        "pareto.png",
    ] {
        std::fs::remove_file(pics.join(f)).unwrap();
    }
    let o = stewart().arg("plot").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (f, b) in ["convergence.svg", "pareto.svg"].iter().zip(before) {
        assert_eq!(std::fs::read(pics.join(f)).unwrap(), b, "{f} differs");
    }
    assert!(pics.join("best/section_x0.svg").exists());
}

#[test]
fn model_2_designs_optimise_with_strut_distance_and_footprint() {
    let d = tmpdir("model2");
    let text = "schema: 1
name: g2
kind: optimize
design: {preset: table2}
search:
  h: [30, 70]
  r11: [60, 90]
  l: [50, 90]
objectives:
  - minimize: footprint
  - minimize: l
constraints:
  - required_coverage >= 1
  - min_strut_distance_required >= 2
required_workspace: {shape: sphere, center: [0, 0, 85], radius: 8, step: 4, theta_max_deg: 10}
optimizer: {evaluations: 60, population: 20, seed: 4}
workspace: {grid_step: 4, strut_diameter: 1}
output: {pictures: false}
";
    run(text, &d.join("out"), None);
    let e = read(&d.join("out/evaluations.parquet"));
    // Parametric model 2: the guideway ends lie on the circles r11 and r12.
    let (fp, r11, r12) = (
        e.column("footprint").unwrap().f64().unwrap(),
        e.column("r11").unwrap().f64().unwrap(),
        e.column("r12").unwrap().f64().unwrap(),
    );
    for ((f, a), b) in fp.iter().zip(r11.iter()).zip(r12.iter()) {
        let (f, a, b) = (f.unwrap(), a.unwrap(), b.unwrap());
        assert!((f - a.max(b)).abs() < 1e-9, "{f} vs {a}, {b}");
    }
    let p = read(&d.join("out/pareto.parquet"));
    assert!(p.height() >= 1);
    let dist = p
        .column("min_strut_distance_required")
        .unwrap()
        .f64()
        .unwrap();
    assert!(dist.into_no_null_iter().all(|v| v >= 2.0));
    let offset = e.column("platform_offset_deg").unwrap().f64().unwrap();
    assert!(offset.into_no_null_iter().all(|v| v == 60.0));
}

#[test]
fn a_process_killed_mid_run_resumes_to_the_same_tables() {
    // A real kill (SIGKILL) of `stewart run` after some generations are
    // journaled, then the same command again.
    let d = tmpdir("sigkill");
    let text = PARETO
        .replace(
            "evaluations: 48, population: 12",
            "evaluations: 200, population: 10",
        )
        .replace("grid_step: 5", "grid_step: 2.5");
    let study = write_study(&d, &text);
    let full = d.join("full");
    run(&text, &full, None);
    let out = d.join("killed");
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("stewart"))
        .arg("run")
        .arg(&study)
        .args(["--progress", "none", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let journal = out.join("journal.jsonl");
    let t0 = std::time::Instant::now();
    let lines = || {
        std::fs::read_to_string(&journal)
            .map(|t| t.lines().count())
            .unwrap_or(0)
    };
    while lines() < 4 && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = lines().saturating_sub(1);
    assert!(
        (3..20).contains(&done),
        "killed after {done} of 20 generations: the test needs a run in progress"
    );
    let o = run_cli(&study, &out, &["--progress", "none"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("resuming"), "{err}");
    same_tables(&full, &out);
}

#[test]
fn a_points_file_is_a_required_workspace() {
    let d = tmpdir("points");
    std::fs::write(d.join("task.csv"), "x,y,z\n0,0,70\n5,0,72\n0,-5,68\n").unwrap();
    let text = SHORT.replace(
        "required_workspace: {shape: cylinder, center: [0, 0, 70], radius: 10, height: 10, step: 5, theta_max_deg: 15}",
        "required_workspace: {shape: points, file: task.csv, theta_max_deg: 15}",
    );
    let study = write_study(&d, &text);
    let o = run_cli(&study, &d.join("out"), &["--progress", "none"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e = read(&d.join("out/evaluations.parquet"));
    assert!(
        e.column("required_coverage")
            .unwrap()
            .f64()
            .unwrap()
            .max()
            .unwrap()
            == 1.0
    );
    // A bad row names the file and its line; a missing file is named too.
    std::fs::write(d.join("task.csv"), "x,y,z\n0,0,70\n5,0\n").unwrap();
    let o = stewart().arg("validate").arg(&study).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("line 3") && err.contains("task.csv"), "{err}");
    // A resume on a changed points file is refused (the journal holds the
    // file's hash): the finished generations were scored on other points.
    std::fs::write(d.join("task.csv"), "x,y,z\n0,0,70\n5,0,71\n0,-5,68\n").unwrap();
    let o = run_cli(&study, &d.join("out"), &["--progress", "none"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("other input files"), "{err}");
    std::fs::remove_file(d.join("task.csv")).unwrap();
    let o = stewart().arg("validate").arg(&study).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("task.csv"), "{err}");
}

/// `volume_inner` as an objective: each candidate is certified (the
/// study's `certify_gap`), the column is the certified lower bound, and
/// the best design's value is what `stewart workspace --certify` proves
/// for `best.yaml` with the same settings.
#[test]
fn the_certified_volume_is_an_objective() {
    let d = tmpdir("volume-inner");
    let study = PROVEN;
    run(study, &d.join("out"), None);
    let e = read(&d.join("out/evaluations.parquet"));
    let v = e.column("volume_inner").unwrap().f64().unwrap();
    assert_eq!(v.len(), 12);
    assert!(v.into_no_null_iter().all(|x| x > 0.0), "{v:?}");
    let best = v.into_no_null_iter().fold(0.0, f64::max);
    let p = read(&d.join("out/pareto.parquet"));
    let front = p.column("volume_inner").unwrap().f64().unwrap().get(0);
    assert_eq!(front, Some(best));
    let json = common::json_output(
        stewart()
            .args([
                "workspace",
                "--grid-step",
                "4",
                "--theta-max",
                "5",
                "--azimuths",
                "6",
            ])
            .args(["--certify", "--gap", "0.2", "--json", "--design"])
            .arg(d.join("out/best.yaml")),
    );
    let proven = json["volume_inner"].as_f64().unwrap();
    assert!(
        (proven - best).abs() <= 1e-9 * best,
        "best {best}, certified again {proven}"
    );
}

/// A journal row edited by hand is refused, naming the line, the row and
/// the field, instead of panicking or leaving a self-inconsistent table:
/// short lists, parameters that are not the candidate's design,
/// violations, sums and feasibility that do not follow from the metrics,
/// an unknown status or failure name. The untouched journal resumes.
#[test]
fn an_edited_journal_row_is_refused_with_its_field() {
    let d = tmpdir("edited");
    let out = d.join("out");
    run(SHORT, &out, None);
    let journal = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    let lines: Vec<String> = journal.lines().map(String::from).collect();
    let row0 = |line: &str| -> serde_json::Value {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        v["rows"][0].clone()
    };
    let first = row0(&lines[2]);
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let edits: Vec<(&str, Edit)> = vec![
        (
            "`metrics` has 1 entries",
            Box::new(|r| r["metrics"] = serde_json::json!([1.0])),
        ),
        (
            "`violations` has 0 entries",
            Box::new(|r| r["violations"] = serde_json::json!([])),
        ),
        (
            "`params` are not the design",
            Box::new(|r| r["params"][1] = serde_json::json!(1.5)),
        ),
        (
            "`params` are not the design",
            Box::new(|r| r["params"] = serde_json::json!([])),
        ),
        (
            "`violations` do not follow",
            Box::new(|r| r["violations"][0] = serde_json::json!(0.25)),
        ),
        (
            "`violation` is not the sum",
            Box::new(|r| r["violation"] = serde_json::json!(7.0)),
        ),
        (
            "`feasible` is",
            Box::new(|r| {
                let f = r["feasible"].as_bool().unwrap();
                r["feasible"] = serde_json::json!(!f)
            }),
        ),
        (
            "`status` is \"maybe\"",
            Box::new(|r| r["status"] = serde_json::json!("maybe")),
        ),
        (
            "`status` is \"error\"",
            Box::new(|r| r["status"] = serde_json::json!("error")),
        ),
        (
            "`required_first_failure` is \"gremlins\"",
            Box::new(|r| r["required_first_failure"] = serde_json::json!("gremlins")),
        ),
    ];
    assert!(first["metrics"].as_array().unwrap().len() > 1);
    for (want, edit) in edits {
        let mut unit: serde_json::Value = serde_json::from_str(&lines[2]).unwrap();
        edit(&mut unit["rows"][0]);
        let mut edited = lines.clone();
        edited[2] = serde_json::to_string(&unit).unwrap();
        let dir = d.join("case");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("journal.jsonl"), edited.join("\n") + "\n").unwrap();
        let s = Study::from_yaml(SHORT).unwrap();
        let opts = RunOptions {
            out: Some(dir.clone()),
            ..RunOptions::default()
        };
        let e = run_study(&s, &opts, &NoProgress).unwrap_err();
        assert_eq!(e.exit_code(), 2, "{e}");
        let e = e.to_string();
        assert!(
            e.contains("line 3") && e.contains("row 0") && e.contains(want),
            "{want}: {e}"
        );
    }
    // The journal as written resumes with nothing to evaluate.
    let dir = d.join("case");
    std::fs::write(dir.join("journal.jsonl"), journal).unwrap();
    let r = run(SHORT, &dir, None);
    assert_eq!(r.evaluated, 0);
}

/// `workspace.max_points` bounds a volume grid: without a volume metric no
/// grid is walked, so a tiny limit leaves every candidate evaluated (a
/// required workspace is checked at its own points); with the volume
/// metric the limit refuses the grid of each candidate, as a row error.
#[test]
fn max_points_applies_only_to_a_volume_grid() {
    // Per row: the error, "" for an evaluated row.
    let errors = |text: &str, dir: &str| -> Vec<String> {
        let out = tmpdir(dir);
        run(text, &out, None);
        let df = read(&out.join("evaluations.parquet"));
        let s = df.column("error").unwrap().str().unwrap();
        (0..s.len())
            .map(|i| s.get(i).unwrap_or("").to_string())
            .collect()
    };
    let grid = |e: &String| e.contains("max_points");
    let tiny = SHORT.replace("output: {", "workspace: {max_points: 1000}\noutput: {");
    let rows = errors(&tiny, "max-points-required");
    assert!(!rows.is_empty() && !rows.iter().any(grid), "{rows:?}");
    assert!(rows.iter().filter(|e| e.is_empty()).count() > rows.len() / 2);
    let volume = tiny.replace(
        "  - minimize: lmax\n",
        "  - minimize: lmax\n  - maximize: volume\n",
    );
    assert_ne!(volume, tiny);
    let rows = errors(&volume, "max-points-volume");
    assert!(
        rows.iter().filter(|e| grid(e)).count() > rows.len() / 2,
        "{rows:?}"
    );
}

/// The 127-level limit of a grid node does not apply to a required
/// workspace, which is checked at its points: a fine ring step there is
/// evaluated (every required pose and direction), while with a volume
/// metric the same step is refused before any work, naming the key.
#[test]
fn a_fine_ring_step_is_refused_only_for_a_grid() {
    let fine = SHORT.replace(
        "output: {",
        "workspace: {theta_max_deg: 15, theta_step_deg: 0.1}\noutput: {",
    );
    let out = tmpdir("fine-rings");
    let r = run(&fine, &out, None);
    assert!(r.evaluated > 0);
    let df = read(&out.join("evaluations.parquet"));
    let errors = df.column("error").unwrap().str().unwrap();
    assert!(
        (0..errors.len()).all(|i| !errors.get(i).unwrap_or("").contains("theta_step_deg")),
        "{errors:?}"
    );
    let volume = fine.replace(
        "  - minimize: lmax\n",
        "  - minimize: lmax\n  - maximize: volume\n",
    );
    let s = Study::from_yaml(&volume).unwrap();
    let opts = RunOptions {
        out: Some(tmpdir("fine-rings-volume")),
        ..RunOptions::default()
    };
    let e = run_study(&s, &opts, &NoProgress).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(
        e.to_string().contains("theta_step_deg") && e.to_string().contains("cone levels"),
        "{e}"
    );
}
