//! One articulated arm in the rapier world: a multibody of the revolute joints of its
//! [`ArmModel`](super::arm_model::ArmModel) on a fixed base, driven by the controller of
//! `arm_control.rs`. With
//! `world.rs`, the only file that names rapier types.
//!
//! Facts about rapier3d-f64 0.36.1 that this file relies on, checked against its sources
//! (`dynamics/joint/multibody_joint/`) and by `tests/arms.rs`:
//!
//! - A multibody starts with a free (6-DoF) root; `Multibody::forward_kinematics(bodies, true)`
//!   turns it into a fixed root once it sees the base body is fixed, leaving one DoF per joint
//!   (assembly ids in link order). Every non-root link must be dynamic (it asserts),
//!   so a hold cannot make the flange kinematic: a hand is a fixed body welded to the flange by
//!   an impulse joint for the hold's duration.
//! - A revolute multibody joint's angle is `coords()[3]` (rotation about frame 1's x axis, which
//!   `RevoluteJointBuilder::new(axis)` aligns with `axis`, completing the frame with the
//!   minimal rotation from x; a joint whose origin turns its frame gets frame 1 = origin *
//!   frame 2, so that the angle is 0 where the URDF has it); joint limits (`limits([lo, hi])`)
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
//!   force read-out in `world.rs` is exact on an arm too (`tests/arms.rs`: hanging beam, squeeze),
//!   wherever on the last link the grip is: the built-in arm's is its centre of mass, a URDF
//!   arm's its tool point (`tests/urdf.rs`: the 6-DoF arms' hanging beam).
//! - A body's `additional_mass_properties` reach its mass properties only at the first step
//!   (or at `recompute_mass_properties_from_colliders`, which we call on insertion): before, its
//!   centre of mass is its origin and the multibody's Jacobians use that.

use nalgebra::{Isometry3, Matrix3, Quaternion, SVector, SymmetricEigen, UnitQuaternion, Vector3};
use rapier3d_f64::glamx::{DPose3, DQuat, DVec3};
use rapier3d_f64::prelude::{
    FixedJointBuilder, GenericJoint, ImpulseJointHandle, MassProperties, Multibody,
    MultibodyJointHandle, PhysicsWorld, RevoluteJointBuilder, RigidBodyBuilder, RigidBodyHandle,
};

use super::arm_config::ArmConfig;
use super::arm_control::{damping_rate, feed_forward, joint_torques, ArmState, Jacobian, Joints};
use super::arm_model::ArmLink;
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

/// The link's mass properties for rapier: a diagonal inertia tensor as it is (bit for bit),
/// any other through its principal axes.
fn mass_properties(link: &ArmLink) -> MassProperties {
    let com = to_glam(&link.com);
    let i = &link.inertia;
    if i == &Matrix3::from_diagonal(&i.diagonal()) {
        return MassProperties::new(com, link.mass, to_glam(&i.diagonal()));
    }
    let SymmetricEigen {
        mut eigenvectors,
        mut eigenvalues,
    } = i.symmetric_eigen();
    if eigenvectors.determinant() < 0.0 {
        eigenvectors.swap_columns(1, 2);
        eigenvalues.swap_rows(1, 2);
    }
    let frame = UnitQuaternion::from_matrix(&eigenvectors);
    MassProperties::with_principal_inertia_frame(
        com,
        link.mass,
        to_glam(&eigenvalues),
        to_quat(&frame),
    )
}

/// A hold in progress: the fixed "hand" body and its weld to the flange.
struct Hand {
    body: RigidBodyHandle,
    joint: ImpulseJointHandle,
}

/// A serial arm under Cartesian impedance control (see [`ArmConfig`]).
pub(crate) struct Arm {
    config: ArmConfig,
    /// Link bodies, base side first; the last carries the grip.
    links: Vec<RigidBodyHandle>,
    /// The multibody joint of the last link: a handle to the arm's multibody.
    multibody: MultibodyJointHandle,
    /// The grip's pose in the last link's frame (the model's tool frame).
    tool: Isometry3<f64>,
    /// The grip is the last link's centre of mass (the built-in arm): its position and
    /// velocity are rapier's own, and its Jacobian the link's.
    grip_at_com: bool,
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
    /// Every link's Jacobian and then the grip's at the previous `sense`, for `J' = (J -
    /// J_prev) / dt`; empty before the first.
    previous: Vec<Jacobian>,
    /// The same at this `sense` (kept to reuse its storage).
    current: Vec<Jacobian>,
    hand: Option<Hand>,
    /// The joint torques of this step (N m), kept to reuse its storage.
    tau: Joints,
}

/// Angle of joint `i` (rad) as the multibody has it now (link 0 is the base).
fn joint_angle(mb: &Multibody, i: usize) -> f64 {
    mb.link(i + 1)
        .expect("one multibody link per joint")
        .joint()
        .coords()[3]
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
        posture: &[f64],
        rigid: bool,
    ) -> Self {
        let model = &config.model;
        let n = model.dof();
        let physics = &mut world.physics;
        let base_body = physics.insert_body(RigidBodyBuilder::fixed().pose(to_pose(base)).build());
        let frames = model.link_frames(posture);
        let mut parent = base_body;
        let mut last_joint = None;
        let mut links = Vec::with_capacity(n);
        for (i, (joint, link)) in model.joints.iter().zip(&model.links).enumerate() {
            let body = RigidBodyBuilder::dynamic()
                .pose(to_pose(&(base * frames[i])))
                // No collider: the mass is exactly this.
                .additional_mass_properties(mass_properties(link))
                .can_sleep(false)
                .build();
            let body = physics.insert_body(body);
            // rapier defers the mass properties to the first step; the Jacobians of the first
            // `sense` (and the grip's centre of mass) need them now.
            physics.bodies[body].recompute_mass_properties_from_colliders(&physics.colliders);
            let axis = to_glam(&joint.axis);
            let mut data: GenericJoint = RevoluteJointBuilder::new(axis)
                .local_anchor1(to_glam(&joint.origin.translation.vector))
                .local_anchor2(DVec3::ZERO)
                .limits([joint.lower, joint.upper])
                .contacts_enabled(false)
                .into();
            if joint.origin.rotation != UnitQuaternion::identity() {
                // Frame 1 turned by the origin, so the child sits at `origin` at angle 0.
                let turn = to_quat(&joint.origin.rotation) * data.local_frame2.rotation;
                data.set_local_frame1(DPose3::from_parts(data.local_frame1.translation, turn));
            }
            last_joint = physics.insert_multibody_joint(parent, body, data);
            parent = body;
            links.push(body);
        }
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
        // Fixes the root (the base is a fixed body), leaving the joint DoFs.
        mb.forward_kinematics(bodies, true);
        assert_eq!(mb.ndofs(), n, "one DoF per revolute joint");
        mb.damping_mut().fill(0.0);
        mb.armature_mut().copy_from_slice(&config.armature);
        mb.apply_displacements(posture);
        mb.forward_kinematics(bodies, false);
        mb.update_rigid_bodies(bodies, true);

        let tool = model.tool;
        let start = to_unit(*bodies[links[n - 1]].rotation()) * tool.rotation;
        let mut arm = Self {
            config: config.clone(),
            links,
            multibody,
            tool,
            grip_at_com: tool.translation.vector == model.links[n - 1].com,
            target: (!rigid).then_some(start),
            alpha: Vector3::zeros(),
            state: ArmState::new(n, start),
            torque_ff: Vector3::zeros(),
            previous: Vec::new(),
            current: vec![Jacobian::zeros(n); n + 1],
            hand: None,
            tau: Joints::zeros(n),
        };
        arm.sense(world);
        arm
    }

    /// Refuses an arm whose joints are too light for the controller's damping at the scene's
    /// step: `dt lambda_max(M^-1 J^T diag(D, D_rot) J)` must stay below 1, half the explicit
    /// update's stability limit (see [`ArmConfig::armature`]). `damping` is the grip's
    /// translational damping `D` (N s/m), `rotational_damping` the rotational one (N m s/rad).
    pub(crate) fn check_damping(
        &self,
        dt: f64,
        damping: &Matrix3<f64>,
        rotational_damping: f64,
    ) -> crate::error::Result<()> {
        let rate = damping_rate(&self.state, damping, rotational_damping).unwrap_or(f64::INFINITY);
        if rate * dt < 1.0 {
            return Ok(());
        }
        Err(crate::error::Error::invalid(
            "arm.armature",
            format!(
                "joints of '{}' heavy enough for the damping at dt = {dt} s: dt times the fastest \
                 damping rate below 1 (add reflected rotor inertia, kg m², to the light joints, \
                 or lower the damping)",
                self.config.model.name
            ),
            format!("{rate} 1/s x {dt} s = {}", rate * dt),
        ))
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
        let n = self.links.len();
        let s = &mut self.state;
        s.qd.copy_from(&mb.generalized_velocity().rows(0, n));
        s.clear_sums();
        for (i, a) in self.config.armature.iter().enumerate() {
            s.mass_matrix[(i, i)] += a;
        }
        let first = self.previous.is_empty();
        for i in 0..n {
            // Link 0 of the multibody is the base.
            s.q[i] = joint_angle(mb, i);
            let j = mb.body_jacobian(i + 1);
            let jac = &mut self.current[i];
            for r in 0..6 {
                for c in 0..n {
                    jac[(r, c)] = j[(r, c)];
                }
            }
            let rb = &bodies[self.links[i]];
            let orientation = to_unit(*rb.rotation());
            let rotation = orientation.to_rotation_matrix();
            let link = &self.config.model.links[i];
            let inertia: Matrix3<f64> = rotation * link.inertia * rotation.transpose();
            let previous = (!first).then(|| &self.previous[i]);
            s.add_link(
                &self.current[i],
                previous,
                link.mass,
                &inertia,
                &gravity,
                dt,
            );
            if i == n - 1 {
                s.rotation = orientation * self.tool.rotation;
            }
        }
        // The grip's Jacobian: the last link's, moved from its centre of mass to the tool point
        // (v_grip = v_com + w x r).
        let (links, grip) = self.current.split_at_mut(n);
        let grip = &mut grip[0];
        grip.copy_from(&links[n - 1]);
        if !self.grip_at_com {
            let rb = &bodies[self.links[n - 1]];
            let r = to_unit(*rb.rotation())
                * (self.tool.translation.vector - self.config.model.links[n - 1].com);
            let cross = r.cross_matrix();
            for c in 0..n {
                let w: Vector3<f64> = grip.fixed_view::<3, 1>(3, c).into_owned();
                let shift = cross * w;
                let mut v = grip.fixed_view_mut::<3, 1>(0, c);
                v -= shift;
            }
        }
        s.jacobian.copy_from(grip);
        s.grip_bias = if first {
            SVector::<f64, 6>::zeros()
        } else {
            s.velocity_product(grip, &self.previous[n], dt)
        };
        s.update_operational_space();
        std::mem::swap(&mut self.previous, &mut self.current);
        if self.current.is_empty() {
            self.current = vec![Jacobian::zeros(n); n + 1];
        }
        self.torque_ff = Vector3::zeros();
    }

    /// Applies the joint torques `tau` (N m) as equal and opposite link torques about each
    /// joint's axis (see the module docs), and `push` (N) at the grip, replacing all earlier
    /// user forces on the links.
    fn apply_joint_torques(&self, physics: &mut PhysicsWorld, tau: &Joints, push: &Vector3<f64>) {
        let grip = self.grip_point(physics);
        let bodies = &mut physics.bodies;
        for &link in &self.links {
            // Two separate accumulators: `reset_forces` leaves the user torque alone.
            bodies[link].reset_forces(false);
            bodies[link].reset_torques(false);
        }
        for i in 0..self.links.len() {
            // The angular Jacobian column of joint i is its axis in world.
            let axis = self.state.jacobian.fixed_view::<3, 1>(3, i).into_owned();
            let torque = to_glam(&(axis * tau[i]));
            bodies[self.links[i]].add_torque(torque, false);
            // Joint 0's parent is the fixed base, on which a torque does nothing.
            if i > 0 {
                bodies[self.links[i - 1]].add_torque(-torque, false);
            }
        }
        // At the grip: on the built-in arm the last link's centre of mass, elsewhere the tool
        // point, where the push also turns the link.
        if self.grip_at_com {
            bodies[self.grip()].add_force(to_glam(push), false);
        } else {
            bodies[self.grip()].add_force_at_point(to_glam(push), to_glam(&grip), false);
        }
    }

    /// Where the grip is now (m, world): rapier's centre of mass of the last link where the
    /// grip is there, else the tool point on it.
    fn grip_point(&self, physics: &PhysicsWorld) -> Vector3<f64> {
        let rb = &physics.bodies[self.grip()];
        if self.grip_at_com {
            return to_na(rb.center_of_mass());
        }
        to_na(rb.translation()) + to_unit(*rb.rotation()) * self.tool.translation.vector
    }

    fn grip(&self) -> RigidBodyHandle {
        self.links[self.links.len() - 1]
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
        self.grip_point(&world.physics)
    }

    fn velocity(&self, world: &World) -> Vector3<f64> {
        let rb = &world.physics.bodies[self.grip()];
        let v = to_na(rb.linvel());
        if self.grip_at_com {
            return v;
        }
        v + to_na(rb.angvel()).cross(&(self.position(world) - to_na(rb.center_of_mass())))
    }

    fn orientation(&self, world: &World) -> UnitQuaternion<f64> {
        let q = world.physics.bodies[self.grip()].rotation();
        UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z)) * self.tool.rotation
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
        if let (None, Some((_, lambda))) = (&self.target, self.state.operational()) {
            // A rigid grip's desired angular acceleration through `Lambda_6`.
            let ff = lambda.fixed_columns::<3>(3) * self.alpha;
            force += ff.fixed_rows::<3>(0);
            torque += ff.fixed_rows::<3>(3);
        }
        // Out of `self` for the call (an empty vector does not allocate), then put back.
        let mut tau = std::mem::replace(&mut self.tau, Joints::zeros(0));
        joint_torques(
            &self.config,
            &mut self.state,
            &force,
            &torque,
            self.target.as_ref(),
            &mut tau,
        );
        self.apply_joint_torques(&mut world.physics, &tau, &push);
        self.tau = tau;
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
            let local = self.tool.translation.vector;
            let at = self.grip_point(physics);
            let pose = DPose3::from_parts(to_glam(&at), *physics.bodies[self.grip()].rotation());
            let body = physics.insert_body(RigidBodyBuilder::fixed().pose(pose).build());
            let weld = FixedJointBuilder::new()
                .local_frame2(DPose3::from_translation(to_glam(&local)))
                .contacts_enabled(false);
            let joint = physics.insert_impulse_joint(body, self.grip(), weld);
            self.hand = Some(Hand { body, joint });
        } else if let Some(hand) = self.hand.take() {
            physics.remove_impulse_joint(hand.joint);
            physics.remove_body(hand.body);
        }
    }

    fn attach_point(&self) -> AttachPoint {
        AttachPoint::new(self.grip(), self.tool.translation.vector)
    }

    fn kinetic_energy(&self, world: &World) -> f64 {
        self.links
            .iter()
            .map(|&l| world.physics.bodies[l].kinetic_energy())
            .sum()
    }

    fn joint_angles(&self, world: &World, out: &mut [f64]) -> bool {
        let mb = multibody(&world.physics, self.multibody);
        for (i, q) in out.iter_mut().enumerate() {
            *q = joint_angle(mb, i);
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::arm_kinematics::base_pose;
    use crate::scene::config::SceneConfig;

    /// The built-in arm, and the 6-DoF arm of `six.urdf` (turned joint frames, products of
    /// inertia, a tool off the last link's centre of mass) at a bent rest posture.
    fn models() -> [ArmConfig; 2] {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("python/coopdmp/data/six.urdf");
        let six = crate::scene::ArmModel::from_urdf_file(&path, None).unwrap();
        [
            ArmConfig::default(),
            ArmConfig {
                rest_posture: vec![0.0, 0.9, 1.3, -0.6, std::f64::consts::FRAC_PI_2, 0.0],
                armature: vec![0.05, 0.05, 0.05, 0.01, 0.01, 0.01],
                ..ArmConfig::for_model(six)
            },
        ]
    }

    fn arm_of(arm_config: &ArmConfig, gravity: Vector3<f64>) -> (World, Arm) {
        let config = SceneConfig {
            gravity,
            ..SceneConfig::default()
        };
        let mut world = World::new(&config);
        let base = base_pose(
            &arm_config.model,
            &arm_config.rest_posture,
            &Vector3::zeros(),
            &Vector3::x(),
        );
        let arm = Arm::insert(
            &mut world,
            arm_config,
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
        for (config, joint) in models()
            .iter()
            .flat_map(|c| (0..c.dof()).map(move |j| (c, j)))
        {
            let (mut world, mut arm) = arm_of(config, Vector3::zeros());
            let mut tau = Joints::zeros(config.dof());
            tau[joint] = 1.0;
            arm.sense(&mut world);
            let expected = arm.state.mass_matrix.clone().try_inverse().unwrap() * &tau * 1e-3;
            arm.apply_joint_torques(&mut world.physics, &tau, &Vector3::zeros());
            world.step(None);
            arm.sense(&mut world);
            let got = arm.state.qd.clone();
            assert!(
                (&got - &expected).norm() < 1e-3 * expected.norm(),
                "{} joint {joint}: {got} vs {expected}",
                config.model.name
            );
        }
    }

    #[test]
    fn the_gravity_torque_holds_the_links() {
        for config in models() {
            let (mut world, mut arm) = arm_of(&config, Vector3::new(0.0, 0.0, -9.81));
            for _ in 0..100 {
                arm.sense(&mut world);
                let tau = arm.state.gravity_torque.clone();
                arm.apply_joint_torques(&mut world.physics, &tau, &Vector3::zeros());
                world.step(None);
            }
            arm.sense(&mut world);
            assert!(
                arm.state.qd.norm() < 1e-9,
                "{}: {}",
                config.model.name,
                arm.state.qd
            );
        }
    }
}
