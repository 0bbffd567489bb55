//! Redrawing a results directory's pictures from its saved tables
//! (`stewart plot`): the workspace sections from their cell tables, the
//! sweep plots from `designs.parquet` and the study in `run.json`, and the
//! tracking error plots from `track_samples.parquet`.

use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::pictures::{redraw_section, sweep_plots, track_plots};
use super::tables::read_parquet;
use crate::error::{Error, Result};
use crate::study::kinds::track::ERROR_COLUMNS;
use crate::study::run_meta::{RunMeta, RUN_FILE};
use crate::track::{window_samples, windowed_max, PLOT_WINDOW_S};

fn table_error(path: &Path) -> impl Fn(PolarsError) -> Error + '_ {
    move |e| Error::Table {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Redraws every picture of `dir` that its tables allow; returns how many
/// files were written.
pub fn redraw(dir: &Path) -> Result<usize> {
    if !dir.is_dir() {
        return Err(Error::input(dir, "not a results directory"));
    }
    let mut n = redraw_sections(&dir.join("pictures"))?;
    let designs = dir.join("designs.parquet");
    if designs.exists() && dir.join(RUN_FILE).exists() {
        let meta = RunMeta::read(dir)?;
        if let Ok(study) = crate::study::Study::from_yaml(&meta.study_yaml) {
            let keys = study.swept_keys();
            if !keys.is_empty() {
                let df = read_parquet(&designs).map_err(table_error(&designs))?;
                n += sweep_plots(dir, &designs, &df, &keys)?.len();
            }
        }
    }
    let evaluations = dir.join("evaluations.parquet");
    if evaluations.exists() && dir.join(RUN_FILE).exists() {
        n += redraw_optimisation(dir, &evaluations)?;
    }
    let samples = dir.join("track_samples.parquet");
    if samples.exists() {
        n += redraw_track(&samples, &dir.join("pictures"))?;
    }
    Ok(n)
}

/// The convergence and Pareto plots of an optimisation from its
/// evaluations table and the study in `run.json`.
fn redraw_optimisation(dir: &Path, evaluations: &Path) -> Result<usize> {
    let meta = RunMeta::read(dir)?;
    let study = crate::study::Study::from_yaml(&meta.study_yaml)
        .map_err(|e| Error::input(&dir.join(RUN_FILE), format!("its study: {e}")))?;
    let Some(plan) = &study.optimize else {
        return Ok(0);
    };
    let err = table_error(evaluations);
    let df = read_parquet(evaluations).map_err(&err)?;
    let f64s = |c: &str| -> PolarsResult<Vec<f64>> {
        Ok(df
            .column(c)?
            .cast(&DataType::Float64)?
            .f64()?
            .iter()
            .map(|v| v.unwrap_or(f64::NAN))
            .collect())
    };
    let gens: Vec<usize> = f64s("generation")
        .map_err(&err)?
        .iter()
        .map(|g| *g as usize)
        .collect();
    let violation = f64s("violation").map_err(&err)?;
    let ok: Vec<bool> = df
        .column("status")
        .and_then(|c| Ok(c.str()?.iter().map(|s| s == Some("ok")).collect()))
        .map_err(&err)?;
    let objectives: Vec<Vec<f64>> = plan
        .objectives
        .iter()
        .map(|o| f64s(o.metric.name()))
        .collect::<PolarsResult<_>>()
        .map_err(&err)?;
    let fits: Vec<crate::optimize::Fitness> = (0..df.height())
        .map(|i| crate::optimize::Fitness {
            objectives: plan
                .objectives
                .iter()
                .zip(&objectives)
                .map(|(o, v)| o.user_value(if ok[i] { v[i] } else { f64::NAN }))
                .collect(),
            violation: violation[i],
        })
        .collect();
    let pics = dir.join("pictures");
    std::fs::create_dir_all(&pics).map_err(|e| Error::io("create", &pics, e))?;
    Ok(crate::study::kinds::optimize::draw_plots(&pics, &study, &gens, &fits)?.len())
}

/// The workspace sections under `pictures/design_*/section_*.parquet`.
fn redraw_sections(pics: &Path) -> Result<usize> {
    let mut n = 0;
    if !pics.is_dir() {
        return Ok(0);
    }
    let list = |d: &Path| -> Result<Vec<PathBuf>> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(d)
            .map_err(|e| Error::io("read", d, e))?
            .filter_map(|e| e.ok())
            .map(|e| e.path())
            .collect();
        v.sort();
        Ok(v)
    };
    for d in list(pics)?.iter().filter(|p| p.is_dir()) {
        for f in list(d)? {
            let is_section = f
                .file_name()
                .and_then(|x| x.to_str())
                .is_some_and(|x| x.starts_with("section_"))
                && f.extension().is_some_and(|e| e == "parquet");
            if is_section {
                n += redraw_section(&f)?.len();
            }
        }
    }
    Ok(n)
}

/// The tracking error plots of every run in a `track_samples` table.
fn redraw_track(samples: &Path, pdir: &Path) -> Result<usize> {
    let err = table_error(samples);
    let df = read_parquet(samples).map_err(&err)?;
    let floats = |c: &str| -> PolarsResult<Vec<f64>> {
        Ok(df.column(c)?.f64()?.into_no_null_iter().collect())
    };
    let text = |c: &str| -> PolarsResult<Vec<String>> {
        Ok(df
            .column(c)?
            .str()?
            .iter()
            .map(|x| x.unwrap_or("").to_string())
            .collect())
    };
    let ids: Vec<u64> = df
        .column("run_id")
        .and_then(|c| Ok(c.u64()?.into_no_null_iter().collect()))
        .map_err(&err)?;
    let t = floats("t").map_err(&err)?;
    let speed = floats("speed").map_err(&err)?;
    let cols: Vec<Vec<f64>> = ERROR_COLUMNS
        .iter()
        .map(|c| floats(c))
        .collect::<PolarsResult<_>>()
        .map_err(&err)?;
    let [traj, form, meth, pred] = ["trajectory", "formulation", "method", "predictor"].map(text);
    let (traj, form, meth, pred) = (
        traj.map_err(&err)?,
        form.map_err(&err)?,
        meth.map_err(&err)?,
        pred.map_err(&err)?,
    );
    std::fs::create_dir_all(pdir).map_err(|e| Error::io("create", pdir, e))?;
    let mut n = 0;
    let mut start = 0;
    while start < ids.len() {
        let id = ids[start];
        let end = (start..ids.len())
            .find(|&i| ids[i] != id)
            .unwrap_or(ids.len());
        let errors: Vec<[f64; 6]> = (start..end)
            .map(|i| std::array::from_fn(|k| cols[k][i]))
            .collect();
        let ts = &t[start..end];
        let period = if ts.len() > 1 {
            (ts[1] - ts[0]) * speed[start]
        } else {
            0.002
        };
        let w = windowed_max(&errors, window_samples(PLOT_WINDOW_S, period.max(1e-9)));
        let title = crate::study::kinds::track::title(
            &traj[start],
            speed[start],
            &meth[start],
            &form[start],
            &pred[start],
        );
        n += track_plots(pdir, &format!("run_{id}"), &title, ts, &w)?.len();
        start = end;
    }
    Ok(n)
}
