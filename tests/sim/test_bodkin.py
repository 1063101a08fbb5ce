"""The bodkin pass (:mod:`knotloom.robots.bodkin`): its push, and the start shape
that threads the cord's end at its point."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from knotloom import plan, read_knot
from knotloom.robots.bodkin import CLEAR_MM, STUB_MM, Bodkin
from knotloom.sim.arms import arm_scene, bodkin_push, eye_vertex
from knotloom.sim.scene import scene


@pytest.fixture(scope="module")
def trefoil() -> dict[str, Any]:
    return plan(read_knot("3_1")).to_json()


def test_the_push_stops_the_hand_short_of_the_first_crossing_and_the_cord_at_the_end() -> None:
    b = Bodkin(axis=(1.0, 0.0, 0.0), first=(50.0, 0.0, 14.0), end=(110.0, 0.0, 14.0),
               mouth=(35.0, 0.0, 9.0))  # fmt: skip
    p = b.push((20.0, 0.0, 14.0), lead_mm=18.0)
    assert p.grip_end == pytest.approx((50.0 - CLEAR_MM, 0.0, 14.0))
    along = np.array([p.reach_mm, 0.0, 0.0])
    point_end = np.asarray(p.grip_end) + along
    assert point_end == pytest.approx((110.0 - 18.0, 0.0, 14.0))
    # the point starts where it is asked and the grip travels with it
    assert np.asarray(p.grip_start) + along == pytest.approx((20.0, 0.0, 14.0))
    assert p.length_mm == pytest.approx(p.reach_mm + STUB_MM)


def test_the_threaded_start_lays_the_cords_end_along_the_line_short_of_the_mouth(
    trefoil: dict[str, Any],
) -> None:
    s = scene(trefoil, "tie", hands=False, with_bodkin=True)
    hands = scene(trefoil, "tie")
    assert s.bodkin is not None and hands.bodkin is None
    assert s.vertices == hands.vertices and eye_vertex(s) == s.vertices - 3
    x = np.asarray(s.start)
    u = np.asarray(s.bodkin.axis)
    edges = np.linalg.norm(np.diff(x, axis=0), axis=1)
    assert edges == pytest.approx(s.spacing_mm, rel=0.02)
    lead = x[eye_vertex(s) :]
    steps = np.diff(lead, axis=0)
    assert steps @ u == pytest.approx(s.spacing_mm, rel=0.05)  # straight on along the line
    # the cord's end stops before the line's first crossing: nothing is threaded yet
    first = np.asarray(s.bodkin.first)
    assert ((lead - first) @ u < -5.0).all()


def test_a_pass_that_is_no_straight_line_gets_no_bodkin(trefoil: dict[str, Any]) -> None:
    bent = dict(trefoil)
    phases = [dict(p) for p in trefoil["phases"]]
    weave = next(p for p in phases if p["kind"] == "weave")
    a, b = (np.asarray(w, dtype=float) for w in weave["waypoints"])
    weave["waypoints"] = [a.tolist(), ((a + b) / 2 + [5.0, 0.0, 0.0]).tolist(), b.tolist()]
    bent["phases"] = phases
    assert scene(bent, "tie", hands=False, with_bodkin=True).bodkin is None


def test_the_arm_scene_carries_the_bodkin_with_its_eye_where_the_push_starts(
    trefoil: dict[str, Any],
) -> None:
    a = arm_scene(trefoil, "scara")
    m = a.model
    assert m.body("bodkin").mocapid[0] >= 0
    assert {m.equality(n).id for n in ("bodkin_eye", "bodkin_aglet")} <= set(range(m.neq))
    push = bodkin_push(a.scene)
    grip = m.body("bodkin").pos / 1e-3
    assert grip == pytest.approx(push.grip_start, abs=1e-6)
