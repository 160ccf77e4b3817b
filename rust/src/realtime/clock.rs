//! The time a loop is paced by, injectable: [`MonotonicClock`] for real runs, [`ManualClock`]
//! for tests of the runner's logic that must not sleep and must give the same numbers every run.
//!
//! Times are integer nanoseconds since the clock's own epoch: integer deadlines `start + k T`
//! never drift and never round, whatever the run's length (`u64` ns lasts 584 years).

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How a loop waits for its next release time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SleepStrategy {
    /// Sleep in the kernel until the release time. Cheapest; the wake-up is as late as the
    /// scheduler makes it (tens of microseconds on a quiet Linux box, milliseconds under load).
    Sleep,
    /// Sleep until `spin_ns` before the release time, then spin on the clock. Burns up to
    /// `spin_ns` of CPU per tick to hide the scheduler's wake-up delay; typical 50 000-200 000 ns
    /// (50-200 us).
    SleepThenSpin {
        /// The spin window before each release (ns).
        spin_ns: u64,
    },
    /// Spin the whole wait (a dedicated core only).
    Spin,
}

impl Default for SleepStrategy {
    /// Sleep, then spin the last 100 us.
    fn default() -> Self {
        SleepStrategy::SleepThenSpin { spin_ns: 100_000 }
    }
}

/// A monotonic time source that can wait.
pub trait Clock {
    /// Time now (ns since the clock's epoch), never decreasing.
    fn now(&mut self) -> u64;
    /// Returns at or after `deadline` (ns since the epoch), waiting as `strategy` says; returns
    /// at once when the deadline has passed.
    fn sleep_until(&mut self, deadline: u64, strategy: SleepStrategy);
}

/// The operating system's monotonic clock (`std::time::Instant`, `CLOCK_MONOTONIC` on Linux),
/// with its epoch at construction.
#[derive(Debug, Clone, Copy)]
pub struct MonotonicClock {
    epoch: Instant,
}

impl MonotonicClock {
    /// A clock whose epoch is now.
    pub fn new() -> Self {
        Self {
            epoch: Instant::now(),
        }
    }
}

impl Default for MonotonicClock {
    fn default() -> Self {
        Self::new()
    }
}

impl Clock for MonotonicClock {
    fn now(&mut self) -> u64 {
        // u64 ns overflows after 584 years of uptime.
        self.epoch.elapsed().as_nanos() as u64
    }

    fn sleep_until(&mut self, deadline: u64, strategy: SleepStrategy) {
        let spin = match strategy {
            SleepStrategy::Sleep => 0,
            SleepStrategy::SleepThenSpin { spin_ns } => spin_ns,
            SleepStrategy::Spin => u64::MAX,
        };
        let now = self.now();
        let wake = deadline.saturating_sub(spin);
        if wake > now {
            std::thread::sleep(Duration::from_nanos(wake - now));
        }
        while self.now() < deadline {
            std::hint::spin_loop();
        }
    }
}

/// A simulated clock for deterministic tests: time moves only when the test moves it
/// ([`ManualTime::advance`], e.g. inside a tick to stand for compute time) or when the loop
/// sleeps (the sleep ends exactly at the deadline, plus the next scripted wake-up delay).
#[derive(Debug, Clone, Default)]
pub struct ManualClock {
    time: ManualTime,
    /// Extra delay of successive wake-ups (ns), cycled; empty: every wake-up is exact.
    wake_delays: Vec<u64>,
    wakes: usize,
}

/// A handle on a [`ManualClock`]'s time, shared with the code under test.
#[derive(Debug, Clone, Default)]
pub struct ManualTime(Arc<AtomicU64>);

impl ManualTime {
    /// Time now (ns).
    pub fn now(&self) -> u64 {
        self.0.load(Ordering::SeqCst)
    }
    /// Moves time forward by `ns`.
    pub fn advance(&self, ns: u64) {
        self.0.fetch_add(ns, Ordering::SeqCst);
    }
}

impl ManualClock {
    /// A clock at time 0 whose sleeps end exactly at their deadlines.
    pub fn new() -> Self {
        Self::default()
    }

    /// A clock whose `k`-th wait is `wake_delays[k % len]` ns late (scheduler jitter, scripted);
    /// waits for a passed deadline return at once and do not count.
    pub fn with_wake_delays(wake_delays: Vec<u64>) -> Self {
        Self {
            wake_delays,
            ..Self::default()
        }
    }

    /// The shared handle on this clock's time.
    pub fn time(&self) -> ManualTime {
        self.time.clone()
    }
}

impl Clock for ManualClock {
    fn now(&mut self) -> u64 {
        self.time.now()
    }

    fn sleep_until(&mut self, deadline: u64, _strategy: SleepStrategy) {
        let now = self.time.now();
        // Only a real wait wakes up late; a passed deadline returns at once.
        if deadline > now {
            let delay = if self.wake_delays.is_empty() {
                0
            } else {
                self.wake_delays[self.wakes % self.wake_delays.len()]
            };
            self.wakes += 1;
            self.time.0.store(deadline + delay, Ordering::SeqCst);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monotonic_sleep_never_returns_early() {
        let mut c = MonotonicClock::new();
        for strategy in [
            SleepStrategy::Sleep,
            SleepStrategy::default(),
            SleepStrategy::Spin,
        ] {
            let deadline = c.now() + 200_000;
            c.sleep_until(deadline, strategy);
            assert!(c.now() >= deadline);
        }
    }

    #[test]
    fn manual_sleep_lands_on_the_deadline_plus_the_scripted_delay() {
        let mut c = ManualClock::with_wake_delays(vec![5, 7]);
        c.sleep_until(100, SleepStrategy::Sleep);
        assert_eq!(c.now(), 105);
        c.sleep_until(200, SleepStrategy::Sleep);
        assert_eq!(c.now(), 207);
        // A deadline in the past returns at once, without a delay.
        c.time().advance(1000);
        c.sleep_until(300, SleepStrategy::Sleep);
        assert_eq!(c.now(), 1207);
    }
}
