//! `CooperativeTeam` and `TeamRollout`: conversion around [`crate::team`], no math.

use super::conv;
use super::dmp::{execution, with_partial_record, DiscreteDMP, PeriodicDMP};
use super::errors::{invalid, warn_formation, NotFittedError};
use super::formation::PyFormation;
use super::into;
use crate::dmp::{DiscreteShape, PeriodicShape};
use crate::io::TeamConfig;
use crate::team::{Cooperation, Team, TeamRollout as CoreRollout};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// The record of a team rollout: ``t`` (T,), and ``x``, ``v``, ``a``, ``phase``, ``coupling`` of
/// shape (T, n_agents, n_dims), float64.
#[pyclass(frozen, module = "coopdmp._core")]
pub struct TeamRollout {
    /// Time of each sample (s), shape (T,).
    #[pyo3(get)]
    t: Py<PyArray1<f64>>,
    /// Desired positions (m), shape (T, N, n).
    #[pyo3(get)]
    x: Py<PyArray3<f64>>,
    /// Desired velocities (m/s), shape (T, N, n).
    #[pyo3(get)]
    v: Py<PyArray3<f64>>,
    /// Accelerations of the transformation systems (m/s^2), shape (T, N, n).
    #[pyo3(get)]
    a: Py<PyArray3<f64>>,
    /// Phases (s_k, or phi_k in rad), shape (T, N, n).
    #[pyo3(get)]
    phase: Py<PyArray3<f64>>,
    /// Cooperation terms c (m), eq (10), shape (T, N, n).
    #[pyo3(get)]
    coupling: Py<PyArray3<f64>>,
    /// Formation error of each row, shape (T,), dimensionless: the largest relative distance
    /// error over the edges, ``max_(i,j) | |x_i - x_j| - d_ij | / d_ij``, of the desired
    /// positions ``x`` (the deviation from the minimum of the potential of eq 9).
    #[pyo3(get)]
    formation_error: Py<PyArray1<f64>>,
}

#[pymethods]
impl TeamRollout {
    fn __len__(&self, py: Python<'_>) -> usize {
        self.t.bind(py).len()
    }

    /// ``TeamRollout(T=..., n_agents=..., n_dims=...)``: shapes, not arrays.
    fn __repr__(&self, py: Python<'_>) -> String {
        let s = self.x.bind(py).shape().to_vec();
        format!(
            "TeamRollout(T={}, n_agents={}, n_dims={})",
            s[0], s[1], s[2]
        )
    }

    /// The arrays as a dict keyed by attribute name (``t``, ``x``, ``v``, ``a``, ``phase``,
    /// ``coupling``, ``formation_error``; the same arrays, not copies).
    fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let d = pyo3::types::PyDict::new(slf.py());
        for name in ["t", "x", "v", "a", "phase", "coupling", "formation_error"] {
            d.set_item(name, slf.getattr(name)?)?;
        }
        Ok(d)
    }
}

fn to3<'py>(
    py: Python<'py>,
    v: Vec<f64>,
    rows: usize,
    agents: usize,
    dims: usize,
) -> PyResult<Py<PyArray3<f64>>> {
    Ok(PyArray1::from_vec(py, v)
        .reshape([rows, agents, dims])?
        .unbind())
}

pub(super) fn rollout_to_py(py: Python<'_>, r: CoreRollout) -> PyResult<TeamRollout> {
    let (rows, na, nd) = (r.len(), r.n_agents, r.n_dims);
    Ok(TeamRollout {
        t: PyArray1::from_vec(py, r.t).unbind(),
        x: to3(py, r.x, rows, na, nd)?,
        v: to3(py, r.v, rows, na, nd)?,
        a: to3(py, r.a, rows, na, nd)?,
        phase: to3(py, r.phase, rows, na, nd)?,
        coupling: to3(py, r.coupling, rows, na, nd)?,
        formation_error: PyArray1::from_vec(py, r.formation_error).unbind(),
    })
}

pub(super) enum AnyTeam {
    Discrete(Team<DiscreteShape>),
    Periodic(Team<PeriodicShape>),
}

/// Runs `$body` with `$t` bound to the inner team of either kind.
macro_rules! with_team {
    ($team:expr, $t:ident => $body:expr) => {
        match $team {
            AnyTeam::Discrete($t) => $body,
            AnyTeam::Periodic($t) => $body,
        }
    };
}
pub(super) use with_team;

/// N robots x n DoFs of cooperative DMPs coupled by a formation (eqs 15-17).
///
/// The team copies the DMPs it is built from (read them back with :attr:`dmps`); later changes
/// to the originals change nothing in the team.
///
/// Parameters
/// ----------
/// dmps : sequence of DiscreteDMP, or of PeriodicDMP
///     N fitted DMPs, one per agent, all of one kind and with the formation's n_dims.
/// formation : Formation
///     The neighbour graph with desired distances d_ij (m) and gains delta_ij.
/// kappa : float, optional
///     Weight of the cooperation term in the transformation system (eq 16), dimensionless,
///     0 to 1e9 (the top of GAIN_RANGE); default Table I: 10 (discrete), 1 (periodic).
/// eta : float, optional
///     Weight of the cooperation term in the phase slowing (eq 17), 1/m^2, 0 to 1e9; default
///     as ``kappa``.
/// sync : float, default 0.0
///     Phase synchronisation gain rho of periodic agents (rad/(m^2 s)); an extension, 0 = the
///     paper's equations. Must be 0 for discrete teams.
/// phase_mode : {'per_dof', 'shared'}, default 'per_dof'
///     One phase per DoF (eq 17) or one per agent.
/// alpha_err, gamma_err : float, default 0.0
///     Tracking feedback gains of eqs (13)-(14) (dimensionless, 1/m^2), active with measured
///     positions.
/// scheme : {'euler', 'rk4'}, default 'euler'
///     Fixed-step integration.
/// substeps : int, default 1
///     Integration substeps per step.
///
/// Raises
/// ------
/// NotFittedError
///     A DMP that was never fitted nor given weights, a start or a goal (named ``dmps[i]``).
/// InvalidArgumentError
///     Mixed kinds, a DMP count other than the formation's N, a dimension mismatch, a gain
///     that is not finite and >= 0, ``sync`` on a discrete team.
///
/// Warns
/// -----
/// FormationWarning
///     Goals whose distances differ from the formation's (naming the edge and the mismatch in
///     m), or neighbours that start at the same position (no coupling direction).
#[pyclass(module = "coopdmp._core")]
pub struct CooperativeTeam {
    pub(super) inner: AnyTeam,
}

pub(super) enum AnyConfig {
    Discrete(TeamConfig<DiscreteShape>),
    Periodic(TeamConfig<PeriodicShape>),
}

impl CooperativeTeam {
    /// Builds the team of a configuration (what the constructor was given).
    pub(super) fn from_config(config: AnyConfig) -> PyResult<Self> {
        Ok(match config {
            AnyConfig::Discrete(c) => Self::from_team(AnyTeam::Discrete(c.build()?)),
            AnyConfig::Periodic(c) => Self::from_team(AnyTeam::Periodic(c.build()?)),
        })
    }

    /// Wraps a team (built or loaded).
    pub(super) fn from_team(inner: AnyTeam) -> Self {
        CooperativeTeam { inner }
    }

    /// A rollout's default length (s): the longest member's duration (discrete) or period
    /// (periodic), read from the live team (so a time scale lengthens it).
    pub(super) fn default_duration(&self) -> f64 {
        let longest = |d: &mut dyn Iterator<Item = f64>| d.fold(0.0, f64::max);
        match &self.inner {
            AnyTeam::Discrete(t) => longest(
                &mut (0..t.n_agents()).filter_map(|i| t.member(i).ok().map(|d| d.duration())),
            ),
            AnyTeam::Periodic(t) => {
                longest(&mut (0..t.n_agents()).filter_map(|i| t.member(i).ok().map(|d| d.period())))
            }
        }
    }

    /// Warns (:class:`FormationWarning`) about goals whose distances differ from the formation's
    /// (`goals`) and about neighbours at the same position (`positions`).
    fn warn_geometry(&self, py: Python<'_>, goals: bool, positions: bool) -> PyResult<()> {
        let f = with_team!(&self.inner, t => t.formation().clone());
        if goals {
            let g = with_team!(&self.inner, t => t.goals().to_vec());
            for (i, j, d, r) in f.mismatched_edges(&g, GOAL_TOLERANCE)? {
                warn_formation(
                    py,
                    &format!(
                        "goals: edge ({i}, {j}) wants a distance of {d} m, the goals are {} m \
                         apart (mismatch {:+.3e} m); the team cannot reach its goals and hold the \
                         formation at once (eq 20)",
                        short(r),
                        r - d
                    ),
                )?;
            }
        }
        if positions {
            let x = with_team!(&self.inner, t => t.positions().to_vec());
            for (i, j) in f.coinciding_edges(&x)? {
                warn_formation(
                    py,
                    &format!(
                        "positions: agents {i} and {j} (an edge) are at the same position; their \
                         coupling (eq 10) has no direction and is 0 until they part"
                    ),
                )?;
            }
        }
        Ok(())
    }
}

/// `x` to 9 decimals without trailing zeros (a distance computed by a square root, shown as
/// the user would write it: 0.53, not 0.5299999999999999).
fn short(x: f64) -> String {
    let s = format!("{x:.9}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Relative tolerance on `|g_i - g_j|` against `d_ij` before the goals count as not holding the
/// formation (a fraction of `d_ij`; 1e-6 lets goals read from demonstrations or rounded in a
/// file pass).
const GOAL_TOLERANCE: f64 = 1e-6;

/// Never fitted nor configured, and standing still ([`crate::dmp::Dmp::is_unfitted`]).
pub(super) fn unfitted<S: crate::dmp::Shape>(d: &crate::dmp::Dmp<S>, configured: bool) -> bool {
    !configured && d.is_unfitted()
}

/// The refusal of an unfitted member ([`crate::dmp::Dmp::is_unfitted`]).
fn not_fitted(i: usize) -> PyErr {
    NotFittedError::new_err(format!(
        "dmps[{i}]: expected a fitted DMP (fit it, or give it weights, or a goal away from its \
         start), got one that learned nothing and would stand still"
    ))
}

impl CooperativeTeam {
    fn shape2<'py>(&self, py: Python<'py>, v: &[f64]) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (na, nd) = with_team!(&self.inner, t => (t.n_agents(), t.n_dims()));
        conv::to_array2(py, v.to_vec(), na, nd)
    }

    fn flat(&self, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
        let (na, nd) = with_team!(&self.inner, t => (t.n_agents(), t.n_dims()));
        let (v, _, _) = conv::finite_matrix(obj, name, Some(na), Some(nd))?;
        Ok(v)
    }

    /// Rows of `N n` values as a (T, N, n) array.
    fn rows3<'py>(&self, py: Python<'py>, v: &[f64]) -> PyResult<Bound<'py, PyAny>> {
        let (na, nd) = with_team!(&self.inner, t => (t.n_agents(), t.n_dims()));
        let rows = v.len() / (na * nd);
        Ok(PyArray1::from_slice(py, v)
            .reshape([rows, na, nd])?
            .into_any())
    }

    /// A (T, N, n) array argument as flat rows (T >= 0, finite).
    fn rows3_arg(&self, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
        let (na, nd) = with_team!(&self.inner, t => (t.n_agents(), t.n_dims()));
        let (v, shape) = conv::array(obj, name)?;
        if shape.len() != 3 || shape[1] != na || shape[2] != nd {
            return Err(invalid(
                name,
                format!("shape (T, {na}, {nd})"),
                conv::shape_str(&shape),
            ));
        }
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            return Err(invalid(
                &format!("{name}[{}]", k / (na * nd)),
                "finite values",
                v[k],
            ));
        }
        Ok(v)
    }

    fn gains(&self, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
        let (na, nd) = with_team!(&self.inner, t => (t.n_agents(), t.n_dims()));
        if let Ok(g) = obj.extract::<f64>() {
            return Ok(vec![g; na * nd]);
        }
        self.flat(obj, name)
    }
}

#[pymethods]
impl CooperativeTeam {
    #[new]
    #[pyo3(signature = (dmps, formation, *, kappa=None, eta=None, sync=0.0, phase_mode="per_dof",
        alpha_err=0.0, gamma_err=0.0, scheme="euler", substeps=None),
        text_signature = "(dmps, formation, *, kappa=None, eta=None, sync=0.0, \
            phase_mode='per_dof', alpha_err=0.0, gamma_err=0.0, scheme='euler', substeps=1)")]
    fn new(
        py: Python<'_>,
        dmps: &Bound<'_, PyAny>,
        formation: PyRef<'_, PyFormation>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::kappa)] kappa: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::eta)] eta: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::real::sync)] sync: f64,
        phase_mode: &str,
        #[pyo3(from_py_with = crate::py::conv::real::alpha_err)] alpha_err: f64,
        #[pyo3(from_py_with = crate::py::conv::real::gamma_err)] gamma_err: f64,
        scheme: &str,
        substeps: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let items: Vec<Bound<'_, PyAny>> = dmps
            .try_iter()
            .map_err(|_| {
                invalid(
                    "dmps",
                    "a list of DiscreteDMP or PeriodicDMP",
                    "a non-iterable",
                )
            })?
            .collect::<PyResult<_>>()?;
        if items.is_empty() {
            return Err(invalid("dmps", "at least one DMP", "an empty list"));
        }
        let exec = execution(phase_mode, alpha_err, gamma_err, scheme, substeps)?;
        let f = formation.inner.clone();
        let coop = |paper: Cooperation| Cooperation {
            kappa: kappa.unwrap_or(paper.kappa),
            eta: eta.unwrap_or(paper.eta),
            sync,
        };
        let team = if items[0].is_instance_of::<DiscreteDMP>() {
            let mut list = Vec::with_capacity(items.len());
            for (i, it) in items.iter().enumerate() {
                let d = it.cast::<DiscreteDMP>().map_err(|_| {
                    invalid(
                        &format!("dmps[{i}]"),
                        "a DiscreteDMP like dmps[0]",
                        "another type",
                    )
                })?;
                let dmp = conv::borrow(d, &format!("dmps[{i}]"))?;
                if unfitted(&dmp.inner, dmp.configured) {
                    return Err(not_fitted(i));
                }
                list.push(dmp.inner.clone());
            }
            CooperativeTeam::from_config(AnyConfig::Discrete(TeamConfig {
                dmps: list,
                formation: f,
                cooperation: coop(Cooperation::paper_discrete()),
                execution: exec,
            }))
        } else if items[0].is_instance_of::<PeriodicDMP>() {
            let mut list = Vec::with_capacity(items.len());
            for (i, it) in items.iter().enumerate() {
                let d = it.cast::<PeriodicDMP>().map_err(|_| {
                    invalid(
                        &format!("dmps[{i}]"),
                        "a PeriodicDMP like dmps[0]",
                        "another type",
                    )
                })?;
                let dmp = conv::borrow(d, &format!("dmps[{i}]"))?;
                if unfitted(&dmp.inner, dmp.configured) {
                    return Err(not_fitted(i));
                }
                list.push(dmp.inner.clone());
            }
            CooperativeTeam::from_config(AnyConfig::Periodic(TeamConfig {
                dmps: list,
                formation: f,
                cooperation: coop(Cooperation::paper_periodic()),
                execution: exec,
            }))
        } else {
            Err(invalid(
                "dmps[0]",
                "a DiscreteDMP or a PeriodicDMP",
                "another type",
            ))
        }?;
        team.warn_geometry(py, true, true)?;
        Ok(team)
    }

    /// 'discrete' or 'periodic'.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.inner {
            AnyTeam::Discrete(_) => "discrete",
            AnyTeam::Periodic(_) => "periodic",
        }
    }

    /// Agents N.
    #[getter]
    fn n_agents(&self) -> usize {
        with_team!(&self.inner, t => t.n_agents())
    }

    /// DoFs per agent n.
    #[getter]
    fn n_dims(&self) -> usize {
        with_team!(&self.inner, t => t.n_dims())
    }

    /// Desired positions (m), shape (N, n).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.shape2(py, with_team!(&self.inner, t => t.positions()))
    }

    /// Desired velocities (m/s), shape (N, n).
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.shape2(py, with_team!(&self.inner, t => t.velocities()))
    }

    /// Accelerations (m/s^2), shape (N, n).
    #[getter]
    fn accelerations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.shape2(py, with_team!(&self.inner, t => t.accelerations()))
    }

    /// Phases (s_k, or phi_k in rad), shape (N, n).
    #[getter]
    fn phases<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.shape2(py, with_team!(&self.inner, t => t.phases()))
    }

    #[setter]
    fn set_phases(&mut self, phases: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = self.flat(phases, "phases")?;
        Ok(with_team!(&mut self.inner, t => t.set_phases(&v))?)
    }

    /// Cooperation terms c of the last step (m), shape (N, n), eq (10).
    #[getter]
    fn coupling<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.shape2(py, with_team!(&self.inner, t => t.coupling()))
    }

    /// Goals (m), shape (N, n). Settable mid-run.
    #[getter]
    fn goals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.shape2(py, with_team!(&self.inner, t => t.goals()))
    }

    #[setter]
    fn set_goals(&mut self, py: Python<'_>, goals: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = self.flat(goals, "goals")?;
        with_team!(&mut self.inner, t => t.set_goals(&v))?;
        self.warn_geometry(py, true, false)
    }

    /// kappa per agent and DoF (eq 16), shape (N, n). Settable with a scalar or an (N, n) array.
    #[getter]
    fn kappa<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.shape2(py, with_team!(&self.inner, t => t.kappa()))
    }

    #[setter]
    fn set_kappa(&mut self, k: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = self.gains(k, "kappa")?;
        Ok(with_team!(&mut self.inner, t => t.set_kappa(&v))?)
    }

    /// eta per agent and DoF (eq 17, 1/m^2), shape (N, n). Settable like kappa.
    #[getter]
    fn eta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.shape2(py, with_team!(&self.inner, t => t.eta()))
    }

    #[setter]
    fn set_eta(&mut self, e: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = self.gains(e, "eta")?;
        Ok(with_team!(&mut self.inner, t => t.set_eta(&v))?)
    }

    /// The phase synchronisation gain rho (rad/(m^2 s)).
    #[getter]
    fn sync(&self) -> f64 {
        with_team!(&self.inner, t => t.sync())
    }

    /// The force coupling gain kappa_F (m/N, >= 0; 0 = off, the default): each agent's plan
    /// yields to the internal force on its grip, ``b = kappa_F F`` added to eq (16)'s extra
    /// velocity (m). At rest it shifts an agent's equilibrium by ``b / beta``, so a pair under
    /// an impedance of stiffness K carrying a length error settles at ``1 / (1 + K kappa_F /
    /// beta)`` of the uncoupled internal force. The forces come from :meth:`set_forces` (or
    /// from the scene in :func:`run_experiment`).
    #[getter]
    fn force_gain(&self) -> f64 {
        with_team!(&self.inner, t => t.force_gain())
    }

    #[setter]
    fn set_force_gain(
        &mut self,
        #[pyo3(from_py_with = crate::py::conv::real::gain)] gain: f64,
    ) -> PyResult<()> {
        Ok(with_team!(&mut self.inner, t => t.set_force_coupling(gain))?)
    }

    /// The internal grip forces last given (N), shape (N, n); zero after a reset.
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.shape2(py, with_team!(&self.inner, t => t.forces()))
    }

    /// Gives the team the internal part of the force the object exerted on each agent's grip
    /// over the last step: what the force coupling and the force recording use from the next
    /// step on. :func:`run_experiment` calls it every step.
    ///
    /// Parameters
    /// ----------
    /// forces : array_like, shape (N, n)
    ///     Internal grip forces (N), finite.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     ``forces`` of another shape or with a non-finite entry (by row and column).
    fn set_forces(&mut self, forces: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = self.flat(forces, "forces")?;
        Ok(with_team!(&mut self.inner, t => t.set_forces(&v))?)
    }

    /// Whether the forces given to :meth:`set_forces` are recorded (for
    /// :meth:`learn_feedforward`); a reset empties the record. Not saved.
    #[getter]
    fn force_recording(&self) -> bool {
        with_team!(&self.inner, t => t.force_recording())
    }

    #[setter]
    fn set_force_recording(&mut self, on: bool) {
        with_team!(&mut self.inner, t => t.set_force_recording(on))
    }

    /// The forces recorded since the last reset (N), shape (T, N, n).
    #[getter]
    fn recorded_forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.rows3(py, with_team!(&self.inner, t => t.recorded_forces()))
    }

    /// The learned feedforward psi (m), shape (T, N, n): row k is added to eq (16)'s extra
    /// velocity at step k since the reset (the last row holds past the end); (0, N, n) = none.
    /// Settable (an empty array removes it); saved with the team.
    #[getter]
    fn feedforward<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.rows3(py, with_team!(&self.inner, t => t.feedforward()))
    }

    #[setter]
    fn set_feedforward(&mut self, rows: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = self.rows3_arg(rows, "feedforward")?;
        Ok(with_team!(&mut self.inner, t => t.set_feedforward(&v))?)
    }

    /// One repetition of iterative learning control of the force coupling: ``psi[k] <-
    /// forgetting * (psi[k] + gain * F[min(k + lead, T - 1)])`` (Gams et al., IEEE T-RO 2014),
    /// from ``forces`` (T, N, n) N, or by default from :attr:`recorded_forces`. The first update
    /// starts from zero; later ones need the same T.
    ///
    /// Parameters
    /// ----------
    /// forces : array_like, shape (T, N, n), optional
    ///     Internal grip forces over one repetition (N), one row per step from the reset.
    /// gain : float
    ///     Learning gain lambda (m/N, > 0); about beta / K for a pair under stiffness K.
    /// lead : int, default 0
    ///     Phase lead (steps): the force ``lead`` steps later updates step k.
    /// forgetting : float, default 1.0
    ///     Forgetting factor in (0, 1].
    #[pyo3(signature = (forces=None, *, gain, lead=0, forgetting=1.0))]
    fn learn_feedforward(
        &mut self,
        forces: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = crate::py::conv::real::gain)] gain: f64,
        lead: usize,
        #[pyo3(from_py_with = crate::py::conv::real::forgetting)] forgetting: f64,
    ) -> PyResult<()> {
        let gains = crate::cooperative::IlcGains {
            gain,
            lead,
            forgetting,
        };
        let f = match forces {
            Some(obj) => self.rows3_arg(obj, "forces")?,
            None => with_team!(&self.inner, t => t.recorded_forces().to_vec()),
        };
        Ok(with_team!(&mut self.inner, t => t.learn_feedforward(&f, &gains))?)
    }

    /// The current cooperation scale in [0, 1].
    #[getter]
    fn cooperation(&self) -> f64 {
        with_team!(&self.inner, t => t.cooperation())
    }

    /// Time since the last reset (s).
    #[getter]
    fn time(&self) -> f64 {
        with_team!(&self.inner, t => t.time())
    }

    /// Largest relative distance error of the desired positions over the edges.
    #[getter]
    fn formation_error(&self) -> PyResult<f64> {
        Ok(with_team!(&self.inner, t => t.formation().formation_error(t.positions()))?)
    }

    /// Switch cooperation on or off (kappa, eta and sync scaled to 0). The commanded position
    /// never jumps.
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
        Ok(with_team!(&mut self.inner, t => t.set_cooperation(on, ramp))?)
    }

    /// Restart at rest, phases and time reset.
    ///
    /// Parameters
    /// ----------
    /// starts : array_like, shape (N, n), optional
    ///     Start positions (m), finite; default the DMPs' starts.
    /// goals : array_like, shape (N, n), optional
    ///     Goal positions (m), finite; default unchanged.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     ``starts`` or ``goals`` of another shape or with a non-finite entry.
    ///
    /// Warns
    /// -----
    /// FormationWarning
    ///     New goals whose distances differ from the formation's (naming the edge and the
    ///     mismatch in m), or new starts where two neighbours coincide.
    #[pyo3(signature = (starts=None, goals=None))]
    fn reset(
        &mut self,
        py: Python<'_>,
        starts: Option<&Bound<'_, PyAny>>,
        goals: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let s = starts.map(|v| self.flat(v, "starts")).transpose()?;
        let g = goals.map(|v| self.flat(v, "goals")).transpose()?;
        with_team!(&mut self.inner, t => t.reset(s.as_deref(), g.as_deref()))?;
        self.warn_geometry(py, g.is_some(), s.is_some())
    }

    /// Each agent's time constant tau (s), shape (N,): its DMP's tau as it stands in the team.
    /// Change all of them together with :meth:`scale_time`.
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let taus = with_team!(&self.inner, t => (0..t.n_agents())
            .map(|i| t.tau(i))
            .collect::<crate::error::Result<Vec<f64>>>())?;
        Ok(PyArray1::from_vec(py, taus))
    }

    /// Replay the team ``factor`` times slower (``factor > 1``) or faster (``factor < 1``), from
    /// where it stands.
    ///
    /// Every agent's tau is multiplied by ``factor``; the two rates not divided by a tau, the
    /// phase synchronisation gain ``sync`` (rad/(m^2 s)) and the rate of a cooperation ramp in
    /// progress (1/s), are divided by it. Eqs (15)-(17), with the feedback of eqs (13)-(14)
    /// and the synchronisation, are then the unscaled equations in the time ``t / factor``:
    /// the team follows the same paths, reaching each point ``factor`` times later (velocities
    /// divided by ``factor``, accelerations by ``factor**2``). The state needs no change
    /// (``z = tau x'`` is a scaled velocity); the outputs are recomputed. Time already elapsed
    /// is not rescaled and ``dt`` stays yours to choose. The scaled taus, sync and ramp are
    /// the team's live state, so :func:`to_json` saves them and a loaded team replays the
    /// scaled one bit for bit. Scaling by ``k`` then ``1/k`` restores tau to within an ulp
    /// (exactly for powers of two).
    ///
    /// Parameters
    /// ----------
    /// factor : float
    ///     Time stretch, finite and > 0 (dimensionless); 2 plays the movement in twice the time.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     ``factor`` not finite and > 0, or a scaled tau that is not (nothing changes then).
    fn scale_time(
        &mut self,
        #[pyo3(from_py_with = crate::py::conv::real::factor)] factor: f64,
    ) -> PyResult<()> {
        Ok(with_team!(&mut self.inner, t => t.scale_time(factor))?)
    }

    /// Advance the whole team by one step.
    ///
    /// Parameters
    /// ----------
    /// dt : float, default 0.001
    ///     Step (s), finite and > 0.
    /// measured : array_like, shape (N, n), optional
    ///     Measured positions (m): the coupling comes from them and the tracking feedback of
    ///     eqs (13)-(14) acts (execution, as in the paper's experiments). Without, the coupling
    ///     comes from the DMP states (planning).
    ///
    /// Returns
    /// -------
    /// positions, velocities, accelerations : ndarray, shape (N, n)
    ///     Desired positions (m), velocities (m/s) and accelerations (m/s^2) after the step.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A bad ``dt`` or ``measured`` (shape, non-finite entry by row and column).
    /// DivergenceError
    ///     The state left ``MAX_STATE`` or an output became non-finite.
    #[pyo3(signature = (dt=0.001, measured=None))]
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
        measured: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let m = measured.map(|v| self.flat(v, "measured")).transpose()?;
        with_team!(&mut self.inner, t => t.step(dt, m.as_deref()))?;
        Ok((
            self.shape2(py, with_team!(&self.inner, t => t.positions()))?,
            self.shape2(py, with_team!(&self.inner, t => t.velocities()))?,
            self.shape2(py, with_team!(&self.inner, t => t.accelerations()))?,
        ))
    }

    /// The step of :meth:`step`, written into ``out`` instead of three new arrays. Nothing is
    /// allocated per call, which makes it the step for loops driven from Python at kHz rates.
    ///
    /// Parameters
    /// ----------
    /// out : ndarray, shape (3, N, n)
    ///     Writeable, C-contiguous float64: receives the positions (m), velocities (m/s) and
    ///     accelerations (m/s^2) after the step in ``out[0]``, ``out[1]``, ``out[2]``.
    /// dt : float, default 0.001
    ///     Step (s), finite and > 0.
    /// measured : array_like, shape (N, n), optional
    ///     Measured positions (m), as in :meth:`step`; read in place when it is a C-contiguous
    ///     float64 array.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     An ``out`` of another shape, dtype or layout, or not writeable (checked before the
    ///     step, so a refused call changes nothing); a bad ``dt`` or ``measured``.
    /// DivergenceError
    ///     The state left ``MAX_STATE`` or an output became non-finite.
    #[pyo3(signature = (out, dt=0.001, measured=None))]
    fn step_into(
        &mut self,
        out: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
        measured: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let (na, nd) = (self.n_agents(), self.n_dims());
        let target = into::out_array(out, &[3, na, nd])?;
        let m = into::Measured::read(measured, &[na, nd], |m| self.flat(m, "measured"))?;
        with_team!(&mut self.inner, t => t.step(dt, m.values()))?;
        with_team!(&self.inner, t => into::write(
            target,
            &[t.positions(), t.velocities(), t.accelerations()],
        ));
        Ok(())
    }

    /// Roll the team out with the GIL released; Ctrl-C stops it within about 20 ms
    /// (KeyboardInterrupt, the team left where it stopped).
    ///
    /// Parameters
    /// ----------
    /// dt : float, default 0.001
    ///     Step (s), finite and > 0.
    /// n_steps : int, optional
    ///     Steps to run; not with ``duration`` or ``measured``.
    /// duration : float, optional
    ///     Seconds to run, rounded to whole steps. With neither, the longest DMP's duration
    ///     (discrete) or period (periodic), as the team stands (a time scale lengthens it).
    /// measured : array_like, shape (T, N, n), optional
    ///     One step per row, the coupling from the row's measured positions (m).
    /// record_every : int, default 1
    ///     Steps between recorded rows: the current state, the state after every
    ///     ``record_every``-th step and after the last step are kept (the same rows, bit for
    ///     bit, as the full record's rows 0, k, 2k, ... and its last).
    ///
    /// Returns
    /// -------
    /// TeamRollout
    ///     The current state first, then one row per step (per ``record_every`` steps).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A bad argument, or a record over ``MAX_RECORD_VALUES`` (before any step).
    /// DivergenceError
    ///     The team diverged; its ``record`` holds the rows up to the last finite state.
    #[pyo3(signature = (dt=0.001, n_steps=None, duration=None, measured=None, *,
        record_every=None))]
    fn rollout(
        &mut self,
        py: Python<'_>,
        #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
        n_steps: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::duration)] duration: Option<f64>,
        measured: Option<&Bound<'_, PyAny>>,
        record_every: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<TeamRollout> {
        crate::integrate::check_dt(dt)?;
        let n_steps = conv::opt_count(n_steps, "n_steps", "count")?;
        let every = conv::opt_count(record_every, "record_every", "count")?.unwrap_or(1);
        crate::dmp::check_record_every(every)?;
        let (na, nd) = (self.n_agents(), self.n_dims());
        if let Some(m) = measured {
            if n_steps.is_some() || duration.is_some() {
                return Err(invalid(
                    "measured",
                    "measured alone (its rows set the steps)",
                    "measured with n_steps or duration",
                ));
            }
            let (v, shape) = conv::array(m, "measured")?;
            if shape.len() != 3 || shape[1] != na || shape[2] != nd {
                return Err(invalid(
                    "measured",
                    format!("shape (T, {na}, {nd})"),
                    format!("{shape:?}"),
                ));
            }
            let inner = &mut self.inner;
            // Like the planned rollout: a divergence carries the rows recorded up to it.
            let mut record = CoreRollout {
                n_agents: na,
                n_dims: nd,
                ..CoreRollout::default()
            };
            // In chunks with the GIL released, Ctrl-C checked between them (same bits).
            let (total, len) = (shape[0], na * nd);
            let result = super::interrupt::chunked(py, total, |done, n| {
                with_team!(&mut *inner, t => {
                    if done == 0 {
                        t.rollout_measured_start(dt, &v, every, &mut record)?;
                    }
                    let rows = &v[done * len..(done + n) * len];
                    t.rollout_span(dt, done, n, total, every, Some(rows), &mut record)
                })
            })?;
            return with_partial_record(py, result, record, rollout_to_py);
        }
        let steps = conv::rollout_steps(n_steps, duration, || self.default_duration(), dt)?;
        let width = with_team!(&self.inner, t => t.record_width());
        let rows = crate::dmp::check_recording(steps, every, width)?;
        let inner = &mut self.inner;
        let mut record = CoreRollout::with_capacity(na, nd, rows);
        // In chunks with the GIL released, Ctrl-C checked between them (same bits).
        let result = super::interrupt::chunked(py, steps, |done, n| {
            with_team!(&mut *inner, t => {
                if done == 0 {
                    t.rollout_start(dt, every, &mut record)?;
                }
                t.rollout_span(dt, done, n, steps, every, None, &mut record)
            })
        })?;
        with_partial_record(py, result, record, rollout_to_py)
    }

    /// Copies of the agents' DMPs as they stand in the team (shape, tau, start, goal, state):
    /// the team copied the DMPs it was built from, and changing these copies changes nothing
    /// in the team.
    #[getter]
    fn dmps(&self, py: Python<'_>) -> PyResult<Vec<Py<PyAny>>> {
        match &self.inner {
            AnyTeam::Discrete(t) => (0..t.n_agents())
                .map(|i| Ok(Py::new(py, DiscreteDMP::wrap(t.member(i)?))?.into_any()))
                .collect(),
            AnyTeam::Periodic(t) => (0..t.n_agents())
                .map(|i| Ok(Py::new(py, PeriodicDMP::wrap(t.member(i)?))?.into_any()))
                .collect(),
        }
    }

    /// The formation graph (a :class:`Formation`, immutable).
    #[getter]
    fn formation(&self) -> PyFormation {
        PyFormation {
            inner: with_team!(&self.inner, t => t.formation().clone()),
        }
    }

    /// One agent of this team as a :class:`LocalAgent`, as it stands (DMP, state, per-DoF
    /// gains, sync, execution, edges); N agents so made and stepped in lockstep reproduce the
    /// team (see :class:`LocalAgent`).
    ///
    /// Parameters
    /// ----------
    /// id : int
    ///     The agent, 0 <= id < N.
    ///
    /// Returns
    /// -------
    /// LocalAgent
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     An ``id`` outside 0..N-1, or a team whose cooperation is switched off or ramping.
    fn local_agent(&self, py: Python<'_>, id: i64) -> PyResult<Py<PyAny>> {
        let n = self.n_agents();
        let id = usize::try_from(id)
            .ok()
            .filter(|&i| i < n)
            .ok_or_else(|| invalid("id", format!("an agent of the team (0..{n})"), id))?;
        super::agent::local_agent_of_team(py, &self.inner, id)
    }

    fn __repr__(&self) -> String {
        format!(
            "CooperativeTeam(kind='{}', n_agents={}, n_dims={})",
            self.kind(),
            self.n_agents(),
            self.n_dims()
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<CooperativeTeam>()?;
    m.add_class::<TeamRollout>()?;
    Ok(())
}
