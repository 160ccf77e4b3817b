"""Saving and loading from Python: files replay bit for bit, and foreign, truncated or edited
files raise ConfigError naming the JSON path (the parsing is Rust's; tests/io.rs covers every
field)."""

import json
import math

import numpy as np
import pytest

import coopdmp
from coopdmp import (
    ConfigError,
    CooperativeTeam,
    CoopDmpError,
    DiscreteDMP,
    Formation,
    InvalidArgumentError,
    PeriodicDMP,
)


def demo_2d(offset=0.1, samples=501):
    t = np.linspace(0.0, 2.0, samples)
    u = t / 2.0
    mj = 10 * u**3 - 15 * u**4 + 6 * u**5
    y = np.column_stack([offset + 0.5 * mj, -0.2 + 0.3 * mj + 0.1 * np.sin(np.pi * u) ** 3])
    return t, y


def fitted(regression="ridge", offset=0.1):
    dmp = DiscreteDMP(2, 30, formulation="pastor2009")
    dmp.fit(*demo_2d(offset), regression=regression)
    return dmp


def assert_same_rollouts(a, b, **kw):
    ra, rb = a.rollout(**kw), b.rollout(**kw)
    for name in ("t", "x", "v", "a", "phase"):
        np.testing.assert_array_equal(getattr(ra, name), getattr(rb, name), err_msg=name)


@pytest.mark.parametrize("regression", ["ridge", "lwr", "lwpr"])
def test_discrete_dmps_round_trip_through_a_file(tmp_path, regression):
    dmp = fitted(regression)
    path = tmp_path / "dmp.json"
    coopdmp.save(dmp, path)
    head = json.loads(path.read_text())
    assert (head["format"], head["kind"], head["version"]) == ("coopdmp", "discrete_dmp", 2)
    back = coopdmp.load(path)
    assert isinstance(back, DiscreteDMP) and back.forcing_model == dmp.forcing_model
    assert back.formulation == "pastor2009"
    assert_same_rollouts(back, dmp, dt=0.001, n_steps=2500)
    assert coopdmp.to_json(coopdmp.from_json(coopdmp.to_json(back))) == coopdmp.to_json(back)


def test_periodic_dmps_and_formations_round_trip():
    t = np.linspace(0, 3, 600)
    y = np.column_stack([np.sin(2 * math.pi * t), 0.3 * np.cos(4 * math.pi * t)])
    p = PeriodicDMP(2, omega=2 * math.pi)
    p.fit(t, y)
    p.amplitude = [1.5, 0.5]
    back = coopdmp.from_json(coopdmp.to_json(p))
    assert isinstance(back, PeriodicDMP) and back.omega == p.omega
    assert_same_rollouts(back, p, dt=0.001, n_steps=3000)
    f = Formation.from_edges(3, 2, [(0, 1, 0.4, 1.0), (1, 2, 0.5, 0.5), (0, 2, 0.3, 2.0)])
    g = coopdmp.from_json(coopdmp.to_json(f))
    assert isinstance(g, Formation) and g.edges == f.edges


def test_team_configurations_round_trip(tmp_path):
    dmps = [fitted("ridge", 0.0), fitted("lwpr", 0.45)]
    formation = Formation.from_edges(2, 2, [(0, 1, 0.45, 1.0)])
    team = CooperativeTeam(dmps, formation, kappa=5.0)
    coopdmp.save(team, tmp_path / "team.json")
    back = coopdmp.load(tmp_path / "team.json")
    assert isinstance(back, CooperativeTeam) and back.kind == "discrete"
    np.testing.assert_array_equal(back.kappa, team.kappa)
    ra, rb = team.rollout(dt=0.001, n_steps=2000), back.rollout(dt=0.001, n_steps=2000)
    np.testing.assert_array_equal(ra.x, rb.x)
    np.testing.assert_array_equal(ra.coupling, rb.coupling)


def test_foreign_truncated_and_edited_files_raise_config_errors(tmp_path):
    text = coopdmp.to_json(fitted("lwpr"))
    doc = json.loads(text)

    def edited(change):
        d = json.loads(text)
        change(d)
        return json.dumps(d)

    with pytest.raises(ConfigError, match="^version: expected 1 to 2 \\(the schema versions"):
        coopdmp.from_json(edited(lambda d: d.update(version=3)))
    with pytest.raises(ConfigError, match="^format: "):
        coopdmp.from_json(edited(lambda d: d.update(format="pickle")))
    with pytest.raises(ConfigError, match="^kind: "):
        coopdmp.from_json(edited(lambda d: d.update(kind="robot")))
    with pytest.raises(ConfigError, match="^\\(document\\): expected a JSON document"):
        coopdmp.from_json(text[: len(text) // 3])
    with pytest.raises(ConfigError, match="^transformation.alpha: expected a finite number"):
        coopdmp.from_json(edited(lambda d: d["transformation"].update(alpha=None)))
    with pytest.raises(ConfigError, match="^goal\\[0\\]"):
        coopdmp.from_json(edited(lambda d: d["goal"].__setitem__(0, "x")))
    with pytest.raises(ConfigError, match="^forcing.models\\[1\\].fields\\[0\\].m"):
        coopdmp.from_json(edited(lambda d: d["forcing"]["models"][1]["fields"][0].update(m=-1)))
    path = tmp_path / "bad.json"
    path.write_text(text[:-10])
    with pytest.raises(ConfigError):
        coopdmp.load(path)
    assert issubclass(ConfigError, CoopDmpError) and issubclass(ConfigError, ValueError)
    assert doc["kind"] == "discrete_dmp"


def test_only_coopdmp_objects_can_be_saved(tmp_path):
    with pytest.raises(InvalidArgumentError, match="^obj: expected a DiscreteDMP"):
        coopdmp.to_json({"not": "a dmp"})
    with pytest.raises(InvalidArgumentError):
        coopdmp.save(3.0, tmp_path / "x.json")
    assert not (tmp_path / "x.json").exists()
