//! Shared helpers for the unit tests of the FK module.

use nalgebra::{SVector, Vector3};
use proptest::prelude::*;

use super::canonical::Canonical;
use super::system::System;
use crate::pose::{rot_rpy, Pose};

/// Joints of a design in scaled units.
#[derive(Debug, Clone)]
pub(crate) struct Geo {
    pub base: [Vector3<f64>; 6],
    pub platform: [Vector3<f64>; 6],
}

/// The paper's Table 1 design divided by the base radius 50.
pub(crate) fn reference_design() -> Geo {
    let on = |r: f64, deg: f64, z: f64| {
        let a = deg.to_radians();
        Vector3::new(r * a.cos(), r * a.sin(), z)
    };
    let b = [-15.0, 15.0, 105.0, 135.0, 225.0, 255.0];
    let p = [-45.0, 45.0, 75.0, 165.0, 195.0, 285.0];
    Geo {
        base: b.map(|a| on(1.0, a, 0.0)),
        platform: p.map(|a| on(0.5, a, -0.2)),
    }
}

/// Random 6-6 designs of unit size: joints spread around the circle with
/// jitter; the base may be non-planar if `base_may_bend`, the platform lies
/// in a random plane or, if `platform_may_bend`, may be non-planar.
pub(crate) fn any_design(
    base_may_bend: bool,
    platform_may_bend: bool,
) -> impl Strategy<Value = Geo> {
    let joint = |r: std::ops::Range<f64>, z: f64| (-0.35f64..0.35, r, -z..z);
    (
        prop::array::uniform6(joint(0.7..1.0, 0.2)),
        prop::array::uniform6(joint(0.3..0.6, 0.1)),
        any::<bool>(),
        any::<bool>(),
        (-0.3f64..0.3, -0.3f64..0.3, -0.3f64..0.0),
    )
        .prop_map(move |(bj, pj, bend_b, bend_p, (tx, ty, pz))| {
            let tilt = rot_rpy(tx, ty, 0.0);
            let base = std::array::from_fn(|i| {
                let (da, r, z) = bj[i];
                let a = (i as f64) * std::f64::consts::FRAC_PI_3 + da;
                Vector3::new(
                    r * a.cos(),
                    r * a.sin(),
                    if base_may_bend && bend_b { z } else { 0.0 },
                )
            });
            let platform = std::array::from_fn(|i| {
                let (da, r, z) = pj[i];
                let a = (i as f64 + 0.5) * std::f64::consts::FRAC_PI_3 + da;
                let z = if platform_may_bend && bend_p { z } else { 0.0 };
                tilt * Vector3::new(r * a.cos(), r * a.sin(), z) + Vector3::new(0.0, 0.0, pz)
            });
            Geo { base, platform }
        })
}

/// Random poses of a unit-size design.
pub(crate) fn any_pose() -> impl Strategy<Value = Pose> {
    (
        -0.15f64..0.15,
        -0.15f64..0.15,
        0.9f64..1.5,
        -0.35f64..0.35,
        -0.35f64..0.35,
        -0.6f64..0.6,
    )
        .prop_map(|(x, y, z, a, b, g)| Pose {
            t: Vector3::new(x, y, z),
            r: rot_rpy(a, b, g),
        })
}

/// Random vectors with components in `[−mag, mag]`.
pub(crate) fn small_offset<const N: usize>(mag: f64) -> impl Strategy<Value = SVector<f64, N>> {
    prop::array::uniform::<_, N>(-mag..mag).prop_map(|a| SVector::<f64, N>::from_column_slice(&a))
}

/// Squared strut lengths of a pose.
pub(crate) fn squared_lengths(g: &Geo, pose: &Pose) -> [f64; 6] {
    std::array::from_fn(|i| (pose.t + pose.r * g.platform[i] - g.base[i]).norm_squared())
}

/// Compares the analytic Jacobian with central finite differences.
pub(crate) fn check_jacobian<const N: usize, S: System<N>>(
    sys: &S,
    x: &SVector<f64, N>,
) -> Result<(), TestCaseError> {
    let (r, j) = sys.residual_jacobian(x);
    prop_assert!((r - sys.residual(x)).amax() <= 1e-14 * (1.0 + r.amax()));
    let h = 1e-6;
    for c in 0..N {
        let mut xp = *x;
        let mut xm = *x;
        xp[c] += h;
        xm[c] -= h;
        let col = (sys.residual(&xp) - sys.residual(&xm)) / (2.0 * h);
        for i in 0..N {
            let (a, n) = (j[(i, c)], col[i]);
            prop_assert!(
                (a - n).abs() <= 1e-7 * (1.0 + a.abs()),
                "J[{i},{c}] analytic {a} numeric {n}"
            );
        }
    }
    Ok(())
}

/// Checks a formulation at a true pose: the residual vanishes at its
/// unknowns `x`, and the analytic Jacobian matches finite differences at
/// `x + dx` (see [`check_jacobian`]).
pub(crate) fn check_at_solution<const N: usize, S: System<N>>(
    sys: &S,
    x: &SVector<f64, N>,
    dx: &SVector<f64, N>,
) -> Result<(), TestCaseError> {
    prop_assert!(sys.residual(x).amax() <= 1e-12, "{}", sys.residual(x));
    check_jacobian(sys, &(x + dx))
}

/// The canonical frames of a random design for F2 and F3; the case is
/// rejected when a joint triangle is ill shaped (see [`well_shaped`]) or
/// degenerate.
pub(crate) fn canonical(g: &Geo) -> Result<Canonical, TestCaseError> {
    prop_assume!(well_shaped(g));
    Canonical::new(&g.base, &g.platform).map_err(|_| TestCaseError::reject("degenerate"))
}

/// `true` if joints 0, 1, 2 of both sides form a reasonably shaped triangle
/// (the canonical formulation divides by its height, so near-collinear
/// triples make F2/F3 ill-conditioned).
pub(crate) fn well_shaped(g: &Geo) -> bool {
    let ok = |p: &[Vector3<f64>; 6]| {
        let u = p[1] - p[0];
        let v = p[2] - p[0];
        u.cross(&v).norm() >= 0.25 * u.norm() * v.norm()
    };
    ok(&g.base) && ok(&g.platform)
}
