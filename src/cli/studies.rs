//! `stewart validate`, `expand`, `run`, `merge`, `plot`, `reproduce` and `report`:
//! each turns its arguments into calls of the study engine and prints the
//! result.

use std::io::IsTerminal;
use std::path::Path;

use stewart::study::progress::{LogProgress, LOG_INTERVAL};
use stewart::study::runner::{self, NoProgress, Progress, RunOptions, Shard};
use stewart::study::Study;
use stewart::{Error, Result};

use super::progress::BarProgress;
use super::{MergeArgs, PlotArgs, ProgressArg, ReportArgs, ReproduceArgs, RunArgs, StudyArgs};

/// The directory a study's relative paths are resolved against.
fn base_dir(study: &Path) -> std::path::PathBuf {
    study.parent().map(Path::to_path_buf).unwrap_or_default()
}

pub fn validate(a: &StudyArgs) -> Result<()> {
    let s = Study::load_file(&a.study)?;
    let units = runner::check(&s, &base_dir(&a.study)).map_err(|e| Error::input(&a.study, e))?;
    outln!("{}: ok ({})", a.study.display(), s.description(units));
    if let Some(invalid) = s.invalid_summary(0..s.designs.len()) {
        outln!("{invalid}");
    }
    Ok(())
}

pub fn expand(a: &StudyArgs) -> Result<()> {
    let s = Study::load_file(&a.study)?;
    out!("{}", s.expansion());
    Ok(())
}

/// The observer for `--progress`.
fn progress(mode: ProgressArg) -> Box<dyn Progress> {
    let terminal = std::io::stderr().is_terminal();
    match mode {
        ProgressArg::Bar if !terminal => Box::new(BarProgress::forced()),
        ProgressArg::Bar => Box::new(BarProgress::new()),
        ProgressArg::Auto if terminal => Box::new(BarProgress::new()),
        ProgressArg::Auto | ProgressArg::Plain => Box::new(LogProgress::new(LOG_INTERVAL)),
        ProgressArg::None => Box::new(NoProgress),
    }
}

pub fn run(a: &RunArgs) -> Result<()> {
    let study = Study::load_file(&a.study)?;
    let shard = match &a.shard {
        Some(s) => Some(Shard::parse(s, "--shard")?),
        None => Shard::from_env()?,
    };
    let threads = a
        .threads
        .map(|t| super::whole_flag("threads", t))
        .transpose()?;
    let opts = RunOptions {
        out: a.out.clone(),
        shard,
        threads,
        base_dir: base_dir(&a.study),
    };
    let report = runner::run_study(&study, &opts, progress(a.progress).as_ref())?;
    if a.progress == ProgressArg::None {
        // The observers show notes as they come; without one, show them now.
        for n in &report.notes {
            eprintln!("note: {n}");
        }
    }
    out!("{}", report.summary);
    if report.share {
        if report.units == 0 {
            return Ok(());
        }
        eprintln!(
            "{} of 1 share evaluated now ({} failed) in {:.2} s; merge the shards next",
            report.evaluated, report.failed, report.elapsed_s
        );
        return Ok(());
    }
    eprintln!(
        "{} {} ({} evaluated now, {} failed) in {:.2} s; tables in {}",
        report.units,
        report.unit_label,
        report.evaluated,
        report.failed,
        report.elapsed_s,
        report.dir.display()
    );
    Ok(())
}

pub fn merge(a: &MergeArgs) -> Result<()> {
    let r = runner::merge(&a.dirs, &a.out, a.partial)?;
    for n in &r.notes {
        eprintln!("note: {n}");
    }
    if r.shares {
        let next = if r.units < r.study_units {
            "run the shards again for the next".to_string()
        } else {
            format!(
                "every unit is in: `stewart run STUDY --out {}` writes the tables",
                r.dir.display()
            )
        };
        outln!(
            "merged unit {} of {} ({} rows, {} study) from {} shards into {}; {next}",
            r.units,
            r.study_units,
            r.rows,
            r.kind,
            a.dirs.len(),
            r.dir.join("journal.jsonl").display()
        );
        return Ok(());
    }
    outln!(
        "merged {} of {} units ({} rows, {} study) from {} directories into {}",
        r.units,
        r.study_units,
        r.rows,
        r.kind,
        a.dirs.len(),
        r.dir.display()
    );
    Ok(())
}

/// Shows the notes of a run and nothing else.
struct NotesOnly;
impl Progress for NotesOnly {
    fn note(&self, message: &str) {
        eprintln!("note: {message}");
    }
}

pub fn plot(a: &PlotArgs) -> Result<()> {
    let n = runner::redraw(&a.dir)?;
    if n == 0 {
        return Err(Error::input(
            &a.dir,
            "nothing to redraw: no saved section tables (pictures/*/section_*.parquet), no designs table of a sweep, no evaluations table of an optimisation and no track_samples table; run the study with output.pictures: true",
        ));
    }
    outln!("redrew {n} picture files in {}", a.dir.display());
    Ok(())
}

pub fn reproduce(a: &ReproduceArgs) -> Result<()> {
    let lines = stewart::study::reproduce::reproduce(&a.out, &NotesOnly)?;
    outln!();
    outln!("{:<42} {:<36} {:<40}", "figure", "paper", "ours");
    for l in &lines {
        outln!(
            "{:<42} {:<36} {:<40} {}",
            l.figure,
            l.paper,
            l.ours,
            l.verdict
        );
    }
    outln!(
        "(Table 2: the text's reading gives 71830; only the β = 105° layout (preset table2-beta105), whose neighbouring struts meet at the home pose, reaches the figure; see docs/workspace.md and results/table2-readings.csv)"
    );
    outln!(
        "outputs, pictures and tables in {}; the report page is {}",
        a.out.display(),
        a.out.join(stewart::report::REPORT_FILE).display()
    );
    Ok(())
}

pub fn report(a: &ReportArgs) -> Result<()> {
    let (path, bytes) = stewart::report::write_report(&a.dir, a.out.as_deref())?;
    outln!(
        "wrote {} ({:.0} kB): open it in a browser, it needs no network",
        path.display(),
        bytes as f64 / 1000.0
    );
    Ok(())
}
