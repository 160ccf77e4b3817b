//! [`QuaternionDmp`]: a discrete DMP of a unit quaternion (Ude, Nemec, Petric, Morimoto, ICRA
//! 2014), with the canonical phase, kernels and forcing of the position DMPs and the tracking
//! feedback and phase slowing of eqs (12)-(14) on the orientation error.
//!
//! ```text
//! tau eta'  = alpha (beta 2 log(g conj(q)) - eta) + forcing(s)         (eq 1, Ude eq 19)
//! tau q'    = 1/2 (eta + alpha_err e) q,  e = 2 log(q~ conj(q))        (eqs 2, 13; Ude eq 20)
//! tau s'    = -gamma s / (1 + gamma_err |e|^2)                         (eqs 4, 14)
//! ```
//!
//! `eta` (rad) is the scaled angular velocity (`omega = eta / tau`, rad/s, world frame), `g` the
//! goal, `q~` a measured orientation. The forcing is the position DMPs' eq (3) over the three
//! components of the rotation vector, with the formulation's amplitude `g - x0` read as
//! `2 log(g conj(q0))` (`q0` the start): `'paper'` adds `F(s)`, `'pastor2009'` subtracts
//! `alpha beta 2 log(g conj(q0)) s`, `'ijspeert2013'` multiplies by it per component (the
//! scaling `D0` of Ude et al.).
//!
//! One step of `h` (the semi-implicit Euler step of the position DMPs, with the position
//! update replaced by the exponential map so that `q` never leaves the sphere):
//!
//! ```text
//! eta <- eta + h/tau (alpha (beta 2 log(g conj q) - eta) + forcing(s))
//! s   <- s   + h (-gamma s / (tau (1 + gamma_err |e|^2)))
//! q   <- exp(h/(2 tau) (eta + alpha_err e)) q
//! ```
//!
//! (the new `eta` in the last line, the error `e` of the state the step starts from). `q` is
//! divided by its norm after each step, against rounding drift only (the product of two unit
//! quaternions is one to within an ulp). For a rotation about one fixed axis `n` (start, goal,
//! forcing and initial velocity all along `n`), `q = exp(theta n / 2)` and this is exactly the
//! scalar discrete DMP of the angle `theta` (rad): `2 log(g conj q) = (theta_g - theta) n`.

use super::logexp::{error, exp};
use super::quaternion::{closest, mul, renormalise, unit, Quat, IDENTITY};
use crate::check;
use crate::dmp::basis::{GaussianBasis, DEFAULT_OVERLAP};
use crate::dmp::{canonical, DiscreteShape, Feedback, ForcingCache, Formulation, Transformation};
use crate::dmp::{ForcingModel, Shape};
use crate::error::{Error, Result};
use crate::integrate::{check_dt, Clock, MAX_SUBSTEPS};

use super::rollout::OrientationRollout;

/// Everything needed to build a [`QuaternionDmp`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct QuaternionParams {
    /// Kernels per rotation component (>= 1). Typical 20-100.
    pub n_basis: usize,
    /// `alpha`, `beta` (dimensionless) and `tau` (s) of eq (1), as for the position DMPs.
    pub transformation: Transformation,
    /// `gamma` of eq (4), dimensionless, > 0.
    pub gamma: f64,
    /// The forcing formulation (see the module docs).
    pub formulation: Formulation,
    /// Overlap of neighbouring kernels, in (0, 1).
    pub overlap: f64,
    /// Tracking feedback on the orientation error `e = 2 log(q~ conj q)` (rad):
    /// `alpha_err` dimensionless (typical 1-20), `gamma_err` in 1/rad^2 (typical 10-1000: at
    /// 100, an error of 0.1 rad = 5.7 deg halves the phase rate).
    pub feedback: Feedback,
    /// Equal sub-steps per `step(dt)` (1 to [`MAX_SUBSTEPS`]).
    pub substeps: usize,
}

impl Default for QuaternionParams {
    /// The defaults of [`crate::dmp::DiscreteParams`]: alpha = 25, beta = 6.25, tau = 1 s,
    /// gamma = ln(100), 50 kernels, the paper's formulation, no feedback, one sub-step.
    fn default() -> Self {
        let d = crate::dmp::DiscreteParams::default();
        QuaternionParams {
            n_basis: d.n_basis,
            transformation: d.transformation,
            gamma: d.gamma,
            formulation: d.formulation,
            overlap: DEFAULT_OVERLAP,
            feedback: Feedback::default(),
            substeps: 1,
        }
    }
}

impl QuaternionParams {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        check_substeps(self.substeps)?;
        if self.n_basis == 0 || self.n_basis > crate::dmp::basis::MAX_BASIS {
            return Err(Error::invalid(
                "n_basis",
                format!(
                    "an integer in 1..={} (MAX_BASIS)",
                    crate::dmp::basis::MAX_BASIS
                ),
                self.n_basis,
            ));
        }
        self.transformation.validate()?;
        check::decay("gamma", self.gamma)?;
        self.feedback.validate()
    }
}

pub(crate) fn check_substeps(substeps: usize) -> Result<()> {
    if (1..=MAX_SUBSTEPS).contains(&substeps) {
        Ok(())
    } else {
        Err(Error::invalid(
            "substeps",
            format!("an integer in 1..={MAX_SUBSTEPS} (MAX_SUBSTEPS)"),
            substeps,
        ))
    }
}

/// A DMP of an orientation over a [`Shape`] (see the module docs for its equations):
/// [`QuaternionDmp`] (discrete) or [`super::PeriodicQuaternionDmp`].
#[derive(Debug, Clone)]
pub struct OrientationDmp<S: Shape> {
    pub(crate) tr: Transformation,
    pub(crate) feedback: Feedback,
    pub(crate) substeps: usize,
    /// Forcing over the 3 rotation components (a discrete shape's `start` stays 0: the
    /// amplitude is passed in).
    pub(crate) shape: S,
    pub(crate) start: Quat,
    pub(crate) goal: Quat,
    pub(crate) q: Quat,
    pub(crate) eta: [f64; 3],
    pub(crate) s: f64,
    /// `2 log(g conj q0)`, the formulation's amplitude.
    amp: [f64; 3],
    pub(crate) extra: [f64; 3],
    omega: [f64; 3],
    domega: [f64; 3],
    forcing: ForcingCache,
    pub(crate) clock: Clock,
    pub(crate) steps: usize,
}

/// A discrete DMP of an orientation (see the module docs for its equations).
pub type QuaternionDmp = OrientationDmp<DiscreteShape>;

impl<S: Shape> OrientationDmp<S> {
    /// A DMP with zero weights at rest at the identity, on `shape`.
    pub(crate) fn from_shape(
        transformation: Transformation,
        feedback: Feedback,
        substeps: usize,
        shape: S,
    ) -> Self {
        let s = shape.initial_phase();
        let mut d = OrientationDmp {
            tr: transformation,
            feedback,
            substeps,
            shape,
            start: IDENTITY,
            goal: IDENTITY,
            q: IDENTITY,
            eta: [0.0; 3],
            s,
            amp: [0.0; 3],
            extra: [0.0; 3],
            omega: [0.0; 3],
            domega: [0.0; 3],
            forcing: ForcingCache::new(3),
            clock: Clock::default(),
            steps: 0,
        };
        d.refresh_outputs();
        d
    }
}

impl QuaternionDmp {
    /// A DMP with zero weights at start = goal = identity.
    pub fn new(params: &QuaternionParams) -> Result<Self> {
        params.validate()?;
        let tau = params.transformation.tau;
        let s_min = canonical::discrete_phase_at(tau, params.gamma, tau);
        let basis = GaussianBasis::new(params.n_basis, s_min, params.overlap)?;
        let shape = DiscreteShape {
            gamma: params.gamma,
            formulation: params.formulation,
            basis,
            weights: vec![0.0; 3 * params.n_basis],
            start: vec![0.0; 3],
            model: ForcingModel::Rbf,
        };
        Ok(OrientationDmp::from_shape(
            params.transformation,
            params.feedback,
            params.substeps,
            shape,
        ))
    }

    /// The parameters this DMP would be rebuilt from.
    pub fn params(&self) -> QuaternionParams {
        QuaternionParams {
            n_basis: self.n_basis(),
            transformation: self.tr,
            gamma: self.shape.gamma,
            formulation: self.shape.formulation,
            overlap: self.shape.basis.overlap(),
            feedback: self.feedback,
            substeps: self.substeps,
        }
    }

    /// Nominal duration (s) of the learned movement at the current tau (as
    /// [`crate::dmp::DiscreteDmp::duration`]).
    pub fn duration(&self) -> f64 {
        canonical::discrete_time_of(self.shape.basis.s_min(), self.shape.gamma, self.tr.tau)
    }
}

impl<S: Shape> OrientationDmp<S> {
    /// Kernels per rotation component.
    pub fn n_basis(&self) -> usize {
        self.shape.n_basis()
    }

    /// The learned shape (kernels, weights; a discrete one's formulation).
    pub fn shape(&self) -> &S {
        &self.shape
    }

    /// Transformation gains and tau.
    pub fn transformation(&self) -> &Transformation {
        &self.tr
    }

    /// Sets the gains and tau (temporal scaling: doubling tau plays the same path twice as
    /// slowly).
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

    /// Feedback gains (`alpha_err`, `gamma_err` in 1/rad^2).
    pub fn feedback(&self) -> &Feedback {
        &self.feedback
    }

    /// Sets the feedback gains.
    pub fn set_feedback(&mut self, feedback: Feedback) -> Result<()> {
        feedback.validate()?;
        self.feedback = feedback;
        Ok(())
    }

    /// Sub-steps per step.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// Sets the sub-steps per step.
    pub fn set_substeps(&mut self, substeps: usize) -> Result<()> {
        check_substeps(substeps)?;
        self.substeps = substeps;
        Ok(())
    }

    /// Weights, `3 x n_basis` row-major (one row per rotation component).
    pub fn weights(&self) -> &[f64] {
        self.shape.weights()
    }

    /// Replaces the weights (`3 * n_basis` finite values).
    pub fn set_weights(&mut self, weights: &[f64]) -> Result<()> {
        check::len("weights", weights, 3 * self.n_basis())?;
        check::all_finite("weights", weights)?;
        self.shape.weights_mut().copy_from_slice(weights);
        self.refresh_outputs();
        Ok(())
    }

    /// Goal orientation `g` (unit quaternion, w x y z).
    pub fn goal(&self) -> &Quat {
        &self.goal
    }

    /// Changes the goal, also mid-movement. `goal` must be a unit quaternion (see
    /// [`super::NORM_TOLERANCE`]); of `goal` and `-goal` (the same rotation) the one in the
    /// hemisphere of the current goal is kept, so a small change of the goal is a small change
    /// of the movement whatever sign the caller's source gave it.
    pub fn set_goal(&mut self, goal: &[f64]) -> Result<()> {
        let g = unit("goal", goal)?;
        self.goal = closest(&g, &self.goal);
        self.refresh_amplitude();
        self.refresh_outputs();
        Ok(())
    }

    /// Start `q0` of the current movement.
    pub fn start(&self) -> &Quat {
        &self.start
    }

    /// Restarts at `start` (default: the last start), towards `goal` (default: unchanged), with
    /// angular velocity `omega` (rad/s, world frame, default 0); phase 1, time 0. A new start or
    /// goal is flipped to the hemisphere of the one it replaces (as in [`Self::set_goal`]).
    pub fn reset(
        &mut self,
        start: Option<&[f64]>,
        goal: Option<&[f64]>,
        omega: Option<&[f64]>,
    ) -> Result<()> {
        let start = start.map(|s| unit("start", s)).transpose()?;
        let goal = goal.map(|g| unit("goal", g)).transpose()?;
        if let Some(w) = omega {
            check::state_vector("omega", w, 3)?;
        }
        if let Some(s) = start {
            self.start = closest(&s, &self.start);
        }
        if let Some(g) = goal {
            self.goal = closest(&g, &self.goal);
        }
        self.q = self.start;
        let tau = self.tr.tau;
        self.eta = match omega {
            Some(w) => [tau * w[0], tau * w[1], tau * w[2]],
            None => [0.0; 3],
        };
        self.s = self.shape.initial_phase();
        self.extra = [0.0; 3];
        self.clock = Clock::default();
        self.steps = 0;
        self.refresh_amplitude();
        self.refresh_outputs();
        Ok(())
    }

    /// Current orientation `q` (unit quaternion, w x y z).
    pub fn orientation(&self) -> &Quat {
        &self.q
    }

    /// Angular velocity `omega = (eta + alpha_err e) / tau` (rad/s, world frame) after the last
    /// step.
    pub fn angular_velocity(&self) -> &[f64; 3] {
        &self.omega
    }

    /// Angular acceleration `eta' / tau` (rad/s^2) of the transformation system at the current
    /// state (the feedback term's rate not included, as for the position DMPs).
    pub fn angular_acceleration(&self) -> &[f64; 3] {
        &self.domega
    }

    /// Scaled angular velocity `eta` (rad).
    pub fn eta(&self) -> &[f64; 3] {
        &self.eta
    }

    /// Phase: `s` (eq 4) of a discrete DMP, `phi` (rad, eq 8) of a periodic one.
    pub fn phase(&self) -> f64 {
        self.s
    }

    /// Time (s) since the last reset.
    pub fn time(&self) -> f64 {
        self.clock.time()
    }

    /// Advances by `dt` (s). `measured` (a unit quaternion, w x y z) is the measured orientation
    /// `q~` of the feedback (flipped to the hemisphere of `q`, so the error is the short way
    /// round); without it the DMP runs open loop. Never allocates.
    pub fn step(&mut self, dt: f64, measured: Option<&[f64]>) -> Result<()> {
        check_dt(dt)?;
        let m = measured.map(|m| unit("measured", m)).transpose()?;
        let h = dt / self.substeps as f64;
        for _ in 0..self.substeps {
            let slow = self.advance(h, self.s, m.as_ref());
            self.s += h * self.shape.phase_rate(self.s, self.tr.tau, slow);
            self.clock.tick(h);
        }
        self.finish_step(m.as_ref())
    }

    /// One sub-step of `h` of `eta` and `q` at phase `s` (the phase is the caller's to
    /// advance); returns the phase slowing `gamma_err |e|^2` of the state it started from.
    #[inline]
    pub(crate) fn advance(&mut self, h: f64, s: f64, measured: Option<&Quat>) -> f64 {
        let slow = self.feedback_terms(measured);
        self.advance_with_extra(h, s);
        slow
    }

    /// One sub-step of `h` of `eta` and `q` at phase `s` with the extra angular term already in
    /// `extra` (rad: the feedback `alpha_err e`, or a pose team's coupling `kappa_R c^R`,
    /// [`crate::pose_team`]): `q <- exp(h/(2 tau) (eta + extra)) q` after the `eta` update.
    #[inline]
    pub(crate) fn advance_with_extra(&mut self, h: f64, s: f64) {
        let eg = error(&self.goal, &self.q);
        let mut f = [0.0; 3];
        match self.forcing.first() {
            Some(c) if s.to_bits() == self.s.to_bits() => f.copy_from_slice(c),
            _ => self.shape.forcing_all(&[s; 3], &self.amp, &self.tr, &mut f),
        }
        self.forcing.invalidate();
        let inv_tau = 1.0 / self.tr.tau;
        let (alpha, beta) = (self.tr.alpha, self.tr.beta);
        let mut v = [0.0; 3];
        for k in 0..3 {
            let deta = (alpha * (beta * eg[k] - self.eta[k]) + f[k]) * inv_tau;
            self.eta[k] += h * deta;
            v[k] = 0.5 * h * (self.eta[k] + self.extra[k]) * inv_tau;
        }
        self.q = renormalise(&mul(&exp(&v), &self.q));
    }

    /// Sets `extra = alpha_err e` from the measurement at the current `q` and returns
    /// `gamma_err |e|^2` (both 0 without a measurement).
    #[inline]
    fn feedback_terms(&mut self, measured: Option<&Quat>) -> f64 {
        match measured {
            Some(m) => {
                let e = error(&closest(m, &self.q), &self.q);
                let fb = self.feedback;
                self.extra = e.map(|v| fb.alpha_err * v);
                fb.gamma_err * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
            }
            None => {
                self.extra = [0.0; 3];
                0.0
            }
        }
    }

    /// The outputs after a step (the extra term with the held measurement at the new `q`), the
    /// step count and the divergence check.
    pub(crate) fn finish_step(&mut self, measured: Option<&Quat>) -> Result<()> {
        self.feedback_terms(measured);
        self.steps += 1;
        self.refresh_outputs();
        self.check_state()
    }

    pub(crate) fn check_state(&self) -> Result<()> {
        let blocks: [(&str, &[f64]); 5] = [
            ("q", &self.q),
            ("phase", std::slice::from_ref(&self.s)),
            ("eta", &self.eta),
            ("omega", &self.omega),
            ("domega", &self.domega),
        ];
        for (what, v) in blocks {
            if let Some(k) = crate::check::first_out_of_bounds(v) {
                return Err(Error::Divergence {
                    step: self.steps,
                    agent: 0,
                    what: format!("{what}[{k}]"),
                    value: v[k],
                });
            }
        }
        Ok(())
    }

    pub(crate) fn refresh_amplitude(&mut self) {
        self.amp = error(&self.goal, &self.start);
    }

    /// Angular velocity, acceleration and the forcing cache at the current state.
    pub(crate) fn refresh_outputs(&mut self) {
        let eg = error(&self.goal, &self.q);
        let out = self.forcing.store();
        self.shape
            .forcing_all(&[self.s; 3], &self.amp, &self.tr, out);
        let inv_tau = 1.0 / self.tr.tau;
        for k in 0..3 {
            self.omega[k] = (self.eta[k] + self.extra[k]) * inv_tau;
            self.domega[k] =
                (self.tr.alpha * (self.tr.beta * eg[k] - self.eta[k]) + out[k]) * inv_tau * inv_tau;
        }
    }

    /// Runs `n_steps` steps of `dt` open loop and records every sample, the current one first.
    pub fn rollout(&mut self, dt: f64, n_steps: usize) -> Result<OrientationRollout> {
        check_dt(dt)?;
        let rows = crate::dmp::check_record_size(n_steps, OrientationRollout::WIDTH)?;
        let mut out = OrientationRollout::with_capacity(rows);
        self.rollout_start(&mut out);
        self.rollout_span(dt, n_steps, &mut out)?;
        Ok(out)
    }

    /// The first row of a rollout (the current state).
    pub fn rollout_start(&self, out: &mut OrientationRollout) {
        out.push(self);
    }

    /// `n` more open-loop steps of `dt`, each recorded (a rollout in chunks has the bits of one
    /// call).
    pub fn rollout_span(&mut self, dt: f64, n: usize, out: &mut OrientationRollout) -> Result<()> {
        for _ in 0..n {
            self.step(dt, None)?;
            out.push(self);
        }
        Ok(())
    }
}
