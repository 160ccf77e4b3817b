//! `PeriodicQuaternionDMP`: the rhythmic orientation DMP.

use super::{
    opt_quat, orientation_demos, orientation_report, orientation_rollout_dict, quat_arg, to_array,
    with_record, Array,
};
use crate::dmp::{Feedback, PeriodicFitOptions};
use crate::orientation::{OrientationRollout, PeriodicQuaternionDmp, PeriodicQuaternionParams};
use crate::py::conv;
use crate::py::dmp::regression;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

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
///     Damping (eq 6), in GAIN_RANGE (1e-9 to 1e9).
/// beta : float, optional
///     Stiffness relative to alpha, in GAIN_RANGE; default ``alpha / 4``.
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
    pub(crate) inner: PeriodicQuaternionDmp,
    omega_given: bool,
}

impl PeriodicQuaternionDMP {
    /// Wraps a core DMP (a loaded one); its omega counts as given.
    pub(crate) fn wrap(inner: PeriodicQuaternionDmp) -> Self {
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
        #[pyo3(from_py_with = crate::py::conv::real::alpha)] alpha: f64,
        #[pyo3(from_py_with = crate::py::conv::opt_real::beta)] beta: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::omega)] omega: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::real::overlap)] overlap: f64,
        #[pyo3(from_py_with = crate::py::conv::real::alpha_err)] alpha_err: f64,
        #[pyo3(from_py_with = crate::py::conv::real::gamma_err)] gamma_err: f64,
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
        #[pyo3(from_py_with = crate::py::conv::opt_real::omega)] omega: Option<f64>,
        regression: &str,
        #[pyo3(from_py_with = crate::py::conv::real::ridge)] ridge: f64,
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
