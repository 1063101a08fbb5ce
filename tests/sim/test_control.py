"""The arm controller: where the fingertips end, and what a grasp holds."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from knotloom.robots.workcell import FINGERTIP_CLEAR_MM, finger_corners_mm
from knotloom.sim.arms import arm_scene
from knotloom.sim.control import Driver, between_fingers, travel_yaw


@pytest.fixture(scope="module")
def plan_json(plan_dir: Callable[..., Path]) -> dict[str, object]:
    value: dict[str, object] = json.loads((plan_dir("3_1") / "plan.json").read_text())
    return value


def _driver(plan_json: dict[str, object], robot: str) -> Driver:
    drv = Driver(
        arm_scene(plan_json, robot),
        progress=False,
        on_frame=None,
        fps=10.0,
        frame_size=(64, 48),
        expected_s=1.0,
    )
    drv.start_at([np.array(arm.robot.home) for arm in drv.arms])
    return drv


def test_the_fingertips_of_both_robots_reach_past_the_tool(plan_json: dict[str, object]) -> None:
    pair = _driver(plan_json, "panda-pair")
    assert [round(arm.reach_past, 1) for arm in pair.arms] == [9.5, 9.5]
    assert [arm.who for arm in pair.arms] == ["the left arm", "the right arm"]
    (scara,) = _driver(plan_json, "scara").arms
    assert scara.reach_past == pytest.approx(8.0, abs=0.1)


@pytest.mark.parametrize("robot", ["scara", "panda-pair"])
def test_a_grasp_counts_a_cord_on_the_table_only_between_the_pads(
    plan_json: dict[str, object], robot: str
) -> None:
    drv = _driver(plan_json, robot)
    arm = drv.arms[0]
    d = drv.d
    frame = d.site_xmat[arm.site].reshape(3, 3)
    axis = (d.xpos[arm.fingers[0]] - d.xpos[arm.fingers[1]]) @ frame
    axis /= np.linalg.norm(axis)
    box = finger_corners_mm(drv.m, d, arm.site, arm.fingers)
    radius = plan_json["string"]["diameter"] / 2  # type: ignore[index]
    # the tool stops this high over a cord lying on the table: its centre is that deep
    on_table = arm.reach_past + FINGERTIP_CLEAR_MM - radius
    pad = np.cross([0.0, 0.0, 1.0], axis)
    beyond = np.abs(box @ pad).max() + 1.0  # past the pads' ends

    def held(across: float, along: float, depth: float) -> bool:
        return between_fingers(
            np.array([across * axis + along * pad + [0.0, 0.0, depth]]), axis, box
        )[0]

    assert held(0.5, 1.0, on_table)
    assert not held(0.5, 1.0, arm.reach_past + 0.5)  # below the fingertips
    assert not held(5.0, 1.0, on_table)  # beside the fingers
    assert not held(0.5, beyond, on_table)


def test_a_grasp_holds_the_vertex_it_names_and_remembers_where_the_tool_is(
    plan_json: dict[str, object],
) -> None:
    drv = _driver(plan_json, "scara")
    arm = drv.arms[0]
    drv.grasp_on(arm, 7)
    assert drv.d.eq_active[arm.eq] == 1 and arm.holding == 7
    assert int(drv.m.eq_obj1id[arm.eq]) == int(drv.rope.bodies[7])
    tool = drv.d.site_xpos[arm.site] * 1000
    assert np.allclose(arm.offset, tool - drv.points()[7])
    drv.grasp_off(arm)
    assert drv.d.eq_active[arm.eq] == 0 and arm.holding is None


def test_the_tool_turns_the_short_way_to_face_its_travel() -> None:
    here = np.zeros(3)
    assert travel_yaw(here, np.array([[10.0, 0.0, 0.0]]), 170.0) == pytest.approx(180.0)
    assert travel_yaw(here, np.array([[0.0, 10.0, 0.0]]), 10.0) == pytest.approx(90.0)
    assert travel_yaw(here, np.array([[0.5, 0.0, 0.0]]), 33.0) == 33.0  # no travel: as it was
