"""The force coupling and its ILC from Python: the attributes, what a step does with them, the
saved team, and named refusals. The law is tested in Rust (tests/force_coupling.rs) and on the
Fig. 6 carry in tests/test_experiments.py."""

import numpy as np
import pytest

import coopdmp


def team():
    t = np.linspace(0.0, 1.0, 101)
    mj = 10 * t**3 - 15 * t**4 + 6 * t**5
    dmps = []
    for off in (0.0, 0.5):
        d = coopdmp.DiscreteDMP(2, 10)
        d.fit(t, np.column_stack([0.3 * mj, off + 0.2 * mj]))
        dmps.append(d)
    f = coopdmp.Formation.from_edges(2, 2, [(0, 1, 0.5, 1.0)])
    return coopdmp.CooperativeTeam(dmps, f)


def test_forces_move_the_plans_only_with_a_gain_and_are_recorded():
    plain, fed = team(), team()
    fed.force_recording = True
    push = np.array([[0.0, 2.0], [0.0, -2.0]])  # tension: the object pulls the grips together
    for _ in range(50):
        fed.set_forces(push)
        plain.step(0.01)
        fed.step(0.01)
    np.testing.assert_array_equal(plain.positions, fed.positions)
    assert fed.recorded_forces.shape == (50, 2, 2)
    fed.reset()
    plain.reset()
    fed.force_gain = 1e-3
    for _ in range(50):
        fed.set_forces(push)
        plain.step(0.01)
        fed.step(0.01)
    # Each plan yields towards the other grip.
    gap = lambda t: t.positions[1, 1] - t.positions[0, 1]  # noqa: E731
    assert gap(fed) < gap(plain) - 1e-4
    np.testing.assert_array_equal(fed.forces, push)


def test_learning_and_saving_the_feedforward():
    t = team()
    t.force_gain = 2e-4
    t.force_recording = True
    for _ in range(20):
        t.set_forces([[0.0, 1.0], [0.0, -1.0]])
        t.step(0.01)
    t.learn_feedforward(gain=1e-3, lead=2)
    assert t.feedforward.shape == (20, 2, 2)
    np.testing.assert_allclose(t.feedforward[0], 1e-3 * np.array([[0.0, 1.0], [0.0, -1.0]]))
    back = coopdmp.from_json(coopdmp.to_json(t))
    assert back.force_gain == 2e-4
    np.testing.assert_array_equal(back.feedforward, t.feedforward)
    t.feedforward = np.zeros((0, 2, 2))
    assert t.feedforward.shape == (0, 2, 2)


def test_bad_force_input_is_refused_by_name():
    t = team()
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^force_gain: expected a finite value >= 0"):
        t.force_gain = -1.0
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^forces: expected a 2-D array of shape \(2, 2\)"):
        t.set_forces(np.zeros(3))
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^forces\[1\]\[0\]: expected a finite"):
        t.set_forces([[0.0, 0.0], [np.nan, 0.0]])
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^feedforward: expected shape \(T, 2, 2\)"):
        t.feedforward = np.zeros((4, 2))
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^forces: expected rows of 4"):
        t.learn_feedforward(gain=1e-3)  # nothing recorded
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^gain: "):
        t.learn_feedforward(np.ones((3, 2, 2)), gain=0.0)
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^forgetting: "):
        t.learn_feedforward(np.ones((3, 2, 2)), gain=1e-3, forgetting=0.0)
