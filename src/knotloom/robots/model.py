"""What knotloom knows about a robot arm: its joints, their limits and its tool.

A :class:`Robot` is a description, not a simulation: the names of the arm's
joints in its MJCF, their position limits (rad, or m for a prismatic joint),
the velocity, acceleration and jerk limits the timing keeps, the site between
the fingertips whose pose the IK drives (its z axis points out of the
gripper), and the gripper's finger joint with its open and closed (on the
cord) positions. :func:`knotloom.robots.arms.robot` names one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["Robot"]


@dataclass(frozen=True)
class Robot:
    """One robot: ``arms`` copies of one arm.

    ``lower``/``upper``/``velocity``/``acceleration``/``jerk``: one entry per
    arm joint, in ``joints`` order (rad, rad/s, ... or m, m/s, ... for a
    prismatic joint). ``prismatic``: which joints slide. ``collision_geoms``:
    the arm's geoms kept clear of the table, the fixtures and the other arm
    (the fingers are not among them: they hold the string where the plan
    says). ``reach_mm``: the distance from the base to the board's centre that
    placement tries first. ``home``: the joint positions the arm retreats to.
    ``open_margin_mm``: how far each finger opens beyond closed on the cord
    for a grasp (mm); ``None``: the simulation's default,
    :data:`knotloom.sim.control.OPEN_MARGIN_MM` (:func:`knotloom.sim.arms.open_fingers`).
    """

    name: str
    arm: str
    arms: int
    joints: tuple[str, ...]
    prismatic: tuple[bool, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    velocity: tuple[float, ...]
    acceleration: tuple[float, ...]
    jerk: tuple[float, ...]
    home: tuple[float, ...]
    tool_site: str
    finger_joints: tuple[str, ...]
    gripper_open: float
    gripper_closed: float
    collision_geoms: tuple[str, ...]
    reach_mm: tuple[float, ...]
    open_margin_mm: float | None = None

    @property
    def dofs(self) -> int:
        """The joints of one arm."""
        return len(self.joints)

    def margins(self, q: ArrayLike) -> NDArray[np.float64]:
        """How far each joint of ``q`` (rows of arm joint positions) is from its
        nearer limit: degrees for a revolute joint, mm for a prismatic one.

        >>> from knotloom.robots.scara import SCARA
        >>> SCARA.margins([[0.0, 0.0, -0.1, 0.0]]).round(1).tolist()
        [[105.0, 150.0, 100.0, 360.0]]
        """
        q = np.atleast_2d(np.asarray(q, dtype=float))
        gap = np.minimum(q - np.array(self.lower), np.array(self.upper) - q)
        scale = np.where(self.prismatic, 1000.0, 180.0 / np.pi)
        out: NDArray[np.float64] = gap * scale
        return out

    def unit(self, joint: int) -> str:
        """``mm`` or ``deg``: the unit :meth:`margins` gives joint ``joint`` in."""
        return "mm" if self.prismatic[joint] else "deg"
