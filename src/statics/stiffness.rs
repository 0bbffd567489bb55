//! Cartesian stiffness at the tool point, and the deflections it gives
//! under the payload and the process loads.
//!
//! Items: [`Stiffness`], [`Deflection`].
//!
//! The struts are linear springs along their lines, of stiffness `k_i`
//! (N/m); a small pose change `δx` lengthens line `i` by `J_i δx`, so its
//! tension is `k_i J_i δx` and the wrench on the platform `K δx` with
//! `K = Jᵀ diag(k) J` (Gosselin, "Stiffness mapping for parallel
//! manipulators", IEEE Trans. Robot. Autom. 6(3), 1990; Merlet, *Parallel
//! Robots*, 2nd ed., 2006, ch. 8 "Static analysis"). The geometric term of
//! the preload (the change of the lines' directions under the strut forces
//! of the payload) is **not** included: `K` is the stiffness about an
//! unloaded pose. The compliance `C = K⁻¹ = G diag(1/k) Gᵀ` (`G = J⁻¹`).
//!
//! Line stiffness. Model 1: the actuator stiffness `k_a`
//! (`stiffness_n_per_um`), or `EA / l` at the current length (a design
//! file gives one of the two; both would act in series). Model 2: the slider drive `k_d` acts along the guideway; a
//! slider moving by `δσ` lengthens the strut by `−c δσ`, and the slider
//! balances `c τ = k_d δσ`, so the drive in series with the strut
//! (`k_s = EA / l`, rigid without `ea_n`) gives the line stiffness
//! `1 / (c²/k_d + 1/k_s)`. A part without a stiffness is rigid.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use super::bounds::{
    process_ceiling, process_ceiling_cheap, stiffness_floor, stiffness_floor_cheap, Scalar,
};
use super::lines::PoseLines;
use super::worst_case::{lambda_max_sym3, worst_deflection};
use super::{Actuators, Load};

/// N/m in one N/µm (and N·m/rad in one N·m/µrad).
pub(crate) const PER_UM: f64 = 1e6;

/// The stiffness at one pose: `K = Jᵀ diag(k) J` and its inverse, with
/// the line stiffnesses `k` of the module docs of [`crate::statics`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stiffness {
    /// The stiffness of each line (actuator and strut in series), N/µm.
    pub line_n_per_um: [f64; 6],
    /// `K = Jᵀ diag(k) J` at the tool point, SI: the blocks map
    /// (translation m, rotation rad) to (force N, moment N·m), so
    /// `K_tt` is in N/m, `K_tr` and `K_rt` in N/rad = N·m/m, `K_rr` in
    /// N·m/rad. Without the preload's geometric term.
    pub cartesian_si: Matrix6<f64>,
    /// The compliance `C = K⁻¹`, SI (m/N, m/(N·m) = rad/N, rad/(N·m)).
    pub compliance_si: Matrix6<f64>,
    /// The smallest translational stiffness over force directions (no
    /// moment), `1/σmax(C_tt)`, N/µm.
    pub translational_min_n_per_um: f64,
    /// The smallest rotational stiffness over moment directions (no force),
    /// `1/σmax(C_rr)`, N·m/µrad.
    pub rotational_min_n_m_per_urad: f64,
}

/// Deflections of the tool point (base frame), from the compliance `C`.
/// The worst cases over the process loads are exact: with `A`, `B` the
/// 3×3 blocks of `C` that map force and moment to the translation (or the
/// rotation), `max |A f + B m|` over `|f| ≤ F`, `|m| ≤ M` is the square
/// root of `min over t ∈ (0, 1) of λmax(F² AAᵀ/t + M² BBᵀ/(1 − t))`
/// (strong duality: Polyak 1998, the S-lemma with two constraints), at
/// least `max(F σmax(A), M σmax(B))` and at most `F σmax(A) + M σmax(B)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deflection {
    /// Translation under the payload alone, `C_t w_p`, µm.
    pub payload_translation_um: Vector3<f64>,
    /// Rotation (rotation vector) under the payload alone, µrad.
    pub payload_rotation_urad: Vector3<f64>,
    /// The largest translation under any process force `|f| ≤ F` with any
    /// moment `|m| ≤ M` (without the payload), µm.
    pub process_translation_worst_um: f64,
    /// The largest rotation under those loads, µrad.
    pub process_rotation_worst_urad: f64,
}

impl Deflection {
    /// The size of [`Deflection::payload_translation_um`], µm.
    pub fn payload_translation_norm_um(&self) -> f64 {
        self.payload_translation_um.norm()
    }

    /// The size of [`Deflection::payload_rotation_urad`], µrad.
    pub fn payload_rotation_norm_urad(&self) -> f64 {
        self.payload_rotation_urad.norm()
    }
}

/// The line stiffnesses `k_i`, N/m (see the module docs); `None` when
/// the actuators give neither `stiffness_n_per_um` nor `ea_n`.
pub(crate) fn line_stiffness(lines: &PoseLines, actuators: &Actuators) -> Option<[f64; 6]> {
    if actuators.stiffness_n_per_um.is_none() && actuators.ea_n.is_none() {
        return None;
    }
    let c = lines.drive_cosines();
    let l = lines.strut_lengths_m();
    Some(std::array::from_fn(|i| {
        // Compliances in series, m/N; a missing part is rigid.
        let drive = actuators
            .stiffness_n_per_um
            .map_or(0.0, |k| c[i] * c[i] / (k * PER_UM));
        let strut = actuators.ea_n.map_or(0.0, |ea| l[i] / ea);
        1.0 / (drive + strut)
    }))
}

/// The stiffness at `lines`; `None` without a stiffness input or at a
/// singular pose.
#[cfg(test)]
pub(crate) fn stiffness(lines: &PoseLines, actuators: &Actuators) -> Option<Stiffness> {
    stiffness_beyond(lines, actuators, &Beyond::NONE)
}

/// Thresholds for a search of the worst value over many poses
/// ([`crate::workspace::statics_levels`]): a figure that needs an
/// eigenvalue or the duality search is left NaN where a cheap bound proves
/// it no worse than its threshold (not below it for a stiffness, not above
/// it for a deflection; [`super::bounds`]: a cheap bound, then a tight
/// one), since it could not change the worst. NaN
/// thresholds: every figure exact.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Beyond {
    /// [`Stiffness::translational_min_n_per_um`].
    pub stiffness_min_n_per_um: f64,
    /// [`Stiffness::rotational_min_n_m_per_urad`].
    pub stiffness_rot_min_n_m_per_urad: f64,
    /// [`Deflection::process_translation_worst_um`].
    pub deflection_process_um: f64,
    /// [`Deflection::process_rotation_worst_urad`].
    pub deflection_process_rot_urad: f64,
    /// Whether [`Stiffness::cartesian_si`] is computed (NaN otherwise: a
    /// search over poses needs only the compliance).
    pub cartesian: bool,
}

impl Beyond {
    /// No threshold: every figure exact.
    pub const NONE: Self = Self {
        stiffness_min_n_per_um: f64::NAN,
        stiffness_rot_min_n_m_per_urad: f64::NAN,
        deflection_process_um: f64::NAN,
        deflection_process_rot_urad: f64::NAN,
        cartesian: true,
    };
}

/// `1/λmax(c)/PER_UM` for a symmetric positive semi-definite 3×3
/// compliance block, or NaN when it is provably not below `beyond`
/// ([`super::bounds::stiffness_floor`]: λmax from above, hence the
/// stiffness from below).
fn smallest_stiffness(c: &Matrix3<f64>, beyond: f64) -> f64 {
    let c3 = block3(c);
    // The tight bound only where the cheap one does not skip and there is
    // a threshold to beat.
    if stiffness_floor_cheap(Scalar, &c3) >= beyond
        || (!beyond.is_nan() && stiffness_floor(Scalar, &c3) >= beyond)
    {
        return f64::NAN;
    }
    1.0 / lambda_max_sym3(c) / PER_UM
}

/// `m` as rows.
fn block3(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]])
}

/// [`stiffness`] with the thresholds of `beyond` (see [`Beyond`]).
pub(crate) fn stiffness_beyond(
    lines: &PoseLines,
    actuators: &Actuators,
    beyond: &Beyond,
) -> Option<Stiffness> {
    let k = line_stiffness(lines, actuators)?;
    let g = lines.inverse_si()?;
    let j = lines.jacobian_si();
    let gk = Matrix6::from_fn(|row, i| g[(row, i)] / k[i]);
    let cartesian = match beyond.cartesian {
        true => {
            let kj = Matrix6::from_fn(|i, col| k[i] * j[(i, col)]);
            symmetric(|a, b| j.column(a).dot(&kj.column(b)))
        }
        false => Matrix6::repeat(f64::NAN),
    };
    // C = G diag(1/k) Gᵀ: entry (a, b) is row a of G·diag(1/k) against row b of G.
    let compliance = symmetric(|a, b| gk.row(a).dot(&g.row(b)));
    let ctt: Matrix3<f64> = compliance.fixed_view::<3, 3>(0, 0).into_owned();
    let crr: Matrix3<f64> = compliance.fixed_view::<3, 3>(3, 3).into_owned();
    Some(Stiffness {
        line_n_per_um: k.map(|v| v / PER_UM),
        cartesian_si: cartesian,
        compliance_si: compliance,
        translational_min_n_per_um: smallest_stiffness(&ctt, beyond.stiffness_min_n_per_um),
        rotational_min_n_m_per_urad: smallest_stiffness(
            &crr,
            beyond.stiffness_rot_min_n_m_per_urad,
        ),
    })
}

/// The symmetric matrix with upper triangle `entry(a, b)`, `a ≤ b`.
fn symmetric(entry: impl Fn(usize, usize) -> f64) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    for a in 0..6 {
        for b in a..6 {
            let v = entry(a, b);
            m[(a, b)] = v;
            m[(b, a)] = v;
        }
    }
    m
}

/// The deflections under `load` with the compliance of `stiffness`;
/// `payload` is the payload wrench (N, N·m).
#[cfg(test)]
pub(crate) fn deflection(stiffness: &Stiffness, load: &Load, payload: &Vector6<f64>) -> Deflection {
    deflection_beyond(stiffness, load, payload, &Beyond::NONE)
}

/// `max |A f + B m|` over the process loads, µm (or µrad), or NaN when
/// the bound of [`super::bounds::process_ceiling`] is not above `beyond`.
fn process_worst(a: &Matrix3<f64>, b: &Matrix3<f64>, f: f64, m: f64, beyond: f64) -> f64 {
    let (a3, b3) = (block3(a), block3(b));
    if process_ceiling_cheap(Scalar, &a3, &b3, f, m) <= beyond
        || (!beyond.is_nan() && process_ceiling(Scalar, &a3, &b3, f, m) <= beyond)
    {
        return f64::NAN;
    }
    worst_deflection(a, b, f, m) * PER_UM
}

/// [`deflection`] with the thresholds of `beyond` (see [`Beyond`]).
pub(crate) fn deflection_beyond(
    stiffness: &Stiffness,
    load: &Load,
    payload: &Vector6<f64>,
    beyond: &Beyond,
) -> Deflection {
    let c = &stiffness.compliance_si;
    let d = c * payload * PER_UM;
    let block =
        |r: usize, col: usize| -> Matrix3<f64> { c.fixed_view::<3, 3>(r, col).into_owned() };
    let (f, m) = (load.force_n, load.moment_n_m);
    Deflection {
        payload_translation_um: Vector3::new(d[0], d[1], d[2]),
        payload_rotation_urad: Vector3::new(d[3], d[4], d[5]),
        process_translation_worst_um: process_worst(
            &block(0, 0),
            &block(0, 3),
            f,
            m,
            beyond.deflection_process_um,
        ),
        process_rotation_worst_urad: process_worst(
            &block(3, 0),
            &block(3, 3),
            f,
            m,
            beyond.deflection_process_rot_urad,
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Design;
    use crate::ik::ik;
    use crate::rng::SplitMix64;
    use crate::statics::forces::payload_wrench;
    use crate::statics::test_support::{
        actuator_coordinates_m, angles, cases, direction, hessian_fd, moved, near_home, refine_max,
        sphere_points, UNIT,
    };

    fn actuators(stiffness: Option<f64>, ea: Option<f64>) -> Actuators {
        Actuators {
            stiffness_n_per_um: stiffness,
            ea_n: ea,
            ..Default::default()
        }
    }

    /// Asserts `a ≈ b` entry by entry, relative to `√(b_jj b_kk)`.
    fn assert_close(a: &Matrix6<f64>, b: &Matrix6<f64>, tol: f64, what: &str) {
        for j in 0..6 {
            for k in 0..6 {
                let scale = (b[(j, j)] * b[(k, k)]).sqrt();
                assert!(
                    (a[(j, k)] - b[(j, k)]).abs() <= tol * scale,
                    "{what} ({j}, {k}): {} vs {}",
                    a[(j, k)],
                    b[(j, k)]
                );
            }
        }
    }

    /// `K` against the Hessian, by finite differences, of the spring energy
    /// `U(x) = ½ Σ k_i (q_i(x) − q_i(x0))²` with the actuator coordinates
    /// from the inverse kinematics (zero preload at x0): model 1 with an
    /// actuator stiffness and with `EA/l`, model 2 with rigid struts.
    #[test]
    fn stiffness_is_the_hessian_of_the_spring_energy() {
        let mut rng = SplitMix64::new(17);
        for (name, design) in cases() {
            let pose = near_home(&design, &mut rng);
            let lines = PoseLines::at(&design, &pose, UNIT).expect("assembled");
            let q0 = actuator_coordinates_m(&design, &pose);
            let mut inputs = vec![(actuators(Some(40.0), None), [40.0 * PER_UM; 6])];
            if let Design::Stewart(_) = design {
                // EA / l at the current length.
                let ea = 3e6;
                inputs.push((actuators(None, Some(ea)), q0.map(|l| ea / l)));
            }
            for (act, k) in inputs {
                let s = stiffness(&lines, &act).expect("stiffness given");
                let energy = |dx: &Vector6<f64>| {
                    let q = actuator_coordinates_m(&design, &moved(&pose, dx));
                    (0..6)
                        .map(|i| 0.5 * k[i] * (q[i] - q0[i]).powi(2))
                        .sum::<f64>()
                };
                let h = hessian_fd(energy);
                assert_close(&s.cartesian_si, &h, 1e-6, name);
            }
        }
    }

    /// Model 2 with elastic struts: the energy of a pose change is that of
    /// the drive and strut springs with each slider where it balances
    /// (minimised by Newton's method over the slider position, from the
    /// joints of the inverse kinematics); its Hessian is `K` with the
    /// series line stiffness.
    #[test]
    fn guideway_stiffness_puts_the_struts_in_series_with_the_drives() {
        let mut rng = SplitMix64::new(19);
        let (kd, ea) = (30.0 * PER_UM, 4e6);
        for (name, design) in cases() {
            let Design::Guideway(g) = &design else {
                continue;
            };
            let pose = near_home(&design, &mut rng);
            let lines = PoseLines::at(&design, &pose, UNIT).expect("assembled");
            let s = stiffness(&lines, &actuators(Some(kd / PER_UM), Some(ea))).unwrap();
            let m = UNIT.metres();
            let ks = ea / (g.l * m);
            let kin0 = ik(&design, &pose);
            let sigma0: [f64; 6] =
                std::array::from_fn(|i| kin0.struts[i].s.unwrap() * (g.bk[i] - g.bp[i]).norm());
            let energy = |dx: &Vector6<f64>| {
                let p = moved(&pose, dx);
                let mut total = 0.0;
                for i in 0..6 {
                    let a = p.apply(&g.platform[i]);
                    let gdir = (g.bk[i] - g.bp[i]).normalize();
                    // E(σ) = ½ m² [k_d (σ − σ0)² + k_s (d(σ) − l)²], σ in design units.
                    let mut sigma = sigma0[i];
                    let parts = |sigma: f64| {
                        let w = a - g.bp[i] - sigma * gdir;
                        let d = w.norm();
                        let d1 = -gdir.dot(&w) / d;
                        let d2 = (1.0 - d1 * d1) / d;
                        (d, d1, d2)
                    };
                    for _ in 0..30 {
                        let (d, d1, d2) = parts(sigma);
                        let e1 = kd * (sigma - sigma0[i]) + ks * (d - g.l) * d1;
                        let e2 = kd + ks * (d1 * d1 + (d - g.l) * d2);
                        sigma -= e1 / e2;
                    }
                    let (d, _, _) = parts(sigma);
                    total +=
                        0.5 * m * m * (kd * (sigma - sigma0[i]).powi(2) + ks * (d - g.l).powi(2));
                }
                total
            };
            let h = hessian_fd(energy);
            assert_close(&s.cartesian_si, &h, 1e-6, name);
            // Not the rigid-strut stiffness: the struts' compliance shows.
            let rigid = stiffness(&lines, &actuators(Some(kd / PER_UM), None)).unwrap();
            assert!(rigid.translational_min_n_per_um > 1.01 * s.translational_min_n_per_um);
        }
    }

    /// `C K = I`, and the smallest stiffnesses against the largest singular
    /// values of the compliance blocks by nalgebra's SVD.
    #[test]
    fn compliance_inverts_stiffness_and_the_minima_are_its_singular_values() {
        let mut rng = SplitMix64::new(23);
        for (name, design) in cases() {
            let pose = near_home(&design, &mut rng);
            let lines = PoseLines::at(&design, &pose, UNIT).unwrap();
            let s = stiffness(&lines, &actuators(Some(25.0), Some(2e6))).unwrap();
            let ck = s.compliance_si * s.cartesian_si;
            assert!((ck - Matrix6::identity()).amax() < 1e-9, "{name}: {ck}");
            let ctt = s.compliance_si.fixed_view::<3, 3>(0, 0).into_owned();
            let crr = s.compliance_si.fixed_view::<3, 3>(3, 3).into_owned();
            let t = 1.0 / ctt.singular_values().max() / PER_UM;
            let r = 1.0 / crr.singular_values().max() / PER_UM;
            assert!(
                (s.translational_min_n_per_um - t).abs() <= 1e-10 * t,
                "{name}"
            );
            assert!(
                (s.rotational_min_n_m_per_urad - r).abs() <= 1e-10 * r,
                "{name}"
            );
            // Sampled force directions: no direction is softer.
            for d in sphere_points(500) {
                let k_dir = 1.0 / (ctt * d).norm() / PER_UM;
                assert!(k_dir >= s.translational_min_n_per_um * (1.0 - 1e-12));
            }
        }
    }

    /// The payload deflection solves `K δx = w_p`; the worst process
    /// deflection is at least every sampled pair of process force and
    /// moment on their spheres (refined by a pattern search), within 1e-6
    /// of the best one, and between `max(Fσ(A), Mσ(B))` and `Fσ(A) + Mσ(B)`.
    #[test]
    fn deflections_solve_the_equilibrium_and_bound_the_sampled_process_loads() {
        let mut rng = SplitMix64::new(29);
        let dirs = sphere_points(300);
        for (name, design) in cases() {
            let pose = near_home(&design, &mut rng);
            let lines = PoseLines::at(&design, &pose, UNIT).unwrap();
            let s = stiffness(&lines, &actuators(Some(20.0), None)).unwrap();
            let load = Load {
                mass_kg: 12.0,
                com: Vector3::new(3.0, 1.0, 25.0),
                force_n: 60.0,
                moment_n_m: 4.0,
                ..Load::default()
            };
            let wp = payload_wrench(&load, &pose.r, UNIT.metres(), load.mass_kg);
            let d = deflection(&s, &load, &wp);
            let dx = Vector6::new(
                d.payload_translation_um.x,
                d.payload_translation_um.y,
                d.payload_translation_um.z,
                d.payload_rotation_urad.x,
                d.payload_rotation_urad.y,
                d.payload_rotation_urad.z,
            ) / PER_UM;
            assert!(
                (s.cartesian_si * dx - wp).amax() <= 1e-9 * wp.amax(),
                "{name}"
            );
            let c = s.compliance_si;
            for (rows, worst) in [
                (0, d.process_translation_worst_um),
                (3, d.process_rotation_worst_urad),
            ] {
                let a = c.fixed_view::<3, 3>(rows, 0).into_owned();
                let b = c.fixed_view::<3, 3>(rows, 3).into_owned();
                let value = |fd: &Vector3<f64>, md: &Vector3<f64>| {
                    (a * fd * load.force_n + b * md * load.moment_n_m).norm() * PER_UM
                };
                let mut best = (0.0, 0, 0);
                for (i, fd) in dirs.iter().enumerate() {
                    for (j, md) in dirs.iter().enumerate() {
                        let v = value(fd, md);
                        assert!(v <= worst * (1.0 + 1e-9), "{name}: {v} > {worst}");
                        if v > best.0 {
                            best = (v, i, j);
                        }
                    }
                }
                let [t0, p0] = angles(&dirs[best.1]);
                let [t1, p1] = angles(&dirs[best.2]);
                let refined = refine_max(
                    |x: &[f64; 4]| value(&direction(&x[0..2]), &direction(&x[2..4])),
                    [t0, p0, t1, p1],
                );
                assert!(refined <= worst * (1.0 + 1e-9), "{name}");
                assert!(
                    refined >= worst * (1.0 - 1e-6),
                    "{name}: {refined} vs {worst}"
                );
                let fa = load.force_n * a.singular_values().max() * PER_UM;
                let mb = load.moment_n_m * b.singular_values().max() * PER_UM;
                assert!(fa.max(mb) <= worst * (1.0 + 1e-9) && worst <= (fa + mb) * (1.0 + 1e-9));
            }
        }
    }

    /// The thresholds of a search over poses skip a figure only where the
    /// exact value (here by nalgebra's SVD and the unthresholded path) is
    /// no worse than the threshold, and leave every other value exact.
    #[test]
    fn thresholds_skip_only_figures_that_cannot_be_worse() {
        let mut rng = SplitMix64::new(41);
        let load = Load {
            mass_kg: 12.0,
            com: Vector3::new(3.0, 1.0, 25.0),
            force_n: 60.0,
            moment_n_m: 4.0,
            ..Load::default()
        };
        let (mut skipped, mut kept) = (0, 0);
        for (name, design) in cases() {
            for _ in 0..40 {
                let pose = near_home(&design, &mut rng);
                let lines = PoseLines::at(&design, &pose, UNIT).unwrap();
                let act = actuators(Some(rng.range(5.0, 50.0)), Some(2e6));
                let exact = stiffness(&lines, &act).unwrap();
                let wp = payload_wrench(&load, &pose.r, UNIT.metres(), load.mass_kg);
                let exact_d = deflection(&exact, &load, &wp);
                let ctt = exact.compliance_si.fixed_view::<3, 3>(0, 0).into_owned();
                let svd_t = 1.0 / ctt.singular_values().max() / PER_UM;
                // Thresholds scattered around the exact values.
                let f = |v: f64, rng: &mut SplitMix64| v * rng.range(0.5, 1.5);
                let beyond = Beyond {
                    stiffness_min_n_per_um: f(exact.translational_min_n_per_um, &mut rng),
                    stiffness_rot_min_n_m_per_urad: f(exact.rotational_min_n_m_per_urad, &mut rng),
                    deflection_process_um: f(exact_d.process_translation_worst_um, &mut rng),
                    deflection_process_rot_urad: f(exact_d.process_rotation_worst_urad, &mut rng),
                    cartesian: false,
                };
                let s = stiffness_beyond(&lines, &act, &beyond).unwrap();
                let d = deflection_beyond(&s, &load, &wp, &beyond);
                assert_eq!(s.compliance_si, exact.compliance_si, "{name}");
                assert!(s.cartesian_si.iter().all(|v| v.is_nan()));
                assert_eq!(d.payload_translation_um, exact_d.payload_translation_um);
                let lower_is_worse = [
                    (
                        s.translational_min_n_per_um,
                        svd_t,
                        beyond.stiffness_min_n_per_um,
                    ),
                    (
                        s.rotational_min_n_m_per_urad,
                        exact.rotational_min_n_m_per_urad,
                        beyond.stiffness_rot_min_n_m_per_urad,
                    ),
                ];
                let higher_is_worse = [
                    (
                        d.process_translation_worst_um,
                        exact_d.process_translation_worst_um,
                        beyond.deflection_process_um,
                    ),
                    (
                        d.process_rotation_worst_urad,
                        exact_d.process_rotation_worst_urad,
                        beyond.deflection_process_rot_urad,
                    ),
                ];
                for (got, want, bar) in lower_is_worse {
                    if got.is_nan() {
                        assert!(want >= bar * (1.0 - 1e-12), "{name}: {want} < {bar}");
                        skipped += 1;
                    } else {
                        assert!((got - want).abs() <= 1e-10 * want, "{name}");
                        kept += 1;
                    }
                }
                for (got, want, bar) in higher_is_worse {
                    if got.is_nan() {
                        assert!(want <= bar * (1.0 + 1e-12), "{name}: {want} > {bar}");
                        skipped += 1;
                    } else {
                        assert_eq!(got, want, "{name}");
                        kept += 1;
                    }
                }
            }
        }
        // Both outcomes occur, so the test exercises both branches.
        assert!(skipped > 50 && kept > 50, "{skipped} skipped, {kept} kept");
    }
}
