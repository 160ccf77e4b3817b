"""Fig. 4 of the paper: a push on one manipulator during a cooperative discrete motion.

Two end-effectors, without the beam (Section IV-B), follow discrete DMPs learned with the paper's
Table I parameters (alpha = 5, beta = 0.01, gamma = 0.01, tau = 1/20 s) from a demonstration of
two hands carrying a 0.5 m beam along a bowed path while it turns. Mid-motion, manipulator 2 is
pushed. The DMP coupling comes from the MEASURED grip positions: the push displaces the robot
under its impedance controller, not its DMP, so only measured positions let it reach the other
DMP. With cooperation (kappa = eta = 10) manipulator 1 follows and the formation holds; without
(kappa = eta = 0) manipulator 1 does not react at all.

Parameters (keys of ``run``'s overrides and of the ``fig4`` table of ``--config``)
-------------------------------------------------------------------------------------
demo_duration : float
    Duration of the demonstration (s); the DMPs replay it in the same time. Default 8.
duration : float
    Length of each closed-loop run (s). Default 12.
length : float
    Beam length d12 (m), the desired distance. Default 0.5.
start_center, end_center : [float, float]
    Beam centre at the start and the end of the demonstration (m). Default (0, 0), (0.6, 0.3).
turn_deg : float
    How far the beam turns during the motion (degrees). Default 30.
bow : float
    Sideways bow of the centre's path (m). Default 0.1.
n_basis : int
    Kernels per DoF. Default 50.
regression : str
    How the forcing term is fitted: 'ridge' (default), 'lwr' or 'lwpr' (incremental LWPR, as the
    paper does; its reproduction error is about 3 mm here, against 0.1 mm with ridge).
kappa, eta : float
    Cooperation weights of eqs (16)-(17) of the cooperative runs. Default 10, 10 (Table I).
push_agent : int
    Which end-effector is pushed (0 = manipulator 1, 1 = manipulator 2). Default 1.
push_t0, push_t1 : float
    Push interval (s). Default 3, 4.
push_force : [float, float]
    Push force in the plane (N). Default (0, 10): outwards, roughly along the beam.
settle_fraction : float
    The error threshold of the recovery time, as a fraction of d12. Default 0.01.
min_reduction_pct : float
    Reduction of the peak and RMS formation error (during and after the push) that cooperation
    must show for the check to pass (%). Default 50.
robot : str
    'point' (default: one point mass per grip, eq (11) exactly) or 'lwr' (two 7-DoF LWR-like
    arms, bases beside each grip's path from the demonstration's start to its end, see
    :func:`coopdmp.arm_bases_beside`). The claims are the same for both; with 'lwr' a further
    check asks the arms to stay clear of their joint limits and of full stretch.
seed : int
    Unused (the experiment is deterministic); accepted for a uniform interface.
"""

from __future__ import annotations

import numpy as np

import coopdmp

from .common import (
    ROBOTS,
    ExperimentResult,
    check_arms,
    require_choice,
    require_order,
    Progress,
    beam_carry_demo,
    merge_params,
    peak,
    rms,
    settle_time,
    robot_keywords,
    timed,
    window,
)

NAME = "fig4"
TITLE = "Fig. 4: a push on manipulator 2, with and without cooperation (no beam)"

#: Column headers of :func:`table`.
TABLE_COLUMNS = ("without cooperation", "with cooperation")

DEFAULTS = {
    "demo_duration": 8.0,
    "duration": 12.0,
    "length": 0.5,
    "start_center": [0.0, 0.0],
    "end_center": [0.6, 0.3],
    "turn_deg": 30.0,
    "bow": 0.1,
    "n_basis": 50,
    "regression": "ridge",
    "kappa": 10.0,
    "eta": 10.0,
    "push_agent": 1,
    "push_t0": 3.0,
    "push_t1": 4.0,
    "push_force": [0.0, 10.0],
    "settle_fraction": 0.01,
    "min_reduction_pct": 50.0,
    "robot": "point",
    "seed": 0,
}


def learn(p: dict) -> tuple[np.ndarray, list[np.ndarray], list[coopdmp.DiscreteDMP]]:
    """The demonstration and one paper-preset DMP per hand learned from it."""
    t, hands = beam_carry_demo(
        p["demo_duration"], p["start_center"], p["end_center"], p["length"], p["turn_deg"], p["bow"]
    )
    dmps = []
    for hand in hands:
        dmp = coopdmp.DiscreteDMP.paper(2, p["n_basis"])
        dmp.fit(t, hand, regression=p["regression"])
        dmps.append(dmp)
    return t, hands, dmps


def params(**overrides) -> dict:
    """The defaults with ``overrides`` applied and checked (unknown keys, wrong types, a timeline
    out of order raise :class:`coopdmp.ConfigError`)."""
    p = merge_params(NAME, DEFAULTS, overrides)
    require_choice(NAME, p, "regression", ("ridge", "lwr", "lwpr"))
    require_choice(NAME, p, "robot", ROBOTS)
    require_choice(NAME, p, "push_agent", (0, 1))
    require_order(NAME, p, ["push_t0", "push_t1", "duration"])
    return p


def run(progress: bool = False, **overrides) -> ExperimentResult:
    """Runs the four closed loops (cooperation on/off, pushed/undisturbed) and their metrics.

    Parameters
    ----------
    progress : bool
        Print a line per run to stderr.
    **overrides
        Any key of :data:`DEFAULTS`.

    Returns
    -------
    ExperimentResult
        ``runs`` holds the :class:`coopdmp.SceneRecords` of ``"on"``, ``"off"`` (pushed) and
        ``"on_quiet"``, ``"off_quiet"`` (undisturbed), plus ``"demo"`` (t, hands).
    """
    return timed(lambda: _run(params(**overrides), progress))


def _run(p: dict, progress: bool) -> ExperimentResult:
    res = ExperimentResult(NAME, TITLE, p)
    t_demo, hands, dmps = learn(p)
    res.runs["demo"] = {"t": t_demo, "hands": hands}
    formation = coopdmp.Formation.from_edges(2, 2, [(0, 1, p["length"], 1.0)])
    robot = robot_keywords(p, [h[0] for h in hands], [h[-1] for h in hands])
    force = [p["push_force"][0], p["push_force"][1], 0.0]
    step = Progress(NAME, 4, progress)
    for on in (True, False):
        for pushed in (True, False):
            team = coopdmp.CooperativeTeam(dmps, formation, kappa=p["kappa"], eta=p["eta"])
            timeline = coopdmp.Timeline(cooperation=on)
            if pushed:
                timeline.push(p["push_agent"], p["push_t0"], p["push_t1"], force)
            key = ("on" if on else "off") + ("" if pushed else "_quiet")
            res.runs[key] = coopdmp.run_experiment(
                team, timeline, duration=p["duration"], beam=None, coupling="measured", **robot
            )
            step(f"cooperation {'on ' if on else 'off'}, {'pushed' if pushed else 'undisturbed'}")

    t0, t1, d12 = p["push_t0"], p["push_t1"], p["length"]
    other = 1 - p["push_agent"]
    for key in ("on", "off"):
        rec, quiet = res.runs[key], res.runs[key + "_quiet"]
        t, e = rec.t, rec.formation_error
        during, after = window(t, t0, t1), window(t, t1)
        response = np.linalg.norm(rec.x[:, other] - quiet.x[:, other], axis=1)
        res.metrics[key] = {
            "max_error_during_push_m": peak(e[during]),
            "rms_error_during_push_m": rms(e[during]),
            "max_error_after_push_m": peak(e[after]),
            "rms_error_after_push_m": rms(e[after]),
            "other_manipulator_response_m": peak(response),
            "settle_time_after_push_s": settle_time(t, e, p["settle_fraction"] * d12, t1),
            "max_error_undisturbed_m": peak(quiet.formation_error),
        }
    on, off = res.metrics["on"], res.metrics["off"]
    for what in (
        "max_error_during_push_m",
        "rms_error_during_push_m",
        "max_error_after_push_m",
        "rms_error_after_push_m",
    ):
        res.metrics[f"reduction_{what[:-2]}_pct"] = _reduction(off[what], on[what])
    need = p["min_reduction_pct"]
    for phase in ("during", "after"):
        r_max = res.metrics[f"reduction_max_error_{phase}_push_pct"]
        r_rms = res.metrics[f"reduction_rms_error_{phase}_push_pct"]
        res.check(
            f"cooperation lowers the formation error {phase} the push by >= {need:g} %",
            min(r_max, r_rms) >= need,
            f"peak {off[f'max_error_{phase}_push_m'] * 1e3:.2f} -> "
            f"{on[f'max_error_{phase}_push_m'] * 1e3:.2f} mm ({r_max:.1f} %), RMS "
            f"{off[f'rms_error_{phase}_push_m'] * 1e3:.2f} -> "
            f"{on[f'rms_error_{phase}_push_m'] * 1e3:.2f} mm ({r_rms:.1f} %)",
        )
    res.check(
        "without cooperation the other manipulator does not react; with it, it follows (> 1 cm)",
        off["other_manipulator_response_m"] == 0.0 and on["other_manipulator_response_m"] > 0.01,
        f"manipulator {other + 1} moved {off['other_manipulator_response_m'] * 1e3:.2f} mm "
        "without, "
        f"{on['other_manipulator_response_m'] * 1e3:.1f} mm with cooperation",
    )
    check_arms(res, ["on", "off", "on_quiet", "off_quiet"], robot)
    res.notes.append(
        "Coupling from measured grip positions (a push moves the robot, not its DMP). With "
        "tau = 1/20 s and kappa = 10 the coupling moves the plans at kappa/tau = 200 1/s per unit "
        "of distance error, so the formation error stays far below the push's own deflection "
        "(push / K)."
    )
    ring = (
        "With cooperation the error rings at about 11 Hz after the push starts and ends (below "
        "0.4 mm, decaying in about half a second): the loop planner -> impedance -> measured "
        "position -> coupling has the characteristic polynomial s^3 + (D/M) s^2 + (K/M + "
        "G D/M) s + G K/M with G = 2 kappa / tau = 400 1/s, a lightly damped pair at "
        "sqrt(K/M + G D/M) = 69 rad/s."
    )
    if p["robot"] == "lwr":
        ring += (
            " With the arms M is their own operational-space inertia Lambda(q), a few kg, "
            "anisotropic and posture-dependent, instead of 10 kg: D/M is larger, so the ring "
            "is faster (about 15 Hz) and gone in about 0.15 s."
        )
    res.notes.append(ring)
    return res


def _reduction(without: float, with_: float) -> float:
    """How much smaller ``with_`` is than ``without`` (%)."""
    return 100.0 * (1.0 - with_ / without) if without > 0 else 0.0


def table(result: ExperimentResult) -> list[tuple[str, str, str]]:
    """Rows ``(quantity, without cooperation, with cooperation)`` of the summary table."""
    off, on = result.metrics["off"], result.metrics["on"]
    mm = lambda v: f"{v * 1e3:.2f}"  # noqa: E731
    return [
        (
            "peak formation error during the push (mm)",
            mm(off["max_error_during_push_m"]),
            mm(on["max_error_during_push_m"]),
        ),
        (
            "RMS formation error during the push (mm)",
            mm(off["rms_error_during_push_m"]),
            mm(on["rms_error_during_push_m"]),
        ),
        (
            "peak formation error after the push (mm)",
            mm(off["max_error_after_push_m"]),
            mm(on["max_error_after_push_m"]),
        ),
        (
            "RMS formation error after the push (mm)",
            mm(off["rms_error_after_push_m"]),
            mm(on["rms_error_after_push_m"]),
        ),
        (
            "manipulator 1 moves in response (mm)",
            mm(off["other_manipulator_response_m"]),
            mm(on["other_manipulator_response_m"]),
        ),
        (
            "time to fall under 1 % of d12 after the push (s)",
            f"{off['settle_time_after_push_s']:.2f}",
            f"{on['settle_time_after_push_s']:.2f}",
        ),
    ]
