"""coopdmp.rollout_many: a parameter sweep in one call must give the bits of the one-by-one
rollouts whatever the thread count, report a failing item by its index while the others finish,
and refuse bad arguments before any item moves (the core's own tests: tests/batch.rs)."""

import numpy as np
import pytest

import coopdmp
from coopdmp import (
    CooperativeTeam,
    DiscreteDMP,
    DivergenceError,
    Formation,
    InvalidArgumentError,
    PeriodicDMP,
    Rollout,
    TeamRollout,
    rollout_many,
)

FIELDS = ("t", "x", "v", "a", "phase", "coupling")


def line_dmp(start, goal, duration=2.0):
    t = np.linspace(0, duration, 201)
    u = (t / duration)[:, None]
    blend = 10 * u**3 - 15 * u**4 + 6 * u**5
    dmp = DiscreteDMP(2, 20)
    dmp.fit(t, np.asarray(start) + (np.asarray(goal) - np.asarray(start)) * blend)
    return dmp


def sweep_team(k):
    """Team k of a sweep: its kappa, eta, goals and starts all depend on k."""
    goals = np.array([[1.0 + 0.1 * k, 0.0], [1.0 + 0.1 * k, 0.5]])
    dmps = [line_dmp([0, 0], goals[0]), line_dmp([0, 0.5], goals[1])]
    team = CooperativeTeam(
        dmps, Formation.from_positions(goals, edges=[(0, 1)]), kappa=1.0 + k, eta=0.5 * k
    )
    team.reset(starts=[[0.0, 0.02 * k], [0.0, 0.6]])
    return team


def sweep(m):
    return [sweep_team(k) for k in range(m)]


def same_bits(a, b, fields=FIELDS):
    return all(getattr(a, f).tobytes() == getattr(b, f).tobytes() for f in fields)


@pytest.fixture(scope="module")
def sequential():
    return [team.rollout(dt=1e-3, duration=1.5) for team in sweep(11)]


def test_the_sweep_items_differ_so_a_mix_up_would_show(sequential):
    assert all(not same_bits(sequential[0], r) for r in sequential[1:])


# M = 11 is a multiple of none of these thread counts: blocks of unequal sizes.
@pytest.mark.parametrize("threads", [1, 2, 3, 7, 64, None])
def test_records_are_the_bits_of_one_by_one_rollouts_for_any_thread_count(sequential, threads):
    teams = sweep(11)
    out = rollout_many(teams, dt=1e-3, duration=1.5, threads=threads)
    assert isinstance(out, list) and len(out) == 11
    for r, s in zip(out, sequential):
        assert isinstance(r, TeamRollout) and r.x.shape == (1501, 2, 2)
        assert same_bits(r, s)
    # Left at their end state, as one-by-one rollouts leave them.
    assert all(team.time == pytest.approx(1.5) for team in teams)


def periodic_dmp():
    dmp = PeriodicDMP(1, 10)
    dmp.weights = np.cos(np.arange(10.0))[None, :]
    return dmp


def test_each_item_defaults_to_its_own_duration_and_kinds_may_be_mixed():
    def items():
        return [
            line_dmp([0, 0], [1, 1], duration=0.5),
            sweep_team(2),
            line_dmp([0, 0], [1, 1], duration=1.2),
            periodic_dmp(),
        ]

    expected = [item.rollout() for item in items()]
    out = rollout_many(items(), threads=np.int64(2))
    assert [type(r) for r in out] == [Rollout, TeamRollout, Rollout, Rollout]
    period = 2 * np.pi / periodic_dmp().omega
    assert [len(r) for r in out] == [501, 2001, 1201, round(period / 1e-3) + 1]
    for r, e in zip(out, expected):
        fields = FIELDS if isinstance(r, TeamRollout) else FIELDS[:-1]
        assert same_bits(r, e, fields)


def diverging_team():
    team = sweep_team(3)
    team.kappa = 1e9  # the largest GAIN_RANGE allows: the state leaves MAX_STATE within steps
    return team


def test_a_diverging_item_raises_with_its_index_after_the_others_finish(sequential):
    teams = sweep(6)
    teams[4] = diverging_team()
    with pytest.raises(DivergenceError, match=r"^items\[4\]: diverged at step") as info:
        rollout_many(teams, dt=1e-3, duration=1.5, threads=3)
    err = info.value
    assert err.index == 4 and err.agent in (0, 1)
    with pytest.raises(DivergenceError) as alone:
        diverging_team().rollout(dt=1e-3, duration=1.5)
    assert (err.step, err.what) == (alone.value.step, alone.value.what)
    assert same_bits(err.record, alone.value.record)
    assert len(err.results) == 6 and err.results[4] is err
    for i in (0, 1, 2, 3, 5):
        assert same_bits(err.results[i], sequential[i])
    assert all(t.time == pytest.approx(1.5) for i, t in enumerate(teams) if i != 4)


def test_return_exceptions_puts_each_failure_in_its_place(sequential):
    teams = sweep(5)
    teams[0], teams[3] = diverging_team(), diverging_team()
    out = rollout_many(teams, dt=1e-3, duration=1.5, return_exceptions=True)
    assert [type(r).__name__ for r in out] == [
        "DivergenceError", "TeamRollout", "TeamRollout", "DivergenceError", "TeamRollout"
    ]
    assert (out[0].index, out[3].index) == (0, 3)
    assert str(out[3]).startswith("items[3]: ")
    for i in (1, 2, 4):
        assert same_bits(out[i], sequential[i])


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"dt": 0.0}, r"^dt: expected a finite value > 0, got 0"),
        ({"dt": float("nan")}, r"^dt: expected a finite value > 0, got NaN"),
        ({"dt": -1e-3}, r"^dt: expected a finite value > 0"),
        ({"duration": -1.0}, r"^duration: expected a finite value >= 0 \(s\), got -1"),
        ({"duration": float("nan")}, r"^duration: expected a finite value >= 0 \(s\), got NaN"),
        ({"duration": float("inf")}, r"^duration: expected a finite value >= 0 \(s\), got inf"),
        ({"n_steps": 10, "duration": 1.0}, r"^n_steps: expected either n_steps or duration"),
        ({"n_steps": -1}, r"^n_steps: expected a non-negative count, got -1"),
        ({"n_steps": 2**40}, r"^n_steps: expected a batch recording at most"),
        ({"threads": 0}, r"^threads: expected an integer in 1..=1024, or None for all cores, got 0"),
        ({"threads": -2}, r"^threads: expected an integer in 1..=1024.*got -2"),
        ({"threads": 1025}, r"^threads: expected an integer in 1..=1024.*got 1025"),
        ({"threads": 1.5}, r"^threads: expected an integer in 1..=1024.*got 1.5"),
        ({"threads": "2"}, r"^threads: expected an integer in 1..=1024.*got '2'"),
    ],
)
def test_bad_arguments_are_refused_before_any_item_moves(kwargs, match):
    teams = sweep(3)
    with pytest.raises(InvalidArgumentError, match=match):
        rollout_many(teams, **kwargs)
    assert all(t.time == 0.0 for t in teams)


def test_a_batch_too_large_in_all_is_refused_though_each_item_fits():
    teams = sweep(3)
    per_row = 1 + 5 * 2 * 2
    each = coopdmp.MAX_RECORD_VALUES // per_row // 2
    with pytest.raises(InvalidArgumentError, match=r"^n_steps: .*every item together"):
        rollout_many(teams, n_steps=each)
    assert all(t.time == 0.0 for t in teams)


@pytest.mark.parametrize(
    "items, match",
    [
        ([], r"^items: expected at least one CooperativeTeam, DiscreteDMP or PeriodicDMP, got an empty list"),
        (3, r"^items: expected a list of CooperativeTeam, DiscreteDMP or PeriodicDMP objects, got 'int'"),
        (None, r"^items: expected a list of .* got 'NoneType'"),
    ],
)
def test_items_that_are_no_list_of_rollables_are_refused(items, match):
    with pytest.raises(InvalidArgumentError, match=match):
        rollout_many(items)


def test_an_item_of_another_type_is_named_by_its_index():
    teams = sweep(2)
    with pytest.raises(InvalidArgumentError, match=r"^items\[2\]: expected a CooperativeTeam, DiscreteDMP or PeriodicDMP, got 'Formation'"):
        rollout_many([*teams, Formation.from_positions([[0.0, 0.0], [1.0, 0.0]])])
    with pytest.raises(InvalidArgumentError, match=r"^items\[1\]: .* got 'str'"):
        rollout_many([teams[0], "team"])
    assert all(t.time == 0.0 for t in teams)


def test_the_same_object_twice_is_refused_clearly_not_as_already_borrowed():
    teams = sweep(3)
    with pytest.raises(
        InvalidArgumentError,
        match=r"^items\[3\]: expected each object once .* got the same 'CooperativeTeam' as items\[1\]",
    ):
        rollout_many([teams[0], teams[1], teams[2], teams[1]])
    dmp = line_dmp([0, 0], [1, 1])
    with pytest.raises(InvalidArgumentError, match=r"^items\[1\]: .* 'DiscreteDMP' as items\[0\]"):
        rollout_many((dmp, dmp))
    assert all(t.time == 0.0 for t in teams) and dmp.time == 0.0
    # A copy is a different object and gives the same bits.
    copy = coopdmp.from_json(coopdmp.to_json(dmp))
    a, b = rollout_many([dmp, copy], duration=0.5)
    assert same_bits(a, b, FIELDS[:-1])


def test_any_iterable_of_items_is_accepted():
    out = rollout_many((t for t in sweep(3)), n_steps=5, threads=1)
    assert [len(r) for r in out] == [6, 6, 6]


def test_max_threads_is_exported():
    assert coopdmp.MAX_THREADS == 1024 and "rollout_many" in coopdmp.__all__
