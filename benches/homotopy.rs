//! Time to compute all assembly modes of one 6-6 instance: the length
//! homotopy of a prepared design (the default; on all cores and on one),
//! the preparation itself, a new design (preparation and solve), the
//! generic parameter homotopy (40 paths, start solutions cached) and total
//! degree (128 paths).

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;
use std::hint::black_box;
use stewart::fk_all::{solve_all, start_system_info, HomotopyOptions, Method, PreparedDesign};
use stewart::pose::{rot_rpy, Pose};
use stewart::rng::SplitMix64;

fn instance() -> ([Vector3<f64>; 6], [Vector3<f64>; 6], [f64; 6]) {
    let mut rng = SplitMix64::new(2024);
    let mut pt =
        |r: f64| Vector3::new(rng.range(-r, r), rng.range(-r, r), rng.range(-0.3, 0.3) * r);
    let b: [Vector3<f64>; 6] = std::array::from_fn(|_| pt(1.0));
    let p: [Vector3<f64>; 6] = std::array::from_fn(|_| pt(0.6));
    let pose = Pose {
        t: Vector3::new(0.05, -0.1, 1.1),
        r: rot_rpy(0.2, -0.1, 0.3),
    };
    let q = std::array::from_fn(|i| (pose.apply(&p[i]) - b[i]).norm());
    (b, p, q)
}

fn bench(c: &mut Criterion) {
    let (b, p, q) = instance();
    // Build the cached start solutions outside the timed loop.
    let _ = start_system_info();
    let mut g = c.benchmark_group("fk_all");
    g.sample_size(20);
    let lh = HomotopyOptions::default();
    let prepared = PreparedDesign::new(&b, &p).expect("valid design");
    assert_eq!(prepared.start_solutions(), Some(40));
    g.bench_function("lengths_homotopy_prepared", |bch| {
        bch.iter(|| prepared.solve(black_box(&q), &lh))
    });
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("thread pool");
    g.bench_function("lengths_homotopy_prepared_one_thread", |bch| {
        bch.iter(|| one.install(|| prepared.solve(black_box(&q), &lh)))
    });
    g.bench_function("prepare_design", |bch| {
        bch.iter(|| PreparedDesign::new(black_box(&b), black_box(&p)))
    });
    g.bench_function("new_design_prepare_and_solve", |bch| {
        bch.iter(|| {
            PreparedDesign::new(black_box(&b), black_box(&p))
                .and_then(|d| d.solve(black_box(&q), &lh))
        })
    });
    let ph = HomotopyOptions {
        method: Method::Parameter,
        ..HomotopyOptions::default()
    };
    g.bench_function("parameter_homotopy_40_paths", |bch| {
        bch.iter(|| solve_all(black_box(&b), black_box(&p), black_box(&q), &ph))
    });
    let td = HomotopyOptions {
        method: Method::TotalDegree,
        ..HomotopyOptions::default()
    };
    g.bench_function("total_degree_128_paths", |bch| {
        bch.iter(|| solve_all(black_box(&b), black_box(&p), black_box(&q), &td))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
