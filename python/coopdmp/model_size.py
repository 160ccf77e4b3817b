"""Choosing the number of kernels of a discrete DMP by held-out error (``n_basis="auto"``).

:func:`select_n_basis` fits a :class:`coopdmp.DiscreteDMP` with each candidate kernel count and
measures how well it reproduces data it was not fitted on:

- several demonstrations: leave one out. Each demonstration in turn is left out, the DMP is fitted
  on the others and replayed from the left-out demonstration's start (with its initial velocity,
  a one-sided difference of its first two samples) to its goal over its duration (``tau`` set to
  it); the error is compared with the left-out samples.
- one demonstration: two folds of alternate samples. The DMP is fitted on the even samples and
  compared at the odd ones, then fitted on the odd samples and compared at the even ones.

The replay is an open-loop rollout (RK4, steps of at most 1 ms), linearly interpolated to the
held-out sample times, and the error is the same relative RMS as
:attr:`coopdmp.types.FitReport` ``replay_error``: the RMS over time of the position error divided
by the demonstration's largest per-axis range, averaged over the folds. The selected count is the
smallest candidate whose held-out error is at most ``tolerance``; when none reaches it, the
fewest kernels whose held-out error is within ``NEAR_LEAST`` (1.1) times the least (and a
:class:`UserWarning`). Held-out samples carry their sensor noise, so the error cannot fall below
the noise's RMS over the range: a tolerance under it is never met, and the near-least rule then
stops before the kernels fit the noise. Candidates with more kernels than the smallest fold has
samples (a fit needs at least ``n_basis``) are not tried.

The chosen DMP is fitted once more on all the data, and returned with the errors of every
candidate.
"""

from __future__ import annotations

import math
import numbers
import warnings
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from coopdmp._core import DiscreteDMP, InvalidArgumentError, to_json
from coopdmp.types import ArrayLike, FitReport

__all__ = ["DEFAULT_CANDIDATES", "NEAR_LEAST", "KernelSelection", "select_n_basis"]

#: Kernel counts tried by default, from a coarse stroke to a detailed one.
DEFAULT_CANDIDATES: tuple[int, ...] = (5, 10, 15, 20, 30, 40, 50, 70, 100, 150, 200)
#: When no candidate meets the tolerance: the fewest kernels whose held-out error is within this
#: factor of the least (more kernels than that mostly fit the noise of the held-in samples).
NEAR_LEAST = 1.1
#: Longest rollout step (s) of the held-out replays.
REPLAY_STEP = 1e-3


@dataclass(frozen=True)
class KernelSelection:
    """What :func:`select_n_basis` chose.

    Attributes
    ----------
    n_basis : int
        The chosen kernel count.
    dmp : DiscreteDMP
        A DMP with ``n_basis`` kernels fitted on all the data.
    report : FitReport
        The report of that last fit.
    errors : dict of int to float
        The held-out relative RMS error (dimensionless: 0.01 is 1 % of the range) of every
        candidate tried, in the order tried.
    tolerance : float
        The tolerance asked for.
    met : bool
        Whether the chosen count's held-out error is at most ``tolerance``.
    scheme : str
        ``'leave-one-out'`` (several demonstrations) or ``'alternate-samples'`` (one).
    """

    n_basis: int
    dmp: DiscreteDMP
    report: FitReport
    errors: dict[int, float] = field(default_factory=dict)
    tolerance: float = 0.01
    met: bool = True
    scheme: str = "alternate-samples"

    def to_dict(self) -> dict[str, Any]:
        """Every field as plain values; the DMP as its JSON document (:func:`coopdmp.to_json`)."""
        return {
            "n_basis": self.n_basis,
            "dmp": to_json(self.dmp),
            "report": dict(self.report),
            "errors": dict(self.errors),
            "tolerance": self.tolerance,
            "met": self.met,
            "scheme": self.scheme,
        }


def _demos(t: Any, y: Any) -> list[tuple[np.ndarray, np.ndarray]]:
    many = isinstance(t, (list, tuple)) and len(t) > 0 and np.ndim(t[0]) == 1
    ts = list(t) if many else [t]
    ys = list(y) if many else [y]
    if len(ts) != len(ys):
        raise InvalidArgumentError(
            f"y: expected as many demonstrations as t ({len(ts)}), got {len(ys)}"
        )
    out = []
    for k, (tk, yk) in enumerate(zip(ts, ys)):
        name = f"t[{k}]" if many else "t"
        ta = np.asarray(tk, dtype=float)
        ya = np.asarray(yk, dtype=float)
        if ya.ndim == 1:
            ya = ya[:, None]
        if ta.ndim != 1 or ya.ndim != 2 or len(ta) != len(ya):
            raise InvalidArgumentError(
                f"{name}: expected times (T,) and positions (T, n_dims) of one length, got shapes "
                f"{ta.shape} and {np.shape(yk)}"
            )
        if len(ta) < 8:
            raise InvalidArgumentError(
                f"{name}: expected at least 8 samples to hold some out, got {len(ta)}"
            )
        if not (np.isfinite(ta).all() and np.isfinite(ya).all()):
            raise InvalidArgumentError(f"{name}: expected finite times and positions, got NaN or inf")
        if not (np.diff(ta) > 0).all():
            raise InvalidArgumentError(f"{name}: expected increasing times")
        out.append((ta, ya))
    dims = {d[1].shape[1] for d in out}
    if len(dims) != 1:
        raise InvalidArgumentError(f"y: expected one number of DoFs over the demonstrations, got {sorted(dims)}")
    return out


def _candidates(candidates: Sequence[int] | None) -> list[int]:
    if candidates is None:
        return list(DEFAULT_CANDIDATES)
    try:
        values = list(candidates)
    except TypeError:
        raise InvalidArgumentError(
            f"candidates: expected a sequence of kernel counts, got {type(candidates).__name__}"
        ) from None
    if not values:
        raise InvalidArgumentError("candidates: expected at least one kernel count, got none")
    for v in values:
        if isinstance(v, bool) or not isinstance(v, numbers.Integral):
            raise InvalidArgumentError(f"candidates: expected integer kernel counts, got {v!r}")
        try:
            DiscreteDMP(1, int(v))  # the core's bound on n_basis
        except InvalidArgumentError as err:
            raise InvalidArgumentError(f"candidates: {err}") from None
    return sorted({int(v) for v in values})


def _relative_rms(y_demo: np.ndarray, y_model: np.ndarray, extent: float) -> float:
    err = math.sqrt(float(np.mean(np.sum((y_model - y_demo) ** 2, axis=1))))
    return err / extent


def _replay(dmp: DiscreteDMP, t: np.ndarray, y: np.ndarray, at: np.ndarray) -> np.ndarray:
    """The DMP replayed from ``y[0]`` to ``y[-1]`` over ``t[-1] - t[0]``, at the times ``at``."""
    duration = float(t[-1] - t[0])
    steps = max(1, math.ceil(duration / REPLAY_STEP - 1e-9))
    dt = duration / steps
    dmp.tau = duration
    dmp.reset(start=y[0], goal=y[-1], velocity=(y[1] - y[0]) / (t[1] - t[0]))
    x = np.asarray(dmp.rollout(dt=dt, n_steps=steps).x)
    grid = np.linspace(0.0, duration, steps + 1)
    rel = at - t[0]
    return np.stack([np.interp(rel, grid, x[:, d]) for d in range(x.shape[1])], axis=1)


def _fitted(n_basis: int, n_dims: int, ts, ys, dmp_kwargs, fit_kwargs,
            quiet: bool = True) -> tuple[DiscreteDMP, FitReport]:
    dmp = DiscreteDMP(n_dims, n_basis, scheme="rk4", **dmp_kwargs)
    with warnings.catch_warnings():
        if quiet:
            # A poor fit of a fold is what the selection measures; it is not the user's fit.
            warnings.simplefilter("ignore", UserWarning)
        report = dmp.fit(ts if len(ts) > 1 else ts[0], ys if len(ys) > 1 else ys[0], **fit_kwargs)
    return dmp, report


def _held_out(n_basis: int, demos, dmp_kwargs, fit_kwargs) -> float:
    n_dims = demos[0][1].shape[1]
    errors = []
    if len(demos) > 1:
        for k, (t, y) in enumerate(demos):
            rest = [d for j, d in enumerate(demos) if j != k]
            dmp, _ = _fitted(n_basis, n_dims, [d[0] for d in rest], [d[1] for d in rest],
                             dmp_kwargs, fit_kwargs)
            extent = float(np.max(np.ptp(y, axis=0))) or 1.0
            errors.append(_relative_rms(y, _replay(dmp, t, y, t), extent))
    else:
        t, y = demos[0]
        extent = float(np.max(np.ptp(y, axis=0))) or 1.0
        for fit_idx, test_idx in ((slice(0, None, 2), slice(1, None, 2)),
                                  (slice(1, None, 2), slice(0, None, 2))):
            tf, yf = t[fit_idx], y[fit_idx]
            dmp, _ = _fitted(n_basis, n_dims, [tf], [yf], dmp_kwargs, fit_kwargs)
            # Replayed over the fitted fold's span, compared at the held-out samples inside it.
            inside = (t[test_idx] >= tf[0]) & (t[test_idx] <= tf[-1])
            at, want = t[test_idx][inside], y[test_idx][inside]
            errors.append(_relative_rms(want, _replay(dmp, tf, yf, at), extent))
    return float(np.mean(errors))


def select_n_basis(
    t: ArrayLike | Sequence[ArrayLike],
    y: ArrayLike | Sequence[ArrayLike],
    *,
    tolerance: float = 0.01,
    candidates: Sequence[int] | None = None,
    regression: str = "ridge",
    ridge: float = 1e-9,
    **dmp_kwargs: Any,
) -> KernelSelection:
    """The smallest kernel count whose held-out error is within ``tolerance`` (``n_basis="auto"``).

    Parameters
    ----------
    t : array_like, shape (T,), or a list of them
        Sample times (s), increasing; a list for several demonstrations of one movement.
    y : array_like, shape (T, n_dims) or (T,), or a list of them
        Positions (m).
    tolerance : float, default 0.01
        The held-out relative RMS error to reach (dimensionless, 0.01 = 1 % of the
        demonstration's largest per-axis range), > 0.
    candidates : sequence of int, optional
        Kernel counts to try (each one a valid ``n_basis``: 1 to 1000); default :data:`DEFAULT_CANDIDATES`. Tried in
        increasing order; the search stops at the first that meets ``tolerance``.
    regression : {'ridge', 'lwr'}, default 'ridge'
        The batch regression of :meth:`DiscreteDMP.fit` (LWPR chooses its own receptive fields).
    ridge : float, default 1e-9
        Relative ridge regularisation, as in :meth:`DiscreteDMP.fit`.
    **dmp_kwargs
        Passed to :class:`DiscreteDMP` (``alpha``, ``formulation``, ``overlap``, ...); the replays
        integrate with ``scheme='rk4'``, which is therefore not accepted here.

    Returns
    -------
    KernelSelection
        The count, the DMP fitted on all the data with it, its fit report, and every candidate's
        held-out error.

    Raises
    ------
    InvalidArgumentError
        A bad demonstration (shape, fewer than 8 samples, non-finite, times not increasing), a
        tolerance that is not a finite number > 0, bad candidates, an unknown regression, or a
        DMP keyword the constructor refuses.

    Warns
    -----
    UserWarning
        No candidate reached ``tolerance``: the fewest kernels within ``NEAR_LEAST`` of the least
        held-out error are returned (``met`` False).

    Examples
    --------
    >>> import numpy as np, coopdmp
    >>> t = np.linspace(0.0, 1.0, 201)
    >>> y = np.stack([t, np.sin(3 * np.pi * t) * 0.1], axis=1)
    >>> sel = coopdmp.select_n_basis(t, y, tolerance=0.005)
    >>> sel.met, sel.errors[sel.n_basis] <= 0.005
    (True, True)
    """
    if isinstance(tolerance, bool) or not isinstance(tolerance, numbers.Real) or not (
        math.isfinite(tolerance) and tolerance > 0
    ):
        raise InvalidArgumentError(f"tolerance: expected a finite number > 0, got {tolerance!r}")
    if regression not in ("ridge", "lwr"):
        raise InvalidArgumentError(f"regression: expected 'ridge' or 'lwr', got {regression!r}")
    if "scheme" in dmp_kwargs or "n_basis" in dmp_kwargs or "n_dims" in dmp_kwargs:
        bad = next(k for k in ("scheme", "n_basis", "n_dims") if k in dmp_kwargs)
        raise InvalidArgumentError(
            f"{bad}: expected to be chosen by select_n_basis (not a keyword), got {dmp_kwargs[bad]!r}"
        )
    demos = _demos(t, y)
    counts = _candidates(candidates)
    fit_kwargs = {"regression": regression, "ridge": ridge}
    # The constructor's own checks on the keywords, before any fit.
    DiscreteDMP(demos[0][1].shape[1], counts[0], scheme="rk4", **dmp_kwargs)
    # A fit needs at least n_basis samples: the counts the smallest fold can carry.
    if len(demos) > 1:
        fold = min(sum(len(d[0]) for j, d in enumerate(demos) if j != k) for k in range(len(demos)))
    else:
        fold = len(demos[0][0]) // 2
    usable = [n for n in counts if n <= fold]
    if not usable:
        raise InvalidArgumentError(
            f"candidates: expected a kernel count of at most {fold} (the samples of the smallest "
            f"fold), got {counts}"
        )
    errors: dict[int, float] = {}
    chosen = None
    for n in usable:
        errors[n] = _held_out(n, demos, dmp_kwargs, fit_kwargs)
        if errors[n] <= tolerance:
            chosen = n
            break
    met = chosen is not None
    if chosen is None:
        least = min(errors.values())
        chosen = min(n for n in errors if errors[n] <= NEAR_LEAST * least)
        warnings.warn(
            f"select_n_basis: no candidate reached the held-out tolerance {tolerance:g}; "
            f"{chosen} kernels are the fewest within {NEAR_LEAST:g} times the least held-out "
            f"error ({least:.3g}); noisy demonstrations cannot be reproduced below their noise",
            UserWarning,
            stacklevel=2,
        )
    dmp, report = _fitted(chosen, demos[0][1].shape[1], [d[0] for d in demos], [d[1] for d in demos],
                          dmp_kwargs, fit_kwargs, quiet=met)
    return KernelSelection(
        n_basis=chosen,
        dmp=dmp,
        report=report,
        errors=errors,
        tolerance=float(tolerance),
        met=met,
        scheme="leave-one-out" if len(demos) > 1 else "alternate-samples",
    )
