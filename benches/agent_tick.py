"""Tick lateness of the agent's Python loop against its Rust loop, side by side, under the same load.

Two teams of two agents each (a planar pair on one edge, ``--rate`` Hz, loopback Zenoh, plain
TCP) run at the same time, one team with ``coopdmp agent --loop python``, the other with
``--loop rust`` (the default: sleep, then spin the last 100 us, the loop's thread at
``SCHED_FIFO`` 80 where the system allows it): four processes sharing the machine for the same
seconds, so both loops see the same load. More teams may run beside them or instead
(``--variants``, the first is the reference of the ratio column): ``rust-other``, the Rust loop
without real-time priority (``--priority 0``: what it does where the system refuses it),
``rust-other-sleep``, that without the spin, and ``python-fifo``, the whole Python agent
process under ``chrt -f 80`` (what the same privilege gives the Python loop). The load: ``idle`` (nothing added) and ``busy`` (``--busy`` processes
spinning in pure Python, at the agents' priority). Each condition runs ``--runs`` times; the
table pools every tick of every agent of a loop.

Lateness is the tick's wake-up minus its deadline on the absolute schedule (the records'
``lateness``), as both loops record it.

Usage::

    python benches/agent_tick.py [--duration 10] [--runs 3] [--busy 2] [--rate 1000]
                                 [--variants python,rust,rust-other] [--json out.json]

Build the extension in release mode first (``maturin develop -r``).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from coopdmp import CooperativeTeam, DiscreteDMP, Formation
from coopdmp.distributed import load_record, write

#: Variant -> (command prefix, coopdmp agent options).
VARIANTS = {
    "python": ([], ["--loop", "python"]),
    "rust": ([], ["--loop", "rust"]),  # SCHED_FIFO 80 where allowed
    "rust-other": ([], ["--loop", "rust", "--priority", "0"]),
    "rust-other-sleep": ([], ["--loop", "rust", "--priority", "0", "--spin-us", "0"]),
    # The whole Python process at SCHED_FIFO 80 (its loop, Zenoh's threads, the flusher): what
    # the Python loop gets from the same privilege. Needs chrt and CAP_SYS_NICE.
    "python-fifo": (["chrt", "-f", "80"], ["--loop", "python"]),
}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def pair() -> CooperativeTeam:
    dmps = []
    for i in range(2):
        d = DiscreteDMP(2, 20, tau=2.0)
        d.reset(start=[0.5 * i, 0.0], goal=[0.5 * i + 0.4, 0.3])
        dmps.append(d)
    goals = np.array([d.goal for d in dmps])
    return CooperativeTeam(dmps, Formation.from_positions(goals, edges=[(0, 1)]))


def run_once(variants: list[str], duration: float, rate: float, workdir: Path, tag: str) -> dict[str, list[Path]]:
    """Starts one two-agent team per variant at the same instant; returns each team's records."""
    start_at = time.time() + 2.0
    procs, records = [], {}
    for v in variants:
        cfg = write(pair(), [f"tcp/127.0.0.1:{free_port()}" for _ in range(2)], rate_hz=rate,
                    duration=duration, staleness_limit=0.5, start_timeout=20.0, security="none",
                    key_prefix=f"coopdmp/bench/tick/{tag}/{v}", run_id=f"{tag}-{v}-{os.getpid()}")
        path = workdir / f"{tag}-{v}.json"
        path.write_text(json.dumps(cfg))
        records[v] = [workdir / f"{tag}-{v}-{i}.npz" for i in range(2)]
        for i in range(2):
            prefix, options = VARIANTS[v]
            procs.append(subprocess.Popen(
                [*prefix, sys.executable, "-m", "coopdmp", "agent", "--id", str(i), "--config", str(path),
                 "--record", str(records[v][i]), "--start-at", repr(start_at), "--quiet", *options]))
    try:
        rcs = [p.wait(timeout=duration + 60) for p in procs]
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
    if any(rcs):
        raise SystemExit(f"agents exited with {rcs}")
    return records


def quantiles(lateness_s: np.ndarray) -> dict:
    us = lateness_s * 1e6
    q = np.percentile(us, [50, 99, 99.9])
    return {"ticks": int(us.size), "p50": q[0], "p99": q[1], "p99.9": q[2], "max": float(us.max())}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duration", type=float, default=10.0, help="s of movement per run (default 10)")
    ap.add_argument("--runs", type=int, default=3, help="runs per load (default 3)")
    ap.add_argument("--busy", type=int, default=2, help="busy processes of the loaded runs (default 2)")
    ap.add_argument("--rate", type=float, default=1000.0, help="control rate, Hz (default 1000)")
    ap.add_argument("--variants", default="python,rust", help="comma-separated: " + ", ".join(VARIANTS))
    ap.add_argument("--loads", default="idle,busy", help="comma-separated: idle, busy")
    ap.add_argument("--json", default=None, help="also write the numbers here")
    args = ap.parse_args(argv)
    variants = args.variants.split(",")
    unknown = set(variants) - set(VARIANTS)
    if unknown:
        ap.error(f"--variants: unknown {sorted(unknown)}")
    results: dict = {"date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
                     "cpu": cpu_model(), "cores": os.cpu_count(), "python": platform.python_version(),
                     "command": "python benches/agent_tick.py " + " ".join(argv if argv is not None else sys.argv[1:]),
                     "loads": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for load in args.loads.split(","):
            hogs = []
            if load == "busy":
                hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(args.busy)]
            try:
                before = os.getloadavg()
                pooled: dict[str, list[np.ndarray]] = {v: [] for v in variants}
                for k in range(args.runs):
                    recs = run_once(variants, args.duration, args.rate, Path(tmp), f"{load}{k}")
                    for v, paths in recs.items():
                        pooled[v] += [load_record(p)["lateness"] for p in paths]
                after = os.getloadavg()
            finally:
                for h in hogs:
                    h.kill()
                    h.wait()
            results["loads"][load] = {
                "busy_processes": len(hogs),
                "loadavg_before": before,
                "loadavg_after": after,
                "lateness_us": {v: quantiles(np.concatenate(pooled[v])) for v in variants},
            }
    print(f"{results['date']}; {results['cpu']}, {results['cores']} cores; Python {results['python']}")
    print(f"command: {results['command']}\n")
    print(f"| load | loop | ticks | p50 (us) | p99 (us) | p99.9 (us) | max (us) | p99 {variants[0]} / p99 this |")
    print("|---|---|---|---|---|---|---|---|")
    for load, r in results["loads"].items():
        lat = r["lateness_us"]
        for v, q in lat.items():
            ratio = lat[variants[0]]["p99"] / q["p99"]
            print(f"| {load} (load avg {r['loadavg_before'][0]:.1f} -> {r['loadavg_after'][0]:.1f}) | {v} | "
                  f"{q['ticks']} | {q['p50']:.1f} | {q['p99']:.1f} | {q['p99.9']:.1f} | {q['max']:.1f} | {ratio:.1f} |")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
