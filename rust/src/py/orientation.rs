//! `QuaternionDMP`, `PoseDMP`, `quat_from_matrix`, `matrix_from_quat`: conversion around
//! [`crate::orientation`], no math. Quaternions are (w, x, y, z) everywhere.

use super::conv;
use super::dmp::regression;
use super::errors::invalid;
use crate::dmp::{Demo, Feedback, FitOptions, Formulation, PeriodicFitOptions, Transformation};
use crate::orientation::{
    matrix_from_quat as core_matrix, quat_from_matrix as core_quat, unit, OrientationDemo,
    OrientationFitReport, OrientationRollout, PeriodicQuaternionDmp, PeriodicQuaternionParams,
    PoseDmp, PoseParams, PoseRollout, QuaternionDmp, QuaternionParams,
};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

/// A float64 1-D numpy array handed back.
type Array<'py> = Bound<'py, PyArray1<f64>>;
/// One demonstration's name prefix and its `(t, q)` Python objects.
type DemoArgs<'py> = (String, Bound<'py, PyAny>, Bound<'py, PyAny>);

/// A float64 numpy array of `shape` taking ownership of `v` (C order).
fn to_array<'py>(py: Python<'py>, v: Vec<f64>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, v)
        .reshape(shape.to_vec())?
        .into_any())
}

/// One unit quaternion argument (4,), normalised within the tolerance.
fn quat_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 4]> {
    let v = conv::vector(obj, name, 4)?;
    Ok(unit(name, &v)?)
}

fn opt_quat(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<Vec<f64>>> {
    obj.map(|o| quat_arg(o, name).map(|q| q.to_vec()))
        .transpose()
}

/// True for a list or tuple whose first item is itself a sequence or array (several
/// demonstrations), false for one time vector.
fn several(t: &Bound<'_, PyAny>) -> PyResult<bool> {
    if !(t.is_instance_of::<PyList>() || t.is_instance_of::<PyTuple>()) {
        return Ok(false);
    }
    Ok(t.try_iter()?.next().transpose()?.is_some_and(|first| {
        !first.is_instance_of::<pyo3::types::PyFloat>()
            && !first.is_instance_of::<pyo3::types::PyInt>()
    }))
}

/// Each demonstration's `(t, q)` pair of Python objects (one, or lists of as many).
fn pairs<'py>(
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
fn orientation_demo(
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

fn orientation_demos(t: &Bound<'_, PyAny>, q: &Bound<'_, PyAny>) -> PyResult<Vec<OrientationDemo>> {
    pairs(t, q, "q")?
        .iter()
        .map(|(p, t, q)| orientation_demo(p, t, q))
        .collect()
}

fn orientation_report<'py>(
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

fn orientation_rollout_dict<'py>(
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

fn pose_rollout_dict<'py>(py: Python<'py>, r: PoseRollout) -> PyResult<Bound<'py, PyDict>> {
    let rows = r.len();
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_vec(py, r.t))?;
    d.set_item("x", to_array(py, r.x, &[rows, 3])?)?;
    d.set_item("v", to_array(py, r.v, &[rows, 3])?)?;
    d.set_item("a", to_array(py, r.a, &[rows, 3])?)?;
    d.set_item("q", to_array(py, r.q, &[rows, 4])?)?;
    d.set_item("omega", to_array(py, r.omega, &[rows, 3])?)?;
    d.set_item("domega", to_array(py, r.domega, &[rows, 3])?)?;
    d.set_item("phase", PyArray1::from_vec(py, r.phase))?;
    Ok(d)
}

/// A failed rollout: the core error with the rows up to it as its ``record`` attribute.
fn with_record<'py>(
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

fn transformation(alpha: f64, beta: Option<f64>, tau: Option<f64>) -> Transformation {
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
        dt: f64,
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
        dt: f64,
        n_steps: Option<&Bound<'py, PyAny>>,
        duration: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        crate::integrate::check_dt(dt)?;
        let n_steps = conv::opt_count(n_steps, "n_steps", "count")?;
        let steps = conv::rollout_steps(n_steps, duration, || self.default_duration(), dt)?;
        let rows = crate::dmp::check_record_size(steps, OrientationRollout::WIDTH)?;
        let inner = &mut self.inner;
        let mut record = OrientationRollout::with_capacity(rows);
        let result = super::interrupt::chunked(py, steps, |done, n| {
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

/// A discrete DMP of an orientation, a unit quaternion (w, x, y, z) (Ude, Nemec, Petric,
/// Morimoto, ICRA 2014): ``tau eta' = alpha (beta 2 log(g conj q) - eta) + f(s)``, ``q``
/// integrated by the exponential map (it never leaves the unit sphere), the phase, kernels and
/// forcing of :class:`DiscreteDMP` over the three rotation components, and the feedback and
/// phase slowing of eqs (13)-(14) on the orientation error ``2 log(q~ conj q)`` (rad).
///
/// Parameters
/// ----------
/// n_basis : int, default 50
///     Gaussian kernels per rotation component, 1 to 1000.
/// alpha : float, default 25.0
///     Damping (eq 1), dimensionless, > 0.
/// beta : float, optional
///     Stiffness relative to alpha, > 0; default ``alpha / 4``.
/// gamma : float, optional
///     Decay of the phase (eq 4), > 0; default ln(100).
/// tau : float, optional
///     Time constant (s), > 0; default 1 s, replaced by the demonstration's duration on
///     :meth:`fit` unless given here.
/// formulation : {'paper', 'ijspeert2013', 'pastor2009'}, default 'paper'
///     The forcing formulation, with ``g - x0`` read as ``2 log(g conj q0)``.
/// overlap : float, default 0.5
///     Value at which neighbouring kernels cross, in (0, 1).
/// alpha_err : float, default 0.0
///     Feedback gain of eq (13) on the orientation error, dimensionless, >= 0.
/// gamma_err : float, default 0.0
///     Phase slowing of eq (14), 1/rad^2, >= 0.
/// substeps : int, default 1
///     Integration substeps per step (1 to 1000).
///
/// Raises
/// ------
/// InvalidArgumentError
///     A value out of its range (named).
///
/// References
/// ----------
/// A. Ude, B. Nemec, T. Petric, J. Morimoto, "Orientation in Cartesian space dynamic movement
/// primitives", ICRA 2014.
#[pyclass(module = "coopdmp._core")]
pub struct QuaternionDMP {
    pub(super) inner: QuaternionDmp,
    tau_given: bool,
}

impl QuaternionDMP {
    /// Wraps a core DMP (a loaded one); its tau counts as given.
    pub(super) fn wrap(inner: QuaternionDmp) -> Self {
        QuaternionDMP {
            inner,
            tau_given: true,
        }
    }

    fn default_duration(&self) -> f64 {
        self.inner.duration()
    }
}

orientation_pymethods!(QuaternionDMP, {
    #[new]
    #[pyo3(signature = (n_basis=None, *, alpha=25.0, beta=None, gamma=None, tau=None,
        formulation="paper", overlap=0.5, alpha_err=0.0, gamma_err=0.0, substeps=None),
        text_signature = "(n_basis=50, *, alpha=25.0, beta=None, gamma=None, tau=None, \
            formulation='paper', overlap=0.5, alpha_err=0.0, gamma_err=0.0, substeps=1)")]
    fn new(
        n_basis: Option<&Bound<'_, PyAny>>,
        alpha: f64,
        beta: Option<f64>,
        gamma: Option<f64>,
        tau: Option<f64>,
        formulation: &str,
        overlap: f64,
        alpha_err: f64,
        gamma_err: f64,
        substeps: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let params = QuaternionParams {
            n_basis: conv::opt_count(n_basis, "n_basis", "count")?.unwrap_or(50),
            transformation: transformation(alpha, beta, tau),
            gamma: gamma.unwrap_or(100f64.ln()),
            formulation: Formulation::from_name(formulation)?,
            overlap,
            feedback: Feedback {
                alpha_err,
                gamma_err,
            },
            substeps: conv::opt_count(substeps, "substeps", "count")?.unwrap_or(1),
        };
        Ok(QuaternionDMP {
            inner: QuaternionDmp::new(&params)?,
            tau_given: tau.is_some(),
        })
    }

    /// Learn the forcing term from one orientation demonstration or several.
    ///
    /// Signs are made continuous first (each sample flipped to the hemisphere of the one
    /// before). Unless ``tau`` was given to the constructor, tau becomes the first
    /// demonstration's duration. Start and goal become the demonstrations' (mean) first and last
    /// orientations.
    ///
    /// Parameters
    /// ----------
    /// t : array_like, shape (T,), or a list of them
    ///     Sample times (s), strictly increasing, at least 3.
    /// q : array_like, shape (T, 4) or (T, 3, 3), or a list of them
    ///     Unit quaternions (w, x, y, z; norm within ``NORM_TOLERANCE`` of 1) or rotation
    ///     matrices.
    /// regression : {'ridge', 'lwr'}, default 'ridge'
    ///     The regression of the weights.
    /// ridge : float, default 1e-9
    ///     Relative ridge regularisation.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``n_samples``; ``forcing_rms`` (3,); ``replay_error`` per demonstration (RMS angle,
    ///     rad, of an open-loop replay at 0.1 ms steps); ``flips`` per demonstration (samples
    ///     whose sign was flipped).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A bad shape, a non-finite or non-unit sample (named by index), times not increasing.
    #[pyo3(signature = (t, q, *, regression="ridge", ridge=1e-9))]
    fn fit<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        regression: &str,
        ridge: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let demos = orientation_demos(t, q)?;
        let opts = FitOptions {
            regression: self::regression(regression, ridge, None, self.inner.n_basis())?,
            tau_from_demo: !self.tau_given,
        };
        let inner = &mut self.inner;
        let report = py.detach(|| inner.fit(&demos, &opts))?;
        orientation_report(py, &report)
    }

    /// Time constant tau (s). Settable: doubling it plays the same path twice as slowly.
    #[getter]
    fn tau(&self) -> f64 {
        self.inner.transformation().tau
    }

    #[setter]
    fn set_tau(&mut self, tau: f64) -> PyResult<()> {
        self.inner.set_tau(tau)?;
        self.tau_given = true;
        Ok(())
    }

    /// gamma of eq (4), dimensionless.
    #[getter]
    fn gamma(&self) -> f64 {
        self.inner.shape().gamma
    }

    /// The forcing formulation: 'paper', 'ijspeert2013' or 'pastor2009'.
    #[getter]
    fn formulation(&self) -> &'static str {
        self.inner.shape().formulation.name()
    }

    /// Nominal duration (s) of the learned movement at the current tau.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }

    fn __repr__(&self) -> String {
        format!(
            "QuaternionDMP(n_basis={}, formulation='{}', tau={})",
            self.inner.n_basis(),
            self.inner.shape().formulation.name(),
            self.inner.transformation().tau
        )
    }
});

/// A rhythmic DMP of an orientation, a unit quaternion (w, x, y, z) (Abu-Dakka, Saveriano,
/// Peternel, arXiv 2110.10510): the transformation system of :class:`QuaternionDMP` with the
/// periodic forcing of :class:`PeriodicDMP` (eqs 5-8; von Mises kernels, amplitude r per
/// rotation component) around the goal orientation, and the feedback of eqs (13)-(14) on the
/// orientation error.
///
/// Parameters
/// ----------
/// n_basis : int, default 25
///     von Mises kernels per rotation component, 1 to 1000.
/// alpha : float, default 25.0
///     Damping (eq 6), > 0.
/// beta : float, optional
///     Stiffness relative to alpha, > 0; default ``alpha / 4``.
/// omega : float, optional
///     Frequency Omega (rad/s, eq 8), > 0; default 2 pi, or estimated by :meth:`fit` when not
///     given.
/// overlap : float, default 0.5
///     Value at which neighbouring kernels cross, in (0, 1).
/// alpha_err : float, default 0.0
///     Feedback gain of eq (13) on the orientation error, >= 0.
/// gamma_err : float, default 0.0
///     Phase slowing of eq (14), 1/rad^2, >= 0.
/// substeps : int, default 1
///     Integration substeps per step (1 to 1000).
///
/// Raises
/// ------
/// InvalidArgumentError
///     A value out of its range (named).
#[pyclass(module = "coopdmp._core")]
pub struct PeriodicQuaternionDMP {
    pub(super) inner: PeriodicQuaternionDmp,
    omega_given: bool,
}

impl PeriodicQuaternionDMP {
    /// Wraps a core DMP (a loaded one); its omega counts as given.
    pub(super) fn wrap(inner: PeriodicQuaternionDmp) -> Self {
        PeriodicQuaternionDMP {
            inner,
            omega_given: true,
        }
    }

    fn default_duration(&self) -> f64 {
        self.inner.period()
    }
}

orientation_pymethods!(PeriodicQuaternionDMP, {
    #[new]
    #[pyo3(signature = (n_basis=None, *, alpha=25.0, beta=None, omega=None, overlap=0.5,
        alpha_err=0.0, gamma_err=0.0, substeps=None),
        text_signature = "(n_basis=25, *, alpha=25.0, beta=None, omega=None, overlap=0.5, \
            alpha_err=0.0, gamma_err=0.0, substeps=1)")]
    fn new(
        n_basis: Option<&Bound<'_, PyAny>>,
        alpha: f64,
        beta: Option<f64>,
        omega: Option<f64>,
        overlap: f64,
        alpha_err: f64,
        gamma_err: f64,
        substeps: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let params = PeriodicQuaternionParams {
            n_basis: conv::opt_count(n_basis, "n_basis", "count")?.unwrap_or(25),
            alpha,
            beta: beta.unwrap_or(alpha / 4.0),
            omega: omega.unwrap_or(2.0 * std::f64::consts::PI),
            overlap,
            feedback: Feedback {
                alpha_err,
                gamma_err,
            },
            substeps: conv::opt_count(substeps, "substeps", "count")?.unwrap_or(1),
        };
        Ok(PeriodicQuaternionDMP {
            inner: PeriodicQuaternionDmp::new(&params)?,
            omega_given: omega.is_some(),
        })
    }

    /// Learn from one periodic orientation demonstration or several (each starting at the same
    /// point of the cycle). The goal becomes the mean orientation, the amplitude 1.
    ///
    /// Parameters
    /// ----------
    /// t : array_like, shape (T,), or a list of them
    ///     Sample times (s), strictly increasing.
    /// q : array_like, shape (T, 4) or (T, 3, 3), or a list of them
    ///     Unit quaternions (w, x, y, z) or rotation matrices.
    /// omega : float, optional
    ///     The demonstration's frequency (rad/s); default the constructor's if given, else
    ///     estimated from the data (needs about 1.5 cycles).
    /// regression : {'ridge', 'lwr'}, default 'ridge'
    ///     The regression of the weights.
    /// ridge : float, default 1e-9
    ///     Relative ridge regularisation.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``n_samples``, ``forcing_rms`` (3,), ``replay_error`` (empty for periodic DMPs),
    ///     ``flips``.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A bad shape, a non-finite or non-unit sample, times not increasing, a period that
    ///     cannot be estimated.
    #[pyo3(signature = (t, q, *, omega=None, regression="ridge", ridge=1e-9))]
    fn fit<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        omega: Option<f64>,
        regression: &str,
        ridge: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let demos = orientation_demos(t, q)?;
        let omega = omega.or(self.omega_given.then(|| self.inner.omega()));
        let opts = PeriodicFitOptions {
            regression: self::regression(regression, ridge, None, self.inner.n_basis())?,
            omega,
        };
        let inner = &mut self.inner;
        let report = py.detach(|| inner.fit(&demos, &opts))?;
        orientation_report(py, &report)
    }

    /// Frequency Omega (rad/s). Settable.
    #[getter]
    fn omega(&self) -> f64 {
        self.inner.omega()
    }

    #[setter]
    fn set_omega(&mut self, omega: f64) -> PyResult<()> {
        self.inner.set_omega(omega)?;
        self.omega_given = true;
        Ok(())
    }

    /// Period 2 pi / Omega (s).
    #[getter]
    fn period(&self) -> f64 {
        self.inner.period()
    }

    /// Amplitude r per rotation component (eq 5), 1 = as demonstrated. Settable.
    #[getter]
    fn amplitude<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.amplitude())
    }

    #[setter]
    fn set_amplitude(&mut self, r: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = conv::vector(r, "amplitude", 3)?;
        Ok(self.inner.set_amplitude(&v)?)
    }

    fn __repr__(&self) -> String {
        format!(
            "PeriodicQuaternionDMP(n_basis={}, omega={})",
            self.inner.n_basis(),
            self.inner.omega()
        )
    }
});

/// A Cartesian pose DMP: a 3-D position DMP (:class:`DiscreteDMP`, shared phase) and a
/// :class:`QuaternionDMP` on one phase, with the same kernels, gains and tau. With feedback the
/// phase is slowed by both errors: ``tau s' = -gamma s / (1 + gamma_err |e_x|^2 +
/// gamma_err_rot |e_q|^2)``; the ratio ``gamma_err_rot / gamma_err`` (m^2/rad^2) weighs radians
/// against metres.
///
/// Parameters
/// ----------
/// n_basis : int, default 50
///     Gaussian kernels per component, 1 to 1000.
/// alpha : float, default 25.0
///     Damping (eq 1), > 0.
/// beta : float, optional
///     Stiffness relative to alpha, > 0; default ``alpha / 4``.
/// gamma : float, optional
///     Decay of the phase (eq 4), > 0; default ln(100).
/// tau : float, optional
///     Time constant (s), > 0; default 1 s, replaced by the demonstration's duration on
///     :meth:`fit` unless given here.
/// formulation : {'paper', 'ijspeert2013', 'pastor2009'}, default 'paper'
///     The forcing formulation of both parts.
/// overlap : float, default 0.5
///     Value at which neighbouring kernels cross, in (0, 1).
/// alpha_err, gamma_err : float, default 0.0
///     Position feedback of eqs (13)-(14): dimensionless and 1/m^2, >= 0.
/// alpha_err_rot, gamma_err_rot : float, default 0.0
///     Orientation feedback: dimensionless and 1/rad^2, >= 0.
/// substeps : int, default 1
///     Integration substeps per step (1 to 1000).
///
/// Raises
/// ------
/// InvalidArgumentError
///     A value out of its range (named).
#[pyclass(module = "coopdmp._core")]
pub struct PoseDMP {
    pub(super) inner: PoseDmp,
    tau_given: bool,
}

impl PoseDMP {
    /// Wraps a core DMP (a loaded one); its tau counts as given.
    pub(super) fn wrap(inner: PoseDmp) -> Self {
        PoseDMP {
            inner,
            tau_given: true,
        }
    }
}

#[pymethods]
impl PoseDMP {
    #[new]
    #[pyo3(signature = (n_basis=None, *, alpha=25.0, beta=None, gamma=None, tau=None,
        formulation="paper", overlap=0.5, alpha_err=0.0, gamma_err=0.0, alpha_err_rot=0.0,
        gamma_err_rot=0.0, substeps=None),
        text_signature = "(n_basis=50, *, alpha=25.0, beta=None, gamma=None, tau=None, \
            formulation='paper', overlap=0.5, alpha_err=0.0, gamma_err=0.0, alpha_err_rot=0.0, \
            gamma_err_rot=0.0, substeps=1)")]
    fn new(
        n_basis: Option<&Bound<'_, PyAny>>,
        alpha: f64,
        beta: Option<f64>,
        gamma: Option<f64>,
        tau: Option<f64>,
        formulation: &str,
        overlap: f64,
        alpha_err: f64,
        gamma_err: f64,
        alpha_err_rot: f64,
        gamma_err_rot: f64,
        substeps: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let params = PoseParams {
            n_basis: conv::opt_count(n_basis, "n_basis", "count")?.unwrap_or(50),
            transformation: transformation(alpha, beta, tau),
            gamma: gamma.unwrap_or(100f64.ln()),
            formulation: Formulation::from_name(formulation)?,
            overlap,
            position_feedback: Feedback {
                alpha_err,
                gamma_err,
            },
            orientation_feedback: Feedback {
                alpha_err: alpha_err_rot,
                gamma_err: gamma_err_rot,
            },
            substeps: conv::opt_count(substeps, "substeps", "count")?.unwrap_or(1),
        };
        Ok(PoseDMP {
            inner: PoseDmp::new(&params)?,
            tau_given: tau.is_some(),
        })
    }

    /// Learn both parts from one pose demonstration or several.
    ///
    /// Parameters
    /// ----------
    /// t : array_like, shape (T,), or a list of them
    ///     Sample times (s), strictly increasing, at least 3.
    /// x : array_like, shape (T, 3), or a list of them
    ///     Positions (m).
    /// q : array_like, shape (T, 4) or (T, 3, 3), or a list of them
    ///     Unit quaternions (w, x, y, z) or rotation matrices.
    /// regression : {'ridge', 'lwr'}, default 'ridge'
    ///     The regression of the weights.
    /// ridge : float, default 1e-9
    ///     Relative ridge regularisation.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``position``: the report of :meth:`DiscreteDMP.fit`; ``orientation``: that of
    ///     :meth:`QuaternionDMP.fit`.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A bad shape, a non-finite or non-unit sample, times not increasing.
    #[pyo3(signature = (t, x, q, *, regression="ridge", ridge=1e-9))]
    fn fit<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        regression: &str,
        ridge: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        if regression == "lwpr" {
            return Err(invalid(
                "regression",
                "'ridge' or 'lwr' for a pose DMP",
                "'lwpr'",
            ));
        }
        let positions: Vec<Demo> = super::dmp::demos(t, x, None, None, 3)?;
        let orientations = orientation_demos(t, q)?;
        let opts = FitOptions {
            regression: self::regression(regression, ridge, None, 50)?,
            tau_from_demo: !self.tau_given,
        };
        let inner = &mut self.inner;
        let report = py.detach(|| inner.fit(&positions, &orientations, &opts))?;
        let d = PyDict::new(py);
        d.set_item(
            "position",
            super::dmp::report_to_dict(py, &report.position)?,
        )?;
        d.set_item("orientation", orientation_report(py, &report.orientation)?)?;
        Ok(d)
    }

    /// Advance by one step.
    ///
    /// Parameters
    /// ----------
    /// dt : float, default 0.001
    ///     Step (s), finite and > 0.
    /// measured_position : array_like, shape (3,), optional
    ///     Measured position (m) for the feedback.
    /// measured_orientation : array_like, shape (4,), optional
    ///     Measured orientation (w, x, y, z) for the feedback.
    ///
    /// Returns
    /// -------
    /// x : ndarray, shape (3,)
    ///     Position after the step (m).
    /// q : ndarray, shape (4,)
    ///     Orientation after the step (w, x, y, z).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A bad ``dt`` or measurement.
    /// DivergenceError
    ///     The state left ``MAX_STATE`` or became non-finite.
    #[pyo3(signature = (dt=0.001, measured_position=None, measured_orientation=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        dt: f64,
        measured_position: Option<&Bound<'py, PyAny>>,
        measured_orientation: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Array<'py>, Array<'py>)> {
        let mp = measured_position
            .map(|m| conv::vector(m, "measured_position", 3))
            .transpose()?;
        let mq = measured_orientation
            .map(|m| conv::vector(m, "measured_orientation", 4))
            .transpose()?;
        self.inner.step(dt, mp.as_deref(), mq.as_deref())?;
        Ok((
            conv::to_array1(py, self.inner.position()),
            conv::to_array1(py, self.inner.orientation()),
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
    ///     Seconds to run, rounded to whole steps; with neither, the learned movement's duration.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``t`` (T,), ``x``, ``v``, ``a`` (T, 3), ``q`` (T, 4), ``omega``, ``domega`` (T, 3),
    ///     ``phase`` (T,); the current state first.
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
        dt: f64,
        n_steps: Option<&Bound<'py, PyAny>>,
        duration: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        crate::integrate::check_dt(dt)?;
        let n_steps = conv::opt_count(n_steps, "n_steps", "count")?;
        let steps = conv::rollout_steps(n_steps, duration, || self.inner.duration(), dt)?;
        let rows = crate::dmp::check_record_size(steps, PoseRollout::WIDTH)?;
        let inner = &mut self.inner;
        let mut record = PoseRollout::with_capacity(rows);
        let result = super::interrupt::chunked(py, steps, |done, n| {
            if done == 0 {
                inner.rollout_start(&mut record);
            }
            inner.rollout_span(dt, n, &mut record)
        })?;
        let dict = pose_rollout_dict(py, record)?;
        with_record(py, result, dict)
    }

    /// Restart both parts; phase and time reset, at rest.
    ///
    /// Parameters
    /// ----------
    /// start_position : array_like, shape (3,), optional
    ///     Start position (m); default the last start.
    /// start_orientation : array_like, shape (4,), optional
    ///     Start orientation (w, x, y, z); default the last start.
    /// goal_position : array_like, shape (3,), optional
    ///     Goal position (m); default unchanged.
    /// goal_orientation : array_like, shape (4,), optional
    ///     Goal orientation; default unchanged.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A wrong shape, a non-finite entry or a non-unit quaternion; nothing changes then.
    #[pyo3(signature = (start_position=None, start_orientation=None, goal_position=None,
        goal_orientation=None))]
    fn reset(
        &mut self,
        start_position: Option<&Bound<'_, PyAny>>,
        start_orientation: Option<&Bound<'_, PyAny>>,
        goal_position: Option<&Bound<'_, PyAny>>,
        goal_orientation: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let sp = start_position
            .map(|v| conv::vector(v, "start_position", 3))
            .transpose()?;
        let so = opt_quat(start_orientation, "start_orientation")?;
        let gp = goal_position
            .map(|v| conv::vector(v, "goal_position", 3))
            .transpose()?;
        let go = opt_quat(goal_orientation, "goal_orientation")?;
        Ok(self
            .inner
            .reset(sp.as_deref(), so.as_deref(), gp.as_deref(), go.as_deref())?)
    }

    /// Kernels per component.
    #[getter]
    fn n_basis(&self) -> usize {
        self.inner.orientation_dmp().n_basis()
    }

    /// Goal position (m), shape (3,). Settable mid-run.
    #[getter]
    fn goal_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.goal().0)
    }

    #[setter]
    fn set_goal_position(&mut self, g: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = conv::vector(g, "goal_position", 3)?;
        Ok(self.inner.set_goal(Some(&v), None)?)
    }

    /// Goal orientation (w, x, y, z), shape (4,). Settable mid-run.
    #[getter]
    fn goal_orientation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.goal().1)
    }

    #[setter]
    fn set_goal_orientation(&mut self, g: &Bound<'_, PyAny>) -> PyResult<()> {
        let q = quat_arg(g, "goal_orientation")?;
        Ok(self.inner.set_goal(None, Some(&q))?)
    }

    /// Start position of the current movement (m), shape (3,).
    #[getter]
    fn start_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.position_dmp().start())
    }

    /// Start orientation of the current movement (w, x, y, z), shape (4,).
    #[getter]
    fn start_orientation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.orientation_dmp().start())
    }

    /// Current position (m), shape (3,).
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.position())
    }

    /// Current velocity (m/s), shape (3,).
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.position_dmp().velocity())
    }

    /// Current orientation (w, x, y, z), shape (4,).
    #[getter]
    fn orientation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.orientation())
    }

    /// Current angular velocity (rad/s, world frame), shape (3,).
    #[getter]
    fn angular_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.orientation_dmp().angular_velocity())
    }

    /// The one phase s (eq 4).
    #[getter]
    fn phase(&self) -> f64 {
        self.inner.phase()
    }

    /// Time since the last reset (s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Time constant tau (s) of both parts. Settable (temporal scaling).
    #[getter]
    fn tau(&self) -> f64 {
        self.inner.tau()
    }

    #[setter]
    fn set_tau(&mut self, tau: f64) -> PyResult<()> {
        self.inner.set_tau(tau)?;
        self.tau_given = true;
        Ok(())
    }

    /// Weights of the position part, shape (3, n_basis).
    #[getter]
    fn position_weights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_array(
            py,
            self.inner.position_dmp().weights().to_vec(),
            &[3, self.n_basis()],
        )
    }

    /// Weights of the orientation part, shape (3, n_basis).
    #[getter]
    fn orientation_weights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_array(
            py,
            self.inner.orientation_dmp().weights().to_vec(),
            &[3, self.n_basis()],
        )
    }

    /// Nominal duration (s) of the learned movement at the current tau.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }

    fn __repr__(&self) -> String {
        format!(
            "PoseDMP(n_basis={}, tau={})",
            self.n_basis(),
            self.inner.tau()
        )
    }
}

/// The unit quaternion (w, x, y, z; w >= 0) of a rotation matrix, by Shepperd's method.
///
/// Parameters
/// ----------
/// m : array_like, shape (3, 3) or (T, 3, 3)
///     Rotation matrices (``R^T R = I`` within ``NORM_TOLERANCE``, ``det R = +1``).
///
/// Returns
/// -------
/// ndarray, shape (4,) or (T, 4)
///     Quaternions (w, x, y, z) with ``w >= 0``.
///
/// Raises
/// ------
/// InvalidArgumentError
///     A wrong shape, a non-finite entry, a matrix that is not a rotation (named by index).
#[pyfunction]
fn quat_from_matrix<'py>(py: Python<'py>, m: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let (v, shape) = conv::array(m, "m")?;
    match shape.as_slice() {
        [3, 3] => to_array(py, core_quat("m", &v)?.to_vec(), &[4]),
        [t, 3, 3] => {
            let mut out = Vec::with_capacity(4 * t);
            for (i, c) in v.chunks(9).enumerate() {
                out.extend_from_slice(&core_quat(&format!("m[{i}]"), c)?);
            }
            to_array(py, out, &[*t, 4])
        }
        _ => Err(invalid(
            "m",
            "a rotation matrix of shape (3, 3) or a stack of shape (T, 3, 3)",
            format!("shape {}", conv::shape_str(&shape)),
        )),
    }
}

/// The rotation matrix of a unit quaternion (w, x, y, z): ``R v = q v conj(q)``.
///
/// Parameters
/// ----------
/// q : array_like, shape (4,) or (T, 4)
///     Unit quaternions (norm within ``NORM_TOLERANCE`` of 1; normalised).
///
/// Returns
/// -------
/// ndarray, shape (3, 3) or (T, 3, 3)
///     Rotation matrices.
///
/// Raises
/// ------
/// InvalidArgumentError
///     A wrong shape, a non-finite entry, a quaternion that is not unit (named by index).
#[pyfunction]
fn matrix_from_quat<'py>(py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let (v, shape) = conv::array(q, "q")?;
    match shape.as_slice() {
        [4] => to_array(py, core_matrix(&unit("q", &v)?).to_vec(), &[3, 3]),
        [t, 4] => {
            let mut out = Vec::with_capacity(9 * t);
            for (i, c) in v.chunks(4).enumerate() {
                out.extend_from_slice(&core_matrix(&unit(&format!("q[{i}]"), c)?));
            }
            to_array(py, out, &[*t, 3, 3])
        }
        _ => Err(invalid(
            "q",
            "a quaternion of shape (4,) (w, x, y, z) or a stack of shape (T, 4)",
            format!("shape {}", conv::shape_str(&shape)),
        )),
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<QuaternionDMP>()?;
    m.add_class::<PeriodicQuaternionDMP>()?;
    m.add_class::<PoseDMP>()?;
    m.add_function(wrap_pyfunction!(quat_from_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(matrix_from_quat, m)?)?;
    m.add("NORM_TOLERANCE", crate::orientation::NORM_TOLERANCE)?;
    Ok(())
}
