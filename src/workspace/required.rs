//! The required workspace: a task's tool-point positions (a box, cylinder,
//! sphere or explicit points) that must be reachable with every tool
//! direction of the paper's cone up to a tilt (§6, Fig. 9). Evaluating it
//! checks only those point × direction pairs, with every constraint of the
//! design (the same checks as the grid workspace), so one design costs
//! milliseconds rather than the seconds of a whole grid.
//!
//! Sample points lie inside the shape with spacing at most `step`, its
//! boundary included: for a box a lattice of `⌈size/step⌉` intervals per
//! side; for a cylinder concentric rings of radius `j·R/⌈R/step⌉` with
//! `⌈2πr/step⌉` points each, on `⌈height/step⌉ + 1` levels; for a sphere
//! shells of the same radii, each with latitude rings of the same spacing.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::required_statics::{RequiredFigures, RequiredStatics};
use super::{Evaluator, WorkspaceSettings};
use crate::constraints::Failure;
use crate::error::{Error, Result};
use crate::geometry::Design;

/// The shape of a required workspace.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    /// An axis-aligned box of `size` about `center`.
    Box,
    /// A vertical cylinder of `radius` and `height` centred on `center`.
    Cylinder,
    /// A ball of `radius` about `center`.
    Sphere,
    /// Explicit tool points from a CSV file (`x,y,z`).
    Points,
}

/// The `required_workspace` block of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RequiredWorkspace {
    /// The shape.
    pub shape: Shape,
    /// Centre of the shape (base frame, tool-point coordinates).
    #[serde(default)]
    pub center: Option<[f64; 3]>,
    /// Cylinder and sphere radius.
    #[serde(default)]
    pub radius: Option<f64>,
    /// Cylinder height (along z, centred on `center`).
    #[serde(default)]
    pub height: Option<f64>,
    /// Box side lengths.
    #[serde(default)]
    pub size: Option<[f64; 3]>,
    /// Spacing of the sample points (not for `points`).
    #[serde(default)]
    pub step: Option<f64>,
    /// The points file of shape `points` (CSV with columns x, y, z;
    /// relative to the study file).
    #[serde(default)]
    pub file: Option<String>,
    /// Every tool direction up to this tilt must be reachable, degrees
    /// (rings every `theta_step_deg` and `azimuths` per ring, as in the
    /// study's `workspace` section).
    pub theta_max_deg: f64,
    /// The tool twist every required pose must allow, for the actuator
    /// speeds it needs (`strut_speed_max_required`); optional.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub required_twist: Option<RequiredTwist>,
}

/// The `required_twist` of a required workspace: the size of a tool twist
/// (a speed of the tool point and an angular rate, each of any direction)
/// every required pose must allow. The same shape is a workspace study's
/// `workspace.statics_twist` (the twist of the statics figures over the
/// grid workspace).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RequiredTwist {
    /// Speed of the tool point, mm/s (≥ 0, default 0).
    #[serde(default)]
    pub speed_mm_s: f64,
    /// Angular rate of the platform, deg/s (≥ 0, default 0).
    #[serde(default)]
    pub rate_deg_s: f64,
}

impl RequiredTwist {
    /// Refuses a size that is negative or not finite, naming
    /// `<field>.speed_mm_s` or `<field>.rate_deg_s` (`field`: where the
    /// twist sits, `required_workspace.required_twist` or
    /// `workspace.statics_twist`).
    pub(crate) fn check(&self, field: &str) -> Result<()> {
        for (k, v) in [
            ("speed_mm_s", self.speed_mm_s),
            ("rate_deg_s", self.rate_deg_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    format!("{field}.{k}"),
                    v,
                    "a finite number ≥ 0",
                ));
            }
        }
        Ok(())
    }

    /// The twist as the statics figures take it.
    pub fn tool_twist(&self) -> crate::statics::ToolTwist {
        crate::statics::ToolTwist {
            speed_mm_s: self.speed_mm_s,
            rate_deg_s: self.rate_deg_s,
        }
    }
}

/// Limits on a required workspace: the sample count a design evaluation may take.
pub(crate) const MAX_REQUIRED_POINTS: usize = 1_000_000;

impl RequiredWorkspace {
    fn field(k: &str) -> String {
        format!("required_workspace.{k}")
    }

    /// A number this shape needs, finite and > 0.
    fn positive(&self, k: &str, v: Option<f64>) -> Result<f64> {
        match v {
            None => Err(Error::invalid(
                Self::field(k),
                "(missing)",
                format!("a number > 0 (required for shape {})", self.shape_name()),
            )),
            Some(v) if !(v.is_finite() && v > 0.0) => {
                Err(Error::invalid(Self::field(k), v, "a finite number > 0"))
            }
            Some(v) => Ok(v),
        }
    }

    /// Refuses a field this shape does not use.
    fn unused(&self, k: &str, present: bool) -> Result<()> {
        if present {
            return Err(Error::invalid(
                Self::field(k),
                "(present)",
                format!("not used by shape {}", self.shape_name()),
            ));
        }
        Ok(())
    }

    /// Checks every field against its allowed range and that the shape has
    /// exactly the fields it uses (errors name `required_workspace.FIELD`).
    pub(crate) fn validate(&self) -> Result<()> {
        if !(self.theta_max_deg.is_finite() && (0.0..90.0).contains(&self.theta_max_deg)) {
            return Err(Error::invalid(
                Self::field("theta_max_deg"),
                self.theta_max_deg,
                "[0, 90)",
            ));
        }
        if let Some(tw) = &self.required_twist {
            tw.check(&Self::field("required_twist"))?;
        }
        if let Some(v) = self.center.iter().flatten().find(|v| !v.is_finite()) {
            return Err(Error::invalid(
                Self::field("center"),
                v,
                "finite coordinates",
            ));
        }
        if self.shape == Shape::Points {
            return self.validate_points();
        }
        self.unused("file", self.file.is_some())?;
        if self.center.is_none() {
            return Err(Error::invalid(
                Self::field("center"),
                "(missing)",
                "[x, y, z] (required for this shape)",
            ));
        }
        let step = self.positive("step", self.step)?;
        let extent = match self.shape {
            Shape::Box => self.validate_box()?,
            Shape::Cylinder => self.validate_cylinder()?,
            _ => {
                self.unused("size", self.size.is_some())?;
                self.unused("height", self.height.is_some())?;
                self.positive("radius", self.radius)?
            }
        };
        // The exact sample count, counted (not stored) up to the limit.
        let mut n = 0usize;
        self.each_offset(&mut |_| {
            n += 1;
            n <= MAX_REQUIRED_POINTS
        });
        if n > MAX_REQUIRED_POINTS {
            return Err(Error::invalid(
                Self::field("step"),
                step,
                format!(
                    "a larger step: this shape would have more than {MAX_REQUIRED_POINTS} sample points (its extent is {extent})"
                ),
            ));
        }
        Ok(())
    }

    fn validate_points(&self) -> Result<()> {
        if self.file.as_deref().is_none_or(|p| p.trim().is_empty()) {
            return Err(Error::invalid(
                Self::field("file"),
                "(missing)",
                "a CSV file of x,y,z tool points (required for shape points)",
            ));
        }
        self.unused("radius", self.radius.is_some())?;
        self.unused("height", self.height.is_some())?;
        self.unused("size", self.size.is_some())?;
        self.unused("step", self.step.is_some())?;
        self.unused("center", self.center.is_some())
    }

    /// The box's largest side.
    fn validate_box(&self) -> Result<f64> {
        self.unused("radius", self.radius.is_some())?;
        self.unused("height", self.height.is_some())?;
        let s = self.size.ok_or_else(|| {
            Error::invalid(
                Self::field("size"),
                "(missing)",
                "[sx, sy, sz] (required for shape box)",
            )
        })?;
        if let Some(v) = s.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return Err(Error::invalid(
                Self::field("size"),
                v,
                "finite side lengths ≥ 0",
            ));
        }
        Ok(s.iter().fold(0.0f64, |a, b| a.max(*b)))
    }

    /// The cylinder's larger extent (radius or height).
    fn validate_cylinder(&self) -> Result<f64> {
        self.unused("size", self.size.is_some())?;
        let r = self.positive("radius", self.radius)?;
        match self.height {
            Some(h) if h.is_finite() && h >= 0.0 => Ok(r.max(h)),
            Some(h) => Err(Error::invalid(
                Self::field("height"),
                h,
                "a finite number ≥ 0",
            )),
            None => Err(Error::invalid(
                Self::field("height"),
                "(missing)",
                "a number ≥ 0 (required for shape cylinder)",
            )),
        }
    }

    fn shape_name(&self) -> &'static str {
        match self.shape {
            Shape::Box => "box",
            Shape::Cylinder => "cylinder",
            Shape::Sphere => "sphere",
            Shape::Points => "points",
        }
    }

    /// The sample points of a box, cylinder or sphere (validated first);
    /// shape `points` takes its points from `points_from_csv`.
    pub fn sample_points(&self) -> Result<Vec<Vector3<f64>>> {
        self.validate()?;
        if self.shape == Shape::Points {
            return Err(Error::Internal(
                "the points of shape points come from its file".into(),
            ));
        }
        let c = Vector3::from(self.center.unwrap_or_default());
        let mut pts = Vec::new();
        self.each_offset(&mut |p| {
            pts.push(c + p);
            true
        });
        Ok(pts)
    }

    /// The sample points' offsets from the centre, one at a time to `f`.
    fn each_offset(&self, f: &mut dyn FnMut(Vector3<f64>) -> bool) {
        each_point(
            self.shape,
            self.size.unwrap_or_default(),
            self.radius.unwrap_or(0.0),
            self.height.unwrap_or(0.0),
            self.step.unwrap_or(1.0),
            f,
        );
    }
}

/// `n = ⌈len/step⌉` equal intervals over `[−len/2, len/2]`, ends included
/// (the single value 0 for `len = 0`).
fn ticks(len: f64, step: f64) -> Vec<f64> {
    let n = (len / step - 1e-9).ceil().max(0.0) as usize;
    if n == 0 {
        return vec![0.0];
    }
    (0..=n)
        .map(|i| -0.5 * len + len * i as f64 / n as f64)
        .collect()
}

/// `m = ⌈2πr/step⌉` (at least 3) points on the circle of radius `r`,
/// starting at azimuth 0.
fn circle(r: f64, step: f64) -> impl Iterator<Item = (f64, f64)> {
    let m = (std::f64::consts::TAU * r / step - 1e-9).ceil().max(3.0) as usize;
    (0..m).map(move |a| {
        let phi = std::f64::consts::TAU * a as f64 / m as f64;
        (r * phi.cos(), r * phi.sin())
    })
}

/// Radii `j·r/n`, `j = 1..=n`, `n = ⌈r/step⌉`.
fn radii(r: f64, step: f64) -> impl Iterator<Item = f64> {
    let n = (r / step - 1e-9).ceil().max(1.0) as usize;
    (1..=n).map(move |j| r * j as f64 / n as f64)
}

/// The sample points of a box, cylinder or sphere about the origin, one at
/// a time to `f`, until `f` returns false (so counting stops early).
fn each_point(
    shape: Shape,
    size: [f64; 3],
    r: f64,
    h: f64,
    step: f64,
    f: &mut dyn FnMut(Vector3<f64>) -> bool,
) {
    match shape {
        Shape::Box => {
            let (xs, ys, zs) = (
                ticks(size[0], step),
                ticks(size[1], step),
                ticks(size[2], step),
            );
            for &x in &xs {
                for &y in &ys {
                    for &z in &zs {
                        if !f(Vector3::new(x, y, z)) {
                            return;
                        }
                    }
                }
            }
        }
        // On each level the centre and concentric rings out to the rim.
        Shape::Cylinder => {
            for z in ticks(h, step) {
                if !f(Vector3::new(0.0, 0.0, z)) {
                    return;
                }
                for rj in radii(r, step) {
                    for (x, y) in circle(rj, step) {
                        if !f(Vector3::new(x, y, z)) {
                            return;
                        }
                    }
                }
            }
        }
        // The centre and shells out to the surface, each with latitude
        // rings (a single point at each pole).
        Shape::Sphere => {
            if !f(Vector3::zeros()) {
                return;
            }
            for rj in radii(r, step) {
                let lat = (std::f64::consts::PI * rj / step - 1e-9).ceil().max(2.0) as usize;
                for k in 0..=lat {
                    let pol = std::f64::consts::PI * k as f64 / lat as f64;
                    let (z, rho) = (rj * pol.cos(), rj * pol.sin());
                    if k == 0 || k == lat {
                        if !f(Vector3::new(0.0, 0.0, z)) {
                            return;
                        }
                        continue;
                    }
                    for (x, y) in circle(rho, step) {
                        if !f(Vector3::new(x, y, z)) {
                            return;
                        }
                    }
                }
            }
        }
        Shape::Points => {}
    }
}

/// Parses a points file: one `x,y,z` row per line, an optional header
/// `x,y,z`, `#` comments and blank lines ignored, and a leading UTF-8 byte
/// order mark (spreadsheets write one) skipped, as the data files of
/// `ik --poses` skip it. Errors name `what` (the file) and the line.
pub(crate) fn points_from_csv(text: &str, what: &str) -> Result<Vec<Vector3<f64>>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut pts = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if pts.is_empty() && cells == ["x", "y", "z"] {
            continue;
        }
        let bad = |why: String| Error::Invalid {
            field: format!("{what}: row {}", crate::error::quoted(line)),
            value: why,
            allowed: "three finite numbers x,y,z per row".into(),
            line: Some(n + 1),
        };
        if cells.len() != 3 {
            return Err(bad(format!("{} values", cells.len())));
        }
        let mut p = [0.0; 3];
        for (c, cell) in cells.iter().enumerate() {
            p[c] = cell
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    bad(format!(
                        "{} is not a finite number",
                        crate::error::quoted(cell)
                    ))
                })?;
        }
        pts.push(Vector3::from(p));
        if pts.len() > MAX_REQUIRED_POINTS {
            return Err(Error::Invalid {
                field: what.to_string(),
                value: format!("more than {MAX_REQUIRED_POINTS} points"),
                allowed: format!("at most {MAX_REQUIRED_POINTS} points"),
                line: Some(n + 1),
            });
        }
    }
    if pts.is_empty() {
        return Err(Error::invalid(
            what,
            "(no points)",
            "at least one x,y,z row",
        ));
    }
    Ok(pts)
}

/// What a design achieves on a required workspace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RequiredSummary {
    /// Sample points.
    pub points: usize,
    /// Tool directions per point (the vertical and every ring up to the tilt).
    pub directions: usize,
    /// Fraction of point × direction pairs where every constraint holds.
    pub coverage: f64,
    /// Failed pairs by first failed constraint (index = failure code).
    pub failures: [u64; 7],
    /// Worst Jacobian condition number over the points at the vertical
    /// direction (∞ where the inverse kinematics has no solution).
    pub condition_max: f64,
    /// Smallest distance between two struts over the passing pairs;
    /// computed only when asked for, `None` when no pair passes.
    pub min_strut_distance: Option<f64>,
}

impl RequiredSummary {
    /// The constraint that fails most often (`none` when every pair passes;
    /// ties go to the lower code, the earlier check).
    pub(crate) fn most_failed(&self) -> Failure {
        let mut best = (0u64, Failure::None);
        for f in &Failure::ALL[1..] {
            let n = self.failures[*f as usize];
            if n > best.0 {
                best = (n, *f);
            }
        }
        best.1
    }
}

/// Settings of the evaluator for a required workspace: the study's
/// workspace settings with the required tilt as ϑmax.
pub fn required_settings(ws: &WorkspaceSettings, req: &RequiredWorkspace) -> WorkspaceSettings {
    WorkspaceSettings {
        theta_max_deg: req.theta_max_deg,
        ..ws.clone()
    }
}

/// Evaluates a design on a required workspace: every point × direction
/// pair with every constraint; the condition number at the vertical
/// direction of every point; and, when `distance` is set, the smallest
/// strut–strut distance over the passing pairs.
pub fn evaluate_required(
    design: &Design,
    settings: &WorkspaceSettings,
    points: &[Vector3<f64>],
    distance: bool,
) -> Result<RequiredSummary> {
    Ok(evaluate_required_statics(design, settings, points, distance, None)?.0)
}

/// [`evaluate_required`] with, when `statics` is given, the statics
/// figures over the passing pairs (see [`super::required_statics`]) in the
/// same pass.
pub fn evaluate_required_statics(
    design: &Design,
    settings: &WorkspaceSettings,
    points: &[Vector3<f64>],
    distance: bool,
    statics: Option<&RequiredStatics>,
) -> Result<(RequiredSummary, Option<RequiredFigures>)> {
    let ev = Evaluator::for_points(design, settings)?;
    let directions = ev.cone().len();
    // The cone's rotations in the evaluator's order (ring, direction, spin).
    let rotations: Vec<nalgebra::Matrix3<f64>> = ev
        .cone()
        .rings
        .iter()
        .flatten()
        .flat_map(|d| d.rotations.iter().copied())
        .collect();
    let mut figures = statics.map(|s| RequiredFigures::new(&s.figures));
    let mut failures = [0u64; 7];
    let mut pass = 0u64;
    let mut condition_max = 1.0f64;
    let mut min_dist = f64::INFINITY;
    for t in points {
        let c = ev.condition_at(t);
        let c = if c.is_nan() { f64::INFINITY } else { c };
        condition_max = condition_max.max(c);
        if settings.max_condition.is_some_and(|m| c > m) {
            failures[Failure::Singularity as usize] += directions as u64;
            continue;
        }
        ev.each_direction_rotation(t, |r| match r {
            Ok(k) => {
                pass += 1;
                if distance {
                    if let Some(d) = ev
                        .struts_of_rotation(t, k)
                        .map(|s| min_pair_distance(design, &s))
                    {
                        min_dist = min_dist.min(d);
                    }
                }
                if let (Some(s), Some(acc)) = (statics, figures.as_mut()) {
                    let pose = crate::pose::Pose {
                        t: *t,
                        r: rotations[k],
                    };
                    acc.push(design, &pose, s);
                }
            }
            Err(f) => failures[f as usize] += 1,
        });
    }
    let total = points.len() as u64 * directions as u64;
    let summary = RequiredSummary {
        points: points.len(),
        directions,
        coverage: if total == 0 {
            0.0
        } else {
            pass as f64 / total as f64
        },
        failures,
        condition_max,
        // No passing pair: no distance (not ∞, which would pass any bound).
        min_strut_distance: (distance && pass > 0).then_some(min_dist),
    };
    Ok((summary, figures))
}

/// Strut segments `(base end, platform end)` of one pose.
pub(crate) type Struts = [(Vector3<f64>, Vector3<f64>); 6];

/// The smallest distance between two of the six struts (struts that share
/// a joint by their free ends, see
/// [`crate::constraints::distance::shared_end_distance_sq`]).
fn min_pair_distance(design: &Design, s: &Struts) -> f64 {
    let mut m = f64::INFINITY;
    for i in 0..6 {
        for j in i + 1..6 {
            let d2 = crate::constraints::distance::strut_pair_distance_sq(
                &s[i].0,
                &s[i].1,
                &s[j].0,
                &s[j].1,
                design.shared_end(i, j),
            );
            m = m.min(d2);
        }
    }
    m.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cyl() -> RequiredWorkspace {
        RequiredWorkspace {
            shape: Shape::Cylinder,
            center: Some([0.0, 0.0, 70.0]),
            radius: Some(10.0),
            height: Some(10.0),
            size: None,
            step: Some(2.0),
            file: None,
            theta_max_deg: 15.0,
            required_twist: None,
        }
    }

    #[test]
    fn samples_fill_the_shape_with_its_boundary_and_spacing() {
        let pts = cyl().sample_points().unwrap();
        // Every point inside, the rim and both end faces reached.
        for p in &pts {
            assert!((p.x * p.x + p.y * p.y).sqrt() <= 10.0 + 1e-9);
            assert!((p.z - 70.0).abs() <= 5.0 + 1e-9);
        }
        let rim = pts
            .iter()
            .filter(|p| ((p.x * p.x + p.y * p.y).sqrt() - 10.0).abs() < 1e-9)
            .count();
        assert!(rim >= 6 * 32, "{rim}");
        assert!(pts.iter().any(|p| (p.z - 65.0).abs() < 1e-9));
        assert!(pts.iter().any(|p| (p.z - 75.0).abs() < 1e-9));
        // Every point of the solid has a sample within the spacing.
        let mut rng = crate::rng::SplitMix64::new(3);
        for _ in 0..200 {
            let (r, a, z) = (
                10.0 * rng.uniform().sqrt(),
                rng.range(0.0, 6.3),
                rng.sym(5.0),
            );
            let q = Vector3::new(r * a.cos(), r * a.sin(), 70.0 + z);
            let d = pts
                .iter()
                .map(|p| (p - q).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(d <= 2.0, "{q:?} is {d} from every sample");
        }
    }

    #[test]
    fn box_and_sphere_samples() {
        let b = RequiredWorkspace {
            shape: Shape::Box,
            size: Some([4.0, 0.0, 3.0]),
            radius: None,
            height: None,
            ..cyl()
        };
        let pts = b.sample_points().unwrap();
        // 3 × 1 × 3 lattice (3 = two intervals of 1.5 ≤ 2 along z).
        assert_eq!(pts.len(), 9);
        assert!(pts.iter().any(|p| p.x == -2.0 && p.z == 68.5));
        let s = RequiredWorkspace {
            shape: Shape::Sphere,
            height: None,
            ..cyl()
        };
        let pts = s.sample_points().unwrap();
        assert!(pts
            .iter()
            .all(|p| (p - Vector3::new(0., 0., 70.)).norm() <= 10.0 + 1e-9));
        assert!(pts.iter().any(|p| (p.z - 80.0).abs() < 1e-9));
    }

    #[test]
    fn bad_blocks_name_the_field() {
        let mut r = cyl();
        r.radius = Some(-1.0);
        assert!(r
            .validate()
            .unwrap_err()
            .to_string()
            .contains("required_workspace.radius"));
        let mut r = cyl();
        r.size = Some([1.0, 1.0, 1.0]);
        let e = r.validate().unwrap_err().to_string();
        assert!(
            e.contains("required_workspace.size") && e.contains("cylinder"),
            "{e}"
        );
        let mut r = cyl();
        r.step = Some(1e-4);
        assert!(r
            .validate()
            .unwrap_err()
            .to_string()
            .contains("required_workspace.step"));
    }

    #[test]
    fn sample_counts_are_exact_and_bounded() {
        let s = RequiredWorkspace {
            shape: Shape::Sphere,
            height: None,
            radius: Some(156.0),
            step: Some(1.0),
            ..cyl()
        };
        let e = s.validate().unwrap_err().to_string();
        assert!(
            e.contains("required_workspace.step") && e.contains("1000000"),
            "{e}"
        );
        // Just under the limit passes, and the count is what is generated.
        let b = RequiredWorkspace {
            shape: Shape::Box,
            size: Some([99.0, 99.0, 99.0]),
            radius: None,
            height: None,
            step: Some(1.0),
            ..cyl()
        };
        assert_eq!(b.sample_points().unwrap().len(), 1_000_000);
    }

    #[test]
    fn no_passing_pair_has_no_strut_distance() {
        let design = crate::study::DesignSpec::preset("table1")
            .unwrap()
            .build(None)
            .unwrap();
        let ws = WorkspaceSettings::default();
        let far = [Vector3::new(0.0, 0.0, 500.0)];
        let s = evaluate_required(&design, &ws, &far, true).unwrap();
        assert_eq!((s.coverage, s.min_strut_distance), (0.0, None));
        let near = [Vector3::new(0.0, 0.0, 70.0)];
        let s = evaluate_required(&design, &ws, &near, true).unwrap();
        assert!(
            s.coverage > 0.0
                && s.min_strut_distance
                    .is_some_and(|d| d > 0.0 && d.is_finite())
        );
    }

    #[test]
    fn points_file_rows_and_errors() {
        let p = points_from_csv("x,y,z\n0,0,70\n# c\n\n1, 2, 71\n", "f.csv").unwrap();
        assert_eq!(p.len(), 2);
        assert_eq!(p[1], Vector3::new(1.0, 2.0, 71.0));
        let e = points_from_csv("x,y,z\n0,0\n", "f.csv")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("line 2") && e.contains("f.csv"), "{e}");
        let e = points_from_csv("0,0,nan\n", "f.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("nan"), "{e}");
        // A byte order mark before the header (or the first row) is
        // skipped; one further in is a bad value.
        let bom = points_from_csv("\u{feff}x,y,z\n0,0,70\n", "f.csv").unwrap();
        assert_eq!(bom, vec![Vector3::new(0.0, 0.0, 70.0)]);
        let bom = points_from_csv("\u{feff}1,2,3\n", "f.csv").unwrap();
        assert_eq!(bom, vec![Vector3::new(1.0, 2.0, 3.0)]);
        assert!(points_from_csv("0,0,70\n\u{feff}1,2,3\n", "f.csv").is_err());
    }

    #[test]
    fn coverage_agrees_with_the_grid_workspace() {
        // A required workspace of grid nodes: a node of level ≥ the ring of
        // the tilt passes every direction, one of a lower level fails some.
        let design = crate::study::DesignSpec::preset("table1")
            .unwrap()
            .build(None)
            .unwrap();
        let ws = WorkspaceSettings {
            theta_max_deg: 15.0,
            grid_step: 4.0,
            ..Default::default()
        };
        let ev = Evaluator::new(&design, &ws).unwrap();
        let g = ev.grid();
        let mut checked = 0;
        for ix in (g.ix.0..=g.ix.1).step_by(2) {
            for iz in g.iz.0..=g.iz.1 {
                let t = Vector3::new(ix as f64 * 4.0, 0.0, iz as f64 * 4.0);
                let (level, _) = ev.point(&t);
                let s = evaluate_required(&design, &ws, &[t], false).unwrap();
                let full = level as usize + 1 == ev.cone().rings.len();
                assert_eq!(s.coverage == 1.0, full, "{t:?} level {level}");
                if level < 0 {
                    assert!(s.coverage < 1.0);
                }
                checked += full as usize;
            }
        }
        assert!(checked > 5, "{checked} full points");
    }
}
