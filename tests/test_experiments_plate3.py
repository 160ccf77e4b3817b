"""plate3 (coopdmp.experiments.plate3_forces): three carriers and a plate, the claims as numbers.

The run is shortened to 9 s (the carry takes 8) and two ILC practice carries; the claims hold
there with the margins of the full run (measured: 56 % and 83 % against the 50 % asked). The
tension-to-grip-force path the force term feels is tested in Rust (tests/plate.rs).
"""

import json

import numpy as np
import pytest

import coopdmp
from coopdmp.experiments import plate3_forces

SHORT = {"duration": 9.0, "ilc_repetitions": 2}
CONDITIONS = ("off", "planned", "measured", "force", "ilc")


@pytest.fixture(scope="module")
def plate3():
    return plate3_forces.run(**SHORT)


def test_the_force_term_and_the_ilc_halve_the_peak_internal_force(plate3):
    assert [c.passed for c in plate3.checks] == [True, True, True]
    off, fo, il = (plate3.metrics[k] for k in ("off", "force", "ilc"))
    assert fo["peak_reduction_pct"] >= 50 and il["peak_reduction_pct"] >= 50
    # The disagreeing demonstrations load the plate by newtons without cooperation.
    assert off["peak_internal_force_N"] > 3.0
    # Each practice carry of the ILC lowers the peak of the next; on the pushed carry after
    # them what is left outside the push is below half the force term's.
    practice = il["practice_peak_by_repetition_N"]
    assert len(practice) == 2 and practice[1] < practice[0]
    assert il["peak_internal_force_outside_push_N"] < 0.5 * fo["peak_internal_force_outside_push_N"]
    assert plate3.passed


def test_the_plans_coupling_removes_the_disagreement_and_the_measured_one_cannot(plate3):
    off, pl, me = (plate3.metrics[k] for k in ("off", "planned", "measured"))
    # The rigid plate keeps the measured distances (within the joints' compliance) ...
    assert me["max_formation_error_during_push_m"] < 1e-6
    # ... so the coupling from the measured grips sees nothing to correct,
    assert abs(me["peak_reduction_pct"]) < 5
    # while the coupling from the plans keeps the plans in formation (mm -> below 0.1 mm)
    # and leaves no tension at rest.
    assert off["max_planned_formation_error_during_push_m"] > 0.02
    assert pl["max_planned_formation_error_during_push_m"] < 1e-4
    assert max(abs(t) for t in pl["final_tension_by_edge_N"]) < 0.01
    # At rest the force term divides the largest tension by about 1 + K kappa_F / beta = 5
    # (fig6's equilibrium; here on the most loaded edge, converging from above).
    fo = plate3.metrics["force"]
    ratio = max(map(abs, fo["final_tension_by_edge_N"])) / max(
        map(abs, off["final_tension_by_edge_N"])
    )
    assert 0.19 < ratio < 0.25, ratio


def test_metrics_are_per_edge_and_json(plate3):
    m = plate3.metrics
    assert m["edges"] == [[0, 1], [0, 2], [1, 2]]
    for key in CONDITIONS:
        for name in ("peak_tension_by_edge_N", "rms_tension_by_edge_N", "final_tension_by_edge_N"):
            assert len(m[key][name]) == 3, (key, name)
        assert m[key]["peak_internal_force_N"] == max(m[key]["peak_tension_by_edge_N"])
        rec = plate3.runs[key]
        assert rec.tensions.shape == (9000, 3) and rec.x.shape == (9000, 3, 3)
    summary = json.loads(json.dumps(plate3.summary()))
    assert summary["name"] == "plate3" and summary["passed"] is True
    assert summary["metrics"]["force"]["force_gain_m_per_N"] == 2.5e-4
    rows = plate3_forces.table(plate3)
    assert all(len(r) == 1 + len(plate3_forces.TABLE_COLUMNS) for r in rows)


def test_each_demonstration_starts_at_its_corner_and_ends_off_by_the_seeded_offset():
    p = plate3_forces.params()
    t, hands, start = plate3_forces.demonstrations(p)
    corners = coopdmp.BeamScene(plate=True).positions
    np.testing.assert_allclose(start, corners, atol=1e-15)
    ends = np.array([h[-1] for h in hands])
    # Without the offsets the goals are the corners carried 0.6 m and turned 20 deg.
    a = np.deg2rad(p["turn_deg"])
    rigid = corners[:, :2] @ np.array([[np.cos(a), np.sin(a)], [-np.sin(a), np.cos(a)]])
    rigid += p["end_center"]
    np.testing.assert_allclose(np.linalg.norm(ends - rigid, axis=1), p["goal_offset"], rtol=1e-9)
    # The seed decides the disagreement; the same seed gives the same bits.
    again = plate3_forces.demonstrations(p)[1]
    other = plate3_forces.demonstrations(plate3_forces.params(seed=1))[1]
    assert all(np.array_equal(a, b) for a, b in zip(hands, again))
    assert not np.allclose(hands[2], other[2])


def test_bad_overrides_are_named():
    with pytest.raises(coopdmp.ConfigError, match="^plate3.push_agent: expected one of 0, 1, 2"):
        plate3_forces.params(push_agent=3)
    with pytest.raises(coopdmp.ConfigError, match="^plate3.robot: expected one of 'point', 'lwr'"):
        plate3_forces.params(robot="ur5")
    with pytest.raises(coopdmp.ConfigError, match="^plate3.ilc_repetitions: expected an integer >= 1"):
        plate3_forces.params(ilc_repetitions=0)
    with pytest.raises(coopdmp.ConfigError, match="^plate3.time_scale: expected a list of 3"):
        plate3_forces.params(time_scale=[1.0, 0.9])
    with pytest.raises(coopdmp.ConfigError, match=r"^plate3.push_ramp: expected a value in \[0, 0.5\)"):
        plate3_forces.params(push_ramp=0.5)


@pytest.mark.slow
def test_three_arms_carry_the_plate_with_every_claim_holding():
    # Three 7-DoF arms, each base beside its corner's path (arm_bases_beside): the same claims
    # as the point masses, and the arms clear of their limits (about 15 s in a release build;
    # `coopdmp reproduce --robot lwr` runs it too).
    result = plate3_forces.run(robot="lwr")
    assert result.passed, [c.detail for c in result.checks]
    assert any(c.claim.startswith("the arms stay") for c in result.checks)
    assert result.runs["ilc"].joint_angles.shape[1:] == (3, 7)
    arms = result.metrics["arms"]
    assert arms["min_joint_limit_margin_deg"] > 5 and len(arms["arm_bases_m"]) == 3
