//! `QuaternionDMP`: the discrete orientation DMP.

use super::{
    opt_quat, orientation_demos, orientation_report, orientation_rollout_dict, quat_arg, to_array,
    transformation, with_record, Array,
};
use crate::dmp::{Feedback, FitOptions, Formulation};
use crate::orientation::{OrientationRollout, QuaternionDmp, QuaternionParams};
use crate::py::conv;
use crate::py::dmp::regression;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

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
///     Damping (eq 1), dimensionless, in GAIN_RANGE (1e-9 to 1e9).
/// beta : float, optional
///     Stiffness relative to alpha, in GAIN_RANGE; default ``alpha / 4``.
/// gamma : float, optional
///     Decay of the phase (eq 4), 1e-9 to 700; default ln(100).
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
    pub(crate) inner: QuaternionDmp,
    tau_given: bool,
}

impl QuaternionDMP {
    /// Wraps a core DMP (a loaded one); its tau counts as given.
    pub(crate) fn wrap(inner: QuaternionDmp) -> Self {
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
        #[pyo3(from_py_with = crate::py::conv::real::alpha)] alpha: f64,
        #[pyo3(from_py_with = crate::py::conv::opt_real::beta)] beta: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::gamma)] gamma: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::tau)] tau: Option<f64>,
        formulation: &str,
        #[pyo3(from_py_with = crate::py::conv::real::overlap)] overlap: f64,
        #[pyo3(from_py_with = crate::py::conv::real::alpha_err)] alpha_err: f64,
        #[pyo3(from_py_with = crate::py::conv::real::gamma_err)] gamma_err: f64,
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
    /// regression : {'ridge', 'lwr', 'lwpr'}, default 'ridge'
    ///     The regression of the weights; 'lwpr' (the paper's learner) replaces the kernels by
    ///     one LWPR model per rotation component, as for :meth:`DiscreteDMP.fit`.
    /// ridge : float, default 1e-9
    ///     Relative ridge regularisation (ridge and lwr).
    /// lwpr : dict, optional
    ///     :class:`Lwpr` parameters over the kernel-budget defaults (as many fields as
    ///     ``n_basis``; see docs/learning.md); only with ``regression='lwpr'``.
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
    ///     A bad shape, a non-finite or non-unit sample (named by index), times not increasing,
    ///     LWPR parameters without ``regression='lwpr'``.
    #[pyo3(signature = (t, q, *, regression="ridge", ridge=1e-9, lwpr=None))]
    fn fit<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        regression: &str,
        #[pyo3(from_py_with = crate::py::conv::real::ridge)] ridge: f64,
        lwpr: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let demos = orientation_demos(t, q)?;
        let opts = FitOptions {
            regression: self::regression(regression, ridge, lwpr, self.inner.n_basis())?,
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
