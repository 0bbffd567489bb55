//! Limits on long or large work: the certification's box budget, minimum
//! gap, progress and stopping; data files too large to read whole; input
//! columns a CSV output cannot hold.

use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

use crate::common::{self, stewart, succeeds, tmpdir};
use polars::prelude::*;
use stewart::workspace::certify::{certify, CertifyProgress, CertifyWatch, KeepBoxes, Unwatched};
use stewart::workspace::{Grid, WorkspaceSettings};

/// Step 2, rings to 5°, the gap and budget given.
fn settings(gap: f64, max_boxes: u64) -> WorkspaceSettings {
    WorkspaceSettings {
        grid_step: 2.0,
        theta_max_deg: 5.0,
        certify_gap: gap,
        certify_max_boxes: max_boxes,
        ..Default::default()
    }
}

/// The number of starting boxes, counted from the grid as the docs state
/// it: cubes of about 8 grid steps, at most 64 per axis.
fn start_boxes(grid: &Grid) -> u64 {
    [grid.ix, grid.iy, grid.iz]
        .iter()
        .map(|r| (((r.1 - r.0) as f64 / 8.0).ceil() as u64).clamp(1, 64))
        .product()
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_gap_below_the_floor_is_refused_before_any_work() {
    let t0 = std::time::Instant::now();
    let o = stewart()
        .args([
            "workspace",
            "--preset",
            "table1",
            "--certify",
            "--gap",
            "1e-9",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("--gap") && e.contains("1e-9"), "{e}");
    assert!(e.contains("[0.0001, 1]"), "{e}");
    assert!(t0.elapsed().as_secs() < 20, "refused before the grid");
    // The floor itself is accepted by the settings.
    assert!(settings(1e-4, 10).validate().is_ok());
    assert!(settings(0.99e-4, 10).validate().is_err());
}

#[test]
fn a_budget_below_the_starting_boxes_is_refused_with_the_count() {
    let design = common::table1();
    let s = settings(0.01, 10);
    let grid = stewart::workspace::volume(&design, &settings(0.01, 10))
        .unwrap()
        .grid;
    let want = start_boxes(&grid);
    assert!(want > 10);
    let e = certify(&design, &s, KeepBoxes::None, &Unwatched).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    let msg = e.to_string();
    assert!(msg.contains("certify_max_boxes"), "{msg}");
    assert!(msg.contains(&format!("at least {want} here")), "{msg}");
    // The command line refuses it before the grid, naming the flag.
    let o = stewart()
        .args(["workspace", "--preset", "table1", "--grid-step", "2"])
        .args(["--theta-max", "5", "--certify", "--certify-max-boxes", "10"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("--certify-max-boxes") && e.contains(&format!("{want}")),
        "{e}"
    );
    assert!(o.stdout.is_empty(), "nothing printed before the refusal");
    // Exactly the starting boxes are allowed: classified, then stopped.
    let c = certify(&design, &settings(0.01, want), KeepBoxes::None, &Unwatched).unwrap();
    assert!(c.budget_reached && c.boxes_classified == want);
}

#[test]
fn the_budget_stops_with_sound_bounds() {
    let design = common::table1();
    let budget = 30_000;
    let c = certify(
        &design,
        &settings(0.001, budget),
        KeepBoxes::None,
        &Unwatched,
    )
    .unwrap();
    assert!(c.budget_reached && !c.gap_reached);
    let why = c.stopped.as_deref().unwrap_or_default();
    assert!(why.contains("certify_max_boxes = 30000"), "{why}");
    // Stopped near the budget: each thread finishes the halving it is in.
    let threads = rayon::current_num_threads() as u64;
    assert!(c.boxes_classified >= budget && c.boxes_classified <= budget + 4 * threads);
    // The bounds proven so far bracket the volume that an unlimited
    // certification brackets: the two intervals overlap at every level,
    // and the stopped one is wider.
    let full = certify(
        &design,
        &settings(0.01, u64::MAX),
        KeepBoxes::None,
        &Unwatched,
    )
    .unwrap();
    assert!(!full.budget_reached && full.gap_reached);
    for (a, b) in c.levels.iter().zip(&full.levels) {
        assert!(a.volume_inner <= b.volume_outer && b.volume_inner <= a.volume_outer);
        assert!(a.volume_inner > 0.0 && a.volume_inner < a.volume_outer);
    }
}

#[test]
fn the_command_line_prints_the_bounds_then_exits_2() {
    let o = stewart()
        .args(["workspace", "--preset", "table1", "--grid-step", "2"])
        .args(["--theta-max", "5", "--certify", "--gap", "0.001"])
        .args(["--certify-max-boxes", "30000"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("volume_inner") && out.contains("NOT within"),
        "{out}"
    );
    let e = stderr(&o);
    assert!(
        e.contains("--certify-max-boxes") && e.contains("30000"),
        "{e}"
    );
    assert!(e.contains("the bounds above are proven"), "{e}");
    // JSON says so too.
    let o = stewart()
        .args(["workspace", "--preset", "table1", "--grid-step", "2"])
        .args(["--theta-max", "5", "--certify", "--gap", "0.001"])
        .args(["--certify-max-boxes", "30000", "--json"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["certify"]["budget_reached"], true);
    assert!(v["volume_inner"].as_f64().unwrap() > 0.0);
}

/// Records the progress and stops after `stop_after` looks at `cancelled`.
struct Recorder {
    seen: Mutex<Vec<CertifyProgress>>,
    looks: AtomicU64,
    stop_after: u64,
}

impl Recorder {
    fn new(stop_after: u64) -> Self {
        Self {
            seen: Mutex::new(Vec::new()),
            looks: AtomicU64::new(0),
            stop_after,
        }
    }
}

impl CertifyWatch for Recorder {
    fn progress(&self, p: &CertifyProgress) {
        self.seen.lock().unwrap().push(*p);
    }
    fn cancelled(&self) -> bool {
        self.looks.fetch_add(1, Ordering::Relaxed) + 1 >= self.stop_after
    }
}

#[test]
fn progress_reports_rounds_and_boxes() {
    let design = common::table1();
    let r = Recorder::new(u64::MAX);
    let c = certify(&design, &settings(0.05, 1_000_000), KeepBoxes::None, &r).unwrap();
    let seen = r.seen.into_inner().unwrap();
    assert!(
        seen.len() as u32 > c.rounds.min(3),
        "{} reports",
        seen.len()
    );
    assert!(seen.iter().all(|p| p.max_boxes == 1_000_000));
    assert!(seen.windows(2).all(|w| w[0].boxes <= w[1].boxes));
    assert!(seen.last().unwrap().boxes <= c.boxes_classified);
    // The last report is the last round's measure: the gap reached.
    let worst = c.levels.iter().map(|l| l.gap).fold(0.0, f64::max);
    assert!((seen.last().unwrap().worst - worst).abs() <= 1e-12 * worst.max(1.0));
    assert!(seen
        .last()
        .unwrap()
        .line()
        .starts_with("certifying: round "));
}

#[test]
fn a_watch_stops_the_certification() {
    let design = common::table1();
    // Looked at every 256 boxes: stop at the 40th look.
    let r = Recorder::new(40);
    let e = certify(&design, &settings(0.0001, u64::MAX), KeepBoxes::None, &r).unwrap_err();
    assert!(matches!(e, stewart::Error::Interrupted(_)), "{e}");
    assert_eq!(e.exit_code(), 130);
    let looks = r.looks.load(Ordering::Relaxed);
    assert!((40..40 + 64).contains(&looks), "{looks} looks");
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_a_certification_on_the_command_line() {
    use std::os::unix::process::ExitStatusExt;
    let bin = assert_cmd::cargo::cargo_bin("stewart");
    let mut child = std::process::Command::new(bin)
        .args([
            "workspace",
            "--preset",
            "table1",
            "--certify",
            "--gap",
            "0.0001",
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // The grid takes a fraction of a second; the certification minutes.
    std::thread::sleep(std::time::Duration::from_millis(1500));
    assert!(child.try_wait().unwrap().is_none(), "still certifying");
    let t0 = std::time::Instant::now();
    let kill = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    assert!(t0.elapsed().as_secs() < 5);
    // Ended by SIGINT, which a shell reports as 130.
    assert_eq!(status.signal(), Some(2), "{status:?}");
}

/// A study observer that keeps the status lines and stops the run once a
/// certification is under way.
struct StudyWatch {
    statuses: Mutex<Vec<String>>,
    stop_on_certify: bool,
}

impl stewart::Progress for StudyWatch {
    fn status(&self, message: &str) {
        self.statuses.lock().unwrap().push(message.to_string());
    }
    fn cancelled(&self) -> bool {
        self.stop_on_certify
            && self
                .statuses
                .lock()
                .unwrap()
                .iter()
                .any(|s| s.contains("certifying"))
    }
}

const OPTIMIZE: &str = "schema: 1
name: certified-optimum
kind: optimize
design: {preset: table1}
search: {lmax: [80, 90]}
objectives: [{maximize: volume_inner}]
workspace: {grid_step: 2, theta_max_deg: 5, certify_gap: GAP}
optimizer: {evaluations: 4, population: 4, seed: 1}
output: {formats: [csv], pictures: false}
";

#[test]
fn a_study_shows_the_certification_and_stops_inside_it() {
    let d = tmpdir("study_stop");
    let f = d.join("s.yaml");
    std::fs::write(&f, OPTIMIZE.replace("GAP", "0.05")).unwrap();
    let study = stewart::Study::load_file(&f).unwrap();
    let opts = |out: &str| stewart::RunOptions {
        out: Some(d.join(out)),
        shard: None,
        threads: Some(2),
        base_dir: d.clone(),
    };
    let watch = StudyWatch {
        statuses: Mutex::new(Vec::new()),
        stop_on_certify: false,
    };
    stewart::run_study(&study, &opts("done"), &watch).unwrap();
    let statuses = watch.statuses.into_inner().unwrap();
    assert!(
        statuses
            .iter()
            .any(|s| s.starts_with("evaluation ") && s.contains("certifying: round")),
        "{statuses:?}"
    );
    // Stopped during a certification: Interrupted, nothing journaled.
    std::fs::write(&f, OPTIMIZE.replace("GAP", "0.0001")).unwrap();
    let study = stewart::Study::load_file(&f).unwrap();
    let watch = StudyWatch {
        statuses: Mutex::new(Vec::new()),
        stop_on_certify: true,
    };
    let t0 = std::time::Instant::now();
    let e = stewart::run_study(&study, &opts("stopped"), &watch).unwrap_err();
    assert!(matches!(e, stewart::Error::Interrupted(_)), "{e}");
    assert!(t0.elapsed().as_secs() < 30);
    let journal = std::fs::read_to_string(d.join("stopped/journal.jsonl")).unwrap();
    assert_eq!(journal.lines().count(), 1, "the header only");
}

#[test]
fn a_workspace_study_keeps_the_bounds_at_the_budget() {
    let d = tmpdir("study_budget");
    let f = d.join("s.yaml");
    std::fs::write(
        &f,
        "schema: 1\nname: budget\nkind: workspace\ndesign: {preset: table1}\nworkspace: {grid_step: 2, theta_max_deg: 5, certify: true, certify_gap: 0.001, certify_max_boxes: 30000}\noutput: {formats: [csv], pictures: false}\n",
    )
    .unwrap();
    let o = succeeds(
        stewart()
            .arg("run")
            .arg(&f)
            .arg("--out")
            .arg(d.join("o"))
            .args(["--progress", "none"]),
    );
    let e = stderr(&o);
    assert!(e.contains("certify_max_boxes"), "{e}");
    let table = std::fs::read_to_string(d.join("o/designs.csv")).unwrap();
    let (head, row) = table.split_once('\n').unwrap();
    let col = head.split(',').position(|c| c == "volume_inner").unwrap();
    let v: f64 = row.split(',').nth(col).unwrap().parse().unwrap();
    assert!(v > 0.0, "the proven inner bound is kept: {table}");
}

/// A sparse file of `bytes` (no disk used).
fn sparse(p: &Path, bytes: u64) {
    std::fs::File::create(p).unwrap().set_len(bytes).unwrap();
}

#[test]
fn a_huge_points_file_is_refused_by_its_size() {
    let d = tmpdir("huge_points");
    sparse(&d.join("points.csv"), 3 << 30);
    std::fs::write(
        d.join("s.yaml"),
        "schema: 1\nname: huge\nkind: workspace\ndesign: {preset: table1}\nrequired_workspace: {shape: points, file: points.csv, theta_max_deg: 5}\n",
    )
    .unwrap();
    let t0 = std::time::Instant::now();
    let o = stewart()
        .arg("validate")
        .arg(d.join("s.yaml"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(t0.elapsed().as_secs() < 10);
    let e = stderr(&o);
    assert!(e.contains("points.csv"), "{e}");
    assert!(e.contains("3221225472 bytes"), "{e}");
    assert!(
        e.contains(&format!("{} bytes", stewart::io::MAX_POINTS_FILE_BYTES)),
        "{e}"
    );
}

#[test]
fn huge_csv_data_files_are_refused_by_their_size() {
    let d = tmpdir("huge_csv");
    let poses = d.join("poses.csv");
    sparse(&poses, 3 << 30);
    let o = stewart()
        .args(["ik", "--preset", "table1", "--poses"])
        .arg(&poses)
        .arg("--out")
        .arg(d.join("out.csv"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("poses.csv") && e.contains("3221225472 bytes"),
        "{e}"
    );
    assert!(e.contains("Parquet"), "{e}");
    let lengths = d.join("lengths.csv");
    sparse(&lengths, 3 << 30);
    let o = stewart()
        .args(["fk", "--preset", "table1", "--lengths-file"])
        .arg(&lengths)
        .arg("--out")
        .arg(d.join("out2.csv"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("lengths.csv"));
    // A track study's trajectory file.
    sparse(&d.join("path.csv"), 3 << 30);
    std::fs::write(
        d.join("track.yaml"),
        "schema: 1\nname: t\nkind: track\ndesign: {preset: track}\ntrack:\n  trajectories: [path.csv]\n  speeds: [1]\n  predictors: [none]\n  formulations: [f3]\n  methods: [nr]\n  period_s: 0.01\n",
    )
    .unwrap();
    let o = stewart()
        .arg("validate")
        .arg(d.join("track.yaml"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("path.csv") && e.contains("3221225472 bytes"),
        "{e}"
    );
}

/// A Parquet poses file with a list column `tags` and a duration column
/// `dt` besides the pose.
fn nested_poses(p: &Path) {
    let n = 3;
    let z = Series::new("z".into(), &[70.0, 72.0, 74.0]);
    let zero = Series::new("".into(), &[0.0; 3]);
    let mut cols: Vec<Column> = ["x", "y", "roll", "pitch", "yaw"]
        .iter()
        .map(|c| zero.clone().with_name((*c).into()).into())
        .collect();
    cols.push(z.into());
    let ints = Series::new("tags".into(), &[1i64, 2, 3]);
    cols.push(
        ints.cast(&DataType::List(Box::new(DataType::Int64)))
            .unwrap()
            .into(),
    );
    cols.push(
        Series::new("dt".into(), &[1i64, 2, 3])
            .cast(&DataType::Duration(TimeUnit::Milliseconds))
            .unwrap()
            .into(),
    );
    let mut df = DataFrame::new(n, cols).unwrap();
    ParquetWriter::new(std::fs::File::create(p).unwrap())
        .finish(&mut df)
        .unwrap();
}

#[test]
fn nested_and_duration_columns_are_refused_for_csv_before_the_work() {
    let d = tmpdir("nested");
    let input = d.join("poses.parquet");
    nested_poses(&input);
    let out = d.join("out.csv");
    let o = stewart()
        .args(["ik", "--preset", "table1", "--poses"])
        .arg(&input)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("poses.parquet") && e.contains("column `tags`"),
        "{e}"
    );
    assert!(
        e.contains("list[i64]") && e.contains(".parquet output"),
        "{e}"
    );
    assert!(!out.exists());
    // Without the list column, the duration is named.
    let mut df = ParquetReader::new(std::fs::File::open(&input).unwrap())
        .finish()
        .unwrap()
        .drop("tags")
        .unwrap();
    let only_dt = d.join("dt.parquet");
    ParquetWriter::new(std::fs::File::create(&only_dt).unwrap())
        .finish(&mut df)
        .unwrap();
    let o = stewart()
        .args(["ik", "--preset", "table1", "--poses"])
        .arg(&only_dt)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("column `dt`") && e.contains("duration[ms]"),
        "{e}"
    );
    // A Parquet output carries both through.
    let pq = d.join("out.parquet");
    succeeds(
        stewart()
            .args(["ik", "--preset", "table1", "--poses"])
            .arg(&input)
            .arg("--out")
            .arg(&pq),
    );
    let back = ParquetReader::new(std::fs::File::open(&pq).unwrap())
        .finish()
        .unwrap();
    assert_eq!(
        back.column("tags").unwrap().dtype(),
        &DataType::List(Box::new(DataType::Int64))
    );
    assert_eq!(back.height(), 3);
}
