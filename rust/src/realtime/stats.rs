//! What a run's timing was, tick by tick, and its summary.
//!
//! Per tick `k` with release time `r_k` (the absolute deadline grid `start + k T`), wake-up `w_k`
//! and end of the tick's work `e_k`:
//!
//! ```text
//! lateness      w_k - r_k                    >= 0, how late the loop woke       (ns)
//! period error  (w_k - w_{k-1}) - T          signed, jitter of the tick spacing (ns)
//! compute       e_k - w_k                    the tick's own work                (ns)
//! missed        e_k > r_k + T                the work ended after the next release
//! ```
//!
//! The conventions are those of ROS 2's rttest (lateness after each deadline, min/max/mean/std,
//! page faults) and ros2_control (periodicity and execution time per cycle).
//! The arrays are allocated once for the run's tick count: recording a tick never allocates.

/// Min, mean, standard deviation and quantiles of one quantity (same unit as the samples).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Distribution {
    /// Smallest sample.
    pub min: f64,
    /// Arithmetic mean.
    pub mean: f64,
    /// Population standard deviation.
    pub std: f64,
    /// Median (nearest rank).
    pub p50: f64,
    /// 99th percentile (nearest rank: the smallest sample with at least 99 % of samples <= it).
    pub p99: f64,
    /// 99.9th percentile (nearest rank).
    pub p999: f64,
    /// Largest sample.
    pub max: f64,
}

impl Distribution {
    /// The distribution of `samples`; all zeros when there are none.
    pub fn of(samples: &[f64]) -> Self {
        if samples.is_empty() {
            return Self::default();
        }
        let n = samples.len() as f64;
        let mean = samples.iter().sum::<f64>() / n;
        let var = samples.iter().map(|s| (s - mean) * (s - mean)).sum::<f64>() / n;
        let mut sorted = samples.to_vec();
        sorted.sort_by(f64::total_cmp);
        let rank = |p: f64| sorted[((p * n).ceil() as usize).clamp(1, sorted.len()) - 1];
        Self {
            min: sorted[0],
            mean,
            std: var.sqrt(),
            p50: rank(0.5),
            p99: rank(0.99),
            p999: rank(0.999),
            max: sorted[sorted.len() - 1],
        }
    }
}

/// The per-tick record of a run, preallocated.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Timing {
    /// Tick period `T` (ns).
    pub period_ns: u64,
    /// Lateness of each tick's wake-up after its release time (ns).
    pub lateness_ns: Vec<u64>,
    /// Spacing of each wake-up from the previous one minus `T` (ns); 0 for the first tick.
    pub period_error_ns: Vec<i64>,
    /// Time the tick's work took (ns).
    pub compute_ns: Vec<u64>,
    /// Release slots passed over without a tick (catch-up by skipping), each a missed deadline.
    pub skipped: u64,
    /// Minor (no disk) and major page faults of the loop's thread during the run.
    pub page_faults: PageFaults,
}

/// Page faults counted by the kernel (`getrusage`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PageFaults {
    /// Served without I/O (first touch of a page, copy on write).
    pub minor: u64,
    /// Needed I/O (swapped or unmapped file pages); any in a control loop is a stall.
    pub major: u64,
}

impl Timing {
    /// Empty arrays with room for `ticks` ticks of period `period_ns`.
    pub fn with_capacity(period_ns: u64, ticks: usize) -> Self {
        Self {
            period_ns,
            lateness_ns: Vec::with_capacity(ticks),
            period_error_ns: Vec::with_capacity(ticks),
            compute_ns: Vec::with_capacity(ticks),
            skipped: 0,
            page_faults: PageFaults::default(),
        }
    }

    /// Empties the arrays, keeping their room.
    pub fn clear(&mut self) {
        self.lateness_ns.clear();
        self.period_error_ns.clear();
        self.compute_ns.clear();
        self.skipped = 0;
        self.page_faults = PageFaults::default();
    }

    /// Number of ticks run.
    pub fn len(&self) -> usize {
        self.lateness_ns.len()
    }

    /// Whether no tick ran.
    pub fn is_empty(&self) -> bool {
        self.lateness_ns.is_empty()
    }

    /// Records one tick; allocates nothing while within the capacity given at construction.
    pub(crate) fn push(&mut self, lateness: u64, period_error: i64, compute: u64) {
        self.lateness_ns.push(lateness);
        self.period_error_ns.push(period_error);
        self.compute_ns.push(compute);
    }

    /// Whether tick `k` ended after its deadline (release + period).
    pub fn missed(&self, k: usize) -> bool {
        self.lateness_ns[k] + self.compute_ns[k] > self.period_ns
    }

    /// The run's summary.
    pub fn summary(&self) -> Summary {
        let us = |v: f64| v * 1e-3;
        let lateness: Vec<f64> = self.lateness_ns.iter().map(|&v| us(v as f64)).collect();
        let compute: Vec<f64> = self.compute_ns.iter().map(|&v| us(v as f64)).collect();
        let period_error: Vec<f64> = self
            .period_error_ns
            .iter()
            .skip(1)
            .map(|&v| us(v as f64))
            .collect();
        let mut late = 0u64;
        let mut run = 0u64;
        let mut longest = 0u64;
        for k in 0..self.len() {
            if self.missed(k) {
                late += 1;
                run += 1;
                longest = longest.max(run);
            } else {
                run = 0;
            }
        }
        let slots = self.len() as u64 + self.skipped;
        Summary {
            ticks: self.len() as u64,
            lateness_us: Distribution::of(&lateness),
            period_error_us: Distribution::of(&period_error),
            compute_us: Distribution::of(&compute),
            missed: late + self.skipped,
            skipped: self.skipped,
            // Skipped slots are missed deadlines too, but where they fell in the run is not
            // recorded: they are not part of the longest run.
            longest_miss_run: longest,
            on_time_share: if slots == 0 {
                1.0
            } else {
                (self.len() as u64 - late) as f64 / slots as f64
            },
            page_faults: self.page_faults,
        }
    }
}

/// A run's timing in numbers (times in microseconds).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Summary {
    /// Ticks run.
    pub ticks: u64,
    /// Lateness of the wake-ups (us).
    pub lateness_us: Distribution,
    /// Period error (us), from the second tick on.
    pub period_error_us: Distribution,
    /// Compute time per tick (us).
    pub compute_us: Distribution,
    /// Missed deadlines: ticks that ended after their deadline plus skipped slots.
    pub missed: u64,
    /// Slots skipped by the catch-up policy.
    pub skipped: u64,
    /// Longest run of consecutive late ticks (a Franka arm aborts at 20).
    pub longest_miss_run: u64,
    /// Share of release slots whose tick ended by its deadline, in [0, 1].
    pub on_time_share: f64,
    /// Page faults of the loop's thread during the run.
    pub page_faults: PageFaults,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_nearest_rank() {
        let samples: Vec<f64> = (1..=1000).map(f64::from).collect();
        let d = Distribution::of(&samples);
        assert_eq!(
            (d.min, d.p50, d.p99, d.p999, d.max),
            (1.0, 500.0, 990.0, 999.0, 1000.0)
        );
        assert_eq!(d.mean, 500.5);
        // Population variance of 1..=n is (n^2 - 1) / 12.
        assert!((d.std - ((1e6 - 1.0) / 12.0f64).sqrt()).abs() < 1e-9);
        let one = Distribution::of(&[3.0]);
        assert_eq!((one.p50, one.p999, one.std), (3.0, 3.0, 0.0));
    }

    #[test]
    fn misses_count_runs_and_skips() {
        let mut t = Timing::with_capacity(1000, 8);
        // compute + lateness: 500 (ok), 1200 (miss), 1001 (miss), 1000 (ok: exactly on time), 2000.
        for (late, compute) in [(0, 500), (200, 1000), (1, 1000), (0, 1000), (1000, 1000)] {
            t.push(late, 0, compute);
        }
        t.skipped = 1;
        let s = t.summary();
        assert_eq!(
            (s.ticks, s.missed, s.skipped, s.longest_miss_run),
            (5, 4, 1, 2)
        );
        assert_eq!(s.on_time_share, 2.0 / 6.0);
    }
}
