"""Fig. 2 of the paper: desired and undesired equilibria of the cooperative DMPs (eq 20).

With the forcing decayed (s = 0) the team rests where ``x* = g + (kappa / beta) c(x*)``. For
two agents with beta = kappa = delta = 1 and d12 = |g1 - g2| the paper gives the desired
equilibrium x* = g and the undesired one x1* = g2 + (g1 - g2) / 3, x2* = g2 + 2 (g1 - g2) / 3.
This experiment

- finds both with :func:`coopdmp.equilibria` (Newton on eq 20) and compares them with the closed
  form and with eq (20) evaluated through :meth:`coopdmp.Formation.coupling`;
- rolls out the team (eqs 15-17, zero forcing, alpha = 5, tau = 1 s) from the swapped
  configuration on the line through the goals, which ends in the undesired equilibrium, and from
  a start ``off_line`` beside that line, which reaches the goals (the undesired equilibrium is a
  saddle in the plane, attracting only along the line: the paper's domain of attraction);
- finds an undesired equilibrium of three agents on an equilateral triangle of goals (the one
  with the smallest formation error: the inverted triangle), checks it against eq (20), and
  rolls the team out from a start near it.

Parameters (keys of ``run``'s overrides and of the ``fig2`` table of ``--config``)
-------------------------------------------------------------------------------------
goal_1, goal_2 : [float, float]
    The two goals (m); d12 is their distance. Default (0, 0), (1, 0).
swapped_start : [[float, float], [float, float]]
    Start on the line through the goals, in swapped order (m). Default (2, 0), (1.4, 0).
off_line : float
    Sideways offset of manipulator 1's start for the second rollout (m). Default 0.05.
alpha, beta, kappa, delta, tau : float
    Gains of eqs (15)-(16) and (10); the paper's analysis uses beta = kappa = delta = 1.
    Default alpha 5, beta 1, kappa 1, delta 1, tau 1 s.
side : float
    Side of the 3-agent goal triangle (m). Default 1.
nudge : float
    Offset of the 3-agent rollout's start from the undesired equilibrium (m). Default 0.01.
duration, dt : float
    Rollout length and step (s). Default 40, 0.001.
n_starts : int
    0 (default): the complete search of :func:`coopdmp.equilibrium_search` (exact for the
    enumerable cases, every equilibrium of a triangle); > 0: Newton from that many sampled
    starts instead (the search before it: 64 starts found 7 of the triangle's 8).
tolerance : float
    Largest admissible eq (20) residual and distance to the closed form (m). Default 1e-6.
seed : int
    Seed of the random starts. Default 0.
"""

from __future__ import annotations

import numpy as np

import coopdmp

from .common import ExperimentResult, Progress, merge_params, timed

NAME = "fig2"
TITLE = "Fig. 2: desired and undesired equilibria (eq 20), 2 and 3 agents"

#: Column headers of :func:`table`.
TABLE_COLUMNS = ("found", "expected")

DEFAULTS = {
    "goal_1": [0.0, 0.0],
    "goal_2": [1.0, 0.0],
    "swapped_start": [[2.0, 0.0], [1.4, 0.0]],
    "off_line": 0.05,
    "alpha": 5.0,
    "beta": 1.0,
    "kappa": 1.0,
    "delta": 1.0,
    "tau": 1.0,
    "side": 1.0,
    "nudge": 0.01,
    "duration": 40.0,
    "dt": 0.001,
    "n_starts": 0,
    "tolerance": 1e-6,
    "seed": 0,
}


def team(p: dict, goals: np.ndarray, starts: np.ndarray, formation) -> coopdmp.CooperativeTeam:
    """A team of forcing-free discrete DMPs (the state the analysis of eq 20 assumes)."""
    dmps = []
    for g, s in zip(goals, starts):
        dmp = coopdmp.DiscreteDMP(2, 1, alpha=p["alpha"], beta=p["beta"], tau=p["tau"])
        dmp.reset(start=s, goal=g)
        dmps.append(dmp)
    return coopdmp.CooperativeTeam(dmps, formation, kappa=p["kappa"], eta=1.0)


def eq20_residual(p: dict, formation, goals: np.ndarray, x: np.ndarray) -> float:
    """max |x - g - (kappa / beta) c(x)| (m): zero at an equilibrium of eq (20)."""
    return float(np.max(np.abs(x - goals - p["kappa"] / p["beta"] * formation.coupling(x))))


def _equilibria(formation, goals, p: dict, gains: dict) -> list:
    """The complete search (``n_starts == 0``) or Newton from ``n_starts`` sampled starts."""
    if p["n_starts"] == 0:
        return coopdmp.equilibria(formation, goals, seed=p["seed"], **gains)
    return coopdmp.equilibria(formation, goals, n_starts=p["n_starts"], seed=p["seed"], **gains)


def params(**overrides) -> dict:
    """The defaults with ``overrides`` applied and checked (unknown keys, wrong types
    raise :class:`coopdmp.ConfigError`)."""
    p = merge_params(NAME, DEFAULTS, overrides)
    return p


def run(progress: bool = False, **overrides) -> ExperimentResult:
    """Finds the equilibria, checks them against eq (20) and rolls the teams out.

    Parameters
    ----------
    progress : bool
        Print a line per step to stderr.
    **overrides
        Any key of :data:`DEFAULTS`.

    Returns
    -------
    ExperimentResult
        ``runs`` holds ``"two"`` (goals, equilibria, rollouts ``"swapped"`` and ``"off_line"`` as
        :class:`coopdmp.TeamRollout`) and ``"three"`` (goals, the undesired equilibrium, the
        vectors of goal attraction and cooperation at it, and a rollout).
    """
    return timed(lambda: _run(params(**overrides), progress))


def _run(p: dict, progress: bool) -> ExperimentResult:
    res = ExperimentResult(NAME, TITLE, p)
    step = Progress(NAME, 4, progress)
    tol = p["tolerance"]
    gains = dict(alpha=p["alpha"], beta=p["beta"], kappa=p["kappa"], tau=p["tau"])
    steps = int(round(p["duration"] / p["dt"]))

    # Two agents.
    g = np.array([p["goal_1"], p["goal_2"]], float)
    d12 = float(np.linalg.norm(g[0] - g[1]))
    two = coopdmp.Formation.from_edges(2, 2, [(0, 1, d12, p["delta"])])
    found = _equilibria(two, g, p, gains)
    desired = [e for e in found if e["is_desired"]]
    undesired = [e for e in found if not e["is_desired"]]
    closed = np.array([g[1] + (g[0] - g[1]) / 3, g[1] + 2 * (g[0] - g[1]) / 3])
    step(f"2 agents: {len(found)} equilibria")
    swapped = np.array(p["swapped_start"], float)
    off = swapped.copy()
    normal = np.array([-(g[1] - g[0])[1], (g[1] - g[0])[0]]) / d12
    off[0] += p["off_line"] * normal
    rollouts = {}
    for key, start in (("swapped", swapped), ("off_line", off)):
        rollouts[key] = team(p, g, start, two).rollout(dt=p["dt"], n_steps=steps)
    step("2 agents: rollouts from the swapped start on and beside the line")
    end_swapped, end_off = rollouts["swapped"].x[-1], rollouts["off_line"].x[-1]
    uneq = undesired[0]["position"] if undesired else np.full((2, 2), np.nan)
    res.runs["two"] = {"goals": g, "equilibria": found, "closed_form": closed, **rollouts}
    res.metrics["two_agents"] = {
        "n_equilibria": len(found),
        "undesired_found_m": uneq,
        "undesired_closed_form_m": closed,
        "undesired_vs_closed_form_m": float(np.max(np.abs(uneq - closed))),
        "undesired_eq20_residual_m": eq20_residual(p, two, g, uneq),
        "undesired_stability": undesired[0]["stability"] if undesired else None,
        "swapped_start_end_vs_undesired_m": float(np.max(np.abs(end_swapped - closed))),
        "off_line_start_end_vs_goals_m": float(np.max(np.abs(end_off - g))),
    }
    m2 = res.metrics["two_agents"]
    res.check(
        "2 agents: equilibria are the goals and x1* = g2 + (g1 - g2)/3, x2* = g2 + 2 (g1 - g2)/3",
        len(desired) == 1
        and len(undesired) == 1
        and m2["undesired_vs_closed_form_m"] < tol
        and m2["undesired_eq20_residual_m"] < tol,
        f"{len(desired)} desired, {len(undesired)} undesired; found vs closed form "
        f"{m2['undesired_vs_closed_form_m']:.1e} m, eq (20) residual "
        f"{m2['undesired_eq20_residual_m']:.1e} m; stability: {m2['undesired_stability']}",
    )
    res.check(
        "2 agents: the swapped start on the goal line ends in the undesired equilibrium, "
        "a start beside the line at the goals",
        m2["swapped_start_end_vs_undesired_m"] < 1e-3
        and m2["off_line_start_end_vs_goals_m"] < 1e-3,
        f"end vs undesired {m2['swapped_start_end_vs_undesired_m']:.1e} m; with "
        f"{p['off_line']:g} m offset, end vs goals {m2['off_line_start_end_vs_goals_m']:.1e} m",
    )

    # Three agents on an equilateral triangle of goals.
    s = p["side"]
    g3 = np.array([[0.0, 0.0], [s, 0.0], [s / 2, s * np.sqrt(3) / 2]])
    three = coopdmp.Formation.from_edges(
        3, 2, [(0, 1, s, p["delta"]), (1, 2, s, p["delta"]), (0, 2, s, p["delta"])]
    )
    found3 = _equilibria(three, g3, p, gains)
    undesired3 = sorted(
        (e for e in found3 if not e["is_desired"]), key=lambda e: e["formation_error"]
    )
    step(f"3 agents: {len(found3)} equilibria, {len(undesired3)} undesired")
    if undesired3:
        x3 = undesired3[0]["position"]
        residual3 = eq20_residual(p, three, g3, x3)
        start3 = x3 + p["nudge"] * np.array([[0.0, 1.0], [0.0, 0.0], [0.0, 0.0]])
        roll3 = team(p, g3, start3, three).rollout(dt=p["dt"], n_steps=steps)
        end3 = float(np.max(np.abs(roll3.x[-1] - g3)))
        res.runs["three"] = {
            "goals": g3,
            "equilibrium": x3,
            "attraction": p["beta"] * (g3 - x3),
            "cooperation": p["kappa"] * three.coupling(x3),
            "rollout": roll3,
            "stability": undesired3[0]["stability"],
        }
    else:
        x3, residual3, end3 = np.full((3, 2), np.nan), float("inf"), float("inf")
    step("3 agents: rollout from near the undesired equilibrium")
    res.metrics["three_agents"] = {
        "n_equilibria": len(found3),
        "n_undesired": len(undesired3),
        "undesired_shown_m": x3,
        "undesired_eq20_residual_m": residual3,
        "undesired_formation_error": undesired3[0]["formation_error"] if undesired3 else None,
        "undesired_stability": undesired3[0]["stability"] if undesired3 else None,
        "nudged_start_end_vs_goals_m": end3,
    }
    res.check(
        "3 agents: an undesired equilibrium exists and satisfies eq (20)",
        len(undesired3) > 0 and residual3 < tol,
        f"{len(undesired3)} undesired of {len(found3)}; shown one: eq (20) residual "
        f"{residual3:.1e} m, {res.metrics['three_agents']['undesired_stability']}",
    )
    res.notes.append(
        "The undesired equilibria are saddles: in the plane a small offset from the goal line "
        "(or from the 3-agent equilibrium) lets the team escape to the goals, as the paper says "
        "('of no practical relevance')."
    )
    return res


def table(result: ExperimentResult) -> list[tuple[str, str, str]]:
    """Rows ``(quantity, value, reference)``: found against eq (20) and the closed form."""
    two, three = result.metrics["two_agents"], result.metrics["three_agents"]
    x = np.round(two["undesired_found_m"], 4) + 0.0  # + 0.0 turns -0.0 into 0.0
    return [
        (
            "2 agents: undesired x1*, x2* (m)",
            f"({x[0][0]:.4f}, {x[0][1]:.4f}), ({x[1][0]:.4f}, {x[1][1]:.4f})",
            "(0.6667, 0), (0.3333, 0) closed form",
        ),
        (
            "2 agents: eq (20) residual / vs closed form (m)",
            f"{two['undesired_eq20_residual_m']:.1e} / {two['undesired_vs_closed_form_m']:.1e}",
            f"< {result.params['tolerance']:g}",
        ),
        (
            "2 agents: swapped start -> end vs undesired (m)",
            f"{two['swapped_start_end_vs_undesired_m']:.1e}",
            "< 1e-3",
        ),
        (
            "2 agents: start off the line -> end vs goals (m)",
            f"{two['off_line_start_end_vs_goals_m']:.1e}",
            "< 1e-3",
        ),
        (
            "3 agents: undesired equilibria found, eq (20) residual (m)",
            f"{three['n_undesired']}, {three['undesired_eq20_residual_m']:.1e}",
            f"< {result.params['tolerance']:g}",
        ),
    ]
