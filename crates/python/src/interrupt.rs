//! Ctrl-C during work that runs on Rust threads: the calling (main) thread waits without the
//! GIL and checks Python's signals every few milliseconds; on a signal it raises a stop flag
//! that every integration checks at each right-hand-side evaluation
//! ([`poincare_jit::Interruptible`]) and a sweep before each case: an open-loop sweep in
//! [`poincare_jit::sweep_with`], a closed-loop sweep before each case designs its law and again
//! before it compiles the loop (a case not started reports `ModelError::Interrupted`, as in
//! `sweep_with`).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use pyo3::prelude::*;

use crate::errors::InternalError;

/// How often the waiting thread checks for signals.
const POLL: Duration = Duration::from_millis(10);

/// The cancellation check of [`poincare_jit::sweep_with`] and [`poincare_jit::Interruptible`]:
/// whether [`until_interrupted`] has raised `stop`.
pub(crate) fn raised(stop: &AtomicBool) -> impl Fn() -> bool + Sync + '_ {
    move || stop.load(Ordering::Relaxed)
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
