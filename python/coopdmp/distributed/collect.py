"""Merging the records of a distributed run into the arrays of a single-process team rollout.

Each agent writes its own record (``AgentRecord.save``); :func:`collect` stacks them by step
index into ``(T, N, n)`` arrays, the layout of :class:`coopdmp.TeamRollout`, so the two can be
compared row by row: row ``k`` is the state at the start of step ``k`` for every agent, and the
coupling each agent's step ``k`` used. A killed agent's partial record stands in for its missing
final one (``pad=True`` keeps the rows the others ran on).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np


@dataclass
class DistributedRollout:
    """The merged records of N agents (T rows: the steps every agent completed).

    Attributes
    ----------
    t : ndarray, shape (T,)
        Agent time of each row (s), ``k dt``.
    x, v, a, phase, coupling : ndarray, shape (T, N, n)
        Desired positions (m), commanded velocities (m/s), accelerations of the transformation
        systems (m/s^2), phases, cooperation terms (m): the fields of a team rollout.
    held : ndarray of bool, shape (T, N)
        Whether each agent was holding.
    ages : ndarray, shape (T, N, N)
        ``ages[k, i, j]``: age (s) of agent ``j``'s state used by agent ``i`` at step ``k``; NaN
        where ``j`` is not a neighbour of ``i``, inf where it was never heard.
    wall : ndarray, shape (T, N)
        Unix time (s) of each agent's tick ``k``: the spread of a row is the agents' skew.
    lateness : ndarray, shape (T, N)
        How late each tick started after its deadline (s).
    rx_latency : list of ndarray
        Per agent, the latency (s, arrival minus send time) of every message it received.
    events : list of dict
        Every agent's events (hold, resume, start, finished, ...), sorted by wall time.
    meta : list of dict
        Each agent's record header.
    """

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    phase: np.ndarray
    coupling: np.ndarray
    held: np.ndarray
    ages: np.ndarray
    wall: np.ndarray
    lateness: np.ndarray
    rx_latency: list
    events: list
    meta: list

    def __len__(self) -> int:
        return len(self.t)


def load_record(path: str | Path) -> dict:
    """One agent's record as a dict of arrays plus ``meta`` and ``events`` (decoded).

    Where ``path`` does not exist but its partial record does (``a0.partial.npz`` beside
    ``a0.npz``: the agent was killed before writing the final one), that is read instead; its
    ``meta["partial"]`` is True and it holds the rows up to the agent's last flush."""
    p = Path(path)
    if not p.exists():
        part = p.with_name(p.stem + ".partial.npz")
        if part.exists():
            p = part
    with np.load(p) as z:
        out = {k: z[k] for k in z.files}
    out["meta"] = json.loads(str(out["meta"]))
    out["events"] = json.loads(str(out["events"]))
    return out


def collect(paths: Sequence[str | Path], *, pad: bool = False) -> DistributedRollout:
    """Merges agent records into team-rollout arrays.

    Parameters
    ----------
    paths : sequence of path
        One record per agent, any order (each names its agent).
    pad : bool
        False (default): keep the rows every agent has. True: keep the longest record's rows and
        fill the missing ones (an agent that stopped early, e.g. was killed) with NaN.

    Returns
    -------
    DistributedRollout

    Raises
    ------
    ValueError
        If the records are not of one team (agent count, dimension, dt) or an agent is missing
        or given twice.
    """
    recs = [load_record(p) for p in paths]
    if not recs:
        raise ValueError("paths: expected at least one record, got none")
    m0 = recs[0]["meta"]
    n_agents, n, dt = m0["n_agents"], m0["n_dims"], m0["dt"]
    by_id: dict[int, dict] = {}
    for p, r in zip(paths, recs):
        m = r["meta"]
        if (m["n_agents"], m["n_dims"], m["dt"]) != (n_agents, n, dt):
            raise ValueError(f"{p}: expected a record of the same team (N={n_agents}, n={n}, dt={dt}), got "
                             f"N={m['n_agents']}, n={m['n_dims']}, dt={m['dt']}")
        if m["agent"] in by_id:
            raise ValueError(f"{p}: expected one record per agent, got agent {m['agent']} twice")
        by_id[m["agent"]] = r
    if not pad and len(by_id) != n_agents:
        missing = sorted(set(range(n_agents)) - set(by_id))
        raise ValueError(f"paths: expected records of all {n_agents} agents, missing {missing} (use pad=True)")
    lengths = [len(r["t"]) for r in by_id.values()]
    rows = max(lengths) if pad else min(lengths)

    def stack(key: str, shape: tuple, fill=np.nan, dtype=float) -> np.ndarray:
        out = np.full((rows, n_agents) + shape, fill, dtype=dtype)
        for i, r in by_id.items():
            m = min(rows, len(r[key]))
            out[:m, i] = r[key][:m]
        return out

    ages = np.full((rows, n_agents, n_agents), np.nan)
    for i, r in by_id.items():
        m = min(rows, len(r["ages"]))
        for s, j in enumerate(r["neighbours"]):
            ages[:m, i, j] = r["ages"][:m, s]
    events = sorted((e for r in by_id.values() for e in r["events"]), key=lambda e: e["wall"])
    return DistributedRollout(
        t=np.arange(rows) * dt,
        x=stack("x", (n,)),
        v=stack("v", (n,)),
        a=stack("a", (n,)),
        phase=stack("phase", (n,)),
        coupling=stack("coupling", (n,)),
        held=stack("held", (), False, bool),
        ages=ages,
        wall=stack("wall", ()),
        lateness=stack("lateness", ()),
        rx_latency=[by_id[i]["rx_latency"] if i in by_id else np.zeros(0) for i in range(n_agents)],
        events=events,
        meta=[by_id[i]["meta"] if i in by_id else None for i in range(n_agents)],
    )
