//! Affine brackets of the strut distances over a box of tool positions,
//! for one platform rotation: the part of a straddling box proven clear of
//! a collision, and the part that can be clear.
//!
//! A strut is the segment between two ends, each an affine function of the
//! tool position `t = c + δ` over the box up to a bounded error along a
//! fixed direction, `X(δ) = x + J·δ + ε·e` with `|ε| ≤ r`:
//!
//! * a model-1 base joint is fixed (`J = 0`, `r = 0`), a platform joint
//!   is `t + R·a_i` (`J = I`, `r = 0`), a guideway end is fixed;
//! * a model-2 slider is `B_p + s(t)·u` with `s` the chosen guideway root,
//!   `s·|u| = α ∓ √D` (`α = p·û`, `D = l² − |p|² + α²`, `p` the platform
//!   joint from the guideway's start). `α` is affine and D quadratic in δ;
//!   with `ΔD = D − D_c`, `√D − √D_c = ΔD/(2√D_c) − ΔD²/(2√D_c(√D + √D_c)²)`
//!   (exact), so `√D` is its tangent at the centre plus a remainder between
//!   `min(δᵀA_Dδ)/(2√D_c) − ΔD_max²/(2√D_c(√D_min + √D_c)²)` and
//!   `max(δᵀA_Dδ)/(2√D_c)`, second order in the box size. The slider is
//!   bracketed only where `D ≥ D_min > 0` over the whole box.
//!
//! The strut over the box lies in the convex hull of its ends' vertices
//! (`x ± r·e` for an end with an error), each affine in δ.
//!
//! **Inner (proven clear).** For any direction field `n(δ) ≠ 0`, the
//! distance of two convex sets is at least `min n·(y − x)/|n|` over their
//! points (the separating-axis bound), and a linear function is least over
//! a hull at a vertex: `dist ≥ min over vertex pairs (x_v, y_w) of
//! n·(y_w − x_v)/|n|`. With `n(δ) = n_c + G·δ` affine, each `n·(y_w − x_v)`
//! is a quadratic of δ, and `|n| ≤ 1 + n_c·Gδ + g²/(2(1 − g))` (`n_c` a unit
//! vector, `g ≥ |Gδ|` over the box, `g < 1`: from `|n|² = a² + |Gδ_⊥|²`,
//! `a = 1 + n_c·Gδ ≥ 1 − g`), so `dist ≥ d` follows from the quadratic
//! conditions `n·(y_w − x_v) − d·(1 + n_c·Gδ + g²/(2(1 − g))) ≥ 0`, whose
//! affine lower brackets (as in `box_cuts`) are the inner half-spaces.
//! `n_c` is the unit vector between the closest points at the centre, so
//! the bound is exact there (the separating-axis theorem); G turns n with
//! the struts so that it stays normal to every strut whose closest point is
//! inside it (`n(δ)·w(δ) = O(δ²)` for its strut vector w: `Gᵀw_c = −J_wᵀn_c`,
//! and `Gᵀn_c = 0`), which makes the bound's first-order change that of the
//! distance: its error is second order, as for the other constraints. With
//! the closest points at both struts' ends, G = 0.
//!
//! **Outer (can be clear).** The distance is at most that of any two
//! points of the struts, in particular those with the centre's closest
//! parameters `(s*, u*)`: `φ(δ) = X_j(u*) − X_i(s*)`, affine in δ up to
//! `|err| ≤ E` (the ends' errors weighted by the parameters). So
//! `dist ≥ d` implies `|φ_aff(δ)| ≥ d − E`, i.e. the quadratic
//! `|φ_aff|² − (d − E)² ≥ 0`, whose affine upper bracket is the outer
//! half-space (first-order exact by the envelope theorem: the closest
//! parameters are optimal at the centre).
//!
//! **Rounding.** The margins are those of `box_cuts` (`SLACK` of the
//! magnitudes: the coordinates for the inner conditions, the squared
//! lengths for the outer one).

use nalgebra::{Matrix3, Vector3};

use super::box_cuts::{quad_range, Cuts};
use super::box_proof::{PoseBox, SLACK};
use super::{Evaluator, PreparedModel, Rot, PAIRS};
use crate::constraints::distance::closest_params;

/// A strut end over the box: `x + J·δ + ε·e`, `|ε| ≤ r`.
#[derive(Debug, Clone, Copy)]
struct End {
    x: Vector3<f64>,
    j: Matrix3<f64>,
    e: Vector3<f64>,
    r: f64,
}

impl End {
    fn fixed(x: Vector3<f64>) -> Self {
        Self {
            x,
            j: Matrix3::zeros(),
            e: Vector3::zeros(),
            r: 0.0,
        }
    }

    fn moving(x: Vector3<f64>) -> Self {
        Self {
            j: Matrix3::identity(),
            ..Self::fixed(x)
        }
    }

    /// The vertices of the end's hull: `x ± r·e`, or x.
    fn vertices(&self, out: &mut [(Vector3<f64>, Matrix3<f64>); 4], n: &mut usize) {
        if self.r > 0.0 {
            out[*n] = (self.x - self.r * self.e, self.j);
            out[*n + 1] = (self.x + self.r * self.e, self.j);
            *n += 2;
        } else {
            out[*n] = (self.x, self.j);
            *n += 1;
        }
    }
}

/// The chosen guideway root over the box, `s(c + δ) = s_c + ∇s·δ + ε` with
/// ε in `[lo, hi]`, for the platform joint `pc` from the guideway's start
/// at the centre (see the module notes); `None` where the root may not
/// exist (or is near a tangent) somewhere in the box.
#[allow(clippy::too_many_arguments)]
fn slider(
    pc: &Vector3<f64>,
    ul: f64,
    uh: &Vector3<f64>,
    l: f64,
    root_low: bool,
    h: &Vector3<f64>,
) -> Option<(f64, Vector3<f64>, f64, f64)> {
    let alpha = pc.dot(uh);
    let d_c = l * l - pc.norm_squared() + alpha * alpha;
    let g_d = -2.0 * pc + 2.0 * alpha * uh;
    let a_d = uh * uh.transpose() - Matrix3::identity();
    let (e_lo, e_hi) = quad_range(&a_d, h);
    let dmax = g_d.x.abs() * h.x + g_d.y.abs() * h.y + g_d.z.abs() * h.z + e_hi.max(-e_lo);
    let d_min = d_c - dmax;
    if d_min.is_nan() || d_min < SLACK * l * l {
        return None;
    }
    let sq = d_c.sqrt();
    let rem_lo = e_lo / (2.0 * sq) - dmax * dmax / (2.0 * sq * (d_min.sqrt() + sq).powi(2));
    let rem_hi = e_hi / (2.0 * sq);
    let sigma = if root_low { -1.0 } else { 1.0 };
    let s_c = (alpha + sigma * sq) / ul;
    let grad = (uh + sigma * g_d / (2.0 * sq)) / ul;
    let (lo, hi) = if root_low {
        (-rem_hi / ul, -rem_lo / ul)
    } else {
        (rem_lo / ul, rem_hi / ul)
    };
    Some((s_c, grad, lo, hi))
}

/// `Σ_k h_k |M e_k|`: a bound of `|M·δ|` over the box.
fn col_spread(m: &Matrix3<f64>, h: &Vector3<f64>) -> f64 {
    (0..3).map(|k| h[k] * m.column(k).norm()).sum()
}

/// The direction field `n(δ) = n_c + G·δ` for struts with strut vectors
/// `wi`, `wj` and their Jacobians, `inside_i`/`inside_j` when the closest
/// point at the centre lies strictly inside that strut (see the module
/// notes); G = 0 when no such field is well conditioned over the box.
fn turn(
    n_c: &Vector3<f64>,
    (wi, jwi, inside_i): (Vector3<f64>, Matrix3<f64>, bool),
    (wj, jwj, inside_j): (Vector3<f64>, Matrix3<f64>, bool),
    h: &Vector3<f64>,
) -> (Matrix3<f64>, f64) {
    // M = Gᵀ with M·w = −J_wᵀ·n_c for the inside struts and M·n_c = 0.
    let a = -jwi.transpose() * n_c;
    let b = -jwj.transpose() * n_c;
    let m = match (inside_i, inside_j) {
        (false, false) => return (Matrix3::zeros(), 0.0),
        (true, false) => a * wi.transpose() / wi.norm_squared(),
        (false, true) => b * wj.transpose() / wj.norm_squared(),
        (true, true) => {
            let w = Matrix3::from_columns(&[wi, wj, *n_c]);
            match w.try_inverse() {
                Some(inv) => Matrix3::from_columns(&[a, b, Vector3::zeros()]) * inv,
                None => return (Matrix3::zeros(), 0.0),
            }
        }
    };
    let g = m.transpose();
    let spread = col_spread(&g, h);
    if spread.is_finite() && spread <= 0.5 {
        (g, spread)
    } else {
        (Matrix3::zeros(), 0.0)
    }
}

/// The cuts of `dist([i0, i1], [j0, j1]) ≥ d` over the box of half-widths
/// `h`, added to `cuts`; `false` when it fails at every point. `scale`
/// bounds the coordinates.
fn pair_cuts(
    (i0, i1): (&End, &End),
    (j0, j1): (&End, &End),
    d: f64,
    h: &Vector3<f64>,
    scale: f64,
    cuts: &mut Cuts,
) -> bool {
    let rho = h.norm();
    let (s, u, d2) = closest_params(&i0.x, &i1.x, &j0.x, &j1.x);
    // Outer: the points of the centre's closest parameters.
    let xs = (1.0 - s) * i0.x + s * i1.x;
    let yu = (1.0 - u) * j0.x + u * j1.x;
    let phi = yu - xs;
    let k = (1.0 - u) * j0.j + u * j1.j - (1.0 - s) * i0.j - s * i1.j;
    let err = (1.0 - s) * i0.r * i0.e.norm()
        + s * i1.r * i1.e.norm()
        + (1.0 - u) * j0.r * j0.e.norm()
        + u * j1.r * j1.e.norm();
    let d_o = d - err;
    if d_o > 0.0 {
        let big = phi.norm() + col_spread(&k, h);
        let so = big * (big + scale) + d * d;
        let m = SLACK * so;
        let q0 = phi.norm_squared() - d_o * d_o;
        let g = 2.0 * k.transpose() * phi;
        let (_, e_hi) = quad_range(&(k.transpose() * k), h);
        let spread = g.x.abs() * h.x + g.y.abs() * h.y + g.z.abs() * h.z;
        if q0 + spread + e_hi < -m {
            return false;
        }
        let (e_lo, _) = quad_range(&(k.transpose() * k), h);
        if q0 - spread + e_lo < m {
            cuts.outer.push((g, -m - (q0 + e_hi)));
        }
    }
    // Inner: the separating-axis bound along the turning direction.
    let dc = d2.sqrt();
    if dc.is_nan() || dc <= SLACK * scale || dc <= rho * 1e-6 {
        cuts.inner.push(None);
        return true;
    }
    let n_c = phi / dc;
    let inside_i = s > 0.0 && s < 1.0;
    let inside_j = u > 0.0 && u < 1.0;
    let (g_m, gmax) = turn(
        &n_c,
        (i1.x - i0.x, i1.j - i0.j, inside_i),
        (j1.x - j0.x, j1.j - j0.j, inside_j),
        h,
    );
    let r2 = gmax * gmax / (2.0 * (1.0 - gmax));
    let ng = g_m.transpose() * n_c;
    let mut xv = [(Vector3::zeros(), Matrix3::zeros()); 4];
    let mut yv = xv;
    let (mut nx, mut ny) = (0, 0);
    i0.vertices(&mut xv, &mut nx);
    i1.vertices(&mut xv, &mut nx);
    j0.vertices(&mut yv, &mut ny);
    j1.vertices(&mut yv, &mut ny);
    let m = SLACK * scale;
    for (x, jx) in &xv[..nx] {
        for (y, jy) in &yv[..ny] {
            let p = y - x;
            let kk = jy - jx;
            let q0 = n_c.dot(&p) - d * (1.0 + r2);
            let g = g_m.transpose() * p + kk.transpose() * n_c - d * ng;
            let (lo, hi) = quad_range(&(g_m.transpose() * kk), h);
            let spread = g.x.abs() * h.x + g.y.abs() * h.y + g.z.abs() * h.z;
            if q0 - spread + lo >= m {
                continue;
            }
            if q0 + spread + hi < -m {
                cuts.inner.push(None);
                return true;
            }
            cuts.inner.push(Some((g, m - (q0 + lo))));
        }
    }
    true
}

impl Evaluator {
    /// The cuts of the strut distances of `open` (constraint ids, see
    /// `box_proof`) over the box for rotation `rot`; `false` when one
    /// fails at every point.
    /// `guide_open` the strut–guideway pairs among them (bit `6i + j`).
    pub(super) fn distance_cuts(
        &self,
        b: &PoseBox,
        rot: &Rot,
        open: u64,
        guide_open: u64,
        cuts: &mut Cuts,
    ) -> bool {
        let h = &b.h;
        let dia = self.diameter;
        let platform = |i: usize| End::moving(b.c + rot.ra[i]);
        let mut ends: [Option<(End, End)>; 6] = [None; 6];
        match &self.model {
            PreparedModel::Stewart { base, .. } => {
                for (i, e) in ends.iter_mut().enumerate() {
                    *e = Some((End::fixed(base[i]), platform(i)));
                }
            }
            PreparedModel::Guideway {
                bp,
                u,
                l,
                root_low,
                unit,
                ..
            } => {
                for (i, e) in ends.iter_mut().enumerate() {
                    let (ul, uh) = unit[i];
                    let pc = b.c + rot.ra[i] - bp[i];
                    *e = slider(&pc, ul, &uh, *l, *root_low, h).map(|(s_c, grad, lo, hi)| {
                        let mid = 0.5 * (lo + hi);
                        let end = End {
                            x: bp[i] + (s_c + mid) * u[i],
                            j: u[i] * grad.transpose(),
                            e: u[i],
                            r: 0.5 * (hi - lo),
                        };
                        (end, platform(i))
                    });
                }
            }
        }
        let scale_of =
            |e: &[&End]| dia + 1.0 + b.c.norm() + e.iter().map(|e| e.x.norm()).fold(0.0, f64::max);
        for (p, &(i, j)) in PAIRS.iter().enumerate() {
            if open & (1 << (36 + p)) == 0 {
                continue;
            }
            let (Some(ei), Some(ej), None) = (&ends[i], &ends[j], self.shared[p]) else {
                cuts.inner.push(None);
                continue;
            };
            let scale = scale_of(&[&ei.0, &ei.1, &ej.0, &ej.1]);
            if !pair_cuts((&ei.0, &ei.1), (&ej.0, &ej.1), dia, h, scale, cuts) {
                return false;
            }
        }
        if let PreparedModel::Guideway { bp, u, .. } = &self.model {
            for i in 0..6 {
                if open & (1 << (51 + i)) == 0 {
                    continue;
                }
                let Some(ei) = &ends[i] else {
                    cuts.inner.push(None);
                    continue;
                };
                for j in (0..6).filter(|&j| j != i && guide_open & (1 << (6 * i + j)) != 0) {
                    let (g0, g1) = (End::fixed(bp[j]), End::fixed(bp[j] + u[j]));
                    let scale = scale_of(&[&ei.0, &ei.1, &g0, &g1]);
                    if !pair_cuts((&ei.0, &ei.1), (&g0, &g1), 0.5 * dia, h, scale, cuts) {
                        return false;
                    }
                }
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::super::box_cuts::Half;
    use super::super::box_proof::{GUIDE_PAIR_IDS, PAIR_IDS};
    use super::*;
    use crate::constraints::distance::segment_distance_sq;
    use crate::geometry::{Design, GuidewayDesign, RootRule, StewartDesign};
    use crate::rng::SplitMix64;
    use crate::workspace::WorkspaceSettings;

    /// Designs where strut distances bind, with their diameters: Table 1
    /// at 12.5 (V(20°) 30827 → 25843), Table 2 at 2, Table 2 with the high
    /// root, and the β = 105° layout (struts that cross at home) at 1.
    fn cases() -> Vec<(Design, f64)> {
        let mut high = GuidewayDesign::table2();
        std::mem::swap(&mut high.bp, &mut high.bk);
        high.root = RootRule::HighS;
        let beta105 = crate::study::DesignSpec::preset("table2-beta105")
            .unwrap()
            .build(None)
            .unwrap();
        vec![
            (Design::Stewart(StewartDesign::table1()), 12.5),
            (Design::Guideway(GuidewayDesign::table2()), 2.0),
            (Design::Guideway(high), 2.0),
            (beta105, 1.0),
        ]
    }

    /// Whether every strut distance at `t` is at least the diameter (model
    /// 2: every strut at least half of it from every other guideway), by
    /// the closed form, as the grid checks it; `None` where a guideway has
    /// no root.
    fn clear(ev: &Evaluator, t: &Vector3<f64>, rot: &Rot) -> Option<bool> {
        let s = ev.struts(t, rot)?;
        let d = ev.diameter;
        for (p, &(i, j)) in PAIRS.iter().enumerate() {
            if ev.shared[p].is_none()
                && segment_distance_sq(&s[i].0, &s[i].1, &s[j].0, &s[j].1) < d * d
            {
                return Some(false);
            }
        }
        if let PreparedModel::Guideway { bp, u, .. } = &ev.model {
            for i in 0..6 {
                for j in (0..6).filter(|&j| j != i) {
                    let g1 = bp[j] + u[j];
                    if segment_distance_sq(&s[i].0, &s[i].1, &bp[j], &g1) < 0.25 * d * d {
                        return Some(false);
                    }
                }
            }
        }
        Some(true)
    }

    /// Point by point over boxes that straddle a collision boundary: where
    /// every inner half-space holds, every distance is clear; where every
    /// distance is clear, every outer half-space holds; a box said to fail
    /// has no clear point. And the brackets are second order: on the
    /// smallest boxes almost every clear point is proven.
    #[test]
    fn distance_cuts_bracket_the_closed_form() {
        let mut rng = SplitMix64::new(29);
        for (n, (design, dia)) in cases().into_iter().enumerate() {
            let s = WorkspaceSettings {
                grid_step: 2.0,
                theta_max_deg: 10.0,
                strut_diameter: dia,
                ..Default::default()
            };
            let ev = Evaluator::new(&design, &s).unwrap();
            let g = ev.grid();
            let (mut straddling, mut proven) = (0, 0);
            // (clear points, proven ones) in the smallest straddling boxes
            let (mut small_clear, mut small_proven) = (0u64, 0u64);
            let mut tries = 0;
            while straddling < 150 && tries < 200_000 {
                tries += 1;
                let mut at = |(a, b): (i64, i64)| rng.range(a as f64, b as f64) * g.step;
                let c = Vector3::new(at(g.ix), at(g.iy), at(g.iz));
                let rot = &ev.rots
                    [(rng.range(0.0, ev.rots.len() as f64) as usize).min(ev.rots.len() - 1)];
                let Some(clear_c) = clear(&ev, &c, rot) else {
                    continue;
                };
                let w = if straddling % 2 == 0 { 0.25 } else { 2.0 };
                let h = Vector3::new(rng.range(0.05, w), rng.range(0.05, w), rng.range(0.05, w));
                let b = PoseBox { c, h };
                // 9³ lattice over the box, its faces included
                let k = 9usize;
                let f = |m: usize| 2.0 * m as f64 / (k - 1) as f64 - 1.0;
                let pts: Vec<(Vector3<f64>, Option<bool>)> = (0..k * k * k)
                    .map(|m| {
                        let d = Vector3::new(f(m % k), f(m / k % k), f(m / (k * k)));
                        let t = c + h.component_mul(&d);
                        (t, clear(&ev, &t, rot))
                    })
                    .collect();
                let any = |v: bool| pts.iter().any(|p| p.1 == Some(v));
                if !(any(true) && any(false) || clear_c && tries % 50 == 0) {
                    continue;
                }
                let mut cuts = Cuts {
                    inner: Vec::new(),
                    outer: Vec::new(),
                };
                let ok =
                    ev.distance_cuts(&b, rot, PAIR_IDS | GUIDE_PAIR_IDS, (1 << 36) - 1, &mut cuts);
                let holds = |(gv, t0): &Half, t: &Vector3<f64>| gv.dot(&(t - c)) >= *t0;
                let small = h.max() <= 0.25 && any(true) && any(false);
                for (t, cl) in &pts {
                    let Some(cl) = *cl else { continue };
                    if !ok {
                        assert!(!cl, "case {n}: clear at {t} in a box said to fail");
                        continue;
                    }
                    let inside = cuts
                        .inner
                        .iter()
                        .all(|i| i.as_ref().is_some_and(|hs| holds(hs, t)));
                    if inside {
                        proven += 1;
                        assert!(cl, "case {n}: a collision at {t}, inside every inner cut");
                    }
                    if cl {
                        assert!(
                            cuts.outer.iter().all(|o| holds(o, t)),
                            "case {n}: clear at {t}, outside an outer cut"
                        );
                    }
                    if small && cl {
                        small_clear += 1;
                        small_proven += inside as u64;
                    }
                }
                straddling += (any(true) && any(false)) as u32;
            }
            let share = small_proven as f64 / small_clear.max(1) as f64;
            eprintln!("case {n}: {straddling} straddling boxes in {tries} tries, {proven} proven points, small boxes: {small_proven} of {small_clear} clear points proven ({share:.3})");
            assert!(
                straddling >= 150 && proven > 10_000,
                "case {n}: {straddling} boxes, {proven} points"
            );
            assert!(share > 0.8, "case {n}: {share}");
        }
    }
}
