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
