//! `SceneRecords`: the core's flat record columns (and a planner's trace) as numpy arrays of
//! one row per step and one slice per end-effector.

use numpy::{PyArray1, PyArray2, PyArray3, PyArray4, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::orientation::NORM_TOLERANCE;
use crate::py::conv;
use crate::py::errors::invalid;
use crate::scene::{arm_points, ArmModel, PlannerTrace, Records, Robot, ARM_JOINTS};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

/// Every step of a scene, as float64 numpy arrays (``held`` is bool). Row ``k`` is step ``k``:
/// the state at its start ``t[k] = k dt``, the desired state and command applied over the step,
/// and the beam forces that resulted.
///
/// Attributes (N end-effectors, E edges of the grip graph): ``t`` (T,) s; ``x``, ``v`` measured
/// positions (m) and velocities (m/s), ``xd``, ``vd`` desired ones, ``command`` the impedance
/// force of eq (11) (N), ``grip_force`` the force of the beam or plate on each grip (N), all
/// (T, N, 3); ``internal_force`` (T,) N, positive = tension (along the beam; with a plate the
/// edge tension of largest magnitude); ``tensions`` (T, E) N per edge, ``edges`` (E, 2) the
/// grip pairs; ``formation_error`` (T,) m (``|x1 - x2| - d12``; N >= 3: the edge error of
/// largest magnitude); ``held`` (T, N). From :func:`run_experiment` also the team's ``phase``
/// (its phases at ``t[k]``) and ``coupling`` (the cooperation term c of eq (10) used over step
/// ``k``, m), both (T, N, n_dims); None for a :class:`BeamScene`. With arms (``robot="lwr"``
/// or a URDF file) also ``joint_angles`` (T, N, J) rad, the arms' J joints at ``t[k]``,
/// ``joint_limits`` (J, 2) rad, each joint's lower and upper limit, and ``arm_bases``; all
/// None for point masses. With ``grip="rigid"``
/// also, per carrier, ``orientation`` and ``orientation_desired`` (T, N, 4) unit quaternions
/// (w, x, y, z), ``angular_velocity`` (T, N, 3) rad/s, ``torque`` (T, N, 3) N m (the
/// rotational impedance command), ``grip_moment`` (T, N, 3) N m (the object's moment on each
/// grip about the grip point; with ``grip_force`` its wrench), ``internal_wrench`` (T, N, 6)
/// (force N, moment N m: the grip wrenches' part in the null space of the grasp matrix),
/// ``internal_force_norm`` and ``internal_moment`` (T,) (the largest ``|f_int|`` N and
/// ``|m_int|`` N m over the grips); all None with spherical grips.
#[pyclass(frozen, module = "coopdmp._core")]
pub struct SceneRecords {
    /// Time at the start of each step (s), shape (T,).
    #[pyo3(get)]
    t: Py<PyArray1<f64>>,
    /// Measured end-effector positions (m), shape (T, N, 3).
    #[pyo3(get)]
    x: Py<PyArray3<f64>>,
    /// Measured end-effector velocities (m/s), shape (T, N, 3).
    #[pyo3(get)]
    v: Py<PyArray3<f64>>,
    /// Desired positions fed to the impedance law of eq (11) (m), shape (T, N, 3).
    #[pyo3(get)]
    xd: Py<PyArray3<f64>>,
    /// Desired velocities (m/s), shape (T, N, 3).
    #[pyo3(get)]
    vd: Py<PyArray3<f64>>,
    /// Impedance force of eq (11) applied over the step (N), shape (T, N, 3).
    #[pyo3(get)]
    command: Py<PyArray3<f64>>,
    /// Mean force of the beam on each grip over the step (N), shape (T, N, 3); 0 without a beam.
    #[pyo3(get)]
    grip_force: Py<PyArray3<f64>>,
    /// Internal force (N), shape (T,); positive = tension: along the beam, or with a plate the
    /// edge tension of largest magnitude.
    #[pyo3(get)]
    internal_force: Py<PyArray1<f64>>,
    /// Tension per edge of the grip graph (N), shape (T, E); positive = tension. Two grips: the
    /// beam's ``internal_force``; a plate: the internal part of the grip forces as edge tensions
    /// (minimum-norm for N >= 5).
    #[pyo3(get)]
    tensions: Py<PyArray2<f64>>,
    /// The grip pairs ``(i, j)`` of the edges, shape (E, 2), int64.
    #[pyo3(get)]
    edges: Py<PyArray2<i64>>,
    /// ``|x1 - x2| - d12`` of the measured positions (m), shape (T,).
    #[pyo3(get)]
    formation_error: Py<PyArray1<f64>>,
    /// Whether each end-effector is held by the timeline, shape (T, N), bool.
    #[pyo3(get)]
    held: Py<PyArray2<bool>>,
    /// The team's phases at ``t[k]``, shape (T, N, n_dims) (run_experiment), else None.
    #[pyo3(get)]
    phase: Option<Py<PyArray3<f64>>>,
    /// Cooperation term c of eq (10) used over step ``k`` (m), shape (T, N, n_dims)
    /// (run_experiment), else None.
    #[pyo3(get)]
    coupling: Option<Py<PyArray3<f64>>>,
    /// The arms' joint angles at ``t[k]`` (rad), shape (T, N, J) for arms of J joints, else
    /// None.
    #[pyo3(get)]
    joint_angles: Option<Py<PyArray3<f64>>>,
    /// Each joint's lower and upper limit (rad), shape (J, 2) for arms, else None.
    #[pyo3(get)]
    joint_limits: Option<Py<PyArray2<f64>>>,
    /// The arm the joint angles belong to (for :meth:`arm_points`); None for point masses.
    arm_model: Option<ArmModel>,
    /// The arms' base poses (world), fixed over the run: position (m) and orientation (w, x,
    /// y, z) per arm, shape (N, 7) (arms), else None. With ``joint_angles`` they place
    /// every link (:meth:`arm_points`).
    #[pyo3(get)]
    arm_bases: Option<Py<PyArray2<f64>>>,
    /// Measured carrier orientations (w, x, y, z), shape (T, N, 4) (grip="rigid"), else None.
    #[pyo3(get)]
    orientation: Option<Py<PyArray3<f64>>>,
    /// Desired carrier orientations (w, x, y, z), shape (T, N, 4) (grip="rigid"), else None.
    #[pyo3(get)]
    orientation_desired: Option<Py<PyArray3<f64>>>,
    /// Measured angular velocities (rad/s), shape (T, N, 3) (grip="rigid"), else None.
    #[pyo3(get)]
    angular_velocity: Option<Py<PyArray3<f64>>>,
    /// Rotational impedance torque over the step (N m), shape (T, N, 3) (grip="rigid"), else
    /// None.
    #[pyo3(get)]
    torque: Option<Py<PyArray3<f64>>>,
    /// Mean moment of the object on each grip about the grip point over the step (N m), shape
    /// (T, N, 3) (grip="rigid"), else None.
    #[pyo3(get)]
    grip_moment: Option<Py<PyArray3<f64>>>,
    /// Internal part of each grip's wrench (force N, moment N m), shape (T, N, 6)
    /// (grip="rigid"), else None.
    #[pyo3(get)]
    internal_wrench: Option<Py<PyArray3<f64>>>,
    /// Largest internal force over the grips, ``max_k |f_k^int|`` (N), shape (T,)
    /// (grip="rigid"), else None.
    #[pyo3(get)]
    internal_force_norm: Option<Py<PyArray1<f64>>>,
    /// Largest internal moment over the grips, ``max_k |m_k^int|`` (N m), shape (T,)
    /// (grip="rigid"), else None.
    #[pyo3(get)]
    internal_moment: Option<Py<PyArray1<f64>>>,
}

/// The rigid grips' record columns, all present or all absent: name and width per carrier
/// (0: one value per row).
const POSE_FIELDS: [(&str, usize); 8] = [
    ("orientation", 4),
    ("orientation_desired", 4),
    ("angular_velocity", 3),
    ("torque", 3),
    ("grip_moment", 3),
    ("internal_wrench", 6),
    ("internal_force_norm", 0),
    ("internal_moment", 0),
];

const RECORD_FIELDS: [&str; 12] = [
    "t",
    "x",
    "v",
    "xd",
    "vd",
    "command",
    "grip_force",
    "internal_force",
    "tensions",
    "edges",
    "formation_error",
    "held",
];

#[pymethods]
impl SceneRecords {
    fn __len__(&self, py: Python<'_>) -> usize {
        self.t.bind(py).len().unwrap_or(0)
    }

    /// Where the arms were: for every row and arm the base, each of the J joints (for the
    /// built-in arm A1 at the base, A6 and A7 together at the wrist) and the grip, world (m),
    /// by the arm's forward kinematics from ``joint_angles`` and ``arm_bases``. A polyline
    /// through each arm's points draws it; the last point is the grip, ``x``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray or None
    ///     Shape (T, N, J + 2, 3) (J = 7 for ``robot="lwr"``); None for point masses (or
    ///     records without ``arm_bases``).
    fn arm_points<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray4<f64>>>> {
        let (Some(q), Some(b), Some(model)) =
            (&self.joint_angles, &self.arm_bases, &self.arm_model)
        else {
            return Ok(None);
        };
        let q = q.bind(py).readonly();
        let b = b.bind(py).readonly();
        let (q, b) = (q.as_array(), b.as_array());
        let (rows, arms) = (q.shape()[0], q.shape()[1]);
        let bases: Vec<Isometry3<f64>> = (0..arms)
            .map(|k| {
                let r = UnitQuaternion::from_quaternion(Quaternion::new(
                    b[[k, 3]],
                    b[[k, 4]],
                    b[[k, 5]],
                    b[[k, 6]],
                ));
                Isometry3::from_parts(Translation3::new(b[[k, 0]], b[[k, 1]], b[[k, 2]]), r)
            })
            .collect();
        let joints = model.dof();
        let per = joints + 2;
        let mut out = Vec::with_capacity(rows * arms * per * 3);
        let mut angles = vec![0.0; joints];
        for i in 0..rows {
            for (k, base) in bases.iter().enumerate() {
                for (j, a) in angles.iter_mut().enumerate() {
                    *a = q[[i, k, j]];
                }
                for p in arm_points(model, base, &angles) {
                    out.extend_from_slice(p.as_slice());
                }
            }
        }
        Ok(Some(
            PyArray1::from_vec(py, out).reshape([rows, arms, per, 3])?,
        ))
    }

    /// The arrays as a dict keyed by attribute name (the same arrays, not copies); ``phase``,
    /// ``coupling``, ``joint_angles``, ``joint_limits``, ``arm_bases``, ``arm_model`` (the
    /// arm's JSON) and the rigid grips' fields only when present.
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
        if let Some(m) = &me.arm_model {
            d.set_item("arm_model", m.to_json())?;
        }
        if let Some(b) = &me.arm_bases {
            d.set_item("arm_bases", b.bind(slf.py()))?;
        }
        if me.orientation.is_some() {
            for (name, _) in POSE_FIELDS {
                d.set_item(name, slf.getattr(name)?)?;
            }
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
        // The number of agents is read from `held` (one flag per agent and row), so a position
        // array that lost an agent is the one named.
        let held = array::<PyArray2<bool>>(d, "held")?;
        let agents = numpy::PyUntypedArrayMethods::shape(held.bind(d.py()))
            .get(1)
            .copied()
            .unwrap_or(0);
        shaped(d.py(), &held, "held", &[rows, agents])?;
        let x = array::<PyArray3<f64>>(d, "x")?;
        shaped(d.py(), &x, "x", &[rows, agents, 3])?;
        let three = |k: &str| -> PyResult<Py<PyArray3<f64>>> {
            let a = array::<PyArray3<f64>>(d, k)?;
            shaped(d.py(), &a, k, &[rows, agents, 3])?;
            Ok(a)
        };
        let one = |k: &str| -> PyResult<Py<PyArray1<f64>>> {
            let a = array::<PyArray1<f64>>(d, k)?;
            shaped(d.py(), &a, k, &[rows])?;
            Ok(a)
        };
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
        let (tensions, edges) = match pair("tensions", "edges")? {
            Some(_) => {
                let e = array::<PyArray2<i64>>(d, "edges")?;
                let n_edges = numpy::PyUntypedArrayMethods::shape(e.bind(d.py()))
                    .first()
                    .copied()
                    .unwrap_or(0);
                shaped(d.py(), &e, "edges", &[n_edges, 2])?;
                let tensions = array::<PyArray2<f64>>(d, "tensions")?;
                shaped(d.py(), &tensions, "tensions", &[rows, n_edges])?;
                (tensions, e)
            }
            // Records saved before the tensions: two grips, the one edge is the beam's axis.
            None if agents == 2 => {
                let f = array::<PyArray1<f64>>(d, "internal_force")?;
                shaped(d.py(), &f, "internal_force", &[rows])?;
                let tensions = f.bind(d.py()).reshape([rows, 1])?.unbind();
                let edges = PyArray1::from_vec(d.py(), vec![0i64, 1])
                    .reshape([1, 2])?
                    .unbind();
                (tensions, edges)
            }
            None => {
                return Err(invalid(
                    "records",
                    "'tensions' and 'edges' entries (more than two grips)",
                    "none",
                ))
            }
        };
        let (phase, coupling) = match pair("phase", "coupling")? {
            Some(_) => {
                let p = array::<PyArray3<f64>>(d, "phase")?;
                let dims = numpy::PyUntypedArrayMethods::shape(p.bind(d.py()))
                    .get(2)
                    .copied()
                    .unwrap_or(0);
                shaped(d.py(), &p, "phase", &[rows, agents, dims])?;
                let c = array::<PyArray3<f64>>(d, "coupling")?;
                shaped(d.py(), &c, "coupling", &[rows, agents, dims])?;
                (Some(p), Some(c))
            }
            None => (None, None),
        };
        let (joint_angles, joint_limits) = match pair("joint_angles", "joint_limits")? {
            Some(_) => {
                let q = array::<PyArray3<f64>>(d, "joint_angles")?;
                let joints = numpy::PyUntypedArrayMethods::shape(q.bind(d.py()))
                    .get(2)
                    .copied()
                    .unwrap_or(0);
                shaped(d.py(), &q, "joint_angles", &[rows, agents, joints])?;
                // Records saved before asymmetric limits hold (J,) symmetric ones, |q| <= l.
                let symmetric = d
                    .get_item("joint_limits")?
                    .is_some_and(|v| v.cast_into::<PyArray1<f64>>().is_ok());
                let l = match symmetric {
                    true => {
                        let old = array::<PyArray1<f64>>(d, "joint_limits")?;
                        shaped(d.py(), &old, "joint_limits", &[joints])?;
                        let old = old.bind(d.py()).readonly();
                        let flat: Vec<f64> =
                            old.as_slice()?.iter().flat_map(|&l| [-l, l]).collect();
                        conv::to_array2(d.py(), flat, joints, 2)?.unbind()
                    }
                    false => array::<PyArray2<f64>>(d, "joint_limits")?,
                };
                shaped(d.py(), &l, "joint_limits", &[joints, 2])?;
                (Some(q), Some(l))
            }
            None => (None, None),
        };
        let joints = joint_angles
            .as_ref()
            .map(|q| numpy::PyUntypedArrayMethods::shape(q.bind(d.py()))[2]);
        // Records saved before arms other than the built-in one had none: the built-in arm.
        let arm_model = match (d.get_item("arm_model")?, joints) {
            (Some(text), Some(joints)) => {
                let text: String = text.extract().map_err(|_| {
                    invalid(
                        "records['arm_model']",
                        "the arm model's JSON text",
                        "another type",
                    )
                })?;
                let model = ArmModel::from_json(&text)?;
                if model.dof() != joints {
                    return Err(invalid(
                        "records['arm_model']",
                        format!("an arm of {joints} joints, as joint_angles"),
                        model.dof(),
                    ));
                }
                Some(model)
            }
            (None, Some(ARM_JOINTS)) => Some(ArmModel::lwr()),
            (None, Some(_)) => {
                return Err(invalid(
                    "records",
                    "an 'arm_model' entry for arms other than the built-in one",
                    "none",
                ))
            }
            (Some(_), None) => {
                return Err(invalid(
                    "records",
                    "'arm_model' only with 'joint_angles' (arms)",
                    "arm_model without joint angles",
                ))
            }
            (None, None) => None,
        };
        // Optional: records saved before the bases were recorded have none.
        let arm_bases = match (d.get_item("arm_bases")?, &joint_angles) {
            (None, _) => None,
            (Some(_), Some(_)) => {
                let b = array::<PyArray2<f64>>(d, "arm_bases")?;
                shaped(d.py(), &b, "arm_bases", &[agents, 7])?;
                check_poses(&b.bind(d.py()).readonly().as_array(), "arm_bases")?;
                Some(b)
            }
            (Some(_), None) => {
                return Err(invalid(
                    "records",
                    "'arm_bases' only with 'joint_angles' (arms)",
                    "arm_bases without joint angles",
                ))
            }
        };
        let present: Vec<bool> = POSE_FIELDS
            .iter()
            .map(|(name, _)| d.contains(name))
            .collect::<PyResult<_>>()?;
        let pose = if present.iter().all(|&p| p) {
            let three = |name: &str, width: usize| -> PyResult<Py<PyArray3<f64>>> {
                let a = array::<PyArray3<f64>>(d, name)?;
                shaped(d.py(), &a, name, &[rows, agents, width])?;
                Ok(a)
            };
            Some((
                [
                    three("orientation", 4)?,
                    three("orientation_desired", 4)?,
                    three("angular_velocity", 3)?,
                    three("torque", 3)?,
                    three("grip_moment", 3)?,
                    three("internal_wrench", 6)?,
                ],
                [one("internal_force_norm")?, one("internal_moment")?],
            ))
        } else if present.iter().any(|&p| p) {
            return Err(invalid(
                "records",
                "all of the rigid grips' entries (orientation ... internal_moment) or none",
                "some",
            ));
        } else {
            None
        };
        let (columns, norms) = match pose {
            Some((c, n)) => (c.map(Some), n.map(Some)),
            None => (Default::default(), Default::default()),
        };
        let [orientation, orientation_desired, angular_velocity, torque, grip_moment, internal_wrench] =
            columns;
        let [internal_force_norm, internal_moment] = norms;
        Ok(SceneRecords {
            orientation,
            orientation_desired,
            angular_velocity,
            torque,
            grip_moment,
            internal_wrench,
            internal_force_norm,
            internal_moment,
            x,
            v: three("v")?,
            xd: three("xd")?,
            vd: three("vd")?,
            command: three("command")?,
            grip_force: three("grip_force")?,
            internal_force: one("internal_force")?,
            tensions,
            edges,
            formation_error: one("formation_error")?,
            held,
            phase,
            coupling,
            joint_angles,
            joint_limits,
            arm_model,
            arm_bases,
            t,
        })
    }
}

/// Each row of `poses` a position (3, finite) and a unit quaternion (w, x, y, z; norm within
/// [`NORM_TOLERANCE`] of 1): what [`SceneRecords::arm_points`] can place arms by.
fn check_poses(poses: &numpy::ndarray::ArrayView2<'_, f64>, name: &str) -> PyResult<()> {
    for (k, row) in poses.rows().into_iter().enumerate() {
        let row: Vec<f64> = row.iter().copied().collect();
        crate::error::check::all_bounded(&format!("{name}[{k}]"), &row)?;
        let norm = row[3..].iter().map(|c| c * c).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > NORM_TOLERANCE {
            return Err(invalid(
                &format!("{name}[{k}]"),
                format!("a position and a unit quaternion (w, x, y, z; norm within {NORM_TOLERANCE:e} of 1)"),
                format!("quaternion norm {norm}"),
            ));
        }
    }
    Ok(())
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

/// Interleaves the per-end-effector `(T, 3)` columns into one `(T, N, 3)` array.
fn column3(py: Python<'_>, rows: usize, cols: &[&[f64]]) -> PyResult<Py<PyArray3<f64>>> {
    interleave(py, rows, cols, 3)
}

/// Interleaves the per-end-effector `(T, width)` columns into one `(T, N, width)` array.
fn interleave(
    py: Python<'_>,
    rows: usize,
    cols: &[&[f64]],
    width: usize,
) -> PyResult<Py<PyArray3<f64>>> {
    let mut out = Vec::with_capacity(rows * width * cols.len());
    for i in 0..rows {
        for c in cols {
            out.extend_from_slice(&c[width * i..width * (i + 1)]);
        }
    }
    Ok(PyArray1::from_vec(py, out)
        .reshape([rows, cols.len(), width])?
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
    let n = r.n_agents();
    let all = |col: fn(&Records, usize) -> &[f64]| (0..n).map(|k| col(r, k)).collect::<Vec<_>>();
    let mut held = Vec::with_capacity(rows * n);
    for i in 0..rows {
        for k in 0..n {
            held.push(r.held(k)[i] != 0.0);
        }
    }
    let e = r.edges().len();
    let edges: Vec<i64> = r
        .edges()
        .iter()
        .flat_map(|&(i, j)| [i as i64, j as i64])
        .collect();
    let joint_angles: Option<Vec<&[f64]>> = (0..n).map(|k| r.joint_angles(k)).collect();
    let pose = |col: fn(&Records, usize) -> Option<&[f64]>, width: usize| {
        let cols: Option<Vec<&[f64]>> = (0..n).map(|k| col(r, k)).collect();
        match cols {
            Some(cols) if r.has_pose() && n > 0 => interleave(py, rows, &cols, width).map(Some),
            _ => Ok(None),
        }
    };
    Ok(SceneRecords {
        orientation: pose(Records::orientation, 4)?,
        orientation_desired: pose(Records::desired_orientation, 4)?,
        angular_velocity: pose(Records::angular_velocity, 3)?,
        torque: pose(Records::torque, 3)?,
        grip_moment: pose(Records::grip_moment, 3)?,
        internal_wrench: pose(Records::internal_wrench, 6)?,
        internal_force_norm: r
            .internal_force_norm()
            .map(|v| conv::to_array1(py, v).unbind()),
        internal_moment: r.internal_moment().map(|v| conv::to_array1(py, v).unbind()),
        t: conv::to_array1(py, r.time()).unbind(),
        x: column3(py, rows, &all(Records::position))?,
        v: column3(py, rows, &all(Records::velocity))?,
        xd: column3(py, rows, &all(Records::desired_position))?,
        vd: column3(py, rows, &all(Records::desired_velocity))?,
        command: column3(py, rows, &all(Records::command))?,
        grip_force: column3(py, rows, &all(Records::grip_force))?,
        internal_force: conv::to_array1(py, r.internal_force()).unbind(),
        tensions: PyArray1::from_slice(py, r.tensions())
            .reshape([rows, e])?
            .unbind(),
        edges: PyArray1::from_vec(py, edges).reshape([e, 2])?.unbind(),
        formation_error: conv::to_array1(py, r.formation_error()).unbind(),
        held: PyArray1::from_vec(py, held).reshape([rows, n])?.unbind(),
        phase: planner
            .map(|p| trace3(py, p.phase(), rows, n, p.dims()))
            .transpose()?,
        coupling: planner
            .map(|p| trace3(py, p.coupling(), rows, n, p.dims()))
            .transpose()?,
        joint_angles: match joint_angles {
            Some(cols) if n > 0 => Some(interleave(py, rows, &cols, r.joint_count())?),
            _ => None,
        },
        joint_limits: match robot {
            Robot::Arm(arm) => {
                let flat: Vec<f64> = arm
                    .model
                    .joints
                    .iter()
                    .flat_map(|j| [j.lower, j.upper])
                    .collect();
                Some(conv::to_array2(py, flat, arm.dof(), 2)?.unbind())
            }
            Robot::Point => None,
        },
        arm_model: match robot {
            Robot::Arm(arm) => Some(arm.model.clone()),
            Robot::Point => None,
        },
        arm_bases: match r.arm_bases() {
            [] => None,
            bases => {
                let flat: Vec<f64> = bases
                    .iter()
                    .flat_map(|b| {
                        let (p, q) = (b.translation.vector, b.rotation);
                        [p.x, p.y, p.z, q.w, q.i, q.j, q.k]
                    })
                    .collect();
                Some(conv::to_array2(py, flat, bases.len(), 7)?.unbind())
            }
        },
    })
}

fn trace3(
    py: Python<'_>,
    v: &[f64],
    rows: usize,
    agents: usize,
    dims: usize,
) -> PyResult<Py<PyArray3<f64>>> {
    Ok(PyArray1::from_slice(py, v)
        .reshape([rows, agents, dims])?
        .unbind())
}
