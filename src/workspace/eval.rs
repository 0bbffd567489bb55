//! The per-point evaluator: precomputed rotations per tool direction, fixed
//! arrays, early exit on the first violated constraint, no allocation per
//! point.

use nalgebra::Vector3;

mod box_cuts;
mod box_distance;
mod box_proof;
mod exact_column;

use exact_column::Run;

pub(crate) use box_cuts::PartVolumes;
pub(crate) use box_proof::{OpenList, PoseBox};

use super::guideway_column::{GuidewayColumn, Set};
use super::{ColumnTally, Cone, DistanceSolver, Grid, SlabTally, WorkspaceSettings};
use crate::conditioning::{plucker_condition, Moments};
use crate::constraints::distance::{segment_distance_sq, strut_pair_distance_sq, ClarabelDistance};
use crate::constraints::Failure;
use crate::error::Result;
use crate::geometry::{Design, Joints, SharedEnd};
use crate::ik::guideway_roots;

/// One slab of constant x: per (y, z) node the level (−1 … K) and the first
/// failed constraint, indexed `j · nz + k`.
#[derive(Debug, Clone, PartialEq)]
pub struct Slab {
    /// x index of the slab.
    pub ix: i64,
    /// Level per node: the index of the largest ring fully satisfied, −1 if
    /// even the vertical fails.
    pub levels: Vec<i8>,
    /// [`Failure`] code per node (0 for a node that satisfies every ring).
    pub failures: Vec<u8>,
    /// Jacobian condition number at the vertical direction per node (NaN
    /// where the vertical fails); empty unless the `condition` setting is on.
    pub condition: Vec<f32>,
}

/// Rotated platform data of one rotation: `R·a_i`, `R·axis_i`, and per
/// strut pair the projections `n_ij·(R·a_i)`, `n_ij·(R·a_j)` on the pair's
/// separating axis.
#[derive(Debug, Clone, Copy)]
struct Rot {
    ra: Joints,
    /// `R·a_i` by coordinate.
    px: [f64; 6],
    py: [f64; 6],
    pz: [f64; 6],
    /// `R·axis_i` by coordinate.
    qx: [f64; 6],
    qy: [f64; 6],
    qz: [f64; 6],
    /// `n_p·(R·a_i)` for pair p = (i, j).
    sep_i: [f64; 15],
    /// `n_p·(R·a_j)` for pair p = (i, j).
    sep_j: [f64; 15],
}

impl Rot {
    /// The rotated data of rotation `r`.
    #[inline]
    fn new(
        r: &nalgebra::Matrix3<f64>,
        platform: &Joints,
        platform_axes: &Joints,
        axes_sep: &[Vector3<f64>; 15],
    ) -> Self {
        let ra = platform.map(|a| r * a);
        let rax = platform_axes.map(|x| r * x);
        Rot {
            ra,
            px: ra.map(|v| v.x),
            py: ra.map(|v| v.y),
            pz: ra.map(|v| v.z),
            qx: rax.map(|v| v.x),
            qy: rax.map(|v| v.y),
            qz: rax.map(|v| v.z),
            sep_i: std::array::from_fn(|p| axes_sep[p].dot(&ra[PAIRS[p].0])),
            sep_j: std::array::from_fn(|p| axes_sep[p].dot(&ra[PAIRS[p].1])),
        }
    }
}

/// The 15 strut pairs.
const PAIRS: [(usize, usize); 15] = [
    (0, 1),
    (0, 2),
    (0, 3),
    (0, 4),
    (0, 5),
    (1, 2),
    (1, 3),
    (1, 4),
    (1, 5),
    (2, 3),
    (2, 4),
    (2, 5),
    (3, 4),
    (3, 5),
    (4, 5),
];

/// Separating axes of the strut pairs: the unit vector from strut i's to
/// strut j's closest point at the home pose. Projection onto a unit vector
/// is 1-Lipschitz, so when the projected intervals of two struts are at
/// least D apart the struts are too, and the exact distance is skipped. This
/// is only a shortcut: when the test does not separate, the exact distance
/// decides.
fn separating_axes(design: &Design) -> [Vector3<f64>; 15] {
    let home = design.home_pose();
    let r = crate::ik::ik(design, &home);
    PAIRS.map(|(i, j)| {
        let (si, sj) = (&r.struts[i], &r.struts[j]);
        let (s, t, _) = crate::constraints::distance::closest_params(
            &si.base_joint,
            &si.platform_joint,
            &sj.base_joint,
            &sj.platform_joint,
        );
        let p = si.base_joint + s * (si.platform_joint - si.base_joint);
        let q = sj.base_joint + t * (sj.platform_joint - sj.base_joint);
        let n = q - p;
        let len = n.norm();
        if len > 1e-12 {
            n / len
        } else {
            Vector3::z()
        }
    })
}

/// The design's model as the evaluator uses it: the base joints and squared
/// strut limits of the Stewart platform (model 1), or the guideways of the
/// fixed-strut hexapod (model 2) with what its tests need precomputed.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // one per evaluator
enum PreparedModel {
    Stewart {
        base: Joints,
        lmin2: f64,
        lmax2: f64,
        lmax: f64,
        /// z of the base plane (lowest base joint).
        z0: f64,
    },
    Guideway {
        bp: Joints,
        u: Joints,
        /// `|u_i|²`.
        uu: [f64; 6],
        /// `|u_i|` and `u_i/|u_i|`.
        unit: [(f64, Vector3<f64>); 6],
        /// Per guideway, `û·n` and `n − (û·n)·û` of the base joint axis n.
        base_perp: [(f64, Vector3<f64>); 6],
        l: f64,
        root_low: bool,
        /// z of the base plane (lowest guideway end).
        z0: f64,
    },
}

/// A prepared workspace evaluator for one design and one set of settings.
#[derive(Debug)]
pub struct Evaluator {
    model: PreparedModel,
    axb: Joints,
    cos_psi: f64,
    rots: Vec<Rot>,
    /// Per direction, its range in `rots`.
    dir_rots: Vec<(usize, usize)>,
    /// Per rotation, its direction.
    dir_of_rot: Vec<u32>,
    /// Per ring, the end (exclusive) of its directions in `dir_rots`.
    ring_ends: Vec<usize>,
    diameter: f64,
    solver: DistanceSolver,
    clarabel: ClarabelDistance,
    axes_sep: [Vector3<f64>; 15],
    /// Per pair, the end its struts share by construction (3-6, 6-3 layouts).
    shared: [Option<SharedEnd>; 15],
    /// Model 2: per (strut i, guideway j) at index `6i + j`, a separating
    /// axis from the home pose and the guideway's projected interval.
    guide_sep: Vec<(Vector3<f64>, f64, f64)>,
    /// Model 1: `n_p·B_i` and `n_p·B_j` of the fixed base joints, per pair.
    base_sep: Option<([f64; 15], [f64; 15])>,
    grid: Grid,
    cone: Cone,
    /// The design, for the condition number (IK of the vertical pose).
    design: Design,
    /// Compute condition numbers.
    condition: bool,
    /// The `max_condition` constraint.
    max_condition: Option<f64>,
    /// Model 1 without spin search: `b_i − a_i`, the centres of the spheres
    /// that bound the vertical (R = I) strut lengths, for the column prefilter.
    lens: Option<Joints>,
    /// Model 2 without spin search: the guideways seen from the tool point,
    /// for the column prefilter ([`super::guideway_column`]).
    guide_cols: Option<[GuidewayColumn; 6]>,
    /// Skip the nodes that the column prefilters prove fail the vertical, and
    /// the directions that run proofs show to pass (off only in tests that
    /// compare against the full evaluation).
    pub(crate) prefilter: bool,
    /// Prove runs of column nodes (see [`Evaluator::column_nodes`]).
    runs: bool,
    /// Model 1 with one rotation (ϑmax = 0 without a spin search): the
    /// scale of the exact column sets ([`exact_column`]), `None` otherwise.
    exact_scale: Option<f64>,
}

/// Separating axes between each strut and each guideway at the home pose
/// (model 2), with the guideway's projection interval; empty for model 1.
fn guide_axes(design: &Design) -> Vec<(Vector3<f64>, f64, f64)> {
    let Design::Guideway(g) = design else {
        return Vec::new();
    };
    let r = crate::ik::ik(design, &design.home_pose());
    let mut out = Vec::with_capacity(36);
    for i in 0..6 {
        let (b, a) = (r.struts[i].base_joint, r.struts[i].platform_joint);
        for j in 0..6 {
            let (s, t, _) =
                crate::constraints::distance::closest_params(&b, &a, &g.bp[j], &g.bk[j]);
            let n = (g.bp[j] + t * (g.bk[j] - g.bp[j])) - (b + s * (a - b));
            let n = if n.norm() > 1e-12 {
                n.normalize()
            } else {
                Vector3::z()
            };
            let (x, y) = (n.dot(&g.bp[j]), n.dot(&g.bk[j]));
            out.push((n, x.min(y), x.max(y)));
        }
    }
    out
}

/// The grid box of a design's workspace. Every workspace point passes the
/// vertical direction; without spin search that is R = I, so the box of
/// the translation workspace at R = I bounds the workspace: for model 1
/// each `t + a_i` within lmax of `B_i`, for model 2 within l of guideway i.
/// With spin search, the general reach bound. One extra node on every side
/// so that the faces are provably outside.
pub(crate) fn grid_box(design: &Design, s: &WorkspaceSettings) -> Grid {
    let platform = *design.platform_joints();
    let spin = !s.spin_search_deg.iter().all(|&v| v == 0.0);
    let (lo, hi) = if spin {
        let (rho, zmin, zmax) = design.reach_bound();
        ([-rho, -rho, zmin], [rho, rho, zmax])
    } else {
        let mut lo = [f64::NEG_INFINITY; 3];
        let mut hi = [f64::INFINITY; 3];
        for i in 0..6 {
            let (a, b, r) = match design {
                Design::Stewart(d) => (d.base[i] - platform[i], d.base[i] - platform[i], d.lmax),
                Design::Guideway(d) => (d.bp[i] - platform[i], d.bk[i] - platform[i], d.l),
            };
            for c in 0..3 {
                lo[c] = lo[c].max(a[c].min(b[c]) - r);
                hi[c] = hi[c].min(a[c].max(b[c]) + r);
            }
        }
        (lo, hi)
    };
    let step = s.grid_step;
    Grid::covering(
        step,
        [lo[0] - step, lo[1] - step, lo[2] - step],
        [hi[0] + step, hi[1] + step, hi[2] + step],
    )
}

/// The node count of a grid in floating point (the integer product, and
/// even an index range of a saturated grid, may overflow).
fn node_count_f64(grid: &Grid) -> f64 {
    let (a, b, c) = grid.dims();
    a as f64 * b as f64 * c as f64
}

/// Refuses a design's grid with more nodes than `max_points`, naming the
/// estimate and the smallest step that fits (found by trying, since the
/// box's padding and rounding move with the step).
pub(crate) fn check_grid_size(design: &Design, s: &WorkspaceSettings) -> Result<()> {
    let max = s.max_points as f64;
    let nodes = node_count_f64(&grid_box(design, s));
    if nodes <= max {
        return Ok(());
    }
    let fits = |step: f64| {
        let t = WorkspaceSettings {
            grid_step: step,
            ..s.clone()
        };
        node_count_f64(&grid_box(design, &t)) <= max
    };
    // Double until the grid fits (from any step: 2¹⁰⁷⁵ spans every f64),
    // then halve the gap to the smallest step that fits.
    let (mut lo, mut hi) = (s.grid_step, s.grid_step);
    let mut found = false;
    for _ in 0..2100 {
        hi *= 2.0;
        if !hi.is_finite() {
            break;
        }
        if fits(hi) {
            found = true;
            break;
        }
        lo = hi;
    }
    if found {
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if fits(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
    }
    let hint = if found {
        // Rounded up, so the step named passes.
        let mut named = crate::numbers::number_up(hi, 4);
        if !named.parse::<f64>().is_ok_and(fits) {
            named = crate::numbers::number_up(hi * 1.001, 4);
        }
        format!("at least {named} for this design")
    } else {
        "no step fits: the smallest grid has 27 nodes".to_string()
    };
    Err(crate::error::Error::invalid(
        "grid_step",
        crate::numbers::number(s.grid_step),
        format!(
            "{hint}: the grid would have {nodes:.3e} nodes, more than max_points = {} (raise max_points to allow more)",
            s.max_points
        ),
    ))
}

impl Evaluator {
    /// Prepares the evaluator (validates the settings, builds the cone and the grid box).
    pub fn new(design: &Design, s: &WorkspaceSettings) -> Result<Self> {
        Self::build(design, s, true)
    }

    /// An evaluator of the cone's directions at given points
    /// ([`Evaluator::each_direction_rotation`], a required workspace): the
    /// cone and constraints of `s`, without the grid's node-count check
    /// (`max_points` bounds a grid, which this evaluator does not walk).
    pub(crate) fn for_points(design: &Design, s: &WorkspaceSettings) -> Result<Self> {
        Self::build(design, s, false)
    }

    /// An evaluator for single poses ([`Evaluator::check_pose`]): the
    /// constraints of `s` (strut diameter, distance solver) without a grid
    /// or a cone of tool directions.
    pub(crate) fn for_poses(design: &Design, s: &WorkspaceSettings) -> Result<Self> {
        let s = WorkspaceSettings {
            theta_max_deg: 0.0,
            ..s.clone()
        };
        Self::build(design, &s, false)
    }

    /// The first constraint that fails at `pose` — checked in the grid's
    /// order (actuator, joint cone, strut collision, base collision) by the
    /// grid's own code — or [`Failure::None`]. `max_condition` is not
    /// checked here (see [`Evaluator::condition_at`] for the grid's).
    #[inline]
    pub(crate) fn check_pose(&self, pose: &crate::pose::Pose) -> Failure {
        let axes = self.design.joint_axes();
        let rot = Rot::new(
            &pose.r,
            self.design.platform_joints(),
            &axes.platform,
            &self.axes_sep,
        );
        let nt: [f64; 15] = if self.diameter > 0.0 {
            std::array::from_fn(|p| self.axes_sep[p].dot(&pose.t))
        } else {
            [0.0; 15]
        };
        self.check(&pose.t, &nt, &rot)
    }

    fn build(design: &Design, s: &WorkspaceSettings, with_grid: bool) -> Result<Self> {
        s.validate()?;
        let cone = Cone::new(
            s.theta_max_deg,
            s.theta_step_deg,
            s.azimuths,
            s.tilt,
            &s.spin_search_deg,
        );
        let axes = design.joint_axes();
        let platform = *design.platform_joints();
        let mut rots = Vec::new();
        let mut dir_rots = Vec::new();
        let mut ring_ends = Vec::new();
        let axes_sep = separating_axes(design);
        let shared = PAIRS.map(|(i, j)| design.shared_end(i, j));
        for ring in &cone.rings {
            for d in ring {
                let start = rots.len();
                for r in &d.rotations {
                    rots.push(Rot::new(r, &platform, &axes.platform, &axes_sep));
                }
                dir_rots.push((start, rots.len()));
            }
            ring_ends.push(dir_rots.len());
        }
        let model = match design {
            Design::Stewart(d) => PreparedModel::Stewart {
                base: d.base,
                lmin2: d.lmin * d.lmin,
                lmax2: d.lmax * d.lmax,
                lmax: d.lmax,
                z0: d.base_plane_z(),
            },
            Design::Guideway(d) => PreparedModel::Guideway {
                bp: d.bp,
                u: std::array::from_fn(|i| d.bk[i] - d.bp[i]),
                uu: std::array::from_fn(|i| (d.bk[i] - d.bp[i]).norm_squared()),
                unit: std::array::from_fn(|i| {
                    let u = d.bk[i] - d.bp[i];
                    (u.norm(), u.normalize())
                }),
                base_perp: std::array::from_fn(|i| {
                    let uh = (d.bk[i] - d.bp[i]).normalize();
                    let un = uh.dot(&axes.base[i]);
                    (un, axes.base[i] - un * uh)
                }),
                l: d.l,
                root_low: d.root == crate::geometry::RootRule::LowS,
                z0: (0..6)
                    .map(|i| d.bp[i].z.min(d.bk[i].z))
                    .fold(f64::INFINITY, f64::min),
            },
        };
        let spin = !s.spin_search_deg.iter().all(|&v| v == 0.0);
        if with_grid {
            s.check_grid_levels()?;
            check_grid_size(design, s)?;
        }
        let grid = grid_box(design, s);
        let lens = match (design, spin) {
            (Design::Stewart(d), false) => Some(std::array::from_fn(|i| d.base[i] - platform[i])),
            _ => None,
        };
        let dir_of_rot = dir_rots
            .iter()
            .enumerate()
            .flat_map(|(d, &(r0, r1))| (r0..r1).map(move |_| d as u32))
            .collect();
        let guide_cols = match (design, spin) {
            (Design::Guideway(d), false) => Some(std::array::from_fn(|i| {
                GuidewayColumn::new(
                    &d.bp[i],
                    &(d.bk[i] - d.bp[i]),
                    &platform[i],
                    d.l,
                    d.root == crate::geometry::RootRule::LowS,
                )
            })),
            _ => None,
        };
        Ok(Self {
            design: design.clone(),
            condition: s.condition || s.max_condition.is_some(),
            max_condition: s.max_condition,
            model,
            axb: axes.base,
            cos_psi: design.psi_rad().map(f64::cos).unwrap_or(-2.0),
            rots,
            dir_rots,
            ring_ends,
            diameter: s.strut_diameter,
            solver: s.distance_solver,
            clarabel: ClarabelDistance::new(),
            axes_sep,
            shared,
            guide_sep: guide_axes(design),
            base_sep: match design {
                Design::Stewart(d) => Some((
                    std::array::from_fn(|p| axes_sep[p].dot(&d.base[PAIRS[p].0])),
                    std::array::from_fn(|p| axes_sep[p].dot(&d.base[PAIRS[p].1])),
                )),
                Design::Guideway(_) => None,
            },
            grid,
            cone,
            lens,
            guide_cols,
            dir_of_rot,
            prefilter: true,
            // With a strut diameter the proof's distances cost more than the
            // checks they save (measured: Table 1, 0.099 s without, 0.115 s with).
            runs: s.strut_diameter == 0.0,
            exact_scale: None,
        }
        .with_exact_columns())
    }

    /// Turns the exact columns on where they apply: model 1 with a single
    /// rotation (the constant-orientation workspace, ϑmax = 0 without a
    /// spin search).
    fn with_exact_columns(mut self) -> Self {
        if matches!(self.model, PreparedModel::Stewart { .. }) && self.rots.len() == 1 {
            self.exact_scale = Some(self.column_scale());
        }
        self
    }

    /// The grid box.
    pub fn grid(&self) -> Grid {
        self.grid
    }

    /// The tool-direction cone.
    pub(crate) fn cone(&self) -> &Cone {
        &self.cone
    }

    /// Evaluates one slab of constant x.
    pub fn slab(&self, ix: i64) -> Slab {
        let (_, ny, nz) = self.grid.dims();
        let mut levels = vec![-1i8; ny * nz];
        let mut failures = vec![Failure::StrutLength as u8; ny * nz];
        if let PreparedModel::Guideway { .. } = self.model {
            failures.fill(Failure::Guideway as u8);
        }
        let mut condition = if self.condition {
            vec![f32::NAN; ny * nz]
        } else {
            Vec::new()
        };
        let x = ix as f64 * self.grid.step;
        let mut scratch = (Vec::new(), Vec::new());
        for j in 0..ny {
            let col = j * nz..(j + 1) * nz;
            let cond = match self.condition {
                true => &mut condition[col.clone()],
                false => &mut [][..],
            };
            let (lv, fl) = (&mut levels[col.clone()], &mut failures[col]);
            self.column(x, j, lv, fl, cond, &mut scratch);
        }
        Slab {
            ix,
            levels,
            failures,
            condition,
        }
    }

    /// Level, first failure and (with `condition`) condition number of
    /// every node of the column of y index `iy0 + j` in the slab at x,
    /// into arrays of length nz that start as [`Evaluator::slab`] makes
    /// them (`cond` empty without `condition`); `scratch` is reused
    /// between columns.
    #[allow(clippy::type_complexity)]
    fn column(
        &self,
        x: f64,
        j: usize,
        levels: &mut [i8],
        failures: &mut [u8],
        condition: &mut [f32],
        (ranges, nodes): &mut (Vec<(usize, usize)>, Vec<(usize, i8, Failure)>),
    ) {
        let s = self.grid.step;
        let nz = levels.len();
        let y = (self.grid.iy.0 + j as i64) as f64 * s;
        if let (Some(scale), true) = (self.exact_scale, self.prefilter) {
            if self.exact_column((x, y), &self.rots[0], scale, levels, failures) {
                if self.condition {
                    self.column_condition(x, y, levels, failures, condition);
                }
                return;
            }
        }
        self.column_ranges(x, y, nz, ranges);
        nodes.clear();
        for &(k0, k1) in ranges.iter() {
            self.column_nodes(x, y, k0, k1, nodes);
        }
        for (k, mut lev, mut f) in nodes.iter().copied() {
            let z = (self.grid.iz.0 + k as i64) as f64 * s;
            let t = Vector3::new(x, y, z);
            if self.condition && lev >= 0 {
                let c = self.condition_at(&t);
                condition[k] = c as f32;
                if self.max_condition.is_some_and(|m| c.is_nan() || c > m) {
                    (lev, f) = (-1, Failure::Singularity);
                }
            }
            levels[k] = lev;
            failures[k] = f as u8;
        }
    }

    /// The tally of the column at (x, y) from its runs
    /// ([`Evaluator::column_runs`] with the one rotation), `None` where
    /// those are not found.
    fn column_tally_by_runs(
        &self,
        (x, y): (f64, f64),
        scale: f64,
        nz: usize,
    ) -> Option<ColumnTally> {
        let rot = &self.rots[0];
        let mut col = ColumnTally::new(nz);
        let exact = self.column_runs((x, y), rot, scale, nz, |a, b, run| match run {
            Run::All(f) => col.run(a, b, f),
            Run::Check => {
                for k in a..b {
                    col.run(k, k + 1, self.column_check((x, y), k, rot));
                }
            }
        });
        exact.then_some(col)
    }

    /// The tally of the column of y index `iy0 + j` in the slab at x from
    /// its node arrays ([`Evaluator::column`]), one level.
    fn column_tally_by_nodes(&self, x: f64, j: usize, nz: usize) -> ColumnTally {
        let (mut lv, mut fl) = (vec![-1i8; nz], vec![Failure::StrutLength as u8; nz]);
        let mut scratch = (Vec::new(), Vec::new());
        self.column(x, j, &mut lv, &mut fl, &mut [], &mut scratch);
        let mut col = ColumnTally::new(nz);
        for k in 0..nz {
            let f = match lv[k] >= 0 {
                true => Failure::None,
                false => Failure::from_code(fl[k]),
            };
            col.run(k, k + 1, f);
        }
        col
    }

    /// Whether [`Evaluator::slab_tally`] counts this evaluator's slabs:
    /// the exact columns (model 1, one rotation) without condition numbers.
    pub(crate) fn tallies(&self) -> bool {
        self.exact_scale.is_some() && self.prefilter && !self.condition
    }

    /// The summary's figures of one slab of constant x counted from the
    /// runs of its columns' nodes ([`Evaluator::column_runs`]) without
    /// node arrays: what [`WorkspaceSummary::add`](super::WorkspaceSummary)
    /// counts of [`Evaluator::slab`]. A column whose sets exceed their
    /// capacity is evaluated node by node. `None` unless
    /// [`Evaluator::tallies`].
    pub(crate) fn slab_tally(&self, ix: i64) -> Option<SlabTally> {
        let scale = self.exact_scale.filter(|_| self.tallies())?;
        let (_, ny, nz) = self.grid.dims();
        let mut tally = SlabTally::new(&self.grid, ix);
        let x = ix as f64 * self.grid.step;
        for j in 0..ny {
            let y = (self.grid.iy.0 + j as i64) as f64 * self.grid.step;
            let col = self
                .column_tally_by_runs((x, y), scale, nz)
                .unwrap_or_else(|| self.column_tally_by_nodes(x, j, nz));
            tally.add_column(j, &col);
        }
        Some(tally)
    }

    /// The condition number of every node of a column whose level is ≥ 0
    /// (and the `max_condition` constraint), as [`Evaluator::slab`] does.
    fn column_condition(&self, x: f64, y: f64, lv: &mut [i8], fl: &mut [u8], cond: &mut [f32]) {
        for k in 0..lv.len() {
            if lv[k] < 0 {
                continue;
            }
            let z = (self.grid.iz.0 + k as i64) as f64 * self.grid.step;
            let c = self.condition_at(&Vector3::new(x, y, z));
            cond[k] = c as f32;
            if self.max_condition.is_some_and(|m| c.is_nan() || c > m) {
                (lv[k], fl[k]) = (-1, Failure::Singularity as u8);
            }
        }
    }

    /// Level and first failure of the nodes `k0..k1` of the column at
    /// (x, y), pushed as `(k, level, failure)`: exactly [`Evaluator::point`]
    /// of each node, with the directions skipped that a proof over a run of
    /// nodes shows to pass at all of them. Every `RUN_NODES`-th node is
    /// evaluated in full; between two of them, the directions up to the
    /// lower of their levels (and on into the next ring) are proven over the
    /// segment of the nodes between ([`Evaluator::proven_dirs`] on a box of
    /// zero width in x and y), and those nodes start after the proven
    /// directions. A run proven short of that level is halved at a node
    /// evaluated in full, and each half is done alike. The proof is sound
    /// (see `box_proof`), so every node gets the level and failure of its
    /// full evaluation.
    fn column_nodes(
        &self,
        x: f64,
        y: f64,
        k0: usize,
        k1: usize,
        out: &mut Vec<(usize, i8, Failure)>,
    ) {
        /// Nodes per run: long enough that a proof pays off deep inside the
        /// workspace, short enough that few runs cross its boundary.
        const RUN_NODES: usize = 24;
        if k1 <= k0 {
            return;
        }
        if !(self.prefilter && self.runs) {
            out.extend((k0..k1).map(|k| self.node(x, y, k, 0)));
            return;
        }
        let mut a = self.node(x, y, k0, 0);
        out.push(a);
        let mut k = k0;
        while k + 1 < k1 {
            let kb = (k + RUN_NODES).min(k1 - 1);
            let b = self.node(x, y, kb, 0);
            out.push(b);
            self.column_run(x, y, (k + 1, kb), (a.1, b.1), 0, out);
            (a, k) = (b, kb);
        }
    }

    /// Level and first failure of node k of the column at (x, y), the
    /// directions before `first_dir` known to pass.
    #[inline]
    fn node(&self, x: f64, y: f64, k: usize, first_dir: usize) -> (usize, i8, Failure) {
        let z = (self.grid.iz.0 + k as i64) as f64 * self.grid.step;
        let (lev, f) = self.point_from(&Vector3::new(x, y, z), first_dir);
        (k, lev, f)
    }

    /// The nodes `i0..i1` between two nodes of levels `la` (node i0 − 1)
    /// and `lb` (node i1), the directions before `known` passing at all of
    /// them (see [`Evaluator::column_nodes`]).
    #[allow(clippy::too_many_arguments)]
    fn column_run(
        &self,
        x: f64,
        y: f64,
        (i0, i1): (usize, usize),
        (la, lb): (i8, i8),
        known: usize,
        out: &mut Vec<(usize, i8, Failure)>,
    ) {
        if i1 <= i0 {
            return;
        }
        if i1 - i0 <= 2 {
            out.extend((i0..i1).map(|k| self.node(x, y, k, known)));
            return;
        }
        let level = la.min(lb);
        let mut open = known;
        if level >= 0 {
            let z = |k: usize| (self.grid.iz.0 + k as i64) as f64 * self.grid.step;
            let bx = PoseBox::new([x, y, z(i0)], [x, y, z(i1 - 1)]);
            // Rings up to `level`, and on into the next one while it holds.
            let want = self.ring_ends[level as usize];
            let to = self.ring_ends[(level as usize + 1).min(self.ring_ends.len() - 1)];
            open = self.proven_dirs(&bx, known, to);
            if open >= want {
                out.extend((i0..i1).map(|k| self.node(x, y, k, open)));
                return;
            }
        }
        // Not proven (or a boundary between the ends): halve at a node.
        let mid = (i0 + i1) / 2;
        let m = self.node(x, y, mid, open);
        out.push(m);
        self.column_run(x, y, (i0, mid), (la, m.1), open, out);
        self.column_run(x, y, (mid + 1, i1), (m.1, lb), open, out);
    }

    /// The node ranges `[k0, k1)` of a column (sorted, disjoint) that can
    /// pass the vertical direction; the other nodes fail it with the failure
    /// the grid would find first (strut length for model 1, guideway for
    /// model 2).
    fn column_ranges(&self, x: f64, y: f64, nz: usize, out: &mut Vec<(usize, usize)>) {
        out.clear();
        if !self.prefilter {
            out.push((0, nz));
            return;
        }
        if let Some(cols) = &self.guide_cols {
            let mut set: Set = vec![(f64::NEG_INFINITY, f64::INFINITY)];
            for c in cols {
                set = super::guideway_column::intersect(&set, &c.z_set(x, y));
                if set.is_empty() {
                    return;
                }
            }
            let s = self.grid.step;
            let node = |z: f64, up: bool| -> i64 {
                // One node of margin; infinite ends clamp to the grid.
                let f = if up {
                    (z / s).ceil() + 2.0
                } else {
                    (z / s).floor() - 1.0
                };
                (f.clamp(-9.0e15, 9.0e15) as i64 - self.grid.iz.0).clamp(0, nz as i64)
            };
            for &(lo, hi) in &set {
                let (k0, k1) = (node(lo, false) as usize, node(hi, true) as usize);
                match out.last_mut() {
                    Some(last) if k0 <= last.1 => last.1 = last.1.max(k1),
                    _ if k0 < k1 => out.push((k0, k1)),
                    _ => {}
                }
            }
            return;
        }
        let (k0, k1) = self.column_range(x, y, nz);
        if k0 < k1 {
            out.push((k0, k1));
        }
    }

    /// The node range `[k0, k1)` of a column that can pass the vertical
    /// direction. Model 1 without spin search: outside the lens
    /// `|z − c_iz| ≤ √(lmax² − d_i²)` some strut is longer than lmax at R = I,
    /// so those nodes fail the vertical with a strut-length failure (exact;
    /// one node of margin on each side guards the rounding).
    fn column_range(&self, x: f64, y: f64, nz: usize) -> (usize, usize) {
        let (Some(c), PreparedModel::Stewart { lmax, .. }) = (&self.lens, &self.model) else {
            return (0, nz);
        };
        let mut zlo = f64::NEG_INFINITY;
        let mut zhi = f64::INFINITY;
        for ci in c {
            let d2 = (x - ci.x).powi(2) + (y - ci.y).powi(2);
            let h2 = lmax * lmax - d2;
            if h2 < 0.0 {
                return (0, 0);
            }
            let h = h2.sqrt();
            zlo = zlo.max(ci.z - h);
            zhi = zhi.min(ci.z + h);
        }
        if zlo > zhi {
            return (0, 0);
        }
        let s = self.grid.step;
        let k0 = ((zlo / s).floor() as i64 - 1 - self.grid.iz.0).clamp(0, nz as i64) as usize;
        let k1 = ((zhi / s).ceil() as i64 + 2 - self.grid.iz.0).clamp(0, nz as i64) as usize;
        (k0, k1)
    }

    /// Condition number of the Jacobian whose rows are the strut Plücker
    /// lines, at the vertical tool direction (R = I) with the tool at `t`:
    /// [`plucker_condition`] with moments about the base origin (≥ 1, ∞ at
    /// a singularity).
    pub(crate) fn condition_at(&self, t: &Vector3<f64>) -> f64 {
        let pose = crate::pose::Pose {
            t: *t,
            r: nalgebra::Matrix3::identity(),
        };
        let r = crate::ik::ik(&self.design, &pose);
        let base = r.struts.map(|s| s.base_joint);
        plucker_condition(
            &base,
            self.design.platform_joints(),
            &pose,
            Moments::BaseOrigin,
        )
    }

    /// Level and first failure of one tool-point position.
    pub fn point(&self, t: &Vector3<f64>) -> (i8, Failure) {
        self.point_from(t, 0)
    }

    /// [`Evaluator::point`] when the directions before `first_dir` (in
    /// ring order) are already known to pass at `t`.
    fn point_from(&self, t: &Vector3<f64>, first_dir: usize) -> (i8, Failure) {
        let nt: [f64; 15] = if self.diameter > 0.0 {
            std::array::from_fn(|p| self.axes_sep[p].dot(t))
        } else {
            [0.0; 15]
        };
        let mut d = first_dir;
        for (ring, &end) in self.ring_ends.iter().enumerate() {
            while d < end {
                let (r0, r1) = self.dir_rots[d];
                let mut first = Failure::None;
                let mut ok = false;
                for (n, rot) in self.rots[r0..r1].iter().enumerate() {
                    match self.check(t, &nt, rot) {
                        Failure::None => {
                            ok = true;
                            break;
                        }
                        f if n == 0 => first = f,
                        _ => {}
                    }
                }
                if !ok {
                    return (ring as i8 - 1, first);
                }
                d += 1;
            }
        }
        ((self.ring_ends.len() - 1) as i8, Failure::None)
    }

    /// The strut segments of the tool at `t` with the rotation of index
    /// `k` of [`Evaluator::each_direction_rotation`]; `None` where a
    /// guideway has no solution.
    pub(crate) fn struts_of_rotation(
        &self,
        t: &Vector3<f64>,
        k: usize,
    ) -> Option<super::required::Struts> {
        self.struts(t, &self.rots[k])
    }

    /// Calls `f` for every tool direction of the cone at `t`, in ring order,
    /// with the direction's result: `Ok(k)` when one of its rotations (spin
    /// 0, then the spin search) satisfies every constraint, `k` the index of
    /// the first that does in the cone's rotations flattened (ring by ring,
    /// direction by direction, spin 0 then the spin search), else the first
    /// failure of spin 0. No early exit across directions (the
    /// required-workspace coverage counts them all).
    pub(crate) fn each_direction_rotation(
        &self,
        t: &Vector3<f64>,
        mut f: impl FnMut(std::result::Result<usize, Failure>),
    ) {
        let nt: [f64; 15] = if self.diameter > 0.0 {
            std::array::from_fn(|p| self.axes_sep[p].dot(t))
        } else {
            [0.0; 15]
        };
        for &(r0, r1) in &self.dir_rots {
            let mut first = Failure::None;
            let mut passed = None;
            for (n, rot) in self.rots[r0..r1].iter().enumerate() {
                match self.check(t, &nt, rot) {
                    Failure::None => {
                        passed = Some(r0 + n);
                        break;
                    }
                    e if n == 0 => first = e,
                    _ => {}
                }
            }
            f(passed.ok_or(first));
        }
    }

    /// The index, among the rotations of direction `d` (ring order; spin 0
    /// first, then the spin search), of the first that satisfies every
    /// constraint at `t`, as [`Evaluator::point`] accepts it; `None` when
    /// none does.
    pub(crate) fn passing_rotation(&self, t: &Vector3<f64>, d: usize) -> Option<usize> {
        let nt: [f64; 15] = if self.diameter > 0.0 {
            std::array::from_fn(|p| self.axes_sep[p].dot(t))
        } else {
            [0.0; 15]
        };
        let (r0, r1) = *self.dir_rots.get(d)?;
        self.rots[r0..r1]
            .iter()
            .position(|rot| self.check(t, &nt, rot) == Failure::None)
    }

    /// The strut segments (base or slider end, platform end) of the tool at
    /// `t` with one rotation; `None` where a guideway has no solution.
    fn struts(&self, t: &Vector3<f64>, rot: &Rot) -> Option<super::required::Struts> {
        let mut out = [(Vector3::zeros(), Vector3::zeros()); 6];
        for i in 0..6 {
            let a = t + rot.ra[i];
            out[i] = match &self.model {
                PreparedModel::Stewart { base, .. } => (base[i], a),
                PreparedModel::Guideway {
                    bp, u, l, root_low, ..
                } => {
                    let (lo, hi) = guideway_roots(&bp[i], &u[i], &a, *l)?;
                    let s = if *root_low { lo } else { hi };
                    (bp[i] + s * u[i], a)
                }
            };
        }
        Some(out)
    }

    #[inline]
    fn check(&self, t: &Vector3<f64>, nt: &[f64; 15], rot: &Rot) -> Failure {
        // Struct-of-arrays over the six struts so the loops vectorise.
        let (mut wx, mut wy, mut wz, mut len2) =
            ([0.0f64; 6], [0.0f64; 6], [0.0f64; 6], [0.0f64; 6]);
        let mut sliders = [Vector3::zeros(); 6];
        let b: &Joints = match &self.model {
            PreparedModel::Stewart {
                base, lmin2, lmax2, ..
            } => {
                let mut l2 = [0.0f64; 6];
                for i in 0..6 {
                    wx[i] = t.x + rot.px[i] - base[i].x;
                    wy[i] = t.y + rot.py[i] - base[i].y;
                    wz[i] = t.z + rot.pz[i] - base[i].z;
                    l2[i] = wx[i] * wx[i] + wy[i] * wy[i] + wz[i] * wz[i];
                }
                let mut bad = false;
                for i in 0..6 {
                    bad |= (l2[i] < *lmin2) | (l2[i] > *lmax2);
                }
                if bad {
                    return Failure::StrutLength;
                }
                len2 = l2;
                base
            }
            PreparedModel::Guideway {
                bp,
                u,
                uu,
                l,
                root_low,
                ..
            } => {
                // `guideway_roots` for all six at once, branch-free so that
                // the loop vectorises (the same operations, so the same roots).
                let mut bad = false;
                let mut sv = [0.0f64; 6];
                let l2 = l * l;
                for i in 0..6 {
                    let px = t.x + rot.px[i] - bp[i].x;
                    let py = t.y + rot.py[i] - bp[i].y;
                    let pz = t.z + rot.pz[i] - bp[i].z;
                    let qb = px * u[i].x + py * u[i].y + pz * u[i].z;
                    let qc = (px * px + py * py + pz * pz) - l2;
                    let disc = qb * qb - uu[i] * qc;
                    let sq = disc.sqrt();
                    let q = if qb >= 0.0 { qb + sq } else { qb - sq };
                    let (r1, r2) = (q / uu[i], qc / q);
                    let (lo, hi) = if r1 <= r2 { (r1, r2) } else { (r2, r1) };
                    let lo = if q == 0.0 { 0.0 } else { lo };
                    let hi = if q == 0.0 { 0.0 } else { hi };
                    let s = if *root_low { lo } else { hi };
                    // disc < 0 makes s NaN, which is not in [0, 1].
                    bad |= !(0.0..=1.0).contains(&s);
                    sv[i] = s;
                }
                if bad {
                    return Failure::Guideway;
                }
                for i in 0..6 {
                    sliders[i] = bp[i] + sv[i] * u[i];
                    // w = a − slider, as `a − (B_p + s·u)`.
                    let a = t + rot.ra[i];
                    let w = a - sliders[i];
                    (wx[i], wy[i], wz[i], len2[i]) = (w.x, w.y, w.z, l2);
                }
                &sliders
            }
        };
        // Joint cones at the base and at the platform (the platform axes turn
        // with the platform): angle(w, axis) ≤ ψ ⇔ w·axis ≥ |w|·cos ψ, which
        // for ψ ≤ 90° is w·axis ≥ 0 and (w·axis)² ≥ |w|²·cos²ψ, and for
        // ψ > 90° is w·axis ≥ 0 or (w·axis)² ≤ |w|²·cos²ψ (no square root).
        let mut bad = false;
        let c2 = self.cos_psi * self.cos_psi;
        for i in 0..6 {
            let lc2 = len2[i] * c2;
            let cb = wx[i] * self.axb[i].x + wy[i] * self.axb[i].y + wz[i] * self.axb[i].z;
            let cp = wx[i] * rot.qx[i] + wy[i] * rot.qy[i] + wz[i] * rot.qz[i];
            if self.cos_psi >= 0.0 {
                bad |= (cb < 0.0) | (cp < 0.0) | (cb * cb < lc2) | (cp * cp < lc2);
            } else {
                bad |= ((cb < 0.0) & (cb * cb > lc2)) | ((cp < 0.0) & (cp * cp > lc2));
            }
        }
        if bad {
            return Failure::JointCone;
        }
        let w = |i: usize| Vector3::new(wx[i], wy[i], wz[i]);
        if self.diameter > 0.0 {
            let d2 = self.diameter * self.diameter;
            // Separating-axis gaps of all pairs (see `separating_axes`),
            // branch-free so that the loop vectorises.
            // Plain comparisons rather than f64::min/max: no NaN can occur here.
            #[inline(always)]
            fn lo(a: f64, b: f64) -> f64 {
                if a < b {
                    a
                } else {
                    b
                }
            }
            #[inline(always)]
            fn hi(a: f64, b: f64) -> f64 {
                if a > b {
                    a
                } else {
                    b
                }
            }
            let mut gap = [0.0f64; 15];
            match (&self.base_sep, self.solver) {
                (_, DistanceSolver::Clarabel) => {} // the reference stays pure: gap 0, exact check
                (Some((nbi, nbj)), _) => {
                    for p in 0..15 {
                        gap[p] =
                            lo(nbj[p], nt[p] + rot.sep_j[p]) - hi(nbi[p], nt[p] + rot.sep_i[p]);
                    }
                }
                (None, _) => {
                    for (p, &(i, j)) in PAIRS.iter().enumerate() {
                        let n = &self.axes_sep[p];
                        let (bi, bj) = (n.dot(&b[i]), n.dot(&b[j]));
                        gap[p] = lo(bj, nt[p] + rot.sep_j[p]) - hi(bi, nt[p] + rot.sep_i[p]);
                    }
                }
            }
            let mut need = 0u32;
            for p in 0..15 {
                need |= ((gap[p] < self.diameter) as u32) << p;
            }
            while need != 0 {
                let p = need.trailing_zeros() as usize;
                need &= need - 1;
                let (i, j) = PAIRS[p];
                let ai = b[i] + w(i);
                let aj = b[j] + w(j);
                let too_close = match (self.solver, self.shared[p]) {
                    // Struts on one joint: the exact closed form (point–segment).
                    (_, shared @ Some(_)) => {
                        strut_pair_distance_sq(&b[i], &ai, &b[j], &aj, shared) < d2
                    }
                    (DistanceSolver::ClosedForm, None) => {
                        segment_distance_sq(&b[i], &ai, &b[j], &aj) < d2
                    }
                    (DistanceSolver::Clarabel, None) => {
                        match self.clarabel.distance(&b[i], &ai, &b[j], &aj) {
                            Ok(dist) => dist < self.diameter,
                            // A failed reference solve falls back to the closed form.
                            Err(_) => segment_distance_sq(&b[i], &ai, &b[j], &aj) < d2,
                        }
                    }
                };
                if too_close {
                    return Failure::StrutCollision;
                }
            }
        }
        if let PreparedModel::Stewart { z0, .. } = &self.model {
            let floor = z0 + 0.5 * self.diameter;
            for i in 0..6 {
                // The platform end of every strut stays above the base
                // plane by half the strut diameter: the platform cannot
                // pass through its base (the mirror image below the base
                // has the same strut lengths).
                if b[i].z + wz[i] < floor {
                    return Failure::BaseCollision;
                }
            }
        }
        if let PreparedModel::Guideway { bp, u, z0, .. } = &self.model {
            let half = 0.5 * self.diameter;
            for i in 0..6 {
                // The platform end of every strut stays above the base plane
                // (the slider end is on its guideway, above it by construction).
                if b[i].z + wz[i] < z0 + half {
                    return Failure::BaseCollision;
                }
            }
            if half > 0.0 {
                let h2 = half * half;
                for i in 0..6 {
                    let ai = b[i] + w(i);
                    for j in 0..6 {
                        if j == i {
                            continue;
                        }
                        // Separating-axis shortcut, as for strut pairs.
                        let (n, gmin, gmax) = &self.guide_sep[i * 6 + j];
                        let (pb, pa) = (n.dot(&b[i]), n.dot(&ai));
                        if gmin - pb.max(pa) >= half || pb.min(pa) - gmax >= half {
                            continue;
                        }
                        if segment_distance_sq(&b[i], &ai, &bp[j], &(bp[j] + u[j])) < h2 {
                            return Failure::BaseCollision;
                        }
                    }
                }
            }
        }
        Failure::None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{GuidewayDesign, GuidewayParams, JointAxis, RootRule, StewartDesign};

    /// The fast paths (column prefilters, run proofs) change nothing: every
    /// slab (levels and first failures) equals the full evaluation, for both
    /// models, both root rules, a strut diameter, a spin search, and
    /// perturbed explicit joints.
    #[test]
    fn fast_paths_match_the_full_evaluation() {
        let mut designs = Vec::new();
        for offset in [60.0, 120.0] {
            let p = GuidewayParams {
                platform_offset_deg: offset,
                ..GuidewayParams::table2()
            };
            let d = GuidewayDesign::from_params(&p, RootRule::LowS, JointAxis::HomeStrut).unwrap();
            // The high-s rule on reversed guideways puts the sliders where
            // the low-s rule does (the parametric high-s workspace is empty).
            let mut rev = d.clone();
            std::mem::swap(&mut rev.bp, &mut rev.bk);
            rev.root = RootRule::HighS;
            designs.push(Design::Guideway(d));
            designs.push(Design::Guideway(rev));
        }
        let mut rng = crate::rng::SplitMix64::new(3);
        for _ in 0..3 {
            let mut d = GuidewayDesign::table2();
            for i in 0..6 {
                d.bp[i] += Vector3::new(rng.sym(4.0), rng.sym(4.0), rng.sym(4.0));
                d.bk[i] += Vector3::new(rng.sym(4.0), rng.sym(4.0), rng.sym(4.0));
            }
            designs.push(Design::Guideway(d));
        }
        designs.push(Design::Stewart(StewartDesign::table1()));
        for _ in 0..2 {
            let mut d = StewartDesign::table1();
            for i in 0..6 {
                d.base[i] += Vector3::new(rng.sym(3.0), rng.sym(3.0), rng.sym(3.0));
                d.platform[i] += Vector3::new(rng.sym(2.0), rng.sym(2.0), rng.sym(2.0));
            }
            designs.push(Design::Stewart(d));
        }
        for (n, design) in designs.into_iter().enumerate() {
            let s = WorkspaceSettings {
                grid_step: if n < 7 { 3.0 } else { 1.5 },
                strut_diameter: if [0, 5, 8].contains(&n) { 2.0 } else { 0.0 },
                spin_search_deg: if [1, 9].contains(&n) {
                    vec![30.0, -30.0]
                } else {
                    Vec::new()
                },
                ..Default::default()
            };
            let fast = Evaluator::new(&design, &s).unwrap();
            let mut full = Evaluator::new(&design, &s).unwrap();
            full.prefilter = false;
            let g = fast.grid();
            let mut inside = 0;
            for ix in g.ix.0..=g.ix.1 {
                let (a, b) = (fast.slab(ix), full.slab(ix));
                inside += b.levels.iter().filter(|&&l| l >= 0).count();
                if a != b {
                    let k = (0..b.levels.len())
                        .find(|&k| (a.levels[k], a.failures[k]) != (b.levels[k], b.failures[k]))
                        .unwrap_or(0);
                    panic!(
                        "design {n}, slab {ix}, node {k}: fast (level {}, failure {}) vs full ({}, {})",
                        a.levels[k], a.failures[k], b.levels[k], b.failures[k]
                    );
                }
            }
            assert!(inside > 100, "design {n}: only {inside} workspace nodes");
        }
    }
}
