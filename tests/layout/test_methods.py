from __future__ import annotations

import itertools

import numpy as np

from knotloom import lay_out, read_knot, weave
from knotloom.knots import table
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
            span = lay.array[line.first : line.last + 1]
            if line.kind == "straight":
                assert _on_line(span), knot.name
            else:  # a polyline only where the pull crosses itself: a vertex met twice
                assert len({tuple(p) for p in span}) < len(span), knot.name
                assert len(lay.corners(line)) > 2, knot.name
        if knot.crossings >= 3:
            assert lay.segments <= lay.bound, knot.name
        assert lay.min_clearance_mm >= PITCH_MM - 1e-9


def test_priority_lays_out_a_configuration_for_that_sequence() -> None:
    # 10_24 cut as written, removed from the right: two weaving sequences that
    # one drawing cannot both keep straight, though neither pull crosses itself
    w = weave(read_knot("10_24"), "right")
    assert len(w.weaving_sequences) == 2 and not any(w.weft_self_crossings)
    main = lay_out(w)
    assert not main.straight[1]
    own = lay_out(w, priority=1)
    assert own.straight[1] and own.points != main.points
    (line,) = (x for x in own.weft_lines if x.sequence == 1)
    assert line.crossings == own.weave.weaving_sequences[1] and line.complete
    assert _on_line(own.array[line.first : line.last + 1])
    # every crossing of the sequence lies on the line
    last = {c: p for p, c in enumerate(own.weave.code.labels)}
    on = [own.passage_index[last[c]] for c in line.crossings]
    assert min(on) == line.first and max(on) == line.last
    assert own.segments <= own.bound
    # the flags say which lines the layout has
    assert {x.sequence for x in own.weft_lines} == {i for i, s in enumerate(own.straight) if s}


def test_a_pull_over_its_own_trail_is_laid_as_a_polyline() -> None:
    # 8_19 cut 14 from the left: one sequence whose pull crosses itself at 3, the
    # tip over its trail; a straight line cannot make it, a polyline does
    w = weave(read_knot("8_19"), "left", 14)
    assert w.weft_self_crossings == ((3,),) and w.weft_under_trail == ((),)
    lay = lay_out(w)
    (line,) = lay.weft_lines
    assert line.kind == "polyline" and line.complete and line.crossings == (3, 1, 2, 4, 5, 6)
    assert lay.straight == (False,) and lay.passable == (True,)
    assert lay.segments <= lay.bound
    # the line passes crossing 3 twice: its trail first, then the tip over it
    code, index = lay.weave.code, lay.passage_index
    at = [index[p] for p, c in enumerate(code.labels) if c == 3]
    assert all(line.first <= v <= line.last for v in at)
    assert lay.points[at[0]] == lay.points[at[1]]
    assert code.over[code.labels.index(3, code.labels.index(3) + 1)]  # the later is over
    # every piece between corners is straight, each corner a turn
    ends = lay.corners(line)
    for a, b in itertools.pairwise(ends):
        assert _on_line(lay.array[a : b + 1])


def test_priority_cannot_straighten_a_pull_that_crosses_itself() -> None:
    w = weave(read_knot("10_24"), "right")
    assert lay_out(w, priority=0).points == lay_out(w).points
    # 12n_844 cut 1 from the left: the second sequence's pull crosses itself, its
    # tip under its own trail at 7, so only a polyline makes it, whatever the priority
    w = weave(read_knot("12n_844"), "left", 1)
    assert w.weft_self_crossings[1] and w.weft_under_trail[1] == (7,)
    alone = lay_out(w, priority=1)
    assert alone.points == lay_out(w).points
    assert not alone.straight[1] and alone.passable[1]
    assert [x.kind for x in alone.weft_lines if x.sequence == 1] == ["polyline"]
