//! What a controller needs from a robot: the measured state with the robot's own time stamp, and
//! a command back for the coming period.
//!
//! A robot has `count` end-effectors, 1 to [`MAX_END_EFFECTORS`] (one arm for a single DMP, a
//! pair carrying the beam, three or more around a plate), each a point in world coordinates (m).
//! States and commands hold them in fixed-size [`Points`] (rows `count..` are zero and ignored),
//! so that nothing allocates per tick. A command is either a motion (desired `x`, `x'`, `x''`
//! that the robot's impedance controller, eq (11), tracks) or a force (N) that the robot applies
//! as it is, for a controller that runs the impedance law itself.

use crate::error::{Error, Result};

/// The most end-effectors one robot link carries (a command packet of 8 is 800 bytes, within
/// one Ethernet frame).
pub const MAX_END_EFFECTORS: usize = 8;

/// Per-end-effector 3-vectors, `[k][axis]`; the first `count` rows are used.
pub type Points = [[f64; 3]; MAX_END_EFFECTORS];

/// `rows` as [`Points`], the rest zero.
///
/// # Panics
///
/// With more than [`MAX_END_EFFECTORS`] rows (a robot's count is checked by [`check_count`]
/// when it is built).
pub fn points(rows: &[[f64; 3]]) -> Points {
    let mut p = [[0.0; 3]; MAX_END_EFFECTORS];
    p[..rows.len()].copy_from_slice(rows);
    p
}

/// Checks an end-effector count: 1 to [`MAX_END_EFFECTORS`].
pub fn check_count(name: &str, count: usize) -> Result<usize> {
    if (1..=MAX_END_EFFECTORS).contains(&count) {
        Ok(count)
    } else {
        Err(Error::invalid(
            name,
            format!("1 to {MAX_END_EFFECTORS} end-effectors (MAX_END_EFFECTORS)"),
            count,
        ))
    }
}

/// One measured state, as the robot stamped it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobotState {
    /// The robot's sequence number of this state, increasing by 1 per robot period.
    pub seq: u64,
    /// The robot's time of the measurement (s, the robot's clock).
    pub time: f64,
    /// Number of end-effectors (rows of `x`, `v`, `force` used), 1 to [`MAX_END_EFFECTORS`].
    pub count: usize,
    /// Measured positions (m).
    pub x: Points,
    /// Measured velocities (m/s).
    pub v: Points,
    /// Measured external force on each end-effector (N; the object's grip force in the scene).
    pub force: Points,
    /// Whether the robot's command watchdog holds its last safe state now.
    pub holding: bool,
    /// The robot's measure of the last round trip: from sending a state to receiving the command
    /// that answers it (ns); 0 when not measured (an in-process robot).
    pub round_trip_ns: u64,
}

/// What a command asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CommandKind {
    /// Track `x`, `v`, `a` with the robot's impedance law (eq 11). Default.
    #[default]
    Motion,
    /// Apply `force` (N) directly (the controller computed eq 11 itself).
    Force,
}

/// One command for the coming period.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobotCommand {
    /// The controller's sequence number, increasing.
    pub seq: u64,
    /// The state this command answers ([`RobotState::seq`]): lets the robot drop stale commands.
    pub state_seq: u64,
    /// Motion or force.
    pub kind: CommandKind,
    /// Number of end-effectors commanded (rows used), 1 to [`MAX_END_EFFECTORS`]; must be the
    /// robot's.
    pub count: usize,
    /// Desired positions (m).
    pub x: Points,
    /// Desired velocities (m/s).
    pub v: Points,
    /// Desired accelerations (m/s²).
    pub a: Points,
    /// Force (N), with [`CommandKind::Force`].
    pub force: Points,
}

impl RobotCommand {
    /// Whether every value is finite (a command with a NaN is never applied).
    pub fn is_finite(&self) -> bool {
        [self.x, self.v, self.a, self.force]
            .iter()
            .flatten()
            .flatten()
            .all(|c| c.is_finite())
    }

    /// A motion command holding the first `count` rows of `x` at rest: the last safe state of a
    /// watchdog.
    pub fn hold(x: Points, count: usize) -> Self {
        Self {
            x,
            count,
            ..Self::default()
        }
    }

    /// Checks a command for a robot of `count` end-effectors: finite, and of its count. The
    /// error names `command`.
    pub fn check(&self, count: usize) -> Result<()> {
        if self.count != count {
            return Err(Error::invalid(
                "command.count",
                format!("{count} end-effectors (the robot's)"),
                self.count,
            ));
        }
        if !self.is_finite() {
            return Err(Error::invalid(
                "command",
                "finite values",
                "a NaN or an infinity",
            ));
        }
        Ok(())
    }
}

/// Counters of a link's packets (zero for an in-process robot).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LinkCounters {
    /// Valid packets taken.
    pub accepted: u64,
    /// Dropped: wrong size, magic, version or kind, or a non-finite value.
    pub malformed: u64,
    /// Dropped: sequence number not above the last one taken.
    pub out_of_order: u64,
    /// Dropped: valid and in order but already superseded (a newer one came in the same read),
    /// or, at the robot, answering a state too many periods old.
    pub stale: u64,
    /// Receive or send errors of the socket (the peer gone, a full buffer).
    pub io_errors: u64,
}

/// A robot a controller can run against.
pub trait Robot {
    /// Number of end-effectors, 1 to [`MAX_END_EFFECTORS`]; fixed for the robot's life.
    fn end_effectors(&self) -> usize;

    /// Copies the newest state into `state`; returns whether it is new since the last call.
    /// Must not allocate (it runs every tick).
    fn read_state(&mut self, state: &mut RobotState) -> Result<bool>;

    /// Sends the command for the coming period. Must not allocate.
    fn write_command(&mut self, command: &RobotCommand) -> Result<()>;

    /// Robot-clocked loops: blocks until a new state has arrived or `timeout_ns` passed;
    /// returns whether one arrived. An in-process robot is always ready.
    fn wait_state(&mut self, timeout_ns: u64) -> Result<bool> {
        let _ = timeout_ns;
        Ok(true)
    }

    /// The link's packet counters.
    fn counters(&self) -> LinkCounters {
        LinkCounters::default()
    }
}
