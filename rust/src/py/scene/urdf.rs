//! `read_urdf`: what coopdmp reads from a URDF file, as Python values, to check an arm before a
//! scene uses it.

use pyo3::prelude::*;

use crate::py::errors::invalid;
use crate::scene::ArmModel;

/// The serial arm coopdmp reads from a URDF file: the chain from the root link to the tool
/// link, as the scene builds it (``robot=path`` of :class:`BeamScene`), fixed joints folded in.
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     The URDF file.
/// tip : str, optional
///     The tool link the grip sits on; default None, the leaf link behind the most revolute
///     joints.
///
/// Returns
/// -------
/// str
///     The arm as JSON: ``name``; ``joints``, each with ``name``, ``origin`` (its frame in the
///     previous link's at the zero posture: x, y, z in m and the unit quaternion w, x, y, z),
///     ``axis`` (unit, in its own frame), ``lower`` and ``upper`` (rad); ``links``, the body
///     each joint moves, with ``name``, ``mass`` (kg), ``com`` (m, link frame) and ``inertia``
///     (kg m², about the centre of mass, 3 x 3 row by row), bodies bolted on by fixed joints
///     included; ``tool``, the grip's pose in the last link's frame. ``json.loads`` makes it a
///     dict.
///
/// Raises
/// ------
/// InvalidArgumentError
///     For a file that cannot be read or parsed, or a feature coopdmp does not model (closed
///     chains, mimic joints, prismatic, continuous, planar, floating or spherical joints, a
///     revolute joint without finite limits, a moving link without ``<inertial>``), naming the
///     element (``urdf joint 'j4' <mimic>: ...``).
#[pyfunction]
#[pyo3(signature = (path, tip=None))]
pub(super) fn read_urdf(path: &Bound<'_, PyAny>, tip: Option<&str>) -> PyResult<String> {
    let path: std::path::PathBuf = path
        .extract()
        .map_err(|_| invalid("path", "a str or os.PathLike", crate::py::conv::repr(path)))?;
    Ok(ArmModel::from_urdf_file(&path, tip)?.to_json())
}
