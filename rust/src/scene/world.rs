//! With `point_mass.rs`, `arm.rs` and `welded.rs` (the end-effector models), the only file that
//! names rapier: the physics world, the carried object (beam or plate) and its spherical joints,
//! the read-out of joint forces, and the glam <-> nalgebra vector conversions.
//!
//! # Rigid grips: one welded body, no joints
//!
//! With `Grip::Rigid` the object and its carriers are one rigid body ([`Payload::insert_welded`]),
//! each carrier a point body of its mass and isotropic inertia at its grip. Fixed impulse joints
//! were tried first and drift: rapier solves each joint once per substep, Gauss-Seidel, without
//! warm starting, and a beam whose inertia about its own axis (1.5e-4 kg m² for the default
//! beam) is 700 times below a carrier's (0.1 kg m²) passes almost none of one joint's moment to
//! the other -- two carriers twisted against each other by +-0.3 rad slipped on the beam by 0.26
//! rad in 7 s, and even across the beam (0.021 kg m²) by 2.5e-3 rad. Welding is what a rigid grip
//! is: rapier integrates the whole exactly, and each carrier's share of the object's wrench is
//! its own Newton-Euler balance (`welded.rs`), closed forms to 1e-6 (`tests/rigid_grip.rs`).
//!
//! Arms cannot be welded: the grip is a link of the arm's multibody, and the beam between two
//! arms closes a loop. They hold the beam by fixed impulse joints ([`Payload::insert`]),
//! whose force *and* moment are read from the joints' impulses summed over the substeps, as for
//! the spherical joints below: the linear rows along frame 1, the angular rows along the
//! columns of rapier's differential of the relative rotation (`store_joint_frames` has the
//! formula), unorthogonalised on a multibody link. The beam's momentum balance closes on them to
//! 6e-14 N while the arms lift and turn it (`tests/rigid_arms.rs`). With an arm on each side the
//! drift above does not appear (measured, not derived: the cause is presumably that the link
//! holding each grip has a rotational inertia far below a point carrier's 0.1 kg m², closer to
//! the beam's). What remains is each fixed joint's static give under load (a soft constraint
//! solved once per substep): 0.79 mrad under a 0.47 N m twist at 2 substeps, the same after 2 s
//! and 6 s.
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
//! - (b) rapier steps `substeps` times by `dt / substeps` with one solver iteration each, and
//!   the beam's joint impulses are summed over them ([`World::step`] with the beam). It works
//!   for any body on either side of the joint (point mass, arm link, held grip). A rapier step
//!   of one substep does nearly the arithmetic of one substep of a longer step: the user forces
//!   stay over all of them, each starts from the poses and velocities the previous one left,
//!   the joint rows are rebuilt from zero impulse, and the soft-constraint coefficients depend
//!   on the substep length only. Not bit for bit: the beam's spin about its own long axis (tiny
//!   inertia, driven by nothing) picks up rounding differences that the rest follows to 8e-8
//!   over 300 steps (the unit test below). The cost is rapier's per-step bookkeeping (islands,
//!   solver set-up, a few small allocations, `tests/no_alloc.rs`) once per substep: measured
//!   under load, a point-mass beam step at 4 substeps took 28 us this way against 9-15 us in
//!   one rapier step; an arm step (most of it the mass matrices, rebuilt per substep anyway)
//!   took 0-10 % longer.
//!
//! The scene uses both, each where it is exact: (a) when both grips are free point masses (no
//! extra cost; point-mass runs step exactly as before), (b) when
//! either is an arm or held. The unit test below holds them to each other: on a beam turned out
//! of every axis, squeezed, spun and lifted under gravity, the summed impulses close both grips'
//! momentum balance to 5e-12 N of 22 N. `tests/arms.rs` checks the arms' read-out against
//! statics (hanging beam, squeeze); impulse joints on multibody links are generic constraints,
//! whose rows are not orthogonalised, and their impulses follow the same rules per substep.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use rapier3d_f64::glamx::{DPose3, DQuat, DVec3};
use rapier3d_f64::prelude::{
    FixedJointBuilder, GenericJoint, ImpulseJointHandle, MassProperties, PhysicsWorld,
    RigidBodyBuilder, RigidBodyHandle, SphericalJointBuilder,
};

use super::config::{BeamConfig, SceneConfig};
use super::plate::PlateBody;
use super::welded::Welded;

/// nalgebra -> glam.
pub(super) fn to_glam(v: &Vector3<f64>) -> DVec3 {
    DVec3::new(v.x, v.y, v.z)
}

/// glam -> nalgebra.
pub(super) fn to_na(v: DVec3) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// The rapier world of one scene, with its fixed time step.
/// glam -> nalgebra, for a rotation.
pub(super) fn to_na_quat(q: DQuat) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z))
}

/// Velocity (m/s, world) of the point `x` (m, world) of `body`: rapier's `linvel` is its centre
/// of mass's.
pub(super) fn velocity_at(world: &World, body: RigidBodyHandle, x: &Vector3<f64>) -> Vector3<f64> {
    let rb = &world.physics.bodies[body];
    let com =
        to_na(rb.translation()) + to_na_quat(*rb.rotation()) * to_na(rb.local_center_of_mass());
    to_na(rb.linvel()) + to_na(rb.angvel()).cross(&(x - com))
}

pub(crate) struct World {
    /// Open to the arm files of this folder (`arm.rs`), the other rapier users. Its
    /// `integration_parameters.dt` is a substep's after a step with the beam's impulses summed:
    /// read the scene's step from [`World::dt`].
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
    /// The point `local` (m, body frame) of `body`: a point mass's centre of mass, an arm's tool
    /// point on its last link (a multibody link's joint rows are not orthogonalised, so the
    /// read-out is exact with a lever arm there too).
    pub(super) fn new(body: RigidBodyHandle, local: Vector3<f64>) -> Self {
        Self { body, local }
    }
}

impl World {
    /// An empty world with `config`'s gravity, `dt` and substeps (`solver_iterations`).
    pub(crate) fn new(config: &SceneConfig) -> Self {
        let mut physics = PhysicsWorld::new();
        physics.gravity = to_glam(&config.gravity);
        physics.integration_parameters.dt = config.dt;
        physics.integration_parameters.num_solver_iterations = config.solver_iterations;
        // No colliders, so nothing to sweep: CCD off skips its per-step checks of every body.
        physics.integration_parameters.max_ccd_substeps = 0;
        // Nor contacts: warm-starting acts on contact (and soft-body) impulses only -- joints
        // restart from zero each substep (`warmstart_joints` is off) -- and with it off
        // rapier skips its (empty) warm-start stages per substep. The same bits, 0.4 % fewer
        // instructions in a plate step.
        physics.integration_parameters.warmstart_coefficient = 0.0;
        Self {
            physics,
            dt: config.dt,
            substeps: config.solver_iterations,
        }
    }

    /// The scene's step (s).
    pub(super) fn dt(&self) -> f64 {
        self.dt
    }

    /// Advances by one `dt` in `substeps` substeps, the user forces held over all of them.
    /// Without `payload`, one rapier step of `substeps` solver iterations; with it, `substeps`
    /// rapier steps of `dt / substeps` and one iteration each, summing the payload joints'
    /// impulses for [`Payload::grip_force`] (the same arithmetic, see the module docs).
    pub(crate) fn step(&mut self, payload: Option<&mut Payload>) {
        let params = &mut self.physics.integration_parameters;
        let Some(payload) = payload else {
            params.dt = self.dt;
            params.num_solver_iterations = self.substeps;
            self.physics.step();
            return;
        };
        params.dt = self.dt / self.substeps as f64;
        params.num_solver_iterations = 1;
        payload.impulse.iter_mut().for_each(|i| *i = DVec3::ZERO);
        payload
            .angular_impulse
            .iter_mut()
            .for_each(|i| *i = Vector3::zeros());
        for _ in 0..self.substeps {
            // The rows of a substep lie along frame 1 at the substep's start.
            payload.store_joint_frames(self);
            self.physics.step();
            payload.add_impulses(self);
        }
    }
}

/// The carried object (a beam or a plate) and the spherical joints that hold it, one per grip.
pub(crate) struct Payload {
    body: RigidBodyHandle,
    /// Joint `k` has the object as body 1 (frame 1 at grip point `k`, its axes those that make
    /// the joint's rows mass-orthogonal) and end-effector `k` as body 2 (see the module docs for
    /// why this order).
    joints: Vec<ImpulseJointHandle>,
    /// Impulse of each joint on the object summed over the last step's substeps (N s, world).
    impulse: Vec<DVec3>,
    /// Frame 1 of each joint in world at the current substep's start.
    frames: Vec<DQuat>,
    /// Fixed joints (rigid grips on arms): each joint's angular impulse on the object summed
    /// over the last step's substeps (N m s, world), and the axes of its angular rows at the
    /// current substep's start; empty with spherical joints.
    angular_impulse: Vec<Vector3<f64>>,
    angular_rows: Vec<Matrix3<f64>>,
    /// The object's own centre of mass in its body frame (m): a beam's may sit off the middle.
    center_local: Vector3<f64>,
    /// Welded to its carriers (`Grip::Rigid`): the object's own mass (kg) and principal
    /// inertia (kg m², body axes), the rapier body carrying the carriers' too.
    own: Option<(f64, Vector3<f64>)>,
}

/// A beam's pose for grips at `a` and `b` (m): its middle, and the rotation that takes its local
/// x axis onto the line from `a` to `b`.
fn beam_pose(a: &Vector3<f64>, b: &Vector3<f64>) -> (Vector3<f64>, DQuat) {
    let axis = (b - a).normalize();
    (
        (a + b) * 0.5,
        DQuat::from_rotation_arc(DVec3::X, to_glam(&axis)),
    )
}

/// A plate's pose for its body-frame grips placed at `start` (see [`Payload::insert_plate`]).
fn plate_pose(plate: &PlateBody, start: &[Vector3<f64>]) -> (Vector3<f64>, DQuat) {
    let n = start.len() as f64;
    let (q0, s0) = (
        plate.grips.iter().sum::<Vector3<f64>>() / n,
        start.iter().sum::<Vector3<f64>>() / n,
    );
    let h: Matrix3<f64> = plate
        .grips
        .iter()
        .zip(start)
        .map(|(q, s)| (q - q0) * (s - s0).transpose())
        .sum();
    let svd = h.svd(true, true);
    let (u, v_t) = (
        svd.u.unwrap_or_else(Matrix3::identity),
        svd.v_t.unwrap_or_else(Matrix3::identity),
    );
    let d = (v_t.transpose() * u.transpose()).determinant().signum();
    let r = v_t.transpose() * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose();
    let rotation = UnitQuaternion::from_matrix(&r);
    let center = s0 - rotation * q0;
    let q = rotation.quaternion();
    (center, DQuat::from_xyzw(q.i, q.j, q.k, q.w))
}

/// What [`Payload::insert_welded`] builds one rigid body of: the object and its carriers.
pub(crate) struct WeldedObject<'a> {
    /// The object's body origin (m, world) and rotation.
    pub(crate) pose: (Vector3<f64>, DQuat),
    /// The object's mass (kg), centre of mass (m, body frame) and principal inertia (kg m²,
    /// body axes).
    pub(crate) mass: f64,
    pub(crate) center: Vector3<f64>,
    pub(crate) inertia: Vector3<f64>,
    /// The grip points (m, body frame), one per carrier.
    pub(crate) grips: &'a [Vector3<f64>],
}

impl<'a> WeldedObject<'a> {
    /// `beam` between `a` and `b` with its grips at its ends.
    pub(crate) fn beam(
        beam: &BeamConfig,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        grips: &'a [Vector3<f64>],
    ) -> Self {
        Self {
            pose: beam_pose(a, b),
            mass: beam.mass,
            center: Vector3::x() * beam.center_of_mass,
            inertia: beam.principal_inertia(),
            grips,
        }
    }

    /// `plate` with its grips at `start`.
    pub(crate) fn plate(plate: &'a PlateBody, start: &[Vector3<f64>]) -> Self {
        Self {
            pose: plate_pose(plate, start),
            mass: plate.mass,
            center: Vector3::zeros(),
            inertia: plate.principal_inertia,
            grips: &plate.grips,
        }
    }
}

impl Payload {
    /// Inserts a beam between `grips[0]` and `grips[1]` at rest, its local x axis along the line
    /// between them, held by spherical joints (rotationally free grips, Section IV-D) or, with
    /// `rigid`, by fixed joints (rigid grips on arms, whose links cannot be welded to it: see the
    /// module docs), frame 2 then turned so that it coincides with frame 1 at the start. Frame 1
    /// sits at the beam's end on its principal axes, frame 2 at the grip (the end-effector's
    /// centre of mass).
    pub(crate) fn insert(
        world: &mut World,
        config: &BeamConfig,
        grips: [(AttachPoint, Vector3<f64>); 2],
        rigid: bool,
    ) -> Self {
        let (center, rotation) = beam_pose(&grips[0].1, &grips[1].1);
        let center_local = Vector3::x() * config.center_of_mass;
        let body = RigidBodyBuilder::dynamic()
            .pose(DPose3::from_parts(to_glam(&center), rotation))
            // Principal axes = local axes, so frame 1 (identity rotation) is principal.
            .additional_mass_properties(MassProperties::new(
                to_glam(&center_local),
                config.mass,
                to_glam(&config.principal_inertia()),
            ))
            .can_sleep(false)
            .build();
        let body = world.physics.insert_body(body);
        let half = config.length / 2.0;
        let ends = [-half, half].map(|end| end * DVec3::X);
        let joints = (0..2)
            .map(|k| {
                let grip = grips[k].0;
                let joint: GenericJoint = if rigid {
                    let link = *world.physics.bodies[grip.body].rotation();
                    FixedJointBuilder::new()
                        .local_frame1(DPose3::from_translation(ends[k]))
                        .local_frame2(DPose3::from_parts(
                            to_glam(&grip.local),
                            link.inverse() * rotation,
                        ))
                        .contacts_enabled(false)
                        .into()
                } else {
                    SphericalJointBuilder::new()
                        .local_anchor1(ends[k])
                        .local_anchor2(to_glam(&grip.local))
                        .contacts_enabled(false)
                        .into()
                };
                world.physics.insert_impulse_joint(body, grip.body, joint)
            })
            .collect();
        let mut payload = Self::holding(body, joints, center_local);
        if rigid {
            payload.angular_impulse = vec![Vector3::zeros(); 2];
            payload.angular_rows = vec![Matrix3::identity(); 2];
        }
        payload
    }

    /// Inserts `plate` at rest with its grips at `start` (m, world; a rigid motion of the body
    /// frame's grips, which `SceneConfig::validate` checked), held by spherical joints at the
    /// `grips` of the end-effectors.
    ///
    /// Pose: the rotation that best maps the body-frame grips onto `start` (Kabsch's SVD
    /// solution of the orthogonal Procrustes problem; exact here, the distances agree) and the
    /// centre of mass where it then lies. Frame 1 of joint `k` sits at grip `k` with its axes
    /// the eigenvectors of `[r]x^T I^-1 [r]x` (`r` the grip in the body frame, `I` the
    /// principal inertia): in those axes rapier's mass metric of the three linear rows is
    /// diagonal, the end-effector side having no lever arm, so its Gram-Schmidt step leaves the
    /// rows alone and frame 1 times `impulses[0..3]` is the joint's impulse (module docs).
    pub(crate) fn insert_plate(
        world: &mut World,
        plate: &PlateBody,
        grips: &[AttachPoint],
        start: &[Vector3<f64>],
    ) -> Self {
        let (center, rotation) = plate_pose(plate, start);
        let body = RigidBodyBuilder::dynamic()
            .pose(DPose3::from_parts(to_glam(&center), rotation))
            .additional_mass_properties(MassProperties::new(
                DVec3::ZERO,
                plate.mass,
                to_glam(&plate.principal_inertia),
            ))
            .can_sleep(false)
            .build();
        let body = world.physics.insert_body(body);
        let inv_inertia = plate.principal_inertia.map(|i| 1.0 / i);
        let joints = plate
            .grips
            .iter()
            .zip(grips)
            .map(|(g, grip)| {
                let cross = g.cross_matrix();
                let metric = cross.transpose() * Matrix3::from_diagonal(&inv_inertia) * cross;
                let mut axes = metric.symmetric_eigen().eigenvectors;
                if axes.determinant() < 0.0 {
                    axes.set_column(2, &(-axes.column(2)));
                }
                let frame = UnitQuaternion::from_matrix(&axes);
                let f = frame.quaternion();
                let joint = SphericalJointBuilder::new()
                    .local_frame1(DPose3::from_parts(
                        to_glam(g),
                        DQuat::from_xyzw(f.i, f.j, f.k, f.w),
                    ))
                    .local_anchor2(to_glam(&grip.local))
                    .contacts_enabled(false);
                world.physics.insert_impulse_joint(body, grip.body, joint)
            })
            .collect();
        Self::holding(body, joints, Vector3::zeros())
    }

    /// Inserts `object` at rest as one rigid body with its carriers welded to it at its grips
    /// (`Grip::Rigid`): each carrier a point body of `mass` (kg) and isotropic `inertia`
    /// (kg m²) centred on its grip, in the world's orientation at the start. The composite's
    /// mass properties are the sum of the parts' (parry's `MassProperties` addition, which
    /// moves each part's inertia to the common centre of mass), so rapier integrates the exact
    /// rigid motion of the welded whole: no joint, nothing to drift (see the module docs).
    pub(crate) fn insert_welded(
        world: &mut World,
        object: &WeldedObject<'_>,
        mass: f64,
        inertia: f64,
    ) -> (Self, Vec<Welded>) {
        let (origin, rotation) = object.pose;
        let props = object.grips.iter().fold(
            MassProperties::new(
                to_glam(&object.center),
                object.mass,
                to_glam(&object.inertia),
            ),
            |sum, g| sum + MassProperties::new(to_glam(g), mass, DVec3::splat(inertia)),
        );
        let body = RigidBodyBuilder::dynamic()
            .pose(DPose3::from_parts(to_glam(&origin), rotation))
            .additional_mass_properties(props)
            .can_sleep(false)
            .build();
        let body = world.physics.insert_body(body);
        let com = to_na(props.local_com);
        let rest = to_na_quat(rotation).inverse();
        let carriers = object
            .grips
            .iter()
            .map(|g| Welded::new(body, *g, com, rest, mass, inertia))
            .collect();
        let mut payload = Self::holding(body, Vec::new(), object.center);
        payload.own = Some((object.mass, object.inertia));
        (payload, carriers)
    }

    fn holding(
        body: RigidBodyHandle,
        joints: Vec<ImpulseJointHandle>,
        center_local: Vector3<f64>,
    ) -> Self {
        let n = joints.len();
        Self {
            body,
            joints,
            impulse: vec![DVec3::ZERO; n],
            frames: vec![DQuat::IDENTITY; n],
            angular_impulse: Vec::new(),
            angular_rows: Vec::new(),
            center_local,
            own: None,
        }
    }

    /// Clears the user forces and torques on the object's body: with welded carriers, before
    /// they add theirs for a step.
    pub(crate) fn reset_forces(&self, world: &mut World) {
        let rb = &mut world.physics.bodies[self.body];
        rb.reset_forces(false);
        rb.reset_torques(false);
    }

    /// Stores the world rotation of each joint's frame 1 now, and with fixed joints the axes of
    /// their angular rows.
    ///
    /// Rapier's angular rows of a locked joint (`JointConstraintHelper::new`) are the columns of
    /// the transposed differential of `conj(q_1) q_2` with respect to the relative rotation,
    /// `A = sgn/2 (v1 v2^T + w1 w2 I - [v1 w2 + v2 w1]x + [v1]x [v2]x)^T` for the world frames
    /// `q_1 = (w1, v1)` and `q_2 = (w2, v2)`, `sgn` the sign of `q_1 . q_2`; row `i`'s impulse
    /// acts on body 1 as the torque `A e_i impulse[3 + i]`, and these rows are not
    /// orthogonalised on a multibody link (generic constraints).
    fn store_joint_frames(&mut self, world: &World) {
        let rotation = *world.physics.bodies[self.body].rotation();
        for (k, handle) in self.joints.iter().enumerate() {
            // The scene never removes its joints.
            let Some(joint) = world.physics.impulse_joints.get(*handle) else {
                continue;
            };
            let q1 = rotation * joint.data.local_frame1.rotation;
            self.frames[k] = q1;
            if let Some(rows) = self.angular_rows.get_mut(k) {
                let q2 = *world.physics.bodies[joint.body2()].rotation()
                    * joint.data.local_frame2.rotation;
                let (v1, v2) = (
                    Vector3::new(q1.x, q1.y, q1.z),
                    Vector3::new(q2.x, q2.y, q2.z),
                );
                let (w1, w2) = (q1.w, q2.w);
                let sgn = (q1.dot(q2)).signum();
                let diff = v1 * v2.transpose() + Matrix3::from_diagonal_element(w1 * w2)
                    - (v1 * w2 + v2 * w1).cross_matrix()
                    + v1.cross_matrix() * v2.cross_matrix();
                *rows = diff.transpose() * (0.5 * sgn);
            }
        }
    }

    /// Adds the impulses of the substep just solved, along the stored frames (frame 1 in world
    /// at the substep's start) and angular rows.
    fn add_impulses(&mut self, world: &World) {
        for k in 0..self.joints.len() {
            if let Some(joint) = world.physics.impulse_joints.get(self.joints[k]) {
                let imp = joint.impulses;
                self.impulse[k] += self.frames[k] * DVec3::new(imp[0], imp[1], imp[2]);
                if let Some(rows) = self.angular_rows.get(k) {
                    self.angular_impulse[k] += rows * Vector3::new(imp[3], imp[4], imp[5]);
                }
            }
        }
    }

    /// With fixed joints ([`Payload::insert`] with `rigid`): the moment of the object on the grip of
    /// end-effector `k` (N m, world, about the grip point: the joint's anchor on the grip side
    /// is the link's centre of mass), the mean over the last step as for [`Payload::grip_force`];
    /// `None` with spherical joints.
    pub(crate) fn grip_moment(&self, world: &World, k: usize) -> Option<Vector3<f64>> {
        self.angular_impulse.get(k).map(|m| -m / world.dt)
    }

    /// Force of the object on the grip of end-effector `k` (N, world frame): the mean over the
    /// last step, its joint's impulse summed over the substeps divided by `dt` (see the module
    /// docs), when that step was [`World::step`] with this payload.
    pub(crate) fn grip_force(&self, world: &World, k: usize) -> Vector3<f64> {
        // `impulses` act on body 1, the object; the grip (body 2) feels the opposite.
        -to_na(self.impulse[k]) / world.dt
    }

    /// Translational plus rotational kinetic energy of the object (J), without the carriers
    /// welded to it.
    pub(crate) fn kinetic_energy(&self, world: &World) -> f64 {
        let rb = &world.physics.bodies[self.body];
        match self.own {
            None => rb.kinetic_energy(),
            Some((mass, inertia)) => {
                let v = velocity_at(world, self.body, &self.center(world));
                let w = self.rotation(world).inverse() * to_na(rb.angvel());
                0.5 * mass * v.norm_squared() + 0.5 * w.dot(&inertia.component_mul(&w))
            }
        }
    }

    /// Velocity of the object's own centre of mass (m/s) and its angular velocity (rad/s),
    /// world.
    pub(crate) fn velocity(&self, world: &World) -> (Vector3<f64>, Vector3<f64>) {
        let w = to_na(world.physics.bodies[self.body].angvel());
        (velocity_at(world, self.body, &self.center(world)), w)
    }

    /// Centre of mass of the object (m), without any welded carriers.
    pub(crate) fn center(&self, world: &World) -> Vector3<f64> {
        to_na(world.physics.bodies[self.body].translation())
            + self.rotation(world) * self.center_local
    }

    /// Rotation of the object's body frame to world now.
    pub(crate) fn rotation(&self, world: &World) -> UnitQuaternion<f64> {
        let q = world.physics.bodies[self.body].rotation();
        UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::end_effector::EndEffector;
    use crate::scene::point_mass::PointMass;
    use crate::scene::PlateConfig;

    /// Two free point masses carrying a beam turned out of every axis, under gravity.
    fn carried() -> (World, [PointMass; 2], Payload) {
        let config = SceneConfig {
            gravity: Vector3::new(0.0, 0.0, -9.81),
            ..SceneConfig::default()
        };
        let beam = config.beam.expect("the default has a beam");
        let dir = Vector3::new(1.0, 0.8, 0.5).normalize();
        let start = [
            Vector3::new(0.1, -0.2, 0.3),
            Vector3::new(0.1, -0.2, 0.3) + dir * beam.length,
        ];
        let mut world = World::new(&config);
        let mass = config.gains.mass[(0, 0)];
        let ends = start.map(|x| PointMass::insert(&mut world, &x, mass, 0.05));
        let grips = [0, 1].map(|k| (ends[k].attach_point(), start[k]));
        let beam = Payload::insert(&mut world, &beam, grips, false);
        (world, ends, beam)
    }

    /// Commands that squeeze the beam, spin it about a tilted axis and lift it, changing every
    /// step (N).
    fn command(i: usize, k: usize, world: &World, ends: &[PointMass; 2]) -> Vector3<f64> {
        let axis = (ends[1].position(world) - ends[0].position(world)).normalize();
        let across = axis.cross(&Vector3::new(0.2, 0.3, 1.0)).normalize();
        let t = i as f64 * 1e-3;
        let sign = if k == 0 { -1.0 } else { 1.0 };
        axis * (sign * 5.0 * (1.0 + (7.0 * t).sin()))
            + across * (sign * 20.0 * (3.0 * t).cos())
            + Vector3::new(0.0, 0.0, 4.0)
    }

    /// Positions and linear velocities of every body. Not the angular velocities: the beam's
    /// spin about its own long axis (inertia `m w^2 / 6`, driven by nothing through spherical
    /// grips) differs between the two ways by rounding that grows to 1e-2 rad/s over 300 steps
    /// (first 1e-13 apart after step 0); the rest follows it to 8e-8.
    fn state(world: &World) -> Vec<f64> {
        world
            .physics
            .bodies
            .iter()
            .flat_map(|(_, rb)| {
                let (x, v) = (rb.translation(), rb.linvel());
                [x.x, x.y, x.z, v.x, v.y, v.z]
            })
            .collect()
    }

    #[test]
    fn summed_substep_impulses_close_the_momentum_balance_and_keep_the_motion() {
        // The scene steps with the beam's impulses summed over rapier steps of one substep
        // (arms, holds) or in one rapier step (free point masses, whose momentum balance gives
        // the force): both must be the same motion to rounding, and the summed impulses the
        // force that changes each grip's momentum.
        let (mut single, mut ends_single, _) = carried();
        let (mut summed, mut ends, mut beam) = carried();
        let (mut worst, mut largest, mut drift): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for i in 0..300 {
            for k in 0..2 {
                let c = command(i, k, &single, &ends_single);
                ends_single[k].actuate(&mut single, c, Vector3::zeros(), Vector3::zeros());
                let c = command(i, k, &summed, &ends);
                ends[k].actuate(&mut summed, c, Vector3::zeros(), Vector3::zeros());
            }
            let before = ends
                .each_ref()
                .map(|e| e.momentum_balance(&summed).unwrap());
            single.step(None);
            summed.step(Some(&mut beam));
            let apart = state(&single)
                .iter()
                .zip(state(&summed))
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            drift = drift.max(apart);
            for k in 0..2 {
                let after = ends[k].momentum_balance(&summed).unwrap().linear;
                let balance = (after - before[k].linear) / summed.dt() - before[k].force;
                let read = beam.grip_force(&summed, k);
                worst = worst.max((balance - read).norm());
                largest = largest.max(read.norm());
            }
        }
        assert!(drift < 1e-6, "the two ways drift {drift} apart");
        assert!(largest > 5.0, "{largest} N");
        assert!(worst < 1e-9 * largest, "worst {worst} N of {largest} N");
    }

    /// Three free point masses carrying the default triangle plate turned out of every axis,
    /// under gravity.
    fn carried_plate() -> (World, Vec<PointMass>, Payload) {
        let plate = PlateConfig::default();
        let turn = nalgebra::Rotation3::from_scaled_axis(Vector3::new(0.4, -0.7, 0.3));
        let start: Vec<_> = plate
            .grip_positions(&Vector3::zeros())
            .iter()
            .map(|g| turn * g + Vector3::new(0.1, -0.2, 0.3))
            .collect();
        let config = SceneConfig {
            gravity: Vector3::new(0.0, 0.0, -9.81),
            start: start.clone(),
            beam: None,
            plate: Some(plate.clone()),
            ..SceneConfig::default()
        };
        config.validate().unwrap();
        let mut world = World::new(&config);
        let mass = config.gains.mass[(0, 0)];
        let ends: Vec<_> = start
            .iter()
            .map(|x| PointMass::insert(&mut world, x, mass, 0.05))
            .collect();
        let grips: Vec<_> = ends.iter().map(|e| e.attach_point()).collect();
        let payload = Payload::insert_plate(&mut world, &plate.body(), &grips, &start);
        (world, ends, payload)
    }

    #[test]
    fn a_plates_summed_joint_impulses_close_each_grips_momentum_balance() {
        // The plate's grips have lever arms off its principal axes: only with frame 1 along the
        // eigenvectors of the joint's mass metric is frame 1 times `impulses` the joint's
        // impulse. Squeezed, spun and lifted, the read-out must match each grip's momentum
        // balance (with frame 1 left at the body axes it was 3.6 N off of 13.9 N), and the
        // plate must start where its grips are.
        let (mut world, mut ends, mut plate) = carried_plate();
        for (k, e) in ends.iter().enumerate() {
            let grip = plate.center(&world)
                + plate.rotation(&world) * PlateConfig::default().body().grips[k];
            assert!((grip - e.position(&world)).norm() < 1e-12, "grip {k}");
        }
        let (mut worst, mut largest): (f64, f64) = (0.0, 0.0);
        for i in 0..300 {
            let t = i as f64 * 1e-3;
            let c = plate.center(&world);
            for (k, e) in ends.iter_mut().enumerate() {
                let r = e.position(&world) - c;
                let inward = -r.normalize() * (5.0 * (1.0 + (7.0 * t + k as f64).sin()));
                let spin = Vector3::new(0.2, 0.3, 1.0).cross(&r) * (40.0 * (3.0 * t).cos());
                e.actuate(
                    &mut world,
                    inward + spin + Vector3::new(0.0, 0.0, 9.0),
                    Vector3::zeros(),
                    Vector3::zeros(),
                );
            }
            let before: Vec<_> = ends
                .iter()
                .map(|e| e.momentum_balance(&world).unwrap())
                .collect();
            world.step(Some(&mut plate));
            for (k, e) in ends.iter().enumerate() {
                let after = e.momentum_balance(&world).unwrap().linear;
                let balance = (after - before[k].linear) / world.dt() - before[k].force;
                let read = plate.grip_force(&world, k);
                worst = worst.max((balance - read).norm());
                largest = largest.max(read.norm());
            }
        }
        assert!(largest > 5.0, "{largest} N");
        assert!(worst < 1e-9 * largest, "worst {worst} N of {largest} N");
    }
}
