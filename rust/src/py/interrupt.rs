//! Long work that Ctrl-C can stop: run it in chunks with the GIL released and check for
//! signals between them, each chunk sized to take about [`CHUNK_SECONDS`].
//!
//! Python runs signal handlers (KeyboardInterrupt for SIGINT) only when the main thread holds
//! the GIL and asks; a single Rust call of minutes would otherwise deliver Ctrl-C at its end. The
//! chunking changes no result: the work is sequential and each chunk continues where the last
//! stopped, so the bits are those of one call.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Target wall time of one chunk (s): a signal arrives within about this long (checked after
/// every chunk; the bound is 100 ms).
pub const CHUNK_SECONDS: f64 = 0.02;

/// Runs `work(done, n)` for chunks of `n` steps, `done` of them done before, until `total` steps
/// are done (at least one call, with `n = 0` when `total` is 0; `done = 0` marks the first), the
/// GIL released during each chunk and `check_signals` between them. Returns the core's result (an error stops at once), or the signal's exception (e.g.
/// KeyboardInterrupt) if one arrived; the object then stays where the last chunk left it.
pub fn chunked<F>(py: Python<'_>, total: usize, mut work: F) -> PyResult<crate::Result<()>>
where
    F: FnMut(usize, usize) -> crate::Result<()> + Send,
{
    let target = Duration::from_secs_f64(CHUNK_SECONDS);
    let mut done = 0usize;
    // Start small: one step may take a long time (many substeps, a large team).
    let mut n = total.min(16);
    loop {
        let start = Instant::now();
        let result = py.detach(|| work(done, n));
        if result.is_err() {
            return Ok(result);
        }
        done += n;
        if done >= total {
            return Ok(Ok(()));
        }
        py.check_signals()?;
        // Resize towards the target time; at most 4x growth per chunk, so a slow step (a large
        // team) cannot make one chunk overshoot by much.
        let took = start.elapsed().as_secs_f64().max(1e-6);
        let scale = (target.as_secs_f64() / took).clamp(0.25, 4.0);
        let next = ((n as f64) * scale) as usize;
        n = next.clamp(1, total - done);
    }
}

/// How often [`supervised`] looks for signals while its work runs: within the 100 ms bound.
const SIGNAL_CHECK: Duration = Duration::from_millis(20);

/// Runs `work` on a scoped thread while this thread, the GIL released in between, looks for
/// signals every [`SIGNAL_CHECK`] and calls `poll` after each look (a progress report; its
/// first error is kept and returned once the work has finished, never cutting it short). On a
/// signal (Ctrl-C) `stop` is set, for the work to end at its next look at it, and the signal's
/// exception (KeyboardInterrupt) is returned once it has ended; otherwise the work's result.
pub fn supervised<T: Send>(
    py: Python<'_>,
    stop: &AtomicBool,
    mut poll: impl FnMut() -> PyResult<()>,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    let (mut signal, mut poll_error) = (None, None);
    let out = std::thread::scope(|scope| {
        let handle = scope.spawn(work);
        while !handle.is_finished() {
            py.detach(|| {
                let until = Instant::now() + SIGNAL_CHECK;
                while !handle.is_finished() && Instant::now() < until {
                    std::thread::sleep(Duration::from_millis(2));
                }
            });
            if signal.is_none() {
                if let Err(e) = py.check_signals() {
                    stop.store(true, Ordering::Relaxed);
                    signal = Some(e);
                }
            }
            if poll_error.is_none() {
                poll_error = poll().err();
            }
        }
        handle.join()
    });
    let out = out.map_err(|_| PyRuntimeError::new_err("the worker thread panicked"))?;
    match (signal, poll_error) {
        (Some(e), _) | (None, Some(e)) => Err(e),
        (None, None) => Ok(out),
    }
}

/// [`supervised`] for work that looks at its stop flag through [`crate::cancel::check`] (an
/// equilibrium search): the flag is installed for the worker thread.
pub fn cancellable<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    supervised(
        py,
        &stop,
        || Ok(()),
        move || crate::cancel::with_stop(flag, work),
    )
}
