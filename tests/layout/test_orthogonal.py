from __future__ import annotations

import itertools

import pytest

from knotloom import StraightnessInfeasible, read_knot, realise
from knotloom.knots import table
from knotloom.layout.orthogonal import draw, shape


def assert_valid_grid_drawing(code, drawing) -> None:  # type: ignore[no-untyped-def]
    """Axis-parallel unit-grid segments that meet only where the code says they cross."""
    pts = drawing.points
    crossing_points = {pts[i] for i in drawing.passage_index}
    for j in range(1, code.crossings + 1):
        a, b = (
            pts[drawing.passage_index[p]] for p in range(len(code.labels)) if code.labels[p] == j
        )
        assert a == b, f"crossing {j} drawn at {a} and {b}"
    segs = list(itertools.pairwise(pts))
    for (ax, ay), (bx, by) in segs:
        assert ax == bx or ay == by, "a segment is not axis-parallel"
        assert (ax, ay) != (bx, by), "a segment has no length"
    for (i, s), (j, t) in itertools.combinations(enumerate(segs), 2):
        if j == i + 1:
            continue
        x1, x2 = sorted((s[0][0], s[1][0]))
        y1, y2 = sorted((s[0][1], s[1][1]))
        x3, x4 = sorted((t[0][0], t[1][0]))
        y3, y4 = sorted((t[0][1], t[1][1]))
        if x1 <= x4 and x3 <= x2 and y1 <= y4 and y3 <= y2:
            meet = (max(x1, x3), max(y1, y3))
            assert meet == (min(x2, x4), min(y2, y4)), f"segments {s} and {t} overlap"
            assert meet in crossing_points, f"segments {s} and {t} meet off a crossing"


def test_trefoil_takes_five_bends() -> None:
    d = realise(read_knot("3_1"))
    drawing = draw(d)
    assert drawing.bends == 5
    assert_valid_grid_drawing(d.code, drawing)


def test_table_sample_draws_validly(sample: list[table.TableKnot]) -> None:
    for knot in sample:
        d = realise(read_knot(knot.name))
        drawing = draw(d)
        assert_valid_grid_drawing(d.code, drawing)
        assert drawing.bends == sum(len(t) for t in shape(d))


def test_straight_pieces_do_not_bend() -> None:
    d = realise(read_knot("double-coin"))
    keep = set(range(11, 17))
    drawing = draw(d, keep)
    assert all(not drawing.turns[p] for p in keep)
    assert_valid_grid_drawing(d.code, drawing)
    assert drawing.bends >= draw(d).bends


def test_a_stretch_that_crosses_itself_cannot_be_straight() -> None:
    # 6_1 as KnotInfo writes it: the tip's stretch from passage 5 on passes 5 and 6 twice
    d = realise(read_knot("6_1"))
    with pytest.raises(StraightnessInfeasible):
        draw(d, range(6, 13))
