//! `AgentLoop`, `StateGuard`, `pack_state`, `unpack_state`: conversion around
//! [`crate::distributed`], no loop logic. The loop runs in a Rust thread of its own that never
//! touches Python (it holds no Python object); the methods the Python threads call (a message
//! in, the next message out, the events, the record) only exchange bytes and numbers with it.

use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use super::agent::{AnyAgent, LocalAgent};
use super::conv;
use super::errors::invalid;
use super::realtime::{request, sleep_strategy, status_dict, summary_dict};
use crate::distributed::{
    wire, AgentLoop as CoreLoop, AgentSettings, Event, EventKind, Guard, GuardConfig, Inject,
    Outcome, Reason, Shared, SystemWall, Take, REANCHOR_PERIODS, SEQ_SLACK,
};
use crate::dmp::{DiscreteShape, PeriodicShape};
use crate::realtime::{apply, unlock_memory, MonotonicClock, RealtimeRequest, RealtimeStatus};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyTuple};

/// One state message's bytes (the layout of :mod:`coopdmp.distributed.wire`).
///
/// Parameters
/// ----------
/// agent : int
///     Sender id (u16).
/// flags : int
///     Bitwise OR of HELD 1, FINISHED 2, WAITING 4, READY 8, STOPPED 16 (u8).
/// run : int
///     The run tag (u64).
/// seq : int
///     Steps taken so far (u64).
/// t_send_ns : int
///     Send time, ns since the Unix epoch (i64).
/// t_agent : float
///     The sender's DMP time (s).
/// position, velocity : array_like, shape (n,)
///     m and m/s; any values (the receiver's guard judges them).
///
/// Returns
/// -------
/// bytes
///     ``40 + 16 n`` bytes.
///
/// Raises
/// ------
/// InvalidArgumentError
///     For position and velocity of different lengths or not 1-D.
/// OverflowError
///     For an integer field out of its range.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn pack_state<'py>(
    py: Python<'py>,
    agent: u16,
    flags: u8,
    run: u64,
    seq: u64,
    t_send_ns: i64,
    #[pyo3(from_py_with = crate::py::conv::real::t_agent)] t_agent: f64,
    position: &Bound<'py, PyAny>,
    velocity: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyBytes>> {
    let flat = |obj, name| -> PyResult<Vec<f64>> {
        let (v, shape) = conv::array(obj, name)?;
        if shape.len() != 1 {
            return Err(invalid(name, "a 1-D array", conv::shape_str(&shape)));
        }
        Ok(v)
    };
    let (x, v) = (flat(position, "position")?, flat(velocity, "velocity")?);
    let n =
        u16::try_from(x.len()).map_err(|_| invalid("position", "at most 65535 values", x.len()))?;
    let header = wire::Header {
        agent,
        flags,
        n,
        run,
        seq,
        t_send_ns,
        t_agent,
    };
    Ok(PyBytes::new(py, &wire::encode(&header, &x, &v)?))
}

fn state_tuple<'py>(
    py: Python<'py>,
    buf: &[u8],
    h: &wire::Header,
) -> PyResult<Bound<'py, PyTuple>> {
    let n = h.n as usize;
    let x = PyArray1::from_iter(py, (0..n).map(|k| wire::value(buf, k)));
    let v = PyArray1::from_iter(py, (0..n).map(|k| wire::value(buf, n + k)));
    PyTuple::new(
        py,
        [
            h.agent.into_pyobject(py)?.into_any(),
            h.flags.into_pyobject(py)?.into_any(),
            h.run.into_pyobject(py)?.into_any(),
            h.seq.into_pyobject(py)?.into_any(),
            h.t_send_ns.into_pyobject(py)?.into_any(),
            h.t_agent.into_pyobject(py)?.into_any(),
            x.into_any(),
            v.into_any(),
        ],
    )
}

/// Decodes one state message.
///
/// Parameters
/// ----------
/// buf : bytes
///     The message.
///
/// Returns
/// -------
/// tuple
///     ``(agent, flags, run, seq, t_send_ns, t_agent, position, velocity)``, the last two
///     float64 arrays of shape (n,).
///
/// Raises
/// ------
/// InvalidArgumentError
///     A ValueError: not a version-2 state message (its size, magic or version).
#[pyfunction]
fn unpack_state<'py>(py: Python<'py>, buf: &[u8]) -> PyResult<Bound<'py, PyTuple>> {
    let h = wire::decode_header(buf)?;
    state_tuple(py, buf, &h)
}

/// The checks a received state message must pass (:mod:`coopdmp.distributed.guard` documents
/// them and their reasons), for the neighbours of one agent.
///
/// Parameters
/// ----------
/// neighbours : list of int
///     The neighbours' ids, in slot order.
/// n_dims : int
///     The team's DoFs (1 to 3).
/// run_tag : int
///     This run's tag.
/// dt : float
///     Control period (s).
/// staleness_limit, clock_tolerance : float
///     s, as in the team file.
/// workspace_bound, velocity_bound : float
///     m and m/s, as in the team file.
///
/// Raises
/// ------
/// InvalidArgumentError
///     For a setting out of range, naming it.
#[pyclass(module = "coopdmp._core")]
pub struct StateGuard {
    inner: Guard,
}

#[pymethods]
impl StateGuard {
    #[new]
    #[pyo3(signature = (neighbours, n_dims, run_tag, dt, staleness_limit, clock_tolerance,
        workspace_bound, velocity_bound))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        neighbours: Vec<usize>,
        n_dims: usize,
        run_tag: u64,
        #[pyo3(from_py_with = crate::py::conv::real::dt)] dt: f64,
        #[pyo3(from_py_with = crate::py::conv::real::staleness_limit)] staleness_limit: f64,
        #[pyo3(from_py_with = crate::py::conv::real::clock_tolerance)] clock_tolerance: f64,
        #[pyo3(from_py_with = crate::py::conv::real::workspace_bound)] workspace_bound: f64,
        #[pyo3(from_py_with = crate::py::conv::real::velocity_bound)] velocity_bound: f64,
    ) -> PyResult<Self> {
        Ok(Self {
            inner: Guard::new(GuardConfig {
                neighbours,
                n_dims,
                run_tag,
                dt,
                staleness_limit,
                clock_tolerance,
                workspace_bound,
                velocity_bound,
            })?,
        })
    }

    /// Decodes and checks one message that came on neighbour ``slot``'s key at ``now_ns``; an
    /// accepted one becomes the slot's reference for the sequence and time checks.
    ///
    /// Parameters
    /// ----------
    /// slot : int
    ///     The neighbour slot whose key it came on.
    /// buf : bytes
    ///     The message.
    /// now_ns : int
    ///     Local wall clock (``time.time_ns()``).
    ///
    /// Returns
    /// -------
    /// tuple or str
    ///     The decoded message as :func:`unpack_state` gives it if accepted, else the reason
    ///     it was dropped.
    fn check<'py>(
        &mut self,
        py: Python<'py>,
        slot: usize,
        buf: &[u8],
        now_ns: i64,
    ) -> PyResult<Bound<'py, PyAny>> {
        match self.inner.check(slot, buf, now_ns) {
            Ok(st) => Ok(state_tuple(py, buf, &st.header)?.into_any()),
            Err(reason) => Ok(reason.name().into_pyobject(py)?.into_any()),
        }
    }
}

enum AnyLoop {
    Discrete(CoreLoop<DiscreteShape>),
    Periodic(CoreLoop<PeriodicShape>),
}

macro_rules! with_loop {
    ($run:expr, $r:ident => $body:expr) => {
        match $run {
            AnyLoop::Discrete($r) => $body,
            AnyLoop::Periodic($r) => $body,
        }
    };
}

struct Finished {
    run: Box<AnyLoop>,
    outcome: Outcome,
    realtime: RealtimeStatus,
}

enum Stage {
    Ready(Box<AnyLoop>),
    Running(JoinHandle<Finished>),
    Done(Finished),
}

/// One agent of a distributed team, its whole run in a Rust thread (``coopdmp agent``'s loop;
/// :mod:`coopdmp.distributed.runner` drives it over Zenoh).
///
/// :meth:`start` starts the thread: it waits for the neighbours (publishing WAITING and READY),
/// ticks at ``rate`` on absolute deadlines (hold on stale neighbours, resume, abort, the step of
/// the :class:`LocalAgent`, the record, the outgoing state), then publishes FINISHED or STOPPED.
/// No Python code runs in that thread and no tick waits for another thread or the GIL: the
/// received messages (:meth:`receive`), the outgoing ones (:meth:`pump`) and the events
/// (:meth:`drain_events`) pass through buffers the tick only tries to lock.
///
/// Parameters
/// ----------
/// agent : LocalAgent
///     The agent (copied); its neighbours, in its edge order, are the message slots.
/// rate : float
///     Control rate (Hz).
/// steps : int
///     Steps of the movement.
/// run_tag : int
///     This run's tag (``TeamConfig.run_tag``).
/// staleness_limit : float
///     s; a neighbour's state older than this makes the agent hold (at least one period).
/// abort_after : float
///     s held without a break before the run aborts.
/// start_timeout : float
///     s to wait for every neighbour before giving up.
/// start_at : float, optional
///     Unix time (s) not to start before.
/// goal_tolerance : float, optional
///     m; a discrete agent farther than this from its goal at the end is "incomplete" (None:
///     no check, periodic agents).
/// clock_tolerance, workspace_bound, velocity_bound : float
///     The guard's settings (s, m, m/s).
/// delay, drop, seed
///     Faults injected on the receiving side (s, probability in [0, 1), int).
/// sleep : {"sleep_spin", "sleep", "spin"}
///     How a tick waits for its deadline; ``sleep_spin`` spins the last ``spin_us``.
/// spin_us : float
///     Spin window (us). Typical: 100.
/// priority, cpu, lock_memory
///     Best effort ``SCHED_FIFO`` priority (1-99), CPU pinning and ``mlockall`` of the loop's
///     thread (see :attr:`realtime` after the run).
///
/// Raises
/// ------
/// InvalidArgumentError
///     For a setting out of range, naming it.
#[pyclass(frozen, module = "coopdmp._core")]
pub struct AgentLoop {
    shared: Arc<Shared>,
    id: usize,
    neighbours: Vec<usize>,
    n: usize,
    realtime: RealtimeRequest,
    stage: Mutex<Option<Stage>>,
    /// Messages `put` refused in [`AgentLoop::pump`], and the first refusal's message.
    refused: Mutex<(u64, Option<String>)>,
}

fn round6(x: f64) -> f64 {
    if x.is_finite() {
        (x * 1e6).round() / 1e6
    } else {
        x
    }
}

fn event_dict<'py>(py: Python<'py>, id: usize, e: &Event) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("event", e.kind.name())?;
    d.set_item("agent", id)?;
    d.set_item("t", round6(e.t))?;
    d.set_item("wall", e.wall)?;
    match &e.kind {
        EventKind::Start { neighbours } => d.set_item("neighbours", neighbours)?,
        EventKind::StartTimeout { missing } => d.set_item("missing", missing)?,
        EventKind::Overrun { late } => d.set_item("late", round6(*late))?,
        EventKind::Stopped => {}
        EventKind::Hold { stale } => {
            let list = PyList::empty(py);
            for s in stale {
                let item = PyDict::new(py);
                item.set_item("neighbour", s.neighbour)?;
                item.set_item("age", round6(s.age))?;
                item.set_item("waiting", s.waiting)?;
                item.set_item("stopped", s.stopped)?;
                list.append(item)?;
            }
            d.set_item("stale", list)?;
        }
        EventKind::Resume { after } => d.set_item("after", after)?,
        EventKind::Abort { held_for, stale } => {
            d.set_item("held_for", round6(*held_for))?;
            d.set_item("stale", stale)?;
        }
        EventKind::ShortOfGoal { distance } => d.set_item("distance", round6(*distance))?,
        EventKind::Rejected(r) => {
            d.set_item("reason", r.reason)?;
            d.set_item("neighbour", r.neighbour)?;
            d.set_item("count", r.count)?;
            d.set_item("total", r.total)?;
            if let Some(detail) = &r.detail {
                d.set_item("detail", detail)?;
            }
        }
        EventKind::Error { error } => d.set_item("error", error)?,
        EventKind::End {
            outcome,
            steps,
            held_steps,
            received,
            dropped,
            rejected,
        } => {
            d.set_item("outcome", outcome)?;
            d.set_item("steps", steps)?;
            d.set_item("held_steps", held_steps)?;
            d.set_item("received", received)?;
            d.set_item("dropped", dropped)?;
            d.set_item("rejected", rejected_dict(py, rejected)?)?;
        }
    }
    Ok(d)
}

fn rejected_dict<'py>(py: Python<'py>, r: &[(&'static str, u64)]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in r {
        d.set_item(k, v)?;
    }
    Ok(d)
}

impl AgentLoop {
    fn stage(&self) -> std::sync::MutexGuard<'_, Option<Stage>> {
        self.stage.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn finished<T>(&self, what: &str, f: impl FnOnce(&Finished) -> T) -> PyResult<T> {
        match self.stage().as_ref() {
            Some(Stage::Done(done)) => Ok(f(done)),
            _ => Err(invalid(
                what,
                "a loop that has run (after join())",
                "one that has not",
            )),
        }
    }
}

#[pymethods]
impl AgentLoop {
    #[new]
    #[pyo3(signature = (agent, *, rate, steps, run_tag, staleness_limit=0.05, abort_after=1.0,
        start_timeout=10.0, start_at=None, goal_tolerance=None, clock_tolerance=0.01,
        workspace_bound=10.0, velocity_bound=10.0, delay=0.0, drop=0.0, seed=0,
        sleep="sleep_spin", spin_us=100.0, priority=None, cpu=None, lock_memory=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        agent: PyRef<'_, LocalAgent>,
        #[pyo3(from_py_with = crate::py::conv::real::rate)] rate: f64,
        steps: usize,
        run_tag: u64,
        #[pyo3(from_py_with = crate::py::conv::real::staleness_limit)] staleness_limit: f64,
        #[pyo3(from_py_with = crate::py::conv::real::abort_after)] abort_after: f64,
        #[pyo3(from_py_with = crate::py::conv::real::start_timeout)] start_timeout: f64,
        #[pyo3(from_py_with = crate::py::conv::opt_real::start_at)] start_at: Option<f64>,
        #[pyo3(from_py_with = crate::py::conv::opt_real::goal_tolerance)] goal_tolerance: Option<
            f64,
        >,
        #[pyo3(from_py_with = crate::py::conv::real::clock_tolerance)] clock_tolerance: f64,
        #[pyo3(from_py_with = crate::py::conv::real::workspace_bound)] workspace_bound: f64,
        #[pyo3(from_py_with = crate::py::conv::real::velocity_bound)] velocity_bound: f64,
        #[pyo3(from_py_with = crate::py::conv::real::delay)] delay: f64,
        #[pyo3(from_py_with = crate::py::conv::real::drop)] drop: f64,
        seed: u64,
        sleep: &str,
        #[pyo3(from_py_with = crate::py::conv::real::spin_us)] spin_us: f64,
        priority: Option<i32>,
        cpu: Option<usize>,
        lock_memory: bool,
    ) -> PyResult<Self> {
        let settings = AgentSettings {
            rate,
            steps,
            run_tag,
            staleness_limit,
            abort_after,
            start_timeout,
            start_at,
            goal_tolerance,
            clock_tolerance,
            workspace_bound,
            velocity_bound,
            inject: Inject { delay, drop, seed },
            sleep: sleep_strategy(sleep, spin_us)?,
        };
        let run = match &agent.inner {
            AnyAgent::Discrete(a) => AnyLoop::Discrete(CoreLoop::new(a.clone(), settings)?),
            AnyAgent::Periodic(a) => AnyLoop::Periodic(CoreLoop::new(a.clone(), settings)?),
        };
        let (shared, id, neighbours, n) = with_loop!(&run, r => (
            r.shared(),
            r.agent().id(),
            r.neighbours().to_vec(),
            r.agent().n_dims(),
        ));
        Ok(Self {
            shared,
            id,
            neighbours,
            n,
            realtime: request(priority, cpu, lock_memory)?,
            stage: Mutex::new(Some(Stage::Ready(Box::new(run)))),
            refused: Mutex::new((0, None)),
        })
    }

    /// Starts the run in a thread of its own (the real-time settings apply to that thread).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     If the loop was started before.
    fn start(&self) -> PyResult<()> {
        let mut stage = self.stage();
        let mut run = match stage.take() {
            Some(Stage::Ready(run)) => run,
            other => {
                *stage = other;
                return Err(invalid(
                    "start",
                    "a loop not started yet",
                    "one started before",
                ));
            }
        };
        let request = self.realtime;
        let handle = std::thread::Builder::new()
            .name(format!("coopdmp-agent-{}", self.id))
            .spawn(move || {
                let realtime = apply(&request);
                let outcome = with_loop!(
                    run.as_mut(),
                    r => r.run(&mut MonotonicClock::new(), &mut SystemWall)
                );
                if request.lock_memory {
                    unlock_memory();
                }
                Finished {
                    run,
                    outcome,
                    realtime,
                }
            })
            .map_err(|e| invalid("start", "a thread for the loop", e))?;
        *stage = Some(Stage::Running(handle));
        Ok(())
    }

    /// Hands one received message to the loop (from a Zenoh subscriber's callback): checked by
    /// the guard, counted, kept if it is the neighbour's newest. Never raises for the
    /// message's content.
    ///
    /// Parameters
    /// ----------
    /// slot : int
    ///     The neighbour slot whose key it came on (the order of :attr:`neighbours`).
    /// payload : bytes
    ///     The message.
    /// arrival_ns : int
    ///     When it arrived (``time.time_ns()``).
    fn receive(&self, slot: usize, payload: &[u8], arrival_ns: i64) {
        self.shared.receive(slot, payload, arrival_ns);
    }

    /// Counts a message whose intake failed before the checks (reason ``"error"``: a bug in
    /// the callback, never fatal).
    ///
    /// Parameters
    /// ----------
    /// slot : int
    ///     The neighbour slot.
    /// detail : str
    ///     What failed.
    /// now_ns : int
    ///     ``time.time_ns()``.
    fn intake_failed(&self, slot: usize, detail: String, now_ns: i64) {
        self.shared.intake_failed(slot, detail, now_ns);
    }

    /// Publishes the loop's outgoing messages until the run has ended: waits (GIL released)
    /// for each and calls ``put`` with its bytes. Run it in a thread of its own. An exception
    /// of ``put`` is counted (:meth:`counts`) and the next message still goes.
    ///
    /// Parameters
    /// ----------
    /// put : callable
    ///     Called with each message (``bytes``), e.g. a Zenoh publisher's ``put``.
    ///
    /// Returns
    /// -------
    /// int
    ///     Messages ``put`` took without raising.
    fn pump(&self, py: Python<'_>, put: &Bound<'_, PyAny>) -> PyResult<u64> {
        let mut buf = [0u8; wire::MAX_MESSAGE];
        let mut sent = 0;
        let shared = self.shared.clone();
        loop {
            let got = py.detach(|| shared.take_message(Duration::from_millis(50), &mut buf));
            match got {
                Take::Message(len) => match put.call1((PyBytes::new(py, &buf[..len]),)) {
                    Ok(_) => sent += 1,
                    Err(err) => {
                        let mut failures = self.refused.lock().unwrap_or_else(|e| e.into_inner());
                        failures.0 += 1;
                        if failures.1.is_none() {
                            failures.1 = Some(err.to_string());
                        }
                    }
                },
                Take::Timeout => {}
                Take::Closed => return Ok(sent),
            }
        }
    }

    /// Asks the run to end at its next tick (or while waiting) as ``"stopped"``; thread- and
    /// signal-safe.
    fn stop(&self) {
        self.shared.stop();
    }

    /// Waits (GIL released) up to ``timeout`` s for the run to end.
    ///
    /// Parameters
    /// ----------
    /// timeout : float
    ///     s, >= 0.
    ///
    /// Returns
    /// -------
    /// bool
    ///     Whether it has ended.
    fn wait(
        &self,
        py: Python<'_>,
        #[pyo3(from_py_with = crate::py::conv::real::timeout)] timeout: f64,
    ) -> PyResult<bool> {
        let t = crate::error::check::non_negative("timeout", timeout)?;
        let shared = self.shared.clone();
        Ok(py.detach(|| shared.wait_done(Duration::from_secs_f64(t.min(1e6)))))
    }

    /// Waits (GIL released) for the run's thread and returns how the run ended.
    ///
    /// Returns
    /// -------
    /// str
    ///     ``"complete"``, ``"held"``, ``"aborted"``, ``"incomplete"``, ``"stopped"``,
    ///     ``"error"`` (:attr:`error` holds it) or ``"start_timeout"`` (:attr:`missing` names
    ///     the silent neighbours).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     If the loop was never started.
    fn join(&self, py: Python<'_>) -> PyResult<&'static str> {
        let running = {
            let mut stage = self.stage();
            match stage.take() {
                Some(Stage::Running(h)) => h,
                Some(Stage::Done(d)) => {
                    let name = d.outcome.name();
                    *stage = Some(Stage::Done(d));
                    return Ok(name);
                }
                other => {
                    *stage = other;
                    return Err(invalid("join", "a started loop", "one never started"));
                }
            }
        };
        let done = py.detach(|| running.join()).map_err(|_| {
            PyErr::from(crate::Error::Internal {
                detail: "the agent loop's thread panicked".into(),
            })
        })?;
        let name = done.outcome.name();
        *self.stage() = Some(Stage::Done(done));
        Ok(name)
    }

    /// The error that ended the run (outcome ``"error"``), or None.
    #[getter]
    fn error(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        self.finished("error", |d| match &d.outcome {
            Outcome::Error(e) => Some(PyErr::from(e.clone()).into_value(py).into_any()),
            _ => None,
        })
    }

    /// The neighbours not heard from (outcome ``"start_timeout"``), else empty.
    #[getter]
    fn missing(&self) -> PyResult<Vec<usize>> {
        self.finished("missing", |d| match &d.outcome {
            Outcome::StartTimeout { missing } => missing.clone(),
            _ => Vec::new(),
        })
    }

    /// Takes the events queued so far, oldest first.
    ///
    /// Returns
    /// -------
    /// list of dict
    ///     Each ``{"event", "agent", "t", "wall", ...}`` with the event's own fields, as
    ///     :mod:`coopdmp.distributed.runner` documents them.
    fn drain_events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for e in self.shared.drain_events() {
            list.append(event_dict(py, self.id, &e)?)?;
        }
        Ok(list)
    }

    /// The record so far (rows the loop has published; readable while it runs).
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``t``, ``wall``, ``lateness``, ``busy`` (T,); ``x``, ``v``, ``a``, ``phase``,
    ///     ``coupling`` (T, n); ``held`` (T,) bool; ``ages`` (T, deg); ``seq`` (T, deg) int64;
    ///     ``rx_neighbour``, ``rx_seq`` (int64), ``rx_latency`` (s), one per accepted message.
    fn record<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = self.shared.records();
        let rx = self.shared.receipts();
        let (rows, n, deg) = (r.rows, self.n, self.neighbours.len());
        let d = PyDict::new(py);
        let flat = |v: Vec<f64>| PyArray1::from_vec(py, v);
        for (k, v) in [
            ("t", r.t),
            ("wall", r.wall),
            ("lateness", r.lateness),
            ("busy", r.busy),
        ] {
            d.set_item(k, flat(v))?;
        }
        for (k, v) in [
            ("x", r.x),
            ("v", r.v),
            ("a", r.a),
            ("phase", r.phase),
            ("coupling", r.coupling),
        ] {
            d.set_item(k, flat(v).reshape([rows, n])?)?;
        }
        d.set_item("held", PyArray1::from_vec(py, r.held))?;
        d.set_item("ages", flat(r.ages).reshape([rows, deg])?)?;
        d.set_item("seq", PyArray1::from_vec(py, r.seq).reshape([rows, deg])?)?;
        d.set_item(
            "rx_neighbour",
            PyArray1::from_iter(py, rx.iter().map(|m| m.neighbour as i64)),
        )?;
        d.set_item(
            "rx_seq",
            PyArray1::from_iter(py, rx.iter().map(|m| m.seq as i64)),
        )?;
        d.set_item(
            "rx_latency",
            PyArray1::from_iter(py, rx.iter().map(|m| m.latency)),
        )?;
        Ok(d)
    }

    /// What came in and went out so far.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``received`` and ``dropped`` (lists per neighbour), ``rejected`` (dict reason ->
    ///     count), the outbox's ``written``, ``taken``, ``overwritten`` and ``busy`` (ticks
    ///     whose message met the publisher copying), ``contended`` (ticks that met a
    ///     receiving thread in the inbox and used the previous tick's states), and
    ///     ``publish_failed`` with ``publish_error`` (the first one's message, or None).
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.shared.counts();
        let o = self.shared.outbox_counters();
        let d = PyDict::new(py);
        d.set_item("received", c.received)?;
        d.set_item("dropped", c.dropped)?;
        d.set_item("rejected", rejected_dict(py, &c.rejected)?)?;
        d.set_item("written", o.written)?;
        d.set_item("taken", o.taken)?;
        d.set_item("overwritten", o.overwritten)?;
        d.set_item("busy", o.busy)?;
        d.set_item("contended", self.shared.contended())?;
        let failures = self.refused.lock().unwrap_or_else(|e| e.into_inner());
        d.set_item("publish_failed", failures.0)?;
        d.set_item("publish_error", failures.1.clone())?;
        Ok(d)
    }

    /// The tick timing statistics of the run (as :attr:`LoopResult.summary`).
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``ticks``, ``lateness_us``, ``period_error_us``, ``compute_us`` (each with ``min``,
    ///     ``mean``, ``std``, ``p50``, ``p99``, ``p999``, ``max``), ``missed``, ...
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     Before :meth:`join`.
    fn timing<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let summary = self.finished(
            "timing",
            |d| with_loop!(d.run.as_ref(), r => r.timing().summary()),
        )?;
        summary_dict(py, &summary)
    }

    /// What the operating system granted the loop's thread per real-time setting (after
    /// :meth:`join`).
    #[getter]
    fn realtime<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let status = self.finished("realtime", |d| d.realtime.clone())?;
        status_dict(py, &status)
    }

    /// A copy of the agent: as given before the run, as the run left it after :meth:`join`.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     While the run goes on.
    #[getter]
    fn agent(&self) -> PyResult<LocalAgent> {
        let copy = |run: &AnyLoop| match run {
            AnyLoop::Discrete(r) => AnyAgent::Discrete(r.agent().clone()),
            AnyLoop::Periodic(r) => AnyAgent::Periodic(r.agent().clone()),
        };
        match self.stage().as_ref() {
            Some(Stage::Ready(run)) => Ok(LocalAgent { inner: copy(run) }),
            Some(Stage::Done(d)) => Ok(LocalAgent {
                inner: copy(&d.run),
            }),
            _ => Err(invalid("agent", "a loop not running", "one running")),
        }
    }

    /// Ticks run so far (read at any time, from any thread).
    #[getter]
    fn ticks(&self) -> u64 {
        self.shared.ticks()
    }

    /// The agent's DMP time after its last step (s).
    #[getter]
    fn time(&self) -> f64 {
        self.shared.time()
    }

    /// Wall clock of the start (s since the Unix epoch); NaN before it.
    #[getter]
    fn start_wall(&self) -> f64 {
        self.shared.start_wall()
    }

    /// This agent's id.
    #[getter]
    fn id(&self) -> usize {
        self.id
    }

    /// The neighbours, in slot order.
    #[getter]
    fn neighbours(&self) -> Vec<usize> {
        self.neighbours.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "AgentLoop(id={}, neighbours={:?}, ticks={})",
            self.id,
            self.neighbours,
            self.shared.ticks()
        )
    }
}

impl Drop for AgentLoop {
    /// A loop dropped while it runs ends within a period (as stopped) instead of running out
    /// its steps.
    fn drop(&mut self) {
        self.shared.stop();
    }
}

/// Adds the classes, functions and constants to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<AgentLoop>()?;
    m.add_class::<StateGuard>()?;
    m.add_function(wrap_pyfunction!(pack_state, m)?)?;
    m.add_function(wrap_pyfunction!(unpack_state, m)?)?;
    let reasons: Vec<&str> = Reason::ALL.iter().map(|r| r.name()).collect();
    m.add("GUARD_REASONS", PyTuple::new(m.py(), reasons)?)?;
    m.add("SEQ_SLACK", SEQ_SLACK)?;
    m.add("REANCHOR_PERIODS", REANCHOR_PERIODS)?;
    Ok(())
}
