"""The step from Python against the floor of a call from Python, in one run.

Measures, for the coupled 2 agents x 3 DoFs x 50 kernels team of ``compare_peers.py`` (and a
6-DoF DMP):

- the floor: an empty PyO3 method with ``step_into``'s arguments (``_CallFloor.noop``), the
  same with ``out`` checked and written (``_CallFloor.write``), and one returning three new
  (N, n) arrays as ``step`` does (``_CallFloor.three_arrays``);
- ``step`` (three new arrays per call) and ``step_into`` (written into one array the caller
  made), with and without a measured position;
- the Rust step alone, as a recorded rollout's time per step and an unrecorded one
  (``record_every`` = the whole run).

Run against a release build (``maturin develop --release`` or ``pip install .``):

    python benches/python_step.py [--repeat 9]

It prints each median in ns, the load average, and the ratio of each step to the floor.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import timeit
from pathlib import Path

import numpy as np

import coopdmp

sys.path.insert(0, str(Path(__file__).resolve().parent))
from compare_peers import coopdmp_team, demo  # noqa: E402


def per_call(stmt, env, calls, repeat, reset="team.reset()"):
    """Median over ``repeat`` runs of the time (ns) per ``stmt``, each run ``calls`` of them in
    blocks of 1000 after ``reset`` (the movements last 1 s: every step is mid-movement). The
    statement runs in a compiled loop (timeit), so the loop adds the same few ns to every row."""
    code = f"{reset}\nfor _ in block:\n    {stmt}"
    timer = timeit.Timer(code, globals={**env, "block": range(1000)})
    runs = timer.repeat(repeat=repeat, number=max(1, calls // 1000))
    return statistics.median(runs) / (max(1, calls // 1000) * 1000) * 1e9


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--number", type=int, default=20000)
    args = ap.parse_args()
    rep, num = args.repeat, args.number

    team = coopdmp_team()
    out = np.empty((3, team.n_agents, team.n_dims))
    measured = team.positions.copy()
    floor = coopdmp._core._CallFloor()

    t, y = demo(6, 1000, 1.0)
    dmp = coopdmp.DiscreteDMP(6, 50)
    dmp.fit(t, y)
    out6 = np.empty((3, 6))
    env = dict(team=team, out=out, measured=measured, floor=floor, dmp=dmp, out6=out6)

    jobs = [
        ("floor: empty method, step_into's arguments", "floor.noop(out, 0.001)"),
        ("floor: out checked and written", "floor.write(out, 0.001)"),
        ("floor: three new (2, 3) arrays returned", "floor.three_arrays(2, 3)"),
        ("team.step(dt)", "team.step(0.001)"),
        ("team.step_into(out, dt)", "team.step_into(out, 0.001)"),
        ("team.step(dt, measured)", "team.step(0.001, measured)"),
        ("team.step_into(out, dt, measured)", "team.step_into(out, 0.001, measured)"),
    ]
    rows = [(name, per_call(stmt, env, num, rep)) for name, stmt in jobs]
    # The Rust step alone: one rollout call of 1000 steps, all rows recorded or only the last.
    for name, every in (("every row recorded", 1), ("one row kept", 1000)):
        ns = per_call(f"team.rollout(0.001, 1000, record_every={every})", env, num // 1000, rep)
        rows.append((f"Rust step in a 1000-step rollout, {name}", ns / 1000))
    for name, stmt in (("DiscreteDMP 6-D step(dt)", "dmp.step(0.001)"),
                       ("DiscreteDMP 6-D step_into(out, dt)", "dmp.step_into(out6, 0.001)")):
        rows.append((name, per_call(stmt, env, num, rep, reset="dmp.reset()")))

    base = rows[0][1]
    print(f"coopdmp {coopdmp.__version__}, Python {platform.python_version()}, {platform.machine()}, "
          f"load average {os.getloadavg()[0]:.2f} (1 min) at the end; medians of {rep} runs of {num} calls")
    print(f"| {'what':<46} | {'ns per call':>11} | {'/ floor':>7} |")
    print(f"|{'-' * 48}|{'-' * 13}|{'-' * 9}|")
    for name, ns in rows:
        print(f"| {name:<46} | {ns:>11.0f} | {ns / base:>7.2f} |")


if __name__ == "__main__":
    main()
