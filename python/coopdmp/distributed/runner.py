"""One agent's control loop: fixed rate, Zenoh state exchange with its neighbours, staleness
handling, events and records.

Two implementations of one loop, chosen by ``loop``:

- ``"rust"`` (the default): :class:`coopdmp.AgentLoop` runs the whole lifecycle below in a Rust
  thread with the GIL released, on the real-time runner's absolute deadlines (sleep, then spin
  the last ``spin_us``), at ``SCHED_FIFO`` priority ``priority`` where the system allows it.
  No Python code runs inside a tick and no tick waits for the GIL: Zenoh's subscriber callbacks
  hand each message's bytes to :meth:`coopdmp.AgentLoop.receive` (checked in Rust by the
  guard's rules, kept as the neighbour's newest), the tick encodes its state into
  an outbox that a Python thread publishes (:meth:`coopdmp.AgentLoop.pump`, so Zenoh's latency is
  outside the tick), and this module only drains the events (logging them), flushes the partial
  record and forwards a stop. A tick that finds a receiving thread or the publisher inside the
  inbox or outbox does not wait: it uses the states of the tick before, or skips its message.
- ``"python"``: the same lifecycle as a Python loop (``time.sleep`` to each deadline, the
  mailboxes under a lock shared with the callbacks); every tick needs the GIL. It is kept to
  measure the Rust loop against (``benches/agent_tick.py``) and for ``measure``, a Python
  callable, which a tick must call. With a ``measure`` and no ``loop``, the Python loop runs.

The loop of agent ``i`` (all arithmetic is the Rust :class:`coopdmp.LocalAgent`)::

    wait:  publish own state (WAITING) until every neighbour has been heard from and is READY
           (or running), then start; optionally not before a common wall-clock time --start-at
    run:   for k = 0, 1, ...: sleep until t0 + k dt (monotonic clock, absolute deadlines, so
           jitter does not accumulate into drift); a loop that fell behind catches up by
           running its missed steps back to back, but by at most half the staleness limit (and
           50 periods): later than that the schedule is re-anchored (event "overrun") and the
           missed steps are not run
             1. take each neighbour's newest state; its age = now - its send time
             2. a neighbour older than staleness_limit (or never heard, or STOPPED, or still
                WAITING staleness_limit after this agent started) -> hold (event "hold"); all
                fresh and running again -> resume (event "resume"); held without a break for
                abort_after s -> abort (event "abort", the run ends)
             3. record the state, step the LocalAgent with the neighbours' positions
             4. publish the new state
    end:   the outcome (below); "complete" publishes FINISHED every period until every neighbour
           has FINISHED or STOPPED (at most abort_after + staleness_limit s, so that a neighbour a
           few steps behind keeps fresh data), any other outcome publishes STOPPED three times;
           event "end", the record written, the session closed

Only the messages :mod:`.guard` accepts reach the mailboxes: checked for layout, dimension, the
sender's id against the key it came on, the run, bounds, sequence and time stamp; a rejected one
is counted per reason and logged (event "rejected", at most once a second per reason), never
applied (reason "error": the intake itself raised, a bug, still never fatal). Keys carry the run id (``TeamConfig.state_key``), so another run's messages are not even
received. A FINISHED neighbour goes stale like any other once it stops publishing.

Outcomes and the exit status of ``coopdmp agent`` (:data:`EXIT_STATUS`; 2 is a bad config or a
missing extra, 3 :data:`EXIT_START_TIMEOUT`):

    0  complete    the duration ran out, not held, and (discrete) within goal_tolerance of the goal
    4  held        the duration ran out while holding
    5  aborted     held for abort_after s without a break (a neighbour silent, STOPPED, waiting)
    6  incomplete  the duration ran out, not held, but farther than goal_tolerance from the goal
    7  stopped     SIGINT or SIGTERM (or :meth:`AgentRunner.stop`) before the end
    8  error       an exception inside the loop: the agent holds, publishes STOPPED, writes the
                   record; :func:`run_agent` re-raises it after writing

Records: with a record path the runner also writes ``<record stem>.partial.npz`` every
record_flush s (a background thread, the complete rows so far, atomically replaced), and removes
it once the final record is written; :func:`.collect.load_record` reads the partial file where
the final one is missing, so an agent killed with SIGKILL loses at most record_flush s.

Safety: a neighbour that stops publishing (crashed, killed, cut off) is used at its last position
for at most ``staleness_limit`` s; then every agent that depends on it holds, at rest, until fresh
data returns. An agent therefore never moves on data older than the limit plus one period, and
it runs at most ``1.5 staleness_limit / dt + 2`` steps between a neighbour's last message and its
own hold (the limit's steps, plus the longest catch-up burst, plus the two steps that straddle
the boundaries), however late the operating system runs it.

Links: in the secure mode (``distributed.security`` names certificates) the session is TLS with
this agent's certificate and Zenoh's access control (:mod:`.security`); on plain links the agent
warns once (:class:`.security.InsecureLinksWarning` and the event "insecure_links") unless the
file says ``"security": "none"``.

Events go to stderr as JSON lines, to ``<key_prefix>/agent/<id>/event``, and into the record
(with the Rust loop a few milliseconds after they happened: their ``wall`` and ``t`` are the
loop's). The record's ``busy`` is the tick's work from its wake-up to its state in the outbox
(Rust loop) or to the end of its Zenoh ``put`` (Python loop).
"""

from __future__ import annotations

import json
import os
import random
import signal
import sys
import threading
import time
import warnings
from collections import Counter, deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, TextIO

import numpy as np

from coopdmp import AgentLoop, InvalidArgumentError
from coopdmp.distributed import wire
from coopdmp.distributed.config import TeamConfig
from coopdmp.distributed.guard import REANCHOR_PERIODS, Guard
from coopdmp.distributed.security import InsecureLinksWarning, warning_text

EXTRA_HINT = (
    "coopdmp agent needs the Zenoh bindings of the 'distributed' extra: "
    "pip install 'coopdmp[distributed]' (PyPI package eclipse-zenoh >= 1.0)"
)

#: Exit status of an agent that gave up waiting for its neighbours.
EXIT_START_TIMEOUT = 3
#: Exit status of ``coopdmp agent`` per outcome (see the module docs).
EXIT_STATUS = {"complete": 0, "held": 4, "aborted": 5, "incomplete": 6, "stopped": 7, "error": 8}
#: Seconds between two "rejected" events of one reason.
REJECT_LOG_PERIOD = 1.0
#: The loop implementations (see the module docs).
LOOPS = ("rust", "python")
#: Seconds between two drains of the Rust loop's events.
EVENT_POLL = 0.02
#: The Rust loop's SCHED_FIFO priority unless told otherwise: above the kernel's threaded
#: interrupts (50), asked for where the system allows it (CAP_SYS_NICE or an rtprio limit),
#: refused harmlessly elsewhere (the event "realtime_refused").
DEFAULT_PRIORITY = 80


def partial_path(record: str | Path) -> Path:
    """Where the partial record of ``record`` (``a0.npz`` -> ``a0.partial.npz``) is flushed."""
    p = Path(record)
    return p.with_name(p.stem + ".partial.npz")


class StartTimeout(RuntimeError):
    """Not every neighbour was heard from within ``start_timeout``."""


def import_zenoh():
    """Imports :mod:`zenoh` or raises :class:`ImportError` naming the extra to install."""
    try:
        import zenoh
    except ImportError as err:
        raise ImportError(EXTRA_HINT) from err
    return zenoh


@dataclass
class _Mailbox:
    """The newest state of one neighbour, written by Zenoh's thread, read by the loop."""

    latest: wire.State | None = None
    pending: deque = field(default_factory=deque)  # (visible_at_monotonic, State) under injected delay
    received: int = 0
    dropped: int = 0


class _Recorder:
    """Preallocated arrays, one row per step: no allocation in the loop while within capacity."""

    def __init__(self, rows: int, n: int, deg: int):
        self.rows = 0
        self.cap = max(rows, 1)
        self.n, self.deg = n, deg
        self._alloc(self.cap)

    def _alloc(self, cap: int) -> None:
        n, deg = self.n, self.deg

        def grow(name: str, shape: tuple, fill: float = np.nan, dtype=float):
            new = np.full(shape, fill, dtype=dtype)
            old = getattr(self, name, None)
            if old is not None:
                new[: self.rows] = old[: self.rows]
            setattr(self, name, new)

        grow("t", (cap,))
        grow("wall", (cap,))
        grow("lateness", (cap,))
        grow("busy", (cap,))
        grow("x", (cap, n))
        grow("v", (cap, n))
        grow("a", (cap, n))
        grow("phase", (cap, n))
        grow("coupling", (cap, n))
        grow("ages", (cap, deg))
        grow("seq", (cap, deg), -1, np.int64)
        grow("held", (cap,), False, bool)
        self.cap = cap

    def row(self) -> int:
        if self.rows == self.cap:
            self._alloc(2 * self.cap)
        self.rows += 1
        return self.rows - 1


@dataclass
class AgentRecord:
    """What one agent run produced (see :meth:`save` for the file layout)."""

    meta: dict
    arrays: dict
    events: list

    @property
    def outcome(self) -> str:
        """How the run ended: a key of :data:`EXIT_STATUS`."""
        return self.meta.get("outcome", "running")

    def save(self, path: str | Path) -> None:
        """Writes the record as ``.npz``: arrays ``t`` (T,) agent time (s), ``wall`` (T,) Unix
        time of each tick (s), ``x``, ``v``, ``a``, ``phase``, ``coupling`` (T, n), ``held`` (T,),
        ``ages`` (T, deg) age (s) of each neighbour's state used by the step (inf: never heard),
        ``seq`` (T, deg) its sequence number, ``lateness`` (T,) tick start minus its deadline (s),
        ``busy`` (T,) time from the tick's start to the end of its publish (s),
        ``neighbours`` (deg,), ``rx_neighbour``, ``rx_seq``, ``rx_latency`` (s, arrival minus send
        time of every message received); strings ``meta`` and ``events`` (JSON). Row ``k`` is the
        state at the start of step ``k`` and the coupling that step used: the same instant as
        row ``k`` of a single-process team rollout. ``meta`` holds ``outcome`` and ``rejected``
        (messages dropped per :mod:`.guard` reason). Written to a temporary file and renamed,
        so a reader never sees half a record."""
        path = Path(path)
        tmp = path.with_name(path.name + ".tmp.npz")
        np.savez(
            tmp,
            meta=np.array(json.dumps(self.meta)),
            events=np.array(json.dumps(self.events)),
            **self.arrays,
        )
        os.replace(tmp, path)


class AgentRunner:
    """Runs agent ``agent_id`` of ``config`` in this process.

    Parameters
    ----------
    config : TeamConfig
        The team file, shared by all agents.
    agent_id : int
        Which agent this process is.
    duration : float, optional
        Seconds of movement (default: the file's ``duration``).
    start_at : float, optional
        Unix time (s) not to start before, to align agents that share a clock.
    measure : callable, optional
        Returns this robot's measured position (n,); the coupling then uses measured positions
        (the team's measured mode) and they are what the agent publishes. Called twice per
        period: before the step (own position of eqs 10, 13-14) and when publishing.
    log : file, optional
        Where events go as JSON lines (default stderr; None for silence).
    record : path, optional
        Where the final record will be written: the partial record is flushed beside it (see the
        module docs). None: no flushing.
    loop : {"rust", "python"}, optional
        Which loop runs (see the module docs); default "rust", or "python" with a ``measure``.
    spin_us : float
        Rust loop: microseconds spun before each deadline after sleeping (0: sleep only).
        Typical: 100.
    priority : int, optional
        Rust loop: ``SCHED_FIFO`` priority (1-99) of the loop's thread, best effort (a refusal
        is logged as the event "realtime_refused" and the loop runs without it); 0: do not ask.
        Default :data:`DEFAULT_PRIORITY` (80).

    Raises
    ------
    coopdmp.InvalidArgumentError
        For an unknown ``loop``, ``measure`` or ``priority`` with the other loop.
    """

    def __init__(
        self,
        config: TeamConfig,
        agent_id: int,
        *,
        duration: float | None = None,
        start_at: float | None = None,
        measure: Callable[[], np.ndarray] | None = None,
        log: TextIO | None = sys.stderr,
        record: str | Path | None = None,
        loop: str | None = None,
        spin_us: float = 100.0,
        priority: int | None = None,
    ):
        if loop is None:
            loop = "python" if measure is not None else "rust"
        if loop not in LOOPS:
            raise InvalidArgumentError(f"loop: expected one of {list(LOOPS)}, got {loop!r}")
        if loop == "rust" and measure is not None:
            raise InvalidArgumentError(
                "measure: expected None with loop='rust' (a Python callable would run inside the "
                "tick; use loop='python'), got a callable")
        if loop == "python" and priority is not None:
            raise InvalidArgumentError(
                f"priority: expected None with loop='python' (the Rust loop's thread takes it), got {priority!r}")
        if priority is None:
            priority = DEFAULT_PRIORITY
        self.priority = priority if loop == "rust" and priority != 0 else None
        self.loop = loop
        self.config = config
        self.id = agent_id
        self.me = config.agent(agent_id)
        self.agent = config.local_agent(agent_id)
        self.neighbours = list(self.agent.neighbours)
        self.slot = {j: s for s, j in enumerate(self.neighbours)}
        self.duration = config.duration if duration is None else float(duration)
        self.start_at = start_at
        self.measure = measure
        self.log = log
        self.dt = config.dt
        self.limit = config.staleness_limit
        self.events: list[dict] = []
        self._lock = threading.Lock()
        self._boxes = [_Mailbox() for _ in self.neighbours]
        self._rng = random.Random(self.me.inject.seed * 1_000_003 + agent_id)
        self._stop = threading.Event()
        steps = int(round(self.duration / self.dt))
        self.steps = steps
        self._rx = []  # (neighbour, seq, latency s), bounded so that long runs keep a sample
        self._rx_cap = 2 * (steps + 1000) * max(len(self.neighbours), 1)
        self._rec = _Recorder(steps, config.n_dims, len(self.neighbours))
        self._event_pub = None
        self.start_wall = float("nan")
        self.guard = Guard(self.neighbours, config.n_dims, config.run_tag, self.dt, self.limit,
                           config.clock_tolerance, config.workspace_bound, config.velocity_bound)
        self.rejected: Counter = Counter()
        self._reject_logged: dict[str, float] = {}
        self._reject_since: Counter = Counter()
        self.outcome = "running"
        self.error: BaseException | None = None
        self.record_path = None if record is None else Path(record)
        self._flush_stop = threading.Event()
        self._flusher: threading.Thread | None = None
        self._core: AgentLoop | None = None
        if loop == "rust":
            inj = self.me.inject
            self._core = AgentLoop(
                self.agent, rate=config.rate_hz, steps=steps, run_tag=config.run_tag,
                staleness_limit=self.limit, abort_after=config.abort_after,
                start_timeout=config.start_timeout, start_at=start_at,
                goal_tolerance=config.goal_tolerance if config.kind == "discrete" else None,
                clock_tolerance=config.clock_tolerance, workspace_bound=config.workspace_bound,
                velocity_bound=config.velocity_bound, delay=inj.delay, drop=inj.drop,
                seed=(inj.seed * 1_000_003 + agent_id) % 2**64,
                sleep="sleep_spin" if spin_us > 0 else "sleep", spin_us=spin_us, priority=self.priority,
            )

    # -- messages --------------------------------------------------------------------------------

    def _on_sample(self, s: int, sample) -> None:
        """Zenoh's callback for neighbour slot ``s``'s key; nothing in it may raise."""
        try:
            payload = bytes(sample.payload.to_bytes())
            if self._core is not None:
                self._core.receive(s, payload, time.time_ns())
            else:
                self._receive(s, payload, time.time_ns())
        except Exception as err:  # a bug here must cost one message, not the agent
            if self._core is not None:
                self._core.intake_failed(s, repr(err), time.time_ns())
            else:
                with self._lock:
                    self._reject(s, "error", repr(err))

    def _reject(self, s: int, reason: str, detail: str | None = None) -> None:
        """Counts and (rate-limited) logs one dropped message; the caller holds the lock."""
        self.rejected[reason] += 1
        self._reject_since[reason] += 1
        now = time.monotonic()
        if now - self._reject_logged.get(reason, -np.inf) >= REJECT_LOG_PERIOD:
            self._reject_logged[reason] = now
            info = {"detail": detail} if detail else {}
            self._event("rejected", reason=reason, neighbour=self.neighbours[s],
                        count=self._reject_since.pop(reason), total=self.rejected[reason], **info)

    def _receive(self, s: int, buf: bytes, arrival_ns: int) -> None:
        inj = self.me.inject
        with self._lock:
            state, reason = self.guard.check(s, buf, arrival_ns)
            if state is None:
                self._reject(s, reason)
                return
            box = self._boxes[s]
            box.received += 1
            if inj.drop > 0.0 and self._rng.random() < inj.drop:
                box.dropped += 1
                return
            if len(self._rx) < self._rx_cap:
                self._rx.append((state.agent, state.seq, (arrival_ns - state.t_send_ns) * 1e-9))
            if inj.delay > 0.0:
                box.pending.append((time.monotonic() + inj.delay, state))
            else:
                box.latest = state  # the guard keeps seq and send time monotonic

    def _snapshot(self) -> list[wire.State | None]:
        """Each neighbour's newest visible state."""
        now = time.monotonic()
        out = []
        with self._lock:
            for box in self._boxes:
                while box.pending and box.pending[0][0] <= now:
                    box.latest = box.pending.popleft()[1]
                out.append(box.latest)
        return out

    def _event(self, kind: str, **info) -> None:
        t = self._core.time if self._core is not None else self.agent.time
        self._emit({"event": kind, "agent": self.id, "t": round(t, 6), "wall": time.time(), **info})

    def _emit(self, ev: dict) -> None:
        """Logs one event: into :attr:`events`, to the log, on the event key."""
        self.events.append(ev)
        line = json.dumps(ev)
        if self.log is not None:
            print(line, file=self.log, flush=True)
        if self._event_pub is not None:
            try:
                self._event_pub.put(line)
            except Exception:  # a failing event channel must not stop the controller
                pass

    # -- the run ---------------------------------------------------------------------------------

    def stop(self) -> None:
        """Asks the loop to finish at the next period (thread- and signal-safe)."""
        self._stop.set()
        if self._core is not None:
            self._core.stop()

    def run(self) -> AgentRecord:
        """Opens the Zenoh session, waits for the neighbours, runs the loop, returns the record
        (its ``outcome`` says how the run ended; an exception in the loop is kept in
        :attr:`error` and ends the run as ``"error"``).

        Raises
        ------
        ImportError
            Without the ``distributed`` extra.
        coopdmp.ConfigError
            In the secure mode, if this agent's certificate files are missing or wrong.
        StartTimeout
            If a neighbour was not heard from within the configured ``start_timeout``.
        """
        zenoh = import_zenoh()
        cfg = self.config
        session = zenoh.open(zenoh.Config.from_json5(json.dumps(cfg.zenoh_json(self.id))))
        try:
            pub = session.declare_publisher(
                cfg.state_key(self.id),
                express=True,
                congestion_control=zenoh.CongestionControl.DROP,
            )
            self._event_pub = session.declare_publisher(cfg.event_key(self.id))
            if cfg.security.mode == "unset":
                text = warning_text(self.id)
                self._event("insecure_links", detail=text)
                warnings.warn(text, InsecureLinksWarning, stacklevel=2)
            subs = [
                session.declare_subscriber(cfg.state_key(j), lambda sample, s=s: self._on_sample(s, sample))
                for s, j in enumerate(self.neighbours)
            ]
            try:
                if self._core is not None:
                    self._run_rust(pub)
                else:
                    self._run_python(pub)
            finally:
                self._flush_stop.set()
                if self._flusher is not None:
                    self._flusher.join(timeout=5.0)
                for s in subs:
                    s.undeclare()
                pub.undeclare()
                self._event_pub.undeclare()
                self._event_pub = None
        finally:
            session.close()
        return self.record()

    def _start_flusher(self) -> None:
        if self.record_path is not None and self._flusher is None:
            self._flusher = threading.Thread(target=self._flush_loop, name="record-flush", daemon=True)
            self._flusher.start()

    def _run_python(self, pub) -> None:
        """The Python loop: wait, steps, finish (see the module docs)."""
        self._wait_for_neighbours(pub)
        self._start_flusher()
        try:
            self.outcome = self._loop(pub)
        except Exception as err:
            self.error = err
            self.outcome = "error"
            try:
                self.agent.hold()
            except Exception:
                pass
            self._event("error", error=repr(err))
        self._finish(pub)

    def _run_rust(self, pub) -> None:
        """The Rust loop: starts it and the publisher, logs its events until it ends."""
        core = self._core
        assert core is not None
        core.start()
        publisher = threading.Thread(target=core.pump, args=(pub.put,), name="state-publisher", daemon=True)
        publisher.start()
        try:
            done = False
            while not done:
                done = core.wait(EVENT_POLL)
                self._drain()
        finally:
            core.stop()  # only acts if this thread is leaving early (an exception)
            outcome = core.join()
            self._drain()
            publisher.join(timeout=5.0)
        self.agent = core.agent
        self.start_wall = core.start_wall
        refused = {k: v for k, v in core.realtime.items() if v.startswith("refused")}
        if refused:
            self._event("realtime_refused", **refused)
        counts = core.counts()
        if counts["publish_failed"]:
            self._event("publish_failed", count=counts["publish_failed"], error=counts["publish_error"])
        if outcome == "start_timeout":
            raise StartTimeout(self._timeout_message(core.missing))
        self.outcome = outcome
        if outcome == "error":
            self.error = core.error

    def _drain(self) -> None:
        assert self._core is not None
        for ev in self._core.drain_events():
            self._emit(ev)
            if ev["event"] == "start":
                self._start_flusher()

    def _timeout_message(self, missing: list[int]) -> str:
        return (f"agent {self.id}: neighbours {missing} not heard from within "
                f"{self.config.start_timeout} s (endpoints: "
                f"{[self.config.agents[j].endpoint for j in missing]})")

    def _publish(self, pub, flags: int) -> None:
        a = self.agent
        pos = self.measure() if self.measure is not None else a.position
        pub.put(wire.pack(self.id, flags | (wire.HELD if a.held else 0), self.config.run_tag, a.steps,
                          time.time_ns(), a.time, pos, a.velocity))

    def _flush_loop(self) -> None:
        """Writes the partial record every record_flush s until the run ends (never raises)."""
        period = self.config.record_flush
        path = partial_path(self.record_path)
        while not self._flush_stop.wait(period):
            try:
                self.record(complete_rows=True).save(path)
            except Exception as err:
                self._event("flush_failed", error=repr(err))

    def _wait_for_neighbours(self, pub) -> None:
        deadline = time.monotonic() + self.config.start_timeout
        next_t = time.monotonic()
        while True:
            states = self._snapshot()
            now_ns = time.time_ns()
            heard = [s is not None and (now_ns - s.t_send_ns) * 1e-9 <= self.limit for s in states]
            ready = all(heard)
            # READY, or already running; a STOPPED neighbour has left the run and starts nobody.
            others_ready = all(s is not None and not s.flags & wire.STOPPED
                               and (s.flags & wire.READY or not s.flags & wire.WAITING)
                               for s in states)
            self._publish(pub, wire.WAITING | (wire.READY if ready else 0))
            if ready and others_ready and (self.start_at is None or time.time() >= self.start_at):
                break
            if self._stop.is_set():
                break
            if time.monotonic() > deadline:
                missing = [j for j, h in zip(self.neighbours, heard) if not h]
                self._event("start_timeout", missing=missing)
                raise StartTimeout(self._timeout_message(missing))
            next_t += self.dt
            pause = next_t - time.monotonic()
            if pause > 0:
                time.sleep(pause)
            else:
                next_t = time.monotonic()
        self.start_wall = time.time()
        self._event("start", neighbours=self.neighbours)

    def _loop(self, pub) -> str:
        """Runs the steps; returns the outcome (see the module docs)."""
        a, rec, dt, limit = self.agent, self._rec, self.dt, self.limit
        abort_after = self.config.abort_after
        held_since = None
        deg, n = len(self.neighbours), self.config.n_dims
        nb = np.zeros((deg, n))
        ages = np.zeros(deg)
        stale_since: list[int] = []
        t0 = time.monotonic()
        # A neighbour still WAITING this long after our start will not start with us: hold.
        # Measured from the fixed start, not from t0, which an overrun moves forward (a late
        # loop must not forget how long a neighbour has been waiting and resume with it).
        started = t0
        waiting_grace = max(limit, dt)
        catch_up = min(REANCHOR_PERIODS * dt, 0.5 * limit)
        for k in range(self.steps):
            deadline = t0 + k * dt
            pause = deadline - time.monotonic()
            if pause > 0:
                time.sleep(pause)
            woke = time.monotonic()
            late = woke - deadline
            if late > catch_up:
                self._event("overrun", late=round(late, 6))
                t0 += late
            if self._stop.is_set():
                self._event("stopped")
                return "stopped"
            states = self._snapshot()
            now_ns = time.time_ns()
            stale = []
            for s, st in enumerate(states):
                if st is None:
                    ages[s] = np.inf
                    stale.append(s)
                    continue
                ages[s] = (now_ns - st.t_send_ns) * 1e-9
                nb[s] = st.position
                if ages[s] > limit or st.flags & wire.STOPPED:
                    stale.append(s)
                elif st.flags & wire.WAITING and woke - started > waiting_grace:
                    stale.append(s)
            if stale and not a.held:
                a.hold()
                stale_since = stale
                self._event(
                    "hold",
                    stale=[
                        {
                            "neighbour": self.neighbours[s],
                            "age": round(float(ages[s]), 6),
                            "waiting": bool(states[s] is not None and states[s].flags & wire.WAITING),
                            "stopped": bool(states[s] is not None and states[s].flags & wire.STOPPED),
                        }
                        for s in stale
                    ],
                )
                held_since = woke
            elif not stale and a.held:
                a.resume()
                held_since = None
                self._event("resume", after=[self.neighbours[s] for s in stale_since])
            if held_since is not None and woke - held_since > abort_after:
                self._event("abort", held_for=round(woke - held_since, 6),
                            stale=[self.neighbours[s] for s in stale])
                return "aborted"
            r = rec.row()
            rec.t[r] = a.time
            rec.wall[r] = now_ns * 1e-9
            rec.lateness[r] = late
            rec.x[r] = a.position
            rec.v[r] = a.velocity
            rec.a[r] = a.acceleration
            rec.phase[r] = a.phase
            rec.held[r] = a.held
            rec.ages[r] = ages
            for s, st in enumerate(states):
                rec.seq[r, s] = -1 if st is None else st.seq
            measured = self.measure() if self.measure is not None else None
            a.step(dt, nb, measured)
            rec.coupling[r] = a.coupling
            self._publish(pub, 0)
            rec.busy[r] = time.monotonic() - woke
        if a.held:
            return "held"
        if self.config.kind == "discrete":
            off = float(np.abs(np.asarray(a.position) - self.me.goal).max())
            if off > self.config.goal_tolerance:
                self._event("short_of_goal", distance=round(off, 6))
                return "incomplete"
        return "complete"

    def _finish(self, pub) -> None:
        """Tells the neighbours how the run ended (see the module docs) and logs "end"."""
        if self.outcome == "complete":
            # Keep FINISHED fresh until every neighbour is done: one a few steps behind must not
            # see this agent go stale and hold at its very end.
            linger_end = time.monotonic() + self.config.abort_after + self.limit
            sent = 0
            while True:
                self._publish(pub, wire.FINISHED)
                sent += 1
                states = self._snapshot()
                done = all(st is not None and st.flags & (wire.FINISHED | wire.STOPPED) for st in states)
                if (done and sent >= 3) or time.monotonic() > linger_end:
                    break
                time.sleep(self.dt)
        else:
            for _ in range(3):
                try:
                    self._publish(pub, wire.STOPPED)
                except Exception:  # after an error the publisher may be what failed
                    pass
                time.sleep(self.dt)
        with self._lock:
            counts = [(b.received, b.dropped) for b in self._boxes]
            rejected = dict(self.rejected)
        self._event(
            "end",
            outcome=self.outcome,
            steps=self.agent.steps,
            held_steps=self.agent.held_steps,
            received=[c[0] for c in counts],
            dropped=[c[1] for c in counts],
            rejected=rejected,
        )

    def record(self, complete_rows: bool = False) -> AgentRecord:
        """The record of the run so far (``complete_rows``: without the row the loop may be
        writing, for a reader on another thread)."""
        if self._core is not None:
            # The Rust loop publishes only complete rows.
            got = self._core.record()
            rejected = dict(self._core.counts()["rejected"])
            arrays = {k: got[k] for k in ("t", "wall", "lateness", "busy", "x", "v", "a", "phase", "coupling",
                                          "held", "ages", "seq")}
            arrays["neighbours"] = np.asarray(self.neighbours, dtype=np.int64)
            arrays.update({k: got[k] for k in ("rx_neighbour", "rx_seq", "rx_latency")})
        else:
            arrays, rejected = self._python_arrays(complete_rows)
        meta = {
            "format": "coopdmp-agent-record/2",
            "agent": self.id,
            "run_id": self.config.run_id,
            "outcome": self.outcome,
            "partial": complete_rows,
            "rejected": rejected,
            "n_agents": self.config.n_agents,
            "n_dims": self.config.n_dims,
            "kind": self.config.kind,
            "dt": self.dt,
            "staleness_limit": self.limit,
            "start_wall": self.start_wall,
            "config": self.config.source,
            "inject": {"delay": self.me.inject.delay, "drop": self.me.inject.drop, "seed": self.me.inject.seed},
            "loop": self.loop,
        }
        return AgentRecord(meta, arrays, [dict(e) for e in list(self.events)])

    def _python_arrays(self, complete_rows: bool) -> tuple[dict, dict]:
        rec, r = self._rec, self._rec.rows
        if complete_rows:
            r = max(r - 1, 0)
        with self._lock:
            rx = list(self._rx)
            rejected = dict(self.rejected)
        arrays = {
            "t": rec.t[:r],
            "wall": rec.wall[:r],
            "lateness": rec.lateness[:r],
            "busy": rec.busy[:r],
            "x": rec.x[:r],
            "v": rec.v[:r],
            "a": rec.a[:r],
            "phase": rec.phase[:r],
            "coupling": rec.coupling[:r],
            "held": rec.held[:r],
            "ages": rec.ages[:r],
            "seq": rec.seq[:r],
            "neighbours": np.asarray(self.neighbours, dtype=np.int64),
            "rx_neighbour": np.asarray([m[0] for m in rx], dtype=np.int64),
            "rx_seq": np.asarray([m[1] for m in rx], dtype=np.int64),
            "rx_latency": np.asarray([m[2] for m in rx], dtype=float),
        }
        return arrays, rejected


def run_agent(
    config: TeamConfig,
    agent_id: int,
    *,
    duration: float | None = None,
    record: str | Path | None = None,
    start_at: float | None = None,
    measure: Callable[[], np.ndarray] | None = None,
    log: TextIO | None = sys.stderr,
    loop: str | None = None,
    spin_us: float = 100.0,
    priority: int | None = None,
) -> AgentRecord:
    """Runs one agent to the end and optionally writes its record (``.npz``, flushed partially
    while it runs, see the module docs).

    SIGTERM and SIGINT (in the main thread) end the loop at the next period (outcome
    ``"stopped"``: STOPPED published, the record still written). See :class:`AgentRunner` for the
    parameters.

    Returns
    -------
    AgentRecord
        Its ``outcome`` gives the exit status of ``coopdmp agent`` (:data:`EXIT_STATUS`).

    Raises
    ------
    Exception
        What the loop raised (outcome ``"error"``), after the record is written.
    """
    runner = AgentRunner(config, agent_id, duration=duration, start_at=start_at, measure=measure, log=log,
                         record=record, loop=loop, spin_us=spin_us, priority=priority)
    previous = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGTERM, signal.SIGINT):
            previous[sig] = signal.signal(sig, lambda *_: runner.stop())
    try:
        result = runner.run()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if record is not None:
        result.save(record)
        partial_path(record).unlink(missing_ok=True)
    if runner.error is not None:
        raise runner.error
    return result
