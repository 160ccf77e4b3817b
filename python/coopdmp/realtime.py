"""The real-time loop from a JSON configuration, and its summary as text.

The loop itself is :class:`coopdmp.RealtimeLoop` (Rust, GIL released); this module only reads a
configuration file into one and formats the statistics it returns, for ``coopdmp loop``.

Configuration (JSON object; every key but ``team`` optional)::

    {
      "team": "team.json",            # the planner: a team saved by coopdmp.save (path
                                      # relative to this file) or the saved object inline, one
                                      # agent per end-effector; or a saved DiscreteDMP or
                                      # PeriodicDMP for a robot with one end-effector
      "robot": {"kind": "scene", "start": [[-0.25, 0, 0], [0.25, 0, 0]], "beam": true,
                "robot": "point"},    # start: N rows, 1 to 8 end-effectors; beam: default
                                      # true for two, false otherwise
                                      # or {"kind": "udp", "port": 50000, "host": "127.0.0.1",
                                      #     "connect_timeout": 1.0}
      "duration": 5.0,                # s
      "rate": 1000.0,                 # Hz
      "clocked_by": "host",           # or "robot" (udp only)
      "sleep": "sleep_spin", "spin_us": 100.0, "catch_up": "skip", "watchdog": 20,
      "coupling": "measured", "priority": null, "cpu": null, "lock_memory": false,
      "record": "run.npz"             # optional: the per-tick arrays (relative to this file)
    }
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from coopdmp._core import (
    ConfigError,
    CooperativeTeam,
    DiscreteDMP,
    PeriodicDMP,
    RealtimeLoop,
    SceneRobot,
    UdpRobot,
    from_json,
)
from coopdmp.io import load

_LOOP_KEYS = (
    "clocked_by",
    "sleep",
    "spin_us",
    "catch_up",
    "watchdog",
    "coupling",
    "priority",
    "cpu",
    "lock_memory",
)
_KEYS = ("team", "robot", "duration", "rate", "record") + _LOOP_KEYS
_SCENE_KEYS = ("kind", "start", "beam", "robot", "gravity")
_UDP_KEYS = ("kind", "port", "host", "connect_timeout")


@dataclass
class LoopConfig:
    """A configured loop: what ``coopdmp loop`` runs."""

    loop: RealtimeLoop
    #: The planner the loop advances: a team, or one DMP.
    team: CooperativeTeam | DiscreteDMP | PeriodicDMP
    duration: float
    record: Path | None


def _unknown(where: str, got: dict[str, Any], allowed: tuple[str, ...]) -> None:
    extra = sorted(set(got) - set(allowed))
    if extra:
        raise ConfigError(f"{where}{extra[0]}: expected one of {', '.join(allowed)}, got an unknown key")


def _robot(spec: Any) -> SceneRobot | UdpRobot:
    if not isinstance(spec, dict):
        raise ConfigError(f"robot: expected an object with 'kind', got {type(spec).__name__}")
    kind = spec.get("kind", "scene")
    args = {k: v for k, v in spec.items() if k != "kind"}
    if kind == "scene":
        _unknown("robot.", spec, _SCENE_KEYS)
        start = args.pop("start", None)
        return SceneRobot(start, **args)
    if kind == "udp":
        _unknown("robot.", spec, _UDP_KEYS)
        if "port" not in args:
            raise ConfigError("robot.port: expected the robot's UDP port, got nothing")
        return UdpRobot(args.pop("port"), **args)
    raise ConfigError(f"robot.kind: expected 'scene' or 'udp', got {kind!r}")


def load_config(path: str | os.PathLike[str]) -> LoopConfig:
    """Read a loop configuration (see the module docs) and build its loop.

    Raises
    ------
    ConfigError
        A malformed file, an unknown key or a missing team, naming the key.
    InvalidArgumentError
        A bad value, naming the argument.
    OSError
        A file cannot be read.
    """
    path = Path(path)
    try:
        raw = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as err:
        raise ConfigError(f"{path}: expected JSON, got {err}") from None
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: expected a JSON object, got {type(raw).__name__}")
    _unknown("", raw, _KEYS)
    if "team" not in raw:
        raise ConfigError("team: expected a saved team (a path or the object), got nothing")
    team_spec = raw["team"]
    team = load(path.parent / team_spec) if isinstance(team_spec, str) else from_json(json.dumps(team_spec))
    if not isinstance(team, (CooperativeTeam, DiscreteDMP, PeriodicDMP)):
        raise ConfigError(
            f"team: expected a saved CooperativeTeam, DiscreteDMP or PeriodicDMP, got {type(team).__name__}"
        )
    robot = _robot(raw.get("robot", {"kind": "scene"}))
    options = {k: raw[k] for k in _LOOP_KEYS if k in raw}
    loop = RealtimeLoop(team, robot, float(raw.get("rate", 1000.0)), **options)
    record = raw.get("record")
    return LoopConfig(
        loop=loop,
        team=team,
        duration=float(raw.get("duration", 5.0)),
        record=None if record is None else path.parent / record,
    )


def format_summary(summary: dict[str, Any]) -> str:
    """The timing summary of a run (``LoopResult.summary`` or a ``SimRobot`` report's) as a
    table, microseconds."""
    rows = []
    for name in ("lateness_us", "period_error_us", "compute_us", "round_trip_us"):
        d = summary.get(name)
        if not isinstance(d, dict) or (name == "round_trip_us" and d.get("max", 0.0) == 0.0):
            continue
        rows.append(
            f"| {name:<16} | "
            + " | ".join(f"{d[k]:9.1f}" for k in ("min", "mean", "std", "p50", "p99", "p999", "max"))
            + " |"
        )
    head = "| quantity (us)    |       min |      mean |       std |       p50 |       p99 |     p99.9 |       max |"
    lines = [head, "|" + "|".join("-" * len(c) for c in head.split("|")[1:-1]) + "|", *rows]
    lines.append(
        f"ticks {summary['ticks']}, missed {summary['missed']} (skipped {summary['skipped']}), "
        f"longest miss run {summary['longest_miss_run']}, on time {100 * summary['on_time_share']:.2f} %, "
        f"page faults {summary['page_faults_minor']} minor / {summary['page_faults_major']} major"
    )
    extra = {k: v for k, v in summary.items() if k.startswith("packets_") or k in ("watchdog_trips", "held_ticks")}
    if extra:
        lines.append(", ".join(f"{k} {v}" for k, v in extra.items()))
    return "\n".join(lines)
