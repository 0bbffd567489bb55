//! The constant-orientation workspace (ϑmax = 0), which model 1 counts by
//! exact columns: the same counts as the vertical level of a cone run
//! (evaluated node by node), and as an independent count of Table 1 written
//! here from the constraints' definitions.

use crate::common::{table1, table2};
use stewart::geometry::Design;
use stewart::workspace::{volume, Evaluator, WorkspaceSettings};

fn at(theta_max_deg: f64, grid_step: f64, strut_diameter: f64) -> WorkspaceSettings {
    WorkspaceSettings {
        theta_max_deg,
        grid_step,
        strut_diameter,
        ..Default::default()
    }
}

/// ϑmax = 0 counts what level 0 of the paper's cone counts (its vertical
/// direction checked at every node that the lens prefilter keeps), for
/// both models, with and without a strut diameter.
#[test]
fn counts_equal_the_vertical_level_of_a_cone() {
    for (name, design) in [("table1", table1()), ("table2", table2())] {
        for d in [0.0, 2.0] {
            let flat = volume(&design, &at(0.0, 1.5, d)).unwrap();
            let cone = volume(&design, &at(20.0, 1.5, d)).unwrap();
            assert_eq!(flat.counts[0], cone.counts[0], "{name}, diameter {d}");
            assert_eq!(flat.grid_points, cone.grid_points, "{name}");
            assert!(flat.counts[0] > 10_000, "{name}: {:?}", flat.counts);
            assert_eq!(flat.face_points, 0, "{name}: the box holds the workspace");
        }
    }
}

/// Table 1 at ϑmax = 0 on a unit grid against a count written from the
/// definitions: every strut length in [lmin, lmax], both joint cones
/// (angle to the joint axis at most ψ), every platform joint above the base
/// plane; the same grid box, every node tested directly.
#[test]
fn table1_against_an_independent_count() {
    let design = table1();
    let Design::Stewart(d) = &design else {
        unreachable!()
    };
    let s = at(0.0, 1.0, 0.0);
    let summary = volume(&design, &s).unwrap();
    let g = Evaluator::new(&design, &s).unwrap().grid();
    let psi = d.psi_rad.expect("Table 1 has joint cones");
    let z0 = d.base_plane_z();
    let mut count = 0u64;
    let mut below_plane = 0u64;
    for ix in g.ix.0..=g.ix.1 {
        for p in g.slab_positions(ix) {
            let t = nalgebra::Vector3::from(p);
            let mut ok = true;
            let mut above = true;
            for i in 0..6 {
                let joint = t + d.platform[i];
                let w = joint - d.base[i];
                let l = w.norm();
                ok &= (d.lmin..=d.lmax).contains(&l);
                let angle =
                    |axis: &nalgebra::Vector3<f64>| (w.dot(axis) / l).clamp(-1.0, 1.0).acos();
                ok &= angle(&d.axes.base[i]) <= psi && angle(&d.axes.platform[i]) <= psi;
                above &= joint.z >= z0;
            }
            below_plane += (ok && !above) as u64;
            count += (ok && above) as u64;
        }
    }
    assert_eq!(summary.counts, vec![count]);
    assert_eq!(summary.grid_points, g.len());
    assert_eq!(
        below_plane, 0,
        "Table 1's cones keep its joints above the base"
    );
}
