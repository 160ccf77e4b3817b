//! Bounds and checks: what the core accepts as an argument and what a state may hold.
//!
//! Two kinds of check, both against the one state bound [`MAX_STATE`]:
//!
//! - at an entry point, each argument (the functions below, named after what they require), so
//!   that a bad value is an [`Error::InvalidArgument`] naming it before anything is stepped;
//! - after a step, the state and its outputs ([`divergence`]), the one check DMPs, teams and
//!   local agents share, so that a run that blows up stops with an [`Error::Divergence`] naming
//!   the step, the agent and the quantity.
//!
//! Each argument check returns the value (or `()`) on success so calls chain. This module
//! depends on [`crate::error`] only; the integrators, DMPs and formations build on it.

use crate::error::{Error, Result};

/// The bound every DMP and team state entry must stay within: positions and scaled velocities
/// `z` in m, phases in rad (discrete phases stay in [0, 1]). 1e12 m is far beyond any workspace
/// (and a periodic phase at 1 rad/s reaches it after 30 000 years), yet far below where f64
/// arithmetic on the state overflows. A step that leaves it (or produces a non-finite value)
/// stops with [`Error::Divergence`]; inputs that would put the state outside it (starts, goals,
/// measured positions, phases) are rejected as invalid arguments.
pub const MAX_STATE: f64 = 1e12;

/// The most entries of a dense matrix (rigidity matrix, Jacobians, regression designs) this crate
/// builds: 2^27 values, 1 GiB of f64, e.g. a 3000 x 3000 rigidity matrix of 1000 agents in 3-D is
/// 9e6. A bound so that a mistyped size is an error, not an allocation that aborts the process.
pub const MAX_DENSE_ENTRIES: usize = 1 << 27;

/// Index of the first entry of `y` that is non-finite or beyond [`MAX_STATE`]: one comparison per
/// value (`!(|v| <= MAX)` is also true for NaN).
#[inline]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // deliberately true for NaN: that is the point
pub(crate) fn first_out_of_bounds(y: &[f64]) -> Option<usize> {
    y.iter().position(|v| !(v.abs() <= MAX_STATE))
}

/// The first sign of a divergence after a step: the state `y = [x | z | phase]` (three blocks as
/// long as `vel`) within [`MAX_STATE`], then the outputs finite (velocities `v`, accelerations
/// `a`, coupling `c`; empty for a single DMP), since huge gains can overflow them while the state
/// is still bounded. One comparison per value. Returns the block's name, the index within it and
/// the value.
pub(crate) fn first_divergence(
    y: &[f64],
    vel: &[f64],
    acc: &[f64],
    c: &[f64],
) -> Option<(&'static str, usize, f64)> {
    let len = vel.len();
    let finite = |name: &'static str, v: &[f64]| {
        let m = v.iter().position(|x| !x.is_finite())?;
        Some((name, m, v[m]))
    };
    first_out_of_bounds(y)
        .map(|idx| (["x", "z", "phase"][idx / len], idx % len, y[idx]))
        .or_else(|| finite("v", vel))
        .or_else(|| finite("a", acc))
        .or_else(|| finite("c", c))
}

/// The divergence check of a DMP, a team and a local agent after step `step`: the first entry
/// [`first_divergence`] finds, as an [`Error::Divergence`] naming the agent and the DoF. The
/// blocks hold `n_dims` values per agent, agent-major; `first_agent` is the index of the first
/// agent they hold (0 for a team or a single DMP, its id for a local agent).
pub(crate) fn divergence(
    step: usize,
    n_dims: usize,
    first_agent: usize,
    y: &[f64],
    vel: &[f64],
    acc: &[f64],
    c: &[f64],
) -> Result<()> {
    match first_divergence(y, vel, acc, c) {
        None => Ok(()),
        Some((what, m, value)) => Err(Error::Divergence {
            step,
            agent: first_agent + m / n_dims,
            what: format!("{what}[{}]", m % n_dims),
            value,
        }),
    }
}

/// `value` is finite and strictly positive (time constants, dt, masses, frequencies).
pub fn positive(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid(name, "a finite value > 0", value))
    }
}

/// The range a time constant (`tau`, s) or its inverse, a rate (`Omega`, rad/s or 1/s), may
/// take: 1 us to about 11.6 days. Outside it the products a step forms (`z / tau`, `dt / tau`)
/// underflow or overflow f64 long before any movement is represented: `tau = 5e-324` made
/// every velocity NaN.
pub const TIME_CONSTANT_RANGE: (f64, f64) = (1e-6, 1e6);

/// The range a mass may take (kg): 1 mg to 1000 t. A rigid-body mass of 1e-300 kg with no
/// damping accelerated to 1.6e291 m/s in one run; the range keeps `force / mass` in f64.
pub const MASS_RANGE: (f64, f64) = (1e-6, 1e6);

/// The range a positive gain (alpha, beta, kappa, eta, the feedback gains, edge gains; in
/// their own units) may take: beyond it the Jacobian's entries (products of gains) overflow or
/// lose every digit, and the equilibria's eigenvalues came back NaN and were labelled marginal.
/// Gains that may be switched off take 0 or a value up to the upper bound ([`gain`]).
pub const GAIN_RANGE: (f64, f64) = (1e-9, 1e9);

/// The range of the canonical system's decay `gamma` (eq 4, dimensionless): the phase at
/// `t = tau`, `exp(-gamma)`, must stay a positive normal f64 (`gamma = 1e300` made it 0).
pub const DECAY_RANGE: (f64, f64) = (1e-9, 700.0);

/// `value` is finite and > 0 (the plain message of [`positive`] otherwise), and within
/// `range = (lo, hi)` inclusive, in `unit`; a value outside names the range.
pub fn in_range(name: &str, value: f64, range: (f64, f64), unit: &str) -> Result<f64> {
    positive(name, value)?;
    let (lo, hi) = range;
    if (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(Error::invalid(
            name,
            format!(
                "a value in [{lo:e}, {hi:e}]{}{unit}",
                if unit.is_empty() { "" } else { " " }
            ),
            crate::error::Readable(value),
        ))
    }
}

/// A time constant in s within [`TIME_CONSTANT_RANGE`].
pub fn time_constant(name: &str, value: f64) -> Result<f64> {
    in_range(name, value, TIME_CONSTANT_RANGE, "s")
}

/// A rate (an angular frequency in rad/s, or 1/s) within [`TIME_CONSTANT_RANGE`].
pub fn rate(name: &str, value: f64) -> Result<f64> {
    in_range(name, value, TIME_CONSTANT_RANGE, "rad/s")
}

/// A mass in kg within [`MASS_RANGE`].
pub fn mass(name: &str, value: f64) -> Result<f64> {
    in_range(name, value, MASS_RANGE, "kg")
}

/// `value` is finite and within [`MAX_STATE`] (inputs that are not state, such as an LWPR
/// model's input and target, but that must stay where f64 arithmetic on them is exact enough).
pub fn bounded(name: &str, value: f64) -> Result<f64> {
    finite(name, value)?;
    if value.abs() <= MAX_STATE {
        Ok(value)
    } else {
        Err(Error::invalid(
            name,
            format!("a value with |v| <= {MAX_STATE:e} (MAX_STATE)"),
            crate::error::Readable(value),
        ))
    }
}

/// A gain that may be switched off: finite, >= 0 and at most the upper end of [`GAIN_RANGE`].
pub fn gain(name: &str, value: f64) -> Result<f64> {
    non_negative(name, value)?;
    let hi = GAIN_RANGE.1;
    if value <= hi {
        Ok(value)
    } else {
        Err(Error::invalid(
            name,
            format!("a value in [0, {hi:e}] (GAIN_RANGE)"),
            crate::error::Readable(value),
        ))
    }
}

/// A positive gain within [`GAIN_RANGE`] (alpha, beta, edge gains).
pub fn positive_gain(name: &str, value: f64) -> Result<f64> {
    in_range(name, value, GAIN_RANGE, "")
}

/// The canonical decay `gamma` within [`DECAY_RANGE`].
pub fn decay(name: &str, value: f64) -> Result<f64> {
    in_range(name, value, DECAY_RANGE, "")
}

/// `value` is finite and >= 0.
pub fn non_negative(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid(name, "a finite value >= 0", value))
    }
}

/// `value` is finite.
pub fn finite(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::invalid(name, "a finite value", value))
    }
}

/// Every entry of `values` is finite; the message names the first bad index.
pub fn all_finite(name: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Error::invalid(
            format!("{name}[{i}]"),
            "a finite value",
            values[i],
        )),
    }
}

/// `values.len() == len`.
pub fn len(name: &str, values: &[f64], len: usize) -> Result<()> {
    if values.len() == len {
        Ok(())
    } else {
        Err(Error::invalid(
            name,
            format!("length {len}"),
            format!("length {}", values.len()),
        ))
    }
}

/// Length `len` and all finite.
pub fn vector(name: &str, values: &[f64], len: usize) -> Result<()> {
    self::len(name, values, len)?;
    all_finite(name, values)
}

/// Every entry is finite and within the state bound [`MAX_STATE`]; the message names the first
/// bad index (non-finite values get the plain "a finite value").
pub fn all_bounded(name: &str, values: &[f64]) -> Result<()> {
    all_finite(name, values)?;
    match values.iter().position(|v| v.abs() > MAX_STATE) {
        None => Ok(()),
        Some(i) => Err(Error::invalid(
            format!("{name}[{i}]"),
            format!("a value with |v| <= {MAX_STATE:e} (MAX_STATE)"),
            values[i],
        )),
    }
}

/// Length `len` and every entry a [`gain`] (per-DoF gains such as kappa and eta); the message
/// names the first bad index.
pub fn gains(name: &str, values: &[f64], len: usize) -> Result<()> {
    self::len(name, values, len)?;
    for (i, &g) in values.iter().enumerate() {
        gain(&format!("{name}[{i}]"), g)?;
    }
    Ok(())
}

/// Length `len`, all finite and within [`MAX_STATE`]: anything that enters a DMP or team state
/// (starts, goals, measured positions, phases).
pub fn state_vector(name: &str, values: &[f64], len: usize) -> Result<()> {
    self::len(name, values, len)?;
    all_bounded(name, values)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(x: [f64; 2], z: [f64; 2], ph: [f64; 2]) -> Vec<f64> {
        [x, z, ph].concat()
    }

    #[test]
    fn a_bounded_finite_state_with_finite_outputs_has_no_divergence() {
        let y = state([1.0, -MAX_STATE], [0.0, 2.0], [1.0, 0.5]);
        assert_eq!(
            divergence(7, 2, 0, &y, &[0.0; 2], &[1e300; 2], &[0.0; 2]),
            Ok(())
        );
    }

    #[test]
    fn the_state_is_checked_before_the_outputs_and_each_block_is_named() {
        let vel = [f64::NAN, 0.0];
        for (idx, name) in [(1, "x[1]"), (2, "z[0]"), (5, "phase[1]")] {
            let mut y = state([0.0; 2], [0.0; 2], [0.0; 2]);
            y[idx] = 2.0 * MAX_STATE;
            let err = divergence(3, 2, 0, &y, &vel, &[0.0; 2], &[]).unwrap_err();
            assert_eq!(
                err,
                Error::Divergence {
                    step: 3,
                    agent: 0,
                    what: name.into(),
                    value: 2.0 * MAX_STATE
                }
            );
        }
    }

    #[test]
    fn outputs_are_checked_in_the_order_velocity_acceleration_coupling() {
        let y = state([0.0; 2], [0.0; 2], [0.0; 2]);
        let inf = f64::INFINITY;
        let case = |vel: [f64; 2], acc: [f64; 2], c: [f64; 2]| match divergence(
            1, 1, 4, &y, &vel, &acc, &c,
        )
        .unwrap_err()
        {
            Error::Divergence { agent, what, .. } => (agent, what),
            other => panic!("{other:?}"),
        };
        // One DoF per agent here: index 1 is the second agent, 4 + 1.
        assert_eq!(case([0.0, inf], [inf; 2], [inf; 2]), (5, "v[0]".into()));
        assert_eq!(case([0.0; 2], [inf, 0.0], [inf; 2]), (4, "a[0]".into()));
        assert_eq!(case([0.0; 2], [0.0; 2], [0.0, -inf]), (5, "c[0]".into()));
    }

    #[test]
    fn nan_is_out_of_bounds_as_is_anything_beyond_max_state() {
        assert_eq!(first_out_of_bounds(&[0.0, MAX_STATE, -MAX_STATE]), None);
        assert_eq!(first_out_of_bounds(&[0.0, f64::NAN]), Some(1));
        assert_eq!(
            first_out_of_bounds(&[MAX_STATE * (1.0 + 1e-15), 0.0]),
            Some(0)
        );
    }

    #[test]
    fn physical_parameters_outside_their_stated_range_are_refused() {
        assert_eq!(time_constant("tau", 1e-6), Ok(1e-6));
        assert_eq!(
            time_constant("tau", 5e-324).unwrap_err().to_string(),
            "tau: expected a value in [1e-6, 1e6] s, got 5e-324"
        );
        // Non-positive and non-finite values keep the plain message of `positive`.
        assert_eq!(
            time_constant("tau", 0.0).unwrap_err().to_string(),
            "tau: expected a finite value > 0, got 0"
        );
        assert!(mass("m", 1e-300).is_err() && mass("m", 1e6).is_ok());
        assert!(in_range("kappa", 1e300, GAIN_RANGE, "").is_err());
        assert_eq!(bounded("x", -MAX_STATE), Ok(-MAX_STATE));
        assert!(bounded("x", 1e155).is_err() && bounded("x", f64::NAN).is_err());
    }

    /// Regression (issue 15): alpha, beta, kappa, eta, the feedback and edge gains took any
    /// finite value (1e300 was accepted and overflowed in the first step), and gamma = 1e300
    /// was reported as `s_min ... got 0`.
    #[test]
    fn gains_and_the_decay_are_bounded_and_named() {
        assert_eq!(gain("kappa", 0.0), Ok(0.0));
        assert_eq!(gain("kappa", 1e9), Ok(1e9));
        assert_eq!(
            gain("kappa", 1e300).unwrap_err().to_string(),
            "kappa: expected a value in [0, 1e9] (GAIN_RANGE), got 1e300"
        );
        assert_eq!(
            gain("eta", -1.0).unwrap_err().to_string(),
            "eta: expected a finite value >= 0, got -1"
        );
        assert!(positive_gain("alpha", 0.0).is_err() && positive_gain("alpha", 1e9).is_ok());
        assert!(positive_gain("beta", 2e9).is_err());
        assert_eq!(
            decay("gamma", 1e300).unwrap_err().to_string(),
            "gamma: expected a value in [1e-9, 7e2], got 1e300"
        );
        assert!(decay("gamma", 700.0).is_ok() && (-700.0f64).exp() > f64::MIN_POSITIVE);
    }
}
