"""3-D replay: the .rrd files that coopdmp.replay writes open with rerun's own reader and hold the
entities, lengths and times of the runs they were made from."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
import rerun.chunk as chunk

import coopdmp
from coopdmp import BeamScene, CooperativeTeam, DiscreteDMP, Formation, Timeline
from coopdmp.replay import FORCE_SCALE, check_rrd, view_command, write_rrd


def line_dmp(start, goal, duration=1.0):
    t = np.linspace(0, duration, 201)
    u = (t / duration)[:, None]
    blend = 10 * u**3 - 15 * u**4 + 6 * u**5
    dmp = DiscreteDMP(2, 20)
    dmp.fit(t, np.asarray(start) + (np.asarray(goal) - np.asarray(start)) * blend)
    return dmp


def pair_team():
    goals = np.array([[0.6, 0.0], [0.6, 0.5]])
    dmps = [line_dmp([0, 0], goals[0]), line_dmp([0, 0.5], goals[1])]
    return CooperativeTeam(dmps, Formation.from_positions(goals, edges=[(0, 1)]))


@pytest.fixture(scope="module")
def scene_records():
    timeline = Timeline(cooperation=True).push(1, 0.3, 0.6, [0.0, 8.0, 0.0])
    return coopdmp.run_experiment(pair_team(), timeline, duration=1.0)


def chunks(path):
    out = {}
    for c in chunk.RrdReader(path).store().stream():
        out.setdefault(c.entity_path, []).append(c)
    return out


def column(chunk_list, name):
    """The values of one column over an entity's chunks (a static chunk may lack it)."""
    values = []
    for c in chunk_list:
        batch = c.to_record_batch()
        if name in batch.schema.names:
            values.extend(batch.column(batch.schema.names.index(name)).to_pylist())
    return values


def seconds(values):
    """Rerun's duration timeline values (datetime.timedelta or ns integers) in s."""
    return np.array([v.total_seconds() if hasattr(v, "total_seconds") else v * 1e-9 for v in values])


def test_a_scene_run_holds_every_entity_with_its_rows_and_times(tmp_path, scene_records):
    r = scene_records
    path = write_rrd({"cooperation on": r}, tmp_path / "scene.rrd")
    found = chunks(path)
    root = "/cooperation_on"
    for entity in ("grips", "desired", "beam", "grip_force", "internal_force", "formation_error",
                   "plan/0", "plan/1", "path/0", "path/1", "held/0", "held/1", "phase/0/0",
                   "phase/1/1", "coupling/0", "coupling/1"):
        assert f"{root}/{entity}" in found, entity
    # Times: the records' own, as durations (ns).
    t_ns = column(found[f"{root}/internal_force"], "t")
    assert len(t_ns) == len(r)
    np.testing.assert_allclose(seconds(t_ns), r.t, atol=1e-6)
    # Values: the internal force series is the records' column, two grips per time.
    scalars = column(found[f"{root}/internal_force"], "Scalars:scalars")
    np.testing.assert_allclose(np.array(scalars).ravel(), r.internal_force)
    grips = column(found[f"{root}/grips"], "Points3D:positions")
    assert len(grips) == len(r) and all(len(p) == 2 for p in grips)
    np.testing.assert_allclose(np.array(grips), r.x, rtol=1e-6, atol=1e-6)
    arrows = column(found[f"{root}/grip_force"], "Arrows3D:vectors")
    np.testing.assert_allclose(np.array(arrows), FORCE_SCALE * r.grip_force, rtol=1e-5, atol=1e-6)
    assert check_rrd(path) == sorted(found)


def test_team_rollout_with_formation_error_per_edge(tmp_path):
    team = pair_team()
    roll = team.rollout(dt=1e-3, duration=0.8)
    formation = Formation.from_positions([[0.6, 0.0], [0.6, 0.5]], edges=[(0, 1)])
    path = write_rrd(roll, tmp_path / "team.rrd", formation=formation)
    found = chunks(path)
    assert {"/run/agents", "/run/path/0", "/run/path/1", "/run/phase/0/0",
            "/run/coupling/1", "/run/formation_error/0-1"} <= set(found)
    err = np.array(column(found["/run/formation_error/0-1"], "Scalars:scalars")).ravel()
    np.testing.assert_allclose(err, np.linalg.norm(roll.x[:, 0] - roll.x[:, 1], axis=-1) - 0.5)
    # 2-D positions drawn in 3-D with z = 0.
    agents = np.array(column(found["/run/agents"], "Points3D:positions"))
    assert agents.shape == (len(roll), 2, 3) and np.all(agents[..., 2] == 0.0)


def test_dmp_rollout(tmp_path):
    roll = line_dmp([0, 0], [1, 1]).rollout(dt=1e-3)
    found = chunks(write_rrd({"dmp": roll}, tmp_path / "dmp.rrd"))
    assert {"/dmp/position", "/dmp/path", "/dmp/x/0", "/dmp/x/1", "/dmp/phase"} <= set(found)
    assert len(column(found["/dmp/x/1"], "Scalars:scalars")) == len(roll)


def test_bad_input_is_refused(tmp_path, scene_records):
    with pytest.raises(coopdmp.InvalidArgumentError, match="runs: expected SceneRecords"):
        write_rrd([scene_records], tmp_path / "x.rrd")
    with pytest.raises(coopdmp.InvalidArgumentError, match="runs: expected SceneRecords"):
        write_rrd({}, tmp_path / "x.rrd")
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"runs\['a'\]: expected SceneRecords"):
        write_rrd({"a": np.zeros(3)}, tmp_path / "x.rrd")
    roll = pair_team().rollout(dt=1e-3, duration=0.1)
    three = Formation.from_positions([[0, 0], [1, 0], [0, 1]])
    with pytest.raises(coopdmp.InvalidArgumentError, match="formation: expected 2 agents"):
        write_rrd(roll, tmp_path / "x.rrd", formation=three)
    bad = tmp_path / "not.rrd"
    bad.write_bytes(b"garbage" * 10)
    with pytest.raises(coopdmp.ConfigError, match="expected a Rerun recording"):
        check_rrd(bad)
    with pytest.raises(coopdmp.InvalidArgumentError, match="FILE: expected an existing .rrd"):
        check_rrd(tmp_path / "missing.rrd")


def test_view_command_picks_the_web_viewer_without_a_display(monkeypatch, tmp_path):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert view_command(tmp_path / "a.rrd")[-2:] == ["--web-viewer", str(tmp_path / "a.rrd")]
    monkeypatch.setenv("DISPLAY", ":0")
    assert "--web-viewer" not in view_command(tmp_path / "a.rrd")


def test_a_plate_run_draws_the_outline_through_every_grip_and_a_tension_per_edge(tmp_path):
    """Regression: a plate's replay drew only the strip between grips 0 and 1 and two force
    arrows per time."""
    scene = BeamScene(plate=True)
    x0 = scene.positions
    pulled = x0.copy()
    pulled[0] += [0.0, 0.01, 0.0]  # corner 0 pulled out: every edge carries a tension
    scene.run(np.repeat(pulled[None], 60, axis=0))
    r = scene.records
    path = write_rrd({"plate": r}, tmp_path / "plate.rrd")
    found = chunks(path)
    assert "/plate/plate" in found and "/plate/beam" not in found
    strips = column(found["/plate/plate"], "LineStrips3D:strips")
    assert len(strips) == len(r)
    # Each time's strip is the closed outline 0-1-2-0 through the grips.
    np.testing.assert_allclose(np.array(strips[-1][0]), r.x[-1][[0, 1, 2, 0]], rtol=1e-6, atol=1e-6)
    arrows = column(found["/plate/grip_force"], "Arrows3D:vectors")
    assert len(arrows) == len(r) and all(len(a) == 3 for a in arrows)
    for e, (i, j) in enumerate(r.edges):
        values = np.array(column(found[f"/plate/tension/{i}-{j}"], "Scalars:scalars")).ravel()
        np.testing.assert_allclose(values, r.tensions[:, e])
    assert np.abs(r.tensions[-1]).min() > 0.0


def test_the_arms_are_drawn_link_by_link_from_their_recorded_joints(tmp_path):
    # Three arms around a plate: each arm a strip per time from its base through its joints to
    # its grip, the forward kinematics of the recorded joint angles (its last point the grip).
    scene = BeamScene(plate=True, robot="lwr")
    x0 = scene.positions
    scene.run(np.repeat((x0 + [0.02, 0.0, 0.03])[None], 80, axis=0))
    r = scene.records
    points = r.arm_points()
    assert points.shape == (80, 3, 9, 3) and r.arm_bases.shape == (3, 7)
    np.testing.assert_allclose(points[:, :, -1], r.x, atol=1e-9)
    np.testing.assert_allclose(points[:, :, 0], np.broadcast_to(r.arm_bases[:, :3], (80, 3, 3)))
    path = write_rrd({"arms": r}, tmp_path / "arms.rrd")
    found = chunks(path)
    for a in range(3):
        strips = column(found[f"/arms/arms/{a}"], "LineStrips3D:strips")
        assert len(strips) == len(r)
        np.testing.assert_allclose(np.array(strips[-1][0]), points[-1, a], rtol=1e-6, atol=1e-6)
    # Point masses have no arms to draw; the bases survive a round trip through a dict.
    assert BeamScene(plate=True).records.arm_points() is None
    back = pickle.loads(pickle.dumps(r))
    np.testing.assert_array_equal(back.arm_bases, r.arm_bases)
    np.testing.assert_array_equal(back.arm_points(), points)
    # Bases that cannot place an arm are refused when records are rebuilt, by name.
    bad = dict(r.to_dict(), arm_bases=r.arm_bases.copy())
    bad["arm_bases"][1, 3:] = 0.0
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^arm_bases\[1\]: expected a position and a unit"):
        coopdmp.SceneRecords._from_dict(bad)
    bad["arm_bases"] = r.arm_bases.copy()
    bad["arm_bases"][0, 0] = np.nan
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^arm_bases\[0\]"):
        coopdmp.SceneRecords._from_dict(bad)
