//! The report page of a static FK comparison: the most reliable
//! formulation × method × start first (the highest success rate, then the
//! fewest wrong modes, then the shortest median time), the
//! `fk_static_summary` and `fk_static` tables, and the 3-D view of the
//! design.

use crate::error::Result;
use crate::report::{
    cell_f64, cell_text, fmt_num, length_unit, study_design_geometry, Answer, Page, PageTable,
    ResultsDir, View3d,
};
use crate::study::Study;

/// The page of a static FK comparison's results directory.
pub(crate) fn page(study: &Study, r: &ResultsDir) -> Result<Page> {
    let unit = length_unit(study);
    let mut page = Page::default();
    let Some(summary) = r.table("fk_static_summary")? else {
        page.answer.headline = "This results directory has no fk_static_summary table (.parquet or .csv): nothing to show".into();
        return Ok(page);
    };
    let key = |i: usize| {
        let f = |c: &str| cell_f64(&summary, c, i).filter(|v| !v.is_nan());
        (
            -f("success_rate").unwrap_or(f64::NEG_INFINITY),
            f("wrong_mode_rate").unwrap_or(f64::INFINITY),
            f("median_us").unwrap_or(f64::INFINITY),
        )
    };
    let best = (0..summary.height()).min_by(|&a, &b| {
        let (x, y) = (key(a), key(b));
        x.0.total_cmp(&y.0)
            .then(x.1.total_cmp(&y.1))
            .then(x.2.total_cmp(&y.2))
    });
    if let Some(i) = best {
        let name: Vec<String> = ["formulation", "method", "start"]
            .iter()
            .filter_map(|c| cell_text(&summary, c, i))
            .collect();
        let pct = |c: &str| cell_f64(&summary, c, i).map_or("?".into(), |v| fmt_num(100.0 * v));
        let mut figures = Vec::new();
        for c in [
            "formulation",
            "method",
            "start",
            "solves",
            "success_rate",
            "wrong_mode_rate",
            "median_iterations",
            "median_us",
            "p99_us",
            "max_position_error",
            "max_angle_error_deg",
        ] {
            if let Some(v) = cell_text(&summary, c, i) {
                figures.push((crate::report::with_unit(c, &unit), v));
            }
        }
        page.answer = Answer {
            headline: format!(
                "Most reliable: {}: {} % of solves converge to the right pose, {} % to a wrong mode, median {} µs per solve ({} combinations compared)",
                name.join(" + "),
                pct("success_rate"),
                pct("wrong_mode_rate"),
                cell_text(&summary, "median_us", i).unwrap_or_default(),
                summary.height()
            ),
            figures,
        };
    }
    page.tables.push(PageTable::new(
        &summary,
        "Formulation × method × start",
        "fk_static_summary.parquet",
        &unit,
    ));
    page.sources.push((
        "Summary table, answer".into(),
        "fk_static_summary.parquet".into(),
    ));
    if let Some(solves) = r.table("fk_static")? {
        let t = PageTable::new(&solves, "Every solve", "fk_static.parquet", &unit);
        if t.stride > 1 {
            page.notes.push(format!(
                "The solves table holds every {}th of its {} rows (the summary is over every solve); the full table is fk_static.parquet.",
                t.stride, t.rows_total
            ));
        }
        page.tables.push(t.with_key("design_id"));
        page.sources
            .push(("Solves table".into(), "fk_static.parquet".into()));
    }
    let designs: Vec<_> = (0..study.designs.len().min(crate::report::MAX_VIEW_DESIGNS))
        .filter_map(|id| study_design_geometry(study, id, &format!("design {id}")))
        .collect();
    page.view = View3d::of_first(designs, unit);
    Ok(page)
}
