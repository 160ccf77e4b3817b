//! The closed loop of the paper's Fig. 1 in simulation:
//!
//! ```text
//! measured grip positions --> DMP team (coupling eqs 16-17 from measured positions)
//!        ^                          | desired x, x', x''
//!        |                          v
//!   rapier scene  <-- force --  impedance eq (11)
//! ```
//!
//! with the timeline's cooperation switches turning the team's coupling off and on (Fig. 5).
//!
//! Timing, per step `k` (time `t_k = k dt`): the scene's measured positions at `t_k` are read, the
//! cooperation state at `t_k` is handed to the planner, the planner's state at `t_k` is the desired
//! state the scene tracks over `[t_k, t_k + dt)`, then the planner advances by `dt` with the
//! positions measured at `t_k`. Both sides advance explicitly from the same information.
//!
//! The planner is anything implementing [`DesiredSource`]; its methods mirror the team
//! integrator's, and [`crate::team::Team`] implements it by forwarding (`step(dt,
//! Some(measured))`, coupling from the measured positions). A planner that also exposes its
//! phases and coupling terms can be traced step by step ([`Experiment::trace_planner`],
//! [`PlannerTrace`]).
//!
//! [`Experiment`] is the loop; [`super::run_experiment_with`] builds the scene, runs the loop
//! for a duration with the given [`super::ExperimentOptions`] and hands back what it recorded,
//! also on an error. The Python bindings' `run_experiment` is that function.

use nalgebra::Vector3;

use super::stepping::Scene;
use super::trace::PlannerTrace;
use crate::dmp::{Dmp, Shape};
use crate::error::{check, Error, Result};
use crate::impedance::DesiredState;
use crate::team::{CouplingSource, Team};

/// A planner of desired trajectories for the scene's N end-effectors, e.g. the cooperative DMP
/// team.
///
/// State is flat, agent-major: agent `i`'s coordinate `d` is entry `i * dims() + d`, with
/// `dims()` in `1..=3`. Its coordinates are the first `dims()` world axes; the other axes of the
/// desired state stay at the scene's start position, at rest.
pub trait DesiredSource {
    /// Number of agents; must be the scene's N end-effectors.
    fn agents(&self) -> usize;
    /// Workspace dimension `n` of the planner (1, 2 or 3).
    fn dims(&self) -> usize;
    /// Turns the coupling between the agents on or off (eqs 16-17 with or without
    /// `kappa`, `eta`), at once (`ramp = 0`) or over `ramp` seconds.
    fn set_cooperation(&mut self, on: bool, ramp: f64) -> Result<()>;
    /// Advances by `dt` (s). `measured`: the grip positions (m, `N n` entries, flat) when the
    /// coupling comes from the robots, `None` when it comes from the planner's own states.
    fn step(&mut self, dt: f64, measured: Option<&[f64]>) -> Result<()>;
    /// Desired positions now (m, `N n`).
    fn positions(&self) -> &[f64];
    /// Desired velocities now (m/s, `N n`).
    fn velocities(&self) -> &[f64];
    /// Desired accelerations now (m/s², `N n`).
    fn accelerations(&self) -> &[f64];
    /// The planner's phases now (`N n`), for a [`PlannerTrace`]; `None` (the default) for a
    /// planner without phases, which cannot be traced.
    fn phases(&self) -> Option<&[f64]> {
        None
    }
    /// The coupling term c of eq (10) used over the last step (m, `N n`), for a
    /// [`PlannerTrace`]; `None` (the default) for a planner that does not expose it.
    fn coupling(&self) -> Option<&[f64]> {
        None
    }
    /// The internal part of the force the object exerted on each grip over the last step (N,
    /// `N n`), for a planner with force coupling (see [`crate::cooperative`]'s `force.rs`);
    /// ignored by default.
    fn set_forces(&mut self, forces: &[f64]) -> Result<()> {
        let _ = forces;
        Ok(())
    }
}

/// The cooperative DMP team (eqs 15-17) as the planner.
impl<S: Shape> DesiredSource for Team<S> {
    fn agents(&self) -> usize {
        self.n_agents()
    }
    fn dims(&self) -> usize {
        self.n_dims()
    }
    fn set_cooperation(&mut self, on: bool, ramp: f64) -> Result<()> {
        Team::set_cooperation(self, on, ramp)
    }
    fn step(&mut self, dt: f64, measured: Option<&[f64]>) -> Result<()> {
        Team::step(self, dt, measured)
    }
    fn positions(&self) -> &[f64] {
        Team::positions(self)
    }
    fn velocities(&self) -> &[f64] {
        Team::velocities(self)
    }
    fn accelerations(&self) -> &[f64] {
        Team::accelerations(self)
    }
    fn phases(&self) -> Option<&[f64]> {
        Some(Team::phases(self))
    }
    fn coupling(&self) -> Option<&[f64]> {
        Some(Team::coupling(self))
    }
    fn set_forces(&mut self, forces: &[f64]) -> Result<()> {
        Team::set_forces(self, forces)
    }
}

/// One DMP (eqs 1-3, with the feedback of eqs 12-14) as the planner of a single end-effector.
///
/// The measured position handed to [`DesiredSource::step`] is the DMP's measured `x~` of
/// eqs (13)-(14) (tracking feedback and phase slowing; open loop with zero `alpha_err` and
/// `gamma_err`); `None` runs it open loop. A single DMP has no neighbours, so
/// [`DesiredSource::set_cooperation`] changes nothing.
impl<S: Shape> DesiredSource for Dmp<S> {
    fn agents(&self) -> usize {
        1
    }
    fn dims(&self) -> usize {
        self.n_dims()
    }
    fn set_cooperation(&mut self, _on: bool, ramp: f64) -> Result<()> {
        check::non_negative("ramp", ramp)?;
        Ok(())
    }
    fn step(&mut self, dt: f64, measured: Option<&[f64]>) -> Result<()> {
        Dmp::step(self, dt, measured)
    }
    fn positions(&self) -> &[f64] {
        self.position()
    }
    fn velocities(&self) -> &[f64] {
        self.velocity()
    }
    fn accelerations(&self) -> &[f64] {
        self.acceleration()
    }
    fn phases(&self) -> Option<&[f64]> {
        Some(self.phase())
    }
}

/// A scene driven by a planner (see the module docs).
pub struct Experiment<S: DesiredSource> {
    scene: Scene,
    source: S,
    /// Measured positions handed to the planner, `N n` entries, reused every step.
    measured: Vec<f64>,
    /// The desired states handed to the scene, N, reused every step.
    desired: Vec<DesiredState>,
    /// Internal grip forces handed to the planner, `N n` entries, reused every step.
    forces: Vec<f64>,
    cooperation: Option<bool>,
    ramp: f64,
    coupling: CouplingSource,
    /// The planner's phases and coupling per step, when asked for.
    trace: Option<PlannerTrace>,
}

impl<S: DesiredSource> Experiment<S> {
    /// Couples `scene` and `source`; checks the planner's dimension and state lengths.
    pub fn new(scene: Scene, source: S) -> Result<Self> {
        let agents = scene.n_agents();
        if source.agents() != agents {
            return Err(Error::invalid(
                "source.agents()",
                format!("{agents} agents, one per end-effector"),
                source.agents(),
            ));
        }
        let n = source.dims();
        if !(1..=3).contains(&n) {
            return Err(Error::invalid("source.dims()", "1, 2 or 3", n));
        }
        let len = agents * n;
        check::len("source.positions()", source.positions(), len)?;
        check::len("source.velocities()", source.velocities(), len)?;
        check::len("source.accelerations()", source.accelerations(), len)?;
        let desired = (0..agents)
            .map(|k| DesiredState::at_rest(scene.position(k)))
            .collect();
        Ok(Self {
            scene,
            source,
            measured: vec![0.0; len],
            desired,
            forces: vec![0.0; len],
            cooperation: None,
            ramp: 0.0,
            coupling: CouplingSource::Measured,
            trace: None,
        })
    }

    /// Where the planner's coupling term comes from:
    ///
    /// - [`CouplingSource::Measured`] (default): from the grip positions measured at the start of
    ///   each step. A push or a hand on one arm reaches the other arms' DMPs (Figs. 4, 5). With a
    ///   rigid beam between the grips the measured distance hardly changes, so this coupling
    ///   cannot straighten plans that disagree with the formation.
    /// - [`CouplingSource::Planned`]: from the planner's own desired positions, as in eqs (16)-(17)
    ///   read literally. The plans are kept in formation before the impedance ever sees them,
    ///   which is what lowers the internal force on a carried beam (Section IV-D, Fig. 6); the
    ///   planner gets no measurement.
    pub fn set_coupling(&mut self, coupling: CouplingSource) {
        self.coupling = coupling;
    }

    /// How the timeline's cooperation switches reach the planner: at once (`0`, the default,
    /// as in the paper's Fig. 5) or as a linear ramp over `ramp` seconds (s, >= 0).
    pub fn set_cooperation_ramp(&mut self, ramp: f64) -> Result<()> {
        self.ramp = check::non_negative("ramp", ramp)?;
        Ok(())
    }

    /// Records the planner's phases and coupling terms from the next step on (see
    /// [`PlannerTrace`]), with room for `steps` rows. Refused for a planner that exposes no
    /// phases or coupling ([`DesiredSource::phases`], [`DesiredSource::coupling`]) or exposes
    /// them with another length than `N n`.
    pub fn trace_planner(&mut self, steps: usize) -> Result<()> {
        let n = self.source.dims();
        let len = self.scene.n_agents() * n;
        let expected = format!("{len} values (a planner that exposes them, to be traced)");
        match self.source.phases() {
            Some(p) => check::len("source.phases()", p, len)?,
            None => return Err(Error::invalid("source.phases()", expected, "None")),
        }
        match self.source.coupling() {
            Some(c) => check::len("source.coupling()", c, len)?,
            None => return Err(Error::invalid("source.coupling()", expected, "None")),
        }
        self.trace = Some(PlannerTrace::for_agents(self.scene.n_agents(), n, steps));
        Ok(())
    }

    /// The planner's trace so far, if [`Experiment::trace_planner`] was called.
    pub fn trace(&self) -> Option<&PlannerTrace> {
        self.trace.as_ref()
    }

    /// One step of the closed loop.
    pub fn step(&mut self) -> Result<()> {
        let n = self.source.dims();
        let on = self.scene.cooperation_on();
        if self.cooperation != Some(on) {
            // The first step always tells the planner, so its state matches the timeline's.
            let ramp = if self.cooperation.is_none() {
                0.0
            } else {
                self.ramp
            };
            self.source.set_cooperation(on, ramp)?;
            self.cooperation = Some(on);
        }
        for k in 0..self.scene.n_agents() {
            let x = self.scene.position(k);
            self.measured[k * n..(k + 1) * n].copy_from_slice(&x.as_slice()[..n]);
        }
        let start = &self.scene.config().start;
        let (xs, vs, accs) = (
            self.source.positions(),
            self.source.velocities(),
            self.source.accelerations(),
        );
        for (k, d) in self.desired.iter_mut().enumerate() {
            *d = DesiredState::at_rest(start[k]);
            d.x.as_mut_slice()[..n].copy_from_slice(&xs[k * n..(k + 1) * n]);
            d.v = embed(&vs[k * n..(k + 1) * n]);
            d.a = embed(&accs[k * n..(k + 1) * n]);
        }
        self.scene.step(&self.desired)?;
        self.hand_forces(n)?;
        let measured = match self.coupling {
            CouplingSource::Measured => Some(self.measured.as_slice()),
            CouplingSource::Planned => None,
        };
        if let (Some(trace), Some(phase)) = (&mut self.trace, self.source.phases()) {
            trace.push_phase(phase);
        }
        let result = self.source.step(self.scene.config().dt, measured);
        // Also on a failed step: the scene has recorded this step's row already.
        if let (Some(trace), Some(c)) = (&mut self.trace, self.source.coupling()) {
            trace.push_coupling(c);
        }
        result
    }

    /// Hands the planner the internal grip forces of the step just taken: per edge `(i, j)` of
    /// the grip graph with tension `t` (N), `t u` on grip `i` and `-t u` on grip `j`, `u` the
    /// unit vector from grip `i` to grip `j` now (the internal part of point grips' forces as
    /// tensions, [`crate::grasp::PointGrasp`]). Two grips: `t` the beam's axial tension. Zero
    /// without an object.
    fn hand_forces(&mut self, n: usize) -> Result<()> {
        let Some(record) = self.scene.latest_ref() else {
            return Ok(());
        };
        self.forces.iter_mut().for_each(|f| *f = 0.0);
        for (&(i, j), &t) in self.scene.edges().iter().zip(&record.tensions) {
            let d = self.scene.position(j) - self.scene.position(i);
            let len = d.norm();
            let u = if len > 0.0 { d / len } else { Vector3::zeros() };
            for k in 0..n {
                self.forces[i * n + k] += t * u[k];
                self.forces[j * n + k] -= t * u[k];
            }
        }
        self.source.set_forces(&self.forces)
    }

    /// Runs `steps` steps.
    pub fn run(&mut self, steps: usize) -> Result<()> {
        (0..steps).try_for_each(|_| self.step())
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The planner.
    pub fn source(&self) -> &S {
        &self.source
    }

    /// Scene and planner, taken apart.
    pub fn into_parts(self) -> (Scene, S) {
        (self.scene, self.source)
    }

    /// Scene, planner and the planner's trace (if traced), taken apart.
    pub fn into_parts_traced(self) -> (Scene, S, Option<PlannerTrace>) {
        (self.scene, self.source, self.trace)
    }
}

/// The first `n` world axes from `values`, zero elsewhere.
fn embed(values: &[f64]) -> Vector3<f64> {
    let mut v = Vector3::zeros();
    v.as_mut_slice()[..values.len()].copy_from_slice(values);
    v
}
