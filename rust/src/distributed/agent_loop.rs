//! One agent's run: wait for the neighbours, tick at a fixed rate on the real-time
//! [`Runner`], tell the neighbours how it ended. The whole run is Rust on the caller's thread
//! (the bindings give it a thread of its own, with the GIL released): no Python inside it.
//!
//! ```text
//! wait:  publish own state (WAITING, READY once every neighbour has been heard from within
//!        the staleness limit) every period until every neighbour is READY or running, and not
//!        before start_at; give up after start_timeout (StartTimeout, nothing more is sent)
//! run:   the Runner's absolute deadlines start + k dt; a late loop runs its missed steps back
//!        to back while at most min(REANCHOR_PERIODS dt, staleness_limit / 2) late, later than
//!        that it re-anchors (event "overrun", CatchUp::BurstWithin). Each tick:
//!          1. each neighbour's newest state from the inbox (tried, never waited for); its age
//!             = now - its send time
//!          2. a neighbour older than staleness_limit (or never heard, or STOPPED, or still
//!             WAITING staleness_limit after the start) -> hold (event "hold"); all fresh and
//!             running -> resume ("resume"); held without a break for abort_after -> "abort",
//!             the run ends
//!          3. record the row, step the LocalAgent with the neighbours' positions
//!          4. the new state into the outbox (the publisher sends it, outside the tick)
//! end:   "complete" publishes FINISHED every period until every neighbour has FINISHED or
//!        STOPPED (at most abort_after + staleness_limit), any other outcome STOPPED three
//!        times; event "end"
//! ```
//!
//! Outcomes ([`Outcome`]): complete (the steps ran out, not held, a discrete agent within
//! `goal_tolerance` of its goal), held, aborted, incomplete (off the goal), stopped
//! ([`Shared::stop`]), error (the step failed: the agent holds), start timeout.
//!
//! Safety, as the Python loop states it: a silent neighbour is used at its last position for at
//! most `staleness_limit`; the agent runs at most `1.5 staleness_limit / dt + 2` steps between
//! a neighbour's last message and its own hold, however late the system runs it.
//!
//! Allocation: the constructor allocates every buffer; a tick allocates nothing but the events
//! it raises (a hold, a resume: their lists). Time is read from an injectable [`Clock`] (the
//! schedule) and [`Wall`] (message stamps and ages), so tests run a whole lifecycle on a
//! manual clock.

use std::sync::Arc;
use std::time::{SystemTime, UNIX_EPOCH};

use super::events::{Event, EventKind, Spill, Stale};
use super::guard::{GuardConfig, State, REANCHOR_PERIODS};
use super::inbox::{Inbox, Inject};
use super::records::{Column, Records};
use super::shared::Shared;
use super::wire::{self, Header, FINISHED, HELD, MAX_MESSAGE, READY, STOPPED, WAITING};
use crate::agent::LocalAgent;
use crate::dmp::Shape;
use crate::error::{check, Error, Result};
use crate::realtime::{
    CatchUp, Clock, Flow, Pacing, Runner, RunnerConfig, SleepStrategy, Task, Tick, Timing,
};

/// The wall clock (ns since the Unix epoch): message stamps and ages.
pub trait Wall {
    /// Now (ns since the Unix epoch).
    fn now_ns(&mut self) -> i64;
}

/// The system's wall clock (`CLOCK_REALTIME`).
#[derive(Debug, Clone, Copy, Default)]
pub struct SystemWall;

impl Wall for SystemWall {
    fn now_ns(&mut self) -> i64 {
        match SystemTime::now().duration_since(UNIX_EPOCH) {
            Ok(d) => d.as_nanos() as i64,
            Err(e) => -(e.duration().as_nanos() as i64),
        }
    }
}

impl<F: FnMut() -> i64> Wall for F {
    fn now_ns(&mut self) -> i64 {
        self()
    }
}

/// An agent run's settings (the team file's `distributed` section for this agent).
#[derive(Debug, Clone, PartialEq)]
pub struct AgentSettings {
    /// Control rate (Hz), 1 to 1e6. Typical: 1000.
    pub rate: f64,
    /// Steps of the movement (`round(duration * rate)`).
    pub steps: usize,
    /// This run's tag (in every message).
    pub run_tag: u64,
    /// A neighbour's state older than this makes the agent hold (s), at least one period.
    /// Typical: 0.05.
    pub staleness_limit: f64,
    /// Held this long without a break, the agent aborts (s), > 0. Typical: 1.
    pub abort_after: f64,
    /// How long to wait for every neighbour before giving up (s), > 0. Typical: 10.
    pub start_timeout: f64,
    /// Not to start before this wall time (s since the Unix epoch), to align agents.
    pub start_at: Option<f64>,
    /// A discrete agent farther than this from its goal at the end is incomplete (m, > 0);
    /// `None` for a periodic one. Typical: 0.01.
    pub goal_tolerance: Option<f64>,
    /// Received time stamps may lie this far in the future (s), >= 0. Typical: 0.01.
    pub clock_tolerance: f64,
    /// Received positions beyond this are dropped (m), > 0. Typical: 10.
    pub workspace_bound: f64,
    /// Received velocities beyond this are dropped (m/s), > 0. Typical: 10.
    pub velocity_bound: f64,
    /// Faults injected on the receiving side (tests, benchmarks).
    pub inject: Inject,
    /// How a tick waits for its release.
    pub sleep: SleepStrategy,
}

impl Default for AgentSettings {
    /// The team file's defaults: 1 kHz for 3 s, 50 ms staleness limit.
    fn default() -> Self {
        Self {
            rate: 1000.0,
            steps: 3000,
            run_tag: 0,
            staleness_limit: 0.05,
            abort_after: 1.0,
            start_timeout: 10.0,
            start_at: None,
            goal_tolerance: Some(0.01),
            clock_tolerance: 0.01,
            workspace_bound: 10.0,
            velocity_bound: 10.0,
            inject: Inject::default(),
            sleep: SleepStrategy::default(),
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// The steps ran out, not held, within the goal tolerance.
    Complete,
    /// The steps ran out while holding.
    Held,
    /// Held for `abort_after` without a break.
    Aborted,
    /// The steps ran out, not held, off the goal.
    Incomplete,
    /// Asked to stop.
    Stopped,
    /// The step failed.
    Error(Error),
    /// Not every neighbour was heard from within `start_timeout`.
    StartTimeout {
        /// The neighbours not heard from.
        missing: Vec<usize>,
    },
}

impl Outcome {
    /// Its name (`"complete"`, ..., `"start_timeout"`).
    pub fn name(&self) -> &'static str {
        match self {
            Outcome::Complete => "complete",
            Outcome::Held => "held",
            Outcome::Aborted => "aborted",
            Outcome::Incomplete => "incomplete",
            Outcome::Stopped => "stopped",
            Outcome::Error(_) => "error",
            Outcome::StartTimeout { .. } => "start_timeout",
        }
    }
}

fn ns(seconds: f64) -> u64 {
    (seconds * 1e9).round() as u64
}

/// Nanoseconds in seconds, correctly rounded (1 ms is exactly 0.001).
fn secs(ns: f64) -> f64 {
    ns / 1e9
}

fn age(now_ns: i64, st: &State) -> f64 {
    secs((now_ns as i128 - st.header.t_send_ns as i128) as f64)
}

/// The tick's state and buffers (apart from the runner, so that the runner can drive them).
struct Core<S: Shape> {
    agent: LocalAgent<S>,
    settings: AgentSettings,
    shared: Arc<Shared>,
    neighbours: Vec<usize>,
    period_ns: u64,
    states: Vec<Option<State>>,
    nb: Vec<f64>,
    ages: Vec<f64>,
    seq: Vec<i64>,
    stale: Vec<usize>,
    stale_since: Vec<usize>,
    spill: Spill,
    msg: [u8; MAX_MESSAGE],
    started: u64,
    held_since: Option<u64>,
    end: Option<Outcome>,
}

/// One agent's run (see the module docs).
pub struct AgentLoop<S: Shape> {
    core: Core<S>,
    runner: Runner,
}

impl<S: Shape> AgentLoop<S> {
    /// The run of `agent` (its neighbours are its edges' ends, in slot order) with `settings`.
    ///
    /// Errors: a setting out of range (named), a staleness limit under one period.
    pub fn new(agent: LocalAgent<S>, settings: AgentSettings) -> Result<Self> {
        let runner_config = RunnerConfig {
            rate: settings.rate,
            sleep: settings.sleep,
            catch_up: CatchUp::Burst,
            pacing: Pacing::Host,
        };
        let period_ns = runner_config.period_ns()?;
        let limit = check::positive("staleness_limit", settings.staleness_limit)?;
        if ns(limit) < period_ns {
            return Err(Error::invalid(
                "staleness_limit",
                format!("at least one control period ({} s)", secs(period_ns as f64)),
                limit,
            ));
        }
        check::positive("abort_after", settings.abort_after)?;
        check::positive("start_timeout", settings.start_timeout)?;
        if let Some(t) = settings.start_at {
            check::positive("start_at", t)?;
        }
        if let Some(tol) = settings.goal_tolerance {
            check::positive("goal_tolerance", tol)?;
        }
        let late_ns = (REANCHOR_PERIODS * period_ns).min(ns(0.5 * limit));
        let runner = Runner::new(
            RunnerConfig {
                catch_up: CatchUp::BurstWithin { late_ns },
                ..runner_config
            },
            settings.steps,
        )?;
        let neighbours: Vec<usize> = agent.neighbours().collect();
        let (n, deg) = (agent.n_dims(), neighbours.len());
        let inbox = Inbox::new(
            GuardConfig {
                neighbours: neighbours.clone(),
                n_dims: n,
                run_tag: settings.run_tag,
                dt: 1.0 / settings.rate,
                staleness_limit: limit,
                clock_tolerance: settings.clock_tolerance,
                workspace_bound: settings.workspace_bound,
                velocity_bound: settings.velocity_bound,
            },
            settings.inject,
            2 * (settings.steps + 1000) * deg.max(1),
        )?;
        let shared = Arc::new(Shared::new(inbox, Records::new(settings.steps, n, deg)));
        Ok(Self {
            core: Core {
                agent,
                settings,
                shared,
                neighbours,
                period_ns,
                states: vec![None; deg],
                nb: vec![0.0; deg * n],
                ages: vec![f64::INFINITY; deg],
                seq: vec![-1; deg],
                stale: Vec::with_capacity(deg),
                stale_since: Vec::with_capacity(deg),
                spill: Spill::with_room(16),
                msg: [0; MAX_MESSAGE],
                started: 0,
                held_since: None,
                end: None,
            },
            runner,
        })
    }

    /// The handle the other threads use (inbox, outbox, events, record, stop).
    pub fn shared(&self) -> Arc<Shared> {
        self.core.shared.clone()
    }

    /// The agent (after a run: as the run left it).
    pub fn agent(&self) -> &LocalAgent<S> {
        &self.core.agent
    }

    /// The settings.
    pub fn settings(&self) -> &AgentSettings {
        &self.core.settings
    }

    /// The neighbours in slot order.
    pub fn neighbours(&self) -> &[usize] {
        &self.core.neighbours
    }

    /// The tick timing of the last run (the runner's).
    pub fn timing(&self) -> &Timing {
        self.runner.timing()
    }

    /// Runs the whole lifecycle on `clock` (the schedule) and `wall` (stamps and ages); returns
    /// how it ended. The outbox is closed at the end (the publisher's last [`super::Take`] is
    /// `Closed`) and [`Shared::wait_done`] returns true.
    pub fn run<C: Clock, W: Wall>(&mut self, clock: &mut C, wall: &mut W) -> Outcome {
        let core = &mut self.core;
        let outcome = match core.wait(clock, wall) {
            Err(missing) => {
                core.event(
                    EventKind::StartTimeout {
                        missing: missing.clone(),
                    },
                    wall.now_ns(),
                );
                Outcome::StartTimeout { missing }
            }
            Ok(()) => {
                let now = wall.now_ns();
                core.shared.set_start_wall(secs(now as f64));
                core.event(
                    EventKind::Start {
                        neighbours: core.neighbours.clone(),
                    },
                    now,
                );
                let steps = core.settings.steps;
                let mut ticking = Ticking {
                    core,
                    wall: &mut *wall,
                };
                // The task reports its failures as outcomes: the runner's result is always Ok.
                let _ = self.runner.run(clock, steps, &mut ticking);
                let core = &mut self.core;
                let outcome = core.outcome(wall);
                core.finish(&outcome, clock, wall);
                outcome
            }
        };
        let core = &mut self.core;
        core.spill.flush_all(&core.shared.events);
        core.shared.outbox.close();
        core.shared.mark_done();
        outcome
    }
}

impl<S: Shape> Core<S> {
    fn event(&mut self, kind: EventKind, wall_ns: i64) {
        let e = Event {
            kind,
            t: self.agent.time(),
            wall: secs(wall_ns as f64),
        };
        self.spill.send(&self.shared.events, e);
    }

    /// Copies the visible states if the inbox is free; otherwise keeps the last copy.
    fn snapshot(&mut self, now_ns: i64) {
        match self.shared.inbox.try_lock() {
            Ok(mut inbox) => inbox.visible(now_ns, &mut self.states),
            Err(std::sync::TryLockError::Poisoned(p)) => {
                p.into_inner().visible(now_ns, &mut self.states)
            }
            Err(std::sync::TryLockError::WouldBlock) => self.shared.count_contended(),
        }
    }

    /// Encodes the agent's state with `flags` (HELD added when held) into the message buffer;
    /// its length.
    fn encode(&mut self, flags: u8, wall_ns: i64) -> usize {
        let a = &self.agent;
        let header = Header {
            agent: a.id() as u16,
            flags: flags | if a.is_held() { HELD } else { 0 },
            n: a.n_dims() as u16,
            run: self.settings.run_tag,
            seq: a.steps() as u64,
            t_send_ns: wall_ns,
            t_agent: a.time(),
        };
        // The buffer has room for MAX_DIMS and the agent at most that many DoFs.
        wire::encode_into(&header, a.position(), a.velocity(), &mut self.msg).unwrap_or(0)
    }

    /// Publishes outside the ticks (waiting for the outbox's lock is fine there).
    fn publish(&mut self, flags: u8, wall_ns: i64) {
        let len = self.encode(flags, wall_ns);
        self.shared.outbox.put(&self.msg[..len]);
    }

    fn wait<C: Clock, W: Wall>(
        &mut self,
        clock: &mut C,
        wall: &mut W,
    ) -> std::result::Result<(), Vec<usize>> {
        let deadline = clock.now() + ns(self.settings.start_timeout);
        let limit = self.settings.staleness_limit;
        let mut next = clock.now();
        loop {
            let now = wall.now_ns();
            self.snapshot(now);
            let heard = |st: &Option<State>| st.as_ref().is_some_and(|s| age(now, s) <= limit);
            let ready = self.states.iter().all(heard);
            // READY, or already running; a STOPPED neighbour has left the run and starts nobody.
            let others_ready = self.states.iter().all(|st| {
                st.as_ref().is_some_and(|s| {
                    let f = s.header.flags;
                    f & STOPPED == 0 && (f & READY != 0 || f & WAITING == 0)
                })
            });
            self.publish(WAITING | if ready { READY } else { 0 }, wall.now_ns());
            let at_time = self
                .settings
                .start_at
                .is_none_or(|t| secs(wall.now_ns() as f64) >= t);
            if (ready && others_ready && at_time) || self.shared.stop_requested() {
                return Ok(());
            }
            if clock.now() > deadline {
                return Err(self
                    .states
                    .iter()
                    .zip(&self.neighbours)
                    .filter(|(st, _)| !heard(st))
                    .map(|(_, &j)| j)
                    .collect());
            }
            next += self.period_ns;
            let now = clock.now();
            if next > now {
                clock.sleep_until(next, SleepStrategy::Sleep);
            } else {
                next = now;
            }
        }
    }

    /// The outcome once the steps ran out (or a tick ended the run).
    fn outcome<W: Wall>(&mut self, wall: &mut W) -> Outcome {
        if let Some(o) = self.end.take() {
            return o;
        }
        if self.agent.is_held() {
            return Outcome::Held;
        }
        if let Some(tol) = self.settings.goal_tolerance {
            let off = self
                .agent
                .position()
                .iter()
                .zip(self.agent.goal())
                .map(|(x, g)| (x - g).abs())
                .fold(0.0, f64::max);
            if off > tol {
                self.event(EventKind::ShortOfGoal { distance: off }, wall.now_ns());
                return Outcome::Incomplete;
            }
        }
        Outcome::Complete
    }

    /// Tells the neighbours how the run ended and logs "end".
    fn finish<C: Clock, W: Wall>(&mut self, outcome: &Outcome, clock: &mut C, wall: &mut W) {
        let dt = self.period_ns;
        if *outcome == Outcome::Complete {
            // Keep FINISHED fresh until every neighbour is done: one a few steps behind must not
            // see this agent go stale and hold at its very end.
            let linger_end =
                clock.now() + ns(self.settings.abort_after + self.settings.staleness_limit);
            let mut sent = 0;
            loop {
                self.publish(FINISHED, wall.now_ns());
                sent += 1;
                self.snapshot(wall.now_ns());
                let done = self.states.iter().all(|st| {
                    st.as_ref()
                        .is_some_and(|s| s.header.flags & (FINISHED | STOPPED) != 0)
                });
                if (done && sent >= 3) || clock.now() > linger_end {
                    break;
                }
                let next = clock.now() + dt;
                clock.sleep_until(next, SleepStrategy::Sleep);
            }
        } else {
            for _ in 0..3 {
                self.publish(STOPPED, wall.now_ns());
                let next = clock.now() + dt;
                clock.sleep_until(next, SleepStrategy::Sleep);
            }
        }
        let counts = self.shared.counts();
        self.event(
            EventKind::End {
                outcome: outcome.name(),
                steps: self.agent.steps(),
                held_steps: self.agent.held_steps(),
                received: counts.received,
                dropped: counts.dropped,
                rejected: counts.rejected,
            },
            wall.now_ns(),
        );
    }

    /// Steps 1-2 of a tick: the neighbours' states, their ages, who is stale.
    fn assess(&mut self, now_ns: i64, woke: u64) {
        let n = self.agent.n_dims();
        let limit = self.settings.staleness_limit;
        // A neighbour still WAITING this long after the start will not start with us: hold.
        // Measured from the fixed start, which an overrun does not move (a late loop must not
        // forget how long a neighbour has been waiting and resume with it).
        let waiting_grace = ns(limit).max(self.period_ns);
        self.stale.clear();
        for (s, st) in self.states.iter().enumerate() {
            let Some(st) = st else {
                self.ages[s] = f64::INFINITY;
                self.seq[s] = -1;
                self.stale.push(s);
                continue;
            };
            let f = st.header.flags;
            self.ages[s] = age(now_ns, st);
            self.seq[s] = st.header.seq as i64;
            self.nb[s * n..(s + 1) * n].copy_from_slice(&st.position[..n]);
            let waited = woke.saturating_sub(self.started) > waiting_grace;
            if self.ages[s] > limit || f & STOPPED != 0 || (f & WAITING != 0 && waited) {
                self.stale.push(s);
            }
        }
    }

    /// Step 2's decisions: hold, resume, abort (true: the run ends).
    fn decide(&mut self, now_ns: i64, woke: u64) -> bool {
        if !self.stale.is_empty() && !self.agent.is_held() {
            self.agent.hold();
            self.stale_since.clear();
            self.stale_since.extend_from_slice(&self.stale);
            let stale = self
                .stale
                .iter()
                .map(|&s| {
                    let f = self.states[s].map_or(0, |st| st.header.flags);
                    Stale {
                        neighbour: self.neighbours[s],
                        age: self.ages[s],
                        waiting: f & WAITING != 0,
                        stopped: f & STOPPED != 0,
                    }
                })
                .collect();
            self.event(EventKind::Hold { stale }, now_ns);
            self.held_since = Some(woke);
        } else if self.stale.is_empty() && self.agent.is_held() {
            self.agent.resume();
            self.held_since = None;
            let after = self
                .stale_since
                .iter()
                .map(|&s| self.neighbours[s])
                .collect();
            self.event(EventKind::Resume { after }, now_ns);
        }
        if let Some(since) = self.held_since {
            let held_for = woke.saturating_sub(since);
            if held_for > ns(self.settings.abort_after) {
                let stale = self.stale.iter().map(|&s| self.neighbours[s]).collect();
                self.event(
                    EventKind::Abort {
                        held_for: secs(held_for as f64),
                        stale,
                    },
                    now_ns,
                );
                self.end = Some(Outcome::Aborted);
                return true;
            }
        }
        false
    }
}

/// The runner's task: one tick of the loop.
struct Ticking<'a, S: Shape, W: Wall> {
    core: &'a mut Core<S>,
    wall: &'a mut W,
}

impl<S: Shape, C: Clock, W: Wall> Task<C> for Ticking<'_, S, W> {
    fn tick(&mut self, tick: &Tick) -> Result<Flow> {
        let core = &mut *self.core;
        let start = self.wall.now_ns();
        if tick.index == 0 {
            core.started = tick.release_ns;
        }
        let late = secs(tick.wake_ns.saturating_sub(tick.release_ns) as f64);
        if tick.reanchored {
            core.event(EventKind::Overrun { late }, start);
        }
        if core.shared.stop_requested() {
            core.event(EventKind::Stopped, start);
            core.end = Some(Outcome::Stopped);
            return Ok(Flow::Stop);
        }
        core.spill.flush(&core.shared.events);
        core.snapshot(start);
        core.assess(start, tick.wake_ns);
        if core.decide(start, tick.wake_ns) {
            return Ok(Flow::Stop);
        }
        let r = &core.shared.records;
        let a = &core.agent;
        let held = if a.is_held() { 1.0 } else { 0.0 };
        r.set(Column::T, &[a.time()]);
        r.set(Column::Wall, &[secs(start as f64)]);
        r.set(Column::Lateness, &[late]);
        r.set(Column::Held, &[held]);
        r.set(Column::X, a.position());
        r.set(Column::V, a.velocity());
        r.set(Column::A, a.acceleration());
        r.set(Column::Phase, a.phase());
        r.set(Column::Ages, &core.ages);
        r.set_seq(&core.seq);
        // The team file's dt, 1 / rate: the same bits as the single-process team steps with.
        let dt = 1.0 / core.settings.rate;
        if let Err(err) = core.agent.step(dt, None, &core.nb) {
            core.agent.hold();
            core.event(
                EventKind::Error {
                    error: err.to_string(),
                },
                self.wall.now_ns(),
            );
            core.end = Some(Outcome::Error(err));
            return Ok(Flow::Stop);
        }
        let r = &core.shared.records;
        r.set(Column::Coupling, core.agent.coupling());
        let len = core.encode(0, self.wall.now_ns());
        core.shared.outbox.try_put(&core.msg[..len]);
        let busy = secs(self.wall.now_ns().saturating_sub(start).max(0) as f64);
        let r = &core.shared.records;
        r.set(Column::Busy, &[busy]);
        r.commit();
        core.shared
            .set_tick(tick.index as u64 + 1, core.agent.time());
        Ok(Flow::Continue)
    }
}
