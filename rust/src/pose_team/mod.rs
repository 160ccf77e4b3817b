//! The cooperative pose team: N pose DMPs whose positions are coupled by the formation law of
//! eqs (15)-(17) and whose orientations are coupled by its rotational twin (an extension of the
//! paper, issue 17; the derivation is in `docs/pose_coupling.md`).
//!
//! For agent `i` with position `x_i` (m), orientation `q_i` (unit quaternion, w x y z), one phase
//! `s_i` and the cooperation terms `c_i` (m, eq 10) and `c^R_i` (rad, [`crate::cooperative`]'s
//! `orientation.rs`: `c^R_i = sum_j delta_ij 2 log(q_j q_ij conj(q_i))`, edge `(i, j)` wanting
//! `conj(q_j) q_i = q_ij`):
//!
//! ```text
//! tau z_i'   = alpha (beta (g_i - x_i) - z_i) + f_i(s_i)                        (15)
//! tau x_i'   = z_i + kappa c_i                                                  (16)
//! tau eta_i' = alpha (beta 2 log(G_i conj q_i) - eta_i) + f^R_i(s_i)            (15, Ude)
//! tau omega_i = eta_i + kappa_R c^R_i,   q_i' = omega_i q_i / 2                 (16, rotational)
//! tau s_i'   = -gamma s_i / (1 + eta |c_i|^2 + eta L^2 |c^R_i|^2)              (17, pose error)
//! ```
//!
//! `G_i` the goal orientation, `eta_i` (rad) the scaled angular velocity, `omega_i` (rad/s,
//! world frame), `kappa_R` (dimensionless) and `L` (m/rad) from [`OrientationCoupling`]. The
//! position lines are *the* cooperative law ([`crate::team::Team`], which this team holds and
//! steps): with per-DoF gains `eta |c_i|^2` reads `sum_k eta_ik c_ik^2` and the orientation term
//! uses the mean of the agent's three `eta_ik`. The phase is shared by the position DoFs (one
//! phase per pose, [`crate::dmp::PhaseMode::Shared`]), and the orientation part reads it.
//!
//! ## One step of `h`
//!
//! As a lone [`crate::orientation::PoseDmp`]: each agent's orientation sub-step at the phase the
//! step starts from, with `c^R` of the start state (`q <- exp(h/(2 tau) (eta + kappa_R c^R)) q`
//! after the `eta` update: `q` never leaves the sphere), then the position team's step (its own
//! scheme, semi-implicit Euler or RK4) with the orientation slowing `eta L^2 |c^R_i|^2` of the
//! start state added to each agent's phase slowing. The cooperation switch
//! ([`PoseTeam::set_cooperation`]) scales `kappa_R` and the orientation slowing with `kappa` and
//! `eta`.
//!
//! ## Exactly today's team
//!
//! With [`OrientationCoupling::off`] (or `L = 0`: positions then do not see orientations at all)
//! the positions, velocities and phases are bit for bit those of a [`crate::team::Team`] of the
//! pose DMPs' position parts with the same formation, cooperation and execution
//! (`tests/pose_team.rs`): the slowing is not added at all, not added as zero.
//!
//! ## Relative positions
//!
//! With [`PoseTeam::set_relative_positions`] each edge wants a relative *position* `x_i - x_j =
//! R(q_j) p_ij` (a rigid grasp) instead of a distance: the position team's planned coupling
//! becomes `c_i = -sum_j delta_ij (x_i - x_j - o_ij)` ([`Formation::offset_coupling_into`]),
//! `o_ij` the mean of `R(q_j) p_ij` and `R(q_i conj(q_ij)) p_ij` at the state each step starts
//! from. Off (`None`, the default), the positions are a [`Team`]'s, bit for bit.
//!
//! ## Equilibria
//!
//! At `s = 0`, `eta_i* = beta 2 log(G_i conj q_i*)` and `eta_i* = -kappa_R c^R_i(q*)`, so
//!
//! ```text
//! 2 log(G_i conj q_i*) = -(kappa_R / beta) c^R_i(q*)        (eq 20, rotational)
//! ```
//!
//! independent of the positions' eq (20): [`crate::equilibria::find_orientation_equilibria`]
//! solves it ([`PoseTeam::orientation_equilibria`] with this team's gains).

mod rollout;

pub use rollout::PoseTeamRollout;

use crate::cooperative::{
    orientation_coupling_into, relative_from_flat, relative_from_goals, relative_orientation_error,
    Cooperation, OrientationCoupling,
};
use crate::dmp::{DiscreteShape, Execution, PhaseMode};
use crate::equilibria::{Gains, OrientationEquilibrium, SolverOptions};
use crate::error::{Error, Result};
use crate::formation::Formation;
use crate::integrate::check_dt;
use crate::orientation::{PoseDmp, Quat, QuaternionDmp};
use crate::team::Team;

/// N cooperative pose DMPs (see the module docs).
#[derive(Debug, Clone)]
pub struct PoseTeam {
    /// The positions: exactly a [`Team`] of the pose DMPs' position parts.
    team: Team<DiscreteShape>,
    /// The orientation parts, one per agent, each reading its agent's phase from `team`.
    orient: Vec<QuaternionDmp>,
    coupling: OrientationCoupling,
    /// `q_ij` per edge of the formation, in its order.
    relative: Vec<Quat>,
    /// The orientations, one per agent (copied from `orient` after each step, for `c^R`).
    q: Vec<Quat>,
    /// `c^R` (rad) at the current state, one per agent.
    c_rot: Vec<[f64; 3]>,
    /// The orientation slowing of the coming step, one per agent.
    load: Vec<f64>,
    /// `p_ij` per edge (m, agent `j`'s frame) of the displacement coupling, or `None` for the
    /// distance coupling of eq (10) (see [`PoseTeam::set_relative_positions`]).
    relative_positions: Option<Vec<[f64; 3]>>,
    /// `o_ij` (m, world) per edge at the current state, flat `3 E`: what the position team's
    /// coupling wants `x_i - x_j` to be.
    offsets: Vec<f64>,
}

/// `v` turned by the unit quaternion `q` (w, x, y, z): `q v conj(q)`.
fn rotate(q: &Quat, v: &[f64; 3]) -> [f64; 3] {
    let (w, u) = (q[0], [q[1], q[2], q[3]]);
    let cross = |a: &[f64; 3], b: &[f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let t = cross(&u, v).map(|c| 2.0 * c);
    let ut = cross(&u, &t);
    [0, 1, 2].map(|k| v[k] + w * t[k] + ut[k])
}

impl PoseTeam {
    /// A team of one [`PoseDmp`] per agent of `formation` (3-D), the position coupling
    /// `cooperation` (eqs 16-17), the orientation coupling `orientation` and the execution
    /// settings of the position team (`exec.phase_mode` must be `Shared`: one phase per pose;
    /// `exec.step.substeps` must be 1: step with a smaller `dt` instead). The edges' relative
    /// orientations are taken from the goals (`q_ij = conj(G_j) G_i`); set others with
    /// [`PoseTeam::set_relative_orientations`]. Every agent starts at its DMP's start pose. As a
    /// [`Team`] does with its DMPs' executions, the team's settings replace the pose DMPs' own
    /// feedback and substeps (the team runs planned: no tracking feedback).
    pub fn new(
        poses: &[PoseDmp],
        formation: Formation,
        cooperation: Cooperation,
        orientation: OrientationCoupling,
        exec: Execution,
    ) -> Result<Self> {
        let positions: Vec<_> = poses.iter().map(|p| p.position_dmp().clone()).collect();
        Self::check_execution(&exec)?;
        if formation.n_dims() != 3 {
            return Err(Error::invalid(
                "formation",
                "a formation in 3 dimensions (poses)",
                format!("n_dims = {}", formation.n_dims()),
            ));
        }
        let team = Team::new(&positions, formation, cooperation, exec)?;
        let orient: Vec<QuaternionDmp> =
            poses.iter().map(|p| p.orientation_dmp().clone()).collect();
        let goals: Vec<Quat> = orient.iter().map(|o| *o.goal()).collect();
        let relative = relative_from_goals(team.formation(), &goals);
        let mut out = Self::assemble(team, orient, orientation, relative)?;
        out.reset()?;
        Ok(out)
    }

    fn check_execution(exec: &Execution) -> Result<()> {
        if exec.phase_mode != PhaseMode::Shared {
            return Err(Error::invalid(
                "exec.phase_mode",
                "Shared (one phase per pose)",
                format!("{:?}", exec.phase_mode),
            ));
        }
        if exec.step.substeps != 1 {
            return Err(Error::invalid(
                "exec.step.substeps",
                "1 for a pose team (step with a smaller dt instead)",
                exec.step.substeps,
            ));
        }
        Ok(())
    }

    /// A pose team from its parts as they stand (a loaded one: the position team and the
    /// orientation DMPs with their states), checked as [`PoseTeam::new`] checks them; the
    /// orientation parts then read their agents' phases and `c^R` of the current state.
    pub(crate) fn assemble(
        team: Team<DiscreteShape>,
        orient: Vec<QuaternionDmp>,
        coupling: OrientationCoupling,
        relative: Vec<Quat>,
    ) -> Result<Self> {
        coupling.validate()?;
        Self::check_execution(team.execution())?;
        if team.n_dims() != 3 {
            return Err(Error::invalid(
                "formation",
                "a formation in 3 dimensions (poses)",
                format!("n_dims = {}", team.n_dims()),
            ));
        }
        if orient.len() != team.n_agents() {
            return Err(Error::invalid(
                "poses",
                format!(
                    "one pose DMP per agent of the formation ({})",
                    team.n_agents()
                ),
                format!("{} pose DMPs", orient.len()),
            ));
        }
        if relative.len() != team.formation().edges().len() {
            return Err(Error::invalid(
                "relative",
                format!(
                    "one quaternion per edge ({})",
                    team.formation().edges().len()
                ),
                format!("{} quaternions", relative.len()),
            ));
        }
        let n = orient.len();
        let mut out = PoseTeam {
            team,
            orient,
            coupling,
            relative,
            q: vec![[1.0, 0.0, 0.0, 0.0]; n],
            c_rot: vec![[0.0; 3]; n],
            load: vec![0.0; n],
            relative_positions: None,
            offsets: Vec::new(),
        };
        out.refresh_orientation();
        Ok(out)
    }

    /// The orientation DMPs as they stand in the team (saving).
    pub(crate) fn orientation_parts(&self) -> &[QuaternionDmp] {
        &self.orient
    }

    /// Restarts every agent at its DMP's start pose, at rest, phases at 1, time 0 (goals and
    /// relative orientations unchanged).
    pub fn reset(&mut self) -> Result<()> {
        self.team.reset(None, None)?;
        for o in &mut self.orient {
            o.reset(None, None, None)?;
        }
        self.refresh_orientation();
        Ok(())
    }

    /// Restarts with the given start orientations (one unit quaternion per agent, flat `4 N`,
    /// w x y z; positions at their DMPs' starts): e.g. a perturbed team.
    pub fn reset_orientations(&mut self, starts: &[f64]) -> Result<()> {
        let n = self.orient.len();
        if starts.len() != 4 * n {
            return Err(Error::invalid(
                "starts",
                format!("one quaternion (w, x, y, z) per agent: {} values", 4 * n),
                format!("{} values", starts.len()),
            ));
        }
        let qs: Vec<Quat> = starts
            .chunks_exact(4)
            .enumerate()
            .map(|(i, q)| crate::orientation::unit(&format!("starts[{i}]"), q))
            .collect::<Result<_>>()?;
        self.team.reset(None, None)?;
        for (o, q) in self.orient.iter_mut().zip(&qs) {
            o.reset(Some(q), None, None)?;
        }
        self.refresh_orientation();
        Ok(())
    }

    /// Agents N.
    pub fn n_agents(&self) -> usize {
        self.orient.len()
    }

    /// The position team (formation, gains, positions, phases, coupling `c`).
    pub fn team(&self) -> &Team<DiscreteShape> {
        &self.team
    }

    /// The formation graph (its edges carry the relative orientations too).
    pub fn formation(&self) -> &Formation {
        self.team.formation()
    }

    /// Agent `i`'s orientation DMP as it stands in the team (`i < N`).
    pub fn orientation_dmp(&self, i: usize) -> Result<&QuaternionDmp> {
        self.orient.get(i).ok_or_else(|| {
            Error::invalid(
                "i",
                format!("an agent of the team (0..{})", self.n_agents()),
                i,
            )
        })
    }

    /// The orientation coupling (gain `kappa_R`, length scale `L`).
    pub fn orientation_coupling(&self) -> OrientationCoupling {
        self.coupling
    }

    /// Sets the orientation coupling, effective from the next step.
    pub fn set_orientation_coupling(&mut self, coupling: OrientationCoupling) -> Result<()> {
        coupling.validate()?;
        self.coupling = coupling;
        self.refresh_orientation();
        Ok(())
    }

    /// The relative orientations `q_ij` (one per edge, formation edge order).
    pub fn relative_orientations(&self) -> &[Quat] {
        &self.relative
    }

    /// Sets the relative orientations (flat `4 E`, w x y z, one unit quaternion per edge in
    /// [`Formation::edges`] order: `q_ij` with `i < j`, agent `i` seen from agent `j`'s frame),
    /// e.g. from the grasp geometry on the object. Each is normalised within
    /// [`crate::orientation::NORM_TOLERANCE`] and refused beyond it.
    pub fn set_relative_orientations(&mut self, relative: &[f64]) -> Result<()> {
        self.relative = relative_from_flat(self.team.formation(), relative)?;
        self.refresh_orientation();
        Ok(())
    }

    /// The relative positions `p_ij` of the displacement coupling (m, one per edge, agent `j`'s
    /// frame), `None` with the distance coupling of eq (10).
    pub fn relative_positions(&self) -> Option<&[[f64; 3]]> {
        self.relative_positions.as_deref()
    }

    /// Couples the positions towards a relative *position* per edge instead of a distance
    /// (`docs/pose_coupling.md`): edge `(i, j)`, `i < j`, wants agent `i` at `p_ij` (m) in agent
    /// `j`'s frame, `x_i - x_j = R(q_j) p_ij`, as a rigid grasp holds it, so that the coupling
    /// also pulls across the edge. Each step's coupling takes the frame the two plans agree on
    /// best, `o_ij = (R(q_j) + R(q_i conj(q_ij))) p_ij / 2` at the state the step starts from
    /// (the frames do not feel this coupling; the orientation coupling holds them together),
    /// and uses `c_i = -sum_j delta_ij (x_i - x_j - o_ij)` in eqs (16)-(17) in place of eq
    /// (10). `relative`: flat `3 E` (edge order), finite; `None` returns to eq (10), this
    /// team's positions exactly those of a [`Team`] again (bit for bit).
    ///
    /// # Errors
    /// A length other than `3 E`, a non-finite value.
    pub fn set_relative_positions(&mut self, relative: Option<&[f64]>) -> Result<()> {
        let edges = self.team.formation().edges().len();
        match relative {
            None => {
                self.relative_positions = None;
                self.offsets.clear();
                self.team.set_offsets(None)?;
            }
            Some(flat) => {
                if flat.len() != 3 * edges {
                    return Err(Error::invalid(
                        "relative_positions",
                        format!("one (x, y, z) per edge: {} values", 3 * edges),
                        format!("{} values", flat.len()),
                    ));
                }
                crate::check::all_finite("relative_positions", flat)?;
                self.relative_positions =
                    Some(flat.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect());
                self.offsets = vec![0.0; 3 * edges];
                self.refresh_orientation();
            }
        }
        Ok(())
    }

    /// The relative positions `p_ij = R(G_j)^T (g_i - g_j)` of the goal poses (m, flat `3 E`):
    /// what [`PoseTeam::set_relative_positions`] takes to hold the goals' geometry.
    pub fn relative_positions_from_goals(&self) -> Vec<f64> {
        let goals = self.team.goals();
        let q = self.goal_orientations();
        self.team
            .formation()
            .edges()
            .iter()
            .flat_map(|e| {
                let d = [0, 1, 2].map(|k| goals[3 * e.i + k] - goals[3 * e.j + k]);
                rotate(&crate::orientation::conj(&q[e.j]), &d)
            })
            .collect()
    }

    /// Goal orientations, one per agent.
    pub fn goal_orientations(&self) -> Vec<Quat> {
        self.orient.iter().map(|o| *o.goal()).collect()
    }

    /// Desired positions (m), flat `3 N`.
    pub fn positions(&self) -> &[f64] {
        self.team.positions()
    }

    /// Desired orientations, one per agent.
    pub fn orientations(&self) -> &[Quat] {
        &self.q
    }

    /// Angular velocity `(eta_i + kappa_R c^R_i) / tau` (rad/s, world frame) of agent `i`.
    pub fn angular_velocity(&self, i: usize) -> Result<&[f64; 3]> {
        Ok(self.orientation_dmp(i)?.angular_velocity())
    }

    /// Agent `i`'s one phase (`i < N`).
    pub fn phase(&self, i: usize) -> Result<f64> {
        self.orientation_dmp(i)?;
        Ok(self.team.phases()[3 * i])
    }

    /// `c^R` (rad), one per agent, at the current state (unscaled by the switch).
    pub fn orientation_coupling_term(&self) -> &[[f64; 3]] {
        &self.c_rot
    }

    /// The largest edge angle `max |2 log(q_j q_ij conj q_i)|` (rad) at the current state.
    pub fn relative_orientation_error(&self) -> f64 {
        relative_orientation_error(self.team.formation(), &self.relative, &self.q)
    }

    /// Time since the last reset (s).
    pub fn time(&self) -> f64 {
        self.team.time()
    }

    /// Steps since the last reset.
    pub fn steps(&self) -> usize {
        self.team.steps()
    }

    /// Switches cooperation on or off (position and orientation together), at once or over a
    /// ramp of `ramp` s, as [`Team::set_cooperation`].
    pub fn set_cooperation(&mut self, on: bool, ramp: f64) -> Result<()> {
        self.team.set_cooperation(on, ramp)
    }

    /// Advances every pose by `dt` (s), the coupling from the DMP states (module docs). Never
    /// allocates.
    pub fn step(&mut self, dt: f64) -> Result<()> {
        check_dt(dt)?;
        let scale = self.team.cooperation();
        let gain = scale * self.coupling.kappa;
        let l2 = self.coupling.length * self.coupling.length;
        let phases = self.team.phases();
        let eta = self.team.eta();
        for (i, o) in self.orient.iter_mut().enumerate() {
            let c = self.c_rot[i];
            o.extra = [gain * c[0], gain * c[1], gain * c[2]];
            o.advance_with_extra(dt, phases[3 * i]);
            let eta_i = (eta[3 * i] + eta[3 * i + 1] + eta[3 * i + 2]) / 3.0;
            self.load[i] = scale * eta_i * l2 * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        }
        // The offsets of the state after the step (its orientations are stepped): the team
        // integrates with those of the start and takes these in for its outputs.
        let relative = self.relative_positions.is_some();
        if relative {
            for (q, o) in self.q.iter_mut().zip(&self.orient) {
                *q = *o.orientation();
            }
            self.update_offsets();
        }
        let next = relative.then_some(&self.offsets[..]);
        let load = (self.coupling.length != 0.0).then_some(&self.load[..]);
        self.team.step_loaded(dt, load, next)?;
        for o in &mut self.orient {
            o.clock.tick(dt);
            o.steps += 1;
        }
        self.refresh_orientation_parts();
        let steps = self.team.steps();
        for (i, o) in self.orient.iter().enumerate() {
            o.check_state().map_err(|e| match e {
                // The orientation part knows neither its agent nor the team's step count.
                Error::Divergence { what, value, .. } => Error::Divergence {
                    step: steps,
                    agent: i,
                    what: format!("orientation {what}"),
                    value,
                },
                other => other,
            })?;
        }
        Ok(())
    }

    /// After any change of state or gains: the orientations, `c^R`, and each orientation part's
    /// phase (its agent's), extra term `kappa_R c^R` and outputs.
    fn refresh_orientation(&mut self) {
        if self.relative_positions.is_some() {
            for (q, o) in self.q.iter_mut().zip(&self.orient) {
                *q = *o.orientation();
            }
            self.update_offsets();
            // The lengths are the formation's (set_relative_positions).
            let _ = self.team.set_offsets(Some(&self.offsets));
        }
        self.refresh_orientation_parts();
    }

    /// `o_ij` of the relative positions (module docs) from the orientations `q`, into
    /// `offsets`; nothing without relative positions.
    fn update_offsets(&mut self) {
        let Some(p) = &self.relative_positions else {
            return;
        };
        for (k, e) in self.team.formation().edges().iter().enumerate() {
            let implied =
                crate::orientation::mul(&self.q[e.i], &crate::orientation::conj(&self.relative[k]));
            let (a, b) = (rotate(&self.q[e.j], &p[k]), rotate(&implied, &p[k]));
            for d in 0..3 {
                self.offsets[3 * k + d] = 0.5 * (a[d] + b[d]);
            }
        }
    }

    /// The orientations, `c^R` and the orientation parts' phases, extra terms and outputs (the
    /// position team's outputs are its own).
    fn refresh_orientation_parts(&mut self) {
        for (q, o) in self.q.iter_mut().zip(&self.orient) {
            *q = *o.orientation();
        }
        orientation_coupling_into(
            self.team.formation(),
            &self.relative,
            &self.q,
            &mut self.c_rot,
        );
        let gain = self.team.cooperation() * self.coupling.kappa;
        let phases = self.team.phases();
        for (i, o) in self.orient.iter_mut().enumerate() {
            let c = self.c_rot[i];
            o.s = phases[3 * i];
            o.extra = [gain * c[0], gain * c[1], gain * c[2]];
            o.refresh_outputs();
        }
    }

    /// Runs `n_steps` steps of `dt`, recording every row (`n_steps + 1`, the current state
    /// first; bounded by [`crate::dmp::MAX_RECORD_VALUES`], an error before any step).
    pub fn rollout(&mut self, dt: f64, n_steps: usize) -> Result<PoseTeamRollout> {
        check_dt(dt)?;
        let n = self.n_agents();
        let rows = crate::dmp::check_record_size(n_steps, PoseTeamRollout::width(n))?;
        let mut out = PoseTeamRollout::with_capacity(n, rows);
        self.rollout_start(&mut out);
        self.rollout_span(dt, n_steps, &mut out)?;
        Ok(out)
    }

    /// The first row of a rollout (the current state).
    pub fn rollout_start(&self, out: &mut PoseTeamRollout) {
        out.n_agents = self.n_agents();
        out.push(self);
    }

    /// `n` more steps of `dt`, each recorded: a rollout in chunks has the bits of one call, and
    /// on a divergence `out` keeps every row up to the last finite state.
    pub fn rollout_span(&mut self, dt: f64, n: usize, out: &mut PoseTeamRollout) -> Result<()> {
        for _ in 0..n {
            self.step(dt)?;
            out.push(self);
        }
        Ok(())
    }

    /// The gains of the rotational eq (20) for this team: `alpha`, `beta`, `tau` shared by every
    /// agent's orientation DMP, `kappa = kappa_R` (> 0); an error naming what differs otherwise.
    pub fn orientation_gains(&self) -> Result<Gains> {
        let tr = *self.orient[0].transformation();
        if let Some(i) = self.orient.iter().position(|o| *o.transformation() != tr) {
            return Err(Error::invalid(
                format!("poses[{i}]"),
                "the same alpha, beta and tau as agent 0 (the equilibrium analysis takes one value of each)",
                format!("{:?}", self.orient[i].transformation()),
            ));
        }
        let kappa = crate::check::in_range(
            "orientation_kappa",
            self.coupling.kappa,
            crate::check::GAIN_RANGE,
            "",
        )?;
        Ok(Gains {
            alpha: tr.alpha,
            beta: tr.beta,
            kappa,
            tau: tr.tau,
        })
    }

    /// The orientation equilibria of this team (module docs) reached from `starts` (`k N`
    /// orientations, one start after another; `None`: the goal orientations and
    /// [`crate::equilibria::ORIENTATION_STARTS`] seeded random ones), with this team's gains.
    pub fn orientation_equilibria(
        &self,
        starts: Option<&[Quat]>,
        options: &SolverOptions,
    ) -> Result<Vec<OrientationEquilibrium>> {
        let gains = self.orientation_gains()?;
        let goals = self.goal_orientations();
        let starts = match starts {
            Some(s) => s.to_vec(),
            None => crate::equilibria::orientation_starts(
                &goals,
                crate::equilibria::ORIENTATION_STARTS,
                0,
            ),
        };
        crate::equilibria::find_orientation_equilibria(
            self.team.formation(),
            &self.relative,
            &goals,
            &starts,
            &gains,
            options,
        )
    }
}
