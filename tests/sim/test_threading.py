"""A tie's start threaded at the bodkin's point, and the arm scene that
carries the bodkin (:mod:`knotloom.sim.scene`, :mod:`knotloom.sim.arms`)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from knotloom import plan, read_knot
from knotloom.sim.arms import arm_scene, bodkin_push, eye_vertex
from knotloom.sim.scene import scene


@pytest.fixture(scope="module")
def trefoil() -> dict[str, Any]:
    return plan(read_knot("3_1")).to_json()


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
