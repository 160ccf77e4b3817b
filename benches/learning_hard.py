"""Reproduction of the hard demonstration set (tests/demos_hard.py): coopdmp against movement_primitives.

Every demonstration is fitted with 50 kernels and replayed open loop from its own start to its
own goal at its own sampling times; the error is the RMS over time of the position error divided
by the demonstration's largest per-axis range. Reported per variant: mean and worst error over
the set (and which demonstration is worst), and the fit time of the whole set.

coopdmp runs in this interpreter. movement_primitives is not a dependency of coopdmp: it runs in
a separate interpreter (``--peer-python``, a venv holding ``movement-primitives`` and numpy), in a
subprocess of this script that imports only numpy, movement_primitives and tests/demos_hard.py.

Replay settings, the same for both libraries: start = first sample, goal = last sample, the
library's own initial velocity after fitting, integration with steps of at most 1 ms
(movement_primitives: its default ``int_dt = 0.001`` with RK4; coopdmp: RK4 with
``ceil(dt / 1 ms)`` substeps).

Usage::

    python benches/learning_hard.py --peer-python /work/venv-peers/bin/python [--markdown]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))

import demos_hard  # noqa: E402

N_BASIS = 50


def substeps_for(rate: float) -> int:
    return max(1, math.ceil((1.0 / rate) / 1e-3 - 1e-9))


def coopdmp_variant(formulation: str, regression: str, demos, **fit_kwargs):
    """(errors per demo, total fit seconds) of one coopdmp variant."""
    import coopdmp

    errors, fit_s = [], 0.0
    for d in demos:
        dmp = coopdmp.DiscreteDMP(
            2, N_BASIS, formulation=formulation, scheme="rk4", substeps=substeps_for(d.rate)
        )
        t0 = time.perf_counter()
        if regression == "lwpr-stream":
            dmp.begin_stream(duration=float(d.t[-1] - d.t[0]))
            for ti, yi in zip(d.t, d.y):
                dmp.stream_sample(float(ti), yi)
            dmp.end_stream()
        else:
            dmp.fit(d.t, d.y, regression=regression, **fit_kwargs)
        fit_s += time.perf_counter() - t0
        r = dmp.rollout(dt=1.0 / d.rate, n_steps=len(d.t) - 1)
        errors.append(demos_hard.relative_rms(d.y, np.asarray(r.x)))
    return errors, fit_s


def mp_variant(demos):
    """(errors per demo, total fit seconds) of movement_primitives' DMP with its defaults."""
    from movement_primitives.dmp import DMP

    errors, fit_s = [], 0.0
    for d in demos:
        dt = 1.0 / d.rate
        dmp = DMP(n_dims=2, execution_time=float(d.t[-1]), dt=dt, n_weights_per_dim=N_BASIS)
        t0 = time.perf_counter()
        dmp.imitate(d.t, d.y)
        fit_s += time.perf_counter() - t0
        dmp.configure(start_y=d.y[0], goal_y=d.y[-1])
        _, y = dmp.open_loop()
        m = min(len(y), len(d.t))
        errors.append(demos_hard.relative_rms(d.y[:m], y[:m]))
    return errors, fit_s


def summary(name, demos, errors, fit_s):
    i = int(np.argmax(errors))
    return {
        "variant": name,
        "mean": float(np.mean(errors)),
        "worst": float(errors[i]),
        "worst_demo": demos[i].name,
        "fit_s": fit_s,
        "errors": [float(e) for e in errors],
    }


COOPDMP_VARIANTS = [
    (f"coopdmp {f}, {r}", f, r)
    for f in ("paper", "pastor2009", "ijspeert2013")
    for r in ("ridge", "lwr", "lwpr", "lwpr-stream")
]


def run_coopdmp(demos, variants=COOPDMP_VARIANTS):
    rows = []
    for name, f, r in variants:
        errors, fit_s = coopdmp_variant(f, r, demos)
        rows.append(summary(name, demos, errors, fit_s))
    return rows


def generalisation(demos, formulation, regression="ridge"):
    """How the replayed path moves when the goal moves by 10 % of the extent.

    For each demonstration: the replay to its own goal, then to the goal moved by 10 % of the
    largest per-axis range along the start-goal direction and across it (perpendicular; along
    x when start and goal nearly coincide). Returned per direction: the mean and worst over the
    set of the RMS (over time) displacement of the path divided by the goal's displacement
    (a path that follows the goal rigidly gives 1, one that bends towards it gradually less;
    the same number for every formulation would mean they generalise alike) and the worst of
    the largest displacement divided by the goal's.
    """
    import coopdmp

    out = {}
    for direction in ("along", "across"):
        rms, peak = [], []
        for d in demos:
            dmp = coopdmp.DiscreteDMP(2, N_BASIS, formulation=formulation, scheme="rk4", substeps=2)
            dmp.fit(d.t, d.y, regression=regression)
            y0, g = d.y[0], d.y[-1]
            v0 = np.asarray(dmp.velocity)
            n = len(d.t) - 1
            base = np.asarray(dmp.rollout(dt=1.0 / d.rate, n_steps=n).x)
            ext = float(np.max(np.ptp(d.y, axis=0)))
            e = g - y0
            e = e / np.linalg.norm(e) if np.linalg.norm(e) > 0.05 * ext else np.array([1.0, 0.0])
            if direction == "across":
                e = np.array([-e[1], e[0]])
            dg = 0.1 * ext * e
            dmp.reset(y0=y0, goal=g + dg, velocity=v0)
            moved = np.asarray(dmp.rollout(dt=1.0 / d.rate, n_steps=n).x)
            disp = np.linalg.norm(moved - base, axis=1) / np.linalg.norm(dg)
            rms.append(float(np.sqrt(np.mean(disp**2))))
            peak.append(float(disp.max()))
        out[direction] = (float(np.mean(rms)), float(np.max(rms)), float(np.max(peak)))
    return out


def run_peer(python: str, fast: bool):
    cmd = [python, os.path.abspath(__file__), "--peer-only"] + (["--fast"] if fast else [])
    out = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def markdown(rows, command):
    lines = [
        f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        f"Command: `{command}`",
        "",
        "| variant | mean rel. RMS | worst | worst demo | fit, all (s) |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['variant']} | {100 * r['mean']:.3f} % | {100 * r['worst']:.2f} % "
            f"| {r['worst_demo']} | {r['fit_s']:.3f} |"
        )
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--peer-python", help="interpreter with movement_primitives installed")
    ap.add_argument("--peer-only", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--fast", action="store_true", help="the CI subset (demos_hard.fast_set)")
    ap.add_argument("--markdown", action="store_true")
    ap.add_argument("--json", help="write every error to this file")
    ap.add_argument(
        "--generalise", action="store_true", help="goal moved by 10 %% of the extent, per formulation"
    )
    args = ap.parse_args()
    demos = demos_hard.fast_set() if args.fast else demos_hard.hard_set()
    if args.peer_only:
        errors, fit_s = mp_variant(demos)
        print(json.dumps([summary("movement_primitives DMP", demos, errors, fit_s)]))
        return
    if args.generalise:
        print("| formulation | goal moved | RMS path shift / goal shift, mean | worst | peak, worst |")
        print("|---|---|---|---|---|")
        for f in ("paper", "pastor2009", "ijspeert2013"):
            for direction, (m, w, p) in generalisation(demos, f).items():
                print(f"| {f} | {direction} | {m:.2f} | {w:.2f} | {p:.2f} |")
        return
    rows = []
    if args.peer_python:
        rows += run_peer(args.peer_python, args.fast)
    rows += run_coopdmp(demos)
    command = "python benches/learning_hard.py " + " ".join(sys.argv[1:])
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    if args.markdown:
        print(markdown(rows, command))
    else:
        for r in rows:
            print(
                f"{r['variant']:40s} mean {100 * r['mean']:7.3f} %  worst {100 * r['worst']:7.2f} % "
                f"({r['worst_demo']})  fit {r['fit_s']:.3f} s"
            )


if __name__ == "__main__":
    main()
