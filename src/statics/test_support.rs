//! Helpers of the statics unit tests: the designs, poses near home, and
//! finite differences of the tool's own inverse kinematics (independent of
//! the line matrix the figures are computed from).

use nalgebra::{Matrix6, Vector3, Vector6};

use super::LengthUnit;
use crate::geometry::{
    Design, GuidewayDesign, GuidewayParams, JointAxis, RootRule, StewartDesign, StewartParams,
};
use crate::ik::ik;
use crate::pose::{rot_from_rotvec, rot_rpy, Pose};
use crate::rng::SplitMix64;

/// The length unit of the test designs (the paper's are in mm).
pub(crate) const UNIT: LengthUnit = LengthUnit::Mm;

/// Every datasheet input: a 20 kg payload off the tool point with process
/// loads of 100 N and 5 N·m, actuators of 50 N/µm, 500 N, 50 mm/s and
/// ±0.5 µm.
pub(crate) fn full_inputs() -> super::StaticsInputs {
    super::StaticsInputs {
        unit: UNIT,
        load: Some(super::Load {
            mass_kg: 20.0,
            com: Vector3::new(0.0, 0.0, 15.0),
            force_n: 100.0,
            moment_n_m: 5.0,
            ..super::Load::default()
        }),
        actuators: super::Actuators {
            stiffness_n_per_um: Some(50.0),
            ea_n: None,
            max_force_n: Some(500.0),
            max_speed_mm_s: Some(50.0),
            resolution_um: Some(0.5),
        },
    }
}

/// Finite-difference steps: translation (m) and rotation (rad).
const STEP_M: f64 = 1e-6;
const STEP_RAD: f64 = 1e-5;

/// Both models, 6-6 and shared-joint layouts: Table 1, its 3-6 (φ = 0)
/// and 6-3 (θ = 0) variants, Table 2 and its 6-3 variant (θ = 0).
pub(crate) fn cases() -> Vec<(&'static str, Design)> {
    let stewart = |phi: f64, theta: f64| {
        let p = StewartParams {
            phi_deg: phi,
            theta_deg: theta,
            ..StewartParams::table1()
        };
        Design::Stewart(StewartDesign::from_params(&p, JointAxis::HomeStrut).expect("valid"))
    };
    let guideway_63 = GuidewayDesign::from_params(
        &GuidewayParams {
            theta_deg: 0.0,
            ..GuidewayParams::table2()
        },
        RootRule::LowS,
        JointAxis::HomeStrut,
    )
    .expect("valid");
    vec![
        ("table1 6-6", Design::Stewart(StewartDesign::table1())),
        ("table1 3-6", stewart(0.0, 30.0)),
        ("table1 6-3", stewart(30.0, 0.0)),
        ("table2 6-6", Design::Guideway(GuidewayDesign::table2())),
        ("table2 6-3", Design::Guideway(guideway_63)),
    ]
}

/// A pose within a few length units and a few degrees of home.
pub(crate) fn near_home(design: &Design, rng: &mut SplitMix64) -> Pose {
    let home = design.home_pose();
    let t = home.t + Vector3::new(rng.sym(3.0), rng.sym(3.0), rng.sym(3.0));
    let r = rot_rpy(rng.sym(0.08), rng.sym(0.08), rng.sym(0.08)) * home.r;
    Pose { t, r }
}

/// The pose moved by `dx = (δt, δθ)`, δt in metres and δθ a rotation
/// vector (rad) in the base frame: `t + δt`, `exp(δθ×) R`.
pub(crate) fn moved(pose: &Pose, dx: &Vector6<f64>) -> Pose {
    let dt = Vector3::new(dx[0], dx[1], dx[2]) / UNIT.metres();
    let dr = Vector3::new(dx[3], dx[4], dx[5]);
    Pose {
        t: pose.t + dt,
        r: rot_from_rotvec(&dr) * pose.r,
    }
}

/// Actuator coordinates in metres from the inverse kinematics: strut
/// lengths (model 1), slider positions `s·|B_k − B_p|` (model 2).
pub(crate) fn actuator_coordinates_m(design: &Design, pose: &Pose) -> [f64; 6] {
    let kin = ik(design, pose);
    std::array::from_fn(|i| {
        let q = match design {
            Design::Stewart(_) => kin.struts[i].length,
            Design::Guideway(g) => {
                kin.struts[i].s.expect("a real root") * (g.bk[i] - g.bp[i]).norm()
            }
        };
        q * UNIT.metres()
    })
}

/// The steps of a pose change along `dir` (SI components).
fn step(dir: usize) -> f64 {
    if dir < 3 {
        STEP_M
    } else {
        STEP_RAD
    }
}

/// Central difference of the actuator coordinates along the twist `xi`
/// (scaled so the step is small): an estimate of `J_act·xi`.
pub(crate) fn actuator_rates_fd(design: &Design, pose: &Pose, xi: &Vector6<f64>) -> [f64; 6] {
    let scale = STEP_M / xi.norm().max(f64::MIN_POSITIVE);
    let plus = actuator_coordinates_m(design, &moved(pose, &(xi * scale)));
    let minus = actuator_coordinates_m(design, &moved(pose, &(-xi * scale)));
    std::array::from_fn(|i| (plus[i] - minus[i]) / (2.0 * scale))
}

/// The actuator Jacobian by central differences of the inverse kinematics,
/// one pose coordinate at a time.
pub(crate) fn actuator_jacobian_fd(design: &Design, pose: &Pose) -> Matrix6<f64> {
    let mut j = Matrix6::zeros();
    for k in 0..6 {
        let mut dx = Vector6::zeros();
        dx[k] = step(k);
        let plus = actuator_coordinates_m(design, &moved(pose, &dx));
        let minus = actuator_coordinates_m(design, &moved(pose, &(-dx)));
        for i in 0..6 {
            j[(i, k)] = (plus[i] - minus[i]) / (2.0 * step(k));
        }
    }
    j
}

/// The Hessian of `energy` (a function of the SI pose change) at 0 by
/// central differences: `[U(+j+k) − U(+j−k) − U(−j+k) + U(−j−k)] / 4 h_j h_k`.
pub(crate) fn hessian_fd(energy: impl Fn(&Vector6<f64>) -> f64) -> Matrix6<f64> {
    let mut h = Matrix6::zeros();
    for j in 0..6 {
        for k in j..6 {
            let mut ej = Vector6::zeros();
            ej[j] = step(j);
            let mut ek = Vector6::zeros();
            ek[k] = step(k);
            let v = (energy(&(ej + ek)) - energy(&(ej - ek)) - energy(&(-ej + ek))
                + energy(&(-ej - ek)))
                / (4.0 * step(j) * step(k));
            h[(j, k)] = v;
            h[(k, j)] = v;
        }
    }
    h
}

/// `n` nearly uniform unit vectors (the Fibonacci lattice on the sphere).
pub(crate) fn sphere_points(n: usize) -> Vec<Vector3<f64>> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let a = golden * k as f64;
            Vector3::new(r * a.cos(), r * a.sin(), z)
        })
        .collect()
}

/// The unit vector of polar angle `a[0]` and azimuth `a[1]`.
pub(crate) fn direction(a: &[f64]) -> Vector3<f64> {
    let (st, ct) = a[0].sin_cos();
    let (sp, cp) = a[1].sin_cos();
    Vector3::new(st * cp, st * sp, ct)
}

/// Polar angle and azimuth of a unit vector.
pub(crate) fn angles(v: &Vector3<f64>) -> [f64; 2] {
    [v.z.clamp(-1.0, 1.0).acos(), v.y.atan2(v.x)]
}

/// Refines a maximum of `f` over `N` angles from `x0` by a pattern search
/// (steps ±h along each angle, h halved when no step improves), returning
/// the largest value found. Every value it returns is one `f` attains.
pub(crate) fn refine_max<const N: usize>(f: impl Fn(&[f64; N]) -> f64, x0: [f64; N]) -> f64 {
    let mut x = x0;
    let mut best = f(&x);
    let mut h = 0.05;
    while h > 1e-9 {
        let mut improved = false;
        for k in 0..N {
            for sign in [1.0, -1.0] {
                let mut y = x;
                y[k] += sign * h;
                let v = f(&y);
                if v > best {
                    best = v;
                    x = y;
                    improved = true;
                }
            }
        }
        if !improved {
            h *= 0.5;
        }
    }
    best
}

/// The design with every length times `factor` (the same machine in
/// another length unit).
pub(crate) fn scaled(design: &Design, factor: f64) -> Design {
    let s = |j: &[Vector3<f64>; 6]| j.map(|p| p * factor);
    match design {
        Design::Stewart(d) => Design::Stewart(
            StewartDesign::from_joints(
                s(&d.base),
                s(&d.platform),
                d.lmin * factor,
                d.lmax * factor,
                d.psi_rad.map(f64::to_degrees),
                d.joint_axis.clone(),
            )
            .expect("valid"),
        ),
        Design::Guideway(g) => Design::Guideway(
            GuidewayDesign::from_joints(
                s(&g.bp),
                s(&g.bk),
                s(&g.platform),
                g.l * factor,
                g.psi_rad.map(f64::to_degrees),
                g.root,
                g.joint_axis.clone(),
            )
            .expect("valid"),
        ),
    }
}
