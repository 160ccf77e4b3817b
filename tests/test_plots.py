"""Plot helpers for users' own runs, animations, and `coopdmp reproduce --rerun --animate` /
`coopdmp view` end to end. The pictures were looked at when written; here they must exist, be
real images of the stated size and frame count, and bad input must be refused by name."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

import coopdmp
from coopdmp import CooperativeTeam, DiscreteDMP, Formation, Timeline
from coopdmp import plot


def line_dmp(start, goal, duration=1.0):
    t = np.linspace(0, duration, 201)
    u = (t / duration)[:, None]
    blend = 10 * u**3 - 15 * u**4 + 6 * u**5
    dmp = DiscreteDMP(2, 20)
    dmp.fit(t, np.asarray(start) + (np.asarray(goal) - np.asarray(start)) * blend)
    return dmp, (t, np.asarray(start) + (np.asarray(goal) - np.asarray(start)) * blend)


def pair_team():
    goals = np.array([[0.6, 0.0], [0.6, 0.5]])
    dmps = [line_dmp([0, 0], goals[0])[0], line_dmp([0, 0.5], goals[1])[0]]
    return CooperativeTeam(dmps, Formation.from_positions(goals, edges=[(0, 1)]))


@pytest.fixture(scope="module")
def scene_records():
    timeline = Timeline(cooperation=True).push(1, 0.3, 0.6, [0.0, 8.0, 0.0])
    return coopdmp.run_experiment(pair_team(), timeline, duration=1.0)


def png(path):
    with Image.open(path) as im:
        return im.format, im.size


def test_rollout_team_and_scene_figures_are_written(tmp_path, scene_records):
    dmp, demo = line_dmp([0, 0], [1, 1])
    fig = plot.rollout(dmp.rollout(dt=1e-3), demo=demo, path=tmp_path / "r.png")
    assert len(fig.axes) == 2 and len(fig.axes[0].lines) == 4  # 2 DoFs + 2 demonstration lines
    formation = Formation.from_positions([[0.6, 0.0], [0.6, 0.5]], edges=[(0, 1)])
    fig = plot.team(pair_team().rollout(dt=1e-3, duration=1.0), formation, path=tmp_path / "t.png")
    assert fig.axes[1].get_title() == "formation error"
    plot.scene(scene_records, path=tmp_path / "s.png")
    for name in ("r", "t", "s"):
        fmt, (w, h) = png(tmp_path / f"{name}.png")
        assert fmt == "PNG" and w > 600 and h > 250


def test_helpers_refuse_the_wrong_object():
    with pytest.raises(coopdmp.InvalidArgumentError, match="r: expected a coopdmp.Rollout, got TeamRollout"):
        plot.rollout(pair_team().rollout(dt=1e-3, duration=0.1))
    with pytest.raises(coopdmp.InvalidArgumentError, match="records: expected a coopdmp.SceneRecords"):
        plot.scene(np.zeros(3))
    three = Formation.from_positions([[0, 0], [1, 0], [0, 1]])
    with pytest.raises(coopdmp.InvalidArgumentError, match="formation: expected 2 agents"):
        plot.team(pair_team().rollout(dt=1e-3, duration=0.1), three)


def test_animation_is_a_gif_with_the_asked_frames(tmp_path, scene_records):
    path = plot.animate({"on": scene_records, "again": scene_records}, tmp_path / "a.gif", fps=10)
    with Image.open(path) as im:
        assert im.format == "GIF"
        assert im.n_frames == 10  # 1 s at 10 frames per second
        assert im.size[0] > 2 * im.size[1] * 0.8  # two panels side by side


def test_animation_as_mp4_has_the_asked_frames_at_the_asked_rate(tmp_path, scene_records):
    import imageio_ffmpeg

    path = plot.animate({"on": scene_records}, tmp_path / "a.mp4", fps=10)
    with open(path, "rb") as f:
        assert f.read(12)[4:8] == b"ftyp"  # an ISO media file
    frames, seconds = imageio_ffmpeg.count_frames_and_secs(str(path))
    assert frames == 10 and seconds == pytest.approx(1.0, abs=0.05)  # 1 s at 10 frames per second
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    w, h = meta["size"]
    assert w % 2 == 0 and h % 2 == 0 and w > 300 and h > 300
    first = np.frombuffer(next(reader), np.uint8).reshape(h, w, 3)
    assert first.std() > 5  # a picture, not a blank frame
    reader.close()


def test_animation_as_mp4_without_ffmpeg_names_the_extra(tmp_path, scene_records, monkeypatch):
    import shutil

    from coopdmp._extras import MissingExtraError

    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # its import now fails
    monkeypatch.setattr(shutil, "which", lambda _: None)
    with pytest.raises(MissingExtraError, match="video"):
        plot.animate(scene_records, tmp_path / "a.mp4")
    assert not (tmp_path / "a.mp4").exists()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(runs=[]), "runs: expected SceneRecords"),
        (dict(fps=0), "fps: expected a positive int, got 0"),
        (dict(max_frames=2.5), "max_frames: expected a positive int"),
        (dict(path="a.png"), r"path: expected a .gif or .mp4 file"),
    ],
)
def test_animation_refuses_bad_arguments(tmp_path, scene_records, kwargs, match):
    args = dict(runs=scene_records, path=tmp_path / "a.gif")
    args.update(kwargs)
    with pytest.raises(coopdmp.InvalidArgumentError, match=match):
        plot.animate(args.pop("runs"), args.pop("path"), **args)


def cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "coopdmp", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


def test_reproduce_rerun_and_animate_then_view(tmp_path):
    cfg = tmp_path / "short.json"
    cfg.write_text(json.dumps({"fig6": {"duration": 1.5, "ilc_repetitions": 2}}))
    out = tmp_path / "out"
    r = cli("reproduce", "fig6", "--config", str(cfg), "--out", str(out), "--rerun", "--animate",
            "--quiet", cwd=tmp_path)
    assert r.returncode in (0, 1), r.stderr  # a 3 s run need not show the claim; files must exist
    metrics = json.loads((out / "metrics.json").read_text())["experiments"]["fig6"]
    assert metrics["rerun"] == "fig6.rrd" and metrics["animation"] == "fig6.gif"
    with Image.open(out / "fig6.gif") as im:
        assert im.format == "GIF" and im.n_frames == 30
    from coopdmp.replay import check_rrd

    entities = check_rrd(out / "fig6.rrd")
    for run in ("off", "planned", "measured"):
        assert f"/{run}/internal_force" in entities and f"/{run}/grips" in entities
    v = cli("view", str(out / "fig6.rrd"), "--web", "--print-command", cwd=tmp_path)
    assert v.returncode == 0, v.stderr
    assert v.stdout.split()[-2:] == ["--web-viewer", str(out / "fig6.rrd")]
    bad = cli("view", str(tmp_path / "missing.rrd"), cwd=tmp_path)
    assert bad.returncode == 2 and "FILE: expected an existing .rrd file" in bad.stderr
