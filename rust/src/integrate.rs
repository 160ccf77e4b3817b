//! Fixed-step integration shared by the DMPs, the team and any other first-order system.
//!
//! Two schemes, both with a fixed step so that runs are reproducible bit for bit:
//!
//! - [`Scheme::SemiImplicitEuler`] (the default): the non-position part of the state (velocities,
//!   phases) is advanced first with the derivative at the current state, then the positions with
//!   the derivative re-evaluated at the updated velocities. First order, one full derivative
//!   evaluation per step, and the scheme real-time DMP loops have used at 1 kHz since Ijspeert's
//!   implementations; stable for the stiff paper preset at dt = 1 ms.
//! - [`Scheme::Rk4`]: classical fourth-order Runge-Kutta, four evaluations per step. At dt = 1 ms it
//!   matches a 10 us reference to about 1e-9 of the movement's range.
//!
//! A step of `dt` may be split into `substeps` equal sub-steps.

use crate::check;
use crate::error::{Error, Result};

/// The state bound, defined with the checks against it ([`crate::check`]).
pub use crate::check::MAX_STATE;

/// The most sub-steps per step: a bound so that a mistyped count is an error, not a hang
/// (a 1 kHz loop with 1000 sub-steps integrates at 1 MHz already).
pub const MAX_SUBSTEPS: usize = 1000;

/// Fixed-step integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Scheme {
    /// Semi-implicit (symplectic) Euler, first order. Default.
    #[default]
    SemiImplicitEuler,
    /// Classical Runge-Kutta, fourth order.
    Rk4,
}

impl Scheme {
    /// Parses `"euler"` / `"semi_implicit_euler"` and `"rk4"`.
    pub fn from_name(name: &str) -> Result<Scheme> {
        match name {
            "euler" | "semi_implicit_euler" => Ok(Scheme::SemiImplicitEuler),
            "rk4" => Ok(Scheme::Rk4),
            other => Err(Error::invalid(
                "scheme",
                "one of 'euler', 'rk4'",
                format!("'{other}'"),
            )),
        }
    }

    /// Canonical name, the inverse of [`Scheme::from_name`].
    pub fn name(self) -> &'static str {
        match self {
            Scheme::SemiImplicitEuler => "euler",
            Scheme::Rk4 => "rk4",
        }
    }
}

/// A first-order system `y' = F(y)` whose state is laid out as `[positions | rest]`.
///
/// Inputs that are held over a step (a measured position, a coupling term from measurements)
/// belong to the implementor; anything computed from `y` must be computed inside
/// [`OdeSystem::derivative`] so that RK4 stages see it.
pub(crate) trait OdeSystem {
    /// Number of leading state entries that are positions (advanced last by semi-implicit Euler).
    fn n_positions(&self) -> usize;
    /// Writes `F(y)` into `dy` (same length as `y`).
    fn derivative(&mut self, y: &[f64], dy: &mut [f64]);
    /// Writes only the position part of `F(y)` into `dpos` (length [`OdeSystem::n_positions`]).
    /// Must agree with [`OdeSystem::derivative`]; it exists because it is much cheaper.
    fn position_derivative(&mut self, y: &[f64], dpos: &mut [f64]);
}

/// Integrator settings: scheme and sub-steps per step.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepConfig {
    /// Integration scheme.
    pub scheme: Scheme,
    /// Equal sub-steps per call of `step(dt)` (>= 1; 1 by default).
    pub substeps: usize,
}

impl Default for StepConfig {
    fn default() -> Self {
        StepConfig {
            scheme: Scheme::SemiImplicitEuler,
            substeps: 1,
        }
    }
}

impl StepConfig {
    /// Checks `1 <= substeps <= MAX_SUBSTEPS`.
    pub fn validate(&self) -> Result<()> {
        if self.substeps == 0 {
            return Err(Error::invalid("substeps", "an integer >= 1", 0));
        }
        if self.substeps > MAX_SUBSTEPS {
            return Err(Error::invalid(
                "substeps",
                format!("an integer <= {MAX_SUBSTEPS} (MAX_SUBSTEPS)"),
                self.substeps,
            ));
        }
        Ok(())
    }
}

/// Preallocated work buffers for one state size; stepping never allocates.
#[derive(Debug, Clone)]
pub(crate) struct Integrator {
    config: StepConfig,
    len: usize,
    // k1..k4 and a stage state, each `len` long, in one allocation.
    work: Vec<f64>,
}

impl Integrator {
    /// Buffers for a state of `len` entries.
    pub fn new(config: StepConfig, len: usize) -> Result<Self> {
        config.validate()?;
        Ok(Integrator {
            config,
            len,
            work: vec![0.0; 5 * len],
        })
    }

    /// Changes the settings (no reallocation).
    pub fn set_config(&mut self, config: StepConfig) -> Result<()> {
        config.validate()?;
        self.config = config;
        Ok(())
    }

    /// Advances `y` by `dt` (already validated > 0 by the caller) in `substeps` sub-steps.
    pub fn step<S: OdeSystem>(&mut self, sys: &mut S, y: &mut [f64], dt: f64) {
        debug_assert_eq!(y.len(), self.len);
        let h = dt / self.config.substeps as f64;
        for _ in 0..self.config.substeps {
            match self.config.scheme {
                Scheme::SemiImplicitEuler => self.euler(sys, y, h),
                Scheme::Rk4 => self.rk4(sys, y, h),
            }
        }
    }

    fn euler<S: OdeSystem>(&mut self, sys: &mut S, y: &mut [f64], h: f64) {
        let np = sys.n_positions();
        let k = &mut self.work[..self.len];
        sys.derivative(y, k);
        for i in np..y.len() {
            y[i] += h * k[i];
        }
        sys.position_derivative(y, &mut k[..np]);
        for i in 0..np {
            y[i] += h * k[i];
        }
    }

    fn rk4<S: OdeSystem>(&mut self, sys: &mut S, y: &mut [f64], h: f64) {
        let n = self.len;
        let (k1, rest) = self.work.split_at_mut(n);
        let (k2, rest) = rest.split_at_mut(n);
        let (k3, rest) = rest.split_at_mut(n);
        let (k4, stage) = rest.split_at_mut(n);
        sys.derivative(y, k1);
        for i in 0..n {
            stage[i] = y[i] + 0.5 * h * k1[i];
        }
        sys.derivative(stage, k2);
        for i in 0..n {
            stage[i] = y[i] + 0.5 * h * k2[i];
        }
        sys.derivative(stage, k3);
        for i in 0..n {
            stage[i] = y[i] + h * k3[i];
        }
        sys.derivative(stage, k4);
        for i in 0..n {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}

/// Validates a step size: finite and > 0 (seconds).
pub(crate) fn check_dt(dt: f64) -> Result<f64> {
    check::positive("dt", dt)
}

/// Time kept as `base + count * dt` while `dt` stays the same, so that a run at a fixed step reads
/// exact multiples of it (t = 2.5 after 2500 steps of 1 ms, not 2.4999999999998357 as a running
/// sum would give); a change of `dt` starts a new base at the current time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Clock {
    base: f64,
    count: u64,
    dt: f64,
}

impl Default for Clock {
    fn default() -> Self {
        Clock {
            base: 0.0,
            count: 0,
            dt: f64::NAN,
        }
    }
}

impl Clock {
    /// A clock reading `time`.
    pub fn at(time: f64) -> Self {
        Clock {
            base: time,
            ..Clock::default()
        }
    }

    /// Advances by one step of `dt`.
    #[inline]
    pub fn tick(&mut self, dt: f64) {
        if dt != self.dt {
            self.base = self.time();
            self.count = 0;
            self.dt = dt;
        }
        self.count += 1;
    }

    /// The current time (s).
    #[inline]
    pub fn time(&self) -> f64 {
        if self.count == 0 {
            self.base
        } else {
            self.base + self.count as f64 * self.dt
        }
    }
}

// Live state for saving (io)
impl Clock {
    /// `(base, count, dt)`: what the clock reads and how it goes on (`dt` is NaN before the first
    /// tick). A saved object keeps all three, so its next readings are the same bits.
    pub(crate) fn parts(&self) -> (f64, u64, f64) {
        (self.base, self.count, self.dt)
    }

    /// The clock of [`Clock::parts`].
    pub(crate) fn from_parts(base: f64, count: u64, dt: f64) -> Self {
        Clock { base, count, dt }
    }
}
