//! Time per segment pair: closed form against the Clarabel reference.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use nalgebra::Vector3;
use stewart::constraints::distance::{segment_distance, segment_distance_sq, ClarabelDistance};
use stewart::rng::SplitMix64;

type Pair = [Vector3<f64>; 4];

/// A seeded point in [-1, 1)³, so every run times the same pairs.
fn point(rng: &mut SplitMix64) -> Vector3<f64> {
    Vector3::new(rng.sym(1.0), rng.sym(1.0), rng.sym(1.0))
}

/// Random pairs in [-1, 1]³; every eighth one parallel, every eighth a
/// zero-length segment, so the branches are mixed as in a real workspace.
fn pairs(n: usize, seed: u64) -> Vec<Pair> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|i| {
            let [p0, p1, q0, q1] = [
                point(&mut rng),
                point(&mut rng),
                point(&mut rng),
                point(&mut rng),
            ];
            match i % 8 {
                3 => [p0, p1, q0, q0 + (p1 - p0) * 0.7],
                5 => [p0, p0, q0, q1],
                _ => [p0, p1, q0, q1],
            }
        })
        .collect()
}

fn closed_form(c: &mut Criterion) {
    let data = pairs(1024, 1);
    let mut group = c.benchmark_group("closed_form");
    group.throughput(Throughput::Elements(data.len() as u64));
    group.bench_function("segment_distance_x1024", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for [p0, p1, q0, q1] in black_box(&data) {
                acc += segment_distance(p0, p1, q0, q1);
            }
            acc
        })
    });
    group.bench_function("segment_distance_sq_x1024", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for [p0, p1, q0, q1] in black_box(&data) {
                acc += segment_distance_sq(p0, p1, q0, q1);
            }
            acc
        })
    });
    group.finish();
}

fn clarabel(c: &mut Criterion) {
    let data = pairs(64, 2);
    let mut group = c.benchmark_group("clarabel");
    group.throughput(Throughput::Elements(data.len() as u64));
    group.sample_size(20);
    for (name, solver) in [
        ("two_stage_x64", ClarabelDistance::new()),
        ("single_stage_x64", ClarabelDistance::single_stage()),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for [p0, p1, q0, q1] in black_box(&data) {
                    acc += solver.distance(p0, p1, q0, q1).expect("solved");
                }
                acc
            })
        });
    }
    group.finish();
}

criterion_group!(benches, closed_form, clarabel);
criterion_main!(benches);
