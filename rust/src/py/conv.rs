//! Boundary conversion: accept what users pass (numpy arrays of any numeric dtype, lists,
//! scalars), reject anything else with an exact message, and hand back float64 numpy arrays.
//!
//! Values are copied into plain `Vec<f64>` in C order, so the core never sees a strided or
//! non-contiguous buffer; NaN/inf checks stay in the core, which names the offending index.
//!
//! How a refused value appears in a message ([`repr`], [`type_name`], [`shape_str`]) is decided
//! here too, for every binding.

use super::errors::invalid;
use numpy::{
    AllowTypeChange, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayLikeDyn, PyArrayMethods,
    PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::prelude::*;

/// A count or index given as a Python int or a numpy integer (a float, even an integral one,
/// is refused), so that a negative or non-integral one is an InvalidArgumentError rather than
/// pyo3's OverflowError or TypeError.
pub fn count(obj: &Bound<'_, PyAny>, name: &str, what: &str) -> PyResult<usize> {
    let value: i64 = obj
        .extract()
        .map_err(|_| invalid(name, format!("an integer {what}"), repr(obj)))?;
    usize::try_from(value).map_err(|_| invalid(name, format!("a non-negative {what}"), value))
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
pub fn array(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<f64>, Vec<usize>)> {
    // numpy would cast these silently (complex: dropping the imaginary part with only a
    // warning; datetimes: to days since 1970): refuse them instead.
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        let dtype = a.dtype();
        if matches!(dtype.kind(), b'c' | b'M' | b'm') {
            let got = dtype
                .str()
                .map(|s| s.to_string())
                .unwrap_or_else(|_| "another dtype".into());
            return Err(invalid(
                name,
                "an array of real numbers (bool, int, float)",
                format!("dtype {got}"),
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
