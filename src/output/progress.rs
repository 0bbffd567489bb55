//! Two observers of a study run ([`Progress`]): a terminal bar (indicatif)
//! and plain log lines for cluster logs. Both write to stderr only.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::study::runner::Progress;

/// Counts shared by both observers.
struct Counts {
    t0: Instant,
    total: AtomicU64,
    done: AtomicU64,
    work: AtomicU64,
    labels: Mutex<(String, String)>,
}

impl Counts {
    fn new() -> Self {
        Self {
            t0: Instant::now(),
            total: AtomicU64::new(0),
            done: AtomicU64::new(0),
            work: AtomicU64::new(0),
            labels: Mutex::new((String::new(), String::new())),
        }
    }

    fn start(&self, unit: &str, work: &str, total: u64, done: u64) {
        self.total.store(total, Ordering::Relaxed);
        self.done.store(done, Ordering::Relaxed);
        if let Ok(mut l) = self.labels.lock() {
            *l = (unit.to_string(), work.to_string());
        }
    }

    fn secs(&self) -> f64 {
        self.t0.elapsed().as_secs_f64().max(1e-9)
    }

    /// `1.23 M points/s` (or `k`/plain units for slower work).
    fn rate(&self) -> String {
        let r = self.work.load(Ordering::Relaxed) as f64 / self.secs();
        let work = self.labels.lock().map(|l| l.1.clone()).unwrap_or_default();
        if r >= 1e6 {
            format!("{:.2} M {work}/s", r / 1e6)
        } else if r >= 1e3 {
            format!("{:.1} k {work}/s", r / 1e3)
        } else {
            format!("{r:.0} {work}/s")
        }
    }
}

/// A bar on stderr: units done of the total, work rate and ETA.
pub struct BarProgress {
    bar: indicatif::ProgressBar,
    counts: Counts,
    last_ms: AtomicU64,
    /// The bar counts work (evaluations), not units.
    by_work: std::sync::atomic::AtomicBool,
}

impl BarProgress {
    /// A bar (drawn only where stderr is a terminal).
    pub fn new() -> Self {
        Self {
            bar: indicatif::ProgressBar::new(0),
            counts: Counts::new(),
            last_ms: AtomicU64::new(0),
            by_work: std::sync::atomic::AtomicBool::new(false),
        }
    }
}

impl BarProgress {
    /// A bar drawn on stderr even when it is not a terminal (`--progress
    /// bar` into a log file): plain carriage returns and ANSI line clears.
    pub fn forced() -> Self {
        let b = Self::new();
        b.bar
            .set_draw_target(indicatif::ProgressDrawTarget::term_like_with_hz(
                Box::new(StderrTerm),
                5,
            ));
        b
    }
}

/// Standard error as indicatif's terminal, whatever it is connected to.
#[derive(Debug)]
struct StderrTerm;

impl StderrTerm {
    /// Moves the cursor `n` cells (`dir`: A up, B down, C right, D left).
    fn cursor(&self, n: usize, dir: char) -> std::io::Result<()> {
        use indicatif::TermLike;
        if n == 0 {
            return Ok(());
        }
        self.write_str(&format!("\x1b[{n}{dir}"))
    }
}

impl indicatif::TermLike for StderrTerm {
    fn width(&self) -> u16 {
        120
    }
    fn move_cursor_up(&self, n: usize) -> std::io::Result<()> {
        self.cursor(n, 'A')
    }
    fn move_cursor_down(&self, n: usize) -> std::io::Result<()> {
        self.cursor(n, 'B')
    }
    fn move_cursor_right(&self, n: usize) -> std::io::Result<()> {
        self.cursor(n, 'C')
    }
    fn move_cursor_left(&self, n: usize) -> std::io::Result<()> {
        self.cursor(n, 'D')
    }
    fn write_line(&self, s: &str) -> std::io::Result<()> {
        self.write_str(&format!("{s}\n"))
    }
    fn write_str(&self, s: &str) -> std::io::Result<()> {
        use std::io::Write;
        std::io::stderr().write_all(s.as_bytes())
    }
    fn clear_line(&self) -> std::io::Result<()> {
        self.write_str("\r\x1b[2K")
    }
    fn flush(&self) -> std::io::Result<()> {
        use std::io::Write;
        std::io::stderr().flush()
    }
}

impl Default for BarProgress {
    fn default() -> Self {
        Self::new()
    }
}

impl Progress for BarProgress {
    fn start(&self, unit: &str, work: &str, total: u64, done: u64) {
        self.counts.start(unit, work, total, done);
        let template = format!("{{bar:40}} {{pos}}/{{len}} {unit} {{msg}} ETA {{eta}} {{prefix}}");
        if let Ok(st) = indicatif::ProgressStyle::with_template(&template) {
            self.bar.set_style(st);
        }
        self.bar.set_length(total);
        self.bar.set_position(done);
    }

    fn work(&self, n: u64) {
        self.counts.work.fetch_add(n, Ordering::Relaxed);
        if self.by_work.load(Ordering::Relaxed) {
            self.bar.inc(n);
        }
        let ms = self.counts.t0.elapsed().as_millis() as u64;
        let last = self.last_ms.load(Ordering::Relaxed);
        if ms >= last + 200
            && self
                .last_ms
                .compare_exchange(last, ms, Ordering::Relaxed, Ordering::Relaxed)
                .is_ok()
        {
            self.bar.set_message(self.counts.rate());
        }
    }

    fn unit_done(&self) {
        self.counts.done.fetch_add(1, Ordering::Relaxed);
        if !self.by_work.load(Ordering::Relaxed) {
            self.bar.inc(1);
        }
    }

    fn note(&self, message: &str) {
        self.bar.suspend(|| eprintln!("note: {message}"));
    }

    fn work_total(&self, total: u64, done: u64) {
        self.by_work.store(true, Ordering::Relaxed);
        let work = self
            .counts
            .labels
            .lock()
            .map(|l| l.1.clone())
            .unwrap_or_default();
        let template = format!("{{bar:40}} {{pos}}/{{len}} {work} {{msg}} ETA {{eta}} {{prefix}}");
        if let Ok(st) = indicatif::ProgressStyle::with_template(&template) {
            self.bar.set_style(st);
        }
        self.bar.set_length(total);
        self.bar.set_position(done);
    }

    fn status(&self, message: &str) {
        self.bar.set_prefix(message.to_string());
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// Plain lines on stderr, one at the start, one every `every` and one at
/// the end: `progress: 12/40 designs, 3.10 M points/s, 31 s elapsed, ETA 72 s`.
pub struct LogProgress {
    counts: Counts,
    every: Duration,
    last_ms: AtomicU64,
    status: Mutex<String>,
}

impl LogProgress {
    /// Lines every `every` (30 s suits a cluster log).
    pub fn new(every: Duration) -> Self {
        Self {
            counts: Counts::new(),
            every,
            last_ms: AtomicU64::new(0),
            status: Mutex::new(String::new()),
        }
    }

    fn line(&self) {
        let c = &self.counts;
        let (done, total) = (
            c.done.load(Ordering::Relaxed),
            c.total.load(Ordering::Relaxed),
        );
        let unit = c.labels.lock().map(|l| l.0.clone()).unwrap_or_default();
        let secs = c.secs();
        let eta = if done > 0 {
            format!(
                "{:.0} s",
                secs / done as f64 * total.saturating_sub(done) as f64
            )
        } else {
            "unknown".into()
        };
        let status = self
            .status
            .lock()
            .map(|s| {
                if s.is_empty() {
                    String::new()
                } else {
                    format!(", {s}")
                }
            })
            .unwrap_or_default();
        eprintln!(
            "progress: {done}/{total} {unit}, {}, {secs:.0} s elapsed, ETA {eta}{status}",
            c.rate()
        );
    }

    fn maybe_line(&self) {
        let ms = self.counts.t0.elapsed().as_millis() as u64;
        let last = self.last_ms.load(Ordering::Relaxed);
        if ms >= last + self.every.as_millis() as u64
            && self
                .last_ms
                .compare_exchange(last, ms, Ordering::Relaxed, Ordering::Relaxed)
                .is_ok()
        {
            self.line();
        }
    }
}

impl Progress for LogProgress {
    fn start(&self, unit: &str, work: &str, total: u64, done: u64) {
        self.counts.start(unit, work, total, done);
        self.line();
    }

    fn work(&self, n: u64) {
        self.counts.work.fetch_add(n, Ordering::Relaxed);
        self.maybe_line();
    }

    fn unit_done(&self) {
        self.counts.done.fetch_add(1, Ordering::Relaxed);
        self.maybe_line();
    }

    fn note(&self, message: &str) {
        eprintln!("note: {message}");
    }

    fn status(&self, message: &str) {
        if let Ok(mut s) = self.status.lock() {
            *s = message.to_string();
        }
    }

    fn finish(&self) {
        self.line();
    }
}
