//! The study engine: one loop that runs every study kind.
//!
//! A kind ([`Kind`]) says what its work units are, how to evaluate one into
//! rows, and how rows become tables and pictures. The engine owns the rest,
//! once for every kind: the output directory and its lock, sharding by unit
//! id, the resume journal, parallelism and the thread count, progress,
//! atomic writes of the tables in the study's `output.formats`, the Parquet
//! key–value metadata and `run.json`, and merging shards ([`merge`]).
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
use super::kinds::{
    fk_static::FkStaticKind, optimize::OptimizeKind, track::TrackKind, workspace::WorkspaceKind,
};
use super::run_meta::{RunMeta, RUN_FILE};
use super::{Study, StudyKind};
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
    pub fn parse_label(s: &str) -> std::result::Result<Option<Self>, String> {
        match s {
            "all" => Ok(None),
            s => Self::parse(s, "shard")
                .map(Some)
                .map_err(|_| format!("unknown shard {s:?}")),
        }
    }

    /// `K/N`, or `all` without a shard.
    pub fn label(shard: Option<Self>) -> String {
        shard.map_or_else(|| "all".into(), |s| format!("{}/{}", s.index, s.count))
    }

    /// Whether unit `id` belongs to this shard.
    pub fn contains(&self, id: usize) -> bool {
        id % self.count == self.index
    }

    /// The shard's subdirectory, `shard-K-of-N`.
    pub fn dir_name(&self) -> String {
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
    pub fn work(&self, n: u64) {
        self.progress.work(n);
    }

    /// Shows a short line on the state of the run (not kept in the report).
    pub fn status(&self, message: &str) {
        self.progress.status(message);
    }

    /// Records a note for the report (and shows it).
    pub fn note(&self, message: String) {
        self.progress.note(&message);
        if let Ok(mut n) = self.notes.lock() {
            n.push(message);
        }
    }
}

/// A study kind, as the engine sees it. Implementations live in
/// [`super::kinds`]; a new kind implements this trait and gets sharding,
/// resume, progress, tables, metadata and merging from the engine.
pub trait Kind: Sync {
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
    /// Whether the units may be split into shards (not when each unit
    /// depends on the ones before, as an optimisation's generations do).
    fn shardable(&self) -> bool {
        true
    }
    /// The total work of the run, when progress should count work rather
    /// than units (see [`Progress::work_total`]).
    fn work_total(&self) -> Option<u64> {
        None
    }
    /// The work of one unit (with [`Kind::work_total`]).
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
    /// The tables of the rows of all units (or of one shard's), in unit order.
    fn tables(&self, rows: &[Self::Row]) -> Vec<Table>;
    /// Pictures drawn from all rows and tables into `dir` (not per unit);
    /// `partial` is true for a shard, whose study-wide plots are left to
    /// the merge. Returns the files written.
    fn pictures(
        &self,
        rows: &[Self::Row],
        tables: &[Table],
        dir: &Path,
        partial: bool,
    ) -> Result<Vec<PathBuf>>;
    /// SHA-256 of the input files the study names (empty: none), kept in
    /// the journal header so that a resume refuses a changed input.
    fn inputs_sha256(&self) -> String {
        String::new()
    }
    /// Files other than tables and pictures, written into `dir` after the
    /// tables (e.g. the best design of an optimisation as a design file).
    fn extra_files(&self, _rows: &[Self::Row], _dir: &Path) -> Result<Vec<PathBuf>> {
        Ok(Vec::new())
    }
    /// A short text table of the results, for a terminal.
    fn summary(&self, rows: &[Self::Row]) -> String;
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
}

/// The output directory of a run (see the module documentation).
pub fn output_dir(study: &Study, out: Option<&Path>, shard: Option<Shard>) -> PathBuf {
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
    Ok(match study.file.kind {
        StudyKind::Workspace => {
            let kind = WorkspaceKind::new(study, Some(&opts.base_dir))?;
            run_kind(&kind, study, opts, progress)?.0
        }
        StudyKind::Optimize => {
            let kind = OptimizeKind::new(study, &opts.base_dir)?;
            run_kind(&kind, study, opts, progress)?.0
        }
        StudyKind::FkStatic => run_kind(&FkStaticKind::new(study)?, study, opts, progress)?.0,
        StudyKind::Track => {
            run_kind(
                &TrackKind::new(study, &opts.base_dir)?,
                study,
                opts,
                progress,
            )?
            .0
        }
    })
}

/// Checks a study as a run would before any work: the kind's settings and
/// every input it names (e.g. trajectory files, relative to `base_dir`).
/// Returns the number of work units.
pub fn check(study: &Study, base_dir: &Path) -> Result<usize> {
    Ok(match study.file.kind {
        StudyKind::Workspace => WorkspaceKind::new(study, Some(base_dir))?.unit_count(),
        StudyKind::Optimize => OptimizeKind::new(study, base_dir)?.unit_count(),
        StudyKind::FkStatic => FkStaticKind::new(study)?.unit_count(),
        StudyKind::Track => TrackKind::new(study, base_dir)?.unit_count(),
    })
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

/// Runs (or resumes) a study with a given kind; returns the report and all
/// rows of the run, in unit order.
pub fn run_kind<K: Kind>(
    kind: &K,
    study: &Study,
    opts: &RunOptions,
    progress: &dyn Progress,
) -> Result<(RunReport, Vec<K::Row>)> {
    let t0 = Instant::now();
    if opts.shard.is_some() && !kind.shardable() {
        return Err(Error::Unsupported(format!(
            "a {} study runs as one job: each unit needs the one before, so it cannot be sharded (drop --shard and any scheduler array)",
            kind.name()
        )));
    }
    let dir = output_dir(study, opts.out.as_deref(), opts.shard);
    crate::output::check_output_dir(&dir)
        .map_err(|e| Error::input(&dir, format!("the output directory {e}")))?;
    std::fs::create_dir_all(&dir).map_err(|e| Error::io("create", &dir, e))?;
    let _lock = DirLock::acquire(&dir)?;
    let notes = Mutex::new(Vec::new());
    let pictures_dir = study.file.output.pictures.then(|| dir.join("pictures"));
    let ctx = UnitContext {
        pictures_dir: pictures_dir.as_deref(),
        out_dir: &dir,
        progress,
        notes: &notes,
    };
    let stale = crate::output::remove_stale_temporaries(&dir)
        .map_err(|e| Error::io("clean up", &dir, e))?;
    if stale > 0 {
        ctx.note(format!(
            "removed {stale} temporary files of an interrupted run"
        ));
    }
    let in_shard = |u: usize| opts.shard.is_none_or(|s| s.contains(u));
    let header = JournalHeader {
        study_sha256: crate::study::run_meta::sha256_hex(&study.source),
        kind: kind.name().into(),
        shard: Shard::label(opts.shard),
        units: kind.unit_count(),
        inputs_sha256: kind.inputs_sha256(),
    };
    let (journal, finished): (Journal, Finished<K::Row>) = Journal::open(&dir, &header, &in_shard)?;
    let units: Vec<usize> = (0..kind.unit_count()).filter(|&u| in_shard(u)).collect();
    let todo: Vec<usize> = units
        .iter()
        .copied()
        .filter(|u| !finished.contains_key(u))
        .collect();
    let (unit_label, work_label) = kind.labels();
    if !finished.is_empty() {
        ctx.note(format!(
            "resuming {}: {} of {} {unit_label} already done",
            dir.display(),
            finished.len(),
            units.len()
        ));
    }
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
    let evaluate = |u: &usize| -> Result<(usize, Vec<K::Row>)> {
        if progress.cancelled() {
            return Err(Error::Interrupted(format!(
                "the run was stopped; the {unit_label} finished so far are in {} and a rerun resumes from there",
                dir.join(JOURNAL_FILE).display()
            )));
        }
        let rows = kind.evaluate(*u, &ctx)?;
        journal
            .lock()
            .map_err(|_| Error::Internal("the journal lock is poisoned".into()))?
            .append(*u, &rows)?;
        progress.unit_done();
        Ok((*u, rows))
    };
    let evaluated = with_threads(opts.threads, || -> Result<Vec<(usize, Vec<K::Row>)>> {
        if kind.parallel_units() {
            todo.par_iter().map(evaluate).collect()
        } else {
            todo.iter().map(evaluate).collect()
        }
    });
    progress.finish();
    let evaluated = evaluated??;
    let n_evaluated = evaluated.len();
    let mut all: BTreeMap<usize, Vec<K::Row>> = finished;
    all.extend(evaluated);
    let rows: Vec<K::Row> = all.into_values().flatten().collect();
    let mut meta = RunMeta::new(study, kind.name(), opts.shard, units.len());
    meta.notes = notes.lock().map(|n| n.clone()).unwrap_or_default();
    let files = write_outputs(kind, study, &rows, &dir, &meta, opts.shard.is_some())?;
    let report = RunReport {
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
        summary: kind.summary(&rows),
    };
    Ok((report, rows))
}

/// Writes the tables (in the study's formats), the pictures and `run.json`.
fn write_outputs<K: Kind>(
    kind: &K,
    study: &Study,
    rows: &[K::Row],
    dir: &Path,
    meta: &RunMeta,
    partial: bool,
) -> Result<Vec<PathBuf>> {
    let tables = kind.tables(rows);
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
    files.extend(kind.extra_files(rows, dir)?);
    if study.file.output.pictures {
        files.extend(kind.pictures(rows, &tables, dir, partial)?);
    }
    let run_json = dir.join(RUN_FILE);
    let text = serde_json::to_string_pretty(meta).map_err(|e| Error::Internal(e.to_string()))?;
    crate::output::write_atomic(&run_json, text.as_bytes())
        .map_err(|e| Error::io("write", &run_json, e))?;
    files.push(run_json);
    Ok(files)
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
pub const LOCK_FILE: &str = ".stewart.lock";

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
}

/// Merges shard directories (`stewart run --shard K/N` outputs) of one study
/// into `out`: the same tables, pictures and journal the unsharded run
/// writes. The shards must be of one study and one shard count, each at
/// most once, and — unless `partial` — cover every shard, each finished.
pub fn merge(dirs: &[PathBuf], out: &Path, partial: bool) -> Result<MergeReport> {
    let first = dirs
        .first()
        .ok_or_else(|| Error::Merge("no directories to merge".into()))?;
    let meta = RunMeta::read(first)?;
    let study = Study::from_yaml(&meta.study_yaml)
        .map_err(|e| Error::input(&first.join(RUN_FILE), format!("its study: {e}")))?;
    match study.file.kind {
        StudyKind::Workspace => {
            merge_kind(&WorkspaceKind::new(&study, None)?, &study, dirs, out, partial)
        }
        StudyKind::FkStatic => merge_kind(&FkStaticKind::new(&study)?, &study, dirs, out, partial),
        StudyKind::Track => merge_kind(&TrackKind::plan(&study)?, &study, dirs, out, partial),
        StudyKind::Optimize => Err(Error::Merge(
            "an optimisation study runs as one job (each generation needs the one before), so it has no shards to merge".into(),
        )),
    }
}

fn merge_kind<K: Kind>(
    kind: &K,
    study: &Study,
    dirs: &[PathBuf],
    out: &Path,
    partial: bool,
) -> Result<MergeReport> {
    let sha = crate::study::run_meta::sha256_hex(&study.source);
    let total = kind.unit_count();
    let mut count = None;
    let mut seen: BTreeMap<usize, PathBuf> = BTreeMap::new();
    let mut all: Finished<K::Row> = BTreeMap::new();
    let mut inputs: Option<String> = None;
    for d in dirs {
        let (h, finished) = read_journal::<K::Row>(&d.join(JOURNAL_FILE))?;
        let shard = Shard::parse_label(&h.shard)
            .map_err(|r| Error::input(d, r))?
            .ok_or_else(|| Error::Merge(format!("{} holds an unsharded run", d.display())))?;
        if h.study_sha256 != sha || h.units != total {
            return Err(Error::Merge(format!(
                "{} holds another study (sha256 {}…) than {}",
                d.display(),
                &h.study_sha256[..12.min(h.study_sha256.len())],
                dirs[0].display()
            )));
        }
        if *inputs.get_or_insert_with(|| h.inputs_sha256.clone()) != h.inputs_sha256 {
            return Err(Error::Merge(format!(
                "{} ran on other input files (a points or trajectory file) than {}",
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
        if let Some(other) = seen.insert(shard.index, d.clone()) {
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
        all.extend(finished);
    }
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
        write_merged_journal(kind, study, out, &all, inputs.as_deref().unwrap_or(""))?;
    }
    let units = all.len();
    let rows: Vec<K::Row> = all.into_values().flatten().collect();
    let mut meta = RunMeta::new(study, kind.name(), None, units);
    meta.shard = if complete { "merged" } else { "partial" }.into();
    let files = write_outputs(kind, study, &rows, out, &meta, !complete)?;
    Ok(MergeReport {
        dir: out.to_path_buf(),
        kind: kind.name(),
        units,
        study_units: total,
        rows: rows.len(),
        files,
    })
}

/// The journal of a complete merge, as the unsharded run would leave it (a
/// later `stewart run --out` on the merged directory finds everything done).
fn write_merged_journal<K: Kind>(
    kind: &K,
    study: &Study,
    out: &Path,
    all: &Finished<K::Row>,
    inputs: &str,
) -> Result<()> {
    let path = out.join(JOURNAL_FILE);
    if path.exists() {
        std::fs::remove_file(&path).map_err(|e| Error::io("replace", &path, e))?;
    }
    let header = JournalHeader {
        study_sha256: crate::study::run_meta::sha256_hex(&study.source),
        kind: kind.name().into(),
        shard: Shard::label(None),
        units: kind.unit_count(),
        inputs_sha256: inputs.to_string(),
    };
    let (mut journal, _) = Journal::open::<K::Row>(out, &header, &|_| true)?;
    for (u, rows) in all {
        journal.append(*u, rows)?;
    }
    Ok(())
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
