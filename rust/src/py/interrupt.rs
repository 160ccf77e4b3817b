//! Long work that Ctrl-C can stop: run it in chunks with the GIL released and check for
//! signals between them, each chunk sized to take about [`CHUNK_SECONDS`].
//!
//! Python runs signal handlers (KeyboardInterrupt for SIGINT) only when the main thread holds
//! the GIL and asks; a single Rust call of minutes would otherwise deliver Ctrl-C at its end. The
//! chunking changes no result: the work is sequential and each chunk continues where the last
//! stopped, so the bits are those of one call.

use pyo3::prelude::*;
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

/// How often [`cancellable`] looks for signals while its work runs: within the 100 ms bound.
const SIGNAL_CHECK: Duration = Duration::from_millis(20);

/// Runs `work` on a scoped thread with a stop flag installed ([`crate::cancel`]) while this
/// thread, the GIL released in between, looks for signals every [`SIGNAL_CHECK`]. On a signal
/// (Ctrl-C) the flag is set, the work ends at its next check (`Error::Interrupted`, which is
/// dropped) and the signal's exception (KeyboardInterrupt) is returned; otherwise the work's
/// own result. For work that cannot be chunked from outside, such as an equilibrium search.
pub fn cancellable<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let mut signal = None;
    let out = std::thread::scope(|scope| {
        let flag = stop.clone();
        let handle = scope.spawn(move || crate::cancel::with_stop(flag, work));
        while !handle.is_finished() {
            py.detach(|| {
                let until = Instant::now() + SIGNAL_CHECK;
                while !handle.is_finished() && Instant::now() < until {
                    std::thread::sleep(Duration::from_millis(2));
                }
            });
            if signal.is_none() {
                if let Err(e) = py.check_signals() {
                    stop.store(true, std::sync::atomic::Ordering::Relaxed);
                    signal = Some(e);
                }
            }
        }
        handle.join()
    });
    if let Some(e) = signal {
        return Err(e);
    }
    out.map_err(|_| pyo3::exceptions::PyRuntimeError::new_err("the worker thread panicked"))
}
