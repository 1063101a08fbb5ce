"""The tying scene with robot arms in place of the mocap hands.

The scene is :func:`knotloom.sim.scene.scene` built without its hands
(``hands=False``: no mocap body, no ``<connect>``, no keyframe), with the
arms of :mod:`knotloom.robots` attached at their bases (placed by
:func:`knotloom.robots.placement.place`, or given) under the prefixes of
:func:`knotloom.robots.workcell.prefixes` (``arm/`` for one arm), so joint
names match ``knotloom trajectory``'s. For the simulation each arm is
gravity-compensated, its links do not collide with each other, its joints
get a rotor inertia (armature) and stiff position servos, and a grasp
equality (``<prefix>grasp``: a ``<connect>`` between the string's tip vertex
and the tool) is compiled inactive; :mod:`knotloom.sim.drive` switches it on
only while the fingers are closed on the string.

To untangle, the plan's pins give way to the untangling rod
(``untangling_rod``, a capsule :data:`ROD_LENGTH_MM` long) that the first
arm carries, held :data:`ROD_GRIP_MM` deep between its fingers; its
placement must reach the rod's cells and each pull's line
(:func:`untangle_phases`), and the fixtures are gone.

The IK runs on the robots' own work cell (table, fixtures and arms, no
string): :func:`knotloom.robots.workcell.workcell`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from knotloom.errors import KnotInputError
from knotloom.robots.arms import ROBOTS, arm_spec, robot
from knotloom.robots.bodkin import RADIUS_MM as BODKIN_RADIUS_MM
from knotloom.robots.bodkin import STUB_MM, Push, no_bodkin
from knotloom.robots.model import Robot
from knotloom.robots.placement import place
from knotloom.robots.workcell import Base, Workcell, attach_arm, prefixes, workcell
from knotloom.sim.scene import (
    DAMPING,
    MM,
    PIN_LENGTH_MM,
    PIN_RADIUS_MM,
    TIMESTEP_S,
    Scene,
    lead_vertices,
    scene,
)

__all__ = [
    "ARMATURE",
    "GRASP_SOLREF",
    "LIFT_MM",
    "PULL_RISE",
    "ROD_GRIP_MM",
    "ROD_LENGTH_MM",
    "ROD_RADIUS_MM",
    "ROD_REACH_MM",
    "SIM_ROBOTS",
    "ArmScene",
    "Servo",
    "arm_scene",
    "bodkin_push",
    "closed_fingers",
    "eye_vertex",
    "joint_addresses",
    "open_fingers",
    "pull_rise",
    "rod_push",
    "servos",
    "untangle_phases",
]

SIM_ROBOTS = ("none", *ROBOTS)
"""What ``knotloom simulate --robot`` takes: ``none`` is the mocap hands."""

ARMATURE = 0.1  # rotor inertia on each arm joint (kg m2): keeps the stiff servos stable at 2 ms
GRASP_SOLREF = (2 * TIMESTEP_S, 1.0)
ROD_LENGTH_MM = 80.0
ROD_GRIP_MM = 20.0  # how much of the rod is between the fingers
ROD_RADIUS_MM = PIN_RADIUS_MM
ROD_REACH_MM = ROD_LENGTH_MM - ROD_GRIP_MM  # the rod's tip below the tool that holds it
LIFT_MM = 50.0  # how far a tool rises after letting go, and waits above a grasp or a push
# Cord diameters the puller lifts the cord it holds before it pulls, so that its
# fingertips pass over strands lying two deep with a cord to spare. Pulled along
# the table, the fingers ran into the knot's strands lying in the pull's way and
# dragged them along (11 of 35 untanglings up to 8 crossings).
PULL_RISE = 3.0


@dataclass(frozen=True)
class Servo:
    """Position-servo gains: ``kp`` per arm joint, ``kv`` per arm joint, the
    gripper's, and the finger position closed on the string (per finger, m)."""

    kp: tuple[float, ...]
    kv: tuple[float, ...]
    gripper_kp: float
    gripper_kv: float
    closed: float
    opened: float | None = None  # how far each finger opens to grasp; None: closed + 8 mm


def servos(r: Robot) -> Servo | None:
    """The simulation's servo gains for ``r``'s arm; ``None`` keeps its MJCF's
    (the SCARA's). The Panda's: stiff enough that the tool tracks the IK
    within a few mm at the pass speed, with velocity feed-forward."""
    if r.arm == "panda":
        return Servo(
            kp=(4500.0,) * 4 + (2000.0,) * 3,
            kv=(450.0,) * 4 + (200.0,) * 3,
            gripper_kp=300.0,
            gripper_kv=10.0,
            closed=0.0025,  # 5 mm apart on the 4 mm cord
            opened=None,
        )
    return None


def closed_fingers(r: Robot) -> float:
    s = servos(r)
    return s.closed if s is not None else r.gripper_closed


def open_fingers(r: Robot, margin_mm: float) -> float:
    """How far each finger opens for a grasp: only ``margin_mm`` beyond closed
    (wide-open fingers land on the rods nearby), or the robot's own
    ``open_margin_mm``, unless :func:`servos` says."""
    s = servos(r)
    if s is not None and s.opened is not None:
        return s.opened
    if r.open_margin_mm is not None:
        margin_mm = r.open_margin_mm
    return min(r.gripper_open, closed_fingers(r) + margin_mm * MM)


@dataclass(frozen=True, eq=False)
class ArmScene:
    """The tying scene with ``robot``'s arms at ``bases``: ``model`` (with the
    vertex damping set), ``xml`` (for ``DIR/scene.xml``), ``cell`` (the IK's
    work cell), and the string's tip vertex each arm's grasp holds."""

    scene: Scene
    robot: Robot
    bases: tuple[Base, ...]
    prefixes: tuple[str, ...]
    model: mujoco.MjModel
    xml: str
    cell: Workcell
    tip_vertex: int
    no_bodkin: str = ""  # why a tie's first pass has no bodkin (robots.bodkin.no_bodkin)

    def grasp(self, arm: int) -> int:
        """The id of arm ``arm``'s grasp equality."""
        return int(self.model.equality(self.prefixes[arm] + "grasp").id)


def _tuned(r: Robot) -> mujoco.MjSpec:
    """``r``'s arm for the simulation: gravity-compensated, no self-collisions,
    armature and the servo gains of :func:`servos`."""
    s = arm_spec(r)
    if s.meshdir:  # absolute mesh files: scene.xml is written elsewhere
        for mesh in s.meshes:
            if mesh.file and not Path(mesh.file).is_absolute():
                mesh.file = str(Path(s.meshdir) / mesh.file)
    bodies = [b for b in s.bodies if b.name and b.name != "world"]
    for b in bodies:
        b.gravcomp = 1.0
    for i, a in enumerate(bodies):
        for b in bodies[i + 1 :]:
            s.add_exclude(bodyname1=a.name, bodyname2=b.name)
    for j in s.joints:
        if j.name in r.joints:
            j.armature = max(float(j.armature), ARMATURE)
    gains = servos(r)
    if gains is not None:
        for a in s.actuators:
            if a.name in r.joints:
                k = r.joints.index(a.name)
                a.set_to_position(kp=gains.kp[k], kv=gains.kv[k])
            elif a.name == "gripper":
                a.set_to_position(kp=gains.gripper_kp, kv=gains.gripper_kv)
    return s


def arm_scene(
    plan: Mapping[str, Any],
    name: str,
    bases: Sequence[Base] | None = None,
    undo: Mapping[str, Any] | None = None,
) -> ArmScene:
    """The tying scene of ``plan`` (a ``knotloom.plan/1`` object), or with
    ``undo`` (its ``knotloom.untangle/1`` object) the untangling scene, with
    robot ``name``'s arms (placed as ``knotloom trajectory`` places them
    unless ``bases`` are given). Raises :class:`~knotloom.errors.Unreachable`
    when no base reaches every waypoint."""
    if name not in ROBOTS:
        raise KnotInputError(f"unknown robot {name!r}: known are {', '.join(SIM_ROBOTS)}")
    r = robot(name)
    if undo is None:
        base = scene(plan, "tie", hands=False, with_bodkin=True)
        board: Mapping[str, Any] = plan
        push: Push | None = bodkin_push(base) if base.bodkin is not None else None
        if push is not None:  # the first arm pushes the bodkin along its run-up
            way = [list(push.grip_start), list(push.grip_end)]
            board = {
                **plan,
                "phases": [*plan["phases"], {"kind": "thread", "waypoints": way, "arm": 0}],
            }
    else:
        base = scene(plan, "untangle", undo, hands=False)
        board = {**plan, "fixtures": [], "phases": untangle_phases(base, r.arms)}
        push = None
    placed, _ = place(board, r, bases)
    names = prefixes(r)
    spec = mujoco.MjSpec.from_string(base.xml)
    spec.modelname = f"knotloom {base.knot} {r.name}"
    tip = base.vertices - 1
    for b, prefix in zip(placed, names, strict=True):
        attach_arm(spec, _tuned(r), b, prefix)
        holder = spec.site(prefix + r.tool_site).parent.name
        e = spec.add_equality(
            name=prefix + "grasp",
            type=mujoco.mjtEq.mjEQ_CONNECT,
            objtype=mujoco.mjtObj.mjOBJ_BODY,
            name1=f"rope_{tip}",
            name2=holder,
        )
        e.solref = list(GRASP_SOLREF)
        e.active = False
    if undo is not None:
        _with_rod(spec, names)
    elif push is not None:
        _with_bodkin(spec, names, base, push)
    model = spec.compile()
    xml = spec.to_xml()
    rope_bodies = set(model.flex_vertbodyid.tolist())
    for j in range(model.njnt):  # the scene's vertex damping, on the string only
        if int(model.jnt_bodyid[j]) in rope_bodies:
            model.dof_damping[model.jnt_dofadr[j]] = DAMPING
    cell = workcell(board, r, placed)
    why = no_bodkin(plan) if undo is None and base.bodkin is None else ""
    return ArmScene(base, r, tuple(placed), names, model, xml, cell, tip, why)


def _with_rod(spec: mujoco.MjSpec, names: Sequence[str]) -> None:
    """The pins out, the untangling rod in: a capsule (a mocap body the holding
    hand carries) that touches the string but not the arms holding it."""
    for b in list(spec.bodies):
        if b.name.startswith("pin"):
            spec.delete(b)
    rod = spec.worldbody.add_body(name="untangling_rod", mocap=True, pos=[0.0, 0.0, 1.0])
    rod.add_geom(
        name="untangling_rod",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        size=[ROD_RADIUS_MM * MM, (ROD_LENGTH_MM / 2 - ROD_RADIUS_MM) * MM, 0.0],
        rgba=[0.55, 0.6, 0.68, 1.0],
    )
    for b in spec.bodies:
        if b.name.startswith(tuple(names)):
            spec.add_exclude(bodyname1="untangling_rod", bodyname2=b.name)


def eye_vertex(s: Scene) -> int:
    """The string's vertex threaded at ``s``'s bodkin's point."""
    return s.vertices - 1 - lead_vertices(s.spacing_mm)


def bodkin_push(s: Scene) -> Push:
    """The push of ``s``'s bodkin from where the start shape has its point."""
    assert s.bodkin is not None
    lead = lead_vertices(s.spacing_mm) * s.spacing_mm
    return s.bodkin.push(s.start[eye_vertex(s)], lead)


def _with_bodkin(spec: mujoco.MjSpec, names: Sequence[str], s: Scene, push: Push) -> None:
    """The bodkin (a mocap body the hand holding it carries, its frame at the
    grip, its z axis along the line) at the start of its push, touching the
    string and the fixtures but not the arms, and its eye: two ``<connect>``
    equalities, the threaded vertex at the point and the string's end in
    line beyond it (the cord's end stiffened, as a lace's aglet is, so that
    it does not droop onto the strands it passes over), set by
    :class:`knotloom.sim.push.Carrier`."""
    assert s.bodkin is not None
    u = np.asarray(s.bodkin.axis, dtype=float)
    quat = np.zeros(4)
    mujoco.mju_quatZ2Vec(quat, u)
    body = spec.worldbody.add_body(
        name="bodkin", mocap=True, pos=(np.asarray(push.grip_start) * MM).tolist(), quat=quat
    )
    front, back = push.reach_mm * MM, STUB_MM * MM
    body.add_geom(
        name="bodkin",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[0.0, 0.0, -back, 0.0, 0.0, front - BODKIN_RADIUS_MM * MM],
        size=[BODKIN_RADIUS_MM * MM, 0.0, 0.0],
        rgba=[0.78, 0.7, 0.35, 1.0],
    )
    for b in spec.bodies:
        if b.name.startswith(tuple(names)):
            spec.add_exclude(bodyname1="bodkin", bodyname2=b.name)
    for name, vertex in (("bodkin_eye", eye_vertex(s)), ("bodkin_aglet", s.vertices - 1)):
        e = spec.add_equality(
            name=name,
            type=mujoco.mjtEq.mjEQ_CONNECT,
            objtype=mujoco.mjtObj.mjOBJ_BODY,
            name1=f"rope_{vertex}",
            name2="bodkin",
        )
        e.solref = list(GRASP_SOLREF)


def rod_push(pin: Sequence[float]) -> np.ndarray:
    """Where the tool holding the rod goes to push it into a cell: the rod's
    tip as low as the mocap run's pin of centre ``pin`` reaches (mm), kept
    just off the table."""
    x, y, z = (float(v) for v in pin)
    return np.array([x, y, max(ROD_RADIUS_MM + 1.0, z - PIN_LENGTH_MM / 2) + ROD_REACH_MM])


def pull_rise(s: Scene) -> np.ndarray:
    """How far up the puller lifts the cord it holds before each pull (mm)."""
    return np.array([0.0, 0.0, PULL_RISE * s.diameter_mm])


def untangle_phases(s: Scene, arms: int) -> list[dict[str, Any]]:
    """What the arms must reach to untangle ``s``, as plan phases (with the
    ``arm`` that works each): the rod's tool points in each cell and above
    it (the first arm), and each pull's line from its grasp, lifted by
    :func:`pull_rise` (the second arm of a pair)."""
    start = np.asarray(s.start, dtype=float)
    vertex = dict(s.grasp_vertex)
    out: list[dict[str, Any]] = []
    for mv in s.moves:
        if mv.kind == "push":
            pts = []
            for _, way in mv.paths:
                tool = rod_push(way[0])
                pts += [(tool + np.array([0.0, 0.0, LIFT_MM])).tolist(), tool.tolist()]
            out.append({"kind": "push", "waypoints": pts, "arm": 0})
        elif mv.kind == "pull":
            at = np.asarray(start[vertex[mv.paths[0][0]]], dtype=float)
            rise = pull_rise(s)
            line = [at, at + rise, np.asarray(mv.paths[0][1][-1], dtype=float) + rise]
            out.append({"kind": "pull", "waypoints": [p.tolist() for p in line], "arm": arms - 1})
    return out


def joint_addresses(model: Any, names: Sequence[str]) -> np.ndarray:
    """Where joints ``names`` sit in ``model``'s ``qpos``."""
    return np.array([model.jnt_qposadr[model.joint(n).id] for n in names], dtype=int)
