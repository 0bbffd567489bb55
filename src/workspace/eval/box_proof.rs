//! Proofs over a whole box of tool positions for one platform rotation:
//! every constraint of [`Evaluator::check`] bounded from below and above
//! over the box, so that the box is proven inside (every point passes),
//! proven outside (one constraint fails at every point) or undecided.
//!
//! The bounds, for a box with centre `c`, half-widths `h` and radius
//! `ρ = |h|`, the rotation R fixed:
//!
//! * **Strut length** (model 1): `w = t + R·a_i − b_i` ranges over a box,
//!   and `|w|²` between the squared distances from the origin to the
//!   nearest and the farthest point of that box (exact).
//! * **Joint cones**: the constraint is `g = w·n − |w|·cos ψ ≥ 0` (the grid
//!   checks its squared form). `w·n` is linear in t, so its range over the
//!   box is exact (`c_w·n ± Σ h_k |n_k|`); `|w|` is bounded as above (model
//!   2: `|w| = l`), so `g ≥ min(w·n) − cos ψ·(|w| at its worst)` and
//!   `g ≤ max(w·n) − cos ψ·(|w| at its best)`.
//! * **Guideway** (model 2): with `p = t + R·a_i − B_p`, the along-line
//!   coordinate `α = p·û` (linear, exact range) and the distance `d` of the
//!   joint from the guideway line (1-Lipschitz in t: `d_c ± ρ`), the roots
//!   are `s = (α ∓ √(l² − d²))/|u|`, each term monotone in one variable, so
//!   the range of the chosen root is a sum of exact term ranges. The strut
//!   vector is `w = p_⊥ ± √(l² − d²)·û` (`p_⊥ = p − α û`, linear), which
//!   gives the joint-cone bounds the same way.
//! * **Strut distances**: each strut end moves by at most δ over the box
//!   (platform end: ρ; slider: `|u|·` the spread of s; fixed base joint: 0),
//!   so every point of a strut moves by at most its δ and the distance of two
//!   struts (or a strut and a fixed guideway) at the box centre changes by at
//!   most `δ_i + δ_j` (the distance between sets is 1-Lipschitz in the
//!   largest point displacement). First, as in the grid's check, the
//!   projections on the pair's separating axis (unit, from the home pose):
//!   each strut's interval at the centre widened by its δ; when the two
//!   are at least the diameter apart, so are the struts everywhere.
//!   Model 1 (two struts from fixed base joints to the moving platform,
//!   no shared joint) has a sharper bound, see [`platform_pair_range`]:
//!   the points of parameters `(s, u)` move apart by `(u − s)·δ`, so the
//!   distance changes by at most `|u − s|·ρ`, and the tangent plane of the
//!   convex `|V(s, u)|` at the centre's closest parameters bounds how much
//!   nearer other parameters start: a pair whose closest points sit at the
//!   platform joints (distance nearly constant over the box) is decided on
//!   boxes of any size.
//! * **Base plane** (both models): the platform joint's z is linear in t
//!   (exact): `z(t + R·a_i) ≥ z0 + d/2`, z0 the lowest base joint (model
//!   1) or guideway end (model 2), d the strut diameter.
//!
//! **Rounding.** Every bound is computed in a few dozen floating-point
//! operations on numbers no larger than the constraint's scale S (the
//! lengths involved), so it is within about 1e-14·S of the exact bound; the
//! grid's own evaluation of the same constraint at a node is as accurate,
//! except the guideway root near a tangent, where the root's rounding grows
//! to about √ε ≈ 1.5e-8 relative. Every decision therefore keeps a margin
//! of `SLACK·S` (`SLACK = 1e-6`) on the safe side, and a guideway is proven
//! inside only with `d ≤ (1 − SLACK)·l` (away from the tangent): "inside"
//! means that the grid's own floating-point check passes at every node of
//! the box, "outside" that it fails at every node, and both hold for the
//! exact constraints too.

use nalgebra::Vector3;

use super::{Evaluator, PreparedModel, Rot, PAIRS};
use crate::constraints::distance::{closest_params, segment_distance_sq, strut_pair_distance_sq};
use crate::ik::guideway_roots;

/// Relative safety margin of every decision (see the module notes).
pub(super) const SLACK: f64 = 1e-6;

/// What a proof found for one rotation over a box.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Proof {
    /// Every constraint holds at every point.
    Inside,
    /// Some constraint fails at every point.
    Outside,
    /// Neither could be shown.
    Undecided,
}

/// The answer of [`Evaluator::prove`].
pub(super) struct Answer {
    pub(super) proof: Proof,
    hint: Option<Vector3<f64>>,
    /// The undecided constraints (ids as in [`ALL_CONSTRAINTS`]).
    pub(super) open: u64,
    /// Model 2: the undecided strut–guideway distances, strut i to
    /// guideway j at bit `6i + j`.
    pub(super) guide_open: u64,
}

/// A box of tool positions by centre and half-widths (≥ 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PoseBox {
    pub c: Vector3<f64>,
    pub h: Vector3<f64>,
}

impl PoseBox {
    /// The box `[lo, hi]`.
    pub(crate) fn new(lo: [f64; 3], hi: [f64; 3]) -> Self {
        let lo = Vector3::from(lo);
        let hi = Vector3::from(hi);
        Self {
            c: 0.5 * (lo + hi),
            h: 0.5 * (hi - lo),
        }
    }
}

/// The verdict on `g ≥ 0` from bounds `g_lo ≤ g ≤ g_hi` at scale `s`.
#[inline]
fn ge(g_lo: f64, g_hi: f64, s: f64) -> Proof {
    let m = SLACK * s;
    if g_lo >= m {
        Proof::Inside
    } else if g_hi < -m {
        Proof::Outside
    } else {
        Proof::Undecided
    }
}

/// Constraint ids (bits of a mask): strut i's own constraints are
/// `6i + j` (model 1: j = 0, 1 the length limits, 2, 3 the base and
/// platform cones, 4 the base plane; model 2: 0 the base plane, 1, 2 the root's range, 3 its
/// existence, 4, 5 the cones), strut pair p is `36 + p`, and strut i's
/// distances to the other guideways are `51 + i`.
pub(crate) const ALL_CONSTRAINTS: u64 = (1 << 57) - 1;
pub(super) const PAIR_IDS: u64 = ((1 << 15) - 1) << 36;
pub(super) const GUIDE_PAIR_IDS: u64 = ((1 << 6) - 1) << 51;

/// Running verdict over several constraints, with the gradient direction
/// of the first undecided one (where to split the box) and the mask of the
/// undecided ones.
struct Verdict {
    proof: Proof,
    hint: Option<Vector3<f64>>,
    /// Stop at the first constraint not proven inside.
    inside_only: bool,
    /// The constraints to decide (others are known to hold).
    want: u64,
    /// The undecided constraints.
    open: u64,
    /// Sharpen the bounds where that costs more (certification).
    tight: bool,
    /// The undecided strut–guideway distances (bit `6i + j`).
    guide_open: u64,
}

impl Verdict {
    /// Whether any constraint of `mask` is to be decided.
    #[inline]
    fn wants(&self, mask: u64) -> bool {
        self.want & mask != 0
    }

    /// Adds constraint `id`; `true` when the search can end (proven
    /// outside, or with `inside_only` not proven inside).
    #[inline]
    fn add(&mut self, id: u32, p: Proof, grad: impl FnOnce() -> Vector3<f64>) -> bool {
        if self.want & (1 << id) == 0 {
            return false;
        }
        if self.inside_only && p != Proof::Inside {
            self.proof = Proof::Undecided;
            return true;
        }
        match p {
            Proof::Outside => {
                self.proof = Proof::Outside;
                true
            }
            Proof::Undecided => {
                self.proof = Proof::Undecided;
                self.open |= 1 << id;
                if self.hint.is_none() {
                    self.hint = Some(grad());
                }
                false
            }
            Proof::Inside => false,
        }
    }
}

/// `min |v|²` and `max |v|²` over the box `c ± h`.
#[inline]
fn norm2_range(c: &Vector3<f64>, h: &Vector3<f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0, 0.0);
    for k in 0..3 {
        let (a, b) = (c[k] - h[k], c[k] + h[k]);
        let near = if a > 0.0 {
            a
        } else if b < 0.0 {
            -b
        } else {
            0.0
        };
        lo += near * near;
        hi += (a * a).max(b * b);
    }
    (lo, hi)
}

/// `Σ h_k |n_k|`: the half-range of `n·t` over the box.
#[inline]
fn spread(n: &Vector3<f64>, h: &Vector3<f64>) -> f64 {
    h.x * n.x.abs() + h.y * n.y.abs() + h.z * n.z.abs()
}

/// Joint cone `g(w) = w·n − |w|·cos ψ ≥ 0` over the box `w_c ± h` of
/// strut vectors, from the ranges of `w·n` and `|w|`; with `tight`, the
/// bounds are sharpened where cheap exact ones exist:
///
/// * for cos ψ ≥ 0, g is concave (a linear function minus a multiple of a
///   norm), so its minimum over the box is at a corner: the lower bound is
///   the least corner value (exact up to rounding);
/// * the angle between w and n differs from that at the centre by at most
///   `asin(ρ/|w_c|)` (ρ the box radius, when `ρ < |w_c|`), so when that
///   smallest angle exceeds ψ the cone fails everywhere: the upper bound
///   `g ≤ |w|·(cos(angle_min) − cos ψ)` (for cos ψ ≥ 0, at the largest
///   `|w|` if positive, the smallest if negative).
#[inline]
fn cone(
    dot: (f64, f64),
    norm: (f64, f64),
    cos_psi: f64,
    scale: f64,
    tight: Option<(&Vector3<f64>, &Vector3<f64>, &Vector3<f64>)>,
) -> Proof {
    let (worst, best) = if cos_psi >= 0.0 {
        (norm.1, norm.0)
    } else {
        (norm.0, norm.1)
    };
    let mut lo = dot.0 - worst * cos_psi;
    let mut hi = dot.1 - best * cos_psi;
    if let (Some((wc, h, n)), true) = (tight, cos_psi >= 0.0) {
        if lo < SLACK * scale {
            let mut m = f64::INFINITY;
            for k in 0..8 {
                let w = Vector3::new(
                    wc.x + if k & 1 == 0 { -h.x } else { h.x },
                    wc.y + if k & 2 == 0 { -h.y } else { h.y },
                    wc.z + if k & 4 == 0 { -h.z } else { h.z },
                );
                m = m.min(w.dot(n) - w.norm() * cos_psi);
            }
            lo = lo.max(m);
        }
        if hi >= -SLACK * scale {
            let (r, wn) = (h.norm(), wc.norm());
            if r < wn {
                // cos(θ_c − β) with cos θ_c = ŵ_c·n, sin β = ρ/|w_c| (1 when θ_c ≤ β).
                let (cc, sb) = ((wc.dot(n) / wn).clamp(-1.0, 1.0), r / wn);
                let (sc, cb) = (
                    (1.0 - cc * cc).max(0.0).sqrt(),
                    (1.0 - sb * sb).max(0.0).sqrt(),
                );
                let cos_least = if sc <= sb { 1.0 } else { cc * cb + sc * sb };
                let f = cos_least - cos_psi;
                hi = hi.min(if f >= 0.0 { norm.1 * f } else { norm.0 * f });
            }
        }
    }
    ge(lo, hi, scale)
}

/// Bounds `(lo, hi)` of the distance of the model-1 struts `[b_i, a_i + δ]`
/// and `[b_j, a_j + δ]` over `|δ| ≤ ρ` (fixed base joints, platform joints
/// moving with the tool position).
///
/// With `X(s) = b_i + s·w_i`, `Y(u) = b_j + u·w_j` (`w` the strut vectors
/// at the centre) the points of the struts at δ are `X(s) + s·δ` and
/// `Y(u) + u·δ`, so `V(s, u; δ) = V(s, u) + (u − s)·δ` with
/// `V = Y(u) − X(s)`:
///
/// * **upper**: the distance at δ is at most `|V(s*, u*; δ)| ≤ |V(s*, u*)|
///   + |u* − s*|·ρ` for the centre's closest parameters `(s*, u*)`;
/// * **lower**: `|V(s, u; δ)| ≥ |V(s, u)| − |u − s|·ρ`, and `|V(s, u)|` is
///   convex in `(s, u)` (a norm of an affine map), so it is at least its
///   tangent plane at `(s*, u*)`, `|V*| + n·(−w_i)(s − s*) + n·w_j(u − u*)`.
///   The tangent minus `|u − s|·ρ` is affine on each of the triangles
///   `u ≥ s` and `u ≤ s` of the unit square, whose vertices are its
///   corners: the least corner value bounds the distance from below.
///
/// At interior closest points the lower bound is `|V*| − ρ` (the
/// Lipschitz bound of a strut whose points move by at most ρ relative to
/// the other's is ρ, not the 2ρ of two independently moving struts); at
/// closest points on the platform joints (`s* = u* = 1`) it is `|V*|`
/// minus what the struts can gain by turning, `max(0, ρ − n·w_i, ρ + n·w_j)`.
pub(super) fn platform_pair_range(
    bi: &Vector3<f64>,
    ai: &Vector3<f64>,
    bj: &Vector3<f64>,
    aj: &Vector3<f64>,
    rho: f64,
) -> (f64, f64) {
    let (s, u, _) = closest_params(bi, ai, bj, aj);
    let (wi, wj) = (ai - bi, aj - bj);
    let v = (bj + u * wj) - (bi + s * wi);
    let f = v.norm();
    let hi = f + (u - s).abs() * rho;
    if f.is_nan() || f <= 0.0 {
        // No tangent plane at a crossing: the Lipschitz bound alone.
        return (f - rho, hi);
    }
    let n = v / f;
    let (gs, gu) = (-n.dot(&wi), n.dot(&wj));
    let lo = [(0.0, 0.0), (0.0, 1.0), (1.0, 0.0), (1.0, 1.0)]
        .iter()
        .map(|&(cs, cu): &(f64, f64)| f + gs * (cs - s) + gu * (cu - u) - (cu - cs).abs() * rho)
        .fold(f64::INFINITY, f64::min);
    (lo, hi)
}

impl Evaluator {
    /// The proof for one rotation over a box, deciding the constraints of
    /// `want` (the others are known to hold: a part of a box inherits what
    /// was proven for the whole), with the gradient direction of the first
    /// undecided constraint and the mask of the undecided ones. With
    /// `inside_only`, the search ends at the first constraint not proven to
    /// hold (the answer is then `Undecided`).
    pub(super) fn prove(&self, b: &PoseBox, rot: &Rot, want: u64, inside_only: bool) -> Answer {
        let mut v = Verdict {
            proof: Proof::Inside,
            hint: None,
            inside_only,
            want,
            open: 0,
            // The grid's run proofs want speed, certification tight bounds.
            tight: !inside_only,
            guide_open: 0,
        };
        macro_rules! done {
            () => {
                return Answer {
                    proof: v.proof,
                    hint: v.hint,
                    open: v.open,
                    guide_open: v.guide_open,
                }
            };
        }
        let rho = b.h.norm();
        let c = self.cos_psi;
        // ψ ≥ 180° (cos ψ ≤ −1, or no cone): always satisfied.
        let cones = c > -1.0;
        let platform_axis = |i: usize| Vector3::new(rot.qx[i], rot.qy[i], rot.qz[i]);
        // Strut ends at the box centre and how far each strut can move.
        let mut ends = [(Vector3::zeros(), Vector3::zeros()); 6];
        let mut moves = [rho; 6];
        let mut centre_ok = true;
        match &self.model {
            PreparedModel::Stewart {
                base,
                lmin2,
                lmax2,
                lmax,
                z0,
            } => {
                let want_ends = self.diameter > 0.0 && v.wants(PAIR_IDS);
                let floor = z0 + 0.5 * self.diameter;
                for i in 0..6 {
                    if want_ends {
                        ends[i] = (base[i], b.c + rot.ra[i]);
                    }
                    if !v.wants(0b1_1111 << (6 * i)) {
                        continue;
                    }
                    let id = 6 * i as u32;
                    let wc = b.c + rot.ra[i] - base[i];
                    let (n2lo, n2hi) = norm2_range(&wc, &b.h);
                    let s2 = lmax2 + n2hi;
                    let grad = || wc;
                    if v.add(id, ge(n2lo - lmin2, n2hi - lmin2, s2), grad)
                        || v.add(id + 1, ge(lmax2 - n2hi, lmax2 - n2lo, s2), grad)
                    {
                        done!();
                    }
                    if cones {
                        let norm = (n2lo.sqrt(), n2hi.sqrt());
                        let scale = norm.1 + 1.0;
                        for (k, n) in [self.axb[i], platform_axis(i)].into_iter().enumerate() {
                            let (d, r) = (wc.dot(&n), spread(&n, &b.h));
                            let tight = v.tight.then_some((&wc, &b.h, &n));
                            let p = cone((d - r, d + r), norm, c, scale, tight);
                            let grad = || n - c * wc / wc.norm().max(1e-300);
                            if v.add(id + 2 + k as u32, p, grad) {
                                done!();
                            }
                        }
                    }
                    // Base plane: the platform joint's z (linear).
                    let zc = b.c.z + rot.ra[i].z - floor;
                    let scale = lmax + zc.abs() + floor.abs();
                    if v.add(id + 4, ge(zc - b.h.z, zc + b.h.z, scale), Vector3::z) {
                        done!();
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
                let want_ends = self.diameter > 0.0 && v.wants(PAIR_IDS | GUIDE_PAIR_IDS);
                for i in 0..6 {
                    if !(want_ends || v.wants(0b11_1111 << (6 * i))) {
                        continue;
                    }
                    let id = 6 * i as u32;
                    let a_c = b.c + rot.ra[i];
                    // Base plane: the platform joint's z (linear).
                    let zc = a_c.z - (z0 + half);
                    if v.add(id, ge(zc - b.h.z, zc + b.h.z, l + zc.abs()), Vector3::z) {
                        done!();
                    }
                    let (ul, uh) = unit[i];
                    let pc = a_c - bp[i];
                    let alpha_c = pc.dot(&uh);
                    let alpha = (alpha_c - spread(&uh, &b.h), alpha_c + spread(&uh, &b.h));
                    let perp_c = pc - alpha_c * uh;
                    let dc = perp_c.norm();
                    let (dlo, dhi) = ((dc - rho).max(0.0), dc + rho);
                    // An upper bound of the magnitudes (|p|₁ ≥ |p|).
                    let scale = l + pc.abs().sum() + rho;
                    // No root anywhere in the box.
                    if v.wants(0b1110 << (6 * i)) && dlo > l + SLACK * scale {
                        v.proof = Proof::Outside;
                        done!();
                    }
                    let all_roots = dhi <= (1.0 - SLACK) * l;
                    // √(l² − d²) over the feasible part of the box.
                    let sq_lo = (l * l - dhi.min(*l).powi(2)).max(0.0).sqrt();
                    let sq_hi = (l * l - dlo * dlo).max(0.0).sqrt();
                    // s·|u| = α ∓ √(l² − d²); w = p_⊥ ± √(l² − d²)·û.
                    let (sigma, s_lo, s_hi) = if *root_low {
                        (1.0, (alpha.0 - sq_hi) / ul, (alpha.1 - sq_lo) / ul)
                    } else {
                        (-1.0, (alpha.0 + sq_lo) / ul, (alpha.1 + sq_hi) / ul)
                    };
                    let w_c = || perp_c + sigma * (l * l - dc * dc).max(0.0).sqrt() * uh;
                    let ms = scale / ul;
                    let lower = ge(s_lo, s_hi, ms);
                    let upper = ge(1.0 - s_hi, 1.0 - s_lo, ms);
                    if v.add(id + 1, lower, w_c) || v.add(id + 2, upper, w_c) {
                        done!();
                    }
                    if !all_roots && v.add(id + 3, Proof::Undecided, || perp_c) {
                        done!();
                    }
                    if cones {
                        let n = platform_axis(i);
                        let un = uh.dot(&n);
                        for (which, (un, n_perp)) in
                            [base_perp[i], (un, n - un * uh)].into_iter().enumerate()
                        {
                            let lin = pc.dot(&n_perp);
                            let r = spread(&n_perp, &b.h);
                            let k = sigma * un;
                            let (t_lo, t_hi) = if k >= 0.0 {
                                (k * sq_lo, k * sq_hi)
                            } else {
                                (k * sq_hi, k * sq_lo)
                            };
                            let p = ge(lin - r + t_lo - l * c, lin + r + t_hi - l * c, scale);
                            if v.add(id + 4 + which as u32, p, || n_perp) {
                                done!();
                            }
                        }
                    }
                    if want_ends {
                        match guideway_roots(&bp[i], &u[i], &a_c, *l) {
                            Some((lo, hi)) => {
                                let s = if *root_low { lo } else { hi };
                                ends[i] = (bp[i] + s * u[i], a_c);
                                let spread_s = (s - s_lo).max(s_hi - s).max(0.0);
                                moves[i] = rho.max(ul * spread_s);
                            }
                            None => centre_ok = false,
                        }
                    }
                }
            }
        }
        if self.diameter > 0.0 && v.wants(PAIR_IDS | GUIDE_PAIR_IDS) {
            if !centre_ok {
                // The distances cannot be bounded: every one stays open.
                v.guide_open = (1 << 36) - 1;
                for id in 36..57 {
                    if v.add(id, Proof::Undecided, || b.h) {
                        done!();
                    }
                }
            } else if self.strut_distances(b, &ends, &moves, &mut v) {
                done!();
            }
        }
        done!();
    }

    /// Strut–strut (and, model 2, strut–guideway) distance bounds from the
    /// centre configuration; `true` when one is proven too short everywhere.
    fn strut_distances(
        &self,
        b: &PoseBox,
        ends: &[(Vector3<f64>, Vector3<f64>); 6],
        moves: &[f64; 6],
        v: &mut Verdict,
    ) -> bool {
        let dia = self.diameter;
        let model1 = matches!(self.model, PreparedModel::Stewart { .. });
        let scale = |p: &Vector3<f64>| dia + b.c.norm() + p.norm() + 1.0;
        // The projection of strut i on the unit axis n over the box: that at
        // the centre widened by how far its ends move.
        let proj = |n: &Vector3<f64>, i: usize| {
            let (x, y) = (n.dot(&ends[i].0), n.dot(&ends[i].1));
            (x.min(y) - moves[i], x.max(y) + moves[i])
        };
        for (p, &(i, j)) in PAIRS.iter().enumerate() {
            if !v.wants(1 << (36 + p)) {
                continue;
            }
            let (bi, ai) = &ends[i];
            let (bj, aj) = &ends[j];
            // Separating-axis shortcut (as in the grid's check): intervals
            // on the pair's axis at least the diameter apart everywhere.
            if self.shared[p].is_none() {
                let n = &self.axes_sep[p];
                let ((li, hi), (lj, hj)) = (proj(n, i), proj(n, j));
                if (lj - hi).max(li - hj) - dia >= SLACK * scale(ai) {
                    continue;
                }
            }
            if model1 && self.shared[p].is_none() {
                let (lo, hi) = platform_pair_range(bi, ai, bj, aj, b.h.norm());
                let s = scale(ai) + bi.norm() + bj.norm();
                if v.add(36 + p as u32, ge(lo - dia, hi - dia, s), || b.h) {
                    return true;
                }
                continue;
            }
            let d = strut_pair_distance_sq(bi, ai, bj, aj, self.shared[p]).sqrt();
            let m = moves[i] + moves[j];
            if v.add(
                36 + p as u32,
                ge(d - m - dia, d + m - dia, scale(ai)),
                || b.h,
            ) {
                return true;
            }
        }
        if let PreparedModel::Guideway { bp, u, .. } = &self.model {
            let half = 0.5 * dia;
            for i in 0..6 {
                if !v.wants(1 << (51 + i)) {
                    continue;
                }
                let (si, ai) = &ends[i];
                for j in 0..6 {
                    if j == i {
                        continue;
                    }
                    let (n, gmin, gmax) = &self.guide_sep[6 * i + j];
                    let (li, hi) = proj(n, i);
                    if (gmin - hi).max(li - gmax) - half >= SLACK * scale(ai) {
                        continue;
                    }
                    let d = segment_distance_sq(si, ai, &bp[j], &(bp[j] + u[j])).sqrt();
                    let p = ge(d - moves[i] - half, d + moves[i] - half, scale(ai));
                    if p == Proof::Undecided {
                        v.guide_open |= 1 << (6 * i + j);
                    }
                    if v.add(51 + i as u32, p, || b.h) {
                        return true;
                    }
                }
            }
        }
        false
    }
}

/// The levels a box is proven inside and outside at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BoxLevels {
    /// The largest level k whose every direction (rings 0..=k) is proven
    /// inside over the box; −1 when not even the vertical is.
    pub inside_to: i8,
    /// The smallest level proven outside: the ring of a direction that is
    /// proven outside (every rotation tried fails); the ring count when none.
    pub outside_from: i8,
    /// Gradient direction of the first undecided constraint, if any.
    pub hint: Option<Vector3<f64>>,
}

/// The most undecided rotations a box remembers; a box with more is
/// classified afresh when split.
pub(crate) const OPEN_MAX: usize = 4;

/// The undecided rotations of a box (those of its undecided directions
/// not proven outside, in ring order) with their undecided constraints:
/// all that a part of the box still has to decide.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct OpenList {
    len: u8,
    /// More than [`OPEN_MAX`]: decide afresh.
    overflow: bool,
    items: [(u32, u64); OPEN_MAX],
}

impl OpenList {
    /// Nothing known: decide every direction and constraint.
    pub(crate) const UNKNOWN: Self = Self {
        len: 0,
        overflow: true,
        items: [(0, 0); OPEN_MAX],
    };

    fn empty() -> Self {
        Self {
            len: 0,
            overflow: false,
            items: [(0, 0); OPEN_MAX],
        }
    }

    fn push(&mut self, item: (u32, u64)) {
        if (self.len as usize) < OPEN_MAX {
            self.items[self.len as usize] = item;
            self.len += 1;
        } else {
            self.overflow = true;
        }
    }
}

impl Evaluator {
    /// The highest level (ring count − 1).
    pub(crate) fn top_level(&self) -> i8 {
        self.ring_ends.len() as i8 - 1
    }

    /// The first direction in `from..to` (ring order) that is not proven
    /// inside over the box (`to` when all are): a direction is proven
    /// inside when one of its rotations is.
    pub(crate) fn proven_dirs(&self, b: &PoseBox, from: usize, to: usize) -> usize {
        for d in from..to {
            let (r0, r1) = self.dir_rots[d];
            if !self.rots[r0..r1]
                .iter()
                .any(|rot| self.prove(b, rot, ALL_CONSTRAINTS, true).proof == Proof::Inside)
            {
                return d;
            }
        }
        to
    }

    /// The ring of direction `d`.
    fn ring_of_dir(&self, d: usize) -> usize {
        self.ring_ends.partition_point(|&e| e <= d)
    }

    /// Classifies a box ring by ring, starting from what is known of a box
    /// that holds it (`inside_to`, `outside_from` and its open list; for a
    /// first box −1, the ring count and [`OpenList::UNKNOWN`]). A direction
    /// is inside when one of its rotations is proven inside, outside when
    /// every one is proven outside. Returns the levels and the open list.
    pub(crate) fn classify_box(
        &self,
        b: &PoseBox,
        inside_to: i8,
        outside_from: i8,
        known: &OpenList,
    ) -> (BoxLevels, OpenList) {
        let mut st = Classify {
            open: OpenList::empty(),
            hint: None,
            outside_ring: (outside_from.max(0) as usize).min(self.ring_ends.len()),
            first_open: None,
        };
        if known.overflow {
            let first = (inside_to + 1).max(0) as usize;
            let last = st.outside_ring;
            let d0 = if first == 0 {
                0
            } else {
                self.ring_ends[first - 1]
            };
            let d1 = if last == 0 {
                0
            } else {
                self.ring_ends[last - 1]
            };
            for d in d0..d1 {
                let (r0, r1) = self.dir_rots[d];
                let rots = (r0..r1).map(|r| (r as u32, ALL_CONSTRAINTS));
                if !self.decide_direction(b, d, rots, &mut st) {
                    break;
                }
            }
        } else {
            let items = &known.items[..known.len as usize];
            let mut i = 0;
            while i < items.len() {
                let d = self.dir_of_rot[items[i].0 as usize] as usize;
                let mut j = i + 1;
                while j < items.len() && self.dir_of_rot[items[j].0 as usize] as usize == d {
                    j += 1;
                }
                if !self.decide_direction(b, d, items[i..j].iter().copied(), &mut st) {
                    break;
                }
                i = j;
            }
        }
        // Items of rings now proven outside are not needed.
        let mut kept = OpenList::empty();
        kept.overflow = st.open.overflow;
        for &it in &st.open.items[..st.open.len as usize] {
            if self.ring_of_dir(self.dir_of_rot[it.0 as usize] as usize) < st.outside_ring {
                kept.push(it);
            }
        }
        let first_open = st.first_open.filter(|&r| r < st.outside_ring);
        let levels = BoxLevels {
            inside_to: match first_open {
                Some(r) => r as i8 - 1,
                None => st.outside_ring as i8 - 1,
            }
            .max(inside_to),
            outside_from: st.outside_ring as i8,
            hint: st.hint,
        };
        (levels, kept)
    }

    /// Decides one direction from its (rotation, constraints) items;
    /// `false` when the search ends (the direction is outside, or its ring
    /// is already outside).
    fn decide_direction(
        &self,
        b: &PoseBox,
        d: usize,
        items: impl Iterator<Item = (u32, u64)>,
        st: &mut Classify,
    ) -> bool {
        let ring = self.ring_of_dir(d);
        if ring >= st.outside_ring {
            return false;
        }
        let mut all_out = true;
        let mut still = OpenList::empty();
        for (r, want) in items {
            let a = self.prove(b, &self.rots[r as usize], want, false);
            match a.proof {
                Proof::Inside => return true,
                Proof::Outside => {}
                Proof::Undecided => {
                    all_out = false;
                    st.hint = st.hint.or(a.hint);
                    still.push((r, a.open));
                }
            }
        }
        if all_out {
            st.outside_ring = ring;
            return false;
        }
        st.first_open.get_or_insert(ring);
        st.open.overflow |= still.overflow;
        for &it in &still.items[..still.len as usize] {
            st.open.push(it);
        }
        true
    }
}

/// The state of [`Evaluator::classify_box`].
struct Classify {
    open: OpenList,
    hint: Option<Vector3<f64>>,
    outside_ring: usize,
    first_open: Option<usize>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    fn rand_vec(rng: &mut SplitMix64, a: f64) -> Vector3<f64> {
        Vector3::new(rng.sym(a), rng.sym(a), rng.sym(a))
    }

    /// The model-1 pair bounds hold at random displacements within ρ (and
    /// on its sphere, where they are tightest), for random struts and for
    /// struts whose closest points are their platform joints; and there
    /// they are sharper than the Lipschitz bound `d ± 2ρ`.
    #[test]
    fn platform_pair_range_brackets_the_distance() {
        let mut rng = SplitMix64::new(7);
        let (mut sharper, mut cases) = (0, 0);
        for n in 0..4000 {
            let (bi, bj, ai, aj) = if n % 2 == 0 {
                (
                    rand_vec(&mut rng, 30.0),
                    rand_vec(&mut rng, 30.0),
                    rand_vec(&mut rng, 30.0),
                    rand_vec(&mut rng, 30.0),
                )
            } else {
                // Platform joints 13 apart, base joints farther apart and
                // below: the struts diverge from the platform.
                let a = Vector3::new(rng.sym(20.0), rng.sym(20.0), rng.range(20.0, 60.0));
                let e = rand_vec(&mut rng, 1.0).normalize();
                let spread = rng.range(20.0, 60.0);
                let down = Vector3::new(rng.sym(10.0), rng.sym(10.0), 0.0);
                let (ai, aj) = (a - 6.5 * e, a + 6.5 * e);
                let bi =
                    Vector3::new(ai.x, ai.y, 0.0) - spread * Vector3::new(e.x, e.y, 0.0) + down;
                let bj =
                    Vector3::new(aj.x, aj.y, 0.0) + spread * Vector3::new(e.x, e.y, 0.0) + down;
                (bi, bj, ai, aj)
            };
            let rho = rng.range(0.01, 5.0);
            let (lo, hi) = platform_pair_range(&bi, &ai, &bj, &aj, rho);
            let d = segment_distance_sq(&bi, &ai, &bj, &aj).sqrt();
            assert!(lo <= d + 1e-9 && d <= hi + 1e-9, "{lo} {d} {hi}");
            cases += 1;
            if lo > d - 2.0 * rho + 1e-9 && hi < d + 2.0 * rho - 1e-9 {
                sharper += 1;
            }
            for k in 0..64 {
                let mut delta = rand_vec(&mut rng, 1.0);
                if k % 2 == 0 {
                    delta = delta.normalize();
                }
                let delta = rho * delta / delta.norm().max(1.0);
                let dd = segment_distance_sq(&bi, &(ai + delta), &bj, &(aj + delta)).sqrt();
                assert!(
                    lo - 1e-9 <= dd && dd <= hi + 1e-9,
                    "case {n}: distance {dd} at |δ| {} outside [{lo}, {hi}]",
                    delta.norm()
                );
            }
        }
        assert!(sharper == cases, "{sharper} of {cases} sharper than d ± 2ρ");
    }
}
