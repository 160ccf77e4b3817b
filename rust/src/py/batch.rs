//! `rollout_many`: conversion around [`crate::batch`], no math.

use super::conv::{self, repr, type_name};
use super::dmp::{rollout_to_py as dmp_to_py, DiscreteDMP, PeriodicDMP};
use super::errors::{invalid, item_error};
use super::team::{rollout_to_py as team_to_py, with_team, AnyTeam, CooperativeTeam};
use crate::batch::{rollout_each_controlled, Rollable, MAX_THREADS};
use crate::dmp::{DiscreteDmp, PeriodicDmp, Rollout};
use crate::team::TeamRollout;
use pyo3::prelude::*;
use pyo3::types::PyList;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

const ITEMS: &str = "a list of CooperativeTeam, DiscreteDMP or PeriodicDMP objects";

/// One Python object of the batch, mutably borrowed for the whole call.
enum Guard<'py> {
    Team(PyRefMut<'py, CooperativeTeam>),
    Discrete(PyRefMut<'py, DiscreteDMP>),
    Periodic(PyRefMut<'py, PeriodicDMP>),
}

impl Guard<'_> {
    fn default_duration(&self) -> f64 {
        match self {
            Guard::Team(t) => t.default_duration(),
            Guard::Discrete(d) => d.default_duration(),
            Guard::Periodic(d) => d.default_duration(),
        }
    }

    fn item(&mut self) -> Item<'_> {
        match self {
            Guard::Team(t) => Item::Team(&mut t.inner),
            Guard::Discrete(d) => Item::Discrete(&mut d.inner),
            Guard::Periodic(d) => Item::Periodic(&mut d.inner),
        }
    }
}

/// The core object behind a [`Guard`], what the worker threads see (no Python in it).
enum Item<'a> {
    Team(&'a mut AnyTeam),
    Discrete(&'a mut DiscreteDmp),
    Periodic(&'a mut PeriodicDmp),
}

#[derive(Default)]
enum Record {
    #[default]
    None,
    Team(TeamRollout),
    Dmp(Rollout),
}

impl Rollable for Item<'_> {
    type Record = Record;

    fn record_width(&self) -> usize {
        match self {
            Item::Team(team) => with_team!(&**team, t => t.record_width()),
            Item::Discrete(d) => d.record_width(),
            Item::Periodic(d) => d.record_width(),
        }
    }

    fn empty_record(&self, rows: usize) -> Record {
        match self {
            Item::Team(team) => Record::Team(with_team!(&**team, t => t.empty_record(rows))),
            Item::Discrete(d) => Record::Dmp(d.empty_record(rows)),
            Item::Periodic(d) => Record::Dmp(d.empty_record(rows)),
        }
    }

    fn rollout_into(
        &mut self,
        dt: f64,
        n_steps: usize,
        every: usize,
        out: &mut Record,
    ) -> crate::Result<()> {
        match (self, out) {
            (Item::Team(team), Record::Team(r)) => {
                with_team!(&mut **team, t => t.rollout_into_every(dt, n_steps, every, r))
            }
            (Item::Discrete(d), Record::Dmp(r)) => d.rollout_into_every(dt, n_steps, every, r),
            (Item::Periodic(d), Record::Dmp(r)) => d.rollout_into_every(dt, n_steps, every, r),
            _ => Err(crate::Error::Internal {
                detail: "a batch record of the wrong kind".into(),
            }),
        }
    }

    fn rollout_into_until(
        &mut self,
        dt: f64,
        n_steps: usize,
        every: usize,
        out: &mut Record,
        stop: &AtomicBool,
    ) -> crate::Result<()> {
        match (self, out) {
            (Item::Team(team), Record::Team(r)) => {
                with_team!(&mut **team, t => t.rollout_into_until(dt, n_steps, every, r, stop))
            }
            (Item::Discrete(d), Record::Dmp(r)) => {
                d.rollout_into_until(dt, n_steps, every, r, stop)
            }
            (Item::Periodic(d), Record::Dmp(r)) => {
                d.rollout_into_until(dt, n_steps, every, r, stop)
            }
            _ => Err(crate::Error::Internal {
                detail: "a batch record of the wrong kind".into(),
            }),
        }
    }
}

fn record_to_py(py: Python<'_>, r: Record) -> PyResult<Py<PyAny>> {
    Ok(match r {
        Record::Team(r) => Py::new(py, team_to_py(py, r)?)?.into_any(),
        Record::Dmp(r) => Py::new(py, dmp_to_py(py, r)?)?.into_any(),
        Record::None => py.None(),
    })
}

/// The thread count: None (all cores) or an integer in 1..=MAX_THREADS.
fn threads(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<usize>> {
    let Some(obj) = obj else { return Ok(None) };
    let expected = format!("an integer in 1..={MAX_THREADS}, or None for all cores");
    let value: i64 = obj
        .extract()
        .map_err(|_| invalid("threads", &expected, repr(obj)))?;
    match usize::try_from(value) {
        Ok(t) if (1..=MAX_THREADS).contains(&t) => Ok(Some(t)),
        _ => Err(invalid("threads", &expected, value)),
    }
}

/// Borrows every item mutably, refusing non-rollable objects and an object listed twice.
fn guards<'py>(items: &[Bound<'py, PyAny>]) -> PyResult<Vec<Guard<'py>>> {
    let mut seen: HashMap<*mut pyo3::ffi::PyObject, usize> = HashMap::new();
    let mut out = Vec::with_capacity(items.len());
    for (j, obj) in items.iter().enumerate() {
        let name = format!("items[{j}]");
        if !(obj.is_instance_of::<CooperativeTeam>()
            || obj.is_instance_of::<DiscreteDMP>()
            || obj.is_instance_of::<PeriodicDMP>())
        {
            return Err(invalid(
                &name,
                "a CooperativeTeam, DiscreteDMP or PeriodicDMP",
                type_name(obj),
            ));
        }
        if let Some(&i) = seen.get(&obj.as_ptr()) {
            return Err(invalid(
                &name,
                "each object once (a rollout advances its object; for the same start twice \
                 pass a copy, coopdmp.from_json(coopdmp.to_json(obj)))",
                format!("the same {} as items[{i}]", type_name(obj)),
            ));
        }
        seen.insert(obj.as_ptr(), j);
        out.push(if let Ok(t) = obj.cast::<CooperativeTeam>() {
            Guard::Team(conv::borrow_mut(t, &name)?)
        } else if let Ok(d) = obj.cast::<DiscreteDMP>() {
            Guard::Discrete(conv::borrow_mut(d, &name)?)
        } else {
            let d = obj.cast::<PeriodicDMP>()?;
            Guard::Periodic(conv::borrow_mut(d, &name)?)
        });
    }
    Ok(out)
}

/// Roll out many independent teams or DMPs in one call, spread over threads with the GIL
/// released: a parameter sweep.
///
/// Each item is rolled out from its current state exactly as its own ``rollout(dt=dt,
/// n_steps=n_steps, duration=duration)`` would be, and is left at its end state. The records are
/// bit for bit those of rolling the items out one after another, whatever ``threads`` is: the
/// items are split into contiguous blocks and share nothing.
///
/// Parameters
/// ----------
/// items : sequence of CooperativeTeam, DiscreteDMP or PeriodicDMP
///     M distinct objects (kinds may be mixed), each with its own parameters, start, goal and
///     gains. The same object twice is refused: copy it with
///     ``coopdmp.from_json(coopdmp.to_json(obj))``.
/// dt : float, default 0.001
///     Step (s), finite and > 0, the same for every item.
/// n_steps : int, optional
///     Steps per item. Not together with ``duration``.
/// duration : float, optional
///     Seconds per item (finite, >= 0), rounded to whole steps of ``dt``. With neither
///     ``n_steps`` nor ``duration`` each item runs its own default: the longest DMP's duration
///     (discrete) or period (periodic).
/// threads : int, optional
///     Worker threads, 1 to ``MAX_THREADS``; default (None) all cores. More threads than items
///     use one thread per item.
/// return_exceptions : bool, default False
///     What a failing item gives. False: every item still runs, then the first failure (lowest
///     index) is raised. True: its exception takes its place in the returned list.
/// record_every : int, default 1
///     Steps between recorded rows: each record holds the current state, the state after every
///     ``record_every``-th step and the state after the last step (the same rows, bit for bit,
///     as a full record's rows 0, k, 2k, ... and its last), so a sweep of long runs keeps its
///     records small.
/// progress : bool or callable, default False
///     True: a progress bar (tqdm if installed, else a stderr line); a callable: called as
///     ``progress(done, total)`` from the calling thread as items finish (about every 0.1 s).
///     Whatever this is, progress is logged at INFO level to the ``logging`` logger
///     ``"coopdmp"`` when it is enabled (see :mod:`coopdmp.progress`); with neither, nothing
///     is reported. Records are the same either way.
///
/// Returns
/// -------
/// list of TeamRollout or Rollout
///     One record per item in input order (a TeamRollout for a team, a Rollout for a DMP), each
///     with the item's current state first.
///
/// Raises
/// ------
/// InvalidArgumentError
///     A bad argument (``items``, ``items[j]``, ``dt``, ``n_steps``, ``duration``, ``threads``,
///     ``record_every``),
///     raised before any item runs; no item is changed.
/// DivergenceError
///     An item diverged (with ``return_exceptions=False``). Besides ``step``, ``agent``, ``what``
///     and ``value`` it has ``index`` (the item), ``record`` (that item's rows up to the last
///     finite state) and ``results`` (the full list, with each failing item's exception in its
///     place). The other items ran to their end all the same.
/// RuntimeError
///     An item is in use by another thread, or (a bug) an item's rollout panicked; the other
///     items still finish.
/// KeyboardInterrupt
///     Ctrl-C (or another signal's exception) during the batch: it arrives within about 0.1 s
///     (every item in progress stops within 256 steps), and every item stays where its rollout
///     stopped; nothing is returned.
#[pyfunction]
#[pyo3(signature = (items, *, dt=0.001, n_steps=None, duration=None, threads=None,
    return_exceptions=false, progress=None, record_every=None),
    text_signature = "(items, *, dt=0.001, n_steps=None, duration=None, threads=None, \
        return_exceptions=False, progress=False, record_every=None)")]
pub fn rollout_many<'py>(
    py: Python<'py>,
    items: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
    n_steps: Option<&Bound<'py, PyAny>>,
    #[pyo3(from_py_with = crate::py::conv::opt_real::duration)] duration: Option<f64>,
    threads: Option<&Bound<'py, PyAny>>,
    return_exceptions: bool,
    progress: Option<&Bound<'py, PyAny>>,
    record_every: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    let objects: Vec<Bound<'py, PyAny>> = items
        .try_iter()
        .map_err(|_| invalid("items", ITEMS, type_name(items)))?
        .collect::<PyResult<_>>()?;
    if objects.is_empty() {
        return Err(invalid(
            "items",
            "at least one CooperativeTeam, DiscreteDMP or PeriodicDMP",
            "an empty list",
        ));
    }
    crate::integrate::check_dt(dt)?;
    let n_steps = conv::opt_count(n_steps, "n_steps", "count")?;
    let threads = self::threads(threads)?;
    let every = conv::opt_count(record_every, "record_every", "count")?.unwrap_or(1);
    crate::dmp::check_record_every(every)?;
    let mut guards = guards(&objects)?;
    let steps = guards
        .iter()
        .map(|g| conv::rollout_steps(n_steps, duration, || g.default_duration(), dt))
        .collect::<PyResult<Vec<usize>>>()?;
    let reporter = super::progress::reporter(py, progress, "rollout_many", objects.len())?;
    let mut work: Vec<Item<'_>> = guards.iter_mut().map(Guard::item).collect();
    let (done, stop) = (AtomicUsize::new(0), AtomicBool::new(false));
    // Progress about every 0.1 s (the signal checks come every 20 ms), and once at the end.
    let mut last_report = std::time::Instant::now();
    let report =
        |rep: &Bound<'py, PyAny>| rep.call_method1("update", (done.load(Ordering::Relaxed),));
    let poll = || match &reporter {
        Some(rep) if last_report.elapsed() >= std::time::Duration::from_millis(100) => {
            last_report = std::time::Instant::now();
            report(rep).map(drop)
        }
        _ => Ok(()),
    };
    let result = super::interrupt::supervised(py, &stop, poll, || {
        rollout_each_controlled(&mut work, dt, &steps, every, threads, &done, &stop)
    });
    if let Some(rep) = &reporter {
        if result.is_ok() {
            report(rep)?;
        }
        rep.call_method0("close")?;
    }
    let outcomes = result??;
    drop(work);
    drop(guards);

    let results = PyList::empty(py);
    let mut first_error: Option<PyErr> = None;
    for outcome in outcomes {
        match outcome {
            Ok(record) => results.append(record_to_py(py, record)?)?,
            Err(failure) => {
                let err = item_error(failure.error, failure.index);
                // The rows up to the failure, like a single rollout's DivergenceError.record.
                if let Ok(partial) = record_to_py(py, failure.record) {
                    let _ = err.value(py).setattr("record", partial);
                }
                results.append(err.value(py))?;
                if first_error.is_none() {
                    first_error = Some(err);
                }
            }
        }
    }
    match first_error {
        Some(err) if !return_exceptions => {
            err.value(py).setattr("results", &results)?;
            Err(err)
        }
        _ => Ok(results),
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(rollout_many, m)?)?;
    m.add("MAX_THREADS", MAX_THREADS)?;
    Ok(())
}
