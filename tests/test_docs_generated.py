"""docs/reproduce.md is rendered from its template and the kept metrics (docs/generate.py), so
its numbers cannot drift from the runs: the committed file must be the rendering, every
placeholder must resolve, and the kept metrics must be runs in which every claim held.
(.ci/run also reruns `coopdmp reproduce` and checks the kept metrics against the fresh ones.)"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def generator():
    spec = importlib.util.spec_from_file_location("docs_generate", ROOT / "docs" / "generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_committed_report_is_the_rendering_of_its_template():
    assert generator().main(["--check"]) == 0


def test_every_placeholder_resolves_and_no_brace_is_left():
    gen = generator()
    runs = {k: json.loads(p.read_text()) for k, p in gen.KEPT.items()}
    text = gen.render(runs, gen.TEMPLATE.read_text())
    assert "{{" not in text  # (a JSON example may end in "}}")
    assert text.count("| quantity") >= 5  # the four experiment tables and the comparison


def test_the_kept_runs_held_every_claim_with_the_robot_they_name():
    gen = generator()
    for robot, path in gen.KEPT.items():
        metrics = json.loads(path.read_text())
        assert metrics["robot"] == robot and metrics["passed"] is True
        paper = {"fig2", "fig4", "fig5", "fig6"}
        # fig2 is analytic; every physics experiment runs with either robot.
        assert set(metrics["experiments"]) == paper | {"plate3", "rigid"}
        assert "skipped" not in metrics


def test_a_changed_number_is_caught(tmp_path):
    gen = generator()
    point = json.loads(gen.KEPT["point"].read_text())
    point["experiments"]["fig6"]["metrics"]["planned"]["peak_reduction_pct"] += 1.0
    fresh = tmp_path / "point.json"
    fresh.write_text(json.dumps(point))
    assert gen.main(["--point", str(fresh), "--check-metrics"]) == 1
    assert gen.main(["--check-metrics"]) == 0


def test_last_bits_of_another_machine_pass_and_a_real_change_does_not(tmp_path):
    # glibc's exp/sin/cos differ by CPU in their last bits; the check allows RTOL (1e-6), no more.
    gen = generator()
    point = json.loads(gen.KEPT["point"].read_text())
    m = point["experiments"]["rigid"]["metrics"]["pose"]
    m["peak_internal_moment_Nm"] *= 1 + 1e-9
    fresh = tmp_path / "point.json"
    fresh.write_text(json.dumps(point))
    assert gen.main(["--point", str(fresh), "--check-metrics"]) == 0
    m["peak_internal_moment_Nm"] *= 1 + 1e-4
    fresh.write_text(json.dumps(point))
    assert gen.main(["--point", str(fresh), "--check-metrics"]) == 1
    assert gen.differences({"a": [1.0, "x"]}, {"a": [1.0, "y"]}) == [".a[1]: 'x' vs 'y'"]


def test_the_readme_gives_plate3_the_kept_numbers():
    # README.md is not rendered from the template; its plate3 sentence is held to the kept run.
    import re

    gen = generator()
    m = json.loads(gen.KEPT["point"].read_text())["experiments"]["plate3"]["metrics"]
    text = " ".join((ROOT / "README.md").read_text().split())
    found = re.search(
        r"the force term lowers its peak by (\d+) % against no cooperation and the ILC, after "
        r"(\w+) undisturbed practice carries, by (\d+) % \(the coupling from the measured grips: "
        r"([\d.]+) %\)",
        text,
    )
    assert found, "README.md: the plate3 sentence is gone or reworded"
    words = {"one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6}
    assert int(found[1]) == round(m["force"]["peak_reduction_pct"])
    assert words[found[2]] == m["ilc"]["repetitions"]
    assert int(found[3]) == round(m["ilc"]["peak_reduction_pct"])
    assert found[4] == f"{m['measured']['peak_reduction_pct']:.1f}"
