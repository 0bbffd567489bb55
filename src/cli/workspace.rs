//! `stewart workspace`: one design's workspace volume for every ϑ level,
//! optionally with the per-point table and the pictures.

use serde_json::json;
use stewart::geometry::Design;
use stewart::output::pictures::WorkspacePictures;
use stewart::output::points::PointsWriter;
use stewart::workspace::{DistanceSolver, Evaluator, Tilt, WorkspaceSettings, WorkspaceSummary};
use stewart::{Error, Result};

use super::{bad, load_design, parse_list, print_json, DistanceSolverArg, TiltArg, WorkspaceArgs};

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
        azimuths: super::whole("azimuths", a.azimuths, 1, 3600)?,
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
        max_points: super::whole("max-points", a.max_points, 1, i64::MAX)? as u64,
        // The command certifies after the grid itself (with its progress).
        certify: false,
        certify_gap: a.gap.unwrap_or(0.01),
        certify_boxes: false,
    };
    if a.gap.is_some() && !(a.certify || a.boxes.is_some()) {
        return Err(bad(
            "--gap sets the certified bounds' gap: add --certify (or --boxes FILE)",
        ));
    }
    if (a.certify || a.boxes.is_some()) && a.max_condition.is_some() {
        return Err(Error::invalid(
            "--certify",
            "on",
            "off with --max-condition: a condition-number limit is not bounded over a box",
        ));
    }
    settings.validate().map_err(flag_error)?;
    Ok(settings)
}

/// A settings error in the words of the command line: the field becomes
/// the flag that sets it (`theta_max_deg` → `--theta-max`).
fn flag_error(e: Error) -> Error {
    match e {
        Error::Invalid {
            field,
            value,
            allowed,
            line,
        } => {
            let root = field.split('[').next().unwrap_or(&field);
            let flag = match root {
                "theta_max_deg" => "theta-max".to_string(),
                "theta_step_deg" => "theta-step".to_string(),
                "spin_search_deg" => "spin-search".to_string(),
                "certify_gap" => "gap".to_string(),
                other => other.replace('_', "-"),
            };
            Error::Invalid {
                field: format!("--{flag}"),
                value,
                allowed: allowed.replace("max_points", "--max-points"),
                line,
            }
        }
        e => e,
    }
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

pub fn workspace(a: &WorkspaceArgs) -> Result<()> {
    let (name, design) = load_design(&a.source)?;
    let settings = settings(a)?;
    stewart::workspace::check_work(&design, &settings).map_err(flag_error)?;
    // Output paths are checked before any work.
    if let Some(p) = &a.points {
        stewart::output::output_target(p).map_err(|e| Error::input(p, format!("--points: {e}")))?;
        let parquet = p
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("parquet"));
        if !parquet {
            return Err(Error::invalid(
                "--points",
                p.display(),
                "a .parquet file (the per-point table is written as Parquet)",
            ));
        }
    }
    if let Some(d) = &a.pictures {
        stewart::output::check_output_dir(d)
            .map_err(|e| Error::input(d, format!("--pictures: {e}")))?;
    }
    if let Some(p) = &a.boxes {
        stewart::output::output_target(p).map_err(|e| Error::input(p, format!("--boxes: {e}")))?;
    }
    let (axis, value) = section(a)?;
    if let Some(n) = a.threads {
        let n = super::whole("threads", n, 1, 4096)?;
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .ok();
    }
    let t0 = std::time::Instant::now();
    let mut summary = evaluate(a, &name, &design, &settings, (axis, value))?;
    let secs = t0.elapsed().as_secs_f64();
    if a.certify || a.boxes.is_some() {
        let bar = super::TermBar::spinner();
        use stewart::workspace::certify::KeepBoxes;
        let keep = match (&a.boxes, &a.pictures) {
            (Some(_), _) => KeepBoxes::All,
            (None, Some(_)) => KeepBoxes::plane(&summary.grid, axis, value),
            (None, None) => KeepBoxes::None,
        };
        let cert =
            stewart::workspace::certify::certify(&design, &settings, keep, |round, worst| {
                bar.note(format!(
                    "certifying: round {round}, undecided {:.2} % of the inner volume",
                    100.0 * worst
                ))
            })
            .map_err(flag_error)?;
        bar.finish();
        if let Some(dir) = &a.pictures {
            let files = stewart::output::pictures::certified_pictures(
                dir,
                &cert,
                &summary.grid,
                axis,
                value,
                &name,
            )?;
            for f in files {
                eprintln!("wrote {}", f.display());
            }
        }
        if let Some(p) = &a.boxes {
            stewart::output::boxes::write_boxes(p, &cert, &name)?;
            eprintln!(
                "{} boxes × {} levels written to {}",
                cert.box_list.len(),
                cert.levels.len(),
                p.display()
            );
        }
        summary.certificate = Some(cert);
    }
    if a.json {
        return print_json(&summary_json(&name, &summary, secs));
    }
    print_summary(&name, &design, &settings, &summary, secs);
    Ok(())
}

/// Evaluates the workspace, streaming slabs into the points file and the
/// pictures when asked for.
fn evaluate(
    a: &WorkspaceArgs,
    name: &str,
    design: &Design,
    settings: &WorkspaceSettings,
    (axis, value): (char, f64),
) -> Result<WorkspaceSummary> {
    let ev = match a.points.is_some() || a.pictures.is_some() {
        true => Some(Evaluator::new(design, settings)?),
        false => None,
    };
    let mut writer = match (&a.points, &ev) {
        (Some(p), Some(ev)) => {
            let meta = vec![
                (
                    "stewart_version".to_string(),
                    env!("CARGO_PKG_VERSION").to_string(),
                ),
                ("design".to_string(), name.to_string()),
                ("grid_step".to_string(), settings.grid_step.to_string()),
            ];
            let w = PointsWriter::create(p, ev.grid(), ev.cone().rings_deg.clone(), &meta)
                .map_err(|e| Error::Table {
                    path: p.clone(),
                    message: e.to_string(),
                })?;
            Some((w, p))
        }
        _ => None,
    };
    let mut pics = match (&a.pictures, &ev) {
        (Some(_), Some(ev)) => Some(WorkspacePictures::new(ev.grid(), axis, value)),
        _ => None,
    };
    if let Some(why) = pics.as_ref().and_then(|p| p.solids_skipped()) {
        eprintln!("note: {why}");
    }
    let bar = super::TermBar::new("points");
    let summary = stewart::workspace::evaluate(
        design,
        settings,
        |slab| {
            if let Some(p) = pics.as_mut() {
                p.push(slab);
            }
            if let Some((w, _)) = writer.as_mut() {
                w.push(slab)
                    .map_err(|e| Error::Internal(format!("writing points: {e}")))?;
            }
            Ok(())
        },
        |done, total| bar.update(done, total),
    )?;
    bar.finish();
    if let Some((w, p)) = writer {
        w.finish().map_err(|e| Error::Table {
            path: p.clone(),
            message: e.to_string(),
        })?;
    }
    if let (Some(p), Some(dir)) = (pics, &a.pictures) {
        let files = p.finish(dir, design, &summary, name)?;
        eprintln!("{} picture files in {}", files.len(), dir.display());
    }
    Ok(summary)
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
