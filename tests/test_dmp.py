"""Python API of the single-robot DMPs: the numbers are checked in Rust (tests/dmp.rs); here the
boundary: shapes, dtypes, errors, GIL-free rollouts, and that the documented behaviour holds."""

import math

import numpy as np
import pytest

import coopdmp
from coopdmp import DiscreteDMP, InvalidArgumentError, PeriodicDMP


def smooth_demo(samples=1001, duration=2.0):
    t = np.linspace(0.0, duration, samples)
    u = t / duration
    mj = 10 * u**3 - 15 * u**4 + 6 * u**5
    y = np.stack(
        [0.1 + 0.5 * mj + 0.08 * np.sin(np.pi * u) ** 2 * np.sin(2 * np.pi * u), -0.2 + 0.3 * mj],
        axis=1,
    )
    return t, y


def test_fit_and_rollout_reproduce_a_2d_demo_within_one_percent():
    t, y = smooth_demo()
    dmp = DiscreteDMP(2, 50)
    report = dmp.fit(t, y)
    assert report["n_samples"] == len(t)
    assert dmp.tau == pytest.approx(2.0)
    roll = dmp.rollout(dt=0.002, n_steps=1000)
    assert roll.x.shape == (1001, 2) and roll.x.dtype == np.float64
    assert roll.t.shape == (1001,)
    rms = np.sqrt(np.mean((roll.x - y) ** 2, axis=0)) / np.ptp(y, axis=0)
    assert np.all(rms < 0.01), rms


def test_step_returns_position_velocity_acceleration_and_matches_rollout_bit_for_bit():
    t, y = smooth_demo()
    a = DiscreteDMP(2, 30)
    a.fit(t, y)
    b = DiscreteDMP(2, 30)
    b.fit(t, y)
    roll = a.rollout(dt=0.001, n_steps=500)
    for i in range(500):
        x, v, acc = b.step(0.001)
    assert x.shape == v.shape == acc.shape == (2,)
    assert np.array_equal(x, roll.x[-1])
    assert np.array_equal(v, roll.v[-1])


def test_several_demos_lists_and_int_inputs_are_accepted():
    t, y = smooth_demo(301)
    dmp = DiscreteDMP(2, 20)
    rep = dmp.fit([t, t * 1.5], [y, y + 0.01])
    assert rep["n_samples"] == 602
    assert np.all(rep["spread"] > 0)
    dmp.reset(start=[0, 0], goal=[1, 1])  # ints and lists
    np.testing.assert_array_equal(dmp.goal, [1.0, 1.0])


def test_goal_reached_and_goal_settable_mid_run():
    t, y = smooth_demo()
    dmp = DiscreteDMP(2, 50)
    dmp.fit(t, y)
    dmp.rollout(n_steps=500)
    dmp.goal = np.array([1.0, 0.5], dtype=np.float32)
    dmp.rollout(n_steps=8000)
    np.testing.assert_allclose(dmp.position, [1.0, 0.5], atol=1e-3)


def test_weights_are_readable_and_settable():
    dmp = DiscreteDMP(3, 10)
    assert dmp.weights.shape == (3, 10)
    w = np.arange(30.0).reshape(3, 10)
    dmp.weights = w
    np.testing.assert_array_equal(dmp.weights, w)
    with pytest.raises(InvalidArgumentError, match=r"weights: expected shape \(3, 10\), got \(10, 3\)"):
        dmp.weights = w.T


def test_formulations_are_named_and_paper_is_default():
    assert DiscreteDMP().formulation == "paper"
    for name in ("paper", "ijspeert2013", "pastor2009"):
        assert DiscreteDMP(formulation=name).formulation == name
    with pytest.raises(InvalidArgumentError, match="formulation"):
        DiscreteDMP(formulation="schaal")


def test_paper_preset_reads_tau_as_a_rate():
    dmp = DiscreteDMP.paper(2)
    assert dmp.tau == pytest.approx(0.05)
    assert (dmp.alpha, dmp.beta, dmp.gamma) == (5.0, 0.01, 0.01)
    dmp.reset(start=[0, 0], goal=[1, 1])
    roll = dmp.rollout(dt=0.001, n_steps=5000)
    np.testing.assert_allclose(roll.phase[:, 0], np.exp(-0.2 * roll.t), rtol=1e-3)


def test_tau_scaling_plays_the_same_path_in_twice_the_time():
    t, y = smooth_demo()
    dmp = DiscreteDMP(2, 50, scheme="rk4")
    dmp.fit(t, y)
    fast = dmp.rollout(n_steps=2000).x
    dmp.tau = 2 * dmp.tau
    dmp.reset()
    slow = dmp.rollout(n_steps=4000).x
    np.testing.assert_allclose(slow[::2], fast, atol=1e-3 * np.ptp(y, axis=0).min())


def test_feedback_slows_the_phase():
    dmp = DiscreteDMP(1, 10, alpha_err=5.0, gamma_err=1e4)
    dmp.reset(start=[0.0], goal=[1.0])
    for _ in range(200):
        dmp.step(0.001, measured=dmp.position - 0.05)
    free = DiscreteDMP(1, 10)
    free.reset(start=[0.0], goal=[1.0])
    free.rollout(n_steps=200)
    assert 1 - dmp.phase[0] < 0.1 * (1 - free.phase[0])


def test_periodic_fit_estimates_omega_and_reproduces_the_demo():
    omega = 2.0
    t = np.arange(0, 3 * 2 * np.pi / omega, 0.002)
    y = (0.3 + 0.2 * np.sin(omega * t) + 0.05 * np.cos(2 * omega * t + 0.5))[:, None]
    dmp = PeriodicDMP(1, 30)
    dmp.fit(t, y)
    assert dmp.omega == pytest.approx(omega, rel=1e-3)
    roll = dmp.rollout(dt=0.002, duration=4 * dmp.period)
    truth = 0.3 + 0.2 * np.sin(omega * roll.t) + 0.05 * np.cos(2 * omega * roll.t + 0.5)
    after = roll.t > dmp.period
    rms = np.sqrt(np.mean((roll.x[after, 0] - truth[after]) ** 2))
    assert rms < 0.02 * 0.25
    np.testing.assert_allclose(roll.phase[:, 0], dmp.omega * roll.t, atol=1e-9)
    dmp.amplitude = [2.0]
    assert dmp.amplitude[0] == 2.0


def test_periodic_paper_preset():
    dmp = PeriodicDMP.paper(2)
    assert dmp.omega == 1.0 and dmp.period == pytest.approx(2 * math.pi)


BAD_CONSTRUCTOR_ARGS = [
    (dict(tau=0.0), "tau"),
    (dict(tau=-1.0), "tau"),
    (dict(tau=float("nan")), "tau"),
    (dict(alpha=float("inf")), "alpha"),
    (dict(n_basis=0), "n_basis"),
    (dict(n_dims=0), "n_dims"),
    (dict(overlap=0.0), "overlap"),
    (dict(gamma=-2.0), "gamma"),
    (dict(scheme="leapfrog"), "scheme"),
    (dict(phase_mode="global"), "phase_mode"),
    (dict(substeps=0), "substeps"),
    (dict(alpha_err=-1.0), "alpha_err"),
]


@pytest.mark.parametrize("kwargs,name", BAD_CONSTRUCTOR_ARGS)
def test_bad_constructor_arguments_name_the_argument(kwargs, name):
    with pytest.raises(InvalidArgumentError, match=f"^{name}"):
        DiscreteDMP(**kwargs)


def test_bad_periodic_arguments():
    with pytest.raises(InvalidArgumentError, match="^tau|^omega"):
        PeriodicDMP(omega=0.0)
    with pytest.raises(InvalidArgumentError, match="^omega"):
        PeriodicDMP().omega = -1.0
    t = np.linspace(0, 1, 100)
    with pytest.raises(InvalidArgumentError, match="omega"):
        PeriodicDMP(1, 10).fit(t, t[:, None])  # a ramp has no period


@pytest.mark.parametrize(
    "call,match",
    [
        (lambda d: d.step(0.0), "^dt"),
        (lambda d: d.step(float("nan")), "^dt"),
        (lambda d: d.step(0.001, measured=[1.0]), r"^measured: expected shape \(2,\), got \(1,\)"),
        (lambda d: d.step(0.001, measured=[np.nan, 0.0]), r"^measured\[0\]"),
        (lambda d: d.reset(start=[np.inf, 0.0]), r"^start\[0\]"),
        (lambda d: d.reset(goal=[[1.0, 2.0]]), "^goal"),
        (lambda d: d.rollout(dt=-0.1), "^dt"),
        (lambda d: d.rollout(duration=float("inf")), "^duration"),
        (lambda d: d.rollout(n_steps=10, duration=1.0), "^n_steps"),
        (lambda d: d.fit(np.linspace(0, 1, 10), np.zeros((10, 2))), "n_basis = 50"),
        (lambda d: d.fit(np.linspace(0, 1, 100), np.zeros((99, 2))), r"^t: expected length 99 \(one time per row of y\), got length 100"),
        (lambda d: d.fit(np.zeros(100), np.zeros((100, 2))), "strictly increasing"),
        (lambda d: d.fit(np.linspace(0, 1, 100), np.full((100, 2), np.nan)), r"^y\[0\]\[0\]: expected a finite value, got NaN"),
        (lambda d: d.fit(np.linspace(0, 1, 100), "walk"), "array of numbers"),
        (lambda d: d.fit(np.linspace(0, 1, 100), np.zeros((100, 2)), regression="svm"), "regression"),
    ],
)
def test_bad_input_to_every_entry_point_raises_a_coopdmp_error(call, match):
    dmp = DiscreteDMP(2, 50)
    with pytest.raises(coopdmp.CoopDmpError, match=match):
        call(dmp)


def test_errors_are_value_errors():
    assert issubclass(coopdmp.CoopDmpError, ValueError)
    for cls in (
        coopdmp.InvalidArgumentError,
        coopdmp.RigidityError,
        coopdmp.DivergenceError,
        coopdmp.ConfigError,
    ):
        assert issubclass(cls, coopdmp.CoopDmpError)


def test_divergence_is_reported_not_returned_as_nan():
    # Goals beyond MAX_STATE (1e12 m) are refused at reset since the state bound, gains beyond
    # GAIN_RANGE at construction; a goal of 1e6 m with the largest alpha still diverges.
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^alpha: expected a value in \[1e-9, 1e9\], got 1e100"):
        DiscreteDMP(1, 5, alpha=1e100)
    dmp = DiscreteDMP(1, 5, alpha=1e9)
    dmp.reset(start=[0.0], goal=[1e6])
    with pytest.raises(coopdmp.DivergenceError) as info:
        dmp.rollout(n_steps=100)
    assert info.value.step >= 1 and info.value.agent == 0
    record = info.value.record  # the rows up to the last finite state
    assert len(record) == info.value.step
    assert np.all(np.isfinite(record.x))
