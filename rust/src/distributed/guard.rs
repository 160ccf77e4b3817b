//! What an agent accepts from the network: every received state message is checked here before
//! the loop may use it.
//!
//! A message that fails a check is dropped, never applied and never fatal: [`Guard::check`]
//! returns the [`Reason`], which the [`super::Inbox`] counts and logs (at most once a second per
//! reason, event `"rejected"`). The checks, in order:
//!
//! | reason           | the message is dropped when                                              |
//! |------------------|--------------------------------------------------------------------------|
//! | `malformed`      | it is not a version-2 state message ([`super::wire::decode_header`])     |
//! | `dims`           | its `n` is not the team's DoFs (`n = 0` included)                        |
//! | `forged_id`      | its `agent` field is not the id in the key it came on                    |
//! | `run`            | its run tag is not this run's (a replay, another team on the prefix)     |
//! | `flags`          | it sets a flag bit that does not exist                                   |
//! | `nonfinite`      | a position, velocity or DMP time is NaN or infinite, or the time < 0     |
//! | `position_bound` | a position is beyond `workspace_bound` (m) in some DoF                   |
//! | `velocity_bound` | a velocity is beyond `velocity_bound` (m/s) in some DoF                  |
//! | `future`         | its send time is more than `clock_tolerance` ahead of the local clock    |
//! | `too_old`        | its send time is more than `staleness_limit` behind the local clock      |
//! | `time_backwards` | its send time is before the last accepted one's from that neighbour      |
//! | `seq_backwards`  | its sequence number is below the last accepted one's                     |
//! | `seq_jump`       | its sequence number runs ahead of what the elapsed time allows           |
//!
//! `seq_jump`: the first accepted message must have `seq <= SEQ_SLACK` (a neighbour cannot start
//! before this agent is READY, which needs that first message, so it arrives while the
//! neighbour waits at 0), a later one at most `SEQ_SLACK` beyond
//! `last seq + (its send time - the last one's) / dt`. [`SEQ_SLACK`] is the loop's longest
//! catch-up burst ([`REANCHOR_PERIODS`]) plus two boundary steps: a sender behind its schedule
//! runs that many steps back to back, never more.
//!
//! What this does not do: authenticate. On plain links any process that can publish on the key
//! and knows the run id can send plausible states; the secure mode (TLS with a certificate per
//! agent, access control per key, set up by the Python package) keeps strangers off the links,
//! and these checks still apply to what passes.

use super::wire::{self, Header, ALL_FLAGS, MAX_DIMS};
use crate::error::{check, Error, Result};

/// Lateness in periods after which the loop re-anchors its schedule instead of catching up.
pub const REANCHOR_PERIODS: u64 = 50;
/// Steps a sender may run ahead of its time stamps (the catch-up burst and two boundary steps).
pub const SEQ_SLACK: u64 = REANCHOR_PERIODS + 2;

/// Why a message was dropped (see the module docs), in the order of the checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Reason {
    /// Not a version-2 state message.
    Malformed,
    /// Another DoF count.
    Dims,
    /// The sender id is not the key's.
    ForgedId,
    /// Another run's tag.
    Run,
    /// A flag bit that does not exist.
    Flags,
    /// A NaN or infinite value, or a negative DMP time.
    Nonfinite,
    /// A position beyond the workspace bound.
    PositionBound,
    /// A velocity beyond the velocity bound.
    VelocityBound,
    /// A send time ahead of the local clock by more than the tolerance.
    Future,
    /// A send time older than the staleness limit.
    TooOld,
    /// A send time before the last accepted one's.
    TimeBackwards,
    /// A sequence number below the last accepted one's.
    SeqBackwards,
    /// A sequence number ahead of what the elapsed time allows.
    SeqJump,
}

impl Reason {
    /// Every reason, in the order of the checks.
    pub const ALL: [Reason; 13] = [
        Reason::Malformed,
        Reason::Dims,
        Reason::ForgedId,
        Reason::Run,
        Reason::Flags,
        Reason::Nonfinite,
        Reason::PositionBound,
        Reason::VelocityBound,
        Reason::Future,
        Reason::TooOld,
        Reason::TimeBackwards,
        Reason::SeqBackwards,
        Reason::SeqJump,
    ];

    /// Its name in events and records (`"forged_id"`).
    pub fn name(self) -> &'static str {
        match self {
            Reason::Malformed => "malformed",
            Reason::Dims => "dims",
            Reason::ForgedId => "forged_id",
            Reason::Run => "run",
            Reason::Flags => "flags",
            Reason::Nonfinite => "nonfinite",
            Reason::PositionBound => "position_bound",
            Reason::VelocityBound => "velocity_bound",
            Reason::Future => "future",
            Reason::TooOld => "too_old",
            Reason::TimeBackwards => "time_backwards",
            Reason::SeqBackwards => "seq_backwards",
            Reason::SeqJump => "seq_jump",
        }
    }

    /// Its position in [`Reason::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

/// An accepted message: the fields the loop uses, the values in fixed arrays (no allocation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// The header as sent.
    pub header: Header,
    /// Position (m), the first `header.n` entries.
    pub position: [f64; MAX_DIMS],
    /// Commanded velocity (m/s), the first `header.n` entries.
    pub velocity: [f64; MAX_DIMS],
}

/// What a guard checks against: the team file's settings for one agent.
#[derive(Debug, Clone, PartialEq)]
pub struct GuardConfig {
    /// The neighbours' ids in slot order (slot `s` listens on neighbour `neighbours[s]`'s key).
    pub neighbours: Vec<usize>,
    /// The team's DoFs, 1 to 3.
    pub n_dims: usize,
    /// This run's tag.
    pub run_tag: u64,
    /// Control period (s), > 0. Typical: 0.001.
    pub dt: f64,
    /// Oldest accepted send time (s behind the local clock), > 0. Typical: 0.05.
    pub staleness_limit: f64,
    /// Newest accepted send time (s ahead of the local clock), >= 0. Typical: 0.01.
    pub clock_tolerance: f64,
    /// Largest accepted |position| per DoF (m), > 0. Typical: 10.
    pub workspace_bound: f64,
    /// Largest accepted |velocity| per DoF (m/s), > 0. Typical: 10.
    pub velocity_bound: f64,
}

impl GuardConfig {
    /// Checks every field (named in the error).
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_DIMS).contains(&self.n_dims) {
            return Err(Error::invalid("n_dims", "1, 2 or 3 DoFs", self.n_dims));
        }
        check::positive("dt", self.dt)?;
        check::positive("staleness_limit", self.staleness_limit)?;
        check::non_negative("clock_tolerance", self.clock_tolerance)?;
        check::positive("workspace_bound", self.workspace_bound)?;
        check::positive("velocity_bound", self.velocity_bound)?;
        Ok(())
    }
}

/// The checks of the module docs for the messages of one agent's neighbours. Not thread-safe by
/// itself: its owner ([`super::Inbox`]) is behind a lock.
#[derive(Debug, Clone)]
pub struct Guard {
    config: GuardConfig,
    /// The last accepted `(seq, send time)` per slot.
    last: Vec<Option<(u64, i64)>>,
}

impl Guard {
    /// A guard for `config`, having accepted nothing yet.
    pub fn new(config: GuardConfig) -> Result<Self> {
        config.validate()?;
        let last = vec![None; config.neighbours.len()];
        Ok(Self { config, last })
    }

    /// The settings.
    pub fn config(&self) -> &GuardConfig {
        &self.config
    }

    /// Decodes and checks one message that came on neighbour slot `slot`'s key at `now_ns`
    /// (local wall clock, ns since the Unix epoch). An accepted one becomes the slot's
    /// reference for the sequence and time checks. A slot that is no neighbour's is
    /// [`Reason::ForgedId`]: no sender's id can match it. Allocates nothing.
    pub fn check(
        &mut self,
        slot: usize,
        buf: &[u8],
        now_ns: i64,
    ) -> std::result::Result<State, Reason> {
        let c = &self.config;
        let h = wire::decode_header(buf).map_err(|_| Reason::Malformed)?;
        let n = h.n as usize;
        if n != c.n_dims {
            return Err(Reason::Dims);
        }
        let mut state = State {
            header: h,
            position: [0.0; MAX_DIMS],
            velocity: [0.0; MAX_DIMS],
        };
        for k in 0..n {
            state.position[k] = wire::value(buf, k);
            state.velocity[k] = wire::value(buf, n + k);
        }
        if c.neighbours.get(slot) != Some(&(h.agent as usize)) {
            return Err(Reason::ForgedId);
        }
        if h.run != c.run_tag {
            return Err(Reason::Run);
        }
        if h.flags & !ALL_FLAGS != 0 {
            return Err(Reason::Flags);
        }
        let (x, v) = (&state.position[..n], &state.velocity[..n]);
        if !(x.iter().chain(v).all(|a| a.is_finite()) && h.t_agent.is_finite() && h.t_agent >= 0.0)
        {
            return Err(Reason::Nonfinite);
        }
        if x.iter().any(|a| a.abs() > c.workspace_bound) {
            return Err(Reason::PositionBound);
        }
        if v.iter().any(|a| a.abs() > c.velocity_bound) {
            return Err(Reason::VelocityBound);
        }
        // In i128: the stamps are any i64 an attacker likes.
        let age_ns = (now_ns as i128 - h.t_send_ns as i128) as f64;
        if age_ns < -(c.clock_tolerance * 1e9) {
            return Err(Reason::Future);
        }
        if age_ns > c.staleness_limit * 1e9 {
            return Err(Reason::TooOld);
        }
        match self.last[slot] {
            None => {
                if h.seq > SEQ_SLACK {
                    return Err(Reason::SeqJump);
                }
            }
            Some((seq, t)) => {
                if h.t_send_ns < t {
                    return Err(Reason::TimeBackwards);
                }
                if h.seq < seq {
                    return Err(Reason::SeqBackwards);
                }
                let elapsed = (h.t_send_ns as i128 - t as i128) as f64 * 1e-9;
                let allowed = elapsed / c.dt + SEQ_SLACK as f64;
                if (h.seq - seq) as f64 > allowed {
                    return Err(Reason::SeqJump);
                }
            }
        }
        self.last[slot] = Some((h.seq, h.t_send_ns));
        Ok(state)
    }
}
