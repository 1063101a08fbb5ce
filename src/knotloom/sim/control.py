"""The arm controller of a simulated run: IK targets to position servos, grasps,
contacts and the bookkeeping every run with arms shares.

Every :data:`CONTROL_STEPS` simulation steps each moving arm's mink IK
(:class:`knotloom.robots.ik.Solver`, warm-started, at most
:data:`IK_ITERATIONS` iterations, on the work cell without the string, with
the other arm where it is now) gives the joint targets, fed to the arm's
position servos with velocity feed-forward (``ctrl = q* + kv/kp q̇*``;
without it the tool lags ``kv/kp`` = 0.1 s, 6-20 mm at the pass speed).

A grasp is the arm's ``<connect>`` equality of :mod:`knotloom.sim.arms`,
pointed at the string's vertex between the fingers and switched on only
after they have closed there (off before they open). Contacts of arm geoms
with the string and with the fixtures are recorded with their peak force.
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
from collections.abc import Callable
from typing import Any

import mink
import mujoco
import numpy as np
from tqdm import tqdm

from knotloom.robots.ik import Solver, tool_rotation
from knotloom.robots.workcell import FINGERTIP_CLEAR_MM, finger_corners_mm, fingertip_reach_mm
from knotloom.sim import run as _run
from knotloom.sim.arms import LIFT_MM, ArmScene, closed_fingers, joint_addresses, open_fingers
from knotloom.sim.passes import PassWatch
from knotloom.sim.run import STALL_STRETCH, Contact, FrameSink, Overlap
from knotloom.sim.scene import MM, Rope

__all__ = [
    "CONTROL_STEPS",
    "FINGERS_SHUT_MM",
    "GRASP_TOLERANCE_MM",
    "GRASP_TRIES",
    "IK_ITERATIONS",
    "OPEN_MARGIN_MM",
    "PAD_HALF_MM",
    "ROOM_MM",
    "Arm",
    "Driver",
    "Target",
    "View",
    "between_fingers",
    "min_jerk",
    "travel_yaw",
]

CONTROL_STEPS = 5  # the IK and the servo targets are updated every 10 ms
IK_ITERATIONS = 8
PAD_HALF_MM = 10.0  # half the width of a finger's pad, for keeping grasps clear of fixtures
GRASP_TRIES = 3  # yaws tried before a grasp gives up
OPEN_MARGIN_MM = 8.0  # each finger opens this far beyond closed on the cord (16 mm more gap)
ROOM_MM = 2.0  # how far open fingers keep from the fixtures where a grasp has room
FINGERS_SHUT_MM = 1.5  # each finger closes to this near its closed position on the cord
HELD_VERTICES = 3  # the string this near the tool (27 mm at 9 mm spacing) is the grasp's
GRASP_TOLERANCE_MM = 4.0  # between the fingers: the vertex this near the tool across them

Array = np.ndarray
View = tuple[float, float, float]
"""The frames' camera: distance (m), azimuth and elevation (degrees), looking
at the board's centre."""
Target = tuple[str, Callable[[float], Array]]
"""What an arm does for a stretch of steps: ``("q", q_of_u)`` follows joint
positions, ``("tool", p_of_u)`` the IK of tool positions (mm), for ``u`` in
[0, 1]."""

_KIND = {"final": "release"}  # the step's move as sim.json names it (regrasp:lift is regrasp)


def min_jerk(u: float) -> float:
    u = min(max(u, 0.0), 1.0)
    return u**3 * (10 - 15 * u + 6 * u * u)


def between_fingers(cord: Array, axis: Array, box: Array) -> tuple[bool, str]:
    """Whether closed fingers hold the cord, and where its grasped vertex is.
    ``cord`` is the cord's centreline by that vertex (rows, the vertex first)
    in the tool's frame (mm), ``axis`` the fingers' closing direction in that
    frame and ``box`` the corners of the finger boxes there. The cord is held
    where a point of its centreline lies within :data:`GRASP_TOLERANCE_MM` of
    the tool across the fingers, and inside the boxes along the pads and the
    tool's z: between the pads, not below the fingertips. (A hand leaning
    along the string holds a cord on the table under the low end of its pads
    only.)

    >>> box = np.array([[x, y, z] for x in (-6, 6) for y in (-8, 8) for z in (-62, 8)])
    >>> across = np.array([1.0, 0.0, 0.0])
    >>> between_fingers(np.array([[0.0, 1.0, 6.0]]), across, box)[0]
    True
    >>> held, where = between_fingers(np.array([[0.0, 1.0, 12.0], [0.0, 9.0, 7.0]]), across, box)
    >>> print(held, where)
    False 0.0 mm across the fingers, 1.0 mm along the pads, 12.0 mm deep (the fingertips at 8.0)
    >>> between_fingers(np.array([[0.0, 1.0, 12.0], [0.0, 5.0, 7.0]]), across, box)[0]
    True
    """
    width = np.cross([0.0, 0.0, 1.0], axis)
    across, pad, depth = np.abs(cord @ axis), cord @ width, cord[:, 2]
    pads, depths = box @ width, box[:, 2]
    where = (
        f"{across[0]:.1f} mm across the fingers, {abs(pad[0]):.1f} mm along the pads, "
        f"{depth[0]:.1f} mm deep (the fingertips at {depths.max():.1f})"
    )
    inside = (
        (across <= GRASP_TOLERANCE_MM)
        & (pads.min() <= pad)
        & (pad <= pads.max())
        & (depths.min() <= depth)
        & (depth <= depths.max())
    )
    return bool(inside.any()), where


def _before(x: Array, v: int) -> Array:
    """The string's vertex next to ``v`` that gives its strand's direction there."""
    return x[v - 1] if v else x[1]


def travel_yaw(here: Array, way: Array, current: float) -> float:
    """The direction from ``here`` to the end of ``way`` seen from above, of the
    two opposite ones (the gripper is symmetric) the nearer to ``current``."""
    d = way[-1][:2] - here[:2]
    if float(np.hypot(*d)) < 1.0:
        return current
    yaw = math.degrees(math.atan2(d[1], d[0]))
    return min((yaw + k * 180.0 for k in range(-3, 4)), key=lambda y: abs(y - current))


class Arm:
    """One arm: its IK, its joints in the simulation, its servo targets and
    the vertex its grasp holds (``None``: none)."""

    def __init__(self, a: ArmScene, arm: int, m: Any, cell_q: Array) -> None:
        r = a.robot
        prefix = a.prefixes[arm]
        self.index, self.robot = arm, r
        self.who = "the arm" if r.arms == 1 else f"the {prefix.rstrip('/')} arm"
        self.solver = Solver(a.cell, arm)
        self.cell_q = cell_q  # shared by the arms: each IK sees the other arm where it is
        self.cell_idx = a.cell.qpos_index(arm)
        self.cell_q[self.cell_idx] = r.home
        self.q_idx = joint_addresses(m, [prefix + j for j in r.joints])
        self.f_idx = joint_addresses(m, [prefix + j for j in r.finger_joints])
        self.act = np.array([m.actuator(prefix + j).id for j in r.joints])
        self.grip = int(m.actuator(prefix + "gripper").id)
        self.lead = -m.actuator_biasprm[self.act, 2] / m.actuator_gainprm[self.act, 0]
        self.lower, self.upper = np.array(r.lower), np.array(r.upper)
        self.site = int(m.site(prefix + r.tool_site).id)
        self.eq = a.grasp(arm)
        self.fingers = [int(m.jnt_bodyid[m.joint(prefix + j).id]) for j in r.finger_joints]
        self.closed = closed_fingers(r)
        # open only as wide as a grasp needs: wide-open fingers land on the rods nearby
        self.opened = open_fingers(r, OPEN_MARGIN_MM)
        self.q_prev = self.q.copy()
        self.yaw = self.base_yaw = float(a.bases[arm].yaw_deg)
        self.ik_calls, self.ik_seconds = 0, 0.0
        self.geoms = {g for g in range(m.ngeom) if m.body(m.geom_bodyid[g]).name.startswith(prefix)}
        self.holding: int | None = None
        self.held: int | None = None  # the vertex it holds or last held (its fingers open on it)
        # the tool less the vertex held, at the grasp: the tool follows a path
        # of the vertex by this much off it (the Panda holds a cord on the table
        # low in its pads, its fingertips reaching 9.5 mm past the tool)
        self.offset = np.zeros(3)
        self.phi_reach = (0.0, 0.0)  # set by Driver.start_at: see Driver.finger_phi
        self.reach_past = 0.0  # and how far the fingertips reach past the tool (mm)

    @property
    def q(self) -> Array:
        return np.array(self.cell_q[self.cell_idx])

    def set_q(self, q: Array) -> None:
        self.cell_q[self.cell_idx] = q

    def set_yaw(self, yaw_deg: float) -> None:
        self.yaw = yaw_deg
        self.solver.rotation = mink.SO3.from_matrix(tool_rotation(yaw_deg))

    def solve(self, p_mm: Array, iterations: int = IK_ITERATIONS, settle: bool = False) -> float:
        sol = self.solver.solve(
            np.asarray(p_mm, dtype=float)[None], self.cell_q, iterations, settle=settle
        )
        self.ik_calls += 1
        self.ik_seconds += sol.seconds
        self.cell_q[self.cell_idx] = sol.qpos[-1][self.cell_idx]
        return float(sol.error_mm[-1])

    def reach(self, p_mm: Array, rounds: int = 5) -> float:
        """Solve for ``p_mm`` to convergence, the redundant joints settled
        too (the arm does not move): the error."""
        err = math.inf
        for _ in range(rounds):
            err = self.solve(p_mm, 200)
            if err < 0.05:
                break
        if self.robot.arm == "panda":  # 7 joints for a 6-DOF pose: a null space to settle
            err = self.solve(p_mm, 200, settle=True)
        return err

    def tool_mm(self) -> Array:
        return self.solver.tool_mm(self.cell_q)


class Driver:
    """One run with ``a``'s arms: the simulation state, the stepping and the
    record (overlaps, stretch, contacts, events, grasps executed)."""

    def __init__(
        self,
        a: ArmScene,
        *,
        progress: bool,
        on_frame: FrameSink | None,
        fps: float,
        frame_size: tuple[int, int],
        expected_s: float,
        ghost: bool = False,
        view: View | None = None,
    ) -> None:
        if on_frame is not None and "mujoco" not in sys.modules:
            os.environ.setdefault("MUJOCO_GL", "egl")
        self.a, self.s = a, a.scene
        m = self.m = a.model
        self.d = mujoco.MjData(m)
        self.rope = Rope(m, mujoco)
        self.cell_q = np.zeros(a.cell.model.nq)
        self.arms = [Arm(a, k, m, self.cell_q) for k in range(a.robot.arms)]
        if ghost:
            for arm in self.arms:
                for g in arm.geoms:
                    name = m.body(m.geom_bodyid[g]).name
                    if any(k in name for k in ("hand", "finger", "wrist")):
                        m.geom_contype[g] = m.geom_conaffinity[g] = 0
        self.dt = float(m.opt.timestep)
        self.planned = _run._planned_crossings(self.s)
        self.watch = PassWatch(self.planned, self.s.diameter_mm)
        self.pairs = np.triu_indices(self.s.vertices - 1, k=2)
        self.events: list[str] = []
        self.peaks: dict[tuple[str, str], Contact] = {}
        self.fixture_geoms = {
            g
            for g in range(m.ngeom)
            if (m.geom(g).name or "").startswith(("rod", "support", "holddown", "table"))
        }
        self._force = np.zeros(6)
        self.worst = Overlap(0.0, 0.0, (0.0, 0.0, 0.0), "start", None)
        self.stretch = 1.0
        self.failure: str | None = None
        self.track = 0.0
        self.executed = 0
        self.started = False  # past the opening settle
        self.tool_geom: int | None = None  # a carried tool's geom whose string contacts count
        self.eye: int | None = None  # the string vertex the tool holds, if any
        self.on_step: list[Callable[[], None]] = []  # run after every step (a carried tool)
        self.renderer: Any = None
        self.camera: Any = None
        self.on_frame = on_frame
        self.frame_at, self.fps = 0.0, fps
        if on_frame is not None:
            self.renderer = _run.renderer_for(m, frame_size)
            self.camera = _camera(a, view)
        self.bar = tqdm(
            total=round(expected_s / self.dt),
            unit="step",
            disable=not progress,
            leave=False,
            file=sys.stderr,
        )

    def close(self) -> None:
        self.bar.close()
        if self.renderer is not None:
            self.renderer.close()

    # -- the state -----------------------------------------------------------

    def points(self) -> Array:
        """The string's vertices now (mm)."""
        out: Array = self.rope.points(self.d) / MM
        return out

    def start_at(self, qs: list[Array]) -> None:
        """The string at the scene's start shape, each arm at joint positions
        ``qs`` (fingers closed) with its servos there."""
        d = self.d
        self.rope.set_points(self.m, d, np.asarray(self.s.start) * MM)
        for arm, q in zip(self.arms, qs, strict=True):
            arm.set_q(q)
            d.qpos[arm.q_idx] = q
            d.qpos[arm.f_idx] = arm.closed
            d.ctrl[arm.act] = q
            d.ctrl[arm.grip] = arm.closed
            arm.q_prev = q
        mujoco.mj_forward(self.m, d)
        for arm in self.arms:
            arm.phi_reach = self.finger_phi(arm)
            arm.reach_past = self.fingertips_past(arm)

    def grasp_on(self, arm: Arm, vertex: int) -> None:
        """Take hold of string vertex ``vertex`` where it lies between the
        fingers now (the connect's anchor is put there)."""
        m, d = self.m, self.d
        body = int(m.site_bodyid[arm.site])
        rot = d.xmat[body].reshape(3, 3)
        # one connect per arm, pointed at the vertex held now (MuJoCo reads the ids each step)
        m.eq_obj1id[arm.eq] = self.rope.bodies[vertex]
        m.eq_data[arm.eq, :3] = 0.0
        m.eq_data[arm.eq, 3:6] = rot.T @ (self.rope.points(d)[vertex] - d.xpos[body])
        d.eq_active[arm.eq] = 1
        arm.holding = arm.held = vertex
        arm.offset = (d.site_xpos[arm.site] - self.rope.points(d)[vertex]) / MM

    def grasp_off(self, arm: Arm) -> None:
        self.d.eq_active[arm.eq] = 0
        arm.holding = None

    # -- stepping ------------------------------------------------------------

    def secs(self, t: float) -> int:
        return max(1, round(t / self.dt))

    def step(
        self,
        targets: dict[int, Target],
        steps: int,
        label: str,
        stall: Arm | None = None,
    ) -> None:
        """``steps`` simulation steps; every :data:`CONTROL_STEPS` each arm in
        ``targets`` gets its servo targets (the others hold theirs). With
        ``stall``, that arm stops where it is once the string is taut (an arm
        pulls up to a force limit, as the mocap hands do)."""
        m, d, rope = self.m, self.d, self.rope
        r = self.s.diameter_mm / 2
        self.started = self.started or label != "settle"
        stalled = False
        aims: dict[int, Array] = {}
        for k in range(1, steps + 1):
            if self.failure:
                return
            if (k - 1) % CONTROL_STEPS == 0:
                u = min(1.0, (k - 1 + CONTROL_STEPS) / steps)
                for arm in self.arms:
                    t = targets.get(arm.index)
                    if t is not None and not (stalled and arm is stall):
                        kind, f = t
                        if kind == "tool":
                            aims[arm.index] = f(u)
                            arm.solve(aims[arm.index])
                        else:
                            arm.set_q(f(u))
                    q = arm.q
                    qd = (q - arm.q_prev) / (CONTROL_STEPS * self.dt)
                    arm.q_prev = q
                    d.ctrl[arm.act] = np.clip(q + arm.lead * qd, arm.lower, arm.upper)
            mujoco.mj_step(m, d)
            for hook in self.on_step:
                hook()
            if not np.isfinite(d.qpos).all():
                self.failure = f"the solver diverged at t = {d.time:.2f} s ({label})"
                return
            depth, where = _run._self_contact(d, rope.flex)
            if k % 10 == 0:
                x = self.points()
                g_depth, g_where = _run._geometric_overlap(x, r, self.pairs)
                if g_depth > depth:
                    depth, where = g_depth, g_where * MM
                now = float(np.linalg.norm(np.diff(x, axis=0), axis=1).max() / self.s.spacing_mm)
                self.stretch = max(self.stretch, now)
                self.watch.observe(x)
                if stall is not None and not stalled and now > STALL_STRETCH:
                    stalled = True
                    self.events.append(f"{label} stopped at t = {d.time:.2f} s: string taut")
                self._log_contacts(label)
                for i, aim in aims.items():
                    tool = d.site_xpos[self.arms[i].site] / MM
                    self.track = max(self.track, float(np.linalg.norm(tool - aim)))
            if depth > self.worst.depth_mm:
                w = np.asarray(where) / MM
                p = (float(w[0]), float(w[1]), float(w[2]))
                kind = _KIND.get(label.split(":")[0], label.split(":")[0])
                self.worst = Overlap(depth, float(d.time), p, kind, _run._nearest(self.planned, p))
            frame = self.renderer is not None and self.on_frame is not None
            if frame and d.time >= self.frame_at - 1e-9:
                self.renderer.update_scene(d, camera=self.camera)
                self.on_frame(float(d.time), self.renderer.render())  # type: ignore[misc]
                self.frame_at += 1.0 / self.fps
            if k % 25 == 0:
                self.bar.update(25)

    def _log_contacts(self, label: str) -> None:
        m, d, flex = self.m, self.d, self.rope.flex
        mine = set().union(*(arm.geoms for arm in self.arms))
        if self.tool_geom is not None:
            mine.add(self.tool_geom)
        for i in range(d.ncon):
            c = d.contact[i]
            g0, g1 = int(c.geom[0]), int(c.geom[1])
            if c.flex[0] == flex and g1 in mine:
                g, other = g1, "string"
            elif c.flex[1] == flex and g0 in mine:
                g, other = g0, "string"
            elif g0 >= 0 and g1 >= 0 and ((g0 in mine) != (g1 in mine)):
                g, o = (g0, g1) if g0 in mine else (g1, g0)
                if o not in self.fixture_geoms:
                    continue
                other = m.geom(o).name
            else:
                continue
            mujoco.mj_contactForce(m, d, i, self._force)
            f = float(abs(self._force[0]))
            key = (m.geom(g).name, other)
            was = self.peaks.get(key) or Contact(key[0], other, 0.0, 0.0, label)
            if f > was.max_force_n:
                was = dataclasses.replace(was, max_force_n=f, time_s=float(d.time), move=label)
            depth = -float(c.dist) / MM
            if depth > was.depth_mm and (other != "string" or self._astray(g, c.pos, label)):
                was = dataclasses.replace(
                    was, depth_mm=depth, depth_time_s=float(d.time), depth_move=label
                )
            self.peaks[key] = was

    def _astray(self, geom: int, at: Array, label: str) -> bool:
        """Whether an arm's contact with the string at ``at`` (m) is not with
        the cord its fingers hold or close on: a vertex more than
        :data:`HELD_VERTICES` along the string from the one at its tool, or
        the one it holds or last held (fingers opening on it after a grasp);
        for a carried tool, from the one at its eye. The opening settle is
        left out: without a bodkin, the start shape stands the tail's bight up
        where the holding hand is."""
        if label == "settle" and not self.started:
            return False
        x = self.rope.points(self.d)
        near = int(np.argmin(np.linalg.norm(x - at, axis=1)))
        if geom == self.tool_geom:  # a tool holds the cord at its eye
            return self.eye is None or abs(near - self.eye) > HELD_VERTICES
        arm = next(a for a in self.arms if geom in a.geoms)
        tool = int(np.argmin(np.linalg.norm(x - self.d.site_xpos[arm.site], axis=1)))
        # the cord at the tool, or the one the fingers hold or are opening on
        ref = [tool] + ([arm.held] if arm.held is not None else [])
        return min(abs(near - v) for v in ref) > HELD_VERTICES

    # -- what an arm does ----------------------------------------------------

    def hold(self, label: str, seconds: float) -> None:
        self.step({}, self.secs(seconds), label)

    def move_tool(
        self, arm: Arm, f: Callable[[float], Array], seconds: float, label: str, **kw: Any
    ) -> None:
        self.step({arm.index: ("tool", f)}, self.secs(seconds), label, **kw)

    def move_joints(self, arm: Arm, q: Array, seconds: float, label: str) -> None:
        """To joint positions ``q`` on a minimum-jerk profile."""
        q0 = arm.q
        path = ("q", lambda u: q0 + (q - q0) * min_jerk(u))
        self.step({arm.index: path}, self.secs(seconds), label)

    def straight(self, arm: Arm, to: Array, seconds: float, label: str, **kw: Any) -> None:
        """The tool in a straight line to ``to`` (mm) on a minimum-jerk profile."""
        here = arm.tool_mm()
        self.move_tool(arm, lambda u: here + (to - here) * min_jerk(u), seconds, label, **kw)

    def open_and_lift(self, arm: Arm, label: str, seconds: float) -> None:
        """Open the fingers, then lift the tool straight up by ``LIFT_MM``."""
        self.d.ctrl[arm.grip] = arm.opened
        self.hold(label + ":open", 0.25)
        self.straight(arm, arm.tool_mm() + np.array([0.0, 0.0, LIFT_MM]), seconds, label + ":lift")
        arm.held = None  # clear of the cord it held

    def go_home(self, arm: Arm, label: str, seconds: float = 1.5) -> None:
        self.move_joints(arm, np.array(arm.robot.home), seconds, label + ":home")

    def release_and_retreat(self, arm: Arm, label: str) -> None:
        """Let go (equality off, then the fingers open), lift, go home."""
        self.grasp_off(arm)
        self.open_and_lift(arm, label, 0.6)
        self.go_home(arm, label)

    def take_tool(self, arm: Arm, at: Array, seconds: float, label: str, what: str) -> bool:
        """The open hand over a resting tool whose grip is at ``at`` (mm), down,
        close; False (with ``failure`` set) if ``at`` is out of reach."""
        if not self.over(arm, at, seconds, label):
            self.failure = f"{arm.who} cannot reach the {what} at {at.round(1).tolist()} mm"
            return False
        self.d.ctrl[arm.grip] = arm.opened
        self.straight(arm, at, 0.6, label + ":descend")
        self.d.ctrl[arm.grip] = arm.closed
        self.hold(label + ":close", 0.25)
        return True

    def over(self, arm: Arm, p: Array, seconds: float, label: str) -> bool:
        """In joint space to the tool ``LIFT_MM`` above ``p``; False if out of reach."""
        q_from = arm.q
        err = arm.reach(p + np.array([0.0, 0.0, LIFT_MM]))
        q_above = arm.q
        arm.set_q(q_from)
        self.move_joints(arm, q_above, seconds, label + ":over")
        return err < 1.0

    def grasp(
        self,
        arm: Arm,
        vertex: int,
        label: str,
        posts: Array,
        after: Callable[[Arm], None] | None = None,
        yaws: list[float] | None = None,
    ) -> bool:
        """From where the arm is: above ``vertex`` where it lies, down with the
        fingers open, close, take hold; a miss opens, lifts and tries the next
        yaw of ``yaws`` (by default :meth:`grasp_yaws`). False (with
        ``failure`` set) when every try missed. ``after(arm)`` runs once it
        holds."""
        d = self.d
        x = self.points()
        p = x[vertex]
        if yaws is None:
            yaws = self.grasp_yaws(arm, _before(x, vertex), p, posts)
        misses: list[str] = []
        for attempt, turn in enumerate(yaws[:GRASP_TRIES]):
            arm.set_yaw(turn)
            self.over(arm, p, 1.5 if attempt == 0 else 0.8, label)
            start = arm.tool_mm()

            def down(u: float, start: Array = start) -> Array:  # onto the vertex where it is now
                now: Array = self.rope.points(d)[vertex] / MM
                now[2] = max(now[2], arm.reach_past + FINGERTIP_CLEAR_MM)
                return start + (now - start) * min_jerk(u)

            self.move_tool(arm, down, 0.6, label + ":descend")
            where = self.close_on(arm, vertex, label)
            if where is None:
                if after is not None:
                    after(arm)
                return True
            misses.append(where)
            self.open_and_lift(arm, label, 0.5)
            p = self.points()[vertex]
        self.failure = (
            f"the gripper missed the string {len(misses)} times ({misses[0]}) "
            f"by t = {d.time:.2f} s ({label})"
        )
        return False

    def close_on(self, arm: Arm, vertex: int, label: str) -> str | None:
        """Close the fingers; when ``vertex`` is between them, take hold of it
        and count the grasp (``None``), else say where it is (a miss)."""
        d = self.d
        d.ctrl[arm.grip] = arm.closed
        self.hold(label + ":close", 0.25)
        frame = d.site_xmat[arm.site].reshape(3, 3)
        pts = self.rope.points(d)
        # the centreline from halfway to the vertex before to halfway to the one after
        ends = [pts[max(vertex - 1, 0)], pts[min(vertex + 1, len(pts) - 1)]]
        u = np.linspace(0.0, 0.5, 10)[:, None]
        cord = np.vstack([pts[vertex]] + [pts[vertex] + u * (e - pts[vertex]) for e in ends])
        axis = (d.xpos[arm.fingers[0]] - d.xpos[arm.fingers[1]]) @ frame
        axis /= np.linalg.norm(axis)
        box = finger_corners_mm(self.m, d, arm.site, arm.fingers)
        held, where = between_fingers((cord - d.site_xpos[arm.site]) / MM @ frame, axis, box)
        # and the fingers shut on it: a rod caught between a finger and the cord holds them open
        short = float(np.max(d.qpos[arm.f_idx] - arm.closed)) / MM
        if short > FINGERS_SHUT_MM:
            held = False
            where += f", the fingers {short:.1f} mm short of closed"
        at = np.round(pts[vertex] / MM, 1).tolist()
        where += f", tool yaw {arm.yaw % 360:.0f} deg, the string at {at} mm"
        if held:
            self.events.append(
                f"{label}: {arm.who}'s fingers closed on the string ({where}) at t = {d.time:.2f} s"
            )
            self.grasp_on(arm, vertex)
            self.executed += 1
            return None
        self.events.append(
            f"{label}: missed the string ({where}) at t = {d.time:.2f} s; open and lift"
        )
        return where

    def finger_phi(self, arm: Arm) -> tuple[float, float]:
        """The fingers' opening axis seen from above against the tool's x axis
        (degrees), and how far from the tool a finger reaches when open (mm)."""
        d = self.d
        spread = d.xpos[arm.fingers[0]] - d.xpos[arm.fingers[1]]
        tool_x = d.site_xmat[arm.site].reshape(3, 3)[:, 0]
        phi = math.degrees(math.atan2(spread[1], spread[0]) - math.atan2(tool_x[1], tool_x[0]))
        reach = (arm.opened - arm.closed) / MM + float(np.linalg.norm(spread)) / MM / 2 + 4.0
        return phi, reach

    def fingertips_past(self, arm: Arm) -> float:
        """How far the fingers' boxes reach past the tool site along its z
        axis (mm; 0 when they end above it)."""
        return fingertip_reach_mm(self.m, self.d, arm.site, arm.fingers)

    def roomiest(self, arm: Arm, vertex: int, spare: int, posts: Array) -> int:
        """``vertex``, or of the ``spare`` vertices after it along the string
        (away from the string's end it is at), the first where the open
        fingers keep :data:`ROOM_MM` from the fixtures at some yaw; the
        clearest when none does. A tip let go beside a rod is held a little
        farther back, where the fingers fit."""
        x = self.points()
        step = -1 if vertex == len(x) - 1 else 1
        best, most = vertex, -math.inf
        for k in range(spare + 1):
            v = vertex + step * k
            if not 0 <= v < len(x):
                break
            clear = max(c for c, _ in self.footprints(arm, _before(x, v), x[v], posts))
            if clear >= ROOM_MM:
                return v
            if clear > most:
                best, most = v, clear
        return best

    def footprints(
        self, arm: Arm, before: Array, at: Array, posts: Array
    ) -> list[tuple[float, float]]:
        """For each yaw tried at ``at`` (the strand coming from ``before``):
        how far the open fingers' footprint keeps from the fixtures (mm, at
        most 6) and the tool yaw, along the strand first, across it last."""
        phi, reach_mm = arm.phi_reach
        strand = math.degrees(math.atan2(at[1] - before[1], at[0] - before[0]))
        scored = []
        for delta in (0.0, 15.0, -15.0, 30.0, -30.0, 45.0, -45.0, 60.0, -60.0, 75.0, -75.0, 90.0):
            theta = math.radians(strand + delta)  # the fingers' opening axis
            axis = np.array([math.cos(theta), math.sin(theta)])
            pad = np.array([-axis[1], axis[0]])
            tips = np.array(
                [
                    at[:2] + side * out * axis + w * pad
                    for side in (-1.0, 1.0)
                    for out in (reach_mm - 8.0, reach_mm)
                    for w in (-PAD_HALF_MM, 0.0, PAD_HALF_MM)
                ]
            )
            gap = np.linalg.norm(tips[:, None, :] - posts[None, :, :2], axis=2) - posts[None, :, 2]
            scored.append((min(float(gap.min(initial=1e9)), 6.0), strand + delta - phi))
        return scored

    def grasp_yaws(self, arm: Arm, before: Array, at: Array, posts: Array) -> list[float]:
        """The tool yaws to try, in turn, for a grasp at ``at`` of the strand
        coming from ``before``. First the one with the fingers opening along
        the strand, unless another (up to 90 degrees off) keeps their footprint
        clearly farther from the fixtures; then along, across and that one."""
        scored = self.footprints(arm, before, at, posts)
        clear, turned = max(scored, key=lambda c: c[0])
        first = turned if clear > scored[0][0] + 3.0 else scored[0][1]
        chosen: list[float] = []
        for y in (first, scored[0][1], scored[-1][1], turned):  # along, across the strand
            ahead = np.array([[math.cos(math.radians(y)), math.sin(math.radians(y)), 0.0]])
            near = travel_yaw(np.zeros(3), ahead, arm.yaw)
            if all(abs(near - c) > 10.0 for c in chosen):
                chosen.append(near)
        return chosen


def posts(m: Any) -> Array:
    """The rods and supports seen from above: rows of x, y, radius (mm)."""
    rows = []
    for g in range(m.ngeom):
        name = m.geom(g).name or ""
        if name.startswith(("rod", "support")) and "_" not in name and "/" not in name:
            radius = float(m.geom_size[g][0]) * (math.sqrt(2) if name.startswith("s") else 1.0)
            rows.append([m.geom_pos[g][0] / MM, m.geom_pos[g][1] / MM, radius / MM])
    return np.array(rows, dtype=float).reshape(-1, 3)


def _camera(a: ArmScene, view: View | None = None) -> Any:
    """A view of the board and the arms, or ``view``."""
    pts = np.asarray(a.scene.start) * MM
    centre = (pts.min(axis=0) + pts.max(axis=0)) / 2
    if view is not None:
        cam = mujoco.MjvCamera()
        cam.lookat[:] = [centre[0], centre[1], 0.02]
        cam.distance, cam.azimuth, cam.elevation = view
        return cam
    bases = np.array([[b.x_mm * MM, b.y_mm * MM, 0.0] for b in a.bases])
    cam = mujoco.MjvCamera()
    look = (centre + bases.mean(axis=0)) / 2
    cam.lookat[:] = [look[0], look[1], 0.15]
    far = max(float(np.linalg.norm(b - centre)) for b in bases)
    span = max(float(np.ptp(pts[:, :2], axis=0).max()), far)
    cam.distance = 2.2 * span + 0.3
    cam.azimuth, cam.elevation = 120.0, -40.0
    return cam
