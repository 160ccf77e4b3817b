//! The scene: N >= 1 impedance-controlled end-effectors, optionally carrying a beam (two) or a
//! plate (three or more), stepped at a fixed `dt` with the timeline's disturbances, every step
//! recorded.
//!
//! Each step, for end-effector `k` at time `t = k dt`:
//!
//! ```text
//! F_k = M x_d'' - D (x' - x_d') - K (x - x_d)        eq (11) command (Impedance::force)
//!       - m g                                        compensation of its own weight
//!       + push_k(t)                                  the timeline's disturbance
//! ```
//!
//! then rapier advances the bodies, the beam or plate and its joints by `dt`. The closed loop is
//! `M (x'' - x_d'') + D e' + K e = zeta` with `zeta` the object's force plus the push: eq (11).
//!
//! With a plate the internal forces are recorded as a tension per edge of the complete grip
//! graph: the grip forces are turned into the plate's body frame, where its grips stay put, and
//! split by one [`PointGrasp`] built at construction (the split commutes with rotations), so a
//! step allocates nothing for it.
//!
//! With rigid grips ([`super::Grip::Rigid`]) each carrier is a rigid body of isotropic inertia
//! `I` whose orientation follows the desired one of [`Scene::step_pose`] under the rotational
//! impedance of [`crate::impedance::RotationalGains`]:
//!
//! ```text
//! tau_k = I w_d' - D_R (w - w_d) + 2 K_R eta eps     (Caccavale et al. 2008; eq (11) turned)
//! ```
//!
//! and the object's wrench on each grip is read from the carrier's momentum balance, linear and
//! angular (exact: nothing else acts on a free carrier, and an isotropic inertia has no
//! gyroscopic term). The internal wrench is the wrenches' part in the null space of the grasp
//! matrix ([`RigidGrasp`], built once in the object's body frame, where the grips stay put; the
//! split commutes with rotations).
//!
//! With `Robot::Arm` each end-effector is an arm instead: the command uses the arm's own
//! operational-space inertia in place of `M`, the arm turns it into joint torques with its own
//! gravity and Coriolis compensation (`ArmConfig` has the law), and the push acts on its flange;
//! the closed loop is eq (11) with `M = Lambda(q)`. Arms with rigid grips hold the beam by fixed
//! joints; their rotational law is the one above with the arm's operational-space inertia in
//! place of `I` (`Lambda_6 (x_d'', w_d')` fed forward) and the wrenches come from the joints'
//! impulses (`world.rs`).

use nalgebra::{UnitQuaternion, Vector3};

use super::arm::Arm;
use super::arm_config::Robot;
use super::arm_kinematics::placement;
use super::config::{Grip, SceneConfig};
use super::end_effector::{Balance, EndEffector};
use super::point_mass::PointMass;
use super::record::{Record, Records};
use super::timeline::Timeline;
use super::world::{Payload, WeldedObject, World};
use crate::error::{Error, Result};
use crate::grasp::{ForceSplit, PointGrasp, RigidGrasp};
use crate::impedance::{DesiredOrientation, DesiredState, Impedance};

/// The split of a plate's grip forces into edge tensions, with its buffers (no allocation per
/// step).
struct Tensions {
    /// The grips in the plate's body frame: the split is invariant under rotation, so the
    /// grasp is built once and the forces are turned into that frame each step.
    grasp: PointGrasp,
    /// The grip forces in the body frame, flat (`3N`, N).
    forces: Vec<f64>,
    split: ForceSplit,
}

/// The split of rigid grips' wrenches into their internal part, with its buffers.
struct Wrenches {
    /// Built on the grips in the object's body frame (see the module docs).
    grasp: RigidGrasp,
    /// The grip wrenches in the body frame, flat (`6N`: force N, moment N m per grip).
    wrenches: Vec<f64>,
    internal: Vec<f64>,
}

/// A running physics scene (see the module docs).
pub struct Scene {
    config: SceneConfig,
    impedance: Impedance,
    timeline: Timeline,
    world: World,
    /// Point masses or arms, per `config.robot`, one per grip.
    ends: Vec<Box<dyn EndEffector>>,
    /// The beam or the plate, if any.
    payload: Option<Payload>,
    tensions: Option<Tensions>,
    /// Edges of the grip graph and their formation distances `d_ij` (m).
    edges: Vec<(usize, usize)>,
    distances: Vec<f64>,
    /// The row being filled, reused every step; the last recorded row while `fresh`.
    record: Record,
    fresh: bool,
    /// Per end-effector: its momentum and known forces at the step's start, if free.
    balance: Vec<Option<Balance>>,
    /// With rigid grips: the desired orientation of each carrier (the start orientation until
    /// [`Scene::step_pose`] sets another) and the wrench split.
    orientations: Vec<DesiredOrientation>,
    wrenches: Option<Wrenches>,
    steps: usize,
    records: Records,
}

/// `(w, x, y, z)` of a unit quaternion.
fn quat_array(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// Of `a` and `b`, the one of larger magnitude (`a` on a tie): a fold's step for the signed
/// extreme of a set.
fn largest(a: f64, b: f64) -> f64 {
    if b.abs() > a.abs() {
        b
    } else {
        a
    }
}

/// Fastest a grip may move (m/s) before a step reports [`Error::Divergence`]: far above any
/// carrying motion or push (the paper's motions peak below 3 m/s), far below the 400 m/s at
/// which rapier caps a body's speed, where a blown-up solve would otherwise sit unreported.
pub const MAX_GRIP_SPEED: f64 = 100.0;

impl Scene {
    /// Builds the world of `config` (validated) with the disturbances of `timeline` (whose
    /// pushes and holds must name end-effectors of `config`).
    pub fn new(config: SceneConfig, timeline: Timeline) -> Result<Self> {
        config.validate()?;
        let n = config.n_agents();
        timeline.check_agents(n)?;
        let impedance = Impedance::new(config.gains)?;
        // validate() has checked that the mass is isotropic.
        let mass = config.gains.mass[(0, 0)];
        let rigid = config.grip == Grip::Rigid;
        if rigid {
            if let Some(hold) = timeline.holds().first() {
                // A welded carrier moves with the object: holding it would hold the object.
                return Err(Error::invalid(
                    "timeline",
                    "no holds with rigid grips",
                    format!("a hold of end-effector {}", hold.agent),
                ));
            }
        }
        let mut world = World::new(&config);
        let plate = config.plate.as_ref().map(|p| p.body());
        let tensions = match &plate {
            Some(body) => {
                let grasp = PointGrasp::new(&body.grips, None)?;
                Some(Tensions {
                    split: grasp.zero_split(),
                    forces: vec![0.0; 3 * n],
                    grasp,
                })
            }
            None => None,
        };
        // The grips in the object's body frame.
        let body_grips = match (&config.beam, &plate) {
            (Some(beam), _) => Some(vec![
                Vector3::x() * (-beam.length / 2.0),
                Vector3::x() * (beam.length / 2.0),
            ]),
            (None, Some(body)) => Some(body.grips.clone()),
            (None, None) => None,
        };
        let arms = matches!(config.robot, Robot::Arm(_));
        let mut arm_bases = Vec::new();
        let (ends, payload): (Vec<Box<dyn EndEffector>>, _) = if rigid && !arms {
            // validate() has checked that rigid grips hold an object.
            let grips = body_grips.as_deref().unwrap_or(&[]);
            let object = match (&config.beam, &plate) {
                (Some(beam), _) => {
                    WeldedObject::beam(beam, &config.start[0], &config.start[1], grips)
                }
                (None, Some(body)) => WeldedObject::plate(body, &config.start),
                (None, None) => {
                    return Err(Error::invalid("grip", "an object to grip rigidly", "none"))
                }
            };
            let (payload, carriers) =
                Payload::insert_welded(&mut world, &object, mass, config.rotation.inertia);
            let ends = carriers
                .into_iter()
                .map(|c| Box::new(c) as Box<dyn EndEffector>)
                .collect();
            (ends, Some(payload))
        } else {
            let ends: Vec<Box<dyn EndEffector>> = match &config.robot {
                Robot::Point => config
                    .start
                    .iter()
                    .map(|x| {
                        Box::new(PointMass::insert(
                            &mut world,
                            x,
                            mass,
                            config.end_effector_radius,
                        )) as Box<dyn EndEffector>
                    })
                    .collect(),
                Robot::Arm(arm) => {
                    // validate() has checked N = 2, or N >= 3 around a plate, for arms.
                    let placed = (0..n)
                        .map(|k| placement(arm, &config.start, k))
                        .collect::<Result<Vec<_>>>()?;
                    arm_bases = placed.iter().map(|(base, _)| *base).collect();
                    // The rotational damping the arm applies: its own hold's, or a rigid grip's.
                    let rotational_damping = if rigid {
                        config.rotation.damping
                    } else {
                        arm.rotational_damping
                    };
                    placed
                        .into_iter()
                        .map(|(base, posture)| {
                            let arm = Arm::insert(&mut world, arm, &base, &posture, rigid);
                            arm.check_damping(
                                config.dt,
                                &config.gains.damping,
                                rotational_damping,
                            )?;
                            Ok(Box::new(arm) as Box<dyn EndEffector>)
                        })
                        .collect::<Result<_>>()?
                }
            };
            let payload = if let Some(beam) = &config.beam {
                let grips = std::array::from_fn(|k| (ends[k].attach_point(), config.start[k]));
                // Rigid here means arms (validate() has checked that they carry a beam).
                Some(Payload::insert(&mut world, beam, grips, rigid))
            } else if let Some(body) = &plate {
                let grips: Vec<_> = ends.iter().map(|e| e.attach_point()).collect();
                Some(Payload::insert_plate(
                    &mut world,
                    body,
                    &grips,
                    &config.start,
                ))
            } else {
                None
            };
            (ends, payload)
        };
        let (edges, distances): (Vec<_>, Vec<_>) = if n == 2 {
            (vec![(0, 1)], vec![config.formation_distance()])
        } else {
            (0..n)
                .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
                .map(|(i, j)| ((i, j), (config.start[i] - config.start[j]).norm()))
                .unzip()
        };
        let joints = match &config.robot {
            Robot::Arm(arm) => arm.dof(),
            Robot::Point => 0,
        };
        let mut records =
            Records::for_grips(n, &edges, config.capacity, joints).with_arm_bases(arm_bases);
        let mut record = Record::zeros(n, edges.len(), joints);
        let wrenches = match (rigid, body_grips) {
            (true, Some(points)) => {
                records = records.with_pose(config.capacity);
                record = record.with_pose();
                Some(Wrenches {
                    grasp: RigidGrasp::new(&points, None)?,
                    wrenches: vec![0.0; 6 * n],
                    internal: vec![0.0; 6 * n],
                })
            }
            // validate() has checked that rigid grips hold an object.
            _ => None,
        };
        let orientations = ends
            .iter()
            .map(|e| DesiredOrientation::at_rest(e.orientation(&world)))
            .collect();
        Ok(Self {
            records,
            record,
            fresh: false,
            balance: vec![None; n],
            orientations,
            wrenches,
            edges,
            distances,
            impedance,
            timeline,
            world,
            ends,
            payload,
            tensions,
            steps: 0,
            config,
        })
    }

    /// Number of end-effectors N.
    pub fn n_agents(&self) -> usize {
        self.ends.len()
    }

    /// Advances one `dt` tracking `desired` (the DMP output for the current time, one state per
    /// end-effector) and records the step. This code allocates nothing unless the records
    /// outgrow `config.capacity` (then the columns double); rapier 0.36.1's own
    /// `PhysicsWorld::step` makes a few small allocations per step (3 for a lone body, measured
    /// with a counting allocator).
    ///
    /// Errors: `desired` not of N states or not finite (nothing is stepped), or
    /// [`Error::Divergence`] if the physics produced a non-finite position or force or a grip
    /// faster than [`MAX_GRIP_SPEED`] (the step is not recorded).
    pub fn step(&mut self, desired: &[DesiredState]) -> Result<()> {
        self.check_desired(desired)?;
        let mut record = std::mem::take(&mut self.record);
        let result = self.fill(desired, &mut record);
        self.fresh = result.is_ok();
        if self.fresh {
            self.records.push(&record);
            self.steps += 1;
        }
        self.record = record;
        result
    }

    /// `desired` is N finite states.
    fn check_desired(&self, desired: &[DesiredState]) -> Result<()> {
        if desired.len() != self.ends.len() {
            return Err(Error::invalid(
                "desired",
                format!("{} desired states, one per end-effector", self.ends.len()),
                desired.len(),
            ));
        }
        for (k, d) in desired.iter().enumerate() {
            // The message is only formatted on failure: no allocation on the good path.
            if !d.is_finite() {
                d.check_finite(&format!("desired[{k}]"))?;
            }
        }
        Ok(())
    }

    /// Like [`Scene::step`], with rigid grips tracking the desired `orientations` too (one per
    /// carrier; they stay the desired ones for later [`Scene::step`] calls). The quaternions are
    /// unit by construction; the rates must be finite.
    ///
    /// Errors: spherical grips (their carriers have no orientation to control), `orientations`
    /// not of N entries or not finite, and those of [`Scene::step`]; nothing is stepped.
    pub fn step_pose(
        &mut self,
        desired: &[DesiredState],
        orientations: &[DesiredOrientation],
    ) -> Result<()> {
        if self.wrenches.is_none() {
            return Err(Error::invalid(
                "orientations",
                "no desired orientations with spherical grips (Grip::Rigid controls them)",
                format!("{} orientations", orientations.len()),
            ));
        }
        if orientations.len() != self.ends.len() {
            return Err(Error::invalid(
                "orientations",
                format!(
                    "{} desired orientations, one per end-effector",
                    self.ends.len()
                ),
                orientations.len(),
            ));
        }
        for (k, o) in orientations.iter().enumerate() {
            if !o.is_finite() {
                o.check_finite(&format!("orientations[{k}]"))?;
            }
        }
        self.check_desired(desired)?;
        self.orientations.copy_from_slice(orientations);
        self.step(desired)
    }

    /// The desired orientations the rigid carriers track now (their start orientations until
    /// [`Scene::step_pose`]); empty with spherical grips.
    pub fn desired_orientations(&self) -> &[DesiredOrientation] {
        if self.wrenches.is_some() {
            &self.orientations
        } else {
            &[]
        }
    }

    /// Measured orientation of carrier `k` now (world). Panics if `k >= N`.
    pub fn orientation(&self, k: usize) -> UnitQuaternion<f64> {
        self.ends[k].orientation(&self.world)
    }

    /// Measured angular velocity of carrier `k` now (rad/s, world). Panics if `k >= N`.
    pub fn angular_velocity(&self, k: usize) -> Vector3<f64> {
        self.ends[k].angular_velocity(&self.world)
    }

    /// Steps and fills `record` (the step of [`Scene::step`] after its checks).
    fn fill(&mut self, desired: &[DesiredState], record: &mut Record) -> Result<()> {
        let t = self.time();
        record.t = t;
        let rotation = &self.config.rotation;
        if let (Some(payload), Some(_)) = (&self.payload, &self.wrenches) {
            // Welded carriers add their forces to the object's body.
            payload.reset_forces(&mut self.world);
        }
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
            let mut torque = Vector3::zeros();
            if let Some(pose) = &mut record.pose {
                // Rigid grips (no holds): the rotational half of the impedance.
                let o = &self.orientations[k];
                let (q, w) = (
                    end.orientation(&self.world),
                    end.angular_velocity(&self.world),
                );
                torque = end.rotational_command(rotation, o, &q, &w);
                pose.orientation[k] = quat_array(&q);
                pose.angular_velocity[k] = w;
                pose.orientation_desired[k] = quat_array(&o.q);
                pose.torque[k] = torque;
            }
            let push = self.timeline.push_force(k, t);
            end.actuate(&mut self.world, command, torque, push);
            record.x[k] = x;
            record.v[k] = v;
            record.xd[k] = desired.x;
            record.vd[k] = desired.v;
            record.command[k] = command;
            record.held[k] = held;
        }
        record.formation_error = if self.ends.len() == 2 {
            (record.x[0] - record.x[1]).norm() - self.distances[0]
        } else {
            let errors = self.edges.iter().zip(&self.distances);
            errors
                .map(|(&(i, j), d)| (record.x[i] - record.x[j]).norm() - d)
                .fold(0.0, largest)
        };
        // Read after `sense`: the angles at t, like x.
        if let Some(angles) = &mut record.joint_angles {
            for (k, q) in angles.iter_mut().enumerate() {
                self.ends[k].joint_angles(&self.world, q);
            }
        }

        // The object's force on each grip over the step: from the grips' momentum balance
        // where all have one (free point masses), else from the joints' impulses summed over
        // the substeps (arms, holds), which costs a rapier step per substep (`world.rs` has
        // why).
        for (b, end) in self.balance.iter_mut().zip(&self.ends) {
            *b = end.momentum_balance(&self.world);
        }
        let by_momentum = self.balance.iter().all(Option::is_some);
        self.world
            .step(self.payload.as_mut().filter(|_| !by_momentum));

        if let Some(payload) = &self.payload {
            let dt = self.config.dt;
            for k in 0..self.ends.len() {
                record.grip_force[k] = match (self.balance[k], by_momentum) {
                    // m (v_end - v_start) / dt = known forces + the object's, and
                    // I (w_end - w_start) / dt = known torques + the object's moment.
                    (Some(before), true) => {
                        // A body is held or free for the whole step: `after` is `Some`.
                        let after = self.ends[k].momentum_balance(&self.world);
                        let after = after.unwrap_or(before);
                        if let Some(pose) = &mut record.pose {
                            pose.grip_moment[k] =
                                (after.angular - before.angular) / dt - before.torque;
                        }
                        (after.linear - before.linear) / dt - before.force
                    }
                    _ => {
                        if let (Some(pose), Some(m)) =
                            (&mut record.pose, payload.grip_moment(&self.world, k))
                        {
                            pose.grip_moment[k] = m;
                        }
                        payload.grip_force(&self.world, k)
                    }
                };
            }
            if let (Some(split), Some(pose)) = (&mut self.wrenches, &mut record.pose) {
                let rotation = payload.rotation(&self.world);
                let to_body = rotation.inverse();
                for k in 0..self.ends.len() {
                    let f = to_body * record.grip_force[k];
                    let m = to_body * pose.grip_moment[k];
                    split.wrenches[6 * k..6 * k + 3].copy_from_slice(f.as_slice());
                    split.wrenches[6 * k + 3..6 * k + 6].copy_from_slice(m.as_slice());
                }
                // A non-finite wrench is refused by `check_finite` below.
                if split.wrenches.iter().all(|w| w.is_finite()) {
                    split
                        .grasp
                        .internal_into(&split.wrenches, &mut split.internal)?;
                }
                let (mut force, mut moment) = (0.0f64, 0.0f64);
                for k in 0..self.ends.len() {
                    let w = &split.internal[6 * k..6 * k + 6];
                    let f = rotation * Vector3::new(w[0], w[1], w[2]);
                    let m = rotation * Vector3::new(w[3], w[4], w[5]);
                    force = force.max(f.norm());
                    moment = moment.max(m.norm());
                    pose.internal_wrench[k] = [f.x, f.y, f.z, m.x, m.y, m.z];
                }
                pose.internal_force = force;
                pose.internal_moment = moment;
            }
            if let Some(split) = &mut self.tensions {
                let to_body = payload.rotation(&self.world).inverse();
                for (k, f) in record.grip_force.iter().enumerate() {
                    let f = to_body * f;
                    split.forces[3 * k..3 * k + 3].copy_from_slice(f.as_slice());
                }
                // A non-finite force is refused by `check_finite` below.
                if split.forces.iter().all(|f| f.is_finite()) {
                    split.grasp.split_into(&split.forces, &mut split.split)?;
                }
                record.tensions.copy_from_slice(&split.split.tensions);
                record.internal_force = record.tensions.iter().copied().fold(0.0, largest);
            } else {
                let axis = (record.x[1] - record.x[0]).normalize();
                record.internal_force =
                    0.5 * (record.grip_force[0] - record.grip_force[1]).dot(&axis);
                record.tensions[0] = record.internal_force;
            }
        }
        self.check_finite(record)
    }

    /// Steps through a whole desired trajectory, one row of N states per step.
    pub fn run<D: AsRef<[DesiredState]>>(&mut self, desired: &[D]) -> Result<()> {
        desired.iter().try_for_each(|d| self.step(d.as_ref()))
    }

    /// The step's record finite and within bounds: positions and velocities within the state
    /// bound, grip speeds at most [`MAX_GRIP_SPEED`], forces and moments finite.
    fn check_finite(&self, record: &Record) -> Result<()> {
        if let Some(pose) = &record.pose {
            for (k, m) in pose.grip_moment.iter().enumerate() {
                if let Some(bad) = m.iter().find(|c| !c.is_finite()) {
                    return Err(Error::Divergence {
                        step: self.steps,
                        agent: k,
                        what: "grip moment".to_string(),
                        value: *bad,
                    });
                }
            }
        }
        let divergence = |agent: usize, what: &str, value: f64| Error::Divergence {
            step: self.steps,
            agent,
            what: what.to_string(),
            value,
        };
        for k in 0..self.ends.len() {
            // Positions and velocities within the state bound (NaN fails `<=` too), the same
            // bound as a DMP's state: a light, undamped body once reached 1.6e291 m/s here.
            let x = self.ends[k].position(&self.world);
            if let Some(i) = crate::check::first_out_of_bounds(x.as_slice()) {
                return Err(divergence(k, "position", x[i]));
            }
            if let Some(i) = crate::check::first_out_of_bounds(record.v[k].as_slice()) {
                return Err(divergence(k, "velocity", record.v[k][i]));
            }
            // rapier caps every body's speed (400 m/s), so a solve that blows up settles there
            // instead of reaching the state bound: a grip that fast is a divergence too.
            let speed = record.v[k].norm();
            if speed > MAX_GRIP_SPEED {
                return Err(divergence(k, "speed", speed));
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

    /// Measured grip positions now (m), one per end-effector (a new vector;
    /// [`Scene::position`] allocates nothing).
    pub fn positions(&self) -> Vec<Vector3<f64>> {
        (0..self.ends.len()).map(|k| self.position(k)).collect()
    }

    /// Measured grip velocities now (m/s), one per end-effector.
    pub fn velocities(&self) -> Vec<Vector3<f64>> {
        (0..self.ends.len()).map(|k| self.velocity(k)).collect()
    }

    /// Measured position of grip `k` now (m). Panics if `k >= N`.
    pub fn position(&self, k: usize) -> Vector3<f64> {
        self.ends[k].position(&self.world)
    }

    /// Measured velocity of grip `k` now (m/s). Panics if `k >= N`.
    pub fn velocity(&self, k: usize) -> Vector3<f64> {
        self.ends[k].velocity(&self.world)
    }

    /// Kinetic energy of the end-effectors and the beam now (J).
    pub fn kinetic_energy(&self) -> f64 {
        let ends: f64 = self
            .ends
            .iter()
            .map(|e| e.kinetic_energy(&self.world))
            .sum();
        ends + self
            .payload
            .as_ref()
            .map_or(0.0, |b| b.kinetic_energy(&self.world))
    }

    /// Joint angles of arm `k` now (rad), `None` for point masses. Panics if `k >= N`.
    pub fn joint_angles(&self, k: usize) -> Option<Vec<f64>> {
        let Robot::Arm(arm) = &self.config.robot else {
            return None;
        };
        let mut q = vec![0.0; arm.dof()];
        self.ends[k].joint_angles(&self.world, &mut q).then_some(q)
    }

    /// Centre of mass of the carried object (beam or plate) now (m), `None` without one.
    pub fn beam_center(&self) -> Option<Vector3<f64>> {
        self.payload.as_ref().map(|b| b.center(&self.world))
    }

    /// Rotation of the carried object's body frame to world now, `None` without one (a beam's
    /// body `x` axis runs from grip 0 to grip 1; a plate's axes are its principal axes,
    /// `z` normal to it).
    pub fn object_rotation(&self) -> Option<nalgebra::UnitQuaternion<f64>> {
        self.payload.as_ref().map(|b| b.rotation(&self.world))
    }

    /// Velocity of the carried object's centre of mass (m/s) and its angular velocity (rad/s),
    /// world, now; `None` without an object.
    pub fn object_velocity(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        self.payload.as_ref().map(|b| b.velocity(&self.world))
    }

    /// The edges of the grip graph, in the order of [`Record::tensions`]: `(0, 1)` for two
    /// end-effectors, every pair `(i, j)`, `i < j`, for more.
    pub fn edges(&self) -> &[(usize, usize)] {
        &self.edges
    }

    /// The record of the last step, `None` before the first (a new record;
    /// [`Scene::latest_ref`] allocates nothing).
    pub fn latest(&self) -> Option<Record> {
        self.records.last()
    }

    /// The record of the last step without a copy; `None` before the first step and after a
    /// failed one (whose row was not recorded).
    pub fn latest_ref(&self) -> Option<&Record> {
        // After a failed step the buffer holds the unrecorded row.
        self.fresh.then_some(&self.record)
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
