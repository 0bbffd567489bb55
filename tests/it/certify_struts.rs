//! Certified volumes where strut distances bound the workspace: Table 1
//! with strut diameter 12.5 and Table 2 with strut diameter 2. The boxes
//! agree with the grid node by node (inside boxes hold only counted nodes,
//! outside boxes none), and so do the cut parts of the boxes a section
//! plane meets (nodes in a proven polygon are counted, nodes outside a
//! possible one are not).

use crate::common;
use stewart::geometry::Design;
use stewart::output::pictures::certified_section;
use stewart::workspace::certify::{certify, BoxClass, KeepBoxes, Unwatched};
use stewart::workspace::{evaluate, volume, Grid, WorkspaceSettings};

/// Step 2, rings to 5°, the diameter and the gap given.
fn thick(dia: f64, gap: f64) -> WorkspaceSettings {
    WorkspaceSettings {
        grid_step: 2.0,
        theta_max_deg: 5.0,
        strut_diameter: dia,
        certify_gap: gap,
        ..Default::default()
    }
}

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

/// The designs, each with a strut diameter at which collisions bind.
fn designs() -> Vec<(&'static str, Design, f64)> {
    vec![
        ("table1", common::table1(), 12.5),
        ("table1 d = 12.8", common::table1(), 12.8),
        ("table2", common::table2(), 2.0),
    ]
}

#[test]
fn thick_strut_boxes_agree_with_the_grid() {
    for (name, design, dia) in designs() {
        let s = thick(dia, 0.2);
        // collisions bind: the volume with the diameter is smaller
        let with = volume(&design, &s).unwrap();
        let without = volume(&design, &thick(0.0, 0.2)).unwrap();
        assert!(
            with.volumes
                .iter()
                .zip(&without.volumes)
                .any(|(a, b)| a < b),
            "{name}: collisions do not bind ({:?})",
            with.volumes
        );
        let cert = certify(&design, &s, KeepBoxes::All, &Unwatched).unwrap();
        assert!(cert.gap_reached, "{name}: {:?}", cert.stopped);
        let (grid, levels) = grid_levels(&design, &s);
        for (k, l) in cert.levels.iter().enumerate() {
            let v = with.volumes[k];
            // the grid count is an estimate, close to the bounds at step 2
            assert!(
                l.volume_inner <= v * 1.02 && v <= l.volume_outer * 1.02 && l.gap <= 0.2,
                "{name}, level {k}: {l:?} against the count {v}"
            );
        }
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
                                    assert!(lev >= k as i8, "{name}: node ({ix}, {iy}, {iz}) in an inside box at level {k} has grid level {lev}");
                                }
                                BoxClass::Outside => {
                                    outside += 1;
                                    assert!(lev < k as i8, "{name}: node ({ix}, {iy}, {iz}) in an outside box at level {k} has grid level {lev}");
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
            "{name}: {inside} inside, {outside} outside checks"
        );
    }
}

/// The cut parts on section planes: every node in a proven polygon is
/// counted by the grid, no node outside a possible one is; and many nodes
/// are decided by the cuts (where the whole boxes are undecided).
#[test]
fn thick_strut_cut_parts_agree_with_the_grid() {
    for (name, design, dia) in designs() {
        let s = thick(dia, 0.1);
        let (grid, levels) = grid_levels(&design, &s);
        let top = 1;
        let (mut proven, mut excluded) = (0u64, 0u64);
        for (axis, value) in [('x', 6.0), ('y', 4.0)] {
            let cert = certify(
                &design,
                &s,
                KeepBoxes::plane(&grid, axis, value),
                &Unwatched,
            )
            .unwrap();
            assert!(cert.gap_reached, "{name}: {:?}", cert.stopped);
            for level in 0..=top {
                let sec = certified_section(&cert, &grid, axis, value, level).expect("boxes");
                let plane = (sec.value / grid.step).round() as i64;
                for ((u, v, class), cut) in sec.cells.iter().zip(&sec.cuts) {
                    let (BoxClass::Undecided, Some((inner, outer))) = (class, cut) else {
                        continue;
                    };
                    for iu in (u[0] / grid.step).ceil() as i64..=(u[1] / grid.step).floor() as i64 {
                        for iv in
                            (v[0] / grid.step).ceil() as i64..=(v[1] / grid.step).floor() as i64
                        {
                            let (ix, iy, iz) = match axis {
                                'x' => (plane, iu, iv),
                                _ => (iu, plane, iv),
                            };
                            let Some(idx) = grid.index(ix, iy, iz) else {
                                continue;
                            };
                            let node = [iu as f64 * grid.step, iv as f64 * grid.step];
                            let counted = levels[idx] >= level as i8;
                            if common::in_convex_polygon(inner, node, 1e-9) == Some(true) {
                                assert!(counted, "{name}: node {node:?} ({axis} = {value}, level {level}) in a proven polygon is not counted");
                                proven += 1;
                            }
                            if common::in_convex_polygon(outer, node, 1e-9) == Some(false) {
                                assert!(!counted, "{name}: node {node:?} ({axis} = {value}, level {level}) outside a possible polygon is counted");
                                excluded += 1;
                            }
                        }
                    }
                }
            }
        }
        assert!(
            proven > 100 && excluded > 100,
            "{name}: {proven} nodes proven and {excluded} excluded by cuts"
        );
    }
}
