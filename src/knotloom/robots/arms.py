"""The robots by name: one front door to the arm models.

>>> ROBOTS
('scara', 'panda', 'panda-pair')
>>> robot("panda-pair").arms
2
"""

from __future__ import annotations

import dataclasses

import mujoco

from knotloom.errors import KnotInputError
from knotloom.robots import panda, scara
from knotloom.robots.model import Robot

__all__ = ["ROBOTS", "arm_spec", "robot"]

ROBOTS = ("scara", "panda", "panda-pair")
"""The robots ``knotloom trajectory --robot`` knows; ``panda-pair`` is two Pandas."""


def robot(name: str) -> Robot:
    """The robot called ``name`` (one of :data:`ROBOTS`)."""
    if name not in ROBOTS:
        raise KnotInputError(f"unknown robot {name!r}: known are {', '.join(ROBOTS)}")
    if name == "panda-pair":
        return dataclasses.replace(panda.PANDA, name=name, arms=2)
    return scara.SCARA if name == "scara" else panda.PANDA


def arm_spec(r: Robot) -> mujoco.MjSpec:
    """A fresh :class:`mujoco.MjSpec` of one arm of ``r``, its base at the origin."""
    return scara.spec() if r.arm == "scara" else panda.spec()
