"""The issue-15 probes, reproducible: random arguments over the public entry points and random
edits of saved files, drawn by hypothesis with a fixed seed (``derandomize=True``), each call
classified as

- ``ok``: returned, every float it returned finite;
- ``clean error``: a documented error (``CoopDmpError``, ``TypeError`` for a Python argument of
  the wrong kind);
- ``other error``: any other ``Exception`` (e.g. a numpy ``ValueError`` or an ``OverflowError``
  escaping the bindings);
- ``panic``: a ``BaseException`` that is not an ``Exception`` (pyo3's ``PanicException``);
- ``non-finite``: returned a NaN or an infinity (an empty LWPR model's infinite confidence bound
  is documented and not counted);
- ``hang``: took longer than ``HANG_SECONDS``.

``tests/test_robustness.py`` runs every probe with a CI budget and asserts that only the first
two classes occur; ``python tests/robustness_probe.py [examples]`` prints the table of
``docs/robustness.md`` (a larger budget; the concurrency probe of ``test_robustness.hammer``
is counted there too).
"""

import json
import math
import sys
import time
from collections import Counter

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import coopdmp
from coopdmp import CoopDmpError, CooperativeTeam, DiscreteDMP, Formation, Lwpr, PeriodicDMP

HANG_SECONDS = 5.0
CLASSES = ["ok", "clean error", "other error", "panic", "non-finite", "hang"]

NASTY = [0.0, -0.0, 1.0, -1.0, 5e-324, 1e-300, -1e-300, 1e300, -1e300, 1e155, 1e12, 1e6, 1e-6,
         math.nan, math.inf, -math.inf]
numbers = st.one_of(st.sampled_from(NASTY), st.floats(-10, 10, allow_nan=False), st.integers(-3, 5))
#: Mostly a plausible physical value, sometimes a nasty one.
physical = st.one_of(st.floats(0.5, 50), st.floats(0.5, 50), numbers)


@st.composite
def arrays(draw, shape):
    """Array-likes of ``shape`` (sometimes another), of several dtypes and containers."""
    if draw(st.integers(0, 6)) == 0:
        shape = tuple(draw(st.lists(st.integers(0, 3), max_size=3)))
    size = int(np.prod(shape)) if shape else 1
    a = np.array(draw(st.lists(numbers, min_size=size, max_size=size)), dtype=float).reshape(shape)
    kind = draw(st.integers(0, 7))
    if kind == 0:
        return a.tolist()
    if kind == 1:
        return a.astype(str)
    if kind == 2:
        return np.ma.masked_array(a, mask=np.isnan(a))
    if kind == 3:
        with np.errstate(over="ignore"):
            return a.astype(np.float32)
    if kind == 4:
        return draw(st.sampled_from([True, None, "x", [[1, 2], [3]], {"a": 1}]))
    return a


def outputs(value):
    """Every float array or float in a returned value (tuples, lists, dicts, result objects)."""
    if isinstance(value, (float, np.floating)):
        yield np.asarray(value)
    elif isinstance(value, np.ndarray) and value.dtype.kind == "f":
        yield value
    elif isinstance(value, (tuple, list)):
        for v in value:
            yield from outputs(v)
    elif isinstance(value, dict):
        for v in value.values():
            yield from outputs(v)
    elif hasattr(value, "to_dict"):
        yield from outputs(value.to_dict())


def classify(call, tally, allow_inf=False):
    start = time.perf_counter()
    try:
        value = call()
        kind = "ok"
        for a in outputs(value):
            bad = ~np.isfinite(a) if not allow_inf else np.isnan(a)
            if np.any(bad):
                kind = "non-finite"
    except CoopDmpError:
        kind = "clean error"
    except TypeError:
        kind = "clean error"
    except Exception:  # noqa: BLE001 - counted, that is the point
        kind = "other error"
    except BaseException as e:  # a PanicException
        if isinstance(e, (KeyboardInterrupt, SystemExit)):
            raise
        kind = "panic"
    if time.perf_counter() - start > HANG_SECONDS:
        kind = "hang"
    tally[kind] += 1
    return kind


def demo(n_dims=2, samples=40):
    t = np.linspace(0.0, 1.0, samples)
    return t, np.stack([0.1 * (k + 1) * t**2 for k in range(n_dims)], 1)


def fitted():
    d = DiscreteDMP(2, 8)
    d.fit(*demo())
    return d


def pair():
    d0, d1 = fitted(), fitted()
    d1.reset(y0=[0.0, 0.5], goal=d0.goal + [0.0, 0.5])
    return [d0, d1], Formation.from_positions([d0.goal, d1.goal], edges=[(0, 1)])


# --- the probes: one per group of entry points; each takes a budget and a tally -------------------


def probe_dmps(examples, tally):
    @settings(max_examples=examples, derandomize=True, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(alpha=numbers, beta=numbers, tau=numbers, omega=numbers, dt=numbers,
           goal=arrays((2,)), measured=arrays((2,)), y=arrays((40, 2)), t=arrays((40,)),
           n=st.integers(-1, 50))
    def run(alpha, beta, tau, omega, dt, goal, measured, y, t, n):
        classify(lambda: DiscreteDMP(2, 8, alpha=alpha, beta=beta), tally)
        d = fitted()
        classify(lambda: setattr(d, "tau", tau), tally)
        classify(lambda: setattr(d, "goal", goal), tally)
        classify(lambda: d.step(dt, measured=measured), tally)
        classify(lambda: d.rollout(dt=dt, n_steps=n), tally)
        classify(lambda: DiscreteDMP(2, 8).fit(t, y), tally)
        p = PeriodicDMP.paper(2, 6)
        classify(lambda: setattr(p, "omega", omega), tally)
        classify(lambda: p.rollout(dt=dt, n_steps=n), tally)

    run()


def probe_lwpr(examples, tally):
    @settings(max_examples=examples, derandomize=True, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(x=numbers, y=numbers, xs=arrays((5,)), ys=arrays((5,)),
           init_d=numbers, w_gen=numbers, penalty=numbers)
    def run(x, y, xs, ys, init_d, w_gen, penalty):
        m = classify(lambda: Lwpr(init_d=init_d, w_gen=w_gen, penalty=penalty), Counter())
        model = Lwpr(init_d=init_d, w_gen=w_gen, penalty=penalty) if m == "ok" else Lwpr()
        classify(lambda: model.update(x, y), tally)
        classify(lambda: model.update_batch(xs, ys), tally)
        classify(lambda: model.predict(x), tally, allow_inf=model.n_fields == 0)
        classify(lambda: model.predict(xs), tally, allow_inf=model.n_fields == 0)

    run()


def probe_formations(examples, tally):
    @settings(max_examples=examples, derandomize=True, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(positions=arrays((4, 2)), x=arrays((3, 2)), goals=arrays((2, 1)),
           alpha=numbers, beta=numbers, kappa=numbers, tau=numbers, gain=numbers)
    def run(positions, x, goals, alpha, beta, kappa, tau, gain):
        classify(lambda: Formation.from_positions(positions, gain=gain), tally)
        f = Formation.from_edges(3, 2, [(0, 1, 1.0, 1.0), (1, 2, 1.0, 1.0), (0, 2, 1.0, 1.0)])
        classify(lambda: f.coupling(x), tally)
        classify(lambda: f.potential(x), tally)
        line = Formation.from_edges(2, 1, [(0, 1, 1.0, 1.0)])
        classify(lambda: coopdmp.equilibria(line, goals, n_starts=4, alpha=alpha, beta=beta,
                                            kappa=kappa, tau=tau), tally)

    run()


def probe_teams(examples, tally):
    @settings(max_examples=examples, derandomize=True, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(kappa=numbers, eta=numbers, dt=numbers, goals=arrays((2, 2)),
           measured=arrays((2, 2)), n=st.integers(0, 30))
    def run(kappa, eta, dt, goals, measured, n):
        dmps, f = pair()
        classify(lambda: CooperativeTeam(dmps, f, kappa=kappa, eta=eta), tally)
        team = CooperativeTeam(dmps, f)
        classify(lambda: setattr(team, "goals", goals), tally)
        classify(lambda: setattr(team, "kappa", kappa), tally)
        classify(lambda: team.step(dt, measured=measured), tally)
        classify(lambda: team.rollout(dt=dt, n_steps=n), tally)
        classify(lambda: coopdmp.LocalAgent(dmps[0], 0, f, kappa=kappa).step(dt, goals), tally)

    run()


def probe_scene(examples, tally):
    valid = [[-0.25, 0.0, 0.0], [0.25, 0.0, 0.0]]

    @settings(max_examples=examples, derandomize=True, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(which=st.sampled_from(["mass", "damping", "stiffness", "beam_mass", "dt", None]),
           value=numbers, desired=st.one_of(st.just(valid), arrays((2, 3))))
    def run(which, value, desired):
        # One parameter (or none) nasty at a time, the others the paper's.
        kw = {} if which in (None, "beam_mass") else {which: value}
        if which == "beam_mass":
            kw["beam"] = {"mass": value}

        def scene():
            s = coopdmp.BeamScene(**kw)
            for _ in range(20):
                s.step(desired)
            return s.records.to_dict(), s.kinetic_energy

        classify(scene, tally)

    run()


def saved_documents():
    dmps, f = pair()
    m = Lwpr()
    m.update_batch(np.linspace(0, 1, 30), np.sin(np.linspace(0, 1, 30)))
    team = CooperativeTeam(dmps, f)
    return [coopdmp.to_json(o) for o in (dmps[0], m, f, team, coopdmp.LocalAgent(dmps[0], 0, f))]


def leaves(doc, path=()):
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from leaves(v, path + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield from leaves(v, path + (i,))
    else:
        yield path


JUNK = [None, True, "x", -1, 0, 1e308, -1e308, 1e-320, 2**63, [], {}, [1e308], 0.5]


def probe_files(examples, tally):
    texts = saved_documents()
    docs = [json.loads(t) for t in texts]
    paths = [list(leaves(d)) for d in docs]

    @settings(max_examples=examples, derandomize=True, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(which=st.integers(0, len(texts) - 1), data=st.data(), keep_checksum=st.booleans())
    def run(which, data, keep_checksum):
        doc = json.loads(texts[which])
        if not keep_checksum:
            doc.pop("checksum")
        path = data.draw(st.sampled_from(paths[which]))
        if path == ("checksum",):
            return
        node = doc
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = data.draw(st.sampled_from(JUNK))

        def load():
            obj = coopdmp.from_json(json.dumps(doc))
            if isinstance(obj, CooperativeTeam):
                return obj.rollout(n_steps=20).to_dict()
            if isinstance(obj, DiscreteDMP):
                return obj.rollout(n_steps=20).to_dict()
            if isinstance(obj, Lwpr):
                return obj.predict(np.linspace(-1, 2, 7))
            return None

        classify(load, tally)

    run()


PROBES = {
    "DMPs (constructor, setters, step, rollout, fit)": probe_dmps,
    "LWPR (constructor, update, update_batch, predict)": probe_lwpr,
    "formations and equilibria": probe_formations,
    "teams and local agents": probe_teams,
    "beam scene": probe_scene,
    "edited saved files (from_json, then a rollout)": probe_files,
}


def run_all(examples):
    """Runs every probe with ``examples`` hypothesis examples; returns {probe: Counter}."""
    return {name: probe(examples, tally := Counter()) or tally for name, probe in PROBES.items()}


def table(results):
    lines = ["| probe | calls | " + " | ".join(CLASSES) + " |", "|---|" + "---:|" * (len(CLASSES) + 1)]
    total = Counter()
    for name, tally in results.items():
        total.update(tally)
        lines.append(f"| {name} | {sum(tally.values())} | " + " | ".join(str(tally[c]) for c in CLASSES) + " |")
    lines.append("| **all** | " + str(sum(total.values())) + " | " + " | ".join(str(total[c]) for c in CLASSES) + " |")
    return "\n".join(lines)


if __name__ == "__main__":
    examples = int(sys.argv[1]) if len(sys.argv) > 1 else 500
    start = time.perf_counter()
    results = run_all(examples)
    sys.path.insert(0, str(__import__("pathlib").Path(__file__).parent))
    import test_robustness

    seconds = 20.0
    counts = test_robustness.hammer(seconds)
    hammer = Counter(
        {
            "ok": counts.get("ok", 0),
            "clean error": sum(v for k, v in counts.items() if k not in ("ok",) and not k.startswith("UNDOCUMENTED")),
            "panic": sum(v for k, v in counts.items() if k.startswith("UNDOCUMENTED")),
        }
    )
    results[f"concurrency ({seconds:.0f} s, 3 threads + 1 in long rollouts)"] = hammer
    print(table(results))
    print(f"\n{examples} examples per probe; {time.perf_counter() - start:.0f} s in all.")
