"""coopdmp.sweep.dask_rollouts: a sweep on a Dask cluster (a LocalCluster of two worker processes
here) gives, in input order, the bits that rollout_many gives on one machine, reports a failing
item by its index, and refuses bad arguments before anything is sent."""

from __future__ import annotations

import numpy as np
import pytest

from distributed import Client, LocalCluster

import coopdmp
from coopdmp import CooperativeTeam, DiscreteDMP, DivergenceError, Formation, PeriodicDMP
from coopdmp import InvalidArgumentError, rollout_many, to_json
from coopdmp.sweep import SweepRollout, dask_rollouts

FIELDS = ("t", "x", "v", "a", "phase")


def line_dmp(start, goal, duration=1.0):
    t = np.linspace(0, duration, 201)
    u = (t / duration)[:, None]
    blend = 10 * u**3 - 15 * u**4 + 6 * u**5
    dmp = DiscreteDMP(2, 20)
    dmp.fit(t, np.asarray(start) + (np.asarray(goal) - np.asarray(start)) * blend)
    return dmp


def team(k, kappa=None):
    goals = np.array([[1.0 + 0.1 * k, 0.0], [1.0 + 0.1 * k, 0.5]])
    dmps = [line_dmp([0, 0.01 * k], goals[0]), line_dmp([0, 0.5], goals[1])]
    return CooperativeTeam(
        dmps, Formation.from_positions(goals, edges=[(0, 1)]),
        kappa=1.0 + k if kappa is None else kappa, eta=0.5 * k,
    )


def periodic():
    dmp = PeriodicDMP(1, 10)
    dmp.weights = np.cos(np.arange(10.0))[None, :]
    return dmp


def items():
    """Eleven mixed items, every one different (a mix-up would show)."""
    return [team(k) for k in range(7)] + [line_dmp([0, 0], [1, 0.1 * k]) for k in range(3)] + [periodic()]


@pytest.fixture(scope="module")
def client():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as c:
        yield c


def same_bits(a, b, fields):
    return all(np.asarray(getattr(a, f)).tobytes() == np.asarray(getattr(b, f)).tobytes() for f in fields)


@pytest.mark.parametrize("chunk", [None, 1, 4])
def test_results_are_rollout_many_bit_for_bit_in_input_order(client, chunk):
    expected = rollout_many(items(), dt=1e-3, duration=1.2)
    out = dask_rollouts(items(), client, dt=1e-3, duration=1.2, chunk=chunk)
    assert len(out) == len(expected)
    for k, (r, e) in enumerate(zip(out, expected)):
        assert isinstance(r, SweepRollout) and r.index == k
        team_item = isinstance(e, coopdmp.TeamRollout)
        assert r.kind == ("team" if team_item else "dmp")
        assert same_bits(r, e, FIELDS + (("coupling",) if team_item else ()))
    assert not same_bits(out[0], out[1], FIELDS)


def test_saved_json_items_and_own_durations(client):
    texts = [to_json(i) for i in items()[:3]]
    expected = rollout_many(items()[:3], dt=2e-3)
    out = dask_rollouts(texts, client, dt=2e-3)
    assert all(same_bits(r, e, FIELDS) for r, e in zip(out, expected))


def test_the_items_stay_where_they_are(client):
    local = items()[:2]
    dask_rollouts(local, client, dt=1e-3, duration=0.5)
    assert all(item.time == 0.0 for item in local)


def diverging():
    return team(3, kappa=1e9)  # the largest GAIN_RANGE allows: diverges within steps


def test_a_failing_item_raises_with_its_sweep_index(client):
    sweep = items()[:6]
    sweep[4] = diverging()
    with pytest.raises(DivergenceError, match=r"^items\[4\]: diverged at step") as info:
        dask_rollouts(sweep, client, dt=1e-3, duration=1.0, chunk=4)
    err = info.value
    assert err.index == 4 and len(err.results) == 6 and err.results[4] is err
    with pytest.raises(DivergenceError) as alone:
        diverging().rollout(dt=1e-3, duration=1.0)
    assert same_bits(err.record, alone.value.record, FIELDS)
    expected = rollout_many(items()[:4], dt=1e-3, duration=1.0)
    assert all(same_bits(err.results[i], expected[i], FIELDS) for i in range(4))


def test_return_exceptions_puts_failures_in_their_place(client):
    sweep = [diverging(), team(1), diverging()]
    out = dask_rollouts(sweep, client, dt=1e-3, duration=1.0, return_exceptions=True)
    assert [type(r).__name__ for r in out] == ["DivergenceError", "SweepRollout", "DivergenceError"]
    assert str(out[2]).startswith("items[2]: ") and out[2].index == 2


@pytest.mark.parametrize(
    "args, kwargs, match",
    [
        (([],), {}, "items: expected at least one team or DMP"),
        (([3.0],), {}, r"items\[0\]: expected a CooperativeTeam, DiscreteDMP, PeriodicDMP"),
        ((["{}"],), {}, None),
        ((None,), {}, "items: expected a list"),
        ((), dict(dt=0.0), "dt: expected a finite value > 0, got 0"),
        ((), dict(n_steps=5, duration=1.0), "expected either n_steps or duration"),
        ((), dict(chunk=0), "chunk: expected a positive int, got 0"),
        ((), dict(return_exceptions=1), "return_exceptions: expected True or False"),
    ],
)
def test_bad_arguments_are_refused_before_anything_is_sent(client, args, kwargs, match):
    sweep = args[0] if args else items()[:2]
    with pytest.raises(coopdmp.CoopDmpError, match=match):
        dask_rollouts(sweep, client, **kwargs)


def test_a_client_is_required():
    with pytest.raises(InvalidArgumentError, match="client: expected a dask.distributed.Client"):
        dask_rollouts(items()[:1], "tcp://localhost:8786")
