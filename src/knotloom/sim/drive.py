"""Tying and untangling with robot arms: what the arms do, move by move.

The tip follows the same routes the mocap hand follows in
:func:`knotloom.sim.run.simulate` (each move's waypoints from where the tool
is, on a minimum-jerk profile), but a fixed-base arm carries it, driven by
:class:`knotloom.sim.control.Driver`.

Tying: the first pass, where the plan allows it, is made with the bodkin
(:mod:`knotloom.sim.push`) and ends with the cord's end taken beyond the
last crossing. Every other re-grasp the plan orders (and the first, where
there is no bodkin pass) is Lemma 3's: open, lift, retreat to the home pose,
come back above the tip where it now lies, descend with the fingers open
along the strand, close, grasp, and lift the tip back to where it was let
go (the tip, not the tool: each grasp holds the string where it falls
between the fingers, and the tool then follows the tip's path by that
offset). A pair re-grasps in relay: the holding arm lets go
and goes home, and the other, standing on the far side of the board, takes
the tip where it lies and draws the pass. (A hand-over in the air, as
``knotloom trajectory`` plans it, would have the holder's fingers behind the
tip for the taker to grasp it ahead of them; the simulated string's limp
lead trails behind the fingers or swings aside instead, measured on 3_1.)

Untangling: the arm holds the untangling rod (paper §4) as a tool and pushes
it along the plan's vectors, one cell after the other; the rod stays in the
last cell, standing in the board as a pin, while the string is grasped,
lifted so that the fingers pass over the knot's strands, and pulled (by the
second arm of a pair, whose first goes home meanwhile), then the rod's arm
takes it out.

At the end every arm lets go and retreats home (and the first draws the
bodkin back out), and only then is the string judged (by the judge of
:mod:`knotloom.sim.run`).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from typing import Literal

import mujoco
import numpy as np

from knotloom.errors import KnotInputError
from knotloom.mjlog import mujoco_warnings
from knotloom.sim import run as _run
from knotloom.sim.arms import (
    LIFT_MM,
    ROD_LENGTH_MM,
    ROD_REACH_MM,
    ArmScene,
    pull_rise,
    rod_push,
)
from knotloom.sim.control import Arm, Driver, View, min_jerk, posts, travel_yaw
from knotloom.sim.push import Carrier, bodkin_pass, withdraw
from knotloom.sim.run import Contact, FrameSink, Simulation
from knotloom.sim.scene import MM, Move

__all__ = ["BEST_YAW", "TIP_SPARE", "Yaw", "simulate_arms"]

Yaw = Literal["auto", "base", "travel"]
"""The tool's yaw while it carries the tip: along the base's x axis, or along
each move's direction of travel; ``auto`` is what ties most for the arm
(measured on 3_1, 4_1, 7_1 and the double coin: ``travel`` for both arms;
the slim-fingered Panda alone ties 2 of them with it, 1 with ``base``)."""

BEST_YAW: dict[str, Yaw] = {"scara": "travel", "panda": "travel"}
TIP_SPARE = 2  # a re-grasp may hold the string up to this many vertices back from its tip

Array = np.ndarray


def _timed(route: Callable[[float], Array]) -> Callable[[float], Array]:
    """``route`` on a minimum-jerk profile."""
    return lambda u: route(min_jerk(u))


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
    view: View | None = None,
) -> Simulation:
    """Tie (or untangle) ``a.scene`` with ``a``'s arms and judge the string after
    they have let go and retreated home.

    ``ghost`` (a diagnosis, never a result) lets the hands and the fingers
    pass through everything; ``restore`` lifts a re-grasped tip back to where
    it was let go before the run goes on; ``view`` sets the frames' camera
    (:data:`~knotloom.sim.control.View`). MuJoCo's warnings go among the
    result's events, as :func:`knotloom.sim.run.simulate` puts them.
    """
    with mujoco_warnings() as said:
        result = _simulate_arms(a, progress, on_frame, fps, frame_size, yaw, ghost, restore, view)
    return _run.warned(result, said)


def _simulate_arms(
    a: ArmScene,
    progress: bool,
    on_frame: FrameSink | None,
    fps: float,
    frame_size: tuple[int, int],
    yaw: Yaw,
    ghost: bool,
    restore: bool,
    view: View | None,
) -> Simulation:
    s = a.scene
    if yaw == "auto":
        yaw = BEST_YAW.get(a.robot.arm, "base")
    expected = s.duration_s + 8.0 * max(1, _run.planned_regrasps(s)) + 5.0
    drv = Driver(
        a,
        progress=progress,
        on_frame=on_frame,
        fps=fps,
        frame_size=frame_size,
        expected_s=expected,
        ghost=ghost,
        view=view,
    )
    wall = time.perf_counter()
    interrupted = False
    try:
        if s.mode == "tie":
            _tie(drv, a, yaw, restore)
        else:
            _untangle(drv, a)
    except KeyboardInterrupt:
        interrupted = True
        drv.failure = f"interrupted at t = {drv.d.time:.2f} s"
    finally:
        drv.close()
    wall = time.perf_counter() - wall
    events = drv.events
    if ghost:
        events.append("ghost: the hands and fingers collided with nothing (a diagnosis)")
    events.append(f"worst tool tracking error {drv.track:.1f} mm")
    calls = sum(arm.ik_calls for arm in drv.arms)
    if calls:
        seconds = sum(arm.ik_seconds for arm in drv.arms)
        events.append(f"IK: {calls} solves, {1e3 * seconds / calls:.2f} ms each")
    contacts = sorted(drv.peaks.values(), key=lambda c: -c.max_force_n)
    result = _run._judge(
        s, drv.points(), drv.worst, drv.stretch, float(drv.d.time), wall,
        drv.failure or _through(contacts, s.diameter_mm / 2), interrupted, drv.planned,
        events, at_pass=drv.watch.at_pass,
    )  # fmt: skip
    return dataclasses.replace(
        result,
        robot=a.robot.name,
        regrasps_planned=_run.planned_regrasps(s),
        regrasps_executed=drv.executed,
        arm_contacts=tuple(c for c in contacts if c.other == "string"),
        fixture_contacts=tuple(c for c in contacts if c.other != "string"),
    )


def _through(contacts: list[Contact], radius_mm: float) -> str | None:
    """The failure when an arm's geom went deeper into the string than its
    radius anywhere but the cord it holds: the string's centreline passed into
    the arm, which a real cord cannot, as the rope passing through itself."""
    on_string = [c for c in contacts if c.other == "string"]
    deepest = max(on_string, key=lambda c: c.depth_mm, default=None)
    if deepest is None or deepest.depth_mm <= radius_mm:
        return None
    what = "the bodkin" if deepest.geom == "bodkin" else f"the arm's {deepest.geom}"
    return (
        f"the string passed into {what}: {deepest.depth_mm:.1f} mm deep "
        f"at t = {deepest.depth_time_s:.2f} s during {deepest.depth_move}"
    )


# ---------------------------------------------------------------------------
# Tying


def _tie(drv: Driver, a: ArmScene, yaw: Yaw, restore: bool) -> None:
    s, tip = a.scene, a.tip_vertex
    arm = drv.arms[0]
    moves = list(s.moves)
    at_posts = posts(drv.m)

    def onward_turn(rest: list[Move]) -> Callable[[Arm], None]:
        """Turn the arm that takes the tip toward the first path of ``rest``."""
        after = next((x for x in rest if x.paths), None)
        onward = None if after is None else _way(after)

        def turn(taker: Arm) -> None:
            if yaw == "travel" and onward is not None:
                taker.set_yaw(travel_yaw(drv.points()[tip], onward, taker.yaw))

        return turn

    bodkin: Carrier | None = None
    if s.bodkin is not None:  # the first pass with the bodkin, to the end of its weave
        first = next(n for n, mv in enumerate(moves) if mv.kind == "weave")
        made = bodkin_pass(drv, a, at_posts, onward_turn(moves[first + 1 :]))
        if made is None:
            return
        arm, bodkin = made
        moves = moves[first + 1 :]
    else:
        drv.events.append(f"no bodkin: {a.no_bodkin}; the fingers carry the tip")
        tip0 = np.asarray(s.start[tip], dtype=float)
        thread = next((mv for mv in moves if mv.paths), None)
        if yaw == "travel" and thread is not None:
            arm.set_yaw(travel_yaw(tip0, _way(thread), arm.yaw))
        if arm.reach(tip0, 10) > 1.0:
            where = tip0.round(1).tolist()
            raise KnotInputError(f"{arm.who} cannot reach the tip's start {where} mm")
        drv.start_at([arm.q] + [np.array(other.robot.home) for other in drv.arms[1:]])
        drv.grasp_on(arm, tip)
    for n, mv in enumerate(moves):
        if drv.failure:
            return
        drv.bar.set_description(mv.kind)
        if mv.kind == "regrasp":
            turn = onward_turn(moves[n + 1 :])
            let_go = drv.points()
            drv.release_and_retreat(arm, "regrasp")
            arm = drv.arms[(arm.index + 1) % len(drv.arms)]  # a pair's other arm takes the tip
            hold_at = drv.roomiest(arm, tip, TIP_SPARE, at_posts)
            if not drv.grasp(arm, hold_at, "regrasp", at_posts, after=turn):
                return
            if restore:  # the vertex held back where it was let go: the tip leads the pass
                drv.straight(arm, let_go[hold_at] + arm.offset, 0.6, "regrasp:restore")
        elif mv.paths:
            way = _way(mv) + arm.offset
            here = arm.tool_mm()
            if yaw == "travel":
                arm.set_yaw(travel_yaw(here, way, arm.yaw))
            route = _run._route(here, way)
            drv.move_tool(arm, _timed(route), mv.duration_s, mv.kind)
        else:
            drv.hold(mv.kind, mv.duration_s)
    if drv.failure:
        return
    held = _run._judge(
        s, drv.points(), drv.worst, drv.stretch, float(drv.d.time), 1.0, None, False,
        drv.planned, [],
    )  # fmt: skip
    drv.events.append(
        "while the arm still held the tip: "
        + ("the knot was right" if held.success else f"{held.failure}")
    )
    # Lemma 3: let go and retreat home, then judge
    drv.release_and_retreat(arm, "final")
    if bodkin is not None:
        withdraw(drv, drv.arms[0], bodkin, "final")
    drv.hold("final:settle", 1.0)


def _way(mv: Move) -> Array:
    return np.asarray(mv.paths[0][1], dtype=float)


# ---------------------------------------------------------------------------
# Untangling


def _untangle(drv: Driver, a: ArmScene) -> None:
    """The rod's pushes, the grasp and the pull of each pull in turn."""
    s = a.scene
    rod_arm = drv.arms[0]
    puller = drv.arms[-1]
    m, d = drv.m, drv.d
    rod = int(m.body("untangling_rod").mocapid[0])
    carried: list[Arm | None] = [rod_arm]

    def carry() -> None:  # the rod rides in the hand that holds it
        arm = carried[0]
        if arm is None:
            return
        rot = d.site_xmat[arm.site].reshape(3, 3)
        d.mocap_pos[rod] = (
            d.site_xpos[arm.site] + rot[:, 2] * (ROD_REACH_MM - ROD_LENGTH_MM / 2) * MM
        )
        mujoco.mju_mat2Quat(d.mocap_quat[rod], d.site_xmat[arm.site])

    drv.on_step.append(carry)
    drv.start_at([np.array(arm.robot.home) for arm in drv.arms])
    carry()
    vertex_of = dict(s.grasp_vertex)
    rod_at: Array | None = None
    at_posts = np.zeros((0, 3))
    for mv in s.moves:
        if drv.failure:
            break
        drv.bar.set_description(mv.kind)
        if mv.kind == "push":
            taken = carried[0] is not None or rod_at is None  # else: from the board
            if not taken and not _take_rod(drv, rod_arm, rod_at, carried):  # type: ignore[arg-type]
                break
            cells = [rod_push(way[0]) for _, way in mv.paths]
            for k, push in enumerate(cells):
                if not drv.over(rod_arm, push, 1.2, f"push {k + 1}"):
                    drv.failure = f"{rod_arm.who} cannot reach the rod's cell {k + 1}"
                    break
                drv.straight(rod_arm, push, 0.8, "push")
                drv.hold("push", 0.3)
                if k < len(cells) - 1:
                    drv.straight(rod_arm, push + np.array([0, 0, LIFT_MM]), 0.5, "push")
            # the rod stays standing in the board, as a pin, out of the puller's way
            rod_at = rod_arm.tool_mm()
            carried[0] = None
            drv.events.append(f"the rod stands in its last cell at t = {d.time:.2f} s")
            drv.open_and_lift(rod_arm, "push", 0.5)
            if rod_arm is not puller:
                drv.go_home(rod_arm, "push")
        elif mv.kind == "grasp":
            vertex = vertex_of[next(iter(mv.grips))]
            if not drv.grasp(puller, vertex, "grasp", at_posts):
                break
        elif mv.kind == "pull":
            rise = pull_rise(s)  # the fingers pass over the knot's strands, not into them
            drv.straight(puller, puller.tool_mm() + rise, 0.5, "pull:rise")
            end = _way(mv) + puller.offset + rise
            route = _run._route(puller.tool_mm(), end)
            drv.move_tool(puller, _timed(route), mv.duration_s, "pull", stall=puller)
        elif mv.kind == "lift":  # the rod comes out
            if carried[0] is None and rod_at is not None:
                if rod_arm is puller:
                    drv.release_and_retreat(puller, "pull")
                if not _take_rod(drv, rod_arm, rod_at, carried):
                    break
            up = rod_arm.tool_mm() + np.array([0.0, 0.0, ROD_LENGTH_MM + LIFT_MM])
            drv.straight(rod_arm, up, mv.duration_s + 0.4, "lift")
        else:
            drv.hold(mv.kind, mv.duration_s)
    if not drv.failure:
        for arm in drv.arms:
            if arm.holding is not None:
                drv.release_and_retreat(arm, "final")
            elif arm is rod_arm:
                drv.go_home(arm, "final")
        drv.hold("final:settle", 1.0)


def _take_rod(drv: Driver, arm: Arm, at: Array, carried: list[Arm | None]) -> bool:
    """The open hand over the rod standing at tool point ``at``, down, close."""
    if not drv.take_tool(arm, at, 1.0, "rod", "rod"):
        return False
    carried[0] = arm
    drv.events.append(f"{arm.who} took the rod at t = {drv.d.time:.2f} s")
    return True
