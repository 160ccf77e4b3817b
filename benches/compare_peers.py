"""coopdmp against movement_primitives and pydmps on the same jobs, in one run.

Jobs (each library on the closest equivalent it has):

1. ``step()`` latency from Python: coopdmp's cooperative team (2 agents x 3 DoFs x 50 kernels,
   coupling on) and a single 6-DoF DMP; movement_primitives ``DMP`` (6 DoFs, 50 weights, Cython
   step) and ``DualCartesianDMP`` with ``CouplingTermDualCartesianDistance`` (two 3-D positions
   plus orientations, the closest to a coupled pair); pydmps ``DMPs_discrete`` (6 DoFs, 50 kernels).
2. A 10 s rollout at 1 kHz: coopdmp's coupled 2 x 3 team in one call; movement_primitives
   ``DualCartesianDMP.open_loop`` with the distance coupling; pydmps ``rollout`` (uncoupled, 6 DoFs).
3. Fitting 6 DoFs x 1000 samples x 50 kernels: coopdmp ``DiscreteDMP.fit`` (ridge and LWR);
   movement_primitives ``DMP.imitate``; pydmps ``imitate_path``.

Run it in an environment with all three installed (the peers are not coopdmp dependencies):

    python3 -m venv .venv-bench && . .venv-bench/bin/activate
    pip install numpy scipy cython setuptools wheel pytransform3d
    pip install --no-build-isolation movement-primitives pydmps
    pip install .          # coopdmp, release build
    python benches/compare_peers.py

It prints a table of median times and the ratio peer / coopdmp (> 1: coopdmp is faster).
"""

from __future__ import annotations

import platform
import statistics
import sys
import time

import numpy as np

import coopdmp


def timeit(fn, repeat=7, number=1):
    """Median over ``repeat`` runs of the time per call (s), each run ``number`` calls."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times)


def demo(n_dims=6, samples=1000, duration=1.0):
    t = np.linspace(0.0, duration, samples)
    y = np.stack([np.sin((k + 1) * t) + 0.1 * k * t**2 for k in range(n_dims)], axis=1)
    return t, y


def coopdmp_team():
    t, y = demo(3, 1000, 1.0)
    goals = np.array([y[-1], y[-1] + [0.0, 0.5, 0.0]])
    dmps = []
    for i in range(2):
        d = coopdmp.DiscreteDMP(3, 50)
        d.fit(t, y + [0.0, 0.5 * i, 0.0])
        dmps.append(d)
    formation = coopdmp.Formation.from_positions(goals, edges=[(0, 1)])
    return coopdmp.CooperativeTeam(dmps, formation)


def run():
    rows = []  # (job, library, seconds)
    t, y = demo()

    # --- 1. step latency ------------------------------------------------------------------
    team = coopdmp_team()

    def team_step():
        if team.time > 0.9:
            team.reset()
        team.step(0.001)

    rows.append(("step()", "coopdmp CooperativeTeam 2x3, coupled", timeit(team_step, number=2000)))
    single = coopdmp.DiscreteDMP(6, 50)
    single.fit(t, y)

    def single_step():
        if single.time > 0.9:
            single.reset()
        single.step(0.001)

    rows.append(("step()", "coopdmp DiscreteDMP 6-D", timeit(single_step, number=2000)))

    try:
        from movement_primitives.dmp import DMP, CouplingTermDualCartesianDistance, DualCartesianDMP
    except ImportError:
        DMP = None
    if DMP is not None:
        mp = DMP(n_dims=6, execution_time=1.0, dt=0.001, n_weights_per_dim=50, int_dt=0.001)
        mp.imitate(t, y)
        mp.configure(start_y=y[0], goal_y=y[-1])
        state = {"y": y[0].copy(), "yd": np.zeros(6)}

        def mp_step():
            state["y"], state["yd"] = mp.step(state["y"], state["yd"])
            if mp.t > 0.9:
                mp.reset()

        rows.append(("step()", "movement_primitives DMP 6-D (cython)", timeit(mp_step, number=500)))

        dual = DualCartesianDMP(execution_time=10.0, dt=0.001, n_weights_per_dim=50, int_dt=0.001)
        pose = np.zeros((1000, 14))
        pose[:, :3] = y[:, :3]
        pose[:, 3] = 1.0
        pose[:, 7:10] = y[:, :3] + [0.0, 0.5, 0.0]
        pose[:, 10] = 1.0
        dual.imitate(np.linspace(0, 10.0, 1000), pose)
        dual.configure(start_y=pose[0], goal_y=pose[-1])
        coupling = CouplingTermDualCartesianDistance(desired_distance=0.5, lf=(1.0, 1.0))
        dstate = {"y": pose[0].copy(), "yd": np.zeros(12)}

        def dual_step():
            dstate["y"], dstate["yd"] = dual.step(dstate["y"], dstate["yd"], coupling_term=coupling)
            if dual.t > 9.9:
                dual.reset()

        rows.append(
            ("step()", "movement_primitives DualCartesianDMP + distance coupling", timeit(dual_step, number=200))
        )
    try:
        import pydmps.dmp_discrete
    except ImportError:
        pydmps = None
    else:
        pd = pydmps.dmp_discrete.DMPs_discrete(n_dmps=6, n_bfs=50, dt=0.001)
        pd.imitate_path(y_des=y.T)
        pd.reset_state()

        def pd_step():
            pd.step()
            if pd.cs.x < 0.02:
                pd.reset_state()

        rows.append(("step()", "pydmps DMPs_discrete 6-D", timeit(pd_step, number=500)))

    # --- 2. 10 s rollout at 1 kHz ---------------------------------------------------------
    def team_rollout():
        team.reset()
        team.rollout(dt=0.001, n_steps=10_000)

    rows.append(("10 s rollout @ 1 kHz", "coopdmp CooperativeTeam 2x3, coupled", timeit(team_rollout)))
    if DMP is not None:

        def dual_rollout():
            dual.reset()
            dual.open_loop(coupling_term=coupling)

        rows.append(
            ("10 s rollout @ 1 kHz", "movement_primitives DualCartesianDMP + coupling", timeit(dual_rollout, repeat=3))
        )
    if pydmps is not None:
        pd10 = pydmps.dmp_discrete.DMPs_discrete(n_dmps=6, n_bfs=50, dt=0.001)
        pd10.imitate_path(y_des=y.T)

        def pd_rollout():
            pd10.reset_state()
            pd10.rollout(timesteps=10_000)

        rows.append(("10 s rollout @ 1 kHz", "pydmps DMPs_discrete 6-D (uncoupled)", timeit(pd_rollout, repeat=3)))

    # --- 3. fitting 6 x 1000 x 50 ---------------------------------------------------------
    for regression in ("ridge", "lwr"):
        d = coopdmp.DiscreteDMP(6, 50)
        rows.append(
            ("fit 6x1000x50", f"coopdmp DiscreteDMP.fit ({regression})", timeit(lambda: d.fit(t, y, regression=regression), number=20))
        )
    if DMP is not None:
        m = DMP(n_dims=6, execution_time=1.0, dt=0.001, n_weights_per_dim=50)
        rows.append(("fit 6x1000x50", "movement_primitives DMP.imitate", timeit(lambda: m.imitate(t, y), number=5)))
    if pydmps is not None:
        p = pydmps.dmp_discrete.DMPs_discrete(n_dmps=6, n_bfs=50, dt=0.001)
        rows.append(("fit 6x1000x50", "pydmps imitate_path", timeit(lambda: p.imitate_path(y_des=y.T), number=5)))
    return rows


def main():
    rows = run()
    print(f"# coopdmp {coopdmp.__version__} vs peers; Python {platform.python_version()}, {platform.machine()}")
    print(f"# {platform.processor() or platform.platform()}")
    print()
    print(f"| job | library | median time | ratio vs coopdmp |")
    print(f"|---|---|---|---|")
    base = {}
    for job, lib, sec in rows:
        if lib.startswith("coopdmp") and job not in base:
            base[job] = sec
        ratio = sec / base[job]
        unit = f"{sec * 1e6:.2f} us" if sec < 1e-3 else f"{sec * 1e3:.2f} ms"
        print(f"| {job} | {lib} | {unit} | {ratio:.1f}x |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
