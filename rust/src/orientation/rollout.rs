//! The records of orientation and pose rollouts: flat row-major arrays, ready to hand to numpy.

use super::dmp::OrientationDmp;
use super::pose::PoseDmp;
use super::quaternion::Quat;
use crate::dmp::Shape;

/// The record of a [`QuaternionDmp`] rollout: flat row-major arrays.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OrientationRollout {
    /// Times (s), `T`.
    pub t: Vec<f64>,
    /// Orientations (w x y z), `T x 4`.
    pub q: Vec<f64>,
    /// Angular velocities (rad/s), `T x 3`.
    pub omega: Vec<f64>,
    /// Angular accelerations (rad/s^2), `T x 3`.
    pub domega: Vec<f64>,
    /// Phase (`s` or `phi`), `T`.
    pub phase: Vec<f64>,
}

impl OrientationRollout {
    /// Values per recorded row.
    pub const WIDTH: usize = 1 + 4 + 3 + 3 + 1;

    /// An empty record with room for `rows` rows.
    pub fn with_capacity(rows: usize) -> Self {
        OrientationRollout {
            t: Vec::with_capacity(rows),
            q: Vec::with_capacity(4 * rows),
            omega: Vec::with_capacity(3 * rows),
            domega: Vec::with_capacity(3 * rows),
            phase: Vec::with_capacity(rows),
        }
    }

    pub(crate) fn push<S: Shape>(&mut self, d: &OrientationDmp<S>) {
        self.t.push(d.time());
        self.q.extend_from_slice(&d.q);
        self.omega.extend_from_slice(d.angular_velocity());
        self.domega.extend_from_slice(d.angular_acceleration());
        self.phase.push(d.s);
    }

    /// Rows recorded.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True before the first row.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Orientation of row `i`.
    pub fn q_at(&self, i: usize) -> Quat {
        [
            self.q[4 * i],
            self.q[4 * i + 1],
            self.q[4 * i + 2],
            self.q[4 * i + 3],
        ]
    }
}

/// The record of a [`PoseDmp`] rollout: flat row-major arrays.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PoseRollout {
    /// Times (s), `T`.
    pub t: Vec<f64>,
    /// Positions (m), `T x 3`.
    pub x: Vec<f64>,
    /// Velocities (m/s), `T x 3`.
    pub v: Vec<f64>,
    /// Accelerations (m/s^2), `T x 3`.
    pub a: Vec<f64>,
    /// Orientations (w x y z), `T x 4`.
    pub q: Vec<f64>,
    /// Angular velocities (rad/s), `T x 3`.
    pub omega: Vec<f64>,
    /// Angular accelerations (rad/s^2), `T x 3`.
    pub domega: Vec<f64>,
    /// The one phase `s`, `T`.
    pub phase: Vec<f64>,
}

impl PoseRollout {
    /// Values per recorded row.
    pub const WIDTH: usize = 1 + 3 * 3 + 4 + 3 + 3 + 1;

    /// An empty record with room for `rows` rows.
    pub fn with_capacity(rows: usize) -> Self {
        PoseRollout {
            t: Vec::with_capacity(rows),
            x: Vec::with_capacity(3 * rows),
            v: Vec::with_capacity(3 * rows),
            a: Vec::with_capacity(3 * rows),
            q: Vec::with_capacity(4 * rows),
            omega: Vec::with_capacity(3 * rows),
            domega: Vec::with_capacity(3 * rows),
            phase: Vec::with_capacity(rows),
        }
    }

    /// Rows recorded.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True before the first row.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    pub(crate) fn push(&mut self, d: &PoseDmp) {
        self.t.push(d.time());
        self.x.extend_from_slice(d.position.position());
        self.v.extend_from_slice(d.position.velocity());
        self.a.extend_from_slice(d.position.acceleration());
        self.q.extend_from_slice(d.orientation.orientation());
        self.omega
            .extend_from_slice(d.orientation.angular_velocity());
        self.domega
            .extend_from_slice(d.orientation.angular_acceleration());
        self.phase.push(d.phase());
    }
}
