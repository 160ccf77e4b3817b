//! `LocalAgent`: conversion around [`crate::agent`], no math.
//!
//! One robot's cooperative DMP for a distributed controller: built from a `DiscreteDMP` or
//! `PeriodicDMP`, its incident edges (or a `Formation` and its index), and the cooperation
//! weights; stepped with its neighbours' latest positions as an `(n_neighbours, n_dims)` array in
//! the order of `neighbours`.

use super::conv::{self, repr};
use super::dmp::{execution, DiscreteDMP, PeriodicDMP};
use super::errors::{invalid, NotFittedError};
use super::formation::PyFormation;
use crate::agent::{IncidentEdge, LocalAgent as CoreAgent};
use crate::dmp::{DiscreteShape, Dmp, Execution, PeriodicShape, Shape};
use crate::formation::Formation;
use crate::team::Cooperation;
use numpy::PyArray1;
use pyo3::prelude::*;

#[derive(Clone)]
pub(super) enum AnyAgent {
    Discrete(CoreAgent<DiscreteShape>),
    Periodic(CoreAgent<PeriodicShape>),
}

/// Runs `$body` with `$a` bound to the inner agent of either kind.
macro_rules! with_agent {
    ($agent:expr, $a:ident => $body:expr) => {
        match $agent {
            AnyAgent::Discrete($a) => $body,
            AnyAgent::Periodic($a) => $body,
        }
    };
}

/// Where the incident edges come from.
enum Edges {
    List(Vec<IncidentEdge>),
    Formation(Formation),
}

fn build<S: Shape>(
    id: usize,
    dmp: &Dmp<S>,
    edges: &Edges,
    coop: Cooperation,
    exec: Execution,
) -> crate::Result<CoreAgent<S>> {
    match edges {
        Edges::List(list) => CoreAgent::new(id, dmp, list, coop, exec),
        Edges::Formation(f) => CoreAgent::from_formation(id, dmp, f, coop, exec),
    }
}

/// Reads `edges`: a :class:`Formation` or a sequence of ``(neighbour, d_ij)`` or
/// ``(neighbour, d_ij, delta_ij)`` tuples (delta defaults to 1).
fn edges_of(obj: &Bound<'_, PyAny>) -> PyResult<Edges> {
    if let Ok(f) = obj.cast::<PyFormation>() {
        return Ok(Edges::Formation(f.get().inner.clone()));
    }
    let items = obj.try_iter().map_err(|_| {
        invalid(
            "edges",
            "a Formation or a sequence of (neighbour, d_ij[, delta_ij]) tuples",
            "a non-iterable",
        )
    })?;
    let mut list = Vec::new();
    for (k, item) in items.enumerate() {
        let item = item?;
        let name = format!("edges[{k}]");
        let bad = || invalid(&name, "a tuple (neighbour, d_ij[, delta_ij])", repr(&item));
        let fields: Vec<Bound<'_, PyAny>> = item
            .try_iter()
            .map_err(|_| bad())?
            .collect::<PyResult<_>>()?;
        if !(2..=3).contains(&fields.len()) {
            return Err(bad());
        }
        let j: i64 = fields[0].extract().map_err(|_| bad())?;
        let neighbour = usize::try_from(j)
            .map_err(|_| invalid(&format!("{name}.neighbour"), "an agent index >= 0", j))?;
        let distance: f64 = fields[1].extract().map_err(|_| bad())?;
        let gain: f64 = match fields.get(2) {
            Some(g) => g.extract().map_err(|_| bad())?,
            None => 1.0,
        };
        list.push(IncidentEdge {
            neighbour,
            distance,
            gain,
        });
    }
    Ok(Edges::List(list))
}

/// One robot's cooperative DMP as a local controller (eqs 15-17 for its own n DoFs).
///
/// Agents built like the team's members and stepped in lockstep reproduce the team bit for bit
/// (planned coupling with 'euler', or measured coupling).
///
/// Parameters
/// ----------
/// dmp : DiscreteDMP or PeriodicDMP
///     A fitted DMP, copied (its shape, gains, tau, start and goal).
/// id : int
///     This agent's index in the team (>= 0).
/// edges : Formation or sequence of (neighbour, d_ij) / (neighbour, d_ij, delta_ij)
///     A formation (the agent's edges are taken from it, in its edge order) or the incident
///     edges: neighbour index, desired distance (m, > 0), gain (dimensionless, in GAIN_RANGE,
///     default 1).
/// kappa : float, optional
///     Eq (16) weight, 0 to 1e9; default Table I: 10 (discrete), 1 (periodic).
/// eta : float, optional
///     Eq (17) weight (1/m^2), 0 to 1e9; default as ``kappa``.
/// sync : float, default 0.0
///     Phase synchronisation of periodic agents (rad/(m^2 s)).
/// phase_mode, alpha_err, gamma_err, scheme, substeps
///     As for :class:`CooperativeTeam`.
///
/// Raises
/// ------
/// NotFittedError
///     A DMP that was never fitted nor given weights, a start or a goal.
/// InvalidArgumentError
///     A bad id, edge, gain or setting (named).
#[pyclass(module = "coopdmp._core")]
pub struct LocalAgent {
    pub(super) inner: AnyAgent,
}

impl LocalAgent {
    fn n(&self) -> usize {
        with_agent!(&self.inner, a => a.n_dims())
    }

    fn degree(&self) -> usize {
        with_agent!(&self.inner, a => a.edges().len())
    }

    fn gains(&self, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
        if let Ok(g) = obj.extract::<f64>() {
            return Ok(vec![g; self.n()]);
        }
        conv::vector(obj, name, self.n())
    }
}

#[pymethods]
impl LocalAgent {
    #[new]
    #[pyo3(signature = (dmp, id, edges, *, kappa=None, eta=None, sync=0.0, phase_mode="per_dof",
        alpha_err=0.0, gamma_err=0.0, scheme="euler", substeps=None),
        text_signature = "(dmp, id, edges, *, kappa=None, eta=None, sync=0.0, \
            phase_mode='per_dof', alpha_err=0.0, gamma_err=0.0, scheme='euler', substeps=1)")]
    fn new(
        dmp: &Bound<'_, PyAny>,
        id: i64,
        edges: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::kappa)] kappa: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::eta)] eta: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::real::sync)] sync: f64,
        phase_mode: &str,
        #[pyo3(from_py_with = crate::py::conv::real::alpha_err)] alpha_err: f64,
        #[pyo3(from_py_with = crate::py::conv::real::gamma_err)] gamma_err: f64,
        scheme: &str,
        substeps: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let id = usize::try_from(id).map_err(|_| invalid("id", "an agent index >= 0", id))?;
        let exec = execution(phase_mode, alpha_err, gamma_err, scheme, substeps)?;
        let edges = edges_of(edges)?;
        let coop = |paper: Cooperation| Cooperation {
            kappa: kappa.unwrap_or(paper.kappa),
            eta: eta.unwrap_or(paper.eta),
            sync,
        };
        let unfitted = || {
            NotFittedError::new_err(
                "dmp: expected a fitted DMP (fit it, or give it weights, or a goal away from its \
                 start), got one that learned nothing and would stand still",
            )
        };
        let inner = if let Ok(d) = dmp.cast::<DiscreteDMP>() {
            let d = conv::borrow(d, "dmp")?;
            if super::team::unfitted(&d.inner, d.configured) {
                return Err(unfitted());
            }
            let c = coop(Cooperation::paper_discrete());
            AnyAgent::Discrete(build(id, &d.inner, &edges, c, exec)?)
        } else if let Ok(d) = dmp.cast::<PeriodicDMP>() {
            let d = conv::borrow(d, "dmp")?;
            if super::team::unfitted(&d.inner, d.configured) {
                return Err(unfitted());
            }
            let c = coop(Cooperation::paper_periodic());
            AnyAgent::Periodic(build(id, &d.inner, &edges, c, exec)?)
        } else {
            return Err(invalid(
                "dmp",
                "a DiscreteDMP or a PeriodicDMP",
                conv::type_name(dmp),
            ));
        };
        Ok(LocalAgent { inner })
    }

    /// 'discrete' or 'periodic'.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.inner {
            AnyAgent::Discrete(_) => "discrete",
            AnyAgent::Periodic(_) => "periodic",
        }
    }

    /// This agent's index in the team.
    #[getter]
    fn id(&self) -> usize {
        with_agent!(&self.inner, a => a.id())
    }

    /// DoFs n.
    #[getter]
    fn n_dims(&self) -> usize {
        self.n()
    }

    /// The neighbours' indices, in the order their positions are passed to :meth:`step`.
    #[getter]
    fn neighbours(&self) -> Vec<usize> {
        with_agent!(&self.inner, a => a.neighbours().collect())
    }

    /// The incident edges as ``(neighbour, d_ij, delta_ij)`` tuples, in neighbour order.
    #[getter]
    fn edges(&self) -> Vec<(usize, f64, f64)> {
        with_agent!(&self.inner, a => a
            .edges()
            .iter()
            .map(|e| (e.neighbour, e.distance, e.gain))
            .collect())
    }

    /// Desired position x (m), shape (n,).
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, with_agent!(&self.inner, a => a.position()))
    }

    /// Commanded velocity (m/s) after the last step, shape (n,); 0 while held.
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, with_agent!(&self.inner, a => a.velocity()))
    }

    /// Acceleration of the transformation system (m/s^2), shape (n,); 0 while held.
    #[getter]
    fn acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, with_agent!(&self.inner, a => a.acceleration()))
    }

    /// Scaled velocity z (m), shape (n,).
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, with_agent!(&self.inner, a => a.z()))
    }

    /// Phase of every DoF (s_k or phi_k). Settable, e.g. to start out of phase.
    #[getter]
    fn phase<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, with_agent!(&self.inner, a => a.phase()))
    }

    #[setter]
    fn set_phase(&mut self, phase: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = conv::vector(phase, "phase", self.n())?;
        Ok(with_agent!(&mut self.inner, a => a.set_phase(&v))?)
    }

    /// The cooperation term c_i (m, eq 10) of the last step, from the state it started at.
    #[getter]
    fn coupling<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, with_agent!(&self.inner, a => a.coupling()))
    }

    /// Goal g (m), shape (n,). Settable mid-run.
    #[getter]
    fn goal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, with_agent!(&self.inner, a => a.goal()))
    }

    #[setter]
    fn set_goal(&mut self, goal: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = conv::vector(goal, "goal", self.n())?;
        Ok(with_agent!(&mut self.inner, a => a.set_goal(&v))?)
    }

    /// Start of the current movement (m), shape (n,).
    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, with_agent!(&self.inner, a => a.start()))
    }

    /// kappa per DoF (eq 16), shape (n,). Settable with a scalar or an (n,) array.
    #[getter]
    fn kappa<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, with_agent!(&self.inner, a => a.kappa()))
    }

    #[setter]
    fn set_kappa(&mut self, k: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = self.gains(k, "kappa")?;
        Ok(with_agent!(&mut self.inner, a => a.set_kappa(&v))?)
    }

    /// eta per DoF (eq 17, 1/m^2), shape (n,). Settable like kappa.
    #[getter]
    fn eta<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::to_array1(py, with_agent!(&self.inner, a => a.eta()))
    }

    #[setter]
    fn set_eta(&mut self, e: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = self.gains(e, "eta")?;
        Ok(with_agent!(&mut self.inner, a => a.set_eta(&v))?)
    }

    /// The phase synchronisation gain rho (rad/(m^2 s)).
    #[getter]
    fn sync(&self) -> f64 {
        with_agent!(&self.inner, a => a.sync())
    }

    /// True while held (see :meth:`hold`).
    #[getter]
    fn held(&self) -> bool {
        with_agent!(&self.inner, a => a.is_held())
    }

    /// Time since the last reset (s), held steps included.
    #[getter]
    fn time(&self) -> f64 {
        with_agent!(&self.inner, a => a.time())
    }

    /// Steps since the last reset, held steps included.
    #[getter]
    fn steps(&self) -> usize {
        with_agent!(&self.inner, a => a.steps())
    }

    /// Steps taken while held since the last reset.
    #[getter]
    fn held_steps(&self) -> usize {
        with_agent!(&self.inner, a => a.held_steps())
    }

    /// Stop where it is: position and phase frozen, z set to 0 (the DMP at rest), commanded
    /// velocity and acceleration 0, until :meth:`resume`.
    fn hold(&mut self) {
        with_agent!(&mut self.inner, a => a.hold())
    }

    /// End a hold: the next step integrates again, from rest at the held position and phase.
    fn resume(&mut self) {
        with_agent!(&mut self.inner, a => a.resume())
    }

    /// The time constant tau (s) of the agent's DMP. Change it with :meth:`scale_time`.
    #[getter]
    fn tau(&self) -> f64 {
        with_agent!(&self.inner, a => a.transformation().tau)
    }

    /// Replay the agent ``factor`` times slower (``factor > 1``) or faster (``< 1``) from where
    /// it stands: tau times ``factor``, ``sync`` divided by it, as
    /// :meth:`CooperativeTeam.scale_time` does for a team (N agents scaled by one factor
    /// reproduce the scaled team). Saved by :func:`to_json` with the rest of the live state.
    ///
    /// Parameters
    /// ----------
    /// factor : float
    ///     Time stretch, finite and > 0 (dimensionless).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     ``factor`` not finite and > 0, or a scaled tau that is not.
    fn scale_time(
        &mut self,
        #[pyo3(from_py_with = crate::py::conv::real::factor)] factor: f64,
    ) -> PyResult<()> {
        Ok(with_agent!(&mut self.inner, a => a.scale_time(factor))?)
    }

    /// Restart at rest, phase and time reset, not held.
    ///
    /// Parameters
    /// ----------
    /// start : array_like, shape (n,), optional
    ///     Start position (m), finite; default the DMP's start.
    /// goal : array_like, shape (n,), optional
    ///     Goal (m), finite; default unchanged.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A wrong shape or a non-finite entry (named by argument and index).
    #[pyo3(signature = (start=None, goal=None))]
    fn reset(
        &mut self,
        start: Option<&Bound<'_, PyAny>>,
        goal: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let n = self.n();
        let s = start.map(|v| conv::vector(v, "start", n)).transpose()?;
        let g = goal.map(|v| conv::vector(v, "goal", n)).transpose()?;
        Ok(with_agent!(&mut self.inner, a => a.reset(s.as_deref(), g.as_deref()))?)
    }

    /// Advance by one step with the neighbours' latest positions.
    ///
    /// Parameters
    /// ----------
    /// dt : float
    ///     Step (s), finite and > 0.
    /// neighbours : array_like, shape (n_neighbours, n_dims)
    ///     The neighbours' positions (m), in the order of :attr:`neighbours`.
    /// measured : array_like, shape (n_dims,), optional
    ///     This robot's measured position (m): measured coupling and the tracking feedback of
    ///     eqs (13)-(14); without, the coupling uses the agent's own desired position.
    ///
    /// Returns
    /// -------
    /// position, velocity, acceleration : ndarray, shape (n_dims,)
    ///     Desired position (m), velocity (m/s) and acceleration (m/s^2) after the step (0
    ///     velocity and acceleration while held).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     A bad ``dt``, or a wrong shape or non-finite entry in ``neighbours`` / ``measured``.
    /// DivergenceError
    ///     The state left ``MAX_STATE`` or an output became non-finite.
    #[pyo3(signature = (dt, neighbours, measured=None))]
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
        neighbours: &Bound<'py, PyAny>,
        measured: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let (n, deg) = (self.n(), self.degree());
        let (nb, _, _) = if deg == 0 {
            (Vec::new(), 0, n)
        } else {
            conv::matrix(neighbours, "neighbours", Some(deg), Some(n))?
        };
        let m = measured
            .map(|v| conv::vector(v, "measured", n))
            .transpose()?;
        with_agent!(&mut self.inner, a => a.step(dt, m.as_deref(), &nb))?;
        with_agent!(&self.inner, a => Ok((
            conv::to_array1(py, a.position()),
            conv::to_array1(py, a.velocity()),
            conv::to_array1(py, a.acceleration()),
        )))
    }

    fn __repr__(&self) -> String {
        format!(
            "LocalAgent(kind='{}', id={}, n_dims={}, neighbours={:?})",
            self.kind(),
            self.id(),
            self.n(),
            self.neighbours()
        )
    }
}

/// Agent `id` of a team (see `CooperativeTeam.local_agent`).
pub(super) fn local_agent_of_team(
    py: Python<'_>,
    team: &super::team::AnyTeam,
    id: usize,
) -> PyResult<Py<PyAny>> {
    let inner = match team {
        super::team::AnyTeam::Discrete(t) => AnyAgent::Discrete(CoreAgent::from_team(t, id)?),
        super::team::AnyTeam::Periodic(t) => AnyAgent::Periodic(CoreAgent::from_team(t, id)?),
    };
    Ok(Py::new(py, LocalAgent { inner })?.into_any())
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<LocalAgent>()?;
    Ok(())
}
