//! The seam between the controller and the mechanics of one end-effector.
//!
//! Today an end-effector is a point-like rigid body of mass `m` ([`super::world::PointMass`]);
//! later an articulated arm (a rapier multibody whose last link carries the grip) can implement
//! the same trait: it reads the grip's Cartesian position and velocity, turns a Cartesian force
//! command into link forces (`tau = J^T F`), and names the body and local point the beam's joint
//! attaches to. The scene's step loop talks to end-effectors only through this trait.
//!
//! Keep an arm's attach point at its last link's centre of mass (or undo rapier's row
//! orthogonalisation): the beam's force read-out in `world.rs` is exact because the grip side
//! of each joint has no lever arm.

use nalgebra::Vector3;

use super::world::{AttachPoint, World};

/// One end-effector in the physics world (see the module docs).
pub(crate) trait EndEffector {
    /// Grip position (m, world frame).
    fn position(&self, world: &World) -> Vector3<f64>;
    /// Grip velocity (m/s, world frame).
    fn velocity(&self, world: &World) -> Vector3<f64>;
    /// The mass the controller's gravity compensation must carry (kg).
    fn mass(&self) -> f64;
    /// Sets the Cartesian force (N, world) acting at the grip over the next step, replacing the
    /// previous one (rapier's user forces would otherwise accumulate across steps).
    fn apply_force(&self, world: &mut World, force: Vector3<f64>);
    /// Starts (`true`) or ends a hold: fixed where it is now, then released at rest.
    fn set_held(&mut self, world: &mut World, held: bool);
    /// Where a carried object attaches.
    fn attach_point(&self) -> AttachPoint;
    /// Kinetic energy of the moving parts (J).
    fn kinetic_energy(&self, world: &World) -> f64;
}
