"""Rigid grips from Python (``BeamScene(grip="rigid")``, ``step_pose``): the closed forms of
tests/rigid_grip.rs seen through the bindings (so the values pass both ways in the right order:
quaternions (w, x, y, z), moments per grip), the record fields, their round trip, and bad input."""

import copy
import pickle

import numpy as np
import pytest

from coopdmp import BeamScene, InvalidArgumentError, Timeline

K = 160.0  # Table I stiffness (N/m)
K_R = 1.6  # default rotational stiffness (N m/rad)
START = np.array([[-0.25, 0.0, 0.0], [0.25, 0.0, 0.0]])


def about_x(angle):
    """(w, x, y, z) of a turn by ``angle`` rad about x."""
    return np.array([np.cos(angle / 2), np.sin(angle / 2), 0.0, 0.0])


def test_opposed_orientations_twist_the_beam_with_k_r_sin_delta():
    scene = BeamScene(START, grip="rigid")
    assert scene.grip == "rigid"
    delta = 0.3
    q = np.array([about_x(delta), about_x(-delta)])
    for _ in range(8000):
        scene.step_pose(START, q)
    rec = scene.records
    expected = K_R * np.sin(delta)
    # The object holds carrier 0 back against its spring about x, carrier 1 the other way.
    np.testing.assert_allclose(rec.grip_moment[-1, :, 0], [-expected, expected], rtol=1e-6)
    assert rec.internal_moment[-1] == pytest.approx(expected, rel=1e-6)
    assert rec.internal_force_norm[-1] < 1e-8
    # Both carriers and the beam stay unturned; the desired ones are what was given.
    np.testing.assert_allclose(scene.orientations, [[1, 0, 0, 0]] * 2, atol=1e-9)
    np.testing.assert_allclose(scene.object_orientation, [1, 0, 0, 0], atol=1e-9)
    np.testing.assert_allclose(rec.orientation_desired[-1], q, atol=1e-15)
    # The internal wrench is the twist alone: moments +-K_R sin(delta) about x, no force.
    np.testing.assert_allclose(
        rec.internal_wrench[-1], [[0, 0, 0, -expected, 0, 0], [0, 0, 0, expected, 0, 0]], atol=1e-6
    )


def qmul(a, b):
    """Hamilton product of (w, x, y, z) quaternions, row by row."""
    w1, x1, y1, z1 = np.moveaxis(a, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ],
        axis=-1,
    )


def test_arms_twisting_their_rigid_grips_hold_the_beam_with_k_r_sin_delta():
    # The 7-DoF arms on fixed joints: each grip turned by +-delta about the beam axis from where
    # its rest posture holds it. At rest an arm exerts its commanded wrench, so the twist is
    # K_R sin(delta), less the fixed joint's static give (0.8 mrad, tests/rigid_arms.rs).
    scene = BeamScene(START, grip="rigid", robot="lwr")
    q0 = scene.orientations
    delta = 0.3
    q = qmul(np.array([about_x(delta), about_x(-delta)]), q0)
    for _ in range(3000):
        scene.step_pose(START, q)
    rec = scene.records
    expected = K_R * np.sin(delta)
    np.testing.assert_allclose(rec.grip_moment[-1, :, 0], [-expected, expected], rtol=2e-3)
    assert rec.internal_moment[-1] == pytest.approx(expected, rel=2e-3)
    assert rec.internal_force_norm[-1] < 1e-6
    assert rec.joint_angles.shape == (3000, 2, 7)


def test_an_arm_posture_with_the_flange_down_holds_the_grip_from_above():
    # (0, 15, 0, 105, 0, 60, 0) deg: the joints about y add to 180 deg, so the flange's axis
    # (the last link's z) points straight down, and the last joint turns it about the vertical.
    posture = np.deg2rad([0.0, 15.0, 0.0, 105.0, 0.0, 60.0, 0.0])
    scene = BeamScene(START, robot="lwr", grip="rigid", arm_posture=posture)
    np.testing.assert_allclose(scene.positions, START, atol=1e-12)
    for w, x, y, z in scene.orientations:
        flange = [2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)]
        np.testing.assert_allclose(flange, [0, 0, -1], atol=1e-9)


def test_squeezed_rigid_grips_compress_with_k_delta_over_two():
    scene = BeamScene(START, grip="rigid")
    delta = 0.02
    inward = START + np.array([[delta / 2, 0, 0], [-delta / 2, 0, 0]])
    for _ in range(8000):
        scene.step(inward)
    rec = scene.records
    assert rec.internal_force[-1] == pytest.approx(-K * delta / 2, rel=1e-5)
    assert rec.internal_force_norm[-1] == pytest.approx(K * delta / 2, rel=1e-5)
    assert rec.internal_moment[-1] < 1e-8


def test_records_of_rigid_grips_have_their_shapes_and_survive_a_round_trip():
    scene = BeamScene(START, grip="rigid", rotation={"stiffness": 3.0, "damping": 2.0})
    q = np.array([about_x(0.1), about_x(0.0)])
    omega = np.array([[0.5, 0, 0], [0, 0, 0]])
    for _ in range(20):
        scene.step_pose(START, q, desired_omega=omega)
    rec = scene.records
    shapes = {
        "orientation": (20, 2, 4),
        "orientation_desired": (20, 2, 4),
        "angular_velocity": (20, 2, 3),
        "torque": (20, 2, 3),
        "grip_moment": (20, 2, 3),
        "internal_wrench": (20, 2, 6),
        "internal_force_norm": (20,),
        "internal_moment": (20,),
    }
    for name, shape in shapes.items():
        arr = getattr(rec, name)
        assert arr.shape == shape and arr.dtype == np.float64, name
    # Orientations are unit (w, x, y, z); the first step starts at rest at the identity, where
    # the torque is the spring's and the desired rate's damping, about x: K_R sin(0.1) + D_R w_d.
    np.testing.assert_allclose(np.linalg.norm(rec.orientation, axis=2), 1.0, atol=1e-12)
    assert rec.torque[0, 0, 0] == pytest.approx(3.0 * np.sin(0.1) + 2.0 * 0.5, rel=1e-12)
    assert rec.torque[0, 1, 0] == 0.0
    assert scene.angular_velocities.shape == (2, 3)
    d = rec.to_dict()
    assert set(shapes) <= set(d)
    for again in (pickle.loads(pickle.dumps(rec)), copy.deepcopy(rec)):
        for name in shapes:
            np.testing.assert_array_equal(getattr(again, name), getattr(rec, name))
    # Spherical grips record none of them.
    plain = BeamScene(START)
    plain.step(START)
    assert plain.grip == "spherical"
    assert all(getattr(plain.records, name) is None for name in shapes)
    assert not set(shapes) & set(plain.records.to_dict())


def test_an_off_centre_load_sits_where_its_centre_of_mass_is():
    scene = BeamScene(START, grip="rigid", beam={"center_of_mass": 0.1}, gravity=True)
    np.testing.assert_allclose(scene.beam_center, [0.1, 0.0, 0.0], atol=1e-15)
    for _ in range(3000):
        scene.step(START)
    f = scene.records.grip_force[-1]
    # The grip nearer the load carries more of its 9.81 N, and together they carry all of it.
    assert f[1, 2] < f[0, 2] < 0
    assert f[:, 2].sum() == pytest.approx(-9.81, rel=1e-3)


def test_bad_input_is_refused_by_name():
    with pytest.raises(InvalidArgumentError, match="grip"):
        BeamScene(START, grip="welded")
    with pytest.raises(InvalidArgumentError, match="rotation.stiffness"):
        BeamScene(START, grip="rigid", rotation={"stiffness": -1.0})
    with pytest.raises(InvalidArgumentError, match="rotation"):
        BeamScene(START, grip="rigid", rotation={"spring": 1.0})
    with pytest.raises(InvalidArgumentError, match="beam.center_of_mass"):
        BeamScene(START, beam={"center_of_mass": 0.3})
    with pytest.raises(InvalidArgumentError, match="timeline"):
        BeamScene(START, grip="rigid", timeline=Timeline().hold(0, 0.1, 0.2))
    with pytest.raises(InvalidArgumentError):
        BeamScene(START, grip="rigid", beam=None)
    with pytest.raises(InvalidArgumentError, match="grip"):
        BeamScene(START, grip="rigid", robot="lwr", beam=None)
    with pytest.raises(InvalidArgumentError, match="arm_posture"):
        BeamScene(START, arm_posture=np.zeros(7))
    with pytest.raises(InvalidArgumentError, match=r"arm_posture.*\(7,\)"):
        BeamScene(START, robot="lwr", arm_posture=np.zeros(6))
    with pytest.raises(InvalidArgumentError, match="arm_posture"):
        BeamScene(START, robot="lwr", arm_posture=[0, 0.2, 0, np.nan, 0, 0, 0])
    with pytest.raises(InvalidArgumentError, match=r"arm.rest_posture\[1\]"):
        BeamScene(START, robot="lwr", arm_posture=[0, 2.2, 0, 1.8, 0, 0.5, 0])
    scene = BeamScene(START, grip="rigid")
    ident = np.array([[1.0, 0, 0, 0]] * 2)
    with pytest.raises(InvalidArgumentError, match="desired_q"):
        scene.step_pose(START, ident[:1])
    with pytest.raises(InvalidArgumentError, match=r"desired_q\[1\]"):
        scene.step_pose(START, np.array([[1.0, 0, 0, 0], [1.5, 0, 0, 0]]))
    with pytest.raises(InvalidArgumentError, match="desired_omega"):
        scene.step_pose(START, ident, desired_omega=np.full((2, 3), np.nan))
    assert scene.steps == 0
    # Within the tolerance a quaternion is normalised.
    scene.step_pose(START, ident * (1 + 1e-4))
    np.testing.assert_allclose(scene.records.orientation_desired[0], ident, atol=1e-15)
    with pytest.raises(InvalidArgumentError, match="desired_q"):
        BeamScene(START).step_pose(START, ident)
