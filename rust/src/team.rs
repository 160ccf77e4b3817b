//! The cooperative team: N agents x n DoFs of DMPs coupled by the formation term (eqs 15-17).
//!
//! The equations, where the coupling comes from ([`CouplingSource`]: planned from the DMP states,
//! measured from the robots) and the phase synchronisation extension are the cooperative law's,
//! documented in [`crate::cooperative`]; a team integrates all its agents under that law with `c`
//! from its [`Formation`], the same per-agent function a [`crate::agent::LocalAgent`] runs.
//!
//! ## Switching cooperation
//!
//! [`Team::set_cooperation`] scales kappa, eta and rho by a factor that moves to 0 or 1, at once or
//! linearly over a ramp. The commanded position is the integrated state, so it never jumps; with a
//! ramp the commanded velocity does not jump either.

use crate::check;
use crate::cooperative::{Common, LawOde, StageCoupling};
use crate::dmp::{check_record_every, check_recording, is_recorded};
use crate::dmp::{Dmp, Execution, ForcingCache, Shape, Transformation};
use crate::error::{Error, Result};
use crate::formation::Formation;
use crate::integrate::{check_dt, Clock, Integrator};

/// Defined with the cooperative law; re-exported here, where the team's users have found them.
pub use crate::cooperative::{Cooperation, CouplingSource};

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
    /// Formation error of each row (dimensionless): the largest relative distance error of the
    /// desired positions over the edges, `max_(i,j) | |x_i - x_j| - d_ij | / d_ij`, the
    /// deviation from the minimum of the potential of eq (9)
    /// ([`Formation::formation_error`]); 0 when every edge holds its distance.
    pub formation_error: Vec<f64>,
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
            formation_error: Vec::with_capacity(rows),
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
    /// Force coupling `kappa_F` (m/N, 0 = off) and the internal forces last measured (N, flat
    /// `N n`), held until the next [`Team::set_forces`]; see [`crate::cooperative`]'s `force.rs`.
    force_gain: f64,
    forces: Vec<f64>,
    /// Learned feedforward `psi` (m): rows of `N n`, row `k` used at step `k`; empty = none.
    feedforward: Vec<f64>,
    /// The offsets `b` of the current step (m, flat `N n`).
    bias: Vec<f64>,
    /// Every force given to [`Team::set_forces`] since the last reset, while recording
    /// ([`Team::set_force_recording`]): the input of the next [`Team::learn_feedforward`].
    force_log: Option<Vec<f64>>,
    /// Per-agent phase slowing from outside the position law (`N` values, dimensionless): a
    /// pose team's orientation error ([`crate::pose_team`]), in the law while `load_on`.
    load: Vec<f64>,
    load_on: bool,
    /// Per-edge relative positions (flat `E n`, m) of a pose team's displacement coupling
    /// ([`Team::set_offsets`]), in the planned coupling while `offsets_on`.
    offsets: Vec<f64>,
    offsets_on: bool,
    /// Forcing at the current state, reused by the next step's first evaluation; stored by
    /// every mutation through `refresh_outputs`.
    forcing: ForcingCache,
    integ: Integrator,
    clock: Clock,
    steps: usize,
}

/// A team stage's coupling: from the stage's positions (planned) or held from the measurement.
struct FormationCoupling<'a> {
    formation: &'a Formation,
    planned: bool,
    /// Relative positions per edge (flat `E n`, m) for the displacement form of the coupling
    /// ([`Formation::offset_coupling_into`]), set by a pose team for each step; `None`: eq (10).
    offsets: Option<&'a [f64]>,
}

impl StageCoupling for FormationCoupling<'_> {
    #[inline]
    fn stage(&mut self, x: &[f64], c: &mut [f64]) {
        if self.planned {
            // Lengths are the formation's by construction, so this cannot fail.
            let _ = match self.offsets {
                None => self.formation.coupling_into(x, c),
                Some(o) => self.formation.offset_coupling_into(x, o, c),
            };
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
        let n_edges = formation.edges().len();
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
            force_gain: 0.0,
            forces: vec![0.0; len],
            feedforward: Vec::new(),
            bias: vec![0.0; len],
            force_log: None,
            load: vec![0.0; n_agents],
            load_on: false,
            offsets: vec![0.0; n_edges * n],
            offsets_on: false,
            forcing: ForcingCache::new(len),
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
        self.forces.fill(0.0);
        if let Some(log) = &mut self.force_log {
            log.clear();
        }
        self.update_bias();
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

    /// Whether the force coupling or a learned feedforward acts (else `b` is left out and the
    /// team computes exactly what it did without them).
    fn bias_on(&self) -> bool {
        self.force_gain != 0.0 || !self.feedforward.is_empty()
    }

    /// `b = scale (kappa_F F + psi[step])` for the coming step.
    fn update_bias(&mut self) {
        if !self.bias_on() {
            return;
        }
        let len = self.bias.len();
        let row = match self.feedforward.len() / len {
            0 => None,
            rows => Some(&self.feedforward[self.steps.min(rows - 1) * len..][..len]),
        };
        for k in 0..len {
            let psi = row.map_or(0.0, |r| r[k]);
            self.bias[k] = self.scale * (self.force_gain * self.forces[k] + psi);
        }
    }

    /// The force coupling gain `kappa_F` (m/N; 0 = off).
    pub fn force_gain(&self) -> f64 {
        self.force_gain
    }

    /// Sets the force coupling gain `kappa_F` (m/N, finite, >= 0; 0 switches it off): each
    /// agent's plan yields to the internal force on its grip (see the `force.rs` docs of
    /// [`crate::cooperative`]), in every later step.
    pub fn set_force_coupling(&mut self, gain: f64) -> Result<()> {
        self.force_gain = check::gain("force_gain", gain)?;
        self.update_bias();
        Ok(())
    }

    /// The internal grip forces last given to [`Team::set_forces`] (N, flat `N n`; zero after a
    /// reset).
    pub fn forces(&self) -> &[f64] {
        &self.forces
    }

    /// The internal part of the force the object exerts on each agent's grip (N, flat `N n`,
    /// world axes of the team), measured over the last step: what the force coupling feels in
    /// the following steps, until the next call. Without a force gain and feedforward, unused.
    pub fn set_forces(&mut self, forces: &[f64]) -> Result<()> {
        check::state_vector("forces", forces, self.forces.len())?;
        self.forces.copy_from_slice(forces);
        if let Some(log) = &mut self.force_log {
            log.extend_from_slice(forces);
        }
        self.update_bias();
        Ok(())
    }

    /// Starts (`true`, with an empty log) or stops (`false`, dropping it) recording the forces
    /// given to [`Team::set_forces`]; a reset empties the log and keeps recording. Not saved.
    pub fn set_force_recording(&mut self, on: bool) {
        self.force_log = on.then(Vec::new);
    }

    /// Whether forces are being recorded.
    pub fn force_recording(&self) -> bool {
        self.force_log.is_some()
    }

    /// The forces recorded since the last reset (rows of `N n`, N; empty when not recording).
    pub fn recorded_forces(&self) -> &[f64] {
        self.force_log.as_deref().unwrap_or(&[])
    }

    /// The learned feedforward `psi` (m, rows of `N n`, one per step since reset; empty = none).
    pub fn feedforward(&self) -> &[f64] {
        &self.feedforward
    }

    /// Replaces the learned feedforward (rows of `N n` offsets, m; empty removes it), e.g.
    /// restored from a file.
    pub fn set_feedforward(&mut self, rows: &[f64]) -> Result<()> {
        let len = self.forces.len();
        if rows.len() % len != 0 {
            return Err(Error::invalid(
                "feedforward",
                format!("rows of {len} offsets (N n)"),
                format!("{} values", rows.len()),
            ));
        }
        check::all_bounded("feedforward", rows)?;
        self.feedforward = rows.to_vec();
        self.update_bias();
        Ok(())
    }

    /// One repetition's iterative learning: updates the feedforward from the internal forces
    /// recorded over the repetition (rows of `N n`, N, one per step from the reset on), with
    /// the law of the `force.rs` docs of [`crate::cooperative`]. The first update starts from
    /// zero; later ones need the same row count.
    pub fn learn_feedforward(
        &mut self,
        forces: &[f64],
        gains: &crate::cooperative::IlcGains,
    ) -> Result<()> {
        let mut psi = self.feedforward.clone();
        crate::cooperative::ilc_update(&mut psi, forces, self.forces.len(), gains)?;
        self.feedforward = psi;
        self.update_bias();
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

    /// One planned step (as [`Team::step`] without a measurement) with `load` (`N` values,
    /// finite, >= 0, the caller's) added to each agent's phase slowing after its DoFs are
    /// combined, or none: the hook through which a [`crate::pose_team::PoseTeam`] slows each
    /// agent's one phase by its orientation error. `None` is exactly [`Team::step`].
    /// Sets (a pose team, before each step) or clears the relative positions of the edges for
    /// the planned coupling's displacement form ([`Formation::offset_coupling_into`]; flat
    /// `E n`, m, edge order), and refreshes the outputs (coupling, velocities) to them. `None`
    /// is eq (10), this team's own law, bit for bit. Lengths are the caller's to get right
    /// (checked: a wrong length is an error).
    pub(crate) fn set_offsets(&mut self, offsets: Option<&[f64]>) -> Result<()> {
        match offsets {
            Some(o) => {
                crate::error::check::len("offsets", o, self.offsets.len())?;
                self.offsets.copy_from_slice(o);
                self.offsets_on = true;
            }
            None => self.offsets_on = false,
        }
        self.refresh_outputs(None);
        Ok(())
    }

    /// One planned step with a pose team's per-agent phase `load` and, where the pose team
    /// couples relative positions, the offsets of the state after the step (`next_offsets`,
    /// taken in after the integration and before the outputs, so that they are computed once).
    pub(crate) fn step_loaded(
        &mut self,
        dt: f64,
        load: Option<&[f64]>,
        next_offsets: Option<&[f64]>,
    ) -> Result<()> {
        check_dt(dt)?;
        match load {
            Some(l) => {
                self.load.copy_from_slice(l);
                self.load_on = true;
            }
            None => self.load_on = false,
        }
        if let Some(o) = next_offsets {
            crate::error::check::len("offsets", o, self.offsets.len())?;
        }
        let out = self.step_inner(dt, None, next_offsets);
        self.load_on = false;
        out
    }

    fn step_unchecked(&mut self, dt: f64, measured: Option<&[f64]>) -> Result<()> {
        self.step_inner(dt, measured, None)
    }

    fn step_inner(
        &mut self,
        dt: f64,
        measured: Option<&[f64]>,
        next_offsets: Option<&[f64]>,
    ) -> Result<()> {
        if let Some(m) = measured {
            let _ = self.formation.coupling_into(m, &mut self.c);
        }
        self.update_bias();
        self.integrate(dt, measured);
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
        if let Some(o) = next_offsets {
            self.offsets.copy_from_slice(o);
            self.offsets_on = true;
        }
        self.refresh_outputs(measured);
        self.check_state()
    }

    /// A divergence (at the current step count) where the state has left
    /// [`crate::integrate::MAX_STATE`] or an output (velocity, acceleration, coupling) is not
    /// finite: the check of DMPs, teams and agents ([`crate::check`]).
    fn check_state(&self) -> Result<()> {
        check::divergence(
            self.steps,
            self.n_dims,
            0,
            &self.y,
            &self.vel,
            &self.acc,
            &self.c,
        )
    }

    /// The team's equations as one [`crate::integrate::OdeSystem`] (the cooperative law over all
    /// agents, `c` from the formation) over the current gains and inputs, with the integrator,
    /// the state it steps, the forcing cache and the output buffers (velocity, acceleration).
    #[allow(clippy::type_complexity)]
    fn parts<'a>(
        &'a mut self,
        measured: Option<&'a [f64]>,
    ) -> (
        LawOde<'a, S, FormationCoupling<'a>>,
        &'a mut Integrator,
        &'a mut [f64],
        &'a mut ForcingCache,
        [&'a mut [f64]; 2],
    ) {
        let ode = LawOde {
            n: self.n_dims,
            shapes: &self.shapes,
            trs: &self.trs,
            goal: &self.goal,
            kappa: &self.kappa,
            eta: &self.eta,
            bias: self.bias_on().then_some(&self.bias[..]),
            load: self.load_on.then_some(&self.load[..]),
            common: Common {
                exec: &self.exec,
                scale: self.scale,
                sync: self.sync,
            },
            measured,
            coupling: FormationCoupling {
                formation: &self.formation,
                planned: measured.is_none(),
                offsets: self.offsets_on.then_some(&self.offsets[..]),
            },
            c: &mut self.c,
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

    /// Integrates one step of `dt`; the first evaluation reuses the cached forcing.
    fn integrate(&mut self, dt: f64, measured: Option<&[f64]>) {
        let (mut ode, integ, y, forcing, _) = self.parts(measured);
        ode.first_forcing = forcing.first();
        integ.step(&mut ode, y, dt);
    }

    /// Outputs at the current state: coupling (planned) or held (measured), velocity with the
    /// extra term, acceleration of the transformation system, and the forcing cache.
    fn refresh_outputs(&mut self, measured: Option<&[f64]>) {
        let (mut ode, _, y, forcing, [vel, acc]) = self.parts(measured);
        ode.outputs(y, forcing.store(), vel, acc);
    }

    /// The team's derivative (`dy`, and the position part alone in `dpos`) at any state `y`
    /// (tests: the promise that each agent's block is the agent's own).
    #[cfg(test)]
    pub(crate) fn derivative_at(
        &mut self,
        y: &[f64],
        measured: Option<&[f64]>,
        dy: &mut [f64],
        dpos: &mut [f64],
    ) {
        use crate::integrate::OdeSystem;
        if let Some(m) = measured {
            let _ = self.formation.coupling_into(m, &mut self.c);
        }
        let (mut ode, ..) = self.parts(measured);
        ode.derivative(y, dy);
        ode.position_derivative(y, dpos);
    }

    /// Drops the forcing cache (tests: the cache changes no bit).
    #[cfg(test)]
    pub(crate) fn invalidate_forcing(&mut self) {
        self.forcing.invalidate();
    }

    /// Runs `n_steps` steps of `dt` with the coupling from the DMP states, recording every row
    /// (`n_steps + 1`, the current state first).
    /// The record is bounded by [`crate::dmp::MAX_RECORD_VALUES`] (an error before any step).
    pub fn rollout(&mut self, dt: f64, n_steps: usize) -> Result<TeamRollout> {
        self.rollout_every(dt, n_steps, 1)
    }

    /// Like [`Team::rollout`], recording the current state, the state after every
    /// `record_every`-th step and the state after the last step
    /// ([`crate::dmp::recorded_rows`] rows): the rows `0, k, 2k, ...` and the last of a full
    /// record, bit for bit, in a record `k` times smaller (hour-long runs, sweeps).
    pub fn rollout_every(
        &mut self,
        dt: f64,
        n_steps: usize,
        record_every: usize,
    ) -> Result<TeamRollout> {
        check_dt(dt)?;
        let rows = check_recording(n_steps, record_every, self.record_width())?;
        let mut out = TeamRollout::with_capacity(self.n_agents, self.n_dims, rows);
        self.rollout_into_every(dt, n_steps, record_every, &mut out)?;
        Ok(out)
    }

    /// Like [`Team::rollout`], appending to `out`; on a divergence `out` keeps every row up to
    /// the last finite state.
    pub fn rollout_into(&mut self, dt: f64, n_steps: usize, out: &mut TeamRollout) -> Result<()> {
        self.rollout_into_every(dt, n_steps, 1, out)
    }

    /// Like [`Team::rollout_every`], appending to `out`; on a divergence `out` keeps the rows
    /// recorded before it (with `record_every = 1`, every row up to the last finite state).
    pub fn rollout_into_every(
        &mut self,
        dt: f64,
        n_steps: usize,
        record_every: usize,
        out: &mut TeamRollout,
    ) -> Result<()> {
        self.rollout_start(dt, record_every, out)?;
        self.rollout_span(dt, 0, n_steps, n_steps, record_every, None, out)
    }

    /// The first row of a rollout (the current state), after checking `dt`, `record_every` and
    /// the state: with [`Team::rollout_span`], a rollout in chunks (the bindings check for
    /// Ctrl-C between them) with the same bits as one call.
    pub fn rollout_start(
        &mut self,
        dt: f64,
        record_every: usize,
        out: &mut TeamRollout,
    ) -> Result<()> {
        check_dt(dt)?;
        check_record_every(record_every)?;
        self.check_state()?;
        self.record(out);
        Ok(())
    }

    /// Steps `done + 1 ..= done + n` of a rollout of `total` steps, recording those
    /// [`crate::dmp::is_recorded`] keeps; the coupling from the DMP states, or from `measured`
    /// (the `n` rows of these steps, `n x N n`, m, checked by the caller as
    /// [`Team::rollout_measured_start`] does).
    pub fn rollout_span(
        &mut self,
        dt: f64,
        done: usize,
        n: usize,
        total: usize,
        record_every: usize,
        measured: Option<&[f64]>,
        out: &mut TeamRollout,
    ) -> Result<()> {
        check_dt(dt)?;
        let every = check_record_every(record_every)?;
        let len = self.goal.len();
        if let Some(m) = measured {
            if m.len() != n * len {
                return Err(Error::invalid(
                    "measured",
                    format!("{n} rows of N n = {len} values"),
                    format!("{} values", m.len()),
                ));
            }
        }
        for (k, step) in (done + 1..=done + n).enumerate() {
            let row = measured.map(|m| &m[k * len..(k + 1) * len]);
            self.step_unchecked(dt, row)?;
            if is_recorded(step, total, every) {
                self.record(out);
            }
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
        self.rollout_measured_into_every(dt, measured, 1, out)
    }

    /// Like [`Team::rollout_measured_into`], recording as [`Team::rollout_every`] does (a step per
    /// row of `measured`, a recorded row every `record_every` steps and after the last).
    pub fn rollout_measured_into_every(
        &mut self,
        dt: f64,
        measured: &[f64],
        record_every: usize,
        out: &mut TeamRollout,
    ) -> Result<()> {
        let n_steps = self.rollout_measured_start(dt, measured, record_every, out)?;
        self.rollout_span(dt, 0, n_steps, n_steps, record_every, Some(measured), out)
    }

    /// The first row of a measured rollout, after checking `dt`, `record_every`, `measured`
    /// (`T x N n`, m) and the record's size, with room reserved for every row; returns the
    /// number of steps `T` (see [`Team::rollout_span`]).
    pub fn rollout_measured_start(
        &mut self,
        dt: f64,
        measured: &[f64],
        record_every: usize,
        out: &mut TeamRollout,
    ) -> Result<usize> {
        check_dt(dt)?;
        let every = check_record_every(record_every)?;
        let len = self.goal.len();
        if measured.len() % len != 0 {
            return Err(Error::invalid(
                "measured",
                format!("rows of N n = {len} values"),
                format!("{} values", measured.len()),
            ));
        }
        check::all_bounded("measured", measured)?;
        let n_steps = measured.len() / len;
        let rows = check_recording(n_steps, every, self.record_width())?;
        out.n_agents = self.n_agents;
        out.n_dims = self.n_dims;
        out.t.reserve(rows);
        out.formation_error.reserve(rows);
        for v in [
            &mut out.x,
            &mut out.v,
            &mut out.a,
            &mut out.phase,
            &mut out.coupling,
        ] {
            v.reserve(rows * len);
        }
        self.check_state()?;
        self.record(out);
        Ok(n_steps)
    }

    /// Values per recorded row: the time, five `N n` arrays and the formation error.
    pub fn record_width(&self) -> usize {
        2 + 5 * self.goal.len()
    }

    fn record(&self, out: &mut TeamRollout) {
        let len = self.goal.len();
        out.t.push(self.clock.time());
        out.x.extend_from_slice(&self.y[..len]);
        out.v.extend_from_slice(&self.vel);
        out.a.extend_from_slice(&self.acc);
        out.phase.extend_from_slice(&self.y[2 * len..]);
        out.coupling.extend_from_slice(&self.c);
        out.formation_error
            .push(self.formation.formation_error_unchecked(&self.y[..len]));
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

    /// Outputs (velocity, acceleration, forcing cache) at the current state for the extra
    /// velocity term already in `extra` (kept from the last step, or restored from a file).
    fn outputs_from_extra(&mut self) {
        let (len, n) = (self.goal.len(), self.n_dims);
        let (x, rest) = self.y.split_at(len);
        let (z, ph) = rest.split_at(len);
        let forcing = self.forcing.store();
        for (i, shape) in self.shapes.iter().enumerate() {
            let r = i * n..(i + 1) * n;
            crate::cooperative::outputs_with_extra(
                shape,
                &self.trs[i],
                &self.goal[r.clone()],
                [&x[r.clone()], &z[r.clone()], &ph[r.clone()]],
                &self.extra[r.clone()],
                &mut forcing[r.clone()],
                &mut self.vel[r.clone()],
                &mut self.acc[r],
            );
        }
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
        self.outputs_from_extra();
    }
}

// Time scale
impl<S: Shape> Team<S> {
    /// Agent `i`'s tau (s), `i < N`: its DMP's time constant as it stands in the team.
    pub fn tau(&self, i: usize) -> Result<f64> {
        self.trs.get(i).map(|tr| tr.tau).ok_or_else(|| {
            Error::invalid(
                "i",
                format!("an agent of the team (0..{})", self.n_agents),
                i,
            )
        })
    }

    /// Plays the rest of the movement `factor` times slower (`factor > 1`) or faster (`< 1`):
    /// every agent's tau is multiplied by `factor`, and the two rates of the team that are not
    /// divided by a tau, the phase synchronisation gain rho (rad/(m^2 s)) and the rate of a
    /// cooperation ramp in progress (1/s), are divided by it. Every equation of the team
    /// (eqs 15-17 with the feedback of eqs 13-14 and the synchronisation) is then the old one
    /// in the time `t / factor`: from the current state the team follows the same path, the
    /// time along it stretched by `factor` (velocities divided by it, accelerations by its
    /// square). `z = tau x'` is a scaled velocity, so the state needs no change; the outputs
    /// are recomputed. Elapsed time and the recorded past are not rescaled, and `dt` stays the
    /// caller's. Since tau, rho and the ramp are the live state a file saves, a saved team
    /// replays the scaled one bit for bit. Rounding: scaling by `k` then `1/k` returns tau to
    /// within an ulp, exactly when `k` is a power of two.
    pub fn scale_time(&mut self, factor: f64) -> Result<()> {
        check::positive("factor", factor)?;
        let mut trs = self.trs.clone();
        for (i, tr) in trs.iter_mut().enumerate() {
            tr.tau *= factor;
            check::positive(&format!("tau of agent {i} times factor"), tr.tau)?;
        }
        self.trs = trs;
        self.sync /= factor;
        if self.scale_rate.is_finite() {
            self.scale_rate /= factor;
        }
        self.outputs_from_extra();
        Ok(())
    }
}
