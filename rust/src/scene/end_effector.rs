//! The seam between the controller and the mechanics of one end-effector.
//!
//! Two implementations: a point-like rigid body of mass `m` ([`super::point_mass::PointMass`],
//! the reference model) and an articulated arm whose tool frame on its last link is the grip
//! ([`super::arm::Arm`]). Each reads the grip's Cartesian position and velocity, turns the
//! impedance command into forces on its bodies (for the arm joint torques `tau = J^T F` plus
//! gravity compensation), and names the body and local point the beam's joint attaches to. The
//! scene's step loop talks to end-effectors only through this trait, in the order `set_held`,
//! `sense`, `position`/`velocity`, `command`, `actuate`.
//!
//! Keep an attach point at its body's centre of mass (or undo rapier's row orthogonalisation):
//! the beam's force read-out in `world.rs` is exact because the grip side of each joint has no
//! lever arm.

use nalgebra::{UnitQuaternion, Vector3};

use super::world::{AttachPoint, World};
use crate::impedance::{DesiredOrientation, DesiredState, Impedance, RotationalGains};

/// One end-effector in the physics world (see the module docs).
pub(crate) trait EndEffector: Send + Sync {
    /// Reads what the controller needs from the world at the start of a step (an arm's joint
    /// state, Jacobians and mass matrix); nothing for a point mass.
    fn sense(&mut self, _world: &mut World) {}
    /// Grip position (m, world frame).
    fn position(&self, world: &World) -> Vector3<f64>;
    /// Grip velocity (m/s, world frame).
    fn velocity(&self, world: &World) -> Vector3<f64>;
    /// Orientation of the grip's body (world frame).
    fn orientation(&self, world: &World) -> UnitQuaternion<f64>;
    /// Angular velocity of the grip's body (rad/s, world frame).
    fn angular_velocity(&self, world: &World) -> Vector3<f64>;
    /// The Cartesian force command of eq (11) at the grip (N) for measured `x` (m) and `v`
    /// (m/s). A point mass uses the configured `M`, which is its own mass; an arm keeps what
    /// `actuate` needs of it.
    fn command(
        &mut self,
        impedance: &Impedance,
        desired: &DesiredState,
        x: &Vector3<f64>,
        v: &Vector3<f64>,
    ) -> Vector3<f64> {
        impedance.force(desired, x, v)
    }
    /// With rigid grips: the rotational impedance's torque command at the grip (N m, world) for
    /// the measured orientation `q` and angular velocity `omega` (rad/s), after `command`. A
    /// body of the gains' isotropic inertia realises `gains.torque` exactly; an arm keeps what
    /// `actuate` needs of it (its own inertia in place of `I`).
    fn rotational_command(
        &mut self,
        gains: &RotationalGains,
        desired: &DesiredOrientation,
        q: &UnitQuaternion<f64>,
        omega: &Vector3<f64>,
    ) -> Vector3<f64> {
        gains.torque(desired, q, omega)
    }
    /// Sets everything acting on the end-effector over the next step, replacing the previous
    /// step's forces (rapier's user forces would otherwise accumulate): the grip force
    /// `command` (N) and `torque` (N m; zero unless the grip is rigid), the compensation of
    /// its own weight under the world's gravity, and an external `push` (N) at the grip.
    fn actuate(
        &mut self,
        world: &mut World,
        command: Vector3<f64>,
        torque: Vector3<f64>,
        push: Vector3<f64>,
    );
    /// Starts (`true`) or ends a hold: fixed where it is now, then released at rest.
    fn set_held(&mut self, world: &mut World, held: bool);
    /// Where a carried object attaches.
    fn attach_point(&self) -> AttachPoint;
    /// Kinetic energy of the moving parts (J).
    fn kinetic_energy(&self, world: &World) -> f64;
    /// For the object's wrench read-out: the momentum of the grip's body now and every force
    /// and torque on it other than the object's (as `actuate` set them for the step), where
    /// those are all that acts on it (a free point body); `None` where an unknown force acts too
    /// (an arm's wrist joint, the hold of a kinematic body).
    fn momentum_balance(&self, _world: &World) -> Option<Balance> {
        None
    }
    /// Writes the joint angles (rad, one per joint) into `out` and returns `true`; `false`
    /// (and `out` untouched) for a point mass.
    fn joint_angles(&self, _world: &World, _out: &mut [f64]) -> bool {
        false
    }
}

/// The momentum of a free grip body and what acts on it besides the object
/// ([`EndEffector::momentum_balance`]): over a step, `(after - before) / dt - known` is the
/// object's mean wrench on the grip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Balance {
    /// Linear momentum `m v` (kg m/s).
    pub(crate) linear: Vector3<f64>,
    /// Angular momentum about the centre of mass, `I w` (kg m²/s; isotropic `I`, so it is
    /// exact in any orientation).
    pub(crate) angular: Vector3<f64>,
    /// Every known force (N): user forces and gravity.
    pub(crate) force: Vector3<f64>,
    /// Every known torque about the centre of mass (N m).
    pub(crate) torque: Vector3<f64>,
}
