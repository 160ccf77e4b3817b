//! `Formation`, `henneberg_edges` and `equilibria`: conversion around [`crate::formation`] and
//! [`crate::equilibria`], no math.
//!
//! Positions cross the boundary as `(N, n)` arrays (one row per agent) and become the core's flat,
//! agent-major vectors; edges cross as sequences of tuples.

use numpy::{Complex64, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use super::conv::{self, count, repr};
use super::errors::invalid;
use crate::equilibria::{self as eq, Equilibrium, Gains, SolverOptions, Stability};
use crate::error::Error;
use crate::formation::{self as core, RigidityCheck};

/// A neighbour graph over N agents in n dimensions (n = 1, 2, 3): per edge (i, j) a desired
/// distance d_ij (m, > 0) and a gain delta_ij (> 0), as in eqs (9)-(10) of the paper.
///
/// Build with :meth:`from_edges` or :meth:`from_positions`; immutable afterwards.
#[pyclass(frozen, module = "coopdmp._core", name = "Formation")]
pub struct PyFormation {
    pub(super) inner: core::Formation,
}

fn agent_index(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
    count(obj, name, "agent index")
}

/// The items of a sequence of tuples, each of exactly `width` entries.
fn tuples<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    width: usize,
    what: &str,
) -> PyResult<Vec<Vec<Bound<'py, PyAny>>>> {
    let items = obj
        .try_iter()
        .map_err(|_| invalid(name, format!("a sequence of {what}"), repr(obj)))?;
    let mut out = Vec::new();
    for (k, item) in items.enumerate() {
        let item = item?;
        let fields: Vec<Bound<'py, PyAny>> = match item.try_iter() {
            Ok(it) => it.collect::<PyResult<_>>()?,
            Err(_) => Vec::new(),
        };
        if fields.len() != width {
            return Err(invalid(&format!("{name}[{k}]"), what, repr(&item)));
        }
        out.push(fields);
    }
    Ok(out)
}

pub(super) fn pairs(obj: &Bound<'_, PyAny>) -> PyResult<Vec<(usize, usize)>> {
    tuples(obj, "edges", 2, "a pair (i, j)")?
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let name = format!("edges[{k}]");
            Ok((agent_index(&f[0], &name)?, agent_index(&f[1], &name)?))
        })
        .collect()
}

/// `(N, n)` positions as a flat vector; `agents` fixes N where known.
fn positions(
    obj: &Bound<'_, PyAny>,
    name: &str,
    agents: Option<usize>,
    dims: Option<usize>,
) -> PyResult<(Vec<f64>, usize)> {
    let (v, _, cols) = conv::finite_matrix(obj, name, agents, dims)?;
    Ok((v, cols))
}

fn policy(name: &str) -> PyResult<RigidityCheck> {
    match name {
        "refuse" => Ok(RigidityCheck::Refuse),
        "warn" => Ok(RigidityCheck::Warn),
        "ignore" => Ok(RigidityCheck::Ignore),
        other => Err(invalid(
            "rigidity",
            "'refuse', 'warn' or 'ignore'",
            format!("'{other}'"),
        )),
    }
}

fn report_to_dict<'py>(py: Python<'py>, r: &core::RigidityReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("n_agents", r.n_agents)?;
    d.set_item("n_dims", r.n_dims)?;
    d.set_item("n_edges", r.n_edges)?;
    d.set_item("rank", r.rank)?;
    d.set_item("needed_rank", r.needed_rank)?;
    d.set_item("rigid", r.rigid)?;
    d.set_item("minimally_rigid", r.minimally_rigid)?;
    Ok(d)
}

impl PyFormation {
    fn state<'py>(&self, obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Vec<f64>> {
        let f = &self.inner;
        Ok(positions(obj, name, Some(f.n_agents()), Some(f.n_dims()))?.0)
    }

    fn shaped<'py>(&self, py: Python<'py>, flat: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        conv::to_array2(py, flat, self.inner.n_agents(), self.inner.n_dims())
    }
}

#[pymethods]
impl PyFormation {
    /// Formation from explicit edges.
    ///
    /// Parameters
    /// ----------
    /// n_agents : int
    ///     Agents N (>= 1).
    /// n_dims : int
    ///     Workspace dimension n (>= 1).
    /// edges : sequence of (i, j, d_ij, delta_ij)
    ///     Agent indices (0-based, either order), desired distance d_ij (m, > 0) and gain
    ///     delta_ij of eq (10) (dimensionless, > 0, typically 1).
    ///
    /// Returns
    /// -------
    /// Formation
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     An index out of range, a self-edge, a pair given twice, or a distance or gain that is
    ///     not a finite value > 0.
    #[staticmethod]
    fn from_edges(
        n_agents: &Bound<'_, PyAny>,
        n_dims: &Bound<'_, PyAny>,
        edges: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let n_agents = count(n_agents, "n_agents", "agent count")?;
        let n_dims = count(n_dims, "n_dims", "dimension")?;
        let mut list = Vec::new();
        for (k, f) in tuples(edges, "edges", 4, "a tuple (i, j, d_ij, delta_ij)")?
            .iter()
            .enumerate()
        {
            let name = format!("edges[{k}]");
            let number = |o: &Bound<'_, PyAny>, what: &str| -> PyResult<f64> {
                o.extract::<f64>()
                    .map_err(|_| invalid(&format!("{name}.{what}"), "a number", repr(o)))
            };
            list.push((
                agent_index(&f[0], &name)?,
                agent_index(&f[1], &name)?,
                number(&f[2], "distance")?,
                number(&f[3], "gain")?,
            ));
        }
        Ok(PyFormation {
            inner: core::Formation::from_edges(n_agents, n_dims, &list)?,
        })
    }

    /// Formation whose desired distances are those of ``positions``, e.g. the goals.
    ///
    /// Parameters
    /// ----------
    /// positions : array_like, shape (N, n)
    ///     Agent positions (m), finite; N >= 1 agents in n >= 1 dimensions.
    /// edges : sequence of (int, int), optional
    ///     Agent pairs ``(i, j)`` (0-based, either order). Default (None): a minimally rigid set
    ///     proposed by Henneberg steps (:func:`henneberg_edges`).
    /// gain : float, default 1.0
    ///     delta_ij of eq (10) on every edge (dimensionless, > 0).
    /// rigidity : {'refuse', 'warn', 'ignore'}, default 'refuse'
    ///     What a given graph that is not infinitesimally rigid at ``positions`` gives: a
    ///     RigidityError, a :class:`FormationWarning` (a UserWarning), or nothing (no check).
    ///
    /// Returns
    /// -------
    /// Formation
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     Positions of a bad shape or non-finite, a bad edge (an index out of range, a
    ///     self-edge, a pair given twice, two agents at one place), a gain that is not finite
    ///     and > 0, an unknown ``rigidity``.
    /// RigidityError
    ///     ``rigidity='refuse'`` and the given graph is not rigid at ``positions``, or no
    ///     minimally rigid set exists (e.g. all agents collinear in 2-D).
    #[staticmethod]
    #[pyo3(signature = (positions, edges=None, gain=1.0, rigidity="refuse"))]
    fn from_positions(
        py: Python<'_>,
        positions: &Bound<'_, PyAny>,
        edges: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = crate::py::conv::real::gain)] gain: f64,
        rigidity: &str,
    ) -> PyResult<Self> {
        let policy = policy(rigidity)?;
        let (p, dims) = self::positions(positions, "positions", None, None)?;
        let given = edges.map(pairs).transpose()?;
        let inner = py.detach(|| match &given {
            None => core::Formation::minimally_rigid(&p, dims, gain),
            Some(e) => core::Formation::from_positions(&p, dims, e, gain),
        })?;
        // A Henneberg edge set is infinitesimally rigid by construction (each agent adds an
        // invertible d x d block of rows, see `henneberg_edges`): no SVD to repeat it, which
        // was O((Nd)^3) and took 3.1 s at N = 600.
        if policy != RigidityCheck::Ignore && given.is_some() {
            // The core's Refuse message is the one to show, raised or as a warning.
            match core::check_rigidity(&inner, &p, RigidityCheck::Refuse) {
                Err(err @ Error::NotRigid { .. }) if policy == RigidityCheck::Warn => {
                    super::errors::warn_formation(py, &err.to_string())?;
                }
                other => {
                    other?;
                }
            }
        }
        Ok(PyFormation { inner })
    }

    /// Number of agents N.
    #[getter]
    fn n_agents(&self) -> usize {
        self.inner.n_agents()
    }

    /// Workspace dimension n.
    #[getter]
    fn n_dims(&self) -> usize {
        self.inner.n_dims()
    }

    /// The edges as a list of ``(i, j, d_ij, delta_ij)`` with ``i < j``.
    #[getter]
    fn edges<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(
            py,
            self.inner
                .edges()
                .iter()
                .map(|e| (e.i, e.j, e.distance, e.gain)),
        )
    }

    /// The neighbours of an agent.
    ///
    /// Parameters
    /// ----------
    /// i : int
    ///     The agent, 0 <= i < N.
    ///
    /// Returns
    /// -------
    /// list of int
    ///     The agents sharing an edge with ``i``, sorted by edge index.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     An index that is not an int in 0..N.
    fn neighbours(&self, i: &Bound<'_, PyAny>) -> PyResult<Vec<usize>> {
        let i = agent_index(i, "i")?;
        if i >= self.inner.n_agents() {
            return Err(invalid(
                "i",
                format!("an agent index in 0..{}", self.inner.n_agents()),
                i,
            ));
        }
        Ok(self.inner.neighbours(i).iter().map(|n| n.agent).collect())
    }

    /// The cooperation term c(x) of eq (10).
    ///
    /// Parameters
    /// ----------
    /// x : array_like, shape (N, n)
    ///     Agent positions (m), finite.
    ///
    /// Returns
    /// -------
    /// ndarray, shape (N, n)
    ///     c(x) per agent (m): minus the gradient of :meth:`potential`.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     ``x`` of another shape or with a non-finite entry.
    fn coupling<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let x = self.state(x, "x")?;
        self.shaped(py, self.inner.coupling(&x)?)
    }

    /// The formation potential sum delta_ij (|x_i - x_j| - d_ij)^2 / 2 (eq 9).
    ///
    /// Parameters
    /// ----------
    /// x : array_like, shape (N, n)
    ///     Agent positions (m), finite.
    ///
    /// Returns
    /// -------
    /// float
    ///     The potential (m^2), >= 0; ``coupling(x)`` is minus its gradient.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     ``x`` of another shape or with a non-finite entry.
    fn potential(&self, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self.inner.potential(&self.state(x, "x")?)?)
    }

    /// The largest relative edge-length error max |(|x_i - x_j| - d_ij)| / d_ij.
    ///
    /// Parameters
    /// ----------
    /// x : array_like, shape (N, n)
    ///     Agent positions (m), finite.
    ///
    /// Returns
    /// -------
    /// float
    ///     The error, dimensionless (0.01 is 1 % of an edge's length), >= 0.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     ``x`` of another shape or with a non-finite entry.
    fn formation_error(&self, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self.inner.formation_error(&self.state(x, "x")?)?)
    }

    /// The Jacobian dc/dx of :meth:`coupling`.
    ///
    /// Parameters
    /// ----------
    /// x : array_like, shape (N, n)
    ///     Agent positions (m), finite.
    ///
    /// Returns
    /// -------
    /// ndarray, shape (N n, N n)
    ///     dc/dx (dimensionless), rows and columns agent-major (agent 0's n axes first).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     ``x`` of another shape or with a non-finite entry.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let jac = self.inner.coupling_jacobian(&self.state(x, "x")?)?;
        let m = jac.nrows();
        // nalgebra is column-major: the transpose's storage is the row-major matrix.
        conv::to_array2(py, jac.transpose().as_slice().to_vec(), m, m)
    }

    /// The infinitesimal rigidity of the graph at some positions.
    ///
    /// Parameters
    /// ----------
    /// positions : array_like, shape (N, n)
    ///     Agent positions (m), finite, e.g. the goals.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``rank`` (of the rigidity matrix), ``needed_rank`` (what rigidity needs), ``rigid``,
    ///     ``minimally_rigid`` (rigid with no edge to spare), ``n_edges``, ``n_agents``,
    ///     ``n_dims``.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     ``positions`` of another shape or with a non-finite entry.
    fn rigidity<'py>(
        &self,
        py: Python<'py>,
        positions: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let x = self.state(positions, "positions")?;
        report_to_dict(py, &core::rigidity_report(&self.inner, &x)?)
    }

    /// Laman's count for the graph as a plane framework: dict with n_edges, needed_edges,
    /// independent, first_redundant_edge (or None), laman.
    fn laman<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = core::laman(&self.inner);
        let d = PyDict::new(py);
        d.set_item("n_edges", r.n_edges)?;
        d.set_item("needed_edges", r.needed_edges)?;
        d.set_item("independent", r.independent)?;
        d.set_item("first_redundant_edge", r.first_redundant_edge)?;
        d.set_item("laman", r.laman)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Formation(n_agents={}, n_dims={}, n_edges={})",
            self.inner.n_agents(),
            self.inner.n_dims(),
            self.inner.edges().len()
        )
    }
}

/// A minimally rigid edge set by Henneberg type-I steps.
///
/// Parameters
/// ----------
/// positions : array_like, shape (N, n)
///     Agent positions (m), finite.
///
/// Returns
/// -------
/// list of (int, int)
///     Pairs ``(i, j)``, ``i < j``, a graph infinitesimally rigid at ``positions`` with no edge to
///     spare.
///
/// Raises
/// ------
/// InvalidArgumentError
///     ``positions`` of a bad shape or with a non-finite entry.
/// RigidityError
///     No such set exists at ``positions`` (e.g. all agents collinear in 2-D).
#[pyfunction]
fn henneberg_edges(positions: &Bound<'_, PyAny>) -> PyResult<Vec<(usize, usize)>> {
    let (p, dims) = self::positions(positions, "positions", None, None)?;
    Ok(core::henneberg_edges(&p, dims)?)
}

pub(super) fn stability_name(s: Stability) -> &'static str {
    match s {
        Stability::Stable => "stable",
        Stability::Marginal => "marginal",
        Stability::Saddle => "saddle",
        Stability::Unstable => "unstable",
    }
}

fn equilibrium_to_dict<'py>(
    py: Python<'py>,
    e: Equilibrium,
    f: &core::Formation,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(
        "position",
        conv::to_array2(py, e.position, f.n_agents(), f.n_dims())?,
    )?;
    d.set_item("residual", e.residual)?;
    d.set_item("iterations", e.iterations)?;
    d.set_item("is_desired", e.is_desired)?;
    d.set_item("at_goal", e.at_goal)?;
    d.set_item("formation_error", e.formation_error)?;
    let eig: Vec<Complex64> = e
        .eigenvalues
        .iter()
        .map(|l| Complex64::new(l.re, l.im))
        .collect();
    d.set_item("eigenvalues", PyArray1::from_vec(py, eig))?;
    d.set_item("stability", stability_name(e.stability))?;
    Ok(d)
}

/// Equilibria of the cooperative DMPs, eq (20): x* = g + (kappa/beta) c(x*).
///
/// By default (no ``starts``, no ``n_starts``) and for up to 8 agents every one that
/// :func:`equilibrium_search` finds: all of them in one dimension, and from edge-tension and
/// position starts otherwise (complete against independent counts for N <= 3, and against the
/// union of every other search on 36 random problems for N <= 4); desired first, then by
/// increasing potential. Beyond 8 agents, Newton from 64 sampled starts. With ``starts`` or
/// ``n_starts``, those reached by Newton from them, in the order found. Gains are scalars for
/// all agents and DoFs. Runs without the GIL; Ctrl-C stops it (KeyboardInterrupt).
///
/// Parameters
/// ----------
/// formation : Formation
///     The graph, desired distances d_ij (m) and gains delta_ij.
/// goals : array_like, shape (N, n)
///     Goals g (m), finite.
/// starts : array_like, shape (K, N, n) or (N, n), optional
///     Newton's starting positions (m); not with ``n_starts``.
/// n_starts : int, optional
///     Newton from this many seeded starts: the goals, then samples from their bounding box
///     widened by half its largest extent.
/// seed : int, default 0
///     Seed of the sampled starts (the same seed, the same starts).
/// margin : float, default 0.0
///     Least widening (m) of the sampling box on every side, >= 0.
/// alpha : float, default 5.0
///     Damping of the transformation system (eq 15), dimensionless, > 0 (Table I: 5).
/// beta : float, default 1.0
///     Stiffness towards the goal (eq 15), dimensionless, > 0 (the paper's equilibrium
///     analysis: 1).
/// kappa : float, default 1.0
///     Cooperation weight (eq 16), dimensionless, > 0.
/// tau : float, default 1.0
///     Time constant (s), > 0: it scales the eigenvalues, not their signs.
/// tol : float, default 1e-11
///     Newton stops when the largest residual of eq (20) is at most ``tol`` times the
///     problem's length scale.
/// max_iter : int, default 100
///     Newton iterations per start.
///
/// Returns
/// -------
/// list of dict
///     One per equilibrium: ``position`` (N, n) (m), ``residual`` (m), ``iterations``,
///     ``is_desired`` (every edge at its distance), ``at_goal``, ``formation_error``
///     (dimensionless), ``eigenvalues`` (complex, of the linearised (z, x) system, 1/s) and
///     ``stability`` ('stable', 'marginal', 'saddle', 'unstable').
///
/// Raises
/// ------
/// InvalidArgumentError
///     Goals or starts of a bad shape or non-finite, a gain or tolerance out of its range, a
///     bad count or seed.
#[pyfunction]
#[pyo3(signature = (formation, goals, starts=None, n_starts=None, seed=None, margin=0.0, alpha=5.0, beta=1.0, kappa=1.0, tau=1.0, tol=1e-11, max_iter=None),
    text_signature = "(formation, goals, starts=None, n_starts=None, seed=0, margin=0.0, alpha=5.0, \
        beta=1.0, kappa=1.0, tau=1.0, tol=1e-11, max_iter=100)")]
#[allow(clippy::too_many_arguments)]
fn equilibria<'py>(
    py: Python<'py>,
    formation: &PyFormation,
    goals: &Bound<'py, PyAny>,
    starts: Option<&Bound<'py, PyAny>>,
    n_starts: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    #[pyo3(from_py_with = crate::py::conv::real::margin)] margin: f64,
    #[pyo3(from_py_with = crate::py::conv::real::alpha)] alpha: f64,
    #[pyo3(from_py_with = crate::py::conv::real::beta)] beta: f64,
    #[pyo3(from_py_with = crate::py::conv::real::kappa)] kappa: f64,
    #[pyo3(from_py_with = crate::py::conv::real::tau)] tau: f64,
    #[pyo3(from_py_with = crate::py::conv::real::tol)] tol: f64,
    max_iter: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    let n_starts = conv::opt_count(n_starts, "n_starts", "count")?;
    let seed = conv::opt_count(seed, "seed", "seed")?.unwrap_or(0) as u64;
    let max_iter = conv::opt_count(max_iter, "max_iter", "count")?.unwrap_or(100);
    let f = &formation.inner;
    let g = formation.state(goals, "goals")?;
    let gains = Gains {
        alpha,
        beta,
        kappa,
        tau,
    };
    let options = SolverOptions {
        tol,
        max_iter,
        ..SolverOptions::default()
    };
    if starts.is_none() && n_starts.is_none() {
        let found = super::interrupt::cancellable(py, || {
            eq::default_equilibria(f, &g, &gains, &options, seed, margin)
        })??;
        let out = PyList::empty(py);
        for e in found {
            out.append(equilibrium_to_dict(py, e, f)?)?;
        }
        return Ok(out);
    }
    let starts = match starts {
        None => eq::sampled_starts(&g, f.n_dims(), n_starts.unwrap_or(64), margin, seed)?,
        Some(s) => {
            let (v, shape) = conv::array(s, "starts")?;
            let (n, d) = (f.n_agents(), f.n_dims());
            let ok = matches!(shape.as_slice(), [k, a, b] if *k > 0 && *a == n && *b == d)
                || shape.as_slice() == [n, d];
            if !ok {
                return Err(invalid(
                    "starts",
                    format!("shape (K, {n}, {d}) or ({n}, {d})"),
                    format!("shape ({})", conv::dims_str(&shape)),
                ));
            }
            v
        }
    };
    let found = super::interrupt::cancellable(py, || {
        eq::find_equilibria(f, &g, &starts, &gains, &options)
    })??;
    let out = PyList::empty(py);
    for e in found {
        out.append(equilibrium_to_dict(py, e, f)?)?;
    }
    Ok(out)
}

/// Every equilibrium of eq (20) for ``goals`` (N, n), and how complete the search is.
///
/// For n = 1 the 2^E sign patterns of the piecewise-linear coupling are enumerated: the list is
/// exact. Otherwise Newton runs in the edge tensions ``t_e = k delta_e (1 - d_e / r_e)`` (eq 20
/// is linear in x for given tensions, so E unknowns whatever n) from a grid of ``grid`` edge
/// lengths per edge (where E <= 3, default 12) and ``random_per_edge`` random ones per edge
/// (default 192), half in edge lengths and half in positions (each also read as edge lengths);
/// mirror images through the goals' affine hull are tried where it is lower-dimensional. Runs
/// without the GIL; Ctrl-C stops it (KeyboardInterrupt).
///
/// Parameters
/// ----------
/// formation : Formation
///     The graph, desired distances d_ij (m) and gains delta_ij.
/// goals : array_like, shape (N, n)
///     Goals g (m), finite.
/// alpha : float, default 5.0
///     Damping of the transformation system (eq 15), dimensionless, > 0 (Table I: 5).
/// beta : float, default 1.0
///     Stiffness towards the goal (eq 15), dimensionless, > 0 (the paper's equilibrium
///     analysis: 1).
/// kappa : float, default 1.0
///     Cooperation weight (eq 16), dimensionless, > 0.
/// tau : float, default 1.0
///     Time constant (s), > 0: it scales the eigenvalues, not their signs.
/// tol : float, default 1e-11
///     Newton stops when the largest residual of eq (20) is at most ``tol`` times the
///     problem's length scale.
/// max_iter : int, default 100
///     Newton iterations per start.
/// grid : int, default 12
///     Edge lengths per edge on the regular grid of tension starts (used where E <= 3:
///     ``grid**E`` starts).
/// random_per_edge : int, default 192
///     Random starts per edge, besides the grid.
/// seed : int, default 0
///     Seed of the random starts.
/// margin : float, default 0.0
///     Least widening (m) of the position samples' box on every side, >= 0.
///
/// Returns
/// -------
/// dict
///     ``equilibria`` (list of dicts as :func:`equilibria` returns, desired first, then by
///     increasing potential), ``method`` ('enumeration' or 'tensions'), ``exact`` (complete by
///     construction), ``starts``, ``found_by_halves`` (found by the even starts, the odd ones,
///     both) and ``estimated_total`` (the Chapman estimate of the count from the two halves).
///
/// Raises
/// ------
/// InvalidArgumentError
///     Goals of a bad shape or non-finite, a gain or tolerance out of its range, a bad count
///     or seed.
#[pyfunction]
#[pyo3(signature = (formation, goals, *, alpha=5.0, beta=1.0, kappa=1.0, tau=1.0, tol=1e-11, max_iter=None, grid=None, random_per_edge=None, seed=None, margin=0.0))]
#[allow(clippy::too_many_arguments)]
fn equilibrium_search<'py>(
    py: Python<'py>,
    formation: &PyFormation,
    goals: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = crate::py::conv::real::alpha)] alpha: f64,
    #[pyo3(from_py_with = crate::py::conv::real::beta)] beta: f64,
    #[pyo3(from_py_with = crate::py::conv::real::kappa)] kappa: f64,
    #[pyo3(from_py_with = crate::py::conv::real::tau)] tau: f64,
    #[pyo3(from_py_with = crate::py::conv::real::tol)] tol: f64,
    max_iter: Option<&Bound<'py, PyAny>>,
    grid: Option<&Bound<'py, PyAny>>,
    random_per_edge: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    #[pyo3(from_py_with = crate::py::conv::real::margin)] margin: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let defaults = eq::SearchOptions::default();
    let search = eq::SearchOptions {
        grid: conv::opt_count(grid, "grid", "count")?.unwrap_or(defaults.grid),
        random_per_edge: conv::opt_count(random_per_edge, "random_per_edge", "count")?
            .unwrap_or(defaults.random_per_edge),
        seed: conv::opt_count(seed, "seed", "seed")?.unwrap_or(0) as u64,
        margin,
    };
    let options = SolverOptions {
        tol,
        max_iter: conv::opt_count(max_iter, "max_iter", "count")?.unwrap_or(100),
        ..SolverOptions::default()
    };
    let gains = Gains {
        alpha,
        beta,
        kappa,
        tau,
    };
    let f = &formation.inner;
    let g = formation.state(goals, "goals")?;
    let report = super::interrupt::cancellable(py, || {
        eq::search_equilibria(f, &g, &gains, &options, &search)
    })??;
    let list = PyList::empty(py);
    for e in report.equilibria {
        list.append(equilibrium_to_dict(py, e, f)?)?;
    }
    let d = PyDict::new(py);
    d.set_item("equilibria", list)?;
    d.set_item(
        "method",
        match report.method {
            eq::SearchMethod::Enumeration => "enumeration",
            eq::SearchMethod::Tensions => "tensions",
        },
    )?;
    d.set_item("exact", report.exact)?;
    d.set_item("starts", report.starts)?;
    d.set_item("found_by_halves", report.found_by_halves)?;
    d.set_item("estimated_total", report.estimated_total)?;
    Ok(d)
}

/// Adds `Formation`, `henneberg_edges` and `equilibria` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFormation>()?;
    m.add_function(wrap_pyfunction!(henneberg_edges, m)?)?;
    m.add_function(wrap_pyfunction!(equilibria, m)?)?;
    m.add_function(wrap_pyfunction!(equilibrium_search, m)?)?;
    Ok(())
}
