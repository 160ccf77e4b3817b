"""The ``coopdmp`` command line.

``coopdmp demo`` learns a built-in demonstration, rolls it out and writes a PNG plot.
``coopdmp agent --id I --config team.json`` runs one robot's controller of a distributed team
(needs the ``distributed`` extra, i.e. eclipse-zenoh).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np


def demonstration(samples: int = 1001, duration: float = 3.0) -> tuple[np.ndarray, np.ndarray]:
    """A smooth planar point-to-point movement (m) over ``duration`` s, generated deterministically."""
    t = np.linspace(0.0, duration, samples)
    u = t / duration
    blend = 10 * u**3 - 15 * u**4 + 6 * u**5
    x = 0.4 + 0.6 * blend
    y = 0.2 + 0.25 * np.sin(np.pi * u) ** 2 + 0.1 * blend
    return t, np.stack([x, y], axis=1)


def _demo(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from coopdmp import DiscreteDMP

    t, y = demonstration()
    dmp = DiscreteDMP(2, 50)
    dmp.fit(t, y)
    roll = dmp.rollout(dt=0.001, duration=t[-1])
    new_goal = y[-1] + np.array([0.1, -0.15])
    dmp.reset(goal=new_goal)
    moved = dmp.rollout(dt=0.001, duration=t[-1] * 1.5)
    pastor = DiscreteDMP(2, 50, formulation="pastor2009")
    pastor.fit(t, y)
    pastor.reset(goal=new_goal)
    moved_pastor = pastor.rollout(dt=0.001, duration=t[-1] * 1.5)
    rms = float(np.sqrt(np.mean((np.interp(t, roll.t, roll.x[:, 0]) - y[:, 0]) ** 2)))

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(y[:, 0], y[:, 1], "k--", lw=2, label="demonstration")
    ax.plot(roll.x[:, 0], roll.x[:, 1], "C0", label="DMP rollout")
    ax.plot(moved.x[:, 0], moved.x[:, 1], "C1", label="new goal, 'paper' formulation")
    ax.plot(moved_pastor.x[:, 0], moved_pastor.x[:, 1], "C2", label="new goal, 'pastor2009'")
    ax.plot(*new_goal, "C1o")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Discrete DMP, 50 kernels, learned from one demonstration")
    ax.axis("equal")
    ax.legend()
    fig.tight_layout()
    path = out / "demo.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    print(f"wrote {path}  (rollout RMS error in x: {rms:.2e} m)")
    return 0


def _agent(args: argparse.Namespace) -> int:
    from coopdmp import ConfigError
    from coopdmp.distributed import StartTimeout, load, run_agent
    from coopdmp.distributed.runner import EXIT_START_TIMEOUT, import_zenoh

    try:
        import_zenoh()
    except ImportError as err:
        print(f"coopdmp agent: {err}", file=sys.stderr)
        return 2
    try:
        config = load(args.config)
        config.agent(args.id)
    except ConfigError as err:
        print(f"coopdmp agent: {args.config}: {err}", file=sys.stderr)
        return 2
    try:
        run_agent(
            config,
            args.id,
            duration=args.duration,
            record=args.record,
            start_at=args.start_at,
            log=None if args.quiet else sys.stderr,
        )
    except StartTimeout as err:
        print(f"coopdmp agent: {err}", file=sys.stderr)
        return EXIT_START_TIMEOUT
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="coopdmp", description="Cooperative Dynamic Movement Primitives")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="learn a demonstration, roll it out, write a PNG")
    demo.add_argument("--out", default="coopdmp-out", help="output folder (default: ./coopdmp-out)")
    demo.set_defaults(func=_demo)
    agent = sub.add_parser(
        "agent",
        help="run one robot's cooperative DMP of a distributed team (Zenoh)",
        description="Runs agent --id of the team file --config: a fixed-rate loop that publishes "
        "its state and follows its neighbours' (events as JSON lines on stderr).",
    )
    agent.add_argument("--id", type=int, required=True, help="this agent's id in the team file")
    agent.add_argument("--config", required=True, help="the team JSON file shared by all agents")
    agent.add_argument("--duration", type=float, default=None, help="seconds of movement (default: the file's)")
    agent.add_argument("--record", default=None, help="write the run's record here (.npz)")
    agent.add_argument(
        "--start-at", type=float, default=None, help="Unix time not to start before (agents sharing a clock)"
    )
    agent.add_argument("--quiet", action="store_true", help="do not print events")
    agent.set_defaults(func=_agent)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
