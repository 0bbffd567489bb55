//! Tracking studies with a payload: the dynamic actuator forces and powers
//! of `track_samples` and their maxima in `track_summary`, checked at
//! samples against an independent Newton–Euler evaluation (the test's own
//! line matrix and solve) whose velocities and accelerations come from
//! finite differences of movement B's poses, not from the tool's
//! closed-form rates.

use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};

use crate::common::{read_parquet, run_cli, tmpdir, write_study};

const STUDY: &str = "schema: 1
name: dyn
kind: track
design:
  preset: track
  units: {length: in}
  load:
    mass_kg: 5
    com: [0.5, -0.3, 2]
    inertia_kg_m2: [[0.05, 0, 0.01], [0, 0.06, 0], [0.01, 0, 0.08]]
track:
  trajectories: [B]
  speeds: [2]
  period_s: 0.01
  formulations: [f3]
  methods: [nr]
output:
  pictures: false
";

const METRES: f64 = 0.0254;

/// The column `name` of a data frame as floats.
fn floats(df: &polars::prelude::DataFrame, name: &str) -> Vec<f64> {
    df.column(name)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .f64()
        .unwrap()
        .iter()
        .map(|v| v.expect("a value"))
        .collect()
}

/// The actuator forces (tension positive) and the powers delivered to the
/// platform at run time `tau` of movement B at speed `speed`, from the
/// poses alone.
fn independent(tau: f64, speed: f64) -> ([f64; 6], [f64; 6]) {
    let (base, platform, _) = stewart::track::tracking_design();
    let pose = |tau: f64| stewart::track::movement_b(speed * tau).to_pose();
    let h = 1e-4;
    let (p0, p1, p2) = (pose(tau - h), pose(tau), pose(tau + h));
    let log = |r: Matrix3<f64>| Rotation3::from_matrix(&r).scaled_axis();
    let com_at = |p: &stewart::pose::Pose| (p.t + p.r * Vector3::new(0.5, -0.3, 2.0)) * METRES;
    // The centre of mass's acceleration, the angular velocity and acceleration.
    let a_c = (com_at(&p2) - 2.0 * com_at(&p1) + com_at(&p0)) / (h * h);
    let w = log(p2.r * p0.r.transpose()) / (2.0 * h);
    let hh = 1e-3;
    let w_at = |tau: f64| log(pose(tau + h).r * pose(tau - h).r.transpose()) / (2.0 * h);
    let alpha = (w_at(tau + hh) - w_at(tau - hh)) / (2.0 * hh);
    let ip = Matrix3::new(0.05, 0.0, 0.01, 0.0, 0.06, 0.0, 0.01, 0.0, 0.08);
    let i = p1.r * ip * p1.r.transpose();
    let m = 5.0;
    let g = Vector3::new(0.0, 0.0, -9.81);
    // Newton–Euler: what the struts supply at the tool point.
    let r_c = com_at(&p1) - p1.t * METRES;
    let f_s = m * (a_c - g);
    let m_s = i * alpha + w.cross(&(i * w)) + r_c.cross(&f_s);
    // The struts: tension τ pulls the platform by −τ u; Σ −τ_i (u_i, r_i × u_i) = (f_s, m_s).
    let mut jt = Matrix6::zeros();
    let length =
        |p: &stewart::pose::Pose, k: usize| (p.t + p.r * platform[k] - base[k]).norm() * METRES;
    let mut rates = [0.0; 6];
    for k in 0..6 {
        let a = p1.t + p1.r * platform[k];
        let u = (a - base[k]).normalize();
        let mom = (p1.r * platform[k] * METRES).cross(&u);
        for j in 0..3 {
            jt[(j, k)] = u[j];
            jt[(j + 3, k)] = mom[j];
        }
        rates[k] = (length(&p2, k) - length(&p0, k)) / (2.0 * h);
    }
    let supplied = Vector6::new(f_s.x, f_s.y, f_s.z, m_s.x, m_s.y, m_s.z);
    let tau_v = jt.lu().solve(&(-supplied)).expect("regular");
    let forces: [f64; 6] = std::array::from_fn(|k| tau_v[k]);
    (forces, std::array::from_fn(|k| -forces[k] * rates[k]))
}

/// A payload study: the columns exist, and at interior samples the forces
/// and powers are the independent evaluation's; the summary's maxima are
/// those of the samples.
#[test]
fn a_payload_study_reports_the_dynamic_forces_and_powers() {
    let d = tmpdir("payload");
    let study = write_study(&d, STUDY);
    let out = d.join("out");
    let run = run_cli(&study, &out, &[]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let df = read_parquet(&out.join("track_samples.parquet"));
    assert!((199..=201).contains(&df.height()), "2 s at 10 ms");
    let t = floats(&df, "t");
    let force: Vec<Vec<f64>> = (1..=6)
        .map(|k| floats(&df, &format!("force_{k}_n")))
        .collect();
    let power: Vec<Vec<f64>> = (1..=6)
        .map(|k| floats(&df, &format!("power_{k}_w")))
        .collect();
    let total = floats(&df, "power_total_w");
    for row in [3, 57, 100, 133, 190, 199] {
        let (f, p) = independent(t[row], 2.0);
        for k in 0..6 {
            let (mine, want) = (force[k][row], f[k]);
            assert!(
                (mine - want).abs() <= 1e-4 * (1.0 + want.abs()),
                "t = {}: force {k}: {mine} vs {want}",
                t[row]
            );
            let (mine, want) = (power[k][row], p[k]);
            assert!(
                (mine - want).abs() <= 1e-4 * (1.0 + want.abs()),
                "t = {}: power {k}: {mine} vs {want}",
                t[row]
            );
        }
        let sum: f64 = (0..6).map(|k| power[k][row]).sum();
        assert!((total[row] - sum).abs() <= 1e-9 * (1.0 + sum.abs()));
    }
    let summary = read_parquet(&out.join("track_summary.parquet"));
    let fmax = floats(&summary, "force_dynamic_max_n")[0];
    let pmax = floats(&summary, "power_max_w")[0];
    let largest = |cols: &[Vec<f64>]| cols.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
    assert_eq!(fmax, largest(&force));
    assert_eq!(pmax, largest(&power));
    assert!(fmax > 0.0 && pmax > 0.0);
    assert!(summary.column("power_total_max_w").is_ok());
}

/// A load without an inertia: no dynamic columns, and a note says why.
#[test]
fn a_load_without_inertia_adds_no_columns_and_says_so() {
    let d = tmpdir("no-inertia");
    let text = STUDY.replace(
        "    inertia_kg_m2: [[0.05, 0, 0.01], [0, 0.06, 0], [0.01, 0, 0.08]]\n",
        "",
    );
    let study = write_study(&d, &text);
    let out = d.join("out");
    let run = run_cli(&study, &out, &[]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let df = read_parquet(&out.join("track_samples.parquet"));
    assert!(df.column("force_1_n").is_err() && df.column("power_total_w").is_err());
    let summary = read_parquet(&out.join("track_summary.parquet"));
    assert!(summary.column("force_dynamic_max_n").is_err());
    let report = std::fs::read_to_string(out.join("run.json")).unwrap();
    assert!(report.contains("inertia_kg_m2"), "{report}");
}

/// The tool height of Table 1 that puts the platform joints at the base
/// joints' height.
fn base_plane_height() -> f64 {
    let d = stewart::geometry::StewartDesign::table1();
    assert!(d
        .base
        .iter()
        .chain(&d.platform)
        .all(|p| p.z == d.base[0].z || p.z == d.platform[0].z));
    d.base[0].z - d.platform[0].z
}

/// Table 1 with a payload, along a trajectory of timed poses that starts
/// with the platform joints in the base plane: every strut horizontal, so
/// no strut force holds the weight (`J` singular); then straight up.
fn singular_study(d: &std::path::Path) -> std::path::PathBuf {
    let z0 = base_plane_height();
    // At the singular height up to t = 0.02 s (every sample there is
    // exactly at it, whatever the speed), then up at 300 mm/s.
    let mut csv = String::from("t,x,y,z,roll,pitch,yaw\n");
    for k in (0..=20).filter(|k| *k != 1) {
        let t = k as f64 * 0.01;
        let z = z0 + 300.0 * (t - 0.02).max(0.0);
        csv.push_str(&format!("{t:?},0,0,{z:?},0,0,0\n"));
    }
    std::fs::write(d.join("through_singular.csv"), csv).unwrap();
    write_study(
        d,
        "schema: 1
name: dyn_singular
kind: track
design:
  preset: table1
  load:
    mass_kg: 5
    com: [0, 0, 5]
    inertia_kg_m2: [[0.05, 0, 0], [0, 0.05, 0], [0, 0, 0.08]]
track:
  trajectories: [through_singular.csv]
  speeds: [1, 0.5]
  period_s: 0.01
  formulations: [f1]
  methods: [nr]
output:
  pictures: false
",
    )
}

/// A run with a sample at a singular pose: that sample has no signed force
/// or power (null, as `force_1_n` of a static table), the others have
/// theirs, and the run's maxima are infinite rather than the largest of
/// the other samples; a killed run resumes to the same tables.
#[test]
fn a_singular_sample_makes_the_maxima_unbounded() {
    let d = tmpdir("singular");
    let study = singular_study(&d);
    // The first pose is singular, a later one regular (the library's own
    // statics, as a precondition of the test).
    let design = crate::common::table1();
    let inputs = stewart::statics::StaticsInputs {
        load: Some(stewart::statics::Load {
            mass_kg: 5.0,
            ..Default::default()
        }),
        ..Default::default()
    };
    let z0 = base_plane_height();
    let status = |z: f64| {
        let pose = stewart::PoseDeg::from_array([0.0, 0.0, z, 0.0, 0.0, 0.0]).to_pose();
        stewart::statics::pose_figures(&design, &pose, &inputs).status
    };
    assert_eq!(status(z0), stewart::statics::PoseStatus::Singular);
    assert_eq!(status(z0 + 30.0), stewart::statics::PoseStatus::Regular);

    let full = d.join("full");
    let run = run_cli(&study, &full, &[]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let samples = read_parquet(&full.join("track_samples.parquet"));
    let runs: Vec<u64> = samples
        .column("run_id")
        .unwrap()
        .u64()
        .unwrap()
        .into_no_null_iter()
        .collect();
    let t = floats(&samples, "t");
    let speed = floats(&samples, "speed");
    // The samples at the singular height: trajectory time up to 0.02 s.
    let singular: Vec<bool> = (0..t.len())
        .map(|i| speed[i] * t[i] <= 0.02 + 1e-12)
        .collect();
    assert_eq!(singular.iter().filter(|s| **s).count(), 2 + 4, "{t:?}");
    for name in ["force_1_n", "force_6_n", "power_3_w", "power_total_w"] {
        let col = samples.column(name).unwrap().f64().unwrap();
        for (i, v) in col.iter().enumerate() {
            assert_eq!(
                v.is_none(),
                singular[i],
                "{name} at run {} t = {}",
                runs[i],
                t[i]
            );
            assert!(v.is_none_or(f64::is_finite), "{name}: {v:?}");
        }
    }
    let summary = read_parquet(&full.join("track_summary.parquet"));
    assert_eq!(summary.height(), 2);
    for name in ["force_dynamic_max_n", "power_max_w", "power_total_max_w"] {
        assert!(
            floats(&summary, name).iter().all(|v| *v == f64::INFINITY),
            "{name}: {:?}",
            floats(&summary, name)
        );
    }
    // Killed after the first run: the resumed tables are the same.
    let killed = d.join("killed");
    std::fs::create_dir_all(&killed).unwrap();
    let journal = std::fs::read_to_string(full.join("journal.jsonl")).unwrap();
    let lines: Vec<&str> = journal.lines().collect();
    assert_eq!(lines.len(), 3);
    std::fs::write(killed.join("journal.jsonl"), lines[..2].join("\n") + "\n").unwrap();
    let run = run_cli(&study, &killed, &[]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let dynamic = |dir: &std::path::Path, table: &str, cols: &[&str]| {
        read_parquet(&dir.join(format!("{table}.parquet")))
            .select(cols.iter().copied())
            .unwrap()
    };
    let sample_cols = [
        "run_id",
        "t",
        "force_1_n",
        "force_4_n",
        "power_2_w",
        "power_total_w",
    ];
    let summary_cols = [
        "run_id",
        "force_dynamic_max_n",
        "power_max_w",
        "power_total_max_w",
    ];
    for (table, cols) in [
        ("track_samples", &sample_cols[..]),
        ("track_summary", &summary_cols[..]),
    ] {
        let (a, b) = (dynamic(&full, table, cols), dynamic(&killed, table, cols));
        assert!(a.equals_missing(&b), "{table}:\n{a}\n{b}");
    }
}
