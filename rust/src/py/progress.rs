//! Progress of long calls through `coopdmp.progress`: the Python side formats the log records
//! and the bar, the Rust side only counts finished items in an atomic that the calling thread
//! reads while the work runs elsewhere ([`super::interrupt::supervised`]).

use super::conv::type_name;
use super::errors::invalid;
use pyo3::prelude::*;
use pyo3::types::PyBool;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The `progress` argument checked: None (as False), a bool or a callable.
pub fn argument<'py>(
    py: Python<'py>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    match progress {
        None => Ok(PyBool::new(py, false).to_owned().into_any()),
        Some(p) if p.is_instance_of::<PyBool>() || p.is_callable() => Ok(p.clone()),
        Some(p) => Err(invalid(
            "progress",
            "a bool or a callable progress(done, total)",
            type_name(p),
        )),
    }
}

/// `coopdmp.progress.reporter(progress, what, total)`: None when nothing is to be reported.
/// `progress` must be None, a bool or a callable.
pub fn reporter<'py>(
    py: Python<'py>,
    progress: Option<&Bound<'py, PyAny>>,
    what: &str,
    total: usize,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let arg = argument(py, progress)?;
    let rep = py
        .import("coopdmp.progress")?
        .call_method1("reporter", (arg, what, total))?;
    Ok((!rep.is_none()).then_some(rep))
}

/// Runs `work` on a worker thread ([`super::interrupt::supervised`]: Ctrl-C is seen within
/// 20 ms and raised once the work has ended), telling `reporter` the count in `done` whenever it
/// has changed (looked at every 20 ms, and once more after a successful run), then closing it.
pub fn supervised_reporting<'py, T: Send>(
    py: Python<'py>,
    reporter: &Bound<'py, PyAny>,
    done: &AtomicUsize,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    let stop = AtomicBool::new(false);
    let mut told = 0;
    // Only changes: the reporter logs every call that reaches the total.
    let mut tell = || -> PyResult<()> {
        let now = done.load(Ordering::Relaxed);
        if now != told {
            told = now;
            reporter.call_method1("update", (now,))?;
        }
        Ok(())
    };
    let result = super::interrupt::supervised(py, &stop, &mut tell, work);
    let ended = match &result {
        Ok(_) => tell(),
        Err(_) => Ok(()),
    };
    reporter.call_method0("close")?;
    ended?;
    result
}
