"""The SCARA: a 4-DOF arm of the Adept Cobra s600 class, the paper's robot.

Its MJCF (``assets/scara.xml``) is written from the published kinematics:
links of 325 and 275 mm about z, a 210 mm quill, a wrist roll, and a parallel
gripper. The acceleration and jerk limits are not on the datasheet: we take
each joint to reach its top speed in 0.25 s and its top acceleration in 0.1 s.
The gripper is ours: slim printed fingers (4 mm thick, 8 mm wide pads) that
close to 5 mm apart on the 4 mm cord and open only 4 mm more each for a grasp
(``open_margin_mm``), so they come down beside a cord lying 10 mm from a rod.

>>> SCARA.joints, SCARA.prismatic
(('j1', 'j2', 'j3', 'j4'), (False, False, True, False))
>>> round(math.degrees(SCARA.upper[0]), 1), round(SCARA.velocity[2], 2)
(105.0, 1.1)
"""

from __future__ import annotations

import math
from importlib import resources

import mujoco

from knotloom.robots.model import Robot

__all__ = ["SCARA", "spec"]

_V = (math.radians(386), math.radians(720), 1.1, math.radians(1200))

SCARA = Robot(
    name="scara",
    arm="scara",
    arms=1,
    joints=("j1", "j2", "j3", "j4"),
    prismatic=(False, False, True, False),
    lower=(math.radians(-105), math.radians(-150), -0.21, math.radians(-360)),
    upper=(math.radians(105), math.radians(150), 0.0, math.radians(360)),
    velocity=_V,
    acceleration=tuple(4 * v for v in _V),
    jerk=tuple(40 * v for v in _V),
    home=(0.0, math.radians(90), -0.03, math.radians(-90)),
    tool_site="tool",
    finger_joints=("finger1", "finger2"),
    gripper_open=0.02,
    gripper_closed=0.0005,
    collision_geoms=("quill_col", "wrist_col", "palm_col"),
    reach_mm=(420.0, 360.0, 480.0, 300.0, 540.0),
    open_margin_mm=4.0,  # each finger opens to 4.5 mm: 13 mm between the pads
)


def spec() -> mujoco.MjSpec:
    """The SCARA's MJCF as a spec, base at the origin, the tool site ``tool``."""
    text = resources.files("knotloom.robots").joinpath("assets", "scara.xml").read_text("utf-8")
    return mujoco.MjSpec.from_string(text)
