"""Arms from URDF files through the Python API: ``robot=`` a path, the tool link, the rest
posture and the rotor inertia per joint, the records and the replay of a J-joint arm, and clear
errors. The physics of URDF arms is tested in Rust (tests/urdf.rs); here, what the bindings add."""

import math
import pathlib
import pickle

import numpy as np
import pytest

import coopdmp
from coopdmp import BeamScene

SIX = pathlib.Path(coopdmp.__file__).parent / "data" / "six.urdf"
SIX_POSTURE = [0.0, 0.9, 1.3, -0.6, math.pi / 2, 0.0]
SIX_ARMATURE = [0.05, 0.05, 0.05, 0.01, 0.01, 0.01]


def test_the_shipped_files_are_in_the_package():
    assert coopdmp.LWR_URDF.is_file() and coopdmp.LWR_URDF.name == "lwr.urdf"
    assert SIX.is_file()


def test_the_lwr_urdf_runs_the_same_scene_as_the_built_in_arm():
    kwargs = dict(gravity=True, beam=True)
    built_in = BeamScene(robot="lwr", **kwargs)
    loaded = BeamScene(robot=coopdmp.LWR_URDF, **kwargs)
    desired = built_in.positions + [0.02, 0.0, 0.0]
    for _ in range(200):
        built_in.step(desired)
        loaded.step(desired)
    a, b = built_in.records, loaded.records
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.grip_force, b.grip_force)
    np.testing.assert_array_equal(a.joint_angles, b.joint_angles)


def test_a_six_joint_arm_from_urdf_records_six_joints_and_replays():
    scene = BeamScene(
        robot=str(SIX), arm_posture=SIX_POSTURE, arm_armature=SIX_ARMATURE, gravity=True
    )
    start = scene.positions
    for _ in range(50):
        scene.step(start)
    r = scene.records
    assert r.joint_angles.shape == (50, 2, 6) and r.joint_limits.shape == (6, 2)
    np.testing.assert_allclose(r.joint_limits[1], [-2.6, 1.4])
    np.testing.assert_allclose(r.joint_angles[0, 0], SIX_POSTURE, atol=1e-9)
    points = r.arm_points()
    assert points.shape == (50, 2, 8, 3)
    np.testing.assert_allclose(points[:, :, -1], r.x, atol=1e-9)
    back = pickle.loads(pickle.dumps(r))
    np.testing.assert_array_equal(back.arm_points(), points)
    assert back.joint_angles.shape == (50, 2, 6)


def test_bad_urdf_arguments_are_refused_by_name(tmp_path):
    with pytest.raises(coopdmp.CoopDmpError, match="^robot"):
        BeamScene(robot="ur5")
    with pytest.raises(coopdmp.CoopDmpError, match="missing.urdf"):
        BeamScene(robot=tmp_path / "missing.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='m' type='prismatic'>"
                   "<parent link='a'/><child link='b'/></joint><link name='b'/></robot>")
    with pytest.raises(coopdmp.CoopDmpError, match="joint 'm' type='prismatic'"):
        BeamScene(robot=bad)
    with pytest.raises(coopdmp.CoopDmpError, match="^arm_posture"):
        BeamScene(robot=SIX, arm_posture=[0.0] * 7)
    with pytest.raises(coopdmp.CoopDmpError, match="^arm_tip"):
        BeamScene(robot="lwr", arm_tip="tool0")
    with pytest.raises(coopdmp.CoopDmpError, match="^tip"):
        BeamScene(robot=SIX, arm_tip="nowhere")
    with pytest.raises(coopdmp.CoopDmpError, match=r"^arm_armature\[0\]"):
        BeamScene(robot=SIX, arm_posture=SIX_POSTURE, arm_armature=[-1.0] * 6)
    # Too light for the damping at 1 kHz without rotor inertia: refused, the remedy named.
    with pytest.raises(coopdmp.CoopDmpError, match="^arm.armature"):
        BeamScene(robot=SIX, arm_posture=SIX_POSTURE)


def test_read_urdf_and_coopdmp_arm_show_what_the_scene_builds(capsys):
    from coopdmp.cli import main

    model = coopdmp.read_urdf(SIX)
    assert [j["name"] for j in model["joints"]][3:] == ["wrist_1", "wrist_2", "wrist_3"]
    assert model["links"][2]["mass"] == pytest.approx(2.5)  # the forearm and its camera
    assert model["joints"][1]["lower"] == -2.6 and model["joints"][1]["upper"] == 1.4
    assert model["tool"][:3] == pytest.approx([0.0, 0.0, 0.08])
    lwr = coopdmp.read_urdf(coopdmp.LWR_URDF)
    assert sum(link["mass"] for link in lwr["links"]) == pytest.approx(16.0)
    assert main(["arm", str(SIX)]) == 0
    out = capsys.readouterr().out
    assert "six: 6 revolute joints" in out and "wrist_3" in out and "-149.0 .. 80.2" in out
    assert main(["arm", str(SIX), "--tip", "nowhere"]) == 2
    assert "tip" in capsys.readouterr().err
    with pytest.raises(coopdmp.CoopDmpError, match="^path"):
        coopdmp.read_urdf(3)


def test_records_saved_before_urdf_arms_still_load():
    # Older records kept (7,) symmetric limits and no arm model: read as (7, 2) and the built-in
    # arm, so their replay still places every link.
    scene = BeamScene(robot="lwr")
    for _ in range(3):
        scene.step(scene.positions)
    d = dict(scene.records.to_dict())
    old = dict(d, joint_limits=d["joint_limits"][:, 1].copy())
    del old["arm_model"]
    back = coopdmp.SceneRecords._from_dict(old)
    np.testing.assert_array_equal(back.joint_limits, d["joint_limits"])
    np.testing.assert_array_equal(back.arm_points(), scene.records.arm_points())
    # A six-joint record without its model cannot be replayed: refused, named.
    six = BeamScene(robot=SIX, arm_posture=SIX_POSTURE, arm_armature=SIX_ARMATURE)
    six.step(six.positions)
    d6 = dict(six.records.to_dict())
    del d6["arm_model"]
    with pytest.raises(coopdmp.CoopDmpError, match="arm_model"):
        coopdmp.SceneRecords._from_dict(d6)
