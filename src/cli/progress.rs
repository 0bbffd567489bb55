//! The terminal bar of a study run ([`Progress`], indicatif): units done of
//! the total, the work rate and the ETA, on stderr.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use stewart::study::progress::ProgressCounts;
use stewart::Progress;

/// A bar on stderr: units done of the total, work rate and ETA.
pub struct BarProgress {
    bar: indicatif::ProgressBar,
    counts: ProgressCounts,
    last_ms: AtomicU64,
    /// The bar counts work (evaluations), not units.
    by_work: AtomicBool,
}

impl BarProgress {
    /// A bar (drawn only where stderr is a terminal).
    pub fn new() -> Self {
        Self {
            bar: indicatif::ProgressBar::new(0),
            counts: ProgressCounts::new(),
            last_ms: AtomicU64::new(0),
            by_work: AtomicBool::new(false),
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
        self.counts.add_work(n);
        if self.by_work.load(Ordering::Relaxed) {
            self.bar.inc(n);
        }
        let ms = self.counts.elapsed_ms();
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
        self.counts.add_unit();
        if !self.by_work.load(Ordering::Relaxed) {
            self.bar.inc(1);
        }
    }

    fn note(&self, message: &str) {
        self.bar.suspend(|| eprintln!("note: {message}"));
    }

    fn work_total(&self, total: u64, done: u64) {
        self.by_work.store(true, Ordering::Relaxed);
        let work = self.counts.work_name();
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
