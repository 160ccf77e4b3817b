//! What every step leaves behind, in flat preallocated `Vec<f64>` columns that a caller (numpy)
//! reads as `(T,)` or `(T, 3)` arrays, row-major.
//!
//! Row `k` describes step `k`: the state at its start time `t_k = k dt`, the desired state and
//! force command applied over `[t_k, t_k + dt)`, and the beam forces that resulted over that
//! interval (rapier solves them during the step). So position, desired position and command of a
//! row belong together, as in eq (11) at time `t_k`.

use nalgebra::Vector3;

use super::arm_config::ARM_JOINTS;
use super::config::END_EFFECTORS;

/// One step's record (see the module docs for the timing of each field).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Record {
    /// Start time of the step, `k dt` (s).
    pub t: f64,
    /// Measured grip positions (m).
    pub x: [Vector3<f64>; END_EFFECTORS],
    /// Measured grip velocities (m/s).
    pub v: [Vector3<f64>; END_EFFECTORS],
    /// Desired positions, the DMP output (m).
    pub xd: [Vector3<f64>; END_EFFECTORS],
    /// Desired velocities (m/s).
    pub vd: [Vector3<f64>; END_EFFECTORS],
    /// Impedance force command of eq (11), without gravity compensation or pushes (N); zero
    /// while the end-effector is held.
    pub command: [Vector3<f64>; END_EFFECTORS],
    /// Force the beam exerts on end-effector `k` (N, world frame), its mean over the step from
    /// `t` to `t + dt` (what changes the grip's momentum over the step; `world.rs`): the `zeta`
    /// of eq (11) apart from pushes. The beam feels the opposite. Zero without a beam.
    pub grip_force: [Vector3<f64>; END_EFFECTORS],
    /// Internal force of the beam along its axis (N), positive = tension (the beam pulls the grips
    /// together), negative = compression: `(f1 - f2) . u / 2` with `u` the unit vector from grip 1
    /// to grip 2 and `f_k` the grip forces.
    pub internal_force: f64,
    /// Formation error `|x1 - x2| - d12` (m).
    pub formation_error: f64,
    /// Whether each end-effector was held during the step.
    pub held: [bool; END_EFFECTORS],
    /// Joint angles of each arm (rad) at the start of the step, `None` for point masses: what a
    /// run needs to show that the arms stayed inside their joint limits.
    pub joint_angles: Option<[[f64; ARM_JOINTS]; END_EFFECTORS]>,
}

/// All records of a run, column by column.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Records {
    time: Vec<f64>,
    x: [Vec<f64>; END_EFFECTORS],
    v: [Vec<f64>; END_EFFECTORS],
    xd: [Vec<f64>; END_EFFECTORS],
    vd: [Vec<f64>; END_EFFECTORS],
    command: [Vec<f64>; END_EFFECTORS],
    grip_force: [Vec<f64>; END_EFFECTORS],
    internal_force: Vec<f64>,
    formation_error: Vec<f64>,
    held: [Vec<f64>; END_EFFECTORS],
    /// `ARM_JOINTS` values per row and arm; `None` for a scene of point masses.
    joint_angles: Option<[Vec<f64>; END_EFFECTORS]>,
}

fn with_capacity3(steps: usize) -> [Vec<f64>; END_EFFECTORS] {
    std::array::from_fn(|_| Vec::with_capacity(3 * steps))
}

impl Records {
    /// Empty records with room for `steps` steps; pushing beyond grows the columns (amortised
    /// doubling, so `Scene::step` allocates only then).
    pub fn with_capacity(steps: usize) -> Self {
        Self::new(steps, false)
    }

    /// Like [`Records::with_capacity`], with columns for the arms' joint angles too (a scene of
    /// [`super::Robot::Lwr`]).
    pub fn with_joint_capacity(steps: usize) -> Self {
        Self::new(steps, true)
    }

    fn new(steps: usize, joints: bool) -> Self {
        Self {
            time: Vec::with_capacity(steps),
            x: with_capacity3(steps),
            v: with_capacity3(steps),
            xd: with_capacity3(steps),
            vd: with_capacity3(steps),
            command: with_capacity3(steps),
            grip_force: with_capacity3(steps),
            internal_force: Vec::with_capacity(steps),
            formation_error: Vec::with_capacity(steps),
            held: std::array::from_fn(|_| Vec::with_capacity(steps)),
            joint_angles: joints
                .then(|| std::array::from_fn(|_| Vec::with_capacity(ARM_JOINTS * steps))),
        }
    }

    /// Appends one row. Its joint angles are kept when the records have columns for them
    /// (the scene makes the two agree).
    pub(crate) fn push(&mut self, r: &Record) {
        debug_assert_eq!(self.joint_angles.is_some(), r.joint_angles.is_some());
        if let (Some(cols), Some(q)) = (&mut self.joint_angles, &r.joint_angles) {
            for k in 0..END_EFFECTORS {
                cols[k].extend_from_slice(&q[k]);
            }
        }
        self.time.push(r.t);
        for k in 0..END_EFFECTORS {
            self.x[k].extend_from_slice(r.x[k].as_slice());
            self.v[k].extend_from_slice(r.v[k].as_slice());
            self.xd[k].extend_from_slice(r.xd[k].as_slice());
            self.vd[k].extend_from_slice(r.vd[k].as_slice());
            self.command[k].extend_from_slice(r.command[k].as_slice());
            self.grip_force[k].extend_from_slice(r.grip_force[k].as_slice());
            self.held[k].push(if r.held[k] { 1.0 } else { 0.0 });
        }
        self.internal_force.push(r.internal_force);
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

    /// Row `i` as a [`Record`], or `None` past the end.
    pub fn get(&self, i: usize) -> Option<Record> {
        if i >= self.len() {
            return None;
        }
        let v3 = |col: &[Vec<f64>; END_EFFECTORS], k: usize| {
            Vector3::from_column_slice(&col[k][3 * i..3 * i + 3])
        };
        let pair = |col: &[Vec<f64>; END_EFFECTORS]| [v3(col, 0), v3(col, 1)];
        Some(Record {
            t: self.time[i],
            x: pair(&self.x),
            v: pair(&self.v),
            xd: pair(&self.xd),
            vd: pair(&self.vd),
            command: pair(&self.command),
            grip_force: pair(&self.grip_force),
            internal_force: self.internal_force[i],
            formation_error: self.formation_error[i],
            held: [self.held[0][i] != 0.0, self.held[1][i] != 0.0],
            joint_angles: self.joint_angles.as_ref().map(|cols| {
                std::array::from_fn(|k| std::array::from_fn(|j| cols[k][ARM_JOINTS * i + j]))
            }),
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
    /// Measured positions of end-effector `k` (m), `(T, 3)`. Panics if `k >= 2`.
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
    /// Force of the beam on end-effector `k` (N, world), `(T, 3)`.
    pub fn grip_force(&self, k: usize) -> &[f64] {
        &self.grip_force[k]
    }
    /// Internal beam force along its axis (N, positive = tension), `(T,)`.
    pub fn internal_force(&self) -> &[f64] {
        &self.internal_force
    }
    /// Formation error `|x1 - x2| - d12` (m), `(T,)`.
    pub fn formation_error(&self) -> &[f64] {
        &self.formation_error
    }
    /// 1.0 where end-effector `k` was held, else 0.0, `(T,)`.
    pub fn held(&self, k: usize) -> &[f64] {
        &self.held[k]
    }
    /// Joint angles of arm `k` (rad), `(T, ARM_JOINTS)`; `None` for point masses.
    pub fn joint_angles(&self, k: usize) -> Option<&[f64]> {
        self.joint_angles.as_ref().map(|cols| cols[k].as_slice())
    }
}
