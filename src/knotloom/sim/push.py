"""The first weft pass with arms and a bodkin (:mod:`knotloom.robots.bodkin`).

The first arm holds the bodkin, its fingers across the line, and pushes it
from its run-up along the line until the cord's end, threaded at the point,
is at the pass's end beyond the last crossing. The re-grasp is then Lemma
3's: the arm lets go of the bodkin (it rests where it is, in the shed) and
goes home, and the other arm of a pair, or the same arm, takes the cord's
end there; the eye lets the cord go. Once the tie is made and the string
let go, the first arm takes the bodkin again and draws it back out along its
run-up. One hand at a time works over the knot: two Pandas' wrists meet
with their tools 160 mm apart.

The bodkin is a mocap body carried rigidly by the hand that holds it (as
the untangling rod is), touching the string and the fixtures but not the
arms; its contacts with the string are judged as an arm's are.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from knotloom.errors import KnotInputError
from knotloom.robots.bodkin import across_yaw, holding_height
from knotloom.sim.arms import LIFT_MM, ArmScene, bodkin_push, eye_vertex
from knotloom.sim.control import Arm, Driver
from knotloom.sim.scene import MM, move_seconds

__all__ = ["Carrier", "bodkin_pass", "fingertips", "withdraw"]

Array = np.ndarray


class Carrier:
    """The bodkin in the hand that holds it: each step its pose follows the
    tool's, as it was when the hand closed on it."""

    def __init__(self, drv: Driver) -> None:
        m = drv.m
        self.drv = drv
        self.body = int(m.body("bodkin").mocapid[0])
        self.eqs = (int(m.equality("bodkin_eye").id), int(m.equality("bodkin_aglet").id))
        self.arm: Arm | None = None
        self.pos = np.zeros(3)
        self.quat = np.array([1.0, 0.0, 0.0, 0.0])
        self.run_up = np.zeros(3)  # the holding tool where the push starts, and withdrawal ends
        drv.tool_geom = int(m.geom("bodkin").id)
        drv.on_step.append(self.follow)

    def _site_quat(self, arm: Arm) -> Array:
        q = np.zeros(4)
        mujoco.mju_mat2Quat(q, self.drv.d.site_xmat[arm.site])
        return q

    def take(self, arm: Arm) -> None:
        """``arm``'s hand closes on the bodkin where it is now."""
        d = self.drv.d
        rot = d.site_xmat[arm.site].reshape(3, 3)
        self.pos = rot.T @ (d.mocap_pos[self.body] - d.site_xpos[arm.site])
        inverse = np.zeros(4)
        mujoco.mju_negQuat(inverse, self._site_quat(arm))
        mujoco.mju_mulQuat(self.quat, inverse, d.mocap_quat[self.body])
        self.arm = arm

    def let_go(self) -> None:
        self.arm = None

    def follow(self) -> None:
        if self.arm is None:
            return
        d = self.drv.d
        rot = d.site_xmat[self.arm.site].reshape(3, 3)
        d.mocap_pos[self.body] = d.site_xpos[self.arm.site] + rot @ self.pos
        mujoco.mju_mulQuat(d.mocap_quat[self.body], self._site_quat(self.arm), self.quat)

    def thread(self, reach_mm: float) -> None:
        """The eye holds the threaded vertex at the point, ``reach_mm`` ahead
        of the grip along the bodkin, and the cord's end in line beyond it."""
        m, d, s = self.drv.m, self.drv.d, self.drv.a.scene
        eye = eye_vertex(s)
        aglet = (s.vertices - 1 - eye) * s.spacing_mm
        for eq, vertex, at in zip(
            self.eqs, (eye, s.vertices - 1), (reach_mm, reach_mm + aglet), strict=True
        ):
            m.eq_obj1id[eq] = self.drv.rope.bodies[vertex]
            m.eq_data[eq, :6] = [0.0, 0.0, 0.0, 0.0, 0.0, at * MM]
            d.eq_active[eq] = 1
        self.drv.eye = eye

    def unthread(self) -> None:
        for eq in self.eqs:
            self.drv.d.eq_active[eq] = 0
        self.drv.eye = None


def _across(arm: Arm, axis: Array) -> float:
    """The tool yaw (degrees) whose fingers close across ``axis``."""
    return across_yaw(axis, arm.phi_reach[0], arm.base_yaw)


def fingertips(arm: Arm) -> Array:
    """The tool above the bodkin it holds (:func:`~knotloom.robots.bodkin.holding_height`)."""
    return np.array([0.0, 0.0, holding_height(arm.reach_past)])


def _seconds(a: Array, b: Array) -> float:
    return move_seconds(float(np.linalg.norm(np.asarray(b) - np.asarray(a))))


def bodkin_pass(
    drv: Driver,
    a: ArmScene,
    posts: Array,
    turn: Callable[[Arm], None] | None = None,
) -> tuple[Arm, Carrier] | None:
    """Start the run with the bodkin threaded in its run-up and make the
    first pass: push, re-grasp, unthread.
    The arm that holds the cord's end afterwards, and the bodkin; ``None``
    with ``drv.failure`` set when the re-grasp missed."""
    s = a.scene
    assert s.bodkin is not None
    push = bodkin_push(s)
    pusher = drv.arms[0]
    homes = [np.array(arm.robot.home) for arm in drv.arms]
    drv.start_at(homes)  # the hands' geometry, for the yaw across the line
    pusher.set_yaw(_across(pusher, np.asarray(s.bodkin.axis)))
    start = np.asarray(push.grip_start) + fingertips(pusher)
    if pusher.reach(start, 10) > 1.0:
        raise KnotInputError(
            f"{pusher.who} cannot reach the bodkin at {start.round(1).tolist()} mm"
        )
    drv.start_at([pusher.q, *homes[1:]])
    bodkin = Carrier(drv)
    bodkin.run_up = start
    bodkin.take(pusher)
    bodkin.thread(push.reach_mm)
    drv.events.append(
        f"{pusher.who} holds a {push.length_mm:.0f} mm bodkin, the cord's end threaded at its point"
    )
    drv.hold("settle", 0.5)
    end = np.asarray(push.grip_end) + fingertips(pusher)
    drv.straight(pusher, end, _seconds(start, end), "thread")
    if drv.failure:
        return None
    # the bodkin rests in the shed while the hand goes home: two hands over
    # a knot this small meet (measured: two Pandas' wrists, 160 mm apart)
    bodkin.let_go()
    drv.open_and_lift(pusher, "regrasp", 0.6)
    drv.go_home(pusher, "regrasp")
    taker = drv.arms[1 % len(drv.arms)]
    # the cord's end comes out along the line: the taker's fingers close across
    # it, as the pusher's do across the bodkin (a hand is long across its fingers)
    tip = a.tip_vertex
    hold_at = drv.roomiest(taker, tip, tip - eye_vertex(s) - 1, posts)
    across = _across(taker, np.asarray(s.bodkin.axis))
    if not drv.grasp(taker, hold_at, "regrasp", posts, after=turn, yaws=[across]):
        return None
    bodkin.unthread()
    drv.events.append(f"the eye let the cord go at t = {drv.d.time:.2f} s")
    return taker, bodkin


def withdraw(drv: Driver, arm: Arm, bodkin: Carrier, label: str) -> None:
    """``arm`` draws the bodkin back out to where its push started (taking
    it where it rests if it does not hold it), lifts it and goes home with
    it; ``label`` names the move."""
    if bodkin.arm is not arm:
        grip = drv.d.mocap_pos[bodkin.body] / MM + fingertips(arm)
        assert drv.a.scene.bodkin is not None
        arm.set_yaw(_across(arm, np.asarray(drv.a.scene.bodkin.axis)))
        if not drv.take_tool(arm, grip, 1.2, label + ":bodkin", "bodkin"):
            return
        bodkin.take(arm)
    here, start = arm.tool_mm(), bodkin.run_up
    drv.straight(arm, start, _seconds(here, start), label + ":withdraw")
    drv.straight(arm, start + np.array([0.0, 0.0, LIFT_MM]), 0.6, label + ":lift")
    drv.go_home(arm, label)  # the bodkin still in the hand
