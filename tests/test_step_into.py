"""`step_into` (a step written into the caller's array) and `record_every` (thinned records):
both must give exactly the bits of the plain `step` and the full record, and refuse bad input
before anything moves."""

import copy

import numpy as np
import pytest

import coopdmp
from coopdmp import CooperativeTeam, DiscreteDMP, Formation, InvalidArgumentError, PeriodicDMP


def pair(start_offset=0.0):
    t = np.linspace(0, 1, 201)
    goals = np.array([[1.0, 0.0, 0.2], [1.0, 0.5, 0.2]])
    dmps = []
    for i in range(2):
        y = np.stack([np.sin(3 * t + i), t**2 + 0.5 * i, 0.2 + 0.1 * np.cos(5 * t)], axis=1)
        d = DiscreteDMP(3, 20)
        d.fit(t, y)
        d.reset(y[0] + start_offset, goals[i])
        dmps.append(d)
    return CooperativeTeam(dmps, Formation.from_positions(goals, edges=[(0, 1)]), kappa=5.0)


def bits(a):
    return np.ascontiguousarray(a).view(np.uint64)


def test_team_step_into_writes_the_bits_of_step_and_leaves_the_same_team():
    a, b = pair(0.05), pair(0.05)
    out = np.empty((3, 2, 3))
    rng = np.random.default_rng(7)
    for k in range(300):
        measured = None if k % 3 else a.positions + 0.01 * rng.standard_normal((2, 3))
        x, v, acc = a.step(0.002, measured)
        assert b.step_into(out, 0.002, measured) is None
        np.testing.assert_array_equal(bits(out[0]), bits(x))
        np.testing.assert_array_equal(bits(out[1]), bits(v))
        np.testing.assert_array_equal(bits(out[2]), bits(acc))
    assert coopdmp.to_json(a) == coopdmp.to_json(b)


def test_team_step_into_accepts_any_array_like_measurement_and_out_as_measurement():
    a, b = pair(), pair()
    out = np.empty((3, 2, 3))
    m = a.positions + 0.02
    a.step(0.001, m)
    b.step_into(out, 0.001, m.tolist())  # list: the general conversion
    np.testing.assert_array_equal(out[0], a.positions)
    # A measurement that is a view of out itself is read before out is written.
    a.step(0.001, a.positions)
    b.step_into(out, 0.001, out[0])
    np.testing.assert_array_equal(out[0], a.positions)


def test_dmp_step_into_writes_the_bits_of_step():
    t = np.linspace(0, 1, 101)
    y = np.stack([np.sin(t), np.cos(2 * t)], axis=1)
    d = DiscreteDMP(2, 15, alpha_err=2.0, gamma_err=5.0)
    d.fit(t, y)
    e = copy.deepcopy(d)
    out = np.empty((3, 2))
    for k in range(200):
        measured = None if k % 2 else d.position + 0.01
        x, v, a = d.step(0.001, measured)
        e.step_into(out, 0.001, measured)
        np.testing.assert_array_equal(bits(out), bits(np.stack([x, v, a])))
    p = PeriodicDMP(2, 12)
    tp = np.linspace(0, 3 * 2 * np.pi, 600)
    p.fit(tp, np.stack([np.sin(tp), np.cos(tp)], axis=1))
    q = copy.deepcopy(p)
    for _ in range(50):
        x, v, a = p.step(0.01)
        q.step_into(out, 0.01)
        np.testing.assert_array_equal(bits(out), bits(np.stack([x, v, a])))


@pytest.mark.parametrize(
    "out, why",
    [
        (np.empty((3, 3, 2)), "shape (3, 3, 2)"),
        (np.empty((3, 2, 3), dtype=np.float32), "dtype"),
        (np.empty((3, 2, 3), dtype=np.int64), "dtype"),
        (np.empty((3, 3, 2)).transpose(0, 2, 1), "non-contiguous"),
        (np.empty((3, 2, 3))[:, :, ::-1], "non-contiguous"),
        ([[0.0] * 3] * 6, "'list'"),
        (None, "'NoneType'"),
    ],
)
def test_step_into_refuses_a_bad_out_before_the_step(out, why):
    team = pair()
    before = coopdmp.to_json(team)
    with pytest.raises(InvalidArgumentError, match="out") as e:
        team.step_into(out, 0.001)
    assert why in str(e.value)
    assert coopdmp.to_json(team) == before


def test_step_into_refuses_a_read_only_out_and_a_bad_measurement():
    team = pair()
    before = coopdmp.to_json(team)
    ro = np.empty((3, 2, 3))
    ro.flags.writeable = False
    with pytest.raises(InvalidArgumentError, match="read-only"):
        team.step_into(ro, 0.001)
    out = np.empty((3, 2, 3))
    for bad in (np.full((2, 3), np.nan), np.zeros((3, 2)), "x"):
        with pytest.raises(InvalidArgumentError, match="measured"):
            team.step_into(out, 0.001, bad)
    with pytest.raises(InvalidArgumentError, match="dt"):
        team.step_into(out, -1.0)
    assert coopdmp.to_json(team) == before


def thinned(full, k):
    rows = len(full.t)
    keep = [r for r in range(rows) if r % k == 0 or r == rows - 1]
    return keep


@pytest.mark.parametrize("n_steps, k", [(1000, 10), (1003, 10), (7, 3), (3, 5)])
def test_record_every_keeps_rows_0_k_2k_and_the_last_of_the_full_record(n_steps, k):
    full = pair(0.05).rollout(0.001, n_steps)
    thin = pair(0.05).rollout(0.001, n_steps, record_every=k)
    keep = thinned(full, k)
    for name in ("t", "x", "v", "a", "phase", "coupling"):
        np.testing.assert_array_equal(bits(getattr(thin, name)), bits(getattr(full, name)[keep]))
    d = DiscreteDMP(2, 10)
    d.weights = np.ones((2, 10))
    full = copy.deepcopy(d).rollout(0.001, n_steps)
    thin = d.rollout(0.001, n_steps, record_every=k)
    np.testing.assert_array_equal(bits(thin.x), bits(full.x[keep]))


def test_record_every_in_a_measured_rollout_and_in_rollout_many():
    m = pair().rollout(0.001, 400).x[1:] + 0.01
    full = pair().rollout(0.001, measured=m)
    thin = pair().rollout(0.001, measured=m, record_every=7)
    np.testing.assert_array_equal(bits(thin.x), bits(full.x[thinned(full, 7)]))
    teams = [pair(0.01 * i) for i in range(3)]
    fulls = [copy.deepcopy(t).rollout(0.001, 500) for t in teams]
    thins = coopdmp.rollout_many(teams, n_steps=500, record_every=50, threads=2)
    for f, t in zip(fulls, thins):
        assert t.x.shape == (11, 2, 3)
        np.testing.assert_array_equal(bits(t.x), bits(f.x[::50]))


@pytest.mark.parametrize("bad", [0, -1, 2.5, True, "10", np.nan])
def test_record_every_refuses_anything_but_a_positive_count(bad):
    team = pair()
    before = coopdmp.to_json(team)
    with pytest.raises(InvalidArgumentError, match="record_every"):
        team.rollout(0.001, 10, record_every=bad)
    with pytest.raises(InvalidArgumentError, match="record_every"):
        coopdmp.rollout_many([team], n_steps=10, record_every=bad)
    assert coopdmp.to_json(team) == before


def test_call_floor_helpers_for_the_step_benchmark():
    # benches/python_step.py measures the cost of a call with these; they must do what they say.
    floor = coopdmp._core._CallFloor()
    out = np.ones((3, 2, 3))
    assert floor.noop(out, 0.001) is None
    floor.write(out, 0.001)
    assert not out.any()
    a, b, c = floor.three_arrays(2, 3)
    assert a.shape == b.shape == c.shape == (2, 3) and a is not b
