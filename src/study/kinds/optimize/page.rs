//! The report page of an optimisation study: the best design (one
//! objective) or the front and its chosen design (several) first, the
//! `pareto` and `evaluations` tables (and `required_worst`), the
//! convergence of each objective, the Pareto front whose points show
//! their designs, the chosen design's saved section and the 3-D view of
//! the front's designs.

use super::report::{EVALUATIONS_TABLE, PARETO_TABLE};
use crate::error::Result;
use crate::report::{
    cell_f64, cell_text, design_pictures, first_section, length_unit, with_unit, Answer,
    DesignGeometry, Layer, Page, PageTable, Plot, ResultsDir, SectionGrid, View3d,
    MAX_VIEW_DESIGNS,
};
use crate::study::Study;
use crate::table::Table;

/// An objective as the page needs it: its column and whether larger is better.
pub(crate) struct PageObjective {
    /// The metric's column.
    pub name: String,
    /// Larger is better.
    pub maximize: bool,
}

/// The evaluation `best.yaml` names in its first line (`(evaluation N,`).
fn best_eval_id(r: &ResultsDir) -> Option<u64> {
    let text = std::fs::read_to_string(r.file("best.yaml")).ok()?;
    let first = text.lines().next()?;
    let rest = &first[first.find("(evaluation ")? + "(evaluation ".len()..];
    rest.split(|c: char| !c.is_ascii_digit())
        .next()?
        .parse()
        .ok()
}

/// The geometry of row `i` of an evaluations-like table: the study's base
/// design with the searched values of the row.
fn row_geometry(study: &Study, vars: &[&str], t: &Table, i: usize) -> Option<DesignGeometry> {
    let mut spec = study.file.design.clone();
    for v in vars {
        spec.set(v, cell_f64(t, v, i)?).ok()?;
    }
    let design = spec.build(None).ok()?;
    let id = cell_text(t, "eval_id", i)?;
    Some(DesignGeometry::new(
        &design,
        &id,
        &format!("evaluation {id}"),
    ))
}

/// The page of an optimisation study's results directory.
pub(crate) fn page(
    study: &Study,
    objectives: &[PageObjective],
    vars: &[&str],
    r: &ResultsDir,
) -> Result<Page> {
    let unit = length_unit(study);
    let mut page = Page::default();
    let (Some(evaluations), pareto) = (r.table(EVALUATIONS_TABLE)?, r.table(PARETO_TABLE)?) else {
        page.answer.headline =
            "This results directory has no evaluations table (.parquet or .csv): nothing to show"
                .into();
        return Ok(page);
    };
    let front = pareto.unwrap_or_else(|| Table::new(PARETO_TABLE));
    let best_id = best_eval_id(r);
    let front_ids = front.unsigned("eval_id").unwrap_or_default();
    let best_row = best_id.and_then(|b| front_ids.iter().position(|x| *x == Some(b)));
    let obj_text = |t: &Table, i: usize| -> Vec<String> {
        objectives
            .iter()
            .map(|o| {
                let unit = crate::report::unit_of(&o.name, &unit)
                    .map_or(String::new(), |u| format!(" {u}"));
                format!(
                    "{} = {}{unit}",
                    o.name,
                    cell_text(t, &o.name, i).unwrap_or_default()
                )
            })
            .collect()
    };
    let feasible = evaluations.column("feasible").map_or(0, |_| {
        (0..evaluations.height())
            .filter(|&i| cell_text(&evaluations, "feasible", i).as_deref() == Some("true"))
            .count()
    });
    let mut figures = Vec::new();
    let headline = match best_row {
        None => format!(
            "No feasible design among {} evaluations (no best.yaml): see the violation columns",
            evaluations.height()
        ),
        Some(i) => {
            figures.push((
                "chosen design: eval_id".to_string(),
                best_id.unwrap_or_default().to_string(),
            ));
            for o in objectives {
                if let Some(v) = cell_text(&front, &o.name, i) {
                    figures.push((
                        format!(
                            "{} ({}) {}",
                            o.name,
                            if o.maximize { "max" } else { "min" },
                            unit_suffix(&o.name, &unit)
                        ),
                        v,
                    ));
                }
            }
            for v in vars
                .iter()
                .filter(|v| objectives.iter().all(|o| o.name != **v))
            {
                if let Some(x) = cell_text(&front, v, i) {
                    figures.push((with_unit(v, &unit), x));
                }
            }
            if objectives.len() == 1 {
                format!(
                    "Best design: evaluation {} with {} ({feasible} of {} evaluations feasible); its design file is best.yaml",
                    best_id.unwrap_or_default(),
                    obj_text(&front, i).join(", "),
                    evaluations.height()
                )
            } else {
                format!(
                    "Pareto front of {} designs ({feasible} of {} evaluations feasible); the chosen one, closest to the ideal point with each objective scaled to the front's range, is evaluation {} with {}; its design file is best.yaml",
                    front.height(),
                    evaluations.height(),
                    best_id.unwrap_or_default(),
                    obj_text(&front, i).join(", ")
                )
            }
        }
    };
    page.answer = Answer { headline, figures };
    page.tables.push(
        PageTable::new(
            &front,
            if objectives.len() > 1 {
                "Pareto front"
            } else {
                "Best design"
            },
            "pareto.parquet",
            &unit,
        )
        .with_key("eval_id"),
    );
    let every = PageTable::new(
        &evaluations,
        "Every evaluation",
        "evaluations.parquet",
        &unit,
    );
    if every.stride > 1 {
        page.notes.push(format!(
            "The evaluations table and the convergence and front plots hold every {}th of its {} evaluations (the answer and the front table are from every evaluation); the full table is evaluations.parquet.",
            every.stride, every.rows_total
        ));
    }
    page.tables.push(every.with_key("eval_id"));
    page.sources
        .push(("Front table, answer".into(), "pareto.parquet".into()));
    page.sources.push((
        "Evaluations table, convergence".into(),
        "evaluations.parquet".into(),
    ));
    if let Some(t) = r.table("required_worst")? {
        page.tables.push(
            PageTable::new(
                &t,
                "Where each statics figure is worst over the required workspace",
                "required_worst.parquet",
                &unit,
            )
            .with_key("eval_id"),
        );
        page.sources.push((
            "Required workspace, worst poses".into(),
            "required_worst.parquet".into(),
        ));
    }
    let mut convergence = Vec::new();
    for o in objectives {
        let mut all = Layer::points(EVALUATIONS_TABLE, "eval_id", &o.name, "feasible evaluation");
        all.filter = Some(("feasible".into(), true.into()));
        all.link = Some("eval_id".into());
        let mut run = Layer::line(EVALUATIONS_TABLE, "eval_id", &o.name, "best so far");
        run.filter = Some(("feasible".into(), true.into()));
        run.running = Some(if o.maximize { "max" } else { "min" }.into());
        convergence.push(Plot {
            id: format!("convergence_{}", o.name),
            title: format!(
                "Convergence: {} of each feasible evaluation and the best so far",
                o.name
            ),
            x_label: "eval_id".into(),
            y_label: format!("{} {}", o.name, unit_suffix(&o.name, &unit)),
            log_y: false,
            layers: vec![all, run],
        });
    }
    if let [a, b, ..] = objectives {
        let mut all = Layer::points(EVALUATIONS_TABLE, &a.name, &b.name, "feasible evaluation");
        all.filter = Some(("feasible".into(), true.into()));
        all.link = Some("eval_id".into());
        let mut f = Layer::points(PARETO_TABLE, &a.name, &b.name, "front");
        f.link = Some("eval_id".into());
        page.plots.push(Plot {
            id: "pareto".into(),
            title: format!(
                "Pareto front: {} against {} (click a point to show its design)",
                b.name, a.name
            ),
            x_label: format!("{} {}", a.name, unit_suffix(&a.name, &unit)),
            y_label: format!("{} {}", b.name, unit_suffix(&b.name, &unit)),
            log_y: false,
            layers: vec![all, f],
        });
        page.sources.push((
            "Pareto front plot".into(),
            "pareto.parquet, evaluations.parquet".into(),
        ));
    }
    page.plots.extend(convergence);
    let mut designs: Vec<DesignGeometry> = (0..front.height().min(MAX_VIEW_DESIGNS))
        .filter_map(|i| row_geometry(study, vars, &front, i))
        .collect();
    // The chosen design is shown wherever it is on the front.
    if let Some(b) = best_id {
        let key = b.to_string();
        if !designs.iter().any(|g| g.key == key) {
            if let Some(g) = (MAX_VIEW_DESIGNS..front.height())
                .filter_map(|i| row_geometry(study, vars, &front, i))
                .find(|g| g.key == key)
            {
                designs.push(g);
            }
        }
    }
    if front.height() > MAX_VIEW_DESIGNS {
        page.notes.push(format!(
            "The 3-D view holds the first {MAX_VIEW_DESIGNS} designs of the front's {}, and the chosen one.",
            front.height()
        ));
    }
    if let (Some(id), Some(path)) = (best_id, first_section(&r.file("pictures/best"))) {
        let file = format!(
            "pictures/best/{}",
            path.file_name().unwrap_or_default().to_string_lossy()
        );
        page.sections.push(SectionGrid::read(
            &path,
            &id.to_string(),
            &format!("evaluation {id} (best.yaml)"),
            &file,
        )?);
        page.sources
            .push(("Workspace section of the chosen design".into(), file));
    }
    if let Some(id) = best_id {
        match design_pictures(r, "pictures/best", &format!("evaluation {id}")) {
            Ok(p) => page.pictures = p,
            Err(e) => page
                .notes
                .push(format!("The saved pictures are not on the page: {e}")),
        }
        if !page.pictures.is_empty() {
            page.sources.push((
                "Pictures of the chosen design".into(),
                "pictures/best/*.png".into(),
            ));
        }
    }
    if let Some(first) = designs.first() {
        let selected = best_id.map_or(first.key.clone(), |b| b.to_string());
        page.view = Some(View3d::new(designs, selected, unit));
    }
    Ok(page)
}

/// `(unit)` of a column, or nothing.
fn unit_suffix(name: &str, unit: &str) -> String {
    crate::report::unit_of(name, unit).map_or(String::new(), |u| format!("({u})"))
}
