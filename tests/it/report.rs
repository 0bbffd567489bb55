//! `stewart report`: the page is one file that asks nothing of the network;
//! per kind, its answer, tables (row counts against the Parquet files read
//! here), plots and 3-D view; pages of the shipped results directories
//! (written before the page existed); `output.report: false`; bad input.

use std::path::{Path, PathBuf};

use crate::common::{read_parquet, run_cli, stewart, succeeds, tmpdir, write_study, SWEEP};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The only addresses a page may contain: the XHTML namespace name inside
/// three.js and uPlot's banner comment (neither is ever requested).
const ALLOWED_URLS: &[&str] = &[
    "http://www.w3.org/1999/xhtml",
    "https://github.com/leeoniya/uPlot",
];

/// The page's text and its JSON data, after checking that it is one
/// self-contained file.
pub(crate) fn page(path: &Path) -> (String, serde_json::Value) {
    let html = std::fs::read_to_string(path).expect("the page is written");
    assert!(html.starts_with("<!doctype html>"));
    for bad in [
        "<script src",
        "<link",
        "<img",
        "<iframe",
        "@import",
        "url(http",
        "fetch(",
        "XMLHttpRequest",
        "import(",
    ] {
        assert!(
            !html.contains(bad),
            "{}: the page contains {bad:?}",
            path.display()
        );
    }
    for (i, _) in html.match_indices("://") {
        let start = html[..i]
            .rfind(|c: char| !c.is_ascii_alphanumeric())
            .map_or(0, |s| s + 1);
        let scheme = &html[start..i];
        if scheme != "http" && scheme != "https" {
            continue;
        }
        let end = html[i..]
            .find(|c: char| c.is_whitespace() || "\"')<>".contains(c))
            .map_or(html.len(), |e| i + e);
        let url = &html[start..end];
        assert!(
            ALLOWED_URLS.iter().any(|a| url.starts_with(a))
                && html[..start].ends_with(['"', ' ', '(']),
            "{}: the page names {url:?}",
            path.display()
        );
    }
    assert!(
        html.contains("default-src 'none'"),
        "the page forbids requests"
    );
    let open = "<script type=\"application/json\" id=\"report-data\">";
    let a = html.find(open).expect("the page's data") + open.len();
    let b = a + html[a..].find("</script>").unwrap();
    let data = serde_json::from_str(&html[a..b]).expect("the page's data is JSON");
    (html, data)
}

fn table<'a>(data: &'a serde_json::Value, id: &str) -> &'a serde_json::Value {
    data["tables"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["id"] == id)
        .unwrap_or_else(|| panic!("no table {id}"))
}

fn rows_embedded(t: &serde_json::Value) -> usize {
    t["columns"][0]["values"].as_array().unwrap().len()
}

fn report_of(dir: &Path, out: &Path) -> (String, serde_json::Value) {
    let o = succeeds(stewart().arg("report").arg(dir).arg("--out").arg(out));
    assert!(String::from_utf8_lossy(&o.stdout).contains("kB"));
    page(out)
}

#[test]
fn a_sweep_run_writes_its_page_with_the_best_design_first() {
    let d = tmpdir("sweep");
    let study = write_study(&d, SWEEP);
    let out = d.join("out");
    let o = run_cli(&study, &out, &["--progress", "none"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (html, data) = page(&out.join("report.html"));
    let df = read_parquet(&out.join("designs.parquet"));
    let vol: Vec<Option<f64>> = df.column("volume").unwrap().f64().unwrap().iter().collect();
    let (best, v) = vol
        .iter()
        .enumerate()
        .filter_map(|(i, v)| v.map(|v| (i, v)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    let id = df
        .column("design_id")
        .unwrap()
        .u64()
        .unwrap()
        .get(best)
        .unwrap();
    let headline = data["answer"]["headline"].as_str().unwrap();
    assert!(
        headline.starts_with(&format!("Best design: design {id} ")),
        "{headline}"
    );
    assert!(
        headline.contains(&stewart::report::fmt_num(v)),
        "{headline}"
    );
    assert!(html.contains("id=\"headline\""));
    let t = table(&data, "designs");
    assert_eq!(t["rows_total"], 6);
    assert_eq!(rows_embedded(t), 6);
    // The volume column goes in exactly: the same doubles as the file.
    let col = t["columns"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "volume")
        .unwrap();
    assert_eq!(col["unit"], "mm³");
    for (k, x) in vol.iter().enumerate() {
        assert_eq!(col["values"][k].as_f64(), *x, "row {k}");
    }
    let plots: Vec<&str> = data["plots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["id"].as_str().unwrap())
        .collect();
    assert_eq!(plots, ["sweep_r2", "sweep_phi_deg"]);
    let view = &data["view"];
    assert_eq!(view["designs"].as_array().unwrap().len(), 6);
    assert_eq!(view["selected"], id.to_string());
    assert_eq!(data["sections"].as_array().unwrap().len(), 6);
    // The design's joints: six base and six platform joints, the platform above.
    let g = &view["designs"][0];
    for i in 0..6 {
        assert!(g["platform"][i][2].as_f64().unwrap() > g["base"][i][2].as_f64().unwrap());
    }
    // The study file and the run's metadata are on the page.
    assert!(html.contains("id=\"study-file\"") && html.contains("phi_deg: [20, 40]"));
    assert!(html.contains("id=\"run-json\""));
}

#[test]
fn output_report_false_writes_no_page_and_a_bad_value_names_the_key() {
    let d = tmpdir("off");
    let study = write_study(
        &d,
        &format!("{SWEEP}output: {{report: false, pictures: false}}\n"),
    );
    let out = d.join("out");
    let o = run_cli(&study, &out, &["--progress", "none"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("designs.parquet").exists());
    assert!(!out.join("report.html").exists());
    // The page can still be written afterwards.
    let (_, data) = report_of(&out, &d.join("later.html"));
    assert_eq!(data["sections"].as_array().unwrap().len(), 0);
    let e = crate::common::validate_error(&format!("{SWEEP}output: {{report: maybe}}\n"));
    assert!(e.contains("report"), "{e}");
}

#[test]
fn the_shipped_optimisation_page_shows_the_front_and_its_chosen_design() {
    let d = tmpdir("pareto");
    let dir = root().join("results/optimize_pareto");
    let (_, data) = report_of(&dir, &d.join("p.html"));
    let front = read_parquet(&dir.join("pareto.parquet"));
    let evals = read_parquet(&dir.join("evaluations.parquet"));
    assert_eq!(table(&data, "pareto")["rows_total"], front.height());
    assert_eq!(table(&data, "evaluations")["rows_total"], evals.height());
    assert_eq!(rows_embedded(table(&data, "evaluations")), evals.height());
    let best_yaml = std::fs::read_to_string(dir.join("best.yaml")).unwrap();
    let id: String = best_yaml
        .split("(evaluation ")
        .nth(1)
        .unwrap()
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    assert_eq!(data["view"]["selected"], id);
    assert_eq!(
        data["view"]["designs"].as_array().unwrap().len(),
        front.height()
    );
    let headline = data["answer"]["headline"].as_str().unwrap();
    assert!(
        headline.starts_with(&format!("Pareto front of {} designs", front.height())),
        "{headline}"
    );
    assert!(
        headline.contains(&format!("evaluation {id} ")),
        "{headline}"
    );
    let plots: Vec<&str> = data["plots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["id"].as_str().unwrap())
        .collect();
    assert!(
        plots.contains(&"pareto") && plots.contains(&"convergence_lmax"),
        "{plots:?}"
    );
    assert_eq!(data["sections"][0]["key"], id);
}

#[test]
fn the_shipped_tracking_page_names_the_worst_error_and_every_branch_switch() {
    let d = tmpdir("track");
    let dir = root().join("results/track_B_switching");
    let (_, data) = report_of(&dir, &d.join("t.html"));
    let s = read_parquet(&dir.join("track_summary.parquet"));
    let switches: u64 = s
        .column("branch_switches")
        .unwrap()
        .cast(&polars::prelude::DataType::UInt64)
        .unwrap()
        .u64()
        .unwrap()
        .into_no_null_iter()
        .sum();
    let headline = data["answer"]["headline"].as_str().unwrap();
    assert!(headline.starts_with("Worst error: position "), "{headline}");
    if switches == 0 {
        assert!(headline.contains("No branch switch"), "{headline}");
    } else {
        assert!(
            headline.contains(&format!(". {switches} branch switch")),
            "{headline}"
        );
    }
    let samples = read_parquet(&dir.join("track_samples.parquet")).height();
    let t = table(&data, "track_samples");
    let stride = samples.div_ceil(stewart::report::MAX_EMBEDDED_ROWS);
    assert_eq!(t["stride"], stride);
    assert_eq!(rows_embedded(t), samples.div_ceil(stride));
    assert!(data["notes"]
        .as_array()
        .unwrap()
        .iter()
        .any(|n| n.as_str().unwrap().contains(&format!("every {stride}th"))));
    let plots: Vec<&str> = data["plots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["id"].as_str().unwrap())
        .collect();
    assert!(
        plots.contains(&"position_error") && plots.contains(&"angle_error"),
        "{plots:?}"
    );
}

#[test]
fn the_shipped_fk_comparison_page_names_the_most_reliable_solver() {
    let d = tmpdir("fk");
    let dir = root().join("results/fk_static");
    let (_, data) = report_of(&dir, &d.join("f.html"));
    let headline = data["answer"]["headline"].as_str().unwrap();
    assert!(headline.starts_with("Most reliable: "), "{headline}");
    assert_eq!(
        table(&data, "fk_static_summary")["rows_total"],
        read_parquet(&dir.join("fk_static_summary.parquet")).height()
    );
    assert!(rows_embedded(table(&data, "fk_static")) <= stewart::report::MAX_EMBEDDED_ROWS);
    assert_eq!(data["view"]["designs"].as_array().unwrap().len(), 1);
}

#[test]
fn bad_input_exits_2_naming_the_path() {
    let d = tmpdir("bad");
    let missing = d.join("no-such-dir");
    let o = stewart().arg("report").arg(&missing).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("no-such-dir") && e.contains("not a results directory"),
        "{e}"
    );
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = stewart().arg("report").arg(&empty).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("empty") && e.contains("no run.json"), "{e}");
    let o = stewart()
        .arg("report")
        .arg(root().join("results/fk_static"))
        .arg("--out")
        .arg(&d)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is a directory"));
}

#[test]
fn a_page_that_cannot_be_written_does_not_fail_the_run() {
    let d = tmpdir("page-fails");
    let s = write_study(&d, SWEEP);
    let out = d.join("out");
    // A directory where the page would go.
    std::fs::create_dir_all(out.join("report.html")).unwrap();
    let o = run_cli(&s, &out, &["--progress", "none"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(
        err.contains("report page") && err.contains("stewart report"),
        "{err}"
    );
    assert!(out.join("designs.parquet").exists() && out.join("run.json").exists());
    // The summary is still printed.
    assert!(!o.stdout.is_empty());
}
