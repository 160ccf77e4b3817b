//! The cooperative law: eqs (15)-(17) of the paper, once, for the team and for local agents.
//!
//! For agent `i`, DoF `k`, with `c = c(x)` the cooperation term of eq (10):
//!
//! ```text
//! tau z_ik' = alpha (beta (g_ik - x_ik) - z_ik) + f_ik(s_ik)                        (15)
//! tau x_ik' = z_ik + kappa_ik c_ik                     [+ alpha_err (x~_ik - x_ik)]  (16, 13)
//! tau s_ik' = -gamma s_ik / (1 + eta_ik c_ik^2         [+ gamma_err (x~_ik - x_ik)^2]) (17, 14)
//! ```
//!
//! Periodic teams use eqs (6)-(8) with the same coupling (`phi_ik' = Omega / (1 + eta c^2)`).
//!
//! - [`Cooperation`] (`cooperation.rs`): the weights `kappa`, `eta` (Table I) and `rho`;
//!   [`CouplingSource`]: where `c` comes from.
//! - `force.rs`: the force coupling and its iterative learning (an extension, off by default).
//! - `law.rs`: the law for one agent, given its `c`: its derivative and its outputs.
//! - `orientation.rs`: the orientation twin of eq (10) for a [`crate::pose_team::PoseTeam`]:
//!   [`OrientationCoupling`] (`kappa_R`, the length scale `L`), the edges' relative orientations
//!   and `c^R` (an extension, issue 17).
//! - `ode.rs`: a block of agents as one ODE: the coupling of each integration stage, then the law
//!   per agent.
//!
//! [`crate::team::Team`] integrates all its agents through `ode.rs` with `c` from the formation;
//! [`crate::agent::LocalAgent`] integrates itself through it with `c` from its incident edges and
//! its neighbours' positions. Both therefore run the same function per agent, and N local agents
//! stepped in lockstep reproduce the team bit for bit wherever they see the same `c` (see the
//! agent docs for when that is); `tests/agent.rs` holds them to it. A lone DMP
//! ([`crate::dmp::Dmp`]) runs the same transformation and canonical systems with the tracking
//! feedback only (eqs 12-14).
//!
//! ## Where the coupling comes from
//!
//! - [`CouplingSource`] *planned*: `c` from the DMP states `x` (re-evaluated at every RK4 stage).
//!   The team is then a closed system of DMPs, as in the paper's equilibrium analysis (eqs 18-20).
//! - *measured*: `c` from measured robot positions passed to the step, held over the step.
//!   This is what the paper's experiments need (Section IV): a push displaces one robot under its
//!   impedance controller, not its DMP; only through measured positions does the push reach the
//!   neighbours' DMPs (Fig. 4) and a held arm slow the others (Fig. 5).
//!
//! ## Phase synchronisation (an extension, off by default)
//!
//! For two agents `c_1 = -c_2`, so eq (17) slows both phases by exactly the same factor: the
//! paper's equations keep the phase difference of two periodic agents constant and can only pull
//! their *positions* together through `kappa c`. [`Cooperation::sync`] (`rho`, rad/(m^2 s)) adds
//! the gradient of the formation potential (eq 9) with respect to each agent's own phase,
//! `phi_ik' += rho c_ik z_ik` (because `dx/dphi = z`), which speeds up the agent that lags and slows
//! the one ahead, so the phases lock. It applies to periodic teams only; 0 reproduces the paper.

mod cooperation;
mod force;
mod law;
mod ode;
mod orientation;

pub use cooperation::{Cooperation, CouplingSource};
pub(crate) use force::ilc_update;
pub use force::IlcGains;
pub(crate) use law::{outputs_with_extra, phase_sync, Common};
pub(crate) use ode::{LawOde, StageCoupling};
pub use orientation::{edge_error, relative_from_flat, relative_from_goals, OrientationCoupling};
pub(crate) use orientation::{orientation_coupling_into, relative_orientation_error};

#[cfg(test)]
mod tests;
