//! Formations: neighbour graphs with desired distances and gains, their rigidity, and the
//! cooperation term of the cooperative DMPs (paper Section II.B, eqs 9-10, and Section III).
//!
//! - [`Formation`] (`graph.rs`): the undirected graph, flat edge list plus CSR neighbour lists.
//! - rigidity (`rigidity.rs`): rigidity matrix, infinitesimal and minimal rigidity, Laman's count,
//!   Henneberg constructions and the minimally rigid constructor
//!   ([`Formation::minimally_rigid`]), the [`RigidityCheck`] policy. It builds on the graph; the
//!   graph does not know it.
//! - coupling (`coupling.rs`): `c(x)` (eq 10), the potential (eq 9) and the Jacobian `dc/dx`, as
//!   methods of [`Formation`].
//!
//! Positions are flat slices of length `N * n`, agent-major, in m.
//!
//! ```
//! use coopdmp::formation::{check_rigidity, Formation, RigidityCheck};
//!
//! // Three grippers holding a triangular object: distances from the goals, gain 1.
//! let goals = [0.0, 0.0, 0.4, 0.0, 0.2, 0.3];
//! let formation = Formation::minimally_rigid(&goals, 2, 1.0)?;
//! let report = check_rigidity(&formation, &goals, RigidityCheck::Refuse)?.unwrap();
//! assert!(report.minimally_rigid);
//!
//! // In the 1 kHz loop: one preallocated buffer, no allocation per call.
//! let mut c = vec![0.0; formation.state_len()];
//! formation.coupling_into(&goals, &mut c)?;
//! assert!(c.iter().all(|v| v.abs() < 1e-12)); // a held formation needs no correction
//! # Ok::<(), coopdmp::Error>(())
//! ```

mod coupling;
mod graph;
mod rigidity;

pub(crate) use coupling::edge_weight;
pub use coupling::COINCIDENCE_RTOL;
pub(crate) use graph::distance_between;
pub use graph::{Edge, Formation, Neighbour, MAX_AGENTS, MAX_DENSE_ENTRIES};
pub use rigidity::{
    check_rigidity, henneberg_edges, laman, needed_rank, rigidity_matrix, rigidity_report,
    LamanReport, RigidityCheck, RigidityReport, RANK_RTOL,
};
