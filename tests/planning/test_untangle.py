from __future__ import annotations

import numpy as np
import pytest
import shapely

from knotloom import identify, plan, read_knot, untangle
from knotloom.verify.projection import curve_pd


@pytest.mark.parametrize("name", ["double-coin", "7_1", "4_1", "3_1", "8_19"])
def test_untangling_ends_in_the_unknot(name: str) -> None:
    p = plan(read_knot(name))
    u = untangle(p.fixtures.array)
    assert u.untied and u.pulls[-1].remaining_knot == "0_1"
    for pull in u.pulls:
        assert pull.cells and len(pull.circles) == len(pull.cells) == len(pull.vectors)
        for cell, circle in zip(pull.cells, pull.circles, strict=True):
            poly = shapely.Polygon(cell.polygon)
            centre = shapely.Point(circle.centre)
            # the largest inscribed circle: inside its cell, touching the boundary
            assert poly.contains(centre)
            assert poly.exterior.distance(centre) == pytest.approx(circle.radius, rel=1e-6)
        assert all(v.direction in (1, -1) for v in pull.vectors)
        # the remaining string is the string up to the grasp point
        assert np.allclose(pull.remaining[-1], pull.grasp)
        assert identify(curve_pd(np.asarray(pull.remaining))) == pull.remaining_knot


def test_two_pulls_for_two_weaving_sequences() -> None:
    from knotloom import lay_out, weave
    from knotloom.planning.fixtures import fixtures
    from knotloom.planning.shape import heights

    # 8_19 cut 4 from the left, two straight sequences (its plan has one polyline)
    u = untangle(fixtures(heights(lay_out(weave(read_knot("8_19"), "left", 4)))).array)
    # the first pull leaves a trefoil, the second the unknot
    assert [p.remaining_knot.split(" ")[0] for p in u.pulls] == ["3_1", "0_1"]
    # the polyline plan, one weaving sequence, comes undone in one pull
    one = untangle(plan(read_knot("8_19")).fixtures.array)
    assert [p.remaining_knot.split(" ")[0] for p in one.pulls] == ["0_1"]


def test_an_observed_loose_curve_untangles() -> None:
    rng = np.random.default_rng(7)
    pts = plan(read_knot("7_1")).fixtures.array
    loose = pts + rng.normal(0, 1.0, pts.shape) * [1, 1, 0.2]
    u = untangle(loose)
    assert u.start_knot.startswith("7_1") and u.untied


def test_json_schema() -> None:
    j = untangle(plan(read_knot("3_1")).fixtures.array).to_json()
    assert j["schema"] == "knotloom.untangle/1"
    pull = j["pulls"][0]
    for key in (
        "cells",
        "circles",
        "vectors",
        "rod_path",
        "grasp",
        "pull",
        "remaining_code",
        "remaining_knot",
    ):
        assert key in pull
    assert set(pull["pull"]) == {"start", "end"}
