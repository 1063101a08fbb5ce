"""A pair of Pandas hands the string over: at each ``regrasp`` the hands lean
apart, every waypoint is reached, the joints stay in their limits and the
arms keep clear of each other. (The plans' phases as written: the first pass
of these plans is made with the bodkin by default, which hands nothing over.)"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest

from knotloom.cli import main
from knotloom.robots import robot
from knotloom.robots.clearance import arm_gap
from knotloom.robots.ik import CLEARANCE_MM, handover_rotations, rotation_angle
from knotloom.robots.placement import place
from knotloom.robots.trajectory import Trajectory, trajectory
from knotloom.robots.workcell import workcell


def _plan(plan_dir: Callable[..., Path], knot: str) -> dict[str, Any]:
    value: dict[str, Any] = json.loads((plan_dir(knot) / "plan.json").read_text())
    return value


@pytest.fixture(scope="module", params=["double-coin", "3_1"])
def pair(
    request: pytest.FixtureRequest, plan_dir: Callable[..., Path]
) -> tuple[dict[str, Any], Trajectory]:
    plan = _plan(plan_dir, request.param)
    r = robot("panda-pair")
    bases, _ = place(plan, r)
    return plan, trajectory(plan, r, bases, with_bodkin=False)


def test_the_hands_lean_apart_with_the_fingertips_on_the_string() -> None:
    release, grasp = np.array([120.0, 46.0, 8.0]), np.array([120.0, 75.0, 14.0])
    keep, take = handover_rotations(release, grasp, 0.0, 180.0, 40.0)
    for rot in (keep, take):
        assert np.allclose(rot.T @ rot, np.eye(3)) and np.isclose(np.linalg.det(rot), 1.0)
        assert np.isclose(-rot[2, 2], np.cos(np.radians(40.0)))  # 40 deg off straight down
        assert abs(rot[0, 0]) < 1e-9  # the narrow side (x) lies along the string (y) ...
    # ... and the hands (up the tool's -z) part: the holder's toward -y, the taker's toward +y
    assert -keep[1, 2] < 0 < -take[1, 2]
    assert rotation_angle(keep, take) > np.radians(79)


def test_a_pair_hands_over_within_the_limits(pair: tuple[dict[str, Any], Trajectory]) -> None:
    plan, t = pair
    assert any(p["kind"] == "regrasp" for p in plan["phases"])
    q = np.vstack([p.positions for p in t.phases])
    v = np.vstack([p.velocities for p in t.phases])
    assert (q >= t.lower - 1e-9).all() and (q <= t.upper + 1e-9).all()
    assert (np.abs(v) <= t.velocity_limits + 1e-9).all()
    assert t.margins().min() > 5.0  # degrees, at every sample of both arms
    assert {p.arm for p in t.phases if p.kind == "grasp"} == {0, 1}  # both arms take the string


def test_a_pair_reaches_every_waypoint_within_1_mm(
    pair: tuple[dict[str, Any], Trajectory],
) -> None:
    plan, t = pair
    r = t.robot
    cell = workcell(plan, r, t.bases)
    d = mujoco.MjData(cell.model)
    idx = [cell.qpos_index(a) for a in range(r.arms)]
    tools: list[np.ndarray] = []
    floors: list[float] = []  # where the fingertips, turned as the tool is, clear the table
    for row in np.vstack([p.positions for p in t.phases]):
        for a in range(r.arms):
            d.qpos[idx[a]] = row[a * r.dofs : (a + 1) * r.dofs]
        mujoco.mj_kinematics(cell.model, d)
        tools += [d.site(cell.site(a)).xpos * 1000 for a in range(r.arms)]
        floors += [cell.floor_mm(d.site(cell.site(a)).xmat.reshape(3, 3)) for a in range(r.arms)]
    tool_mm, floor_mm = np.array(tools), np.array(floors)
    assert (tool_mm[:, 2] > floor_mm - 1.0).all(), "the fingertips stay off the table"
    for ph in plan["phases"]:
        # a hand-over is the release point and the new grasp; the points between
        # are a lone hand's way over the top, which no hand of a pair travels
        ws = ph["waypoints"]
        if ph["kind"] == "regrasp":
            ws = [ws[0], ws[-1]]
        for w in ws:  # the point itself, or above it as far as the fingertips need
            target = np.column_stack(
                [np.tile(w[:2], (len(floor_mm), 1)), np.maximum(w[2], floor_mm)]
            )
            assert np.linalg.norm(tool_mm - target, axis=1).min() < 1.0, (ph["kind"], w)


def test_the_arms_never_touch(pair: tuple[dict[str, Any], Trajectory]) -> None:
    plan, t = pair
    cell = workcell(plan, t.robot, t.bases)
    q = np.vstack([p.positions for p in t.phases])
    every = arm_gap(cell, q)  # fingers included: the IK does not steer them
    assert every.mm > 3.0, every
    kept = arm_gap(cell, q, collision_only=True)  # the links and hands the IK keeps apart
    assert kept.mm > CLEARANCE_MM - 0.5, kept


def test_the_command_says_how_close_the_arms_come(
    pair: tuple[dict[str, Any], Trajectory], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan, _ = pair
    if plan["knot"] != "3_1":
        pytest.skip("once is enough")
    (tmp_path / "plan.json").write_text(json.dumps(plan))
    assert main(["trajectory", str(tmp_path), "--robot", "panda-pair"]) == 0
    out = capsys.readouterr().out
    # the bodkin's pass works one arm at a time over the board
    assert "the arms never come within 50 mm of each other" in out and "reach.png" in out
    assert (tmp_path / "reach.png").stat().st_size > 20_000


def test_a_regrasp_of_one_point_is_done_by_the_holding_arm(
    pair: tuple[dict[str, Any], Trajectory],
) -> None:
    plan, _ = pair
    if plan["knot"] != "8_18":
        pytest.skip("once is enough")
    phases = list(plan["phases"])
    k = next(i for i, p in enumerate(phases) if p["kind"] == "regrasp")
    end = phases[k - 1]["waypoints"][-1]
    phases.insert(k, {"kind": "regrasp", "waypoints": [end]})
    changed = {**plan, "phases": phases}
    r = robot("panda-pair")
    bases, _ = place(changed, r)
    t = trajectory(changed, r, bases, with_bodkin=False)
    kinds = [(p.kind, p.arm) for p in t.phases if p.plan_phase == k]
    assert kinds[0] == ("release", 0) and kinds[-1] == ("grasp", 0)
    assert {a for _, a in kinds} == {0}
    assert t.margins().min() > 5.0


def test_a_relay_lets_go_and_goes_home_before_the_other_arm_grasps(
    pair: tuple[dict[str, Any], Trajectory],
) -> None:
    plan, handed = pair
    r = robot("panda-pair")
    t = trajectory(plan, r, handed.bases, regrasp="relay", with_bodkin=False)
    k = next(i for i, p in enumerate(plan["phases"]) if p["kind"] == "regrasp")
    kinds = [(p.kind, p.arm) for p in t.phases if p.plan_phase == k]
    # the holder's release and retreat home come wholly before the taker's approach
    assert kinds[0] == ("release", 0) and ("retreat", 0) in kinds
    first_taker = next(i for i, (_, a) in enumerate(kinds) if a == 1)
    assert all(a == 0 for _, a in kinds[:first_taker])
    assert all(a == 1 for _, a in kinds[first_taker:]) and kinds[-1] == ("grasp", 1)
    q = np.vstack([p.positions for p in t.phases])
    assert (q >= t.lower - 1e-9).all() and (q <= t.upper + 1e-9).all()
    assert t.margins().min() > 5.0
    hand_over = [(p.kind, p.arm) for p in handed.phases if p.plan_phase == k]
    assert hand_over != kinds  # the default is the hand-over, both hands on at once


def test_a_hand_over_beside_a_tall_rod_is_placed_at_another_tilt() -> None:
    # the double coin with hold-downs: its rod at (143, 113) stands 34.5 mm
    # tall, and at the default tilt the taking hand meets it from every base
    from knotloom.knots import read_knot
    from knotloom.planning.pipeline import plan

    value = plan(read_knot("double-coin"), hold_downs=True).to_json()
    bases, margin = place(value, robot("panda-pair"))
    assert len(bases) == 2 and margin >= 1.0
