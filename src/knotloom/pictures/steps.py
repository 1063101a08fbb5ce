"""The step panels, drawn as SVG: what a person (or a reviewer of a robot's
plan) follows, after the paper's figures 4, 6 and 12.

For a plan: the layout with its fixtures, then per weaving sequence the warp
laid up to it (the rest of the string dashed, not laid yet) and the weft
pass, straight or a polyline round its corner rods; for an untangling, two
panels per pull: the rod aligning the cells (their largest inscribed
circles and the rod's vectors), then the grasp and the pull. The string
breaks wherever it passes under, so over and under read as on a knot
diagram.

>>> from knotloom.planning import plan, untangle
>>> from knotloom.knots import read_knot
>>> p = plan(read_knot("3_1"))
>>> [s.name for s in step_panels(p.fixtures, p.motion)]
['01-layout', '02-warp-1', '03-weft-1']
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from knotloom.files import plural
from knotloom.pictures.canvas import Canvas
from knotloom.pictures.svg import (
    CELL,
    CENTRED,
    HOLD_DOWN,
    ROD,
    STRING,
    SUPPORT,
    WEFT,
    label_crossings,
)
from knotloom.planning.fixtures import Fixtures
from knotloom.planning.motion import MotionPlan
from knotloom.planning.untangle import Untangle

__all__ = ["StepPanel", "step_panels", "untangle_panels"]


@dataclass(frozen=True)
class StepPanel:
    """One step picture: its file stem (``NN-name``) and its SVG text."""

    name: str
    svg: str


def _canvas(points: np.ndarray, title: str, margin: float) -> Canvas:
    lo = points[:, :2].min(axis=0) - margin
    hi = points[:, :2].max(axis=0) + margin
    hi[1] += margin * 0.6  # room for the title
    canvas = Canvas(lo, hi, title)
    canvas.text((lo[0] + margin * 0.2, hi[1] - margin * 0.55), title, margin * 0.32)
    return canvas


def _ends(canvas: Canvas, pts: np.ndarray, size: float) -> None:
    for name, p, color in (("S1", pts[0], STRING), ("tip", pts[-1], WEFT)):
        canvas.circle(p, size * 0.25, fill=color)
        canvas.text((p[0] + size * 0.3, p[1] + size * 0.3), name, size * 0.35)


def _fixtures(canvas: Canvas, fix: Fixtures) -> None:
    for f in fix.items:
        if f.kind == "rod":
            canvas.circle((f.x, f.y), f.radius, fill=ROD)
        elif f.kind == "support":
            canvas.square((f.x, f.y), f.radius, SUPPORT)


def _hold_downs(canvas: Canvas, fix: Fixtures) -> None:
    for f in fix.items:
        if f.kind == "hold-down":
            canvas.polyline(f.legs(), HOLD_DOWN, 2 * f.wire)


def _board(fix: Fixtures, title: str, laid_upto: int = -1) -> Canvas:
    """The fixtures and the wrapped string, seen from above."""
    lay = fix.shape.layout
    pts = fix.array[:, :2]
    canvas = _canvas(pts, title, lay.pitch)
    _fixtures(canvas, fix)
    passages = fix.passage_points()
    under = {i for i, over in zip(passages, lay.weave.code.over, strict=True) if not over}
    width = max(lay.diameter, lay.pitch / 10)
    # a hold-down is over its strand and under the weft that passes over it: on
    # top while that weft is yet to come (dashed), else beneath it
    if laid_upto < 0:
        _hold_downs(canvas, fix)
    canvas.string(pts, under, STRING, width, dashed_from=laid_upto)
    if laid_upto >= 0:
        _hold_downs(canvas, fix)
    label_crossings(canvas, pts, passages, lay)
    _ends(canvas, pts, lay.pitch)
    return canvas


def step_panels(fix: Fixtures, moves: MotionPlan, undo: Untangle | None = None) -> list[StepPanel]:
    """The step panels, in the order a person follows them."""
    lay = fix.shape.layout
    pts = fix.array
    width = max(lay.diameter, lay.pitch / 10)
    counted = [plural(fix.rods, "rod"), plural(fix.supports, "support")]
    counted += [plural(fix.hold_downs, "hold-down")] if fix.hold_downs else []
    canvas = _board(fix, f"1. Layout and fixtures: {', '.join(counted)}")
    for line in lay.weft_lines:  # a polyline line bends round its corner rods
        canvas.polyline(fix.between(line.first, line.last), WEFT, width * 3, opacity=0.3)
    out = [StepPanel("01-layout", canvas.svg())]
    weaves = [p for p in moves.phases if p.kind == "weave"]
    for n, ph in enumerate(weaves, 1):
        title = f"{2 * n}. Lay the warp up to weaving sequence {ph.sequence}"
        out.append(
            StepPanel(f"{2 * n:02d}-warp-{ph.sequence}", _board(fix, title, ph.span[0]).svg())
        )
        how = "polyline" if ph.polyline else "straight"
        canvas = _board(fix, f"{2 * n + 1}. Re-grasp, then one {how} weft pass")
        passes_under = [  # the pass's own passages that go under: the arrow breaks there
            pts[i]
            for i, over in zip(fix.passage_points(), lay.weave.code.over, strict=True)
            if not over and ph.span[0] <= i <= ph.span[1]
        ]
        canvas.arrow_along(ph.waypoints, WEFT, width * 1.2, passes_under)
        out.append(StepPanel(f"{2 * n + 1:02d}-weft-{ph.sequence}", canvas.svg()))
    if undo is not None:
        out += untangle_panels(undo, first=len(out) + 1, pitch=lay.pitch)
    return out


def untangle_panels(undo: Untangle, first: int = 1, pitch: float = 30.0) -> list[StepPanel]:
    """Two panels per pull: the rod aligning the cells, then the grasp and pull.

    A loose string's crossings are where its pieces cross from above, each
    broken on the lower piece."""
    out = []
    step = first
    width = pitch / 10
    for n, pull in enumerate(undo.pulls, 1):
        before = np.asarray(pull.points)
        canvas = _canvas(before, f"{step}. Untangle, pull {n}: align with the rod", pitch)
        for cell in pull.cells:
            canvas.polygon(cell.polygon, CELL, opacity=0.15)
        canvas.curve(before, STRING, width)
        for c in pull.circles:
            canvas.circle(c.centre, c.radius, stroke=CELL, width=width / 3)
            corner = (c.centre[0] + c.radius * 0.5, c.centre[1] + c.radius * 0.5)
            canvas.text(corner, c.cell, pitch * 0.35, CELL, "middle", CENTRED)  # clear of the rod
        for v in pull.vectors:
            tip = (v.point[0], v.point[1] + v.direction * pitch * 0.4)
            canvas.arrow(v.point, tip, WEFT, width * 0.8)
        if len(pull.rod_path):
            canvas.polyline(pull.rod_path, ROD, width * 1.6, opacity=0.8)
        _ends(canvas, before, pitch)
        out.append(StepPanel(f"{step:02d}-untangle-{n}-rod", canvas.svg()))
        step += 1
        after = np.asarray(pull.remaining)
        title = f"{step}. Untangle, pull {n}: grasp and pull (left: {pull.remaining_knot})"
        canvas = _canvas(np.vstack([after, [pull.pull_end]]), title, pitch)
        canvas.curve(after, STRING, width)
        canvas.square(pull.pull_start, width, WEFT)
        canvas.arrow(pull.pull_start, pull.pull_end, WEFT, width * 1.2)
        _ends(canvas, after, pitch)
        out.append(StepPanel(f"{step:02d}-untangle-{n}-pull", canvas.svg()))
        step += 1
    return out
