//! Formations: neighbour graphs with desired distances and gains, their rigidity, and the
//! cooperation term of the cooperative DMPs (paper Section II.B, eqs 9-10, and Section III).
//!
//! - [`Formation`] (`graph.rs`): the undirected graph, flat edge list plus CSR neighbour lists.
//! - rigidity (`rigidity.rs`): rigidity matrix, infinitesimal and minimal rigidity, Laman's count,
//!   Henneberg constructions, the [`RigidityCheck`] policy.
//! - coupling (`coupling.rs`): `c(x)` (eq 10), the potential (eq 9) and the Jacobian `dc/dx`, as
//!   methods of [`Formation`].
//!
//! Positions are flat slices of length `N * n`, agent-major, in m.

mod coupling;
mod graph;
mod rigidity;

pub use coupling::COINCIDENCE_RTOL;
pub use graph::{Edge, Formation, Neighbour, MAX_AGENTS, MAX_DENSE_ENTRIES};
pub use rigidity::{
    check_rigidity, henneberg_edges, laman, needed_rank, rigidity_matrix, rigidity_report,
    LamanReport, RigidityCheck, RigidityReport, RANK_RTOL,
};
