//! Many independent rollouts in one call, spread over threads: a parameter sweep of M teams (or
//! single DMPs), each with its own parameters, start, goal and gains.
//!
//! Each item is rolled out from its current state exactly as its own `rollout_into` would roll it
//! out, and is left at its end state, as a loop of `rollout` calls would leave it.
//!
//! ## Determinism
//!
//! The items are split into `threads` contiguous blocks whose sizes differ by at most one (block
//! `w` of `W` holds `M / W` items, one more for the first `M % W` blocks). The calling thread
//! rolls out the first block, one scoped thread each of the others, every block in input order.
//! Items share nothing (no buffer, no lock; only a progress counter that no item reads), so
//! each record is bit for bit the record
//! of that item rolled out alone, whatever the thread count (tested for 1, 2, 3 and 7 threads
//! with M not a multiple of them).
//!
//! ## Failures
//!
//! - Whole-call errors (a bad `dt`, `threads`, step counts or a batch recording more than
//!   [`MAX_RECORD_VALUES`]) are returned before any item runs; every item is left untouched.
//! - Otherwise every item is rolled out whatever happens to the others, and the result holds one
//!   [`Outcome`] per item in input order: its record, or a [`Failure`] with the item's index, the
//!   error (e.g. [`Error::Divergence`]) and the rows recorded up to it. A failure never stops or
//!   changes another item, so the other records are still returned, identical to a run without
//!   the failing item.
//! - A panic inside one item (a bug: the core does not panic on user input) is caught on that
//!   item's thread and reported as its [`Error::Internal`]; the other items finish. The threads
//!   share no lock, so nothing can be poisoned. A worker thread the OS refuses to start leaves its
//!   block to the calling thread (same records, only slower).

use crate::dmp::{check_record_every, recorded_rows, Dmp, Rollout, Shape, MAX_RECORD_VALUES};
use crate::error::{Error, Result};
use crate::integrate::check_dt;
use crate::team::{Team, TeamRollout};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;

/// The most worker threads one call may use (a typo such as `threads = 1_000_000` is an error,
/// not a million OS threads).
pub const MAX_THREADS: usize = 1024;

/// Something that can be rolled out on its own: a [`Team`], a [`Dmp`], or a user type (a test
/// double, a wrapper of several kinds, as the Python bindings use).
pub trait Rollable: Send {
    /// What one rollout records.
    type Record: Send + Default;

    /// Values recorded per row (for the size check before anything runs).
    fn record_width(&self) -> usize;

    /// An empty record with room for `rows` rows.
    fn empty_record(&self, rows: usize) -> Self::Record;

    /// Runs `n_steps` steps of `dt` (s) from the current state, appending the current state, the
    /// state after every `record_every`-th step and after the last step to `out`
    /// ([`crate::dmp::recorded_rows`]; every row for 1)
    /// one first) to `out`; on an error `out` keeps the rows up to it.
    fn rollout_into(
        &mut self,
        dt: f64,
        n_steps: usize,
        record_every: usize,
        out: &mut Self::Record,
    ) -> Result<()>;

    /// [`Rollable::rollout_into`] that stops with [`Error::Interrupted`] once `stop` is set,
    /// checked at least every [`STOP_CHECK_STEPS`] steps; the rows before the stop stay in
    /// `out`. Without a stop the same bits as `rollout_into`. The default checks once, before
    /// the whole rollout (a user type that cannot be split); [`Team`] and [`Dmp`] check in the
    /// rollout.
    fn rollout_into_until(
        &mut self,
        dt: f64,
        n_steps: usize,
        record_every: usize,
        out: &mut Self::Record,
        stop: &AtomicBool,
    ) -> Result<()> {
        if stop.load(Ordering::Relaxed) {
            return Err(Error::Interrupted { steps_done: 0 });
        }
        self.rollout_into(dt, n_steps, record_every, out)
    }
}

/// Steps between two looks at the stop flag of [`Rollable::rollout_into_until`]: 256 steps of
/// a 2-robot team take about 0.1 ms, of a 300-agent team about 0.1 s.
pub const STOP_CHECK_STEPS: usize = 256;

/// `start` then `span(done, n)` over chunks of [`STOP_CHECK_STEPS`] steps, looking at `stop`
/// before each: the chunked rollout of [`Team`] and [`Dmp`] (their spans give the bits of one
/// call, which the bindings' Ctrl-C chunking relies on too).
fn chunked_until<T: ?Sized, O>(
    item: &mut T,
    out: &mut O,
    n_steps: usize,
    stop: &AtomicBool,
    start: impl FnOnce(&mut T, &mut O) -> Result<()>,
    mut span: impl FnMut(&mut T, &mut O, usize, usize) -> Result<()>,
) -> Result<()> {
    start(item, out)?;
    let mut done = 0;
    while done < n_steps {
        if stop.load(Ordering::Relaxed) {
            return Err(Error::Interrupted { steps_done: done });
        }
        let n = (n_steps - done).min(STOP_CHECK_STEPS);
        span(item, out, done, n)?;
        done += n;
    }
    Ok(())
}

impl<S: Shape> Rollable for Team<S> {
    type Record = TeamRollout;

    fn record_width(&self) -> usize {
        Team::record_width(self)
    }

    fn empty_record(&self, rows: usize) -> TeamRollout {
        TeamRollout::with_capacity(self.n_agents(), self.n_dims(), rows)
    }

    fn rollout_into(
        &mut self,
        dt: f64,
        n_steps: usize,
        record_every: usize,
        out: &mut TeamRollout,
    ) -> Result<()> {
        Team::rollout_into_every(self, dt, n_steps, record_every, out)
    }

    fn rollout_into_until(
        &mut self,
        dt: f64,
        n_steps: usize,
        record_every: usize,
        out: &mut TeamRollout,
        stop: &AtomicBool,
    ) -> Result<()> {
        chunked_until(
            self,
            out,
            n_steps,
            stop,
            |t, o| t.rollout_start(dt, record_every, o),
            |t, o, done, n| t.rollout_span(dt, done, n, n_steps, record_every, None, o),
        )
    }
}

impl<S: Shape> Rollable for Dmp<S> {
    type Record = Rollout;

    fn record_width(&self) -> usize {
        Dmp::record_width(self)
    }

    fn empty_record(&self, rows: usize) -> Rollout {
        Rollout::with_capacity(self.n_dims(), rows)
    }

    fn rollout_into(
        &mut self,
        dt: f64,
        n_steps: usize,
        record_every: usize,
        out: &mut Rollout,
    ) -> Result<()> {
        Dmp::rollout_into_every(self, dt, n_steps, record_every, out)
    }

    fn rollout_into_until(
        &mut self,
        dt: f64,
        n_steps: usize,
        record_every: usize,
        out: &mut Rollout,
        stop: &AtomicBool,
    ) -> Result<()> {
        chunked_until(
            self,
            out,
            n_steps,
            stop,
            |d, o| d.rollout_start(dt, record_every, o),
            |d, o, done, n| d.rollout_span(dt, done, n, n_steps, record_every, o),
        )
    }
}

impl<R: Rollable + ?Sized> Rollable for &mut R {
    type Record = R::Record;

    fn record_width(&self) -> usize {
        (**self).record_width()
    }

    fn empty_record(&self, rows: usize) -> R::Record {
        (**self).empty_record(rows)
    }

    fn rollout_into(
        &mut self,
        dt: f64,
        n_steps: usize,
        record_every: usize,
        out: &mut R::Record,
    ) -> Result<()> {
        (**self).rollout_into(dt, n_steps, record_every, out)
    }

    fn rollout_into_until(
        &mut self,
        dt: f64,
        n_steps: usize,
        record_every: usize,
        out: &mut R::Record,
        stop: &AtomicBool,
    ) -> Result<()> {
        (**self).rollout_into_until(dt, n_steps, record_every, out, stop)
    }
}

/// One item that failed: its index in the batch, the error and the rows recorded before it.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure<Rec> {
    /// Index of the item in the batch (0-based).
    pub index: usize,
    /// What went wrong, as the item's own rollout would have reported it.
    pub error: Error,
    /// The rows recorded up to the last finite state (empty after a panic at the start).
    pub record: Rec,
}

/// The result of one item: its record, or how it failed.
pub type Outcome<Rec> = std::result::Result<Rec, Failure<Rec>>;

/// Rolls out every item for `n_steps` steps of `dt` (s) over `threads` threads (`None`: all
/// cores, [`std::thread::available_parallelism`]). Returns one [`Outcome`] per item, in input
/// order; see the module docs for determinism and failures.
pub fn rollout_many<R: Rollable>(
    items: &mut [R],
    dt: f64,
    n_steps: usize,
    threads: Option<usize>,
) -> Result<Vec<Outcome<R::Record>>> {
    let steps = vec![n_steps; items.len()];
    rollout_each(items, dt, &steps, 1, threads)
}

/// Like [`rollout_many`] with a step count per item (`n_steps[i]` for `items[i]`), e.g. each
/// item's own movement duration, recording a row every `record_every` steps
/// ([`Rollable::rollout_into`]; 1 records every row, as [`rollout_many`] does).
pub fn rollout_each<R: Rollable>(
    items: &mut [R],
    dt: f64,
    n_steps: &[usize],
    record_every: usize,
    threads: Option<usize>,
) -> Result<Vec<Outcome<R::Record>>> {
    rollout_each_counted(
        items,
        dt,
        n_steps,
        record_every,
        threads,
        &AtomicUsize::new(0),
    )
}

/// Like [`rollout_each`], adding 1 to `done` as each item finishes (whatever its outcome), so
/// that another thread can report progress. The counter is written, never read, by the
/// workers (a relaxed increment after an item's record is complete): records are unchanged.
pub fn rollout_each_counted<R: Rollable>(
    items: &mut [R],
    dt: f64,
    n_steps: &[usize],
    record_every: usize,
    threads: Option<usize>,
    done: &AtomicUsize,
) -> Result<Vec<Outcome<R::Record>>> {
    let never = AtomicBool::new(false);
    rollout_each_controlled(items, dt, n_steps, record_every, threads, done, &never)
}

/// Like [`rollout_each_counted`], stopping early once `stop` is set (by another thread: the
/// bindings set it on Ctrl-C): an item in progress ends within [`STOP_CHECK_STEPS`] steps with
/// [`Error::Interrupted`] as its failure (its rows so far kept), and the items not yet begun
/// fail the same way without a step. Until the stop, every item computes the bits of
/// [`rollout_each`].
pub fn rollout_each_controlled<R: Rollable>(
    items: &mut [R],
    dt: f64,
    n_steps: &[usize],
    record_every: usize,
    threads: Option<usize>,
    done: &AtomicUsize,
    stop: &AtomicBool,
) -> Result<Vec<Outcome<R::Record>>> {
    check_dt(dt)?;
    let every = check_record_every(record_every)?;
    let threads = resolve_threads(threads)?;
    if n_steps.len() != items.len() {
        return Err(Error::invalid(
            "n_steps",
            format!("one step count per item ({})", items.len()),
            format!("{} counts", n_steps.len()),
        ));
    }
    check_batch_size(items, n_steps, every)?;
    if items.is_empty() {
        return Ok(Vec::new());
    }
    let workers = threads.min(items.len());
    let blocks = partition(items, n_steps, workers);
    Ok(run_blocks(blocks, Pace { dt, every }, done, stop))
}

/// The thread count to use: `None` is every core the OS offers us (1 if it cannot tell).
fn resolve_threads(threads: Option<usize>) -> Result<usize> {
    match threads {
        None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
        Some(t) if (1..=MAX_THREADS).contains(&t) => Ok(t),
        Some(t) => Err(Error::invalid(
            "threads",
            format!("a count in 1..={MAX_THREADS} (MAX_THREADS), or None for all cores"),
            t,
        )),
    }
}

/// Every record is allocated up front; the whole batch together stays within
/// [`MAX_RECORD_VALUES`], so a mistyped count is an error, not an allocation that aborts.
fn check_batch_size<R: Rollable>(items: &[R], n_steps: &[usize], every: usize) -> Result<()> {
    let total = items
        .iter()
        .zip(n_steps)
        .try_fold(0usize, |sum, (item, &n)| {
            recorded_rows(n, every)
                .checked_mul(item.record_width())?
                .checked_add(sum)
        });
    match total {
        Some(t) if t <= MAX_RECORD_VALUES => Ok(()),
        _ => {
            let most = n_steps.iter().max().copied().unwrap_or(0);
            Err(Error::invalid(
                "n_steps",
                format!(
                    "a batch recording at most {MAX_RECORD_VALUES} values in all (MAX_RECORD_VALUES, 2 GiB, every item together), or several batches"
                ),
                format!("{} items of up to {most} steps", items.len()),
            ))
        }
    }
}

/// One contiguous block of items: the index of its first item, the items and their step counts.
struct Block<'a, R> {
    first: usize,
    items: &'a mut [R],
    n_steps: &'a [usize],
}

/// `workers` (>= 1) contiguous blocks, sizes differing by at most one, in input order.
fn partition<'a, R>(
    mut items: &'a mut [R],
    mut n_steps: &'a [usize],
    workers: usize,
) -> Vec<Block<'a, R>> {
    let (base, extra) = (items.len() / workers, items.len() % workers);
    let mut blocks = Vec::with_capacity(workers);
    let mut first = 0;
    for w in 0..workers {
        let len = base + usize::from(w < extra);
        let (head, tail) = std::mem::take(&mut items).split_at_mut(len);
        let (steps_head, steps_tail) = n_steps.split_at(len);
        blocks.push(Block {
            first,
            items: head,
            n_steps: steps_head,
        });
        items = tail;
        n_steps = steps_tail;
        first += len;
    }
    blocks
}

/// Runs block 0 on the calling thread and each other block on a scoped thread; the outcomes of
/// all blocks, concatenated in input order.
fn run_blocks<R: Rollable>(
    mut blocks: Vec<Block<'_, R>>,
    pace: Pace,
    done: &AtomicUsize,
    stop: &AtomicBool,
) -> Vec<Outcome<R::Record>> {
    let total: usize = blocks.iter().map(|b| b.items.len()).sum();
    let rest = blocks.split_off(1);
    let mut out = Vec::with_capacity(total);
    std::thread::scope(|scope| {
        // A block travels to its thread through a channel only once the thread runs, so a
        // thread the OS refuses to start leaves its block here to run inline.
        let mut pending = Vec::with_capacity(rest.len());
        for block in rest {
            let range = (block.first, block.items.len());
            let (tx, rx) = mpsc::channel::<Block<'_, R>>();
            let spawned = std::thread::Builder::new()
                .name(format!("coopdmp-batch-{}", block.first))
                .spawn_scoped(scope, move || {
                    rx.recv()
                        .map(|b| run_block(b, pace, done, stop))
                        .unwrap_or_default()
                });
            pending.push(match spawned {
                Ok(handle) => match tx.send(block) {
                    Ok(()) => Pending::Thread(handle, range),
                    Err(mpsc::SendError(block)) => Pending::Inline(block),
                },
                Err(_) => Pending::Inline(block),
            });
        }
        for block in blocks {
            out.extend(run_block(block, pace, done, stop));
        }
        for p in pending {
            match p {
                Pending::Inline(block) => out.extend(run_block(block, pace, done, stop)),
                Pending::Thread(handle, (first, len)) => match handle.join() {
                    Ok(outcomes) if outcomes.len() == len => out.extend(outcomes),
                    // Unreachable by construction (every item's panic is caught in run_block);
                    // kept so that even a bug here reports per item instead of unwinding.
                    _ => out.extend((first..first + len).map(|index| {
                        Err(Failure {
                            index,
                            error: Error::Internal {
                                detail: "a batch worker thread stopped before reporting".into(),
                            },
                            record: R::Record::default(),
                        })
                    })),
                },
            }
        }
    });
    out
}

/// The step (s) and the steps between recorded rows, the same for every item of a batch.
#[derive(Debug, Clone, Copy)]
struct Pace {
    dt: f64,
    every: usize,
}

/// A block waiting for its outcomes: on a thread, or left to the calling thread.
enum Pending<'scope, 'a, R: Rollable> {
    Thread(
        std::thread::ScopedJoinHandle<'scope, Vec<Outcome<R::Record>>>,
        (usize, usize),
    ),
    Inline(Block<'a, R>),
}

/// Rolls out a block's items one after the other, each in its own `catch_unwind`.
fn run_block<R: Rollable>(
    block: Block<'_, R>,
    pace: Pace,
    done: &AtomicUsize,
    stop: &AtomicBool,
) -> Vec<Outcome<R::Record>> {
    let Block {
        first,
        items,
        n_steps,
    } = block;
    items
        .iter_mut()
        .zip(n_steps)
        .enumerate()
        .map(|(k, (item, &n))| {
            let outcome = run_one(first + k, item, pace, n, stop);
            done.fetch_add(1, Ordering::Relaxed);
            outcome
        })
        .collect()
}

fn run_one<R: Rollable>(
    index: usize,
    item: &mut R,
    pace: Pace,
    n_steps: usize,
    stop: &AtomicBool,
) -> Outcome<R::Record> {
    // The size was checked for the whole batch, so this allocation is bounded.
    let mut record = item.empty_record(recorded_rows(n_steps, pace.every));
    // After a panic the item is reported failed and never stepped again here, so the broken
    // invariants it may hold cannot leak into another item's record.
    let run = catch_unwind(AssertUnwindSafe(|| {
        item.rollout_into_until(pace.dt, n_steps, pace.every, &mut record, stop)
    }));
    let error = match run {
        Ok(Ok(())) => return Ok(record),
        Ok(Err(e)) => e,
        Err(payload) => Error::Internal {
            detail: format!(
                "a panic in the rollout: {}",
                panic_message(payload.as_ref())
            ),
        },
    };
    Err(Failure {
        index,
        error,
        record,
    })
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("(no message)")
}
