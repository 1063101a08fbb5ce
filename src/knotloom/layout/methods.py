"""One front door to the layout methods: :func:`lay_out`.

Each method takes a weave (its string listed toward the tip) and its diagram
and returns a :class:`~knotloom.layout.types.Layout`:

- ``"orthogonal"`` (default): :func:`~knotloom.layout.straight.straight_layout`,
  topology-shape-metrics with the weft lines forbidden to bend;
- ``"align"``: :func:`~knotloom.layout.align.align_layout`, the paper's ALIGN.

>>> from knotloom.knots import read_knot, weave
>>> lay = lay_out(weave(read_knot("double-coin")))
>>> lay.method, lay.weft_lines[0].crossings, lay.straight
('orthogonal', (5, 8, 3, 7, 1), (True,))
"""

from __future__ import annotations

from typing import get_args

from knotloom.errors import KnotInputError
from knotloom.knots.diagram import Diagram, realise
from knotloom.knots.weave import Weave
from knotloom.layout.align import align_layout
from knotloom.layout.sequences import toward_tip
from knotloom.layout.straight import straight_layout
from knotloom.layout.types import DIAMETER_MM, PITCH_MM, Layout, Method

__all__ = ["lay_out"]


def lay_out(
    w: Weave,
    method: Method = "orthogonal",
    pitch: float = PITCH_MM,
    diameter: float = DIAMETER_MM,
    closed: bool = True,
    diagram: Diagram | None = None,
    priority: int = 0,
) -> Layout:
    """Lay the string out so that its weaving sequences are straight lines.

    When they cannot all be, sequence ``priority`` (the first by default) is
    the one kept straight; ALIGN straightens the first sequence only.
    """
    if method not in get_args(Method):
        raise KnotInputError(f"unknown layout method {method!r}: {' or '.join(get_args(Method))}")
    w = toward_tip(w)
    if diagram is None:
        diagram = realise(w.code, closed=closed)
    if method == "align":
        return align_layout(w, diagram, pitch=pitch, diameter=diameter)
    return straight_layout(w, diagram, pitch=pitch, diameter=diameter, priority=priority)
