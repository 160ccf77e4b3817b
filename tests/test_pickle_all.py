"""Every public class of coopdmp either copies and pickles faithfully or refuses with a
``TypeError`` that says what to do instead (issue 16). The list of classes is read from
``coopdmp.__all__``, so a class added later without a decision here fails this test."""

import copy
import inspect
import pickle

import numpy as np
import pytest

import coopdmp
from coopdmp.io import UNPICKLABLE

START = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]])


def fitted(offset):
    t = np.linspace(0.0, 1.0, 101)
    mj = 10 * t**3 - 15 * t**4 + 6 * t**5
    d = coopdmp.DiscreteDMP(2, 10)
    d.fit(t, np.column_stack([offset + 0.3 * mj, 0.2 * mj]))
    return d


def orientation_demo():
    t = np.linspace(0.0, 1.0, 51)
    half = 0.4 * (10 * t**3 - 15 * t**4 + 6 * t**5)
    return t, np.column_stack([np.cos(half), np.zeros_like(t), np.zeros_like(t), np.sin(half)])


def fitted_quaternion():
    d = coopdmp.QuaternionDMP(8)
    d.fit(*orientation_demo())
    return d


def fitted_periodic_quaternion():
    t = np.linspace(0.0, 2.0, 201)
    half = 0.2 * np.sin(2 * np.pi * t)
    d = coopdmp.PeriodicQuaternionDMP(8, omega=2 * np.pi)
    d.fit(t, np.column_stack([np.cos(half), np.sin(half), np.zeros_like(t), np.zeros_like(t)]))
    return d


def fitted_pose():
    t, q = orientation_demo()
    d = coopdmp.PoseDMP(8)
    d.fit(t, np.column_stack([t, 0.5 * t, 0.0 * t]), q)
    return d


def smooth_demo():
    t = np.linspace(0.0, 1.0, 101)
    return t, np.stack([t, 0.1 * np.sin(np.pi * t)], axis=1)


def team():
    f = coopdmp.Formation.from_edges(2, 2, [(0, 1, 0.5, 1.0)])
    return coopdmp.CooperativeTeam([fitted(0.0), fitted(0.5)], f)


def pose_team():
    f = coopdmp.Formation.from_edges(2, 3, [(0, 1, 0.5, 1.0)])
    team = coopdmp.PoseTeam([fitted_pose(), fitted_pose()], f, relative=[[1.0, 0.0, 0.0, 0.0]])
    team.rollout(n_steps=10)
    return team


def scene_records():
    scene = coopdmp.BeamScene(START, coopdmp.Timeline().push(0, 0.0, 0.01, [1.0, 0.0, 0.0]))
    scene.run(np.repeat(START[None], 20, axis=0))
    return scene.records


def planned_records():
    # With the team's phase and coupling (the optional columns).
    return coopdmp.run_experiment(team(), duration=0.02, beam=None)


def loop_result():
    return coopdmp.RealtimeLoop(team(), coopdmp.SceneRobot(beam=False), 1000.0).run(0.005)


def timeline():
    return (coopdmp.Timeline(cooperation=False).push(1, 0.5, 0.7, [0.0, 2.0, 0.0])
            .hold(0, 1.0, 1.5).cooperation(2.0, True).cooperation(3.0, False))


def values(obj):
    """What two equal objects share: their JSON, their arrays, or their schedule."""
    if isinstance(obj, coopdmp.io.SAVEABLE_CLASSES):
        return coopdmp.to_json(obj)
    if isinstance(obj, coopdmp.Timeline):
        return (obj.initial_cooperation, [(a, t0, t1, list(f)) for a, t0, t1, f in obj.pushes],
                obj.holds, obj.switches)
    return {k: (np.asarray(v).tolist() if not isinstance(v, dict) else repr(v))
            for k, v in obj.to_dict().items()}


PICKLABLE = {
    "DiscreteDMP": lambda: fitted(0.0),
    "PeriodicDMP": lambda: coopdmp.PeriodicDMP(2, 8),
    "QuaternionDMP": fitted_quaternion,
    "PoseDMP": fitted_pose,
    "PeriodicQuaternionDMP": fitted_periodic_quaternion,
    "Lwpr": lambda: coopdmp.Lwpr(),
    "Formation": lambda: coopdmp.Formation.from_edges(2, 2, [(0, 1, 0.5, 1.0)]),
    "CooperativeTeam": team,
    "PoseTeam": pose_team,
    "LocalAgent": lambda: team().local_agent(1),
    "Rollout": lambda: fitted(0.0).rollout(n_steps=20),
    "TeamRollout": lambda: team().rollout(n_steps=20),
    "Timeline": timeline,
    "RigidGrasp": lambda: coopdmp.RigidGrasp([[0, 0, 0], [0.5, 0, 0.1]], length_scale=0.3),
    "PointGrasp": lambda: coopdmp.PointGrasp([[0, 0, 0], [0.5, 0, 0], [0.2, 0.4, 0]], [(0, 1), (1, 2)]),
    "SceneRecords": scene_records,
    "LoopResult": loop_result,
    "KernelSelection": lambda: coopdmp.select_n_basis(*smooth_demo(), tolerance=0.05),
}

REFUSED = {
    "BeamScene": lambda: coopdmp.BeamScene(START),
    "SceneRobot": lambda: coopdmp.SceneRobot(),
    "UdpRobot": lambda: coopdmp.UdpRobot(9),
    "RealtimeLoop": lambda: coopdmp.RealtimeLoop(team(), coopdmp.SceneRobot(), 1000.0),
    "SimRobot": None,  # made (and stopped) in its test: it binds a socket and runs a thread
    "AgentLoop": lambda: coopdmp.AgentLoop(team().local_agent(0), rate=1000.0, steps=10, run_tag=1),
}


def public_classes():
    return sorted(
        name for name in coopdmp.__all__
        if inspect.isclass(getattr(coopdmp, name))
        and not issubclass(getattr(coopdmp, name), (BaseException, Warning))
    )


def test_every_public_class_has_a_decision():
    assert set(public_classes()) == set(PICKLABLE) | set(REFUSED)
    assert {c.__name__ for c in UNPICKLABLE} == set(REFUSED)


@pytest.mark.parametrize("name", sorted(PICKLABLE))
def test_copy_deepcopy_and_pickle_round_trip(name):
    obj = PICKLABLE[name]()
    want = values(obj)
    for twin in (copy.copy(obj), copy.deepcopy(obj), pickle.loads(pickle.dumps(obj))):
        assert type(twin) is type(obj) and twin is not obj
        assert values(twin) == want
    if name == "SceneRecords":  # and the optional columns of a run_experiment record
        rec = planned_records()
        back = pickle.loads(pickle.dumps(rec))
        assert back.phase.shape == rec.phase.shape and values(back) == values(rec)


def test_copies_of_records_do_not_share_their_arrays():
    rec = scene_records()
    twin = copy.deepcopy(rec)
    twin.x[0, 0, 0] = 99.0
    assert rec.x[0, 0, 0] != 99.0


def test_a_records_dict_with_a_wrong_shape_is_refused_by_name():
    d = scene_records().to_dict()
    d["x"] = d["x"][:, :1]
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^x: expected shape \[\d+, 2, 3\]"):
        coopdmp.io.restore_records("SceneRecords", d)


@pytest.mark.parametrize("name", sorted(n for n in REFUSED if REFUSED[n] is not None))
def test_live_resources_refuse_copy_and_pickle_saying_what_to_do(name):
    obj = REFUSED[name]()
    for attempt in (copy.copy, copy.deepcopy, pickle.dumps):
        with pytest.raises(TypeError, match=rf"^cannot copy or pickle a {name}: it "):
            attempt(obj)


def test_a_simulated_robot_refuses_too():
    sim = coopdmp.SimRobot(0, duration=1.0)
    try:
        with pytest.raises(TypeError, match="^cannot copy or pickle a SimRobot: it runs"):
            pickle.dumps(sim)
    finally:
        sim.stop()
