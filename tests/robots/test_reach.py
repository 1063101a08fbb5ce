"""The reach map: the SCARA's annulus, the Panda's area in good time, and the
picture written by ``knotloom trajectory``."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from knotloom.cli import main
from knotloom.robots import robot
from knotloom.robots.reach import reach_area, scara_radii, waypoint_margins
from knotloom.robots.workcell import Base


def test_the_scara_reaches_its_annulus_within_j1s_sector() -> None:
    r = robot("scara")
    inner, outer = scara_radii(r)
    area = reach_area(r, Base(100.0, -50.0, 30.0), 10.0)
    dx, dy = area.x - 100.0, area.y + 50.0
    rad = np.hypot(dx, dy)
    reached = area.margin >= 0
    assert reached.any()
    assert (rad[reached] >= inner - 1e-6).all() and (rad[reached] <= outer + 1e-6).all()
    # straight ahead is reached at every radius of the annulus; straight behind, none
    az = np.degrees(np.arctan2(dy, dx)) - 30.0
    ahead = (np.abs((az + 180) % 360 - 180) < 1) & (rad > inner + 30) & (rad < outer - 30)
    behind = (np.abs(az % 360 - 180) < 1) & (rad > inner + 30) & (rad < outer - 30)
    assert reached[ahead].all() and not reached[behind].any()


def test_the_panda_area_is_quick_and_within_its_reach() -> None:
    area = reach_area(robot("panda"), Base(0.0, 0.0, 0.0), 10.0)
    rad = np.hypot(area.x, area.y)[area.margin >= 0]
    assert area.seconds < 10.0  # a hang guard: its time is bench_robots.py's to report
    assert rad.min() > 100 and rad.max() < 860  # the Panda reaches 855 mm
    assert math.isclose(float(area.x[0, 3]), float(area.x[-1, 3]))  # the ring closes


@pytest.fixture(scope="module")
def planned(plan_dir: Callable[..., Path]) -> Path:
    return plan_dir("double-coin")


def test_trajectory_writes_the_reach_map(planned: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["trajectory", str(planned), "--robot", "panda"]) == 0
    out = capsys.readouterr().out
    assert "reach.png" in out and "reach map in" in out
    png = (planned / "reach.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000
    assert not [p for p in planned.iterdir() if p.name.startswith(".")]  # no temporaries left


def test_waypoint_margins_agree_with_the_trajectory(planned: Path) -> None:
    from knotloom.robots.placement import place
    from knotloom.robots.trajectory import trajectory
    from knotloom.robots.workcell import workcell

    plan = json.loads((planned / "plan.json").read_text())
    r = robot("scara")
    bases, _ = place(plan, r)
    t = trajectory(plan, r, bases)
    q = np.vstack([p.positions for p in t.phases])
    wp = t.waypoints  # the plan's waypoints the trajectory works, and the bodkin's
    joints, arm, gap = waypoint_margins(workcell(plan, r, bases), q, wp)
    assert joints.shape == (len(wp), r.dofs) and (arm == 0).all()
    assert gap.max() < 1.0  # every waypoint is passed within 1 mm
    assert joints.min() >= t.margins().min() - 1e-3  # the samples are rounded to 1e-6


def test_the_reach_map_draws_each_hold_down_as_its_bar() -> None:
    from matplotlib.colors import to_hex

    from knotloom.knots import read_knot
    from knotloom.pictures.reach import reach_map
    from knotloom.pictures.svg import HOLD_DOWN
    from knotloom.planning.pipeline import plan
    from knotloom.robots.placement import place
    from knotloom.robots.trajectory import trajectory

    value = plan(read_knot("double-coin"), hold_downs=True).to_json()
    staples = [f for f in value["fixtures"] if f["kind"] == "hold-down"]
    r = robot("scara")
    bases, _ = place(value, r)
    fig = reach_map(value, trajectory(value, r, bases)).figure
    bars = [
        line
        for ax in fig.axes
        for line in ax.get_lines()
        if to_hex(line.get_color()) == HOLD_DOWN and len(line.get_xdata()) == 2
    ]
    assert staples and len(bars) == 2 * len(staples)  # in the work cell and on the board
    assert "hold-downs" in [t.get_text() for t in fig.legends[0].get_texts()]
