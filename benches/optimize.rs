//! The cost of one optimisation evaluation: the required workspace of the
//! shipped studies (a cylinder of 588 tool points × 37 directions, every
//! constraint) for the paper's Table 1 design, and one whole design
//! evaluation of `optimize_pareto.yaml` (build, required workspace and the
//! volume V(20°) on its 2-unit grid).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use stewart::study::{DesignSpec, Study};
use stewart::workspace::required::{evaluate_required, required_settings};
use stewart::workspace::volume;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("optimize");
    g.sample_size(20);
    let study = Study::from_yaml(include_str!("../studies/optimize_pareto.yaml")).unwrap();
    let stewart::study::KindSettings::Optimize(opt) = &study.file.settings else {
        panic!("optimize_pareto.yaml is an optimisation study");
    };
    let req = opt.required.clone().unwrap();
    let ws = opt.workspace.clone();
    let settings = required_settings(&ws, &req);
    let points = req.sample_points().unwrap();
    let design = DesignSpec::preset("table1").unwrap().build(None).unwrap();
    let pairs = points.len() as u64 * 37;
    g.throughput(Throughput::Elements(pairs));
    g.bench_function("required_cylinder_table1", |b| {
        b.iter(|| evaluate_required(black_box(&design), &settings, &points, false).unwrap())
    });
    g.throughput(Throughput::Elements(1));
    g.bench_function("design_with_volume_table1", |b| {
        b.iter(|| {
            let d = black_box(&study.designs[0].spec).build(None).unwrap();
            let r = evaluate_required(&d, &settings, &points, false).unwrap();
            (r.coverage, volume(&d, &ws).unwrap().volume)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
