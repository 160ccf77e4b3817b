"""Fig. 5 of the paper: synchronised periodic motion, cooperation switched off and on, one
manipulator held.

Both end-effectors oscillate in phase along the line between them (world x, d12 = 0.5 m) with
periodic DMPs learned with the paper's periodic preset (alpha = 5, beta = 0.01, Omega about
1 rad/s, kappa = eta = 1). The timeline follows Section IV-C: cooperation off after about one
cycle (8 s), manipulator 1 held still from 18 s to 22 s, cooperation back on at 26 s.

Three choices that the paper leaves open (see the scene engineer's findings):

- The two DMPs are learned from demonstrations at slightly different frequencies (1.00 and
  1.01 rad/s by default), so that without cooperation they drift apart. With 1.03 rad/s the
  locked phase offset reaches 0.05-0.12 rad for every ``sync`` up to 90 (``sync`` A^2 = 0.9,
  close to the stall bound described below), too much for the 0.05 rad threshold.
- The held DMP is slowed by the tracking feedback of eqs (13)-(14) (``alpha_err``,
  ``gamma_err``, from the measured position); that is what leaves the pair out of phase after
  the hold, as in the paper.
- For two agents ``c_1 = -c_2``, so eq (17) slows both phases equally and the paper's equations
  alone never bring two phases back together; they only pull the positions together. The
  resynchronisation uses coopdmp's phase synchronisation EXTENSION (``sync`` = rho,
  ``phi_i' += rho c_i z_i``). A second run with ``sync = 0`` shows what the paper's equations
  alone give.

Parameters (keys of ``run``'s overrides and of the ``fig5`` table of ``--config``)
-------------------------------------------------------------------------------------
omega_1, omega_2 : float
    Frequencies of the two demonstrations (rad/s). Default 1.00, 1.01.
amplitude : float
    Oscillation amplitude (m). Default 0.1.
distance : float
    d12 (m). Default 0.5.
n_basis : int
    Kernels per DoF. Default 25.
kappa, eta : float
    Cooperation weights (Table I periodic: 1, 1).
sync : float
    rho of the extension (rad/(m^2 s)). Default 80. Keep ``sync * amplitude**2`` below
    ``kappa * Omega`` (here 1): above it the term can stall both oscillations (a fixed point
    where rho kappa e^2 = Omega), which a run with rho = 300 showed.
alpha_err, gamma_err : float
    Tracking feedback of eqs (13)-(14), dimensionless and 1/m^2. Default 5, 3000.
coop_off_t, hold_t0, hold_t1, coop_on_t : float
    The timeline (s). Default 8, 18, 22, 26.
ramp : float
    Seconds over which a cooperation switch takes effect. Default 1.
duration : float
    Length of each run (s). Default 45.
sync_threshold : float
    Phase difference counted as synchronised (rad). Default 0.05.
robot : str
    'point' (default) or 'lwr' (two 7-DoF LWR-like arms, bases beside each grip's stroke from
    ``-amplitude`` to ``+amplitude``, see :func:`coopdmp.arm_bases_beside`); with 'lwr' a
    further check asks the arms to stay clear of their joint limits and of full stretch.
seed : int
    Unused (deterministic).
"""

from __future__ import annotations

import numpy as np

import coopdmp

from .common import (
    ROBOTS,
    ExperimentResult,
    check_arms,
    Progress,
    merge_params,
    periodic_demo,
    require_choice,
    require_order,
    robot_keywords,
    settle_time,
    timed,
    window,
    wrap,
)

NAME = "fig5"
TITLE = "Fig. 5: synchronised periodic motion, cooperation off/on, manipulator 1 held"

#: Column headers of :func:`table`.
TABLE_COLUMNS = ("paper's equations only", "with the sync extension")

DEFAULTS = {
    "omega_1": 1.0,
    "omega_2": 1.01,
    "amplitude": 0.1,
    "distance": 0.5,
    "n_basis": 25,
    "kappa": 1.0,
    "eta": 1.0,
    "sync": 80.0,
    "alpha_err": 5.0,
    "gamma_err": 3000.0,
    "coop_off_t": 8.0,
    "hold_t0": 18.0,
    "hold_t1": 22.0,
    "coop_on_t": 26.0,
    "ramp": 1.0,
    "duration": 45.0,
    "sync_threshold": 0.05,
    "robot": "point",
    "seed": 0,
}


def team(p: dict, sync: float) -> coopdmp.CooperativeTeam:
    """The periodic pair, each DMP learned from its own sine, both at the lowest point of their
    cycle and at rest (phase 3 pi / 2), so the run starts on the learned cycle."""
    a, d = p["amplitude"], p["distance"]
    dmps = []
    for center, omega in ((0.0, p["omega_1"]), (d, p["omega_2"])):
        t, y = periodic_demo(omega, a, center)
        dmp = coopdmp.PeriodicDMP.paper(1, p["n_basis"])
        dmp.fit(t, y, omega=omega)
        dmps.append(dmp)
    formation = coopdmp.Formation.from_edges(2, 1, [(0, 1, d, 1.0)])
    pair = coopdmp.CooperativeTeam(
        dmps,
        formation,
        kappa=p["kappa"],
        eta=p["eta"],
        sync=sync,
        alpha_err=p["alpha_err"],
        gamma_err=p["gamma_err"],
    )
    pair.reset(starts=[[-a], [d - a]])
    pair.phases = np.full((2, 1), 1.5 * np.pi)
    return pair


def timeline(p: dict) -> coopdmp.Timeline:
    """Cooperation off, hold of manipulator 1, cooperation on (Section IV-C)."""
    return (
        coopdmp.Timeline(cooperation=True)
        .cooperation(p["coop_off_t"], False)
        .hold(0, p["hold_t0"], p["hold_t1"])
        .cooperation(p["coop_on_t"], True)
    )


def params(**overrides) -> dict:
    """The defaults with ``overrides`` applied and checked (unknown keys, wrong types, a timeline
    out of order raise :class:`coopdmp.ConfigError`)."""
    p = merge_params(NAME, DEFAULTS, overrides)
    require_choice(NAME, p, "robot", ROBOTS)
    require_order(NAME, p, ["coop_off_t", "hold_t0", "hold_t1", "coop_on_t", "duration"])
    return p


def run(progress: bool = False, **overrides) -> ExperimentResult:
    """Runs the pair with the sync extension and with the paper's equations alone (sync = 0).

    Parameters
    ----------
    progress : bool
        Print a line per run to stderr.
    **overrides
        Any key of :data:`DEFAULTS`.

    Returns
    -------
    ExperimentResult
        ``runs["sync"]`` and ``runs["paper"]`` are :class:`coopdmp.SceneRecords` (with the team's
        ``phase``); ``runs["phase_difference"]`` holds ``phi_1 - phi_2`` wrapped to [-pi, pi) for
        both.
    """
    return timed(lambda: _run(params(**overrides), progress))


def _run(p: dict, progress: bool) -> ExperimentResult:
    res = ExperimentResult(NAME, TITLE, p)
    step = Progress(NAME, 2, progress)
    diffs = {}
    a, d = p["amplitude"], p["distance"]
    robot = robot_keywords(p, [[-a], [d - a]], [[a], [d + a]])
    for key, sync in (("sync", p["sync"]), ("paper", 0.0)):
        rec = coopdmp.run_experiment(
            team(p, sync), timeline(p), duration=p["duration"], beam=None, ramp=p["ramp"], **robot
        )
        res.runs[key] = rec
        diffs[key] = wrap(rec.phase[:, 0, 0] - rec.phase[:, 1, 0])
        step("with the sync extension" if key == "sync" else "paper's equations only (sync = 0)")
    res.runs["phase_difference"] = diffs

    t = res.runs["sync"].t
    thr = p["sync_threshold"]
    at = lambda key, when: float(abs(diffs[key][min(np.searchsorted(t, when), len(t) - 1)]))  # noqa: E731
    off, t0, t1, on = p["coop_off_t"], p["hold_t0"], p["hold_t1"], p["coop_on_t"]
    for key in ("sync", "paper"):
        d = diffs[key]
        res.metrics[key] = {
            "max_phase_difference_cooperating_rad": float(np.max(np.abs(d[window(t, 2.0, off)]))),
            "phase_difference_at_hold_rad": at(key, t0),
            "phase_difference_after_release_rad": at(key, t1),
            "phase_difference_when_cooperation_returns_rad": at(key, on),
            "min_phase_difference_release_to_return_rad": float(
                np.min(np.abs(d[window(t, t1, on)]))
            ),
            "final_phase_difference_rad": float(abs(d[-1])),
            "resync_time_s": settle_time(t, d, thr, on),
            "final_amplitudes_m": [
                float(np.ptp(res.runs[key].x[window(t, t[-1] - 2 * np.pi), k, 0])) for k in (0, 1)
            ],
            # phi_1 - phi_2 (wrapped) at t = 0, 1, 2, ... s: the phase difference over time.
            "phase_difference_every_second_rad": d[:: int(round(1.0 / (t[1] - t[0])))].tolist(),
        }
    m = res.metrics["sync"]
    res.check(
        f"with cooperation the pair stays in phase (< {thr:g} rad until {off:g} s)",
        m["max_phase_difference_cooperating_rad"] < thr,
        f"max |phi_1 - phi_2| = {m['max_phase_difference_cooperating_rad']:.3f} rad "
        f"over 2-{off:g} s",
    )
    res.check(
        "without cooperation they drift apart, and after the hold they are out of phase",
        m["phase_difference_at_hold_rad"] > m["max_phase_difference_cooperating_rad"]
        and m["min_phase_difference_release_to_return_rad"] > thr,
        f"|phi_1 - phi_2| = {m['phase_difference_at_hold_rad']:.3f} rad at {t0:g} s, at least "
        f"{m['min_phase_difference_release_to_return_rad']:.3f} rad between {t1:g} and {on:g} s",
    )
    finite = np.isfinite(m["resync_time_s"])
    res.check(
        f"after cooperation returns the pair resynchronises (< {thr:g} rad) [sync extension]",
        finite and min(m["final_amplitudes_m"]) > 1.5 * p["amplitude"],
        f"under {thr:g} rad for good {m['resync_time_s']:.1f} s after {on:g} s; final "
        f"peak-to-peak amplitudes {m['final_amplitudes_m'][0]:.3f}, "
        f"{m['final_amplitudes_m'][1]:.3f} m",
    )
    check_arms(res, ["sync", "paper"], robot)
    paper = res.metrics["paper"]
    res.notes.append(
        "The resynchronisation uses coopdmp's phase-synchronisation extension (rho = "
        f"{p['sync']:g} rad/(m^2 s)); the paper's equations alone (sync = 0) end "
        f"{paper['final_phase_difference_rad']:.2f} rad apart (phase difference "
        f"{paper['phase_difference_when_cooperation_returns_rad']:.2f} rad when cooperation "
        "returns): for two agents c_1 = -c_2, so eq (17) slows both phases equally."
    )
    res.notes.append(
        f"Demonstrations at {p['omega_1']:g} and {p['omega_2']:g} rad/s make the pair drift apart "
        "without cooperation; the held DMP is slowed by the tracking feedback of eqs (13)-(14) "
        f"(alpha_err = {p['alpha_err']:g}, gamma_err = {p['gamma_err']:g} 1/m^2)."
    )
    return res


def table(result: ExperimentResult) -> list[tuple[str, str, str]]:
    """Rows ``(quantity, paper's equations only, with the sync extension)``; phase differences
    are absolute values of ``phi_1 - phi_2`` wrapped to [-pi, pi)."""
    pa, sy = result.metrics["paper"], result.metrics["sync"]
    rad = lambda v: f"{v:.3f}"  # noqa: E731
    when = result.params["coop_on_t"]
    resync = lambda v: "never" if not np.isfinite(v) else f"{v:.1f}"  # noqa: E731
    return [
        (
            "max phase difference while cooperating, 2-8 s (rad)",
            rad(pa["max_phase_difference_cooperating_rad"]),
            rad(sy["max_phase_difference_cooperating_rad"]),
        ),
        (
            "phase difference when the hold starts (rad)",
            rad(pa["phase_difference_at_hold_rad"]),
            rad(sy["phase_difference_at_hold_rad"]),
        ),
        (
            f"phase difference when cooperation returns at {when:g} s (rad)",
            rad(pa["phase_difference_when_cooperation_returns_rad"]),
            rad(sy["phase_difference_when_cooperation_returns_rad"]),
        ),
        (
            "time to resynchronise under 0.05 rad (s)",
            resync(pa["resync_time_s"]),
            resync(sy["resync_time_s"]),
        ),
        (
            "final phase difference (rad)",
            rad(pa["final_phase_difference_rad"]),
            rad(sy["final_phase_difference_rad"]),
        ),
    ]
