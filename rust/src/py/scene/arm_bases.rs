//! `arm_bases_beside`: where to stand the arms for a carrying motion.

use numpy::PyArray2;
use pyo3::prelude::*;

use super::grips::{grip_rows, rows_to_py};
use crate::grasp::MAX_GRIPS;
use crate::py::conv;
use crate::py::errors::invalid;
use crate::scene::ArmConfig;

/// Base positions for the LWR arms (``arm_bases`` of :class:`BeamScene` and
/// :func:`run_experiment`) when grip ``k`` moves from ``start[k]`` to ``goal[k]`` along a
/// roughly straight path: each base stands 0.48 m to the right of the middle of its grip's path
/// (seen along the motion) and 0.5 m below it, so that both ends of a path up to 0.8 m long lie
/// 0.48-0.6 m from the base, inside the arm's reach with the elbow bent. A grip that does not
/// move gets its base 0.48 m behind it (-y). The default placement (outboard on the line
/// between the start grips) suits motions of up to about 0.6 m across the beam; the paper's
/// carrying motions need these.
///
/// Parameters
/// ----------
/// start, goal : array_like (N, n)
///     Start and goal of each grip's path (m), N = 2 to 64 grips (two arms at a beam, three or
///     more around a plate), n = 1, 2 or 3; the missing world axes are 0, as for a team of
///     ``n`` DoFs in :func:`run_experiment`.
///
/// Returns
/// -------
/// numpy.ndarray (N, 3)
///     One base position per arm (m, world).
///
/// Raises
/// ------
/// InvalidArgumentError
///     For another shape or a non-finite entry, naming ``start`` or ``goal`` (``start[1][0]:
///     expected a finite value, got NaN``).
#[pyfunction]
pub(super) fn arm_bases_beside<'py>(
    py: Python<'py>,
    start: &Bound<'py, PyAny>,
    goal: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = match conv::array(start, "start")?.1.as_slice() {
        [n, _] if (2..=MAX_GRIPS).contains(n) => *n,
        shape => {
            return Err(invalid(
                "start",
                format!("an array of shape (N, n) with N = 2 to {MAX_GRIPS} and n = 1, 2 or 3 (m)"),
                format!("shape ({})", conv::dims_str(shape)),
            ))
        }
    };
    let (start, goal) = (grip_rows(start, "start", n)?, grip_rows(goal, "goal", n)?);
    let bases = ArmConfig::bases_beside(&start, &goal)?;
    rows_to_py(py, &bases)
}
