//! The two grips at the boundary: an end-effector index, a `(3,)` vector, and one row per
//! end-effector in `(2, 3)` or `(2, n)` arrays (world x, y, z; a planner's `n` axes first).

use nalgebra::Vector3;
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyBool;

use crate::py::conv;
use crate::py::errors::invalid;
use crate::scene::END_EFFECTORS;

/// An end-effector index given as a Python int: a negative or too large one is an
/// InvalidArgumentError naming `agent`, not pyo3's OverflowError.
pub(super) fn agent_index(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    if obj.is_instance_of::<PyBool>() {
        return Err(invalid(
            "agent",
            "an end-effector index 0 or 1",
            conv::repr(obj),
        ));
    }
    let value: i64 = obj
        .extract()
        .map_err(|_| invalid("agent", "an end-effector index 0 or 1", conv::repr(obj)))?;
    match usize::try_from(value) {
        Ok(k) if k < END_EFFECTORS => Ok(k),
        _ => Err(invalid("agent", "an end-effector index 0 or 1", value)),
    }
}

/// A `(3,)` vector (a force, a gravity).
pub(super) fn vector3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    Ok(Vector3::from_column_slice(&conv::vector(obj, name, 3)?))
}

/// A `(2, 3)` array as one vector per end-effector.
pub(super) fn pair(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[Vector3<f64>; END_EFFECTORS]> {
    let (v, _, _) = conv::matrix(obj, name, Some(END_EFFECTORS), Some(3))?;
    Ok(std::array::from_fn(|k| {
        Vector3::from_column_slice(&v[3 * k..3 * k + 3])
    }))
}

/// One vector per end-effector as a float64 `(2, 3)` array.
pub(super) fn pair_to_py<'py>(
    py: Python<'py>,
    v: &[Vector3<f64>; END_EFFECTORS],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flat_map(|x| x.iter().copied()).collect();
    conv::to_array2(py, flat, END_EFFECTORS, 3)
}

/// A `(2, n)` array of grip positions with `n` in 1..=3, the missing world axes zero (the
/// convention of a planner's axes in `run_experiment`), each entry finite and bounded.
pub(super) fn grip_pair(
    obj: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<[Vector3<f64>; END_EFFECTORS]> {
    let expected = "an array of shape (2, n) with n = 1, 2 or 3 (m)";
    let (v, shape) = conv::array(obj, name)?;
    let n = match shape.as_slice() {
        [2, n] if (1..=3).contains(n) => *n,
        _ => {
            return Err(invalid(
                name,
                expected,
                format!("shape ({})", conv::dims_str(&shape)),
            ));
        }
    };
    let mut out = [Vector3::zeros(); END_EFFECTORS];
    for (k, p) in out.iter_mut().enumerate() {
        let row = &v[k * n..(k + 1) * n];
        crate::error::check::all_bounded(&format!("{name}[{k}]"), row)?;
        p.as_mut_slice()[..n].copy_from_slice(row);
    }
    Ok(out)
}
