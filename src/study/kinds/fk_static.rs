//! Static FK comparison studies (paper §4, static conditions): a work unit
//! is a batch of [`POSES_PER_UNIT`] random poses of one design, solved with
//! every formulation × method × start. Tables: one row per solve
//! (`fk_static`) and one per formulation × method × start
//! (`fk_static_summary`, over all units).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::error::Result;
use crate::geometry::Design;
use crate::pose::Pose;
use crate::rng::derive_seed;
use crate::study::fk_static::{
    design_notes, random_poses, solve_pose, summarise, FkStaticRow, FkStaticSettings,
};
use crate::study::runner::{Kind, UnitContext};
use crate::study::Study;
use crate::table::Table;

/// Poses per work unit (the granularity of sharding and resume).
pub const POSES_PER_UNIT: usize = 20;

/// The static FK comparison kind.
pub struct FkStaticKind<'a> {
    study: &'a Study,
    settings: FkStaticSettings,
    batches: usize,
    /// Per design: the built design and its random poses (drawn once).
    designs: Vec<OnceLock<Result<(Design, Vec<Pose>), String>>>,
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
