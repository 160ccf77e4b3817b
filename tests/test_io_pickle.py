"""copy, deepcopy and pickle of every saveable class go through the versioned JSON (issue 16), so
copies are independent and bit for bit equal, and a multiprocessing pool sweeps over teams."""

import copy
import math
import multiprocessing
import pickle

import numpy as np
import pytest

import coopdmp
from coopdmp import (
    CooperativeTeam,
    DiscreteDMP,
    Formation,
    LocalAgent,
    Lwpr,
    PeriodicDMP,
    Rollout,
    TeamRollout,
)


def fitted(offset=0.0, regression="ridge"):
    t = np.linspace(0.0, 1.0, 201)
    mj = 10 * t**3 - 15 * t**4 + 6 * t**5
    d = DiscreteDMP(2, 15)
    d.fit(t, np.column_stack([offset + 0.5 * mj, 0.3 * mj]), regression=regression)
    return d


def make_team(kappa=10.0):
    f = Formation.from_edges(2, 2, [(0, 1, 0.45, 1.0)])
    return CooperativeTeam([fitted(0.0), fitted(0.45, "lwpr")], f, kappa=kappa)


def objects():
    t = np.linspace(0, 2, 400)
    p = PeriodicDMP(2, 12, omega=2 * math.pi)
    p.fit(t, np.column_stack([np.sin(2 * math.pi * t), np.cos(2 * math.pi * t)]))
    m = Lwpr()
    m.update_batch(np.linspace(0, 1, 100), np.linspace(0, 1, 100) ** 2)
    team = make_team()
    team.kappa = [[1.0, 2.0], [3.0, 4.0]]
    agent = LocalAgent(fitted(0.45), 1, team.formation, kappa=3.0)
    half = 0.3 * t[:200]
    quats = np.column_stack([np.cos(half), np.sin(half), 0 * half, 0 * half])
    q = coopdmp.QuaternionDMP(10, alpha_err=1.0, gamma_err=20.0)
    q.fit(t[:200], quats)
    q.step(1e-3, measured=[1.0, 0.0, 0.0, 0.0])
    pose = coopdmp.PoseDMP(10, substeps=2)
    pose.fit(t[:200], np.column_stack([t[:200], 0 * half, half]), quats)
    pose.step(1e-3)
    pq = coopdmp.PeriodicQuaternionDMP(10)
    pq.fit(t, np.column_stack([np.cos(0.2 * np.sin(2 * math.pi * t)), np.sin(0.2 * np.sin(2 * math.pi * t)), 0 * t, 0 * t]))
    pq.step(1e-3)
    pose_team = coopdmp.PoseTeam(
        [pose, coopdmp.from_json(coopdmp.to_json(pose))],
        Formation.from_edges(2, 3, [(0, 1, 0.5, 1.0)]),
        relative=[[np.cos(0.1), 0.0, 0.0, np.sin(0.1)]],
    )
    pose_team.step(1e-3)
    return {
        "PoseTeam": pose_team,
        "PeriodicQuaternionDMP": pq,
        "QuaternionDMP": q,
        "PoseDMP": pose,
        "DiscreteDMP": fitted(0.1, "lwpr"),
        "PeriodicDMP": p,
        "Lwpr": m,
        "Formation": team.formation,
        "CooperativeTeam": team,
        "LocalAgent": agent,
        "Rollout": fitted(0.2).rollout(dt=0.001, n_steps=30),
        "TeamRollout": make_team().rollout(dt=0.001, n_steps=30),
    }


def test_every_saveable_class_is_covered():
    assert {type(o).__name__ for o in objects().values()} == {
        c.__name__ for c in coopdmp.io.SAVEABLE_CLASSES
    }


@pytest.mark.parametrize("name", sorted(objects()))
@pytest.mark.parametrize("how", ["copy", "deepcopy", "pickle"])
def test_copies_are_the_same_object_bit_for_bit(name, how):
    obj = objects()[name]
    twin = {
        "copy": copy.copy,
        "deepcopy": copy.deepcopy,
        "pickle": lambda o: pickle.loads(pickle.dumps(o, protocol=pickle.HIGHEST_PROTOCOL)),
    }[how](obj)
    assert type(twin) is type(obj)
    assert coopdmp.to_json(twin) == coopdmp.to_json(obj)
    if isinstance(obj, (Rollout, TeamRollout)):
        for field in ("t", "x", "v", "a", "phase") + (("coupling",) if isinstance(obj, TeamRollout) else ()):
            np.testing.assert_array_equal(getattr(twin, field), getattr(obj, field))
    if hasattr(obj, "rollout"):
        ra, rb = obj.rollout(dt=0.001, n_steps=500), twin.rollout(dt=0.001, n_steps=500)
        if isinstance(ra, dict):  # the orientation DMPs' records
            assert ra.keys() == rb.keys()
            for field in ra:
                np.testing.assert_array_equal(ra[field], rb[field])
        else:
            np.testing.assert_array_equal(ra.x, rb.x)
            np.testing.assert_array_equal(ra.v, rb.v)


def test_a_copy_is_independent_of_its_original():
    team = make_team()
    twin = copy.copy(team)
    twin.kappa = 0.0
    twin.rollout(dt=0.001, n_steps=100)
    np.testing.assert_array_equal(team.kappa, np.full((2, 2), 10.0))
    assert team.time == 0.0 and twin.time == 0.1


class _Forged:
    """Pickles as coopdmp's reducer would, with an edited text."""

    def __init__(self, text):
        self.text = text

    def __reduce__(self):
        return coopdmp.io.restore, (self.text,)


def test_a_pickle_is_the_versioned_json_and_refuses_an_edited_one():
    team = make_team()
    data = pickle.dumps(team)
    assert b'"format": "coopdmp"' in data and b"restore" in data
    text = coopdmp.to_json(team)
    assert isinstance(pickle.loads(pickle.dumps(_Forged(text))), CooperativeTeam)
    edited = text.replace('"sync": 0.0', '"sync": -1.0', 1)
    assert edited != text
    with pytest.raises(coopdmp.ConfigError, match=r"^cooperation\.sync: expected a number >= 0"):
        pickle.loads(pickle.dumps(_Forged(edited)))


def final_error(team):
    """A sweep's work item: the final distance error of a two-robot team (in a worker)."""
    r = team.rollout(dt=0.001, duration=2.0)
    return float(abs(np.linalg.norm(r.x[-1, 0] - r.x[-1, 1]) - 0.45)), team


def test_a_process_pool_sweeps_over_teams():
    teams = [make_team(kappa=k) for k in (0.0, 2.0, 10.0)]
    ctx = multiprocessing.get_context("spawn")  # the start method of macOS and Windows: all pickled
    with ctx.Pool(2) as pool:
        results = pool.map(final_error, teams, chunksize=1)
    for (err, done), team in zip(results, teams):
        local_err, local_done = final_error(team)
        assert err == local_err
        assert isinstance(done, CooperativeTeam) and done.time == local_done.time == 2.0
        np.testing.assert_array_equal(done.positions, local_done.positions)


def test_records_have_short_reprs_and_dicts_of_their_arrays():
    r = fitted().rollout(dt=0.001, n_steps=9)
    tr = make_team().rollout(dt=0.001, n_steps=9)
    assert repr(r) == "Rollout(T=10, n_dims=2)"
    assert repr(tr) == "TeamRollout(T=10, n_agents=2, n_dims=2)"
    assert set(tr.to_dict()) == {"t", "x", "v", "a", "phase", "coupling", "formation_error"}
    assert tr.to_dict()["x"] is tr.x and r.to_dict()["phase"] is r.phase
