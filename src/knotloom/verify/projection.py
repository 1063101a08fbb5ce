"""Projection: a closed polyline seen from above, its crossings, Gauss and PD codes.

Conventions
-----------
- The projection plane has a right-handed frame (e1, e2) with e1 x e2 = v, the
  view direction, which is within one degree of +z: the drawing is the curve
  seen from above. Depth is the coordinate along v; the passage with the larger
  depth passes over.
- A crossing is positive (+1) when, looking along the over-strand, the
  under-strand passes from right to left: ``cross(over_dir, under_dir) > 0`` in
  the (e1, e2) frame. This is the usual right-handed crossing, and the sign
  ``knotloom.knots.notation.from_pd`` and spherogram give to a KnotTheory PD code.
- PD codes follow KnotTheory: ``(a, b, c, d)`` lists strand labels
  counter-clockwise from the incoming under-strand ``a``; the under-strand runs
  ``a -> c``; the over-strand runs ``d -> b`` at a positive crossing and
  ``b -> d`` at a negative one. Strand ``j`` (1-based) is the piece of the
  closed curve entering its ``j``-th passage, so labels increase along the
  curve from S1, and strand 1 is the one that comes back to S1 through the
  closure.

The unknot has no crossings: its PD code is the empty list, its code is
``None`` (a :class:`~knotloom.knots.code.Code` has at least one crossing) and its knot
Floer ranks are ``{(0, 0): 1}``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from knotloom.errors import KnotInputError, StrandsTouch
from knotloom.knots.code import Code
from knotloom.knots.pd import PD
from knotloom.verify.curves import _clean, close_over_the_top
from knotloom.verify.primitives import (
    FloatArray,
    _cross2,
    _frame,
    _point_segment,
    _segment_distance,
)

__all__ = ["TILTS", "TOUCH_MM", "Crossing", "Projection", "curve_code", "curve_pd", "project_curve"]

TOUCH_MM = 1e-6
"""Two strands closer than this (mm) at a crossing touch: over/under is undecided."""

TILTS: tuple[tuple[float, float, float], ...] = (
    (0.0123, 0.0071, 1.0),
    (-0.0089, 0.0137, 1.0),
    (0.0157, -0.0043, 1.0),
    (-0.0061, -0.0113, 1.0),
    (0.0211, 0.0167, 1.0),
    (0.0033, -0.0191, 1.0),
    (-0.0173, 0.0029, 1.0),
    (0.0097, 0.0233, 1.0),
)
"""View directions tried in turn until one gives a generic projection."""

_REL_TOL = 1e-9  # geometric tolerance in the projection plane, relative to the curve's size
_CHUNK = 2_000_000  # pairs of segments tested at once
_INDEXED = 1_000  # from this many segments on, pairs come from a spatial index


# ---------------------------------------------------------------------------
# Values


@dataclass(frozen=True)
class Crossing:
    """One crossing of a projection.

    ``over`` and ``under`` are ``(segment, t)``: the crossing lies at ``t`` in
    ``[0, 1)`` along segment ``segment`` (from vertex ``segment`` to the next).
    ``sign`` is +1 for a right-handed crossing (see the module's conventions),
    ``gap_mm`` the depth by which the over-strand passes above the under-strand
    and ``point`` the midpoint of the two passages in 3D.
    """

    label: int
    over: tuple[int, float]
    under: tuple[int, float]
    sign: int
    gap_mm: float
    point: tuple[float, float, float]


@dataclass(frozen=True)
class Projection:
    """The crossings of a polyline seen along ``direction``.

    ``passages`` lists ``(label, over)`` in order along the curve from its first
    vertex; labels are numbered 1..k in order of first appearance and
    ``crossings[label - 1]`` describes crossing ``label``. ``touching`` holds
    the places where two strands touch (then the diagram is not a knot
    diagram and ``crossings`` may be incomplete).
    """

    direction: tuple[float, float, float]
    closed: bool
    segments: int
    crossings: tuple[Crossing, ...]
    passages: tuple[tuple[int, bool], ...]
    touching: tuple[tuple[tuple[float, float, float], float], ...] = ()

    @property
    def min_gap_mm(self) -> float:
        """The smallest depth gap at any crossing (``inf`` without crossings)."""
        gaps = [c.gap_mm for c in self.crossings] + [g for _, g in self.touching]
        return min(gaps, default=math.inf)

    def code(self) -> Code | None:
        """The signed Gauss code of the passages, or ``None`` without crossings."""
        if not self.passages:
            return None
        hand = {c.label: c.sign for c in self.crossings}
        return Code.from_entries(list(self.passages), handedness=hand, notation="curve")

    def pd(self) -> PD:
        """The PD code (KnotTheory convention) of the closed polyline."""
        if not self.closed:
            raise KnotInputError("a PD code needs a closed curve: close the string first")
        n2 = len(self.passages)
        where: dict[tuple[int, bool], int] = {p: i for i, p in enumerate(self.passages)}

        def enter(i: int) -> int:
            return i + 1

        def leave(i: int) -> int:
            return (i + 1) % n2 + 1

        out: PD = []
        for c in self.crossings:
            u = where[(c.label, False)]
            o = where[(c.label, True)]
            if c.sign > 0:
                out.append((enter(u), leave(o), leave(u), enter(o)))
            else:
                out.append((enter(u), enter(o), leave(u), leave(o)))
        return out


def _candidates(lo: FloatArray, hi: FloatArray, closed: bool) -> tuple[NDArray[Any], NDArray[Any]]:
    """Pairs i < j of non-adjacent segments whose bounding boxes overlap, by i then j."""
    m = len(lo)
    if m >= _INDEXED:
        return _indexed_candidates(lo, hi, closed)
    step = max(1, _CHUNK // max(m, 1))
    found_i, found_j = [], []
    for s in range(0, m - 2, step):
        e = min(m - 2, s + step)
        cols = slice(s + 2, m)
        ov = (lo[s:e, None, 0] <= hi[None, cols, 0]) & (hi[s:e, None, 0] >= lo[None, cols, 0])
        ov &= (lo[s:e, None, 1] <= hi[None, cols, 1]) & (hi[s:e, None, 1] >= lo[None, cols, 1])
        i = np.arange(s, e)[:, None]
        j = np.arange(s + 2, m)[None, :]
        ov &= j >= i + 2
        if closed and s == 0:
            ov[0, m - 1 - (s + 2)] = False  # the last segment is adjacent to the first
        ii, jj = np.nonzero(ov)
        found_i.append(ii + s)
        found_j.append(jj + s + 2)
    if not found_i:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    return np.concatenate(found_i), np.concatenate(found_j)


def _indexed_candidates(
    lo: FloatArray, hi: FloatArray, closed: bool
) -> tuple[NDArray[Any], NDArray[Any]]:
    """:func:`_candidates` from an R-tree of the boxes (shapely's STRtree): the
    pairs of boxes that meet, without testing all m^2 of them."""
    import shapely

    boxes = shapely.box(lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1])
    i, j = shapely.STRtree(boxes).query(boxes, predicate="intersects")
    keep = j >= i + 2
    if closed:
        keep &= ~((i == 0) & (j == len(lo) - 1))  # the last segment is adjacent to the first
    i, j = i[keep], j[keep]
    order = np.lexsort((j, i))
    return i[order].astype(int), j[order].astype(int)


def _try_projection(
    pts: FloatArray, closed: bool, direction: tuple[float, float, float], offset: FloatArray
) -> Projection | str:
    """The projection along ``direction``, or a string saying why it is degenerate."""
    frame = _frame(direction)
    q = pts @ frame.T  # columns: e1, e2, depth
    scale = max(1.0, float(np.max(np.abs(pts))))
    tol = _REL_TOL * scale
    touch = max(TOUCH_MM, 1e-12 * scale)
    end = np.roll(np.arange(len(pts)), -1) if closed else np.arange(1, len(pts))
    start = np.arange(len(end))
    a2, b2 = q[start, :2], q[end, :2]
    a3, b3 = pts[start], pts[end]
    d2 = b2 - a2
    m = len(start)
    length = np.hypot(d2[:, 0], d2[:, 1])
    if np.any(length < tol):
        return "a segment is seen end-on"

    touching: list[tuple[tuple[float, float, float], float]] = []

    def touched(i: int, j: int) -> bool:
        gap, mid = _segment_distance(a3[i], b3[i], a3[j], b3[j])
        if gap < touch:
            mid = mid + offset
            touching.append(((float(mid[0]), float(mid[1]), float(mid[2])), gap))
            return True
        return False

    # neighbours folding back onto each other
    k = np.arange(m - 1) if not closed else np.arange(m)
    nxt = (k + 1) % m
    fold = (_point_segment(a2[k], a2[nxt], b2[nxt]) < tol) | (
        _point_segment(b2[nxt], a2[k], b2[k]) < tol
    )
    degenerate = ""
    for i in np.nonzero(fold)[0]:
        if not touched(int(k[i]), int(nxt[i])):
            degenerate = "two consecutive segments overlap in the projection"

    lo = np.minimum(a2, b2) - tol
    hi = np.maximum(a2, b2) + tol
    ci, cj = _candidates(lo, hi, closed)
    p1, q1, p2, q2 = a2[ci], b2[ci], a2[cj], b2[cj]
    near = np.minimum.reduce(
        [
            _point_segment(p2, p1, q1),
            _point_segment(q2, p1, q1),
            _point_segment(p1, p2, q2),
            _point_segment(q1, p2, q2),
        ]
    )
    for i, j in zip(ci[near < tol], cj[near < tol], strict=True):
        if not touched(int(i), int(j)):
            degenerate = "a crossing is at a vertex or two segments overlap"
    if degenerate and not touching:
        return degenerate
    r1, r2 = q1 - p1, q2 - p2
    o1, o2 = _cross2(r1, p2 - p1), _cross2(r1, q2 - p1)
    o3, o4 = _cross2(r2, p1 - p2), _cross2(r2, q1 - p2)
    len1, len2 = length[ci], length[cj]
    on_line = np.minimum(np.minimum(abs(o1), abs(o2)) / len1, np.minimum(abs(o3), abs(o4)) / len2)
    hit = (near >= tol) & (on_line >= tol) & (o1 * o2 < 0) & (o3 * o4 < 0)
    ci, cj, r1, r2 = ci[hit], cj[hit], r1[hit], r2[hit]
    w = p2[hit] - p1[hit]
    denom = _cross2(r1, r2)
    t = _cross2(w, r2) / denom
    u = _cross2(w, r1) / denom
    x1 = a3[ci] + t[:, None] * (b3[ci] - a3[ci])
    x2 = a3[cj] + u[:, None] * (b3[cj] - a3[cj])
    gap = (x1 - x2) @ frame[2]

    mids = (x1 + x2) / 2 + offset
    for h in np.nonzero(np.abs(gap) < touch)[0]:
        touching.append(
            ((float(mids[h, 0]), float(mids[h, 1]), float(mids[h, 2])), float(abs(gap[h])))
        )

    # two crossings at one place along a segment: their order is undecided
    seg = np.concatenate([ci, cj])
    par = np.concatenate([t, u])
    order = np.lexsort((par, seg))
    seg, par = seg[order], par[order]
    same = (seg[1:] == seg[:-1]) & ((par[1:] - par[:-1]) * length[seg[1:]] < tol)
    if np.any(same) and not touching:
        return "two crossings at the same place of a segment"

    crossings: list[tuple[tuple[int, float], tuple[int, float], int, float, FloatArray]] = []
    for n in range(len(ci)):
        g = float(gap[n])
        one, two = (int(ci[n]), float(t[n])), (int(cj[n]), float(u[n]))
        over, under, d_over, d_under = (
            (one, two, r1[n], r2[n]) if g > 0 else (two, one, r2[n], r1[n])
        )
        sign = 1 if _cross2(d_over, d_under) > 0 else -1
        crossings.append((over, under, sign, abs(g), mids[n]))
    return _assemble(crossings, tuple(touching), closed, m, direction)


def _assemble(
    raw: list[tuple[tuple[int, float], tuple[int, float], int, float, FloatArray]],
    touching: tuple[tuple[tuple[float, float, float], float], ...],
    closed: bool,
    segments: int,
    direction: tuple[float, float, float],
) -> Projection:
    walk = sorted(
        [(raw[n][0], n, True) for n in range(len(raw))]
        + [(raw[n][1], n, False) for n in range(len(raw))]
    )
    label: dict[int, int] = {}
    for _, n, _ in walk:
        label.setdefault(n, len(label) + 1)
    crossings = sorted(
        (
            Crossing(
                label=label[n],
                over=over,
                under=under,
                sign=sign,
                gap_mm=gap,
                point=(float(mid[0]), float(mid[1]), float(mid[2])),
            )
            for n, (over, under, sign, gap, mid) in enumerate(raw)
        ),
        key=lambda c: c.label,
    )
    return Projection(
        direction=direction,
        closed=closed,
        segments=segments,
        crossings=tuple(crossings),
        passages=tuple((label[n], over) for _, n, over in walk),
        touching=touching,
    )


def project_curve(points: ArrayLike, closed: bool) -> Projection:
    """The crossings of the curve seen along the first generic view direction in
    :data:`TILTS` (each within one degree of straight down).

    A direction is rejected, and the next one tried, when a crossing falls at
    or extremely near a vertex, two segments overlap, two crossings share a
    place on a segment, or a segment is seen end-on. Strands that touch in 3D
    (closer than :data:`TOUCH_MM`) are recorded in ``touching`` whatever the
    direction. A ``ValueError`` is raised only when every direction fails.

    >>> square = [[0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 0]]
    >>> project_curve(square, closed=True).crossings
    ()
    """
    pts = _clean(points, closed)
    offset = pts.mean(axis=0)  # work near the origin, report in the curve's coordinates
    pts = pts - offset
    reasons = []
    for direction in TILTS:
        result = _try_projection(pts, closed, direction, offset)
        if isinstance(result, Projection):
            return result
        reasons.append(result)
    raise KnotInputError(
        f"no generic projection among {len(TILTS)} view directions ({reasons[0]}); "
        "the curve may overlap itself"
    )


def curve_code(points: ArrayLike, closed: bool) -> Code | None:
    """The signed Gauss code of the curve's projection, from its first point.

    Labels are 1..k in order of first appearance; ``handedness`` holds each
    crossing's sign (+1 when, looking along the over-strand, the under-strand
    passes from right to left). ``None`` when the projection has no crossings.
    Raises :class:`StrandsTouch` when two strands touch at a crossing.

    >>> print(curve_code([[0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 0]], closed=True))
    None
    """
    proj = project_curve(points, closed)
    _raise_touching(proj)
    return proj.code()


def curve_pd(points: ArrayLike) -> PD:
    """The PD code (KnotTheory convention) of the open string closed over the top.

    ``knotloom.knots.notation.from_pd`` reads it back to
    ``curve_code(close_over_the_top(points), closed=True)`` and
    ``spherogram.Link`` accepts it; the unknot's PD code may be empty.
    """
    proj = project_curve(close_over_the_top(points), closed=True)
    _raise_touching(proj)
    return proj.pd()


def _raise_touching(proj: Projection) -> None:
    if proj.touching:
        point, gap = min(proj.touching, key=lambda item: item[1])
        raise StrandsTouch(point, gap)
