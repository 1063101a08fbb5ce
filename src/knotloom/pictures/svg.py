"""Pictures of a layout as SVG text: the diagram as the paper draws it (figure 2).

The string is drawn from S1 to the tip with a gap in the under-strand at every
crossing, the crossings numbered with the user's labels, the interior cells
lettered at the centre of their largest inscribed circle, the exterior cell
named, and the weft lines highlighted.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely

from knotloom.layout.types import Layout
from knotloom.pictures.canvas import Canvas

__all__ = [
    "CELL",
    "CENTRED",
    "HOLD_DOWN",
    "ROD",
    "STRING",
    "SUPPORT",
    "WEFT",
    "cell_polygons",
    "label_crossings",
    "layout_svg",
    "under_points",
]

WEFT = "#e4572e"
STRING = "#1b2a41"
CELL = "#5c7c8a"
ROD = "#8d99ae"
SUPPORT = "#2a9d8f"
HOLD_DOWN = "#b8860b"  # a brass staple
CENTRED = {"dominant-baseline": "central"}


def cell_polygons(layout: Layout) -> dict[str, list[tuple[float, float]]]:
    """Each interior cell's boundary as a polygon in millimetres."""
    pts, index = layout.points, layout.passage_index
    n = len(index)

    def piece(p: int) -> list[tuple[float, float]]:
        start = 0 if p == 0 else index[p - 1]
        stop = len(pts) - 1 if p == n else index[p]
        return list(pts[start : stop + 1])

    out = {}
    for i, cell in enumerate(layout.diagram.cells):
        if i == layout.diagram.exterior:
            continue
        ring: list[tuple[float, float]] = []
        for p, forward in cell.darts:
            run = piece(p) if forward else piece(p)[::-1]
            ring += run[1:] if ring else run
        out[cell.label] = ring
    return out


def layout_svg(layout: Layout, title: str = "") -> str:
    """The layout as a standalone SVG document (millimetre units)."""
    pts = layout.array
    pitch = layout.pitch
    canvas = Canvas(pts.min(axis=0) - pitch, pts.max(axis=0) + pitch, title or "knotloom layout")
    stroke = max(layout.diameter, pitch / 10)
    for label, ring in cell_polygons(layout).items():
        poly = shapely.Polygon(ring)
        if not poly.is_valid or poly.area <= 0:
            continue
        centre = shapely.maximum_inscribed_circle(poly).coords[0]
        canvas.text(centre, label, pitch * 0.45, CELL, "middle", CENTRED | {"font-style": "italic"})
    canvas.text(
        (canvas.lo[0] + pitch * 0.2, canvas.hi[1] - pitch * 0.5),
        "exterior cell",
        pitch * 0.35,
        CELL,
        style={"font-style": "italic"},
    )
    for line in layout.weft_lines:  # a polyline line bends at its corners
        canvas.polyline(pts[line.first : line.last + 1], WEFT, stroke * 3, opacity=0.35)
    canvas.string(pts, under_points(layout), STRING, stroke)
    for name, p in (("S1", pts[0]), ("tip", pts[-1])):
        canvas.circle(p, stroke * 0.9, fill=WEFT if name == "tip" else STRING)
        canvas.text(p + stroke * 1.5, name, pitch * 0.35)
    label_crossings(canvas, pts, layout.passage_index, layout)
    return canvas.svg()


def under_points(layout: Layout) -> set[int]:
    """The layout's points where the string passes under."""
    code, index = layout.weave.code, layout.passage_index
    return {index[p] for p in range(len(code.labels)) if not code.over[p]}


def label_crossings(canvas: Canvas, pts: np.ndarray, index: Sequence[int], layout: Layout) -> None:
    """Each crossing's user label, once, beside its first passage: ``index[p]``
    is passage ``p``'s point in ``pts`` (the layout's, or the wrapped path's)."""
    code, pitch = layout.weave.code, layout.pitch
    stroke = max(layout.diameter, pitch / 10)
    seen: set[int] = set()
    for p, crossing in enumerate(code.labels):
        if crossing in seen:
            continue
        seen.add(crossing)
        c = pts[index[p]]
        canvas.text(
            (c[0] + stroke * 1.2, c[1] - pitch * 0.38),
            code.user(crossing),
            pitch * 0.32,
            style={"font-weight": "bold"},
        )
