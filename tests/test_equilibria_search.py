"""The complete equilibrium search against counts established independently, on the release
build (tests/equilibria_search.rs holds the two-agent closed form and the one-dimensional
enumeration against brute force): collinear goals in the plane against the enumeration on their
line, generic triangles against Newton in positions from 12000 starts, goals in a plane of space
keeping their equilibria in it."""

import numpy as np
import pytest

import coopdmp


def complete_graph(n, rng, lo=0.2, hi=1.2):
    return [(i, j, float(rng.uniform(lo, hi)), 1.0) for i in range(n) for j in range(i + 1, n)]


def same_set(a, b, tol=1e-6):
    pa = [e["position"] for e in a]
    pb = [e["position"] for e in b]
    return all(any(np.abs(p - q).max() < tol for q in pb) for p in pa) and \
        all(any(np.abs(p - q).max() < tol for q in pa) for p in pb)


@pytest.mark.parametrize("seed", range(6))
def test_collinear_goals_keep_their_lines_equilibria_and_add_mirror_pairs(seed):
    rng = np.random.default_rng(seed)
    edges = complete_graph(3, rng)
    s = rng.uniform(0, 2, 3)
    line = coopdmp.equilibrium_search(coopdmp.Formation.from_edges(3, 1, edges), s[:, None])
    assert line["exact"] and line["method"] == "enumeration"
    a, u = np.array([0.1, -0.2]), np.array([0.6, 0.8])
    goals = a + s[:, None] * u
    plane = coopdmp.equilibrium_search(coopdmp.Formation.from_edges(3, 2, edges), goals)
    normal = np.array([0.8, -0.6])
    off = [e for e in plane["equilibria"] if np.abs((e["position"] - a) @ normal).max() > 1e-9]
    on = [e for e in plane["equilibria"] if np.abs((e["position"] - a) @ normal).max() <= 1e-9]
    embedded = [dict(e, position=a + e["position"] * u) for e in line["equilibria"]]
    assert same_set(on, embedded)
    mirrored = [dict(e, position=e["position"] - 2 * np.outer((e["position"] - a) @ normal, normal))
                for e in off]
    assert same_set(off, mirrored)


@pytest.mark.parametrize("seed", range(5))
def test_generic_triangles_find_what_12000_position_starts_find(seed):
    rng = np.random.default_rng(100 + seed)
    f = coopdmp.Formation.from_edges(3, 2, complete_graph(3, rng, 0.3, 1.3))
    goals = rng.uniform(-0.5, 0.5, (3, 2))
    report = coopdmp.equilibrium_search(f, goals)
    brute = coopdmp.equilibria(f, goals, n_starts=12000, seed=seed, margin=1.0)
    assert same_set(report["equilibria"], brute)
    n = len(report["equilibria"])
    assert report["found_by_halves"] == (n, n, n) and report["estimated_total"] == n
    # The default of equilibria() is the search.
    assert same_set(coopdmp.equilibria(f, goals), report["equilibria"])
    for e in report["equilibria"]:
        assert e["residual"] < 1e-10


def test_goals_in_a_plane_of_space_keep_their_equilibria_in_it():
    f = coopdmp.Formation.from_edges(3, 3, [(0, 1, 0.9, 1.0), (1, 2, 0.5, 1.0), (0, 2, 1.4, 1.0)])
    goals = np.array([[0.0, 0.0, 0.3], [1.0, 0.1, 0.3], [0.4, 0.8, 0.3]])
    found = coopdmp.equilibria(f, goals)
    assert len(found) >= 2
    for e in found:
        np.testing.assert_allclose(e["position"][:, 2], 0.3, atol=1e-9)


def test_the_search_refuses_bad_options_by_name():
    f = coopdmp.Formation.from_edges(2, 2, [(0, 1, 1.0, 1.0)])
    with pytest.raises(coopdmp.InvalidArgumentError, match="^grid: "):
        coopdmp.equilibrium_search(f, [[0, 0], [1, 0]], grid=0)
    with pytest.raises(coopdmp.InvalidArgumentError, match="^random_per_edge: "):
        coopdmp.equilibrium_search(f, [[0, 0], [1, 0]], random_per_edge=10**9)
    line = coopdmp.Formation.from_edges(2, 1, [(0, 1, 1.0, 1.0)])
    with pytest.raises(coopdmp.InvalidArgumentError, match="^margin: "):
        coopdmp.equilibrium_search(line, [[0.0], [1.0]], margin=float("nan"))
