//! The progress bar on stderr: the `Monitor` the commands give the core.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use mbkf::experiment::run::Monitor;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A progress bar on stderr, shown once the work has taken a second
/// (indicatif hides it when stderr is not a terminal). Clones share the
/// bar; each clone reports the fraction of its own piece of the work.
#[derive(Clone)]
pub struct Progress {
    bar: ProgressBar,
    start: Instant,
    shown: Arc<AtomicBool>,
    /// Units of this piece (the bar counts pieces x UNITS).
    last: u64,
}

const UNITS: u64 = 1000;

impl Progress {
    /// A bar of `pieces` pieces of work, each reported by its own
    /// [`Progress::piece`].
    pub fn new(pieces: usize, prefix: &str) -> Self {
        let bar = ProgressBar::with_draw_target(
            Some(pieces as u64 * UNITS),
            ProgressDrawTarget::hidden(),
        );
        if let Ok(style) =
            ProgressStyle::with_template("{prefix} [{bar:40}] {percent:>3}% {elapsed} {msg}")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_prefix(prefix.to_string());
        Self {
            bar,
            start: Instant::now(),
            shown: Arc::new(AtomicBool::new(false)),
            last: 0,
        }
    }

    /// A monitor of one more piece of the work.
    pub fn piece(&self) -> Self {
        Self {
            last: 0,
            ..self.clone()
        }
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Monitor for Progress {
    fn progress(&mut self, fraction: f64, stage: &str) -> bool {
        let units = (fraction.clamp(0.0, 1.0) * UNITS as f64) as u64;
        if units > self.last {
            self.bar.inc(units - self.last);
            self.last = units;
        }
        if !self.shown.load(Ordering::Relaxed) && self.start.elapsed() > Duration::from_secs(1) {
            self.shown.store(true, Ordering::Relaxed);
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        self.bar.set_message(stage.to_string());
        true
    }

    fn now(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
}
