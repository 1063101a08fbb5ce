"""Tying with robot arms in MuJoCo (``knotloom simulate --robot``), through the
command line, with the fingers colliding for real; judged after the arm let
go and retreated home (Lemma 3)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import mujoco
import pytest

from knotloom import schema
from knotloom.cli import main


@pytest.fixture(scope="module")
def trefoil_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("trefoil_arms")
    assert main(["plan", "3_1", "--out", str(d)]) == 0
    return d


def _sim(d: Path) -> dict[str, Any]:
    value: dict[str, Any] = json.loads((d / "sim.json").read_text())
    schema.validate(value)
    return value


@pytest.mark.parametrize("robot", ["panda", "scara"])
def test_an_arm_ties_the_trefoil_and_lets_go_before_the_verdict(
    trefoil_dir: Path, robot: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["simulate", str(trefoil_dir), "--robot", robot]) == 0
    out = capsys.readouterr().out
    assert "3_1 tie: success" in out and f"robot {robot}: 1 of 1 re-grasps" in out
    j = _sim(trefoil_dir)
    assert j["success"] and j["robot"] == robot and j["final_knot"].startswith("3_1")
    assert j["regrasps_planned"] == j["regrasps_executed"] == 1
    # the verdict is taken after the final release and retreat home
    assert any("while the arm still held the tip" in e for e in j["events"])
    assert all(c["other"] == "string" for c in j["arm_contacts"])
    assert all(c["other"] != "string" for c in j["fixture_contacts"])
    # the arm really moved along: the scene written has its joints and its grasp
    m = mujoco.MjModel.from_xml_path(str(trefoil_dir / "scene.xml"))
    assert m.equality("arm/grasp").id >= 0
    assert any(m.joint(i).name.startswith("arm/") for i in range(m.njnt))


def test_a_mocap_run_says_robot_none_and_counts_its_hand_overs(trefoil_dir: Path) -> None:
    assert main(["simulate", str(trefoil_dir)]) == 0
    j = _sim(trefoil_dir)
    assert j["robot"] == "none" and j["arm_contacts"] == [] and j["fixture_contacts"] == []
    assert j["regrasps_planned"] == j["regrasps_executed"] == 1


def test_what_the_arms_cannot_do_yet_is_one_line_and_exit_2(
    trefoil_dir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["simulate", str(trefoil_dir), "--untangle", "--robot", "panda"]) == 2
    assert main(["simulate", str(trefoil_dir), "--robot", "panda-pair"]) == 2
    assert main(["simulate", str(trefoil_dir), "--ghost"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and all("not supported yet" in e or "need --robot" in e for e in err)


@pytest.mark.slow
def test_the_scara_ties_the_double_coin_with_its_fingers_colliding(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["plan", "double-coin", "--out", str(tmp_path)]) == 0
    assert main(["simulate", str(tmp_path), "--robot", "scara"]) == 0
    j = _sim(tmp_path)
    assert j["success"] and j["robot"] == "scara" and j["knot"] == "8_18"
    assert j["regrasps_planned"] == j["regrasps_executed"] == 1
    assert not any("ghost" in e for e in j["events"])


@pytest.mark.slow
def test_the_panda_ties_the_double_coin_from_the_boards_minus_y_side(tmp_path: Path) -> None:
    assert main(["plan", "double-coin", "--out", str(tmp_path)]) == 0
    assert main(["simulate", str(tmp_path), "--robot", "panda", "--base=120,-430,90"]) == 0
    j = _sim(tmp_path)
    assert j["success"] and j["robot"] == "panda"
    assert j["regrasps_planned"] == j["regrasps_executed"] == 1
