"""Python API of LocalAgent: the bindings convert, the core computes (the equality with the team is
checked bit for bit in Rust, tests/agent.rs; here once through Python)."""

import numpy as np
import pytest

from coopdmp import (
    CooperativeTeam,
    DiscreteDMP,
    Formation,
    InvalidArgumentError,
    LocalAgent,
    PeriodicDMP,
)

GOALS = np.array([[1.0, 0.0], [1.0, 0.6], [1.5, 0.3]])
STARTS = np.array([[0.0, 0.0], [0.0, 0.6], [0.25, 0.55]])


def triangle():
    formation = Formation.from_positions(GOALS, edges=[(0, 1), (1, 2), (0, 2)])
    dmps = []
    for i in range(3):
        d = DiscreteDMP(2, 20)
        d.weights = 30.0 * np.sin(0.37 * np.arange(40).reshape(2, 20) + i)
        d.reset(start=STARTS[i], goal=GOALS[i])
        dmps.append(d)
    return dmps, formation


def test_agents_in_lockstep_equal_the_team_through_python():
    dmps, formation = triangle()
    team = CooperativeTeam(dmps, formation)
    agents = [LocalAgent(d, i, formation) for i, d in enumerate(dmps)]
    assert agents[1].neighbours == [0, 2]
    for _ in range(1500):
        x = np.array([a.position for a in agents])
        for a in agents:
            a.step(0.001, x[a.neighbours])
        team.step(0.001)
        np.testing.assert_array_equal(np.array([a.position for a in agents]), team.positions)
        np.testing.assert_array_equal(np.array([a.phase for a in agents]), team.phases)


def test_defaults_edges_and_state():
    dmps, formation = triangle()
    a = LocalAgent(dmps[0], 0, [(1, 0.6), (2, 0.58, 2.0)])
    assert a.kind == "discrete" and a.id == 0 and a.n_dims == 2
    assert a.edges == [(1, 0.6, 1.0), (2, 0.58, 2.0)]
    np.testing.assert_array_equal(a.kappa, [10.0, 10.0])  # Table I, discrete
    np.testing.assert_array_equal(a.position, STARTS[0])
    x, v, acc = a.step(0.001, GOALS[1:])
    assert x.shape == v.shape == acc.shape == (2,)
    assert a.steps == 1 and a.time == pytest.approx(0.001)
    a.kappa = 3.0
    np.testing.assert_array_equal(a.kappa, [3.0, 3.0])
    p = PeriodicDMP(2, 10)
    p.weights = np.full((2, 10), 0.1)  # something to play: an agent refuses an unfitted DMP
    b = LocalAgent(p, 1, [(0, 0.5)], sync=2.0)
    assert b.kind == "periodic" and b.sync == 2.0
    np.testing.assert_array_equal(b.kappa, [1.0, 1.0])  # Table I, periodic


def test_hold_freezes_position_and_phase():
    dmps, formation = triangle()
    a = LocalAgent(dmps[2], 2, formation)
    nb = GOALS[:2]
    for _ in range(100):
        a.step(0.001, nb)
    x, s = a.position.copy(), a.phase.copy()
    a.hold()
    assert a.held
    np.testing.assert_array_equal(a.velocity, [0.0, 0.0])
    for _ in range(50):
        a.step(0.001, nb)
    np.testing.assert_array_equal(a.position, x)
    np.testing.assert_array_equal(a.phase, s)
    assert a.held_steps == 50 and a.steps == 150
    a.resume()
    a.step(0.001, nb)
    assert not a.held and np.any(a.position != x)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda a, d: a.step(0.001, np.zeros((3, 2))), "neighbours: expected shape (2, 2), got (3, 2)"),
        (
            lambda a, d: a.step(0.001, [[0.0, 0.0], [np.nan, 0.0]]),
            "neighbours[1][0]: expected a finite position (m) of neighbour 2, got NaN",
        ),
        (lambda a, d: a.step(0.0, np.zeros((2, 2))), "dt: expected a finite value > 0, got 0"),
        (lambda a, d: LocalAgent(d, -1, []), "id: expected an agent index >= 0, got -1"),
        (
            lambda a, d: LocalAgent(d, 0, [(0, 1.0)]),
            "edges[0].neighbour: expected an agent other than this one (0), got 0",
        ),
        (lambda a, d: LocalAgent(d, 0, [(1,)]), "edges[0]: expected a tuple (neighbour, d_ij[, delta_ij]), got (1,)"),
        (lambda a, d: LocalAgent(3, 0, []), "dmp: expected a DiscreteDMP or a PeriodicDMP, got 'int'"),
    ],
)
def test_bad_input_names_the_argument(call, message):
    dmps, formation = triangle()
    a = LocalAgent(dmps[0], 0, formation)
    with pytest.raises(InvalidArgumentError) as err:
        call(a, dmps[0])
    assert str(err.value) == message
