"""Progress of long calls: ``rollout_many``, ``coopdmp reproduce``, fits over many demonstrations.

Every report goes to the ``logging`` logger ``"coopdmp"`` at INFO level, so a script that
configures logging (``logging.basicConfig(level=logging.INFO)``) sees long calls advance without
asking each call. ``progress=True`` on a call adds a progress bar: tqdm's when tqdm is installed
(it is not a dependency of coopdmp), otherwise one plain line on stderr rewritten in place.
``progress`` may also be a callable ``progress(done, total)``, called as items finish.

A call with ``progress`` off and the logger not enabled for INFO reports nothing and costs
nothing: :func:`reporter` returns ``None`` and the Rust side never polls.
"""

from __future__ import annotations

import logging
import sys
import time
from typing import Callable, Optional, Union

__all__ = ["LOGGER", "Reporter", "reporter"]

#: The logger every coopdmp progress report goes to (INFO level).
LOGGER = logging.getLogger("coopdmp")

ProgressArg = Union[bool, None, Callable[[int, int], object]]


class Reporter:
    """Reports ``done`` out of ``total`` items of the call ``what``.

    Parameters
    ----------
    what : str
        The call, e.g. ``"rollout_many"``; it starts every log record and bar.
    total : int
        Items the call works through (>= 0).
    progress : bool or callable
        True: a bar (tqdm if installed, else a stderr line); a callable: called with
        ``(done, total)``; False: logging only.
    log_every : float
        Least seconds between two INFO records (the first and last are always logged).
    """

    def __init__(self, what: str, total: int, progress: ProgressArg = False, log_every: float = 1.0):
        self.what, self.total = what, int(total)
        self.done = 0
        self.t0 = time.perf_counter()
        self._last_log = -float("inf")
        self._log_every = log_every
        self._callback = progress if callable(progress) else None
        self._bar = None
        self._line = False
        if progress is True:
            try:
                from tqdm import tqdm  # optional: never a dependency
            except ImportError:
                self._line = True
            else:
                self._bar = tqdm(total=self.total, desc=what, unit="item", file=sys.stderr)
        LOGGER.info("%s: %d items", what, self.total)

    def update(self, done: int) -> None:
        """``done`` items are finished (monotone; repeated values are fine)."""
        done = min(int(done), self.total)
        step, self.done = done - self.done, max(done, self.done)
        elapsed = time.perf_counter() - self.t0
        if self._bar is not None and step > 0:
            self._bar.update(step)
        if self._line:
            print(f"\r{self.what}: {self.done}/{self.total} ({elapsed:.1f} s)", end="",
                  file=sys.stderr, flush=True)
        if self._callback is not None:
            self._callback(self.done, self.total)
        now = time.perf_counter()
        if self.done == self.total or now - self._last_log >= self._log_every:
            self._last_log = now
            LOGGER.info("%s: %d/%d done (%.1f s)", self.what, self.done, self.total, elapsed)

    def close(self) -> None:
        """The call ended (finished or failed): closes the bar or ends the stderr line."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        if self._line:
            print(file=sys.stderr, flush=True)
            self._line = False


def reporter(progress: ProgressArg, what: str, total: int) -> Optional[Reporter]:
    """A :class:`Reporter` for a call, or None when nothing would be reported (``progress``
    off and the ``coopdmp`` logger not enabled for INFO)."""
    if not progress and not LOGGER.isEnabledFor(logging.INFO):
        return None
    return Reporter(what, total, progress if progress else False)
