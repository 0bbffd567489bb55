//! `stewart report`: one self-contained HTML page per results directory,
//! built from that directory alone (its tables, `run.json` with the study
//! file, `best.yaml` and the saved section tables), so it works on results
//! written before the page existed.
//!
//! Each study kind decides its sections ([`crate::study::runner::KindReport::page`],
//! in `study/kinds/<kind>/page.rs`): the answer first, then its tables,
//! plots drawn from those tables, the workspace sections and the 3-D view
//! of its designs at their home pose. This module holds what every kind
//! shares: the [`Page`] model, reading a results directory
//! ([`ResultsDir`]), a table as JSON columns ([`PageTable`]), a design's
//! joints for the 3-D view ([`DesignGeometry`]) and the HTML (`html.rs`,
//! with the vendored libraries embedded once per page).
//!
//! Data goes into the page as JSON: numbers as written by serde_json (the
//! shortest text that reads back to the same `f64`), NaN and ±∞ as the
//! strings `"NaN"`, `"inf"`, `"-inf"`, missing values as `null`.

mod html;

use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::Value;

use crate::error::{Error, Result};
use crate::geometry::Design;
use crate::study::kinds::{self, KindVisitor, StudyKindDef};
use crate::study::run_meta::{RunMeta, RUN_FILE};
use crate::study::runner::KindReport;
use crate::study::Study;
use crate::table::{Table, Values};

/// The page's file name in a results directory.
pub const REPORT_FILE: &str = "report.html";

/// The most rows of one table written into a page; a longer table is
/// embedded every k-th row (the page says so and names the full table).
pub const MAX_EMBEDDED_ROWS: usize = 2000;

/// The most designs drawn in a page's 3-D view.
pub const MAX_VIEW_DESIGNS: usize = 200;

/// The table of `stewart reproduce`'s comparison (written next to the
/// paper studies' directories).
pub const PAPER_VS_OURS_TABLE: &str = "paper_vs_ours";

/// A report page: what a kind puts on it.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Page {
    /// The page's title (the study's name).
    pub title: String,
    /// The study kind.
    pub kind: String,
    /// The answer, first on the page.
    pub answer: Answer,
    /// Tables, in page order.
    pub tables: Vec<PageTable>,
    /// Plots drawn from the tables.
    pub plots: Vec<Plot>,
    /// Workspace sections (one per design that has one).
    pub sections: Vec<SectionGrid>,
    /// The 3-D view.
    pub view: Option<View3d>,
    /// Saved pictures of the chosen design that the page cannot draw from
    /// a table (the first-failure map, the certified section, the sections
    /// coloured by a statics figure), embedded as PNG.
    pub pictures: Vec<PagePicture>,
    /// Where each figure's table is: (figure, file).
    pub sources: Vec<(String, String)>,
    /// Notes said on the page (caps, what is missing).
    pub notes: Vec<String>,
    /// Links to other pages (for `reproduce`: each paper study's page).
    pub links: Vec<(String, String)>,
    /// The study file, verbatim.
    #[serde(skip)]
    pub study_yaml: String,
    /// `run.json`, verbatim.
    #[serde(skip)]
    pub run_json: String,
    /// The tool version that wrote the results.
    #[serde(skip)]
    pub results_version: String,
}

/// The answer at the top of a page.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Answer {
    /// One sentence.
    pub headline: String,
    /// The figures behind it: (name with unit, value).
    pub figures: Vec<(String, String)>,
}

/// A table as JSON columns.
#[derive(Debug, Clone, Serialize)]
pub struct PageTable {
    /// Its id on the page (the file stem).
    pub id: String,
    /// Its heading.
    pub title: String,
    /// The file it comes from.
    pub file: String,
    /// Rows in the file.
    pub rows_total: usize,
    /// Every `stride`-th row is embedded (1: all).
    pub stride: usize,
    /// The column whose value names a design of the 3-D view.
    pub key: Option<String>,
    /// The columns.
    pub columns: Vec<PageColumn>,
}

/// One column of a [`PageTable`].
#[derive(Debug, Clone, Serialize)]
pub struct PageColumn {
    /// The column name.
    pub name: String,
    /// Its unit, from the name's suffix or the design's length unit.
    pub unit: Option<String>,
    /// Its values (see the module documentation for NaN, ∞ and missing).
    pub values: Vec<Value>,
}

impl PageTable {
    /// A table's JSON columns, every `stride`-th row where it has more than
    /// [`MAX_EMBEDDED_ROWS`]; `length_unit` is the design's.
    pub fn new(t: &Table, title: &str, file: &str, length_unit: &str) -> Self {
        let n = t.height();
        let stride = n.div_ceil(MAX_EMBEDDED_ROWS).max(1);
        let columns = t
            .columns
            .iter()
            .map(|(name, v)| PageColumn {
                name: name.clone(),
                unit: unit_of(name, length_unit),
                values: json_values(v, stride),
            })
            .collect();
        Self {
            id: t.name.clone(),
            title: title.into(),
            file: file.into(),
            rows_total: n,
            stride,
            key: None,
            columns,
        }
    }

    /// With `key` as the column naming the 3-D view's designs.
    pub fn with_key(mut self, key: &str) -> Self {
        self.key = Some(key.into());
        self
    }

    /// Rows embedded.
    pub fn rows_embedded(&self) -> usize {
        self.columns.first().map_or(0, |c| c.values.len())
    }
}

/// A number as page JSON: finite as a number, NaN and ±∞ as text.
pub fn json_f64(x: f64) -> Value {
    if x.is_nan() {
        Value::from("NaN")
    } else if x.is_infinite() {
        Value::from(if x > 0.0 { "inf" } else { "-inf" })
    } else {
        Value::from(x)
    }
}

fn json_values(v: &Values, stride: usize) -> Vec<Value> {
    fn pick<T: Clone>(v: &[Option<T>], stride: usize, f: impl Fn(T) -> Value) -> Vec<Value> {
        v.iter()
            .step_by(stride)
            .map(|x| x.clone().map_or(Value::Null, &f))
            .collect()
    }
    match v {
        Values::U64(v) => pick(v, stride, Value::from),
        Values::U32(v) => pick(v, stride, Value::from),
        Values::F64(v) => pick(v, stride, json_f64),
        Values::Bool(v) => pick(v, stride, Value::from),
        Values::Str(v) => pick(v, stride, Value::from),
    }
}

/// Columns in the design's length unit (no suffix names them).
const LENGTH_COLUMNS: &[&str] = &[
    "r1",
    "r2",
    "r11",
    "r12",
    "h",
    "d",
    "l",
    "lmin",
    "lmax",
    "l_tool",
    "stroke",
    "lowest_x",
    "lowest_y",
    "lowest_z",
    "x",
    "y",
    "z",
    "err_x",
    "err_y",
    "err_z",
    "max_err_x",
    "max_err_y",
    "max_err_z",
    "position_error",
    "max_position_error",
];

/// The unit of a column from its name: its suffix (`_deg`, `_n`, `_mm_s`,
/// …), else the design's length unit for a length, its cube for a volume.
pub fn unit_of(name: &str, length_unit: &str) -> Option<String> {
    if name.starts_with("volume") {
        return Some(format!("{length_unit}³"));
    }
    if LENGTH_COLUMNS.contains(&name) {
        return Some(length_unit.into());
    }
    if name == "t" || name.ends_with("_seconds") {
        return Some("s".into());
    }
    if matches!(name, "roll" | "pitch" | "yaw") {
        return Some("°".into());
    }
    if name.ends_with("mode_margin") {
        return Some(length_unit.into());
    }
    // The statics metrics of an optimisation, named without a unit
    // (`force_worst_max_required`): the unit of their figure.
    if let Some(base) = name.strip_suffix("_required") {
        let unit = if base.starts_with("force") {
            "N"
        } else if base.starts_with("stiffness_rot") {
            "N·m/µrad"
        } else if base.starts_with("stiffness") {
            "N/µm"
        } else if base.contains("_rot") {
            "µrad"
        } else if base.starts_with("deflection") || base.starts_with("pose_error") {
            "µm"
        } else if base.starts_with("payload") {
            "kg"
        } else if base.starts_with("strut_speed") {
            "mm/s"
        } else {
            return None;
        };
        return Some(unit.into());
    }
    const SUFFIXES: &[(&str, &str)] = &[
        ("_n_m_per_urad", "N·m/µrad"),
        ("_n_per_um", "N/µm"),
        ("_mm_s", "mm/s"),
        ("_deg_s", "°/s"),
        ("_deg", "°"),
        ("_urad", "µrad"),
        ("_um", "µm"),
        ("_kg", "kg"),
        ("_ns", "ns"),
        ("_us", "µs"),
        ("_n", "N"),
        ("_w", "W"),
    ];
    SUFFIXES
        .iter()
        .find(|(s, _)| name.ends_with(s))
        .map(|(_, u)| (*u).to_string())
}

/// A plot drawn from the page's tables: layers of (x, y) from one table
/// each, on shared axes, with a hover read-out.
#[derive(Debug, Clone, Serialize)]
pub struct Plot {
    /// Its id on the page.
    pub id: String,
    /// Its heading.
    pub title: String,
    /// The x axis label (with unit).
    pub x_label: String,
    /// The y axis label (with unit).
    pub y_label: String,
    /// A logarithmic y axis (values ≤ 0 are left out).
    pub log_y: bool,
    /// The layers.
    pub layers: Vec<Layer>,
}

/// One layer of a [`Plot`].
#[derive(Debug, Clone, Serialize)]
pub struct Layer {
    /// The table (its id).
    pub table: String,
    /// The x column.
    pub x: String,
    /// The y column; several: the largest absolute value of them.
    pub y: Vec<String>,
    /// One series per value of this column.
    pub group: Option<String>,
    /// Only rows whose column has this value (`(column, value)`).
    pub filter: Option<(String, Value)>,
    /// The series' label (a group's value is appended).
    pub label: String,
    /// Points (scatter) rather than lines.
    pub points: bool,
    /// The running minimum (`"min"`) or maximum (`"max"`) of y in row order.
    pub running: Option<String>,
    /// Clicking a point shows the design of this column's value.
    pub link: Option<String>,
}

impl Layer {
    /// A line layer of `y` against `x` from `table`.
    pub fn line(table: &str, x: &str, y: &str, label: &str) -> Self {
        Self {
            table: table.into(),
            x: x.into(),
            y: vec![y.into()],
            group: None,
            filter: None,
            label: label.into(),
            points: false,
            running: None,
            link: None,
        }
    }

    /// A point layer.
    pub fn points(table: &str, x: &str, y: &str, label: &str) -> Self {
        Self {
            points: true,
            ..Self::line(table, x, y, label)
        }
    }
}

/// A workspace section as a grid of cells: `levels[i * v.len() + j]` is
/// the node at `(u[i], v[j])`: the index of the largest ϑ level it holds
/// (into `rings_deg`), −1 outside.
#[derive(Debug, Clone, Serialize)]
pub struct SectionGrid {
    /// The design it belongs to (the 3-D view's key).
    pub key: String,
    /// Its heading.
    pub title: String,
    /// The file it comes from.
    pub file: String,
    /// The plane's normal axis (`x`, `y`, `z`).
    pub axis: String,
    /// The plane's coordinate.
    pub value: f64,
    /// The ϑ levels, degrees.
    pub rings_deg: Vec<f64>,
    /// The first in-plane coordinate of the cells' centres, ascending.
    pub u: Vec<f64>,
    /// The second, ascending.
    pub v: Vec<f64>,
    /// The cells' levels.
    pub levels: Vec<i32>,
}

impl SectionGrid {
    /// A section saved with a design's pictures
    /// (`pictures/…/section_*.parquet`).
    pub fn read(path: &Path, key: &str, title: &str, file: &str) -> Result<Self> {
        let (s, rings_deg, _, _) = crate::output::pictures::read_saved_section(path)?;
        Ok(Self {
            key: key.into(),
            title: title.into(),
            file: file.into(),
            axis: s.axis.to_string(),
            value: s.value,
            rings_deg,
            u: s.u,
            v: s.v,
            levels: s.levels.iter().map(|&l| i32::from(l)).collect(),
        })
    }
}

/// A saved picture embedded in the page.
#[derive(Debug, Clone, Serialize)]
pub struct PagePicture {
    /// Its heading.
    pub title: String,
    /// The file it comes from, relative to the results directory.
    pub file: String,
    /// The PNG as a `data:` URI.
    pub data_uri: String,
}

/// The pictures of a design's pictures folder `rel` (relative to the
/// results directory) that the page cannot draw from a table: every
/// `failures_*`, `certified_*` and coloured `section_*_FIGURE` PNG (a
/// `section_*` picture with its own table is drawn from the table), by
/// name; `label` names the design in the headings.
pub fn design_pictures(r: &ResultsDir, rel: &str, label: &str) -> Result<Vec<PagePicture>> {
    let dir = r.file(rel);
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return Ok(Vec::new());
    };
    let mut stems: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.strip_suffix(".png").map(str::to_string)
        })
        .filter(|stem| {
            ["failures_", "certified_", "section_"]
                .iter()
                .any(|p| stem.starts_with(p))
                && !dir.join(format!("{stem}.parquet")).exists()
        })
        .collect();
    stems.sort();
    let mut out = Vec::new();
    for stem in stems {
        let path = dir.join(format!("{stem}.png"));
        let bytes = std::fs::read(&path).map_err(|e| Error::io("read", &path, e))?;
        out.push(PagePicture {
            title: picture_title(&stem, label),
            file: format!("{rel}/{stem}.png"),
            data_uri: format!("data:image/png;base64,{}", base64(&bytes)),
        });
    }
    Ok(out)
}

/// The heading of a saved picture from its file stem.
fn picture_title(stem: &str, label: &str) -> String {
    // `x0`, `z-12.5`: the plane.
    let plane = |tag: &str| {
        let mut c = tag.chars();
        match c.next() {
            Some(a @ ('x' | 'y' | 'z')) => format!("{a} = {}", c.as_str()),
            _ => tag.to_string(),
        }
    };
    if let Some(tag) = stem.strip_prefix("failures_") {
        format!(
            "{label}: the first constraint that fails, section {}",
            plane(tag)
        )
    } else if let Some(tag) = stem.strip_prefix("certified_") {
        format!(
            "{label}: certified section {} (green proven inside, amber undecided, grey proven outside)",
            plane(tag)
        )
    } else if let Some(rest) = stem.strip_prefix("section_") {
        match rest.split_once('_') {
            Some((tag, figure)) => {
                format!("{label}: section {} coloured by {figure}", plane(tag))
            }
            None => format!("{label}: section {}", plane(rest)),
        }
    } else {
        format!("{label}: {stem}")
    }
}

/// Standard base64 (RFC 4648, with padding).
fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ABC[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The 3-D view: designs at their home pose, one shown at a time, and the
/// workspace solid of the design shown first.
#[derive(Debug, Clone, Serialize)]
pub struct View3d {
    /// The designs.
    pub designs: Vec<DesignGeometry>,
    /// The key of the design shown first.
    pub selected: String,
    /// The design length unit.
    pub length_unit: String,
    /// The workspace solid of the design shown first ([`build_page`]
    /// computes it).
    pub solid: Option<WorkspaceSolid>,
}

impl View3d {
    /// The view of `designs` showing the one keyed `selected`.
    pub fn new(designs: Vec<DesignGeometry>, selected: String, length_unit: String) -> Self {
        Self {
            designs,
            selected,
            length_unit,
            solid: None,
        }
    }

    /// The view of `designs` showing the first one (`None` without designs).
    pub fn of_first(designs: Vec<DesignGeometry>, length_unit: String) -> Option<Self> {
        let selected = designs.first()?.key.clone();
        Some(Self::new(designs, selected, length_unit))
    }
}

/// The most grid nodes across the largest side of the grid box of a
/// page's workspace solid: the solid is computed afresh when the page is
/// written, on the study's grid or one whose step is a multiple of the
/// study's, so that it costs a fraction of a second and keeps the page
/// small.
pub const SOLID_NODES_ACROSS: f64 = 64.0;

/// The workspace of one ϑ level of a design as a closed surface
/// ([`crate::workspace::surface`]), computed with the study's workspace
/// settings (every constraint; no certification or statics) on a coarser
/// grid whose nodes are nodes of the study's grid.
#[derive(Debug, Clone, Serialize)]
pub struct WorkspaceSolid {
    /// The design (the 3-D view's key).
    pub key: String,
    /// The level's ϑ, degrees: the study's ϑmax, or the largest level the
    /// coarse grid reaches.
    pub theta_deg: f64,
    /// The step of the solid's grid.
    pub grid_step: f64,
    /// The study's grid step.
    pub study_grid_step: f64,
    /// Whether the settings are the study's (`workspace` and `optimize`
    /// studies) or the defaults (`track`, `fk_static`: they have none).
    pub from_study: bool,
    /// The level's grid count on the solid's grid, `count · step³`.
    pub volume: f64,
    /// Vertex coordinates, x y z per vertex (rounded to a hundredth of the
    /// step or finer).
    pub positions: Vec<f64>,
    /// Triangles, three vertex indices each, counter-clockwise from outside.
    pub triangles: Vec<u32>,
}

/// The workspace solid of `design` keyed `key` with the study's workspace
/// `settings`, on a grid of at most [`SOLID_NODES_ACROSS`] nodes across
/// (the study's step times the smallest integer that gives it);
/// `None` when no level holds a node.
pub fn workspace_solid(
    design: &Design,
    settings: &crate::workspace::WorkspaceSettings,
    from_study: bool,
    key: &str,
) -> Result<Option<WorkspaceSolid>> {
    let mut s = settings.clone();
    s.certify = false;
    s.certify_boxes = false;
    s.statics = false;
    s.statics_twist = None;
    s.color_by = None;
    s.condition = s.max_condition.is_some();
    let study_box = crate::workspace::grid_box(design, &s);
    let (nx, ny, nz) = study_box.dims();
    let across = nx.max(ny).max(nz).saturating_sub(1) as f64 * s.grid_step;
    // A multiple of the study's step, so that the solid's nodes are nodes
    // of the study's grid.
    let k = (across / (SOLID_NODES_ACROSS * s.grid_step))
        .ceil()
        .max(1.0);
    s.grid_step *= k;
    let mut levels: Vec<i8> = Vec::new();
    let summary = crate::workspace::evaluate(
        design,
        &s,
        |slab| {
            levels.extend_from_slice(&slab.levels);
            Ok(())
        },
        |_, _| {},
    )?;
    let Some(level) = (0..summary.counts.len())
        .rev()
        .find(|&k| summary.counts[k] > 0)
    else {
        return Ok(None);
    };
    let Some(surface) =
        crate::workspace::surface::level_surface(&summary.grid, &levels, level as i8)
    else {
        return Ok(None);
    };
    let decimals = (2.0 - s.grid_step.log10().floor()).max(0.0) as i32;
    let q = 10f64.powi(decimals);
    Ok(Some(WorkspaceSolid {
        key: key.into(),
        theta_deg: summary.rings_deg[level],
        grid_step: s.grid_step,
        study_grid_step: settings.grid_step,
        from_study,
        volume: summary.volumes[level],
        positions: surface
            .positions
            .iter()
            .flatten()
            .map(|x| (x * q).round() / q)
            .collect(),
        triangles: surface.triangles.iter().flatten().copied().collect(),
    }))
}

/// A design's joints at its home pose, in the base frame.
#[derive(Debug, Clone, Serialize)]
pub struct DesignGeometry {
    /// Its key (a design or evaluation id, as text).
    pub key: String,
    /// Its label.
    pub label: String,
    /// Base joints (model 2: the sliders at the home pose).
    pub base: Vec<[f64; 3]>,
    /// Platform joints.
    pub platform: Vec<[f64; 3]>,
    /// Model 2: the guideways, from their lower end to their upper end.
    pub guideways: Vec<[[f64; 3]; 2]>,
    /// The tool point.
    pub tool: [f64; 3],
    /// The design itself (for the workspace solid).
    #[serde(skip)]
    pub design: Option<Design>,
}

impl DesignGeometry {
    /// The design's joints at its home pose (inverse kinematics of the
    /// pose, [`crate::ik::ik`]).
    pub fn new(design: &Design, key: &str, label: &str) -> Self {
        let pose = design.home_pose();
        let ik = crate::ik::ik(design, &pose);
        let p = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
        let guideways = match design {
            Design::Guideway(g) => (0..6).map(|i| [p(&g.bp[i]), p(&g.bk[i])]).collect(),
            Design::Stewart(_) => Vec::new(),
        };
        Self {
            key: key.into(),
            label: label.into(),
            base: ik.struts.iter().map(|s| p(&s.base_joint)).collect(),
            platform: ik.struts.iter().map(|s| p(&s.platform_joint)).collect(),
            guideways,
            tool: p(&pose.t),
            design: Some(design.clone()),
        }
    }
}

/// A results directory as a kind's page reads it.
pub struct ResultsDir {
    /// The directory.
    pub dir: PathBuf,
    /// Its `run.json`.
    pub(crate) meta: RunMeta,
    /// `run.json`'s text.
    pub run_json: String,
}

impl ResultsDir {
    /// The table `NAME.parquet`, if the directory has it, else `NAME.csv`
    /// (a study run with `formats: [csv]`; its types read from the text,
    /// [`crate::output::tables::read_csv_table`]).
    pub fn table(&self, name: &str) -> Result<Option<Table>> {
        let path = self.dir.join(format!("{name}.parquet"));
        if path.exists() {
            return crate::output::tables::read_table(&path).map(Some);
        }
        let csv = self.dir.join(format!("{name}.csv"));
        if csv.exists() {
            return crate::output::tables::read_csv_table(&csv).map(Some);
        }
        Ok(None)
    }

    /// A file's path relative to the directory, as the page names it.
    pub fn file(&self, rel: &str) -> PathBuf {
        self.dir.join(rel)
    }
}

/// The design length unit of a study (`mm` unless its design says).
pub fn length_unit(study: &Study) -> String {
    study
        .file
        .design
        .units
        .as_ref()
        .and_then(|u| u.length.clone())
        .unwrap_or_else(|| "mm".into())
}

/// Builds the page of a results directory: a study's (by the kind in its
/// `run.json`) or `stewart reproduce`'s (its `paper_vs_ours` table).
pub fn build_page(dir: &Path) -> Result<Page> {
    struct Build<'a>(&'a ResultsDir);
    impl KindVisitor for Build<'_> {
        type Output = Result<Page>;
        fn visit<K: StudyKindDef>(self, study: &Study, settings: &K::Settings) -> Self::Output {
            K::report(study, settings).page(study, self.0)
        }
    }
    if !dir.is_dir() {
        return Err(Error::input(
            dir,
            "not a results directory (give the directory a study run wrote, with its run.json)",
        ));
    }
    let run_file = dir.join(RUN_FILE);
    if !run_file.exists() {
        if dir.join(format!("{PAPER_VS_OURS_TABLE}.parquet")).exists() {
            return reproduce_page(dir);
        }
        return Err(Error::input(
            dir,
            "not a results directory: it has no run.json (give the directory a study run or stewart reproduce wrote)",
        ));
    }
    let run_json =
        std::fs::read_to_string(&run_file).map_err(|e| Error::io("read", &run_file, e))?;
    let meta = RunMeta::read(dir)?;
    let study = Study::from_yaml(&meta.study_yaml)
        .map_err(|e| Error::input(&run_file, format!("its study: {e}")))?;
    let results = ResultsDir {
        dir: dir.to_path_buf(),
        meta,
        run_json,
    };
    let mut page = kinds::dispatch(&study, Build(&results))?;
    add_solid(&mut page, &study);
    name_csv_files(&mut page, dir);
    page.title = study.file.name.clone();
    page.kind = study.file.kind().name().into();
    page.study_yaml = results.meta.study_yaml.clone();
    page.run_json = results.run_json.clone();
    page.results_version = results.meta.stewart_version.clone();
    if !results.meta.notes.is_empty() {
        page.notes.extend(results.meta.notes.iter().cloned());
    }
    Ok(page)
}

/// The files a page names as `NAME.parquet` that the directory holds only
/// as `NAME.csv` (a study run with `formats: [csv]`), named so.
fn name_csv_files(page: &mut Page, dir: &Path) {
    let csv_only = |file: &str| {
        file.strip_suffix(".parquet")
            .filter(|stem| !dir.join(file).exists() && dir.join(format!("{stem}.csv")).exists())
            .map(|stem| format!("{stem}.csv"))
    };
    for t in &mut page.tables {
        if let Some(csv) = csv_only(&t.file) {
            t.file = csv;
        }
    }
    for (_, files) in &mut page.sources {
        let named: Vec<String> = files
            .split(", ")
            .map(|f| csv_only(f).unwrap_or_else(|| f.to_string()))
            .collect();
        *files = named.join(", ");
    }
}

/// Computes the workspace solid of the view's chosen design with the
/// study's workspace settings (a note when it cannot be had).
fn add_solid(page: &mut Page, study: &Study) {
    let Some(view) = page.view.as_mut() else {
        return;
    };
    let Some(design) = view
        .designs
        .iter()
        .find(|d| d.key == view.selected)
        .and_then(|d| d.design.as_ref())
    else {
        page.notes.push(format!(
            "The 3-D view has no workspace solid: it holds no geometry of the chosen design {}.",
            view.selected
        ));
        return;
    };
    let (settings, from_study) = study.file.settings.workspace();
    match workspace_solid(design, &settings, from_study, &view.selected) {
        Ok(Some(solid)) => view.solid = Some(solid),
        Ok(None) => page.notes.push(
            "The 3-D view has no workspace solid: the chosen design reaches no grid node.".into(),
        ),
        Err(e) => page
            .notes
            .push(format!("The 3-D view has no workspace solid: {e}")),
    }
}

/// The page of `stewart reproduce`'s directory: the paper-vs-ours table
/// first, then a link to each paper study's page.
fn reproduce_page(dir: &Path) -> Result<Page> {
    let path = dir.join(format!("{PAPER_VS_OURS_TABLE}.parquet"));
    let t = crate::output::tables::read_table(&path)?;
    let verdicts = t.texts("verdict").unwrap_or(&[]);
    let agree = verdicts
        .iter()
        .filter(|v| v.as_deref().is_some_and(|v| v.starts_with("agrees")))
        .count();
    let mut page = Page {
        title: "reproduce".into(),
        kind: "reproduce".into(),
        answer: Answer {
            headline: format!(
                "The paper's figures against ours: {} comparisons, {agree} of them agree outright (the others say how they differ)",
                t.height()
            ),
            figures: Vec::new(),
        },
        results_version: env!("CARGO_PKG_VERSION").into(),
        ..Page::default()
    };
    page.tables.push(PageTable::new(
        &t,
        "Paper vs ours",
        &format!("{PAPER_VS_OURS_TABLE}.parquet"),
        "mm",
    ));
    page.sources.push((
        "Paper vs ours".into(),
        format!("{PAPER_VS_OURS_TABLE}.parquet"),
    ));
    let mut subdirs: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| Error::io("read", dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join(RUN_FILE).exists())
        .collect();
    subdirs.sort();
    for s in subdirs {
        let name = s
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        page.links
            .push((name.clone(), format!("{name}/{REPORT_FILE}")));
    }
    Ok(page)
}

/// Writes the page of results directory `dir` into `out` (default
/// `dir/report.html`), atomically; returns the file and its size in bytes.
pub fn write_report(dir: &Path, out: Option<&Path>) -> Result<(PathBuf, usize)> {
    let page = build_page(dir)?;
    let html = html::render(&page)?;
    let path = out.map_or_else(|| dir.join(REPORT_FILE), Path::to_path_buf);
    if path.is_dir() {
        return Err(Error::input(
            &path,
            "is a directory; give --out a file name ending in .html",
        ));
    }
    crate::output::write_atomic(&path, html.as_bytes())
        .map_err(|e| Error::io("write", &path, e))?;
    Ok((path, html.len()))
}

/// A number for the answer: up to 6 significant digits, or an exponent.
pub fn fmt_num(x: f64) -> String {
    if !x.is_finite() {
        return json_f64(x).as_str().unwrap_or("NaN").to_string();
    }
    let a = x.abs();
    if a == 0.0 || (1e-3..1e9).contains(&a) {
        let decimals = (5 - a.log10().floor().max(-3.0) as i32).clamp(0, 8) as usize;
        let s = format!("{x:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.3e}")
    }
}

/// A name with its unit, `name (unit)`.
pub fn with_unit(name: &str, length_unit: &str) -> String {
    match unit_of(name, length_unit) {
        Some(u) => format!("{name} ({u})"),
        None => name.to_string(),
    }
}

/// The geometry of design `design_id` of a study's sweep (`None` when it
/// cannot be built: its row says why).
pub fn study_design_geometry(
    study: &Study,
    design_id: usize,
    label: &str,
) -> Option<DesignGeometry> {
    let d = study.designs.get(design_id)?;
    let design = d.spec.build(None).ok()?;
    Some(DesignGeometry::new(&design, &design_id.to_string(), label))
}

/// The first saved section table of a design's pictures folder
/// (`section_*.parquet`, by name), if any.
pub fn first_section(pictures: &Path) -> Option<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(pictures)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("section_") && n.ends_with(".parquet"))
        })
        .collect();
    found.sort();
    found.into_iter().next()
}

/// The value of a cell as text, for the answer.
pub fn cell_text(t: &Table, column: &str, row: usize) -> Option<String> {
    Some(match t.column(column)? {
        Values::U64(v) => v.get(row)?.map(|x| x.to_string())?,
        Values::U32(v) => v.get(row)?.map(|x| x.to_string())?,
        Values::F64(v) => fmt_num((*v.get(row)?)?),
        Values::Bool(v) => v.get(row)?.map(|x| x.to_string())?,
        Values::Str(v) => v.get(row)?.clone()?,
    })
}

/// The value of a numeric cell.
pub fn cell_f64(t: &Table, column: &str, row: usize) -> Option<f64> {
    match t.column(column)? {
        Values::U64(v) => v.get(row)?.map(|x| x as f64),
        Values::U32(v) => v.get(row)?.map(f64::from),
        Values::F64(v) => *v.get(row)?,
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_from_column_names() {
        let u = |n: &str| unit_of(n, "mm");
        assert_eq!(u("lmax").as_deref(), Some("mm"));
        assert_eq!(u("volume").as_deref(), Some("mm³"));
        assert_eq!(u("roll").as_deref(), Some("°"));
        assert_eq!(u("min_mode_margin").as_deref(), Some("mm"));
        assert_eq!(u("force_worst_max_required").as_deref(), Some("N"));
        assert_eq!(u("force_worst_max_required_n").as_deref(), Some("N"));
        assert_eq!(u("stiffness_rot_min_required").as_deref(), Some("N·m/µrad"));
        assert_eq!(u("stiffness_min_required").as_deref(), Some("N/µm"));
        assert_eq!(
            u("deflection_process_rot_max_required").as_deref(),
            Some("µrad")
        );
        assert_eq!(u("pose_error_max_required").as_deref(), Some("µm"));
        assert_eq!(u("payload_max_required").as_deref(), Some("kg"));
        assert_eq!(u("condition_max_required"), None);
        assert_eq!(u("required_coverage"), None);
    }

    #[test]
    fn numbers_go_into_the_page_exactly_and_non_finite_as_text() {
        let x = 0.1 + 0.2;
        let v = json_f64(x);
        let back: f64 = serde_json::from_str(&v.to_string()).unwrap();
        assert_eq!(back.to_bits(), x.to_bits());
        assert_eq!(json_f64(f64::NAN), Value::from("NaN"));
        assert_eq!(json_f64(f64::INFINITY), Value::from("inf"));
        assert_eq!(json_f64(f64::NEG_INFINITY), Value::from("-inf"));
    }

    #[test]
    fn units_come_from_the_column_names() {
        assert_eq!(unit_of("psi_deg", "mm").as_deref(), Some("°"));
        assert_eq!(unit_of("force_max_n", "mm").as_deref(), Some("N"));
        assert_eq!(
            unit_of("strut_speed_max_mm_s", "mm").as_deref(),
            Some("mm/s")
        );
        assert_eq!(
            unit_of("stiffness_min_n_per_um", "mm").as_deref(),
            Some("N/µm")
        );
        assert_eq!(unit_of("volume_theta_5_deg", "in").as_deref(), Some("in³"));
        assert_eq!(unit_of("lmax", "m").as_deref(), Some("m"));
        assert_eq!(unit_of("status", "mm"), None);
    }

    #[test]
    fn a_long_table_is_embedded_every_kth_row() {
        let mut t = Table::new("t");
        t.col("i", 0..(MAX_EMBEDDED_ROWS as u64 * 3 + 1));
        let p = PageTable::new(&t, "t", "t.parquet", "mm");
        assert_eq!(p.stride, 4);
        assert_eq!(p.rows_embedded(), (3 * MAX_EMBEDDED_ROWS) / 4 + 1);
        assert_eq!(p.columns[0].values[1], Value::from(4u64));
    }

    #[test]
    fn base64_matches_rfc_4648() {
        // RFC 4648 §10's test vectors.
        let cases = [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ];
        for (plain, coded) in cases {
            assert_eq!(base64(plain.as_bytes()), coded);
        }
        assert_eq!(base64(&[0xfb, 0xff, 0xfe]), "+//+");
    }

    #[test]
    fn picture_titles_name_the_plane_and_the_figure() {
        assert_eq!(
            picture_title("section_x0_force_worst_max_n", "design 2"),
            "design 2: section x = 0 coloured by force_worst_max_n"
        );
        assert!(
            picture_title("certified_y-12.5", "d").starts_with("d: certified section y = -12.5 (")
        );
        assert_eq!(
            picture_title("failures_z40", "d"),
            "d: the first constraint that fails, section z = 40"
        );
    }

    #[test]
    fn answer_numbers() {
        assert_eq!(fmt_num(73152.0), "73152");
        assert_eq!(fmt_num(94.70461429243372), "94.7046");
        assert_eq!(fmt_num(2.5e-13), "2.500e-13");
        assert_eq!(fmt_num(0.0), "0");
    }
}
