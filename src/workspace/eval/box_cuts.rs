//! Proven bounds of the workspace volume *inside* a box that straddles the
//! boundary: affine brackets of every constraint over the box, and the
//! volumes of the box cut by them.
//!
//! Every constraint of [`Evaluator::check`] (strut distances aside) is a
//! condition `Q ≥ 0` on a quadratic polynomial Q of the tool position, or
//! an "and"/"or" of two such conditions. Over a box `c ± h`, with
//! `δ = t − c`, a quadratic is `Q(c + δ) = Q(c) + ∇Q(c)·δ + δᵀAδ`, and the
//! term `δᵀAδ` lies in `[e_lo, e_hi]` (each diagonal term in
//! `[min(0, A_kk h_k²), max(0, A_kk h_k²)]`, each off-diagonal pair in
//! `±2|A_jk| h_j h_k`). So the affine lower bound `Q(c) + ∇Q·δ + e_lo ≥ 0`
//! holds only where Q ≥ 0 does (its half-space is **proven inside** for
//! this condition), and Q ≥ 0 only where the upper bound
//! `Q(c) + ∇Q·δ + e_hi ≥ 0` holds (the condition's **outer** half-space).
//! The gap between them is `(e_hi − e_lo)/|∇Q| ≈ ρ²/|∇Q|`: second order in
//! the box size, where a whole-box verdict is first order. That is what
//! lets boxes of a few grid steps bound the volume within 1 %.
//!
//! The forms (strut vector `w`, joint axis `n`, `c = cos ψ`):
//!
//! * **Strut length** (model 1): `|w|² − l_min² ≥ 0`, `l_max² − |w|² ≥ 0`.
//! * **Joint cone** `w·n ≥ |w|·c`: for c ≥ 0, `w·n ≥ 0` and
//!   `(w·n)² − c²|w|² ≥ 0`; for c < 0, `w·n ≥ 0` or `c²|w|² − (w·n)² ≥ 0`
//!   (the grid's own squared forms).
//! * **Guideway** (model 2), with `p` the platform joint from the
//!   guideway's start, `α = p·û`, `D = l² − |p|² + α²` (the root exists
//!   iff D ≥ 0, and `s·|u| = α ∓ √D`): under D ≥ 0, the lower root is ≥ 0
//!   iff `α ≥ 0` and `|p|² − l² ≥ 0`, and ≤ 1 iff `|u| − α ≥ 0` or
//!   `l² − |p − u|² ≥ 0`; the upper root is ≥ 0 iff `α ≥ 0` or
//!   `l² − |p|² ≥ 0`, and ≤ 1 iff `|u| − α ≥ 0` and `|p − u|² − l² ≥ 0`.
//! * **Guideway joint cones**: `w = p_⊥ ± √D·û` and `|w| = l`, so the cone
//!   is `p·n_⊥ + k√D ≥ l·c` (`k = ±û·n`). With `f = l·c − p·n_⊥` (affine):
//!   for k > 0, `−f ≥ 0` or `k²D − f² ≥ 0`; for k < 0, `−f ≥ 0` and
//!   `f² − k²D ≥ 0`; for k = 0, `−f ≥ 0`.
//! * **Base plane**: affine.
//! * **Strut distances** are not polynomial: where the whole-box bound
//!   leaves one undecided, its half-spaces come from `box_distance` (a
//!   separating direction turned with the struts; a pair of struts on one
//!   joint, or a model-2 slider whose root may vanish in the box, gets no
//!   inner part and no outer cut).
//!
//! An "and" cuts by both half-spaces. An "or" whose two parts are both
//! undecided cuts the inner part by one of them (a subset of the union)
//! and leaves the outer part uncut (a superset). Directions with several
//! rotations (a spin search) cut the inner part by their first rotation
//! unless one is proven inside, and leave the outer part uncut. Each of
//! these only loosens a bound.
//!
//! **Rounding.** Each half-space keeps the margin `SLACK·S` on its safe
//! side, S a bound of the magnitudes in Q's evaluation (as in the whole-box
//! proofs), which covers the rounding of `Q(c)`, `∇Q` and `e`; the cut
//! volumes are within about 1e-13 of the box volume (see `clipped_box`)
//! and are padded by `VOLUME_SLACK` × the box volume.

use nalgebra::{Matrix3, Vector3};

use super::box_proof::{Proof, GUIDE_PAIR_IDS, PAIR_IDS, SLACK};
use super::{Evaluator, PoseBox, PreparedModel, Rot};
use crate::workspace::clipped_box::ClippedBox;

/// Levels per box whose cut volumes are kept (later undecided levels of
/// the box count wholly undecided until it is split).
pub(crate) const PART_LEVELS: usize = 8;

/// Relative padding of every cut volume (see the module notes).
const VOLUME_SLACK: f64 = 1e-9;

/// Proven bounds of the workspace volume inside a box, for its undecided
/// levels `first..first + PART_LEVELS` (index `level − first`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PartVolumes {
    /// The level of index 0.
    pub first: i8,
    /// Lower bounds.
    pub inner: [f64; PART_LEVELS],
    /// Upper bounds.
    pub outer: [f64; PART_LEVELS],
    /// The highest level at which no direction cut the box: proven inside
    /// over the whole box (`first − 1`: none).
    pub inside_to: i8,
    /// The lowest level with a direction that fails on the whole box
    /// (`first + PART_LEVELS` or more: none found).
    pub outside_from: i8,
}

impl PartVolumes {
    /// Nothing known for a box of volume `v` from level `first`.
    pub(crate) fn unknown(first: i8, v: f64) -> Self {
        Self {
            first,
            inner: [0.0; PART_LEVELS],
            outer: [v; PART_LEVELS],
            inside_to: first - 1,
            outside_from: i8::MAX,
        }
    }

    /// The bounds at `level` (an undecided level of a box of volume `v`).
    pub(crate) fn at(&self, level: usize, v: f64) -> (f64, f64) {
        let k = level as i64 - i64::from(self.first);
        if (0..PART_LEVELS as i64).contains(&k) {
            (self.inner[k as usize], self.outer[k as usize])
        } else {
            (0.0, v)
        }
    }
}

/// A half-space `g·δ ≥ t` in box-centred coordinates.
pub(super) type Half = (Vector3<f64>, f64);

/// One condition `Q ≥ 0` over the box.
#[derive(Debug, Clone, Copy)]
enum Lit {
    /// Holds at every point.
    True,
    /// Fails at every point.
    False,
    /// Proven where `inner` holds; possible only where `outer` does.
    Cut {
        inner: Half,
        outer: Half,
        depth: f64,
    },
}

/// The affine bracket of `Q(c + δ) = q0 + g·δ + δᵀAδ` over the box of
/// half-widths `h`, as a [`Lit`]; `s` bounds the magnitudes in Q.
fn quad(q0: f64, g: Vector3<f64>, a: &Matrix3<f64>, h: &Vector3<f64>, s: f64) -> Lit {
    let (lo, hi) = quad_range(a, h);
    bracket(q0, g, lo, hi, h, s)
}

/// The range `[e_lo, e_hi]` of `δᵀAδ` over the box `|δ_k| ≤ h_k` (see the
/// module notes).
pub(super) fn quad_range(a: &Matrix3<f64>, h: &Vector3<f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0, 0.0);
    for j in 0..3 {
        let d = a[(j, j)] * h[j] * h[j];
        lo += d.min(0.0);
        hi += d.max(0.0);
        for k in j + 1..3 {
            let o = (a[(j, k)] + a[(k, j)]).abs() * h[j] * h[k];
            lo -= o;
            hi += o;
        }
    }
    (lo, hi)
}

/// An affine condition `q0 + g·δ ≥ 0` (exact bracket).
fn lin(q0: f64, g: Vector3<f64>, h: &Vector3<f64>, s: f64) -> Lit {
    bracket(q0, g, 0.0, 0.0, h, s)
}

fn bracket(q0: f64, g: Vector3<f64>, lo: f64, hi: f64, h: &Vector3<f64>, s: f64) -> Lit {
    let m = SLACK * s;
    let spread = g.x.abs() * h.x + g.y.abs() * h.y + g.z.abs() * h.z;
    if q0 - spread + lo >= m {
        Lit::True
    } else if q0 + spread + hi < -m {
        Lit::False
    } else {
        // How deep the centre is in the inner half-space, in lengths.
        let depth = (q0 + lo - m) / g.norm().max(f64::MIN_POSITIVE);
        Lit::Cut {
            inner: (g, m - (q0 + lo)),
            outer: (g, -m - (q0 + hi)),
            depth,
        }
    }
}

/// What a condition (or a direction) does to the box.
#[derive(Debug, Clone, Copy)]
enum Cut {
    True,
    False,
    /// The inner part (`None`: nothing proven) and the outer cut (`None`:
    /// none).
    Part(Option<Half>, Option<Half>),
}

fn one(l: Lit) -> Cut {
    match l {
        Lit::True => Cut::True,
        Lit::False => Cut::False,
        Lit::Cut { inner, outer, .. } => Cut::Part(Some(inner), Some(outer)),
    }
}

fn or(a: Lit, b: Lit) -> Cut {
    match (a, b) {
        (Lit::True, _) | (_, Lit::True) => Cut::True,
        (Lit::False, x) | (x, Lit::False) => one(x),
        (
            Lit::Cut {
                inner: ia,
                depth: da,
                ..
            },
            Lit::Cut {
                inner: ib,
                depth: db,
                ..
            },
        ) => Cut::Part(Some(if da >= db { ia } else { ib }), None),
    }
}

/// The cuts of the box by one rotation's conditions, `false` when one
/// fails everywhere. Inner half-spaces go to `inner` (`None` pushed when a
/// condition has no inner part), outer ones to `outer`.
pub(super) struct Cuts {
    pub(super) inner: Vec<Option<Half>>,
    pub(super) outer: Vec<Half>,
}

impl Cuts {
    /// Adds a condition; `false` when it fails on the whole box.
    fn add(&mut self, c: Cut) -> bool {
        match c {
            Cut::True => true,
            Cut::False => false,
            Cut::Part(i, o) => {
                self.inner.push(i);
                if let Some(o) = o {
                    self.outer.push(o);
                }
                true
            }
        }
    }
}

impl Evaluator {
    /// The conditions of rotation `rot` over the box as half-space cuts;
    /// `false` when one fails at every point of the box.
    fn box_cuts(&self, b: &PoseBox, rot: &Rot, cuts: &mut Cuts) -> bool {
        let h = &b.h;
        let rho = h.norm();
        let c = self.cos_psi;
        let cones = c > -1.0;
        let eye = Matrix3::identity();
        let platform_axis = |i: usize| Vector3::new(rot.qx[i], rot.qy[i], rot.qz[i]);
        match &self.model {
            PreparedModel::Stewart {
                base,
                lmin2,
                lmax2,
                lmax,
                z0,
            } => {
                let floor = z0 + 0.5 * self.diameter;
                for i in 0..6 {
                    let a_z = b.c.z + rot.ra[i].z;
                    let zs = lmax + a_z.abs() + floor.abs();
                    if !cuts.add(one(lin(a_z - floor, Vector3::z(), h, zs))) {
                        return false;
                    }
                    let wc = b.c + rot.ra[i] - base[i];
                    let w2 = wc.norm_squared();
                    let s = (wc.norm() + rho).powi(2) + lmax2;
                    if !cuts.add(one(quad(w2 - lmin2, 2.0 * wc, &eye, h, s)))
                        || !cuts.add(one(quad(lmax2 - w2, -2.0 * wc, &(-eye), h, s)))
                    {
                        return false;
                    }
                    if !cones {
                        continue;
                    }
                    for n in [self.axb[i], platform_axis(i)] {
                        let d = wc.dot(&n);
                        let sign = lin(d, n, h, wc.norm() + rho);
                        // (w·n)² − c²|w|²: gradient 2(w·n)n − 2c²w, A = nnᵀ − c²I.
                        let q0 = d * d - c * c * w2;
                        let g = 2.0 * d * n - 2.0 * c * c * wc;
                        let a = n * n.transpose() - c * c * eye;
                        let cut = if c >= 0.0 {
                            let sq = quad(q0, g, &a, h, s);
                            if !cuts.add(one(sign)) {
                                return false;
                            }
                            one(sq)
                        } else {
                            or(sign, quad(-q0, -g, &(-a), h, s))
                        };
                        if !cuts.add(cut) {
                            return false;
                        }
                    }
                }
            }
            PreparedModel::Guideway {
                bp,
                u,
                l,
                root_low,
                z0,
                unit,
                base_perp,
                ..
            } => {
                let half = 0.5 * self.diameter;
                let l2 = l * l;
                for i in 0..6 {
                    let a_c = b.c + rot.ra[i];
                    let zs = l + a_c.z.abs() + z0.abs() + half;
                    if !cuts.add(one(lin(a_c.z - (z0 + half), Vector3::z(), h, zs))) {
                        return false;
                    }
                    let (ul, uh) = unit[i];
                    let pc = a_c - bp[i];
                    let s = (pc.norm() + rho + ul).powi(2) + l2;
                    let alpha = pc.dot(&uh);
                    let p2 = pc.norm_squared();
                    let uu = uh * uh.transpose();
                    // D = l² − |p|² + α²: gradient −2p + 2αû, A = ûûᵀ − I.
                    let d0 = l2 - p2 + alpha * alpha;
                    let dg = -2.0 * pc + 2.0 * alpha * uh;
                    let da = uu - eye;
                    if !cuts.add(one(quad(d0, dg, &da, h, s))) {
                        return false;
                    }
                    let ls = pc.norm() + rho + ul;
                    let a_ge0 = lin(alpha, uh, h, ls);
                    let a_le1 = lin(ul - alpha, -uh, h, ls);
                    // |p|² − l² and |p − u|² − l² (A = I).
                    let pm = pc - u[i];
                    let near = quad(p2 - l2, 2.0 * pc, &eye, h, s);
                    let far = quad(pm.norm_squared() - l2, 2.0 * pm, &eye, h, s);
                    let near_in = quad(l2 - p2, -2.0 * pc, &(-eye), h, s);
                    let far_in = quad(l2 - pm.norm_squared(), -2.0 * pm, &(-eye), h, s);
                    let (ge0, le1) = if *root_low {
                        ([one(a_ge0), one(near)], [or(a_le1, far_in), Cut::True])
                    } else {
                        ([or(a_ge0, near_in), Cut::True], [one(a_le1), one(far)])
                    };
                    for cut in ge0.into_iter().chain(le1) {
                        if !cuts.add(cut) {
                            return false;
                        }
                    }
                    if !cones {
                        continue;
                    }
                    let sigma = if *root_low { 1.0 } else { -1.0 };
                    let n = platform_axis(i);
                    let un = uh.dot(&n);
                    for (un, np) in [base_perp[i], (un, n - un * uh)] {
                        let k = sigma * un;
                        // −f = p·n_⊥ − l·c ≥ 0.
                        let mf = pc.dot(&np) - l * c;
                        let minus_f = lin(mf, np, h, ls + l);
                        // k²D − f², with f = −mf and ∇f = −n_⊥: ∇(f²) = 2f∇f
                        // = 2·mf·n_⊥, and f²'s quadratic part is (n_⊥·δ)².
                        let q0 = k * k * d0 - mf * mf;
                        let g = k * k * dg - 2.0 * mf * np;
                        let a = k * k * da - np * np.transpose();
                        let sk = k * k * s + (ls + l).powi(2);
                        let cut = if k > 0.0 {
                            or(minus_f, quad(q0, g, &a, h, sk))
                        } else if k < 0.0 {
                            if !cuts.add(one(minus_f)) {
                                return false;
                            }
                            one(quad(-q0, -g, &(-a), h, sk))
                        } else {
                            one(minus_f)
                        };
                        if !cuts.add(cut) {
                            return false;
                        }
                    }
                }
            }
        }
        if self.diameter > 0.0 {
            let a = self.prove(b, rot, PAIR_IDS | GUIDE_PAIR_IDS, false);
            match a.proof {
                Proof::Inside => {}
                Proof::Outside => return false,
                Proof::Undecided => {
                    if !self.distance_cuts(b, rot, a.open, a.guide_open, cuts) {
                        return false;
                    }
                }
            }
        }
        true
    }

    /// Proven bounds of the workspace volume inside the box for its
    /// undecided levels `first..end` (the rings up to `first − 1` are
    /// proven inside over the whole box, ring `end` and later outside):
    /// per level, the box cut by the inner half-spaces of every direction
    /// of the rings up to it, and by the outer ones.
    pub(crate) fn part_volumes(&self, b: &PoseBox, first: usize, end: usize) -> PartVolumes {
        self.part_volumes_with(b, first, end, |_, _, _| {})
    }

    /// [`Evaluator::part_volumes`], calling `on_level(level, inner, outer)`
    /// with the cut boxes (centred at the box centre) of each level.
    pub(crate) fn part_volumes_with(
        &self,
        b: &PoseBox,
        first: usize,
        end: usize,
        mut on_level: impl FnMut(usize, &ClippedBox, &ClippedBox),
    ) -> PartVolumes {
        let vol = 8.0 * b.h.x * b.h.y * b.h.z;
        let mut part = PartVolumes::unknown(first as i8, vol);
        let last = end.min(first + PART_LEVELS).min(self.ring_ends.len());
        if first >= last {
            return part;
        }
        let mut inner = ClippedBox::new(&b.h);
        let mut outer = ClippedBox::new(&b.h);
        let mut cuts = Cuts {
            inner: Vec::with_capacity(64),
            outer: Vec::with_capacity(64),
        };
        let d0 = if first == 0 {
            0
        } else {
            self.ring_ends[first - 1]
        };
        let mut d = d0;
        // No inner cut so far: every direction holds on the whole box.
        let mut uncut = true;
        for ring in first..last {
            while d < self.ring_ends[ring] {
                let (r0, r1) = self.dir_rots[d];
                d += 1;
                cuts.inner.clear();
                cuts.outer.clear();
                if r1 - r0 == 1 {
                    if !self.box_cuts(b, &self.rots[r0], &mut cuts) {
                        // This direction fails on the whole box: nothing
                        // from this ring on.
                        let none = ClippedBox::empty();
                        for k in ring - first..last - first {
                            part.inner[k] = 0.0;
                            part.outer[k] = 0.0;
                            on_level(first + k, &none, &none);
                        }
                        part.outside_from = ring as i8;
                        return part;
                    }
                    for o in &cuts.outer {
                        if !outer.is_empty() {
                            // An ill-conditioned cut is skipped: a superset.
                            let _ = outer.clip(&o.0, o.1);
                        }
                    }
                } else {
                    use super::box_proof::ALL_CONSTRAINTS;
                    if self.rots[r0..r1]
                        .iter()
                        .any(|rot| self.prove(b, rot, ALL_CONSTRAINTS, true).proof == Proof::Inside)
                    {
                        continue;
                    }
                    if !self.box_cuts(b, &self.rots[r0], &mut cuts) {
                        inner = ClippedBox::empty();
                        uncut = false;
                        continue;
                    }
                }
                uncut &= cuts.inner.is_empty();
                for i in &cuts.inner {
                    if inner.is_empty() {
                        break;
                    }
                    match i {
                        // Shifted past the clipping tolerance: a subset.
                        Some((g, t)) => {
                            if !inner.clip(g, t + 2.0 * inner.clip_tolerance(g)) {
                                // Ill-conditioned: nothing proven (a subset).
                                inner = ClippedBox::empty();
                            }
                        }
                        None => inner = ClippedBox::empty(),
                    }
                }
            }
            let k = ring - first;
            if uncut {
                part.inside_to = ring as i8;
            }
            let pad = VOLUME_SLACK * vol;
            part.inner[k] = (inner.volume() - pad).clamp(0.0, vol);
            part.outer[k] = (outer.volume() + pad).clamp(0.0, vol);
            on_level(ring, &inner, &outer);
        }
        part
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{
        Design, GuidewayDesign, GuidewayParams, JointAxis, RootRule, StewartDesign,
    };
    use crate::rng::SplitMix64;
    use crate::workspace::WorkspaceSettings;

    /// Designs covering both models, both root rules, a joint limit over
    /// 90°, a strut diameter and a spin search, with their settings.
    fn cases() -> Vec<(Design, WorkspaceSettings)> {
        let s = |dia: f64, spin: bool| WorkspaceSettings {
            grid_step: 3.0,
            theta_max_deg: 10.0,
            strut_diameter: dia,
            spin_search_deg: if spin { vec![20.0] } else { Vec::new() },
            ..Default::default()
        };
        let mut wide = StewartDesign::table1();
        wide.psi_rad = Some(100f64.to_radians());
        let mut high = GuidewayDesign::table2();
        std::mem::swap(&mut high.bp, &mut high.bk);
        high.root = RootRule::HighS;
        let mut wide2 = GuidewayDesign::table2();
        wide2.psi_rad = Some(120f64.to_radians());
        // Base joint axes leaning against their guideways, so that both
        // signs of k = ±û·n occur.
        let t2 = GuidewayDesign::table2();
        let lean: [Vector3<f64>; 6] = std::array::from_fn(|i| {
            let u = (t2.bk[i] - t2.bp[i]).normalize();
            let n = Vector3::z() - if i % 2 == 0 { 1.5 } else { -0.5 } * u;
            n.normalize()
        });
        let axes = JointAxis::Explicit {
            base: lean,
            platform: [Vector3::new(0.2, 0.0, -1.0).normalize(); 6],
        };
        let p = GuidewayParams {
            psi_deg: 150.0,
            ..GuidewayParams::table2()
        };
        let leaning = GuidewayDesign::from_params(&p, RootRule::LowS, axes).unwrap();
        vec![
            (Design::Stewart(StewartDesign::table1()), s(0.0, false)),
            (Design::Stewart(wide), s(0.0, false)),
            (Design::Stewart(StewartDesign::table1()), s(2.0, true)),
            (Design::Guideway(GuidewayDesign::table2()), s(0.0, false)),
            (Design::Guideway(high), s(0.0, false)),
            (Design::Guideway(wide2), s(2.0, false)),
            (Design::Guideway(leaning), s(0.0, false)),
        ]
    }

    /// Points of a 7³ lattice over the box (its faces included).
    fn lattice(b: &PoseBox) -> impl Iterator<Item = Vector3<f64>> + '_ {
        let n = 7usize;
        let f = move |k: usize| 2.0 * k as f64 / (n - 1) as f64 - 1.0;
        (0..n * n * n).map(move |m| {
            let d = Vector3::new(f(m % n), f(m / n % n), f(m / (n * n)));
            b.c + b.h.component_mul(&d)
        })
    }

    /// A random box of half-widths 0.1–2 around a random position of the
    /// grid box, in the workspace (at the vertical) when one is found in
    /// 200 tries, so that many boxes straddle its boundary.
    fn random_box(ev: &Evaluator, rng: &mut SplitMix64) -> PoseBox {
        let g = ev.grid();
        let mut at = |(a, b): (i64, i64)| rng.range(a as f64, b as f64) * g.step;
        let mut c = Vector3::new(at(g.ix), at(g.iy), at(g.iz));
        for _ in 0..200 {
            if ev.point(&c).0 >= 0 {
                break;
            }
            c = Vector3::new(at(g.ix), at(g.iy), at(g.iz));
        }
        let h = Vector3::new(
            rng.range(0.1, 2.0),
            rng.range(0.1, 2.0),
            rng.range(0.1, 2.0),
        );
        PoseBox { c, h }
    }

    /// Point by point, for each rotation: where every inner half-space
    /// holds, the grid's own check passes; where the check passes, every
    /// outer half-space holds; a rotation said to fail on the whole box
    /// fails at every point. Many boxes must straddle the boundary.
    #[test]
    fn cuts_bracket_the_pointwise_check() {
        let mut rng = SplitMix64::new(11);
        for (n, (design, s)) in cases().into_iter().enumerate() {
            let ev = Evaluator::new(&design, &s).unwrap();
            let (mut cut_boxes, mut proven_points) = (0, 0);
            for _ in 0..300 {
                let b = random_box(&ev, &mut rng);
                for rot in &ev.rots {
                    let mut cuts = Cuts {
                        inner: Vec::new(),
                        outer: Vec::new(),
                    };
                    let ok = ev.box_cuts(&b, rot, &mut cuts);
                    let mut pass_any = false;
                    let mut fail_any = false;
                    for t in lattice(&b) {
                        let d = t - b.c;
                        let nt: [f64; 15] = std::array::from_fn(|p| ev.axes_sep[p].dot(&t));
                        let pass = ev.check(&t, &nt, rot) == crate::constraints::Failure::None;
                        pass_any |= pass;
                        fail_any |= !pass;
                        if !ok {
                            assert!(!pass, "case {n}: passes at {t} in a box said to fail");
                            continue;
                        }
                        let holds = |(g, t0): &Half| g.dot(&d) >= *t0;
                        if cuts.inner.iter().all(|i| i.as_ref().is_some_and(holds)) {
                            proven_points += 1;
                            assert!(pass, "case {n}: fails at {t}, inside every inner cut");
                        }
                        if pass {
                            assert!(
                                cuts.outer.iter().all(holds),
                                "case {n}: passes at {t}, outside an outer cut"
                            );
                        }
                    }
                    if pass_any && fail_any {
                        cut_boxes += 1;
                    }
                }
            }
            assert!(
                cut_boxes > 50 && proven_points > 1000,
                "case {n}: {cut_boxes} boxes on the boundary, {proven_points} proven points"
            );
        }
    }

    /// The cut volumes bracket the share of lattice points at each level
    /// (within the lattice's own error), and are nested across levels.
    #[test]
    fn part_volumes_bracket_the_point_levels() {
        let mut rng = SplitMix64::new(5);
        for (n, (design, s)) in cases().into_iter().enumerate() {
            let ev = Evaluator::new(&design, &s).unwrap();
            let levels = ev.ring_ends.len();
            let mut tested = 0;
            for _ in 0..400 {
                let b = random_box(&ev, &mut rng);
                let vol = 8.0 * b.h.x * b.h.y * b.h.z;
                let pts: Vec<i8> = lattice(&b).map(|t| ev.point(&t).0).collect();
                let part = ev.part_volumes(&b, 0, levels);
                for k in 0..levels {
                    let share =
                        pts.iter().filter(|&&l| l >= k as i8).count() as f64 / pts.len() as f64;
                    let (i, o) = part.at(k, vol);
                    if k > 0 {
                        let (pi, po) = part.at(k - 1, vol);
                        assert!(i <= pi && o <= po, "case {n}: levels not nested");
                    }
                    // A 7³ lattice with its faces misjudges a cut box by at
                    // most about a third of its volume.
                    assert!(
                        i / vol <= share + 0.35 && share <= o / vol + 0.35,
                        "case {n}, level {k}: share {share} outside [{}, {}]",
                        i / vol,
                        o / vol
                    );
                    if share > 0.0 && share < 1.0 {
                        tested += 1;
                    }
                    // Exactly 0 only when a direction fails on the whole box.
                    if o <= 0.0 {
                        assert_eq!(share, 0.0, "case {n}, level {k}");
                    }
                }
            }
            assert!(tested > 30, "case {n}: {tested} boundary boxes");
        }
    }
}
