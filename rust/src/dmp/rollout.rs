//! The record of a rollout: flat row-major `(T, n)` arrays, ready to hand to numpy.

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
