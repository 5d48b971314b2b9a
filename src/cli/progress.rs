//! Batch progress: a bar with rate and ETA on a terminal, and a plain line every few
//! seconds otherwise, so a batch scheduler's log shows a long run moving.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Progress of one batch of `total` trials, `skipped` of them already done (resumed).
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    total: usize,
    skipped: usize,
    done: AtomicUsize,
    started: Instant,
    every: Option<Duration>,
    last: Mutex<Instant>,
}

impl Progress {
    /// A bar on a terminal; otherwise a line every `every_s` seconds (0 = none).
    pub fn new(total: usize, skipped: usize, every_s: f64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let style = indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} trials  {per_sec}  ETA {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
            let bar = indicatif::ProgressBar::new(total as u64).with_style(style);
            bar.set_position(skipped as u64);
            bar.reset_eta();
            bar
        });
        let now = Instant::now();
        Progress {
            bar,
            total,
            skipped,
            done: AtomicUsize::new(skipped),
            started: now,
            every: (every_s > 0.0).then(|| Duration::from_secs_f64(every_s)),
            last: Mutex::new(now),
        }
    }

    /// One more trial done (called from the workers).
    pub fn tick(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(bar) = &self.bar {
            bar.inc(1);
            return;
        }
        let Some(every) = self.every else { return };
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        if last.elapsed() >= every {
            *last = Instant::now();
            eprintln!("{}", self.line(done));
        }
    }

    /// `done/total trials (p %), rate trials/s, ETA s` — the rate over this run's trials.
    fn line(&self, done: usize) -> String {
        let secs = self.started.elapsed().as_secs_f64();
        let rate = (done - self.skipped) as f64 / secs.max(1e-9);
        let eta = (self.total - done) as f64 / rate.max(1e-9);
        format!(
            "progress: {done}/{} trials ({:.1} %), {rate:.1} trials/s, ETA {eta:.0} s",
            self.total,
            100.0 * done as f64 / self.total.max(1) as f64
        )
    }

    /// Clears the bar (the tables follow on stdout).
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
