"""Saving and loading learned DMPs, formations and team configurations.

The files are the versioned JSON of the Rust core (``coopdmp._core.to_json``): this module only
reads and writes them. See the Rust docs of ``coopdmp::io`` for the schema; every file starts
with ``{"format": "coopdmp", "kind": ..., "version": 1}``. No pickle: a file from another
version, a truncated or edited one raises :class:`coopdmp.ConfigError` naming the JSON path of
the field (``"forcing.models[0].fields[3].m"``), and nothing is half loaded.
"""

from __future__ import annotations

import os
from typing import Union

from coopdmp._core import (
    ConfigError,
    CooperativeTeam,
    DiscreteDMP,
    Formation,
    PeriodicDMP,
    from_json,
    to_json,
)

from coopdmp.bags import BagDemo, demos_from_bag  # demonstrations from ROS bags (extra 'ros')

Saveable = Union[DiscreteDMP, PeriodicDMP, Formation, CooperativeTeam]

__all__ = ["BagDemo", "demos_from_bag", "load", "save"]


def save(obj: Saveable, path: str | os.PathLike[str]) -> None:
    """Write ``obj`` (a DMP, a formation or a team's configuration) to ``path`` as JSON.

    The text is written to a temporary file next to ``path`` and renamed over it, so an
    interrupted save never leaves a truncated file behind.
    """
    text = to_json(obj)
    path = os.fspath(path)
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def load(path: str | os.PathLike[str]) -> Saveable:
    """Read an object saved by :func:`save`; its ``kind`` picks the class.

    Raises
    ------
    ConfigError
        Another version, a malformed or truncated file (the message names the JSON path).
    OSError
        The file cannot be read.
    """
    with open(os.fspath(path), "rb") as f:
        data = f.read()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        # A binary or mis-encoded file is a malformed document, like a truncated one.
        raise ConfigError(
            f"(document): expected UTF-8 text, got an undecodable byte at offset {e.start}"
        ) from None
    return from_json(text)
