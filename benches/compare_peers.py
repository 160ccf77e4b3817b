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

The same three jobs for a pose (3-D position + unit quaternion w, x, y, z, 50 kernels per
component), on a 1000-sample pose demonstration at 1 kHz (0.999 s): coopdmp ``PoseDMP`` against
movement_primitives ``CartesianDMP`` (the only peer with orientations; pydmps has none, and
movement_primitives has no orientation-only DMP class, so ``QuaternionDMP`` has no peer here):

4. ``step()`` latency from Python: ``PoseDMP.step`` vs ``CartesianDMP.step`` (RK4 position and
   Euler quaternion step, Cython when its extension is built; the header says which ran).
5. A 10 s rollout at 1 kHz: ``PoseDMP.rollout`` vs ``CartesianDMP.open_loop(run_t=10)``.
6. Fitting: ``PoseDMP.fit`` (ridge and LWR) vs ``CartesianDMP.imitate``.

Before the table, both fitted pose DMPs are replayed open loop over the demonstration at 1 ms and
the largest position (m) and orientation (rad) error against the demonstration is printed, so that
both are timed on a movement they reproduce. Temporal conventions differ: coopdmp takes tau from
the demonstration's duration, while ``CartesianDMP`` keeps the ``execution_time`` of its
constructor (``imitate`` does not change it), so the peer is built with the demonstration's
duration, and with ``dt = int_dt = 1 ms`` (its default ``dt`` is 10 ms); its ``step`` advances its
own clock by ``dt`` and takes the state from the caller.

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


def pose_demo(samples=1000, dt=0.001):
    """A pose demonstration sampled at ``dt``, from rest to rest: positions (T, 3) and unit
    quaternions (T, 4), w, x, y, z, turning by about 1.3 rad about a changing axis."""
    t = np.arange(samples) * dt
    s = t / t[-1]
    mj = 10 * s**3 - 15 * s**4 + 6 * s**5  # minimum jerk, 0 -> 1
    bump = np.sin(np.pi * s) ** 2  # 0 -> 1 -> 0, at rest at both ends
    x = np.column_stack([0.4 * mj, 0.1 + 0.2 * bump, -0.3 * mj + 0.1 * bump])
    r = np.column_stack([0.3 + 0.8 * bump, -0.2 + 0.5 * mj, 0.1 + 1.2 * mj])  # rotation vector (rad)
    angle = np.linalg.norm(r, axis=1)
    q = np.column_stack([np.cos(angle / 2), r * (0.5 * np.sinc(angle / (2 * np.pi)))[:, None]])  # exp(r / 2)
    return t, x, q


def angle_between(q1, q2):
    """Rotation angle (rad) between rows of unit quaternions (w, x, y, z), either sign."""
    w = np.sum(q1 * q2, axis=1)
    v = q1[:, :1] * q2[:, 1:] - q2[:, :1] * q1[:, 1:] - np.cross(q1[:, 1:], q2[:, 1:])
    return 2.0 * np.arctan2(np.linalg.norm(v, axis=1), np.abs(w))


def mp_cartesian_step_functions():
    """Names of the step functions ``CartesianDMP`` uses by default (position, orientation)."""
    from movement_primitives.dmp import _cartesian_dmp, _dmp

    return _dmp.DEFAULT_DMP_STEP_FUNCTION, _cartesian_dmp.DEFAULT_CARTESIAN_DMP_STEP_FUNCTION


def pose_accuracy():
    """Max position (m) and orientation (rad) error of each library's open-loop replay of the
    pose demonstration at 1 ms against it; lines to print."""
    t, x, q = pose_demo()
    n = len(t)
    lines = []
    pose = coopdmp.PoseDMP(50)
    pose.fit(t, x, q)
    roll = pose.rollout(dt=0.001, n_steps=n - 1)
    lines.append(
        f"coopdmp PoseDMP: max position error {np.max(np.linalg.norm(roll['x'] - x, axis=1)):.2e} m, "
        f"max orientation error {np.max(angle_between(roll['q'], q)):.2e} rad"
    )
    try:
        from movement_primitives.dmp import CartesianDMP
    except ImportError:
        return lines
    cart = CartesianDMP(execution_time=t[-1], dt=0.001, n_weights_per_dim=50, int_dt=0.001)
    cart.imitate(t, np.hstack([x, q]))
    _, y = cart.open_loop()
    y = y[:n]  # np.arange(0, run_t + dt, dt) may give one sample more
    lines.append(
        f"movement_primitives CartesianDMP: max position error {np.max(np.linalg.norm(y[:, :3] - x, axis=1)):.2e} m, "
        f"max orientation error {np.max(angle_between(y[:, 3:], q)):.2e} rad"
    )
    return lines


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

    # --- 4.-6. the same jobs for a pose: position + unit quaternion, 50 kernels each ----------
    tp, xp, qp = pose_demo()
    yp = np.hstack([xp, qp])
    pose = coopdmp.PoseDMP(50)
    pose.fit(tp, xp, qp)

    def pose_step():
        if pose.time > 0.9:
            pose.reset()
        pose.step(0.001)

    rows.append(("pose step()", "coopdmp PoseDMP", timeit(pose_step, number=2000)))
    try:
        from movement_primitives.dmp import CartesianDMP
    except ImportError:
        CartesianDMP = None
    if CartesianDMP is not None:
        kind = "/".join(mp_cartesian_step_functions())
        cart = CartesianDMP(execution_time=tp[-1], dt=0.001, n_weights_per_dim=50, int_dt=0.001)
        cart.imitate(tp, yp)
        cstate = {"y": yp[0].copy(), "yd": np.zeros(6)}

        def cart_step():
            cstate["y"], cstate["yd"] = cart.step(cstate["y"], cstate["yd"])
            if cart.t > 0.9:
                cart.reset()
                cstate["y"], cstate["yd"] = yp[0].copy(), np.zeros(6)

        rows.append(("pose step()", f"movement_primitives CartesianDMP ({kind})", timeit(cart_step, number=500)))

    def pose_rollout():
        pose.reset()
        pose.rollout(dt=0.001, n_steps=10_000)

    rows.append(("pose 10 s rollout @ 1 kHz", "coopdmp PoseDMP", timeit(pose_rollout)))
    if CartesianDMP is not None:
        rows.append(
            (
                "pose 10 s rollout @ 1 kHz",
                f"movement_primitives CartesianDMP.open_loop ({kind})",
                timeit(lambda: cart.open_loop(run_t=10.0), repeat=3),
            )
        )

    for regression in ("ridge", "lwr"):
        pf = coopdmp.PoseDMP(50)
        rows.append(
            (
                "pose fit 1000x50",
                f"coopdmp PoseDMP.fit ({regression})",
                timeit(lambda: pf.fit(tp, xp, qp, regression=regression), number=20),
            )
        )
    if CartesianDMP is not None:
        cf = CartesianDMP(execution_time=tp[-1], dt=0.001, n_weights_per_dim=50, int_dt=0.001)
        rows.append(("pose fit 1000x50", "movement_primitives CartesianDMP.imitate", timeit(lambda: cf.imitate(tp, yp), number=5)))
    return rows


def main():
    rows = run()
    print(f"# coopdmp {coopdmp.__version__} vs peers; Python {platform.python_version()}, {platform.machine()}")
    print(f"# {platform.processor() or platform.platform()}")
    try:
        pos_step, rot_step = mp_cartesian_step_functions()
        from movement_primitives import dmp_fast  # noqa: F401  (the Cython extension)
    except ImportError as e:
        print(f"# movement_primitives Cython extension: not importable ({e})")
    else:
        print(f"# movement_primitives Cython extension: imported; default steps {pos_step} (position), {rot_step} (quaternion)")
    print("# pose replay of the demonstration, open loop at 1 ms:")
    for line in pose_accuracy():
        print(f"#   {line}")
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
