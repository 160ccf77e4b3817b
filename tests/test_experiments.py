"""The paper's claims as numbers (coopdmp.experiments), and `coopdmp reproduce` end to end.

Runs are shortened where the claim does not need the full length; the whole file takes a few
seconds with a debug build.
"""

import json
import subprocess
import sys

import numpy as np
import pytest

import coopdmp
from coopdmp.experiments import EXPERIMENTS, fig2_equilibria, fig4_push, fig5_sync, fig6_forces


@pytest.fixture(scope="module")
def fig4():
    return fig4_push.run(duration=8.0)


@pytest.fixture(scope="module")
def fig5():
    return fig5_sync.run()


@pytest.fixture(scope="module")
def fig6():
    return fig6_forces.run(duration=10.0)


def test_fig4_cooperation_keeps_the_formation_under_a_push(fig4):
    on, off = fig4.metrics["on"], fig4.metrics["off"]
    # Without cooperation the push (10 N, K = 160 N/m) stretches the formation by centimetres.
    assert off["max_error_during_push_m"] > 0.03
    # With cooperation the error during and after the push is at least 10x smaller ...
    for what in (
        "max_error_during_push_m",
        "rms_error_during_push_m",
        "max_error_after_push_m",
        "rms_error_after_push_m",
    ):
        assert on[what] < 0.1 * off[what], what
    # ... because manipulator 1 follows (Fig. 4), while without cooperation it does not move.
    assert on["other_manipulator_response_m"] > 0.01
    assert off["other_manipulator_response_m"] == 0.0
    assert on["settle_time_after_push_s"] < off["settle_time_after_push_s"]
    assert fig4.passed


def test_fig5_resynchronises_after_cooperation_returns_and_not_before(fig5):
    m, p = fig5.metrics["sync"], fig5.params
    thr = p["sync_threshold"]
    assert m["max_phase_difference_cooperating_rad"] < thr
    # Out of phase from the release until cooperation returns ...
    assert m["min_phase_difference_release_to_return_rad"] > 10 * thr
    # ... and back in phase afterwards, oscillating at full amplitude.
    assert np.isfinite(m["resync_time_s"])
    assert p["coop_on_t"] + m["resync_time_s"] < p["duration"]
    assert min(m["final_amplitudes_m"]) > 1.8 * p["amplitude"]
    d = fig5.runs["phase_difference"]["sync"]
    t = fig5.runs["sync"].t
    assert np.all(np.abs(d[(t >= p["hold_t1"]) & (t < p["coop_on_t"])]) > thr)
    # The paper's equations alone (sync = 0) never bring the phases back together.
    paper = fig5.metrics["paper"]
    assert not np.isfinite(paper["resync_time_s"])
    assert paper["final_phase_difference_rad"] > 1.0
    assert fig5.passed


def test_fig6_cooperation_from_the_plans_lowers_the_internal_force(fig6):
    off, pl, me = (fig6.metrics[k] for k in ("off", "planned", "measured"))
    # Manipulator 2's demonstration ends 3 cm further out: K * 0.03 / 2 = 2.4 N at rest.
    assert off["final_internal_force_N"] == pytest.approx(160 * 0.03 / 2, rel=0.02)
    assert pl["peak_reduction_pct"] > 80 and pl["rms_reduction_pct"] > 90
    # At rest eq (20) shrinks the planned length error by 1 + 2 kappa / beta = 2001.
    assert abs(pl["final_internal_force_N"]) < 0.01
    # Coupling from the measured grips cannot see the violation through a rigid beam.
    assert abs(me["peak_reduction_pct"]) < 5
    assert fig6.passed


def test_fig6_the_force_term_and_its_ilc_lower_the_internal_force(fig6):
    off, fo, il = (fig6.metrics[k] for k in ("off", "force", "ilc"))
    # At rest the force term shifts each plan by kappa_F F / beta towards the other, so the
    # stretch K Delta / 2 settles at (K Delta / 2) / (1 + K kappa_F / beta) = 2.4 N / 5, from
    # above, with the DMPs' slow pole beta / tau = 0.2 1/s: within 10 % 10 s into the run (the
    # equilibrium itself is checked exactly in tests/force_coupling.rs).
    kappa_f, k, beta = fig6.params["force_gain"], 160.0, 0.01
    want = off["final_internal_force_N"] / (1 + k * kappa_f / beta)
    assert want < fo["final_internal_force_N"] < 1.1 * want
    assert fo["peak_reduction_pct"] >= 50
    peaks = il["peak_by_repetition_N"]
    assert len(peaks) == 6 and all(b < a for a, b in zip(peaks, peaks[1:]))
    assert peaks[5] <= peaks[0] / 5
    # The first repetition has nothing learned: it is the force-term run, bit for bit.
    assert peaks[0] == fo["peak_internal_force_N"]


def test_fig2_equilibria_match_eq20():
    r = fig2_equilibria.run(duration=20.0)
    two, three = r.metrics["two_agents"], r.metrics["three_agents"]
    np.testing.assert_allclose(two["undesired_found_m"], [[2 / 3, 0], [1 / 3, 0]], atol=1e-9)
    assert two["undesired_eq20_residual_m"] < 1e-9
    assert two["undesired_stability"] == "saddle"
    assert two["swapped_start_end_vs_undesired_m"] < 1e-3
    assert two["off_line_start_end_vs_goals_m"] < 1e-3
    assert three["n_undesired"] >= 1 and three["undesired_eq20_residual_m"] < 1e-9
    assert r.passed


def test_overrides_change_one_parameter_and_bad_ones_are_config_errors():
    stronger = fig4_push.run(duration=5.0, push_force=[0.0, 20.0])
    assert stronger.params["push_force"] == [0.0, 20.0]
    assert stronger.metrics["off"]["max_error_during_push_m"] > 0.08
    with pytest.raises(coopdmp.ConfigError, match="^fig4.push_forc: expected one of the keys"):
        fig4_push.run(push_forc=1.0)
    with pytest.raises(coopdmp.ConfigError, match=r"^fig4.push_force: expected a list of 2"):
        fig4_push.run(push_force=3.0)
    with pytest.raises(coopdmp.ConfigError, match="^fig5.sync: expected a number"):
        fig5_sync.run(sync="strong")
    with pytest.raises(coopdmp.ConfigError, match="^fig4.push_agent: expected an integer, got 0.9"):
        fig4_push.params(push_agent=0.9)
    with pytest.raises(coopdmp.ConfigError, match="^fig4.push_agent: expected one of 0, 1, got 2"):
        fig4_push.params(push_agent=2)
    assert fig4_push.params(n_basis=40.0)["n_basis"] == 40
    with pytest.raises(
        coopdmp.ConfigError, match="^fig5.duration: expected a value > fig5.coop_on_t"
    ):
        fig5_sync.run(duration=20.0)
    with pytest.raises(coopdmp.ConfigError, match="^fig4.push_t1: expected a value > fig4.push_t0"):
        fig4_push.params(push_t0=5.0)
    with pytest.raises(coopdmp.ConfigError, match="^fig6.gravity: expected true or false"):
        fig6_forces.run(gravity=1)


def test_summaries_are_json(fig6):
    s = json.loads(json.dumps(fig6.summary()))
    assert s["passed"] is True and s["name"] == "fig6"
    assert s["checks"][0]["passed"] is True


def reproduce(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "coopdmp", "reproduce", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
    )


# Two ILC repetitions instead of six keep the CLI tests short; the ILC's factor over six
# repetitions is checked above (test_fig6_the_force_term_and_its_ilc_lower_the_internal_force).
FIG6_SHORT = {"duration": 9.0, "ilc_repetitions": 2, "min_ilc_factor": 1.0}
# plate3's claims over its full run are checked in tests/test_experiments_plate3.py.
PLATE3_SHORT = {"duration": 9.0, "ilc_repetitions": 1}
SHORT = {"fig2": {"duration": 15.0}, "fig6": FIG6_SHORT, "plate3": PLATE3_SHORT}


def test_cli_reproduce_writes_figures_metrics_and_a_table(tmp_path):
    cfg = tmp_path / "short.json"
    cfg.write_text(json.dumps(SHORT))
    out = tmp_path / "out"
    r = reproduce(
        "fig2", "fig6", "plate3", "--config", str(cfg), "--out", str(out), "--seed", "3",
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr
    for name in ("fig2", "fig6", "plate3"):
        assert (out / f"{name}.png").stat().st_size > 10_000, name
    assert not (out / "fig4.png").exists()
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["passed"] is True
    assert set(metrics["experiments"]) == {"fig2", "fig6", "plate3"}
    assert "skipped" not in metrics
    assert metrics["experiments"]["fig2"]["params"]["seed"] == 3
    assert metrics["experiments"]["plate3"]["params"]["seed"] == 3
    assert metrics["experiments"]["fig6"]["params"]["duration"] == 9.0
    assert "| peak internal force (N), coupling from plans" in r.stdout
    assert "| peak internal force over the edges (N), measured coupling + force term" in r.stdout
    assert "all claims hold" in r.stdout
    assert "[fig6] 1/6" in r.stderr  # progress


def test_cli_exit_status_1_when_a_claim_is_not_shown(tmp_path):
    cfg = tmp_path / "strict.json"
    cfg.write_text(json.dumps({"fig6": {**FIG6_SHORT, "min_reduction_pct": 99.9}}))
    r = reproduce("fig6", "--config", str(cfg), "--out", str(tmp_path), cwd=tmp_path)
    assert r.returncode == 1
    assert "FAIL: cooperation (planned coupling) lowers" in r.stdout
    assert "claims NOT shown by: fig6" in r.stdout
    assert json.loads((tmp_path / "metrics.json").read_text())["passed"] is False


@pytest.mark.parametrize(
    "args,config,message",
    [
        (["fig3"], None, "EXPERIMENT: expected one of fig2, fig4, fig5, fig6, plate3, rigid, got 'fig3'"),
        (["fig4"], '{"fig4": {"push_forc": 1}}', "fig4.push_forc: expected one of the keys"),
        (["fig4"], '{"fig7": {}}', "--config: expected tables named fig2, fig4, fig5, fig6, plate3, rigid"),
        (["fig4"], "{not json", "--config: expected valid JSON"),
        (["fig4"], '{"fig4": 3}', "--config: expected a table per experiment"),
        (["--seed", "x"], None, "argument --seed: invalid int value"),
    ],
)
def test_cli_bad_options_give_clear_messages(tmp_path, args, config, message):
    extra = []
    if config is not None:
        cfg = tmp_path / "c.json"
        cfg.write_text(config)
        extra = ["--config", str(cfg)]
    r = reproduce(*args, *extra, "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert r.returncode == 2
    assert message in r.stderr
    assert not (tmp_path / "o" / "metrics.json").exists()


def test_cli_config_may_be_toml(tmp_path):
    pytest.importorskip("tomllib")
    cfg = tmp_path / "c.toml"
    cfg.write_text("[fig2]\nduration = 12.0\n")
    r = reproduce("fig2", "--config", str(cfg), "--out", str(tmp_path), "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("/4") == 0  # --quiet: no progress lines
    assert (
        json.loads((tmp_path / "metrics.json").read_text())["experiments"]["fig2"]["params"][
            "duration"
        ]
        == 12.0
    )


def test_every_experiment_is_registered_with_its_plot():
    from coopdmp import plot

    assert set(EXPERIMENTS) == set(plot.FIGURES) == {"fig2", "fig4", "fig5", "fig6", "plate3", "rigid"}
    for module in EXPERIMENTS.values():
        assert set(module.DEFAULTS) >= {"seed"}
        assert len(module.TABLE_COLUMNS) == 2
        if "robot" in module.DEFAULTS:
            # The CLI's --robot: what it may run with, and why not the others.
            assert module.DEFAULTS["robot"] in module.ROBOTS
            assert set(module.ROBOTS) == {"point", "lwr"} or module.ROBOT_NOTE


def test_figures_are_drawn_small(fig4, fig5, fig6, tmp_path):
    from coopdmp import plot

    for name, result in (("fig4", fig4), ("fig5", fig5), ("fig6", fig6)):
        path = plot.FIGURES[name](result, tmp_path / f"{name}.png")
        assert 10_000 < path.stat().st_size < 200_000, name


def test_learning_with_lwpr_as_the_paper_does_shows_the_same_effects():
    r = fig6_forces.run(duration=9.0, regression="lwpr")
    assert r.metrics["planned"]["peak_reduction_pct"] > 50
    assert r.metrics["planned"]["rms_reduction_pct"] > 90
    with pytest.raises(coopdmp.ConfigError, match="^fig4.regression: expected one of 'ridge'"):
        fig4_push.run(regression="lwp")
