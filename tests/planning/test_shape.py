from __future__ import annotations

import itertools

import numpy as np
import pytest

from knotloom import ShapeInfeasible, lay_out, read_knot, weave
from knotloom.planning.shape import heights


def test_clearance_slope_level_lines_and_table() -> None:
    lay = lay_out(weave(read_knot("double-coin")))
    s = heights(lay)
    pts = s.array
    assert s.separation_mm == pytest.approx(lay.diameter * 2.5)
    assert min(s.crossing_gaps().values()) >= s.vertical_gap_mm - 1e-6
    # measured in 3D, slopes included: at least the diameter plus 3 string radii
    assert min(s.crossing_distances().values()) >= s.separation_mm - 1e-2
    rise = np.abs(np.diff(pts[:, 2]))
    run = np.linalg.norm(np.diff(pts[:, :2], axis=0), axis=1)
    assert np.all(rise <= s.max_slope * run + 1e-6)
    assert pts[0, 2] == pytest.approx(lay.diameter / 2)
    assert pts[:, 2].min() >= lay.diameter / 2 - 1e-9
    for k in s.level_lines:
        line = lay.weft_lines[k]
        assert np.allclose(pts[line.first : line.last + 1, 2], pts[line.first, 2])
    assert s.level_lines == (0,)


def test_impossible_slopes_are_reported() -> None:
    lay = lay_out(weave(read_knot("3_1")))
    with pytest.raises(ShapeInfeasible, match="larger pitch"):
        heights(lay, max_slope=0.01)


def _on_one_line(pts: np.ndarray) -> bool:
    d = pts - pts[0]
    return bool(np.allclose(np.cross(d, d[-1]), 0, atol=1e-6))


def test_each_line_is_kept_straight_as_it_can_be_and_says_why_not() -> None:
    # 10_156 cut 9 from the left (its plan before polyline passes): two sequences
    lay = lay_out(weave(read_knot("10_156"), "left", 9))
    s, lines = heights(lay), lay.weft_lines
    # its first line cannot be straight at slope 1 in 2; the second can, sloping
    assert s.straight_lines == (1,) and s.level_lines == ()
    second = lines[1]
    assert _on_one_line(s.array[second.first : second.last + 1])
    ((k, slope),) = s.slope_needed
    assert k == 0 and slope is not None and s.max_slope < slope <= s.max_slope + 0.15
    # the slope it names is enough: with it, the first line is straight too
    steeper = heights(lay, max_slope=slope)
    assert 0 in steeper.straight_lines
    assert (
        s.why_not_straight(0) == f"it would need slopes up to {slope:g}, where the plan allows 0.5"
    )
    assert s.why_not_straight(1) == ""


def test_a_polyline_line_clears_its_own_trail_straight_from_corner_to_corner() -> None:
    # 11n_15's and 8_19's plans: one polyline line each; 10_137's: one whose pieces
    # cannot all be straight in 3D at slope 1 in 2
    cases = (
        ("11n_15", 14, "left", True),
        ("8_19", 14, "left", True),
        ("10_137", 14, "right", False),
    )
    for name, cut, end, pieces in cases:
        w = weave(read_knot(name), end, cut)  # type: ignore[arg-type]
        lay = lay_out(w)
        (line,) = lay.weft_lines
        assert line.kind == "polyline"
        s = heights(lay)
        assert s.straight_lines == () and s.slope_needed == ()
        assert s.polyline_lines == ((0,) if pieces else ())
        assert s.why_not_straight(0).startswith("a polyline pass")
        z = s.array[:, 2]
        code, index = lay.weave.code, lay.passage_index
        # the tip passes over its own trail by the planned gap, at every self-crossing
        for c in w.weft_self_crossings[0]:
            trail, tip = (index[p] for p, x in enumerate(code.labels) if x == c)
            assert line.first <= trail < tip <= line.last
            assert z[tip] - z[trail] >= s.vertical_gap_mm - 1e-6
        # slopes stay bounded
        d = np.diff(s.array, axis=0)
        assert np.all(np.abs(d[:, 2]) <= s.max_slope * np.linalg.norm(d[:, :2], axis=1) + 1e-6)
        if pieces:
            ends = lay.corners(line)
            for a, b in itertools.pairwise(ends):
                assert _on_one_line(s.array[a : b + 1])
