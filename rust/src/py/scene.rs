//! `Timeline`, `BeamScene`, `SceneRecords` and `run_experiment`: conversion around
//! [`crate::scene`], no math.
//!
//! Positions, velocities and forces of the two end-effectors cross the boundary as `(2, 3)`
//! arrays (one row per end-effector, world x, y, z); records as `(T,)`, `(T, 2)` and `(T, 2, 3)`
//! arrays. The scene's keyword arguments (start, beam, gravity, impedance gains, dt, solver
//! iterations) are read in one place, `SceneKwargs`, shared by [`BeamScene`] and
//! [`run_experiment`].

use nalgebra::{Matrix3, Vector3};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList};

use super::conv;
use super::dmp::with_partial_record;
use super::errors::invalid;
use super::team::{with_team, AnyTeam, CooperativeTeam};
use crate::dmp::Shape;
use crate::impedance::{DesiredState, ImpedanceGains};
use crate::scene::{
    self as core, ArmConfig, BeamConfig, CouplingSource, Records, Robot, SceneConfig, ARM_JOINTS,
    END_EFFECTORS, STANDARD_GRAVITY,
};
use crate::team::Team;

fn repr(obj: &Bound<'_, PyAny>) -> String {
    obj.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "an object".into())
}

/// An end-effector index given as a Python int: a negative or too large one is an
/// InvalidArgumentError naming `agent`, not pyo3's OverflowError.
fn agent_index(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    if obj.is_instance_of::<PyBool>() {
        return Err(invalid("agent", "an end-effector index 0 or 1", repr(obj)));
    }
    let value: i64 = obj
        .extract()
        .map_err(|_| invalid("agent", "an end-effector index 0 or 1", repr(obj)))?;
    match usize::try_from(value) {
        Ok(k) if k < END_EFFECTORS => Ok(k),
        _ => Err(invalid("agent", "an end-effector index 0 or 1", value)),
    }
}

fn vector3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    Ok(Vector3::from_column_slice(&conv::vector(obj, name, 3)?))
}

/// A `(2, 3)` array as one vector per end-effector.
fn pair(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[Vector3<f64>; END_EFFECTORS]> {
    let (v, _, _) = conv::matrix(obj, name, Some(END_EFFECTORS), Some(3))?;
    Ok(std::array::from_fn(|k| {
        Vector3::from_column_slice(&v[3 * k..3 * k + 3])
    }))
}

fn pair_to_py<'py>(
    py: Python<'py>,
    v: &[Vector3<f64>; END_EFFECTORS],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flat_map(|x| x.iter().copied()).collect();
    conv::to_array2(py, flat, END_EFFECTORS, 3)
}

/// A gain of eq (11): a scalar `s` (meaning `s I`) or a 3 x 3 matrix (row-major); `default`
/// when not given.
fn gain(
    obj: Option<&Bound<'_, PyAny>>,
    name: &str,
    default: Matrix3<f64>,
) -> PyResult<Matrix3<f64>> {
    let Some(obj) = obj else { return Ok(default) };
    if !obj.is_instance_of::<PyBool>() {
        if let Ok(s) = obj.extract::<f64>() {
            return Ok(Matrix3::identity() * s);
        }
    }
    let (v, _, _) = conv::matrix(obj, name, Some(3), Some(3))
        .map_err(|_| invalid(name, "a scalar or a 3 x 3 matrix", repr(obj)))?;
    Ok(Matrix3::from_row_slice(&v))
}

/// `gravity`: True (standard gravity along -z), False (none) or a (3,) vector (m/s^2).
fn gravity(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vector3<f64>> {
    let Some(obj) = obj else {
        return Ok(Vector3::zeros());
    };
    if obj.is_instance_of::<PyBool>() {
        let on: bool = obj.extract()?;
        return Ok(if on {
            Vector3::new(0.0, 0.0, -STANDARD_GRAVITY)
        } else {
            Vector3::zeros()
        });
    }
    vector3(obj, "gravity").map_err(|_| {
        invalid(
            "gravity",
            "True, False or a vector of shape (3,) (m/s^2)",
            repr(obj),
        )
    })
}

/// The `beam` keyword as given, so that an explicit None (no beam) differs from leaving it out
/// (a beam).
enum BeamArg {
    /// Not given.
    Default,
    /// Given, possibly as None.
    Given(Py<PyAny>),
}

impl<'a, 'py> FromPyObject<'a, 'py> for BeamArg {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        Ok(BeamArg::Given(obj.to_owned().unbind()))
    }
}

/// `beam`: None/False (no beam), True (a 1 kg, 3 cm beam spanning the start positions) or a
/// mapping with any of `length`, `mass`, `width`; a missing length is the start distance.
/// Not given: a beam (True).
fn beam(py: Python<'_>, arg: &BeamArg, span: f64) -> PyResult<Option<BeamConfig>> {
    let default = BeamConfig {
        length: span,
        ..BeamConfig::default()
    };
    let BeamArg::Given(obj) = arg else {
        return Ok(Some(default));
    };
    let obj = obj.bind(py);
    if obj.is_none() {
        return Ok(None);
    }
    if obj.is_instance_of::<PyBool>() {
        let on: bool = obj.extract()?;
        return Ok(on.then_some(default));
    }
    let expected = "None, True or a dict with keys 'length', 'mass', 'width'";
    let dict = obj
        .cast::<PyDict>()
        .map_err(|_| invalid("beam", expected, repr(obj)))?;
    let mut b = default;
    for (key, value) in dict.iter() {
        let key: String = key
            .extract()
            .map_err(|_| invalid("beam", expected, format!("key {}", repr(&key))))?;
        let v: f64 = value
            .extract()
            .map_err(|_| invalid(&format!("beam.{key}"), "a number", repr(&value)))?;
        match key.as_str() {
            "length" => b.length = v,
            "mass" => b.mass = v,
            "width" => b.width = v,
            other => return Err(invalid("beam", expected, format!("key '{other}'"))),
        }
    }
    Ok(Some(b))
}

/// The scene keywords shared by `BeamScene` and `run_experiment`, as given (None = default).
struct SceneKwargs<'a, 'py> {
    beam: &'a BeamArg,
    gravity: Option<&'a Bound<'py, PyAny>>,
    mass: Option<&'a Bound<'py, PyAny>>,
    damping: Option<&'a Bound<'py, PyAny>>,
    stiffness: Option<&'a Bound<'py, PyAny>>,
    dt: f64,
    solver_iterations: Option<&'a Bound<'py, PyAny>>,
    desired_distance: Option<f64>,
    end_effector_radius: f64,
    /// `"point"` or `"lwr"` ([`Robot::from_name`]).
    robot: &'a str,
    /// (2, 3) base positions of the arms, or None for the default placement.
    arm_bases: Option<&'a Bound<'py, PyAny>>,
}

impl SceneKwargs<'_, '_> {
    /// The robot model of `robot` and `arm_bases`.
    fn robot(&self) -> PyResult<Robot> {
        let mut robot = Robot::from_name(self.robot)?;
        if let Some(obj) = self.arm_bases {
            let bases = pair(obj, "arm_bases")?;
            // Named as the caller wrote it (the core would say `arm.bases[k]`).
            for (k, b) in bases.iter().enumerate() {
                crate::error::check::all_bounded(&format!("arm_bases[{k}]"), b.as_slice())?;
            }
            match &mut robot {
                Robot::Lwr(arm) => arm.bases = Some(bases),
                Robot::Point => {
                    return Err(invalid(
                        "arm_bases",
                        "None with robot=\"point\" (point masses have no bases)",
                        repr(obj),
                    ))
                }
            }
        }
        Ok(robot)
    }

    /// The scene configuration starting at `start`, validated by the core.
    fn config(
        &self,
        py: Python<'_>,
        start: [Vector3<f64>; END_EFFECTORS],
    ) -> PyResult<SceneConfig> {
        let robot = self.robot()?;
        let defaults = SceneConfig::for_robot(robot);
        let solver_iterations = match self.solver_iterations {
            None => defaults.solver_iterations,
            Some(obj) => {
                let n: i64 = obj
                    .extract()
                    .map_err(|_| invalid("solver_iterations", "an integer >= 1", repr(obj)))?;
                usize::try_from(n)
                    .ok()
                    .filter(|&n| n >= 1)
                    .ok_or_else(|| invalid("solver_iterations", "an integer >= 1", n))?
            }
        };
        let paper = ImpedanceGains::paper();
        let config = SceneConfig {
            gains: ImpedanceGains {
                mass: gain(self.mass, "mass", paper.mass)?,
                damping: gain(self.damping, "damping", paper.damping)?,
                stiffness: gain(self.stiffness, "stiffness", paper.stiffness)?,
            },
            start,
            beam: beam(py, self.beam, (start[1] - start[0]).norm())?,
            gravity: gravity(self.gravity)?,
            dt: self.dt,
            solver_iterations,
            end_effector_radius: self.end_effector_radius,
            desired_distance: self.desired_distance,
            robot,
            ..defaults
        };
        config.validate()?;
        Ok(config)
    }
}

/// The schedule of disturbances of one run (Section IV): pushes on an end-effector (Fig. 4),
/// holds (Fig. 5, 18-22 s) and cooperation switches (Fig. 5, 8 s and 26 s).
///
/// Intervals are half-open, ``[t0, t1)``, in seconds; end-effectors are 0 and 1 (the paper's
/// manipulators 1 and 2). ``push``, ``hold`` and ``cooperation`` return the timeline, so calls
/// chain: ``Timeline().push(1, 4.0, 5.0, [0, 10, 0]).cooperation(8.0, False)``.
#[pyclass(module = "coopdmp._core", name = "Timeline")]
#[derive(Clone)]
pub struct PyTimeline {
    inner: core::Timeline,
}

#[pymethods]
impl PyTimeline {
    /// An empty timeline; cooperation starts ``cooperation`` (on by default, as in the paper).
    #[new]
    #[pyo3(signature = (cooperation=true))]
    fn new(cooperation: bool) -> Self {
        PyTimeline {
            inner: core::Timeline::new(cooperation),
        }
    }

    /// Adds a constant ``force`` (N, world frame, shape (3,)) on end-effector ``agent`` over
    /// ``[t0, t1)`` (s). At rest it deflects the end-effector by ``K^-1 force`` (eq 11).
    fn push<'py>(
        mut slf: PyRefMut<'py, Self>,
        agent: &Bound<'py, PyAny>,
        t0: f64,
        t1: f64,
        force: &Bound<'py, PyAny>,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let k = agent_index(agent)?;
        let f = vector3(force, "force")?;
        slf.inner.push(k, t0, t1, f)?;
        Ok(slf)
    }

    /// Holds end-effector ``agent`` fixed where it is over ``[t0, t1)`` (s), as a hand would;
    /// released at rest.
    fn hold<'py>(
        mut slf: PyRefMut<'py, Self>,
        agent: &Bound<'py, PyAny>,
        t0: f64,
        t1: f64,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let k = agent_index(agent)?;
        slf.inner.hold(k, t0, t1)?;
        Ok(slf)
    }

    /// Switches the DMP coupling (eqs 16-17) ``on`` or off from time ``t`` (s) on.
    fn cooperation(mut slf: PyRefMut<'_, Self>, t: f64, on: bool) -> PyResult<PyRefMut<'_, Self>> {
        slf.inner.cooperation(t, on)?;
        Ok(slf)
    }

    /// Whether cooperation is on at ``t`` (s).
    fn cooperation_on(&self, t: f64) -> bool {
        self.inner.cooperation_on(t)
    }

    /// Whether end-effector ``agent`` is held at ``t`` (s).
    fn is_held(&self, agent: &Bound<'_, PyAny>, t: f64) -> PyResult<bool> {
        Ok(self.inner.is_held(agent_index(agent)?, t))
    }

    /// The pushes as ``(agent, t0, t1, force)`` tuples, in insertion order.
    #[getter]
    fn pushes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for p in self.inner.pushes() {
            let force = conv::to_array1(py, p.force.as_slice());
            out.append((p.agent, p.t0, p.t1, force))?;
        }
        Ok(out)
    }

    /// The holds as ``(agent, t0, t1)`` tuples, in insertion order.
    #[getter]
    fn holds(&self) -> Vec<(usize, f64, f64)> {
        self.inner
            .holds()
            .iter()
            .map(|h| (h.agent, h.t0, h.t1))
            .collect()
    }

    /// The cooperation switches as ``(t, on)`` tuples, sorted by time.
    #[getter]
    fn switches(&self) -> Vec<(f64, bool)> {
        self.inner.switches().to_vec()
    }

    fn __repr__(&self) -> String {
        format!(
            "Timeline(pushes={}, holds={}, switches={})",
            self.inner.pushes().len(),
            self.inner.holds().len(),
            self.inner.switches().len()
        )
    }
}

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
    #[pyo3(get)]
    t: Py<PyArray1<f64>>,
    #[pyo3(get)]
    x: Py<PyArray3<f64>>,
    #[pyo3(get)]
    v: Py<PyArray3<f64>>,
    #[pyo3(get)]
    xd: Py<PyArray3<f64>>,
    #[pyo3(get)]
    vd: Py<PyArray3<f64>>,
    #[pyo3(get)]
    command: Py<PyArray3<f64>>,
    #[pyo3(get)]
    grip_force: Py<PyArray3<f64>>,
    #[pyo3(get)]
    internal_force: Py<PyArray1<f64>>,
    #[pyo3(get)]
    formation_error: Py<PyArray1<f64>>,
    #[pyo3(get)]
    held: Py<PyArray2<bool>>,
    #[pyo3(get)]
    phase: Option<Py<PyArray3<f64>>>,
    #[pyo3(get)]
    coupling: Option<Py<PyArray3<f64>>>,
    #[pyo3(get)]
    joint_angles: Option<Py<PyArray3<f64>>>,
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

fn records_to_py(
    py: Python<'_>,
    r: &Records,
    robot: &Robot,
    planner: Option<PlannerTrace>,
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
            .as_ref()
            .map(|p| trace3(py, &p.phase, rows, p.dims))
            .transpose()?,
        coupling: planner
            .as_ref()
            .map(|p| trace3(py, &p.coupling, rows, p.dims))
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

/// The team's phases and coupling terms, one row per scene step (flat, agent-major).
struct PlannerTrace {
    dims: usize,
    phase: Vec<f64>,
    coupling: Vec<f64>,
}

/// The cooperative team as the planner of the closed loop, recording its phases (before each
/// step, so row `k` is the phase at `t_k`) and coupling terms (after it: the `c` used over the
/// step) for the records. Everything else is forwarded.
struct TracedTeam<S: Shape> {
    team: Team<S>,
    trace: PlannerTrace,
}

impl<S: Shape> core::DesiredSource for TracedTeam<S> {
    fn agents(&self) -> usize {
        self.team.n_agents()
    }
    fn dims(&self) -> usize {
        self.team.n_dims()
    }
    fn set_cooperation(&mut self, on: bool, ramp: f64) -> crate::Result<()> {
        self.team.set_cooperation(on, ramp)
    }
    fn step(&mut self, dt: f64, measured: Option<&[f64]>) -> crate::Result<()> {
        self.trace.phase.extend_from_slice(self.team.phases());
        let result = core::DesiredSource::step(&mut self.team, dt, measured);
        // Also on a divergence: the scene has recorded this step's row already.
        self.trace.coupling.extend_from_slice(self.team.coupling());
        result
    }
    fn positions(&self) -> &[f64] {
        self.team.positions()
    }
    fn velocities(&self) -> &[f64] {
        self.team.velocities()
    }
    fn accelerations(&self) -> &[f64] {
        self.team.accelerations()
    }
}

/// The desired state of one step from `(2, 3)` arrays; missing velocity and acceleration are 0.
fn desired_pair(
    x: &Bound<'_, PyAny>,
    v: Option<&Bound<'_, PyAny>>,
    a: Option<&Bound<'_, PyAny>>,
) -> PyResult<[DesiredState; END_EFFECTORS]> {
    let x = pair(x, "desired_x")?;
    let zero = [Vector3::zeros(); END_EFFECTORS];
    let v = v.map(|v| pair(v, "desired_v")).transpose()?.unwrap_or(zero);
    let a = a.map(|a| pair(a, "desired_a")).transpose()?.unwrap_or(zero);
    Ok(std::array::from_fn(|k| DesiredState {
        x: x[k],
        v: v[k],
        a: a[k],
    }))
}

/// A `(T, 2, 3)` array as flat values and T; `rows` fixes T where known.
fn trajectory(
    obj: &Bound<'_, PyAny>,
    name: &str,
    rows: Option<usize>,
) -> PyResult<(Vec<f64>, usize)> {
    let (v, shape) = conv::array(obj, name)?;
    match shape.as_slice() {
        [t, 2, 3] if rows.is_none_or(|r| r == *t) => {
            // Named by row, grip and axis here; the scene would only know the grip.
            if let Some(i) = v.iter().position(|c| !c.is_finite()) {
                let (row, grip, axis) = (i / 6, i / 3 % 2, i % 3);
                return Err(invalid(
                    &format!("{name}[{row}][{grip}][{axis}]"),
                    "a finite value",
                    v[i],
                ));
            }
            Ok((v, *t))
        }
        _ => {
            let t = rows.map_or("T".to_string(), |r| r.to_string());
            let got = shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ");
            Err(invalid(
                name,
                format!("shape ({t}, 2, 3)"),
                format!("({got})"),
            ))
        }
    }
}

/// Most steps one call may record: a row holds 46 float64 values, so 1e7 rows are 3.7 GB.
const MAX_STEPS: usize = 10_000_000;

/// Two impedance-controlled end-effectors (eq 11) in a rapier physics world, optionally carrying
/// a rigid beam on rotationally free grips (Section IV-D), with the disturbances of a
/// :class:`Timeline`. Every step is recorded (:attr:`records`).
///
/// Parameters
/// ----------
/// start : array_like (2, 3), optional
///     Initial grip positions (m, world frame); default (-0.25, 0, 0) and (0.25, 0, 0).
/// timeline : Timeline, optional
///     Pushes, holds and cooperation switches; default: nothing happens.
/// beam : None, bool or dict, default True
///     None or False: two free end-effectors (the paper's Fig. 4). True: a 1 kg beam of 3 cm
///     square section spanning the start positions. A dict sets any of ``length`` (m, must equal
///     the start distance), ``mass`` (kg), ``width`` (m).
/// gravity : bool or array_like (3,), default False
///     True is (0, 0, -9.81) m/s^2. The end-effectors' own weight is compensated; only the
///     beam's weight reaches the grips.
/// mass, damping, stiffness : float or array_like (3, 3)
///     Impedance gains M (kg, must be isotropic), D (N s/m), K (N/m) of eq (11); a scalar s
///     means s I. Default Table I: 10, 120, 160.
/// dt : float, default 0.001
///     Fixed time step (s).
/// solver_iterations : int, optional
///     rapier's solver iterations, which are also its substeps per step. Default 4 with point
///     masses, 2 with arms (each substep rebuilds the arms' mass matrices; see the README).
/// desired_distance : float, optional
///     d12 (m) of the recorded formation error; default the beam length or the start distance.
/// end_effector_radius : float, default 0.05
///     Sets the end-effectors' rotational inertia only (m).
/// robot : {"point", "lwr"}, default "point"
///     What carries the grips: one point mass each, driven by eq (11) exactly, or two 7-DoF
///     LWR-like arms under Cartesian impedance control (their own inertia stands in for
///     ``mass``; bases placed outboard of the start grips).
/// arm_bases : array_like (2, 3), optional
///     With ``robot="lwr"``: where the two arm bases stand (m); each faces its start grip and the
///     start posture is solved for. Place them beside the middle of each grip's path for runs
///     that move more than about 0.6 m (the paper's Fig. 6 carry): :func:`arm_bases_beside`
///     computes such bases from the grips' start and goal.
///
/// Raises
/// ------
/// InvalidArgumentError
///     For a bad shape or value, naming the argument (``start``, ``beam.mass``, ``mass`` ...).
#[pyclass(module = "coopdmp._core")]
pub struct BeamScene {
    inner: core::Scene,
}

#[pymethods]
impl BeamScene {
    #[new]
    #[pyo3(signature = (start=None, timeline=None, *, beam=BeamArg::Default, gravity=None, mass=None,
        damping=None, stiffness=None, dt=0.001, solver_iterations=None, desired_distance=None,
        end_effector_radius=0.05, robot="point", arm_bases=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        start: Option<&Bound<'_, PyAny>>,
        timeline: Option<&Bound<'_, PyAny>>,
        beam: BeamArg,
        gravity: Option<&Bound<'_, PyAny>>,
        mass: Option<&Bound<'_, PyAny>>,
        damping: Option<&Bound<'_, PyAny>>,
        stiffness: Option<&Bound<'_, PyAny>>,
        dt: f64,
        solver_iterations: Option<&Bound<'_, PyAny>>,
        desired_distance: Option<f64>,
        end_effector_radius: f64,
        robot: &str,
        arm_bases: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let start = match start {
            Some(s) => pair(s, "start")?,
            None => SceneConfig::default().start,
        };
        let config = SceneKwargs {
            beam: &beam,
            gravity,
            mass,
            damping,
            stiffness,
            dt,
            solver_iterations,
            desired_distance,
            end_effector_radius,
            robot,
            arm_bases,
        }
        .config(py, start)?;
        let timeline = timeline_arg(timeline)?;
        Ok(BeamScene {
            inner: core::Scene::new(config, timeline)?,
        })
    }

    /// Advances one ``dt`` tracking ``desired_x`` (2, 3) (m), with ``desired_v`` (m/s) and
    /// ``desired_a`` (m/s^2) of the same shape (default 0). Returns the measured positions (2, 3)
    /// after the step.
    #[pyo3(signature = (desired_x, desired_v=None, desired_a=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        desired_x: &Bound<'py, PyAny>,
        desired_v: Option<&Bound<'py, PyAny>>,
        desired_a: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let desired = desired_pair(desired_x, desired_v, desired_a)?;
        self.inner.step(&desired)?;
        pair_to_py(py, &self.inner.positions())
    }

    /// Steps through a whole desired trajectory, one row per step, in one Rust call with the GIL
    /// released: ``desired_x`` (T, 2, 3) (m), ``desired_v``, ``desired_a`` the same shape
    /// (default 0). Stops at the first bad row with an error; the rows before it stay stepped.
    #[pyo3(signature = (desired_x, desired_v=None, desired_a=None))]
    fn run(
        &mut self,
        py: Python<'_>,
        desired_x: &Bound<'_, PyAny>,
        desired_v: Option<&Bound<'_, PyAny>>,
        desired_a: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let (x, rows) = trajectory(desired_x, "desired_x", None)?;
        let v = desired_v
            .map(|v| trajectory(v, "desired_v", Some(rows)))
            .transpose()?;
        let a = desired_a
            .map(|a| trajectory(a, "desired_a", Some(rows)))
            .transpose()?;
        if rows > MAX_STEPS {
            return Err(invalid("desired_x", "at most 1e7 rows", rows));
        }
        let at = |flat: &Option<(Vec<f64>, usize)>, i: usize| {
            flat.as_ref().map_or(Vector3::zeros(), |(f, _)| {
                Vector3::from_column_slice(&f[3 * i..3 * i + 3])
            })
        };
        let desired: Vec<[DesiredState; END_EFFECTORS]> = (0..rows)
            .map(|i| {
                std::array::from_fn(|k| DesiredState {
                    x: Vector3::from_column_slice(&x[6 * i + 3 * k..6 * i + 3 * k + 3]),
                    v: at(&v, 2 * i + k),
                    a: at(&a, 2 * i + k),
                })
            })
            .collect();
        let scene = &mut self.inner;
        py.detach(|| scene.run(&desired))?;
        Ok(())
    }

    /// Measured grip positions now (m), shape (2, 3).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        pair_to_py(py, &self.inner.positions())
    }

    /// Measured grip velocities now (m/s), shape (2, 3).
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        pair_to_py(py, &self.inner.velocities())
    }

    /// Start time of the next step, ``steps * dt`` (s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> usize {
        self.inner.steps()
    }

    /// The fixed time step (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.config().dt
    }

    /// d12 (m) of the recorded formation error.
    #[getter]
    fn formation_distance(&self) -> f64 {
        self.inner.config().formation_distance()
    }

    /// Whether the end-effectors carry a beam.
    #[getter]
    fn has_beam(&self) -> bool {
        self.inner.config().beam.is_some()
    }

    /// Centre of the beam now (m), shape (3,), or None without a beam.
    #[getter]
    fn beam_center<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner
            .beam_center()
            .map(|c| conv::to_array1(py, c.as_slice()))
    }

    /// Kinetic energy of the end-effectors and the beam now (J).
    #[getter]
    fn kinetic_energy(&self) -> f64 {
        self.inner.kinetic_energy()
    }

    /// A copy of the scene's timeline.
    #[getter]
    fn timeline(&self) -> PyTimeline {
        PyTimeline {
            inner: self.inner.timeline().clone(),
        }
    }

    /// Every step so far as a :class:`SceneRecords` (new arrays on each access).
    #[getter]
    fn records(&self, py: Python<'_>) -> PyResult<SceneRecords> {
        records_to_py(py, self.inner.records(), &self.inner.config().robot, None)
    }

    fn __repr__(&self) -> String {
        format!(
            "BeamScene(beam={}, steps={}, time={})",
            self.has_beam(),
            self.inner.steps(),
            self.inner.time()
        )
    }
}

/// The `timeline` argument: a `Timeline` (copied) or None (nothing happens).
fn timeline_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<core::Timeline> {
    match obj {
        None => Ok(core::Timeline::default()),
        Some(t) => {
            let t = t
                .cast::<PyTimeline>()
                .map_err(|_| invalid("timeline", "a coopdmp.Timeline or None", repr(t)))?;
            Ok(t.borrow().inner.clone())
        }
    }
}

fn coupling_source(name: &str) -> PyResult<CouplingSource> {
    match name {
        "measured" => Ok(CouplingSource::Measured),
        "planned" => Ok(CouplingSource::Planned),
        other => Err(invalid(
            "coupling",
            "'measured' or 'planned'",
            format!("'{other}'"),
        )),
    }
}

/// Closes the loop of the paper's Fig. 1 for ``duration`` seconds: the two-agent
/// :class:`CooperativeTeam` ``team`` plans the desired trajectories, the scene's impedance
/// controllers track them, and the team's coupling comes from the grip positions measured at
/// the start of each step (``coupling="measured"``) or from its own plans (``"planned"``). The
/// timeline's cooperation switches reach the team at once (``ramp=0``) or over ``ramp`` seconds.
///
/// The team's planner axes are the first ``team.n_dims`` world axes; the others stay at the
/// start position. The loop runs in Rust with the GIL released; afterwards ``team`` holds its
/// final state (time, positions, phases, cooperation), as if it had been stepped from Python.
/// On an error ``team`` is left as it was; an error raised while running carries the steps
/// recorded up to it as its ``record`` attribute (a :class:`SceneRecords`).
///
/// Parameters
/// ----------
/// team : CooperativeTeam
///     Two agents, 1 to 3 DoFs each.
/// timeline : Timeline, optional
///     Pushes, holds and cooperation switches; default: nothing, cooperation on.
/// duration : float
///     Seconds to run (``round(duration / dt)`` steps).
/// coupling : {'measured', 'planned'}, default 'measured'
///     Where the coupling term of eqs (16)-(17) comes from. 'measured' makes a push or a held arm
///     reach the other DMP (Figs. 4, 5); 'planned' keeps disagreeing plans in formation before
///     the impedance sees them, which lowers the internal force on a beam (Fig. 6). With a rigid
///     beam the measured distance hardly changes, so 'measured' cannot do that.
/// ramp : float, default 0
///     Seconds over which a cooperation switch takes effect.
/// start : array_like (2, 3), optional
///     Initial grip positions (m); default the team's current positions (zero on the axes beyond
///     ``team.n_dims``).
/// beam, gravity, mass, damping, stiffness, dt, solver_iterations, desired_distance, end_effector_radius, robot, arm_bases
///     As for :class:`BeamScene` (``beam`` defaults to True).
///
/// Returns
/// -------
/// SceneRecords
///
/// Raises
/// ------
/// InvalidArgumentError
///     For a team of other than 2 agents or 1-3 DoFs, or a bad scene argument.
/// DivergenceError
///     If the DMPs or the physics produced a non-finite state (a plan that overflows in its
///     acceleration first is refused by the scene as an InvalidArgumentError on ``desired``);
///     ``err.record`` holds the rows before it.
#[pyfunction]
#[pyo3(signature = (team, timeline=None, *, duration, coupling="measured", ramp=0.0, start=None,
    beam=BeamArg::Default, gravity=None, mass=None, damping=None, stiffness=None, dt=0.001,
    solver_iterations=None, desired_distance=None, end_effector_radius=0.05, robot="point", arm_bases=None))]
#[allow(clippy::too_many_arguments)]
fn run_experiment(
    py: Python<'_>,
    team: &Bound<'_, PyAny>,
    timeline: Option<&Bound<'_, PyAny>>,
    duration: f64,
    coupling: &str,
    ramp: f64,
    start: Option<&Bound<'_, PyAny>>,
    beam: BeamArg,
    gravity: Option<&Bound<'_, PyAny>>,
    mass: Option<&Bound<'_, PyAny>>,
    damping: Option<&Bound<'_, PyAny>>,
    stiffness: Option<&Bound<'_, PyAny>>,
    dt: f64,
    solver_iterations: Option<&Bound<'_, PyAny>>,
    desired_distance: Option<f64>,
    end_effector_radius: f64,
    robot: &str,
    arm_bases: Option<&Bound<'_, PyAny>>,
) -> PyResult<SceneRecords> {
    let coupling = coupling_source(coupling)?;
    crate::error::check::non_negative("ramp", ramp)?;
    let team = team
        .cast::<CooperativeTeam>()
        .map_err(|_| invalid("team", "a coopdmp.CooperativeTeam of 2 agents", repr(team)))?;
    let mut team = team.try_borrow_mut()?;
    let (agents, dims, x) =
        with_team!(&team.inner, t => (t.n_agents(), t.n_dims(), t.positions().to_vec()));
    if agents != END_EFFECTORS {
        return Err(invalid(
            "team",
            "a team of 2 agents (one per end-effector)",
            format!("{agents} agents"),
        ));
    }
    if !(1..=3).contains(&dims) {
        return Err(invalid(
            "team",
            "a team of 1, 2 or 3 DoFs per agent",
            format!("{dims} DoFs"),
        ));
    }
    let start = match start {
        Some(s) => pair(s, "start")?,
        None => std::array::from_fn(|k| {
            let mut p = Vector3::zeros();
            p.as_mut_slice()[..dims].copy_from_slice(&x[k * dims..(k + 1) * dims]);
            p
        }),
    };
    let mut config = SceneKwargs {
        beam: &beam,
        gravity,
        mass,
        damping,
        stiffness,
        dt,
        solver_iterations,
        desired_distance,
        end_effector_radius,
        robot,
        arm_bases,
    }
    .config(py, start)?;
    let steps = conv::rollout_steps(None, Some(duration), || duration, dt)?;
    if steps > MAX_STEPS {
        return Err(invalid(
            "duration",
            format!("at most 1e7 steps of dt = {dt} s"),
            duration,
        ));
    }
    config.capacity = steps;
    let robot = config.robot;
    let timeline = timeline_arg(timeline)?;
    let (run, records, trace) = with_team!(&mut team.inner, t => {
        let source = traced(t.clone(), steps);
        let (run, records, done) =
            py.detach(|| close_loop(config, timeline, source, coupling, ramp, steps))?;
        if run.is_ok() {
            *t = done.team;
        }
        (run, records, done.trace)
    });
    with_partial_record(py, run, (records, trace), |py, (r, tr)| {
        records_to_py(py, &r, &robot, Some(tr))
    })
}

fn traced<S: Shape>(team: Team<S>, steps: usize) -> TracedTeam<S> {
    let len = team.n_agents() * team.n_dims();
    TracedTeam {
        trace: PlannerTrace {
            dims: team.n_dims(),
            phase: Vec::with_capacity(steps * len),
            coupling: Vec::with_capacity(steps * len),
        },
        team,
    }
}

/// Builds the scene and runs the experiment loop on `source` for `steps` steps. The outer error
/// is a bad configuration (nothing ran); the inner result is the run's, with the records and the
/// planner as they were when it ended.
fn close_loop<S: core::DesiredSource>(
    config: SceneConfig,
    timeline: core::Timeline,
    source: S,
    coupling: CouplingSource,
    ramp: f64,
    steps: usize,
) -> crate::Result<(crate::Result<()>, Records, S)> {
    let mut experiment = core::Experiment::new(core::Scene::new(config, timeline)?, source)?;
    experiment.set_coupling(coupling);
    experiment.set_cooperation_ramp(ramp)?;
    let run = experiment.run(steps);
    let (scene, source) = experiment.into_parts();
    Ok((run, scene.into_records(), source))
}

/// A `(2, n)` array of grip positions with `n` in 1..=3, the missing world axes zero (the
/// convention of a planner's axes in `run_experiment`), each entry finite and bounded.
fn grip_pair(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[Vector3<f64>; END_EFFECTORS]> {
    let expected = "an array of shape (2, n) with n = 1, 2 or 3 (m)";
    let (v, shape) = conv::array(obj, name)?;
    let n = match shape.as_slice() {
        [2, n] if (1..=3).contains(n) => *n,
        _ => {
            let got: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
            return Err(invalid(
                name,
                expected,
                format!("shape ({})", got.join(", ")),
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

/// Base positions for the two LWR arms (``arm_bases`` of :class:`BeamScene` and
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
/// start, goal : array_like (2, n)
///     Start and goal of each grip's path (m), n = 1, 2 or 3; the missing world axes are 0, as
///     for a team of ``n`` DoFs in :func:`run_experiment`.
///
/// Returns
/// -------
/// numpy.ndarray (2, 3)
///     One base position per arm (m, world).
///
/// Raises
/// ------
/// InvalidArgumentError
///     For another shape or a non-finite entry, naming ``start`` or ``goal`` (``start[1][0]:
///     expected a finite value, got NaN``).
#[pyfunction]
fn arm_bases_beside<'py>(
    py: Python<'py>,
    start: &Bound<'py, PyAny>,
    goal: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let start = grip_pair(start, "start")?;
    let goal = grip_pair(goal, "goal")?;
    pair_to_py(py, &ArmConfig::bases_beside(&start, &goal))
}

/// Adds `Timeline`, `BeamScene`, `SceneRecords`, `run_experiment` and `arm_bases_beside` to
/// the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTimeline>()?;
    m.add_class::<BeamScene>()?;
    m.add_class::<SceneRecords>()?;
    m.add_function(wrap_pyfunction!(run_experiment, m)?)?;
    m.add_function(wrap_pyfunction!(arm_bases_beside, m)?)?;
    Ok(())
}
