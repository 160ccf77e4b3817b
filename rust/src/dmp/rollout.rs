//! The record of a rollout: flat row-major `(T, n)` arrays, ready to hand to numpy.

use crate::error::{Error, Result};

/// The most values (f64, all arrays of a record together) one rollout may record: 2^28, 2 GiB.
/// A record is allocated up front, so a mistyped step count must be an error rather than an
/// allocation that aborts the process or a run of hours; longer runs are several rollouts (or
/// `rollout_into` on a buffer the caller owns).
pub const MAX_RECORD_VALUES: usize = 1 << 28;

/// Checks that a record of `n_steps + 1` rows of `per_row` values stays within
/// [`MAX_RECORD_VALUES`] and returns the number of rows.
pub fn check_record_size(n_steps: usize, per_row: usize) -> Result<usize> {
    let rows = n_steps.checked_add(1);
    match rows.and_then(|r| r.checked_mul(per_row)) {
        Some(total) if total <= MAX_RECORD_VALUES => Ok(n_steps + 1),
        _ => Err(Error::invalid(
            "n_steps",
            format!(
                "a rollout of at most {MAX_RECORD_VALUES} recorded values (MAX_RECORD_VALUES, 2 GiB; {per_row} per step here), or several rollouts"
            ),
            format!("{n_steps} steps"),
        )),
    }
}

/// The most steps between recorded rows: far beyond any useful thinning (a row every 10^9 steps
/// is one row per 11.6 days at 1 kHz), small enough that no row count can overflow.
pub const MAX_RECORD_EVERY: usize = 1 << 30;

/// Checks `record_every` (record the current state, then every `record_every`-th step, and the
/// last step) and returns it.
pub fn check_record_every(record_every: usize) -> Result<usize> {
    if (1..=MAX_RECORD_EVERY).contains(&record_every) {
        Ok(record_every)
    } else {
        Err(Error::invalid(
            "record_every",
            format!("an integer in 1..={MAX_RECORD_EVERY} (steps between recorded rows)"),
            record_every,
        ))
    }
}

/// Rows a rollout of `n_steps` records with a row every `record_every` steps: the current state,
/// the states after steps `record_every`, `2 record_every`, ..., and the state after the last
/// step when it is not one of those (`n_steps + 1` rows for `record_every = 1`).
/// Saturates at `usize::MAX` (a count no record size check lets through).
pub fn recorded_rows(n_steps: usize, record_every: usize) -> usize {
    let every = record_every.max(1);
    (n_steps / every)
        .saturating_add(1)
        .saturating_add(usize::from(n_steps % every != 0))
}

/// Whether the state after step `step` (1-based) of `n_steps` is recorded.
#[inline]
pub fn is_recorded(step: usize, n_steps: usize, record_every: usize) -> bool {
    step % record_every == 0 || step == n_steps
}

/// [`check_record_size`] for a rollout recording every `record_every`-th step: checks both and
/// returns the number of rows.
pub fn check_recording(n_steps: usize, record_every: usize, per_row: usize) -> Result<usize> {
    let every = check_record_every(record_every)?;
    let rows = recorded_rows(n_steps, every);
    match rows.checked_mul(per_row) {
        Some(total) if total <= MAX_RECORD_VALUES => Ok(rows),
        _ => Err(Error::invalid(
            "n_steps",
            format!(
                "a rollout of at most {MAX_RECORD_VALUES} recorded values (MAX_RECORD_VALUES, 2 GiB; {per_row} per recorded row here), a larger record_every, or several rollouts"
            ),
            format!("{n_steps} steps recording every {every}"),
        )),
    }
}

/// Samples of a rollout, `len()` rows of `n_dims` columns each.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rollout {
    /// Columns per row.
    pub n_dims: usize,
    /// Time (s) of each row, `T` entries.
    pub t: Vec<f64>,
    /// Positions (m), `T x n`.
    pub x: Vec<f64>,
    /// Velocities (m/s), `T x n`.
    pub v: Vec<f64>,
    /// Accelerations (m/s^2), `T x n`.
    pub a: Vec<f64>,
    /// Phases (`s` or `phi`), `T x n`.
    pub phase: Vec<f64>,
}

impl Rollout {
    /// An empty record with room for `rows` rows.
    pub fn with_capacity(n_dims: usize, rows: usize) -> Self {
        Rollout {
            n_dims,
            t: Vec::with_capacity(rows),
            x: Vec::with_capacity(rows * n_dims),
            v: Vec::with_capacity(rows * n_dims),
            a: Vec::with_capacity(rows * n_dims),
            phase: Vec::with_capacity(rows * n_dims),
        }
    }

    /// Appends one row.
    pub fn push(&mut self, t: f64, x: &[f64], v: &[f64], a: &[f64], phase: &[f64]) {
        self.t.push(t);
        self.x.extend_from_slice(x);
        self.v.extend_from_slice(v);
        self.a.extend_from_slice(a);
        self.phase.extend_from_slice(phase);
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when no row was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}
