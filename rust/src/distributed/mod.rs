//! One agent of a distributed team (the paper's architecture, Section I: no central
//! coordinator, each robot's controller talks to its neighbours only), its loop in Rust.
//!
//! The network stays outside: the caller (the Python package, over Zenoh) hands every received
//! message's bytes to [`Shared::receive`] and publishes what [`Shared::take_message`] gives it.
//! Between the two runs [`AgentLoop`]: wait for the neighbours, tick at a fixed rate on the
//! real-time [`crate::realtime::Runner`], end. Nothing it does in a tick waits for another
//! thread: the inbox, the outbox and the event queue are only tried, the record is lock-free.
//!
//! - [`wire`]: the state message's layout, the one implementation of it.
//! - [`guard`]: what a received message must pass before the loop may use it.
//! - [`Inbox`]: the guard, the newest accepted state per neighbour, counters, injected faults.
//! - [`Outbox`]: the newest outgoing message, for the publishing thread.
//! - [`events`]: hold, resume, abort, rejected, overrun, end ..., queued for the logger.
//! - [`Records`]: one row per step, preallocated, readable while the loop writes.
//! - [`AgentLoop`]: the lifecycle and the tick; [`Shared`]: the handle of the other threads.
//!
//! ```
//! use coopdmp::distributed::{AgentLoop, AgentSettings, Outcome};
//! use coopdmp::realtime::ManualClock;
//! use coopdmp::{Cooperation, DiscreteDmp, DiscreteParams, Execution, LocalAgent};
//!
//! // A lone agent (no neighbours) on a manual clock: the whole run takes no real time.
//! let mut dmp = DiscreteDmp::new(&DiscreteParams::paper(1, 10)).unwrap();
//! dmp.reset(Some(&[0.0]), Some(&[0.5]), None).unwrap();
//! let coop = Cooperation::paper_discrete();
//! let agent = LocalAgent::new(0, &dmp, &[], coop, Execution::default()).unwrap();
//! let settings = AgentSettings { steps: 100, goal_tolerance: None, ..AgentSettings::default() };
//! let mut run = AgentLoop::new(agent, settings).unwrap();
//! let mut clock = ManualClock::new();
//! let time = clock.time();
//! let mut wall = move || 1_800_000_000_000_000_000 + time.now() as i64;
//! assert_eq!(run.run(&mut clock, &mut wall), Outcome::Complete);
//! assert_eq!(run.shared().records().rows, 100);
//! ```

mod agent_loop;
pub mod events;
pub mod guard;
mod inbox;
mod outbox;
mod records;
mod shared;
pub mod wire;

pub use agent_loop::{AgentLoop, AgentSettings, Outcome, SystemWall, Wall};
pub use events::{Event, EventKind};
pub use guard::{Guard, GuardConfig, Reason, State, REANCHOR_PERIODS, SEQ_SLACK};
pub use inbox::{Inbox, Inject, Receipt, Rejection, INTAKE_ERROR, REJECT_LOG_PERIOD_NS};
pub use outbox::{Outbox, OutboxCounters, Take};
pub use records::{Column, RecordArrays, Records};
pub use shared::{InboxCounts, Shared};
