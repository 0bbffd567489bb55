//! Workspace evaluation (paper §6): the set of tool-point positions that the
//! hexapod reaches for every tool direction in a cone up to ϑmax, on a grid.
//!
//! A grid point t belongs to the workspace at level ϑ_k when, for the
//! vertical tool direction and every direction on every ring up to ϑ_k, the
//! inverse kinematics succeeds and every constraint holds (actuator limits,
//! spherical-joint cones, strut–strut distance, and for model 2 the base
//! clearance). The per-point result is the largest level fully satisfied
//! (−1 when even the vertical fails) and the first constraint that failed.
//!
//! Grid nodes sit at integer multiples of `grid_step` in the base frame, so
//! at step 1 a volume is a count of points: `V(ϑ) = count · step³`. A plane
//! of the grid with each node's level and first failure is a [`Section`].

pub mod certify;
mod clipped_box;
mod directions;
mod eval;
mod guideway_column;
pub mod required;
pub mod required_statics;
mod section;
pub mod statics_levels;
pub mod surface;

pub use directions::{Cone, Direction, Tilt};
pub(crate) use eval::{check_grid_size, grid_box};
pub use eval::{Evaluator, Slab};
pub use section::{Section, SectionBuilder, SectionError};

use serde::{Deserialize, Serialize};

use crate::constraints::Failure;
use crate::error::{Error, Result};

/// Which segment–segment distance solver the strut collision check uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DistanceSolver {
    /// The closed form (the hot path, tens of ns per pair).
    #[default]
    ClosedForm,
    /// The Clarabel QP (the reference, tens of µs per pair).
    Clarabel,
}

/// Workspace evaluation settings (YAML `workspace:` section of a study, or
/// the `stewart workspace` flags).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WorkspaceSettings {
    /// Grid spacing, in the design's length unit.
    pub grid_step: f64,
    /// ϑmax, the largest cone angle, degrees.
    pub theta_max_deg: f64,
    /// Ring spacing Δϑ, degrees.
    pub theta_step_deg: f64,
    /// Directions per ring.
    pub azimuths: usize,
    /// Strut diameter; every pair of struts must stay at least this far
    /// apart (0: struts are lines, the check is off).
    pub strut_diameter: f64,
    /// The distance solver.
    pub distance_solver: DistanceSolver,
    /// Spins about the tool axis (degrees) to try when spin 0 fails (empty:
    /// off, as for the paper's tables).
    pub spin_search_deg: Vec<f64>,
    /// How a direction becomes a rotation.
    pub tilt: Tilt,
    /// Compute the Jacobian condition number (rows: the strut Plücker lines)
    /// at the vertical tool direction of every workspace point, for the
    /// min / median / max columns (costs about 3 µs a point, so off by default).
    pub condition: bool,
    /// An optional constraint: a point whose condition number at the
    /// vertical tool direction exceeds this fails (first failure
    /// `singularity`). Implies `condition`.
    pub max_condition: Option<f64>,
    /// The most grid nodes one design's evaluation may have: a finer grid
    /// is refused before any work, with the estimate (raise it to allow
    /// more; 10⁹ nodes take minutes and about 6 MB per x slab).
    pub max_points: u64,
    /// Also prove inner and outer bounds of every level's volume
    /// ([`certify::certify`]).
    pub certify: bool,
    /// The undecided volume allowed per level, as a fraction of the inner
    /// volume (0.01: the bounds within 1 %), at least [`certify::MIN_GAP`].
    pub certify_gap: f64,
    /// The most boxes the certification may classify: refused before any
    /// work when its starting boxes alone exceed it, else the refinement
    /// stops there with the bounds proven so far (raise it to allow more).
    pub certify_max_boxes: u64,
    /// Keep every classified box (a study writes them to `boxes/`).
    pub certify_boxes: bool,
    /// Workspace studies: also the statics figures of the design's `load`
    /// and `actuators` over the workspace at ϑmax (summary columns of the
    /// designs table; [`statics_levels`]).
    pub statics: bool,
    /// Workspace studies, with `statics`: the size of a tool twist (tool
    /// speed mm/s, angular rate deg/s, each of any direction) for the
    /// actuator-speed figure (`strut_speed_max_mm_s`), as the CLI's
    /// `--twist`; the same shape as a required workspace's `required_twist`.
    #[serde(default)]
    pub statics_twist: Option<required::RequiredTwist>,
    /// Workspace studies, with `statics` and pictures: also draw each
    /// design's section coloured by this statics figure (a key, column or
    /// summary name of [`crate::statics::Figure`], as the CLI's
    /// `--color-by`).
    #[serde(default)]
    pub color_by: Option<String>,
}

/// Default [`WorkspaceSettings::max_points`]: 10⁹ grid nodes.
pub const DEFAULT_MAX_POINTS: u64 = 1_000_000_000;

/// The most tool directions a cone may have (rings × azimuths × spins).
pub(crate) const MAX_DIRECTIONS: u64 = 100_000;

impl Default for WorkspaceSettings {
    fn default() -> Self {
        Self {
            grid_step: 1.0,
            theta_max_deg: 20.0,
            theta_step_deg: 5.0,
            azimuths: 12,
            strut_diameter: 0.0,
            distance_solver: DistanceSolver::ClosedForm,
            spin_search_deg: Vec::new(),
            tilt: Tilt::Rpy,
            condition: false,
            max_condition: None,
            max_points: DEFAULT_MAX_POINTS,
            certify: false,
            certify_gap: 0.01,
            certify_max_boxes: certify::DEFAULT_MAX_BOXES,
            certify_boxes: false,
            statics: false,
            statics_twist: None,
            color_by: None,
        }
    }
}

impl WorkspaceSettings {
    /// The keys of a study's `workspace:` section, in the file's order (a
    /// test checks them against the serde schema).
    pub const KEYS: [&'static str; 18] = [
        "grid_step",
        "theta_max_deg",
        "theta_step_deg",
        "azimuths",
        "strut_diameter",
        "distance_solver",
        "spin_search_deg",
        "tilt",
        "condition",
        "max_condition",
        "max_points",
        "certify",
        "certify_gap",
        "certify_max_boxes",
        "certify_boxes",
        "statics",
        "statics_twist",
        "color_by",
    ];

    /// Refuses a cone with more ϑ levels than a grid node can hold
    /// ([`directions::MAX_LEVELS`]), naming `theta_step_deg` and the
    /// smallest step that fits. Only a grid (and its certification) stores
    /// levels; a required workspace, checked at its points, has no such
    /// limit.
    pub fn check_grid_levels(&self) -> Result<()> {
        let s = self;
        let levels = directions::level_count(s.theta_max_deg, s.theta_step_deg);
        if levels > directions::MAX_LEVELS as f64 {
            // n + 2 levels at most for ⌊ϑ/Δϑ⌋ = n: n ≤ MAX − 2.
            let step = s.theta_max_deg / (directions::MAX_LEVELS - 2) as f64;
            return Err(Error::invalid(
                "theta_step_deg",
                crate::numbers::number(s.theta_step_deg),
                format!(
                    "at least {} here: ϑmax = {}° would give {} cone levels (at most {})",
                    crate::numbers::number_up(step, 4),
                    crate::numbers::number(s.theta_max_deg),
                    levels,
                    directions::MAX_LEVELS
                ),
            ));
        }
        Ok(())
    }

    /// Checks every value against its allowed range.
    pub fn validate(&self) -> Result<()> {
        let s = self;
        if !(s.grid_step.is_finite() && s.grid_step > 0.0) {
            return Err(Error::invalid(
                "grid_step",
                s.grid_step,
                "a finite number > 0",
            ));
        }
        if !(s.theta_max_deg.is_finite() && (0.0..90.0).contains(&s.theta_max_deg)) {
            return Err(Error::invalid("theta_max_deg", s.theta_max_deg, "[0, 90)"));
        }
        if !(s.theta_step_deg.is_finite() && s.theta_step_deg > 0.0 && s.theta_step_deg <= 90.0) {
            return Err(Error::invalid(
                "theta_step_deg",
                s.theta_step_deg,
                "(0, 90]",
            ));
        }
        if !(1..=3600).contains(&s.azimuths) {
            return Err(Error::invalid("azimuths", s.azimuths, "1 to 3600"));
        }
        if !(s.strut_diameter.is_finite() && s.strut_diameter >= 0.0) {
            return Err(Error::invalid(
                "strut_diameter",
                s.strut_diameter,
                "a finite number ≥ 0",
            ));
        }
        if let Some(c) = s.max_condition {
            if !(c.is_finite() && c >= 1.0) {
                return Err(Error::invalid("max_condition", c, "a finite number ≥ 1"));
            }
        }
        if !(s.certify_gap.is_finite() && s.certify_gap >= certify::MIN_GAP && s.certify_gap <= 1.0)
        {
            return Err(Error::invalid(
                "certify_gap",
                crate::numbers::number(s.certify_gap),
                format!(
                    "[{}, 1]: the undecided volume as a fraction of the inner volume (0.01 for 1 %); below {} the rounding margins of the bounds leave more undecided than the gap allows",
                    crate::numbers::number(certify::MIN_GAP),
                    crate::numbers::number(certify::MIN_GAP)
                ),
            ));
        }
        if s.certify_max_boxes == 0 {
            return Err(Error::invalid(
                "certify_max_boxes",
                0,
                "1 or more boxes (the most box classifications a certification may make)",
            ));
        }
        if (s.certify || s.certify_boxes) && s.max_condition.is_some() {
            return Err(Error::invalid(
                "certify",
                "true",
                "false when max_condition is set: a condition-number limit is not bounded over a box",
            ));
        }
        if s.max_points == 0 {
            return Err(Error::invalid("max_points", 0, "1 or more grid nodes"));
        }
        // Rotations of the cone: the vertical and every ring's azimuths, each
        // with its spins (a last ring at ϑmax counted when it is not a multiple).
        let spins = (1 + s.spin_search_deg.len()) as f64;
        let per_ring = s.azimuths as f64;
        let rings = if s.theta_max_deg > 0.0 {
            (s.theta_max_deg / s.theta_step_deg + 1e-9).floor() + 1.0
        } else {
            0.0
        };
        let rotations = (1.0 + rings * per_ring) * spins;
        if rotations > MAX_DIRECTIONS as f64 {
            // Rings allowed: (1 + r·azimuths)·spins ≤ MAX, and r = ⌊ϑ/Δϑ⌋ + 1.
            let r_max = ((MAX_DIRECTIONS as f64 / spins - 1.0) / per_ring).floor();
            let allowed = if r_max >= 2.0 {
                format!(
                    "at least {} here: the cone would have about {rotations:.3e} tool rotations (at most {MAX_DIRECTIONS})",
                    crate::numbers::number_up(s.theta_max_deg / (r_max - 1.0), 4)
                )
            } else {
                format!(
                    "no step fits: {} azimuths × {} spins already exceed {MAX_DIRECTIONS} rotations; use fewer",
                    s.azimuths,
                    spins
                )
            };
            return Err(Error::invalid(
                "theta_step_deg",
                crate::numbers::number(s.theta_step_deg),
                allowed,
            ));
        }
        s.validate_statics()?;
        for (i, v) in s.spin_search_deg.iter().enumerate() {
            if !(v.is_finite() && (-180.0..=180.0).contains(v)) {
                return Err(Error::invalid(
                    format!("spin_search_deg[{i}]"),
                    v,
                    "[-180, 180]",
                ));
            }
        }
        Ok(())
    }

    /// `statics_twist` and `color_by`: sizes finite and ≥ 0, a figure by
    /// one of its names, both only with `statics` (errors name the key
    /// from the top of the study file, `workspace.statics_twist.speed_mm_s`).
    fn validate_statics(&self) -> Result<()> {
        if let Some(t) = &self.statics_twist {
            if !self.statics {
                return Err(Error::invalid(
                    "workspace.statics_twist",
                    format!(
                        "{{speed_mm_s: {}, rate_deg_s: {}}}",
                        crate::numbers::number(t.speed_mm_s),
                        crate::numbers::number(t.rate_deg_s)
                    ),
                    "only with workspace.statics: true (the tool twist of the statics figures over the workspace)",
                ));
            }
            t.check("workspace.statics_twist")?;
        }
        if let Some(name) = &self.color_by {
            if self.color_by_figure().is_none() {
                return Err(Error::invalid(
                    "workspace.color_by",
                    format!("{name:?}"),
                    format!(
                        "a statics figure: {}",
                        crate::statics::Figure::columns_list()
                    ),
                ));
            }
            if !self.statics {
                return Err(Error::invalid(
                    "workspace.color_by",
                    name,
                    "only with workspace.statics: true (the section is coloured by a statics figure)",
                ));
            }
        }
        Ok(())
    }

    /// The figure of `color_by`, `None` without one or for a name that is
    /// none of a figure's ([`crate::statics::Figure::named`]).
    pub fn color_by_figure(&self) -> Option<crate::statics::Figure> {
        self.color_by
            .as_deref()
            .and_then(|n| crate::statics::Figure::named(n.trim()))
    }
}

/// The evaluation grid: nodes `(ix·step, iy·step, iz·step)` for every
/// integer index in the inclusive ranges `ix.0..=ix.1`, `iy.0..=iy.1`,
/// `iz.0..=iz.1`. Per-node arrays (levels, failure codes, slabs, pictures)
/// are z-fastest: `idx = ((ix−ix0)·ny + (iy−iy0))·nz + (iz−iz0)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Grid {
    /// Node spacing, in the design's length unit.
    pub step: f64,
    /// Inclusive x index range.
    pub ix: (i64, i64),
    /// Inclusive y index range.
    pub iy: (i64, i64),
    /// Inclusive z index range.
    pub iz: (i64, i64),
}

impl Grid {
    /// The smallest grid box covering `[lo, hi]`.
    pub(crate) fn covering(step: f64, lo: [f64; 3], hi: [f64; 3]) -> Self {
        let r = |a: f64, b: f64| ((a / step).floor() as i64, (b / step).ceil() as i64);
        Self {
            step,
            ix: r(lo[0], hi[0]),
            iy: r(lo[1], hi[1]),
            iz: r(lo[2], hi[2]),
        }
    }

    /// Number of nodes along x, y and z (0 for an empty range).
    pub fn dims(&self) -> (usize, usize, usize) {
        let n =
            |r: (i64, i64)| usize::try_from(r.1.saturating_sub(r.0).saturating_add(1)).unwrap_or(0);
        (n(self.ix), n(self.iy), n(self.iz))
    }

    /// The positions of a slab's nodes `(x, y, z)`, in the order of its
    /// `levels` and `failures` (y outer, z inner): the one expansion of a
    /// slab into nodes (the points table and the Python arrays use it).
    pub fn slab_positions(&self, ix: i64) -> impl Iterator<Item = [f64; 3]> + '_ {
        let (_, ny, nz) = self.dims();
        let x = ix as f64 * self.step;
        (0..ny).flat_map(move |j| {
            let y = (self.iy.0 + j as i64) as f64 * self.step;
            (0..nz).map(move |k| [x, y, (self.iz.0 + k as i64) as f64 * self.step])
        })
    }

    /// Number of nodes of one slab of constant x.
    pub(crate) fn slab_len(&self) -> u64 {
        let (_, b, c) = self.dims();
        b as u64 * c as u64
    }

    /// Total number of nodes.
    pub fn len(&self) -> u64 {
        let (a, b, c) = self.dims();
        a as u64 * b as u64 * c as u64
    }

    /// Total number of nodes as an array length, `None` if it overflows `usize`.
    pub(crate) fn node_count(&self) -> Option<usize> {
        let (a, b, c) = self.dims();
        a.checked_mul(b)?.checked_mul(c)
    }

    /// Whether the grid has no node.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Index of node `(ix, iy, iz)` in a per-node array, `None` outside.
    pub fn index(&self, ix: i64, iy: i64, iz: i64) -> Option<usize> {
        let (_, ny, nz) = self.dims();
        let off = |i: i64, r: (i64, i64)| {
            (r.0..=r.1)
                .contains(&i)
                .then(|| usize::try_from(i - r.0).ok())
                .flatten()
        };
        let (i, j, k) = (off(ix, self.ix)?, off(iy, self.iy)?, off(iz, self.iz)?);
        i.checked_mul(ny)?
            .checked_add(j)?
            .checked_mul(nz)?
            .checked_add(k)
    }

    /// Coordinates of the node at array index `idx`, `None` past the end.
    pub(crate) fn node(&self, idx: usize) -> Option<[f64; 3]> {
        let (_, ny, nz) = self.dims();
        if idx >= self.node_count()? {
            return None;
        }
        let k = idx % nz;
        let j = (idx / nz) % ny;
        let i = idx / (nz * ny);
        let s = self.step;
        Some([
            (self.ix.0 + i as i64) as f64 * s,
            (self.iy.0 + j as i64) as f64 * s,
            (self.iz.0 + k as i64) as f64 * s,
        ])
    }

    /// Whether the step is a finite positive number and the node count fits
    /// in memory indices.
    pub(crate) fn is_valid(&self) -> bool {
        self.step.is_finite() && self.step > 0.0 && self.node_count().is_some()
    }

    /// The index range along `axis` (`'x'`, `'y'` or `'z'`).
    pub(crate) fn range(&self, axis: char) -> Option<(i64, i64)> {
        match axis {
            'x' => Some(self.ix),
            'y' => Some(self.iy),
            'z' => Some(self.iz),
            _ => None,
        }
    }

    /// The index of the node plane along `axis` (`'x'`, `'y'` or `'z'`)
    /// nearest to the coordinate `value`. `None` for another axis name, a
    /// non-finite value, an invalid or empty grid, or a value more than half
    /// a step outside the grid.
    pub fn plane_index(&self, axis: char, value: f64) -> Option<i64> {
        let (lo, hi) = self.range(axis)?;
        if !self.is_valid() || self.is_empty() || !value.is_finite() {
            return None;
        }
        let f = (value / self.step).round();
        if f < lo as f64 - 0.5 || f > hi as f64 + 0.5 {
            return None;
        }
        Some((f as i64).clamp(lo, hi))
    }

    /// Node coordinates for the indices of `r`.
    pub(crate) fn coords(&self, r: (i64, i64)) -> Vec<f64> {
        (r.0..=r.1).map(|i| i as f64 * self.step).collect()
    }
}

/// Summary of one workspace evaluation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorkspaceSummary {
    /// Ring angles ϑ_k, degrees (`rings_deg[0] = 0`).
    pub rings_deg: Vec<f64>,
    /// Points whose level is at least k, per ring.
    pub counts: Vec<u64>,
    /// `counts · step³` per ring: V(ϑ_k).
    pub volumes: Vec<f64>,
    /// V(ϑmax).
    pub volume: f64,
    /// Grid nodes evaluated (the whole box).
    pub grid_points: u64,
    /// Points below ϑmax by the constraint that failed first (index =
    /// [`Failure`] code; `None` counts the full-level points).
    pub failure_counts: [u64; 7],
    /// Workspace points (level ≥ 0) found on the faces of the grid box; 0
    /// when the box contains the whole workspace.
    pub face_points: u64,
    /// The lowest point of the full-level workspace (smallest z, then x, y).
    pub lowest_point: Option<[f64; 3]>,
    /// Condition numbers at the vertical direction over the workspace
    /// (level ≥ 0): min, median, max (when `condition` is on).
    pub condition: Option<[f64; 3]>,
    #[serde(skip)]
    conditions: Vec<f32>,
    /// The grid.
    pub grid: Grid,
    /// Certified bounds of every level's volume (with `certify`).
    pub certificate: Option<certify::Certificate>,
}

impl WorkspaceSummary {
    fn new(rings_deg: Vec<f64>, grid: Grid) -> Self {
        let n = rings_deg.len();
        Self {
            rings_deg,
            counts: vec![0; n],
            volumes: vec![0.0; n],
            volume: 0.0,
            grid_points: 0,
            failure_counts: [0; 7],
            face_points: 0,
            lowest_point: None,
            condition: None,
            conditions: Vec::new(),
            grid,
            certificate: None,
        }
    }

    /// Adds one slab's points, a column at a time (counts over each
    /// column's bytes, which vectorise).
    pub(crate) fn add(&mut self, slab: &Slab) {
        let top = self.rings_deg.len() as i8 - 1;
        let (nx, ny, nz) = self.grid.dims();
        let on_x_face = slab.ix == self.grid.ix.0 || slab.ix == self.grid.ix.1 || nx == 1;
        let s = self.grid.step;
        self.grid_points += (ny * nz) as u64;
        for j in 0..ny {
            let col = j * nz..(j + 1) * nz;
            let (lv, fl) = (&slab.levels[col.clone()], &slab.failures[col]);
            let inside = lv.iter().filter(|&&l| l >= 0).count();
            if inside == 0 {
                // Every node below level 0: only the failure counts.
                self.add_failures(lv, fl, top);
                continue;
            }
            if top <= 8 {
                for (c, n) in self.counts.iter_mut().enumerate() {
                    *n += lv.iter().filter(|&&l| l >= c as i8).count() as u64;
                }
            } else {
                for &l in lv {
                    for c in &mut self.counts[..(l + 1).max(0) as usize] {
                        *c += 1;
                    }
                }
            }
            if !slab.condition.is_empty() {
                let cond = &slab.condition[j * nz..(j + 1) * nz];
                self.conditions.extend(
                    lv.iter()
                        .zip(cond)
                        .filter(|(&l, _)| l >= 0)
                        .map(|(_, &c)| c),
                );
            }
            self.face_points += if on_x_face || j == 0 || j + 1 == ny {
                inside as u64
            } else {
                (lv[0] >= 0) as u64 + (nz > 1 && lv[nz - 1] >= 0) as u64
            };
            self.add_failures(lv, fl, top);
            // The lowest full-level node of the column is its first.
            if let Some(k) = lv.iter().position(|&l| l >= top) {
                let p = [
                    slab.ix as f64 * s,
                    (self.grid.iy.0 + j as i64) as f64 * s,
                    (self.grid.iz.0 + k as i64) as f64 * s,
                ];
                let lower = match self.lowest_point {
                    None => true,
                    Some(q) => (p[2], p[0], p[1]) < (q[2], q[0], q[1]),
                };
                if lower {
                    self.lowest_point = Some(p);
                }
            }
        }
    }

    /// The failure counts of one column: the first failure of each node
    /// below the top level, `none` for the others (four interleaved
    /// histograms, so that equal codes in a row do not wait on each other).
    fn add_failures(&mut self, lv: &[i8], fl: &[u8], top: i8) {
        let mut h = [[0u32; 8]; 4];
        let key = |l: i8, f: u8| {
            if l < top {
                (f & 7) as usize
            } else {
                Failure::None as usize
            }
        };
        let (l4, f4) = (lv.chunks_exact(4), fl.chunks_exact(4));
        let (lr, fr) = (l4.remainder(), f4.remainder());
        for (l, f) in l4.zip(f4) {
            for q in 0..4 {
                h[q][key(l[q], f[q])] += 1;
            }
        }
        for (&l, &f) in lr.iter().zip(fr) {
            h[0][key(l, f)] += 1;
        }
        for (code, n) in self.failure_counts.iter_mut().enumerate() {
            *n += h.iter().map(|q| q[code] as u64).sum::<u64>();
        }
    }

    /// Adds one slab's figures counted from runs of nodes
    /// ([`Evaluator::slab_tally`]): what [`WorkspaceSummary::add`] adds for
    /// the slab's arrays (one level: the exact columns have one rotation).
    pub(crate) fn add_tally(&mut self, t: &SlabTally) {
        debug_assert_eq!(self.counts.len(), 1, "a tally has one level");
        self.grid_points += t.nodes;
        self.counts[0] += t.inside;
        for (n, m) in self.failure_counts.iter_mut().zip(&t.failure_counts) {
            *n += m;
        }
        self.face_points += t.face_points;
        if let Some(p) = t.lowest_point {
            let lower = match self.lowest_point {
                None => true,
                Some(q) => (p[2], p[0], p[1]) < (q[2], q[0], q[1]),
            };
            if lower {
                self.lowest_point = Some(p);
            }
        }
    }

    fn finish(&mut self) {
        if !self.conditions.is_empty() {
            let mut v = std::mem::take(&mut self.conditions);
            v.sort_by(f32::total_cmp);
            self.condition = Some([v[0] as f64, v[v.len() / 2] as f64, v[v.len() - 1] as f64]);
        }
        let s3 = self.grid.step.powi(3);
        self.volumes = self.counts.iter().map(|&c| c as f64 * s3).collect();
        self.volume = self.volumes.last().copied().unwrap_or(0.0);
    }
}

/// The summary's figures of one slab with one level (level 0 passes every
/// constraint, −1 fails one), counted a column at a time from runs of nodes
/// of one outcome ([`ColumnTally`]) rather than from the slab's arrays.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SlabTally {
    ix: i64,
    ny: usize,
    nz: usize,
    /// On a face of the grid box normal to x.
    on_x_face: bool,
    y0: i64,
    z0: i64,
    step: f64,
    nodes: u64,
    inside: u64,
    failure_counts: [u64; 7],
    face_points: u64,
    lowest_point: Option<[f64; 3]>,
}

impl SlabTally {
    pub(crate) fn new(grid: &Grid, ix: i64) -> Self {
        let (nx, ny, nz) = grid.dims();
        SlabTally {
            ix,
            ny,
            nz,
            on_x_face: ix == grid.ix.0 || ix == grid.ix.1 || nx == 1,
            y0: grid.iy.0,
            z0: grid.iz.0,
            step: grid.step,
            nodes: (ny * nz) as u64,
            inside: 0,
            failure_counts: [0; 7],
            face_points: 0,
            lowest_point: None,
        }
    }

    /// Adds column j (y index `iy0 + j`), as [`WorkspaceSummary::add`]
    /// counts a column: its workspace nodes, first failures, nodes on a
    /// face of the grid box, its lowest workspace node.
    pub(crate) fn add_column(&mut self, j: usize, c: &ColumnTally) {
        debug_assert_eq!(c.covered, self.nz, "the runs cover the column");
        self.inside += c.inside;
        for (n, m) in self.failure_counts.iter_mut().zip(&c.failures) {
            *n += m;
        }
        self.face_points += if self.on_x_face || j == 0 || j + 1 == self.ny {
            c.inside
        } else {
            c.ends.0 as u64 + (self.nz > 1 && c.ends.1) as u64
        };
        if let Some(k) = c.first {
            let s = self.step;
            let p = [
                self.ix as f64 * s,
                (self.y0 + j as i64) as f64 * s,
                (self.z0 + k as i64) as f64 * s,
            ];
            let lower = match self.lowest_point {
                None => true,
                Some(q) => (p[2], p[0], p[1]) < (q[2], q[0], q[1]),
            };
            if lower {
                self.lowest_point = Some(p);
            }
        }
    }
}

/// One column's runs of nodes `[a, b)` of one outcome, added in order of z.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ColumnTally {
    nz: usize,
    covered: usize,
    inside: u64,
    /// The first workspace node.
    first: Option<usize>,
    /// Whether the first and the last node are workspace nodes.
    ends: (bool, bool),
    failures: [u64; 7],
}

impl ColumnTally {
    pub(crate) fn new(nz: usize) -> Self {
        ColumnTally {
            nz,
            covered: 0,
            inside: 0,
            first: None,
            ends: (false, false),
            failures: [0; 7],
        }
    }

    /// The nodes `a..b` (after every node added so far) fail first with
    /// `f`, or pass every constraint for [`Failure::None`].
    #[inline]
    pub(crate) fn run(&mut self, a: usize, b: usize, f: Failure) {
        debug_assert!(a == self.covered && a < b && b <= self.nz, "runs in order");
        let n = (b - a) as u64;
        self.covered = b;
        self.failures[f as usize] += n;
        if f == Failure::None {
            self.inside += n;
            self.first.get_or_insert(a);
            self.ends.0 |= a == 0;
            self.ends.1 |= b == self.nz;
        }
    }
}

/// Evaluates the workspace of `design`: slabs of constant x are evaluated in
/// parallel (rayon) a batch at a time and handed to `sink` in x order, so
/// memory stays bounded by one batch whatever the grid size. `progress` is
/// called after each batch with the number of grid points done so far.
pub fn evaluate(
    design: &crate::geometry::Design,
    settings: &WorkspaceSettings,
    sink: impl FnMut(&Slab) -> Result<()>,
    progress: impl Fn(u64, u64),
) -> Result<WorkspaceSummary> {
    let keep = if settings.certify_boxes {
        certify::KeepBoxes::All
    } else {
        certify::KeepBoxes::None
    };
    evaluate_keeping(design, settings, keep, sink, progress)
}

/// [`evaluate`], keeping the certified boxes `keep` says (with `certify`;
/// e.g. those of the section plane, for its picture) rather than those of
/// `certify_boxes`.
pub(crate) fn evaluate_keeping(
    design: &crate::geometry::Design,
    settings: &WorkspaceSettings,
    keep: certify::KeepBoxes,
    mut sink: impl FnMut(&Slab) -> Result<()>,
    progress: impl Fn(u64, u64),
) -> Result<WorkspaceSummary> {
    evaluate_grid(design, settings, keep, Some(&mut sink), || Ok(()), progress)
}

/// [`evaluate`] when no sink needs the grid's nodes: the summary alone,
/// counted from runs of column nodes without node arrays where the exact
/// columns apply ([`Evaluator::slab_tally`]: model 1 at one orientation,
/// no condition numbers), else from the slabs. `after_slab` is called
/// after each slab (an error stops the evaluation, e.g. on Ctrl-C).
pub(crate) fn evaluate_summary(
    design: &crate::geometry::Design,
    settings: &WorkspaceSettings,
    keep: certify::KeepBoxes,
    after_slab: impl FnMut() -> Result<()>,
    progress: impl Fn(u64, u64),
) -> Result<WorkspaceSummary> {
    evaluate_grid(design, settings, keep, None, after_slab, progress)
}

/// The one batch loop of [`evaluate_keeping`] and [`evaluate_summary`]:
/// slabs handed to `sink` in x order, or (without a sink, where the
/// evaluator [`tallies`](Evaluator::tallies)) only counted.
#[allow(clippy::type_complexity)]
fn evaluate_grid(
    design: &crate::geometry::Design,
    settings: &WorkspaceSettings,
    keep: certify::KeepBoxes,
    mut sink: Option<&mut dyn FnMut(&Slab) -> Result<()>>,
    mut after_slab: impl FnMut() -> Result<()>,
    progress: impl Fn(u64, u64),
) -> Result<WorkspaceSummary> {
    use rayon::prelude::*;
    let ev = Evaluator::new(design, settings)?;
    let grid = ev.grid();
    let mut summary = WorkspaceSummary::new(ev.cone().rings_deg.clone(), grid);
    let xs: Vec<i64> = (grid.ix.0..=grid.ix.1).collect();
    let batch = (rayon::current_num_threads() * 4).max(1);
    let total = grid.len();
    let tally = sink.is_none() && ev.tallies();
    let mut done = 0u64;
    for chunk in xs.chunks(batch) {
        if tally {
            let tallies: Vec<Option<SlabTally>> =
                chunk.par_iter().map(|&ix| ev.slab_tally(ix)).collect();
            for (t, &ix) in tallies.iter().zip(chunk) {
                match t {
                    Some(t) => summary.add_tally(t),
                    None => summary.add(&ev.slab(ix)),
                }
                after_slab()?;
            }
            done += grid.slab_len() * chunk.len() as u64;
        } else {
            let slabs: Vec<Slab> = chunk.par_iter().map(|&ix| ev.slab(ix)).collect();
            for s in &slabs {
                summary.add(s);
                if let Some(sink) = sink.as_mut() {
                    sink(s)?;
                }
                after_slab()?;
                done += s.levels.len() as u64;
            }
        }
        progress(done, total);
    }
    summary.finish();
    if settings.certify || settings.certify_boxes {
        summary.certificate = Some(certify::certify(
            design,
            settings,
            keep,
            &certify::Unwatched,
        )?);
    }
    Ok(summary)
}

/// Checks a design's work before evaluating it: its grid has at most
/// `max_points` nodes (else an error naming `grid_step`, the estimate and
/// the smallest step allowed) and, when it certifies, its starting boxes
/// fit `certify_max_boxes` ([`certify::check_budget`]). Returns the node
/// count.
pub fn check_work(design: &crate::geometry::Design, settings: &WorkspaceSettings) -> Result<u64> {
    settings.validate()?;
    settings.check_grid_levels()?;
    check_grid_size(design, settings)?;
    let grid = grid_box(design, settings);
    if settings.certify || settings.certify_boxes {
        certify::check_budget(&grid, settings)?;
    }
    Ok(grid.len())
}

/// [`evaluate`] without a sink or progress: just the summary
/// ([`evaluate_summary`]).
pub fn volume(
    design: &crate::geometry::Design,
    settings: &WorkspaceSettings,
) -> Result<WorkspaceSummary> {
    let keep = if settings.certify_boxes {
        certify::KeepBoxes::All
    } else {
        certify::KeepBoxes::None
    };
    evaluate_summary(design, settings, keep, || Ok(()), |_, _| {})
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_keys_are_the_schemas() {
        let v = serde_json::to_value(WorkspaceSettings::default()).unwrap();
        let keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        let mut want = WorkspaceSettings::KEYS.to_vec();
        let mut got = keys.clone();
        want.sort_unstable();
        got.sort_unstable();
        assert_eq!(got, want);
    }

    #[test]
    fn plane_index_rounds_and_bounds() {
        let g = Grid {
            step: 2.0,
            ix: (-3, 3),
            iy: (0, 1),
            iz: (0, 0),
        };
        assert_eq!(g.plane_index('x', 0.9), Some(0));
        assert_eq!(g.plane_index('x', 1.1), Some(1));
        assert_eq!(g.plane_index('x', 6.9), Some(3));
        assert_eq!(g.plane_index('x', 8.0), None);
        assert_eq!(g.plane_index('w', 0.0), None);
        assert_eq!(g.plane_index('x', f64::NAN), None);
    }

    #[test]
    fn grid_index_and_node_agree() {
        let g = Grid {
            step: 0.5,
            ix: (-1, 1),
            iy: (2, 3),
            iz: (-2, 0),
        };
        let idx = g.index(1, 2, -1).expect("inside");
        assert_eq!(idx, (2 * 2) * 3 + 1);
        assert_eq!(g.node(idx), Some([0.5, 1.0, -0.5]));
        assert_eq!(g.index(2, 2, 0), None);
        assert_eq!(g.node(g.node_count().unwrap_or(0)), None);
    }
}
