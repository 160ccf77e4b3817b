"""A hard, generated set of 2-D demonstrations for the learning tests and benchmarks.

The strokes imitate handwriting recorded by people: sharp turns and true cusps (W, zigzag, star,
cycloid), loops (prolate cycloid, cursive "l"), uneven speed (the pen starts and stops slowly,
slows in curves by the two-thirds power law, and is fast in between), sensor noise, durations of
0.6-2.8 s, sampling rates of 60-500 Hz, and several demonstrations of each movement that differ in
waypoints, speed profile, duration, rate and noise.

Everything is drawn from ``numpy.random.default_rng(seed)``, so ``hard_set(seed)`` returns the
same arrays on every machine. Positions are in metres (strokes span about 0.1-0.3 m).

Use::

    from demos_hard import hard_set
    for d in hard_set():       # d.name, d.movement, d.t (T,), d.y (T, 2)
        ...

``fast_set()`` is a deterministic subset (the hardest demonstration of each kind) for CI.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Seed of the published set (benches/RESULTS-learning.md).
SEED = 20261216
#: Sampling rates (Hz) the demonstrations are drawn from.
RATES = (60.0, 100.0, 120.0, 200.0, 250.0, 500.0)
#: Demonstrations per movement.
PER_MOVEMENT = 5


@dataclass(frozen=True)
class HardDemo:
    """One demonstration: ``t`` (T,) in s from 0, ``y`` (T, 2) in m, uniformly sampled."""

    name: str
    movement: str
    t: np.ndarray
    y: np.ndarray
    rate: float
    noise: float


def _polyline(points: np.ndarray, n: int = 4000) -> np.ndarray:
    """A dense polyline through ``points``, evenly spaced in arc length."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    u = np.linspace(0.0, cum[-1], n)
    return np.stack([np.interp(u, cum, points[:, k]) for k in range(points.shape[1])], axis=1)


def _round_corners(path: np.ndarray, radius_samples: int) -> np.ndarray:
    """Gaussian smoothing along the path (ends held), giving corners a small radius."""
    if radius_samples < 1:
        return path
    k = np.arange(-3 * radius_samples, 3 * radius_samples + 1)
    g = np.exp(-0.5 * (k / radius_samples) ** 2)
    g /= g.sum()
    pad = len(k) // 2
    out = np.empty_like(path)
    for c in range(path.shape[1]):
        # Odd reflection about the end points keeps the ends where they are.
        x = path[:, c]
        xp = np.concatenate([2 * x[0] - x[pad:0:-1], x, 2 * x[-1] - x[-2 : -pad - 2 : -1]])
        out[:, c] = np.convolve(xp, g, mode="valid")
    return out


def _curvature(path: np.ndarray) -> np.ndarray:
    d1 = np.gradient(path, axis=0)
    d2 = np.gradient(d1, axis=0)
    num = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    den = np.maximum(np.linalg.norm(d1, axis=1) ** 3, 1e-300)
    return num / den


def _time_along(path: np.ndarray, rng: np.random.Generator, cusp_speed: np.ndarray | None):
    """Times at which a human-like pen passes the dense path's points.

    Speed = envelope (slow start and end, peak placed at random) x two-thirds power law
    (v ~ curvature^(-1/3)), or x the given ``cusp_speed`` (a path whose own parameter speed
    vanishes at cusps).
    """
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    u = arc / arc[-1]
    peak = rng.uniform(0.3, 0.7)
    sharp = rng.uniform(1.0, 2.5)
    # A skewed bell in u with its maximum at `peak`, floor 3 % (start and end slow, not still).
    a = np.log(0.5) / np.log(peak)
    env = np.sin(np.pi * u**a) ** sharp
    env = 0.03 + 0.97 * env
    if cusp_speed is None:
        kappa = _curvature(path) * arc[-1]
        law = (1.0 + kappa) ** (-1.0 / 3.0)
    else:
        law = cusp_speed / cusp_speed.max()
        law = np.maximum(law, 0.02)
    v = env * law
    vm = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[0.0], np.cumsum(seg / vm)])


def _sample(path: np.ndarray, times: np.ndarray, duration: float, rate: float) -> tuple:
    times = times * (duration / times[-1])
    n = int(round(duration * rate)) + 1
    t = np.arange(n) / rate
    t[-1] = min(t[-1], times[-1])
    y = np.stack([np.interp(t, times, path[:, k]) for k in range(2)], axis=1)
    return t, y


def _movement(kind: str, rng: np.random.Generator):
    """The dense path of one demonstration of ``kind`` (m) and its cusp speed (or None)."""
    j = lambda scale: rng.normal(0.0, scale)  # noqa: E731 (waypoint jitter)
    if kind == "w":
        pts = np.array([[0, 1], [1, 0], [2, 0.75], [3, 0], [4, 1]], float)
        pts += rng.normal(0, 0.04, pts.shape)
        path = _round_corners(_polyline(pts * 0.05), int(rng.integers(4, 20)))
        return path, None
    if kind == "zigzag":
        m = 7
        pts = np.array([[i, (i % 2) * 1.0] for i in range(m)], float)
        pts += rng.normal(0, 0.05, pts.shape)
        path = _round_corners(_polyline(pts * 0.04), int(rng.integers(4, 15)))
        return path, None
    if kind == "star":
        ang = np.pi / 2 + np.arange(6) * 4 * np.pi / 5
        pts = np.stack([np.cos(ang), np.sin(ang)], axis=1) + rng.normal(0, 0.03, (6, 2))
        path = _round_corners(_polyline(pts * 0.1), int(rng.integers(3, 12)))
        return path, None
    if kind == "cycloid":
        # Three arches of a cycloid: true cusps, where the pen stops and reverses direction.
        r = 0.03 * (1 + j(0.05))
        u = np.linspace(0.0, 6 * np.pi, 4000)
        path = np.stack([r * (u - np.sin(u)), r * (1 - np.cos(u))], axis=1)
        speed = np.abs(np.sin(u / 2))
        return path, speed
    if kind == "loops":
        # A prolate cycloid: two loops.
        a, b = 0.03 * (1 + j(0.05)), 0.05 * (1 + j(0.05))
        u = np.linspace(0.0, 4 * np.pi + 0.5, 4000)
        path = np.stack([a * u - b * np.sin(u), -b * np.cos(u)], axis=1)
        return path, None
    if kind == "cursive_l":
        # Up-stroke, a tall narrow loop, down-stroke, exit hook.
        u = np.linspace(0.0, 1.0, 4000)
        h = 0.2 * (1 + j(0.05))
        x = 0.08 * u + 0.03 * np.sin(2 * np.pi * u) * (1 + j(0.1))
        y = h * np.sin(np.pi * u) ** 2 + 0.01 * np.sin(6 * np.pi * u)
        return np.stack([x, y], axis=1), None
    if kind == "hook":
        # A straight fast stroke ending in a tight hook (a "J").
        pts = np.array([[0, 2], [0.05, 0.3], [-0.2, -0.1], [-0.5, 0.2]], float)
        pts += rng.normal(0, 0.03, pts.shape)
        path = _round_corners(_polyline(pts * 0.08), int(rng.integers(15, 40)))
        return path, None
    if kind == "scribble":
        pts = np.cumsum(rng.normal(0, 1, (9, 2)), axis=0)
        path = _round_corners(_polyline(pts * 0.03), int(rng.integers(20, 60)))
        return path, None
    raise ValueError(kind)


#: The movements of the set.
MOVEMENTS = ("w", "zigzag", "star", "cycloid", "loops", "cursive_l", "hook", "scribble")


def hard_set(
    seed: int = SEED, per_movement: int = PER_MOVEMENT, noise_scale: float = 1.0
) -> list[HardDemo]:
    """Every demonstration of the set (``len(MOVEMENTS) * per_movement`` of them).

    ``noise_scale`` multiplies the sensor noise (0: the noise-free strokes, same draws otherwise).
    """
    rng = np.random.default_rng(seed)
    out = []
    for kind in MOVEMENTS:
        # One movement: each demonstration redraws jitter, speed, duration, rate and noise, but the
        # scribble keeps one random shape for all its demonstrations.
        shape_seed = int(rng.integers(1 << 31))
        for i in range(per_movement):
            sub = np.random.default_rng([shape_seed, i]) if kind != "scribble" else None
            if kind == "scribble":
                path, speed = _movement(kind, np.random.default_rng(shape_seed))
                path = path + rng.normal(0, 0.002, (1, 2))
            else:
                path, speed = _movement(kind, sub)
            times = _time_along(path, rng, speed)
            duration = float(rng.uniform(0.6, 2.8))
            rate = float(rng.choice(RATES))
            t, y = _sample(path, times, duration, rate)
            extent = float(np.max(np.ptp(y, axis=0)))
            # The same draws whatever noise_scale, so scaled sets differ in the noise only.
            noise = float(rng.uniform(0.0005, 0.004)) * extent * noise_scale
            y = y + noise * rng.standard_normal(y.shape)
            out.append(HardDemo(f"{kind}-{i}", kind, t, y, rate, noise))
    return out


def fast_set(seed: int = SEED) -> list[HardDemo]:
    """A small deterministic subset for CI: the demonstrations that were the worst case of some
    library or variant in benches/RESULTS-learning.md (a 500 Hz W, stars at 60 and 100 Hz, a
    zigzag, a cursive l at 500 Hz)."""
    keep = {"w-2", "star-1", "star-4", "zigzag-0", "cursive_l-0"}
    return [d for d in hard_set(seed) if d.name in keep]


def relative_rms(y_demo: np.ndarray, y_replay: np.ndarray) -> float:
    """RMS over time of the position error divided by the demo's largest per-axis range."""
    err = np.sqrt(np.mean(np.sum((y_replay - y_demo) ** 2, axis=1)))
    return float(err / np.max(np.ptp(y_demo, axis=0)))
