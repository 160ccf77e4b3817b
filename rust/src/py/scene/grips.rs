//! The grips at the boundary: an end-effector index, a `(3,)` vector, and one row per
//! end-effector in `(N, 3)` or `(N, n)` arrays (world x, y, z; a planner's `n` axes first).

use nalgebra::Vector3;
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyBool;

use crate::grasp::MAX_GRIPS;
use crate::py::conv;
use crate::py::errors::invalid;

/// An end-effector index given as a Python int: a negative one is an InvalidArgumentError naming
/// `agent`, not pyo3's OverflowError. One beyond the scene's N is refused by the scene.
pub(super) fn agent_index(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    let expected = "an end-effector index, an int >= 0";
    if obj.is_instance_of::<PyBool>() {
        return Err(invalid("agent", expected, conv::repr(obj)));
    }
    let value: i64 = obj
        .extract()
        .map_err(|_| invalid("agent", expected, conv::repr(obj)))?;
    usize::try_from(value).map_err(|_| invalid("agent", expected, value))
}

/// A `(3,)` vector (a force, a gravity).
pub(super) fn vector3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    Ok(Vector3::from_column_slice(&conv::vector(obj, name, 3)?))
}

/// An `(N, 3)` array as one vector per end-effector; `rows` fixes N where known, else N is 2 to
/// [`MAX_GRIPS`].
pub(super) fn rows(
    obj: &Bound<'_, PyAny>,
    name: &str,
    rows: Option<usize>,
) -> PyResult<Vec<Vector3<f64>>> {
    if rows.is_some() {
        let (v, _, _) = conv::matrix(obj, name, rows, Some(3))?;
        return Ok(v.chunks_exact(3).map(Vector3::from_column_slice).collect());
    }
    let (v, shape) = conv::array(obj, name)?;
    match shape.as_slice() {
        [n, 3] if (2..=MAX_GRIPS).contains(n) => {
            Ok(v.chunks_exact(3).map(Vector3::from_column_slice).collect())
        }
        _ => Err(invalid(
            name,
            format!("shape (N, 3) with N = 2 to {MAX_GRIPS}"),
            format!("({})", conv::dims_str(&shape)),
        )),
    }
}

/// One vector per end-effector as a float64 `(N, 3)` array.
pub(super) fn rows_to_py<'py>(
    py: Python<'py>,
    v: &[Vector3<f64>],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flat_map(|x| x.iter().copied()).collect();
    conv::to_array2(py, flat, v.len(), 3)
}

/// An `(N, n)` array of grip positions with N = `agents` and `n` in 1..=3, the missing world
/// axes zero (the convention of a planner's axes in `run_experiment`), each entry finite and
/// bounded.
pub(super) fn grip_rows(
    obj: &Bound<'_, PyAny>,
    name: &str,
    agents: usize,
) -> PyResult<Vec<Vector3<f64>>> {
    let expected = format!("an array of shape ({agents}, n) with n = 1, 2 or 3 (m)");
    let (v, shape) = conv::array(obj, name)?;
    let n = match shape.as_slice() {
        [a, n] if *a == agents && (1..=3).contains(n) => *n,
        _ => {
            return Err(invalid(
                name,
                expected,
                format!("shape ({})", conv::dims_str(&shape)),
            ));
        }
    };
    let mut out = vec![Vector3::zeros(); agents];
    for (k, p) in out.iter_mut().enumerate() {
        let row = &v[k * n..(k + 1) * n];
        crate::error::check::all_bounded(&format!("{name}[{k}]"), row)?;
        p.as_mut_slice()[..n].copy_from_slice(row);
    }
    Ok(out)
}
