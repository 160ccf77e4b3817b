//! [`Dmp`]: one robot's DMPs over n DoFs, the part shared by discrete and periodic movements.
//!
//! State per DoF `k`: position `x_k`, scaled velocity `z_k`, phase (`s_k` or `phi_k`), stored as one
//! flat vector `[x | z | phase]` so the integrators of [`crate::integrate`] step it in place.
//!
//! Equations, with `v_k` the extra velocity term and `q_k >= 0` the phase slowing:
//!
//! ```text
//! tau z_k'     = alpha (beta (g_k - x_k) - z_k) + forcing_k(phase_k)     (eqs 1, 6, 12, 15)
//! tau x_k'     = z_k + v_k                                               (eqs 2, 7, 13, 16)
//! phase_k'     = rate(phase_k) / (1 + q_k)                               (eqs 4, 8, 14, 17)
//! ```
//!
//! A single DMP with tracking feedback uses `v_k = alpha_err (x~_k - x_k)` and
//! `q_k = gamma_err (x~_k - x_k)^2` (eqs 13-14); the cooperative law ([`crate::cooperative`])
//! adds `kappa c_k` and `eta c_k^2` (eqs 16-17) through the same hooks: [`dmp_derivative`] is the
//! one implementation of these equations, for a lone DMP and for every agent of a team.

use super::cache::ForcingCache;
use super::params::{Execution, PhaseMode, Transformation};
use super::rollout::Rollout;
use super::shape::Shape;
use crate::check;
use crate::error::Result;
use crate::integrate::{check_dt, Clock, Integrator, OdeSystem};

/// One robot's DMPs over `n_dims` DoFs. See [`super::DiscreteDmp`] and [`super::PeriodicDmp`].
#[derive(Debug, Clone)]
pub struct Dmp<S: Shape> {
    pub(crate) tr: Transformation,
    pub(crate) exec: Execution,
    pub(crate) shape: S,
    pub(crate) goal: Vec<f64>,
    /// Start of the current movement (where `reset` without a start returns to).
    start: Vec<f64>,
    /// `[x | z | phase]`, 3 n entries.
    pub(crate) y: Vec<f64>,
    vel: Vec<f64>,
    acc: Vec<f64>,
    extra: Vec<f64>,
    slow: Vec<f64>,
    /// Forcing at the current state ([`ForcingCache`]); every mutation of the shape, goal or gains
    /// ends in `refresh_outputs`, which stores it, so it is always valid.
    forcing: ForcingCache,
    integ: Integrator,
    clock: Clock,
    steps: usize,
}

/// Writes the derivatives of eqs (12)-(17) for one robot's `n` DoFs, given its inputs.
///
/// `extra[k]` is added to `z_k` in the velocity equation and the phase rate of DoF `k` is divided by
/// `1 + slow[k]`; both are computed by the caller (feedback, coupling), already combined for the
/// phase mode. `forcing`, when given, holds the forcing at exactly these phases (computed for the
/// outputs of the previous step), which saves the kernel evaluation. All slices have length `n`
/// (the robot's DoFs).
#[inline]
pub(crate) fn dmp_derivative<S: Shape>(
    shape: &S,
    tr: &Transformation,
    goal: &[f64],
    x: &[f64],
    z: &[f64],
    phase: &[f64],
    extra: &[f64],
    slow: &[f64],
    forcing: Option<&[f64]>,
    dx: &mut [f64],
    dz: &mut [f64],
    dphase: &mut [f64],
) {
    let inv_tau = 1.0 / tr.tau;
    if forcing.is_none() {
        // dz holds the forcing until each DoF's own line below replaces it.
        shape.forcing_all(phase, goal, tr, dz);
    }
    for k in 0..x.len() {
        let f = match forcing {
            Some(f) => f[k],
            None => dz[k],
        };
        dz[k] = (tr.alpha * (tr.beta * (goal[k] - x[k]) - z[k]) + f) * inv_tau;
        dx[k] = (z[k] + extra[k]) * inv_tau;
        dphase[k] = shape.phase_rate(phase[k], tr.tau, slow[k]);
    }
}

/// Replaces each DoF's slowing by the robot's total when all DoFs share one phase (eqs 14, 17
/// with [`PhaseMode::Shared`]).
#[inline]
pub(crate) fn combine_slowing(mode: PhaseMode, slow: &mut [f64]) {
    if mode == PhaseMode::Shared {
        let total: f64 = slow.iter().sum();
        slow.iter_mut().for_each(|q| *q = total);
    }
}

struct SingleOde<'a, S: Shape> {
    tr: &'a Transformation,
    exec: &'a Execution,
    shape: &'a S,
    goal: &'a [f64],
    measured: Option<&'a [f64]>,
    extra: &'a mut [f64],
    slow: &'a mut [f64],
    /// Forcing at the state the step starts from; used by the first derivative evaluation only.
    first_forcing: Option<&'a [f64]>,
    /// Slowing added to every DoF's phase from outside this DMP (a pose DMP's orientation
    /// error, [`crate::orientation::PoseDmp`]); 0 for a DMP stepped alone.
    extra_slow: f64,
}

impl<S: Shape> SingleOde<'_, S> {
    fn inputs(&mut self, x: &[f64]) {
        let fb = self.exec.feedback;
        match self.measured {
            Some(m) => {
                for k in 0..x.len() {
                    let e = m[k] - x[k];
                    self.extra[k] = fb.alpha_err * e;
                    self.slow[k] = fb.gamma_err * e * e;
                }
                combine_slowing(self.exec.phase_mode, self.slow);
            }
            None => {
                self.extra.iter_mut().for_each(|v| *v = 0.0);
                self.slow.iter_mut().for_each(|v| *v = 0.0);
            }
        }
        if self.extra_slow != 0.0 {
            let q = self.extra_slow;
            self.slow.iter_mut().for_each(|v| *v += q);
        }
    }
}

impl<S: Shape> OdeSystem for SingleOde<'_, S> {
    fn n_positions(&self) -> usize {
        self.goal.len()
    }

    fn derivative(&mut self, y: &[f64], dy: &mut [f64]) {
        let n = self.goal.len();
        self.inputs(&y[..n]);
        let (x, rest) = y.split_at(n);
        let (z, ph) = rest.split_at(n);
        let (dx, drest) = dy.split_at_mut(n);
        let (dz, dph) = drest.split_at_mut(n);
        let cached = self.first_forcing.take();
        dmp_derivative(
            self.shape, self.tr, self.goal, x, z, ph, self.extra, self.slow, cached, dx, dz, dph,
        );
    }

    fn position_derivative(&mut self, y: &[f64], dpos: &mut [f64]) {
        // Only z changed since `derivative`; the extra term depends on x alone, so it still holds.
        let n = self.goal.len();
        let inv_tau = 1.0 / self.tr.tau;
        for k in 0..n {
            dpos[k] = (y[n + k] + self.extra[k]) * inv_tau;
        }
    }
}

impl<S: Shape> Dmp<S> {
    pub(crate) fn from_parts(
        tr: Transformation,
        exec: Execution,
        shape: S,
        start: &[f64],
        goal: &[f64],
    ) -> Result<Self> {
        tr.validate()?;
        exec.validate()?;
        let n = shape.n_dims();
        let integ = Integrator::new(exec.step, 3 * n)?;
        let mut dmp = Dmp {
            tr,
            exec,
            shape,
            goal: goal.to_vec(),
            start: start.to_vec(),
            y: vec![0.0; 3 * n],
            vel: vec![0.0; n],
            acc: vec![0.0; n],
            extra: vec![0.0; n],
            slow: vec![0.0; n],
            forcing: ForcingCache::new(n),
            integ,
            clock: Clock::default(),
            steps: 0,
        };
        dmp.reset(Some(start), None, None)?;
        Ok(dmp)
    }

    /// Number of DoFs n.
    pub fn n_dims(&self) -> usize {
        self.goal.len()
    }

    /// Number of kernels per DoF.
    pub fn n_basis(&self) -> usize {
        self.shape.n_basis()
    }

    /// Transformation gains and tau.
    pub fn transformation(&self) -> &Transformation {
        &self.tr
    }

    /// Sets the transformation gains and tau (temporal scaling: doubling tau plays the movement
    /// twice as slowly along the same path). Takes effect at the next step.
    pub fn set_transformation(&mut self, tr: Transformation) -> Result<()> {
        tr.validate()?;
        self.tr = tr;
        self.refresh_outputs();
        Ok(())
    }

    /// Sets tau (s) alone.
    pub fn set_tau(&mut self, tau: f64) -> Result<()> {
        self.set_transformation(Transformation { tau, ..self.tr })
    }

    /// Phase mode, feedback gains, integration settings.
    pub fn execution(&self) -> &Execution {
        &self.exec
    }

    /// Changes the execution settings.
    pub fn set_execution(&mut self, exec: Execution) -> Result<()> {
        exec.validate()?;
        self.integ.set_config(exec.step)?;
        self.exec = exec;
        Ok(())
    }

    /// The learned shape.
    pub fn shape(&self) -> &S {
        &self.shape
    }

    /// True for a DMP that has learned nothing and has nowhere to go: its forcing term is zero
    /// (no fit, no weights) and, for a discrete DMP, its goal is its start. Such a DMP stands
    /// still, which is what a constructor returns before `fit`; a team refuses it. (A
    /// forcing-free discrete DMP with a goal away from its start is a plain point attractor,
    /// eqs 1-2 with f = 0, and counts as ready.)
    pub fn is_unfitted(&self) -> bool {
        !self.shape.has_forcing() && (S::PERIODIC || self.start == self.goal)
    }

    /// Weights, `n_dims x n_basis` row-major.
    pub fn weights(&self) -> &[f64] {
        self.shape.weights()
    }

    /// Replaces the weights (`n_dims * n_basis` finite values, row-major).
    pub fn set_weights(&mut self, weights: &[f64]) -> Result<()> {
        let len = self.n_dims() * self.n_basis();
        check::len("weights", weights, len)?;
        check::all_finite("weights", weights)?;
        self.shape.weights_mut().copy_from_slice(weights);
        self.refresh_outputs();
        Ok(())
    }

    /// Current goal `g` (m).
    pub fn goal(&self) -> &[f64] {
        &self.goal
    }

    /// Changes the goal, also mid-movement; the state is kept, so the DMP bends towards it.
    pub fn set_goal(&mut self, goal: &[f64]) -> Result<()> {
        check::state_vector("goal", goal, self.n_dims())?;
        self.goal.copy_from_slice(goal);
        self.refresh_outputs();
        Ok(())
    }

    /// Restarts: position `start` (default: the start of the last movement, e.g. the
    /// demonstration's), goal (default: unchanged),
    /// velocity `velocity` (m/s, default 0), phase at its initial value, time 0.
    pub fn reset(
        &mut self,
        start: Option<&[f64]>,
        goal: Option<&[f64]>,
        velocity: Option<&[f64]>,
    ) -> Result<()> {
        let n = self.n_dims();
        if let Some(s) = start {
            check::state_vector("start", s, n)?;
        }
        if let Some(g) = goal {
            check::state_vector("goal", g, n)?;
        }
        if let Some(v) = velocity {
            check::state_vector("velocity", v, n)?;
        }
        if let Some(s) = start {
            self.start.copy_from_slice(s);
        }
        self.y[..n].copy_from_slice(&self.start);
        if let Some(g) = goal {
            self.goal.copy_from_slice(g);
        }
        let tau = self.tr.tau;
        for k in 0..n {
            self.y[n + k] = velocity.map_or(0.0, |v| tau * v[k]);
            self.y[2 * n + k] = self.shape.initial_phase();
        }
        S::on_reset(&mut self.shape, &self.start);
        self.clock = Clock::default();
        self.steps = 0;
        self.refresh_outputs();
        Ok(())
    }

    /// Start of the current movement (m).
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// Position `x` (m) of every DoF.
    pub fn position(&self) -> &[f64] {
        &self.y[..self.n_dims()]
    }

    /// Velocity `x' = (z + v) / tau` (m/s) after the last step, including the feedback term.
    pub fn velocity(&self) -> &[f64] {
        &self.vel
    }

    /// Acceleration `z' / tau` (m/s^2) of the transformation system at the current state. The rate
    /// of the feedback/coupling velocity term is not included: it would need the measured
    /// velocities.
    pub fn acceleration(&self) -> &[f64] {
        &self.acc
    }

    /// Scaled velocity `z` (m) of every DoF.
    pub fn z(&self) -> &[f64] {
        let n = self.n_dims();
        &self.y[n..2 * n]
    }

    /// Phase of every DoF (`s_k` or `phi_k`; equal entries in the shared phase mode).
    pub fn phase(&self) -> &[f64] {
        let n = self.n_dims();
        &self.y[2 * n..]
    }

    /// Time (s) since the last reset.
    pub fn time(&self) -> f64 {
        self.clock.time()
    }

    /// The full state `[x | z | phase]`.
    pub fn state(&self) -> &[f64] {
        &self.y
    }

    /// Advances by `dt` (s). `measured` (length n, m) is the measured position `x~` of eqs (13)-(14);
    /// without it (or with zero feedback gains) the DMP runs open loop.
    pub fn step(&mut self, dt: f64, measured: Option<&[f64]>) -> Result<()> {
        check_dt(dt)?;
        if let Some(m) = measured {
            check::state_vector("measured", m, self.n_dims())?;
        }
        self.step_unchecked(dt, measured, 0.0)
    }

    /// [`Dmp::step`] with `extra_slow` (>= 0, finite; the caller's) added to the phase slowing
    /// `q_k` of every DoF: the hook through which a pose DMP slows its one phase by the
    /// orientation error as well.
    pub(crate) fn step_slowed(
        &mut self,
        dt: f64,
        measured: Option<&[f64]>,
        extra_slow: f64,
    ) -> Result<()> {
        check_dt(dt)?;
        if let Some(m) = measured {
            check::state_vector("measured", m, self.n_dims())?;
        }
        self.step_unchecked(dt, measured, extra_slow)
    }

    fn step_unchecked(&mut self, dt: f64, measured: Option<&[f64]>, extra_slow: f64) -> Result<()> {
        let mut ode = SingleOde {
            tr: &self.tr,
            exec: &self.exec,
            shape: &self.shape,
            goal: &self.goal,
            measured,
            extra: &mut self.extra,
            slow: &mut self.slow,
            first_forcing: self.forcing.first(),
            extra_slow,
        };
        self.integ.step(&mut ode, &mut self.y, dt);
        // Outputs at the new state: the extra term with the (held) measurement at the new x.
        ode.inputs(&self.y[..self.goal.len()]);
        self.steps += 1;
        self.clock.tick(dt);
        self.refresh_outputs();
        self.check_state()
    }

    /// A divergence (at the current step count) where the state has left
    /// [`crate::check::MAX_STATE`] or an output is not finite: the team's check, with no coupling.
    fn check_state(&self) -> Result<()> {
        let n = self.n_dims();
        check::divergence(self.steps, n, 0, &self.y, &self.vel, &self.acc, &[])
    }

    /// Steps taken since the last reset.
    pub(crate) fn step_count(&self) -> usize {
        self.steps
    }

    /// Recomputes velocity, acceleration and the forcing cache at the current state. Every
    /// mutation of the shape, goal or gains must end here so the cache stays exact.
    pub(crate) fn refresh_outputs(&mut self) {
        let n = self.n_dims();
        let inv_tau = 1.0 / self.tr.tau;
        let forcing = self.forcing.store();
        self.shape
            .forcing_all(&self.y[2 * n..], &self.goal, &self.tr, forcing);
        for k in 0..n {
            let x = self.y[k];
            let z = self.y[n + k];
            let f = forcing[k];
            self.vel[k] = (z + self.extra[k]) * inv_tau;
            self.acc[k] =
                (self.tr.alpha * (self.tr.beta * (self.goal[k] - x) - z) + f) * inv_tau * inv_tau;
        }
    }

    /// Runs `n_steps` steps of `dt` open loop from the current state and records every sample,
    /// the current one included (`n_steps + 1` rows).
    /// The record is bounded by [`super::MAX_RECORD_VALUES`] (an error beyond it, before any step).
    pub fn rollout(&mut self, dt: f64, n_steps: usize) -> Result<Rollout> {
        self.rollout_every(dt, n_steps, 1)
    }

    /// Like [`Dmp::rollout`], recording the current state, the state after every
    /// `record_every`-th step and the state after the last step
    /// ([`super::recorded_rows`] rows): the same rows as a full record's rows `0, k, 2k, ...`
    /// and its last, bit for bit, in a record `k` times smaller.
    pub fn rollout_every(
        &mut self,
        dt: f64,
        n_steps: usize,
        record_every: usize,
    ) -> Result<Rollout> {
        check_dt(dt)?;
        let rows = super::check_recording(n_steps, record_every, self.record_width())?;
        let mut out = Rollout::with_capacity(self.n_dims(), rows);
        self.rollout_into_every(dt, n_steps, record_every, &mut out)?;
        Ok(out)
    }

    /// Values per recorded row: the time and four `n_dims` arrays.
    pub fn record_width(&self) -> usize {
        1 + 4 * self.n_dims()
    }

    /// Like [`Dmp::rollout`], appending to `out`. On a divergence `out` keeps every row up to the
    /// last finite state, so the caller can inspect how it happened.
    pub fn rollout_into(&mut self, dt: f64, n_steps: usize, out: &mut Rollout) -> Result<()> {
        self.rollout_into_every(dt, n_steps, 1, out)
    }

    /// Like [`Dmp::rollout_every`], appending to `out`. On a divergence `out` keeps the rows
    /// recorded before it (with `record_every = 1`, every row up to the last finite state).
    pub fn rollout_into_every(
        &mut self,
        dt: f64,
        n_steps: usize,
        record_every: usize,
        out: &mut Rollout,
    ) -> Result<()> {
        self.rollout_start(dt, record_every, out)?;
        self.rollout_span(dt, 0, n_steps, n_steps, record_every, out)
    }

    /// The first row of a rollout (the current state), after checking `dt`, `record_every` and
    /// the state: with [`Dmp::rollout_span`], a rollout in chunks (the bindings check for
    /// Ctrl-C between them) with the same bits as one call.
    pub fn rollout_start(&mut self, dt: f64, record_every: usize, out: &mut Rollout) -> Result<()> {
        check_dt(dt)?;
        super::check_record_every(record_every)?;
        // Gains or a tau chosen so that even the current outputs overflow: no row to record.
        self.check_state()?;
        self.record(out);
        Ok(())
    }

    /// Steps `done + 1 ..= done + n` of a rollout of `total` steps, recording those
    /// [`super::is_recorded`] keeps (every `record_every`-th and the last).
    pub fn rollout_span(
        &mut self,
        dt: f64,
        done: usize,
        n: usize,
        total: usize,
        record_every: usize,
        out: &mut Rollout,
    ) -> Result<()> {
        check_dt(dt)?;
        let every = super::check_record_every(record_every)?;
        for step in done + 1..=done + n {
            self.step_unchecked(dt, None, 0.0)?;
            if super::is_recorded(step, total, every) {
                self.record(out);
            }
        }
        Ok(())
    }

    fn record(&self, out: &mut Rollout) {
        let n = self.n_dims();
        out.push(
            self.clock.time(),
            &self.y[..n],
            &self.vel,
            &self.acc,
            &self.y[2 * n..],
        );
    }
}

// Live state for saving (io)
impl<S: Shape> Dmp<S> {
    /// The extra velocity term `v_k` (m) of the last step's outputs (the tracking feedback of eq
    /// 13 with the measurement it was given; 0 after an open-loop step or a reset).
    pub(crate) fn extra(&self) -> &[f64] {
        &self.extra
    }

    /// The clock behind [`Dmp::time`].
    pub(crate) fn clock(&self) -> Clock {
        self.clock
    }

    /// A DMP with these parts in this live state: `[x | z | phase]`, clock, step count and the
    /// extra velocity term of the outputs (used by the JSON loader and by teams and agents
    /// handing out their members' DMPs). Values are the caller's to check.
    pub(crate) fn from_live(
        tr: Transformation,
        exec: Execution,
        shape: S,
        start: &[f64],
        goal: &[f64],
        live: LiveState<'_>,
    ) -> Result<Self> {
        let mut dmp = Dmp::from_parts(tr, exec, shape, start, goal)?;
        dmp.restore_live(live);
        Ok(dmp)
    }

    /// Puts back a live state (see [`Dmp::from_live`]); ends in `refresh_outputs`.
    pub(crate) fn restore_live(&mut self, live: LiveState<'_>) {
        self.y.copy_from_slice(live.y);
        self.clock = live.clock;
        self.steps = live.steps;
        self.extra.copy_from_slice(live.extra);
        self.refresh_outputs();
    }
}

/// The state of a DMP that is not its parameters: `[x | z | phase]`, clock, step count and the
/// extra velocity term of its outputs.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LiveState<'a> {
    pub y: &'a [f64],
    pub clock: Clock,
    pub steps: usize,
    pub extra: &'a [f64],
}
