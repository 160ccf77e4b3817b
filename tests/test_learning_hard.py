"""Reproduction of the hard demonstration set (tests/demos_hard.py) with 50 kernels.

Thresholds: movement_primitives' ``DMP`` (0.9.1, its defaults) reproduces the full set with a
mean relative RMS error of 2.24 % and a worst of 6.21 %, and the fast subset with at most 6.21 %
(benches/RESULTS-learning.md, ``python benches/learning_hard.py --peer-python ...``; it is not a
dependency of coopdmp, so those numbers are constants here). Every coopdmp batch variant must be
at or below them; LWPR batch within 1.5 times the ridge error, mean and worst.
"""

import warnings

import numpy as np
import pytest

import coopdmp
import demos_hard

MP_MEAN, MP_WORST = 0.0224, 0.0621
FORMULATIONS = ("paper", "pastor2009", "ijspeert2013")


def replay_errors(demos, formulation, regression):
    errors = []
    for d in demos:
        dmp = coopdmp.DiscreteDMP(2, 50, formulation=formulation, scheme="rk4", substeps=2)
        if regression == "lwpr-stream":
            dmp.begin_stream(duration=float(d.t[-1] - d.t[0]))
            for ti, yi in zip(d.t, d.y):
                dmp.stream_sample(float(ti), yi)
            dmp.end_stream()
        else:
            with warnings.catch_warnings():
                # LWR's worst demonstration (star-4, 5.1 %) is just above the poor-fit warning.
                warnings.simplefilter("ignore")
                rep = dmp.fit(d.t, d.y, regression=regression)
        r = dmp.rollout(dt=1.0 / d.rate, n_steps=len(d.t) - 1)
        e = demos_hard.relative_rms(d.y, np.asarray(r.x))
        if regression != "lwpr-stream":
            # The report's replay error is this replay's (its own RK4 step).
            assert rep["replay_error"][0] == pytest.approx(e, rel=0.05, abs=1e-4)
        errors.append(e)
    return np.array(errors)


def check_set(demos, mean_bound):
    for f in FORMULATIONS:
        ridge = replay_errors(demos, f, "ridge")
        lwr = replay_errors(demos, f, "lwr")
        lwpr = replay_errors(demos, f, "lwpr")
        for name, e in (("ridge", ridge), ("lwr", lwr), ("lwpr", lwpr)):
            assert e.max() <= MP_WORST, (f, name, e.max())
            assert e.mean() <= mean_bound, (f, name, e.mean())
        assert lwpr.mean() <= 1.5 * ridge.mean(), (f, lwpr.mean(), ridge.mean())
        assert lwpr.max() <= 1.5 * ridge.max(), (f, lwpr.max(), ridge.max())


def test_the_hard_subset_is_reproduced_at_or_below_movement_primitives_worst_case():
    # The subset holds the hardest demonstrations; its mean is bounded by the peer's worst.
    check_set(demos_hard.fast_set(), MP_WORST)


@pytest.mark.slow
def test_the_full_hard_set_is_reproduced_at_or_below_movement_primitives():
    check_set(demos_hard.hard_set(), MP_MEAN)


def streamed_within_ridge(demos):
    # The stream differentiates like the batch fit (docs/learning.md), so it learns what a batch
    # LWPR fit learns: within 1.5 times ridge, and at or below movement_primitives' worst.
    stream = replay_errors(demos, "paper", "lwpr-stream")
    ridge = replay_errors(demos, "paper", "ridge")
    assert stream.mean() <= 1.5 * ridge.mean(), (stream.mean(), ridge.mean())
    assert stream.max() <= 1.5 * ridge.max(), (stream.max(), ridge.max())
    assert stream.max() <= MP_WORST


def test_streamed_lwpr_reproduces_the_hard_subset_within_one_and_a_half_times_ridge():
    streamed_within_ridge(demos_hard.fast_set())


@pytest.mark.slow
def test_streamed_lwpr_reproduces_the_full_hard_set_within_one_and_a_half_times_ridge():
    streamed_within_ridge(demos_hard.hard_set())


def test_the_set_is_deterministic_and_as_described():
    a, b = demos_hard.hard_set(), demos_hard.hard_set()
    assert len(a) == len(demos_hard.MOVEMENTS) * demos_hard.PER_MOVEMENT
    for x, y in zip(a, b):
        assert np.array_equal(x.y, y.y) and np.array_equal(x.t, y.t)
    assert {d.rate for d in a} <= set(demos_hard.RATES)
    assert len({d.rate for d in a}) >= 4
    durations = [d.t[-1] for d in a]
    assert min(durations) < 1.0 and max(durations) > 2.0
    # Noise-free strokes differ from the noisy ones by the noise only.
    clean = demos_hard.hard_set(noise_scale=0.0)
    for x, c in zip(a, clean):
        assert 0 < np.std(x.y - c.y) < 0.01 * np.ptp(c.y, axis=0).max()


def test_a_poor_fit_warns_and_reports_its_replay_error():
    d = [d for d in demos_hard.fast_set() if d.name == "w-2"][0]
    dmp = coopdmp.DiscreteDMP(2, 4)
    with pytest.warns(UserWarning, match="poor fit: demonstration 0"):
        rep = dmp.fit(d.t, d.y)
    assert rep["replay_error"][0] > 0.05
    good = coopdmp.DiscreteDMP(2, 50)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rep = good.fit(d.t, d.y)
    assert rep["replay_error"][0] < 0.03
