//! Pictures and tracking tables produced by studies, end to end.

use std::path::Path;

use crate::common::{self, read_parquet, stewart, tmpdir};
use polars::prelude::*;
use stewart::output::plot::{write_section, ImageFormat, SectionStyle};
use stewart::workspace::{evaluate, Section, WorkspaceSettings};

fn png_size(p: &Path) -> (u32, u32) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(p).unwrap()));
    let r = dec.read_info().unwrap();
    (r.info().width, r.info().height)
}

/// Golden check: drawing the x-section of every slab of a small design and
/// adding up the cells per shade gives the table's per-level counts.
#[test]
fn section_shades_add_up_to_the_volumes() {
    let d = common::table1();
    let s = WorkspaceSettings {
        grid_step: 5.0,
        ..Default::default()
    };
    let dir = tmpdir("golden");
    let mut per_level = vec![0usize; 5];
    let mut grid = None;
    let summary = evaluate(
        &d,
        &s,
        |slab| {
            let g = *grid
                .get_or_insert_with(|| stewart::workspace::Evaluator::new(&d, &s).unwrap().grid());
            let sec: Section =
                Section::x_from_slab(&g, &slab.levels, &slab.failures, slab.ix).unwrap();
            let rings = [0.0, 5.0, 10.0, 15.0, 20.0];
            let c = write_section(
                dir.join("s.png"),
                ImageFormat::Png,
                &sec,
                &SectionStyle::new("t", &rings, 0.0),
            )
            .unwrap();
            for (k, n) in c.per_level.iter().enumerate() {
                per_level[k] += n;
            }
            Ok(())
        },
        |_, _| {},
    )
    .unwrap();
    // counts[k] = points with level ≥ k; exactly k = counts[k] − counts[k+1].
    let exact: Vec<usize> = (0..5)
        .map(|k| (summary.counts[k] - summary.counts.get(k + 1).copied().unwrap_or(0)) as usize)
        .collect();
    assert_eq!(per_level, exact);
    assert!(exact.iter().all(|&n| n > 0));
}

const STUDY: &str = "schema: 1
name: pics
kind: workspace
design:
  preset: table1
sweep:
  product:
    r2: [20, 25]
    phi_deg: [20, 40]
workspace:
  grid_step: 4.0
  theta_max_deg: 10
  azimuths: 6
";

#[test]
fn a_study_leaves_pictures_and_plot_redraws_them() {
    let d = tmpdir("pics");
    let s = d.join("study.yaml");
    std::fs::write(&s, STUDY).unwrap();
    let out = d.join("out");
    stewart()
        .arg("run")
        .arg(&s)
        .arg("--out")
        .arg(&out)
        .args(["--progress", "none"])
        .assert()
        .success();
    for f in [
        "section_x0.png",
        "failures_x0.png",
        "section_x0.svg",
        "workspace.vtk",
        "workspace.ply",
        "hexapod.vtk",
    ] {
        assert!(
            out.join("pictures/design_0").join(f).exists(),
            "missing {f}"
        );
    }
    assert_eq!(
        png_size(&out.join("pictures/design_3/section_x0.png")),
        (1000, 700)
    );
    let vtk = std::fs::read_to_string(out.join("pictures/design_0/workspace.vtk")).unwrap();
    assert!(vtk.starts_with("# vtk DataFile Version") && vtk.contains("STRUCTURED_POINTS"));
    let sweep = out.join("sweep_volume_vs_r2_by_phi_deg.png");
    assert!(sweep.exists());
    std::fs::remove_file(&sweep).unwrap();
    std::fs::remove_file(out.join("pictures/design_1/section_x0.png")).unwrap();
    stewart().arg("plot").arg(&out).assert().success();
    assert!(sweep.exists() && out.join("pictures/design_1/section_x0.png").exists());
    assert_eq!(
        png_size(&out.join("pictures/design_1/section_x0.png")),
        (1000, 700)
    );
}

#[test]
fn workspace_command_draws_pictures_of_any_plane() {
    let d = tmpdir("wspics");
    stewart()
        .args([
            "workspace",
            "--preset",
            "table2",
            "--grid-step",
            "4",
            "--section",
            "z=80",
            "--pictures",
        ])
        .arg(&d)
        .assert()
        .success();
    assert!(
        d.join("section_z80.png").exists()
            && d.join("failures_z80.png").exists()
            && d.join("hexapod.vtk").exists()
    );
    let hex = std::fs::read_to_string(d.join("hexapod.vtk")).unwrap();
    assert!(hex.contains("POLYDATA") && hex.contains("LINES"));
    stewart()
        .args([
            "workspace",
            "--preset",
            "table1",
            "--section",
            "w=3",
            "--pictures",
        ])
        .arg(&d)
        .assert()
        .code(2);
}

/// Trajectory A with NR on F3 through the study runner: every sample's
/// error within 1e-12; the samples and summary tables have the columns.
#[test]
fn track_study_tables() {
    let d = tmpdir("track");
    let out = d.join("out");
    let study = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/track_A.yaml");
    stewart()
        .arg("run")
        .arg(study)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let df = read_parquet(&out.join("track_samples.parquet"));
    assert_eq!(df.height(), 2000);
    for c in [
        "run_id",
        "trajectory",
        "speed",
        "formulation",
        "method",
        "predictor",
        "t",
        "iterations",
        "objective",
        "err_x",
        "err_y",
        "err_z",
        "err_roll_deg",
        "err_pitch_deg",
        "err_yaw_deg",
        "solve_ns",
    ] {
        assert!(df.column(c).is_ok(), "missing {c}");
    }
    for c in [
        "err_x",
        "err_y",
        "err_z",
        "err_roll_deg",
        "err_pitch_deg",
        "err_yaw_deg",
    ] {
        let m = df.column(c).unwrap().f64().unwrap().max().unwrap();
        assert!(m <= 1e-12, "{c}: {m:e}");
    }
    let sum = std::fs::read_to_string(out.join("track_summary.csv")).unwrap();
    assert!(sum.lines().next().unwrap().contains("branch_switches") && sum.lines().count() == 2);
    assert!(
        out.join("pictures/run_0_angles.png").exists()
            && out.join("pictures/run_0_coordinates.png").exists()
    );
}

/// A user trajectory from a CSV of timed poses, next to the study file.
#[test]
fn track_study_with_a_csv_trajectory() {
    let d = tmpdir("csvtraj");
    let mut csv = String::from("t,x,y,z,roll,pitch,yaw\n");
    for k in 0..=20 {
        let t = k as f64 * 0.05;
        let p = stewart::track::movement_a(t);
        csv.push_str(&format!(
            "{t},{},{},{},{},{},{}\n",
            p.x, p.y, p.z, p.roll, p.pitch, p.yaw
        ));
    }
    std::fs::write(d.join("path.csv"), csv).unwrap();
    let study = "schema: 1\nname: csvtrack\nkind: track\ndesign:\n  preset: track\ntrack:\n  trajectories: [path.csv]\n  predictors: [none, linear]\noutput:\n  pictures: false\n";
    std::fs::write(d.join("study.yaml"), study).unwrap();
    let out = d.join("out");
    stewart()
        .arg("run")
        .arg(d.join("study.yaml"))
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let df = read_parquet(&out.join("track_samples.parquet"));
    assert_eq!(df.height(), 2 * 500, "1 s at 2 ms, two runs");
    let m = df
        .column("err_roll_deg")
        .unwrap()
        .f64()
        .unwrap()
        .max()
        .unwrap();
    assert!(m <= 1e-11, "{m:e}");
    // A missing file is a bad-input error naming it.
    std::fs::write(d.join("bad.yaml"), study.replace("path.csv", "nope.csv")).unwrap();
    stewart()
        .arg("run")
        .arg(d.join("bad.yaml"))
        .arg("--out")
        .arg(d.join("o2"))
        .assert()
        .code(2)
        .stderr(predicates::str::contains("nope.csv"));
}
