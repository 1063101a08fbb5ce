"""ALIGN (paper §3.2, Algorithm 2): rotate extreme segments onto one line.

The pull of the first weaving sequence draws a stretch of string from the
passage of its last crossing to the tip. Its *extreme segments* run between
consecutive exterior crossings. ALIGN, as knotloom carries it out:

1. draw the diagram as a polygon in which every extreme segment is already
   straight (the orthogonal drawing with those pieces forbidden to bend; only
   the piece after each exterior crossing, the joint, may turn) — the paper's
   projection of each segment's crossings onto its chord;
2. going from the far end of the stretch to the tip, straighten each turn by
   rotating the string on one side of it about the turn: first the tip side
   (everything after the turn, with the crossings it carries, whose other
   strands are reconnected to them by straight connections), else the rest
   of the knot before the turn (the crossings already on the line staying
   where they are) — the paper's steps 2 to 4.

A rotation that would add a crossing or change the cyclic order of the ends
at a crossing is not made; the line then stops at that turn and the layout
says the sequence is not straight. The paper's step 5, the heights, is
:mod:`knotloom.planning.shape`. It is the paper's method, kept to compare with the
default orthogonal layout, which makes the whole stretch straight whenever
the flow says it can be.
"""

from __future__ import annotations

import numpy as np

from knotloom.errors import StraightnessInfeasible
from knotloom.knots.diagram import Diagram
from knotloom.knots.weave import Weave
from knotloom.layout.orthogonal import draw
from knotloom.layout.realises import drawing_realises
from knotloom.layout.sequences import straight_pieces
from knotloom.layout.types import Layout, WeftLine

__all__ = ["align_layout"]


def align_layout(w: Weave, diagram: Diagram, pitch: float, diameter: float) -> Layout:
    """The ALIGN layout of ``w`` (its string listed toward the tip) on ``diagram``."""
    sequences = w.weaving_sequences
    if not sequences:
        drawing = draw(diagram)
        return _layout(
            w,
            diagram,
            np.array(drawing.points, float),
            drawing.passage_index,
            (),
            (),
            pitch,
            diameter,
        )
    stretch = straight_pieces(w, 0)
    exterior = set(diagram.exterior_crossings)
    joints = {p + 1 for p, label in enumerate(w.code.labels) if label in exterior}
    try:
        drawing = draw(diagram, stretch - joints)
    except StraightnessInfeasible:
        drawing = draw(diagram)
    pts = np.array(drawing.points, dtype=float)
    index = drawing.passage_index
    first = sequences[0]
    last = {c: p for p, c in enumerate(w.code.labels)}
    start = index[last[first[-1]]]
    for turn in range(start + 1, len(pts) - 1):
        if not _turns(pts, turn):
            continue
        moved = _rotate(pts, index, diagram, turn, after=True)
        if moved is None:
            moved = _rotate(pts, index, diagram, turn, after=False)
        if moved is None:
            break
        pts = moved
    reached = max([start] + [i for i in range(start + 1, len(pts) - 1) if _turns(pts, i)])
    on_line = tuple(c for c in first if index[last[c]] >= reached)
    complete = reached == start
    lines = (WeftLine(0, on_line, reached, len(pts) - 1, complete),) if on_line else ()
    flags = (complete,) + (False,) * (len(sequences) - 1)
    return _layout(w, diagram, pts, index, lines, flags, pitch, diameter)


def _turns(pts: np.ndarray, i: int) -> bool:
    a, b = pts[i] - pts[i - 1], pts[i + 1] - pts[i]
    return bool(abs(a[0] * b[1] - a[1] * b[0]) > 1e-9 * np.hypot(*a) * np.hypot(*b) or a @ b <= 0)


def _rotate(
    pts: np.ndarray, index: tuple[int, ...], diagram: Diagram, turn: int, after: bool
) -> np.ndarray | None:
    """Rotate one side of the string about vertex ``turn`` so the string runs
    straight through it; None if that would no longer draw the diagram."""
    centre = pts[turn]
    before_dir, after_dir = centre - pts[turn - 1], pts[turn + 1] - centre
    have, want = (after_dir, before_dir) if after else (-before_dir, -after_dir)
    angle = np.arctan2(want[1], want[0]) - np.arctan2(have[1], have[0])
    rot = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    side = range(turn + 1, len(pts)) if after else range(turn)
    moving = {tuple(pts[i]) for i in side}
    staying = {tuple(pts[i]) for i in range(len(pts)) if i not in side}
    trial = pts.copy()
    for i, p in enumerate(pts):
        key = tuple(p)
        # a crossing point moves with the tip side; before the turn, the line's stay put
        if key in moving and (after or key not in staying) and i != turn:
            trial[i] = centre + rot @ (p - centre)
    return trial if drawing_realises(diagram, trial, index) else None


def _layout(
    w: Weave,
    diagram: Diagram,
    pts: np.ndarray,
    index: tuple[int, ...],
    lines: tuple[WeftLine, ...],
    flags: tuple[bool, ...],
    pitch: float,
    diameter: float,
) -> Layout:
    origin = pts.min(axis=0) - 1
    mm = tuple((float((x - origin[0]) * pitch), float((y - origin[1]) * pitch)) for x, y in pts)
    return Layout("align", w, diagram, mm, tuple(index), lines, flags, pitch, diameter)
