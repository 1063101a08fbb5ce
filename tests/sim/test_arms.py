"""Tying with robot arms in MuJoCo (``knotloom simulate --robot``), through the
command line, with the fingers colliding for real; judged after the arm let
go and retreated home (Lemma 3)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import pytest

from knotloom import schema
from knotloom.cli import main


@pytest.fixture(scope="module")
def trefoil_dir(plan_dir: Callable[..., Path]) -> Path:
    return plan_dir("3_1")


def _sim(d: Path, mode: str = "tie") -> dict[str, Any]:
    value: dict[str, Any] = json.loads((d / f"sim-{mode}.json").read_text())
    schema.validate(value)
    return value


# each arm's tie, with physical grasps: the first pass pushed through the shed
# on a bodkin from behind (fingers from above cannot take the tip under a held
# strand, issue 10), the cord's end taken beyond it, the verdict after release
@pytest.mark.parametrize(("robot", "knot"), [("panda-pair", "4_1"), ("scara", "3_1")])
def test_an_arm_ties_with_physical_grasps_and_lets_go_before_the_verdict(
    plan_dir: Callable[..., Path], robot: str, knot: str, capsys: pytest.CaptureFixture[str]
) -> None:
    planned = plan_dir(knot)
    code = main(["simulate", str(planned), "--robot", robot])
    out = capsys.readouterr().out
    assert f"robot {robot}: 1 of 1 re-grasps" in out
    j = _sim(planned)
    assert code == 0 and j["success"] and j["robot"] == robot
    assert j["regrasps_planned"] == j["regrasps_executed"] == 1
    # no arm and no bodkin went into the string, away from the cord they hold
    assert max(c["depth_mm"] for c in j["arm_contacts"]) <= 2.0
    assert any(c["geom"] == "bodkin" for c in j["arm_contacts"])
    # in order: the bodkin threaded, the cord's end taken, then let go by the eye
    said = [
        next(n for n, e in enumerate(j["events"]) if words in e)
        for words in ("bodkin, the cord's end threaded", "fingers closed on", "the eye let")
    ]
    assert said == sorted(said)
    # the held crossings kept their shed as the bodkin drew the cord under them
    passed = [c["at_pass_mm"] for c in j["crossings"] if c["at_pass_mm"] is not None]
    assert passed and min(passed) > 2.0
    # the verdict is taken after the final release and retreat home
    assert any("while the arm still held the tip" in e for e in j["events"])
    assert all(c["other"] == "string" for c in j["arm_contacts"])
    assert all(c["other"] != "string" for c in j["fixture_contacts"])
    # the arms really moved along: the scene written has their joints and grasps
    m = mujoco.MjModel.from_xml_path(str(planned / "scene-tie.xml"))
    assert m.body("bodkin").mocapid[0] >= 0 and m.equality("bodkin_eye").id >= 0
    for prefix in ("left/", "right/") if robot == "panda-pair" else ("arm/",):
        assert m.equality(prefix + "grasp").id >= 0
        assert any(m.joint(i).name.startswith(prefix) for i in range(m.njnt))
    if robot == "panda-pair":  # the other arm took the tip
        assert any("the right arm's fingers closed" in e for e in j["events"])


def test_a_mocap_run_says_robot_none_and_counts_its_hand_overs(trefoil_dir: Path) -> None:
    assert main(["simulate", str(trefoil_dir)]) == 0
    j = _sim(trefoil_dir)
    assert j["robot"] == "none" and j["arm_contacts"] == [] and j["fixture_contacts"] == []
    assert j["regrasps_planned"] == j["regrasps_executed"] == 1


def test_ghost_without_a_robot_is_one_line_and_exit_2(
    trefoil_dir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["simulate", str(trefoil_dir), "--ghost"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "need --robot" in err[0]


@pytest.mark.parametrize("robot", ["scara", "panda-pair"])
def test_an_arm_untangles_the_trefoil_with_the_rod_as_its_tool(
    trefoil_dir: Path, robot: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["simulate", str(trefoil_dir), "--untangle", "--robot", robot]) == 0
    out = capsys.readouterr().out
    assert "3_1 untangle: success" in out and f"robot {robot}: 1 of 1 grasps" in out
    j = _sim(trefoil_dir, "untangle")
    assert j["success"] and j["mode"] == "untangle" and j["final_knot"] == "0_1"
    assert j["regrasps_planned"] == j["regrasps_executed"] == 1
    rod = [e for e in j["events"] if "rod" in e]
    # the rod was left standing in its cell for the pull and taken out after it
    assert "stands in its last cell" in rod[0] and "took the rod" in rod[-1]
    m = mujoco.MjModel.from_xml_path(str(trefoil_dir / "scene-untangle.xml"))
    assert m.body("untangling_rod").id >= 0
    assert not any(m.body(i).name.startswith("pin") for i in range(m.nbody))


def test_the_puller_lifts_the_cord_before_it_pulls(trefoil_dir: Path) -> None:
    # along the table the fingers run into the knot's strands in the pull's way
    from knotloom.sim.arms import PULL_RISE, untangle_phases
    from knotloom.sim.scene import scene

    plan = json.loads((trefoil_dir / "plan.json").read_text())
    undo = json.loads((trefoil_dir / "untangle.json").read_text())
    s = scene(plan, "untangle", undo, hands=False)
    pull = next(ph for ph in untangle_phases(s, 2) if ph["kind"] == "pull")
    grasp, lifted, end = pull["waypoints"]
    assert pull["arm"] == 1 and lifted[:2] == grasp[:2]
    assert lifted[2] - grasp[2] == pytest.approx(PULL_RISE * s.diameter_mm)
    line = next(mv for mv in s.moves if mv.kind == "pull").paths[0][1][-1]
    assert end[2] == pytest.approx(line[2] + PULL_RISE * s.diameter_mm)


ISSUES_KNOTS = [
    (r, k) for r in ("scara", "panda-pair") for k in ("3_1", "4_1", "7_1", "double-coin")
]


@pytest.mark.slow
@pytest.mark.parametrize(("robot", "knot"), ISSUES_KNOTS)
def test_the_arms_untangle_the_issues_knots(tmp_path: Path, robot: str, knot: str) -> None:
    assert main(["plan", knot, "--out", str(tmp_path)]) == 0
    assert main(["simulate", str(tmp_path), "--robot", robot, "--untangle"]) == 0
    j = _sim(tmp_path, "untangle")
    assert j["success"] and j["robot"] == robot
    assert j["regrasps_planned"] == j["regrasps_executed"] == 1
    assert not any("ghost" in e for e in j["events"])


@pytest.mark.slow
@pytest.mark.parametrize(("robot", "knot"), ISSUES_KNOTS)
def test_the_arms_tie_the_issues_knots(tmp_path: Path, robot: str, knot: str) -> None:
    assert main(["plan", knot, "--out", str(tmp_path)]) == 0
    assert main(["simulate", str(tmp_path), "--robot", robot]) == 0
    j = _sim(tmp_path)
    assert j["success"] and j["regrasps_planned"] == j["regrasps_executed"] == 1
    assert max(c["depth_mm"] for c in j["arm_contacts"]) <= 2.0


@pytest.mark.slow
@pytest.mark.parametrize("knot", ["8_19", "8_20"])
def test_the_pair_untangles_a_pull_longer_than_one_arms_reach(tmp_path: Path, knot: str) -> None:
    # 1.2 and 1.27 m pulls: the puller stands beside the pull, the rod's arm by the board
    assert main(["plan", knot, "--out", str(tmp_path)]) == 0
    assert main(["simulate", str(tmp_path), "--robot", "panda-pair", "--untangle"]) == 0
    j = _sim(tmp_path, "untangle")
    assert j["success"] and j["final_knot"] == "0_1"
