//! The report page of a workspace study: the best design (the largest
//! volume V(ϑmax) among the designs built) first, the `designs` table (and
//! `required_worst`), the volume against each swept parameter, every
//! design's saved section, the best design's other pictures and the 3-D
//! view of the designs.

use super::report::{DESIGNS_TABLE, VOLUME};
use crate::error::Result;
use crate::report::{
    cell_f64, cell_text, design_pictures, first_section, length_unit, study_design_geometry,
    with_unit, Answer, Layer, Page, PageTable, Plot, ResultsDir, SectionGrid, View3d,
    MAX_VIEW_DESIGNS,
};
use crate::study::Study;

/// Figures of the best design shown in the answer, when its table has them.
const ANSWER_COLUMNS: &[&str] = &[
    VOLUME,
    "condition_max",
    "force_worst_max_n",
    "stiffness_min_n_per_um",
    "deflection_max_um",
    "payload_max_kg",
    "tool_speed_max_mm_s",
];

/// The page of a workspace study's results directory.
pub(crate) fn page(study: &Study, theta: f64, r: &ResultsDir) -> Result<Page> {
    let unit = length_unit(study);
    let mut page = Page::default();
    let Some(designs) = r.table(DESIGNS_TABLE)? else {
        page.answer.headline = format!("This results directory has no {DESIGNS_TABLE} table (.parquet or .csv): nothing to show");
        return Ok(page);
    };
    let swept = study.swept_keys();
    let ids = designs.unsigned("design_id").unwrap_or_default();
    let status = designs.texts("status").unwrap_or(&[]);
    let ok = |i: usize| status.get(i).is_none_or(|s| s.as_deref() == Some("ok"));
    let best = (0..designs.height())
        .filter(|&i| ok(i))
        .filter_map(|i| cell_f64(&designs, VOLUME, i).map(|v| (i, v)))
        .filter(|(_, v)| v.is_finite())
        .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)));
    let id_of = |i: usize| ids.get(i).copied().flatten().unwrap_or(i as u64);
    page.answer = match best {
        None => Answer {
            headline: "No design of the study could be built: see the status and error columns"
                .into(),
            figures: Vec::new(),
        },
        Some((i, v)) => {
            let values: Vec<String> = swept
                .iter()
                .filter_map(|k| Some(format!("{k} = {}", cell_text(&designs, k, i)?)))
                .collect();
            let mut figures = vec![("design_id".to_string(), id_of(i).to_string())];
            for k in &swept {
                if let Some(t) = cell_text(&designs, k, i) {
                    figures.push((with_unit(k, &unit), t));
                }
            }
            for c in ANSWER_COLUMNS {
                if let Some(t) = cell_text(&designs, c, i) {
                    figures.push((with_unit(c, &unit), t));
                }
            }
            Answer {
                headline: format!(
                    "Best design: {}{} with workspace volume V(ϑ ≤ {}°) = {} {unit}³ ({} of {} designs)",
                    if designs.height() == 1 { "the design".to_string() } else { format!("design {}", id_of(i)) },
                    if values.is_empty() { String::new() } else { format!(" ({})", values.join(", ")) },
                    crate::report::fmt_num(theta),
                    crate::report::fmt_num(v),
                    (0..designs.height()).filter(|&i| ok(i)).count(),
                    designs.height()
                ),
                figures,
            }
        }
    };
    page.tables
        .push(PageTable::new(&designs, "Designs", "designs.parquet", &unit).with_key("design_id"));
    page.sources
        .push(("Designs table, answer".into(), "designs.parquet".into()));
    if let Some(t) = r.table("required_worst")? {
        page.tables.push(PageTable::new(
            &t,
            "Where each statics figure is worst over the required workspace",
            "required_worst.parquet",
            &unit,
        ));
        page.sources.push((
            "Required workspace, worst poses".into(),
            "required_worst.parquet".into(),
        ));
    }
    // The volume against each swept parameter, a line per value of the next.
    for (k, key) in swept.iter().enumerate() {
        let other = swept.get((k + 1) % swept.len()).filter(|o| *o != key);
        let mut layer = Layer::line(DESIGNS_TABLE, key, VOLUME, "V");
        layer.points = false;
        if let Some(o) = other {
            layer.group = Some(o.clone());
            layer.label = format!("{o} =");
        }
        page.plots.push(Plot {
            id: format!("sweep_{key}"),
            title: format!(
                "Volume against {key}{}",
                other.map_or(String::new(), |o| format!(", one line per {o}"))
            ),
            x_label: with_unit(key, &unit),
            y_label: format!("V(ϑ ≤ {}°) ({unit}³)", crate::report::fmt_num(theta)),
            log_y: false,
            layers: vec![layer],
        });
        page.sources
            .push((format!("Volume against {key}"), "designs.parquet".into()));
    }
    let mut geometry = Vec::new();
    // The first designs, and the best one wherever it is.
    let mut shown: Vec<usize> = (0..designs.height().min(MAX_VIEW_DESIGNS)).collect();
    if let Some((b, _)) = best {
        if b >= MAX_VIEW_DESIGNS {
            shown.push(b);
        }
    }
    for i in shown {
        let id = id_of(i);
        let label = format!("design {id}");
        if let Some(g) = study_design_geometry(study, id as usize, &label) {
            geometry.push(g);
        }
        let pics = r.file(&format!("pictures/design_{id}"));
        if let Some(path) = first_section(&pics) {
            let file = format!(
                "pictures/design_{id}/{}",
                path.file_name().unwrap_or_default().to_string_lossy()
            );
            page.sections
                .push(SectionGrid::read(&path, &id.to_string(), &label, &file)?);
        }
    }
    if designs.height() > MAX_VIEW_DESIGNS {
        page.notes.push(format!(
            "The 3-D view and the sections hold the first {MAX_VIEW_DESIGNS} of {} designs, and the best.",
            designs.height()
        ));
    }
    if !page.sections.is_empty() {
        page.sources.push((
            "Workspace sections".into(),
            "pictures/design_N/section_*.parquet".into(),
        ));
    }
    if let Some((b, _)) = best {
        let rel = format!("pictures/design_{}", id_of(b));
        match design_pictures(r, &rel, &format!("design {}", id_of(b))) {
            Ok(p) => page.pictures = p,
            Err(e) => page
                .notes
                .push(format!("The saved pictures are not on the page: {e}")),
        }
        if !page.pictures.is_empty() {
            page.sources
                .push(("Pictures of the best design".into(), format!("{rel}/*.png")));
        }
    }
    if let Some(first) = geometry.first() {
        let selected = best.map_or(first.key.clone(), |(i, _)| id_of(i).to_string());
        page.view = Some(View3d::new(geometry, selected, unit));
    }
    Ok(page)
}
