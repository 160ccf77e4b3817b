//! Inbound: what the neighbours sent, as the loop may use it. The receiving threads (Zenoh's
//! callbacks) hand each message's bytes and arrival time to [`Inbox::receive`], which checks it
//! with the [`Guard`], counts it and keeps the newest accepted state per neighbour; the loop
//! copies those out with [`Inbox::visible`].
//!
//! The inbox sits behind a lock ([`super::Shared`]) that every holder keeps for a copy of a few
//! hundred bytes. The loop only ever *tries* the lock: a tick that finds it taken uses the
//! states it copied the tick before (at most one period older; their ages say so), it never
//! waits for a receiving thread.
//!
//! Injected faults (tests and benchmarks, [`Inject`]): an accepted message is lost with
//! probability `drop`, or becomes visible `delay` s after its arrival.

use std::collections::VecDeque;

use super::guard::{Guard, GuardConfig, Reason, State};
use crate::error::{check, Error, Result};

/// Nanoseconds between two logged rejections of one reason.
pub const REJECT_LOG_PERIOD_NS: i64 = 1_000_000_000;
/// The reason counted when the intake itself failed (a bug; the message is dropped).
pub const INTAKE_ERROR: &str = "error";
const REASONS: usize = Reason::ALL.len() + 1;

/// Faults injected on the receiving side of one agent (tests and benchmarks only).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inject {
    /// Added latency (s, >= 0): an accepted message becomes visible this long after it arrived.
    pub delay: f64,
    /// Probability in [0, 1) that an accepted message is lost.
    pub drop: f64,
    /// Seed of the loss decisions.
    pub seed: u64,
}

impl Inject {
    /// Checks the fields (named in the error).
    pub fn validate(&self) -> Result<()> {
        check::non_negative("delay", self.delay)?;
        if !(self.drop.is_finite() && (0.0..1.0).contains(&self.drop)) {
            return Err(Error::invalid("drop", "a probability in [0, 1)", self.drop));
        }
        Ok(())
    }
}

/// One accepted message: who sent it, its sequence number, its latency (arrival minus send
/// time, s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Receipt {
    /// The sender.
    pub neighbour: usize,
    /// Its sequence number.
    pub seq: u64,
    /// Arrival minus send time (s).
    pub latency: f64,
}

/// A rejection to log: the first of its reason in a log period, with the count since the last
/// logged one.
#[derive(Debug, Clone, PartialEq)]
pub struct Rejection {
    /// The reason's name ([`Reason::name`] or [`INTAKE_ERROR`]).
    pub reason: &'static str,
    /// The neighbour whose key it came on.
    pub neighbour: usize,
    /// Rejections of this reason since the last logged one, this one included.
    pub count: u64,
    /// Rejections of this reason in the run.
    pub total: u64,
    /// What failed, for [`INTAKE_ERROR`].
    pub detail: Option<String>,
}

#[derive(Debug, Clone)]
struct Slot {
    latest: Option<State>,
    /// Accepted states not visible yet: (visible from, ns wall clock), under an injected delay.
    pending: VecDeque<(i64, State)>,
    received: u64,
    dropped: u64,
}

/// The neighbours' newest states, the guard, and the counts of what came (see the module docs).
#[derive(Debug, Clone)]
pub struct Inbox {
    guard: Guard,
    slots: Vec<Slot>,
    inject: Inject,
    rng: u64,
    rejected: [u64; REASONS],
    since: [u64; REASONS],
    logged: [Option<i64>; REASONS],
    receipts: Vec<Receipt>,
}

impl Inbox {
    /// An empty inbox for the neighbours of `guard`, keeping at most `receipts` [`Receipt`]s
    /// (room allocated now).
    pub fn new(guard: GuardConfig, inject: Inject, receipts: usize) -> Result<Self> {
        inject.validate()?;
        let guard = Guard::new(guard)?;
        let slot = Slot {
            latest: None,
            pending: VecDeque::new(),
            received: 0,
            dropped: 0,
        };
        Ok(Self {
            slots: vec![slot; guard.config().neighbours.len()],
            guard,
            inject,
            rng: inject.seed,
            rejected: [0; REASONS],
            since: [0; REASONS],
            logged: [None; REASONS],
            receipts: Vec::with_capacity(receipts),
        })
    }

    /// Neighbours (slots).
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Whether the agent has no neighbours.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Checks and stores one message that came on slot `slot`'s key at `arrival_ns` (wall
    /// clock, ns since the Unix epoch); returns the rejection to log, if any.
    pub fn receive(&mut self, slot: usize, buf: &[u8], arrival_ns: i64) -> Option<Rejection> {
        let state = match self.guard.check(slot, buf, arrival_ns) {
            Ok(s) => s,
            Err(reason) => return self.reject(reason.index(), slot, arrival_ns, None),
        };
        let lost = self.inject.drop > 0.0 && self.uniform() < self.inject.drop;
        let s = &mut self.slots[slot];
        s.received += 1;
        if lost {
            s.dropped += 1;
            return None;
        }
        if self.receipts.len() < self.receipts.capacity() {
            self.receipts.push(Receipt {
                neighbour: state.header.agent as usize,
                seq: state.header.seq,
                latency: (arrival_ns as i128 - state.header.t_send_ns as i128) as f64 * 1e-9,
            });
        }
        if self.inject.delay > 0.0 {
            let at = arrival_ns.saturating_add((self.inject.delay * 1e9).round() as i64);
            s.pending.push_back((at, state));
        } else {
            // The guard keeps seq and send time monotonic: the newest accepted is the latest.
            s.latest = Some(state);
        }
        None
    }

    /// Counts a message whose intake failed before the guard saw it (reason [`INTAKE_ERROR`]).
    pub fn intake_failed(&mut self, slot: usize, detail: String, now_ns: i64) -> Option<Rejection> {
        self.reject(REASONS - 1, slot, now_ns, Some(detail))
    }

    fn reject(
        &mut self,
        k: usize,
        slot: usize,
        now_ns: i64,
        detail: Option<String>,
    ) -> Option<Rejection> {
        self.rejected[k] += 1;
        self.since[k] += 1;
        if let Some(at) = self.logged[k] {
            if now_ns.saturating_sub(at) < REJECT_LOG_PERIOD_NS {
                return None;
            }
        }
        self.logged[k] = Some(now_ns);
        let count = std::mem::take(&mut self.since[k]);
        Some(Rejection {
            reason: reason_name(k),
            neighbour: self
                .guard
                .config()
                .neighbours
                .get(slot)
                .copied()
                .unwrap_or(slot),
            count,
            total: self.rejected[k],
            detail,
        })
    }

    /// Writes each neighbour's newest state visible at `now_ns` (wall clock) into `out` (one
    /// entry per slot; `None`: nothing accepted yet). Allocates nothing.
    pub fn visible(&mut self, now_ns: i64, out: &mut [Option<State>]) {
        for (s, o) in self.slots.iter_mut().zip(out) {
            while s.pending.front().is_some_and(|(at, _)| *at <= now_ns) {
                s.latest = s.pending.pop_front().map(|(_, st)| st);
            }
            *o = s.latest;
        }
    }

    /// Accepted messages per slot (lost ones included).
    pub fn received(&self) -> Vec<u64> {
        self.slots.iter().map(|s| s.received).collect()
    }

    /// Accepted messages lost to the injected drop, per slot.
    pub fn dropped(&self) -> Vec<u64> {
        self.slots.iter().map(|s| s.dropped).collect()
    }

    /// The reasons that dropped messages, with their counts (only those that did).
    pub fn rejected(&self) -> Vec<(&'static str, u64)> {
        (0..REASONS)
            .filter(|&k| self.rejected[k] > 0)
            .map(|k| (reason_name(k), self.rejected[k]))
            .collect()
    }

    /// The receipts so far, in arrival order.
    pub fn receipts(&self) -> &[Receipt] {
        &self.receipts
    }

    /// The next of a SplitMix64 sequence, as a uniform number in [0, 1).
    fn uniform(&mut self) -> f64 {
        self.rng = self.rng.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.rng;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

fn reason_name(k: usize) -> &'static str {
    Reason::ALL.get(k).map_or(INTAKE_ERROR, |r| r.name())
}
