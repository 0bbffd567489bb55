//! Trajectories of the mobile platform: the paper's movements A (eq. 11)
//! and B (eq. 12), and user trajectories given as timed poses.
//!
//! A trajectory maps a time `t` (seconds) to a pose [`PoseDeg`]: the tool
//! point `(x, y, z)` and roll, pitch, yaw in degrees (rotations about the
//! fixed x, y and z axes, `R = Rz(yaw)·Ry(pitch)·Rx(roll)`, paper §2.A).

use std::f64::consts::FRAC_PI_2;

use crate::pose::{Pose, PoseDeg};
use crate::statics::Motion;

use super::TrackError;

/// Names of the seven fields of a timed pose, in [`Trajectory::from_samples`]
/// and CSV order: `t, x, y, z, roll, pitch, yaw`.
pub const FIELDS: [&str; 7] = ["t", "x", "y", "z", "roll", "pitch", "yaw"];

/// Movement A of the paper (eq. 11), angles in degrees, `0 ≤ t ≤ 4`:
///
/// `x = 2 sin(tπ/2)`, `y = 2.2 cos(tπ/2)`, `z = 7 + 1.5 sin 2t`,
/// `α = 25 sin 1.8t`, `β = 20 sin(t/2) + 5 cos 4t`, `γ = 15 atan(2t − 4)`.
pub fn movement_a(t: f64) -> PoseDeg {
    PoseDeg {
        x: 2.0 * (t * FRAC_PI_2).sin(),
        y: 2.2 * (t * FRAC_PI_2).cos(),
        z: 7.0 + 1.5 * (2.0 * t).sin(),
        roll: 25.0 * (1.8 * t).sin(),
        pitch: 20.0 * (t / 2.0).sin() + 5.0 * (4.0 * t).cos(),
        yaw: 15.0 * (2.0 * t - 4.0).atan(),
    }
}

/// Movement B of the paper (eq. 12): movement A with the enlarged
/// amplitudes `z = 8 + 3 sin 2t`, `α = 55 sin 1.8t`,
/// `β = 30 sin(t/2) + 5 cos 4t` (angles in degrees, `0 ≤ t ≤ 4`).
pub fn movement_b(t: f64) -> PoseDeg {
    PoseDeg {
        x: 2.0 * (t * FRAC_PI_2).sin(),
        y: 2.2 * (t * FRAC_PI_2).cos(),
        z: 8.0 + 3.0 * (2.0 * t).sin(),
        roll: 55.0 * (1.8 * t).sin(),
        pitch: 30.0 * (t / 2.0).sin() + 5.0 * (4.0 * t).cos(),
        yaw: 15.0 * (2.0 * t - 4.0).atan(),
    }
}

/// The amplitudes in which the rates of movements A and B differ:
/// `z = z₀ + z1 sin 2t`,
/// `α = roll sin 1.8t`, `β = pitch sin(t/2) + 5 cos 4t`.
struct Amplitudes {
    z1: f64,
    roll: f64,
    pitch: f64,
}

const A_AMPLITUDES: Amplitudes = Amplitudes {
    z1: 1.5,
    roll: 25.0,
    pitch: 20.0,
};

const B_AMPLITUDES: Amplitudes = Amplitudes {
    z1: 3.0,
    roll: 55.0,
    pitch: 30.0,
};

/// The first and second time derivatives of `[x, y, z, roll, pitch, yaw]`
/// of movements A and B at `t`, differentiated by hand (length units and
/// degrees per s and per s²).
fn movement_rates(k: &Amplitudes, t: f64) -> ([f64; 6], [f64; 6]) {
    use std::f64::consts::PI;
    let (s, c) = (t * FRAC_PI_2).sin_cos();
    let (s2, c2) = (2.0 * t).sin_cos();
    let (s18, c18) = (1.8 * t).sin_cos();
    let (sh, ch) = (t / 2.0).sin_cos();
    let (s4, c4) = (4.0 * t).sin_cos();
    let u = 2.0 * t - 4.0;
    let q = 1.0 + u * u;
    let rate = [
        PI * c,
        -1.1 * PI * s,
        2.0 * k.z1 * c2,
        1.8 * k.roll * c18,
        k.pitch / 2.0 * ch - 20.0 * s4,
        30.0 / q,
    ];
    let accel = [
        -PI * PI / 2.0 * s,
        -0.55 * PI * PI * c,
        -4.0 * k.z1 * s2,
        -3.24 * k.roll * s18,
        -k.pitch / 4.0 * sh - 80.0 * c4,
        -120.0 * u / (q * q),
    ];
    (rate, accel)
}

/// What a trajectory follows: one of the paper's movements, or timed poses.
#[derive(Debug, Clone, PartialEq)]
enum Movement {
    A,
    B,
    Samples(Vec<(f64, PoseDeg)>),
}

/// A trajectory of the platform: movement A (eq. 11), movement B (eq. 12)
/// or timed poses with linear interpolation.
///
/// Times are in seconds; [`Trajectory::start_time`] and
/// [`Trajectory::end_time`] bound it, and [`Trajectory::pose_at`] clamps
/// to that interval.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    movement: Movement,
}

impl Trajectory {
    /// Movement A (eq. 11), `0 ≤ t ≤ 4`.
    pub fn a() -> Self {
        Self {
            movement: Movement::A,
        }
    }

    /// Movement B (eq. 12), `0 ≤ t ≤ 4`.
    pub fn b() -> Self {
        Self {
            movement: Movement::B,
        }
    }

    /// A trajectory through timed poses `(t, pose)`, linearly interpolated
    /// field by field between consecutive samples.
    ///
    /// Angles are interpolated as plain numbers (degrees), so a user
    /// trajectory must give them unwrapped: yaw 179° followed by 181° turns
    /// by 2°, followed by −179° it turns back by 358°.
    ///
    /// Errors ([`TrackError::InvalidSample`], naming the 0-based sample
    /// index and the field): fewer than two samples, a non-finite value, or
    /// times that are not strictly increasing.
    pub fn from_samples(samples: Vec<(f64, PoseDeg)>) -> Result<Self, TrackError> {
        if samples.len() < 2 {
            return Err(TrackError::TooFewSamples(samples.len()));
        }
        for (index, (t, p)) in samples.iter().enumerate() {
            let values = [*t, p.x, p.y, p.z, p.roll, p.pitch, p.yaw];
            if let Some(k) = values.iter().position(|v| !v.is_finite()) {
                return Err(TrackError::InvalidSample {
                    index,
                    field: FIELDS[k],
                    reason: format!("{} is not a finite number", values[k]),
                });
            }
            if index > 0 {
                let before = samples[index - 1].0;
                if *t <= before {
                    return Err(TrackError::InvalidSample {
                        index,
                        field: "t",
                        reason: format!(
                            "time {t} is not after the previous sample's time {before}"
                        ),
                    });
                }
            }
        }
        Ok(Self {
            movement: Movement::Samples(samples),
        })
    }

    /// A short name: `"A"`, `"B"` or `"samples"`.
    pub fn name(&self) -> &'static str {
        match self.movement {
            Movement::A => "A",
            Movement::B => "B",
            Movement::Samples(_) => "samples",
        }
    }

    /// The timed poses of a sampled trajectory (`None` for A and B).
    pub fn samples(&self) -> Option<&[(f64, PoseDeg)]> {
        match &self.movement {
            Movement::Samples(s) => Some(s),
            _ => None,
        }
    }

    /// The first time of the trajectory (0 for A and B).
    pub fn start_time(&self) -> f64 {
        match &self.movement {
            Movement::A | Movement::B => 0.0,
            Movement::Samples(s) => s[0].0,
        }
    }

    /// The last time of the trajectory (4 s for A and B).
    pub fn end_time(&self) -> f64 {
        match &self.movement {
            Movement::A | Movement::B => 4.0,
            Movement::Samples(s) => s[s.len() - 1].0,
        }
    }

    /// `end_time − start_time`, seconds.
    pub fn duration(&self) -> f64 {
        self.end_time() - self.start_time()
    }

    /// The pose at time `t` (clamped to `[start_time, end_time]`).
    /// Does not allocate.
    pub fn pose_at(&self, t: f64) -> PoseDeg {
        let t = t.clamp(self.start_time(), self.end_time());
        match &self.movement {
            Movement::A => movement_a(t),
            Movement::B => movement_b(t),
            Movement::Samples(s) => interpolate(s, t),
        }
    }

    /// The first and second time derivatives of the pose's six numbers
    /// `[x, y, z, roll, pitch, yaw]` at trajectory time `t` (length units
    /// and degrees, per s and per s²), for the movements with closed forms
    /// (A and B, differentiated by hand); `None` for timed poses, whose
    /// linear interpolation has no useful second derivative.
    pub fn rates_at(&self, t: f64) -> Option<([f64; 6], [f64; 6])> {
        let t = t.clamp(self.start_time(), self.end_time());
        match &self.movement {
            Movement::A => Some(movement_rates(&A_AMPLITUDES, t)),
            Movement::B => Some(movement_rates(&B_AMPLITUDES, t)),
            Movement::Samples(_) => None,
        }
    }

    /// The pose and the motion ([`Motion`]: SI, base frame, at the tool
    /// point) a tracking run at speed factor `speed` sees at simulation
    /// time `tau` (the trajectory at `start_time + speed·tau`, so rates
    /// scale with `speed` and accelerations with `speed²`); `metres` per
    /// length unit.
    ///
    /// Movements A and B: from their closed-form derivatives
    /// ([`Trajectory::rates_at`], [`Motion::from_rpy_rates`]). Timed poses:
    /// central differences ([`Motion::from_central_differences`]) of the
    /// poses `period_s` apart in simulation time (the run's sampling
    /// period), centred on `tau`, or, within one period of either end, on
    /// the nearest time a period from it, the velocities carried to `tau`
    /// to first order (`v + a·δt`, `ω + α·δt`); a run shorter than two
    /// periods is taken at rest.
    pub fn motion_at(&self, speed: f64, tau: f64, period_s: f64, metres: f64) -> (Pose, Motion) {
        let t0 = self.start_time();
        let pose = self.pose_at(t0 + speed * tau).to_pose();
        if let Some((rate, accel)) = self.rates_at(t0 + speed * tau) {
            let p = self.pose_at(t0 + speed * tau);
            let rate = rate.map(|r| r * speed);
            let accel = accel.map(|a| a * speed * speed);
            return (
                pose,
                Motion::from_rpy_rates([p.roll, p.pitch, p.yaw], rate, accel, metres),
            );
        }
        let h = period_s;
        let end = self.duration() / speed;
        if !(end >= 2.0 * h && h > 0.0) {
            return (pose, Motion::REST);
        }
        let centre = tau.clamp(h, end - h);
        let at = |tau: f64| self.pose_at(t0 + speed * tau).to_pose();
        let mut m = Motion::from_central_differences(
            &at(centre - h),
            &at(centre),
            &at(centre + h),
            h,
            metres,
        );
        let dt = tau - centre;
        m.velocity_m_s += m.acceleration_m_s2 * dt;
        m.angular_velocity_rad_s += m.angular_acceleration_rad_s2 * dt;
        (pose, m)
    }

    /// The poses a tracking run at speed factor `speed` and sampling period
    /// `period_s` sees, as `(simulation time, pose)`: sample `n` is at
    /// simulation time `n·period_s` and shows the trajectory at
    /// `start_time + speed · n · period_s`, for `n = 0 ..= ⌊duration /
    /// (speed · period_s)⌋` (a small rounding slack admits the end point).
    ///
    /// With `speed = k` the whole motion takes `duration / k` seconds (the
    /// paper's acceleration test, §4). Invalid `speed` or `period_s`
    /// (non-finite or not positive) yield only the start pose.
    pub fn timed_poses(
        &self,
        speed: f64,
        period_s: f64,
    ) -> impl Iterator<Item = (f64, PoseDeg)> + '_ {
        let n = sample_count(self.duration(), speed, period_s).unwrap_or(0);
        let t0 = self.start_time();
        (0..=n).map(move |k| {
            let t = k as f64 * period_s;
            (t, self.pose_at(t0 + speed * t))
        })
    }
}

/// Number of sampling periods in a run: `⌊duration / (speed · period)⌋`
/// with a relative slack of 1e-9 so that, e.g., 4 s at 2 ms gives exactly
/// 2000. `None` for a non-positive or non-finite speed or period, or more
/// than 10⁹ periods.
pub(crate) fn sample_count(duration: f64, speed: f64, period_s: f64) -> Option<usize> {
    if !(speed.is_finite() && speed > 0.0 && period_s.is_finite() && period_s > 0.0) {
        return None;
    }
    let periods = duration / (speed * period_s);
    if !(0.0..=1e9).contains(&periods) {
        return None;
    }
    Some((periods * (1.0 + 1e-9)).floor() as usize)
}

/// Linear interpolation in validated samples (at least two, increasing times).
fn interpolate(s: &[(f64, PoseDeg)], t: f64) -> PoseDeg {
    // First sample with time > t, kept within 1..len-1 so [i-1, i] brackets t.
    let i = s.partition_point(|(ti, _)| *ti <= t).clamp(1, s.len() - 1);
    let (t0, p0) = (s[i - 1].0, s[i - 1].1.to_array());
    let (t1, p1) = (s[i].0, s[i].1.to_array());
    let w = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
    PoseDeg::from_array(std::array::from_fn(|k| p0[k] + w * (p1[k] - p0[k])))
}

/// Parses a trajectory from CSV text with the header
/// `t,x,y,z,roll,pitch,yaw` (time in seconds, angles in degrees, see
/// [`Trajectory::from_samples`]).
///
/// The seven column names may come in any order (case-insensitive, spaces
/// around fields ignored); each must appear exactly once. Empty lines and
/// lines starting with `#` are skipped. Errors
/// ([`TrackError::Csv`]) name the 1-based line and column and the column's
/// name: a bad header, a missing or extra field, a value that is not a
/// finite number, times that do not increase, fewer than two rows.
pub fn parse_trajectory_csv(text: &str) -> Result<Trajectory, TrackError> {
    let csv = csv_error;
    let mut rows = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((header_line, header)) = rows.next() else {
        return Err(csv(
            1,
            1,
            "empty input: expected the header t,x,y,z,roll,pitch,yaw".to_string(),
        ));
    };
    let order = header_order(header_line, header)?;
    let mut samples = Vec::new();
    let mut lines = Vec::new();
    for (line, row) in rows {
        let v = csv_row(line, row, &order)?;
        samples.push((
            v[0],
            PoseDeg::from_array([v[1], v[2], v[3], v[4], v[5], v[6]]),
        ));
        lines.push(line);
    }
    let last_line = lines.last().copied().unwrap_or(header_line);
    Trajectory::from_samples(samples).map_err(|e| match e {
        TrackError::TooFewSamples(n) => csv(
            last_line,
            1,
            format!("a trajectory needs at least 2 rows of samples, found {n}"),
        ),
        TrackError::InvalidSample {
            index,
            field,
            reason,
        } => {
            let k = FIELDS.iter().position(|f| *f == field).unwrap_or(0);
            let column = order.iter().position(|&o| o == k).unwrap_or(0) + 1;
            csv(lines[index], column, format!("{field}: {reason}"))
        }
        other => other,
    })
}

/// An error of a trajectory CSV at `line` and `column` (1-based).
fn csv_error(line: usize, column: usize, message: String) -> TrackError {
    TrackError::Csv {
        line,
        column,
        message,
    }
}

/// The header's column order: `order[c]` is the index in `FIELDS` of
/// column `c`; every field once.
fn header_order(header_line: usize, header: &str) -> Result<[usize; 7], TrackError> {
    let csv = csv_error;
    // order[c] = index in FIELDS of column c.
    let mut order = [usize::MAX; 7];
    let mut seen = [false; 7];
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    for (c, name) in names.iter().enumerate() {
        let Some(k) = FIELDS.iter().position(|f| f.eq_ignore_ascii_case(name)) else {
            return Err(csv(
                header_line,
                c + 1,
                format!(
                    "unknown column {} in the header (expected t,x,y,z,roll,pitch,yaw)",
                    crate::error::quoted(name)
                ),
            ));
        };
        if seen[k] {
            return Err(csv(
                header_line,
                c + 1,
                format!("column {:?} appears twice in the header", FIELDS[k]),
            ));
        }
        if c < 7 {
            order[c] = k;
        }
        seen[k] = true;
    }
    if let Some(k) = seen.iter().position(|s| !s) {
        return Err(csv(
            header_line,
            names.len() + 1,
            format!(
                "the header lacks column {:?} (expected t,x,y,z,roll,pitch,yaw)",
                FIELDS[k]
            ),
        ));
    }
    Ok(order)
}

/// One sample row's seven values, in `FIELDS` order.
fn csv_row(line: usize, row: &str, order: &[usize; 7]) -> Result<[f64; 7], TrackError> {
    let csv = csv_error;
    let mut v = [0.0f64; 7];
    let mut count = 0;
    for (c, field) in row.split(',').enumerate() {
        if c >= 7 {
            return Err(csv(
                line,
                c + 1,
                format!(
                    "extra field {}: the header has 7 columns",
                    crate::error::quoted(field.trim())
                ),
            ));
        }
        let name = FIELDS[order[c]];
        let value: f64 = field.trim().parse().map_err(|_| {
            csv(
                line,
                c + 1,
                format!(
                    "{name}: {} is not a number",
                    crate::error::quoted(field.trim())
                ),
            )
        })?;
        if !value.is_finite() {
            return Err(csv(
                line,
                c + 1,
                format!("{name}: {value} is not a finite number"),
            ));
        }
        v[order[c]] = value;
        count += 1;
    }
    if count < 7 {
        return Err(csv(
            line,
            count + 1,
            format!(
                "missing field {:?}: expected 7 fields, found {count}",
                FIELDS[order[count]]
            ),
        ));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// The hand-differentiated rates of A and B against central
    /// differences of the movements themselves.
    #[test]
    fn movement_rates_are_the_derivatives_of_the_movements() {
        for traj in [Trajectory::a(), Trajectory::b()] {
            for t in [0.1, 0.77, 1.9, 2.0, 3.3, 3.9] {
                let (rate, accel) = traj.rates_at(t).expect("closed form");
                let h = 1e-4;
                let p = |t: f64| traj.pose_at(t).to_array();
                let (a, b, c) = (p(t - h), p(t), p(t + h));
                for k in 0..6 {
                    let v = (c[k] - a[k]) / (2.0 * h);
                    let acc = (c[k] - 2.0 * b[k] + a[k]) / (h * h);
                    assert!(
                        (rate[k] - v).abs() <= 1e-6 * (1.0 + v.abs()),
                        "{} {t} {k}",
                        traj.name()
                    );
                    assert!(
                        (accel[k] - acc).abs() <= 1e-4 * (1.0 + acc.abs()),
                        "{} {t} {k}",
                        traj.name()
                    );
                }
            }
        }
        let s =
            Trajectory::from_samples(vec![(0.0, PoseDeg::default()), (1.0, PoseDeg::default())]);
        assert_eq!(s.expect("valid").rates_at(0.5), None);
    }

    /// Movement B given as timed poses at the run's period: the central
    /// differences of [`Trajectory::motion_at`] agree with the closed-form
    /// motion of movement B, inside and at both ends (second order), at
    /// speed 2 too.
    #[test]
    fn sampled_motion_agrees_with_the_closed_form() {
        let period = 0.002;
        let samples: Vec<(f64, PoseDeg)> = (0..=2000)
            .map(|k| {
                let t = k as f64 * period;
                (t, movement_b(t))
            })
            .collect();
        let sampled = Trajectory::from_samples(samples).expect("valid");
        for speed in [1.0, 2.0] {
            let h = period / speed;
            for tau in [0.0, 0.5 * h, 0.4, 1.0, 4.0 / speed - 0.5 * h, 4.0 / speed] {
                let (pa, a) = Trajectory::b().motion_at(speed, tau, h, 1e-3);
                let (ps, s) = sampled.motion_at(speed, tau, h, 1e-3);
                let on_row = (tau / h).fract() == 0.0;
                if on_row {
                    assert!((pa.t - ps.t).norm() < 1e-9 && (pa.r - ps.r).amax() < 1e-9);
                }
                let near = |x: Vector3<f64>, y: Vector3<f64>, tol: f64| {
                    (x - y).norm() <= tol * (1.0 + y.norm())
                };
                // Interpolation between the rows makes the off-row times
                // first-order only; the rows themselves are second order.
                let tol = if on_row { 1e-4 } else { 2e-2 };
                assert!(near(s.velocity_m_s, a.velocity_m_s, tol), "{speed} {tau}");
                assert!(
                    near(s.angular_velocity_rad_s, a.angular_velocity_rad_s, tol),
                    "{speed} {tau}"
                );
                assert!(
                    near(s.acceleration_m_s2, a.acceleration_m_s2, 5e-2),
                    "{speed} {tau}"
                );
                assert!(
                    near(
                        s.angular_acceleration_rad_s2,
                        a.angular_acceleration_rad_s2,
                        5e-2
                    ),
                    "{speed} {tau}: {} vs {}",
                    s.angular_acceleration_rad_s2,
                    a.angular_acceleration_rad_s2
                );
            }
        }
    }
}
