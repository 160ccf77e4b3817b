"""Distributed cooperative DMPs: each robot's controller in its own process, neighbours over Zenoh.

The paper (Section I) calls its architecture distributed: no central coordinator, each
manipulator's local controller talks only to its neighbours. Here each agent is one process
running a :class:`coopdmp.LocalAgent` (its share of eqs 15-17, computed in Rust) in a fixed-rate
loop, publishing its timestamped state and subscribing to its neighbours' (:mod:`.wire` gives the
message layout). One JSON file (:mod:`.config`: the core's team file plus a ``distributed`` section)
describes the whole team and is shared by every agent; ``coopdmp agent --id I --config team.json`` starts one (its exit status says how the run ended,
see :mod:`.runner`); received messages pass :mod:`.guard` first. :func:`collect` merges the agents'
records into the ``(T, N, n)`` arrays of a team rollout. :mod:`.security` makes the links TLS
with a certificate per agent (:func:`init_certs` writes them) and lets each agent publish only on
its own keys.

Zenoh and cryptography come with the ``distributed`` extra (``pip install 'coopdmp[distributed]'``);
only :func:`run_agent` needs Zenoh and :func:`init_certs` cryptography, the configuration and the
records need neither.
"""

from coopdmp.distributed.certs import init_certs
from coopdmp.distributed.collect import DistributedRollout, collect, load_record
from coopdmp.distributed.config import AgentConfig, Inject, TeamConfig, load, parse, secure_file, write
from coopdmp.distributed.guard import REASONS, Guard
from coopdmp.distributed.runner import EXIT_STATUS, AgentRecord, AgentRunner, StartTimeout, run_agent
from coopdmp.distributed.security import InsecureLinksWarning, Security

__all__ = [
    "AgentConfig",
    "AgentRecord",
    "AgentRunner",
    "DistributedRollout",
    "EXIT_STATUS",
    "Guard",
    "Inject",
    "InsecureLinksWarning",
    "REASONS",
    "Security",
    "StartTimeout",
    "TeamConfig",
    "collect",
    "init_certs",
    "load",
    "load_record",
    "parse",
    "run_agent",
    "secure_file",
    "write",
]
