"""How close the two arms of a pair come: the least distance between any geom
of one arm and any geom of the other (fingers included) over a trajectory's
samples, measured by MuJoCo's ``mj_geomDistance`` (convex hulls of the
meshes). Pairs whose bounding spheres are farther apart than
:data:`NEAR_MM` are not measured: they are farther than that.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from knotloom.robots.workcell import MM, Workcell

__all__ = ["NEAR_MM", "ArmGap", "arm_gap"]

NEAR_MM = 50.0


@dataclass(frozen=True)
class ArmGap:
    """The least distance (mm, ``inf`` for a lone arm or beyond :data:`NEAR_MM`),
    the two geoms and the sample where it happens."""

    mm: float
    geoms: tuple[str, str]
    sample: int


def _arm_geoms(cell: Workcell, arm: int, collision_only: bool) -> list[int]:
    m = cell.model
    if collision_only:
        return [m.geom(g).id for g in cell.arm_geoms(arm)]
    prefix = cell.prefixes[arm]
    return [g for g in range(m.ngeom) if (m.body(m.geom_bodyid[g]).name or "").startswith(prefix)]


def arm_gap(cell: Workcell, positions: NDArray[np.float64], collision_only: bool = False) -> ArmGap:
    """The least distance between the arms over ``positions`` (rows of every
    arm joint, in the scene's arm order); with ``collision_only``, between the
    geoms the IK keeps apart (``Robot.collision_geoms``: no fingers)."""
    r = cell.robot
    if r.arms < 2:
        return ArmGap(math.inf, ("", ""), -1)
    m = cell.model
    d = mujoco.MjData(m)
    a, b = _arm_geoms(cell, 0, collision_only), _arm_geoms(cell, 1, collision_only)
    ga, gb = np.array(a), np.array(b)
    reach = m.geom_rbound[ga][:, None] + m.geom_rbound[gb][None, :] + NEAR_MM * MM
    idx = [cell.qpos_index(k) for k in range(r.arms)]
    best, pair, at = NEAR_MM * MM, (-1, -1), -1
    for n, row in enumerate(positions):
        for k in range(r.arms):
            d.qpos[idx[k]] = row[k * r.dofs : (k + 1) * r.dofs]
        mujoco.mj_kinematics(m, d)
        centre = np.linalg.norm(d.geom_xpos[ga][:, None, :] - d.geom_xpos[gb][None, :, :], axis=2)
        for i, j in zip(*np.nonzero(centre < reach), strict=True):
            dist = mujoco.mj_geomDistance(m, d, a[i], b[j], best, None)
            if dist < best:
                best, pair, at = dist, (a[i], b[j]), n
    if at < 0:
        return ArmGap(math.inf, ("", ""), -1)
    return ArmGap(best / MM, (m.geom(pair[0]).name, m.geom(pair[1]).name), at)
