"""The pinboard template: the layout at 1:1 on A4 pages, for tying by hand.

The string breaks on either side of every crossing it passes under, as in the
step panels; the crossings, S1 and the tip are labelled as text a PDF reader
can search (TrueType fonts, not Type 3), the steps are numbered circles keyed
in each page's header, and two steps that start at one point are set apart.
"""

from __future__ import annotations

import textwrap
from collections.abc import Iterator
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

from knotloom.files import atomic_path
from knotloom.geometry import densify
from knotloom.pictures.canvas import broken_runs
from knotloom.pictures.figures import draw_fixtures
from knotloom.pictures.svg import STRING, WEFT
from knotloom.pictures.words import SAYS
from knotloom.planning.fixtures import Fixtures
from knotloom.planning.motion import MotionPlan

__all__ = ["A4_MM", "MARGIN_MM", "pinboard_pages", "write_pinboard"]

A4_MM = (210.0, 297.0)
MARGIN_MM = 12.0


def pinboard_pages(fix: Fixtures, moves: MotionPlan, title: str) -> Iterator[Figure]:
    """The template at 1:1 scale, tiled over A4 portrait pages with alignment
    marks; a tile the string does not reach is left out."""
    pts = fix.array
    lo = pts[:, :2].min(axis=0) - 30
    hi = pts[:, :2].max(axis=0) + 30
    width, height = A4_MM[0] - 2 * MARGIN_MM, A4_MM[1] - 2 * MARGIN_MM
    step = np.array([width - 15, height - 15])  # 15 mm overlap between neighbouring pages
    cols = max(1, int(np.ceil((hi[0] - lo[0] - 15) / step[0])))
    rows = max(1, int(np.ceil((hi[1] - lo[1] - 15) / step[1])))
    numbered = _numbered_steps(fix, moves)
    key = (
        "Steps: "
        + "; ".join(f"{n} {SAYS[ph.kind]}" for n, ph in enumerate(moves.phases, 1))
        + ". The string breaks where it passes under; each support is marked with its height."
    )
    if fix.hold_downs:
        key += (
            " A brass bar is a hold-down: pin a staple across the strand there once it is "
            "laid, before the weft passes over it."
        )
    cord = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
    key += f" Cut {cord + 100:.0f} mm of cord: the path in 3D is {cord:.0f} mm, and 100 mm to hold."
    key = textwrap.fill(key, 140)
    drawn = densify(pts[:, :2], 1.0)

    def corner(r: int, c: int) -> tuple[float, float]:
        return float(lo[0] + c * step[0]), float(lo[1] + (rows - 1 - r) * step[1])

    def reached(r: int, c: int) -> bool:
        x0, y0 = corner(r, c)
        inside = (drawn >= (x0, y0)) & (drawn <= (x0 + width, y0 + height))
        return bool(inside.all(axis=1).any())

    # a tile the string does not reach would be a blank page: left out, and the
    # rows and columns numbered over the pages there are
    tiles = [(r, c) for r in range(rows) for c in range(cols) if reached(r, c)]
    row_no = {r: n for n, r in enumerate(sorted({r for r, _ in tiles}), 1)}
    col_no = {c: n for n, c in enumerate(sorted({c for _, c in tiles}), 1)}
    for r, c in tiles:
        x0, y0 = corner(r, c)
        fig = plt.figure(figsize=(A4_MM[0] / 25.4, A4_MM[1] / 25.4))
        ax = fig.add_axes(
            (MARGIN_MM / A4_MM[0], MARGIN_MM / A4_MM[1], width / A4_MM[0], height / A4_MM[1])
        )
        ax.set_xlim(x0, x0 + width)
        ax.set_ylim(y0, y0 + height)
        ax.set_aspect("equal")
        ax.axis("off")
        draw_fixtures(ax, fix)
        lay = fix.shape.layout
        index = fix.passage_points()
        under = {i for i, over in zip(index, lay.weave.code.over, strict=True) if not over}
        for run in broken_runs(pts[:, :2], under, 2.5 * lay.diameter):
            xy = np.asarray(run)
            ax.plot(xy[:, 0], xy[:, 1], color=STRING, lw=lay.diameter * 72 / 25.4)
        seen: set[int] = set()
        for p, label in enumerate(lay.weave.code.labels):
            if label not in seen:
                seen.add(label)
                x, y = pts[index[p], :2]
                ax.annotate(lay.weave.code.user(label), (x + 4, y - 9), fontsize=9,
                            weight="bold", color=STRING, parse_math=False)  # fmt: skip
        for name, (x, y) in (("S1", pts[0, :2]), ("tip", pts[-1, :2])):
            ax.annotate(name, (x + 4, y + 4), fontsize=9, color=STRING)
        for f in fix.items:
            if f.kind == "support":
                ax.annotate(f"{f.height:.0f} mm", (f.x + f.radius + 1, f.y + 2), fontsize=7)
        for line in fix.shape.layout.weft_lines:  # a polyline bends round its corners
            span = fix.between(line.first, line.last)
            # a halo beneath the string, so a strand the pass goes under still
            # reads as over it
            halo = lay.diameter * 72 / 25.4 + 6
            ax.plot(span[:, 0], span[:, 1], color=WEFT, lw=halo, alpha=0.35, zorder=1)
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
            f"{title}: page row {row_no[r]} of {len(row_no)}, column {col_no[c]} of "
            f"{len(col_no)}. Print at 100% (no fit to page); lay the crosses of "
            "neighbouring pages on each other.\n" + key,
            ha="center",
            va="top",
            fontsize=7,
            parse_math=False,  # a $ in a knot's name is text, not mathtext
        )
        ax.plot([x0 + 10, x0 + 60], [y0 + 3, y0 + 3], color="black", lw=1.5)
        ax.annotate("50 mm", (x0 + 35, y0 + 5), ha="center", fontsize=7)
        yield fig


def _numbered_steps(fix: Fixtures, moves: MotionPlan) -> list[tuple[int, tuple[float, float]]]:
    """Where each step starts on the board, in order; a step starting where an
    earlier one does is set 9 mm to the right, so no marker hides another."""
    out: list[tuple[int, tuple[float, float]]] = []
    for n, ph in enumerate(moves.phases, 1):
        x, y = ph.waypoints[0][:2]
        while any(abs(x - u) < 8 and abs(y - v) < 8 for _, (u, v) in out):
            x += 9
        out.append((n, (x, y)))
    return out


def write_pinboard(path: Path, fix: Fixtures, moves: MotionPlan, title: str) -> int:
    """Write the pinboard template PDF atomically; returns the number of pages."""
    pages = 0
    with (
        matplotlib.rc_context({"pdf.fonttype": 42}),  # TrueType: the labels are searchable
        atomic_path(path) as tmp,
        PdfPages(tmp) as pdf,
    ):
        for fig in pinboard_pages(fix, moves, title):
            pdf.savefig(fig)
            plt.close(fig)
            pages += 1
    return pages
