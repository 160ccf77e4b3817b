"""The real-time loop's timing at 1 kHz (issue 19's benchmark), printed as Markdown.

Two runs of a 2-robot cooperative team (two planar DMPs carrying the 0.5 m beam, coupled by
eqs 15-17), each a Rust thread with the GIL released:

1. against the in-process rapier scene (``SceneRobot``) for ``--duration`` s, host-clocked
   (absolute deadlines, sleep then spin the last ``--spin-us``): lateness, period error and
   compute time (min/mean/std/p50/p99/p99.9/max), missed deadlines, page faults.
   Target on an idle 2-core machine: mean lateness <= 30 us, p99.9 <= 200 us, 0 misses in 60 s.
2. against the simulated UDP robot (``SimRobot``, the same scene at 1 kHz in another thread,
   loopback) for ``--udp-duration`` s, clocked by the robot's state packets: the command round
   trip measured by the robot (state sent -> its answer received). Target: p99 <= 300 us.

Usage::

    python benches/realtime_loop.py [--duration 60] [--udp-duration 10] [--priority 80]
        [--cpu 1] [--lock-memory] [--json out.json]

Build the extension in release mode first (``maturin develop -r``). Report the load average the
script prints with the numbers: on a loaded machine the tails measure the other processes.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np

from coopdmp import CooperativeTeam, DiscreteDMP, Formation, RealtimeLoop, SceneRobot, SimRobot, UdpRobot

START = [[0.0, 0.0, 0.0], [0.0, 0.5, 0.0]]


def line_dmp(start, goal, duration=2.0):
    t = np.linspace(0, duration, 401)
    u = (t / duration)[:, None]
    y = np.asarray(start) + (np.asarray(goal) - np.asarray(start)) * (10 * u**3 - 15 * u**4 + 6 * u**5)
    dmp = DiscreteDMP(2, 30)
    dmp.fit(t, y)
    return dmp


def pair_team():
    goals = np.array([[0.6, 0.0], [0.6, 0.5]])
    dmps = [line_dmp([0, 0], goals[0]), line_dmp([0, 0.5], goals[1])]
    return CooperativeTeam(dmps, Formation.from_positions(goals, edges=[(0, 1)]))


def row(name, d):
    return f"| {name} | " + " | ".join(f"{d[k]:.1f}" for k in ("min", "mean", "std", "p50", "p99", "p999", "max")) + " |"


HEAD = "| quantity (us) | min | mean | std | p50 | p99 | p99.9 | max |\n|---|---|---|---|---|---|---|---|"


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--duration", type=float, default=60.0, help="scene run (s)")
    p.add_argument("--udp-duration", type=float, default=10.0, help="UDP run (s)")
    p.add_argument("--rate", type=float, default=1000.0)
    p.add_argument("--spin-us", type=float, default=100.0)
    p.add_argument("--priority", type=int, default=None, help="SCHED_FIFO priority (best effort)")
    p.add_argument("--cpu", type=int, default=None,
                   help="pin the controller's loop thread to this CPU (best effort)")
    p.add_argument("--lock-memory", action="store_true", help="mlockall before the first tick")
    p.add_argument("--json", default=None, help="also write the summaries here")
    args = p.parse_args()

    load_before = os.getloadavg()
    out = {"machine": platform.platform(), "cpus": os.cpu_count(), "load_before": load_before}
    print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {platform.platform()}, "
          f"{os.cpu_count()} CPUs, load average {load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}\n")

    rt = {"priority": args.priority, "cpu": args.cpu, "lock_memory": args.lock_memory}
    scene = RealtimeLoop(pair_team(), SceneRobot(START), args.rate, spin_us=args.spin_us,
                         **rt).run(args.duration)
    s = scene.summary
    out["scene"] = s
    out["scene_realtime"] = scene.realtime
    print(f"## In-process scene, {args.duration:g} s at {args.rate:g} Hz (host-clocked, sleep + {args.spin_us:g} us spin)\n")
    print(HEAD)
    for name in ("lateness_us", "period_error_us", "compute_us"):
        print(row(name, s[name]))
    print(f"\nticks {s['ticks']}, missed {s['missed']} (skipped {s['skipped']}), longest miss run "
          f"{s['longest_miss_run']}, on time {100 * s['on_time_share']:.3f} %, page faults "
          f"{s['page_faults_minor']} minor / {s['page_faults_major']} major; realtime {scene.realtime}\n")

    sim = SimRobot(0, rate=args.rate, duration=args.udp_duration + 10.0, spin_us=args.spin_us,
                   priority=args.priority)
    try:
        udp = RealtimeLoop(pair_team(), UdpRobot(sim.port, connect_timeout=2.0), args.rate,
                           clocked_by="robot", **rt).run(args.udp_duration)
    finally:
        report = sim.stop()
    u = udp.summary
    out["udp"] = u
    out["udp_robot"] = {k: v for k, v in report.items() if k != "round_trip_samples_us"}
    print(f"## UDP simulated robot, {args.udp_duration:g} s at {args.rate:g} Hz (robot-clocked, loopback)\n")
    print(HEAD)
    print(row("round trip (robot)", report["round_trip_us"]))
    for name in ("period_error_us", "compute_us"):
        print(row(f"controller {name}", u[name]))
    print(row("robot lateness_us", report["summary"]["lateness_us"]))
    print(f"\ncontroller: ticks {u['ticks']}, fresh states {int(udp.fresh.sum())}, held ticks "
          f"{u['held_ticks']}, packets malformed {u['packets_malformed']} / out of order "
          f"{u['packets_out_of_order']} / stale {u['packets_stale']}; robot: commands accepted "
          f"{report['commands_accepted']}, stale {report['commands_stale']}, watchdog trips "
          f"{report['watchdog_trips']}, missed periods {report['summary']['missed']}")
    load_after = os.getloadavg()
    out["load_after"] = load_after
    print(f"\nload average after: {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(out, f, indent=1, default=str)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
