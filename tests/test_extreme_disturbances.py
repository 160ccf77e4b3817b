"""Disturbances beyond reason (issue 8): a push of 1e6 N and a hold longer than the run end in a
clear coopdmp error or a bounded, finite result, never a hang or NaN."""

import time

import numpy as np
import pytest

import coopdmp
from coopdmp import BeamScene, CooperativeTeam, DiscreteDMP, Formation, Timeline

START = np.array([[0.0, 0.0, 0.0], [0.0, 0.5, 0.0]])


def team():
    t = np.linspace(0.0, 2.0, 201)
    dmps = []
    for y0 in (0.0, 0.5):
        d = DiscreteDMP(3, 20)
        d.fit(t, np.stack([0.3 * t, y0 + 0 * t, 0 * t], axis=1))
        dmps.append(d)
    return CooperativeTeam(dmps, Formation.from_positions(START, edges=[(0, 1)]))


def finite_or_coopdmp_error(run):
    t0 = time.perf_counter()
    try:
        rec = run()
    except coopdmp.CoopDmpError as err:
        assert str(err)  # a clear message, not an empty one
        rec = None
    assert time.perf_counter() - t0 < 30.0
    if rec is not None:
        for name in ("x", "v", "xd", "vd", "command", "grip_force", "internal_force"):
            assert np.all(np.isfinite(getattr(rec, name))), name
    return rec


@pytest.mark.parametrize("beam", [None, True])
def test_a_push_of_a_million_newtons_is_an_error_or_bounded(beam):
    timeline = Timeline().push(1, 0.2, 0.4, [1e6, 0.0, 0.0])
    scene = BeamScene(START, timeline, beam=beam)
    rec = finite_or_coopdmp_error(lambda: (scene.run(np.broadcast_to(START, (1000, 2, 3))), scene.records)[1])
    if rec is not None:
        # after the push the impedance pulls the grip back: it ends closer than at the push's end
        assert np.linalg.norm(rec.x[-1, 1] - START[1]) < np.linalg.norm(rec.x[400, 1] - START[1])


def test_a_push_of_a_million_newtons_in_the_closed_loop_is_an_error_or_bounded():
    timeline = Timeline().push(1, 0.2, 0.4, [0.0, 1e6, 0.0])
    finite_or_coopdmp_error(
        lambda: coopdmp.run_experiment(team(), timeline, duration=1.0, beam=None)
    )


def test_a_hold_longer_than_the_run_keeps_the_grip_still_and_ends():
    timeline = Timeline().hold(0, 0.0, 1e6)
    rec = finite_or_coopdmp_error(
        lambda: coopdmp.run_experiment(team(), timeline, duration=1.0, beam=None)
    )
    assert rec is not None
    assert np.all(rec.held[:, 0]) and not np.any(rec.held[:, 1])
    np.testing.assert_array_equal(rec.x[:, 0], np.broadcast_to(rec.x[0, 0], rec.x[:, 0].shape))
