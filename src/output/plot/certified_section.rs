//! The section through certified boxes: each box the plane cuts, coloured
//! by its class (proven inside, undecided, proven outside).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::backend::{
    de, draw_title, fmt_num, fmt_volume, render, rgb, Chart2d, DrawResult, Picture, Rgb,
    DEFAULT_SIZE,
};
use super::section::{draw_section_legend, section_chart, square_ranges, PixelFrame};
use super::{ImageFormat, PlotError};
use crate::workspace::certify::BoxClass;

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

/// The extent `(u_lo, u_hi, v_lo, v_hi)` of the section's boxes whose
/// class `keep` accepts (empty: infinite bounds the wrong way round).
fn extent(s: &CertifiedSection, keep: impl Fn(BoxClass) -> bool) -> (f64, f64, f64, f64) {
    s.cells.iter().filter(|c| keep(c.2)).fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |e, (u, v, _)| (e.0.min(u[0]), e.1.max(u[1]), e.2.min(v[0]), e.3.max(v[1])),
    )
}

/// The u and v extents shown: the boxes not proven outside, with a margin
/// of 10 % (within the extent of all boxes); all of them when every box is
/// outside.
fn shown_extent(s: &CertifiedSection) -> ((f64, f64), (f64, f64)) {
    let mut e = extent(s, |c| c != BoxClass::Outside);
    if !(e.0 < e.1 && e.2 < e.3) {
        e = extent(s, |_| true);
    }
    if !(e.0 < e.1 && e.2 < e.3) {
        e = (-1.0, 1.0, -1.0, 1.0);
    }
    let all = extent(s, |_| true);
    let (mu, mv) = (0.1 * (e.1 - e.0), 0.1 * (e.3 - e.2));
    let ue = ((e.0 - mu).max(all.0), (e.1 + mu).min(all.1));
    let ve = ((e.2 - mv).max(all.2), (e.3 + mv).min(all.3));
    (ue, ve)
}

/// Boxes per class, and the area in the plane proven inside, undecided and
/// proven outside (a cut box split by its polygons).
fn class_areas(s: &CertifiedSection) -> ([usize; 3], [f64; 3]) {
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
    (boxes, area)
}

/// Draws the boxes on the chart over `u_range` × `v_range`.
fn draw_boxes<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    s: &CertifiedSection,
    u_range: (f64, f64),
    v_range: (f64, f64),
) -> DrawResult<()> {
    let fill = |i: usize| rgb(CERTIFIED_COLOURS[i]).filled();
    // The boxes tile the grid box: its part of the plane in the outside
    // colour, then the inside and undecided boxes over it.
    let all = extent(s, |_| true);
    if all.0 < all.1 {
        let clip = |a: (f64, f64), r: (f64, f64)| (a.0.max(r.0), a.1.min(r.1));
        let (cu, cv) = (clip((all.0, all.1), u_range), clip((all.2, all.3), v_range));
        if cu.0 < cu.1 && cv.0 < cv.1 {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(cu.0, cv.0), (cu.1, cv.1)],
                    fill(2),
                )))
                .map_err(de)?;
        }
    }
    // (Every box not proven outside lies in the shown range.)
    let cells = s.cells.iter().filter(|(_, _, c)| *c != BoxClass::Outside);
    chart
        .draw_series(
            cells.map(|(u, v, c)| {
                Rectangle::new([(u[0], v[0]), (u[1], v[1])], fill(class_index(*c)))
            }),
        )
        .map_err(de)?;
    // Cut boxes: the outside colour, the part that can be inside over it,
    // the part proven inside over that.
    for (n, (u, v, _)) in s.cells.iter().enumerate() {
        let Some(Some((inner, outer))) = s.cuts.get(n) else {
            continue;
        };
        let rect = Rectangle::new([(u[0], v[0]), (u[1], v[1])], fill(2));
        chart.draw_series(std::iter::once(rect)).map_err(de)?;
        for (poly, class) in [(outer, 1), (inner, 0)] {
            if poly.len() >= 3 {
                let pts: Vec<(f64, f64)> = poly.iter().map(|p| (p[0], p[1])).collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(pts, fill(class))))
                    .map_err(de)?;
            }
        }
    }
    Ok(())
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
        let (ue, ve) = shown_extent(s);
        let (u_range, v_range) = square_ranges(&plot_area, &[ue], &[ve]);
        let labels = (s.u_label.as_str(), s.v_label.as_str());
        let mut chart = section_chart(&plot_area, labels, self.unit, u_range, v_range)?;
        let (boxes, area) = class_areas(s);
        draw_boxes(&mut chart, s, u_range, v_range)?;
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

/// Writes a section through certified boxes as `format`: each box the plane
/// cuts drawn as its rectangle, green where every point of the box is proven
/// inside the workspace at the level, amber where it is undecided, light
/// grey where it is proven outside, with the certified volume bounds in the
/// title and a legend of the box counts and areas. Returns them.
pub fn write_certified_section(
    path: impl AsRef<Path>,
    format: ImageFormat,
    section: &CertifiedSection,
    title: &str,
    unit: Option<&str>,
) -> Result<CertifiedCounts, PlotError> {
    let path = path.as_ref();
    if section.cells.is_empty() {
        return Err(PlotError::input(path, "no boxes on the plane"));
    }
    if section
        .cells
        .iter()
        .any(|(u, v, _)| !(u[0] < u[1] && v[0] < v[1]))
    {
        return Err(PlotError::input(path, "a box with an empty extent"));
    }
    let picture = CertifiedPicture {
        section,
        title,
        unit,
    };
    render(path, DEFAULT_SIZE, format, &picture)
}
