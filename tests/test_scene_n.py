"""N >= 3 carriers from Python (rust/src/py/scene/): the plate keyword, (N, 3) inputs, records
with N and the grip graph's edges in their shapes, and bad input named. The statics themselves
are tested in Rust (tests/plate.rs); here the numbers check that the bindings pass the right
values both ways."""

import pickle

import numpy as np
import pytest

import coopdmp
from coopdmp import BeamScene, Timeline

K = 160.0  # Table I stiffness (N/m)
G = 9.81


def triangle(center=(0.0, 0.0, 0.0), side=0.5):
    """The corners of an equilateral triangle lying flat, corner 0 on +y of ``center``."""
    r = side / np.sqrt(3.0)
    a = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
    return np.asarray(center) + np.stack([r * np.cos(a), r * np.sin(a), 0 * a], axis=1)


def test_a_plate_scene_has_n_in_every_shape():
    scene = BeamScene(plate=True)
    assert scene.n_agents == 3 and scene.has_plate and not scene.has_beam
    assert scene.edges == [(0, 1), (0, 2), (1, 2)]
    np.testing.assert_allclose(scene.positions, triangle(), atol=1e-15)
    x = scene.step(scene.positions)
    assert x.shape == (3, 3)
    scene.run(np.repeat(scene.positions[None], 9, axis=0))
    rec = scene.records
    assert len(rec) == 10
    for name in ("x", "v", "xd", "vd", "command", "grip_force"):
        assert getattr(rec, name).shape == (10, 3, 3), name
    assert rec.held.shape == (10, 3) and rec.held.dtype == np.bool_
    assert rec.tensions.shape == (10, 3) and rec.tensions.dtype == np.float64
    np.testing.assert_array_equal(rec.edges, [[0, 1], [0, 2], [1, 2]])
    back = pickle.loads(pickle.dumps(rec))
    np.testing.assert_array_equal(back.tensions, rec.tensions)
    np.testing.assert_array_equal(back.edges, rec.edges)


def test_the_beam_scene_records_its_one_edge_as_the_internal_force():
    start = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
    scene = BeamScene(start)
    scene.run(np.repeat((start * [1.02, 1, 1])[None], 50, axis=0))
    rec = scene.records
    assert rec.tensions.shape == (50, 1)
    np.testing.assert_array_equal(rec.tensions[:, 0], rec.internal_force)
    np.testing.assert_array_equal(rec.edges, [[0, 1]])


def test_a_triangle_held_under_gravity_puts_a_third_of_its_weight_on_each_grip():
    mass = 2.0
    desired = triangle((0.0, 0.0, 0.5))
    sag = np.array([0.0, 0.0, mass * G / (3 * K)])
    scene = BeamScene(desired - sag, plate={"sides": 3, "side": 0.5, "mass": mass}, gravity=True)
    scene.run(np.repeat(desired[None], 300, axis=0))
    f = scene.records.grip_force[-1]
    np.testing.assert_allclose(f, np.tile([0.0, 0.0, -mass * G / 3], (3, 1)), atol=1e-5)
    np.testing.assert_allclose(scene.records.tensions[-1], 0.0, atol=1e-5)


def test_a_pulled_corner_gives_the_tensions_of_the_spring_network():
    # tests/plate.rs derives them: 2 K Delta / (3 sqrt 3) on the pulled corner's edges, minus
    # half that on the opposite one.
    delta = 0.01
    corners = triangle((0.0, 0.0, 0.5))
    desired = corners.copy()
    desired[0, 1] += delta
    scene = BeamScene(corners + [0.0, delta / 3, 0.0], plate=True)
    scene.run(np.repeat(desired[None], 300, axis=0))
    t = 2 * K * delta / (3 * np.sqrt(3))
    np.testing.assert_allclose(scene.records.tensions[-1], [t, t, -t / 2], atol=1e-5)
    assert scene.records.internal_force[-1] == pytest.approx(t, abs=1e-5)


def test_three_arms_hold_the_triangle_with_a_third_of_its_weight_each_and_pull_like_springs():
    # The arms around a plate: each base outboard of its grip, facing the centroid. At rest an
    # arm exerts the force its law commands, so the closed forms of the point carriers hold
    # (tests/plate.rs): m g / 3 per grip under gravity, the spring network's tensions when a
    # corner is pulled.
    mass = 2.0
    desired = triangle((0.0, 0.0, 0.5))
    sag = np.array([0.0, 0.0, mass * G / (3 * K)])
    scene = BeamScene(desired - sag, plate={"sides": 3, "side": 0.5, "mass": mass}, gravity=True, robot="lwr")
    assert scene.n_agents == 3
    scene.run(np.repeat(desired[None], 1500, axis=0))
    rec = scene.records
    assert rec.joint_angles.shape == (1500, 3, 7)
    np.testing.assert_allclose(rec.grip_force[-1], np.tile([0.0, 0.0, -mass * G / 3], (3, 1)), atol=2e-3)
    np.testing.assert_allclose(rec.tensions[-1], 0.0, atol=2e-3)
    delta = 0.01
    corners = triangle((0.0, 0.0, 0.5))
    pulled = corners.copy()
    pulled[0, 1] += delta
    scene = BeamScene(corners + [0.0, delta / 3, 0.0], plate=True, robot="lwr")
    scene.run(np.repeat(pulled[None], 1500, axis=0))
    t = 2 * K * delta / (3 * np.sqrt(3))
    np.testing.assert_allclose(scene.records.tensions[-1], [t, t, -t / 2], atol=1e-4)  # 1.6e-5 N left after 1.5 s


def test_pushes_and_holds_reach_the_third_carrier():
    timeline = Timeline().push(2, 0.0, 0.2, [20.0, 0.0, 0.0]).hold(1, 0.1, 0.3)
    scene = BeamScene(triangle(), timeline, plate=True)
    scene.run(np.repeat(triangle()[None], 400, axis=0))
    rec = scene.records
    assert rec.held[:, 1].sum() == 200 and not rec.held[:, [0, 2]].any()
    assert rec.x[199, 2, 0] > rec.x[0, 2, 0] + 1e-3, "the push moved carrier 2"
    np.testing.assert_array_equal(rec.x[100:300, 1], np.repeat(rec.x[100:101, 1], 200, axis=0))


def test_a_plate_from_vertices_and_grips_and_a_square():
    square = BeamScene(plate={"sides": 4, "side": 0.4, "mass": 1.0})
    assert square.n_agents == 4 and len(square.edges) == 6
    plate = {
        "vertices": [[0.0, 0.0], [0.6, 0.0], [0.6, 0.4], [0.0, 0.4]],
        "grips": [[0.1, 0.1], [0.5, 0.1], [0.3, 0.3]],
        "thickness": 0.02,
        "mass": 3.0,
    }
    scene = BeamScene(plate=plate)
    assert scene.n_agents == 3
    np.testing.assert_allclose(scene.beam_center, [0.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(scene.positions[0], [-0.2, -0.1, 0.0], atol=1e-12)


def test_free_carriers_beyond_two_have_no_object():
    start = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]])
    scene = BeamScene(start)
    assert scene.n_agents == 4 and not scene.has_beam and not scene.has_plate
    scene.step(start)
    assert scene.records.tensions.shape == (1, 6)
    np.testing.assert_array_equal(scene.records.tensions, 0.0)


@pytest.mark.parametrize(
    "make,match",
    [
        (
            lambda: BeamScene(triangle(), beam=None, robot="lwr"),
            "^robot: expected point masses with N != 2 end-effectors and no plate",
        ),
        (
            lambda: BeamScene(plate=True, robot="lwr", arm_bases=[[0, 0, 0], [1, 0, 0]]),
            r"^arm_bases: expected shape \(3, 3\), one base per arm, got \(2, 3\)",
        ),
        (lambda: BeamScene(triangle() * 1.1, plate=True), "^start: expected the plate's grips 0 and 1"),
        (lambda: BeamScene(triangle(), beam=True), "^beam: expected a beam for two end-effectors"),
        (lambda: BeamScene(plate={"mass": -1.0}), "^plate.mass"),
        (lambda: BeamScene(plate={"sides": 2}), "^plate.sides: expected an integer from 3"),
        (lambda: BeamScene(plate={"colour": 1}), "^plate: expected None, True or a dict"),
        (lambda: BeamScene(plate={"vertices": [[0, 0], [1, 0]]}), "^plate.vertices: expected at least 3"),
        (lambda: BeamScene(plate=True, desired_distance=0.5), "^desired_distance: expected None"),
        (lambda: BeamScene(np.zeros((1, 3))), r"^start: expected shape \(N, 3\) with N = 2 to 64, got \(1, 3\)"),
        (
            lambda: BeamScene(plate=True, timeline=Timeline().hold(3, 0.0, 1.0)),
            "^timeline.holds.agent: expected an end-effector index < 3, got 3",
        ),
        (lambda: BeamScene(plate=True).step(np.zeros((2, 3))), r"^desired_x: expected shape \(3, 3\)"),
        (
            lambda: BeamScene(plate=True).run(np.zeros((4, 2, 3))),
            r"^desired_x: expected shape \(T, 3, 3\)",
        ),
    ],
)
def test_bad_n_carrier_input_is_named(make, match):
    with pytest.raises(coopdmp.InvalidArgumentError, match=match):
        make()
