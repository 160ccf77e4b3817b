"""3-D replay of coopdmp runs in the Rerun viewer (the ``viz`` extra: ``rerun-sdk``).

:func:`write_rrd` records scene runs (:class:`coopdmp.SceneRecords`), team rollouts
(:class:`coopdmp.TeamRollout`) and single DMP rollouts (:class:`coopdmp.Rollout`) into one
``.rrd`` file, each run under its own entity path, all on one timeline ``t`` (the run's time, s)::

    from coopdmp.replay import write_rrd
    write_rrd({"cooperation off": rec_off, "cooperation on": rec_on}, "fig4.rrd")

and ``coopdmp view fig4.rrd`` opens it (the viewer ships in the rerun-sdk wheel; with no display
it serves the web viewer on localhost).

What a scene run holds (``/<run>/...``, positions in m, forces in N):

- ``grips`` (Points3D, 2 per time): the measured grip positions; ``beam`` (LineStrips3D): the
  object between the grips; ``desired`` (Points3D): the DMP plans' current positions x_d;
- ``plan/<k>`` and ``path/<k>`` (static LineStrips3D): grip k's whole planned and measured path;
- ``grip_force`` (Arrows3D at the grips): the grip forces, drawn at ``FORCE_SCALE`` m per N;
- ``internal_force`` (N), ``formation_error`` (m), ``held/<k>`` (0 or 1), and with a team
  ``phase/<k>/<d>`` and ``coupling/<k>`` (the norm of agent k's c_k, m) as time series.

A team rollout holds ``agents`` (Points3D), ``path/<k>``, ``phase/<k>/<d>``, ``coupling/<k>`` and,
given its formation, ``formation_error/<i>-<j>`` (|x_i - x_j| - d_ij, m, per edge). 1-D and 2-D
positions are drawn in 3-D with the missing coordinates 0.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Mapping

import numpy as np

from coopdmp._core import Formation, InvalidArgumentError, Rollout, SceneRecords, TeamRollout
from coopdmp._extras import require

#: Length of a drawn force arrow per newton (m/N).
FORCE_SCALE = 0.02
#: Rows logged per run at most: longer runs are thinned to every k-th row (the viewer stays fluid).
MAX_ROWS = 20_000


def _rr():
    return require("rerun", "viz", "coopdmp.replay")


def _xyz(points: np.ndarray) -> np.ndarray:
    """(..., n) positions as (..., 3): 1-D and 2-D padded with zeros, more than 3 refused."""
    n = points.shape[-1]
    if n > 3:
        raise InvalidArgumentError(f"run: expected positions with at most 3 coordinates, got {n}")
    if n == 3:
        return points
    pad = np.zeros(points.shape[:-1] + (3 - n,))
    return np.concatenate([points, pad], axis=-1)


def _rows(t: np.ndarray) -> np.ndarray:
    step = max(1, int(np.ceil(len(t) / MAX_ROWS)))
    return np.arange(0, len(t), step)


def _series(rec, path: str, times, values) -> None:
    rr = _rr()
    rec.send_columns(
        path,
        indexes=[rr.TimeColumn("t", duration=times)],
        columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)),
    )


def _points(rec, path: str, times, points: np.ndarray, radius: float) -> None:
    """points: (T, K, 3), K points per time."""
    rr = _rr()
    T, K, _ = points.shape
    rec.send_columns(
        path,
        indexes=[rr.TimeColumn("t", duration=times)],
        columns=rr.Points3D.columns(positions=points.reshape(-1, 3)).partition([K] * T),
    )
    rec.log(path, rr.Points3D.from_fields(radii=radius), static=True)


def _log_scene(rec, root: str, r: SceneRecords) -> None:
    rr = _rr()
    k = _rows(r.t)
    t, x, xd = r.t[k], r.x[k], r.xd[k]
    _points(rec, f"{root}/grips", t, x, 0.02)
    _points(rec, f"{root}/desired", t, xd, 0.012)
    n = x.shape[1]
    # The object between the grips: the beam's segment for two, the closed outline through the
    # grips for a plate (three or more), one strip per time.
    outline = list(range(n)) + ([0] if n > 2 else [])
    strips = x[:, outline]  # (T, n or n + 1, 3)
    rec.send_columns(
        f"{root}/beam" if n == 2 else f"{root}/plate",
        indexes=[rr.TimeColumn("t", duration=t)],
        columns=rr.LineStrips3D.columns(strips=list(strips)).partition([1] * len(t)),
    )
    force = r.grip_force[k]
    rec.send_columns(
        f"{root}/grip_force",
        indexes=[rr.TimeColumn("t", duration=t)],
        columns=rr.Arrows3D.columns(
            origins=x.reshape(-1, 3), vectors=(FORCE_SCALE * force).reshape(-1, 3)
        ).partition([n] * len(t)),
    )
    for g in range(x.shape[1]):
        rec.log(f"{root}/plan/{g}", rr.LineStrips3D([r.xd[:, g]]), static=True)
        rec.log(f"{root}/path/{g}", rr.LineStrips3D([r.x[:, g]]), static=True)
        _series(rec, f"{root}/held/{g}", t, r.held[k, g].astype(float))
    arms = r.arm_points()
    if arms is not None:
        # Each arm as a polyline from its base through its joints to the grip, per time.
        for a in range(arms.shape[1]):
            rec.send_columns(
                f"{root}/arms/{a}",
                indexes=[rr.TimeColumn("t", duration=t)],
                columns=rr.LineStrips3D.columns(strips=list(arms[k, a])).partition([1] * len(t)),
            )
    _series(rec, f"{root}/internal_force", t, r.internal_force[k])
    if n > 2:
        for e, (i, j) in enumerate(r.edges):
            _series(rec, f"{root}/tension/{i}-{j}", t, r.tensions[k, e])
    _series(rec, f"{root}/formation_error", t, r.formation_error[k])
    if r.phase is not None:
        _team_series(rec, root, t, r.phase[k], r.coupling[k])


def _team_series(rec, root: str, t, phase: np.ndarray, coupling: np.ndarray) -> None:
    for a in range(phase.shape[1]):
        for d in range(phase.shape[2]):
            _series(rec, f"{root}/phase/{a}/{d}", t, phase[:, a, d])
        _series(rec, f"{root}/coupling/{a}", t, np.linalg.norm(coupling[:, a], axis=-1))


def _log_team(rec, root: str, r: TeamRollout, formation: Formation | None) -> None:
    rr = _rr()
    k = _rows(r.t)
    t, x = r.t[k], _xyz(r.x[k])
    _points(rec, f"{root}/agents", t, x, 0.02)
    for a in range(x.shape[1]):
        rec.log(f"{root}/path/{a}", rr.LineStrips3D([_xyz(r.x[:, a])]), static=True)
    _team_series(rec, root, t, r.phase[k], r.coupling[k])
    if formation is not None:
        if formation.n_agents != x.shape[1]:
            raise InvalidArgumentError(
                f"formation: expected {x.shape[1]} agents like the rollout, got {formation.n_agents}"
            )
        for i, j, d, _gain in formation.edges:
            err = np.linalg.norm(r.x[k, i] - r.x[k, j], axis=-1) - d
            _series(rec, f"{root}/formation_error/{i}-{j}", t, err)


def _log_rollout(rec, root: str, r: Rollout) -> None:
    rr = _rr()
    k = _rows(r.t)
    t, x = r.t[k], r.x[k]
    if x.shape[1] <= 3:
        _points(rec, f"{root}/position", t, _xyz(x)[:, None, :], 0.02)
        rec.log(f"{root}/path", rr.LineStrips3D([_xyz(r.x)]), static=True)
    for d in range(x.shape[1]):
        _series(rec, f"{root}/x/{d}", t, x[:, d])
    phase = r.phase[k]
    _series(rec, f"{root}/phase", t, phase if phase.ndim == 1 else phase[:, 0])


def _entity(name: str) -> str:
    clean = "".join(c if c.isalnum() or c in "_-" else "_" for c in str(name)).strip("_")
    if not clean:
        raise InvalidArgumentError(f"runs: expected run names with a letter or digit, got {name!r}")
    return clean


def write_rrd(
    runs,
    path: str | os.PathLike[str],
    *,
    formation: Formation | None = None,
    application_id: str = "coopdmp",
) -> Path:
    """Writes runs to a Rerun recording file (``.rrd``).

    Parameters
    ----------
    runs : SceneRecords, TeamRollout, Rollout, or a dict name -> one of them
        What to record; each run goes under ``/<name>`` (one run alone under ``/run``).
    path : str or Path
        The ``.rrd`` file to write (its folder is created).
    formation : Formation, optional
        For team rollouts: log the formation error per edge.
    application_id : str
        The recording's application id shown by the viewer.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    MissingExtraError
        rerun-sdk is not installed (``pip install 'coopdmp[viz]'``).
    InvalidArgumentError
        A run of another type, an empty dict, a formation that does not fit.
    """
    rr = _rr()
    if isinstance(runs, (SceneRecords, TeamRollout, Rollout)):
        runs = {"run": runs}
    if not isinstance(runs, Mapping) or not runs:
        raise InvalidArgumentError(
            f"runs: expected SceneRecords, TeamRollout, Rollout or a non-empty dict of them, "
            f"got {type(runs).__name__}"
        )
    for name, r in runs.items():
        if not isinstance(r, (SceneRecords, TeamRollout, Rollout)):
            raise InvalidArgumentError(
                f"runs[{name!r}]: expected SceneRecords, TeamRollout or Rollout, got {type(r).__name__}"
            )
        if len(r) == 0:
            raise InvalidArgumentError(f"runs[{name!r}]: expected a record with rows, got none")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rec = rr.RecordingStream(application_id)
    rec.save(str(path))
    try:
        for name, r in runs.items():
            root = _entity(name)
            if isinstance(r, SceneRecords):
                _log_scene(rec, root, r)
            elif isinstance(r, TeamRollout):
                _log_team(rec, root, r, formation)
            else:
                _log_rollout(rec, root, r)
    finally:
        rec.flush()
        rec.disconnect()
    return path


def loggable_runs(runs: Mapping) -> dict:
    """The runs of an experiment result that :func:`write_rrd` can record."""
    return {k: v for k, v in runs.items() if isinstance(v, (SceneRecords, TeamRollout, Rollout))}


def view_command(path: str | os.PathLike[str], *, web: bool | None = None) -> list[str]:
    """The command that opens ``path`` in the Rerun viewer shipped with rerun-sdk.

    ``web=None`` picks the native viewer when a display is set (``DISPLAY`` or
    ``WAYLAND_DISPLAY``), else the web viewer served on localhost.
    """
    import sys

    if web is None:
        web = not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    command = [sys.executable, "-m", "rerun"]
    if web:
        command.append("--web-viewer")
    return command + [str(path)]


def check_rrd(path: str | os.PathLike[str]) -> list[str]:
    """Opens a recording and returns its entity paths; raises ConfigError if it is not one."""
    from coopdmp._core import ConfigError

    _rr()
    import rerun.chunk as chunk

    path = Path(path)
    if not path.is_file():
        raise InvalidArgumentError(f"FILE: expected an existing .rrd file, got {str(path)!r}")
    try:
        store = chunk.RrdReader(path).store()
        return sorted({c.entity_path for c in store.stream()})
    except Exception as err:
        raise ConfigError(f"{path}: expected a Rerun recording (.rrd), got a file rerun cannot read ({err})") from err
