"""Message latency between distributed agents on loopback Zenoh, and the control loop's jitter.

Runs the three-agent team of ``examples/distributed_team.json`` (fresh loopback ports) as three
``coopdmp agent`` processes for ``--duration`` seconds at ``--rate`` Hz, collects their records
and prints, as Markdown:

- one-way message latency (arrival minus send time; one machine, one clock, so exact) over every
  link, and the age of the neighbour state each step used (latency plus waiting for the tick);
- the loop's timing at the configured rate: lateness of each tick after its deadline, the spread of
  the tick-to-tick period, the work per tick (wake-up to end of publish), missed periods;
- the start skew between agents and the largest position difference from the single-process team.

``--secure`` runs the same team in the secure mode (TLS with a certificate per agent and access
control, certificates made fresh by ``init_certs``); without it the links are plain TCP
(``"security": "none"``). ``--pairs N`` instead runs N plain and N secure runs of ``--duration``
s in turn (plain, secure, plain, ...), so that both see the same load, and prints one row each.

Usage::

    python benches/distributed_latency.py [--duration 10] [--rate 1000] [--secure] [--json out.json]
    python benches/distributed_latency.py --pairs 4 --duration 3

Build the extension in release mode first (``maturin develop -r``): a debug build adds tens of
microseconds of Rust per step.
"""

from __future__ import annotations

import argparse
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

from coopdmp.distributed import collect, init_certs, load, load_record

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "distributed_team.json"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def pct(values: np.ndarray, scale: float) -> dict:
    v = np.asarray(values, dtype=float) * scale
    q = np.percentile(v, [50, 90, 99, 99.9])
    return {"median": q[0], "p90": q[1], "p99": q[2], "p99.9": q[3], "max": float(v.max()), "n": int(v.size)}


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def run(duration: float, rate: float, workdir: Path, *, inject: dict | None = None, limit: float = 0.5,
        kill: tuple[int, float] | None = None, secure: bool = False) -> dict:
    cfg = json.loads(EXAMPLE.read_text())
    sec = cfg["distributed"]
    sec.update(duration=duration, rate_hz=rate, staleness_limit=limit, zenoh={"key_prefix": "coopdmp/bench"})
    sec["run_id"] = f"bench-{os.getpid()}-{time.time_ns()}"
    sec["security"] = "none"  # a bench on loopback; --secure replaces it with certificates
    for a in sec["agents"]:
        a["endpoint"] = f"tcp/127.0.0.1:{free_port()}"
        if inject:
            a["inject"] = dict(inject, seed=a["id"])
    path = workdir / "team.json"
    path.write_text(json.dumps(cfg))
    if secure:
        path = init_certs(load(path), workdir / "certs")[-1]
    records = [workdir / f"agent{i}.npz" for i in range(3)]
    start_at = time.time() + 1.5
    load_before = os.getloadavg()
    procs = [
        subprocess.Popen(
            [sys.executable, "-m", "coopdmp", "agent", "--id", str(i), "--config", str(path),
             "--record", str(records[i]), "--start-at", repr(start_at), "--quiet"]
        )
        for i in range(3)
    ]
    t_kill = None
    try:
        if kill is not None:
            time.sleep(max(0.0, start_at + kill[1] - time.time()))
            procs[kill[0]].kill()
            t_kill = time.time()
        rcs = [p.wait(timeout=duration + 30) for p in procs]
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
    alive = [i for i in range(3) if kill is None or i != kill[0]]
    # A killed neighbour leaves the survivors held: they end "held" (4) or "aborted" (5).
    expected = (0,) if kill is None else (4, 5)
    if any(rcs[i] not in expected for i in alive):
        raise SystemExit(f"agents exited with {rcs}")
    load_after = os.getloadavg()
    config = load(path)
    r = collect([records[i] for i in alive], pad=True)
    if kill is not None:
        return kill_summary(r, config, t_kill, kill[0])
    dt = config.dt
    lat = np.concatenate(r.rx_latency)
    ages = r.ages[np.isfinite(r.ages)]
    period = np.diff(r.wall, axis=0).ravel()
    busy = np.concatenate([load_record(p)["busy"] for p in records])
    team = config.team().rollout(dt=dt, n_steps=len(r) - 1)
    skew = r.wall.max(axis=1) - r.wall.min(axis=1)
    return {
        "latency_us": pct(lat, 1e6),
        "age_us": pct(ages, 1e6),
        "lateness_us": pct(r.lateness.ravel(), 1e6),
        "period_error_us": pct(np.abs(period - dt), 1e6),
        "period_std_us": float(np.std(period) * 1e6),
        "busy_us": pct(busy, 1e6),
        "missed_periods": int((r.lateness > dt).sum()),
        "ticks": int(r.lateness.size),
        "start_skew_ms": float(skew[0] * 1e3),
        "max_dx_vs_team_mm": float(np.abs(r.x - team.x).max() * 1e3),
        "goal_error_mm": float(np.abs(r.x[-1] - np.array([a.goal for a in config.agents])).max() * 1e3),
        "holds": sum(1 for e in r.events if e["event"] == "hold"),
        "loadavg_before": load_before,
        "loadavg_after": load_after,
    }


def step_cost(config_path: Path, steps: int = 20000) -> float:
    """Microseconds per ``LocalAgent.step`` call from Python (conversion included), agent 0."""
    config = load(config_path)
    agent = config.local_agent(0)
    nb = np.array([config.agents[j].start for j in agent.neighbours])
    t0 = time.perf_counter()
    for _ in range(steps):
        agent.step(config.dt, nb)
    return (time.perf_counter() - t0) / steps * 1e6


def kill_summary(r, config, t_kill: float, victim: int) -> dict:
    """How the survivors reacted to the kill of ``victim`` at Unix time ``t_kill``."""
    out = {}
    for i in range(config.n_agents):
        if i == victim:
            continue
        holds = [e for e in r.events if e["event"] == "hold" and e["agent"] == i]
        k_kill = int(np.searchsorted(r.wall[:, i], t_kill))
        moved = float(np.linalg.norm(r.x[k_kill:, i] - r.x[k_kill, i], axis=1).max())
        out[i] = {
            "hold_after_ms": (holds[-1]["wall"] - t_kill) * 1e3 if holds else None,
            "moved_after_kill_mm": moved * 1e3,
            "speed_at_kill_m_s": float(np.linalg.norm(r.v[k_kill, i])),
        }
    return out


def faults(rate: float, duration: float) -> None:
    """Prints how injected delay and loss, and a killed agent, change the run."""
    print("| injected delay (ms) | drop | max age used (ms) | max abs(x - x_team) (mm) | goal error (mm) | holds |")
    print("|---|---|---|---|---|---|")
    for delay, drop in [(0.0, 0.0), (0.005, 0.0), (0.0, 0.3), (0.005, 0.3), (0.02, 0.0), (0.04, 0.0)]:
        with tempfile.TemporaryDirectory() as tmp:
            res = run(duration, rate, Path(tmp), inject={"delay": delay, "drop": drop}, limit=0.05)
        print(f"| {delay * 1e3:g} | {drop:g} | {res['age_us']['max'] / 1e3:.1f} | {res['max_dx_vs_team_mm']:.2f} | "
              f"{res['goal_error_mm']:.3f} | {res['holds']} |")
    limit = 0.025
    with tempfile.TemporaryDirectory() as tmp:
        res = run(duration, rate, Path(tmp), limit=limit, kill=(2, 0.3))
    print(f"\nagent 2 killed (SIGKILL) 0.3 s into the movement, staleness limit {limit * 1e3:g} ms:")
    for i, d in res.items():
        print(f"- agent {i}: hold {d['hold_after_ms']:.1f} ms after the kill, moved {d['moved_after_kill_mm']:.1f} mm "
              f"after it (speed at the kill {d['speed_at_kill_m_s']:.2f} m/s), then not at all")


def pairs(n: int, rate: float, duration: float) -> None:
    """Prints plain and secure runs in turn: what TLS and the access control cost under one load."""
    print("| run | links | latency median (us) | latency p90 (us) | work per tick median (us) | "
          "tick lateness median (us) | max abs(x - x_team) (mm) | load average after |")
    print("|---|---|---|---|---|---|---|---|")
    for k in range(n):
        for secure in (False, True):
            with tempfile.TemporaryDirectory() as tmp:
                r = run(duration, rate, Path(tmp), secure=secure)
            print(f"| {k + 1} | {'tls + acl' if secure else 'plain tcp'} | {r['latency_us']['median']:.0f} | "
                  f"{r['latency_us']['p90']:.0f} | {r['busy_us']['median']:.1f} | {r['lateness_us']['median']:.0f} | "
                  f"{r['max_dx_vs_team_mm']:.2f} | {r['loadavg_after'][0]:.2f} |", flush=True)


def table(name: str, d: dict) -> str:
    return (f"| {name} | {d['median']:.1f} | {d['p90']:.1f} | {d['p99']:.1f} | {d['p99.9']:.1f} | "
            f"{d['max']:.1f} | {d['n']} |")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0, help="seconds of run (default 10)")
    ap.add_argument("--rate", type=float, default=1000.0, help="loop rate in Hz (default 1000)")
    ap.add_argument("--json", default=None, help="also write the numbers here")
    ap.add_argument("--secure", action="store_true", help="TLS links with certificates and access control")
    ap.add_argument("--pairs", type=int, default=0,
                    help="instead: N plain and N secure runs of --duration s in turn, one row each")
    ap.add_argument("--faults", action="store_true",
                    help="instead: runs of --duration s with injected delay/loss and with a killed agent")
    args = ap.parse_args(argv)
    if args.faults:
        faults(args.rate, args.duration)
        return 0
    if args.pairs:
        pairs(args.pairs, args.rate, args.duration)
        return 0
    from importlib.metadata import version

    import coopdmp

    with tempfile.TemporaryDirectory() as tmp:
        res = run(args.duration, args.rate, Path(tmp), secure=args.secure)
    res["links"] = "tls + access control" if args.secure else "plain tcp"
    res["step_call_us"] = step_cost(EXAMPLE)
    res["machine"] = {
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "kernel": platform.release(),
        "python": platform.python_version(),
        "zenoh": version("eclipse-zenoh"),
        "coopdmp": coopdmp.__version__,
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
    }
    res["command"] = " ".join(["python", "benches/distributed_latency.py", *sys.argv[1:]])
    m = res["machine"]
    print(f"machine: {m['cpu']}, {m['cores']} cores, Linux {m['kernel']}, Python {m['python']}, "
          f"zenoh {m['zenoh']}; {m['date']}")
    print(f"3 agents x {args.duration:g} s at {args.rate:g} Hz, {res['links']} links; load average before/after: "
          f"{res['loadavg_before'][0]:.2f} / {res['loadavg_after'][0]:.2f}\n")
    print("| quantity (us) | median | p90 | p99 | p99.9 | max | samples |")
    print("|---|---|---|---|---|---|---|")
    print(table("message latency, one way", res["latency_us"]))
    print(table("age of the state a step used", res["age_us"]))
    print(table("tick lateness after its deadline", res["lateness_us"]))
    print(table("abs(tick period - dt)", res["period_error_us"]))
    print(table("work per tick (wake to end of publish)", res["busy_us"]))
    print(f"\nperiod std {res['period_std_us']:.1f} us; ticks later than one period: {res['missed_periods']} "
          f"of {res['ticks']}; start skew {res['start_skew_ms']:.3f} ms; holds {res['holds']}; "
          f"max |x - x_team| {res['max_dx_vs_team_mm']:.3f} mm; LocalAgent.step from Python "
          f"{res['step_call_us']:.2f} us per call")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
