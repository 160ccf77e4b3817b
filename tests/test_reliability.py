"""Trying to break coopdmp from Python: property-based tests over the whole API (hypothesis),
determinism, threads, absurd disturbances, and a long coupled periodic run.

The contract under test: every call either returns finite, correctly shaped results or raises a
``coopdmp.CoopDmpError`` (a ValueError); never a crash, a pyo3 PanicException, another exception
type, or NaN in an output. Scalars of the wrong Python type (a str for ``dt``) raise TypeError as
everywhere in Python; everything array-like of any dtype, and every number, follows the contract.

Budgets: every property test runs CI_EXAMPLES examples by default (a few thousand in all) and
has a twin ``..._slow`` with SLOW_EXAMPLES, marked ``slow`` like the one-hour run
(``pytest -m slow``; the default run deselects them).
"""

import math
import threading
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import coopdmp
from coopdmp import CoopDmpError, CooperativeTeam, DiscreteDMP, Formation, PeriodicDMP

CI_EXAMPLES = 400  # per property test, about 4000 in all: well under a minute with a debug build
SLOW_EXAMPLES = 5000
# derandomize: the examples are a fixed function of each test (reproducible in CI and locally).
settings.register_profile(
    "ci",
    max_examples=CI_EXAMPLES,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("ci")


def prop(max_examples=None, **strategies):
    """``@given(**strategies)`` with the CI budget (or ``max_examples``), and a twin
    ``<name>_slow`` marked ``slow`` with the large budget (``pytest -m slow``)."""

    def deco(fn):
        ci = given(**strategies)(fn)
        if max_examples:
            ci = settings(max_examples=max_examples)(ci)
        slow = settings(max_examples=SLOW_EXAMPLES)(given(**strategies)(fn))
        globals()[fn.__name__ + "_slow"] = pytest.mark.slow(slow)
        return ci

    return deco


# --- strategies ---------------------------------------------------------------------------------

NASTY = [0.0, -0.0, 1.0, -1.0, 1e-300, -1e-300, 1e300, -1e300, 1e12, 1e6, math.nan, math.inf, -math.inf]
numbers = st.one_of(
    st.sampled_from(NASTY),
    st.floats(-10, 10, allow_nan=False),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-5, 5),
)
small_ints = st.one_of(st.integers(-3, 6), st.sampled_from([10**9, 2**40, -(2**40)]))
DTYPES = [np.float64, np.float32, np.float16, np.int64, np.int8, np.uint64, bool, object, np.complex128]


@st.composite
def arrays(draw, shape=None):
    """Array-likes of any dtype, of the given shape or a random one (sometimes wrong)."""
    if shape is None or draw(st.integers(0, 5)) == 0:
        shape = tuple(draw(st.lists(st.integers(0, 4), max_size=3)))
    kind = draw(st.integers(0, 9))
    if kind == 0:
        return draw(st.sampled_from(["abc", None, [["x"]], {"a": 1}, 1.5]))
    size = int(np.prod(shape)) if shape else 1
    vals = draw(st.lists(numbers, min_size=size, max_size=size))
    dtype = draw(st.sampled_from(DTYPES))
    a = np.array(vals, dtype=np.float64).reshape(shape)
    with np.errstate(all="ignore"):
        if dtype in (np.int64, np.int8, np.uint64):
            lo = 0 if dtype is np.uint64 else -100
            a = np.nan_to_num(a, nan=0, posinf=0, neginf=0).clip(lo, 100).astype(dtype)
        else:
            a = a.astype(dtype)
    if kind == 1:
        return a.tolist()
    if kind == 2:
        return a.astype(str)
    return a


def finite_arrays(*values):
    for v in values:
        a = np.asarray(v)
        assert a.dtype == np.float64, a.dtype
        assert np.all(np.isfinite(a)), a


def contract(call):
    """Runs ``call``; a coopdmp error is fine, anything else propagates (and fails the test)."""
    try:
        return call()
    except CoopDmpError as e:
        assert str(e), "an error must say what was expected"
        return None


def demo(n_dims, samples=60, periodic=False):
    t = np.linspace(0.0, 4 * np.pi if periodic else 1.0, samples)
    y = np.stack([0.1 * (k + 1) * (np.sin(t) if periodic else t**2) for k in range(n_dims)], 1)
    return t, y


def fitted_discrete(n_dims, n_basis=10):
    d = DiscreteDMP(n_dims, n_basis)
    d.fit(*demo(n_dims))
    return d


def fitted_periodic(n_dims, offset=0.0, n_basis=10):
    d = PeriodicDMP.paper(n_dims, n_basis)
    t, y = demo(n_dims, 200, periodic=True)
    d.fit(t, y + offset, omega=1.0)
    return d


# --- DMPs ---------------------------------------------------------------------------------------

dmp_kwargs = st.fixed_dictionaries(
    {},
    optional={
        "alpha": numbers,
        "beta": numbers,
        "overlap": numbers,
        "alpha_err": numbers,
        "gamma_err": numbers,
        "substeps": small_ints,
        "scheme": st.sampled_from(["euler", "rk4", "bogus"]),
        "phase_mode": st.sampled_from(["per_dof", "shared", ""]),
    },
)


@prop(
    periodic=st.booleans(),
    n_dims=small_ints,
    n_basis=small_ints,
    kw=dmp_kwargs,
    extra=numbers,
)
def test_dmp_constructors_return_a_dmp_or_raise_a_coopdmp_error(periodic, n_dims, n_basis, kw, extra):
    cls = PeriodicDMP if periodic else DiscreteDMP
    kw = dict(kw)
    kw["omega" if periodic else "tau"] = extra
    d = contract(lambda: cls(n_dims, n_basis, **kw))
    if d is not None:
        assert d.n_dims == n_dims and d.weights.shape == (n_dims, n_basis)
        finite_arrays(d.position, d.phase, d.weights)


@prop(
    periodic=st.booleans(),
    n_dims=st.integers(1, 3),
    t=arrays(),
    y=arrays(),
    omega=st.one_of(st.none(), numbers),
    regression=st.sampled_from(["ridge", "lwr", "x"]),
    ridge=numbers,
)
def test_fit_on_random_demos_returns_a_report_or_raises(periodic, n_dims, t, y, omega, regression, ridge):
    d = PeriodicDMP(n_dims, 5) if periodic else DiscreteDMP(n_dims, 5)
    before = d.weights.copy()
    kw = {"omega": omega} if periodic else {}
    rep = contract(lambda: d.fit(t, y, regression=regression, ridge=ridge, **kw))
    if rep is None:
        np.testing.assert_array_equal(d.weights, before)  # a failed fit changes nothing
    else:
        finite_arrays(rep["forcing_rms"], d.weights, d.position, d.goal)


@prop(
    periodic=st.booleans(),
    n_dims=st.integers(1, 3),
    y0=arrays((2,)),
    goal=arrays((2,)),
    velocity=arrays((2,)),
    dt=numbers,
    measured=arrays((2,)),
    n=st.integers(1, 30),
)
def test_reset_and_step_with_random_values(periodic, n_dims, y0, goal, velocity, dt, measured, n):
    d = fitted_periodic(n_dims) if periodic else fitted_discrete(n_dims)
    d2 = DiscreteDMP(2, 5, alpha_err=5.0, gamma_err=100.0)
    for dmp in (d, d2):
        contract(lambda: dmp.reset(start=y0, goal=goal, velocity=velocity))
        for _ in range(n):
            out = contract(lambda: dmp.step(dt, measured=measured))
            if out is None:
                break
            assert all(o.shape == (dmp.n_dims,) for o in out)
            finite_arrays(*out)


@prop(
    periodic=st.booleans(),
    dt=numbers,
    n_steps=st.one_of(st.none(), small_ints, st.sampled_from([10**8, 10**12])),
    duration=st.one_of(st.none(), numbers),
    weights=arrays((2, 5)),
    goal=arrays((2,)),
    tau=numbers,
    amplitude=arrays((2,)),
)
def test_setters_then_rollout(periodic, dt, n_steps, duration, weights, goal, tau, amplitude):
    d = PeriodicDMP(2, 5) if periodic else DiscreteDMP(2, 5)
    contract(lambda: setattr(d, "weights", weights))
    contract(lambda: setattr(d, "goal", goal))
    contract(lambda: setattr(d, "omega" if periodic else "tau", tau))
    if periodic:
        contract(lambda: setattr(d, "amplitude", amplitude))
    if isinstance(n_steps, int) and n_steps > 2000 and n_steps < 10**8:
        n_steps = 2000
    if duration is not None and isinstance(dt, float) and dt > 0 and duration / dt > 2000:
        duration = None if (d.duration if not periodic else d.period) / max(dt, 1e-300) > 2000 else duration
        if duration is None:
            n_steps = 100
    if n_steps is None and duration is None:
        n_steps = 100
    try:
        roll = d.rollout(dt=dt, n_steps=n_steps, duration=duration)
    except coopdmp.DivergenceError as e:
        assert isinstance(e.step, int) and e.step >= 0 and isinstance(e.what, str)
        finite_arrays(e.record.x, e.record.v, e.record.a)
        assert len(e.record) == e.step  # every row before the failing step
        return
    except CoopDmpError:
        return
    assert roll.x.shape == (len(roll), 2) and roll.t.shape == (len(roll),)
    finite_arrays(roll.t, roll.x, roll.v, roll.a, roll.phase)
    assert np.all(np.abs(roll.x) <= coopdmp.MAX_STATE)


lwpr_dicts = st.dictionaries(
    st.sampled_from(
        ["w_gen", "w_prune", "penalty", "init_lambda", "final_lambda", "tau_lambda", "init_d",
         "init_alpha", "norm_in", "meta", "bogus"]
    ),
    st.one_of(numbers, st.booleans(), st.just("x")),
    max_size=4,
)


@prop(
    max_examples=150,
    lwpr=lwpr_dicts,
    duration=st.one_of(st.none(), numbers),
    samples=st.lists(st.tuples(numbers, numbers), max_size=40),
    use_stream=st.booleans(),
)
def test_lwpr_fit_and_streaming_with_random_parameters_and_samples(lwpr, duration, samples, use_stream):
    d = DiscreteDMP(1, 10)
    if use_stream:
        contract(lambda: d.begin_stream(duration, lwpr=lwpr))
        t = 0.0
        for dt, y in samples:
            t = t + (abs(dt) if isinstance(dt, float) and math.isfinite(dt) else 0.01)
            contract(lambda: d.stream_sample(t, [y]))
        rep = contract(lambda: d.end_stream())
    else:
        rep = contract(lambda: d.fit(*demo(1, 40), regression="lwpr", lwpr=lwpr))
    if rep is not None:
        finite_arrays(rep["forcing_rms"])
    try:
        r = d.rollout(dt=0.001, n_steps=200)
        finite_arrays(r.x, r.v, r.a)
    except CoopDmpError:
        pass


# --- formations and equilibria --------------------------------------------------------------------

@st.composite
def edge_lists(draw, n_agents):
    k = draw(st.integers(0, 6))
    return [
        (
            draw(st.one_of(st.integers(-1, max(n_agents, 1)), st.just(2**70))),
            draw(st.integers(-1, max(n_agents, 1))),
            draw(numbers),
            draw(numbers),
        )
        for _ in range(k)
    ]


@prop(n_agents=small_ints, n_dims=small_ints, data=st.data())
def test_formation_from_edges_and_its_methods(n_agents, n_dims, data):
    edges = data.draw(edge_lists(n_agents if isinstance(n_agents, int) and n_agents < 10 else 3))
    f = contract(lambda: Formation.from_edges(n_agents, n_dims, edges))
    if f is None:
        return
    x = data.draw(arrays((n_agents, n_dims)))
    c = contract(lambda: f.coupling(x))
    if c is not None:
        assert c.shape == (n_agents, n_dims)
        finite_arrays(c)
    for method in ("potential", "formation_error"):
        v = contract(lambda: getattr(f, method)(x))
        if v is not None:
            assert math.isfinite(v)
    j = contract(lambda: f.jacobian(x))
    if j is not None:
        finite_arrays(j)
    r = contract(lambda: f.rigidity(x))
    if r is not None:
        assert isinstance(r["rigid"], bool)
    f.laman()


@prop(
    positions=arrays(),
    edges=st.one_of(st.none(), st.lists(st.tuples(st.integers(-1, 4), st.integers(-1, 4)), max_size=6)),
    gain=numbers,
    rigidity=st.sampled_from(["refuse", "warn", "ignore", "nope"]),
)
def test_formation_from_positions(positions, edges, gain, rigidity):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f = contract(lambda: Formation.from_positions(positions, edges=edges, gain=gain, rigidity=rigidity))
    if f is not None:
        assert f.n_agents * f.n_dims == np.asarray(positions, dtype=float).size
    contract(lambda: coopdmp.henneberg_edges(positions))


@prop(
    max_examples=100,
    goals=arrays((3, 2)),
    starts=st.one_of(st.none(), arrays((2, 3, 2))),
    n_starts=st.one_of(st.integers(-2, 6), st.just(10**9)),
    seed=st.one_of(st.none(), st.integers(-5, 2**64 - 1)),
    gains=st.lists(numbers, min_size=4, max_size=4),
    max_iter=st.one_of(st.none(), st.integers(-1, 50), st.just(10**12)),
)
def test_equilibria_with_random_inputs(goals, starts, n_starts, seed, gains, max_iter):
    f = Formation.from_edges(3, 2, [(0, 1, 1.0, 1.0), (1, 2, 1.0, 1.0), (0, 2, 1.0, 1.0)])
    alpha, beta, kappa, tau = gains
    kw = dict(n_starts=n_starts, seed=seed, max_iter=max_iter)
    out = contract(
        lambda: coopdmp.equilibria(f, goals, starts=starts, alpha=alpha, beta=beta, kappa=kappa, tau=tau, **kw)
    )
    for e in out or []:
        assert e["position"].shape == (3, 2)
        finite_arrays(e["position"])
        assert np.all(np.isfinite(e["eigenvalues"]))


# --- teams ----------------------------------------------------------------------------------------

def line_pair(periodic):
    if periodic:
        dmps = [fitted_periodic(2), fitted_periodic(2, offset=0.5)]
        return dmps, Formation.from_edges(2, 2, [(0, 1, 0.5, 1.0)])
    dmps = [fitted_discrete(2), fitted_discrete(2)]
    dmps[1].reset(start=[0.0, 0.5], goal=dmps[0].goal + [0.0, 0.5])
    return dmps, Formation.from_positions([dmps[0].goal, dmps[1].goal], edges=[(0, 1)])


@prop(
    periodic=st.booleans(),
    kappa=st.one_of(st.none(), numbers),
    eta=st.one_of(st.none(), numbers),
    sync=numbers,
    substeps=small_ints,
    measured=arrays((2, 2)),
    dt=numbers,
    goals=arrays((2, 2)),
    phases=arrays((2, 2)),
    kappa_set=st.one_of(numbers, arrays((2, 2))),
    n=st.integers(1, 20),
)
def test_team_constructor_setters_step_and_rollout(
    periodic, kappa, eta, sync, substeps, measured, dt, goals, phases, kappa_set, n
):
    dmps, f = line_pair(periodic)
    team = contract(lambda: CooperativeTeam(dmps, f, kappa=kappa, eta=eta, sync=sync, substeps=substeps))
    if team is None:
        return
    contract(lambda: setattr(team, "goals", goals))
    contract(lambda: setattr(team, "phases", phases))
    contract(lambda: setattr(team, "kappa", kappa_set))
    contract(lambda: team.set_cooperation(bool(n % 2), ramp=dt))
    for _ in range(n):
        out = contract(lambda: team.step(dt, measured=measured))
        if out is None:
            break
        assert all(o.shape == (2, 2) for o in out)
        finite_arrays(*out)
    try:
        roll = team.rollout(dt=dt, n_steps=n * 10)
    except coopdmp.DivergenceError as e:
        finite_arrays(e.record.x, e.record.coupling)
        assert len(e.record) <= e.step and e.agent in (0, 1)  # steps count from the reset
        return
    except CoopDmpError:
        return
    assert roll.x.shape == (n * 10 + 1, 2, 2)
    finite_arrays(roll.x, roll.v, roll.a, roll.phase, roll.coupling)
    try:
        rows = np.broadcast_to(np.asarray(measured, dtype=object), (3, 2, 2))
    except (ValueError, TypeError):
        rows = measured  # not broadcastable: hand it over as it is
    out = contract(lambda: team.rollout(dt=dt, measured=rows))
    if out is not None:
        finite_arrays(out.x, out.coupling)


def test_team_constructor_with_junk():
    dmps, f = line_pair(False)
    for junk in (None, 3, "ab", [None], [dmps[0], "x"], [f, f]):
        with pytest.raises(CoopDmpError):
            CooperativeTeam(junk, f)


# --- divergence -----------------------------------------------------------------------------------

def test_divergence_beyond_max_state_names_step_agent_and_value_and_keeps_the_record():
    d = DiscreteDMP(1, 5)
    d.weights = np.full((1, 5), 1e15)  # an absurd forcing: the state passes 1e12 m, still finite
    with pytest.raises(coopdmp.DivergenceError) as info:
        d.rollout(dt=0.001, n_steps=1000)
    e = info.value
    assert math.isfinite(e.value) and abs(e.value) > coopdmp.MAX_STATE
    assert e.agent == 0 and e.what[0] in "xz" and len(e.record) == e.step
    assert np.all(np.abs(e.record.x) <= coopdmp.MAX_STATE)
    assert f"step {e.step}" in str(e)


def test_inputs_beyond_max_state_are_rejected():
    d = DiscreteDMP(1, 5)
    for call in (lambda: d.reset(start=[2e12]), lambda: d.step(0.001, measured=[1e300])):
        with pytest.raises(coopdmp.InvalidArgumentError, match=r"MAX_STATE"):
            call()


# --- disturbances beyond reason (each bounded in time) ---------------------------------------------

def timed(limit_s):
    def wrap(fn):
        def run(*a, **k):
            t0 = time.perf_counter()
            fn(*a, **k)
            assert time.perf_counter() - t0 < limit_s
        run.__name__ = fn.__name__
        return run
    return wrap


@timed(10.0)
def test_a_measured_position_a_million_metres_away_is_a_clear_error_or_bounded():
    dmps, f = line_pair(False)
    team = CooperativeTeam(dmps, f)
    m = team.positions.copy()
    m[1, 0] = 1e6
    for _ in range(1000):
        try:
            x, v, a = team.step(0.001, measured=m)
        except coopdmp.DivergenceError as e:
            assert e.agent in (0, 1)
            break
        finite_arrays(x, v, a)
        assert np.all(np.abs(x) <= coopdmp.MAX_STATE)
    d = DiscreteDMP(2, 5, alpha_err=10.0, gamma_err=1e4)
    for _ in range(1000):
        finite_arrays(*d.step(0.001, measured=[1e6, -1e6]))


@timed(10.0)
def test_gains_of_1e12_end_in_a_divergence_or_stay_bounded():
    dmps, f = line_pair(False)
    # Beyond GAIN_RANGE they are refused; the largest allowed end in a divergence or stay bounded.
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^kappa: expected a value in \[0, 1e9\] \(GAIN_RANGE\), got 1e12"):
        CooperativeTeam(dmps, f, kappa=1e12)
    team = CooperativeTeam(dmps, f, kappa=1e9, eta=1e9)
    team.reset(starts=[[0.0, 0.0], [0.0, 0.9]])
    try:
        roll = team.rollout(dt=0.001, n_steps=2000)
        finite_arrays(roll.x, roll.coupling)
    except coopdmp.DivergenceError as e:
        finite_arrays(e.record.x)
    for kw in (dict(alpha=1e9), dict(alpha_err=1e9, gamma_err=1e9)):
        d = DiscreteDMP(1, 5, **kw)
        try:
            for _ in range(100):
                finite_arrays(*d.step(0.001, measured=[1.0]))
        except coopdmp.DivergenceError:
            pass


@timed(2.0)
def test_a_rollout_of_1e8_steps_is_refused_at_once():
    for obj in (DiscreteDMP(1, 5), CooperativeTeam(*line_pair(False))):
        with pytest.raises(coopdmp.InvalidArgumentError, match="MAX_RECORD_VALUES"):
            obj.rollout(dt=0.001, n_steps=10**8)
        with pytest.raises(coopdmp.InvalidArgumentError):
            obj.rollout(dt=1e-300, duration=1.0)
    with pytest.raises(coopdmp.InvalidArgumentError, match="substeps"):
        DiscreteDMP(1, 5, substeps=10**12)
    with pytest.raises(coopdmp.InvalidArgumentError, match="n_dims"):
        DiscreteDMP(10**9, 50)


def test_negative_counts_are_coopdmp_errors_not_overflow_errors():
    """Regression: n_dims=-1, n_steps=-1, substeps=-1, seed=-1 raised OverflowError."""
    dmp = DiscreteDMP(1, 5)
    f = Formation.from_edges(2, 1, [(0, 1, 1.0, 1.0)])
    for call in (
        lambda: DiscreteDMP(-1),
        lambda: PeriodicDMP(1, -5),
        lambda: DiscreteDMP.paper(-1),
        lambda: DiscreteDMP(1, 5, substeps=-1),
        lambda: dmp.rollout(n_steps=-1),
        lambda: CooperativeTeam(*line_pair(False), substeps=-2),
        lambda: coopdmp.equilibria(f, [[0.0], [1.0]], seed=-1),
        lambda: coopdmp.equilibria(f, [[0.0], [1.0]], n_starts=-1),
        lambda: coopdmp.equilibria(f, [[0.0], [1.0]], max_iter=-1),
    ):
        with pytest.raises(coopdmp.InvalidArgumentError):
            call()


# --- determinism ----------------------------------------------------------------------------------

def test_two_runs_are_bit_identical_and_stepping_equals_one_rollout():
    for periodic in (False, True):
        a, b = (line_pair(periodic) for _ in range(2))
        ta, tb = CooperativeTeam(*a, sync=1.0 * periodic), CooperativeTeam(*b, sync=1.0 * periodic)
        ra = ta.rollout(dt=0.001, n_steps=3000)
        rb = tb.rollout(dt=0.001, n_steps=3000)
        for k in ("t", "x", "v", "a", "phase", "coupling"):
            assert np.array_equal(getattr(ra, k), getattr(rb, k))
        tc = CooperativeTeam(*line_pair(periodic), sync=1.0 * periodic)
        for i in range(3000):
            x, v, _ = tc.step(0.001)
        assert np.array_equal(x, ra.x[-1]) and np.array_equal(v, ra.v[-1])
        d1 = fitted_periodic(2) if periodic else fitted_discrete(2)
        d2 = fitted_periodic(2) if periodic else fitted_discrete(2)
        r = d1.rollout(dt=0.001, n_steps=2000)
        for i in range(2000):
            x, v, acc = d2.step(0.001)
        assert np.array_equal(x, r.x[-1]) and np.array_equal(v, r.v[-1]) and np.array_equal(acc, r.a[-1])


def run_in_threads(jobs, n_threads):
    results = [None] * len(jobs)
    errors = []

    def worker(idx):
        try:
            results[idx] = jobs[idx]()
        except BaseException as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(len(jobs))]
    for i in range(0, len(threads), n_threads):
        batch = threads[i : i + n_threads]
        for t in batch:
            t.start()
        for t in batch:
            t.join()
    assert not errors, errors
    return results


def rollout_job(periodic, seed):
    def job():
        dmps, f = line_pair(periodic)
        team = CooperativeTeam(dmps, f, sync=1.0 * periodic)
        team.reset(starts=team.positions + 0.01 * seed)
        r = team.rollout(dt=0.001, n_steps=3000)
        d = fitted_discrete(2)
        d.fit(*demo(2, 80 + seed))  # fit releases the GIL too
        return r.x, d.rollout(dt=0.001, n_steps=1000).x

    return job


def test_results_do_not_depend_on_how_many_threads_run_at_the_same_time():
    jobs = [rollout_job(i % 2 == 1, i) for i in range(6)]
    serial = [j() for j in jobs]
    for n_threads in (2, 6):
        parallel = run_in_threads(jobs, n_threads)
        for (a1, a2), (b1, b2) in zip(serial, parallel):
            assert np.array_equal(a1, b1) and np.array_equal(a2, b2)


def test_one_object_shared_by_threads_never_crashes_it_refuses_concurrent_use():
    """pyo3 guards each object with a borrow flag: while one thread is inside a GIL-released
    rollout, another thread calling the same object gets RuntimeError('Already borrowed').
    That is the documented behaviour (one object per thread, or a lock): never a crash, never a
    torn state; every call that runs, runs on a consistent object."""
    team = CooperativeTeam(*line_pair(False))
    dmp = fitted_discrete(2)
    outcomes = []
    lock = threading.Lock()

    def worker(obj):
        for _ in range(20):
            try:
                r = obj.rollout(dt=0.001, n_steps=2000)
                finite_arrays(r.x)
                res = "ok"
            except RuntimeError as e:
                assert "borrow" in str(e).lower(), e
                res = "busy"
            with lock:
                outcomes.append(res)

    threads = [threading.Thread(target=worker, args=(o,)) for o in (team, dmp) * 3]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(outcomes) == 120 and "ok" in outcomes
    # Still consistent afterwards: a reset and a rollout equal a fresh team's.
    team.reset()
    fresh = CooperativeTeam(*line_pair(False))
    assert np.array_equal(team.rollout(n_steps=500).x, fresh.rollout(n_steps=500).x)


# --- long run -------------------------------------------------------------------------------------

def long_run(minutes, chunk_s=60.0, phase_offset=0.0, sync=20.0):
    """A coupled periodic pair (paper preset, Omega = 1 rad/s, kappa = eta = 1, sync on) for
    ``minutes`` simulated minutes at 1 kHz, rolled out chunk by chunk. The demonstrations are
    0.2 m cosines along the line joining the agents (baselines 0 and 0.5 m, d_12 = 0.5 m), so the
    team starts at rest at its DMPs' starts consistently with the demonstration (``Team.reset``
    starts at rest; the paper preset's slow pole, beta = 0.01 1/s, would make any mismatch a
    transient of minutes). Returns the learned amplitude and, per chunk, agent 0's amplitude,
    baseline and period (over whole cycles) and the largest phase difference."""
    t = np.arange(0, 4 * np.pi, 0.001)
    dmps = []
    for offset in (0.0, 0.5):
        d = PeriodicDMP.paper(1, 25)
        d.fit(t, (offset + 0.2 * np.cos(t))[:, None], omega=1.0)
        dmps.append(d)
    # The learned movement: one DMP alone over a few cycles.
    solo = dmps[0].rollout(dt=0.001, n_steps=int(6 * np.pi / 0.001)).x[:, 0]
    learned_amp = 0.5 * (solo.max() - solo.min())
    f = Formation.from_edges(2, 1, [(0, 1, 0.5, 1.0)])
    team = CooperativeTeam(dmps, f, kappa=1.0, eta=1.0, sync=sync)
    if phase_offset:
        team.phases = [[0.0], [phase_offset]]
    rows = []
    steps = int(round(chunk_s / 0.001))
    for _ in range(int(round(minutes * 60 / chunk_s))):
        r = team.rollout(dt=0.001, n_steps=steps)
        x = r.x[1:, 0, 0]
        mid = 0.5 * (x.max() + x.min())
        up = np.flatnonzero((x[:-1] < mid) & (x[1:] >= mid))
        whole = x[up[0] : up[-1]]
        rows.append(
            dict(
                amp=0.5 * (x.max() - x.min()),
                base=whole.mean(),
                period=(up[-1] - up[0]) / (len(up) - 1) * 0.001,
                dphi=np.max(np.abs(r.phase[1:, 0, 0] - r.phase[1:, 1, 0])),
                max_c=np.max(np.abs(r.coupling)),
            )
        )
    return learned_amp, rows


def check_long_run(learned_amp, rows):
    first = rows[0]
    for r in rows:
        assert abs(r["amp"] - learned_amp) <= 0.01 * learned_amp, (r, learned_amp)
        assert r["dphi"] < 0.01, r
        assert abs(r["base"] - first["base"]) < 1e-3, r
        assert abs(r["period"] - first["period"]) < 2e-3, r


def test_a_coupled_periodic_pair_runs_two_simulated_minutes_without_drift():
    check_long_run(*long_run(2.0))


@pytest.mark.slow
def test_a_coupled_periodic_pair_runs_one_simulated_hour_without_drift():
    check_long_run(*long_run(60.0))


# --- configuration files (coopdmp.to_json / from_json / load) ---------------------------------------

def saved_texts():
    t, y = demo(2, 80)
    lw = DiscreteDMP(2, 10)
    lw.fit(t, y, regression="lwpr")
    dmps, f = line_pair(False)
    pdmps, pf = line_pair(True)
    objs = [
        fitted_discrete(2),
        lw,
        fitted_periodic(2),
        f,
        CooperativeTeam(dmps, f),
        CooperativeTeam(pdmps, pf, sync=5.0),
    ]
    return [coopdmp.to_json(o) for o in objs]


SAVED = None


def saved():
    global SAVED
    if SAVED is None:
        SAVED = saved_texts()
    return SAVED


def leaves(doc, path=()):
    """Every (path, value) of a JSON document, containers included."""
    yield path, doc
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from leaves(v, path + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield from leaves(v, path + (i,))


def set_at(doc, path, value):
    if not path:
        return value
    node = doc
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value
    return doc


JUNK = [None, True, -1, 0, 2**63, 10**12, 1e300, -1e300, "x", "NaN", [], {}, [1.0] * 3, 0.5, -0.5]


def exercise_loaded(obj):
    """A loaded object must run (or refuse) like any other."""
    if isinstance(obj, (DiscreteDMP, PeriodicDMP, CooperativeTeam)):
        try:
            r = obj.rollout(dt=0.001, n_steps=50)
            finite_arrays(r.x, r.v, r.a)
        except CoopDmpError:
            pass
    elif isinstance(obj, Formation):
        contract(lambda: obj.coupling(np.zeros((obj.n_agents, obj.n_dims))))


@prop(max_examples=300, which=st.integers(0, 5), data=st.data())
def test_edited_configuration_files_load_or_raise_config_errors(which, data):
    import json

    text = saved()[which]
    doc = json.loads(text)
    paths = [p for p, _ in leaves(doc)]
    path = data.draw(st.sampled_from(paths))
    value = data.draw(st.sampled_from(JUNK))
    edited = json.dumps(set_at(doc, path, value))
    obj = contract(lambda: coopdmp.from_json(edited))
    if obj is not None:
        exercise_loaded(obj)


@prop(max_examples=200, which=st.integers(0, 5), cut=st.floats(0, 1), flips=st.lists(st.tuples(st.floats(0, 1), st.characters()), max_size=3))
def test_truncated_and_garbled_configuration_files_raise_config_errors(which, cut, flips):
    text = saved()[which]
    chars = list(text[: int(cut * len(text))])
    for pos, ch in flips:
        if chars:
            chars[int(pos * (len(chars) - 1))] = ch
    garbled = "".join(chars)
    obj = contract(lambda: coopdmp.from_json(garbled))
    if obj is not None:
        exercise_loaded(obj)
    with pytest.raises(coopdmp.ConfigError, match="^version"):
        import json

        d = json.loads(text)
        d["version"] = 999
        coopdmp.from_json(json.dumps(d))


def test_undecodable_configuration_files_raise_config_errors(tmp_path):
    """Regression: a str with an unpaired surrogate raised UnicodeEncodeError from from_json, and
    a file of non-UTF-8 bytes UnicodeDecodeError from load; both are malformed documents."""
    with pytest.raises(coopdmp.ConfigError, match=r"^\(document\): expected UTF-8"):
        coopdmp.from_json("\ud800" + saved()[0])
    path = tmp_path / "binary.json"
    path.write_bytes(b"\xff\xfe" + saved()[0].encode())
    with pytest.raises(coopdmp.ConfigError, match=r"^\(document\): expected UTF-8"):
        coopdmp.load(path)
    with pytest.raises(coopdmp.InvalidArgumentError, match="^text"):
        coopdmp.from_json(b"{}")


def test_complex_and_datetime_arrays_are_refused_not_silently_cast():
    """Regression: a complex goal lost its imaginary part (with only a ComplexWarning) and a
    datetime64 one became days since 1970."""
    d = DiscreteDMP(2, 5)
    for bad in (
        np.array([1 + 2j, 3 + 0j]),
        np.array(["2020-01-01", "2020-01-02"], dtype="datetime64[D]"),
        np.array([1, 2], dtype="timedelta64[s]"),
    ):
        with pytest.raises(coopdmp.InvalidArgumentError, match="^goal: expected an array of real"):
            d.goal = bad


def test_a_configuration_file_without_kind_is_a_config_error_not_a_panic():
    """Regression: the header reader indexed the JSON object, so a file without "kind" raised
    pyo3's PanicException."""
    import json

    for text in saved():
        d = json.loads(text)
        del d["kind"]
        with pytest.raises(coopdmp.ConfigError, match="^kind"):
            coopdmp.from_json(json.dumps(d))


def test_lwpr_parameters_that_overflow_the_fit_are_an_error():
    """Regression: fit(regression='lwpr', lwpr={'init_lambda': 1e-300}) returned forcing_rms
    [nan] and a DMP whose first step was NaN; now an error and the DMP unchanged."""
    d = DiscreteDMP(1, 10)
    before = coopdmp.to_json(d)
    with pytest.raises(coopdmp.InvalidArgumentError, match="^demos: expected a demonstration"):
        d.fit(*demo(1, 40), regression="lwpr", lwpr={"init_lambda": 3.3e-304})
    assert coopdmp.to_json(d) == before


def test_equilibria_with_a_tiny_tau_have_finite_eigenvalues():
    """Regression: the 2x2 blocks' discriminant overflowed (entries ~ 1/tau) into NaN. Since
    issue 15 a tau below TIME_CONSTANT_RANGE is refused; at the range's ends the eigenvalues
    are finite."""
    f = Formation.from_edges(3, 2, [(0, 1, 1.0, 1.0), (1, 2, 1.0, 1.0), (0, 2, 1.0, 1.0)])
    goals = [[0.0, 0.0], [0.0, 0.0], [0.0, 1.0]]
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^tau: expected a value in \[1e-6, 1e6\] s"):
        coopdmp.equilibria(f, goals, n_starts=2, tau=3.6e-236)
    for tau in coopdmp.TIME_CONSTANT_RANGE:
        for e in coopdmp.equilibria(f, goals, n_starts=2, alpha=1.0, beta=1.0, kappa=1.0, tau=tau):
            assert np.all(np.isfinite(e["eigenvalues"]))


def test_fit_with_a_list_of_times_and_positions_that_are_no_list_is_a_coopdmp_error():
    """Regression: fit([[...]], None) raised TypeError ('NoneType' object is not iterable) from
    the demonstration list conversion."""
    d = DiscreteDMP(1, 5)
    with pytest.raises(coopdmp.InvalidArgumentError, match="^y: expected a list"):
        d.fit([np.linspace(0, 1, 20)], None)


def test_outputs_that_already_overflow_are_a_divergence_at_step_0_with_an_empty_record():
    """Regression: with Omega = 1e300 the acceleration at the start state was inf, and the
    rollout's first row carried it although every later step was checked. Omega is now bounded
    by TIME_CONSTANT_RANGE and alpha by GAIN_RANGE, so the start state's outputs are finite; a
    weight that overflows the forcing at the start (finite weights are not bounded) still does it."""
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^alpha: expected a value in"):
        PeriodicDMP(2, 5, omega=1e6, alpha=1e300)
    d = PeriodicDMP(2, 5, omega=1e6, alpha=1e9)
    d.weights = np.full((2, 5), 1e300)
    d.goal = [0.0, 1.0]
    with pytest.raises(coopdmp.DivergenceError) as info:
        d.rollout(dt=1.0, n_steps=10)
    assert info.value.step == 0 and len(info.value.record) == 0


def test_a_rollout_from_measured_rows_that_diverges_keeps_its_record():
    """Regression: rollout(measured=...) raised DivergenceError without ``record`` (only the
    planned rollout attached it)."""
    dmps, f = line_pair(False)
    team = CooperativeTeam(dmps, f, kappa=1e9)
    meas = np.zeros((200, 2, 2))
    meas[:, 1, 1] = 1e6
    with pytest.raises(coopdmp.DivergenceError) as info:
        team.rollout(dt=0.001, measured=meas)
    rec = info.value.record
    assert len(rec) == info.value.step and rec.x.shape[1:] == (2, 2)
    finite_arrays(rec.x, rec.coupling)


# --- the physics scene (coopdmp.BeamScene, Timeline, run_experiment) --------------------------------

@prop(
    max_examples=60,
    start=arrays((2, 3)),
    beam=st.one_of(
        st.none(),
        st.booleans(),
        st.fixed_dictionaries({}, optional={"mass": numbers, "width": numbers, "length": numbers}),
        st.just("x"),
    ),
    gravity=st.one_of(st.none(), st.booleans(), arrays((3,))),
    gains=st.lists(st.one_of(st.none(), numbers, arrays((3, 3))), min_size=3, max_size=3),
    dt=numbers,
    iterations=st.one_of(st.none(), small_ints),
    desired=arrays((2, 3)),
    n=st.integers(1, 5),
)
def test_beam_scene_with_random_configuration_and_desired_states(
    start, beam, gravity, gains, dt, iterations, desired, n
):
    mass, damping, stiffness = gains
    kw = dict(beam=beam, gravity=gravity, mass=mass, damping=damping, stiffness=stiffness, dt=dt)
    if iterations is not None:
        kw["solver_iterations"] = iterations
    try:
        scene = coopdmp.BeamScene(start, **kw)
    except (CoopDmpError, TypeError) as e:  # TypeError: beam="x" is no bool/dict/None
        assert not isinstance(e, TypeError) or beam == "x", e
        return
    for _ in range(n):
        p = contract(lambda: scene.step(desired))
        if p is None:
            break
        assert p.shape == (2, 3)
        finite_arrays(p, scene.velocities)
    traj = np.broadcast_to(np.asarray(scene.positions), (3, 2, 3)) + 0.01
    contract(lambda: scene.run(traj))
    finite_arrays(scene.positions)


def test_timeline_with_junk():
    tl = coopdmp.Timeline()
    for call in (
        lambda: tl.cooperation(math.nan, True),
        lambda: tl.cooperation(-1.0, True),
        lambda: tl.is_held(-1, 0.0),
        lambda: tl.is_held(2**70, 0.0),
    ):
        contract(call)


@timed(5.0)
def test_absurd_solver_iterations_are_refused_not_a_step_that_never_ends():
    """Regression: BeamScene(solver_iterations=10**9) was accepted and its first step ran for
    hours (each iteration a full constraint solve)."""
    with pytest.raises(coopdmp.InvalidArgumentError, match="^solver_iterations"):
        coopdmp.BeamScene(solver_iterations=10**9)
