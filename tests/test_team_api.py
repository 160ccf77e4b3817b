"""The team API at its edges (issue 16): a time scale that replays a team slower or faster, the
formation error of every recorded row, refusals of unfitted DMPs, warnings about goals and
positions that the formation cannot hold, and one reset vocabulary.

The time scale is checked against the invariance it claims: every equation of the team
(eqs 15-17 with the synchronisation extension) has the form ``tau y' = F(y)`` (the phase
synchronisation and a cooperation ramp are rates, divided by the factor instead), so with every
tau times ``k`` the solution is the unscaled one at time ``t / k``. With rk4 at 1 ms both runs
are accurate to far below the tolerances used, and times are compared on grid points that both
runs sample (no interpolation).
"""

import math
import warnings

import numpy as np
import pytest

import coopdmp
from coopdmp import (
    CooperativeTeam,
    DiscreteDMP,
    Formation,
    FormationWarning,
    InvalidArgumentError,
    LocalAgent,
    NotFittedError,
    PeriodicDMP,
)


def line_dmp(start, goal, scheme="euler"):
    t = np.linspace(0, 1, 201)
    u = t[:, None]
    blend = 10 * u**3 - 15 * u**4 + 6 * u**5 + 0.2 * np.sin(np.pi * u) ** 2
    y = np.asarray(start) + (np.asarray(goal) - np.asarray(start)) * blend
    dmp = DiscreteDMP(2, 20)
    dmp.fit(t, y)
    return dmp


def discrete_team(scheme="rk4"):
    goals = np.array([[1.0, 0.0], [1.0, 0.5], [0.6, 0.3]])
    starts = np.array([[0.0, 0.0], [0.1, 0.45], [-0.2, 0.2]])
    dmps = [line_dmp(s, g) for s, g in zip(starts, goals)]
    f = Formation.from_positions(goals)
    return CooperativeTeam(dmps, f, kappa=5.0, eta=2.0, scheme=scheme)


def periodic_team(scheme="rk4"):
    t = np.arange(0, 4 * np.pi, 0.01)
    dmps = []
    for offset in (0.0, 0.5):
        d = PeriodicDMP.paper(2, 20)
        d.fit(t, np.stack([offset + 0.2 * np.sin(t), 0.1 * np.cos(2 * t)], 1), omega=1.0)
        dmps.append(d)
    f = Formation.from_edges(2, 2, [(0, 1, 0.5, 1.0)])
    team = CooperativeTeam(dmps, f, sync=20.0, phase_mode="shared", scheme=scheme)
    team.phases = [[0.0, 0.0], [0.6, 0.6]]  # out of phase: the synchronisation acts
    return team


# --- 1. time scale ----------------------------------------------------------------------------


@pytest.mark.parametrize("make", [discrete_team, periodic_team], ids=["discrete", "periodic-sync"])
@pytest.mark.parametrize("k", [1.5, 0.5])
def test_a_scaled_team_follows_the_same_paths_in_scaled_time(make, k):
    a, b = make(), make()
    a.rollout(dt=0.001, n_steps=150)  # scale mid-run: from where the team stands
    b.rollout(dt=0.001, n_steps=150)
    b.scale_time(k)
    np.testing.assert_allclose(b.tau, a.tau * k, rtol=1e-15)
    assert b.sync == pytest.approx(a.sync / k, rel=1e-15)
    np.testing.assert_allclose(b.velocities, a.velocities / k, rtol=1e-12, atol=1e-15)
    # Grid points both runs sample: A every p steps, B every q steps, q / p = k.
    p, q = (2, 3) if k == 1.5 else (2, 1)
    ra = a.rollout(dt=0.001, n_steps=600 * p)
    rb = b.rollout(dt=0.001, n_steps=600 * q)
    xa, xb = ra.x[::p], rb.x[::q]
    np.testing.assert_allclose(rb.t[::q] - rb.t[0], k * (ra.t[::p] - ra.t[0]), rtol=1e-9)
    np.testing.assert_allclose(xb, xa, atol=1e-9)
    np.testing.assert_allclose(rb.phase[::q], ra.phase[::p], atol=1e-9)
    np.testing.assert_allclose(rb.v[::q], ra.v[::p] / k, atol=1e-8)
    # Accelerations reach 25 m/s^2 at the start; rk4 at an effective 2 ms (k = 0.5) is good to
    # a few 1e-6 there.
    np.testing.assert_allclose(rb.a[::q], ra.a[::p] / k**2, rtol=1e-6, atol=1e-5)
    # The movement is not trivial: the paths move, and the formation is actually at work.
    assert np.ptp(xa[:, 0, 0]) > 0.05 and np.max(np.abs(ra.coupling)) > 1e-3


def test_scaling_by_two_with_twice_the_step_replays_bit_for_bit():
    # Powers of two scale floating-point numbers exactly: tau * 2 and dt * 2 give the same
    # products in every equation, so the two runs are identical to the last bit.
    a, b = discrete_team("euler"), discrete_team("euler")
    b.scale_time(2.0)
    ra, rb = a.rollout(dt=0.001, n_steps=800), b.rollout(dt=0.002, n_steps=800)
    np.testing.assert_array_equal(rb.x, ra.x)
    np.testing.assert_array_equal(rb.t, 2 * ra.t)
    np.testing.assert_array_equal(rb.v, ra.v / 2)


def test_a_cooperation_ramp_in_progress_is_scaled_with_the_team():
    a, b = discrete_team(), discrete_team()
    for t in (a, b):
        t.set_cooperation(False, ramp=0.4)
    b.scale_time(1.5)
    seen_a = [a.step(0.001) and a.cooperation for _ in range(410)]
    seen_b = [b.step(0.001) and b.cooperation for _ in range(615)]
    np.testing.assert_allclose(seen_b[2::3], seen_a[1::2], atol=1e-12)
    # 0.4 s of ramp for the team, 0.6 s for the one played 1.5 times slower.
    assert seen_a[-1] == 0.0 and seen_b[500] > 0.1 and seen_b[-1] == 0.0


def test_the_default_rollout_length_follows_the_time_scale():
    team = discrete_team()
    n = len(team.rollout())
    team.reset()
    team.scale_time(2.0)
    assert len(team.rollout()) - 1 == 2 * (n - 1)


def test_local_agents_scaled_like_their_team_reproduce_the_scaled_team():
    team = discrete_team("euler")
    team.scale_time(1.3)
    agents = [team.local_agent(i) for i in range(team.n_agents)]
    assert [a.tau for a in agents] == list(team.tau)
    ref = discrete_team("euler")
    solo = [ref.local_agent(i) for i in range(3)]
    for a in solo:
        a.scale_time(1.3)
    for _ in range(300):
        x = np.array([a.position for a in solo])
        for i, a in enumerate(solo):
            a.step(0.001, x[a.neighbours])
        team.step(0.001)
        np.testing.assert_array_equal(np.array([a.position for a in solo]), team.positions)


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, "tau overflows"])
def test_a_bad_time_scale_is_refused_and_changes_nothing(bad):
    team = discrete_team()
    if bad == "tau overflows":
        team.scale_time(1e300)
        bad, match = 1e300, r"^tau of agent 0 times factor: expected a finite value > 0, got inf"
    else:
        match = "^factor: expected a finite value > 0"
    before = coopdmp.to_json(team)
    with pytest.raises(InvalidArgumentError, match=match):
        team.scale_time(bad)
    assert coopdmp.to_json(team) == before


# --- 2. formation error per row ---------------------------------------------------------------


def test_team_rollout_formation_error_is_the_direct_computation_from_the_rows():
    team = discrete_team("euler")
    roll = team.rollout(dt=0.001, n_steps=700)
    fe = roll.formation_error
    assert fe.shape == (len(roll),) and fe.dtype == np.float64
    expect = np.zeros(len(roll))
    for i, j, d, _gain in team.formation.edges:
        r = np.linalg.norm(roll.x[:, i] - roll.x[:, j], axis=1)
        expect = np.maximum(expect, np.abs(r - d) / d)
    np.testing.assert_allclose(fe, expect, rtol=1e-12, atol=1e-15)
    assert fe[0] > 0.05 and fe[-1] < fe[0]  # it starts off the formation and converges to it
    assert fe[-1] == team.formation_error
    assert "formation_error" in roll.to_dict()
    back = coopdmp.from_json(coopdmp.to_json(roll))
    np.testing.assert_array_equal(back.formation_error, fe)


# --- 3. refusals and warnings -----------------------------------------------------------------


def test_a_team_of_unfitted_dmps_is_refused_by_name():
    fitted = line_dmp([0, 0], [1, 0])
    f = Formation.from_edges(2, 2, [(0, 1, 0.5, 1.0)])
    with pytest.raises(NotFittedError, match=r"^dmps\[1\]: expected a fitted DMP"):
        CooperativeTeam([fitted, DiscreteDMP(2, 10)], f)
    with pytest.raises(NotFittedError, match=r"^dmps\[0\]"):
        CooperativeTeam([PeriodicDMP(2), PeriodicDMP(2)], f)
    with pytest.raises(NotFittedError, match=r"^dmp:"):
        LocalAgent(DiscreteDMP(2), 0, f)
    assert issubclass(NotFittedError, InvalidArgumentError)
    with pytest.raises(NotFittedError, match=r"^dmps\[1\]"):
        CooperativeTeam([fitted, DiscreteDMP.paper(2)], f)
    # What the user set up stands: a forcing-free DMP given somewhere to go (a point
    # attractor, eqs 1-2), one fitted to a robot that stays put, one given weights.
    free = DiscreteDMP(2, 1)
    free.reset(start=[0.0, 0.5], goal=[1.0, 0.5])
    still = DiscreteDMP(2, 10)
    still.fit(np.linspace(0, 1, 50), np.tile([1.0, 0.5], (50, 1)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for other in (free, still, coopdmp.from_json(coopdmp.to_json(still))):
            CooperativeTeam([fitted, other], f)
    weighted = DiscreteDMP(2, 5)
    weighted.weights = np.ones((2, 5))
    with pytest.warns(FormationWarning):  # accepted; its goal (0, 0) is 1 m from fitted's
        CooperativeTeam([fitted, weighted], f)


def test_goals_that_break_the_formation_warn_naming_the_edge_and_the_mismatch():
    a, b = line_dmp([0, 0], [1, 0]), line_dmp([0, 0.5], [1, 0.7])
    f = Formation.from_edges(2, 2, [(0, 1, 0.5, 1.0)])
    with pytest.warns(FormationWarning, match=r"^goals: edge \(0, 1\) wants a distance of 0\.5 m, "
                      r"the goals are 0\.7 m apart \(mismatch \+2\.000e-1 m\)"):
        team = CooperativeTeam([a, b], f)
    with pytest.warns(FormationWarning, match=r"edge \(0, 1\).*mismatch -1\.000e-1 m"):
        team.goals = [[1.0, 0.0], [1.0, 0.4]]
    with pytest.warns(FormationWarning, match="^goals: edge"):
        team.reset(goals=[[0.0, 0.0], [0.0, 0.1]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        team.goals = [[1.0, 0.0], [1.0, 0.5]]  # holds the distance: silent
        team.reset(starts=[[0.0, 0.0], [0.0, 0.5]])
    assert issubclass(FormationWarning, coopdmp.CoopDmpWarning)
    assert issubclass(coopdmp.CoopDmpWarning, UserWarning)


def test_neighbours_at_the_same_position_warn_that_their_coupling_has_no_direction():
    a, b = line_dmp([0, 0], [1, 0]), line_dmp([0, 0], [1, 0.5])
    f = Formation.from_edges(2, 2, [(0, 1, 0.5, 1.0)])
    with pytest.warns(FormationWarning, match=r"^positions: agents 0 and 1 .*same position"):
        team = CooperativeTeam([a, b], f)
    np.testing.assert_array_equal(team.coupling, 0.0)
    with pytest.warns(FormationWarning, match="same position"):
        team.reset(starts=[[0.2, 0.2], [0.2, 0.2]])


# --- 4. one reset vocabulary ------------------------------------------------------------------


def test_reset_takes_start_and_goal_and_y0_is_a_deprecated_alias():
    a, b = line_dmp([0, 0], [1, 0]), line_dmp([0, 0], [1, 0])
    a.reset(start=[0.2, 0.1], goal=[0.8, 0.0])
    with pytest.warns(DeprecationWarning, match=r"y0= is deprecated; use start="):
        b.reset(y0=[0.2, 0.1], goal=[0.8, 0.0])
    np.testing.assert_array_equal(a.rollout().x, b.rollout().x)
    with pytest.raises(InvalidArgumentError, match="^start: expected start alone"):
        a.reset(start=[0.0, 0.0], y0=[0.0, 0.0])
    p = PeriodicDMP(1)
    with pytest.warns(DeprecationWarning):
        p.reset(y0=[0.3])
    assert p.position[0] == 0.3
