"""A parameter sweep from Python: M coupled teams rolled out one by one against coopdmp.rollout_many.

Each team is the pair of ``compare_peers.py`` (2 agents x 3 DoFs x 50 kernels, coupling on), with
its own kappa; each rollout is 10 s at 1 kHz. Timed (median of ``--repeat`` runs, every team reset
before each run):

- ``loop``: ``[team.rollout(dt=1e-3, duration=10.0) for team in teams]``
- ``rollout_many threads=1``: the batch on one thread (its overhead against the loop)
- ``rollout_many threads=None``: the batch on all cores

It checks that every batch record equals the loop's bit for bit and prints the machine's core count,
the load average and, per job, the cores it actually got (process CPU time / wall time): on a shared
machine the speed-up depends on what else runs. Run it against
a release build::

    maturin develop --release   # or: pip install .
    python benches/batch_rollouts.py [--teams 64] [--repeat 5] [--record-every 10]
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import time

import numpy as np

import coopdmp


def pair(kappa: float) -> coopdmp.CooperativeTeam:
    t = np.linspace(0.0, 1.0, 1000)
    y = np.stack([np.sin((k + 1) * t) + 0.1 * k * t**2 for k in range(3)], axis=1)
    goals = np.array([y[-1], y[-1] + [0.0, 0.5, 0.0]])
    dmps = []
    for i in range(2):
        d = coopdmp.DiscreteDMP(3, 50)
        d.fit(t, y + [0.0, 0.5 * i, 0.0])
        dmps.append(d)
    formation = coopdmp.Formation.from_positions(goals, edges=[(0, 1)])
    team = coopdmp.CooperativeTeam(dmps, formation, kappa=kappa)
    # Start 5 cm off the formation so the coupling acts all along.
    team.reset(starts=[y[0], y[0] + [0.0, 0.55, 0.0]])
    return team


def minor_faults():
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt


def timed(fn, reset, repeat):
    """Medians over ``repeat`` runs of ``fn()``, each after ``reset()`` with the previous result
    freed: wall time, process CPU time / wall time (the cores the run actually got) and minor page
    faults (first touches of record memory the allocator did not have at hand); the last result."""
    walls, cores, faults, out = [], [], [], None
    for _ in range(repeat):
        out = None
        reset()
        f0, c0, t0 = minor_faults(), time.process_time(), time.perf_counter()
        out = fn()
        wall = time.perf_counter() - t0
        walls.append(wall)
        cores.append((time.process_time() - c0) / wall)
        faults.append(minor_faults() - f0)
    med = statistics.median
    return med(walls), med(cores), med(faults), out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--teams", type=int, default=64)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument(
        "--record-every",
        type=int,
        default=1,
        help="steps between recorded rows in every job (1: every row, 160 MB per sweep of 64)",
    )
    args = parser.parse_args()
    record_every = args.record_every
    teams = [pair(k) for k in np.linspace(0.0, 20.0, args.teams)]
    starts = [team.positions.copy() for team in teams]

    def reset():
        for team, start in zip(teams, starts):
            team.reset(starts=start)

    def loop():
        return [team.rollout(dt=1e-3, duration=10.0, record_every=record_every) for team in teams]

    def batch(threads):
        return lambda: coopdmp.rollout_many(
            teams, dt=1e-3, duration=10.0, threads=threads, record_every=record_every
        )

    cores = os.cpu_count()
    load_before = os.getloadavg()
    t_loop, c_loop, f_loop, ref = timed(loop, reset, args.repeat)
    t_one, c_one, f_one, one = timed(batch(1), reset, args.repeat)
    t_all, c_all, f_all, every = timed(batch(None), reset, args.repeat)
    load_after = os.getloadavg()
    fields = ("t", "x", "v", "a", "phase", "coupling")
    for out in (one, every):
        assert all(
            getattr(a, f).tobytes() == getattr(b, f).tobytes()
            for a, b in zip(out, ref)
            for f in fields
        ), "batch records differ from the loop's"

    print(f"coopdmp {coopdmp.__version__}, Python {platform.python_version()}, {cores} cores")
    print(f"load average before {load_before[0]:.2f}, after {load_after[0]:.2f} (1 min)")
    print(
        f"{args.teams} teams x 10 s at 1 kHz (2 agents x 3 DoFs x 50 kernels, coupled),"
        f" a row recorded every {record_every} steps ({len(ref[0].t)} rows per team)"
    )
    print(
        f"{'job':<28} {'median':>10} {'per team':>10} {'speed-up':>9} {'cores got':>10}"
        f" {'page faults':>12}"
    )
    for name, t, c, f in [
        ("loop of rollout()", t_loop, c_loop, f_loop),
        ("rollout_many threads=1", t_one, c_one, f_one),
        ("rollout_many threads=None", t_all, c_all, f_all),
    ]:
        print(
            f"{name:<28} {t * 1e3:>8.1f} ms {t / args.teams * 1e3:>7.2f} ms"
            f" {t_loop / t:>8.2f}x {c:>10.2f} {f:>12.0f}"
        )
    print("records: identical to the loop's, bit for bit")


if __name__ == "__main__":
    main()
