"""Python API of the cooperative team: shapes, kinds, errors, and the paper's claims seen from
Python (the numbers are checked in Rust, tests/team.rs)."""

import numpy as np
import pytest

import coopdmp
from coopdmp import CooperativeTeam, DiscreteDMP, Formation, InvalidArgumentError, PeriodicDMP


def line_dmp(start, goal):
    t = np.linspace(0, 2, 401)
    u = (t / 2)[:, None]
    blend = 10 * u**3 - 15 * u**4 + 6 * u**5
    y = np.asarray(start) + (np.asarray(goal) - np.asarray(start)) * blend
    dmp = DiscreteDMP(2, 30)
    dmp.fit(t, y)
    return dmp


def pair():
    goals = np.array([[1.0, 0.0], [1.0, 0.5]])
    dmps = [line_dmp([0, 0], goals[0]), line_dmp([0, 0.5], goals[1])]
    formation = Formation.from_positions(goals, edges=[(0, 1)])
    return dmps, formation, goals


def test_team_shapes_defaults_and_goal_reaching():
    dmps, formation, goals = pair()
    team = CooperativeTeam(dmps, formation)
    assert team.kind == "discrete" and (team.n_agents, team.n_dims) == (2, 2)
    np.testing.assert_array_equal(team.kappa, np.full((2, 2), 10.0))  # Table I
    np.testing.assert_array_equal(team.eta, np.full((2, 2), 10.0))
    x, v, a = team.step(0.001)
    assert x.shape == v.shape == a.shape == (2, 2)
    roll = team.rollout(dt=0.001, duration=6.0)
    assert roll.x.shape == (6001, 2, 2) and roll.coupling.shape == (6001, 2, 2)
    np.testing.assert_allclose(roll.x[-1], goals, atol=1e-3)
    assert team.formation_error < 1e-3


def test_a_push_on_measured_positions_reaches_the_neighbour_only_with_cooperation():
    results = {}
    for on in (True, False):
        dmps, formation, _ = pair()
        team = CooperativeTeam(dmps, formation)
        team.set_cooperation(on)
        ys = []
        for i in range(1500):
            measured = team.positions.copy()
            if 300 <= i < 800:
                measured[1, 1] += 0.05
            x, _, _ = team.step(0.001, measured=measured)
            ys.append(x[0, 1])
        results[on] = np.array(ys)
    assert np.max(np.abs(results[True])) > 0.005
    assert np.max(np.abs(results[False])) == 0.0


def test_rollout_with_measured_rows_equals_stepping():
    dmps, formation, _ = pair()
    a = CooperativeTeam(dmps, formation)
    b = CooperativeTeam(dmps, formation)
    meas = np.zeros((50, 2, 2))
    meas[:, 1, 1] = 0.5
    roll = a.rollout(dt=0.001, measured=meas)
    for row in meas:
        x, _, _ = b.step(0.001, measured=row)
    np.testing.assert_array_equal(roll.x[-1], x)


def test_periodic_team_and_sync_extension():
    t = np.arange(0, 4 * np.pi, 0.01)
    dmps = []
    for offset in (0.0, 0.5):
        d = PeriodicDMP.paper(2, 20)
        d.fit(t, np.stack([offset + 0.2 * np.sin(t), 0 * t], 1), omega=1.0)
        dmps.append(d)
    formation = Formation.from_edges(2, 2, [(0, 1, 0.5, 1.0)])
    team = CooperativeTeam(dmps, formation, sync=20.0, phase_mode="shared")
    assert team.kind == "periodic" and team.kappa[0, 0] == 1.0
    team.phases = [[0.0, 0.0], [1.5, 1.5]]
    team.rollout(dt=0.001, duration=12 * 2 * np.pi)
    assert abs(team.phases[0, 0] - team.phases[1, 0]) < 0.01


@pytest.mark.parametrize(
    "call,match",
    [
        (lambda t: t.step(0.0), "^dt"),
        (lambda t: t.step(0.001, measured=np.zeros((3, 2))), r"^measured: expected shape \(2, 2\)"),
        (lambda t: t.step(0.001, measured=np.full((2, 2), np.nan)), r"^measured\[0\]\[0\]: expected a finite value, got NaN"),
        (lambda t: t.reset(starts=np.zeros(4)), "^starts"),
        (lambda t: setattr(t, "kappa", -1.0), r"^kappa\[0\]"),
        (lambda t: setattr(t, "goals", [[np.inf, 0], [0, 0]]), r"^goals\[0\]\[0\]: expected a finite value, got inf"),
        (lambda t: t.set_cooperation(True, ramp=-1.0), "^ramp"),
        (lambda t: t.rollout(n_steps=5, duration=1.0), "^n_steps"),
        (lambda t: t.rollout(measured=np.zeros((5, 2, 3))), "^measured"),
    ],
)
def test_bad_input_raises_coopdmp_errors(call, match):
    dmps, formation, _ = pair()
    team = CooperativeTeam(dmps, formation)
    with pytest.raises(coopdmp.CoopDmpError, match=match):
        call(team)


def test_bad_construction():
    dmps, formation, _ = pair()
    with pytest.raises(InvalidArgumentError, match="^dmps: expected one DMP per agent"):
        CooperativeTeam(dmps[:1], formation)
    with pytest.raises(InvalidArgumentError, match=r"^dmps\[1\]"):
        CooperativeTeam([dmps[0], PeriodicDMP(2)], formation)
    with pytest.raises(InvalidArgumentError, match="^dmps"):
        CooperativeTeam([], formation)
    with pytest.raises(InvalidArgumentError, match="^sync"):
        CooperativeTeam(dmps, formation, sync=1.0)
    with pytest.raises(InvalidArgumentError, match="^eta"):
        CooperativeTeam(dmps, formation, eta=float("nan"))
