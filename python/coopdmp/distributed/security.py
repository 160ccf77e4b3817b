"""Who may talk to an agent: TLS links with a certificate per agent, and access control per key.

The ``security`` field of the ``distributed`` section picks one of three modes:

``{"certs": DIR}``
    Secure. ``DIR`` (relative to the team file's folder) holds the team CA and the agents' keys
    and certificates (:mod:`.certs`, ``coopdmp agent --init-certs``). Every endpoint is
    ``tls/host:port`` and only TLS links are opened or accepted. Each agent's Zenoh session
    presents its own certificate, both when it listens and when it connects, trusts the team CA
    alone, and requires the peer's certificate too (mutual TLS): a process without a certificate
    signed by the team CA cannot open a link, so it can neither send nor receive. A connecting
    agent checks that the certificate of the peer it dialled names the endpoint's host.
    On top of that, each session enforces the access control below, so that even a valid team
    certificate only lets its holder publish as the agent it names.
``"none"``
    Plain links (``tcp/``), for a trusted bench: the file says so, and nothing is printed.
absent
    Plain links as well, but every agent warns once that they are unauthenticated and
    unencrypted: an :class:`InsecureLinksWarning` (stderr) and the event ``"insecure_links"``.

The access control of agent ``i``'s session (Zenoh's ``access_control``; subjects are matched by
the common name of the peer's certificate, ``agent-<j>``; key ``S(j)`` is agent j's state key
``<key_prefix>/run/<run_id>/agent/<j>/state``, ``E(j)`` its event key):

=======================  ===========  =======================================  ====================
rule                     direction    what, on which keys                      for peers
=======================  ===========  =======================================  ====================
``publish-own``          egress       ``put`` on ``S(i)``, ``E(i)``            every team agent
``from-agent-<j>``       ingress      ``put`` on ``S(j)``, ``E(j)``            ``agent-<j>`` only,
                                                                               j a neighbour of i
``subscriptions``        both         ``declare_subscriber`` on ``S(*)``,      every team agent
                                      ``E(*)`` of this run
(default)                both         everything else: denied
=======================  ===========  =======================================  ====================

So a peer holding agent j's valid certificate that publishes on agent k's key (k != j) is
dropped by every receiver's ingress rule before the message reaches :mod:`.guard`; agent i's
own session will not send on another agent's key (egress) either; queries, deletes and liveliness
are refused; another run's keys are neither subscribed to nor accepted. The guard still checks
every message that passes (a compromised agent can send nonsense on its own key).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from coopdmp.distributed.certs import check_agent_files, common_name

if TYPE_CHECKING:
    from coopdmp.distributed.config import TeamConfig


class InsecureLinksWarning(UserWarning):
    """The agents talk over plain links: anyone who reaches the endpoints can read and inject
    (set ``distributed.security``: certificates, or ``"none"`` for a trusted bench)."""


@dataclass(frozen=True)
class Security:
    """The ``security`` field of a team file, validated.

    Attributes
    ----------
    mode : str
        ``"tls"`` (certificates in :attr:`certs`), ``"none"`` (plain links on a trusted bench,
        said so in the file) or ``"unset"`` (plain links, with a warning).
    certs : Path or None
        The certificate folder (absolute), for ``"tls"``.
    """

    mode: str = "unset"
    certs: Path | None = None

    @property
    def authenticated(self) -> bool:
        """Whether the links are TLS with certificates (mode ``"tls"``)."""
        return self.mode == "tls"


def warning_text(agent_id: int) -> str:
    """The one-time warning of an agent on plain links."""
    return (f"agent {agent_id}: the links to the neighbours are plain TCP, unauthenticated and "
            "unencrypted: anyone who reaches the endpoints can read and inject states. Make "
            "certificates with `coopdmp agent --init-certs DIR --config FILE`, or set "
            "\"security\": \"none\" in the distributed section for a trusted bench")


def session_json(config: "TeamConfig", i: int) -> dict:
    """The TLS and access-control part of agent ``i``'s Zenoh configuration (empty unless the
    mode is ``"tls"``).

    Parameters
    ----------
    config : TeamConfig
        The team file.
    i : int
        The agent.

    Returns
    -------
    dict
        ``transport.link`` (TLS only, this agent's certificate and key, the team CA, mutual TLS,
        name checks) and ``access_control``, to merge into the session configuration.

    Raises
    ------
    coopdmp.ConfigError
        If agent ``i``'s certificate files are missing, name another agent or come from
        another CA (:func:`.certs.check_agent_files`).
    """
    sec = config.security
    if not sec.authenticated or sec.certs is None:
        return {}
    ca, cert, key = check_agent_files(sec.certs, i, "distributed.security.certs")
    tls = {
        "root_ca_certificate": str(ca),
        "listen_private_key": str(key),
        "listen_certificate": str(cert),
        "connect_private_key": str(key),
        "connect_certificate": str(cert),
        "enable_mtls": True,
        "verify_name_on_connect": True,
    }
    return {
        "transport": {"link": {"protocols": ["tls"], "tls": tls}},
        "access_control": access_control(config, i),
    }


def access_control(config: "TeamConfig", i: int) -> dict:
    """Zenoh's ``access_control`` section for agent ``i``: the rules of the module docstring.

    Parameters
    ----------
    config : TeamConfig
        The team file (its keys, run id and formation).
    i : int
        The agent whose session enforces the rules.

    Returns
    -------
    dict
        ``enabled``, ``default_permission`` (deny), ``rules``, ``subjects``, ``policies``.
    """
    everyone = [common_name(a.id) for a in config.agents]
    run = f"{config.key_prefix}/run/{config.run_id}/agent"
    rules = [
        {"id": "publish-own", "permission": "allow", "flows": ["egress"], "messages": ["put"],
         "key_exprs": [config.state_key(i), config.event_key(i)]},
        {"id": "subscriptions", "permission": "allow", "flows": ["ingress", "egress"],
         "messages": ["declare_subscriber"], "key_exprs": [f"{run}/*/state", f"{run}/*/event"]},
    ]
    policies = [{"id": "team", "rules": ["publish-own", "subscriptions"], "subjects": everyone}]
    for j in config.neighbours(i):
        rule = f"from-{common_name(j)}"
        rules.append({"id": rule, "permission": "allow", "flows": ["ingress"], "messages": ["put"],
                      "key_exprs": [config.state_key(j), config.event_key(j)]})
        policies.append({"id": rule, "rules": [rule], "subjects": [common_name(j)]})
    return {
        "enabled": True,
        "default_permission": "deny",
        "rules": rules,
        "subjects": [{"id": name, "cert_common_names": [name]} for name in everyone],
        "policies": policies,
    }
