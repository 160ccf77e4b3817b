"""Secure distributed agents (issue 20): TLS links with a certificate per agent, access control
per key, and the warning on plain links.

The team runs as in tests/test_distributed.py (its helpers start and reap the `coopdmp agent`
processes), from the team file that `coopdmp agent --init-certs` writes. The claims, each checked
against what the agents recorded:

- a secure team runs as a plain one: exit 0, at its goals, within the same lag bound of the
  single-process team, every coupling computed from states the neighbours really sent;
- a peer without a team certificate (plain TCP, TLS without a certificate, a certificate of
  another CA) opens no link, and the issue-20 flood it sends reaches no agent: no agent rejects
  a single message (on plain links the same flood is rejected by the thousands,
  tests/test_distributed.py), none is applied;
- a peer holding agent 1's valid certificate is heard on agent 1's key (its marker states reach
  the guard) and on no other (the same markers on agents 0's and 2's keys never arrive): the
  receivers' access control drops them;
- Zenoh really reads `enable_mtls` and `verify_name_on_connect` (switched off, the refused links
  open), and `init-certs` writes what it says, with 0600 keys, and never overwrites.

Each test with agents takes 5-8 s on two busy cores (load average 7); every wait is bounded.
"""

from __future__ import annotations

import datetime
import io
import json
import stat
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("zenoh")
pytest.importorskip("cryptography")

from test_distributed import (  # noqa: E402  (the agent helpers of the plain-link tests)
    DURATION,
    EXAMPLE,
    agents,  # noqa: F401  (the fixture)
    assert_coupling_used_the_neighbours_own_states,
    forged_states,
    free_port,
    lone_team,
    max_lag_steps,
    team_file,
    team_rollout,
)

from coopdmp import ConfigError  # noqa: E402
from coopdmp.cli import main  # noqa: E402
from coopdmp.distributed import (  # noqa: E402
    InsecureLinksWarning,
    collect,
    init_certs,
    load,
    load_record,
    parse,
    run_agent,
    wire,
    write,
)


def secure_team(tmp_path: Path, tag: str, **changes) -> Path:
    """The example team on fresh loopback ports, secured by init-certs: its team.json."""
    return init_certs(load(team_file(tmp_path, tag, **changes)), tmp_path / f"{tag}-certs")[-1]


def peer(config, as_agent: int, *, cert: bool = True, connect=None):
    """A Zenoh session built like agent `as_agent`'s own (its certificate, the team's CA), but
    listening nowhere, connecting to `connect` (default: every agent of `config`) and enforcing no
    access control: what a stranger or a thief of that agent's key would run."""
    import zenoh

    conf = config.zenoh_json(as_agent)
    conf["listen"]["endpoints"] = []
    conf["connect"]["endpoints"] = connect or [a.endpoint for a in config.agents]
    conf.pop("access_control", None)
    if not cert:  # a TLS client that trusts the team's CA but has no certificate to show
        tls = conf["transport"]["link"]["tls"]
        for k in ("listen_private_key", "listen_certificate", "connect_private_key", "connect_certificate"):
            tls.pop(k)
        tls["enable_mtls"] = False
    return zenoh.open(zenoh.Config.from_json5(json.dumps(conf)))


def plain_peer(config):
    """A plain-TCP Zenoh peer dialling the agents' host:port."""
    import zenoh

    conf = {"mode": "peer", "listen": {"endpoints": []},
            "connect": {"endpoints": ["tcp/" + a.endpoint.split("/", 1)[1] for a in config.agents],
                        "timeout_ms": -1, "exit_on_failure": False,
                        "retry": {"period_init_ms": 20, "period_max_ms": 200, "period_increase_factor": 1.5}},
            "scouting": {"delay": 0, "multicast": {"enabled": False}, "gossip": {"enabled": False}}}
    return zenoh.open(zenoh.Config.from_json5(json.dumps(conf)))


def peers(session) -> int:
    return len(list(session.info.peers_zid()))


def wait_for(predicate, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.02)
    return predicate()


def flood_while_running(run, send, sessions: dict, timeout: float) -> tuple[list[int], dict]:
    """Calls `send` every 5 ms while an agent runs; returns the exit statuses and the most links
    each of `sessions` had meanwhile."""
    end = time.monotonic() + timeout
    links = {name: 0 for name in sessions}
    while time.monotonic() < end and any(p.poll() is None for p in run.procs):
        send(time.time_ns())
        for name, s in sessions.items():
            links[name] = max(links[name], peers(s))
        time.sleep(0.005)
    return run.wait(timeout=5), links


def logs(run) -> list[str]:
    return [run.log(i) for i in range(len(run.procs))]


def test_a_secure_team_runs_to_completion_as_on_plain_links(tmp_path, agents):
    path = secure_team(tmp_path, "tls", staleness_limit=0.5)
    config = load(path)
    assert config.security.authenticated and all(a.endpoint.startswith("tls/") for a in config.agents)
    run = agents(tmp_path, path, "tls", start_at=time.time() + 1.0)
    assert run.wait(timeout=DURATION + 15) == [0, 0, 0], logs(run)
    assert not any("insecure_links" in text or "warning" in text for text in logs(run))
    r = collect(run.records)
    assert r.x.shape == (int(DURATION * 1000), 3, 2) and not r.held.any(), r.events
    np.testing.assert_allclose(r.x[-1], np.array([a.goal for a in config.agents]), atol=1e-3)
    # The bound the plain-link test holds its run to (test_three_agents_carry_the_formation...).
    team = team_rollout(config, len(r))
    v_max = np.linalg.norm(team.v, axis=2).max()
    lag = max_lag_steps(run.records) * config.dt
    dx = np.abs(r.x - team.x).max()
    assert dx <= v_max * lag + 1e-4, f"|x - x_team| = {dx} > v_max {v_max} * lag {lag}"
    assert_coupling_used_the_neighbours_own_states(config, run.records, team)
    assert all(load_record(p)["meta"]["rejected"] == {} for p in run.records)


def test_a_peer_without_a_team_certificate_opens_no_link_and_injects_nothing(tmp_path, agents):
    path = secure_team(tmp_path, "outsider", staleness_limit=0.5)
    config = load(path)
    # Another team's certificates (another CA), agent 1's among them, dialling this team.
    other = load(init_certs(load(team_file(tmp_path, "other")), tmp_path / "other-certs")[-1])
    strangers = {
        "plain tcp": plain_peer(config),
        "tls, no certificate": peer(config, 1, cert=False),
        "another CA": peer(other, 1, connect=[a.endpoint for a in config.agents]),
    }
    try:
        run = agents(tmp_path, path, "outsider")

        def send(now):
            for s in strangers.values():
                for key in (config.state_key(0), config.state_key(2)):
                    for buf in forged_states(config, now).values():
                        s.put(key, buf)
                    # A plausible state: agent 0's first message, as far as the guard can tell.
                    s.put(key, wire.pack(int(key.split("/")[-2]), 0, config.run_tag, 1, now, 0.5,
                                         [1.5, 0.3], [0.0, 0.0]))

        rcs, links = flood_while_running(run, send, strangers, DURATION + 15)
    finally:
        for s in strangers.values():
            s.close()
    assert rcs == [0, 0, 0], logs(run)
    assert links == {name: 0 for name in strangers}, links
    for p in run.records:
        assert load_record(p)["meta"]["rejected"] == {}, p.name
    r = collect(run.records)
    assert not r.held.any()
    assert_coupling_used_the_neighbours_own_states(config, run.records, team_rollout(config, len(r)))


def test_agent_1s_certificate_publishes_on_agent_1s_key_and_on_no_other(tmp_path, agents):
    path = secure_team(tmp_path, "insider", staleness_limit=0.5)
    config = load(path)
    thief = peer(config, 1)

    def marker(agent, x=(0.0, 0.0), v=(0.0, 0.0)):
        return wire.pack(agent, 0, config.run_tag, 1, time.time_ns(), 0.5, list(x), list(v))

    try:
        run = agents(tmp_path, path, "insider")

        def send(now):
            # On its own key: states the guard drops for position_bound (so that they cannot
            # disturb the run, yet are counted when they arrive).
            thief.put(config.state_key(1), marker(1, x=(1e300, 0.0)))
            # On the others' keys: velocity_bound markers, and plausible states, as agent 0 and 2.
            for j in (0, 2):
                thief.put(config.state_key(j), marker(j, v=(1e300, 0.0)))
                thief.put(config.state_key(j), marker(j, x=(1.5, 0.3)))
                thief.put(config.event_key(j), b'{"event": "forged"}')

        rcs, links = flood_while_running(run, send, {"thief": thief}, DURATION + 15)
    finally:
        thief.close()
    assert rcs == [0, 0, 0], logs(run)
    assert links == {"thief": 3}  # the certificate is valid: every agent accepted the link
    # Agents 0 and 2 listen on agent 1's key: the thief's own-key markers reached their guards.
    for i in (0, 2):
        rejected = load_record(run.records[i])["meta"]["rejected"]
        assert set(rejected) == {"position_bound"} and rejected["position_bound"] > 50, (i, rejected)
    # Agent 1 hears 0 and 2 only: nothing came through on their keys.
    assert load_record(run.records[1])["meta"]["rejected"] == {}
    r = collect(run.records)
    assert not r.held.any()
    assert_coupling_used_the_neighbours_own_states(config, run.records, team_rollout(config, len(r)))


def test_zenoh_reads_the_mutual_tls_and_name_check_settings(tmp_path):
    # Both settings, switched off, let through what the secure mode refuses: so the keys are not
    # silently ignored by the installed Zenoh.
    import zenoh

    path = secure_team(tmp_path, "keys")
    config = load(path)

    def listener(i, listen=None, **tls):
        conf = config.zenoh_json(i)
        conf["connect"]["endpoints"] = []
        if listen:
            conf["listen"]["endpoints"] = [listen]
        conf["transport"]["link"]["tls"].update(tls)
        return zenoh.open(zenoh.Config.from_json5(json.dumps(conf)))

    results = {}
    for mtls in (True, False):
        s = listener(0, enable_mtls=mtls)
        c = peer(config, 1, cert=False, connect=[config.agents[0].endpoint])
        results[f"no certificate, mtls {mtls}"] = wait_for(lambda: peers(c) > 0, 1.0)
        c.close()
        s.close()
    # Agent 0 listening on 127.0.0.2, an address its certificate does not name.
    wrong = f"tls/127.0.0.2:{free_port()}"
    s = listener(0, listen=wrong)
    for verify in (True, False):
        conf = config.zenoh_json(1)
        conf["listen"]["endpoints"] = []
        conf["connect"]["endpoints"] = [wrong]
        conf["transport"]["link"]["tls"]["verify_name_on_connect"] = verify
        c = zenoh.open(zenoh.Config.from_json5(json.dumps(conf)))
        results[f"wrong name, verify {verify}"] = wait_for(lambda: peers(c) > 0, 1.0)
        c.close()
    s.close()
    assert results == {"no certificate, mtls True": False, "no certificate, mtls False": True,
                       "wrong name, verify True": False, "wrong name, verify False": True}


def test_init_certs_writes_a_ca_and_a_certificate_and_private_key_per_agent(tmp_path, capsys):
    from cryptography import x509
    from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

    out = tmp_path / "certs"
    assert main(["agent", "--init-certs", str(out), "--config", str(EXAMPLE), "--days", "30"]) == 0
    assert f"--config {out / 'team.json'}" in capsys.readouterr().out
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(["ca.pem", "team.json"] + [f"agent-{i}.{e}" for i in range(3) for e in ("pem", "key")])
    for p in out.iterdir():
        assert stat.S_IMODE(p.stat().st_mode) == (0o600 if p.suffix == ".key" else 0o644), p.name
    ca = x509.load_pem_x509_certificate((out / "ca.pem").read_bytes())
    assert ca.extensions.get_extension_for_class(x509.BasicConstraints).value.ca
    for i in range(3):
        cert = x509.load_pem_x509_certificate((out / f"agent-{i}.pem").read_bytes())
        cert.verify_directly_issued_by(ca)
        assert cert.subject.get_attributes_for_oid(NameOID.COMMON_NAME)[0].value == f"agent-{i}"
        san = cert.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
        assert san.get_values_for_type(x509.DNSName) == ["localhost"]
        assert [str(a) for a in san.get_values_for_type(x509.IPAddress)] == ["127.0.0.1"]
        eku = cert.extensions.get_extension_for_class(x509.ExtendedKeyUsage).value
        assert set(eku) == {ExtendedKeyUsageOID.SERVER_AUTH, ExtendedKeyUsageOID.CLIENT_AUTH}
        assert cert.not_valid_after_utc - cert.not_valid_before_utc == datetime.timedelta(days=30)
    secure = load(out / "team.json")
    assert secure.security.certs == out.resolve()
    assert [a.endpoint for a in secure.agents] == [f"tls/127.0.0.1:{7451 + i}" for i in range(3)]
    assert secure.team_json == load(EXAMPLE).team_json  # the same team
    # A second time: refused, nothing touched.
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert main(["agent", "--init-certs", str(out), "--config", str(EXAMPLE)]) == 2
    err = capsys.readouterr().err
    assert f"{out / 'ca.pem'}: expected a new file, got an existing one (8 of the 8 files exist" in err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    # One leftover file is enough to refuse, and nothing else is written.
    partial = tmp_path / "partial"
    partial.mkdir()
    (partial / "agent-2.key").write_text("mine")
    with pytest.raises(FileExistsError, match=r"agent-2\.key: expected a new file, got an existing one \(1 of the 8"):
        init_certs(load(EXAMPLE), partial)
    assert [p.name for p in partial.iterdir()] == ["agent-2.key"]


def test_init_certs_names_the_endpoint_host_and_fails_clearly(tmp_path, capsys):
    from cryptography import x509

    cfg = json.loads(EXAMPLE.read_text())
    cfg["distributed"]["agents"][1]["endpoint"] = "tcp/robot-1.lab:7447"
    cfg["distributed"]["agents"][2]["endpoint"] = "tcp/[fd00::2]:7447"
    init_certs(parse(cfg), tmp_path / "c")
    san1 = x509.load_pem_x509_certificate((tmp_path / "c" / "agent-1.pem").read_bytes()).extensions
    assert san1.get_extension_for_class(x509.SubjectAlternativeName).value.get_values_for_type(
        x509.DNSName) == ["localhost", "robot-1.lab"]
    san2 = x509.load_pem_x509_certificate((tmp_path / "c" / "agent-2.pem").read_bytes()).extensions
    assert [str(a) for a in san2.get_extension_for_class(x509.SubjectAlternativeName).value.get_values_for_type(
        x509.IPAddress)] == ["127.0.0.1", "fd00::2"]
    cfg["distributed"]["agents"][0]["endpoint"] = "udp/127.0.0.1:7447"
    with pytest.raises(ConfigError, match=r"^distributed.agents\[0\].endpoint: expected a tcp/ or tls/ endpoint"):
        init_certs(parse(cfg), tmp_path / "udp")
    assert not (tmp_path / "udp").exists()
    with pytest.raises(ValueError, match="days: expected a positive number, got 0"):
        init_certs(load(EXAMPLE), tmp_path / "d", days=0)
    (tmp_path / "file").write_text("")
    assert main(["agent", "--init-certs", str(tmp_path / "file"), "--config", str(EXAMPLE)]) == 2
    assert "file: expected a folder, got an existing file" in capsys.readouterr().err
    assert main(["agent", "--config", str(EXAMPLE)]) == 2
    assert "--id: expected this agent's id in the team file, got nothing" in capsys.readouterr().err


def secure_dict(certs="certs") -> dict:
    cfg = json.loads(EXAMPLE.read_text())
    cfg["distributed"]["security"] = {"certs": certs}
    for a in cfg["distributed"]["agents"]:
        a["endpoint"] = a["endpoint"].replace("tcp/", "tls/")
    return cfg


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda c: c["distributed"].update(security="tls"),
         'distributed.security: expected {"certs": "<folder>"} (TLS with a certificate per agent) or "none" '
         "(plain links on a trusted bench), got 'tls'"),
        (lambda c: c["distributed"]["security"].update(certs=3), "distributed.security.certs: expected the "
         "certificate folder (a path relative to the team file), got 3"),
        (lambda c: c["distributed"]["security"].update(ca="x"),
         "distributed.security.ca: expected one of the keys ['certs', 'comment'], got 'ca'"),
        (lambda c: c["distributed"]["agents"][1].update(endpoint="tcp/127.0.0.1:7452"),
         "distributed.agents[1].endpoint: expected a 'tls/host:port' endpoint (distributed.security names "
         "certificates), got 'tcp/127.0.0.1:7452'"),
        (lambda c: c["distributed"].update(security="none"),
         "distributed.agents[0].endpoint: expected a plain endpoint such as 'tcp/127.0.0.1:7447' (a tls/ one "
         "needs distributed.security.certs), got 'tls/127.0.0.1:7451'"),
    ],
)
def test_security_config_errors_name_the_field(change, message):
    cfg = secure_dict()
    change(cfg)
    with pytest.raises(ConfigError) as err:
        parse(cfg)
    assert str(err.value) == message


def test_wrong_certificate_files_fail_before_the_session_opens(tmp_path, capsys):
    path = secure_team(tmp_path, "files")
    certs = path.parent
    config = load(path)
    config.zenoh_json(0)  # all present and right
    (certs / "agent-0.pem").write_bytes((certs / "agent-1.pem").read_bytes())
    with pytest.raises(ConfigError, match=r"^distributed.security.certs: expected .*agent-0.pem to name "
                                          r"'agent-0', got \['agent-1'\]"):
        config.zenoh_json(0)
    other = init_certs(load(team_file(tmp_path, "other")), tmp_path / "other")[-1].parent
    (certs / "agent-1.pem").write_bytes((other / "agent-1.pem").read_bytes())
    with pytest.raises(ConfigError, match="agent-1.pem signed by the CA of .*ca.pem, got a certificate of another CA"):
        config.zenoh_json(1)
    (certs / "agent-2.key").unlink()
    assert main(["agent", "--id", "2", "--config", str(path)]) == 2
    assert (f"distributed.security.certs: expected agent 2's file {certs / 'agent-2.key'} (coopdmp agent "
            "--init-certs makes it), got no such file") in capsys.readouterr().err


def test_plain_links_warn_once_unless_the_file_says_none(tmp_path):
    def lone(**kw):
        return parse(write(lone_team(), [f"tcp/127.0.0.1:{free_port()}"], **kw))

    log = io.StringIO()
    with pytest.warns(InsecureLinksWarning, match="plain TCP, unauthenticated and unencrypted") as caught:
        rec = run_agent(lone(), 0, duration=0.05, log=log)
    assert len(caught) == 1
    assert [e["event"] for e in rec.events].count("insecure_links") == 1
    assert '"event": "insecure_links"' in log.getvalue()
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", InsecureLinksWarning)
        rec = run_agent(lone(security="none"), 0, duration=0.05, log=None)
    assert "insecure_links" not in [e["event"] for e in rec.events]
    # From the command line: one plain line on stderr, --quiet or not.
    path = tmp_path / "lone.json"
    path.write_text(json.dumps(write(lone_team(), [f"tcp/127.0.0.1:{free_port()}"], duration=0.05)))
    out = subprocess.run([sys.executable, "-m", "coopdmp", "agent", "--id", "0", "--config", str(path), "--quiet"],
                         capture_output=True, text=True, timeout=30)
    warned = [line for line in out.stderr.splitlines() if line.startswith("coopdmp agent: warning: agent 0: the links")]
    assert len(warned) == 1 and "--init-certs" in warned[0], out.stderr
