"""LWPR from Python: the regressor on its own, DMPs fitted with regression='lwpr' and learned
while a demonstration is streamed. The numbers are the Rust core's (tests/lwpr.rs has the
accuracy studies); these tests check the bindings: shapes, defaults, errors."""

import math

import numpy as np
import pytest

import coopdmp
from coopdmp import DiscreteDMP, InvalidArgumentError, Lwpr, PeriodicDMP


def noisy_sine(n=5000, seed=0):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.0, 1.0, n)
    y = np.sin(2 * math.pi * x) + 0.05 * rng.standard_normal(n)
    return x, y


def demo_2d(samples=1001):
    t = np.linspace(0.0, 2.0, samples)
    u = t / 2.0
    mj = 10 * u**3 - 15 * u**4 + 6 * u**5
    y = np.column_stack(
        [
            0.1 + 0.5 * mj + 0.08 * np.sin(np.pi * u) ** 2 * np.sin(2 * np.pi * u),
            -0.2 + 0.3 * mj + 0.1 * np.sin(np.pi * u) ** 3,
        ]
    )
    return t, y


def relative_rms(dmp, t, y):
    roll = dmp.rollout(dt=t[1] - t[0], n_steps=len(t) - 1)
    return np.sqrt(np.mean((roll.x - y) ** 2, axis=0)) / np.ptp(y, axis=0)


def test_defaults_are_the_documented_ones():
    p = Lwpr().params
    assert p == {
        "w_gen": 0.1,
        "w_prune": 1.0,
        "penalty": 1e-6,
        "init_lambda": 0.999,
        "final_lambda": 0.99999,
        "tau_lambda": 0.99,
        "init_d": 1000.0,
        "init_alpha": 2.0,
        "norm_in": 1.0,
        "meta": False,
    }


def test_lwpr_learns_a_noisy_sine_in_batch_or_sample_by_sample_with_the_same_bits():
    x, y = noisy_sine()
    batch, single = Lwpr(), Lwpr()
    batch.update_batch(x, y)
    for xi, yi in zip(x, y):
        single.update(float(xi), float(yi))
    assert batch.n_fields == single.n_fields and batch.n_updates == len(x)
    grid = np.linspace(0.0, 1.0, 101)
    yb, cb = batch.predict(grid)
    ys, _ = single.predict(grid)
    assert yb.shape == cb.shape == (101,)
    np.testing.assert_array_equal(yb, ys)
    assert np.sqrt(np.mean((yb - np.sin(2 * math.pi * grid)) ** 2)) < 0.03
    y0, c0 = batch.predict(0.25)
    assert isinstance(y0, float) and abs(y0 - 1.0) < 0.05 and 0 < c0 < 0.2
    f = batch.fields
    assert set(f) == {"centre", "d", "slope", "offset", "sum_w", "n_data"}
    assert len(f["centre"]) == batch.n_fields and np.all(np.diff(f["centre"]) > 0)


def test_lwpr_rejects_bad_input_naming_the_argument():
    m = Lwpr()
    with pytest.raises(InvalidArgumentError, match="^x: expected a finite value"):
        m.update(float("nan"), 1.0)
    with pytest.raises(InvalidArgumentError, match="^y: "):
        m.update(0.1, float("inf"))
    with pytest.raises(InvalidArgumentError, match="^y: expected shape \\(3,\\)"):
        m.update_batch([0.1, 0.2, 0.3], [1.0, 2.0])
    with pytest.raises(InvalidArgumentError, match="^x\\[1\\]"):
        m.update_batch([0.1, float("nan")], [1.0, 2.0])
    # A prediction at a non-finite input is an error, not a silent (0, inf).
    with pytest.raises(InvalidArgumentError, match="^x: expected a finite value"):
        m.predict(float("nan"))
    with pytest.raises(InvalidArgumentError, match="^x\\[2\\]"):
        m.predict(np.array([0.1, 0.2, np.inf]))
    with pytest.raises(InvalidArgumentError, match="^w_gen"):
        Lwpr(w_gen=1.5)
    with pytest.raises(InvalidArgumentError, match="^init_d"):
        Lwpr(init_d=-1.0)
    with pytest.raises(InvalidArgumentError, match="^capacity"):
        Lwpr(capacity=-1)
    assert m.n_updates == 0
    assert isinstance(InvalidArgumentError("x"), ValueError)


def test_fit_with_lwpr_reproduces_the_demo_and_runs_like_any_dmp():
    t, y = demo_2d()
    dmp = DiscreteDMP(2, 50)
    report = dmp.fit(t, y, regression="lwpr")
    assert dmp.forcing_model == "lwpr"
    assert len(dmp.lwpr_models) == 2 and all(m.n_fields > 5 for m in dmp.lwpr_models)
    assert report["n_samples"] == len(t)
    assert np.all(relative_rms(dmp, t, y) < 0.01)
    dmp.reset()
    pos, vel, acc = dmp.step(0.001)
    assert pos.shape == vel.shape == acc.shape == (2,)
    dmp.weights = np.zeros((2, 50))
    assert dmp.forcing_model == "rbf"


def test_fit_with_lwpr_from_several_demos_reports_their_spread():
    t, y = demo_2d()
    report = DiscreteDMP(2, 50).fit([t, t * 1.2], [y, y * 1.05], regression="lwpr", lwpr={"init_d": 2000.0})
    assert report["spread"].shape == (2,) and np.all(report["spread"] > 0)
    with pytest.raises(InvalidArgumentError, match="lwpr"):
        DiscreteDMP(2, 50).fit(t, y, regression="lwpr", lwpr={"colour": 1.0})
    with pytest.raises(InvalidArgumentError, match="^lwpr: expected LWPR parameters only"):
        DiscreteDMP(2, 50).fit(t, y, lwpr={"init_d": 2000.0})
    with pytest.raises(InvalidArgumentError, match="^w_prune"):
        DiscreteDMP(2, 50).fit(t, y, regression="lwpr", lwpr={"w_prune": 0.01})


def test_periodic_dmps_are_batch_only():
    t = np.linspace(0, 3, 600)
    with pytest.raises(InvalidArgumentError, match="^regression"):
        PeriodicDMP(1, omega=2 * math.pi).fit(t, np.sin(2 * math.pi * t)[:, None], regression="lwpr")


@pytest.mark.parametrize("given", [False, True])
def test_a_dmp_learned_while_recording_at_1khz_reproduces_the_demo(given):
    t, y = demo_2d(2001)
    yd = np.gradient(y, t, axis=0)
    ydd = np.gradient(yd, t, axis=0)
    dmp = DiscreteDMP(2, 50)
    dmp.begin_stream(duration=2.0)
    assert dmp.forcing_model == "rbf"  # unchanged while recording
    for i in range(len(t)):
        if given:
            dmp.stream_sample(t[i], y[i], yd[i], ydd[i])
        else:
            dmp.stream_sample(t[i], y[i])
    report = dmp.end_stream()
    assert report["n_samples"] == len(t)
    assert dmp.forcing_model == "lwpr" and dmp.tau == 2.0
    np.testing.assert_array_equal(dmp.goal, y[-1])
    assert np.all(relative_rms(dmp, t, y) < 0.01)


def test_stream_errors_name_the_argument_and_keep_the_stream():
    dmp = DiscreteDMP(2)
    with pytest.raises(InvalidArgumentError, match="^stream_sample"):
        dmp.stream_sample(0.0, [0.0, 0.0])
    with pytest.raises(InvalidArgumentError, match="^end_stream"):
        dmp.end_stream()
    dmp.begin_stream()
    dmp.stream_sample(0.0, [0.0, 0.0])
    with pytest.raises(InvalidArgumentError, match="^y\\[1\\]"):
        dmp.stream_sample(0.001, [0.0, float("nan")])
    with pytest.raises(InvalidArgumentError, match="^y: expected shape \\(2,\\)"):
        dmp.stream_sample(0.001, [0.0])
    with pytest.raises(InvalidArgumentError, match="^t: "):
        dmp.stream_sample(0.0, [0.0, 0.0])
    with pytest.raises(InvalidArgumentError, match="^stream: expected at least 3 samples"):
        dmp.end_stream()
    dmp.stream_sample(0.001, [0.01, 0.0])  # the stream survived the refused calls
    dmp.stream_sample(0.002, [0.02, 0.0])
    dmp.end_stream()
    assert dmp.forcing_model == "lwpr"
    assert coopdmp.Lwpr in [type(m) for m in dmp.lwpr_models]
