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
//! **Speed.** The kernel is written once over the vector operations of
//! [`super::lane_ops::LaneOps`] and compiled for each instruction set:
//! AVX-512 (eight lanes in one register) and AVX2 (four) from
//! `super::lanes_x86`, and a portable form (two); the widest the processor
//! has is chosen once per plan. Each operation is one instruction on
//! every lane at once, so the inverse's row operations, the norms and the
//! dot products stay along the lanes (left to itself the compiler
//! vectorised some loops across the six rows instead, with gathers). Its
//! matrices are filled in place, not copied. The smallest stiffnesses and
//! the worst process deflections first try the cheap bounds of
//! [`super::bounds`] and then, where those do not skip, the tight ones.
//! About 0.3–0.4× the time of one pose at a time with every figure
//! (`tests::timing_of_the_lanes_against_one_pose_at_a_time`).
//!
//! A lane whose lines are singular (a zero pivot, or a condition number
//! above [`super::SINGULAR_CONDITION`]) or missing (a strut of zero
//! length) is flagged, and the caller evaluates that pose on the one-pose
//! path.

use nalgebra::{Matrix3, Vector3};

use super::bounds::{
    process_ceiling, process_ceiling_cheap, stiffness_floor, stiffness_floor_cheap, M3,
};
use super::figure::Figure;
use super::lane_ops::{LaneOps, Portable, L};
#[cfg(target_arch = "x86_64")]
use super::lanes_x86::{Avx2, Avx512};
use super::lines::PoseLines;
use super::speed::MM_S_PER_M_DEG_S;
use super::stiffness::{Beyond, PER_UM};
use super::worst_case::{lambda_max_sym3, worst_deflection};
use super::{StaticsInputs, ToolTwist, SINGULAR_CONDITION};
use crate::geometry::Design;
use crate::pose::Pose;

/// Poses per batch.
pub(crate) const LANES: usize = 8;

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
    /// The instruction set the batches run with.
    isa: Isa,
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

/// The instruction set a plan's batches run with: the widest the
/// processor has, detected once.
#[derive(Debug, Clone, Copy)]
enum Isa {
    #[cfg(target_arch = "x86_64")]
    Avx512(Avx512),
    #[cfg(target_arch = "x86_64")]
    Avx2(Avx2),
    Portable,
}

impl Isa {
    fn widest() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if let Some(s) = Avx512::new() {
                return Isa::Avx512(s);
            }
            if let Some(s) = Avx2::new() {
                return Isa::Avx2(s);
            }
        }
        Isa::Portable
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
            isa: Isa::widest(),
        }
    }

    /// Whether the kernel builds the lines itself ([`Batch::push_pose`]):
    /// model 1.
    pub(crate) fn builds_lines(&self) -> bool {
        self.joints.is_some()
    }

    /// The rows of the first [`Batch::len`] lanes of `batch` into `rows`;
    /// `regular[l]` false where lane `l` is singular (its row is then of
    /// no use: evaluate it on the one-pose path).
    pub(crate) fn rows(&self, batch: &mut Batch, rows: &mut [Row; LANES]) -> [bool; LANES] {
        batch.pad();
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `s` exists only where its features were detected,
            // and they are those the function enables.
            Isa::Avx512(s) => unsafe { rows_avx512(s, self, batch, rows) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above.
            Isa::Avx2(s) => unsafe { rows_avx2(s, self, batch, rows) },
            Isa::Portable => kernel(Portable, self, batch, rows),
        }
    }
}

/// [`kernel`] compiled with AVX-512, so that each of its operations is one
/// instruction.
///
/// # Safety
/// The processor must have the features enabled (`s` proves it).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2")]
unsafe fn rows_avx512(
    s: Avx512,
    plan: &LanePlan,
    batch: &Batch,
    rows: &mut [Row; LANES],
) -> [bool; LANES] {
    kernel(s, plan, batch, rows)
}

/// [`kernel`] compiled with AVX2.
///
/// # Safety
/// As [`rows_avx512`], AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rows_avx2(
    s: Avx2,
    plan: &LanePlan,
    batch: &Batch,
    rows: &mut [Row; LANES],
) -> [bool; LANES] {
    kernel(s, plan, batch, rows)
}

/// A 6×6 matrix, `W` lanes per entry.
type Mv<S> = [[<S as LaneOps>::V; 6]; 6];

/// Six values, `W` lanes each.
type Sv<S> = [<S as LaneOps>::V; 6];

/// What the vector part of the kernel leaves for the rest, per lane.
struct Out {
    /// Per [`Figure::ALL`] index (NaN where not computed here).
    fig: [L; NF],
    /// Lanes that are regular (bit per lane).
    regular: u32,
    /// Per [`crate::statics::Beyond`] threshold: the lanes whose figure
    /// must be computed exactly (regular, and the bound does not skip).
    exact: [u32; 4],
    /// The compliance, when the stiffness figures are asked for.
    c: M6,
}

/// The figures of every lane (see the module docs): the vector part
/// ([`chunk`]) `S::W` lanes at a time, then the eigenvalues and duality
/// searches that the bounds do not skip, one lane at a time.
#[inline(always)]
fn kernel<S: LaneOps>(
    s: S,
    plan: &LanePlan,
    batch: &Batch,
    rows: &mut [Row; LANES],
) -> [bool; LANES] {
    let mut out = Out {
        fig: [splat(f64::NAN); NF],
        regular: 0,
        exact: [0; 4],
        c: [[splat(0.0); 6]; 6],
    };
    let (zero, one) = (s.splat(0.0), s.splat(1.0));
    let mut work = Work::<S> {
        lines: Lines {
            j: [[zero; 6]; 6],
            c: [one; 6],
            k: [one; 6],
            w: [zero; 6],
            w_kg: [zero; 6],
            fine: s.eq(zero, zero),
        },
        g: [[zero; 6]; 6],
        cm: [[zero; 6]; 6],
    };
    let mut at = 0;
    while at < LANES {
        chunk(s, plan, batch, at, &mut out, &mut work);
        at += S::W;
    }
    per_lane(plan, &out, rows)
}

/// The rows from [`Out`], with the eigenvalues of the stiffness figures
/// and the duality searches of the worst process deflections where
/// [`Out::exact`] asks for them; the regular lanes.
fn per_lane(plan: &LanePlan, out: &Out, rows: &mut [Row; LANES]) -> [bool; LANES] {
    let c = &out.c;
    let block = |l: usize, r0: usize, c0: usize| -> Matrix3<f64> {
        Matrix3::from_fn(|i, k| c[r0 + i][c0 + k][l])
    };
    let mut regular = [false; LANES];
    for (l, row) in rows.iter_mut().enumerate() {
        for (f, v) in row.iter_mut().enumerate() {
            *v = if plan.given[f] {
                out.fig[f][l]
            } else {
                f64::NAN
            };
        }
        regular[l] = out.regular >> l & 1 == 1;
    }
    // super::stiffness::smallest_stiffness.
    for (fig, at, bi) in [
        (Figure::StiffnessMin, 0usize, 0usize),
        (Figure::StiffnessRotMin, 3, 1),
    ] {
        if plan.given[fig as usize] {
            for (l, row) in rows.iter_mut().enumerate() {
                if out.exact[bi] >> l & 1 == 1 {
                    row[fig as usize] = 1.0 / lambda_max_sym3(&block(l, at, at)) / PER_UM;
                }
            }
        }
    }
    // super::stiffness::deflection_beyond.
    if let Some(load) = &plan.inputs.load {
        for (fig, r0, bi) in [
            (Figure::DeflectionProcess, 0usize, 2usize),
            (Figure::DeflectionProcessRot, 3, 3),
        ] {
            if plan.given[fig as usize] {
                for (l, row) in rows.iter_mut().enumerate() {
                    if out.exact[bi] >> l & 1 == 1 {
                        row[fig as usize] = worst_deflection(
                            &block(l, r0, 0),
                            &block(l, r0, 3),
                            load.force_n,
                            load.moment_n_m,
                        ) * PER_UM;
                    }
                }
            }
        }
    }
    regular
}

/// A pose's lines and what goes with them, `W` lanes at a time.
struct Lines<S: LaneOps> {
    /// `J`, SI.
    j: Mv<S>,
    /// Drive cosines `c_i`.
    c: Sv<S>,
    /// Line stiffnesses (1 without a stiffness input).
    k: Sv<S>,
    /// The payload wrench and the wrench of 1 kg (0 without a load).
    w: Sv<S>,
    w_kg: Sv<S>,
    /// Lanes with lines: positive lengths and finite values.
    fine: S::K,
}

/// The kernel's matrices for `W` lanes, in one place (filled and
/// overwritten in place, never copied).
struct Work<S: LaneOps> {
    /// The lines; the inverse eliminates their `J`.
    lines: Lines<S>,
    /// `G = J⁻¹`.
    g: Mv<S>,
    /// The compliance.
    cm: Mv<S>,
}

/// The lines of lanes `at..at + W` of `b`: given ([`Batch::push`]) or,
/// for model 1, built from the poses ([`build_lines`]).
#[inline(always)]
fn lines_of<S: LaneOps>(s: S, plan: &LanePlan, b: &Batch, at: usize, out: &mut Lines<S>) {
    if let (true, Some(joints)) = (b.posed, &plan.joints) {
        return build_lines(s, plan, joints, b, at, out);
    }
    let six = |out: &mut Sv<S>, x: &[L; 6]| {
        for (o, x) in out.iter_mut().zip(x) {
            *o = s.ld(x, at);
        }
    };
    for (row, src) in out.j.iter_mut().zip(&b.j) {
        six(row, src);
    }
    six(&mut out.c, &b.c);
    six(&mut out.k, &b.k);
    six(&mut out.w, &b.w);
    six(&mut out.w_kg, &b.w_kg);
    let zero = s.splat(0.0);
    out.fine = s.eq(zero, zero);
}

/// `√((a² + b²) + c²)`.
#[inline(always)]
fn norm3<S: LaneOps>(s: S, a: S::V, b: S::V, c: S::V) -> S::V {
    s.sqrt(s.add(s.add(s.mul(a, a), s.mul(b, b)), s.mul(c, c)))
}

/// `Σ_i x_i y_i`, summed in order from 0.
#[inline(always)]
fn dot6<S: LaneOps>(s: S, x: [S::V; 6], y: &Sv<S>) -> S::V {
    let mut sum = s.splat(0.0);
    for i in 0..6 {
        sum = s.add(sum, s.mul(x[i], y[i]));
    }
    sum
}

/// `R v`, row by row: `(R_a0 v_0 + R_a1 v_1) + R_a2 v_2`.
#[inline(always)]
fn rotate<S: LaneOps>(s: S, r: &[[S::V; 3]; 3], v: &Vector3<f64>) -> [S::V; 3] {
    let mut out = [s.splat(0.0); 3];
    for (o, ra) in out.iter_mut().zip(r) {
        let (v0, v1, v2) = (s.splat(v[0]), s.splat(v[1]), s.splat(v[2]));
        *o = s.add(s.add(s.mul(ra[0], v0), s.mul(ra[1], v1)), s.mul(ra[2], v2));
    }
    out
}

/// Model 1's lines from the poses of `b`, as [`PoseLines::at`] builds
/// them with [`crate::ik::ik`]: `A_i = t + R p_i`, `u_i = (A_i − B_i) / l_i`,
/// the moment `(R p_i · metres) × u_i`; with the line stiffnesses of
/// [`super::stiffness::line_stiffness`] and the payload wrenches of
/// [`super::forces::payload_wrench`]. [`Lines::fine`] is false where a
/// length is zero or a value not finite (no lines: the caller's one-pose
/// path).
#[inline(always)]
fn build_lines<S: LaneOps>(
    s: S,
    plan: &LanePlan,
    (base, platform): &Joints,
    b: &Batch,
    at: usize,
    out: &mut Lines<S>,
) {
    let metres = s.splat(plan.inputs.unit.metres());
    let (zero, one, inf) = (s.splat(0.0), s.splat(1.0), s.splat(f64::INFINITY));
    let t = [s.ld(&b.t[0], at), s.ld(&b.t[1], at), s.ld(&b.t[2], at)];
    let mut r = [[zero; 3]; 3];
    for (ra, src) in r.iter_mut().zip(&b.r) {
        *ra = [s.ld(&src[0], at), s.ld(&src[1], at), s.ld(&src[2], at)];
    }
    let mut fine = s.eq(zero, zero);
    let mut length_m = [zero; 6];
    for i in 0..6 {
        let rp = rotate(s, &r, &platform[i]);
        let mut w = [zero; 3];
        for (a, x) in w.iter_mut().enumerate() {
            *x = s.sub(s.add(t[a], rp[a]), s.splat(base[i][a]));
        }
        let len = norm3(s, w[0], w[1], w[2]);
        let u = [s.div(w[0], len), s.div(w[1], len), s.div(w[2], len)];
        let arm = [
            s.mul(rp[0], metres),
            s.mul(rp[1], metres),
            s.mul(rp[2], metres),
        ];
        let moment = [
            s.sub(s.mul(arm[1], u[2]), s.mul(arm[2], u[1])),
            s.sub(s.mul(arm[2], u[0]), s.mul(arm[0], u[2])),
            s.sub(s.mul(arm[0], u[1]), s.mul(arm[1], u[0])),
        ];
        out.j[i] = [u[0], u[1], u[2], moment[0], moment[1], moment[2]];
        length_m[i] = s.mul(len, metres);
        // A positive finite length and finite lines (`|x| < ∞`, false for
        // NaN).
        for x in [len, u[0], u[1], u[2], moment[0], moment[1], moment[2]] {
            fine = s.and(fine, s.lt(s.abs(x), inf));
        }
        fine = s.and(fine, s.gt(len, zero));
    }
    // super::stiffness::line_stiffness with c = 1.
    let act = &plan.inputs.actuators;
    if act.stiffness_n_per_um.is_some() || act.ea_n.is_some() {
        // The drive's compliance, the same for every lane and line.
        let drive = s.splat(
            act.stiffness_n_per_um
                .map_or(0.0, |k| 1.0 * 1.0 / (k * PER_UM)),
        );
        for (ki, len) in out.k.iter_mut().zip(length_m) {
            let strut = act.ea_n.map_or(zero, |ea| s.div(len, s.splat(ea)));
            *ki = s.div(one, s.add(drive, strut));
        }
    }
    // super::forces::payload_wrench: (m g, (R com · metres) × m g).
    if let Some(load) = &plan.inputs.load {
        let rc = rotate(s, &r, &load.com);
        let arm = [
            s.mul(rc[0], metres),
            s.mul(rc[1], metres),
            s.mul(rc[2], metres),
        ];
        for (wrench, mass) in [(&mut out.w, load.mass_kg), (&mut out.w_kg, 1.0)] {
            let f = load.gravity_m_s2 * mass;
            let (fx, fy, fz) = (s.splat(f.x), s.splat(f.y), s.splat(f.z));
            *wrench = [
                fx,
                fy,
                fz,
                s.sub(s.mul(arm[1], fz), s.mul(arm[2], fy)),
                s.sub(s.mul(arm[2], fx), s.mul(arm[0], fz)),
                s.sub(s.mul(arm[0], fy), s.mul(arm[1], fx)),
            ];
        }
    }
    out.c = [one; 6];
    out.fine = fine;
}

/// `right = J⁻¹` from `left = J` (eliminated) by the Gauss–Jordan elimination of
/// [`crate::fk::lu::Inverse::factor`] (tolerance 0): the same pivots, row
/// exchanges and row operations; the mask is false where a pivot is zero
/// or not finite.
#[inline(always)]
fn invert<S: LaneOps>(s: S, left: &mut Mv<S>, right: &mut Mv<S>) -> S::K {
    let (zero, one) = (s.splat(0.0), s.splat(1.0));
    // Row i of [A | I] as `left[i]` and `right[i]`.
    for (i, row) in right.iter_mut().enumerate() {
        for (c, x) in row.iter_mut().enumerate() {
            *x = if c == i { one } else { zero };
        }
    }
    let mut ok = s.eq(zero, zero);
    // One step per column, each with its column as a constant, so that
    // every loop has fixed bounds.
    step::<S, 0>(s, left, right, &mut ok);
    step::<S, 1>(s, left, right, &mut ok);
    step::<S, 2>(s, left, right, &mut ok);
    step::<S, 3>(s, left, right, &mut ok);
    step::<S, 4>(s, left, right, &mut ok);
    step::<S, 5>(s, left, right, &mut ok);
    ok
}

/// Step `K` of [`invert`]. Column `K` of the left half is dead once the
/// step has used it, so the step works on the columns right of `K` only;
/// the values it leaves are those of the one-pose elimination.
#[inline(always)]
fn step<S: LaneOps, const K: usize>(s: S, left: &mut Mv<S>, right: &mut Mv<S>, ok: &mut S::K) {
    // The pivot: the first largest |a_ik|, i ≥ k (a later row only if
    // larger), per lane.
    let mut p = s.splat(K as f64);
    let mut best = s.abs(left[K][K]);
    for (i, row) in left.iter().enumerate().skip(K + 1) {
        let v = s.abs(row[K]);
        let gt = s.gt(v, best);
        best = s.sel(gt, v, best);
        p = s.sel(gt, s.splat(i as f64), p);
    }
    let good = s.and(s.lt(best, s.splat(f64::INFINITY)), s.gt(best, s.splat(0.0)));
    *ok = s.and(*ok, good);
    // The pivot row, exchanged into row k, divided by the pivot.
    let from = |i: usize| s.eq(p, s.splat(i as f64));
    let (mut pl, mut pr) = (left[K], right[K]);
    for i in K + 1..6 {
        let m = from(i);
        for c in K..6 {
            pl[c] = s.sel(m, left[i][c], pl[c]);
        }
        for c in 0..6 {
            pr[c] = s.sel(m, right[i][c], pr[c]);
        }
    }
    let inv = s.div(s.splat(1.0), pl[K]);
    for x in &mut pl[K + 1..] {
        *x = s.mul(*x, inv);
    }
    for x in &mut pr {
        *x = s.mul(*x, inv);
    }
    // Every other row, the old row k where the pivot came from, minus
    // its multiple of the pivot row.
    let (old_l, old_r) = (left[K], right[K]);
    for i in 0..6 {
        if i == K {
            continue;
        }
        let (mut rl, mut rr) = (left[i], right[i]);
        if i > K {
            let m = from(i);
            for c in K..6 {
                rl[c] = s.sel(m, old_l[c], rl[c]);
            }
            for c in 0..6 {
                rr[c] = s.sel(m, old_r[c], rr[c]);
            }
        }
        let m = rl[K];
        for c in K + 1..6 {
            rl[c] = s.sub(rl[c], s.mul(m, pl[c]));
        }
        for c in 0..6 {
            rr[c] = s.sub(rr[c], s.mul(m, pr[c]));
        }
        left[i] = rl;
        right[i] = rr;
    }
    left[K] = pl;
    right[K] = pr;
}

/// `‖m‖₁`: the largest column sum of magnitudes, each summed in row order.
#[inline(always)]
fn norm1<S: LaneOps>(s: S, m: &Mv<S>) -> S::V {
    let mut out = s.splat(0.0);
    for c in 0..6 {
        let mut sum = s.splat(0.0);
        for row in m {
            sum = s.add(sum, s.abs(row[c]));
        }
        out = s.max(sum, out);
    }
    out
}

/// The vector part of the kernel for lanes `at..at + W`: the lines, the
/// inverse `G = J⁻¹`, the condition number, and every figure but the
/// eigenvalues and duality searches (their bounds decide which lanes
/// need those), into `out`.
#[inline(always)]
fn chunk<S: LaneOps>(
    s: S,
    plan: &LanePlan,
    b: &Batch,
    at: usize,
    out: &mut Out,
    work: &mut Work<S>,
) {
    let act = &plan.inputs.actuators;
    let zero = s.splat(0.0);
    let mut put = |f: Figure, v: S::V| {
        if plan.given[f as usize] {
            s.st(&mut out.fig[f as usize], at, v);
        }
    };
    lines_of(s, plan, b, at, &mut work.lines);
    let Work { lines, g, cm } = work;
    let c = &lines.c;
    let norm_j = norm1(s, &lines.j);
    let mut absc = [zero; 6];
    for (a, x) in absc.iter_mut().zip(c) {
        *a = s.abs(*x);
    }

    // Speeds (super::speed::speeds): the row sizes of J over |c|.
    if plan.given[Figure::StrutSpeedMax as usize]
        || plan.given[Figure::ToolSpeedMax as usize]
        || plan.given[Figure::ToolRateMax as usize]
    {
        // |a| / |c| with 0 / 0 = 0 (super::speed::speeds).
        let ratio = |a: S::V, c: S::V| s.sel(s.eq(a, zero), zero, s.div(a, c));
        // 0 · ∞ is 0: no motion needs no speed (Speeds::actuator_worst_mm_s).
        let term = |size: f64, gain: S::V| {
            if size == 0.0 {
                zero
            } else {
                s.mul(s.splat(size), gain)
            }
        };
        let (mut gv, mut gw, mut worst) = (zero, zero, zero);
        for i in 0..6 {
            let j = &lines.j;
            let lin = norm3(s, j[i][0], j[i][1], j[i][2]);
            let ang = norm3(s, j[i][3], j[i][4], j[i][5]);
            let v = ratio(lin, absc[i]);
            let w = s.mul(ratio(ang, absc[i]), s.splat(MM_S_PER_M_DEG_S));
            gv = s.max(v, gv);
            gw = s.max(w, gw);
            if let Some(t) = &plan.twist {
                worst = s.max(s.add(term(t.speed_mm_s, v), term(t.rate_deg_s, w)), worst);
            }
        }
        put(Figure::StrutSpeedMax, worst);
        if let Some(speed) = act.max_speed_mm_s {
            put(Figure::ToolSpeedMax, s.div(s.splat(speed), gv));
            put(Figure::ToolRateMax, s.div(s.splat(speed), gw));
        }
    }

    // The inverse (J is not needed after it), the condition number.
    let ok = invert(s, &mut lines.j, g);
    let g = &*g;
    let kappa = s.mul(norm_j, norm1(s, g));
    let regular = s.and(
        s.and(ok, lines.fine),
        s.le(kappa, s.splat(SINGULAR_CONDITION)),
    );
    out.regular |= s.bits(regular) << at;
    let column = |i: usize| [g[0][i], g[1][i], g[2][i], g[3][i], g[4][i], g[5][i]];

    // Forces (super::forces::forces): column i of G is [a_i, b_i].
    if let Some(load) = &plan.inputs.load {
        let (force, moment) = (s.splat(load.force_n), s.splat(load.moment_n_m));
        let (mut max, mut worst_max) = (zero, zero);
        let mut mass = s.splat(f64::INFINITY);
        let mut none = s.not(s.eq(zero, zero));
        for i in 0..6 {
            let col = column(i);
            let a = norm3(s, col[0], col[1], col[2]);
            let bb = norm3(s, col[3], col[4], col[5]);
            let tau = dot6(s, col, &lines.w);
            let process = s.add(s.mul(force, a), s.mul(moment, bb));
            let actuator = s.mul(c[i], tau);
            let strut_worst = s.add(s.abs(tau), process);
            max = s.max(s.abs(actuator), max);
            worst_max = s.max(s.mul(absc[i], strut_worst), worst_max);
            if let Some(limit) = act.max_force_n {
                // super::forces::load_capacity, one actuator at a time: 0
                // once some room is negative (or NaN).
                let per_kg = s.abs(s.mul(c[i], dot6(s, col, &lines.w_kg)));
                let room = s.sub(s.splat(limit), s.mul(process, absc[i]));
                none = s.or(none, s.not(s.ge(room, zero)));
                let fits = s.min(s.div(room, per_kg), mass);
                mass = s.sel(s.gt(per_kg, zero), fits, mass);
            }
        }
        put(Figure::ForceMax, max);
        put(Figure::ForceWorstMax, worst_max);
        if act.max_force_n.is_some() {
            put(Figure::PayloadMax, s.sel(none, zero, mass));
        }
    }

    // Stiffness and deflections (super::stiffness): C = G diag(1/k) Gᵀ.
    if act.stiffness_n_per_um.is_some() || act.ea_n.is_some() {
        compliance(s, g, &lines.k, cm);
        let cm = &*cm;
        for (row, src) in out.c.iter_mut().zip(cm) {
            for (x, v) in row.iter_mut().zip(src) {
                s.st(x, at, *v);
            }
        }
        let beyond = |bi: usize| s.ld(&b.beyond[bi], at);
        let block = |r0: usize, c0: usize| -> M3<S> {
            let mut m = [[zero; 3]; 3];
            for (i, row) in m.iter_mut().enumerate() {
                row.copy_from_slice(&cm[r0 + i][c0..c0 + 3]);
            }
            m
        };
        // super::stiffness::smallest_stiffness: exact unless the bound
        // proves it no lower than the threshold (a NaN threshold proves
        // nothing).
        for (fig, a, bi) in [
            (Figure::StiffnessMin, 0usize, 0usize),
            (Figure::StiffnessRotMin, 3, 1),
        ] {
            if plan.given[fig as usize] {
                let c3 = block(a, a);
                let bar = beyond(bi);
                let mut skip = s.ge(stiffness_floor_cheap(s, &c3), bar);
                // The tight bound only where the cheap one does not skip
                // and there is a threshold (not NaN) to beat.
                if s.bits(s.and(s.and(regular, s.not(skip)), s.eq(bar, bar))) != 0 {
                    skip = s.or(skip, s.ge(stiffness_floor(s, &c3), bar));
                }
                out.exact[bi] |= s.bits(s.and(regular, s.not(skip))) << at;
            }
        }
        if let Some(load) = &plan.inputs.load {
            // super::stiffness::deflection_beyond.
            let per_um = s.splat(PER_UM);
            let mut d = [zero; 6];
            for (x, row) in d.iter_mut().zip(cm) {
                *x = s.mul(dot6(s, *row, &lines.w), per_um);
            }
            put(Figure::Deflection, norm3(s, d[0], d[1], d[2]));
            put(Figure::DeflectionRot, norm3(s, d[3], d[4], d[5]));
            for (fig, r0, bi) in [
                (Figure::DeflectionProcess, 0usize, 2usize),
                (Figure::DeflectionProcessRot, 3, 3),
            ] {
                if plan.given[fig as usize] {
                    let (a, bb) = (block(r0, 0), block(r0, 3));
                    let (f, m) = (load.force_n, load.moment_n_m);
                    let bar = beyond(bi);
                    let mut skip = s.le(process_ceiling_cheap(s, &a, &bb, f, m), bar);
                    if s.bits(s.and(s.and(regular, s.not(skip)), s.eq(bar, bar))) != 0 {
                        skip = s.or(skip, s.le(process_ceiling(s, &a, &bb, f, m), bar));
                    }
                    out.exact[bi] |= s.bits(s.and(regular, s.not(skip))) << at;
                }
            }
        }
    }

    // Pose error (super::accuracy::pose_error).
    if let Some(r) = act.resolution_um {
        let (t2, r2) = pose_error_sizes(s, g, c, r);
        put(Figure::PoseError, s.sqrt(t2));
        put(Figure::PoseErrorRot, s.sqrt(r2));
    }
}

/// The pose error's largest squared translational and rotational sizes
/// (super::accuracy::pose_error): the columns `g_j c_j r`, from their sum
/// the 32 vertices in Gray-code order (vertex k flips the sign of column
/// `trailing_zeros(k) + 1`).
#[inline(always)]
fn pose_error_sizes<S: LaneOps>(s: S, g: &Mv<S>, c: &Sv<S>, r: f64) -> (S::V, S::V) {
    let zero = s.splat(0.0);
    let mut cols = [[zero; 6]; 6];
    for (jc, col) in cols.iter_mut().enumerate() {
        let f = s.mul(c[jc], s.splat(r));
        for (row, x) in col.iter_mut().enumerate() {
            *x = s.mul(g[row][jc], f);
        }
    }
    let mut v = [zero; 6];
    for (row, x) in v.iter_mut().enumerate() {
        let mut sum = zero;
        for col in &cols {
            sum = s.add(sum, col[row]);
        }
        *x = sum;
    }
    let (mut t2, mut r2) = (zero, zero);
    for k in 0..32u32 {
        if k > 0 {
            let (jc, f) = gray_step(k);
            let f = s.splat(f);
            for (x, col) in v.iter_mut().zip(&cols[jc]) {
                *x = s.sub(*x, s.mul(*col, f));
            }
        }
        // Sums of squares: never −0; NaN keeps the worst so far.
        let sq = |a: S::V, b: S::V, c: S::V| s.add(s.add(s.mul(a, a), s.mul(b, b)), s.mul(c, c));
        t2 = s.max(sq(v[0], v[1], v[2]), t2);
        r2 = s.max(sq(v[3], v[4], v[5]), r2);
    }
    (t2, r2)
}

/// Vertex `k`'s step of the pose error's Gray-code walk (1 ≤ k < 32): the
/// column whose sign flips, `trailing_zeros(k) + 1`, and the factor `2 s`
/// of `v -= 2 s col`, `s` its sign before the flip (+1 on its first,
/// third, … flip, −1 on its second, fourth, …).
#[inline(always)]
fn gray_step(k: u32) -> (usize, f64) {
    let jc = (k.trailing_zeros() + 1) as usize;
    (jc, if (k >> jc) & 1 == 0 { 2.0 } else { -2.0 })
}

/// The compliance `C = (G diag(1/k)) Gᵀ` (super::stiffness), each entry
/// summed over the lines in order from 0, the lower triangle mirrored.
#[inline(always)]
fn compliance<S: LaneOps>(s: S, g: &Mv<S>, k: &Sv<S>, c: &mut Mv<S>) {
    let zero = s.splat(0.0);
    let mut gk = [[zero; 6]; 6];
    for (row, src) in gk.iter_mut().zip(g) {
        for i in 0..6 {
            row[i] = s.div(src[i], k[i]);
        }
    }
    for a in 0..6 {
        for bc in a..6 {
            let mut sum = zero;
            for i in 0..6 {
                sum = s.add(sum, s.mul(gk[a][i], g[bc][i]));
            }
            c[a][bc] = sum;
            c[bc][a] = sum;
        }
    }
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

    /// Every kernel this processor can run, on `batch` (padded): its
    /// regular lanes and rows, the portable one first.
    fn every_kernel(plan: &LanePlan, batch: &Batch) -> Vec<([bool; LANES], [Row; LANES])> {
        let mut b = *batch;
        b.pad();
        let mut rows = [[0.0; NF]; LANES];
        let mut out = vec![(kernel(Portable, plan, &b, &mut rows), rows)];
        #[cfg(target_arch = "x86_64")]
        {
            if let Some(s) = Avx2::new() {
                // SAFETY: `s` proves the feature.
                let regular = unsafe { rows_avx2(s, plan, &b, &mut rows) };
                out.push((regular, rows));
            }
            if let Some(s) = Avx512::new() {
                // SAFETY: as above.
                let regular = unsafe { rows_avx512(s, plan, &b, &mut rows) };
                out.push((regular, rows));
            }
        }
        out
    }

    /// Every instruction set's kernel gives the same bits (NaN where the
    /// portable one gives NaN) on lines that differ per lane, with zeros
    /// of both signs, infinities and NaN among them, and on thresholds
    /// that skip and that do not: every figure, regular or not.
    #[test]
    fn every_instruction_set_gives_the_same_bits() {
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
        let inputs = full_inputs();
        let twist = ToolTwist {
            speed_mm_s: 10.0,
            rate_deg_s: 5.0,
        };
        let given = Figure::ALL.map(|f| f.available(&inputs, true));
        let (_, design) = cases()
            .into_iter()
            .find(|(_, d)| matches!(d, Design::Guideway(_)))
            .unwrap();
        let plan = LanePlan::new(&design, &inputs, Some(twist), given);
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
            let mut b = Batch::new();
            for l in 0..LANES {
                for row in b.j.iter_mut() {
                    for x in row.iter_mut() {
                        x[l] = value(l);
                    }
                }
                for i in 0..6 {
                    b.c[i][l] = value(l);
                    b.k[i][l] = value(l).abs() + 0.5;
                    b.w[i][l] = value(l);
                    b.w_kg[i][l] = value(l);
                }
                for t in b.beyond.iter_mut() {
                    t[l] = value(l).abs() * 10.0;
                }
            }
            b.used = LANES;
            let kernels = every_kernel(&plan, &b);
            let (want_regular, want) = kernels[0];
            #[cfg(target_arch = "x86_64")]
            if std::is_x86_feature_detected!("avx2") {
                assert!(kernels.len() > 1, "no vector kernel ran");
            }
            for (regular, rows) in &kernels[1..] {
                assert_eq!(*regular, want_regular, "round {round}");
                for l in 0..LANES {
                    for i in 0..NF {
                        assert!(
                            same(rows[l][i], want[l][i]),
                            "round {round} lane {l} {:?}: {} against {}",
                            Figure::ALL[i],
                            rows[l][i],
                            want[l][i]
                        );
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
                    let kernels = every_kernel(&plan, &batch);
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
