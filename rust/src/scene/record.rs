//! What every step leaves behind, in flat preallocated `Vec<f64>` columns that a caller (numpy)
//! reads as `(T,)` or `(T, 3)` arrays, row-major.
//!
//! Row `k` describes step `k`: the state at its start time `t_k = k dt`, the desired state and
//! force command applied over `[t_k, t_k + dt)`, and the object's forces that resulted over that
//! interval (rapier solves them during the step). So position, desired position and command of a
//! row belong together, as in eq (11) at time `t_k`.

use nalgebra::{Isometry3, Vector3};

use super::config::END_EFFECTORS;

/// One step's record (see the module docs for the timing of each field). Per-end-effector fields
/// hold N entries, per-edge fields one per edge of the grip graph ([`Records::edges`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Record {
    /// Start time of the step, `k dt` (s).
    pub t: f64,
    /// Measured grip positions (m).
    pub x: Vec<Vector3<f64>>,
    /// Measured grip velocities (m/s).
    pub v: Vec<Vector3<f64>>,
    /// Desired positions, the DMP output (m).
    pub xd: Vec<Vector3<f64>>,
    /// Desired velocities (m/s).
    pub vd: Vec<Vector3<f64>>,
    /// Impedance force command of eq (11), without gravity compensation or pushes (N); zero
    /// while the end-effector is held.
    pub command: Vec<Vector3<f64>>,
    /// Force the carried object exerts on end-effector `k` (N, world frame), its mean over the
    /// step from `t` to `t + dt` (what changes the grip's momentum over the step; `world.rs`):
    /// the `zeta` of eq (11) apart from pushes. The object feels the opposite. Zero without
    /// one.
    pub grip_force: Vec<Vector3<f64>>,
    /// Internal force (N), positive = tension (the object pulls the grips together), negative =
    /// compression. Two end-effectors: along the beam, `(f1 - f2) . u / 2` with `u` the unit
    /// vector from grip 1 to grip 2 and `f_k` the grip forces. N >= 3: the edge tension of
    /// largest magnitude ([`Record::tensions`]).
    pub internal_force: f64,
    /// Tension per edge of the grip graph (N, positive = tension), in the order of
    /// [`Records::edges`]: two end-effectors, the one edge `(0, 1)` with `internal_force`; N >=
    /// 3 with a plate, every pair `(i, j)`, `i < j`, from the split of the grip forces into the
    /// part that moves the plate and the internal part ([`crate::grasp::PointGrasp`] on the grips
    /// in the plate's frame; the minimum-norm tensions for N >= 5, and for N >= 4 the plate's
    /// grips lie in one plane, so the internal forces across it, which no tension reaches, are
    /// left out). Zero without an object.
    pub tensions: Vec<f64>,
    /// Formation error (m): two end-effectors, `|x1 - x2| - d12`; N >= 3, the edge error `|x_i -
    /// x_j| - d_ij` of largest magnitude, `d_ij` the start distances.
    pub formation_error: f64,
    /// Whether each end-effector was held during the step.
    pub held: Vec<bool>,
    /// Joint angles of each arm (rad) at the start of the step, `None` for point masses: what a
    /// run needs to show that the arms stayed inside their joint limits.
    pub joint_angles: Option<Vec<Vec<f64>>>,
    /// Orientations, moments and the internal wrench of rigid grips
    /// ([`super::Grip::Rigid`]); `None` with spherical grips.
    pub pose: Option<PoseRecord>,
}

/// What a step of rigid grips leaves besides the positions and forces of [`Record`]: per
/// end-effector, with the same timing (state at the step's start, command over the step,
/// object's wrench the mean over it).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PoseRecord {
    /// Measured orientation of each carrier, `(w, x, y, z)`, world frame.
    pub orientation: Vec<[f64; 4]>,
    /// Measured angular velocity (rad/s, world).
    pub angular_velocity: Vec<Vector3<f64>>,
    /// Desired orientation, `(w, x, y, z)`.
    pub orientation_desired: Vec<[f64; 4]>,
    /// Rotational impedance torque command (N m, world); zero while held.
    pub torque: Vec<Vector3<f64>>,
    /// Moment the object exerts on grip `k` about the grip point (N m, world), its mean over
    /// the step; with [`Record::grip_force`] the grip's wrench.
    pub grip_moment: Vec<Vector3<f64>>,
    /// The internal part of each grip's wrench (force N, then moment N m; world), the grip
    /// wrenches' projection on the null space of the grasp matrix
    /// ([`crate::grasp::RigidGrasp`], default length scale).
    pub internal_wrench: Vec<[f64; 6]>,
    /// Largest internal force over the grips, `max_k |f_k^int|` (N).
    pub internal_force: f64,
    /// Largest internal moment over the grips, `max_k |m_k^int|` (N m).
    pub internal_moment: f64,
}

impl PoseRecord {
    /// Zeros for `agents` carriers, identity orientations.
    pub fn zeros(agents: usize) -> Self {
        let v = vec![Vector3::zeros(); agents];
        let q = vec![[1.0, 0.0, 0.0, 0.0]; agents];
        Self {
            orientation: q.clone(),
            angular_velocity: v.clone(),
            orientation_desired: q,
            torque: v.clone(),
            grip_moment: v,
            internal_wrench: vec![[0.0; 6]; agents],
            internal_force: 0.0,
            internal_moment: 0.0,
        }
    }
}

impl Record {
    /// A record of zeros for `agents` end-effectors and `edges` edges (with `joints` joint
    /// angles per arm for arms, none if 0): the buffer a scene fills each step.
    pub fn zeros(agents: usize, edges: usize, joints: usize) -> Self {
        let v = vec![Vector3::zeros(); agents];
        Self {
            t: 0.0,
            x: v.clone(),
            v: v.clone(),
            xd: v.clone(),
            vd: v.clone(),
            command: v.clone(),
            grip_force: v,
            internal_force: 0.0,
            tensions: vec![0.0; edges],
            formation_error: 0.0,
            held: vec![false; agents],
            joint_angles: (joints > 0).then(|| vec![vec![0.0; joints]; agents]),
            pose: None,
        }
    }

    /// With pose fields ([`PoseRecord::zeros`]) for rigid grips.
    pub fn with_pose(mut self) -> Self {
        self.pose = Some(PoseRecord::zeros(self.x.len()));
        self
    }
}

/// All records of a run, column by column.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Records {
    time: Vec<f64>,
    x: Vec<Vec<f64>>,
    v: Vec<Vec<f64>>,
    xd: Vec<Vec<f64>>,
    vd: Vec<Vec<f64>>,
    command: Vec<Vec<f64>>,
    grip_force: Vec<Vec<f64>>,
    internal_force: Vec<f64>,
    /// `edges.len()` values per row.
    tensions: Vec<f64>,
    edges: Vec<(usize, usize)>,
    formation_error: Vec<f64>,
    held: Vec<Vec<f64>>,
    /// `joint_count` values per row and arm; `None` for a scene of point masses.
    joint_angles: Option<Vec<Vec<f64>>>,
    /// Joints per arm (0 for point masses).
    joint_count: usize,
    /// The arms' base poses (world), one per arm; empty for point masses.
    arm_bases: Vec<Isometry3<f64>>,
    /// The columns of [`PoseRecord`]; `None` with spherical grips.
    pose: Option<PoseColumns>,
}

/// [`PoseRecord`]'s columns, per end-effector (4, 3, 4, 3, 3, 6 values a row) and per row.
#[derive(Debug, Clone, PartialEq, Default)]
struct PoseColumns {
    orientation: Vec<Vec<f64>>,
    angular_velocity: Vec<Vec<f64>>,
    orientation_desired: Vec<Vec<f64>>,
    torque: Vec<Vec<f64>>,
    grip_moment: Vec<Vec<f64>>,
    internal_wrench: Vec<Vec<f64>>,
    internal_force: Vec<f64>,
    internal_moment: Vec<f64>,
}

impl PoseColumns {
    fn with_capacity(agents: usize, steps: usize) -> Self {
        let cols = |width: usize| {
            (0..agents)
                .map(|_| Vec::with_capacity(width * steps))
                .collect()
        };
        Self {
            orientation: cols(4),
            angular_velocity: cols(3),
            orientation_desired: cols(4),
            torque: cols(3),
            grip_moment: cols(3),
            internal_wrench: cols(6),
            internal_force: Vec::with_capacity(steps),
            internal_moment: Vec::with_capacity(steps),
        }
    }

    fn push(&mut self, r: &PoseRecord) {
        for k in 0..self.orientation.len() {
            self.orientation[k].extend_from_slice(&r.orientation[k]);
            self.angular_velocity[k].extend_from_slice(r.angular_velocity[k].as_slice());
            self.orientation_desired[k].extend_from_slice(&r.orientation_desired[k]);
            self.torque[k].extend_from_slice(r.torque[k].as_slice());
            self.grip_moment[k].extend_from_slice(r.grip_moment[k].as_slice());
            self.internal_wrench[k].extend_from_slice(&r.internal_wrench[k]);
        }
        self.internal_force.push(r.internal_force);
        self.internal_moment.push(r.internal_moment);
    }

    fn get(&self, i: usize) -> PoseRecord {
        let v3 = |col: &[Vec<f64>]| {
            col.iter()
                .map(|c| Vector3::from_column_slice(&c[3 * i..3 * i + 3]))
                .collect()
        };
        let q4 = |col: &[Vec<f64>]| {
            col.iter()
                .map(|c| std::array::from_fn(|j| c[4 * i + j]))
                .collect()
        };
        PoseRecord {
            orientation: q4(&self.orientation),
            angular_velocity: v3(&self.angular_velocity),
            orientation_desired: q4(&self.orientation_desired),
            torque: v3(&self.torque),
            grip_moment: v3(&self.grip_moment),
            internal_wrench: self
                .internal_wrench
                .iter()
                .map(|c| std::array::from_fn(|j| c[6 * i + j]))
                .collect(),
            internal_force: self.internal_force[i],
            internal_moment: self.internal_moment[i],
        }
    }
}

fn with_capacity3(agents: usize, steps: usize) -> Vec<Vec<f64>> {
    (0..agents).map(|_| Vec::with_capacity(3 * steps)).collect()
}

impl Records {
    /// Empty records of two end-effectors (one edge) with room for `steps` steps; pushing
    /// beyond grows the columns (amortised doubling, so `Scene::step` allocates only then).
    pub fn with_capacity(steps: usize) -> Self {
        Self::for_grips(END_EFFECTORS, &[(0, 1)], steps, 0)
    }

    /// Like [`Records::with_capacity`], with columns for the arms' joint angles too (a scene of
    /// the built-in [`super::Robot::lwr`] arms, seven joints each).
    pub fn with_joint_capacity(steps: usize) -> Self {
        Self::for_grips(END_EFFECTORS, &[(0, 1)], steps, super::ARM_JOINTS)
    }

    /// Empty records of `agents` end-effectors whose grip graph has `edges`, with room for
    /// `steps` steps, and columns for `joints` joint angles per arm (none if 0).
    pub fn for_grips(agents: usize, edges: &[(usize, usize)], steps: usize, joints: usize) -> Self {
        Self {
            time: Vec::with_capacity(steps),
            x: with_capacity3(agents, steps),
            v: with_capacity3(agents, steps),
            xd: with_capacity3(agents, steps),
            vd: with_capacity3(agents, steps),
            command: with_capacity3(agents, steps),
            grip_force: with_capacity3(agents, steps),
            internal_force: Vec::with_capacity(steps),
            tensions: Vec::with_capacity(edges.len() * steps),
            edges: edges.to_vec(),
            formation_error: Vec::with_capacity(steps),
            held: (0..agents).map(|_| Vec::with_capacity(steps)).collect(),
            joint_angles: (joints > 0).then(|| {
                (0..agents)
                    .map(|_| Vec::with_capacity(joints * steps))
                    .collect()
            }),
            joint_count: joints,
            arm_bases: Vec::new(),
            pose: None,
        }
    }

    /// With the columns of [`PoseRecord`] (rigid grips), room for `steps` rows.
    pub fn with_pose(mut self, steps: usize) -> Self {
        self.pose = Some(PoseColumns::with_capacity(self.x.len(), steps));
        self
    }

    /// Appends one row, of the records' sizes. Its joint angles are kept when the records have
    /// columns for them (the scene makes the two agree).
    pub(crate) fn push(&mut self, r: &Record) {
        debug_assert_eq!(self.joint_angles.is_some(), r.joint_angles.is_some());
        debug_assert_eq!(self.pose.is_some(), r.pose.is_some());
        if let (Some(cols), Some(p)) = (&mut self.pose, &r.pose) {
            cols.push(p);
        }
        debug_assert_eq!(r.x.len(), self.x.len());
        debug_assert_eq!(r.tensions.len(), self.edges.len());
        if let (Some(cols), Some(q)) = (&mut self.joint_angles, &r.joint_angles) {
            for (col, q) in cols.iter_mut().zip(q) {
                col.extend_from_slice(q);
            }
        }
        self.time.push(r.t);
        for k in 0..self.x.len() {
            self.x[k].extend_from_slice(r.x[k].as_slice());
            self.v[k].extend_from_slice(r.v[k].as_slice());
            self.xd[k].extend_from_slice(r.xd[k].as_slice());
            self.vd[k].extend_from_slice(r.vd[k].as_slice());
            self.command[k].extend_from_slice(r.command[k].as_slice());
            self.grip_force[k].extend_from_slice(r.grip_force[k].as_slice());
            self.held[k].push(if r.held[k] { 1.0 } else { 0.0 });
        }
        self.internal_force.push(r.internal_force);
        self.tensions.extend_from_slice(&r.tensions);
        self.formation_error.push(r.formation_error);
    }

    /// Number of rows `T`.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether no step was recorded yet.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Number of end-effectors N.
    pub fn n_agents(&self) -> usize {
        self.x.len()
    }

    /// The edges of the grip graph, in the order of each row's tensions.
    pub fn edges(&self) -> &[(usize, usize)] {
        &self.edges
    }

    /// Row `i` as a [`Record`], or `None` past the end.
    pub fn get(&self, i: usize) -> Option<Record> {
        if i >= self.len() {
            return None;
        }
        let all = |col: &[Vec<f64>]| {
            col.iter()
                .map(|c| Vector3::from_column_slice(&c[3 * i..3 * i + 3]))
                .collect()
        };
        let e = self.edges.len();
        Some(Record {
            t: self.time[i],
            x: all(&self.x),
            v: all(&self.v),
            xd: all(&self.xd),
            vd: all(&self.vd),
            command: all(&self.command),
            grip_force: all(&self.grip_force),
            internal_force: self.internal_force[i],
            tensions: self.tensions[e * i..e * (i + 1)].to_vec(),
            formation_error: self.formation_error[i],
            held: self.held.iter().map(|h| h[i] != 0.0).collect(),
            joint_angles: self.joint_angles.as_ref().map(|cols| {
                cols.iter()
                    .map(|c| c[self.joint_count * i..self.joint_count * (i + 1)].to_vec())
                    .collect()
            }),
            pose: self.pose.as_ref().map(|p| p.get(i)),
        })
    }

    /// The last row.
    pub fn last(&self) -> Option<Record> {
        self.len().checked_sub(1).and_then(|i| self.get(i))
    }

    /// Start times `t_k` (s), shape `(T,)`.
    pub fn time(&self) -> &[f64] {
        &self.time
    }
    /// Measured positions of end-effector `k` (m), `(T, 3)`. Panics if `k >= N`.
    pub fn position(&self, k: usize) -> &[f64] {
        &self.x[k]
    }
    /// Measured velocities of end-effector `k` (m/s), `(T, 3)`.
    pub fn velocity(&self, k: usize) -> &[f64] {
        &self.v[k]
    }
    /// Desired positions of end-effector `k` (m), `(T, 3)`.
    pub fn desired_position(&self, k: usize) -> &[f64] {
        &self.xd[k]
    }
    /// Desired velocities of end-effector `k` (m/s), `(T, 3)`.
    pub fn desired_velocity(&self, k: usize) -> &[f64] {
        &self.vd[k]
    }
    /// Impedance force commands of end-effector `k` (N), `(T, 3)`.
    pub fn command(&self, k: usize) -> &[f64] {
        &self.command[k]
    }
    /// Force of the carried object on end-effector `k` (N, world), `(T, 3)`.
    pub fn grip_force(&self, k: usize) -> &[f64] {
        &self.grip_force[k]
    }
    /// Internal force (N, positive = tension; [`Record::internal_force`]), `(T,)`.
    pub fn internal_force(&self) -> &[f64] {
        &self.internal_force
    }
    /// Tension per edge (N, positive = tension; [`Record::tensions`]), `(T, E)` row-major, `E =
    /// edges().len()`.
    pub fn tensions(&self) -> &[f64] {
        &self.tensions
    }
    /// Formation error (m; [`Record::formation_error`]), `(T,)`.
    pub fn formation_error(&self) -> &[f64] {
        &self.formation_error
    }
    /// 1.0 where end-effector `k` was held, else 0.0, `(T,)`.
    pub fn held(&self, k: usize) -> &[f64] {
        &self.held[k]
    }
    /// Joint angles of arm `k` (rad), `(T, joints)` row-major ([`Records::joint_count`] per
    /// row); `None` for point masses.
    pub fn joint_angles(&self, k: usize) -> Option<&[f64]> {
        self.joint_angles.as_ref().map(|cols| cols[k].as_slice())
    }

    /// Joints per arm (0 for point masses).
    pub fn joint_count(&self) -> usize {
        self.joint_count
    }

    /// The arms' base poses (world), one per arm, fixed over the run; empty for point masses.
    /// With [`Records::joint_angles`] they place every link:
    /// [`super::arm_points`].
    pub fn arm_bases(&self) -> &[Isometry3<f64>] {
        &self.arm_bases
    }

    /// Sets [`Records::arm_bases`] (the scene, at construction).
    pub(crate) fn with_arm_bases(mut self, bases: Vec<Isometry3<f64>>) -> Self {
        self.arm_bases = bases;
        self
    }
}

/// The columns of rigid grips ([`PoseRecord`]); every accessor is `None` with spherical grips.
/// Per end-effector `k` (panics if `k >= N`), row-major.
impl Records {
    /// Whether the records have the columns of rigid grips.
    pub fn has_pose(&self) -> bool {
        self.pose.is_some()
    }
    /// Measured orientations of carrier `k`, `(w, x, y, z)`, `(T, 4)`.
    pub fn orientation(&self, k: usize) -> Option<&[f64]> {
        self.pose.as_ref().map(|p| p.orientation[k].as_slice())
    }
    /// Measured angular velocities of carrier `k` (rad/s, world), `(T, 3)`.
    pub fn angular_velocity(&self, k: usize) -> Option<&[f64]> {
        self.pose.as_ref().map(|p| p.angular_velocity[k].as_slice())
    }
    /// Desired orientations of carrier `k`, `(w, x, y, z)`, `(T, 4)`.
    pub fn desired_orientation(&self, k: usize) -> Option<&[f64]> {
        self.pose
            .as_ref()
            .map(|p| p.orientation_desired[k].as_slice())
    }
    /// Rotational torque commands of carrier `k` (N m), `(T, 3)`.
    pub fn torque(&self, k: usize) -> Option<&[f64]> {
        self.pose.as_ref().map(|p| p.torque[k].as_slice())
    }
    /// Moment of the object on grip `k` about the grip point (N m, world), `(T, 3)`.
    pub fn grip_moment(&self, k: usize) -> Option<&[f64]> {
        self.pose.as_ref().map(|p| p.grip_moment[k].as_slice())
    }
    /// Internal wrench of grip `k` (force N, moment N m; world), `(T, 6)`.
    pub fn internal_wrench(&self, k: usize) -> Option<&[f64]> {
        self.pose.as_ref().map(|p| p.internal_wrench[k].as_slice())
    }
    /// Largest internal force over the grips (N), `(T,)`.
    pub fn internal_force_norm(&self) -> Option<&[f64]> {
        self.pose.as_ref().map(|p| p.internal_force.as_slice())
    }
    /// Largest internal moment over the grips (N m), `(T,)`.
    pub fn internal_moment(&self) -> Option<&[f64]> {
        self.pose.as_ref().map(|p| p.internal_moment.as_slice())
    }
}
