//! The record of a [`super::PoseTeam`] rollout: flat row-major arrays, agent-major within a row.

use super::PoseTeam;

/// One recorded rollout of a pose team (`T` rows, `N` agents).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PoseTeamRollout {
    /// Agents N.
    pub n_agents: usize,
    /// Time of each row (s), `T`.
    pub t: Vec<f64>,
    /// Desired positions (m), `T x 3N`.
    pub x: Vec<f64>,
    /// Desired velocities (m/s), `T x 3N`.
    pub v: Vec<f64>,
    /// Desired orientations (w x y z), `T x 4N`.
    pub q: Vec<f64>,
    /// Angular velocities (rad/s, world frame), `T x 3N`.
    pub omega: Vec<f64>,
    /// Each agent's one phase, `T x N`.
    pub phase: Vec<f64>,
    /// Position cooperation terms `c` (m, eq 10), `T x 3N`.
    pub coupling: Vec<f64>,
    /// Orientation cooperation terms `c^R` (rad), `T x 3N`.
    pub orientation_coupling: Vec<f64>,
    /// The formation error of each row (dimensionless, [`crate::team::TeamRollout`]).
    pub formation_error: Vec<f64>,
    /// The largest edge angle from the relative orientations of each row (rad).
    pub orientation_error: Vec<f64>,
}

impl PoseTeamRollout {
    /// Values per recorded row for `n` agents.
    pub fn width(n: usize) -> usize {
        3 + n * (3 + 3 + 4 + 3 + 1 + 3 + 3)
    }

    /// An empty record with room for `rows` rows of `n` agents.
    pub fn with_capacity(n: usize, rows: usize) -> Self {
        let v3 = || Vec::with_capacity(3 * n * rows);
        PoseTeamRollout {
            n_agents: n,
            t: Vec::with_capacity(rows),
            x: v3(),
            v: v3(),
            q: Vec::with_capacity(4 * n * rows),
            omega: v3(),
            phase: Vec::with_capacity(n * rows),
            coupling: v3(),
            orientation_coupling: v3(),
            formation_error: Vec::with_capacity(rows),
            orientation_error: Vec::with_capacity(rows),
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

    pub(crate) fn push(&mut self, team: &PoseTeam) {
        let t = &team.team;
        self.t.push(t.time());
        self.x.extend_from_slice(t.positions());
        self.v.extend_from_slice(t.velocities());
        self.coupling.extend_from_slice(t.coupling());
        for (i, o) in team.orient.iter().enumerate() {
            self.q.extend_from_slice(o.orientation());
            self.omega.extend_from_slice(o.angular_velocity());
            self.phase.push(t.phases()[3 * i]);
            self.orientation_coupling.extend_from_slice(&team.c_rot[i]);
        }
        self.formation_error
            .push(t.formation().formation_error_unchecked(t.positions()));
        self.orientation_error
            .push(team.relative_orientation_error());
    }
}
