"""Progress of long calls (issue 16): ``rollout_many(progress=...)``, the ``coopdmp`` logger,
fits and ``coopdmp reproduce`` lines. Progress is reporting only: the records must not change."""

import logging
import sys

import numpy as np
import pytest

import coopdmp
from coopdmp import DiscreteDMP, InvalidArgumentError
from coopdmp.experiments.common import Progress
from coopdmp.progress import reporter


def dmps(n=6):
    out = []
    for k in range(n):
        d = DiscreteDMP(1, 10)
        d.reset(start=[0.0], goal=[0.1 * (k + 1)])
        out.append(d)
    return out


def test_a_progress_callable_sees_every_item_finish_and_records_do_not_change():
    seen = []
    plain = coopdmp.rollout_many(dmps(), n_steps=3000, threads=2)
    watched = coopdmp.rollout_many(dmps(), n_steps=3000, threads=2,
                                   progress=lambda done, total: seen.append((done, total)))
    for a, b in zip(plain, watched):
        np.testing.assert_array_equal(a.x, b.x)
    assert seen and seen[-1] == (6, 6)
    assert all(t == 6 for _, t in seen)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)  # never goes back


def test_rollout_many_logs_to_the_coopdmp_logger(caplog):
    with caplog.at_level(logging.INFO, logger="coopdmp"):
        coopdmp.rollout_many(dmps(3), n_steps=100)
    messages = [r.getMessage() for r in caplog.records if r.name == "coopdmp"]
    assert messages[0] == "rollout_many: 3 items"
    assert messages[-1].startswith("rollout_many: 3/3 done (")


def test_progress_true_without_tqdm_writes_one_stderr_line(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "tqdm", None)  # as if tqdm were not installed
    coopdmp.rollout_many(dmps(4), n_steps=100, progress=True)
    err = capsys.readouterr().err
    assert err.endswith("\n") and "\r" in err
    assert err.rstrip("\n").split("\r")[-1].startswith("rollout_many: 4/4 (")


def test_nothing_is_reported_when_nobody_asks():
    logging.getLogger("coopdmp").setLevel(logging.WARNING)
    try:
        assert reporter(False, "x", 3) is None and reporter(None, "x", 3) is None
        assert reporter(True, "x", 3) is not None
    finally:
        logging.getLogger("coopdmp").setLevel(logging.NOTSET)


def test_a_bad_progress_argument_is_refused_before_anything_runs():
    items = dmps(2)
    with pytest.raises(InvalidArgumentError, match="^progress: expected a bool or a callable"):
        coopdmp.rollout_many(items, n_steps=10, progress="yes")
    assert items[0].time == 0.0


def test_fits_and_reproduce_lines_are_logged(caplog):
    t = np.linspace(0, 1, 101)
    with caplog.at_level(logging.INFO, logger="coopdmp"):
        DiscreteDMP(1, 10).fit([t, t], [t[:, None] ** 2, 0.9 * t[:, None] ** 2], regression="lwpr")
        Progress("fig9", 2, enabled=False)("first run")
    messages = [r.getMessage() for r in caplog.records if r.name == "coopdmp"]
    # An LWPR fit reports its demonstrations as it learns them, then its one summary record.
    assert messages[0] == "DiscreteDMP.fit: 2 items"
    assert messages[1].startswith("DiscreteDMP.fit: 2/2 done (")
    assert messages[2].startswith("DiscreteDMP.fit: lwpr regression, 2 demonstrations, 202 samples (")
    assert messages[3].startswith("reproduce [fig9] 1/2 first run (")


def test_progress_true_uses_tqdm_when_it_is_installed(monkeypatch):
    import types

    bars = []

    class FakeBar:  # the part of tqdm's API the reporter uses
        def __init__(self, total, desc, unit, file):
            self.total, self.desc, self.n, self.closed = total, desc, 0, False
            bars.append(self)

        def update(self, k):
            self.n += k

        def close(self):
            self.closed = True

    monkeypatch.setitem(sys.modules, "tqdm", types.SimpleNamespace(tqdm=FakeBar))
    coopdmp.rollout_many(dmps(5), n_steps=100, progress=True)
    (bar,) = bars
    assert (bar.total, bar.desc, bar.n, bar.closed) == (5, "rollout_many", 5, True)


def lwpr_demos(n=5):
    """``n`` demonstrations of one smooth 2-D movement, of different durations and starts."""
    u = np.linspace(0.0, 1.0, 201)
    mj = 10 * u ** 3 - 15 * u ** 4 + 6 * u ** 5
    path = np.stack([0.5 * mj, 0.1 * mj + 0.05 * np.sin(np.pi * u)], axis=1)
    return [u * (1.0 + 0.05 * k) for k in range(n)], [path + 0.01 * k for k in range(n)]


def test_an_lwpr_fit_reports_each_demonstration_and_learns_the_same():
    ts, ys = lwpr_demos()
    seen = []
    plain, watched = DiscreteDMP(2, 20), DiscreteDMP(2, 20)
    plain.fit(ts, ys, regression="lwpr")
    watched.fit(ts, ys, regression="lwpr", progress=lambda done, total: seen.append((done, total)))
    assert coopdmp.to_json(plain) == coopdmp.to_json(watched)
    assert seen and seen[-1] == (5, 5)
    assert all(t == 5 for _, t in seen)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)


def test_an_lwpr_fit_logs_its_progress_and_a_ridge_fit_only_its_summary(caplog):
    ts, ys = lwpr_demos()
    with caplog.at_level(logging.INFO, logger="coopdmp"):
        DiscreteDMP(2, 20).fit(ts, ys, regression="lwpr")
    messages = [r.getMessage() for r in caplog.records if r.name == "coopdmp"]
    assert messages[0] == "DiscreteDMP.fit: 5 items"
    assert messages[-2].startswith("DiscreteDMP.fit: 5/5 done (")
    assert messages[-1].startswith("DiscreteDMP.fit: lwpr regression, 5 demonstrations")
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="coopdmp"):
        DiscreteDMP(2, 20).fit(ts, ys)
    messages = [r.getMessage() for r in caplog.records if r.name == "coopdmp"]
    assert len(messages) == 1 and messages[0].startswith("DiscreteDMP.fit: ridge regression")


def test_a_fit_with_progress_true_writes_one_stderr_line(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "tqdm", None)
    ts, ys = lwpr_demos(3)
    DiscreteDMP(2, 20).fit(ts, ys, regression="lwpr", progress=True)
    err = capsys.readouterr().err
    assert err.rstrip("\n").split("\r")[-1].startswith("DiscreteDMP.fit: 3/3 (")


def test_a_fit_refuses_a_bad_progress_argument_and_stays_unfitted():
    ts, ys = lwpr_demos(2)
    dmp = DiscreteDMP(2, 20)
    with pytest.raises(InvalidArgumentError, match="^progress: expected a bool or a callable"):
        dmp.fit(ts, ys, regression="lwpr", progress="yes")
    assert not dmp.weights.any() and dmp.forcing_model == "rbf"
