"""The pinboard template: the layout at 1:1 on A4 pages, for tying by hand."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

from knotloom.files import atomic_path
from knotloom.pictures.figures import draw_fixtures
from knotloom.pictures.svg import STRING, WEFT
from knotloom.planning.fixtures import Fixtures
from knotloom.planning.motion import MotionPlan

__all__ = ["A4_MM", "MARGIN_MM", "pinboard_pages", "write_pinboard"]

A4_MM = (210.0, 297.0)
MARGIN_MM = 12.0


def pinboard_pages(fix: Fixtures, moves: MotionPlan, title: str) -> Iterator[Figure]:
    """The template at 1:1 scale, tiled over A4 portrait pages with alignment marks."""
    pts = fix.array
    lo = pts[:, :2].min(axis=0) - 30
    hi = pts[:, :2].max(axis=0) + 30
    width, height = A4_MM[0] - 2 * MARGIN_MM, A4_MM[1] - 2 * MARGIN_MM
    step = np.array([width - 15, height - 15])  # 15 mm overlap between neighbouring pages
    cols = max(1, int(np.ceil((hi[0] - lo[0] - 15) / step[0])))
    rows = max(1, int(np.ceil((hi[1] - lo[1] - 15) / step[1])))
    numbered = _numbered_steps(fix, moves)
    for r in range(rows):
        for c in range(cols):
            x0, y0 = lo[0] + c * step[0], lo[1] + (rows - 1 - r) * step[1]
            fig = plt.figure(figsize=(A4_MM[0] / 25.4, A4_MM[1] / 25.4))
            ax = fig.add_axes(
                (MARGIN_MM / A4_MM[0], MARGIN_MM / A4_MM[1], width / A4_MM[0], height / A4_MM[1])
            )
            ax.set_xlim(x0, x0 + width)
            ax.set_ylim(y0, y0 + height)
            ax.set_aspect("equal")
            ax.axis("off")
            draw_fixtures(ax, fix)
            ax.plot(pts[:, 0], pts[:, 1], color=STRING, lw=fix.shape.layout.diameter * 72 / 25.4)
            for line in fix.shape.layout.weft_lines:
                a, b = pts[fix.path_index[line.first]], pts[fix.path_index[line.last]]
                ax.plot([a[0], b[0]], [a[1], b[1]], color=WEFT, lw=6, alpha=0.35)
            for n, (x, y) in numbered:
                ax.annotate(
                    str(n),
                    (x, y),
                    fontsize=9,
                    color="white",
                    ha="center",
                    va="center",
                    bbox={"boxstyle": "circle", "fc": WEFT, "ec": "none"},
                )
            for mx in (x0 + 7.5, x0 + width - 7.5):
                for my in (y0 + 7.5, y0 + height - 7.5):
                    ax.plot([mx - 5, mx + 5], [my, my], color="black", lw=0.6)
                    ax.plot([mx, mx], [my - 5, my + 5], color="black", lw=0.6)
            fig.text(
                0.5,
                0.985,
                f"{title}: page row {r + 1} of {rows}, column {c + 1} of "
                f"{cols}. Print at 100% (no fit to page); lay the crosses of "
                "neighbouring pages on each other.",
                ha="center",
                va="top",
                fontsize=7,
            )
            ax.plot([x0 + 10, x0 + 60], [y0 + 3, y0 + 3], color="black", lw=1.5)
            ax.annotate("50 mm", (x0 + 35, y0 + 5), ha="center", fontsize=7)
            yield fig


def _numbered_steps(fix: Fixtures, moves: MotionPlan) -> list[tuple[int, tuple[float, float]]]:
    """Where each step starts on the board: 1 at S1, then every phase in order."""
    out = []
    for n, ph in enumerate(moves.phases, 1):
        x, y = ph.waypoints[0][:2]
        out.append((n, (x, y)))
    return out


def write_pinboard(path: Path, fix: Fixtures, moves: MotionPlan, title: str) -> int:
    """Write the pinboard template PDF atomically; returns the number of pages."""
    pages = 0
    with atomic_path(path) as tmp, PdfPages(tmp) as pdf:
        for fig in pinboard_pages(fix, moves, title):
            pdf.savefig(fig)
            plt.close(fig)
            pages += 1
    return pages
