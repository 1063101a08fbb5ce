"""The robot's world: the table, the plan's fixtures and the arms on their bases.

The board's origin is the world's: plan coordinates (mm) are world
coordinates, z = 0 is the table top. Rods are cylinders, supports boxes, as
the simulator builds them from ``plan.json``'s ``fixtures``, and a hold-down
is the box round its staple. Each arm is
attached at its :class:`Base` with a name prefix (``arm/``, or ``left/`` and
``right/`` for a pair), so joint ``j1`` of a lone SCARA is ``arm/j1`` in the
scene.

>>> Base(-400.0, 120.0, 0.0).text()
'(-400, 120, 0 deg)'
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from knotloom.robots.arms import arm_spec
from knotloom.robots.model import Robot

__all__ = [
    "FINGERTIP_CLEAR_MM",
    "MM",
    "TABLE_HALF_MM",
    "Base",
    "Workcell",
    "attach_arm",
    "finger_corners_mm",
    "fingertip_reach_mm",
    "prefixes",
    "workcell",
]

MM = 1e-3
TABLE_HALF_MM = 1500.0  # the table reaches past any base placement considers
#: How high over the table the fingertips stay. A hand whose fingers reach
#: past its tool holds a cord lying on the table low in its pads, so its tool
#: stays that much higher than the string point it works at.
FINGERTIP_CLEAR_MM = 1.0
_DOWN = np.diag([1.0, -1.0, -1.0])  # the tool's z straight down, its x along the board's


def finger_corners_mm(
    m: mujoco.MjModel, d: mujoco.MjData, site: int, bodies: Sequence[int]
) -> np.ndarray:
    """The corners of the finger boxes (the box geoms of ``bodies``) in the
    tool site's frame, in mm: one row per corner."""
    origin, frame = d.site_xpos[site], d.site_xmat[site].reshape(3, 3)
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
    out = [np.zeros((0, 3))]
    for g in range(m.ngeom):
        if int(m.geom_bodyid[g]) in bodies and m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            rot, half = d.geom_xmat[g].reshape(3, 3), m.geom_size[g]
            world = d.geom_xpos[g] + (signs * half) @ rot.T
            out.append((world - origin) @ frame / MM)
    return np.vstack(out)


def fingertip_reach_mm(
    m: mujoco.MjModel, d: mujoco.MjData, site: int, bodies: Sequence[int]
) -> float:
    """How far the finger boxes reach past the tool site along its z axis, in
    mm (0 when they end above it)."""
    corners = finger_corners_mm(m, d, site, bodies)
    return max(0.0, float(corners[:, 2].max())) if len(corners) else 0.0


@dataclass(frozen=True)
class Base:
    """Where an arm stands: its base frame at (``x_mm``, ``y_mm``) on the table
    top, turned ``yaw_deg`` about z from the board's x axis."""

    x_mm: float
    y_mm: float
    yaw_deg: float

    def text(self) -> str:
        return f"({self.x_mm:.0f}, {self.y_mm:.0f}, {self.yaw_deg:.0f} deg)"

    def to_json(self) -> dict[str, float]:
        return {"x": round(self.x_mm, 3), "y": round(self.y_mm, 3), "yaw": round(self.yaw_deg, 3)}


def prefixes(r: Robot) -> tuple[str, ...]:
    """The name prefix of each arm in the scene."""
    return ("arm/",) if r.arms == 1 else ("left/", "right/")


@dataclass(frozen=True, eq=False)
class Workcell:
    """The compiled scene: ``model`` has the table (geom ``table``), fixtures
    (``rod<k>``, ``support<k>``, ``holddown<k>``, numbered as in ``plan.json``)
    and the arms."""

    robot: Robot
    bases: tuple[Base, ...]
    prefixes: tuple[str, ...]
    model: mujoco.MjModel
    obstacles: tuple[str, ...]

    def joint_names(self, arm: int) -> tuple[str, ...]:
        return tuple(self.prefixes[arm] + j for j in self.robot.joints)

    def qpos_index(self, arm: int) -> np.ndarray:
        """Where arm ``arm``'s joints sit in ``qpos``."""
        m = self.model
        return np.array([m.jnt_qposadr[m.joint(j).id] for j in self.joint_names(arm)])

    def finger_index(self, arm: int) -> np.ndarray:
        names = [self.prefixes[arm] + j for j in self.robot.finger_joints]
        return np.array([self.model.jnt_qposadr[self.model.joint(j).id] for j in names])

    def site(self, arm: int) -> str:
        return self.prefixes[arm] + self.robot.tool_site

    def arm_geoms(self, arm: int) -> tuple[str, ...]:
        return tuple(self.prefixes[arm] + g for g in self.robot.collision_geoms)

    @functools.cached_property
    def _finger_corners(self) -> np.ndarray:
        m = self.model
        d = mujoco.MjData(m)
        for k in range(len(self.bases)):
            d.qpos[self.qpos_index(k)] = self.robot.home
        mujoco.mj_forward(m, d)
        names = [self.prefixes[0] + j for j in self.robot.finger_joints]
        bodies = [int(m.jnt_bodyid[m.joint(j).id]) for j in names]
        return finger_corners_mm(m, d, m.site(self.site(0)).id, bodies)

    def floor_mm(self, rotation: np.ndarray | None = None) -> float:
        """The lowest the tool goes, turned by ``rotation`` (the tool's axes
        in the world, by default straight down): the fingertips stay
        :data:`FINGERTIP_CLEAR_MM` over the table."""
        rot = _DOWN if rotation is None else np.asarray(rotation)
        below = -(self._finger_corners @ rot.T)[:, 2]
        return max(0.0, float(below.max(initial=0.0))) + FINGERTIP_CLEAR_MM

    def tool_points(self, pts: np.ndarray, rotations: Sequence[np.ndarray] = ()) -> np.ndarray:
        """Where the tool goes to work the string at ``pts``: no lower than
        :meth:`floor_mm` for any of ``rotations`` (straight down by default),
        so a cord on the table is held low in the fingers."""
        out = np.array(pts, dtype=float).reshape(-1, 3)
        floor = max(self.floor_mm(r) for r in rotations) if len(rotations) else self.floor_mm()
        out[:, 2] = np.maximum(out[:, 2], floor)
        return out


def _fixture_geoms(spec: mujoco.MjSpec, fixtures: Sequence[Mapping[str, Any]]) -> list[str]:
    names = []
    for k, f in enumerate(fixtures):
        x, y = float(f["x"]) * MM, float(f["y"]) * MM
        rad, h = float(f["radius"]) * MM, float(f["height"]) * MM
        if f.get("kind") == "rod":
            g = spec.worldbody.add_geom(
                name=f"rod{k}", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[rad, h / 2, 0]
            )
        elif f.get("kind") in ("support", "hold-down"):  # a hold-down as the box round it
            g = spec.worldbody.add_geom(
                name=f"{str(f['kind']).replace('-', '')}{k}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[rad, rad, h / 2],
            )
        else:
            continue
        g.pos = [x, y, h / 2]
        g.rgba = [0.55, 0.6, 0.68, 1]
        names.append(g.name)
    return names


def workcell(plan: Mapping[str, Any], r: Robot, bases: Sequence[Base]) -> Workcell:
    """The scene of ``plan`` (a ``plan.json`` object) with ``r``'s arms at ``bases``."""
    spec = mujoco.MjSpec()
    spec.modelname = f"knotloom_{r.name}"
    half = TABLE_HALF_MM * MM
    table = spec.worldbody.add_geom(
        name="table", type=mujoco.mjtGeom.mjGEOM_BOX, size=[half, half, 0.02], pos=[0, 0, -0.02]
    )
    table.rgba = [0.6, 0.5, 0.4, 1]
    obstacles = ["table", *_fixture_geoms(spec, plan.get("fixtures", []))]
    names = prefixes(r)
    for base, prefix in zip(bases, names, strict=True):
        attach_arm(spec, arm_spec(r), base, prefix)
    return Workcell(r, tuple(bases), names, spec.compile(), tuple(obstacles))


def attach_arm(spec: mujoco.MjSpec, arm: mujoco.MjSpec, base: Base, prefix: str) -> None:
    """Attach ``arm`` to ``spec``'s world at ``base`` (on the table, turned by its
    yaw about z), its names prefixed by ``prefix``."""
    yaw = math.radians(base.yaw_deg)
    frame = spec.worldbody.add_frame(
        pos=[base.x_mm * MM, base.y_mm * MM, 0.0],
        quat=[math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)],
    )
    spec.attach(arm, prefix=prefix, frame=frame)
