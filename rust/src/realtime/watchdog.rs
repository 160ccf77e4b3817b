//! A watchdog counting periods without valid input: after `limit` consecutive periods with none
//! it trips, and its owner holds its last safe state until valid input comes again. Both ends of
//! a robot link keep one (the robot for commands, the controller for states).

/// The watchdog of one input stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Watchdog {
    limit: u32,
    silent: u32,
    trips: u64,
    held_periods: u64,
}

/// What the owner does this period.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Watch {
    /// Valid input came: use it.
    Fresh,
    /// None came, fewer than `limit` periods in a row: keep the last input.
    Coasting,
    /// None came for `limit` periods or more: hold the last safe state.
    Holding,
}

impl Watchdog {
    /// A watchdog tripping after `limit >= 1` periods without valid input. It starts tripped:
    /// nothing has come yet. Typical: 20 periods (a Franka arm's abort threshold).
    pub fn new(limit: u32) -> Self {
        let limit = limit.max(1);
        Self {
            limit,
            silent: limit,
            trips: 0,
            held_periods: 0,
        }
    }

    /// Ends one period, with or without valid input in it.
    pub fn period(&mut self, valid: bool) -> Watch {
        if valid {
            self.silent = 0;
            return Watch::Fresh;
        }
        self.silent = self.silent.saturating_add(1);
        if self.silent == self.limit {
            self.trips += 1;
        }
        if self.silent >= self.limit {
            self.held_periods += 1;
            Watch::Holding
        } else {
            Watch::Coasting
        }
    }

    /// Whether it is tripped now.
    pub fn holding(&self) -> bool {
        self.silent >= self.limit
    }

    /// How often it tripped (an input that went silent for `limit` periods).
    pub fn trips(&self) -> u64 {
        self.trips
    }

    /// Periods spent holding.
    pub fn held_periods(&self) -> u64 {
        self.held_periods
    }

    /// The limit (periods).
    pub fn limit(&self) -> u32 {
        self.limit
    }
}
