//! The run's record, one row per step, written by the loop and read while it runs (the partial
//! record flushed every second) without a lock.
//!
//! Room for every row is allocated at construction; a row is written in place and then
//! published by one release store of the row count, so a reader that loads the count (acquire)
//! sees every row below it complete, and rows below the count are never written again. Values
//! are stored as the bits of `f64` (or `i64`) in atomics: no unsafe code, no allocation per row.

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

/// A column of the record (its width per row in brackets).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Column {
    /// The agent's DMP time at the start of the step (s) \[1\].
    T,
    /// Wall clock of the tick (s since the Unix epoch) \[1\].
    Wall,
    /// The tick's wake-up minus its release (s) \[1\].
    Lateness,
    /// Wake-up to the outgoing state written (s) \[1\].
    Busy,
    /// Whether the agent held (1.0 or 0.0) \[1\].
    Held,
    /// Position at the start of the step (m) \[n\].
    X,
    /// Commanded velocity (m/s) \[n\].
    V,
    /// Acceleration (m/s^2) \[n\].
    A,
    /// Phase \[n\].
    Phase,
    /// The coupling the step used \[n\].
    Coupling,
    /// Age of each neighbour's state the step used (s; infinite: never heard) \[deg\].
    Ages,
    /// Its sequence number (-1: never heard), stored as i64 \[deg\].
    Seq,
}

/// Rows of `5 + 5 n + 2 deg` values (see [`Column`]).
#[derive(Debug)]
pub struct Records {
    n: usize,
    deg: usize,
    width: usize,
    capacity: usize,
    values: Box<[AtomicU64]>,
    rows: AtomicUsize,
}

/// The record read out: one vector per column, rows first.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RecordArrays {
    /// Rows.
    pub rows: usize,
    /// See [`Column::T`].
    pub t: Vec<f64>,
    /// See [`Column::Wall`].
    pub wall: Vec<f64>,
    /// See [`Column::Lateness`].
    pub lateness: Vec<f64>,
    /// See [`Column::Busy`].
    pub busy: Vec<f64>,
    /// See [`Column::Held`].
    pub held: Vec<bool>,
    /// See [`Column::X`], `(rows, n)`.
    pub x: Vec<f64>,
    /// See [`Column::V`], `(rows, n)`.
    pub v: Vec<f64>,
    /// See [`Column::A`], `(rows, n)`.
    pub a: Vec<f64>,
    /// See [`Column::Phase`], `(rows, n)`.
    pub phase: Vec<f64>,
    /// See [`Column::Coupling`], `(rows, n)`.
    pub coupling: Vec<f64>,
    /// See [`Column::Ages`], `(rows, deg)`.
    pub ages: Vec<f64>,
    /// See [`Column::Seq`], `(rows, deg)`.
    pub seq: Vec<i64>,
}

impl Records {
    /// Room for `capacity` rows of an agent with `n` DoFs and `deg` neighbours.
    pub fn new(capacity: usize, n: usize, deg: usize) -> Self {
        let width = 5 + 5 * n + 2 * deg;
        Self {
            n,
            deg,
            width,
            capacity,
            values: (0..capacity * width).map(|_| AtomicU64::new(0)).collect(),
            rows: AtomicUsize::new(0),
        }
    }

    /// Rows published so far.
    pub fn rows(&self) -> usize {
        self.rows.load(Ordering::Acquire)
    }

    /// Room in rows.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    fn span(&self, c: Column) -> (usize, usize) {
        let n = self.n;
        let at = match c {
            Column::T => return (0, 1),
            Column::Wall => return (1, 1),
            Column::Lateness => return (2, 1),
            Column::Busy => return (3, 1),
            Column::Held => return (4, 1),
            Column::X => 5,
            Column::V => 5 + n,
            Column::A => 5 + 2 * n,
            Column::Phase => 5 + 3 * n,
            Column::Coupling => 5 + 4 * n,
            Column::Ages => return (5 + 5 * n, self.deg),
            Column::Seq => return (5 + 5 * n + self.deg, self.deg),
        };
        (at, n)
    }

    /// Writes `values` into column `c` of the next row (not yet published). Only the loop
    /// writes; a full record ignores the write. Extra values are ignored, missing ones left.
    pub fn set(&self, c: Column, values: &[f64]) {
        let row = self.rows.load(Ordering::Relaxed);
        if row >= self.capacity {
            return;
        }
        let (at, len) = self.span(c);
        let base = row * self.width + at;
        for (slot, v) in self.values[base..base + len].iter().zip(values) {
            slot.store(v.to_bits(), Ordering::Relaxed);
        }
    }

    /// Writes the sequence numbers of the next row ([`Column::Seq`]).
    pub fn set_seq(&self, seq: &[i64]) {
        let row = self.rows.load(Ordering::Relaxed);
        if row >= self.capacity {
            return;
        }
        let (at, len) = self.span(Column::Seq);
        let base = row * self.width + at;
        for (slot, v) in self.values[base..base + len].iter().zip(seq) {
            slot.store(*v as u64, Ordering::Relaxed);
        }
    }

    /// Publishes the next row; false (and nothing published) when the record is full.
    pub fn commit(&self) -> bool {
        let row = self.rows.load(Ordering::Relaxed);
        if row >= self.capacity {
            return false;
        }
        self.rows.store(row + 1, Ordering::Release);
        true
    }

    /// Copies out the published rows (from any thread, while the loop writes more).
    pub fn read(&self) -> RecordArrays {
        let rows = self.rows();
        let get = |k: usize| f64::from_bits(self.values[k].load(Ordering::Relaxed));
        let column = |c: Column| -> Vec<f64> {
            let (at, len) = self.span(c);
            (0..rows)
                .flat_map(|r| (0..len).map(move |j| r * self.width + at + j))
                .map(get)
                .collect()
        };
        let (seq_at, deg) = self.span(Column::Seq);
        RecordArrays {
            rows,
            t: column(Column::T),
            wall: column(Column::Wall),
            lateness: column(Column::Lateness),
            busy: column(Column::Busy),
            held: column(Column::Held).iter().map(|&h| h != 0.0).collect(),
            x: column(Column::X),
            v: column(Column::V),
            a: column(Column::A),
            phase: column(Column::Phase),
            coupling: column(Column::Coupling),
            ages: column(Column::Ages),
            seq: (0..rows)
                .flat_map(|r| (0..deg).map(move |j| r * self.width + seq_at + j))
                .map(|k| self.values[k].load(Ordering::Relaxed) as i64)
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_appear_only_when_committed_and_keep_their_columns_apart() {
        let r = Records::new(2, 2, 1);
        r.set(Column::T, &[0.5]);
        r.set(Column::X, &[1.0, 2.0]);
        r.set(Column::Coupling, &[3.0, 4.0]);
        r.set(Column::Held, &[1.0]);
        r.set(Column::Ages, &[f64::INFINITY]);
        r.set_seq(&[-1]);
        assert_eq!(r.read().rows, 0);
        assert!(r.commit());
        r.set(Column::X, &[5.0, 6.0]);
        let a = r.read();
        assert_eq!((a.rows, a.t[0], a.held[0]), (1, 0.5, true));
        assert_eq!(
            (a.x.clone(), a.coupling, a.seq),
            (vec![1.0, 2.0], vec![3.0, 4.0], vec![-1])
        );
        assert!(a.ages[0].is_infinite());
        assert!(r.commit());
        assert!(!r.commit());
        assert_eq!(r.read().x, [1.0, 2.0, 5.0, 6.0]);
    }
}
