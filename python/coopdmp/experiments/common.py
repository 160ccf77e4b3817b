"""What the paper's experiments share: the result object, parameter overrides, the robot model,
the demonstrations they learn from, and the metrics computed from the records.

Every number that drives a robot (DMP fitting, integration, coupling, impedance, physics) is
computed in the Rust core; this module only generates demonstration data, selects parameters and
reduces recorded arrays to the scalar metrics of the paper's claims.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

import coopdmp
from coopdmp import ConfigError
from coopdmp.progress import LOGGER

# ---------------------------------------------------------------------------------------------
# Results


@dataclass
class Check:
    """One claim of the paper, tested as a number.

    Attributes
    ----------
    claim : str
        The claim in words, e.g. "cooperation lowers the peak internal force by >= 50 %".
    passed : bool
        Whether the numbers show it.
    detail : str
        The numbers behind the verdict.
    """

    claim: str
    passed: bool
    detail: str


@dataclass
class ExperimentResult:
    """What one experiment returns: its parameters, metrics, checks and recorded arrays.

    Attributes
    ----------
    name : str
        Short name (``"fig4"``).
    title : str
        What the experiment reproduces.
    params : dict
        The parameters it ran with (defaults merged with the overrides).
    metrics : dict
        Scalar metrics (floats, with units in their keys: ``_m``, ``_s``, ``_N``, ``_rad``,
        ``_pct``), possibly nested by run.
    checks : list of Check
        The paper's claims as tested numbers.
    runs : dict
        Recorded arrays per run (``SceneRecords`` or dicts of numpy arrays), for plotting.
    notes : list of str
        Findings and deviations from the paper worth stating with the figure.
    wall_s : float
        Seconds the experiment took.
    """

    name: str
    title: str
    params: dict
    metrics: dict = field(default_factory=dict)
    checks: list = field(default_factory=list)
    runs: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    wall_s: float = 0.0

    @property
    def passed(self) -> bool:
        """True when every check passed."""
        return all(c.passed for c in self.checks)

    def check(self, claim: str, passed: bool, detail: str) -> None:
        """Records one claim and whether the numbers show it."""
        self.checks.append(Check(claim, bool(passed), detail))

    def summary(self) -> dict:
        """A JSON-ready dict: name, title, params, metrics, checks, notes, wall time."""
        return {
            "name": self.name,
            "title": self.title,
            "passed": self.passed,
            "params": _jsonable(self.params),
            "metrics": _jsonable(self.metrics),
            "checks": [
                {"claim": c.claim, "passed": c.passed, "detail": c.detail} for c in self.checks
            ],
            "notes": list(self.notes),
            "wall_s": round(self.wall_s, 3),
        }


def _jsonable(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if np.isfinite(v) else None
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


# ---------------------------------------------------------------------------------------------
# Parameters


def merge_params(name: str, defaults: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict:
    """The defaults with ``overrides`` applied; an unknown key or a value of another type is a
    :class:`coopdmp.ConfigError` that names ``name.key``.

    Numbers may replace numbers (an int where a float is expected is fine), lists replace lists of
    the same length, booleans only booleans.
    """
    params = dict(defaults)
    for key, value in overrides.items():
        if key not in defaults:
            known = ", ".join(sorted(defaults))
            raise ConfigError(f"{name}.{key}: expected one of the keys {known}, got '{key}'")
        params[key] = _coerce(f"{name}.{key}", defaults[key], value)
    return params


def require_choice(name: str, params: Mapping[str, Any], key: str, choices: tuple) -> None:
    """Checks ``params[key]`` is one of ``choices``; else a :class:`coopdmp.ConfigError`."""
    if params[key] not in choices:
        allowed = ", ".join(repr(c) for c in choices)
        raise ConfigError(f"{name}.{key}: expected one of {allowed}, got {params[key]!r}")


def require_order(name: str, params: Mapping[str, Any], keys: list[str]) -> None:
    """Checks ``params[keys[0]] < params[keys[1]] < ...`` (a timeline that makes sense); a
    :class:`coopdmp.ConfigError` names the first pair out of order."""
    for a, b in zip(keys, keys[1:]):
        if not params[a] < params[b]:
            raise ConfigError(
                f"{name}.{b}: expected a value > {name}.{a} = {params[a]:g}, got {params[b]:g}"
            )


def _coerce(where: str, default: Any, value: Any) -> Any:
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {value!r}")
        return value
    if isinstance(default, (int, float)):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where}: expected a number, got {value!r}")
        if not np.isfinite(value):
            raise ConfigError(f"{where}: expected a finite number, got {value!r}")
        if isinstance(default, float):
            return float(value)
        # A count or an index: 3.0 is 3, but 0.9 is not an agent.
        if not float(value).is_integer():
            raise ConfigError(f"{where}: expected an integer, got {value!r}")
        return int(value)
    if isinstance(default, (list, tuple)):
        if not isinstance(value, (list, tuple)) or len(value) != len(default):
            raise ConfigError(f"{where}: expected a list of {len(default)} values, got {value!r}")
        return [_coerce(f"{where}[{i}]", d, v) for i, (d, v) in enumerate(zip(default, value))]
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected a string, got {value!r}")
        return value
    return value


def load_config(path: str | Path) -> dict:
    """Reads a JSON file (or TOML, with Python >= 3.11's tomllib) of per-experiment overrides:
    ``{"fig4": {"push_force": 15.0}, "fig5": {"sync": 300.0}}``.

    Raises
    ------
    ConfigError
        If the file cannot be read or parsed, or is not a table of tables.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise ConfigError(
            f"--config: expected a readable file, got '{path}' ({err.strerror})"
        ) from None
    if path.suffix.lower() == ".toml":
        try:
            import tomllib
        except ImportError:  # Python < 3.11
            raise ConfigError("--config: TOML needs Python >= 3.11 (tomllib); use JSON") from None
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as err:
            raise ConfigError(f"--config: expected valid TOML, got {err}") from None
    else:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as err:
            raise ConfigError(f"--config: expected valid JSON, got {err}") from None
    if not isinstance(data, dict) or not all(isinstance(v, dict) for v in data.values()):
        raise ConfigError(
            '--config: expected a table per experiment, e.g. {"fig4": {"push_force": 15.0}}'
        )
    return data


# ---------------------------------------------------------------------------------------------
# Robot model

#: The robot models of the physics experiments (``robot`` key of fig4, fig5, fig6): ``"point"``,
#: one point mass per grip driven by eq (11) exactly; ``"lwr"``, two 7-DoF LWR-like arms under
#: Cartesian impedance control (see :class:`coopdmp.BeamScene`).
ROBOTS = ("point", "lwr")


def robot_keywords(p: Mapping[str, Any], start: np.ndarray, goal: np.ndarray) -> dict:
    """The keywords of :func:`coopdmp.run_experiment` for ``p["robot"]``. For ``"lwr"`` the arm
    bases stand beside each grip's path from ``start[k]`` to ``goal[k]`` ((2, n) arrays, m;
    :func:`coopdmp.arm_bases_beside`): the default placement, outboard on the line between the
    start grips, leaves the workspace on the experiments' 0.6-0.7 m carries."""
    if p["robot"] == "point":
        return {"robot": "point"}
    return {"robot": "lwr", "arm_bases": coopdmp.arm_bases_beside(start, goal)}


def check_arms(res: "ExperimentResult", keys: list[str], kwargs: Mapping[str, Any]) -> None:
    """For the arms: stores how close the runs ``keys`` came to the joint limits and to full
    stretch (``res.metrics["arms"]``) and checks that they stayed clear of both, so that the
    experiment's effects are those of the controller and not of a joint stop or of the edge of
    the workspace. Does nothing for point masses.

    Metrics: ``min_joint_limit_margin_deg``, the smallest ``limit_i - |q_i|`` over runs, time,
    arms and joints, with the ``..._joint`` (1-7) and ``..._arm`` (1, 2) where it occurred;
    ``min_elbow_bend_deg``, the smallest ``|q_4|`` (0 = upper arm and forearm in line: the wrist
    at its full reach of 0.79 m from the shoulder, where the grip cannot move along the arm);
    ``arm_bases_m``, the bases used.
    """
    if kwargs.get("robot") != "lwr":
        return
    margin, where, bend = np.inf, (0, 0), np.inf
    for key in keys:
        rec = res.runs[key]
        q, limits = np.asarray(rec.joint_angles), np.asarray(rec.joint_limits)
        # Distance to the nearer of each joint's lower and upper limit, (T, N, 7).
        m = np.minimum(q - limits[:, 0], limits[:, 1] - q)
        i = np.unravel_index(int(np.argmin(m)), m.shape)
        if m[i] < margin:
            margin, where = float(m[i]), (int(i[1]), int(i[2]))
        bend = min(bend, float(np.min(np.abs(q[:, :, ELBOW]))))
    res.metrics["arms"] = {
        "min_joint_limit_margin_deg": float(np.rad2deg(margin)),
        "min_joint_limit_margin_joint": where[1] + 1,
        "min_joint_limit_margin_arm": where[0] + 1,
        "min_elbow_bend_deg": float(np.rad2deg(bend)),
        "arm_bases_m": np.asarray(kwargs["arm_bases"]).tolist(),
    }
    a = res.metrics["arms"]
    res.check(
        f"the arms stay >= {MIN_LIMIT_MARGIN_DEG:g} deg inside their joint limits and their elbows "
        f"bent >= {MIN_ELBOW_BEND_DEG:g} deg (inside the reach)",
        a["min_joint_limit_margin_deg"] >= MIN_LIMIT_MARGIN_DEG
        and a["min_elbow_bend_deg"] >= MIN_ELBOW_BEND_DEG,
        f"closest to a limit: {a['min_joint_limit_margin_deg']:.1f} deg (joint "
        f"{a['min_joint_limit_margin_joint']} of arm {a['min_joint_limit_margin_arm']}); "
        f"least elbow bend {a['min_elbow_bend_deg']:.1f} deg",
    )


#: Index of the elbow joint (the LWR's joint 4, a pitch joint; 0 rad is the arm stretched out).
ELBOW = 3
#: Joint-limit margin the arms must keep (deg). Any positive margin means no joint stop took part
#: in the run; a run that comes closer than 5 deg is one small change of the motion away from
#: one, so it is flagged rather than passed. The default runs keep 8.7 deg (fig5) to 20 deg.
MIN_LIMIT_MARGIN_DEG = 5.0
#: Elbow bend the arms must keep (deg): the wrist moves along the arm (towards or away from the
#: shoulder) at l1 l2 sin(q_4) / r per unit elbow rate (l1 = 0.40 m, l2 = 0.39 m, r the
#: shoulder-wrist distance), zero with the arm stretched out; at 15 deg still 0.05 m/rad (0.28 at
#: 90 deg), the wrist 0.783 m from the shoulder (reach 0.79 m). The default runs keep 68 deg.
MIN_ELBOW_BEND_DEG = 15.0


# ---------------------------------------------------------------------------------------------
# Progress


class Progress:
    """Plain-text progress lines on stderr (``[fig5] 2/3 paper equations only ... 0.8 s``),
    silent when ``enabled`` is False; each line is also an INFO record of the ``coopdmp`` logger
    (:mod:`coopdmp.progress`)."""

    def __init__(self, name: str, total: int, enabled: bool = True):
        self.name, self.total, self.enabled = name, total, enabled
        self.done = 0
        self.t0 = time.perf_counter()

    def __call__(self, what: str) -> None:
        self.done += 1
        elapsed = time.perf_counter() - self.t0
        line = f"[{self.name}] {self.done}/{self.total} {what} ({elapsed:.1f} s)"
        # Logged whatever `enabled` says (coopdmp.progress: the logger "coopdmp", INFO).
        LOGGER.info("reproduce %s", line)
        if self.enabled:
            print(line, file=sys.stderr, flush=True)


def timed(fn: Callable[[], ExperimentResult]) -> ExperimentResult:
    """Runs ``fn`` and stores its wall time in the result."""
    t0 = time.perf_counter()
    result = fn()
    result.wall_s = time.perf_counter() - t0
    return result


# ---------------------------------------------------------------------------------------------
# Demonstrations (deterministic, smooth)


def min_jerk(u: np.ndarray) -> np.ndarray:
    """The minimum-jerk blend 10 u^3 - 15 u^4 + 6 u^5 from 0 to 1 on u in [0, 1], with zero
    velocity and acceleration at both ends."""
    u = np.clip(u, 0.0, 1.0)
    return 10 * u**3 - 15 * u**4 + 6 * u**5


def beam_carry_demo(
    duration: float,
    start_center: tuple[float, float],
    end_center: tuple[float, float],
    length: float,
    turn_deg: float,
    bow: float,
    samples: int = 2001,
    time_scale: tuple[float, float] = (1.0, 1.0),
    end_offset: tuple[float, float] = (0.0, 0.0),
) -> tuple[np.ndarray, list[np.ndarray]]:
    """A planar demonstration of two hands carrying a beam of ``length`` (m): its centre moves
    from ``start_center`` to ``end_center`` (m) along a path bowed sideways by ``bow`` (m) while
    the beam turns by ``turn_deg``, starting along +y; minimum-jerk timing over ``duration`` s.

    ``time_scale[i]`` < 1 makes hand i finish its part earlier (then rest), ``end_offset[i]`` (m)
    moves hand i's goal outwards along the beam: both make the two demonstrations violate the
    formation (Section IV-D). Returns ``t`` (T,) and one (T, 2) array per hand.
    """
    grips = [(90.0, -length / 2), (90.0, length / 2)]
    return carry_demo(
        duration, start_center, end_center, grips, turn_deg, bow, samples, time_scale, end_offset
    )


def carry_demo(
    duration: float,
    start_center: tuple[float, float],
    end_center: tuple[float, float],
    grips: list[tuple[float, float]],
    turn_deg: float,
    bow: float,
    samples: int = 2001,
    time_scale: tuple[float, ...] | None = None,
    end_offset: tuple[float, ...] | None = None,
    end_shift: np.ndarray | None = None,
) -> tuple[np.ndarray, list[np.ndarray]]:
    """A planar demonstration of N hands carrying one rigid object (a beam, a plate): its centre
    moves from ``start_center`` to ``end_center`` (m) along a path bowed sideways by ``bow`` (m)
    while it turns by ``turn_deg``; minimum-jerk timing over ``duration`` s.

    ``grips[k] = (bearing_deg, radius)`` places hand k at the start ``radius`` m from the centre
    in the direction ``bearing_deg`` from +x (a negative radius points the opposite way: the
    beam's first hand). Each hand may disagree with the object, so that the demonstrations
    violate the formation (Section IV-D): ``time_scale[k]`` < 1 makes hand k finish its part
    earlier (then rest), ``end_offset[k]`` (m) moves its goal outwards along its radius and
    ``end_shift[k]`` ((N, 2), m) moves it by a vector, both blended in with the hand's timing.
    Returns ``t`` (T,) and one (T, 2) array per hand.
    """
    n = len(grips)
    time_scale = (1.0,) * n if time_scale is None else time_scale
    end_offset = (0.0,) * n if end_offset is None else end_offset
    t = np.linspace(0.0, duration, samples)
    c0, c1 = np.asarray(start_center, float), np.asarray(end_center, float)
    chord = c1 - c0
    normal = np.array([-chord[1], chord[0]]) / max(np.linalg.norm(chord), 1e-12)
    hands = []
    for i, (bearing, radius) in enumerate(grips):
        s = min_jerk(t / (duration * time_scale[i]))
        center = c0 + np.outer(s, chord) + np.outer(bow * np.sin(np.pi * s), normal)
        angle = np.deg2rad(bearing + turn_deg * s)
        axis = np.stack([np.cos(angle), np.sin(angle)], axis=1)
        sign = float(np.copysign(1.0, radius))
        half = abs(radius) + end_offset[i] * s
        hand = center + sign * half[:, None] * axis
        if end_shift is not None:
            hand = hand + np.outer(s, end_shift[i])
        hands.append(hand)
    return t, hands


def periodic_demo(
    omega: float, amplitude: float, center: float, cycles: float = 2.0, samples_per_cycle: int = 400
) -> tuple[np.ndarray, np.ndarray]:
    """A sine ``center + amplitude sin(omega t)`` (m) over ``cycles`` periods, shape (T, 1)."""
    period = 2 * np.pi / omega
    t = np.linspace(0.0, cycles * period, int(cycles * samples_per_cycle), endpoint=False)
    return t, (center + amplitude * np.sin(omega * t))[:, None]


# ---------------------------------------------------------------------------------------------
# Metrics


def window(t: np.ndarray, t0: float, t1: float = np.inf) -> np.ndarray:
    """Boolean mask of ``t0 <= t < t1``."""
    return (t >= t0) & (t < t1)


def rms(values: np.ndarray) -> float:
    """Root mean square (0 for an empty array)."""
    values = np.asarray(values, float)
    return float(np.sqrt(np.mean(values**2))) if values.size else 0.0


def peak(values: np.ndarray) -> float:
    """Largest absolute value (0 for an empty array)."""
    values = np.asarray(values, float)
    return float(np.max(np.abs(values))) if values.size else 0.0


def settle_time(t: np.ndarray, values: np.ndarray, threshold: float, after: float) -> float:
    """Seconds from ``after`` until ``|values|`` falls below ``threshold`` for good (stays below to
    the end of the record); 0 if it is already below, ``inf`` if it never settles."""
    t = np.asarray(t)
    above = (np.abs(values) >= threshold) & (t >= after)
    if not above.any():
        return 0.0
    last = int(np.nonzero(above)[0][-1])
    if last == len(t) - 1:
        return float("inf")
    return float(t[last + 1] - after)


def wrap(angle: np.ndarray) -> np.ndarray:
    """Angles wrapped to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi
