//! With `point_mass.rs` and `arm.rs` (the two end-effector models), the only file that names
//! rapier: the physics world, the beam and its spherical joints, the read-out of joint forces,
//! and the glam <-> nalgebra vector conversions.
//!
//! Facts about rapier3d-f64 0.36.1 checked against its sources and by `tests/scene.rs`:
//!
//! - Math is glam (`DVec3`, `DQuat`, `glamx::DPose3`), not nalgebra; we convert at this file's
//!   boundary only ([`to_glam`], [`to_na`]).
//! - `IntegrationParameters::num_solver_iterations` is also the number of substeps: the island
//!   solver integrates `num_solver_iterations` substeps of `dt / num_solver_iterations` (plus any
//!   per-body `additional_solver_iterations`, which we never set). Each substep applies the
//!   external forces, runs one biased Gauss-Seidel sweep (`num_internal_pgs_iterations` = 1),
//!   integrates the positions and runs one unbiased sweep; joint impulses restart from zero each
//!   substep (`warmstart_joints` is off by default).
//! - `ImpulseJoint::impulses` holds, per locked axis, the impulse of the last substep only. The
//!   solver adds `+impulse` to body 1 and `-impulse` to body 2, along the axes of joint frame 1
//!   in world at the substep's start (body 1's rotation times `local_frame1`) -- but only after
//!   a modified Gram-Schmidt orthogonalisation of the rows in the bodies' mass metric
//!   (`finalize_constraints` in `joint_constraint_helper.rs`). So `R1 * R_frame1 * impulses[0..3]`
//!   is the joint's impulse only when the three linear rows are already mass-orthogonal;
//!   otherwise it is off (10 % on a beam turned by 11 degrees, in an early version of this file).
//!   We make the rows orthogonal by construction: body 1 is the *beam*, frame 1 sits on its
//!   principal axes at the grip point, and body 2 is the end-effector with the anchor at its
//!   centre of mass. Then the lever arm of body 1 lies along frame 1's x axis, body 2 has none,
//!   and the metric is diagonal in frame 1; `impulses[0]` alone is the axial impulse.
//! - `add_force` accumulates into a user force that stays until `reset_forces`: we reset and set
//!   the whole force every step.
//! - Bodies without colliders take their mass from `additional_mass_properties` exactly.
//!
//! # The force of a step: the mean over its substeps
//!
//! A step's force is what changes the bodies' momentum over the step: the sum of its substeps'
//! impulses over `dt`. Reading only the last substep's impulse (over `dt / substeps`) was off by
//! the force's change within the step, and worse, by the solver's substep-to-substep ring: on a
//! beam spun 90 degrees in 0.6 s by 0.073 N of a 1.09 N peak at 4 substeps, 0.16 N at 8, 0.30 N
//! at 16 (issue 18), while the mean converges to an independent rigid model at first order
//! (0.043, 0.021, 0.011 N; `tests/scene.rs`). Two ways to get the mean:
//!
//! - (a) the grip's momentum balance, `m (v_end - v_start) / dt - F_applied` (its weight is
//!   compensated): exact for a point mass, but not for an arm, whose hand link also feels the
//!   unknown multibody joint forces of its wrist, nor for a held grip (a kinematic body). The
//!   beam's own balance cannot stand in: a rigid body's momentum does not see the squeeze
//!   between its two grips, only their sum and the moment.
//! - (b) what [`World::step`] does: rapier steps `substeps` times by `dt / substeps` with one
//!   solver iteration each, and the beam's joint impulses are summed over them. It works for any
//!   body on either side of the joint (point mass, arm link, held grip). A rapier step of one
//!   substep is the same arithmetic as one substep of a longer step: the user forces stay over
//!   all of them, each starts from the poses and velocities the previous one left, the joint rows
//!   are rebuilt from zero impulse, and the soft-constraint coefficients depend on the substep
//!   length only; the spun-beam run ends with the same bits in the grips' positions as the single-step
//!   solve at 1 to 32 substeps, and the turned-beam and arm tests hold unchanged. What
//!   it costs: rapier's per-step bookkeeping (island and broad-phase updates, a few small
//!   allocations, `tests/no_alloc.rs`) runs once per substep instead of once per step.
//!
//! We use (b), the one route that holds for arms too. For point masses the record then closes
//! each grip's momentum balance (a) to rounding (1e-11 N), `tests/scene.rs`. For arms no such
//! identity is available (the wrist's multibody force is not reported), so `tests/arms.rs` checks
//! the read-out against statics (hanging beam, squeeze). Impulse joints on multibody links are
//! generic constraints, whose rows are not orthogonalised, and their impulses follow the same
//! rules per substep.

use nalgebra::Vector3;
use rapier3d_f64::glamx::{DPose3, DQuat, DVec3};
use rapier3d_f64::prelude::{
    ImpulseJointHandle, MassProperties, PhysicsWorld, RigidBodyBuilder, RigidBodyHandle,
    SphericalJointBuilder,
};

use super::config::{BeamConfig, SceneConfig};

/// nalgebra -> glam.
pub(super) fn to_glam(v: &Vector3<f64>) -> DVec3 {
    DVec3::new(v.x, v.y, v.z)
}

/// glam -> nalgebra.
pub(super) fn to_na(v: DVec3) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// The rapier world of one scene, with its fixed time step.
pub(crate) struct World {
    /// Open to the arm files of this folder (`arm.rs`), the other rapier users. Its
    /// `integration_parameters` hold one substep (`dt / substeps`, one solver iteration), not the
    /// scene's step: read the step from [`World::dt`].
    pub(super) physics: PhysicsWorld,
    /// The scene's step (s).
    dt: f64,
    substeps: usize,
}

/// A body and a point on it (body-local, m) where a joint attaches.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AttachPoint {
    body: RigidBodyHandle,
    local: Vector3<f64>,
}

impl AttachPoint {
    /// The point `local` (m, body frame) of `body`; keep it at the body's centre of mass.
    pub(super) fn new(body: RigidBodyHandle, local: Vector3<f64>) -> Self {
        Self { body, local }
    }
}

impl World {
    /// An empty world with `config`'s gravity, set up to advance `dt` in `solver_iterations`
    /// substeps of one solver iteration each (see the module docs).
    pub(crate) fn new(config: &SceneConfig) -> Self {
        let mut physics = PhysicsWorld::new();
        physics.gravity = to_glam(&config.gravity);
        let substeps = config.solver_iterations;
        physics.integration_parameters.dt = config.dt / substeps as f64;
        physics.integration_parameters.num_solver_iterations = 1;
        Self {
            physics,
            dt: config.dt,
            substeps,
        }
    }

    /// The scene's step (s): `substeps` rapier steps.
    pub(super) fn dt(&self) -> f64 {
        self.dt
    }

    /// Advances by one `dt`: `substeps` rapier steps of `dt / substeps`, the user forces held
    /// over all of them. With a beam, sums its joints' impulses over the substeps, for
    /// [`Beam::grip_force`].
    pub(crate) fn step(&mut self, mut beam: Option<&mut Beam>) {
        if let Some(beam) = beam.as_deref_mut() {
            beam.impulse = [DVec3::ZERO; 2];
        }
        for _ in 0..self.substeps {
            // The rows of a substep lie along frame 1 at the substep's start.
            let frames = beam.as_deref().map(|b| b.joint_frames(self));
            self.physics.step();
            if let (Some(beam), Some(frames)) = (beam.as_deref_mut(), frames) {
                beam.add_impulses(self, frames);
            }
        }
    }
}

/// The carried beam and the two spherical joints that hold its ends.
pub(crate) struct Beam {
    body: RigidBodyHandle,
    /// Joint `k` has the beam as body 1 (frame 1 at its end `k`, along its principal axes) and the
    /// grip of end-effector `k` as body 2 (see the module docs for why this order).
    joints: [ImpulseJointHandle; 2],
    /// Impulse of each joint on the beam summed over the last step's substeps (N s, world).
    impulse: [DVec3; 2],
}

impl Beam {
    /// Inserts a beam between `grips[0]` and `grips[1]` at rest, its local x axis along the line
    /// between them, held by spherical joints (rotationally free grips, Section IV-D).
    pub(crate) fn insert(
        world: &mut World,
        config: &BeamConfig,
        grips: [(AttachPoint, Vector3<f64>); 2],
    ) -> Self {
        let (a, b) = (grips[0].1, grips[1].1);
        let axis = (b - a).normalize();
        let rotation = DQuat::from_rotation_arc(DVec3::X, to_glam(&axis));
        let center = (a + b) * 0.5;
        let body = RigidBodyBuilder::dynamic()
            .pose(DPose3::from_parts(to_glam(&center), rotation))
            // Principal axes = local axes, so frame 1 (identity rotation) is principal.
            .additional_mass_properties(MassProperties::new(
                DVec3::ZERO,
                config.mass,
                to_glam(&config.principal_inertia()),
            ))
            .can_sleep(false)
            .build();
        let body = world.physics.insert_body(body);
        let half = config.length / 2.0;
        let ends = [-half, half].map(|end| end * DVec3::X);
        let joints = std::array::from_fn(|k| {
            let grip = grips[k].0;
            let joint = SphericalJointBuilder::new()
                .local_anchor1(ends[k])
                .local_anchor2(to_glam(&grip.local))
                .contacts_enabled(false);
            world.physics.insert_impulse_joint(body, grip.body, joint)
        });
        Self {
            body,
            joints,
            impulse: [DVec3::ZERO; 2],
        }
    }

    /// The world rotation of each joint's frame 1 now.
    fn joint_frames(&self, world: &World) -> [DQuat; 2] {
        let rotation = *world.physics.bodies[self.body].rotation();
        self.joints
            .map(|handle| match world.physics.impulse_joints.get(handle) {
                Some(joint) => rotation * joint.data.local_frame1.rotation,
                // The scene never removes its joints.
                None => DQuat::IDENTITY,
            })
    }

    /// Adds the impulses of the substep just solved, along `frames` (frame 1 in world at the
    /// substep's start).
    fn add_impulses(&mut self, world: &World, frames: [DQuat; 2]) {
        for k in 0..2 {
            if let Some(joint) = world.physics.impulse_joints.get(self.joints[k]) {
                let imp = joint.impulses;
                self.impulse[k] += frames[k] * DVec3::new(imp[0], imp[1], imp[2]);
            }
        }
    }

    /// Force of the beam on the grip of end-effector `k` (N, world frame): the mean over the last
    /// step, its joint's impulse summed over the substeps divided by `dt` (see the module docs).
    pub(crate) fn grip_force(&self, world: &World, k: usize) -> Vector3<f64> {
        // `impulses` act on body 1, the beam; the grip (body 2) feels the opposite.
        -to_na(self.impulse[k]) / world.dt
    }

    /// Translational plus rotational kinetic energy of the beam (J).
    pub(crate) fn kinetic_energy(&self, world: &World) -> f64 {
        world.physics.bodies[self.body].kinetic_energy()
    }

    /// Centre of the beam (m).
    pub(crate) fn center(&self, world: &World) -> Vector3<f64> {
        to_na(world.physics.bodies[self.body].translation())
    }
}
