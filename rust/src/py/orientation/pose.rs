//! `PoseDMP`: position and orientation on one phase.

use super::{
    opt_quat, orientation_demos, orientation_report, quat_arg, to_array, transformation,
    with_record, Array,
};
use crate::dmp::{Demo, Feedback, FitOptions, Formulation};
use crate::orientation::{PoseDmp, PoseParams, PoseRollout};
use crate::py::conv;
use crate::py::dmp::regression;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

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
///     Damping (eq 1), in GAIN_RANGE (1e-9 to 1e9).
/// beta : float, optional
///     Stiffness relative to alpha, in GAIN_RANGE; default ``alpha / 4``.
/// gamma : float, optional
///     Decay of the phase (eq 4), 1e-9 to 700; default ln(100).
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
    pub(crate) inner: PoseDmp,
    tau_given: bool,
}

impl PoseDMP {
    /// Wraps a core DMP (a loaded one); its tau counts as given.
    pub(crate) fn wrap(inner: PoseDmp) -> Self {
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
        #[pyo3(from_py_with = crate::py::conv::real::alpha)] alpha: f64,
        #[pyo3(from_py_with = crate::py::conv::opt_real::beta)] beta: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::gamma)] gamma: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::tau)] tau: Option<f64>,
        formulation: &str,
        #[pyo3(from_py_with = crate::py::conv::real::overlap)] overlap: f64,
        #[pyo3(from_py_with = crate::py::conv::real::alpha_err)] alpha_err: f64,
        #[pyo3(from_py_with = crate::py::conv::real::gamma_err)] gamma_err: f64,
        #[pyo3(from_py_with = crate::py::conv::real::alpha_err_rot)] alpha_err_rot: f64,
        #[pyo3(from_py_with = crate::py::conv::real::gamma_err_rot)] gamma_err_rot: f64,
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
    /// regression : {'ridge', 'lwr', 'lwpr'}, default 'ridge'
    ///     The regression of the weights, for both parts; 'lwpr' (the paper's learner) replaces
    ///     the kernels by one LWPR model per position and rotation component.
    /// ridge : float, default 1e-9
    ///     Relative ridge regularisation (ridge and lwr).
    /// lwpr : dict, optional
    ///     :class:`Lwpr` parameters over the kernel-budget defaults (see docs/learning.md);
    ///     only with ``regression='lwpr'``.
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
    ///     A bad shape, a non-finite or non-unit sample, times not increasing, LWPR parameters
    ///     without ``regression='lwpr'``.
    #[pyo3(signature = (t, x, q, *, regression="ridge", ridge=1e-9, lwpr=None))]
    fn fit<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        regression: &str,
        #[pyo3(from_py_with = crate::py::conv::real::ridge)] ridge: f64,
        lwpr: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let positions: Vec<Demo> = crate::py::dmp::demos(t, x, None, None, 3)?;
        let orientations = orientation_demos(t, q)?;
        let n_basis = self.inner.position_dmp().n_basis();
        let opts = FitOptions {
            regression: self::regression(regression, ridge, lwpr, n_basis)?,
            tau_from_demo: !self.tau_given,
        };
        let inner = &mut self.inner;
        let report = py.detach(|| inner.fit(&positions, &orientations, &opts))?;
        let d = PyDict::new(py);
        d.set_item(
            "position",
            crate::py::dmp::report_to_dict(py, &report.position)?,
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
        #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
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
        #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
        n_steps: Option<&Bound<'py, PyAny>>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::duration)] duration: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        crate::integrate::check_dt(dt)?;
        let n_steps = conv::opt_count(n_steps, "n_steps", "count")?;
        let steps = conv::rollout_steps(n_steps, duration, || self.inner.duration(), dt)?;
        let rows = crate::dmp::check_record_size(steps, PoseRollout::WIDTH)?;
        let inner = &mut self.inner;
        let mut record = PoseRollout::with_capacity(rows);
        let result = crate::py::interrupt::chunked(py, steps, |done, n| {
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
    fn set_tau(
        &mut self,
        #[pyo3(from_py_with = crate::py::conv::real::tau)] tau: f64,
    ) -> PyResult<()> {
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
