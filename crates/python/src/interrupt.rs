//! Ctrl-C during work that runs on Rust threads: the calling (main) thread waits without the
//! GIL and checks Python's signals every few milliseconds; on a signal it raises a stop flag
//! that every integration checks at each right-hand-side evaluation.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use poincare_model::ModelError;
use poincare_model::OdeSystem;
use pyo3::prelude::*;

use crate::errors::InternalError;

/// How often the waiting thread checks for signals.
const POLL: Duration = Duration::from_millis(10);

/// An ODE that fails as soon as `stop` is raised.
pub(crate) struct Stoppable<'a> {
    /// The system integrated.
    pub inner: &'a mut dyn OdeSystem,
    /// Raised by [`until_interrupted`] on Ctrl-C.
    pub stop: &'a AtomicBool,
}

impl OdeSystem for Stoppable<'_> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), ModelError> {
        if self.stop.load(Ordering::Relaxed) {
            return Err(ModelError::Output { what: "the run".into(), message: "interrupted".into() });
        }
        self.inner.rhs(t, x, dx)
    }
    fn jacobian(
        &mut self,
        t: f64,
        x: &[f64],
        dfdx: &mut [f64],
        dfdt: &mut [f64],
    ) -> Result<bool, ModelError> {
        self.inner.jacobian(t, x, dfdx, dfdt)
    }
    fn state_names(&self) -> Vec<String> {
        self.inner.state_names()
    }
}

/// Runs `work` on a helper thread (its parallel parts on the rayon pool) while this thread
/// waits without the GIL, checking Python's signals; a signal (Ctrl-C) raises `stop`, waits
/// for `work` to return and is raised instead of its result. A panic in `work` becomes
/// `poincare.InternalError`.
pub(crate) fn until_interrupted<T: Send>(
    py: Python<'_>,
    stop: &AtomicBool,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    let (result, signal) = py.detach(|| {
        std::thread::scope(|scope| {
            let (done, finished) = mpsc::channel::<()>();
            let handle = scope.spawn(move || {
                let r = work();
                let _ = done.send(());
                r
            });
            let mut signal = None;
            while let Err(mpsc::RecvTimeoutError::Timeout) = finished.recv_timeout(POLL) {
                if signal.is_none()
                    && let Err(e) = Python::attach(|py| py.check_signals())
                {
                    stop.store(true, Ordering::Relaxed);
                    signal = Some(e);
                }
            }
            (handle.join(), signal)
        })
    });
    if let Some(e) = signal {
        return Err(e);
    }
    result.map_err(|_| InternalError::new_err("internal error: the solver panicked"))
}
