//! What the loop shares with the other threads of an agent: the receiving threads feed the
//! [`Inbox`], the publisher drains the [`Outbox`], the owner drains the events, reads the record
//! while it grows, asks the loop to stop and waits for its end. Every method takes `&self`; the
//! loop's side of each never blocks (see each part's module).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard};
use std::time::Duration;

use super::events::{Event, EventKind, EventQueue};
use super::inbox::{Inbox, Receipt, Rejection};
use super::outbox::{Outbox, OutboxCounters, Take};
use super::records::{RecordArrays, Records};
use super::wire::MAX_MESSAGE;

/// The handle on a running loop (see the module docs).
#[derive(Debug)]
pub struct Shared {
    pub(super) inbox: Mutex<Inbox>,
    pub(super) outbox: Outbox,
    pub(super) events: EventQueue,
    pub(super) records: Records,
    stop: AtomicBool,
    ticks: AtomicU64,
    time: AtomicU64,
    start_wall: AtomicU64,
    contended: AtomicU64,
    done: Mutex<bool>,
    ended: Condvar,
}

/// What came in so far.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct InboxCounts {
    /// Accepted messages per neighbour slot.
    pub received: Vec<u64>,
    /// Of which lost to the injected drop.
    pub dropped: Vec<u64>,
    /// Dropped messages per reason (only reasons that dropped some).
    pub rejected: Vec<(&'static str, u64)>,
}

impl Shared {
    pub(super) fn new(inbox: Inbox, records: Records) -> Self {
        Self {
            inbox: Mutex::new(inbox),
            outbox: Outbox::default(),
            events: EventQueue::with_room(64),
            records,
            stop: AtomicBool::new(false),
            ticks: AtomicU64::new(0),
            time: AtomicU64::new(0f64.to_bits()),
            start_wall: AtomicU64::new(f64::NAN.to_bits()),
            contended: AtomicU64::new(0),
            done: Mutex::new(false),
            ended: Condvar::new(),
        }
    }

    pub(super) fn inbox(&self) -> MutexGuard<'_, Inbox> {
        self.inbox.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn log(&self, rejection: Option<Rejection>, wall_ns: i64) {
        if let Some(r) = rejection {
            self.events.push(Event {
                kind: EventKind::Rejected(r),
                t: self.time(),
                wall: wall_ns as f64 * 1e-9,
            });
        }
    }

    /// Hands one message that came on neighbour slot `slot`'s key at `arrival_ns` (wall clock,
    /// ns since the Unix epoch) to the inbox; a rejection is counted and, rate-limited, logged.
    /// Waits for the inbox's lock (held by others for a copy at most).
    pub fn receive(&self, slot: usize, buf: &[u8], arrival_ns: i64) {
        let rejection = self.inbox().receive(slot, buf, arrival_ns);
        self.log(rejection, arrival_ns);
    }

    /// Counts a message whose intake failed before the checks (reason `"error"`).
    pub fn intake_failed(&self, slot: usize, detail: String, now_ns: i64) {
        let rejection = self.inbox().intake_failed(slot, detail, now_ns);
        self.log(rejection, now_ns);
    }

    /// Asks the loop to end at its next tick (or while waiting to start) as stopped.
    pub fn stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    /// Whether [`Shared::stop`] was called.
    pub fn stop_requested(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// Ticks run so far.
    pub fn ticks(&self) -> u64 {
        self.ticks.load(Ordering::Relaxed)
    }

    /// The agent's DMP time after its last step (s).
    pub fn time(&self) -> f64 {
        f64::from_bits(self.time.load(Ordering::Relaxed))
    }

    pub(super) fn set_tick(&self, ticks: u64, time: f64) {
        self.time.store(time.to_bits(), Ordering::Relaxed);
        self.ticks.store(ticks, Ordering::Relaxed);
    }

    /// Wall clock of the start (s since the Unix epoch); NaN before it.
    pub fn start_wall(&self) -> f64 {
        f64::from_bits(self.start_wall.load(Ordering::Relaxed))
    }

    pub(super) fn set_start_wall(&self, wall: f64) {
        self.start_wall.store(wall.to_bits(), Ordering::Relaxed);
    }

    /// Ticks that found the inbox's lock taken and used the states of the tick before.
    pub fn contended(&self) -> u64 {
        self.contended.load(Ordering::Relaxed)
    }

    pub(super) fn count_contended(&self) {
        self.contended.fetch_add(1, Ordering::Relaxed);
    }

    /// Takes the queued events, oldest first.
    pub fn drain_events(&self) -> Vec<Event> {
        self.events.drain()
    }

    /// The record's published rows.
    pub fn records(&self) -> RecordArrays {
        self.records.read()
    }

    /// Every receipt so far.
    pub fn receipts(&self) -> Vec<Receipt> {
        self.inbox().receipts().to_vec()
    }

    /// The inbox's counters.
    pub fn counts(&self) -> InboxCounts {
        let inbox = self.inbox();
        InboxCounts {
            received: inbox.received(),
            dropped: inbox.dropped(),
            rejected: inbox.rejected(),
        }
    }

    /// The publisher's side: waits up to `timeout` for the next outgoing message.
    pub fn take_message(&self, timeout: Duration, out: &mut [u8; MAX_MESSAGE]) -> Take {
        self.outbox.take(timeout, out)
    }

    /// How the outbox was used.
    pub fn outbox_counters(&self) -> OutboxCounters {
        self.outbox.counters()
    }

    pub(super) fn mark_done(&self) {
        *self.done.lock().unwrap_or_else(|e| e.into_inner()) = true;
        self.ended.notify_all();
    }

    /// Waits up to `timeout` for the run to end; whether it has.
    pub fn wait_done(&self, timeout: Duration) -> bool {
        let done = self.done.lock().unwrap_or_else(|e| e.into_inner());
        let (done, _) = self
            .ended
            .wait_timeout_while(done, timeout, |d| !*d)
            .unwrap_or_else(|e| e.into_inner());
        *done
    }
}
