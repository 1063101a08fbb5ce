from __future__ import annotations

import ast

import pytest
import spherogram

from knotloom import KnotInputError, read_knot, realise, weave
from knotloom.knots import table
from knotloom.knots.code import same_diagram
from knotloom.knots.diagram import extreme_segments


def test_trefoil_cells_and_terms() -> None:
    d = realise(read_knot("1+ 2- 3+ 1- 2+ 3-"))
    # k + 2 faces of the closed diagram; cutting one exterior edge merges two
    assert len(d.cells) == 4
    assert d.cells[d.exterior].label == "ext"
    assert sorted(c.label for c in d.cells) == ["A", "B", "C", "ext"]
    assert d.cpaths == (1, 2, 3, 4, 5)
    assert set(d.exterior_cpaths) | set(d.interior_cpaths) == set(d.cpaths)
    assert d.exterior_crossings == (1, 3) and d.interior_crossings == (2,)


def test_every_cpath_has_two_cells(sample: list[table.TableKnot]) -> None:
    for knot in sample[::3]:
        d = realise(read_knot(knot.name))
        assert len(d.cells) == d.code.crossings + 1
        for piece in d.cpaths:
            left, right = d.cells_of(piece)
            # a reduced diagram has no isthmus: two different cells beside every c-path
            assert left != right, (knot.name, piece)
        ends = (0, False), (d.passages, True)
        assert all(e in d.cells[d.exterior].darts for e in ends)


def test_virtual_knots_are_rejected() -> None:
    with pytest.raises(KnotInputError, match="no planar realisation"):
        realise(read_knot("1+ 2- 1- 2+"))
    with pytest.raises(KnotInputError, match="no planar realisation"):
        realise(read_knot("O1+ U2- U1+ O2-"), closed=False)
    # as one open string it is planar: its ends lie in different cells
    d = realise(read_knot("1+ 2- 1- 2+"), closed=False)
    assert len(d.cells) == 3


def test_signed_codes_keep_their_chirality() -> None:
    right = realise(read_knot("O1+ U2+ O3+ U1+ O2+ U3+"))
    left = realise(read_knot("O1- U2- O3- U1- O2- U3-"))
    assert right.handedness == (1, 1, 1) and left.handedness == (-1, -1, -1)
    assert right.mirror().handedness == left.handedness
    plain = realise(read_knot("1+ 2- 3+ 1- 2+ 3-"))
    assert plain.handedness in ((1, 1, 1), (-1, -1, -1))


def test_closure_is_the_table_knot(sample: list[table.TableKnot]) -> None:
    for knot in sample[::10]:
        d = realise(read_knot(knot.name))
        closure = d.closure()
        assert same_diagram(closure, d.code, rotations=False)  # a closed cut adds nothing
        mine = spherogram.Link(d.pd_code()).knot_floer_homology()["ranks"]
        theirs = spherogram.Link(ast.literal_eval(knot.pd)).knot_floer_homology()["ranks"]
        assert mine == theirs, knot.name


def test_open_closure_adds_the_arc_over_the_top() -> None:
    d = realise(read_knot("1+ 2- 1- 2+"), closed=False)
    closure = d.closure()
    assert closure.crossings == 3  # the arc from the tip's cell to S1's crosses one piece
    assert closure.over[-1]  # and passes over it


def test_extreme_segments_of_the_double_coin() -> None:
    code = read_knot("double-coin")
    d = realise(code)
    sequence = weave(code).weaving_sequences[0]
    segments = extreme_segments(d, sequence)
    ext = set(d.exterior_crossings)
    assert all(a in ext and b in ext for a, b in segments)
