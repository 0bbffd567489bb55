//! The statics figures of eight poses at once, for searches over many
//! poses (the workspace levels of `stewart workspace --statics`): the same
//! arithmetic as the one-pose path of [`super::PoseLines`], operation for
//! operation, laid out lane by lane so that the compiler turns each step
//! into one vector instruction for the eight poses.
//!
//! Items: [`LANES`], [`LanePlan`], [`Batch`].
//!
//! **Bit for bit.** Every figure is computed with the operations of the
//! one-pose path in the same order (model 1's lines as the inverse
//! kinematics builds them, the pivots and row operations of the
//! Gauss–Jordan inverse of [`crate::fk::lu::Inverse`], the sums of the
//! forces, the compliance, the deflections, the pose error's vertices and
//! the speeds), without fused multiply–adds, so each lane's figures equal,
//! bit for bit, those of [`super::PoseLines::figures_beyond`] at that pose
//! (a test compares them over random poses of every layout and input set,
//! and fails on a change of one unit in the last place). The eigenvalue
//! and the duality search of the few poses that need them run one pose at
//! a time on the same values. Row exchanges and other choices per lane are
//! bit masks, not branches.
//!
//! **Speed.** The kernel is compiled three times (AVX-512, AVX2, the
//! baseline) and the widest the processor has is chosen at run time; its
//! loops have fixed bounds (one Gauss–Jordan step per column, as a
//! constant) and call nothing outside it but the inlined vector forms
//! below, so that they stay in vector registers. The two loops the compiler vectorised across the rows
//! instead of the lanes (the pose error's vertices, the compliance) are
//! written with the x86 vector instructions in `super::lanes_x86`, the
//! same operations in the same order. About 0.45× the time of one pose at
//! a time with every figure (0.15 against 0.34 µs a pose on a quiet
//! machine; `tests::timing_of_the_lanes_against_one_pose_at_a_time`).
//!
//! A lane whose lines are singular (a zero pivot, or a condition number
//! above [`super::SINGULAR_CONDITION`]) or missing (a strut of zero
//! length) is flagged, and the caller evaluates that pose on the one-pose
//! path.

use nalgebra::{Matrix3, Vector3};

use super::figure::Figure;
use super::lines::PoseLines;
use super::speed::MM_S_PER_M_DEG_S;
use super::stiffness::{Beyond, PER_UM};
use super::worst_case::{lambda_max_sym3, worst_deflection};
use super::{StaticsInputs, ToolTwist, SINGULAR_CONDITION};
use crate::geometry::Design;
use crate::pose::Pose;

/// Poses per batch.
pub(crate) const LANES: usize = 8;

/// One value per lane.
type L = [f64; LANES];

/// A design's base and platform joints.
type Joints = ([Vector3<f64>; 6], [Vector3<f64>; 6]);

/// A 6×6 matrix per lane, `m[row][col][lane]`.
type M6 = [[L; 6]; 6];

/// Number of figures ([`Figure::ALL`]).
pub(crate) const NF: usize = Figure::ALL.len();

/// The figures of one pose over [`Figure::ALL`], NaN where not computed.
pub(crate) type Row = [f64; NF];

#[inline(always)]
fn splat(v: f64) -> L {
    [v; LANES]
}

// The helpers below loop explicitly: `std::array::from_fn` and
// `array::map` are not always inlined, and a call out of the kernel runs
// without its vector instructions.

/// `f(l)` for every lane.
#[inline(always)]
fn lanes(f: impl Fn(usize) -> f64) -> L {
    let mut out = [0.0; LANES];
    for (l, o) in out.iter_mut().enumerate() {
        *o = f(l);
    }
    out
}

/// `f(i)` for six rows.
#[inline(always)]
fn six(f: impl Fn(usize) -> L) -> [L; 6] {
    let mut out = [[0.0; LANES]; 6];
    for (i, o) in out.iter_mut().enumerate() {
        *o = f(i);
    }
    out
}

/// Column `i` of a per-lane matrix.
#[inline(always)]
fn column(m: &M6, i: usize) -> [&L; 6] {
    [&m[0][i], &m[1][i], &m[2][i], &m[3][i], &m[4][i], &m[5][i]]
}

/// What the kernel computes, from the design's inputs: the same for every
/// batch of a search.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LanePlan {
    inputs: StaticsInputs,
    twist: Option<ToolTwist>,
    /// Per [`Figure::ALL`] index: asked for.
    given: [bool; NF],
    /// Model 1's base and platform joints: its lines are built in the
    /// kernel from the poses ([`Batch::push_pose`]).
    joints: Option<Joints>,
}

/// The inputs of one batch, lane by lane (fill with [`Batch::push`] or
/// [`Batch::push_pose`]; an
/// unused lane repeats a used one).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Batch {
    /// `J`, SI.
    j: M6,
    /// Drive cosines `c_i`.
    c: [L; 6],
    /// Line stiffnesses, N/m (1 without a stiffness input).
    k: [L; 6],
    /// The payload wrench and the wrench of 1 kg (0 without a load).
    w: [L; 6],
    w_kg: [L; 6],
    /// Thresholds ([`Beyond`]): translational and rotational stiffness,
    /// process deflection and rotation.
    beyond: [L; 4],
    /// Model 1: the poses (position, rotation by rows), from which the
    /// kernel builds `J`, the line stiffnesses and the wrenches.
    t: [L; 3],
    r: [[L; 3]; 3],
    posed: bool,
    /// Lanes filled.
    used: usize,
}

impl Batch {
    /// An empty batch.
    pub(crate) fn new() -> Self {
        Self {
            j: [[splat(0.0); 6]; 6],
            c: [splat(1.0); 6],
            k: [splat(1.0); 6],
            w: [splat(0.0); 6],
            w_kg: [splat(0.0); 6],
            beyond: [splat(f64::NAN); 4],
            t: [splat(0.0); 3],
            r: [[splat(0.0); 3]; 3],
            posed: false,
            used: 0,
        }
    }

    /// Lanes filled.
    pub(crate) fn len(&self) -> usize {
        self.used
    }

    /// Whether every lane is filled.
    pub(crate) fn is_full(&self) -> bool {
        self.used == LANES
    }

    /// Empties the batch.
    pub(crate) fn clear(&mut self) {
        self.used = 0;
    }

    /// Puts a model-1 pose ([`LanePlan::builds_lines`]) in the next lane,
    /// with its thresholds; the kernel builds its lines as
    /// [`PoseLines::at`] does.
    pub(crate) fn push_pose(&mut self, pose: &Pose, beyond: &Beyond) {
        let l = self.used;
        debug_assert!(l < LANES && (l == 0 || self.posed));
        self.posed = true;
        for a in 0..3 {
            self.t[a][l] = pose.t[a];
            for b in 0..3 {
                self.r[a][b][l] = pose.r[(a, b)];
            }
        }
        self.set_beyond(l, beyond);
        self.used += 1;
    }

    fn set_beyond(&mut self, l: usize, beyond: &Beyond) {
        self.beyond[0][l] = beyond.stiffness_min_n_per_um;
        self.beyond[1][l] = beyond.stiffness_rot_min_n_m_per_urad;
        self.beyond[2][l] = beyond.deflection_process_um;
        self.beyond[3][l] = beyond.deflection_process_rot_urad;
    }

    /// Puts the unfactored `lines` of one pose in the next lane, with its
    /// thresholds.
    pub(crate) fn push(&mut self, plan: &LanePlan, lines: &PoseLines, beyond: &Beyond) {
        let l = self.used;
        debug_assert!(l < LANES);
        let j = lines.jacobian_si();
        for r in 0..6 {
            for col in 0..6 {
                self.j[r][col][l] = j[(r, col)];
            }
        }
        let c = lines.drive_cosines();
        for i in 0..6 {
            self.c[i][l] = c[i];
        }
        if let Some(k) = super::stiffness::line_stiffness(lines, &plan.inputs.actuators) {
            for i in 0..6 {
                self.k[i][l] = k[i];
            }
        }
        if let Some(load) = &plan.inputs.load {
            let (rot, metres) = (lines.rotation(), lines.metres());
            let w = super::forces::payload_wrench(load, rot, metres, load.mass_kg);
            let w_kg = super::forces::payload_wrench(load, rot, metres, 1.0);
            for i in 0..6 {
                self.w[i][l] = w[i];
                self.w_kg[i][l] = w_kg[i];
            }
        }
        self.posed = false;
        self.set_beyond(l, beyond);
        self.used += 1;
    }

    /// Fills the unused lanes with copies of lane 0.
    fn pad(&mut self) {
        for l in self.used.max(1)..LANES {
            for r in 0..6 {
                for col in 0..6 {
                    self.j[r][col][l] = self.j[r][col][0];
                }
                self.c[r][l] = self.c[r][0];
                self.k[r][l] = self.k[r][0];
                self.w[r][l] = self.w[r][0];
                self.w_kg[r][l] = self.w_kg[r][0];
            }
            for b in &mut self.beyond {
                b[l] = b[0];
            }
            for a in 0..3 {
                self.t[a][l] = self.t[a][0];
                for b in 0..3 {
                    self.r[a][b][l] = self.r[a][b][0];
                }
            }
        }
    }
}

impl LanePlan {
    /// The plan for `inputs`, a tool twist, and the figures asked for
    /// (per [`Figure::ALL`] index).
    pub(crate) fn new(
        design: &Design,
        inputs: &StaticsInputs,
        twist: Option<ToolTwist>,
        given: [bool; NF],
    ) -> Self {
        Self {
            inputs: *inputs,
            twist,
            given,
            joints: match design {
                Design::Stewart(d) => Some((d.base, d.platform)),
                Design::Guideway(_) => None,
            },
        }
    }

    /// Whether the kernel builds the lines itself ([`Batch::push_pose`]):
    /// model 1.
    pub(crate) fn builds_lines(&self) -> bool {
        self.joints.is_some()
    }

    /// The rows of the first [`Batch::len`] lanes of `batch` into `rows`;
    /// `regular[l]` false where lane `l` is singular (its row is then not
    /// written: evaluate it on the one-pose path).
    pub(crate) fn rows(&self, batch: &mut Batch, rows: &mut [Row; LANES]) -> [bool; LANES] {
        batch.pad();
        #[cfg(target_arch = "x86_64")]
        {
            if has_avx512() {
                // SAFETY: the features the function enables were detected
                // at run time.
                return unsafe { rows_avx512(self, batch, rows) };
            }
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: as above.
                return unsafe { rows_avx2(self, batch, rows) };
            }
        }
        // SAFETY: the baseline kernel needs no feature.
        unsafe { kernel::<BASELINE>(self, batch, rows) }
    }
}

/// Whether the processor has every feature [`rows_avx512`] enables.
#[cfg(target_arch = "x86_64")]
fn has_avx512() -> bool {
    std::is_x86_feature_detected!("avx512f")
        && std::is_x86_feature_detected!("avx512dq")
        && std::is_x86_feature_detected!("avx512vl")
        && std::is_x86_feature_detected!("avx2")
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2")]
unsafe fn rows_avx512(
    plan: &LanePlan,
    batch: &mut Batch,
    rows: &mut [Row; LANES],
) -> [bool; LANES] {
    // SAFETY: the caller detected the features of this function, which
    // are those `kernel::<AVX512>` needs.
    unsafe { kernel::<AVX512>(plan, batch, rows) }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rows_avx2(plan: &LanePlan, batch: &mut Batch, rows: &mut [Row; LANES]) -> [bool; LANES] {
    // SAFETY: as above, AVX2.
    unsafe { kernel::<AVX2>(plan, batch, rows) }
}

/// The instruction sets [`kernel`] is compiled for: no feature beyond the
/// target's ...
const BASELINE: u8 = 0;
/// ... AVX2 ...
#[cfg(target_arch = "x86_64")]
const AVX2: u8 = 1;
/// ... and AVX-512 (F, DQ, VL).
#[cfg(target_arch = "x86_64")]
const AVX512: u8 = 2;

/// A lane mask: all ones (true) or zero, per lane.
type Mask = [u64; LANES];

/// The mask of `f(l)`.
#[inline(always)]
fn mask(f: impl Fn(usize) -> bool) -> Mask {
    let mut out = [0u64; LANES];
    for (l, o) in out.iter_mut().enumerate() {
        *o = if f(l) { !0 } else { 0 };
    }
    out
}

/// `yes` where `m`, else `no`, bit for bit (bit operations, which the
/// compiler keeps in vector registers where a branch per lane would not).
#[inline(always)]
fn blend(m: &Mask, yes: &L, no: &L) -> L {
    lanes(|l| f64::from_bits((yes[l].to_bits() & m[l]) | (no[l].to_bits() & !m[l])))
}

/// `J⁻¹` per lane by the Gauss–Jordan elimination of
/// [`crate::fk::lu::Inverse::factor`] (tolerance 0): the same pivots, row
/// exchanges and row operations; the mask is false where a pivot is zero
/// or not finite.
#[inline(always)]
fn invert(j: &M6) -> (M6, Mask) {
    // Row i of [A | I] as `left[i]` and `right[i]`.
    let mut left = *j;
    let mut right: M6 = [[splat(0.0); 6]; 6];
    for (i, row) in right.iter_mut().enumerate() {
        row[i] = splat(1.0);
    }
    let mut ok: Mask = [!0; LANES];
    // One step per column, each with its column as a constant, so that
    // every loop has fixed bounds.
    step::<0>(&mut left, &mut right, &mut ok);
    step::<1>(&mut left, &mut right, &mut ok);
    step::<2>(&mut left, &mut right, &mut ok);
    step::<3>(&mut left, &mut right, &mut ok);
    step::<4>(&mut left, &mut right, &mut ok);
    step::<5>(&mut left, &mut right, &mut ok);
    (right, ok)
}

/// Step `K` of [`invert`]. Column `K` of the left half is dead once the
/// step has used it, so the step works on the columns right of `K` only;
/// the values it leaves are those of the one-pose elimination.
#[inline(always)]
fn step<const K: usize>(left: &mut M6, right: &mut M6, ok: &mut Mask) {
    let k = K;
    // The pivot: the first largest |a_ik|, i ≥ k (a later row only if
    // larger), per lane.
    let mut p = splat(k as f64);
    let mut best: L = lanes(|l| left[k][k][l].abs());
    for (i, row) in left.iter().enumerate().skip(k + 1) {
        let v = lanes(|l| row[k][l].abs());
        let gt = mask(|l| v[l] > best[l]);
        best = blend(&gt, &v, &best);
        p = blend(&gt, &splat(i as f64), &p);
    }
    let good = mask(|l| (best[l] < f64::INFINITY) & (best[l] > 0.0));
    for l in 0..LANES {
        ok[l] &= good[l];
    }
    // The pivot row, exchanged into row k, divided by the pivot.
    let (mut pl, mut pr) = (left[k], right[k]);
    let mut at = [[0u64; LANES]; 6];
    for i in k + 1..6 {
        at[i] = mask(|l| p[l] == i as f64);
        for c in k..6 {
            pl[c] = blend(&at[i], &left[i][c], &pl[c]);
        }
        for c in 0..6 {
            pr[c] = blend(&at[i], &right[i][c], &pr[c]);
        }
    }
    let inv: L = lanes(|l| 1.0 / pl[k][l]);
    for c in k + 1..6 {
        pl[c] = lanes(|l| pl[c][l] * inv[l]);
    }
    for c in 0..6 {
        pr[c] = lanes(|l| pr[c][l] * inv[l]);
    }
    // Every other row, the old row k where the pivot came from, minus
    // its multiple of the pivot row.
    let (old_l, old_r) = (left[k], right[k]);
    for i in 0..6 {
        if i == k {
            continue;
        }
        let (mut rl, mut rr) = (left[i], right[i]);
        if i > k {
            for c in k..6 {
                rl[c] = blend(&at[i], &old_l[c], &rl[c]);
            }
            for c in 0..6 {
                rr[c] = blend(&at[i], &old_r[c], &rr[c]);
            }
        }
        let m = rl[k];
        for c in k + 1..6 {
            rl[c] = lanes(|l| rl[c][l] - m[l] * pl[c][l]);
        }
        for c in 0..6 {
            rr[c] = lanes(|l| rr[c][l] - m[l] * pr[c][l]);
        }
        left[i] = rl;
        right[i] = rr;
    }
    left[k] = pl;
    right[k] = pr;
}

/// `‖m‖₁` per lane: the largest column sum of magnitudes.
#[inline(always)]
fn norm1(m: &M6) -> L {
    let mut out = splat(0.0);
    for c in 0..6 {
        let mut s = splat(0.0);
        for row in m {
            for l in 0..LANES {
                s[l] += row[c][l].abs();
            }
        }
        for l in 0..LANES {
            out[l] = out[l].max(s[l]);
        }
    }
    out
}

/// `√((a² + b²) + c²)` per lane.
#[inline(always)]
fn norm3(a: &L, b: &L, c: &L) -> L {
    lanes(|l| (a[l] * a[l] + b[l] * b[l] + c[l] * c[l]).sqrt())
}

/// `Σ_i x_i y_i` per lane, summed in order.
#[inline(always)]
fn dot6(x: [&L; 6], y: &[L; 6]) -> L {
    let mut s = splat(0.0);
    for i in 0..6 {
        for l in 0..LANES {
            s[l] += x[i][l] * y[i][l];
        }
    }
    s
}

/// `R v` per lane, row by row: `(R_a0 v_0 + R_a1 v_1) + R_a2 v_2`.
#[inline(always)]
fn rotate(r: &[[L; 3]; 3], v: &Vector3<f64>) -> [L; 3] {
    let mut out = [splat(0.0); 3];
    for (a, o) in out.iter_mut().enumerate() {
        *o = lanes(|l| r[a][0][l] * v[0] + r[a][1][l] * v[1] + r[a][2][l] * v[2]);
    }
    out
}

/// Model 1's lines from the poses of `b`, as [`PoseLines::at`] builds
/// them with [`crate::ik::ik`]: `A_i = t + R p_i`, `u_i = (A_i − B_i) / l_i`,
/// the moment `(R p_i · metres) × u_i`; with the line stiffnesses and the
/// payload wrenches of [`Batch::push`]. The mask is false where a length
/// is zero or a value not finite (no lines: the caller's one-pose path).
#[inline(always)]
fn build_lines(plan: &LanePlan, (base, platform): &Joints, b: &mut Batch) -> Mask {
    let metres = plan.inputs.unit.metres();
    let mut good: Mask = [!0; LANES];
    let mut length_m = [splat(0.0); 6];
    for i in 0..6 {
        let rp = rotate(&b.r, &platform[i]);
        let w: [L; 3] = [
            lanes(|l| b.t[0][l] + rp[0][l] - base[i][0]),
            lanes(|l| b.t[1][l] + rp[1][l] - base[i][1]),
            lanes(|l| b.t[2][l] + rp[2][l] - base[i][2]),
        ];
        let len = norm3(&w[0], &w[1], &w[2]);
        let u: [L; 3] = [
            lanes(|l| w[0][l] / len[l]),
            lanes(|l| w[1][l] / len[l]),
            lanes(|l| w[2][l] / len[l]),
        ];
        let arm: [L; 3] = [
            lanes(|l| rp[0][l] * metres),
            lanes(|l| rp[1][l] * metres),
            lanes(|l| rp[2][l] * metres),
        ];
        let moment: [L; 3] = [
            lanes(|l| arm[1][l] * u[2][l] - arm[2][l] * u[1][l]),
            lanes(|l| arm[2][l] * u[0][l] - arm[0][l] * u[2][l]),
            lanes(|l| arm[0][l] * u[1][l] - arm[1][l] * u[0][l]),
        ];
        b.j[i][..3].copy_from_slice(&u);
        b.j[i][3..].copy_from_slice(&moment);
        length_m[i] = lanes(|l| len[l] * metres);
        // A positive finite length and finite lines (`|x| < ∞`, false for
        // NaN), without a branch per lane.
        for x in [
            &len, &u[0], &u[1], &u[2], &moment[0], &moment[1], &moment[2],
        ] {
            let fine = mask(|l| x[l].abs() < f64::INFINITY);
            for l in 0..LANES {
                good[l] &= fine[l];
            }
        }
        let positive = mask(|l| len[l] > 0.0);
        for l in 0..LANES {
            good[l] &= positive[l];
        }
        b.c[i] = splat(1.0);
    }
    // super::stiffness::line_stiffness with c = 1.
    let act = &plan.inputs.actuators;
    if act.stiffness_n_per_um.is_some() || act.ea_n.is_some() {
        // The drive's compliance, the same for every lane and line.
        let drive = act
            .stiffness_n_per_um
            .map_or(0.0, |k| 1.0 * 1.0 / (k * PER_UM));
        for i in 0..6 {
            b.k[i] = lanes(|l| {
                let strut = act.ea_n.map_or(0.0, |ea| length_m[i][l] / ea);
                1.0 / (drive + strut)
            });
        }
    }
    // super::forces::payload_wrench: (m g, (R com · metres) × m g).
    if let Some(load) = &plan.inputs.load {
        let rc = rotate(&b.r, &load.com);
        let arm: [L; 3] = [
            lanes(|l| rc[0][l] * metres),
            lanes(|l| rc[1][l] * metres),
            lanes(|l| rc[2][l] * metres),
        ];
        for (wrench, mass) in [(&mut b.w, load.mass_kg), (&mut b.w_kg, 1.0)] {
            let f = load.gravity_m_s2 * mass;
            wrench[0] = splat(f.x);
            wrench[1] = splat(f.y);
            wrench[2] = splat(f.z);
            wrench[3] = lanes(|l| arm[1][l] * f.z - arm[2][l] * f.y);
            wrench[4] = lanes(|l| arm[2][l] * f.x - arm[0][l] * f.z);
            wrench[5] = lanes(|l| arm[0][l] * f.y - arm[1][l] * f.x);
        }
    }
    good
}

/// The figures of every lane (see the module docs).
///
/// # Safety
/// With `ISA` other than [`BASELINE`] the kernel runs the vector
/// instructions of that set (`pose_error_sizes`, `compliance`): call it
/// only where they were detected (`rows_avx512`, `rows_avx2`).
#[inline(always)]
unsafe fn kernel<const ISA: u8>(
    plan: &LanePlan,
    batch: &mut Batch,
    rows: &mut [Row; LANES],
) -> [bool; LANES] {
    let act = &plan.inputs.actuators;
    let mut assembled: Mask = [!0; LANES];
    if let (true, Some(joints)) = (batch.posed, &plan.joints) {
        assembled = build_lines(plan, joints, batch);
    }
    let b = &*batch;
    let (g, ok) = invert(&b.j);
    let kappa: L = {
        let (nj, ng) = (norm1(&b.j), norm1(&g));
        lanes(|l| nj[l] * ng[l])
    };
    let mut regular = [false; LANES];
    for l in 0..LANES {
        regular[l] = ok[l] != 0 && assembled[l] != 0 && kappa[l] <= SINGULAR_CONDITION;
    }
    for row in rows.iter_mut() {
        *row = [f64::NAN; NF];
    }
    let set = |rows: &mut [Row; LANES], f: Figure, v: &L| {
        if plan.given[f as usize] {
            for l in 0..LANES {
                rows[l][f as usize] = v[l];
            }
        }
    };
    let absc: [L; 6] = six(|i| lanes(|l| b.c[i][l].abs()));

    // Speeds (super::speed::speeds): the row sizes of J over |c|.
    if plan.given[Figure::StrutSpeedMax as usize]
        || plan.given[Figure::ToolSpeedMax as usize]
        || plan.given[Figure::ToolRateMax as usize]
    {
        // |a| / |c| with 0 / 0 = 0 (super::speed::speeds).
        let ratio = |a: &L, c: &L| {
            let q: L = lanes(|l| a[l] / c[l]);
            blend(&mask(|l| a[l] == 0.0), &splat(0.0), &q)
        };
        // 0 · ∞ is 0: no motion needs no speed (Speeds::actuator_worst_mm_s).
        let term = |size: f64, gain: &L| -> L {
            if size == 0.0 {
                splat(0.0)
            } else {
                lanes(|l| size * gain[l])
            }
        };
        let mut gv = splat(0.0);
        let mut gw = splat(0.0);
        let mut worst = splat(0.0);
        for i in 0..6 {
            let lin = norm3(&b.j[i][0], &b.j[i][1], &b.j[i][2]);
            let ang = norm3(&b.j[i][3], &b.j[i][4], &b.j[i][5]);
            let v = ratio(&lin, &absc[i]);
            let w = ratio(&ang, &absc[i]);
            let w = lanes(|l| w[l] * MM_S_PER_M_DEG_S);
            for l in 0..LANES {
                gv[l] = gv[l].max(v[l]);
                gw[l] = gw[l].max(w[l]);
            }
            if let Some(t) = &plan.twist {
                let (tv, tw) = (term(t.speed_mm_s, &v), term(t.rate_deg_s, &w));
                for l in 0..LANES {
                    worst[l] = worst[l].max(tv[l] + tw[l]);
                }
            }
        }
        set(rows, Figure::StrutSpeedMax, &worst);
        if let Some(s) = act.max_speed_mm_s {
            set(rows, Figure::ToolSpeedMax, &lanes(|l| s / gv[l]));
            set(rows, Figure::ToolRateMax, &lanes(|l| s / gw[l]));
        }
    }

    // Forces (super::forces::forces): column i of G is [a_i, b_i].
    if let Some(load) = &plan.inputs.load {
        let mut max = splat(0.0);
        let mut worst_max = splat(0.0);
        let mut mass = splat(f64::INFINITY);
        let mut zero: Mask = [0; LANES];
        for i in 0..6 {
            let col = column(&g, i);
            let a = norm3(col[0], col[1], col[2]);
            let bb = norm3(col[3], col[4], col[5]);
            let tau = dot6(col, &b.w);
            let process: L = lanes(|l| load.force_n * a[l] + load.moment_n_m * bb[l]);
            for l in 0..LANES {
                let actuator = b.c[i][l] * tau[l];
                let strut_worst = tau[l].abs() + process[l];
                max[l] = max[l].max(actuator.abs());
                worst_max[l] = worst_max[l].max(absc[i][l] * strut_worst);
            }
            if let Some(limit) = act.max_force_n {
                // super::forces::load_capacity, one actuator at a time: 0
                // once some room is negative (or NaN).
                let tau_kg = dot6(col, &b.w_kg);
                let per_kg: L = lanes(|l| (b.c[i][l] * tau_kg[l]).abs());
                let room: L = lanes(|l| limit - process[l] * absc[i][l]);
                let none = mask(|l| room[l].is_nan() | (room[l] < 0.0));
                for l in 0..LANES {
                    zero[l] |= none[l];
                }
                let fits: L = lanes(|l| mass[l].min(room[l] / per_kg[l]));
                mass = blend(&mask(|l| per_kg[l] > 0.0), &fits, &mass);
            }
        }
        set(rows, Figure::ForceMax, &max);
        set(rows, Figure::ForceWorstMax, &worst_max);
        if act.max_force_n.is_some() {
            set(rows, Figure::PayloadMax, &blend(&zero, &splat(0.0), &mass));
        }
    }

    // Stiffness and deflections (super::stiffness): C = G diag(1/k) Gᵀ.
    if act.stiffness_n_per_um.is_some() || act.ea_n.is_some() {
        // SAFETY: the caller's (`kernel`'s contract).
        let c = unsafe { compliance::<ISA>(&g, &b.k) };
        let block = |l: usize, r0: usize, c0: usize| -> Matrix3<f64> {
            Matrix3::from_fn(|i, k| c[r0 + i][c0 + k][l])
        };
        // super::stiffness::smallest_stiffness per lane.
        for (fig, at, bi) in [
            (Figure::StiffnessMin, 0usize, 0usize),
            (Figure::StiffnessRotMin, 3, 1),
        ] {
            if !plan.given[fig as usize] {
                continue;
            }
            // The smaller of the largest Gershgorin row sum and the trace
            // bounds λmax from above, with a margin for the eigenvalue's
            // rounding (super::stiffness::smallest_stiffness).
            let row = |i: usize| -> L {
                lanes(|l| {
                    c[at + i][at][l].abs() + c[at + i][at + 1][l].abs() + c[at + i][at + 2][l].abs()
                })
            };
            let (r0, r1, r2) = (row(0), row(1), row(2));
            let low: L = lanes(|l| {
                let trace = c[at][at][l] + c[at + 1][at + 1][l] + c[at + 2][at + 2][l];
                1.0 / (r0[l].max(r1[l]).max(r2[l]).min(trace) * (1.0 + 1e-12)) / PER_UM
            });
            for l in 0..LANES {
                rows[l][fig as usize] = f64::NAN;
                // Exact unless the bound proves it no lower than the
                // threshold (a NaN threshold proves nothing).
                let skip = low[l] >= b.beyond[bi][l];
                if regular[l] && !skip {
                    rows[l][fig as usize] = 1.0 / lambda_max_sym3(&block(l, at, at)) / PER_UM;
                }
            }
        }
        if let Some(load) = &plan.inputs.load {
            // super::stiffness::deflection_beyond.
            let d: [L; 6] = six(|r| {
                let row = [&c[r][0], &c[r][1], &c[r][2], &c[r][3], &c[r][4], &c[r][5]];
                let v = dot6(row, &b.w);
                lanes(|l| v[l] * PER_UM)
            });
            set(rows, Figure::Deflection, &norm3(&d[0], &d[1], &d[2]));
            set(rows, Figure::DeflectionRot, &norm3(&d[3], &d[4], &d[5]));
            let (f, m) = (load.force_n, load.moment_n_m);
            for (fig, r0, bi) in [
                (Figure::DeflectionProcess, 0usize, 2usize),
                (Figure::DeflectionProcessRot, 3, 3),
            ] {
                if !plan.given[fig as usize] {
                    continue;
                }
                // The Frobenius norms of the blocks A = C[r0.., 0..3] and
                // B = C[r0.., 3..6], column by column.
                let frob = |c0: usize, l: usize| {
                    let col = |k: usize| {
                        let (x, y, z) =
                            (c[r0][c0 + k][l], c[r0 + 1][c0 + k][l], c[r0 + 2][c0 + k][l]);
                        x * x + y * y + z * z
                    };
                    (col(0) + col(1) + col(2)).sqrt()
                };
                let bound: L =
                    lanes(|l| (f * frob(0, l) + m * frob(3, l)) * PER_UM * (1.0 + 1e-12));
                for l in 0..LANES {
                    rows[l][fig as usize] = f64::NAN;
                    let skip = bound[l] <= b.beyond[bi][l];
                    if regular[l] && !skip {
                        rows[l][fig as usize] =
                            worst_deflection(&block(l, r0, 0), &block(l, r0, 3), f, m) * PER_UM;
                    }
                }
            }
        }
    }

    // Pose error (super::accuracy::pose_error): the 32 vertices in Gray-code
    // order.
    if let Some(r) = act.resolution_um {
        // SAFETY: as above.
        let (t2, r2) = unsafe { pose_error_sizes::<ISA>(&g, &b.c, r) };
        set(rows, Figure::PoseError, &lanes(|l| t2[l].sqrt()));
        set(rows, Figure::PoseErrorRot, &lanes(|l| r2[l].sqrt()));
    }
    regular
}

/// The pose error's largest squared translational and rotational sizes
/// per lane (super::accuracy::pose_error): the columns `g_j c_j r`, from
/// their sum the 32 vertices in Gray-code order (vertex k flips the sign
/// of column `trailing_zeros(k) + 1`). With the vector instructions of
/// `ISA` where there are some ([`super::lanes_x86`]: the same operations
/// in the same order).
///
/// # Safety
/// As [`kernel`]: the features of `ISA` must have been detected.
#[inline(always)]
unsafe fn pose_error_sizes<const ISA: u8>(g: &M6, c: &[L; 6], r: f64) -> (L, L) {
    #[cfg(target_arch = "x86_64")]
    {
        if ISA == AVX512 {
            // SAFETY: the caller detected AVX-512 (this function's contract).
            return unsafe { super::lanes_x86::pose_error_avx512(g, c, r) };
        }
        if ISA == AVX2 {
            // SAFETY: as above, AVX2.
            return unsafe { super::lanes_x86::pose_error_avx2(g, c, r) };
        }
    }
    let mut cols: [[L; 6]; 6] = [[splat(0.0); 6]; 6];
    for (jc, col) in cols.iter_mut().enumerate() {
        let s: L = lanes(|l| c[jc][l] * r);
        *col = six(|row| lanes(|l| g[row][jc][l] * s[l]));
    }
    let mut v: [L; 6] = six(|row| {
        let mut s = splat(0.0);
        for col in &cols {
            for l in 0..LANES {
                s[l] += col[row][l];
            }
        }
        s
    });
    let mut t2 = splat(0.0);
    let mut r2 = splat(0.0);
    for k in 0..32u32 {
        if k > 0 {
            let (jc, f) = gray_step(k);
            for row in 0..6 {
                for l in 0..LANES {
                    v[row][l] -= cols[jc][row][l] * f;
                }
            }
        }
        for l in 0..LANES {
            t2[l] = t2[l].max(v[0][l] * v[0][l] + v[1][l] * v[1][l] + v[2][l] * v[2][l]);
            r2[l] = r2[l].max(v[3][l] * v[3][l] + v[4][l] * v[4][l] + v[5][l] * v[5][l]);
        }
    }
    (t2, r2)
}

/// Vertex `k`'s step of the pose error's Gray-code walk (1 ≤ k < 32): the
/// column whose sign flips, `trailing_zeros(k) + 1`, and the factor `2 s`
/// of `v -= 2 s col`, `s` its sign before the flip (+1 on its first,
/// third, … flip, −1 on its second, fourth, …).
#[inline(always)]
pub(super) fn gray_step(k: u32) -> (usize, f64) {
    let jc = (k.trailing_zeros() + 1) as usize;
    (jc, if (k >> jc) & 1 == 0 { 2.0 } else { -2.0 })
}

/// The compliance `C = (G diag(1/k)) Gᵀ` per lane (super::stiffness),
/// each entry summed over the lines in order, the lower triangle
/// mirrored; with the vector instructions of `ISA` where there are some.
///
/// # Safety
/// As [`kernel`].
#[inline(always)]
unsafe fn compliance<const ISA: u8>(g: &M6, k: &[L; 6]) -> M6 {
    #[cfg(target_arch = "x86_64")]
    {
        if ISA == AVX512 {
            // SAFETY: the caller detected AVX-512 (this function's contract).
            return unsafe { super::lanes_x86::compliance_avx512(g, k) };
        }
        if ISA == AVX2 {
            // SAFETY: as above.
            return unsafe { super::lanes_x86::compliance_avx2(g, k) };
        }
    }
    let mut gk: M6 = [[splat(0.0); 6]; 6];
    for r in 0..6 {
        gk[r] = six(|i| lanes(|l| g[r][i][l] / k[i][l]));
    }
    let mut c: M6 = [[splat(0.0); 6]; 6];
    for a in 0..6 {
        for bcol in a..6 {
            let mut s = splat(0.0);
            for i in 0..6 {
                for l in 0..LANES {
                    s[l] += gk[a][i][l] * g[bcol][i][l];
                }
            }
            c[a][bcol] = s;
            c[bcol][a] = s;
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::statics::test_support::{cases, full_inputs, near_home, UNIT};

    /// The one-pose path's row: [`PoseLines::at`], its figures with the
    /// thresholds, [`Figure::value`].
    fn one_pose_row(
        design: &Design,
        pose: &Pose,
        inputs: &StaticsInputs,
        twist: Option<&ToolTwist>,
        given: &[bool; NF],
        beyond: &Beyond,
    ) -> Option<Row> {
        let lines = PoseLines::at(design, pose, inputs.unit)?;
        if !lines.is_regular() {
            return None;
        }
        let pf = lines.figures_beyond(inputs, beyond);
        let mut row = [f64::NAN; NF];
        for (i, f) in Figure::ALL.into_iter().enumerate() {
            if given[i] {
                row[i] = f.value(&pf, twist).unwrap_or(f64::NAN);
            }
        }
        Some(row)
    }

    /// The vector forms of the pose error and the compliance equal the
    /// portable loops bit for bit (NaN where they give NaN) on values that
    /// differ per lane, with zeros of both signs, infinities and NaN among
    /// them; on every instruction set the processor has.
    #[test]
    fn vector_loops_equal_the_portable_ones() {
        let mut rng = crate::rng::SplitMix64::new(5);
        let specials = [
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1e-300,
        ];
        let same = |a: f64, b: f64| (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits();
        let mut compared = 0;
        for round in 0..400 {
            let mut value = |l: usize| {
                // Rounds ≥ 200 put a special value in some lanes.
                if round >= 200 && rng.range(0.0, 1.0) < 0.05 {
                    specials[(rng.range(0.0, 6.0) as usize).min(5)]
                } else {
                    rng.sym(2.0) * (1.0 + l as f64)
                }
            };
            let mut g: M6 = [[splat(0.0); 6]; 6];
            let (mut c, mut k) = ([splat(0.0); 6], [splat(0.0); 6]);
            for l in 0..LANES {
                for row in g.iter_mut() {
                    for x in row.iter_mut() {
                        x[l] = value(l);
                    }
                }
                for i in 0..6 {
                    c[i][l] = value(l);
                    k[i][l] = value(l).abs() + 0.5;
                }
            }
            let r = 0.5 + round as f64 / 400.0;
            // SAFETY: the baseline forms need no feature.
            let want = unsafe {
                (
                    pose_error_sizes::<BASELINE>(&g, &c, r),
                    compliance::<BASELINE>(&g, &k),
                )
            };
            let mut got = Vec::new();
            #[cfg(target_arch = "x86_64")]
            {
                if std::is_x86_feature_detected!("avx2") {
                    // SAFETY: the feature was detected.
                    got.push(unsafe {
                        (
                            pose_error_sizes::<AVX2>(&g, &c, r),
                            compliance::<AVX2>(&g, &k),
                        )
                    });
                }
                if has_avx512() {
                    // SAFETY: as above.
                    got.push(unsafe {
                        (
                            pose_error_sizes::<AVX512>(&g, &c, r),
                            compliance::<AVX512>(&g, &k),
                        )
                    });
                }
            }
            for ((t2, r2), cm) in &got {
                for l in 0..LANES {
                    assert!(
                        same(t2[l], want.0 .0[l]),
                        "round {round} lane {l}: {} against {}",
                        t2[l],
                        want.0 .0[l]
                    );
                    assert!(same(r2[l], want.0 .1[l]), "round {round} lane {l}");
                    for a in 0..6 {
                        for b in 0..6 {
                            assert!(
                                same(cm[a][b][l], want.1[a][b][l]),
                                "round {round} C[{a}][{b}] lane {l}"
                            );
                        }
                    }
                    compared += 1;
                }
            }
        }
        println!("{compared} lanes compared");
    }

    /// Every lane's row equals the one-pose path's, bit for bit: every
    /// layout of both models, poses near home and far from it (some
    /// beyond the strokes, where the lines still exist), four input sets
    /// (a stiff actuator, `EA/l`, no process loads, a twist), and
    /// thresholds that are NaN, that skip and that do not; batches of
    /// every length; every kernel the processor can run (the baseline
    /// one always).
    #[test]
    fn lanes_give_the_one_pose_rows_bit_for_bit() {
        let mut rng = crate::rng::SplitMix64::new(71);
        let twist = ToolTwist {
            speed_mm_s: 10.0,
            rate_deg_s: 5.0,
        };
        let mut elastic = full_inputs();
        elastic.actuators.stiffness_n_per_um = None;
        elastic.actuators.ea_n = Some(3e6);
        let mut no_process = full_inputs();
        if let Some(load) = no_process.load.as_mut() {
            load.force_n = 0.0;
            load.moment_n_m = 0.0;
            load.com = Vector3::new(3.0, -2.0, 20.0);
        }
        let mut compared = 0;
        let mut singular = 0;
        for (name, design) in cases() {
            for (inputs, tw) in [
                (full_inputs(), None),
                (elastic, Some(twist)),
                (no_process, Some(twist)),
                (StaticsInputs::default(), Some(twist)),
            ] {
                let given = Figure::ALL.map(|f| f.available(&inputs, tw.is_some()));
                let plan = LanePlan::new(&design, &inputs, tw, given);
                let mut batch = Batch::new();
                let mut rows = [[0.0; NF]; LANES];
                for round in 0..24 {
                    batch.clear();
                    let n = 1 + round % LANES;
                    let mut poses = Vec::new();
                    for _ in 0..n {
                        let mut pose = near_home(&design, &mut rng);
                        if round % 3 == 0 {
                            pose.t += Vector3::new(rng.sym(30.0), rng.sym(30.0), rng.sym(20.0));
                        }
                        // Thresholds: none, always skipping, or near the values.
                        let beyond = match (rng.range(0.0, 3.0) as usize).min(2) {
                            0 => Beyond::NONE,
                            1 => Beyond {
                                stiffness_min_n_per_um: 0.0,
                                stiffness_rot_min_n_m_per_urad: 0.0,
                                deflection_process_um: f64::INFINITY,
                                deflection_process_rot_urad: f64::INFINITY,
                                cartesian: false,
                            },
                            _ => Beyond {
                                stiffness_min_n_per_um: rng.range(5.0, 30.0),
                                stiffness_rot_min_n_m_per_urad: rng.range(0.005, 0.03),
                                deflection_process_um: rng.range(5.0, 30.0),
                                deflection_process_rot_urad: rng.range(200.0, 900.0),
                                cartesian: false,
                            },
                        };
                        if plan.builds_lines() {
                            batch.push_pose(&pose, &beyond);
                        } else {
                            match PoseLines::unfactored(&design, &pose, inputs.unit) {
                                Some(lines) => batch.push(&plan, &lines, &beyond),
                                None => continue,
                            }
                        }
                        poses.push((pose, beyond));
                    }
                    if poses.is_empty() {
                        continue;
                    }
                    // Every kernel this processor can run, each against
                    // the one-pose path.
                    batch.pad();
                    let mut kernels = vec![{
                        let mut b = batch;
                        // SAFETY: the baseline kernel needs no feature.
                        let regular = unsafe { kernel::<BASELINE>(&plan, &mut b, &mut rows) };
                        (regular, rows)
                    }];
                    #[cfg(target_arch = "x86_64")]
                    {
                        if std::is_x86_feature_detected!("avx2") {
                            let mut b = batch;
                            // SAFETY: the feature was detected.
                            let regular = unsafe { rows_avx2(&plan, &mut b, &mut rows) };
                            kernels.push((regular, rows));
                        }
                        if has_avx512() {
                            let mut b = batch;
                            // SAFETY: as above.
                            let regular = unsafe { rows_avx512(&plan, &mut b, &mut rows) };
                            kernels.push((regular, rows));
                        }
                    }
                    let widest = plan.rows(&mut batch, &mut rows);
                    assert_eq!(widest, kernels.last().unwrap().0);
                    for (regular, rows) in &kernels {
                        for (l, (pose, beyond)) in poses.iter().enumerate() {
                            let want =
                                one_pose_row(&design, pose, &inputs, tw.as_ref(), &given, beyond);
                            assert_eq!(regular[l], want.is_some(), "{name} lane {l}");
                            let Some(want) = want else {
                                singular += 1;
                                continue;
                            };
                            for i in 0..NF {
                                let (g, w) = (rows[l][i], want[i]);
                                assert!(
                                    g.to_bits() == w.to_bits() || (g.is_nan() && w.is_nan()),
                                    "{name} lane {l} {:?}: {g:e} vs {w:e}",
                                    Figure::ALL[i]
                                );
                            }
                            compared += 1;
                        }
                    }
                }
            }
        }
        assert!(compared > 1000, "{compared}");
        let _ = singular;
    }

    /// Time per pose of the kernel (its inverse included) against the
    /// one-pose figures of lines already factorised, the best of 30 runs
    /// over 4096 poses near home, every figure and then each group alone,
    /// with thresholds that skip every eigenvalue and duality search. By
    /// hand: `cargo test --release --lib statics::lanes::tests::timing --
    /// --ignored --nocapture`.
    #[test]
    #[ignore = "timing, run by hand"]
    fn timing_of_the_lanes_against_one_pose_at_a_time() {
        use std::hint::black_box;
        use std::time::Instant;
        let mut rng = crate::rng::SplitMix64::new(59);
        let inputs = full_inputs();
        let given = Figure::ALL.map(|f| f.available(&inputs, false));
        let (_, design) = cases().into_iter().next().unwrap();
        let plan = LanePlan::new(&design, &inputs, None, given);
        let n = 4096;
        let lines: Vec<PoseLines> = (0..n)
            .map(|_| PoseLines::at(&design, &near_home(&design, &mut rng), UNIT).unwrap())
            .collect();
        // Thresholds that skip every eigenvalue and duality search.
        let none = Beyond {
            stiffness_min_n_per_um: 0.0,
            stiffness_rot_min_n_m_per_urad: 0.0,
            deflection_process_um: f64::INFINITY,
            deflection_process_rot_urad: f64::INFINITY,
            cartesian: false,
        };
        let mut batches = Vec::new();
        for c in lines.chunks(LANES) {
            let mut b = Batch::new();
            for l in c {
                b.push(&plan, l, &none);
            }
            batches.push(b);
        }
        let mut rows = [[0.0; NF]; LANES];
        let best = |f: &mut dyn FnMut()| {
            (0..30)
                .map(|_| {
                    let s = Instant::now();
                    f();
                    s.elapsed().as_secs_f64() / n as f64 * 1e9
                })
                .fold(f64::INFINITY, f64::min)
        };
        let lanes = best(&mut || {
            for b in batches.iter_mut() {
                black_box(plan.rows(black_box(b), &mut rows));
            }
        });
        let one = best(&mut || {
            for l in &lines {
                black_box(l.figures_beyond(black_box(&inputs), &none));
            }
        });
        println!(
            "lanes {lanes:.1} ns/pose (with the inverse), one at a time {one:.1} ns/pose (without)"
        );
        let groups: [(&str, &[Figure]); 5] = [
            ("none", &[]),
            ("speeds", &[Figure::ToolSpeedMax, Figure::ToolRateMax]),
            (
                "forces",
                &[Figure::ForceMax, Figure::ForceWorstMax, Figure::PayloadMax],
            ),
            (
                "stiffness",
                &[
                    Figure::StiffnessMin,
                    Figure::StiffnessRotMin,
                    Figure::Deflection,
                    Figure::DeflectionRot,
                    Figure::DeflectionProcess,
                    Figure::DeflectionProcessRot,
                ],
            ),
            ("pose error", &[Figure::PoseError, Figure::PoseErrorRot]),
        ];
        for (name, figs) in groups {
            let mut inp = inputs;
            if !figs.contains(&Figure::ToolSpeedMax) {
                inp.actuators.max_speed_mm_s = None;
            }
            if !figs.contains(&Figure::ForceMax) && !figs.contains(&Figure::Deflection) {
                inp.load = None;
            }
            if !figs.contains(&Figure::ForceMax) {
                inp.actuators.max_force_n = None;
            }
            if !figs.contains(&Figure::StiffnessMin) {
                inp.actuators.stiffness_n_per_um = None;
            }
            if !figs.contains(&Figure::PoseError) {
                inp.actuators.resolution_um = None;
            }
            let given = Figure::ALL.map(|f| f.available(&inp, false));
            let plan = LanePlan::new(&design, &inp, None, given);
            let t = best(&mut || {
                for b in batches.iter_mut() {
                    black_box(plan.rows(black_box(b), &mut rows));
                }
            });
            println!("  {name}: {t:.1} ns/pose");
        }
    }
}
