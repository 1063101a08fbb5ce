"""The bodkin pass read from a plan (:mod:`knotloom.robots.bodkin`): its push,
and when a plan has none."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest

from knotloom import plan, read_knot
from knotloom.robots.bodkin import (
    CLEAR_MM,
    STUB_MM,
    Bodkin,
    blocked_run_up,
    bodkin,
    no_bodkin,
)


@pytest.fixture(scope="module")
def trefoil() -> dict[str, Any]:
    return plan(read_knot("3_1")).to_json()


def test_the_push_stops_the_hand_short_of_the_first_crossing_and_the_cord_at_the_end() -> None:
    b = Bodkin(axis=(1.0, 0.0, 0.0), first=(50.0, 0.0, 14.0), end=(110.0, 0.0, 14.0),
               mouth=(35.0, 0.0, 9.0))  # fmt: skip
    p = b.push((20.0, 0.0, 14.0), lead_mm=18.0)
    assert p.grip_end == pytest.approx((50.0 - CLEAR_MM, 0.0, 14.0))
    along = np.array([p.reach_mm, 0.0, 0.0])
    assert np.asarray(p.grip_end) + along == pytest.approx((110.0 - 18.0, 0.0, 14.0))
    # the point starts where it is asked and the grip travels with it
    assert np.asarray(p.grip_start) + along == pytest.approx((20.0, 0.0, 14.0))
    assert p.length_mm == pytest.approx(p.reach_mm + STUB_MM)
    # it waits on the line, the cord's end held on beyond it two diameters short of the mouth
    assert np.asarray(b.start(4.0)) + np.array([18.0, 0.0, 0.0]) == pytest.approx((27.0, 0.0, 14.0))


def test_the_trefoils_first_pass_has_a_bodkin(trefoil: dict[str, Any]) -> None:
    b = bodkin(trefoil)
    assert b is not None and no_bodkin(trefoil) == ""
    weave = next(p for p in trefoil["phases"] if p["kind"] == "weave")
    assert b.end == pytest.approx(weave["waypoints"][-1])


def test_a_pass_that_is_no_straight_line_has_none(trefoil: dict[str, Any]) -> None:
    bent = copy.deepcopy(trefoil)
    weave = next(p for p in bent["phases"] if p["kind"] == "weave")
    a, b = (np.asarray(w, dtype=float) for w in weave["waypoints"])
    weave["waypoints"] = [a.tolist(), ((a + b) / 2 + [5.0, 0.0, 0.0]).tolist(), b.tolist()]
    assert bodkin(bent) is None and "no straight, level line" in no_bodkin(bent)


def test_a_run_up_the_string_lies_along_has_none(monkeypatch: pytest.MonkeyPatch) -> None:
    # 7_3's first candidate: its string comes to its first line along the line itself
    from knotloom.planning import pipeline

    monkeypatch.setattr(pipeline, "BODKIN_TRIES", 0)  # the planner may not mend it
    p = plan(read_knot("7_3")).to_json()
    assert bodkin(p) is None
    assert no_bodkin(p).startswith("the string laid before the mouth lies 0.0 mm")
    assert blocked_run_up(p) == no_bodkin(p)


def test_only_a_straight_level_first_pass_has_a_run_up_to_block(trefoil: dict[str, Any]) -> None:
    bent = copy.deepcopy(trefoil)
    weave = next(ph for ph in bent["phases"] if ph["kind"] == "weave")
    weave["waypoints"][1][2] += 5.0  # not level: no bodkin, whatever its run-up
    assert no_bodkin(bent) and not blocked_run_up(bent)
    assert not blocked_run_up(trefoil)


def test_a_rod_in_the_run_up_has_none(trefoil: dict[str, Any]) -> None:
    b = bodkin(trefoil)
    assert b is not None
    blocked = copy.deepcopy(trefoil)
    behind = np.asarray(b.start(4.0)) - 30.0 * np.asarray(b.axis)
    blocked["fixtures"].append(
        {**trefoil["fixtures"][0], "x": float(behind[0]), "y": float(behind[1])}
    )
    assert bodkin(blocked) is None and "stands in the bodkin's run-up" in no_bodkin(blocked)
