"""The rigid carry in 6-D (``coopdmp reproduce rigid``, issue 17) against its claims: the pose
coupling lowers the peak internal force and moment by more than half, each coupling removes the
disagreement it can see and not the others, a team whose demonstrations agree carries the beam
with almost no internal wrench, the 7-DoF arms on fixed joints carry it as the point bodies do,
and bad parameters are refused by name."""

import numpy as np
import pytest

import coopdmp
from coopdmp.experiments import rigid_carry


@pytest.fixture(scope="module")
def result():
    return rigid_carry.run()


@pytest.fixture(scope="module")
def arms():
    return rigid_carry.run(robot="lwr")


def test_pose_coupling_lowers_the_internal_force_and_moment_by_more_than_half(result):
    assert result.passed, [c.detail for c in result.checks]
    off, pose = result.metrics["off"], result.metrics["pose"]
    assert pose["force_reduction_pct"] > 90 and pose["moment_reduction_pct"] > 90
    # The disagreement is real: without cooperation the beam is squeezed and twisted.
    assert off["peak_internal_force_N"] > 2.0 and off["peak_internal_moment_Nm"] > 0.1
    # The plans hold the grasp: orientations within 1 mrad, the relative position within 1 mm.
    assert pose["peak_planned_orientation_error_rad"] < 1e-3
    assert pose["peak_planned_grasp_miss_m"] < 1e-3


def test_each_coupling_removes_what_it_can_see(result):
    m = result.metrics
    # The distance removes the squeeze, not the moment.
    assert m["position"]["force_reduction_pct"] > 80
    assert m["position"]["moment_reduction_pct"] < 30
    # The orientations remove the twist (the planned orientations agree) ...
    assert m["orientation"]["peak_planned_orientation_error_rad"] < 1e-3
    assert m["off"]["peak_planned_orientation_error_rad"] > 0.1
    # ... but not the plans' miss across the beam, nor the moment that balances its shear.
    assert m["orientation"]["peak_planned_grasp_miss_m"] > 0.02
    assert m["orientation"]["moment_reduction_pct"] < m["pose"]["moment_reduction_pct"] - 30


def test_the_records_are_the_rigid_scenes(result):
    rec = result.runs["pose"]
    # The 0.5 s of settling at the start, then the 12 s carry.
    assert rec.internal_wrench.shape == (12500, 2, 6)
    np.testing.assert_allclose(np.linalg.norm(rec.orientation, axis=2), 1.0, atol=1e-12)
    # The beam turned by the demonstrated 90 deg about the vertical: the carriers with it.
    w, z = rec.orientation[-1, 0, 0], rec.orientation[-1, 0, 3]
    assert 2 * np.arctan2(z, w) == pytest.approx(np.pi / 2, abs=0.02)
    # and was lifted by 0.3 m.
    assert rec.x[-1, :, 2].mean() - rec.x[0, :, 2].mean() == pytest.approx(0.3, abs=0.05)


def test_demonstrations_that_agree_leave_almost_no_internal_wrench(result):
    # What is left without cooperation is the two fits' own error (the kernel ripple of the
    # desired accelerations, as in fig6): under 5 % of the disagreeing demonstrations' wrench.
    r = rigid_carry.run(goal_offset=0.0, time_scale=1.0, orientation_offset_deg=0.0)
    off, disagreeing = r.metrics["off"], result.metrics["off"]
    assert off["peak_internal_force_N"] < 0.05 * disagreeing["peak_internal_force_N"]
    assert off["peak_internal_moment_Nm"] < 0.05 * disagreeing["peak_internal_moment_Nm"]


def test_bad_parameters_are_refused_by_name():
    with pytest.raises(coopdmp.ConfigError, match="rigid.orientation_axis"):
        rigid_carry.run(orientation_axis=[0.0, 0.0, 0.0])
    with pytest.raises(coopdmp.ConfigError, match="rigid.robot"):
        rigid_carry.run(robot="ur5")
    with pytest.raises(coopdmp.ConfigError, match="rigid.settle"):
        rigid_carry.run(settle=-0.1)
    with pytest.raises(coopdmp.ConfigError, match="rigid.turn_de"):
        rigid_carry.run(turn_de=3)


def test_the_arms_on_fixed_joints_carry_the_beam_as_the_point_bodies_do(arms, result):
    # The same plans (the arms start where the point bodies do): the same disagreement
    # without cooperation, to 2 %, and the pose coupling removes it with the arms too, the
    # arms clear of their joint limits (the second check).
    assert arms.passed, [c.detail for c in arms.checks]
    assert len(arms.checks) == 2
    a, p = arms.metrics, result.metrics
    for key in ("off", "position", "orientation"):
        assert a[key]["peak_internal_force_N"] == pytest.approx(p[key]["peak_internal_force_N"], rel=0.02)
        assert a[key]["peak_internal_moment_Nm"] == pytest.approx(p[key]["peak_internal_moment_Nm"], rel=0.02)
    assert a["pose"]["force_reduction_pct"] > 90 and a["pose"]["moment_reduction_pct"] > 90
    assert a["arms"]["min_joint_limit_margin_deg"] > 5
    rec = arms.runs["pose"]
    assert rec.joint_angles.shape == (12500, 2, 7)
    # The grips turned by the plan's 90 deg about the vertical from where the arms started.
    q0, q1 = rec.orientation[0, 0], rec.orientation[-1, 0]
    w = q1[0] * q0[0] + np.dot(q1[1:], q0[1:])
    z = q0[0] * q1[3] - q1[0] * q0[3] - (q1[1] * q0[2] - q1[2] * q0[1])
    assert 2 * np.arctan2(abs(z), abs(w)) == pytest.approx(np.pi / 2, abs=0.03)
