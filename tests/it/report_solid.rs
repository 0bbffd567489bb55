//! The report page's workspace solid and embedded pictures, and the
//! committed pages kept current: the solid's volume against `stewart
//! workspace` on the same grid, its mesh closed, enclosing about that
//! volume and bounding the reachable nodes of that run's points table; the
//! certified section and the statics-coloured section on the page as the
//! PNG files the study wrote; every shipped `results/*/report.html` equal
//! to the page `stewart report` writes now.

use std::collections::HashMap;
use std::path::PathBuf;

use crate::common::{read_parquet, stewart, succeeds, tmpdir, write_study};
use crate::report::page;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Standard base64 decoding (RFC 4648), written here apart from the
/// page's encoder.
fn unbase64(s: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let bytes: Vec<u8> = s.bytes().filter(|&c| c != b'=').collect();
    let mut out = Vec::new();
    for chunk in bytes.chunks(4) {
        let mut n = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            n |= u32::from(val(c)) << (18 - 6 * k);
        }
        for k in 0..chunk.len() - 1 {
            out.push((n >> (16 - 8 * k)) as u8);
        }
    }
    out
}

fn f64s(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn the_optimisation_page_draws_the_workspace_solid_of_its_chosen_design() {
    let d = tmpdir("report_solid");
    let results = root().join("results/optimize_pareto");
    let out = d.join("page.html");
    succeeds(stewart().arg("report").arg(&results).arg("--out").arg(&out));
    let (_, data) = page(&out);
    let view = &data["view"];
    let solid = &view["solid"];
    assert_eq!(
        solid["key"], view["selected"],
        "the solid is the chosen design's"
    );
    // The study's workspace: grid step 2, ϑmax 20° (its other settings the
    // defaults); the solid's grid a multiple of the study's step.
    assert_eq!(solid["theta_deg"].as_f64(), Some(20.0));
    assert_eq!(solid["study_grid_step"].as_f64(), Some(2.0));
    let step = solid["grid_step"].as_f64().unwrap();
    assert_eq!(step % 2.0, 0.0, "step {step}");
    // The same design and settings through `stewart workspace` on that grid.
    let points = d.join("points.parquet");
    let o = succeeds(
        stewart()
            .args(["workspace", "--design"])
            .arg(results.join("best.yaml"))
            .args(["--grid-step", &step.to_string(), "--theta-max", "20"])
            .arg("--json")
            .arg("--points")
            .arg(&points),
    );
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(solid["volume"].as_f64(), json["volume"].as_f64());
    // The mesh: closed and oriented, enclosing about the grid volume.
    let pos = f64s(&solid["positions"]);
    let tri: Vec<usize> = solid["triangles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as usize)
        .collect();
    assert!(tri.len() > 300, "{} triangle corners", tri.len());
    let p = |i: usize| [pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]];
    let mut edges: HashMap<(usize, usize), i64> = HashMap::new();
    let mut enclosed = 0.0;
    for t in tri.chunks(3) {
        for e in 0..3 {
            let (u, v) = (t[e], t[(e + 1) % 3]);
            *edges.entry((u.min(v), u.max(v))).or_default() += if u < v { 1 } else { -1 };
        }
        let [a, b, c] = [p(t[0]), p(t[1]), p(t[2])];
        enclosed += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
            + a[2] * (b[0] * c[1] - b[1] * c[0]))
            / 6.0;
    }
    assert!(edges.values().all(|&n| n == 0), "the mesh is not closed");
    let volume = json["volume"].as_f64().unwrap();
    assert!(
        (enclosed - volume).abs() < 0.1 * volume,
        "the mesh encloses {enclosed}, the grid counts {volume}"
    );
    // Its bounding box holds every reachable node at ϑmax and lies within
    // a step of them.
    let df = read_parquet(&points);
    let level = df.column("level").unwrap().i32().unwrap();
    let top = level.iter().flatten().max().unwrap();
    for (a, name) in ["x", "y", "z"].iter().enumerate() {
        let c = df.column(name).unwrap().f64().unwrap();
        let reach: Vec<f64> = c
            .iter()
            .zip(level.iter())
            .filter(|(_, l)| *l == Some(top))
            .map(|(x, _)| x.unwrap())
            .collect();
        let (lo, hi) = reach
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                (l.min(x), h.max(x))
            });
        let coords: Vec<f64> = (0..pos.len() / 3).map(|i| p(i)[a]).collect();
        let (mlo, mhi) = coords
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                (l.min(x), h.max(x))
            });
        assert!(
            mlo <= lo && mlo >= lo - step && mhi >= hi && mhi <= hi + step,
            "{name}: mesh [{mlo}, {mhi}], nodes [{lo}, {hi}]"
        );
    }
}

#[test]
fn the_certified_and_the_coloured_sections_are_on_the_page_as_written() {
    let d = tmpdir("report_pictures");
    let study = write_study(
        &d,
        "schema: 1
name: certified
kind: workspace
design: {preset: table1}
workspace: {grid_step: 3, theta_max_deg: 10, certify: true, certify_gap: 0.2}
output: {pictures: true}
",
    );
    let out = d.join("out");
    succeeds(
        stewart()
            .arg("run")
            .arg(&study)
            .arg("--out")
            .arg(&out)
            .args(["--progress", "none"]),
    );
    let (_, data) = page(&out.join("report.html"));
    let pictures = data["pictures"].as_array().unwrap();
    let files: Vec<&str> = pictures
        .iter()
        .map(|p| p["file"].as_str().unwrap())
        .collect();
    assert_eq!(
        files,
        [
            "pictures/design_0/certified_x0.png",
            "pictures/design_0/failures_x0.png"
        ]
    );
    for p in pictures {
        let uri = p["data_uri"].as_str().unwrap();
        let png = unbase64(uri.strip_prefix("data:image/png;base64,").unwrap());
        let file = std::fs::read(out.join(p["file"].as_str().unwrap())).unwrap();
        assert!(png == file, "{} is not embedded as written", p["file"]);
    }
    assert!(pictures[0]["title"]
        .as_str()
        .unwrap()
        .contains("certified section x = 0"));
    // The shipped statics study: the section coloured by its figure.
    let payload = root().join("results/workspace_payload");
    let html = d.join("payload.html");
    succeeds(
        stewart()
            .arg("report")
            .arg(&payload)
            .arg("--out")
            .arg(&html),
    );
    let (_, data) = page(&html);
    let coloured = data["pictures"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| {
            p["title"]
                .as_str()
                .unwrap()
                .contains("coloured by force_worst_max_n")
        })
        .expect("the coloured section");
    let png = unbase64(
        coloured["data_uri"]
            .as_str()
            .unwrap()
            .strip_prefix("data:image/png;base64,")
            .unwrap(),
    );
    assert!(png == std::fs::read(payload.join(coloured["file"].as_str().unwrap())).unwrap());
}

#[test]
fn every_committed_page_is_the_page_the_tool_writes_now() {
    let d = tmpdir("report_current");
    let mut checked = 0;
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root().join("results"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("report.html").exists())
        .collect();
    dirs.sort();
    for dir in dirs {
        let out = d.join("page.html");
        succeeds(stewart().arg("report").arg(&dir).arg("--out").arg(&out));
        let now = std::fs::read(&out).unwrap();
        let committed = std::fs::read(dir.join("report.html")).unwrap();
        assert!(
            now == committed,
            "{}/report.html is out of date: rewrite it with `stewart report {}`",
            dir.display(),
            dir.strip_prefix(root()).unwrap().display()
        );
        checked += 1;
    }
    assert_eq!(checked, 15, "a shipped results directory has no page");
}

#[test]
fn a_csv_only_run_gets_the_page_of_its_parquet_twin() {
    let d = tmpdir("report_csv");
    let mut pages = Vec::new();
    for (tag, extra) in [("parquet", ""), ("csv", "output: {formats: [csv]}\n")] {
        let dir = d.join(tag);
        std::fs::create_dir_all(&dir).unwrap();
        let study = write_study(&dir, &format!("{}{extra}", crate::common::SWEEP));
        let out = dir.join("out");
        succeeds(
            stewart()
                .arg("run")
                .arg(&study)
                .arg("--out")
                .arg(&out)
                .args(["--progress", "none"]),
        );
        assert_eq!(out.join("designs.parquet").exists(), tag == "parquet");
        pages.push(page(&out.join("report.html")).1);
    }
    let (p, c) = (&pages[0], &pages[1]);
    assert_eq!(p["answer"], c["answer"]);
    let (tp, tc) = (&p["tables"][0], &c["tables"][0]);
    assert_eq!(tp["file"], "designs.parquet");
    assert_eq!(tc["file"], "designs.csv");
    assert_eq!(tp["rows_total"], tc["rows_total"]);
    let cols = |t: &serde_json::Value| {
        t["columns"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| (c["name"].clone(), c["values"].clone()))
            .collect::<Vec<_>>()
    };
    // The same values (the timings apart: each run has its own).
    for ((np, vp), (nc, vc)) in cols(tp).into_iter().zip(cols(tc)) {
        assert_eq!(np, nc);
        if np != "eval_seconds" {
            assert_eq!(vp, vc, "column {np}");
        }
    }
    assert_eq!(p["view"]["solid"], c["view"]["solid"]);
}
