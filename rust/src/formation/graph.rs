//! The neighbour graph of a formation: who couples to whom, at which distance, with which gain.
//!
//! The paper (Section III) calls DMP `j` a neighbour of DMP `i` when formation rigidity requires
//! a desired distance `d_ij` between them. Each undirected edge carries that distance and the gain
//! `delta_ij` of the formation law (eq 10). The coupling runs at 1 kHz for up to about a thousand
//! agents, so the edges are kept as one flat `Vec<Edge>` (one pass per evaluation) and the
//! per-agent neighbour lists as a CSR layout (one allocation for all agents).

use crate::error::{check, Error, Result};

/// The most agents a formation may have, far above the paper's teams and the 1 kHz budget
/// (about a thousand agents); a bound so that a mistyped count is an error, not an abort on
/// allocation.
pub const MAX_AGENTS: usize = 1 << 24;

/// Defined with the other bounds ([`crate::check`]); re-exported where users have found it.
pub use crate::check::MAX_DENSE_ENTRIES;

/// One undirected edge of the formation graph, stored with `i < j`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// The smaller agent index (0-based).
    pub i: usize,
    /// The larger agent index (0-based).
    pub j: usize,
    /// Desired distance `d_ij` between the two agents (eq 9), in m; > 0, typically 0.1-2 m.
    pub distance: f64,
    /// Gain `delta_ij` of the formation law (eq 10), dimensionless, > 0; typically 1.
    pub gain: f64,
}

/// A neighbour of an agent, as listed by [`Formation::neighbours`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Neighbour {
    /// The neighbouring agent (0-based).
    pub agent: usize,
    /// Index of the shared edge in [`Formation::edges`].
    pub edge: usize,
}

/// An undirected neighbour graph over `N` agents in `n` dimensions (`n` = 1, 2 or 3), each edge
/// with a desired distance and a gain (eqs 9-10).
///
/// Positions everywhere in this module are flat slices of length `N * n`, agent-major:
/// `[x_1,1, .., x_1,n, x_2,1, ..]`, the paper's concatenated `x` (Section III).
///
/// Invariants, established by every constructor: `1 <= n <= 3`, `N >= 1`, every edge has
/// `i < j < N`, no two edges join the same pair, every distance and gain is finite and > 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Formation {
    n_agents: usize,
    n_dims: usize,
    edges: Vec<Edge>,
    /// CSR row offsets: the neighbours of agent `a` are `adjacency[offsets[a]..offsets[a + 1]]`.
    offsets: Vec<usize>,
    adjacency: Vec<Neighbour>,
}

impl Formation {
    /// Builds a formation from explicit edges `(i, j, d_ij, delta_ij)`: agent indices (0-based,
    /// either order), desired distance in m (> 0) and gain (> 0).
    ///
    /// Errors ([`Error::InvalidArgument`]) name the offending edge as `edges[k]`: an index out of
    /// range, a self-edge, a pair given twice (in either orientation), a distance or gain that is
    /// not a finite value > 0; also `n_agents == 0` and `n_dims` outside 1..=3.
    pub fn from_edges(
        n_agents: usize,
        n_dims: usize,
        edges: &[(usize, usize, f64, f64)],
    ) -> Result<Self> {
        check_dims(n_dims)?;
        if n_agents == 0 || n_agents > MAX_AGENTS {
            return Err(Error::invalid(
                "n_agents",
                format!("1 to {MAX_AGENTS} agents"),
                n_agents,
            ));
        }
        let mut stored = Vec::with_capacity(edges.len());
        for (k, &(a, b, distance, gain)) in edges.iter().enumerate() {
            let (i, j) = check_pair(k, a, b, n_agents)?;
            check::positive(&format!("edges[{k}].distance"), distance)?;
            if distance > crate::check::MAX_STATE {
                return Err(Error::invalid(
                    format!("edges[{k}].distance"),
                    "a distance <= 1e12 m (MAX_STATE)",
                    distance,
                ));
            }
            check::positive_gain(&format!("edges[{k}].gain"), gain)?;
            stored.push(Edge {
                i,
                j,
                distance,
                gain,
            });
        }
        check_duplicates(&stored)?;
        Ok(Self::assemble(n_agents, n_dims, stored))
    }

    /// Builds a formation whose desired distances are those of a configuration, e.g. the goals:
    /// `d_ij = |p_i - p_j|` for each pair of `pairs`, every edge with gain `gain` (> 0, typically 1).
    ///
    /// `positions` is flat, `N * n_dims` values in m; `N` is inferred from its length. Errors: a
    /// length that is not a positive multiple of `n_dims`, a non-finite position, a bad pair (as
    /// in [`Formation::from_edges`]) and two agents of an edge that coincide (no distance to keep).
    pub fn from_positions(
        positions: &[f64],
        n_dims: usize,
        pairs: &[(usize, usize)],
        gain: f64,
    ) -> Result<Self> {
        let n_agents = agents_in(positions, n_dims)?;
        check::positive_gain("gain", gain)?;
        let mut edges = Vec::with_capacity(pairs.len());
        for (k, &(a, b)) in pairs.iter().enumerate() {
            let (i, j) = check_pair(k, a, b, n_agents)?;
            let distance = distance_between(positions, n_dims, i, j);
            // Coinciding agents give no distance to keep; an overflowed one no usable distance.
            if !(distance.is_finite() && distance > 0.0) {
                return Err(Error::invalid(
                    format!("edges[{k}]"),
                    "two agents at distinct positions",
                    format!("agents {i} and {j} at distance {distance}"),
                ));
            }
            edges.push(Edge {
                i,
                j,
                distance,
                gain,
            });
        }
        check_duplicates(&edges)?;
        Ok(Self::assemble(n_agents, n_dims, edges))
    }

    fn assemble(n_agents: usize, n_dims: usize, edges: Vec<Edge>) -> Self {
        let mut degree = vec![0usize; n_agents];
        for e in &edges {
            degree[e.i] += 1;
            degree[e.j] += 1;
        }
        let mut offsets = Vec::with_capacity(n_agents + 1);
        offsets.push(0);
        for d in &degree {
            let last = offsets.last().copied().unwrap_or(0);
            offsets.push(last + d);
        }
        let mut fill = offsets.clone();
        let mut adjacency = vec![Neighbour { agent: 0, edge: 0 }; 2 * edges.len()];
        // Edges are visited in order, so each agent's list is sorted by edge index: deterministic.
        for (k, e) in edges.iter().enumerate() {
            adjacency[fill[e.i]] = Neighbour {
                agent: e.j,
                edge: k,
            };
            fill[e.i] += 1;
            adjacency[fill[e.j]] = Neighbour {
                agent: e.i,
                edge: k,
            };
            fill[e.j] += 1;
        }
        Formation {
            n_agents,
            n_dims,
            edges,
            offsets,
            adjacency,
        }
    }

    /// Number of agents `N`.
    pub fn n_agents(&self) -> usize {
        self.n_agents
    }

    /// Workspace dimension `n` (1, 2 or 3).
    pub fn n_dims(&self) -> usize {
        self.n_dims
    }

    /// Length `N * n` of a flat position vector of this formation.
    pub fn state_len(&self) -> usize {
        self.n_agents * self.n_dims
    }

    /// The edges, each with `i < j`, in the order they were given.
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// The edges as index pairs `(i, j)`, `i < j`, in edge order.
    pub fn pairs(&self) -> Vec<(usize, usize)> {
        self.edges.iter().map(|e| (e.i, e.j)).collect()
    }

    /// The neighbours `N_i` of agent `i` (eq 10), sorted by edge index; empty for an `i` out of
    /// range (no panic).
    pub fn neighbours(&self, i: usize) -> &[Neighbour] {
        match (self.offsets.get(i), self.offsets.get(i.saturating_add(1))) {
            (Some(&lo), Some(&hi)) => self.adjacency.get(lo..hi).unwrap_or(&[]),
            _ => &[],
        }
    }

    /// Checks that `x` is a flat position vector of this formation: length `N * n`, all finite
    /// and within [`crate::check::MAX_STATE`] (1e12 m), so that distances and the coupling
    /// never overflow.
    pub fn check_positions(&self, name: &str, x: &[f64]) -> Result<()> {
        check::state_vector(name, x, self.state_len())
    }
}

/// `n_dims` is 1, 2 or 3.
pub(crate) fn check_dims(n_dims: usize) -> Result<()> {
    if (1..=3).contains(&n_dims) {
        Ok(())
    } else {
        Err(Error::invalid("n_dims", "1, 2 or 3", n_dims))
    }
}

/// Validates a flat configuration and returns its number of agents.
pub(crate) fn agents_in(positions: &[f64], n_dims: usize) -> Result<usize> {
    check_dims(n_dims)?;
    if positions.is_empty() || positions.len() % n_dims != 0 {
        return Err(Error::invalid(
            "positions",
            format!("a positive multiple of n_dims = {n_dims} values"),
            format!("length {}", positions.len()),
        ));
    }
    let n_agents = positions.len() / n_dims;
    if n_agents > MAX_AGENTS {
        return Err(Error::invalid(
            "positions",
            format!("at most {MAX_AGENTS} agents"),
            n_agents,
        ));
    }
    check::all_bounded("positions", positions)?;
    Ok(n_agents)
}

/// A dense `rows x cols` matrix of `what` stays within [`MAX_DENSE_ENTRIES`].
pub(crate) fn check_dense(what: &str, rows: usize, cols: usize) -> Result<()> {
    match rows.checked_mul(cols) {
        Some(entries) if entries <= MAX_DENSE_ENTRIES => Ok(()),
        _ => Err(Error::invalid(
            what,
            format!("a dense matrix of at most {MAX_DENSE_ENTRIES} entries"),
            format!("{rows} x {cols}"),
        )),
    }
}

/// Euclidean distance (m) between agents `i` and `j` of the flat `positions`; the caller
/// guarantees the indices are valid. The one implementation, for the distances a formation is
/// built from, its potential and error, and the equilibrium solver's coincidence filter.
pub(crate) fn distance_between(positions: &[f64], n_dims: usize, i: usize, j: usize) -> f64 {
    let (pi, pj) = (
        &positions[i * n_dims..][..n_dims],
        &positions[j * n_dims..][..n_dims],
    );
    pi.iter()
        .zip(pj)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt()
}

fn check_pair(k: usize, a: usize, b: usize, n_agents: usize) -> Result<(usize, usize)> {
    for v in [a, b] {
        if v >= n_agents {
            return Err(Error::invalid(
                format!("edges[{k}]"),
                format!("agent indices in 0..{n_agents}"),
                format!("({a}, {b})"),
            ));
        }
    }
    if a == b {
        return Err(Error::invalid(
            format!("edges[{k}]"),
            "two distinct agents (no self-edge)",
            format!("({a}, {b})"),
        ));
    }
    Ok((a.min(b), a.max(b)))
}

fn check_duplicates(edges: &[Edge]) -> Result<()> {
    let mut order: Vec<usize> = (0..edges.len()).collect();
    order.sort_by_key(|&k| (edges[k].i, edges[k].j, k));
    for w in order.windows(2) {
        let (first, second) = (&edges[w[0]], &edges[w[1]]);
        if (first.i, first.j) == (second.i, second.j) {
            return Err(Error::invalid(
                format!("edges[{}]", w[1]),
                format!("each pair once (edges[{}] already joins it)", w[0]),
                format!("({}, {})", second.i, second.j),
            ));
        }
    }
    Ok(())
}
