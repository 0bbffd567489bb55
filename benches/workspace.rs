//! Full workspace evaluations: Table 1 with 5 rings × 12 azimuths, all
//! constraints, strut diameter 2 (the paper's setting plus collisions), on
//! all cores; and Table 2. Then the certified bounds within 1 % of both
//! tables (`certify/…`), beside their grid counts (`…_no_collision`).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use stewart::geometry::{Design, GuidewayDesign, StewartDesign};
use stewart::workspace::certify::{certify, KeepBoxes};
use stewart::workspace::{volume, Evaluator, WorkspaceSettings};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("workspace");
    g.sample_size(10);
    let s = WorkspaceSettings {
        strut_diameter: 2.0,
        ..Default::default()
    };
    for (name, design) in [
        ("table1_d2", Design::Stewart(StewartDesign::table1())),
        ("table2_d2", Design::Guideway(GuidewayDesign::table2())),
    ] {
        let n = Evaluator::new(&design, &s).unwrap().grid().len();
        g.throughput(Throughput::Elements(n));
        g.bench_function(name, |b| {
            b.iter(|| volume(black_box(&design), black_box(&s)).unwrap())
        });
    }
    let s0 = WorkspaceSettings::default();
    for (name, d) in [
        (
            "table1_no_collision",
            Design::Stewart(StewartDesign::table1()),
        ),
        (
            "table2_no_collision",
            Design::Guideway(GuidewayDesign::table2()),
        ),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| volume(black_box(&d), black_box(&s0)).unwrap())
        });
    }
    g.finish();
    let mut g = c.benchmark_group("certify");
    g.sample_size(10);
    let s1 = WorkspaceSettings {
        certify_gap: 0.01,
        ..Default::default()
    };
    for (name, d) in [
        ("table1_gap_1pct", Design::Stewart(StewartDesign::table1())),
        (
            "table2_gap_1pct",
            Design::Guideway(GuidewayDesign::table2()),
        ),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| certify(black_box(&d), black_box(&s1), KeepBoxes::None, |_, _| {}).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
