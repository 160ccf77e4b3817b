"""The team file shared by every agent of a distributed run: one JSON file.

Every agent process reads the same file and picks its own entry by ``--id``; nothing else is
exchanged before the run, so the file is the whole agreement between the controllers. It is the
core's team file (``coopdmp.save(team, path)``: kind ``discrete_team`` or ``periodic_team``, the
agents' fitted DMPs with their starts, goals and phases, the formation, the per-DoF gains, the
execution settings; validated by the Rust loader, errors naming the JSON path) plus one section,
``distributed``, with what only a distributed run needs (validated here)::

    {
      "format": "coopdmp", "kind": "discrete_team", "version": 2,
      "dmps": [...], "formation": {...}, "cooperation": {...}, "execution": {...},
      "coupling": [...],                 # the core's team fields (see coopdmp::io)
      "comment": "...",                  # optional, anywhere at the top level
      "distributed": {
        "rate_hz": 1000.0,               # control loop rate; dt = 1 / rate_hz (s)
        "duration": 3.0,                 # s of movement per run (CLI --duration overrides)
        "staleness_limit": 0.05,         # s: a neighbour's state older than this makes an agent hold
        "start_timeout": 10.0,           # s to wait for every neighbour before giving up
        "run_id": "3f9c0a1b2c3d4e5f",    # this run's name (1-64 of A-Z a-z 0-9 _ -): in every key and
                                         # message; messages of another run are never used
        "abort_after": 1.0,              # s held without a break before an agent aborts its run
        "workspace_bound": 10.0,         # m: a received position beyond this (any DoF) is dropped
        "velocity_bound": 10.0,          # m/s: likewise for a received velocity
        "clock_tolerance": 0.01,         # s a received time stamp may lie in the future (clock skew)
        "goal_tolerance": 0.01,          # m: a discrete agent farther than this from its goal at the
                                         # end of the duration ends "incomplete" (periodic: unused)
        "record_flush": 1.0,             # s between flushes of the partial record (see runner)
        "security": {"certs": "certs"},  # TLS, a certificate per agent, access control (see
                                         # security); "none": plain tcp on a trusted bench;
                                         # absent: plain tcp with a warning
        "zenoh": {"key_prefix": "coopdmp/team"},
        "agents": [                      # one per agent of the team, ids 0..N-1 in any order
          {"id": 0, "endpoint": "tls/127.0.0.1:7447",    # tcp/ without certificates
           "inject": {"delay": 0.0, "drop": 0.0, "seed": 0}},   # optional test faults
          ...
        ]
      }
    }

Fields of ``distributed`` with a default may be left out. ``run_id`` defaults to a hash of the
file's content: two runs of one unchanged file then share it, so an earlier run's messages (a
replayed FINISHED) would pass as this run's; :func:`write` puts a fresh random one in every file it
writes, and ``coopdmp agent --run-id`` overrides the file's (give every agent the same). :func:`write` makes such a file from a
:class:`coopdmp.CooperativeTeam` (fit the DMPs, build the team, set gains, goals and phases, then
write it with the endpoints). :func:`secure_file` turns a file into its secure twin (``tls/``
endpoints, ``security`` naming a certificate folder). Errors are :class:`coopdmp.ConfigError` with the message
``"field: expected X, got Y"``, the field written as a JSON path (``dmps[1].goal[0]``,
``distributed.agents[2].endpoint``).
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import secrets
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping, Sequence, Union

import numpy as np

from coopdmp import (
    ConfigError,
    CooperativeTeam,
    CoopDmpError,
    DiscreteDMP,
    Formation,
    LocalAgent,
    PeriodicDMP,
    from_json,
    to_json,
)
from coopdmp.distributed.security import Security

#: The ``format`` of the file: the core's.
FORMAT = "coopdmp"
#: The distributed-only section.
SECTION = "distributed"
#: The distributed format before the core's team schema was used (no longer read).
LEGACY_FORMAT = "coopdmp-team/1"

Dmp = Union[DiscreteDMP, PeriodicDMP]

_KINDS = {"discrete_team": "discrete", "periodic_team": "periodic"}
_SECTION_KEYS = {"rate_hz", "duration", "staleness_limit", "start_timeout", "zenoh", "agents", "comment",
                 "run_id", "abort_after", "workspace_bound", "velocity_bound", "clock_tolerance",
                 "goal_tolerance", "record_flush", "security"}
_RUN_ID = re.compile(r"[A-Za-z0-9_-]{1,64}")
_AGENT_KEYS = {"id", "endpoint", "inject", "comment"}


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
    """One agent's entry: its id, endpoint and injected faults, and (read from the team) where
    it starts and where it goes."""

    id: int
    endpoint: str
    inject: Inject
    start: np.ndarray
    goal: np.ndarray


@dataclass(frozen=True)
class TeamConfig:
    """A validated team file. Build with :func:`load` or :func:`parse`."""

    kind: str
    n_dims: int
    rate_hz: float
    duration: float
    staleness_limit: float
    start_timeout: float
    key_prefix: str
    agents: tuple[AgentConfig, ...]
    team_json: str = field(repr=False)
    run_id: str = "run"
    abort_after: float = 1.0
    workspace_bound: float = 10.0
    velocity_bound: float = 10.0
    clock_tolerance: float = 0.01
    goal_tolerance: float = 0.01
    record_flush: float = 1.0
    security: Security = Security()
    source: str = "<dict>"
    raw: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def dt(self) -> float:
        """Control period (s), ``1 / rate_hz``."""
        return 1.0 / self.rate_hz

    @property
    def run_tag(self) -> int:
        """The 64-bit tag of :attr:`run_id` that every state message carries (first 8 bytes of
        its BLAKE2b hash, little-endian)."""
        return int.from_bytes(hashlib.blake2b(self.run_id.encode(), digest_size=8).digest(), "little")

    def state_key(self, i: int) -> str:
        """The Zenoh key agent ``i`` publishes its state on in this run."""
        return f"{self.key_prefix}/run/{self.run_id}/agent/{i}/state"

    def event_key(self, i: int) -> str:
        """The Zenoh key of agent ``i``'s events in this run."""
        return f"{self.key_prefix}/run/{self.run_id}/agent/{i}/event"

    def with_run_id(self, run_id: str) -> "TeamConfig":
        """The same team under another run id (raises :class:`coopdmp.ConfigError` if invalid)."""
        return replace(self, run_id=_run_id(run_id, "run_id"))

    @property
    def n_agents(self) -> int:
        """Agents N."""
        return len(self.agents)

    def agent(self, i: int) -> AgentConfig:
        """The entry of agent ``i`` (raises :class:`coopdmp.ConfigError` if there is none)."""
        if not (0 <= i < len(self.agents)):
            raise _fail("id", f"an agent id in 0..{len(self.agents) - 1}", i)
        return self.agents[i]

    def team(self) -> CooperativeTeam:
        """The single-process :class:`coopdmp.CooperativeTeam` of the file (a fresh one per call)."""
        return from_json(self.team_json)

    def formation(self) -> Formation:
        """The neighbour graph with every edge's ``d_ij`` and ``delta_ij``."""
        return self.team().formation

    def neighbours(self, i: int) -> list[int]:
        """The neighbours of agent ``i`` in the formation's edge order."""
        return self.formation().neighbours(i)

    def dmp_of(self, i: int) -> Dmp:
        """Agent ``i``'s DMP as the file holds it (a copy)."""
        return self.team().dmps[i]

    def local_agent(self, i: int) -> LocalAgent:
        """Agent ``i``'s :class:`coopdmp.LocalAgent`: the team's member ``i`` as it stands."""
        return self.team().local_agent(self.agent(i).id)

    def zenoh_json(self, i: int) -> dict:
        """Zenoh session configuration of agent ``i``: peer mode, listening on its endpoint,
        connecting to its neighbours' endpoints (retried in the background until they listen),
        multicast and gossip scouting off, no scouting delay at open; in the secure mode also its
        TLS certificate and the access control of :mod:`.security`.

        Raises
        ------
        coopdmp.ConfigError
            In the secure mode, if agent ``i``'s certificate files are missing or wrong.
        """
        from coopdmp.distributed.security import session_json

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
            **session_json(self, i),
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
    """Validates a team file given as a decoded JSON object (see the module docstring): the team
    by the core's loader, the ``distributed`` section here.

    Parameters
    ----------
    obj : dict
        The decoded file.
    source : str, optional
        Where it came from: a relative ``security.certs`` folder is taken relative to this file's
        folder (``"<dict>"``, the default: relative to the working directory).

    Returns
    -------
    TeamConfig

    Raises
    ------
    coopdmp.ConfigError
        Naming the first wrong field as a JSON path.
    """
    if not isinstance(obj, dict):
        raise _fail("config", "a JSON object", obj)
    if obj.get("format") == LEGACY_FORMAT:
        raise _fail(
            "format",
            f"{FORMAT!r} (a core team file with a {SECTION!r} section; {LEGACY_FORMAT} files are "
            "no longer read: build the team and write it with coopdmp.distributed.write)",
            obj["format"],
        )
    kind = obj.get("kind")
    if kind not in _KINDS:
        raise _fail("kind", "'discrete_team' or 'periodic_team'", kind)
    if SECTION not in obj:
        raise _fail(SECTION, "the section of the distributed settings (required)", "nothing")
    sec = _dict(obj, SECTION, "", _SECTION_KEYS)
    settings = _parse_section(sec)
    settings["security"] = security = _parse_security(sec, source)
    if "run_id" not in sec:
        settings["run_id"] = hashlib.blake2b(json.dumps(obj, sort_keys=True).encode(), digest_size=8).hexdigest()
    team_doc = {k: v for k, v in obj.items() if k not in (SECTION, "comment")}
    team_json = json.dumps(team_doc)
    team = from_json(team_json)  # the core's checks; ConfigError names the field
    n = team.n_agents
    raw_agents = sec.get("agents")
    if not isinstance(raw_agents, list) or len(raw_agents) != n:
        raise _fail(f"{SECTION}.agents", f"a list of {n} agent objects (one per agent of the team)", raw_agents)
    starts = np.array([d.start for d in team.dmps])
    goals = team.goals
    agents: dict[int, AgentConfig] = {}
    for k, a in enumerate(raw_agents):
        i, endpoint, inject = _parse_agent(a, f"{SECTION}.agents[{k}]", n)
        if i in agents:
            raise _fail(f"{SECTION}.agents[{k}].id", f"a unique id (agent {i} is listed twice)", i)
        agents[i] = AgentConfig(i, endpoint, inject, starts[i].copy(), goals[i].copy())
    ordered = tuple(agents[i] for i in range(n))
    endpoints = [a.endpoint for a in ordered]
    for k, a in enumerate(raw_agents):
        if endpoints.count(a["endpoint"]) > 1:
            raise _fail(f"{SECTION}.agents[{k}].endpoint", "an endpoint of its own", a["endpoint"])
        tls = a["endpoint"].startswith("tls/")
        if security.authenticated and not tls:
            raise _fail(f"{SECTION}.agents[{k}].endpoint",
                        f"a 'tls/host:port' endpoint ({SECTION}.security names certificates)", a["endpoint"])
        if tls and not security.authenticated:
            raise _fail(f"{SECTION}.agents[{k}].endpoint",
                        f"a plain endpoint such as 'tcp/127.0.0.1:7447' (a tls/ one needs "
                        f"{SECTION}.security.certs)", a["endpoint"])
    config = TeamConfig(
        kind=_KINDS[kind],
        n_dims=team.n_dims,
        agents=ordered,
        team_json=team_json,
        source=source,
        raw=obj,
        **settings,
    )
    # Build every agent once so that what an agent cannot be (more than 3 DoFs, a team switched
    # off) fails here rather than in one agent process after the others have started.
    for i in range(n):
        try:
            team.local_agent(i)
        except CoopDmpError as err:
            raise ConfigError(f"dmps[{i}] (agent {i}): {err}") from None
    return config


def _parse_section(sec: dict) -> dict:
    path = SECTION
    rate = _number(sec, "rate_hz", path, 1000.0, low=0.0, strict=True)
    duration = _number(sec, "duration", path, 3.0, low=0.0, strict=True)
    stale = _number(sec, "staleness_limit", path, 0.05, low=0.0, strict=True)
    start_timeout = _number(sec, "start_timeout", path, 10.0, low=0.0, strict=True)
    if stale < 1.0 / rate:
        raise _fail(f"{path}.staleness_limit", f"at least one control period ({1.0 / rate} s)", stale)
    z = _dict(sec, "zenoh", path, {"key_prefix"})
    prefix = z.get("key_prefix", "coopdmp/team")
    if not isinstance(prefix, str) or not prefix or any(ch in prefix for ch in "*$#?") or prefix.endswith("/"):
        raise _fail(f"{path}.zenoh.key_prefix", "a key expression without wildcards or a trailing '/'", prefix)
    out = dict(rate_hz=rate, duration=duration, staleness_limit=stale, start_timeout=start_timeout,
               key_prefix=prefix)
    if "run_id" in sec:
        out["run_id"] = _run_id(sec["run_id"], f"{path}.run_id")
    out["abort_after"] = _number(sec, "abort_after", path, 1.0, low=0.0, strict=True)
    out["workspace_bound"] = _number(sec, "workspace_bound", path, 10.0, low=0.0, strict=True)
    out["velocity_bound"] = _number(sec, "velocity_bound", path, 10.0, low=0.0, strict=True)
    out["clock_tolerance"] = _number(sec, "clock_tolerance", path, 0.01, low=0.0)
    out["goal_tolerance"] = _number(sec, "goal_tolerance", path, 0.01, low=0.0, strict=True)
    out["record_flush"] = _number(sec, "record_flush", path, 1.0, low=0.0, strict=True)
    return out


def _parse_security(sec: dict, source: str) -> Security:
    where = f"{SECTION}.security"
    if "security" not in sec:
        return Security()
    v = sec["security"]
    if v == "none":
        return Security("none")
    if not isinstance(v, dict):
        raise _fail(where, '{"certs": "<folder>"} (TLS with a certificate per agent) or "none" '
                           "(plain links on a trusted bench)", v)
    unknown = sorted(set(v) - {"certs", "comment"})
    if unknown:
        raise _fail(f"{where}.{unknown[0]}", "one of the keys ['certs', 'comment']", unknown[0])
    certs = v.get("certs")
    if not isinstance(certs, str) or not certs:
        raise _fail(f"{where}.certs", "the certificate folder (a path relative to the team file)", certs)
    base = Path(source).parent if source != "<dict>" else Path.cwd()
    return Security("tls", (base / certs).resolve())


def _run_id(v: Any, where: str) -> str:
    if not isinstance(v, str) or not _RUN_ID.fullmatch(v):
        raise _fail(where, "1 to 64 of the characters A-Z a-z 0-9 _ -", v)
    return v


def _parse_agent(a: Any, path: str, count: int) -> tuple[int, str, Inject]:
    if not isinstance(a, dict):
        raise _fail(path, "an agent object", a)
    unknown = sorted(set(a) - _AGENT_KEYS)
    if unknown:
        raise _fail(f"{path}.{unknown[0]}", f"one of the keys {sorted(_AGENT_KEYS)}", unknown[0])
    i = a.get("id")
    if isinstance(i, bool) or not isinstance(i, int) or not 0 <= i < count:
        raise _fail(f"{path}.id", f"an integer in 0..{count - 1} (ids are 0..N-1)", i)
    ep = a.get("endpoint")
    if not isinstance(ep, str) or "/" not in ep:
        raise _fail(f"{path}.endpoint", "a zenoh endpoint such as 'tcp/127.0.0.1:7447'", ep)
    inj = _dict(a, "inject", path, {"delay", "drop", "seed"})
    drop = _number(inj, "drop", f"{path}.inject", 0.0, low=0.0)
    if drop >= 1.0:
        raise _fail(f"{path}.inject.drop", "a probability in [0, 1)", drop)
    seed = inj.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise _fail(f"{path}.inject.seed", "an integer", seed)
    inject = Inject(delay=_number(inj, "delay", f"{path}.inject", 0.0, low=0.0), drop=drop, seed=seed)
    return i, ep, inject


def write(
    team: CooperativeTeam,
    endpoints: Sequence[str],
    *,
    rate_hz: float = 1000.0,
    duration: float = 3.0,
    staleness_limit: float = 0.05,
    start_timeout: float = 10.0,
    key_prefix: str = "coopdmp/team",
    inject: Mapping[int, Mapping[str, float]] | None = None,
    comment: str | None = None,
    run_id: str | None = None,
    security: str | Mapping[str, str] | None = None,
    **settings: float,
) -> dict:
    """The team file of ``team`` as it stands, for agents listening on ``endpoints``.

    Parameters
    ----------
    team : CooperativeTeam
        The team (its DMPs, starts, goals, phases, gains and execution settings go in the file).
    endpoints : sequence of str
        Agent ``i``'s zenoh endpoint, e.g. ``'tcp/127.0.0.1:7447'``.
    rate_hz, duration, staleness_limit, start_timeout, key_prefix
        The distributed settings (see the module docstring).
    inject : dict, optional
        ``{agent id: {"delay": s, "drop": p, "seed": k}}``: faults for tests.
    comment : str, optional
        A note kept at the top of the file.
    run_id : str, optional
        The run's id (default: 16 random hex digits, a fresh one per call).
    security : str or dict, optional
        ``{"certs": folder}`` (the endpoints must then be ``tls/``) or ``"none"`` (see
        :mod:`.security`; default: absent, plain links with a warning).
    **settings
        Any other field of the ``distributed`` section (``abort_after``, ``workspace_bound``, ...).

    Returns
    -------
    dict
        The decoded file (``json.dump`` it), validated by :func:`parse`.
    """
    obj = json.loads(to_json(team))
    section: dict[str, Any] = {
        "rate_hz": rate_hz,
        "duration": duration,
        "staleness_limit": staleness_limit,
        "start_timeout": start_timeout,
        "run_id": secrets.token_hex(8) if run_id is None else run_id,
        **settings,
        **({} if security is None else {"security": security if isinstance(security, str) else dict(security)}),
        "zenoh": {"key_prefix": key_prefix},
        "agents": [{"id": i, "endpoint": ep} for i, ep in enumerate(endpoints)],
    }
    for i, faults in (inject or {}).items():
        section["agents"][i]["inject"] = dict(faults)
    obj[SECTION] = section
    if comment is not None:
        obj["comment"] = comment
    parse(obj)
    return obj


def secure_file(config: TeamConfig, certs: str = ".") -> dict:
    """The team file of ``config`` in the secure mode: every endpoint ``tls/`` at the same host
    and port, ``distributed.security`` naming the certificate folder ``certs`` (relative to where
    the file will be written). :func:`.certs.init_certs` writes it beside the certificates.

    Parameters
    ----------
    config : TeamConfig
        The team file (plain or already secure).
    certs : str
        The folder of the certificates, relative to the new file (default: its own folder).

    Returns
    -------
    dict
        The decoded file (``json.dump`` it).

    Raises
    ------
    coopdmp.ConfigError
        If an endpoint is neither ``tcp/`` nor ``tls/`` (no other link has certificates).
    """
    obj = json.loads(json.dumps(config.raw))
    sec = obj[SECTION]
    for k, a in enumerate(sec["agents"]):
        proto, _, address = a["endpoint"].partition("/")
        if proto not in ("tcp", "tls"):
            raise _fail(f"{SECTION}.agents[{k}].endpoint", "a tcp/ or tls/ endpoint to secure", a["endpoint"])
        a["endpoint"] = f"tls/{address}"
    sec["security"] = {"certs": certs}
    return obj
