//! A box cut by half-spaces: a convex polytope kept as its face polygons,
//! clipped one half-space at a time, with its volume.
//!
//! The certification uses it inside boxes that straddle the workspace
//! boundary: the part of the box where affine lower bounds of every
//! constraint are non-negative is proven inside, the part where affine
//! upper bounds are is all that can be inside (see `eval::box_cuts`).
//!
//! **Rounding.** Coordinates are relative to the box centre, so every
//! number is at most the box radius ρ. A vertex within `CLIP_TOL·|g|·ρ` of
//! a cutting plane counts as on it, so the same plane twice (six struts
//! with one constraint, a rounding error apart) cuts once; a cut that
//! would leave a face nearly in the plane, overlapping the new face, is
//! refused instead (see [`ClippedBox::clip`]). A new vertex lies on an
//! edge at the parameter `s_p / (s_p − s_q)` of two values of opposite
//! sign (no cancellation), so it is within a few ulps·ρ of the exact one,
//! and the volume, a sum of tetrahedra from an interior point, within
//! about `1e-13 ×` the box volume per clip, far below the padding of the
//! callers (`VOLUME_SLACK`).

use nalgebra::Vector3;

/// A convex polytope: the box `±h` (centred at the origin) cut by
/// half-spaces `g·x ≥ t`.
#[derive(Debug, Clone)]
pub(crate) struct ClippedBox {
    /// Face polygons, each convex with its vertices in cyclic order.
    faces: Vec<Vec<Vector3<f64>>>,
    /// The box's radius |h|.
    radius: f64,
}

/// Relative tolerance of a vertex on a cutting plane (see
/// [`ClippedBox::clip`]): far above the rounding of `g·x − t` (a few ulps
/// of `|g|·ρ`), far below what a cut is worth.
const CLIP_TOL: f64 = 1e-12;

impl ClippedBox {
    /// The box `[−h, h]` (each `h_k > 0`).
    pub(crate) fn new(h: &Vector3<f64>) -> Self {
        // Corner k is at ±h by its bits (x: 1, y: 2, z: 4); each face in
        // cyclic order.
        const FACES: [[usize; 4]; 6] = [
            [0, 2, 6, 4],
            [1, 5, 7, 3],
            [0, 4, 5, 1],
            [2, 3, 7, 6],
            [0, 1, 3, 2],
            [4, 6, 7, 5],
        ];
        let corner = |k: usize| {
            let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
            Vector3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z)
        };
        let faces = FACES.iter().map(|f| f.map(corner).to_vec()).collect();
        Self {
            faces,
            radius: h.norm(),
        }
    }

    /// The empty polytope.
    pub(crate) fn empty() -> Self {
        Self {
            faces: Vec::new(),
            radius: 0.0,
        }
    }

    /// Whether nothing is left.
    pub(crate) fn is_empty(&self) -> bool {
        self.faces.is_empty()
    }

    /// Keeps the part where `g·x ≥ t`, up to `CLIP_TOL·|g|·ρ`: a vertex
    /// within that of the plane counts as on it (so that a plane through
    /// a face already cut, or cut again, adds no second face), and the
    /// kept part may reach that far beyond the plane. Callers that need a
    /// subset shift `t` by [`ClippedBox::clip_tolerance`] first.
    ///
    /// Returns `false`, and leaves the polytope as it was, when the cut is
    /// ill-conditioned: a face nearly in the plane would keep a part that
    /// the new face covers too (three or more of its points within the
    /// tolerance, spanning an area), or the new face would not be convex.
    /// Then the volume could count a part twice; callers drop the inner
    /// part (a subset) or skip the cut of the outer one (a superset).
    #[must_use]
    pub(crate) fn clip(&mut self, g: &Vector3<f64>, t: f64) -> bool {
        let tol = self.clip_tolerance(g);
        let side = |x: &Vector3<f64>| g.dot(x) - t;
        let (mut any_out, mut any_in) = (false, false);
        for f in &self.faces {
            for x in f {
                if side(x) >= -tol {
                    any_in = true;
                } else {
                    any_out = true;
                }
            }
        }
        if !any_out {
            return true;
        }
        if !any_in {
            self.faces.clear();
            return true;
        }
        // A face part within the tolerance is worth at most a strip this
        // wide along the face's edge.
        let strip = 10.0 * tol / g.norm().max(f64::MIN_POSITIVE) * self.radius;
        let mut cap: Vec<Vector3<f64>> = Vec::new();
        let mut faces = Vec::with_capacity(self.faces.len() + 1);
        for f in &self.faces {
            let mut out = Vec::with_capacity(f.len() + 1);
            let first_cap = cap.len();
            for (k, p) in f.iter().enumerate() {
                let q = &f[(k + 1) % f.len()];
                let (sp, sq) = (side(p), side(q));
                let (p_in, q_in) = (sp >= -tol, sq >= -tol);
                if p_in {
                    out.push(*p);
                    if sp <= tol {
                        // On the plane: a vertex of the cut face too.
                        cap.push(*p);
                    }
                }
                // A crossing at a kept end within the tolerance is that
                // end (pushed as a vertex); otherwise it is computed from
                // the kept end, at a parameter in (0, 1).
                let crossing = match (p_in, q_in) {
                    (true, false) if sp > tol => Some((p, q, sp, sq)),
                    (false, true) if sq > tol => Some((q, p, sq, sp)),
                    _ => None,
                };
                if let Some((a, b, sa, sb)) = crossing {
                    let x = a + (b - a) * (sa / (sa - sb));
                    out.push(x);
                    cap.push(x);
                }
            }
            if polygon_area(&cap[first_cap..]) > strip {
                return false;
            }
            if out.len() >= 3 {
                faces.push(out);
            }
        }
        match cap_polygon(cap, g) {
            Some(face) if !is_convex(&face, g, strip) => return false,
            Some(face) => faces.push(face),
            None => {}
        }
        self.faces = faces;
        if self.faces.len() < 4 {
            // Fewer than four faces bound no volume.
            self.faces.clear();
        }
        true
    }

    /// How far from a plane of normal `g` a vertex counts as on it.
    pub(crate) fn clip_tolerance(&self, g: &Vector3<f64>) -> f64 {
        CLIP_TOL * g.norm() * self.radius
    }

    /// The polygon the plane `x_axis = value` cuts from the polytope, in
    /// cyclic order; empty when the plane misses it.
    pub(crate) fn section(&self, axis: usize, value: f64) -> Vec<Vector3<f64>> {
        let mut pts = Vec::new();
        for f in &self.faces {
            for (k, p) in f.iter().enumerate() {
                let q = &f[(k + 1) % f.len()];
                let (sp, sq) = (p[axis] - value, q[axis] - value);
                if sp == 0.0 {
                    pts.push(*p);
                } else if sq != 0.0 && (sp < 0.0) != (sq < 0.0) {
                    let mut x = p + (q - p) * (sp / (sp - sq));
                    x[axis] = value;
                    pts.push(x);
                }
            }
        }
        let mut n = Vector3::zeros();
        n[axis] = 1.0;
        cap_polygon(pts, &n).unwrap_or_default()
    }

    /// The volume: tetrahedra from the mean of the vertices (inside, the
    /// polytope being convex) over a fan of every face.
    pub(crate) fn volume(&self) -> f64 {
        let mut o = Vector3::zeros();
        let mut n = 0usize;
        for f in &self.faces {
            for x in f {
                o += x;
                n += 1;
            }
        }
        if n == 0 {
            return 0.0;
        }
        o /= n as f64;
        let mut v = 0.0;
        for f in &self.faces {
            let a = f[0] - o;
            for k in 1..f.len() - 1 {
                let (b, c) = (f[k] - o, f[k + 1] - o);
                v += a.dot(&b.cross(&c)).abs();
            }
        }
        v / 6.0
    }
}

/// The area of a planar polygon in cyclic order (0 for fewer than three
/// points).
fn polygon_area(p: &[Vector3<f64>]) -> f64 {
    if p.len() < 3 {
        return 0.0;
    }
    let mut s = Vector3::zeros();
    for k in 1..p.len() - 1 {
        s += (p[k] - p[0]).cross(&(p[k + 1] - p[0]));
    }
    0.5 * s.norm()
}

/// Whether a polygon in cyclic order about `g` turns one way only (each
/// corner's turn no more than `slack` (an area) the other way).
fn is_convex(p: &[Vector3<f64>], g: &Vector3<f64>, slack: f64) -> bool {
    let n = g.normalize();
    let m = p.len();
    let turns: Vec<f64> = (0..m)
        .map(|k| {
            let (a, b, c) = (p[k], p[(k + 1) % m], p[(k + 2) % m]);
            (b - a).cross(&(c - b)).dot(&n)
        })
        .collect();
    turns.iter().all(|&t| t >= -slack) || turns.iter().all(|&t| t <= slack)
}

/// The polygon of the cut points on the plane with normal `g`, in cyclic
/// order (sorted by angle about their mean); `None` when fewer than three
/// distinct points.
fn cap_polygon(mut pts: Vec<Vector3<f64>>, g: &Vector3<f64>) -> Option<Vec<Vector3<f64>>> {
    if pts.len() < 3 {
        return None;
    }
    let scale = pts.iter().map(|p| p.amax()).fold(0.0, f64::max).max(1e-300);
    let tol = 1e-12 * scale;
    // Each cut point comes from both faces of its edge: drop repeats.
    let mut uniq: Vec<Vector3<f64>> = Vec::with_capacity(pts.len() / 2 + 1);
    for p in pts.drain(..) {
        if !uniq.iter().any(|q| (p - q).amax() <= tol) {
            uniq.push(p);
        }
    }
    if uniq.len() < 3 {
        return None;
    }
    let n = g.normalize();
    let e1 = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = (e1 - n * n.dot(&e1)).normalize();
    let e2 = n.cross(&e1);
    let m = uniq.iter().sum::<Vector3<f64>>() / uniq.len() as f64;
    let mut keyed: Vec<(f64, Vector3<f64>)> = uniq
        .into_iter()
        .map(|p| {
            let d = p - m;
            (d.dot(&e2).atan2(d.dot(&e1)), p)
        })
        .collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
    Some(keyed.into_iter().map(|(_, p)| p).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    fn h() -> Vector3<f64> {
        Vector3::new(1.0, 0.5, 2.0)
    }

    #[test]
    fn the_box_and_a_halving() {
        let mut b = ClippedBox::new(&h());
        assert!((b.volume() - 8.0).abs() < 1e-12);
        assert!(b.clip(&Vector3::new(0.0, 0.0, 1.0), 0.0));
        assert!((b.volume() - 4.0).abs() < 1e-12);
        // A plane that misses keeps everything, or nothing.
        assert!(b.clip(&Vector3::new(1.0, 0.0, 0.0), -5.0));
        assert!((b.volume() - 4.0).abs() < 1e-12);
        assert!(b.clip(&Vector3::new(1.0, 0.0, 0.0), 5.0));
        assert!(b.is_empty() && b.volume() == 0.0);
    }

    /// A corner cut off by x + y + z ≥ t: the removed tetrahedron of the
    /// unit cube corner has volume s³/6 for s = t + 3 (|h| = 1).
    #[test]
    fn a_corner_tetrahedron() {
        let one = Vector3::new(1.0, 1.0, 1.0);
        for s in [0.1, 0.5, 1.0, 1.7] {
            let mut b = ClippedBox::new(&one);
            assert!(b.clip(&one, s - 3.0));
            let want = 8.0 - s * s * s / 6.0;
            assert!((b.volume() - want).abs() < 1e-12, "s {s}: {}", b.volume());
        }
    }

    /// The section z = 0.5 of the box cut by x + 2y ≥ 0: the rectangle
    /// [−1, 1] × [−0.5, 0.5] halved by a line through its centre, area 1
    /// (shoelace formula).
    #[test]
    fn a_section_polygon() {
        let mut b = ClippedBox::new(&h());
        assert!(b.clip(&Vector3::new(1.0, 2.0, 0.0), 0.0));
        let poly = b.section(2, 0.5);
        assert!(poly.iter().all(|p| p.z == 0.5));
        let area: f64 = (0..poly.len())
            .map(|k| {
                let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
                p.x * q.y - q.x * p.y
            })
            .sum::<f64>()
            .abs()
            / 2.0;
        assert!((area - 1.0).abs() < 1e-12, "{area}");
        assert!(b.section(2, 2.5).is_empty());
    }

    /// The same plane again, or planes a rounding error apart (six struts
    /// with one constraint), leave the volume of one cut: no face twice.
    #[test]
    fn repeated_planes_cut_once() {
        let mut rng = SplitMix64::new(1);
        for case in 0..200 {
            let g = Vector3::new(rng.sym(1.0), rng.sym(1.0), rng.sym(1.0));
            let t = rng.range(-0.8, 0.8) * g.norm();
            let mut once = ClippedBox::new(&h());
            assert!(once.clip(&g, t));
            let want = once.volume();
            let mut b = ClippedBox::new(&h());
            for _ in 0..6 {
                let mut ulps = |x: f64| x * (1.0 + rng.sym(4.0) * f64::EPSILON);
                let gk = Vector3::new(ulps(g.x), ulps(g.y), ulps(g.z));
                assert!(b.clip(&gk, ulps(t)));
            }
            assert!(
                (b.volume() - want).abs() < 1e-9 * 8.0,
                "case {case}: {} vs {want}",
                b.volume()
            );
        }
    }

    /// A plane tilted from a face by about the tolerance (its corners
    /// within a few tolerances on both sides) is refused, not cut into a
    /// face the new one overlaps (which counted 8 % too much).
    #[test]
    fn a_nearly_coplanar_cut_is_refused() {
        let one = Vector3::new(1.0, 1.0, 1.0);
        let mut b = ClippedBox::new(&one);
        assert!(b.clip(&Vector3::z(), -0.5));
        let tau = b.clip_tolerance(&Vector3::z());
        let g = Vector3::new(0.6 * tau, 0.6 * tau, 1.0);
        let before = b.volume();
        if b.clip(&g, -0.5 + 0.5 * tau) {
            assert!(b.volume() <= 6.0 + 1e-9, "{}", b.volume());
        } else {
            assert_eq!(b.volume(), before);
        }
    }

    /// Random half-spaces against a count of a fine lattice of points.
    #[test]
    fn random_cuts_against_a_lattice() {
        let mut rng = SplitMix64::new(7);
        let hb = h();
        let n = 60usize;
        for case in 0..20 {
            let mut b = ClippedBox::new(&hb);
            let mut planes = Vec::new();
            for _ in 0..(1 + case % 6) {
                let g = Vector3::new(rng.sym(1.0), rng.sym(1.0), rng.sym(1.0));
                let t = rng.range(-1.2, 0.6) * g.norm();
                // Each plane twice more, nearly parallel, as neighbouring
                // directions cut a box.
                for k in 0..3 {
                    let tilt = 1e-9 * k as f64;
                    let gk = g + Vector3::new(tilt, -tilt, 0.0);
                    assert!(b.clip(&gk, t + tilt));
                    planes.push((gk, t + tilt));
                }
            }
            let mut count = 0usize;
            for i in 0..n {
                for j in 0..n {
                    for k in 0..n {
                        let f = |a: usize, w: f64| w * (2.0 * (a as f64 + 0.5) / n as f64 - 1.0);
                        let x = Vector3::new(f(i, hb.x), f(j, hb.y), f(k, hb.z));
                        if planes.iter().all(|(g, t)| g.dot(&x) >= *t) {
                            count += 1;
                        }
                    }
                }
            }
            let lattice = count as f64 / (n * n * n) as f64 * 8.0 * hb.x * hb.y * hb.z;
            assert!(
                (b.volume() - lattice).abs() < 0.08,
                "case {case}: {} vs {lattice}",
                b.volume()
            );
        }
    }
}
