//! The plain-lines observer of a study run ([`Progress`]): one line on
//! stderr at the start, one every [`LOG_INTERVAL`] and one at the end, for
//! cluster logs and notebooks. The counts it keeps ([`ProgressCounts`]) are
//! shared with the terminal bar of the `stewart` binary.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use super::runner::Progress;

/// How often [`LogProgress`] writes a line, for every front-end.
pub const LOG_INTERVAL: Duration = Duration::from_secs(30);

/// What an observer counts: units done of the total, pieces of work done,
/// the names of both and the time since the observer was made. Shared by
/// every observer, so their lines and bars agree.
pub struct ProgressCounts {
    t0: Instant,
    total: AtomicU64,
    done: AtomicU64,
    work: AtomicU64,
    labels: Mutex<(String, String)>,
}

impl Default for ProgressCounts {
    fn default() -> Self {
        Self::new()
    }
}

impl ProgressCounts {
    /// Nothing counted yet; the clock starts now.
    pub fn new() -> Self {
        Self {
            t0: Instant::now(),
            total: AtomicU64::new(0),
            done: AtomicU64::new(0),
            work: AtomicU64::new(0),
            labels: Mutex::new((String::new(), String::new())),
        }
    }

    /// The run starts ([`Progress::start`]).
    pub fn start(&self, unit: &str, work: &str, total: u64, done: u64) {
        self.total.store(total, Ordering::Relaxed);
        self.done.store(done, Ordering::Relaxed);
        if let Ok(mut l) = self.labels.lock() {
            *l = (unit.to_string(), work.to_string());
        }
    }

    /// `n` more pieces of work are done.
    pub fn add_work(&self, n: u64) {
        self.work.fetch_add(n, Ordering::Relaxed);
    }

    /// One more unit is done.
    pub fn add_unit(&self) {
        self.done.fetch_add(1, Ordering::Relaxed);
    }

    /// Units done and in the run.
    pub(crate) fn units(&self) -> (u64, u64) {
        (
            self.done.load(Ordering::Relaxed),
            self.total.load(Ordering::Relaxed),
        )
    }

    /// The name of a unit (`designs`).
    pub(crate) fn unit_name(&self) -> String {
        self.labels.lock().map(|l| l.0.clone()).unwrap_or_default()
    }

    /// The name of a piece of work (`points`).
    pub fn work_name(&self) -> String {
        self.labels.lock().map(|l| l.1.clone()).unwrap_or_default()
    }

    /// Milliseconds since counting started.
    pub fn elapsed_ms(&self) -> u64 {
        self.t0.elapsed().as_millis() as u64
    }

    /// Seconds since counting started (never 0).
    pub(crate) fn secs(&self) -> f64 {
        self.t0.elapsed().as_secs_f64().max(1e-9)
    }

    /// `1.23 M points/s` (or `k`/plain units for slower work).
    pub fn rate(&self) -> String {
        let r = self.work.load(Ordering::Relaxed) as f64 / self.secs();
        let work = self.work_name();
        if r >= 1e6 {
            format!("{:.2} M {work}/s", r / 1e6)
        } else if r >= 1e3 {
            format!("{:.1} k {work}/s", r / 1e3)
        } else {
            format!("{r:.0} {work}/s")
        }
    }
}

/// Plain lines on stderr, one at the start, one every `every` and one at
/// the end: `progress: 12/40 designs, 3.10 M points/s, 31 s elapsed, ETA 72 s`.
pub struct LogProgress {
    counts: ProgressCounts,
    every: Duration,
    last_ms: AtomicU64,
    status: Mutex<String>,
}

impl LogProgress {
    /// Lines every `every` ([`LOG_INTERVAL`] suits a cluster log).
    pub fn new(every: Duration) -> Self {
        Self {
            counts: ProgressCounts::new(),
            every,
            last_ms: AtomicU64::new(0),
            status: Mutex::new(String::new()),
        }
    }

    fn line(&self) {
        let c = &self.counts;
        let (done, total) = c.units();
        let unit = c.unit_name();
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
        let ms = self.counts.elapsed_ms();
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
        self.counts.add_work(n);
        self.maybe_line();
    }

    fn unit_done(&self) {
        self.counts.add_unit();
        self.maybe_line();
    }

    fn note(&self, message: &str) {
        eprintln!("note: {message}");
    }

    /// Kept for the next line; a status set during long work (a
    /// certification) also writes the line when its interval is up.
    fn status(&self, message: &str) {
        if let Ok(mut s) = self.status.lock() {
            *s = message.to_string();
        }
        self.maybe_line();
    }

    fn finish(&self) {
        self.line();
    }
}

impl Default for LogProgress {
    /// Lines every [`LOG_INTERVAL`].
    fn default() -> Self {
        Self::new(LOG_INTERVAL)
    }
}
