//! The cooperative controller against a robot in real time: per tick, read the robot's state,
//! hand the planner's desired state for now to the robot, then advance the planner by one
//! period with the measured positions (the order of [`crate::scene::Experiment`], so against the
//! in-process scene the loop reproduces the offline closed loop bit for bit).
//!
//! The controller's watchdog: when no new state has come for `watchdog` ticks it stops advancing
//! the planner and commands the last measured position at rest (its last safe state) until
//! states come again; records and [`LoopReport`] show it.

use super::clock::Clock;
use super::robot::{check_count, LinkCounters, Points, Robot, RobotCommand, RobotState};
use super::runner::{Flow, Pacing, Runner, RunnerConfig, Task, Tick};
use super::stats::Timing;
use super::system::{apply, unlock_memory, RealtimeRequest, RealtimeStatus};
use super::watchdog::{Watch, Watchdog};
use crate::error::{check, Error, Result};
use crate::scene::DesiredSource;
use crate::team::CouplingSource;

/// Settings of a real-time loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopConfig {
    /// Rate, sleep strategy, catch-up and pacing ([`Pacing::External`]: ticked by the robot's
    /// states, waiting at most one period for each).
    pub runner: RunnerConfig,
    /// Ticks without a new state before the controller holds (>= 1). Typical: 20.
    pub watchdog: u32,
    /// Where the planner's coupling comes from (see [`crate::scene::Experiment::set_coupling`]).
    pub coupling: CouplingSource,
    /// Real-time settings for the loop's thread.
    pub realtime: RealtimeRequest,
}

impl Default for LoopConfig {
    fn default() -> Self {
        Self {
            runner: RunnerConfig::default(),
            watchdog: 20,
            coupling: CouplingSource::Measured,
            realtime: RealtimeRequest::default(),
        }
    }
}

/// What each tick saw and sent, preallocated: `T` rows of the robot's N end-effectors,
/// flattened `[t][k][axis]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LoopRecords {
    /// The robot's time stamp of the state used (s), `(T,)`.
    pub time: Vec<f64>,
    /// End-effectors N per row.
    pub end_effectors: usize,
    /// Measured positions (m), `(T, N, 3)`.
    pub x: Vec<f64>,
    /// Commanded (desired) positions (m), `(T, N, 3)`.
    pub xd: Vec<f64>,
    /// Whether the tick had a new state, `(T,)`.
    pub fresh: Vec<bool>,
    /// Whether the controller's watchdog held, `(T,)`.
    pub holding: Vec<bool>,
    /// Whether the robot reported holding (its command watchdog), `(T,)`.
    pub robot_holding: Vec<bool>,
    /// The robot's last measured round trip (ns) when the state came, `(T,)`; 0 in-process.
    pub round_trip_ns: Vec<u64>,
}

impl LoopRecords {
    fn with_capacity(ticks: usize, end_effectors: usize) -> Self {
        let rows = ticks * 3 * end_effectors;
        Self {
            time: Vec::with_capacity(ticks),
            end_effectors,
            x: Vec::with_capacity(rows),
            xd: Vec::with_capacity(rows),
            fresh: Vec::with_capacity(ticks),
            holding: Vec::with_capacity(ticks),
            robot_holding: Vec::with_capacity(ticks),
            round_trip_ns: Vec::with_capacity(ticks),
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether no tick was recorded.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }
}

/// The outcome of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopReport {
    /// Timing of every tick.
    pub timing: Timing,
    /// What every tick saw and sent.
    pub records: LoopRecords,
    /// The robot link's packet counters.
    pub counters: LinkCounters,
    /// How often the controller's watchdog tripped.
    pub watchdog_trips: u64,
    /// Ticks it held.
    pub held_periods: u64,
    /// What the operating system granted.
    pub realtime: RealtimeStatus,
}

struct LoopTask<'a, S: DesiredSource, R: Robot> {
    source: &'a mut S,
    robot: &'a mut R,
    state: RobotState,
    /// The first state's positions: the axes the planner does not drive stay there.
    start: Option<Points>,
    measured: Vec<f64>,
    /// End-effectors (the planner's agents).
    count: usize,
    /// The planner's dims.
    n: usize,
    dt: f64,
    coupling: CouplingSource,
    watchdog: Watchdog,
    hold: RobotCommand,
    seq: u64,
    timeout_ns: u64,
    records: LoopRecords,
}

impl<S: DesiredSource, R: Robot> LoopTask<'_, S, R> {
    fn desired(&self, start: &Points) -> RobotCommand {
        let n = self.n;
        let (xs, vs, accs) = (
            self.source.positions(),
            self.source.velocities(),
            self.source.accelerations(),
        );
        let mut c = RobotCommand::hold(*start, self.count);
        for k in 0..self.count {
            c.x[k][..n].copy_from_slice(&xs[k * n..(k + 1) * n]);
            c.v[k][..n].copy_from_slice(&vs[k * n..(k + 1) * n]);
            c.a[k][..n].copy_from_slice(&accs[k * n..(k + 1) * n]);
        }
        c
    }
}

impl<C: Clock, S: DesiredSource, R: Robot> Task<C> for LoopTask<'_, S, R> {
    fn wait_release(&mut self, clock: &mut C) -> Result<u64> {
        self.robot.wait_state(self.timeout_ns)?;
        Ok(clock.now())
    }

    fn tick(&mut self, _tick: &Tick) -> Result<Flow> {
        let fresh = self.robot.read_state(&mut self.state)?;
        if fresh && self.start.is_none() {
            self.start = Some(self.state.x);
        }
        let was_holding = self.watchdog.holding();
        let watch = self.watchdog.period(fresh);
        let mut command = match (watch, self.start) {
            (Watch::Fresh | Watch::Coasting, Some(start)) => Some(self.desired(&start)),
            (Watch::Holding, Some(_)) => {
                if !was_holding {
                    self.hold = RobotCommand::hold(self.state.x, self.count);
                }
                Some(self.hold)
            }
            // Nothing measured yet: nothing safe to command.
            (_, None) => None,
        };
        if let Some(c) = &mut command {
            self.seq += 1;
            c.seq = self.seq;
            c.state_seq = self.state.seq;
            self.robot.write_command(c)?;
            if watch != Watch::Holding {
                let n = self.n;
                for k in 0..self.count {
                    self.measured[k * n..(k + 1) * n].copy_from_slice(&self.state.x[k][..n]);
                }
                let measured = match self.coupling {
                    CouplingSource::Measured => Some(self.measured.as_slice()),
                    CouplingSource::Planned => None,
                };
                self.source.step(self.dt, measured)?;
            }
        }
        let r = &mut self.records;
        let count = self.count;
        r.time.push(self.state.time);
        r.x.extend(self.state.x[..count].iter().flatten());
        match &command {
            Some(c) => r.xd.extend(c.x[..count].iter().flatten()),
            None => r.xd.extend(self.state.x[..count].iter().flatten()),
        }
        r.fresh.push(fresh);
        r.holding.push(watch == Watch::Holding);
        r.robot_holding.push(self.state.holding);
        r.round_trip_ns
            .push(if fresh { self.state.round_trip_ns } else { 0 });
        Ok(Flow::Continue)
    }
}

/// Runs `source` against `robot` for `ticks` ticks on `clock` (see the module docs). The
/// planner must have one agent per end-effector of the robot (a single DMP for one, a team of N
/// for N), of 1-3 dims; it advances by the period `1 / rate` per tick. Allocates once before the
/// first tick, never inside the loop (beyond what the robot itself does: rapier allocates a
/// little per step).
pub fn run_loop<S: DesiredSource, R: Robot, C: Clock>(
    source: &mut S,
    robot: &mut R,
    clock: &mut C,
    config: &LoopConfig,
    ticks: usize,
) -> Result<LoopReport> {
    let count = check_count("robot", robot.end_effectors())?;
    if source.agents() != count {
        return Err(Error::invalid(
            "team",
            format!("{count} agents, one per end-effector of the robot"),
            format!("{} agents", source.agents()),
        ));
    }
    let n = source.dims();
    if !(1..=3).contains(&n) {
        return Err(Error::invalid("team", "1, 2 or 3 dims", n));
    }
    if config.watchdog == 0 {
        return Err(Error::invalid("watchdog", "an integer >= 1 (ticks)", 0));
    }
    let mut runner = Runner::new(config.runner, ticks)?;
    let period_ns = runner.period_ns();
    let dt = check::positive("rate", config.runner.rate).map(|_| period_ns as f64 * 1e-9)?;
    let mut task = LoopTask {
        source,
        robot,
        state: RobotState::default(),
        start: None,
        measured: vec![0.0; count * n],
        count,
        n,
        dt,
        coupling: config.coupling,
        watchdog: Watchdog::new(config.watchdog),
        hold: RobotCommand::default(),
        seq: 0,
        timeout_ns: match config.runner.pacing {
            Pacing::Host => 0,
            Pacing::External => period_ns,
        },
        records: LoopRecords::with_capacity(ticks, count),
    };
    let realtime = apply(&config.realtime);
    let result = runner.run(clock, ticks, &mut task);
    if config.realtime.lock_memory {
        unlock_memory();
    }
    result?;
    Ok(LoopReport {
        timing: runner.into_timing(),
        counters: task.robot.counters(),
        watchdog_trips: task.watchdog.trips(),
        held_periods: task.watchdog.held_periods(),
        records: task.records,
        realtime,
    })
}
