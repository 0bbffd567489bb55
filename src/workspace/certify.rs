//! Certified workspace volumes: proven inner and outer bounds of V(ϑ_k)
//! for the grid's own set of tool directions.
//!
//! The grid box of the evaluation (which contains the whole workspace: see
//! `grid_box`) is cut into boxes of tool positions, and each box is
//! classified per level by the sound bounds of `box_proof`: **inside** at
//! level k when every direction of the rings 0..=k has a rotation under
//! which every constraint holds at every point of the box, **outside** at
//! level k when some direction of a ring ≤ k fails at every point of the
//! box (each of its rotations has a constraint that fails over the whole
//! box), **undecided** otherwise. An undecided box counts the volumes of
//! `box_cuts`: the part of the box proven inside (cut by affine lower
//! bounds of every constraint) and the part that can be inside (cut by the
//! upper ones); their difference, the box's undecided volume, is second
//! order in the box size. Undecided boxes are halved, the worst first
//! (`worst_boxes`), along the axis where the first undecided constraint
//! changes most across the box, until at every level the undecided volume
//! is at most `gap` × the inner volume, or a box-size floor or the box
//! limit is reached (reported).
//!
//! The work is bounded: every classification of a box counts against
//! `certify_max_boxes` ([`WorkspaceSettings::certify_max_boxes`]); a
//! certification whose starting boxes alone exceed it is refused before
//! any work ([`check_budget`]), one that reaches it stops with the bounds
//! proven so far ([`Certificate::budget_reached`]), and a gap below
//! [`MIN_GAP`] is refused. A [`CertifyWatch`] sees the progress (boxes
//! classified, the worst undecided share) and can stop the run
//! ([`Error::Interrupted`]).
//!
//! Then `volume_inner[k]` (the inside boxes and the proven parts of the
//! undecided ones) ≤ V(ϑ_k) ≤ `volume_outer[k]` (plus the parts of the
//! undecided boxes that can be inside), where V(ϑ_k) is the volume of the
//! continuous set of tool positions that pass every direction of the
//! rings up to ϑ_k. The direction set is finite, exactly as in the grid
//! count and the paper: nothing is claimed between the directions.

use std::sync::atomic::{AtomicU64, AtomicU8, Ordering};

use nalgebra::Vector3;
use rayon::prelude::*;
use serde::Serialize;

use super::eval::{OpenList, PartVolumes, PoseBox};
use super::{Evaluator, WorkspaceSettings};
use crate::error::{Error, Result};

/// The class of a box at one level.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BoxClass {
    /// Every point of the box is in the workspace at this level.
    Inside,
    /// No point of the box is in the workspace at this level.
    Outside,
    /// Not decided.
    Undecided,
}

impl BoxClass {
    /// The name used in files.
    pub(crate) fn name(self) -> &'static str {
        match self {
            BoxClass::Inside => "inside",
            BoxClass::Outside => "outside",
            BoxClass::Undecided => "undecided",
        }
    }
}

/// Which of the final boxes a certificate keeps in
/// [`Certificate::box_list`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum KeepBoxes {
    /// None (the bounds only).
    #[default]
    None,
    /// Every box (for the boxes table).
    All,
    /// The boxes a section plane meets, `lo ≤ value ≤ hi` along the axis
    /// (0 = x, 1 = y, 2 = z), for the certified section picture.
    Plane {
        /// The axis normal to the plane.
        axis: usize,
        /// The plane's coordinate.
        value: f64,
    },
}

impl KeepBoxes {
    /// The node plane of `grid` nearest to `axis = value`, as the section
    /// picture draws it ([`crate::workspace::Grid::plane_index`]); none when it is outside
    /// the grid or the axis is not `'x'`, `'y'` or `'z'`.
    pub fn plane(grid: &crate::workspace::Grid, axis: char, value: f64) -> Self {
        let Some(i) = grid.plane_index(axis, value) else {
            return Self::None;
        };
        let value = i as f64 * grid.step;
        match axis {
            'x' => Self::Plane { axis: 0, value },
            'y' => Self::Plane { axis: 1, value },
            'z' => Self::Plane { axis: 2, value },
            _ => Self::None,
        }
    }

    fn any(self) -> bool {
        self != Self::None
    }

    pub(crate) fn wants(self, b: &CertBox) -> bool {
        match self {
            Self::None => false,
            Self::All => true,
            Self::Plane { axis, value } => b.lo[axis] <= value && value <= b.hi[axis],
        }
    }
}

/// One classified box of tool positions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CertBox {
    /// Lower corner (x, y, z).
    pub lo: [f64; 3],
    /// Upper corner.
    pub hi: [f64; 3],
    /// The highest level proven inside (−1: none).
    pub inside_to: i8,
    /// The lowest level proven outside (the level count: none).
    pub outside_from: i8,
    /// Below the size floor: not split further.
    floored: bool,
    /// What a part of the box still has to decide.
    open: OpenList,
    /// Cut volumes of its undecided levels.
    part: PartVolumes,
}

impl CertBox {
    /// The box's class at `level`.
    pub fn class(&self, level: usize) -> BoxClass {
        let k = level as i8;
        if k <= self.inside_to {
            BoxClass::Inside
        } else if k >= self.outside_from {
            BoxClass::Outside
        } else {
            BoxClass::Undecided
        }
    }

    /// Proven bounds `(inner, outer)` of the workspace volume inside the
    /// box at `level`: the box volume when inside, 0 when outside, and
    /// when undecided the volumes of the box cut by the affine bounds of
    /// the constraints (see `eval::box_cuts`).
    pub(crate) fn volume_bounds(&self, level: usize) -> (f64, f64) {
        let v = self.volume();
        match self.class(level) {
            BoxClass::Inside => (v, v),
            BoxClass::Outside => (0.0, 0.0),
            BoxClass::Undecided => self.part.at(level, v),
        }
    }

    /// The box's volume.
    pub(crate) fn volume(&self) -> f64 {
        (0..3).map(|k| self.hi[k] - self.lo[k]).product()
    }

    /// Whether every level is decided.
    fn decided(&self) -> bool {
        self.inside_to + 1 >= self.outside_from
    }
}

/// Certified bounds of one level.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LevelBounds {
    /// ϑ_k, degrees.
    pub theta_deg: f64,
    /// Volume of the boxes proven inside: a lower bound of V(ϑ_k).
    pub volume_inner: f64,
    /// Inner plus undecided volume: an upper bound of V(ϑ_k).
    pub volume_outer: f64,
    /// `(outer − inner) / inner` (infinite when inner is 0).
    pub gap: f64,
}

/// Certified volumes of a design, per level.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Certificate {
    /// Per level, the bounds.
    pub levels: Vec<LevelBounds>,
    /// The gap asked for.
    pub gap_target: f64,
    /// Whether every level reached the gap.
    pub gap_reached: bool,
    /// Why the refinement stopped short, when it did.
    pub stopped: Option<String>,
    /// The refinement stopped at the box budget (`certify_max_boxes`); the
    /// bounds are those proven so far (still sound, not within the gap).
    pub budget_reached: bool,
    /// Boxes classified in all (every halving's two halves, every pass):
    /// the work counted against `certify_max_boxes`.
    pub boxes_classified: u64,
    /// Boxes classified in the end (decided and undecided).
    pub boxes: u64,
    /// Refinement rounds.
    pub rounds: u32,
    /// Wall time of the certification, seconds.
    pub seconds: f64,
    /// Every final box, when asked for (`certify_boxes`).
    #[serde(skip)]
    pub box_list: Vec<CertBox>,
    /// With [`KeepBoxes::Plane`], where the plane meets the cut parts of
    /// the kept boxes at their undecided levels.
    #[serde(skip)]
    pub cut_sections: Vec<CutSection>,
}

/// Where the section plane ([`KeepBoxes::Plane`]) meets the cut parts of
/// an undecided box at one level: the polygon it cuts from the part proven
/// inside and the one it cuts from the part that can be inside (all the
/// rest of the box's plane rectangle is proven outside), in cyclic order,
/// in world coordinates; empty polygons where the plane misses a part.
#[derive(Debug, Clone, PartialEq)]
pub struct CutSection {
    /// The box, an index into [`Certificate::box_list`].
    pub box_index: usize,
    /// The level.
    pub level: usize,
    /// Polygon of the proven-inside part.
    pub inner: Vec<[f64; 3]>,
    /// Polygon of the part that can be inside.
    pub outer: Vec<[f64; 3]>,
}

/// The smallest `certify_gap` accepted. Every bound keeps a margin of
/// 10⁻⁶ of its constraint's scale against rounding, which leaves a sliver
/// of that relative thickness undecided along the whole boundary: gaps
/// near 10⁻⁶ can never be reached (Table 1 at 10⁻³ classifies about
/// 4·10⁵ boxes, and the count grows about as 1/gap).
pub const MIN_GAP: f64 = 1e-4;

/// Default [`WorkspaceSettings::certify_max_boxes`]: 5·10⁶ box
/// classifications, 2 to 4 minutes on 2 cores (measured: 25 000–55 000
/// boxes/s; Table 1 at a 1 % gap classifies about 3·10⁴, at 0.1 % about
/// 4·10⁵).
pub const DEFAULT_MAX_BOXES: u64 = 5_000_000;

/// The largest `certify_max_boxes` accepted: 10¹² box classifications
/// (months on one machine; a larger budget is no budget).
pub const MAX_BOXES_MAX: u64 = 1_000_000_000_000;

/// The state of a running certification, as a [`CertifyWatch`] sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CertifyProgress {
    /// Refinement rounds so far.
    pub round: u32,
    /// The largest undecided share of a level's inner volume at the last
    /// measurement (∞ before any inner volume is proven).
    pub worst: f64,
    /// Boxes classified so far.
    pub boxes: u64,
    /// The budget, `certify_max_boxes`.
    pub max_boxes: u64,
}

impl CertifyProgress {
    /// The progress line: `certifying: round 12, 1.20 M of 20.00 M boxes,
    /// undecided 3.10 % of the inner volume`.
    pub fn line(&self) -> String {
        let undecided = if self.worst.is_finite() {
            format!("undecided {:.2} % of the inner volume", 100.0 * self.worst)
        } else {
            "no inner volume proven yet".to_string()
        };
        format!(
            "certifying: round {}, {} of {} boxes, {undecided}",
            self.round,
            crate::numbers::count(self.boxes),
            crate::numbers::count(self.max_boxes)
        )
    }
}

/// Watches a certification from its worker threads: its progress (after
/// every round, and about every half second within a long one) and
/// whether to stop (checked every few hundred boxes; the run then ends
/// with [`Error::Interrupted`]).
pub trait CertifyWatch: Sync {
    /// The certification's state.
    fn progress(&self, _p: &CertifyProgress) {}
    /// Whether to stop.
    fn cancelled(&self) -> bool {
        false
    }
}

/// The watch that shows nothing and never stops.
pub struct Unwatched;
impl CertifyWatch for Unwatched {}

/// How many starting boxes a certification of `grid` classifies (cubes of
/// about 8 grid steps, at most 64 per axis).
fn start_cells(grid: &crate::workspace::Grid) -> [usize; 3] {
    let step = grid.step;
    let span = |r: (i64, i64)| (r.1 - r.0) as f64 * step;
    [grid.ix, grid.iy, grid.iz].map(|r| ((span(r) / (8.0 * step)).ceil() as usize).clamp(1, 64))
}

/// Refuses, before any work, a certification whose starting boxes (known
/// from the grid box) already exceed `certify_max_boxes`, naming the
/// setting, the count and what to raise.
pub(crate) fn check_budget(grid: &crate::workspace::Grid, s: &WorkspaceSettings) -> Result<()> {
    let start: u64 = start_cells(grid).iter().map(|&c| c as u64).product();
    if start > s.certify_max_boxes {
        return Err(Error::invalid(
            "certify_max_boxes",
            s.certify_max_boxes,
            format!(
                "at least {start} here: the certification starts from {start} boxes before any halving (raise certify_max_boxes)"
            ),
        ));
    }
    Ok(())
}

/// Why a refinement stops early.
const RUNNING: u8 = 0;
const BUDGET: u8 = 1;
const CANCELLED: u8 = 2;

/// The breadth-first stage stops at this many undecided boxes (about
/// 300 bytes each with their cut volumes and split hint: 120 MB); the
/// depth-first stage keeps no more in memory.
const FRONTIER_BOXES: usize = 400_000;

/// A box with the gradient direction of its first undecided constraint.
type Hinted = (CertBox, Option<Vector3<f64>>);

/// Halves a box along the axis where its first undecided constraint
/// changes most across it (its gradient × the width, with a small
/// isotropic term so that long edges are split too) and classifies both
/// halves; `None` when that width is below the floor.
fn halve(
    b: &CertBox,
    hint: Option<Vector3<f64>>,
    floor: f64,
    classify: &(impl Fn(&mut CertBox) -> Option<Vector3<f64>> + Sync),
) -> Option<(Hinted, Hinted)> {
    let width: [f64; 3] = std::array::from_fn(|k| b.hi[k] - b.lo[k]);
    let g = hint
        .and_then(|h| h.try_normalize(0.0))
        .unwrap_or(Vector3::new(1.0, 1.0, 1.0));
    let score = |k: usize| width[k] * (g[k].abs() + 0.1);
    let axis = (0..3)
        .max_by(|&a, &c| score(a).total_cmp(&score(c)))
        .unwrap_or(0);
    if width[axis] / 2.0 < floor {
        return None;
    }
    let mid = 0.5 * (b.lo[axis] + b.hi[axis]);
    let (mut a, mut c) = (*b, *b);
    a.hi[axis] = mid;
    c.lo[axis] = mid;
    let ha = classify(&mut a);
    let hc = classify(&mut c);
    Some(((a, ha), (c, hc)))
}

/// Volumes (and, when kept, the boxes) of the leaves of a refinement.
struct Acc {
    inner: Vec<f64>,
    undecided: Vec<f64>,
    leaves: u64,
    floored: bool,
    keep: KeepBoxes,
    boxes: Vec<CertBox>,
}

impl Acc {
    fn new(levels: usize, keep: KeepBoxes) -> Self {
        Self {
            inner: vec![0.0; levels],
            undecided: vec![0.0; levels],
            leaves: 0,
            floored: false,
            keep,
            boxes: Vec::new(),
        }
    }

    fn add(&mut self, b: &CertBox) {
        for k in 0..self.inner.len() {
            let (i, o) = b.volume_bounds(k);
            self.inner[k] += i;
            self.undecided[k] += o - i;
        }
        self.leaves += 1;
        if self.keep.wants(b) {
            self.boxes.push(*b);
        }
    }

    fn merge(mut self, o: Self) -> Self {
        for k in 0..self.inner.len() {
            self.inner[k] += o.inner[k];
            self.undecided[k] += o.undecided[k];
        }
        self.leaves += o.leaves;
        self.floored |= o.floored;
        self.boxes.extend(o.boxes);
        self
    }
}

/// Which boxes of `active` to halve this round: the wanted ones with the
/// most undecided volume (relative to each level's allowance `gap` ×
/// inner, at the levels that need it), until the undecided volume of the
/// rest is within half the allowance at every such level. Boxes on the
/// boundary leave second-order slivers undecided (see `eval::box_cuts`),
/// so most of them need no halving once the worst are halved.
fn worst_boxes(
    active: &[Hinted],
    need: &[bool],
    inner: &[f64],
    undecided: &[f64],
    gap: f64,
    wanted: &(impl Fn(&CertBox, &[bool]) -> bool + Sync),
) -> Vec<bool> {
    let levels: Vec<usize> = (0..need.len()).filter(|&k| need[k]).collect();
    let allowance: Vec<f64> = levels.iter().map(|&k| gap * inner[k]).collect();
    let undecided_at = |b: &CertBox, k: usize| {
        let (i, o) = b.volume_bounds(k);
        o - i
    };
    let mut order: Vec<(f64, usize)> = active
        .par_iter()
        .enumerate()
        .filter(|(_, (b, _))| wanted(b, need))
        .map(|(n, (b, _))| {
            let w = levels
                .iter()
                .zip(&allowance)
                .map(|(&k, a)| undecided_at(b, k) / a.max(f64::MIN_POSITIVE))
                .fold(0.0, f64::max);
            (w, n)
        })
        .collect();
    // Ties by position, so that the choice never depends on the threads.
    order.par_sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let mut rest: Vec<f64> = levels.iter().map(|&k| undecided[k]).collect();
    let mut chosen = vec![false; active.len()];
    for (_, n) in order {
        if rest.iter().zip(&allowance).all(|(r, a)| *r <= 0.5 * a) {
            break;
        }
        chosen[n] = true;
        for (r, &k) in rest.iter_mut().zip(&levels) {
            *r -= undecided_at(&active[n].0, k);
        }
    }
    chosen
}

/// Refines one box depth first, at most `depth` halvings deep, halving only
/// boxes undecided at a level in `need`, and none once `halted`; the
/// leaves go to `acc`.
#[allow(clippy::too_many_arguments)]
fn refine(
    b: CertBox,
    hint: Option<Vector3<f64>>,
    depth: u32,
    need: &[bool],
    floor: f64,
    classify: &(impl Fn(&mut CertBox) -> Option<Vector3<f64>> + Sync),
    wanted: &impl Fn(&CertBox, &[bool]) -> bool,
    halted: &impl Fn() -> bool,
    acc: &mut Acc,
) {
    if depth == 0 || b.decided() || !wanted(&b, need) || halted() {
        acc.add(&b);
        return;
    }
    match halve(&b, hint, floor, classify) {
        Some(((a, ha), (c, hc))) => {
            refine(a, ha, depth - 1, need, floor, classify, wanted, halted, acc);
            refine(c, hc, depth - 1, need, floor, classify, wanted, halted, acc);
        }
        None => {
            acc.floored = true;
            acc.add(&CertBox { floored: true, ..b });
        }
    }
}

/// Certifies the workspace volumes of `design` for `settings`, with the
/// gap `settings.certify_gap`; `keep_boxes` says which final boxes go in
/// [`Certificate::box_list`]. `watch` sees the progress and may stop
/// the run ([`Error::Interrupted`]); at the box budget
/// (`certify_max_boxes`) the bounds proven so far are returned with
/// [`Certificate::budget_reached`].
pub fn certify(
    design: &crate::geometry::Design,
    settings: &WorkspaceSettings,
    keep_boxes: KeepBoxes,
    watch: &dyn CertifyWatch,
) -> Result<Certificate> {
    let t0 = std::time::Instant::now();
    let s = WorkspaceSettings {
        certify: false,
        ..settings.clone()
    };
    if s.max_condition.is_some() {
        return Err(Error::invalid(
            "certify",
            "true",
            "false with max_condition: a condition-number limit is not bounded over a box",
        ));
    }
    let ev = Evaluator::new(design, &s)?;
    check_budget(&ev.grid(), settings)?;
    let r = Refinement {
        ev: &ev,
        keep: keep_boxes,
        gap: settings.certify_gap,
        levels: ev.cone().rings_deg.len(),
        floor: ev.grid().step / 4096.0,
        watch,
        max_boxes: settings.certify_max_boxes,
        classified: AtomicU64::new(0),
        halt: AtomicU8::new(RUNNING),
        t0,
        last_report_ms: AtomicU64::new(0),
        round: AtomicU64::new(0),
        worst_bits: AtomicU64::new(f64::INFINITY.to_bits()),
    };
    let mut done = Settled::new(r.levels);
    let active = done.take(r.start_boxes(), keep_boxes);
    let stage1 = r.breadth_first(active, &mut done);
    let end = match r.halted() {
        RUNNING => r.depth_first(&stage1, &done),
        _ => r.frontier_end(&stage1),
    };
    if r.halted() == CANCELLED {
        return Err(Error::Interrupted(
            "the certification was stopped before its bounds were proven".into(),
        ));
    }
    let classified = r.classified.load(Ordering::Relaxed);
    // At the budget with every level within the gap, nothing was cut short.
    let budget_reached =
        r.halted() == BUDGET && r.needs(&end.inner, &end.undecided).iter().any(|&n| n);
    let mut stopped = budget_reached.then(|| {
        format!(
            "the box budget was reached: {classified} boxes classified, certify_max_boxes = {} (raise certify_max_boxes to allow more, or ask for a larger certify_gap)",
            r.max_boxes
        )
    });
    if stopped.is_none() && end.floored {
        stopped = Some(format!(
            "boxes reached the size floor ({} in every direction)",
            crate::numbers::number(r.floor)
        ));
    }
    if stopped.is_none() && r.needs(&end.inner, &end.undecided).iter().any(|&n| n) {
        stopped = Some(format!(
            "the refinement depth limit ({} halvings) was reached",
            end.depth
        ));
    }
    let mut kept = done.kept;
    if keep_boxes.any() {
        match end.leaves {
            Some(l) => kept.extend(l),
            None => kept.extend(
                stage1
                    .active
                    .iter()
                    .map(|(b, _)| *b)
                    .filter(|b| keep_boxes.wants(b)),
            ),
        }
    }
    let rings = &ev.cone().rings_deg;
    let levels: Vec<LevelBounds> = (0..r.levels)
        .map(|k| {
            let (i, u) = (end.inner[k], end.undecided[k]);
            LevelBounds {
                theta_deg: rings[k],
                volume_inner: i,
                volume_outer: i + u,
                gap: if i > 0.0 { u / i } else { f64::INFINITY },
            }
        })
        .collect();
    let gap_reached = levels
        .iter()
        .all(|l| l.gap <= r.gap || l.volume_outer == 0.0);
    let cut_sections = r.cut_sections(&kept);
    Ok(Certificate {
        levels,
        gap_target: r.gap,
        gap_reached,
        stopped,
        budget_reached,
        boxes_classified: classified,
        boxes: done.boxes + end.leaf_count,
        rounds: end.rounds,
        seconds: t0.elapsed().as_secs_f64(),
        box_list: kept,
        cut_sections,
    })
}

/// One certification's fixed inputs, and what is done to its boxes.
struct Refinement<'a> {
    ev: &'a Evaluator,
    keep: KeepBoxes,
    gap: f64,
    levels: usize,
    /// No box is halved below this width.
    floor: f64,
    watch: &'a dyn CertifyWatch,
    /// `certify_max_boxes`.
    max_boxes: u64,
    /// Boxes classified so far.
    classified: AtomicU64,
    /// [`RUNNING`], or why the refinement stops ([`BUDGET`], [`CANCELLED`]).
    halt: AtomicU8,
    t0: std::time::Instant,
    /// When the watch last saw the progress, ms after `t0`.
    last_report_ms: AtomicU64,
    /// The rounds so far and the last worst ratio, for the watch.
    round: AtomicU64,
    worst_bits: AtomicU64,
}

/// The boxes decided at every level: they leave the active list at once.
struct Settled {
    /// Their inside volume per level.
    inner: Vec<f64>,
    /// Those that [`KeepBoxes`] wants.
    kept: Vec<CertBox>,
    /// How many.
    boxes: u64,
}

impl Settled {
    fn new(levels: usize) -> Self {
        Self {
            inner: vec![0.0; levels],
            kept: Vec::new(),
            boxes: 0,
        }
    }

    /// Takes the decided boxes of `list`; returns the others.
    fn take(&mut self, list: Vec<Hinted>, keep: KeepBoxes) -> Vec<Hinted> {
        let mut out = Vec::with_capacity(list.len());
        for (b, h) in list {
            if b.decided() {
                self.boxes += 1;
                let v = b.volume();
                for (k, acc) in self.inner.iter_mut().enumerate() {
                    if b.class(k) == BoxClass::Inside {
                        *acc += v;
                    }
                }
                if keep.wants(&b) {
                    self.kept.push(b);
                }
            } else {
                out.push((b, h));
            }
        }
        out
    }
}

/// Where the breadth-first stage ended.
struct Frontier {
    /// The undecided boxes.
    active: Vec<Hinted>,
    inner: Vec<f64>,
    undecided: Vec<f64>,
    rounds: u32,
    /// (halvings so far, worst undecided/inner ratio) after each round.
    history: Vec<(u32, f64)>,
}

/// Where the depth-first stage ended.
struct Finish {
    inner: Vec<f64>,
    undecided: Vec<f64>,
    rounds: u32,
    depth: u32,
    floored: bool,
    /// The final leaves, when boxes are kept and a pass ran.
    leaves: Option<Vec<CertBox>>,
    leaf_count: u64,
}

/// The worst undecided/inner ratio over the levels.
fn worst_ratio(inner: &[f64], und: &[f64]) -> f64 {
    inner
        .iter()
        .zip(und)
        .map(|(i, u)| u / i.max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max)
}

impl Refinement<'_> {
    /// Counts one classification against the budget; every 256, asks the
    /// watch whether to stop and, at most twice a second, shows it the
    /// progress.
    fn count_box(&self) {
        let n = self.classified.fetch_add(1, Ordering::Relaxed) + 1;
        if n >= self.max_boxes {
            let _ =
                self.halt
                    .compare_exchange(RUNNING, BUDGET, Ordering::Relaxed, Ordering::Relaxed);
        }
        if !n.is_multiple_of(256) {
            return;
        }
        if self.watch.cancelled() {
            self.halt.store(CANCELLED, Ordering::Relaxed);
        }
        let ms = self.t0.elapsed().as_millis() as u64;
        let last = self.last_report_ms.load(Ordering::Relaxed);
        if ms >= last + 500
            && self
                .last_report_ms
                .compare_exchange(last, ms, Ordering::Relaxed, Ordering::Relaxed)
                .is_ok()
        {
            self.report(n);
        }
    }

    /// Shows the watch the progress with `boxes` classified.
    fn report(&self, boxes: u64) {
        self.watch.progress(&CertifyProgress {
            round: self.round.load(Ordering::Relaxed) as u32,
            worst: f64::from_bits(self.worst_bits.load(Ordering::Relaxed)),
            boxes,
            max_boxes: self.max_boxes,
        });
    }

    /// A round is measured: shows it to the watch.
    fn measured(&self, round: u32, worst: f64) {
        self.round.store(u64::from(round), Ordering::Relaxed);
        self.worst_bits.store(worst.to_bits(), Ordering::Relaxed);
        self.report(self.classified.load(Ordering::Relaxed));
    }

    /// [`RUNNING`], or why the refinement stops.
    fn halted(&self) -> u8 {
        self.halt.load(Ordering::Relaxed)
    }

    /// The end of a certification stopped in stage 1: its frontier.
    fn frontier_end(&self, f: &Frontier) -> Finish {
        Finish {
            inner: f.inner.clone(),
            undecided: f.undecided.clone(),
            rounds: f.rounds,
            depth: 0,
            floored: false,
            leaves: None,
            leaf_count: f.active.len() as u64,
        }
    }
}

impl Refinement<'_> {
    /// The starting boxes, classified: cubes of about 8 grid steps over the
    /// grid box (at most 64 per axis).
    fn start_boxes(&self) -> Vec<Hinted> {
        let grid = self.ev.grid();
        let step = grid.step;
        let lo = [grid.ix.0, grid.iy.0, grid.iz.0].map(|i| i as f64 * step);
        let hi = [grid.ix.1, grid.iy.1, grid.iz.1].map(|i| i as f64 * step);
        let cells = start_cells(&grid);
        let corner = |c: usize, n: usize| {
            if n == cells[c] {
                hi[c]
            } else {
                lo[c] + (hi[c] - lo[c]) * n as f64 / cells[c] as f64
            }
        };
        let mut start = Vec::with_capacity(cells.iter().product());
        for i in 0..cells[0] {
            for j in 0..cells[1] {
                for k in 0..cells[2] {
                    let idx = [i, j, k];
                    start.push(CertBox {
                        lo: std::array::from_fn(|c| corner(c, idx[c])),
                        hi: std::array::from_fn(|c| corner(c, idx[c] + 1)),
                        inside_to: -1,
                        outside_from: self.ev.top_level() + 1,
                        floored: false,
                        open: OpenList::UNKNOWN,
                        part: PartVolumes::unknown(0, 0.0),
                    });
                }
            }
        }
        start
            .into_par_iter()
            .map(|mut b| {
                let h = self.classify(&mut b);
                (b, h)
            })
            .collect()
    }

    /// Classifies `b` from what is known of a box that holds it (its
    /// levels and open list), with the cut volumes of its undecided
    /// levels; returns the gradient direction to split along.
    fn classify(&self, b: &mut CertBox) -> Option<Vector3<f64>> {
        self.count_box();
        let pb = PoseBox::new(b.lo, b.hi);
        let (r, open) = self
            .ev
            .classify_box(&pb, b.inside_to, b.outside_from, &b.open);
        b.inside_to = r.inside_to;
        b.outside_from = r.outside_from;
        b.open = open;
        let (first, end) = (
            (b.inside_to + 1).max(0) as usize,
            b.outside_from.max(0) as usize,
        );
        b.part = if first < end {
            let part = self.ev.part_volumes(&pb, first, end);
            // The affine brackets can decide levels the whole-box proofs
            // did not.
            b.inside_to = b.inside_to.max(part.inside_to);
            b.outside_from = b.outside_from.min(part.outside_from);
            part
        } else {
            PartVolumes::unknown(0, 0.0)
        };
        r.hint
    }

    /// Whether `b` is undecided at a level of `need` (and may be halved).
    fn wanted(&self, b: &CertBox, need: &[bool]) -> bool {
        !b.floored
            && ((b.inside_to + 1).max(0)..b.outside_from.min(self.levels as i8))
                .any(|k| need[k as usize])
    }

    /// The levels whose undecided volume is above the gap.
    fn needs(&self, inner: &[f64], und: &[f64]) -> Vec<bool> {
        (0..self.levels)
            .map(|k| und[k] > self.gap * inner[k] && und[k] > 0.0)
            .collect()
    }

    /// The volumes of `done` and of the boxes of `active`.
    fn sums(&self, active: &[Hinted], done: &Settled) -> (Vec<f64>, Vec<f64>) {
        let mut acc = Acc::new(self.levels, KeepBoxes::None);
        for (b, _) in active {
            acc.add(b);
        }
        let inner = done
            .inner
            .iter()
            .zip(&acc.inner)
            .map(|(a, b)| a + b)
            .collect();
        (inner, acc.undecided)
    }

    /// Stage 1, breadth first: each round halves the worst boxes of the
    /// levels short of the gap, while the undecided boxes are few.
    fn breadth_first(&self, mut active: Vec<Hinted>, done: &mut Settled) -> Frontier {
        let mut rounds = 0u32;
        let mut history = Vec::new();
        loop {
            let (inner, undecided) = self.sums(&active, done);
            let worst = worst_ratio(&inner, &undecided);
            self.measured(rounds, worst);
            history.push((rounds, worst));
            let need = self.needs(&inner, &undecided);
            let stop = self.halted() != RUNNING;
            if stop || !need.iter().any(|&n| n) || active.len() > FRONTIER_BOXES {
                return Frontier {
                    active,
                    inner,
                    undecided,
                    rounds,
                    history,
                };
            }
            let wanted = |b: &CertBox, need: &[bool]| self.wanted(b, need);
            let chosen = worst_boxes(&active, &need, &inner, &undecided, self.gap, &wanted);
            let (split, stay): (Vec<_>, Vec<_>) =
                active.into_iter().zip(chosen).partition(|(_, c)| *c);
            let split: Vec<Hinted> = split.into_iter().map(|(b, _)| b).collect();
            let stay: Vec<Hinted> = stay.into_iter().map(|(b, _)| b).collect();
            if split.is_empty() {
                return Frontier {
                    active: stay,
                    inner,
                    undecided,
                    rounds,
                    history,
                };
            }
            // Kept to restore the round's start if it is cut short.
            let before = split.clone();
            let classify = |b: &mut CertBox| self.classify(b);
            let children: Vec<Hinted> = split
                .into_par_iter()
                .flat_map_iter(|(b, hint)| {
                    if self.halted() != RUNNING {
                        return [Some((b, hint)), None];
                    }
                    match halve(&b, hint, self.floor, &classify) {
                        Some((a, c)) => [Some(a), Some(c)],
                        None => [Some((CertBox { floored: true, ..b }, hint)), None],
                    }
                })
                .flatten()
                .collect();
            if self.halted() != RUNNING {
                // A round cut short by the budget or a stop is dropped
                // whole: which of its boxes were halved before the halt
                // depends on the threads, the round's start does not.
                return Frontier {
                    active: stay.into_iter().chain(before).collect(),
                    inner,
                    undecided,
                    rounds,
                    history,
                };
            }
            rounds += 1;
            let settled = done.take(children, self.keep);
            active = stay.into_iter().chain(settled).collect();
        }
    }

    /// Stage 2, depth first from the frontier of stage 1 (memory stays that
    /// of the frontier): each box is refined to a depth estimated from the
    /// gap still to close, deeper in each pass until the gap is met.
    /// A pass cut short by the budget or a stop is dropped: the previous
    /// pass's leaves (or the frontier) are the result.
    fn depth_first(&self, f: &Frontier, done: &Settled) -> Finish {
        let nl = self.levels;
        let mut end = self.frontier_end(f);
        let mut history = f.history.clone();
        let classify = |b: &mut CertBox| self.classify(b);
        let wanted = |b: &CertBox, need: &[bool]| self.wanted(b, need);
        let halted = || self.halted() != RUNNING;
        // Levels refined in any pass stay refined in the later ones (each
        // pass starts again from the frontier).
        let mut need = vec![false; nl];
        for _pass in 0..12 {
            let now = self.needs(&end.inner, &end.undecided);
            if !now.iter().any(|&n| n) {
                break;
            }
            for (a, b) in need.iter_mut().zip(&now) {
                *a |= *b;
            }
            let ratio = (0..nl)
                .filter(|&k| now[k])
                .map(|k| end.undecided[k] / (self.gap * end.inner[k]).max(f64::MIN_POSITIVE))
                .fold(1.0, f64::max);
            // The shrink per halving between the last two measurements
            // (stage 1 rounds or stage 2 passes), between 0.5 and 0.97;
            // each pass aims one halving beyond the estimate (a halving
            // more costs about 1.6× the boxes, a pass more about 2.6×).
            let rate = match history.len() {
                n if n >= 2 => {
                    let (a, b) = (history[n - 2], history[n - 1]);
                    let r = (b.1 / a.1).powf(1.0 / f64::from((b.0 - a.0).max(1)));
                    if r.is_finite() {
                        r.clamp(0.5, 0.97)
                    } else {
                        0.8
                    }
                }
                _ => 0.8,
            };
            let more = (ratio.ln() / -rate.ln()).ceil().max(1.0) as u32;
            end.depth += more + 1;
            let depth = end.depth;
            // Each frontier box refined on its own, then summed in order:
            // the same sums whatever the threads.
            let parts: Vec<Acc> = f
                .active
                .par_iter()
                .map(|(b, hint)| {
                    let mut acc = Acc::new(nl, self.keep);
                    refine(
                        *b, *hint, depth, &need, self.floor, &classify, &wanted, &halted, &mut acc,
                    );
                    acc
                })
                .collect();
            if halted() {
                break;
            }
            let acc = parts.into_iter().fold(Acc::new(nl, self.keep), Acc::merge);
            end.rounds = f.rounds + depth;
            end.inner = done
                .inner
                .iter()
                .zip(&acc.inner)
                .map(|(a, b)| a + b)
                .collect();
            end.undecided = acc.undecided.clone();
            end.leaf_count = acc.leaves;
            let worst = worst_ratio(&end.inner, &end.undecided);
            self.measured(end.rounds, worst);
            history.push((end.rounds, worst));
            end.leaves = self.keep.any().then_some(acc.boxes);
            if acc.floored {
                end.floored = true;
                break;
            }
        }
        end
    }

    /// With [`KeepBoxes::Plane`], where the plane meets the cut parts of
    /// the kept boxes.
    fn cut_sections(&self, kept: &[CertBox]) -> Vec<CutSection> {
        let KeepBoxes::Plane { axis, value } = self.keep else {
            return Vec::new();
        };
        kept.par_iter()
            .enumerate()
            .flat_map_iter(|(n, b)| {
                let mut out = Vec::new();
                let (first, end) = (
                    (b.inside_to + 1).max(0) as usize,
                    b.outside_from.max(0) as usize,
                );
                if first < end {
                    let pb = PoseBox::new(b.lo, b.hi);
                    let world = |poly: Vec<Vector3<f64>>| -> Vec<[f64; 3]> {
                        poly.into_iter().map(|p| (p + pb.c).into()).collect()
                    };
                    let at = value - pb.c[axis];
                    self.ev
                        .part_volumes_with(&pb, first, end, |level, inner, outer| {
                            out.push(CutSection {
                                box_index: n,
                                level,
                                inner: world(inner.section(axis, at)),
                                outer: world(outer.section(axis, at)),
                            });
                        });
                }
                out
            })
            .collect()
    }
}
