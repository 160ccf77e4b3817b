//! Steps that write into arrays the caller made once (`step_into`): no Python object is created
//! per step, for loops that call the core from Python at kHz rates. Conversion only, no math.

use super::conv;
use super::errors::invalid;
use numpy::npyffi::flags::NPY_ARRAY_WRITEABLE;
use numpy::npyffi::objects::_PyArray_GET_ITEM_DATA;
use numpy::prelude::*;
use numpy::{PyArrayDyn, PyUntypedArray};
use pyo3::prelude::*;

/// `out` checked to be a writeable, aligned, C-contiguous float64 array of exactly `shape`, before
/// anything is stepped (a refused call changes nothing).
pub(super) fn out_array<'py>(
    out: &'py Bound<'py, PyAny>,
    shape: &[usize],
) -> PyResult<&'py Bound<'py, PyArrayDyn<f64>>> {
    let expected = || {
        format!(
            "a writeable C-contiguous float64 array of shape {}",
            conv::shape_str(shape)
        )
    };
    let arr = out.cast::<PyArrayDyn<f64>>().map_err(|_| {
        let got = match out.cast::<PyUntypedArray>() {
            Ok(a) => a
                .dtype()
                .str()
                .map(|d| format!("an array of dtype {d}"))
                .unwrap_or_else(|_| "an array of another dtype".into()),
            Err(_) => conv::type_name(out),
        };
        invalid("out", expected(), got)
    })?;
    if arr.shape() != shape {
        return Err(invalid(
            "out",
            expected(),
            format!("shape {}", conv::shape_str(arr.shape())),
        ));
    }
    if !arr.is_c_contiguous() || !arr.is_aligned() {
        return Err(invalid(
            "out",
            expected(),
            "a non-contiguous or unaligned array",
        ));
    }
    // SAFETY: `arr` is a live numpy array (checked by the cast above); reading its flags field
    // is what numpy's own PyArray_FLAGS macro does.
    let flags = unsafe { (*_PyArray_GET_ITEM_DATA(arr.as_array_ptr())).flags };
    if flags & NPY_ARRAY_WRITEABLE == 0 {
        return Err(invalid("out", expected(), "a read-only array"));
    }
    Ok(arr)
}

/// Writes `parts` one after the other into `out` (checked by [`out_array`] to be C-contiguous
/// and to hold exactly their total length).
pub(super) fn write(out: &Bound<'_, PyArrayDyn<f64>>, parts: &[&[f64]]) {
    // SAFETY: the GIL is held and no Python code runs until this returns, so nothing else
    // touches the array meanwhile, as for numpy's own `out=` arguments. coopdmp holds no
    // other view of it: every input it reads with the GIL released was copied first, and the
    // measured values of the step were last read before this call. That is why this skips
    // rust-numpy's borrow tracking, whose bookkeeping would cost more than the team step's
    // own conversions.
    if let Ok(s) = unsafe { out.as_slice_mut() } {
        let mut at = 0;
        for p in parts {
            s[at..at + p.len()].copy_from_slice(p);
            at += p.len();
        }
    }
}

/// The measured input of a `step_into`: the caller's array itself when it is an aligned
/// C-contiguous float64 array of exactly the expected shape (the fast path, no copy), converted
/// by the general conversion otherwise (which accepts every array-like and names what is wrong).
pub(super) enum Measured<'py> {
    None,
    InPlace(Bound<'py, PyArrayDyn<f64>>),
    Converted(Vec<f64>),
}

impl<'py> Measured<'py> {
    pub(super) fn read(
        measured: Option<&Bound<'py, PyAny>>,
        shape: &[usize],
        convert: impl FnOnce(&Bound<'py, PyAny>) -> PyResult<Vec<f64>>,
    ) -> PyResult<Self> {
        let Some(m) = measured else {
            return Ok(Measured::None);
        };
        if let Ok(arr) = m.cast::<PyArrayDyn<f64>>() {
            if arr.shape() == shape && arr.is_c_contiguous() && arr.is_aligned() {
                return Ok(Measured::InPlace(arr.clone()));
            }
        }
        Ok(Measured::Converted(convert(m)?))
    }

    /// The values (flat, C order), for the duration of one step.
    pub(super) fn values(&self) -> Option<&[f64]> {
        match self {
            Measured::None => None,
            // SAFETY: as in `write`: the GIL is held for the step that reads these values and
            // no Python code runs meanwhile; the slice ends with the step, before `out` (which
            // may be the same memory) is written.
            Measured::InPlace(a) => unsafe { a.as_slice() }.ok(),
            Measured::Converted(v) => Some(v),
        }
    }
}

/// Benchmark-only (`benches/python_step.py`): methods that do no work, with `step_into`'s
/// argument list, and with the numpy outputs of `step`, so the cost of the call itself (the
/// floor a step from Python cannot go below) is measured next to the steps.
#[pyclass(module = "coopdmp._core", name = "_CallFloor")]
pub struct CallFloor;

#[pymethods]
impl CallFloor {
    #[new]
    fn new() -> Self {
        CallFloor
    }

    /// Takes `step_into`'s arguments and does nothing.
    #[pyo3(signature = (out, dt=0.001, measured=None))]
    fn noop(
        &self,
        out: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
        measured: Option<&Bound<'_, PyAny>>,
    ) {
        let _ = (out, dt, measured);
    }

    /// Checks `out` as a team's `step_into` does (shape (3, 2, 3), the benchmark team's) and
    /// writes zeros into it.
    #[pyo3(signature = (out, dt=0.001, measured=None))]
    fn write(
        &self,
        out: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
        measured: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let _ = (dt, measured);
        let target = out_array(out, &[3, 2, 3])?;
        let zeros = [0.0; 6];
        write(target, &[&zeros, &zeros, &zeros]);
        Ok(())
    }

    /// Returns three new (rows, cols) float64 arrays, as `step` does.
    #[pyo3(signature = (rows=2, cols=3))]
    #[allow(clippy::type_complexity)]
    fn three_arrays<'py>(
        &self,
        py: Python<'py>,
        rows: usize,
        cols: usize,
    ) -> PyResult<(
        Bound<'py, numpy::PyArray2<f64>>,
        Bound<'py, numpy::PyArray2<f64>>,
        Bound<'py, numpy::PyArray2<f64>>,
    )> {
        let v = vec![0.0; rows * cols];
        Ok((
            conv::to_array2(py, v.clone(), rows, cols)?,
            conv::to_array2(py, v.clone(), rows, cols)?,
            conv::to_array2(py, v, rows, cols)?,
        ))
    }
}

pub(super) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<CallFloor>()
}
