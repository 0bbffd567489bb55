//! The request layer: one request per user-level operation, shared by every
//! front-end (the `stewart` binary, the Python module, the study kinds).
//!
//! A front-end turns its own inputs (flags, NumPy arrays and dicts, study
//! settings) into a request, asks it to check itself, runs it and formats
//! the answer. Each request owns its defaults, its ranges and its messages,
//! written once here:
//!
//! | request | operation |
//! |---|---|
//! | [`ik::pose`], [`ik::BatchOptions`] | inverse kinematics of one pose, of many with every constraint |
//! | [`fk::FkOptions`] → [`fk::FkPlan`] | forward kinematics: formulation, method, guess, tolerances |
//! | [`fk::joint_inputs`] | the six strut lengths (model 1) or slider parameters (model 2) of a solve |
//! | [`fk_all::AllModesRequest`] | every real assembly mode, nearest to a reference first |
//! | [`statics::StaticsRequest`] | the datasheet figures (forces, stiffness, deflection, pose error, speeds) at one pose or many |
//! | [`workspace::WorkspaceRequest`] | one design's workspace: grid, certified bounds, points, pictures, boxes |
//!
//! **Field names.** Errors name the field as the Python module and the
//! study files spell it (`max_iter`, `tol`, `guess`); the CLI turns a field
//! into its flag (`--max-iter`) with [`cli_field`], so the messages of the
//! two front-ends differ only in that spelling (a test feeds the same bad
//! values through both and compares).

pub mod fk;
pub mod fk_all;
pub mod ik;
pub mod statics;
pub mod workspace;

use crate::error::Error;

/// The command-line spelling of a request's field: `max_iter` → `--max-iter`,
/// `theta_max_deg` → `--theta-max`. Indexed fields keep their index
/// (`spin_search_deg[2]` → `--spin-search`).
pub fn cli_field(field: &str) -> String {
    let root = field.split('[').next().unwrap_or(field);
    let flag = match root {
        "theta_max_deg" => "theta-max".to_string(),
        "theta_step_deg" => "theta-step".to_string(),
        "spin_search_deg" => "spin-search".to_string(),
        "certify_gap" => "gap".to_string(),
        // `fk --all --guess`: the pose the modes are sorted from.
        "reference" => "guess".to_string(),
        other => other.replace('_', "-"),
    };
    format!("--{flag}")
}

/// Settings that an allowed range may name, and that the CLI spells as flags.
const NAMED_IN_RANGES: [&str; 4] = [
    "max_points",
    "max_condition",
    "certify_max_boxes",
    "certify_gap",
];

/// Output paths of the requests, named at the start of a refusal's reason.
const OUTPUT_FIELDS: [&str; 3] = ["points", "pictures", "boxes"];

/// An error in the command line's words: an [`Error::Invalid`]'s field
/// becomes its flag ([`cli_field`]), and so do the settings its allowed
/// range names (`max_points`); an output path's refusal names its flag
/// (`--points: …`). Other errors pass through.
pub fn in_cli_words(e: Error) -> Error {
    match e {
        Error::Invalid {
            field,
            value,
            mut allowed,
            line,
        } => {
            for name in NAMED_IN_RANGES {
                allowed = allowed.replace(name, &cli_field(name));
            }
            // Another output named in a refusal: `points` → `--points`.
            for name in OUTPUT_FIELDS {
                allowed = allowed.replace(&format!("`{name}`"), &format!("`{}`", cli_field(name)));
            }
            Error::Invalid {
                field: cli_field(&field),
                value,
                allowed,
                line,
            }
        }
        Error::Input { path, reason } => {
            let output = OUTPUT_FIELDS
                .iter()
                .find(|f| reason.starts_with(&format!("{f}: ")));
            let reason = match output {
                Some(_) => format!("--{reason}"),
                None => reason,
            };
            Error::Input { path, reason }
        }
        e => e,
    }
}

/// A pose in degrees `[x, y, z, roll, pitch, yaw]` within the limits every
/// front-end applies ([`crate::pose::check_pose_deg`]), or an error naming
/// `field` and the coordinate.
pub(crate) fn check_pose(field: &str, p: &[f64; 6]) -> crate::Result<()> {
    crate::pose::check_pose_deg(p)
        .map_err(|(name, v, allowed)| Error::invalid(field, format!("{name} = {v}"), allowed))
}

/// `field` within `lo..=hi`, as a count: the one whole-number check of the
/// requests.
pub(crate) fn whole_in(field: &str, v: i64, lo: i64, hi: i64) -> crate::Result<usize> {
    if (lo..=hi).contains(&v) {
        return Ok(v as usize);
    }
    Err(Error::invalid(field, v, format!("{lo} to {hi}")))
}

/// `a, b, c` from names: the allowed list of a message.
pub(crate) fn names_list<T: Copy>(all: &[T], name: fn(T) -> &'static str) -> String {
    all.iter().map(|&v| name(v)).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_become_flags() {
        assert_eq!(cli_field("max_iter"), "--max-iter");
        assert_eq!(cli_field("theta_max_deg"), "--theta-max");
        assert_eq!(cli_field("spin_search_deg[1]"), "--spin-search");
        assert_eq!(cli_field("certify_gap"), "--gap");
        let e = in_cli_words(Error::invalid("tol", 1, "0 to 1e-6"));
        assert_eq!(
            e.to_string(),
            "invalid value for `--tol`: 1 (allowed: 0 to 1e-6)"
        );
    }

    #[test]
    fn poses_beyond_the_limits_name_the_coordinate() {
        let e = check_pose("guess", &[0.0, 0.0, 1e10, 0.0, 0.0, 0.0]).unwrap_err();
        assert!(e.to_string().starts_with("invalid value for `guess`: z = "));
        assert!(check_pose("guess", &[0.0, 0.0, 70.0, 0.0, 0.0, 0.0]).is_ok());
    }
}
