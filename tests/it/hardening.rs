//! Hostile inputs: nothing aborts, hangs, exhausts memory or replaces what
//! it should not, and every message names the field, the value and the
//! allowed range, in the words of the command line or the file.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

use crate::common::{run_cli, stewart, tmpdir, validate_error, write_study, SWEEP};

/// Runs `stewart ARGS` expecting exit 2 and returns standard error.
fn refused(args: &[&str]) -> String {
    let out = stewart().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).trim().to_string();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    err
}

#[test]
fn flag_messages_name_the_flag_value_and_range() {
    let t1 = ["workspace", "--preset", "table1"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        t1.iter().copied().chain(extra.iter().copied()).collect()
    };
    insta::assert_snapshot!("grid_step_0", refused(&with(&["--grid-step", "0"])));
    insta::assert_snapshot!("grid_step_negative", refused(&with(&["--grid-step", "-1"])));
    insta::assert_snapshot!("theta_max", refused(&with(&["--theta-max", "95"])));
    insta::assert_snapshot!("azimuths_negative", refused(&with(&["--azimuths", "-3"])));
    insta::assert_snapshot!("threads_zero", refused(&with(&["--threads", "0"])));
    let fk = ["fk", "--preset", "table1", "--lengths", "70,70,70,70,70,70"];
    let fk_with = |extra: &[&'static str]| -> Vec<&'static str> {
        fk.iter().copied().chain(extra.iter().copied()).collect()
    };
    insta::assert_snapshot!("tol_negative", refused(&fk_with(&["--tol", "-1"])));
    insta::assert_snapshot!("tol_nan", refused(&fk_with(&["--tol", "NaN"])));
    insta::assert_snapshot!("tol_huge", refused(&fk_with(&["--tol", "1e300"])));
    insta::assert_snapshot!("max_iter_zero", refused(&fk_with(&["--max-iter", "0"])));
    insta::assert_snapshot!(
        "pose_far",
        refused(&["ik", "--preset", "table1", "--pose", "0,0,1e200,0,0,0"])
    );
}

#[test]
fn work_is_estimated_before_it_starts() {
    insta::assert_snapshot!(
        "grid_too_fine",
        refused(&["workspace", "--preset", "table1", "--grid-step", "1e-6"])
    );
    insta::assert_snapshot!(
        "cone_too_fine",
        refused(&["workspace", "--preset", "table1", "--theta-step", "1e-9"])
    );
    // The limit can be raised (or lowered) explicitly.
    let e = refused(&[
        "workspace",
        "--preset",
        "table1",
        "--grid-step",
        "2",
        "--max-points",
        "1000",
    ]);
    assert!(e.contains("--max-points"), "{e}");
    // A study: refused by validate, and run starts no work.
    let d = tmpdir("fine-study");
    let study = write_study(&d, &SWEEP.replace("grid_step: 4.0", "grid_step: 1e-6"));
    let e = validate_error(&SWEEP.replace("grid_step: 4.0", "grid_step: 1e-6"));
    assert!(
        e.contains("workspace.grid_step") && e.contains("max_points"),
        "{e}"
    );
    let out = run_cli(&study, &d.join("out"), &[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(!d.join("out/journal.jsonl").exists());
    let e = validate_error(&SWEEP.replace("theta_step_deg: 5", "theta_step_deg: 1e-9"));
    assert!(e.contains("theta_step_deg"), "{e}");
    // Tracking: the samples of the whole study.
    let e = validate_error(
        "schema: 1\nname: t\nkind: track\ndesign: {preset: track}\ntrack:\n  trajectories: [A]\n  period_s: 1e-7\n",
    );
    assert!(
        e.starts_with("line 7") && e.contains("track.max_samples"),
        "{e}"
    );
}

/// Spawns `stewart ARGS`, reads at most one line of its output and closes
/// the pipe; the program must end quietly with status 0.
fn close_early(args: &[&str]) {
    let mut child = Command::new(assert_cmd::cargo::cargo_bin("stewart"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    {
        let stdout = child.stdout.take().unwrap();
        let mut first = String::new();
        let _ = BufReader::new(stdout).read_line(&mut first);
    }
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && !err.contains("panicked"),
        "{args:?}: {:?} {err}",
        out.status
    );
}

#[test]
fn a_closed_pipe_ends_quietly() {
    let d = tmpdir("pipe");
    // Enough output to fill the pipe after the reader has gone.
    let values: Vec<String> = (0..20000)
        .map(|i| format!("{}", 10.0 + i as f64 * 1e-3))
        .collect();
    let big = SWEEP.replace("r2: [20, 25, 30]", &format!("r2: [{}]", values.join(", ")));
    let study = write_study(&d, &big);
    let s = study.to_str().unwrap();
    close_early(&["expand", s]);
    close_early(&["validate", s]);
    close_early(&["ik", "--preset", "table1", "--pose", "0,0,70,0,0,0"]);
    close_early(&["show", "--preset", "table2"]);
    close_early(&[
        "fk",
        "--all",
        "--preset",
        "table1",
        "--lengths",
        "70,70,70,70,70,70",
    ]);
    close_early(&[
        "workspace",
        "--preset",
        "table1",
        "--grid-step",
        "4",
        "--json",
    ]);
}

#[test]
fn outputs_refuse_devices_and_directories_and_write_through_links() {
    let d = tmpdir("outputs");
    let ws = |points: &std::path::Path| {
        stewart()
            .args([
                "workspace",
                "--preset",
                "table1",
                "--grid-step",
                "4",
                "--points",
            ])
            .arg(points)
            .output()
            .unwrap()
    };
    // A device is never replaced.
    let out = ws(std::path::Path::new("/dev/null"));
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a regular file"));
    let meta = std::fs::metadata("/dev/null").unwrap();
    assert!(!meta.is_file(), "/dev/null was replaced");
    // A directory, and a file as a parent: refused before any work.
    for (p, why) in [
        (d.clone(), "is a directory"),
        (d.join("afile/points.parquet"), "is not a directory"),
        (d.join("points.csv"), "a .parquet file"),
    ] {
        std::fs::write(d.join("afile"), b"x").unwrap();
        let out = ws(&p);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(why), "{err}");
        assert!(
            out.stdout.is_empty(),
            "work was done: {}",
            String::from_utf8_lossy(&out.stdout)
        );
    }
    // A symlink: the file it points to is replaced, the link stays.
    let target = d.join("real.parquet");
    std::fs::write(&target, b"old").unwrap();
    std::os::unix::fs::symlink(&target, d.join("link.parquet")).unwrap();
    let out = ws(&d.join("link.parquet"));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(target.is_file());
    assert_ne!(std::fs::read(&target).unwrap(), b"old");
    assert!(std::fs::symlink_metadata(d.join("link.parquet"))
        .unwrap()
        .file_type()
        .is_symlink());
    // A study's output directory that is a file.
    let study = write_study(&d, SWEEP);
    let out = run_cli(&study, &d.join("afile"), &[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a directory"));
    // No table format at all.
    let e = validate_error(&SWEEP.replace(
        "  strut_diameter: 2",
        "  strut_diameter: 2\noutput:\n  formats: []",
    ));
    assert!(e.contains("output.formats"), "{e}");
}

#[test]
fn skipped_solids_are_said() {
    let d = tmpdir("solids");
    let out = stewart()
        .args([
            "workspace",
            "--preset",
            "table1",
            "--grid-step",
            "0.4",
            "--theta-max",
            "0",
            "--pictures",
        ])
        .arg(d.join("pics"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("VTK and PLY solids are not written"), "{err}");
    assert!(!d.join("pics/workspace.vtk").exists());
    assert!(d.join("pics/section_x0.png").exists());
}

#[test]
fn file_messages_are_in_the_files_words() {
    insta::assert_snapshot!(
        "sweep_values",
        validate_error(&SWEEP.replace("r2: [20, 25, 30]", "r2: [20, abc]"))
    );
    insta::assert_snapshot!(
        "linspace_count",
        validate_error(&SWEEP.replace("r2: [20, 25, 30]", "r2: {linspace: [20, 30, 2.5]}"))
    );
    let d = tmpdir("design-files");
    let design = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        let out = stewart()
            .arg("show")
            .arg("--design")
            .arg(&p)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
        let e = String::from_utf8_lossy(&out.stderr).to_string();
        e.split_once(&format!("{name}: "))
            .map(|x| x.1.trim().to_string())
            .unwrap_or(e)
    };
    insta::assert_snapshot!(
        "joint_axis",
        design(
            "axis.yaml",
            "preset: table1\njoint_axis: {base: [[0, 0, 1]]}\n"
        )
    );
    insta::assert_snapshot!(
        "duplicate_key",
        design("dup.yaml", "model: stewart\nr1: 50\nr2: 25\nr1: 40\n")
    );
}

#[test]
fn tracking_off_the_strut_range_is_marked() {
    let d = tmpdir("track-range");
    // The tracking design's struts are 9.3 to 22.8 long: rising from its home
    // height 5.5 to 30 leaves them.
    std::fs::write(
        d.join("up.csv"),
        "t,x,y,z,roll,pitch,yaw\n0,0,0,5.5,0,0,0\n1,0,0,30,0,0,0\n",
    )
    .unwrap();
    let study = write_study(
        &d,
        "schema: 1\nname: up\nkind: track\ndesign: {preset: track}\ntrack:\n  trajectories: [up.csv]\n  period_s: 0.01\noutput: {pictures: false}\n",
    );
    let out = run_cli(&study, &d.join("out"), &["--progress", "none"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("reachable: false"), "{err}");
    let csv = std::fs::read_to_string(d.join("out/track_summary.csv")).unwrap();
    let (head, row) = csv.split_once('\n').unwrap();
    let col = head
        .split(',')
        .position(|c| c == "unreachable_samples")
        .unwrap();
    let n: usize = row.split(',').nth(col).unwrap().parse().unwrap();
    assert!(n > 0 && n < 100, "{n} of 100 samples unreachable");
    let samples = std::fs::read_to_string(d.join("out/track_samples.csv")).unwrap();
    assert!(samples.lines().next().unwrap().contains("reachable"));
}

#[test]
fn the_small_things() {
    // `--progress bar` draws into a log file too.
    let d = tmpdir("small");
    let study = write_study(&d, SWEEP);
    let out = run_cli(&study, &d.join("out"), &["--progress", "bar"]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("/6 designs"));
    // `show` prints the joint axes; the help names every preset.
    let out = stewart()
        .args(["show", "--preset", "table1"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains("base joint axis"));
    let out = stewart().args(["ik", "--help"]).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains("track"));
    // FK reports convergence by the length residual as well.
    let out = stewart()
        .args([
            "fk",
            "--preset",
            "table1",
            "--lengths",
            "72,72,72,72,72,72",
            "--json",
        ])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        v["lengths_within_tolerance"],
        serde_json::json!(true),
        "{v}"
    );
    assert_eq!(v["converged"], serde_json::json!(true), "{v}");
    // `plot` on a directory without pictures says why.
    std::fs::create_dir_all(d.join("empty")).unwrap();
    let e = refused(&["plot", d.join("empty").to_str().unwrap()]);
    assert!(e.contains("nothing to redraw"), "{e}");
}

#[test]
fn sweep_plots_draw_one_line_per_combination() {
    // A product and a zip pair: volume against r2 has one line per
    // (phi_deg, zip pair), never a line through both zip values.
    let d = tmpdir("zip-plots");
    let text = SWEEP.replace(
        "phi_deg: [20, 40]",
        "phi_deg: [20, 40]\n  zip:\n    lmin: [45, 50]\n    lmax: [85, 90]",
    );
    let study = write_study(&d, &text);
    let out = run_cli(&study, &d.join("out"), &["--progress", "none"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(d.join("out/sweep_volume_vs_r2_by_phi_deg.svg")).unwrap();
    for label in [
        "phi_deg = 20, lmin = 45, lmax = 85",
        "phi_deg = 40, lmin = 50, lmax = 90",
    ] {
        assert!(svg.contains(label), "{label} missing");
    }
    // Against lmin, its zip partner lmax is not another line.
    let svg = std::fs::read_to_string(d.join("out/sweep_volume_vs_lmin_by_r2.svg")).unwrap();
    assert!(svg.contains("r2 = 20, phi_deg = 20") && !svg.contains("lmax = 85"));
}

#[test]
fn the_smallest_step_named_passes_and_tiny_steps_never_overflow() {
    use stewart::workspace::{check_work, WorkspaceSettings};
    let design = stewart::study::DesignSpec::preset("table1")
        .unwrap()
        .build(None)
        .unwrap();
    let named = |e: stewart::Error| -> f64 {
        let t = e.to_string();
        let at = t.split("at least ").nth(1).unwrap_or_else(|| panic!("{t}"));
        at.split(' ').next().unwrap().parse().unwrap()
    };
    for (step, max) in [(0.5, 100_000u64), (1e-17, 1_000_000), (1e-300, 1_000_000)] {
        let s = WorkspaceSettings {
            grid_step: step,
            max_points: max,
            ..Default::default()
        };
        let suggested = named(check_work(&design, &s).unwrap_err());
        let ok = WorkspaceSettings {
            grid_step: suggested,
            ..s.clone()
        };
        assert!(check_work(&design, &ok).is_ok(), "{suggested} from {step}");
    }
    let cone = WorkspaceSettings {
        theta_step_deg: 1e-9,
        ..Default::default()
    };
    let suggested = named(cone.validate().unwrap_err());
    let ok = WorkspaceSettings {
        theta_step_deg: suggested,
        ..Default::default()
    };
    assert!(ok.validate().is_ok(), "{suggested}");
    // A vertical-only cone has one direction whatever the azimuths.
    let vertical = WorkspaceSettings {
        theta_max_deg: 0.0,
        azimuths: 3600,
        spin_search_deg: vec![10.0; 20],
        ..Default::default()
    };
    assert!(vertical.validate().is_ok());
}

/// A node keeps its cone level in 8 bits: 129 levels once wrapped round
/// to a wrong volume. More than 127 are refused with the smallest step that
/// fits, and at that step the vertical level is the default cone's and the
/// finer cone (every default ring among its rings) is no larger at ϑmax.
#[test]
fn more_cone_levels_than_a_node_can_hold_are_refused() {
    let e = refused(&[
        "workspace",
        "--preset",
        "table1",
        "--grid-step",
        "4",
        "--theta-step",
        "0.157",
    ]);
    assert!(
        e.contains("--theta-step") && e.contains("0.157") && e.contains("129 cone levels"),
        "{e}"
    );
    let step = e
        .split("at least ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap();
    assert_eq!(step.parse::<f64>().unwrap(), 0.16, "{e}");
    let levels = |extra: &[&str]| -> Vec<f64> {
        let v = crate::common::json_output(
            stewart()
                .args([
                    "workspace",
                    "--preset",
                    "table1",
                    "--grid-step",
                    "4",
                    "--json",
                ])
                .args(extra),
        );
        v["levels"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l["volume"].as_f64().unwrap())
            .collect()
    };
    let fine = levels(&["--theta-step", step]);
    let coarse = levels(&[]);
    // ϑmax / 0.16 = 125 rings and the vertical.
    assert_eq!(fine.len(), 126);
    assert_eq!(fine[0], coarse[0]);
    let (top_fine, top_coarse) = (fine[125], coarse[4]);
    assert!(
        top_fine > 0.9 * top_coarse && top_fine <= top_coarse,
        "{top_fine} vs {top_coarse}"
    );
    assert!(
        fine.windows(2).all(|w| w[1] <= w[0]),
        "levels shrink with ϑ"
    );
}

/// A link that leads nowhere, given as any output file of `ik`, `fk` or
/// `workspace`, is refused before any work (exit 2, naming the flag and
/// the path), and nothing is created where it points; so is a dangling
/// link among the output's directories.
#[test]
fn dangling_links_are_refused_for_every_output() {
    let d = tmpdir("dangling");
    std::fs::write(d.join("poses.csv"), "x,y,z,roll,pitch,yaw\n0,0,70,0,0,0\n").unwrap();
    std::fs::write(
        d.join("lengths.csv"),
        "l1,l2,l3,l4,l5,l6\n80.81,80.81,80.81,80.81,80.81,80.81\n",
    )
    .unwrap();
    let (poses, lengths) = (d.join("poses.csv"), d.join("lengths.csv"));
    let p = |s: &str| d.join(s).to_string_lossy().to_string();
    let cases: Vec<(&str, Vec<String>, &str)> = vec![
        (
            "--out",
            vec![
                "ik".into(),
                "--preset".into(),
                "table1".into(),
                "--poses".into(),
                p("poses.csv"),
            ],
            "out.csv",
        ),
        (
            "--out",
            vec![
                "fk".into(),
                "--preset".into(),
                "table1".into(),
                "--lengths-file".into(),
                p("lengths.csv"),
            ],
            "out.parquet",
        ),
        (
            "--points",
            vec![
                "workspace".into(),
                "--preset".into(),
                "table1".into(),
                "--grid-step".into(),
                "5".into(),
            ],
            "points.parquet",
        ),
        (
            "--boxes",
            vec![
                "workspace".into(),
                "--preset".into(),
                "table1".into(),
                "--grid-step".into(),
                "5".into(),
            ],
            "boxes.parquet",
        ),
    ];
    assert!(poses.is_file() && lengths.is_file());
    for (i, (flag, args, file)) in cases.iter().enumerate() {
        // The link names a file in directories that do not exist, and a
        // file in one that does; the third case is a dangling link as a
        // directory of the output.
        std::fs::create_dir_all(d.join("there")).unwrap();
        let links = [
            (format!("link{i}-{file}"), format!("missing{i}/deep/{file}")),
            (format!("near{i}-{file}"), format!("there/{i}-{file}")),
            (format!("dir{i}"), format!("gone{i}")),
        ];
        for (k, (link, target)) in links.iter().enumerate() {
            std::os::unix::fs::symlink(target, d.join(link)).unwrap();
            let given = if k == 2 {
                d.join(link).join(file)
            } else {
                d.join(link)
            };
            let out = stewart().args(args).arg(flag).arg(&given).output().unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(
                out.status.code(),
                Some(2),
                "{flag} {}: {err}",
                given.display()
            );
            assert!(err.contains(&format!("{flag}: ")), "{err}");
            assert!(err.contains(&given.display().to_string()), "{err}");
            assert!(err.contains("leads nowhere"), "{err}");
            assert!(
                out.stdout.is_empty(),
                "work was done: {}",
                String::from_utf8_lossy(&out.stdout)
            );
        }
        assert!(
            !d.join(format!("missing{i}")).exists(),
            "{flag}: its directories were created"
        );
        assert!(
            !d.join(format!("there/{i}-{file}")).exists(),
            "{flag}: written through"
        );
        assert!(
            !d.join(format!("gone{i}")).exists(),
            "{flag}: a directory was created"
        );
    }
}

/// Two outputs of one command that are one file (the same path, another
/// spelling of it, a link to it, or a file the pictures write) are refused
/// before any work, naming both flags; nothing is written.
#[test]
fn two_outputs_in_one_file_are_refused() {
    let d = tmpdir("same-file");
    std::fs::create_dir_all(d.join("sub")).unwrap();
    std::fs::write(d.join("real.parquet"), b"keep").unwrap();
    std::os::unix::fs::symlink("real.parquet", d.join("link.parquet")).unwrap();
    let ws = |extra: &[&std::ffi::OsStr]| {
        stewart()
            .args(["workspace", "--preset", "table1", "--grid-step", "5"])
            .args(extra)
            .output()
            .unwrap()
    };
    let s = |p: &std::path::Path| p.as_os_str().to_owned();
    let cases = [
        (d.join("same.parquet"), d.join("same.parquet"), "--points"),
        (
            d.join("same.parquet"),
            d.join("sub/../same.parquet"),
            "--points",
        ),
        (d.join("real.parquet"), d.join("link.parquet"), "--points"),
    ];
    for (points, boxes, other) in &cases {
        let out = ws(&[
            "--points".as_ref(),
            &s(points),
            "--boxes".as_ref(),
            &s(boxes),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(
            err.contains("`--boxes`") && err.contains(&format!("`{other}`")),
            "{err}"
        );
        assert!(out.stdout.is_empty(), "work was done");
    }
    assert!(!d.join("same.parquet").exists());
    assert_eq!(std::fs::read(d.join("real.parquet")).unwrap(), b"keep");
    // The section table the pictures write in their folder.
    let pics = d.join("pics");
    let out = ws(&[
        "--pictures".as_ref(),
        &s(&pics),
        "--points".as_ref(),
        &s(&pics.join("section_x0.parquet")),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("`--points`") && err.contains("`--pictures`"),
        "{err}"
    );
    assert!(!pics.exists());
    // Distinct files, the pictures' folder among them, are fine.
    let out = ws(&[
        "--pictures".as_ref(),
        &s(&pics),
        "--points".as_ref(),
        &s(&pics.join("points.parquet")),
        "--boxes".as_ref(),
        &s(&d.join("boxes.parquet")),
        "--gap".as_ref(),
        "0.3".as_ref(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "pics/points.parquet",
        "boxes.parquet",
        "pics/section_x0.parquet",
    ] {
        assert!(d.join(f).is_file(), "{f}");
    }
}

/// The hidden temporary a killed write leaves (`.NAME.PID.N.tmp`) is
/// removed by the next write of the same output when its process is gone;
/// a temporary of a running process (this test's) and those of other
/// names are kept.
#[test]
fn temporaries_of_killed_writes_are_removed_by_the_next_write() {
    let d = tmpdir("stale-tmp");
    std::fs::write(d.join("poses.csv"), "x,y,z,roll,pitch,yaw\n0,0,70,0,0,0\n").unwrap();
    // Above any Linux pid_max (2^22): no such process.
    let dead = 99_999_999u32;
    let live = std::process::id();
    for out_name in ["out.csv", "out.parquet"] {
        let stale = d.join(format!(".{out_name}.{dead}.0.tmp"));
        let running = d.join(format!(".{out_name}.{live}.7.tmp"));
        let other = d.join(format!(".other.{out_name}.{dead}.0.tmp"));
        for f in [&stale, &running, &other] {
            std::fs::write(f, vec![0u8; 4096]).unwrap();
        }
        crate::common::succeeds(
            stewart()
                .args(["ik", "--preset", "table1", "--poses"])
                .arg(d.join("poses.csv"))
                .arg("--out")
                .arg(d.join(out_name)),
        );
        assert!(d.join(out_name).is_file());
        assert!(
            !stale.exists(),
            "{}: the dead run's temporary is left",
            stale.display()
        );
        assert!(
            running.exists(),
            "a running process's temporary was removed"
        );
        assert!(other.exists(), "another output's temporary was removed");
    }
    // The same for `workspace --points` (the streamed Parquet writer).
    let stale = d.join(format!(".points.parquet.{dead}.3.tmp"));
    std::fs::write(&stale, b"torn").unwrap();
    crate::common::succeeds(
        stewart()
            .args([
                "workspace",
                "--preset",
                "table1",
                "--grid-step",
                "5",
                "--points",
            ])
            .arg(d.join("points.parquet")),
    );
    assert!(!stale.exists());
}

/// An optimisation whose best design is too large for the workspace grid
/// of its pictures finishes: the tables and `run.json` are written, the
/// picture is skipped with a note (in `run.json` too), exit 0, and a rerun
/// does the same.
#[test]
fn a_best_design_too_large_for_the_pictures_is_skipped_with_a_note() {
    let d = tmpdir("huge-best");
    let study = write_study(
        &d,
        "schema: 1
name: huge_best
kind: optimize
design: {preset: table1}
search:
  lmax: [2000, 3000]
objectives:
  - maximize: lmax
optimizer: {evaluations: 8, population: 4, seed: 1}
workspace: {grid_step: 2, theta_max_deg: 20}
output: {formats: [csv], pictures: true}
",
    );
    let out_dir = d.join("out");
    for attempt in 0..2 {
        let out = run_cli(&study, &out_dir, &[]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "run {attempt}: {err}");
        assert!(err.contains("pictures of the best design"), "{err}");
        assert!(err.contains("max_points"), "{err}");
        let run: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out_dir.join("run.json")).unwrap()).unwrap();
        let notes = run["notes"].as_array().expect("notes in run.json");
        assert!(
            notes
                .iter()
                .any(|n| n.as_str().is_some_and(|n| n.contains("skipped"))),
            "{notes:?}"
        );
        assert!(out_dir.join("evaluations.csv").is_file());
        assert!(out_dir.join("best.yaml").is_file());
        assert!(out_dir.join("pictures/convergence.png").is_file());
        assert!(!out_dir.join("pictures/best").exists());
        // The best design is indeed beyond the grid: its own workspace run
        // at the study's grid step is refused the same way.
        let ws = stewart()
            .args(["workspace", "--grid-step", "2", "--design"])
            .arg(out_dir.join("best.yaml"))
            .output()
            .unwrap();
        assert_eq!(ws.status.code(), Some(2));
        let ws_err = String::from_utf8_lossy(&ws.stderr);
        let nodes = ws_err
            .split_once("the grid would have ")
            .and_then(|(_, r)| r.split_once(" nodes"))
            .map(|(n, _)| n)
            .unwrap_or_else(|| panic!("{ws_err}"));
        assert!(
            err.contains(&format!("the grid would have {nodes} nodes")),
            "{err}"
        );
    }
}

/// Runs `stewart ARGS` in `dir` expecting exit 2 within `seconds`, and
/// returns standard error.
fn refused_in(dir: &std::path::Path, args: &[&str], seconds: f64) -> String {
    let t0 = std::time::Instant::now();
    let out = stewart().current_dir(dir).args(args).output().unwrap();
    let took = t0.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&out.stderr).trim().to_string();
    assert_eq!(
        out.status.code(),
        Some(2),
        "{args:?}: {}",
        &err[..err.len().min(2000)]
    );
    assert!(took < seconds, "{args:?} took {took:.1} s");
    err
}

#[test]
fn a_huge_field_is_quoted_in_a_few_dozen_characters() {
    let d = tmpdir("huge-field");
    let field = "a".repeat(10_000_000);
    let count = "(10000000 characters)";
    // A data file's cell, and a header name.
    std::fs::write(
        d.join("poses.csv"),
        format!("x,y,z,roll,pitch,yaw\n0,0,{field},0,0,0\n"),
    )
    .unwrap();
    std::fs::write(
        d.join("header.csv"),
        format!("x,y,{field},roll,pitch,yaw\n0,0,70,0,0,0\n"),
    )
    .unwrap();
    // A required-workspace points file, and a trajectory.
    std::fs::write(d.join("points.csv"), format!("x,y,z\n0,0,{field}\n")).unwrap();
    std::fs::write(
        d.join("path.csv"),
        format!("t,x,y,z,roll,pitch,yaw\n0,0,0,70,0,0,0\n1,0,0,{field},0,0,0\n"),
    )
    .unwrap();
    std::fs::write(
        d.join("points.yaml"),
        "schema: 1\nname: p\nkind: optimize\ndesign: {preset: table1}\nsearch: {lmax: [60, 130]}\nobjectives: [{minimize: lmax}]\nconstraints: [required_coverage >= 1]\nrequired_workspace: {shape: points, file: points.csv, theta_max_deg: 15}\noptimizer: {evaluations: 10, population: 5, seed: 1}\n",
    )
    .unwrap();
    std::fs::write(
        d.join("track.yaml"),
        "schema: 1\nname: t\nkind: track\ndesign: {preset: track}\ntrack:\n  trajectories: [path.csv]\n  speeds: [1]\n  predictors: [none]\n  formulations: [f3]\n  methods: [nr]\n  period_s: 0.01\n",
    )
    .unwrap();
    let ik = |file: &str| -> Vec<String> {
        [
            "ik", "--preset", "table1", "--poses", file, "--out", "out.csv",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    for args in [
        ik("poses.csv"),
        ik("header.csv"),
        vec!["validate".into(), "points.yaml".into()],
        vec![
            "run".into(),
            "track.yaml".into(),
            "--out".into(),
            "track-out".into(),
        ],
    ] {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let e = refused_in(&d, &args, 20.0);
        assert!(e.len() < 1000, "{args:?}: {} bytes of message", e.len());
        assert!(e.contains(count), "{args:?}: {e}");
        assert!(
            e.contains(&format!("aaaa{}", '…')) || e.contains("aaaa\"…"),
            "{args:?}: {e}"
        );
    }
}

#[test]
fn endless_and_oversized_design_and_study_files_are_refused() {
    let d = tmpdir("oversized");
    // A sparse file of 1 GiB (no disk used): refused after reading 16 MiB.
    let big = d.join("big.yaml");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(1 << 30)
        .unwrap();
    let e = refused_in(
        &d,
        &["ik", "--design", "big.yaml", "--pose", "0,0,70,0,0,0"],
        10.0,
    );
    assert!(
        e.contains("big.yaml") && e.contains("larger than 16 MiB") && e.contains("16777216"),
        "{e}"
    );
    let e = refused_in(&d, &["validate", "big.yaml"], 10.0);
    assert!(
        e.contains("big.yaml") && e.contains("the study file is larger than 16 MiB"),
        "{e}"
    );
    // A device that never ends.
    #[cfg(unix)]
    {
        let e = refused_in(
            &d,
            &["ik", "--design", "/dev/zero", "--pose", "0,0,70,0,0,0"],
            10.0,
        );
        assert!(
            e.contains("/dev/zero") && e.contains("larger than 16 MiB"),
            "{e}"
        );
    }
    // Exactly at the limit is read (and judged as YAML: a comment).
    let at = d.join("at.yaml");
    let mut text = "preset: table1\n".to_string();
    text.push_str(&format!("#{}\n", "x".repeat((16 << 20) - text.len() - 2)));
    assert_eq!(text.len(), 16 << 20);
    std::fs::write(&at, &text).unwrap();
    crate::common::succeeds(stewart().current_dir(&d).args([
        "ik",
        "--design",
        "at.yaml",
        "--pose",
        "0,0,70,0,0,0",
    ]));
}

#[test]
fn deep_nesting_is_refused_quickly_naming_the_line() {
    let d = tmpdir("deep");
    let deep = "[".repeat(100_000);
    std::fs::write(
        d.join("design.yaml"),
        format!("preset: table1\nbase_joints: {deep}\n"),
    )
    .unwrap();
    std::fs::write(
        d.join("study.yaml"),
        format!("{SWEEP}notes: x\nextra: {{a: {deep}\n"),
    )
    .unwrap();
    let e = refused_in(
        &d,
        &["ik", "--design", "design.yaml", "--pose", "0,0,70,0,0,0"],
        5.0,
    );
    assert!(
        e.contains("design.yaml: line 2: lists or mappings nested more than 64 deep"),
        "{e}"
    );
    let e = refused_in(&d, &["validate", "study.yaml"], 5.0);
    let line = SWEEP.lines().count() + 2;
    assert!(
        e.contains(&format!(
            "study.yaml: line {line}: lists or mappings nested more than 64 deep"
        )),
        "{e}"
    );
    // 64 levels pass the scan and reach the design's own checks.
    let ok = format!("{}1{}", "[".repeat(64), "]".repeat(64));
    std::fs::write(
        d.join("d64.yaml"),
        format!("preset: table1\nbase_joints: {ok}\n"),
    )
    .unwrap();
    let e = refused_in(
        &d,
        &["ik", "--design", "d64.yaml", "--pose", "0,0,70,0,0,0"],
        5.0,
    );
    assert!(!e.contains("nested more than"), "{e}");
}
