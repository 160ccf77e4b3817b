//! A carrier welded to the object (`Grip::Rigid`): a point body of mass `m` and isotropic
//! inertia `I` centred on its grip, simulated as part of the object's rigid body
//! ([`super::world::Payload::insert_welded`]). Its forces and torques act on that body at the
//! grip; what the object exerts on it is its own Newton-Euler balance over the step,
//! `m (v_end - v_start) / dt - known` and `I (w_end - w_start) / dt - known torques`, with `v`
//! the velocity of the grip point and `w` the body's angular velocity (exact for a rigid grip:
//! the carrier moves with the object, and an isotropic inertia has no gyroscopic term). It
//! names rapier, as the other files of the world do.

use nalgebra::{UnitQuaternion, Vector3};
use rapier3d_f64::prelude::RigidBodyHandle;

use super::end_effector::{Balance, EndEffector};
use super::world::{to_glam, to_na, to_na_quat, velocity_at, AttachPoint, World};

/// One welded carrier (see the module docs).
pub(crate) struct Welded {
    /// The composite body of the object and its carriers.
    body: RigidBodyHandle,
    /// The grip point (m, the body's frame).
    grip: Vector3<f64>,
    /// The composite's centre of mass (m, the body's frame).
    com: Vector3<f64>,
    /// The carrier's orientation in the body's frame (it starts in the world's).
    rest: UnitQuaternion<f64>,
    mass: f64,
    inertia: f64,
    /// The force `actuate` set for the step (N; command, weight compensation and push).
    force: Vector3<f64>,
    /// The torque `actuate` set for the step (N m).
    torque: Vector3<f64>,
}

impl Welded {
    pub(super) fn new(
        body: RigidBodyHandle,
        grip: Vector3<f64>,
        com: Vector3<f64>,
        rest: UnitQuaternion<f64>,
        mass: f64,
        inertia: f64,
    ) -> Self {
        Self {
            body,
            grip,
            com,
            rest,
            mass,
            inertia,
            force: Vector3::zeros(),
            torque: Vector3::zeros(),
        }
    }

    fn rotation(&self, world: &World) -> UnitQuaternion<f64> {
        to_na_quat(*world.physics.bodies[self.body].rotation())
    }
}

impl EndEffector for Welded {
    fn position(&self, world: &World) -> Vector3<f64> {
        to_na(world.physics.bodies[self.body].translation()) + self.rotation(world) * self.grip
    }

    fn velocity(&self, world: &World) -> Vector3<f64> {
        velocity_at(world, self.body, &self.position(world))
    }

    fn orientation(&self, world: &World) -> UnitQuaternion<f64> {
        self.rotation(world) * self.rest
    }

    fn angular_velocity(&self, world: &World) -> Vector3<f64> {
        to_na(world.physics.bodies[self.body].angvel())
    }

    /// Adds (the object's body is reset once per step, `Payload::reset_forces`) the force at
    /// the grip as a force and a torque about the composite's centre of mass.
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
        let rotation = self.rotation(world);
        let lever = rotation * (self.grip - self.com);
        let rb = &mut world.physics.bodies[self.body];
        rb.add_force(to_glam(&force), true);
        rb.add_torque(to_glam(&(torque + lever.cross(&force))), true);
    }

    /// Holds are refused with rigid grips (`Scene::new`); a welded carrier is never held.
    fn set_held(&mut self, _world: &mut World, _held: bool) {}

    fn attach_point(&self) -> AttachPoint {
        AttachPoint::new(self.body, self.grip)
    }

    fn kinetic_energy(&self, world: &World) -> f64 {
        let (v, w) = (self.velocity(world), self.angular_velocity(world));
        0.5 * self.mass * v.norm_squared() + 0.5 * self.inertia * w.norm_squared()
    }

    fn momentum_balance(&self, world: &World) -> Option<Balance> {
        Some(Balance {
            linear: self.velocity(world) * self.mass,
            angular: self.angular_velocity(world) * self.inertia,
            force: self.force + to_na(world.physics.gravity) * self.mass,
            torque: self.torque,
        })
    }
}
