//! `Timeline`: the schedule of pushes, holds and cooperation switches of one run.

use pyo3::prelude::*;
use pyo3::types::PyList;

use super::grips::{agent_index, vector3};
use crate::py::conv;
use crate::py::errors::invalid;
use crate::scene::Timeline;

/// The schedule of disturbances of one run (Section IV): pushes on an end-effector (Fig. 4),
/// holds (Fig. 5, 18-22 s) and cooperation switches (Fig. 5, 8 s and 26 s).
///
/// Intervals are half-open, ``[t0, t1)``, in seconds; end-effectors are 0 and 1 (the paper's
/// manipulators 1 and 2). ``push``, ``hold`` and ``cooperation`` return the timeline, so calls
/// chain: ``Timeline().push(1, 4.0, 5.0, [0, 10, 0]).cooperation(8.0, False)``.
///
/// Parameters
/// ----------
/// cooperation : bool, default True
///     Whether the DMP coupling is on before the first switch (on, as in the paper).
#[pyclass(module = "coopdmp._core", name = "Timeline")]
#[derive(Clone)]
pub struct PyTimeline {
    pub(super) inner: Timeline,
}

#[pymethods]
impl PyTimeline {
    /// An empty timeline; cooperation starts ``cooperation`` (on by default, as in the paper).
    #[new]
    #[pyo3(signature = (cooperation=true))]
    fn new(cooperation: bool) -> Self {
        PyTimeline {
            inner: Timeline::new(cooperation),
        }
    }

    /// Adds a constant push on an end-effector over ``[t0, t1)``. At rest it deflects the
    /// end-effector by ``K^-1 force`` (eq 11).
    ///
    /// Parameters
    /// ----------
    /// agent : int
    ///     The end-effector, >= 0 (0 and 1 in the paper's beam scene; one beyond the scene's is
    ///     refused by the scene).
    /// t0, t1 : float
    ///     Start and end of the push (s), finite, ``t0 <= t1``.
    /// force : array_like, shape (3,)
    ///     The force (N, world frame), finite.
    ///
    /// Returns
    /// -------
    /// Timeline
    ///     This timeline, for chained calls.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A negative or non-integer ``agent``, a non-finite time or ``t1 < t0``, a ``force``
    ///     of another shape or with a non-finite entry.
    fn push<'py>(
        mut slf: PyRefMut<'py, Self>,
        agent: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = crate::py::conv::real::t0)] t0: f64,
        #[pyo3(from_py_with = crate::py::conv::real::t1)] t1: f64,
        force: &Bound<'py, PyAny>,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let k = agent_index(agent)?;
        let f = vector3(force, "force")?;
        slf.inner.push(k, t0, t1, f)?;
        Ok(slf)
    }

    /// Holds an end-effector fixed where it is over ``[t0, t1)``, as a hand would; it is
    /// released at rest.
    ///
    /// Parameters
    /// ----------
    /// agent : int
    ///     The end-effector, >= 0.
    /// t0, t1 : float
    ///     Start and end of the hold (s), finite, ``t0 <= t1``.
    ///
    /// Returns
    /// -------
    /// Timeline
    ///     This timeline, for chained calls.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A negative or non-integer ``agent``, or a non-finite time or ``t1 < t0``.
    fn hold<'py>(
        mut slf: PyRefMut<'py, Self>,
        agent: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = crate::py::conv::real::t0)] t0: f64,
        #[pyo3(from_py_with = crate::py::conv::real::t1)] t1: f64,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let k = agent_index(agent)?;
        slf.inner.hold(k, t0, t1)?;
        Ok(slf)
    }

    /// Switches the DMP coupling (eqs 16-17) on or off from a time on.
    ///
    /// Parameters
    /// ----------
    /// t : float
    ///     Time of the switch (s), finite.
    /// on : bool
    ///     Whether cooperation is on from ``t``.
    ///
    /// Returns
    /// -------
    /// Timeline
    ///     This timeline, for chained calls.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A non-finite ``t``.
    fn cooperation(
        mut slf: PyRefMut<'_, Self>,
        #[pyo3(from_py_with = crate::py::conv::real::t)] t: f64,
        on: bool,
    ) -> PyResult<PyRefMut<'_, Self>> {
        slf.inner.cooperation(t, on)?;
        Ok(slf)
    }

    /// Whether cooperation is on at a time.
    ///
    /// Parameters
    /// ----------
    /// t : float
    ///     The time (s).
    ///
    /// Returns
    /// -------
    /// bool
    ///     The state of the last switch at or before ``t``, else ``initial_cooperation``.
    fn cooperation_on(&self, #[pyo3(from_py_with = crate::py::conv::real::t)] t: f64) -> bool {
        self.inner.cooperation_on(t)
    }

    /// Whether an end-effector is held at a time.
    ///
    /// Parameters
    /// ----------
    /// agent : int
    ///     The end-effector, >= 0.
    /// t : float
    ///     The time (s).
    ///
    /// Returns
    /// -------
    /// bool
    ///     True when ``t`` lies in one of its holds' ``[t0, t1)``.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A negative or non-integer ``agent``.
    fn is_held(
        &self,
        agent: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::py::conv::real::t)] t: f64,
    ) -> PyResult<bool> {
        Ok(self.inner.is_held(agent_index(agent)?, t))
    }

    /// The pushes as ``(agent, t0, t1, force)`` tuples (int, s, s, N as an array of shape (3,)),
    /// in insertion order.
    #[getter]
    fn pushes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for p in self.inner.pushes() {
            let force = conv::to_array1(py, p.force.as_slice());
            out.append((p.agent, p.t0, p.t1, force))?;
        }
        Ok(out)
    }

    /// The holds as ``(agent, t0, t1)`` tuples (int, s, s), in insertion order.
    #[getter]
    fn holds(&self) -> Vec<(usize, f64, f64)> {
        self.inner
            .holds()
            .iter()
            .map(|h| (h.agent, h.t0, h.t1))
            .collect()
    }

    /// Whether cooperation is on before the first switch (the constructor's ``cooperation``).
    #[getter]
    fn initial_cooperation(&self) -> bool {
        self.inner.initial_cooperation()
    }

    /// Cooperation switches ``(t, on)`` (s, bool), sorted by time.
    #[getter]
    fn switches(&self) -> Vec<(f64, bool)> {
        self.inner.switches().to_vec()
    }

    fn __repr__(&self) -> String {
        format!(
            "Timeline(pushes={}, holds={}, switches={})",
            self.inner.pushes().len(),
            self.inner.holds().len(),
            self.inner.switches().len()
        )
    }
}

/// The `timeline` argument: a `Timeline` (copied) or None (nothing happens).
pub(super) fn timeline_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Timeline> {
    match obj {
        None => Ok(Timeline::default()),
        Some(t) => {
            let t = t
                .cast::<PyTimeline>()
                .map_err(|_| invalid("timeline", "a coopdmp.Timeline or None", conv::repr(t)))?;
            Ok(conv::borrow(t, "timeline")?.inner.clone())
        }
    }
}
