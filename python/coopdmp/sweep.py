"""Parameter sweeps larger than one machine: :func:`coopdmp.rollout_many` on a Dask cluster.

``rollout_many`` fills the cores of one machine. For thousands of teams (a sweep over gains,
formations or learned models) :func:`dask_rollouts` sends the same job to a Dask
``distributed`` cluster (the ``sweep`` extra)::

    from dask.distributed import Client, LocalCluster
    from coopdmp.sweep import dask_rollouts

    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        results = dask_rollouts(teams, client, dt=1e-3, duration=10.0)

How the work travels: each item is written in coopdmp's own saved format (``coopdmp.to_json``,
the versioned JSON that ``coopdmp.save`` writes), items are grouped into chunks, each chunk is one
Dask task that loads its items and rolls them out with ``rollout_many`` on the worker, and the
records come back as plain numpy arrays. Results are gathered in input order and are bit for bit
what ``rollout_many`` (or each item's own ``rollout``) gives on one machine: the saved format
stores every float so that it parses back to the same bits, and the integrator is deterministic.

Unlike ``rollout_many``, the items themselves are not advanced (they stay on this machine; the
workers roll out copies).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

import coopdmp
from coopdmp._core import (
    CooperativeTeam,
    CoopDmpError,
    DiscreteDMP,
    InvalidArgumentError,
    PeriodicDMP,
    from_json,
    rollout_many,
    to_json,
)
from coopdmp._extras import require

#: The record fields a rollout carries (``coupling`` only for teams).
FIELDS = ("t", "x", "v", "a", "phase")
TEAM_FIELDS = FIELDS + ("coupling",)


@dataclass
class SweepRollout:
    """The record of one item of a distributed sweep, as numpy arrays.

    Attributes are those of :class:`coopdmp.Rollout` (``t``, ``x``, ``v``, ``a``, ``phase``) and,
    for a team, :class:`coopdmp.TeamRollout`'s ``coupling``; shapes are the same.
    """

    kind: str  # "team" or "dmp"
    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    phase: np.ndarray
    coupling: np.ndarray | None = None
    index: int = field(default=-1)

    def __len__(self) -> int:
        return len(self.t)

    def __repr__(self) -> str:
        return f"SweepRollout(index={self.index}, kind={self.kind!r}, x={self.x.shape})"


def _arrays(result) -> dict[str, Any]:
    team = isinstance(result, coopdmp.TeamRollout)
    out = {name: np.array(getattr(result, name)) for name in (TEAM_FIELDS if team else FIELDS)}
    out["kind"] = "team" if team else "dmp"
    return out


def _run_chunk(texts: list[str], dt: float, n_steps, duration) -> list[dict[str, Any]]:
    """One Dask task: load the chunk's items from their saved JSON and roll them out here.

    Failures come back as data (class name, message, the partial record) rather than as raised
    exceptions, so that coopdmp's exception classes never need to travel by pickle.
    """
    items = [from_json(text) for text in texts]
    results = rollout_many(
        items, dt=dt, n_steps=n_steps, duration=duration, threads=1, return_exceptions=True
    )
    out = []
    for r in results:
        if isinstance(r, Exception):
            record = getattr(r, "record", None)
            out.append({
                "error": type(r).__name__,
                "message": str(r),
                "record": _arrays(record) if record is not None else None,
            })
        else:
            out.append(_arrays(r))
    return out


def _saved(item, k: int) -> str:
    if isinstance(item, str):
        obj = from_json(item)  # a saved document: checked here, before anything is sent
        if not isinstance(obj, (CooperativeTeam, DiscreteDMP, PeriodicDMP)):
            raise InvalidArgumentError(
                f"items[{k}]: expected a saved team or DMP, got a saved {type(obj).__name__}"
            )
        return item
    if not isinstance(item, (CooperativeTeam, DiscreteDMP, PeriodicDMP)):
        raise InvalidArgumentError(
            f"items[{k}]: expected a CooperativeTeam, DiscreteDMP, PeriodicDMP or its saved "
            f"JSON, got {type(item).__name__}"
        )
    return to_json(item)


def dask_rollouts(
    items: Sequence,
    client,
    *,
    dt: float = 0.001,
    n_steps: int | None = None,
    duration: float | None = None,
    chunk: int | None = None,
    return_exceptions: bool = False,
) -> list:
    """Rolls out many teams or DMPs on a Dask cluster, results in input order.

    Parameters
    ----------
    items : sequence of CooperativeTeam, DiscreteDMP, PeriodicDMP or str
        What to roll out, or their saved JSON (``coopdmp.to_json``); kinds may be mixed.
    client : dask.distributed.Client
        The cluster to run on.
    dt, n_steps, duration
        As for :func:`coopdmp.rollout_many` (s, steps, s); checked here before anything is sent.
    chunk : int, optional
        Items per Dask task (default: enough for about four tasks per worker thread).
    return_exceptions : bool
        False (default): the first failing item (lowest index) raises its coopdmp error, with
        ``index`` set, after every task finished. True: each failure is returned in its place.

    Returns
    -------
    list of SweepRollout (or of exceptions in place, with ``return_exceptions=True``)

    Raises
    ------
    MissingExtraError
        dask.distributed is not installed (``pip install 'coopdmp[sweep]'``).
    InvalidArgumentError
        Bad items, an empty list, a bad ``dt``/``n_steps``/``duration``/``chunk``, a client that
        is not a ``dask.distributed.Client``.
    DivergenceError, CoopDmpError
        An item failed on its worker (see ``return_exceptions``).
    """
    distributed = require("distributed", "sweep", "coopdmp.sweep.dask_rollouts")
    if not isinstance(client, distributed.Client):
        raise InvalidArgumentError(
            f"client: expected a dask.distributed.Client, got {type(client).__name__}"
        )
    if isinstance(items, (str, bytes)) or not hasattr(items, "__len__"):
        raise InvalidArgumentError(f"items: expected a list of teams or DMPs, got {type(items).__name__}")
    if len(items) == 0:
        raise InvalidArgumentError("items: expected at least one team or DMP, got an empty list")
    if not isinstance(return_exceptions, bool):
        raise InvalidArgumentError(f"return_exceptions: expected True or False, got {return_exceptions!r}")
    texts = [_saved(item, k) for k, item in enumerate(items)]
    _check_rollout_args(dt, n_steps, duration)
    if chunk is None:
        workers = max(1, sum(client.nthreads().values()))
        chunk = max(1, -(-len(texts) // (4 * workers)))
    elif isinstance(chunk, bool) or not isinstance(chunk, (int, np.integer)) or chunk < 1:
        raise InvalidArgumentError(f"chunk: expected a positive int, got {chunk!r}")
    chunks = [texts[i : i + int(chunk)] for i in range(0, len(texts), int(chunk))]
    futures = client.map(_run_chunk, chunks, dt=dt, n_steps=n_steps, duration=duration, pure=False)
    gathered = client.gather(futures)
    out, first_error = [], None
    for k, entry in enumerate(r for part in gathered for r in part):
        if "error" in entry:
            err = _rebuild_error(entry, k)
            out.append(err)
            if first_error is None:
                first_error = err
        else:
            out.append(_rollout(entry, k))
    if first_error is not None and not return_exceptions:
        first_error.results = out
        raise first_error
    return out


def _check_rollout_args(dt, n_steps, duration) -> None:
    """The core checks ``dt``, ``n_steps`` and ``duration`` itself, with rollout_many's rules and
    messages, on a one-kernel 1-D DMP (a 10 s probe at 1 kHz costs a few ms)."""
    rollout_many([DiscreteDMP(1, 1)], dt=dt, n_steps=n_steps, duration=duration, threads=1)


def _rollout(entry: dict[str, Any], k: int) -> SweepRollout:
    kind = entry.pop("kind")
    return SweepRollout(kind=kind, index=k, **entry)


def _rebuild_error(entry: dict[str, Any], k: int) -> Exception:
    cls = getattr(coopdmp, entry["error"], None)
    if not (isinstance(cls, type) and issubclass(cls, Exception)):
        cls = RuntimeError
    message = entry["message"]
    # The worker's rollout_many numbered the item within its chunk: renumber it in the sweep.
    if message.startswith("items["):
        message = message.split(": ", 1)[1] if ": " in message else message
    err = cls(f"items[{k}]: {message}")
    err.index = k
    if entry.get("record") is not None:
        err.record = _rollout(dict(entry["record"]), k)
    return err
