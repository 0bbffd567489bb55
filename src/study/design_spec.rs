//! The design-file schema (YAML): either hexapod model, from the paper's
//! parameters, from explicit joints, or from a built-in preset.
//!
//! ```yaml
//! model: stewart          # stewart | guideway
//! r1: 50                  # model 1 parameters (paper Table 1) ...
//! r2: 25
//! phi_deg: 30
//! theta_deg: 30
//! lmin: 50
//! lmax: 90
//! psi_deg: 45
//! l_tool: 10
//! ```
//!
//! or explicit joints (`base_joints`, `platform_joints`; model 2:
//! `guideway_start`, `guideway_end`, `platform_joints`, `l`), or
//! `preset: table1 | table2` with any parameter overridden.
//!
//! Any of them may add the datasheet sections `units`, `load` and
//! `actuators` (read and checked by `design_inputs`; see
//! [`DesignSpec::build_with_inputs`]).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::design_inputs::{
    find_nested_key_line, in_section_words, is_input_field, ActuatorsSpec, LoadSpec, UnitsSpec,
};
use crate::error::{Error, Result};
use crate::geometry::{
    Design, GuidewayDesign, GuidewayParams, JointAxis, Joints, RootRule, StewartDesign,
    StewartParams,
};
use crate::statics::StaticsInputs;

/// Hexapod model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Model {
    /// Model 1: variable-length struts.
    Stewart,
    /// Model 2: fixed-length struts on guideways.
    Guideway,
}

/// The `joint_axis` setting as written in a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum JointAxisSpec {
    /// `home-strut` or `vertical`.
    Named(String),
    /// Explicit unit vectors per joint.
    Explicit {
        /// Six base joint axes (base frame).
        base: Vec<[f64; 3]>,
        /// Six platform joint axes (platform frame).
        platform: Vec<[f64; 3]>,
    },
}

/// A design as written in a YAML file (every field optional; validated by
/// [`DesignSpec::build`]).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// `stewart` or `guideway` (implied by a preset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<Model>,
    /// A built-in design to start from: `table1`, `table2` or `track`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// A name for titles and tables.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Model 1: base joint circle radius.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r1: Option<f64>,
    /// Platform joint circle radius (both models).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r2: Option<f64>,
    /// Model 1: angle between the closest base joints, degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi_deg: Option<f64>,
    /// Angle between the closest platform joints, degrees (both models).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_deg: Option<f64>,
    /// Model 1: minimum strut length.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lmin: Option<f64>,
    /// Model 1: maximum strut length.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lmax: Option<f64>,
    /// Joint cone half-angle, degrees (both models; omitted: no joint limit
    /// for explicit designs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub psi_deg: Option<f64>,
    /// Tool point height above the platform joints' centre (both models).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l_tool: Option<f64>,
    /// Model 2: distance between the parallel guideways of a pair.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d: Option<f64>,
    /// Model 2: radius of the lower guideway ends.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r11: Option<f64>,
    /// Model 2: radius of the upper guideway ends.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r12: Option<f64>,
    /// Model 2: height of the upper guideway ends.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub h: Option<f64>,
    /// Model 2: strut length.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l: Option<f64>,
    /// Model 2: azimuth from a guideway pair to the platform pair its +side
    /// strut reaches, degrees (default 60, the zig-zag).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platform_offset_deg: Option<f64>,
    /// Model 1 explicit: six base joints.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_joints: Option<Vec<[f64; 3]>>,
    /// Explicit: six platform joints in the platform frame (origin at the tool point).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platform_joints: Option<Vec<[f64; 3]>>,
    /// Model 2 explicit: guideway start points `B_p` (s = 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guideway_start: Option<Vec<[f64; 3]>>,
    /// Model 2 explicit: guideway end points `B_k` (s = 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guideway_end: Option<Vec<[f64; 3]>>,
    /// Joint axis convention: `home-strut` (default), `vertical`, or explicit vectors.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_axis: Option<JointAxisSpec>,
    /// Model 2: root rule, `low-s` (default) or `high-s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub root: Option<RootRule>,
    /// The length unit of the file (`units: {length: mm}`; default mm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<UnitsSpec>,
    /// The payload and the process loads.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load: Option<LoadSpec>,
    /// The actuators.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuators: Option<ActuatorsSpec>,
}

/// A design file read: its name, its design and its datasheet inputs.
#[derive(Debug, Clone)]
pub struct DesignFile {
    /// The `name` field, else the file name without its extension.
    pub name: String,
    /// The design.
    pub design: Design,
    /// The `units`, `load` and `actuators` sections, checked (defaults
    /// when absent).
    pub inputs: StaticsInputs,
}

const STEWART_ONLY: &[&str] = &["r1", "phi_deg", "lmin", "lmax", "base_joints"];
const GUIDEWAY_ONLY: &[&str] = &[
    "d",
    "r11",
    "r12",
    "h",
    "l",
    "platform_offset_deg",
    "guideway_start",
    "guideway_end",
    "root",
];

/// The numeric design parameters a sweep may set.
pub const SWEEPABLE: &[&str] = &[
    "r1",
    "r2",
    "phi_deg",
    "theta_deg",
    "lmin",
    "lmax",
    "psi_deg",
    "l_tool",
    "d",
    "r11",
    "r12",
    "h",
    "l",
    "platform_offset_deg",
];

/// 1-based line of the first `key:` in a YAML text, if any.
pub(crate) fn find_key_line(src: &str, key: &str) -> Option<usize> {
    src.lines()
        .position(|line| {
            let t = line.trim_start().trim_start_matches("- ");
            t.strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with(':'))
        })
        .map(|i| i + 1)
}

/// Converts a YAML deserialisation error into the library's error, keeping
/// the line.
pub(crate) fn yaml_error(e: &serde_yaml::Error, src: &str) -> Error {
    let mut line = e.location().map(|l| l.line());
    let mut message = e.to_string();
    // The message ends with " at line L column C"; the line goes in front instead.
    if let Some(pos) = message.find(" at line ") {
        message.truncate(pos);
    }
    let alternatives = message.contains("untagged enum");
    let message = crate::error::clipped_message(&in_user_words(&message)).into_owned();
    // The parser places some errors at the start of the enclosing mapping:
    // a duplicated key is reported where its second occurrence is, an
    // invalid value where its key is.
    if let Some(key) = message
        .split_once("duplicate field `")
        .and_then(|(_, r)| r.split('`').next())
    {
        line = nth_key_line(src, key, 2).or(line);
    } else if let Some((path, _)) = message.split_once(": ").filter(|_| alternatives) {
        let last = path.rsplit('.').next().unwrap_or(path);
        let last = last.split('[').next().unwrap_or(last);
        if !last.contains(' ') {
            line = find_key_line(src, last).or(line);
        }
    }
    Error::Parse { message, line }
}

/// 1-based line of the `n`-th `key:` in a YAML text.
fn nth_key_line(src: &str, key: &str, n: usize) -> Option<usize> {
    src.lines()
        .enumerate()
        .filter(|(_, line)| {
            let t = line.trim_start().trim_start_matches("- ");
            t.strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with(':'))
        })
        .nth(n - 1)
        .map(|(i, _)| i + 1)
}

/// What each of the schema's alternatives ("untagged" types) accepts, in
/// the words of the file.
const ALTERNATIVES: [(&str, &str, &str); 3] = [
    (
        "JointAxisSpec",
        "joint_axis",
        "home-strut, vertical, or {base: [six [x, y, z]], platform: [six [x, y, z]]}",
    ),
    (
        "Values",
        "sweep",
        "a list of numbers, {linspace: [start, stop, count]} or {range: [start, stop, step]}",
    ),
    (
        "DomainSpec",
        "search",
        "[lower, upper] or {choices: [v1, v2, ...]}",
    ),
];

/// A parser message with the schema's type names replaced by what they
/// accept: `joint_axis: data did not match any variant of untagged enum
/// JointAxisSpec` → `joint_axis: expected home-strut, vertical, or …`.
pub(crate) fn in_user_words(message: &str) -> String {
    for (ty, key, words) in ALTERNATIVES {
        let tail = format!("data did not match any variant of untagged enum {ty}");
        if let Some(pos) = message.find(&tail) {
            // Without a path in front, the key the type belongs to.
            let path = match &message[..pos] {
                "" => format!("{key}: "),
                p => p.to_string(),
            };
            return format!("{path}expected {words}");
        }
    }
    crate::error::in_plain_words(&in_section_words(message).unwrap_or_else(|| message.to_string()))
}

fn joints(field: &str, v: &Option<Vec<[f64; 3]>>) -> Result<Option<Joints>> {
    match v {
        None => Ok(None),
        Some(v) if v.len() != 6 => Err(Error::invalid(
            field,
            format!("{} joints", v.len()),
            "exactly 6",
        )),
        Some(v) => Ok(Some(std::array::from_fn(|i| {
            Vector3::new(v[i][0], v[i][1], v[i][2])
        }))),
    }
}

/// `slot` and `get` of the numeric parameters, from one list of fields.
macro_rules! numeric_parameters {
    ($($field:ident),* $(,)?) => {
        impl DesignSpec {
            /// The field of a numeric parameter, by name.
            fn slot(&mut self, key: &str) -> Option<&mut Option<f64>> {
                match key {
                    $(stringify!($field) => Some(&mut self.$field),)*
                    _ => None,
                }
            }

            /// Reads a numeric parameter by name.
            pub(crate) fn get(&self, key: &str) -> Option<f64> {
                match key {
                    $(stringify!($field) => self.$field,)*
                    _ => None,
                }
            }
        }
    };
}

numeric_parameters! {
    r1, r2, phi_deg, theta_deg, lmin, lmax, psi_deg, l_tool,
    d, r11, r12, h, l, platform_offset_deg
}

impl DesignSpec {
    /// Parses a design file's text. Errors carry the line.
    pub fn from_yaml(src: &str) -> Result<Self> {
        super::source::check_nesting(src)?;
        serde_yaml::from_str(src).map_err(|e| yaml_error(&e, src))
    }

    /// The spec of a built-in preset (`table1`, `table2`, `table2-beta105`,
    /// `track`).
    pub fn preset(name: &str) -> Result<Self> {
        let mut s = Self {
            preset: Some(name.to_string()),
            ..Default::default()
        };
        s.apply_preset()?;
        Ok(s)
    }

    /// This spec with the fields its preset implies filled in (fields
    /// already set win); unchanged when there is no valid preset.
    pub(crate) fn resolved(&self) -> Self {
        let mut s = self.clone();
        match s.apply_preset() {
            Ok(()) => s,
            Err(_) => self.clone(),
        }
    }

    /// Fills the fields a preset implies (fields already set win).
    fn apply_preset(&mut self) -> Result<()> {
        let Some(p) = self.preset.clone() else {
            return Ok(());
        };
        let stewart = |t: &StewartParams| {
            [
                t.r1,
                t.r2,
                t.phi_deg,
                t.theta_deg,
                t.lmin,
                t.lmax,
                t.psi_deg,
                t.l_tool,
            ]
            .to_vec()
        };
        let (model, values) = match p.as_str() {
            "table1" => (Model::Stewart, stewart(&StewartParams::table1())),
            "track" => (Model::Stewart, stewart(&crate::track::TRACKING_DESIGN)),
            "table2" | "table2-beta105" => {
                if p == "table2-beta105" {
                    // The layout that reaches the published figure: each
                    // platform pair turned to β = 105° (see docs/workspace.md, Table 2).
                    self.platform_offset_deg.get_or_insert(120.0);
                }
                let t = GuidewayParams::table2();
                let v = [
                    t.d,
                    t.r11,
                    t.r12,
                    t.h,
                    t.r2,
                    t.l,
                    t.theta_deg,
                    t.psi_deg,
                    t.l_tool,
                ];
                (Model::Guideway, v.to_vec())
            }
            other => {
                return Err(Error::invalid(
                    "preset",
                    other,
                    "table1, table2, table2-beta105, track",
                ))
            }
        };
        if let Some(m) = self.model.filter(|m| *m != model) {
            return Err(Error::invalid(
                "model",
                model_name(m),
                format!("{} for preset {p}", model_name(model)),
            ));
        }
        self.model = Some(model);
        self.name.get_or_insert_with(|| p.clone());
        for (k, v) in param_columns(model).iter().zip(values) {
            if let Some(slot) = self.slot(k) {
                slot.get_or_insert(v);
            }
        }
        Ok(())
    }

    /// Sets a numeric parameter by name (used by sweeps).
    pub(crate) fn set(&mut self, key: &str, v: f64) -> Result<()> {
        let slot = self
            .slot(key)
            .ok_or_else(|| Error::invalid("sweep key", key, SWEEPABLE.join(", ")))?;
        *slot = Some(v);
        Ok(())
    }

    /// Builds and validates the design. `src`, when given, is the file text,
    /// used to attach line numbers to errors. The `units`, `load` and
    /// `actuators` sections are checked too (see
    /// [`DesignSpec::build_with_inputs`]).
    pub fn build(&self, src: Option<&str>) -> Result<Design> {
        self.build_with_inputs(src).map(|(design, _)| design)
    }

    /// Builds and validates the design and its datasheet inputs (the
    /// `units`, `load` and `actuators` sections; defaults when absent).
    /// `src`, when given, is the file text, used to attach line numbers to
    /// errors (of a nested key such as `load.mass_kg`, the line of
    /// `mass_kg` inside `load`). A bad value of the sections is an error
    /// even when the geometry is infeasible.
    pub fn build_with_inputs(&self, src: Option<&str>) -> Result<(Design, StaticsInputs)> {
        let line_of = |field: &str| {
            if is_input_field(field) {
                return src.and_then(|s| find_nested_key_line(s, field));
            }
            let root = field.split(['[', '.']).next().unwrap_or(field);
            src.and_then(|s| find_key_line(s, root))
        };
        self.build_inner().map_err(|e| {
            let l = e.field().and_then(line_of);
            e.at_line(l)
        })
    }

    /// The datasheet inputs of the design: its `units`, `load` and
    /// `actuators` sections, checked (after its preset, which gives the
    /// model), with their defaults. Errors name the field as written
    /// (`load.mass_kg`) but carry no line; [`DesignSpec::build_with_inputs`]
    /// gives both with the lines.
    pub fn statics_inputs(&self) -> Result<StaticsInputs> {
        let mut s = self.clone();
        s.apply_preset()?;
        s.inputs_of(s.model)
    }

    /// The datasheet sections of this (preset-resolved) spec, checked.
    fn inputs_of(&self, model: Option<Model>) -> Result<StaticsInputs> {
        super::design_inputs::statics_inputs(
            self.units.as_ref(),
            self.load.as_ref(),
            self.actuators.as_ref(),
            model,
        )
    }

    fn build_inner(&self) -> Result<(Design, StaticsInputs)> {
        let mut s = self.clone();
        s.apply_preset()?;
        let model = s.model.ok_or_else(|| {
            Error::invalid("model", "(missing)", "stewart, guideway (or a preset)")
        })?;
        s.check_keys_of(model)?;
        let axis = s.joint_axis()?;
        let design = match model {
            Model::Stewart => s.build_stewart(axis),
            Model::Guideway => s.build_guideway(axis),
        };
        // A bad value comes first, then the datasheet sections: an
        // infeasible geometry is a design's result, their bad values are not.
        let design = match design {
            Err(Error::Infeasible(why)) => Err(Error::Infeasible(why)),
            Err(e) => return Err(e),
            Ok(d) => Ok(d),
        };
        let inputs = s.inputs_of(Some(model))?;
        Ok((design?, inputs))
    }

    /// No key of the other model is set, and every number is finite.
    fn check_keys_of(&self, model: Model) -> Result<()> {
        let foreign = match model {
            Model::Stewart => GUIDEWAY_ONLY,
            Model::Guideway => STEWART_ONLY,
        };
        for &k in foreign {
            let set = match k {
                "base_joints" => self.base_joints.is_some(),
                "guideway_start" => self.guideway_start.is_some(),
                "guideway_end" => self.guideway_end.is_some(),
                "root" => self.root.is_some(),
                _ => self.get(k).is_some(),
            };
            if set {
                let other = if model == Model::Stewart {
                    "guideway"
                } else {
                    "stewart"
                };
                return Err(Error::invalid(
                    k,
                    "(set)",
                    format!(
                        "only with model {other}; this design is model {}",
                        model_name(model)
                    ),
                ));
            }
        }
        for &k in SWEEPABLE {
            if let Some(v) = self.get(k) {
                if !v.is_finite() {
                    return Err(Error::invalid(k, v, "a finite number"));
                }
            }
        }
        Ok(())
    }

    /// The joint-axis convention.
    fn joint_axis(&self) -> Result<JointAxis> {
        Ok(match &self.joint_axis {
            None => JointAxis::HomeStrut,
            Some(JointAxisSpec::Named(n)) => match n.as_str() {
                "home-strut" => JointAxis::HomeStrut,
                "vertical" => JointAxis::Vertical,
                other => {
                    return Err(Error::invalid(
                        "joint_axis",
                        other,
                        "home-strut, vertical, or {base: [[x,y,z] ×6], platform: [[x,y,z] ×6]}",
                    ))
                }
            },
            Some(JointAxisSpec::Explicit { base, platform }) => JointAxis::Explicit {
                base: joints("joint_axis.base", &Some(base.clone()))?.expect("some"),
                platform: joints("joint_axis.platform", &Some(platform.clone()))?.expect("some"),
            },
        })
    }

    /// The values of `keys`, each required (an error names the first missing one).
    fn required<const N: usize>(&self, keys: [&str; N]) -> Result<[f64; N]> {
        let mut out = [0.0; N];
        for (o, k) in out.iter_mut().zip(keys) {
            *o = need(k, self.get(k))?;
        }
        Ok(out)
    }

    /// Fails for each of `keys` that is set (`why` says what excludes it).
    fn refuse_set(&self, keys: &[&str], why: &str) -> Result<()> {
        match keys.iter().find(|k| self.get(k).is_some()) {
            Some(k) => Err(Error::invalid(*k, "(set)", why)),
            None => Ok(()),
        }
    }

    /// Model 1, from explicit joints or from the paper's parameters.
    fn build_stewart(&self, axis: JointAxis) -> Result<Design> {
        let s = self;
        if let Some(base) = joints("base_joints", &s.base_joints)? {
            s.refuse_set(
                &["r1", "r2", "phi_deg", "theta_deg", "l_tool"],
                "not with explicit base_joints/platform_joints",
            )?;
            let platform = joints("platform_joints", &s.platform_joints)?
                .ok_or_else(|| Error::invalid("platform_joints", "(missing)", SIX_POINTS))?;
            let d = StewartDesign::from_joints(
                base,
                platform,
                need("lmin", s.lmin)?,
                need("lmax", s.lmax)?,
                s.psi_deg,
                axis,
            )?;
            return Ok(Design::Stewart(d));
        }
        if s.platform_joints.is_some() {
            return Err(Error::invalid("base_joints", "(missing)", SIX_POINTS));
        }
        let keys = param_columns(Model::Stewart);
        let [r1, r2, phi_deg, theta_deg, lmin, lmax, psi_deg, l_tool] =
            s.required(<[&str; 8]>::try_from(keys).expect("eight model-1 parameters"))?;
        let p = StewartParams {
            r1,
            r2,
            phi_deg,
            theta_deg,
            lmin,
            lmax,
            psi_deg,
            l_tool,
        };
        Ok(Design::Stewart(StewartDesign::from_params(&p, axis)?))
    }

    /// Model 2, from explicit guideways or from the paper's parameters.
    fn build_guideway(&self, axis: JointAxis) -> Result<Design> {
        let s = self;
        let root = s.root.unwrap_or_default();
        if let Some(bp) = joints("guideway_start", &s.guideway_start)? {
            s.refuse_set(
                &[
                    "d",
                    "r11",
                    "r12",
                    "h",
                    "r2",
                    "theta_deg",
                    "l_tool",
                    "platform_offset_deg",
                ],
                "not with explicit guideways",
            )?;
            let bk = joints("guideway_end", &s.guideway_end)?
                .ok_or_else(|| Error::invalid("guideway_end", "(missing)", SIX_POINTS))?;
            let platform = joints("platform_joints", &s.platform_joints)?
                .ok_or_else(|| Error::invalid("platform_joints", "(missing)", SIX_POINTS))?;
            let d = GuidewayDesign::from_joints(
                bp,
                bk,
                platform,
                need("l", s.l)?,
                s.psi_deg,
                root,
                axis,
            )?;
            return Ok(Design::Guideway(d));
        }
        if s.guideway_end.is_some() || s.platform_joints.is_some() {
            return Err(Error::invalid("guideway_start", "(missing)", SIX_POINTS));
        }
        let keys = param_columns(Model::Guideway);
        let [d, r11, r12, h, r2, l, theta_deg, psi_deg, l_tool] = s.required(
            <[&str; 9]>::try_from(&keys[..9]).expect("nine required guideway parameters"),
        )?;
        let p = GuidewayParams {
            d,
            r11,
            r12,
            h,
            r2,
            l,
            theta_deg,
            psi_deg,
            l_tool,
            platform_offset_deg: s.platform_offset_deg.unwrap_or(60.0),
        };
        Ok(Design::Guideway(GuidewayDesign::from_params(
            &p, root, axis,
        )?))
    }

    /// A design file's name and design: the `name` field, else the file
    /// name without its extension. Errors name the file (and the line).
    pub fn load_file(path: &std::path::Path) -> Result<(String, Design)> {
        let f = Self::load_file_with_inputs(path)?;
        Ok((f.name, f.design))
    }

    /// A design file's name, design and datasheet inputs (see
    /// [`DesignSpec::build_with_inputs`]). Errors name the file (and the
    /// line).
    pub fn load_file_with_inputs(path: &std::path::Path) -> Result<DesignFile> {
        let text = super::source::read_source_file(path, "design")?;
        let spec = Self::from_yaml(&text).map_err(|e| Error::input(path, e))?;
        let (design, inputs) = spec
            .build_with_inputs(Some(&text))
            .map_err(|e| Error::input(path, e))?;
        let name = spec.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("design")
                .to_string()
        });
        Ok(DesignFile {
            name,
            design,
            inputs,
        })
    }

    /// A display name: the `name` field, else the preset, else the model.
    pub fn display_name(&self) -> String {
        self.name
            .clone()
            .or_else(|| self.preset.clone())
            .unwrap_or_else(|| self.model.map(model_name).unwrap_or("design").to_string())
    }
}

/// The parameters of each model, in table order (the columns of the
/// `designs` table): model 1's are the
/// first eight sweepable keys (`r1` … `l_tool`), in the paper's order.
pub(crate) fn param_columns(model: Model) -> &'static [&'static str] {
    match model {
        Model::Stewart => &SWEEPABLE[..8],
        Model::Guideway => &[
            "d",
            "r11",
            "r12",
            "h",
            "r2",
            "l",
            "theta_deg",
            "psi_deg",
            "l_tool",
            "platform_offset_deg",
        ],
    }
}

/// The values of a resolved spec's [`param_columns`], in order, with the
/// defaults a build applies (`platform_offset_deg` 60° for a parametric
/// model 2); `None` where a design gives no such parameter.
pub(crate) fn param_values(filled: &DesignSpec, model: Model) -> Vec<Option<f64>> {
    param_columns(model)
        .iter()
        .map(|k| match (*k, filled.get(k)) {
            ("platform_offset_deg", None) if filled.guideway_start.is_none() => Some(60.0),
            (_, v) => v,
        })
        .collect()
}

/// What an explicit joint list must hold.
const SIX_POINTS: &str = "six [x, y, z] points";

/// A required number, or an error naming it.
fn need(k: &str, v: Option<f64>) -> Result<f64> {
    v.ok_or_else(|| Error::invalid(k, "(missing)", "a number (required for this design)"))
}

fn model_name(m: Model) -> &'static str {
    match m {
        Model::Stewart => "stewart",
        Model::Guideway => "guideway",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_key_names_key_and_line() {
        let e = DesignSpec::from_yaml("model: stewart\nr1: 50\nfoo: 3\n").unwrap_err();
        let s = e.to_string();
        assert!(s.contains("foo") && s.starts_with("line 3"), "{s}");
    }

    #[test]
    fn bad_value_names_field_value_range_and_line() {
        let src = "model: stewart\nr1: 50\nr2: 25\nphi_deg: 130\ntheta_deg: 30\nlmin: 50\nlmax: 90\npsi_deg: 45\nl_tool: 10\n";
        let e = DesignSpec::from_yaml(src)
            .unwrap()
            .build(Some(src))
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "line 4: invalid value for `phi_deg`: 130 (allowed: [0, 120])"
        );
    }

    #[test]
    fn presets_build() {
        for p in ["table1", "table2", "table2-beta105"] {
            DesignSpec::preset(p).unwrap().build(None).unwrap();
        }
    }

    const INPUTS: &str = "preset: table1\nunits: {length: m}\nload:\n  mass_kg: 20\n  com: [0, 0, 15]\n  inertia_kg_m2: [[0.2, 0, 0], [0, 0.2, 0], [0, 0, 0.3]]\n  force_n: 100\n  moment_n_m: 5\nactuators:\n  stiffness_n_per_um: 50\n  max_force_n: 500\n  max_speed_mm_s: 50\n  resolution_um: 0.5\n";

    #[test]
    fn datasheet_sections_round_trip() {
        let spec = DesignSpec::from_yaml(INPUTS).unwrap();
        let text = serde_yaml::to_string(&spec).unwrap();
        assert!(
            text.contains("units:") && text.contains("load:") && text.contains("actuators:"),
            "{text}"
        );
        let back = DesignSpec::from_yaml(&text).unwrap();
        assert_eq!(back, spec);
        assert_eq!(
            back.statics_inputs().unwrap(),
            spec.statics_inputs().unwrap()
        );
        // What an optimisation writes as best.yaml: the resolved spec keeps them.
        let resolved = DesignSpec::from_yaml(&serde_yaml::to_string(&spec.resolved()).unwrap());
        assert_eq!(resolved.unwrap().load, spec.load);
    }

    #[test]
    fn datasheet_sections_read_as_written() {
        let spec = DesignSpec::from_yaml(INPUTS).unwrap();
        let (_, i) = spec.build_with_inputs(Some(INPUTS)).unwrap();
        assert_eq!(i.unit, crate::statics::LengthUnit::M);
        let l = i.load.unwrap();
        assert_eq!(l.mass_kg, 20.0);
        assert_eq!(l.com, Vector3::new(0.0, 0.0, 15.0));
        assert_eq!(l.inertia_kg_m2.unwrap()[(2, 2)], 0.3);
        assert_eq!(l.gravity_m_s2, Vector3::new(0.0, 0.0, -9.81));
        assert_eq!((l.force_n, l.moment_n_m), (100.0, 5.0));
        let a = i.actuators;
        assert_eq!(a.stiffness_n_per_um, Some(50.0));
        assert_eq!(a.ea_n, None);
        assert_eq!(a.max_force_n, Some(500.0));
        assert_eq!(a.max_speed_mm_s, Some(50.0));
        assert_eq!(a.resolution_um, Some(0.5));
    }

    #[test]
    fn absent_sections_are_the_defaults_and_not_written() {
        let spec = DesignSpec::preset("table1").unwrap();
        assert_eq!(
            spec.statics_inputs().unwrap(),
            crate::statics::StaticsInputs::default()
        );
        let text = serde_yaml::to_string(&spec).unwrap();
        assert!(!text.contains("units") && !text.contains("load") && !text.contains("actuators"));
        // A load section of defaults: no payload, gravity down, no process loads.
        let src = "preset: table1\nload: {}\nactuators: {}\nunits: {}\n";
        let i = DesignSpec::from_yaml(src)
            .unwrap()
            .statics_inputs()
            .unwrap();
        assert_eq!(i.load, Some(crate::statics::Load::default()));
        assert_eq!(i.actuators, crate::statics::Actuators::default());
        assert_eq!(i.unit, crate::statics::LengthUnit::Mm);
    }

    #[test]
    fn datasheet_errors_name_the_nested_key_and_its_line() {
        let src = "preset: table1\nload:\n  com: [0, 0, 1]\n  mass_kg: -2\n";
        let e = DesignSpec::from_yaml(src)
            .unwrap()
            .build(Some(src))
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "line 4: invalid value for `load.mass_kg`: -2 (allowed: a finite number ≥ 0)"
        );
        // Model 1 takes one of the two stiffnesses; model 2 both.
        let both = "actuators: {stiffness_n_per_um: 50, ea_n: 2.0e7}\n";
        let e = DesignSpec::from_yaml(&format!("preset: table1\n{both}"))
            .unwrap()
            .statics_inputs()
            .unwrap_err();
        assert!(e.to_string().contains("one of"), "{e}");
        DesignSpec::from_yaml(&format!("preset: table2\n{both}"))
            .unwrap()
            .statics_inputs()
            .unwrap();
    }

    #[test]
    fn bad_sections_fail_even_when_the_geometry_is_infeasible() {
        // r2 = 200: the mid-stroke struts cannot span the offset to the base
        // joints at the home pose; the mass is still checked.
        let far = DesignSpec::from_yaml("preset: table1\nr2: 200\n").unwrap();
        assert!(matches!(far.build(None), Err(Error::Infeasible(_))));
        let spec = DesignSpec::from_yaml("preset: table1\nr2: 200\nload: {mass_kg: .nan}\n");
        let e = spec.unwrap().build(None).unwrap_err();
        assert_eq!(e.field(), Some("load.mass_kg"));
    }
}
