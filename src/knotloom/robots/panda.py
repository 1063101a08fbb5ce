"""The Franka Emika Panda: a 7-DOF arm with a parallel gripper.

The model comes from ``example-robot-data`` (a BSD package shipping Franka's
Apache-2.0 Panda URDF with STL collision meshes), so it loads offline; its
visual meshes are COLLADA, which MuJoCo cannot read, so only the collision
meshes are used. If ``MENAGERIE_CACHE_DIR`` holds
``franka_emika_panda/panda.xml`` it is not needed: the URDF is always used,
so that every machine gets the same arm. Limits: Franka's datasheet.

>>> PANDA.joints[0], PANDA.dofs
('panda_joint1', 7)
>>> [round(v, 4) for v in PANDA.upper[3:6]]
[-0.0698, 2.8973, 3.7525]
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from importlib import metadata
from pathlib import Path

import mujoco

from knotloom.errors import KnotloomError
from knotloom.robots.model import Robot

__all__ = ["PANDA", "SLIM_FINGER_MM", "description_dir", "spec"]

MM = 1e-3
SLIM_FINGER_MM = (8.0, 4.0)
"""The fingers' width and thickness: straight boxes as long as Franka's
fingers, the SCARA's printed fingers on a Franka Hand. Franka's are 17.6-22
mm wide, their pads 15.2 mm thick, and they flare out to 26 mm from the
centre above the pads; in a shed of rods 30 mm apart they press on the rods
(78.7 N on a rod of 4_1, measured). Fingers 12 mm wide and 8 mm thick, opening
8 mm, tied 2 of 3_1, 4_1, 7_1 and the double coin with the pair; these,
opening 4 mm (``open_margin_mm``), tie 3 of them (one run each). The inner
faces stay where they were, so the finger positions mean what they meant."""

_LINKS = tuple(f"panda_link{k}" for k in range(1, 8))

PANDA = Robot(
    name="panda",
    arm="panda",
    arms=1,
    joints=tuple(f"panda_joint{k}" for k in range(1, 8)),
    prismatic=(False,) * 7,
    lower=(-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973),
    upper=(2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973),
    velocity=(2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61),
    acceleration=(15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0),
    jerk=(7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0),
    home=(0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785),
    tool_site="tool",
    finger_joints=("panda_finger_joint1", "panda_finger_joint2"),
    gripper_open=0.04,
    gripper_closed=0.002,
    open_margin_mm=4.0,  # each finger opens to 6 mm: 12 mm between the pads
    # link1 and link2 turn about the shoulder, far above the board
    collision_geoms=tuple(f"{b}_col" for b in (*_LINKS[2:], "panda_hand")),
    reach_mm=(550.0, 500.0, 600.0, 450.0, 650.0),
)


def description_dir() -> Path:
    """Where ``example-robot-data`` keeps ``panda_description``."""
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        raise KnotloomError("the Panda needs the package example-robot-data") from None
    path = Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
    return path / "panda_description"


def spec() -> mujoco.MjSpec:
    """The Panda as a spec: base at the origin, geoms named ``<body>_col``,
    position actuators on the joints and the gripper, the site ``tool`` at
    Franka's TCP (between the fingertips, z out of the hand)."""
    root = description_dir()
    robot = ET.parse(root / "urdf" / "panda.urdf").getroot()
    # MuJoCo's extension of URDF, as an element: the mesh folder's path is data, escaped
    ext = ET.Element("mujoco")
    ET.SubElement(ext, "compiler", meshdir=str(root / "meshes" / "collision"),
                  strippath="true", discardvisual="true", fusestatic="false")  # fmt: skip
    robot.insert(0, ext)
    s = mujoco.MjSpec.from_string(ET.tostring(robot, encoding="unicode"))
    counts: dict[str, int] = {}
    for g in s.geoms:
        body = g.parent.name
        k = counts[body] = counts.get(body, 0) + 1
        g.name = f"{body}_col" if k == 1 else f"{body}_col{k}"
    for side in ("left", "right"):  # straight slim fingers: see SLIM_FINGER_MM
        for part in ("", "2", "3"):
            s.delete(s.geom(f"panda_{side}finger_col{part}"))
        pad = s.geom(f"panda_{side}finger_col4")
        top = float(pad.pos[2] + pad.size[2])  # the fingertip, 9.4 mm past the TCP
        half_y = SLIM_FINGER_MM[1] / 2 * MM
        pad.size = [SLIM_FINGER_MM[0] / 2 * MM, half_y, top / 2]
        pad.pos = [0.0, half_y if side == "left" else -half_y, top / 2]
        pad.name = f"panda_{side}finger_col"
    s.body("panda_hand_tcp").add_site(name="tool", size=[0.004, 0, 0])
    s.add_exclude(bodyname1="panda_leftfinger", bodyname2="panda_rightfinger")
    for k, name in enumerate(PANDA.joints):
        a = s.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.set_to_position(kp=400.0, kv=40.0)
        a.ctrlrange = [PANDA.lower[k], PANDA.upper[k]]
    a = s.add_actuator(
        name="gripper", target="panda_finger_joint1", trntype=mujoco.mjtTrn.mjTRN_JOINT
    )
    a.set_to_position(kp=200.0, kv=10.0)
    a.ctrlrange = [0.0, 0.04]
    return s
