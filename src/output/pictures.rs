//! Workspace pictures: sections (Fig. 10), the certified section and
//! solids (Figs. 11–12) of one design, the section tables saved next to
//! them and redrawing from those; and writing one picture as PNG and SVG.
//! The study kinds' own plots (sweeps, tracking errors, optimisation) are
//! drawn by their reports (`study/kinds/*/report.rs`).

use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::plot::{
    write_certified_section, write_failure_section, write_section, CertifiedSection, ImageFormat,
    PlotError, SectionStyle,
};
use super::tables::{read_parquet, write_parquet};
use super::vtk::{
    grid_points, write_ply_points, write_vtk_hexapod, write_vtk_structured_points, HexapodLines,
};
use crate::error::{Error, Result};
use crate::geometry::Design;
use crate::workspace::certify::{BoxClass, Certificate, KeepBoxes};
use crate::workspace::{Grid, Section, SectionBuilder, Slab, WorkspaceSummary};

/// Grids up to this many nodes keep the full level array for the VTK and
/// PLY solids (2 bytes a node); larger grids get the sections only.
pub(crate) const MAX_SOLID_NODES: u64 = 40_000_000;

/// Whether a file named `name` in a pictures folder may be one the
/// pictures write there (`section_*`, `failures_*`, `certified_*`, the
/// solids), so that another output there would be replaced by them.
pub(crate) fn is_picture_name(name: &str) -> bool {
    ["section_", "failures_", "certified_"]
        .iter()
        .any(|p| name.starts_with(p))
        || matches!(name, "workspace.vtk" | "workspace.ply" | "hexapod.vtk")
}

/// Writes one picture as `<stem>.png` and `<stem>.svg` in `dir`, each by
/// `write` (given the path and the format); returns both paths.
pub(crate) fn write_png_and_svg<T>(
    dir: &Path,
    stem: &str,
    write: impl Fn(&Path, ImageFormat) -> Result<T, PlotError>,
) -> Result<Vec<PathBuf>, PlotError> {
    ImageFormat::ALL
        .into_iter()
        .map(|format| {
            let p = dir.join(format!("{stem}.{}", format.extension()));
            write(&p, format)?;
            Ok(p)
        })
        .collect()
}

/// A table error for `path`.
fn table_error(path: &Path) -> impl Fn(PolarsError) -> Error + '_ {
    move |e| Error::Table {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Collects what a design's pictures need while its slabs stream past.
pub(crate) struct WorkspacePictures {
    grid: Grid,
    section: Option<SectionBuilder>,
    axis: char,
    value: f64,
    full: Option<(Vec<i8>, Vec<u8>)>,
    colour: Option<ColourPlane>,
}

/// The section plane's node values of one statics figure, filled slab by
/// slab (`--color-by`).
struct ColourPlane {
    figure: crate::statics::Figure,
    /// Its index among the computed figures.
    index: usize,
    axis: char,
    plane: i64,
    /// The plane's coordinate (the node plane nearest the one asked for).
    plane_value: f64,
    u: Vec<f64>,
    v: Vec<f64>,
    values: Vec<f64>,
    reachable: Vec<bool>,
}

impl WorkspacePictures {
    /// For a grid, the section plane `axis = value` (Fig. 10: x = 0).
    pub(crate) fn new(grid: Grid, axis: char, value: f64) -> Self {
        let full = (grid.len() <= MAX_SOLID_NODES).then(|| {
            let n = grid.len() as usize;
            (vec![-1i8; n], vec![0u8; n])
        });
        Self {
            grid,
            section: SectionBuilder::new(&grid, axis, value),
            axis,
            value,
            full,
            colour: None,
        }
    }

    /// Also colour the section plane by `figure`, number `index` among the
    /// computed figures of the slabs' statics.
    pub(crate) fn color_by(&mut self, figure: crate::statics::Figure, index: usize) {
        let g = &self.grid;
        let Some(plane) = g.plane_index(self.axis, self.value) else {
            return;
        };
        let (ua, va) = match self.axis {
            'x' => ('y', 'z'),
            'y' => ('x', 'z'),
            _ => ('x', 'y'),
        };
        let (Some(ur), Some(vr)) = (g.range(ua), g.range(va)) else {
            return;
        };
        let (u, v) = (g.coords(ur), g.coords(vr));
        let n = u.len() * v.len();
        self.colour = Some(ColourPlane {
            figure,
            index,
            axis: self.axis,
            plane,
            plane_value: plane as f64 * g.step,
            u,
            v,
            values: vec![f64::NAN; n],
            reachable: vec![false; n],
        });
    }

    /// Takes one slab's statics (after [`WorkspacePictures::push`] of the
    /// slab).
    pub(crate) fn push_statics(
        &mut self,
        slab: &Slab,
        st: &crate::workspace::statics_levels::SlabStatics,
    ) {
        let Some(c) = self.colour.as_mut() else {
            return;
        };
        let (_, ny, nz) = self.grid.dims();
        let (iy0, iz0, ix0) = (self.grid.iy.0, self.grid.iz.0, self.grid.ix.0);
        let nv = c.v.len();
        let mut put = |iu: usize, iv: usize, n: usize| {
            c.values[iu * nv + iv] = st.node(n, c.index);
            c.reachable[iu * nv + iv] = slab.levels[n] >= 0;
        };
        match self.axis {
            'x' if slab.ix == c.plane => {
                for j in 0..ny {
                    for k in 0..nz {
                        put(j, k, j * nz + k);
                    }
                }
            }
            'y' => {
                let j = (c.plane - iy0) as usize;
                for k in 0..nz {
                    put((slab.ix - ix0) as usize, k, j * nz + k);
                }
            }
            'z' => {
                let k = (c.plane - iz0) as usize;
                for j in 0..ny {
                    put((slab.ix - ix0) as usize, j, j * nz + k);
                }
            }
            _ => {}
        }
    }

    /// Why the VTK and PLY solids will be missing (the grid has more than
    /// [`MAX_SOLID_NODES`] nodes), or `None` when they will be written.
    pub(crate) fn solids_skipped(&self) -> Option<String> {
        self.full.is_none().then(|| {
            format!(
                "the VTK and PLY solids are not written: the grid has {} nodes, more than {MAX_SOLID_NODES} (use a coarser grid_step for them); the sections are",
                self.grid.len()
            )
        })
    }

    /// Takes one slab.
    pub(crate) fn push(&mut self, slab: &Slab) {
        if let Some(b) = self.section.as_mut() {
            if b.wants(slab.ix) {
                let _ = b.push_slab(slab.ix, &slab.levels, &slab.failures);
            }
        }
        if let Some((l, f)) = self.full.as_mut() {
            let n = slab.levels.len();
            let off = (slab.ix - self.grid.ix.0) as usize * n;
            l[off..off + n].copy_from_slice(&slab.levels);
            f[off..off + n].copy_from_slice(&slab.failures);
        }
    }

    /// Writes the pictures into `dir`: `section_<axis><value>.{png,svg}`,
    /// `failures_<axis><value>.{png,svg}`, `section_<axis><value>.parquet`
    /// (the cells, for redrawing), `workspace.vtk`, `workspace.ply` and
    /// `hexapod.vtk` (the machine at the lowest workspace point). Returns the
    /// files written.
    pub(crate) fn finish(
        self,
        dir: &Path,
        design: &Design,
        summary: &WorkspaceSummary,
        title: &str,
    ) -> Result<Vec<PathBuf>> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io("create", dir, e))?;
        let mut out = Vec::new();
        let tag = format!("{}{}", self.axis, self.value);
        if let Some(section) = self.section.and_then(|b| b.finish().ok()).map(|s| crop(&s)) {
            out.extend(draw_sections(
                dir,
                &tag,
                &section,
                &summary.rings_deg,
                summary.volume,
                title,
            )?);
            let p = dir.join(format!("section_{tag}.parquet"));
            save_section(&p, &section, &summary.rings_deg, summary.volume, title)
                .map_err(table_error(&p))?;
            out.push(p);
        }
        if let Some(c) = &self.colour {
            out.extend(draw_colour(dir, &tag, c, title)?);
        }
        if let Some(cert) = &summary.certificate {
            out.extend(certified_pictures(
                dir, cert, &self.grid, self.axis, self.value, title,
            )?);
        }
        if let Some((levels, failures)) = &self.full {
            let p = dir.join("workspace.vtk");
            write_vtk_structured_points(&p, &self.grid, levels, Some(failures))?;
            out.push(p);
            if let Some((pts, lev)) = grid_points(&self.grid, levels, 0) {
                let p = dir.join("workspace.ply");
                write_ply_points(&p, &pts, &lev)?;
                out.push(p);
            }
        }
        if let Some(lp) = summary.lowest_point {
            let pose = crate::pose::Pose::from_rpy(
                nalgebra::Vector3::new(lp[0], lp[1], lp[2]),
                Default::default(),
            );
            let r = crate::ik::ik(design, &pose);
            let v = |x: &nalgebra::Vector3<f64>| [x.x, x.y, x.z];
            let guideways = match design {
                Design::Guideway(g) => Some(std::array::from_fn(|i| (v(&g.bp[i]), v(&g.bk[i])))),
                Design::Stewart(_) => None,
            };
            let lines = HexapodLines {
                base: r.struts.map(|s| v(&s.base_joint)),
                platform_world: r.struts.map(|s| v(&s.platform_joint)),
                guideways,
            };
            let p = dir.join("hexapod.vtk");
            write_vtk_hexapod(&p, &lines)?;
            out.push(p);
        }
        Ok(out)
    }
}

/// Draws the section coloured by a figure,
/// `section_<axis><value>_<column>.{png,svg}`, cut down to the reachable
/// nodes as [`crop`] does.
fn draw_colour(
    dir: &Path,
    tag: &str,
    c: &ColourPlane,
    title: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    let nv = c.v.len();
    let (mut u0, mut u1, mut v0, mut v1) = (usize::MAX, 0, usize::MAX, 0);
    for (i, _) in c.reachable.iter().enumerate().filter(|(_, r)| **r) {
        let (iu, iv) = (i / nv, i % nv);
        u0 = u0.min(iu);
        u1 = u1.max(iu);
        v0 = v0.min(iv);
        v1 = v1.max(iv);
    }
    let (u0, u1, v0, v1) = if u0 == usize::MAX {
        (0, c.u.len() - 1, 0, nv - 1)
    } else {
        let m = |a: usize, b: usize| ((b - a) / 10).max(3);
        let (mu, mv) = (m(u0, u1), m(v0, v1));
        (
            u0.saturating_sub(mu),
            (u1 + mu).min(c.u.len() - 1),
            v0.saturating_sub(mv),
            (v1 + mv).min(nv - 1),
        )
    };
    let mut values = Vec::new();
    let mut reachable = Vec::new();
    for iu in u0..=u1 {
        for iv in v0..=v1 {
            values.push(c.values[iu * nv + iv]);
            reachable.push(c.reachable[iu * nv + iv]);
        }
    }
    let (ul, vl) = match c.axis {
        'x' => ("y", "z"),
        'y' => ("x", "z"),
        _ => ("x", "y"),
    };
    let section = super::plot::FigureSection {
        axis: c.axis,
        value: c.plane_value,
        u_label: ul.into(),
        v_label: vl.into(),
        u: c.u[u0..=u1].to_vec(),
        v: c.v[v0..=v1].to_vec(),
        values,
        reachable,
    };
    let label = format!("{} ({})", c.figure.label(), c.figure.unit());
    let style = super::plot::FigureStyle {
        title,
        label: &label,
        name: c.figure.key(),
        unit: c.figure.unit(),
        size: super::plot::DEFAULT_SIZE,
    };
    let stem = format!("section_{tag}_{}", c.figure.column());
    write_png_and_svg(dir, &stem, |p, format| {
        super::plot::write_figure_section(p, format, &section, &style)
    })
}

/// Draws the certified section `certified_<axis><value>.{png,svg}` at the
/// top level (ϑmax) from the boxes of `cert` that the node plane of `grid`
/// nearest to `axis = value` cuts (the plane of the section picture; the
/// boxes kept with [`KeepBoxes::plane`] or `All`). Returns the files
/// written; an error when no kept box meets the plane.
pub(crate) fn certified_pictures(
    dir: &Path,
    cert: &Certificate,
    grid: &Grid,
    axis: char,
    value: f64,
    title: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    let stem = format!("certified_{axis}{value}");
    let top = cert.levels.len().saturating_sub(1);
    let Some(section) = certified_section(cert, grid, axis, value, top) else {
        return Err(PlotError::input(
            &dir.join(&stem),
            format!("the certificate keeps no box on the plane {axis} = {value}"),
        ));
    };
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    write_png_and_svg(dir, &stem, |p, format| {
        write_certified_section(p, format, &section, title, None)
    })
}

/// The boxes of `cert` that the node plane of `grid` nearest to
/// `axis = value` cuts, as rectangles in the plane with their class at
/// `level`; `None` when there are none. A plane on a face between boxes
/// takes the boxes above it (below it on the grid's upper face), so the
/// rectangles tile the plane.
pub fn certified_section(
    cert: &Certificate,
    grid: &Grid,
    axis: char,
    value: f64,
    level: usize,
) -> Option<CertifiedSection> {
    let plane = KeepBoxes::plane(grid, axis, value);
    let KeepBoxes::Plane { axis: a, value } = plane else {
        return None;
    };
    let (u, v) = [(1, 2), (0, 2), (0, 1)][a];
    let top = grid.range(axis)?.1 as f64 * grid.step;
    let lv = cert.levels.get(level)?;
    let shown: Vec<usize> = (0..cert.box_list.len())
        .filter(|&n| {
            let b = &cert.box_list[n];
            plane.wants(b) && (value < b.hi[a] || value >= top)
        })
        .collect();
    if shown.is_empty() {
        return None;
    }
    let cells: Vec<_> = shown
        .iter()
        .map(|&n| {
            let b = &cert.box_list[n];
            ([b.lo[u], b.hi[u]], [b.lo[v], b.hi[v]], b.class(level))
        })
        .collect();
    let flat = |poly: &[[f64; 3]]| poly.iter().map(|p| [p[u], p[v]]).collect::<Vec<_>>();
    let mut by_box = std::collections::HashMap::new();
    for c in cert.cut_sections.iter().filter(|c| c.level == level) {
        by_box.insert(c.box_index, (flat(&c.inner), flat(&c.outer)));
    }
    let cuts = shown
        .iter()
        .zip(&cells)
        .map(|(n, c)| {
            if c.2 == BoxClass::Undecided {
                by_box.remove(n)
            } else {
                None
            }
        })
        .collect();
    let name = |i: usize| ["x", "y", "z"][i].to_string();
    Some(CertifiedSection {
        axis,
        value,
        u_label: name(u),
        v_label: name(v),
        cells,
        cuts,
        theta_deg: lv.theta_deg,
        volume_inner: lv.volume_inner,
        volume_outer: lv.volume_outer,
    })
}

/// The section cut down to the reachable cells' bounding box plus a margin
/// (10 % of its size, at least 3 cells), so the workspace fills the picture;
/// unchanged when nothing is reachable.
pub(crate) fn crop(s: &Section) -> Section {
    let nv = s.v.len();
    let (mut u0, mut u1, mut v0, mut v1) = (usize::MAX, 0, usize::MAX, 0);
    for (i, &l) in s.levels.iter().enumerate() {
        if l >= 0 {
            let (iu, iv) = (i / nv, i % nv);
            u0 = u0.min(iu);
            u1 = u1.max(iu);
            v0 = v0.min(iv);
            v1 = v1.max(iv);
        }
    }
    if u0 == usize::MAX {
        return s.clone();
    }
    let m = |a: usize, b: usize| ((b - a) / 10).max(3);
    let (mu, mv) = (m(u0, u1), m(v0, v1));
    let (u0, u1) = (u0.saturating_sub(mu), (u1 + mu).min(s.u.len() - 1));
    let (v0, v1) = (v0.saturating_sub(mv), (v1 + mv).min(nv - 1));
    let mut levels = Vec::new();
    let mut failures = Vec::new();
    for iu in u0..=u1 {
        for iv in v0..=v1 {
            levels.push(s.levels[iu * nv + iv]);
            failures.push(s.failures[iu * nv + iv]);
        }
    }
    Section {
        axis: s.axis,
        value: s.value,
        u_label: s.u_label.clone(),
        v_label: s.v_label.clone(),
        u: s.u[u0..=u1].to_vec(),
        v: s.v[v0..=v1].to_vec(),
        levels,
        failures,
    }
}

/// Draws the level and failure views of a section as PNG and SVG.
pub(crate) fn draw_sections(
    dir: &Path,
    tag: &str,
    section: &Section,
    rings_deg: &[f64],
    volume: f64,
    title: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut style = SectionStyle::new(title, rings_deg, volume);
    let (levels_stem, failures_stem) = (format!("section_{tag}"), format!("failures_{tag}"));
    let mut out = write_png_and_svg(dir, &levels_stem, |p, format| {
        write_section(p, format, section, &style)
    })?;
    style.reach_level = (rings_deg.len() as i8 - 1).max(0);
    out.extend(write_png_and_svg(dir, &failures_stem, |p, format| {
        write_failure_section(p, format, section, &style)
    })?);
    Ok(out)
}

fn save_section(
    path: &Path,
    s: &Section,
    rings: &[f64],
    volume: f64,
    title: &str,
) -> PolarsResult<()> {
    let nv = s.v.len();
    let u: Vec<f64> = (0..s.levels.len()).map(|i| s.u[i / nv]).collect();
    let v: Vec<f64> = (0..s.levels.len()).map(|i| s.v[i % nv]).collect();
    let mut df = DataFrame::new_infer_height(vec![
        Column::new(s.u_label.as_str().into(), u),
        Column::new(s.v_label.as_str().into(), v),
        Column::new(
            "level".into(),
            s.levels.iter().map(|&l| l as i32).collect::<Vec<_>>(),
        ),
        Column::new(
            "first_failure".into(),
            s.failures.iter().map(|&f| f as u32).collect::<Vec<_>>(),
        ),
    ])?;
    let meta = vec![
        ("axis".to_string(), s.axis.to_string()),
        ("value".to_string(), s.value.to_string()),
        (
            "rings_deg".to_string(),
            rings
                .iter()
                .map(|r| r.to_string())
                .collect::<Vec<_>>()
                .join(","),
        ),
        ("volume".to_string(), volume.to_string()),
        ("title".to_string(), title.to_string()),
    ];
    write_parquet(path, &mut df, &meta)
}

/// Reads a section saved by [`WorkspacePictures::finish`] and redraws it.
pub(crate) fn redraw_section(path: &Path) -> Result<Vec<PathBuf>> {
    let (section, rings, volume, title) = read_section(path).map_err(table_error(path))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let tag = format!("{}{}", section.axis, section.value);
    Ok(draw_sections(dir, &tag, &section, &rings, volume, &title)?)
}

/// A section saved by [`WorkspacePictures::finish`], with its rings (ϑ
/// levels, degrees), volume and title (for the report page).
pub(crate) fn read_saved_section(path: &Path) -> Result<(Section, Vec<f64>, f64, String)> {
    read_section(path).map_err(table_error(path))
}

/// A section saved by [`WorkspacePictures::finish`], with its rings, volume
/// and title.
fn read_section(path: &Path) -> PolarsResult<(Section, Vec<f64>, f64, String)> {
    let df = read_parquet(path)?;
    let mut f = std::fs::File::open(path)?;
    let md = ParquetReader::new(&mut f).get_metadata()?.clone();
    let kv: Vec<(String, String)> = md
        .key_value_metadata()
        .clone()
        .unwrap_or_default()
        .into_iter()
        .map(|k| (k.key, k.value.unwrap_or_default()))
        .collect();
    let get = |k: &str| {
        kv.iter()
            .find(|x| x.0 == k)
            .map(|x| x.1.clone())
            .unwrap_or_default()
    };
    let axis = get("axis").chars().next().unwrap_or('x');
    let value: f64 = get("value").parse().unwrap_or(0.0);
    let rings: Vec<f64> = get("rings_deg")
        .split(',')
        .filter_map(|x| x.parse().ok())
        .collect();
    let volume: f64 = get("volume").parse().unwrap_or(f64::NAN);
    let title = get("title");
    let names: Vec<String> = df
        .get_column_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    let ucol: Vec<f64> = df.column(&names[0])?.f64()?.into_no_null_iter().collect();
    let vcol: Vec<f64> = df.column(&names[1])?.f64()?.into_no_null_iter().collect();
    let mut u: Vec<f64> = Vec::new();
    for x in &ucol {
        if u.last() != Some(x) && !u.contains(x) {
            u.push(*x);
        }
    }
    let nv = if u.is_empty() {
        0
    } else {
        ucol.len() / u.len()
    };
    let v: Vec<f64> = vcol[..nv].to_vec();
    let section = Section {
        axis,
        value,
        u_label: names[0].clone(),
        v_label: names[1].clone(),
        u,
        v,
        levels: df
            .column("level")?
            .i32()?
            .into_no_null_iter()
            .map(|l| l as i8)
            .collect(),
        failures: df
            .column("first_failure")?
            .u32()?
            .into_no_null_iter()
            .map(|f| f as u8)
            .collect(),
    };
    Ok((section, rings, volume, title))
}

/// Redraws the workspace sections saved under `pics` (every
/// `pics/*/section_*.parquet`, in name order); returns how many files
/// were written.
pub(crate) fn redraw_sections(pics: &Path) -> crate::Result<usize> {
    use crate::Error;
    let mut n = 0;
    if !pics.is_dir() {
        return Ok(0);
    }
    let list = |d: &Path| -> crate::Result<Vec<PathBuf>> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(d)
            .map_err(|e| Error::io("read", d, e))?
            .filter_map(|e| e.ok())
            .map(|e| e.path())
            .collect();
        v.sort();
        Ok(v)
    };
    for d in list(pics)?.iter().filter(|p| p.is_dir()) {
        for f in list(d)? {
            let is_section = f
                .file_name()
                .and_then(|x| x.to_str())
                .is_some_and(|x| x.starts_with("section_"))
                && f.extension().is_some_and(|e| e == "parquet");
            if is_section {
                n += redraw_section(&f)
                    .map_err(|e| Error::Table {
                        path: f.clone(),
                        message: e.to_string(),
                    })?
                    .len();
            }
        }
    }
    Ok(n)
}
