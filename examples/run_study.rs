//! Runs a workspace study from Rust with a progress observer of our own,
//! then reads the table back and prints the best design.
//!
//! ```sh
//! cargo run --release --example run_study [OUT_DIR]
//! ```

use std::sync::atomic::{AtomicU64, Ordering};

use polars::prelude::*;
use stewart::study::runner::{run_study, Progress, RunOptions};
use stewart::study::Study;

/// A sweep of the Table 1 design's platform radius and joint spacing.
const STUDY: &str = "schema: 1
name: example_sweep
kind: workspace
design:
  preset: table1
sweep:
  product:
    r2: [20, 25, 30]
    phi_deg: [20, 30, 40]
workspace:
  grid_step: 3.0
  theta_max_deg: 10
output:
  pictures: false
";

/// Prints a line per finished design and counts the grid points.
#[derive(Default)]
struct Lines {
    designs: AtomicU64,
    points: AtomicU64,
}

impl Progress for Lines {
    fn start(&self, unit: &str, _work: &str, total: u64, done: u64) {
        eprintln!("starting: {total} {unit}, {done} already done");
    }
    fn work(&self, n: u64) {
        self.points.fetch_add(n, Ordering::Relaxed);
    }
    fn unit_done(&self) {
        let n = self.designs.fetch_add(1, Ordering::Relaxed) + 1;
        eprintln!(
            "design {n} done ({} points so far)",
            self.points.load(Ordering::Relaxed)
        );
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "results/example_sweep".into());
    let study = Study::from_yaml(STUDY)?;
    let opts = RunOptions {
        out: Some(out.into()),
        ..RunOptions::default()
    };
    let report = run_study(&study, &opts, &Lines::default())?;
    println!(
        "{} designs in {:.2} s into {}",
        report.units,
        report.elapsed_s,
        report.dir.display()
    );
    let df =
        ParquetReader::new(std::fs::File::open(report.dir.join("designs.parquet"))?).finish()?;
    let best = df.sort(
        ["volume"],
        SortMultipleOptions::default().with_order_descending(true),
    )?;
    println!(
        "{}",
        best.select(["design_id", "r2", "phi_deg", "volume"])?
            .head(Some(3))
    );
    Ok(())
}
