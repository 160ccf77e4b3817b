//! The cooperative team: N agents x n DoFs of DMPs coupled by the formation term (eqs 15-17).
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
//! ## Where the coupling comes from
//!
//! - [`CouplingSource`] *planned*: `c` from the DMP states `x` (re-evaluated at every RK4 stage).
//!   The team is then a closed system of DMPs, as in the paper's equilibrium analysis (eqs 18-20).
//! - *measured*: `c` from measured robot positions passed to [`Team::step`], held over the step.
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
//!
//! ## Switching cooperation
//!
//! [`Team::set_cooperation`] scales kappa, eta and rho by a factor that moves to 0 or 1, at once or
//! linearly over a ramp. The commanded position is the integrated state, so it never jumps; with a
//! ramp the commanded velocity does not jump either.

use crate::dmp::check_record_size;
use crate::dmp::{
    agent_derivative, agent_inputs, agent_outputs, phase_sync, Dmp, Execution, Shape,
    Transformation,
};
use crate::error::{check, Error, Result};
use crate::formation::Formation;
use crate::integrate::{check_dt, first_out_of_bounds, Clock, Integrator, OdeSystem};

/// Cooperation weights of eqs (16)-(17), the same for every agent and DoF (Table I); per-DoF
/// values can be set with [`Team::set_kappa`] and [`Team::set_eta`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cooperation {
    /// `kappa` (eq 16), dimensionless, >= 0: how strongly the coupling moves the DMP state. Paper:
    /// 10 (discrete), 1 (periodic).
    pub kappa: f64,
    /// `eta` (eq 17), 1/m^2, >= 0: how strongly a formation error slows the phase. Paper: 10
    /// (discrete), 1 (periodic).
    pub eta: f64,
    /// `rho`, rad/(m^2 s), >= 0: phase synchronisation of periodic agents (extension, see the
    /// module docs); 0 for discrete teams and for the paper's equations.
    pub sync: f64,
}

impl Cooperation {
    /// Table I, discrete movements: kappa = eta = 10.
    pub fn paper_discrete() -> Self {
        Cooperation {
            kappa: 10.0,
            eta: 10.0,
            sync: 0.0,
        }
    }

    /// Table I, periodic movements: kappa = eta = 1.
    pub fn paper_periodic() -> Self {
        Cooperation {
            kappa: 1.0,
            eta: 1.0,
            sync: 0.0,
        }
    }

    /// No cooperation (Table I, "without cooperation").
    pub fn off() -> Self {
        Cooperation {
            kappa: 0.0,
            eta: 0.0,
            sync: 0.0,
        }
    }

    /// Every weight finite and >= 0.
    pub(crate) fn validate(&self) -> Result<()> {
        check::non_negative("kappa", self.kappa)?;
        check::non_negative("eta", self.eta)?;
        check::non_negative("sync", self.sync)?;
        Ok(())
    }

    /// `sync` is 0 unless the DMPs are periodic; `noun` ("team", "agent") names what is built in
    /// the message.
    pub(crate) fn check_sync_for<S: Shape>(&self, noun: &str) -> Result<()> {
        if !S::PERIODIC && self.sync != 0.0 {
            return Err(Error::invalid(
                "sync",
                format!("0 for a discrete {noun} (phase synchronisation is for periodic DMPs)"),
                self.sync,
            ));
        }
        Ok(())
    }
}

/// The first sign of a divergence after a step, as the team and [`crate::agent::LocalAgent`] check
/// it: the state `y = [x | z | phase]` (blocks as long as `vel`) within [`MAX_STATE`], and the
/// outputs (velocities, accelerations, coupling) finite, since huge gains can overflow them while
/// the state is still bounded. One comparison per value. Returns the block's name, the index
/// within it and the value.
///
/// [`MAX_STATE`]: crate::integrate::MAX_STATE
pub(crate) fn first_divergence(
    y: &[f64],
    vel: &[f64],
    acc: &[f64],
    c: &[f64],
) -> Option<(&'static str, usize, f64)> {
    let len = vel.len();
    let finite = |name: &'static str, v: &[f64]| {
        let m = v.iter().position(|x| !x.is_finite())?;
        Some((name, m, v[m]))
    };
    first_out_of_bounds(y)
        .map(|idx| (["x", "z", "phase"][idx / len], idx % len, y[idx]))
        .or_else(|| finite("v", vel))
        .or_else(|| finite("a", acc))
        .or_else(|| finite("c", c))
}

/// Where the coupling term of a step comes from (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CouplingSource {
    /// From the DMP states.
    Planned,
    /// From measured positions given to the step.
    Measured,
}

/// One recorded rollout of a team: rows of `N * n` values, agent-major.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TeamRollout {
    /// Agents N.
    pub n_agents: usize,
    /// DoFs per agent n.
    pub n_dims: usize,
    /// Time of each row (s).
    pub t: Vec<f64>,
    /// Desired positions (m), `T x N n`.
    pub x: Vec<f64>,
    /// Desired velocities (m/s).
    pub v: Vec<f64>,
    /// Accelerations of the transformation systems (m/s^2).
    pub a: Vec<f64>,
    /// Phases.
    pub phase: Vec<f64>,
    /// Cooperation terms `c` (m).
    pub coupling: Vec<f64>,
}

impl TeamRollout {
    /// An empty record with room for `rows` rows.
    pub fn with_capacity(n_agents: usize, n_dims: usize, rows: usize) -> Self {
        let m = n_agents * n_dims * rows;
        TeamRollout {
            n_agents,
            n_dims,
            t: Vec::with_capacity(rows),
            x: Vec::with_capacity(m),
            v: Vec::with_capacity(m),
            a: Vec::with_capacity(m),
            phase: Vec::with_capacity(m),
            coupling: Vec::with_capacity(m),
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// N agents x n DoFs of cooperative DMPs of one kind (discrete or periodic).
#[derive(Debug, Clone)]
pub struct Team<S: Shape> {
    n_agents: usize,
    n_dims: usize,
    shapes: Vec<S>,
    trs: Vec<Transformation>,
    exec: Execution,
    formation: Formation,
    kappa: Vec<f64>,
    eta: Vec<f64>,
    sync: f64,
    /// Cooperation scale in [0, 1] and where it is heading, and its rate (1/s; infinite = jump).
    scale: f64,
    scale_target: f64,
    scale_rate: f64,
    goal: Vec<f64>,
    start: Vec<f64>,
    /// `[x | z | phase]`, each block `N n` long, agent-major.
    y: Vec<f64>,
    vel: Vec<f64>,
    acc: Vec<f64>,
    c: Vec<f64>,
    extra: Vec<f64>,
    slow: Vec<f64>,
    /// Forcing at the current state, reused by the next step's first evaluation (exact: same
    /// inputs, same bits); refreshed by every mutation through `refresh_outputs`.
    forcing: Vec<f64>,
    integ: Integrator,
    clock: Clock,
    steps: usize,
}

struct TeamOde<'a, S: Shape> {
    n: usize,
    shapes: &'a [S],
    trs: &'a [Transformation],
    exec: &'a Execution,
    formation: &'a Formation,
    goal: &'a [f64],
    kappa: &'a [f64],
    eta: &'a [f64],
    sync: f64,
    scale: f64,
    measured: Option<&'a [f64]>,
    c: &'a mut [f64],
    extra: &'a mut [f64],
    slow: &'a mut [f64],
    /// Forcing at the state the step starts from; used by the first derivative evaluation only.
    first_forcing: Option<&'a [f64]>,
}

impl<S: Shape> TeamOde<'_, S> {
    /// Coupling (planned: from `x`; measured: already in `c`), extra velocity and slowing.
    fn inputs(&mut self, x: &[f64]) {
        if self.measured.is_none() {
            // Lengths are the formation's by construction, so this cannot fail.
            let _ = self.formation.coupling_into(x, self.c);
        }
        let n = self.n;
        for i in 0..self.shapes.len() {
            let r = i * n..(i + 1) * n;
            agent_inputs(
                self.exec,
                self.scale,
                &self.kappa[r.clone()],
                &self.eta[r.clone()],
                &self.c[r.clone()],
                &x[r.clone()],
                self.measured.map(|m| &m[r.clone()]),
                &mut self.extra[r.clone()],
                &mut self.slow[r],
            );
        }
    }
}

impl<S: Shape> OdeSystem for TeamOde<'_, S> {
    fn n_positions(&self) -> usize {
        self.goal.len()
    }

    fn derivative(&mut self, y: &[f64], dy: &mut [f64]) {
        let len = self.goal.len();
        let n = self.n;
        self.inputs(&y[..len]);
        let (x, rest) = y.split_at(len);
        let (z, ph) = rest.split_at(len);
        let (dx, drest) = dy.split_at_mut(len);
        let (dz, dph) = drest.split_at_mut(len);
        let cached = self.first_forcing.take();
        for (i, shape) in self.shapes.iter().enumerate() {
            let r = i * n..(i + 1) * n;
            agent_derivative(
                shape,
                &self.trs[i],
                &self.goal[r.clone()],
                &x[r.clone()],
                &z[r.clone()],
                &ph[r.clone()],
                &self.extra[r.clone()],
                &self.slow[r.clone()],
                cached.map(|f| &f[r.clone()]),
                &mut dx[r.clone()],
                &mut dz[r.clone()],
                &mut dph[r.clone()],
            );
        }
        if S::PERIODIC && self.sync > 0.0 {
            let rho = self.scale * self.sync;
            for i in 0..self.shapes.len() {
                let r = i * n..(i + 1) * n;
                let (c, zi) = (&self.c[r.clone()], &z[r.clone()]);
                phase_sync(self.exec.phase_mode, rho, c, zi, &mut dph[r]);
            }
        }
    }

    fn position_derivative(&mut self, y: &[f64], dpos: &mut [f64]) {
        // Only z changed since `derivative`; extra depends on x (and measurements) alone.
        let len = self.goal.len();
        let n = self.n;
        for m in 0..len {
            dpos[m] = (y[len + m] + self.extra[m]) / self.trs[m / n].tau;
        }
    }
}

impl<S: Shape> Team<S> {
    /// A team from one DMP per agent (each learned on its own, all with the formation's `n`
    /// DoFs), the formation graph and the cooperation weights. Every agent starts at its DMP's
    /// start with its DMP's goal; phase mode, feedback and integration are taken from `exec`.
    pub fn new(
        dmps: &[Dmp<S>],
        formation: Formation,
        cooperation: Cooperation,
        exec: Execution,
    ) -> Result<Self> {
        cooperation.validate()?;
        exec.validate()?;
        let n_agents = formation.n_agents();
        let n = formation.n_dims();
        if dmps.len() != n_agents {
            return Err(Error::invalid(
                "dmps",
                format!("one DMP per agent of the formation ({n_agents})"),
                format!("{} DMPs", dmps.len()),
            ));
        }
        for (i, d) in dmps.iter().enumerate() {
            if d.n_dims() != n {
                return Err(Error::invalid(
                    format!("dmps[{i}]"),
                    format!("n_dims = {n} (the formation's dimension)"),
                    format!("n_dims = {}", d.n_dims()),
                ));
            }
        }
        cooperation.check_sync_for::<S>("team")?;
        let len = n_agents * n;
        let goal: Vec<f64> = dmps.iter().flat_map(|d| d.goal().to_vec()).collect();
        let start: Vec<f64> = dmps.iter().flat_map(|d| d.start().to_vec()).collect();
        let mut team = Team {
            n_agents,
            n_dims: n,
            shapes: dmps.iter().map(|d| d.shape().clone()).collect(),
            trs: dmps.iter().map(|d| *d.transformation()).collect(),
            exec,
            formation,
            kappa: vec![cooperation.kappa; len],
            eta: vec![cooperation.eta; len],
            sync: cooperation.sync,
            scale: 1.0,
            scale_target: 1.0,
            scale_rate: f64::INFINITY,
            goal,
            start,
            y: vec![0.0; 3 * len],
            vel: vec![0.0; len],
            acc: vec![0.0; len],
            c: vec![0.0; len],
            extra: vec![0.0; len],
            slow: vec![0.0; len],
            forcing: vec![0.0; len],
            integ: Integrator::new(exec.step, 3 * len)?,
            clock: Clock::default(),
            steps: 0,
        };
        team.reset(None, None)?;
        Ok(team)
    }

    /// Agents N.
    pub fn n_agents(&self) -> usize {
        self.n_agents
    }

    /// DoFs per agent n.
    pub fn n_dims(&self) -> usize {
        self.n_dims
    }

    /// The formation graph.
    pub fn formation(&self) -> &Formation {
        &self.formation
    }

    /// Execution settings (phase mode, feedback, integration).
    pub fn execution(&self) -> &Execution {
        &self.exec
    }

    /// Restarts every agent at `starts` (flat `N n`, default: the DMPs' starts) towards `goals`
    /// (default: unchanged), at rest, phases at their initial value, time 0.
    pub fn reset(&mut self, starts: Option<&[f64]>, goals: Option<&[f64]>) -> Result<()> {
        let len = self.goal.len();
        if let Some(s) = starts {
            check::state_vector("starts", s, len)?;
        }
        if let Some(g) = goals {
            check::state_vector("goals", g, len)?;
        }
        if let Some(s) = starts {
            self.start.copy_from_slice(s);
        }
        if let Some(g) = goals {
            self.goal.copy_from_slice(g);
        }
        let n = self.n_dims;
        for (i, shape) in self.shapes.iter_mut().enumerate() {
            shape.on_reset(&self.start[i * n..(i + 1) * n]);
        }
        let phase0 = self.shapes.first().map_or(0.0, |s| s.initial_phase());
        self.y[..len].copy_from_slice(&self.start);
        self.y[len..2 * len].fill(0.0);
        self.y[2 * len..].fill(phase0);
        self.clock = Clock::default();
        self.steps = 0;
        self.scale = self.scale_target;
        let _ = self.formation.coupling_into(&self.start, &mut self.c);
        self.refresh_outputs(None);
        Ok(())
    }

    /// Goals (m), flat `N n`.
    pub fn goals(&self) -> &[f64] {
        &self.goal
    }

    /// Changes the goals mid-run (flat `N n`).
    pub fn set_goals(&mut self, goals: &[f64]) -> Result<()> {
        check::state_vector("goals", goals, self.goal.len())?;
        self.goal.copy_from_slice(goals);
        self.refresh_outputs(None);
        Ok(())
    }

    /// Per-DoF kappa (flat `N n`, >= 0) of eq (16).
    pub fn kappa(&self) -> &[f64] {
        &self.kappa
    }

    /// Sets kappa per DoF (flat `N n`, each finite and >= 0).
    pub fn set_kappa(&mut self, kappa: &[f64]) -> Result<()> {
        check::gains("kappa", kappa, self.goal.len())?;
        self.kappa.copy_from_slice(kappa);
        Ok(())
    }

    /// Per-DoF eta (flat `N n`, >= 0, 1/m^2) of eq (17).
    pub fn eta(&self) -> &[f64] {
        &self.eta
    }

    /// Sets eta per DoF (flat `N n`, each finite and >= 0).
    pub fn set_eta(&mut self, eta: &[f64]) -> Result<()> {
        check::gains("eta", eta, self.goal.len())?;
        self.eta.copy_from_slice(eta);
        Ok(())
    }

    /// The phase synchronisation gain rho (periodic teams).
    pub fn sync(&self) -> f64 {
        self.sync
    }

    /// Switches cooperation on (kappa, eta, rho at their set values) or off (all scaled to 0),
    /// at once (`ramp = 0`) or linearly over `ramp` seconds. The commanded position never jumps.
    pub fn set_cooperation(&mut self, on: bool, ramp: f64) -> Result<()> {
        check::non_negative("ramp", ramp)?;
        self.scale_target = if on { 1.0 } else { 0.0 };
        if ramp == 0.0 {
            self.scale = self.scale_target;
            self.scale_rate = f64::INFINITY;
        } else {
            self.scale_rate = 1.0 / ramp;
        }
        Ok(())
    }

    /// The current cooperation scale in [0, 1] (1 = fully on).
    pub fn cooperation(&self) -> f64 {
        self.scale
    }

    /// Desired positions x (m), flat `N n`.
    pub fn positions(&self) -> &[f64] {
        &self.y[..self.goal.len()]
    }

    /// Desired velocities `(z + kappa c + ...) / tau` (m/s), flat `N n`.
    pub fn velocities(&self) -> &[f64] {
        &self.vel
    }

    /// Accelerations `z' / tau` of the transformation systems (m/s^2), flat `N n`.
    pub fn accelerations(&self) -> &[f64] {
        &self.acc
    }

    /// Phases, flat `N n`.
    pub fn phases(&self) -> &[f64] {
        &self.y[2 * self.goal.len()..]
    }

    /// Sets the phases (flat `N n`, finite), e.g. to start periodic agents out of phase.
    pub fn set_phases(&mut self, phases: &[f64]) -> Result<()> {
        let len = self.goal.len();
        check::state_vector("phases", phases, len)?;
        self.y[2 * len..].copy_from_slice(phases);
        self.refresh_outputs(None);
        Ok(())
    }

    /// The cooperation term `c` of the last step (m), flat `N n` (eq 10), unscaled.
    pub fn coupling(&self) -> &[f64] {
        &self.c
    }

    /// Time since the last reset (s).
    pub fn time(&self) -> f64 {
        self.clock.time()
    }

    /// Steps since the last reset.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Advances the whole team by `dt` (s). With `measured` (flat `N n`, m) the coupling comes from
    /// those positions (and the tracking feedback of eqs 13-14 acts if its gains are set); without
    /// it, from the DMP states.
    pub fn step(&mut self, dt: f64, measured: Option<&[f64]>) -> Result<()> {
        check_dt(dt)?;
        if let Some(m) = measured {
            self.formation.check_positions("measured", m)?;
        }
        self.step_unchecked(dt, measured)
    }

    fn step_unchecked(&mut self, dt: f64, measured: Option<&[f64]>) -> Result<()> {
        if let Some(m) = measured {
            let _ = self.formation.coupling_into(m, &mut self.c);
        }
        let (mut ode, integ, y) = self.split(measured, true);
        integ.step(&mut ode, y, dt);
        self.steps += 1;
        self.clock.tick(dt);
        if self.scale != self.scale_target {
            let delta = self.scale_rate * dt;
            self.scale = if self.scale < self.scale_target {
                (self.scale + delta).min(self.scale_target)
            } else {
                (self.scale - delta).max(self.scale_target)
            };
        }
        self.refresh_outputs(measured);
        self.check_state()
    }

    /// A divergence (at the current step count) where the state has left [`MAX_STATE`] or an
    /// output (velocity, acceleration, coupling) is not finite.
    fn check_state(&self) -> Result<()> {
        if let Some((what, m, value)) = first_divergence(&self.y, &self.vel, &self.acc, &self.c) {
            return Err(Error::Divergence {
                step: self.steps,
                agent: m / self.n_dims,
                what: format!("{what}[{}]", m % self.n_dims),
                value,
            });
        }
        Ok(())
    }

    /// The team's equations as an [`OdeSystem`] over the current gains and inputs, with the
    /// integrator and the state it steps; `cached` lets the first evaluation reuse the forcing of
    /// the current state (exact: same inputs, same bits).
    fn split<'a>(
        &'a mut self,
        measured: Option<&'a [f64]>,
        cached: bool,
    ) -> (TeamOde<'a, S>, &'a mut Integrator, &'a mut [f64]) {
        let ode = TeamOde {
            n: self.n_dims,
            shapes: &self.shapes,
            trs: &self.trs,
            exec: &self.exec,
            formation: &self.formation,
            goal: &self.goal,
            kappa: &self.kappa,
            eta: &self.eta,
            sync: self.sync,
            scale: self.scale,
            measured,
            c: &mut self.c,
            extra: &mut self.extra,
            slow: &mut self.slow,
            first_forcing: cached.then_some(&self.forcing[..]),
        };
        (ode, &mut self.integ, &mut self.y)
    }

    /// Outputs at the current state: coupling (planned) or held (measured), velocity with the
    /// extra term, acceleration of the transformation system.
    fn refresh_outputs(&mut self, measured: Option<&[f64]>) {
        let len = self.goal.len();
        let (mut ode, _, y) = self.split(measured, false);
        ode.inputs(&y[..len]);
        let n = self.n_dims;
        let (x, rest) = self.y.split_at(len);
        let (z, ph) = rest.split_at(len);
        for (i, shape) in self.shapes.iter().enumerate() {
            let r = i * n..(i + 1) * n;
            agent_outputs(
                shape,
                &self.trs[i],
                &self.goal[r.clone()],
                &x[r.clone()],
                &z[r.clone()],
                &ph[r.clone()],
                &self.extra[r.clone()],
                &mut self.forcing[r.clone()],
                &mut self.vel[r.clone()],
                &mut self.acc[r],
            );
        }
    }

    /// Runs `n_steps` steps of `dt` with the coupling from the DMP states, recording every row
    /// (`n_steps + 1`, the current state first).
    /// The record is bounded by [`crate::dmp::MAX_RECORD_VALUES`] (an error before any step).
    pub fn rollout(&mut self, dt: f64, n_steps: usize) -> Result<TeamRollout> {
        check_dt(dt)?;
        let rows = check_record_size(n_steps, self.record_width())?;
        let mut out = TeamRollout::with_capacity(self.n_agents, self.n_dims, rows);
        self.rollout_into(dt, n_steps, &mut out)?;
        Ok(out)
    }

    /// Like [`Team::rollout`], appending to `out`; on a divergence `out` keeps every row up to
    /// the last finite state.
    pub fn rollout_into(&mut self, dt: f64, n_steps: usize, out: &mut TeamRollout) -> Result<()> {
        check_dt(dt)?;
        self.check_state()?;
        self.record(out);
        for _ in 0..n_steps {
            self.step_unchecked(dt, None)?;
            self.record(out);
        }
        Ok(())
    }

    /// Runs one step per row of `measured` (`T x N n`, m), the coupling from those positions.
    pub fn rollout_measured(&mut self, dt: f64, measured: &[f64]) -> Result<TeamRollout> {
        let mut out = TeamRollout::default();
        self.rollout_measured_into(dt, measured, &mut out)?;
        Ok(out)
    }

    /// Like [`Team::rollout_measured`], appending to `out` (reserved here); on a divergence
    /// `out` keeps every row up to the last finite state.
    pub fn rollout_measured_into(
        &mut self,
        dt: f64,
        measured: &[f64],
        out: &mut TeamRollout,
    ) -> Result<()> {
        check_dt(dt)?;
        let len = self.goal.len();
        if measured.len() % len != 0 {
            return Err(Error::invalid(
                "measured",
                format!("rows of N n = {len} values"),
                format!("{} values", measured.len()),
            ));
        }
        check::all_bounded("measured", measured)?;
        let rows = measured.len() / len;
        check_record_size(rows, self.record_width())?;
        out.n_agents = self.n_agents;
        out.n_dims = self.n_dims;
        out.t.reserve(rows + 1);
        for v in [
            &mut out.x,
            &mut out.v,
            &mut out.a,
            &mut out.phase,
            &mut out.coupling,
        ] {
            v.reserve((rows + 1) * len);
        }
        self.check_state()?;
        self.record(out);
        for row in measured.chunks(len) {
            self.step_unchecked(dt, Some(row))?;
            self.record(out);
        }
        Ok(())
    }

    /// Values per recorded row: the time and five `N n` arrays.
    pub fn record_width(&self) -> usize {
        1 + 5 * self.goal.len()
    }

    fn record(&self, out: &mut TeamRollout) {
        let len = self.goal.len();
        out.t.push(self.clock.time());
        out.x.extend_from_slice(&self.y[..len]);
        out.v.extend_from_slice(&self.vel);
        out.a.extend_from_slice(&self.acc);
        out.phase.extend_from_slice(&self.y[2 * len..]);
        out.coupling.extend_from_slice(&self.c);
    }
}

// Live state for saving (io)
impl<S: Shape> Team<S> {
    /// Agent `i`'s DMP as it stands in the team: its shape, transformation, start, goal and state,
    /// with the team's execution settings and clock, and the agent's extra velocity term (kappa c
    /// plus any feedback) in its outputs.
    pub(crate) fn member(&self, i: usize) -> Result<Dmp<S>> {
        let (len, n) = (self.goal.len(), self.n_dims);
        let r = i * n..(i + 1) * n;
        let mut y = Vec::with_capacity(3 * n);
        for block in 0..3 {
            y.extend_from_slice(&self.y[block * len + r.start..block * len + r.end]);
        }
        Dmp::from_live(
            self.trs[i],
            self.exec,
            self.shapes[i].clone(),
            &self.start[r.clone()],
            &self.goal[r.clone()],
            crate::dmp::LiveState {
                y: &y,
                clock: self.clock,
                steps: self.steps,
                extra: &self.extra[r],
            },
        )
    }

    /// The cooperation switch: `(scale, target, rate)`, rate in 1/s (infinite: no ramp).
    pub(crate) fn switch(&self) -> (f64, f64, f64) {
        (self.scale, self.scale_target, self.scale_rate)
    }

    /// Puts back a saved state: the cooperation switch, `[x | z | phase]` (`3 N n`, block-major as
    /// [`Team::positions`] and [`Team::phases`]), clock, step count, and the coupling and extra
    /// velocity term the outputs were computed with (flat `N n`). Outputs and the forcing cache
    /// are recomputed from them. Values are the caller's to check.
    pub(crate) fn restore_live(
        &mut self,
        switch: (f64, f64, f64),
        y: &[f64],
        clock: Clock,
        steps: usize,
        c: &[f64],
        extra: &[f64],
    ) {
        (self.scale, self.scale_target, self.scale_rate) = switch;
        self.y.copy_from_slice(y);
        self.clock = clock;
        self.steps = steps;
        self.c.copy_from_slice(c);
        self.extra.copy_from_slice(extra);
        let (len, n) = (self.goal.len(), self.n_dims);
        let (x, rest) = self.y.split_at(len);
        let (z, ph) = rest.split_at(len);
        for (i, shape) in self.shapes.iter().enumerate() {
            let r = i * n..(i + 1) * n;
            agent_outputs(
                shape,
                &self.trs[i],
                &self.goal[r.clone()],
                &x[r.clone()],
                &z[r.clone()],
                &ph[r.clone()],
                &self.extra[r.clone()],
                &mut self.forcing[r.clone()],
                &mut self.vel[r.clone()],
                &mut self.acc[r],
            );
        }
    }
}
