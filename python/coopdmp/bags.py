"""Demonstrations from ROS 1 and ROS 2 bags, read with ``rosbags`` (no ROS installation needed).

:func:`demos_from_bag` turns one topic of one or several bags (or several segments of one bag)
into :class:`BagDemo` objects sampled on a uniform time grid, ready for ``DiscreteDMP.fit`` or
``PeriodicDMP.fit``::

    demos = coopdmp.io.demos_from_bag(["take1.bag", "take2"], topic="/ee_pose")
    dmp = coopdmp.DiscreteDMP(n_dims=3, n_basis=50)
    dmp.fit(demos[0].t, demos[0].y)

Supported message types (ROS 1 names as well as ROS 2 names):

=====================================  ===========================  ===========================
message                                ``y`` (positions)            ``q`` (orientations)
=====================================  ===========================  ===========================
geometry_msgs PoseStamped, Pose,       ``pose.position`` (x, y, z)  ``pose.orientation``
PoseWithCovarianceStamped, Transform-  or ``transform.translation`` or ``transform.rotation``
Stamped
geometry_msgs PointStamped, Point      the point (x, y, z)          none
sensor_msgs JointState                 the joint positions, in the  none
                                       order of ``joints=``
tf2_msgs TFMessage (``/tf``)           the transform whose child    its rotation
                                       frame is ``child_frame=``
=====================================  ===========================  ===========================

Conventions:

- Times in s, from the ``header.stamp`` of each message where it has one (``time="header"``,
  the default) or from the bag's receive time (``time="receive"``, and always for types without a
  header). ``t`` starts at 0 for every demonstration.
- Quaternions in coopdmp's order (w, x, y, z); ROS stores (x, y, z, w). Signs are made
  continuous (``q`` and ``-q`` are the same rotation; recorded data flips between them), and
  orientations are resampled by spherical linear interpolation.
- Positions are resampled by linear interpolation onto ``t = 0, 1/rate, 2/rate, ...`` up to the
  last sample; ``rate`` defaults to the median message rate of the segment.
- Messages with a time stamp not later than the previous one are dropped and counted in
  :attr:`BagDemo.dropped`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from coopdmp._core import ConfigError, InvalidArgumentError
from coopdmp._extras import require

#: ROS type names (ROS 2 spelling, ``pkg/msg/Name``) that :func:`demos_from_bag` reads.
POSE_TYPES = (
    "geometry_msgs/msg/PoseStamped",
    "geometry_msgs/msg/Pose",
    "geometry_msgs/msg/PoseWithCovarianceStamped",
    "geometry_msgs/msg/TransformStamped",
)
POINT_TYPES = ("geometry_msgs/msg/PointStamped", "geometry_msgs/msg/Point")
JOINT_TYPES = ("sensor_msgs/msg/JointState",)
TF_TYPES = ("tf2_msgs/msg/TFMessage",)
SUPPORTED = POSE_TYPES + POINT_TYPES + JOINT_TYPES + TF_TYPES

#: Fewest samples a demonstration may have after dropping out-of-order stamps.
MIN_SAMPLES = 3


@dataclass
class BagDemo:
    """One demonstration read from a bag, on a uniform time grid.

    Attributes
    ----------
    t : ndarray, shape (T,)
        Time in s, ``0, 1/rate, ...``.
    y : ndarray, shape (T, n)
        Positions in m (pose, point and TF topics, n = 3) or joint positions in rad or m
        (JointState, n = number of joints).
    q : ndarray, shape (T, 4) or None
        Orientations as unit quaternions (w, x, y, z), sign-continuous; None for point and
        joint topics.
    names : list of str
        What the columns of ``y`` are: ``["x", "y", "z"]`` or the joint names.
    source : str
        The bag the demonstration came from, and the segment (``"take1.bag[2.0:5.5]"``).
    topic, msgtype : str
        The topic and its message type (ROS 2 spelling).
    rate : float
        The sampling rate of ``t`` in Hz.
    samples : int
        How many messages were used (before resampling).
    dropped : int
        Messages dropped because their time stamp was not later than the previous one.
    """

    t: np.ndarray
    y: np.ndarray
    q: np.ndarray | None
    names: list[str]
    source: str
    topic: str
    msgtype: str
    rate: float
    samples: int
    dropped: int = 0
    stamps: np.ndarray = field(repr=False, default=None)  # the raw times used, s from the start

    def __repr__(self) -> str:
        q = "None" if self.q is None else f"({len(self.q)}, 4)"
        return (
            f"BagDemo(source={self.source!r}, topic={self.topic!r}, y={self.y.shape}, q={q}, "
            f"rate={self.rate:g} Hz, duration={self.t[-1]:g} s, dropped={self.dropped})"
        )


def _canonical(msgtype: str) -> str:
    """ROS 1 names (``geometry_msgs/PoseStamped``) in the ROS 2 spelling."""
    parts = msgtype.split("/")
    if len(parts) == 2:
        return f"{parts[0]}/msg/{parts[1]}"
    return msgtype


def _stamp(msg) -> int | None:
    """The header's time stamp in integer ns (a float of Unix seconds would keep only 0.2 us)."""
    header = getattr(msg, "header", None)
    if header is None:
        return None
    stamp = header.stamp
    sec = getattr(stamp, "sec", None)
    nsec = getattr(stamp, "nanosec", None)
    if sec is None:  # ROS 1 spelling
        sec, nsec = stamp.secs, stamp.nsecs
    return int(sec) * 1_000_000_000 + int(nsec)


def _xyz(v) -> list[float]:
    return [float(v.x), float(v.y), float(v.z)]


def _wxyz(r) -> list[float]:
    return [float(r.w), float(r.x), float(r.y), float(r.z)]


def _sample(msg, msgtype: str, joints: Sequence[str] | None, child_frame: str | None,
            parent_frame: str | None):
    """(stamp or None, position list, quaternion list or None, names) of one message, or None
    when the message holds nothing for this demonstration (a TF message without the frame)."""
    if msgtype == "geometry_msgs/msg/TransformStamped":
        return _stamp(msg), _xyz(msg.transform.translation), _wxyz(msg.transform.rotation), None
    if msgtype in POSE_TYPES:
        pose = msg
        if hasattr(pose, "pose"):
            pose = pose.pose
        if hasattr(pose, "pose"):  # PoseWithCovarianceStamped: pose.pose.pose
            pose = pose.pose
        return _stamp(msg), _xyz(pose.position), _wxyz(pose.orientation), None
    if msgtype in POINT_TYPES:
        point = getattr(msg, "point", msg)
        return _stamp(msg), _xyz(point), None, None
    if msgtype in JOINT_TYPES:
        names = list(msg.name)
        position = np.asarray(msg.position, dtype=float)
        if len(position) != len(names):
            raise ConfigError(
                f"JointState: expected one position per name, got {len(position)} positions "
                f"for {len(names)} names"
            )
        wanted = list(joints) if joints is not None else names
        missing = [j for j in wanted if j not in names]
        if missing:
            raise InvalidArgumentError(
                f"joints: expected names published on the topic ({', '.join(names)}), "
                f"got {missing[0]!r}"
            )
        index = [names.index(j) for j in wanted]
        return _stamp(msg), [float(position[i]) for i in index], None, wanted
    # TFMessage: the transform of the wanted child frame, if this message carries it.
    for tf in msg.transforms:
        if tf.child_frame_id.lstrip("/") != child_frame:
            continue
        if parent_frame is not None and tf.header.frame_id.lstrip("/") != parent_frame:
            continue
        return _stamp(tf), _xyz(tf.transform.translation), _wxyz(tf.transform.rotation), None
    return None


def _continuous(q: np.ndarray) -> np.ndarray:
    """Flips signs so that consecutive quaternions have a non-negative dot product."""
    q = q.copy()
    for k in range(1, len(q)):
        if np.dot(q[k - 1], q[k]) < 0.0:
            q[k] = -q[k]
    return q


def _slerp(times: np.ndarray, q: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Spherical linear interpolation of sign-continuous unit quaternions at ``grid``."""
    k = np.clip(np.searchsorted(times, grid, side="right") - 1, 0, len(times) - 2)
    u = ((grid - times[k]) / (times[k + 1] - times[k]))[:, None]
    a, b = q[k], q[k + 1]
    cos = np.clip(np.sum(a * b, axis=1, keepdims=True), -1.0, 1.0)
    angle = np.arccos(cos)
    sin = np.sin(angle)
    # Nearly equal neighbours: linear interpolation is exact to O(angle^2) and avoids 0/0.
    near = sin[:, 0] < 1e-9
    wa = np.where(near[:, None], 1.0 - u, np.sin((1.0 - u) * angle) / np.where(near[:, None], 1.0, sin))
    wb = np.where(near[:, None], u, np.sin(u * angle) / np.where(near[:, None], 1.0, sin))
    out = wa * a + wb * b
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def _positive(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise InvalidArgumentError(f"{name}: expected a positive number, got {value!r}")
    value = float(value)
    if not np.isfinite(value) or value <= 0.0:
        raise InvalidArgumentError(f"{name}: expected a positive finite number, got {value!r}")
    return value


def _segments(segments, name: str = "segments") -> list[tuple[float, float]] | None:
    if segments is None:
        return None
    out = []
    try:
        items = list(segments)
    except TypeError:
        raise InvalidArgumentError(f"{name}: expected a list of (start, end) pairs in s, got {segments!r}")
    if not items:
        raise InvalidArgumentError(f"{name}: expected at least one (start, end) pair, got []")
    for k, item in enumerate(items):
        try:
            a, b = (float(v) for v in item)
        except (TypeError, ValueError):
            raise InvalidArgumentError(f"{name}[{k}]: expected a (start, end) pair in s, got {item!r}")
        if not (np.isfinite(a) and np.isfinite(b)) or a < 0.0 or b <= a:
            raise InvalidArgumentError(
                f"{name}[{k}]: expected 0 <= start < end, finite, got ({a!r}, {b!r})"
            )
        out.append((a, b))
    return out


def demos_from_bag(
    paths,
    topic: str,
    *,
    joints: Sequence[str] | None = None,
    child_frame: str | None = None,
    parent_frame: str | None = None,
    rate: float | None = None,
    segments: Sequence[tuple[float, float]] | None = None,
    time: str = "header",
) -> list[BagDemo]:
    """Reads demonstrations from ROS 1 (``.bag``) or ROS 2 (folder or ``.db3``/``.mcap``) bags.

    Parameters
    ----------
    paths : str, Path or list of them
        One bag or several; each gives one demonstration (or one per segment).
    topic : str
        The topic to read (see the module docstring for the message types).
    joints : list of str, optional
        JointState only: which joints, in which order (default: all, as published).
    child_frame, parent_frame : str, optional
        TFMessage only: the transform to follow (``child_frame`` required, ``parent_frame``
        optional to disambiguate). Leading slashes are ignored.
    rate : float, optional
        Sampling rate of the output in Hz (default: the median rate of the messages).
    segments : list of (start, end), optional
        Cut each bag into these time windows (s from the bag's first message on the topic);
        each window is one demonstration.
    time : {"header", "receive"}
        Where time stamps come from (types without a header always use the receive time).

    Returns
    -------
    list of BagDemo
        In the order of ``paths``, then of ``segments``.

    Raises
    ------
    MissingExtraError
        rosbags is not installed (``pip install 'coopdmp[ros]'``).
    InvalidArgumentError
        A bad argument: an unknown topic (the message lists the bag's topics), an unsupported
        message type, a missing ``child_frame``, unknown joint names, a bad rate or segment.
    ConfigError
        A file that is not a readable bag, a segment with fewer than 3 messages, a non-finite
        value in a message (named by time).
    """
    require("rosbags", "ros", "coopdmp.io.demos_from_bag")
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    if isinstance(paths, (str, Path)):
        paths = [paths]
    try:
        paths = [Path(p) for p in paths]
    except TypeError:
        raise InvalidArgumentError(f"paths: expected a path or a list of paths, got {paths!r}")
    if not paths:
        raise InvalidArgumentError("paths: expected at least one bag, got []")
    if not isinstance(topic, str) or not topic:
        raise InvalidArgumentError(f"topic: expected a topic name such as '/pose', got {topic!r}")
    if time not in ("header", "receive"):
        raise InvalidArgumentError(f"time: expected 'header' or 'receive', got {time!r}")
    if rate is not None:
        rate = _positive(rate, "rate")
    windows = _segments(segments)
    if joints is not None:
        if isinstance(joints, str) or not all(isinstance(j, str) for j in joints) or not joints:
            raise InvalidArgumentError(f"joints: expected a non-empty list of joint names, got {joints!r}")
        if len(set(joints)) != len(joints):
            raise InvalidArgumentError(f"joints: expected distinct names, got {list(joints)!r}")

    typestore = get_typestore(Stores.ROS2_HUMBLE)
    demos: list[BagDemo] = []
    for path in paths:
        if not path.exists():
            raise InvalidArgumentError(f"paths: expected an existing bag, got {str(path)!r} (no such file)")
        try:
            reader = AnyReader([path], default_typestore=typestore)
            reader.open()
        except Exception as err:  # rosbags raises its own hierarchy per format
            raise ConfigError(
                f"{path}: expected a ROS 1 or ROS 2 bag, got a file rosbags cannot read ({err})"
            ) from err
        try:
            demos.extend(_read(reader, path, topic, joints, child_frame, parent_frame, rate,
                               windows, time))
        finally:
            reader.close()
    return demos


def _read(reader, path, topic, joints, child_frame, parent_frame, rate, windows, time):
    connections = [c for c in reader.connections if c.topic == topic]
    if not connections:
        topics = sorted({c.topic for c in reader.connections})
        raise InvalidArgumentError(
            f"topic: expected one of the topics of {path.name} ({', '.join(topics) or 'none'}), "
            f"got {topic!r}"
        )
    msgtype = _canonical(connections[0].msgtype)
    if msgtype not in SUPPORTED:
        raise InvalidArgumentError(
            f"topic: expected a topic of type {', '.join(t.split('/')[-1] for t in SUPPORTED)}, "
            f"got {topic!r} of type {msgtype}"
        )
    if msgtype in TF_TYPES and not child_frame:
        raise InvalidArgumentError(
            f"child_frame: expected the frame to follow on the TF topic {topic!r}, got None"
        )
    if child_frame is not None:
        child_frame = child_frame.lstrip("/")
    if parent_frame is not None:
        parent_frame = parent_frame.lstrip("/")
    if (child_frame is not None or parent_frame is not None) and msgtype not in TF_TYPES:
        raise InvalidArgumentError(
            f"child_frame: expected None for a {msgtype} topic, got {child_frame or parent_frame!r}"
        )
    if joints is not None and msgtype not in JOINT_TYPES:
        raise InvalidArgumentError(f"joints: expected None for a {msgtype} topic, got {list(joints)!r}")

    stamps, ys, qs, names = [], [], [], None
    for connection, receive_ns, raw in reader.messages(connections=connections):
        try:
            msg = reader.deserialize(raw, connection.msgtype)
        except Exception as err:
            raise ConfigError(f"{path}: a message on {topic!r} cannot be decoded ({err})") from err
        sample = _sample(msg, msgtype, joints, child_frame, parent_frame)
        if sample is None:
            continue
        stamp, y, q, sample_names = sample
        if time == "receive" or stamp is None:
            stamp = int(receive_ns)
        if names is None:
            names = sample_names
        elif sample_names is not None and sample_names != names:
            raise ConfigError(f"{path}: the joints on {topic!r} change between messages")
        stamps.append(stamp)
        ys.append(y)
        qs.append(q)
    if not stamps:
        what = f"a transform to {child_frame!r}" if msgtype in TF_TYPES else "a message"
        raise ConfigError(f"{path}: expected {what} on {topic!r}, got none")
    # Seconds from the first message, computed from integer ns so that no precision is lost.
    stamps = np.asarray([s - stamps[0] for s in stamps], dtype=np.int64) * 1e-9
    ys = np.asarray(ys, dtype=float)
    has_q = qs[0] is not None
    qs = np.asarray(qs, dtype=float) if has_q else None
    bad = ~np.isfinite(ys).all(axis=1)
    if has_q:
        bad |= ~np.isfinite(qs).all(axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        raise ConfigError(
            f"{path}: expected finite values on {topic!r}, got a non-finite one at "
            f"t = {stamps[k]:.6f} s (message {k})"
        )
    if has_q:
        norm = np.linalg.norm(qs, axis=1)
        if np.any(np.abs(norm - 1.0) > 1e-3):
            k = int(np.argmax(np.abs(norm - 1.0)))
            raise ConfigError(
                f"{path}: expected unit quaternions on {topic!r} (norm within 1e-3), got norm "
                f"{norm[k]:.6g} at message {k}"
            )
        qs = qs / norm[:, None]
    # Keep strictly increasing stamps (recorders repeat or reorder stamps under load).
    keep = np.ones(len(stamps), dtype=bool)
    last = -np.inf
    for k, s in enumerate(stamps):
        if s <= last:
            keep[k] = False
        else:
            last = s
    dropped = int((~keep).sum())
    stamps, ys = stamps[keep], ys[keep]
    if has_q:
        qs = _continuous(qs[keep])
    rel = stamps - stamps[0]
    cuts = windows or [(0.0, rel[-1])]
    out = []
    for k, (a, b) in enumerate(cuts):
        inside = (rel >= a - 1e-12) & (rel <= b + 1e-12)
        if inside.sum() < MIN_SAMPLES:
            raise ConfigError(
                f"{path}: expected at least {MIN_SAMPLES} messages on {topic!r} in "
                f"{'segment ' + str(k) + ' ' if windows else ''}[{a:g}, {b:g}] s, got {int(inside.sum())}"
            )
        times = rel[inside] - rel[inside][0]
        seg_rate = rate if rate is not None else 1.0 / float(np.median(np.diff(times)))
        n = int(np.floor(times[-1] * seg_rate + 1e-9)) + 1
        grid = np.arange(n) / seg_rate
        y = np.stack([np.interp(grid, times, ys[inside][:, j]) for j in range(ys.shape[1])], axis=1)
        q = _slerp(times, qs[inside], grid) if has_q else None
        label = f"{path.name}[{a:g}:{b:g}]" if windows else path.name
        out.append(BagDemo(
            t=grid, y=y, q=q,
            names=names if names is not None else ["x", "y", "z"],
            source=label, topic=topic, msgtype=msgtype, rate=seg_rate,
            samples=int(inside.sum()), dropped=dropped, stamps=times,
        ))
    return out
