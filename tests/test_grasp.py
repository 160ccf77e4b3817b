"""The grasp split from Python: shapes, the statics it must reproduce, and named refusals. The
numerics are tested in Rust (tests/grasp.rs); here the conversion and the contract."""

import numpy as np
import pytest

import coopdmp

H = 0.5 * np.sqrt(3) / 2
TRIANGLE = np.array([[0.0, 0.0, 0.8], [0.5, 0.0, 0.8], [0.25, H, 0.8]])


def test_a_triangle_held_still_and_squeezed_gives_its_tensions():
    grasp = coopdmp.PointGrasp(TRIANGLE)
    assert grasp.edges == [(0, 1), (0, 2), (1, 2)]
    assert grasp.internal_dim == 3 and grasp.tensions_unique and grasp.tensions_span
    # Each grip carries m g / 3 of a 2 kg plate, and the object pulls every grip toward the
    # centre by 1 N: tension 1/sqrt(3) N per edge.
    centre = TRIANGLE.mean(axis=0)
    inward = (centre - TRIANGLE) / np.linalg.norm(centre - TRIANGLE, axis=1, keepdims=True)
    weight = np.array([0.0, 0.0, -2.0 * 9.81 / 3])
    out = grasp.split(inward + weight)
    np.testing.assert_allclose(out["tensions"], 1 / np.sqrt(3), atol=1e-12)
    np.testing.assert_allclose(out["motion"], np.tile(weight, (3, 1)), atol=1e-12)
    np.testing.assert_allclose(out["internal"] + out["motion"], inward + weight, atol=1e-14)
    assert out["residual"].shape == (3, 3) and np.abs(out["residual"]).max() < 1e-12


def test_rigid_pair_modes_and_the_scenes_axial_force():
    p = np.array([[-0.5, 0.0, 1.0], [0.5, 0.0, 1.0]])
    grasp = coopdmp.RigidGrasp(p)
    assert grasp.length_scale == 0.5 and grasp.internal_dim == 6
    np.testing.assert_array_equal(grasp.centroid, [0.0, 0.0, 1.0])
    assert grasp.grasp_matrix().shape == (6, 12)
    w = np.array([[1.0, 0.2, -3.0, 0.3, 0.1, 0.0], [-0.6, -0.2, -3.0, -0.3, 0.1, 0.0]])
    modes = grasp.pair_internal(w)
    assert modes["axial_force"] == pytest.approx((1.0 + 0.6) / 2, abs=1e-14)
    assert modes["twist"] == pytest.approx(0.3, abs=1e-14)
    motion, internal = grasp.split(w)
    np.testing.assert_allclose(motion + internal, w, atol=1e-14)
    np.testing.assert_allclose(grasp.net_wrench(internal), 0.0, atol=1e-13)
    np.testing.assert_allclose(grasp.net_wrench(w), grasp.grasp_matrix() @ w.ravel(), atol=1e-14)


def test_bad_input_is_refused_by_name():
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^points: expected shape \(T, 3\)"):
        coopdmp.RigidGrasp(np.zeros((3, 2)))
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^points\[0\], points\[1\]: expected distinct"):
        coopdmp.PointGrasp([[0, 0, 0], [0, 0, 0]])
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^points\[1\]\[2\]: expected a finite value"):
        coopdmp.PointGrasp([[0, 0, 0], [1, 0, np.nan]])
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^length_scale: "):
        coopdmp.RigidGrasp(TRIANGLE, length_scale=-1.0)
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^edges\[0\]: "):
        coopdmp.PointGrasp(TRIANGLE, [(0, 3)])
    grasp = coopdmp.RigidGrasp(TRIANGLE)
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^wrenches: expected shape \(3, 6\)"):
        grasp.split(np.zeros((2, 6)))
    with pytest.raises(coopdmp.InvalidArgumentError, match="two grips"):
        grasp.pair_internal(np.zeros((3, 6)))
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^forces\[2\]\[0\]: expected a finite"):
        coopdmp.PointGrasp(TRIANGLE).split([[0, 0, 0], [0, 0, 0], [np.inf, 0, 0]])
