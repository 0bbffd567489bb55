//! The paper's studies, embedded, and the comparison of their results with
//! the paper's figures: Table 1 and Table 2 volumes (§6) and the tracking
//! errors of movements A and B (§4, Figs. 2–5).

use std::path::{Path, PathBuf};

use super::kinds::track::{max_errors, TrackRun, TrackStudy};
use super::kinds::workspace::WorkspaceStudy;
use super::runner::{run_kind_of, Progress, RunOptions};
use super::{KindSettings, Study};
use crate::error::{Error, Result};

/// The embedded paper studies: (file name, text).
pub(crate) const PAPER_STUDIES: [(&str, &str); 6] = [
    ("table1.yaml", include_str!("../../studies/table1.yaml")),
    ("table2.yaml", include_str!("../../studies/table2.yaml")),
    (
        "table2_beta105.yaml",
        include_str!("../../studies/table2_beta105.yaml"),
    ),
    ("track_A.yaml", include_str!("../../studies/track_A.yaml")),
    ("track_B.yaml", include_str!("../../studies/track_B.yaml")),
    (
        "track_B_accel.yaml",
        include_str!("../../studies/track_B_accel.yaml"),
    ),
];

/// The published volumes: Table 1 (model 1) and Table 2 (model 2) under
/// the text's reading and under the layout that reaches the figure (β =
/// 105°: neighbouring struts meet at the home pose, so it holds only for
/// struts of zero thickness, which is what the tables use).
const PAPER_VOLUMES: [(&str, f64); 3] = [
    ("Table 1: volume V", 30099.0),
    ("Table 2: volume V", 108060.0),
    ("Table 2 (β = 105°, zero-thickness struts)", 108060.0),
];

/// One line of the comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The figure or table.
    pub figure: String,
    /// What the paper reports.
    pub paper: String,
    /// What we get.
    pub ours: String,
    /// How they compare.
    pub verdict: String,
}

fn embedded(i: usize) -> Result<Study> {
    let (name, text) = PAPER_STUDIES[i];
    Study::from_yaml(text).map_err(|e| Error::Internal(format!("embedded study {name}: {e}")))
}

/// Runs the embedded studies into `out/NAME` and compares them with the paper.
pub fn reproduce(out: &Path, progress: &dyn Progress) -> Result<Vec<Comparison>> {
    let mut lines = Vec::new();
    for (i, (label, paper)) in PAPER_VOLUMES.iter().enumerate() {
        let study = embedded(i)?;
        let opts = RunOptions {
            out: Some(out.join(&study.file.name)),
            ..RunOptions::default()
        };
        let KindSettings::Workspace(settings) = &study.file.settings else {
            return Err(Error::Internal(format!("{label}: not a workspace study")));
        };
        let (_, rows) = run_kind_of::<WorkspaceStudy>(&study, settings, &opts, progress)?;
        let row = rows.first();
        let ours = row.and_then(|r| r.volume).unwrap_or(f64::NAN);
        let proven = row.and_then(|r| Some((*r.volumes_inner.last()?, *r.volumes_outer.last()?)));
        let verdict = format!("{:+.1} %", 100.0 * (ours - paper) / paper);
        lines.push(match proven {
            Some((lo, hi)) => Comparison {
                figure: (*label).into(),
                paper: format!("{paper}"),
                ours: format!("{ours} (proven {lo:.0}–{hi:.0})"),
                verdict: format!(
                    "{verdict}; the paper's figure is {}",
                    if *paper < lo {
                        "below the proven bounds"
                    } else if *paper > hi {
                        "above the proven bounds"
                    } else {
                        "within the proven bounds"
                    }
                ),
            },
            None => Comparison {
                figure: (*label).into(),
                paper: format!("{paper}"),
                ours: format!("{ours}"),
                verdict,
            },
        });
    }
    for i in PAPER_VOLUMES.len()..PAPER_STUDIES.len() {
        let study = embedded(i)?;
        let opts = RunOptions {
            out: Some(out.join(PAPER_STUDIES[i].0.trim_end_matches(".yaml"))),
            base_dir: PathBuf::from("."),
            ..RunOptions::default()
        };
        let KindSettings::Track(settings) = &study.file.settings else {
            return Err(Error::Internal(format!(
                "{}: not a tracking study",
                PAPER_STUDIES[i].0
            )));
        };
        let (_, runs) = run_kind_of::<TrackStudy>(&study, settings, &opts, progress)?;
        lines.extend(runs.iter().filter_map(track_comparison));
    }
    write_comparison(out, &lines, progress)?;
    Ok(lines)
}

/// The comparison as the table `paper_vs_ours` in `out` (Parquet and CSV)
/// and the page of `out` that shows it first and links each study's page.
fn write_comparison(out: &Path, lines: &[Comparison], progress: &dyn Progress) -> Result<()> {
    let mut t = crate::table::Table::new(crate::report::PAPER_VS_OURS_TABLE);
    t.col("figure", lines.iter().map(|l| l.figure.as_str()));
    t.col("paper", lines.iter().map(|l| l.paper.as_str()));
    t.col("ours", lines.iter().map(|l| l.ours.as_str()));
    t.col("verdict", lines.iter().map(|l| l.verdict.as_str()));
    crate::output::tables::write_table(
        out,
        &t,
        &[crate::output::Format::Parquet, crate::output::Format::Csv],
        &[],
    )?;
    if let Err(e) = crate::report::write_report(out, None) {
        progress.note(&crate::study::runner::report_failed(out, &e));
    }
    Ok(())
}

/// The paper's statement for a tracking run, and ours.
fn track_comparison(run: &TrackRun) -> Option<Comparison> {
    let (info, s) = (&run.info, &run.summary);
    let (p, ang) = max_errors(s);
    let worst = p.max(ang);
    let (figure, paper, ok) = match (info.trajectory.as_str(), info.predictor.name(), info.speed) {
        ("A", "none", _) => (
            "movement A, NR+F3: max abs error".to_string(),
            "≤ 1e-12",
            worst <= 1e-12,
        ),
        ("B", "none", 1.0) => (
            "movement B, NR+F3, no predictor".to_string(),
            "may follow an equivalent trajectory",
            true,
        ),
        ("B", "none", _) => return None,
        ("B", pred, k) if k < 8.0 => (
            format!("movement B ×{k}, predictor {pred}"),
            "< 1e-11, right branch",
            worst < 1e-11 && s.branch_switches == 0,
        ),
        ("B", pred, k) => (
            format!("movement B ×{k}, predictor {pred}"),
            "significant errors, right branch",
            s.branch_switches == 0,
        ),
        _ => return None,
    };
    let verdict = match (info.predictor.name(), info.speed) {
        ("none", _) if info.trajectory == "B" => match s.switches.first() {
            None => "no switch on this design".to_string(),
            Some(w) => format!("switches at t = {:.3} s", w.t),
        },
        (_, k) if k >= 8.0 && worst < 1e-11 => "right branch; errors stay small".to_string(),
        _ if ok => "agrees".to_string(),
        _ => "differs".to_string(),
    };
    Some(Comparison {
        figure,
        paper: paper.into(),
        ours: format!(
            "pos {p:.1e}, angle {ang:.1e}°, {} switches",
            s.branch_switches
        ),
        verdict,
    })
}
