//! The point-mass end-effector, the scene's reference model (as `arm.rs` holds the articulated
//! one): a rigid body of mass `m` under the impedance force of eq (11), held by turning it
//! kinematic. It names rapier, as the other files of the world do (`world.rs`, `arm.rs`).

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rapier3d_f64::glamx::DVec3;
use rapier3d_f64::prelude::{MassProperties, RigidBodyBuilder, RigidBodyHandle, RigidBodyType};

use super::end_effector::{Balance, EndEffector};
use super::world::{to_glam, to_na, AttachPoint, World};

/// A point-like end-effector: a dynamic rigid body of mass `m` with an isotropic inertia, no
/// collider (so nothing collides with it), never sleeping.
pub(crate) struct PointMass {
    body: RigidBodyHandle,
    mass: f64,
    /// Isotropic moment of inertia (kg m²).
    inertia: f64,
    held: bool,
    /// The user force `actuate` set for the step (N).
    force: Vector3<f64>,
    /// The user torque `actuate` set for the step (N m).
    torque: Vector3<f64>,
}

impl PointMass {
    /// Inserts a body of `mass` (kg) and ball `radius` (m) at rest at `x` (m): the inertia of a
    /// solid ball, `2/5 m r²`.
    pub(crate) fn insert(world: &mut World, x: &Vector3<f64>, mass: f64, radius: f64) -> Self {
        let inertia = 0.4 * mass * radius * radius;
        let body = RigidBodyBuilder::dynamic()
            .translation(to_glam(x))
            .additional_mass_properties(MassProperties::new(
                DVec3::ZERO,
                mass,
                DVec3::splat(inertia),
            ))
            // A sleeping body reports no joint forces and ignores small commands.
            .can_sleep(false)
            // Its angular velocity stays exactly zero (no torque acts: the joints attach at the
            // centre of mass), and rapier's gyroscopic step returns a zero one unchanged.
            .gyroscopic_forces_enabled(false)
            .build();
        let body = world.physics.insert_body(body);
        Self {
            body,
            mass,
            inertia,
            held: false,
            force: Vector3::zeros(),
            torque: Vector3::zeros(),
        }
    }
}

impl EndEffector for PointMass {
    fn position(&self, world: &World) -> Vector3<f64> {
        to_na(world.physics.bodies[self.body].translation())
    }

    fn velocity(&self, world: &World) -> Vector3<f64> {
        to_na(world.physics.bodies[self.body].linvel())
    }

    fn orientation(&self, world: &World) -> UnitQuaternion<f64> {
        let q = world.physics.bodies[self.body].rotation();
        UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z))
    }

    fn angular_velocity(&self, world: &World) -> Vector3<f64> {
        to_na(world.physics.bodies[self.body].angvel())
    }

    fn actuate(
        &mut self,
        world: &mut World,
        command: Vector3<f64>,
        torque: Vector3<f64>,
        push: Vector3<f64>,
    ) {
        let force = command - to_na(world.physics.gravity) * self.mass + push;
        self.force = force;
        self.torque = torque;
        let rb = &mut world.physics.bodies[self.body];
        rb.reset_forces(false);
        // Ignored by rapier while the body is kinematic (held), as it should be.
        rb.add_force(to_glam(&force), true);
        if torque != Vector3::zeros() {
            rb.add_torque(to_glam(&torque), true);
        }
    }

    fn set_held(&mut self, world: &mut World, held: bool) {
        if held == self.held {
            return;
        }
        let rb = &mut world.physics.bodies[self.body];
        rb.reset_forces(false);
        // Held and released at rest. rapier ignores `set_linvel` on a position-based kinematic
        // body (its velocity comes from the next pose), so zero it on the dynamic side of the
        // switch: before holding, after releasing.
        let stop = |rb: &mut rapier3d_f64::prelude::RigidBody| {
            rb.set_linvel(DVec3::ZERO, true);
            rb.set_angvel(DVec3::ZERO, true);
        };
        if held {
            stop(rb);
            // A position-based kinematic body whose next pose is its current one stays put and
            // has infinite mass for the joint solver: a hand holding the gripper.
            rb.set_body_type(RigidBodyType::KinematicPositionBased, true);
            let pose = *rb.position();
            rb.set_next_kinematic_position(pose);
        } else {
            rb.set_body_type(RigidBodyType::Dynamic, true);
            stop(rb);
        }
        self.held = held;
    }

    fn momentum_balance(&self, world: &World) -> Option<Balance> {
        if self.held {
            return None;
        }
        let rb = &world.physics.bodies[self.body];
        Some(Balance {
            linear: to_na(rb.linvel()) * self.mass,
            angular: to_na(rb.angvel()) * self.inertia,
            force: self.force + to_na(world.physics.gravity) * self.mass,
            torque: self.torque,
        })
    }

    fn attach_point(&self) -> AttachPoint {
        AttachPoint::new(self.body, Vector3::zeros())
    }

    fn kinetic_energy(&self, world: &World) -> f64 {
        world.physics.bodies[self.body].kinetic_energy()
    }
}
