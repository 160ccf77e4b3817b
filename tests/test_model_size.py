"""select_n_basis: the kernel count chosen by held-out error (issue 21, ``n_basis="auto"``)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import coopdmp
from coopdmp import DiscreteDMP, InvalidArgumentError, select_n_basis
from coopdmp.model_size import NEAR_LEAST


def generated(n_basis: int, seed: int = 1):
    """A movement that a DMP with exactly ``n_basis`` kernels produces (sampled at 500 Hz)."""
    rng = np.random.default_rng(seed)
    d = DiscreteDMP(2, n_basis)
    d.weights = rng.normal(0.0, 300.0, (2, n_basis))
    d.reset(start=[0.0, 0.0], goal=[0.3, 0.1])
    r = d.rollout(dt=0.002, n_steps=500)
    return np.asarray(r.t), np.asarray(r.x)


def test_a_movement_made_by_ten_kernels_is_given_ten():
    t, y = generated(10)
    sel = select_n_basis(t, y, tolerance=0.005, candidates=range(2, 31, 2))
    assert sel.n_basis == 10 and sel.met and sel.scheme == "alternate-samples"
    assert sel.dmp.n_basis == 10
    # The rule: every smaller candidate misses the tolerance, the chosen one meets it.
    assert all(e > 0.005 for n, e in sel.errors.items() if n < 10) and sel.errors[10] <= 0.005
    assert list(sel.errors) == list(range(2, 11, 2))  # the search stops at the first that meets it
    # The generating size is a sharp minimum of the held-out error: 8 kernels cannot represent
    # it, 12 place their centres elsewhere.
    with pytest.warns(UserWarning, match="no candidate reached"):
        every = select_n_basis(t, y, tolerance=1e-9, candidates=[8, 10, 12])
    assert every.errors[8] > 5 * every.errors[10] and every.errors[12] > 2 * every.errors[10]
    assert every.n_basis == 10 and not every.met


def test_noise_is_not_fitted_below_its_floor():
    t = np.linspace(0.0, 1.0, 401)
    y = np.stack([t, 0.1 * np.sin(3 * np.pi * t)], axis=1)
    sigma = 0.003
    noisy = y + np.random.default_rng(0).normal(0.0, sigma, y.shape)
    with pytest.warns(UserWarning, match="no candidate reached the held-out tolerance 0.0001"):
        sel = select_n_basis(t, noisy, tolerance=1e-4)
    assert not sel.met
    # The held-out samples carry their noise: no count gets below its RMS over the range.
    floor = math.sqrt(2) * sigma / np.ptp(noisy, axis=0).max()
    assert min(sel.errors.values()) > 0.9 * floor
    # The fewest kernels within NEAR_LEAST of the least error, not the most kernels.
    least = min(sel.errors.values())
    assert sel.errors[sel.n_basis] <= NEAR_LEAST * least
    assert all(e > NEAR_LEAST * least for n, e in sel.errors.items() if n < sel.n_basis)
    assert sel.n_basis < max(sel.errors)


def test_several_demonstrations_are_left_out_in_turn():
    # One shape at three durations and sampling rates: a DMP generalises over tau, so each left
    # out demonstration is predicted by the others.
    demos_t, demos_y = [], []
    for duration, rate in ((1.0, 200.0), (1.5, 120.0), (0.8, 500.0)):
        t = np.arange(0.0, duration + 1e-12, 1.0 / rate)
        s = t / t[-1]
        demos_t.append(t)
        demos_y.append(np.stack([0.3 * s**2 * (3 - 2 * s), 0.05 * np.sin(2 * np.pi * s)], axis=1))
    sel = select_n_basis(demos_t, demos_y, tolerance=0.005)
    assert sel.scheme == "leave-one-out" and sel.met
    assert sel.errors[sel.n_basis] <= 0.005
    assert sel.report["n_samples"] == sum(len(t) for t in demos_t)
    # Without setting tau to each left-out duration the replays would end early or late.
    d = DiscreteDMP(2, sel.n_basis)
    d.fit(demos_t[:2], demos_y[:2])
    assert d.tau == pytest.approx(1.0)


def test_the_same_data_give_the_same_choice_bit_for_bit():
    t, y = generated(14, seed=3)
    a = select_n_basis(t, y, tolerance=0.01)
    b = select_n_basis(t, y, tolerance=0.01)
    assert a.n_basis == b.n_basis and a.errors == b.errors
    np.testing.assert_array_equal(a.dmp.weights, b.dmp.weights)


def test_dmp_keywords_reach_the_fits():
    t, y = generated(10)
    sel = select_n_basis(t, y, tolerance=0.05, formulation="pastor2009", alpha=20.0)
    assert sel.dmp.formulation == "pastor2009" and sel.met
    assert coopdmp.KernelSelection is type(sel)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"tolerance": 0.0}, "tolerance: expected a finite number > 0, got 0.0"),
        ({"tolerance": float("nan")}, "tolerance: expected a finite number > 0, got nan"),
        ({"tolerance": True}, "tolerance: expected a finite number > 0, got True"),
        ({"candidates": []}, "candidates: expected at least one kernel count, got none"),
        ({"candidates": [0]}, "candidates: n_basis: expected an integer >= 1, got 0"),
        ({"candidates": [2.5]}, "candidates: expected integer kernel counts, got 2.5"),
        ({"candidates": 7}, "candidates: expected a sequence of kernel counts, got int"),
        ({"candidates": [900]}, "candidates: expected a kernel count of at most 250"),
        ({"regression": "lwpr"}, "regression: expected 'ridge' or 'lwr', got 'lwpr'"),
        ({"scheme": "euler"}, "scheme: expected to be chosen by select_n_basis"),
        ({"alpha": -1.0}, "alpha"),
    ],
)
def test_bad_arguments_are_named(kwargs, message):
    t, y = generated(10)
    with pytest.raises(InvalidArgumentError, match="^" + message.replace("(", r"\(").replace(")", r"\)")):
        select_n_basis(t, y, **kwargs)


def test_bad_demonstrations_are_named():
    t = np.linspace(0.0, 1.0, 50)
    y = np.stack([t, t], axis=1)
    with pytest.raises(InvalidArgumentError, match="^t: expected at least 8 samples"):
        select_n_basis(t[:5], y[:5])
    bad = y.copy()
    bad[3, 1] = np.nan
    with pytest.raises(InvalidArgumentError, match="^t: expected finite times and positions"):
        select_n_basis(t, bad)
    with pytest.raises(InvalidArgumentError, match="^t: expected increasing times"):
        select_n_basis(t[::-1], y)
    with pytest.raises(InvalidArgumentError, match="^t: expected times"):
        select_n_basis(t, y[:-1])
    with pytest.raises(InvalidArgumentError, match=r"^y: expected as many demonstrations as t \(2\), got 1"):
        select_n_basis([t, t], [y])
    with pytest.raises(InvalidArgumentError, match=r"^t\[1\]: expected at least 8 samples"):
        select_n_basis([t, t[:4]], [y, y[:4]])
    with pytest.raises(InvalidArgumentError, match="^y: expected one number of DoFs"):
        select_n_basis([t, t], [y, y[:, :1]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a 1-D y is one DoF, no warning on a good fit
        assert select_n_basis(t, np.sin(t), tolerance=0.05).dmp.n_dims == 1
