//! `quat_from_matrix` and `matrix_from_quat`, single and batched.

use super::to_array;
use crate::orientation::{matrix_from_quat as core_matrix, quat_from_matrix as core_quat, unit};
use crate::py::conv;
use crate::py::errors::invalid;
use pyo3::prelude::*;

/// The unit quaternion (w, x, y, z; w >= 0) of a rotation matrix, by Shepperd's method.
///
/// Parameters
/// ----------
/// m : array_like, shape (3, 3) or (T, 3, 3)
///     Rotation matrices (``R^T R = I`` within ``NORM_TOLERANCE``, ``det R = +1``).
///
/// Returns
/// -------
/// ndarray, shape (4,) or (T, 4)
///     Quaternions (w, x, y, z) with ``w >= 0``.
///
/// Raises
/// ------
/// InvalidArgumentError
///     A wrong shape, a non-finite entry, a matrix that is not a rotation (named by index).
#[pyfunction]
pub(super) fn quat_from_matrix<'py>(
    py: Python<'py>,
    m: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let (v, shape) = conv::array(m, "m")?;
    match shape.as_slice() {
        [3, 3] => to_array(py, core_quat("m", &v)?.to_vec(), &[4]),
        [t, 3, 3] => {
            let mut out = Vec::with_capacity(4 * t);
            for (i, c) in v.chunks(9).enumerate() {
                out.extend_from_slice(&core_quat(&format!("m[{i}]"), c)?);
            }
            to_array(py, out, &[*t, 4])
        }
        _ => Err(invalid(
            "m",
            "a rotation matrix of shape (3, 3) or a stack of shape (T, 3, 3)",
            format!("shape {}", conv::shape_str(&shape)),
        )),
    }
}

/// The rotation matrix of a unit quaternion (w, x, y, z): ``R v = q v conj(q)``.
///
/// Parameters
/// ----------
/// q : array_like, shape (4,) or (T, 4)
///     Unit quaternions (norm within ``NORM_TOLERANCE`` of 1; normalised).
///
/// Returns
/// -------
/// ndarray, shape (3, 3) or (T, 3, 3)
///     Rotation matrices.
///
/// Raises
/// ------
/// InvalidArgumentError
///     A wrong shape, a non-finite entry, a quaternion that is not unit (named by index).
#[pyfunction]
pub(super) fn matrix_from_quat<'py>(
    py: Python<'py>,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let (v, shape) = conv::array(q, "q")?;
    match shape.as_slice() {
        [4] => to_array(py, core_matrix(&unit("q", &v)?).to_vec(), &[3, 3]),
        [t, 4] => {
            let mut out = Vec::with_capacity(9 * t);
            for (i, c) in v.chunks(4).enumerate() {
                out.extend_from_slice(&core_matrix(&unit(&format!("q[{i}]"), c)?));
            }
            to_array(py, out, &[*t, 3, 3])
        }
        _ => Err(invalid(
            "q",
            "a quaternion of shape (4,) (w, x, y, z) or a stack of shape (T, 4)",
            format!("shape {}", conv::shape_str(&shape)),
        )),
    }
}
