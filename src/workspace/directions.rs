//! The cone of tool directions (paper §6, Fig. 9): rings at ϑ_k = k·Δϑ up
//! to ϑmax, each with a dozen (configurable) azimuths, plus the vertical.

use nalgebra::{Matrix3, Vector3};

use crate::pose::{rot_z, tool_rotation_axis_angle, tool_rotation_rpy};

/// How a tool direction becomes a platform rotation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Tilt {
    /// Roll and pitch only, yaw 0 (the default): the paper orients the
    /// platform by roll–pitch–yaw angles (§2.A) and sets the free "rotation
    /// angle" about the tool axis to zero (§6: "no rotation angle was used
    /// whenever such orientation was feasible").
    #[default]
    Rpy,
    /// The smallest rotation about a horizontal axis.
    AxisAngle,
}

/// One tool direction and the rotations tried for it (spin 0 first, then
/// the spin-search list).
#[derive(Debug, Clone)]
pub struct Direction {
    /// Cone angle ϑ, degrees.
    pub theta_deg: f64,
    /// Azimuth, degrees.
    pub azimuth_deg: f64,
    /// Unit tool direction.
    pub dir: Vector3<f64>,
    /// Rotations to try, in order.
    pub rotations: Vec<Matrix3<f64>>,
}

/// The rings of tool directions. Ring 0 is the vertical alone.
#[derive(Debug, Clone)]
pub struct Cone {
    /// Ring angles ϑ_k in degrees; `rings[0] = 0`.
    pub rings_deg: Vec<f64>,
    /// Directions of each ring.
    pub rings: Vec<Vec<Direction>>,
}

/// The most ϑ levels (the vertical and the rings) a cone may have: a node
/// stores its level in 8 bits, with room for "none" and one past the top.
pub(crate) const MAX_LEVELS: usize = 127;

/// The number of ϑ levels [`Cone::new`] builds for `theta_max_deg` and
/// `theta_step_deg` (the vertical, the rings at multiples of the step up
/// to ϑmax, and ϑmax itself when it is not one), without building them.
pub(crate) fn level_count(theta_max_deg: f64, theta_step_deg: f64) -> f64 {
    if theta_max_deg.is_nan() || theta_max_deg <= 0.0 {
        return 1.0;
    }
    let n = (theta_max_deg / theta_step_deg + 1e-9).floor();
    let last = n * theta_step_deg;
    let extra = if (last - theta_max_deg).abs() > 1e-9 {
        1.0
    } else {
        0.0
    };
    1.0 + n + extra
}

impl Cone {
    /// Builds the cone: rings at `k·step` for k = 1.. while ≤ ϑmax (and a
    /// last ring at ϑmax if it is not a multiple of the step), `azimuths`
    /// directions per ring starting at azimuth 0.
    pub(crate) fn new(
        theta_max_deg: f64,
        theta_step_deg: f64,
        azimuths: usize,
        tilt: Tilt,
        spins_deg: &[f64],
    ) -> Self {
        let mut rings_deg = vec![0.0];
        if theta_max_deg > 0.0 {
            let n = (theta_max_deg / theta_step_deg + 1e-9).floor() as usize;
            for k in 1..=n {
                rings_deg.push(k as f64 * theta_step_deg);
            }
            if (rings_deg.last().copied().unwrap_or(0.0) - theta_max_deg).abs() > 1e-9 {
                rings_deg.push(theta_max_deg);
            }
        }
        debug_assert_eq!(
            rings_deg.len() as f64,
            level_count(theta_max_deg, theta_step_deg)
        );
        let make = |theta_deg: f64, azimuth_deg: f64| {
            let (th, az) = (theta_deg.to_radians(), azimuth_deg.to_radians());
            let dir = Vector3::new(th.sin() * az.cos(), th.sin() * az.sin(), th.cos());
            let base = match tilt {
                Tilt::Rpy => tool_rotation_rpy(&dir, 0.0),
                Tilt::AxisAngle => tool_rotation_axis_angle(&dir),
            };
            let mut rotations = vec![base];
            for &s in spins_deg {
                if s != 0.0 {
                    rotations.push(base * rot_z(s.to_radians()));
                }
            }
            Direction {
                theta_deg,
                azimuth_deg,
                dir,
                rotations,
            }
        };
        let rings = rings_deg
            .iter()
            .map(|&th| {
                if th == 0.0 {
                    vec![make(0.0, 0.0)]
                } else {
                    (0..azimuths)
                        .map(|j| make(th, 360.0 * j as f64 / azimuths as f64))
                        .collect()
                }
            })
            .collect();
        Self { rings_deg, rings }
    }

    /// Total number of directions.
    pub(crate) fn len(&self) -> usize {
        self.rings.iter().map(Vec::len).sum()
    }
}
