"""The certificates of a secure team: one certificate authority (CA) per team, one key and
certificate per agent, made by ``coopdmp agent --init-certs DIR --config team.json``.

The folder it writes::

    DIR/ca.pem            the team CA's certificate (public: every agent needs it)
    DIR/agent-<i>.pem     agent i's certificate, signed by the CA (public)
    DIR/agent-<i>.key     agent i's private key (PKCS#8 PEM, mode 0600: robot i alone needs it)
    DIR/team.json         the team file in the secure mode (config.secure_file): the same team,
                          tls/ endpoints, "security": {"certs": "."}

``coopdmp agent --id I --config DIR/team.json`` then starts agent I as before. Robot i needs
``team.json``, ``ca.pem`` and its own ``agent-<i>.pem`` and ``agent-<i>.key``, nothing else.

An agent's certificate names it twice over: its subject common name is ``agent-<i>``, which the
access control of :mod:`.security` matches (``cert_common_names``), and its subject alternative
names hold ``localhost``, ``127.0.0.1`` and the host of its endpoint, which a connecting peer
checks against the address it dialled (``verify_name_on_connect``). Both extended key usages
(server and client authentication) are set, since every agent both accepts and opens TLS links.

The CA's private key is not kept: it signs the team's certificates once and is dropped, so no
file in ``DIR`` can mint another agent. A new agent, an expired or a leaked key means a new
folder for the whole team (rerun the command with another ``DIR``). Existing files are never
replaced: the command refuses before writing anything.

Keys are ECDSA on P-256 (what rustls, Zenoh's TLS, verifies fastest), certificates valid for
``days`` (365 by default) from one minute before they were made (a little clock skew between
robots must not make a fresh certificate "not yet valid").
"""

from __future__ import annotations

import datetime as _dt
import ipaddress
import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

if TYPE_CHECKING:
    from coopdmp.distributed.config import TeamConfig

#: The CA certificate's file name in a certificate folder.
CA_FILE = "ca.pem"
#: The secure team file's name in a certificate folder.
TEAM_FILE = "team.json"


def common_name(i: int) -> str:
    """The common name of agent ``i``'s certificate (what the access control matches)."""
    return f"agent-{i}"


def agent_files(directory: str | Path, i: int) -> tuple[Path, Path, Path]:
    """Agent ``i``'s ``(CA certificate, certificate, private key)`` paths in ``directory``."""
    d = Path(directory)
    return d / CA_FILE, d / f"{common_name(i)}.pem", d / f"{common_name(i)}.key"


def endpoint_host(endpoint: str) -> str:
    """The host of a Zenoh endpoint: ``'tls/10.0.0.5:7447'`` -> ``'10.0.0.5'``, brackets of an
    IPv6 address and ``#...`` options removed."""
    address = endpoint.split("/", 1)[1].split("#", 1)[0]
    host = address.rsplit(":", 1)[0] if ":" in address else address
    return host[1:-1] if host.startswith("[") and host.endswith("]") else host


def init_certs(config: "TeamConfig", directory: str | Path, *, days: float = 365.0) -> list[Path]:
    """Writes a team CA, one key and certificate per agent of ``config`` and the secure team
    file into ``directory`` (the layout of the module docstring), creating the folder if needed.

    Parameters
    ----------
    config : TeamConfig
        The team: its agents' ids and endpoints (the host of each endpoint goes into that
        agent's certificate).
    directory : str or Path
        Where the files go.
    days : float, optional
        Validity of the certificates (days, default 365).

    Returns
    -------
    list of Path
        The files written: the CA certificate, each agent's certificate and key, the team file.

    Raises
    ------
    FileExistsError
        If any of the files exists already (nothing is written then).
    ValueError
        If ``days`` is not a positive finite number.
    coopdmp.ConfigError
        If an endpoint is neither ``tcp/`` nor ``tls/`` (:func:`.config.secure_file`).
    coopdmp.MissingExtraError
        Without the ``cryptography`` package (the ``distributed`` extra).
    """
    from coopdmp.distributed.config import secure_file

    if not (isinstance(days, (int, float)) and 0 < days < float("inf")):
        raise ValueError(f"days: expected a positive number, got {days!r}")
    d = Path(directory)
    targets = [d / CA_FILE] + [p for a in config.agents for p in agent_files(d, a.id)[1:]] + [d / TEAM_FILE]
    existing = [str(p) for p in targets if p.exists() or p.is_symlink()]
    if existing:
        raise FileExistsError(
            f"{existing[0]}: expected a new file, got an existing one ({len(existing)} of the "
            f"{len(targets)} files exist; init-certs never overwrites: remove them or pick another folder)"
        )
    if d.exists() and not d.is_dir():
        raise FileExistsError(f"{d}: expected a folder, got an existing file")
    team = json.dumps(secure_file(config, "."), indent=1).encode()
    x509, hashes, serialization, ec, NameOID, ExtendedKeyUsageOID = _crypto("coopdmp agent --init-certs")
    d.mkdir(parents=True, exist_ok=True)
    now = _dt.datetime.now(_dt.timezone.utc) - _dt.timedelta(minutes=1)
    until = now + _dt.timedelta(days=days)
    ca_key = ec.generate_private_key(ec.SECP256R1())
    ca_name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, f"coopdmp team CA ({config.key_prefix})")])
    ca_ski = x509.SubjectKeyIdentifier.from_public_key(ca_key.public_key())
    ca = (
        x509.CertificateBuilder()
        .subject_name(ca_name)
        .issuer_name(ca_name)
        .public_key(ca_key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now)
        .not_valid_after(until)
        .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
        .add_extension(x509.KeyUsage(digital_signature=False, content_commitment=False, key_encipherment=False,
                                     data_encipherment=False, key_agreement=False, key_cert_sign=True,
                                     crl_sign=True, encipher_only=False, decipher_only=False), critical=True)
        .add_extension(ca_ski, critical=False)
        .sign(ca_key, hashes.SHA256())
    )
    written = [_write(d / CA_FILE, ca.public_bytes(serialization.Encoding.PEM), 0o644)]
    for a in config.agents:
        key = ec.generate_private_key(ec.SECP256R1())
        cert = (
            x509.CertificateBuilder()
            .subject_name(x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, common_name(a.id))]))
            .issuer_name(ca_name)
            .public_key(key.public_key())
            .serial_number(x509.random_serial_number())
            .not_valid_before(now)
            .not_valid_after(until)
            .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
            .add_extension(x509.KeyUsage(digital_signature=True, content_commitment=False, key_encipherment=False,
                                         data_encipherment=False, key_agreement=False, key_cert_sign=False,
                                         crl_sign=False, encipher_only=False, decipher_only=False), critical=True)
            .add_extension(x509.ExtendedKeyUsage([ExtendedKeyUsageOID.SERVER_AUTH, ExtendedKeyUsageOID.CLIENT_AUTH]),
                           critical=False)
            .add_extension(x509.SubjectAlternativeName(_alt_names(x509, [endpoint_host(a.endpoint)])),
                           critical=False)
            .add_extension(x509.SubjectKeyIdentifier.from_public_key(key.public_key()), critical=False)
            .add_extension(x509.AuthorityKeyIdentifier.from_issuer_subject_key_identifier(ca_ski), critical=False)
            .sign(ca_key, hashes.SHA256())
        )
        _, cert_path, key_path = agent_files(d, a.id)
        written.append(_write(cert_path, cert.public_bytes(serialization.Encoding.PEM), 0o644))
        pem = key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                                serialization.NoEncryption())
        written.append(_write(key_path, pem, 0o600))
    written.append(_write(d / TEAM_FILE, team, 0o644))
    return written


def check_agent_files(directory: Path, i: int, where: str) -> tuple[Path, Path, Path]:
    """Agent ``i``'s files in ``directory``, checked before Zenoh reads them: they exist, the
    certificate's common name is ``agent-<i>`` and the CA signed it, so that a wrong file fails
    here with its name rather than as a refused TLS handshake.

    Parameters
    ----------
    directory : Path
        The certificate folder.
    i : int
        The agent.
    where : str
        The config field to name in an error.

    Returns
    -------
    tuple of Path
        ``(CA certificate, certificate, private key)``, as :func:`agent_files`.

    Raises
    ------
    coopdmp.ConfigError
        Naming ``where`` (the config field of the folder) and the file.
    """
    from coopdmp import ConfigError

    files = agent_files(directory, i)
    for p in files:
        if not p.is_file():
            raise ConfigError(f"{where}: expected agent {i}'s file {p} (coopdmp agent --init-certs makes it), "
                              "got no such file")
    try:
        x509, *_, NameOID, _ = _crypto("checking the certificates")
    except ImportError:
        return files  # Zenoh still checks the chain; only the early, named error is lost
    try:
        ca = x509.load_pem_x509_certificate(files[0].read_bytes())
        cert = x509.load_pem_x509_certificate(files[1].read_bytes())
    except ValueError as err:
        raise ConfigError(f"{where}: expected PEM certificates in {files[0].name} and {files[1].name}, "
                          f"got {err}") from None
    names = [n.value for n in cert.subject.get_attributes_for_oid(NameOID.COMMON_NAME)]
    if names != [common_name(i)]:
        raise ConfigError(f"{where}: expected {files[1]} to name {common_name(i)!r}, got {names}")
    try:
        cert.verify_directly_issued_by(ca)
    except Exception:
        raise ConfigError(f"{where}: expected {files[1]} signed by the CA of {files[0]}, got a "
                          "certificate of another CA") from None
    return files


def _alt_names(x509, hosts: Sequence[str]) -> list:
    names: list = []
    for host in ["localhost", "127.0.0.1", *hosts]:
        try:
            entry = x509.IPAddress(ipaddress.ip_address(host))
        except ValueError:
            entry = x509.DNSName(host)
        if entry not in names:
            names.append(entry)
    return names


def _write(path: Path, data: bytes, mode: int) -> Path:
    # O_EXCL: a file that appeared since the check above is not replaced either; the mode is set
    # explicitly since the umask may only have narrowed it.
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, mode)
    try:
        os.fchmod(fd, mode)
        os.write(fd, data)
    finally:
        os.close(fd)
    return path


def _crypto(needed_by: str):
    from coopdmp._extras import require

    require("cryptography", "distributed", needed_by)
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

    return x509, hashes, serialization, ec, NameOID, ExtendedKeyUsageOID
