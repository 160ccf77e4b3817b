//! Real-time loops: a fixed-rate runner you can trust the timing of, a robot interface, and the
//! cooperative team driving a robot at 1 kHz out of Python's reach.
//!
//! - [`Clock`]: the injectable time source ([`MonotonicClock`], or [`ManualClock`] so that tests
//!   of deadlines, catch-up, statistics and watchdogs run without sleeping, bit for bit).
//! - [`Runner`]: absolute deadlines `start + k T` (no drift), a [`SleepStrategy`], a [`CatchUp`]
//!   policy, [`Pacing::Host`] or [`Pacing::External`] (ticked by the robot's state packets), and
//!   a preallocated [`Timing`] of every tick with its [`Summary`].
//! - [`apply`]: best-effort `SCHED_FIFO`, CPU pinning and `mlockall`, reporting refusals.
//! - [`Watchdog`]: `K` periods without valid input and the owner holds its last safe state.
//! - [`Robot`]: read the measured state with the robot's time stamp, write a [`RobotCommand`];
//!   implemented by [`SceneRobot`] (the rapier scene in process) and [`UdpRobot`] (a robot in
//!   another process speaking the [`packet`] format, e.g. [`SimRobotServer`]).
//! - [`run_loop`]: a cooperative team of N, or a single DMP (any
//!   [`crate::scene::DesiredSource`]), against a robot of N end-effectors.
//!
//! ```
//! use coopdmp::realtime::{FnTask, Flow, ManualClock, Runner, RunnerConfig};
//!
//! let mut clock = ManualClock::new();
//! let time = clock.time();
//! let mut runner = Runner::new(RunnerConfig::default(), 100).unwrap(); // 1 kHz
//! let mut task = FnTask(|_tick: &_| {
//!     time.advance(300_000); // 300 us of work per tick, simulated
//!     Ok(Flow::Continue)
//! });
//! runner.run(&mut clock, 100, &mut task).unwrap();
//! let summary = runner.timing().summary();
//! assert_eq!((summary.ticks, summary.missed), (100, 0));
//! assert_eq!(summary.compute_us.mean, 300.0);
//! assert_eq!(clock.time().now(), 99 * 1_000_000 + 300_000); // no drift
//! ```

mod clock;
mod control;
pub mod packet;
mod robot;
mod runner;
mod scene_robot;
mod sim_server;
mod stats;
mod system;
mod udp;
mod watchdog;

pub use clock::{Clock, ManualClock, ManualTime, MonotonicClock, SleepStrategy};
pub use control::{run_loop, LoopConfig, LoopRecords, LoopReport};
pub use robot::{
    check_count, points, CommandKind, LinkCounters, Points, Robot, RobotCommand, RobotState,
    MAX_END_EFFECTORS,
};
pub use runner::{CatchUp, Flow, FnTask, Pacing, Runner, RunnerConfig, Task, Tick};
pub use scene_robot::SceneRobot;
pub use sim_server::{SimRobotConfig, SimRobotReport, SimRobotServer};
pub use stats::{Distribution, PageFaults, Summary, Timing};
pub use system::{apply, page_faults, unlock_memory, Outcome, RealtimeRequest, RealtimeStatus};
pub use udp::UdpRobot;
pub use watchdog::{Watch, Watchdog};
