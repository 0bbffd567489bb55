//! The batch commands on data files: inverse kinematics of a file of poses
//! ([`ik_file`]) and the forward-kinematics replay of a file of strut
//! lengths ([`fk_file`]). Every input column is copied through; the
//! results are appended as new columns.

use std::path::Path;
use std::time::Instant;

use polars::prelude::*;

use super::rows::{Chunk, RowReader, RowWriter};
use crate::batch::{
    check_row, BatchIk, BatchIkSettings, IkRow, Replay, ReplayRow, ReplaySettings, ReplaySummary,
};
use crate::error::{Error, Result};
use crate::geometry::Design;
use crate::pose::Pose;
use crate::statics::{PoseFigures, StaticsTable};

/// The pose columns of a poses file, angles in degrees.
pub const POSE_COLUMNS: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];

/// What a batch command did, with the time split (seconds).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct FileReport {
    /// Rows read.
    pub rows: usize,
    /// Rows kept as `status: error` (with `skip_bad`).
    pub bad_rows: usize,
    /// Reading and checking the input.
    pub read_s: f64,
    /// The kinematics.
    pub compute_s: f64,
    /// Building and writing the output.
    pub write_s: f64,
    /// Input columns kept as `NAME_input` because the output adds `NAME`.
    pub renamed: Vec<String>,
}

/// Totals of [`ik_file`].
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct IkFileReport {
    /// Rows and times.
    #[serde(flatten)]
    pub file: FileReport,
    /// Rows where every constraint holds.
    pub reachable: usize,
    /// Unreachable rows by the constraint that failed first (by name).
    pub failures: Vec<(String, usize)>,
}

/// Totals of [`fk_file`].
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct FkFileReport {
    /// Rows and times.
    #[serde(flatten)]
    pub file: FileReport,
    /// The replay's totals (row indices 0-based, counting every row).
    pub replay: ReplaySummary,
    /// The largest `max_length_error` over the solved rows.
    pub max_length_error: f64,
    /// The `t` column at the rows named in `replay` (when the file has
    /// one), by row index.
    #[serde(skip)]
    pub times: Vec<(usize, f64)>,
}

/// Options of the file commands.
pub struct FileOptions<'a> {
    /// Keep bad rows as `status: error` instead of stopping with exit 2.
    pub skip_bad: bool,
    /// Progress: rows done, rows in all.
    pub progress: &'a (dyn Fn(u64, u64) + Sync),
    /// Rows per chunk of a Parquet input (memory is bounded by a chunk);
    /// [`super::rows::CHUNK_ROWS`] unless testing.
    pub chunk_rows: usize,
}

fn names(prefix: &str) -> [String; 6] {
    std::array::from_fn(|i| format!("{prefix}{}", i + 1))
}

fn table_err(path: &Path, e: PolarsError) -> Error {
    Error::Table {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Suffix of an input column renamed because the output adds a column of
/// its name (a replay of an IK output keeps the input poses as `x_input`, …).
pub(crate) const INPUT_SUFFIX: &str = "_input";

/// Renames the input columns that an output column would replace to
/// `NAME_input` (refusing when that name is taken too); returns the renamed names.
fn rename_clashes(reader: &RowReader, chunk: &mut Chunk, new: &[String]) -> Result<Vec<String>> {
    let mut renamed = Vec::new();
    for n in new {
        if chunk.frame.column(n).is_err() {
            continue;
        }
        let to = format!("{n}{INPUT_SUFFIX}");
        if chunk.frame.column(&to).is_ok() || new.contains(&to) {
            return Err(Error::Input {
                path: reader.path().to_path_buf(),
                reason: format!(
                    "has columns `{n}` and `{to}`; the output adds `{n}` and keeps the input's as `{to}` (rename one)"
                ),
            });
        }
        chunk
            .frame
            .rename(n, to.as_str().into())
            .map_err(|e| Error::Internal(e.to_string()))?;
        renamed.push(n.clone());
    }
    Ok(renamed)
}

/// A float column; without nulls it is built without a validity mask.
fn f64_col(name: &str, v: impl Iterator<Item = Option<f64>>) -> Column {
    let v: Vec<Option<f64>> = v.collect();
    if v.iter().all(Option::is_some) {
        Column::new(name.into(), v.into_iter().flatten().collect::<Vec<f64>>())
    } else {
        Column::new(name.into(), v)
    }
}

fn status_cols(bad: &[Option<String>], skip_bad: bool) -> Vec<Column> {
    let mut c = vec![Column::new(
        "status".into(),
        bad.iter()
            .map(|b| if b.is_some() { "error" } else { "ok" })
            .collect::<Vec<_>>(),
    )];
    if skip_bad {
        c.push(Column::new(
            "error".into(),
            bad.iter()
                .map(|b| b.as_deref())
                .collect::<Vec<Option<&str>>>(),
        ));
    }
    c
}

/// What `compute` made of a chunk.
struct Computed {
    columns: Vec<Column>,
    bad_rows: usize,
    /// Seconds spent in the kinematics (the rest is building columns).
    kinematics_s: f64,
}

/// Runs `chunks` of the input through `compute` (rows → new columns) into
/// the output, checking the new column names against the input and
/// timing the three parts.
fn transform(
    input_flag: &str,
    input: &Path,
    output: &Path,
    numeric: &[String; 6],
    new_columns: &[String],
    opts: &FileOptions,
    mut compute: impl FnMut(&RowReader, &Chunk, &[[f64; 6]], &[Option<String>]) -> Result<Computed>,
) -> Result<FileReport> {
    // The output is checked before any work: its format, and a place a
    // file can be written to.
    super::rows::TableFormat::of(output, "--out")?;
    crate::output::output_target(output).map_err(|e| Error::Input {
        path: output.to_path_buf(),
        reason: format!("--out: {e}"),
    })?;
    let clock = Instant::now();
    let mut reader = RowReader::open(input, input_flag, numeric)?.with_chunk_rows(opts.chunk_rows);
    let total = reader.rows();
    let mut report = FileReport {
        rows: total,
        ..FileReport::default()
    };
    report.read_s += clock.elapsed().as_secs_f64();
    let mut writer: Option<RowWriter> = None;
    let mut done = 0usize;
    (opts.progress)(0, total as u64);
    loop {
        let clock = Instant::now();
        let Some(mut chunk) = reader.next_chunk()? else {
            break;
        };
        if writer.is_none() {
            super::rows::check_csv_copy(input, output, &chunk.frame)?;
        }
        let (rows, bad) = reader.numbers(&mut chunk, numeric, opts.skip_bad)?;
        report.renamed = rename_clashes(&reader, &mut chunk, new_columns)?;
        report.read_s += clock.elapsed().as_secs_f64();
        let clock = Instant::now();
        let Computed {
            columns: cols,
            bad_rows,
            kinematics_s,
        } = compute(&reader, &chunk, &rows, &bad)?;
        report.bad_rows += bad_rows;
        // The kinematics is `compute`; turning its results into columns
        // counts as writing.
        report.compute_s += kinematics_s;
        report.write_s += clock.elapsed().as_secs_f64() - kinematics_s;
        let clock = Instant::now();
        let mut frame = chunk.frame;
        for c in cols {
            frame.with_column(c).map_err(|e| table_err(output, e))?;
        }
        // One chunk per column: the Parquet writer's row groups need the
        // columns read from the file and the new ones aligned.
        frame.rechunk_mut_par();
        if writer.is_none() {
            writer = Some(RowWriter::create(output, "--out", frame.schema(), input)?);
        }
        writer.as_mut().expect("created").write(&frame)?;
        done += frame.height();
        report.write_s += clock.elapsed().as_secs_f64();
        (opts.progress)(done as u64, total as u64);
    }
    let clock = Instant::now();
    writer.expect("at least one row").finish()?;
    report.write_s += clock.elapsed().as_secs_f64();
    Ok(report)
}

/// Poses beyond the tool's limits (as for `ik --pose`) are bad rows: with
/// `skip_bad` their message joins `bad`, else the first one is an error
/// naming its line.
fn beyond_limits(
    input: &Path,
    reader: &RowReader,
    offset: usize,
    rows: &[[f64; 6]],
    bad: &[Option<String>],
    skip_bad: bool,
) -> Result<Vec<Option<String>>> {
    let mut bad = bad.to_vec();
    for (i, r) in rows.iter().enumerate() {
        if bad[i].is_some() {
            continue;
        }
        if let Err((name, v, allowed)) = crate::pose::check_pose_deg(r) {
            let msg = format!("invalid value for `{name}`: {v} (allowed: {allowed})");
            if !skip_bad {
                return Err(Error::Input {
                    path: input.to_path_buf(),
                    reason: format!("{}: {msg}", reader.locate(offset + i)),
                });
            }
            bad[i] = Some(msg);
        }
    }
    Ok(bad)
}

/// The IK columns of one chunk: the six values, `reachable`,
/// `first_failure` and (with `condition`) `condition`; null on bad rows.
fn ik_columns(
    values: &[String],
    out: &[IkRow],
    bad: &[Option<String>],
    condition: bool,
) -> Vec<Column> {
    let clean = bad.iter().all(Option::is_none);
    let ok = |i: usize| bad[i].is_none();
    let mut cols = Vec::with_capacity(11);
    let mut dense: [Vec<f64>; 6] = std::array::from_fn(|_| Vec::with_capacity(out.len()));
    let mut any_nan = false;
    if clean {
        // One pass over the rows for all six columns.
        for r in out {
            for (col, &v) in dense.iter_mut().zip(&r.values) {
                col.push(v);
                any_nan |= v.is_nan();
            }
        }
    }
    for (k, name) in values.iter().enumerate() {
        if clean && !any_nan {
            let v = std::mem::take(&mut dense[k]);
            cols.push(Column::new(name.as_str().into(), v));
        } else {
            cols.push(f64_col(
                name,
                out.iter()
                    .enumerate()
                    .map(|(i, r)| (ok(i) && !r.values[k].is_nan()).then_some(r.values[k])),
            ));
        }
    }
    if clean {
        let reach: Vec<bool> = out.iter().map(IkRow::reachable).collect();
        cols.push(Column::new("reachable".into(), reach));
        let names: Vec<&str> = out.iter().map(|r| r.first_failure.name()).collect();
        cols.push(Column::new("first_failure".into(), names));
    } else {
        cols.push(Column::new(
            "reachable".into(),
            out.iter()
                .enumerate()
                .map(|(i, r)| ok(i).then_some(r.reachable()))
                .collect::<Vec<Option<bool>>>(),
        ));
        cols.push(Column::new(
            "first_failure".into(),
            out.iter()
                .enumerate()
                .map(|(i, r)| ok(i).then_some(r.first_failure.name()))
                .collect::<Vec<Option<&str>>>(),
        ));
    }
    if condition {
        cols.push(f64_col(
            "condition",
            out.iter()
                .enumerate()
                .map(|(i, r)| (ok(i) && !r.condition.is_nan()).then_some(r.condition)),
        ));
    }
    cols
}

/// The datasheet figures' columns of one chunk ([`StaticsTable::columns`]),
/// null on bad rows and where a figure has no value.
fn statics_columns(
    table: &StaticsTable,
    figures: &[PoseFigures],
    bad: &[Option<String>],
) -> Vec<Column> {
    let names = table.columns();
    let mut values: Vec<Vec<Option<f64>>> = vec![Vec::with_capacity(figures.len()); names.len()];
    let mut row = Vec::with_capacity(names.len());
    for (f, b) in figures.iter().zip(bad) {
        table.row(f, &mut row);
        for (col, v) in values.iter_mut().zip(&row) {
            col.push(if b.is_none() { *v } else { None });
        }
    }
    names
        .iter()
        .zip(values)
        .map(|(n, v)| Column::new(n.as_str().into(), v))
        .collect()
}

/// Inverse kinematics of every pose of `input` (columns `x, y, z, roll,
/// pitch, yaw`, degrees; other columns copied through) into `output`:
/// `l1..l6` (model 2: `s1..s6`), `reachable`, `first_failure`, with
/// `settings.condition` `condition`, then `status` (and `error` with
/// `skip_bad`).
pub fn ik_file(
    design: &Design,
    input: &Path,
    output: &Path,
    settings: &BatchIkSettings,
    opts: &FileOptions,
) -> Result<IkFileReport> {
    let ik = BatchIk::new(design, settings)?;
    let values = match design {
        Design::Stewart(_) => names("l"),
        Design::Guideway(_) => names("s"),
    };
    let mut new: Vec<String> = values.to_vec();
    new.extend(["reachable", "first_failure"].map(String::from));
    if settings.condition {
        new.push("condition".into());
    }
    if let Some(t) = ik.statics() {
        new.extend(t.columns());
    }
    new.extend(["status".into()]);
    if opts.skip_bad {
        new.push("error".into());
    }
    let numeric = POSE_COLUMNS.map(String::from);
    let mut counts = [0usize; 7];
    let mut out: Vec<IkRow> = Vec::new();
    let mut figures = Vec::new();
    let file = transform(
        "--poses",
        input,
        output,
        &numeric,
        &new,
        opts,
        |reader, chunk, rows, bad| {
            let bad = &beyond_limits(input, reader, chunk.offset, rows, bad, opts.skip_bad)?[..];
            let clock = Instant::now();
            ik.rows(rows, &mut out);
            ik.figures(rows, &mut figures);
            let kinematics_s = clock.elapsed().as_secs_f64();
            let mut cols = ik_columns(&values, &out, bad, settings.condition);
            if let Some(t) = ik.statics() {
                cols.extend(statics_columns(t, &figures, bad));
            }
            for (i, r) in out.iter().enumerate() {
                if bad[i].is_none() {
                    counts[r.first_failure as usize] += 1;
                }
            }
            cols.extend(status_cols(bad, opts.skip_bad));
            Ok(Computed {
                columns: cols,
                bad_rows: bad.iter().filter(|b| b.is_some()).count(),
                kinematics_s,
            })
        },
    )?;
    Ok(IkFileReport {
        file,
        reachable: counts[0],
        failures: crate::constraints::Failure::ALL[1..]
            .iter()
            .filter(|f| counts[**f as usize] > 0)
            .map(|f| (f.name().to_string(), counts[*f as usize]))
            .collect(),
    })
}

/// The rows of a chunk that pass the semantic checks of a length log
/// ([`check_row`]: lengths > 0, sliders on the guideway), `None` for the
/// others: with `skip_bad` their message joins `bad`, else the first one is
/// an error naming its line.
fn checked_rows(
    design: &Design,
    input: &Path,
    reader: &RowReader,
    offset: usize,
    rows: &[[f64; 6]],
    bad: &mut [Option<String>],
    skip_bad: bool,
) -> Result<Vec<Option<[f64; 6]>>> {
    let mut present = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        if bad[i].is_some() {
            present.push(None);
            continue;
        }
        match check_row(design, r) {
            Ok(()) => present.push(Some(*r)),
            Err(msg) if skip_bad => {
                bad[i] = Some(msg);
                present.push(None);
            }
            Err(msg) => {
                return Err(Error::Input {
                    path: input.to_path_buf(),
                    reason: format!("{}: {msg}", reader.locate(offset + i)),
                })
            }
        }
    }
    Ok(present)
}

/// The replay's columns of one chunk: the pose, `iterations`, `converged`,
/// `max_length_error` and (with `modes`) `real_modes`, `mode_margin`; null
/// on bad rows.
fn fk_columns(out: &[Option<ReplayRow>], modes: bool) -> Vec<Column> {
    let mut cols = Vec::with_capacity(12);
    for (k, name) in POSE_COLUMNS.iter().enumerate() {
        cols.push(f64_col(name, out.iter().map(|r| r.map(|r| r.pose_deg[k]))));
    }
    cols.push(Column::new(
        "iterations".into(),
        out.iter()
            .map(|r| r.map(|r| r.iterations as u32))
            .collect::<Vec<Option<u32>>>(),
    ));
    cols.push(Column::new(
        "converged".into(),
        out.iter()
            .map(|r| r.map(|r| r.converged))
            .collect::<Vec<Option<bool>>>(),
    ));
    cols.push(f64_col(
        "max_length_error",
        out.iter().map(|r| r.map(|r| r.max_length_error)),
    ));
    if modes {
        cols.push(Column::new(
            "real_modes".into(),
            out.iter()
                .map(|r| r.and_then(|r| r.real_modes))
                .collect::<Vec<Option<u32>>>(),
        ));
        cols.push(f64_col(
            "mode_margin",
            out.iter().map(|r| r.and_then(|r| r.mode_margin)),
        ));
    }
    cols
}

/// The rows a replay's report names: not converged, low margin, smallest
/// margin.
fn named_rows(summary: &ReplaySummary) -> impl Iterator<Item = usize> + '_ {
    summary
        .not_converged
        .iter()
        .chain(&summary.low_margin)
        .copied()
        .chain(summary.min_margin.map(|m| m.0))
}

/// The forward-kinematics replay of the length log `input` (columns
/// `l1..l6`, model 2 `s1..s6`; other columns such as `t` copied through)
/// into `output`: `x, y, z, roll, pitch, yaw` (degrees, unwrapped along the
/// log), `iterations`, `converged`, `max_length_error`, with assembly modes
/// `real_modes` and `mode_margin`, then `status` (and `error` with
/// `skip_bad`). The first row starts from `start`.
pub fn fk_file(
    design: &Design,
    input: &Path,
    output: &Path,
    start: &Pose,
    settings: &ReplaySettings,
    opts: &FileOptions,
) -> Result<FkFileReport> {
    let numeric = match design {
        Design::Stewart(_) => names("l"),
        Design::Guideway(_) => names("s"),
    };
    let mut new: Vec<String> = crate::io::batch_files::POSE_COLUMNS
        .iter()
        .map(|s| s.to_string())
        .collect();
    new.extend(["iterations", "converged", "max_length_error"].map(String::from));
    if settings.modes_every > 0 {
        new.extend(["real_modes", "mode_margin"].map(String::from));
    }
    new.push("status".into());
    if opts.skip_bad {
        new.push("error".into());
    }
    let mut replay = Replay::new(design, start, settings)?;
    let mut max_err = 0.0f64;
    let mut times: Vec<(usize, f64)> = Vec::new();
    let mut out: Vec<Option<ReplayRow>> = Vec::new();
    let mut checked_bad: Vec<Option<String>> = Vec::new();
    let file = transform(
        "--lengths-file",
        input,
        output,
        &numeric,
        &new,
        opts,
        |reader, chunk, rows, bad| {
            // Semantic checks (lengths > 0), with the row number.
            checked_bad.clear();
            checked_bad.extend(bad.iter().cloned());
            let present = checked_rows(
                design,
                input,
                reader,
                chunk.offset,
                rows,
                &mut checked_bad,
                opts.skip_bad,
            )?;
            out.clear();
            let clock = Instant::now();
            replay.push(&present, &mut out, &|_, _| {})?;
            let kinematics_s = clock.elapsed().as_secs_f64();
            let t_col = RowReader::optional_numbers(chunk, "t").unwrap_or_default();
            for r in out.iter().flatten() {
                max_err = max_err.max(r.max_length_error);
            }
            let mut cols = fk_columns(&out, settings.modes_every > 0);
            if !t_col.is_empty() {
                // Only the times of the rows a report names (bounded memory).
                let range = chunk.offset..chunk.offset + t_col.len();
                let named = named_rows(replay.summary()).filter(|i| range.contains(i));
                for i in named {
                    if let Some(t) = t_col[i - chunk.offset] {
                        times.push((i, t));
                    }
                }
            }
            // The semantic errors join the parse errors in `status`/`error`.
            cols.extend(status_cols(&checked_bad, opts.skip_bad));
            Ok(Computed {
                columns: cols,
                bad_rows: checked_bad.iter().filter(|b| b.is_some()).count(),
                kinematics_s,
            })
        },
    )?;
    let summary = replay.finish();
    // Keep only the times a report needs.
    let wanted: std::collections::BTreeSet<usize> = named_rows(&summary).collect();
    times.retain(|(i, _)| wanted.contains(i));
    times.sort_unstable_by_key(|p| p.0);
    times.dedup_by_key(|p| p.0);
    Ok(FkFileReport {
        file,
        replay: summary,
        max_length_error: max_err,
        times,
    })
}
