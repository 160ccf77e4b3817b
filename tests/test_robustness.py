"""Issue 15: a core that cannot be made to crash, lie or hang.

One regression test per hole the probes found, named after it. The contract: every public call
either returns finite results or raises a documented error (a ``coopdmp.CoopDmpError``, a
``RuntimeError`` for an object in use by another thread, a ``TypeError`` for a Python argument of
the wrong kind); never a ``pyo3_runtime.PanicException`` (a ``BaseException`` that
``except Exception`` misses), never a silent NaN.
"""

import json
import re
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import coopdmp
from coopdmp import (
    ConfigError,
    CoopDmpError,
    InvalidArgumentError,
    CooperativeTeam,
    DiscreteDMP,
    Formation,
    LocalAgent,
    Lwpr,
    PeriodicDMP,
)

# --- panics across the boundary -----------------------------------------------------------------


def demo(n_dims=2, samples=60):
    t = np.linspace(0.0, 1.0, samples)
    return t, np.stack([0.1 * (k + 1) * t**2 for k in range(n_dims)], 1)


def objects():
    """One object of each main class, wired so that the constructors borrow the others."""
    d0, d1 = DiscreteDMP(2, 10), DiscreteDMP(2, 10)
    d0.fit(*demo())
    d1.fit(*demo())
    d1.reset(y0=[0.0, 0.5], goal=d0.goal + [0.0, 0.5])
    f = Formation.from_positions([d0.goal, d1.goal], edges=[(0, 1)])
    team = CooperativeTeam([d0, d1], f)
    p = PeriodicDMP.paper(2, 10)
    t = np.linspace(0, 4 * np.pi, 200)
    p.fit(t, np.stack([np.sin(t), np.cos(t)], 1), omega=1.0)
    agent = LocalAgent(d0, 0, f)
    lwpr = Lwpr()
    lwpr.update_batch(np.linspace(0, 1, 50), np.sin(np.linspace(0, 1, 50)))
    timeline = coopdmp.Timeline().push(0, 0.1, 0.2, [0.0, 1.0, 0.0])
    return dict(d0=d0, d1=d1, f=f, team=team, p=p, agent=agent, lwpr=lwpr, timeline=timeline)


def generic_calls(obj):
    """Every public attribute of ``obj``: read it, call it without arguments if it is a
    method, and write a readable property back with its own value."""
    calls = []
    for name in dir(obj):
        if name.startswith("_"):
            continue

        def call(name=name):
            value = getattr(obj, name)
            if callable(value):
                value()
            elif isinstance(getattr(type(obj), name, None), property) or hasattr(
                getattr(type(obj), name, None), "__set__"
            ):
                try:
                    setattr(obj, name, value)
                except AttributeError:  # read-only
                    pass

        calls.append(call)
    return calls


def specific_calls(o):
    """Calls that pass the objects as arguments (the borrow sites of constructors and io)."""
    return [
        lambda: CooperativeTeam([o["d0"], o["d1"]], o["f"]),
        lambda: LocalAgent(o["d0"], 0, o["f"]),
        lambda: LocalAgent(o["p"], 0, [(1, 0.5)]),
        lambda: coopdmp.to_json(o["team"]),
        lambda: coopdmp.to_json(o["d0"]),
        lambda: coopdmp.to_json(o["agent"]),
        lambda: coopdmp.to_json(o["lwpr"]),
        lambda: coopdmp.rollout_many([o["team"], o["d1"]], n_steps=5),
        lambda: o["team"].rollout(n_steps=5),
        lambda: o["d0"].rollout(n_steps=5),
        lambda: o["agent"].step(0.001, np.zeros((1, 2))),
        lambda: o["lwpr"].predict(0.5),
        lambda: o["lwpr"].update(0.5, 0.1),
        lambda: coopdmp.BeamScene(timeline=o["timeline"]),
        lambda: o["team"].local_agent(1),
    ]


def long_calls(o):
    """GIL-released calls that hold one object mutably for a while."""
    return [
        lambda: o["team"].rollout(dt=0.001, n_steps=200_000),
        lambda: o["d0"].rollout(dt=0.001, n_steps=300_000),
        lambda: o["d1"].rollout(dt=0.001, n_steps=300_000),
        lambda: o["p"].rollout(dt=0.001, n_steps=300_000),
        lambda: coopdmp.rollout_many([o["team"], o["d0"]], n_steps=100_000),
        lambda: o["lwpr"].update_batch(np.linspace(0, 1, 20_000), np.zeros(20_000)),
        lambda: o["d1"].fit(*demo(2, 20_000)),
    ]


DOCUMENTED = (CoopDmpError, RuntimeError, TypeError)


def hammer(seconds, n_threads=3):
    """Runs the long calls in one thread while ``n_threads`` threads drive every public method
    of every object; returns (calls made, outcome counts by exception class name)."""
    o = objects()
    calls = specific_calls(o)
    for obj in o.values():
        calls += generic_calls(obj)
    stop = threading.Event()
    counts = {}
    lock = threading.Lock()

    def record(kind):
        with lock:
            counts[kind] = counts.get(kind, 0) + 1

    def run(fn):
        try:
            fn()
            record("ok")
        except DOCUMENTED as e:
            record(type(e).__name__)
        except BaseException as e:  # a PanicException is a BaseException
            record("UNDOCUMENTED " + type(e).__module__ + "." + type(e).__name__ + ": " + str(e)[:80])

    def long_worker():
        i = 0
        while not stop.is_set():
            run(long_calls(o)[i % len(long_calls(o))])
            i += 1

    def worker(k):
        rng = np.random.default_rng(k)
        while not stop.is_set():
            run(calls[rng.integers(len(calls))])

    threads = [threading.Thread(target=long_worker)]
    threads += [threading.Thread(target=worker, args=(k,)) for k in range(n_threads)]
    for t in threads:
        t.start()
    time.sleep(seconds)
    stop.set()
    for t in threads:
        t.join()
    return counts


def check_hammer(seconds):
    counts = hammer(seconds)
    bad = {k: v for k, v in counts.items() if k.startswith("UNDOCUMENTED")}
    assert not bad, bad
    # The probe did collide: some calls found their object busy.
    assert counts.get("RuntimeError", 0) > 0, counts
    assert sum(counts.values()) > 100, counts


def test_concurrent_calls_during_a_rollout_never_panic():
    check_hammer(2.0)


@pytest.mark.slow
def test_concurrent_calls_during_a_rollout_never_panic_slow():
    check_hammer(60.0)


def test_borrowing_a_busy_argument_names_it():
    o = objects()
    d = o["d0"]
    started = threading.Event()

    def long():
        started.set()
        d.rollout(dt=0.001, n_steps=500_000)

    t = threading.Thread(target=long)
    t.start()
    started.wait()
    messages = []
    deadline = time.time() + 5
    while t.is_alive() and time.time() < deadline and len(messages) < 3:
        for call, name in (
            (lambda: CooperativeTeam([o["d1"], d], o["f"]), "dmps[1]"),
            (lambda: LocalAgent(d, 0, o["f"]), "dmp"),
            (lambda: coopdmp.to_json(d), "obj"),
        ):
            try:
                call()
            except RuntimeError as e:
                assert str(e).startswith(name + ": "), e
                assert "in use by another thread" in str(e), e
                messages.append(name)
            time.sleep(0.001)
    t.join()
    assert messages, "the rollout ended before any call found the DMP busy"


# --- files ----------------------------------------------------------------------------------------


def saved_dmp():
    d = DiscreteDMP(2, 10)
    d.fit(*demo())
    return coopdmp.to_json(d)


def edited(text, change):
    doc = json.loads(text)
    change(doc)
    return json.dumps(doc)


def test_duplicate_json_keys_are_refused_naming_the_key():
    text = saved_dmp()
    # serde_json (and Python's json) keep the last of two equal keys: a file with "tau" twice
    # loaded whichever came last. Now refused, the message naming the key's path.
    dup = text.replace('"tau": ', '"tau": 1.0, "tau": ', 1)
    with pytest.raises(ConfigError, match=r"^transformation\.tau: expected each key once in an object, got a duplicate key"):
        coopdmp.from_json(dup)
    dup = text.replace('"kind": ', '"kind": "lwpr", "kind": ', 1)
    with pytest.raises(ConfigError, match=r"^kind: expected each key once"):
        coopdmp.from_json(dup)


def test_an_out_of_range_tau_in_a_file_is_reported_as_tau():
    """Regression: transformation.tau = 1e308 was reported as 's_min ... got 0'."""
    bad = edited(saved_dmp(), lambda d: d["transformation"].update(tau=1e308))
    with pytest.raises(ConfigError, match=r"^transformation\.tau: expected a value in \[1e-6, 1e6\] s, got 1e308"):
        coopdmp.from_json(bad)


def test_an_edited_file_fails_its_checksum_and_one_without_checksum_loads(tmp_path):
    text = saved_dmp()
    doc = json.loads(text)
    assert doc["checksum"].startswith("fnv1a64:") and len(doc["checksum"]) == 8 + 16
    # An edit every setter accepts (another valid goal) is caught by the checksum alone.
    changed = edited(text, lambda d: d["goal"].__setitem__(0, d["goal"][0] + 0.25))
    with pytest.raises(ConfigError, match=r"^checksum: expected the checksum of the document's content \(fnv1a64:[0-9a-f]{16}\): the file was edited"):
        coopdmp.from_json(changed)
    path = tmp_path / "edited.json"
    path.write_text(changed)
    with pytest.raises(ConfigError, match="^checksum"):
        coopdmp.load(path)
    # Without the field (an older file, or one edited on purpose) it loads.
    unchecked = edited(changed, lambda d: d.pop("checksum"))
    assert coopdmp.from_json(unchecked).goal[0] == pytest.approx(doc["goal"][0] + 0.25)
    # Re-indenting or reordering keys keeps the content, so the checksum still holds.
    assert coopdmp.to_json(coopdmp.from_json(json.dumps(doc, indent=None))) == text
    with pytest.raises(ConfigError, match="^checksum: expected a string"):
        coopdmp.from_json(edited(text, lambda d: d.update(checksum=5)))


def test_version_1_files_without_checksum_still_load():
    files = sorted((Path(__file__).parent / "data" / "v1").glob("*.json"))
    loaded = 0
    for p in files:
        doc = json.loads(p.read_text())
        if not isinstance(doc, dict) or doc.get("format") != "coopdmp":
            continue
        assert "checksum" not in doc
        coopdmp.load(p)
        loaded += 1
    assert loaded >= 2


# --- silent non-finite results --------------------------------------------------------------------


def test_lwpr_predict_huge_input_is_refused():
    """Regression: predict(1e155) returned (3.6e154, nan)."""
    m = Lwpr()
    m.update_batch(np.linspace(0, 1, 50), np.sin(np.linspace(0, 1, 50)))
    with pytest.raises(InvalidArgumentError, match=r"^x: expected a value with \|v\| <= 1e12"):
        m.predict(1e155)
    with pytest.raises(InvalidArgumentError, match=r"^x\[1\]: expected a value with \|v\| <= 1e12 \(MAX_STATE\), got 1e155"):
        m.predict(np.array([0.5, 1e155]))
    y, c = m.predict(coopdmp.MAX_STATE)
    assert np.isfinite(y) and np.isfinite(c)
    assert Lwpr().predict(0.5) == (0.0, float("inf"))  # an empty model: documented


def test_lwpr_update_huge_sample_is_refused():
    """Regression: Lwpr().update(1e300, 1.0) made a field at 1e300 with NaN confidence."""
    m = Lwpr()
    for x, y in ((1e300, 1.0), (0.5, 1e300)):
        with pytest.raises(InvalidArgumentError, match=r"^[xy]: expected a value with \|v\| <= 1e12"):
            m.update(x, y)
    with pytest.raises(InvalidArgumentError, match=r"^x\[1\]: expected a value with \|v\| <= 1e12"):
        m.update_batch([0.0, 1e300], [0.0, 0.0])
    assert m.n_fields == 0 and m.n_updates == 0


def test_beam_scene_tiny_mass_is_refused():
    """Regression: BeamScene(mass=1e-300, damping=0) reached 1.6e291 m/s and NaN energy."""
    with pytest.raises(InvalidArgumentError, match=r"^gains\.mass: expected a value in \[1e-6, 1e6\] kg, got 1e-300"):
        coopdmp.BeamScene(mass=1e-300, damping=0.0)
    with pytest.raises(InvalidArgumentError, match=r"^beam\.mass: expected a value in \[1e-6, 1e6\] kg"):
        coopdmp.BeamScene(beam={"mass": 1e9})


def test_dmp_tiny_tau_is_refused():
    """Regression: a DMP with tau = 5e-324 reported NaN velocities."""
    d = DiscreteDMP(1, 5)
    with pytest.raises(InvalidArgumentError, match=r"^tau: expected a value in \[1e-6, 1e6\] s, got 5e-324"):
        d.tau = 5e-324
    with pytest.raises(InvalidArgumentError, match=r"^omega: expected a value in \[1e-6, 1e6\] rad/s"):
        PeriodicDMP.paper(1, 5).omega = 1e300
    r = d.rollout(n_steps=10)
    assert np.all(np.isfinite(r.v))


def test_equilibria_extreme_gains_are_refused():
    """Regression: equilibria with extreme gains returned NaN eigenvalues labelled marginal."""
    f = Formation.from_edges(2, 1, [(0, 1, 1.0, 1.0)])
    goals = [[0.0], [1.0]]
    for gain in ("alpha", "beta", "kappa"):
        with pytest.raises(InvalidArgumentError, match=rf"^{gain}: expected a value in \[1e-9, 1e9\], got 1e300"):
            coopdmp.equilibria(f, goals, **{gain: 1e300})
    for e in coopdmp.equilibria(f, goals, kappa=1e9, beta=1e-9):
        assert np.all(np.isfinite(e["eigenvalues"])), e


def test_gains_beyond_gain_range_are_refused_everywhere_by_name():
    """Regression: alpha, beta, the feedback gains, kappa, eta, edge gains and the force gain took
    any finite value (1e300 overflowed in the first step; the file loader accepted them too), and
    gamma = 1e300 was reported as ``s_min: ... got 0``."""
    in_range = r"expected a value in \[1e-9, 1e9\], got 1e300"
    off_or_in = r"expected a value in \[0, 1e9\] \(GAIN_RANGE\), got 1e300"
    for kw, msg in (("alpha", in_range), ("beta", in_range), ("alpha_err", off_or_in),
                    ("gamma_err", off_or_in)):
        with pytest.raises(InvalidArgumentError, match=rf"^{kw}: {msg}"):
            DiscreteDMP(1, 5, **{kw: 1e300})
        with pytest.raises(InvalidArgumentError, match=rf"^{kw}: {msg}"):
            PeriodicDMP(1, 5, **{kw: 1e300})
    with pytest.raises(InvalidArgumentError, match=r"^gamma: expected a value in \[1e-9, 7e2\], got 1e300"):
        DiscreteDMP(1, 5, gamma=1e300)
    with pytest.raises(InvalidArgumentError, match=r"^edges\[0\]\.gain: expected a value in \[1e-9, 1e9\]"):
        Formation.from_edges(2, 1, [(0, 1, 1.0, 1e300)])
    dmps = [DiscreteDMP(1, 5), DiscreteDMP(1, 5)]
    dmps[1].reset(start=[1.0], goal=[2.0])
    dmps[0].reset(start=[0.0], goal=[1.0])
    f = Formation.from_edges(2, 1, [(0, 1, 1.0, 1.0)])
    for kw in ("kappa", "eta"):
        with pytest.raises(InvalidArgumentError, match=rf"^{kw}: {off_or_in}"):
            CooperativeTeam(dmps, f, **{kw: 1e300})
    team = CooperativeTeam(dmps, f)
    before = coopdmp.to_json(team)
    with pytest.raises(InvalidArgumentError, match=rf"^kappa\[0\]: {off_or_in}"):
        team.kappa = 1e300
    with pytest.raises(InvalidArgumentError, match=rf"^force_gain: {off_or_in}"):
        team.force_gain = 1e300
    assert coopdmp.to_json(team) == before  # a refused setter changes nothing
    # The largest gains allowed still step to finite values or raise DivergenceError.
    team.kappa, team.eta = 1e9, 1e9
    try:
        assert np.all(np.isfinite(team.rollout(dt=1e-3, n_steps=100).x))
    except coopdmp.DivergenceError as e:
        assert np.all(np.isfinite(e.record.x))


# --- lenient conversions --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "value, got",
    [
        (np.ma.masked_array([1.0, 2.0], mask=[False, True]), "a masked array with 1 masked entries"),
        (np.array(["1.5", "2"]), r"strings \(dtype <U3\)"),
        (["1.5", "2"], r"strings \(dtype <U3\)"),
        (np.array([(1.0,), (2.0,)], dtype=[("a", float)]), "a structured dtype"),
        (np.array([True, False]), r"booleans \(dtype bool\)"),
        (True, "True"),
        (np.array([1.0, None], dtype=object), r"objects \(dtype object\)"),
    ],
)
def test_lenient_conversions_are_refused(value, got):
    d = DiscreteDMP(2, 5)
    before = d.goal.copy()
    with pytest.raises(InvalidArgumentError, match=rf"^goal: expected .*, got {got}"):
        d.goal = value
    assert np.array_equal(d.goal, before)
    # What a user means still works: an unmasked masked array, ints, a plain list.
    d.goal = np.ma.masked_array([1.0, 2.0], mask=[False, False])
    d.goal = np.array([1, 2], dtype=np.int8)
    d.goal = [0.5, 0.25]
    assert np.array_equal(d.goal, [0.5, 0.25])


def test_true_is_not_a_count():
    with pytest.raises(InvalidArgumentError, match=r"^n_steps: expected an integer .*, got True"):
        DiscreteDMP(1, 5).rollout(n_steps=True)


@pytest.mark.parametrize("value", [True, False, np.True_, "0.01", b"1", None, 1j, object()])
def test_a_real_argument_refuses_what_a_user_would_not_mean_by_name(value):
    """Regression: ``dt=True`` ran a rollout with a 1 s step (Python's bool is an int, and pyo3's
    f64 takes it), and ``dt="x"`` was a bare TypeError that did not name dt."""
    d = DiscreteDMP(1, 5)
    d.reset(start=[0.0], goal=[1.0])
    before = coopdmp.to_json(d)
    got = rf"got {re.escape(repr(value))} \('{type(value).__name__}'\)"
    with pytest.raises(InvalidArgumentError, match=rf"^dt: expected a real number .*, {got}"):
        d.rollout(dt=value, duration=1.0)
    with pytest.raises(InvalidArgumentError, match=rf"^tau: expected a real number .*, {got}"):
        d.tau = value
    if value is not None:  # None is "not given" where the argument is optional
        with pytest.raises(InvalidArgumentError, match=rf"^tau: expected a real number"):
            DiscreteDMP(1, 5, tau=value)
    assert coopdmp.to_json(d) == before


def test_real_arguments_are_refused_by_name_across_the_bindings():
    """One bool for a float argument of each kind of entry point, each refused under its name."""
    dmps = [DiscreteDMP(1, 5), DiscreteDMP(1, 5)]
    dmps[0].reset(start=[0.0], goal=[1.0])
    dmps[1].reset(start=[1.0], goal=[2.0])
    f = Formation.from_edges(2, 1, [(0, 1, 1.0, 1.0)])
    team = CooperativeTeam(dmps, f)
    cases = {
        "kappa": lambda: CooperativeTeam(dmps, f, kappa=True),
        "sync": lambda: CooperativeTeam(dmps, f, sync=True),
        "dt": lambda: team.step(dt=True),
        "gain": lambda: setattr(team, "force_gain", True),
        "ramp": lambda: team.set_cooperation(True, ramp=True),
        "factor": lambda: team.scale_time(True),
        "omega": lambda: setattr(PeriodicDMP(1, 5), "omega", True),
        "x": lambda: coopdmp.Lwpr().update(True, 1.0),
        "t0": lambda: coopdmp.Timeline().push(0, True, 1.0, [1.0, 0.0, 0.0]),
        "connect_timeout": lambda: coopdmp.UdpRobot(9, connect_timeout=True),
        "length_scale": lambda: coopdmp.RigidGrasp([[0, 0, 0], [1, 0, 0]], length_scale=True),
    }
    for name, call in cases.items():
        with pytest.raises(InvalidArgumentError, match=rf"^{name}: expected a real number"):
            call()


def test_every_float_argument_of_the_bindings_goes_through_a_named_extractor():
    """The source holds the rule: an `f64` or `Option<f64>` argument of a #[pymethods] or
    #[pyfunction] without `from_py_with = crate::py::conv::(opt_)real::<its name>` would take
    True as 1.0 again."""
    root = Path(__file__).resolve().parent.parent / "rust" / "src" / "py"
    bare = re.compile(r"(?<![\w>])([a-z_][a-z_0-9]*): (?:Option<f64>|f64)(?=[,)\s])")
    named = re.compile(
        r"#\[pyo3\(from_py_with = crate::py::conv::(opt_)?real::(\w+)\)\] (\w+): (Option<f64>|f64)"
    )
    offenders, checked = [], 0
    for path in sorted(root.rglob("*.rs")):
        depth, inside, pending = 0, False, False
        lines = path.read_text().splitlines()
        # rustfmt puts a long attribute on a line of its own: read it with its argument.
        for k in range(len(lines) - 1):
            if re.fullmatch(r"\s*#\[pyo3\(from_py_with = [\w:]+\)\]", lines[k]):
                lines[k], lines[k + 1] = lines[k] + " " + lines[k + 1].strip(), ""
        for no, line in enumerate(lines, 1):
            s = line.strip()
            if s.startswith("#[pymethods]") or s.startswith("#[pyfunction"):
                pending = True
            if re.match(r"\w+_pymethods!\(\w+, \{", s) or (pending and re.match(r"(pub\S*\s+)?(impl|fn)\b", s)):
                inside, depth, pending = True, 0, False
            if inside and not s.startswith("//"):
                for m in named.finditer(line):
                    checked += 1
                    opt, extractor, arg, ty = m.groups()
                    if extractor != arg or bool(opt) != ty.startswith("Option"):
                        offenders.append(f"{path.name}:{no}: {arg} uses {extractor}")
                rest = named.sub("", line)
                if "fn " in rest or rest.startswith(" " * 4):
                    for m in bare.finditer(rest):
                        if not s.startswith(("pub ", "let ", "struct")) and "=>" not in rest and "|" not in rest:
                            offenders.append(f"{path.name}:{no}: {m.group(0)}")
                depth += line.count("{") - line.count("}")
                if depth <= 0 and "}" in line:
                    inside = False
    assert checked > 100, checked
    assert offenders == [], offenders


def test_fit_names_t_when_its_length_is_wrong():
    """Regression (issue 16): a t of the wrong length was blamed on y."""
    t, y = demo()
    with pytest.raises(InvalidArgumentError, match=r"^t: expected length 60 \(one time per row of y\), got length 59"):
        DiscreteDMP(2, 10).fit(t[:-1], y)


def test_a_bad_matrix_entry_is_named_by_row_and_column():
    t, y = demo()
    y = y.copy()
    y[3, 1] = np.nan
    with pytest.raises(InvalidArgumentError, match=r"^y\[3\]\[1\]: expected a finite value, got NaN"):
        DiscreteDMP(2, 10).fit(t, y)
    with pytest.raises(InvalidArgumentError, match=r"^positions\[1\]\[0\]: expected a finite value, got inf"):
        Formation.from_positions([[0.0, 0.0], [np.inf, 0.0]])


# --- memory before limits -------------------------------------------------------------------------


def test_a_file_over_max_bytes_is_refused_before_it_is_read(tmp_path):
    text = saved_dmp()
    path = tmp_path / "dmp.json"
    path.write_text(text)
    small = len(text) - 1
    with pytest.raises(ConfigError, match=rf"^\(document\): expected a document of at most {small} bytes .*got {len(text)} bytes"):
        coopdmp.load(path, max_bytes=small)
    with pytest.raises(ConfigError, match=rf"^\(document\): expected a document of at most {small} bytes"):
        coopdmp.from_json(text, max_bytes=small)
    assert coopdmp.load(path, max_bytes=len(text)).n_basis == 10
    assert coopdmp.MAX_DOCUMENT_BYTES == 64 << 20
    with pytest.raises(InvalidArgumentError, match="^max_bytes"):
        coopdmp.from_json(text, max_bytes=-1)


LIMITED_LOAD = r"""
import json, resource, sys
import coopdmp
path, factor = sys.argv[1], float(sys.argv[2])
size = len(open(path, "rb").read())
with open("/proc/self/statm") as f:
    vm = int(f.read().split()[0]) * resource.getpagesize()
limit = vm + int(factor * size)
resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
try:
    coopdmp.load(path)
except coopdmp.ConfigError as e:
    print("ConfigError", str(e)[:200])
"""


def test_an_overlong_array_in_a_file_is_refused_within_a_memory_limit(tmp_path):
    """Regression: a 256 MB file with one overlong weights row took 6.9 GB before it was refused,
    and aborted the process under a 4 GB limit. Here a 4 MB file whose weights row has 2 million
    entries is refused as a ConfigError with the address space limited to what the interpreter
    already maps plus 40 times the file size."""
    import subprocess
    import sys

    doc = json.loads(saved_dmp())
    doc.pop("checksum")
    doc["forcing"]["weights"][0] = [0] * 2_000_000
    path = tmp_path / "overlong.json"
    path.write_text(json.dumps(doc, separators=(",", ":")))
    assert 4e6 <= path.stat().st_size <= 5e6
    out = subprocess.run(
        [sys.executable, "-c", LIMITED_LOAD, str(path), "40"], capture_output=True, text=True, timeout=60
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.startswith("ConfigError forcing.weights[0]: expected an array of 10 items"), out.stdout


# --- work that freezes Python ---------------------------------------------------------------------


def test_from_positions_is_minimally_rigid_without_an_svd():
    """Regression: from_positions ran an SVD of the |E| x Nn rigidity matrix after building a
    Henneberg edge set that is rigid by construction: 3.1 s at N = 600 in 3-D. Now the edge
    counts of minimal rigidity hold at N = 1500 (a fraction of a second), and on small cases the
    rank check agrees."""
    rng = np.random.default_rng(3)
    for n, dims in ((1500, 3), (1500, 2)):
        f = Formation.from_positions(rng.normal(size=(n, dims)))
        assert len(f.edges) == (3 * n - 6 if dims == 3 else 2 * n - 3)
    for n, dims in ((12, 3), (9, 2), (3, 2), (4, 3)):
        p = rng.normal(size=(n, dims))
        report = Formation.from_positions(p).rigidity(p)
        assert report["minimally_rigid"] and report["rank"] == report["needed_rank"], report
    with pytest.raises(coopdmp.RigidityError):
        Formation.from_positions([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])


def test_ctrl_c_stops_a_long_rollout_within_a_bounded_time():
    """Regression: Ctrl-C during a 40-million-step rollout arrived after 10.7 s (at its end)."""
    import _thread

    # About 0.2 ms per step (100 RK4 substeps): the rollout below would take some 20 s.
    d = DiscreteDMP(1, 10, scheme="rk4", substeps=100)
    timer = threading.Timer(0.2, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        d.rollout(dt=0.001, n_steps=100_000)
    elapsed = time.perf_counter() - start
    timer.join()
    assert 0.2 <= elapsed < 0.2 + 0.5, elapsed
    assert 0.0 < d.time < 100.0  # stopped part way, where it was


def test_ctrl_c_stops_rollout_many_within_a_bounded_time():
    """Regression: rollout_many released the GIL for the whole batch and never looked for
    signals, so Ctrl-C arrived when every item had finished. The items stop where they were,
    and a batch that is not interrupted gives the same bits as before (the chunked rollout)."""
    import _thread

    def items():
        d = DiscreteDMP(1, 10, scheme="rk4", substeps=100)  # about 0.2 ms per step
        d.reset(start=[0.0], goal=[1.0])
        ds = [DiscreteDMP(1, 10) for _ in range(2)]
        for i, x in enumerate(ds):
            x.reset(start=[0.1 * i], goal=[1.0 + 0.1 * i])
        team = CooperativeTeam(ds, Formation.from_edges(2, 1, [(0, 1, 0.1, 1.0)]),
                               scheme="rk4", substeps=100)
        return [d, team]

    short = coopdmp.rollout_many(items(), dt=0.001, n_steps=700, threads=2)
    one = [x.rollout(dt=0.001, n_steps=700) for x in items()]
    for r, s in zip(short, one):
        np.testing.assert_array_equal(r.x, s.x)
    for progress in (None, lambda done, total: None):
        batch = items()
        timer = threading.Timer(0.2, _thread.interrupt_main)
        start = time.perf_counter()
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            # Some 40 s of work on each of two threads.
            coopdmp.rollout_many(batch, dt=0.001, n_steps=200_000, threads=2, progress=progress)
        elapsed = time.perf_counter() - start
        timer.join()
        assert 0.2 <= elapsed < 0.2 + 0.5, elapsed
        assert all(0.0 < x.time < 200.0 for x in batch), [x.time for x in batch]


def test_ctrl_c_stops_an_equilibrium_search_of_a_large_formation():
    """Regression: equilibria released the GIL but never looked for signals (a 300-agent
    formation took 35 s for one start, Ctrl-C arrived at its end). The Newton iterations now
    look at a stop flag (coopdmp::cancel) that Ctrl-C sets; a search that is not interrupted is
    unchanged (the same equilibria as before, checked by the equilibria tests)."""
    import _thread

    rng = np.random.default_rng(1)
    goals = rng.normal(size=(100, 3))
    f = Formation.from_positions(goals)
    starts_from = goals + 0.3 * rng.normal(size=goals.shape)
    timer = threading.Timer(0.3, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        # 64 starts of a 300-unknown Newton problem: several seconds of work.
        coopdmp.equilibria(f, starts_from, n_starts=64, kappa=5.0)
    elapsed = time.perf_counter() - start
    timer.join()
    assert 0.3 <= elapsed < 0.3 + 1.0, elapsed
    # The formation is untouched and a small search still runs to its end.
    assert len(f.edges) == 3 * 100 - 6
    three = Formation.from_positions([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    assert len(coopdmp.equilibria(three, [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])) >= 1


def test_ctrl_c_stops_a_long_team_rollout_within_a_bounded_time():
    """Team rollouts, planned and measured, run in chunks too; the chunks change no bit."""
    import _thread

    def team():
        ds = []
        for i in range(2):
            d = DiscreteDMP(1, 10)
            d.reset(start=[0.1 * i], goal=[1.0 + 0.1 * i])
            ds.append(d)
        # 100 RK4 substeps: about 0.1 ms per step, so the rollouts below would take 20 s.
        edges = [(0, 1, 0.1, 1.0)]
        return CooperativeTeam(ds, Formation.from_edges(2, 1, edges), scheme="rk4", substeps=100)

    a, b = team(), team()
    whole = a.rollout(dt=0.001, n_steps=3000)  # several chunks, the same bits as one call
    assert whole.x.shape == (3001, 2, 1)
    pieces = [b.rollout(dt=0.001, n_steps=1000) for _ in range(3)]
    np.testing.assert_array_equal(whole.x[-1], pieces[-1].x[-1])
    for kwargs in ({"n_steps": 200_000}, {"measured": np.zeros((200_000, 2, 1))}):
        t = team()
        timer = threading.Timer(0.2, _thread.interrupt_main)
        start = time.perf_counter()
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            t.rollout(dt=0.001, **kwargs)
        elapsed = time.perf_counter() - start
        timer.join()
        assert 0.2 <= elapsed < 0.2 + 0.5, (kwargs.keys(), elapsed)
        assert 0.0 < t.time < 200.0


# --- the probes, reproducible ---------------------------------------------------------------------

import robustness_probe  # noqa: E402  (tests/ is on the path under pytest's rootdir)

PROBE_EXAMPLES = 12  # per probe: a few seconds in all; the table in docs/robustness.md uses 500


def check_probes(examples):
    results = robustness_probe.run_all(examples)
    for name, tally in results.items():
        bad = {k: v for k, v in tally.items() if k not in ("ok", "clean error")}
        assert not bad, (name, dict(tally))
        assert tally["ok"] > 0 and tally["clean error"] > 0, (name, dict(tally))


def test_the_probes_find_only_results_and_documented_errors():
    check_probes(PROBE_EXAMPLES)


@pytest.mark.slow
def test_the_probes_find_only_results_and_documented_errors_slow():
    check_probes(500)
