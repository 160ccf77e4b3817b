"""Python API of formations and equilibria: the numbers are checked in Rust (tests/formation.rs,
tests/rigidity.rs, tests/equilibria.rs); here the boundary: shapes, dtypes, errors, warnings and
the paper's two-agent equilibria seen from Python."""

import warnings

import numpy as np
import pytest

from coopdmp import _core
from coopdmp._core import Formation, equilibria, henneberg_edges

InvalidArgumentError = _core.InvalidArgumentError
RigidityError = _core.RigidityError
CoopDmpError = _core.CoopDmpError

TRIANGLE = np.array([[0.0, 0.0], [1.0, 0.0], [0.3, 0.8]])
SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def test_from_edges_stores_edges_with_i_below_j_and_lists_neighbours():
    f = Formation.from_edges(3, 2, [(1, 0, 1.0, 2.0), (1, 2, 1.5, 1.0)])
    assert (f.n_agents, f.n_dims) == (3, 2)
    assert f.edges == [(0, 1, 1.0, 2.0), (1, 2, 1.5, 1.0)]
    assert f.neighbours(1) == [0, 2]
    assert "n_edges=2" in repr(f)


@pytest.mark.parametrize(
    "edges, message",
    [
        ([(0, 3, 1.0, 1.0)], "edges[0]: expected agent indices in 0..3, got (0, 3)"),
        ([(1, 1, 1.0, 1.0)], "edges[0]: expected two distinct agents"),
        ([(0, 1, 1.0, 1.0), (1, 0, 1.0, 1.0)], "edges[1]: expected each pair once"),
        ([(0, 1, 0.0, 1.0)], "edges[0].distance: expected a finite value > 0, got 0"),
        ([(0, 1, 1.0, float("nan"))], "edges[0].gain: expected a finite value > 0, got NaN"),
        ([(0, -1, 1.0, 1.0)], "edges[0]: expected a non-negative agent index, got -1"),
        ([(0, 1, 1.0)], "edges[0]: expected a tuple (i, j, d_ij, delta_ij)"),
        ([(0, 1, "far", 1.0)], "edges[0].distance: expected a number"),
    ],
)
def test_bad_edges_raise_invalid_argument_with_the_edge_named(edges, message):
    with pytest.raises(InvalidArgumentError) as info:
        Formation.from_edges(3, 2, edges)
    assert str(info.value).startswith(message)
    assert isinstance(info.value, ValueError) and isinstance(info.value, CoopDmpError)


def test_bad_counts_raise_invalid_argument():
    with pytest.raises(InvalidArgumentError, match="n_agents: expected a non-negative agent count, got -2"):
        Formation.from_edges(-2, 2, [])
    with pytest.raises(InvalidArgumentError, match="n_agents: expected 1 to"):
        Formation.from_edges(0, 2, [])
    with pytest.raises(InvalidArgumentError, match="n_dims: expected 1, 2 or 3, got 4"):
        Formation.from_edges(2, 4, [])
    with pytest.raises(InvalidArgumentError, match="n_dims: expected a non-negative dimension, got -1"):
        Formation.from_edges(2, -1, [])
    with pytest.raises(InvalidArgumentError, match="edges: expected a sequence of"):
        Formation.from_edges(2, 2, 5)
    f = Formation.from_edges(2, 1, [(0, 1, 1.0, 1.0)])
    with pytest.raises(InvalidArgumentError, match="i: expected a non-negative agent index, got -1"):
        f.neighbours(-1)


def test_from_positions_takes_distances_and_checks_rigidity():
    f = Formation.from_positions(TRIANGLE, [(0, 1), (1, 2), (0, 2)])
    assert f.edges[0][2] == pytest.approx(1.0)
    report = f.rigidity(TRIANGLE)
    assert report["rigid"] and report["minimally_rigid"]
    assert report["rank"] == report["needed_rank"] == 3


def test_a_square_is_refused_warned_about_or_ignored():
    cycle = [(0, 1), (1, 2), (2, 3), (3, 0)]
    with pytest.raises(RigidityError, match="rank 4 of the 5 needed"):
        Formation.from_positions(SQUARE, cycle)
    with pytest.warns(UserWarning, match="not rigid"):
        f = Formation.from_positions(SQUARE, cycle, rigidity="warn")
    assert not f.rigidity(SQUARE)["rigid"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Formation.from_positions(SQUARE, cycle, rigidity="ignore")
    with pytest.raises(InvalidArgumentError, match="rigidity: expected 'refuse', 'warn' or 'ignore'"):
        Formation.from_positions(SQUARE, cycle, rigidity="maybe")


def test_without_edges_a_minimally_rigid_set_is_proposed():
    rng = np.random.default_rng(3)
    for dims, count in [(2, 2 * 10 - 3), (3, 3 * 10 - 6)]:
        p = rng.uniform(-1, 1, size=(10, dims))
        f = Formation.from_positions(p)
        assert len(f.edges) == count
        assert f.rigidity(p)["minimally_rigid"]
        assert [e[:2] for e in f.edges] == henneberg_edges(p)
    assert Formation.from_positions(rng.uniform(size=(6, 2))).laman()["laman"]
    with pytest.raises(RigidityError, match="affinely independent"):
        henneberg_edges(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]]))


def test_coupling_has_the_shape_of_positions_and_is_minus_the_gradient():
    f = Formation.from_edges(2, 2, [(0, 1, 1.0, 0.5)])
    c = f.coupling([[0.0, 0.0], [2.0, 0.0]])
    assert c.shape == (2, 2) and c.dtype == np.float64
    np.testing.assert_array_equal(c, [[0.5, 0.0], [-0.5, 0.0]])
    x = np.array([[0.1, 0.2], [1.4, -0.3]])
    jac = f.jacobian(x)
    assert jac.shape == (4, 4)
    h = 1e-6
    for k in range(4):
        step = np.zeros(4)
        step[k] = h
        up, down = (x.ravel() + step).reshape(2, 2), (x.ravel() - step).reshape(2, 2)
        grad = (f.potential(up) - f.potential(down)) / (2 * h)
        assert grad == pytest.approx(-f.coupling(x).ravel()[k], abs=1e-7)
        np.testing.assert_allclose(
            (f.coupling(up) - f.coupling(down)).ravel() / (2 * h), jac[:, k], atol=1e-7
        )


def test_coupling_refuses_wrong_shapes_and_nan():
    f = Formation.from_positions(TRIANGLE, [(0, 1), (1, 2), (0, 2)])
    with pytest.raises(InvalidArgumentError, match=r"x: expected shape \(3, 2\), got \(3, 3\)"):
        f.coupling(np.zeros((3, 3)))
    bad = TRIANGLE.copy()
    bad[1, 1] = np.nan
    with pytest.raises(InvalidArgumentError, match=r"x\[1\]\[1\]: expected a finite value, got NaN"):
        f.coupling(bad)
    with pytest.raises(InvalidArgumentError, match=r"positions\[1\]\[1\]: expected a finite value"):
        f.rigidity(bad)
    with pytest.raises(InvalidArgumentError, match="x: expected an array of numbers"):
        f.potential("here")
    with pytest.raises(InvalidArgumentError, match="i: expected an agent index in 0..3"):
        f.neighbours(3)


def test_the_papers_two_agent_equilibria_from_python():
    g = np.array([[0.2, -0.4], [1.0, 0.2]])
    f = Formation.from_positions(g, [(0, 1)])
    found = equilibria(f, g, n_starts=60, seed=7, margin=1.0)
    desired = [e for e in found if e["is_desired"]]
    assert len(desired) == 1 and desired[0]["stability"] == "stable"
    np.testing.assert_allclose(desired[0]["position"], g, atol=1e-9)
    expected = np.array([g[1] + (g[0] - g[1]) / 3, g[1] + 2 * (g[0] - g[1]) / 3])
    saddle = [e for e in found if np.allclose(e["position"], expected, atol=1e-9)]
    assert len(saddle) == 1 and saddle[0]["stability"] == "saddle"
    eig = saddle[0]["eigenvalues"]
    assert eig.dtype == np.complex128 and eig.shape == (8,)
    assert (eig.real > 0).sum() == 1


def test_equilibria_from_given_starts_and_bad_starts():
    g = np.array([[0.5], [2.0]])
    f = Formation.from_positions(g, [(0, 1)])
    found = equilibria(f, g, starts=np.array([[[2.0], [0.5]]]))
    assert len(found) == 1 and not found[0]["is_desired"]
    np.testing.assert_allclose(found[0]["position"], [[1.5], [1.0]], atol=1e-9)
    assert found[0]["stability"] == "stable"
    with pytest.raises(InvalidArgumentError, match=r"starts: expected shape \(K, 2, 1\)"):
        equilibria(f, g, starts=np.zeros((2, 3)))
    with pytest.raises(InvalidArgumentError, match="beta: expected a finite value > 0"):
        equilibria(f, g, beta=0.0)
