"""LWPR benchmark: update and prediction cost in the Rust core (through one Python call per
batch), and fit quality and step cost of DMPs learned by LWPR against ridge and LWR.

Run from the repository root with a release build of the extension::

    maturin develop -r && python benches/bench_lwpr.py

Prints one table per question; record the output with the machine in benches/RESULTS-lwpr.md.
Timings are the best of several repeats (wall clock, one thread).
"""

from __future__ import annotations

import math
import platform
import time

import numpy as np

import coopdmp
from coopdmp import DiscreteDMP, Lwpr


def best_of(fn, repeats=5):
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def chirp_data(n, seed):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.0, 1.0, n)
    return x, np.sin(3 * math.pi * x**2) + 0.1 * rng.standard_normal(n)


def ridge_nmse(x, y, k, grid, truth):
    """Batch ridge on k normalised Gaussians over [0, 1] (the DMP's RBF representation)."""
    c = np.linspace(0.0, 1.0, k)
    h = -4.0 * math.log(0.5) * (k - 1) ** 2

    def feats(v):
        p = np.exp(-h * (v[:, None] - c[None, :]) ** 2)
        return p / p.sum(axis=1, keepdims=True)

    a = feats(x)
    g = a.T @ a
    g += 1e-9 * np.trace(g) / k * np.eye(k)
    w = np.linalg.solve(g, a.T @ y)
    return np.mean((feats(grid) @ w - truth) ** 2) / np.var(truth)


def table(title, header, rows):
    print(f"\n{title}\n")
    print("| " + " | ".join(header) + " |")
    print("|" + "|".join("---" for _ in header) + "|")
    for r in rows:
        print("| " + " | ".join(str(v) for v in r) + " |")


def regressor_costs():
    rows = []
    for n in (20_000, 200_000):
        x, y = chirp_data(n, 1)
        m = Lwpr(init_d=3000.0, w_prune=0.9)
        m.update_batch(x, y)  # warm: fields exist
        fields = m.n_fields

        def batch():
            m.update_batch(x, y)

        t_batch = best_of(batch, 3)
        xs, ys = x[:20_000].tolist(), y[:20_000].tolist()

        def single():
            for a, b in zip(xs, ys):
                m.update(a, b)

        t_single = best_of(single, 3)
        grid = np.linspace(0.0, 1.0, 100_000)
        t_pred = best_of(lambda: m.predict(grid), 3)
        rows.append(
            [
                n,
                fields,
                f"{1e9 * t_batch / n:.0f}",
                f"{1e9 * t_single / len(xs):.0f}",
                f"{1e9 * t_pred / len(grid):.0f}",
            ]
        )
    table(
        "LWPR regressor (1-D, sin(3 pi x^2) + N(0, 0.1^2)), ns per sample",
        ["samples", "fields", "update_batch", "update() from Python", "predict (array)"],
        rows,
    )


def regressor_quality():
    grid = np.linspace(0.0, 1.0, 501)
    truth = np.sin(3 * math.pi * grid**2)
    rows = []
    for seed in range(1, 8):
        x, y = chirp_data(20_000, seed)
        m = Lwpr(init_d=3000.0, w_prune=0.9)
        m.update_batch(x, y)
        e_lwpr = np.mean((m.predict(grid)[0] - truth) ** 2) / np.var(truth)
        e_ridge = ridge_nmse(x, y, m.n_fields, grid, truth)
        rows.append([seed, m.n_fields, f"{e_lwpr:.4f}", f"{e_ridge:.4f}", f"{e_lwpr / e_ridge:.2f}"])
    table(
        "nMSE on the noise-free function, 20 000 samples, one pass (ridge: same number of kernels)",
        ["seed", "fields", "LWPR", "ridge", "LWPR / ridge"],
        rows,
    )


def demo_2d(samples):
    t = np.linspace(0.0, 2.0, samples)
    u = t / 2.0
    mj = 10 * u**3 - 15 * u**4 + 6 * u**5
    y = np.column_stack(
        [
            0.1 + 0.5 * mj + 0.08 * np.sin(np.pi * u) ** 2 * np.sin(2 * np.pi * u),
            -0.2 + 0.3 * mj + 0.1 * np.sin(np.pi * u) ** 3,
        ]
    )
    return t, y


def dmp_quality():
    t, y = demo_2d(2001)
    rows = []
    for regression in ("ridge", "lwr", "lwpr", "stream"):
        dmp = DiscreteDMP(2, 50)
        if regression == "stream":

            def fit():
                dmp.begin_stream(duration=2.0)
                for i in range(len(t)):
                    dmp.stream_sample(t[i], y[i])
                dmp.end_stream()

        else:

            def fit():
                dmp.fit(t, y, regression=regression)

        t_fit = best_of(fit, 3)
        dmp.reset()
        roll = dmp.rollout(dt=1e-3, n_steps=len(t) - 1)
        err = np.sqrt(np.mean((roll.x - y) ** 2, axis=0)) / np.ptp(y, axis=0)

        def run():
            dmp.reset()
            dmp.rollout(dt=1e-3, n_steps=20_000)

        t_step = best_of(run, 3) / 20_000
        size = len(coopdmp.to_json(dmp))
        model = dmp.forcing_model
        fields = "/".join(str(m.n_fields) for m in dmp.lwpr_models) if model == "lwpr" else "50 kernels"
        rows.append(
            [
                regression,
                fields,
                f"{100 * err[0]:.2f} / {100 * err[1]:.2f}",
                f"{1e3 * t_fit:.1f}",
                f"{1e9 * t_step:.0f}",
                f"{size / 1024:.0f}",
            ]
        )
    table(
        "2-D discrete DMP, demo of 2 s at 1 kHz (2001 samples)",
        ["regression", "forcing", "path RMS % of range (x / y)", "fit ms", "step ns (rollout)", "JSON KiB"],
        rows,
    )


if __name__ == "__main__":
    print(f"coopdmp {coopdmp.__version__}, Python {platform.python_version()}, numpy {np.__version__}")
    print(f"{platform.machine()} {platform.processor() or ''}, {platform.system()} {platform.release()}")
    regressor_costs()
    regressor_quality()
    dmp_quality()
