//! One robot's cooperative DMP as a local controller: the paper's distributed architecture.
//!
//! The paper (Section I) calls a control architecture *distributed* when there is no central
//! coordinating entity: each manipulator has its own local controller, which talks only to the
//! controllers of its neighbours. Eqs (15)-(17) allow exactly that, because the cooperation term
//! of agent `i`,
//!
//! ```text
//! c_i = -sum_{j in N_i} delta_ij (x_i - x_j) / |x_i - x_j| (|x_i - x_j| - d_ij)      (eq 10)
//! ```
//!
//! needs only agent `i`'s own position and its neighbours' positions. A [`LocalAgent`] holds one
//! robot's DMPs (shape, transformation gains, goal), its incident edges (neighbour, `d_ij`,
//! `delta_ij`) and its cooperation weights, and integrates for its `n` DoFs
//!
//! ```text
//! tau z_k' = alpha (beta (g_k - x_k) - z_k) + f_k(s_k)                          (15)
//! tau x_k' = z_k + kappa_k c_k                    [+ alpha_err (x~_k - x_k)]    (16, 13)
//! tau s_k' = -gamma s_k / (1 + eta_k c_k^2        [+ gamma_err (x~_k - x_k)^2]) (17, 14)
//! ```
//!
//! through the cooperative law ([`crate::cooperative`]): the same ODE and the same per-agent
//! function the single-process [`crate::team::Team`] runs for each of its agents, with `c` from
//! the agent's incident edges instead of the whole formation. Nothing of the equations is written
//! twice.
//!
//! ## What a step sees, and how it relates to the team
//!
//! [`LocalAgent::step`] is given the neighbours' latest positions (flat, in the order of
//! [`LocalAgent::neighbours`], which is the formation's edge order) and optionally the agent's own
//! measured position. Mirroring the team's [`crate::team::CouplingSource`]:
//!
//! - *planned* (no measurement): `c` from the agent's own DMP state `x` and the neighbours'
//!   positions. The neighbours' positions are held over the step (they are all the agent knows);
//!   its own `x` is re-evaluated at every integration stage, as the team does.
//! - *measured*: `c` from the measured own position and the neighbours' (measured) positions,
//!   held over the step, with the tracking feedback of eqs (13)-(14) if its gains are set.
//!
//! N agents stepped in lockstep, each given the others' positions from the start of the same step,
//! therefore reproduce a [`crate::team::Team`] built from the same DMPs, formation, weights and
//! execution settings **bit for bit** in the measured mode (both schemes) and in the planned mode
//! with semi-implicit Euler and one sub-step (the team then also evaluates `c` once per step, at
//! the state the step starts from). With RK4 or several sub-steps in the planned mode the team
//! moves every agent inside a step and the agent cannot know its neighbours' intermediate
//! positions: holding them makes the coupling first order in `dt`, and the agents differ from the
//! RK4 team by about as much as the team's own semi-implicit Euler run does (3.2 mm against
//! 5.4 mm for movements of up to 6.5 m/s at dt = 1 ms), halving with `dt` (`tests/agent.rs`).
//! Phase synchronisation ([`crate::team::Cooperation::sync`]) is local too and mirrored; the
//! team's cooperation switch (`set_cooperation`) is not part of an agent.
//!
//! ## Holding
//!
//! [`LocalAgent::hold`] is what an agent does when it cannot trust its neighbours' data (a
//! neighbour's state is older than the staleness limit): it stops where it is. Exactly:
//!
//! - the position `x` is frozen (commanded velocity and acceleration 0);
//! - the phase (`s` or `phi`) is frozen: its rate is 0, so the forcing term does not advance;
//! - the scaled velocity `z` is set to 0 once, when the hold begins: the DMP is brought to rest at
//!   `x`, as the robot is. On [`LocalAgent::resume`] the DMP therefore starts from rest at the held
//!   position and phase, and the commanded velocity restarts from `kappa c / tau` (0 when the
//!   formation is kept) instead of jumping back to the pre-hold speed.
//!
//! Goal, gains, time and step count are not frozen: [`LocalAgent::step`] while held still checks
//! its inputs, computes and reports `c` (for the records) and advances time and the step count,
//! but leaves the state untouched.
//!
//! ## Allocation
//!
//! Every buffer is allocated by the constructor; [`LocalAgent::step`] does not allocate except to
//! build an error message (tested with a counting allocator in `tests/agent.rs`).

use crate::check;
use crate::cooperative::{Common, Cooperation, LawOde, StageCoupling};
use crate::dmp::{Dmp, Execution, ForcingCache, Shape, Transformation};
use crate::error::{Error, Result};
use crate::formation::{edge_weight, Formation};
use crate::integrate::{check_dt, Clock, Integrator};

/// One edge of the formation graph seen from the agent that owns this side of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IncidentEdge {
    /// The neighbouring agent `j` (0-based index in the team).
    pub neighbour: usize,
    /// Desired distance `d_ij` (m, > 0) of eq (9); typically 0.1-2 m.
    pub distance: f64,
    /// Gain `delta_ij` (dimensionless, > 0) of eq (10); typically 1.
    pub gain: f64,
}

/// One robot's cooperative DMP over `n` DoFs (1 to 3), stepped from its own state and its
/// neighbours' positions (see the module docs).
#[derive(Debug, Clone)]
pub struct LocalAgent<S: Shape> {
    id: usize,
    n: usize,
    shape: S,
    tr: Transformation,
    exec: Execution,
    goal: Vec<f64>,
    start: Vec<f64>,
    edges: Vec<IncidentEdge>,
    kappa: Vec<f64>,
    eta: Vec<f64>,
    sync: f64,
    /// `[x | z | phase]`, each block `n` long.
    y: Vec<f64>,
    vel: Vec<f64>,
    acc: Vec<f64>,
    /// The coupling of the last step, from the state it started at (reported).
    c: Vec<f64>,
    /// The coupling at the current integration stage (planned mode, RK4).
    c_stage: Vec<f64>,
    extra: Vec<f64>,
    slow: Vec<f64>,
    /// Forcing at the current state, reused by the next step's first evaluation (as the team
    /// does); invalidated by every change of goal or phase.
    forcing: ForcingCache,
    integ: Integrator,
    held: bool,
    /// Time as the team keeps it: exact multiples of `dt` while `dt` stays the same.
    clock: Clock,
    steps: usize,
    held_steps: usize,
}

/// Writes agent `i`'s cooperation term (eq 10) into `out` (length `n`).
///
/// The sum runs over the edges in the formation's order and each term's weight is the team's
/// (`edge_weight`, shared with [`Formation::coupling_into`]; `x_i - x_j` is the exact negation of
/// the team's `x_lo - x_hi` when `i` is the higher index and the norm is sign-blind, so the sums
/// agree bit for bit). Coinciding agents contribute nothing, as there.
fn coupling_of(edges: &[IncidentEdge], own: &[f64], neighbours: &[f64], out: &mut [f64]) {
    let n = own.len();
    out.fill(0.0);
    for (slot, e) in edges.iter().enumerate() {
        let xj = &neighbours[slot * n..(slot + 1) * n];
        let mut u = [0.0; 3];
        for k in 0..n {
            u[k] = own[k] - xj[k];
        }
        let Some(w) = edge_weight(&u[..n], e.distance, e.gain) else {
            continue;
        };
        for k in 0..n {
            out[k] -= w * u[k];
        }
    }
}

/// An agent stage's coupling: from the stage's own position and the held neighbours (planned),
/// or the coupling `step` computed from the measurements, held.
struct EdgeCoupling<'a> {
    edges: &'a [IncidentEdge],
    neighbours: &'a [f64],
    /// The coupling `step` computed at the step's start: held over the step (measured mode), the
    /// first evaluation's (planned mode).
    held: &'a [f64],
    planned: bool,
    /// True until the first derivative evaluation, which is at the state the step starts from:
    /// there `held` is the coupling in the planned mode too (`step` computed it from that very
    /// state and the same neighbours: same inputs, same bits), so it is not computed again.
    at_start: bool,
}

impl StageCoupling for EdgeCoupling<'_> {
    #[inline]
    fn stage(&mut self, x: &[f64], c: &mut [f64]) {
        let at_start = std::mem::take(&mut self.at_start);
        if self.planned && !at_start {
            coupling_of(self.edges, x, self.neighbours, c);
        } else {
            c.copy_from_slice(self.held);
        }
    }
}

impl<S: Shape> LocalAgent<S> {
    /// Agent `id` running `dmp` (its shape, gains, start and goal) with the incident `edges`
    /// (`d_ij` in m, `delta_ij`), the cooperation weights and the execution settings (phase mode,
    /// tracking feedback, integration; taken from `exec`, not from the DMP, as in
    /// [`crate::team::Team::new`]). The agent starts at the DMP's start, at rest.
    ///
    /// Errors: `n_dims` outside 1..=3, an edge to the agent itself or a neighbour listed twice, a
    /// distance or gain that is not a finite value > 0, negative or non-finite weights, and
    /// `sync != 0` for a discrete DMP.
    pub fn new(
        id: usize,
        dmp: &Dmp<S>,
        edges: &[IncidentEdge],
        cooperation: Cooperation,
        exec: Execution,
    ) -> Result<Self> {
        cooperation.validate()?;
        exec.validate()?;
        let n = dmp.n_dims();
        if !(1..=3).contains(&n) {
            return Err(Error::invalid(
                "dmp",
                "a DMP with 1, 2 or 3 DoFs (a Cartesian workspace)",
                format!("n_dims = {n}"),
            ));
        }
        cooperation.check_sync_for::<S>("agent")?;
        for (slot, e) in edges.iter().enumerate() {
            if e.neighbour == id {
                return Err(Error::invalid(
                    format!("edges[{slot}].neighbour"),
                    format!("an agent other than this one ({id})"),
                    e.neighbour,
                ));
            }
            if let Some(first) = edges[..slot]
                .iter()
                .position(|f| f.neighbour == e.neighbour)
            {
                return Err(Error::invalid(
                    format!("edges[{slot}].neighbour"),
                    format!("each neighbour once (edges[{first}] already joins it)"),
                    e.neighbour,
                ));
            }
            check::positive(&format!("edges[{slot}].distance"), e.distance)?;
            check::positive_gain(&format!("edges[{slot}].gain"), e.gain)?;
        }
        let mut agent = LocalAgent {
            id,
            n,
            shape: dmp.shape().clone(),
            tr: *dmp.transformation(),
            exec,
            goal: dmp.goal().to_vec(),
            start: dmp.start().to_vec(),
            edges: edges.to_vec(),
            kappa: vec![cooperation.kappa; n],
            eta: vec![cooperation.eta; n],
            sync: cooperation.sync,
            y: vec![0.0; 3 * n],
            vel: vec![0.0; n],
            acc: vec![0.0; n],
            c: vec![0.0; n],
            c_stage: vec![0.0; n],
            extra: vec![0.0; n],
            slow: vec![0.0; n],
            forcing: ForcingCache::new(n),
            integ: Integrator::new(exec.step, 3 * n)?,
            held: false,
            clock: Clock::default(),
            steps: 0,
            held_steps: 0,
        };
        agent.reset(None, None)?;
        Ok(agent)
    }

    /// Agent `id` of `formation`: its incident edges are taken from the formation, in the
    /// formation's edge order (the order [`crate::team::Team`] sums them in). `dmp` must have the
    /// formation's `n`.
    pub fn from_formation(
        id: usize,
        dmp: &Dmp<S>,
        formation: &Formation,
        cooperation: Cooperation,
        exec: Execution,
    ) -> Result<Self> {
        if id >= formation.n_agents() {
            return Err(Error::invalid(
                "id",
                format!("an agent of the formation (0..{})", formation.n_agents()),
                id,
            ));
        }
        if dmp.n_dims() != formation.n_dims() {
            return Err(Error::invalid(
                "dmp",
                format!(
                    "n_dims = {} (the formation's dimension)",
                    formation.n_dims()
                ),
                format!("n_dims = {}", dmp.n_dims()),
            ));
        }
        let all = formation.edges();
        let edges: Vec<IncidentEdge> = formation
            .neighbours(id)
            .iter()
            .map(|nb| IncidentEdge {
                neighbour: nb.agent,
                distance: all[nb.edge].distance,
                gain: all[nb.edge].gain,
            })
            .collect();
        Self::new(id, dmp, &edges, cooperation, exec)
    }

    /// This agent's index in the team.
    pub fn id(&self) -> usize {
        self.id
    }

    /// DoFs n.
    pub fn n_dims(&self) -> usize {
        self.n
    }

    /// The incident edges, in the order neighbour positions are passed to [`LocalAgent::step`].
    pub fn edges(&self) -> &[IncidentEdge] {
        &self.edges
    }

    /// The neighbours' indices, in the order of [`LocalAgent::edges`].
    pub fn neighbours(&self) -> impl ExactSizeIterator<Item = usize> + '_ {
        self.edges.iter().map(|e| e.neighbour)
    }

    /// Transformation gains and tau.
    pub fn transformation(&self) -> &Transformation {
        &self.tr
    }

    /// Execution settings (phase mode, feedback, integration).
    pub fn execution(&self) -> &Execution {
        &self.exec
    }

    /// Restarts at `start` (length n, m; default: the DMP's start) towards `goal` (default:
    /// unchanged), at rest, phase at its initial value, time 0, not held. Both finite and within
    /// [`crate::integrate::MAX_STATE`], as for the team.
    pub fn reset(&mut self, start: Option<&[f64]>, goal: Option<&[f64]>) -> Result<()> {
        let n = self.n;
        if let Some(s) = start {
            check::state_vector("start", s, n)?;
        }
        if let Some(g) = goal {
            check::state_vector("goal", g, n)?;
        }
        if let Some(s) = start {
            self.start.copy_from_slice(s);
        }
        if let Some(g) = goal {
            self.goal.copy_from_slice(g);
        }
        self.shape.on_reset(&self.start);
        self.y[..n].copy_from_slice(&self.start);
        self.y[n..2 * n].fill(0.0);
        self.y[2 * n..].fill(self.shape.initial_phase());
        self.c.fill(0.0);
        self.held = false;
        self.clock = Clock::default();
        self.steps = 0;
        self.held_steps = 0;
        self.refresh_outputs(None);
        Ok(())
    }

    /// Start of the current movement (m).
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// Goal `g` (m).
    pub fn goal(&self) -> &[f64] {
        &self.goal
    }

    /// Changes the goal mid-run (length n, finite, within [`crate::integrate::MAX_STATE`]).
    pub fn set_goal(&mut self, goal: &[f64]) -> Result<()> {
        check::state_vector("goal", goal, self.n)?;
        self.goal.copy_from_slice(goal);
        self.forcing.invalidate();
        Ok(())
    }

    /// Per-DoF `kappa` of eq (16), dimensionless.
    pub fn kappa(&self) -> &[f64] {
        &self.kappa
    }

    /// Sets `kappa` per DoF (length n, each finite and >= 0).
    pub fn set_kappa(&mut self, kappa: &[f64]) -> Result<()> {
        check::gains("kappa", kappa, self.n)?;
        self.kappa.copy_from_slice(kappa);
        Ok(())
    }

    /// Per-DoF `eta` of eq (17), 1/m^2.
    pub fn eta(&self) -> &[f64] {
        &self.eta
    }

    /// Sets `eta` per DoF (length n, each finite and >= 0).
    pub fn set_eta(&mut self, eta: &[f64]) -> Result<()> {
        check::gains("eta", eta, self.n)?;
        self.eta.copy_from_slice(eta);
        Ok(())
    }

    /// The phase synchronisation gain `rho` (rad/(m^2 s); periodic agents).
    pub fn sync(&self) -> f64 {
        self.sync
    }

    /// Desired position `x` (m).
    pub fn position(&self) -> &[f64] {
        &self.y[..self.n]
    }

    /// Scaled velocity `z` (m).
    pub fn z(&self) -> &[f64] {
        &self.y[self.n..2 * self.n]
    }

    /// Phase of every DoF (`s_k` or `phi_k`).
    pub fn phase(&self) -> &[f64] {
        &self.y[2 * self.n..]
    }

    /// Sets the phases (length n, finite, within [`crate::integrate::MAX_STATE`]), e.g. to start a
    /// periodic agent out of phase.
    pub fn set_phase(&mut self, phase: &[f64]) -> Result<()> {
        check::state_vector("phase", phase, self.n)?;
        self.y[2 * self.n..].copy_from_slice(phase);
        self.forcing.invalidate();
        Ok(())
    }

    /// The full state `[x | z | phase]`.
    pub fn state(&self) -> &[f64] {
        &self.y
    }

    /// Commanded velocity (m/s) after the last step: `(z + kappa c [+ alpha_err e]) / tau` at the
    /// new state with the step's coupling; 0 while held.
    pub fn velocity(&self) -> &[f64] {
        &self.vel
    }

    /// Acceleration `z' / tau` (m/s^2) of the transformation system at the current state; 0 while
    /// held.
    pub fn acceleration(&self) -> &[f64] {
        &self.acc
    }

    /// The cooperation term `c_i` (m, eq 10) of the last step, computed from the state the step
    /// started at and the neighbour positions given to it (0 after a reset).
    pub fn coupling(&self) -> &[f64] {
        &self.c
    }

    /// True while held (see the module docs).
    pub fn is_held(&self) -> bool {
        self.held
    }

    /// Stops the agent where it is: position and phase frozen, `z` set to 0 (the DMP at rest),
    /// commanded velocity and acceleration 0, until [`LocalAgent::resume`]. Holding while held
    /// changes nothing.
    pub fn hold(&mut self) {
        if self.held {
            return;
        }
        self.held = true;
        let n = self.n;
        self.y[n..2 * n].fill(0.0);
        self.vel.fill(0.0);
        self.acc.fill(0.0);
    }

    /// Ends a hold: the next step integrates again, from rest at the held position and phase.
    pub fn resume(&mut self) {
        if self.held {
            self.held = false;
            self.refresh_outputs(None);
        }
    }

    /// Time since the last reset (s), held steps included.
    pub fn time(&self) -> f64 {
        self.clock.time()
    }

    /// Steps since the last reset, held steps included.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Steps taken while held since the last reset.
    pub fn held_steps(&self) -> usize {
        self.held_steps
    }

    /// Advances by `dt` (s) with the neighbours' latest positions `neighbours` (flat, `n` values
    /// per neighbour in the order of [`LocalAgent::neighbours`], m) and, in the measured mode, the
    /// agent's own measured position `own_measured` (length n, m; see the module docs).
    ///
    /// Errors: `dt` not finite and > 0, a wrong length or a non-finite value in either slice (the
    /// message names the neighbour slot, its agent and the DoF), an own measurement beyond
    /// [`crate::integrate::MAX_STATE`], and, as for the team, a state that left `MAX_STATE` or a
    /// velocity, acceleration or coupling that is not finite ([`Error::Divergence`]).
    pub fn step(
        &mut self,
        dt: f64,
        own_measured: Option<&[f64]>,
        neighbours: &[f64],
    ) -> Result<()> {
        check_dt(dt)?;
        let n = self.n;
        if neighbours.len() != self.edges.len() * n {
            return Err(Error::invalid(
                "neighbours",
                format!(
                    "{} values ({} neighbours x {n} DoFs)",
                    self.edges.len() * n,
                    self.edges.len()
                ),
                format!("{} values", neighbours.len()),
            ));
        }
        if let Some(idx) = neighbours.iter().position(|v| !v.is_finite()) {
            let slot = idx / n;
            return Err(Error::invalid(
                format!("neighbours[{slot}][{}]", idx % n),
                format!(
                    "a finite position (m) of neighbour {}",
                    self.edges[slot].neighbour
                ),
                neighbours[idx],
            ));
        }
        if let Some(m) = own_measured {
            check::state_vector("own_measured", m, n)?;
        }
        let own = own_measured.unwrap_or(&self.y[..n]);
        coupling_of(&self.edges, own, neighbours, &mut self.c);
        self.steps += 1;
        self.clock.tick(dt);
        if self.held {
            self.held_steps += 1;
            return Ok(());
        }
        let (mut ode, integ, y, forcing, _) = self.parts(own_measured, neighbours);
        ode.first_forcing = forcing.first();
        integ.step(&mut ode, y, dt);
        self.refresh_outputs(own_measured);
        // The team's check, for this agent's DoFs.
        check::divergence(
            self.steps, n, self.id, &self.y, &self.vel, &self.acc, &self.c,
        )
    }

    /// The agent's equations as one [`crate::integrate::OdeSystem`] (the cooperative law for
    /// this agent, `c` from its incident edges: held from `self.c` at the first evaluation and in
    /// the measured mode, from the stage's position and the held `neighbours` otherwise), with the
    /// integrator, the state it steps, the forcing cache and the output buffers.
    #[allow(clippy::type_complexity)]
    fn parts<'a>(
        &'a mut self,
        measured: Option<&'a [f64]>,
        neighbours: &'a [f64],
    ) -> (
        LawOde<'a, S, EdgeCoupling<'a>>,
        &'a mut Integrator,
        &'a mut [f64],
        &'a mut ForcingCache,
        [&'a mut [f64]; 2],
    ) {
        let ode = LawOde {
            n: self.n,
            shapes: std::slice::from_ref(&self.shape),
            trs: std::slice::from_ref(&self.tr),
            goal: &self.goal,
            kappa: &self.kappa,
            eta: &self.eta,
            bias: None,
            load: None,
            common: Common {
                exec: &self.exec,
                scale: 1.0,
                sync: self.sync,
            },
            measured,
            coupling: EdgeCoupling {
                edges: &self.edges,
                neighbours,
                held: &self.c,
                planned: measured.is_none(),
                at_start: true,
            },
            c: &mut self.c_stage,
            extra: &mut self.extra,
            slow: &mut self.slow,
            first_forcing: None,
        };
        let outputs = [&mut self.vel[..], &mut self.acc[..]];
        (
            ode,
            &mut self.integ,
            &mut self.y,
            &mut self.forcing,
            outputs,
        )
    }

    /// Velocity, acceleration and the forcing cache at the current state, with the last step's
    /// coupling held (the slowing is recomputed too; only the next step's stages read it, after
    /// writing their own).
    fn refresh_outputs(&mut self, measured: Option<&[f64]>) {
        let (mut ode, _, y, forcing, [vel, acc]) = self.parts(measured, &[]);
        ode.outputs(y, forcing.store(), vel, acc);
    }

    /// The agent's derivative (`dy`, and the position part alone in `dpos`) at any state `y`
    /// for the neighbours' positions `neighbours` (tests: the promise that it is the team's).
    #[cfg(test)]
    pub(crate) fn derivative_at(
        &mut self,
        y: &[f64],
        own_measured: Option<&[f64]>,
        neighbours: &[f64],
        dy: &mut [f64],
        dpos: &mut [f64],
    ) {
        use crate::integrate::OdeSystem;
        let own = own_measured.unwrap_or(&y[..self.n]);
        coupling_of(&self.edges, own, neighbours, &mut self.c);
        let (mut ode, ..) = self.parts(own_measured, neighbours);
        ode.derivative(y, dy);
        ode.position_derivative(y, dpos);
    }
}

// Live state for saving (io)
impl<S: Shape> LocalAgent<S> {
    /// The agent's DMP as it stands: shape, transformation, start, goal, state `[x | z | phase]`,
    /// clock, step count and the extra velocity term of its outputs, with the agent's execution.
    pub(crate) fn member(&self) -> Result<Dmp<S>> {
        Dmp::from_live(
            self.tr,
            self.exec,
            self.shape.clone(),
            &self.start,
            &self.goal,
            crate::dmp::LiveState {
                y: &self.y,
                clock: self.clock,
                steps: self.steps,
                extra: &self.extra,
            },
        )
    }

    /// Puts back a saved state: `[x | z | phase]`, clock, step counts, hold flag, and the coupling
    /// and extra velocity term of the outputs. Outputs (0 while held) and the forcing cache are
    /// recomputed from them. Values are the caller's to check.
    pub(crate) fn restore_live(
        &mut self,
        y: &[f64],
        clock: Clock,
        steps: usize,
        held: bool,
        held_steps: usize,
        c: &[f64],
        extra: &[f64],
    ) {
        self.y.copy_from_slice(y);
        self.clock = clock;
        self.steps = steps;
        self.held = held;
        self.held_steps = held_steps;
        self.c.copy_from_slice(c);
        self.extra.copy_from_slice(extra);
        self.outputs_from_extra();
    }

    /// Outputs (0 while held) and the forcing cache at the current state for the extra velocity
    /// term already in `extra`.
    fn outputs_from_extra(&mut self) {
        let n = self.n;
        let (x, rest) = self.y.split_at(n);
        let (z, ph) = rest.split_at(n);
        crate::cooperative::outputs_with_extra(
            &self.shape,
            &self.tr,
            &self.goal,
            [x, z, ph],
            &self.extra,
            self.forcing.store(),
            &mut self.vel,
            &mut self.acc,
        );
        if self.held {
            self.vel.fill(0.0);
            self.acc.fill(0.0);
        }
    }

    /// Agent `id` of `team` as it stands: its DMP (shape, tau, start, goal, state, clock), its
    /// edges of the team's formation, its per-DoF kappa and eta, the team's sync and execution,
    /// and the coupling of the team's current outputs. Stepped in lockstep with the other
    /// agents so made, it reproduces the team as the module docs say (the team's cooperation
    /// switch is not part of an agent: a team switched off or ramping is refused).
    pub fn from_team(team: &crate::team::Team<S>, id: usize) -> Result<Self> {
        if id >= team.n_agents() {
            return Err(Error::invalid(
                "id",
                format!("an agent of the team (0..{})", team.n_agents()),
                id,
            ));
        }
        let (scale, target, _) = team.switch();
        if scale != 1.0 || target != 1.0 {
            return Err(Error::invalid(
                "team",
                "a team with cooperation fully on (agents have no cooperation switch)",
                format!("cooperation scale {scale} heading to {target}"),
            ));
        }
        let dmp = team.member(id)?;
        let cooperation = Cooperation {
            kappa: 0.0,
            eta: 0.0,
            sync: team.sync(),
        };
        let mut agent =
            Self::from_formation(id, &dmp, team.formation(), cooperation, *team.execution())?;
        let r = id * agent.n..(id + 1) * agent.n;
        agent.set_kappa(&team.kappa()[r.clone()])?;
        agent.set_eta(&team.eta()[r.clone()])?;
        agent.restore_live(
            dmp.state(),
            dmp.clock(),
            dmp.step_count(),
            false,
            0,
            &team.coupling()[r],
            dmp.extra(),
        );
        Ok(agent)
    }
}

// Time scale
impl<S: Shape> LocalAgent<S> {
    /// Plays the rest of the agent's movement `factor` times slower (`factor > 1`) or faster
    /// (`< 1`): tau is multiplied by `factor` and the phase synchronisation gain rho divided by
    /// it, as [`crate::team::Team::scale_time`] does for a whole team (N agents scaled by one
    /// factor still reproduce the scaled team). Outputs are recomputed; the state, the elapsed
    /// time and the hold are kept.
    pub fn scale_time(&mut self, factor: f64) -> Result<()> {
        check::positive("factor", factor)?;
        let tau = check::positive("tau times factor", self.tr.tau * factor)?;
        self.tr.tau = tau;
        self.sync /= factor;
        self.outputs_from_extra();
        Ok(())
    }
}
