//! The model-2 column prefilter: along a vertical line of tool positions,
//! the z values where every guideway quadratic (eq. 18) can have its chosen
//! root in [0, 1] at the vertical tool direction (R = I). Outside them the
//! vertical fails with a guideway failure, so the grid skips those nodes.
//!
//! With `p = a − B_p` (a the platform joint), `u = B_k − B_p` and
//! `f(s) = |p − s·u|² − l² = |u|²s² − 2(p·u)s + |p|² − l²` (roots
//! `s_lo ≤ s_hi`, vertex `v = p·u / |u|²`, discriminant
//! `D = |u|²(l² − dist(a, line)²)`):
//!
//! * `s_lo ∈ [0, 1]` ⇔ `D ≥ 0` ∧ `f(0) ≥ 0` ∧ `v ≥ 0` ∧ (`f(1) ≤ 0` ∨ `v ≤ 1`):
//!   `f(0) < 0` puts 0 strictly between the roots; when `f(0) ≥ 0` both
//!   roots lie on the side of 0 where the vertex is. `f(1) ≤ 0` puts 1
//!   between the roots; otherwise both roots are below 1 exactly when the
//!   vertex is.
//! * `s_hi ∈ [0, 1]` ⇔ `D ≥ 0` ∧ `f(1) ≥ 0` ∧ `v ≤ 1` ∧ (`f(0) ≤ 0` ∨ `v ≥ 0`),
//!   by the mirror argument.
//!
//! Along the line `a = a0 + z·e_z` each condition is a polynomial
//! inequality of degree ≤ 2 in z, so each guideway's set is a short union of
//! intervals, found in closed form.
//!
//! Soundness (the prefilter may keep a node that fails, never drop one that
//! passes): every condition `q(z) ≤ 0` is replaced by `q(z) ≤ τ` with
//! `τ = 1e-9·scale²` (scale: the largest length involved), far above the
//! rounding of the grid's own evaluation of q (a dozen operations, relative
//! error below 1e-14), and every root is widened by `1e-9·(scale + |root|)`
//! for the rounding of the root itself. The grid then adds one node of
//! margin on each side of every interval.

use nalgebra::Vector3;

/// A sorted union of disjoint closed intervals (ends may be infinite).
pub(crate) type Set = Vec<(f64, f64)>;

const ALL: (f64, f64) = (f64::NEG_INFINITY, f64::INFINITY);

/// One guideway seen from the tool point: `B_p − a_i` (so `p = t − q`),
/// the direction `u`, the strut length and the root rule.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GuidewayColumn {
    q: Vector3<f64>,
    u: Vector3<f64>,
    l: f64,
    low: bool,
}

impl GuidewayColumn {
    pub(crate) fn new(
        bp: &Vector3<f64>,
        u: &Vector3<f64>,
        a: &Vector3<f64>,
        l: f64,
        low: bool,
    ) -> Self {
        Self {
            q: bp - a,
            u: *u,
            l,
            low,
        }
    }

    /// A superset of the z values on the line `(x, y, ·)` where the chosen
    /// root lies in [0, 1] at R = I.
    pub(crate) fn z_set(&self, x: f64, y: f64) -> Set {
        let p0 = Vector3::new(x - self.q.x, y - self.q.y, -self.q.z);
        let (u, l) = (&self.u, self.l);
        let uu = u.norm_squared();
        let scale = l + p0.norm() + uu.sqrt() + 1.0;
        let tau = 1e-9 * scale * scale;
        let pu = p0.dot(u);
        // D ≥ 0: dist(a, line)² − l² ≤ 0, with û = u/|u|.
        let uh = u / uu.sqrt();
        let pu_h = p0.dot(&uh);
        let cyl = le_zero(
            1.0 - uh.z * uh.z,
            2.0 * (p0.z - pu_h * uh.z),
            p0.norm_squared() - pu_h * pu_h - l * l,
            tau,
            scale,
        );
        // f(0) ≥ 0: l² − |p|² ≤ 0;  f(0) ≤ 0: |p|² − l² ≤ 0.
        let out0 = le_zero(-1.0, -2.0 * p0.z, l * l - p0.norm_squared(), tau, scale);
        let in0 = le_zero(1.0, 2.0 * p0.z, p0.norm_squared() - l * l, tau, scale);
        // f(1) with p − u.
        let p1 = p0 - u;
        let out1 = le_zero(-1.0, -2.0 * p1.z, l * l - p1.norm_squared(), tau, scale);
        let in1 = le_zero(1.0, 2.0 * p1.z, p1.norm_squared() - l * l, tau, scale);
        // v ≥ 0: −p·u ≤ 0;  v ≤ 1: p·u − |u|² ≤ 0 (times |u|² > 0).
        let above0 = le_zero(0.0, -u.z, -pu, tau, scale);
        let below1 = le_zero(0.0, u.z, pu - uu, tau, scale);
        if self.low {
            intersect(
                &intersect(&intersect(&cyl, &out0), &above0),
                &union(&in1, &below1),
            )
        } else {
            intersect(
                &intersect(&intersect(&cyl, &out1), &below1),
                &union(&in0, &above0),
            )
        }
    }
}

/// A superset of `{z : a·z² + b·z + c ≤ τ}` for `a ∈ [−1, 1]`, roots
/// widened by `1e-9·(scale + |root|)`.
fn le_zero(a: f64, b: f64, c: f64, tau: f64, scale: f64) -> Set {
    let c = c - tau;
    let widen = |r: f64| 1e-9 * (scale + r.abs());
    if a == 0.0 {
        if b == 0.0 {
            return if c <= 0.0 { vec![ALL] } else { Vec::new() };
        }
        let r = -c / b;
        return if b > 0.0 {
            vec![(f64::NEG_INFINITY, r + widen(r))]
        } else {
            vec![(r - widen(r), f64::INFINITY)]
        };
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        // No real root: the sign of a everywhere.
        return if a > 0.0 { Vec::new() } else { vec![ALL] };
    }
    // Stable roots: q = −(b + sign(b)·√disc)/2, roots q/a and c/q.
    let sq = disc.sqrt();
    let qv = -0.5 * (b + if b >= 0.0 { sq } else { -sq });
    let (r1, r2) = if qv == 0.0 {
        (0.0, 0.0)
    } else {
        let (x, y) = (qv / a, c / qv);
        if x <= y {
            (x, y)
        } else {
            (y, x)
        }
    };
    let (lo, hi) = (r1 - widen(r1), r2 + widen(r2));
    if a > 0.0 {
        vec![(lo, hi)]
    } else if lo < hi {
        vec![(f64::NEG_INFINITY, lo), (hi, f64::INFINITY)]
    } else {
        vec![ALL]
    }
}

/// Intersection of two sets.
pub(crate) fn intersect(a: &Set, b: &Set) -> Set {
    let mut out = Vec::new();
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        let lo = a[i].0.max(b[j].0);
        let hi = a[i].1.min(b[j].1);
        if lo <= hi {
            out.push((lo, hi));
        }
        if a[i].1 < b[j].1 {
            i += 1;
        } else {
            j += 1;
        }
    }
    out
}

/// Union of two sets.
fn union(a: &Set, b: &Set) -> Set {
    let mut all: Vec<(f64, f64)> = a.iter().chain(b).copied().collect();
    all.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out: Set = Vec::with_capacity(all.len());
    for iv in all {
        match out.last_mut() {
            Some(last) if iv.0 <= last.1 => last.1 = last.1.max(iv.1),
            _ => out.push(iv),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::guideway_roots;

    fn contains(s: &Set, z: f64) -> bool {
        s.iter().any(|&(a, b)| a <= z && z <= b)
    }

    /// Every z where the chosen root is in [0, 1] lies in the set, and the
    /// set is not much larger (points well inside the complement fail).
    #[test]
    fn z_set_contains_every_passing_point() {
        let mut rng = crate::rng::SplitMix64::new(7);
        for case in 0..400 {
            let bp = Vector3::new(
                rng.range(-80.0, 80.0),
                rng.range(-80.0, 80.0),
                rng.range(-5.0, 5.0),
            );
            let u = Vector3::new(
                rng.range(-60.0, 60.0),
                rng.range(-60.0, 60.0),
                rng.range(-50.0, 50.0),
            );
            let a = Vector3::new(
                rng.range(-10.0, 10.0),
                rng.range(-10.0, 10.0),
                rng.range(-15.0, 0.0),
            );
            let l = rng.range(20.0, 90.0);
            let low = case % 2 == 0;
            let col = GuidewayColumn::new(&bp, &u, &a, l, low);
            let (x, y) = (rng.range(-60.0, 60.0), rng.range(-60.0, 60.0));
            let set = col.z_set(x, y);
            let mut passed = 0;
            for k in -2000..2000 {
                let z = k as f64 * 0.1;
                let t = Vector3::new(x, y, z);
                let pass = guideway_roots(&bp, &u, &(t + a), l)
                    .map(|(lo, hi)| if low { lo } else { hi })
                    .is_some_and(|s| (0.0..=1.0).contains(&s));
                if pass {
                    passed += 1;
                    assert!(
                        contains(&set, z),
                        "case {case}: z = {z} passes but is outside {set:?}"
                    );
                }
            }
            // The set is tight: its length is within 0.3 of the passing length.
            let len: f64 = set
                .iter()
                .map(|&(a, b)| (b.min(200.0) - a.max(-200.0)).max(0.0))
                .sum();
            assert!(
                len <= passed as f64 * 0.1 + 0.3 * (set.len() as f64 + 1.0),
                "case {case}: set {set:?} of length {len} for {passed} passing nodes"
            );
        }
    }

    #[test]
    fn set_operations() {
        let a = vec![(0.0, 2.0), (5.0, 8.0)];
        let b = vec![(1.0, 6.0)];
        assert_eq!(intersect(&a, &b), vec![(1.0, 2.0), (5.0, 6.0)]);
        assert_eq!(union(&a, &b), vec![(0.0, 8.0)]);
        // Roots ±2, widened outward by 1e-9·(1 + 2).
        let w = 3e-9;
        let close = |s: Set, want: Set| {
            assert_eq!(s.len(), want.len(), "{s:?}");
            for (a, b) in s.iter().zip(&want) {
                assert!((a.0 - b.0).abs() < 1e-15 || a.0 == b.0, "{s:?}");
                assert!((a.1 - b.1).abs() < 1e-15 || a.1 == b.1, "{s:?}");
            }
        };
        close(le_zero(1.0, 0.0, -4.0, 0.0, 1.0), vec![(-2.0 - w, 2.0 + w)]);
        close(
            le_zero(-1.0, 0.0, 4.0, 0.0, 1.0),
            vec![(f64::NEG_INFINITY, -2.0 - w), (2.0 + w, f64::INFINITY)],
        );
        assert!(le_zero(1.0, 0.0, 4.0, 0.0, 1.0).is_empty());
        // The tolerance τ admits a tangent point.
        close(
            le_zero(1.0, 0.0, 0.0, 1e-12, 1.0),
            vec![(-1e-6 - 1e-9, 1e-6 + 1e-9)],
        );
    }
}
