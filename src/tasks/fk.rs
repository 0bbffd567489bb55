//! Forward kinematics as a front-end asks for it: the formulation and
//! method by name, an optional first guess, optional tolerances, and the
//! six joint values (strut lengths, or slider parameters for model 2).
//!
//! [`FkOptions::plan`] decides every default and checks every range once:
//! the formulation defaults to F3 for a planar platform (the paper's best
//! choice, §4) and F1 otherwise; the method to Newton–Raphson; the guess to
//! the design's home pose; `tol` may not exceed 1e-6 and `max_iter` lies in
//! 1–10⁶. [`converged`] (from [`crate::fk`]) is the one definition of a
//! converged solve.

use super::{check_pose, names_list, whole_in};
use crate::batch::ReplaySettings;
use crate::error::{Error, Result};
use crate::fk::{FkSettings, Formulation, Method};
use crate::geometry::Design;
use crate::pose::{Pose, PoseDeg};
use crate::track::Predictor;

pub use crate::fk::{converged_by_lengths as converged, LENGTH_RESIDUAL};
pub use crate::geometry::joint_values::{
    check_joint_values, joint_inputs, BadJointValue, LENGTH_ALLOWED, SLIDER_ALLOWED,
};

/// The largest `tol` a user may ask for. The objective is a sum of squared
/// scaled residuals: above 1e-6 (residuals of about 1e-3 of the platform
/// size) a pose far from the lengths would be called converged.
pub const TOL_MAX: f64 = 1e-6;

/// The largest `modes_every` a user may ask for.
pub const MODES_EVERY_MAX: i64 = 1_000_000_000;

/// The largest `max_iter` a user may ask for.
pub const MAX_ITER_MAX: i64 = 1_000_000;

/// What a front-end asks of an FK solve; `None` takes the default.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FkOptions {
    /// `f1`, `f2`, `f3` or `f5` (default: F3 for a planar platform, else F1).
    pub formulation: Option<String>,
    /// An algorithm's name ([`Method::ALL`]; default `nr`).
    pub method: Option<String>,
    /// The first guess `[x, y, z, roll, pitch, yaw]` in degrees (default:
    /// the home pose).
    pub guess_deg: Option<[f64; 6]>,
    /// The objective tolerance, 0 to [`TOL_MAX`] (default: the method's).
    pub tol: Option<f64>,
    /// The iteration limit, 1 to [`MAX_ITER_MAX`] (default: the method's).
    pub max_iter: Option<i64>,
}

/// A checked FK request: everything a solve needs.
#[derive(Debug, Clone, PartialEq)]
pub struct FkPlan {
    /// The formulation.
    pub formulation: Formulation,
    /// The algorithm.
    pub method: Method,
    /// The first guess.
    pub guess: Pose,
    /// Tolerances and limits.
    pub settings: FkSettings,
}

/// The formulation used when none is asked for: F3 for a planar platform
/// (its canonical form exists), F1 otherwise.
pub(crate) fn default_formulation(design: &Design) -> Formulation {
    crate::fk::default_formulation(design.platform_joints())
}

/// A formulation by name, or an error naming `formulation` and the choices.
pub(crate) fn formulation_named(name: &str) -> Result<Formulation> {
    name.parse::<Formulation>().map_err(|_| {
        Error::invalid(
            "formulation",
            name,
            names_list(&Formulation::ALL, Formulation::name),
        )
    })
}

/// An algorithm by name, or an error naming `method` and the choices.
pub(crate) fn method_named(name: &str) -> Result<Method> {
    name.parse::<Method>()
        .map_err(|_| Error::invalid("method", name, names_list(&Method::ALL, Method::name)))
}

/// The solver settings of `method` with a user's `tol` (0 to [`TOL_MAX`])
/// and `max_iter` (1 to [`MAX_ITER_MAX`]) in place of the method's own:
/// the one place these ranges are checked (errors name `tol`, `max_iter`),
/// for the CLI, Python and the study kinds alike.
pub fn solver_settings(
    method: Method,
    tol: Option<f64>,
    max_iter: Option<i64>,
) -> Result<FkSettings> {
    let mut settings = FkSettings::for_method(method);
    if let Some(t) = tol {
        if !(t.is_finite() && (0.0..=TOL_MAX).contains(&t)) {
            return Err(Error::invalid(
                "tol",
                crate::numbers::number(t),
                format!("0 to {TOL_MAX:e}"),
            ));
        }
        settings.tol = t;
    }
    if let Some(m) = max_iter {
        settings.max_iter = whole_in("max_iter", m, 1, MAX_ITER_MAX)?;
    }
    settings.validate()?;
    Ok(settings)
}

impl FkOptions {
    /// Decides the defaults and checks every range (errors name the field:
    /// `formulation`, `method`, `guess`, `tol`, `max_iter`).
    pub fn plan(&self, design: &Design) -> Result<FkPlan> {
        let formulation = match &self.formulation {
            Some(f) => formulation_named(f)?,
            None => default_formulation(design),
        };
        let method = match &self.method {
            Some(m) => method_named(m)?,
            None => Method::Nr,
        };
        let guess = match &self.guess_deg {
            Some(g) => {
                check_pose("guess", g)?;
                PoseDeg::from_array(*g).to_pose()
            }
            None => design.home_pose(),
        };
        let settings = solver_settings(method, self.tol, self.max_iter)?;
        Ok(FkPlan {
            formulation,
            method,
            guess,
            settings,
        })
    }
}

/// What a front-end asks of the replay of a length log: the solve's
/// options, and a predictor and assembly-mode margins; `None` takes the
/// default.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReplayOptions {
    /// The solve of each row (the guess is the first row's).
    pub fk: FkOptions,
    /// An eq. 15 predictor by name (default `none`).
    pub predictor: Option<String>,
    /// Every how many rows to compute every assembly mode, 1 to 10⁹
    /// (default: never).
    pub modes_every: Option<i64>,
    /// The mode margin below which a row is reported, a length ≥ 0.
    pub margin_threshold: Option<f64>,
}

impl ReplayOptions {
    /// The checked replay settings and the first guess (errors name
    /// `predictor`, `modes_every`, `margin_threshold` or a field of
    /// [`FkOptions::plan`]).
    pub fn plan(&self, design: &Design) -> Result<(ReplaySettings, Pose)> {
        let plan = self.fk.plan(design)?;
        let predictor = match &self.predictor {
            Some(p) => p.parse::<Predictor>().map_err(|_| {
                Error::invalid("predictor", p, names_list(&Predictor::ALL, Predictor::name))
            })?,
            None => Predictor::None,
        };
        let modes_every = match self.modes_every {
            Some(n) => whole_in("modes_every", n, 1, MODES_EVERY_MAX)?,
            None => 0,
        };
        if let Some(t) = self.margin_threshold {
            if !(t.is_finite() && t >= 0.0) {
                return Err(Error::invalid(
                    "margin_threshold",
                    crate::numbers::number(t),
                    "a length ≥ 0",
                ));
            }
        }
        let settings = ReplaySettings {
            formulation: plan.formulation,
            method: plan.method,
            predictor,
            fk: plan.settings,
            modes_every,
            margin_threshold: self.margin_threshold,
        };
        Ok((settings, plan.guess))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::DesignSpec;

    fn table1() -> Design {
        DesignSpec::preset("table1").unwrap().build(None).unwrap()
    }

    #[test]
    fn defaults_and_ranges() {
        let d = table1();
        let p = FkOptions::default().plan(&d).unwrap();
        assert_eq!(p.method, Method::Nr);
        assert_eq!(p.formulation, default_formulation(&d));
        assert_eq!(p.guess, d.home_pose());
        let bad = |o: FkOptions| o.plan(&d).unwrap_err().to_string();
        assert_eq!(
            bad(FkOptions {
                tol: Some(1e-3),
                ..Default::default()
            }),
            "invalid value for `tol`: 0.001 (allowed: 0 to 1e-6)"
        );
        assert_eq!(
            bad(FkOptions {
                max_iter: Some(0),
                ..Default::default()
            }),
            "invalid value for `max_iter`: 0 (allowed: 1 to 1000000)"
        );
        assert_eq!(
            bad(FkOptions {
                method: Some("newton".into()),
                ..Default::default()
            }),
            "invalid value for `method`: newton (allowed: nr, nr-const, powell, hooke-jeeves, steepest, dfp)"
        );
        assert_eq!(
            bad(FkOptions {
                formulation: Some("f4".into()),
                ..Default::default()
            }),
            "invalid value for `formulation`: f4 (allowed: f1, f2, f3, f5)"
        );
    }

    #[test]
    fn joint_values_are_checked_by_model() {
        let d = table1();
        let e = check_joint_values(&d, &[70.0, 70.0, -1.0, 70.0, 70.0, 70.0]).unwrap_err();
        assert_eq!((e.index, e.column(&d)), (2, "l3".to_string()));
        assert_eq!(
            e.in_list("lengths").to_string(),
            "invalid value for `lengths`: value 3 is -1 (allowed: a length in (0, 1e9])"
        );
        assert!(check_joint_values(&d, &[70.0; 6]).is_ok());
        assert!(check_joint_values(&d, &[f64::NAN; 6]).is_err());
    }
}
