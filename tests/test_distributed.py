"""Distributed agents: three `coopdmp agent` processes on loopback Zenoh against the single-process
team, a killed agent, and injected delay and loss; and the attacks and failures of issue 20 (forged
ids, an earlier run's replayed FINISHED and READY, future stamps, malformed states, a garbage flood,
a SIGINT'd, a kill -9'd neighbour, an exception in the loop), each checked for: nobody crashed,
nothing forged applied (couplings recomputed from the neighbours' own records), every record
written (a killed agent's partial one), exit statuses as documented (runner.EXIT_STATUS).

Every process and Zenoh session starts and stops inside a test; every wait has a timeout and a
`finally` kills whatever is left, so a failure cannot hang CI. The whole file takes about 32 s on
two busy cores (the issue-20 tests about 10 s of it).

The bound for "matches the team": agent i at step k uses its neighbours' newest states, which are
``lag = k - seq`` steps old (message delay plus start skew, both in the records). An agent then
follows where its neighbours were ``lag`` ago, so its desired position differs from the team's by
at most about ``v_max * max_lag * dt`` (v_max: the team's peak speed), which the tests check; in
lockstep (lag 0) the two are bit for bit equal (tests/agent.rs).
"""

from __future__ import annotations

import json
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("zenoh")

from coopdmp import ConfigError, CooperativeTeam, DiscreteDMP, Formation, PeriodicDMP  # noqa: E402
from coopdmp.distributed import EXIT_STATUS, collect, load, load_record, parse, wire, write  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "distributed_team.json"
DURATION = 2.0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def team_file(tmp_path: Path, tag: str, **changes) -> Path:
    """The example team on fresh loopback ports, with top-level `changes` and per-agent
    `inject` given as {id: {...}}."""
    cfg = json.loads(EXAMPLE.read_text())
    sec = cfg["distributed"]
    sec["duration"] = DURATION
    sec["zenoh"] = {"key_prefix": f"coopdmp/test/{tag}"}
    inject = changes.pop("inject", {})
    sec.update(changes)
    for a in sec["agents"]:
        a["endpoint"] = f"tcp/127.0.0.1:{free_port()}"
        if a["id"] in inject:
            a["inject"] = inject[a["id"]]
    path = tmp_path / f"{tag}.json"
    path.write_text(json.dumps(cfg))
    return path


class Agents:
    """Three agent processes; always reaped."""

    def __init__(self, tmp_path: Path, config: Path, tag: str, start_at: float | None = None, ids=(0, 1, 2),
                 loop: str = "rust"):
        self.records = [tmp_path / f"{tag}{i}.npz" for i in ids]
        self.logs = [tmp_path / f"{tag}{i}.log" for i in ids]
        self.procs = []
        for i in ids:
            cmd = [sys.executable, "-m", "coopdmp", "agent", "--id", str(i), "--config", str(config),
                   "--record", str(self.records[i]), "--loop", loop]
            if start_at is not None:
                cmd += ["--start-at", repr(start_at)]
            with open(self.logs[i], "w") as log:
                self.procs.append(subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT))

    def wait(self, timeout: float) -> list[int]:
        end = time.monotonic() + timeout
        return [p.wait(timeout=max(0.1, end - time.monotonic())) for p in self.procs]

    def kill_all(self) -> None:
        for p in self.procs:
            if p.poll() is None:
                p.kill()
                p.wait(timeout=5)

    def log(self, i: int) -> str:
        return self.logs[i].read_text()

    def started(self, timeout: float) -> float:
        """Waits until every agent has logged its "start" event; returns the latest start's wall
        time (s)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            walls = []
            for i in range(3):
                for line in self.log(i).splitlines():
                    if line.startswith("{") and json.loads(line)["event"] == "start":
                        walls.append(json.loads(line)["wall"])
            if len(walls) == 3:
                return max(walls)
            time.sleep(0.005)
        raise AssertionError(f"not all agents started within {timeout} s: {[self.log(i) for i in range(3)]}")


@pytest.fixture
def agents():
    started: list[Agents] = []

    def start(*args, **kwargs) -> Agents:
        a = Agents(*args, **kwargs)
        started.append(a)
        return a

    yield start
    for a in started:
        a.kill_all()


def max_lag_steps(records) -> int:
    worst = 0
    for path in records:
        r = load_record(path)
        k = np.arange(len(r["t"]))[:, None]
        worst = max(worst, int(np.abs(k - r["seq"]).max()))
    return worst


def assert_fresh_unless_finished(records, limit: float) -> None:
    """Every neighbour state an agent used was younger than the staleness limit, except a
    neighbour's last state once it has finished (the runner's rule: a finished neighbour never
    goes stale; an agent running late keeps using it)."""
    for path in records:
        r = load_record(path)
        rows = len(r["t"])
        old = r["ages"] >= limit
        # The neighbour's last state is the one sent with seq >= rows - 1 (all agents run the same
        # number of steps).
        assert (r["seq"][old] >= rows - 1).all(), (path.name, r["ages"][old].max())


def assert_coupling_used_the_neighbours_own_states(config, records, team) -> None:
    """Exactly: each agent's recorded coupling is eq (10) at its own position and its neighbours'
    positions of the sequence numbers it used (each record row k is the state sent as seq k),
    taken from the neighbours' own records. Any state applied that a neighbour did not send
    (forged, replayed, corrupted) breaks the equality."""
    recs = [load_record(p) for p in records]
    rows = min(len(r["t"]) for r in recs)
    formation = formation_of(config)
    checked = 0
    for i, rec in enumerate(recs):
        nbs = config.neighbours(i)
        for k in range(rows):
            seqs = rec["seq"][k]
            if (seqs < 0).any() or (seqs >= rows).any():
                continue
            x = team.x[k].copy()
            x[i] = rec["x"][k]
            for j, s in zip(nbs, seqs):
                x[j] = recs[j]["x"][int(s)]
            np.testing.assert_array_equal(formation.coupling(x)[i], rec["coupling"][k])
            checked += 1
    assert checked >= 0.5 * 3 * rows, checked  # rows before the first message are skipped


def formation_of(config):
    return config.formation()


def team_rollout(config, rows: int):
    return config.team().rollout(dt=config.dt, n_steps=rows - 1)


@pytest.mark.parametrize("loop", ["rust", "python"])
def test_three_agents_carry_the_formation_to_their_goals_and_match_the_team(tmp_path, agents, loop):
    # A generous staleness limit: this test is about matching the team, and a loaded CI machine
    # must not turn a scheduling hiccup into a hold (holding is tested below). Both loops (the
    # Rust one, the default, and the Python one it is measured against) must.
    path = team_file(tmp_path, "move", staleness_limit=0.5)
    run = agents(tmp_path, path, "move", start_at=time.time() + 1.0, loop=loop)
    assert run.wait(timeout=DURATION + 15) == [0, 0, 0], [run.log(i) for i in range(3)]
    config = load(path)
    r = collect(run.records)
    assert r.x.shape == (int(DURATION * 1000), 3, 2)
    assert not r.held.any(), r.events
    goals = np.array([a.goal for a in config.agents])
    np.testing.assert_allclose(r.x[-1], goals, atol=1e-3)
    team = team_rollout(config, len(r))
    v_max = np.linalg.norm(team.v, axis=2).max()
    lag = max_lag_steps(run.records) * config.dt
    dx = np.abs(r.x - team.x).max()
    assert dx <= v_max * lag + 1e-4, f"|x - x_team| = {dx} > v_max {v_max} * lag {lag}"
    # The record has the team rollout's layout, coupling included.
    for name in ("x", "v", "a", "phase", "coupling"):
        assert getattr(r, name).shape == getattr(team, name)[: len(r)].shape, name
    assert_coupling_used_the_neighbours_own_states(config, run.records, team)
    # Against the team: the coupling c(x) of eq (10) is Lipschitz in the positions with the row-sum norm of its
    # Jacobian: each agent's own position is off the team's by at most dx, and a neighbour's state
    # as received is off by dx plus what the team moves in `lag`, so |c - c_team| <= |J| (dx +
    # v_max lag). |J| is taken as the largest over the team's path, with a quarter for the
    # segments between the sampled rows.
    jac = max(np.abs(formation_of(config).jacobian(xk)).sum(axis=1).max() for xk in team.x[::20])
    dc = np.abs(r.coupling - team.coupling[: len(r)]).max()
    bound = 1.25 * jac * (dx + v_max * lag) + 1e-4
    assert dc <= bound, f"|c - c_team| = {dc} > |J| {jac} (dx {dx} + v_max {v_max} * lag {lag})"
    assert_fresh_unless_finished(run.records, config.staleness_limit)
    assert all(load_record(p)["meta"]["loop"] == loop for p in run.records)


def test_a_killed_agent_makes_its_neighbours_hold_within_the_staleness_limit(tmp_path, agents):
    limit = 0.025
    path = team_file(tmp_path, "kill", staleness_limit=limit, record_flush=0.1)
    start_at = time.time() + 1.0
    run = agents(tmp_path, path, "kill", start_at=start_at)
    # Mid-movement: 0.3 s after the last agent started (a loaded machine may start a process
    # after start_at), the agents move at about 1 m/s.
    started = run.started(timeout=15)
    time.sleep(max(0.0, started + 0.3 - time.time()))
    run.procs[2].send_signal(signal.SIGKILL)
    t_kill = time.time()
    rcs = run.wait(timeout=DURATION + 15)
    # The survivors hold, then abort after abort_after (1 s by default, well within the run).
    assert rcs[:2] == [EXIT_STATUS["aborted"]] * 2 and rcs[2] == -signal.SIGKILL, [run.log(i) for i in range(3)]
    config = load(path)
    dt = config.dt
    # kill -9 loses at most the last record_flush (0.1 s) of the killed agent's record, in wall
    # time (rows are steps, and a late loop runs fewer steps than the time elapsed), plus 0.15 s
    # for the flush thread's own lateness on a loaded machine.
    assert not run.records[2].exists()
    killed = load_record(run.records[2])
    assert killed["meta"]["partial"] and killed["meta"]["outcome"] == "running"
    assert killed["wall"][-1] >= t_kill - 0.1 - 0.15, (t_kill - killed["wall"][-1], len(killed["t"]))
    longest = max(len(load_record(p)["t"]) for p in run.records)
    assert collect(run.records, pad=True).x.shape == (longest, 3, 2)
    v_max = np.linalg.norm(team_rollout(config, int(DURATION * 1000)).v, axis=2).max()
    for i in (0, 1):
        rec = load_record(run.records[i])
        holds = [e for e in rec["events"] if e["event"] == "hold"]
        assert holds and holds[-1]["stale"][0]["neighbour"] == 2, rec["events"]
        t_hold = holds[-1]["wall"]
        # Wall-clock reaction: the limit plus however late the OS ran the loop (loose on purpose).
        assert t_hold - t_kill <= limit + 0.1, f"agent {i} held {t_hold - t_kill} s after the kill"
        k_kill = int(np.searchsorted(rec["wall"], t_kill))
        k_hold = int(np.searchsorted(rec["wall"], t_hold))
        # In steps, which is what moves the robot: the limit's steps plus the longest catch-up
        # burst of a late loop (half the limit, runner's module docs) plus the two boundary steps.
        assert k_hold - k_kill <= round(1.5 * limit / dt) + 2, (k_kill, k_hold)
        x = rec["x"]
        moved = np.linalg.norm(x[k_kill:] - x[k_kill], axis=1).max()
        # The stated distance: the team's peak speed (20 % allowance for the distributed run) for
        # those steps.
        assert moved <= 1.2 * v_max * (1.5 * limit + 2 * dt), f"agent {i} moved {moved} m after the kill"
        aborts = [e for e in rec["events"] if e["event"] == "abort"]
        # (the other survivor, which aborted a moment before, may be STOPPED by then too)
        assert aborts and 2 in aborts[0]["stale"] and rec["meta"]["outcome"] == "aborted", rec["events"]
        # Held means held: not a single bit of motion until the end.
        assert rec["held"][k_hold + 1 :].all()
        assert np.array_equal(x[k_hold + 1 :], np.broadcast_to(x[k_hold + 1], x[k_hold + 1 :].shape))


def test_injected_delay_and_loss_slow_the_agents_down_but_they_still_arrive(tmp_path, agents):
    # 10 ms of added delay and 30 % of the messages lost, on every link; started without a common
    # clock (each agent starts when its neighbours are ready).
    inject = {i: {"delay": 0.010, "drop": 0.3, "seed": i} for i in range(3)}
    path = team_file(tmp_path, "lossy", inject=inject, staleness_limit=0.2)
    run = agents(tmp_path, path, "lossy")
    assert run.wait(timeout=DURATION + 15) == [0, 0, 0], [run.log(i) for i in range(3)]
    config = load(path)
    r = collect(run.records)
    assert not r.held.any(), r.events
    ages = r.ages[np.isfinite(r.ages)]
    assert ages.min() >= 0.010
    assert_fresh_unless_finished(run.records, config.staleness_limit)
    goals = np.array([a.goal for a in config.agents])
    np.testing.assert_allclose(r.x[-1], goals, atol=1e-3)
    team = team_rollout(config, len(r))
    v_max = np.linalg.norm(team.v, axis=2).max()
    lag = max_lag_steps(run.records) * config.dt
    dx = np.abs(r.x - team.x).max()
    assert dx <= v_max * lag + 1e-4, f"|x - x_team| = {dx} > v_max {v_max} * lag {lag}"
    ends = [e for e in r.events if e["event"] == "end"]
    assert len(ends) == 3 and all(sum(e["dropped"]) > 0 and e["outcome"] == "complete" for e in ends)


def test_a_delay_beyond_the_staleness_limit_means_nobody_starts(tmp_path, agents):
    # Agent 0 sees everything 0.2 s late with a 50 ms limit: it never trusts its neighbours, so it
    # never reports READY, and nobody starts; all give up after start_timeout, nobody has moved.
    path = team_file(tmp_path, "late", inject={0: {"delay": 0.2}}, start_timeout=1.5)
    run = agents(tmp_path, path, "late")
    assert run.wait(timeout=15) == [3, 3, 3]
    for i in range(3):
        assert '"event": "start_timeout"' in run.log(i)
    assert not any(p.exists() for p in run.records)


def test_the_state_message_round_trips_and_has_the_documented_size():
    buf = wire.pack(2, wire.HELD | wire.READY, 77, 1234, 1_700_000_000_123_456_789, 1.234, [0.5, -1.0], [0.1, 0.2])
    assert len(buf) == 40 + 16 * 2
    s = wire.unpack(buf)
    assert (s.agent, s.flags, s.run, s.seq, s.t_send_ns, s.t_agent) == (2, 9, 77, 1234, 1_700_000_000_123_456_789, 1.234)
    np.testing.assert_array_equal(s.position, [0.5, -1.0])
    np.testing.assert_array_equal(s.velocity, [0.1, 0.2])
    with pytest.raises(ValueError, match="expected magic"):
        wire.unpack(b"XX" + buf[2:])
    with pytest.raises(ValueError, match="expected 72 bytes"):
        wire.unpack(buf[:-8])


@pytest.mark.parametrize(
    "change, message",
    [
        # The team part: the core's loader (the same messages as coopdmp.load).
        (lambda c: c["dmps"][1].update(goal=[1.0]), "dmps[1].goal: expected an array of 2 items, got an array of 1 items"),
        (lambda c: c["formation"]["edges"][0].update(j=5), "formation.edges[0]: expected"),
        (lambda c: c["dmps"][0]["transformation"].update(tau=0), "dmps[0].transformation.tau: expected a finite value > 0, got 0"),
        (lambda c: c["cooperation"]["kappa"][2].__setitem__(1, -1), "cooperation.kappa[2][1]: expected a number >= 0, got -1"),
        (lambda c: c.update(kind="wavy"), "kind: expected 'discrete_team' or 'periodic_team', got 'wavy'"),
        (lambda c: c.update(format="coopdmp-team/1"), "format: expected 'coopdmp' (a core team file"),
        # The distributed section.
        (lambda c: c["distributed"].update(staleness_limit=-1), "distributed.staleness_limit: expected a number > 0.0, got -1"),
        (lambda c: c["distributed"]["agents"][2].update(id=0), "distributed.agents[2].id: expected a unique id (agent 0 is listed twice), got 0"),
        (
            lambda c: c["distributed"]["agents"][0].update(inject={"drop": 1.0}),
            "distributed.agents[0].inject.drop: expected a probability in [0, 1), got 1.0",
        ),
        (lambda c: c["distributed"].update(rate=1000), "distributed.rate: expected one of the keys"),
        (lambda c: c["distributed"]["agents"].pop(), "distributed.agents: expected a list of 3 agent objects"),
        (lambda c: c.pop("distributed"), "distributed: expected the section of the distributed settings"),
        (lambda c: c["distributed"].update(run_id="a/b"), "distributed.run_id: expected 1 to 64 of the characters"),
        (lambda c: c["distributed"].update(abort_after=0), "distributed.abort_after: expected a number > 0.0, got 0"),
    ],
)
def test_config_errors_name_the_field(change, message):
    cfg = json.loads(EXAMPLE.read_text())
    change(cfg)
    with pytest.raises(ConfigError) as err:
        parse(cfg)
    assert str(err.value).startswith(message)


def test_the_example_config_builds_the_same_team_as_its_agents():
    config = load(EXAMPLE)
    assert (config.n_agents, config.n_dims, config.dt) == (3, 2, 0.001)
    team = config.team()
    agents = [config.local_agent(i) for i in range(3)]
    for _ in range(500):
        x = np.array([a.position for a in agents])
        for a in agents:
            a.step(config.dt, x[a.neighbours])
        team.step(config.dt)
    np.testing.assert_array_equal(np.array([a.position for a in agents]), team.positions)


def test_agent_cli_fails_clearly_without_zenoh_and_with_a_bad_config(tmp_path):
    # `sys.modules['zenoh'] = None` makes `import zenoh` fail as if the extra were not installed.
    code = (
        "import sys; sys.modules['zenoh'] = None; from coopdmp.cli import main; "
        f"sys.exit(main(['agent', '--id', '0', '--config', {str(EXAMPLE)!r}]))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=30)
    assert out.returncode == 2
    assert "coopdmp[distributed]" in out.stderr and "eclipse-zenoh" in out.stderr
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"format": "coopdmp", "kind": "discrete_team", "version": 2,
                               "distributed": {"agents": []}}))
    out = subprocess.run([sys.executable, "-m", "coopdmp", "agent", "--id", "0", "--config", str(bad)],
                         capture_output=True, text=True, timeout=30)
    assert out.returncode == 2 and "dmps: expected a value (missing)" in out.stderr
    out = subprocess.run([sys.executable, "-m", "coopdmp", "agent", "--id", "0", "--config", str(EXAMPLE),
                          "--run-id", "a/b"], capture_output=True, text=True, timeout=30)
    assert out.returncode == 2 and "run_id: expected 1 to 64 of the characters" in out.stderr, out.stderr


def endpoints(n: int, base: int = 7600) -> list[str]:
    return [f"tcp/127.0.0.1:{base + i}" for i in range(n)]


def test_a_periodic_team_file_builds_agents_that_equal_its_team():
    rng = np.random.default_rng(0)
    starts = [[0.0, 0.0], [0.0, 0.5], [0.4, 0.3]]
    dmps = []
    for s in starts:
        d = PeriodicDMP(2, 10, omega=2.0, phase_mode="shared")
        d.weights = rng.normal(0, 5, (2, 10))
        d.reset(start=s, goal=s)
        dmps.append(d)
    formation = Formation.from_positions(np.array(starts), edges=[(0, 1), (1, 2), (0, 2)])
    source = CooperativeTeam(dmps, formation, sync=2.0, phase_mode="shared")
    source.phases = [[0.3 * i, 0.3 * i] for i in range(3)]
    config = parse(write(source, endpoints(3)))
    assert config.kind == "periodic"
    team = config.team()
    assert team.sync == 2.0 and (team.kappa == 1.0).all()
    np.testing.assert_array_equal(team.phases, source.phases)
    agents = [config.local_agent(i) for i in range(3)]
    np.testing.assert_array_equal(np.array([a.phase for a in agents]), team.phases)
    for _ in range(500):
        x = np.array([a.position for a in agents])
        for a in agents:
            a.step(config.dt, x[a.neighbours])
        team.step(config.dt)
    np.testing.assert_array_equal(np.array([a.position for a in agents]), team.positions)
    np.testing.assert_array_equal(np.array([a.phase for a in agents]), team.phases)


def lone_team(alpha_err=0.0, gamma_err=0.0):
    d = DiscreteDMP(2, 20, tau=2.0, alpha_err=alpha_err, gamma_err=gamma_err)
    d.reset(start=[0.0, 0.0], goal=[0.5, 0.0])
    return CooperativeTeam([d], Formation.from_edges(1, 2, []), alpha_err=alpha_err, gamma_err=gamma_err)


def test_run_agent_in_process_with_a_measured_position(tmp_path):
    # A lone agent (no neighbours) run from Python: with tracking feedback (eqs 13-14) a robot that
    # does not move (its measured position stays at the start) slows the phase, as in the team's
    # measured mode.
    from coopdmp.distributed import run_agent

    def config(port):
        return parse(write(lone_team(alpha_err=5.0, gamma_err=1e4), [f"tcp/127.0.0.1:{port}"]))

    free = run_agent(config(free_port()), 0, duration=0.3, log=None)
    stuck = run_agent(config(free_port()), 0, duration=0.3, record=tmp_path / "stuck.npz", log=None,
                      measure=lambda: np.array([0.0, 0.0]))
    assert free.arrays["x"].shape == (300, 2)
    assert stuck.arrays["phase"][-1, 0] > free.arrays["phase"][-1, 0]  # slowed (s decays from 1)
    assert stuck.arrays["x"][-1, 0] < free.arrays["x"][-1, 0]  # held back towards the robot
    saved = load_record(tmp_path / "stuck.npz")
    np.testing.assert_array_equal(saved["x"], stuck.arrays["x"])
    # The lifecycle events; an "overrun" (a late tick, which a loaded machine makes) is timing,
    # not what this test is about.
    # 0.3 s of a 2 s movement: short of the goal, so "incomplete", not finished. The file has no
    # "security" field: plain links, warned about first.
    events = [e["event"] for e in saved["events"] if e["event"] != "overrun"]
    assert events == ["insecure_links", "start", "short_of_goal", "end"] and stuck.outcome == "incomplete"


def test_an_agent_whose_neighbour_never_starts_holds_instead_of_moving_alone(tmp_path, agents):
    # A chain 0 - 1 - 2 - 3 whose agent 3 is never launched: 2 never hears it, so 2 never gets
    # READY and 1 never starts. Agent 0 sees 1 READY and starts, but 1 stays WAITING: after one
    # staleness limit 0 holds rather than carry on alone, and stays held when 1 gives up.
    limit = 0.05
    dmps = []
    for i in range(4):
        d = DiscreteDMP(2, 20, tau=2.0)
        d.reset(start=[0.4 * i, 0.0], goal=[0.4 * i + 0.5, 0.0])
        dmps.append(d)
    goals = np.array([d.goal for d in dmps])
    chain = CooperativeTeam(dmps, Formation.from_positions(goals, edges=[(0, 1), (1, 2), (2, 3)], rigidity="ignore"))
    cfg = write(chain, [f"tcp/127.0.0.1:{free_port()}" for _ in range(4)], duration=1.0,
                staleness_limit=limit, start_timeout=1.5, key_prefix="coopdmp/test/chain", abort_after=5.0)
    path = tmp_path / "chain.json"
    path.write_text(json.dumps(cfg))
    run = agents(tmp_path, path, "chain")  # launches agents 0, 1, 2 only
    rcs = run.wait(timeout=20)
    # 0 holds for the rest of its 1 s run (abort_after is 5 s): it ends held.
    assert rcs == [EXIT_STATUS["held"], 3, 3], [run.log(i) for i in range(3)]
    rec = load_record(run.records[0])
    holds = [e for e in rec["events"] if e["event"] == "hold"]
    assert holds and holds[0]["stale"][0]["neighbour"] == 1 and holds[0]["stale"][0]["waiting"], rec["events"]
    assert not [e for e in rec["events"] if e["event"] == "resume"]
    k_hold = int(np.argmax(rec["held"]))
    assert k_hold <= round(limit / 0.001) + 2
    # At most the limit's worth of movement at the DMP's speed, then nothing.
    speed = np.linalg.norm(rec["v"], axis=1).max()
    moved = np.linalg.norm(rec["x"] - rec["x"][0], axis=1).max()
    assert moved <= speed * (limit + 0.002) and rec["held"][k_hold:].all()


def test_fitted_dmps_and_changed_gains_travel_in_the_file_bit_for_bit():
    # The file is the core's team file: a DMP fitted to a demonstration, per-DoF gains and moved
    # goals set after the team was built all reach every agent exactly.
    t = np.linspace(0.0, 1.0, 201)
    y = np.stack([0.4 + 0.6 * t**2 * (3 - 2 * t), 0.1 * np.sin(np.pi * t)], axis=1)
    base = load(EXAMPLE).team()
    dmps = base.dmps
    dmps[0].fit(t, y)
    dmps[0].reset(start=[0.4, 0.0], goal=[1.0, 0.0])
    team = CooperativeTeam(dmps, base.formation)
    team.kappa = [[10.0, 8.0], [10.0, 10.0], [6.0, 10.0]]
    config = parse(write(team, endpoints(3)))
    np.testing.assert_array_equal(config.dmp_of(0).weights, dmps[0].weights)
    np.testing.assert_array_equal(config.team().kappa, team.kappa)
    np.testing.assert_array_equal(config.agents[0].start, [0.4, 0.0])
    agents = [config.local_agent(i) for i in range(3)]
    np.testing.assert_array_equal(agents[2].kappa, [6.0, 10.0])
    ra, rb = team.rollout(dt=config.dt, n_steps=400), config.team().rollout(dt=config.dt, n_steps=400)
    np.testing.assert_array_equal(ra.x, rb.x)


def test_the_migrated_example_builds_the_team_its_coopdmp_team_1_version_built():
    # examples/distributed_team.json was a coopdmp-team/1 file (DMP parameters, starts and goals,
    # edges with distances from the goals); migrated to the core's team file, it must build the
    # very team the old file built: positions recorded from the old version, bit for bit.
    ref = np.array(json.loads((Path(__file__).parent / "data" / "v1" / "distributed_example_x.json").read_text()))
    config = load(EXAMPLE)
    np.testing.assert_array_equal(config.team().rollout(dt=config.dt, n_steps=300).x, ref)
    assert [a.endpoint for a in config.agents] == [f"tcp/127.0.0.1:{7451 + i}" for i in range(3)]
    assert (config.duration, config.staleness_limit, config.key_prefix) == (2.0, 0.05, "coopdmp/example")


# -- Issue 20: what an agent accepts, how a run ends -------------------------------------------


def test_the_guard_drops_each_kind_of_bad_message_for_its_reason():
    from coopdmp.distributed import Guard

    now = 1_800_000_000 * 10**9
    g = Guard([2, 0], n_dims=2, run_tag=7, dt=0.001, staleness_limit=0.05, clock_tolerance=0.01,
              workspace_bound=10.0, velocity_bound=10.0)

    def msg(agent=2, flags=0, run=7, seq=0, t=now, x=(0.5, 0.0), v=(0.0, 0.0), t_agent=0.0):
        return wire.pack(agent, flags, run, seq, t, t_agent, list(x), list(v))

    bad = {
        "malformed": [b"", b"CD", msg()[:-8], b"XX" + msg()[2:], msg()[:2] + b"\x01" + msg()[3:]],
        "dims": [wire.pack(2, 0, 7, 0, now, 0.0, [], []), wire.pack(2, 0, 7, 0, now, 0.0, [1.0] * 3, [0.0] * 3)],
        "forged_id": [msg(agent=0), msg(agent=1)],
        "run": [msg(run=8), msg(flags=wire.FINISHED, run=0)],
        "flags": [msg(flags=64)],
        "nonfinite": [msg(x=(np.nan, 0.0)), msg(v=(0.0, np.inf)), msg(t_agent=np.nan), msg(t_agent=-1.0)],
        "position_bound": [msg(x=(1e300, 0.0)), msg(x=(0.0, -10.5))],
        "velocity_bound": [msg(v=(0.0, 1e300))],
        "future": [msg(t=now + 3600 * 10**9), msg(t=now + 20_000_000)],
        "too_old": [msg(t=now - 60_000_000), msg(t=-(2**63))],
        "seq_jump": [msg(seq=2**63), msg(seq=2**64 - 1), msg(seq=53)],
    }
    for reason, bufs in bad.items():
        for buf in bufs:
            assert g.check(0, buf, now) == (None, reason), (reason, buf)
    # A good first message, then the sequence and stamp rules relative to it.
    state, reason = g.check(0, msg(seq=0, t=now - 1_000_000), now)
    assert reason is None and state.agent == 2 and state.run == 7
    assert g.check(0, msg(seq=0, t=now - 2_000_000), now) == (None, "time_backwards")
    # 10 ms later: at most 10 steps plus the catch-up slack.
    assert g.check(0, msg(seq=10 + 52 + 1, t=now + 9_000_000), now + 9_000_000) == (None, "seq_jump")
    assert g.check(0, msg(seq=10 + 52, t=now + 9_000_000), now + 9_000_000)[1] is None
    assert g.check(0, msg(seq=61, t=now + 9_500_000), now + 9_500_000) == (None, "seq_backwards")
    # Slot 1 is agent 0's key: an agent-2 message there is forged.
    assert g.check(1, msg(agent=2), now) == (None, "forged_id")
    assert g.check(1, msg(agent=0), now)[1] is None


class Attacker:
    """A Zenoh peer connected to every agent of a team, publishing what it likes on their keys."""

    def __init__(self, config):
        import zenoh

        conf = {
            "mode": "peer",
            "listen": {"endpoints": [f"tcp/127.0.0.1:{free_port()}"]},
            "connect": {"endpoints": [a.endpoint for a in config.agents], "timeout_ms": -1,
                        "exit_on_failure": False,
                        "retry": {"period_init_ms": 20, "period_max_ms": 200, "period_increase_factor": 1.5}},
            "scouting": {"delay": 0, "multicast": {"enabled": False}, "gossip": {"enabled": False}},
        }
        self.session = zenoh.open(zenoh.Config.from_json5(json.dumps(conf)))

    def put(self, key: str, payload: bytes) -> None:
        self.session.put(key, payload)

    def close(self) -> None:
        self.session.close()


def forged_states(config, now_ns: int) -> dict:
    """One message per attack of issue 20 for agent 2's key, by the reason it must be dropped for."""
    tag = config.run_tag
    earlier = config.with_run_id("earlier-run").run_tag

    def state(agent=2, flags=0, run=tag, seq=1, t=now_ns, x=(1.5, 0.3)):
        return wire.pack(agent, flags, run, seq, t, 0.5, list(x), [0.0, 0.0])

    return {
        "forged_id": state(agent=1),
        "run": state(flags=wire.FINISHED, run=earlier),  # an earlier run's FINISHED, replayed
        "future": state(t=now_ns + 3600 * 10**9),
        "malformed": state()[:-8],
        "dims": wire.pack(2, 0, tag, 1, now_ns, 0.5, [], []),
        "nonfinite": state(x=(np.nan, 0.3)),
        "position_bound": state(x=(1e300, 0.3)),
        "seq_jump": state(seq=2**63),
    }


def test_forged_replayed_malformed_and_garbage_states_are_dropped_and_never_applied(tmp_path, agents):
    # While three agents run, an extra peer floods agent 2's key (and agent 0's) with every attack
    # of issue 20 and random bytes, and replays an earlier run's FINISHED on that run's key. The
    # team must run as if nothing came: all complete, every coupling computed from states the
    # neighbours really sent (their own records), each attack counted under its reason.
    path = team_file(tmp_path, "attack", staleness_limit=0.5)
    config = load(path)
    earlier = config.with_run_id("earlier-run")
    attacker = Attacker(config)
    rng = np.random.default_rng(0)
    try:
        run = agents(tmp_path, path, "attack")
        end = time.monotonic() + DURATION + 15
        while time.monotonic() < end and any(p.poll() is None for p in run.procs):
            now = time.time_ns()
            for buf in forged_states(config, now).values():
                attacker.put(config.state_key(2), buf)
            attacker.put(config.state_key(0), wire.pack(2, 0, config.run_tag, 1, now, 0.5, [0.0, 0.0], [0.0, 0.0]))
            attacker.put(earlier.state_key(2), wire.pack(2, wire.FINISHED, earlier.run_tag, 2000, now, 2.0,
                                                         [1.5, 0.3], [0.0, 0.0]))
            for _ in range(5):
                attacker.put(config.state_key(2), rng.bytes(int(rng.integers(0, 120))))
            time.sleep(0.005)
        rcs = run.wait(timeout=5)
    finally:
        attacker.close()
    assert rcs == [0, 0, 0], [run.log(i) for i in range(3)]
    assert not any("Traceback" in run.log(i) for i in range(3))
    r = collect(run.records)
    assert len(r) == int(DURATION * 1000) and not r.held.any(), r.events
    np.testing.assert_allclose(r.x[-1], np.array([a.goal for a in config.agents]), atol=1e-3)
    assert_coupling_used_the_neighbours_own_states(config, run.records, team_rollout(config, len(r)))
    for i in (0, 1):
        rejected = load_record(run.records[i])["meta"]["rejected"]
        assert set(forged_states(config, 0)) <= {k for k, c in rejected.items() if c > 0}, (i, rejected)
    assert load_record(run.records[2])["meta"]["rejected"].get("forged_id", 0) > 0
    # Logged, but rate-limited: at most one "rejected" event per reason and second.
    events = load_record(run.records[0])["events"]
    assert 0 < sum(e["event"] == "rejected" for e in events) <= len(wire_reasons()) * (DURATION + 4)


def wire_reasons():
    from coopdmp.distributed import REASONS

    return REASONS


def test_a_fake_ready_from_another_run_does_not_start_a_team(tmp_path, agents):
    # Agents 0 and 1 run, agent 2 never does; a peer answers for it with READY from an earlier run
    # (on this run's key and on the earlier run's). Nobody starts: both give up (3), unmoved.
    path = team_file(tmp_path, "fake", start_timeout=1.5)
    config = load(path)
    earlier = config.with_run_id("earlier-run")
    attacker = Attacker(config)
    try:
        run = agents(tmp_path, path, "fake", ids=(0, 1))
        end = time.monotonic() + 15
        while time.monotonic() < end and any(p.poll() is None for p in run.procs):
            ready = wire.pack(2, wire.WAITING | wire.READY, earlier.run_tag, 0, time.time_ns(), 0.0,
                              [1.5, 0.3], [0.0, 0.0])
            attacker.put(config.state_key(2), ready)
            attacker.put(earlier.state_key(2), ready)
            time.sleep(0.005)
        rcs = run.wait(timeout=5)
    finally:
        attacker.close()
    assert rcs == [3, 3], [run.log(i) for i in range(2)]
    for i in range(2):
        events = [json.loads(line) for line in run.log(i).splitlines() if line.startswith("{")]
        assert not [e for e in events if e["event"] == "start"]
        assert any(e["event"] == "rejected" and e["reason"] == "run" for e in events), events


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_stops_an_agent_as_stopped_and_its_neighbours_hold_then_abort(tmp_path, agents, sig):
    # SIGINT (Ctrl-C) or SIGTERM (a supervisor) mid-run: agent 2 publishes STOPPED (not FINISHED),
    # writes its record and exits 7; its neighbours hold at once (STOPPED, not merely stale),
    # abort after abort_after and exit 5.
    name = sig.name.lower()
    path = team_file(tmp_path, name, staleness_limit=0.1, abort_after=0.3)
    run = agents(tmp_path, path, name, start_at=time.time() + 1.0)
    started = run.started(timeout=15)
    time.sleep(max(0.0, started + 0.3 - time.time()))
    run.procs[2].send_signal(sig)
    rcs = run.wait(timeout=DURATION + 15)
    assert rcs == [EXIT_STATUS["aborted"]] * 2 + [EXIT_STATUS["stopped"]], [run.log(i) for i in range(3)]
    stopped = load_record(run.records[2])
    assert stopped["meta"]["outcome"] == "stopped" and not stopped["meta"]["partial"]
    assert [e["event"] for e in stopped["events"] if e["event"] in ("stopped", "end")] == ["stopped", "end"]
    assert len(stopped["t"]) < int(DURATION * 1000)
    for i in (0, 1):
        rec = load_record(run.records[i])
        holds = [e for e in rec["events"] if e["event"] == "hold"]
        assert holds and any(s["neighbour"] == 2 and s["stopped"] for s in holds[0]["stale"]), rec["events"]
        assert [e for e in rec["events"] if e["event"] == "abort"] and rec["meta"]["outcome"] == "aborted"
        k_hold = int(np.argmax(rec["held"]))
        assert rec["held"][k_hold:].all() and np.array_equal(rec["x"][k_hold:], np.broadcast_to(
            rec["x"][k_hold], rec["x"][k_hold:].shape))
        # Held for about abort_after, then the run ended: far short of the duration.
        assert len(rec["t"]) - k_hold <= 0.3 / 0.001 + 60


def test_an_exception_in_the_loop_holds_publishes_stopped_and_writes_the_record(tmp_path):
    from coopdmp.distributed import run_agent

    calls = [0]

    def measure():
        calls[0] += 1
        if calls[0] > 100:
            raise RuntimeError("encoder lost")
        return np.array([0.0, 0.0])

    config = parse(write(lone_team(), [f"tcp/127.0.0.1:{free_port()}"], record_flush=0.05))
    path = tmp_path / "err.npz"
    with pytest.raises(RuntimeError, match="encoder lost"):
        run_agent(config, 0, duration=0.5, record=path, log=None, measure=measure)
    saved = load_record(path)
    assert saved["meta"]["outcome"] == "error" and 40 <= len(saved["t"]) <= 60
    assert [e["event"] for e in saved["events"] if e["event"] in ("error", "end")] == ["error", "end"]
    assert not (tmp_path / "err.partial.npz").exists()


def test_the_readme_lists_the_exit_statuses_of_the_runner():
    import re

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    rows = {int(code): name for code, name in re.findall(r"^\| (\d) \| ([a-z]+):", readme, flags=re.M)}
    assert rows == {code: name for name, code in EXIT_STATUS.items()}, rows
