//! [`PoseDmp`]: a Cartesian pose DMP, position and orientation on one phase.
//!
//! The position part is a 3-DoF [`DiscreteDmp`] in the shared phase mode, whose phase is the
//! pose's one canonical system (eq 4); the orientation part is a [`QuaternionDmp`] that reads
//! that phase and never steps its own. Both have the same kernels, gains and tau. With tracking
//! feedback the phase is slowed by both errors (eq 14 on the pose):
//!
//! ```text
//! tau s' = -gamma s / (1 + gamma_p |x~ - x|^2 + gamma_r |2 log(q~ conj q)|^2)
//! ```
//!
//! with `gamma_p` in 1/m^2 (the position feedback's `gamma_err`) and `gamma_r` in 1/rad^2 (the
//! orientation feedback's): their ratio is the weighting of metres and radians, an orientation
//! error of 1 rad slowing the phase as much as a position error of `sqrt(gamma_r / gamma_p)` m
//! (at gamma_p = 1e4, gamma_r = 100: 1 rad counts as 0.1 m, 1 deg as 1.7 mm).
//!
//! One step of `h`: the orientation sub-step at the phase `s_k` the step starts from, then the
//! position DMP's semi-implicit Euler step, which advances the phase once with the slowing of
//! both errors at the start state: the same scheme as either part stepped alone, so without
//! feedback each part of a pose DMP moves bit for bit as it would alone (a 3-DoF
//! [`DiscreteDmp`] in the shared phase mode, a [`QuaternionDmp`]; `tests/orientation.rs`).

use super::dmp::{check_substeps, QuaternionDmp, QuaternionParams};
use super::learn::{OrientationDemo, OrientationFitReport};
use super::quaternion::{unit, Quat};
use crate::dmp::{
    Demo, DiscreteDmp, DiscreteParams, Execution, Feedback, FitOptions, FitReport, Formulation,
    PhaseMode, Transformation,
};
use crate::error::Result;
use crate::integrate::{check_dt, Scheme, StepConfig};

use super::rollout::PoseRollout;

/// Everything needed to build a [`PoseDmp`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PoseParams {
    /// Kernels per component (3 position, 3 rotation), >= 1.
    pub n_basis: usize,
    /// `alpha`, `beta`, `tau` of eq (1), shared by both parts.
    pub transformation: Transformation,
    /// `gamma` of eq (4).
    pub gamma: f64,
    /// The forcing formulation of both parts.
    pub formulation: Formulation,
    /// Kernel overlap, in (0, 1).
    pub overlap: f64,
    /// Position feedback: `alpha_err` dimensionless, `gamma_err` in 1/m^2.
    pub position_feedback: Feedback,
    /// Orientation feedback: `alpha_err` dimensionless, `gamma_err` in 1/rad^2.
    pub orientation_feedback: Feedback,
    /// Sub-steps per step.
    pub substeps: usize,
}

impl Default for PoseParams {
    /// The defaults of [`QuaternionParams`], no feedback.
    fn default() -> Self {
        let q = QuaternionParams::default();
        PoseParams {
            n_basis: q.n_basis,
            transformation: q.transformation,
            gamma: q.gamma,
            formulation: q.formulation,
            overlap: q.overlap,
            position_feedback: Feedback::default(),
            orientation_feedback: Feedback::default(),
            substeps: 1,
        }
    }
}

/// A Cartesian pose DMP (see the module docs).
#[derive(Debug, Clone)]
pub struct PoseDmp {
    pub(crate) position: DiscreteDmp,
    pub(crate) orientation: QuaternionDmp,
    pub(crate) substeps: usize,
}

/// What a pose fit found: the position part's report and the orientation part's.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseFitReport {
    /// The position fit ([`DiscreteDmp::fit`]).
    pub position: FitReport,
    /// The orientation fit ([`QuaternionDmp::fit`]).
    pub orientation: OrientationFitReport,
}

impl PoseDmp {
    /// At rest at the origin and the identity, zero weights.
    pub fn new(params: &PoseParams) -> Result<Self> {
        check_substeps(params.substeps)?;
        let position = DiscreteDmp::new(&DiscreteParams {
            n_dims: 3,
            n_basis: params.n_basis,
            transformation: params.transformation,
            gamma: params.gamma,
            formulation: params.formulation,
            overlap: params.overlap,
            execution: position_execution(params.position_feedback),
        })?;
        let orientation = QuaternionDmp::new(&QuaternionParams {
            n_basis: params.n_basis,
            transformation: params.transformation,
            gamma: params.gamma,
            formulation: params.formulation,
            overlap: params.overlap,
            feedback: params.orientation_feedback,
            substeps: 1,
        })?;
        Ok(PoseDmp {
            position,
            orientation,
            substeps: params.substeps,
        })
    }

    /// The parameters this DMP would be rebuilt from.
    pub fn params(&self) -> PoseParams {
        let q = self.orientation.params();
        PoseParams {
            n_basis: q.n_basis,
            transformation: q.transformation,
            gamma: q.gamma,
            formulation: q.formulation,
            overlap: q.overlap,
            position_feedback: self.position.execution().feedback,
            orientation_feedback: q.feedback,
            substeps: self.substeps,
        }
    }

    /// The position part.
    pub fn position_dmp(&self) -> &DiscreteDmp {
        &self.position
    }

    /// The orientation part.
    pub fn orientation_dmp(&self) -> &QuaternionDmp {
        &self.orientation
    }

    /// Learns both parts from one demonstration of times, positions (`T x 3`, m) and
    /// orientations; tau becomes its duration with `opts.tau_from_demo`. Both parts get the
    /// same kernels (they depend on the duration, gamma and tau only). Fails as a whole.
    pub fn fit(
        &mut self,
        positions: &[Demo],
        orientations: &[OrientationDemo],
        opts: &FitOptions,
    ) -> Result<PoseFitReport> {
        let mut trial = self.clone();
        let position = trial.position.fit(positions, opts)?;
        trial
            .orientation
            .set_tau(trial.position.transformation().tau)?;
        let orientation = trial.orientation.fit(
            orientations,
            &FitOptions {
                tau_from_demo: false,
                ..*opts
            },
        )?;
        trial.sync_phase();
        *self = trial;
        Ok(PoseFitReport {
            position,
            orientation,
        })
    }

    /// Tau (s) of both parts.
    pub fn tau(&self) -> f64 {
        self.orientation.transformation().tau
    }

    /// Sets tau (s) of both parts (temporal scaling).
    pub fn set_tau(&mut self, tau: f64) -> Result<()> {
        let mut trial = self.clone();
        trial.position.set_tau(tau)?;
        trial.orientation.set_tau(tau)?;
        *self = trial;
        Ok(())
    }

    /// Goal position (m) and orientation.
    pub fn goal(&self) -> (&[f64], &Quat) {
        (self.position.goal(), self.orientation.goal())
    }

    /// Changes either goal, also mid-movement (see [`QuaternionDmp::set_goal`] for the sign).
    pub fn set_goal(
        &mut self,
        position: Option<&[f64]>,
        orientation: Option<&[f64]>,
    ) -> Result<()> {
        if let Some(q) = orientation {
            unit("goal_orientation", q)?;
        }
        if let Some(p) = position {
            self.position.set_goal(p)?;
        }
        if let Some(q) = orientation {
            self.orientation.set_goal(q)?;
        }
        Ok(())
    }

    /// Restarts both parts (each argument as in [`DiscreteDmp::reset`] and
    /// [`QuaternionDmp::reset`]); nothing changes when one is refused.
    pub fn reset(
        &mut self,
        start_position: Option<&[f64]>,
        start_orientation: Option<&[f64]>,
        goal_position: Option<&[f64]>,
        goal_orientation: Option<&[f64]>,
    ) -> Result<()> {
        let mut trial = self.clone();
        trial.position.reset(start_position, goal_position, None)?;
        trial
            .orientation
            .reset(start_orientation, goal_orientation, None)?;
        *self = trial;
        Ok(())
    }

    /// Current position (m).
    pub fn position(&self) -> &[f64] {
        self.position.position()
    }

    /// Current orientation.
    pub fn orientation(&self) -> &Quat {
        self.orientation.orientation()
    }

    /// The one phase `s`.
    pub fn phase(&self) -> f64 {
        self.position.phase()[0]
    }

    /// Time (s) since the last reset.
    pub fn time(&self) -> f64 {
        self.position.time()
    }

    /// Sub-steps per step.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// Advances by `dt` (s) with optional measured position (m) and orientation for the
    /// feedback. Never allocates.
    pub fn step(
        &mut self,
        dt: f64,
        measured_position: Option<&[f64]>,
        measured_orientation: Option<&[f64]>,
    ) -> Result<()> {
        check_dt(dt)?;
        if let Some(m) = measured_position {
            crate::check::state_vector("measured_position", m, 3)?;
        }
        let mq = measured_orientation
            .map(|m| unit("measured_orientation", m))
            .transpose()?;
        let h = dt / self.substeps as f64;
        for _ in 0..self.substeps {
            let s = self.phase();
            let slow = self.orientation.advance(h, s, mq.as_ref());
            self.position.step_slowed(h, measured_position, slow)?;
            self.orientation.clock.tick(h);
            self.sync_phase();
        }
        self.orientation.finish_step(mq.as_ref())
    }

    /// The orientation part reports the pose's phase (it never integrates its own).
    fn sync_phase(&mut self) {
        self.orientation.s = self.position.phase()[0];
        self.orientation.refresh_outputs();
    }
}

fn position_execution(feedback: Feedback) -> Execution {
    Execution {
        phase_mode: PhaseMode::Shared,
        feedback,
        step: StepConfig {
            scheme: Scheme::SemiImplicitEuler,
            substeps: 1,
        },
    }
}

impl PoseDmp {
    /// Runs `n_steps` open-loop steps of `dt`, recording every sample, the current one first.
    pub fn rollout(&mut self, dt: f64, n_steps: usize) -> Result<PoseRollout> {
        check_dt(dt)?;
        let rows = crate::dmp::check_record_size(n_steps, PoseRollout::WIDTH)?;
        let mut out = PoseRollout::with_capacity(rows);
        self.rollout_start(&mut out);
        self.rollout_span(dt, n_steps, &mut out)?;
        Ok(out)
    }

    /// The first row of a rollout (the current state).
    pub fn rollout_start(&self, out: &mut PoseRollout) {
        out.push(self);
    }

    /// `n` more open-loop steps of `dt`, each recorded (chunks give the bits of one call).
    pub fn rollout_span(&mut self, dt: f64, n: usize, out: &mut PoseRollout) -> Result<()> {
        for _ in 0..n {
            self.step(dt, None, None)?;
            out.push(self);
        }
        Ok(())
    }

    /// Nominal duration (s) of the learned movement at the current tau.
    pub fn duration(&self) -> f64 {
        self.orientation.duration()
    }

    /// Replaces the weights of both parts (`3 x n_basis` each, row-major); nothing changes when
    /// either is refused.
    pub fn set_weights(&mut self, position: &[f64], orientation: &[f64]) -> Result<()> {
        let mut trial = self.clone();
        trial.position.set_weights(position)?;
        trial.orientation.set_weights(orientation)?;
        *self = trial;
        Ok(())
    }

    /// Sets the feedback gains of both parts (`position`: 1/m^2, `orientation`: 1/rad^2 for
    /// `gamma_err`).
    pub fn set_feedback(&mut self, position: Feedback, orientation: Feedback) -> Result<()> {
        position.validate()?;
        orientation.validate()?;
        self.position.set_execution(position_execution(position))?;
        self.orientation.set_feedback(orientation)
    }
}
