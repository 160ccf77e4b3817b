//! The fixed-rate runner: absolute deadlines on an injectable [`Clock`], a [`SleepStrategy`],
//! a [`CatchUp`] policy for overruns, and a preallocated [`Timing`] record of every tick.
//!
//! Release `k` is at `base + k T` with integer nanoseconds: the schedule never drifts, however
//! long the run (a loop that sleeps `T` after each tick drifts by its own compute time every
//! tick). With [`Pacing::External`] the releases come from outside instead (a robot's state
//! packet, the mode robots with their own clock require) and the task waits for them itself.

use super::clock::{Clock, SleepStrategy};
use super::stats::Timing;
use super::system::page_faults;
use crate::error::{check, Error, Result};

/// What the runner does when a tick ends after the next release time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CatchUp {
    /// Run the late ticks back to back until the schedule is met again: every slot gets its
    /// tick, the grid is kept. Right for a controller whose ticks stand for sample instants.
    Burst,
    /// Skip the slots that have passed and wait for the next one on the grid (each skipped slot
    /// counts as a missed deadline); the grid's phase is kept. Right for a robot that takes the
    /// latest command only. Default.
    #[default]
    Skip,
    /// Restart the grid at the end of the late tick: the next tick runs at once and the later
    /// ones a period apart from it. The phase is lost; nothing is counted as skipped.
    Restart,
    /// [`CatchUp::Burst`] while a tick wakes at most `late_ns` after its release; a tick that
    /// wakes later moves the grid so that its own release is its wake-up ([`Tick::reanchored`]):
    /// it runs at once, the later ones a period apart from it, and the slots it passed over get
    /// no tick. A controller whose ticks stand for sample instants, but that must not race
    /// through a long backlog on data it has not seen: a distributed agent, whose bound is
    /// what its neighbours' sequence checks allow (`crate::distributed`).
    BurstWithin {
        /// The largest lateness (ns) still caught up by bursting. Typical: 50 periods.
        late_ns: u64,
    },
}

impl CatchUp {
    /// Parses `"burst"`, `"skip"` or `"restart"`.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "burst" => Ok(CatchUp::Burst),
            "skip" => Ok(CatchUp::Skip),
            "restart" => Ok(CatchUp::Restart),
            other => Err(Error::invalid(
                "catch_up",
                "one of 'burst', 'skip', 'restart'",
                format!("'{other}'"),
            )),
        }
    }
}

/// Where releases come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Pacing {
    /// The host's clock: release `k` at `start + k T`. Default.
    #[default]
    Host,
    /// The task: [`Task::wait_release`] blocks until the next release (a robot's state packet)
    /// and says when it came. No sleep strategy and no catch-up apply.
    External,
}

/// The runner's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunnerConfig {
    /// Tick rate (Hz), > 0. Typical: 1000 (a 1 kHz robot interface).
    pub rate: f64,
    /// How to wait for a release ([`Pacing::Host`] only).
    pub sleep: SleepStrategy,
    /// What to do after an overrun ([`Pacing::Host`] only).
    pub catch_up: CatchUp,
    /// Where releases come from.
    pub pacing: Pacing,
}

impl Default for RunnerConfig {
    fn default() -> Self {
        Self {
            rate: 1000.0,
            sleep: SleepStrategy::default(),
            catch_up: CatchUp::default(),
            pacing: Pacing::Host,
        }
    }
}

impl RunnerConfig {
    /// The period `T = round(1e9 / rate)` (ns), checked: 1 Hz to 1 MHz.
    pub fn period_ns(&self) -> Result<u64> {
        let rate = check::positive("rate", self.rate)?;
        if !(1.0..=1e6).contains(&rate) {
            return Err(Error::invalid("rate", "a rate in [1, 1e6] Hz", rate));
        }
        Ok((1e9 / rate).round() as u64)
    }
}

/// The tick being run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tick {
    /// 0-based count of ticks run.
    pub index: usize,
    /// Its release time (ns on the runner's clock).
    pub release_ns: u64,
    /// When the loop woke for it (ns).
    pub wake_ns: u64,
    /// The period `T` (ns): the tick's deadline is `release_ns + period_ns`.
    pub period_ns: u64,
    /// Whether this tick moved the grid ([`CatchUp::BurstWithin`]): it woke more than the bound
    /// after `release_ns`, and the next release is `wake_ns + period_ns`.
    pub reanchored: bool,
}

/// Whether the run goes on after a tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// Run the next tick.
    Continue,
    /// End the run after this tick.
    Stop,
}

/// The work of a loop.
pub trait Task<C: Clock> {
    /// One tick's work. An error ends the run with that error.
    fn tick(&mut self, tick: &Tick) -> Result<Flow>;

    /// With [`Pacing::External`]: waits for the next release and returns its time on `clock`
    /// (or, when nothing came within the task's own timeout, the time it gave up).
    fn wait_release(&mut self, clock: &mut C) -> Result<u64> {
        Ok(clock.now())
    }
}

/// A closure as a host-paced [`Task`].
pub struct FnTask<F>(pub F);

impl<C: Clock, F: FnMut(&Tick) -> Result<Flow>> Task<C> for FnTask<F> {
    fn tick(&mut self, tick: &Tick) -> Result<Flow> {
        (self.0)(tick)
    }
}

/// A fixed-rate loop with its timing record (see the module docs).
#[derive(Debug, Clone)]
pub struct Runner {
    config: RunnerConfig,
    period_ns: u64,
    timing: Timing,
}

impl Runner {
    /// A runner of `config` with room for `ticks` ticks: running at most that many allocates
    /// nothing.
    pub fn new(config: RunnerConfig, ticks: usize) -> Result<Self> {
        let period_ns = config.period_ns()?;
        if let SleepStrategy::SleepThenSpin { spin_ns } = config.sleep {
            if spin_ns > period_ns {
                return Err(Error::invalid(
                    "spin",
                    format!("a spin window <= the period ({period_ns} ns)"),
                    format!("{spin_ns} ns"),
                ));
            }
        }
        Ok(Self {
            config,
            period_ns,
            timing: Timing::with_capacity(period_ns, ticks),
        })
    }

    /// The period `T` (ns).
    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// The settings.
    pub fn config(&self) -> &RunnerConfig {
        &self.config
    }

    /// The timing of the last run.
    pub fn timing(&self) -> &Timing {
        &self.timing
    }

    /// The timing of the last run, consuming the runner.
    pub fn into_timing(self) -> Timing {
        self.timing
    }

    /// Runs `task` over `ticks` periods (or until it stops or fails) on `clock`. The first
    /// release is the time of the call; the timing record is replaced. With [`CatchUp::Skip`]
    /// skipped slots count as periods, so a run lasts `ticks T` of the clock however many ticks
    /// were skipped (fewer ticks ran then); otherwise every period gets its tick. On an error the
    /// ticks run so far stay recorded.
    pub fn run<C: Clock>(
        &mut self,
        clock: &mut C,
        ticks: usize,
        task: &mut impl Task<C>,
    ) -> Result<()> {
        self.timing.clear();
        let faults_before = page_faults();
        let result = match self.config.pacing {
            Pacing::Host => self.run_host(clock, ticks, task),
            Pacing::External => self.run_external(clock, ticks, task),
        };
        let faults_after = page_faults();
        self.timing.page_faults.minor = faults_after.minor.saturating_sub(faults_before.minor);
        self.timing.page_faults.major = faults_after.major.saturating_sub(faults_before.major);
        result
    }

    fn run_host<C: Clock>(
        &mut self,
        clock: &mut C,
        ticks: usize,
        task: &mut impl Task<C>,
    ) -> Result<()> {
        let t = self.period_ns;
        let mut base = clock.now();
        let mut slot: u64 = 0;
        let mut previous_wake: Option<u64> = None;
        // Slots of the schedule passed, run or skipped: a run covers `ticks` of them.
        let mut passed: u64 = 0;
        let mut index = 0;
        while passed < ticks as u64 {
            let release = base + slot * t;
            clock.sleep_until(release, self.config.sleep);
            let wake = clock.now();
            let reanchored = match self.config.catch_up {
                CatchUp::BurstWithin { late_ns } if wake.saturating_sub(release) > late_ns => {
                    // `release = base + slot T <= wake`: the new base cannot underflow.
                    base = wake - slot * t;
                    true
                }
                _ => false,
            };
            let tick = Tick {
                index,
                release_ns: release,
                wake_ns: wake,
                period_ns: t,
                reanchored,
            };
            let flow = task.tick(&tick);
            let end = clock.now();
            self.record(release, wake, end, &mut previous_wake);
            if flow? == Flow::Stop {
                break;
            }
            index += 1;
            passed += 1;
            slot += 1;
            let next = base + slot * t;
            if end > next {
                match self.config.catch_up {
                    CatchUp::Burst | CatchUp::BurstWithin { .. } => {}
                    CatchUp::Skip => {
                        // The first slot at or after `end`.
                        let first = (end - base).div_ceil(t);
                        // Never beyond the end of the run.
                        let skip = (first - slot).min(ticks as u64 - passed);
                        self.timing.skipped += skip;
                        passed += skip;
                        slot = first;
                    }
                    CatchUp::Restart => {
                        base = end;
                        slot = 0;
                    }
                }
            }
        }
        Ok(())
    }

    fn run_external<C: Clock>(
        &mut self,
        clock: &mut C,
        ticks: usize,
        task: &mut impl Task<C>,
    ) -> Result<()> {
        let mut previous_wake: Option<u64> = None;
        for index in 0..ticks {
            let release = task.wait_release(clock)?;
            let wake = clock.now().max(release);
            let tick = Tick {
                index,
                release_ns: release,
                wake_ns: wake,
                period_ns: self.period_ns,
                reanchored: false,
            };
            let flow = task.tick(&tick);
            let end = clock.now();
            self.record(release, wake, end, &mut previous_wake);
            if flow? == Flow::Stop {
                break;
            }
        }
        Ok(())
    }

    fn record(&mut self, release: u64, wake: u64, end: u64, previous_wake: &mut Option<u64>) {
        let period_error =
            previous_wake.map_or(0, |p| wake as i64 - p as i64 - self.period_ns as i64);
        *previous_wake = Some(wake);
        self.timing.push(
            wake.saturating_sub(release),
            period_error,
            end.saturating_sub(wake),
        );
    }
}
