//! `rollout_many`: conversion around [`crate::batch`], no math.

use super::conv::{self, repr, type_name};
use super::dmp::{rollout_to_py as dmp_to_py, DiscreteDMP, PeriodicDMP};
use super::errors::{invalid, item_error};
use super::team::{rollout_to_py as team_to_py, with_team, AnyTeam, CooperativeTeam};
use crate::batch::{rollout_each, Rollable, MAX_THREADS};
use crate::dmp::{DiscreteDmp, PeriodicDmp, Rollout};
use crate::team::TeamRollout;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyList;
use std::collections::HashMap;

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

    fn rollout_into(&mut self, dt: f64, n_steps: usize, out: &mut Record) -> crate::Result<()> {
        match (self, out) {
            (Item::Team(team), Record::Team(r)) => {
                with_team!(&mut **team, t => t.rollout_into(dt, n_steps, r))
            }
            (Item::Discrete(d), Record::Dmp(r)) => d.rollout_into(dt, n_steps, r),
            (Item::Periodic(d), Record::Dmp(r)) => d.rollout_into(dt, n_steps, r),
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
        let in_use = |_| {
            PyRuntimeError::new_err(format!(
                "{name}: expected an object no other thread is using, got one that is in use \
                 (borrowed); wait for the other call or pass a copy"
            ))
        };
        out.push(if let Ok(t) = obj.cast::<CooperativeTeam>() {
            Guard::Team(t.try_borrow_mut().map_err(in_use)?)
        } else if let Ok(d) = obj.cast::<DiscreteDMP>() {
            Guard::Discrete(d.try_borrow_mut().map_err(in_use)?)
        } else {
            let d = obj.cast::<PeriodicDMP>()?;
            Guard::Periodic(d.try_borrow_mut().map_err(in_use)?)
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
///     A bad argument (``items``, ``items[j]``, ``dt``, ``n_steps``, ``duration``, ``threads``),
///     raised before any item runs; no item is changed.
/// DivergenceError
///     An item diverged (with ``return_exceptions=False``). Besides ``step``, ``agent``, ``what``
///     and ``value`` it has ``index`` (the item), ``record`` (that item's rows up to the last
///     finite state) and ``results`` (the full list, with each failing item's exception in its
///     place). The other items ran to their end all the same.
/// RuntimeError
///     An item is in use by another thread, or (a bug) an item's rollout panicked; the other
///     items still finish.
#[pyfunction]
#[pyo3(signature = (items, *, dt=0.001, n_steps=None, duration=None, threads=None,
    return_exceptions=false))]
pub fn rollout_many<'py>(
    py: Python<'py>,
    items: &Bound<'py, PyAny>,
    dt: f64,
    n_steps: Option<&Bound<'py, PyAny>>,
    duration: Option<f64>,
    threads: Option<&Bound<'py, PyAny>>,
    return_exceptions: bool,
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
    let mut guards = guards(&objects)?;
    let steps = guards
        .iter()
        .map(|g| conv::rollout_steps(n_steps, duration, || g.default_duration(), dt))
        .collect::<PyResult<Vec<usize>>>()?;
    let mut work: Vec<Item<'_>> = guards.iter_mut().map(Guard::item).collect();
    let outcomes = py.detach(|| rollout_each(&mut work, dt, &steps, threads))?;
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
