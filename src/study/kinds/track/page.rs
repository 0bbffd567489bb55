//! The report page of a tracking study: the worst error and any branch
//! switch first, the `track_summary` and `track_samples` tables, each
//! run's position and angle errors and assembly-mode margin against time
//! (Figs. 2–5), and the 3-D view of the tracked design.

use super::report::{SAMPLES_TABLE, SUMMARY_TABLE};
use crate::error::Result;
use crate::report::{
    cell_f64, cell_text, fmt_num, length_unit, study_design_geometry, Answer, Layer, Page,
    PageTable, Plot, ResultsDir, View3d,
};
use crate::study::Study;

const POSITION: [&str; 3] = ["err_x", "err_y", "err_z"];
const ANGLE: [&str; 3] = ["err_roll_deg", "err_pitch_deg", "err_yaw_deg"];
const RUN_LABEL: [&str; 4] = ["trajectory", "speed", "method", "predictor"];

/// The page of a tracking study's results directory.
pub(crate) fn page(study: &Study, r: &ResultsDir) -> Result<Page> {
    let unit = length_unit(study);
    let mut page = Page::default();
    let Some(summary) = r.table(SUMMARY_TABLE)? else {
        page.answer.headline = format!("This results directory has no {SUMMARY_TABLE} table (.parquet or .csv): nothing to show");
        return Ok(page);
    };
    let n = summary.height();
    let worst = |cols: &[&'static str]| {
        (0..n)
            .flat_map(|i| cols.iter().map(move |c| (i, *c)))
            .filter_map(|(i, c)| cell_f64(&summary, &format!("max_{c}"), i).map(|v| (i, c, v)))
            .filter(|x| !x.2.is_nan())
            .max_by(|a, b| a.2.total_cmp(&b.2))
    };
    let run_name = |i: usize| {
        let mut s = format!(
            "run {}",
            cell_text(&summary, "run_id", i).unwrap_or_default()
        );
        for c in RUN_LABEL {
            if let Some(v) = cell_text(&summary, c, i) {
                s.push_str(&format!(", {c} {v}"));
            }
        }
        s
    };
    let switches: Vec<(usize, f64)> = (0..n)
        .filter_map(|i| cell_f64(&summary, "branch_switches", i).map(|v| (i, v)))
        .filter(|(_, v)| *v > 0.0)
        .collect();
    let total: f64 = switches.iter().map(|s| s.1).sum();
    let mut figures = Vec::new();
    let mut headline = String::from("Worst error:");
    if let Some((i, c, v)) = worst(&POSITION) {
        headline.push_str(&format!(
            " position {} {unit} ({c}, {})",
            fmt_num(v),
            run_name(i)
        ));
        figures.push((format!("worst position error ({unit})"), fmt_num(v)));
    }
    if let Some((i, c, v)) = worst(&ANGLE) {
        headline.push_str(&format!("; angle {}° ({c}, {})", fmt_num(v), run_name(i)));
        figures.push(("worst angle error (°)".into(), fmt_num(v)));
    }
    if switches.is_empty() {
        headline.push_str(". No branch switch in any run");
    } else {
        let runs: Vec<String> = switches.iter().map(|&(i, _)| run_name(i)).collect();
        headline.push_str(&format!(
            ". {} branch switch{} in {} of {n} runs: {}",
            fmt_num(total),
            if total == 1.0 { "" } else { "es" },
            switches.len(),
            runs.join("; ")
        ));
    }
    figures.push(("runs".into(), n.to_string()));
    figures.push(("branch switches".into(), fmt_num(total)));
    page.answer = Answer { headline, figures };
    page.tables.push(
        PageTable::new(&summary, "Runs", "track_summary.parquet", &unit).with_key("design_id"),
    );
    page.sources
        .push(("Runs table, answer".into(), "track_summary.parquet".into()));
    if let Some(samples) = r.table(SAMPLES_TABLE)? {
        let t = PageTable::new(&samples, "Samples", "track_samples.parquet", &unit);
        if t.stride > 1 {
            page.notes.push(format!(
                "The samples table and its plots hold every {}th of its {} rows (the answer and the runs table are from every sample); the full table is track_samples.parquet.",
                t.stride, t.rows_total
            ));
        }
        page.tables.push(t.with_key("design_id"));
        let errors = |id: &str, title: &str, cols: &[&str], label: String| {
            let mut l = Layer::line(SAMPLES_TABLE, "t", cols[0], "run");
            l.y = cols.iter().map(|c| c.to_string()).collect();
            l.group = Some("run_id".into());
            Plot {
                id: id.into(),
                title: title.into(),
                x_label: "t (s)".into(),
                y_label: label,
                log_y: true,
                layers: vec![l],
            }
        };
        page.plots.push(errors(
            "position_error",
            "Position error against time, one line per run (the largest of |err_x|, |err_y|, |err_z|)",
            &POSITION,
            format!("position error ({unit})"),
        ));
        page.plots.push(errors(
            "angle_error",
            "Angle error against time, one line per run (the largest of |roll|, |pitch|, |yaw| errors)",
            &ANGLE,
            "angle error (°)".into(),
        ));
        let has_margin = samples
            .floats("mode_margin")
            .is_some_and(|v| v.iter().any(Option::is_some));
        if has_margin {
            let mut l = Layer::line(SAMPLES_TABLE, "t", "mode_margin", "run");
            l.group = Some("run_id".into());
            page.plots.push(Plot {
                id: "mode_margin".into(),
                title: "Assembly-mode margin against time, one line per run".into(),
                x_label: "t (s)".into(),
                y_label: "mode margin".into(),
                log_y: false,
                layers: vec![l],
            });
        }
        page.sources.push((
            "Error and mode-margin plots".into(),
            "track_samples.parquet".into(),
        ));
    }
    let mut ids: Vec<u64> = summary
        .unsigned("design_id")
        .unwrap_or_default()
        .into_iter()
        .flatten()
        .collect();
    ids.sort_unstable();
    ids.dedup();
    let designs: Vec<_> = ids
        .iter()
        .filter_map(|&id| study_design_geometry(study, id as usize, &format!("design {id}")))
        .collect();
    page.view = View3d::of_first(designs, unit);
    Ok(page)
}
