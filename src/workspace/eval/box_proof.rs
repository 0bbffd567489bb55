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
//!   largest point displacement).
//! * **Base plane** (model 2): the platform joint's z is linear in t (exact).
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

use super::{Evaluator, Kind, Rot, PAIRS};
use crate::constraints::distance::{segment_distance_sq, strut_pair_distance_sq};
use crate::ik::guideway_roots;

/// Relative safety margin of every decision (see the module notes).
const SLACK: f64 = 1e-6;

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

/// Running verdict over several constraints, with the gradient direction
/// of the first undecided one (where to split the box).
struct Verdict {
    proof: Proof,
    hint: Option<Vector3<f64>>,
    /// Stop at the first constraint not proven inside.
    inside_only: bool,
}

impl Verdict {
    /// Adds one constraint; `true` when the search can end (proven
    /// outside, or with `inside_only` not proven inside).
    #[inline]
    fn add(&mut self, p: Proof, grad: impl FnOnce() -> Vector3<f64>) -> bool {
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

/// Joint cone `w·n − |w|·cos ψ ≥ 0` from the range of `w·n` and of `|w|`.
#[inline]
fn cone(dot: (f64, f64), norm: (f64, f64), cos_psi: f64, scale: f64) -> Proof {
    let (worst, best) = if cos_psi >= 0.0 {
        (norm.1, norm.0)
    } else {
        (norm.0, norm.1)
    };
    ge(dot.0 - worst * cos_psi, dot.1 - best * cos_psi, scale)
}

impl Evaluator {
    /// The proof for one rotation over a box, with the gradient direction
    /// of the first undecided constraint.
    /// With `inside_only`, the search ends at the first constraint not
    /// proven to hold (the answer is then `Undecided`, without a hint).
    fn prove(&self, b: &PoseBox, rot: &Rot, inside_only: bool) -> (Proof, Option<Vector3<f64>>) {
        let mut v = Verdict {
            proof: Proof::Inside,
            hint: None,
            inside_only,
        };
        let rho = b.h.norm();
        let c = self.cos_psi;
        // ψ ≥ 180° (cos ψ ≤ −1, or no cone): always satisfied.
        let cones = c > -1.0;
        let platform_axis = |i: usize| Vector3::new(rot.qx[i], rot.qy[i], rot.qz[i]);
        // Strut ends at the box centre and how far each strut can move.
        let mut ends = [(Vector3::zeros(), Vector3::zeros()); 6];
        let mut moves = [rho; 6];
        let mut centre_ok = true;
        match &self.kind {
            Kind::Stewart {
                base, lmin2, lmax2, ..
            } => {
                for i in 0..6 {
                    let wc = b.c + rot.ra[i] - base[i];
                    let (n2lo, n2hi) = norm2_range(&wc, &b.h);
                    let s2 = lmax2 + n2hi;
                    let grad = || wc;
                    if v.add(ge(n2lo - lmin2, n2hi - lmin2, s2), grad)
                        || v.add(ge(lmax2 - n2hi, lmax2 - n2lo, s2), grad)
                    {
                        return (v.proof, v.hint);
                    }
                    if cones {
                        let norm = (n2lo.sqrt(), n2hi.sqrt());
                        let scale = norm.1 + 1.0;
                        for n in [self.axb[i], platform_axis(i)] {
                            let (d, r) = (wc.dot(&n), spread(&n, &b.h));
                            let p = cone((d - r, d + r), norm, c, scale);
                            if v.add(p, || n - c * wc / wc.norm().max(1e-300)) {
                                return (v.proof, v.hint);
                            }
                        }
                    }
                    ends[i] = (base[i], b.c + rot.ra[i]);
                }
            }
            Kind::Guideway {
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
                for i in 0..6 {
                    let a_c = b.c + rot.ra[i];
                    // Base plane: the platform joint's z (linear).
                    let zc = a_c.z - (z0 + half);
                    if v.add(ge(zc - b.h.z, zc + b.h.z, l + zc.abs()), Vector3::z) {
                        return (v.proof, v.hint);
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
                    if dlo > l + SLACK * scale {
                        return (Proof::Outside, None);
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
                    if v.add(lower, w_c) || v.add(upper, w_c) {
                        return (v.proof, v.hint);
                    }
                    if !all_roots && v.add(Proof::Undecided, || perp_c) {
                        return (v.proof, v.hint);
                    }
                    if cones {
                        let n = platform_axis(i);
                        let un = uh.dot(&n);
                        for (un, n_perp) in [base_perp[i], (un, n - un * uh)] {
                            let lin = pc.dot(&n_perp);
                            let r = spread(&n_perp, &b.h);
                            let k = sigma * un;
                            let (t_lo, t_hi) = if k >= 0.0 {
                                (k * sq_lo, k * sq_hi)
                            } else {
                                (k * sq_hi, k * sq_lo)
                            };
                            let p = ge(lin - r + t_lo - l * c, lin + r + t_hi - l * c, scale);
                            if v.add(p, || n_perp) {
                                return (v.proof, v.hint);
                            }
                        }
                    }
                    if self.diameter > 0.0 {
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
        if self.diameter > 0.0 {
            if !centre_ok {
                if v.add(Proof::Undecided, || b.h) {
                    return (v.proof, None);
                }
            } else if self.strut_distances(b, &ends, &moves, &mut v) {
                return (v.proof, None);
            }
        }
        (v.proof, v.hint)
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
        let scale = |p: &Vector3<f64>| dia + b.c.norm() + p.norm() + 1.0;
        for (p, &(i, j)) in PAIRS.iter().enumerate() {
            let (bi, ai) = &ends[i];
            let (bj, aj) = &ends[j];
            let d = strut_pair_distance_sq(bi, ai, bj, aj, self.shared[p]).sqrt();
            let m = moves[i] + moves[j];
            if v.add(ge(d - m - dia, d + m - dia, scale(ai)), || b.h) {
                return true;
            }
        }
        if let Kind::Guideway { bp, u, .. } = &self.kind {
            let half = 0.5 * dia;
            for i in 0..6 {
                let (si, ai) = &ends[i];
                for j in 0..6 {
                    if j == i {
                        continue;
                    }
                    let d = segment_distance_sq(si, ai, &bp[j], &(bp[j] + u[j])).sqrt();
                    if v.add(
                        ge(d - moves[i] - half, d + moves[i] - half, scale(ai)),
                        || b.h,
                    ) {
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
                .any(|rot| self.prove(b, rot, true).0 == Proof::Inside)
            {
                return d;
            }
        }
        to
    }

    /// Classifies a box ring by ring, starting from what is already known
    /// (a part of a box inherits its levels: `inside_to` and `outside_from`
    /// of the whole box, or −1 and the ring count). A direction is inside
    /// when one of its rotations is proven inside, outside when every one
    /// is proven outside. With `stop_at_undecided` the search ends at the
    /// first undecided direction (only `inside_to` is wanted).
    pub(crate) fn classify_box(
        &self,
        b: &PoseBox,
        inside_to: i8,
        outside_from: i8,
        stop_at_undecided: bool,
    ) -> BoxLevels {
        let mut out = BoxLevels {
            inside_to,
            outside_from,
            hint: None,
        };
        let first = (inside_to + 1).max(0) as usize;
        let last = (outside_from.max(0) as usize).min(self.ring_ends.len());
        let mut d = if first == 0 {
            0
        } else {
            self.ring_ends[first - 1]
        };
        let mut undecided = false;
        for ring in first..last {
            while d < self.ring_ends[ring] {
                let (r0, r1) = self.dir_rots[d];
                d += 1;
                let mut all_out = true;
                let mut hint = None;
                let mut inside = false;
                for rot in &self.rots[r0..r1] {
                    match self.prove(b, rot, false) {
                        (Proof::Inside, _) => {
                            inside = true;
                            break;
                        }
                        (Proof::Outside, _) => {}
                        (Proof::Undecided, h) => {
                            all_out = false;
                            hint = hint.or(h);
                        }
                    }
                }
                if inside {
                    continue;
                }
                if !undecided {
                    undecided = true;
                    out.inside_to = ring as i8 - 1;
                    out.hint = hint;
                }
                if all_out {
                    out.outside_from = ring as i8;
                    return out;
                }
                if stop_at_undecided {
                    return out;
                }
            }
        }
        if !undecided {
            out.inside_to = (last as i8 - 1).max(inside_to);
        }
        out
    }
}
