"""The ``coopdmp`` command line.

``coopdmp demo`` learns a built-in demonstration, rolls it out and writes a PNG plot.
``coopdmp agent --id I --config team.json`` runs one robot's controller of a distributed team
(needs the ``distributed`` extra, i.e. eclipse-zenoh); ``coopdmp agent --init-certs DIR --config
team.json`` writes the team's certificates and its secure team file ``DIR/team.json``.
``coopdmp reproduce [fig2 fig4 fig5 fig6 plate3 rigid]`` reruns the paper's experiments (and
plate3, three carriers, and rigid, a rigid carry in 6-D), writes one PNG per figure and ``metrics.json``, prints a table of the metrics
and exits with status 1 if an experiment does not show the effect the paper claims. ``--robot
lwr`` runs the physics experiments (fig4, fig5, fig6, plate3, rigid) with 7-DoF arms instead of
point masses (two, or three for plate3) and writes to the subfolder ``lwr/`` of ``--out``;
``--rerun`` also writes one ``.rrd`` per experiment and
``--animate`` one ``.gif``.
``coopdmp view FILE.rrd`` opens a recording in the Rerun viewer (the ``viz`` extra).
``coopdmp loop CONFIG.json`` runs a cooperative team against a robot at a fixed rate (the
real-time loop, in Rust) and prints its timing statistics; ``coopdmp sim-robot`` serves the
simulated UDP robot (the rapier scene at 1 kHz) for it.
"""

from __future__ import annotations

import argparse
import json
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
    from coopdmp import DiscreteDMP
    from coopdmp._extras import MissingExtraError, require

    try:
        matplotlib = require("matplotlib", "plot", "coopdmp demo")
    except MissingExtraError as err:
        print(f"coopdmp demo: {err}", file=sys.stderr)
        return 2
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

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


def _init_certs(args: argparse.Namespace) -> int:
    from coopdmp import ConfigError
    from coopdmp.distributed import init_certs, load

    try:
        files = init_certs(load(args.config), args.init_certs, days=args.days)
    except (ConfigError, FileExistsError, ImportError, ValueError) as err:
        print(f"coopdmp agent --init-certs: {err}", file=sys.stderr)
        return 2
    except OSError as err:
        print(f"coopdmp agent --init-certs: {args.init_certs}: expected a folder it can write, got {err}",
              file=sys.stderr)
        return 2
    team = files[-1]
    print(f"wrote {', '.join(p.name for p in files)} to {team.parent}")
    print(f"start each agent with: coopdmp agent --id I --config {team}")
    print("robot I needs team.json, ca.pem, agent-I.pem and agent-I.key (mode 0600) only")
    return 0


def _agent(args: argparse.Namespace) -> int:
    import warnings

    from coopdmp import ConfigError
    from coopdmp.distributed import InsecureLinksWarning, StartTimeout, load, run_agent
    from coopdmp.distributed.runner import EXIT_START_TIMEOUT, EXIT_STATUS, import_zenoh

    if args.init_certs is not None:
        return _init_certs(args)
    if args.id is None:
        print("coopdmp agent: --id: expected this agent's id in the team file, got nothing", file=sys.stderr)
        return 2
    try:
        import_zenoh()
    except ImportError as err:
        print(f"coopdmp agent: {err}", file=sys.stderr)
        return 2
    try:
        config = load(args.config)
        config.agent(args.id)
        if args.run_id is not None:
            config = config.with_run_id(args.run_id)
        config.zenoh_json(args.id)  # the secure mode's certificate checks, before the session opens
    except ConfigError as err:
        print(f"coopdmp agent: {args.config}: {err}", file=sys.stderr)
        return 2

    default_show = warnings.showwarning

    def show(message, category, *rest, **kwargs):
        if issubclass(category, InsecureLinksWarning):
            print(f"coopdmp agent: warning: {message}", file=sys.stderr, flush=True)
        else:
            default_show(message, category, *rest, **kwargs)

    warnings.showwarning = show  # the plain-links warning as one line, --quiet or not
    try:
        result = run_agent(
            config,
            args.id,
            duration=args.duration,
            record=args.record,
            start_at=args.start_at,
            log=None if args.quiet else sys.stderr,
            loop=args.loop,
            spin_us=args.spin_us,
            priority=args.priority,
        )
    except StartTimeout as err:
        print(f"coopdmp agent: {err}", file=sys.stderr)
        return EXIT_START_TIMEOUT
    except Exception as err:  # raised inside the loop, after the record was written
        print(f"coopdmp agent: error in the control loop: {err!r}", file=sys.stderr)
        return EXIT_STATUS["error"]
    if result.outcome != "complete":
        print(f"coopdmp agent {args.id}: run ended {result.outcome}", file=sys.stderr)
    return EXIT_STATUS.get(result.outcome, EXIT_STATUS["error"])


def _reproduce(args: argparse.Namespace) -> int:
    import json
    import time

    from coopdmp import CoopDmpError
    from coopdmp._extras import MissingExtraError
    from coopdmp.experiments import EXPERIMENTS, load_config

    try:
        from coopdmp import plot

        if args.rerun:
            from coopdmp import replay

            replay._rr()
        if args.animate and args.animate_format == "mp4":
            plot._ffmpeg()  # before the experiments run, not after
    except MissingExtraError as err:
        print(f"coopdmp reproduce: {err}", file=sys.stderr)
        return 2

    names = args.experiments or list(EXPERIMENTS)
    bad = [n for n in names if n not in EXPERIMENTS]
    if bad:
        print(
            f"coopdmp reproduce: error: EXPERIMENT: expected one of {', '.join(EXPERIMENTS)}, "
            f"got '{bad[0]}'",
            file=sys.stderr,
        )
        return 2
    try:
        config = load_config(args.config) if args.config else {}
        unknown = sorted(set(config) - set(EXPERIMENTS))
        if unknown:
            raise ValueError(
                f"--config: expected tables named {', '.join(EXPERIMENTS)}, got '{unknown[0]}'"
            )
        for name, table in config.items():
            if "robot" in table:
                # One robot per run keeps the output folder and metrics.json about one model.
                raise ValueError(
                    f"--config: {name}.robot: expected the robot from --robot, not from the "
                    f"file, got {table['robot']!r}"
                )
        # Every override is checked before anything runs.
        for name, table in config.items():
            EXPERIMENTS[name].params(**table)
    except ValueError as err:  # ConfigError is a ValueError
        print(f"coopdmp reproduce: error: {err}", file=sys.stderr)
        return 2
    # The arms' results go beside the point masses', not over them.
    out = Path(args.out) if args.robot == "point" else Path(args.out) / args.robot
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    summaries, failed, files, skipped = {}, [], [], {}
    for name in names:
        module = EXPERIMENTS[name]
        overrides = dict(config.get(name, {}))
        if args.seed is not None:
            overrides.setdefault("seed", args.seed)
        # fig2 is analytic (eq 20 and DMP rollouts, no physics scene): no robot to choose.
        physics = "robot" in module.DEFAULTS
        if physics and args.robot not in module.ROBOTS:
            # An experiment whose ROBOTS leave this robot out (none today).
            skipped[name] = (
                f"runs with --robot {' or '.join(module.ROBOTS)} only ({module.ROBOT_NOTE})"
            )
            print(f"\n- note: {name} skipped with --robot {args.robot}: {skipped[name]}",
                  flush=True)
            continue
        if physics:
            overrides["robot"] = args.robot
        if not args.quiet:
            print(f"[{name}] {module.TITLE}", file=sys.stderr, flush=True)
        try:
            result = module.run(progress=not args.quiet, **overrides)
        except CoopDmpError as err:
            print(f"coopdmp reproduce: error: {err}", file=sys.stderr)
            return 2
        if not physics and args.robot != "point":
            result.notes.append(
                f"Analytic (eq 20 and DMP rollouts without the physics scene): the same with "
                f"--robot {args.robot} as with the point masses."
            )
        figure = plot.FIGURES[name](result, out / f"{name}.png")
        summary = result.summary()
        summary["robot"] = args.robot if physics else None
        summary["figure"] = figure.name
        written = [figure.name]
        if args.rerun:
            runs = replay.loggable_runs(result.runs)
            if runs:
                summary["rerun"] = replay.write_rrd(runs, out / f"{name}.rrd").name
                written.append(summary["rerun"])
        if args.animate:
            scene_runs = _animated_runs(result.runs)
            if scene_runs:
                summary["animation"] = plot.animate(scene_runs, out / f"{name}.{args.animate_format}").name
                written.append(summary["animation"])
        summary["table"] = {
            "columns": ["quantity", *module.TABLE_COLUMNS],
            "rows": [list(r) for r in module.table(result)],
        }
        summaries[name] = summary
        files += written
        if not result.passed:
            failed.append(name)
        print(_table(name, result, module), flush=True)
    total = time.perf_counter() - t0
    metrics = {
        "robot": args.robot,
        "experiments": summaries,
        **({"skipped": skipped} if skipped else {}),
        "passed": not failed,
        "wall_s": round(total, 2),
    }
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    verdict = "all claims hold" if not failed else f"claims NOT shown by: {', '.join(failed)}"
    print(f"{verdict}; {len(summaries)} experiment(s) in {total:.1f} s; wrote {out}/metrics.json "
          f"and {', '.join(files)}")
    return 1 if failed else 0


def _animated_runs(runs: dict) -> dict:
    """The scene runs of an experiment worth animating: every SceneRecords run but the
    undisturbed references (``*_quiet``), at most three side by side."""
    from coopdmp import SceneRecords

    chosen = {k: v for k, v in runs.items() if isinstance(v, SceneRecords) and not k.endswith("_quiet")}
    return dict(list(chosen.items())[:3])


def _view(args: argparse.Namespace) -> int:
    import subprocess

    from coopdmp import CoopDmpError
    from coopdmp._extras import MissingExtraError

    try:
        from coopdmp import replay

        entities = replay.check_rrd(args.file)
    except (MissingExtraError, CoopDmpError) as err:
        print(f"coopdmp view: {err}", file=sys.stderr)
        return 2
    command = replay.view_command(args.file, web=True if args.web else None)
    print(f"{args.file}: {len(entities)} entities; running: {' '.join(command)}", file=sys.stderr)
    if args.print_command:
        print(" ".join(command))
        return 0
    return subprocess.call(command)


def _table(name: str, result, module) -> str:
    """The experiment's metrics and checks as a Markdown table (readable in a terminal too)."""
    header = ("quantity", *module.TABLE_COLUMNS)
    rows = [header] + [tuple(r) for r in module.table(result)]
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    line = lambda r: "| " + " | ".join(c.ljust(w) for c, w in zip(r, widths)) + " |"  # noqa: E731
    robot = result.params.get("robot")
    tag = f", robot: {robot}" if robot else ""
    lines = [f"\n{result.title} ({result.wall_s:.1f} s{tag})\n", line(header),
             "|" + "|".join("-" * (w + 2) for w in widths) + "|"]
    lines += [line(r) for r in rows[1:]]
    lines.append("")
    for c in result.checks:
        lines.append(f"- {'PASS' if c.passed else 'FAIL'}: {c.claim} ({c.detail})")
    for note in result.notes:
        lines.append(f"- note: {note}")
    return "\n".join(lines)


def _loop(args: argparse.Namespace) -> int:
    from coopdmp.realtime import format_summary, load_config

    try:
        config = load_config(args.config)
    except (ValueError, OSError) as err:  # ConfigError and InvalidArgumentError are ValueErrors
        print(f"coopdmp loop: {args.config}: {err}", file=sys.stderr)
        return 2
    duration = args.duration if args.duration is not None else config.duration
    try:
        result = config.loop.run(duration)
    except ValueError as err:
        print(f"coopdmp loop: {err}", file=sys.stderr)
        return 1
    print(format_summary(result.summary))
    for name, outcome in result.realtime.items():
        if outcome != "not requested":
            print(f"{name}: {outcome}")
    record = args.record if args.record is not None else config.record
    if record is not None:
        np.savez(
            record,
            **{k: getattr(result, k) for k in ("t", "x", "xd", "fresh", "holding", "robot_holding",
                                               "round_trip_us", "lateness_us", "period_error_us",
                                               "compute_us")},
        )
    return 0


def _sim_robot(args: argparse.Namespace) -> int:
    import time

    from coopdmp import SimRobot
    from coopdmp.realtime import format_summary

    try:
        start = None if args.start is None else json.loads(args.start)
        robot = SimRobot(
            args.port,
            host=args.host,
            rate=args.rate,
            watchdog=args.watchdog,
            duration=args.duration,
            start=start,
            beam=False if args.no_beam else None,
            robot=args.robot,
        )
    except ValueError as err:  # a bad --start (JSONDecodeError) or InvalidArgumentError
        print(f"coopdmp sim-robot: {err}", file=sys.stderr)
        return 2
    print(f"coopdmp sim-robot: listening on {args.host}:{robot.port} for {args.duration} s", flush=True)
    try:
        while robot.running:
            time.sleep(0.05)
    except KeyboardInterrupt:
        pass
    try:
        report = robot.stop()
    except ValueError as err:
        print(f"coopdmp sim-robot: {err}", file=sys.stderr)
        return 1
    summary = dict(report["summary"])
    summary["round_trip_us"] = report["round_trip_us"]
    print(format_summary(summary))
    print(", ".join(f"{k} {v}" for k, v in report.items()
                    if k.startswith("commands_") or k in ("watchdog_trips", "held_periods")))
    return 0


def build_parser() -> argparse.ArgumentParser:
    from coopdmp import __version__

    parser = argparse.ArgumentParser(prog="coopdmp", description="Cooperative Dynamic Movement Primitives")
    parser.add_argument("--version", action="version", version=f"coopdmp {__version__}")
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
    agent.add_argument("--id", type=int, default=None, help="this agent's id in the team file (required to run)")
    agent.add_argument("--config", required=True, help="the team JSON file shared by all agents")
    agent.add_argument("--init-certs", metavar="DIR", default=None,
                       help="instead of running: write a team CA, a key and certificate per agent and the "
                            "secure team file DIR/team.json (TLS endpoints), never overwriting")
    agent.add_argument("--days", type=float, default=365.0, help="with --init-certs: validity in days (default 365)")
    agent.add_argument("--duration", type=float, default=None, help="seconds of movement (default: the file's)")
    agent.add_argument("--record", default=None, help="write the run's record here (.npz)")
    agent.add_argument(
        "--start-at", type=float, default=None, help="Unix time not to start before (agents sharing a clock)"
    )
    agent.add_argument("--run-id", default=None,
                       help="this run's id, the same for every agent (default: the file's run_id)")
    agent.add_argument("--quiet", action="store_true", help="do not print events")
    agent.add_argument("--loop", choices=("rust", "python"), default="rust",
                       help="the control loop: 'rust' (default; no Python inside a tick) or 'python' "
                            "(the loop it replaced, kept for comparison)")
    agent.add_argument("--spin-us", type=float, default=100.0,
                       help="Rust loop: microseconds spun before each deadline after sleeping (default 100; "
                            "0: sleep only)")
    agent.add_argument("--priority", type=int, default=None,
                       help="Rust loop: SCHED_FIFO priority 1-99 of the loop's thread, where the system allows it "
                            "(default 80; 0: do not ask)")
    agent.set_defaults(func=_agent)
    from coopdmp.experiments import EXPERIMENTS

    rep = sub.add_parser(
        "reproduce",
        help="rerun the paper's experiments (Figs. 2, 4, 5, 6): PNGs, metrics.json, a table",
        description="Rerun the paper's experiments, write <name>.png and metrics.json to --out, "
        "print a table of the metrics. Exit status 1 if an experiment does not show the effect "
        "the paper claims, 2 for bad options or configuration.",
    )
    rep.add_argument(
        "experiments",
        nargs="*",
        metavar="EXPERIMENT",
        help=f"which to run: {', '.join(EXPERIMENTS)} (default: all)",
    )
    rep.add_argument(
        "--out", default="reproduce-out", help="output folder (default: ./reproduce-out)"
    )
    rep.add_argument(
        "--config",
        metavar="FILE",
        help="JSON (or TOML, Python >= 3.11) table of overrides per experiment, e.g. "
        '{"fig4": {"push_force": [0, 15]}}; keys are documented in each '
        "coopdmp.experiments module",
    )
    rep.add_argument("--seed", type=int, default=None, help="seed of fig2's sampled equilibrium "
                     "search and of plate3's demonstrations (every run is deterministic "
                     "otherwise)")
    rep.add_argument(
        "--robot",
        choices=("point", "lwr"),
        default="point",
        help="what carries the grips in the physics experiments (fig4, fig5, fig6, plate3, "
        "rigid; fig2 is analytic): 'point' masses driven by eq (11) exactly (default) or 'lwr', "
        "7-DoF LWR-like arms under Cartesian impedance control (two, three for plate3), bases "
        "beside each grip's path; 'lwr' writes to OUT/lwr/",
    )
    rep.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    rep.add_argument(
        "--rerun",
        action="store_true",
        help="also write <name>.rrd per experiment for the Rerun viewer (extra 'viz'; open with "
        "coopdmp view)",
    )
    rep.add_argument(
        "--animate", action="store_true", help="also write <name>.gif, an animation of the scene runs"
    )
    rep.add_argument(
        "--animate-format",
        choices=("gif", "mp4"),
        default="gif",
        help="the animation's format with --animate (mp4: H.264 through ffmpeg, extra 'video')",
    )
    rep.set_defaults(func=_reproduce)
    view = sub.add_parser(
        "view",
        help="open a .rrd recording in the Rerun viewer (extra 'viz')",
        description="Checks that FILE is a Rerun recording and opens it in the viewer shipped with "
        "rerun-sdk: the native viewer when a display is set, else the web viewer on localhost.",
    )
    view.add_argument("file", metavar="FILE", help="a .rrd file (coopdmp reproduce --rerun)")
    view.add_argument("--web", action="store_true", help="serve the web viewer even with a display")
    view.add_argument(
        "--print-command", action="store_true", help="print the viewer command instead of running it"
    )
    view.set_defaults(func=_view)
    loop = sub.add_parser(
        "loop",
        help="run a cooperative team (or one DMP) against a robot in real time, print its timing",
        description="Runs the real-time loop of CONFIG (JSON; keys in coopdmp.realtime) and prints "
        "lateness, period error and compute time (min/mean/std/p50/p99/p99.9/max), misses and page "
        "faults. Exit status 2 for a bad configuration, 1 if the run failed.",
    )
    loop.add_argument("config", metavar="CONFIG", help="the loop's JSON configuration")
    loop.add_argument("--duration", type=float, default=None, help="seconds (default: the file's)")
    loop.add_argument("--record", default=None, help="write the per-tick arrays here (.npz)")
    loop.set_defaults(func=_loop)
    sim = sub.add_parser(
        "sim-robot",
        help="serve the simulated UDP robot (the rapier scene at a fixed rate)",
        description="A robot for `coopdmp loop` with robot kind 'udp': the rapier scene stepped at "
        "--rate, a state packet per period, the newest valid command applied, holding after "
        "--watchdog silent periods. Runs for --duration s or until Ctrl-C, then prints its timing "
        "and the command round trips it measured.",
    )
    sim.add_argument("--port", type=int, default=50000, help="UDP port (default 50000; 0: any)")
    sim.add_argument("--host", default="127.0.0.1", help="address to listen on (default loopback)")
    sim.add_argument("--rate", type=float, default=1000.0, help="robot rate, Hz (default 1000)")
    sim.add_argument("--watchdog", type=int, default=20, help="silent periods before holding (default 20)")
    sim.add_argument("--duration", type=float, default=60.0, help="seconds to run at most (default 60)")
    sim.add_argument("--robot", choices=("point", "lwr"), default="point", help="the model (default point)")
    sim.add_argument("--no-beam", action="store_true", help="grips without the beam")
    sim.add_argument(
        "--start",
        default=None,
        metavar="JSON",
        help="end-effector positions, m, as a JSON list of N [x, y, z] rows, 1 <= N <= 8 "
        "(default: the pair at (-0.25, 0, 0) and (0.25, 0, 0)); free unless N = 2",
    )
    sim.set_defaults(func=_sim_robot)
    arm = sub.add_parser(
        "arm",
        help="print what coopdmp reads from a URDF arm (joints, limits, masses, tool frame)",
        description="Reads FILE as the scene does (robot=FILE) and prints each revolute joint's "
        "axis and limits, the mass it moves and the tool frame. Exit status 2 for a file coopdmp "
        "cannot model, with the element named.",
    )
    arm.add_argument("file", metavar="FILE", help="a .urdf file")
    arm.add_argument("--tip", default=None, help="the tool link (default: the end of the longest chain)")
    arm.set_defaults(func=_arm)
    return parser


def _arm(args: argparse.Namespace) -> int:
    from coopdmp import CoopDmpError
    from coopdmp.urdf import describe, read_urdf

    try:
        model = read_urdf(args.file, args.tip)
    except CoopDmpError as err:
        print(f"coopdmp arm: {err}", file=sys.stderr)
        return 2
    print(describe(model))
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
