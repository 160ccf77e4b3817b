"""Saving, loading, copying and pickling coopdmp objects.

The files are the versioned JSON of the Rust core (``coopdmp._core.to_json``): this module only
reads and writes them. See the Rust docs of ``coopdmp::io`` for the schema; every file starts
with ``{"format": "coopdmp", "kind": ..., "version": 2}`` and version 1 files still load. A file
holds the object's live state (a team's per-DoF gains, goals, phases, cooperation switch and ramp,
its clock), so the loaded object does what the saved one would do next, bit for bit.

``copy.copy``, ``copy.deepcopy`` and ``pickle`` go through the same text: importing coopdmp
registers a reducer (``copyreg``) for every class :func:`save` takes, so a pickled team is its
JSON file, checked on unpickling as :func:`load` checks it, and ``multiprocessing.Pool`` or
joblib sweeps over teams work. Unpickling runs no code from the stream other than
:func:`restore`: a foreign, truncated or edited file raises :class:`coopdmp.ConfigError` naming
the JSON path of the field (``"forcing.models[0].fields[3].m"``), and nothing is half loaded.

The scene's and the real-time loop's results (:class:`SceneRecords`, :class:`LoopResult`) and a
:class:`Timeline` are plain data without a JSON kind: they pickle as their arrays, rebuilt by
:func:`restore_records` (shapes and dtypes checked) and :func:`restore_timeline` (the timeline's
calls replayed). Objects holding a live resource (:data:`UNPICKLABLE`: a physics world, a socket,
a thread) refuse ``copy`` and ``pickle`` with a ``TypeError`` saying what to do instead.
"""

from __future__ import annotations

import copyreg
import os
import tempfile
from typing import Union

from coopdmp._core import (
    AgentLoop,
    BeamScene,
    ConfigError,
    CooperativeTeam,
    DiscreteDMP,
    Formation,
    MAX_DOCUMENT_BYTES,
    LocalAgent,
    LoopResult,
    Lwpr,
    PeriodicDMP,
    PeriodicQuaternionDMP,
    PoseDMP,
    PoseTeam,
    QuaternionDMP,
    RealtimeLoop,
    Rollout,
    SceneRecords,
    SceneRobot,
    SimRobot,
    TeamRollout,
    Timeline,
    UdpRobot,
    from_json,
    to_json,
)

from coopdmp.bags import BagDemo, demos_from_bag  # demonstrations from ROS bags (extra 'ros')

#: The classes that :func:`save`, ``copy`` and ``pickle`` take.
SAVEABLE_CLASSES = (
    DiscreteDMP,
    PeriodicDMP,
    QuaternionDMP,
    PeriodicQuaternionDMP,
    PoseDMP,
    Lwpr,
    Formation,
    CooperativeTeam,
    PoseTeam,
    LocalAgent,
    Rollout,
    TeamRollout,
)

Saveable = Union[SAVEABLE_CLASSES]  # the same classes, as one annotation

__all__ = [
    "BagDemo",
    "SAVEABLE_CLASSES",
    "UNPICKLABLE",
    "demos_from_bag",
    "load",
    "restore",
    "restore_records",
    "restore_timeline",
    "save",
]


def save(obj: Saveable, path: str | os.PathLike[str]) -> None:
    """Write ``obj``'s live state to ``path`` as JSON.

    Parameters
    ----------
    obj : DiscreteDMP, PeriodicDMP, QuaternionDMP, PeriodicQuaternionDMP, PoseDMP, Lwpr, Formation, CooperativeTeam, PoseTeam, LocalAgent, Rollout or TeamRollout
        The object; a team or agent is saved as it stands now (gains, goals, state).
    path : str or os.PathLike
        Where to write. The text goes to a fresh temporary file next to ``path`` (a unique name
        per call, so concurrent saves from several threads do not share it) and is renamed over
        ``path``: an interrupted save never leaves a truncated file behind.

    Raises
    ------
    InvalidArgumentError
        ``obj`` is not one of the classes above (nothing is written).
    RuntimeError
        ``obj`` is in use by another thread.
    """
    text = to_json(obj)
    path = os.fspath(path)
    directory = os.path.dirname(path) or "."
    fd, tmp = tempfile.mkstemp(prefix=os.path.basename(path) + ".", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def load(path: str | os.PathLike[str], *, max_bytes: int = MAX_DOCUMENT_BYTES) -> Saveable:
    """Read an object saved by :func:`save`; its ``kind`` picks the class.

    Parameters
    ----------
    path : str or os.PathLike
        A file written by :func:`save` (schema version 1 or 2).
    max_bytes : int, optional
        The largest file read (default ``MAX_DOCUMENT_BYTES``, 64 MiB): a larger one is a
        ConfigError before it is read, so that a huge or crafted file cannot take the memory
        (reading costs up to about 16 times the file size). Raise it for larger models.

    Returns
    -------
    DiscreteDMP, PeriodicDMP, QuaternionDMP, PeriodicQuaternionDMP, PoseDMP, Lwpr, Formation, CooperativeTeam, PoseTeam, LocalAgent, Rollout or TeamRollout

    Raises
    ------
    ConfigError
        An unknown version, a malformed, truncated or edited file (the message names the JSON
        path of the field; an edit that passes every check fails the ``checksum``), or a file
        larger than ``max_bytes``.
    OSError
        The file cannot be read.
    """
    with open(os.fspath(path), "rb") as f:
        size = os.fstat(f.fileno()).st_size
        if size > max_bytes:
            raise ConfigError(
                f"(document): expected a document of at most {max_bytes} bytes "
                f"(MAX_DOCUMENT_BYTES = {MAX_DOCUMENT_BYTES}; pass max_bytes to read a larger "
                f"one), got {size} bytes"
            )
        # One byte past the limit is enough to know a file grew after fstat.
        data = f.read(max_bytes + 1)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        # A binary or mis-encoded file is a malformed document, like a truncated one.
        raise ConfigError(
            f"(document): expected UTF-8 text, got an undecodable byte at offset {e.start}"
        ) from None
    return from_json(text, max_bytes=max_bytes)


def restore(text: str) -> Saveable:
    """The object of a JSON text: what ``pickle`` and ``copy`` call to rebuild an object.

    The same as :func:`coopdmp.from_json`; kept as a module-level function so that pickles name
    ``coopdmp.io.restore`` and stay loadable whatever the extension module is called.
    """
    return from_json(text)


def _reduce(obj: Saveable) -> tuple[object, tuple[str]]:
    return restore, (to_json(obj),)


for _cls in SAVEABLE_CLASSES:
    copyreg.pickle(_cls, _reduce)
del _cls


# --- records and schedules of the scene and the real-time loop ---------------------------------
# They are plain data without a JSON kind: they pickle as their arrays (numpy's own pickling),
# rebuilt by the class's checked ``_from_dict`` (shapes and dtypes) or, for a Timeline, by
# replaying its public calls.


def restore_records(cls_name: str, fields: dict) -> SceneRecords | LoopResult:
    """A :class:`SceneRecords` or :class:`LoopResult` from its ``to_dict()`` (what ``pickle``
    and ``copy`` call)."""
    cls = {"SceneRecords": SceneRecords, "LoopResult": LoopResult}[cls_name]
    return cls._from_dict(fields)


def restore_timeline(initial: bool, pushes: list, holds: list, switches: list) -> Timeline:
    """A :class:`Timeline` rebuilt by the calls that made it, in their order (what ``pickle``
    and ``copy`` call); each call checks its values as it did the first time."""
    tl = Timeline(cooperation=initial)
    for agent, t0, t1, force in pushes:
        tl.push(agent, t0, t1, force)
    for agent, t0, t1 in holds:
        tl.hold(agent, t0, t1)
    for t, on in switches:
        tl.cooperation(t, on)
    return tl


def _reduce_records(obj: SceneRecords | LoopResult) -> tuple[object, tuple[str, dict]]:
    return restore_records, (type(obj).__name__, obj.to_dict())


def _reduce_timeline(tl: Timeline) -> tuple[object, tuple[bool, list, list, list]]:
    return restore_timeline, (tl.initial_cooperation, tl.pushes, tl.holds, tl.switches)


#: Classes that hold a live resource (a rapier world, a socket, a thread) and cannot be copied
#: or pickled, with what to do instead.
UNPICKLABLE = {
    BeamScene: "it holds a live rapier physics world; build a new one from the same arguments "
    "(and pickle its .records)",
    SceneRobot: "it holds a live rapier physics world; build a new one from the same arguments",
    UdpRobot: "it names a robot behind a UDP socket; build a new one with the same port and host",
    SimRobot: "it runs a simulated robot in a thread bound to a socket; start another one",
    RealtimeLoop: "it owns a robot and a team for a run; build a new one from copies of them",
    AgentLoop: "it runs one agent's loop in a thread and holds its messages; build a new one from a "
    "copy of its agent",
}


def _refuse(obj: object) -> None:
    name = type(obj).__name__
    raise TypeError(f"cannot copy or pickle a {name}: {UNPICKLABLE[type(obj)]}")


copyreg.pickle(SceneRecords, _reduce_records)
copyreg.pickle(LoopResult, _reduce_records)
copyreg.pickle(Timeline, _reduce_timeline)
for _cls in UNPICKLABLE:
    copyreg.pickle(_cls, _refuse)
del _cls
