//! Forward-kinematics replay of a measured length log (paper §4 run on
//! recorded data instead of a simulated trajectory).
//!
//! Row by row, the six measured strut lengths (model 1) or slider
//! parameters (model 2, struts of length `l`) are solved from the previous
//! solution with the chosen eq. 15 predictor ([`Predictor`]); the first row
//! starts from a given pose (the home pose unless the user knows better).
//! Optionally, at every `modes_every`-th row, every real assembly mode is
//! computed ([`crate::fk_all`]) and the **margin** from the solved pose to
//! the nearest other mode ([`crate::fk_all::mode_margin`], the definition
//! of the tracking studies): where it dips, the solver may jump to another
//! assembly mode (the equivalent trajectory of the paper's Fig. 5).
//!
//! The chain of solves is sequential (each row starts from the last); the
//! assembly modes are independent per row and run in parallel afterwards.

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::fk::{FkSettings, Formulation, Method};
use crate::fk_all::{solve_all, HomotopyOptions, PreparedDesign};
use crate::geometry::joint_values::{check_joint_values, joint_inputs};
use crate::geometry::Design;
use crate::pose::Pose;
use crate::track::{Predictor, TrackConfig, Tracker, Trajectory};

/// Settings of a replay.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplaySettings {
    /// FK formulation (default F3 for a planar platform, else F1).
    pub formulation: Formulation,
    /// FK algorithm (default Newton–Raphson).
    pub method: Method,
    /// Initial guess of each row after the first (eq. 15; default the
    /// previous solution).
    pub predictor: Predictor,
    /// Solver tolerances.
    pub fk: FkSettings,
    /// Every real assembly mode at every `modes_every`-th row (0: never).
    pub modes_every: usize,
    /// Rows whose margin is below this are flagged (length units; default
    /// 1 % of the platform radius, see `ReplaySettings::threshold`).
    pub margin_threshold: Option<f64>,
}

impl ReplaySettings {
    /// The defaults for `design`: F3 when its platform is planar (else F1),
    /// Newton–Raphson, no predictor, no assembly modes.
    pub fn for_design(design: &Design) -> Self {
        Self {
            formulation: crate::fk::default_formulation(design.platform_joints()),
            method: Method::Nr,
            predictor: Predictor::None,
            fk: FkSettings::for_method(Method::Nr),
            modes_every: 0,
            margin_threshold: None,
        }
    }

    /// The margin threshold: the setting, or 1 % of the platform radius.
    pub(crate) fn threshold(&self, design: &Design) -> f64 {
        self.margin_threshold
            .unwrap_or_else(|| 0.01 * crate::fk::platform_radius(design.platform_joints()))
    }
}

/// The result of one row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplayRow {
    /// The solved pose `[x, y, z, roll, pitch, yaw]`, angles in degrees,
    /// unwrapped along the log (continuous, not folded into ±180°).
    pub pose_deg: [f64; 6],
    /// Solver iterations.
    pub iterations: usize,
    /// The solver converged.
    pub converged: bool,
    /// `max_i | |t + R p_i − b_i| − q_i |` at the solved pose (length units).
    pub max_length_error: f64,
    /// Number of real assembly modes (rows with assembly modes only).
    pub real_modes: Option<u32>,
    /// Distance to the nearest other real mode (rows with assembly modes
    /// only; `None` there too when no other mode is real).
    pub mode_margin: Option<f64>,
}

/// Totals of a replay.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct ReplaySummary {
    /// Rows solved (bad rows kept in the log are not).
    pub rows: usize,
    /// Rows whose solve converged.
    pub converged: usize,
    /// Rows (0-based) whose solve did not converge.
    pub not_converged: Vec<usize>,
    /// Rows with assembly modes computed.
    pub modes_rows: usize,
    /// The margin threshold used (length units).
    pub margin_threshold: f64,
    /// Rows (0-based) whose margin is below the threshold.
    pub low_margin: Vec<usize>,
    /// The smallest margin and its row.
    pub min_margin: Option<(usize, f64)>,
    /// Rows where the assembly-mode solver flagged missing solutions or a
    /// self-motion (their counts are less certain).
    pub modes_flagged: usize,
}

/// Checks a row of the log: model 1 lengths finite and in (0, 1e9], model 2
/// slider parameters in [0, 1] (on the guideway)
/// ([`crate::geometry::joint_values::check_joint_values`]). `Err` names the
/// column and the allowed range.
pub fn check_row(design: &Design, row: &[f64; 6]) -> std::result::Result<(), String> {
    check_joint_values(design, row).map_err(|b| {
        Error::invalid(b.column(design), crate::numbers::number(b.value), b.allowed).to_string()
    })
}

/// Replays a log: a [`Replay`] over all of `rows` at once.
pub fn replay(
    design: &Design,
    rows: &[[f64; 6]],
    start: &Pose,
    s: &ReplaySettings,
    progress: impl Fn(usize, usize) + Sync,
) -> Result<(Vec<ReplayRow>, ReplaySummary)> {
    let mut r = Replay::new(design, start, s)?;
    let rows: Vec<Option<[f64; 6]>> = rows.iter().copied().map(Some).collect();
    let mut out = Vec::with_capacity(rows.len());
    r.push(&rows, &mut out, &progress)?;
    Ok((out.into_iter().flatten().collect(), r.finish()))
}

/// A replay fed in chunks (a log read a row group at a time): the solver
/// state, the predictor history and the totals carry over.
pub struct Replay {
    design: Design,
    settings: ReplaySettings,
    tracker: Tracker,
    modes: Option<PreparedDesign>,
    radius: f64,
    summary: ReplaySummary,
    /// Rows pushed so far, bad ones included.
    seen: usize,
}

impl Replay {
    /// Starts a replay at the pose `start`. Errors: invalid settings, a
    /// formulation the design rejects.
    pub fn new(design: &Design, start: &Pose, s: &ReplaySettings) -> Result<Self> {
        s.fk.validate()?;
        if let Some(t) = s.margin_threshold {
            if !(t.is_finite() && t >= 0.0) {
                return Err(Error::invalid(
                    "margin_threshold",
                    crate::numbers::number(t),
                    "a length ≥ 0",
                ));
            }
        }
        let mut cfg = TrackConfig::new(Trajectory::a()).with_solver(s.formulation, s.method);
        cfg.settings = s.fk;
        cfg.predictor = s.predictor;
        let (base, _) = joint_inputs(design, &[0.5; 6]);
        let tracker = Tracker::new(&base, design.platform_joints(), &cfg, start)?;
        let modes = match (design, s.modes_every) {
            (Design::Stewart(d), n) if n > 0 => Some(
                PreparedDesign::new(&d.base, &d.platform)
                    .map_err(|e| Error::Unsupported(format!("assembly modes: {e}")))?,
            ),
            _ => None,
        };
        Ok(Self {
            design: design.clone(),
            settings: s.clone(),
            tracker,
            modes,
            radius: crate::fk::platform_radius(design.platform_joints()),
            summary: ReplaySummary {
                margin_threshold: s.threshold(design),
                ..ReplaySummary::default()
            },
            seen: 0,
        })
    }

    /// A replay of the same design with the same settings from `start`,
    /// as [`Replay::new`] makes it, without preparing the formulation or
    /// the assembly modes again: a caller that replays many short logs
    /// (one FK solve a call from Python) keeps one and starts each log
    /// from it. Errors: a start pose that is not finite.
    pub fn restarted(&self, start: &Pose) -> Result<Self> {
        Ok(Self {
            design: self.design.clone(),
            settings: self.settings.clone(),
            tracker: self.tracker.restarted(start)?,
            modes: self.modes.clone(),
            radius: self.radius,
            summary: ReplaySummary {
                margin_threshold: self.settings.threshold(&self.design),
                ..ReplaySummary::default()
            },
            seen: 0,
        })
    }

    /// Solves the next rows (checked with [`check_row`] by the caller),
    /// appending one result per row to `out`; a `None` row (a bad row kept
    /// in the log) is skipped: `None` out, the next row starts from the
    /// last solution. Row numbers in the summary count every row.
    /// `progress(done, total)` reports the rows of this chunk.
    pub fn push(
        &mut self,
        rows: &[Option<[f64; 6]>],
        out: &mut Vec<Option<ReplayRow>>,
        progress: &(impl Fn(usize, usize) + Sync),
    ) -> Result<()> {
        let first = self.seen;
        let start = out.len();
        let guideway = matches!(self.design, Design::Guideway(_));
        for (k, row) in rows.iter().enumerate() {
            let Some(row) = row else {
                out.push(None);
                continue;
            };
            let (base, lengths) = joint_inputs(&self.design, row);
            if guideway {
                self.tracker.set_base(&base)?;
            }
            let r = self.tracker.step(&lengths)?;
            let p = self.tracker.pose_vector_deg();
            // A solve that left the finite numbers keeps the last finite
            // pose (written), so its length error is unknown: NaN (null).
            let finite = r.pose.is_finite();
            out.push(Some(ReplayRow {
                pose_deg: p.to_array(),
                iterations: r.iterations,
                converged: crate::fk::converged_by_lengths(&r, &lengths),
                max_length_error: if finite { r.max_length_error } else { f64::NAN },
                real_modes: None,
                mode_margin: None,
            }));
            if k % 4096 == 4095 && self.settings.modes_every == 0 {
                progress(k + 1, rows.len());
            }
        }
        let every = self.settings.modes_every;
        if every > 0 {
            let picked: Vec<usize> = (0..rows.len())
                .filter(|&k| (first + k).is_multiple_of(every) && rows[k].is_some())
                .collect();
            let done = std::sync::atomic::AtomicUsize::new(0);
            let solved: Vec<(usize, u32, Option<f64>, bool)> = picked
                .par_iter()
                .map(|&k| {
                    let row = rows[k].expect("picked rows are present");
                    let (base, lengths) = joint_inputs(&self.design, &row);
                    let solved = out[start + k].expect("solved above");
                    let reference = crate::pose::PoseDeg::from_array(solved.pose_deg).to_pose();
                    let all = match &self.modes {
                        Some(m) => m.solve(&lengths, &HomotopyOptions::default()),
                        None => solve_all(
                            &base,
                            self.design.platform_joints(),
                            &lengths,
                            &HomotopyOptions::default(),
                        ),
                    }
                    .map_err(|e| {
                        Error::Unsupported(format!("assembly modes at row {}: {e}", first + k + 1))
                    })?;
                    let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                    if n.is_multiple_of(64) {
                        progress(n, picked.len());
                    }
                    let margin = crate::fk_all::mode_margin(&all, &reference, self.radius);
                    let flagged =
                        all.degenerate || (all.deficient && all.design_count != Some(all.finite));
                    Ok((k, all.real as u32, margin, flagged))
                })
                .collect::<Result<_>>()?;
            for (k, real, margin, flagged) in solved {
                let row = out[start + k].as_mut().expect("solved above");
                row.real_modes = Some(real);
                row.mode_margin = margin;
                self.summary.modes_rows += 1;
                self.summary.modes_flagged += flagged as usize;
                if let Some(m) = margin {
                    if m < self.summary.margin_threshold {
                        self.summary.low_margin.push(first + k);
                    }
                    if self.summary.min_margin.is_none_or(|(_, b)| m < b) {
                        self.summary.min_margin = Some((first + k, m));
                    }
                }
            }
            self.summary.low_margin.sort_unstable();
        }
        for (k, r) in out[start..].iter().enumerate() {
            match r {
                Some(r) if r.converged => self.summary.converged += 1,
                Some(_) => self.summary.not_converged.push(first + k),
                None => {}
            }
            self.summary.rows += r.is_some() as usize;
        }
        self.seen += rows.len();
        Ok(())
    }

    /// The totals so far.
    pub(crate) fn summary(&self) -> &ReplaySummary {
        &self.summary
    }

    /// The totals.
    pub(crate) fn finish(self) -> ReplaySummary {
        self.summary
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk::strut_lengths;
    use crate::geometry::StewartDesign;
    use crate::track::movement_a;

    /// Lengths of movement A on the Table 1 design scaled to it; the replay
    /// recovers every pose, with and without a predictor.
    #[test]
    fn replay_recovers_the_poses_of_a_smooth_log() {
        let d = StewartDesign::table1();
        let design = Design::Stewart(d.clone());
        let truth: Vec<[f64; 6]> = (0..=400)
            .map(|k| {
                let p = movement_a(0.01 * k as f64);
                [
                    p.x * 5.0,
                    p.y * 5.0,
                    p.z * 10.0,
                    p.roll * 0.5,
                    p.pitch * 0.5,
                    p.yaw * 0.5,
                ]
            })
            .collect();
        let rows: Vec<[f64; 6]> = truth
            .iter()
            .map(|p| {
                strut_lengths(
                    &d.base,
                    &d.platform,
                    &crate::pose::PoseDeg::from_array(*p).to_pose(),
                )
            })
            .collect();
        for predictor in [Predictor::None, Predictor::Linear, Predictor::Midpoint] {
            let s = ReplaySettings {
                predictor,
                modes_every: 100,
                ..ReplaySettings::for_design(&design)
            };
            let start = crate::pose::PoseDeg::from_array(truth[0]).to_pose();
            let (out, sum) = replay(&design, &rows, &start, &s, |_, _| {}).unwrap();
            assert_eq!((sum.rows, sum.converged), (401, 401));
            for (o, t) in out.iter().zip(&truth) {
                for k in 0..6 {
                    assert!(
                        (o.pose_deg[k] - t[k]).abs() < 1e-9,
                        "{predictor:?}: {:?} vs {t:?}",
                        o.pose_deg
                    );
                }
            }
            assert_eq!(sum.modes_rows, 5);
            assert!(out[0].real_modes.is_some() && out[1].real_modes.is_none());
            assert!(sum.min_margin.is_some());
        }
    }

    /// A replay restarted from a used one solves a log bit for bit as a new
    /// replay from the same start, on both models.
    #[test]
    fn a_restarted_replay_is_a_new_one() {
        for (design, z) in [
            (Design::Stewart(StewartDesign::table1()), 70.0),
            (
                crate::study::DesignSpec::preset("table2")
                    .unwrap()
                    .build(None)
                    .unwrap(),
                60.0,
            ),
        ] {
            let poses: Vec<Pose> = (0..60)
                .map(|k| {
                    let t = k as f64 * 0.05;
                    crate::pose::PoseDeg::from_array([
                        t.sin(),
                        t.cos(),
                        z + t,
                        3.0 * t,
                        -2.0 * t,
                        t,
                    ])
                    .to_pose()
                })
                .collect();
            let rows: Vec<Option<[f64; 6]>> = poses
                .iter()
                .map(|p| {
                    Some(crate::ik::ik(&design, p).struts.map(|s| match &design {
                        Design::Stewart(_) => s.length,
                        Design::Guideway(_) => s.s.unwrap_or(0.5),
                    }))
                })
                .collect();
            let s = ReplaySettings::for_design(&design);
            let mut used = Replay::new(&design, &design.home_pose(), &s).unwrap();
            let mut out = Vec::new();
            used.push(&rows[30..], &mut out, &|_, _| {}).unwrap();
            let (mut a, mut b) = (Vec::new(), Vec::new());
            let mut fresh = Replay::new(&design, &poses[0], &s).unwrap();
            fresh.push(&rows, &mut a, &|_, _| {}).unwrap();
            let mut again = used.restarted(&poses[0]).unwrap();
            again.push(&rows, &mut b, &|_, _| {}).unwrap();
            assert_eq!(a, b);
            assert_eq!(fresh.finish(), again.finish());
            let nan = Pose {
                t: nalgebra::Vector3::new(f64::NAN, 0.0, 0.0),
                r: nalgebra::Matrix3::identity(),
            };
            assert!(used.restarted(&nan).is_err());
        }
    }

    #[test]
    fn bad_rows_name_the_column() {
        let design = Design::Stewart(StewartDesign::table1());
        assert!(check_row(&design, &[60.0; 6]).is_ok());
        let e = check_row(&design, &[60.0, 60.0, -1.0, 60.0, 60.0, 60.0]).unwrap_err();
        assert!(e.contains("`l3`") && e.contains("-1"), "{e}");
    }
}
