//! Command-line interface (clap derive).
//!
//! Exit status: 0 success (also for an unreachable pose or a non-converged
//! solve, which are results, not errors); 1 an internal failure (e.g. a file
//! could not be written); 2 bad input (usage, unreadable or invalid design or
//! study file, malformed values), with the message on stderr.

/// `println!` to standard output through [`write_out`]: a closed pipe
/// ends the program quietly.
macro_rules! outln {
    () => { $crate::cli::write_out(format_args!("\n")) };
    ($($t:tt)*) => { $crate::cli::write_out(format_args!("{}\n", format_args!($($t)*))) };
}

/// `print!` through [`write_out`].
macro_rules! out {
    ($($t:tt)*) => { $crate::cli::write_out(format_args!($($t)*)) };
}

mod data_files;
mod kinematics;
mod progress;
mod statics;
mod studies;
mod workspace;

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use stewart::geometry::Design;
use stewart::study::{DesignFile, DesignSpec};
use stewart::{Error, Result};

/// Runs a parsed command line.
pub fn dispatch(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Ik(a) => kinematics::ik(&a),
        Command::Show(a) => kinematics::show(&a.source, a.json),
        Command::Statics(a) => statics::statics(&a),
        Command::Fk(a) => kinematics::fk(&a),
        Command::Workspace(a) => workspace::workspace(&a),
        Command::Validate(a) => studies::validate(&a),
        Command::Expand(a) => studies::expand(&a),
        Command::Run(a) => studies::run(&a),
        Command::Merge(a) => studies::merge(&a),
        Command::Plot(a) => studies::plot(&a),
        Command::Reproduce(a) => studies::reproduce(&a),
        Command::Report(a) => studies::report(&a),
    }
}

/// Writes to standard output. When the reader has gone (`stewart expand
/// study.yaml | head -1`) the program ends quietly with status 0, as Unix
/// tools do; any other write error ends it with status 1.
pub fn write_out(args: std::fmt::Arguments) {
    use std::io::Write;
    if let Err(e) = std::io::stdout().lock().write_fmt(args) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: cannot write to standard output: {e}");
        std::process::exit(1);
    }
}

/// A progress bar of `unit`s (`points`, `rows`) on stderr when it is a
/// terminal, else `None`; [`TermBar::update`] sets its length and position.
pub struct TermBar(Option<indicatif::ProgressBar>);

impl TermBar {
    /// A spinner with a message ([`TermBar::note`]), shown only on a terminal.
    pub fn spinner() -> Self {
        use std::io::IsTerminal;
        if !std::io::stderr().is_terminal() {
            return Self(None);
        }
        let b = indicatif::ProgressBar::new_spinner();
        if let Ok(style) = indicatif::ProgressStyle::with_template("{spinner} {msg}") {
            b.set_style(style);
        }
        b.enable_steady_tick(std::time::Duration::from_millis(120));
        Self(Some(b))
    }

    /// Shows a message.
    pub fn note(&self, msg: String) {
        if let Some(b) = &self.0 {
            b.set_message(msg);
        }
    }

    /// The bar, shown only on a terminal.
    pub fn new(unit: &str) -> Self {
        use std::io::IsTerminal;
        if !std::io::stderr().is_terminal() {
            return Self(None);
        }
        let b = indicatif::ProgressBar::new(0);
        if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
            "{{bar:40}} {{pos}}/{{len}} {unit} {{per_sec}} ETA {{eta}}"
        )) {
            b.set_style(style);
        }
        Self(Some(b))
    }

    /// Shows `done` of `total`.
    pub fn update(&self, done: u64, total: u64) {
        if let Some(b) = &self.0 {
            b.set_length(total);
            b.set_position(done);
        }
    }

    /// Removes the bar.
    pub fn finish(self) {
        if let Some(b) = self.0 {
            b.finish_and_clear();
        }
    }
}

/// An input error with a ready message (exit status 2).
pub fn bad(message: impl Into<String>) -> Error {
    Error::Parse {
        message: message.into(),
        line: None,
    }
}

/// A number as JSON: infinities as the strings `inf`, `-inf` (JSON has no
/// infinity), NaN as null.
pub fn json_number(v: f64) -> serde_json::Value {
    if v.is_finite() {
        serde_json::json!(v)
    } else if v.is_nan() {
        serde_json::Value::Null
    } else if v > 0.0 {
        serde_json::json!("inf")
    } else {
        serde_json::json!("-inf")
    }
}

/// Prints a JSON value, pretty.
pub fn print_json(v: &serde_json::Value) -> Result<()> {
    let text = serde_json::to_string_pretty(v).map_err(|e| Error::Internal(e.to_string()))?;
    outln!("{text}");
    Ok(())
}

/// Loads the design named on the command line: its name and the design.
pub fn load_design(src: &DesignSource) -> Result<(String, Design)> {
    let f = load_design_file(src)?;
    Ok((f.name, f.design))
}

/// Loads the design named on the command line with its datasheet inputs
/// (a preset has the defaults).
pub fn load_design_file(src: &DesignSource) -> Result<DesignFile> {
    if let Some(p) = &src.preset {
        let spec = DesignSpec::preset(p).map_err(|e| bad(format!("--preset: {e}")))?;
        let (design, inputs) = spec.build_with_inputs(None)?;
        return Ok(DesignFile {
            name: spec.display_name(),
            design,
            inputs,
        });
    }
    let path = src
        .design
        .as_ref()
        .ok_or_else(|| bad("give --design FILE or --preset NAME"))?;
    DesignSpec::load_file_with_inputs(path)
}

/// The allowed range of each whole-number flag checked in the CLI or in
/// the request it feeds, by flag: `whole_flag` checks the first three, the FK
/// request checks `max_iter` and `modes_every` (the same numbers).
const WHOLE_FLAGS: [(&str, i64, i64); 6] = [
    ("azimuths", 1, 3600),
    (
        "certify-max-boxes",
        1,
        stewart::workspace::certify::MAX_BOXES_MAX as i64,
    ),
    ("max-points", 1, i64::MAX),
    ("threads", 1, 4096),
    ("max-iter", 1, stewart::tasks::fk::MAX_ITER_MAX),
    ("modes-every", 1, stewart::tasks::fk::MODES_EVERY_MAX),
];

/// The range of a whole-number flag of [`WHOLE_FLAGS`] (`azimuths`).
pub fn whole_range(flag: &str) -> (i64, i64) {
    WHOLE_FLAGS
        .iter()
        .find(|f| f.0 == flag)
        .map_or((i64::MIN, i64::MAX), |f| (f.1, f.2))
}

/// A whole-number flag of [`WHOLE_FLAGS`], checked against its range.
pub fn whole_flag(flag: &str, v: i64) -> Result<usize> {
    let (lo, hi) = whole_range(flag);
    whole(flag, v, lo, hi)
}

/// The message of a command line that clap refuses because a whole number
/// does not fit in 64 bits (`--max-iter 1180591620717411303424`), in the
/// words of every other bad value: the flag, the value and its range.
/// `None` for any other refusal (clap's own message stays).
pub fn whole_too_large(e: &clap::Error) -> Option<Error> {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    use std::num::IntErrorKind;
    if e.kind() != ErrorKind::ValueValidation {
        return None;
    }
    let parse = std::error::Error::source(e)?.downcast_ref::<std::num::ParseIntError>()?;
    if !matches!(
        parse.kind(),
        IntErrorKind::PosOverflow | IntErrorKind::NegOverflow
    ) {
        return None;
    }
    let text = |k| match e.get(k) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        _ => None,
    };
    let arg = text(ContextKind::InvalidArg)?;
    let value = text(ContextKind::InvalidValue)?;
    let flag = arg
        .split([' ', '='])
        .next()?
        .trim_start_matches('-')
        .to_string();
    let (lo, hi) = whole_range(&flag);
    Some(Error::invalid(
        format!("--{flag}"),
        value,
        format!("a whole number from {lo} to {hi}"),
    ))
}

/// A whole-number flag in `lo..=hi`, or an error naming it, its value and the range.
pub fn whole(flag: &str, v: i64, lo: i64, hi: i64) -> Result<usize> {
    if (lo..=hi).contains(&v) {
        return Ok(v as usize);
    }
    Err(Error::invalid(
        format!("--{flag}"),
        v,
        format!("{lo} to {hi}"),
    ))
}

/// Parses exactly `N` comma-separated finite numbers for `--what`.
pub fn parse_array<const N: usize>(what: &str, s: &str) -> Result<[f64; N]> {
    let v = parse_list(what, s, N).map_err(bad)?;
    let mut out = [0.0; N];
    out.copy_from_slice(&v);
    Ok(out)
}

/// Batch design exploration for Stewart–Gough hexapods.
#[derive(Debug, Parser)]
#[command(name = "stewart", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Inverse kinematics of one pose: strut lengths (or guideway parameters),
    /// directions and joint positions.
    Ik(IkArgs),
    /// Print a design's joint coordinates, home pose and joint axes.
    Show(DesignArgs),
    /// The datasheet figures of a design at one pose: actuator forces under
    /// its load and their worst case, stiffness, deflections, pose error,
    /// speeds (from the design file's units, load and actuators).
    Statics(StaticsArgs),
    /// Forward kinematics: the pose from the strut lengths (or slider positions).
    Fk(FkArgs),
    /// Evaluate the workspace: volume for every ϑ level.
    Workspace(WorkspaceArgs),
    /// Check a study file without running it.
    Validate(StudyArgs),
    /// List the designs a study expands to, without running them.
    Expand(StudyArgs),
    /// Run a study: evaluate its designs in parallel and write the tables.
    Run(RunArgs),
    /// Merge the outputs of shards into one table.
    Merge(MergeArgs),
    /// Redraw a results directory's pictures from its saved tables.
    Plot(PlotArgs),
    /// Run the embedded paper studies and compare with the paper.
    Reproduce(ReproduceArgs),
    /// Write a results directory's report: one self-contained HTML page
    /// (answer, tables, plots, 3-D view) that opens from disk with no network.
    Report(ReportArgs),
}

/// `stewart workspace`.
#[derive(Debug, Args)]
pub struct WorkspaceArgs {
    /// The design.
    #[command(flatten)]
    pub source: DesignSource,
    /// Grid spacing (design length unit).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub grid_step: f64,
    /// ϑmax, degrees.
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    pub theta_max: f64,
    /// Ring spacing, degrees.
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
    pub theta_step: f64,
    /// Directions per ring.
    #[arg(long, default_value_t = 12, allow_negative_numbers = true)]
    pub azimuths: i64,
    /// Strut diameter (0: no strut collision check).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub strut_diameter: f64,
    /// Distance solver for strut collisions.
    #[arg(long, value_enum, default_value_t = DistanceSolverArg::ClosedForm)]
    pub distance_solver: DistanceSolverArg,
    /// How a tool direction becomes a rotation.
    #[arg(long, value_enum, default_value_t = TiltArg::Rpy)]
    pub tilt: TiltArg,
    /// Spins about the tool axis to try when spin 0 fails, "a,b,..." degrees.
    #[arg(long, allow_hyphen_values = true, value_name = "DEG,...")]
    pub spin_search: Option<String>,
    /// Write one row per grid point (x, y, z, max_theta_deg, first_failure) to this Parquet file.
    #[arg(long, value_name = "FILE.parquet")]
    pub points: Option<PathBuf>,
    /// Draw the section, failure view, VTK/PLY solids and the hexapod into this directory.
    #[arg(long, value_name = "DIR")]
    pub pictures: Option<PathBuf>,
    /// Report the Jacobian condition number over the workspace (min, median, max).
    #[arg(long)]
    pub condition: bool,
    /// Reject points whose condition number at the vertical direction exceeds this.
    #[arg(long, allow_negative_numbers = true)]
    pub max_condition: Option<f64>,
    /// The most grid nodes the evaluation may have; a finer grid is refused
    /// before any work (raise it to allow more).
    #[arg(long, default_value_t = stewart::workspace::DEFAULT_MAX_POINTS as i64, allow_negative_numbers = true)]
    pub max_points: i64,
    /// Section plane for --pictures, e.g. "x=0" (default), "y=10", "z=60".
    #[arg(long, default_value = "x=0")]
    pub section: String,
    /// Also prove inner and outer bounds of every level's volume (boxes of
    /// tool positions proven inside or outside for the same directions).
    #[arg(long)]
    pub certify: bool,
    /// With --certify: the undecided volume allowed per level, as a
    /// fraction of the inner volume [default: 0.01].
    #[arg(long, allow_negative_numbers = true)]
    pub gap: Option<f64>,
    /// With --certify: the most boxes the certification may classify; it
    /// stops there with the bounds proven so far and exit status 2 (raise
    /// it to allow more).
    #[arg(long, default_value_t = stewart::workspace::certify::DEFAULT_MAX_BOXES as i64, allow_negative_numbers = true)]
    pub certify_max_boxes: i64,
    /// Write every classified box, one row per box and level (xmin … zmax,
    /// theta_deg, class), to this Parquet (or .csv) file; implies --certify.
    #[arg(long, value_name = "FILE.parquet")]
    pub boxes: Option<PathBuf>,
    /// Also compute the statics figures from the design file's load and
    /// actuators: per ϑ level the worst over the reachable points and
    /// orientations; per point in --points.
    #[arg(long)]
    pub statics: bool,
    /// The tool twist for the actuator-speed figure (strut_speed_max), mm/s
    /// and deg/s; with --statics.
    #[arg(long, allow_hyphen_values = true, value_name = "SPEED_MM_S,RATE_DEG_S")]
    pub twist: Option<String>,
    /// Colour the section plane by a figure (e.g. force_worst_max_n), beside
    /// the sections of --pictures; implies --statics.
    #[arg(long, value_name = "FIGURE")]
    pub color_by: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long, allow_negative_numbers = true)]
    pub threads: Option<i64>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Distance solver choice.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum DistanceSolverArg {
    /// Closed form (fast).
    ClosedForm,
    /// Clarabel QP (reference).
    Clarabel,
}

/// Tilt convention choice.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum TiltArg {
    /// Roll and pitch, yaw 0 (the paper's reading).
    Rpy,
    /// Smallest rotation about a horizontal axis.
    AxisAngle,
}

/// Where the design comes from.
#[derive(Debug, Args, Clone)]
#[group(required = true, multiple = false)]
pub struct DesignSource {
    /// A design file (YAML).
    #[arg(long, value_name = "FILE")]
    pub design: Option<PathBuf>,
    /// A built-in design: table1 (paper Table 1), table2 (paper Table 2) or
    /// track (the tracking design of the movement-A/B studies).
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
}

/// A design, and nothing else.
#[derive(Debug, Args)]
pub struct DesignArgs {
    /// The design.
    #[command(flatten)]
    pub source: DesignSource,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `stewart ik`.
#[derive(Debug, Args)]
pub struct IkArgs {
    /// The design.
    #[command(flatten)]
    pub source: DesignSource,
    /// The pose "x,y,z,roll,pitch,yaw" (angles in degrees; roll, pitch, yaw
    /// about the fixed x, y, z axes).
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "X,Y,Z,ROLL,PITCH,YAW",
        required_unless_present = "poses",
        conflicts_with = "poses"
    )]
    pub pose: Option<String>,
    /// A file of poses (CSV or Parquet, by extension): columns x, y, z,
    /// roll, pitch, yaw (degrees); other columns are copied through.
    #[arg(long, value_name = "FILE", requires = "out")]
    pub poses: Option<PathBuf>,
    /// With --poses: the output file (CSV or Parquet, by extension).
    #[arg(long, value_name = "FILE", requires = "poses")]
    pub out: Option<PathBuf>,
    /// With --poses: the Jacobian condition number of each pose.
    #[arg(long, requires = "poses")]
    pub condition: bool,
    /// With --poses: strut diameter for the strut–strut distance check (0: none).
    #[arg(long, allow_negative_numbers = true, requires = "poses")]
    pub strut_diameter: Option<f64>,
    /// With --poses: keep a bad row as `status: error` instead of stopping.
    #[arg(long, requires = "poses")]
    pub skip_bad: bool,
    /// With --poses: the datasheet figures of each pose (forces, stiffness,
    /// deflections, pose error, speeds; see `stewart statics`).
    #[arg(long, requires = "poses")]
    pub statics: bool,
    /// With --statics: the tool speed, mm/s, for the actuator speeds it needs.
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "MM_S",
        requires = "statics"
    )]
    pub speed_mm_s: Option<f64>,
    /// With --statics: the angular rate, deg/s, for the actuator speeds it needs.
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "DEG_S",
        requires = "statics"
    )]
    pub rate_deg_s: Option<f64>,
    /// Print JSON instead of a table (with --poses: the summary).
    #[arg(long)]
    pub json: bool,
}

/// `stewart statics`.
#[derive(Debug, Args)]
pub struct StaticsArgs {
    /// The design (its file's `units`, `load` and `actuators` sections).
    #[command(flatten)]
    pub source: DesignSource,
    /// The pose "x,y,z,roll,pitch,yaw" (angles in degrees; roll, pitch, yaw
    /// about the fixed x, y, z axes).
    #[arg(long, allow_hyphen_values = true, value_name = "X,Y,Z,ROLL,PITCH,YAW")]
    pub pose: String,
    /// The tool speed, mm/s in any direction, for the actuator speeds it needs.
    #[arg(long, allow_negative_numbers = true, value_name = "MM_S")]
    pub speed_mm_s: Option<f64>,
    /// The angular rate, deg/s about any axis, for the actuator speeds it needs.
    #[arg(long, allow_negative_numbers = true, value_name = "DEG_S")]
    pub rate_deg_s: Option<f64>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `stewart fk`.
#[derive(Debug, Args)]
pub struct FkArgs {
    /// The design.
    #[command(flatten)]
    pub source: DesignSource,
    /// Model 1: the six strut lengths "l1,...,l6".
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "L1,...,L6",
        conflicts_with = "lengths_file"
    )]
    pub lengths: Option<String>,
    /// A log of strut lengths to replay (CSV or Parquet): columns l1..l6
    /// (model 2: s1..s6), optional t; other columns are copied through.
    #[arg(long, value_name = "FILE", requires = "out", conflicts_with_all = ["sliders", "all"])]
    pub lengths_file: Option<PathBuf>,
    /// With --lengths-file: the output file (CSV or Parquet, by extension).
    #[arg(long, value_name = "FILE", requires = "lengths_file")]
    pub out: Option<PathBuf>,
    /// With --lengths-file: the initial guess of each row after the first
    /// (paper eq. 15): none (the previous solution), linear, damped, midpoint.
    #[arg(long, requires = "lengths_file")]
    pub predictor: Option<String>,
    /// With --lengths-file: every real assembly mode at every N-th row, and
    /// the margin to the nearest other one.
    #[arg(
        long,
        value_name = "N",
        allow_negative_numbers = true,
        requires = "lengths_file"
    )]
    pub modes_every: Option<i64>,
    /// With --modes-every: flag rows whose margin is below this (default 1 %
    /// of the platform radius).
    #[arg(long, allow_negative_numbers = true, requires = "modes_every")]
    pub margin_threshold: Option<f64>,
    /// With --lengths-file: keep a bad row as `status: error` instead of stopping.
    #[arg(long, requires = "lengths_file")]
    pub skip_bad: bool,
    /// Model 2: the six guideway parameters "s1,...,s6".
    #[arg(long, allow_hyphen_values = true, value_name = "S1,...,S6")]
    pub sliders: Option<String>,
    /// Initial guess "x,y,z,roll,pitch,yaw" (default: the home pose).
    #[arg(long, allow_hyphen_values = true, value_name = "X,Y,Z,ROLL,PITCH,YAW")]
    pub guess: Option<String>,
    /// Formulation: f1, f2, f3, f5 (default: f3 for a planar platform, else f1).
    #[arg(long)]
    pub formulation: Option<String>,
    /// Method: nr, nr-const, powell, hooke-jeeves, steepest, dfp.
    #[arg(long, default_value = "nr")]
    pub method: String,
    /// Every real assembly mode (polynomial homotopy) instead of one local solve.
    #[arg(long)]
    pub all: bool,
    /// Objective tolerance (default: the method's).
    #[arg(long, allow_negative_numbers = true)]
    pub tol: Option<f64>,
    /// Iteration limit (default: the method's).
    #[arg(long, allow_negative_numbers = true)]
    pub max_iter: Option<i64>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// A study file.
#[derive(Debug, Args)]
pub struct StudyArgs {
    /// The study file (YAML).
    pub study: PathBuf,
}

/// `stewart run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The study file (YAML).
    pub study: PathBuf,
    /// Output directory (default: the study's output.dir, else results/<name>;
    /// with a shard, a shard-K-of-N folder inside it).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long, allow_negative_numbers = true)]
    pub threads: Option<i64>,
    /// Run only shard K of N ("K/N", 0 ≤ K < N); for an optimisation, its
    /// share of the next generation. Defaults from
    /// SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT, or from
    /// JOB_COMPLETION_INDEX with STEWART_SHARD_COUNT (Kubernetes Indexed Jobs).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Progress display: auto (a bar on a terminal, else a line every 30 s), bar, plain, none.
    #[arg(long, value_enum, default_value_t = ProgressArg::Auto)]
    pub progress: ProgressArg,
}

/// Progress display.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ProgressArg {
    /// A bar on a terminal, plain lines otherwise.
    Auto,
    /// Always a bar.
    Bar,
    /// A line every 30 s.
    Plain,
    /// Nothing.
    None,
}

/// `stewart plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A results directory written by `stewart run` (or `reproduce`).
    pub dir: PathBuf,
}

/// `stewart report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// A results directory written by `stewart run`, `merge` or `reproduce`.
    pub dir: PathBuf,
    /// The page to write (default DIR/report.html).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `stewart merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Shard output directories.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Merge what is there even if shards are missing or unfinished.
    #[arg(long)]
    pub partial: bool,
}

/// `stewart reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Output directory.
    #[arg(long, default_value = "results/reproduce")]
    pub out: PathBuf,
}

/// Parses a comma-separated list of exactly `n` finite numbers.
pub fn parse_list(what: &str, s: &str, n: usize) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != n {
        return Err(format!(
            "invalid value for `--{what}`: \"{s}\" has {} values (allowed: exactly {n} comma-separated numbers)",
            parts.len()
        ));
    }
    parts
        .iter()
        .enumerate()
        .map(|(i, p)| match p.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!(
                "invalid value for `--{what}`: value {} is \"{p}\" (allowed: a finite number)",
                i + 1
            )),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Words a command line may hold: every subcommand and flag, values
    /// good and bad, and junk.
    const WORDS: &[&str] = &[
        "ik",
        "fk",
        "show",
        "workspace",
        "validate",
        "expand",
        "run",
        "merge",
        "plot",
        "reproduce",
        "--preset",
        "--design",
        "--pose",
        "--lengths",
        "--sliders",
        "--guess",
        "--formulation",
        "--method",
        "--all",
        "--tol",
        "--max-iter",
        "--json",
        "--grid-step",
        "--theta-max",
        "--theta-step",
        "--azimuths",
        "--strut-diameter",
        "--distance-solver",
        "--tilt",
        "--spin-search",
        "--points",
        "--pictures",
        "--condition",
        "--max-condition",
        "--max-points",
        "--section",
        "--threads",
        "--out",
        "--shard",
        "--progress",
        "--partial",
        "--help",
        "-h",
        "--version",
        "table1",
        "table2",
        "track",
        "0",
        "-1",
        "1e300",
        "NaN",
        "inf",
        "-inf",
        "0,0,70,0,0,0",
        "70,70,70,70,70,70",
        "1/2",
        "x=0",
        "bar",
        "none",
        "f3",
        "nr",
        "",
        "-",
        "--",
        "=",
        "--tol=-1",
        "--grid-step=0",
        "é",
        "\u{0}",
        "a b",
        "18446744073709551616",
    ];

    proptest! {
        #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

        /// Any argument list parses or gives clap's error; never a panic.
        #[test]
        fn arbitrary_command_lines_never_panic(
            words in prop::collection::vec(prop::sample::select(WORDS.to_vec()), 0..8),
            junk in ".{0,12}",
        ) {
            let mut args = vec!["stewart".to_string()];
            args.extend(words.iter().map(|w| w.to_string()));
            args.push(junk);
            let _ = Cli::try_parse_from(args);
        }
    }

    #[test]
    fn the_command_line_definition_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
