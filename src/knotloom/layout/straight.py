"""The default layout method: weft lines straight in an orthogonal drawing.

The diagram is drawn orthogonally (:mod:`knotloom.layout.orthogonal`) with
the c-paths between consecutive crossings of every weaving sequence forbidden
to bend, so each sequence lies on one straight line; the first sequence's line
runs on to the tip. When the constraints cannot all hold, the first weaving
sequence (made last in tying, first in untying) is kept straight and the
others are said not to be; if even that is impossible (its pull would cross
itself), the longest straight run from the tip is kept. A sequence whose
pulled stretch crosses itself cannot be straight, and needs not be: its
pieces may bend, each bend a rod the trailing string wraps, and its weft line
is a polyline; where its tip passes under its own trail, the fixtures hold
that stretch of the trail high. ``priority=i`` keeps
sequence i straight instead, whole, when it can be: the configuration of the
string for that sequence's own pass.

>>> from knotloom.knots import read_knot, realise, weave
>>> w = weave(read_knot("double-coin"))
>>> lay = straight_layout(w, realise(w.code), pitch=30.0, diameter=4.0)
>>> lay.weft_lines[0].crossings, lay.straight
((5, 8, 3, 7, 1), (True,))
>>> w = weave(read_knot("8_19"), "left", 14)  # its pull passes over its own trail at 3
>>> lay = straight_layout(w, realise(w.code), pitch=30.0, diameter=4.0)
>>> lay.weft_lines[0].kind, lay.straight, lay.passable
('polyline', (False,), (True,))
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from knotloom.errors import StraightnessInfeasible
from knotloom.knots.diagram import Diagram
from knotloom.knots.weave import Weave
from knotloom.layout.orthogonal import OrthogonalDrawing, draw
from knotloom.layout.sequences import line_start, removal_positions, straight_pieces
from knotloom.layout.types import Layout, PassKind, WeftLine

__all__ = ["polyline_sequences", "straight_layout"]


def polyline_sequences(w: Weave) -> frozenset[int]:
    """The weaving sequences (0 the first) made by a polyline pass: their pulled
    stretch crosses itself."""
    return frozenset(i for i, crossed in enumerate(w.weft_self_crossings) if crossed)


def straight_layout(
    w: Weave, diagram: Diagram, pitch: float, diameter: float, priority: int = 0
) -> Layout:
    """The orthogonal layout of ``w`` (its string listed toward the tip) on
    ``diagram`` with its weaving sequences straight; when they cannot all be,
    sequence ``priority`` (the first by default) is the one kept straight."""
    limit = 3 * w.code.crossings - 2 if w.code.crossings >= 3 else None
    drawing, straight, lines = _straightest(w, diagram, limit, priority)
    origin = np.array(drawing.points).min(axis=0) - 1
    points = tuple(
        (float((x - origin[0]) * pitch), float((y - origin[1]) * pitch)) for x, y in drawing.points
    )
    weft = tuple(
        WeftLine(
            i,
            crossings,
            line_start(w, drawing.passage_index, crossings),
            len(points) - 1
            if i == 0
            else drawing.passage_index[removal_positions(w)[crossings[0]]],
            complete,
            kind,
        )
        for i, crossings, complete, kind in lines
    )
    return Layout(
        "orthogonal", w, diagram, points, drawing.passage_index, weft, straight, pitch, diameter
    )


_Line = tuple[int, tuple[int, ...], bool, PassKind]  # sequence, crossings, complete, kind


def _straightest(
    w: Weave, diagram: Diagram, limit: int | None = None, priority: int = 0
) -> tuple[OrthogonalDrawing, tuple[bool, ...], tuple[_Line, ...]]:
    """The drawing with the most weaving sequences straight, and which they are.

    A polyline sequence (:func:`polyline_sequences`) is left free to bend and
    counted made, not straight.
    When they cannot all be made, sequence ``priority`` is kept straight
    whole (the others are not constrained, and said not to be); when it cannot
    be, or ``priority`` is 0, the longest straight run of the first sequence
    from the tip is kept.
    A drawing of more than ``limit`` segments (the paper's 3k - 2) counts as
    infeasible, so straightness never costs the bound.
    """

    def within(pieces: set[int], costly: Iterable[int] = ()) -> OrthogonalDrawing:
        drawing = draw(diagram, pieces, costly)
        if limit is not None and drawing.bends + 1 > limit:
            raise StraightnessInfeasible(f"more than {limit} segments")
        return drawing

    sequences = w.weaving_sequences
    if not sequences:
        return draw(diagram), (), ()
    bent = polyline_sequences(w)
    kept = [i for i in range(len(sequences)) if i not in bent]
    everything = set().union(*(straight_pieces(w, i) for i in kept))
    # a polyline pass turns as little as it can (each corner a rod its trail is
    # drawn round), unless that costs the bound
    passes = set().union(*(straight_pieces(w, i) for i in bent)) - everything
    try:
        try:
            drawing = within(everything, passes)
        except StraightnessInfeasible:
            if not passes:
                raise
            drawing = within(everything)
        return (
            drawing,
            tuple(i not in bent for i in range(len(sequences))),
            tuple(
                (i, s, True, "polyline" if i in bent else "straight")
                for i, s in enumerate(sequences)
            ),
        )
    except StraightnessInfeasible:
        pass
    if priority:
        # sequence ``priority`` whole, for its own pass; if even that is impossible
        # the layout is the default one, which says the sequence is not straight
        try:
            drawing = within(straight_pieces(w, priority))
        except StraightnessInfeasible:
            pass
        else:
            straight = tuple(i == priority for i in range(len(sequences)))
            return drawing, straight, ((priority, sequences[priority], True, "straight"),)
    first = sequences[0]
    for upto in range(len(first), 0, -1):
        try:
            drawing = within(straight_pieces(w, 0, upto))
        except StraightnessInfeasible:
            continue
        complete = upto == len(first)
        return (
            drawing,
            (complete,) + (False,) * (len(sequences) - 1),
            ((0, first[:upto], complete, "straight"),),
        )
    return draw(diagram), (False,) * len(sequences), ()
