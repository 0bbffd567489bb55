//! The boundary surface of one workspace level on a grid, as a closed
//! triangle mesh (for the report page's 3-D view).
//!
//! The grid gives each node a level; the solid of level k is the set of
//! nodes whose level is at least k. Its surface is extracted by naive
//! surface nets (S. F. F. Gibson, "Constrained elastic surface nets",
//! MERL TR-99-24, 1999, without the relaxation): every cell (the cube of
//! eight neighbouring nodes) whose corners are mixed gets one vertex, the
//! mean of the midpoints of its edges that join a node inside to one
//! outside; every such grid edge gets the quad of the four cells around
//! it, oriented with its normal from the inside node to the outside one.
//! Nodes beyond the grid count as outside, so the surface is closed.
//!
//! The surface runs half-way between inside and outside nodes, so the
//! volume it encloses is close to the grid count `count · step³` (each node
//! stands for the cube of side `step` around it); the tests compare both
//! with a ball's closed-form volume.

use super::Grid;

/// A closed, consistently oriented triangle mesh (normals outward).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Surface {
    /// Vertex positions, in the grid's length unit.
    pub positions: Vec<[f64; 3]>,
    /// Triangles as vertex indices, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl Surface {
    /// The volume the mesh encloses (the divergence theorem over its
    /// triangles): positive for an outward-oriented closed mesh.
    pub fn enclosed_volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.positions[i as usize]);
                let cross = [
                    b[1] * c[2] - b[2] * c[1],
                    b[2] * c[0] - b[0] * c[2],
                    b[0] * c[1] - b[1] * c[0],
                ];
                (a[0] * cross[0] + a[1] * cross[1] + a[2] * cross[2]) / 6.0
            })
            .sum()
    }
}

/// The surface of the nodes of `grid` whose level (`levels`, z-fastest as
/// every per-node array) is at least `min_level`; `None` when `levels` does
/// not hold one entry per node.
pub fn level_surface(grid: &Grid, levels: &[i8], min_level: i8) -> Option<Surface> {
    let (nx, ny, nz) = grid.dims();
    if grid.node_count()? != levels.len() {
        return None;
    }
    let n = [nx as i64, ny as i64, nz as i64];
    let inside = |p: [i64; 3]| {
        (0..3).all(|a| (0..n[a]).contains(&p[a]))
            && levels[((p[0] * n[1] + p[1]) * n[2] + p[2]) as usize] >= min_level
    };
    // Cells c ∈ [−1, n−1] per axis: the cube of nodes c..=c+1.
    let m = [nx + 1, ny + 1, nz + 1];
    let cell_index = |c: [i64; 3]| {
        (((c[0] + 1) as usize * m[1]) + (c[1] + 1) as usize) * m[2] + (c[2] + 1) as usize
    };
    let origin = [
        grid.ix.0 as f64 * grid.step,
        grid.iy.0 as f64 * grid.step,
        grid.iz.0 as f64 * grid.step,
    ];
    let mut vertex_of = vec![u32::MAX; m[0] * m[1] * m[2]];
    let mut surface = Surface::default();
    // The cube's 12 edges as pairs of corner offsets.
    const CORNERS: [[i64; 3]; 8] = [
        [0, 0, 0],
        [1, 0, 0],
        [0, 1, 0],
        [1, 1, 0],
        [0, 0, 1],
        [1, 0, 1],
        [0, 1, 1],
        [1, 1, 1],
    ];
    const EDGES: [(usize, usize); 12] = [
        (0, 1),
        (2, 3),
        (4, 5),
        (6, 7),
        (0, 2),
        (1, 3),
        (4, 6),
        (5, 7),
        (0, 4),
        (1, 5),
        (2, 6),
        (3, 7),
    ];
    let mut vertex = |c: [i64; 3], surface: &mut Surface| -> u32 {
        let slot = &mut vertex_of[cell_index(c)];
        if *slot != u32::MAX {
            return *slot;
        }
        let corner_in = CORNERS.map(|o| inside([c[0] + o[0], c[1] + o[1], c[2] + o[2]]));
        let (mut sum, mut count) = ([0.0; 3], 0.0);
        for &(a, b) in &EDGES {
            if corner_in[a] != corner_in[b] {
                for (ax, s) in sum.iter_mut().enumerate() {
                    *s += c[ax] as f64 + 0.5 * (CORNERS[a][ax] + CORNERS[b][ax]) as f64;
                }
                count += 1.0;
            }
        }
        let at = |ax: usize| origin[ax] + sum[ax] / count * grid.step;
        surface.positions.push([at(0), at(1), at(2)]);
        *slot = (surface.positions.len() - 1) as u32;
        *slot
    };
    // Every grid edge from node p along axis a (p may be the padding node
    // −1): the quad of the four cells around it, counter-clockwise seen
    // from +a (b × c = a for the cyclic axes b, c).
    for a in 0..3 {
        let (b, c) = ((a + 1) % 3, (a + 2) % 3);
        for i in -1..n[0] {
            for j in -1..n[1] {
                for k in -1..n[2] {
                    let p = [i, j, k];
                    let mut q = p;
                    q[a] += 1;
                    let (pin, qin) = (inside(p), inside(q));
                    if pin == qin {
                        continue;
                    }
                    let cell = |db: i64, dc: i64| {
                        let mut cc = p;
                        cc[b] += db - 1;
                        cc[c] += dc - 1;
                        cc
                    };
                    let ring = [cell(0, 0), cell(1, 0), cell(1, 1), cell(0, 1)];
                    let mut v = ring.map(|cc| vertex(cc, &mut surface));
                    if !pin {
                        v.reverse();
                    }
                    surface.triangles.push([v[0], v[1], v[2]]);
                    surface.triangles.push([v[0], v[2], v[3]]);
                }
            }
        }
    }
    Some(surface)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    /// The levels of a grid: 0 where `f(x, y, z)` holds, −1 elsewhere.
    fn levels_of(grid: &Grid, f: impl Fn([f64; 3]) -> bool) -> Vec<i8> {
        (0..grid.node_count().unwrap())
            .map(|idx| if f(grid.node(idx).unwrap()) { 0 } else { -1 })
            .collect()
    }

    /// Every directed edge is matched by its reverse as often: the mesh is
    /// closed and consistently oriented.
    fn assert_closed(s: &Surface) {
        let mut edges: HashMap<(u32, u32), i64> = HashMap::new();
        for t in &s.triangles {
            for e in 0..3 {
                let (u, v) = (t[e], t[(e + 1) % 3]);
                assert_ne!(u, v, "a degenerate triangle {t:?}");
                *edges.entry((u.min(v), u.max(v))).or_default() += if u < v { 1 } else { -1 };
            }
        }
        let open = edges.values().filter(|&&n| n != 0).count();
        assert_eq!(open, 0, "{open} edges are not matched by their reverse");
    }

    #[test]
    fn a_ball_encloses_its_closed_form_volume() {
        let (r, step) = (10.0_f64, 0.5);
        let grid = Grid::covering(step, [-12.0, -11.0, -10.5], [11.0, 12.0, 13.0]);
        let levels = levels_of(&grid, |[x, y, z]| {
            (x - 0.3).powi(2) + (y + 0.2).powi(2) + (z - 1.1).powi(2) <= r * r
        });
        let s = level_surface(&grid, &levels, 0).unwrap();
        assert_closed(&s);
        let exact = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let count = levels.iter().filter(|&&l| l >= 0).count() as f64 * step.powi(3);
        let v = s.enclosed_volume();
        assert!((v - exact).abs() < 0.02 * exact, "{v} against {exact}");
        assert!((v - count).abs() < 0.02 * count, "{v} against {count}");
        // Every vertex lies within a cell of the sphere.
        for p in &s.positions {
            let d = ((p[0] - 0.3).powi(2) + (p[1] + 0.2).powi(2) + (p[2] - 1.1).powi(2)).sqrt();
            assert!(
                (d - r).abs() <= step * 3f64.sqrt(),
                "a vertex at distance {d}"
            );
        }
    }

    #[test]
    fn a_box_touching_the_grid_edge_is_closed_half_a_step_outside_its_nodes() {
        // Nodes x ∈ [0, 4], y ∈ [0, 2], z ∈ [0, 3] (step 1) are inside; the
        // box fills the grid in y and z, so the padding closes it there.
        let grid = Grid {
            step: 1.0,
            ix: (0, 6),
            iy: (0, 2),
            iz: (0, 3),
        };
        let levels = levels_of(&grid, |[x, _, _]| x <= 4.0);
        let s = level_surface(&grid, &levels, 0).unwrap();
        assert_closed(&s);
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &s.positions {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
        assert_eq!((lo, hi), ([-0.5; 3], [4.5, 2.5, 3.5]));
        // Between the box of the nodes and the box half a step outside.
        let v = s.enclosed_volume();
        assert!(v > 4.0 * 2.0 * 3.0 && v < 5.0 * 3.0 * 4.0, "{v}");
    }

    #[test]
    fn two_solids_and_a_level_choice() {
        // Two balls at levels 0 and 1: level 1 alone is the smaller one.
        let grid = Grid::covering(1.0, [-20.0, -8.0, -8.0], [20.0, 8.0, 8.0]);
        let levels: Vec<i8> = (0..grid.node_count().unwrap())
            .map(|idx| {
                let [x, y, z] = grid.node(idx).unwrap();
                if (x + 10.0).powi(2) + y * y + z * z <= 36.0 {
                    1
                } else if (x - 10.0).powi(2) + y * y + z * z <= 25.0 {
                    0
                } else {
                    -1
                }
            })
            .collect();
        let both = level_surface(&grid, &levels, 0).unwrap();
        let one = level_surface(&grid, &levels, 1).unwrap();
        assert_closed(&both);
        assert_closed(&one);
        let ball = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        assert!((one.enclosed_volume() - ball(6.0)).abs() < 0.06 * ball(6.0));
        assert!((both.enclosed_volume() - ball(6.0) - ball(5.0)).abs() < 0.06 * ball(6.0));
        assert!(one.positions.iter().all(|p| p[0] < 0.0));
        assert_eq!(level_surface(&grid, &levels[1..], 0), None);
        assert!(level_surface(&grid, &levels, 2)
            .unwrap()
            .triangles
            .is_empty());
    }
}
