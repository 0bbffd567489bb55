//! The statics figures over the workspace (issue #27): per ϑ level, the
//! worst value of every figure over the reachable grid nodes and the
//! orientations the evaluator checked for that level; per node, the worst
//! over its own level's orientations.
//!
//! Items: [`StaticsPlan`] (what to compute, built once), [`SlabStatics`]
//! (one slab's per-node figures and per-level worsts), [`LevelFigures`]
//! (the merged per-level answer), [`evaluate_statics`] (the grid and the
//! figures in one parallel pass), [`level_column`].
//!
//! **Definition.** A node of level `L ≥ 0` passes every direction of the
//! rings `0..=L` (with the rotation the evaluator accepted: spin 0, else
//! the first of the spin search that passes). For `k ≤ L` its worst at
//! level k is the worst of each figure ([`Figure::worst_is_largest`]) at
//! those rotations of the directions of rings `0..=k`, computed with
//! [`crate::statics::PoseLines::figures`]; the level-k figure is the worst
//! of that over the nodes of level ≥ k. A node's own figure is its worst
//! at its level L. Per node the worst grows (or stays) with k; per level
//! it need not, since a higher level has fewer nodes.
//!
//! Cost: the lines and one factorisation per reachable node and direction
//! of its rings (fixed-size, no allocation per pose); slabs run in
//! parallel as [`super::evaluate`] does. Within a slab the poses go to
//! [`crate::statics::lanes`] eight at a time (model 1's lines are built
//! there too), with the same figures, bit for bit, as one pose at a time.
//! The figures that need an eigenvalue or the duality search (the smallest
//! stiffnesses, the worst process deflections) are computed only where a
//! proven bound (`crate::statics::bounds`: a cheap one, then a tight one)
//! does not show them no worse than what they could change:
//! the node's running worst and, when no node values are kept, the worst
//! so far of every level the pose reaches (this slab's, and the slabs'
//! evaluated before it: [`crate::statics::Beyond`]). The worsts are
//! therefore the same as with every figure exact (a test checks it against
//! that loop).

use nalgebra::Vector3;

use super::{Evaluator, Slab, WorkspaceSettings, WorkspaceSummary};
use crate::error::Result;
use crate::geometry::Design;
use crate::pose::Pose;
use crate::statics::lanes::{Batch, LanePlan, Row, LANES, NF};
use crate::statics::{Beyond, Figure, PoseLines, StaticsInputs, ToolTwist};

/// The name of a figure's worst over a set of poses with its unit: the
/// per-level columns of `stewart workspace --statics` and the summary
/// columns of a workspace study (`force_worst_max_n`,
/// `stiffness_min_n_per_um`, `deflection_max_um`, `pose_error_max_um`).
pub fn level_column(f: Figure) -> String {
    format!("{}_{}", f.over_poses(), f.unit_suffix())
}

/// The worse of two values of figure `f` (NaN: no value).
#[inline]
fn worse(f_largest: bool, a: f64, b: f64) -> f64 {
    // `f64::max` and `min` return the other value where one is NaN.
    if f_largest {
        a.max(b)
    } else {
        a.min(b)
    }
}

/// Worst values of every figure of [`Figure::ALL`] ([`Row`]), NaN where
/// none.
const EMPTY: Row = [f64::NAN; NF];

/// What to compute over a workspace: the design, the inputs, the twist and
/// the figures they give.
#[derive(Debug, Clone)]
pub struct StaticsPlan {
    design: Design,
    inputs: StaticsInputs,
    twist: Option<ToolTwist>,
    /// The figures computed, in [`Figure::ALL`] order.
    figures: Vec<Figure>,
    /// Per computed figure, its index in [`Figure::ALL`].
    index: Vec<usize>,
    /// Per [`Figure::ALL`] index: computed.
    given: [bool; NF],
    largest: [bool; NF],
    /// Per-node values kept ([`StaticsPlan::keep_node_values`]).
    nodes: bool,
    /// The kernel's plan for eight poses at once.
    lanes: LanePlan,
}

impl StaticsPlan {
    /// The plan for `design` with `inputs` and an optional tool twist (for
    /// the actuator-speed figure): every figure whose inputs are given.
    pub fn new(design: &Design, inputs: &StaticsInputs, twist: Option<ToolTwist>) -> Self {
        let given = Figure::ALL.map(|f| f.available(inputs, twist.is_some()));
        Self {
            lanes: LanePlan::new(design, inputs, twist, given),
            design: design.clone(),
            inputs: *inputs,
            twist,
            figures: Figure::ALL
                .into_iter()
                .zip(given)
                .filter_map(|(f, g)| g.then_some(f))
                .collect(),
            index: (0..NF).filter(|&i| given[i]).collect(),
            given,
            largest: Figure::ALL.map(Figure::worst_is_largest),
            nodes: true,
        }
    }

    /// The figures computed, in [`Figure::ALL`] order.
    pub fn figures(&self) -> &[Figure] {
        &self.figures
    }

    /// Whether the per-node values are kept ([`SlabStatics::node`]): by
    /// default yes; without them (`false`: a caller that needs only the
    /// per-level worsts) more poses skip their costly figures, since a
    /// pose then only has to be evaluated exactly where it could change a
    /// level's worst.
    pub fn keep_node_values(mut self, keep: bool) -> Self {
        self.nodes = keep;
        self
    }

    /// The figures at one pose, as a row over [`Figure::ALL`].
    #[cfg(test)]
    fn row(&self, pose: &Pose) -> Row {
        let none = Beyond {
            cartesian: false,
            ..Beyond::NONE
        };
        self.row_beyond(pose, &none)
    }

    /// The figures at one pose, as a row over [`Figure::ALL`], each exact
    /// or NaN where a bound proves it no worse than `beyond` (see
    /// [`crate::statics::Beyond`]).
    #[inline]
    fn row_beyond(&self, pose: &Pose, beyond: &Beyond) -> Row {
        let pf = match PoseLines::at(&self.design, pose, self.inputs.unit) {
            Some(lines) => lines.figures_beyond(&self.inputs, beyond),
            None => crate::statics::pose_figures(&self.design, pose, &self.inputs),
        };
        let mut r = EMPTY;
        for (i, f) in Figure::ALL.into_iter().enumerate() {
            if self.given[i] {
                r[i] = f.value(&pf, self.twist.as_ref()).unwrap_or(f64::NAN);
            }
        }
        r
    }

    #[inline]
    fn merge_into(&self, acc: &mut Row, r: &Row) {
        for i in 0..NF {
            acc[i] = worse(self.largest[i], acc[i], r[i]);
        }
    }

    /// Per threshold figure ([`THRESHOLDS`]), the value a pose of ring `k`
    /// at a node of level `lev` must beat to change every one of the
    /// levels `k..=lev` (the least bad of them, each with its `seed`; NaN
    /// if one has none yet, and always NaN when node values are kept).
    fn level_bar(&self, levels: &[Row], seed: &[Row], k: usize, lev: usize) -> Bar {
        let mut bar = [f64::NAN; THRESHOLDS.len()];
        if self.nodes {
            return bar;
        }
        for (out, f) in bar.iter_mut().zip(THRESHOLDS) {
            let (i, largest) = (f as usize, self.largest[f as usize]);
            let mut b = f64::NAN;
            for j in k..=lev {
                let v = match seed.get(j) {
                    Some(s) => worse(largest, levels[j][i], s[i]),
                    None => levels[j][i],
                };
                if v.is_nan() {
                    b = f64::NAN;
                    break;
                }
                b = if j == k { v } else { worse(!largest, b, v) };
            }
            *out = b;
        }
        bar
    }

    /// The thresholds of a pose with the node's running worst `prefix` and
    /// the levels' `level_bar`: a value no worse than the node's worst
    /// changes nothing; without node values, neither does one no worse
    /// than every level it reaches.
    #[inline]
    fn bar(&self, prefix: &Row, level_bar: &Bar) -> Beyond {
        let at = |n: usize| {
            let i = THRESHOLDS[n] as usize;
            if self.nodes {
                prefix[i]
            } else {
                worse(self.largest[i], prefix[i], level_bar[n])
            }
        };
        Beyond {
            stiffness_min_n_per_um: at(0),
            stiffness_rot_min_n_m_per_urad: at(1),
            deflection_process_um: at(2),
            deflection_process_rot_urad: at(3),
            cartesian: false,
        }
    }

    /// The figures of one evaluated slab: per node of level L ≥ 0, the
    /// worst over the directions of rings `0..=k` for every k ≤ L, merged
    /// per level; and per node its own level's worst.
    ///
    /// `seed` (empty, or one row per level): worsts of poses of each
    /// level's set already known (the slabs before), which only sharpen
    /// the thresholds when no node values are kept.
    ///
    /// The poses go to [`crate::statics::lanes`] eight at a time, in the
    /// order of the nodes and their directions; each pose's thresholds are
    /// those known when it joins a batch (a lower bar than one pose at a
    /// time would have, so never a different worst).
    pub fn slab(&self, ev: &Evaluator, slab: &Slab, seed: &[Row]) -> SlabStatics {
        let cone = ev.cone();
        let n_levels = cone.rings_deg.len();
        let nf = self.figures.len();
        let mut st = SlabRun {
            plan: self,
            levels: vec![EMPTY; n_levels],
            nodes: vec![
                f64::NAN;
                if self.nodes {
                    slab.levels.len() * nf
                } else {
                    0
                }
            ],
            open: std::collections::VecDeque::new(),
            batch: Batch::new(),
            meta: Vec::with_capacity(LANES),
            rows: [EMPTY; LANES],
        };
        let grid = ev.grid();
        let positions = grid.slab_positions(slab.ix);
        for (n, (p, &lev)) in positions.zip(&slab.levels).enumerate() {
            if lev < 0 {
                continue;
            }
            let t = Vector3::new(p[0], p[1], p[2]);
            let lev = lev as usize;
            st.open.push_back(OpenNode {
                n,
                prefix: EMPTY,
                pending: 0,
                complete: false,
            });
            let mut d = 0usize;
            for (k, ring) in cone.rings.iter().enumerate().take(lev + 1) {
                // A pose of ring k reaches the node's worsts at rings k..=L
                // and, through them, the slab's level worsts k..=L (the
                // levels as the ring starts: a bar that is never higher).
                let level_bar = self.level_bar(&st.levels, seed, k, lev);
                for (a, dir) in ring.iter().enumerate() {
                    let which = if dir.rotations.len() > 1 {
                        ev.passing_rotation(&t, d).unwrap_or(0)
                    } else {
                        0
                    };
                    let pose = Pose {
                        t,
                        r: dir.rotations[which],
                    };
                    let bar = match st.open.back() {
                        Some(o) => self.bar(&o.prefix, &level_bar),
                        None => self.bar(&EMPTY, &level_bar),
                    };
                    st.push(pose, bar, k, a + 1 == ring.len());
                    d += 1;
                }
            }
            if let Some(o) = st.open.back_mut() {
                o.complete = true;
            }
            st.settle();
        }
        st.flush();
        SlabStatics {
            ix: slab.ix,
            n_figures: nf,
            nodes: st.nodes,
            levels: st.levels,
        }
    }
}

/// A node whose poses are not all evaluated yet.
struct OpenNode {
    /// Its index in the slab.
    n: usize,
    /// The worst over its poses evaluated so far.
    prefix: Row,
    /// Its poses in the batch.
    pending: usize,
    /// Whether every pose of it has joined a batch.
    complete: bool,
}

/// A pose waiting for its batch, in order (its node: the open nodes'
/// pending counts, front to back): the pose and threshold for the
/// one-pose path, its ring, and whether it ends its ring.
struct LaneMeta {
    pose: Pose,
    bar: Beyond,
    ring: usize,
    ends_ring: bool,
    /// The row of a pose without lines (rare: boxed, to keep the batch's
    /// bookkeeping small).
    row: Option<Box<Row>>,
}

/// The state of [`StaticsPlan::slab`].
struct SlabRun<'a> {
    plan: &'a StaticsPlan,
    levels: Vec<Row>,
    nodes: Vec<f64>,
    open: std::collections::VecDeque<OpenNode>,
    batch: Batch,
    meta: Vec<LaneMeta>,
    rows: [Row; LANES],
}

impl SlabRun<'_> {
    /// Adds a pose of the last open node; evaluates the batch when full.
    fn push(&mut self, pose: Pose, bar: Beyond, ring: usize, ends_ring: bool) {
        let plan = self.plan;
        // A pose without lines takes the one-pose path's row (no figure),
        // in its place in the order.
        let row = if plan.lanes.builds_lines() {
            // Model 1: the kernel builds the lines (a pose without them
            // comes back singular and takes the one-pose path).
            self.batch.push_pose(&pose, &bar);
            None
        } else {
            match PoseLines::unfactored(&plan.design, &pose, plan.inputs.unit) {
                Some(lines) => {
                    self.batch.push(&plan.lanes, &lines, &bar);
                    None
                }
                None => Some(Box::new(plan.row_beyond(&pose, &bar))),
            }
        };
        self.meta.push(LaneMeta {
            pose,
            bar,
            ring,
            ends_ring,
            row,
        });
        if let Some(o) = self.open.back_mut() {
            o.pending += 1;
        }
        if self.batch.is_full() {
            self.evaluate();
        }
    }

    /// Evaluates the batch and merges the rows of the poses in order.
    fn evaluate(&mut self) {
        let plan = self.plan;
        let regular = match self.batch.len() {
            0 => [false; LANES],
            _ => plan.lanes.rows(&mut self.batch, &mut self.rows),
        };
        let (mut at, mut lane) = (0usize, 0usize);
        for o in self.open.iter_mut() {
            while o.pending > 0 {
                let m = &self.meta[at];
                let row = match &m.row {
                    Some(r) => **r,
                    None => {
                        lane += 1;
                        if regular[lane - 1] {
                            self.rows[lane - 1]
                        } else {
                            plan.row_beyond(&m.pose, &m.bar)
                        }
                    }
                };
                plan.merge_into(&mut o.prefix, &row);
                if m.ends_ring {
                    plan.merge_into(&mut self.levels[m.ring], &o.prefix);
                }
                o.pending -= 1;
                at += 1;
            }
        }
        debug_assert_eq!((at, lane), (self.meta.len(), self.batch.len()));
        self.batch.clear();
        self.meta.clear();
        self.settle();
    }

    /// Writes and closes the nodes with every pose evaluated.
    fn settle(&mut self) {
        while let Some(o) = self.open.front() {
            if !(o.complete && o.pending == 0) {
                break;
            }
            if self.plan.nodes {
                let nf = self.plan.figures.len();
                let out = &mut self.nodes[o.n * nf..(o.n + 1) * nf];
                for (v, &i) in out.iter_mut().zip(&self.plan.index) {
                    *v = o.prefix[i];
                }
            }
            self.open.pop_front();
        }
    }

    /// Evaluates what is left.
    fn flush(&mut self) {
        if !self.meta.is_empty() {
            self.evaluate();
        }
        self.settle();
    }
}

/// The figures whose thresholds [`crate::statics::Beyond`] holds, in its
/// order: only these can skip work.
const THRESHOLDS: [Figure; 4] = [
    Figure::StiffnessMin,
    Figure::StiffnessRotMin,
    Figure::DeflectionProcess,
    Figure::DeflectionProcessRot,
];

/// A value per [`THRESHOLDS`] figure.
type Bar = [f64; THRESHOLDS.len()];

/// The statics figures of one slab.
#[derive(Debug, Clone, PartialEq)]
pub struct SlabStatics {
    /// x index of the slab.
    pub ix: i64,
    n_figures: usize,
    /// Per node (the slab's order, `j·nz + k`) and computed figure
    /// ([`StaticsPlan::figures`]): the worst over the node's own level's
    /// orientations, NaN for an unreachable node or a missing value;
    /// empty when the plan keeps no node values
    /// ([`StaticsPlan::keep_node_values`]).
    pub nodes: Vec<f64>,
    /// Per level, over [`Figure::ALL`].
    levels: Vec<Row>,
}

impl SlabStatics {
    /// The value of computed figure number `fi` at node `n` (NaN when the
    /// plan keeps no node values).
    pub fn node(&self, n: usize, fi: usize) -> f64 {
        self.nodes
            .get(n * self.n_figures + fi)
            .copied()
            .unwrap_or(f64::NAN)
    }
}

/// The statics figures per ϑ level over a workspace.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelFigures {
    /// The figures computed, in [`Figure::ALL`] order.
    pub figures: Vec<Figure>,
    /// Ring angles ϑ_k, degrees.
    pub rings_deg: Vec<f64>,
    /// `worst[k][i]`: the worst of `figures[i]` over the nodes of level
    /// ≥ k and the orientations of rings `0..=k` (`None`: no such node).
    pub worst: Vec<Vec<Option<f64>>>,
    rows: Vec<Row>,
    largest: [bool; NF],
}

impl LevelFigures {
    /// No slab yet.
    pub fn new(plan: &StaticsPlan, rings_deg: &[f64]) -> Self {
        Self {
            figures: plan.figures.clone(),
            rings_deg: rings_deg.to_vec(),
            worst: Vec::new(),
            rows: vec![EMPTY; rings_deg.len()],
            largest: plan.largest,
        }
    }

    /// Takes a slab's per-level worsts into account.
    pub fn add(&mut self, s: &SlabStatics) {
        for (acc, r) in self.rows.iter_mut().zip(&s.levels) {
            for i in 0..NF {
                acc[i] = worse(self.largest[i], acc[i], r[i]);
            }
        }
    }

    /// Fills [`LevelFigures::worst`] from the slabs added.
    pub fn finish(&mut self) {
        let idx: Vec<usize> = self
            .figures
            .iter()
            .map(|f| Figure::ALL.iter().position(|g| g == f).unwrap_or(0))
            .collect();
        self.worst = self
            .rows
            .iter()
            .map(|r| {
                idx.iter()
                    .map(|&i| (!r[i].is_nan()).then_some(r[i]))
                    .collect()
            })
            .collect();
    }

    /// The value of `figure` at level `k`, if computed and reached.
    pub fn get(&self, k: usize, figure: Figure) -> Option<f64> {
        let i = self.figures.iter().position(|&f| f == figure)?;
        self.worst.get(k)?.get(i).copied().flatten()
    }

    /// The values at the top level (ϑmax), per computed figure.
    pub fn top(&self) -> Vec<(Figure, Option<f64>)> {
        let k = self.rings_deg.len().saturating_sub(1);
        self.figures.iter().map(|&f| (f, self.get(k, f))).collect()
    }
}

/// [`super::evaluate`] with the statics figures: slabs of constant x are
/// evaluated with their figures in parallel (rayon) a batch at a time and
/// handed to `sink` in x order. No certification (the request certifies
/// after the grid).
pub fn evaluate_statics(
    design: &Design,
    settings: &WorkspaceSettings,
    plan: &StaticsPlan,
    mut sink: impl FnMut(&Slab, &SlabStatics) -> Result<()>,
    progress: impl Fn(u64, u64),
) -> Result<(WorkspaceSummary, LevelFigures)> {
    use rayon::prelude::*;
    let ev = Evaluator::new(design, settings)?;
    let grid = ev.grid();
    let mut summary = WorkspaceSummary::new(ev.cone().rings_deg.clone(), grid);
    let mut figures = LevelFigures::new(plan, &ev.cone().rings_deg);
    let xs: Vec<i64> = (grid.ix.0..=grid.ix.1).collect();
    let batch = (rayon::current_num_threads() * 4).max(1);
    let total = grid.len();
    let mut done = 0u64;
    for chunk in xs.chunks(batch) {
        // The worsts of the slabs before sharpen the thresholds.
        let seed = figures.rows.clone();
        let slabs: Vec<(Slab, SlabStatics)> = chunk
            .par_iter()
            .map(|&ix| {
                let s = ev.slab(ix);
                let st = plan.slab(&ev, &s, &seed);
                (s, st)
            })
            .collect();
        for (s, st) in &slabs {
            summary.add(s);
            figures.add(st);
            sink(s, st)?;
            done += s.levels.len() as u64;
        }
        progress(done, total);
    }
    summary.finish();
    figures.finish();
    Ok((summary, figures))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::StewartDesign;
    use crate::statics::{Actuators, Load};

    fn inputs() -> StaticsInputs {
        StaticsInputs {
            load: Some(Load {
                mass_kg: 20.0,
                com: Vector3::new(0.0, 0.0, 15.0),
                force_n: 100.0,
                moment_n_m: 5.0,
                ..Load::default()
            }),
            actuators: Actuators {
                stiffness_n_per_um: Some(50.0),
                max_force_n: Some(500.0),
                resolution_um: Some(0.5),
                ..Actuators::default()
            },
            ..StaticsInputs::default()
        }
    }

    #[test]
    fn figures_follow_the_inputs() {
        let d = Design::Stewart(StewartDesign::table1());
        let p = StaticsPlan::new(&d, &inputs(), None);
        assert!(p.figures().contains(&Figure::ForceWorstMax));
        assert!(p.figures().contains(&Figure::PayloadMax));
        assert!(!p.figures().contains(&Figure::StrutSpeedMax));
        assert!(!p.figures().contains(&Figure::ToolSpeedMax));
        let none = StaticsPlan::new(&d, &StaticsInputs::default(), None);
        assert!(none.figures().is_empty());
    }

    /// The streamed summary equals the plain evaluation's, and a spin
    /// search picks a passing rotation; per node the worst at its own level
    /// is at least as bad as at level 0 (a vertical-only recomputation).
    #[test]
    fn the_summary_is_the_plain_one_and_nodes_are_worst_at_their_level() {
        let d = Design::Stewart(StewartDesign::table1());
        let s = WorkspaceSettings {
            grid_step: 8.0,
            theta_max_deg: 10.0,
            azimuths: 6,
            spin_search_deg: vec![20.0],
            ..Default::default()
        };
        let plan = StaticsPlan::new(&d, &inputs(), None);
        let mut checked = 0;
        let ev = Evaluator::new(&d, &s).unwrap();
        let (summary, levels) = evaluate_statics(
            &d,
            &s,
            &plan,
            |slab, st| {
                for (n, p) in ev.grid().slab_positions(slab.ix).enumerate() {
                    if slab.levels[n] < 0 {
                        assert!(st.node(n, 0).is_nan());
                        continue;
                    }
                    let vertical = plan.row(&Pose {
                        t: Vector3::new(p[0], p[1], p[2]),
                        r: nalgebra::Matrix3::identity(),
                    });
                    for (fi, f) in plan.figures().iter().enumerate() {
                        let i = Figure::ALL.iter().position(|g| g == f).unwrap();
                        let (own, v) = (st.node(n, fi), vertical[i]);
                        assert!(
                            worse(f.worst_is_largest(), own, v) == own,
                            "{f:?}: {own} vs {v}"
                        );
                    }
                    checked += 1;
                }
                Ok(())
            },
            |_, _| {},
        )
        .unwrap();
        assert!(checked > 50);
        assert_eq!(summary, super::super::volume(&d, &s).unwrap());
        assert_eq!(levels.worst.len(), summary.rings_deg.len());
        assert!(levels.get(0, Figure::ForceWorstMax).unwrap() > 0.0);
    }

    /// The thresholds change nothing: the per-level worsts (with and
    /// without node values) and the node values equal, exactly, those of a
    /// plain loop that evaluates every figure exactly at every reachable
    /// node and direction: both models with their 6-6 and shared-joint
    /// layouts, a payload with and without process loads, an elastic strut
    /// with a spin search, and seeded random model-1 designs.
    #[test]
    fn thresholds_give_the_exhaustive_worsts() {
        assert!(Figure::ALL
            .iter()
            .enumerate()
            .all(|(i, &f)| f as usize == i));
        let mut elastic = inputs();
        elastic.actuators.ea_n = Some(3e6);
        elastic.actuators.max_speed_mm_s = Some(40.0);
        let mut no_process = inputs();
        if let Some(load) = no_process.load.as_mut() {
            load.force_n = 0.0;
            load.moment_n_m = 0.0;
        }
        let mut cases = vec![(
            Design::Stewart(StewartDesign::table1()),
            elastic,
            vec![15.0],
        )];
        for (_, d) in crate::statics::test_support::cases() {
            cases.push((d.clone(), inputs(), vec![]));
            cases.push((d, no_process, vec![]));
        }
        let mut rng = crate::rng::SplitMix64::new(31);
        for _ in 0..3 {
            let t1 = crate::geometry::StewartParams::table1();
            let p = crate::geometry::StewartParams {
                r1: t1.r1 * rng.range(0.9, 1.1),
                r2: t1.r2 * rng.range(0.9, 1.1),
                phi_deg: rng.range(0.0, 30.0),
                theta_deg: rng.range(0.0, 30.0),
                ..t1
            };
            let joint = crate::geometry::JointAxis::HomeStrut;
            if let Ok(d) = StewartDesign::from_params(&p, joint) {
                cases.push((Design::Stewart(d), inputs(), vec![]));
            }
        }
        assert!(cases.len() >= 13, "{}", cases.len());
        for (d, inputs, spins) in cases {
            let s = WorkspaceSettings {
                grid_step: 4.0,
                theta_max_deg: 15.0,
                azimuths: 8,
                spin_search_deg: spins,
                ..Default::default()
            };
            let twist = ToolTwist {
                speed_mm_s: 10.0,
                rate_deg_s: 5.0,
            };
            let plan = StaticsPlan::new(&d, &inputs, Some(twist));
            let ev = Evaluator::new(&d, &s).unwrap();
            let cone = ev.cone();
            let n_levels = cone.rings_deg.len();
            // The exhaustive loop.
            let mut want = vec![EMPTY; n_levels];
            let mut want_nodes = Vec::new();
            let grid = ev.grid();
            for ix in grid.ix.0..=grid.ix.1 {
                let slab = ev.slab(ix);
                for (p, &lev) in grid.slab_positions(ix).zip(&slab.levels) {
                    if lev < 0 {
                        continue;
                    }
                    let t = Vector3::new(p[0], p[1], p[2]);
                    let mut node = EMPTY;
                    let mut dn = 0;
                    for (k, ring) in cone.rings.iter().enumerate().take(lev as usize + 1) {
                        for dir in ring {
                            let which = match dir.rotations.len() > 1 {
                                true => ev.passing_rotation(&t, dn).unwrap_or(0),
                                false => 0,
                            };
                            let r = plan.row(&Pose {
                                t,
                                r: dir.rotations[which],
                            });
                            plan.merge_into(&mut node, &r);
                            dn += 1;
                        }
                        plan.merge_into(&mut want[k], &node);
                    }
                    want_nodes.push(node);
                }
            }
            for keep in [true, false] {
                let plan = plan.clone().keep_node_values(keep);
                let mut nodes = Vec::new();
                let (_, got) = evaluate_statics(
                    &d,
                    &s,
                    &plan,
                    |slab, st| {
                        for (n, &lev) in slab.levels.iter().enumerate() {
                            if lev >= 0 && keep {
                                nodes.push(
                                    (0..plan.figures().len())
                                        .map(|fi| st.node(n, fi))
                                        .collect::<Vec<_>>(),
                                );
                            }
                        }
                        Ok(())
                    },
                    |_, _| {},
                )
                .unwrap();
                assert_eq!(got.rows.len(), n_levels);
                for (k, (g, w)) in got.rows.iter().zip(&want).enumerate() {
                    for i in 0..NF {
                        assert!(
                            g[i] == w[i] || (g[i].is_nan() && w[i].is_nan()),
                            "keep {keep}, level {k}, {:?}: {} vs {}",
                            Figure::ALL[i],
                            g[i],
                            w[i]
                        );
                    }
                }
                if keep {
                    assert_eq!(nodes.len(), want_nodes.len());
                    for (g, w) in nodes.iter().zip(&want_nodes) {
                        for (fi, &i) in plan.index.iter().enumerate() {
                            assert!(g[fi] == w[i] || (g[fi].is_nan() && w[i].is_nan()));
                        }
                    }
                }
            }
            assert!(plan.figures().contains(&Figure::StrutSpeedMax));
        }
    }

    /// The bench's comparison (`workspace_statics`: Table 1 at grid step 3
    /// with the figures of `examples/payload.yaml`, per-level worsts only,
    /// against the plain [`super::super::volume`]) with the two alternated
    /// in one process, the best of 25 runs each, which a shared machine's
    /// load disturbs less than two separate timings. By hand:
    /// `cargo test --release --lib statics_levels::tests::timing --
    /// --ignored --nocapture`.
    #[test]
    #[ignore = "timing, run by hand"]
    fn timing_of_the_levels_against_the_plain_grid() {
        use std::hint::black_box;
        use std::time::Instant;
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/payload.yaml");
        let file = crate::DesignSpec::load_file_with_inputs(&path).unwrap();
        let s = WorkspaceSettings {
            grid_step: 3.0,
            ..Default::default()
        };
        let plan = StaticsPlan::new(&file.design, &file.inputs, None).keep_node_values(false);
        let (mut plain, mut statics) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..25 {
            let t = Instant::now();
            black_box(super::super::volume(&file.design, &s).unwrap());
            plain = plain.min(t.elapsed().as_secs_f64());
            let t = Instant::now();
            black_box(evaluate_statics(&file.design, &s, &plan, |_, _| Ok(()), |_, _| {}).unwrap());
            statics = statics.min(t.elapsed().as_secs_f64());
        }
        println!(
            "plain {:.2} ms, statics {:.2} ms: {:.2}x",
            plain * 1e3,
            statics * 1e3,
            statics / plain
        );
    }
}
