//! Outbound: the newest encoded state of this agent, waiting for the publishing thread.
//!
//! The loop writes each tick's message with [`Outbox::try_put`], which only tries the lock: the
//! publisher holds it to copy one message (at most [`MAX_MESSAGE`] bytes), and a tick that finds
//! it taken skips its message (counted); the next tick's newer one goes instead. A state message
//! is superseded by the next, so the outbox keeps only the newest: a slow publisher sees fewer,
//! newer states (counted as overwritten), never a queue of old ones. Publishing (Zenoh, the
//! network) happens on the publisher's thread, outside the tick.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard, TryLockError};
use std::time::Duration;

use super::wire::MAX_MESSAGE;

#[derive(Debug)]
struct Slot {
    bytes: [u8; MAX_MESSAGE],
    len: usize,
    fresh: bool,
    closed: bool,
    written: u64,
    taken: u64,
    overwritten: u64,
}

/// The one-message mailbox between the loop and the publisher.
#[derive(Debug)]
pub struct Outbox {
    slot: Mutex<Slot>,
    ready: Condvar,
    busy: AtomicU64,
}

/// What [`Outbox::take`] found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Take {
    /// A new message of this many bytes (copied out).
    Message(usize),
    /// Nothing new within the timeout.
    Timeout,
    /// The run has ended and its last message was taken.
    Closed,
}

/// How the outbox was used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct OutboxCounters {
    /// Messages written.
    pub written: u64,
    /// Messages the publisher took.
    pub taken: u64,
    /// Messages replaced by a newer one before the publisher took them.
    pub overwritten: u64,
    /// Ticks whose message was skipped because the publisher held the lock.
    pub busy: u64,
}

impl Default for Outbox {
    fn default() -> Self {
        Self {
            slot: Mutex::new(Slot {
                bytes: [0; MAX_MESSAGE],
                len: 0,
                fresh: false,
                closed: false,
                written: 0,
                taken: 0,
                overwritten: 0,
            }),
            ready: Condvar::new(),
            busy: AtomicU64::new(0),
        }
    }
}

fn write(slot: &mut Slot, msg: &[u8]) {
    let len = msg.len().min(MAX_MESSAGE);
    slot.bytes[..len].copy_from_slice(&msg[..len]);
    slot.len = len;
    slot.overwritten += u64::from(slot.fresh);
    slot.fresh = true;
    slot.written += 1;
}

impl Outbox {
    fn lock(&self) -> MutexGuard<'_, Slot> {
        self.slot.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Writes `msg` (at most [`MAX_MESSAGE`] bytes) if the lock is free at once and wakes the
    /// publisher; false (counted as busy) if not. Never blocks; allocates nothing.
    pub fn try_put(&self, msg: &[u8]) -> bool {
        let mut slot = match self.slot.try_lock() {
            Ok(s) => s,
            Err(TryLockError::Poisoned(p)) => p.into_inner(),
            Err(TryLockError::WouldBlock) => {
                self.busy.fetch_add(1, Ordering::Relaxed);
                return false;
            }
        };
        write(&mut slot, msg);
        drop(slot);
        self.ready.notify_one();
        true
    }

    /// Writes `msg`, waiting for the lock (outside the ticks: the last messages of a run).
    pub fn put(&self, msg: &[u8]) {
        write(&mut self.lock(), msg);
        self.ready.notify_one();
    }

    /// Marks the run's end: once the last message is taken, [`Outbox::take`] says
    /// [`Take::Closed`].
    pub fn close(&self) {
        self.lock().closed = true;
        self.ready.notify_all();
    }

    /// Waits up to `timeout` for a new message and copies it into `out`.
    pub fn take(&self, timeout: Duration, out: &mut [u8; MAX_MESSAGE]) -> Take {
        let slot = self.lock();
        let (mut slot, _) = self
            .ready
            .wait_timeout_while(slot, timeout, |s| !s.fresh && !s.closed)
            .unwrap_or_else(|e| e.into_inner());
        if slot.fresh {
            let len = slot.len;
            out[..len].copy_from_slice(&slot.bytes[..len]);
            slot.fresh = false;
            slot.taken += 1;
            Take::Message(len)
        } else if slot.closed {
            Take::Closed
        } else {
            Take::Timeout
        }
    }

    /// The counts so far.
    pub fn counters(&self) -> OutboxCounters {
        let s = self.lock();
        OutboxCounters {
            written: s.written,
            taken: s.taken,
            overwritten: s.overwritten,
            busy: self.busy.load(Ordering::Relaxed),
        }
    }
}
