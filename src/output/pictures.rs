//! Pictures next to the tables: workspace sections (Fig. 10) and solids
//! (Figs. 11–12) per design, sweep plots per study, tracking error plots
//! (Figs. 2–5) per run; and redrawing them from the saved tables.

use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::plot::{
    write_certified_section, write_error_plot, write_failure_section, write_line_plot,
    write_section, write_sweep_plot, CertifiedSection, ImageFormat, PlotError, SectionStyle,
    DEFAULT_SIZE,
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

/// Writes one picture as `<stem>.png` and `<stem>.svg` in `dir`, each by
/// `write` (given the path and the format); returns both paths.
fn write_png_and_svg<T>(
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
pub struct WorkspacePictures {
    grid: Grid,
    section: Option<SectionBuilder>,
    axis: char,
    value: f64,
    full: Option<(Vec<i8>, Vec<u8>)>,
}

impl WorkspacePictures {
    /// For a grid, the section plane `axis = value` (Fig. 10: x = 0).
    pub fn new(grid: Grid, axis: char, value: f64) -> Self {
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
        }
    }

    /// Why the VTK and PLY solids will be missing (the grid has more than
    /// [`MAX_SOLID_NODES`] nodes), or `None` when they will be written.
    pub fn solids_skipped(&self) -> Option<String> {
        self.full.is_none().then(|| {
            format!(
                "the VTK and PLY solids are not written: the grid has {} nodes, more than {MAX_SOLID_NODES} (use a coarser grid_step for them); the sections are",
                self.grid.len()
            )
        })
    }

    /// Takes one slab.
    pub fn push(&mut self, slab: &Slab) {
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
    pub fn finish(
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

/// Draws the certified section `certified_<axis><value>.{png,svg}` at the
/// top level (ϑmax) from the boxes of `cert` that the node plane of `grid`
/// nearest to `axis = value` cuts (the plane of the section picture; the
/// boxes kept with [`KeepBoxes::plane`] or `All`). Returns the files
/// written; an error when no kept box meets the plane.
pub fn certified_pictures(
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

/// Sweep plots from a designs table: for each swept key with several
/// values, volume against it, one line per combination of the other swept
/// keys (so a line joins designs that differ only in that key; a key that
/// moves with it, its `zip` partner, is not another key). Past [`MAX_SWEEP_LINES`] combinations, only the
/// designs with the keys after the first other one at their first design's
/// values are drawn, one line per value of the first other key.
/// A column of the designs table that is missing or not numeric is an
/// [`Error::Table`] naming `table`.
pub fn sweep_plots(
    dir: &Path,
    table: &Path,
    df: &DataFrame,
    swept: &[String],
) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let col =
        |k: &str| -> PolarsResult<Vec<Option<f64>>> { Ok(df.column(k)?.f64()?.iter().collect()) };
    let vol = col("volume").map_err(table_error(table))?;
    let cols: Vec<Vec<Option<f64>>> = swept
        .iter()
        .map(|k| col(k))
        .collect::<PolarsResult<_>>()
        .map_err(table_error(table))?;
    for (a, x) in swept.iter().enumerate() {
        let xs = &cols[a];
        let mut distinct: Vec<f64> = xs.iter().flatten().copied().collect();
        distinct.sort_by(f64::total_cmp);
        distinct.dedup();
        if distinct.len() < 2 {
            continue;
        }
        // The other keys, without those that move with x (a `zip` partner:
        // every design with one value of x has one value of it).
        // Whether key `b` moves with key `k`: one value of k, one of b.
        let moves_with = |k: usize, b: usize| {
            let mut seen: std::collections::HashMap<u64, Option<u64>> = Default::default();
            (0..df.height()).all(|i| {
                let kv = cols[k][i].map_or(u64::MAX, f64::to_bits);
                let bv = cols[b][i].map(f64::to_bits);
                *seen.entry(kv).or_insert(bv) == bv
            })
        };
        let others: Vec<usize> = (0..swept.len())
            .filter(|&b| b != a && !moves_with(a, b))
            .collect();
        let key = |i: usize, keys: &[usize]| -> Vec<u64> {
            keys.iter()
                .map(|&b| cols[b][i].map_or(u64::MAX, f64::to_bits))
                .collect()
        };
        let mut rows: Vec<usize> = (0..df.height()).collect();
        let mut group_keys = others.clone();
        let count = |rows: &[usize], keys: &[usize]| {
            let mut g: Vec<Vec<u64>> = rows.iter().map(|&i| key(i, keys)).collect();
            g.sort();
            g.dedup();
            g.len()
        };
        let mut title = format!("Workspace volume against {x}");
        if count(&rows, &group_keys) > MAX_SWEEP_LINES && others.len() > 1 {
            // Keys that move with the first other key stay free with it.
            let fixed: Vec<usize> = others[1..]
                .iter()
                .copied()
                .filter(|&b| !moves_with(others[0], b))
                .collect();
            let fixed = &fixed[..];
            let first = key(0, fixed);
            rows.retain(|&i| key(i, fixed) == first);
            group_keys = vec![others[0]];
            let at: Vec<String> = fixed
                .iter()
                .filter_map(|&b| Some(format!("{} = {}", swept[b], cols[b][0]?)))
                .collect();
            title = format!("{title} ({})", at.join(", "));
        }
        let mut groups: std::collections::BTreeMap<Vec<u64>, Vec<usize>> = Default::default();
        for &i in &rows {
            groups.entry(key(i, &group_keys)).or_default().push(i);
        }
        let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        for members in groups.values() {
            let mut pts: Vec<(f64, f64)> = members
                .iter()
                .filter_map(|&i| Some((xs[i]?, vol[i]?)))
                .collect();
            pts.sort_by(|p, q| p.0.total_cmp(&q.0));
            let label: Vec<String> = group_keys
                .iter()
                .filter_map(|&b| Some(format!("{} = {}", swept[b], cols[b][members[0]]?)))
                .collect();
            let label = if label.is_empty() {
                "volume".to_string()
            } else {
                label.join(", ")
            };
            series.push((label, pts));
        }
        if series.len() > MAX_SWEEP_LINES {
            series.truncate(MAX_SWEEP_LINES);
        }
        let stem = match others.first() {
            Some(&o) => format!("sweep_volume_vs_{x}_by_{}", swept[o]),
            None => format!("sweep_volume_vs_{x}"),
        };
        let y_label = "volume V(ϑmax)";
        out.extend(write_png_and_svg(dir, &stem, |p, format| {
            write_sweep_plot(p, format, x, &series, y_label, &title, DEFAULT_SIZE)
        })?);
    }
    Ok(out)
}

/// The most lines a sweep plot draws.
pub(crate) const MAX_SWEEP_LINES: usize = 24;

/// Error plots of one tracking run (Figs. 2–5): the largest absolute error
/// of the last `window` samples, angles (degrees) and coordinates separately.
pub(crate) fn track_plots(
    dir: &Path,
    stem: &str,
    title: &str,
    t: &[f64],
    windowed: &[[f64; 6]],
) -> Result<Vec<PathBuf>, PlotError> {
    let mut out = Vec::new();
    let names = ["x", "y", "z", "α (roll)", "β (pitch)", "γ (yaw)"];
    for (kind, range, ylab) in [
        (
            "angles",
            3..6,
            "absolute angle error, degrees (max of last 100 ms)",
        ),
        (
            "coordinates",
            0..3,
            "absolute coordinate error (max of last 100 ms)",
        ),
    ] {
        let series: Vec<(String, Vec<f64>)> = range
            .map(|c| {
                (
                    names[c].to_string(),
                    windowed.iter().map(|e| e[c]).collect(),
                )
            })
            .collect();
        let full_title = format!("{title}: {kind}");
        let kind_stem = format!("{stem}_{kind}");
        out.extend(write_png_and_svg(dir, &kind_stem, |p, format| {
            write_error_plot(p, format, &full_title, t, &series, ylab, DEFAULT_SIZE)
        })?);
    }
    Ok(out)
}

/// The assembly-mode margin of a tracking run against time (distance from
/// the true pose to the nearest other real assembly mode), and the number
/// of real modes.
pub(crate) fn margin_plot(
    dir: &Path,
    stem: &str,
    title: &str,
    t: &[f64],
    margin: &[f64],
    count: &[f64],
) -> Result<Vec<PathBuf>, PlotError> {
    let series = vec![
        (
            "margin to the nearest other mode".to_string(),
            margin.to_vec(),
        ),
        ("real assembly modes".to_string(), count.to_vec()),
    ];
    let full = format!("{title}: assembly modes");
    let (x_label, y_label) = (
        "time t [s]",
        "margin (length + angle × platform radius) / count",
    );
    write_png_and_svg(dir, &format!("{stem}_modes"), |p, format| {
        write_line_plot(p, format, &full, x_label, t, &series, y_label, DEFAULT_SIZE)
    })
}

/// The pictures of one tracking run into `dir`: the error plots
/// ([`track_plots`], windowed over [`crate::track::PLOT_WINDOW_S`]) and,
/// when the assembly modes were counted, the margin plot ([`margin_plot`]).
pub(crate) fn track_run_plots(
    dir: &Path,
    run: &crate::study::kinds::track::TrackRun,
    period_s: f64,
) -> Result<Vec<PathBuf>> {
    use crate::track::{window_samples, windowed_max, PLOT_WINDOW_S};
    std::fs::create_dir_all(dir).map_err(|e| Error::io("create", dir, e))?;
    let stem = format!("run_{}", run.info.run_id);
    let title = crate::study::kinds::track::run_title(&run.info);
    let errors: Vec<[f64; 6]> = run.samples.iter().map(|s| s.error).collect();
    let w = windowed_max(&errors, window_samples(PLOT_WINDOW_S, period_s));
    let t: Vec<f64> = run.samples.iter().map(|s| s.t).collect();
    let mut files = track_plots(dir, &stem, &title, &t, &w)?;
    let modes = &run.modes;
    if !modes.index.is_empty() {
        let mt: Vec<f64> = modes.index.iter().map(|&i| run.samples[i].t).collect();
        let margin: Vec<f64> = modes.margin.iter().map(|m| m.unwrap_or(f64::NAN)).collect();
        let count: Vec<f64> = modes.real.iter().map(|&c| c as f64).collect();
        files.extend(margin_plot(dir, &stem, &title, &mt, &margin, &count)?);
    }
    Ok(files)
}

/// The objective pairs of a two-objective optimisation: every feasible
/// design, and the front sorted by the first objective.
pub type ParetoPoints = (Vec<(f64, f64)>, Vec<(f64, f64)>);

/// The plots of an optimisation, into `dir`: `convergence.{png,svg}` (the
/// best feasible objective, or for several objectives the hypervolume of
/// the feasible front, after each generation, against evaluations) and, for
/// two objectives, `pareto.{png,svg}` (every feasible design as a marker
/// and the front as a line). `objectives` are the names and whether each is
/// maximised; `scatter` holds the feasible designs' and the front's
/// objective pairs.
pub fn optimisation_plots(
    dir: &Path,
    title: &str,
    objectives: &[(String, bool)],
    evaluations: &[f64],
    curve: &[f64],
    scatter: Option<&ParetoPoints>,
) -> Result<Vec<PathBuf>, PlotError> {
    let label = match objectives {
        [(name, max)] => format!(
            "best feasible {name} ({})",
            if *max { "maximised" } else { "minimised" }
        ),
        _ => "hypervolume of the feasible front".to_string(),
    };
    let series = vec![(label.clone(), curve.to_vec())];
    let mut out = write_png_and_svg(dir, "convergence", |p, f| {
        write_line_plot(
            p,
            f,
            title,
            "evaluations",
            evaluations,
            &series,
            &label,
            DEFAULT_SIZE,
        )
    })?;
    if let (Some((all, front)), [(a, amax), (b, bmax)]) = (scatter, objectives) {
        // Isolated markers: a NaN between points leaves them unjoined.
        let mut pts = Vec::with_capacity(2 * all.len());
        for &p in all {
            pts.push(p);
            pts.push((f64::NAN, f64::NAN));
        }
        let series = vec![
            ("feasible designs".to_string(), pts),
            ("Pareto front".to_string(), front.clone()),
        ];
        let dir_word = |m: bool| if m { "max" } else { "min" };
        let x = format!("{a} ({})", dir_word(*amax));
        let y = format!("{b} ({})", dir_word(*bmax));
        out.extend(write_png_and_svg(dir, "pareto", |p, f| {
            write_sweep_plot(p, f, &x, &series, &y, title, DEFAULT_SIZE)
        })?);
    }
    Ok(out)
}
