//! Statics of a design at a pose: strut forces under a payload and process
//! loads, the Cartesian stiffness at the tool point, deflections, the pose
//! error that actuator errors cause, and actuator speeds for a tool motion
//! (the datasheet figures of issue #27).
//!
//! Items: [`pose_figures`] (every figure at one pose, a [`PoseFigures`]
//! with its [`PoseStatus`]),
//! [`PoseLines`] (the lines of a pose, factorised once, for other uses of
//! `J⁻ᵀ`), the figure groups [`Forces`], [`Stiffness`], [`Deflection`],
//! [`PoseError`], [`Speeds`] (with [`ToolTwist`]), the dynamic forces and
//! powers of a moving platform ([`dynamics`]: [`Motion`], [`DynamicForces`]),
//! and the inputs
//! [`StaticsInputs`], [`LengthUnit`], [`Load`], [`Actuators`].
//!
//! The maths has no I/O. References: J.-P. Merlet, *Parallel Robots*, 2nd
//! ed., Springer, 2006, ch. 5 "Velocity and accuracy analysis" and ch. 8
//! "Static analysis"; C. Gosselin, "Stiffness mapping for parallel
//! manipulators", IEEE Trans. Robot. Autom. 6(3), 377–382, 1990.
//!
//! # Model and conventions
//!
//! * The platform is rigid and in static equilibrium; the struts are
//!   massless two-force members, so each carries a force along its line
//!   (the platform's own weight is not included: put it in the payload).
//! * The tool point is the origin of the platform frame; the pose
//!   ([`crate::pose::Pose`]) is its position `t` in the design's length
//!   unit and the rotation `R`. A **twist** is `(v, ω)`, the velocity of the
//!   tool point and the angular velocity, and a **wrench** `(f, m)` is a
//!   force at the tool point and a moment, both in the base frame.
//! * Geometry is in the design's length unit ([`LengthUnit`]); everything
//!   is computed in SI (m, N, rad) and reported in datasheet units named
//!   in the field: `_n` (N), `_n_m` (N·m), `_n_per_um` (N/µm),
//!   `_n_m_per_urad` (N·m/µrad), `_um` (µm), `_urad` (µrad), `_mm_s`
//!   (mm/s), `_deg_s` (deg/s), `_kg`; `_si` for SI matrices.
//! * The line matrix `J` has the rows `J_i = [u_i, (R p_i) × u_i]`, `u_i`
//!   the unit vector from the base joint to the platform joint, `p_i` the
//!   platform joint in the platform frame (moments in metres); see
//!   [`PoseLines`].
//! * **Sign: tension positive, compression negative.** A strut in tension
//!   `τ_i` pulls the platform with `−τ_i u_i`, so equilibrium with an
//!   external wrench `w` is `Jᵀ τ = w` and `τ = J⁻ᵀ w`; a strut that
//!   pushes the platform up under a payload is negative.
//! * **Actuators.** Model 1 ([`crate::geometry::StewartDesign`]): the
//!   actuator is the strut, its coordinate the strut length. Model 2
//!   ([`crate::geometry::GuidewayDesign`]): the actuator is the slider
//!   drive; its coordinate is the slider position `σ_i = s_i |B_k − B_p|`
//!   along the guideway, of unit direction `ĝ_i` (from `B_p` to `B_k`);
//!   with `c_i = u_i·ĝ_i`, `σ̇_i = J_i·(v, ω) / c_i`, the drive force is
//!   `c_i τ_i` (the guideway component of the strut's force on the
//!   slider, positive towards `B_k`, i.e. `J_σ⁻ᵀ w`), and virtual work
//!   reads `Σ c_i τ_i δσ_i = w·δx`. Both the actuator (drive) forces and
//!   the strut forces are reported; for model 1 they coincide. The
//!   actuator inputs (`max_force_n`, `max_speed_mm_s`, `resolution_um`,
//!   `stiffness_n_per_um`) are those of the strut for model 1 and of the
//!   slider drive for model 2.
//! * **Loads** ([`Load`]): the payload is the gravity `m g` at the centre
//!   of mass, `R·com` from the tool point; the process loads are any
//!   force of size ≤ `force_n` at the tool point together with any moment
//!   of size ≤ `moment_n_m`, in any directions.
//! * **Stiffness** ([`Stiffness`]): `K = Jᵀ diag(k) J` at the tool point
//!   (Gosselin 1990), **without the geometric term of the preload** (the
//!   turning of the lines under the payload's strut forces): the
//!   stiffness about an unloaded pose. The line stiffness `k_i` is, for
//!   model 1, `stiffness_n_per_um`, or `EA / l_i` at the current length
//!   from `ea_n` (a design file gives one of the two; the maths would put
//!   both in series); for model 2
//!   the drive `k_d = stiffness_n_per_um` acts along the guideway, a
//!   slider moved by `δσ` shortens the line by `c_i δσ` and balances
//!   `c_i τ_i = k_d δσ`, so in series with the strut (`EA / l`, rigid
//!   without `ea_n`; the drive rigid without `stiffness_n_per_um`)
//!   `k_i = 1 / (c_i²/k_d + l/EA)`.
//! * **Worst cases are exact**, not sampled: the actuator force over the
//!   process loads in closed form ([`Forces`]), the deflection by duality
//!   ([`Deflection`]), the pose error over the vertices of the box of
//!   actuator errors ([`PoseError`]), the actuator speed in closed form
//!   ([`Speeds`]).
//! * Figures are first-order (small deflections and errors).
//!
//! # When figures are missing
//!
//! [`PoseFigures::status`] says whether the struts can be assembled at the
//! pose and whether `J` is regular ([`SINGULAR_CONDITION`]). A group is
//! `None` when an input it needs is missing or, for every group but
//! [`Speeds`], when `J` is singular:
//!
//! | group | needs |
//! |---|---|
//! | [`Forces`] | `load`; `load_capacity_kg` also `max_force_n` |
//! | [`Stiffness`] | `stiffness_n_per_um` or `ea_n` |
//! | [`Deflection`] | the stiffness inputs and `load` |
//! | [`PoseError`] | `resolution_um` |
//! | [`Speeds`] | nothing (also at singular poses); the tool limits `max_speed_mm_s` |
//!
//! Infinite values mean what they say: an unlimited load capacity when the
//! mass loads no actuator, an infinite slider speed where a model-2 strut
//! is perpendicular to its guideway.
//!
//! # Cost
//!
//! Everything is fixed-size (nalgebra `Matrix6`, `Vector6`, `Matrix3`) on
//! the stack, with one inverse kinematics and one factorisation of `J` per
//! pose; the worst-case deflections add a few iterations on 3×3 matrices
//! each ([`Deflection`]). With every input given, [`pose_figures`] takes
//! about as long as one inverse kinematics with its condition number
//! ([`crate::conditioning::plucker_condition`], a 6×6 SVD): 1.0–1.3× on
//! the designs of Tables 1 and 2 near home (an ignored test,
//! `statics::tests::timing_of_pose_figures_against_ik_and_conditioning`,
//! measures it).

mod accuracy;
mod bounds;
pub mod dynamics;
mod figure;
mod forces;
mod inputs;
mod lane_ops;
pub(crate) mod lanes;
#[cfg(target_arch = "x86_64")]
mod lanes_x86;
mod lines;
mod speed;
mod stiffness;
mod table;
#[cfg(test)]
pub(crate) mod test_support;
mod worst_case;

pub use accuracy::PoseError;
pub use dynamics::{dynamic_wrench, DynamicForces, Motion};
pub use figure::{Figure, Worst};
pub use forces::Forces;
pub use inputs::{Actuators, LengthUnit, Load, StaticsInputs};
pub use lines::{PoseLines, SINGULAR_CONDITION};
pub use speed::{Speeds, ToolTwist};
pub(crate) use stiffness::Beyond;
pub use stiffness::{Deflection, Stiffness};
pub use table::StaticsTable;

use crate::geometry::Design;
use crate::pose::Pose;

/// Whether the figures of a pose could be computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoseStatus {
    /// The struts are assembled and `J` is regular: every figure whose
    /// inputs are given is computed.
    Regular,
    /// `J` is singular ([`SINGULAR_CONDITION`]): only the speeds are
    /// computed.
    Singular,
    /// The struts cannot be assembled at the pose (a model-2 guideway
    /// equation without a real root, a strut of zero length): no figure.
    Unassembled,
}

/// Every statics figure of a design at one pose (see the module docs for
/// the conventions and when a group is `None`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseFigures {
    /// Whether the lines exist and are regular.
    pub status: PoseStatus,
    /// Actuator and strut forces under the payload, their worst case over
    /// the process loads, the load capacity.
    pub forces: Option<Forces>,
    /// The Cartesian stiffness and its smallest translational and
    /// rotational values.
    pub stiffness: Option<Stiffness>,
    /// Deflections under the payload and the worst case under the process
    /// loads.
    pub deflection: Option<Deflection>,
    /// The worst-case pose error from actuator errors within ± resolution.
    pub pose_error: Option<PoseError>,
    /// Actuator speeds per tool speed and rate, and the tool speed limits.
    pub speeds: Option<Speeds>,
}

impl PoseFigures {
    /// No figure (the struts cannot be assembled).
    const UNASSEMBLED: Self = Self {
        status: PoseStatus::Unassembled,
        forces: None,
        stiffness: None,
        deflection: None,
        pose_error: None,
        speeds: None,
    };
}

/// Every statics figure of `design` at `pose` (position in the design's
/// length unit `inputs.unit`) for the loads and actuators of `inputs`.
/// Reachability (actuator ranges, joint cones) is not checked.
pub fn pose_figures(design: &Design, pose: &Pose, inputs: &StaticsInputs) -> PoseFigures {
    match PoseLines::at(design, pose, inputs.unit) {
        Some(lines) => lines.figures(inputs),
        None => PoseFigures::UNASSEMBLED,
    }
}

impl PoseLines {
    /// Every statics figure at these lines, as [`pose_figures`] computes
    /// them (for a caller that already holds the lines).
    pub fn figures(&self, inputs: &StaticsInputs) -> PoseFigures {
        self.figures_beyond(inputs, &Beyond::NONE)
    }

    /// [`PoseLines::figures`] for a search of the worst over many poses:
    /// the stiffnesses and worst process deflections are NaN where a bound
    /// proves them no worse than the thresholds of `beyond`.
    pub(crate) fn figures_beyond(&self, inputs: &StaticsInputs, beyond: &Beyond) -> PoseFigures {
        let act = &inputs.actuators;
        let speeds = Some(speed::speeds(self, act.max_speed_mm_s));
        if !self.is_regular() {
            return PoseFigures {
                status: PoseStatus::Singular,
                speeds,
                ..PoseFigures::UNASSEMBLED
            };
        }
        let forces = inputs
            .load
            .as_ref()
            .and_then(|load| forces::forces(self, load, act.max_force_n));
        let stiffness = stiffness::stiffness_beyond(self, act, beyond);
        let deflection = match (&stiffness, &inputs.load) {
            (Some(s), Some(load)) => {
                let w = forces::payload_wrench(load, self.rotation(), self.metres(), load.mass_kg);
                Some(stiffness::deflection_beyond(s, load, &w, beyond))
            }
            _ => None,
        };
        PoseFigures {
            status: PoseStatus::Regular,
            forces,
            stiffness,
            deflection,
            pose_error: act
                .resolution_um
                .and_then(|r| accuracy::pose_error(self, r)),
            speeds,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::statics::test_support::{cases, full_inputs, near_home};

    /// Each group is there exactly when its inputs are; a singular pose
    /// keeps only the speeds, an unassembled one nothing.
    #[test]
    fn groups_follow_their_inputs_and_the_status() {
        let mut rng = crate::rng::SplitMix64::new(53);
        for (name, design) in cases() {
            let pose = near_home(&design, &mut rng);
            let all = pose_figures(&design, &pose, &full_inputs());
            assert_eq!(all.status, PoseStatus::Regular, "{name}");
            assert!(all.forces.is_some_and(|f| f.load_capacity_kg.is_some()));
            assert!(all.stiffness.is_some() && all.deflection.is_some());
            assert!(all.pose_error.is_some());
            assert!(all.speeds.is_some_and(|s| s.tool_speed_max_mm_s.is_some()));
            let none = pose_figures(&design, &pose, &StaticsInputs::default());
            assert_eq!(
                none,
                PoseFigures {
                    status: PoseStatus::Regular,
                    speeds: none.speeds,
                    ..PoseFigures::UNASSEMBLED
                }
            );
            assert!(none.speeds.is_some_and(|s| s.tool_speed_max_mm_s.is_none()));
            // The same design in metres: the same physical figures scaled.
            let mut metres = full_inputs();
            metres.unit = LengthUnit::M;
            let scaled = crate::statics::test_support::scaled(&design, 1e-3);
            let pose_m = Pose {
                t: pose.t * 1e-3,
                r: pose.r,
            };
            if let Some(load) = metres.load.as_mut() {
                load.com *= 1e-3;
            }
            let m = pose_figures(&scaled, &pose_m, &metres);
            let (a, b) = (all.forces.unwrap(), m.forces.unwrap());
            for i in 0..6 {
                assert!(
                    (a.actuator_worst_n[i] - b.actuator_worst_n[i]).abs()
                        <= 1e-9 * a.actuator_worst_max_n
                );
            }
            let (a, b) = (all.deflection.unwrap(), m.deflection.unwrap());
            assert!(
                (a.process_translation_worst_um - b.process_translation_worst_um).abs()
                    <= 1e-8 * a.process_translation_worst_um,
                "{name}"
            );
        }
    }

    /// Time per pose of [`pose_figures`] with every input against one
    /// inverse kinematics with its condition number (the target: within
    /// about 2×), the best of 30 runs over 1000 poses near home. By hand:
    /// `cargo test --release --lib statics::tests::timing -- --ignored
    /// --nocapture`.
    #[test]
    #[ignore = "timing, run by hand"]
    fn timing_of_pose_figures_against_ik_and_conditioning() {
        use crate::conditioning::{plucker_condition, Moments};
        use std::hint::black_box;
        use std::time::Instant;
        let mut rng = crate::rng::SplitMix64::new(59);
        let inputs = full_inputs();
        let per_pose = |run: &dyn Fn()| {
            (0..30)
                .map(|_| {
                    let start = Instant::now();
                    run();
                    start.elapsed().as_secs_f64() / 1000.0
                })
                .fold(f64::INFINITY, f64::min)
        };
        for (name, design) in cases() {
            let poses: Vec<Pose> = (0..1000).map(|_| near_home(&design, &mut rng)).collect();
            let platform = *design.platform_joints();
            let reference = per_pose(&|| {
                for p in &poses {
                    let kin = crate::ik::ik(black_box(&design), black_box(p));
                    let base = kin.struts.map(|s| s.base_joint);
                    black_box(plucker_condition(&base, &platform, p, Moments::BaseOrigin));
                }
            });
            let figures = per_pose(&|| {
                for p in &poses {
                    black_box(pose_figures(black_box(&design), black_box(p), &inputs));
                }
            });
            println!(
                "{name}: pose_figures {:.2} µs, ik + plucker_condition {:.2} µs, ratio {:.2}",
                figures * 1e6,
                reference * 1e6,
                figures / reference
            );
        }
    }
}
