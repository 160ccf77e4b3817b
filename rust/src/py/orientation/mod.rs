//! `QuaternionDMP`, `PeriodicQuaternionDMP`, `PoseDMP`, `quat_from_matrix`, `matrix_from_quat`:
//! conversion around [`crate::orientation`], no math. Quaternions are (w, x, y, z) everywhere.
//!
//! This file holds what the classes share: reading orientation arguments and demonstrations,
//! turning reports and records into Python, and the methods both orientation DMP classes have
//! (`orientation_pymethods!`).

use super::conv;
use super::errors::invalid;
use crate::dmp::Transformation;
use crate::orientation::{unit, OrientationDemo, OrientationFitReport, OrientationRollout};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

/// A float64 1-D numpy array handed back.
pub(super) type Array<'py> = Bound<'py, PyArray1<f64>>;
/// One demonstration's name prefix and its `(t, q)` Python objects.
pub(super) type DemoArgs<'py> = (String, Bound<'py, PyAny>, Bound<'py, PyAny>);

/// A float64 numpy array of `shape` taking ownership of `v` (C order).
pub(super) fn to_array<'py>(
    py: Python<'py>,
    v: Vec<f64>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, v)
        .reshape(shape.to_vec())?
        .into_any())
}

/// One unit quaternion argument (4,), normalised within the tolerance.
pub(super) fn quat_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 4]> {
    let v = conv::vector(obj, name, 4)?;
    Ok(unit(name, &v)?)
}

pub(super) fn opt_quat(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<Vec<f64>>> {
    obj.map(|o| quat_arg(o, name).map(|q| q.to_vec()))
        .transpose()
}

/// True for a list or tuple whose first item is itself a sequence or array (several
/// demonstrations), false for one time vector.
pub(super) fn several(t: &Bound<'_, PyAny>) -> PyResult<bool> {
    if !(t.is_instance_of::<PyList>() || t.is_instance_of::<PyTuple>()) {
        return Ok(false);
    }
    Ok(t.try_iter()?.next().transpose()?.is_some_and(|first| {
        !first.is_instance_of::<pyo3::types::PyFloat>()
            && !first.is_instance_of::<pyo3::types::PyInt>()
    }))
}

/// Each demonstration's `(t, q)` pair of Python objects (one, or lists of as many).
pub(super) fn pairs<'py>(
    t: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    qname: &str,
) -> PyResult<Vec<DemoArgs<'py>>> {
    if !several(t)? {
        return Ok(vec![(String::new(), t.clone(), q.clone())]);
    }
    let ts: Vec<Bound<'py, PyAny>> = t.try_iter()?.collect::<PyResult<_>>()?;
    let qs: Vec<Bound<'py, PyAny>> = q
        .try_iter()
        .map_err(|_| {
            invalid(
                qname,
                format!("a list of {} arrays (one per demonstration)", ts.len()),
                conv::type_name(q),
            )
        })?
        .collect::<PyResult<_>>()?;
    if qs.len() != ts.len() {
        return Err(invalid(
            qname,
            format!("a list of {} arrays (one per demonstration)", ts.len()),
            format!("{} items", qs.len()),
        ));
    }
    Ok(ts
        .into_iter()
        .zip(qs)
        .enumerate()
        .map(|(j, (t, q))| (format!("demos[{j}]."), t, q))
        .collect())
}

/// One orientation demonstration: times (T,) and quaternions (T, 4) or matrices (T, 3, 3).
pub(super) fn orientation_demo(
    prefix: &str,
    t: &Bound<'_, PyAny>,
    q: &Bound<'_, PyAny>,
) -> PyResult<OrientationDemo> {
    let tname = format!("{prefix}t");
    let qname = format!("{prefix}q");
    let tv = conv::any_vector(t, &tname)?;
    let (qv, shape) = conv::array(q, &qname)?;
    let rows =
        match shape.as_slice() {
            [r, 4] | [r, 3, 3] => *r,
            _ => return Err(invalid(
                &qname,
                "quaternions of shape (T, 4) (w, x, y, z) or rotation matrices of shape (T, 3, 3)",
                format!("shape {}", conv::shape_str(&shape)),
            )),
        };
    if rows != tv.len() {
        return Err(invalid(
            &tname,
            format!("length {rows} (one time per orientation of {qname})"),
            format!("length {}", tv.len()),
        ));
    }
    let name = prefix.trim_end_matches('.');
    let name = if name.is_empty() { "demo" } else { name };
    Ok(if shape.len() == 2 {
        OrientationDemo::from_quaternions(name, &tv, &qv)?
    } else {
        OrientationDemo::from_matrices(name, &tv, &qv)?
    })
}

pub(super) fn orientation_demos(
    t: &Bound<'_, PyAny>,
    q: &Bound<'_, PyAny>,
) -> PyResult<Vec<OrientationDemo>> {
    pairs(t, q, "q")?
        .iter()
        .map(|(p, t, q)| orientation_demo(p, t, q))
        .collect()
}

pub(super) fn orientation_report<'py>(
    py: Python<'py>,
    r: &OrientationFitReport,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("n_samples", r.n_samples)?;
    d.set_item("forcing_rms", conv::to_array1(py, &r.forcing_rms))?;
    d.set_item("replay_error", conv::to_array1(py, &r.replay_error))?;
    d.set_item("flips", r.flips.clone())?;
    Ok(d)
}

pub(super) fn orientation_rollout_dict<'py>(
    py: Python<'py>,
    r: OrientationRollout,
) -> PyResult<Bound<'py, PyDict>> {
    let rows = r.len();
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_vec(py, r.t))?;
    d.set_item("q", to_array(py, r.q, &[rows, 4])?)?;
    d.set_item("omega", to_array(py, r.omega, &[rows, 3])?)?;
    d.set_item("domega", to_array(py, r.domega, &[rows, 3])?)?;
    d.set_item("phase", PyArray1::from_vec(py, r.phase))?;
    Ok(d)
}

/// A failed rollout: the core error with the rows up to it as its ``record`` attribute.
pub(super) fn with_record<'py>(
    py: Python<'py>,
    result: crate::Result<()>,
    record: Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    match result {
        Ok(()) => Ok(record),
        Err(e) => {
            let err: PyErr = e.into();
            let _ = err.value(py).setattr("record", record);
            Err(err)
        }
    }
}

pub(super) fn transformation(alpha: f64, beta: Option<f64>, tau: Option<f64>) -> Transformation {
    Transformation {
        alpha,
        beta: beta.unwrap_or(alpha / 4.0),
        tau: tau.unwrap_or(1.0),
    }
}

/// The `#[pymethods]` block of an orientation DMP class: its own methods plus those shared by
/// both (the core type is `OrientationDmp<S>` for both, so one body serves both).
macro_rules! orientation_pymethods {
    ($ty:ident, { $($own:tt)* }) => {
        #[pymethods]
        impl $ty {
        $($own)*

    /// Advance by one step.
    ///
    /// Parameters
    /// ----------
    /// dt : float, default 0.001
    ///     Step (s), finite and > 0.
    /// measured : array_like, shape (4,), optional
    ///     The measured orientation q~ (w, x, y, z) of the feedback.
    ///
    /// Returns
    /// -------
    /// q : ndarray, shape (4,)
    ///     Orientation after the step (w, x, y, z).
    /// omega : ndarray, shape (3,)
    ///     Angular velocity (rad/s, world frame).
    /// domega : ndarray, shape (3,)
    ///     Angular acceleration (rad/s^2).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A bad ``dt`` or ``measured``.
    /// DivergenceError
    ///     The state left ``MAX_STATE`` or became non-finite.
    #[pyo3(signature = (dt=0.001, measured=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
        measured: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Array<'py>, Array<'py>, Array<'py>)> {
        let m = measured
            .map(|m| conv::vector(m, "measured", 4))
            .transpose()?;
        self.inner.step(dt, m.as_deref())?;
        Ok((
            conv::to_array1(py, self.inner.orientation()),
            conv::to_array1(py, self.inner.angular_velocity()),
            conv::to_array1(py, self.inner.angular_acceleration()),
        ))
    }

    /// Run open loop from the current state, with the GIL released (Ctrl-C stops it).
    ///
    /// Parameters
    /// ----------
    /// dt : float, default 0.001
    ///     Step (s), finite and > 0.
    /// n_steps : int, optional
    ///     Steps to run; not with ``duration``.
    /// duration : float, optional
    ///     Seconds to run, rounded to whole steps; with neither, the learned movement's duration
    ///     (discrete) or period (periodic).
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``t`` (T,), ``q`` (T, 4), ``omega`` (T, 3), ``domega`` (T, 3), ``phase`` (T,); the
    ///     current state first, ``T = n_steps + 1``.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A bad argument, or a record over ``MAX_RECORD_VALUES``.
    /// DivergenceError
    ///     The DMP diverged; its ``record`` holds the rows up to it.
    #[pyo3(signature = (dt=0.001, n_steps=None, duration=None))]
    fn rollout<'py>(
        &mut self,
        py: Python<'py>,
        #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
        n_steps: Option<&Bound<'py, PyAny>>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::duration)] duration: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        crate::integrate::check_dt(dt)?;
        let n_steps = conv::opt_count(n_steps, "n_steps", "count")?;
        let steps = conv::rollout_steps(n_steps, duration, || self.default_duration(), dt)?;
        let rows = crate::dmp::check_record_size(steps, OrientationRollout::WIDTH)?;
        let inner = &mut self.inner;
        let mut record = OrientationRollout::with_capacity(rows);
        let result = crate::py::interrupt::chunked(py, steps, |done, n| {
            if done == 0 {
                inner.rollout_start(&mut record);
            }
            inner.rollout_span(dt, n, &mut record)
        })?;
        let dict = orientation_rollout_dict(py, record)?;
        with_record(py, result, dict)
    }

    /// Restart at ``start`` (default: the last start) towards ``goal`` (default: unchanged)
    /// with ``angular_velocity``; phase and time reset.
    ///
    /// Parameters
    /// ----------
    /// start : array_like, shape (4,), optional
    ///     Start orientation (w, x, y, z), flipped to the hemisphere of the last start.
    /// goal : array_like, shape (4,), optional
    ///     Goal orientation, flipped to the hemisphere of the current goal.
    /// angular_velocity : array_like, shape (3,), optional
    ///     Initial angular velocity (rad/s, world frame); default at rest.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A wrong shape, a non-finite entry or a non-unit quaternion; nothing changes then.
    #[pyo3(signature = (start=None, goal=None, angular_velocity=None))]
    fn reset(
        &mut self,
        start: Option<&Bound<'_, PyAny>>,
        goal: Option<&Bound<'_, PyAny>>,
        angular_velocity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let start = opt_quat(start, "start")?;
        let goal = opt_quat(goal, "goal")?;
        let omega = angular_velocity
            .map(|v| conv::vector(v, "angular_velocity", 3))
            .transpose()?;
        Ok(self
            .inner
            .reset(start.as_deref(), goal.as_deref(), omega.as_deref())?)
    }

    /// Kernels per rotation component.
    #[getter]
    fn n_basis(&self) -> usize {
        self.inner.n_basis()
    }

    /// Weights, shape (3, n_basis) (one row per rotation component). Settable.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_array(
            py,
            self.inner.weights().to_vec(),
            &[3, self.inner.n_basis()],
        )
    }

    #[setter]
    fn set_weights(&mut self, w: &Bound<'_, PyAny>) -> PyResult<()> {
        let (v, _, _) = conv::matrix(w, "weights", Some(3), Some(self.inner.n_basis()))?;
        Ok(self.inner.set_weights(&v)?)
    }

    /// Goal orientation (w, x, y, z), shape (4,). Settable mid-run (the sign nearest the
    /// current goal is kept).
    #[getter]
    fn goal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.goal())
    }

    #[setter(goal)]
    fn set_goal_py(&mut self, g: &Bound<'_, PyAny>) -> PyResult<()> {
        let q = quat_arg(g, "goal")?;
        Ok(self.inner.set_goal(&q)?)
    }

    /// Start of the current movement (w, x, y, z), shape (4,).
    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.start())
    }

    /// Current orientation (w, x, y, z), shape (4,).
    #[getter]
    fn orientation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.orientation())
    }

    /// Current angular velocity (rad/s, world frame), shape (3,).
    #[getter]
    fn angular_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.angular_velocity())
    }

    /// Current angular acceleration (rad/s^2), shape (3,).
    #[getter]
    fn angular_acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.angular_acceleration())
    }

    /// Current phase s (eq 4).
    #[getter]
    fn phase(&self) -> f64 {
        self.inner.phase()
    }

    /// Time since the last reset (s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// alpha of eq (1), dimensionless.
    #[getter]
    fn alpha(&self) -> f64 {
        self.inner.transformation().alpha
    }

    /// beta of eq (1), dimensionless.
    #[getter]
    fn beta(&self) -> f64 {
        self.inner.transformation().beta
    }

    /// Feedback gain alpha_err (eq 13), dimensionless.
    #[getter]
    fn alpha_err(&self) -> f64 {
        self.inner.feedback().alpha_err
    }

    /// Phase slowing gamma_err (eq 14), 1/rad^2.
    #[getter]
    fn gamma_err(&self) -> f64 {
        self.inner.feedback().gamma_err
    }

        }
    };
}

mod discrete;
mod matrix;
mod periodic;
mod pose;

pub use discrete::QuaternionDMP;
pub use periodic::PeriodicQuaternionDMP;
pub use pose::PoseDMP;

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<QuaternionDMP>()?;
    m.add_class::<PeriodicQuaternionDMP>()?;
    m.add_class::<PoseDMP>()?;
    m.add_function(wrap_pyfunction!(matrix::quat_from_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(matrix::matrix_from_quat, m)?)?;
    m.add("NORM_TOLERANCE", crate::orientation::NORM_TOLERANCE)?;
    Ok(())
}
