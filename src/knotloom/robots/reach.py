"""Where an arm reaches on the table: its reachable area at one height, and
the joint-limit margin at each plan waypoint, for the reach map picture.

The area is sampled on a polar grid about the base (every
:data:`STEP_DEG` degrees and :data:`STEP_MM` mm). A cell is *reached* when
the tool can stand there at the height asked for, pointing straight down
with its x axis along the base's x axis (the IK's target orientation); its
value is then the least joint margin there (:meth:`Robot.margins`: degrees,
or mm for a sliding joint), negative where the arm does not reach.

- The SCARA is solved in closed form: radius ``r`` from the shoulder gives
  the elbow ``q2 = ±acos((r² - a² - b²) / 2ab)`` (a = 325, b = 275 mm), the
  shoulder follows from the azimuth, the quill from the height, and the
  better of the two elbows is kept: an annulus (163 to 600 mm at J2's
  ±150°) cut to the sector J1's ±105° allows.
- The Panda is solved numerically, without collisions: damped least squares
  on MuJoCo's site Jacobian with a pull toward the home posture in the null
  space, marching along each ray outward and inward from a start radius,
  each point warm-started from the last. A ray stops at its first miss, so
  a hole inside the area would not show; the whole area costs ~0.3 s. With
  the tool's x axis held along the base's x, joint 7's ±166° cuts the area
  on the base's left (the arm would have to turn its wrist too far).

>>> from knotloom.robots.scara import SCARA
>>> inner, outer = scara_radii(SCARA)
>>> round(inner), round(outer)
(163, 600)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from knotloom.robots.arms import arm_spec
from knotloom.robots.ik import tool_rotation
from knotloom.robots.model import Robot
from knotloom.robots.workcell import MM, Base, Workcell

__all__ = [
    "STEP_DEG",
    "STEP_MM",
    "ReachArea",
    "reach_area",
    "scara_radii",
    "waypoint_margins",
]

Array = NDArray[np.float64]

STEP_DEG = 10.0
STEP_MM = 25.0
_MAX_MM = 1000.0
_SCARA_LINKS_MM = (325.0, 275.0)
_SCARA_TOOL_TOP_MM = 205.0  # the tool's height above the mount with the quill up (J3 = 0)


@dataclass(frozen=True, eq=False)
class ReachArea:
    """One arm's reach at height ``z_mm``: ``x``/``y`` (mm, board frame) of a
    polar grid about ``base``, one row per azimuth (the first repeated last,
    so the ring closes), and ``margin`` there (deg or mm; -1 unreached)."""

    base: Base
    z_mm: float
    x: Array
    y: Array
    margin: Array
    seconds: float


def scara_radii(r: Robot) -> tuple[float, float]:
    """The SCARA's least and greatest reach from the shoulder axis (mm)."""
    a, b = _SCARA_LINKS_MM
    q2 = max(abs(r.lower[1]), abs(r.upper[1]))
    return math.sqrt(a * a + b * b + 2 * a * b * math.cos(q2)), a + b


def _grid(base: Base) -> tuple[Array, Array, Array, Array]:
    az = np.radians(np.arange(-180.0, 180.0 - STEP_DEG / 2, STEP_DEG))
    rad = np.arange(STEP_MM, _MAX_MM + STEP_MM / 2, STEP_MM)
    world = az[:, None] + math.radians(base.yaw_deg)
    x = base.x_mm + rad[None, :] * np.cos(world)
    y = base.y_mm + rad[None, :] * np.sin(world)
    return az, rad, x, y


def _scara_margins(r: Robot, az: Array, rad: Array, z_mm: float) -> Array:
    a, b = _SCARA_LINKS_MM
    c2 = (rad**2 - a * a - b * b) / (2 * a * b)
    inside = np.abs(c2) <= 1.0
    out = np.full((len(az), len(rad)), -1.0)
    j3 = (z_mm - _SCARA_TOOL_TOP_MM) * MM  # the quill's travel for this height
    for sign in (1.0, -1.0):
        q2 = sign * np.arccos(np.clip(c2, -1.0, 1.0))
        q1 = az[:, None] - np.arctan2(b * np.sin(q2), a + b * np.cos(q2))[None, :]
        q1 = (q1 + math.pi) % (2 * math.pi) - math.pi
        q = np.stack(
            [q1, np.broadcast_to(q2, q1.shape), np.full(q1.shape, j3), np.zeros(q1.shape)],
            axis=-1,
        )
        m = r.margins(q.reshape(-1, 4)).reshape(*q1.shape, 4)[..., :3].min(axis=-1)
        out = np.maximum(out, np.where(inside[None, :] & (m >= 0), m, -1.0))
    return out


class _Dls:
    """Damped least squares on one arm alone, its base at the origin."""

    def __init__(self, r: Robot) -> None:
        self.r = r
        self.m = arm_spec(r).compile()
        self.d = mujoco.MjData(self.m)
        m = self.m
        self.qadr = np.array([m.jnt_qposadr[m.joint(j).id] for j in r.joints])
        self.dadr = np.array([m.jnt_dofadr[m.joint(j).id] for j in r.joints])
        self.site = m.site(r.tool_site).id
        self.lo, self.hi = np.array(r.lower), np.array(r.upper)
        self.home = np.array(r.home)
        self.rot = tool_rotation(0.0)
        self.jp = np.zeros((3, m.nv))
        self.jr = np.zeros((3, m.nv))
        self.damping = 1e-4 * np.eye(6)

    def solve(self, p: Array, q: Array, iterations: int) -> Array | None:
        m, d = self.m, self.d
        q = q.copy()
        for _ in range(iterations):
            d.qpos[self.qadr] = q
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            rot = d.site_xmat[self.site].reshape(3, 3)
            ep = p - d.site_xpos[self.site]
            a, b = rot, self.rot  # half the sum of the columns' cross products
            er = 0.5 * np.array(
                [
                    (a[1] * b[2] - a[2] * b[1]).sum(),
                    (a[2] * b[0] - a[0] * b[2]).sum(),
                    (a[0] * b[1] - a[1] * b[0]).sum(),
                ]
            )
            if np.linalg.norm(ep) < 0.5 * MM and np.linalg.norm(er) < 2e-3:
                return q
            mujoco.mj_jacSite(m, d, self.jp, self.jr, self.site)
            jac = np.vstack([self.jp[:, self.dadr], 0.2 * self.jr[:, self.dadr]])
            e = np.concatenate([ep, 0.2 * er])
            pinv = jac.T @ np.linalg.inv(jac @ jac.T + self.damping)
            pull = 0.2 * (self.home - q)
            dq = pinv @ (e - jac @ pull) + pull  # the pull toward home in the null space
            step = np.abs(dq).max()
            if step > 0.3:
                dq *= 0.3 / step
            q = np.clip(q + dq, self.lo, self.hi)
        return None


def _panda_margins(r: Robot, az: Array, rad: Array, z_mm: float) -> Array:
    ik = _Dls(r)
    out = np.full((len(az), len(rad)), -1.0)
    start = int(np.searchsorted(rad, 450.0))
    seed = ik.home.copy()
    for i, a in enumerate(az):
        for way in (1, -1):
            j, q, first = start if way > 0 else start - 1, seed, True
            while 0 <= j < len(rad):
                p = np.array([rad[j] * math.cos(a), rad[j] * math.sin(a), z_mm]) * MM
                found = ik.solve(p, q, 150 if first else 25)
                if found is None:
                    if not first:
                        break
                else:
                    q = found
                    out[i, j] = float(r.margins(q).min())
                    if first and way > 0:
                        seed = q
                first = False
                j += way
    return out


def reach_area(r: Robot, base: Base, z_mm: float) -> ReachArea:
    """Where the arm of ``r`` at ``base`` reaches at height ``z_mm``, tool down."""
    import time

    start = time.perf_counter()
    az, rad, x, y = _grid(base)
    if r.arm == "scara":
        margin = _scara_margins(r, az, rad, z_mm)
    else:
        margin = _panda_margins(r, az, rad, z_mm)
    ring = np.r_[np.arange(len(az)), 0]  # close the ring: the first azimuth again
    return ReachArea(base, z_mm, x[ring], y[ring], margin[ring], time.perf_counter() - start)


def waypoint_margins(
    cell: Workcell, positions: Array, waypoints_mm: Array | Sequence[Sequence[float]]
) -> tuple[Array, Array, Array]:
    """For each waypoint: the least joint margin of the arm whose tool passes
    nearest to it in the sampled trajectory (``positions``: rows of every arm
    joint, in the scene's arm order): that arm's joint margins (one row per
    waypoint, :meth:`Robot.margins`), which arm it is, and how near (mm) it
    passes to where the tool works that point (:meth:`Workcell.tool_points`)."""
    r = cell.robot
    m = cell.model
    d = mujoco.MjData(m)
    wp = cell.tool_points(np.asarray(waypoints_mm, dtype=float))  # where the tool works each
    best = np.full(len(wp), np.inf)
    margin = np.zeros((len(wp), r.dofs))
    arm_of = np.zeros(len(wp), dtype=int)
    idx = [cell.qpos_index(a) for a in range(r.arms)]
    rows = np.unique(np.round(positions, 6), axis=0)
    for row in rows:
        for a in range(r.arms):
            d.qpos[idx[a]] = row[a * r.dofs : (a + 1) * r.dofs]
        mujoco.mj_kinematics(m, d)
        for a in range(r.arms):
            tool = d.site(cell.site(a)).xpos / MM
            gap = np.linalg.norm(wp - tool, axis=1)
            closer = gap < best
            if closer.any():
                q = row[a * r.dofs : (a + 1) * r.dofs]
                best[closer] = gap[closer]
                margin[closer] = r.margins(q)[0]
                arm_of[closer] = a
    return margin, arm_of, best
