//! Actuator speeds for a tool motion, and the tool speeds the actuators
//! allow.
//!
//! Items: [`Speeds`], [`ToolTwist`].
//!
//! Actuator `i` moves at `q̇_i = J_act,i·(v, ω) = (u_i·v + (r_i × u_i)·ω) / c_i`
//! (see [`super::lines`]). Over every tool velocity of size `V` and angular
//! velocity of size `Ω`, in any directions, its largest speed is
//! `(V |u_i| + Ω |r_i × u_i|) / |c_i|` (Cauchy–Schwarz, attained with `v`
//! along `u_i` and `ω` along `r_i × u_i`). Inversely, a pure translation
//! in any direction at speed `V` keeps every actuator within `q̇_max` iff
//! `V ≤ q̇_max / max_i |J_act,i,v|`, and likewise for a pure rotation.
//! Model 1 has `|u_i| = 1`, `c_i = 1`: its strut speeds for a translation
//! never exceed the tool's. Model 2 at `c_i = 0` (strut perpendicular to
//! its guideway, a singularity of the inverse kinematics) needs an
//! infinite slider speed.

use super::lines::PoseLines;

/// mm/s per deg/s of a moment arm of one metre: 1000 mm · π/180.
pub(crate) const MM_S_PER_M_DEG_S: f64 = 1000.0 * std::f64::consts::PI / 180.0;

/// The size of a tool twist: a translation speed and an angular rate, each
/// of any direction.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ToolTwist {
    /// Speed of the tool point, mm/s.
    pub speed_mm_s: f64,
    /// Angular rate of the platform, deg/s.
    pub rate_deg_s: f64,
}

/// The speed figures at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Speeds {
    /// `|J_act,i,v|`: the largest speed of actuator `i`, mm/s, per mm/s of
    /// tool speed (any direction).
    pub actuator_per_tool_speed: [f64; 6],
    /// `|J_act,i,ω|`: the largest speed of actuator `i`, mm/s, per deg/s of
    /// angular rate (any axis).
    pub actuator_mm_s_per_deg_s: [f64; 6],
    /// The largest tool speed, mm/s, that keeps every actuator within
    /// `max_speed_mm_s` whatever the direction of the (pure) translation
    /// (`None` without `max_speed_mm_s`).
    pub tool_speed_max_mm_s: Option<f64>,
    /// The largest angular rate, deg/s, that keeps every actuator within
    /// `max_speed_mm_s` whatever the axis of the (pure) rotation.
    pub tool_rate_max_deg_s: Option<f64>,
}

impl Speeds {
    /// The largest speed of each actuator, mm/s, over every tool twist of
    /// the given sizes: `V |J_act,i,v| + Ω |J_act,i,ω|`.
    pub fn actuator_worst_mm_s(&self, twist: &ToolTwist) -> [f64; 6] {
        // 0 · ∞ is 0 here: no motion needs no speed.
        let term = |size: f64, gain: f64| if size == 0.0 { 0.0 } else { size * gain };
        std::array::from_fn(|i| {
            term(twist.speed_mm_s, self.actuator_per_tool_speed[i])
                + term(twist.rate_deg_s, self.actuator_mm_s_per_deg_s[i])
        })
    }

    /// The largest of [`Speeds::actuator_worst_mm_s`], mm/s.
    pub fn actuator_worst_max_mm_s(&self, twist: &ToolTwist) -> f64 {
        self.actuator_worst_mm_s(twist)
            .into_iter()
            .fold(0.0, f64::max)
    }
}

/// The speed figures of `lines` (they need no inverse: also at a singular
/// pose).
pub(crate) fn speeds(lines: &PoseLines, max_speed_mm_s: Option<f64>) -> Speeds {
    let j = lines.jacobian_si();
    let c = lines.drive_cosines();
    // |a| / |c|, with 0 / 0 = 0 (a line through the tool point does not
    // move under a rotation, whatever its guideway).
    let ratio = |a: f64, c: f64| if a == 0.0 { 0.0 } else { a / c.abs() };
    let mut v = [0.0; 6];
    let mut w = [0.0; 6];
    for i in 0..6 {
        let row = j.row(i);
        let lin = row.fixed_columns::<3>(0).norm();
        let ang = row.fixed_columns::<3>(3).norm();
        v[i] = ratio(lin, c[i]);
        w[i] = ratio(ang, c[i]) * MM_S_PER_M_DEG_S;
    }
    let largest = |g: &[f64; 6]| g.iter().copied().fold(0.0, f64::max);
    let (gv, gw) = (largest(&v), largest(&w));
    Speeds {
        actuator_per_tool_speed: v,
        actuator_mm_s_per_deg_s: w,
        tool_speed_max_mm_s: max_speed_mm_s.map(|s| s / gv),
        tool_rate_max_deg_s: max_speed_mm_s.map(|s| s / gw),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use crate::statics::test_support::{
        actuator_jacobian_fd, actuator_rates_fd, cases, near_home, UNIT,
    };
    use nalgebra::{Vector3, Vector6};

    fn random_unit(rng: &mut SplitMix64) -> Vector3<f64> {
        Vector3::new(rng.sym(1.0), rng.sym(1.0), rng.sym(1.0)).normalize()
    }

    /// Against finite differences of the inverse kinematics: the gains are
    /// the row sizes of the differenced Jacobian; the actuator rates along
    /// random twists of the given sizes never exceed the worst case, which
    /// the twist along the rows attains; moving at the largest tool speed
    /// (or rate) along the worst direction drives some actuator at exactly
    /// its limit, and no direction drives one faster.
    #[test]
    fn speeds_match_finite_differences_of_the_inverse_kinematics() {
        let mut rng = SplitMix64::new(47);
        let twist = ToolTwist {
            speed_mm_s: 20.0,
            rate_deg_s: 15.0,
        };
        let limit = 50.0;
        let (v_si, w_si) = (twist.speed_mm_s * 1e-3, twist.rate_deg_s.to_radians());
        for (name, design) in cases() {
            let pose = near_home(&design, &mut rng);
            let lines = PoseLines::at(&design, &pose, UNIT).unwrap();
            let s = speeds(&lines, Some(limit));
            let fd = actuator_jacobian_fd(&design, &pose);
            let worst = s.actuator_worst_mm_s(&twist);
            for i in 0..6 {
                let lin = fd.fixed_view::<1, 3>(i, 0).transpose();
                let ang = fd.fixed_view::<1, 3>(i, 3).transpose();
                let want_v = lin.norm();
                let want_w = ang.norm() * 1e3 * std::f64::consts::PI / 180.0;
                assert!(
                    (s.actuator_per_tool_speed[i] - want_v).abs() <= 1e-7 * want_v,
                    "{name}"
                );
                assert!(
                    (s.actuator_mm_s_per_deg_s[i] - want_w).abs() <= 1e-7 * want_w,
                    "{name}"
                );
                let xi = Vector6::new(lin.x, lin.y, lin.z, 0.0, 0.0, 0.0) * (v_si / want_v)
                    + Vector6::new(0.0, 0.0, 0.0, ang.x, ang.y, ang.z) * (w_si / ang.norm());
                let rate = actuator_rates_fd(&design, &pose, &xi)[i] * 1e3;
                assert!(
                    (rate - worst[i]).abs() <= 1e-6 * worst[i],
                    "{name}: {rate} vs {}",
                    worst[i]
                );
            }
            for _ in 0..200 {
                let (a, b) = (random_unit(&mut rng), random_unit(&mut rng));
                let xi = Vector6::new(
                    a.x * v_si,
                    a.y * v_si,
                    a.z * v_si,
                    b.x * w_si,
                    b.y * w_si,
                    b.z * w_si,
                );
                let rates = actuator_rates_fd(&design, &pose, &xi);
                for i in 0..6 {
                    assert!(rates[i].abs() * 1e3 <= worst[i] * (1.0 + 1e-6), "{name}");
                }
            }
            let max = s.actuator_worst_max_mm_s(&twist);
            assert_eq!(max, worst.iter().copied().fold(0.0, f64::max));
            // The tool speed limit along the worst row, then random directions.
            for (rotation, allowed) in [
                (false, s.tool_speed_max_mm_s.unwrap() * 1e-3),
                (true, s.tool_rate_max_deg_s.unwrap().to_radians()),
            ] {
                let off = if rotation { 3 } else { 0 };
                let row = |i: usize| fd.fixed_view::<1, 3>(i, off).transpose();
                let i = (0..6)
                    .max_by(|&a, &b| row(a).norm().total_cmp(&row(b).norm()))
                    .unwrap();
                let along = |d: Vector3<f64>| {
                    let mut xi = Vector6::zeros();
                    for k in 0..3 {
                        xi[k + off] = d[k] * allowed;
                    }
                    actuator_rates_fd(&design, &pose, &xi)
                };
                let at = along(row(i).normalize())[i] * 1e3;
                assert!((at - limit).abs() <= 1e-6 * limit, "{name}: {at}");
                for _ in 0..200 {
                    let rates = along(random_unit(&mut rng));
                    assert!(
                        rates.iter().all(|r| r.abs() * 1e3 <= limit * (1.0 + 1e-6)),
                        "{name}"
                    );
                }
            }
        }
    }
}
