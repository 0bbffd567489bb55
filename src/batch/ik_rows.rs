//! Inverse kinematics of many poses with the workspace's constraints.
//!
//! Per pose ([`BatchIk::row`]): the six strut lengths (eq. 3–4, 16–17) or,
//! for model 2, the six slider parameters (eq. 18, the design's root rule),
//! the first constraint that fails — strut or guideway limits, joint cones,
//! strut distance (when a strut diameter is given), base collision — checked
//! by the workspace evaluator's own code in its order
//! ([`Evaluator::check_pose`]), and optionally the condition number of the
//! strut lines at the pose. Rows are independent: [`BatchIk::rows`] runs
//! them in parallel, in chunks, without allocating per row.

use rayon::prelude::*;

use crate::conditioning::{plucker_condition, Moments};
use crate::constraints::Failure;
use crate::error::Result;
use crate::geometry::Design;
use crate::pose::{Pose, PoseDeg};
use crate::statics::{PoseFigures, StaticsTable};
use crate::workspace::{Evaluator, WorkspaceSettings};

/// Settings of a batch IK run.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchIkSettings {
    /// Strut diameter for the strut–strut distance check (0: no check).
    pub strut_diameter: f64,
    /// Compute the condition number of the strut lines at each pose.
    pub condition: bool,
    /// The datasheet figures of each pose (`None`: none).
    pub statics: Option<StaticsTable>,
}

impl Default for BatchIkSettings {
    fn default() -> Self {
        Self {
            strut_diameter: 0.0,
            condition: false,
            statics: None,
        }
    }
}

/// The result of one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkRow {
    /// Model 1: strut lengths `l1..l6`; model 2: slider parameters
    /// `s1..s6` (NaN where the guideway quadratic has no real root).
    pub values: [f64; 6],
    /// The first constraint that fails, [`Failure::None`] when the pose is
    /// reachable.
    pub first_failure: Failure,
    /// Condition number of the strut lines ([`plucker_condition`], moments
    /// about the base origin; ∞ at a singularity), NaN unless requested.
    pub condition: f64,
}

impl IkRow {
    /// Every constraint holds.
    pub fn reachable(&self) -> bool {
        self.first_failure == Failure::None
    }
}

/// A prepared batch IK solver for one design.
#[derive(Debug)]
pub struct BatchIk {
    design: Design,
    eval: Evaluator,
    condition: bool,
    statics: Option<StaticsTable>,
}

/// Rows per parallel work unit.
const CHUNK: usize = 4096;

/// Rows up to which [`BatchIk::rows`] and [`BatchIk::values_into`] run on
/// the calling thread: handing a batch this small to the thread pool (a
/// wake-up and a wait, several microseconds) costs more than the work
/// (4096 poses: 30 µs of lengths, about 0.3 ms of rows on one core).
pub const INLINE_MAX: usize = CHUNK;

impl BatchIk {
    /// Prepares the design's constraint checks (errors: an invalid strut
    /// diameter).
    pub fn new(design: &Design, s: &BatchIkSettings) -> Result<Self> {
        let ws = WorkspaceSettings {
            strut_diameter: s.strut_diameter,
            ..WorkspaceSettings::default()
        };
        Ok(Self {
            design: design.clone(),
            eval: Evaluator::for_poses(design, &ws)?,
            condition: s.condition,
            statics: s.statics.clone(),
        })
    }

    /// The datasheet figures' table, when asked for.
    pub fn statics(&self) -> Option<&StaticsTable> {
        self.statics.as_ref()
    }

    /// The datasheet figures of every pose into `out` (resized to match),
    /// in parallel; empty without [`BatchIkSettings::statics`].
    pub fn figures(&self, poses: &[[f64; 6]], out: &mut Vec<PoseFigures>) {
        match &self.statics {
            Some(t) => t.many(&self.design, poses, out),
            None => out.clear(),
        }
    }

    /// Strut lengths (model 1) or slider parameters (model 2) of one pose,
    /// nothing else: the same numbers as [`crate::ik::ik`].
    #[inline]
    pub(crate) fn values(&self, pose: &Pose) -> [f64; 6] {
        match &self.design {
            Design::Stewart(d) => crate::ik::stewart_lengths(d, pose),
            Design::Guideway(_) => {
                let r = crate::ik::ik(&self.design, pose);
                r.struts.map(|s| s.s.unwrap_or(f64::NAN))
            }
        }
    }

    /// One pose, `[x, y, z, roll, pitch, yaw]` with angles in degrees.
    #[inline]
    pub fn row(&self, pose_deg: &[f64; 6]) -> IkRow {
        let pose = PoseDeg::from_array(*pose_deg).to_pose();
        let values = self.values(&pose);
        let first_failure = self.eval.check_pose(&pose);
        let condition = if self.condition {
            let base = match &self.design {
                Design::Stewart(d) => d.base,
                Design::Guideway(g) => {
                    if values.iter().any(|s| s.is_nan()) {
                        return IkRow {
                            values,
                            first_failure,
                            condition: f64::NAN,
                        };
                    }
                    g.slider_positions(&values)
                }
            };
            plucker_condition(
                &base,
                self.design.platform_joints(),
                &pose,
                Moments::BaseOrigin,
            )
        } else {
            f64::NAN
        };
        IkRow {
            values,
            first_failure,
            condition,
        }
    }

    /// Every pose of `poses` into `out` (resized to match), in parallel.
    pub fn rows(&self, poses: &[[f64; 6]], out: &mut Vec<IkRow>) {
        out.resize(
            poses.len(),
            IkRow {
                values: [f64::NAN; 6],
                first_failure: Failure::None,
                condition: f64::NAN,
            },
        );
        let rows = |o: &mut [IkRow], p: &[[f64; 6]]| {
            for (o, p) in o.iter_mut().zip(p) {
                *o = self.row(p);
            }
        };
        if poses.len() <= INLINE_MAX {
            return rows(out, poses);
        }
        out.par_chunks_mut(CHUNK)
            .zip(poses.par_chunks(CHUNK))
            .for_each(|(o, p)| rows(o, p));
    }

    /// Strut lengths (or slider parameters) only, in parallel: `out[i]`
    /// for `poses[i]` (`out` must be as long as `poses`), the same numbers
    /// as `BatchIk::values` (model 1 through the vectorised
    /// `crate::ik::stewart_lengths_many`). Returns whether every pose
    /// was within the limits of [`crate::pose::check_pose_deg`].
    ///
    /// # Panics
    /// If the lengths differ.
    pub fn values_into(&self, poses: &[[f64; 6]], out: &mut [[f64; 6]]) -> bool {
        assert_eq!(poses.len(), out.len(), "values_into: one output per pose");
        // Few large work units: a fresh output array is faulted in by huge
        // pages, and two threads writing into the same one wait for each
        // other (1 M poses from Python: 15-20 ms with units of 4096 poses,
        // 10 ms so).
        if poses.len() <= INLINE_MAX {
            return self.values_here(poses, out);
        }
        let unit = CHUNK.max(poses.len().div_ceil(4 * rayon::current_num_threads()));
        out.par_chunks_mut(unit)
            .zip(poses.par_chunks(unit))
            .map(|(o, p)| self.values_here(p, o))
            .reduce(|| true, |a, b| a && b)
    }

    /// [`BatchIk::values_into`] on the calling thread.
    fn values_here(&self, poses: &[[f64; 6]], out: &mut [[f64; 6]]) -> bool {
        match &self.design {
            Design::Stewart(d) => crate::ik::stewart_lengths_many(d, poses, out),
            Design::Guideway(_) => {
                let mut ok = true;
                for (o, p) in out.iter_mut().zip(poses) {
                    ok &= crate::pose::check_pose_deg(p).is_ok();
                    *o = self.values(&PoseDeg::from_array(*p).to_pose());
                }
                ok
            }
        }
    }
}
