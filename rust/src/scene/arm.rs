//! One articulated arm in the rapier world: a multibody of seven revolute joints on a fixed base
//! (geometry in `arm_kinematics.rs`), driven by the controller of `arm_control.rs`. With
//! `world.rs`, the only file that names rapier types.
//!
//! Facts about rapier3d-f64 0.36.1 that this file relies on, checked against its sources
//! (`dynamics/joint/multibody_joint/`) and by `tests/arms.rs`:
//!
//! - A multibody starts with a free (6-DoF) root; `Multibody::forward_kinematics(bodies, true)`
//!   turns it into a fixed root once it sees the base body is fixed, leaving the seven joint
//!   DoFs (assembly ids 0..7 in link order). Every non-root link must be dynamic (it asserts),
//!   so a hold cannot make the flange kinematic: a hand is a fixed body welded to the flange by
//!   an impulse joint for the hold's duration.
//! - A revolute multibody joint's angle is `coords()[3]` (rotation about frame 1's x axis, which
//!   `RevoluteJointBuilder::new(axis)` aligns with `axis`); joint limits (`limits([lo, hi])`)
//!   become limit rows of the multibody solver. Each revolute DoF gets a default viscous damping
//!   of 0.1 N m s/rad, which we zero: the controller's damping is the only one.
//! - `body_jacobian(link)` is `6 x ndofs`, rows 0..3 the linear velocity of the link's *centre of
//!   mass*, rows 3..6 its angular velocity, world frame, as of the last `forward_kinematics`,
//!   which the solver runs after integrating each substep: after a step they are current.
//! - User torques, like user forces, persist until cleared, and `reset_forces` clears only the
//!   force: `reset_torques` clears the torque (forgetting it made the joint torques of each step
//!   pile up on the previous ones).
//! - Link user forces and torques enter the multibody as `J_i^T (f, t)` per link
//!   (`update_acceleration`). A torque `+tau a` on a joint's child link and `-tau a` on its
//!   parent, `a` the joint's world axis, is exactly the joint torque `tau`: the two links share
//!   the angular Jacobian columns of every joint above, so those cancel. The unit test below
//!   checks one step's joint-velocity change against `dt M^-1 tau`, joint by joint.
//! - Impulse joints on multibody links are solved as generic constraints, whose rows rapier does
//!   *not* orthogonalise (`finalize_generic_constraints`, `ORTHOGONALIZE = false`), so the beam's
//!   force read-out in `world.rs` is exact on an arm too (`tests/arms.rs`: hanging beam, squeeze);
//!   we still attach at the last link's centre of mass, as the point model does.
//! - A body's `additional_mass_properties` reach its mass properties only at the first step
//!   (or at `recompute_mass_properties_from_colliders`, which we call on insertion): before, its
//!   centre of mass is its origin and the multibody's Jacobians use that.

use nalgebra::{Isometry3, Matrix3, Quaternion, SVector, UnitQuaternion, Vector3};
use rapier3d_f64::glamx::{DPose3, DQuat, DVec3};
use rapier3d_f64::prelude::{
    FixedJointBuilder, ImpulseJointHandle, MassProperties, Multibody, MultibodyJointHandle,
    PhysicsWorld, RevoluteJointBuilder, RigidBodyBuilder, RigidBodyHandle,
};

use super::arm_config::{ArmConfig, ARM_JOINTS};
use super::arm_control::{feed_forward, joint_torques, ArmState, Jacobian, JointMatrix, Joints};
use super::arm_kinematics::{joint_offset, link_frames, link_inertia, AXES, COM_HEIGHTS};
use super::end_effector::EndEffector;
use super::world::{to_glam, to_na, AttachPoint, World};
use crate::impedance::{DesiredOrientation, DesiredState, Impedance, RotationalGains};

fn to_quat(q: &UnitQuaternion<f64>) -> DQuat {
    DQuat::from_xyzw(q.i, q.j, q.k, q.w)
}

fn to_unit(q: DQuat) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z))
}

fn to_pose(p: &Isometry3<f64>) -> DPose3 {
    DPose3::from_parts(to_glam(&p.translation.vector), to_quat(&p.rotation))
}

/// Grip point on the last link, in its frame (m): its centre of mass.
fn grip_local() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, COM_HEIGHTS[ARM_JOINTS - 1])
}

/// A hold in progress: the fixed "hand" body and its weld to the flange.
struct Hand {
    body: RigidBodyHandle,
    joint: ImpulseJointHandle,
}

/// An LWR-like arm under Cartesian impedance control (see [`ArmConfig`]).
pub(crate) struct Arm {
    config: ArmConfig,
    /// Link bodies, base side first; `links[6]` carries the grip.
    links: [RigidBodyHandle; ARM_JOINTS],
    /// The multibody joint of the last link: a handle to the arm's multibody.
    multibody: MultibodyJointHandle,
    /// Principal inertia of each link about its centre of mass, in the link frame (kg m²).
    inertia: [Vector3<f64>; ARM_JOINTS],
    /// Grip orientation the arm's own rotational stiffness holds: the start orientation; `None`
    /// with a rigid grip, whose rotational impedance the scene commands
    /// ([`EndEffector::rotational_command`]).
    target: Option<UnitQuaternion<f64>>,
    /// With a rigid grip: the desired angular acceleration of this step (rad/s², world), fed
    /// forward through the arm's operational-space inertia.
    alpha: Vector3<f64>,
    /// What `sense` read at the start of this step.
    state: ArmState,
    /// Rotational part of the feed-forward of this step's `command` (N m); zero until then.
    torque_ff: Vector3<f64>,
    /// Every link's Jacobian at the previous `sense`, for `J' = (J - J_prev) / dt`; `None` before
    /// the first.
    previous: Option<[Jacobian; ARM_JOINTS]>,
    hand: Option<Hand>,
}

/// Angle of joint `i` (rad) as the multibody has it now (link 0 is the base).
fn joint_angle(mb: &Multibody, i: usize) -> f64 {
    mb.link(i + 1).expect("seven links").joint().coords()[3]
}

/// The arm's multibody. The scene never removes the arm's joints, so it exists.
fn multibody(physics: &PhysicsWorld, handle: MultibodyJointHandle) -> &Multibody {
    physics
        .multibody_joints
        .get(handle)
        .expect("the scene never removes an arm's joints")
        .0
}

/// [`multibody`], mutable.
fn multibody_mut(physics: &mut PhysicsWorld, handle: MultibodyJointHandle) -> &mut Multibody {
    physics
        .multibody_joints
        .get_mut(handle)
        .expect("the scene never removes an arm's joints")
        .0
}

impl Arm {
    /// Inserts an arm whose base has pose `base` (world), at rest in `posture` (rad); with
    /// `rigid` the scene commands its grip's orientation (a rigid grip), else the arm holds its
    /// start orientation itself.
    pub(crate) fn insert(
        world: &mut World,
        config: &ArmConfig,
        base: &Isometry3<f64>,
        posture: &[f64; ARM_JOINTS],
        rigid: bool,
    ) -> Self {
        let physics = &mut world.physics;
        let base_body = physics.insert_body(RigidBodyBuilder::fixed().pose(to_pose(base)).build());
        let frames = link_frames(posture);
        let inertia: [Vector3<f64>; ARM_JOINTS] =
            std::array::from_fn(|i| link_inertia(i, config.link_masses[i]));
        let mut parent = base_body;
        let mut last_joint = None;
        let links = std::array::from_fn(|i| {
            let body = RigidBodyBuilder::dynamic()
                .pose(to_pose(&(base * frames[i])))
                // No collider: the mass is exactly this (the link's principal axes are its
                // frame's axes).
                .additional_mass_properties(MassProperties::new(
                    DVec3::new(0.0, 0.0, COM_HEIGHTS[i]),
                    config.link_masses[i],
                    to_glam(&inertia[i]),
                ))
                .can_sleep(false)
                .build();
            let body = physics.insert_body(body);
            // rapier defers the mass properties to the first step; the Jacobians of the first
            // `sense` (and the grip's centre of mass) need them now.
            physics.bodies[body].recompute_mass_properties_from_colliders(&physics.colliders);
            let limit = config.joint_limits[i];
            let joint = RevoluteJointBuilder::new(to_glam(&AXES[i]))
                .local_anchor1(to_glam(&joint_offset(i)))
                .local_anchor2(DVec3::ZERO)
                .limits([-limit, limit])
                .contacts_enabled(false);
            last_joint = physics.insert_multibody_joint(parent, body, joint);
            parent = body;
            body
        });
        let multibody = last_joint.expect("a chain from a new base has no cycle");

        let PhysicsWorld {
            bodies,
            multibody_joints,
            ..
        } = physics;
        let mb = multibody_joints
            .get_mut(multibody)
            .expect("just inserted")
            .0;
        // Fixes the root (the base is a fixed body), leaving the seven joint DoFs.
        mb.forward_kinematics(bodies, true);
        assert_eq!(mb.ndofs(), ARM_JOINTS, "one DoF per revolute joint");
        mb.damping_mut().fill(0.0);
        mb.apply_displacements(posture);
        mb.forward_kinematics(bodies, false);
        mb.update_rigid_bodies(bodies, true);

        let start = to_unit(*bodies[links[ARM_JOINTS - 1]].rotation());
        let mut arm = Self {
            config: config.clone(),
            links,
            multibody,
            inertia,
            target: (!rigid).then_some(start),
            alpha: Vector3::zeros(),
            state: ArmState {
                q: Joints::zeros(),
                qd: Joints::zeros(),
                jacobian: Default::default(),
                mass_matrix: JointMatrix::identity(),
                gravity_torque: Joints::zeros(),
                bias_torque: Joints::zeros(),
                grip_bias: SVector::zeros(),
                rotation: start,
                operational: None,
            },
            torque_ff: Vector3::zeros(),
            previous: None,
            hand: None,
        };
        arm.sense(world);
        arm
    }

    /// The grip's Jacobian, mass matrix and gravity torques as rapier's multibody has them now.
    fn read_state(&mut self, world: &World) {
        let physics = &world.physics;
        let gravity = to_na(physics.gravity);
        // The scene's step, not rapier's substep.
        let dt = world.dt();
        let bodies = &physics.bodies;
        let mb = multibody(physics, self.multibody);
        // No forward kinematics here: rapier's last substep ran it after integrating, and
        // `insert` after placing the arm, so the link poses and Jacobians are the current ones.
        let s = &mut self.state;
        s.qd.copy_from(&mb.generalized_velocity().rows(0, ARM_JOINTS));
        s.mass_matrix.fill(0.0);
        s.gravity_torque.fill(0.0);
        s.bias_torque.fill(0.0);
        let mut jacobians = [Jacobian::zeros(); ARM_JOINTS];
        for i in 0..ARM_JOINTS {
            // Link 0 of the multibody is the base.
            s.q[i] = joint_angle(mb, i);
            let j = mb.body_jacobian(i + 1);
            let jac = Jacobian::from_fn(|r, c| j[(r, c)]);
            jacobians[i] = jac;
            let rb = &bodies[self.links[i]];
            let orientation = to_unit(*rb.rotation());
            let rotation = orientation.to_rotation_matrix();
            let inertia: Matrix3<f64> =
                rotation * Matrix3::from_diagonal(&self.inertia[i]) * rotation.transpose();
            let m = self.config.link_masses[i];
            let (jv, jw) = (jac.fixed_rows::<3>(0), jac.fixed_rows::<3>(3));
            s.mass_matrix += jv.transpose() * jv * m + jw.transpose() * inertia * jw;
            s.gravity_torque -= jv.transpose() * gravity * m;
            // Velocity-product terms: the link's acceleration at zero joint acceleration,
            // J' q' (finite difference over the step), and the gyroscopic torque w x I w.
            let bias = self
                .previous
                .map_or(SVector::<f64, 6>::zeros(), |p| (jac - p[i]) * s.qd / dt);
            let omega: Vector3<f64> = jw * s.qd;
            let linear = bias.fixed_rows::<3>(0) * m;
            let angular = inertia * bias.fixed_rows::<3>(3) + omega.cross(&(inertia * omega));
            s.bias_torque += jv.transpose() * linear + jw.transpose() * angular;
            if i == ARM_JOINTS - 1 {
                s.jacobian = jac;
                s.grip_bias = bias;
                s.rotation = orientation;
            }
        }
        s.update_operational_space();
        self.previous = Some(jacobians);
        self.torque_ff = Vector3::zeros();
    }

    /// Applies the joint torques `tau` (N m) as equal and opposite link torques about each
    /// joint's axis (see the module docs), and `push` (N) at the grip, replacing all earlier
    /// user forces on the links.
    fn apply_joint_torques(&self, physics: &mut PhysicsWorld, tau: &Joints, push: &Vector3<f64>) {
        let bodies = &mut physics.bodies;
        for &link in &self.links {
            // Two separate accumulators: `reset_forces` leaves the user torque alone.
            bodies[link].reset_forces(false);
            bodies[link].reset_torques(false);
        }
        for i in 0..ARM_JOINTS {
            // The angular Jacobian column of joint i is its axis in world.
            let axis = self.state.jacobian.fixed_view::<3, 1>(3, i).into_owned();
            let torque = to_glam(&(axis * tau[i]));
            bodies[self.links[i]].add_torque(torque, false);
            // Joint 0's parent is the fixed base, on which a torque does nothing.
            if i > 0 {
                bodies[self.links[i - 1]].add_torque(-torque, false);
            }
        }
        bodies[self.grip()].add_force(to_glam(push), false);
    }

    fn grip(&self) -> RigidBodyHandle {
        self.links[ARM_JOINTS - 1]
    }

    /// Stops every joint: the arm is at rest (rapier rebuilds the link velocities from these).
    fn stop(&self, physics: &mut PhysicsWorld) {
        multibody_mut(physics, self.multibody)
            .generalized_velocity_mut()
            .fill(0.0);
    }
}

impl EndEffector for Arm {
    fn sense(&mut self, world: &mut World) {
        self.read_state(world);
    }

    fn position(&self, world: &World) -> Vector3<f64> {
        to_na(world.physics.bodies[self.grip()].center_of_mass())
    }

    fn velocity(&self, world: &World) -> Vector3<f64> {
        to_na(world.physics.bodies[self.grip()].linvel())
    }

    fn orientation(&self, world: &World) -> UnitQuaternion<f64> {
        let q = world.physics.bodies[self.grip()].rotation();
        UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z))
    }

    fn angular_velocity(&self, world: &World) -> Vector3<f64> {
        to_na(world.physics.bodies[self.grip()].angvel())
    }

    /// Eq (11) with the arm's own operational-space inertia in place of `M` (see
    /// [`ArmConfig`]): `F = [Lambda_6 ((x_d'', 0) - J' q')]_v - D (v - x_d') - K (x - x_d)`,
    /// keeping the rotational part of the feed-forward for `actuate`. At a singularity, where
    /// `Lambda_6` is undefined, the feed-forward is dropped.
    fn command(
        &mut self,
        impedance: &Impedance,
        desired: &DesiredState,
        x: &Vector3<f64>,
        v: &Vector3<f64>,
    ) -> Vector3<f64> {
        let ff = feed_forward(&self.state, &desired.a).unwrap_or_default();
        self.torque_ff = ff.fixed_rows::<3>(3).into_owned();
        impedance.force_with_feed_forward(&ff.fixed_rows::<3>(0).into_owned(), desired, x, v)
    }

    /// The rigid grip's rotational impedance with the arm's own inertia in place of `I`:
    /// `T = [Lambda_6 (0, w_d')]_w - D_R (w - w_d) + 2 K_R eta eps`, the feed-forward of the
    /// desired angular acceleration added in `actuate` (to the force too: `Lambda_6` couples
    /// them). At a singularity the feed-forward is dropped, as for the translation.
    fn rotational_command(
        &mut self,
        gains: &RotationalGains,
        desired: &DesiredOrientation,
        q: &UnitQuaternion<f64>,
        omega: &Vector3<f64>,
    ) -> Vector3<f64> {
        self.alpha = desired.alpha;
        gains.elastic_moment(&desired.q, q) - (omega - desired.omega) * gains.damping
    }

    /// Joint torques of the control law, applied as equal and opposite link torques about each
    /// joint's axis (see the module docs); `torque` adds to the grip's wrench, the push acts at
    /// the grip.
    fn actuate(
        &mut self,
        world: &mut World,
        command: Vector3<f64>,
        torque: Vector3<f64>,
        push: Vector3<f64>,
    ) {
        let mut force = command;
        let mut torque = self.torque_ff + torque;
        if let (None, Some((_, lambda))) = (&self.target, &self.state.operational) {
            // A rigid grip's desired angular acceleration through `Lambda_6`.
            let ff = lambda.fixed_columns::<3>(3) * self.alpha;
            force += ff.fixed_rows::<3>(0);
            torque += ff.fixed_rows::<3>(3);
        }
        let tau = joint_torques(
            &self.config,
            &self.state,
            &force,
            &torque,
            self.target.as_ref(),
        );
        self.apply_joint_torques(&mut world.physics, &tau, &push);
    }

    fn set_held(&mut self, world: &mut World, held: bool) {
        if held == self.hand.is_some() {
            return;
        }
        let physics = &mut world.physics;
        self.stop(physics);
        if held {
            // A fixed body at the grip's pose, welded to the grip (position and orientation):
            // a hand holding the flange still.
            let grip = &physics.bodies[self.grip()];
            let pose = DPose3::from_parts(grip.center_of_mass(), *grip.rotation());
            let body = physics.insert_body(RigidBodyBuilder::fixed().pose(pose).build());
            let weld = FixedJointBuilder::new()
                .local_frame2(DPose3::from_translation(to_glam(&grip_local())))
                .contacts_enabled(false);
            let joint = physics.insert_impulse_joint(body, self.grip(), weld);
            self.hand = Some(Hand { body, joint });
        } else if let Some(hand) = self.hand.take() {
            physics.remove_impulse_joint(hand.joint);
            physics.remove_body(hand.body);
        }
    }

    fn attach_point(&self) -> AttachPoint {
        AttachPoint::new(self.grip(), grip_local())
    }

    fn kinetic_energy(&self, world: &World) -> f64 {
        self.links
            .iter()
            .map(|&l| world.physics.bodies[l].kinetic_energy())
            .sum()
    }

    fn joint_angles(&self, world: &World) -> Option<[f64; ARM_JOINTS]> {
        let mb = multibody(&world.physics, self.multibody);
        Some(std::array::from_fn(|i| joint_angle(mb, i)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::arm_kinematics::base_pose;
    use crate::scene::config::SceneConfig;

    fn arm(gravity: Vector3<f64>) -> (World, Arm) {
        let config = SceneConfig {
            gravity,
            ..SceneConfig::default()
        };
        let mut world = World::new(&config);
        let arm_config = ArmConfig::default();
        let base = base_pose(&arm_config.rest_posture, &Vector3::zeros(), &Vector3::x());
        let arm = Arm::insert(
            &mut world,
            &arm_config,
            &base,
            &arm_config.rest_posture,
            false,
        );
        (world, arm)
    }

    #[test]
    fn a_pair_of_link_torques_is_a_joint_torque() {
        // From rest, without gravity, one step of the pairs for tau must change the joint
        // velocities by dt M^-1 tau (M from the link Jacobians), joint by joint.
        for joint in 0..ARM_JOINTS {
            let (mut world, mut arm) = arm(Vector3::zeros());
            let mut tau = Joints::zeros();
            tau[joint] = 1.0;
            arm.sense(&mut world);
            let expected = arm.state.mass_matrix.try_inverse().unwrap() * tau * 1e-3;
            arm.apply_joint_torques(&mut world.physics, &tau, &Vector3::zeros());
            world.step(None);
            arm.sense(&mut world);
            let got = arm.state.qd;
            assert!(
                (got - expected).norm() < 1e-3 * expected.norm(),
                "joint {joint}: {got} vs {expected}"
            );
        }
    }

    #[test]
    fn the_gravity_torque_holds_the_links() {
        let (mut world, mut arm) = arm(Vector3::new(0.0, 0.0, -9.81));
        for _ in 0..100 {
            arm.sense(&mut world);
            let tau = arm.state.gravity_torque;
            arm.apply_joint_torques(&mut world.physics, &tau, &Vector3::zeros());
            world.step(None);
        }
        arm.sense(&mut world);
        assert!(arm.state.qd.norm() < 1e-9, "{}", arm.state.qd);
    }
}
