//! `DiscreteDMP`, `PeriodicDMP` and `Rollout`: conversion around [`crate::dmp`], no math.

use super::conv;
use super::errors::invalid;
use super::into;
use super::lwpr::{params_over, PyLwpr};
use crate::dmp::lwpr::LwprParams;
use crate::dmp::{
    Demo, DemoStream, DiscreteDmp, DiscreteParams, Execution, Feedback, FitOptions, FitReport,
    ForcingModel, Formulation, PeriodicDmp, PeriodicFitOptions, PeriodicParams, PhaseMode,
    Regression, Rollout as CoreRollout, StreamOptions, Transformation,
};
use crate::integrate::{Scheme, StepConfig};
use numpy::{PyArray1, PyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

/// The record of a rollout: ``t`` (T,), ``x``, ``v``, ``a``, ``phase`` (T, n_dims), float64.
#[pyclass(frozen, module = "coopdmp._core")]
pub struct Rollout {
    /// Time of each sample (s), shape (T,).
    #[pyo3(get)]
    t: Py<PyArray1<f64>>,
    /// Positions (m), shape (T, n_dims).
    #[pyo3(get)]
    x: Py<PyArray2<f64>>,
    /// Velocities (m/s), shape (T, n_dims).
    #[pyo3(get)]
    v: Py<PyArray2<f64>>,
    /// Accelerations (m/s^2), shape (T, n_dims).
    #[pyo3(get)]
    a: Py<PyArray2<f64>>,
    /// Phases (s_k or phi_k), shape (T, n_dims).
    #[pyo3(get)]
    phase: Py<PyArray2<f64>>,
}

#[pymethods]
impl Rollout {
    fn __len__(&self, py: Python<'_>) -> usize {
        self.t.bind(py).len()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let x = self.x.bind(py);
        format!("Rollout(T={}, n_dims={})", x.shape()[0], x.shape()[1])
    }

    /// The arrays as a dict keyed by attribute name (``t``, ``x``, ``v``, ``a``, ``phase``; the
    /// same arrays, not copies).
    fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(slf.py());
        for name in ["t", "x", "v", "a", "phase"] {
            d.set_item(name, slf.getattr(name)?)?;
        }
        Ok(d)
    }
}

/// Turns a rollout's result into Python: the record on success; on failure the core error, with
/// the rows recorded up to it attached as the exception's ``record`` attribute.
pub fn with_partial_record<R, T: pyo3::PyClass + Into<pyo3::PyClassInitializer<T>>>(
    py: Python<'_>,
    result: crate::Result<()>,
    record: R,
    convert: impl FnOnce(Python<'_>, R) -> PyResult<T>,
) -> PyResult<T> {
    match result {
        Ok(()) => convert(py, record),
        Err(e) => {
            let err: PyErr = e.into();
            if let Ok(partial) = convert(py, record) {
                if let Ok(obj) = Py::new(py, partial) {
                    let _ = err.value(py).setattr("record", obj);
                }
            }
            Err(err)
        }
    }
}

/// The value of argument `new`, or of its deprecated alias `old` with a `DeprecationWarning`
/// (both given: refused, naming both).
pub(super) fn deprecated_alias<'a, 'py>(
    py: Python<'py>,
    new: Option<&'a Bound<'py, PyAny>>,
    new_name: &str,
    old: Option<&'a Bound<'py, PyAny>>,
    old_name: &str,
) -> PyResult<Option<&'a Bound<'py, PyAny>>> {
    match (new, old) {
        (Some(_), Some(_)) => Err(invalid(
            new_name,
            format!("{new_name} alone ({old_name} is its deprecated alias)"),
            format!("both {new_name} and {old_name}"),
        )),
        (None, Some(v)) => {
            let msg = format!("{old_name}= is deprecated; use {new_name}= (the same value)");
            PyErr::warn(
                py,
                &py.get_type::<pyo3::exceptions::PyDeprecationWarning>(),
                &std::ffi::CString::new(msg)?,
                1,
            )?;
            Ok(Some(v))
        }
        (v, None) => Ok(v),
    }
}

pub fn rollout_to_py(py: Python<'_>, r: CoreRollout) -> PyResult<Rollout> {
    let rows = r.len();
    let n = r.n_dims;
    Ok(Rollout {
        t: PyArray1::from_vec(py, r.t).unbind(),
        x: conv::to_array2(py, r.x, rows, n)?.unbind(),
        v: conv::to_array2(py, r.v, rows, n)?.unbind(),
        a: conv::to_array2(py, r.a, rows, n)?.unbind(),
        phase: conv::to_array2(py, r.phase, rows, n)?.unbind(),
    })
}

/// Reads one demo `(t, y[, yd, ydd])` or several (lists of each) into core demonstrations.
pub fn demos<'py>(
    t: &Bound<'py, PyAny>,
    y: &Bound<'py, PyAny>,
    yd: Option<&Bound<'py, PyAny>>,
    ydd: Option<&Bound<'py, PyAny>>,
    n_dims: usize,
) -> PyResult<Vec<Demo>> {
    let several = t.is_instance_of::<PyList>() || t.is_instance_of::<PyTuple>();
    let several = several && {
        // A list of arrays (several demos) rather than a list of numbers (one time vector).
        t.try_iter()?.next().transpose()?.is_some_and(|first| {
            !first.is_instance_of::<pyo3::types::PyFloat>()
                && !first.is_instance_of::<pyo3::types::PyInt>()
        })
    };
    let one = |name: &str,
               t: &Bound<'_, PyAny>,
               y: &Bound<'_, PyAny>,
               yd: Option<Bound<'_, PyAny>>,
               ydd: Option<Bound<'_, PyAny>>|
     -> PyResult<Demo> {
        let tv = conv::any_vector(t, &format!("{name}t"))?;
        let (yv, rows, _) = conv::finite_matrix(y, &format!("{name}y"), None, Some(n_dims))?;
        // One time per sample: a mismatch is the time vector's fault as much as y's; name t.
        if rows != tv.len() {
            return Err(invalid(
                &format!("{name}t"),
                format!("length {rows} (one time per row of {name}y)"),
                format!("length {}", tv.len()),
            ));
        }
        let ydv = match yd {
            Some(v) => {
                Some(conv::finite_matrix(&v, &format!("{name}yd"), Some(tv.len()), Some(n_dims))?.0)
            }
            None => None,
        };
        let yddv = match ydd {
            Some(v) => Some(
                conv::finite_matrix(&v, &format!("{name}ydd"), Some(tv.len()), Some(n_dims))?.0,
            ),
            None => None,
        };
        Ok(Demo::new(
            name.trim_end_matches('.'),
            &tv,
            &yv,
            n_dims,
            ydv.as_deref(),
            yddv.as_deref(),
        )?)
    };
    if !several {
        return Ok(vec![one("", t, y, yd.cloned(), ydd.cloned())?]);
    }
    let ts: Vec<Bound<'py, PyAny>> = t.try_iter()?.collect::<PyResult<_>>()?;
    let list =
        |obj: Option<&Bound<'py, PyAny>>, name: &str| -> PyResult<Option<Vec<Bound<'py, PyAny>>>> {
            match obj {
                None => Ok(None),
                Some(o) => {
                    let not_a_list = |_| {
                        invalid(
                            name,
                            format!("a list of {} arrays (one per demonstration)", ts.len()),
                            "a non-iterable",
                        )
                    };
                    let v: Vec<Bound<'py, PyAny>> =
                        o.try_iter().map_err(not_a_list)?.collect::<PyResult<_>>()?;
                    if v.len() != ts.len() {
                        return Err(invalid(
                            name,
                            format!("a list of {} arrays (one per demonstration)", ts.len()),
                            format!("{} items", v.len()),
                        ));
                    }
                    Ok(Some(v))
                }
            }
        };
    let ys = list(Some(y), "y")?.unwrap_or_default();
    let yds = list(yd, "yd")?;
    let ydds = list(ydd, "ydd")?;
    (0..ts.len())
        .map(|j| {
            one(
                &format!("demos[{j}]."),
                &ts[j],
                &ys[j],
                yds.as_ref().map(|v| v[j].clone()),
                ydds.as_ref().map(|v| v[j].clone()),
            )
        })
        .collect()
}

/// The regression named `name`; LWPR starts from the defaults for `n_basis` kernels
/// ([`LwprParams::for_kernels`]) and takes the fields the `lwpr` dict names.
pub fn regression(
    name: &str,
    ridge: f64,
    lwpr: Option<&Bound<'_, PyDict>>,
    n_basis: usize,
) -> PyResult<Regression> {
    if lwpr.is_some() && name != "lwpr" {
        return Err(invalid(
            "lwpr",
            "LWPR parameters only with regression='lwpr'",
            format!("regression='{name}'"),
        ));
    }
    Ok(match Regression::from_name(name)? {
        Regression::Ridge { .. } => Regression::Ridge { lambda: ridge },
        Regression::Lwpr(_) => {
            Regression::Lwpr(params_over(LwprParams::for_kernels(n_basis), lwpr)?)
        }
        r => r,
    })
}

/// One INFO record on the ``coopdmp`` logger after a fit (what, regression, demonstrations,
/// samples, wall time): the progress report of fits over many demonstrations
/// (``coopdmp.progress``). Nothing is formatted when the logger is not enabled for INFO.
fn log_fit(
    py: Python<'_>,
    what: &str,
    regression: &str,
    n_demos: usize,
    report: &FitReport,
    started: std::time::Instant,
) -> PyResult<()> {
    let logger = py.import("coopdmp.progress")?.getattr("LOGGER")?;
    const INFO: i32 = 20;
    if logger.call_method1("isEnabledFor", (INFO,))?.is_truthy()? {
        let secs = started.elapsed().as_secs_f64();
        logger.call_method1(
            "info",
            (
                "%s: %s regression, %d demonstrations, %d samples (%.2f s)",
                what,
                regression,
                n_demos,
                report.n_samples,
                secs,
            ),
        )?;
    }
    Ok(())
}

pub fn report_to_dict<'py>(py: Python<'py>, r: &FitReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("n_samples", r.n_samples)?;
    d.set_item("forcing_rms", conv::to_array1(py, &r.forcing_rms))?;
    d.set_item("spread", conv::to_array1(py, &r.spread))?;
    d.set_item("replay_error", conv::to_array1(py, &r.replay_error))?;
    if let Some((j, e)) = r
        .replay_error
        .iter()
        .enumerate()
        .filter(|(_, e)| **e > crate::dmp::POOR_FIT)
        .max_by(|a, b| a.1.total_cmp(b.1))
    {
        let msg = format!(
            "poor fit: demonstration {j} is replayed with a relative RMS error of {:.1} % of its range \
             (above {:.0} %); use more kernels (n_basis) or a smoother demonstration",
            100.0 * e,
            100.0 * crate::dmp::POOR_FIT
        );
        let msg = std::ffi::CString::new(msg).unwrap_or_default();
        PyErr::warn(
            py,
            &py.get_type::<pyo3::exceptions::PyUserWarning>(),
            &msg,
            1,
        )?;
    }
    Ok(d)
}

/// `n_dims` (default 1) and `n_basis` (default `basis`) as counts.
fn sizes(
    n_dims: Option<&Bound<'_, PyAny>>,
    n_basis: Option<&Bound<'_, PyAny>>,
    basis: usize,
) -> PyResult<(usize, usize)> {
    Ok((
        conv::opt_count(n_dims, "n_dims", "count")?.unwrap_or(1),
        conv::opt_count(n_basis, "n_basis", "count")?.unwrap_or(basis),
    ))
}

pub fn execution(
    phase_mode: &str,
    alpha_err: f64,
    gamma_err: f64,
    scheme: &str,
    substeps: Option<&Bound<'_, PyAny>>,
) -> PyResult<Execution> {
    let substeps = conv::opt_count(substeps, "substeps", "count")?.unwrap_or(1);
    Ok(Execution {
        phase_mode: PhaseMode::from_name(phase_mode)?,
        feedback: Feedback {
            alpha_err,
            gamma_err,
        },
        step: StepConfig {
            scheme: Scheme::from_name(scheme)?,
            substeps,
        },
    })
}

/// The `#[pymethods]` block of a DMP class: its own methods plus those shared by both classes
/// (the core type is `Dmp<S>` for both, so one body serves both).
macro_rules! dmp_pymethods {
    ($ty:ident, { $($own:tt)* }) => {
        #[pymethods]
        impl $ty {
        $($own)*

        /// Number of DoFs (int, >= 1).
        #[getter]
        fn n_dims(&self) -> usize {
            self.inner.n_dims()
        }

        /// Kernels per DoF (int, >= 1).
        #[getter]
        fn n_basis(&self) -> usize {
            self.inner.n_basis()
        }

        /// Weights, shape (n_dims, n_basis). Settable.
        #[getter]
        fn weights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
            conv::to_array2(py, self.inner.weights().to_vec(), self.inner.n_dims(), self.inner.n_basis())
        }

        #[setter]
        fn set_weights(&mut self, w: &Bound<'_, PyAny>) -> PyResult<()> {
            let (v, _, _) = conv::matrix(w, "weights", Some(self.inner.n_dims()), Some(self.inner.n_basis()))?;
            self.inner.set_weights(&v)?;
            self.configured = true;
            Ok(())
        }

        /// Goal g (m), shape (n_dims,). Settable mid-run.
        #[getter]
        fn goal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
            conv::to_array1(py, self.inner.goal())
        }

        #[setter(goal)]
        fn set_goal_py(&mut self, g: &Bound<'_, PyAny>) -> PyResult<()> {
            let v = conv::vector(g, "goal", self.inner.n_dims())?;
            self.inner.set_goal(&v)?;
            self.configured = true;
            Ok(())
        }

        /// Start of the current movement (m), shape (n_dims,).
        #[getter]
        fn start<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
            conv::to_array1(py, self.inner.start())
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

        /// Current position x (m), shape (n_dims,).
        #[getter]
        fn position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
            conv::to_array1(py, self.inner.position())
        }

        /// Current velocity (m/s), shape (n_dims,).
        #[getter]
        fn velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
            conv::to_array1(py, self.inner.velocity())
        }

        /// Current acceleration (m/s^2), shape (n_dims,).
        #[getter]
        fn acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
            conv::to_array1(py, self.inner.acceleration())
        }

        /// Current phase of every DoF (s_k, or phi_k in rad), shape (n_dims,).
        #[getter]
        fn phase<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
            conv::to_array1(py, self.inner.phase())
        }

        /// Time since the last reset (s).
        #[getter]
        fn time(&self) -> f64 {
            self.inner.time()
        }

        /// Phase mode: 'per_dof' or 'shared'.
        #[getter]
        fn phase_mode(&self) -> &'static str {
            self.inner.execution().phase_mode.name()
        }

        /// Integration scheme: 'euler' or 'rk4'.
        #[getter]
        fn scheme(&self) -> &'static str {
            self.inner.execution().step.scheme.name()
        }

        /// Restart at ``start`` (default: the start of the last movement) towards ``goal``
        /// (default: unchanged) with initial ``velocity`` (m/s, default 0); phase and time reset.
        ///
        /// Parameters
        /// ----------
        /// start : array_like, shape (n_dims,), optional
        ///     Start position (m), finite, within ``MAX_STATE``.
        /// goal : array_like, shape (n_dims,), optional
        ///     Goal (m), finite, within ``MAX_STATE``.
        /// velocity : array_like, shape (n_dims,), optional
        ///     Initial velocity (m/s); default at rest.
        /// y0 : array_like, optional
        ///     Deprecated alias of ``start`` (DeprecationWarning); not with ``start``.
        ///
        /// Raises
        /// ------
        /// InvalidArgumentError
        ///     A wrong shape or a non-finite or out-of-range entry (named by argument and
        ///     index), or both ``start`` and ``y0``. Nothing changes then.
        #[pyo3(signature = (start=None, goal=None, velocity=None, *, y0=None))]
        fn reset(
            &mut self,
            py: Python<'_>,
            start: Option<&Bound<'_, PyAny>>,
            goal: Option<&Bound<'_, PyAny>>,
            velocity: Option<&Bound<'_, PyAny>>,
            y0: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<()> {
            let n = self.inner.n_dims();
            let start = deprecated_alias(py, start, "start", y0, "y0")?;
            let start = start.map(|v| conv::vector(v, "start", n)).transpose()?;
            let goal = goal.map(|v| conv::vector(v, "goal", n)).transpose()?;
            let vel = velocity.map(|v| conv::vector(v, "velocity", n)).transpose()?;
            self.inner.reset(start.as_deref(), goal.as_deref(), vel.as_deref())?;
            self.configured |= start.is_some() || goal.is_some() || vel.is_some();
            Ok(())
        }

        /// Advance by one step.
        ///
        /// Parameters
        /// ----------
        /// dt : float, default 0.001
        ///     Step (s), finite and > 0.
        /// measured : array_like, shape (n_dims,), optional
        ///     The measured position x~ (m) of the feedback of eqs (13)-(14).
        ///
        /// Returns
        /// -------
        /// position, velocity, acceleration : ndarray, shape (n_dims,)
        ///     m, m/s and m/s^2 after the step.
        ///
        /// Raises
        /// ------
        /// InvalidArgumentError
        ///     A bad ``dt`` or ``measured``.
        /// DivergenceError
        ///     The state left ``MAX_STATE`` or an output became non-finite.
        #[pyo3(signature = (dt=0.001, measured=None))]
        fn step<'py>(
            &mut self,
            py: Python<'py>,
            #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
            measured: Option<&Bound<'py, PyAny>>,
        ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
            let m = measured
                .map(|v| conv::vector(v, "measured", self.inner.n_dims()))
                .transpose()?;
            self.inner.step(dt, m.as_deref())?;
            Ok((
                conv::to_array1(py, self.inner.position()),
                conv::to_array1(py, self.inner.velocity()),
                conv::to_array1(py, self.inner.acceleration()),
            ))
        }

        /// The step of :meth:`step`, written into ``out`` instead of three new arrays. Nothing
        /// is allocated per call (the step for loops driven from Python at kHz rates).
        ///
        /// Parameters
        /// ----------
        /// out : ndarray, shape (3, n_dims)
        ///     Writeable, C-contiguous float64: receives the position (m), velocity (m/s) and
        ///     acceleration (m/s^2) after the step in its rows.
        /// dt : float, default 0.001
        ///     Step (s), finite and > 0.
        /// measured : array_like, shape (n_dims,), optional
        ///     The measured position x~ (m) of the feedback of eqs (13)-(14); read in place when
        ///     it is a C-contiguous float64 array.
        ///
        /// Raises
        /// ------
        /// InvalidArgumentError
        ///     An ``out`` of another shape, dtype or layout, or not writeable (checked before
        ///     the step, so a refused call changes nothing); a bad ``dt`` or ``measured``.
        /// DivergenceError
        ///     The state left ``MAX_STATE`` or an output became non-finite.
        #[pyo3(signature = (out, dt=0.001, measured=None))]
        fn step_into(
            &mut self,
            out: &Bound<'_, PyAny>,
            #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
            measured: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<()> {
            let n = self.inner.n_dims();
            let target = into::out_array(out, &[3, n])?;
            let m = into::Measured::read(measured, &[n], |m| conv::vector(m, "measured", n))?;
            self.inner.step(dt, m.values())?;
            into::write(
                target,
                &[self.inner.position(), self.inner.velocity(), self.inner.acceleration()],
            );
            Ok(())
        }

        /// Run open loop from the current state, with the GIL released; Ctrl-C stops it within
        /// about 20 ms (KeyboardInterrupt, the DMP left where it stopped).
        ///
        /// Parameters
        /// ----------
        /// dt : float, default 0.001
        ///     Step (s), finite and > 0.
        /// n_steps : int, optional
        ///     Steps to run; not with ``duration``.
        /// duration : float, optional
        ///     Seconds to run, rounded to whole steps; with neither, the learned movement's
        ///     duration (discrete) or period (periodic).
        /// record_every : int, default 1
        ///     Steps between recorded rows: the current state, the state after every
        ///     ``record_every``-th step and after the last step are kept (the same rows, bit for
        ///     bit, as the full record's rows 0, k, 2k, ... and its last).
        ///
        /// Returns
        /// -------
        /// Rollout
        ///     ``n_steps + 1`` samples (fewer with ``record_every``), the current state first.
        ///
        /// Raises
        /// ------
        /// InvalidArgumentError
        ///     A bad argument, or a record over ``MAX_RECORD_VALUES``.
        /// DivergenceError
        ///     The DMP diverged; its ``record`` holds the rows up to the last finite state.
        #[pyo3(signature = (dt=0.001, n_steps=None, duration=None, *, record_every=None))]
        fn rollout(
            &mut self,
            py: Python<'_>,
            #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
            n_steps: Option<&Bound<'_, PyAny>>,
            #[pyo3(from_py_with = crate::py::conv::opt_real::duration)] duration: Option<f64>,
            record_every: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<Rollout> {
            crate::integrate::check_dt(dt)?;
            let n_steps = conv::opt_count(n_steps, "n_steps", "count")?;
            let every = conv::opt_count(record_every, "record_every", "count")?.unwrap_or(1);
            let steps = conv::rollout_steps(n_steps, duration, || self.default_duration(), dt)?;
            let rows = crate::dmp::check_recording(steps, every, self.inner.record_width())?;
            let inner = &mut self.inner;
            let mut record = CoreRollout::with_capacity(inner.n_dims(), rows);
            let result = super::interrupt::chunked(py, steps, |done, n| {
                if done == 0 {
                    inner.rollout_start(dt, every, &mut record)?;
                }
                inner.rollout_span(dt, done, n, steps, every, &mut record)
            })?;
            with_partial_record(py, result, record, rollout_to_py)
        }
        }
    };
}

/// A discrete DMP over ``n_dims`` Cartesian DoFs (eqs 1-4, feedback eqs 12-14).
///
/// Parameters
/// ----------
/// n_dims : int, default 1
///     DoFs, >= 1 (the weights n_dims x n_basis within a size bound).
/// n_basis : int, default 50
///     Gaussian kernels per DoF, 1 to 1000 (MAX_BASIS).
/// alpha : float, default 25.0
///     Damping of the transformation system (eq 1), dimensionless, in GAIN_RANGE (1e-9 to 1e9).
/// beta : float, optional
///     Stiffness relative to alpha, in GAIN_RANGE; default ``alpha / 4`` (critically damped).
/// gamma : float, optional
///     Decay of the canonical system (eq 4), 1e-9 to 700 (the phase at ``t = tau``, exp(-gamma),
///     stays a normal float); default ln(100) (phase 0.01 at ``t = tau``).
/// tau : float, optional
///     Time constant (s), > 0; default 1 s, replaced by the first demonstration's duration
///     on :meth:`fit` unless given here.
/// formulation : {'paper', 'ijspeert2013', 'pastor2009'}, default 'paper'
///     The forcing formulation (the paper's eq 3, or with the ``(g - x0)`` factor, or Pastor
///     2009's).
/// overlap : float, default 0.5
///     Value at which neighbouring kernels cross, in (0, 1).
/// phase_mode : {'per_dof', 'shared'}, default 'per_dof'
///     One phase per DoF or one shared phase.
/// alpha_err, gamma_err : float, default 0.0
///     Tracking feedback gains of eqs (13)-(14) (dimensionless, 1/m^2), 0 to 1e9.
/// scheme : {'euler', 'rk4'}, default 'euler'
///     Fixed-step integration.
/// substeps : int, default 1
///     Integration substeps per step (1 to 1000).
///
/// Raises
/// ------
/// InvalidArgumentError
///     A value out of its range (named).
#[pyclass(module = "coopdmp._core")]
pub struct DiscreteDMP {
    pub(super) inner: DiscreteDmp,
    tau_given: bool,
    /// Fitted, loaded or given weights, a goal or a start by the user: a DMP that stands still
    /// (`is_unfitted`) on purpose; a team refuses only one that is neither (a `NotFittedError`).
    pub(super) configured: bool,
    /// A demonstration being recorded (between `begin_stream` and `end_stream`).
    stream: Option<DemoStream>,
}

impl DiscreteDMP {
    /// Wraps a core DMP (e.g. a loaded one); its tau counts as given.
    pub(super) fn wrap(inner: DiscreteDmp) -> Self {
        DiscreteDMP {
            inner,
            tau_given: true,
            configured: true,
            stream: None,
        }
    }
}

impl DiscreteDMP {
    pub(super) fn default_duration(&self) -> f64 {
        self.inner.duration()
    }
}

dmp_pymethods!(DiscreteDMP, {
    #[new]
    #[pyo3(signature = (n_dims=None, n_basis=None, *, alpha=25.0, beta=None, gamma=None, tau=None,
        formulation="paper", overlap=0.5, phase_mode="per_dof", alpha_err=0.0, gamma_err=0.0,
        scheme="euler", substeps=None),
        text_signature = "(n_dims=1, n_basis=50, *, alpha=25.0, beta=None, gamma=None, tau=None, \
            formulation='paper', overlap=0.5, phase_mode='per_dof', alpha_err=0.0, gamma_err=0.0, \
            scheme='euler', substeps=1)")]
    fn new(
        n_dims: Option<&Bound<'_, PyAny>>,
        n_basis: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = crate::py::conv::real::alpha)] alpha: f64,
        #[pyo3(from_py_with = crate::py::conv::opt_real::beta)] beta: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::gamma)] gamma: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::tau)] tau: Option<f64>,
        formulation: &str,
        #[pyo3(from_py_with = crate::py::conv::real::overlap)] overlap: f64,
        phase_mode: &str,
        #[pyo3(from_py_with = crate::py::conv::real::alpha_err)] alpha_err: f64,
        #[pyo3(from_py_with = crate::py::conv::real::gamma_err)] gamma_err: f64,
        scheme: &str,
        substeps: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (n_dims, n_basis) = sizes(n_dims, n_basis, 50)?;
        let params = DiscreteParams {
            n_dims,
            n_basis,
            transformation: Transformation {
                alpha,
                beta: beta.unwrap_or(alpha / 4.0),
                tau: tau.unwrap_or(1.0),
            },
            gamma: gamma.unwrap_or(100f64.ln()),
            formulation: Formulation::from_name(formulation)?,
            overlap,
            execution: execution(phase_mode, alpha_err, gamma_err, scheme, substeps)?,
        };
        Ok(DiscreteDMP {
            inner: DiscreteDmp::new(&params)?,
            tau_given: tau.is_some(),
            configured: false,
            stream: None,
        })
    }

    /// The paper's Table I parameters (alpha = 5, beta = 0.01, gamma = 0.01, tau = 1/20 s: Table
    /// I's "tau = 20 1/s" read as the rate 1/tau).
    ///
    /// Parameters
    /// ----------
    /// n_dims : int, default 1
    ///     DoFs, >= 1.
    /// n_basis : int, default 50
    ///     Gaussian kernels per DoF, 1 to 1000 (MAX_BASIS).
    ///
    /// Returns
    /// -------
    /// DiscreteDMP
    ///     Unfitted (zero weights), the paper's other settings at the constructor's defaults.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A count out of its range.
    #[staticmethod]
    #[pyo3(signature = (n_dims=None, n_basis=None), text_signature = "(n_dims=1, n_basis=50)")]
    fn paper(
        n_dims: Option<&Bound<'_, PyAny>>,
        n_basis: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (n_dims, n_basis) = sizes(n_dims, n_basis, 50)?;
        let mut d = DiscreteDMP::wrap(DiscreteDmp::new(&DiscreteParams::paper(n_dims, n_basis))?);
        d.configured = false;
        Ok(d)
    }

    /// Learn the forcing term from one demonstration or several.
    ///
    /// Unless ``tau`` was given to the constructor, tau becomes the first demonstration's
    /// duration. Start and goal become the first demonstration's first and last samples.
    ///
    /// Parameters
    /// ----------
    /// t : array_like, shape (T,), or a list of them
    ///     Sample times (s), increasing.
    /// y : array_like, shape (T, n_dims), or a list of them
    ///     Positions (m).
    /// yd, ydd : array_like, shape (T, n_dims), optional
    ///     Velocities (m/s) and accelerations (m/s^2), both or neither; default finite
    ///     differences.
    /// regression : {'ridge', 'lwr', 'lwpr'}, default 'ridge'
    ///     'lwpr' is the paper's learner: one LWPR model per DoF replaces the kernels.
    /// ridge : float, default 1e-9
    ///     Relative ridge regularisation (ridge and lwr).
    /// lwpr : dict, optional
    ///     :class:`Lwpr` parameters over the kernel-budget defaults (as many fields as
    ///     ``n_basis``; see docs/learning.md).
    /// progress : bool or callable, default False
    ///     True: a progress bar over the demonstrations (tqdm if installed, else a stderr line);
    ///     a callable: called as ``progress(done, total)`` as demonstrations are learned. An
    ///     'lwpr' fit, which learns one demonstration after another, also logs its progress at
    ///     INFO level to the ``"coopdmp"`` logger when that is enabled (see
    ///     :mod:`coopdmp.progress`); 'ridge' and 'lwr' learn all at once in one solve. The fit
    ///     is the same either way.
    ///
    /// Returns
    /// -------
    /// FitReport
    ///     ``n_samples``; ``forcing_rms`` and ``spread`` per DoF; ``replay_error`` per
    ///     demonstration (see :class:`coopdmp.types.FitReport`). The fit's summary goes to the
    ///     ``coopdmp`` logger as one INFO record at the end (after an 'lwpr' fit's progress).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A bad shape, a non-finite sample, times not increasing, an unknown regression, a
    ///     ``progress`` that is neither a bool nor a callable.
    ///
    /// Warns
    /// -----
    /// UserWarning
    ///     A replay error above 5 % (a poor fit: more kernels or a smoother demonstration).
    #[pyo3(signature = (t, y, yd=None, ydd=None, *, regression="ridge", ridge=1e-9, lwpr=None,
        progress=None), text_signature = "(self, t, y, yd=None, ydd=None, *, regression='ridge', \
        ridge=1e-09, lwpr=None, progress=False)")]
    fn fit<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        y: &Bound<'py, PyAny>,
        yd: Option<&Bound<'py, PyAny>>,
        ydd: Option<&Bound<'py, PyAny>>,
        regression: &str,
        #[pyo3(from_py_with = crate::py::conv::real::ridge)] ridge: f64,
        lwpr: Option<&Bound<'py, PyDict>>,
        progress: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let asked = super::progress::argument(py, progress)?.is_truthy()?;
        let demos = demos(t, y, yd, ydd, self.inner.n_dims())?;
        let opts = FitOptions {
            regression: self::regression(regression, ridge, lwpr, self.inner.n_basis())?,
            tau_from_demo: !self.tau_given,
        };
        // LWPR learns demonstration after demonstration, minutes for many long ones: it reports
        // each (the logger, and the bar or callable if asked); the one-solve regressions report
        // only when asked, besides the one record below.
        let reporter = if asked || matches!(opts.regression, Regression::Lwpr(_)) {
            super::progress::reporter(py, progress, "DiscreteDMP.fit", demos.len())?
        } else {
            None
        };
        let started = std::time::Instant::now();
        let report = match &reporter {
            None => {
                let inner = &mut self.inner;
                py.detach(|| inner.fit(&demos, &opts))?
            }
            Some(rep) => {
                // On a copy, so that a Ctrl-C (raised once the fit has ended) leaves the DMP as
                // it was, like a failed fit.
                let learned = std::sync::atomic::AtomicUsize::new(0);
                let mut trial = self.inner.clone();
                let report = super::progress::supervised_reporting(py, rep, &learned, || {
                    trial.fit_counted(&demos, &opts, &learned)
                })??;
                self.inner = trial;
                report
            }
        };
        self.configured = true;
        log_fit(
            py,
            "DiscreteDMP.fit",
            regression,
            demos.len(),
            &report,
            started,
        )?;
        report_to_dict(py, &report)
    }

    /// Start learning the forcing term by LWPR from a demonstration recorded now, sample by
    /// sample (:meth:`stream_sample`, then :meth:`end_stream`). The DMP is unchanged until
    /// :meth:`end_stream`.
    ///
    /// Parameters
    /// ----------
    /// duration : float, optional
    ///     The expected length of the recording (s), finite and > 0; it becomes tau. Default:
    ///     tau as given to the constructor, or else the current one.
    /// lwpr : dict, optional
    ///     :class:`Lwpr` parameters over the kernel-budget defaults (see docs/learning.md).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A bad ``duration``, an unknown or out-of-range LWPR parameter.
    #[pyo3(signature = (duration=None, *, lwpr=None))]
    fn begin_stream(
        &mut self,
        #[pyo3(from_py_with = crate::py::conv::opt_real::duration)] duration: Option<f64>,
        lwpr: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<()> {
        let opts = StreamOptions {
            lwpr: params_over(LwprParams::for_kernels(self.inner.n_basis()), lwpr)?,
            duration,
        };
        self.stream = Some(self.inner.begin_stream(&opts)?);
        Ok(())
    }

    /// Learn one recorded sample of the stream begun by :meth:`begin_stream`.
    ///
    /// Parameters
    /// ----------
    /// t : float
    ///     Time (s), finite, increasing from sample to sample.
    /// y : array_like, shape (n_dims,)
    ///     Position (m), finite.
    /// yd, ydd : array_like, shape (n_dims,), optional
    ///     Velocity (m/s) and acceleration (m/s^2), both or neither; default online finite
    ///     differences.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     No stream begun, a bad shape or a non-finite value, a time not after the last one.
    #[pyo3(signature = (t, y, yd=None, ydd=None))]
    fn stream_sample(
        &mut self,
        #[pyo3(from_py_with = crate::py::conv::real::t)] t: f64,
        y: &Bound<'_, PyAny>,
        yd: Option<&Bound<'_, PyAny>>,
        ydd: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let n = self.inner.n_dims();
        let yv = conv::vector(y, "y", n)?;
        let ydv = yd.map(|v| conv::vector(v, "yd", n)).transpose()?;
        let yddv = ydd.map(|v| conv::vector(v, "ydd", n)).transpose()?;
        let stream = self
            .stream
            .as_mut()
            .ok_or_else(|| invalid("stream_sample", "a stream begun by begin_stream()", "none"))?;
        Ok(stream.sample(t, &yv, ydv.as_deref(), yddv.as_deref())?)
    }

    /// End the recording: the DMP gets the learned forcing term, start = first sample, goal =
    /// last. Returns a dict like :meth:`fit` (``forcing_rms`` is the online error of each sample
    /// before it was learned). On error the stream is kept, so more samples can follow.
    fn end_stream<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let stream = self
            .stream
            .take()
            .ok_or_else(|| invalid("end_stream", "a stream begun by begin_stream()", "none"))?;
        match stream.clone().finish(&mut self.inner) {
            Ok(report) => {
                self.tau_given = true;
                self.configured = true;
                report_to_dict(py, &report)
            }
            Err(e) => {
                self.stream = Some(stream);
                Err(e.into())
            }
        }
    }

    /// What represents the forcing term: 'rbf' (weights) or 'lwpr'.
    #[getter]
    fn forcing_model(&self) -> &'static str {
        match self.inner.shape().forcing_model() {
            ForcingModel::Rbf => "rbf",
            ForcingModel::Lwpr(_) => "lwpr",
        }
    }

    /// The LWPR models (copies), one per DoF, of a DMP learned with 'lwpr'; empty otherwise.
    #[getter]
    fn lwpr_models(&self) -> Vec<PyLwpr> {
        match self.inner.shape().forcing_model() {
            ForcingModel::Rbf => Vec::new(),
            ForcingModel::Lwpr(m) => m
                .models()
                .iter()
                .map(|l| PyLwpr { inner: l.clone() })
                .collect(),
        }
    }

    /// Time constant tau (s) of ``tau z' = ...``. Settable: doubling it plays the same path twice
    /// as slowly.
    #[getter]
    fn tau(&self) -> f64 {
        self.inner.transformation().tau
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

    /// Kernel centres in the phase s (decreasing), shape (n_basis,).
    #[getter]
    fn centres<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.shape().basis().centres())
    }

    /// Kernel widths h (eq 3), shape (n_basis,).
    #[getter]
    fn widths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.shape().basis().widths())
    }

    /// Nominal duration (s) of the learned movement at the current tau.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }

    fn __repr__(&self) -> String {
        format!(
            "DiscreteDMP(n_dims={}, n_basis={}, formulation='{}', tau={})",
            self.inner.n_dims(),
            self.inner.n_basis(),
            self.inner.shape().formulation.name(),
            self.inner.transformation().tau
        )
    }
});

/// A periodic DMP over ``n_dims`` DoFs (eqs 5-8, feedback eqs 12-14 on the phase phi).
///
/// Parameters
/// ----------
/// n_dims : int, default 1
///     DoFs, >= 1 (the weights n_dims x n_basis within a size bound).
/// n_basis : int, default 25
///     von Mises kernels per DoF, 1 to 1000 (MAX_BASIS).
/// alpha : float, default 25.0
///     Damping of the transformation system (eq 6), in GAIN_RANGE (1e-9 to 1e9).
/// beta : float, optional
///     Stiffness relative to alpha, in GAIN_RANGE; default ``alpha / 4``.
/// omega : float, optional
///     Frequency Omega (rad/s, eq 8), > 0; default 2 pi, or estimated by :meth:`fit` when
///     not given.
/// overlap : float, default 0.5
///     Value at which neighbouring kernels cross, in (0, 1).
/// phase_mode : {'per_dof', 'shared'}, default 'per_dof'
///     One phase per DoF or one shared phase.
/// alpha_err, gamma_err : float, default 0.0
///     Tracking feedback gains of eqs (13)-(14), 0 to 1e9.
/// scheme : {'euler', 'rk4'}, default 'euler'
///     Fixed-step integration.
/// substeps : int, default 1
///     Integration substeps per step (1 to 1000).
///
/// Raises
/// ------
/// InvalidArgumentError
///     A value out of its range (named).
#[pyclass(module = "coopdmp._core")]
pub struct PeriodicDMP {
    pub(super) inner: PeriodicDmp,
    omega_given: bool,
    /// As [`DiscreteDMP`]'s.
    pub(super) configured: bool,
}

impl PeriodicDMP {
    /// Wraps a core DMP (e.g. a loaded one); its omega counts as given.
    pub(super) fn wrap(inner: PeriodicDmp) -> Self {
        PeriodicDMP {
            inner,
            omega_given: true,
            configured: true,
        }
    }

    pub(super) fn default_duration(&self) -> f64 {
        self.inner.period()
    }
}

dmp_pymethods!(PeriodicDMP, {
    #[new]
    #[pyo3(signature = (n_dims=None, n_basis=None, *, alpha=25.0, beta=None, omega=None,
        overlap=0.5, phase_mode="per_dof", alpha_err=0.0, gamma_err=0.0, scheme="euler",
        substeps=None),
        text_signature = "(n_dims=1, n_basis=25, *, alpha=25.0, beta=None, omega=None, \
            overlap=0.5, phase_mode='per_dof', alpha_err=0.0, gamma_err=0.0, scheme='euler', \
            substeps=1)")]
    fn new(
        n_dims: Option<&Bound<'_, PyAny>>,
        n_basis: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = crate::py::conv::real::alpha)] alpha: f64,
        #[pyo3(from_py_with = crate::py::conv::opt_real::beta)] beta: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::omega)] omega: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::real::overlap)] overlap: f64,
        phase_mode: &str,
        #[pyo3(from_py_with = crate::py::conv::real::alpha_err)] alpha_err: f64,
        #[pyo3(from_py_with = crate::py::conv::real::gamma_err)] gamma_err: f64,
        scheme: &str,
        substeps: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (n_dims, n_basis) = sizes(n_dims, n_basis, 25)?;
        let params = PeriodicParams {
            n_dims,
            n_basis,
            alpha,
            beta: beta.unwrap_or(alpha / 4.0),
            omega: omega.unwrap_or(2.0 * std::f64::consts::PI),
            overlap,
            execution: execution(phase_mode, alpha_err, gamma_err, scheme, substeps)?,
        };
        Ok(PeriodicDMP {
            inner: PeriodicDmp::new(&params)?,
            omega_given: omega.is_some(),
            configured: false,
        })
    }

    /// The paper's Table I parameters (alpha = 5, beta = 0.01, Omega = 1 rad/s).
    ///
    /// Parameters
    /// ----------
    /// n_dims : int, default 1
    ///     DoFs, >= 1.
    /// n_basis : int, default 25
    ///     Von Mises kernels per DoF, 1 to 1000 (MAX_BASIS).
    ///
    /// Returns
    /// -------
    /// PeriodicDMP
    ///     Unfitted (zero weights), the paper's other settings at the constructor's defaults.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A count out of its range.
    #[staticmethod]
    #[pyo3(signature = (n_dims=None, n_basis=None), text_signature = "(n_dims=1, n_basis=25)")]
    fn paper(
        n_dims: Option<&Bound<'_, PyAny>>,
        n_basis: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (n_dims, n_basis) = sizes(n_dims, n_basis, 25)?;
        let mut d = PeriodicDMP::wrap(PeriodicDmp::new(&PeriodicParams::paper(n_dims, n_basis))?);
        d.configured = false;
        Ok(d)
    }

    /// Learn from one periodic demonstration or several (each starting at the same point of the
    /// cycle).
    ///
    /// Parameters
    /// ----------
    /// t : array_like, shape (T,), or a list of them
    ///     Sample times (s), increasing.
    /// y : array_like, shape (T, n_dims), or a list of them
    ///     Positions (m).
    /// yd, ydd : array_like, shape (T, n_dims), optional
    ///     Velocities (m/s) and accelerations (m/s^2), both or neither; default finite
    ///     differences.
    /// omega : float, optional
    ///     The demonstration's frequency (rad/s), > 0; default the constructor's ``omega`` if
    ///     one was given, else estimated from the data (needs about 1.5 cycles).
    /// regression : {'ridge', 'lwr'}, default 'ridge'
    ///     The batch regression of the kernel weights.
    /// ridge : float, default 1e-9
    ///     Relative ridge regularisation.
    ///
    /// Returns
    /// -------
    /// FitReport
    ///     As :meth:`DiscreteDMP.fit`'s (see :class:`coopdmp.types.FitReport`). One INFO record
    ///     goes to the ``coopdmp`` logger.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A bad shape, a non-finite sample, times not increasing, an unknown regression, an
    ///     ``omega`` that is not finite and > 0 or that cannot be estimated.
    #[pyo3(signature = (t, y, yd=None, ydd=None, *, omega=None, regression="ridge", ridge=1e-9))]
    fn fit<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        y: &Bound<'py, PyAny>,
        yd: Option<&Bound<'py, PyAny>>,
        ydd: Option<&Bound<'py, PyAny>>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::omega)] omega: Option<f64>,
        regression: &str,
        #[pyo3(from_py_with = crate::py::conv::real::ridge)] ridge: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let demos = demos(t, y, yd, ydd, self.inner.n_dims())?;
        let omega = omega.or(if self.omega_given {
            Some(self.inner.omega())
        } else {
            None
        });
        let opts = PeriodicFitOptions {
            regression: self::regression(regression, ridge, None, self.inner.n_basis())?,
            omega,
        };
        let inner = &mut self.inner;
        let started = std::time::Instant::now();
        let report = py.detach(|| inner.fit(&demos, &opts))?;
        self.configured = true;
        log_fit(
            py,
            "PeriodicDMP.fit",
            regression,
            demos.len(),
            &report,
            started,
        )?;
        report_to_dict(py, &report)
    }

    /// Frequency Omega (rad/s). Settable.
    #[getter]
    fn omega(&self) -> f64 {
        self.inner.omega()
    }

    #[setter]
    fn set_omega(
        &mut self,
        #[pyo3(from_py_with = crate::py::conv::real::omega)] omega: f64,
    ) -> PyResult<()> {
        self.inner.set_omega(omega)?;
        self.omega_given = true;
        Ok(())
    }

    /// Period 2 pi / Omega (s).
    #[getter]
    fn period(&self) -> f64 {
        self.inner.period()
    }

    /// Amplitude r per DoF (eq 5), 1 = as demonstrated. Settable.
    #[getter]
    fn amplitude<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.amplitude())
    }

    #[setter]
    fn set_amplitude(&mut self, r: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = conv::vector(r, "amplitude", self.inner.n_dims())?;
        self.inner.set_amplitude(&v)?;
        self.configured = true;
        Ok(())
    }

    /// Kernel centres in phi (rad), shape (n_basis,).
    #[getter]
    fn centres<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, self.inner.shape().basis().centres())
    }

    fn __repr__(&self) -> String {
        format!(
            "PeriodicDMP(n_dims={}, n_basis={}, omega={})",
            self.inner.n_dims(),
            self.inner.n_basis(),
            self.inner.omega()
        )
    }
});

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<DiscreteDMP>()?;
    m.add_class::<PeriodicDMP>()?;
    m.add_class::<Rollout>()?;
    Ok(())
}
