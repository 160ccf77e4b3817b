"""PoseTeam from Python: with the orientation coupling off its positions are a
CooperativeTeam's (same bits), two robots whose goals disagree with the edge's relative
orientation settle at the closed form of docs/pose_coupling.md, the record has the documented
shapes, a saved team continues as the original, and bad input is refused by name."""

import pickle

import numpy as np
import pytest

import coopdmp

T = np.linspace(0.0, 1.0, 101)
MJ = 10 * T**3 - 15 * T**4 + 6 * T**5


def quat_z(angle):
    return np.array([np.cos(angle / 2), 0.0, 0.0, np.sin(angle / 2)])


def demo(offset, turn):
    x = np.column_stack([offset + 0.3 * MJ, 0.2 * MJ, 0.1 * MJ])
    q = np.array([quat_z(turn * s) for s in MJ])
    return x, q


def pose(offset, turn):
    d = coopdmp.PoseDMP(8)
    x, q = demo(offset, turn)
    d.fit(T, x, q)
    return d


def pair_formation():
    return coopdmp.Formation.from_edges(2, 3, [(0, 1, 0.5, 1.0)])


def test_with_the_orientation_coupling_off_positions_are_a_cooperative_teams():
    poses = [pose(0.0, 0.5), pose(0.5, -0.3)]
    dmps = []
    for offset, turn in [(0.0, 0.5), (0.5, -0.3)]:
        d = coopdmp.DiscreteDMP(3, 8)
        d.fit(T, demo(offset, turn)[0])
        dmps.append(d)
    team = coopdmp.CooperativeTeam(dmps, pair_formation(), phase_mode="shared")
    pt = coopdmp.PoseTeam(poses, pair_formation(), orientation_kappa=0.0, length=0.0)
    a = team.rollout(n_steps=300)
    b = pt.rollout(n_steps=300)
    np.testing.assert_array_equal(a.x, b["x"])
    np.testing.assert_array_equal(a.phase[:, :, 0], b["phase"])
    assert np.abs(a.x[-1] - a.x[0]).max() > 0.03
    # Switched on, the orientations feel each other (the goals hold the edge, the starts too,
    # but the two turns differ on the way).
    on = coopdmp.PoseTeam(poses, pair_formation(), orientation_kappa=10.0, length=0.0)
    c = on.rollout(n_steps=300)
    np.testing.assert_array_equal(c["x"], b["x"])
    assert np.abs(c["q"] - b["q"]).max() > 1e-3
    assert c["orientation_error"].max() < b["orientation_error"].max()


def test_two_robots_settle_at_the_closed_form():
    theta, phi, kappa_r = 0.4, 0.3, 10.0
    poses = []
    for p, a in [([0.0, 0.0, 0.0], 0.7), ([0.5, 0.0, 0.0], 0.7 - phi - theta)]:
        d = coopdmp.PoseDMP(8)
        d.reset(p, quat_z(a), p, quat_z(a))
        poses.append(d)
    team = coopdmp.PoseTeam(
        poses, pair_formation(), orientation_kappa=kappa_r, length=1.0, relative=[quat_z(phi)]
    )
    beta = 25.0 / 4
    k = kappa_r / beta
    short = k * theta / (1 + 2 * k)
    want = np.array([quat_z(0.7 - short), quat_z(0.7 - phi - theta + short)])
    (eq,) = team.equilibria()
    assert eq["stability"] == "stable" and not eq["is_desired"]
    np.testing.assert_allclose(eq["orientations"], want, atol=1e-9)
    assert eq["relative_error"] == pytest.approx(theta / (1 + 2 * k), abs=1e-9)
    rec = team.rollout(n_steps=3000)
    np.testing.assert_allclose(rec["q"][-1], want, atol=1e-6)
    assert rec["orientation_error"][-1] == pytest.approx(theta / (1 + 2 * k), abs=1e-6)


def test_the_record_and_the_state_have_the_documented_shapes():
    team = coopdmp.PoseTeam([pose(0.0, 0.5), pose(0.5, -0.3)], pair_formation())
    rec = team.rollout(n_steps=10)
    shapes = {k: v.shape for k, v in rec.items()}
    assert shapes == {
        "t": (11,), "x": (11, 2, 3), "v": (11, 2, 3), "q": (11, 2, 4), "omega": (11, 2, 3),
        "phase": (11, 2), "coupling": (11, 2, 3), "orientation_coupling": (11, 2, 3),
        "formation_error": (11,), "orientation_error": (11,),
    }
    x, q = team.step()
    assert x.shape == (2, 3) and q.shape == (2, 4)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
    assert team.relative_orientations.shape == (1, 4)
    assert team.orientation_kappa == 10.0 and team.length == 0.1
    team.set_orientation_coupling(length=0.5)
    assert team.orientation_kappa == 10.0 and team.length == 0.5
    assert team.angular_velocities.shape == (2, 3) and team.phases.shape == (2,)


def test_a_pickled_team_continues_as_the_original():
    team = coopdmp.PoseTeam([pose(0.0, 0.5), pose(0.5, -0.3)], pair_formation())
    team.rollout(n_steps=50)
    twin = pickle.loads(pickle.dumps(team))
    a, b = team.rollout(n_steps=100), twin.rollout(n_steps=100)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])


def test_bad_input_is_refused_by_name():
    poses = [pose(0.0, 0.5), pose(0.5, -0.3)]
    f = pair_formation()
    bad = coopdmp.InvalidArgumentError
    with pytest.raises(bad, match=r"^orientation_kappa: "):
        coopdmp.PoseTeam(poses, f, orientation_kappa=-1.0)
    with pytest.raises(bad, match=r"^length: "):
        coopdmp.PoseTeam(poses, f, length=float("nan"))
    with pytest.raises(bad, match=r"^relative\[0\]: expected a unit quaternion"):
        coopdmp.PoseTeam(poses, f, relative=[[1.1, 0.0, 0.0, 0.0]])
    with pytest.raises(bad, match=r"^relative\[0\]\[1\]: expected a finite value"):
        coopdmp.PoseTeam(poses, f, relative=[[1.0, float("nan"), 0.0, 0.0]])
    with pytest.raises(bad, match=r"^relative: expected shape \(1, 4\)"):
        coopdmp.PoseTeam(poses, f, relative=[[1.0, 0.0, 0.0]])
    with pytest.raises(bad, match=r"^poses: expected one PoseDMP per agent"):
        coopdmp.PoseTeam(poses[:1], f)
    with pytest.raises(bad, match=r"^poses\[1\]: expected a PoseDMP"):
        coopdmp.PoseTeam([poses[0], coopdmp.DiscreteDMP(3, 8)], f)
    with pytest.raises(bad, match=r"^formation: expected a formation in 3 dimensions"):
        coopdmp.PoseTeam(poses, coopdmp.Formation.from_edges(2, 2, [(0, 1, 0.5, 1.0)]))
    team = coopdmp.PoseTeam(poses, f)
    with pytest.raises(bad, match=r"^dt: "):
        team.step(0.0)
    with pytest.raises(bad, match=r"^orientations: expected shape \(2, 4\)"):
        team.reset(np.ones((3, 4)))
    with pytest.raises(bad, match=r"^starts\[1\]: expected a unit quaternion"):
        team.equilibria([[1.0, 0.0, 0.0, 0.0], [0.5, 0.0, 0.0, 0.0]])


def test_relative_positions_pull_across_the_edge_to_the_closed_form():
    # Two robots at rest at goals that miss the grasp p = (-0.5, 0, 0) (robot 0 half a metre
    # along -x of robot 1's frame, both turned by 0.6 rad about z) by m: the displacement
    # coupling leaves m / (1 + 2 k delta), k = kappa / beta, in every direction
    # (docs/pose_coupling.md); the distance coupling only along the edge.
    turn = quat_z(0.6)
    o = np.array([-0.5 * np.cos(0.6), -0.5 * np.sin(0.6), 0.0])
    miss = np.array([0.02, 0.03, -0.01])
    goals = [o + miss, np.zeros(3)]
    poses = []
    for g in goals:
        d = coopdmp.PoseDMP(8)
        d.reset(g, turn, g, turn)
        poses.append(d)
    team = coopdmp.PoseTeam(poses, pair_formation(), relative_positions=[[-0.5, 0.0, 0.0]])
    np.testing.assert_allclose(team.relative_positions, [[-0.5, 0.0, 0.0]])
    x = team.rollout(n_steps=6000)["x"][-1]
    k = 10.0 / (25.0 / 4)
    np.testing.assert_allclose(x[0] - x[1] - o, miss / (1 + 2 * k), atol=1e-9)
    # "goals" takes the goals' geometry, None the distance coupling again.
    team.set_relative_positions("goals")
    c, s = np.cos(0.6), np.sin(0.6)
    in_frame = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]]) @ (o + miss)  # R(G_1)^T (g_0 - g_1)
    np.testing.assert_allclose(team.relative_positions, [in_frame], atol=1e-12)
    team.set_relative_positions(None)
    assert team.relative_positions is None
    again = pickle.loads(pickle.dumps(coopdmp.PoseTeam(poses, pair_formation(),
                                                       relative_positions="goals")))
    np.testing.assert_allclose(again.relative_positions, [in_frame], atol=1e-12)
    for bad, name in [([[1.0, 2.0]], "relative_positions"), ("grasp", "relative_positions"),
                      ([[np.nan, 0, 0]], "relative_positions")]:
        with pytest.raises(coopdmp.InvalidArgumentError, match=name):
            coopdmp.PoseTeam(poses, pair_formation(), relative_positions=bad)
