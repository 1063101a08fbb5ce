"""Layout: the string on the table, each weaving sequence on one straight line.

:func:`lay_out` is the front door; the methods behind it are
:mod:`~knotloom.layout.straight` (topology-shape-metrics with straight weft
lines, :mod:`~knotloom.layout.orthogonal`) and :mod:`~knotloom.layout.align`
(the paper's ALIGN). :func:`drawing_realises` checks any of them;
:func:`lead_out` leaves the tip string to spare past its last crossing.
Names load on first use (PEP 562), so the defaults cost no numpy.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from knotloom.layout.defaults import DIAMETER_MM, LEAD_OUT_SHARE, PITCH_MM, ROD_DIAMETER_MM
from knotloom.lazy import lazy

if TYPE_CHECKING:
    from knotloom.layout.align import align_layout
    from knotloom.layout.lead import lead_out
    from knotloom.layout.methods import lay_out
    from knotloom.layout.orthogonal import OrthogonalDrawing, draw
    from knotloom.layout.realises import drawing_realises
    from knotloom.layout.sequences import straight_pieces, toward_tip
    from knotloom.layout.straight import straight_layout
    from knotloom.layout.types import Layout, Method, WeftLine

__all__ = [
    "DIAMETER_MM",
    "LEAD_OUT_SHARE",
    "PITCH_MM",
    "ROD_DIAMETER_MM",
    "Layout",
    "Method",
    "OrthogonalDrawing",
    "WeftLine",
    "align_layout",
    "draw",
    "drawing_realises",
    "lay_out",
    "lead_out",
    "straight_layout",
    "straight_pieces",
    "toward_tip",
]

_HOME = {
    "align_layout": "align",
    "lead_out": "lead",
    "lay_out": "methods",
    "OrthogonalDrawing": "orthogonal",
    "draw": "orthogonal",
    "drawing_realises": "realises",
    "straight_pieces": "sequences",
    "toward_tip": "sequences",
    "straight_layout": "straight",
    "Layout": "types",
    "Method": "types",
    "WeftLine": "types",
}


__getattr__ = lazy(__name__, {n: f"knotloom.layout.{m}" for n, m in _HOME.items()}, globals())
