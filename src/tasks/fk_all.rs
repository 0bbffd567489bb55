//! Every real assembly mode of one set of joint values, as a front-end asks
//! for it: the homotopy by name, a reference pose, and the modes sorted
//! nearest to the reference first.

use super::check_pose;
use super::fk::{check_joint_values, joint_inputs};
use crate::error::{Error, Result};
use crate::fk_all::{solve_all, AllSolutions, HomotopyOptions, Method};
use crate::geometry::Design;
use crate::pose::{Pose, PoseDeg};

/// What a front-end asks of an all-modes solve; `None` takes the default.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AllModesRequest {
    /// The homotopy's name ([`Method::ALL`]; default `lengths`).
    pub method: Option<String>,
    /// The pose distances are measured from, `[x, y, z, roll, pitch, yaw]`
    /// in degrees (default: the home pose). Its field is `reference`.
    pub reference_deg: Option<[f64; 6]>,
}

/// One real assembly mode and its distance from the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// The pose.
    pub pose: Pose,
    /// The condition number of the strut lines (∞ at a singularity).
    pub condition: f64,
    /// Distance to the reference ([`crate::fk::mode_distance`]: position
    /// plus angle × platform radius).
    pub distance: f64,
    /// Position distance to the reference.
    pub position_distance: f64,
    /// Angle to the reference, degrees.
    pub angle_distance_deg: f64,
    /// The largest strut-length residual.
    pub max_length_error: f64,
    /// A double or near-double root ([`crate::fk_all::Assembly::singular`]).
    pub singular: bool,
}

/// The answer: the modes, nearest first, and the solver's counts and notes
/// (its `solutions` emptied: they are in `modes`).
#[derive(Debug, Clone)]
pub struct AllModes {
    /// The real modes, nearest to the reference first.
    pub modes: Vec<Mode>,
    /// The solver's counts, flags and notes.
    pub counts: AllSolutions,
    /// The layout of the joints (`6-6`, `3-6`, …).
    pub layout: String,
}

/// A homotopy by name, or an error naming `method` and the choices.
pub(crate) fn method_named(name: &str) -> Result<Method> {
    Method::ALL
        .iter()
        .copied()
        .find(|m| m.name().eq_ignore_ascii_case(name.trim()))
        .ok_or_else(|| {
            Error::invalid(
                "method",
                name,
                super::names_list(&Method::ALL, Method::name),
            )
        })
}

impl AllModesRequest {
    /// Checks the request (errors name `method` or `reference`) and the
    /// joint values (`field` names them: `lengths`, `sliders`), solves,
    /// and sorts the modes by their distance to the reference.
    pub fn solve(&self, design: &Design, values: &[f64; 6], field: &str) -> Result<AllModes> {
        check_joint_values(design, values).map_err(|b| b.in_list(field))?;
        crate::conditioning::check_architecture(design)?;
        let method = match &self.method {
            Some(m) => method_named(m)?,
            None => Method::default(),
        };
        let reference = match &self.reference_deg {
            Some(r) => {
                check_pose("reference", r)?;
                PoseDeg::from_array(*r).to_pose()
            }
            None => design.home_pose(),
        };
        let (base, lengths) = joint_inputs(design, values);
        let platform = *design.platform_joints();
        let opts = HomotopyOptions {
            method,
            ..HomotopyOptions::default()
        };
        let mut counts = solve_all(&base, &platform, &lengths, &opts)?;
        let radius = crate::fk::platform_radius(&platform);
        let mut modes: Vec<Mode> = std::mem::take(&mut counts.solutions)
            .into_iter()
            .map(|s| {
                let (dp, da) = crate::fk::pose_error(&s.pose, &reference);
                Mode {
                    distance: crate::fk::mode_distance(&s.pose, &reference, radius),
                    position_distance: dp,
                    angle_distance_deg: da.to_degrees(),
                    pose: s.pose,
                    condition: s.condition,
                    max_length_error: s.max_length_error,
                    singular: s.singular,
                }
            })
            .collect();
        modes.sort_by(|a, b| a.distance.total_cmp(&b.distance));
        Ok(AllModes {
            modes,
            counts,
            layout: crate::geometry::layout_name(&base, &platform),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::DesignSpec;

    #[test]
    fn modes_come_nearest_first_and_include_the_source_pose() {
        let d = DesignSpec::preset("table1").unwrap().build(None).unwrap();
        let pose = PoseDeg::from_array([2.0, -1.0, 72.0, 3.0, -2.0, 5.0]).to_pose();
        let values = crate::ik::ik(&d, &pose).struts.map(|s| s.length);
        let req = AllModesRequest {
            reference_deg: Some([2.0, -1.0, 72.0, 3.0, -2.0, 5.0]),
            ..Default::default()
        };
        let a = req.solve(&d, &values, "lengths").unwrap();
        assert!(a.modes.len() >= 2);
        assert!(a.modes[0].distance < 1e-6, "{}", a.modes[0].distance);
        assert!(a.modes.windows(2).all(|w| w[0].distance <= w[1].distance));
        assert!(a.counts.solutions.is_empty());
        let bad = AllModesRequest {
            method: Some("newton".into()),
            ..Default::default()
        };
        assert_eq!(
            bad.solve(&d, &values, "lengths").unwrap_err().to_string(),
            "invalid value for `method`: newton (allowed: lengths, parameter, total-degree)"
        );
    }
}
