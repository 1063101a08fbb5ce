"""Jerk-limited timing with ruckig, one segment at a time.

The community ruckig computes a trajectory between two states; intermediate
waypoints need Ruckig Pro or its cloud service (the network), which knotloom
never uses. So every segment starts and ends at rest:

- :func:`joint_move`: a time-optimal, synchronised move of all joints from
  one position to another within the robot's velocity, acceleration and jerk
  limits (times :data:`JOINT_FRACTION`);
- :func:`path_move`: the tool along a path of IK solutions: ruckig times the
  path's length ``s`` (mm) under the tool's limits :data:`TOOL_SPEED_MM_S`,
  :data:`TOOL_ACCEL_MM_S2`, :data:`TOOL_JERK_MM_S3`, its speed capped so that
  no joint exceeds its velocity limit, and the joints follow the solutions
  interpolated linearly in ``s``: between two solutions a joint never leaves
  the range they span, so it keeps its position limits too.

Both are sampled every :data:`SAMPLE_S` seconds, the end included.

>>> import numpy as np
>>> t, q, v = path_move(np.array([0.0, 10.0]), np.array([[0.0], [1.0]]), np.array([2.0]))
>>> round(float(q[-1, 0]), 6), bool(np.abs(v).max() <= 2.0)
(1.0, True)
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from ruckig import InputParameter, Result, Ruckig, Trajectory

from knotloom.errors import KnotloomError

__all__ = [
    "JOINT_FRACTION",
    "SAMPLE_S",
    "TOOL_ACCEL_MM_S2",
    "TOOL_JERK_MM_S3",
    "TOOL_SPEED_MM_S",
    "Samples",
    "joint_move",
    "path_move",
]

Array = NDArray[np.float64]
Samples = tuple[Array, Array, Array]
"""Times (s, from 0), positions and velocities: one row per time."""

SAMPLE_S = 0.02
JOINT_FRACTION = 0.5  # free moves run at half the datasheet's limits
TOOL_SPEED_MM_S = 50.0  # the simulator's hand averages 35 mm/s on a pass
TOOL_ACCEL_MM_S2 = 250.0
TOOL_JERK_MM_S3 = 2500.0


def _ruckig(
    a: Sequence[float],
    b: Sequence[float],
    v: Sequence[float],
    acc: Sequence[float],
    jerk: Sequence[float],
) -> Trajectory:
    n = len(a)
    ip = InputParameter(n)
    ip.current_position, ip.target_position = list(a), list(b)
    ip.current_velocity = ip.current_acceleration = [0.0] * n
    ip.target_velocity = ip.target_acceleration = [0.0] * n
    ip.max_velocity, ip.max_acceleration, ip.max_jerk = list(v), list(acc), list(jerk)
    traj = Trajectory(n)
    result = Ruckig(n).calculate(ip, traj)
    if result not in (Result.Working, Result.Finished):
        raise KnotloomError(f"ruckig could not time a segment: {result}")
    return traj


def _times(duration: float) -> Array:
    t = np.arange(0.0, duration, SAMPLE_S)
    return np.append(t, duration) if duration - t[-1] > 1e-9 or len(t) == 1 else t


def joint_move(
    q0: Array,
    q1: Array,
    velocity: Sequence[float],
    acceleration: Sequence[float],
    jerk: Sequence[float],
) -> Samples:
    """From ``q0`` to ``q1`` at rest at both ends."""
    f = JOINT_FRACTION
    traj = _ruckig(
        q0.tolist(),
        q1.tolist(),
        [f * x for x in velocity],
        [f * x for x in acceleration],
        [f * x for x in jerk],
    )
    t = _times(max(float(traj.duration), 0.0))
    pos, vel = [], []
    for ti in t:
        p, v, _ = traj.at_time(float(ti))
        pos.append(p)
        vel.append(v)
    pos[-1] = q1.tolist()  # ruckig lands within ~1e-6
    vel[-1] = [0.0] * len(q0)
    return t, np.array(pos, dtype=float), np.array(vel, dtype=float)


def path_move(s: Array, q: Array, velocity: Array) -> Samples:
    """Along IK solutions ``q`` (rows) at path lengths ``s`` (mm, increasing)."""
    ds = np.diff(s)
    keep = np.concatenate([[True], ds > 1e-9])
    s, q = s[keep], q[keep]
    if len(s) < 2:
        return np.zeros(1), q[:1].copy(), np.zeros((1, q.shape[1]))
    slope = np.diff(q, axis=0) / np.diff(s)[:, None]  # dq/ds on each piece
    steep = np.abs(slope).max(axis=0)
    cap = np.min(np.where(steep > 0, np.asarray(velocity) / np.maximum(steep, 1e-300), np.inf))
    vmax = min(TOOL_SPEED_MM_S, 0.95 * float(cap))
    traj = _ruckig([0.0], [float(s[-1] - s[0])], [vmax], [TOOL_ACCEL_MM_S2], [TOOL_JERK_MM_S3])
    t = _times(float(traj.duration))
    along = np.empty(len(t))
    speed = np.empty(len(t))
    for i, ti in enumerate(t):
        p, v, _ = traj.at_time(float(ti))
        along[i], speed[i] = p[0], v[0]
    along = np.clip(along + s[0], s[0], s[-1])
    along[-1] = s[-1]
    speed[-1] = 0.0
    piece = np.clip(np.searchsorted(s, along, side="right") - 1, 0, len(s) - 2)
    u = (along - s[piece]) / (s[piece + 1] - s[piece])
    pos = q[piece] + u[:, None] * (q[piece + 1] - q[piece])
    vel = slope[piece] * np.clip(speed, 0.0, None)[:, None]
    return t, pos, vel
