"""A save is the object's live state (issue 16, data loss): for every setter, set it, save, load,
and the loaded object's rollout equals the original's bit for bit. Regression for the bug where a
team saved the configuration it was built with and lost every change made since."""

import json
import math

import numpy as np
import pytest

import coopdmp
from coopdmp import CooperativeTeam, DiscreteDMP, Formation, LocalAgent, Lwpr, PeriodicDMP

FIELDS = ("t", "x", "v", "a", "phase")


def demo(offset):
    t = np.linspace(0.0, 1.0, 201)
    mj = 10 * t**3 - 15 * t**4 + 6 * t**5
    return t, np.column_stack([offset + 0.5 * mj, -0.2 + 0.3 * mj + 0.1 * np.sin(np.pi * t) ** 3])


def fitted(offset=0.0, regression="ridge"):
    d = DiscreteDMP(2, 15, formulation="pastor2009")
    d.fit(*demo(offset), regression=regression)
    return d


def periodic():
    t = np.linspace(0, 2, 400)
    p = PeriodicDMP(2, 12, omega=2 * math.pi)
    p.fit(t, np.column_stack([np.sin(2 * math.pi * t), 0.3 * np.cos(4 * math.pi * t)]))
    return p


def team():
    f = Formation.from_edges(3, 2, [(0, 1, 0.45, 1.0), (1, 2, 0.45, 1.0), (0, 2, 0.9, 1.0)])
    return CooperativeTeam([fitted(0.0), fitted(0.45, "lwpr"), fitted(0.9, "lwr")], f, kappa=5.0)


def same_rollouts(a, b, fields, **kw):
    ra, rb = a.rollout(**kw), b.rollout(**kw)
    for name in fields:
        np.testing.assert_array_equal(getattr(ra, name), getattr(rb, name), err_msg=name)


def round_trip(obj):
    text = coopdmp.to_json(obj)
    back = coopdmp.from_json(text)
    assert coopdmp.to_json(back) == text, "a loaded object writes the text it came from"
    return back


def test_the_reported_bug_kappa_and_goals_set_after_construction_are_saved(tmp_path):
    t = team()
    t.kappa = 1.0
    new_goals = t.goals + np.array([0.2, -0.1])
    t.goals = new_goals
    coopdmp.save(t, tmp_path / "team.json")
    back = coopdmp.load(tmp_path / "team.json")
    np.testing.assert_array_equal(back.kappa, np.ones((3, 2)))
    np.testing.assert_array_equal(back.goals, new_goals)
    same_rollouts(back, t, FIELDS + ("coupling",), dt=0.001, n_steps=1500)


TEAM_EDITS = {
    "kappa scalar": lambda t: setattr(t, "kappa", 1.0),
    "kappa per DoF": lambda t: setattr(t, "kappa", [[1.0, 2.0], [3.0, 0.0], [9.0, 4.5]]),
    "eta per DoF": lambda t: setattr(t, "eta", [[0.5, 20.0], [0.0, 3.0], [1.0, 1.0]]),
    "goals": lambda t: setattr(t, "goals", t.goals + 0.3),
    "phases": lambda t: setattr(t, "phases", [[0.9, 0.8], [0.7, 0.6], [0.5, 0.4]]),
    "reset": lambda t: t.reset(starts=t.positions + 0.1, goals=t.goals - 0.2),
    "cooperation off": lambda t: t.set_cooperation(False),
    "a ramp in progress": lambda t: (t.set_cooperation(False, ramp=0.4), t.rollout(dt=0.001, n_steps=120)),
    "mid-run": lambda t: t.rollout(dt=0.001, n_steps=600),
    "a measured step": lambda t: t.step(0.001, measured=t.positions + 0.05),
    "time scale": lambda t: (t.rollout(dt=0.001, n_steps=200), t.scale_time(1.7)),
    "time scale mid-ramp": lambda t: (t.set_cooperation(False, ramp=0.4), t.rollout(dt=0.001, n_steps=120),
                                      t.scale_time(0.6)),
}


@pytest.mark.parametrize("edit", sorted(TEAM_EDITS))
def test_every_team_change_survives_a_save(edit):
    t = team()
    TEAM_EDITS[edit](t)
    assert coopdmp.to_json(t) != coopdmp.to_json(team()), "the change is in the file"
    back = round_trip(t)
    for name in ("kappa", "eta", "goals", "positions", "velocities", "phases", "coupling"):
        np.testing.assert_array_equal(getattr(back, name), getattr(t, name), err_msg=name)
    assert (back.cooperation, back.time, back.sync) == (t.cooperation, t.time, t.sync)
    np.testing.assert_array_equal(back.tau, t.tau)
    same_rollouts(back, t, FIELDS + ("coupling",), dt=0.001, n_steps=1000)


def test_team_execution_settings_and_periodic_teams_survive_a_save():
    f = Formation.from_edges(3, 2, [(0, 1, 0.45, 1.0), (1, 2, 0.45, 1.0), (0, 2, 0.9, 1.0)])
    t = CooperativeTeam([fitted(0.0), fitted(0.45), fitted(0.9)], f, phase_mode="shared",
                        alpha_err=2.0, gamma_err=5.0, scheme="rk4", substeps=2)
    t.step(0.001, measured=t.positions - 0.02)
    same_rollouts(round_trip(t), t, FIELDS + ("coupling",), dt=0.001, n_steps=600)
    p = CooperativeTeam([periodic(), periodic()], Formation.from_edges(2, 2, [(0, 1, 0.2, 1.0)]), sync=0.7)
    p.phases = [[0.0, 0.0], [1.1, 1.1]]
    p.rollout(dt=0.001, n_steps=250)
    back = round_trip(p)
    assert back.kind == "periodic" and back.sync == 0.7
    same_rollouts(back, p, FIELDS + ("coupling",), dt=0.001, n_steps=1500)


DMP_EDITS = {
    "goal": lambda d: setattr(d, "goal", [0.9, -0.4]),
    "tau": lambda d: setattr(d, "tau", 2.7),
    "weights": lambda d: setattr(d, "weights", np.sin(np.arange(30.0)).reshape(2, 15) * 30),
    "reset with a velocity": lambda d: d.reset(start=[0.2, 0.1], goal=[0.7, 0.0], velocity=[0.3, -0.1]),
    "mid-run": lambda d: d.rollout(dt=0.001, n_steps=444),
    "another dt": lambda d: (d.step(0.001), d.step(0.0003)),
}


@pytest.mark.parametrize("edit", sorted(DMP_EDITS))
def test_every_dmp_change_survives_a_save(edit):
    d = fitted(0.1, "lwpr")
    DMP_EDITS[edit](d)
    back = round_trip(d)
    same_rollouts(back, d, FIELDS, dt=0.001, n_steps=1200)


def test_a_measured_dmp_step_with_feedback_survives_a_save():
    d = DiscreteDMP(2, 15, alpha_err=3.0, gamma_err=10.0)
    d.fit(*demo(0.1))
    d.step(0.001, measured=[0.3, 0.0])
    same_rollouts(round_trip(d), d, FIELDS, dt=0.001, n_steps=800)


@pytest.mark.parametrize("edit", ["omega", "amplitude", "goal", "mid-run"])
def test_every_periodic_dmp_change_survives_a_save(edit):
    p = periodic()
    {
        "omega": lambda: setattr(p, "omega", 3.3),
        "amplitude": lambda: setattr(p, "amplitude", [0.4, 2.0]),
        "goal": lambda: setattr(p, "goal", [0.1, -0.1]),
        "mid-run": lambda: p.rollout(dt=0.001, n_steps=333),
    }[edit]()
    same_rollouts(round_trip(p), p, FIELDS, dt=0.001, n_steps=1500)


def agent():
    f = Formation.from_edges(3, 2, [(0, 1, 0.45, 1.0), (1, 2, 0.45, 1.0), (0, 2, 0.9, 1.0)])
    return LocalAgent(fitted(0.45, "lwpr"), 1, f, kappa=4.0)


AGENT_EDITS = {
    "as built": lambda a: None,
    "kappa": lambda a: setattr(a, "kappa", [2.0, 7.0]),
    "eta": lambda a: setattr(a, "eta", 3.0),
    "goal": lambda a: setattr(a, "goal", [1.2, 0.3]),
    "phase": lambda a: setattr(a, "phase", [0.5, 0.25]),
    "reset": lambda a: a.reset(start=[0.5, -0.1], goal=[1.0, 0.2]),
    "a measured step": lambda a: a.step(0.001, [[0.1, -0.1], [0.8, 0.0]], measured=[0.47, -0.19]),
    "held": lambda a: (a.step(0.001, [[0.1, -0.1], [0.8, 0.0]]), a.hold()),
    "time scale": lambda a: (a.step(0.001, [[0.1, -0.1], [0.8, 0.0]]), a.scale_time(1.7)),
}


@pytest.mark.parametrize("edit", sorted(AGENT_EDITS))
def test_every_agent_change_survives_a_save(edit):
    a = agent()
    AGENT_EDITS[edit](a)
    b = round_trip(a)
    assert isinstance(b, LocalAgent) and b.neighbours == a.neighbours and b.edges == a.edges
    for k in range(400):
        u = k * 1e-3
        nb = [[0.1 + u, -0.1], [0.8, 0.2 * u]]
        if k == 200 and a.held:
            a.resume()
            b.resume()
        pa, pb = a.step(0.001, nb), b.step(0.001, nb)
        for x, y in zip(pa, pb):
            np.testing.assert_array_equal(x, y)
        np.testing.assert_array_equal(a.coupling, b.coupling)
        np.testing.assert_array_equal(a.phase, b.phase)
        assert (a.time, a.steps, a.held_steps, a.held) == (b.time, b.steps, b.held_steps, b.held)


def test_an_lwpr_model_saves_on_its_own_and_keeps_learning():
    m = Lwpr(w_gen=0.2)
    x = np.linspace(0, 1, 300)
    m.update_batch(x, np.sin(6 * x))
    back = round_trip(m)
    assert isinstance(back, Lwpr) and (back.n_fields, back.n_updates) == (m.n_fields, m.n_updates)
    assert back.params == m.params
    q = np.linspace(-0.2, 1.2, 77)
    for p_, q_ in zip(m.predict(q), back.predict(q)):
        np.testing.assert_array_equal(p_, q_)
    m.update_batch(x[::-1], np.cos(x))
    back.update_batch(x[::-1], np.cos(x))
    for p_, q_ in zip(m.predict(q), back.predict(q)):
        np.testing.assert_array_equal(p_, q_)


def test_loaded_values_pass_the_setters_checks():
    text = coopdmp.to_json(team())

    def edited(change):
        d = json.loads(text)
        change(d)
        return json.dumps(d)

    cases = [
        (lambda d: d["cooperation"]["kappa"][1].__setitem__(0, -1.0), r"^cooperation\.kappa\[1\]\[0\]: expected a number >= 0"),
        (lambda d: d["dmps"][0]["state"]["x"].__setitem__(1, 1e308), r"^dmps\[0\]\.state\.x\[1\]: expected a value with \|v\| <= 1e12"),
        (lambda d: d["dmps"][2]["state"].update(time=-1e308), r"^dmps\[2\]\.state\.time: expected a number >= 0"),
        (lambda d: d["cooperation"]["switch"].update(scale=2.0), r"^cooperation\.switch\.scale: expected a cooperation scale in \[0, 1\]"),
        (lambda d: d["dmps"][1]["transformation"].update(tau=0.0), r"^dmps\[1\]\.transformation\.tau"),
    ]
    for change, message in cases:
        with pytest.raises(coopdmp.ConfigError, match=message):
            coopdmp.from_json(edited(change))


def test_a_team_whose_gains_overflow_the_next_step_saves_loads_and_diverges_the_same():
    """Regression (found by the Dask sweep test): a gain the setter accepts can make outputs
    (kappa c) beyond MAX_STATE. The file holds them; loading must not refuse what the object held,
    and the loaded team fails at the same step with the same record. (kappa = 1e300 did it; since
    GAIN_RANGE the largest kappa, 1e9, does it with agent 0 5 km off its formation.)"""
    t = team()
    t.kappa = 1e9
    t.reset(starts=[[-5e3, 0.0], [0.45, -0.2], [0.9, -0.2]])  # agent 0 off the formation: c != 0
    assert np.abs(json.loads(coopdmp.to_json(t))["dmps"][0]["state"]["extra"]).max() > 1e12
    loaded = round_trip(t)
    with pytest.raises(coopdmp.DivergenceError) as original:
        t.rollout(dt=1e-3, duration=1.0)
    with pytest.raises(coopdmp.DivergenceError) as again:
        loaded.rollout(dt=1e-3, duration=1.0)
    assert (original.value.step, original.value.what) == (again.value.step, again.value.what)
    for f in ("t", "x", "v", "a", "phase", "coupling"):
        assert getattr(original.value.record, f).tobytes() == getattr(again.value.record, f).tobytes()
