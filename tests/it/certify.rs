//! Certified workspace volumes: the boxes agree with the grid, the bounds
//! hold a closed-form volume and tighten with the gap, and the command
//! line, the JSON and the study table carry them.

use crate::common::{self, json_output, stewart, tmpdir};
use nalgebra::Vector3;
use stewart::geometry::{Design, JointAxis, StewartDesign};
use stewart::workspace::certify::{certify, BoxClass, Certificate, KeepBoxes, Unwatched};
use stewart::workspace::{evaluate, Grid, WorkspaceSettings};

/// A coarse, quick setting: step 2, rings to 5°, the gap given.
fn quick(gap: f64) -> WorkspaceSettings {
    WorkspaceSettings {
        grid_step: 2.0,
        theta_max_deg: 5.0,
        certify_gap: gap,
        ..Default::default()
    }
}

/// The grid's level per node.
fn grid_levels(design: &Design, s: &WorkspaceSettings) -> (Grid, Vec<i8>) {
    let mut levels = Vec::new();
    let summary = evaluate(
        design,
        s,
        |slab| {
            levels.extend_from_slice(&slab.levels);
            Ok(())
        },
        |_, _| {},
    )
    .unwrap();
    (summary.grid, levels)
}

/// Every grid node inside a box proven inside at level k is counted at
/// level k by the grid evaluation, and no node counted lies in a box
/// proven outside — for both models.
#[test]
fn boxes_agree_with_the_grid() {
    for design in [common::table1(), common::table2()] {
        let s = quick(0.2);
        let cert = certify(&design, &s, KeepBoxes::All, &Unwatched).unwrap();
        let (grid, levels) = grid_levels(&design, &s);
        let step = grid.step;
        let (mut inside, mut outside) = (0u64, 0u64);
        for b in &cert.box_list {
            let range = |c: usize| {
                (
                    (b.lo[c] / step).ceil() as i64,
                    (b.hi[c] / step).floor() as i64,
                )
            };
            let (rx, ry, rz) = (range(0), range(1), range(2));
            for ix in rx.0..=rx.1 {
                for iy in ry.0..=ry.1 {
                    for iz in rz.0..=rz.1 {
                        let Some(idx) = grid.index(ix, iy, iz) else {
                            continue;
                        };
                        let lev = levels[idx];
                        for k in 0..cert.levels.len() {
                            match b.class(k) {
                                BoxClass::Inside => {
                                    inside += 1;
                                    assert!(
                                        lev >= k as i8,
                                        "node ({ix}, {iy}, {iz}) in an inside box at level {k} has grid level {lev}"
                                    );
                                }
                                BoxClass::Outside => {
                                    outside += 1;
                                    assert!(
                                        lev < k as i8,
                                        "node ({ix}, {iy}, {iz}) in an outside box at level {k} has grid level {lev}"
                                    );
                                }
                                BoxClass::Undecided => {}
                            }
                        }
                    }
                }
            }
        }
        assert!(
            inside > 1000 && outside > 1000,
            "{inside} inside, {outside} outside checks"
        );
    }
}

/// The bounds hold the grid count, reach the gap, and tighten as the gap
/// shrinks.
#[test]
fn bounds_hold_the_grid_count_and_tighten() {
    let design = common::table2();
    let coarse = certify(&design, &quick(0.2), KeepBoxes::None, &Unwatched).unwrap();
    let fine = certify(&design, &quick(0.05), KeepBoxes::None, &Unwatched).unwrap();
    let grid = stewart::workspace::volume(&design, &quick(0.05)).unwrap();
    for (k, (c, f)) in coarse.levels.iter().zip(&fine.levels).enumerate() {
        assert!(c.gap <= 0.2 && f.gap <= 0.05, "level {k}: {c:?} {f:?}");
        assert!(
            f.volume_outer - f.volume_inner < c.volume_outer - c.volume_inner,
            "level {k}: {c:?} {f:?}"
        );
        let v = grid.volumes[k];
        assert!(
            f.volume_inner <= v && v <= f.volume_outer,
            "level {k}: grid {v} outside [{}, {}]",
            f.volume_inner,
            f.volume_outer
        );
    }
    assert!(fine.gap_reached && fine.stopped.is_none());
}

/// A design whose six strut constraints are one spherical shell (the
/// platform is the base shifted by q, so every `t + a_i − b_i = t − q`)
/// and which has no joint limit: at the vertical direction the workspace is
/// the shell `lmin ≤ |t − q| ≤ lmax` cut by the base plane (every platform
/// joint, at height `t_z − q_z`, above z = 0: the half `t_z ≥ q_z`), of
/// volume 2π/3·(lmax³ − lmin³), and the certified bounds hold it.
#[test]
fn bounds_hold_a_closed_form_volume() {
    let q = Vector3::new(0.0, 0.0, -60.0);
    let base: [Vector3<f64>; 6] = std::array::from_fn(|i| {
        let a = (i as f64 * 60.0 + 10.0 * (i % 2) as f64).to_radians();
        Vector3::new(40.0 * a.cos(), 40.0 * a.sin(), 0.0)
    });
    let platform = base.map(|b| b - q);
    let (lmin, lmax) = (40.0, 55.0);
    let d =
        StewartDesign::from_joints(base, platform, lmin, lmax, None, JointAxis::Vertical).unwrap();
    let exact = 2.0 / 3.0 * std::f64::consts::PI * (lmax.powi(3) - lmin.powi(3));
    let s = WorkspaceSettings {
        grid_step: 2.0,
        theta_max_deg: 0.0,
        certify_gap: 0.001,
        ..Default::default()
    };
    let cert: Certificate = certify(&Design::Stewart(d), &s, KeepBoxes::None, &Unwatched).unwrap();
    let l = cert.levels[0];
    assert!(
        l.volume_inner <= exact && exact <= l.volume_outer,
        "{exact} outside [{}, {}]",
        l.volume_inner,
        l.volume_outer
    );
    assert!(l.gap <= 0.001, "{l:?}");
}

/// `--certify --json` adds `volume_inner` and `volume_outer` to every level
/// and at top level; `--boxes` writes the boxes; bad gaps are refused.
#[test]
fn command_line_certify() {
    let d = tmpdir("cli");
    let boxes = d.join("boxes.csv");
    let v = json_output(
        stewart()
            .args([
                "workspace",
                "--preset",
                "table1",
                "--grid-step",
                "3",
                "--theta-max",
                "5",
                "--gap",
                "0.1",
                "--json",
                "--boxes",
            ])
            .arg(&boxes),
    );
    let levels = v["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 2);
    for l in levels {
        let (i, o, g) = (
            l["volume_inner"].as_f64().unwrap(),
            l["volume_outer"].as_f64().unwrap(),
            l["volume"].as_f64().unwrap(),
        );
        assert!(i <= g && g <= o && o - i <= 0.1 * i, "{l}");
    }
    assert_eq!(v["volume_inner"], levels[1]["volume_inner"]);
    assert_eq!(v["volume_outer"], levels[1]["volume_outer"]);
    assert_eq!(v["certify"]["gap_reached"], true);
    let text = std::fs::read_to_string(&boxes).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("xmin,xmax,ymin,ymax,zmin,zmax,theta_deg,class,volume_inner,volume_outer")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(rows.len() > 500, "{} rows", rows.len());
    for class in ["inside", "outside", "undecided"] {
        assert!(rows.iter().any(|r| r[7] == class), "no {class} row");
    }
    // per level, the box bounds sum to the certified ones
    for l in levels {
        let theta = l["theta_deg"].as_f64().unwrap();
        let sum = |col: usize| -> f64 {
            rows.iter()
                .filter(|r| r[6].parse::<f64>().unwrap() == theta)
                .map(|r| r[col].parse::<f64>().unwrap())
                .sum()
        };
        for (col, key) in [(8, "volume_inner"), (9, "volume_outer")] {
            let want = l[key].as_f64().unwrap();
            assert!(
                (sum(col) - want).abs() <= 1e-6 * want,
                "{key} at {theta}: {} vs {want}",
                sum(col)
            );
        }
    }
    for (args, needle) in [
        (vec!["--gap", "0.1"], "--gap sets the certified bounds' gap"),
        (vec!["--certify", "--gap", "0"], "--gap"),
        (vec!["--certify", "--gap", "1.5"], "[0.0001, 1]"),
        (
            vec!["--certify", "--max-condition", "100"],
            "--max-condition",
        ),
    ] {
        let out = stewart()
            .args(["workspace", "--preset", "table1", "--grid-step", "4"])
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(e.contains(needle), "{args:?}: {e}");
    }
}

/// A study with `certify: true` has the bound columns, and
/// `certify_boxes: true` writes each design's boxes.
#[test]
fn study_certify_columns_and_boxes() {
    let d = tmpdir("study");
    let study = common::write_study(
        &d,
        "schema: 1\nname: certified\nkind: workspace\ndesign:\n  preset: table1\nworkspace:\n  grid_step: 4\n  theta_max_deg: 5\n  certify: true\n  certify_gap: 0.2\n  certify_boxes: true\noutput:\n  formats: [csv]\n",
    );
    let out_dir = d.join("out");
    let out = common::run_cli(&study, &out_dir, &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = std::fs::read_to_string(out_dir.join("designs.csv")).unwrap();
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    for col in [
        "volume_inner",
        "volume_outer",
        "volume_inner_theta_0_deg",
        "volume_outer_theta_5_deg",
    ] {
        assert!(header.contains(&col), "no {col} in {header:?}");
    }
    let row: Vec<&str> = table.lines().nth(1).unwrap().split(',').collect();
    let col = |name: &str| -> f64 {
        row[header.iter().position(|h| *h == name).unwrap()]
            .parse()
            .unwrap()
    };
    assert!(col("volume_inner") <= col("volume") && col("volume") <= col("volume_outer"));
    assert!(out_dir.join("boxes").join("design_0.parquet").is_file());
}

/// The certified section: the boxes the plane x = 0 cuts tile the grid
/// box's part of the plane, agree with the grid nodes of that plane, and
/// the picture shows the three classes in their colours, counted as drawn;
/// `--certify --pictures` writes it.
#[test]
fn certified_section_picture() {
    use stewart::output::pictures::certified_section;
    use stewart::output::plot::{write_certified_section, ImageFormat, CERTIFIED_COLOURS};
    let design = common::table1();
    let s = quick(0.2);
    let (grid, levels) = grid_levels(&design, &s);
    let cert = certify(&design, &s, KeepBoxes::plane(&grid, 'x', 0.2), &Unwatched).unwrap();
    let top = cert.levels.len() - 1;
    // the node plane nearest to x = 0.2, as the section picture takes it
    let sec = certified_section(&cert, &grid, 'x', 0.2, top).expect("boxes on the plane");
    assert_eq!(
        (sec.u_label.as_str(), sec.v_label.as_str(), sec.value),
        ("y", "z", 0.0)
    );
    // the boxes on the plane tile a rectangle (a plane on a face between
    // boxes takes those on one side)
    let (mut u0, mut u1, mut v0, mut v1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    let mut area = 0.0;
    for (u, v, _) in &sec.cells {
        (u0, u1, v0, v1) = (u0.min(u[0]), u1.max(u[1]), v0.min(v[0]), v1.max(v[1]));
        area += (u[1] - u[0]) * (v[1] - v[0]);
    }
    assert!(
        (area - (u1 - u0) * (v1 - v0)).abs() <= 1e-9 * area,
        "the boxes do not tile the plane"
    );
    // grid nodes of the plane against the classes at the top level
    // (and, in cut boxes, against their polygons: nodes inside the inner
    // one are counted, nodes outside the outer one are not)
    let (mut checked_in, mut checked_out, mut checked_cut) = (0, 0, 0);
    assert_eq!(sec.cuts.len(), sec.cells.len());
    for ((u, v, class), cut) in sec.cells.iter().zip(&sec.cuts) {
        for iy in (u[0] / grid.step).ceil() as i64..=(u[1] / grid.step).floor() as i64 {
            for iz in (v[0] / grid.step).ceil() as i64..=(v[1] / grid.step).floor() as i64 {
                let Some(idx) = grid.index(0, iy, iz) else {
                    continue;
                };
                let node = [iy as f64 * grid.step, iz as f64 * grid.step];
                let counted = levels[idx] >= top as i8;
                match (class, cut) {
                    (BoxClass::Inside, _) => {
                        assert!(counted);
                        checked_in += 1;
                    }
                    (BoxClass::Outside, _) => {
                        assert!(!counted);
                        checked_out += 1;
                    }
                    (BoxClass::Undecided, Some((inner, outer))) => {
                        if common::in_convex_polygon(inner, node, 1e-9) == Some(true) {
                            assert!(counted, "node {node:?} in an inner polygon");
                            checked_cut += 1;
                        }
                        if common::in_convex_polygon(outer, node, 1e-9) == Some(false) {
                            assert!(!counted, "node {node:?} outside an outer polygon");
                            checked_cut += 1;
                        }
                    }
                    (BoxClass::Undecided, None) => {}
                }
            }
        }
    }
    assert!(
        checked_in + checked_out + checked_cut > 500 && checked_cut > 100,
        "{checked_in} {checked_out} {checked_cut}"
    );
    let d = tmpdir("certified-section");
    let p = d.join("c.png");
    let counts = write_certified_section(&p, ImageFormat::Png, &sec, "table1", None).unwrap();
    let n = |c: BoxClass| sec.cells.iter().filter(|x| x.2 == c).count();
    assert_eq!(
        counts.boxes,
        [
            n(BoxClass::Inside),
            n(BoxClass::Undecided),
            n(BoxClass::Outside)
        ]
    );
    // every class has area (the cut boxes' polygons included)
    assert!(counts.area.iter().all(|&a| a > 0.0), "{:?}", counts.area);
    let png = common::read_png(&p);
    for c in CERTIFIED_COLOURS {
        let want = (c.0, c.1, c.2);
        let (x, y) = (counts.frame.x_px, counts.frame.y_px);
        let found = (y.0..y.1).any(|yy| (x.0..x.1).any(|xx| png.at(xx, yy) == want));
        assert!(found, "no pixel of colour {want:?} in the plot");
    }
    // a plane on the grid's upper face still has its boxes, tiling it
    let z_top = grid.iz.1 as f64 * grid.step;
    let cert = certify(&design, &s, KeepBoxes::plane(&grid, 'z', z_top), &Unwatched).unwrap();
    let face = certified_section(&cert, &grid, 'z', z_top + 0.4 * grid.step, top)
        .expect("boxes on the upper face");
    let extent =
        (grid.ix.1 - grid.ix.0) as f64 * (grid.iy.1 - grid.iy.0) as f64 * grid.step.powi(2);
    let area: f64 = face
        .cells
        .iter()
        .map(|(u, v, _)| (u[1] - u[0]) * (v[1] - v[0]))
        .sum();
    assert!((area - extent).abs() <= 1e-9 * extent, "{area} vs {extent}");
    // (the grid box has a node of margin around the workspace: nothing on
    // its faces is proven inside)
    assert!(face.cells.iter().all(|c| c.2 != BoxClass::Inside));
    assert!(face.cuts.iter().flatten().all(|(inner, _)| inner.len() < 3));
    // the command line
    let pics = d.join("pics");
    crate::common::succeeds(
        stewart()
            .args([
                "workspace",
                "--preset",
                "table1",
                "--grid-step",
                "3",
                "--theta-max",
                "5",
            ])
            .args(["--certify", "--gap", "0.2", "--pictures"])
            .arg(&pics),
    );
    for f in ["certified_x0.png", "certified_x0.svg", "section_x0.png"] {
        assert!(pics.join(f).is_file(), "no {f}");
    }
}

/// Table 2 under both readings, with the full settings of the paper's
/// table: the certified bounds hold the pinned grid counts at every level
/// (71830 for the text's reading, 107646 for `table2-beta105`), within a
/// gap of 20 % (the README gives the 1 % bounds, which take a minute each).
#[test]
fn table2_readings_certified() {
    for (preset, pinned) in [
        ("table2", [380665.0, 303352.0, 220770.0, 136735.0, 71830.0]),
        (
            "table2-beta105",
            [402491.0, 335435.0, 261638.0, 179732.0, 107646.0],
        ),
    ] {
        let d = stewart::study::DesignSpec::preset(preset)
            .unwrap()
            .build(None)
            .unwrap();
        let s = WorkspaceSettings {
            certify: true,
            certify_gap: 0.2,
            ..Default::default()
        };
        let summary = evaluate(&d, &s, |_| Ok(()), |_, _| {}).unwrap();
        assert_eq!(summary.volumes, pinned, "{preset}");
        let cert = summary.certificate.expect("certified");
        assert!(cert.gap_reached, "{preset}: {:?}", cert.stopped);
        for (l, v) in cert.levels.iter().zip(pinned) {
            assert!(
                l.volume_inner <= v && v <= l.volume_outer && l.gap <= 0.2,
                "{preset} at {}°: {} ≤ {v} ≤ {} (gap {})",
                l.theta_deg,
                l.volume_inner,
                l.volume_outer,
                l.gap
            );
        }
    }
}

/// The bounds do not depend on the thread count: the same bits with one
/// thread and with two.
#[test]
fn bounds_do_not_depend_on_the_threads() {
    let design = common::table2();
    let on = |n: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap();
        pool.install(|| certify(&design, &quick(0.05), KeepBoxes::None, &Unwatched).unwrap())
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(one.levels, two.levels);
    assert_eq!((one.boxes, one.rounds), (two.boxes, two.rounds));
}
