//! The sections of an optimisation study (`kind: optimize`): `search` (the
//! parameters the optimiser varies), `objectives`, `constraints` and
//! `optimizer`, checked into an [`OptimizePlan`] before any work.
//!
//! ```yaml
//! search: {r2: [10, 40], lmax: [60, 130], psi_deg: {choices: [40, 45, 50]}}
//! objectives: [{minimize: lmax}]          # two or more: a Pareto front
//! constraints: ["required_coverage >= 1", "stroke_ratio <= 2"]
//! optimizer: {algorithm: auto, evaluations: 600, seed: 1}  # population: 4 + ⌊3 ln n⌋ for CMA-ES
//! ```

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::statics::Figure;
use crate::study::design_spec::{find_key_line, param_columns};
use crate::study::{at_design_key_line, Model, StudyFileSchema};
use crate::workspace::required::RequiredWorkspace;
use crate::workspace::required_statics::required_name;
use crate::workspace::WorkspaceSettings;

/// The sections an optimisation study reads.
pub(crate) const SECTIONS: &[&str] = &[
    "workspace",
    "required_workspace",
    "search",
    "objectives",
    "constraints",
    "optimizer",
];

/// The checked settings of an optimisation study.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimizeSettings {
    /// The checked optimisation sections.
    pub plan: OptimizePlan,
    /// The workspace settings of the volume metrics and the required
    /// workspace (defaults when the section is absent).
    pub workspace: WorkspaceSettings,
    /// The task workspace a design must hold, when the study has one.
    pub required: Option<RequiredWorkspace>,
}

impl OptimizeSettings {
    /// The settings of a study file whose sections are checked: the plan,
    /// and that the base design builds with the searched values at the
    /// middle of their ranges (an infeasible design is a result).
    pub(crate) fn from_file(file: &StudyFileSchema, src: &str) -> Result<Self> {
        let plan = OptimizePlan::from_file(file, src)?;
        let mut mid = file.design.clone();
        for (k, v) in plan.values(&vec![0.5; plan.vars.len()]) {
            mid.set(k, v)?;
        }
        // An error on a searched parameter is a result of that candidate
        // (e.g. lmin > lmax at the middle of overlapping ranges).
        let searched = |e: &Error| {
            e.field()
                .and_then(|f| f.split(['[', '.', ' ']).next())
                .is_some_and(|f| plan.vars.iter().any(|v| v.name == f))
        };
        match mid.build(None) {
            Ok(_) | Err(Error::Infeasible(_)) => {}
            Err(e) if searched(&e) => {}
            Err(e) => return Err(at_design_key_line(src, e)),
        }
        Ok(Self {
            plan,
            workspace: file.workspace.clone().unwrap_or_default(),
            required: file.required_workspace.clone(),
        })
    }
}

/// A quantity of a design that an objective or a constraint names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// V(ϑmax) on the study's workspace grid (the expensive one).
    Volume,
    /// The certified lower bound of V(ϑmax) (`workspace::certify` within
    /// the study's `certify_gap`): a volume proven, not estimated.
    VolumeInner,
    /// Fraction of required point × direction pairs that pass.
    RequiredCoverage,
    /// Worst condition number over the required points (vertical direction).
    ConditionMaxRequired,
    /// Smallest strut–strut distance over the required workspace.
    MinStrutDistanceRequired,
    /// `lmax − lmin` (model 1).
    Stroke,
    /// `lmax / lmin` (model 1).
    StrokeRatio,
    /// Radius of the base circle holding every base joint or guideway end.
    Footprint,
    /// A design parameter by name (`r1`, `lmax`, `h`, …).
    Param(&'static str),
    /// The worst of a statics figure over the required workspace's
    /// reachable poses (`force_worst_max_required`, `stiffness_min_required`,
    /// `payload_max_required`, …; see [`required_name`]).
    Required(Figure),
}

/// The metrics other than the design parameters, by name.
const NAMED: [(&str, Metric); 8] = [
    ("volume", Metric::Volume),
    ("volume_inner", Metric::VolumeInner),
    ("required_coverage", Metric::RequiredCoverage),
    ("condition_max_required", Metric::ConditionMaxRequired),
    (
        "min_strut_distance_required",
        Metric::MinStrutDistanceRequired,
    ),
    ("stroke", Metric::Stroke),
    ("stroke_ratio", Metric::StrokeRatio),
    ("footprint", Metric::Footprint),
];

impl Metric {
    /// The metric's name in files and tables.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Metric::Param(p) => p,
            Metric::Required(f) => required_name(f),
            m => NAMED.iter().find(|(_, x)| *x == m).map_or("?", |(n, _)| n),
        }
    }

    /// Parses a metric of a design of `model`; the error lists the allowed names.
    fn parse(s: &str, model: Model, field: &str) -> Result<Self> {
        let s = s.trim();
        if let Some((_, m)) = NAMED.iter().find(|(n, _)| *n == s) {
            if matches!(m, Metric::Stroke | Metric::StrokeRatio) && model == Model::Guideway {
                return Err(Error::invalid(
                    field,
                    s,
                    "a metric of model 2 (stroke and stroke_ratio need variable struts)",
                ));
            }
            return Ok(*m);
        }
        if let Some(p) = param_columns(model).iter().find(|p| **p == s) {
            return Ok(Metric::Param(p));
        }
        if let Some(f) = Figure::ALL.into_iter().find(|f| required_name(*f) == s) {
            return Ok(Metric::Required(f));
        }
        Err(Error::invalid(field, s, allowed_metrics(model)))
    }

    /// Whether the metric needs the `required_workspace` block.
    pub(crate) fn needs_required(self) -> bool {
        matches!(
            self,
            Metric::RequiredCoverage
                | Metric::ConditionMaxRequired
                | Metric::MinStrutDistanceRequired
                | Metric::Required(_)
        )
    }
}

fn allowed_metrics(model: Model) -> String {
    let mut v: Vec<&str> = NAMED
        .iter()
        .map(|(n, _)| *n)
        .filter(|n| model == Model::Stewart || !n.starts_with("stroke"))
        .collect();
    v.extend(Figure::ALL.map(required_name));
    v.extend(param_columns(model));
    v.join(", ")
}

/// One value range of the `search` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub(crate) enum DomainSpec {
    /// `[lower, upper]`.
    Range([f64; 2]),
    /// `{choices: [...]}`.
    Choices {
        /// The allowed values.
        choices: Vec<f64>,
    },
}

/// A searched parameter's values.
#[derive(Debug, Clone, PartialEq)]
pub enum Domain {
    /// Every value in `[lower, upper]`.
    Range(f64, f64),
    /// One of these values.
    Choices(Vec<f64>),
}

impl Domain {
    /// The value at `u ∈ [0, 1]`: linear for a range; the `⌊u·k⌋`-th of `k` choices.
    pub(crate) fn value(&self, u: f64) -> f64 {
        match self {
            Domain::Range(lo, hi) => lo + u.clamp(0.0, 1.0) * (hi - lo),
            Domain::Choices(c) => c[((u * c.len() as f64) as usize).min(c.len() - 1)],
        }
    }

    /// The smallest and largest value.
    pub(crate) fn bounds(&self) -> (f64, f64) {
        match self {
            Domain::Range(lo, hi) => (*lo, *hi),
            Domain::Choices(c) => c
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(*v), b.max(*v))
                }),
        }
    }
}

/// A parameter the optimiser varies.
#[derive(Debug, Clone, PartialEq)]
pub struct Var {
    /// Parameter name.
    pub name: &'static str,
    /// Its values.
    pub domain: Domain,
}

/// `{minimize: metric}` or `{maximize: metric}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObjectiveSpec {
    /// Smaller is better.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub minimize: Option<String>,
    /// Larger is better.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub maximize: Option<String>,
}

/// An objective.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Objective {
    /// What is optimised.
    pub metric: Metric,
    /// Larger is better.
    pub maximize: bool,
}

impl Objective {
    /// The objective's value in its own sign from the minimised form.
    pub(crate) fn user_value(&self, minimised: f64) -> f64 {
        if self.maximize {
            -minimised
        } else {
            minimised
        }
    }

    /// `minimize lmax`.
    pub(crate) fn label(&self) -> String {
        format!(
            "{} {}",
            if self.maximize {
                "maximize"
            } else {
                "minimize"
            },
            self.metric.name()
        )
    }
}

/// A constraint `metric <= bound` or `metric >= bound`.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// The constrained metric.
    pub metric: Metric,
    /// `true` for `>=`.
    pub at_least: bool,
    /// The bound.
    pub bound: f64,
    /// As written.
    pub text: String,
}

impl Constraint {
    /// How far `value` is from satisfying the constraint, relative to the
    /// bound (`|bound|`, at least 1): 0 when it holds; ∞ for NaN.
    pub(crate) fn violation(&self, value: f64) -> f64 {
        if value.is_nan() {
            return f64::INFINITY;
        }
        let gap = if self.at_least {
            self.bound - value
        } else {
            value - self.bound
        };
        if gap <= 0.0 {
            0.0
        } else {
            gap / self.bound.abs().max(1.0)
        }
    }

    /// Refuses a constraint that no design of the search can meet, given
    /// the range `(lo, hi)` of its metric (it is `constraints[index]`).
    fn check_can_hold(&self, (lo, hi): (f64, f64), index: usize, src: &str) -> Result<()> {
        let never = if self.at_least {
            self.bound > hi
        } else {
            self.bound < lo
        };
        if !never {
            return Ok(());
        }
        Err(Error::Invalid {
            field: format!("constraints[{index}]"),
            value: self.text.clone(),
            allowed: format!(
                "a bound that can hold: {} lies in [{}, {}] over this search",
                self.metric.name(),
                fmt_bound(lo),
                fmt_bound(hi)
            ),
            line: find_text_line(src, self.text.trim()),
        })
    }

    /// The column of its violation: `violation_stroke_ratio_le`.
    pub(crate) fn column(&self) -> String {
        format!(
            "violation_{}_{}",
            self.metric.name(),
            if self.at_least { "ge" } else { "le" }
        )
    }
}

/// Which optimiser.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Algorithm {
    /// CMA-ES for one objective, NSGA-II for more.
    #[default]
    Auto,
    /// CMA-ES (one objective).
    Cmaes,
    /// NSGA-II.
    Nsga2,
    /// The full-factorial grid of the budget (the baseline).
    Grid,
}

impl Algorithm {
    /// Name in files.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Algorithm::Auto => "auto",
            Algorithm::Cmaes => "cmaes",
            Algorithm::Nsga2 => "nsga2",
            Algorithm::Grid => "grid",
        }
    }
}

/// The `optimizer` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OptimizerSpec {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Design evaluations (the budget).
    pub evaluations: usize,
    /// Candidates per generation (default: for CMA-ES `4 + ⌊3 ln n⌋` for
    /// `n` searched parameters, the first run's; otherwise 30). The
    /// evaluations are journaled in batches of this many.
    pub population: Option<usize>,
    /// Seed of the optimiser's random generator.
    pub seed: u64,
    /// CMA-ES initial step, as a fraction of each search range.
    pub sigma0: f64,
    /// CMA-ES: the most IPOP restarts (each from a random point with twice
    /// the population), when a run converges within the budget (default 9;
    /// 0: none). CMA-ES only.
    pub restarts: Option<usize>,
    /// Hypervolume reference point, one value per objective in its own
    /// units (default: each objective's worst value over the search box,
    /// where that is known).
    pub reference: Option<Vec<f64>>,
}

impl Default for OptimizerSpec {
    fn default() -> Self {
        Self {
            algorithm: Algorithm::Auto,
            evaluations: 600,
            population: None,
            seed: 1,
            sigma0: 0.3,
            restarts: None,
            reference: None,
        }
    }
}

/// The most IPOP restarts a study may ask for (the population grows to
/// 2²⁰ times the first).
const MAX_RESTARTS: usize = 20;

/// IPOP restarts when the study does not say (pycma's `restarts=9` of the
/// IPOP-CMA-ES benchmarks).
const DEFAULT_RESTARTS: usize = 9;

impl OptimizerSpec {
    /// The population of a run of `algorithm` over `searched` parameters:
    /// the setting, else CMA-ES's default for the dimension, else 30.
    pub(crate) fn population_for(&self, algorithm: Algorithm, searched: usize) -> usize {
        match (self.population, algorithm) {
            (Some(p), _) => p,
            (None, Algorithm::Cmaes | Algorithm::Auto) => {
                crate::optimize::cmaes::default_population(searched)
            }
            (None, _) => 30,
        }
    }

    /// The IPOP restarts of a CMA-ES run (the setting, else 9).
    pub(crate) fn restarts(&self) -> usize {
        self.restarts.unwrap_or(DEFAULT_RESTARTS)
    }

    /// Checks the settings for `objectives` objectives; returns the algorithm
    /// (`auto` resolved).
    fn check(&self, objectives: usize, searched: usize, src: &str) -> Result<Algorithm> {
        let at = |k: &str, e: Error| e.at_line(find_key_line(src, k));
        let algorithm = match (self.algorithm, objectives) {
            (Algorithm::Auto, 1) => Algorithm::Cmaes,
            (Algorithm::Auto, _) => Algorithm::Nsga2,
            (Algorithm::Cmaes, n) if n > 1 => {
                return Err(at(
                    "algorithm",
                    Error::invalid(
                        "optimizer.algorithm",
                        "cmaes",
                        format!("nsga2, grid or auto for {n} objectives (CMA-ES optimises one)"),
                    ),
                ))
            }
            (a, _) => a,
        };
        if let Some(p) = self.population {
            if !(4..=100_000).contains(&p) {
                return Err(at(
                    "population",
                    Error::invalid("optimizer.population", p, "4 to 100000"),
                ));
            }
        }
        let population = self.population_for(algorithm, searched);
        if !(population..=10_000_000).contains(&self.evaluations) {
            let why = match self.population {
                Some(_) => "the population",
                None => "the default population",
            };
            return Err(at(
                "evaluations",
                Error::invalid(
                    "optimizer.evaluations",
                    self.evaluations,
                    format!("{population} ({why}) to 10000000"),
                ),
            ));
        }
        if let Some(r) = self.restarts {
            if algorithm != Algorithm::Cmaes {
                return Err(at(
                    "restarts",
                    Error::invalid(
                        "optimizer.restarts",
                        r,
                        format!(
                            "unset for algorithm {}: restarts are CMA-ES's",
                            algorithm.name()
                        ),
                    ),
                ));
            }
            if r > MAX_RESTARTS {
                return Err(at(
                    "restarts",
                    Error::invalid("optimizer.restarts", r, format!("0 to {MAX_RESTARTS}")),
                ));
            }
        }
        if !(self.sigma0.is_finite() && self.sigma0 > 0.0 && self.sigma0 <= 1.0) {
            return Err(at(
                "sigma0",
                Error::invalid("optimizer.sigma0", self.sigma0, "(0, 1]"),
            ));
        }
        Ok(algorithm)
    }

    /// The hypervolume reference point in minimised form (`None` for one
    /// objective): the `reference` setting, else each objective's worst
    /// value over the search (`range` gives a metric's), which must be known.
    fn reference_point(
        &self,
        objectives: &[Objective],
        range: impl Fn(Metric) -> (f64, f64),
        src: &str,
    ) -> Result<Option<Vec<f64>>> {
        if objectives.len() < 2 {
            if self.reference.is_some() {
                return Err(Error::Invalid {
                    field: "optimizer.reference".into(),
                    value: "(present)".into(),
                    allowed: "only with two or more objectives (the hypervolume of a front)".into(),
                    line: find_key_line(src, "reference"),
                });
            }
            return Ok(None);
        }
        if let Some(r) = &self.reference {
            if r.len() != objectives.len() || r.iter().any(|v| !v.is_finite()) {
                return Err(Error::Invalid {
                    field: "optimizer.reference".into(),
                    value: format!("{r:?}"),
                    allowed: format!("{} finite numbers, one per objective", objectives.len()),
                    line: find_key_line(src, "reference"),
                });
            }
            return Ok(Some(
                objectives
                    .iter()
                    .zip(r)
                    .map(|(o, v)| o.user_value(*v))
                    .collect(),
            ));
        }
        let mut r = Vec::new();
        for o in objectives {
            let (lo, hi) = range(o.metric);
            let worst = if o.maximize { lo } else { hi };
            if !worst.is_finite() {
                return Err(Error::Invalid {
                    field: "optimizer.reference".into(),
                    value: "(missing)".into(),
                    allowed: format!(
                        "a hypervolume reference point, one value per objective: {} has no worst value over the search",
                        o.metric.name()
                    ),
                    line: find_key_line(src, "optimizer"),
                });
            }
            r.push(o.user_value(worst));
        }
        Ok(Some(r))
    }
}

/// A section the kind needs is missing.
fn missing(k: &str, what: &str) -> Error {
    Error::Invalid {
        field: k.into(),
        value: "(missing)".into(),
        allowed: format!("{what} (required for kind: optimize)"),
        line: None,
    }
}

/// A checked optimisation study.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimizePlan {
    /// The model of the base design.
    pub model: Model,
    /// Searched parameters, in file order.
    pub vars: Vec<Var>,
    /// Objectives, in file order.
    pub objectives: Vec<Objective>,
    /// Constraints, in file order.
    pub constraints: Vec<Constraint>,
    /// The checked `optimizer` section, its algorithm never `auto`.
    pub optimizer: OptimizerSpec,
    /// Candidates per generation (of CMA-ES, the first run's), the
    /// setting or its default: the size of a work unit.
    pub population: usize,
    /// Hypervolume reference point in minimised form (maximised objectives
    /// negated); `None` for one objective.
    pub reference: Option<Vec<f64>>,
}

/// 1-based line of the first line whose code (before a `#` comment) contains `needle`.
fn find_text_line(src: &str, needle: &str) -> Option<usize> {
    // The text before a comment: a name in a comment is not where it is used.
    src.lines()
        .position(|l| {
            l.split('#')
                .next()
                .is_some_and(|code| code.contains(needle))
        })
        .map(|i| i + 1)
}

impl OptimizePlan {
    /// Checks the optimisation sections of a study file (`src` is its text,
    /// for the lines of errors).
    pub(crate) fn from_file(file: &StudyFileSchema, src: &str) -> Result<Self> {
        let model = file.design.resolved().model.unwrap_or(Model::Stewart);
        if file.sweep.is_some() {
            return Err(Error::Invalid {
                field: "sweep".into(),
                value: "(section present)".into(),
                allowed: "no sweep in an optimisation study: its `search` section says what varies"
                    .into(),
                line: find_key_line(src, "sweep"),
            });
        }
        let search = file
            .search
            .as_ref()
            .ok_or_else(|| missing("search", "parameter: [lower, upper] entries"))?;
        let vars = Self::vars(search, model, src)?;
        let objectives = Self::objectives(file, &vars, model, src)?;
        let mut constraints = Vec::new();
        for (i, text) in file.constraints.iter().flatten().enumerate() {
            let at = find_text_line(src, text.trim()).or(find_key_line(src, "constraints"));
            let c = Self::constraint(text, model, &format!("constraints[{i}]"))
                .map_err(|e| e.at_line(at))?;
            constraints.push(c);
        }
        let uses_required = objectives
            .iter()
            .map(|o| o.metric)
            .chain(constraints.iter().map(|c| c.metric))
            .find(|m| m.needs_required());
        if let (Some(m), None) = (uses_required, &file.required_workspace) {
            return Err(Error::Invalid {
                field: "required_workspace".into(),
                value: "(missing)".into(),
                allowed: format!("a required_workspace block, which {} needs", m.name()),
                line: None,
            });
        }
        check_statics_inputs(file, &objectives, &constraints, src)?;
        let range = |m: Metric| metric_range(m, &vars, file);
        for (i, c) in constraints.iter().enumerate() {
            c.check_can_hold(range(c.metric), i, src)?;
        }
        let mut optimizer = file.optimizer.clone().unwrap_or_default();
        optimizer.algorithm = optimizer.check(objectives.len(), vars.len(), src)?;
        let reference = optimizer.reference_point(&objectives, range, src)?;
        let population = optimizer.population_for(optimizer.algorithm, vars.len());
        Ok(Self {
            model,
            vars,
            objectives,
            constraints,
            optimizer,
            population,
            reference,
        })
    }

    /// The `objectives` section: each a known metric once, a design
    /// parameter only when it is searched.
    fn objectives(
        file: &StudyFileSchema,
        vars: &[Var],
        model: Model,
        src: &str,
    ) -> Result<Vec<Objective>> {
        let line = |k: &str| find_key_line(src, k);
        let specs = file
            .objectives
            .as_ref()
            .filter(|o| !o.is_empty())
            .ok_or_else(|| {
                missing(
                    "objectives",
                    "a list of {minimize: metric} / {maximize: metric}",
                )
            })?;
        let mut objectives: Vec<Objective> = Vec::new();
        for (i, o) in specs.iter().enumerate() {
            let (name, maximize, key) = match (&o.minimize, &o.maximize) {
                (Some(n), None) => (n, false, "minimize"),
                (None, Some(n)) => (n, true, "maximize"),
                _ => {
                    return Err(Error::Invalid {
                        field: format!("objectives[{i}]"),
                        value: "(both or neither)".into(),
                        allowed: "exactly one of minimize: metric or maximize: metric".into(),
                        line: line("objectives"),
                    })
                }
            };
            let field = format!("objectives[{i}].{key}");
            let at = find_text_line(src, &format!("{key}: {name}")).or(line("objectives"));
            let metric = Metric::parse(name, model, &field).map_err(|e| e.at_line(at))?;
            let fixed = matches!(metric, Metric::Param(p) if !vars.iter().any(|v| v.name == p));
            let twice = objectives.iter().any(|o| o.metric == metric);
            if fixed || twice {
                return Err(Error::Invalid {
                    field,
                    value: name.clone(),
                    allowed: if fixed {
                        format!(
                            "a searched parameter or another metric: {name} is fixed by the design; add it to `search`"
                        )
                    } else {
                        "each metric in one objective".into()
                    },
                    line: at,
                });
            }
            objectives.push(Objective { metric, maximize });
        }
        Ok(objectives)
    }

    fn vars(search: &serde_yaml::Mapping, model: Model, src: &str) -> Result<Vec<Var>> {
        let mut vars: Vec<Var> = Vec::new();
        for (k, v) in search {
            let key = k.as_str().unwrap_or_default().to_string();
            let field = format!("search.{key}");
            let at = find_key_line(src, &key).or(find_key_line(src, "search"));
            let bad = |value: String, allowed: String| Error::Invalid {
                field: field.clone(),
                value,
                allowed,
                line: at,
            };
            let Some(name) = param_columns(model).iter().find(|p| **p == key) else {
                return Err(bad(
                    key.clone(),
                    format!(
                        "a parameter of this model: {}",
                        param_columns(model).join(", ")
                    ),
                ));
            };
            if vars.iter().any(|x| x.name == *name) {
                return Err(bad(key.clone(), "each parameter once".into()));
            }
            let spec: DomainSpec = serde_yaml::from_value(v.clone()).map_err(|_| {
                bad(
                    serde_yaml::to_string(v)
                        .unwrap_or_default()
                        .trim()
                        .to_string(),
                    "[lower, upper] or {choices: [v1, v2, ...]}".into(),
                )
            })?;
            let domain = match spec {
                DomainSpec::Range([lo, hi]) => {
                    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                        return Err(bad(
                            format!("[{lo}, {hi}]"),
                            "[lower, upper] with finite lower < upper".into(),
                        ));
                    }
                    Domain::Range(lo, hi)
                }
                DomainSpec::Choices { choices } => {
                    if choices.is_empty() || choices.iter().any(|c| !c.is_finite()) {
                        return Err(bad(
                            format!("{choices:?}"),
                            "a non-empty list of finite numbers".into(),
                        ));
                    }
                    Domain::Choices(choices)
                }
            };
            // Every value of the search must be one the parameter may take
            // on its own, or every candidate beyond it is an error.
            if let Some(range) = crate::geometry::ParamRange::of(name) {
                let (ends, shown) = match &domain {
                    Domain::Range(lo, hi) => (vec![*lo, *hi], format!("[{lo}, {hi}]")),
                    Domain::Choices(c) => (
                        c.clone(),
                        format!(
                            "{{choices: [{}]}}",
                            c.iter()
                                .map(|v| v.to_string())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    ),
                };
                if !ends.iter().all(|&v| range.contains(v)) {
                    return Err(bad(
                        shown,
                        format!("values within {name}'s own range, {}", range.text()),
                    ));
                }
            }
            vars.push(Var { name, domain });
        }
        if vars.is_empty() {
            return Err(Error::Invalid {
                field: "search".into(),
                value: "(empty)".into(),
                allowed: "at least one parameter: [lower, upper]".into(),
                line: find_key_line(src, "search"),
            });
        }
        Ok(vars)
    }

    fn constraint(text: &str, model: Model, field: &str) -> Result<Constraint> {
        let t = text.trim();
        let ops = [(">=", true), ("≥", true), ("<=", false), ("≤", false)];
        let Some((pos, op, at_least)) = ops
            .iter()
            .find_map(|(op, ge)| t.find(op).map(|p| (p, *op, *ge)))
        else {
            return Err(Error::invalid(
                field,
                format!("{t:?}"),
                "\"metric >= number\" or \"metric <= number\"",
            ));
        };
        let metric = Metric::parse(&t[..pos], model, field)?;
        let num = t[pos + op.len()..].trim();
        let bound = num
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                Error::invalid(
                    field,
                    format!("{t:?}"),
                    format!("a finite number after {op}, not {num:?}"),
                )
            })?;
        Ok(Constraint {
            metric,
            at_least,
            bound,
            text: t.to_string(),
        })
    }

    /// The design-parameter values of a candidate `u ∈ [0, 1]ⁿ`.
    pub(crate) fn values(&self, u: &[f64]) -> Vec<(&'static str, f64)> {
        self.vars
            .iter()
            .zip(u)
            .map(|(v, &x)| (v.name, v.domain.value(x)))
            .collect()
    }

    /// Whether any objective or constraint uses `m`.
    pub(crate) fn uses(&self, m: Metric) -> bool {
        self.objectives.iter().any(|o| o.metric == m)
            || self.constraints.iter().any(|c| c.metric == m)
    }
}

/// Refuses a statics metric over the required workspace whose inputs the
/// design (its `load` and `actuators` sections) or the required workspace
/// (its `required_twist`) lacks, naming the metric and what it needs.
fn check_statics_inputs(
    file: &StudyFileSchema,
    objectives: &[Objective],
    constraints: &[Constraint],
    src: &str,
) -> Result<()> {
    let used = objectives
        .iter()
        .enumerate()
        .map(|(i, o)| (format!("objectives[{i}]"), o.metric))
        .chain(
            constraints
                .iter()
                .enumerate()
                .map(|(i, c)| (format!("constraints[{i}]"), c.metric)),
        );
    let mut inputs = None;
    for (field, m) in used {
        let Metric::Required(f) = m else { continue };
        let inputs = match &inputs {
            Some(i) => i,
            None => inputs.insert(
                file.design
                    .statics_inputs()
                    .map_err(|e| at_design_key_line(src, e))?,
            ),
        };
        let twist = file
            .required_workspace
            .as_ref()
            .and_then(|r| r.required_twist)
            .map(|t| t.tool_twist());
        if f.available(inputs, twist.is_some()) {
            continue;
        }
        let needs = if f == Figure::StrutSpeedMax {
            "required_workspace.required_twist: {speed_mm_s, rate_deg_s}".to_string()
        } else {
            format!("{} in the design", f.needs())
        };
        return Err(Error::Invalid {
            field,
            value: m.name().into(),
            allowed: format!(
                "a metric whose inputs are given: {} needs {needs}",
                m.name()
            ),
            line: find_text_line(src, m.name()),
        });
    }
    Ok(())
}

fn fmt_bound(v: f64) -> String {
    if v.is_infinite() {
        if v > 0.0 { "∞" } else { "−∞" }.into()
    } else {
        format!("{v}")
    }
}

/// The values a metric can take over the search (used to refuse a
/// constraint that can never hold and to default the hypervolume
/// reference): a parameter's search range or fixed value, the known range
/// of the others.
fn metric_range(m: Metric, vars: &[Var], file: &StudyFileSchema) -> (f64, f64) {
    let base = file.design.resolved();
    let param = |p: &str| -> (f64, f64) {
        match vars.iter().find(|v| v.name == p) {
            Some(v) => v.domain.bounds(),
            None => {
                let x = base.get(p).unwrap_or(f64::NAN);
                (x, x)
            }
        }
    };
    let inf = f64::INFINITY;
    match m {
        Metric::Param(p) => param(p),
        Metric::Volume | Metric::VolumeInner | Metric::MinStrutDistanceRequired => (0.0, inf),
        Metric::Required(_) => (0.0, inf),
        Metric::RequiredCoverage => (0.0, 1.0),
        Metric::ConditionMaxRequired => (1.0, inf),
        Metric::Stroke => {
            let ((a, b), (c, d)) = (param("lmin"), param("lmax"));
            ((c - b).max(0.0), d - a)
        }
        Metric::StrokeRatio => {
            let ((a, b), (c, d)) = (param("lmin"), param("lmax"));
            ((c / b).max(1.0), d / a)
        }
        Metric::Footprint => match base.model {
            // Parametric designs: the base joints lie on the circle r1
            // (model 1); the guideway ends on the circles r11 and r12 (model 2).
            Some(Model::Stewart) if base.base_joints.is_none() => param("r1"),
            Some(Model::Guideway) if base.guideway_start.is_none() => {
                let ((a, b), (c, d)) = (param("r11"), param("r12"));
                (a.max(c), b.max(d))
            }
            _ => (0.0, inf),
        },
    }
}
