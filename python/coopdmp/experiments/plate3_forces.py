"""Three robots carry a plate (issue 18): internal forces per edge, with and without cooperation.

Beyond the paper, Fig. 6 with N = 3: three carriers (point masses, or with ``robot="lwr"`` three
7-DoF arms) hold a rigid triangular plate (the scene's default: 0.5 m sides, 2 kg, 1 cm thick)
at its corners on rotationally free (spherical) grips and carry it ``end_center - start_center`` (0.6 m) while it turns. Each robot's
DMP is learned on its own from its own demonstration, and the three demonstrations disagree with
the plate and with each other: each corner's goal is off by a random in-plane vector of
``goal_offset`` m, its path wobbles by up to about ``wobble`` m on the way, and the corners
finish at their own ``time_scale``. Through the impedance controllers (eq 11) the disagreement
becomes internal force on the plate, one tension per edge of the complete grip graph
(:attr:`coopdmp.SceneRecords.tensions`, positive = tension). Mid-way one carrier is pushed.

The conditions are fig6's: no cooperation; coupling from the plans; coupling from the measured
grips; measured coupling with the force term (:attr:`coopdmp.CooperativeTeam.force_gain`, each
plan yielding to the internal force its grip feels, the sum of its edges' tensions along the
edges); and that team after practising the carry while learning the term's feedforward by
iterative learning control (:meth:`coopdmp.CooperativeTeam.learn_feedforward`). The practice
carries are undisturbed and only the carry after them is pushed: the ILC learns what repeats (the
demonstrations' disagreement), and a push is a one-off.

The ILC needs a phase lead here (fig6's beam does without). Measured over ten undisturbed
practice carries with lambda = 2e-4 m/N: with a lead of 20 steps the peak falls at every
repetition, 1.96 -> 0.025 N; with none it falls for five, then grows (16 N by the tenth), its
high-frequency part amplified from one repetition to the next. Learning the push as well
diverges even with the lead (the default push in every repetition: 2.37 -> 0.63 N by the
fourth, 4.9 N by the eighth): a force that changes within a fraction of a second lies beyond the
bandwidth in which this unfiltered law converges.

Findings (default parameters): as for the beam, the coupling from the measured grips cannot see
the plans' disagreement through the rigid plate, and the coupling from the plans removes it
(what is left of its peak is the push's own). The force term and the ILC lower the peak
internal force by more than half; during the push the push's own internal force (the pushed
carrier's impedance loads the plate until the other plans follow) is their floor.

Parameters (keys of ``run``'s overrides and of the ``plate3`` table of ``--config``)
---------------------------------------------------------------------------------------
demo_duration, duration : float
    Demonstration and run lengths (s). Default 8, 12.
side, mass : float
    The equilateral plate's side (m) and mass (kg). Default 0.5, 2 (the scene's default plate).
gravity : bool
    Whether the plate has weight (it loads the grips vertically, out of the plans' plane).
    Default False.
start_center, end_center : [float, float]
    The plate's centroid at the start and the end of the demonstrations (m). Default (0, 0),
    (0.6, 0).
turn_deg, bow : float
    How far the plate turns (degrees) and how far its centre's path bows sideways (m). Default
    20, 0.05.
goal_offset : float
    Length of each corner's random goal offset (m). Default 0.02.
wobble : float
    Scale of each demonstration's random deviation on the way (m, zero at both ends). Default
    0.003.
time_scale : [float, float, float]
    The fraction of the time in which each corner's demonstration finishes. Default (1, 0.95,
    0.9).
push_agent : int
    Which carrier is pushed (0-2). Default 2.
push_t0, push_t1 : float
    Push interval (s). Default 3, 4.
push_force : [float, float]
    Push force in the plane (N). Default (0, 5), sideways to the carry.
push_ramp : float
    Time over which the push rises and falls (s), in ``PUSH_STAIRS`` steps. Default 0.3.
n_basis : int
    Kernels per DoF. Default 50.
regression : str
    How the forcing term is fitted: 'ridge' (default), 'lwr' or 'lwpr'.
kappa, eta : float
    Cooperation weights (Table I: 10, 10).
force_gain : float
    kappa_F of the force coupling run (m/N). Default 2.5e-4 (fig6's, inside the loop's stability
    bound tau / D = 4.2e-4 m/N).
min_force_reduction_pct : float
    Reduction of the peak internal force the force term and the ILC must each reach against no
    cooperation (%). Default 50.
ilc_gain, ilc_lead : float, int
    Learning gain lambda (m/N) and phase lead (steps) of the ILC. Default 2e-4 (fig6's), 20.
ilc_repetitions : int
    Undisturbed practice carries of the ILC, each followed by a learning step (the first with
    nothing learned); the pushed carry comes after them. Default 5.
robot : str
    'point' (default) or 'lwr' (three 7-DoF LWR-like arms, each base beside its corner's path,
    see :func:`coopdmp.arm_bases_beside`); with 'lwr' a further check asks the arms to stay clear
    of their joint limits and of full stretch.
seed : int
    Seed of the demonstrations' disagreement (goal offsets and wobbles). Default 0.
"""

from __future__ import annotations

import warnings

import numpy as np

import coopdmp

from .common import (
    ExperimentResult,
    check_arms,
    robot_keywords,
    Progress,
    carry_demo,
    merge_params,
    peak,
    require_choice,
    require_order,
    rms,
    timed,
    window,
)

NAME = "plate3"
TITLE = "Plate with three carriers: internal force per edge, with and without cooperation"

#: Column headers of :func:`table`.
TABLE_COLUMNS = ("without cooperation", "with cooperation")

#: The robot models this experiment runs with.
ROBOTS = ("point", "lwr")

DEFAULTS = {
    "demo_duration": 8.0,
    "duration": 12.0,
    "side": 0.5,
    "mass": 2.0,
    "gravity": False,
    "start_center": [0.0, 0.0],
    "end_center": [0.6, 0.0],
    "turn_deg": 20.0,
    "bow": 0.05,
    "goal_offset": 0.02,
    "wobble": 0.003,
    "time_scale": [1.0, 0.95, 0.9],
    "push_agent": 2,
    "push_t0": 3.0,
    "push_t1": 4.0,
    "push_force": [0.0, 5.0],
    "push_ramp": 0.3,
    "n_basis": 50,
    "regression": "ridge",
    "kappa": 10.0,
    "eta": 10.0,
    "force_gain": 2.5e-4,
    "min_force_reduction_pct": 50.0,
    "ilc_gain": 2e-4,
    "ilc_lead": 20,
    "ilc_repetitions": 5,
    "robot": "point",
    "seed": 0,
}

#: Steps of the push's rise and fall (see ``push_ramp``).
PUSH_STAIRS = 10

#: The single runs: key, cooperation, coupling source, force term, label.
RUNS = (
    ("off", False, "planned", False, "without cooperation"),
    ("planned", True, "planned", False, "cooperation, coupling from the plans"),
    ("measured", True, "measured", False, "cooperation, coupling from measured grips"),
    ("force", True, "measured", True, "measured coupling with the force term"),
)


def params(**overrides) -> dict:
    """The defaults with ``overrides`` applied and checked (unknown keys, wrong types, a timeline
    out of order raise :class:`coopdmp.ConfigError`)."""
    p = merge_params(NAME, DEFAULTS, overrides)
    for key, least in (("ilc_repetitions", 1), ("ilc_lead", 0)):
        v = p[key]
        if v < least:
            raise coopdmp.ConfigError(f"{NAME}.{key}: expected an integer >= {least}, got {v!r}")
    require_choice(NAME, p, "regression", ("ridge", "lwr", "lwpr"))
    require_choice(NAME, p, "robot", ROBOTS)
    require_choice(NAME, p, "push_agent", (0, 1, 2))
    require_order(NAME, p, ["push_t0", "push_t1", "duration"])
    half = (p["push_t1"] - p["push_t0"]) / 2
    if not 0.0 <= p["push_ramp"] < half:
        raise coopdmp.ConfigError(
            f"{NAME}.push_ramp: expected a value in [0, {half:g}) (half the push), "
            f"got {p['push_ramp']:g}"
        )
    return p


def run(progress: bool = False, **overrides) -> ExperimentResult:
    """Runs the plate carry in each condition, and the ILC's practice carries and pushed carry.

    Parameters
    ----------
    progress : bool
        Print a line per run to stderr.
    **overrides
        Any key of :data:`DEFAULTS`.

    Returns
    -------
    ExperimentResult
        ``runs["off"]``, ``runs["planned"]``, ``runs["measured"]``, ``runs["force"]`` and
        ``runs["ilc"]`` (the pushed carry after the ILC's practice) are
        :class:`coopdmp.SceneRecords`; ``runs["ilc_first"]`` is the first (undisturbed) practice
        carry, with nothing learned yet; ``runs["demo"]`` holds the three
        demonstrations. Metrics per run: peak and RMS tension per edge (lists in the order of
        ``edges``), the peak over all edges and its reduction against no cooperation, and the
        largest measured and planned edge length errors during the push.
    """
    return timed(lambda: _run(params(**overrides), progress))


def demonstrations(p: dict) -> tuple[np.ndarray, list[np.ndarray], np.ndarray]:
    """The three corners' demonstrations: ``t`` (T,), one (T, 2) array per corner, and the
    plate's corners at the start ((3, 3), m, from the scene itself).

    Every corner follows the plate's rigid carry (:func:`carry_demo`) but for its own
    disagreement, drawn from ``seed``: a goal offset of ``goal_offset`` m in a random direction
    and a wobble ``(a_1 + a_2 cos(pi u)) sin(pi u)^3`` (u = t / demo_duration; ``a_j`` normal of
    standard deviation ``wobble`` per axis), at rest at both ends so that every demonstration
    starts still at its corner of the plate, as the scene requires.
    """
    rng = np.random.default_rng(p["seed"])
    corners = coopdmp.BeamScene(plate=_plate(p)).positions
    grips = [(float(np.degrees(np.arctan2(y, x))), float(np.hypot(x, y))) for x, y, _ in corners]
    bearing = rng.uniform(0.0, 2 * np.pi, 3)
    shift = p["goal_offset"] * np.stack([np.cos(bearing), np.sin(bearing)], axis=1)
    t, hands = carry_demo(
        p["demo_duration"],
        p["start_center"],
        p["end_center"],
        grips,
        p["turn_deg"],
        p["bow"],
        time_scale=tuple(p["time_scale"]),
        end_shift=shift,
    )
    # sin^3 leaves position, velocity and acceleration zero at both ends: the demonstrations
    # start at rest, as the DMPs do, so their fits kick nothing at t = 0.
    bump = np.sin(np.pi * t / p["demo_duration"]) ** 3
    modes = np.stack([bump, bump * np.cos(np.pi * t / p["demo_duration"])], axis=1)  # (T, 2)
    hands = [h + modes @ rng.normal(0.0, p["wobble"], (2, 2)) for h in hands]
    start = np.zeros((3, 3))
    start[:, :2] = [h[0] for h in hands]
    return t, hands, start


def _plate(p: dict) -> dict:
    return {"sides": 3, "side": p["side"], "mass": p["mass"]}


def _run(p: dict, progress: bool) -> ExperimentResult:
    res = ExperimentResult(NAME, TITLE, p)
    t_demo, hands, start = demonstrations(p)
    res.runs["demo"] = {"t": t_demo, "hands": hands}
    goal = np.zeros((3, 3))
    goal[:, :2] = [h[-1] for h in hands]
    robot = robot_keywords(p, start, goal)
    dmps = []
    for hand in hands:
        dmp = coopdmp.DiscreteDMP.paper(2, p["n_basis"])
        dmp.fit(t_demo, hand, regression=p["regression"])
        dmps.append(dmp)
    edges = [(0, 1), (0, 2), (1, 2)]
    formation = coopdmp.Formation.from_edges(3, 2, [(i, j, p["side"], 1.0) for i, j in edges])
    push = [p["push_force"][0] / PUSH_STAIRS, p["push_force"][1] / PUSH_STAIRS, 0.0]
    step = Progress(NAME, len(RUNS) + p["ilc_repetitions"] + 1, progress)

    def carry(team, on, coupling, pushed=True):
        timeline = coopdmp.Timeline(cooperation=on)
        # The push rises and falls over push_ramp s in PUSH_STAIRS equal steps (overlapping
        # pushes add up): a hand that pushes, not a force switched on in one step.
        rise = p["push_ramp"] / PUSH_STAIRS
        for k in range(PUSH_STAIRS if pushed else 0):
            timeline.push(
                p["push_agent"], p["push_t0"] + k * rise, p["push_t1"] - k * rise, push
            )
        return coopdmp.run_experiment(
            team,
            timeline,
            duration=p["duration"],
            coupling=coupling,
            start=start,
            plate=_plate(p),
            gravity=bool(p["gravity"]),
            **robot,
        )

    def new_team(force_gain):
        with warnings.catch_warnings():
            # On purpose: the demonstrated goals disagree with the plate, so the formation
            # strains it (the internal force this experiment measures).
            warnings.simplefilter("ignore", coopdmp.FormationWarning)
            team = coopdmp.CooperativeTeam(dmps, formation, kappa=p["kappa"], eta=p["eta"])
        team.force_gain = force_gain
        return team

    for key, on, coupling, force, label in RUNS:
        team = new_team(p["force_gain"] if force else 0.0)
        res.runs[key] = carry(team, on, coupling)
        step(label)
    # The ILC: the force-coupled team practises the undisturbed carry, learning after each
    # repetition (the push is a one-off, nothing to learn), then carries with the push.
    team = new_team(p["force_gain"])
    team.force_recording = True
    peaks = []
    for rep in range(p["ilc_repetitions"] + 1):
        team.reset()
        pushed = rep == p["ilc_repetitions"]
        rec = carry(team, True, "measured", pushed=pushed)
        if pushed:
            step("ILC: the carry with the push")
            break
        peaks.append(peak(rec.tensions))
        if rep == 0:
            res.runs["ilc_first"] = rec
        team.learn_feedforward(gain=p["ilc_gain"], lead=p["ilc_lead"])
        step(f"ILC practice {rep + 1} (undisturbed)")
    res.runs["ilc"] = rec

    res.metrics["edges"] = [list(e) for e in np.asarray(res.runs["off"].edges).tolist()]
    for key in [r[0] for r in RUNS] + ["ilc"]:
        res.metrics[key] = _metrics(res.runs[key], p)
    res.metrics["ilc"]["practice_peak_by_repetition_N"] = peaks
    res.metrics["ilc"]["repetitions"] = len(peaks)
    res.metrics["force"]["force_gain_m_per_N"] = p["force_gain"]
    off = res.metrics["off"]
    for key in ("planned", "measured", "force", "ilc"):
        m = res.metrics[key]
        m["peak_reduction_pct"] = 100 * (
            1 - m["peak_internal_force_N"] / off["peak_internal_force_N"]
        )
        m["rms_reduction_pct"] = 100 * (1 - m["rms_internal_force_N"] / off["rms_internal_force_N"])
    need = p["min_force_reduction_pct"]
    for key, what in (("force", "the force term (measured coupling)"), ("ilc", "the ILC")):
        m = res.metrics[key]
        extra = (
            f" with force_gain = {p['force_gain']:g} m/N"
            if key == "force"
            else f" after {len(peaks)} undisturbed practice carries"
        )
        res.check(
            f"{what} lowers the peak internal force by >= {need:g} % against no cooperation",
            m["peak_reduction_pct"] >= need,
            f"peak over the edges {off['peak_internal_force_N']:.2f} -> "
            f"{m['peak_internal_force_N']:.3f} N ({m['peak_reduction_pct']:.1f} %)" + extra,
        )
    falling = all(b < a for a, b in zip(peaks, peaks[1:]))
    res.check(
        "the ILC lowers the peak internal force at every practice carry",
        falling,
        "practice peaks " + " -> ".join(f"{v:.3f}" for v in peaks) + " N",
    )
    check_arms(res, [r[0] for r in RUNS] + ["ilc_first", "ilc"], robot)
    me = res.metrics["measured"]
    il = res.metrics["ilc"]
    res.notes.append(
        "During the push the push's own internal force is the floor: the pushed carrier's "
        "impedance loads the plate until the other plans follow. The pushed carry after the "
        f"ILC's practice peaks at {il['peak_internal_force_during_push_N']:.2f} N during the "
        f"push and {il['peak_internal_force_outside_push_N']:.2f} N outside it."
    )
    res.notes.append(
        "As for the beam, the coupling from the measured grips cannot see the plans' "
        f"disagreement through the rigid plate (peak {me['peak_internal_force_N']:.2f} N, "
        f"{me['peak_reduction_pct']:.1f} % reduction); the force term feels it as internal "
        "force, the tension of each edge along it, and the ILC learns it ahead of time."
    )
    return res


def _metrics(rec, p: dict) -> dict:
    """Per-edge tension peaks and RMS, and the formation error during the push."""
    tensions = np.asarray(rec.tensions)  # (T, E)
    during = window(rec.t, p["push_t0"], p["push_t1"])
    planned = [
        np.linalg.norm(rec.xd[:, i, :2] - rec.xd[:, j, :2], axis=1) - p["side"]
        for i, j in np.asarray(rec.edges)
    ]
    return {
        "peak_internal_force_N": peak(tensions),
        "rms_internal_force_N": rms(tensions),
        "peak_tension_by_edge_N": [peak(c) for c in tensions.T],
        "rms_tension_by_edge_N": [rms(c) for c in tensions.T],
        "final_tension_by_edge_N": tensions[-1].tolist(),
        "peak_internal_force_during_push_N": peak(tensions[during]),
        "peak_internal_force_outside_push_N": peak(tensions[~during]),
        "max_formation_error_during_push_m": peak(rec.formation_error[during]),
        "max_planned_formation_error_during_push_m": max(peak(e[during]) for e in planned),
    }


def table(result: ExperimentResult) -> list[tuple[str, str, str]]:
    """Rows ``(quantity, without cooperation, with cooperation)`` of the summary table: the peak
    tension over the edges per condition, the RMS, and the planned formation error during the
    push."""
    off = result.metrics["off"]
    il = result.metrics["ilc"]
    rows = []
    for key, label in (
        ("planned", "coupling from plans"),
        ("measured", "coupling from measured grips"),
        ("force", "measured coupling + force term"),
        ("ilc", f"force term + ILC after {il['repetitions']} practice carries"),
    ):
        m = result.metrics[key]
        rows.append(
            (
                f"peak internal force over the edges (N), {label}",
                f"{off['peak_internal_force_N']:.2f}",
                f"{m['peak_internal_force_N']:.3f} (-{m['peak_reduction_pct']:.1f} %)",
            )
        )
    fo = result.metrics["force"]
    rows.append(
        (
            "RMS internal force over the edges (N), measured coupling + force term",
            f"{off['rms_internal_force_N']:.2f}",
            f"{fo['rms_internal_force_N']:.3f} (-{fo['rms_reduction_pct']:.1f} %)",
        )
    )
    by_edge = lambda m: ", ".join(f"{v:.2f}" for v in m["peak_tension_by_edge_N"])  # noqa: E731
    edges = ", ".join(f"{i + 1}-{j + 1}" for i, j in result.metrics["edges"])
    rows.append(
        (
            f"peak tension per edge {edges} (N), measured coupling + force term",
            by_edge(off),
            by_edge(fo),
        )
    )
    pl = result.metrics["planned"]
    rows.append(
        (
            "largest planned edge length error during the push (mm), coupling from plans",
            f"{off['max_planned_formation_error_during_push_m'] * 1e3:.2f}",
            f"{pl['max_planned_formation_error_during_push_m'] * 1e3:.2f}",
        )
    )
    return rows
