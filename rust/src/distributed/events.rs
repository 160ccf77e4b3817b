//! What happened during a run, queued for whoever logs it: the loop and the receiving threads
//! push, the owner (the Python shell, a test) drains.
//!
//! The loop only tries the queue's lock: an event it cannot queue at once waits in the loop's
//! own spill buffer until a later tick ([`Spill`]). Events are rare (a hold, a resume, the
//! end); building one allocates (its lists), queueing it does not while the queue has room.

use std::sync::Mutex;

/// A neighbour that made the agent hold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stale {
    /// Its id.
    pub neighbour: usize,
    /// The age of its newest state (s; infinite: never heard).
    pub age: f64,
    /// Whether it was still waiting to start.
    pub waiting: bool,
    /// Whether it had stopped.
    pub stopped: bool,
}

/// What happened (the `"event"` of the log line, and its fields).
#[derive(Debug, Clone, PartialEq)]
pub enum EventKind {
    /// The run started: every neighbour heard from and ready.
    Start {
        /// The neighbours, in slot order.
        neighbours: Vec<usize>,
    },
    /// Not every neighbour was heard from within the start timeout; the run ends.
    StartTimeout {
        /// The neighbours not heard from.
        missing: Vec<usize>,
    },
    /// A tick woke later than the catch-up bound: the schedule was re-anchored.
    Overrun {
        /// How late it woke (s).
        late: f64,
    },
    /// The loop was asked to stop.
    Stopped,
    /// A neighbour went stale: the agent holds.
    Hold {
        /// The stale neighbours.
        stale: Vec<Stale>,
    },
    /// Every neighbour fresh again: the agent resumes.
    Resume {
        /// The neighbours that had made it hold.
        after: Vec<usize>,
    },
    /// Held for longer than `abort_after`: the run ends.
    Abort {
        /// How long it held (s).
        held_for: f64,
        /// The neighbours stale at the end.
        stale: Vec<usize>,
    },
    /// A discrete agent ended farther than the goal tolerance from its goal.
    ShortOfGoal {
        /// Its largest distance from the goal over the DoFs (m).
        distance: f64,
    },
    /// Messages of one reason were dropped (logged at most once a second per reason).
    Rejected(super::inbox::Rejection),
    /// The step failed; the agent holds and the run ends.
    Error {
        /// The error's message.
        error: String,
    },
    /// The run ended.
    End {
        /// The outcome's name.
        outcome: &'static str,
        /// Steps taken.
        steps: usize,
        /// Of which held.
        held_steps: usize,
        /// Accepted messages per neighbour.
        received: Vec<u64>,
        /// Of which lost to the injected drop.
        dropped: Vec<u64>,
        /// Dropped messages per reason.
        rejected: Vec<(&'static str, u64)>,
    },
}

impl EventKind {
    /// The event's name in the log (`"hold"`).
    pub fn name(&self) -> &'static str {
        match self {
            EventKind::Start { .. } => "start",
            EventKind::StartTimeout { .. } => "start_timeout",
            EventKind::Overrun { .. } => "overrun",
            EventKind::Stopped => "stopped",
            EventKind::Hold { .. } => "hold",
            EventKind::Resume { .. } => "resume",
            EventKind::Abort { .. } => "abort",
            EventKind::ShortOfGoal { .. } => "short_of_goal",
            EventKind::Rejected(_) => "rejected",
            EventKind::Error { .. } => "error",
            EventKind::End { .. } => "end",
        }
    }
}

/// One event with when it happened.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// What.
    pub kind: EventKind,
    /// The agent's DMP time then (s).
    pub t: f64,
    /// Wall clock then (s since the Unix epoch).
    pub wall: f64,
}

/// The queue between the pushers and the drainer.
#[derive(Debug, Default)]
pub struct EventQueue {
    queue: Mutex<Vec<Event>>,
}

impl EventQueue {
    /// A queue with room for `room` events before it allocates.
    pub fn with_room(room: usize) -> Self {
        Self {
            queue: Mutex::new(Vec::with_capacity(room)),
        }
    }

    /// Queues `event`, waiting for the lock (receiving threads, the loop outside its ticks).
    pub fn push(&self, event: Event) {
        self.queue
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(event);
    }

    /// Moves every event of `events` to the queue if the lock is free at once; otherwise leaves
    /// them. Never blocks.
    pub fn try_append(&self, events: &mut Vec<Event>) -> bool {
        match self.queue.try_lock() {
            Ok(mut q) => q.append(events),
            Err(std::sync::TryLockError::Poisoned(p)) => p.into_inner().append(events),
            Err(std::sync::TryLockError::WouldBlock) => return false,
        }
        true
    }

    /// Takes every queued event, oldest first.
    pub fn drain(&self) -> Vec<Event> {
        let mut q = self.queue.lock().unwrap_or_else(|e| e.into_inner());
        q.drain(..).collect()
    }
}

/// The loop's side of the queue: events that found the queue's lock taken wait here, in order,
/// and go first at the next chance.
#[derive(Debug)]
pub struct Spill {
    waiting: Vec<Event>,
}

impl Spill {
    /// A spill buffer with room for `room` events before it allocates.
    pub fn with_room(room: usize) -> Self {
        Self {
            waiting: Vec::with_capacity(room),
        }
    }

    /// Queues what waits, then `event`, if the lock is free; never blocks.
    pub fn send(&mut self, queue: &EventQueue, event: Event) {
        self.waiting.push(event);
        self.flush(queue);
    }

    /// Queues what waits if the lock is free; never blocks.
    pub fn flush(&mut self, queue: &EventQueue) {
        if !self.waiting.is_empty() {
            queue.try_append(&mut self.waiting);
        }
    }

    /// Queues what waits, waiting for the lock (the end of a run).
    pub fn flush_all(&mut self, queue: &EventQueue) {
        for e in self.waiting.drain(..) {
            queue.push(e);
        }
    }
}
