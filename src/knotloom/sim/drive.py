"""Tying with robot arms: the arm controller and the run.

The tip follows the same routes the mocap hand follows in
:func:`knotloom.sim.run.simulate` (each move's waypoints from where the tool
is, on a minimum-jerk profile), but here a fixed-base arm carries it: every
:data:`CONTROL_STEPS` simulation steps the robots' mink IK
(:class:`knotloom.robots.ik.Solver`, warm-started, at most
:data:`IK_ITERATIONS` iterations, on the work cell without the string) gives
the joint targets, fed to the arm's position servos with velocity
feed-forward (``ctrl = q* + kv/kp q̇*``; without it the tool lags
``kv/kp`` = 0.1 s, 6-20 mm at the pass speed).

The gripper really holds the string: the grasp equality of
:mod:`knotloom.sim.arms` is on only while the fingers are closed, switched on
after they close and off before they open. A re-grasp the plan orders is,
for one arm, Lemma 3's: open, lift, retreat to the home pose, come back
above the tip where it now lies, descend with the fingers open along the
strand, close, grasp, and lift the tip back to where it was let go. At the
end the arm lets go and retreats home, and only then is the string judged
(by the judge of :mod:`knotloom.sim.run`). Contacts of arm geoms with the
string and with the fixtures are recorded with their peak force.
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
import time
from collections.abc import Callable
from typing import Any, Literal

import mink
import mujoco
import numpy as np
from tqdm import tqdm

from knotloom.errors import KnotInputError, RenderError
from knotloom.robots.ik import Solver, tool_rotation
from knotloom.sim import run as _run
from knotloom.sim.arms import ArmScene, closed_fingers, joint_addresses, open_fingers
from knotloom.sim.run import Contact, FrameSink, Overlap, Simulation
from knotloom.sim.scene import MM, Rope

__all__ = [
    "BEST_YAW",
    "CONTROL_STEPS",
    "GRASP_DEPTH_MM",
    "GRASP_PAD_MM",
    "GRASP_TOLERANCE_MM",
    "GRASP_TRIES",
    "IK_ITERATIONS",
    "LIFT_MM",
    "OPEN_MARGIN_MM",
    "PAD_HALF_MM",
    "Yaw",
    "simulate_arms",
]

CONTROL_STEPS = 5  # the IK and the servo targets are updated every 10 ms
IK_ITERATIONS = 8
LIFT_MM = 50.0  # how far the tool rises after letting go, and waits above a grasp
PAD_HALF_MM = 10.0  # half the width of a finger's pad, for keeping grasps clear of fixtures
GRASP_TRIES = 3  # yaws tried before a re-grasp gives up
OPEN_MARGIN_MM = 8.0  # each finger opens this far beyond closed on the cord (16 mm more gap)
GRASP_TOLERANCE_MM = 4.0  # between the fingers: the tip vertex this near the tool across them
GRASP_PAD_MM = 10.0  # and this near along the pads' width
GRASP_DEPTH_MM = 15.0  # and along the fingers: a tip on the table lies below the tool

Yaw = Literal["auto", "base", "travel"]
"""The tool's yaw while it carries the tip: along the base's x axis, or along
each move's direction of travel; ``auto`` is what ties most for the arm
(measured: ``travel`` for the SCARA, ``base`` for the Panda)."""

BEST_YAW: dict[str, Yaw] = {"scara": "travel", "panda": "base"}

Array = np.ndarray
_KIND = {"final": "release"}  # the step's move as sim.json names it (regrasp:lift is regrasp)


def _min_jerk(u: float) -> float:
    u = min(max(u, 0.0), 1.0)
    return u**3 * (10 - 15 * u + 6 * u * u)


class _Arm:
    """One arm: its IK, its joints in the simulation and its servo targets."""

    def __init__(self, a: ArmScene, arm: int, m: Any) -> None:
        r = a.robot
        prefix = a.prefixes[arm]
        self.robot = r
        self.solver = Solver(a.cell, arm)
        self.cell_q = np.zeros(a.cell.model.nq)
        self.cell_idx = a.cell.qpos_index(arm)
        self.cell_q[self.cell_idx] = r.home
        self.q_idx = joint_addresses(m, [prefix + j for j in r.joints])
        self.f_idx = joint_addresses(m, [prefix + j for j in r.finger_joints])
        self.act = np.array([m.actuator(prefix + j).id for j in r.joints])
        self.grip = int(m.actuator(prefix + "gripper").id)
        kp = m.actuator_gainprm[self.act, 0]
        kv = -m.actuator_biasprm[self.act, 2]
        self.lead = kv / kp
        self.lower, self.upper = np.array(r.lower), np.array(r.upper)
        self.site = int(m.site(prefix + r.tool_site).id)
        self.eq = a.grasp(arm)
        self.fingers = [int(m.jnt_bodyid[m.joint(prefix + j).id]) for j in r.finger_joints]
        self.closed = closed_fingers(r)
        # open only as wide as a grasp needs: wide-open fingers land on the rods nearby
        self.opened = open_fingers(r, OPEN_MARGIN_MM)
        self.q_prev = self.q.copy()
        self.yaw = float(a.bases[arm].yaw_deg)
        self.base_yaw = self.yaw
        self.ik_calls, self.ik_seconds = 0, 0.0
        geoms = [g for g in range(m.ngeom) if m.body(m.geom_bodyid[g]).name.startswith(prefix)]
        self.geoms = set(geoms)

    @property
    def q(self) -> Array:
        return np.array(self.cell_q[self.cell_idx])

    def set_q(self, q: Array) -> None:
        self.cell_q[self.cell_idx] = q

    def set_yaw(self, yaw_deg: float) -> None:
        self.yaw = yaw_deg
        self.solver.rotation = mink.SO3.from_matrix(tool_rotation(yaw_deg))

    def solve(self, p_mm: Array, iterations: int = IK_ITERATIONS) -> float:
        sol = self.solver.solve(np.asarray(p_mm, dtype=float)[None], self.cell_q, iterations)
        self.ik_calls += 1
        self.ik_seconds += sol.seconds
        self.cell_q = np.array(sol.qpos[-1])
        return float(sol.error_mm[-1])

    def tool_mm(self) -> Array:
        return self.solver.tool_mm(self.cell_q)


def _joint_line(a: Array, b: Array) -> Callable[[float], Array]:
    return lambda u: a + (b - a) * _min_jerk(u)


def _segment(a: Array, b: Array) -> Callable[[float], Array]:
    """From ``a`` to ``b`` on a minimum-jerk profile."""
    return lambda u: a + (b - a) * _min_jerk(u)


def _timed(route: Callable[[float], Array]) -> Callable[[float], Array]:
    return lambda u: route(_min_jerk(u))


def _travel_yaw(here: Array, way: Array, current: float) -> float:
    """The direction from ``here`` to the end of ``way`` seen from above, of the
    two opposite ones (the gripper is symmetric) the nearer to ``current``."""
    d = way[-1][:2] - here[:2]
    if float(np.hypot(*d)) < 1.0:
        return current
    yaw = math.degrees(math.atan2(d[1], d[0]))
    best = min((yaw + k * 180.0 for k in range(-3, 4)), key=lambda y: abs(y - current))
    return best


def simulate_arms(
    a: ArmScene,
    *,
    progress: bool = False,
    on_frame: FrameSink | None = None,
    fps: float = 10.0,
    frame_size: tuple[int, int] = (640, 480),
    yaw: Yaw = "auto",
    ghost: bool = False,
    restore: bool = True,
) -> Simulation:
    """Tie ``a.scene`` with ``a``'s arm and judge the string after the arm has
    let go and retreated home.

    ``ghost`` (a diagnosis, never a result) lets the hand and the fingers
    pass through everything; ``restore`` lifts a re-grasped tip back to where
    it was let go before the run goes on.
    """
    if a.robot.arms != 1:
        raise KnotInputError(
            f"simulate --robot {a.robot.name}: only one arm is simulated yet "
            "(the pair's hand-overs are not)"
        )
    if on_frame is not None and "mujoco" not in sys.modules:
        os.environ.setdefault("MUJOCO_GL", "egl")
    if yaw == "auto":
        yaw = BEST_YAW.get(a.robot.arm, "base")
    s = a.scene
    m = a.model
    d = mujoco.MjData(m)
    rope = Rope(m, mujoco)
    arm = _Arm(a, 0, m)
    if ghost:
        for g in arm.geoms:
            name = m.body(m.geom_bodyid[g]).name
            if any(k in name for k in ("hand", "finger", "wrist")):
                m.geom_contype[g] = m.geom_conaffinity[g] = 0
    dt = float(m.opt.timestep)
    tip = a.tip_vertex
    planned = _run._planned_crossings(s)
    pairs = np.triu_indices(s.vertices - 1, k=2)
    r = s.diameter_mm / 2
    events: list[str] = []
    peaks: dict[tuple[str, str], Contact] = {}
    fixture_geoms = {
        g for g in range(m.ngeom) if (m.geom(g).name or "").startswith(("rod", "support", "table"))
    }
    force = np.zeros(6)
    state: dict[str, Any] = {"worst": Overlap(0.0, 0.0, (0.0, 0.0, 0.0), "start", None)}
    stretch = 1.0
    failure: str | None = None
    interrupted = False
    executed = 0
    track = 0.0

    # the start: the string at the scene's start shape, the arm on the tip, fingers closed
    rope.set_points(m, d, np.asarray(s.start) * MM)
    tip0 = np.asarray(s.start[-1], dtype=float)
    if yaw == "travel":
        first = next((mv for mv in s.moves if mv.paths), None)
        if first is not None:
            way = np.asarray(dict(first.paths)["tip"], dtype=float)
            arm.set_yaw(_travel_yaw(tip0, way, arm.yaw))
    err = math.inf
    for _ in range(10):
        err = arm.solve(tip0, 200)
        if err < 0.05:
            break
    if err > 1.0:
        raise KnotInputError(f"the arm cannot reach the tip's start {tip0.round(1).tolist()} mm")
    d.qpos[arm.q_idx] = arm.q
    d.qpos[arm.f_idx] = arm.closed
    d.ctrl[arm.act] = arm.q
    d.ctrl[arm.grip] = arm.closed
    arm.q_prev = arm.q
    mujoco.mj_forward(m, d)
    # the fingers' opening axis, seen from above, against the tool's x axis (the yaw)
    spread = d.xpos[arm.fingers[0]] - d.xpos[arm.fingers[1]]
    tool_x = d.site_xmat[arm.site].reshape(3, 3)[:, 0]
    phi = math.degrees(math.atan2(spread[1], spread[0]) - math.atan2(tool_x[1], tool_x[0]))
    reach_mm = (arm.opened - arm.closed) / MM + float(np.linalg.norm(spread)) / MM / 2 + 4.0
    posts = _posts(m)

    def grasp_yaws(before: Array, at: Array) -> list[float]:
        """The tool yaws to try, in turn, for a grasp at ``at`` of the strand
        coming from ``before``. First the one with the fingers opening along
        the strand, unless another (up to 90 degrees off) keeps their footprint
        clearly farther from the fixtures; then along, across and that one."""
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
        clear, turned = max(scored, key=lambda c: c[0])
        first = turned if clear > scored[0][0] + 3.0 else scored[0][1]
        out = [first, scored[0][1], scored[-1][1], turned]  # along, across the strand
        chosen: list[float] = []
        for y in out:
            near = _travel_yaw(
                np.zeros(3),
                np.array([[math.cos(math.radians(y)), math.sin(math.radians(y)), 0.0]]),
                arm.yaw,
            )
            if all(abs(near - c) > 10.0 for c in chosen):
                chosen.append(near)
        return chosen

    def grasp_on() -> None:
        """Take hold of the tip vertex where it lies between the fingers now."""
        body = int(m.site_bodyid[arm.site])
        rot = d.xmat[body].reshape(3, 3)
        m.eq_data[arm.eq, :3] = 0.0
        m.eq_data[arm.eq, 3:6] = rot.T @ (rope.points(d)[tip] - d.xpos[body])
        d.eq_active[arm.eq] = 1

    grasp_on()

    renderer = camera = None
    if on_frame is not None:
        try:
            renderer = mujoco.Renderer(m, height=frame_size[1], width=frame_size[0])
        except Exception as error:
            backend = os.environ.get("MUJOCO_GL", "glfw")
            raise RenderError(
                f"offscreen rendering failed with MUJOCO_GL={backend} ({error}); "
                "EGL needs libegl1 and libegl-mesa0, MUJOCO_GL=osmesa needs libosmesa6"
            ) from None
        camera = _camera(a)
    frame_at = [0.0]
    bar = tqdm(
        total=round((s.duration_s + 8.0 * _run.planned_regrasps(s) + 5.0) / dt),
        unit="step",
        disable=not progress,
        leave=False,
        file=sys.stderr,
    )

    def log_contacts(label: str) -> None:
        for i in range(d.ncon):
            c = d.contact[i]
            g0, g1 = int(c.geom[0]), int(c.geom[1])
            if c.flex[0] == rope.flex and g1 in arm.geoms:
                g, other = g1, "string"
            elif c.flex[1] == rope.flex and g0 in arm.geoms:
                g, other = g0, "string"
            elif g0 >= 0 and g1 >= 0 and ((g0 in arm.geoms) != (g1 in arm.geoms)):
                g, o = (g0, g1) if g0 in arm.geoms else (g1, g0)
                if o not in fixture_geoms:
                    continue
                other = m.geom(o).name
            else:
                continue
            mujoco.mj_contactForce(m, d, i, force)
            f = float(abs(force[0]))
            key = (m.geom(g).name, other)
            if key not in peaks or f > peaks[key].max_force_n:
                peaks[key] = Contact(key[0], other, f, float(d.time), label)

    def step_to(
        q_of_u: Callable[[float], Array] | None,
        steps: int,
        tip_of_u: Callable[[float], Array] | None = None,
        label: str = "",
    ) -> None:
        """``steps`` simulation steps; every :data:`CONTROL_STEPS` the servo
        targets come from ``q_of_u(u)`` or from the IK of ``tip_of_u(u)`` (mm)."""
        nonlocal stretch, failure, track
        target = None
        for k in range(1, steps + 1):
            if failure:
                return
            if (k - 1) % CONTROL_STEPS == 0:
                u = min(1.0, (k - 1 + CONTROL_STEPS) / steps)
                if tip_of_u is not None:
                    target = tip_of_u(u)
                    arm.solve(target)
                elif q_of_u is not None:
                    arm.set_q(q_of_u(u))
                q = arm.q
                qd = (q - arm.q_prev) / (CONTROL_STEPS * dt)
                arm.q_prev = q
                d.ctrl[arm.act] = np.clip(q + arm.lead * qd, arm.lower, arm.upper)
            mujoco.mj_step(m, d)
            if not np.isfinite(d.qpos).all():
                failure = f"the solver diverged at t = {d.time:.2f} s ({label})"
                return
            depth, where = _run._self_contact(d, rope.flex)
            if k % 10 == 0:
                x = rope.points(d) / MM
                g_depth, g_where = _run._geometric_overlap(x, r, pairs)
                if g_depth > depth:
                    depth, where = g_depth, g_where * MM
                stretch = max(
                    stretch, float(np.linalg.norm(np.diff(x, axis=0), axis=1).max() / s.spacing_mm)
                )
                log_contacts(label)
                if target is not None:
                    track = max(track, float(np.linalg.norm(d.site_xpos[arm.site] / MM - target)))
            if depth > state["worst"].depth_mm:
                w = np.asarray(where) / MM
                p = (float(w[0]), float(w[1]), float(w[2]))
                kind = _KIND.get(label.split(":")[0], label.split(":")[0])
                state["worst"] = Overlap(depth, float(d.time), p, kind, _run._nearest(planned, p))
            if renderer is not None and on_frame is not None and d.time >= frame_at[0] - 1e-9:
                renderer.update_scene(d, camera=camera)
                on_frame(float(d.time), renderer.render())
                frame_at[0] += 1.0 / fps
            if k % 25 == 0:
                bar.update(25)

    def secs(t: float) -> int:
        return max(1, round(t / dt))

    def hold(label: str, seconds: float) -> None:
        q = arm.q
        step_to(lambda u: q, secs(seconds), label=label)

    def open_and_lift(label: str, seconds: float) -> None:
        """Open the fingers, then lift the tool straight up by ``LIFT_MM``."""
        d.ctrl[arm.grip] = arm.opened
        hold(label + ":open", 0.25)
        here = arm.tool_mm()
        step_to(
            None,
            secs(seconds),
            tip_of_u=_segment(here, here + np.array([0.0, 0.0, LIFT_MM])),
            label=label + ":lift",
        )

    def release_and_retreat(label: str) -> None:
        """Let go (equality off, then the fingers open), lift, go home."""
        d.eq_active[arm.eq] = 0
        open_and_lift(label, 0.6)
        q_up, home = arm.q, np.array(arm.robot.home)
        step_to(lambda u: q_up + (home - q_up) * _min_jerk(u), secs(1.5), label=label + ":home")

    def approach_and_grasp(label: str, next_way: Array | None) -> bool:
        """From home: above the tip where it lies, down with the fingers open,
        close, take hold; a miss opens, lifts and tries the next yaw of
        :func:`grasp_yaws`. False (with ``failure`` set) when every try missed."""
        nonlocal executed, failure
        x = rope.points(d) / MM
        p = x[tip]
        yaws = grasp_yaws(x[tip - 1], p)
        misses: list[str] = []
        for attempt, turn in enumerate(yaws[:GRASP_TRIES]):
            arm.set_yaw(turn)
            q_from = arm.q
            for _ in range(5):
                if arm.solve(p + np.array([0.0, 0.0, LIFT_MM]), 200) < 0.05:
                    break
            q_above = arm.q
            arm.set_q(q_from)
            step_to(
                _joint_line(q_from, q_above),
                secs(1.5 if attempt == 0 else 0.8),
                label=label + ":over",
            )
            start = arm.tool_mm()

            def down(u: float, start: Array = start) -> Array:  # onto the tip where it is now
                now: Array = rope.points(d)[tip] / MM
                return start + (now - start) * _min_jerk(u)

            step_to(None, secs(0.6), tip_of_u=down, label=label + ":descend")
            d.ctrl[arm.grip] = arm.closed
            hold(label + ":close", 0.25)
            off = (rope.points(d)[tip] - d.site_xpos[arm.site]) / MM
            axis = d.xpos[arm.fingers[0]] - d.xpos[arm.fingers[1]]
            axis /= np.linalg.norm(axis)
            z = d.site_xmat[arm.site].reshape(3, 3)[:, 2]
            across, depth = float(abs(off @ axis)), float(abs(off @ z))
            pad = float(np.sqrt(max(0.0, off @ off - across**2 - depth**2)))
            where = (
                f"{across:.1f} mm across the fingers, {pad:.1f} mm along the pads, "
                f"{depth:.1f} mm deep, tool yaw {turn % 360:.0f} deg"
            )
            if across <= GRASP_TOLERANCE_MM and pad <= GRASP_PAD_MM and depth <= GRASP_DEPTH_MM:
                events.append(
                    f"{label}: the fingers closed on the tip ({where}) at t = {d.time:.2f} s"
                )
                grasp_on()
                executed += 1
                if yaw == "travel" and next_way is not None:
                    arm.set_yaw(_travel_yaw(p, next_way, arm.yaw))
                return True
            misses.append(where)
            events.append(f"{label}: missed the tip ({where}) at t = {d.time:.2f} s; open and lift")
            open_and_lift(label, 0.5)
            p = rope.points(d)[tip] / MM
        failure = (
            f"the gripper missed the tip {len(misses)} times ({misses[0]}) "
            f"by t = {d.time:.2f} s ({label})"
        )
        return False

    wall = time.perf_counter()
    held = None
    try:
        moves = list(s.moves)
        for n, mv in enumerate(moves):
            if failure:
                break
            bar.set_description(mv.kind)
            if mv.kind == "regrasp":
                let_go = arm.tool_mm()
                release_and_retreat("regrasp")
                after = next((x for x in moves[n + 1 :] if x.paths), None)
                onward = None if after is None else np.asarray(dict(after.paths)["tip"], float)
                if not approach_and_grasp("regrasp", onward):
                    break
                if restore:
                    back = _segment(arm.tool_mm(), let_go)
                    step_to(None, secs(0.6), tip_of_u=back, label="regrasp:restore")
                continue
            if mv.paths:
                way = np.asarray(dict(mv.paths)["tip"], dtype=float)
                here = arm.tool_mm()
                if yaw == "travel":
                    arm.set_yaw(_travel_yaw(here, way, arm.yaw))
                route = _run._route(here, way)
                step_to(None, secs(mv.duration_s), tip_of_u=_timed(route), label=mv.kind)
            else:
                hold(mv.kind, mv.duration_s)
        if not failure:
            held = _run._judge(
                s, rope.points(d) / MM, state["worst"], stretch, float(d.time), 1.0,
                None, False, planned, [],
            )  # fmt: skip
            events.append(
                "while the arm still held the tip: "
                + ("the knot was right" if held.success else f"{held.failure}")
            )
            # Lemma 3: let go and retreat home, then judge
            release_and_retreat("final")
            hold("final:settle", 1.0)
    except KeyboardInterrupt:
        interrupted = True
        failure = f"interrupted at t = {d.time:.2f} s"
    finally:
        bar.close()
        if renderer is not None:
            renderer.close()
    wall = time.perf_counter() - wall
    if ghost:
        events.append("ghost: the hand and fingers collided with nothing (a diagnosis)")
    events.append(f"worst tool tracking error {track:.1f} mm")
    if arm.ik_calls:
        events.append(
            f"IK: {arm.ik_calls} solves, {1e3 * arm.ik_seconds / arm.ik_calls:.2f} ms each"
        )
    final = rope.points(d) / MM
    result = _run._judge(
        s, final, state["worst"], stretch, float(d.time), wall, failure, interrupted, planned,
        events,
    )  # fmt: skip
    contacts = sorted(peaks.values(), key=lambda c: -c.max_force_n)
    return dataclasses.replace(
        result,
        robot=a.robot.name,
        regrasps_planned=_run.planned_regrasps(s),
        regrasps_executed=executed,
        arm_contacts=tuple(c for c in contacts if c.other == "string"),
        fixture_contacts=tuple(c for c in contacts if c.other != "string"),
    )


def _posts(m: Any) -> Array:
    """The rods and supports seen from above: rows of x, y, radius (mm)."""
    rows = []
    for g in range(m.ngeom):
        name = m.geom(g).name or ""
        if name.startswith(("rod", "support")) and "_" not in name:
            radius = float(m.geom_size[g][0]) * (math.sqrt(2) if name.startswith("s") else 1.0)
            rows.append([m.geom_pos[g][0] / MM, m.geom_pos[g][1] / MM, radius / MM])
    return np.array(rows, dtype=float).reshape(-1, 3)


def _camera(a: ArmScene) -> Any:
    """A view of the board and the arm."""
    pts = np.asarray(a.scene.start) * MM
    centre = (pts.min(axis=0) + pts.max(axis=0)) / 2
    bases = np.array([[b.x_mm * MM, b.y_mm * MM, 0.0] for b in a.bases])
    cam = mujoco.MjvCamera()
    look = (centre + bases.mean(axis=0)) / 2
    cam.lookat[:] = [look[0], look[1], 0.15]
    span = max(float(np.ptp(pts[:, :2], axis=0).max()), float(np.linalg.norm(bases[0] - centre)))
    cam.distance = 2.2 * span + 0.3
    cam.azimuth, cam.elevation = 120.0, -40.0
    return cam
