//! Static FK comparison studies (paper §4, static conditions): a work unit
//! is a batch of [`POSES_PER_UNIT`] random poses of one design, solved with
//! every formulation × method × start. Tables: one row per solve
//! (`fk_static`) and one per formulation × method × start
//! (`fk_static_summary`, over all units).
//!
//! For N random reachable poses of a design, every algorithm × formulation
//! is started (a) from the home pose and (b) from a guess perturbed from the
//! true pose by a chosen amount. No I/O here.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::fk::{pose_error, FkSettings, Formulation, Method, Prepared};
use crate::geometry::Design;
use crate::ik::ik;
use crate::pose::{Pose, PoseDeg};
use crate::rng::{derive_seed, SplitMix64};
use crate::study::runner::{Kind, UnitContext};
use crate::study::Study;
use crate::table::Table;

/// The `fk_static:` section of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FkStaticSettings {
    /// Number of random reachable poses.
    pub poses: usize,
    /// Random poses: tool offset from home up to ± this in x and y.
    pub sample_xy: f64,
    /// Random poses: tool offset from home up to ± this in z.
    pub sample_z: f64,
    /// Random poses: roll, pitch, yaw up to ± this, degrees.
    pub sample_angle_deg: f64,
    /// Perturbed start: position offset (length of a random direction).
    pub perturb_position: f64,
    /// Perturbed start: angle offset per angle, degrees (random sign).
    pub perturb_angle_deg: f64,
    /// Formulations to compare.
    pub formulations: Vec<Formulation>,
    /// Methods to compare.
    pub methods: Vec<Method>,
    /// Iteration limit override (default: each method's own).
    pub max_iter: Option<usize>,
}

impl Default for FkStaticSettings {
    fn default() -> Self {
        Self {
            poses: 100,
            sample_xy: 10.0,
            sample_z: 8.0,
            sample_angle_deg: 15.0,
            perturb_position: 1.0,
            perturb_angle_deg: 3.0,
            formulations: Formulation::ALL.to_vec(),
            methods: Method::ALL.to_vec(),
            max_iter: None,
        }
    }
}

impl FkStaticSettings {
    /// Checks every value.
    pub fn validate(&self) -> Result<()> {
        if !(1..=1_000_000).contains(&self.poses) {
            return Err(Error::invalid("poses", self.poses, "1 to 1000000"));
        }
        for (k, v) in [
            ("sample_xy", self.sample_xy),
            ("sample_z", self.sample_z),
            ("sample_angle_deg", self.sample_angle_deg),
            ("perturb_position", self.perturb_position),
            ("perturb_angle_deg", self.perturb_angle_deg),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(k, v, "a finite number ≥ 0"));
            }
        }
        if self.formulations.is_empty() {
            return Err(Error::invalid(
                "formulations",
                "[]",
                "one or more of f1, f2, f3, f5",
            ));
        }
        if self.methods.is_empty() {
            return Err(Error::invalid(
                "methods",
                "[]",
                "one or more of nr, nr-const, powell, hooke-jeeves, steepest, dfp",
            ));
        }
        if let Some(m) = self.max_iter {
            if m == 0 {
                return Err(Error::invalid("max_iter", m, "1 or more"));
            }
        }
        Ok(())
    }
}

/// One solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FkStaticRow {
    /// Design id in the study.
    pub design_id: usize,
    /// Pose id within the design.
    pub pose_id: usize,
    /// Formulation.
    pub formulation: String,
    /// Method.
    pub method: String,
    /// `home` or `perturbed`.
    pub start: String,
    /// Solver status (`converged`, `iteration-limit`, …).
    pub status: String,
    /// Status is converged.
    pub converged: bool,
    /// Iterations.
    pub iterations: u64,
    /// Solve time, ns.
    pub solve_ns: u64,
    /// Final objective.
    pub objective: f64,
    /// Distance between the solved and the true tool point.
    pub position_error: f64,
    /// Rotation angle between the solved and the true orientation, degrees.
    pub angle_error_deg: f64,
    /// Converged with pose error > 1e-6: another assembly mode.
    pub wrong_mode: bool,
}

/// The base joints and lengths FK sees for a pose: model 1 its base joints
/// and strut lengths; model 2 the slider positions and the strut length.
pub(crate) fn fk_inputs(design: &Design, pose: &Pose) -> Option<([Vector3<f64>; 6], [f64; 6])> {
    let r = ik(design, pose);
    if !r.reachable {
        return None;
    }
    Some((r.struts.map(|s| s.base_joint), r.struts.map(|s| s.length)))
}

/// Random reachable poses around the home pose (at most 1000 tries per pose).
pub(crate) fn random_poses(design: &Design, s: &FkStaticSettings, seed: u64) -> Vec<Pose> {
    let home = design.home_pose();
    let mut rng = SplitMix64::new(seed);
    let mut out = Vec::with_capacity(s.poses);
    let mut tries = 0;
    while out.len() < s.poses && tries < 1000 * s.poses {
        tries += 1;
        let p = PoseDeg {
            x: home.t.x + rng.sym(s.sample_xy),
            y: home.t.y + rng.sym(s.sample_xy),
            z: home.t.z + rng.sym(s.sample_z),
            roll: rng.sym(s.sample_angle_deg),
            pitch: rng.sym(s.sample_angle_deg),
            yaw: rng.sym(s.sample_angle_deg),
        }
        .to_pose();
        if fk_inputs(design, &p).is_some() {
            out.push(p);
        }
    }
    out
}

/// Runs the comparison for one design: [`random_poses`], then
/// [`solve_pose`] for each (in parallel), with [`design_notes`].
pub fn run(
    design: &Design,
    design_id: usize,
    s: &FkStaticSettings,
    seed: u64,
) -> (Vec<FkStaticRow>, Vec<String>) {
    let poses = random_poses(design, s, seed);
    let rows = poses
        .par_iter()
        .enumerate()
        .flat_map_iter(|(pose_id, truth)| solve_pose(design, design_id, s, seed, pose_id, truth))
        .collect();
    (rows, design_notes(design, s, poses.len()))
}

/// What a user should know about a design's comparison: too few reachable
/// poses (`found` of the requested), formulations it cannot use.
pub(crate) fn design_notes(design: &Design, s: &FkStaticSettings, found: usize) -> Vec<String> {
    let mut notes = Vec::new();
    if found < s.poses {
        notes.push(format!(
            "only {found} of {} random poses were reachable",
            s.poses
        ));
    }
    let platform = *design.platform_joints();
    for &f in &s.formulations {
        if Prepared::new(&design_base_any(design), &platform, f).is_err() {
            notes.push(format!("{} skipped: needs a planar platform", f.name()));
        }
    }
    notes
}

/// Every formulation × method × start for one true pose (number `pose_id`
/// of the design's [`random_poses`]), sorted by formulation, method and
/// start. Combinations the design cannot use (F2/F3 on a non-planar
/// platform) give no rows.
pub(crate) fn solve_pose(
    design: &Design,
    design_id: usize,
    s: &FkStaticSettings,
    seed: u64,
    pose_id: usize,
    truth: &Pose,
) -> Vec<FkStaticRow> {
    let platform = *design.platform_joints();
    let home = design.home_pose();
    let mut rng = SplitMix64::new(derive_seed(seed, pose_id as u64 + 1));
    let Some((base, lengths)) = fk_inputs(design, truth) else {
        return Vec::new();
    };
    let dir = Vector3::new(rng.sym(1.0), rng.sym(1.0), rng.sym(1.0)).normalize();
    let t = truth.to_deg();
    let sgn = |r: &mut SplitMix64| if r.uniform() < 0.5 { -1.0 } else { 1.0 };
    let a = s.perturb_angle_deg;
    let perturbed = PoseDeg {
        x: t.x + dir.x * s.perturb_position,
        y: t.y + dir.y * s.perturb_position,
        z: t.z + dir.z * s.perturb_position,
        roll: t.roll + sgn(&mut rng) * a,
        pitch: t.pitch + sgn(&mut rng) * a,
        yaw: t.yaw + sgn(&mut rng) * a,
    }
    .to_pose();
    let mut out = Vec::new();
    for &f in &s.formulations {
        let Ok(mut prep) = Prepared::new(&base, &platform, f) else {
            continue;
        };
        if prep.set_lengths(&lengths).is_err() {
            continue;
        }
        for &m in &s.methods {
            let mut set = FkSettings::for_method(m);
            if let Some(mi) = s.max_iter {
                set.max_iter = mi;
            }
            for (start, guess) in [("home", &home), ("perturbed", &perturbed)] {
                let t0 = std::time::Instant::now();
                let r = prep.solve(guess, m, &set);
                let ns = t0.elapsed().as_nanos() as u64;
                let Ok(r) = r else { continue };
                let (pe, ae) = pose_error(&r.pose, truth);
                let converged = r.converged();
                out.push(FkStaticRow {
                    design_id,
                    pose_id,
                    formulation: f.name().to_string(),
                    method: m.name().to_string(),
                    start: start.to_string(),
                    status: r.status.to_string(),
                    converged,
                    iterations: r.iterations as u64,
                    solve_ns: ns,
                    objective: r.objective,
                    position_error: pe,
                    angle_error_deg: ae.to_degrees(),
                    wrong_mode: converged && (pe > 1e-6 || ae.to_degrees() > 1e-6),
                });
            }
        }
    }
    out.sort_by(|a, b| {
        (&a.formulation, &a.method, &a.start).cmp(&(&b.formulation, &b.method, &b.start))
    });
    out
}

fn design_base_any(design: &Design) -> [Vector3<f64>; 6] {
    let r = ik(design, &design.home_pose());
    r.struts.map(|s| s.base_joint)
}

/// One summary row per formulation × method × start.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct FkStaticSummary {
    /// Formulation.
    pub formulation: String,
    /// Method.
    pub method: String,
    /// `home` or `perturbed`.
    pub start: String,
    /// Solves.
    pub solves: usize,
    /// Converged to the true pose (error ≤ 1e-6).
    pub success_rate: f64,
    /// Converged to another assembly mode.
    pub wrong_mode_rate: f64,
    /// Median iterations of converged solves.
    pub median_iterations: f64,
    /// 99th percentile iterations of converged solves.
    pub p99_iterations: f64,
    /// Median solve time of converged solves, µs.
    pub median_us: f64,
    /// 99th percentile solve time of converged solves, µs.
    pub p99_us: f64,
    /// Largest position error of the successful solves.
    pub max_position_error: f64,
    /// Largest angle error of the successful solves, degrees.
    pub max_angle_error_deg: f64,
}

fn quantile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let i = ((v.len() - 1) as f64 * q).round() as usize;
    v[i]
}

/// Summarises rows per formulation × method × start (in first-seen order).
pub(crate) fn summarise(rows: &[FkStaticRow]) -> Vec<FkStaticSummary> {
    let mut keys: Vec<(String, String, String)> = Vec::new();
    for r in rows {
        let k = (r.formulation.clone(), r.method.clone(), r.start.clone());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.sort();
    keys.into_iter()
        .map(|(f, m, st)| {
            let sel: Vec<&FkStaticRow> = rows
                .iter()
                .filter(|r| r.formulation == f && r.method == m && r.start == st)
                .collect();
            let ok: Vec<&&FkStaticRow> = sel
                .iter()
                .filter(|r| r.converged && !r.wrong_mode)
                .collect();
            let conv: Vec<&&FkStaticRow> = sel.iter().filter(|r| r.converged).collect();
            let mut it: Vec<f64> = conv.iter().map(|r| r.iterations as f64).collect();
            let mut us: Vec<f64> = conv.iter().map(|r| r.solve_ns as f64 / 1000.0).collect();
            let n = sel.len().max(1) as f64;
            FkStaticSummary {
                formulation: f,
                method: m,
                start: st,
                solves: sel.len(),
                success_rate: ok.len() as f64 / n,
                wrong_mode_rate: sel.iter().filter(|r| r.wrong_mode).count() as f64 / n,
                median_iterations: quantile(&mut it.clone(), 0.5),
                p99_iterations: quantile(&mut it, 0.99),
                median_us: quantile(&mut us.clone(), 0.5),
                p99_us: quantile(&mut us, 0.99),
                max_position_error: ok.iter().map(|r| r.position_error).fold(0.0, f64::max),
                max_angle_error_deg: ok.iter().map(|r| r.angle_error_deg).fold(0.0, f64::max),
            }
        })
        .collect()
}

/// Poses per work unit (the granularity of sharding and resume).
pub(crate) const POSES_PER_UNIT: usize = 20;

/// A design built for the comparison, with its random poses (or why not).
type BuiltDesign = std::result::Result<(Design, Vec<Pose>), String>;

/// The static FK comparison kind.
pub(crate) struct FkStaticKind<'a> {
    study: &'a Study,
    settings: FkStaticSettings,
    batches: usize,
    /// Per design: the built design and its random poses (drawn once).
    designs: Vec<OnceLock<BuiltDesign>>,
}

impl<'a> FkStaticKind<'a> {
    /// The kind for an `fk_static` study.
    pub fn new(study: &'a Study) -> Result<Self> {
        let settings = study.file.fk_static.clone().unwrap_or_default();
        settings.validate()?;
        Ok(Self {
            study,
            batches: settings.poses.div_ceil(POSES_PER_UNIT),
            settings,
            designs: (0..study.designs.len()).map(|_| OnceLock::new()).collect(),
        })
    }

    fn seed(&self, design_id: usize) -> u64 {
        derive_seed(self.study.file.seed, design_id as u64)
    }

    /// The design and its poses, built on first use.
    fn design(&self, id: usize) -> Result<&(Design, Vec<Pose>)> {
        self.designs[id]
            .get_or_init(|| {
                let d = self.study.designs[id]
                    .spec
                    .build(None)
                    .map_err(|e| e.to_string())?;
                let poses = random_poses(&d, &self.settings, self.seed(id));
                Ok((d, poses))
            })
            .as_ref()
            .map_err(|e| crate::Error::Infeasible(format!("design {id}: {e}")))
    }
}

impl Kind for FkStaticKind<'_> {
    type Row = FkStaticRow;

    fn name(&self) -> &'static str {
        "fk_static"
    }

    fn unit_count(&self) -> usize {
        self.study.designs.len() * self.batches
    }

    fn labels(&self) -> (&'static str, &'static str) {
        ("pose batches", "solves")
    }

    fn evaluate(&self, unit: usize, ctx: &UnitContext) -> Result<Vec<FkStaticRow>> {
        let (design_id, batch) = (unit / self.batches, unit % self.batches);
        let (design, poses) = self.design(design_id)?;
        if batch == 0 {
            for n in design_notes(design, &self.settings, poses.len()) {
                ctx.note(format!("design {design_id}: {n}"));
            }
        }
        let first = batch * POSES_PER_UNIT;
        let mut rows = Vec::new();
        for (k, truth) in poses.iter().enumerate().skip(first).take(POSES_PER_UNIT) {
            let r = solve_pose(
                design,
                design_id,
                &self.settings,
                self.seed(design_id),
                k,
                truth,
            );
            ctx.work(r.len() as u64);
            rows.extend(r);
        }
        Ok(rows)
    }

    fn tables(&self, rows: &[FkStaticRow]) -> Vec<Table> {
        let mut t = Table::new("fk_static");
        t.col("design_id", rows.iter().map(|r| r.design_id));
        t.col("pose_id", rows.iter().map(|r| r.pose_id));
        t.col("formulation", rows.iter().map(|r| r.formulation.as_str()));
        t.col("method", rows.iter().map(|r| r.method.as_str()));
        t.col("start", rows.iter().map(|r| r.start.as_str()));
        t.col("status", rows.iter().map(|r| r.status.as_str()));
        t.col("converged", rows.iter().map(|r| r.converged));
        t.col("iterations", rows.iter().map(|r| r.iterations));
        t.col("solve_ns", rows.iter().map(|r| r.solve_ns));
        t.col("objective", rows.iter().map(|r| r.objective));
        t.col("position_error", rows.iter().map(|r| r.position_error));
        t.col("angle_error_deg", rows.iter().map(|r| r.angle_error_deg));
        t.col("wrong_mode", rows.iter().map(|r| r.wrong_mode));
        let sum = summarise(rows);
        let mut s = Table::new("fk_static_summary");
        s.col("formulation", sum.iter().map(|s| s.formulation.as_str()));
        s.col("method", sum.iter().map(|s| s.method.as_str()));
        s.col("start", sum.iter().map(|s| s.start.as_str()));
        s.col("solves", sum.iter().map(|s| s.solves));
        s.col("success_rate", sum.iter().map(|s| s.success_rate));
        s.col("wrong_mode_rate", sum.iter().map(|s| s.wrong_mode_rate));
        s.col("median_iterations", sum.iter().map(|s| s.median_iterations));
        s.col("p99_iterations", sum.iter().map(|s| s.p99_iterations));
        s.col("median_us", sum.iter().map(|s| s.median_us));
        s.col("p99_us", sum.iter().map(|s| s.p99_us));
        s.col(
            "max_position_error",
            sum.iter().map(|s| s.max_position_error),
        );
        s.col(
            "max_angle_error_deg",
            sum.iter().map(|s| s.max_angle_error_deg),
        );
        vec![t, s]
    }

    fn pictures(&self, _: &[FkStaticRow], _: &[Table], _: &Path, _: bool) -> Result<Vec<PathBuf>> {
        Ok(Vec::new())
    }

    fn summary(&self, rows: &[FkStaticRow]) -> String {
        use std::fmt::Write;
        let mut out = format!(
            "{:<4} {:<13} {:<9} {:>6} {:>8} {:>8} {:>8} {:>8} {:>10} {:>10} {:>10} {:>10}\n",
            "form",
            "method",
            "start",
            "solves",
            "success",
            "wrong",
            "med_it",
            "p99_it",
            "med_us",
            "p99_us",
            "max_pos",
            "max_ang°"
        );
        for s in summarise(rows) {
            let _ = writeln!(
                out,
                "{:<4} {:<13} {:<9} {:>6} {:>7.1}% {:>7.1}% {:>8.0} {:>8.0} {:>10.2} {:>10.2} {:>10.1e} {:>10.1e}",
                s.formulation,
                s.method,
                s.start,
                s.solves,
                100.0 * s.success_rate,
                100.0 * s.wrong_mode_rate,
                s.median_iterations,
                s.p99_iterations,
                s.median_us,
                s.p99_us,
                s.max_position_error,
                s.max_angle_error_deg
            );
        }
        out
    }
}
