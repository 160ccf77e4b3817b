//! `PoseTeam`: conversion around [`crate::pose_team`], no math. Quaternions are (w, x, y, z).

use super::conv;
use super::dmp::execution;
use super::errors::invalid;
use super::formation::{stability_name, PyFormation};
use super::orientation::PoseDMP;
use crate::cooperative::OrientationCoupling;
use crate::equilibria::{OrientationEquilibrium, SolverOptions};
use crate::orientation::{PoseDmp, Quat};
use crate::pose_team::{PoseTeam as CoreTeam, PoseTeamRollout};
use crate::team::Cooperation;
use numpy::{Complex64, PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// A float64 numpy array of `shape` taking ownership of `v`.
fn array<'py>(py: Python<'py>, v: Vec<f64>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, v)
        .reshape(shape.to_vec())?
        .into_any())
}

fn rollout_dict<'py>(py: Python<'py>, r: PoseTeamRollout) -> PyResult<Bound<'py, PyDict>> {
    let (rows, n) = (r.len(), r.n_agents);
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_vec(py, r.t))?;
    d.set_item("x", array(py, r.x, &[rows, n, 3])?)?;
    d.set_item("v", array(py, r.v, &[rows, n, 3])?)?;
    d.set_item("q", array(py, r.q, &[rows, n, 4])?)?;
    d.set_item("omega", array(py, r.omega, &[rows, n, 3])?)?;
    d.set_item("phase", array(py, r.phase, &[rows, n])?)?;
    d.set_item("coupling", array(py, r.coupling, &[rows, n, 3])?)?;
    d.set_item(
        "orientation_coupling",
        array(py, r.orientation_coupling, &[rows, n, 3])?,
    )?;
    d.set_item("formation_error", PyArray1::from_vec(py, r.formation_error))?;
    d.set_item(
        "orientation_error",
        PyArray1::from_vec(py, r.orientation_error),
    )?;
    Ok(d)
}

fn equilibrium_dict<'py>(
    py: Python<'py>,
    e: OrientationEquilibrium,
) -> PyResult<Bound<'py, PyDict>> {
    let n = e.orientations.len();
    let d = PyDict::new(py);
    d.set_item("orientations", array(py, e.orientations.concat(), &[n, 4])?)?;
    d.set_item("residual", e.residual)?;
    d.set_item("iterations", e.iterations)?;
    d.set_item("is_desired", e.is_desired)?;
    d.set_item("at_goal", e.at_goal)?;
    d.set_item("relative_error", e.relative_error)?;
    let eig: Vec<Complex64> = e
        .eigenvalues
        .iter()
        .map(|l| Complex64::new(l.re, l.im))
        .collect();
    d.set_item("eigenvalues", PyArray1::from_vec(py, eig))?;
    d.set_item("stability", stability_name(e.stability))?;
    Ok(d)
}

/// An (K, N, 4) or (N, 4) array of unit quaternions as flat rows of 4, checked by name.
fn quats(obj: &Bound<'_, PyAny>, name: &str, n: usize, several: bool) -> PyResult<Vec<f64>> {
    let (v, shape) = conv::array(obj, name)?;
    let ok = match shape.as_slice() {
        [a, 4] => *a == n,
        [k, a, 4] => several && *k > 0 && *a == n,
        _ => false,
    };
    if !ok {
        let want = if several {
            format!("shape (K, {n}, 4) or ({n}, 4)")
        } else {
            format!("shape ({n}, 4)")
        };
        return Err(invalid(name, want, conv::shape_str(&shape)));
    }
    Ok(v)
}

/// N cooperative pose DMPs: positions coupled by the formation (eqs 15-17, exactly a
/// :class:`CooperativeTeam` of the position parts), orientations coupled towards the edges'
/// desired relative orientations, the phase slowed by the pose error.
///
/// Each edge (i, j), i < j, wants ``conj(q_j) q_i = q_ij``; the coupling is ``c^R_i = sum_j
/// delta_ij 2 log(q_j q_ij conj(q_i))`` (rad), the orientation law ``tau omega_i = eta_i +
/// orientation_kappa c^R_i`` and the phase ``tau s' = -gamma s / (1 + eta (|c|^2 + length^2
/// |c^R|^2))``. The derivation is in ``docs/pose_coupling.md``. The team copies the DMPs.
///
/// Parameters
/// ----------
/// poses : sequence of PoseDMP
///     One per agent of ``formation``.
/// formation : Formation
///     A 3-D neighbour graph with desired distances d_ij (m) and gains delta_ij (also the
///     gains of the orientation edges).
/// kappa : float, optional
///     Position cooperation weight (eq 16), dimensionless, >= 0; default 10 (Table I).
/// eta : float, optional
///     Phase slowing weight (eq 17), 1/m^2, >= 0; default 10 (Table I).
/// orientation_kappa : float, optional
///     Orientation cooperation weight kappa_R, dimensionless, >= 0; default ``kappa``. 0 with
///     ``length = 0`` leaves the positions exactly those of a CooperativeTeam.
/// length : float, default 0.1
///     L (m/rad), >= 0: one radian of orientation error slows the phase as L metres of
///     position error do.
/// relative : array_like, shape (E, 4), optional
///     Desired relative orientations q_ij (w, x, y, z) per edge in ``formation.edges`` order;
///     default from the goals, ``conj(g_j) g_i``.
/// relative_positions : None, "goals" or array_like, shape (E, 3), optional
///     None (default): the positions are coupled by distance (eq 10). Otherwise each edge
///     (i, j) wants agent i at p_ij (m) in agent j's frame, ``x_i - x_j = R(q_j) p_ij`` (a
///     rigid grasp), and the coupling pulls across the edge as well as along it
///     (:meth:`set_relative_positions`); "goals" takes p_ij from the goal poses.
/// scheme : {'euler', 'rk4'}, default 'euler'
///     Integration of the positions (the orientations step by the exponential map).
///
/// Raises
/// ------
/// InvalidArgumentError
///     A count other than the formation's N, a formation not in 3-D, a gain that is not
///     finite and >= 0, a non-unit relative orientation (named ``relative[k]``), relative
///     positions of another shape or not finite.
#[pyclass(module = "coopdmp._core", name = "PoseTeam")]
pub struct PyPoseTeam {
    pub(super) inner: CoreTeam,
}

impl PyPoseTeam {
    fn n(&self) -> usize {
        self.inner.n_agents()
    }

    fn default_duration(&self) -> f64 {
        (0..self.n())
            .filter_map(|i| self.inner.orientation_dmp(i).ok().map(|o| o.duration()))
            .fold(0.0, f64::max)
    }
}

#[pymethods]
impl PyPoseTeam {
    #[new]
    #[pyo3(signature = (poses, formation, *, kappa=None, eta=None, orientation_kappa=None,
        length=0.1, relative=None, relative_positions=None, scheme="euler"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        poses: &Bound<'_, PyAny>,
        formation: PyRef<'_, PyFormation>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::kappa)] kappa: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::eta)] eta: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::orientation_kappa)]
        orientation_kappa: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::real::length)] length: f64,
        relative: Option<&Bound<'_, PyAny>>,
        relative_positions: Option<&Bound<'_, PyAny>>,
        scheme: &str,
    ) -> PyResult<Self> {
        let items: Vec<Bound<'_, PyAny>> = poses
            .try_iter()
            .map_err(|_| invalid("poses", "a list of PoseDMP", "a non-iterable"))?
            .collect::<PyResult<_>>()?;
        let mut list: Vec<PoseDmp> = Vec::with_capacity(items.len());
        for (i, it) in items.iter().enumerate() {
            let name = format!("poses[{i}]");
            let d = it
                .cast::<PoseDMP>()
                .map_err(|_| invalid(&name, "a PoseDMP", conv::type_name(it)))?;
            list.push(conv::borrow(d, &name)?.inner.clone());
        }
        let paper = Cooperation::paper_discrete();
        let kappa = kappa.unwrap_or(paper.kappa);
        let coop = Cooperation {
            kappa,
            eta: eta.unwrap_or(paper.eta),
            sync: 0.0,
        };
        let coupling = OrientationCoupling {
            kappa: orientation_kappa.unwrap_or(kappa),
            length,
        };
        let exec = execution("shared", 0.0, 0.0, scheme, None)?;
        let f = formation.inner.clone();
        if list.len() != f.n_agents() {
            return Err(invalid(
                "poses",
                format!("one PoseDMP per agent of the formation ({})", f.n_agents()),
                format!("{} PoseDMPs", list.len()),
            ));
        }
        let mut inner = CoreTeam::new(&list, f, coop, coupling, exec)?;
        if let Some(r) = relative {
            let e = inner.formation().edges().len();
            let v = quats(r, "relative", e, false)?;
            inner.set_relative_orientations(&v)?;
        }
        let mut team = PyPoseTeam { inner };
        if let Some(r) = relative_positions {
            team.set_relative_positions(Some(r))?;
        }
        Ok(team)
    }

    /// Agents N.
    #[getter]
    fn n_agents(&self) -> usize {
        self.n()
    }

    /// The formation graph.
    #[getter]
    fn formation(&self) -> PyFormation {
        PyFormation {
            inner: self.inner.formation().clone(),
        }
    }

    /// Desired positions (m), shape (N, 3).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.inner.positions().to_vec(), &[self.n(), 3])
    }

    /// Desired velocities (m/s), shape (N, 3).
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.inner.team().velocities().to_vec(), &[self.n(), 3])
    }

    /// Desired orientations (w, x, y, z), shape (N, 4).
    #[getter]
    fn orientations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.inner.orientations().concat(), &[self.n(), 4])
    }

    /// Angular velocities (rad/s, world frame), shape (N, 3).
    #[getter]
    fn angular_velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut v = Vec::with_capacity(3 * self.n());
        for i in 0..self.n() {
            v.extend_from_slice(self.inner.angular_velocity(i)?);
        }
        array(py, v, &[self.n(), 3])
    }

    /// Each agent's one phase, shape (N,).
    #[getter]
    fn phases<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = (0..self.n())
            .map(|i| self.inner.phase(i))
            .collect::<crate::Result<Vec<f64>>>()?;
        array(py, v, &[self.n()])
    }

    /// Position cooperation terms c (m, eq 10), shape (N, 3).
    #[getter]
    fn coupling<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.inner.team().coupling().to_vec(), &[self.n(), 3])
    }

    /// Orientation cooperation terms c^R (rad), shape (N, 3).
    #[getter]
    fn orientation_coupling<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(
            py,
            self.inner.orientation_coupling_term().concat(),
            &[self.n(), 3],
        )
    }

    /// Goal positions (m), shape (N, 3).
    #[getter]
    fn goals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.inner.team().goals().to_vec(), &[self.n(), 3])
    }

    /// Goal orientations (w, x, y, z), shape (N, 4).
    #[getter]
    fn goal_orientations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.inner.goal_orientations().concat(), &[self.n(), 4])
    }

    /// The desired relative orientations q_ij (w, x, y, z), shape (E, 4), in
    /// ``formation.edges`` order.
    #[getter]
    fn relative_orientations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let r = self.inner.relative_orientations();
        array(py, r.concat(), &[r.len(), 4])
    }

    /// Sets the desired relative orientations of the edges.
    ///
    /// Parameters
    /// ----------
    /// relative : array_like, shape (E, 4)
    ///     q_ij (w, x, y, z) per edge in ``formation.edges`` order, unit within NORM_TOLERANCE.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     Another shape, a non-finite entry, or a quaternion that is not unit (named
    ///     ``relative[k]``).
    fn set_relative_orientations(&mut self, relative: &Bound<'_, PyAny>) -> PyResult<()> {
        let e = self.inner.formation().edges().len();
        let v = quats(relative, "relative", e, false)?;
        Ok(self.inner.set_relative_orientations(&v)?)
    }

    /// The relative positions p_ij of the displacement coupling (m, agent j's frame), shape
    /// (E, 3), or None with the distance coupling of eq (10).
    #[getter]
    fn relative_positions<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.inner
            .relative_positions()
            .map(|p| array(py, p.concat(), &[p.len(), 3]))
            .transpose()
    }

    /// Couples the positions towards a relative position per edge instead of a distance:
    /// edge (i, j), i < j, wants ``x_i - x_j = R(q_j) p_ij``, as a rigid grasp holds it, with
    /// ``c_i = -sum_j delta_ij (x_i - x_j - o_ij)`` in eqs (16)-(17) in place of eq (10) and
    /// ``o_ij = (R(q_j) + R(q_i conj(q_ij))) p_ij / 2`` at each step's start
    /// (``docs/pose_coupling.md``).
    ///
    /// Parameters
    /// ----------
    /// relative : None, "goals" or array_like, shape (E, 3)
    ///     p_ij (m) per edge in ``formation.edges`` order; "goals": ``R(G_j)^T (g_i - g_j)`` of
    ///     the goal poses; None: back to the distance coupling (a CooperativeTeam's positions,
    ///     bit for bit).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     Another shape or a non-finite entry (named ``relative_positions``), another string.
    #[pyo3(signature = (relative))]
    fn set_relative_positions(&mut self, relative: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let Some(r) = relative.filter(|r| !r.is_none()) else {
            return Ok(self.inner.set_relative_positions(None)?);
        };
        let flat = if let Ok(s) = r.extract::<String>() {
            if s != "goals" {
                return Err(invalid(
                    "relative_positions",
                    "None, \"goals\" or an (E, 3) array",
                    format!("'{s}'"),
                ));
            }
            self.inner.relative_positions_from_goals()
        } else {
            let e = self.inner.formation().edges().len();
            let (v, shape) = conv::array(r, "relative_positions")?;
            if shape != [e, 3] {
                return Err(invalid(
                    "relative_positions",
                    format!("shape ({e}, 3), one p_ij per edge"),
                    format!("({})", conv::dims_str(&shape)),
                ));
            }
            v
        };
        Ok(self.inner.set_relative_positions(Some(&flat))?)
    }

    /// kappa_R, dimensionless.
    #[getter]
    fn orientation_kappa(&self) -> f64 {
        self.inner.orientation_coupling().kappa
    }

    /// L (m/rad).
    #[getter]
    fn length(&self) -> f64 {
        self.inner.orientation_coupling().length
    }

    /// Sets the orientation coupling's gains.
    ///
    /// Parameters
    /// ----------
    /// orientation_kappa : float, optional
    ///     kappa_R (dimensionless), finite and >= 0; default (None) unchanged.
    /// length : float, optional
    ///     L (m/rad), finite and >= 0; default (None) unchanged.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A value that is not finite and >= 0.
    #[pyo3(signature = (orientation_kappa=None, length=None))]
    fn set_orientation_coupling(
        &mut self,
        #[pyo3(from_py_with = crate::py::conv::opt_real::orientation_kappa)]
        orientation_kappa: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::length)] length: Option<f64>,
    ) -> PyResult<()> {
        let c = self.inner.orientation_coupling();
        Ok(self.inner.set_orientation_coupling(OrientationCoupling {
            kappa: orientation_kappa.unwrap_or(c.kappa),
            length: length.unwrap_or(c.length),
        })?)
    }

    /// The largest edge angle from its relative orientation (rad) at the current state.
    #[getter]
    fn relative_orientation_error(&self) -> f64 {
        self.inner.relative_orientation_error()
    }

    /// The current cooperation scale in [0, 1].
    #[getter]
    fn cooperation(&self) -> f64 {
        self.inner.team().cooperation()
    }

    /// Time since the last reset (s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Switch cooperation (positions and orientations together) on or off.
    ///
    /// Parameters
    /// ----------
    /// on : bool
    ///     Cooperation on (the gains as given) or off (scaled to 0).
    /// ramp : float, default 0.0
    ///     Seconds (finite, >= 0) over which the scale changes linearly; 0 switches at once.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A ``ramp`` that is not finite and >= 0.
    #[pyo3(signature = (on, ramp=0.0))]
    fn set_cooperation(
        &mut self,
        on: bool,
        #[pyo3(from_py_with = crate::py::conv::real::ramp)] ramp: f64,
    ) -> PyResult<()> {
        Ok(self.inner.set_cooperation(on, ramp)?)
    }

    /// Restart every agent at rest, phases and time reset.
    ///
    /// Parameters
    /// ----------
    /// orientations : array_like, shape (N, 4), optional
    ///     Start orientations (w, x, y, z), unit within NORM_TOLERANCE; default each DMP's
    ///     start orientation. The positions restart at their starts either way.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     Another shape, a non-finite entry, or a quaternion that is not unit (named by row).
    #[pyo3(signature = (orientations=None))]
    fn reset(&mut self, orientations: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        match orientations {
            None => Ok(self.inner.reset()?),
            Some(o) => {
                let v = quats(o, "orientations", self.n(), false)?;
                Ok(self.inner.reset_orientations(&v)?)
            }
        }
    }

    /// Advance by one step.
    ///
    /// Parameters
    /// ----------
    /// dt : float, default 0.001
    ///     Step (s), finite and > 0.
    ///
    /// Returns
    /// -------
    /// x : ndarray, shape (N, 3)
    ///     Positions after the step (m).
    /// q : ndarray, shape (N, 4)
    ///     Orientations after the step (w, x, y, z).
    #[pyo3(signature = (dt=0.001))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        self.inner.step(dt)?;
        Ok((self.positions(py)?, self.orientations(py)?))
    }

    /// Run the team and record every step.
    ///
    /// Parameters
    /// ----------
    /// dt : float, default 0.001
    ///     Step (s).
    /// n_steps : int, optional
    ///     Steps; default ``duration / dt``.
    /// duration : float, optional
    ///     Seconds; default the longest member's nominal duration.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``t`` (T,), ``x``, ``v``, ``omega``, ``coupling``, ``orientation_coupling`` (T, N, 3),
    ///     ``q`` (T, N, 4), ``phase`` (T, N), ``formation_error`` and ``orientation_error``
    ///     (T,; the largest edge angle, rad); the current state first.
    ///
    /// Raises
    /// ------
    /// DivergenceError
    ///     The team diverged; its ``record`` holds the rows up to the last finite state.
    #[pyo3(signature = (dt=0.001, n_steps=None, duration=None))]
    fn rollout<'py>(
        &mut self,
        py: Python<'py>,
        #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
        n_steps: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::duration)] duration: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        crate::integrate::check_dt(dt)?;
        let n_steps = conv::opt_count(n_steps, "n_steps", "count")?;
        let steps = conv::rollout_steps(n_steps, duration, || self.default_duration(), dt)?;
        let n = self.n();
        let rows = crate::dmp::check_record_size(steps, PoseTeamRollout::width(n))?;
        let mut record = PoseTeamRollout::with_capacity(n, rows);
        let inner = &mut self.inner;
        let result = super::interrupt::chunked(py, steps, |done, k| {
            if done == 0 {
                inner.rollout_start(&mut record);
            }
            inner.rollout_span(dt, k, &mut record)
        })?;
        match result {
            Ok(()) => rollout_dict(py, record),
            Err(e) => {
                let err: PyErr = e.into();
                let partial = rollout_dict(py, record)?;
                let _ = err.value(py).setattr("record", partial);
                Err(err)
            }
        }
    }

    /// The orientation equilibria of the team (the rotational eq 20, ``docs/pose_coupling.md``):
    /// ``2 log(g_i conj q_i) = -(orientation_kappa / beta) c^R_i(q)``, with the team's alpha,
    /// beta, tau (the same for every agent) and kappa_R (> 0).
    ///
    /// Parameters
    /// ----------
    /// starts : array_like, shape (K, N, 4) or (N, 4), optional
    ///     Newton starts; default the goal orientations and 16 seeded random turns of them (up
    ///     to pi/2 rad).
    /// tol : float, default 1e-11
    ///     Newton stops at ``max |F| <= tol`` (rad).
    ///
    /// Returns
    /// -------
    /// list of dict
    ///     ``orientations`` (N, 4), ``residual`` (rad), ``iterations``, ``is_desired`` (every
    ///     edge holds), ``at_goal``, ``relative_error`` (rad), ``eigenvalues`` (complex, 1/s, of
    ///     the linearised (eta, w) system), ``stability`` ('stable', 'marginal', 'saddle',
    ///     'unstable'), in the order found.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     Agents with different alpha, beta or tau, kappa_R = 0, a bad start.
    #[pyo3(signature = (starts=None, *, tol=1e-11))]
    fn equilibria<'py>(
        &self,
        py: Python<'py>,
        starts: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = crate::py::conv::real::tol)] tol: f64,
    ) -> PyResult<Bound<'py, PyList>> {
        let n = self.n();
        let starts: Option<Vec<Quat>> = match starts {
            None => None,
            Some(s) => Some(
                quats(s, "starts", n, true)?
                    .chunks_exact(4)
                    .map(|c| [c[0], c[1], c[2], c[3]])
                    .collect(),
            ),
        };
        let options = SolverOptions {
            tol,
            ..SolverOptions::default()
        };
        let inner = &self.inner;
        let found = py.detach(|| inner.orientation_equilibria(starts.as_deref(), &options))?;
        let out = PyList::empty(py);
        for e in found {
            out.append(equilibrium_dict(py, e)?)?;
        }
        Ok(out)
    }

    fn __repr__(&self) -> String {
        let c = self.inner.orientation_coupling();
        format!(
            "PoseTeam(n_agents={}, n_edges={}, orientation_kappa={}, length={})",
            self.n(),
            self.inner.formation().edges().len(),
            c.kappa,
            c.length
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPoseTeam>()
}
