"""Pictures of a layout as SVG text: the diagram as the paper draws it (figure 2).

The string is drawn from S1 to the tip with a gap in the under-strand at every
crossing, the crossings numbered with the user's labels, the interior cells
lettered at the centre of their largest inscribed circle, the exterior cell
named, and the weft lines highlighted.
"""

from __future__ import annotations

from collections.abc import Callable
from html import escape

import numpy as np
import shapely

from knotloom.layout.types import Layout

__all__ = ["CELL", "STRING", "WEFT", "cell_polygons", "layout_svg"]

WEFT = "#e4572e"
STRING = "#1b2a41"
CELL = "#5c7c8a"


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
    lo = pts.min(axis=0) - pitch
    hi = pts.max(axis=0) + pitch
    width, height = hi - lo
    stroke = max(layout.diameter, pitch / 10)

    def xy(p: np.ndarray | tuple[float, float]) -> str:
        return f"{p[0] - lo[0]:.2f},{hi[1] - p[1]:.2f}"  # SVG's y runs down

    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.1f}mm" height="{height:.1f}mm" '
        f'viewBox="0 0 {width:.2f} {height:.2f}" font-family="sans-serif">',
        f"<title>{escape(title or 'knotloom layout')}</title>",
        f'<rect width="{width:.2f}" height="{height:.2f}" fill="#fbfaf7"/>',
    ]
    for label, ring in cell_polygons(layout).items():
        poly = shapely.Polygon(ring)
        if not poly.is_valid or poly.area <= 0:
            continue
        centre = shapely.maximum_inscribed_circle(poly).coords[0]
        parts.append(
            f'<text x="{centre[0] - lo[0]:.2f}" y="{hi[1] - centre[1]:.2f}" fill="{CELL}" '
            f'font-size="{pitch * 0.45:.1f}" font-style="italic" text-anchor="middle" '
            f'dominant-baseline="central">{escape(label)}</text>'
        )
    parts.append(
        f'<text x="{pitch * 0.2:.2f}" y="{pitch * 0.5:.2f}" fill="{CELL}" '
        f'font-size="{pitch * 0.35:.1f}" font-style="italic">exterior cell</text>'
    )
    for line in layout.weft_lines:
        a, b = pts[line.first], pts[line.last]
        parts.append(
            f'<polyline points="{xy(a)} {xy(b)}" stroke="{WEFT}" stroke-opacity="0.35" '
            f'stroke-width="{stroke * 3:.2f}" stroke-linecap="round" fill="none"/>'
        )
    parts += _string(layout, xy, stroke)
    for name, p in (("S1", pts[0]), ("tip", pts[-1])):
        parts.append(
            f'<circle cx="{p[0] - lo[0]:.2f}" cy="{hi[1] - p[1]:.2f}" r="{stroke * 0.9:.2f}" '
            f'fill="{WEFT if name == "tip" else STRING}"/>'
            f'<text x="{p[0] - lo[0] + stroke * 1.5:.2f}" y="{hi[1] - p[1] - stroke * 1.5:.2f}" '
            f'font-size="{pitch * 0.35:.1f}" fill="{STRING}">{name}</text>'
        )
    code = layout.weave.code
    seen: set[int] = set()
    for p, crossing in enumerate(code.labels):
        if crossing in seen:
            continue
        seen.add(crossing)
        c = pts[layout.passage_index[p]]
        parts.append(
            f'<text x="{c[0] - lo[0] + stroke * 1.2:.2f}" y="{hi[1] - c[1] + pitch * 0.38:.2f}" '
            f'font-size="{pitch * 0.32:.1f}" font-weight="bold" fill="{STRING}">'
            f"{escape(code.user(crossing))}</text>"
        )
    parts.append("</svg>")
    return "\n".join(parts)


def _string(
    layout: Layout, xy: Callable[[np.ndarray | tuple[float, float]], str], stroke: float
) -> list[str]:
    """The string, with the under-strand broken where the over-strand passes."""
    pts = layout.array
    code, index = layout.weave.code, layout.passage_index
    gap = stroke * 1.6
    under = {index[p] for p in range(len(code.labels)) if not code.over[p]}
    runs: list[list[np.ndarray]] = [[pts[0]]]
    for i in range(1, len(pts)):
        if i in under:
            a, b, c = pts[i - 1], pts[i], pts[min(i + 1, len(pts) - 1)]
            runs[-1].append(b + (a - b) * min(1.0, gap / max(float(np.linalg.norm(a - b)), 1e-9)))
            runs.append([b + (c - b) * min(1.0, gap / max(float(np.linalg.norm(c - b)), 1e-9))])
        else:
            runs[-1].append(pts[i])
    return [
        f'<polyline points="{" ".join(xy(p) for p in run)}" stroke="{STRING}" '
        f'stroke-width="{stroke:.2f}" stroke-linejoin="round" stroke-linecap="round" fill="none"/>'
        for run in runs
    ]
