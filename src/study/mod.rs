//! The YAML schemas of design files and study files, and sweep expansion.
//!
//! A study file (`schema: 1`) says what to evaluate (`kind`), over which
//! designs (a base `design` and a `sweep`), how finely (the `workspace`,
//! `fk_static` or `track` section) and where results go (`output`). Designs
//! are numbered in expansion order (`design_id`): the Cartesian `product`
//! (the last key varies fastest), then the lock-step `zip` lists innermost.
//!
//! The file's YAML is read into `StudyFileSchema` (every section of every
//! kind optional), checked, and kept as a [`StudyFile`] whose kind-specific
//! settings are one [`KindSettings`], made by the kind (see [`kinds`]).

pub(crate) mod design_inputs;
pub(crate) mod design_spec;
pub(crate) mod journal;
pub mod kinds;
pub mod progress;
pub mod reproduce;
pub(crate) mod run_meta;
pub mod runner;
pub mod source;

use serde::{Deserialize, Serialize};

/// The table formats of `output.formats` (defined with the table writers).
pub use crate::output::Format;
pub use design_inputs::{ActuatorsSpec, LoadSpec, UnitsSpec};
pub(crate) use design_spec::{find_key_line, yaml_error};
pub use design_spec::{DesignFile, DesignSpec, JointAxisSpec, Model, SWEEPABLE};
pub use kinds::{KindSettings, StudyKind};

use crate::error::{Error, Result};
use crate::workspace::WorkspaceSettings;

/// The `output` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// Output directory (default `results/<name>`).
    pub dir: Option<String>,
    /// Table formats (default both).
    pub formats: Vec<Format>,
    /// Whether to draw pictures next to the tables.
    pub pictures: bool,
    /// Whether to write the report page (`report.html`) after the tables.
    pub report: bool,
    /// The workspace section plane: `x`, `y` or `z` (default `x`, as Fig. 10).
    pub section_axis: char,
    /// The section plane's coordinate (default 0).
    pub section_value: f64,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            dir: None,
            formats: vec![Format::Parquet, Format::Csv],
            pictures: true,
            report: true,
            section_axis: 'x',
            section_value: 0.0,
        }
    }
}

/// Values of one swept parameter: a list, `{linspace: [a, b, n]}` (inclusive
/// ends, n values) or `{range: [start, stop, step]}` (stop included when hit).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub(crate) enum Values {
    /// Explicit values.
    List(Vec<f64>),
    /// Generated values.
    Gen(Generator),
}

/// A generated list of values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
pub(crate) enum Generator {
    /// `[a, b, n]`: n values from a to b inclusive.
    Linspace([f64; 3]),
    /// `[start, stop, step]`.
    Range([f64; 3]),
}

impl Values {
    /// The values, checked (`key` names them in errors).
    pub(crate) fn expand(&self, key: &str) -> Result<Vec<f64>> {
        let v = match self {
            Values::List(v) => v.clone(),
            Values::Gen(Generator::Linspace([a, b, n])) => {
                if !(n.fract() == 0.0 && *n >= 1.0 && *n <= 1e6) {
                    return Err(Error::invalid(
                        format!("{key}.linspace[2]"),
                        n,
                        "a whole number of values from 1 to 1000000",
                    ));
                }
                let n = *n as usize;
                if n == 1 {
                    vec![*a]
                } else {
                    (0..n)
                        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
                        .collect()
                }
            }
            Values::Gen(Generator::Range([a, b, st])) => {
                if !(st.is_finite() && *st != 0.0 && (b - a) / st >= 0.0 && (b - a) / st <= 1e6) {
                    return Err(Error::invalid(
                        format!("{key}.range[2]"),
                        st,
                        "a step with the sign of stop − start, at most 10⁶ values",
                    ));
                }
                let n = ((b - a) / st + 1e-9).floor() as usize + 1;
                (0..n).map(|i| a + st * i as f64).collect()
            }
        };
        if v.is_empty() {
            return Err(Error::invalid(key, "[]", "at least one value"));
        }
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            return Err(Error::invalid(key, x, "finite numbers"));
        }
        Ok(v)
    }
}

/// The `sweep` section: a Cartesian product and lock-step lists. Keys keep
/// their order from the file.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// Cartesian product (last key fastest).
    #[serde(default)]
    pub product: Option<serde_yaml::Mapping>,
    /// Lock-step lists of equal length (innermost).
    #[serde(default)]
    pub zip: Option<serde_yaml::Mapping>,
}

/// A study file as written: the serde schema of its YAML, every section
/// that any kind reads optional. [`Study::from_yaml`] checks it into a
/// [`StudyFile`], whose kind-specific settings are one [`KindSettings`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StudyFileSchema {
    /// Schema version: 1.
    pub schema: u32,
    /// Study name (default output directory `results/<name>`).
    pub name: String,
    /// What to evaluate.
    pub kind: StudyKind,
    /// The base design.
    pub design: DesignSpec,
    /// Swept parameters.
    #[serde(default)]
    pub sweep: Option<Sweep>,
    /// Workspace settings (kinds `workspace` and `optimize`).
    #[serde(default)]
    pub workspace: Option<WorkspaceSettings>,
    /// Static FK comparison settings (kind `fk_static`).
    #[serde(default)]
    pub fk_static: Option<kinds::fk_static::FkStaticSettings>,
    /// Tracking settings (kind `track`).
    #[serde(default)]
    pub track: Option<kinds::track::TrackSettings>,
    /// The task workspace a design must hold (kinds `workspace` and `optimize`).
    #[serde(default)]
    pub required_workspace: Option<crate::workspace::required::RequiredWorkspace>,
    /// Optimisation: the searched parameters, `name: [lower, upper]` or
    /// `name: {choices: [...]}` (kind `optimize`).
    #[serde(default)]
    pub search: Option<serde_yaml::Mapping>,
    /// Optimisation objectives (kind `optimize`).
    #[serde(default)]
    pub objectives: Option<Vec<kinds::optimize::settings::ObjectiveSpec>>,
    /// Optimisation constraints, `"metric >= number"` (kind `optimize`).
    #[serde(default)]
    pub constraints: Option<Vec<String>>,
    /// Optimiser settings (kind `optimize`).
    #[serde(default)]
    pub optimizer: Option<kinds::optimize::settings::OptimizerSpec>,
    /// Study seed: every derived seed is a function of it and the design id.
    #[serde(default)]
    pub seed: u64,
    /// What to do with a design of the sweep that cannot be built:
    /// `record` (default) or `refuse` (see [`OnInvalidDesign`]).
    #[serde(default)]
    pub on_invalid_design: Option<String>,
    /// Where results go.
    #[serde(default)]
    pub output: OutputSpec,
}

/// What a study does with a design of its sweep whose combination of
/// values cannot be built (`lmin > lmax`, joints on one line, …): the
/// study file's `on_invalid_design`. A swept value outside its own range
/// is refused either way, as is a sweep whose every design is invalid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OnInvalidDesign {
    /// The valid designs run; each invalid one is a row with
    /// `status: error` and the reason, and the run ends with a note.
    #[default]
    Record,
    /// The study is refused before any work, naming the first invalid
    /// design.
    Refuse,
}

impl OnInvalidDesign {
    /// The allowed values, as messages say them.
    const ALLOWED: &'static str = "record (an invalid design of the sweep is a row with status: error) or refuse (an invalid design stops the study before any work)";

    /// The setting of a study file (`None`: the default), checked.
    fn parse(v: Option<&str>, src: &str) -> Result<Self> {
        match v {
            None | Some("record") => Ok(Self::Record),
            Some("refuse") => Ok(Self::Refuse),
            Some(other) => Err(Error::Invalid {
                field: "on_invalid_design".into(),
                value: crate::error::quoted(other),
                allowed: Self::ALLOWED.into(),
                line: find_key_line(src, "on_invalid_design"),
            }),
        }
    }
}

/// Why a design of a sweep cannot be built.
#[derive(Debug, Clone, PartialEq)]
pub struct InvalidDesign {
    /// The field at fault (`lmin`), or `None` when the reason names no
    /// field (an infeasible combination).
    pub field: Option<String>,
    /// The message, without a line (it is the design's, not the file's).
    pub message: String,
}

impl StudyFileSchema {
    /// The optional sections, in file order, and whether each is present.
    fn sections(&self) -> [(&'static str, bool); 8] {
        [
            ("workspace", self.workspace.is_some()),
            ("fk_static", self.fk_static.is_some()),
            ("track", self.track.is_some()),
            ("required_workspace", self.required_workspace.is_some()),
            ("search", self.search.is_some()),
            ("objectives", self.objectives.is_some()),
            ("constraints", self.constraints.is_some()),
            ("optimizer", self.optimizer.is_some()),
        ]
    }
}

/// A checked study file: the sections every kind has, and the
/// kind-specific settings as one [`KindSettings`].
#[derive(Debug, Clone, PartialEq)]
pub struct StudyFile {
    /// Schema version: 1.
    pub schema: u32,
    /// Study name (default output directory `results/<name>`).
    pub name: String,
    /// The base design.
    pub design: DesignSpec,
    /// Swept parameters.
    pub sweep: Option<Sweep>,
    /// What to evaluate, and how: the kind's checked settings.
    pub settings: KindSettings,
    /// Study seed: every derived seed is a function of it and the design id.
    pub seed: u64,
    /// What to do with a design of the sweep that cannot be built.
    pub on_invalid_design: OnInvalidDesign,
    /// Where results go.
    pub output: OutputSpec,
}

impl StudyFile {
    /// What the study evaluates.
    pub(crate) fn kind(&self) -> StudyKind {
        self.settings.kind()
    }
}

/// One design of an expanded study.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignPoint {
    /// Position in expansion order, from 0.
    pub design_id: usize,
    /// The swept values, in sweep order.
    pub values: Vec<(String, f64)>,
    /// The full design spec (base design with the swept values set).
    pub spec: DesignSpec,
    /// Why the design cannot be built, when it cannot (with
    /// `on_invalid_design: record` its row has `status: error`).
    pub invalid: Option<InvalidDesign>,
}

impl DesignPoint {
    /// The design's datasheet inputs: its `units`, `load` and `actuators`
    /// sections with their defaults (checked when the study was loaded;
    /// the sections are not swept, so every design of a study has the
    /// base design's).
    pub fn statics_inputs(&self) -> Result<crate::statics::StaticsInputs> {
        self.spec.statics_inputs()
    }
}

/// A parsed, validated study with its source text.
#[derive(Debug, Clone)]
pub struct Study {
    /// The file.
    pub file: StudyFile,
    /// The verbatim YAML.
    pub source: String,
    /// The designs, in expansion order (an optimisation study: its base design).
    pub designs: Vec<DesignPoint>,
}

fn mapping_entries(
    m: &serde_yaml::Mapping,
    section: &str,
    src: &str,
) -> Result<Vec<(String, Values)>> {
    let mut out = Vec::new();
    for (k, v) in m {
        let key = k
            .as_str()
            .ok_or_else(|| Error::Parse {
                message: format!("sweep.{section}: keys must be parameter names"),
                line: find_key_line(src, section),
            })?
            .to_string();
        let line = find_key_line(src, &key);
        if !SWEEPABLE.contains(&key.as_str()) {
            return Err(Error::Invalid {
                field: format!("sweep.{section}.{key}"),
                value: key.clone(),
                allowed: SWEEPABLE.join(", "),
                line,
            });
        }
        let vals: Values = serde_yaml::from_value(v.clone()).map_err(|_| Error::Invalid {
            field: format!("sweep.{section}.{key}"),
            value: serde_json::to_string(v).unwrap_or_default(),
            allowed: "a list of numbers, {linspace: [start, stop, count]} or {range: [start, stop, step]}"
                .into(),
            line,
        })?;
        out.push((key, vals));
    }
    Ok(out)
}

/// Swept values of one key, in file order.
type KeyValues = Vec<(String, Vec<f64>)>;

/// Attaches the line of the error's field (its last path component) in `src`.
pub(crate) fn at_key_line(src: &str, e: Error) -> Error {
    // The innermost component of the field's path that starts a line:
    // `sweep.product.r2.linspace[2]` → `r2` when the values are inline.
    let l = e.field().and_then(|f| {
        f.split(' ')
            .next()
            .unwrap_or(f)
            .rsplit('.')
            .map(|c| c.split('[').next().unwrap_or(c))
            .find_map(|c| find_key_line(src, c))
    });
    e.at_line(l)
}

/// Attaches the line of a design error's field in a study file: a key of a
/// datasheet section (`load.mass_kg`) where it is inside `design:`, any
/// other field as [`at_key_line`] does.
pub(crate) fn at_design_key_line(src: &str, e: Error) -> Error {
    let l = e
        .field()
        .filter(|f| design_inputs::is_input_field(f))
        .and_then(|f| design_inputs::find_nested_key_line(src, &format!("design.{f}")));
    at_key_line(src, e.at_line(l))
}

/// Attaches the line of an error's field in a study file: a field named by
/// its path from the top (`workspace.statics_twist.speed_mm_s`) at that key
/// inside its `section` block, any other field as [`at_key_line`] does.
fn at_section_key_line(src: &str, section: &str, e: Error) -> Error {
    let l = e
        .field()
        .filter(|f| f.starts_with(&format!("{section}.")))
        .and_then(|f| design_inputs::find_nested_key_line(src, f));
    at_key_line(src, e.at_line(l))
}

/// `schema` and `name`.
fn check_header(file: &StudyFileSchema, src: &str) -> Result<()> {
    if file.schema != 1 {
        return Err(Error::Invalid {
            field: "schema".into(),
            value: file.schema.to_string(),
            allowed: "1".into(),
            line: find_key_line(src, "schema"),
        });
    }
    if file.name.trim().is_empty() || file.name.contains(['/', '\\']) {
        return Err(Error::Invalid {
            field: "name".into(),
            value: format!("{:?}", file.name),
            allowed: "a non-empty name without path separators".into(),
            line: find_key_line(src, "name"),
        });
    }
    OnInvalidDesign::parse(file.on_invalid_design.as_deref(), src)?;
    Ok(())
}

/// The values of every section present, the `output` section, and that
/// only sections the study's kind reads are present.
fn check_sections(file: &StudyFileSchema, src: &str) -> Result<()> {
    let at = |e| at_key_line(src, e);
    if let Some(w) = &file.workspace {
        w.validate()
            .map_err(|e| at_section_key_line(src, "workspace", e))?;
    }
    if let Some(f) = &file.fk_static {
        f.validate().map_err(at)?;
    }
    if let Some(t) = &file.track {
        t.validate().map_err(at)?;
    }
    check_output(&file.output, src)?;
    if let Some(r) = &file.required_workspace {
        r.validate().map_err(at)?;
    }
    for (section, present) in file.sections() {
        if present && !file.kind.sections().contains(&section) {
            let names: Vec<&str> = StudyKind::ALL
                .iter()
                .filter(|k| k.sections().contains(&section))
                .map(|k| k.name())
                .collect();
            return Err(Error::Invalid {
                field: section.into(),
                value: "(section present)".into(),
                allowed: format!(
                    "only with kind: {}; this study is kind: {}",
                    names.join(" or kind: "),
                    file.kind.name()
                ),
                line: find_key_line(src, section),
            });
        }
    }
    Ok(())
}

/// The `output` section.
fn check_output(output: &OutputSpec, src: &str) -> Result<()> {
    if output.formats.is_empty() {
        return Err(Error::Invalid {
            field: "output.formats".into(),
            value: "[]".into(),
            allowed: "one or both of parquet, csv".into(),
            line: find_key_line(src, "formats"),
        });
    }
    if !matches!(output.section_axis, 'x' | 'y' | 'z') {
        return Err(Error::Invalid {
            field: "output.section_axis".into(),
            value: output.section_axis.to_string(),
            allowed: "x, y, z".into(),
            line: find_key_line(src, "section_axis"),
        });
    }
    if !output.section_value.is_finite() {
        return Err(Error::Invalid {
            field: "output.section_value".into(),
            value: output.section_value.to_string(),
            allowed: "a finite number".into(),
            line: find_key_line(src, "section_value"),
        });
    }
    Ok(())
}

/// The swept values: the `product` keys and the `zip` keys, checked.
fn sweep_values(file: &StudyFileSchema, src: &str) -> Result<(KeyValues, KeyValues)> {
    let at = |e| at_key_line(src, e);
    let (product, zip) = match &file.sweep {
        None => (Vec::new(), Vec::new()),
        Some(s) => (
            match &s.product {
                Some(m) => mapping_entries(m, "product", src)?,
                None => Vec::new(),
            },
            match &s.zip {
                Some(m) => mapping_entries(m, "zip", src)?,
                None => Vec::new(),
            },
        ),
    };
    if file.sweep.is_some() && product.is_empty() && zip.is_empty() {
        return Err(Error::Invalid {
            field: "sweep".into(),
            value: "(empty)".into(),
            allowed: "a product and/or zip section with at least one parameter".into(),
            line: find_key_line(src, "sweep"),
        });
    }
    let mut pvals = Vec::new();
    for (k, v) in &product {
        let field = format!("sweep.product.{k}");
        pvals.push((k.clone(), in_range(&field, v.expand(&field)).map_err(at)?));
    }
    let mut zvals = Vec::new();
    for (k, v) in &zip {
        let field = format!("sweep.zip.{k}");
        zvals.push((k.clone(), in_range(&field, v.expand(&field)).map_err(at)?));
    }
    if let Some((k0, v0)) = zvals.first() {
        for (k, v) in &zvals[1..] {
            if v.len() != v0.len() {
                return Err(Error::Invalid {
                    field: format!("sweep.zip.{k}"),
                    value: format!("{} values", v.len()),
                    allowed: format!("{} values, as many as sweep.zip.{k0}", v0.len()),
                    line: find_key_line(src, k),
                });
            }
        }
    }
    let keys: Vec<&String> = pvals
        .iter()
        .map(|p| &p.0)
        .chain(zvals.iter().map(|z| &z.0))
        .collect();
    for (i, k) in keys.iter().enumerate() {
        if keys[..i].contains(k) {
            return Err(Error::Invalid {
                field: format!("sweep.{k}"),
                value: "(swept twice)".into(),
                allowed: "each parameter in one sweep list only".into(),
                line: find_key_line(src, k),
            });
        }
    }
    let total: usize =
        pvals.iter().map(|p| p.1.len()).product::<usize>() * zvals.first().map_or(1, |z| z.1.len());
    if total > 10_000_000 {
        return Err(Error::invalid(
            "sweep",
            format!("{total} designs"),
            "at most 10000000 designs",
        ));
    }
    Ok((pvals, zvals))
}

/// Swept values of the parameter `field` names (`sweep.product.phi_deg`),
/// each in the parameter's own range: a value outside it is a mistake in
/// the sweep, whatever the other values, and is refused.
fn in_range(field: &str, values: Result<Vec<f64>>) -> Result<Vec<f64>> {
    let values = values?;
    let key = field.rsplit('.').next().unwrap_or(field);
    if let Some(range) = crate::geometry::ParamRange::of(key) {
        if let Some(v) = values.iter().find(|v| !range.contains(**v)) {
            return Err(Error::invalid(
                field,
                crate::numbers::number(*v),
                range.text(),
            ));
        }
    }
    Ok(values)
}

/// Every design of a study file's sweep, in expansion order, each checked.
pub(crate) fn sweep_designs(file: &StudyFileSchema, src: &str) -> Result<Vec<DesignPoint>> {
    let (pvals, zvals) = sweep_values(file, src)?;
    expand(file, src, &pvals, &zvals)
}

/// Every design of the sweep, in expansion order, each checked.
fn expand(
    file: &StudyFileSchema,
    src: &str,
    pvals: &KeyValues,
    zvals: &KeyValues,
) -> Result<Vec<DesignPoint>> {
    let at = |e| at_design_key_line(src, e);
    let records = file.kind.records_invalid_designs();
    let refuse = !records
        || OnInvalidDesign::parse(file.on_invalid_design.as_deref(), src)?
            == OnInvalidDesign::Refuse;
    // Why an invalid design stops the study, when the file did not ask.
    let record_why = (!records).then_some(
        "a study of this kind cannot record an invalid design as a row (only kind: workspace can)",
    );
    let total: usize =
        pvals.iter().map(|p| p.1.len()).product::<usize>() * zvals.first().map_or(1, |z| z.1.len());
    let mut designs = Vec::with_capacity(total);
    let mut first_invalid: Option<usize> = None;
    for id in 0..total {
        let mut rem = id;
        let nz = zvals.first().map_or(1, |z| z.1.len());
        let zi = rem % nz;
        rem /= nz;
        let mut values = vec![(String::new(), 0.0); pvals.len()];
        for (slot, (k, v)) in pvals.iter().enumerate().rev() {
            values[slot] = (k.clone(), v[rem % v.len()]);
            rem /= v.len();
        }
        for (k, v) in zvals {
            values.push((k.clone(), v[zi]));
        }
        let mut spec = file.design.clone();
        for (k, v) in &values {
            spec.set(k, *v)?;
        }
        // Validate now: a design that cannot be built is known before any
        // work. An infeasible combination is the design's result (found
        // when it is evaluated); any other error is recorded (or refused).
        // An architecturally singular layout is invalid too (every pose is
        // singular), known from the design alone.
        let built = match spec.build(None) {
            Ok(d) => crate::conditioning::check_architecture(&d),
            Err(Error::Infeasible(_)) => Ok(()),
            Err(e) => Err(e),
        };
        let invalid = match built {
            Ok(()) => None,
            Err(e) => {
                if refuse {
                    return Err(in_design(at(e), id, &values, record_why));
                }
                first_invalid.get_or_insert(id);
                Some(InvalidDesign {
                    field: e.field().map(str::to_string),
                    message: e.to_string(),
                })
            }
        };
        designs.push(DesignPoint {
            design_id: id,
            values,
            spec,
            invalid,
        });
    }
    // A sweep none of whose designs can be built is a mistake in the
    // file, not a result.
    if let Some(d) = first_invalid
        .filter(|_| designs.iter().all(|d| d.invalid.is_some()))
        .map(|id| &designs[id])
    {
        if let Err(e) = d.spec.build(None) {
            // A field the sweep does not set is the base design's mistake.
            let swept = e
                .field()
                .is_some_and(|f| d.values.iter().any(|(k, _)| k == f));
            if !swept {
                return Err(at(e));
            }
            let why = "and at least one design of the sweep that can be built: none can";
            return Err(in_design(at(e), d.design_id, &d.values, Some(why)));
        }
    }
    Ok(designs)
}

/// A design's error as the study file's: the field alone in backticks,
/// the design (its id and swept values) after what is allowed, and `why`
/// the study refuses it when that is not `on_invalid_design: refuse`.
fn in_design(e: Error, id: usize, values: &[(String, f64)], why: Option<&str>) -> Error {
    let desc: Vec<String> = values
        .iter()
        .map(|(k, v)| format!("{k} = {}", crate::numbers::number(*v)))
        .collect();
    match e {
        Error::Invalid {
            field,
            value,
            allowed,
            line,
        } if !desc.is_empty() => Error::Invalid {
            field,
            value,
            allowed: format!(
                "{allowed}; in design {id} of the sweep: {}{}",
                desc.join(", "),
                why.map(|w| format!("; {w}")).unwrap_or_default()
            ),
            line,
        },
        Error::Infeasible(m) if !desc.is_empty() => Error::Infeasible(format!(
            "{m}; in design {id} of the sweep: {}{}",
            desc.join(", "),
            why.map(|w| format!("; {w}")).unwrap_or_default()
        )),
        e => e,
    }
}

impl Study {
    /// Reads and validates a study file (errors name the file and the line).
    pub fn load_file(path: &std::path::Path) -> Result<Self> {
        let text = source::read_source_file(path, "study")?;
        Self::from_yaml(&text).map_err(|e| Error::input(path, e))
    }

    /// Parses and validates a study file's text: schema, keys, sweep, every
    /// expanded design and the evaluation settings, before any work starts.
    pub fn from_yaml(src: &str) -> Result<Self> {
        source::check_nesting(src)?;
        let raw: StudyFileSchema = serde_yaml::from_str(src).map_err(|e| yaml_error(&e, src))?;
        check_header(&raw, src)?;
        check_sections(&raw, src)?;
        let (settings, designs) = KindSettings::load(raw.kind, &raw, src)?;
        let file = StudyFile {
            schema: raw.schema,
            name: raw.name,
            design: raw.design,
            sweep: raw.sweep,
            settings,
            seed: raw.seed,
            on_invalid_design: OnInvalidDesign::parse(raw.on_invalid_design.as_deref(), src)?,
            output: raw.output,
        };
        Ok(Self {
            file,
            source: src.to_string(),
            designs,
        })
    }

    /// The designs of shard `k` of `n` (0-based): those with `design_id % n == k`.
    #[cfg(test)]
    fn shard(&self, k: usize, n: usize) -> Vec<&DesignPoint> {
        self.designs
            .iter()
            .filter(|d| d.design_id % n == k)
            .collect()
    }

    /// The datasheet inputs of the study's designs: the `units`, `load` and
    /// `actuators` sections of its `design`, with their defaults (the same
    /// for every design: the sections are not swept).
    pub fn statics_inputs(&self) -> Result<crate::statics::StaticsInputs> {
        self.file.design.statics_inputs()
    }

    /// The designs among `ids` that cannot be built, grouped by reason (the
    /// field at fault, else the message): `None` when there are none.
    /// `stewart validate` and the end of a run say it.
    pub fn invalid_summary(&self, ids: impl IntoIterator<Item = usize>) -> Option<String> {
        use std::fmt::Write;
        let mut groups: Vec<(String, Vec<usize>, Option<&str>)> = Vec::new();
        let mut n = 0;
        for id in ids {
            let Some(inv) = self.designs.get(id).and_then(|d| d.invalid.as_ref()) else {
                continue;
            };
            n += 1;
            let key = inv
                .field
                .as_ref()
                .map_or_else(|| inv.message.clone(), |f| format!("`{f}`"));
            match groups.iter_mut().find(|g| g.0 == key) {
                Some(g) => g.1.push(id),
                None => groups.push((key, vec![id], inv.field.as_ref().map(|_| &*inv.message))),
            }
        }
        if n == 0 {
            return None;
        }
        let total = self.designs.len();
        let mut s = format!(
            "{n} of {total} designs cannot be built; their rows have status: error (on_invalid_design: refuse stops the study instead):"
        );
        for (key, ids, example) in groups {
            let mut shown: Vec<String> = ids.iter().take(8).map(|i| i.to_string()).collect();
            if ids.len() > 8 {
                shown.push("…".into());
            }
            let _ = write!(
                s,
                "\n  {key}: {} design{} ({})",
                ids.len(),
                if ids.len() == 1 { "" } else { "s" },
                shown.join(", "),
            );
            if let Some(example) = example {
                let _ = write!(s, ", e.g. design {}: {example}", ids[0]);
            }
        }
        Some(s)
    }

    /// Names of the swept parameters, in order.
    pub(crate) fn swept_keys(&self) -> Vec<String> {
        self.designs
            .first()
            .map(|d| d.values.iter().map(|v| v.0.clone()).collect())
            .unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = "schema: 1\nname: t\nkind: workspace\ndesign:\n  preset: table1\n";

    #[test]
    fn product_then_zip_order() {
        let src = format!("{BASE}sweep:\n  product:\n    r2: [20, 25]\n    phi_deg: {{linspace: [10, 50, 3]}}\n  zip:\n    lmin: [45, 50]\n    lmax: [85, 90]\n");
        let s = Study::from_yaml(&src).unwrap();
        assert_eq!(s.designs.len(), 12);
        let d = &s.designs[1];
        assert_eq!(
            d.values,
            vec![
                ("r2".into(), 20.0),
                ("phi_deg".into(), 10.0),
                ("lmin".into(), 50.0),
                ("lmax".into(), 90.0)
            ]
        );
        assert_eq!(s.designs[2].values[1].1, 30.0);
        assert_eq!(s.designs[11].values[0].1, 25.0);
        assert_eq!(
            s.shard(1, 5)
                .iter()
                .map(|d| d.design_id)
                .collect::<Vec<_>>(),
            vec![1, 6, 11]
        );
    }

    #[test]
    fn zip_lengths_must_match() {
        let src = format!("{BASE}sweep:\n  zip:\n    lmin: [45, 50]\n    lmax: [85, 90, 95]\n");
        let e = Study::from_yaml(&src).unwrap_err().to_string();
        assert!(
            e.starts_with("line 9:") && e.contains("`sweep.zip.lmax`") && e.contains("2 values"),
            "{e}"
        );
    }

    #[test]
    fn a_swept_value_out_of_its_range_is_refused_naming_the_key_and_line() {
        let src = format!("{BASE}sweep:\n  product:\n    phi_deg: [30, 150]\n");
        let e = Study::from_yaml(&src).unwrap_err().to_string();
        assert_eq!(
            e,
            "line 8: invalid value for `sweep.product.phi_deg`: 150 (allowed: [0, 120])"
        );
    }

    #[test]
    fn an_invalid_combination_is_recorded_or_refused_naming_the_design() {
        let sweep = "sweep:\n  zip:\n    lmin: [50, 95]\n    lmax: [90, 90]\n";
        let s = Study::from_yaml(&format!("{BASE}{sweep}")).unwrap();
        assert_eq!(s.designs.len(), 2);
        assert_eq!(s.designs[0].invalid, None);
        let inv = s.designs[1].invalid.as_ref().unwrap();
        assert_eq!(inv.field.as_deref(), Some("lmin"));
        assert_eq!(
            inv.message,
            "invalid value for `lmin`: 95 (allowed: lmin ≤ lmax = 90)"
        );
        let e = Study::from_yaml(&format!("{BASE}on_invalid_design: refuse\n{sweep}"))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "line 9: invalid value for `lmin`: 95 (allowed: lmin ≤ lmax = 90; in design 1 of the sweep: lmin = 95, lmax = 90)"
        );
    }
}
