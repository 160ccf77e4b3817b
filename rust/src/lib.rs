//! # coopdmp — cooperative Dynamic Movement Primitives
//!
//! The Rust core of the `coopdmp` Python package. It implements the cooperative DMPs of
//! Umlauft, Sieber and Hirche, *Dynamic Movement Primitives for Cooperative Manipulation and
//! Synchronized Motions*, ICRA 2014 (called "the paper" throughout; equation numbers are the
//! paper's).
//!
//! ## Notation
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `x`, `z` | DMP position and scaled velocity (`tau x' = z`, eq 2) | m, m |
//! | `g`, `x0` | goal and start | m |
//! | `s` | phase of a discrete DMP, 1 → 0 (eq 4) | – |
//! | `phi` | phase of a periodic DMP (eq 8) | rad |
//! | `tau` | time constant (`tau z' = ...`) | s |
//! | `Omega` | frequency of a periodic DMP, `1/tau` (eqs 6-8) | rad/s |
//! | `alpha`, `beta` | damping and stiffness of the transformation system (eq 1) | – |
//! | `gamma` | decay of the canonical system (eq 4) | – |
//! | `f` | forcing term (eqs 3, 5) | m |
//! | `c_i` | cooperation term of agent `i` (eq 10, after eq 17) | m |
//! | `kappa`, `eta` | cooperation weights in the velocity (eq 16) and the phase (eq 17) | –, 1/m² |
//! | `d_ij`, `delta_ij` | desired distance and gain of edge `(i, j)` (eq 10) | m, – |
//! | `q`, `G`, `q_ij` | orientation, goal orientation, desired relative orientation `conj(q_j) q_i` of edge `(i, j)` (unit quaternions w x y z; [`pose_team`]) | – |
//! | `c^R_i` | orientation cooperation term `sum_j delta_ij 2 log(q_j q_ij conj q_i)` ([`pose_team`]) | rad |
//! | `kappa_R`, `L` | orientation cooperation weight, length scale of a radian in the phase slowing ([`pose_team`]) | –, m/rad |
//! | `M`, `D`, `K` | impedance mass, damping, stiffness (eq 11) | kg, N s/m, N/m |
//!
//! ## Reading of Table I's tau
//!
//! Everywhere in this crate `tau` is a *time constant in seconds*: `tau z' = alpha (beta (g - x) - z) + f`.
//! Table I of the paper lists "tau = 20 1/s", a rate. Taken literally as a time constant of
//! 20 s the paper's movements would take hours; read as the rate `1/tau` it gives a slow
//! transformation pole of about 0.2 1/s and a phase decaying as `exp(-0.2 t)`, a movement of some
//! seconds as in the experiments. The `paper` preset ([`dmp::DiscreteParams::paper`]) therefore
//! uses `tau = 1/20 s`.
//!
//! ## Modules
//!
//! Dependencies run one way, from the bottom of this list up: each module uses only those below
//! it (apart from a few re-exports that keep an item's first path valid, such as
//! `dmp::phase_sync`, and the tests).
//!
//! - [`distributed`]: one agent of a distributed team, its loop in Rust (the wire format, the
//!   checks of received states, the tick on the real-time runner); the network is the caller's.
//! - [`realtime`]: fixed-rate loops (absolute deadlines, sleep and catch-up policies, timing
//!   statistics) and the robot interface.
//! - [`scene`]: the rapier world where two end-effectors carry a beam, and the closed loop.
//! - [`io`]: saving and loading DMPs, formations and team configurations as versioned JSON.
//! - [`batch`]: many independent rollouts (a parameter sweep of teams or DMPs) over threads.
//! - [`pose_team`]: N pose DMPs with position and orientation coupling (an extension, issue 17).
//! - [`team`]: N agents x n dims of coupled DMPs (eqs 15-17) in one process.
//! - [`agent`]: one robot's share of eqs (15)-(17), a local controller fed by its neighbours.
//! - [`equilibria`]: the fixed points of eq (20) and their stability (positions; the rotational
//!   eq 20 of a pose team).
//! - [`cooperative`]: the cooperative law itself (eqs 15-17), the one the team and the agent run
//!   (and the orientation coupling term of a pose team).
//! - [`formation`]: neighbour graphs, rigidity, the cooperation term (eqs 9-10).
//! - [`grasp`]: the internal part of the grip wrenches on one object (grasp matrix, edge tensions).
//! - [`orientation`]: unit quaternions (w, x, y, z), rotation matrices, quaternion and pose DMPs.
//! - [`dmp`]: canonical systems, basis functions, discrete and periodic DMPs, learning.
//! - [`impedance`]: the Cartesian impedance law (eq 11).
//! - [`integrate`]: fixed-step schemes (semi-implicit Euler, RK4) shared by DMPs and dynamics.
//! - `check` (internal): argument checks, the state bound [`MAX_STATE`], the ranges of physical
//!   parameters ([`TIME_CONSTANT_RANGE`], [`MASS_RANGE`], [`GAIN_RANGE`]) and the divergence check.
//! - [`Error`]: the one error enum.
//!
//! The items most programs need are re-exported here; the modules hold the rest. The Python
//! bindings (`py`, feature `python`) are the only place that knows about Python.

pub mod agent;
pub mod batch;
pub mod cancel;
mod check;
pub mod cooperative;
pub mod distributed;
pub mod dmp;
pub mod equilibria;
mod error;
pub mod formation;
pub mod grasp;
pub mod impedance;
pub mod integrate;
pub mod io;
pub mod orientation;
pub mod pose_team;
pub mod realtime;
pub mod scene;
pub mod team;

#[cfg(feature = "python")]
mod py;

pub use agent::{IncidentEdge, LocalAgent};
pub use check::{GAIN_RANGE, MASS_RANGE, TIME_CONSTANT_RANGE};
pub use cooperative::{Cooperation, CouplingSource};
pub use dmp::{
    Demo, DiscreteDmp, DiscreteParams, Dmp, Execution, Feedback, FitOptions, Formulation,
    PeriodicDmp, PeriodicFitOptions, PeriodicParams, PhaseMode, Rollout, Transformation,
};
pub use error::{Error, Result};
pub use formation::{Formation, RigidityCheck};
pub use impedance::{DesiredState, Impedance, ImpedanceGains};
pub use integrate::{Scheme, StepConfig, MAX_STATE};
pub use orientation::{PeriodicQuaternionDmp, PoseDmp, QuaternionDmp};
pub use pose_team::{PoseTeam, PoseTeamRollout};
pub use scene::{Records, Scene, SceneConfig, Timeline};
pub use team::{Team, TeamRollout};
