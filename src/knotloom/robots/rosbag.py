"""The trajectory as a ROS 2 bag (``rosbags``: no ROS install needed).

One ``trajectory_msgs/msg/JointTrajectory`` per arm phase on the topic
:data:`TOPIC`, stamped at the phase's start; its ``joint_names`` are the
trajectory's joints and then the grippers' finger joints, each point's
``time_from_start`` counts from the phase's start. The bag is sqlite3 (the
default storage of ROS 2 Humble), version 9.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from knotloom.robots.trajectory import Trajectory

__all__ = ["TOPIC", "write_rosbag"]

TOPIC = "/knotloom/joint_trajectory"


def write_rosbag(path: Path, t: Trajectory) -> None:
    """Write the bag directory ``path``, which must not exist."""
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    types = store.types
    jt, point = (
        types["trajectory_msgs/msg/JointTrajectory"],
        types["trajectory_msgs/msg/JointTrajectoryPoint"],
    )
    header, stamp, duration = (
        types["std_msgs/msg/Header"],
        types["builtin_interfaces/msg/Time"],
        types["builtin_interfaces/msg/Duration"],
    )
    names = [*t.joint_names, *t.gripper_names]
    with Writer(path, version=9) as writer:
        conn = writer.add_connection(TOPIC, jt.__msgtype__, typestore=store)
        for ph in t.phases:
            t0 = float(ph.times[0])
            grip_v = (
                np.gradient(ph.gripper, ph.times, axis=0) if len(ph.times) > 1 else ph.gripper * 0
            )
            points = []
            for i, ti in enumerate(ph.times):
                rel = round((float(ti) - t0) * 1e9)
                points.append(
                    point(
                        positions=np.concatenate([ph.positions[i], ph.gripper[i]]),
                        velocities=np.concatenate([ph.velocities[i], grip_v[i]]),
                        accelerations=np.zeros(0),
                        effort=np.zeros(0),
                        time_from_start=duration(sec=rel // 10**9, nanosec=rel % 10**9),
                    )
                )
            ns = round(t0 * 1e9)
            msg = jt(
                header=header(stamp=stamp(sec=ns // 10**9, nanosec=ns % 10**9), frame_id="board"),
                joint_names=names,
                points=points,
            )
            writer.write(conn, ns, store.serialize_cdr(msg, jt.__msgtype__))
