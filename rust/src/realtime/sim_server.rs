//! The robot's end of the UDP link, simulated: the rapier scene stepped at its own fixed rate
//! on the host's monotonic clock, one state packet out per period, the newest valid command in.
//!
//! Per period `k`: take the commands waiting (drop malformed, out-of-order, stale and foreign
//! ones and those for another end-effector count, count them), apply the newest valid command (or, after `watchdog` periods without one,
//! hold the position where the silence began, at rest), step the scene by `dt = 1 / rate`, and
//! send state `k` with the robot's time `(k + 1) dt` (after the step), then wait for its answer
//! until shortly before the next period. The round trip of each command is measured here, from
//! sending the state it answers to receiving it, as a real robot reports it. The robot's own
//! compute times therefore include that wait; its lateness and misses are its own.

use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};

use super::clock::{Clock, MonotonicClock, SleepStrategy};
use super::packet::{self, Packet, MAX_SIZE};
use super::robot::{LinkCounters, Robot, RobotCommand, RobotState};
use super::runner::{Flow, Runner, RunnerConfig, Task, Tick};
use super::scene_robot::SceneRobot;
use super::stats::Timing;
use super::system::{apply, unlock_memory, RealtimeRequest, RealtimeStatus};
use super::watchdog::{Watch, Watchdog};
use crate::error::{check, Error, Result};
use crate::scene::{SceneConfig, Timeline};

/// Send times of the last states, indexed by `seq % RING`: a command answering a state older
/// than this many periods is stale anyway.
const RING: usize = 256;

/// Settings of the simulated robot.
#[derive(Debug, Clone, PartialEq)]
pub struct SimRobotConfig {
    /// The scene (its `dt` is replaced by `1 / rate`).
    pub scene: SceneConfig,
    /// Robot rate (Hz). Typical: 1000.
    pub rate: f64,
    /// Periods without a valid command before the robot holds (>= 1). Typical: 20.
    pub watchdog: u32,
    /// A command answering a state more than this many periods old is stale (dropped), in
    /// `1..=255`. Typical: 10.
    pub max_command_age: u64,
    /// How the robot waits for its next period.
    pub sleep: SleepStrategy,
    /// Real-time settings for the robot's thread.
    pub realtime: RealtimeRequest,
}

impl Default for SimRobotConfig {
    fn default() -> Self {
        Self {
            scene: SceneConfig::default(),
            rate: 1000.0,
            watchdog: 20,
            max_command_age: 10,
            sleep: SleepStrategy::default(),
            realtime: RealtimeRequest::default(),
        }
    }
}

/// What the simulated robot saw.
#[derive(Debug, Clone, PartialEq)]
pub struct SimRobotReport {
    /// Its own loop's timing.
    pub timing: Timing,
    /// Commands received, by fate.
    pub counters: LinkCounters,
    /// Round trip of each accepted command (ns), in arrival order.
    pub round_trip_ns: Vec<u64>,
    /// Periods in which a valid command was applied.
    pub commands_applied: u64,
    /// How often the watchdog tripped.
    pub watchdog_trips: u64,
    /// Periods spent holding (including those before the first command).
    pub held_periods: u64,
    /// What the operating system granted.
    pub realtime: RealtimeStatus,
}

/// A bound, not yet running, simulated robot.
pub struct SimRobotServer {
    socket: UdpSocket,
    config: SimRobotConfig,
}

impl SimRobotServer {
    /// Binds `addr` (port 0: any free port) for `config`, checked.
    pub fn bind(addr: SocketAddr, config: SimRobotConfig) -> Result<Self> {
        RunnerConfig {
            rate: config.rate,
            ..RunnerConfig::default()
        }
        .period_ns()?;
        if config.watchdog == 0 {
            return Err(Error::invalid("watchdog", "an integer >= 1 (periods)", 0));
        }
        if !(1..RING as u64).contains(&config.max_command_age) {
            return Err(Error::invalid(
                "max_command_age",
                format!("an integer in 1..={} (periods)", RING - 1),
                config.max_command_age,
            ));
        }
        config.scene.validate()?;
        let socket = UdpSocket::bind(addr)
            .map_err(|e| Error::invalid("address", "a free local UDP address", e))?;
        socket
            .set_nonblocking(true)
            .map_err(|e| Error::invalid("socket", "a usable UDP socket", e))?;
        Ok(Self { socket, config })
    }

    /// The address it listens on.
    pub fn local_addr(&self) -> Result<SocketAddr> {
        self.socket
            .local_addr()
            .map_err(|e| Error::invalid("socket", "a bound UDP socket", e))
    }

    /// Runs in the calling thread for `duration` seconds of its clock, or until `stop` is set
    /// (checked every period). Building the scene happens here, so the server can be moved to
    /// the thread that runs it.
    pub fn run(self, duration: f64, stop: &AtomicBool) -> Result<SimRobotReport> {
        check::positive("duration", duration)?;
        let runner_config = RunnerConfig {
            rate: self.config.rate,
            sleep: self.config.sleep,
            ..RunnerConfig::default()
        };
        let period_ns = runner_config.period_ns()?;
        let ticks = (duration * 1e9 / period_ns as f64).round() as usize;
        let mut scene = self.config.scene.clone();
        scene.dt = period_ns as f64 * 1e-9;
        scene.capacity = ticks.min(scene.capacity);
        let robot = SceneRobot::new(scene, Timeline::default())?;
        let realtime = apply(&self.config.realtime);
        let mut task = ServerTask {
            hold: RobotCommand::default(),
            current: RobotCommand::default(),
            robot,
            socket: self.socket,
            client: None,
            last_command_seq: None,
            seq: 0,
            sent_at: [(u64::MAX, 0); RING],
            watchdog: Watchdog::new(self.config.watchdog),
            max_age: self.config.max_command_age,
            counters: LinkCounters::default(),
            round_trip_ns: Vec::with_capacity(ticks),
            last_round_trip: 0,
            applied: 0,
            fresh: false,
            guard_ns: match self.config.sleep {
                SleepStrategy::SleepThenSpin { spin_ns } => spin_ns.max(50_000),
                _ => 50_000,
            }
            .min(period_ns / 2),
            stop,
            clock: MonotonicClock::new(),
            buf: [0; MAX_SIZE],
        };
        let mut start = RobotState::default();
        task.robot.read_state(&mut start)?;
        task.hold = RobotCommand::hold(start.x, start.count);
        let mut runner = Runner::new(runner_config, ticks)?;
        let mut clock = task.clock;
        let result = runner.run(&mut clock, ticks, &mut task);
        if self.config.realtime.lock_memory {
            unlock_memory();
        }
        result?;
        Ok(SimRobotReport {
            timing: runner.into_timing(),
            counters: task.counters,
            round_trip_ns: task.round_trip_ns,
            commands_applied: task.applied,
            watchdog_trips: task.watchdog.trips(),
            held_periods: task.watchdog.held_periods(),
            realtime,
        })
    }
}

struct ServerTask<'a> {
    robot: SceneRobot,
    socket: UdpSocket,
    client: Option<SocketAddr>,
    last_command_seq: Option<u64>,
    /// Sequence number of the next state sent.
    seq: u64,
    /// `(seq, send time ns)` of the last states.
    sent_at: [(u64, u64); RING],
    watchdog: Watchdog,
    max_age: u64,
    /// The last valid command, reused while coasting.
    current: RobotCommand,
    /// The last safe state, applied while the watchdog holds.
    hold: RobotCommand,
    counters: LinkCounters,
    round_trip_ns: Vec<u64>,
    last_round_trip: u64,
    applied: u64,
    /// A valid command came since the last period began.
    fresh: bool,
    /// How long before the next release the wait for an answer ends (ns).
    guard_ns: u64,
    stop: &'a AtomicBool,
    /// Shares the runner's epoch (a copy of the same `Instant`).
    clock: MonotonicClock,
    buf: [u8; MAX_SIZE],
}

impl ServerTask<'_> {
    /// Takes one datagram already in `self.buf[..n]`; returns whether it was a valid command.
    fn handle(&mut self, n: usize, from: SocketAddr) -> bool {
        match packet::decode(&self.buf[..n]) {
            Ok(Packet::Hello) => {
                // A (new) controller: its commands start a new sequence.
                self.client = Some(from);
                self.last_command_seq = None;
                false
            }
            Ok(Packet::Command(c)) if Some(from) == self.client => {
                if c.count != self.robot.end_effectors() {
                    // Commands for another robot (another end-effector count).
                    self.counters.malformed += 1;
                    false
                } else if self.last_command_seq.is_some_and(|last| c.seq <= last) {
                    self.counters.out_of_order += 1;
                    false
                } else if c.state_seq >= self.seq || c.state_seq + self.max_age < self.seq {
                    // Answers a state not sent yet, or one too old.
                    self.counters.stale += 1;
                    false
                } else {
                    if self.fresh {
                        // A newer command replaces one not applied yet.
                        self.counters.stale += 1;
                    }
                    let (sent_seq, sent) = self.sent_at[c.state_seq as usize % RING];
                    if sent_seq == c.state_seq {
                        let rt = self.clock.now().saturating_sub(sent);
                        self.last_round_trip = rt;
                        if self.round_trip_ns.len() < self.round_trip_ns.capacity() {
                            self.round_trip_ns.push(rt);
                        }
                    }
                    self.last_command_seq = Some(c.seq);
                    self.current = c;
                    self.counters.accepted += 1;
                    self.fresh = true;
                    true
                }
            }
            // States, or commands from a stranger, have no business here.
            Ok(_) | Err(_) => {
                self.counters.malformed += 1;
                false
            }
        }
    }

    /// Takes every datagram waiting, without blocking.
    fn receive(&mut self) {
        if self.socket.set_nonblocking(true).is_err() {
            self.counters.io_errors += 1;
        }
        loop {
            match self.socket.recv_from(&mut self.buf) {
                Ok((n, from)) => {
                    self.handle(n, from);
                }
                Err(e) if e.kind() == ErrorKind::WouldBlock => return,
                Err(_) => {
                    self.counters.io_errors += 1;
                    return;
                }
            }
        }
    }

    /// Waits until `deadline` (ns) for the command answering state `seq`, so that its round
    /// trip is stamped when it arrives rather than at the next period.
    fn await_answer(&mut self, seq: u64, deadline: u64) {
        while self
            .last_command_seq
            .is_none_or(|_| self.current.state_seq != seq || !self.fresh)
        {
            let now = self.clock.now();
            if now >= deadline {
                return;
            }
            let wait = std::time::Duration::from_nanos(deadline - now);
            if self.socket.set_nonblocking(false).is_err()
                || self.socket.set_read_timeout(Some(wait)).is_err()
            {
                self.counters.io_errors += 1;
                return;
            }
            match self.socket.recv_from(&mut self.buf) {
                Ok((n, from)) => {
                    self.handle(n, from);
                }
                Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => return,
                Err(_) => {
                    self.counters.io_errors += 1;
                    return;
                }
            }
        }
    }
}

impl Task<MonotonicClock> for ServerTask<'_> {
    fn tick(&mut self, tick: &Tick) -> Result<Flow> {
        self.receive();
        let fresh = std::mem::replace(&mut self.fresh, false);
        let was_holding = self.watchdog.holding();
        let command = match self.watchdog.period(fresh) {
            Watch::Fresh => {
                self.applied += 1;
                self.current
            }
            Watch::Coasting => self.current,
            Watch::Holding => {
                if !was_holding {
                    // The silence began now: hold here, at rest.
                    let mut s = RobotState::default();
                    self.robot.read_state(&mut s)?;
                    self.hold = RobotCommand::hold(s.x, s.count);
                }
                self.hold
            }
        };
        self.robot.write_command(&command)?;
        let mut state = RobotState::default();
        self.robot.read_state(&mut state)?;
        state.seq = self.seq;
        state.holding = self.watchdog.holding();
        state.round_trip_ns = self.last_round_trip;
        if let Some(client) = self.client {
            let n = packet::encode_state(&state, &mut self.buf);
            let now = self.clock.now();
            if self.socket.send_to(&self.buf[..n], client).is_err() {
                self.counters.io_errors += 1;
            }
            self.sent_at[self.seq as usize % RING] = (self.seq, now);
            self.seq += 1;
            // The answer is due before the next period; wake for the next release in time.
            let deadline = (tick.release_ns + tick.period_ns).saturating_sub(self.guard_ns);
            self.await_answer(self.seq - 1, deadline);
        } else {
            self.seq += 1;
        }
        Ok(if self.stop.load(Ordering::Relaxed) {
            Flow::Stop
        } else {
            Flow::Continue
        })
    }
}
