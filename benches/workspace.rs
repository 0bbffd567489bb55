//! Full workspace evaluations: Table 1 with 5 rings × 12 azimuths, all
//! constraints, strut diameter 2 (the paper's setting plus collisions), on
//! all cores; and Table 2. Then the certified bounds within 1 % of both
//! tables (`certify/…`), beside their grid counts (`…_no_collision`), and
//! where strut distances bound the workspace (Table 1 with diameter 12.5,
//! Table 2 with diameter 2: `certify/…_d…`, beside `workspace/table1_d12_5`
//! and `workspace/table2_d2`).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use stewart::geometry::{Design, GuidewayDesign, StewartDesign};
use stewart::workspace::certify::{certify, KeepBoxes, Unwatched};
use stewart::workspace::{volume, Evaluator, WorkspaceSettings};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("workspace");
    g.sample_size(10);
    let s = WorkspaceSettings {
        strut_diameter: 2.0,
        ..Default::default()
    };
    let s12 = WorkspaceSettings {
        strut_diameter: 12.5,
        ..Default::default()
    };
    for (name, design, s) in [
        ("table1_d2", Design::Stewart(StewartDesign::table1()), &s),
        ("table2_d2", Design::Guideway(GuidewayDesign::table2()), &s),
        (
            "table1_d12_5",
            Design::Stewart(StewartDesign::table1()),
            &s12,
        ),
    ] {
        let n = Evaluator::new(&design, s).unwrap().grid().len();
        g.throughput(Throughput::Elements(n));
        g.bench_function(name, |b| {
            b.iter(|| volume(black_box(&design), black_box(s)).unwrap())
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
            b.iter(|| certify(black_box(&d), black_box(&s1), KeepBoxes::None, &Unwatched).unwrap())
        });
    }
    // Strut distances bound the workspace (the brackets of
    // `eval/box_distance.rs`); the grid counts are `workspace/table1_d12_5`
    // and `workspace/table2_d2`.
    for (name, d, dia, gap) in [
        (
            "table1_d12_5_gap_5pct",
            Design::Stewart(StewartDesign::table1()),
            12.5,
            0.05,
        ),
        (
            "table1_d12_5_gap_1pct",
            Design::Stewart(StewartDesign::table1()),
            12.5,
            0.01,
        ),
        (
            "table2_d2_gap_5pct",
            Design::Guideway(GuidewayDesign::table2()),
            2.0,
            0.05,
        ),
        (
            "table2_d2_gap_1pct",
            Design::Guideway(GuidewayDesign::table2()),
            2.0,
            0.01,
        ),
    ] {
        let s = WorkspaceSettings {
            strut_diameter: dia,
            certify_gap: gap,
            ..Default::default()
        };
        g.bench_function(name, |b| {
            b.iter(|| certify(black_box(&d), black_box(&s), KeepBoxes::None, &Unwatched).unwrap())
        });
    }
    g.finish();
}

/// Table 1's workspace (5 rings × 12 azimuths) on a grid of step 3, plain
/// and with the statics figures of `examples/payload.yaml` (every figure,
/// per level; the target is within 3× of plain):
/// `cargo bench --bench workspace -- workspace_statics`.
fn bench_statics(c: &mut Criterion) {
    use stewart::workspace::statics_levels::{evaluate_statics, StaticsPlan};
    let mut g = c.benchmark_group("workspace_statics");
    g.sample_size(10);
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/payload.yaml");
    let file = stewart::DesignSpec::load_file_with_inputs(&path).unwrap();
    let s = WorkspaceSettings {
        grid_step: 3.0,
        ..Default::default()
    };
    // As `stewart workspace --statics` runs: the per-level worsts only.
    let plan = StaticsPlan::new(&file.design, &file.inputs, None).keep_node_values(false);
    // With `--points` or `--color-by`: every node's own worst too.
    let nodes = plan.clone().keep_node_values(true);
    g.bench_function("table1_step3_plain", |b| {
        b.iter(|| volume(black_box(&file.design), black_box(&s)).unwrap())
    });
    g.bench_function("table1_step3_statics", |b| {
        b.iter(|| {
            evaluate_statics(
                black_box(&file.design),
                black_box(&s),
                &plan,
                |_, _| Ok(()),
                |_, _| {},
            )
            .unwrap()
        })
    });
    g.bench_function("table1_step3_statics_nodes", |b| {
        b.iter(|| {
            evaluate_statics(
                black_box(&file.design),
                black_box(&s),
                &nodes,
                |_, _| Ok(()),
                |_, _| {},
            )
            .unwrap()
        })
    });
    g.finish();
}

/// The constant-orientation workspace (ϑmax = 0) on one thread: every
/// grid node's full check ([`Evaluator::point`]) against the evaluator's
/// slabs (model 1: the exact columns; model 2: the guideway column
/// prefilter) and against the summary alone ([`volume`]: model 1 counts
/// the exact columns' runs without node arrays), the same grid and the
/// same count: `cargo bench --bench workspace -- constant_orientation`.
fn bench_constant_orientation(c: &mut Criterion) {
    let mut g = c.benchmark_group("constant_orientation");
    g.sample_size(10);
    let s = WorkspaceSettings {
        theta_max_deg: 0.0,
        ..Default::default()
    };
    for (name, design) in [
        ("table1", Design::Stewart(StewartDesign::table1())),
        ("table2", Design::Guideway(GuidewayDesign::table2())),
    ] {
        let ev = Evaluator::new(&design, &s).unwrap();
        let grid = ev.grid();
        let point_count = || {
            let mut n = 0u64;
            for ix in grid.ix.0..=grid.ix.1 {
                for p in grid.slab_positions(ix) {
                    n += (ev.point(&p.into()).0 >= 0) as u64;
                }
            }
            n
        };
        let slab_count = || {
            (grid.ix.0..=grid.ix.1)
                .map(|ix| ev.slab(ix).levels.iter().filter(|&&l| l >= 0).count() as u64)
                .sum::<u64>()
        };
        let one_thread = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let summary_count = || one_thread.install(|| volume(&design, &s).unwrap().counts[0]);
        assert_eq!(point_count(), slab_count(), "{name}: the counts differ");
        assert_eq!(point_count(), summary_count(), "{name}: the counts differ");
        g.throughput(Throughput::Elements(grid.len()));
        g.bench_function(format!("{name}_point_by_point"), |b| {
            b.iter(|| black_box(point_count()))
        });
        g.bench_function(format!("{name}_columns"), |b| {
            b.iter(|| black_box(slab_count()))
        });
        g.bench_function(format!("{name}_summary"), |b| {
            b.iter(|| black_box(summary_count()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench, bench_statics, bench_constant_orientation);
criterion_main!(benches);
