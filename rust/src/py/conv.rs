//! Boundary conversion: accept what users pass (numpy arrays of any numeric dtype, lists,
//! scalars), reject anything else with an exact message, and hand back float64 numpy arrays.
//!
//! Values are copied into plain `Vec<f64>` in C order, so the core never sees a strided or
//! non-contiguous buffer. NaN/inf checks of vectors stay in the core, which names the offending
//! index; [`finite_matrix`] checks a matrix here, naming the entry by row and column.
//!
//! How a refused value appears in a message ([`repr`], [`type_name`], [`shape_str`]) is decided
//! here too, for every binding.

use super::errors::invalid;
use numpy::{
    AllowTypeChange, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayLikeDyn, PyArrayMethods,
    PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::PyClass;

/// A busy object (another thread is inside one of its calls, holding it mutably) is a
/// RuntimeError naming the argument, never a panic: every binding that reads an argument's
/// object goes through [`borrow`].
pub fn busy(name: &str) -> PyErr {
    PyRuntimeError::new_err(format!(
        "{name}: the object is in use by another thread (a call on it is running); use it \
         when that call has returned"
    ))
}

/// A shared borrow of a Python-held coopdmp object passed as argument `name`, or the
/// [`busy`] error while another thread holds it (pyo3's `borrow` would panic instead).
pub fn borrow<'py, T: PyClass>(obj: &Bound<'py, T>, name: &str) -> PyResult<PyRef<'py, T>> {
    obj.try_borrow().map_err(|_| busy(name))
}

/// An exclusive borrow of argument `name`'s object, or the [`busy`] error while another
/// thread uses it.
pub fn borrow_mut<'py, T: PyClass<Frozen = pyo3::pyclass::boolean_struct::False>>(
    obj: &Bound<'py, T>,
    name: &str,
) -> PyResult<PyRefMut<'py, T>> {
    obj.try_borrow_mut().map_err(|_| busy(name))
}

/// A count or index given as a Python int or a numpy integer (a float, even an integral one,
/// is refused), so that a negative or non-integral one is an InvalidArgumentError rather than
/// pyo3's OverflowError or TypeError.
pub fn count(obj: &Bound<'_, PyAny>, name: &str, what: &str) -> PyResult<usize> {
    // Python's bool is an int subclass: `True` would count as 1, which nobody means.
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(invalid(name, format!("an integer {what}"), repr(obj)));
    }
    let value: i64 = obj
        .extract()
        .map_err(|_| invalid(name, format!("an integer {what}"), repr(obj)))?;
    usize::try_from(value).map_err(|_| invalid(name, format!("a non-negative {what}"), value))
}

/// A real number given as a Python float or int, a numpy floating or integer scalar, or anything
/// else with `__float__` (a 0-d array, a `Fraction`). Refused by name, where pyo3's `f64` would
/// take them silently or raise a bare TypeError: booleans (`True` read as 1.0, numpy's too),
/// strings and bytes, None, and objects without a float value. Finiteness and range are the
/// core's to check, as for every value.
pub fn real_named(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let expected = "a real number (a float or an int)";
    let refuse = || {
        invalid(
            name,
            expected,
            format!("{} ({})", repr(obj), type_name(obj)),
        )
    };
    // The common cases first, without a type-name lookup (a step's `dt` passes here on every
    // call): a float or a subclass of it (numpy's float64), and an int that is not a bool.
    if let Ok(f) = obj.cast::<pyo3::types::PyFloat>() {
        return Ok(f.value());
    }
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(refuse());
    }
    if obj.is_instance_of::<pyo3::types::PyInt>() {
        return obj.extract::<f64>().map_err(|_| refuse());
    }
    // Anything else with a float value (numpy's float32 and integer scalars, a 0-d array, a
    // Fraction), but not text and not numpy's bool, which has one too.
    let numpy_bool = || {
        let ty = obj.get_type();
        let module = ty.module().map(|m| m.to_string()).unwrap_or_default();
        let bool_name = ty
            .name()
            .map(|n| matches!(n.to_string().as_str(), "bool" | "bool_"))
            .unwrap_or(false);
        module == "numpy" && bool_name
    };
    if obj.is_instance_of::<pyo3::types::PyString>()
        || obj.is_instance_of::<pyo3::types::PyBytes>()
        || numpy_bool()
    {
        return Err(refuse());
    }
    obj.extract::<f64>().map_err(|_| refuse())
}

/// [`real_named`] where None means "not given".
pub fn opt_real_named(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Option<f64>> {
    if obj.is_none() {
        return Ok(None);
    }
    real_named(obj, name).map(Some)
}

/// One extractor per real-valued argument name, for `#[pyo3(from_py_with = ...)]` on every
/// `f64` and `Option<f64>` argument of the bindings, so that a refusal names its argument
/// (an extractor cannot see the name; pyo3 only adds it as a note).
macro_rules! named_reals {
    (required: $($req:ident)*; optional: $($opt:ident)*;) => {
        /// `real::name(obj)` is [`real_named`]`(obj, "name")`.
        pub mod real {
            use pyo3::prelude::*;
            $(
                pub fn $req(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
                    super::real_named(obj, stringify!($req))
                }
            )*
        }
        /// `opt_real::name(obj)` is [`opt_real_named`]`(obj, "name")`.
        pub mod opt_real {
            use pyo3::prelude::*;
            $(
                pub fn $opt(obj: &Bound<'_, PyAny>) -> PyResult<Option<f64>> {
                    super::opt_real_named(obj, stringify!($opt))
                }
            )*
        }
    };
}

named_reals! {
    required: abort_after alpha alpha_err alpha_err_rot beta clock_tolerance connect_timeout delay drop dt duration factor final_lambda forgetting gain gamma_err gamma_err_rot init_alpha init_d init_lambda kappa length margin norm_in omega overlap penalty ramp rate rho ridge spin_us staleness_limit start_timeout sync t t0 t1 t_agent tau tau_lambda timeout tol velocity_bound w_gen w_prune workspace_bound x y;
    optional: beta duration eta gamma goal_tolerance kappa length length_scale omega orientation_kappa start_at tau;
}

/// An optional count (`None` stays `None`).
pub fn opt_count(
    obj: Option<&Bound<'_, PyAny>>,
    name: &str,
    what: &str,
) -> PyResult<Option<usize>> {
    obj.map(|o| count(o, name, what)).transpose()
}

/// The step count of a rollout: `n_steps`, or `duration` seconds (default: `default_duration()`)
/// of `dt` rounded to the nearest step; giving both is an error.
pub fn rollout_steps(
    n_steps: Option<usize>,
    duration: Option<f64>,
    default_duration: impl FnOnce() -> f64,
    dt: f64,
) -> PyResult<usize> {
    match (n_steps, duration) {
        (Some(_), Some(_)) => Err(invalid(
            "n_steps",
            "either n_steps or duration, not both",
            "both",
        )),
        (Some(n), None) => Ok(n),
        (None, d) => {
            let d = d.unwrap_or_else(default_duration);
            if !(d.is_finite() && d >= 0.0) {
                return Err(invalid("duration", "a finite value >= 0 (s)", d));
            }
            // Saturates for absurd durations; the record size check then refuses them.
            Ok((d / dt).round() as usize)
        }
    }
}

// --- How values appear in messages: one format for every binding. ---

/// A shape as Python writes a tuple: `(3,)`, `(2, 3)`, `()`.
pub fn shape_str(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", dims_str(shape)),
    }
}

/// The sizes of a shape joined by commas, `2, 3`, for messages that write the parentheses
/// themselves (`got shape (2)`, as the scene's and the equilibrium search's messages do).
pub fn dims_str(shape: &[usize]) -> String {
    shape
        .iter()
        .map(|d| d.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// `repr(obj)` for a message ("got [1, 2]"), or "an object" if its `__repr__` fails.
pub fn repr(obj: &Bound<'_, PyAny>) -> String {
    obj.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "an object".into())
}

/// The quoted type name of `obj` for a message (`'str'`), or "an object".
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| format!("'{n}'"))
        .unwrap_or_else(|_| "an object".into())
}

/// Any numeric array-like as (values in C order, shape).
///
/// Accepted: numpy arrays of integer or float dtype, lists and tuples of numbers, numbers.
/// Refused, each with its own message, what numpy would convert silently but a user would not
/// mean: booleans (`True` read as 1), strings (`"1.5"` parsed), complex numbers (imaginary part
/// dropped), datetimes, structured and object dtypes, and masked arrays with masked entries
/// (numpy ignores the mask and hands over the hidden values).
pub fn array(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<f64>, Vec<usize>)> {
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(invalid(name, "a number or an array of numbers", repr(obj)));
    }
    if let Some(masked) = masked_count(obj)? {
        return Err(invalid(
            name,
            "an array without masked entries (fill them or drop them first)",
            format!("a masked array with {masked} masked entries"),
        ));
    }
    // Lists and tuples go through numpy without a target dtype first, so that their element
    // type is judged as an array's would be (numpy's float conversion parses strings).
    let owned;
    let obj = if obj.cast::<PyUntypedArray>().is_err()
        && (obj.is_instance_of::<pyo3::types::PyList>()
            || obj.is_instance_of::<pyo3::types::PyTuple>())
    {
        let np = obj.py().import("numpy")?;
        owned = np.call_method1("asarray", (obj,)).map_err(|_| {
            invalid(
                name,
                "an array of numbers (a rectangular nested list)",
                type_name(obj),
            )
        })?;
        &owned
    } else {
        obj
    };
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        let dtype = a.dtype();
        if !matches!(dtype.kind(), b'i' | b'u' | b'f') {
            let got = dtype
                .str()
                .map(|s| s.to_string())
                .unwrap_or_else(|_| "another dtype".into());
            let what = match dtype.kind() {
                b'b' => "booleans",
                b'U' | b'S' => "strings",
                b'c' => "complex numbers",
                b'M' | b'm' => "datetimes",
                b'V' => "a structured dtype",
                _ => "objects",
            };
            return Err(invalid(
                name,
                "an array of real numbers (int or float dtype)",
                format!("{what} (dtype {got})"),
            ));
        }
    }
    let arr: PyArrayLikeDyn<'_, f64, AllowTypeChange> = obj
        .extract()
        .map_err(|_| invalid(name, "an array of numbers", type_name(obj)))?;
    let shape = arr.shape().to_vec();
    let values = arr.as_array().iter().copied().collect();
    Ok((values, shape))
}

/// The number of masked entries if `obj` is a numpy masked array with any, else `None`.
fn masked_count(obj: &Bound<'_, PyAny>) -> PyResult<Option<usize>> {
    if !obj.hasattr("mask")? {
        return Ok(None);
    }
    let ma = obj.py().import("numpy.ma")?;
    if !obj.is_instance(&ma.getattr("MaskedArray")?)? {
        return Ok(None);
    }
    let n: usize = ma
        .call_method1("count_masked", (obj,))?
        .extract()
        .unwrap_or(1);
    Ok((n > 0).then_some(n))
}

/// Every entry of a `(rows, cols)` matrix finite, or an error naming the entry by row and
/// column (`y[3][1]: expected a finite value, got NaN`), not by its flattened index.
fn finite_entries(name: &str, v: &[f64], cols: usize) -> PyResult<()> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(k) => Err(invalid(
            &format!("{name}[{}][{}]", k / cols.max(1), k % cols.max(1)),
            "a finite value",
            v[k],
        )),
    }
}

/// A vector of exactly `len` entries; a scalar is accepted when `len == 1`.
pub fn vector(obj: &Bound<'_, PyAny>, name: &str, len: usize) -> PyResult<Vec<f64>> {
    let (v, shape) = array(obj, name)?;
    let ok = shape.len() == 1 && shape[0] == len || (shape.is_empty() && len == 1);
    if !ok {
        return Err(invalid(name, format!("shape ({len},)"), shape_str(&shape)));
    }
    Ok(v)
}

/// A vector of any length >= 1.
pub fn any_vector(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let (v, shape) = array(obj, name)?;
    if shape.len() != 1 || shape[0] == 0 {
        return Err(invalid(
            name,
            "a non-empty 1-D array",
            format!("shape {}", shape_str(&shape)),
        ));
    }
    Ok(v)
}

/// A `(rows, cols)` matrix; `rows`/`cols` `None` accept any size. A 1-D array is read as one
/// column when `cols == Some(1)`.
pub fn matrix(
    obj: &Bound<'_, PyAny>,
    name: &str,
    rows: Option<usize>,
    cols: Option<usize>,
) -> PyResult<(Vec<f64>, usize, usize)> {
    let (v, shape) = array(obj, name)?;
    let (r, c) = match shape.as_slice() {
        [r, c] => (*r, *c),
        [r] if cols == Some(1) => (*r, 1),
        _ => {
            return Err(invalid(
                name,
                format!("a 2-D array of shape {}", expected_shape(rows, cols)),
                format!("shape {}", shape_str(&shape)),
            ))
        }
    };
    if rows.is_some_and(|e| e != r) || cols.is_some_and(|e| e != c) {
        return Err(invalid(
            name,
            format!("shape {}", expected_shape(rows, cols)),
            shape_str(&shape),
        ));
    }
    Ok((v, r, c))
}

/// [`matrix`] with every entry finite, a bad one named by row and column (`y[3][1]`, the
/// convention of the scene's and the files' messages) rather than by its flattened index.
pub fn finite_matrix(
    obj: &Bound<'_, PyAny>,
    name: &str,
    rows: Option<usize>,
    cols: Option<usize>,
) -> PyResult<(Vec<f64>, usize, usize)> {
    let (v, r, c) = matrix(obj, name, rows, cols)?;
    finite_entries(name, &v, c)?;
    Ok((v, r, c))
}

fn expected_shape(rows: Option<usize>, cols: Option<usize>) -> String {
    let d = |x: Option<usize>, s: &str| x.map_or(s.to_string(), |v| v.to_string());
    format!("({}, {})", d(rows, "T"), d(cols, "n"))
}

/// A float64 1-D numpy array (copied).
pub fn to_array1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A float64 `(rows, cols)` numpy array taking ownership of `v` (row-major).
pub fn to_array2<'py>(
    py: Python<'py>,
    v: Vec<f64>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_vec(py, v).reshape([rows, cols])
}
