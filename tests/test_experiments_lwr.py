"""The paper's effects with the arms (``robot="lwr"``) as with the point masses, and
``coopdmp reproduce --robot``.

An arm scene step costs about 80 us in a release build and about 1 ms in a debug one, so the runs
of the default suite are cut to 0.5-2.4 s of simulated time each (about 20 s in all with a debug
build on two cores); the full-length runs, about 3 min in a debug build, are marked slow
(``pytest -m slow``).
"""

import json
import subprocess
import sys

import numpy as np
import pytest

import coopdmp
from coopdmp.experiments import fig2_equilibria, fig4_push, fig5_sync, fig6_forces

#: fig4 cut to 0.9 s: the push from 0.2 s to 0.6 s, then 0.3 s of recovery.
FIG4_SHORT = {"duration": 0.9, "push_t0": 0.2, "push_t1": 0.6}
#: fig5's timeline squeezed into 2.4 s: only the in-phase start is long enough to mean anything.
FIG5_SHORT = {"coop_off_t": 2.05, "hold_t0": 2.1, "hold_t1": 2.2, "coop_on_t": 2.3, "duration": 2.4}


def assert_arms_inside_limits(result):
    a = result.metrics["arms"]
    assert a["min_joint_limit_margin_deg"] >= 5.0
    assert a["min_elbow_bend_deg"] >= 15.0
    for rec in result.runs.values():
        if isinstance(rec, coopdmp.SceneRecords):
            q, limits = rec.joint_angles, rec.joint_limits
            assert q.shape == (len(rec), 2, 7) and limits.shape == (7, 2)
            assert np.all((limits[:, 0] < q) & (q < limits[:, 1]))


def test_fig4_with_the_arms_cooperation_keeps_the_formation_and_the_other_arm_yields():
    lwr = fig4_push.run(robot="lwr", **FIG4_SHORT)
    point = fig4_push.run(robot="point", **FIG4_SHORT)
    assert lwr.params["robot"] == "lwr" and point.params["robot"] == "point"
    on, off = lwr.metrics["on"], lwr.metrics["off"]
    # The same K and D: a 10 N push stretches the formation by the same centimetres as with the
    # point masses (the arms' inertia, a few kg against 10, changes it by a few per cent).
    assert off["max_error_during_push_m"] == pytest.approx(
        point.metrics["off"]["max_error_during_push_m"], rel=0.15
    )
    assert off["max_error_during_push_m"] > 0.02
    for what in ("max_error_during_push_m", "rms_error_during_push_m", "max_error_after_push_m"):
        assert on[what] < 0.05 * off[what], what
    # Manipulator 1's arm yields to the push on manipulator 2 only through the coupling.
    assert off["other_manipulator_response_m"] == 0.0
    assert on["other_manipulator_response_m"] > 0.01
    assert_arms_inside_limits(lwr)
    assert lwr.passed, [c for c in lwr.checks if not c.passed]
    # The point masses have no joints and get no arm check.
    assert "arms" not in point.metrics and point.runs["on"].joint_angles is None
    assert len(lwr.checks) == len(point.checks) + 1


def test_fig6_with_the_arms_planned_coupling_lowers_the_internal_force():
    # 1 s of the carry: too short for the force term's and the ILC's claims (they act through
    # the DMPs' 0.2 1/s pole), which test_experiments.py checks on the whole carry.
    short = {"duration": 1.0, "min_force_reduction_pct": 0.0, "min_ilc_factor": 1.0}
    lwr = fig6_forces.run(robot="lwr", **short)
    point = fig6_forces.run(robot="point", **short)
    off, pl, me = (lwr.metrics[k] for k in ("off", "planned", "measured"))
    # The squeeze is K Delta / 2 of the plans' disagreement, the same for both robots.
    assert off["peak_internal_force_N"] == pytest.approx(
        point.metrics["off"]["peak_internal_force_N"], rel=0.1
    )
    assert off["peak_internal_force_N"] > 0.5
    assert pl["peak_reduction_pct"] > 80 and pl["rms_reduction_pct"] > 80
    # Through the rigid beam the measured distance stays d12: no reduction from it.
    assert abs(me["peak_reduction_pct"]) < 5
    assert_arms_inside_limits(lwr)
    assert lwr.passed, [c for c in lwr.checks if not c.passed]


def test_fig5_with_the_arms_runs_in_phase_while_cooperating():
    r = fig5_sync.run(robot="lwr", **FIG5_SHORT)
    assert r.metrics["sync"]["max_phase_difference_cooperating_rad"] < 0.05
    assert r.checks[0].passed
    assert_arms_inside_limits(r)
    # Bases beside each grip's stroke along x: 0.48 m to its right (-y), 0.5 m below.
    np.testing.assert_allclose(
        r.metrics["arms"]["arm_bases_m"], [[0.0, -0.48, -0.5], [0.5, -0.48, -0.5]], atol=1e-12
    )


@pytest.mark.slow
@pytest.mark.parametrize("module", [fig4_push, fig5_sync, fig6_forces], ids=lambda m: m.NAME)
def test_full_length_experiments_show_the_same_effects_with_the_arms(module):
    lwr, point = module.run(robot="lwr"), module.run(robot="point")
    assert point.passed and lwr.passed, [c for c in lwr.checks if not c.passed]
    # Every claim of the point masses is also one of the arms (plus the arms' own last check).
    assert [c.claim for c in lwr.checks[:-1]] == [c.claim for c in point.checks]
    assert_arms_inside_limits(lwr)
    if module is fig5_sync:
        m = lwr.metrics["sync"]
        assert m["min_phase_difference_release_to_return_rad"] > 0.5
        assert np.isfinite(m["resync_time_s"]) and m["final_phase_difference_rad"] < 0.05
        assert not np.isfinite(lwr.metrics["paper"]["resync_time_s"])


def test_the_robot_is_checked_like_any_parameter():
    with pytest.raises(coopdmp.ConfigError, match="^fig4.robot: expected one of 'point', 'lwr'"):
        fig4_push.run(robot="kuka")
    with pytest.raises(coopdmp.ConfigError, match="^fig6.robot: expected a string"):
        fig6_forces.params(robot=1)
    assert fig5_sync.params(robot="lwr")["robot"] == "lwr"
    # fig2 is analytic: it has no robot.
    with pytest.raises(coopdmp.ConfigError, match="^fig2.robot: expected one of the keys"):
        fig2_equilibria.params(robot="lwr")


def reproduce(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "coopdmp", "reproduce", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_cli_robot_flag_parses_and_defaults_to_point():
    from coopdmp.cli import build_parser

    parser = build_parser()
    assert parser.parse_args(["reproduce"]).robot == "point"
    assert parser.parse_args(["reproduce", "fig4", "--robot", "lwr"]).robot == "lwr"


def test_cli_robot_lwr_writes_to_its_own_folder_and_records_the_robot(tmp_path):
    cfg = tmp_path / "short.json"
    cfg.write_text(json.dumps({"fig2": {"duration": 12.0}, "fig6": {
        "duration": 0.5, "min_force_reduction_pct": 0.0, "ilc_repetitions": 2, "min_ilc_factor": 1.0}}))
    out = tmp_path / "out"
    r = reproduce("fig2", "fig6", "--robot", "lwr", "--config", str(cfg), "--out", str(out),
                  cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    # Beside the point masses' results, not over them.
    assert not (out / "metrics.json").exists()
    assert (out / "lwr" / "fig6.png").stat().st_size > 10_000
    metrics = json.loads((out / "lwr" / "metrics.json").read_text())
    assert metrics["robot"] == "lwr" and metrics["passed"] is True
    fig6, fig2 = metrics["experiments"]["fig6"], metrics["experiments"]["fig2"]
    assert fig6["robot"] == "lwr" and fig6["params"]["robot"] == "lwr"
    assert fig6["metrics"]["arms"]["min_joint_limit_margin_deg"] >= 5.0
    assert any(c["claim"].startswith("the arms stay") for c in fig6["checks"])
    assert fig2["robot"] is None and "robot" not in fig2["params"]
    assert any("Analytic" in n for n in fig2["notes"])
    assert "robot: lwr" in r.stdout


def test_cli_robot_lwr_skips_an_experiment_that_names_only_point_masses(tmp_path, monkeypatch, capsys):
    # Every experiment runs with the arms today; one that left them out (ROBOTS without 'lwr')
    # would be skipped with its ROBOT_NOTE, and the metrics would say so.
    from coopdmp import cli

    monkeypatch.setattr(fig4_push, "ROBOTS", ("point",))
    monkeypatch.setattr(fig4_push, "ROBOT_NOTE", "a restriction for this test", raising=False)
    cfg = tmp_path / "short.json"
    cfg.write_text(json.dumps({"fig2": {"duration": 12.0}}))
    out = tmp_path / "out"
    rc = cli.main(["reproduce", "fig2", "fig4", "--robot", "lwr", "--config", str(cfg), "--out", str(out), "--quiet"])
    printed = capsys.readouterr().out
    assert rc == 0, printed
    assert "note: fig4 skipped with --robot lwr: runs with --robot point only (a restriction" in printed
    assert "1 experiment(s)" in printed
    assert not (out / "lwr" / "fig4.png").exists()
    metrics = json.loads((out / "lwr" / "metrics.json").read_text())
    assert set(metrics["experiments"]) == {"fig2"} and metrics["passed"] is True
    assert metrics["skipped"]["fig4"] == "runs with --robot point only (a restriction for this test)"


@pytest.mark.parametrize(
    "args,config,message",
    [
        (["--robot", "kuka"], None, "argument --robot: invalid choice: 'kuka'"),
        (
            ["fig4", "--robot", "lwr"],
            '{"fig4": {"robot": "point"}}',
            "--config: fig4.robot: expected the robot from --robot, not from the file, got 'point'",
        ),
    ],
)
def test_cli_bad_robot_options_are_refused_before_anything_runs(tmp_path, args, config, message):
    extra = []
    if config is not None:
        cfg = tmp_path / "c.json"
        cfg.write_text(config)
        extra = ["--config", str(cfg)]
    r = reproduce(*args, *extra, "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert r.returncode == 2
    assert message in r.stderr
    assert not (tmp_path / "o").exists()
