"""Joint trajectories of a plan: what each arm does, phase by phase, timed.

Each plan phase becomes arm phases. A lone arm: ``approach`` (from where it
is, over the fixtures, down to the phase's first waypoint), ``grasp`` (the
fingers close on the cord), ``follow`` (the tool along the waypoints),
``release`` (the fingers open) and ``retreat`` (up, then home). A plan
``regrasp`` is ``release``, ``reposition`` (the open hand along the plan's
path over everything) and ``grasp``. After a ``weave`` pass the arm always
lets go and goes home (Lemma 3: holding the tip, it is linked with the
string). A pair hands over instead: at a ``regrasp`` the other arm grasps at
the new point, then the holder releases and retreats, the two hands leaning
apart (:meth:`_Builder.handover`); a ``regrasp`` of one point is done by the
holding arm alone. With ``regrasp="relay"`` a pair re-grasps as
``knotloom simulate`` does: the holder lets go and goes home first, then the
other arm comes to the new point and grasps (a limp simulated lead does not
stay where a hand-over needs it).

A first pass that is straight and level is made with the bodkin, as in
``knotloom simulate --robot`` (:mod:`knotloom.robots.bodkin`): the re-grasp
before it becomes the holder laying the cord's end in the eye of the bodkin
waiting in its run-up (and going home), the first arm pushing the bodkin
along the line (phases that ``holds`` the bodkin), and the other arm (or the
same) taking the cord's end at the pass's end; after the last phase the
first arm draws the bodkin back out.

Times run from 0 at the first sample; ``positions`` and ``velocities`` hold
every arm joint of the scene (``joint_names``, rad or m) at each time,
``gripper`` each arm's finger joint (``gripper_names``, m; 0 is closed for
the SCARA, 2 mm for the Panda: both hold the 4 mm cord).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import mujoco
import numpy as np
from numpy.typing import NDArray

from knotloom import schema
from knotloom.errors import Unreachable
from knotloom.robots.bodkin import LEAD_MM, Bodkin, Push, across_yaw, bodkin, holding_height
from knotloom.robots.bodkin import RADIUS_MM as BODKIN_RADIUS_MM
from knotloom.robots.ik import (
    Solver,
    handover_options,
    rotation_angle,
    slerp,
    tool_rotation,
)
from knotloom.robots.model import Robot
from knotloom.robots.placement import (
    MARGIN_DEG,
    MARGIN_MM,
    REACH_MM,
    assignments,
    phase_label,
    place,
)
from knotloom.robots.timing import SAMPLE_S, joint_move, path_move
from knotloom.robots.workcell import FINGERTIP_CLEAR_MM, Base, Workcell, workcell

__all__ = [
    "ABOVE_MM",
    "GRIP_S",
    "HANDOVER_BACK_MM",
    "STEP_MM",
    "TURN_MM_PER_RAD",
    "ArmPhase",
    "Holds",
    "Kind",
    "Regrasp",
    "Trajectory",
    "csv_text",
    "placed_trajectory",
    "trajectory",
]

Array = NDArray[np.float64]
Kind = Literal["approach", "grasp", "follow", "release", "retreat", "reposition"]

Holds = Literal["string", "bodkin"]
"""What an arm phase's gripper works: the cord, or the bodkin of the first pass."""

Regrasp = Literal["handover", "relay"]
"""How a pair re-grasps: both hands on the string for a moment, or one after the other."""

STEP_MM = 5.0  # IK targets along a path at most this far apart
ABOVE_MM = 30.0  # approach and retreat pass this high over the tallest fixture
GRIP_S = 0.5  # closing or opening the fingers
HANDOVER_BACK_MM = 120.0  # a leaning hand comes and goes this far along its own axis
TURN_MM_PER_RAD = 100.0  # a turn of the tool counts as this much travel (timing, IK steps)
_CORNER = math.radians(20)  # a turn sharper than this stops the tool


@dataclass(frozen=True, eq=False)
class ArmPhase:
    """One arm phase: ``arm`` moves (or grips), the others hold still;
    ``plan_phase`` is the plan phase (from 0) it serves."""

    kind: Kind
    arm: int
    plan_phase: int
    times: Array
    positions: Array
    velocities: Array
    gripper: Array
    holds: Holds = "string"

    def to_json(self, prefixes: Sequence[str]) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "arm": prefixes[self.arm].rstrip("/"),
            "plan_phase": self.plan_phase + 1,
            "holds": self.holds,
            "times": _round(self.times),
            "positions": _round(self.positions),
            "velocities": _round(self.velocities),
            "gripper": _round(self.gripper),
        }


def _round(a: Array) -> Any:
    return np.round(a, 6).tolist()


@dataclass(frozen=True, eq=False)
class Trajectory:
    """The robot's trajectory for one plan; ``ik_seconds`` / ``ik_points``:
    the IK's wall time and how many targets it solved; ``error_mm``: the
    worst distance of the tool from a target."""

    knot: str
    robot: Robot
    bases: tuple[Base, ...]
    prefixes: tuple[str, ...]
    joint_names: tuple[str, ...]
    gripper_names: tuple[str, ...]
    lower: Array
    upper: Array
    velocity_limits: Array
    phases: tuple[ArmPhase, ...]
    ik_seconds: float
    ik_points: int
    error_mm: float
    seconds: float
    bodkin: Push | None = None  # the first pass's bodkin, when one makes it
    # the tool's targets (mm): the plan's waypoints and the bodkin's, and the
    # points where the string is let go and grasped again
    waypoints: Array = dataclasses.field(default_factory=lambda: np.zeros((0, 3)))
    regrasps: Array = dataclasses.field(default_factory=lambda: np.zeros((0, 3)))

    @property
    def duration_s(self) -> float:
        return float(self.phases[-1].times[-1]) if self.phases else 0.0

    @property
    def samples(self) -> int:
        return sum(len(p.times) for p in self.phases)

    def margins(self) -> Array:
        """Each joint's least distance from its limits over every sample (deg or mm)."""
        q = np.vstack([p.positions for p in self.phases])
        per_arm = np.split(q, self.robot.arms, axis=1)
        return np.array([self.robot.margins(a).min(axis=0) for a in per_arm]).ravel()

    def to_json(self) -> dict[str, Any]:
        """The ``knotloom.trajectory/1`` object."""
        m = self.margins()
        k = int(np.argmin(m))
        tool: dict[str, Any] | None = None
        if self.bodkin is not None:
            b = self.bodkin
            tool = {
                "length_mm": round(b.length_mm, 3),
                "radius_mm": BODKIN_RADIUS_MM,
                "reach_mm": round(b.reach_mm, 3),
                "grip_start": [round(v, 3) for v in b.grip_start],
                "grip_end": [round(v, 3) for v in b.grip_end],
            }
        return {
            "bodkin": tool,
            "schema": schema.TRAJECTORY,
            "knot": self.knot,
            "robot": self.robot.name,
            "bases": [
                {"arm": p.rstrip("/"), **b.to_json()}
                for p, b in zip(self.prefixes, self.bases, strict=True)
            ],
            "joint_names": list(self.joint_names),
            "gripper_names": list(self.gripper_names),
            "limits": {
                "lower": _round(self.lower),
                "upper": _round(self.upper),
                "velocity": _round(self.velocity_limits),
            },
            "sample_s": SAMPLE_S,
            "duration_s": round(self.duration_s, 6),
            "min_margin": {
                "joint": self.joint_names[k],
                "value": round(float(m[k]), 3),
                "unit": self.robot.unit(k % self.robot.dofs),
            },
            "ik": {
                "points": self.ik_points,
                "ms_per_point": round(1e3 * self.ik_seconds / max(self.ik_points, 1), 4),
                "max_error_mm": round(self.error_mm, 4),
            },
            "phases": [p.to_json(self.prefixes) for p in self.phases],
        }


def csv_text(t: Trajectory) -> str:
    """One row per sample: phase number, kind, time, what the moving arm's
    gripper works, every joint, every gripper."""
    head = ["phase", "kind", "time", "holds", *t.joint_names, *t.gripper_names]
    lines = [",".join(head)]
    for n, p in enumerate(t.phases, start=1):
        for i, ti in enumerate(p.times):
            values = ",".join(f"{v:.6f}" for v in [*p.positions[i], *p.gripper[i]])
            lines.append(f"{n},{p.kind},{ti:.4f},{p.holds},{values}")
    return "\n".join(lines) + "\n"


class _Builder:
    def __init__(self, cell: Workcell, phases: Sequence[Mapping[str, Any]]) -> None:
        r = cell.robot
        self.cell, self.r, self.plan_phases = cell, r, phases
        self.solvers = [Solver(cell, a) for a in range(r.arms)]
        self.idx = [cell.qpos_index(a) for a in range(r.arms)]
        self.qpos = np.zeros(cell.model.nq)
        for a in range(r.arms):
            self.qpos[self.idx[a]] = r.home
        self.arm_q = np.concatenate([self.qpos[i] for i in self.idx])
        self.grip = np.full(r.arms, r.gripper_open)
        self.t = 0.0
        self.holds: Holds = "string"
        self.targets: list[Array] = []  # what Trajectory.waypoints and .regrasps say
        self.regrasps: list[Array] = []
        self.out: list[ArmPhase] = []
        self.ik_seconds, self.ik_points, self.error_mm = 0.0, 0, 0.0
        heights = [0.0]
        self.clear_mm = max(heights) + ABOVE_MM
        # the tool's orientation now, and its usual one: down, x along the base's x
        self.down = [tool_rotation(b.yaw_deg) for b in cell.bases]
        self.rot = list(self.down)
        self.home_tool = [self.tool(a) for a in range(r.arms)]

    def _add(self, kind: Kind, arm: int, k: int, t: Array, q_arm: Array, v_arm: Array) -> None:
        """Append samples where only ``arm`` moves (q_arm/v_arm: its joints)."""
        n, d = len(t), self.r.dofs
        pos = np.tile(self.arm_q, (n, 1))
        vel = np.zeros_like(pos)
        pos[:, arm * d : (arm + 1) * d] = q_arm
        vel[:, arm * d : (arm + 1) * d] = v_arm
        start = self.t + (SAMPLE_S if self.out else 0.0)
        times = start + t
        grip = np.tile(self.grip, (n, 1))
        self.out.append(ArmPhase(kind, arm, k, times, pos, vel, grip, self.holds))
        self.t = float(times[-1])
        self.arm_q = pos[-1].copy()
        self.qpos[self.idx[arm]] = q_arm[-1]

    def tool(self, arm: int) -> Array:
        return self.solvers[arm].tool_mm(self.qpos)

    def path(
        self, kind: Kind, arm: int, k: int, points: Array, rotations: Sequence[Array] | None = None
    ) -> None:
        """The tool of ``arm`` along ``points`` (mm) from where it is, in straight
        lines, its orientation turning evenly from what it is to ``rotations``
        (one per point; by default pointing down, x along the base's x)."""
        rots = [self.down[arm]] * len(points) if rotations is None else list(rotations)
        pts = np.vstack([self.tool(arm)[None, :], np.asarray(points, dtype=float)])
        rs = [self.rot[arm], *rots]
        keep = [0] + [
            i
            for i in range(1, len(pts))
            if np.linalg.norm(pts[i] - pts[i - 1]) > 1e-6 or rotation_angle(rs[i], rs[i - 1]) > 1e-6
        ]
        pts, rs = pts[keep], [rs[i] for i in keep]
        if len(pts) < 2:
            return
        corners = _corners(pts)
        dense, dense_r, ends = [pts[:1]], [rs[0]], [0]  # ends[c]: where pts[c] is in the dense path
        for a in range(len(pts) - 1):
            turn = rotation_angle(rs[a], rs[a + 1])
            step = max(float(np.linalg.norm(pts[a + 1] - pts[a])), TURN_MM_PER_RAD * turn)
            n = max(1, math.ceil(step / STEP_MM - 1e-9))
            u = np.arange(1, n + 1) / n
            dense.append(pts[a] + u[:, None] * (pts[a + 1] - pts[a]))
            dense_r += [slerp(rs[a], rs[a + 1], float(x)) for x in u]
            ends.append(ends[-1] + n)
        dp = np.vstack(dense)
        sol = self.solvers[arm].solve(
            dp, self.qpos, rotations=np.array(dense_r), give_up_mm=REACH_MM
        )
        self.ik_seconds += sol.seconds
        self.ik_points += len(dp)
        bad = np.flatnonzero(sol.error_mm > REACH_MM)
        if len(bad):
            p = dp[bad[0]]
            raise Unreachable(
                f"{phase_label(k, self.plan_phases[k])} ({kind}): the point "
                f"({p[0]:.1f}, {p[1]:.1f}, {p[2]:.1f}) mm is out of reach of the "
                f"{self.cell.prefixes[arm].rstrip('/')} {self.r.arm} at "
                f"{self.cell.bases[arm].text()}: the tool stops {sol.error_mm[bad[0]]:.1f} mm short"
            )
        self.error_mm = max(self.error_mm, float(sol.error_mm.max()))
        q = np.vstack([self.qpos[None, self.idx[arm]], sol.qpos[:, self.idx[arm]]])
        # the timing's path length: the tool's travel, and its turning at TURN_MM_PER_RAD
        travel = np.linalg.norm(np.diff(np.vstack([pts[:1], dp]), axis=0), axis=1)
        turning = [0.0] + [rotation_angle(a, b) for a, b in itertools.pairwise(dense_r)]
        s = np.concatenate(
            [[0.0], np.cumsum(np.maximum(travel, TURN_MM_PER_RAD * np.array(turning)))]
        )
        stops = sorted({0, *(ends[c] + 1 for c in corners), len(dp)})
        ts: list[Array] = []
        qs: list[Array] = []
        vs: list[Array] = []
        offset = 0.0
        for a, b in itertools.pairwise(stops):
            t, qq, vv = path_move(s[a : b + 1], q[a : b + 1], np.asarray(self.r.velocity))
            if ts:
                t, qq, vv = t[1:], qq[1:], vv[1:]
            ts.append(t + offset)
            qs.append(qq)
            vs.append(vv)
            offset = float(ts[-1][-1]) if len(ts[-1]) else offset
        self._add(kind, arm, k, np.concatenate(ts), np.vstack(qs), np.vstack(vs))
        self.rot[arm] = rs[-1]

    def home(self, kind: Kind, arm: int, k: int) -> None:
        q0 = self.qpos[self.idx[arm]].copy()
        t, q, v = joint_move(
            q0, np.array(self.r.home), self.r.velocity, self.r.acceleration, self.r.jerk
        )
        self._add(kind, arm, k, t, q, v)
        self.rot[arm] = self.down[arm]

    def gripper(self, kind: Kind, arm: int, k: int, closed: bool) -> None:
        target = self.r.gripper_closed if closed else self.r.gripper_open
        t = np.linspace(0.0, GRIP_S, round(GRIP_S / SAMPLE_S) + 1)
        g0 = self.grip[arm]
        q = np.tile(self.qpos[self.idx[arm]], (len(t), 1))
        self._add(kind, arm, k, t, q, np.zeros_like(q))
        u = t / GRIP_S
        self.out[-1].gripper[:, arm] = g0 + (target - g0) * (3 * u**2 - 2 * u**3)
        self.grip[arm] = target

    def above(self, p: Array) -> Array:
        return np.array([p[0], p[1], max(self.clear_mm, p[2] + ABOVE_MM)])

    def approach(self, arm: int, k: int, p: Array, rotation: Array | None = None) -> None:
        """Down onto ``p`` and grasp; a tilted tool comes in along its own axis."""
        if rotation is None:
            self.path("approach", arm, k, np.array([self.above(p), p]))
        else:  # from well back on its own side, clear of the other arm's forearm
            back = p - HANDOVER_BACK_MM * rotation[:, 2]
            self.path("approach", arm, k, np.array([back, p]), [rotation] * 2)
        self.gripper("grasp", arm, k, closed=True)

    def leave(self, arm: int, k: int) -> None:
        """Let go, back off (along a tilted tool's axis, then up) and go home."""
        self.gripper("release", arm, k, closed=False)
        here, rot = self.tool(arm), self.rot[arm]
        if rotation_angle(rot, self.down[arm]) < 1e-6:
            self.path("retreat", arm, k, self.above(here)[None, :])
        else:
            # then, under the IK's collision limits, to where home puts the tool: a
            # joint move from over the board could sweep through the other arm
            back = here - HANDOVER_BACK_MM * rot[:, 2]
            rest = self.home_tool[arm]
            self.path("retreat", arm, k, np.array([back, rest]), [rot, self.down[arm]])
        self.home("retreat", arm, k)

    def handover(self, k: int, pts: Array, arms: tuple[int, ...], held: bool) -> None:
        """Plan phase ``k``, a ``regrasp``, by a pair: the holder (``arms[0]``,
        holding when ``held``) goes to the release point, the taker comes to the
        new grasp and closes, the holder lets go and leaves. The hands lean away
        from each other by the first of
        :func:`~knotloom.robots.ik.handover_options` that keeps every joint the
        placement's margin from its limits, or else the one that keeps most."""
        old, new = arms
        saved = self._state()
        first: Unreachable | None = None
        best: tuple[float, tuple[Any, ...]] | None = None
        yaws = self.cell.bases[old].yaw_deg, self.cell.bases[new].yaw_deg
        need = np.where(self.r.prismatic, MARGIN_MM, MARGIN_DEG)
        for keep, take in handover_options(pts[0], pts[-1], *yaws):
            try:
                if held:
                    self.path("follow", old, k, self.cell.tool_points(pts[:1], [keep]), [keep])
                self.approach(new, k, self.cell.tool_points(pts[-1:], [take])[0], take)
                if held:
                    self.leave(old, k)
            except Unreachable as error:
                first = first or error
                self._restore(saved)
                continue
            q = np.vstack([p.positions for p in self.out[len(saved[0]) :]])
            d = self.r.dofs
            ratio = min(
                float((self.r.margins(q[:, a * d : (a + 1) * d]) / need).min()) for a in arms
            )
            if ratio >= 1.0:
                return
            if best is None or ratio > best[0]:
                best = (ratio, self._state())
            self._restore(saved)
        if best is not None:
            self._restore(best[1])
            return
        assert first is not None
        raise first

    def _state(self) -> tuple[Any, ...]:
        return (
            list(self.out), self.qpos.copy(), self.arm_q.copy(), self.grip.copy(), self.t,
            list(self.rot), self.ik_seconds, self.ik_points, self.error_mm,
        )  # fmt: skip

    def _restore(self, s: tuple[Any, ...]) -> None:
        self.out = list(s[0])
        self.qpos, self.arm_q, self.grip, self.t = s[1].copy(), s[2].copy(), s[3].copy(), s[4]
        self.rot, self.ik_seconds, self.ik_points, self.error_mm = list(s[5]), s[6], s[7], s[8]


def _corners(pts: Array) -> set[int]:
    """Indices of inner points where the polyline turns sharply."""
    d = np.diff(pts, axis=0)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    cos = np.einsum("ij,ij->i", d[:-1], d[1:])
    return {i + 1 for i, c in enumerate(cos) if c < math.cos(_CORNER)}


def _across(b: _Builder, arm: int, axis: Sequence[float]) -> Array:
    """The tool pointing down with its fingers closing across ``axis``."""
    m, cell = b.cell.model, b.cell
    d = mujoco.MjData(m)
    d.qpos[cell.qpos_index(arm)] = b.r.home
    mujoco.mj_kinematics(m, d)
    j = m.joint(cell.prefixes[arm] + b.r.finger_joints[0]).id
    world = d.xmat[m.jnt_bodyid[j]].reshape(3, 3) @ m.jnt_axis[j]
    local = d.site(cell.site(arm)).xmat.reshape(3, 3).T @ world
    fingers = math.degrees(math.atan2(-local[1], local[0]))  # the tool's y points up-down
    return tool_rotation(across_yaw(axis, fingers, cell.bases[arm].yaw_deg))


def _grips(b: _Builder, tool: Bodkin, push: Push) -> tuple[Array, Array, Array]:
    """The first arm's tool turned across the bodkin, and its points at the
    push's start and end, above the grip (:func:`~knotloom.robots.bodkin.holding_height`)."""
    rot = _across(b, 0, tool.axis)
    hold = np.array([0.0, 0.0, holding_height(b.cell.floor_mm(rot) - FINGERTIP_CLEAR_MM)])
    return rot, np.asarray(push.grip_start) + hold, np.asarray(push.grip_end) + hold


def _carry_bodkin(b: _Builder, k: int, rot: Array, frm: Array, to: Array) -> None:
    """The first arm comes down on the bodkin at ``frm``, closes, carries it
    to ``to``, lets go and goes home."""
    b.holds = "bodkin"
    b.path("approach", 0, k, np.array([b.above(frm), frm]), [rot, rot])
    b.gripper("grasp", 0, k, closed=True)
    b.path("follow", 0, k, to[None, :], [rot])
    b.leave(0, k)
    b.holds = "string"


def _bodkin_pass(b: _Builder, tool: Bodkin, diameter: float, k: int, holding: int | None) -> Push:
    """Plan phase ``k``, the re-grasp before the first pass, and that pass, by
    the bodkin (:mod:`knotloom.robots.bodkin`): the holder lays the cord's
    end in the bodkin's eye, waiting in its run-up, lets go and goes home;
    the first arm takes the bodkin, pushes it along the line, lets go and
    goes home; the other arm of a pair (or the same) takes the cord's end at
    the pass's end, and lets go after it (Lemma 3)."""
    u = np.asarray(tool.axis, dtype=float)
    point = tool.start(diameter)
    push = tool.push(point)
    lay = b.cell.tool_points((np.asarray(point) + LEAD_MM * u)[None, :])
    if holding is not None:
        b.path("follow", holding, k, lay)
        b.leave(holding, k)
    rot, start, end = _grips(b, tool, push)
    take = b.cell.tool_points(np.asarray(tool.end)[None, :])
    b.targets += [lay, start[None, :], end[None, :], take]
    b.regrasps += [lay, take]
    _carry_bodkin(b, k, rot, start, end)
    taker = b.r.arms - 1
    b.approach(taker, k + 1, take[0])
    b.leave(taker, k + 1)
    return push


def _bodkin_withdraw(b: _Builder, push: Push, tool: Bodkin, k: int) -> None:
    """The first arm takes the bodkin where it rests and draws it back out."""
    rot, start, end = _grips(b, tool, push)
    _carry_bodkin(b, k, rot, end, start)


def trajectory(
    plan: Mapping[str, Any],
    r: Robot,
    bases: Sequence[Base],
    regrasp: Regrasp = "handover",
    with_bodkin: bool = True,
) -> Trajectory:
    """The timed joint trajectory of ``r`` at ``bases`` for ``plan`` (a
    ``plan.json`` object, validated against its JSON Schema before any use:
    a bad one raises :class:`~knotloom.errors.KnotInputError`).
    ``with_bodkin=False`` makes the first pass as the plan's phases say, the
    fingers carrying the tip (which a strand held up across the line
    blocks: :mod:`knotloom.robots.bodkin`)."""
    start = time.perf_counter()
    schema.validate(plan, expected=schema.PLAN)
    phases = plan.get("phases", [])
    cell = workcell(plan, r, bases)
    b = _Builder(cell, phases)
    heights = [float(f.get("height", 0.0)) for f in plan.get("fixtures", [])]
    b.clear_mm = max([0.0, *heights]) + ABOVE_MM
    holding: int | None = None
    who = assignments(phases, r.arms)
    tool = bodkin(plan) if with_bodkin else None
    push: Push | None = None
    first = [p["kind"] for p in phases].index("weave") if tool is not None else -1
    for k, ph in enumerate(phases):
        if tool is not None and k == first - 1:  # its re-grasp: the bodkin makes the pass
            push = _bodkin_pass(b, tool, float(plan["string"]["diameter"]), k, holding)
            holding = None
            continue
        if k == first:  # made: the cord's end is at the pass's end
            continue
        pts = cell.tool_points(np.asarray(ph["waypoints"], dtype=float))
        kind = ph.get("kind")
        b.targets.append(pts)
        if kind == "regrasp":
            b.regrasps.append(pts[[0, -1]])
        if kind == "regrasp" and len(who[k]) == 2 and regrasp == "handover":
            b.handover(k, pts, who[k], holding is not None)
            holding = who[k][1]
            continue
        if kind == "regrasp":  # one arm lets go and grasps again, or a pair's relay
            arm = who[k][-1]
            if holding is not None and holding != arm:
                b.leave(holding, k)
                holding = None
            if holding is not None:
                b.gripper("release", arm, k, closed=False)
                b.path("reposition", arm, k, pts)
                b.gripper("grasp", arm, k, closed=True)
            else:
                b.approach(arm, k, pts[-1])
            holding = arm
            continue
        arm = who[k][0]
        if holding is not None and (
            holding != arm or np.linalg.norm(b.tool(holding) - pts[0]) > REACH_MM
        ):
            b.leave(holding, k)
            holding = None
        if holding is None:
            b.approach(arm, k, pts[0])
            holding = arm
        b.path("follow", arm, k, pts)
        if kind == "weave" or k == len(phases) - 1:
            b.leave(arm, k)  # Lemma 3: after a pass the arm lets go and goes home
            holding = None
    if holding is not None:
        b.leave(holding, len(phases) - 1)
    if push is not None:  # the bodkin drawn back out of the shed, the knot made
        _bodkin_withdraw(b, push, tool, first - 1)  # type: ignore[arg-type]
    names = tuple(n for a in range(r.arms) for n in cell.joint_names(a))
    grips = tuple(cell.prefixes[a] + r.finger_joints[0] for a in range(r.arms))
    return Trajectory(
        knot=str(plan.get("knot", "")),
        robot=r,
        bases=tuple(bases),
        prefixes=cell.prefixes,
        joint_names=names,
        gripper_names=grips,
        lower=np.tile(r.lower, r.arms),
        upper=np.tile(r.upper, r.arms),
        velocity_limits=np.tile(r.velocity, r.arms),
        phases=tuple(b.out),
        ik_seconds=b.ik_seconds,
        ik_points=b.ik_points,
        error_mm=b.error_mm,
        seconds=time.perf_counter() - start,
        bodkin=push,
        waypoints=np.vstack(b.targets) if b.targets else np.zeros((0, 3)),
        regrasps=np.vstack(b.regrasps) if b.regrasps else np.zeros((0, 3)),
    )


def placed_trajectory(
    plan: Mapping[str, Any],
    r: Robot,
    bases: Sequence[Base] | None = None,
    regrasp: Regrasp = "handover",
) -> Trajectory:
    """The trajectory of ``r`` for ``plan`` from ``bases`` or, without them,
    from the first placement (:func:`~knotloom.robots.placement.place`) where
    both the reach check and the whole trajectory work.

    Raises :class:`~knotloom.errors.Unreachable` (one line) otherwise, and
    :class:`~knotloom.errors.KnotInputError` for a ``plan`` its JSON Schema refuses.
    """
    schema.validate(plan, expected=schema.PLAN)  # before the placement reads it
    made: list[Trajectory] = []

    def build(cand: tuple[Base, ...]) -> str:
        try:
            made.append(trajectory(plan, r, cand, regrasp))
        except Unreachable as error:
            return str(error)
        return ""

    place(plan, r, bases, accept=build)
    return made[-1]
