"""The state message an agent publishes every control period, and its binary layout.

One message per period on the key ``<key_prefix>/run/<run_id>/agent/<id>/state``, little-endian,
packed in Rust, ``40 + 16 n`` bytes for ``n`` DoFs (72 bytes in the plane)::

    offset  size  type     field
    0       2     bytes    magic b"CD"
    2       1     u8       version (2)
    3       1     u8       flags: 1 HELD, 2 FINISHED (movement complete), 4 WAITING (not started
                           yet), 8 READY (heard from every neighbour), 16 STOPPED (left the run
                           short of its end: signal, abort, error, ended held or off its goal)
    4       2     u16      agent id (must equal the id in the key)
    6       2     u16      n, the DoFs
    8       8     u64      run tag: the first 8 bytes of BLAKE2b(run_id) (``TeamConfig.run_tag``)
    16      8     u64      sequence number: the steps taken so far (0 while waiting)
    24      8     i64      send time, ns since the Unix epoch (CLOCK_REALTIME of the sender)
    32      8     f64      the agent's DMP time (s)
    40      8 n   f64[n]   position (m): the DMP state, or the measured position in the measured mode
    40+8n   8 n   f64[n]   commanded velocity (m/s)

Version 1 (no run tag, 32-byte header, key without ``run/<run_id>``) is no longer read. What a
receiver accepts beyond the layout (dimension, sender, run, bounds, sequence, time stamp) is
:mod:`.guard`'s. The layout is implemented once, in Rust (``rust/src/distributed/wire.rs``):
:func:`pack` and :func:`unpack` call it, and so does the agent's Rust loop.

The age of a message is the receiver's wall clock minus the send time: exact between processes
of one machine, and as good as the clock synchronisation (PTP, NTP) between machines.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coopdmp._core import pack_state, unpack_state

MAGIC = b"CD"
VERSION = 2

HELD = 1
FINISHED = 2
WAITING = 4
READY = 8
STOPPED = 16
#: Every flag bit a sender may set.
ALL_FLAGS = HELD | FINISHED | WAITING | READY | STOPPED

HEADER_SIZE = 40


@dataclass(frozen=True)
class State:
    """A decoded state message (see the module docstring for the fields)."""

    agent: int
    flags: int
    run: int
    seq: int
    t_send_ns: int
    t_agent: float
    position: np.ndarray
    velocity: np.ndarray


def pack(agent: int, flags: int, run: int, seq: int, t_send_ns: int, t_agent: float, position, velocity) -> bytes:
    """Encodes one state message.

    Parameters
    ----------
    agent : int
        Sender id.
    flags : int
        Bitwise OR of :data:`HELD`, :data:`FINISHED`, :data:`WAITING`, :data:`READY`,
        :data:`STOPPED`.
    run : int
        The run tag (``TeamConfig.run_tag``).
    seq : int
        Steps taken so far.
    t_send_ns : int
        Send time, ns since the Unix epoch (``time.time_ns()``).
    t_agent : float
        The sender's DMP time (s).
    position, velocity : sequence of float
        ``n`` values each (m, m/s).

    Returns
    -------
    bytes
        ``40 + 16 n`` bytes.

    Raises
    ------
    coopdmp.InvalidArgumentError
        If position and velocity differ in length.
    OverflowError
        If an integer field is out of its range (``agent`` u16, ``flags`` u8, ``run`` and
        ``seq`` u64, ``t_send_ns`` i64).
    """
    return bytes(pack_state(agent, flags, run, seq, t_send_ns, t_agent, position, velocity))


def unpack(buf: bytes) -> State:
    """Decodes one state message.

    Raises
    ------
    ValueError
        (:class:`coopdmp.InvalidArgumentError`) if ``buf`` is not a version-2 coopdmp state
        message (its size, magic or version).
    """
    return State(*unpack_state(bytes(buf)))
