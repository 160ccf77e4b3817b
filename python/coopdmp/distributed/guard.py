"""What an agent accepts from the network: every received state message is checked here before
the loop may use it.

A message that fails a check is dropped, never applied and never fatal: :meth:`Guard.check`
returns the reason, the runner counts it per reason and logs it (at most once a second per
reason, event ``"rejected"``). The checks, in order, and their reasons:

=================  ==========================================================================
reason             the message is dropped when
=================  ==========================================================================
``malformed``      it is not a version-2 state message (:func:`.wire.unpack`: size, magic,
                   version, a length that does not match its ``n``)
``dims``           its ``n`` is not the team's DoFs (``n = 0`` included)
``forged_id``      its ``agent`` field is not the id in the key it came on
``run``            its run tag is not this run's (a replay from an earlier run, another team
                   on the same prefix)
``flags``          it sets a flag bit that does not exist
``nonfinite``      a position, velocity or DMP time is NaN or infinite, or the time negative
``position_bound`` a position is beyond ``workspace_bound`` (m) in some DoF
``velocity_bound`` a velocity is beyond ``velocity_bound`` (m/s) in some DoF
``future``         its send time is more than ``clock_tolerance`` ahead of the local clock
``too_old``        its send time is more than ``staleness_limit`` behind the local clock
``time_backwards`` its send time is before the last accepted message's from that neighbour
``seq_backwards``  its sequence number is below the last accepted one's
``seq_jump``       its sequence number runs ahead of what the elapsed time allows: the first
                   accepted message must have ``seq <= SEQ_SLACK`` (a neighbour cannot start
                   before this agent is READY, which needs that first message, so it arrives
                   while the neighbour waits at 0), a later one at most ``SEQ_SLACK`` beyond
                   ``last seq + (its send time - the last one's) / dt``
=================  ==========================================================================

``SEQ_SLACK`` is the runner's longest catch-up burst (``REANCHOR_PERIODS``) plus two boundary
steps: a sender behind its schedule runs that many steps back to back, never more.

The checks are implemented once, in Rust (``rust/src/distributed/guard.rs``): :class:`Guard`
calls them, and the agent's Rust loop runs them on every message its Zenoh callbacks hand over.

What this does not do: authenticate. On plain links any process that can publish on the key and
knows the run id can send plausible states; the secure mode (:mod:`.security`: TLS with a
certificate per agent, access control per key) keeps strangers off the links and every agent off
the others' keys, and these checks still apply to what passes.
"""

from __future__ import annotations

from coopdmp._core import GUARD_REASONS, REANCHOR_PERIODS, SEQ_SLACK, StateGuard
from coopdmp.distributed import wire

__all__ = ["Guard", "REANCHOR_PERIODS", "REASONS", "SEQ_SLACK"]

#: Every reason a message is dropped for, in the order of the checks.
REASONS: tuple[str, ...] = GUARD_REASONS


class Guard:
    """The checks of the module docstring for the messages of one agent's neighbours.

    Parameters
    ----------
    neighbours : list of int
        The neighbours' ids, in slot order (slot ``s`` listens on neighbour ``neighbours[s]``'s key).
    n_dims : int
        The team's DoFs.
    run_tag : int
        This run's tag (``TeamConfig.run_tag``).
    dt : float
        Control period (s).
    staleness_limit, clock_tolerance : float
        s, as in the team file.
    workspace_bound, velocity_bound : float
        m and m/s, as in the team file.

    Not thread-safe: call :meth:`check` from one thread (Zenoh's callbacks hold the runner's lock).
    """

    def __init__(self, neighbours, n_dims: int, run_tag: int, dt: float, staleness_limit: float,
                 clock_tolerance: float, workspace_bound: float, velocity_bound: float):
        self.neighbours = list(neighbours)
        self.n = n_dims
        self._core = StateGuard(self.neighbours, n_dims, run_tag, dt, staleness_limit, clock_tolerance,
                                workspace_bound, velocity_bound)

    def check(self, slot: int, buf: bytes, now_ns: int) -> tuple[wire.State | None, str | None]:
        """Decodes and checks one message that came on neighbour ``slot``'s key at ``now_ns``
        (local ``time.time_ns()``).

        Parameters
        ----------
        slot : int
            The neighbour slot whose key it came on (a slot that is no neighbour's: ``forged_id``).
        buf : bytes
            The message.
        now_ns : int
            Local ``time.time_ns()`` at its arrival.

        Returns
        -------
        (State, None) if accepted (it then becomes the slot's reference for the sequence and
        time checks), (None, reason) if not.
        """
        got = self._core.check(slot, bytes(buf), now_ns)
        if isinstance(got, str):
            return None, got
        return wire.State(*got), None
