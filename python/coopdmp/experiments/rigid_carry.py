"""Beyond the paper: a rigid carry in 6-D, with the internal force and moment (issue 17).

Two carriers hold a 0.5 m, 1 kg beam rigidly (``grip="rigid"``: with ``robot="point"`` each
carrier a rigid body of 10 kg and 0.1 kg m^2 welded to it under the 6-D impedance, eq 11 and its
rotational twin; with ``robot="lwr"`` two 7-DoF arms on fixed joints holding it from above, their grips turned
by the planned orientations from where their rest postures hold them) and lift it by
``lift`` m while carrying it sideways and turning it ``turn_deg`` about the vertical. Each robot
has its own pose DMP (position and orientation on one phase, the paper's Table I preset) learned
from its own demonstration, and the two disagree as in Fig. 6 and in orientation: robot 2's hand
ends ``goal_offset`` further out along the beam, finishes in ``time_scale`` of the time, and ends
turned by ``orientation_offset_deg`` about the tilted axis ``orientation_axis`` (blended in with
its timing). A rigid grasp turns every disagreement into an internal wrench: length into
squeeze, timing into shear across the beam while it turns and lifts, orientation into twist
and bending moments. The internal wrench is the grip wrenches' part in the null space of the
grasp matrix (:class:`coopdmp.RigidGrasp`); ``internal_force_norm`` and ``internal_moment`` are
its largest force and moment over the two grips.

Four runs, all with the coupling from the plans (a :class:`coopdmp.PoseTeam`, planned):

- ``off``: no cooperation;
- ``position``: the paper's coupling of the positions by distance (eq 10), orientations free;
- ``orientation``: that and the orientation coupling (the edge wants equal orientations, the
  grasp's);
- ``pose``: the positions coupled towards the grasp's relative position (the displacement
  coupling, ``relative_positions``, ``docs/pose_coupling.md``) and the orientations coupled.

Finding (default parameters): coupling the positions by distance removes the squeeze but not the
moment; coupling the orientations too removes the twist, but the distance coupling cannot see the
plans drifting apart across the beam (robot 2 ahead in the turn and the lift), so the shear and
the moments that balance it stay. Only the relative positions together with the orientations
remove both: the check asks the pose coupling to lower the peak internal force and the peak
internal moment by at least ``min_reduction_pct`` each.

Parameters (keys of ``run``'s overrides and of the ``rigid`` table of ``--config``)
-----------------------------------------------------------------------------------
demo_duration, duration : float
    Demonstration and run lengths (s). Default 8, 12.
settle : float
    How long the carriers hold the beam at the start poses before the plans start (s), so that
    the carry starts from the grasp's static equilibrium under the beam's weight. Default 0.5:
    the arms take up the weight in about 0.2 s (their impedance's 4 rad/s), and the fixed
    joints ring meanwhile (1.3 N internal force in the first 2 ms). Recorded, but not counted
    in the metrics.
length, mass : float
    Beam length (m) and mass (kg). Default 0.5, 1.
gravity : bool
    Whether the beam has weight. Default True (the carriers lift it).
start_center, end_center : [float, float, float]
    The beam's middle at the start and the end of the demonstrations (m). Default (0, 0, 0),
    (0.3, 0.2, 0.3): a lift of 0.3 m.
turn_deg : float
    How far the beam turns about the vertical (degrees). Default 90.
goal_offset : float
    How much further out robot 2's demonstrated goal is along the beam (m). Default 0.03.
time_scale : float
    Robot 2's demonstration finishes in this fraction of the time. Default 0.9.
orientation_offset_deg : float
    How far robot 2's demonstrated goal orientation is turned off the beam's (degrees). Default 8.
orientation_axis : [float, float, float]
    The axis of that turn, in the hand's frame (normalised). Default (0.3, 1, 0.2).
n_basis : int
    Kernels per DoF. Default 50.
kappa, eta : float
    Position cooperation weights (Table I: 10, 10).
orientation_kappa : float
    kappa_R of the orientation coupling. Default 10.
length_scale : float
    L (m/rad) of the pose error's phase slowing. Default 0.1.
min_reduction_pct : float
    Reduction of the peak internal force and of the peak internal moment the pose coupling must
    reach against no cooperation (%). Default 50.
robot : str
    'point' (default) or 'lwr' (two 7-DoF LWR-like arms, bases beside each grip's path, see
    :func:`coopdmp.arm_bases_beside`); with 'lwr' a further check asks the arms to stay clear of
    their joint limits and of full stretch.
seed : int
    Unused (deterministic).
"""

from __future__ import annotations

import warnings

import numpy as np

import coopdmp

from .common import (
    ROBOTS,
    ExperimentResult,
    Progress,
    check_arms,
    merge_params,
    min_jerk,
    peak,
    require_choice,
    rms,
    robot_keywords,
    timed,
)

NAME = "rigid"
TITLE = "Rigid carry in 6-D: internal force and moment, with position and pose coupling"

#: Column headers of :func:`table`.
TABLE_COLUMNS = ("without cooperation", "with cooperation")


DEFAULTS = {
    "demo_duration": 8.0,
    "duration": 12.0,
    "settle": 0.5,
    "length": 0.5,
    "mass": 1.0,
    "gravity": True,
    "start_center": [0.0, 0.0, 0.0],
    "end_center": [0.3, 0.2, 0.3],
    "turn_deg": 90.0,
    "goal_offset": 0.03,
    "time_scale": 0.9,
    "orientation_offset_deg": 8.0,
    "orientation_axis": [0.3, 1.0, 0.2],
    "n_basis": 50,
    "kappa": 10.0,
    "eta": 10.0,
    "orientation_kappa": 10.0,
    "length_scale": 0.1,
    "min_reduction_pct": 50.0,
    "robot": "point",
    "seed": 0,
}

#: (key, label) per run.
RUNS = (
    ("off", "without cooperation"),
    ("position", "positions coupled by distance (eq 10)"),
    ("orientation", "distance and orientations coupled"),
    ("pose", "relative positions and orientations coupled (pose)"),
)

#: The physics step (s).
DT = 1e-3

#: With ``robot="lwr"``: the arms' rest posture (rad), the flange pointing down, so that the
#: beam held from above turns about the vertical by the last joint (the default posture's level
#: flange would take the wrist to its limit on a 90 degree turn).
ARM_POSTURE = tuple(np.deg2rad([0.0, 15.0, 0.0, 105.0, 0.0, 60.0, 0.0]).tolist())


def params(**overrides) -> dict:
    """The defaults with ``overrides`` applied and checked (unknown keys, wrong types
    raise :class:`coopdmp.ConfigError`)."""
    p = merge_params(NAME, DEFAULTS, overrides)
    require_choice(NAME, p, "robot", ROBOTS)
    if np.linalg.norm(p["orientation_axis"]) == 0.0:
        raise coopdmp.ConfigError(f"{NAME}.orientation_axis: expected a non-zero vector, got (0, 0, 0)")
    if not np.isfinite(p["settle"]) or p["settle"] < 0:
        raise coopdmp.ConfigError(f"{NAME}.settle: expected a finite time >= 0 s, got {p['settle']!r}")
    return p


def run(progress: bool = False, **overrides) -> ExperimentResult:
    """Carries the beam on rigid grips without cooperation, with position and with pose coupling.

    Parameters
    ----------
    progress : bool
        Print a line per run to stderr.
    **overrides
        Any key of :data:`DEFAULTS`.

    Returns
    -------
    ExperimentResult
        ``runs["off"]``, ``runs["position"]``, ``runs["orientation"]`` and ``runs["pose"]`` are
        :class:`coopdmp.SceneRecords` of the rigid scene; ``runs["demo"]`` holds the two
        demonstrations (``t``, ``x`` (2, T, 3), ``q`` (2, T, 4)).
    """
    return timed(lambda: _run(params(**overrides), progress))


def _quat_z(angle: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of turns by ``angle`` (rad) about z, shape (T, 4)."""
    z = np.zeros_like(angle)
    return np.stack([np.cos(angle / 2), z, z, np.sin(angle / 2)], axis=-1)


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products row by row, (w, x, y, z)."""
    w1, x1, y1, z1 = np.moveaxis(a, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ],
        axis=-1,
    )


def demonstrations(p: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The two hands' demonstrated poses: ``t`` (T,), ``x`` (2, T, 3) m, ``q`` (2, T, 4).

    The beam's middle moves on a straight line from ``start_center`` to ``end_center`` while it
    turns by ``turn_deg`` about z, minimum-jerk timing; hand k holds end k (``-+length/2``
    along the beam's x axis) in the beam's orientation. Robot 2's hand disagrees as the module
    docs say, each disagreement blended in with its own timing.
    """
    t = np.linspace(0.0, p["demo_duration"], 2001)
    c0, c1 = np.asarray(p["start_center"], float), np.asarray(p["end_center"], float)
    axis = np.asarray(p["orientation_axis"], float)
    axis = axis / np.linalg.norm(axis)
    xs, qs = [], []
    for k, side in enumerate((-1.0, 1.0)):
        scale = 1.0 if k == 0 else p["time_scale"]
        s = min_jerk(t / (p["demo_duration"] * scale))
        center = c0 + np.outer(s, c1 - c0)
        yaw = np.deg2rad(p["turn_deg"]) * s
        reach = side * (p["length"] / 2 + (p["goal_offset"] * s if k == 1 else 0.0))
        xs.append(center + np.stack([reach * np.cos(yaw), reach * np.sin(yaw), 0 * yaw], axis=-1))
        q = _quat_z(yaw)
        if k == 1:
            half = np.deg2rad(p["orientation_offset_deg"]) * s / 2
            off = np.column_stack([np.cos(half), np.outer(np.sin(half), axis)])
            q = _qmul(q, off)
        qs.append(q)
    return t, np.array(xs), np.array(qs)


def _carry(p: dict, dmps: list, key: str, robot: dict) -> coopdmp.SceneRecords:
    """One run: the team plans, the rigid scene tracks poses (desired accelerations by
    differences of the planned rates). The planned orientations start at the identity (the
    beam's frame); each carrier's desired orientation is the plan applied to its own start
    orientation (the identity for point bodies, the rest posture's grip for an arm)."""
    formation = coopdmp.Formation.from_edges(2, 3, [(0, 1, p["length"], 1.0)])
    kw = {"kappa": p["kappa"], "eta": p["eta"], "relative": [[1.0, 0.0, 0.0, 0.0]]}
    if key in ("off", "position"):
        kw.update(orientation_kappa=0.0, length=0.0)
    else:
        kw.update(orientation_kappa=p["orientation_kappa"], length=p["length_scale"])
    if key == "pose":
        # Robot 1's grip seen from robot 2's frame: the beam's length along -x (the grasp).
        kw["relative_positions"] = [[-p["length"], 0.0, 0.0]]
    with warnings.catch_warnings():
        # On purpose: the demonstrated goals disagree with the beam.
        warnings.simplefilter("ignore", coopdmp.FormationWarning)
        team = coopdmp.PoseTeam(dmps, formation, **kw)
    team.set_cooperation(key != "off")
    scene = coopdmp.BeamScene(
        team.positions,
        grip="rigid",
        beam={"length": p["length"], "mass": p["mass"]},
        gravity=bool(p["gravity"]),
        **robot,
    )
    q0 = scene.orientations.copy()
    x0 = team.positions.copy()
    for _ in range(_settle_steps(p)):
        scene.step_pose(x0, q0)
    v_prev, w_prev = team.velocities.copy(), team.angular_velocities.copy()
    for _ in range(int(round(p["duration"] / DT))):
        x, q = team.step(DT)
        v, w = team.velocities, team.angular_velocities
        scene.step_pose(
            x, _qmul(q, q0), desired_v=v, desired_a=(v - v_prev) / DT,
            desired_omega=w, desired_alpha=(w - w_prev) / DT,
        )
        v_prev, w_prev = v.copy(), w.copy()
    return scene.records


def _settle_steps(p: dict) -> int:
    return int(round(p["settle"] / DT))


def _angle_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angles (rad) between rows of unit quaternions."""
    return 2 * np.arccos(np.clip(np.abs(np.sum(a * b, axis=-1)), 0.0, 1.0))


def _metrics(rec: coopdmp.SceneRecords, length: float, settle: int) -> dict:
    """The metrics of the carry, after the ``settle`` steps at the start."""
    f, m = np.asarray(rec.internal_force_norm)[settle:], np.asarray(rec.internal_moment)[settle:]
    # The plans: the desired orientations less each carrier's start orientation (the first
    # recorded one, measured at t = 0).
    q0 = np.asarray(rec.orientation)[0] * np.array([1.0, -1.0, -1.0, -1.0])
    qd = _qmul(np.asarray(rec.orientation_desired)[settle:], q0[None])
    # The plans' miss of the grasp: x_1 - x_2 against -length along robot 2's planned x axis.
    w, xq, yq, zq = np.moveaxis(qd[:, 1], -1, 0)
    x_axis = np.column_stack([1 - 2 * (yq**2 + zq**2), 2 * (xq * yq + w * zq), 2 * (xq * zq - w * yq)])
    xd = np.asarray(rec.xd)[settle:]
    miss = xd[:, 0] - xd[:, 1] + length * x_axis
    return {
        "peak_internal_force_N": peak(f),
        "rms_internal_force_N": rms(f),
        "peak_internal_moment_Nm": peak(m),
        "rms_internal_moment_Nm": rms(m),
        "final_internal_force_N": float(f[-1]),
        "final_internal_moment_Nm": float(m[-1]),
        "peak_planned_orientation_error_rad": peak(_angle_between(qd[:, 0], qd[:, 1])),
        "peak_planned_grasp_miss_m": peak(np.linalg.norm(miss, axis=1)),
    }


def _run(p: dict, progress: bool) -> ExperimentResult:
    res = ExperimentResult(NAME, TITLE, p)
    t, xs, qs = demonstrations(p)
    res.runs["demo"] = {"t": t, "x": xs, "q": qs}
    dmps = []
    for x, q in zip(xs, qs):
        # The paper's Table I preset (as fig6's DiscreteDMP.paper), for position and orientation.
        dmp = coopdmp.PoseDMP(n_basis=p["n_basis"], alpha=5.0, beta=0.01, gamma=0.01, tau=0.05)
        dmp.fit(t, x, q)
        dmps.append(dmp)
    robot = robot_keywords(p, xs[:, 0], xs[:, -1])
    if p["robot"] == "lwr":
        robot["arm_posture"] = ARM_POSTURE
    step = Progress(NAME, len(RUNS), progress)
    for key, label in RUNS:
        rec = _carry(p, dmps, key, robot)
        res.runs[key] = rec
        res.metrics[key] = _metrics(rec, p["length"], _settle_steps(p))
        step(label)
    off = res.metrics["off"]
    for key, _ in RUNS[1:]:
        m = res.metrics[key]
        m["force_reduction_pct"] = 100 * (1 - m["peak_internal_force_N"] / off["peak_internal_force_N"])
        m["moment_reduction_pct"] = 100 * (
            1 - m["peak_internal_moment_Nm"] / off["peak_internal_moment_Nm"]
        )
    po = res.metrics["pose"]
    need = p["min_reduction_pct"]
    res.check(
        f"pose coupling lowers the peak internal force and the peak internal moment by >= {need:g} %",
        min(po["force_reduction_pct"], po["moment_reduction_pct"]) >= need,
        f"force {off['peak_internal_force_N']:.2f} -> {po['peak_internal_force_N']:.3f} N "
        f"({po['force_reduction_pct']:.1f} %), moment {off['peak_internal_moment_Nm']:.3f} -> "
        f"{po['peak_internal_moment_Nm']:.4f} N m ({po['moment_reduction_pct']:.1f} %)",
    )
    check_arms(res, [key for key, _ in RUNS], robot)
    pos, ori = res.metrics["position"], res.metrics["orientation"]
    res.notes.append(
        "Finding: coupling the positions by distance lowers the peak internal force by "
        f"{pos['force_reduction_pct']:.0f} % but the moment by {pos['moment_reduction_pct']:.0f} %; "
        "coupling the orientations too brings the planned orientations within "
        f"{ori['peak_planned_orientation_error_rad'] * 1e3:.1f} mrad of each other (against "
        f"{off['peak_planned_orientation_error_rad'] * 1e3:.0f} mrad) and the moment down by "
        f"{ori['moment_reduction_pct']:.0f} %, while the plans still miss the grasp's relative "
        f"position by up to {ori['peak_planned_grasp_miss_m'] * 1e3:.0f} mm with the distance "
        "held (robot 2 ahead in the turn and the lift): that shear, and the moments that balance "
        f"it, are what the relative positions remove (miss {po['peak_planned_grasp_miss_m'] * 1e3:.2f} "
        f"mm, moment -{po['moment_reduction_pct']:.1f} %)."
    )
    return res


def table(result: ExperimentResult) -> list[tuple[str, str, str]]:
    """Rows ``(quantity, without cooperation, with cooperation)``: the peak internal force and
    moment per coupling, and the plans' largest miss of the grasp."""
    off = result.metrics["off"]
    rows = []
    for key, label in RUNS[1:]:
        m = result.metrics[key]
        rows.append(
            (
                f"peak internal force (N), {label}",
                f"{off['peak_internal_force_N']:.2f}",
                f"{m['peak_internal_force_N']:.3f} (-{m['force_reduction_pct']:.1f} %)",
            )
        )
    for key, label in RUNS[1:]:
        m = result.metrics[key]
        rows.append(
            (
                f"peak internal moment (N m), {label}",
                f"{off['peak_internal_moment_Nm']:.3f}",
                f"{m['peak_internal_moment_Nm']:.4f} (-{m['moment_reduction_pct']:.1f} %)",
            )
        )
    po = result.metrics["pose"]
    rows.append(
        (
            "largest planned miss of the grasp (mm), pose coupling",
            f"{off['peak_planned_grasp_miss_m'] * 1e3:.1f}",
            f"{po['peak_planned_grasp_miss_m'] * 1e3:.2f}",
        )
    )
    return rows
