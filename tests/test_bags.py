"""Demonstrations from ROS bags: bags written here with rosbags itself (ROS 1 and ROS 2), read back
with coopdmp.io.demos_from_bag, compared with the analytic movement that was recorded.

The recorded movement: position p(t) = (0.3 t, 0.2 sin(2 t), 0.1 t^2) m, orientation a rotation by
theta(t) = 0.8 t rad about z, i.e. q = (cos(theta/2), 0, 0, sin(theta/2)) in (w, x, y, z), with the
sign of every third quaternion flipped as recorders do. Linear interpolation of a smooth signal
sampled every h has error at most h^2 max|p''| / 8; that bounds the resampling error below.
"""

from __future__ import annotations

import numpy as np
import pytest

from rosbags.rosbag1 import Writer as Writer1  # noqa: E402
from rosbags.rosbag2 import Writer as Writer2  # noqa: E402
from rosbags.typesys import Stores, get_types_from_msg, get_typestore  # noqa: E402

import coopdmp  # noqa: E402
from coopdmp.io import BagDemo, demos_from_bag  # noqa: E402

ROS2 = get_typestore(Stores.ROS2_HUMBLE)
ROS1 = get_typestore(Stores.ROS1_NOETIC)
# Noetic's store has no tf2_msgs; a ROS 1 bag carries its definitions, so register it to write one.
ROS1.register(get_types_from_msg("geometry_msgs/TransformStamped[] transforms", "tf2_msgs/msg/TFMessage"))
T0_NS = 1_700_000_000_250_000_000  # the recording's start, Unix time in ns


def position(t):
    t = np.asarray(t, dtype=float)
    return np.stack([0.3 * t, 0.2 * np.sin(2 * t), 0.1 * t**2], axis=-1)


def quaternion(t):
    th = 0.8 * np.asarray(t, dtype=float)
    z = np.zeros_like(th)
    return np.stack([np.cos(th / 2), z, z, np.sin(th / 2)], axis=-1)


def ns(t):
    """Unix time in integer ns of t s after the start (floats of Unix seconds keep only 0.2 us)."""
    return T0_NS + int(round(t * 1e9))


def stamp(store, t):
    sec, nsec = divmod(ns(t), 1_000_000_000)
    return store.types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec)


def header(store, t, frame="world"):
    H = store.types["std_msgs/msg/Header"]
    if "seq" in H.__dataclass_fields__:
        return H(seq=0, stamp=stamp(store, t), frame_id=frame)
    return H(stamp=stamp(store, t), frame_id=frame)


def pose_msg(store, t, flip):
    ty = store.types
    p, q = position(t), quaternion(t) * (-1.0 if flip else 1.0)
    return ty["geometry_msgs/msg/PoseStamped"](
        header=header(store, t),
        pose=ty["geometry_msgs/msg/Pose"](
            position=ty["geometry_msgs/msg/Point"](x=p[0], y=p[1], z=p[2]),
            orientation=ty["geometry_msgs/msg/Quaternion"](x=q[1], y=q[2], z=q[3], w=q[0]),
        ),
    )


def point_msg(store, t):
    ty = store.types
    p = position(t)
    return ty["geometry_msgs/msg/PointStamped"](
        header=header(store, t), point=ty["geometry_msgs/msg/Point"](x=p[0], y=p[1], z=p[2])
    )


def joint_msg(store, t):
    return store.types["sensor_msgs/msg/JointState"](
        header=header(store, t),
        name=["shoulder", "elbow", "wrist"],
        position=np.array([np.sin(t), 0.5 * t, -t**2]),
        velocity=np.zeros(3),
        effort=np.zeros(3),
    )


def tf_msg(store, t):
    ty = store.types
    transforms = []
    for child, offset in (("tool", 0.0), ("camera", 5.0)):
        p, q = position(t) + offset, quaternion(t)
        transforms.append(ty["geometry_msgs/msg/TransformStamped"](
            header=header(store, t, "base"),
            child_frame_id=child,
            transform=ty["geometry_msgs/msg/Transform"](
                translation=ty["geometry_msgs/msg/Vector3"](x=p[0], y=p[1], z=p[2]),
                rotation=ty["geometry_msgs/msg/Quaternion"](x=q[1], y=q[2], z=q[3], w=q[0]),
            ),
        ))
    return ty["tf2_msgs/msg/TFMessage"](transforms=transforms)


MESSAGES = {
    "/pose": ("geometry_msgs/msg/PoseStamped", lambda s, t, k: pose_msg(s, t, k % 3 == 2)),
    "/point": ("geometry_msgs/msg/PointStamped", lambda s, t, k: point_msg(s, t)),
    "/joint_states": ("sensor_msgs/msg/JointState", lambda s, t, k: joint_msg(s, t)),
    "/tf": ("tf2_msgs/msg/TFMessage", lambda s, t, k: tf_msg(s, t)),
}


def write_bag(path, ros, times, topics=tuple(MESSAGES), receive_offset=0.0, make=None):
    """A bag with the given topics sampled at ``times`` (s from T0)."""
    store = ROS1 if ros == 1 else ROS2
    make = make or {}
    if ros == 1:
        writer, serialize = Writer1(path), store.serialize_ros1
    else:
        writer, serialize = Writer2(path, version=9), store.serialize_cdr
    with writer:
        conns = {
            topic: writer.add_connection(topic, MESSAGES[topic][0], typestore=store)
            for topic in topics
        }
        for k, t in enumerate(times):
            for topic in topics:
                msgtype, default = MESSAGES[topic]
                msg = make.get(topic, default)(store, t, k)
                receive = ns(t + receive_offset)
                writer.write(conns[topic], receive, serialize(msg, msgtype))
    return path


def uneven_times(n=400, duration=2.0, seed=3):
    """Stamps with jitter, as a real recorder gives: mean period duration / n, +-30 %."""
    rng = np.random.default_rng(seed)
    steps = (duration / n) * (1.0 + 0.3 * rng.uniform(-1, 1, n))
    return np.concatenate([[0.0], np.cumsum(steps)])


@pytest.fixture(params=[1, 2], ids=["ros1", "ros2"])
def bag(request, tmp_path):
    times = uneven_times()
    name = "take.bag" if request.param == 1 else "take"
    return write_bag(tmp_path / name, request.param, times), times


def test_pose_topic_positions_and_quaternions_match_the_recording(bag):
    path, times = bag
    (demo,) = demos_from_bag(path, topic="/pose", rate=200.0)
    assert isinstance(demo, BagDemo)
    assert demo.msgtype == "geometry_msgs/msg/PoseStamped"
    assert demo.rate == 200.0
    np.testing.assert_allclose(np.diff(demo.t), 1 / 200.0, rtol=0, atol=1e-12)
    assert demo.t[0] == 0.0 and demo.t[-1] <= times[-1] + 1e-9
    assert demo.samples == len(times) and demo.dropped == 0
    # Linear interpolation error <= h^2 max|p''| / 8 with h the longest recorded period.
    h = np.diff(times).max()
    bound = h**2 * max(0.8, 0.2) / 8 + 1e-9  # max |p''| over the axes: 0.8 (y), 0.2 (z)
    assert np.abs(demo.y - position(demo.t)).max() <= bound
    # (w, x, y, z), sign-continuous (the flips undone), slerp exact for a rotation about one axis.
    np.testing.assert_allclose(demo.q, quaternion(demo.t), atol=1e-9)
    assert np.all(np.sum(demo.q[1:] * demo.q[:-1], axis=1) > 0)
    np.testing.assert_allclose(np.linalg.norm(demo.q, axis=1), 1.0, atol=1e-12)


def test_default_rate_is_the_median_message_rate(bag):
    path, times = bag
    (demo,) = demos_from_bag(path, topic="/point")
    assert demo.q is None and demo.names == ["x", "y", "z"]
    assert demo.rate == pytest.approx(1.0 / np.median(np.diff(times)), rel=1e-6)


def test_joint_states_in_the_requested_order(bag):
    path, _ = bag
    (demo,) = demos_from_bag(path, topic="/joint_states", joints=["wrist", "shoulder"], rate=100)
    assert demo.names == ["wrist", "shoulder"]
    t = demo.t
    np.testing.assert_allclose(demo.y[:, 1], np.sin(t), atol=2e-4)
    np.testing.assert_allclose(demo.y[:, 0], -t**2, atol=2e-4)


def test_tf_follows_the_child_frame(bag):
    path, _ = bag
    (tool,) = demos_from_bag(path, topic="/tf", child_frame="tool", rate=100)
    (cam,) = demos_from_bag(path, topic="/tf", child_frame="/camera", parent_frame="base", rate=100)
    np.testing.assert_allclose(cam.y - tool.y, 5.0, atol=1e-12)
    np.testing.assert_allclose(tool.q, quaternion(tool.t), atol=1e-9)


def test_several_bags_and_segments(tmp_path):
    a = write_bag(tmp_path / "a.bag", 1, uneven_times(seed=1), topics=("/pose",))
    b = write_bag(tmp_path / "b", 2, uneven_times(seed=2), topics=("/pose",))
    demos = demos_from_bag([a, b], topic="/pose", rate=100)
    assert [d.source for d in demos] == ["a.bag", "b"]
    parts = demos_from_bag(b, topic="/pose", rate=100, segments=[(0.0, 0.8), (1.0, 1.9)])
    assert [p.source for p in parts] == ["b[0:0.8]", "b[1:1.9]"]
    # Each segment starts at its own t = 0 and holds the movement of its window: x = 0.3 t_abs,
    # so the first sample of the second window was recorded at or just after 1.0 s.
    assert parts[1].t[0] == 0.0
    t_first = parts[1].y[0, 0] / 0.3
    assert 1.0 - 1e-9 <= t_first <= 1.0 + np.diff(uneven_times(seed=2)).max()
    t_last = parts[1].stamps[-1] + t_first
    assert t_last <= 1.9 + 1e-9


def test_receive_time_is_used_when_asked(tmp_path):
    path = write_bag(tmp_path / "late", 2, uneven_times(), topics=("/pose",), receive_offset=0.5)
    (by_header,) = demos_from_bag(path, topic="/pose", rate=100)
    (by_receive,) = demos_from_bag(path, topic="/pose", rate=100, time="receive")
    # A constant delay changes nothing once t starts at 0.
    np.testing.assert_allclose(by_header.y, by_receive.y, atol=1e-9)


def test_out_of_order_stamps_are_dropped_and_counted(tmp_path):
    times = uneven_times(n=100)
    times = np.insert(times, 50, times[40])  # a repeated, out-of-order stamp
    path = write_bag(tmp_path / "jitter", 2, times, topics=("/point",))
    (demo,) = demos_from_bag(path, topic="/point", rate=100)
    assert demo.dropped == 1 and demo.samples == len(times) - 1


def test_a_bag_demo_is_ready_for_fit(bag):
    path, _ = bag
    (demo,) = demos_from_bag(path, topic="/pose", rate=250)
    dmp = coopdmp.DiscreteDMP(n_dims=3, n_basis=40)
    dmp.fit(demo.t, demo.y)
    roll = dmp.rollout(dt=1 / 250, duration=demo.t[-1])
    n = min(len(roll.x), len(demo.y))
    span = np.ptp(demo.y, axis=0).max()
    assert np.sqrt(np.mean((roll.x[:n] - demo.y[:n]) ** 2)) / span < 0.01


# --- errors -------------------------------------------------------------------------------------


def test_unknown_topic_lists_the_bag_topics(bag):
    path, _ = bag
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"topic: expected one of the topics .*"
                       r"/joint_states, /point, /pose, /tf\), got '/nope'"):
        demos_from_bag(path, topic="/nope")


def test_tf_without_child_frame_and_unknown_frame(bag):
    path, _ = bag
    with pytest.raises(coopdmp.InvalidArgumentError, match="child_frame: expected the frame"):
        demos_from_bag(path, topic="/tf")
    with pytest.raises(coopdmp.ConfigError, match="expected a transform to 'gripper'"):
        demos_from_bag(path, topic="/tf", child_frame="gripper")
    with pytest.raises(coopdmp.InvalidArgumentError, match="child_frame: expected None for a"):
        demos_from_bag(path, topic="/pose", child_frame="tool")


def test_unknown_joint_names_the_joint(bag):
    path, _ = bag
    with pytest.raises(coopdmp.InvalidArgumentError, match="joints: expected names .*got 'knee'"):
        demos_from_bag(path, topic="/joint_states", joints=["elbow", "knee"])
    with pytest.raises(coopdmp.InvalidArgumentError, match="joints: expected None for a"):
        demos_from_bag(path, topic="/pose", joints=["elbow"])


def test_bad_files(tmp_path):
    with pytest.raises(coopdmp.InvalidArgumentError, match="no such file"):
        demos_from_bag(tmp_path / "missing.bag", topic="/pose")
    garbage = tmp_path / "garbage.bag"
    garbage.write_bytes(b"#ROSBAG V2.0\n" + bytes(range(256)) * 8)
    with pytest.raises(coopdmp.ConfigError, match="expected a ROS 1 or ROS 2 bag"):
        demos_from_bag(garbage, topic="/pose")
    text = tmp_path / "notes.txt"
    text.write_text("not a bag")
    with pytest.raises(coopdmp.ConfigError, match="expected a ROS 1 or ROS 2 bag"):
        demos_from_bag(text, topic="/pose")


def test_too_few_messages_and_non_finite_values(tmp_path):
    short = write_bag(tmp_path / "short", 2, [0.0, 0.01], topics=("/point",))
    with pytest.raises(coopdmp.ConfigError, match="expected at least 3 messages"):
        demos_from_bag(short, topic="/point")
    nan_at = 0.5

    def broken(store, t, k):
        msg = point_msg(store, t)
        if abs(t - nan_at) < 1e-12:
            msg.point.x = float("nan")
        return msg

    times = np.linspace(0.0, 1.0, 11)
    path = write_bag(tmp_path / "nan", 2, times, topics=("/point",), make={"/point": broken})
    with pytest.raises(coopdmp.ConfigError, match=r"non-finite one at t = 0.500000 s \(message 5\)"):
        demos_from_bag(path, topic="/point")


def test_non_unit_quaternion_is_refused(tmp_path):
    def scaled(store, t, k):
        msg = pose_msg(store, t, False)
        if k == 4:
            msg.pose.orientation.w *= 1.5
        return msg

    path = write_bag(tmp_path / "q", 2, np.linspace(0, 1, 10), topics=("/pose",), make={"/pose": scaled})
    with pytest.raises(coopdmp.ConfigError, match="expected unit quaternions .* at message 4"):
        demos_from_bag(path, topic="/pose")


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(rate=0.0), "rate: expected a positive finite number, got 0.0"),
        (dict(rate=float("nan")), "rate: expected a positive finite number"),
        (dict(rate=True), "rate: expected a positive number, got True"),
        (dict(segments=[(1.0, 0.5)]), r"segments\[0\]: expected 0 <= start < end"),
        (dict(segments=[]), "segments: expected at least one"),
        (dict(segments=[(0.0,)]), r"segments\[0\]: expected a \(start, end\) pair"),
        (dict(time="wall"), "time: expected 'header' or 'receive', got 'wall'"),
        (dict(joints="elbow"), "joints: expected a non-empty list"),
        (dict(joints=["elbow", "elbow"]), "joints: expected distinct names"),
    ],
)
def test_bad_arguments_are_named(bag, kwargs, match):
    path, _ = bag
    with pytest.raises(coopdmp.InvalidArgumentError, match=match):
        demos_from_bag(path, topic="/pose", **kwargs)


def test_bad_paths_and_topic_arguments(bag):
    path, _ = bag
    with pytest.raises(coopdmp.InvalidArgumentError, match="paths: expected at least one bag"):
        demos_from_bag([], topic="/pose")
    with pytest.raises(coopdmp.InvalidArgumentError, match="topic: expected a topic name"):
        demos_from_bag(path, topic="")
