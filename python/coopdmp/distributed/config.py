"""The team configuration shared by every agent of a distributed run: one JSON file.

Every agent process reads the same file and picks its own entry by ``--id``; nothing else is
exchanged before the run, so the file is the whole agreement between the controllers. Schema
(``format`` ``"coopdmp-team/1"``; fields with a default may be left out)::

    {
      "format": "coopdmp-team/1",
      "kind": "discrete",              # or "periodic"
      "n_dims": 2,                     # workspace dimension n, 1..3
      "rate_hz": 1000.0,               # control loop rate; dt = 1 / rate_hz (s)
      "duration": 3.0,                 # s of movement per run (CLI --duration overrides)
      "staleness_limit": 0.05,         # s: a neighbour's state older than this makes an agent hold
      "start_timeout": 10.0,           # s to wait for every neighbour before giving up
      "cooperation": {"kappa": 10.0, "eta": 10.0, "sync": 0.0},   # eqs 16-17; default Table I
      "execution": {"phase_mode": "per_dof", "scheme": "euler", "substeps": 1,
                    "alpha_err": 0.0, "gamma_err": 0.0},
      "dmp": {"n_basis": 20, "alpha": 25.0, "beta": 6.25,          # shared DMP parameters
              "tau": 1.0, "gamma": 4.605, "formulation": "paper"}, # periodic: "omega" (rad/s)
      "edges": [[0, 1], [1, 2], [0, 2, 0.58], [..., d_ij, delta_ij]],
      "edge_gain": 1.0,                # delta_ij of edges that give none
      "zenoh": {"key_prefix": "coopdmp/team"},
      "agents": [
        {"id": 0, "endpoint": "tcp/127.0.0.1:7447",
         "start": [0.0, 0.0], "goal": [1.0, 0.0],   # m; periodic: goal = baseline g
         "weights": [[...n_basis...], ...],         # optional, n rows; default 0 (spring-damper)
         "demo": {"t": [...], "y": [[...], ...]},   # optional instead of weights: fitted
         "dmp": {...},                              # optional per-agent overrides of "dmp"
         "phase": [...],                            # optional initial phases (periodic)
         "inject": {"delay": 0.0, "drop": 0.0, "seed": 0}},   # test faults, receiving side
        ...
      ]
    }

Edges ``[i, j]`` take ``d_ij`` from the goals (discrete) or the starts (periodic) as
``|p_i - p_j|``. Agents are listed with ids ``0..N-1`` (any order). Errors are
:class:`coopdmp.ConfigError` with the message ``"field: expected X, got Y"``, the field written
as a JSON path (``agents[1].goal``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence, Union

import numpy as np

from coopdmp import (
    ConfigError,
    CooperativeTeam,
    CoopDmpError,
    DiscreteDMP,
    Formation,
    LocalAgent,
    PeriodicDMP,
)

FORMAT = "coopdmp-team/1"

Dmp = Union[DiscreteDMP, PeriodicDMP]

_DMP_KEYS = {
    "discrete": {"n_basis", "alpha", "beta", "tau", "gamma", "formulation", "overlap"},
    "periodic": {"n_basis", "alpha", "beta", "omega", "overlap"},
}


def _fail(path: str, expected: str, got: Any) -> ConfigError:
    return ConfigError(f"{path}: expected {expected}, got {_show(got)}")


def _show(value: Any) -> str:
    text = json.dumps(value) if not isinstance(value, str) else repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _number(obj: dict, key: str, path: str, default: float | None = None, *, low: float | None = None,
            strict: bool = False) -> float:
    """A finite number at ``obj[key]`` (``> low`` if strict, else ``>= low``)."""
    if key not in obj:
        if default is None:
            raise _fail(f"{path}.{key}" if path else key, "a number (required)", "nothing")
        return default
    v = obj[key]
    where = f"{path}.{key}" if path else key
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise _fail(where, "a finite number", v)
    if low is not None and (v <= low if strict else v < low):
        raise _fail(where, f"a number {'>' if strict else '>='} {low}", v)
    return float(v)


def _vector(value: Any, path: str, n: int) -> np.ndarray:
    ok = isinstance(value, list) and len(value) == n and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value
    )
    if not ok:
        raise _fail(path, f"a list of {n} finite numbers", value)
    return np.asarray(value, dtype=float)


def _matrix(value: Any, path: str, rows: int | None, cols: int | None) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise _fail(path, "a list of lists of numbers", value) from None
    shape_ok = arr.ndim == 2 and (rows is None or arr.shape[0] == rows) and (
        cols is None or arr.shape[1] == cols
    )
    if not shape_ok or not np.all(np.isfinite(arr)):
        want = f"({'T' if rows is None else rows}, {'n' if cols is None else cols})"
        raise _fail(path, f"a finite {want} list of lists", value)
    return arr


def _dict(obj: dict, key: str, path: str, allowed: set[str]) -> dict:
    v = obj.get(key, {})
    where = f"{path}.{key}" if path else key
    if not isinstance(v, dict):
        raise _fail(where, "an object", v)
    unknown = sorted(set(v) - allowed)
    if unknown:
        raise _fail(f"{where}.{unknown[0]}", f"one of the keys {sorted(allowed)}", unknown[0])
    return v


@dataclass(frozen=True)
class Inject:
    """Faults injected on the receiving side of one agent (tests and benchmarks only).

    Attributes
    ----------
    delay : float
        Added latency (s): a received message becomes visible to the loop ``delay`` s after it
        arrived.
    drop : float
        Probability in [0, 1) that a received message is discarded.
    seed : int
        Seed of the drop decisions (reproducible runs).
    """

    delay: float = 0.0
    drop: float = 0.0
    seed: int = 0


@dataclass(frozen=True)
class AgentConfig:
    """One agent's entry of the team file (see the module docstring)."""

    id: int
    endpoint: str
    start: np.ndarray
    goal: np.ndarray
    weights: np.ndarray | None
    demo: tuple[np.ndarray, np.ndarray] | None
    dmp: dict
    phase: np.ndarray | None
    inject: Inject


@dataclass(frozen=True)
class TeamConfig:
    """A validated team file. Build with :func:`load` or :func:`parse`."""

    kind: str
    n_dims: int
    rate_hz: float
    duration: float
    staleness_limit: float
    start_timeout: float
    cooperation: dict
    execution: dict
    dmp: dict
    edges: tuple[tuple[int, int, float, float], ...]
    key_prefix: str
    agents: tuple[AgentConfig, ...]
    source: str = "<dict>"
    raw: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def dt(self) -> float:
        """Control period (s), ``1 / rate_hz``."""
        return 1.0 / self.rate_hz

    @property
    def n_agents(self) -> int:
        """Agents N."""
        return len(self.agents)

    def agent(self, i: int) -> AgentConfig:
        """The entry of agent ``i`` (raises :class:`coopdmp.ConfigError` if there is none)."""
        if not (0 <= i < len(self.agents)):
            raise _fail("id", f"an agent id in 0..{len(self.agents) - 1}", i)
        return self.agents[i]

    def neighbours(self, i: int) -> list[int]:
        """The neighbours of agent ``i`` in the formation's edge order."""
        return self.formation().neighbours(i)

    def formation(self) -> Formation:
        """The neighbour graph with every edge's ``d_ij`` and ``delta_ij``."""
        return Formation.from_edges(self.n_agents, self.n_dims, list(self.edges))

    def dmp_of(self, i: int) -> Dmp:
        """Agent ``i``'s DMP at its start, towards its goal."""
        a = self.agent(i)
        p = {**self.dmp, **a.dmp}
        n_basis = int(p.get("n_basis", 20 if self.kind == "discrete" else 15))
        ex = self.execution
        common = dict(
            alpha=float(p.get("alpha", 25.0)),
            beta=p.get("beta"),
            overlap=float(p.get("overlap", 0.5)),
            phase_mode=ex["phase_mode"],
            scheme=ex["scheme"],
            substeps=ex["substeps"],
        )
        if self.kind == "discrete":
            dmp: Dmp = DiscreteDMP(
                self.n_dims,
                n_basis,
                gamma=p.get("gamma"),
                tau=p.get("tau"),
                formulation=p.get("formulation", "paper"),
                **common,
            )
        else:
            dmp = PeriodicDMP(self.n_dims, n_basis, omega=p.get("omega"), **common)
        if a.demo is not None:
            dmp.fit(a.demo[0], a.demo[1])
        elif a.weights is not None:
            if a.weights.shape != (self.n_dims, n_basis):
                raise _fail(
                    f"agents[{i}].weights",
                    f"shape ({self.n_dims}, {n_basis}) (n_dims, n_basis)",
                    list(a.weights.shape),
                )
            dmp.weights = a.weights
        dmp.reset(y0=a.start, goal=a.goal)
        return dmp

    def _coop(self) -> dict:
        return dict(kappa=self.cooperation["kappa"], eta=self.cooperation["eta"],
                    sync=self.cooperation["sync"])

    def _exec(self) -> dict:
        ex = self.execution
        return dict(phase_mode=ex["phase_mode"], alpha_err=ex["alpha_err"], gamma_err=ex["gamma_err"],
                    scheme=ex["scheme"], substeps=ex["substeps"])

    def local_agent(self, i: int) -> LocalAgent:
        """Agent ``i``'s :class:`coopdmp.LocalAgent`, edges from the formation, phases set."""
        agent = LocalAgent(self.dmp_of(i), i, self.formation(), **self._coop(), **self._exec())
        if self.agents[i].phase is not None:
            agent.phase = self.agents[i].phase
        return agent

    def team(self) -> CooperativeTeam:
        """The single-process :class:`coopdmp.CooperativeTeam` with the same parameters."""
        team = CooperativeTeam(
            [self.dmp_of(i) for i in range(self.n_agents)],
            self.formation(),
            **self._coop(),
            **self._exec(),
        )
        if any(a.phase is not None for a in self.agents):
            phases = team.phases.copy()
            for a in self.agents:
                if a.phase is not None:
                    phases[a.id] = a.phase
            team.phases = phases
        return team

    def zenoh_json(self, i: int) -> dict:
        """Zenoh session configuration of agent ``i``: peer mode, listening on its endpoint,
        connecting to its neighbours' endpoints (retried in the background until they listen),
        multicast and gossip scouting off, no scouting delay at open."""
        return {
            "mode": "peer",
            "listen": {"endpoints": [self.agent(i).endpoint]},
            "connect": {
                "endpoints": [self.agents[j].endpoint for j in self.neighbours(i)],
                "timeout_ms": -1,
                "exit_on_failure": False,
                "retry": {"period_init_ms": 20, "period_max_ms": 200, "period_increase_factor": 1.5},
            },
            "scouting": {"delay": 0, "multicast": {"enabled": False}, "gossip": {"enabled": False}},
        }


def load(path: str | Path) -> TeamConfig:
    """Reads and validates a team file.

    Parameters
    ----------
    path : str or Path
        The JSON file.

    Returns
    -------
    TeamConfig

    Raises
    ------
    coopdmp.ConfigError
        If the file cannot be read, is not JSON, or a field is missing or wrong.
    """
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as e:
        raise ConfigError(f"config: expected a readable file, got {p} ({e.strerror})") from None
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as e:
        raise ConfigError(f"config: expected JSON, got an error at line {e.lineno}: {e.msg}") from None
    return parse(obj, source=str(p))


def parse(obj: Any, source: str = "<dict>") -> TeamConfig:
    """Validates a team configuration given as a decoded JSON object (see the module docstring).

    Raises
    ------
    coopdmp.ConfigError
        Naming the first wrong field as a JSON path.
    """
    if not isinstance(obj, dict):
        raise _fail("config", "a JSON object", obj)
    allowed = {"format", "kind", "n_dims", "rate_hz", "duration", "staleness_limit", "start_timeout",
               "cooperation", "execution", "dmp", "edges", "edge_gain", "zenoh", "agents", "comment"}
    unknown = sorted(set(obj) - allowed)
    if unknown:
        raise _fail(unknown[0], f"one of the keys {sorted(allowed)}", unknown[0])
    if obj.get("format", FORMAT) != FORMAT:
        raise _fail("format", repr(FORMAT), obj["format"])
    kind = obj.get("kind", "discrete")
    if kind not in ("discrete", "periodic"):
        raise _fail("kind", "'discrete' or 'periodic'", kind)
    n_dims = obj.get("n_dims")
    if isinstance(n_dims, bool) or not isinstance(n_dims, int) or not 1 <= n_dims <= 3:
        raise _fail("n_dims", "1, 2 or 3", n_dims)
    rate = _number(obj, "rate_hz", "", 1000.0, low=0.0, strict=True)
    duration = _number(obj, "duration", "", 3.0, low=0.0, strict=True)
    stale = _number(obj, "staleness_limit", "", 0.05, low=0.0, strict=True)
    start_timeout = _number(obj, "start_timeout", "", 10.0, low=0.0, strict=True)
    if stale < 1.0 / rate:
        raise _fail("staleness_limit", f"at least one control period ({1.0 / rate} s)", stale)

    paper = (10.0, 10.0) if kind == "discrete" else (1.0, 1.0)
    c = _dict(obj, "cooperation", "", {"kappa", "eta", "sync"})
    cooperation = {
        "kappa": _number(c, "kappa", "cooperation", paper[0], low=0.0),
        "eta": _number(c, "eta", "cooperation", paper[1], low=0.0),
        "sync": _number(c, "sync", "cooperation", 0.0, low=0.0),
    }
    e = _dict(obj, "execution", "", {"phase_mode", "scheme", "substeps", "alpha_err", "gamma_err"})
    execution = {
        "phase_mode": e.get("phase_mode", "per_dof"),
        "scheme": e.get("scheme", "euler"),
        "substeps": e.get("substeps", 1),
        "alpha_err": _number(e, "alpha_err", "execution", 0.0, low=0.0),
        "gamma_err": _number(e, "gamma_err", "execution", 0.0, low=0.0),
    }
    if execution["phase_mode"] not in ("per_dof", "shared"):
        raise _fail("execution.phase_mode", "'per_dof' or 'shared'", execution["phase_mode"])
    if execution["scheme"] not in ("euler", "rk4"):
        raise _fail("execution.scheme", "'euler' or 'rk4'", execution["scheme"])
    sub = execution["substeps"]
    if isinstance(sub, bool) or not isinstance(sub, int) or sub < 1:
        raise _fail("execution.substeps", "an integer >= 1", sub)
    dmp = _check_dmp(_dict(obj, "dmp", "", _DMP_KEYS[kind]), "dmp", kind)

    z = _dict(obj, "zenoh", "", {"key_prefix"})
    prefix = z.get("key_prefix", "coopdmp/team")
    if not isinstance(prefix, str) or not prefix or any(ch in prefix for ch in "*$#?") or prefix.endswith("/"):
        raise _fail("zenoh.key_prefix", "a key expression without wildcards or a trailing '/'", prefix)

    raw_agents = obj.get("agents")
    if not isinstance(raw_agents, list) or not raw_agents:
        raise _fail("agents", "a non-empty list of agent objects", raw_agents)
    agents: dict[int, AgentConfig] = {}
    for k, a in enumerate(raw_agents):
        ag = _parse_agent(a, f"agents[{k}]", kind, n_dims, len(raw_agents))
        if ag.id in agents:
            raise _fail(f"agents[{k}].id", f"a unique id (agent {ag.id} is listed twice)", ag.id)
        agents[ag.id] = ag
    ordered = tuple(agents[i] for i in range(len(agents)))
    endpoints = [a.endpoint for a in ordered]
    for a in ordered:
        if endpoints.count(a.endpoint) > 1:
            raise _fail(f"agents[{a.id}].endpoint", "an endpoint of its own", a.endpoint)

    gain = _number(obj, "edge_gain", "", 1.0, low=0.0, strict=True)
    ref = [a.goal if kind == "discrete" else a.start for a in ordered]
    edges = _parse_edges(obj.get("edges"), ref, gain)
    config = TeamConfig(
        kind=kind,
        n_dims=n_dims,
        rate_hz=rate,
        duration=duration,
        staleness_limit=stale,
        start_timeout=start_timeout,
        cooperation=cooperation,
        execution=execution,
        dmp=dmp,
        edges=edges,
        key_prefix=prefix,
        agents=ordered,
        source=source,
        raw=obj,
    )
    # Build everything once so that a bad value (e.g. alpha = 0) fails here, naming the field,
    # rather than in one agent process after the others have started.
    try:
        config.formation()
    except CoopDmpError as err:  # the core's message names the edge, "edges[k]: ..."
        raise ConfigError(str(err)) from None
    for i in range(config.n_agents):
        try:
            config.local_agent(i)
        except ConfigError:
            raise
        except Exception as err:
            raise ConfigError(f"agents[{i}] (its DMP): {err}") from None
    return config


def _check_dmp(d: dict, path: str, kind: str) -> dict:
    out = dict(d)
    for key in ("alpha", "beta", "tau", "gamma", "omega"):
        if key in d:
            _number(d, key, path, low=0.0, strict=True)
    if "overlap" in d:
        v = _number(d, "overlap", path)
        if not 0.0 < v < 1.0:
            raise _fail(f"{path}.overlap", "a number in (0, 1)", v)
    if "n_basis" in d:
        nb = d["n_basis"]
        if isinstance(nb, bool) or not isinstance(nb, int) or nb < 1:
            raise _fail(f"{path}.n_basis", "an integer >= 1", nb)
    if "formulation" in d and d["formulation"] not in ("paper", "ijspeert2013", "pastor2009"):
        raise _fail(f"{path}.formulation", "'paper', 'ijspeert2013' or 'pastor2009'", d["formulation"])
    return out


def _parse_agent(a: Any, path: str, kind: str, n: int, count: int) -> AgentConfig:
    if not isinstance(a, dict):
        raise _fail(path, "an agent object", a)
    allowed = {"id", "endpoint", "start", "goal", "weights", "demo", "dmp", "phase", "inject", "comment"}
    unknown = sorted(set(a) - allowed)
    if unknown:
        raise _fail(f"{path}.{unknown[0]}", f"one of the keys {sorted(allowed)}", unknown[0])
    i = a.get("id")
    if isinstance(i, bool) or not isinstance(i, int) or not 0 <= i < count:
        raise _fail(f"{path}.id", f"an integer in 0..{count - 1} (ids are 0..N-1)", i)
    ep = a.get("endpoint")
    if not isinstance(ep, str) or "/" not in ep:
        raise _fail(f"{path}.endpoint", "a zenoh endpoint such as 'tcp/127.0.0.1:7447'", ep)
    start = _vector(a.get("start"), f"{path}.start", n)
    goal = _vector(a.get("goal", a.get("start")), f"{path}.goal", n)
    weights = None
    if "weights" in a:
        weights = _matrix(a["weights"], f"{path}.weights", n, None)
    demo = None
    if "demo" in a:
        if weights is not None:
            raise _fail(f"{path}.demo", "either weights or demo, not both", "both")
        d = a["demo"]
        if not isinstance(d, dict) or set(d) != {"t", "y"}:
            raise _fail(f"{path}.demo", "an object with 't' and 'y'", d)
        t = np.asarray(d["t"], dtype=float) if isinstance(d["t"], list) else None
        if t is None or t.ndim != 1 or t.size < 3 or not np.all(np.isfinite(t)):
            raise _fail(f"{path}.demo.t", "a list of at least 3 finite times (s)", d["t"])
        demo = (t, _matrix(d["y"], f"{path}.demo.y", t.size, n))
    own = _check_dmp(_dict(a, "dmp", path, _DMP_KEYS[kind]), f"{path}.dmp", kind)
    phase = _vector(a["phase"], f"{path}.phase", n) if "phase" in a else None
    inj = _dict(a, "inject", path, {"delay", "drop", "seed"})
    drop = _number(inj, "drop", f"{path}.inject", 0.0, low=0.0)
    if drop >= 1.0:
        raise _fail(f"{path}.inject.drop", "a probability in [0, 1)", drop)
    seed = inj.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise _fail(f"{path}.inject.seed", "an integer", seed)
    inject = Inject(delay=_number(inj, "delay", f"{path}.inject", 0.0, low=0.0), drop=drop, seed=seed)
    return AgentConfig(i, ep, start, goal, weights, demo, own, phase, inject)


def _parse_edges(raw: Any, ref: Sequence[np.ndarray], gain: float) -> tuple[tuple[int, int, float, float], ...]:
    if not isinstance(raw, list):
        raise _fail("edges", "a list of [i, j], [i, j, d_ij] or [i, j, d_ij, delta_ij]", raw)
    out = []
    implicit = []  # (index in out, i, j): d_ij measured between the reference positions
    for k, e in enumerate(raw):
        where = f"edges[{k}]"
        ok = isinstance(e, list) and 2 <= len(e) <= 4 and all(
            isinstance(v, int) and not isinstance(v, bool) for v in e[:2]
        ) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in e[2:])
        if not ok:
            raise _fail(where, "[i, j], [i, j, d_ij] or [i, j, d_ij, delta_ij]", e)
        i, j = e[0], e[1]
        for v in (i, j):
            if not 0 <= v < len(ref):
                raise _fail(where, f"agent ids in 0..{len(ref) - 1}", e)
        d = float(e[2]) if len(e) > 2 else math.nan
        delta = float(e[3]) if len(e) > 3 else gain
        if len(e) > 2 and not (math.isfinite(d) and d > 0):
            raise _fail(where, "a distance d_ij > 0", e)
        if not (math.isfinite(delta) and delta > 0):
            raise _fail(where, "a gain delta_ij > 0", e)
        if len(e) == 2:
            implicit.append((len(out), i, j))
        out.append((i, j, d, delta))
    # The distances of the reference configuration, measured by the core (eq 9's d_ij), one edge
    # at a time so that an error names the config's own edge; duplicates are caught when the whole
    # formation is built.
    positions = np.asarray(ref)
    for k, i, j in implicit:
        try:
            (_, _, d, _), = Formation.from_positions(positions, edges=[(i, j)], rigidity="ignore").edges
        except CoopDmpError:
            raise _fail(f"edges[{k}]", "two agents at distinct reference positions (goals; starts if periodic)",
                        raw[k]) from None
        out[k] = (i, j, d, out[k][3])
    return tuple(out)
