"""The Rust agent loop (issue 20: "no Python call inside a tick, the tick never waits on the
GIL"), through its binding :class:`coopdmp.AgentLoop` and the runner.

The claim is checked by behaviour, not by a timing threshold: while a Python thread holds the GIL
for 200 ms in a tight pure-Python loop (the interpreter's switch interval raised so that it does
not hand the GIL over), the Rust loop's tick counter advances by about 200 ticks at 1 kHz, while a
Python thread that ticks with ``time.sleep`` (as the Python loop does) does not advance at all; the
publisher, which needs the GIL to call Zenoh, falls behind (its messages are overwritten, newest
first), the tick does not. The Rust-side lifecycle itself is tested on a manual clock in
``tests/distributed.rs``; the three-agent runs in ``tests/test_distributed*.py`` run this loop.
"""

from __future__ import annotations

import sys
import threading
import time

import numpy as np
import pytest

from coopdmp import AgentLoop, CooperativeTeam, DiscreteDMP, Formation, InvalidArgumentError
from coopdmp.distributed import wire


def two_agents():
    dmps = []
    for i in range(2):
        d = DiscreteDMP(2, 20, tau=2.0)
        d.reset(start=[0.5 * i, 0.0], goal=[0.5 * i + 0.5, 0.0])
        dmps.append(d)
    goals = np.array([d.goal for d in dmps])
    return CooperativeTeam(dmps, Formation.from_positions(goals, edges=[(0, 1)]))


def lone_agent():
    d = DiscreteDMP(2, 20, tau=2.0)
    d.reset(start=[0.0, 0.0], goal=[0.5, 0.0])
    return CooperativeTeam([d], Formation.from_edges(1, 2, [])).local_agent(0)


def holding_the_gil(seconds: float, read):
    """``read()`` before and after ``seconds`` of pure Python that lets no other Python thread
    run (the switch interval raised, after a short sleep so that every waiting thread waits
    under the new interval); returns both readings and the seconds spun."""
    old = sys.getswitchinterval()
    sys.setswitchinterval(100.0)
    try:
        time.sleep(0.02)
        before, t0 = read(), time.perf_counter()
        end = t0 + seconds
        while time.perf_counter() < end:
            pass
        return before, read(), time.perf_counter() - t0
    finally:
        sys.setswitchinterval(old)


def test_the_rust_tick_runs_while_a_python_thread_holds_the_gil():
    loop = AgentLoop(lone_agent(), rate=1000.0, steps=3000, run_tag=1, sleep="sleep")
    put = []
    publisher = threading.Thread(target=loop.pump, args=(put.append,), daemon=True)
    python_ticks = [0]
    stop = threading.Event()

    def python_ticker():  # what a tick of the Python loop needs: the GIL after each sleep
        while not stop.is_set():
            python_ticks[0] += 1
            time.sleep(0.001)

    ticker = threading.Thread(target=python_ticker, daemon=True)
    loop.start()
    publisher.start()
    ticker.start()
    try:
        deadline = time.monotonic() + 10.0
        while loop.ticks < 100 and time.monotonic() < deadline:
            time.sleep(0.01)
        assert loop.ticks >= 100, "the loop did not start"
        before, after, held = holding_the_gil(0.2, lambda: (loop.ticks, python_ticks[0], loop.counts()))
        (rust0, python0, counts0), (rust1, python1, counts) = before, after
    finally:
        stop.set()
        loop.stop()
        loop.join()
        publisher.join(timeout=5)
    # About one tick per millisecond held (half of it on a loaded machine: a late Rust loop
    # catches up within 50 ms, and re-anchors past that); the Python ticker got no GIL.
    assert rust1 - rust0 >= 0.5 * held * 1000, (rust1 - rust0, held)
    assert python1 - python0 <= 1, (python1 - python0)
    # The publisher needs the GIL to call put: it took at most a message or two meanwhile, the
    # rest were overwritten by newer states, none queued.
    assert counts["written"] - counts0["written"] >= 0.5 * held * 1000
    assert counts["taken"] - counts0["taken"] <= 1
    assert counts["overwritten"] - counts0["overwritten"] >= 0.4 * held * 1000, counts
    assert not publisher.is_alive() and loop.join() == "stopped"


def test_a_lone_agent_runs_to_its_end_and_records_every_step():
    loop = AgentLoop(lone_agent(), rate=1000.0, steps=200, run_tag=7, goal_tolerance=0.01)
    got = []
    publisher = threading.Thread(target=loop.pump, args=(got.append,), daemon=True)
    loop.start()
    publisher.start()
    assert loop.wait(30.0)
    # 0.2 s of a 2 s movement: off the goal.
    assert loop.join() == "incomplete" and loop.error is None and loop.missing == []
    publisher.join(timeout=5)
    events = [e["event"] for e in loop.drain_events()]
    assert events == ["start", "short_of_goal", "end"]
    rec = loop.record()
    assert rec["x"].shape == (200, 2) and rec["seq"].shape == (200, 0) and not rec["held"].any()
    np.testing.assert_array_equal(rec["t"], np.arange(200) * 0.001)
    assert (rec["lateness"] >= 0).all() and (rec["busy"] >= 0).all()
    assert loop.agent.steps == 200 and loop.timing()["ticks"] == 200
    # What the publisher sent is what the record says: the last state, STOPPED.
    last = wire.unpack(got[-1])
    assert last.flags & wire.STOPPED and last.seq == 200 and last.run == 7
    assert loop.counts()["taken"] == len(got)


def test_received_states_pass_the_guard_and_bad_ones_are_counted_by_reason():
    team = two_agents()
    loop = AgentLoop(team.local_agent(0), rate=1000.0, steps=5000, run_tag=5, staleness_limit=0.5)
    loop.start()
    try:
        now = time.time_ns()
        good = wire.pack(1, wire.WAITING | wire.READY, 5, 0, now, 0.0, [0.5, 0.0], [0.0, 0.0])
        loop.receive(0, good, now)
        loop.receive(0, wire.pack(0, 0, 5, 0, now, 0.0, [0.5, 0.0], [0.0, 0.0]), now)  # forged id
        loop.receive(0, b"garbage", now)
        loop.intake_failed(0, "RuntimeError('boom')", now)
        deadline = time.monotonic() + 10.0
        while loop.ticks < 20 and time.monotonic() < deadline:
            time.sleep(0.01)
            fresh = time.time_ns()
            seq = loop.ticks
            loop.receive(0, wire.pack(1, 0, 5, seq, fresh, 0.0, [0.5, 0.0], [0.0, 0.0]), fresh)
        assert loop.ticks >= 20
    finally:
        loop.stop()
    assert loop.join() == "stopped"
    counts = loop.counts()
    assert counts["rejected"] == {"forged_id": 1, "malformed": 1, "error": 1}, counts
    events = loop.drain_events()
    rejected = {e["reason"] for e in events if e["event"] == "rejected"}
    assert rejected == {"forged_id", "malformed", "error"}
    rec = loop.record()
    assert (rec["seq"] >= 0).all() and np.isfinite(rec["ages"]).all()
    assert rec["rx_neighbour"].tolist() == [1] * counts["received"][0]


def test_the_loop_choice_is_checked():
    from coopdmp.distributed import AgentRunner, parse, write

    config = parse(write(CooperativeTeam([lone_agent_dmp()], Formation.from_edges(1, 2, [])),
                         ["tcp/127.0.0.1:7999"], security="none"))
    with pytest.raises(InvalidArgumentError, match="loop: expected one of"):
        AgentRunner(config, 0, loop="c++")
    with pytest.raises(InvalidArgumentError, match="measure: expected None with loop='rust'"):
        AgentRunner(config, 0, loop="rust", measure=lambda: np.zeros(2))
    with pytest.raises(InvalidArgumentError, match="priority: expected None with loop='python'"):
        AgentRunner(config, 0, loop="python", priority=80)
    assert AgentRunner(config, 0).loop == "rust"
    # SCHED_FIFO 80 asked for by default (granted where allowed), 0: not asked.
    assert AgentRunner(config, 0).priority == 80 and AgentRunner(config, 0, priority=0).priority is None
    assert AgentRunner(config, 0, measure=lambda: np.zeros(2)).loop == "python"
    loop = AgentLoop(lone_agent(), rate=1000.0, steps=10, run_tag=1)
    with pytest.raises(InvalidArgumentError, match="join: expected a started loop"):
        loop.join()
    loop.start()
    with pytest.raises(InvalidArgumentError, match="start: expected a loop not started yet"):
        loop.start()
    assert loop.join() == "complete"  # no goal_tolerance given: no goal check


def lone_agent_dmp():
    d = DiscreteDMP(2, 20, tau=2.0)
    d.reset(start=[0.0, 0.0], goal=[0.5, 0.0])
    return d
