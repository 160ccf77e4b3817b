"""Orientation bindings (issue 17): quaternions (w, x, y, z) from and to rotation matrices and
scipy's (x, y, z, w) order, QuaternionDMP and PoseDMP fitted, stepped, saved, and refusing bad
input by name. The numerics are tested in Rust (tests/orientation.rs); here the boundary."""

import pickle
import sys
import types

import numpy as np
import pytest

import coopdmp
from coopdmp import InvalidArgumentError, PoseDMP, QuaternionDMP

RNG = np.random.default_rng(17)


def random_quats(n):
    q = RNG.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def rotate(q, v):
    """q v conj(q) by the Hamilton product, written out here as the independent truth."""
    w, u = q[0], q[1:]
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def demo(samples=301, duration=1.2):
    t = np.linspace(0.0, duration, samples)
    u = t / duration
    mj = 10 * u**3 - 15 * u**4 + 6 * u**5
    half = 0.5 * (1.4 * mj)  # a 1.4 rad turn about a tilted axis, as exp(half * axis)
    axis = np.array([0.0, 0.6, 0.8])
    q = np.column_stack([np.cos(half), np.outer(np.sin(half), axis)])
    x = np.column_stack([0.3 * mj, -0.1 * mj, 0.05 * np.sin(np.pi * u)])
    return t, x, q


def test_matrix_conversions_round_trip_in_single_and_batched_shapes():
    q = random_quats(50)
    m = coopdmp.matrix_from_quat(q)
    assert m.shape == (50, 3, 3) and m.dtype == np.float64
    v = np.array([0.3, -1.2, 0.7])
    for qi, mi in zip(q, m):
        np.testing.assert_allclose(mi @ v, rotate(qi, v), atol=1e-14)
    back = coopdmp.quat_from_matrix(m)
    assert back.shape == (50, 4) and np.all(back[:, 0] >= 0)
    np.testing.assert_allclose(back, q * np.sign(q[:, :1]), atol=1e-14)
    assert coopdmp.matrix_from_quat(q[0]).shape == (3, 3)
    assert coopdmp.quat_from_matrix(m[0]).shape == (4,)
    # A half turn (trace -1), where the trace formula fails and Shepperd's method does not.
    half_turn = np.diag([1.0, -1.0, -1.0])
    np.testing.assert_allclose(coopdmp.quat_from_matrix(half_turn), [0, 1, 0, 0], atol=1e-15)


def test_conversions_refuse_what_is_not_a_rotation_by_name():
    with pytest.raises(InvalidArgumentError, match=r"^q\[1\]: expected a unit quaternion"):
        coopdmp.matrix_from_quat([[1, 0, 0, 0], [1.1, 0, 0, 0]])
    with pytest.raises(InvalidArgumentError, match=r"^q: expected a quaternion of shape \(4,\)"):
        coopdmp.matrix_from_quat([1.0, 0.0, 0.0])
    with pytest.raises(InvalidArgumentError, match=r"^q\[2\]: expected a finite value, got NaN"):
        coopdmp.matrix_from_quat([1.0, 0.0, np.nan, 0.0])
    with pytest.raises(InvalidArgumentError, match=r"^m: expected a rotation matrix \(det R = \+1\)"):
        coopdmp.quat_from_matrix(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(InvalidArgumentError, match=r"^m\[0\]: expected a rotation matrix"):
        coopdmp.quat_from_matrix(np.full((2, 3, 3), 0.5))
    # Within NORM_TOLERANCE a quaternion is normalised, not refused.
    assert coopdmp.NORM_TOLERANCE == 1e-3
    coopdmp.matrix_from_quat([0.7071, 0.0, 0.0, 0.7071])


class FakeRotation:
    """What quat_from_scipy reads of a scipy Rotation: as_quat(), scalar last."""

    def __init__(self, xyzw):
        self.xyzw = np.asarray(xyzw, dtype=float)

    def as_quat(self):
        return self.xyzw


def test_scipy_order_is_reordered_both_ways(monkeypatch):
    xyzw = np.array([[0.0, 0.0, np.sin(0.3), np.cos(0.3)], [0.6, 0.0, 0.0, 0.8]])
    wxyz = coopdmp.quat_from_scipy(FakeRotation(xyzw))
    np.testing.assert_array_equal(wxyz, [[np.cos(0.3), 0.0, 0.0, np.sin(0.3)], [0.8, 0.6, 0.0, 0.0]])
    assert coopdmp.quat_from_scipy(FakeRotation(xyzw[1])).shape == (4,)
    with pytest.raises(InvalidArgumentError, match="rotation: expected a scipy.spatial.transform.Rotation, got 'list'"):
        coopdmp.quat_from_scipy([0, 0, 0, 1])
    with pytest.raises(InvalidArgumentError, match=r"q\[1\]: expected a unit quaternion"):
        coopdmp.quat_from_scipy(FakeRotation([[0, 0, 0, 1], [0, 0, 0, 2]]))

    seen = []
    fake = types.ModuleType("scipy.spatial.transform")
    fake.Rotation = types.SimpleNamespace(from_quat=lambda a: seen.append(np.array(a)) or "R")
    monkeypatch.setitem(sys.modules, "scipy", types.ModuleType("scipy"))
    monkeypatch.setitem(sys.modules, "scipy.spatial", types.ModuleType("scipy.spatial"))
    monkeypatch.setitem(sys.modules, "scipy.spatial.transform", fake)
    assert coopdmp.quat_to_scipy(wxyz) == "R"
    np.testing.assert_array_equal(seen[0], xyzw)
    with pytest.raises(InvalidArgumentError, match=r"^q: expected a quaternion of shape"):
        coopdmp.quat_to_scipy([[[1.0, 0, 0, 0]]])


def test_quat_to_scipy_without_scipy_says_what_to_install(monkeypatch):
    for name in ("scipy", "scipy.spatial", "scipy.spatial.transform"):
        monkeypatch.setitem(sys.modules, name, None)
    with pytest.raises(ImportError, match="quat_to_scipy needs scipy.*pip install scipy"):
        coopdmp.quat_to_scipy([1.0, 0.0, 0.0, 0.0])


def test_a_quaternion_dmp_fits_quaternions_or_matrices_and_reproduces_the_demo():
    t, _, q = demo()
    d = QuaternionDMP(30)
    report = d.fit(t, q)
    assert d.tau == pytest.approx(1.2) and report["n_samples"] == 301 and report["flips"] == [0]
    assert report["replay_error"][0] < 1e-3
    np.testing.assert_allclose(d.start, q[0], atol=1e-15)
    np.testing.assert_allclose(d.goal, q[-1], atol=1e-15)
    r = d.rollout(dt=1e-3, duration=1.2)
    assert r["q"].shape == (1201, 4) and r["omega"].shape == (1201, 3) and r["t"].shape == (1201,)
    np.testing.assert_allclose(np.linalg.norm(r["q"], axis=1), 1.0, atol=1e-13)
    # Every 4th rollout row is a demo sample (dt 1 ms, demo 4 ms): the angle stays small.
    angle = 2 * np.arccos(np.clip(np.abs(np.sum(r["q"][::4] * q, axis=1)), 0, 1))
    assert angle.max() < 5e-3
    # The same fit from rotation matrices, and from a recording with flipped signs.
    flipped = q.copy()
    flipped[::3] *= -1
    d2, d3 = QuaternionDMP(30), QuaternionDMP(30)
    d2.fit(t, coopdmp.matrix_from_quat(q))
    assert d3.fit(t, flipped)["flips"][0] > 90
    np.testing.assert_allclose(d2.weights, d.weights, atol=1e-6)
    np.testing.assert_array_equal(d3.weights, d.weights)


def test_quaternion_dmp_step_reset_goal_and_tau():
    t, _, q = demo()
    d = QuaternionDMP(20)
    d.fit(t, q)
    qn, omega, domega = d.step(1e-3)
    assert qn.shape == (4,) and omega.shape == (3,) and domega.shape == (3,)
    d.goal = -q[-1]  # the same rotation with the other sign: the nearest sign is kept
    np.testing.assert_allclose(d.goal, q[-1], atol=1e-15)
    d.tau = 2.4
    d.reset()
    assert d.time == 0.0 and d.phase == 1.0 and d.duration == pytest.approx(2.4)
    d.reset(goal=[1.0, 0.0, 0.0, 0.0], angular_velocity=[0.0, 0.0, 1.0])
    np.testing.assert_allclose(d.angular_velocity, [0.0, 0.0, 1.0])
    for _ in range(5000):
        d.step(1e-3, measured=d.orientation)
    np.testing.assert_allclose(d.orientation, [1.0, 0.0, 0.0, 0.0], atol=1e-4)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda d: setattr(d, "goal", [2.0, 0, 0, 0]), r"^goal: expected a unit quaternion"),
        (lambda d: setattr(d, "goal", [1.0, 0, 0]), r"^goal: expected shape \(4,\), got \(3,\)"),
        (lambda d: setattr(d, "tau", 0.0), r"^tau: expected a finite value > 0"),
        (lambda d: d.step(1e-3, measured=[1.0, 0.0, 0.0, np.nan]), r"^measured\[3\]: expected a finite value"),
        (lambda d: d.step(-1.0), r"^dt: expected a finite value > 0"),
        (lambda d: d.reset(angular_velocity=[0.0, 1.0]), r"^angular_velocity: expected shape \(3,\)"),
        (lambda d: d.fit(np.linspace(0, 1, 10), np.ones((10, 3))), r"^q: expected quaternions of shape \(T, 4\)"),
        (lambda d: d.fit(np.linspace(0, 1, 9), demo(10)[2]), r"^t: expected length 10"),
        (lambda d: d.fit(np.linspace(0, 1, 10), 2 * demo(10)[2]), r"^demo\.q\[0\]: expected a unit quaternion"),
        (lambda d: d.fit(demo()[0], demo()[2], lwpr={"init_d": 1.0}), r"^lwpr: expected LWPR parameters only"),
        (lambda d: d.fit(demo()[0], demo()[2], regression="lwqr"), r"^regression: expected one of 'ridge', 'lwr', 'lwpr'"),
        (lambda d: QuaternionDMP(0), r"^n_basis: expected an integer in 1..=1000"),
    ],
)
def test_quaternion_dmp_refuses_bad_input_by_name(call, message):
    d = QuaternionDMP(5)
    with pytest.raises(InvalidArgumentError, match=message):
        call(d)
    np.testing.assert_array_equal(d.orientation, [1.0, 0.0, 0.0, 0.0])


def test_a_pose_dmp_runs_position_and_orientation_on_one_phase():
    t, x, q = demo()
    p = PoseDMP(30, gamma_err=1e4, gamma_err_rot=100.0)
    report = p.fit(t, x, q)
    assert set(report) == {"position", "orientation"}
    assert report["orientation"]["replay_error"][0] < 1e-3
    assert p.position_weights.shape == (3, 30) and p.orientation_weights.shape == (3, 30)
    r = p.rollout(n_steps=1200)
    assert {k: v.shape for k, v in r.items()} == {
        "t": (1201,), "x": (1201, 3), "v": (1201, 3), "a": (1201, 3), "q": (1201, 4),
        "omega": (1201, 3), "domega": (1201, 3), "phase": (1201,),
    }
    np.testing.assert_allclose(r["x"][-1], x[-1], atol=2e-3)
    np.testing.assert_allclose(np.abs(r["q"][-1] @ q[-1]), 1.0, atol=1e-5)
    # Both errors slow the one phase: 1 cm counts as 1, 0.1 rad as 1 (weights 1e4 and 100).
    p.reset()
    off = np.array([np.cos(0.05), 0.0, 0.0, np.sin(0.05)])
    p.step(1e-3, measured_position=p.position + [0.01, 0, 0], measured_orientation=off)
    assert p.phase == pytest.approx(1 - 1e-3 * np.log(100) / 1.2 / 3.0, rel=1e-12)
    with pytest.raises(InvalidArgumentError, match=r"^measured_orientation: expected shape \(4,\)"):
        p.step(1e-3, measured_orientation=[1.0, 0.0])
    with pytest.raises(InvalidArgumentError, match=r"^goal_orientation: expected a unit quaternion"):
        p.goal_orientation = [0.5, 0, 0, 0]
    with pytest.raises(InvalidArgumentError, match=r"^start_position: expected shape \(3,\)"):
        p.reset(start_position=[0.0])


def test_saved_and_pickled_orientation_dmps_continue_bit_for_bit():
    t, x, q = demo()
    d, p = QuaternionDMP(15), PoseDMP(15)
    d.fit(t, q)
    p.fit(t, x, q)
    copies = (lambda o: coopdmp.from_json(coopdmp.to_json(o)), lambda o: pickle.loads(pickle.dumps(o)))
    for obj in (d, p):
        for make in copies:
            obj.reset()
            obj.step(1e-3)
            twin = make(obj)
            assert type(twin) is type(obj) and twin is not obj
            a, b = twin.rollout(n_steps=50), obj.rollout(n_steps=50)
            for k in a:
                np.testing.assert_array_equal(a[k], b[k])


def test_lwpr_learns_quaternion_and_pose_dmps_that_replay_the_demo_and_save_bit_for_bit():
    # The paper's learner for orientations too: one LWPR model per component replaces the
    # kernels (weights zero), the replay follows the demonstration as the ridge fit's does,
    # and a saved or pickled copy steps on with the same bits.
    t, x, q = demo()
    ridge, d, p = QuaternionDMP(50), QuaternionDMP(50), PoseDMP(50)
    ridge.fit(t, q)
    report = d.fit(t, q, regression="lwpr")
    p.fit(t, x, q, regression="lwpr", lwpr={"init_d": 50.0})
    assert np.all(d.weights == 0.0) and np.all(np.isfinite(report["forcing_rms"]))
    assert np.all(p.position_weights == 0.0) and np.all(p.orientation_weights == 0.0)
    for dmp in (ridge, d):
        dmp.reset()
        r = dmp.rollout(dt=1.2 / 300, n_steps=300)
        dots = np.abs(np.sum(r["q"] * q, axis=1))  # the rollout starts with the start
        worst = 2 * np.arccos(np.clip(dots, 0.0, 1.0)).max()
        assert worst < 0.01, worst  # ridge 8.77e-3, lwpr 8.76e-3 rad (dt 4 ms: the step)
    copies = (lambda o: coopdmp.from_json(coopdmp.to_json(o)), lambda o: pickle.loads(pickle.dumps(o)))
    for obj in (d, p):
        for make in copies:
            obj.reset()
            obj.step(1e-3)
            twin = make(obj)
            a, b = twin.rollout(n_steps=50), obj.rollout(n_steps=50)
            for k in a:
                np.testing.assert_array_equal(a[k], b[k])


def test_a_periodic_quaternion_dmp_learns_the_frequency_and_repeats_the_rhythm():
    omega = 2 * np.pi / 0.8
    t = np.linspace(0.0, 2.4, 601)  # three cycles
    half = 0.5 * np.column_stack([0.3 * np.sin(omega * t), 0.1 * np.cos(2 * omega * t), 0 * t])
    angle = np.linalg.norm(half, axis=1, keepdims=True)
    q = np.column_stack([np.cos(angle[:, 0]), np.sin(angle) * half / np.maximum(angle, 1e-300)])
    d = coopdmp.PeriodicQuaternionDMP(30)
    report = d.fit(t, q)
    assert d.omega == pytest.approx(omega, rel=1e-3) and report["replay_error"].shape == (0,)
    r = d.rollout(dt=1e-3, duration=2 * d.period)
    assert r["q"].shape[1] == 4 and r["phase"][-1] == pytest.approx(d.omega * r["t"][-1], rel=1e-12)
    assert r["t"][-1] == pytest.approx(2 * d.period, abs=1e-3)
    np.testing.assert_allclose(np.linalg.norm(r["q"], axis=1), 1.0, atol=1e-13)
    # The replay (1 ms Euler steps) stays within 0.5 deg of the rhythm over two cycles.
    want = np.interp(r["t"] * d.omega / omega, t, np.arange(len(t)))
    idx = np.round(want).astype(int)
    close = np.abs(want - idx) < 1e-6
    ang = 2 * np.arccos(np.clip(np.abs(np.sum(r["q"][close] * q[idx[close]], axis=1)), 0, 1))
    assert close.sum() > 100 and ang.max() < np.radians(0.5)
    d.amplitude = [2.0, 2.0, 2.0]
    np.testing.assert_array_equal(d.amplitude, [2.0, 2.0, 2.0])
    with pytest.raises(InvalidArgumentError, match=r"^omega: expected a finite value > 0"):
        d.omega = -1.0
    with pytest.raises(InvalidArgumentError, match=r"^amplitude: expected shape \(3,\)"):
        d.amplitude = [1.0]
