//! The statics figures over a required workspace: the worst value of each
//! [`Figure`] over the required points and tool directions, and where the
//! worst worst-case actuator force happens (issue #27).
//!
//! Items: [`RequiredStatics`] (what to compute), [`RequiredFigures`] (the
//! result), [`required_name`].
//!
//! **The poses.** The same point × direction pairs as the coverage
//! ([`super::required::evaluate_required`]): at each required point, every
//! tool direction of the cone up to the required tilt, each with the
//! rotation that satisfies every constraint (spin 0, then the spin
//! search). The figures are taken over the **reachable** pairs only: a
//! pair the design does not reach has no pose to load, and the coverage
//! already says how many pairs fail (a study that needs every pair
//! constrains `required_coverage >= 1`). Without a reachable pair every
//! figure is `None`. A reachable pose where `J` is singular gives each
//! figure its limit ([`Figure::value`]: infinite forces, deflections and
//! errors, zero stiffness and load capacity).
//!
//! **Where.** With each worst value, the pose where it is attained: the
//! first required pose in evaluation order (points in order, then the
//! cone's directions) whose value is the worst, so a tie goes to the
//! earlier pose.
//!
//! **The load capacity** ([`Figure::PayloadMax`]) over the required
//! workspace is the smallest per-pose capacity: the actuator forces are
//! linear in the mass, so the largest mass that keeps every actuator within
//! `max_force_n` at every pose is exactly the minimum over the poses.

use crate::pose::Pose;
use crate::statics::{Figure, StaticsInputs, ToolTwist, Worst};

/// The name of a figure's worst value over a required workspace, as a
/// metric and (with its unit) a column: [`Figure::over_poses`] with
/// `_required`, `force_worst_max_required`, `stiffness_min_required`, …
pub fn required_name(f: Figure) -> &'static str {
    match f {
        Figure::ForceMax => "force_max_required",
        Figure::ForceWorstMax => "force_worst_max_required",
        Figure::StiffnessMin => "stiffness_min_required",
        Figure::StiffnessRotMin => "stiffness_rot_min_required",
        Figure::Deflection => "deflection_max_required",
        Figure::DeflectionRot => "deflection_rot_max_required",
        Figure::DeflectionProcess => "deflection_process_max_required",
        Figure::DeflectionProcessRot => "deflection_process_rot_max_required",
        Figure::PoseError => "pose_error_max_required",
        Figure::PoseErrorRot => "pose_error_rot_max_required",
        Figure::StrutSpeedMax => "strut_speed_max_required",
        Figure::ToolSpeedMax => "tool_speed_max_required",
        Figure::ToolRateMax => "tool_rate_max_required",
        Figure::PayloadMax => "payload_max_required",
    }
}

/// What to compute over a required workspace: the figures, from the
/// design's datasheet inputs and the required tool twist.
#[derive(Debug, Clone, PartialEq)]
pub struct RequiredStatics {
    /// The design's datasheet inputs.
    pub inputs: StaticsInputs,
    /// The required tool twist (`None`: no strut speed).
    pub twist: Option<ToolTwist>,
    /// The figures, in the order of [`RequiredFigures::worst`].
    pub figures: Vec<Figure>,
}

impl RequiredStatics {
    /// Every figure whose inputs are given, in [`Figure::ALL`] order
    /// (`None` when there is none).
    pub fn given(inputs: &StaticsInputs, twist: Option<ToolTwist>) -> Option<Self> {
        let figures: Vec<Figure> = Figure::ALL
            .into_iter()
            .filter(|f| f.available(inputs, twist.is_some()))
            .collect();
        (!figures.is_empty()).then_some(Self {
            inputs: *inputs,
            twist,
            figures,
        })
    }
}

/// The statics figures of a design over a required workspace.
#[derive(Debug, Clone, PartialEq)]
pub struct RequiredFigures {
    /// The reachable point × direction pairs the figures are taken over.
    pub poses: u64,
    /// The worst value of each figure of [`RequiredStatics::figures`], in
    /// its order (`None`: no reachable pose).
    pub worst: Vec<Worst>,
    /// Where each worst value of [`RequiredFigures::worst`] is attained, in
    /// its order: the first reachable pose with that value (`None`: no
    /// pose had a value), for re-checking it with `stewart statics`.
    pub worst_pose: Vec<Option<Pose>>,
}

impl RequiredFigures {
    /// No pose yet.
    pub(crate) fn new(figures: &[Figure]) -> Self {
        Self {
            poses: 0,
            worst: figures.iter().map(|f| Worst::new(*f)).collect(),
            worst_pose: vec![None; figures.len()],
        }
    }

    /// The worst value of `f`, when it was computed and a pose reached.
    pub fn value(&self, f: Figure) -> Option<f64> {
        self.worst
            .iter()
            .find(|w| w.figure == f)
            .and_then(|w| w.value)
    }

    /// The pose where the worst value of `f` is attained, when it was
    /// computed and a pose reached.
    pub fn pose(&self, f: Figure) -> Option<Pose> {
        self.worst
            .iter()
            .position(|w| w.figure == f)
            .and_then(|k| self.worst_pose[k])
    }

    /// Takes one reachable pose into account (no allocation).
    pub(crate) fn push(
        &mut self,
        design: &crate::geometry::Design,
        pose: &Pose,
        s: &RequiredStatics,
    ) {
        let pf = crate::statics::pose_figures(design, pose, &s.inputs);
        self.poses += 1;
        for (w, at) in self.worst.iter_mut().zip(&mut self.worst_pose) {
            let v = w.figure.value(&pf, s.twist.as_ref());
            if let Some(v) = v {
                // Strictly worse than the worst so far: a tie keeps the
                // earlier pose.
                let worse = match w.value {
                    None => true,
                    Some(old) if w.figure.worst_is_largest() => v > old,
                    Some(old) => v < old,
                };
                if worse {
                    *at = Some(*pose);
                }
            }
            w.push(v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Design, GuidewayDesign, StewartDesign};
    use crate::statics::{pose_figures, Actuators, Load};
    use crate::workspace::required::{evaluate_required_statics, RequiredWorkspace, Shape};
    use crate::workspace::{Cone, Evaluator, WorkspaceSettings};
    use nalgebra::Vector3;

    fn inputs() -> StaticsInputs {
        StaticsInputs {
            load: Some(Load {
                mass_kg: 20.0,
                com: Vector3::new(0.0, 0.0, 15.0),
                force_n: 50.0,
                moment_n_m: 2.0,
                ..Load::default()
            }),
            actuators: Actuators {
                stiffness_n_per_um: Some(50.0),
                ea_n: None,
                max_force_n: Some(500.0),
                max_speed_mm_s: Some(50.0),
                resolution_um: Some(0.5),
            },
            ..StaticsInputs::default()
        }
    }

    const TWIST: ToolTwist = ToolTwist {
        speed_mm_s: 10.0,
        rate_deg_s: 5.0,
    };

    /// A small cylinder about a design's home position.
    fn points(design: &Design) -> Vec<Vector3<f64>> {
        let c = design.home_pose().t;
        RequiredWorkspace {
            shape: Shape::Cylinder,
            center: Some([c.x, c.y, c.z]),
            radius: Some(10.0),
            height: Some(10.0),
            size: None,
            step: Some(5.0),
            file: None,
            theta_max_deg: 15.0,
            required_twist: None,
        }
        .sample_points()
        .unwrap()
    }

    #[test]
    fn names_are_the_worst_over_poses_with_required() {
        for f in Figure::ALL {
            assert_eq!(required_name(f), format!("{}_required", f.over_poses()));
        }
        assert!(RequiredStatics::given(&StaticsInputs::default(), None).is_none());
        let only_twist = RequiredStatics::given(&StaticsInputs::default(), Some(TWIST)).unwrap();
        assert_eq!(only_twist.figures, vec![Figure::StrutSpeedMax]);
        let all = RequiredStatics::given(&inputs(), Some(TWIST)).unwrap();
        assert_eq!(all.figures, Figure::ALL.to_vec());
    }

    /// Against a brute force of its own: every point, every direction of
    /// the cone, its first rotation that passes every constraint
    /// (`check_pose`), the figures of that pose folded by hand.
    #[test]
    fn worst_figures_match_a_brute_force_over_the_required_poses() {
        let settings = WorkspaceSettings {
            theta_max_deg: 15.0,
            spin_search_deg: vec![0.0, 10.0, -10.0],
            ..WorkspaceSettings::default()
        };
        for design in [
            Design::Stewart(StewartDesign::table1()),
            Design::Guideway(GuidewayDesign::table2()),
        ] {
            let pts = points(&design);
            let s = RequiredStatics::given(&inputs(), Some(TWIST)).unwrap();
            let (summary, got) =
                evaluate_required_statics(&design, &settings, &pts, false, Some(&s)).unwrap();
            let got = got.unwrap();
            let cone = Cone::new(
                settings.theta_max_deg,
                settings.theta_step_deg,
                settings.azimuths,
                settings.tilt,
                &settings.spin_search_deg,
            );
            let check = Evaluator::for_poses(&design, &settings).unwrap();
            let mut worst: Vec<Option<f64>> = vec![None; Figure::ALL.len()];
            let mut reached = 0u64;
            let mut at: Vec<Option<Pose>> = vec![None; Figure::ALL.len()];
            for t in &pts {
                for d in cone.rings.iter().flatten() {
                    let Some(r) = d.rotations.iter().find(|r| {
                        check.check_pose(&Pose { t: *t, r: **r })
                            == crate::constraints::Failure::None
                    }) else {
                        continue;
                    };
                    reached += 1;
                    let pose = Pose { t: *t, r: *r };
                    let pf = pose_figures(&design, &pose, &inputs());
                    for (k, f) in Figure::ALL.iter().enumerate() {
                        let Some(v) = f.value(&pf, Some(&TWIST)) else {
                            continue;
                        };
                        let better = match worst[k] {
                            None => true,
                            Some(w) if f.worst_is_largest() => v > w,
                            Some(w) => v < w,
                        };
                        if better {
                            worst[k] = Some(v);
                            at[k] = Some(pose);
                        }
                    }
                }
            }
            assert!(reached > 0 && summary.coverage > 0.0);
            assert_eq!(got.poses, reached);
            let total = (summary.points * summary.directions) as f64;
            assert_eq!(summary.coverage, reached as f64 / total);
            for (k, f) in Figure::ALL.iter().enumerate() {
                assert_eq!(got.value(*f), worst[k], "{f:?}");
                assert!(worst[k].is_some_and(f64::is_finite), "{f:?}");
            }
            for (k, f) in Figure::ALL.iter().enumerate() {
                assert_eq!(got.pose(*f), at[k], "{f:?}");
                assert!(at[k].is_some(), "{f:?}");
            }
        }
    }

    /// The load capacity over the required workspace: at the reported mass
    /// some required pose loads an actuator to exactly `max_force_n`, and
    /// 0.1 % more mass exceeds it there; at no pose is the limit exceeded.
    #[test]
    fn payload_max_is_the_largest_mass_within_the_force_limit() {
        let settings = WorkspaceSettings {
            theta_max_deg: 15.0,
            ..WorkspaceSettings::default()
        };
        let design = Design::Stewart(StewartDesign::table1());
        let pts = points(&design);
        let s = RequiredStatics {
            inputs: inputs(),
            twist: None,
            figures: vec![Figure::PayloadMax],
        };
        let (_, got) =
            evaluate_required_statics(&design, &settings, &pts, false, Some(&s)).unwrap();
        let m = got.unwrap().value(Figure::PayloadMax).unwrap();
        assert!(m.is_finite() && m > 0.0, "{m}");
        let cone = Cone::new(
            15.0,
            settings.theta_step_deg,
            settings.azimuths,
            settings.tilt,
            &[],
        );
        let check = Evaluator::for_poses(&design, &settings).unwrap();
        let with_mass = |mass: f64| {
            let mut i = inputs();
            if let Some(l) = i.load.as_mut() {
                l.mass_kg = mass;
            }
            i
        };
        let (at, above) = (with_mass(m), with_mass(m * 1.001));
        let (mut max_at, mut exceeded) = (0.0f64, false);
        for t in &pts {
            for d in cone.rings.iter().flatten() {
                let pose = Pose {
                    t: *t,
                    r: d.rotations[0],
                };
                if check.check_pose(&pose) != crate::constraints::Failure::None {
                    continue;
                }
                let f = |i: &StaticsInputs| {
                    pose_figures(&design, &pose, i)
                        .forces
                        .unwrap()
                        .actuator_worst_max_n
                };
                max_at = max_at.max(f(&at));
                exceeded |= f(&above) > 500.0;
            }
        }
        assert!((max_at - 500.0).abs() <= 1e-9 * 500.0, "{max_at}");
        assert!(exceeded);
    }
}
