//! The study engine: one loop that runs every study kind.
//!
//! A kind has two halves: its evaluation ([`KindEvaluation`]) says what its
//! work units are and how to evaluate one into rows; its report
//! ([`KindReport`]) how rows become tables, pictures (drawn from the tables
//! alone), other files and a summary. The engine owns the rest, once for
//! every kind: the output directory and its lock, sharding by unit id, the
//! resume journal, parallelism and the thread count, progress, atomic
//! writes of the tables in the study's `output.formats`, the Parquet
//! key–value metadata and `run.json`, merging shards ([`merge`]) and
//! redrawing a results directory's pictures ([`redraw`]). The one dispatch
//! from a study to its kind is [`super::kinds`]'s registration.
//!
//! Output directories: `--out DIR` (or the study's `output.dir`, or
//! `results/NAME`); a shard `K/N` always writes into `DIR/shard-K-of-N`, so
//! the shards of one job never collide.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::Serialize;

use super::journal::{read_journal, Finished, Journal, JournalHeader, JOURNAL_FILE};
use super::kinds::{self, KindVisitor, StudyKindDef};
use super::run_meta::{RunMeta, RUN_FILE};
use super::Study;
use crate::error::{Error, Result};
use crate::table::Table;

/// One shard of a study: the units whose id is `index` modulo `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based shard index `K`.
    pub index: usize,
    /// Number of shards `N`.
    pub count: usize,
}

impl Shard {
    /// Shard `k` of `n`; `0 ≤ k < n` or an error naming `what`.
    pub fn new(k: usize, n: usize, what: &str) -> Result<Self> {
        if n == 0 || k >= n {
            return Err(Error::invalid(
                what,
                format!("{k}/{n}"),
                "K/N with 0 ≤ K < N",
            ));
        }
        Ok(Self { index: k, count: n })
    }

    /// Parses `K/N` (a user's `--shard`), naming `what` in errors.
    pub fn parse(s: &str, what: &str) -> Result<Self> {
        let bad = || Error::invalid(what, format!("{s:?}"), "K/N with 0 ≤ K < N");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k = k.trim().parse().map_err(|_| bad())?;
        let n = n.trim().parse().map_err(|_| bad())?;
        Self::new(k, n, what)
    }

    /// Parses a label written by [`Shard::label`]: `all` (no shard) or `K/N`.
    pub(crate) fn parse_label(s: &str) -> std::result::Result<Option<Self>, String> {
        match s {
            "all" => Ok(None),
            s => Self::parse(s, "shard")
                .map(Some)
                .map_err(|_| format!("unknown shard {s:?}")),
        }
    }

    /// `K/N`, or `all` without a shard.
    pub(crate) fn label(shard: Option<Self>) -> String {
        shard.map_or_else(|| "all".into(), |s| format!("{}/{}", s.index, s.count))
    }

    /// Whether unit `id` belongs to this shard.
    pub(crate) fn contains(&self, id: usize) -> bool {
        id % self.count == self.index
    }

    /// The shard's subdirectory, `shard-K-of-N`.
    pub(crate) fn dir_name(&self) -> String {
        format!("shard-{}-of-{}", self.index, self.count)
    }

    /// The shard a cluster scheduler gives this process: a Slurm job array
    /// (`SLURM_ARRAY_TASK_ID`, `SLURM_ARRAY_TASK_COUNT`, `SLURM_ARRAY_TASK_MIN`)
    /// or an indexed Kubernetes Job (`JOB_COMPLETION_INDEX` with
    /// `STEWART_SHARD_COUNT`); `None` outside a scheduler.
    pub fn from_env() -> Result<Option<Self>> {
        let var = |k: &str| std::env::var(k).ok();
        let parse = |v: &str, what: &str| -> Result<usize> {
            v.trim()
                .parse()
                .map_err(|_| Error::invalid(what, format!("{v:?}"), "a whole number ≥ 0"))
        };
        if let (Some(id), Some(count)) = (var("SLURM_ARRAY_TASK_ID"), var("SLURM_ARRAY_TASK_COUNT"))
        {
            let min =
                var("SLURM_ARRAY_TASK_MIN").map_or(Ok(0), |m| parse(&m, "SLURM_ARRAY_TASK_MIN"))?;
            let k = parse(&id, "SLURM_ARRAY_TASK_ID")?.saturating_sub(min);
            let n = parse(&count, "SLURM_ARRAY_TASK_COUNT")?;
            return Self::new(k, n, "SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT").map(Some);
        }
        if let Some(idx) = var("JOB_COMPLETION_INDEX") {
            let count = var("STEWART_SHARD_COUNT").ok_or_else(|| {
                Error::invalid(
                    "STEWART_SHARD_COUNT",
                    "(unset)",
                    "the Job's completions, needed with JOB_COMPLETION_INDEX",
                )
            })?;
            let k = parse(&idx, "JOB_COMPLETION_INDEX")?;
            let n = parse(&count, "STEWART_SHARD_COUNT")?;
            return Self::new(k, n, "JOB_COMPLETION_INDEX/STEWART_SHARD_COUNT").map(Some);
        }
        Ok(None)
    }
}

/// How a kind's work is split over the shards of a cluster job.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sharding {
    /// Shard `K` of `N` runs the units whose id is `K` modulo `N`, all of
    /// them; a merge joins the shards' tables.
    Units,
    /// Each unit needs the ones before (an optimisation's generations):
    /// shard `K` of `N` replays the units merged so far (the journal of
    /// the shards' parent directory), evaluates its share of the next one
    /// and stops; a merge adds that unit to the parent's journal, and the
    /// next job array goes on from there. `stewart run` without a shard
    /// then writes the tables, the same as a run on one machine.
    Shares,
}

/// Watches a run: the engine calls it from worker threads. Every method
/// has an empty default, so an observer implements only what it shows.
/// The plain log lines are [`super::progress::LogProgress`]; the `stewart`
/// binary adds a terminal bar.
pub trait Progress: Sync {
    /// The run starts: `total` units of which `done` are already finished;
    /// `unit` and `work` name what is counted (`designs`, `points`).
    fn start(&self, _unit: &str, _work: &str, _total: u64, _done: u64) {}
    /// `n` more pieces of work (grid points, solves, samples) are done.
    fn work(&self, _n: u64) {}
    /// One more unit is finished and journaled.
    fn unit_done(&self) {}
    /// Something the user should know (a skipped combination, a resume).
    fn note(&self, _message: &str) {}
    /// The run counts its progress in work rather than units: `total`
    /// pieces of work of which `done` are already finished (e.g. the
    /// evaluations of an optimisation, whose units are generations).
    fn work_total(&self, _total: u64, _done: u64) {}
    /// A short line on the state of the run (the best objective so far),
    /// replacing the previous one.
    fn status(&self, _message: &str) {}
    /// The run is over.
    fn finish(&self) {}
    /// Whether the run should stop: checked before each unit; a unit
    /// already running finishes and is journaled, then the run ends with
    /// [`Error::Interrupted`] (a rerun resumes from the journal).
    fn cancelled(&self) -> bool {
        false
    }
}

/// The observer that shows nothing.
pub struct NoProgress;
impl Progress for NoProgress {}

/// What one unit's evaluation may use besides its id.
pub struct UnitContext<'a> {
    /// Where the unit may draw its own pictures (`None`: no pictures).
    pub pictures_dir: Option<&'a Path>,
    /// The study's output directory (for per-unit files such as `boxes/`).
    pub out_dir: &'a Path,
    progress: &'a dyn Progress,
    notes: &'a Mutex<Vec<String>>,
}

impl UnitContext<'_> {
    /// Reports `n` more pieces of work.
    pub(crate) fn work(&self, n: u64) {
        self.progress.work(n);
    }

    /// Whether the run is asked to stop ([`Progress::cancelled`]): long
    /// work inside a unit (a certification) checks it and ends with
    /// [`Error::Interrupted`]; the unit is then not journaled.
    pub(crate) fn cancelled(&self) -> bool {
        self.progress.cancelled()
    }

    /// Shows a short line on the state of the run (not kept in the report).
    pub(crate) fn status(&self, message: &str) {
        self.progress.status(message);
    }

    /// Records a note for the report (and shows it).
    pub(crate) fn note(&self, message: String) {
        self.progress.note(&message);
        if let Ok(mut n) = self.notes.lock() {
            n.push(message);
        }
    }
}

/// The evaluation half of a study kind, as the engine sees it: what its
/// work units are and how one is evaluated into rows. Implementations live
/// in [`super::kinds`] (each kind's `evaluate.rs`); with a [`KindReport`]
/// a kind gets sharding, resume, progress, tables, metadata and merging
/// from the engine.
pub trait KindEvaluation: Sync {
    /// One row of the kind's main table (stored in the journal).
    type Row: Serialize + DeserializeOwned + Send + Sync;
    /// The kind's name in files (`workspace`, …).
    fn name(&self) -> &'static str;
    /// Number of work units in the whole study; ids are `0..unit_count()`.
    fn unit_count(&self) -> usize;
    /// What a unit is, plural (`designs`), and what its work is (`points`).
    fn labels(&self) -> (&'static str, &'static str);
    /// Whether units may run in parallel (a timing study runs them one
    /// after the other, each using the thread pool inside).
    fn parallel_units(&self) -> bool {
        true
    }
    /// How the work is split over shards: by unit, or (when each unit
    /// depends on the ones before, as an optimisation's generations do)
    /// one unit at a time, in shares.
    fn sharding(&self) -> Sharding {
        Sharding::Units
    }
    /// With [`Sharding::Shares`]: the rows of `shard`'s share of `unit`,
    /// the units before it replayed. The rows of all the shares of a unit,
    /// interleaved (share `K` of `N` holds the unit's rows `K`, `K + N`,
    /// …), are the unit's rows. `earlier`: the share as this shard
    /// journaled it before, returned (with `true`) if it is the share the
    /// kind would evaluate now, else refused.
    fn evaluate_share(
        &self,
        _unit: usize,
        _shard: Shard,
        _earlier: Option<Vec<Self::Row>>,
        _ctx: &UnitContext,
    ) -> Result<(Vec<Self::Row>, bool)> {
        Err(Error::Internal(format!(
            "a {} study is not evaluated in shares",
            self.name()
        )))
    }
    /// With [`Sharding::Shares`]: the work of `shard`'s share of `unit`.
    fn share_work(&self, _unit: usize, _shard: Shard) -> u64 {
        0
    }
    /// The total work of the run, when progress should count work rather
    /// than units (see [`Progress::work_total`]).
    fn work_total(&self) -> Option<u64> {
        None
    }
    /// The work of one unit (with [`KindEvaluation::work_total`]).
    fn unit_work(&self, _unit: usize) -> u64 {
        0
    }
    /// Rebuilds the kind's state from a unit finished by an earlier run,
    /// before any unit is evaluated; called in unit order for every
    /// journaled unit. Kinds whose units depend on the units before (an
    /// optimiser's generations) replay them here; others need nothing. An
    /// error says why the journaled unit cannot be trusted.
    fn replay(&self, _unit: usize, _rows: &[Self::Row]) -> std::result::Result<(), String> {
        Ok(())
    }
    /// Evaluates one unit into its rows, in table order. An error stops the
    /// run (units already finished stay in the journal).
    fn evaluate(&self, unit: usize, ctx: &UnitContext) -> Result<Vec<Self::Row>>;
    /// Whether a row records a failed evaluation (counted in the report).
    fn failed(&self, _row: &Self::Row) -> bool {
        false
    }
    /// SHA-256 of the input files the study names (empty: none), kept in
    /// the journal header so that a resume refuses a changed input.
    fn inputs_sha256(&self) -> String {
        String::new()
    }
    /// Pictures that need evaluating more once every unit is done (the
    /// workspace of an optimisation's best design), drawn into `dir` after
    /// the report's pictures when the study draws pictures. Returns the
    /// files written; a picture it skips is said in `notes` (kept in
    /// `run.json` and the report).
    fn final_pictures(
        &self,
        _rows: &[Self::Row],
        _dir: &Path,
        _notes: &mut Vec<String>,
    ) -> Result<Vec<PathBuf>> {
        Ok(Vec::new())
    }
}

/// The report half of a study kind: how rows become tables, pictures,
/// other files and a summary. It is built from the study alone (no input
/// files), so a merge and `stewart plot` use the same report as the run.
/// Implementations live in each kind's `report.rs`.
pub trait KindReport {
    /// The rows it reports (the evaluation's [`KindEvaluation::Row`]).
    type Row: Serialize + DeserializeOwned + Send + Sync;
    /// The tables of the rows of all units (or of one shard's), in unit order.
    fn tables(&self, rows: &[Self::Row]) -> Vec<Table>;
    /// The names of the tables [`KindReport::pictures`] reads (redrawing
    /// reads them back from `NAME.parquet`).
    fn picture_tables(&self) -> &'static [&'static str] {
        &[]
    }
    /// Pictures drawn from the tables alone into `dir` (not per unit);
    /// `partial` is true for a shard, whose study-wide plots are left to
    /// the merge. A table it reads that is not in `tables` draws nothing.
    /// Returns the files written.
    fn pictures(&self, _tables: &[Table], _dir: &Path, _partial: bool) -> Result<Vec<PathBuf>> {
        Ok(Vec::new())
    }
    /// Redraws the per-unit pictures of the results directory `dir` from
    /// the tables saved next to them (e.g. workspace sections); returns
    /// how many files were written.
    fn redraw_unit_pictures(&self, _dir: &Path) -> Result<usize> {
        Ok(0)
    }
    /// Files other than tables and pictures, written into `dir` after the
    /// tables (e.g. the best design of an optimisation as a design file).
    fn extra_files(&self, _rows: &[Self::Row], _dir: &Path) -> Result<Vec<PathBuf>> {
        Ok(Vec::new())
    }
    /// A short text table of the results, for a terminal.
    fn summary(&self, rows: &[Self::Row]) -> String;
    /// Notes on the rows of a run or a merge, said at its end and kept in
    /// `run.json` (e.g. the designs of the sweep that could not be built).
    fn closing_notes(&self, _rows: &[Self::Row]) -> Vec<String> {
        Vec::new()
    }
    /// The report page of a results directory of this kind, built from the
    /// directory alone (its tables, `run.json`, saved sections; see
    /// [`crate::report`]): the answer, tables, plots and 3-D view it shows.
    fn page(
        &self,
        study: &Study,
        results: &crate::report::ResultsDir,
    ) -> Result<crate::report::Page>;
}

/// How to run a study.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Output directory (default: the study's `output.dir`, else `results/NAME`).
    pub out: Option<PathBuf>,
    /// Run only this shard (into `OUT/shard-K-of-N`).
    pub shard: Option<Shard>,
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    /// Directory that relative paths in the study are resolved against
    /// (the study file's directory; default the current one).
    pub base_dir: PathBuf,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct RunReport {
    /// The output directory.
    pub dir: PathBuf,
    /// Study kind.
    pub kind: &'static str,
    /// What a unit is (`designs`, `runs`, …).
    pub unit_label: &'static str,
    /// Units of this run (the shard's, or all).
    pub units: usize,
    /// Units found finished in the journal and not evaluated again.
    pub skipped: usize,
    /// Units evaluated now.
    pub evaluated: usize,
    /// Rows recording a failed evaluation (e.g. a design that cannot be built).
    pub failed: usize,
    /// Rows in the main table.
    pub rows: usize,
    /// Wall time, seconds.
    pub elapsed_s: f64,
    /// Files written (tables, pictures, `run.json`).
    pub files: Vec<PathBuf>,
    /// Notes from the evaluation.
    pub notes: Vec<String>,
    /// The kind's text summary of the results.
    pub summary: String,
    /// The run evaluated a shard's share of one unit and wrote no tables
    /// ([`Sharding::Shares`]).
    pub share: bool,
}

/// The output directory of a run (see the module documentation).
pub(crate) fn output_dir(study: &Study, out: Option<&Path>, shard: Option<Shard>) -> PathBuf {
    let base = out.map(Path::to_path_buf).unwrap_or_else(|| {
        study
            .file
            .output
            .dir
            .as_ref()
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from("results").join(&study.file.name))
    });
    match shard {
        Some(s) => base.join(s.dir_name()),
        None => base,
    }
}

/// Runs (or resumes) a study of any kind.
pub fn run_study(study: &Study, opts: &RunOptions, progress: &dyn Progress) -> Result<RunReport> {
    struct Run<'a>(&'a RunOptions, &'a dyn Progress);
    impl KindVisitor for Run<'_> {
        type Output = Result<RunReport>;
        fn visit<K: StudyKindDef>(self, study: &Study, settings: &K::Settings) -> Self::Output {
            Ok(run_kind_of::<K>(study, settings, self.0, self.1)?.0)
        }
    }
    kinds::dispatch(study, Run(opts, progress))
}

/// Checks a study as a run would before any work: the kind's settings and
/// every input it names (e.g. trajectory files, relative to `base_dir`).
/// Returns the number of work units.
pub fn check(study: &Study, base_dir: &Path) -> Result<usize> {
    struct Check<'a>(&'a Path);
    impl KindVisitor for Check<'_> {
        type Output = Result<usize>;
        fn visit<K: StudyKindDef>(self, study: &Study, settings: &K::Settings) -> Self::Output {
            Ok(K::evaluation(study, settings, self.0)?.unit_count())
        }
    }
    kinds::dispatch(study, Check(base_dir))
}

/// Runs (or resumes) a study of kind `K` whose checked settings are
/// `settings`: builds both halves of the kind (inputs relative to
/// `opts.base_dir`) and runs them; returns the report and all rows.
pub(crate) fn run_kind_of<K: StudyKindDef>(
    study: &Study,
    settings: &K::Settings,
    opts: &RunOptions,
    progress: &dyn Progress,
) -> Result<(RunReport, Vec<K::Row>)> {
    let evaluation = K::evaluation(study, settings, &opts.base_dir)?;
    run_kind(
        &evaluation,
        &K::report(study, settings),
        study,
        opts,
        progress,
    )
}

/// Runs `f` on a pool of `threads` workers (or the global pool).
fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T> {
    match threads {
        None => Ok(f()),
        Some(0) => Err(Error::invalid("threads", 0, "1 or more")),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(|pool| pool.install(f))
            .map_err(|e| Error::Internal(format!("cannot start {n} threads: {e}"))),
    }
}

/// The output directory of a run, created and locked, with its stale
/// temporary files removed (noted in `ctx`'s notes by the caller).
fn open_output_dir(dir: &Path) -> Result<(DirLock, usize)> {
    crate::output::check_output_dir(dir)
        .map_err(|e| Error::input(dir, format!("the output directory {e}")))?;
    std::fs::create_dir_all(dir).map_err(|e| Error::io("create", dir, e))?;
    let lock = DirLock::acquire(dir)?;
    let stale =
        crate::output::remove_stale_temporaries(dir).map_err(|e| Error::io("clean up", dir, e))?;
    Ok((lock, stale))
}

/// Runs (or resumes) a study with the two halves of its kind; returns the
/// report and all rows of the run, in unit order.
pub(crate) fn run_kind<E, R>(
    evaluation: &E,
    report: &R,
    study: &Study,
    opts: &RunOptions,
    progress: &dyn Progress,
) -> Result<(RunReport, Vec<E::Row>)>
where
    E: KindEvaluation,
    R: KindReport<Row = E::Row>,
{
    let t0 = Instant::now();
    let kind = evaluation;
    if let Some(shard) = opts.shard.filter(|_| kind.sharding() == Sharding::Shares) {
        return run_share(kind, study, opts, shard, progress);
    }
    let dir = output_dir(study, opts.out.as_deref(), opts.shard);
    let (_lock, stale) = open_output_dir(&dir)?;
    let notes = Mutex::new(Vec::new());
    let pictures_dir = study.file.output.pictures.then(|| dir.join("pictures"));
    let ctx = UnitContext {
        pictures_dir: pictures_dir.as_deref(),
        out_dir: &dir,
        progress,
        notes: &notes,
    };
    if stale > 0 {
        ctx.note(format!(
            "removed {stale} temporary files of an interrupted run"
        ));
    }
    let in_shard = |u: usize| opts.shard.is_none_or(|s| s.contains(u));
    let header = journal_header(kind, study, opts.shard);
    let (journal, finished): (Journal, Finished<E::Row>) = Journal::open(&dir, &header, &in_shard)?;
    let units: Vec<usize> = (0..kind.unit_count()).filter(|&u| in_shard(u)).collect();
    let (unit_label, _) = kind.labels();
    if !finished.is_empty() {
        ctx.note(format!(
            "resuming {}: {} of {} {unit_label} already done",
            dir.display(),
            finished.len(),
            units.len()
        ));
    }
    let evaluated = evaluate_units(kind, &ctx, journal, &finished, &units, opts.threads)?;
    let n_evaluated = evaluated.len();
    let mut all: BTreeMap<usize, Vec<E::Row>> = finished;
    all.extend(evaluated);
    let rows: Vec<E::Row> = all.into_values().flatten().collect();
    for n in report.closing_notes(&rows) {
        ctx.note(n);
    }
    let mut meta = RunMeta::new(study, kind.name(), opts.shard, units.len());
    meta.notes = notes.lock().map(|n| n.clone()).unwrap_or_default();
    let noted = meta.notes.len();
    let files = write_outputs(
        report,
        study,
        &rows,
        &dir,
        &mut meta,
        opts.shard.is_some(),
        || {
            let mut skipped = Vec::new();
            let files = kind.final_pictures(&rows, &dir.join("pictures"), &mut skipped)?;
            for n in &skipped {
                ctx.note(n.clone());
            }
            Ok((files, skipped))
        },
    )?;
    // A report page that failed (the last note, after the pictures').
    if let Some(n) = meta.notes[noted..]
        .iter()
        .find(|n| n.starts_with("the report page of"))
    {
        ctx.note(n.clone());
    }
    let run_report = RunReport {
        dir,
        kind: kind.name(),
        unit_label,
        units: units.len(),
        skipped: units.len() - n_evaluated,
        evaluated: n_evaluated,
        failed: rows.iter().filter(|r| kind.failed(r)).count(),
        rows: rows.len(),
        elapsed_s: t0.elapsed().as_secs_f64(),
        files,
        notes: notes.into_inner().unwrap_or_default(),
        summary: report.summary(&rows),
        share: false,
    };
    Ok((run_report, rows))
}

/// The journal header of a run of `kind` over `shard`.
fn journal_header<E: KindEvaluation>(
    kind: &E,
    study: &Study,
    shard: Option<Shard>,
) -> JournalHeader {
    JournalHeader {
        study_sha256: crate::study::run_meta::sha256_hex(&study.source),
        kind: kind.name().into(),
        shard: Shard::label(shard),
        units: kind.unit_count(),
        inputs_sha256: kind.inputs_sha256(),
    }
}

/// Replays `merged` (units `0..n` in order, from the journal at `path`)
/// into `kind`.
fn replay_in_order<E: KindEvaluation>(
    kind: &E,
    merged: &Finished<E::Row>,
    path: &Path,
) -> Result<()> {
    for (n, (u, rows)) in merged.iter().enumerate() {
        // Unit n is on line n + 2 (after the header).
        let line = n + 2;
        if *u != n {
            return Err(Error::Journal {
                path: path.to_path_buf(),
                line,
                reason: format!("unit {u} follows a missing unit {n}"),
            });
        }
        kind.replay(*u, rows).map_err(|reason| Error::Journal {
            path: path.to_path_buf(),
            line,
            reason,
        })?;
    }
    Ok(())
}

/// A shard's share of the next unit of a kind with [`Sharding::Shares`]:
/// the units merged so far (`OUT/journal.jsonl`) replayed, the share
/// evaluated into `OUT/shard-K-of-N/journal.jsonl` (a rerun finds it
/// there), and `run.json` beside it for the merge. No tables.
fn run_share<E: KindEvaluation>(
    kind: &E,
    study: &Study,
    opts: &RunOptions,
    shard: Shard,
    progress: &dyn Progress,
) -> Result<(RunReport, Vec<E::Row>)> {
    let t0 = Instant::now();
    let parent = output_dir(study, opts.out.as_deref(), None);
    let dir = parent.join(shard.dir_name());
    let (_lock, stale) = open_output_dir(&dir)?;
    let notes = Mutex::new(Vec::new());
    let ctx = UnitContext {
        pictures_dir: None,
        out_dir: &dir,
        progress,
        notes: &notes,
    };
    if stale > 0 {
        ctx.note(format!(
            "removed {stale} temporary files of an interrupted run"
        ));
    }
    let merged_path = parent.join(JOURNAL_FILE);
    let merged: Finished<E::Row> = if merged_path.exists() {
        super::journal::read_journal_of(&merged_path, &journal_header(kind, study, None))?
    } else {
        BTreeMap::new()
    };
    replay_in_order(kind, &merged, &merged_path)?;
    let next = merged.len();
    let total = kind.unit_count();
    let (journal, mut done): (Journal, Finished<E::Row>) =
        Journal::open(&dir, &journal_header(kind, study, Some(shard)), &|_| true)?;
    let (unit_label, work_label) = kind.labels();
    let label = Shard::label(Some(shard));
    let mut evaluated = 0;
    let rows: Vec<E::Row> = if next >= total {
        ctx.note(format!(
            "all {total} {unit_label} are merged into {}; `stewart run` without a shard writes the tables",
            parent.display()
        ));
        Vec::new()
    } else if let Some(earlier) = done.remove(&next) {
        let (rows, _) = kind.evaluate_share(next, shard, Some(earlier), &ctx)?;
        ctx.note(format!(
            "shard {label} has already evaluated its share of unit {} of {total}; merge the shards",
            next + 1
        ));
        rows
    } else {
        progress.start(unit_label, work_label, 1, 0);
        progress.work_total(kind.share_work(next, shard), 0);
        if progress.cancelled() {
            return Err(Error::Interrupted(format!(
                "the run was stopped before shard {label} evaluated its share of unit {}",
                next + 1
            )));
        }
        let (rows, _) = with_threads(opts.threads, || {
            kind.evaluate_share(next, shard, None, &ctx)
        })??;
        let mut journal = journal;
        journal.append(next, &rows)?;
        progress.unit_done();
        progress.finish();
        evaluated = 1;
        rows
    };
    let mut meta = RunMeta::new(study, kind.name(), Some(shard), 1);
    meta.notes = notes.lock().map(|n| n.clone()).unwrap_or_default();
    let run_json = dir.join(RUN_FILE);
    let text = serde_json::to_string_pretty(&meta).map_err(|e| Error::Internal(e.to_string()))?;
    crate::output::write_atomic(&run_json, text.as_bytes())
        .map_err(|e| Error::io("write", &run_json, e))?;
    let summary = if next < total {
        format!(
            "shard {label}: {} rows of unit {} of {total} in {}\n",
            rows.len(),
            next + 1,
            dir.join(JOURNAL_FILE).display()
        )
    } else {
        String::new()
    };
    let report = RunReport {
        dir: dir.clone(),
        kind: kind.name(),
        unit_label,
        units: usize::from(next < total),
        skipped: usize::from(next < total) - evaluated,
        evaluated,
        failed: rows.iter().filter(|r| kind.failed(r)).count(),
        rows: rows.len(),
        elapsed_s: t0.elapsed().as_secs_f64(),
        files: vec![dir.join(JOURNAL_FILE), run_json],
        notes: notes.into_inner().unwrap_or_default(),
        summary,
        share: true,
    };
    Ok((report, rows))
}

/// Replays the journaled units into the kind, then evaluates the units of
/// `units` that are not finished (in parallel when the kind allows),
/// journaling each; returns the rows of the units evaluated now.
fn evaluate_units<E: KindEvaluation>(
    kind: &E,
    ctx: &UnitContext,
    journal: Journal,
    finished: &Finished<E::Row>,
    units: &[usize],
    threads: Option<usize>,
) -> Result<Vec<(usize, Vec<E::Row>)>> {
    let (progress, dir) = (ctx.progress, ctx.out_dir);
    let todo: Vec<usize> = units
        .iter()
        .copied()
        .filter(|u| !finished.contains_key(u))
        .collect();
    let (unit_label, work_label) = kind.labels();
    for (n, (u, rows)) in finished.iter().enumerate() {
        // Kinds that replay run their units in order: unit n is on line n + 2.
        kind.replay(*u, rows).map_err(|reason| Error::Journal {
            path: dir.join(JOURNAL_FILE),
            line: n + 2,
            reason,
        })?;
    }
    progress.start(
        unit_label,
        work_label,
        units.len() as u64,
        finished.len() as u64,
    );
    if let Some(total) = kind.work_total() {
        let done = finished.keys().map(|u| kind.unit_work(*u)).sum();
        progress.work_total(total, done);
    }
    let journal = Mutex::new(journal);
    let evaluate = |u: &usize| -> Result<(usize, Vec<E::Row>)> {
        if progress.cancelled() {
            return Err(Error::Interrupted(format!(
                "the run was stopped; the {unit_label} finished so far are in {} and a rerun resumes from there",
                dir.join(JOURNAL_FILE).display()
            )));
        }
        let rows = kind.evaluate(*u, ctx)?;
        journal
            .lock()
            .map_err(|_| Error::Internal("the journal lock is poisoned".into()))?
            .append(*u, &rows)?;
        progress.unit_done();
        Ok((*u, rows))
    };
    let evaluated = with_threads(threads, || -> Result<Vec<(usize, Vec<E::Row>)>> {
        if kind.parallel_units() {
            todo.par_iter().map(evaluate).collect()
        } else {
            todo.iter().map(evaluate).collect()
        }
    });
    progress.finish();
    evaluated?
}

/// Writes the tables (in the study's formats), the extra files, the
/// report's pictures, then those of `final_pictures` (files written, notes
/// added to `meta`), and `run.json`.
fn write_outputs<R: KindReport>(
    report: &R,
    study: &Study,
    rows: &[R::Row],
    dir: &Path,
    meta: &mut RunMeta,
    partial: bool,
    final_pictures: impl FnOnce() -> Result<(Vec<PathBuf>, Vec<String>)>,
) -> Result<Vec<PathBuf>> {
    let tables = report.tables(rows);
    let pairs = meta.pairs();
    let mut files = Vec::new();
    for t in &tables {
        files.extend(crate::output::tables::write_table(
            dir,
            t,
            &study.file.output.formats,
            &pairs,
        )?);
    }
    files.extend(report.extra_files(rows, dir)?);
    if study.file.output.pictures {
        files.extend(report.pictures(&tables, dir, partial)?);
        let (pictures, notes) = final_pictures()?;
        files.extend(pictures);
        meta.notes.extend(notes);
    }
    let run_json = dir.join(RUN_FILE);
    let text = serde_json::to_string_pretty(meta).map_err(|e| Error::Internal(e.to_string()))?;
    crate::output::write_atomic(&run_json, text.as_bytes())
        .map_err(|e| Error::io("write", &run_json, e))?;
    files.push(run_json);
    if study.file.output.report {
        // Built from the directory just written, as `stewart report` builds
        // it. A page that cannot be written loses nothing: the tables are
        // there, and the failure is a note (`stewart report DIR` retries).
        match crate::report::write_report(dir, None) {
            Ok((page, _)) => files.push(page),
            Err(e) => meta.notes.push(report_failed(dir, &e)),
        }
    }
    Ok(files)
}

/// The note of a report page that could not be written into `dir`.
pub(crate) fn report_failed(dir: &Path, e: &Error) -> String {
    format!(
        "the report page of {} was not written ({e}); the tables are; `stewart report {}` tries again",
        dir.display(),
        dir.display()
    )
}

/// The lock of an output directory, held for a run: an advisory lock on
/// `DIR/.stewart.lock`, released by the operating system when the process
/// ends however it ends, so a killed run never leaves a stale lock. The file
/// names its holder and is never removed (removing it would let two runs
/// lock two different files).
pub struct DirLock {
    _file: std::fs::File,
}

/// The lock file's name in an output directory.
pub(crate) const LOCK_FILE: &str = ".stewart.lock";

impl DirLock {
    /// Takes the lock of `dir`, or fails with [`Error::Locked`] naming the holder.
    pub fn acquire(dir: &Path) -> Result<Self> {
        use std::io::{Read, Seek, Write};
        let path = dir.join(LOCK_FILE);
        let io = |e| Error::io("lock", &path, e);
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(io)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                return Err(Error::Locked {
                    dir: dir.to_path_buf(),
                    holder: holder.trim().to_string(),
                });
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io(e)),
        }
        file.set_len(0).map_err(io)?;
        file.seek(std::io::SeekFrom::Start(0)).map_err(io)?;
        writeln!(
            file,
            "process {} since {}",
            std::process::id(),
            crate::study::run_meta::now_rfc3339()
        )
        .map_err(io)?;
        file.sync_data().map_err(io)?;
        Ok(Self { _file: file })
    }
}

/// What a merge did.
#[derive(Debug, Clone, PartialEq)]
pub struct MergeReport {
    /// The output directory.
    pub dir: PathBuf,
    /// Study kind.
    pub kind: &'static str,
    /// Units merged.
    pub units: usize,
    /// Units of the whole study.
    pub study_units: usize,
    /// Rows in the main table.
    pub rows: usize,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// The merge added one unit to the journal of `dir` (a study with
    /// [`Sharding::Shares`]), and wrote no tables.
    pub shares: bool,
    /// Notes of the merge (a report page that could not be written).
    pub notes: Vec<String>,
}

/// Merges shard directories (`stewart run --shard K/N` outputs) of one study
/// into `out`: the same tables, pictures and journal the unsharded run
/// writes. The shards must be of one study and one shard count, each at
/// most once, and — unless `partial` — cover every shard, each finished.
pub fn merge(dirs: &[PathBuf], out: &Path, partial: bool) -> Result<MergeReport> {
    struct Merge<'a>(&'a [PathBuf], &'a Path, bool);
    impl KindVisitor for Merge<'_> {
        type Output = Result<MergeReport>;
        fn visit<K: StudyKindDef>(self, study: &Study, settings: &K::Settings) -> Self::Output {
            if let Some(why) = K::UNMERGEABLE {
                return Err(Error::Merge(why.into()));
            }
            let units = K::units(study, settings);
            if K::MERGES_SHARES {
                if self.2 {
                    return Err(Error::Merge(format!(
                        "--partial does not apply to {} studies: each unit needs the share of every shard",
                        study.file.kind().name()
                    )));
                }
                return merge_shares::<K::Row>(study, units, self.0, self.1);
            }
            merge_kind(
                &K::report(study, settings),
                study,
                units,
                self.0,
                self.1,
                self.2,
            )
        }
    }
    let first = dirs
        .first()
        .ok_or_else(|| Error::Merge("no directories to merge".into()))?;
    let meta = RunMeta::read(first)?;
    let study = Study::from_yaml(&meta.study_yaml)
        .map_err(|e| Error::input(&first.join(RUN_FILE), format!("its study: {e}")))?;
    kinds::dispatch(&study, Merge(dirs, out, partial))
}

/// Merges the shares of the next unit of a study with
/// [`Sharding::Shares`] (`total` units): every shard of one count must
/// have evaluated its share of it; their rows, interleaved, are appended
/// to the journal in `out` (the shards' parent directory) as that unit.
fn merge_shares<Row: Serialize + DeserializeOwned>(
    study: &Study,
    total: usize,
    dirs: &[PathBuf],
    out: &Path,
) -> Result<MergeReport> {
    let kind = study.file.kind().name();
    let sha = crate::study::run_meta::sha256_hex(&study.source);
    let mut shares: BTreeMap<usize, (PathBuf, Finished<Row>)> = BTreeMap::new();
    let mut count = None;
    let mut inputs = None;
    for d in dirs {
        if !d.join(JOURNAL_FILE).is_file() {
            return Err(Error::input(
                d,
                format!(
                    "has no {JOURNAL_FILE}: not a shard's output directory, or its task has not run yet"
                ),
            ));
        }
        let (h, finished) = super::journal::read_share_journal::<Row>(&d.join(JOURNAL_FILE))?;
        let shard = Shard::parse_label(&h.shard)
            .map_err(|r| Error::input(d, r))?
            .ok_or_else(|| Error::Merge(format!("{} holds an unsharded run", d.display())))?;
        if h.study_sha256 != sha || h.units != total || h.kind != kind {
            return Err(Error::Merge(format!(
                "{} holds a run of a different study file than {}",
                d.display(),
                dirs[0].display()
            )));
        }
        if *inputs.get_or_insert_with(|| h.inputs_sha256.clone()) != h.inputs_sha256 {
            return Err(Error::Merge(format!(
                "{} ran on other input files (a points file) than {}",
                d.display(),
                dirs[0].display()
            )));
        }
        if *count.get_or_insert(shard.count) != shard.count {
            return Err(Error::Merge(format!(
                "{} is shard {} but {} was cut into {} shards",
                d.display(),
                h.shard,
                dirs[0].display(),
                count.unwrap_or(0)
            )));
        }
        if let Some((other, _)) = shares.insert(shard.index, (d.clone(), finished)) {
            return Err(Error::Merge(format!(
                "shard {} is given twice: {} and {}",
                h.shard,
                other.display(),
                d.display()
            )));
        }
    }
    let n = count.ok_or_else(|| Error::Merge("no directories to merge".into()))?;
    let missing: Vec<String> = (0..n)
        .filter(|k| !shares.contains_key(k))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(Error::Merge(format!(
            "shard{} {} missing: each unit needs the share of every shard",
            if missing.len() == 1 { "" } else { "s" },
            missing.join(", ")
        )));
    }
    // The shares are merged where the shards read the merged units from:
    // their parent directory.
    let canonical = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    for (d, _) in shares.values() {
        let parent = d.parent().map(canonical);
        if parent.as_deref() != Some(canonical(out).as_path()) {
            return Err(Error::Merge(format!(
                "the shares of {} are merged into its parent directory, where its shard reads the merged units from; --out {} is not it",
                d.display(),
                out.display()
            )));
        }
    }
    let _lock = DirLock::acquire(out)?;
    let header = JournalHeader {
        study_sha256: sha,
        kind: kind.into(),
        shard: Shard::label(None),
        units: total,
        inputs_sha256: inputs.unwrap_or_default(),
    };
    let merged_path = out.join(JOURNAL_FILE);
    let merged: Finished<Row> = if merged_path.exists() {
        super::journal::read_journal_of(&merged_path, &header)?
    } else {
        BTreeMap::new()
    };
    let next = merged.len();
    if merged.keys().enumerate().any(|(i, u)| i != *u) {
        return Err(Error::Journal {
            path: out.join(JOURNAL_FILE),
            line: 0,
            reason: "its units are not 0, 1, 2, … in order".into(),
        });
    }
    if next >= total {
        return Err(Error::Merge(format!(
            "all {total} units are already merged into {}; `stewart run` without a shard writes the tables",
            out.display()
        )));
    }
    let mut parts = Vec::with_capacity(n);
    for (k, (d, mut finished)) in shares {
        let rows = finished.remove(&next).ok_or_else(|| {
            Error::Merge(format!(
                "shard {k}/{n} in {} has not evaluated its share of unit {} of {total} (its task failed or has not run); run it again, then merge",
                d.display(),
                next + 1
            ))
        })?;
        parts.push(rows.into_iter());
    }
    // Share K holds rows K, K + N, …: deal them back in order.
    let size: usize = parts.iter().map(|p| p.len()).sum();
    let mut rows = Vec::with_capacity(size);
    for i in 0..size {
        let row = parts[i % n].next().ok_or_else(|| {
            Error::Merge(format!(
                "the shares of unit {} do not add up: shard {}/{n} has too few rows",
                next + 1,
                i % n
            ))
        })?;
        rows.push(row);
    }
    let (mut journal, _): (Journal, Finished<Row>) = Journal::open(out, &header, &|_| true)?;
    journal.append(next, &rows)?;
    Ok(MergeReport {
        dir: out.to_path_buf(),
        kind,
        units: next + 1,
        study_units: total,
        rows: size,
        files: vec![out.join(JOURNAL_FILE)],
        shares: true,
        notes: Vec::new(),
    })
}

/// The shards read for a merge: where each is, by index, and every
/// finished unit.
struct Shards<Row> {
    seen: BTreeMap<usize, PathBuf>,
    all: Finished<Row>,
    count: Option<usize>,
    inputs: Option<String>,
}

/// Reads the journals of `dirs`, checking that they are shards of one
/// study (`total` units) and one shard count, each at most once and —
/// unless `partial` — finished.
fn read_shards<Row: DeserializeOwned>(
    study: &Study,
    total: usize,
    dirs: &[PathBuf],
    partial: bool,
) -> Result<Shards<Row>> {
    let sha = crate::study::run_meta::sha256_hex(&study.source);
    let mut s = Shards {
        seen: BTreeMap::new(),
        all: BTreeMap::new(),
        count: None,
        inputs: None,
    };
    for d in dirs {
        let (h, finished) = read_journal::<Row>(&d.join(JOURNAL_FILE))?;
        let shard = Shard::parse_label(&h.shard)
            .map_err(|r| Error::input(d, r))?
            .ok_or_else(|| Error::Merge(format!("{} holds an unsharded run", d.display())))?;
        if h.study_sha256 != sha || h.units != total {
            let short = |h: &str| format!("{}…", &h[..12.min(h.len())]);
            let name = |dir: &Path| {
                RunMeta::read(dir)
                    .map(|m| format!("study \"{}\", ", m.study_name))
                    .unwrap_or_default()
            };
            return Err(Error::Merge(format!(
                "{} holds a run of a different study file ({}sha256 {}) than {} ({}sha256 {})",
                d.display(),
                name(d),
                short(&h.study_sha256),
                dirs[0].display(),
                name(&dirs[0]),
                short(&sha)
            )));
        }
        if *s.inputs.get_or_insert_with(|| h.inputs_sha256.clone()) != h.inputs_sha256 {
            return Err(Error::Merge(format!(
                "{} ran on other input files (a points or trajectory file) than {}",
                d.display(),
                dirs[0].display()
            )));
        }
        if *s.count.get_or_insert(shard.count) != shard.count {
            return Err(Error::Merge(format!(
                "{} is shard {} but {} was cut into {} shards",
                d.display(),
                h.shard,
                dirs[0].display(),
                s.count.unwrap_or(0)
            )));
        }
        if let Some(other) = s.seen.insert(shard.index, d.clone()) {
            return Err(Error::Merge(format!(
                "shard {} is given twice: {} and {}",
                h.shard,
                other.display(),
                d.display()
            )));
        }
        let expected = (0..total).filter(|&u| shard.contains(u)).count();
        if finished.len() < expected && !partial {
            return Err(Error::Merge(format!(
                "shard {} in {} is unfinished ({} of {} units); run it again to finish it, or merge with --partial",
                h.shard,
                d.display(),
                finished.len(),
                expected
            )));
        }
        s.all.extend(finished);
    }
    Ok(s)
}

/// Merges the shards of a study of `total` units with its kind's report.
fn merge_kind<R: KindReport>(
    report: &R,
    study: &Study,
    total: usize,
    dirs: &[PathBuf],
    out: &Path,
    partial: bool,
) -> Result<MergeReport> {
    let kind = study.file.kind().name();
    let Shards {
        seen,
        all,
        count,
        inputs,
    } = read_shards::<R::Row>(study, total, dirs, partial)?;
    let n = count.unwrap_or(1);
    let missing: Vec<String> = (0..n)
        .filter(|k| !seen.contains_key(k))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() && !partial {
        return Err(Error::Merge(format!(
            "{} {} {} missing; merge every shard, or pass --partial",
            if missing.len() == 1 {
                "shard"
            } else {
                "shards"
            },
            missing.join(", "),
            if missing.len() == 1 { "is" } else { "are" }
        )));
    }
    crate::output::check_output_dir(out)
        .map_err(|e| Error::input(out, format!("the output directory {e}")))?;
    std::fs::create_dir_all(out).map_err(|e| Error::io("create", out, e))?;
    let _lock = DirLock::acquire(out)?;
    for d in seen.values() {
        copy_pictures(d, out)?;
    }
    let complete = all.len() == total;
    if complete {
        let header = JournalHeader {
            study_sha256: crate::study::run_meta::sha256_hex(&study.source),
            kind: kind.into(),
            shard: Shard::label(None),
            units: total,
            inputs_sha256: inputs.unwrap_or_default(),
        };
        write_merged_journal(out, &header, &all)?;
    }
    let units = all.len();
    let rows: Vec<R::Row> = all.into_values().flatten().collect();
    let mut meta = RunMeta::new(study, kind, None, units);
    meta.shard = if complete { "merged" } else { "partial" }.into();
    meta.notes = report.closing_notes(&rows);
    let noted = meta.notes.len();
    let files = write_outputs(report, study, &rows, out, &mut meta, !complete, || {
        Ok((Vec::new(), Vec::new()))
    })?;
    Ok(MergeReport {
        dir: out.to_path_buf(),
        kind,
        units,
        study_units: total,
        rows: rows.len(),
        files,
        shares: false,
        notes: meta.notes[noted..].to_vec(),
    })
}

/// The journal of a complete merge, as the unsharded run would leave it (a
/// later `stewart run --out` on the merged directory finds everything done).
fn write_merged_journal<Row: Serialize + DeserializeOwned>(
    out: &Path,
    header: &JournalHeader,
    all: &Finished<Row>,
) -> Result<()> {
    let path = out.join(JOURNAL_FILE);
    if path.exists() {
        std::fs::remove_file(&path).map_err(|e| Error::io("replace", &path, e))?;
    }
    let (mut journal, _) = Journal::open::<Row>(out, header, &|_| true)?;
    for (u, rows) in all {
        journal.append(*u, rows)?;
    }
    Ok(())
}

/// Redraws every picture of the results directory `dir` that its saved
/// tables allow (`stewart plot`), with the report of the kind recorded in
/// its `run.json`: the same code that drew them in the run. Returns how
/// many files were written (0 without a `run.json`).
pub fn redraw(dir: &Path) -> Result<usize> {
    struct Redraw<'a>(&'a Path);
    impl KindVisitor for Redraw<'_> {
        type Output = Result<usize>;
        fn visit<K: StudyKindDef>(self, study: &Study, settings: &K::Settings) -> Self::Output {
            redraw_kind(&K::report(study, settings), self.0)
        }
    }
    if !dir.is_dir() {
        return Err(Error::input(dir, "not a results directory"));
    }
    let run_file = dir.join(RUN_FILE);
    if !run_file.exists() {
        return Ok(0);
    }
    let meta = RunMeta::read(dir)?;
    let study = Study::from_yaml(&meta.study_yaml)
        .map_err(|e| Error::input(&run_file, format!("its study: {e}")))?;
    // The kind recorded in run.json (its study's, for a run.json without one).
    if !meta.kind.is_empty() && meta.kind != study.file.kind().name() {
        return Err(Error::input(
            &run_file,
            format!(
                "it records kind {:?} but its study is kind: {}",
                meta.kind,
                study.file.kind().name()
            ),
        ));
    }
    kinds::dispatch(&study, Redraw(dir))
}

/// Redraws a results directory with a kind's report: its per-unit
/// pictures, then its pictures from the tables it reads, read back from
/// their Parquet files (a table that is not there draws nothing).
fn redraw_kind<R: KindReport>(report: &R, dir: &Path) -> Result<usize> {
    let mut n = report.redraw_unit_pictures(dir)?;
    let mut tables = Vec::new();
    for name in report.picture_tables() {
        let path = dir.join(format!("{name}.parquet"));
        if path.exists() {
            tables.push(crate::output::tables::read_table(&path)?);
        }
    }
    n += report.pictures(&tables, dir, false)?.len();
    Ok(n)
}

/// Copies a shard's per-unit pictures (`pictures/…`) into the merge.
fn copy_pictures(shard_dir: &Path, out: &Path) -> Result<()> {
    fn copy_tree(from: &Path, to: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(to)?;
        for e in std::fs::read_dir(from)? {
            let e = e?;
            let target = to.join(e.file_name());
            if e.file_type()?.is_dir() {
                copy_tree(&e.path(), &target)?;
            } else {
                std::fs::copy(e.path(), target)?;
            }
        }
        Ok(())
    }
    let from = shard_dir.join("pictures");
    if from.is_dir() {
        copy_tree(&from, &out.join("pictures")).map_err(|e| Error::io("copy", &from, e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_partition() {
        let s = Shard::parse("1/3", "--shard").unwrap();
        assert_eq!((s.index, s.count), (1, 3));
        assert!(s.contains(4) && !s.contains(3));
        assert_eq!(s.dir_name(), "shard-1-of-3");
        assert_eq!(Shard::label(Some(s)), "1/3");
        assert_eq!(Shard::parse_label("all"), Ok(None));
        assert_eq!(Shard::parse_label("1/3"), Ok(Some(s)));
        for bad in ["3/3", "1", "a/b", "0/0"] {
            let e = Shard::parse(bad, "--shard").unwrap_err();
            assert_eq!(e.exit_code(), 2);
            assert!(e.to_string().contains("--shard"), "{e}");
        }
    }

    #[test]
    fn a_held_directory_is_refused_naming_its_holder() {
        let dir = std::env::temp_dir().join(format!("stewart-lock-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let held = DirLock::acquire(&dir).unwrap();
        let e = DirLock::acquire(&dir).err().unwrap();
        assert_eq!(e.exit_code(), 2);
        assert!(
            e.to_string()
                .contains(&format!("process {}", std::process::id())),
            "{e}"
        );
        drop(held);
        DirLock::acquire(&dir).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
    }
}
