//! `Lwpr`: conversion around [`crate::dmp::lwpr::Lwpr`], no math.

use super::conv;
use super::errors::invalid;
use crate::dmp::lwpr::{Lwpr as CoreLwpr, LwprParams};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyInt};

/// LWPR parameters from keyword values: `base` with the fields the dict names (any of the fields
/// of ``Lwpr()``'s signature) replaced. A DMP's fit starts from [`LwprParams::for_kernels`].
pub fn params_over(base: LwprParams, d: Option<&Bound<'_, PyDict>>) -> PyResult<LwprParams> {
    let mut p = base;
    let Some(d) = d else { return Ok(p) };
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| invalid("lwpr", "string keys", "another key"))?;
        let num = || -> PyResult<f64> {
            v.extract::<f64>()
                .map_err(|_| invalid(&format!("lwpr['{key}']"), "a number", "another type"))
        };
        match key.as_str() {
            "w_gen" => p.w_gen = num()?,
            "w_prune" => p.w_prune = num()?,
            "penalty" => p.penalty = num()?,
            "init_lambda" => p.init_lambda = num()?,
            "final_lambda" => p.final_lambda = num()?,
            "tau_lambda" => p.tau_lambda = num()?,
            "init_d" => p.init_d = num()?,
            "init_alpha" => p.init_alpha = num()?,
            "norm_in" => p.norm_in = num()?,
            "meta" => p.meta = v.extract::<bool>().map_err(|_| invalid("lwpr['meta']", "a bool", "another type"))?,
            other => {
                return Err(invalid(
                    "lwpr",
                    "keys among w_gen, w_prune, penalty, init_lambda, final_lambda, tau_lambda, init_d, init_alpha, norm_in, meta",
                    format!("'{other}'"),
                ))
            }
        }
    }
    p.validate()?;
    Ok(p)
}

pub fn params_to_dict<'py>(py: Python<'py>, p: &LwprParams) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("w_gen", p.w_gen)?;
    d.set_item("w_prune", p.w_prune)?;
    d.set_item("penalty", p.penalty)?;
    d.set_item("init_lambda", p.init_lambda)?;
    d.set_item("final_lambda", p.final_lambda)?;
    d.set_item("tau_lambda", p.tau_lambda)?;
    d.set_item("init_d", p.init_d)?;
    d.set_item("init_alpha", p.init_alpha)?;
    d.set_item("norm_in", p.norm_in)?;
    d.set_item("meta", p.meta)?;
    Ok(d)
}

/// Incremental Locally Weighted Projection Regression for a scalar input and output
/// (Vijayakumar, D'Souza, Schaal 2005), the learner of the paper's forcing term.
///
/// Every parameter is keyword-only and dimensionless unless said otherwise.
///
/// Parameters
/// ----------
/// w_gen : float, default 0.1
///     Activation threshold in (0, 1): a sample that activates no field above it creates one.
/// w_prune : float, default 1.0
///     Activation in (w_gen, 1]: of two fields both activated above it one is pruned; 1.0 never
///     prunes.
/// penalty : float, default 1e-6
///     Penalty (>= 0) on the distance metric's size, against fields shrinking without bound.
/// init_lambda : float, default 0.999
///     Forgetting factor of a new field, in (0, 1].
/// final_lambda : float, default 0.99999
///     Forgetting factor that ``init_lambda`` tends to, in (0, 1].
/// tau_lambda : float, default 0.99
///     Rate of that schedule, in [0, 1): lambda <- tau_lambda lambda + (1 - tau_lambda)
///     final_lambda after each update.
/// init_d : float, default 1000.0
///     Initial distance metric of a field (1/norm_in^2), > 0: 1000 is a half width of 0.037
///     of a unit input range.
/// init_alpha : float, default 2.0
///     Learning rate of the distance metric, >= 0 (0 keeps every field at ``init_d``).
/// norm_in : float, default 1.0
///     Input scale (units of x), > 0: distances are measured in ``x / norm_in``.
/// capacity : int, default 64
///     Fields preallocated, >= 0: updates do not allocate until the model holds more.
///
/// Raises
/// ------
/// InvalidArgumentError
///     A value out of its range (named), e.g. ``w_prune <= w_gen``.
#[pyclass(module = "coopdmp._core", name = "Lwpr")]
#[derive(Clone)]
pub struct PyLwpr {
    pub(super) inner: CoreLwpr,
}

#[pymethods]
impl PyLwpr {
    #[new]
    #[pyo3(signature = (*, w_gen=0.1, w_prune=1.0, penalty=1e-6, init_lambda=0.999,
        final_lambda=0.99999, tau_lambda=0.99, init_d=1000.0, init_alpha=2.0, norm_in=1.0,
        capacity=64))]
    fn new(
        #[pyo3(from_py_with = crate::py::conv::real::w_gen)] w_gen: f64,
        #[pyo3(from_py_with = crate::py::conv::real::w_prune)] w_prune: f64,
        #[pyo3(from_py_with = crate::py::conv::real::penalty)] penalty: f64,
        #[pyo3(from_py_with = crate::py::conv::real::init_lambda)] init_lambda: f64,
        #[pyo3(from_py_with = crate::py::conv::real::final_lambda)] final_lambda: f64,
        #[pyo3(from_py_with = crate::py::conv::real::tau_lambda)] tau_lambda: f64,
        #[pyo3(from_py_with = crate::py::conv::real::init_d)] init_d: f64,
        #[pyo3(from_py_with = crate::py::conv::real::init_alpha)] init_alpha: f64,
        #[pyo3(from_py_with = crate::py::conv::real::norm_in)] norm_in: f64,
        capacity: i64,
    ) -> PyResult<Self> {
        if capacity < 0 {
            return Err(invalid("capacity", "an integer >= 0", capacity));
        }
        let params = LwprParams {
            w_gen,
            w_prune,
            penalty,
            init_lambda,
            final_lambda,
            tau_lambda,
            init_d,
            init_alpha,
            norm_in,
            meta: false,
        };
        Ok(PyLwpr {
            inner: CoreLwpr::new(params, capacity as usize)?,
        })
    }

    /// Learn one sample ``(x, y)``.
    ///
    /// Parameters
    /// ----------
    /// x : float
    ///     Input (units of ``norm_in``), finite, within MAX_STATE.
    /// y : float
    ///     Target output, finite, within MAX_STATE.
    /// rho : float, default 1.0
    ///     Importance of the sample, > 0: every field weighs it by ``rho`` times its activation
    ///     (field creation ignores it).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A non-finite value or one beyond MAX_STATE, ``rho <= 0``, or an ``x`` that needs a new
    ///     field when the model already holds the most it may.
    #[pyo3(signature = (x, y, rho=1.0))]
    fn update(
        &mut self,
        #[pyo3(from_py_with = crate::py::conv::real::x)] x: f64,
        #[pyo3(from_py_with = crate::py::conv::real::y)] y: f64,
        #[pyo3(from_py_with = crate::py::conv::real::rho)] rho: f64,
    ) -> PyResult<()> {
        Ok(self.inner.update_weighted(x, y, rho)?)
    }

    /// Learn every sample of ``x`` and ``y`` in order, in one Rust call with the GIL released
    /// (the same model as calling :meth:`update` on each).
    ///
    /// Parameters
    /// ----------
    /// x : array_like, shape (N,)
    ///     Inputs (units of ``norm_in``), finite, within MAX_STATE.
    /// y : array_like, shape (N,)
    ///     Target outputs, finite, within MAX_STATE, as many as ``x``.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     Arrays of other shapes or lengths, a value that is not finite or beyond MAX_STATE
    ///     (nothing is learned then), or an input that needs a field beyond the most a model
    ///     may hold.
    fn update_batch(
        &mut self,
        py: Python<'_>,
        x: &Bound<'_, PyAny>,
        y: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let xv = conv::any_vector(x, "x")?;
        let yv = conv::vector(y, "y", xv.len())?;
        let inner = &mut self.inner;
        Ok(py.detach(|| inner.update_batch(&xv, &yv))?)
    }

    /// Prediction and confidence bound at ``x``.
    ///
    /// Parameters
    /// ----------
    /// x : float or array_like, shape (N,)
    ///     Input(s) (units of ``norm_in``), finite, within MAX_STATE.
    ///
    /// Returns
    /// -------
    /// y, conf : float, or ndarray of shape (N,)
    ///     The prediction and its confidence bound (one standard deviation, units of y): floats
    ///     for a float ``x``, arrays for an array.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A non-finite ``x``, one beyond MAX_STATE, or one where the prediction is not finite
    ///     (the message names the index).
    fn predict<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<(Py<PyAny>, Py<PyAny>)> {
        if x.is_instance_of::<PyFloat>() || x.is_instance_of::<PyInt>() {
            let (y, c) = self.inner.predict_checked(x.extract::<f64>()?)?;
            return Ok((
                y.into_pyobject(py)?.into_any().unbind(),
                c.into_pyobject(py)?.into_any().unbind(),
            ));
        }
        let xv = conv::any_vector(x, "x")?;
        crate::error::check::all_finite("x", &xv)?;
        let mut ys = Vec::with_capacity(xv.len());
        let mut cs = Vec::with_capacity(xv.len());
        for (i, &v) in xv.iter().enumerate() {
            let (y, c) = self.inner.predict_checked(v).map_err(|e| match e {
                crate::Error::InvalidArgument { expected, got, .. } => {
                    crate::Error::invalid(format!("x[{i}]"), expected, got)
                }
                other => other,
            })?;
            ys.push(y);
            cs.push(c);
        }
        Ok((
            PyArray1::from_vec(py, ys).into_any().unbind(),
            PyArray1::from_vec(py, cs).into_any().unbind(),
        ))
    }

    /// Number of receptive fields (int, >= 0).
    #[getter]
    fn n_fields(&self) -> usize {
        self.inner.n_fields()
    }

    /// Samples learned (int, >= 0; one per sample whatever its ``rho``).
    #[getter]
    fn n_updates(&self) -> u64 {
        self.inner.n_updates()
    }

    /// The receptive fields, sorted by centre: a dict of 1-D arrays ``centre``, ``d`` (distance
    /// metric, 1/x^2), ``slope``, ``offset`` (local model at the centre), ``sum_w``, ``n_data``.
    #[getter]
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let info = self.inner.field_info();
        let d = PyDict::new(py);
        let col = |f: &dyn Fn(&crate::dmp::lwpr::FieldInfo) -> f64| -> Vec<f64> {
            info.iter().map(f).collect()
        };
        d.set_item("centre", PyArray1::from_vec(py, col(&|f| f.centre)))?;
        d.set_item("d", PyArray1::from_vec(py, col(&|f| f.d)))?;
        d.set_item("slope", PyArray1::from_vec(py, col(&|f| f.slope)))?;
        d.set_item("offset", PyArray1::from_vec(py, col(&|f| f.offset)))?;
        d.set_item("sum_w", PyArray1::from_vec(py, col(&|f| f.sum_w)))?;
        d.set_item("n_data", PyArray1::from_vec(py, col(&|f| f.n_data)))?;
        Ok(d)
    }

    /// The meta-parameters as a dict (the constructor's keywords but ``capacity``, and ``meta``).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        params_to_dict(py, self.inner.params())
    }

    fn __repr__(&self) -> String {
        format!(
            "Lwpr(n_fields={}, n_updates={})",
            self.inner.n_fields(),
            self.inner.n_updates()
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyLwpr>()?;
    Ok(())
}
