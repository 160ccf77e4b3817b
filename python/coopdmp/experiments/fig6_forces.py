"""Fig. 6 of the paper: internal forces on a carried beam, with and without cooperation.

The two end-effectors carry a rigid 0.5 m, 1 kg beam on rotationally free (spherical) grips
(Section IV-D). Each robot's DMP is learned on its own from its own demonstration, and the two
demonstrations disagree with the beam: manipulator 2's hand ends ``goal_offset`` further out along
the beam and finishes its motion ``time_scale`` earlier. Through the impedance controllers the
disagreement becomes an internal force on the beam (eq 11: about K Delta / 2 for a length error
Delta). With cooperation the DMPs are kept in formation and the force drops.

Finding: the reduction needs the coupling computed from the PLANS (``coupling="planned"``). With
the coupling from the measured grips the rigid beam keeps the measured distance at d12, so the
DMPs never see the violation and the force is the same as without cooperation; a third run
shows this. At rest the planned coupling shrinks the planned length error by 1 + 2 kappa / beta
(eq 20 for two agents), 2001 for Table I's kappa = 10, beta = 0.01.

Beyond the paper, cooperation that feels the load (issue 18): a fourth run keeps the measured
coupling and adds the force coupling term (:attr:`coopdmp.CooperativeTeam.force_gain`), each
plan yielding to the internal force its grip measures; then the same team repeats the carry and
learns a feedforward of that term by iterative learning control
(:meth:`coopdmp.CooperativeTeam.learn_feedforward`), the internal force falling from one
repetition to the next. The force term reaches each grip's commanded velocity within the step and,
through eq (11)'s damping D, the force again: the loop is stable for ``force_gain < tau / D``
(4.2e-4 m/N with Table I's tau = 0.05 s, D = 120 N s/m; measured: 4e-4 stable, 5e-4 not); the
default 2.5e-4 keeps a factor 1.7 from it.

Parameters (keys of ``run``'s overrides and of the ``fig6`` table of ``--config``)
-------------------------------------------------------------------------------------
demo_duration, duration : float
    Demonstration and run lengths (s). Default 8, 12.
length, mass : float
    Beam length d12 (m) and mass (kg). Default 0.5, 1.
gravity : bool
    Whether the beam has weight (it loads the grips vertically, not along the beam). Default
    False.
start_center, end_center, turn_deg, bow : as in fig4
    The carried motion.
goal_offset : float
    How much further out manipulator 2's demonstrated goal is (m). Default 0.03.
time_scale : float
    Manipulator 2's demonstration finishes in this fraction of the time. Default 0.9.
n_basis : int
    Kernels per DoF. Default 50.
regression : str
    How the forcing term is fitted: 'ridge' (default), 'lwr' or 'lwpr' (incremental LWPR, as the
    paper does; its reproduction error is about 3 mm here, against 0.1 mm with ridge).
kappa, eta : float
    Cooperation weights (Table I: 10, 10).
min_reduction_pct : float
    Reduction of the peak and RMS internal force the check requires (%). Default 50.
force_gain : float
    kappa_F of the force coupling run (m/N). Default 2.5e-4.
ilc_gain, ilc_lead : float, int
    Learning gain lambda (m/N) and phase lead (steps) of the ILC. Default 2e-4, 0.
ilc_repetitions : int
    Repetitions of the carry with learning (the first with nothing learned). Default 6.
min_ilc_factor : float
    How many times lower the last repetition's peak internal force must be than the first's.
    Default 5.
robot : str
    'point' (default) or 'lwr' (two 7-DoF LWR-like arms, bases beside each grip's path from
    its demonstrated start to its demonstrated end, see :func:`coopdmp.arm_bases_beside`);
    with 'lwr' a further check asks the arms to stay clear of their joint limits and of full
    stretch.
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
    check_arms,
    Progress,
    beam_carry_demo,
    merge_params,
    peak,
    require_choice,
    rms,
    robot_keywords,
    timed,
)

NAME = "fig6"
TITLE = "Fig. 6: internal force on the carried beam, with and without cooperation"

#: Column headers of :func:`table`.
TABLE_COLUMNS = ("without cooperation", "with cooperation")

DEFAULTS = {
    "demo_duration": 8.0,
    "duration": 12.0,
    "length": 0.5,
    "mass": 1.0,
    "gravity": False,
    "start_center": [0.0, 0.0],
    "end_center": [0.6, 0.3],
    "turn_deg": 30.0,
    "bow": 0.1,
    "goal_offset": 0.03,
    "time_scale": 0.9,
    "n_basis": 50,
    "regression": "ridge",
    "kappa": 10.0,
    "eta": 10.0,
    "min_reduction_pct": 50.0,
    "force_gain": 2.5e-4,
    "ilc_gain": 2e-4,
    "ilc_lead": 0,
    "ilc_repetitions": 6,
    "min_ilc_factor": 5.0,
    "robot": "point",
    "seed": 0,
}

RUNS = (
    ("off", False, "planned", "without cooperation"),
    ("planned", True, "planned", "cooperation, coupling from the plans"),
    ("measured", True, "measured", "cooperation, coupling from measured grips"),
    ("force", True, "measured", "measured coupling with the force term"),
)


def params(**overrides) -> dict:
    """The defaults with ``overrides`` applied and checked (unknown keys, wrong types
    raise :class:`coopdmp.ConfigError`)."""
    p = merge_params(NAME, DEFAULTS, overrides)
    for key, least in (("ilc_repetitions", 2), ("ilc_lead", 0)):
        v = p[key]
        if isinstance(v, bool) or int(v) != v or v < least:
            raise coopdmp.ConfigError(f"{NAME}.{key}: expected an integer >= {least}, got {v!r}")
        p[key] = int(v)
    require_choice(NAME, p, "regression", ("ridge", "lwr", "lwpr"))
    require_choice(NAME, p, "robot", ROBOTS)
    return p


def run(progress: bool = False, **overrides) -> ExperimentResult:
    """Runs the beam without cooperation, with planned and with measured coupling.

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
        ``runs["ilc"]`` (the last repetition) are :class:`coopdmp.SceneRecords`;
        ``runs["ilc_first"]`` is the first repetition; ``runs["demo"]`` holds the two
        demonstrations.
    """
    return timed(lambda: _run(params(**overrides), progress))


def _run(p: dict, progress: bool) -> ExperimentResult:
    res = ExperimentResult(NAME, TITLE, p)
    t_demo, hands = beam_carry_demo(
        p["demo_duration"],
        p["start_center"],
        p["end_center"],
        p["length"],
        p["turn_deg"],
        p["bow"],
        time_scale=(1.0, p["time_scale"]),
        end_offset=(0.0, p["goal_offset"]),
    )
    res.runs["demo"] = {"t": t_demo, "hands": hands}
    dmps = []
    for hand in hands:
        dmp = coopdmp.DiscreteDMP.paper(2, p["n_basis"])
        dmp.fit(t_demo, hand, regression=p["regression"])
        dmps.append(dmp)
    formation = coopdmp.Formation.from_edges(2, 2, [(0, 1, p["length"], 1.0)])
    robot = robot_keywords(p, [h[0] for h in hands], [h[-1] for h in hands])
    step = Progress(NAME, len(RUNS) + p["ilc_repetitions"], progress)

    def carry(team, on, coupling):
        return coopdmp.run_experiment(
            team,
            coopdmp.Timeline(cooperation=on),
            duration=p["duration"],
            coupling=coupling,
            beam={"length": p["length"], "mass": p["mass"]},
            gravity=bool(p["gravity"]),
            **robot,
        )

    def new_team(force_gain):
        with warnings.catch_warnings():
            # On purpose: the demonstrated grips end further apart than the beam is long, so
            # the formation squeezes it (the internal force this figure measures).
            warnings.simplefilter("ignore", coopdmp.FormationWarning)
            team = coopdmp.CooperativeTeam(dmps, formation, kappa=p["kappa"], eta=p["eta"])
        team.force_gain = force_gain
        return team

    for key, on, coupling, label in RUNS:
        team = new_team(p["force_gain"] if key == "force" else 0.0)
        res.runs[key] = carry(team, on, coupling)
        step(label)
    # The ILC: the force-coupled team repeats the carry, learning after each repetition.
    team = new_team(p["force_gain"])
    team.force_recording = True
    peaks, rmss = [], []
    for rep in range(p["ilc_repetitions"]):
        team.reset()
        rec = carry(team, True, "measured")
        peaks.append(peak(rec.internal_force))
        rmss.append(rms(rec.internal_force))
        if rep == 0:
            res.runs["ilc_first"] = rec
        if rep + 1 < p["ilc_repetitions"]:
            team.learn_feedforward(gain=p["ilc_gain"], lead=p["ilc_lead"])
        step(f"ILC repetition {rep + 1}")
    res.runs["ilc"] = rec
    for key, _, _, _ in RUNS:
        rec = res.runs[key]
        plan_error = np.linalg.norm(rec.xd[:, 0] - rec.xd[:, 1], axis=1) - p["length"]
        res.metrics[key] = {
            "peak_internal_force_N": peak(rec.internal_force),
            "rms_internal_force_N": rms(rec.internal_force),
            "final_internal_force_N": float(rec.internal_force[-1]),
            "peak_planned_length_error_m": peak(plan_error),
        }
    res.metrics["ilc"] = {
        "peak_internal_force_N": peaks[-1],
        "rms_internal_force_N": rmss[-1],
        "peak_by_repetition_N": peaks,
        "rms_by_repetition_N": rmss,
        "peak_factor": peaks[0] / peaks[-1] if peaks[-1] > 0 else float("inf"),
        "repetitions": len(peaks),
    }
    res.metrics["force"]["force_gain_m_per_N"] = p["force_gain"]
    off = res.metrics["off"]
    for key in ("planned", "measured", "force", "ilc"):
        m = res.metrics[key]
        m["peak_reduction_pct"] = 100 * (
            1 - m["peak_internal_force_N"] / off["peak_internal_force_N"]
        )
        m["rms_reduction_pct"] = 100 * (1 - m["rms_internal_force_N"] / off["rms_internal_force_N"])
    pl, me = res.metrics["planned"], res.metrics["measured"]
    need = p["min_reduction_pct"]
    res.check(
        f"cooperation (planned coupling) lowers the peak and RMS internal force by >= {need:g} %",
        min(pl["peak_reduction_pct"], pl["rms_reduction_pct"]) >= need,
        f"peak {off['peak_internal_force_N']:.2f} -> {pl['peak_internal_force_N']:.3f} N "
        f"({pl['peak_reduction_pct']:.1f} %), RMS {off['rms_internal_force_N']:.2f} -> "
        f"{pl['rms_internal_force_N']:.3f} N ({pl['rms_reduction_pct']:.1f} %)",
    )
    fo, il = res.metrics["force"], res.metrics["ilc"]
    res.check(
        f"the force term (measured coupling) lowers the peak internal force by >= {need:g} %",
        fo["peak_reduction_pct"] >= need,
        f"peak {off['peak_internal_force_N']:.2f} -> {fo['peak_internal_force_N']:.3f} N "
        f"({fo['peak_reduction_pct']:.1f} %) with force_gain = {p['force_gain']:g} m/N",
    )
    factor = p["min_ilc_factor"]
    falling = all(b < a for a, b in zip(peaks, peaks[1:]))
    res.check(
        f"the ILC lowers the peak internal force at every repetition, to <= 1/{factor:g} of the "
        f"first after {len(peaks) - 1} updates",
        falling and il["peak_factor"] >= factor,
        "peaks " + " -> ".join(f"{v:.3f}" for v in peaks) + " N",
    )
    check_arms(res, [key for key, _, _, _ in RUNS] + ["ilc"], robot)
    res.notes.append(
        "Finding: the force reduction needs the coupling from the plans. With the coupling from "
        f"the measured grips the peak force is {me['peak_internal_force_N']:.2f} N "
        f"({me['peak_reduction_pct']:.1f} % reduction): the rigid beam keeps the measured "
        "distance at d12, so the DMPs never see the violation."
    )
    res.notes.append(
        "What remains with cooperation is a ripple at the rate at which the motion passes the "
        "DMP kernels (5.9 Hz with 50 kernels, 2.75 Hz with 25; it does not change with dt): the "
        "desired accelerations of the two fits differ, enter eq (11) through M x_d'', and the "
        "coupling, which acts on positions, does not remove them."
        + (
            " With the arms M is their operational-space inertia Lambda(q), a few kg instead of "
            "10, so the ripple is smaller at the same frequency."
            if p["robot"] == "lwr"
            else ""
        )
    )
    return res


def table(result: ExperimentResult) -> list[tuple[str, str, str]]:
    """Rows ``(quantity, without cooperation, with cooperation)`` of the summary table."""
    off, pl, me = (result.metrics[k] for k in ("off", "planned", "measured"))
    fo, il = result.metrics["force"], result.metrics["ilc"]
    return [
        (
            "peak internal force (N), coupling from plans",
            f"{off['peak_internal_force_N']:.2f}",
            f"{pl['peak_internal_force_N']:.3f} (-{pl['peak_reduction_pct']:.1f} %)",
        ),
        (
            "RMS internal force (N), coupling from plans",
            f"{off['rms_internal_force_N']:.2f}",
            f"{pl['rms_internal_force_N']:.3f} (-{pl['rms_reduction_pct']:.1f} %)",
        ),
        (
            "peak internal force (N), coupling from measured grips",
            f"{off['peak_internal_force_N']:.2f}",
            f"{me['peak_internal_force_N']:.2f} (-{me['peak_reduction_pct']:.1f} %)",
        ),
        (
            "peak internal force (N), measured coupling + force term",
            f"{off['peak_internal_force_N']:.2f}",
            f"{fo['peak_internal_force_N']:.3f} (-{fo['peak_reduction_pct']:.1f} %)",
        ),
        (
            f"peak internal force (N), force term + ILC, repetition {il['repetitions']}",
            f"{off['peak_internal_force_N']:.2f}",
            f"{il['peak_internal_force_N']:.3f} (-{il['peak_reduction_pct']:.1f} %)",
        ),
    ]
