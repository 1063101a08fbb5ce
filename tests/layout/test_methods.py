from __future__ import annotations

import numpy as np

from knotloom.knots import table
from knotloom.knots.notation import read_knot
from knotloom.knots.weave import weave
from knotloom.layout.methods import lay_out
from knotloom.layout.sequences import straight_pieces, toward_tip
from knotloom.layout.types import PITCH_MM
from knotloom.planning.pipeline import candidates


def _on_line(points: np.ndarray) -> bool:
    d = points - points[0]
    return bool(np.allclose(d[:, 0] * d[-1, 1] - d[:, 1] * d[-1, 0], 0))


def test_double_coin_weft_is_one_line_to_the_tip() -> None:
    lay = lay_out(weave(read_knot("double-coin")))
    (line,) = lay.weft_lines
    assert line.crossings == (5, 8, 3, 7, 1) and line.complete
    assert line.last == len(lay.points) - 1
    span = lay.array[line.first : line.last + 1]
    assert _on_line(span)
    # the passages of 5 8 3 7 1 lie on it, in that order from the tip back
    code = lay.weave.code
    last = {c: p for p, c in enumerate(code.labels)}
    on = [lay.passage_index[last[c]] for c in line.crossings]
    assert on == sorted(on, reverse=True) and min(on) == line.first


def test_measures() -> None:
    lay = lay_out(weave(read_knot("double-coin")))
    j = lay.to_json()
    assert j["segments"] == lay.bends + 1 <= lay.bound == 22
    assert lay.min_clearance_mm >= PITCH_MM - 1e-9
    assert lay.length_mm > 0 and min(lay.grid) >= 1
    assert set(j) >= {"method", "segments", "bends", "grid", "length_mm", "min_clearance_mm"}


def test_left_end_is_turned_toward_the_tip() -> None:
    w = weave(read_knot("8_19"), "left")
    turned = toward_tip(w)
    assert turned.end == "right" and turned.removal_order == w.removal_order
    assert straight_pieces(turned, 0) >= {len(turned.code.labels)}


def test_sample_layouts_keep_their_lines_straight(sample: list[table.TableKnot]) -> None:
    for knot in sample[::4]:
        w = candidates(read_knot(knot.name))[0]
        lay = lay_out(w)
        for line in lay.weft_lines:
            assert _on_line(lay.array[line.first : line.last + 1]), knot.name
        if knot.crossings >= 3:
            assert lay.segments <= lay.bound, knot.name
        assert lay.min_clearance_mm >= PITCH_MM - 1e-9
