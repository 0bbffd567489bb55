//! The report of a workspace study: the tidy per-design table `designs`
//! (with the statics figures over a required workspace, the long table
//! `required_worst` of where each is worst),
//! the sweep plots drawn from it, and a text summary. Each design's
//! section pictures are drawn while it is evaluated; they are redrawn from
//! the section tables saved next to them.

use std::path::{Path, PathBuf};

use super::evaluate::{DesignRow, RequiredRow};
use super::settings::WorkspaceStudySettings;
use crate::constraints::Failure;
use crate::error::{Error, Result};
use crate::output::pictures::write_png_and_svg;
use crate::output::plot::{write_sweep_plot, DEFAULT_SIZE};
use crate::statics::Figure;
use crate::study::design_spec::param_columns;
use crate::study::kinds::required_task::required_worst_table;
use crate::study::runner::KindReport;
use crate::study::{Model, Study};
use crate::table::{Table, Values};
use crate::workspace::required_statics::{required_name, RequiredStatics};
use crate::workspace::Cone;

/// The name of the per-design table.
pub(crate) const DESIGNS_TABLE: &str = "designs";

/// The column of the volume V(ϑmax) in the designs table.
pub(crate) const VOLUME: &str = "volume";

/// Column name of the volume at ring angle `deg`: `volume_theta_5_deg`,
/// `volume_theta_2p5_deg`.
pub(crate) fn volume_column(deg: f64) -> String {
    let s = format!("{deg}");
    format!("volume_theta_{}_deg", s.replace('.', "p"))
}

/// Column name of a limiting-constraint count.
pub(crate) fn limit_column(f: Failure) -> String {
    format!("limit_{}", f.name())
}

/// The report half of a workspace study.
pub(crate) struct WorkspaceReport<'a> {
    study: &'a Study,
    settings: &'a WorkspaceStudySettings,
    rings_deg: Vec<f64>,
    model: Model,
    /// The statics figures over the required workspace whose inputs are given.
    statics: Vec<Figure>,
}

impl<'a> WorkspaceReport<'a> {
    /// The report of a workspace study.
    pub(crate) fn new(study: &'a Study, settings: &'a WorkspaceStudySettings) -> Self {
        let w = &settings.workspace;
        let rings_deg = Cone::new(w.theta_max_deg, w.theta_step_deg, 1, w.tilt, &[]).rings_deg;
        let model = study
            .designs
            .first()
            .and_then(|d| d.spec.resolved().model)
            .unwrap_or(Model::Stewart);
        // The same figures as the evaluation's (the inputs were checked
        // when the study was loaded).
        let twist = settings
            .required
            .as_ref()
            .and_then(|r| r.required_twist)
            .map(|t| t.tool_twist());
        let statics = match (&settings.required, study.statics_inputs()) {
            (Some(_), Ok(inputs)) => RequiredStatics::given(&inputs, twist)
                .map(|s| s.figures)
                .unwrap_or_default(),
            _ => Vec::new(),
        };
        Self {
            study,
            settings,
            rings_deg,
            model,
            statics,
        }
    }
}

impl KindReport for WorkspaceReport<'_> {
    type Row = DesignRow;

    fn page(
        &self,
        study: &Study,
        results: &crate::report::ResultsDir,
    ) -> Result<crate::report::Page> {
        super::page::page(study, self.settings.workspace.theta_max_deg, results)
    }

    /// The designs of the sweep that could not be built, by reason.
    fn closing_notes(&self, rows: &[DesignRow]) -> Vec<String> {
        let ids = rows
            .iter()
            .filter(|r| r.status != "ok")
            .map(|r| r.design_id);
        self.study.invalid_summary(ids).into_iter().collect()
    }

    fn tables(&self, rows: &[DesignRow]) -> Vec<Table> {
        let required = self.settings.required.is_some();
        let w = &self.settings.workspace;
        let certified = w.certify || w.certify_boxes;
        let mut tables = vec![design_table(
            rows,
            self.model,
            &self.rings_deg,
            required,
            certified,
            &self.statics,
        )];
        if !self.statics.is_empty() {
            tables.push(required_worst_table(
                "design_id",
                rows.iter().map(|r| {
                    let worst = r.required.as_ref().map(|q| &q.worst[..]);
                    (r.design_id, worst.unwrap_or_default())
                }),
            ));
        }
        tables
    }

    fn picture_tables(&self) -> &'static [&'static str] {
        &[DESIGNS_TABLE]
    }

    fn pictures(&self, tables: &[Table], dir: &Path, partial: bool) -> Result<Vec<PathBuf>> {
        let keys = self.study.swept_keys();
        let Some(designs) = tables.iter().find(|t| t.name == DESIGNS_TABLE) else {
            return Ok(Vec::new());
        };
        if partial || keys.is_empty() {
            return Ok(Vec::new());
        }
        sweep_plots(dir, designs, &keys)
    }

    fn redraw_unit_pictures(&self, dir: &Path) -> Result<usize> {
        crate::output::pictures::redraw_sections(&dir.join("pictures"))
    }

    fn summary(&self, rows: &[DesignRow]) -> String {
        use std::fmt::Write;
        let keys = self.study.swept_keys();
        let mut s = format!("{:>9}", "design_id");
        for k in &keys {
            let _ = write!(s, " {k:>12}");
        }
        let _ = writeln!(s, " {:>12} {:>8}", "volume", "status");
        for r in rows {
            let _ = write!(s, "{:>9}", r.design_id);
            for (_, v) in &self.study.designs[r.design_id].values {
                let _ = write!(s, " {v:>12}");
            }
            let _ = match (&r.volume, &r.error) {
                (Some(v), _) => writeln!(s, " {v:>12} {:>8}", r.status),
                (None, e) => writeln!(
                    s,
                    " {:>12} {:>8} {}",
                    "-",
                    r.status,
                    e.as_deref().unwrap_or_default()
                ),
            };
        }
        s
    }
}

/// The tidy per-design table `designs`. `rings_deg` names the volume
/// columns; `required` adds the required-workspace columns, with the
/// worst of each figure of `statics` over the required poses
/// (`force_worst_max_required_n`, …).
pub(crate) fn design_table(
    rows: &[DesignRow],
    model: Model,
    rings_deg: &[f64],
    required: bool,
    certified: bool,
    statics: &[Figure],
) -> Table {
    let mut t = Table::new(DESIGNS_TABLE);
    t.col("design_id", rows.iter().map(|r| r.design_id));
    t.col("name", rows.iter().map(|r| r.name.as_str()));
    t.col("model", rows.iter().map(|r| r.model.as_str()));
    for (c, key) in param_columns(model).iter().enumerate() {
        t.col(
            *key,
            rows.iter().map(|r| r.params.get(c).copied().flatten()),
        );
    }
    t.col("joint_axis", rows.iter().map(|r| r.joint_axis.as_str()));
    t.col(VOLUME, rows.iter().map(|r| r.volume));
    for (k, deg) in rings_deg.iter().enumerate() {
        t.col(
            volume_column(*deg),
            rows.iter().map(|r| r.volumes.get(k).copied()),
        );
    }
    if certified {
        // Certified bounds: `volume_inner ≤ V ≤ volume_outer` at ϑmax and per level.
        let last = |v: &Vec<f64>| v.last().copied();
        t.col("volume_inner", rows.iter().map(|r| last(&r.volumes_inner)));
        t.col("volume_outer", rows.iter().map(|r| last(&r.volumes_outer)));
        for (k, deg) in rings_deg.iter().enumerate() {
            let name = volume_column(*deg).replacen("volume", "volume_inner", 1);
            t.col(name, rows.iter().map(|r| r.volumes_inner.get(k).copied()));
            let name = volume_column(*deg).replacen("volume", "volume_outer", 1);
            t.col(name, rows.iter().map(|r| r.volumes_outer.get(k).copied()));
        }
    }
    t.col("grid_points", rows.iter().map(|r| r.grid_points));
    for f in Failure::ALL {
        let name = if f == Failure::None {
            "points_full".to_string()
        } else {
            limit_column(f)
        };
        t.col(name, rows.iter().map(|r| r.limits[f as usize]));
    }
    for (c, name) in ["lowest_x", "lowest_y", "lowest_z"].iter().enumerate() {
        t.col(*name, rows.iter().map(|r| r.lowest_point.map(|p| p[c])));
    }
    for (c, name) in ["condition_min", "condition_median", "condition_max"]
        .iter()
        .enumerate()
    {
        t.col(*name, rows.iter().map(|r| r.condition.map(|p| p[c])));
    }
    if required {
        fn req(r: &DesignRow) -> Option<&RequiredRow> {
            r.required.as_ref()
        }
        t.col(
            "required_points",
            rows.iter().map(|r| req(r).map(|q| q.points as u64)),
        );
        t.col(
            "required_coverage",
            rows.iter().map(|r| req(r).map(|q| q.coverage)),
        );
        t.col(
            "required_first_failure",
            rows.iter().map(|r| req(r).map(|q| q.first_failure.clone())),
        );
        t.col(
            "condition_max_required",
            rows.iter().map(|r| req(r).map(|q| q.condition_max)),
        );
        for f in statics {
            t.col(
                format!("{}_{}", required_name(*f), f.unit_suffix()),
                rows.iter()
                    .map(|r| req(r).and_then(|q| q.statics_value(*f))),
            );
        }
    }
    statics_columns(&mut t, rows);
    t.col("status", rows.iter().map(|r| r.status.as_str()));
    t.col("error", rows.iter().map(|r| r.error.clone()));
    t.col("eval_seconds", rows.iter().map(|r| r.eval_seconds));
    t
}

/// With `workspace.statics`: a column per statics figure some row has, at
/// ϑmax (`force_worst_max_n`, `stiffness_min_n_per_um`,
/// `deflection_max_um`, `pose_error_max_um`, …); none otherwise.
fn statics_columns(t: &mut Table, rows: &[DesignRow]) {
    let mut names: Vec<&str> = Vec::new();
    for r in rows {
        for (n, _) in r.statics.iter().flat_map(|s| &s.values) {
            if !names.contains(&n.as_str()) {
                names.push(n);
            }
        }
    }
    // In the order of `Figure::ALL`, whichever design has them first.
    let rank = |n: &str| {
        crate::statics::Figure::ALL
            .iter()
            .position(|f| crate::workspace::statics_levels::level_column(*f) == n)
            .unwrap_or(usize::MAX)
    };
    names.sort_by_key(|n| rank(n));
    for name in names {
        let value = |r: &DesignRow| {
            r.statics
                .as_ref()?
                .values
                .iter()
                .find(|(n, _)| n == name)?
                .1
        };
        t.col(name.to_string(), rows.iter().map(value));
    }
}

/// Sweep plots from a designs table: for each swept key with several
/// values, volume against it, one line per combination of the other swept
/// keys (so a line joins designs that differ only in that key; a key that
/// moves with it, its `zip` partner, is not another key). Past
/// [`MAX_SWEEP_LINES`] combinations, only the designs with the keys after
/// the first other one at their first design's values are drawn, one line
/// per value of the first other key.
pub(crate) fn sweep_plots(dir: &Path, designs: &Table, swept: &[String]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let col = |k: &str| match designs.column(k) {
        Some(Values::F64(v)) => Ok(v),
        _ => Err(Error::Table {
            path: dir.join(format!("{}.parquet", designs.name)),
            message: format!("the designs table has no number column {k:?}"),
        }),
    };
    let vol = col(VOLUME)?;
    let cols: Vec<&Vec<Option<f64>>> = swept
        .iter()
        .map(|k| col(k))
        .collect::<std::result::Result<_, _>>()?;
    let height = designs.height();
    for (a, x) in swept.iter().enumerate() {
        let xs = cols[a];
        let mut distinct: Vec<f64> = xs.iter().flatten().copied().collect();
        distinct.sort_by(f64::total_cmp);
        distinct.dedup();
        if distinct.len() < 2 {
            continue;
        }
        // The other keys, without those that move with x (a `zip` partner:
        // every design with one value of x has one value of it).
        // Whether key `b` moves with key `k`: one value of k, one of b.
        let moves_with = |k: usize, b: usize| {
            let mut seen: std::collections::HashMap<u64, Option<u64>> = Default::default();
            (0..height).all(|i| {
                let kv = cols[k][i].map_or(u64::MAX, f64::to_bits);
                let bv = cols[b][i].map(f64::to_bits);
                *seen.entry(kv).or_insert(bv) == bv
            })
        };
        let others: Vec<usize> = (0..swept.len())
            .filter(|&b| b != a && !moves_with(a, b))
            .collect();
        let key = |i: usize, keys: &[usize]| values_key(&cols, i, keys);
        let mut rows: Vec<usize> = (0..height).collect();
        let mut group_keys = others.clone();
        let count = |rows: &[usize], keys: &[usize]| {
            let mut g: Vec<Vec<u64>> = rows.iter().map(|&i| key(i, keys)).collect();
            g.sort();
            g.dedup();
            g.len()
        };
        let mut title = format!("Workspace volume against {x}");
        if count(&rows, &group_keys) > MAX_SWEEP_LINES && others.len() > 1 {
            // Keys that move with the first other key stay free with it.
            let fixed: Vec<usize> = others[1..]
                .iter()
                .copied()
                .filter(|&b| !moves_with(others[0], b))
                .collect();
            let fixed = &fixed[..];
            let first = key(0, fixed);
            rows.retain(|&i| key(i, fixed) == first);
            group_keys = vec![others[0]];
            let at: Vec<String> = fixed
                .iter()
                .filter_map(|&b| Some(format!("{} = {}", swept[b], cols[b][0]?)))
                .collect();
            title = format!("{title} ({})", at.join(", "));
        }
        let series = sweep_series(&rows, &group_keys, swept, &cols, vol, a);
        let stem = match others.first() {
            Some(&o) => format!("sweep_volume_vs_{x}_by_{}", swept[o]),
            None => format!("sweep_volume_vs_{x}"),
        };
        let y_label = "volume V(ϑmax)";
        out.extend(write_png_and_svg(dir, &stem, |p, format| {
            write_sweep_plot(p, format, x, &series, y_label, &title, DEFAULT_SIZE)
        })?);
    }
    Ok(out)
}

/// The values of the keys `keys` of design `i`, as a grouping key.
fn values_key(cols: &[&Vec<Option<f64>>], i: usize, keys: &[usize]) -> Vec<u64> {
    keys.iter()
        .map(|&b| cols[b][i].map_or(u64::MAX, f64::to_bits))
        .collect()
}

/// The lines of a sweep plot against key `a`: the designs `rows` grouped
/// by the values of `group_keys`, each group's volumes against key `a`,
/// labelled by the group's values; at most [`MAX_SWEEP_LINES`].
fn sweep_series(
    rows: &[usize],
    group_keys: &[usize],
    swept: &[String],
    cols: &[&Vec<Option<f64>>],
    vol: &[Option<f64>],
    a: usize,
) -> Vec<(String, Vec<(f64, f64)>)> {
    let xs = cols[a];
    let mut groups: std::collections::BTreeMap<Vec<u64>, Vec<usize>> = Default::default();
    for &i in rows {
        groups
            .entry(values_key(cols, i, group_keys))
            .or_default()
            .push(i);
    }
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for members in groups.values() {
        let mut pts: Vec<(f64, f64)> = members
            .iter()
            .filter_map(|&i| Some((xs[i]?, vol[i]?)))
            .collect();
        pts.sort_by(|p, q| p.0.total_cmp(&q.0));
        let label: Vec<String> = group_keys
            .iter()
            .filter_map(|&b| Some(format!("{} = {}", swept[b], cols[b][members[0]]?)))
            .collect();
        let label = if label.is_empty() {
            "volume".to_string()
        } else {
            label.join(", ")
        };
        series.push((label, pts));
    }
    if series.len() > MAX_SWEEP_LINES {
        series.truncate(MAX_SWEEP_LINES);
    }
    series
}

/// The most lines a sweep plot draws.
pub(crate) const MAX_SWEEP_LINES: usize = 24;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_columns_are_the_models_parameters() {
        for (preset, model, n) in [
            ("table1", Model::Stewart, 8),
            ("table2", Model::Guideway, 10),
        ] {
            let spec = crate::study::DesignSpec::preset(preset).unwrap().resolved();
            let cols = param_columns(model);
            assert_eq!(cols.len(), n);
            // platform_offset_deg has a default (60°) and need not be set.
            let set = |k: &&str| *k == "platform_offset_deg" || spec.get(k).is_some();
            assert!(cols.iter().all(set), "{preset}: {cols:?}");
        }
        assert_eq!(param_columns(Model::Stewart).last(), Some(&"l_tool"));
    }
}
