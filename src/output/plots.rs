//! Pictures of workspaces and kinematics runs (paper §4 and §6).
//!
//! - Workspace sections (Fig. 10): every grid cell of a plane through the
//!   workspace grid drawn as a filled square, shaded by the largest cone
//!   angle ϑ it satisfies (darker = larger ϑ, the lightest grey = ϑ = 0°
//!   only, white = not reachable), or coloured by the first constraint that
//!   failed ([`write_section_png`], [`write_failure_section_png`] and their
//!   SVG twins).
//! - Parameter sweeps: volume against a swept parameter, one line per value
//!   of a second parameter ([`write_sweep_plot_png`]).
//! - Forward-kinematics tracking errors (Figs. 2–5): absolute error against
//!   time on a logarithmic axis, one line per coordinate
//!   ([`write_error_plot_png`]), and a linear twin ([`write_line_plot_png`]).
//!
//! Every writer renders in memory, then writes the file atomically (a
//! temporary file in the target's directory, renamed into place), so an
//! interrupted run never leaves a half-written picture. Text uses a font
//! bundled with the crate, so no system font is needed.
//!
//! Section inputs are plain data: a [`Grid`] (the workspace grid) describing the node box and
//! per-node levels and failure codes, laid out z-fastest
//! (`idx = ((ix−ix0)·ny + (iy−iy0))·nz + (iz−iz0)`). A [`Section`] can be cut
//! from a whole grid ([`Section::from_grid`]) or assembled from constant-x
//! slabs as they are produced ([`SectionBuilder`], [`Section::x_from_slab`]).
//!
//! ```no_run
//! use stewart::output::plots::{write_section_png, SectionBuilder, SectionStyle};
//! use stewart::workspace::Grid;
//! # fn slabs() -> Vec<(i64, Vec<i8>, Vec<u8>)> { Vec::new() }
//! let grid = Grid { step: 1.0, ix: (-60, 60), iy: (-60, 60), iz: (30, 110) };
//! let mut plane = SectionBuilder::new(&grid, 'x', 0.0).expect("x = 0 is in the grid");
//! for (ix, levels, failures) in slabs() {
//!     // levels[j·nz + k] of the slab at x index ix, as evaluated.
//!     plane.push_slab(ix, &levels, &failures)?;
//! }
//! let section = plane.finish()?;
//! let rings = [0.0, 5.0, 10.0, 15.0, 20.0];
//! let style = SectionStyle::new("Table 1", &rings, 30099.0);
//! let counts = write_section_png("section_x0.png", &section, &style)?;
//! println!("cells per level: {:?}", counts.per_level);
//! # Ok::<(), stewart::output::plots::PlotError>(())
//! ```

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::workspace::certify::BoxClass;
use crate::workspace::Grid;

/// The bundled font (DejaVu Sans; its licence is next to the file).
const FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
/// The family name the bundled font is registered under.
const FONT_FAMILY: &str = "sans-serif";

/// Default picture size in pixels (width, height).
pub(crate) const DEFAULT_SIZE: (u32, u32) = (1000, 700);
/// Smallest accepted picture size, per side, in pixels.
pub(crate) const MIN_SIDE: u32 = 200;
/// Largest accepted picture size, per side, in pixels.
pub(crate) const MAX_SIDE: u32 = 8192;
/// Absolute errors at or below zero are drawn at this value on the
/// logarithmic axis of [`write_error_plot_png`].
pub(crate) const LOG_FLOOR: f64 = 1e-17;

/// The file format of a picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ImageFormat {
    /// A bitmap, PNG-encoded.
    Png,
    /// Scalable vector graphics.
    Svg,
}

impl ImageFormat {
    /// Both formats, in the order the pictures are written in.
    pub const ALL: [ImageFormat; 2] = [ImageFormat::Png, ImageFormat::Svg];

    /// The file name extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            ImageFormat::Png => "png",
            ImageFormat::Svg => "svg",
        }
    }
}

/// What can go wrong while making a picture or an export file.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Creating, writing or renaming the file failed.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file that was being written.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The drawing library failed while rendering.
    #[error("cannot draw {}: {message}", path.display())]
    Draw {
        /// The file that was being drawn.
        path: PathBuf,
        /// What the drawing library said.
        message: String,
    },
    /// Encoding the rendered picture as PNG failed.
    #[error("cannot encode {} as PNG: {message}", path.display())]
    Png {
        /// The file that was being encoded.
        path: PathBuf,
        /// What the encoder said.
        message: String,
    },
    /// The data handed to a writer cannot be drawn or exported.
    #[error("cannot make {}: {message}", path.display())]
    Input {
        /// The file that was asked for.
        path: PathBuf,
        /// What is wrong with the data.
        message: String,
    },
    /// A slab handed to a [`SectionBuilder`] does not fit its grid, or the
    /// section is not complete.
    #[error("section: {0}")]
    Section(String),
    /// The bundled font could not be loaded.
    #[error("cannot draw {}: the bundled font could not be loaded", path.display())]
    Font {
        /// The file that was asked for.
        path: PathBuf,
    },
}

impl PlotError {
    fn input(path: &Path, message: impl Into<String>) -> Self {
        PlotError::Input {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}

// ---------------------------------------------------------------------------
// Grid and sections
// ---------------------------------------------------------------------------

/// A plane of the workspace grid at constant x, y or z, with the level and
/// first failure of every node on it.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// The axis normal to the plane: `'x'`, `'y'` or `'z'`.
    pub axis: char,
    /// The plane's coordinate along `axis`.
    pub value: f64,
    /// Name of the first in-plane axis (horizontal in the picture).
    pub u_label: String,
    /// Name of the second in-plane axis (vertical in the picture).
    pub v_label: String,
    /// Node coordinates along the first in-plane axis, increasing.
    pub u: Vec<f64>,
    /// Node coordinates along the second in-plane axis, increasing.
    pub v: Vec<f64>,
    /// Level per node, u-major: `levels[iu·nv + iv]`. The level is the index
    /// of the largest cone ring fully satisfied, −1 when even the vertical
    /// tool direction fails.
    pub levels: Vec<i8>,
    /// First failure code per node, same layout: 0 none, 1 strut length,
    /// 2 guideway, 3 joint cone, 4 strut collision, 5 base collision.
    pub failures: Vec<u8>,
}

/// The in-plane axes (u, v) of a plane normal to `axis`.
fn plane_axes(axis: char) -> Option<(char, char)> {
    match axis {
        'x' => Some(('y', 'z')),
        'y' => Some(('x', 'z')),
        'z' => Some(('x', 'y')),
        _ => None,
    }
}

impl Section {
    /// The section of a whole grid through the node plane along `axis`
    /// nearest to `value` (see [`Grid::plane_index`]). `levels` and
    /// `failures` hold one entry per node in the grid's z-fastest order.
    /// `None` when the axis is not `'x'`, `'y'` or `'z'`, the plane is
    /// outside the grid, or an array length does not match the grid.
    pub fn from_grid(
        grid: &Grid,
        levels: &[i8],
        failures: &[u8],
        axis: char,
        value: f64,
    ) -> Option<Section> {
        let n = grid.node_count()?;
        if levels.len() != n || failures.len() != n {
            return None;
        }
        let plane = grid.plane_index(axis, value)?;
        let (ua, va) = plane_axes(axis)?;
        let (ur, vr) = (grid.range(ua)?, grid.range(va)?);
        let mut out_l = Vec::new();
        let mut out_f = Vec::new();
        for iu in ur.0..=ur.1 {
            for iv in vr.0..=vr.1 {
                let idx = match axis {
                    'x' => grid.index(plane, iu, iv),
                    'y' => grid.index(iu, plane, iv),
                    _ => grid.index(iu, iv, plane),
                }?;
                out_l.push(levels[idx]);
                out_f.push(failures[idx]);
            }
        }
        Some(Section {
            axis,
            value: plane as f64 * grid.step,
            u_label: ua.to_string(),
            v_label: va.to_string(),
            u: grid.coords(ur),
            v: grid.coords(vr),
            levels: out_l,
            failures: out_f,
        })
    }

    /// The section at constant x made from one constant-x slab of the grid
    /// (slab index `ix`, arrays `levels[j·nz + k]`): u = y, v = z. `None`
    /// when `ix` is outside the grid or an array length is not `ny·nz`.
    pub fn x_from_slab(
        grid: &Grid,
        slab_levels: &[i8],
        slab_failures: &[u8],
        ix: i64,
    ) -> Option<Section> {
        let mut b = SectionBuilder::new(grid, 'x', ix as f64 * grid.step)?;
        if b.plane() != ix {
            return None;
        }
        b.push_slab(ix, slab_levels, slab_failures).ok()?;
        b.finish().ok()
    }

    /// Number of nodes along u and along v.
    pub fn dims(&self) -> (usize, usize) {
        (self.u.len(), self.v.len())
    }

    /// The level of node `(iu, iv)`, `None` outside.
    pub fn level(&self, iu: usize, iv: usize) -> Option<i8> {
        let (nu, nv) = self.dims();
        (iu < nu && iv < nv)
            .then(|| self.levels.get(iu * nv + iv).copied())
            .flatten()
    }

    /// Checks that the arrays fit together and the coordinates increase.
    fn check(&self) -> Result<(), String> {
        let (nu, nv) = self.dims();
        if nu == 0 || nv == 0 {
            return Err("the section has no node".into());
        }
        let n = nu
            .checked_mul(nv)
            .ok_or_else(|| "the section is too large".to_string())?;
        if self.levels.len() != n {
            return Err(format!("{} levels for {nu}×{nv} nodes", self.levels.len()));
        }
        if self.failures.len() != n {
            return Err(format!(
                "{} failure codes for {nu}×{nv} nodes",
                self.failures.len()
            ));
        }
        for (name, c) in [(&self.u_label, &self.u), (&self.v_label, &self.v)] {
            if c.iter().any(|x| !x.is_finite()) {
                return Err(format!("a non-finite {name} coordinate"));
            }
            if c.windows(2).any(|w| w[1] <= w[0]) {
                return Err(format!("{name} coordinates do not increase"));
            }
        }
        Ok(())
    }
}

/// Assembles a [`Section`] from constant-x slabs handed over one by one, in
/// any order, as a streaming workspace evaluation produces them. A slab with
/// index `ix` holds `levels[j·nz + k]` for the node `(ix, iy0 + j, iz0 + k)`.
///
/// For an x plane only the slab at the plane's index is used; for a y or z
/// plane every slab contributes one row. Slabs the plane does not need are
/// ignored.
#[derive(Debug, Clone)]
pub struct SectionBuilder {
    grid: Grid,
    plane: i64,
    section: Section,
    filled: Vec<bool>,
    missing: usize,
}

impl SectionBuilder {
    /// A builder for the node plane along `axis` nearest to `value`. `None`
    /// when the axis is not `'x'`, `'y'` or `'z'` or the plane is outside
    /// the grid (see [`Grid::plane_index`]).
    pub fn new(grid: &Grid, axis: char, value: f64) -> Option<Self> {
        let plane = grid.plane_index(axis, value)?;
        let (ua, va) = plane_axes(axis)?;
        let (ur, vr) = (grid.range(ua)?, grid.range(va)?);
        let u = grid.coords(ur);
        let v = grid.coords(vr);
        let n = u.len().checked_mul(v.len())?;
        let rows = if axis == 'x' { 1 } else { u.len() };
        Some(Self {
            grid: *grid,
            plane,
            section: Section {
                axis,
                value: plane as f64 * grid.step,
                u_label: ua.to_string(),
                v_label: va.to_string(),
                u,
                v,
                levels: vec![-1; n],
                failures: vec![0; n],
            },
            filled: vec![false; rows],
            missing: rows,
        })
    }

    /// The grid index of the plane along its axis.
    pub fn plane(&self) -> i64 {
        self.plane
    }

    /// Whether the slab at `ix` contributes to this section.
    pub(crate) fn wants(&self, ix: i64) -> bool {
        let r = self.grid.ix;
        match self.section.axis {
            'x' => ix == self.plane,
            _ => (r.0..=r.1).contains(&ix),
        }
    }

    /// Takes what the section needs from the slab at `ix`. Fails when the
    /// arrays are not `ny·nz` long or `ix` is outside the grid; a slab the
    /// section does not need is ignored.
    pub fn push_slab(&mut self, ix: i64, levels: &[i8], failures: &[u8]) -> Result<(), PlotError> {
        let (_, ny, nz) = self.grid.dims();
        let r = self.grid.ix;
        if !(r.0..=r.1).contains(&ix) {
            return Err(PlotError::Section(format!(
                "slab x index {ix} outside the grid's {}..={}",
                r.0, r.1
            )));
        }
        let n = ny * nz;
        if levels.len() != n || failures.len() != n {
            return Err(PlotError::Section(format!(
                "slab {ix}: {} levels and {} failure codes, expected {n} each",
                levels.len(),
                failures.len()
            )));
        }
        if !self.wants(ix) {
            return Ok(());
        }
        let s = &mut self.section;
        let nv = s.v.len();
        let row = match s.axis {
            'x' => {
                s.levels.copy_from_slice(levels);
                s.failures.copy_from_slice(failures);
                0
            }
            'y' => {
                let iu = (ix - r.0) as usize;
                let j = (self.plane - self.grid.iy.0) as usize;
                let src = j * nz..(j + 1) * nz;
                s.levels[iu * nv..(iu + 1) * nv].copy_from_slice(&levels[src.clone()]);
                s.failures[iu * nv..(iu + 1) * nv].copy_from_slice(&failures[src]);
                iu
            }
            _ => {
                let iu = (ix - r.0) as usize;
                let k = (self.plane - self.grid.iz.0) as usize;
                for j in 0..ny {
                    s.levels[iu * nv + j] = levels[j * nz + k];
                    s.failures[iu * nv + j] = failures[j * nz + k];
                }
                iu
            }
        };
        if !self.filled[row] {
            self.filled[row] = true;
            self.missing -= 1;
        }
        Ok(())
    }

    /// Whether every slab the section needs has been pushed.
    pub fn is_complete(&self) -> bool {
        self.missing == 0
    }

    /// The finished section; fails while a needed slab is missing.
    pub fn finish(self) -> Result<Section, PlotError> {
        if self.missing > 0 {
            return Err(PlotError::Section(format!(
                "{} of the slabs this {} section needs are missing",
                self.missing, self.section.axis
            )));
        }
        Ok(self.section)
    }
}

// ---------------------------------------------------------------------------
// Colours
// ---------------------------------------------------------------------------

/// An RGB colour as drawn in the pictures.
pub type Rgb = (u8, u8, u8);

/// Grey of the lightest level (ϑ = 0° only).
const GREY_LIGHT: u8 = 214;
/// Grey of the darkest level (the largest ϑ).
const GREY_DARK: u8 = 38;

/// The shade of a cell at `level` in a section with `n_levels` levels
/// (`0..n_levels`): evenly spaced greys from light (level 0) to dark (the
/// top level); levels above the top get the top shade. `None` (the cell is
/// left white) for a negative level.
pub fn level_shade(level: i8, n_levels: usize) -> Option<Rgb> {
    if level < 0 {
        return None;
    }
    let top = n_levels.saturating_sub(1).max(1) as f64;
    let t = (level as f64 / top).min(1.0);
    let g = (GREY_LIGHT as f64 - t * (GREY_LIGHT - GREY_DARK) as f64).round() as u8;
    Some((g, g, g))
}

/// Colour of a reachable cell in the failure view.
pub const REACHABLE_COLOUR: Rgb = (200, 200, 200);

/// The failure categories of the failure view, in legend order: the codes
/// drawn in each, its colour and its legend text. Strut length (model 1)
/// and guideway (model 2) are the actuator limit of each model and share a
/// colour.
pub(crate) const FAILURE_CATEGORIES: [(&[u8], Rgb, &str); 5] = [
    (&[1, 2], (213, 94, 0), "strut length / guideway"),
    (&[3], (0, 114, 178), "joint cone"),
    (&[4], (0, 158, 115), "strut collision"),
    (&[5], (204, 121, 167), "base collision"),
    (&[], (230, 159, 0), "other / unknown code"),
];

/// The colour of an unreachable cell whose first failure is `code` in the
/// failure view (codes 0 and above 5 get the "other" colour).
pub fn failure_colour(code: u8) -> Rgb {
    FAILURE_CATEGORIES
        .iter()
        .find(|(codes, _, _)| codes.contains(&code))
        .map(|c| c.1)
        .unwrap_or(FAILURE_CATEGORIES[4].1)
}

fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// Line colours for the line plots (distinguishable, also for most kinds of
/// colour blindness).
const PALETTE: [Rgb; 8] = [
    (0, 114, 178),
    (213, 94, 0),
    (0, 158, 115),
    (204, 121, 167),
    (230, 159, 0),
    (86, 180, 233),
    (0, 0, 0),
    (150, 120, 20),
];

// ---------------------------------------------------------------------------
// Rendering plumbing
// ---------------------------------------------------------------------------

fn ensure_font(path: &Path) -> Result<(), PlotError> {
    static LOADED: OnceLock<bool> = OnceLock::new();
    let ok = *LOADED.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font {
            path: path.to_path_buf(),
        })
    }
}

fn font(size: f64) -> TextStyle<'static> {
    (FONT_FAMILY, size).into_font().into()
}

fn check_size(path: &Path, (w, h): (u32, u32)) -> Result<(), PlotError> {
    let ok = |s: u32| (MIN_SIDE..=MAX_SIDE).contains(&s);
    if ok(w) && ok(h) {
        Ok(())
    } else {
        Err(PlotError::input(
            path,
            format!("picture size {w}×{h}: each side must be {MIN_SIDE} to {MAX_SIDE} pixels"),
        ))
    }
}

/// A drawing error, as text (the backend's error types differ).
type DrawResult<T> = Result<T, String>;

fn de<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

/// Writes a file atomically ([`super::write_atomic_with`]), errors as [`PlotError`].
pub(crate) fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), PlotError> {
    super::write_atomic_with(path, fill).map_err(|source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// A picture that can be drawn on either backend.
trait Picture {
    /// What drawing it reports (cell counts, where the plot lies).
    type Output;

    /// Draws the picture on `root`, which will be written as `format`.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        format: ImageFormat,
    ) -> DrawResult<Self::Output>;
}

/// Draws `picture` on `root` and finishes the drawing.
fn draw_and_present<DB: DrawingBackend, P: Picture>(
    root: DrawingArea<DB, Shift>,
    picture: &P,
    format: ImageFormat,
) -> DrawResult<P::Output> {
    let out = picture.draw(&root, format)?;
    root.present().map_err(de)?;
    Ok(out)
}

/// An RGB buffer of a picture of `size`, encoded as PNG.
fn encode_png(path: &Path, buf: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, PlotError> {
    let png_err = |e: png::EncodingError| PlotError::Png {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(png_err)?;
        wr.write_image_data(buf).map_err(png_err)?;
        wr.finish().map_err(png_err)?;
    }
    Ok(bytes)
}

/// Renders `picture` in memory (PNG: into an RGB buffer with the bitmap
/// backend, then encoded; SVG: as text), then writes the file.
fn render<P: Picture>(
    path: &Path,
    size: (u32, u32),
    format: ImageFormat,
    picture: &P,
) -> Result<P::Output, PlotError> {
    ensure_font(path)?;
    check_size(path, size)?;
    let drawn = |r: DrawResult<P::Output>| {
        r.map_err(|message| PlotError::Draw {
            path: path.to_path_buf(),
            message,
        })
    };
    let bytes;
    let out;
    match format {
        ImageFormat::Png => {
            let mut buf = vec![255u8; size.0 as usize * size.1 as usize * 3];
            let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
            out = drawn(draw_and_present(root, picture, format))?;
            bytes = encode_png(path, &buf, size)?;
        }
        ImageFormat::Svg => {
            let mut text = String::new();
            let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
            out = drawn(draw_and_present(root, picture, format))?;
            bytes = text.into_bytes();
        }
    }
    write_atomic_with(path, |f| f.write_all(&bytes))?;
    Ok(out)
}

/// Declares a picture writer `$name` that takes an [`ImageFormat`] (last),
/// with the body given, and its PNG and SVG twins, which fix the format.
macro_rules! picture_writers {
    (
        $(#[$doc:meta])*
        fn $name:ident / $png:ident / $svg:ident(
            $path:ident $(, $arg:ident: $ty:ty)*; $format:ident
        ) -> $out:ty $body:block
    ) => {
        $(#[$doc])*
        pub fn $name(
            $path: impl AsRef<Path>,
            $($arg: $ty,)*
            $format: ImageFormat,
        ) -> Result<$out, PlotError> $body

        #[doc = concat!("[`", stringify!($name), "`] as PNG.")]
        pub fn $png($path: impl AsRef<Path>, $($arg: $ty),*) -> Result<$out, PlotError> {
            $name($path, $($arg,)* ImageFormat::Png)
        }

        #[doc = concat!("[`", stringify!($name), "`] as SVG.")]
        pub fn $svg($path: impl AsRef<Path>, $($arg: $ty),*) -> Result<$out, PlotError> {
            $name($path, $($arg,)* ImageFormat::Svg)
        }
    };
}

/// A number for a tick label or a title: up to 6 significant digits, no
/// trailing zeros, exponent form for very large or small magnitudes.
fn fmt_num(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v.is_nan() {
            "NaN".into()
        } else if v == 0.0 {
            "0".into()
        } else {
            format!("{v}")
        };
    }
    let a = v.abs();
    if !(1e-3..1e6).contains(&a) {
        return format!("{v:.2e}");
    }
    let digits = (5 - a.log10().floor() as i32).clamp(0, 9) as usize;
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// A volume for a title: whole numbers (volumes counted in grid cells at
/// step 1) in full, others as [`fmt_num`].
fn fmt_volume(v: f64) -> String {
    if v.is_finite() && v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{v:.0}")
    } else {
        fmt_num(v)
    }
}

/// An axis title with the length unit, when there is one.
fn with_unit(name: &str, unit: Option<&str>) -> String {
    match unit {
        Some(u) if !u.is_empty() => format!("{name} [{u}]"),
        _ => name.to_string(),
    }
}

// ---------------------------------------------------------------------------
// Section pictures
// ---------------------------------------------------------------------------

/// Text and layout of a section picture.
#[derive(Debug, Clone, Copy)]
pub struct SectionStyle<'a> {
    /// The design's name, put first in the title.
    pub title: &'a str,
    /// The cone ring angles ϑ_k in degrees, one per level (`rings_deg[0]` is
    /// normally 0): the legend names level k by `rings_deg[k]`.
    pub rings_deg: &'a [f64],
    /// The workspace volume V(ϑmax), shown in the title.
    pub volume: f64,
    /// The design's length unit for the axis titles (`None`: unitless, as in
    /// the paper).
    pub unit: Option<&'a str>,
    /// Picture size in pixels (width, height).
    pub size: (u32, u32),
    /// For the failure view: cells with at least this level count as
    /// reachable (grey); the others are coloured by their first failure.
    /// 0 colours the cells that fail even the vertical direction; the top
    /// level colours every cell short of ϑmax.
    pub reach_level: i8,
}

impl<'a> SectionStyle<'a> {
    /// A style with the default size, no unit and `reach_level` 0.
    pub fn new(title: &'a str, rings_deg: &'a [f64], volume: f64) -> Self {
        Self {
            title,
            rings_deg,
            volume,
            unit: None,
            size: DEFAULT_SIZE,
            reach_level: 0,
        }
    }
}

/// Where the plot area of a section picture lies, to map section
/// coordinates to pixels (to within a pixel of the renderer's rounding).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelFrame {
    /// Pixel columns of the plot area: left edge (inclusive) and right edge
    /// (exclusive).
    pub x_px: (i32, i32),
    /// Pixel rows of the plot area: top edge (inclusive) and bottom edge
    /// (exclusive).
    pub y_px: (i32, i32),
    /// The u range shown, left to right.
    pub u_range: (f64, f64),
    /// The v range shown, bottom to top.
    pub v_range: (f64, f64),
}

impl PixelFrame {
    /// The pixel (column, row) showing the point `(u, v)`.
    pub fn to_pixel(&self, u: f64, v: f64) -> (i32, i32) {
        let fx = (u - self.u_range.0) / (self.u_range.1 - self.u_range.0);
        let fy = (v - self.v_range.0) / (self.v_range.1 - self.v_range.0);
        let x = self.x_px.0 as f64 + fx * (self.x_px.1 - self.x_px.0) as f64;
        let y = self.y_px.1 as f64 - fy * (self.y_px.1 - self.y_px.0) as f64;
        (x.floor() as i32, y.floor() as i32)
    }
}

/// What a level section picture drew.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionCounts {
    /// Cells drawn in the shade of level k, for k = 0, 1, …: as many entries
    /// as there are levels in the legend (at least `rings_deg.len()`, more
    /// when the section holds higher levels).
    pub per_level: Vec<usize>,
    /// Cells left white (level −1, not reachable).
    pub unreachable: usize,
    /// Where the plot area lies in the picture.
    pub frame: PixelFrame,
}

/// What a failure section picture drew.
#[derive(Debug, Clone, PartialEq)]
pub struct FailureCounts {
    /// Cells drawn grey (level ≥ `reach_level`).
    pub reachable: usize,
    /// Unreachable cells by first failure code 0..=5, each drawn in
    /// [`failure_colour`] of its code.
    pub per_code: [usize; 6],
    /// Unreachable cells with a code above 5 (drawn in the "other" colour).
    pub other_codes: usize,
    /// Where the plot area lies in the picture.
    pub frame: PixelFrame,
}

/// The extent `(lo, hi)` of the cell around each node: halfway to each
/// neighbour, `fallback / 2` beyond a lone node.
fn cell_edges(c: &[f64], fallback: f64) -> Vec<(f64, f64)> {
    let n = c.len();
    (0..n)
        .map(|i| {
            let left = if i > 0 {
                (c[i] - c[i - 1]) / 2.0
            } else if n > 1 {
                (c[1] - c[0]) / 2.0
            } else {
                fallback / 2.0
            };
            let right = if i + 1 < n {
                (c[i + 1] - c[i]) / 2.0
            } else if n > 1 {
                (c[n - 1] - c[n - 2]) / 2.0
            } else {
                fallback / 2.0
            };
            (c[i] - left, c[i] + right)
        })
        .collect()
}

/// What a section picture colours its cells by.
#[derive(Clone, Copy, PartialEq, Eq)]
enum View {
    Levels,
    Failures,
}

/// The outcome of drawing a section: the colour class of each cell counted.
struct Drawn {
    /// Level view: cells per level; failure view: cells per failure code
    /// (index 6 = codes above 5).
    classes: Vec<usize>,
    /// Level view: white cells; failure view: grey (reachable) cells.
    rest: usize,
    frame: PixelFrame,
}

/// A chart with linear axes on both sides.
type Chart2d<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Margin around the plot of a section picture, in pixels.
const SECTION_MARGIN: u32 = 12;
/// Room for the x tick labels and axis title of a section picture.
const SECTION_X_LABELS: u32 = 55;
/// Room for the y tick labels and axis title of a section picture.
const SECTION_Y_LABELS: u32 = 70;

fn draw_section<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    sec: &Section,
    style: &SectionStyle<'_>,
    view: View,
) -> DrawResult<Drawn> {
    root.fill(&WHITE).map_err(de)?;
    let max_level = sec.levels.iter().copied().max().unwrap_or(-1);
    let n_levels = style
        .rings_deg
        .len()
        .max((max_level + 1).max(0) as usize)
        .max(1);
    let body = draw_title(root, &section_title(sec, style, view))?;
    let (w, _) = body.dim_in_pixel();
    let legend_w = (w / 4).clamp(170, 280);
    let (plot_area, legend_area) = body.split_horizontally(w.saturating_sub(legend_w));

    let fallback = |c: &[f64]| {
        if c.len() > 1 {
            c[1] - c[0]
        } else {
            1.0
        }
    };
    let ue = cell_edges(&sec.u, fallback(&sec.v));
    let ve = cell_edges(&sec.v, fallback(&sec.u));
    let (u_range, v_range) = square_ranges(&plot_area, &ue, &ve);
    let labels = (sec.u_label.as_str(), sec.v_label.as_str());
    let mut chart = section_chart(&plot_area, labels, style.unit, u_range, v_range)?;

    let (colours, classes, rest) = classify_cells(sec, style, view, n_levels);
    let corners = ue
        .iter()
        .flat_map(|&(ulo, uhi)| ve.iter().map(move |&(vlo, vhi)| [(ulo, vlo), (uhi, vhi)]));
    let cells: Vec<_> = corners
        .zip(colours)
        .filter_map(|(c, colour)| Some(Rectangle::new(c, rgb(colour?).filled())))
        .collect();
    chart.draw_series(cells).map_err(de)?;

    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let frame = PixelFrame {
        x_px: (xr.start, xr.end),
        y_px: (yr.start, yr.end),
        u_range,
        v_range,
    };
    let (heading, rows) = legend_rows(style, view, n_levels, &classes, rest);
    draw_section_legend(&legend_area, heading, rows)?;
    Ok(Drawn {
        classes,
        rest,
        frame,
    })
}

/// The title of a section picture: design, plane, view and volume.
fn section_title(sec: &Section, style: &SectionStyle<'_>, view: View) -> String {
    let what = match view {
        View::Levels => "",
        View::Failures => ", first failure",
    };
    let volume = match style.rings_deg.last() {
        Some(top) => format!(
            "V(ϑmax = {}°) = {}",
            fmt_num(*top),
            fmt_volume(style.volume)
        ),
        None => format!("V = {}", fmt_volume(style.volume)),
    };
    format!(
        "{} — section {} = {}{what}, {volume}",
        style.title,
        sec.axis,
        fmt_num(sec.value),
    )
}

/// The u and v ranges shown: the extent of the cells `ue` × `ve`, widened
/// so both axes have the same scale in `area` (square cells).
fn square_ranges<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    ue: &[(f64, f64)],
    ve: &[(f64, f64)],
) -> ((f64, f64), (f64, f64)) {
    let (mut u0, mut u1) = (ue[0].0, ue[ue.len() - 1].1);
    let (mut v0, mut v1) = (ve[0].0, ve[ve.len() - 1].1);
    let (aw, ah) = area.dim_in_pixel();
    // The plot's pixels: the area less the margins and the label room.
    let room =
        |side: u32, labels: u32| side.saturating_sub(labels + 2 * SECTION_MARGIN).max(1) as f64;
    let (pw, ph) = (room(aw, SECTION_Y_LABELS), room(ah, SECTION_X_LABELS));
    let scale = ((u1 - u0) / pw).max((v1 - v0) / ph);
    let (du, dv) = (
        (pw * scale - (u1 - u0)) / 2.0,
        (ph * scale - (v1 - v0)) / 2.0,
    );
    u0 -= du;
    u1 += du;
    v0 -= dv;
    v1 += dv;
    ((u0, u1), (v0, v1))
}

/// The chart of a section picture over the given ranges, with its axes
/// drawn (ticks and titles, no grid lines).
fn section_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    (u_label, v_label): (&str, &str),
    unit: Option<&str>,
    (u0, u1): (f64, f64),
    (v0, v1): (f64, f64),
) -> DrawResult<Chart2d<'a, DB>> {
    let mut chart = ChartBuilder::on(area)
        .margin(SECTION_MARGIN)
        .x_label_area_size(SECTION_X_LABELS)
        .y_label_area_size(SECTION_Y_LABELS)
        .build_cartesian_2d(u0..u1, v0..v1)
        .map_err(de)?;
    let x_desc = with_unit(u_label, unit);
    let y_desc = with_unit(v_label, unit);
    let tick = |v: &f64| fmt_num(*v);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_labels(9)
        .y_labels(9)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style(font(15.0))
        .axis_desc_style(font(17.0))
        .draw()
        .map_err(de)?;
    Ok(chart)
}

/// The colour of every cell of the section, u-major (`None`: left white),
/// with the cells counted per colour class as in [`Drawn`].
fn classify_cells(
    sec: &Section,
    style: &SectionStyle<'_>,
    view: View,
    n_levels: usize,
) -> (Vec<Option<Rgb>>, Vec<usize>, usize) {
    let mut classes = vec![0usize; if view == View::Levels { n_levels } else { 7 }];
    let mut rest = 0usize;
    let colours = sec
        .levels
        .iter()
        .zip(&sec.failures)
        .map(|(&lev, &code)| match view {
            View::Levels => {
                let shade = level_shade(lev, n_levels);
                match shade {
                    Some(_) => classes[lev as usize] += 1,
                    None => rest += 1,
                }
                shade
            }
            View::Failures => {
                if lev >= style.reach_level && lev >= 0 {
                    rest += 1;
                    Some(REACHABLE_COLOUR)
                } else {
                    classes[(code as usize).min(6)] += 1;
                    Some(failure_colour(code))
                }
            }
        })
        .collect();
    (colours, classes, rest)
}

/// The legend of a section picture: its heading and its rows (swatch
/// colour, `None` for white, and text with the cell count).
fn legend_rows(
    style: &SectionStyle<'_>,
    view: View,
    n_levels: usize,
    classes: &[usize],
    rest: usize,
) -> (&'static str, Vec<(Option<Rgb>, String)>) {
    let mut rows: Vec<(Option<Rgb>, String)> = Vec::new();
    let heading = match view {
        View::Levels => {
            for k in (0..n_levels).rev() {
                let name = match style.rings_deg.get(k) {
                    Some(d) => format!("ϑmax = {}°", fmt_num(*d)),
                    None => format!("level {k}"),
                };
                rows.push((
                    level_shade(k as i8, n_levels),
                    format!("{name}  ({})", classes[k]),
                ));
            }
            rows.push((None, format!("not reachable  ({rest})")));
            "satisfied cone"
        }
        View::Failures => {
            let reach = match style.rings_deg.get(style.reach_level.max(0) as usize) {
                Some(d) if style.reach_level > 0 => format!("ϑmax ≥ {}°", fmt_num(*d)),
                _ => format!("level ≥ {}", style.reach_level.max(0)),
            };
            rows.push((
                Some(REACHABLE_COLOUR),
                format!("reachable, {reach}  ({rest})"),
            ));
            for (i, (codes, colour, name)) in FAILURE_CATEGORIES.iter().enumerate() {
                let n: usize = if i == FAILURE_CATEGORIES.len() - 1 {
                    classes[0] + classes[6]
                } else {
                    codes.iter().map(|&c| classes[c as usize]).sum()
                };
                if i + 1 < FAILURE_CATEGORIES.len() || n > 0 {
                    rows.push((Some(*colour), format!("{name}  ({n})")));
                }
            }
            "first failed constraint"
        }
    };
    (heading, rows)
}

/// Draws the legend of a section picture into `area`, right of the plot.
fn draw_section_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    heading: &str,
    rows: Vec<(Option<Rgb>, String)>,
) -> DrawResult<()> {
    let (_, lh) = area.dim_in_pixel();
    let row_h = ((lh as i32 - 90) / (rows.len() as i32 + 1)).clamp(12, 30);
    let box_side = (row_h - 6).clamp(8, 20);
    let text_size = (row_h as f64 * 0.55).clamp(10.0, 15.0);
    let x0 = 6;
    let mut y = SECTION_MARGIN as i32 + 4;
    area.draw(&Text::new(heading, (x0, y), font(16.0)))
        .map_err(de)?;
    y += row_h + 4;
    for (colour, label) in rows {
        let corners = [(x0, y), (x0 + box_side, y + box_side)];
        if let Some(c) = colour {
            area.draw(&Rectangle::new(corners, rgb(c).filled()))
                .map_err(de)?;
        }
        area.draw(&Rectangle::new(corners, BLACK.stroke_width(1)))
            .map_err(de)?;
        area.draw(&Text::new(
            label,
            (x0 + box_side + 8, y + (box_side - text_size as i32) / 2),
            font(text_size),
        ))
        .map_err(de)?;
        y += row_h;
    }
    Ok(())
}

fn level_counts(d: Drawn) -> SectionCounts {
    SectionCounts {
        per_level: d.classes,
        unreachable: d.rest,
        frame: d.frame,
    }
}

fn failure_counts(d: Drawn) -> FailureCounts {
    let mut per_code = [0usize; 6];
    per_code.copy_from_slice(&d.classes[..6]);
    FailureCounts {
        reachable: d.rest,
        per_code,
        other_codes: d.classes[6],
        frame: d.frame,
    }
}

/// The section picture of one view.
struct SectionPicture<'a> {
    section: &'a Section,
    style: &'a SectionStyle<'a>,
    view: View,
}

impl Picture for SectionPicture<'_> {
    type Output = Drawn;

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        _format: ImageFormat,
    ) -> DrawResult<Drawn> {
        draw_section(root, self.section, self.style, self.view)
    }
}

/// Checks the section, then writes its `view` as `format`.
fn write_section_view(
    path: &Path,
    section: &Section,
    style: &SectionStyle<'_>,
    view: View,
    format: ImageFormat,
) -> Result<Drawn, PlotError> {
    section.check().map_err(|m| PlotError::input(path, m))?;
    let picture = SectionPicture {
        section,
        style,
        view,
    };
    render(path, style.size, format, &picture)
}

picture_writers! {
    /// Writes a Fig. 10 style section picture as `format`: each node's cell
    /// a square shaded by its level (darker = larger ϑmax satisfied,
    /// lightest grey = ϑ 0° only, white = not reachable), axes in the
    /// design's length unit, a legend of the shades with their cell counts,
    /// and the design name, the plane and the volume in the title. Returns
    /// the cells drawn per shade.
    fn write_section / write_section_png / write_section_svg(
        path, section: &Section, style: &SectionStyle<'_>; format
    ) -> SectionCounts {
        write_section_view(path.as_ref(), section, style, View::Levels, format).map(level_counts)
    }
}

picture_writers! {
    /// Writes the failure view of a section as `format`: cells with a level
    /// of at least `style.reach_level` grey, every other cell coloured by
    /// its first failed constraint (strut length / guideway, joint cone,
    /// strut collision, base collision; see [`FAILURE_CATEGORIES`]), with a
    /// legend. Returns the cells drawn per colour.
    fn write_failure_section / write_failure_section_png / write_failure_section_svg(
        path, section: &Section, style: &SectionStyle<'_>; format
    ) -> FailureCounts {
        write_section_view(path.as_ref(), section, style, View::Failures, format)
            .map(failure_counts)
    }
}

// ---------------------------------------------------------------------------
// Certified sections
// ---------------------------------------------------------------------------

/// A section plane through the classified boxes of a certificate
/// ([`crate::workspace::certify`]): the rectangle each box cuts from the
/// plane, with its class at one ϑ level.
#[derive(Debug, Clone, PartialEq)]
pub struct CertifiedSection {
    /// The axis normal to the plane: `'x'`, `'y'` or `'z'`.
    pub axis: char,
    /// The plane's coordinate along `axis`.
    pub value: f64,
    /// Name of the first in-plane axis (horizontal in the picture).
    pub u_label: String,
    /// Name of the second in-plane axis (vertical).
    pub v_label: String,
    /// `([u_lo, u_hi], [v_lo, v_hi], class)` of every box the plane cuts;
    /// together they tile the plane's part of the grid box.
    pub cells: Vec<([f64; 2], [f64; 2], BoxClass)>,
    /// Per cell (same order), for an undecided box whose cut parts are
    /// known: the polygons `(inner, outer)` the plane cuts from its part
    /// proven inside and from its part that can be inside (the rest of the
    /// cell is proven outside); `None` otherwise (the cell is undecided as
    /// a whole).
    pub cuts: Vec<Option<CutPolygons>>,
    /// The level's cone angle ϑ_k, degrees.
    pub theta_deg: f64,
    /// The certified bounds of the level's volume.
    pub volume_inner: f64,
    /// See `volume_inner`.
    pub volume_outer: f64,
}

/// The polygons `(inner, outer)` a section plane cuts from an undecided
/// box's proven-inside part and from its part that can be inside, as
/// `[u, v]` vertices in cyclic order.
pub type CutPolygons = (Vec<[f64; 2]>, Vec<[f64; 2]>);

/// What a certified section picture drew.
#[derive(Debug, Clone, PartialEq)]
pub struct CertifiedCounts {
    /// Boxes per class: proven inside, undecided, proven outside.
    pub boxes: [usize; 3],
    /// The area in the plane proven inside, undecided and proven outside
    /// (length units²): the boxes of each class, the cut boxes split by
    /// their polygons.
    pub area: [f64; 3],
    /// Where the plot area lies in the picture.
    pub frame: PixelFrame,
}

/// Fill colours of the classes: proven inside (green), undecided (amber),
/// proven outside (light grey).
pub const CERTIFIED_COLOURS: [Rgb; 3] = [(34, 139, 34), (245, 166, 35), (222, 222, 222)];

/// The area of a polygon in cyclic order (shoelace formula).
fn polygon_area(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    if n < 3 {
        return 0.0;
    }
    (0..n)
        .map(|k| {
            let (a, b) = (p[k], p[(k + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        .abs()
        / 2.0
}

fn class_index(c: BoxClass) -> usize {
    match c {
        BoxClass::Inside => 0,
        BoxClass::Undecided => 1,
        BoxClass::Outside => 2,
    }
}

struct CertifiedPicture<'a> {
    section: &'a CertifiedSection,
    title: &'a str,
    unit: Option<&'a str>,
}

impl Picture for CertifiedPicture<'_> {
    type Output = CertifiedCounts;

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        _format: ImageFormat,
    ) -> DrawResult<CertifiedCounts> {
        let s = self.section;
        root.fill(&WHITE).map_err(de)?;
        let title = format!(
            "{} — section {} = {}, certified at ϑ = {}°: {} ≤ V ≤ {}",
            self.title,
            s.axis,
            fmt_num(s.value),
            fmt_num(s.theta_deg),
            fmt_volume(s.volume_inner.round()),
            fmt_volume(s.volume_outer.round()),
        );
        let body = draw_title(root, &title)?;
        let (w, _) = body.dim_in_pixel();
        let legend_w = (w / 4).clamp(170, 280);
        let (plot_area, legend_area) = body.split_horizontally(w.saturating_sub(legend_w));
        // Shown: the boxes not proven outside, with a margin of 10 %; all
        // of them when every box is outside.
        let extent = |keep: &dyn Fn(BoxClass) -> bool| {
            s.cells.iter().filter(|c| keep(c.2)).fold(
                (
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                ),
                |e, (u, v, _)| (e.0.min(u[0]), e.1.max(u[1]), e.2.min(v[0]), e.3.max(v[1])),
            )
        };
        let mut e = extent(&|c| c != BoxClass::Outside);
        if !(e.0 < e.1 && e.2 < e.3) {
            e = extent(&|_| true);
        }
        if !(e.0 < e.1 && e.2 < e.3) {
            e = (-1.0, 1.0, -1.0, 1.0);
        }
        let all = extent(&|_| true);
        let (mu, mv) = (0.1 * (e.1 - e.0), 0.1 * (e.3 - e.2));
        let ue = [((e.0 - mu).max(all.0), (e.1 + mu).min(all.1))];
        let ve = [((e.2 - mv).max(all.2), (e.3 + mv).min(all.3))];
        let (u_range, v_range) = square_ranges(&plot_area, &ue, &ve);
        let labels = (s.u_label.as_str(), s.v_label.as_str());
        let mut chart = section_chart(&plot_area, labels, self.unit, u_range, v_range)?;
        let mut boxes = [0usize; 3];
        let mut area = [0.0f64; 3];
        for (n, (u, v, c)) in s.cells.iter().enumerate() {
            let i = class_index(*c);
            boxes[i] += 1;
            let rect = (u[1] - u[0]) * (v[1] - v[0]);
            match s.cuts.get(n).and_then(|c| c.as_ref()) {
                Some((inner, outer)) => {
                    let (ai, ao) = (polygon_area(inner), polygon_area(outer).min(rect));
                    area[0] += ai;
                    area[1] += (ao - ai).max(0.0);
                    area[2] += rect - ao;
                }
                None => area[i] += rect,
            }
        }
        // The boxes tile the grid box: its part of the plane in the outside
        // colour, then the inside and undecided boxes over it.
        if all.0 < all.1 {
            let clip = |a: (f64, f64), r: (f64, f64)| (a.0.max(r.0), a.1.min(r.1));
            let (cu, cv) = (clip((all.0, all.1), u_range), clip((all.2, all.3), v_range));
            if cu.0 < cu.1 && cv.0 < cv.1 {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(cu.0, cv.0), (cu.1, cv.1)],
                        rgb(CERTIFIED_COLOURS[2]).filled(),
                    )))
                    .map_err(de)?;
            }
        }
        // (Every box not proven outside lies in the shown range.)
        let cells = s.cells.iter().filter(|(_, _, c)| *c != BoxClass::Outside);
        chart
            .draw_series(cells.map(|(u, v, c)| {
                Rectangle::new(
                    [(u[0], v[0]), (u[1], v[1])],
                    rgb(CERTIFIED_COLOURS[class_index(*c)]).filled(),
                )
            }))
            .map_err(de)?;
        // Cut boxes: the outside colour, the part that can be inside over
        // it, the part proven inside over that.
        for (n, (u, v, _)) in s.cells.iter().enumerate() {
            let Some(Some((inner, outer))) = s.cuts.get(n) else {
                continue;
            };
            let rect = Rectangle::new(
                [(u[0], v[0]), (u[1], v[1])],
                rgb(CERTIFIED_COLOURS[2]).filled(),
            );
            chart.draw_series(std::iter::once(rect)).map_err(de)?;
            for (poly, colour) in [(outer, CERTIFIED_COLOURS[1]), (inner, CERTIFIED_COLOURS[0])] {
                if poly.len() >= 3 {
                    let pts: Vec<(f64, f64)> = poly.iter().map(|p| (p[0], p[1])).collect();
                    chart
                        .draw_series(std::iter::once(Polygon::new(pts, rgb(colour).filled())))
                        .map_err(de)?;
                }
            }
        }
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        let frame = PixelFrame {
            x_px: (xr.start, xr.end),
            y_px: (yr.start, yr.end),
            u_range,
            v_range,
        };
        let names = ["inside", "undecided", "outside"];
        let rows = (0..3)
            .map(|i| {
                (
                    Some(CERTIFIED_COLOURS[i]),
                    format!(
                        "{}: area {}, {} boxes",
                        names[i],
                        fmt_num(area[i].round()),
                        boxes[i],
                    ),
                )
            })
            .collect();
        draw_section_legend(&legend_area, "proven, in the plane", rows)?;
        Ok(CertifiedCounts { boxes, area, frame })
    }
}

picture_writers! {
    /// Writes a section through certified boxes as `format`: each box the
    /// plane cuts drawn as its rectangle, green where every point of the
    /// box is proven inside the workspace at the level, amber where it is
    /// undecided, light grey where it is proven outside, with the certified
    /// volume bounds in the title and a legend of the box counts and
    /// areas. Returns them.
    fn write_certified_section / write_certified_section_png / write_certified_section_svg(
        path, section: &CertifiedSection, title: &str, unit: Option<&str>; format
    ) -> CertifiedCounts {
        let path = path.as_ref();
        if section.cells.is_empty() {
            return Err(PlotError::input(path, "no boxes on the plane"));
        }
        if section.cells.iter().any(|(u, v, _)| !(u[0] < u[1] && v[0] < v[1])) {
            return Err(PlotError::input(path, "a box with an empty extent"));
        }
        let picture = CertifiedPicture {
            section,
            title,
            unit,
        };
        render(path, DEFAULT_SIZE, format, &picture)
    }
}

// ---------------------------------------------------------------------------
// Line plots
// ---------------------------------------------------------------------------

/// How the lines of a plot are told apart besides colour.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Marks {
    /// Solid lines with a marker (circle, triangle, square, cross) at every
    /// point.
    Markers,
    /// Line patterns (solid, dashed, dotted, long dashes), no markers.
    Dashes,
}

struct LinePlot<'a> {
    title: &'a str,
    x_label: &'a str,
    y_label: String,
    /// Series: legend text and points; a non-finite coordinate breaks the
    /// line.
    series: Vec<(&'a str, Vec<(f64, f64)>)>,
    marks: Marks,
    log_y: bool,
}

/// Continuous runs of finite points.
fn runs(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for &(x, y) in points {
        if x.is_finite() && y.is_finite() {
            cur.push((x, y));
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// A padded range covering `lo..hi`; a degenerate range is widened.
fn pad(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    if hi > lo {
        let d = (hi - lo) * frac;
        (lo - d, hi + d)
    } else {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        (lo - d, hi + d)
    }
}

/// The dash pattern (dash, gap) in pixels of series `i`; `None` = solid.
fn dash(i: usize) -> Option<(u32, u32)> {
    [None, Some((10, 6)), Some((2, 5)), Some((18, 6))][i % 4]
}

/// Draws the title centred in a band at the top of `root` and returns the
/// area below it. (Placed by hand: the bundled font's glyphs sit higher
/// than the layout box the drawing library reserves for a caption.)
fn draw_title<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> DrawResult<DrawingArea<DB, Shift>> {
    const BAND: u32 = 44;
    let (w, _) = root.dim_in_pixel();
    let (band, body) = root.split_vertically(BAND);
    let style = font(22.0).pos(Pos::new(HPos::Center, VPos::Top));
    band.draw(&Text::new(title.to_string(), (w as i32 / 2, 14), style))
        .map_err(de)?;
    Ok(body)
}

/// Height of one legend row, in pixels.
const LEGEND_ROW: i32 = 24;

/// Where the legend of a line plot goes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum LegendPlace {
    /// In a margin right of the plot area.
    Right,
    /// Under the x axis title (for long series names).
    Below,
}

/// Where the legend of `names` goes and the margin it needs there: right of
/// the plot while the longest text, the line sample and the gaps take at
/// most 28 % of the width, else below it.
fn legend_layout<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    names: &[&str],
) -> (LegendPlace, u32) {
    let text = names
        .iter()
        .map(|n| area.estimate_text_size(n, &font(15.0)).map_or(0, |s| s.0))
        .max()
        .unwrap_or(0);
    let (w, _) = area.dim_in_pixel();
    let right = (text + 75).max(90);
    if right * 100 <= w * 28 {
        (LegendPlace::Right, right)
    } else {
        (
            LegendPlace::Below,
            (LEGEND_ROW as u32) * names.len() as u32 + 14,
        )
    }
}

fn draw_line_plot<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    plot: &LinePlot<'_>,
    split_joins: bool,
) -> DrawResult<()> {
    root.fill(&WHITE).map_err(de)?;
    let body = draw_title(root, plot.title)?;
    let all: Vec<(f64, f64)> = plot
        .series
        .iter()
        .flat_map(|(_, p)| p.iter().copied())
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    let xmin = all.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let xmax = all.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
    let ymin = all.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let ymax = all.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    // Markers get room at the ends; a time axis spans the data exactly.
    let x_pad = if plot.marks == Marks::Markers {
        0.03
    } else {
        0.0
    };
    let (x0, x1) = if all.is_empty() {
        (0.0, 1.0)
    } else {
        pad(xmin, xmax, x_pad)
    };
    // On a log plot the series hold log10 of the values: the axis spans
    // whole decades with some room above and below the data.
    let (y0, y1) = match (all.is_empty(), plot.log_y) {
        (true, true) => (LOG_FLOOR.log10(), 0.0),
        (true, false) => (0.0, 1.0),
        (false, true) => ((ymin - 0.3).floor(), (ymax + 0.3).ceil()),
        (false, false) => pad(ymin, ymax, 0.05),
    };
    let names: Vec<&str> = plot.series.iter().map(|s| s.0).collect();
    let (place, room) = if names.is_empty() {
        (LegendPlace::Right, 20)
    } else {
        legend_layout(&body, &names)
    };
    let mut builder = ChartBuilder::on(&body);
    builder.margin(12);
    match place {
        LegendPlace::Right => builder.margin_right(room),
        LegendPlace::Below => builder.margin_bottom(room + 12),
    };
    let mut chart = builder
        .x_label_area_size(55)
        .y_label_area_size(85)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(de)?;
    let decades = (y1 - y0).round().max(1.0) as usize;
    let log_label = |v: &f64| {
        // Labels at whole decades only.
        if (v - v.round()).abs() < 1e-6 {
            format!("1e{}", v.round() as i64)
        } else {
            String::new()
        }
    };
    let lin_label = |v: &f64| fmt_num(*v);
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(plot.x_label)
        .y_desc(plot.y_label.as_str())
        .x_label_formatter(&lin_label)
        .label_style(font(15.0))
        .axis_desc_style(font(17.0))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.12));
    if plot.log_y {
        // One label per decade (or per few decades on a very tall range).
        let step = decades.div_ceil(16).max(1);
        mesh.y_labels(decades / step + 1)
            .y_label_formatter(&log_label);
    } else {
        mesh.y_label_formatter(&lin_label);
    }
    mesh.draw().map_err(de)?;
    draw_lines(&body, &mut chart, plot, split_joins, place)
}

/// Splits a pixel polyline into the pieces drawn with the dash pattern
/// `(dash, gap)` (`None`: one solid piece). The pattern runs on across the
/// vertices.
fn dash_pieces(pts: &[(i32, i32)], pattern: Option<(u32, u32)>) -> Vec<Vec<(i32, i32)>> {
    let Some((on, off)) = pattern else {
        return vec![pts.to_vec()];
    };
    let (on, off) = (on.max(1) as f64, off.max(1) as f64);
    let round = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
    let mut pieces = Vec::new();
    let mut cur: Vec<(i32, i32)> = Vec::new();
    let mut solid = true;
    let mut left = on;
    for w in pts.windows(2) {
        let a = (w[0].0 as f64, w[0].1 as f64);
        let b = (w[1].0 as f64, w[1].1 as f64);
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let at = |s: f64| (a.0 + (b.0 - a.0) * s / len, a.1 + (b.1 - a.1) * s / len);
        let mut s = 0.0;
        while s < len {
            let step = left.min(len - s);
            if solid {
                if cur.is_empty() {
                    cur.push(round(at(s)));
                }
                cur.push(round(at(s + step)));
            }
            s += step;
            left -= step;
            if left <= 1e-9 {
                if solid && !cur.is_empty() {
                    pieces.push(std::mem::take(&mut cur));
                }
                solid = !solid;
                left = if solid { on } else { off };
            }
        }
    }
    if cur.len() > 1 {
        pieces.push(cur);
    }
    pieces
}

/// Draws a polyline given in pixels of `area`, split into 2-point segments
/// when `split_joins` (the bitmap backend's thick-line joins break down at
/// the sharp spikes of error curves).
fn draw_px_line<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    px: &[(i32, i32)],
    pattern: Option<(u32, u32)>,
    style: ShapeStyle,
    split_joins: bool,
) -> DrawResult<()> {
    for piece in dash_pieces(px, pattern) {
        if split_joins {
            for w in piece.windows(2) {
                area.draw(&PathElement::new(vec![w[0], w[1]], style))
                    .map_err(de)?;
            }
        } else {
            area.draw(&PathElement::new(piece, style)).map_err(de)?;
        }
    }
    Ok(())
}

/// A marker of shape `shape % 4` (circle, triangle, square, cross) at the
/// pixel `p` of `area`.
fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: (i32, i32),
    shape: usize,
    colour: RGBColor,
) -> DrawResult<()> {
    let fill = colour.filled();
    match shape % 4 {
        0 => area.draw(&Circle::new(p, 4, fill)),
        1 => area.draw(&TriangleMarker::new(p, 6, fill)),
        2 => area.draw(&Rectangle::new(
            [(p.0 - 4, p.1 - 4), (p.0 + 4, p.1 + 4)],
            fill,
        )),
        _ => area.draw(&Cross::new(p, 5, colour.stroke_width(2))),
    }
    .map_err(de)
}

fn draw_lines<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
    chart: &mut Chart2d<'_, DB>,
    plot: &LinePlot<'_>,
    split_joins: bool,
    place: LegendPlace,
) -> DrawResult<()> {
    // Lines and markers are drawn in pixels, so a dash pattern runs on
    // along the whole line.
    let area = chart.plotting_area().strip_coord_spec();
    let (ax, ay) = area.get_base_pixel();
    let (aw, _) = area.dim_in_pixel();
    let style = |i: usize| {
        let colour = rgb(PALETTE[i % PALETTE.len()]);
        let pattern = match plot.marks {
            Marks::Dashes => dash(i),
            Marks::Markers => None,
        };
        (colour, pattern)
    };
    for (i, (_, points)) in plot.series.iter().enumerate() {
        let (colour, pattern) = style(i);
        for s in runs(points) {
            let px: Vec<(i32, i32)> = s
                .iter()
                .map(|p| {
                    let (x, y) = chart.backend_coord(p);
                    (x - ax, y - ay)
                })
                .collect();
            draw_px_line(&area, &px, pattern, colour.stroke_width(2), split_joins)?;
            if plot.marks == Marks::Markers {
                for &p in &px {
                    draw_marker(&area, p, i, colour)?;
                }
            }
        }
    }
    // The legend, in the margin kept for it.
    if plot.series.is_empty() {
        return Ok(());
    }
    let (bx, by) = body.get_base_pixel();
    let (bw, bh) = body.dim_in_pixel();
    let row = LEGEND_ROW;
    let height = 8 + row * plot.series.len() as i32;
    let (x0, y0, x1) = match place {
        LegendPlace::Right => (ax - bx + aw as i32 + 10, ay - by, bw as i32 - 4),
        LegendPlace::Below => (ax - bx, bh as i32 - height - 6, ax - bx + aw as i32),
    };
    body.draw(&Rectangle::new(
        [(x0, y0), (x1, y0 + height)],
        BLACK.mix(0.5).stroke_width(1),
    ))
    .map_err(de)?;
    for (i, (name, _)) in plot.series.iter().enumerate() {
        let (colour, pattern) = style(i);
        let y = y0 + 4 + row * i as i32 + row / 2;
        let sample = [(x0 + 8, y), (x0 + 44, y)];
        draw_px_line(body, &sample, pattern, colour.stroke_width(2), false)?;
        if plot.marks == Marks::Markers {
            draw_marker(body, (x0 + 26, y), i, colour)?;
        }
        let text = font(15.0).pos(Pos::new(HPos::Left, VPos::Center));
        body.draw(&Text::new(name.to_string(), (x0 + 52, y), text))
            .map_err(de)?;
    }
    Ok(())
}

impl Picture for LinePlot<'_> {
    type Output = ();

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        format: ImageFormat,
    ) -> DrawResult<()> {
        // The bitmap backend's thick-line joins break down at the sharp
        // spikes of error curves: PNG lines are drawn segment by segment.
        draw_line_plot(root, self, format == ImageFormat::Png)
    }
}

fn check_series_names(path: &Path, n: usize) -> Result<(), PlotError> {
    if n > 64 {
        return Err(PlotError::input(
            path,
            format!("{n} series: at most 64 can be told apart"),
        ));
    }
    Ok(())
}

fn sweep_plot<'a>(
    x_label: &'a str,
    series: &'a [(String, Vec<(f64, f64)>)],
    y_label: &'a str,
    title: &'a str,
) -> LinePlot<'a> {
    LinePlot {
        title,
        x_label,
        y_label: y_label.to_string(),
        series: series
            .iter()
            .map(|(n, p)| (n.as_str(), p.clone()))
            .collect(),
        marks: Marks::Markers,
        log_y: false,
    }
}

picture_writers! {
    /// Writes a parameter-sweep plot as `format`: one line per series (e.g.
    /// the workspace volume against a swept parameter, one line per value of
    /// a second parameter), a marker at every point, a legend of the series
    /// names. A non-finite coordinate leaves a gap.
    fn write_sweep_plot / write_sweep_plot_png / write_sweep_plot_svg(
        path, x_label: &str, series: &[(String, Vec<(f64, f64)>)], y_label: &str, title: &str,
        size: (u32, u32); format
    ) -> () {
        let path = path.as_ref();
        check_series_names(path, series.len())?;
        render(path, size, format, &sweep_plot(x_label, series, y_label, title))
    }
}

/// The time-series plot behind the error and line plots.
fn time_plot<'a>(
    path: &Path,
    title: &'a str,
    x_label: &'a str,
    t: &[f64],
    series: &'a [(String, Vec<f64>)],
    y_label: &str,
    log_y: bool,
) -> Result<LinePlot<'a>, PlotError> {
    check_series_names(path, series.len())?;
    for (name, ys) in series {
        if ys.len() != t.len() {
            return Err(PlotError::input(
                path,
                format!(
                    "series {name:?} has {} values for {} times",
                    ys.len(),
                    t.len()
                ),
            ));
        }
    }
    let y_label = if log_y {
        format!("{y_label} (values ≤ 0 drawn at {LOG_FLOOR:.0e})")
    } else {
        y_label.to_string()
    };
    let series = series
        .iter()
        .map(|(name, ys)| {
            let pts = t
                .iter()
                .zip(ys)
                .map(|(&x, &y)| {
                    // A log plot holds log10 of the values (a non-finite
                    // one leaves a gap).
                    let y = if !log_y {
                        y
                    } else if y <= 0.0 {
                        LOG_FLOOR.log10()
                    } else {
                        y.log10()
                    };
                    (x, y)
                })
                .collect();
            (name.as_str(), pts)
        })
        .collect();
    Ok(LinePlot {
        title,
        x_label,
        y_label,
        series,
        marks: Marks::Dashes,
        log_y,
    })
}

/// The time axis title of the error plots.
const TIME_LABEL: &str = "time t [s]";

picture_writers! {
    /// Writes a tracking-error plot (paper Figs. 2–5) as `format`: absolute
    /// error against time `t` on a logarithmic y axis, one line per series
    /// (e.g. α, β, γ in degrees, or x, y, z), told apart by colour and line
    /// pattern, with a legend. Values ≤ 0 are drawn at [`LOG_FLOOR`] (the
    /// axis title says so); NaN leaves a gap. Every series must have one
    /// value per time.
    fn write_error_plot / write_error_plot_png / write_error_plot_svg(
        path, title: &str, t: &[f64], series: &[(String, Vec<f64>)], y_label: &str,
        size: (u32, u32); format
    ) -> () {
        let path = path.as_ref();
        let plot = time_plot(path, title, TIME_LABEL, t, series, y_label, true)?;
        render(path, size, format, &plot)
    }
}

picture_writers! {
    /// Writes a plot of series against `x` on linear axes as `format` (e.g.
    /// the assembly-mode margin against time), one line per series told
    /// apart by colour and line pattern, with a legend. NaN leaves a gap.
    // The arguments of the PNG and SVG twins and the format.
    #[allow(clippy::too_many_arguments)]
    fn write_line_plot / write_line_plot_png / write_line_plot_svg(
        path, title: &str, x_label: &str, x: &[f64], series: &[(String, Vec<f64>)],
        y_label: &str, size: (u32, u32); format
    ) -> () {
        let path = path.as_ref();
        render(path, size, format, &time_plot(path, title, x_label, x, series, y_label, false)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(30099.0), "30099");
        assert_eq!(fmt_num(-12.5), "-12.5");
        assert_eq!(fmt_num(0.1 + 0.2), "0.3");
        assert_eq!(fmt_num(1e-12), "1.00e-12");
        assert_eq!(fmt_volume(108060.0), "108060");
        assert_eq!(fmt_volume(12345678.0), "12345678");
        assert_eq!(fmt_volume(0.125), "0.125");
    }

    #[test]
    fn shades_darken_with_level() {
        let g: Vec<u8> = (0..5)
            .map(|k| level_shade(k, 5).map(|c| c.0).unwrap_or(255))
            .collect();
        assert!(g.windows(2).all(|w| w[1] < w[0]));
        assert_eq!(g[0], GREY_LIGHT);
        assert_eq!(g[4], GREY_DARK);
        assert_eq!(level_shade(-1, 5), None);
        assert_eq!(level_shade(9, 5), level_shade(4, 5));
    }

    #[test]
    fn cells_tile_the_axis() {
        let e = cell_edges(&[0.0, 2.0, 4.0], 1.0);
        assert_eq!(e, vec![(-1.0, 1.0), (1.0, 3.0), (3.0, 5.0)]);
        assert_eq!(cell_edges(&[3.0], 2.0), vec![(2.0, 4.0)]);
    }
}
