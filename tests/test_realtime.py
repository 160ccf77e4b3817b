"""The real-time loop from Python: short, loopback-only runs (each well under a second of loop).

The loop against the in-process scene is the offline closed loop (`run_experiment`) bit for bit;
against the simulated UDP robot every state is stamped by the robot and the robot measures the
round trip; bad arguments are refused with coopdmp errors naming them. The 60 s benchmark of
the issue is `benches/realtime_loop.py` (and the slow test at the end).
"""

import contextlib
import json
import subprocess
import sys
import warnings

import numpy as np
import pytest

import coopdmp
from coopdmp import (
    CooperativeTeam,
    DiscreteDMP,
    Formation,
    InvalidArgumentError,
    RealtimeLoop,
    SceneRobot,
    SimRobot,
    UdpRobot,
)
from coopdmp.cli import main

START = [[0.0, 0.0, 0.0], [0.0, 0.5, 0.0]]


def line_dmp(start, goal, **kwargs):
    t = np.linspace(0, 2, 401)
    u = (t / 2)[:, None]
    y = np.asarray(start) + (np.asarray(goal) - np.asarray(start)) * (10 * u**3 - 15 * u**4 + 6 * u**5)
    dmp = DiscreteDMP(2, 30, **kwargs)
    dmp.fit(t, y)
    return dmp


def pair_team():
    goals = np.array([[0.6, 0.0], [0.6, 0.5]])
    dmps = [line_dmp([0, 0], goals[0]), line_dmp([0, 0.5], goals[1])]
    return CooperativeTeam(dmps, Formation.from_positions(goals, edges=[(0, 1)]))


@pytest.mark.parametrize("coupling", ["measured", "planned"])
def test_the_loop_against_the_scene_is_the_offline_closed_loop_bit_for_bit(coupling):
    team = pair_team()
    # burst: every period gets its tick even on a loaded machine, so the scene steps 300 times.
    loop = RealtimeLoop(team, SceneRobot(START, beam=False), 1000.0, coupling=coupling, catch_up="burst")
    result = loop.run(0.3)
    offline = coopdmp.run_experiment(pair_team(), duration=0.3, beam=None, start=START, coupling=coupling)
    assert len(result) == 300
    assert result.x.shape == result.xd.shape == (300, 2, 3)
    np.testing.assert_array_equal(result.x, offline.x)
    np.testing.assert_array_equal(result.xd, offline.xd)
    # The robot's time stamps are its own step times, exact multiples of dt.
    np.testing.assert_array_equal(result.t, np.arange(300) * 1e-3)
    assert team.time == pytest.approx(0.3)
    assert result.fresh.all() and not result.holding.any()


def test_the_summary_has_every_statistic_and_they_agree_with_the_arrays():
    result = RealtimeLoop(pair_team(), SceneRobot(), 1000.0).run(0.2)
    s = result.summary
    assert s["ticks"] == len(result) == len(result.lateness_us) == len(result.compute_us)
    assert s["ticks"] + s["skipped"] == 200  # skipped slots count as periods
    for name, arr in (("lateness_us", result.lateness_us), ("compute_us", result.compute_us)):
        d = s[name]
        assert set(d) == {"min", "mean", "std", "p50", "p99", "p999", "max"}
        assert d["min"] <= d["p50"] <= d["p99"] <= d["p999"] <= d["max"]
        assert d["max"] == pytest.approx(arr.max()) and d["mean"] == pytest.approx(arr.mean())
    assert result.lateness_us.min() >= 0.0
    assert 0.0 <= s["on_time_share"] <= 1.0
    missed = int(np.sum(result.lateness_us + result.compute_us > 1000.0)) + s["skipped"]
    assert s["missed"] == missed
    assert s["page_faults_major"] >= 0 and s["page_faults_minor"] >= 0
    assert set(result.realtime) == {"priority", "cpu", "lock_memory"}


def test_a_refused_realtime_setting_is_warned_about_once_and_the_loop_runs():
    loop = RealtimeLoop(pair_team(), SceneRobot(), 1000.0, priority=80, lock_memory=True, catch_up="burst")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = loop.run(0.01)
    assert len(result) == 10
    refused = [k for k, v in result.realtime.items() if v.startswith("refused")]
    assert all(v in ("applied", "not requested") or v.startswith("refused") for v in result.realtime.values())
    if refused:
        assert len(caught) == 1 and issubclass(caught[0].category, RuntimeWarning)
        assert all(k in str(caught[0].message) for k in refused)
    else:
        assert not caught


def test_a_robot_clocked_team_drives_the_simulated_udp_robot():
    sim = SimRobot(0, duration=3.0, watchdog=20)
    try:
        team = pair_team()
        loop = RealtimeLoop(team, UdpRobot(sim.port, connect_timeout=2.0), 1000.0, clocked_by="robot")
        result = loop.run(0.3)
    finally:
        report = sim.stop()
    assert len(result) == 300
    assert result.fresh.sum() > 200
    s = result.summary
    assert s["packets_malformed"] == 0 and s["packets_out_of_order"] == 0
    assert np.all(np.diff(result.t[result.fresh]) > 0)  # robot time stamps increase
    assert report["commands_accepted"] > 200 and report["commands_malformed"] == 0
    rt = report["round_trip_samples_us"]
    assert len(rt) > 200 and np.all(rt > 0)
    assert report["round_trip_us"]["p50"] < 1000.0  # answered within the period, mostly
    assert s["round_trip_us"]["max"] > 0.0
    with pytest.raises(InvalidArgumentError, match="stop"):
        sim.stop()


def test_a_udp_robot_that_never_answers_is_refused_after_the_timeout():
    loop = RealtimeLoop(pair_team(), UdpRobot(9, connect_timeout=0.05), 1000.0)
    with pytest.raises(InvalidArgumentError, match="server"):
        loop.run(0.01)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"rate": 0.0}, "rate"),
        ({"rate": float("nan")}, "rate"),
        ({"clocked_by": "wall"}, "clocked_by"),
        ({"clocked_by": "robot"}, "clocked_by"),  # a SceneRobot has no clock
        ({"sleep": "nap"}, "sleep"),
        ({"spin_us": -1.0}, "spin_us"),
        ({"spin_us": 5000.0}, "spin"),
        ({"catch_up": "later"}, "catch_up"),
        ({"watchdog": 0}, "watchdog"),
        ({"coupling": "psychic"}, "coupling"),
        ({"priority": 0}, "priority"),
    ],
)
def test_bad_loop_arguments_are_refused_by_name(kwargs, match):
    with pytest.raises(InvalidArgumentError, match=match):
        RealtimeLoop(pair_team(), SceneRobot(), **kwargs)


def test_bad_robots_teams_and_durations_are_refused_by_name():
    with pytest.raises(InvalidArgumentError, match="robot"):
        RealtimeLoop(pair_team(), "robot")
    with pytest.raises(InvalidArgumentError, match="team"):
        RealtimeLoop([pair_team()], SceneRobot())
    # One DMP for a pair of end-effectors: refused when the run starts, naming the counts.
    with pytest.raises(InvalidArgumentError, match="team: expected 2 agents"):
        RealtimeLoop(line_dmp([0, 0], [1, 1]), SceneRobot()).run(0.01)
    loop = RealtimeLoop(pair_team(), SceneRobot())
    for bad in (0.0, -1.0, float("inf"), float("nan")):
        with pytest.raises(InvalidArgumentError, match="duration"):
            loop.run(bad)
    with pytest.raises(InvalidArgumentError, match="start"):
        SceneRobot(np.zeros((9, 3)))  # more than a link carries
    with pytest.raises(InvalidArgumentError, match="start"):
        SceneRobot(np.zeros((0, 3)))
    with pytest.raises(InvalidArgumentError, match="beam"):
        SceneRobot([[0, 0, 0]], beam=True)
    with pytest.raises(InvalidArgumentError, match="beam"):
        SimRobot(0, start=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], beam=True)
    with pytest.raises(InvalidArgumentError, match="robot"):
        SceneRobot(robot="kuka")
    with pytest.raises(InvalidArgumentError, match="connect_timeout"):
        UdpRobot(5000, connect_timeout=0.0)
    with pytest.raises(InvalidArgumentError, match="watchdog"):
        SimRobot(0, watchdog=0)
    with pytest.raises(InvalidArgumentError, match="max_command_age"):
        SimRobot(0, max_command_age=0)


def test_the_cli_runs_a_loop_from_a_json_configuration(tmp_path, capsys):
    coopdmp.save(pair_team(), tmp_path / "team.json")
    config = {"team": "team.json", "robot": {"kind": "scene", "beam": False, "start": START},
              "duration": 0.1, "record": "run.npz", "catch_up": "burst"}
    (tmp_path / "loop.json").write_text(json.dumps(config))
    assert main(["loop", str(tmp_path / "loop.json")]) == 0
    out = capsys.readouterr().out
    assert "lateness_us" in out and "p99.9" in out and "ticks 100" in out
    rec = np.load(tmp_path / "run.npz")
    assert rec["x"].shape == (100, 2, 3)
    (tmp_path / "bad.json").write_text(json.dumps({**config, "speed": 3}))
    assert main(["loop", str(tmp_path / "bad.json")]) == 2
    assert "speed" in capsys.readouterr().err
    (tmp_path / "bad2.json").write_text(json.dumps({**config, "rate": -5}))
    assert main(["loop", str(tmp_path / "bad2.json")]) == 2
    assert "rate" in capsys.readouterr().err


@contextlib.contextmanager
def sim_robot_process(*args):
    """``coopdmp sim-robot`` in a child process for at most 2 s: yields it and its port once it
    listens; killed on the way out if still running."""
    server = subprocess.Popen(
        [sys.executable, "-m", "coopdmp", "sim-robot", "--port", "0", "--duration", "2", *args],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        first = server.stdout.readline()
        assert "listening" in first, server.stderr.read()
        yield server, int(first.split()[4].rsplit(":", 1)[1])
    finally:
        if server.poll() is None:
            server.kill()


def test_the_cli_sim_robot_serves_a_loop_in_another_process(tmp_path):
    with sim_robot_process() as (server, port):
        coopdmp.save(pair_team(), tmp_path / "team.json")
        config = {"team": "team.json", "robot": {"kind": "udp", "port": port, "connect_timeout": 2.0},
                  "clocked_by": "robot", "duration": 0.2}
        (tmp_path / "loop.json").write_text(json.dumps(config))
        assert main(["loop", str(tmp_path / "loop.json")]) == 0
        out, _ = server.communicate(timeout=10)
        assert "round_trip_us" in out and "commands_accepted" in out



def feedback_dmp():
    return line_dmp([0.0, 0.0], [0.5, 0.3], alpha_err=5.0, gamma_err=1e3)


def test_a_single_dmp_drives_a_one_armed_scene_with_its_measured_feedback():
    dmp = feedback_dmp()
    robot = SceneRobot([[0.0, 0.0, 0.0]])
    assert robot.end_effectors == 1 and "end_effectors=1" in repr(robot)
    loop = RealtimeLoop(dmp, robot, 1000.0, catch_up="burst")
    assert "DiscreteDMP" in repr(loop)
    result = loop.run(0.3)
    assert result.x.shape == result.xd.shape == (300, 1, 3)
    # Independent replay of the loop's order: command the DMP's state now, then step it by one
    # period with the position measured this tick (eqs 13-14).
    replay = feedback_dmp()
    for k in range(300):
        np.testing.assert_array_equal(result.xd[k, 0, :2], replay.position)
        replay.step(1e-3, measured=result.x[k, 0, :2])
    np.testing.assert_array_equal(dmp.position, replay.position)
    assert result.xd[:, 0, 2].max() == 0.0  # the undriven axis stays at the start
    # The measured positions reached the DMP: open loop it ends elsewhere.
    open_loop = feedback_dmp()
    for _ in range(300):
        open_loop.step(1e-3)
    assert not np.array_equal(open_loop.position, dmp.position)


def test_a_team_of_three_drives_three_end_effectors_as_the_offline_closed_loop():
    starts = np.array([[0.0, 0.0], [0.0, 0.5], [0.4, 0.25]])
    goals = starts + [0.6, 0.1]
    team = lambda: CooperativeTeam(  # noqa: E731
        [line_dmp(s, g) for s, g in zip(starts, goals)], Formation.from_positions(goals)
    )
    start3 = np.c_[starts, np.zeros(3)]
    result = RealtimeLoop(team(), SceneRobot(start3), 1000.0, catch_up="burst").run(0.2)
    offline = coopdmp.run_experiment(team(), duration=0.2, beam=None, start=start3)
    assert result.x.shape == (200, 3, 3)
    np.testing.assert_array_equal(result.x, offline.x)
    np.testing.assert_array_equal(result.xd, offline.xd)


def test_a_single_dmp_drives_a_one_armed_simulated_udp_robot():
    sim = SimRobot(0, duration=3.0, start=[[0.0, 0.0, 0.0]])
    try:
        dmp = feedback_dmp()
        with pytest.raises(InvalidArgumentError, match="team: expected 1 agents"):
            RealtimeLoop(pair_team(), UdpRobot(sim.port, connect_timeout=2.0)).run(0.01)
        loop = RealtimeLoop(dmp, UdpRobot(sim.port, connect_timeout=2.0), 1000.0, clocked_by="robot")
        result = loop.run(0.3)
    finally:
        report = sim.stop()
    assert result.x.shape == (300, 1, 3)
    assert result.fresh.sum() > 200
    assert result.summary["packets_malformed"] == 0
    assert report["commands_accepted"] > 200
    assert result.x[-1, 0, 0] > 1e-4  # the arm moved toward the goal (0.5, 0.3)


def test_the_cli_loop_runs_a_saved_dmp_against_a_one_armed_sim_robot(tmp_path):
    with sim_robot_process("--start", "[[0, 0, 0]]") as (server, port):
        coopdmp.save(feedback_dmp(), tmp_path / "dmp.json")
        config = {"team": "dmp.json", "robot": {"kind": "udp", "port": port, "connect_timeout": 2.0},
                  "clocked_by": "robot", "duration": 0.2, "record": "run.npz"}
        (tmp_path / "loop.json").write_text(json.dumps(config))
        assert main(["loop", str(tmp_path / "loop.json")]) == 0
        assert np.load(tmp_path / "run.npz")["x"].shape == (200, 1, 3)
        out, _ = server.communicate(timeout=10)
        assert "commands_accepted" in out
    bad = subprocess.run(
        [sys.executable, "-m", "coopdmp", "sim-robot", "--port", "0", "--start", "[[0, 0]]"],
        capture_output=True, text=True, timeout=30,
    )
    assert bad.returncode == 2 and "start" in bad.stderr
