//! `BeamScene`: the physics scene stepped from Python, one desired state or a whole desired
//! trajectory at a time.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use super::grips::{rows, rows_to_py};
use super::kwargs::{scene_keywords, BeamArg, SceneKwargs};
use super::records::{records_to_py, SceneRecords};
use super::timeline::{timeline_arg, PyTimeline};
use super::MAX_STEPS;
use crate::impedance::{DesiredOrientation, DesiredState};
use crate::orientation::unit;
use crate::py::conv;
use crate::py::errors::invalid;
use crate::scene::{Grip, PlateConfig, Scene};

/// The desired state of one step from `(N, 3)` arrays; missing velocity and acceleration are 0.
fn desired_rows(
    n: usize,
    x: &Bound<'_, PyAny>,
    v: Option<&Bound<'_, PyAny>>,
    a: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<DesiredState>> {
    let x = rows(x, "desired_x", Some(n))?;
    let zero = vec![Vector3::zeros(); n];
    let v = v.map(|v| rows(v, "desired_v", Some(n))).transpose()?;
    let a = a.map(|a| rows(a, "desired_a", Some(n))).transpose()?;
    let (v, a) = (v.unwrap_or_else(|| zero.clone()), a.unwrap_or(zero));
    Ok((0..n)
        .map(|k| DesiredState {
            x: x[k],
            v: v[k],
            a: a[k],
        })
        .collect())
}

/// `n` unit quaternions `(w, x, y, z)` from an `(N, 4)` array, each normalised within
/// [`crate::orientation::NORM_TOLERANCE`] and refused beyond it (named `name[k]`).
fn quaternion_rows(
    obj: &Bound<'_, PyAny>,
    name: &str,
    n: usize,
) -> PyResult<Vec<UnitQuaternion<f64>>> {
    let (v, shape) = conv::array(obj, name)?;
    if shape != [n, 4] {
        return Err(invalid(
            name,
            format!("shape ({n}, 4), one (w, x, y, z) per end-effector"),
            format!("({})", conv::dims_str(&shape)),
        ));
    }
    (0..n)
        .map(|k| {
            let q = unit(&format!("{name}[{k}]"), &v[4 * k..4 * k + 4])?;
            Ok(UnitQuaternion::new_unchecked(Quaternion::new(
                q[0], q[1], q[2], q[3],
            )))
        })
        .collect()
}

/// `(N, 4)` rows `(w, x, y, z)` of unit quaternions.
fn quaternions_to_py<'py>(
    py: Python<'py>,
    q: impl Iterator<Item = UnitQuaternion<f64>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = q.flat_map(|q| [q.w, q.i, q.j, q.k]).collect();
    let n = flat.len() / 4;
    numpy::PyArrayMethods::reshape(&PyArray1::from_vec(py, flat), [n, 4])
}

/// A `(T, N, 3)` array as flat values and T; `rows` fixes T where known.
fn trajectory(
    obj: &Bound<'_, PyAny>,
    name: &str,
    n: usize,
    rows: Option<usize>,
) -> PyResult<(Vec<f64>, usize)> {
    let (v, shape) = conv::array(obj, name)?;
    match shape.as_slice() {
        [t, g, 3] if *g == n && rows.is_none_or(|r| r == *t) => {
            // Named by row, grip and axis here; the scene would only know the grip.
            if let Some(i) = v.iter().position(|c| !c.is_finite()) {
                let (row, grip, axis) = (i / (3 * n), i / 3 % n, i % 3);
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
            Err(invalid(
                name,
                format!("shape ({t}, {n}, 3)"),
                format!("({})", conv::dims_str(&shape)),
            ))
        }
    }
}

/// N >= 2 impedance-controlled end-effectors (eq 11) in a rapier physics world, optionally
/// carrying a rigid beam (two) or a plate (three or more) on rotationally free grips
/// (Section IV-D), with the disturbances of a :class:`Timeline`. Every step is recorded
/// (:attr:`records`).
///
/// Parameters
/// ----------
/// start : array_like (N, 3), optional
///     Initial grip positions (m, world frame), one row per end-effector; default
///     (-0.25, 0, 0) and (0.25, 0, 0), or with ``plate`` its grips lying flat around the origin.
/// timeline : Timeline, optional
///     Pushes, holds and cooperation switches; default: nothing happens.
/// beam : None, bool or dict, default True for N = 2, None otherwise
///     None or False: free end-effectors (the paper's Fig. 4). True: a 1 kg beam of 3 cm
///     square section spanning the two start positions. A dict sets any of ``length`` (m, must
///     equal the start distance), ``mass`` (kg), ``width`` (m), ``center_of_mass`` (m along the
///     beam from its middle toward grip 1, strictly between the grips; default 0).
/// plate : None, bool or dict, default None
///     A plate held at N >= 3 grips (then ``beam`` is None). True: a 2 kg equilateral triangle
///     of 0.5 m sides, 1 cm thick, held at its corners. A dict sets any of ``sides`` and
///     ``side`` (a regular polygon of ``sides`` sides of ``side`` m, one vertex on +y), or
///     ``vertices`` (V, 2) (m, the outline in the plate's plane), ``thickness`` (m), ``mass``
///     (kg), ``grips`` (N, 2) (m, in the plate's plane; default the vertices) and ``inertia``
///     (3, 3) (kg m^2 about the area centroid, plate axes; default the uniform plate's). The
///     start positions must be the grips moved rigidly.
/// gravity : bool or array_like (3,), default False
///     True is (0, 0, -9.81) m/s^2. The end-effectors' own weight is compensated; only the
///     beam's weight reaches the grips.
/// mass, damping, stiffness : float or array_like (3, 3)
///     Impedance gains M (kg, must be isotropic), D (N s/m), K (N/m) of eq (11); a scalar s
///     means s I. Default Table I: 10, 120, 160.
/// dt : float, default 0.001
///     Fixed time step (s).
/// solver_iterations : int, optional
///     rapier's solver iterations, which are also its substeps per step. Default 8 with point
///     masses, 2 with arms (each substep rebuilds the arms' mass matrices; see the README).
/// desired_distance : float, optional
///     d12 (m) of the recorded formation error of two end-effectors; default the beam length or
///     the start distance. None with N != 2 (the start distances of every pair are the
///     formation's).
/// end_effector_radius : float, default 0.05
///     Sets the end-effectors' rotational inertia only (m).
/// robot : {"point", "lwr"} or str or os.PathLike, optional
///     What carries the grips (default None, "point"): one point mass each, driven by eq (11)
///     exactly, or arms under Cartesian impedance control, two or (around a plate) three and
///     more (their own inertia stands in for ``mass``; bases placed outboard of the start
///     grips, facing the other grip of a pair or the grips' centroid): "lwr" the built-in 7-DoF
///     LWR-like arm, or the path of a URDF file (a ``str`` ending in ``.urdf``, or a
///     ``pathlib.Path``) for any serial arm of revolute joints, its limits, link inertias and
///     tool frame read from the file (:data:`coopdmp.LWR_URDF` is the built-in arm).
/// arm_tip : str, optional
///     With a URDF ``robot``: the tool link the grip sits on. Default None: the leaf link
///     behind the most revolute joints.
/// arm_bases : array_like (N, 3), optional
///     With arms: where the arm bases stand (m), one per arm; each faces its start grip and the
///     start posture is solved for. Place them beside the middle of each grip's path for runs
///     that move more than about 0.6 m (the paper's Fig. 6 carry): :func:`arm_bases_beside`
///     computes such bases from the grips' start and goal.
/// arm_posture : array_like (J,), optional
///     With arms of J joints: the arms' rest posture (rad), their start posture with the default
///     placement and the target of their null-space posture control. Default (0, 15, 0, 105, 0,
///     -30, 0) degrees: the flange level, facing the other arm. (0, 15, 0, 105, 0, 60, 0)
///     degrees points the flange down, so that a grip held from above turns about the vertical
///     by the last joint alone (the rigid carry of ``coopdmp reproduce rigid --robot lwr``).
///     A URDF arm's default is its zero posture moved inside the limits: give one that reaches.
/// arm_armature : array_like (J,), optional
///     With arms: each joint's reflected rotor inertia (kg m², >= 0), which a URDF does not
///     state; default None (zeros). The controller's damping acts once per step and needs the
///     joints heavy enough for it at ``dt``: an arm that is not is refused (``arm.armature``),
///     typically a URDF wrist of grams; 0.01 to 0.1 kg m² is what geared drives reflect.
/// grip : {"spherical", "rigid"}, default "spherical"
///     How the grips hold the object. "spherical": rotationally free (the paper's). "rigid":
///     welded, position and orientation; each point carrier is then a rigid body of mass
///     ``mass`` and isotropic inertia ``rotation["inertia"]`` under the 6-D impedance (eq 11
///     and its rotational twin, :meth:`step_pose`); arms (a beam only) track
///     the desired orientation with ``rotation``'s damping and stiffness and their own
///     inertia. The records carry orientations, grip moments and the internal wrench.
///     Needs a beam or plate; no holds.
/// rotation : dict, optional
///     The rigid carriers' rotational impedance: any of ``inertia`` (kg m^2, default 0.1),
///     ``damping`` (N m s/rad, 1.2) and ``stiffness`` (N m/rad, 1.6) -- the paper's
///     omega = 4 rad/s and damping ratio 1.5 about every axis. Unused with spherical grips.
///
/// Raises
/// ------
/// InvalidArgumentError
///     For a bad shape or value, naming the argument (``start``, ``beam.mass``, ``mass`` ...).
#[pyclass(module = "coopdmp._core")]
pub struct BeamScene {
    inner: Scene,
}

scene_keywords! {
#[pymethods]
impl BeamScene {
    #[new]
    fn new(
        py: Python<'py>,
        start: Option<Bound<'py, PyAny>>,
        timeline: Option<Bound<'py, PyAny>>
    ) -> PyResult<Self>,
    signature(start=None, timeline=None, *),
    scene keywords: kw
    {
        let start = start.as_ref().map(|s| rows(s, "start", None)).transpose()?;
        let config = kw.config(py, start, |plate: &PlateConfig| plate.grip_positions(&Vector3::zeros()))?;
        let timeline = timeline_arg(timeline.as_ref())?;
        Ok(BeamScene {
            inner: Scene::new(config, timeline)?,
        })
    }

    /// Advances one ``dt``, the end-effectors tracking a desired state by eq (11).
    ///
    /// Parameters
    /// ----------
    /// desired_x : array_like, shape (N, 3)
    ///     Desired positions (m, world frame), finite.
    /// desired_v : array_like, shape (N, 3), optional
    ///     Desired velocities (m/s); default 0.
    /// desired_a : array_like, shape (N, 3), optional
    ///     Desired accelerations (m/s^2); default 0.
    ///
    /// Returns
    /// -------
    /// ndarray, shape (N, 3)
    ///     The measured grip positions after the step (m).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     An array of another shape or with a non-finite entry.
    /// DivergenceError
    ///     The physics produced a non-finite position, velocity or force.
    #[pyo3(signature = (desired_x, desired_v=None, desired_a=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        desired_x: &Bound<'py, PyAny>,
        desired_v: Option<&Bound<'py, PyAny>>,
        desired_a: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let desired = desired_rows(self.inner.n_agents(), desired_x, desired_v, desired_a)?;
        self.inner.step(&desired)?;
        rows_to_py(py, &self.inner.positions())
    }

    /// Advances one ``dt`` with rigid grips (``grip="rigid"``), the carriers tracking desired
    /// positions by eq (11) and desired orientations by the rotational impedance
    /// ``tau = I w_d' - D_R (w - w_d) + 2 K_R eta eps`` (Caccavale et al. 2008). The
    /// orientations stay the desired ones for later :meth:`step` calls.
    ///
    /// Parameters
    /// ----------
    /// desired_x : array_like, shape (N, 3)
    ///     Desired positions (m, world frame), finite.
    /// desired_q : array_like, shape (N, 4)
    ///     Desired orientations, unit quaternions (w, x, y, z), world frame; normalised within
    ///     a norm of 1 +- 1e-3, refused beyond.
    /// desired_v : array_like, shape (N, 3), optional
    ///     Desired velocities (m/s); default 0.
    /// desired_a : array_like, shape (N, 3), optional
    ///     Desired accelerations (m/s^2); default 0.
    /// desired_omega : array_like, shape (N, 3), optional
    ///     Desired angular velocities (rad/s, world); default 0.
    /// desired_alpha : array_like, shape (N, 3), optional
    ///     Desired angular accelerations (rad/s^2, world); default 0.
    ///
    /// Returns
    /// -------
    /// ndarray, shape (N, 3)
    ///     The measured grip positions after the step (m).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     Spherical grips (they have no orientation to track), an array of another shape, a
    ///     non-finite entry or a quaternion far from unit norm.
    /// DivergenceError
    ///     The physics produced a non-finite position, velocity, force or moment.
    #[pyo3(signature = (desired_x, desired_q, desired_v=None, desired_a=None, desired_omega=None, desired_alpha=None))]
    #[allow(clippy::too_many_arguments)]
    fn step_pose<'py>(
        &mut self,
        py: Python<'py>,
        desired_x: &Bound<'py, PyAny>,
        desired_q: &Bound<'py, PyAny>,
        desired_v: Option<&Bound<'py, PyAny>>,
        desired_a: Option<&Bound<'py, PyAny>>,
        desired_omega: Option<&Bound<'py, PyAny>>,
        desired_alpha: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if self.inner.config().grip != Grip::Rigid {
            return Err(invalid(
                "desired_q",
                "no desired orientations with grip=\"spherical\" (grip=\"rigid\" tracks them)",
                "an array",
            ));
        }
        let n = self.inner.n_agents();
        let desired = desired_rows(n, desired_x, desired_v, desired_a)?;
        let q = quaternion_rows(desired_q, "desired_q", n)?;
        let zero = vec![Vector3::zeros(); n];
        let omega = desired_omega
            .map(|w| rows(w, "desired_omega", Some(n)))
            .transpose()?
            .unwrap_or_else(|| zero.clone());
        let alpha = desired_alpha
            .map(|a| rows(a, "desired_alpha", Some(n)))
            .transpose()?
            .unwrap_or(zero);
        for (name, rows) in [("desired_omega", &omega), ("desired_alpha", &alpha)] {
            for (k, r) in rows.iter().enumerate() {
                if let Some(i) = r.iter().position(|c| !c.is_finite()) {
                    return Err(invalid(&format!("{name}[{k}][{i}]"), "a finite value", r[i]));
                }
            }
        }
        let orientations: Vec<_> = (0..n)
            .map(|k| DesiredOrientation {
                q: q[k],
                omega: omega[k],
                alpha: alpha[k],
            })
            .collect();
        self.inner.step_pose(&desired, &orientations)?;
        rows_to_py(py, &self.inner.positions())
    }

    /// ``"spherical"`` (rotationally free grips, the paper's) or ``"rigid"``.
    #[getter]
    fn grip(&self) -> &'static str {
        match self.inner.config().grip {
            Grip::Spherical => "spherical",
            Grip::Rigid => "rigid",
        }
    }

    /// Measured orientations of the carriers now, (w, x, y, z), shape (N, 4): point masses on
    /// spherical grips never turn (identities); arms report their grip link's.
    #[getter]
    fn orientations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        quaternions_to_py(py, (0..self.inner.n_agents()).map(|k| self.inner.orientation(k)))
    }

    /// Measured angular velocities of the carriers now (rad/s, world), shape (N, 3).
    #[getter]
    fn angular_velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let w: Vec<_> = (0..self.inner.n_agents())
            .map(|k| self.inner.angular_velocity(k))
            .collect();
        rows_to_py(py, &w)
    }

    /// Orientation of the carried object's body frame now, (w, x, y, z), shape (4,), or None
    /// without one (a beam's x axis runs from grip 0 to grip 1).
    #[getter]
    fn object_orientation<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner
            .object_rotation()
            .map(|q| conv::to_array1(py, &[q.w, q.i, q.j, q.k]))
    }

    /// Steps through a whole desired trajectory, one row per step, in one Rust call with the GIL
    /// released. Stops at the first bad row with an error; the rows before it stay stepped.
    ///
    /// Parameters
    /// ----------
    /// desired_x : array_like, shape (T, N, 3)
    ///     Desired positions (m, world frame), T <= 1e7 steps.
    /// desired_v : array_like, shape (T, N, 3), optional
    ///     Desired velocities (m/s); default 0.
    /// desired_a : array_like, shape (T, N, 3), optional
    ///     Desired accelerations (m/s^2); default 0.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     Arrays of other shapes, more than 1e7 rows, or a row with a non-finite entry.
    /// DivergenceError
    ///     The physics produced a non-finite position, velocity or force.
    #[pyo3(signature = (desired_x, desired_v=None, desired_a=None))]
    fn run(
        &mut self,
        py: Python<'_>,
        desired_x: &Bound<'_, PyAny>,
        desired_v: Option<&Bound<'_, PyAny>>,
        desired_a: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let n = self.inner.n_agents();
        let (x, rows) = trajectory(desired_x, "desired_x", n, None)?;
        let v = desired_v
            .map(|v| trajectory(v, "desired_v", n, Some(rows)))
            .transpose()?;
        let a = desired_a
            .map(|a| trajectory(a, "desired_a", n, Some(rows)))
            .transpose()?;
        if rows > MAX_STEPS {
            return Err(invalid("desired_x", "at most 1e7 rows", rows));
        }
        let at = |flat: &Option<(Vec<f64>, usize)>, i: usize| {
            flat.as_ref().map_or(Vector3::zeros(), |(f, _)| {
                Vector3::from_column_slice(&f[3 * i..3 * i + 3])
            })
        };
        let desired: Vec<Vec<DesiredState>> = (0..rows)
            .map(|i| {
                (0..n)
                    .map(|k| DesiredState {
                        x: Vector3::from_column_slice(&x[3 * (n * i + k)..3 * (n * i + k) + 3]),
                        v: at(&v, n * i + k),
                        a: at(&a, n * i + k),
                    })
                    .collect()
            })
            .collect();
        let scene = &mut self.inner;
        py.detach(|| scene.run(&desired))?;
        Ok(())
    }

    /// Measured grip positions now (m), shape (N, 3).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows_to_py(py, &self.inner.positions())
    }

    /// Measured grip velocities now (m/s), shape (N, 3).
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows_to_py(py, &self.inner.velocities())
    }

    /// Number of end-effectors N.
    #[getter]
    fn n_agents(&self) -> usize {
        self.inner.n_agents()
    }

    /// The edges ``(i, j)`` of the grip graph, in the order of the records' ``tensions``.
    #[getter]
    fn edges(&self) -> Vec<(usize, usize)> {
        self.inner.edges().to_vec()
    }

    /// Whether the end-effectors carry a plate.
    #[getter]
    fn has_plate(&self) -> bool {
        self.inner.config().plate.is_some()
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

    /// Centre of mass of the beam or the plate now (m), shape (3,), or None without one.
    #[getter]
    fn beam_center<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner
            .beam_center()
            .map(|c| conv::to_array1(py, c.as_slice()))
    }

    /// Kinetic energy of the end-effectors and the carried object now (J).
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
            "BeamScene(n_agents={}, beam={}, plate={}, grip={}, steps={}, time={})",
            self.inner.n_agents(),
            self.has_beam(),
            self.has_plate(),
            self.grip(),
            self.inner.steps(),
            self.inner.time()
        )
    }
}
}
