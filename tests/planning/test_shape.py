from __future__ import annotations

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
    from knotloom.planning.pipeline import plan

    p = plan(read_knot("10_156"))
    s, lines = p.shape, p.layout.weft_lines
    # its first line cannot be straight at slope 1 in 2; the second can, sloping
    assert s.straight_lines == (1,) and s.level_lines == ()
    second = lines[1]
    assert _on_one_line(s.array[second.first : second.last + 1])
    ((k, slope),) = s.slope_needed
    assert k == 0 and slope is not None and s.max_slope < slope <= s.max_slope + 0.15
    # the slope it names is enough: with it, the first line is straight too
    steeper = heights(p.layout, max_slope=slope)
    assert 0 in steeper.straight_lines
    why = p.to_json()["weft_lines"][0]["why_not"]  # type: ignore[index]
    assert why == f"it would need slopes up to {slope:g}, where the plan allows 0.5"
    assert "why_not" not in p.to_json()["weft_lines"][1]  # type: ignore[index]
