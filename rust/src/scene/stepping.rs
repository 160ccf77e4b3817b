//! The scene: two impedance-controlled end-effectors, optionally carrying a beam, stepped at a
//! fixed `dt` with the timeline's disturbances, every step recorded.
//!
//! Each step, for end-effector `k` at time `t = k dt`:
//!
//! ```text
//! F_k = M x_d'' - D (x' - x_d') - K (x - x_d)        eq (11) command (Impedance::force)
//!       - m g                                        compensation of its own weight
//!       + push_k(t)                                  the timeline's disturbance
//! ```
//!
//! then rapier advances the bodies, the beam and its joints by `dt`. The closed loop is
//! `M (x'' - x_d'') + D e' + K e = zeta` with `zeta` the beam's force plus the push: eq (11).
//!
//! With `Robot::Lwr` each end-effector is an arm instead: the command uses the arm's own
//! operational-space inertia in place of `M`, the arm turns it into joint torques with its own
//! gravity and Coriolis compensation (`ArmConfig` has the law), and the push acts on its flange;
//! the closed loop is eq (11) with `M = Lambda(q)`.

use nalgebra::Vector3;

use super::arm::Arm;
use super::arm_config::{Robot, ARM_JOINTS};
use super::arm_kinematics::placement;
use super::config::{SceneConfig, END_EFFECTORS};
use super::end_effector::EndEffector;
use super::point_mass::PointMass;
use super::record::{Record, Records};
use super::timeline::Timeline;
use super::world::{Beam, World};
use crate::error::{Error, Result};
use crate::impedance::{DesiredState, Impedance};

/// A running physics scene (see the module docs).
pub struct Scene {
    config: SceneConfig,
    impedance: Impedance,
    timeline: Timeline,
    world: World,
    /// Point masses or arms, per `config.robot`.
    ends: [Box<dyn EndEffector>; END_EFFECTORS],
    beam: Option<Beam>,
    formation_distance: f64,
    steps: usize,
    records: Records,
}

impl Scene {
    /// Builds the world of `config` (validated) with the disturbances of `timeline`.
    pub fn new(config: SceneConfig, timeline: Timeline) -> Result<Self> {
        config.validate()?;
        let impedance = Impedance::new(config.gains)?;
        // validate() has checked that the mass is isotropic.
        let mass = config.gains.mass[(0, 0)];
        let mut world = World::new(&config);
        let ends: [Box<dyn EndEffector>; END_EFFECTORS] = match &config.robot {
            Robot::Point => config.start.map(|x| {
                Box::new(PointMass::insert(
                    &mut world,
                    &x,
                    mass,
                    config.end_effector_radius,
                )) as Box<dyn EndEffector>
            }),
            Robot::Lwr(arm) => {
                let [a, b] = [0, 1].map(|k| placement(arm, &config.start, k));
                let (a, b) = (a?, b?);
                [a, b].map(|(base, posture)| {
                    Box::new(Arm::insert(&mut world, arm, &base, &posture)) as Box<dyn EndEffector>
                })
            }
        };
        let beam = config.beam.as_ref().map(|beam| {
            let grips = std::array::from_fn(|k| (ends[k].attach_point(), config.start[k]));
            Beam::insert(&mut world, beam, grips)
        });
        Ok(Self {
            formation_distance: config.formation_distance(),
            records: match config.robot {
                Robot::Point => Records::with_capacity(config.capacity),
                Robot::Lwr(_) => Records::with_joint_capacity(config.capacity),
            },
            impedance,
            timeline,
            world,
            ends,
            beam,
            steps: 0,
            config,
        })
    }

    /// Advances one `dt` tracking `desired` (the DMP output for the current time) and records
    /// the step. This code allocates nothing unless the records outgrow `config.capacity`
    /// (then the columns double); rapier 0.36.1's own `PhysicsWorld::step` makes a few small
    /// allocations per step (3 for a lone body, measured with a counting allocator).
    ///
    /// Errors: a non-finite desired state (nothing is stepped), or [`Error::Divergence`] if the
    /// physics produced a non-finite position or force (the step is not recorded).
    pub fn step(&mut self, desired: &[DesiredState; END_EFFECTORS]) -> Result<()> {
        for (k, d) in desired.iter().enumerate() {
            // The message is only formatted on failure: no allocation on the good path.
            if !d.is_finite() {
                d.check_finite(&format!("desired[{k}]"))?;
            }
        }
        let t = self.time();
        let mut record = Record {
            t,
            ..Record::default()
        };
        for (k, (end, desired)) in self.ends.iter_mut().zip(desired).enumerate() {
            let held = self.timeline.is_held(k, t);
            end.set_held(&mut self.world, held);
            end.sense(&mut self.world);
            let (x, v) = (end.position(&self.world), end.velocity(&self.world));
            let command = if held {
                Vector3::zeros()
            } else {
                end.command(&self.impedance, desired, &x, &v)
            };
            let push = self.timeline.push_force(k, t);
            end.actuate(&mut self.world, command, push);
            record.x[k] = x;
            record.v[k] = v;
            record.xd[k] = desired.x;
            record.vd[k] = desired.v;
            record.command[k] = command;
            record.held[k] = held;
        }
        record.formation_error = (record.x[0] - record.x[1]).norm() - self.formation_distance;
        // Read after `sense`: the angles at t, like x.
        if let [Some(a), Some(b)] = [0, 1].map(|k| self.ends[k].joint_angles(&self.world)) {
            record.joint_angles = Some([a, b]);
        }

        // The beam's force on each grip over the step: from the grips' momentum balance where
        // both have one (free point masses), else from the joints' impulses summed over the
        // substeps (arms, holds), which costs a rapier step per substep (`world.rs` has why).
        let balance: [_; END_EFFECTORS] =
            std::array::from_fn(|k| self.ends[k].momentum_balance(&self.world));
        let by_momentum = balance.iter().all(Option::is_some);
        self.world.step(self.beam.as_mut().filter(|_| !by_momentum));

        if let Some(beam) = &self.beam {
            let dt = self.config.dt;
            for k in 0..END_EFFECTORS {
                record.grip_force[k] = match (balance[k], by_momentum) {
                    // m (v_end - v_start) / dt = known forces + the beam's.
                    (Some((before, known)), true) => {
                        // A body is held or free for the whole step: `after` is `Some`.
                        let after = self.ends[k].momentum_balance(&self.world);
                        after.map_or(Vector3::zeros(), |(p, _)| (p - before) / dt - known)
                    }
                    _ => beam.grip_force(&self.world, k),
                };
            }
            let axis = (record.x[1] - record.x[0]).normalize();
            record.internal_force = 0.5 * (record.grip_force[0] - record.grip_force[1]).dot(&axis);
        }
        self.check_finite(&record)?;
        self.records.push(&record);
        self.steps += 1;
        Ok(())
    }

    /// Steps through a whole desired trajectory, one row per step.
    pub fn run(&mut self, desired: &[[DesiredState; END_EFFECTORS]]) -> Result<()> {
        desired.iter().try_for_each(|d| self.step(d))
    }

    fn check_finite(&self, record: &Record) -> Result<()> {
        let divergence = |agent: usize, what: &str, value: f64| Error::Divergence {
            step: self.steps,
            agent,
            what: what.to_string(),
            value,
        };
        for k in 0..END_EFFECTORS {
            // Positions and velocities within the state bound (NaN fails `<=` too), the same
            // bound as a DMP's state: a light, undamped body once reached 1.6e291 m/s here.
            let x = self.ends[k].position(&self.world);
            if let Some(i) = crate::check::first_out_of_bounds(x.as_slice()) {
                return Err(divergence(k, "position", x[i]));
            }
            if let Some(i) = crate::check::first_out_of_bounds(record.v[k].as_slice()) {
                return Err(divergence(k, "velocity", record.v[k][i]));
            }
            if let Some(bad) = record.grip_force[k].iter().find(|c| !c.is_finite()) {
                return Err(divergence(k, "grip force", *bad));
            }
        }
        Ok(())
    }

    /// Start time of the next step, `steps * dt` (s); computed, not accumulated, so it is exact
    /// to one rounding at any step.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.config.dt
    }

    /// Number of steps taken.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Measured grip positions now (m).
    pub fn positions(&self) -> [Vector3<f64>; END_EFFECTORS] {
        std::array::from_fn(|k| self.ends[k].position(&self.world))
    }

    /// Measured grip velocities now (m/s).
    pub fn velocities(&self) -> [Vector3<f64>; END_EFFECTORS] {
        std::array::from_fn(|k| self.ends[k].velocity(&self.world))
    }

    /// Kinetic energy of the end-effectors and the beam now (J).
    pub fn kinetic_energy(&self) -> f64 {
        let ends: f64 = self
            .ends
            .iter()
            .map(|e| e.kinetic_energy(&self.world))
            .sum();
        ends + self
            .beam
            .as_ref()
            .map_or(0.0, |b| b.kinetic_energy(&self.world))
    }

    /// Joint angles of arm `k` now (rad), `None` for point masses. Panics if `k >= 2`.
    pub fn joint_angles(&self, k: usize) -> Option<[f64; ARM_JOINTS]> {
        self.ends[k].joint_angles(&self.world)
    }

    /// Centre of the beam now (m), `None` without a beam.
    pub fn beam_center(&self) -> Option<Vector3<f64>> {
        self.beam.as_ref().map(|b| b.center(&self.world))
    }

    /// The record of the last step, `None` before the first.
    pub fn latest(&self) -> Option<Record> {
        self.records.last()
    }

    /// Every record so far.
    pub fn records(&self) -> &Records {
        &self.records
    }

    /// The records, consuming the scene.
    pub fn into_records(self) -> Records {
        self.records
    }

    /// Whether the timeline has cooperation on at the current time (read by the loop that
    /// drives the DMPs).
    pub fn cooperation_on(&self) -> bool {
        self.timeline.cooperation_on(self.time())
    }

    /// The timeline.
    pub fn timeline(&self) -> &Timeline {
        &self.timeline
    }

    /// The configuration.
    pub fn config(&self) -> &SceneConfig {
        &self.config
    }

    /// The impedance controller.
    pub fn impedance(&self) -> &Impedance {
        &self.impedance
    }
}
