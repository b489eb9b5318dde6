//! What a run reports to its caller and asks of it: progress and a clock.
//! The core has no clock of its own (it runs the same natively and in
//! WebAssembly): the CLI passes [`NativeClock`] or its progress bar, the
//! wasm layer a monitor over `performance.now()` and a JS callback.

/// What a run reports to its caller and asks of it: progress (return
/// false to cancel) and a wall clock (the core has none of its own, so it
/// runs the same natively and in WebAssembly).
pub trait Monitor {
    fn progress(&mut self, _fraction: f64, _stage: &str) -> bool {
        true
    }
    /// Seconds from any fixed origin.
    fn now(&self) -> f64;
}

/// A monitor that maps `[0, 1]` onto `[start, start + span]` of another
/// (to run several pieces under one progress bar).
pub struct Scaled<'a> {
    pub inner: &'a mut dyn Monitor,
    pub start: f64,
    pub span: f64,
}

impl Monitor for Scaled<'_> {
    fn progress(&mut self, fraction: f64, stage: &str) -> bool {
        self.inner
            .progress(self.start + self.span * fraction, stage)
    }

    fn now(&self) -> f64 {
        self.inner.now()
    }
}

/// A monitor with the native clock and no progress reports.
#[cfg(not(target_arch = "wasm32"))]
pub struct NativeClock(std::time::Instant);

#[cfg(not(target_arch = "wasm32"))]
impl Default for NativeClock {
    fn default() -> Self {
        Self(std::time::Instant::now())
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl Monitor for NativeClock {
    fn now(&self) -> f64 {
        self.0.elapsed().as_secs_f64()
    }
}
