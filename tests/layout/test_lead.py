from __future__ import annotations

import dataclasses

import pytest

from knotloom import lay_out, plan, read_knot, weave
from knotloom.geometry import min_clearance
from knotloom.knots import table
from knotloom.layout.lead import LEAD_OUT_SHARE, lead_out
from knotloom.layout.realises import drawing_realises


def _crossing_points(lay) -> set[tuple[float, float]]:  # type: ignore[no-untyped-def]
    return {lay.points[i] for i in lay.passage_index}


@pytest.mark.parametrize("name", [k.name for k in table.knots() if k.crossings <= 8])
def test_the_lead_out_crosses_nothing_and_keeps_its_clearance(name: str) -> None:
    lay = lay_out(weave(read_knot(name)))
    led = lead_out(lay)
    assert len(led.points) == len(lay.points) and led.points[:-1] == lay.points[:-1]
    assert drawing_realises(led.diagram, led.array, led.passage_index)
    assert led.lead_out_mm >= lay.lead_out_mm - 1e-9
    assert led.lead_out_mm <= max(lay.lead_out_mm, LEAD_OUT_SHARE * lay.length_mm) + 1e-6
    # straight on: the tip's last segment only grows
    before, after = lay.array[-1] - lay.array[-2], led.array[-1] - led.array[-2]
    assert abs(before[0] * after[1] - before[1] * after[0]) < 1e-6 and before @ after > 0
    floor = min(lay.pitch, lay.lead_out_mm, lay.min_clearance_mm)
    assert min_clearance(led.array, _crossing_points(led)) >= floor - 1e-6


def test_the_lead_out_is_its_share_of_the_string_where_the_way_is_open() -> None:
    lay = lay_out(weave(read_knot("6_3")))
    assert lay.lead_out_mm == pytest.approx(lay.pitch)
    led = lead_out(lay)
    assert led.lead_out_mm == pytest.approx(LEAD_OUT_SHARE * lay.length_mm)


def test_a_strand_ahead_stops_the_lead_out_short_of_it() -> None:
    lay = lay_out(weave(read_knot("6_3")))
    assert lay.points[-2:] == ((180.0, 90.0), (210.0, 90.0))  # the tip heads along +x
    # the string first runs across the tip's way, 100 mm ahead of it, then to S1
    wall = ((310.0, -200.0), (310.0, 400.0), (0.0, 400.0))
    walled = dataclasses.replace(
        lay,
        points=wall + lay.points,
        passage_index=tuple(i + len(wall) for i in lay.passage_index),
    )
    led = lead_out(walled, share=1.0)
    # stopped one pitch (the old lead-out, here) short of the wall
    added = led.lead_out_mm - lay.lead_out_mm
    assert 100 - lay.pitch - lay.diameter / 2 <= added <= 100 - lay.pitch


def test_plans_carry_the_lead_out_they_are_asked_for_and_still_verify() -> None:
    grid = plan(read_knot("6_3"), lead_out_share=0).layout
    assert grid.lead_out_mm == pytest.approx(30.0)
    p = plan(read_knot("6_3"))  # led out by default
    assert p.layout.lead_out_mm == pytest.approx(LEAD_OUT_SHARE * grid.length_mm)
    assert p.layout.lead_out_mm > 3 * p.layout.pitch  # 6% of a 1.86 m string, against 1 pitch
    assert p.to_json()["layout"]["lead_out_mm"] == pytest.approx(p.layout.lead_out_mm, abs=1e-3)
    assert p.verified
