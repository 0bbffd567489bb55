//! `stewart workspace`: one design's workspace volume for every ϑ level,
//! optionally with the per-point table and the pictures.

use serde_json::json;
use stewart::geometry::Design;
use stewart::statics::{Figure, ToolTwist};
use stewart::tasks::in_cli_words;
use stewart::tasks::workspace::{
    WorkspaceAnswer, WorkspaceObserver, WorkspaceOutputs, WorkspaceRequest, WorkspaceStatics,
};
use stewart::workspace::certify::CertifyProgress;
use stewart::workspace::statics_levels::{level_column, LevelFigures};
use stewart::workspace::{DistanceSolver, Tilt, WorkspaceSettings, WorkspaceSummary};
use stewart::{Error, Result};

use super::{
    bad, load_design_file, parse_list, print_json, DistanceSolverArg, TiltArg, WorkspaceArgs,
};

/// The settings from the command line, validated (messages name the flags).
fn settings(a: &WorkspaceArgs) -> Result<WorkspaceSettings> {
    let spins = match &a.spin_search {
        Some(s) => parse_list("spin-search", s, s.split(',').count()).map_err(bad)?,
        None => Vec::new(),
    };
    let settings = WorkspaceSettings {
        grid_step: a.grid_step,
        theta_max_deg: a.theta_max,
        theta_step_deg: a.theta_step,
        azimuths: super::whole_flag("azimuths", a.azimuths)?,
        strut_diameter: a.strut_diameter,
        distance_solver: match a.distance_solver {
            DistanceSolverArg::ClosedForm => DistanceSolver::ClosedForm,
            DistanceSolverArg::Clarabel => DistanceSolver::Clarabel,
        },
        spin_search_deg: spins,
        tilt: match a.tilt {
            TiltArg::Rpy => Tilt::Rpy,
            TiltArg::AxisAngle => Tilt::AxisAngle,
        },
        condition: a.condition,
        max_condition: a.max_condition,
        max_points: super::whole_flag("max-points", a.max_points)? as u64,
        certify: a.certify,
        certify_gap: a.gap.unwrap_or(0.01),
        certify_max_boxes: super::whole_flag("certify-max-boxes", a.certify_max_boxes)? as u64,
        certify_boxes: false,
        statics: false,
        statics_twist: None,
        color_by: None,
    };
    if a.gap.is_some() && !(a.certify || a.boxes.is_some()) {
        return Err(bad(
            "--gap sets the certified bounds' gap: add --certify (or --boxes FILE)",
        ));
    }
    Ok(settings)
}

/// The section plane from `--section x=V`.
fn section(a: &WorkspaceArgs) -> Result<(char, f64)> {
    let parsed = a.section.split_once('=').and_then(|(ax, v)| {
        let ax = ax.trim();
        let v = v.trim().parse::<f64>().ok().filter(|v| v.is_finite())?;
        matches!(ax, "x" | "y" | "z").then(|| (ax.chars().next().unwrap_or('x'), v))
    });
    parsed.ok_or_else(|| {
        bad(format!(
            "invalid value for `--section`: {:?} (allowed: x=V, y=V or z=V with a finite V)",
            a.section
        ))
    })
}

/// The statics of `--statics`, `--twist`, `--color-by`, from the design
/// file's inputs (`None` without `--statics` or `--color-by`).
fn statics(
    a: &WorkspaceArgs,
    file: &stewart::study::DesignFile,
) -> Result<Option<WorkspaceStatics>> {
    let color_by = match &a.color_by {
        None => None,
        Some(name) => Some(Figure::named(name.trim()).ok_or_else(|| {
            bad(format!(
                "invalid value for `--color-by`: {name:?} (allowed: {})",
                Figure::columns_list()
            ))
        })?),
    };
    let on = a.statics || color_by.is_some();
    if !on {
        if a.twist.is_some() {
            return Err(bad(
                "--twist sets the tool twist of the statics figures: add --statics",
            ));
        }
        return Ok(None);
    }
    let inputs = file.inputs;
    // With --color-by alone the request names the figure and what it needs.
    if a.statics && !inputs.has_any() {
        return Err(Error::invalid(
            "--statics",
            file.name.as_str(),
            "a design file with a load section or actuators (docs/design-files.md#datasheet-inputs-units-load-actuators); this design has neither",
        ));
    }
    let twist = match &a.twist {
        None => None,
        Some(t) => {
            let v = parse_list("twist", t, 2).map_err(bad)?;
            Some(ToolTwist {
                speed_mm_s: v[0],
                rate_deg_s: v[1],
            })
        }
    };
    Ok(Some(WorkspaceStatics {
        inputs,
        twist,
        color_by,
    }))
}

pub fn workspace(a: &WorkspaceArgs) -> Result<()> {
    let file = load_design_file(&a.source)?;
    let statics = statics(a, &file)?;
    let (name, design) = (file.name, file.design);
    let mut request = WorkspaceRequest {
        design: &design,
        name: &name,
        settings: settings(a)?,
        outputs: WorkspaceOutputs {
            points: a.points.clone(),
            pictures: a.pictures.clone(),
            boxes: a.boxes.clone(),
            keep_slabs: false,
            ..Default::default()
        },
        statics,
    };
    // Everything is checked before any work: the settings and outputs,
    // then the section plane.
    request.check().map_err(in_cli_words)?;
    request.outputs.section = section(a)?;
    if let Some(n) = a.threads {
        let n = super::whole_flag("threads", n)?;
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .ok();
    }
    let observer = Terminal {
        bar: std::sync::Mutex::new(Some(super::TermBar::new("points"))),
        spinner: std::sync::OnceLock::new(),
        pictures: a.pictures.as_deref(),
    };
    let answer = request.run(&observer).map_err(in_cli_words);
    observer.clear_bar();
    if let Some(s) = observer.spinner.into_inner() {
        s.finish();
    }
    let answer = answer?;
    report_files(a, &answer);
    if a.json {
        let mut v = summary_json(&name, &answer.summary, answer.grid_seconds);
        if let Some(l) = &answer.statics {
            add_statics_json(&mut v, l, request.statics.as_ref());
        }
        print_json(&v)?;
    } else {
        print_summary(
            &name,
            &design,
            &request.settings,
            &answer.summary,
            answer.grid_seconds,
        );
        if let Some(l) = &answer.statics {
            print_statics(l);
        }
    }
    budget_refusal(&answer.summary, &request.settings)
}

/// A certification stopped at its box budget: everything computed is
/// printed (and written), then the run ends with exit status 2 naming
/// the flag to raise.
fn budget_refusal(s: &WorkspaceSummary, settings: &WorkspaceSettings) -> Result<()> {
    let Some(c) = s.certificate.as_ref().filter(|c| c.budget_reached) else {
        return Ok(());
    };
    let worst = c.levels.iter().map(|l| l.gap).fold(0.0, f64::max);
    Err(Error::invalid(
        "--certify-max-boxes",
        settings.certify_max_boxes,
        format!(
            "more boxes for a gap of {} % here: the budget was reached after {} boxes with a gap of {} at the worst level (the bounds above are proven; raise --certify-max-boxes, or ask for a larger --gap)",
            stewart::numbers::number(100.0 * settings.certify_gap),
            c.boxes_classified,
            if worst.is_finite() { format!("{:.2} %", 100.0 * worst) } else { "∞ (no inner volume yet)".into() }
        ),
    ))
}

/// The statics figures in the JSON: each level gains its figures, and
/// `statics` lists the figures (column, unit, label) and the twist.
fn add_statics_json(v: &mut serde_json::Value, l: &LevelFigures, st: Option<&WorkspaceStatics>) {
    if let Some(levels) = v["levels"].as_array_mut() {
        for (k, level) in levels.iter_mut().enumerate() {
            for &f in &l.figures {
                // An unbounded figure (a singular pose in the level) is
                // "inf", as in `stewart statics --json`; null: no node.
                level[level_column(f)] = l
                    .get(k, f)
                    .map_or(serde_json::Value::Null, super::json_number);
            }
        }
    }
    let figures: Vec<_> = l
        .figures
        .iter()
        .map(|&f| json!({"column": level_column(f), "figure": f.key(), "unit": f.unit(), "label": f.label()}))
        .collect();
    let twist = st
        .and_then(|s| s.twist)
        .map(|t| json!({"speed_mm_s": t.speed_mm_s, "rate_deg_s": t.rate_deg_s}));
    v["statics"] = json!({"figures": figures, "twist": twist});
}

/// A value for the statics table: 4 significant digits, `-` for none.
fn cell(v: Option<f64>) -> String {
    match v {
        None => "-".into(),
        Some(v) if !v.is_finite() || v == 0.0 => format!("{v}"),
        Some(v) => {
            let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 9) as usize;
            if v.abs() >= 1e-3 && v.abs() < 1e7 {
                format!("{v:.digits$}")
            } else {
                format!("{v:.3e}")
            }
        }
    }
}

/// The per-level statics table.
fn print_statics(l: &LevelFigures) {
    if l.figures.is_empty() {
        outln!("statics: no figure (the design's inputs give none)");
        return;
    }
    outln!(
        "statics per level: the worst over the points of the level and the directions up to its ϑ"
    );
    let names: Vec<String> = l.figures.iter().map(|&f| level_column(f)).collect();
    let widths: Vec<usize> = names.iter().map(|n| n.len().max(10)).collect();
    out!("{:>10}", "theta_deg");
    for (n, w) in names.iter().zip(&widths) {
        out!(" {n:>w$}");
    }
    outln!();
    for (k, t) in l.rings_deg.iter().enumerate() {
        out!("{t:>10}");
        for (&f, w) in l.figures.iter().zip(&widths) {
            out!(" {:>w$}", cell(l.get(k, f)));
        }
        outln!();
    }
}

/// The grid's progress bar and then the certification's spinner, on a
/// terminal; says where the pictures went once the grid is done.
struct Terminal<'a> {
    bar: std::sync::Mutex<Option<super::TermBar>>,
    spinner: std::sync::OnceLock<super::TermBar>,
    pictures: Option<&'a std::path::Path>,
}

impl Terminal<'_> {
    /// Removes the grid's bar (once).
    fn clear_bar(&self) {
        if let Some(b) = self.bar.lock().ok().and_then(|mut b| b.take()) {
            b.finish();
        }
    }
}

impl WorkspaceObserver for Terminal<'_> {
    fn grid(&self, done: u64, total: u64) {
        if let Some(b) = self.bar.lock().ok().as_ref().and_then(|b| b.as_ref()) {
            b.update(done, total);
        }
    }
    fn grid_done(&self, picture_files: &[std::path::PathBuf]) {
        self.clear_bar();
        if let Some(dir) = self.pictures {
            eprintln!("{} picture files in {}", picture_files.len(), dir.display());
        }
    }
    fn certify(&self, p: &CertifyProgress) {
        self.spinner
            .get_or_init(super::TermBar::spinner)
            .note(p.line());
    }
    fn note(&self, message: &str) {
        eprintln!("note: {message}");
    }
}

/// Says on stderr which files were written.
fn report_files(a: &WorkspaceArgs, answer: &WorkspaceAnswer) {
    for f in &answer.certified_files {
        eprintln!("wrote {}", f.display());
    }
    if let (Some(p), Some(cert)) = (&a.boxes, &answer.summary.certificate) {
        eprintln!(
            "{} boxes × {} levels written to {}",
            cert.box_list.len(),
            cert.levels.len(),
            p.display()
        );
    }
}

fn summary_json(name: &str, s: &WorkspaceSummary, secs: f64) -> serde_json::Value {
    let cert = s.certificate.as_ref();
    let levels: Vec<_> = s
        .rings_deg
        .iter()
        .zip(&s.volumes)
        .enumerate()
        .map(|(k, (t, v))| {
            let mut l = json!({"theta_deg": t, "volume": v});
            if let Some(b) = cert.and_then(|c| c.levels.get(k)) {
                l["volume_inner"] = json!(b.volume_inner);
                l["volume_outer"] = json!(b.volume_outer);
                l["gap"] = json!(finite(b.gap));
            }
            l
        })
        .collect();
    let mut out = json!({
        "design": name,
        "volume": s.volume,
        "levels": levels,
        "grid_points": s.grid_points,
        "seconds": secs,
        "condition": s.condition.map(|c| json!({"min": c[0], "median": c[1], "max": c[2]})),
    });
    if let Some(c) = cert {
        let last = c.levels.last();
        out["volume_inner"] = json!(last.map(|l| l.volume_inner));
        out["volume_outer"] = json!(last.map(|l| l.volume_outer));
        out["certify"] = json!({
            "gap_target": c.gap_target,
            "gap_reached": c.gap_reached,
            "stopped": c.stopped,
            "budget_reached": c.budget_reached,
            "boxes_classified": c.boxes_classified,
            "boxes": c.boxes,
            "rounds": c.rounds,
            "seconds": c.seconds,
        });
    }
    out
}

/// A gap for JSON: `null` when infinite (no inner volume).
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

fn print_summary(
    name: &str,
    design: &Design,
    settings: &WorkspaceSettings,
    s: &WorkspaceSummary,
    secs: f64,
) {
    outln!(
        "{name} ({}): workspace on a grid of step {}",
        design.model_name(),
        settings.grid_step
    );
    match &s.certificate {
        None => {
            outln!("{:>10} {:>14} {:>12}", "theta_deg", "volume", "points");
            for ((t, v), c) in s.rings_deg.iter().zip(&s.volumes).zip(&s.counts) {
                outln!("{t:>10} {v:>14} {c:>12}");
            }
        }
        Some(cert) => {
            outln!(
                "{:>10} {:>14} {:>12} {:>14} {:>14} {:>8}",
                "theta_deg",
                "volume",
                "points",
                "volume_inner",
                "volume_outer",
                "gap"
            );
            for (((t, v), c), b) in s
                .rings_deg
                .iter()
                .zip(&s.volumes)
                .zip(&s.counts)
                .zip(&cert.levels)
            {
                outln!(
                    "{t:>10} {v:>14} {c:>12} {:>14.1} {:>14.1} {:>7.2}%",
                    b.volume_inner,
                    b.volume_outer,
                    100.0 * b.gap
                );
            }
        }
    }
    outln!("V = {} (ϑmax = {}°)", s.volume, settings.theta_max_deg);
    if let Some(c) = &s.certificate {
        outln!(
            "certified: {} boxes in {} rounds, {:.3} s; gap {} {} % at every level{}",
            c.boxes,
            c.rounds,
            c.seconds,
            if c.gap_reached {
                "within"
            } else {
                "NOT within"
            },
            100.0 * c.gap_target,
            match &c.stopped {
                Some(why) => format!(" (stopped: {why})"),
                None => String::new(),
            }
        );
    }
    if let Some(c) = s.condition {
        outln!(
            "condition number at the vertical direction: min {:.3}, median {:.3}, max {:.3}",
            c[0],
            c[1],
            c[2]
        );
    }
    outln!(
        "{} grid points in {secs:.3} s ({:.2} M points/s)",
        s.grid_points,
        s.grid_points as f64 / secs / 1e6
    );
}
