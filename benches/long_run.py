"""One simulated hour at 1 kHz of a coupled periodic pair: nothing drifts.

Two PeriodicDMPs (paper preset: alpha = 5, beta = 0.01, Omega = 1 rad/s, 25 kernels) learned from
0.2 m cosines about baselines 0 and 0.5 m, coupled by one edge d_12 = 0.5 m, kappa = eta = 1, the
phase synchronisation extension on (sync = 20), stepped 3.6 million times at dt = 1 ms in 60 s
rollouts. Per simulated minute it prints agent 0's amplitude (error relative to the learned
one), its baseline and period over whole cycles, the largest phase difference and the largest
coupling term. A second run starts agent 1 0.3 rad ahead so the coupling has work to do.

Run with a release build (``maturin develop -r`` or ``pip install .``):

    python benches/long_run.py            # one hour
    python benches/long_run.py --minutes 2
"""

import argparse
import datetime
import os
import platform
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
from test_reliability import long_run  # noqa: E402 - the test's scenario, one definition


def report(title, minutes, **kw):
    t0 = time.perf_counter()
    learned, rows = long_run(minutes, **kw)
    wall = time.perf_counter() - t0
    print(f"\n## {title}\n")
    print(f"learned amplitude {learned:.9f} m; {len(rows)} simulated minutes in {wall:.1f} s wall\n")
    print("| minute | amplitude error (rel) | baseline (m) | period (s) | max phase diff (rad) | max c (m) |")
    print("|---:|---:|---:|---:|---:|---:|")
    for i, r in enumerate(rows):
        if i < 3 or i % 10 == 9 or i == len(rows) - 1:
            print(
                f"| {i + 1} | {(r['amp'] - learned) / learned:+.2e} | {r['base']:+.9f} | "
                f"{r['period']:.6f} | {r['dphi']:.2e} | {r['max_c']:.2e} |"
            )
    worst = max(abs(r["amp"] - learned) / learned for r in rows)
    dphi = max(r["dphi"] for r in rows[1:] or rows)
    drift_b = max(abs(r["base"] - rows[-1]["base"]) for r in rows[len(rows) // 2 :])
    drift_p = max(abs(r["period"] - rows[-1]["period"]) for r in rows[len(rows) // 2 :])
    print(
        f"\nworst amplitude error {worst:.2e} (rel); largest phase difference after minute 1 "
        f"{dphi:.2e} rad; baseline / period spread over the second half {drift_b:.2e} m / "
        f"{drift_p:.2e} s"
    )
    return wall


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=60.0)
    args = ap.parse_args()
    import coopdmp

    print("# coopdmp long run")
    print(f"\ndate {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M UTC}; "
          f"machine {platform.node()} ({platform.machine()}, {os.cpu_count()} cores, "
          f"{platform.python_implementation()} {platform.python_version()}); coopdmp "
          f"{coopdmp.__version__}; command: python benches/long_run.py --minutes {args.minutes:g}")
    report("In phase from the start", args.minutes)
    report("Agent 1 started 0.3 rad ahead", args.minutes, phase_offset=0.3)


if __name__ == "__main__":
    main()
