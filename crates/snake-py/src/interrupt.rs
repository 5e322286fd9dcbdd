//! Ctrl-C and progress reports for Rust code that runs with the GIL released.
//!
//! Python runs its signal handlers only on the main thread and only when asked. A long
//! computation polls a [`Watch`] now and then (the core's `Observer::progress`, a rollout's
//! recorder): about every 100 ms of wall time it takes the GIL, runs the handlers (Ctrl-C raises
//! `KeyboardInterrupt` there) and calls the progress callback; an exception from either stops
//! the computation and is re-raised by the binding. Runs on worker threads (batches) watch a
//! shared stop flag instead, which the waiting main thread sets.

use core::ops::ControlFlow;
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Wall time between two looks at the signals (Ctrl-C stops a run within about this).
pub(crate) const POLL_INTERVAL: Duration = Duration::from_millis(100);

/// Calls between two looks at the clock.
const CALLS_PER_CLOCK: u32 = 64;

/// See the module documentation.
pub(crate) struct Watch<'a> {
    calls: u32,
    last: Instant,
    progress: Option<(&'a Py<PyAny>, f64)>,
    stop: Option<&'a AtomicBool>,
    interrupt: Option<PyErr>,
}

impl<'a> Watch<'a> {
    /// A watch for Ctrl-C only.
    pub(crate) fn new() -> Self {
        Self {
            calls: 0,
            last: Instant::now(),
            progress: None,
            stop: None,
            interrupt: None,
        }
    }

    /// A watch that also calls `callback(time, total)` every [`POLL_INTERVAL`].
    pub(crate) fn with_progress(callback: Option<&'a Py<PyAny>>, total: f64) -> Self {
        Self {
            progress: callback.map(|c| (c, total)),
            ..Self::new()
        }
    }

    /// A watch for a worker thread: it stops when `stop` is set.
    pub(crate) fn on_worker(stop: &'a AtomicBool) -> Self {
        Self {
            stop: Some(stop),
            ..Self::new()
        }
    }

    /// Whether to go on, with no time to report.
    pub(crate) fn poll(&mut self) -> ControlFlow<()> {
        self.poll_at(f64::NAN)
    }

    /// Whether to go on; `time` (s) is what the progress callback is told.
    pub(crate) fn poll_at(&mut self, time: f64) -> ControlFlow<()> {
        if let Some(stop) = self.stop {
            return if stop.load(Ordering::Relaxed) {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            };
        }
        self.calls = self.calls.wrapping_add(1);
        if !self.calls.is_multiple_of(CALLS_PER_CLOCK) || self.last.elapsed() < POLL_INTERVAL {
            return ControlFlow::Continue(());
        }
        self.last = Instant::now();
        let progress = self.progress;
        let checked = Python::attach(|py| {
            py.check_signals()?;
            if let Some((callback, total)) = progress
                && time.is_finite()
            {
                callback.call1(py, (time, total))?;
            }
            Ok::<_, PyErr>(())
        });
        match checked {
            Ok(()) => ControlFlow::Continue(()),
            Err(error) => {
                self.interrupt = Some(error);
                ControlFlow::Break(())
            }
        }
    }

    /// The exception that stopped the computation (Ctrl-C's `KeyboardInterrupt`, or one raised
    /// by the progress callback), if one did.
    pub(crate) fn take_interrupt(&mut self) -> Option<PyErr> {
        self.interrupt.take()
    }
}
