"""Issue 15: a core that cannot be made to crash, lie or hang.

One regression test per hole the probes found, named after it. The contract: every public call
either returns finite results or raises a documented error (a ``coopdmp.CoopDmpError``, a
``RuntimeError`` for an object in use by another thread, a ``TypeError`` for a Python argument of
the wrong kind); never a ``pyo3_runtime.PanicException`` (a ``BaseException`` that
``except Exception`` misses), never a silent NaN.
"""

import threading
import time

import numpy as np
import pytest

import coopdmp
from coopdmp import (
    CoopDmpError,
    CooperativeTeam,
    DiscreteDMP,
    Formation,
    LocalAgent,
    Lwpr,
    PeriodicDMP,
)

# --- panics across the boundary -----------------------------------------------------------------


def demo(n_dims=2, samples=60):
    t = np.linspace(0.0, 1.0, samples)
    return t, np.stack([0.1 * (k + 1) * t**2 for k in range(n_dims)], 1)


def objects():
    """One object of each main class, wired so that the constructors borrow the others."""
    d0, d1 = DiscreteDMP(2, 10), DiscreteDMP(2, 10)
    d0.fit(*demo())
    d1.fit(*demo())
    d1.reset(y0=[0.0, 0.5], goal=d0.goal + [0.0, 0.5])
    f = Formation.from_positions([d0.goal, d1.goal], edges=[(0, 1)])
    team = CooperativeTeam([d0, d1], f)
    p = PeriodicDMP.paper(2, 10)
    t = np.linspace(0, 4 * np.pi, 200)
    p.fit(t, np.stack([np.sin(t), np.cos(t)], 1), omega=1.0)
    agent = LocalAgent(d0, 0, f)
    lwpr = Lwpr()
    lwpr.update_batch(np.linspace(0, 1, 50), np.sin(np.linspace(0, 1, 50)))
    timeline = coopdmp.Timeline().push(0, 0.1, 0.2, [0.0, 1.0, 0.0])
    return dict(d0=d0, d1=d1, f=f, team=team, p=p, agent=agent, lwpr=lwpr, timeline=timeline)


def generic_calls(obj):
    """Every public attribute of ``obj``: read it, call it without arguments if it is a
    method, and write a readable property back with its own value."""
    calls = []
    for name in dir(obj):
        if name.startswith("_"):
            continue

        def call(name=name):
            value = getattr(obj, name)
            if callable(value):
                value()
            elif isinstance(getattr(type(obj), name, None), property) or hasattr(
                getattr(type(obj), name, None), "__set__"
            ):
                try:
                    setattr(obj, name, value)
                except AttributeError:  # read-only
                    pass

        calls.append(call)
    return calls


def specific_calls(o):
    """Calls that pass the objects as arguments (the borrow sites of constructors and io)."""
    return [
        lambda: CooperativeTeam([o["d0"], o["d1"]], o["f"]),
        lambda: LocalAgent(o["d0"], 0, o["f"]),
        lambda: LocalAgent(o["p"], 0, [(1, 0.5)]),
        lambda: coopdmp.to_json(o["team"]),
        lambda: coopdmp.to_json(o["d0"]),
        lambda: coopdmp.to_json(o["agent"]),
        lambda: coopdmp.to_json(o["lwpr"]),
        lambda: coopdmp.rollout_many([o["team"], o["d1"]], n_steps=5),
        lambda: o["team"].rollout(n_steps=5),
        lambda: o["d0"].rollout(n_steps=5),
        lambda: o["agent"].step(0.001, np.zeros((1, 2))),
        lambda: o["lwpr"].predict(0.5),
        lambda: o["lwpr"].update(0.5, 0.1),
        lambda: coopdmp.BeamScene(timeline=o["timeline"]),
        lambda: o["team"].local_agent(1),
    ]


def long_calls(o):
    """GIL-released calls that hold one object mutably for a while."""
    return [
        lambda: o["team"].rollout(dt=0.001, n_steps=200_000),
        lambda: o["d0"].rollout(dt=0.001, n_steps=300_000),
        lambda: o["d1"].rollout(dt=0.001, n_steps=300_000),
        lambda: o["p"].rollout(dt=0.001, n_steps=300_000),
        lambda: coopdmp.rollout_many([o["team"], o["d0"]], n_steps=100_000),
        lambda: o["lwpr"].update_batch(np.linspace(0, 1, 20_000), np.zeros(20_000)),
        lambda: o["d1"].fit(*demo(2, 20_000)),
    ]


DOCUMENTED = (CoopDmpError, RuntimeError, TypeError)


def hammer(seconds, n_threads=3):
    """Runs the long calls in one thread while ``n_threads`` threads drive every public method
    of every object; returns (calls made, outcome counts by exception class name)."""
    o = objects()
    calls = specific_calls(o)
    for obj in o.values():
        calls += generic_calls(obj)
    stop = threading.Event()
    counts = {}
    lock = threading.Lock()

    def record(kind):
        with lock:
            counts[kind] = counts.get(kind, 0) + 1

    def run(fn):
        try:
            fn()
            record("ok")
        except DOCUMENTED as e:
            record(type(e).__name__)
        except BaseException as e:  # a PanicException is a BaseException
            record("UNDOCUMENTED " + type(e).__module__ + "." + type(e).__name__ + ": " + str(e)[:80])

    def long_worker():
        i = 0
        while not stop.is_set():
            run(long_calls(o)[i % len(long_calls(o))])
            i += 1

    def worker(k):
        rng = np.random.default_rng(k)
        while not stop.is_set():
            run(calls[rng.integers(len(calls))])

    threads = [threading.Thread(target=long_worker)]
    threads += [threading.Thread(target=worker, args=(k,)) for k in range(n_threads)]
    for t in threads:
        t.start()
    time.sleep(seconds)
    stop.set()
    for t in threads:
        t.join()
    return counts


def check_hammer(seconds):
    counts = hammer(seconds)
    bad = {k: v for k, v in counts.items() if k.startswith("UNDOCUMENTED")}
    assert not bad, bad
    # The probe did collide: some calls found their object busy.
    assert counts.get("RuntimeError", 0) > 0, counts
    assert sum(counts.values()) > 100, counts


def test_concurrent_calls_during_a_rollout_never_panic():
    check_hammer(2.0)


@pytest.mark.slow
def test_concurrent_calls_during_a_rollout_never_panic_slow():
    check_hammer(60.0)


def test_borrowing_a_busy_argument_names_it():
    o = objects()
    d = o["d0"]
    started = threading.Event()

    def long():
        started.set()
        d.rollout(dt=0.001, n_steps=3_000_000)

    t = threading.Thread(target=long)
    t.start()
    started.wait()
    messages = []
    deadline = time.time() + 5
    while t.is_alive() and time.time() < deadline and len(messages) < 3:
        for call, name in (
            (lambda: CooperativeTeam([o["d1"], d], o["f"]), "dmps[1]"),
            (lambda: LocalAgent(d, 0, o["f"]), "dmp"),
            (lambda: coopdmp.to_json(d), "obj"),
        ):
            try:
                call()
            except RuntimeError as e:
                assert str(e).startswith(name + ": "), e
                assert "in use by another thread" in str(e), e
                messages.append(name)
            time.sleep(0.001)
    t.join()
    assert messages, "the rollout ended before any call found the DMP busy"
