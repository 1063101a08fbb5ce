"""The arm controller: where the fingertips end, and what a grasp holds."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from knotloom.sim.arms import arm_scene
from knotloom.sim.control import Driver, travel_yaw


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


def test_the_pandas_slim_fingertips_reach_past_its_tool_and_the_scaras_do_not(
    plan_json: dict[str, object],
) -> None:
    pair = _driver(plan_json, "panda-pair")
    assert [round(arm.reach_past, 1) for arm in pair.arms] == [9.5, 9.5]
    assert [arm.who for arm in pair.arms] == ["the left arm", "the right arm"]
    (scara,) = _driver(plan_json, "scara").arms
    assert scara.reach_past == pytest.approx(0.0, abs=0.5)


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
