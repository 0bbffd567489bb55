//! The constant-orientation workspace by exact columns (model 1, one fixed
//! platform rotation R, as for ϑmax = 0 without a spin search).
//!
//! Along a vertical column of tool positions `t = (x, y, z)` the strut
//! vector `w_i = t + R·a_i − b_i = (u_i, v_i, ω_i)` has fixed `u_i`, `v_i`
//! and `ω_i = z + (R·a_i − b_i)_z`, so every constraint of
//! [`Evaluator::check`] but the strut–strut distance is a polynomial
//! inequality of degree ≤ 2 in z (paper §6; the constraints of
//! [`crate::constraints`]):
//!
//! * **strut length** `lmin² ≤ |w_i|² ≤ lmax²` (a spherical shell about
//!   `b_i − R·a_i`): `ω² + h_i² − lmax² ≤ 0` and `lmin² − h_i² − ω² ≤ 0`,
//!   `h_i² = u_i² + v_i²`; at most two intervals of z;
//! * **joint cones**, at the base (axis n) and at the platform (axis R·m):
//!   `w·n ≥ |w|·cos ψ`, which the grid checks (for ψ ≤ 90°) as `w·n ≥ 0`
//!   and `(w·n)² ≥ |w|²·cos²ψ`: with `w·n = α + n_z·ω`, `α = u n_x + v n_y`,
//!   the second is `(cos²ψ − n_z²)·ω² − 2α n_z·ω + cos²ψ·h² − α² ≤ 0` (for
//!   ψ > 90°, `w·n ≥ 0` or the reversed quadratic);
//! * **base plane** `z + (R·a_i)_z ≥ z0 + d/2` for every i: a half-line.
//!
//! Each column's set is the intersection of these, a short union of
//! intervals found in closed form; the grid nodes inside are then counted
//! by ranges, and only the strut–strut distance (with a strut diameter) is
//! checked node by node.
//!
//! **Exactness.** The count must be that of the point-by-point check, whose
//! floating-point result differs from the exact predicate only where the
//! constraint's value is within rounding (about 1e-14·S², S the scale of
//! the lengths) of zero. Every constraint `q(z) ≤ 0` therefore gets two
//! sets: an inner one inside `{q ≤ −τ}` and an outer one containing
//! `{q ≤ τ}`, with `τ = 1e-9·S²` (`1e-9·S` for the linear ones), roots
//! moved a further `1e-9·(S + |root|)` to the safe side, and a quadratic
//! whose discriminant is within 1e-6 of its own rounding scale counted as
//! undecided everywhere (inner empty, outer everything). A node inside every
//! inner set passes; a node outside the outer set of the first constraint
//! (in the grid's order: strut length, joint cone, base plane) that it is
//! not inside fails with that constraint, as the grid finds it first; every
//! other node (within the narrow band of a boundary, or past a tangency) is
//! decided by the grid's own check at that node. So every node gets the
//! level and first failure of the point-by-point check (tests compare them
//! node by node on random designs and rotations).

use super::{Evaluator, PreparedModel, Rot};
use crate::constraints::Failure;
use nalgebra::Vector3;

/// The most intervals a column's set may have; a column whose set would
/// have more is evaluated node by node (never seen: a set has a few).
const CAP: usize = 8;

/// A sorted union of disjoint closed intervals of z (ends may be
/// infinite), on the stack.
#[derive(Debug, Clone, Copy)]
pub(super) struct ZSet<const N: usize = CAP> {
    iv: [(f64, f64); N],
    n: usize,
}

/// The set of one constraint (at most three intervals).
type Few = ZSet<3>;

impl<const N: usize> ZSet<N> {
    const EMPTY: ZSet<N> = ZSet {
        iv: [(0.0, 0.0); N],
        n: 0,
    };

    fn all() -> Self {
        Self::one(f64::NEG_INFINITY, f64::INFINITY)
    }

    fn one(lo: f64, hi: f64) -> Self {
        let mut s = Self::EMPTY;
        if lo <= hi {
            s.iv[0] = (lo, hi);
            s.n = 1;
        }
        s
    }

    fn two(a: (f64, f64), b: (f64, f64)) -> Self {
        let mut s = Self::EMPTY;
        for (lo, hi) in [a, b] {
            if lo <= hi {
                s.iv[s.n] = (lo, hi);
                s.n += 1;
            }
        }
        s
    }

    fn intervals(&self) -> &[(f64, f64)] {
        &self.iv[..self.n]
    }

    fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The intersection, `None` past the capacity.
    fn intersect<const M: usize, const K: usize>(&self, o: &ZSet<M>) -> Option<ZSet<K>> {
        let mut out = ZSet::<K>::EMPTY;
        let (a, b) = (self.intervals(), o.intervals());
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            let lo = a[i].0.max(b[j].0);
            let hi = a[i].1.min(b[j].1);
            if lo <= hi {
                if out.n == K {
                    return None;
                }
                out.iv[out.n] = (lo, hi);
                out.n += 1;
            }
            if a[i].1 < b[j].1 {
                i += 1;
            } else {
                j += 1;
            }
        }
        Some(out)
    }

    /// Intersects in place with `o`; `false` past the capacity (the set is
    /// then unspecified).
    fn intersect_in<const M: usize>(&mut self, o: &ZSet<M>) -> bool {
        let mut tmp = [(0.0, 0.0); N];
        let mut n = 0;
        let (a, b) = (&self.iv[..self.n], o.intervals());
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            let lo = a[i].0.max(b[j].0);
            let hi = a[i].1.min(b[j].1);
            if lo <= hi {
                if n == N {
                    return false;
                }
                tmp[n] = (lo, hi);
                n += 1;
            }
            if a[i].1 < b[j].1 {
                i += 1;
            } else {
                j += 1;
            }
        }
        // The whole array (a fixed-size copy, no call).
        self.iv = tmp;
        self.n = n;
        true
    }

    /// The union, `None` past the capacity.
    fn union<const M: usize, const K: usize>(&self, o: &ZSet<M>) -> Option<ZSet<K>> {
        let mut out = ZSet::<K>::EMPTY;
        let (a, b) = (self.intervals(), o.intervals());
        let (mut i, mut j) = (0, 0);
        while i < a.len() || j < b.len() {
            let next = if j >= b.len() || (i < a.len() && a[i].0 <= b[j].0) {
                i += 1;
                a[i - 1]
            } else {
                j += 1;
                b[j - 1]
            };
            match out.n {
                n if n > 0 && next.0 <= out.iv[n - 1].1 => {
                    out.iv[n - 1].1 = out.iv[n - 1].1.max(next.1);
                }
                n if n == K => return None,
                n => {
                    out.iv[n] = next;
                    out.n += 1;
                }
            }
        }
        Some(out)
    }

    /// The set shifted by `d` (every end plus d).
    fn shifted(mut self, d: f64) -> Self {
        for iv in &mut self.iv[..self.n] {
            *iv = (iv.0 + d, iv.1 + d);
        }
        self
    }
}

/// A constraint's two sets: `inner` where it surely holds, `outer` outside
/// which it surely fails (see the module documentation).
#[derive(Debug, Clone, Copy)]
pub(super) struct Bracket<const N: usize = CAP> {
    inner: ZSet<N>,
    outer: ZSet<N>,
}

impl<const N: usize> Bracket<N> {
    fn all() -> Self {
        Bracket {
            inner: ZSet::all(),
            outer: ZSet::all(),
        }
    }

    fn and<const M: usize, const K: usize>(&self, o: &Bracket<M>) -> Option<Bracket<K>> {
        Some(Bracket {
            inner: self.inner.intersect(&o.inner)?,
            outer: self.outer.intersect(&o.outer)?,
        })
    }

    /// Intersects in place with `o` shifted by `d`; `false` past the capacity.
    fn and_in<const M: usize>(&mut self, o: &Bracket<M>, d: f64) -> bool {
        let o = o.shifted(d);
        self.inner.intersect_in(&o.inner) && self.outer.intersect_in(&o.outer)
    }

    fn or<const M: usize, const K: usize>(&self, o: &Bracket<M>) -> Option<Bracket<K>> {
        Some(Bracket {
            inner: self.inner.union(&o.inner)?,
            outer: self.outer.union(&o.outer)?,
        })
    }

    fn shifted(&self, d: f64) -> Bracket<N> {
        Bracket {
            inner: self.inner.shifted(d),
            outer: self.outer.shifted(d),
        }
    }
}

/// The two sets of `a·ω² + b·ω + c ≤ 0` (|a| ≤ 1, coefficients built from
/// lengths up to `scale`) with the margin `tau` in the value.
fn quadratic(a: f64, b: f64, c: f64, tau: f64, scale: f64) -> Bracket<3> {
    Bracket {
        inner: le_zero(a, b, c + tau, -1.0, scale).unwrap_or(ZSet::EMPTY),
        outer: le_zero(a, b, c - tau, 1.0, scale).unwrap_or_else(ZSet::all),
    }
}

/// `{ω : ω² + c ≤ 0}` (an outer shell, [`le_zero`] with `a = 1`, `b = 0`)
/// as one interval `(lo, hi)`, empty when `lo > hi`, the roots `±√(−c)`
/// moved by `side·1e-9·(scale + |root|)`; `None` (undecided) for `c = 0`,
/// where the discriminant `−4c` is within its own rounding scale `4|c|`.
/// No division: the roots in one square root.
#[inline]
fn shell(c: f64, side: f64, scale: f64) -> Option<(f64, f64)> {
    if c == 0.0 {
        return None;
    }
    if c > 0.0 {
        return Some((f64::INFINITY, f64::NEG_INFINITY));
    }
    let r = (-c).sqrt();
    let w = side * 1e-9 * (scale + r);
    Some((-r - w, r + w))
}

/// The two sets of the outer shell `ω² + c ≤ 0` with the margin `tau`
/// ([`quadratic`] with `a = 1`, `b = 0`, by [`shell`]), each one interval
/// (empty when its low end is above its high end).
#[inline]
fn shell_bracket(c: f64, tau: f64, scale: f64) -> ((f64, f64), (f64, f64)) {
    let empty = (f64::INFINITY, f64::NEG_INFINITY);
    let all = (f64::NEG_INFINITY, f64::INFINITY);
    (
        shell(c + tau, -1.0, scale).unwrap_or(empty),
        shell(c - tau, 1.0, scale).unwrap_or(all),
    )
}

/// `{ω : c − ω² ≤ 0}` (an inner shell's hole, [`le_zero`] with `a = −1`,
/// `b = 0`): everything for `c < 0`, else the two half-lines outside the
/// roots `±√c` moved by `side·1e-9·(scale + |root|)` (everything where
/// they cross); `None` (undecided) for `c = 0`.
#[inline]
fn hole(c: f64, side: f64, scale: f64) -> Option<Few> {
    if c == 0.0 {
        return None;
    }
    if c < 0.0 {
        return Some(ZSet::all());
    }
    let r = c.sqrt();
    let w = side * 1e-9 * (scale + r);
    let (lo, hi) = (-r + w, r - w);
    Some(if lo >= hi {
        ZSet::all()
    } else {
        ZSet::two((f64::NEG_INFINITY, lo), (hi, f64::INFINITY))
    })
}

/// The two sets of an inner shell `c − ω² ≤ 0` with the margin `tau`
/// ([`quadratic`] with `a = −1`, `b = 0`, by [`hole`]).
#[inline]
fn hole_bracket(c: f64, tau: f64, scale: f64) -> Bracket<3> {
    Bracket {
        inner: hole(c + tau, -1.0, scale).unwrap_or(ZSet::EMPTY),
        outer: hole(c - tau, 1.0, scale).unwrap_or_else(ZSet::all),
    }
}

/// `{ω : a ω² + b ω + c ≤ 0}` with every root moved by
/// `side·1e-9·(scale + |root|)` (side +1 widens the set, −1 narrows it);
/// `None` when the discriminant is too near zero to decide its sign.
fn le_zero(a: f64, b: f64, c: f64, side: f64, scale: f64) -> Option<Few> {
    let widen = |r: f64| side * 1e-9 * (scale + r.abs());
    if a == 0.0 {
        if b == 0.0 {
            return Some(if c <= 0.0 { ZSet::all() } else { ZSet::EMPTY });
        }
        let r = -c / b;
        return Some(if b > 0.0 {
            ZSet::one(f64::NEG_INFINITY, r + widen(r))
        } else {
            ZSet::one(r - widen(r), f64::INFINITY)
        });
    }
    let disc = b * b - 4.0 * a * c;
    if disc.abs() <= 1e-6 * (b * b + 4.0 * (a * c).abs()) || !disc.is_finite() {
        return None;
    }
    if disc < 0.0 {
        // No real root: the sign of a everywhere.
        return Some(if a > 0.0 { ZSet::EMPTY } else { ZSet::all() });
    }
    // Stable roots: q = −(b + sign(b)·√disc)/2, roots q/a and c/q (q ≠ 0,
    // since disc > 0 here).
    let sq = disc.sqrt();
    let q = -0.5 * (b + if b >= 0.0 { sq } else { -sq });
    let (x, y) = (q / a, c / q);
    let (r1, r2) = if x <= y { (x, y) } else { (y, x) };
    Some(if a > 0.0 {
        ZSet::one(r1 - widen(r1), r2 + widen(r2))
    } else {
        let (lo, hi) = (r1 + widen(r1), r2 - widen(r2));
        if lo >= hi {
            ZSet::all()
        } else {
            ZSet::two((f64::NEG_INFINITY, lo), (hi, f64::INFINITY))
        }
    })
}

/// The outcome of a run of a column's nodes ([`Evaluator::column_runs`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Run {
    /// Every node of the run fails first with this constraint (level −1),
    /// or, for [`Failure::None`], passes (level 0).
    All(Failure),
    /// Each node decided by the grid's own check
    /// ([`Evaluator::column_check`]).
    Check,
}

/// Where a run of nodes stands against one constraint's [`Bracket`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Zone {
    /// Every node fails it.
    Outside,
    /// Decided node by node.
    Undecided,
    /// Every node satisfies it.
    Inside,
}

/// Node ranges `[k0, k1)` of the nodes `(iz0 + k)·step` (`k < nz`) in a set.
struct NodeRanges {
    r: [(usize, usize); CAP],
    n: usize,
}

impl NodeRanges {
    fn of<const N: usize>(set: &ZSet<N>, iz0: i64, step: f64, nz: usize) -> Self {
        let z = |k: usize| (iz0 + k as i64) as f64 * step;
        let per_step = 1.0 / step;
        // The first node at or above `v`, the first node above `v`: from a
        // guess (v/step truncated, within a node or two of it; `as`
        // saturates), moved to the node where the grid's own z crosses v.
        let first = |v: f64, strict: bool| -> usize {
            if v == f64::NEG_INFINITY {
                return 0;
            }
            if v == f64::INFINITY {
                return nz;
            }
            let guess = ((v * per_step) as i64).saturating_sub(iz0);
            let mut k = guess.clamp(0, nz as i64) as usize;
            let below = |k: usize| if strict { z(k) <= v } else { z(k) < v };
            while k > 0 && !below(k - 1) {
                k -= 1;
            }
            while k < nz && below(k) {
                k += 1;
            }
            k
        };
        let mut out = NodeRanges {
            r: [(0, 0); CAP],
            n: 0,
        };
        for &(lo, hi) in set.intervals() {
            let (k0, k1) = (first(lo, false), first(hi, true));
            if k0 < k1 {
                out.r[out.n] = (k0, k1);
                out.n += 1;
            }
        }
        out
    }

    fn contains(&self, k: usize) -> bool {
        self.r[..self.n].iter().any(|&(a, b)| a <= k && k < b)
    }
}

/// Calls `f(zone, a, b)` for the runs `[a, b)` of `[k0, k1)` in which every
/// node has the same zone against `inner` and `outer`, in order. The usual
/// case, at most one inner range inside one outer range, directly (the
/// same runs as [`zones_general`]: the five pieces they cut, clipped).
fn zones(
    (k0, k1): (usize, usize),
    inner: &NodeRanges,
    outer: &NodeRanges,
    mut f: impl FnMut(Zone, usize, usize),
) {
    if outer.n == 1 && inner.n <= 1 {
        let (o0, o1) = outer.r[0];
        let (i0, i1) = if inner.n == 1 { inner.r[0] } else { (o0, o0) };
        if o0 <= i0 && i1 <= o1 {
            let clip = |c: usize| c.clamp(k0, k1);
            let (o0, i0, i1, o1) = (clip(o0), clip(i0), clip(i1), clip(o1));
            for (a, b, zone) in [
                (k0, o0, Zone::Outside),
                (o0, i0, Zone::Undecided),
                (i0, i1, Zone::Inside),
                (i1, o1, Zone::Undecided),
                (o1, k1, Zone::Outside),
            ] {
                if a < b {
                    f(zone, a, b);
                }
            }
            return;
        }
    }
    zones_general((k0, k1), inner, outer, f)
}

/// [`zones`] for any ranges: cut at every end, each piece's zone from its
/// first node.
fn zones_general(
    (k0, k1): (usize, usize),
    inner: &NodeRanges,
    outer: &NodeRanges,
    mut f: impl FnMut(Zone, usize, usize),
) {
    let mut cuts = [0usize; 4 * CAP + 2];
    let mut n = 0;
    cuts[n] = k0;
    n += 1;
    for &(a, b) in inner.r[..inner.n].iter().chain(&outer.r[..outer.n]) {
        for c in [a, b] {
            if c > k0 && c < k1 {
                cuts[n] = c;
                n += 1;
            }
        }
    }
    cuts[n] = k1;
    n += 1;
    let cuts = &mut cuts[..n];
    cuts.sort_unstable();
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        if a < b {
            let zone = if inner.contains(a) {
                Zone::Inside
            } else if outer.contains(a) {
                Zone::Undecided
            } else {
                Zone::Outside
            };
            f(zone, a, b);
        }
    }
}

impl Evaluator {
    /// The scale S of the column sets' margins: every length a constraint
    /// of a column involves is at most S (the grid box, the joints, lmax).
    pub(super) fn column_scale(&self) -> f64 {
        let g = &self.grid;
        let ext = [g.ix.0, g.ix.1, g.iy.0, g.iy.1, g.iz.0, g.iz.1]
            .iter()
            .map(|&i| (i as f64 * g.step).abs())
            .fold(0.0, f64::max);
        let joints = self
            .design
            .platform_joints()
            .iter()
            .map(|a| a.norm())
            .fold(0.0, f64::max);
        let (base, lmax) = match &self.model {
            PreparedModel::Stewart { base, lmax, .. } => {
                (base.iter().map(|b| b.norm()).fold(0.0, f64::max), *lmax)
            }
            PreparedModel::Guideway { .. } => (0.0, 0.0),
        };
        1.0 + 3.0 * ext + joints + base + lmax + self.diameter
    }

    /// The runs of nodes of the column at (x, y) with the one rotation
    /// `rot` (model 1), each handed to `emit(k0, k1, run)` in order of z,
    /// together covering the nodes `0..nz`: by ranges of nodes from the
    /// column's sets, [`Run::Check`] for the nodes those leave undecided
    /// (see the module documentation). `false` (nothing emitted) for
    /// model 2, or a set past [`CAP`] intervals.
    pub(super) fn column_runs(
        &self,
        (x, y): (f64, f64),
        rot: &Rot,
        scale: f64,
        nz: usize,
        mut emit: impl FnMut(usize, usize, Run),
    ) -> bool {
        let PreparedModel::Stewart {
            base,
            lmin2,
            lmax2,
            z0,
            ..
        } = &self.model
        else {
            return false;
        };
        let fail_all = |emit: &mut dyn FnMut(usize, usize, Run)| {
            if nz > 0 {
                emit(0, nz, Run::All(Failure::StrutLength));
            }
            true
        };
        // The strut vectors' horizontal parts, as the check computes them.
        let mut uvh = [(0.0, 0.0, 0.0); 6];
        for (i, q) in uvh.iter_mut().enumerate() {
            let u = x + rot.px[i] - base[i].x;
            let v = y + rot.py[i] - base[i].y;
            let h2 = u * u + v * v;
            // Outside the shell's cylinder: the check's |w|² = h² + ω² is
            // at least h² in floating point too, so every node fails a
            // strut length (exact, no margin).
            if h2 > *lmax2 {
                return fail_all(&mut emit);
            }
            *q = (u, v, h2);
        }
        let (tau1, tau2) = (1e-9 * scale, 1e-9 * scale * scale);
        // ω = z + shift, so a set in ω is one in z shifted by −shift.
        let shift = |i: usize| rot.pz[i] - base[i].z;
        // The outer shells |w_i| ≤ lmax: each set (a > 0) is empty, one
        // interval or, undecided, everything; so is their intersection,
        // found end by end.
        let (mut inner, mut outer) = (
            (f64::NEG_INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::INFINITY),
        );
        let meet =
            |acc: (f64, f64), iv: (f64, f64), d: f64| (acc.0.max(iv.0 + d), acc.1.min(iv.1 + d));
        for (i, &(_, _, h2)) in uvh.iter().enumerate() {
            let (s_in, s_out) = shell_bracket(h2 - lmax2, tau2, scale);
            inner = meet(inner, s_in, -shift(i));
            outer = meet(outer, s_out, -shift(i));
        }
        // An empty interval stays empty (its ends only move inwards).
        if outer.0 > outer.1 {
            return fail_all(&mut emit); // every node fails a strut length first
        }
        let mut lengths = Bracket::<CAP> {
            inner: ZSet::one(inner.0, inner.1),
            outer: ZSet::one(outer.0, outer.1),
        };
        // The inner shells |w_i| ≥ lmin take holes out of it.
        for (i, &(_, _, h2)) in uvh.iter().enumerate() {
            // lmin² − h² − ω² ≤ −2τ for every ω: the inner shell holds
            // along the whole column (margin ≫ rounding, as for the sets).
            if lmin2 - h2 <= -2.0 * tau2 {
                continue;
            }
            let hole = hole_bracket(lmin2 - h2, tau2, scale);
            // Nothing changes where its inner set holds the whole outer set.
            let o = lengths.outer.intervals();
            let (lo, hi) = (o[0].0 + shift(i), o[o.len() - 1].1 + shift(i));
            if hole
                .inner
                .intervals()
                .iter()
                .any(|iv| iv.0 <= lo && hi <= iv.1)
            {
                continue;
            }
            if !lengths.and_in(&hole, -shift(i)) {
                return false;
            }
            if lengths.outer.is_empty() {
                return fail_all(&mut emit);
            }
        }
        let (iz0, step) = (self.grid.iz.0, self.grid.step);
        let ranges = |b: &Bracket<CAP>| {
            (
                NodeRanges::of(&b.inner, iz0, step, nz),
                NodeRanges::of(&b.outer, iz0, step, nz),
            )
        };
        let (len_in, len_out) = ranges(&lengths);
        // No node surely passes the strut lengths: each fails them or is
        // checked, whatever the cones and the base plane.
        if len_in.n == 0 {
            zones((0, nz), &len_in, &len_out, |zl, a, b| match zl {
                Zone::Outside => emit(a, b, Run::All(Failure::StrutLength)),
                _ => emit(a, b, Run::Check),
            });
            return true;
        }
        let mut cones = Bracket::<CAP>::all();
        let c2 = self.cos_psi * self.cos_psi;
        // The z range of the nodes that surely pass the strut lengths (the
        // first and the last node of their ranges): the cone sets matter
        // only there, as every other node fails the lengths or is checked.
        // It shrinks to the hull of the cones' outer set as they are
        // added: a node outside that fails a cone whatever the others.
        let z_of = |k: usize| (iz0 + k as i64) as f64 * step;
        let mut hull = (z_of(len_in.r[0].0), z_of(len_in.r[len_in.n - 1].1 - 1));
        let convex = self.cos_psi >= 0.0;
        if self.cos_psi >= -1.0 {
            'cones: for (i, &(u, v, h2)) in uvh.iter().enumerate() {
                let shift = shift(i);
                for n in [self.axb[i], Vector3::new(rot.qx[i], rot.qy[i], rot.qz[i])] {
                    // Every node that the lengths leave fails a cone
                    // already: the other cones change nothing.
                    if hull.0 > hull.1 {
                        break 'cones;
                    }
                    let alpha = u * n.x + v * n.y;
                    let (qa, qb, qc) =
                        (c2 - n.z * n.z, -2.0 * alpha * n.z, c2 * h2 - alpha * alpha);
                    // For ψ ≤ 90° the cone's inner set, `w·n ≥ τ` and
                    // `(w·n)² ≥ |w|²·cos²ψ + τ`, is `w·n ≥ √(cos²ψ·|w|² + τ)`
                    // (an affine function of ω above a convex one), so an
                    // interval of ω. With both ends of the hull inside it (by
                    // twice the margins, far above the rounding of these few
                    // operations) the whole hull is, and the cone holds at
                    // every node that the lengths leave.
                    if convex {
                        let inside = |z: f64| {
                            let w = z + shift;
                            -n.z * w - alpha <= -2.0 * tau1 && (qa * w + qb) * w + qc <= -2.0 * tau2
                        };
                        if inside(hull.0) && inside(hull.1) {
                            continue;
                        }
                    }
                    // w·n ≥ 0, and the squared form.
                    let lin = quadratic(0.0, -n.z, -alpha, tau1, scale);
                    let cone: Option<Bracket<3>> = if self.cos_psi >= 0.0 {
                        lin.and(&quadratic(qa, qb, qc, tau2, scale))
                    } else {
                        lin.or(&quadratic(-qa, -qb, -qc, tau2, scale))
                    };
                    if !cone.is_some_and(|b| cones.and_in(&b, -shift)) {
                        return false;
                    }
                    hull = match cones.outer.intervals() {
                        [] => (f64::INFINITY, f64::NEG_INFINITY),
                        o => (hull.0.max(o[0].0), hull.1.min(o[o.len() - 1].1)),
                    };
                }
            }
        }
        let floor = (0..6)
            .map(|i| z0 + 0.5 * self.diameter - rot.pz[i])
            .fold(f64::NEG_INFINITY, f64::max);
        let plane = Bracket::<CAP> {
            inner: ZSet::one(floor + tau1, f64::INFINITY),
            outer: ZSet::one(floor - tau1, f64::INFINITY),
        };
        let (cone_in, cone_out) = ranges(&cones);
        let (plane_in, plane_out) = ranges(&plane);
        zones((0, nz), &len_in, &len_out, |zl, a, b| match zl {
            Zone::Outside => emit(a, b, Run::All(Failure::StrutLength)),
            Zone::Undecided => emit(a, b, Run::Check),
            Zone::Inside => zones((a, b), &cone_in, &cone_out, |zc, a, b| match zc {
                Zone::Outside => emit(a, b, Run::All(Failure::JointCone)),
                Zone::Undecided => emit(a, b, Run::Check),
                // The strut distances are checked node by node.
                Zone::Inside if self.diameter > 0.0 => emit(a, b, Run::Check),
                Zone::Inside => zones((a, b), &plane_in, &plane_out, |zp, a, b| match zp {
                    Zone::Outside => emit(a, b, Run::All(Failure::BaseCollision)),
                    Zone::Undecided => emit(a, b, Run::Check),
                    Zone::Inside => emit(a, b, Run::All(Failure::None)),
                }),
            }),
        });
        true
    }

    /// The grid's own check ([`Evaluator::check`], as [`Evaluator::point`]
    /// computes it) at node k of the column at (x, y) with rotation `rot`.
    pub(super) fn column_check(&self, (x, y): (f64, f64), k: usize, rot: &Rot) -> Failure {
        let t = Vector3::new(x, y, (self.grid.iz.0 + k as i64) as f64 * self.grid.step);
        let nt: [f64; 15] = if self.diameter > 0.0 {
            std::array::from_fn(|p| self.axes_sep[p].dot(&t))
        } else {
            [0.0; 15]
        };
        self.check(&t, &nt, rot)
    }

    /// Level (0 or −1) and first failure of every node of the column at
    /// (x, y) with the one rotation `rot` (model 1), written to `levels`
    /// and `failures` (length nz, which start at −1 and strut length):
    /// [`Evaluator::column_runs`], each run filled and each node of a
    /// [`Run::Check`] checked. `false` (nothing written) where
    /// `column_runs` is.
    pub(super) fn exact_column(
        &self,
        xy: (f64, f64),
        rot: &Rot,
        scale: f64,
        levels: &mut [i8],
        failures: &mut [u8],
    ) -> bool {
        self.column_runs(xy, rot, scale, levels.len(), |a, b, run| match run {
            // The arrays start so.
            Run::All(Failure::StrutLength) => {}
            Run::All(f) => {
                levels[a..b].fill(if f == Failure::None { 0 } else { -1 });
                failures[a..b].fill(f as u8);
            }
            Run::Check => {
                for k in a..b {
                    let f = self.column_check(xy, k, rot);
                    levels[k] = if f == Failure::None { 0 } else { -1 };
                    failures[k] = f as u8;
                }
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Design, JointAxis, StewartDesign, StewartParams};
    use crate::rng::SplitMix64;
    use crate::workspace::WorkspaceSettings;

    /// Table 1's layout with other limits (ψ in degrees, `None`: no cone).
    fn table1_with(lmin: f64, lmax: f64, psi_deg: Option<f64>, axis: JointAxis) -> Design {
        let (base, platform) = StewartParams::table1().joints();
        Design::Stewart(
            StewartDesign::from_joints(base, platform, lmin, lmax, psi_deg, axis).unwrap(),
        )
    }

    /// Table 1 with every joint moved by up to `b` (base) and `p` (platform).
    fn perturbed(rng: &mut SplitMix64, b: f64, p: f64, psi_deg: Option<f64>) -> Design {
        let (mut base, mut platform) = StewartParams::table1().joints();
        for i in 0..6 {
            base[i] += Vector3::new(rng.sym(b), rng.sym(b), rng.sym(b));
            platform[i] += Vector3::new(rng.sym(p), rng.sym(p), rng.sym(p));
        }
        let lmin = rng.range(40.0, 60.0);
        let lmax = lmin + rng.range(20.0, 45.0);
        let d =
            StewartDesign::from_joints(base, platform, lmin, lmax, psi_deg, JointAxis::HomeStrut);
        Design::Stewart(d.unwrap())
    }

    /// The failure counts of the nodes of a whole grid, by code.
    fn failure_counts(ev: &Evaluator) -> [u64; 7] {
        let mut n = [0u64; 7];
        let g = ev.grid();
        for ix in g.ix.0..=g.ix.1 {
            for &f in &ev.slab(ix).failures {
                n[f as usize] += 1;
            }
        }
        n
    }

    /// Compares every slab of the constant-orientation grid, exact columns
    /// against the point-by-point evaluation (every node checked), and
    /// returns the failure counts.
    fn compare_grid(design: &Design, s: &WorkspaceSettings, what: &str) -> [u64; 7] {
        let fast = Evaluator::new(design, s).unwrap();
        let model1 = matches!(design, Design::Stewart(_));
        assert_eq!(fast.exact_scale.is_some(), model1, "{what}: exact columns");
        let mut full = Evaluator::new(design, s).unwrap();
        full.prefilter = false;
        let g = fast.grid();
        for ix in g.ix.0..=g.ix.1 {
            let (a, b) = (fast.slab(ix), full.slab(ix));
            if a != b {
                let k = (0..b.levels.len())
                    .find(|&k| (a.levels[k], a.failures[k]) != (b.levels[k], b.failures[k]))
                    .unwrap_or(0);
                panic!(
                    "{what}: slab {ix}, node {k}: columns (level {}, failure {}) vs point by point ({}, {})",
                    a.levels[k], a.failures[k], b.levels[k], b.failures[k]
                );
            }
        }
        failure_counts(&fast)
    }

    /// Every constraint binds somewhere and the counts are the point-by-point
    /// ones: cones (ψ = 25°), the base plane (no cone, so the mirror image
    /// below the base reaches it), lmin (70 of 90), a strut diameter, and
    /// Table 1 itself.
    #[test]
    fn every_constraint_active_matches_point_by_point() {
        let cases: Vec<(&str, Design, f64)> = vec![
            ("table 1", Design::Stewart(StewartDesign::table1()), 0.0),
            (
                "cones",
                table1_with(50.0, 90.0, Some(25.0), JointAxis::HomeStrut),
                0.0,
            ),
            (
                "base plane",
                table1_with(50.0, 90.0, None, JointAxis::HomeStrut),
                0.0,
            ),
            (
                "lmin",
                table1_with(70.0, 90.0, Some(45.0), JointAxis::HomeStrut),
                0.0,
            ),
            (
                "vertical axes",
                table1_with(50.0, 90.0, Some(40.0), JointAxis::Vertical),
                0.0,
            ),
            (
                "ψ > 90°",
                table1_with(50.0, 90.0, Some(100.0), JointAxis::HomeStrut),
                0.0,
            ),
            (
                "strut diameter",
                Design::Stewart(StewartDesign::table1()),
                12.5,
            ),
            (
                "all, with a diameter",
                table1_with(55.0, 90.0, None, JointAxis::HomeStrut),
                12.5,
            ),
        ];
        let mut seen = [0u64; 7];
        for (what, design, d) in cases {
            let s = WorkspaceSettings {
                grid_step: 2.5,
                theta_max_deg: 0.0,
                strut_diameter: d,
                ..Default::default()
            };
            let n = compare_grid(&design, &s, what);
            assert!(n[0] > 1000, "{what}: only {} workspace nodes", n[0]);
            for c in 0..6 {
                seen[c] += n[c];
            }
        }
        // Every failure of model 1 occurs (guideway is model 2's).
        for f in [
            Failure::StrutLength,
            Failure::JointCone,
            Failure::StrutCollision,
            Failure::BaseCollision,
        ] {
            assert!(
                seen[f as usize] > 100,
                "{f:?} seen {} times",
                seen[f as usize]
            );
        }
    }

    /// Model 2 at ϑmax = 0 (the guideway column prefilter, no exact columns)
    /// counts as point by point too, with a strut diameter and without.
    #[test]
    fn model_2_matches_point_by_point() {
        use crate::geometry::GuidewayDesign;
        for d in [0.0, 2.0] {
            let s = WorkspaceSettings {
                grid_step: 3.0,
                theta_max_deg: 0.0,
                strut_diameter: d,
                ..Default::default()
            };
            let n = compare_grid(&Design::Guideway(GuidewayDesign::table2()), &s, "table 2");
            assert!(n[0] > 1000, "table 2: only {} workspace nodes", n[0]);
        }
    }

    /// Random designs (joints moved, random limits and cones) on grids of
    /// random steps: the same slabs as point by point.
    #[test]
    fn random_designs_match_point_by_point() {
        let mut rng = SplitMix64::new(29);
        for case in 0..12 {
            let psi = match case % 4 {
                0 => None,
                1 => Some(rng.range(20.0, 45.0)),
                2 => Some(rng.range(45.0, 80.0)),
                _ => Some(rng.range(90.0, 120.0)),
            };
            let design = perturbed(&mut rng, 6.0, 4.0, psi);
            let s = WorkspaceSettings {
                grid_step: rng.range(2.0, 4.0),
                theta_max_deg: 0.0,
                strut_diameter: if case % 3 == 0 {
                    rng.range(1.0, 5.0)
                } else {
                    0.0
                },
                ..Default::default()
            };
            compare_grid(&design, &s, &format!("case {case}"));
        }
    }

    /// Nodes exactly on the boundaries: integer joints and lengths on a unit
    /// grid put nodes on the shells (Pythagorean distances), on the base
    /// plane and on the cone surfaces (vertical axes, ψ = 45°).
    #[test]
    fn nodes_on_the_boundaries_match_point_by_point() {
        let base = [
            Vector3::new(12.0, 0.0, 0.0),
            Vector3::new(6.0, 10.0, 0.0),
            Vector3::new(-6.0, 10.0, 0.0),
            Vector3::new(-12.0, 0.0, 0.0),
            Vector3::new(-6.0, -10.0, 0.0),
            Vector3::new(6.0, -10.0, 0.0),
        ];
        let platform = [
            Vector3::new(4.0, 3.0, -2.0),
            Vector3::new(-1.0, 5.0, -2.0),
            Vector3::new(-5.0, 2.0, -2.0),
            Vector3::new(-4.0, -3.0, -2.0),
            Vector3::new(1.0, -5.0, -2.0),
            Vector3::new(5.0, -2.0, -2.0),
        ];
        for (lmin, lmax, psi, d) in [
            (5.0, 13.0, Some(45.0), 0.0),
            (10.0, 25.0, None, 0.0),
            (5.0, 17.0, Some(45.0), 2.0),
        ] {
            let sd =
                StewartDesign::from_joints(base, platform, lmin, lmax, psi, JointAxis::Vertical);
            let design = Design::Stewart(sd.unwrap());
            let s = WorkspaceSettings {
                grid_step: 1.0,
                theta_max_deg: 0.0,
                strut_diameter: d,
                ..Default::default()
            };
            compare_grid(&design, &s, &format!("lmax {lmax}"));
        }
    }

    /// Nodes on a boundary to the last bit: in a column, the z where the
    /// check's first failure changes is found by bisection on the check
    /// itself, and a grid is laid with a node there (step z/K), both on the
    /// last z of one result and the first of the next; every node of the
    /// column must get the check's result (a set without its margins fails
    /// this).
    #[test]
    fn nodes_at_the_last_bit_of_a_boundary_match_the_check() {
        let mut rng = SplitMix64::new(5);
        let mut edges = 0;
        for case in 0..60 {
            let psi = [None, Some(30.0), Some(45.0), Some(100.0)][case % 4];
            let design = perturbed(&mut rng, 4.0, 3.0, psi);
            let s = WorkspaceSettings {
                theta_max_deg: 0.0,
                ..Default::default()
            };
            let ev = Evaluator::new(&design, &s).unwrap();
            let rot = ev.rots[0];
            let g = ev.grid();
            let x = rng.range(0.3, 0.7) * (g.ix.1 - g.ix.0) as f64 + g.ix.0 as f64;
            let y = rng.range(0.3, 0.7) * (g.iy.1 - g.iy.0) as f64 + g.iy.0 as f64;
            let at = |z: f64| ev.check(&Vector3::new(x, y, z), &[0.0; 15], &rot);
            for iz in g.iz.0..g.iz.1 {
                let (mut lo, mut hi) = (iz as f64, iz as f64 + 1.0);
                let (flo, fhi) = (at(lo), at(hi));
                if flo == fhi {
                    continue;
                }
                // Bisect to adjacent floats with different results.
                loop {
                    let mid = 0.5 * (lo + hi);
                    if mid <= lo || mid >= hi {
                        break;
                    }
                    if at(mid) == flo {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                for edge in [lo, hi] {
                    let k = edge.round();
                    if k.abs() < 2.0 {
                        continue;
                    }
                    let t = WorkspaceSettings {
                        grid_step: edge / k,
                        ..s.clone()
                    };
                    let e = Evaluator::new(&design, &t).unwrap();
                    let (_, _, nz) = e.grid().dims();
                    let iz0 = e.grid().iz.0;
                    let mut lv = vec![-1i8; nz];
                    let mut fl = vec![Failure::StrutLength as u8; nz];
                    assert!(e.exact_column((x, y), &rot, e.exact_scale.unwrap(), &mut lv, &mut fl));
                    for kk in 0..nz {
                        let z = (iz0 + kk as i64) as f64 * e.grid().step;
                        let f = e.check(&Vector3::new(x, y, z), &[0.0; 15], &rot);
                        assert_eq!(
                            (fl[kk], lv[kk] == 0),
                            (f as u8, f == Failure::None),
                            "case {case}: node z = {z} near the edge {edge} ({flo:?} to {fhi:?})"
                        );
                    }
                    edges += 1;
                }
            }
        }
        assert!(edges > 100, "only {edges} edges");
    }

    /// Off-centre fixed orientations: for random rotations, every node of
    /// every column gets the grid's own check at that rotation.
    #[test]
    fn off_centre_orientations_match_the_check() {
        let mut rng = SplitMix64::new(41);
        for case in 0..8 {
            let psi = [None, Some(35.0), Some(50.0), Some(100.0)][case % 4];
            let design = perturbed(&mut rng, 4.0, 3.0, psi);
            let s = WorkspaceSettings {
                grid_step: 3.0,
                theta_max_deg: 0.0,
                strut_diameter: if case % 2 == 1 { 3.0 } else { 0.0 },
                ..Default::default()
            };
            let ev = Evaluator::new(&design, &s).unwrap();
            let scale = ev.exact_scale.unwrap();
            let axes = design.joint_axes();
            let g = ev.grid();
            let (_, _, nz) = g.dims();
            let mut passed = 0;
            for _ in 0..4 {
                let axis = Vector3::new(rng.sym(1.0), rng.sym(1.0), rng.sym(1.0));
                let angle = rng.range(0.0, 0.5);
                let r = nalgebra::Rotation3::from_axis_angle(
                    &nalgebra::Unit::new_normalize(axis),
                    angle,
                );
                let rot = Rot::new(
                    r.matrix(),
                    design.platform_joints(),
                    &axes.platform,
                    &ev.axes_sep,
                );
                for ix in g.ix.0..=g.ix.1 {
                    for iy in g.iy.0..=g.iy.1 {
                        let (x, y) = (ix as f64 * g.step, iy as f64 * g.step);
                        let mut lv = vec![-1i8; nz];
                        let mut fl = vec![Failure::StrutLength as u8; nz];
                        assert!(ev.exact_column((x, y), &rot, scale, &mut lv, &mut fl));
                        for k in 0..nz {
                            let t = Vector3::new(x, y, (g.iz.0 + k as i64) as f64 * g.step);
                            let nt = std::array::from_fn(|p| ev.axes_sep[p].dot(&t));
                            let f = ev.check(&t, &nt, &rot);
                            assert_eq!(
                                (fl[k], lv[k] == 0),
                                (f as u8, f == Failure::None),
                                "case {case}, rotation angle {angle}, node {t:?}"
                            );
                            passed += (f == Failure::None) as usize;
                        }
                    }
                }
            }
            assert!(passed > 100, "case {case}: {passed} passing nodes");
        }
    }

    /// The summary counted from the columns' runs without node arrays
    /// ([`crate::workspace::evaluate_summary`]) equals the one counted from
    /// the slabs' arrays ([`crate::workspace::evaluate`]): every count,
    /// first-failure count, face point and lowest point, on designs with
    /// every constraint active and random ones, with and without a strut
    /// diameter; model 2 (no runs) through the same call.
    #[test]
    fn summary_from_runs_matches_summary_from_nodes() {
        use crate::geometry::GuidewayDesign;
        use crate::workspace::{certify::KeepBoxes, evaluate, evaluate_summary, Slab};
        let mut rng = SplitMix64::new(77);
        let mut cases: Vec<(String, Design, f64)> = vec![
            (
                "table 1".into(),
                Design::Stewart(StewartDesign::table1()),
                0.0,
            ),
            (
                "base plane".into(),
                table1_with(55.0, 90.0, None, JointAxis::HomeStrut),
                0.0,
            ),
            (
                "cones, diameter".into(),
                table1_with(50.0, 90.0, Some(25.0), JointAxis::HomeStrut),
                6.0,
            ),
            (
                "table 2".into(),
                Design::Guideway(GuidewayDesign::table2()),
                0.0,
            ),
            (
                "table 2, diameter".into(),
                Design::Guideway(GuidewayDesign::table2()),
                2.0,
            ),
        ];
        for case in 0..8 {
            let psi = [None, Some(30.0), Some(60.0), Some(110.0)][case % 4];
            let d = if case % 3 == 0 {
                rng.range(1.0, 5.0)
            } else {
                0.0
            };
            cases.push((
                format!("random {case}"),
                perturbed(&mut rng, 6.0, 4.0, psi),
                d,
            ));
        }
        for (what, design, d) in cases {
            let s = WorkspaceSettings {
                grid_step: rng.range(2.0, 3.5),
                theta_max_deg: 0.0,
                strut_diameter: d,
                ..Default::default()
            };
            let ev = Evaluator::new(&design, &s).unwrap();
            assert_eq!(
                ev.tallies(),
                matches!(design, Design::Stewart(_)),
                "{what}: counted by runs"
            );
            let mut slabs = 0;
            let runs = evaluate_summary(&design, &s, KeepBoxes::None, || Ok(()), |_, _| {});
            let count = |_: &Slab| {
                slabs += 1;
                Ok(())
            };
            let nodes = evaluate(&design, &s, count, |_, _| {}).unwrap();
            assert_eq!(runs.unwrap(), nodes, "{what}");
            assert_eq!(slabs, ev.grid().dims().0, "{what}: every slab");
            assert!(nodes.counts[0] > 100, "{what}: {} nodes", nodes.counts[0]);
            assert!(nodes.face_points == 0 && nodes.lowest_point.is_some());
        }
    }

    /// Each column's tally from its runs equals the one from its node
    /// arrays (the path of a column whose sets exceed their capacity), on
    /// every column of designs with every constraint active.
    #[test]
    fn column_tallies_by_runs_match_those_by_nodes() {
        for (design, d) in [
            (table1_with(55.0, 90.0, None, JointAxis::HomeStrut), 12.5),
            (
                table1_with(50.0, 90.0, Some(25.0), JointAxis::HomeStrut),
                0.0,
            ),
            (
                table1_with(50.0, 90.0, Some(100.0), JointAxis::Vertical),
                0.0,
            ),
        ] {
            let s = WorkspaceSettings {
                grid_step: 3.0,
                theta_max_deg: 0.0,
                strut_diameter: d,
                ..Default::default()
            };
            let ev = Evaluator::new(&design, &s).unwrap();
            let scale = ev.exact_scale.unwrap();
            let g = ev.grid();
            let (_, ny, nz) = g.dims();
            let mut inside = 0;
            for ix in g.ix.0..=g.ix.1 {
                let x = ix as f64 * g.step;
                for j in 0..ny {
                    let y = (g.iy.0 + j as i64) as f64 * g.step;
                    let runs = ev.column_tally_by_runs((x, y), scale, nz).unwrap();
                    let nodes = ev.column_tally_by_nodes(x, j, nz);
                    assert_eq!(runs, nodes, "column ({x}, {y})");
                    inside += runs.inside;
                }
            }
            assert!(inside > 1000, "{inside} workspace nodes");
        }
    }

    #[test]
    fn set_operations() {
        let a = Few::two((0.0, 2.0), (5.0, 8.0));
        let b = Few::one(1.0, 6.0);
        let i: ZSet = a.intersect(&b).unwrap();
        assert_eq!(i.intervals(), &[(1.0, 2.0), (5.0, 6.0)]);
        let u: ZSet = a.union(&b).unwrap();
        assert_eq!(u.intervals(), &[(0.0, 8.0)]);
        let u: Few = a.union(&Few::one(3.0, 4.0)).unwrap();
        assert_eq!(u.intervals(), &[(0.0, 2.0), (3.0, 4.0), (5.0, 8.0)]);
        // Past the capacity.
        assert!(u.union::<3, 2>(&Few::EMPTY).is_none());
        let e: Few = a.intersect(&Few::EMPTY).unwrap();
        assert!(e.is_empty());
        // ω² − 4 ≤ 0 with no margin: [−2, 2] widened by 1e-9·(1 + 2).
        let s = le_zero(1.0, 0.0, -4.0, 1.0, 1.0).unwrap();
        let w = 3e-9;
        assert!((s.iv[0].0 + 2.0 + w).abs() < 1e-15 && (s.iv[0].1 - 2.0 - w).abs() < 1e-15);
        // −ω² + 4 ≤ 0 narrowed: two half-lines.
        let s = le_zero(-1.0, 0.0, 4.0, -1.0, 1.0).unwrap();
        assert_eq!(s.n, 2);
        assert!(s.iv[0].1 < -2.0 && s.iv[1].0 > 2.0);
        // A tangency is undecided.
        assert!(le_zero(1.0, 2.0, 1.0, 1.0, 1.0).is_none());
    }

    /// The shells' sets in closed form ([`shell_bracket`], [`hole_bracket`])
    /// are [`quadratic`]'s with `a = ±1`, `b = 0` to within a few units in
    /// the last place of their ends, on random constants of both signs,
    /// tiny ones and zero (undecided: inner empty, outer everything).
    #[test]
    fn shells_in_closed_form_match_the_quadratic() {
        let mut rng = SplitMix64::new(13);
        let near =
            |a: f64, b: f64| a == b || (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(1.0);
        let same = |a: &Few, b: &Few, what: &str| {
            assert_eq!(a.n, b.n, "{what}: {a:?} vs {b:?}");
            for (p, q) in a.intervals().iter().zip(b.intervals()) {
                assert!(near(p.0, q.0) && near(p.1, q.1), "{what}: {a:?} vs {b:?}");
            }
        };
        let (tau, scale) = (1e-9 * 400.0 * 400.0, 400.0);
        let mut cs: Vec<f64> = vec![0.0, tau, -tau, 2.0 * tau, -2.0 * tau, 1e-300, -1e-300];
        for _ in 0..2000 {
            let m = 10f64.powf(rng.range(-6.0, 4.5));
            cs.push(if rng.range(0.0, 1.0) < 0.5 { m } else { -m });
        }
        for &c in &cs {
            let q = quadratic(1.0, 0.0, c, tau, scale);
            let (i, o) = shell_bracket(c, tau, scale);
            same(&Few::one(i.0, i.1), &q.inner, &format!("shell {c}, inner"));
            same(&Few::one(o.0, o.1), &q.outer, &format!("shell {c}, outer"));
            let q = quadratic(-1.0, 0.0, c, tau, scale);
            let h = hole_bracket(c, tau, scale);
            same(&h.inner, &q.inner, &format!("hole {c}, inner"));
            same(&h.outer, &q.outer, &format!("hole {c}, outer"));
        }
        // Undecided at zero: inner empty, outer everything.
        assert_eq!(shell(0.0, 1.0, 1.0), None);
        assert!(hole(0.0, -1.0, 1.0).is_none());
    }

    /// The direct runs of [`zones`] are those of [`zones_general`], on
    /// random ranges (nested or not, one or more, empty) and spans.
    #[test]
    fn zones_match_the_general_cut() {
        let mut rng = SplitMix64::new(3);
        let mut direct = 0;
        let pick = |rng: &mut SplitMix64, most: usize| {
            let mut r = NodeRanges {
                r: [(0, 0); CAP],
                n: 0,
            };
            let mut k = 0;
            for _ in 0..(rng.range(0.0, most as f64 + 1.0) as usize).min(most) {
                let a = k + rng.range(0.0, 6.0) as usize;
                let b = a + 1 + rng.range(0.0, 8.0) as usize;
                r.r[r.n] = (a, b);
                r.n += 1;
                k = b + 1;
            }
            r
        };
        for case in 0..5000 {
            let outer = pick(&mut rng, if case % 2 == 0 { 1 } else { 3 });
            let mut inner = pick(&mut rng, if case % 3 == 0 { 2 } else { 1 });
            // Nested in most cases: the inner range inside the outer one.
            if case % 4 != 3 && outer.n == 1 && inner.n == 1 {
                let (o0, o1) = outer.r[0];
                let a = o0 + rng.range(0.0, (o1 - o0) as f64) as usize;
                let b = a + 1 + rng.range(0.0, (o1 - a - 1) as f64 + 0.99) as usize;
                inner.r[0] = (a, b.min(o1));
                direct += 1;
            }
            let k0 = rng.range(0.0, 10.0) as usize;
            let k1 = k0 + rng.range(0.0, 30.0) as usize;
            let (mut p, mut q) = (Vec::new(), Vec::new());
            zones((k0, k1), &inner, &outer, |z, a, b| p.push((z, a, b)));
            zones_general((k0, k1), &inner, &outer, |z, a, b| q.push((z, a, b)));
            assert_eq!(
                p,
                q,
                "case {case}: inner {:?}, outer {:?}, span {k0}..{k1}",
                &inner.r[..inner.n],
                &outer.r[..outer.n]
            );
        }
        assert!(direct > 500, "{direct} nested cases");
    }

    #[test]
    fn node_ranges_include_the_ends() {
        // Nodes at 0.5·k for k in −4..=5 (iz0 = −4, nz = 10).
        let r = NodeRanges::of(&Few::two((-1.0, 0.5), (1.2, 9.0)), -4, 0.5, 10);
        assert_eq!(&r.r[..r.n], &[(2, 6), (7, 10)]);
        let r = NodeRanges::of(&Few::one(f64::NEG_INFINITY, -3.0), -4, 0.5, 10);
        assert_eq!(r.n, 0);
    }
}
