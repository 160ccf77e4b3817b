//! `SceneRecords`: the core's flat record columns (and a planner's trace) as numpy arrays of
//! one row per step and one slice per end-effector.

use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::py::conv;
use crate::py::errors::invalid;
use crate::scene::{PlannerTrace, Records, Robot, ARM_JOINTS, END_EFFECTORS};

/// Every step of a scene, as float64 numpy arrays (``held`` is bool). Row ``k`` is step ``k``:
/// the state at its start ``t[k] = k dt``, the desired state and command applied over the step,
/// and the beam forces that resulted.
///
/// Attributes: ``t`` (T,) s; ``x``, ``v`` measured positions (m) and velocities (m/s), ``xd``,
/// ``vd`` desired ones, ``command`` the impedance force of eq (11) (N), ``grip_force`` the force
/// of the beam on each grip (N), all (T, 2, 3); ``internal_force`` (T,) N along the beam,
/// positive = tension; ``formation_error`` (T,) ``|x1 - x2| - d12`` (m); ``held`` (T, 2).
/// From :func:`run_experiment` also the team's ``phase`` (its phases at ``t[k]``) and
/// ``coupling`` (the cooperation term c of eq (10) used over step ``k``, m), both
/// (T, 2, n_dims); None for a :class:`BeamScene`. With ``robot="lwr"`` also ``joint_angles``
/// (T, 2, 7) rad, the arms' joints at ``t[k]``, and ``joint_limits`` (7,) rad, the symmetric
/// limits ``|q_i| <= joint_limits[i]``; both None for point masses.
#[pyclass(frozen, module = "coopdmp._core")]
pub struct SceneRecords {
    /// Time at the start of each step (s), shape (T,).
    #[pyo3(get)]
    t: Py<PyArray1<f64>>,
    /// Measured end-effector positions (m), shape (T, 2, 3).
    #[pyo3(get)]
    x: Py<PyArray3<f64>>,
    /// Measured end-effector velocities (m/s), shape (T, 2, 3).
    #[pyo3(get)]
    v: Py<PyArray3<f64>>,
    /// Desired positions fed to the impedance law of eq (11) (m), shape (T, 2, 3).
    #[pyo3(get)]
    xd: Py<PyArray3<f64>>,
    /// Desired velocities (m/s), shape (T, 2, 3).
    #[pyo3(get)]
    vd: Py<PyArray3<f64>>,
    /// Impedance force of eq (11) applied over the step (N), shape (T, 2, 3).
    #[pyo3(get)]
    command: Py<PyArray3<f64>>,
    /// Mean force of the beam on each grip over the step (N), shape (T, 2, 3); 0 without a beam.
    #[pyo3(get)]
    grip_force: Py<PyArray3<f64>>,
    /// Internal force along the beam (N), shape (T,); positive = tension.
    #[pyo3(get)]
    internal_force: Py<PyArray1<f64>>,
    /// ``|x1 - x2| - d12`` of the measured positions (m), shape (T,).
    #[pyo3(get)]
    formation_error: Py<PyArray1<f64>>,
    /// Whether each end-effector is held by the timeline, shape (T, 2), bool.
    #[pyo3(get)]
    held: Py<PyArray2<bool>>,
    /// The team's phases at ``t[k]``, shape (T, 2, n_dims) (run_experiment), else None.
    #[pyo3(get)]
    phase: Option<Py<PyArray3<f64>>>,
    /// Cooperation term c of eq (10) used over step ``k`` (m), shape (T, 2, n_dims)
    /// (run_experiment), else None.
    #[pyo3(get)]
    coupling: Option<Py<PyArray3<f64>>>,
    /// The arms' joint angles at ``t[k]`` (rad), shape (T, 2, 7) (robot="lwr"), else None.
    #[pyo3(get)]
    joint_angles: Option<Py<PyArray3<f64>>>,
    /// Symmetric joint limits ``|q_i| <= joint_limits[i]`` (rad), shape (7,) (robot="lwr"),
    /// else None.
    #[pyo3(get)]
    joint_limits: Option<Py<PyArray1<f64>>>,
}

const RECORD_FIELDS: [&str; 10] = [
    "t",
    "x",
    "v",
    "xd",
    "vd",
    "command",
    "grip_force",
    "internal_force",
    "formation_error",
    "held",
];

#[pymethods]
impl SceneRecords {
    fn __len__(&self, py: Python<'_>) -> usize {
        self.t.bind(py).len().unwrap_or(0)
    }

    /// The arrays as a dict keyed by attribute name (the same arrays, not copies); ``phase``,
    /// ``coupling``, ``joint_angles`` and ``joint_limits`` only when present.
    fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(slf.py());
        for name in RECORD_FIELDS {
            d.set_item(name, slf.getattr(name)?)?;
        }
        let me = slf.get();
        if let (Some(p), Some(c)) = (&me.phase, &me.coupling) {
            d.set_item("phase", p.bind(slf.py()))?;
            d.set_item("coupling", c.bind(slf.py()))?;
        }
        if let (Some(q), Some(l)) = (&me.joint_angles, &me.joint_limits) {
            d.set_item("joint_angles", q.bind(slf.py()))?;
            d.set_item("joint_limits", l.bind(slf.py()))?;
        }
        Ok(d)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!("SceneRecords(T={})", self.__len__(py))
    }

    /// Records from the dict :meth:`to_dict` returns (copies of its arrays, every shape and
    /// dtype checked): how ``pickle`` and ``copy`` rebuild records (``coopdmp.io``).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A missing entry, or an array of the wrong dtype or shape (named).
    #[staticmethod]
    fn _from_dict(d: &Bound<'_, PyDict>) -> PyResult<Self> {
        let t = array::<PyArray1<f64>>(d, "t")?;
        let rows = t.bind(d.py()).len()?;
        let three = |k: &str| -> PyResult<Py<PyArray3<f64>>> {
            let a = array::<PyArray3<f64>>(d, k)?;
            shaped(d.py(), &a, k, &[rows, END_EFFECTORS, 3])?;
            Ok(a)
        };
        let one = |k: &str| -> PyResult<Py<PyArray1<f64>>> {
            let a = array::<PyArray1<f64>>(d, k)?;
            shaped(d.py(), &a, k, &[rows])?;
            Ok(a)
        };
        let held = array::<PyArray2<bool>>(d, "held")?;
        shaped(d.py(), &held, "held", &[rows, END_EFFECTORS])?;
        let pair = |a: &str, b: &str| -> PyResult<Option<(Bound<'_, PyAny>, Bound<'_, PyAny>)>> {
            match (d.get_item(a)?, d.get_item(b)?) {
                (Some(x), Some(y)) => Ok(Some((x, y))),
                (None, None) => Ok(None),
                _ => Err(invalid(
                    "records",
                    format!("both '{a}' and '{b}' or neither"),
                    "one",
                )),
            }
        };
        let (phase, coupling) = match pair("phase", "coupling")? {
            Some(_) => {
                let p = array::<PyArray3<f64>>(d, "phase")?;
                let dims = numpy::PyUntypedArrayMethods::shape(p.bind(d.py()))
                    .get(2)
                    .copied()
                    .unwrap_or(0);
                shaped(d.py(), &p, "phase", &[rows, END_EFFECTORS, dims])?;
                let c = array::<PyArray3<f64>>(d, "coupling")?;
                shaped(d.py(), &c, "coupling", &[rows, END_EFFECTORS, dims])?;
                (Some(p), Some(c))
            }
            None => (None, None),
        };
        let (joint_angles, joint_limits) = match pair("joint_angles", "joint_limits")? {
            Some(_) => {
                let q = array::<PyArray3<f64>>(d, "joint_angles")?;
                shaped(
                    d.py(),
                    &q,
                    "joint_angles",
                    &[rows, END_EFFECTORS, ARM_JOINTS],
                )?;
                let l = array::<PyArray1<f64>>(d, "joint_limits")?;
                shaped(d.py(), &l, "joint_limits", &[ARM_JOINTS])?;
                (Some(q), Some(l))
            }
            None => (None, None),
        };
        Ok(SceneRecords {
            x: three("x")?,
            v: three("v")?,
            xd: three("xd")?,
            vd: three("vd")?,
            command: three("command")?,
            grip_force: three("grip_force")?,
            internal_force: one("internal_force")?,
            formation_error: one("formation_error")?,
            held,
            phase,
            coupling,
            joint_angles,
            joint_limits,
            t,
        })
    }
}

/// A copy of entry `key` of `d` as a numpy array of type `A` (dtype and number of axes).
fn array<A: pyo3::PyTypeCheck>(d: &Bound<'_, PyDict>, key: &str) -> PyResult<Py<A>> {
    let v = d
        .get_item(key)?
        .ok_or_else(|| invalid("records", format!("a '{key}' entry"), "none"))?;
    let copy = v
        .call_method0("copy")
        .map_err(|_| invalid(key, "a numpy array", conv::type_name(&v)))?;
    Ok(copy
        .cast_into::<A>()
        .map_err(|_| {
            invalid(
                key,
                "a float64 (held: bool) numpy array of the record's axes",
                conv::type_name(&v),
            )
        })?
        .unbind())
}

/// Refuses an array of `key` whose shape is not `want`.
fn shaped<A>(py: Python<'_>, a: &Py<A>, key: &str, want: &[usize]) -> PyResult<()> {
    let got: Vec<usize> = a.bind(py).as_any().getattr("shape")?.extract()?;
    if got != want {
        return Err(invalid(key, format!("shape {want:?}"), format!("{got:?}")));
    }
    Ok(())
}

/// Interleaves the per-end-effector `(T, 3)` columns into one `(T, 2, 3)` array.
fn column3(
    py: Python<'_>,
    rows: usize,
    cols: [&[f64]; END_EFFECTORS],
) -> PyResult<Py<PyArray3<f64>>> {
    interleave(py, rows, cols, 3)
}

/// Interleaves the per-end-effector `(T, width)` columns into one `(T, 2, width)` array.
fn interleave(
    py: Python<'_>,
    rows: usize,
    cols: [&[f64]; END_EFFECTORS],
    width: usize,
) -> PyResult<Py<PyArray3<f64>>> {
    let mut out = Vec::with_capacity(rows * width * END_EFFECTORS);
    for i in 0..rows {
        for c in &cols {
            out.extend_from_slice(&c[width * i..width * (i + 1)]);
        }
    }
    Ok(PyArray1::from_vec(py, out)
        .reshape([rows, END_EFFECTORS, width])?
        .unbind())
}

/// The core's records (and the planner's trace, from `run_experiment`) as numpy arrays.
pub(super) fn records_to_py(
    py: Python<'_>,
    r: &Records,
    robot: &Robot,
    planner: Option<&PlannerTrace>,
) -> PyResult<SceneRecords> {
    let rows = r.len();
    let both = |col: fn(&Records, usize) -> &[f64]| [col(r, 0), col(r, 1)];
    let mut held = Vec::with_capacity(rows * END_EFFECTORS);
    for i in 0..rows {
        for k in 0..END_EFFECTORS {
            held.push(r.held(k)[i] != 0.0);
        }
    }
    Ok(SceneRecords {
        t: conv::to_array1(py, r.time()).unbind(),
        x: column3(py, rows, both(Records::position))?,
        v: column3(py, rows, both(Records::velocity))?,
        xd: column3(py, rows, both(Records::desired_position))?,
        vd: column3(py, rows, both(Records::desired_velocity))?,
        command: column3(py, rows, both(Records::command))?,
        grip_force: column3(py, rows, both(Records::grip_force))?,
        internal_force: conv::to_array1(py, r.internal_force()).unbind(),
        formation_error: conv::to_array1(py, r.formation_error()).unbind(),
        held: PyArray1::from_vec(py, held)
            .reshape([rows, END_EFFECTORS])?
            .unbind(),
        phase: planner
            .map(|p| trace3(py, p.phase(), rows, p.dims()))
            .transpose()?,
        coupling: planner
            .map(|p| trace3(py, p.coupling(), rows, p.dims()))
            .transpose()?,
        joint_angles: match (r.joint_angles(0), r.joint_angles(1)) {
            (Some(a), Some(b)) => Some(interleave(py, rows, [a, b], ARM_JOINTS)?),
            _ => None,
        },
        joint_limits: match robot {
            Robot::Lwr(arm) => Some(conv::to_array1(py, &arm.joint_limits).unbind()),
            Robot::Point => None,
        },
    })
}

fn trace3(py: Python<'_>, v: &[f64], rows: usize, dims: usize) -> PyResult<Py<PyArray3<f64>>> {
    Ok(PyArray1::from_slice(py, v)
        .reshape([rows, END_EFFECTORS, dims])?
        .unbind())
}
