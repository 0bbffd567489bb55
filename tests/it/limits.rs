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

/// Table 1 without a joint-cone limit (ψ = 180°): nothing but the strut
/// lengths and the base plane bounds its workspace.
fn no_cone_limit() -> (stewart::geometry::StewartDesign, stewart::geometry::Design) {
    let mut d = stewart::geometry::StewartDesign::table1();
    d.psi_rad = None;
    (d.clone(), stewart::geometry::Design::Stewart(d))
}

/// The vertical direction only, step 2.
fn vertical() -> WorkspaceSettings {
    WorkspaceSettings {
        grid_step: 2.0,
        theta_max_deg: 0.0,
        ..Default::default()
    }
}

/// Nodes of `grid` whose strut lengths at R = I are all in range, and of
/// those the ones with every platform joint at or above the base plane
/// z = 0: computed from the joints directly.
fn length_counts(d: &stewart::geometry::StewartDesign, grid: &Grid) -> (u64, u64) {
    let (mut lengths, mut above) = (0, 0);
    for ix in grid.ix.0..=grid.ix.1 {
        for iy in grid.iy.0..=grid.iy.1 {
            for iz in grid.iz.0..=grid.iz.1 {
                let t = nalgebra::Vector3::new(ix as f64, iy as f64, iz as f64) * grid.step;
                let a: Vec<_> = d.platform.iter().map(|p| t + p).collect();
                let ok = (0..6).all(|i| {
                    let l2 = (a[i] - d.base[i]).norm_squared();
                    d.lmin * d.lmin <= l2 && l2 <= d.lmax * d.lmax
                });
                if ok {
                    lengths += 1;
                    above += u64::from(a.iter().all(|p| p.z >= 0.0));
                }
            }
        }
    }
    (lengths, above)
}

#[test]
fn the_mirror_image_below_the_base_is_not_counted() {
    let (d, design) = no_cone_limit();
    assert!(d.base.iter().all(|b| b.z == 0.0));
    let s = vertical();
    let w = stewart::workspace::volume(&design, &s).unwrap();
    let (lengths, above) = length_counts(&d, &w.grid);
    // The strut lengths alone admit the mirror image: about twice the set.
    assert!(lengths > above * 19 / 10, "{lengths} vs {above}");
    assert_eq!(w.counts[0], above);
    assert!(w.failure_counts[stewart::constraints::Failure::BaseCollision as usize] > 0);
    assert!(w.lowest_point.unwrap()[2] + d.platform[0].z >= 0.0);
    // Half a strut diameter above the plane with thick struts.
    let thick = WorkspaceSettings {
        strut_diameter: 4.0,
        ..vertical()
    };
    let low = stewart::workspace::volume(&design, &thick)
        .unwrap()
        .lowest_point
        .unwrap();
    assert!(low[2] + d.platform[0].z >= 2.0, "{low:?}");
    println!("mirror: {lengths} nodes by lengths, {above} above the base plane");
}

#[test]
fn certified_bounds_respect_the_base_plane() {
    let (d, design) = no_cone_limit();
    let s = WorkspaceSettings {
        certify_gap: 0.05,
        ..vertical()
    };
    let c = certify(&design, &s, KeepBoxes::All, &Unwatched).unwrap();
    // No box proven inside reaches below the plane: its lowest corner's
    // platform joints (all at the same height at R = I) are above z = 0.
    let pz = d.platform[0].z;
    assert!(d.platform.iter().all(|p| p.z == pz));
    let inside: Vec<_> = c
        .box_list
        .iter()
        .filter(|b| b.class(0) == stewart::workspace::certify::BoxClass::Inside)
        .collect();
    assert!(!inside.is_empty());
    assert!(inside.iter().all(|b| b.lo[2] + pz >= 0.0));
    // The bounds hold the count above the plane, not the mirrored set.
    let w = stewart::workspace::volume(&design, &s).unwrap();
    let (lengths, above) = length_counts(&d, &w.grid);
    let cube = 8.0;
    let l = &c.levels[0];
    assert!(
        l.volume_outer < 0.6 * lengths as f64 * cube,
        "{l:?} {lengths}"
    );
    assert!(l.volume_inner > 0.8 * above as f64 * cube, "{l:?} {above}");
}

#[test]
fn ik_below_the_base_is_unreachable_and_says_why() {
    let out = succeeds(stewart().args([
        "ik",
        "--preset",
        "table1",
        "--pose",
        "0,0,-70,0,0,0",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Every strut length is in range (the mirror of a reachable pose) ...
    assert!(v["struts"]
        .as_array()
        .unwrap()
        .iter()
        .all(|s| s["in_range"] == true));
    // ... and the pose is not reachable, for the base plane.
    assert_eq!(v["reachable"], false);
    assert_eq!(v["below_base_plane"], true);
    let out = succeeds(stewart().args(["ik", "--preset", "table1", "--pose", "0,0,-70,0,0,0"]));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("reachable: no (a platform joint is below the base plane"),
        "{text}"
    );
    // Above the base, unchanged.
    let out = succeeds(stewart().args([
        "ik",
        "--preset",
        "table1",
        "--pose",
        "0,0,70,0,0,0",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["reachable"], true);
    assert_eq!(v["below_base_plane"], false);
    // A poses file names the constraint (on a design without joint cones,
    // which would fail first).
    let d = tmpdir("ik_below");
    let design = d.join("no_cones.yaml");
    std::fs::write(
        &design,
        "model: stewart\nr1: 50\nr2: 25\nphi_deg: 30\ntheta_deg: 30\nlmin: 50\nlmax: 90\npsi_deg: 180\nl_tool: 10\n",
    )
    .unwrap();
    let f = d.join("p.csv");
    std::fs::write(&f, "x,y,z,roll,pitch,yaw\n0,0,-70,0,0,0\n0,0,70,0,0,0\n").unwrap();
    let o = d.join("o.csv");
    succeeds(
        stewart()
            .args(["ik", "--design"])
            .arg(&design)
            .arg("--poses")
            .arg(&f)
            .arg("--out")
            .arg(&o),
    );
    let text = std::fs::read_to_string(&o).unwrap();
    assert!(text.contains("base_collision"), "{text}");
}

#[test]
fn bounds_at_the_budget_do_not_depend_on_the_threads() {
    // A round cut short by the budget is dropped whole, so the bounds are
    // those of the last whole round, whatever the threads did.
    let run = |threads: &str| {
        // The budget is reached: the bounds are printed, then exit 2.
        let o = stewart()
            .args([
                "workspace",
                "--preset",
                "table1",
                "--grid-step",
                "2",
                "--certify",
                "--certify-max-boxes",
                "3000",
                "--json",
                "--threads",
                threads,
            ])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        (
            v["volume_inner"].clone(),
            v["volume_outer"].clone(),
            v["levels"].clone(),
        )
    };
    let one = run("1");
    for t in ["2", "3", "2"] {
        assert_eq!(run(t), one, "threads {t}");
    }
}

#[test]
fn a_budget_beyond_its_range_is_refused_with_the_range() {
    for v in ["10000000000000000000", "1000000000001"] {
        let o = stewart()
            .args([
                "workspace",
                "--preset",
                "table1",
                "--certify",
                "--certify-max-boxes",
                v,
            ])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{v}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(
            e.contains("--certify-max-boxes") && e.contains("1000000000000"),
            "{v}: {e}"
        );
    }
}
