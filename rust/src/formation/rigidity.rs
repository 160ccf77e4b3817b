//! Rigidity of a formation: the rigidity matrix, infinitesimal and minimal rigidity, Laman's
//! count for plane graphs, and Henneberg constructions of minimally rigid edge sets.
//!
//! The paper (Section III, ref. [18]) asks for the neighbour graph to be rigid with the fewest
//! edges: distance-based gradient laws such as eq (10) only hold a formation whose distances fix
//! its shape. A framework (graph plus positions) in `d` dimensions is infinitesimally rigid when
//! its only first-order motions that keep every edge length are the `d(d+1)/2` rigid motions.

use nalgebra::{DMatrix, SVD};

use crate::check;
use crate::error::{Error, Result};

use super::graph::{agents_in, check_dense, check_dims, Formation};

/// The rigid constructor lives with rigidity, so that the graph does not depend on this module.
impl Formation {
    /// Builds a minimally rigid formation for a configuration: the edge set proposed by
    /// [`henneberg_edges`] (Henneberg type-I steps), distances taken from `positions` as in
    /// [`Formation::from_positions`], every gain `gain`.
    ///
    /// Fails with [`Error::NotRigid`] where no rigid edge set exists for the points (all
    /// collinear in 2-D, all coplanar in 3-D, coinciding agents).
    pub fn minimally_rigid(positions: &[f64], n_dims: usize, gain: f64) -> Result<Self> {
        check::positive_gain("gain", gain)?;
        let pairs = henneberg_edges(positions, n_dims)?;
        Self::from_positions(positions, n_dims, &pairs, gain)
    }
}

/// Relative tolerance of every rank decision in this module: a singular value counts as zero when
/// it is at most `RANK_RTOL` times the largest one, and a direction counts as dependent on others
/// when what remains after projecting them out is at most `RANK_RTOL` times its length.
///
/// Chosen far above f64 round-off (about 1e-16 relative) and below the ratios of usable
/// formations: three agents 1 m apart on a line bent by 1 µm give a smallest-to-largest singular
/// value ratio of about 3e-7 (rigid, if barely), bent by 1 nm about 3e-10 (counted as collinear).
pub const RANK_RTOL: f64 = 1e-9;

/// What a constructor does with a formation that is not infinitesimally rigid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RigidityCheck {
    /// Fail with [`Error::NotRigid`].
    #[default]
    Refuse,
    /// Accept and return the report, so that the caller (e.g. the Python layer) can warn. The
    /// core never prints.
    Warn,
    /// Accept without computing the rank (it costs an SVD of the `|E| x Nn` rigidity matrix).
    Ignore,
}

/// The rigidity verdict of a framework.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RigidityReport {
    /// Number of agents `N`.
    pub n_agents: usize,
    /// Workspace dimension `d`.
    pub n_dims: usize,
    /// Number of edges `|E|`.
    pub n_edges: usize,
    /// Numerical rank of the rigidity matrix (tolerance [`RANK_RTOL`]).
    pub rank: usize,
    /// Rank of an infinitesimally rigid framework: `dN - d(d+1)/2` for `N >= d + 1`, else
    /// `N(N-1)/2` (a complete graph on affinely independent points).
    pub needed_rank: usize,
    /// `rank == needed_rank`: infinitesimally rigid.
    pub rigid: bool,
    /// Rigid with no redundant edge: `rigid` and `n_edges == needed_rank`.
    pub minimally_rigid: bool,
}

/// Laman's combinatorial verdict on a graph as a plane framework in generic position.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LamanReport {
    /// Number of edges `|E|`.
    pub n_edges: usize,
    /// `2N - 3` (0 for a single agent): the edge count of a minimally rigid plane graph.
    pub needed_edges: usize,
    /// Every subset of `k >= 2` agents spans at most `2k - 3` edges.
    pub independent: bool,
    /// The first edge (in edge order) that breaks independence, if any.
    pub first_redundant_edge: Option<usize>,
    /// Generically minimally rigid in the plane: `independent` and `n_edges == needed_edges`.
    pub laman: bool,
}

/// Rank of an infinitesimally rigid framework of `n_agents` in `n_dims` dimensions.
/// Saturates instead of overflowing for absurd counts.
pub fn needed_rank(n_agents: usize, n_dims: usize) -> usize {
    if n_agents > n_dims {
        let rigid_motions = n_dims.saturating_mul(n_dims.saturating_add(1)) / 2;
        n_dims
            .saturating_mul(n_agents)
            .saturating_sub(rigid_motions)
    } else {
        n_agents.saturating_mul(n_agents.saturating_sub(1)) / 2
    }
}

/// The rigidity matrix `R` (`|E| x N n`): row `k` for edge `(i, j)` holds `p_i - p_j` in agent
/// `i`'s columns and `p_j - p_i` in agent `j`'s. `R v = 0` for velocities `v` that keep every
/// edge length to first order. `positions` is flat, `N * n` values in m.
pub fn rigidity_matrix(formation: &Formation, positions: &[f64]) -> Result<DMatrix<f64>> {
    formation.check_positions("positions", positions)?;
    check_dense(
        "rigidity matrix",
        formation.edges().len(),
        formation.state_len(),
    )?;
    let n = formation.n_dims();
    let mut r = DMatrix::zeros(formation.edges().len(), formation.state_len());
    for (row, e) in formation.edges().iter().enumerate() {
        for k in 0..n {
            let diff = positions[e.i * n + k] - positions[e.j * n + k];
            r[(row, e.i * n + k)] = diff;
            r[(row, e.j * n + k)] = -diff;
        }
    }
    Ok(r)
}

/// Numerical rank of `m`: singular values above [`RANK_RTOL`] times the largest.
fn numerical_rank(m: DMatrix<f64>) -> Result<usize> {
    if m.nrows() == 0 || m.ncols() == 0 {
        return Ok(0);
    }
    // A cap on the sweeps so that a pathological matrix ends in an error, not a hang.
    let max_sweeps = 100 * (m.nrows() + m.ncols());
    let svd = SVD::try_new(m, false, false, f64::EPSILON, max_sweeps).ok_or_else(|| {
        Error::invalid(
            "positions",
            "a configuration whose rigidity matrix has a converging SVD",
            "no convergence",
        )
    })?;
    let largest = svd.singular_values.iter().copied().fold(0.0, f64::max);
    if largest == 0.0 {
        return Ok(0);
    }
    Ok(svd
        .singular_values
        .iter()
        .filter(|&&s| s > RANK_RTOL * largest)
        .count())
}

/// Infinitesimal and minimal rigidity of `formation` at `positions` (flat, `N * n` m).
///
/// Criterion (see `shared/NOTES.md`): with `N >= d + 1` agents, rigid iff
/// `rank R = dN - d(d+1)/2`; with `N <= d + 1`, rigid iff the graph is complete and the points
/// are affinely independent, which is the same as `rank R = N(N-1)/2`.
pub fn rigidity_report(formation: &Formation, positions: &[f64]) -> Result<RigidityReport> {
    let rank = numerical_rank(rigidity_matrix(formation, positions)?)?;
    let needed = needed_rank(formation.n_agents(), formation.n_dims());
    let n_edges = formation.edges().len();
    let rigid = rank == needed;
    Ok(RigidityReport {
        n_agents: formation.n_agents(),
        n_dims: formation.n_dims(),
        n_edges,
        rank,
        needed_rank: needed,
        rigid,
        minimally_rigid: rigid && n_edges == needed,
    })
}

/// Applies a [`RigidityCheck`] policy: `Refuse` fails with [`Error::NotRigid`] on a non-rigid
/// framework and otherwise returns the report, `Warn` always returns the report, `Ignore` returns
/// `None` without computing anything.
pub fn check_rigidity(
    formation: &Formation,
    positions: &[f64],
    policy: RigidityCheck,
) -> Result<Option<RigidityReport>> {
    if policy == RigidityCheck::Ignore {
        return Ok(None);
    }
    let report = rigidity_report(formation, positions)?;
    if policy == RigidityCheck::Refuse && !report.rigid {
        return Err(Error::NotRigid {
            detail: format!(
                "rigidity matrix rank {} of the {} needed ({} agents in {}-D, {} edges)",
                report.rank, report.needed_rank, report.n_agents, report.n_dims, report.n_edges
            ),
        });
    }
    Ok(Some(report))
}

/// Laman's condition for the graph of `formation` (its `n_dims` is not used: the count is the
/// plane one): minimally rigid in generic 2-D position iff `|E| = 2N - 3` and every subset of
/// `k >= 2` agents spans at most `2k - 3` edges.
///
/// Tested with the (2, 3) pebble game, polynomial in `N` where the subset count is exponential:
/// each agent holds two pebbles, each accepted edge is covered by a pebble of one endpoint, and an
/// edge is independent of the accepted ones iff four pebbles can be gathered on its endpoints.
pub fn laman(formation: &Formation) -> LamanReport {
    let n = formation.n_agents();
    let mut game = PebbleGame::new(n);
    let mut first_redundant_edge = None;
    for (k, e) in formation.edges().iter().enumerate() {
        if !game.insert(e.i, e.j) && first_redundant_edge.is_none() {
            first_redundant_edge = Some(k);
        }
    }
    let n_edges = formation.edges().len();
    let needed_edges = (2 * n).saturating_sub(3);
    let independent = first_redundant_edge.is_none();
    LamanReport {
        n_edges,
        needed_edges,
        independent,
        first_redundant_edge,
        laman: independent && n_edges == needed_edges,
    }
}

/// State of the (2, 3) pebble game: free pebbles per agent and the accepted edges directed away
/// from the agent whose pebble covers them.
struct PebbleGame {
    free: Vec<u8>,
    out: Vec<Vec<usize>>,
}

impl PebbleGame {
    fn new(n: usize) -> Self {
        PebbleGame {
            free: vec![2; n],
            out: vec![Vec::new(); n],
        }
    }

    /// Accepts edge `(u, v)` if independent of those accepted so far; returns whether it was.
    fn insert(&mut self, u: usize, v: usize) -> bool {
        while self.free[u] + self.free[v] < 4 {
            // Pebbles on the other endpoint must stay put, hence it is blocked in the search.
            if !(self.fetch_pebble(u, v) || self.fetch_pebble(v, u)) {
                return false;
            }
        }
        self.free[u] -= 1;
        self.out[u].push(v);
        true
    }

    /// Moves one free pebble to `root` from an agent reachable along directed edges, reversing the
    /// path; `blocked` is never visited. Returns whether a pebble was found.
    fn fetch_pebble(&mut self, root: usize, blocked: usize) -> bool {
        let n = self.free.len();
        let mut parent = vec![usize::MAX; n];
        let mut seen = vec![false; n];
        seen[root] = true;
        seen[blocked] = true;
        let mut stack = vec![root];
        let mut found = None;
        while let Some(a) = stack.pop() {
            if a != root && self.free[a] > 0 {
                found = Some(a);
                break;
            }
            for &b in &self.out[a] {
                if !seen[b] {
                    seen[b] = true;
                    parent[b] = a;
                    stack.push(b);
                }
            }
        }
        let Some(mut a) = found else { return false };
        self.free[a] -= 1;
        while a != root {
            let p = parent[a];
            // Reverse p -> a into a -> p: a's pebble now covers it, p's pebble moves up the path.
            if let Some(pos) = self.out[p].iter().position(|&b| b == a) {
                self.out[p].swap_remove(pos);
            }
            self.out[a].push(p);
            a = p;
        }
        self.free[root] += 1;
        true
    }
}

/// Proposes a minimally rigid edge set for a configuration by Henneberg type-I steps, as pairs
/// `(i, j)` with `i < j`. `positions` is flat, `N * n_dims` values in m.
///
/// The base is a complete graph on the first `min(N, d + 1)` agents, in index order, that are
/// affinely independent (agents that are not are skipped and added later). Every other agent, in
/// index order, is joined to the `d` nearest already placed agents (ties by index) whose
/// directions from it are linearly independent: that is exactly what keeps the framework
/// infinitesimally rigid, since the new agent's `d` rows are then an invertible block. The result
/// has `dN - d(d+1)/2` edges (`N(N-1)/2` for `N <= d + 1`).
///
/// Fails with [`Error::NotRigid`] where no choice works: fewer than `min(N, d + 1)` affinely
/// independent agents (e.g. all collinear in 2-D, coinciding agents) or an agent with fewer than
/// `d` independent directions to the placed ones.
pub fn henneberg_edges(positions: &[f64], n_dims: usize) -> Result<Vec<(usize, usize)>> {
    check_dims(n_dims)?;
    let n_agents = agents_in(positions, n_dims)?;
    let d = n_dims;
    let p = |a: usize| &positions[a * d..][..d];
    let diff = |a: usize, b: usize| -> [f64; 3] {
        let mut v = [0.0; 3];
        for (k, vk) in v.iter_mut().take(d).enumerate() {
            *vk = p(a)[k] - p(b)[k];
        }
        v
    };

    let base_size = n_agents.min(d + 1);
    let mut base = vec![0usize];
    let mut span = Vec::with_capacity(d);
    for a in 1..n_agents {
        if base.len() == base_size {
            break;
        }
        if extend_basis(&mut span, diff(a, 0)) {
            base.push(a);
        }
    }
    if base.len() < base_size {
        return Err(Error::NotRigid {
            detail: format!(
                "only {} of the {} agents are affinely independent in {}-D, {} needed for a rigid base",
                base.len(),
                n_agents,
                d,
                base_size
            ),
        });
    }

    let mut edges = Vec::with_capacity(needed_rank(n_agents, d));
    for (x, &a) in base.iter().enumerate() {
        for &b in &base[x + 1..] {
            edges.push((a.min(b), a.max(b)));
        }
    }
    let mut placed = base.clone();
    let mut in_base = vec![false; n_agents];
    for &a in &base {
        in_base[a] = true;
    }
    for a in (0..n_agents).filter(|&a| !in_base[a]) {
        let mut candidates: Vec<(f64, usize)> =
            placed.iter().map(|&b| (norm(diff(a, b)), b)).collect();
        let order = |x: &(f64, usize), y: &(f64, usize)| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1));
        // The nearest few in order first (a selection, O(placed)), the full sort only if they
        // do not span d directions: the same choice as sorting everything, without the
        // O(N log N) sort per agent (O(N^2 log N) in all; 1500 agents now take milliseconds).
        let near = (4 * d).min(candidates.len());
        if near < candidates.len() {
            candidates.select_nth_unstable_by(near, order);
        }
        candidates[..near].sort_by(order);
        let mut span = Vec::with_capacity(d);
        let mut chosen = Vec::with_capacity(d);
        let pick = |list: &[(f64, usize)], span: &mut Vec<[f64; 3]>, chosen: &mut Vec<usize>| {
            span.clear();
            chosen.clear();
            for &(_, b) in list {
                if chosen.len() == d {
                    break;
                }
                if extend_basis(span, diff(b, a)) {
                    chosen.push(b);
                }
            }
        };
        pick(&candidates[..near], &mut span, &mut chosen);
        if chosen.len() < d && near < candidates.len() {
            candidates.sort_by(order);
            pick(&candidates, &mut span, &mut chosen);
        }
        if chosen.len() < d {
            return Err(Error::NotRigid {
                detail: format!(
                    "agent {a}: only {} of the {d} independent directions needed to placed agents",
                    chosen.len()
                ),
            });
        }
        edges.extend(chosen.iter().map(|&b| (a.min(b), a.max(b))));
        placed.push(a);
    }
    Ok(edges)
}

fn norm(v: [f64; 3]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Adds `v` to the orthonormal `basis` if it is independent of it (relative [`RANK_RTOL`]).
/// Gram-Schmidt runs twice, as one pass loses orthogonality for nearly dependent vectors.
fn extend_basis(basis: &mut Vec<[f64; 3]>, v: [f64; 3]) -> bool {
    let length = norm(v);
    if !(length.is_finite() && length > 0.0) {
        return false;
    }
    let mut r = v;
    for _ in 0..2 {
        for q in basis.iter() {
            let dot: f64 = r.iter().zip(q).map(|(a, b)| a * b).sum();
            for (rk, qk) in r.iter_mut().zip(q) {
                *rk -= dot * qk;
            }
        }
    }
    let rest = norm(r);
    if rest <= RANK_RTOL * length {
        return false;
    }
    basis.push(r.map(|x| x / rest));
    true
}
