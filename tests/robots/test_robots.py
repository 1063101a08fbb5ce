"""The robots load offline; a whole trajectory keeps the limits and reaches the plan."""

from __future__ import annotations

import csv
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest

from knotloom import schema
from knotloom.cli import main
from knotloom.robots import arm_spec, robot
from knotloom.robots.bodkin import bodkin
from knotloom.robots.placement import place
from knotloom.robots.trajectory import trajectory


@pytest.fixture(scope="module")
def planned(plan_dir: Callable[..., Path]) -> Path:
    return plan_dir("double-coin")


def _plan(d: Path) -> dict[str, Any]:
    value: dict[str, Any] = json.loads((d / "plan.json").read_text())
    return value


@pytest.mark.parametrize("name", ["scara", "panda"])
def test_each_robot_loads_with_its_joints_and_limits(name: str) -> None:
    r = robot(name)
    m = arm_spec(r).compile()
    for k, j in enumerate(r.joints):
        lo, hi = m.jnt_range[m.joint(j).id]
        assert (lo, hi) == pytest.approx((r.lower[k], r.upper[k]), abs=1e-4)
    assert m.site(r.tool_site).id >= 0
    assert all(m.joint(f).id >= 0 for f in r.finger_joints)
    assert m.nu == r.dofs + 1  # a position actuator on each joint and the gripper
    for g in r.collision_geoms:
        assert m.geom(g).id >= 0


@pytest.mark.parametrize("name", ["scara", "panda"])
def test_trajectory_keeps_limits_and_reaches_every_waypoint(planned: Path, name: str) -> None:
    plan, r = _plan(planned), robot(name)
    bases, _ = place(plan, r)
    t = trajectory(plan, r, bases)
    q = np.vstack([p.positions for p in t.phases])
    v = np.vstack([p.velocities for p in t.phases])
    times = np.concatenate([p.times for p in t.phases])
    assert (q >= t.lower - 1e-9).all() and (q <= t.upper + 1e-9).all()
    assert (np.abs(v) <= t.velocity_limits + 1e-9).all()
    assert (np.diff(times) > 0).all()
    fd = np.abs(np.diff(q, axis=0) / np.diff(times)[:, None])
    assert (fd <= t.velocity_limits * 1.05).all()  # the samples agree with the velocities
    # forward kinematics of the sampled joints passes within 1 mm of every plan
    # waypoint, or of the point above it where the fingertips clear the table
    from knotloom.robots.workcell import workcell

    cell = workcell(plan, r, bases)
    d = mujoco.MjData(cell.model)
    idx = cell.qpos_index(0)
    tool = []
    for row in q:
        d.qpos[idx] = row
        mujoco.mj_kinematics(cell.model, d)
        tool.append(d.site(cell.site(0)).xpos * 1000)
    tool_mm = np.array(tool)
    assert (tool_mm[:, 2] > cell.floor_mm() - 1.0).all()
    # the bodkin makes the first pass: the re-grasp before it and its start
    # are not the hand's; the hand pushes the bodkin and takes the cord's end
    b = bodkin(plan)
    assert b is not None and t.bodkin is not None
    first = [ph["kind"] for ph in plan["phases"]].index("weave")
    for k, ph in enumerate(plan["phases"]):
        ws = [ph["waypoints"][-1]] if k == first else [] if k == first - 1 else ph["waypoints"]
        for w in cell.tool_points(np.array(ws).reshape(-1, 3)):
            assert np.linalg.norm(tool_mm - w, axis=1).min() < 1.0, (ph["kind"], w)
    held = [p for p in t.phases if p.holds == "bodkin" and p.kind == "follow"]
    assert len(held) == 2  # the push, and the bodkin drawn back out
    for grip in (t.bodkin.grip_start, t.bodkin.grip_end):  # the tool above the bodkin's grip
        off = tool_mm[:, :2] - np.asarray(grip)[:2]
        assert np.linalg.norm(off, axis=1).min() < 1.0
    assert t.margins().min() > 0


def test_cli_writes_valid_json_csv_and_a_bag(
    planned: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["trajectory", str(planned), "--robot", "scara", "--rosbag"]) == 0
    out = capsys.readouterr().out
    assert "scara" in out and "least joint margin" in out
    doc = json.loads((planned / "trajectory.json").read_text())
    schema.validate(doc)
    assert doc["schema"] == schema.TRAJECTORY and doc["robot"] == "scara"
    samples = sum(len(p["times"]) for p in doc["phases"])
    with (planned / "trajectory.csv").open() as f:
        rows = list(csv.reader(f))
    assert rows[0][:4] == ["phase", "kind", "time", "holds"]
    assert rows[0][4:] == doc["joint_names"] + doc["gripper_names"]
    assert doc["bodkin"]["reach_mm"] < doc["bodkin"]["length_mm"]
    assert {p["holds"] for p in doc["phases"]} == {"string", "bodkin"}
    assert len(rows) == samples + 1
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    with Reader(planned / "trajectory.bag") as reader:
        msgs = [store.deserialize_cdr(raw, c.msgtype) for c, _, raw in reader.messages()]
    assert len(msgs) == len(doc["phases"])
    assert list(msgs[0].joint_names) == doc["joint_names"] + doc["gripper_names"]
    assert sum(len(m.points) for m in msgs) == samples
    first = doc["phases"][0]["positions"][-1]
    assert msgs[0].points[-1].positions[: len(first)] == pytest.approx(first, abs=1e-6)
    # a second run replaces the bag
    assert main(["trajectory", str(planned), "--robot", "scara", "--rosbag"]) == 0


def test_an_impossible_base_is_one_line_and_exit_1(
    tmp_path: Path, planned: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    d = tmp_path / "p"
    d.mkdir()
    (d / "plan.json").write_text((planned / "plan.json").read_text())
    assert main(["trajectory", str(d), "--robot", "panda", "--base", "5000,0,0"]) == 1
    err = capsys.readouterr().err.strip()
    assert "\n" not in err
    assert "phase 1 (lay_warp)" in err and "(30.0, 60.0, 2.0) mm" in err
    assert sorted(p.name for p in d.iterdir()) == ["plan.json"]


def test_bad_base_and_wrong_count_are_exit_2(planned: Path) -> None:
    with pytest.raises(SystemExit) as caught:
        main(["trajectory", str(planned), "--robot", "scara", "--base", "1,2"])
    assert caught.value.code == 2
    assert main(["trajectory", str(planned), "--robot", "panda-pair", "--base", "0,0,0"]) == 2


def test_a_pair_stands_its_puller_beside_a_pull_longer_than_one_arms_reach() -> None:
    # 8_19's untangling with the lead-out: the rod's cells on the board, then a
    # pull of 1.2 m, which no base facing the middle of the two reaches
    board = {
        "fixtures": [],
        "phases": [
            {"kind": "push", "waypoints": [[135, 165, 100], [135, 165, 50]], "arm": 0},
            {"kind": "pull", "waypoints": [[235, 30, 2], [235, 30, 14], [1381, 394, 16]], "arm": 1},
        ],
    }
    r = robot("panda-pair")
    (rod, puller), margin = place(board, r)
    assert margin >= 1.0
    pull = np.array([[235.0, 30.0], [1381.0, 394.0]])
    along = (pull[1] - pull[0]) / np.linalg.norm(pull[1] - pull[0])
    to_puller = np.array([puller.x_mm, puller.y_mm]) - pull.mean(axis=0)
    assert abs(float(to_puller @ along)) < 1.0  # beside the pull's middle
    assert np.hypot(rod.x_mm - 135.0, rod.y_mm - 165.0) < 700.0  # the rod's arm by the board
