"""Plane and space geometry of polylines: the one place for its primitives.

The planner (layout, shape, fixtures, motion, untangling) and the simulator
measure with these. :mod:`knotloom.verify` keeps its own, written differently
on purpose: an independent check must not share code with what it checks, so
nothing in ``knotloom.verify`` imports this module.

A polyline is an ``(n, d)`` array of points (``d`` is 2 or 3, in mm). A
*parameter* ``u`` along it counts segments: ``u = i + t`` is the point a
fraction ``t`` along segment ``i`` (from point ``i`` to point ``i + 1``). An
*arc length* ``s`` is the distance along the polyline from its first point.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "arc_lengths",
    "chord_resample",
    "densify",
    "direction_at_parameter",
    "min_clearance",
    "nearest_arc",
    "nearest_on_polyline",
    "point_along",
    "point_at_arc",
    "point_at_parameter",
    "point_segment_distances",
    "segment_distances",
    "segment_distances_2d",
    "staple_legs",
]

Array = NDArray[np.float64]

# ---------------------------------------------------------------------------
# Along a polyline


def arc_lengths(points: ArrayLike) -> Array:
    """The arc length at each point: ``s[0] = 0``, ``s[i] = s[i-1] + |p[i] - p[i-1]|``.

    >>> arc_lengths(np.array([[0.0, 0], [3, 4], [3, 5]])).tolist()
    [0.0, 5.0, 6.0]
    """
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])


def point_at_arc(points: Array, arcs: Array, s: float | Sequence[float] | Array) -> Array:
    """The point at arc length ``s`` (a number, shape ``(d,)``, or an array of
    them, shape ``s.shape + (d,)``), given ``arcs = arc_lengths(points)``:
    linear between the points, the end points beyond the ends.

    >>> pts = np.array([[0.0, 0], [10, 0], [10, 10]])
    >>> point_at_arc(pts, arc_lengths(pts), 15.0).tolist()
    [10.0, 5.0]
    >>> point_at_arc(pts, arc_lengths(pts), [-1.0, 4.0, 99.0]).tolist()
    [[0.0, 0.0], [4.0, 0.0], [10.0, 10.0]]
    """
    at = np.asarray(s, dtype=float)
    return np.stack([np.interp(at, arcs, points[:, k]) for k in range(points.shape[1])], axis=-1)


def point_along(points: Array, distance: float) -> tuple[Array, int]:
    """The point ``distance`` along the polyline from its first point (its last
    point, when the polyline is shorter), and the index of the first point after
    it: the end of the first segment whose far end is at least ``distance`` along.

    >>> p, k = point_along(np.array([[0.0, 0], [10, 0], [10, 10]]), 12.0)
    >>> p.tolist(), k
    ([10.0, 2.0], 2)
    >>> point_along(np.array([[0.0, 0], [10, 0]]), 99.0)[1]
    1
    """
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    ends = np.cumsum(steps)  # the arc length at the far end of each segment
    k = int(np.searchsorted(ends, distance, side="left"))
    if k == len(steps):
        return points[-1].copy(), len(points) - 1
    run = float(ends[k - 1]) if k else 0.0
    step = float(steps[k])
    if step == 0.0:
        return points[k].copy(), k + 1
    return points[k] + (distance - run) / step * (points[k + 1] - points[k]), k + 1


def _segment_of(points: Array, u: ArrayLike) -> tuple[NDArray[np.intp], Array]:
    """The segment each parameter ``u`` lies on (the last one for ``u = n - 1``)
    and the fraction along it."""
    uu = np.asarray(u, dtype=float)
    i = np.clip(np.floor(uu).astype(np.intp), 0, len(points) - 2)
    return i, uu - i


def point_at_parameter(points: Array, u: ArrayLike) -> Array:
    """The point at parameter ``u = i + t``: ``p[i] + t (p[i+1] - p[i])``
    (for ``u`` a number or an array, as :func:`point_at_arc`).

    >>> point_at_parameter(np.array([[0.0, 0], [10, 0], [10, 10]]), 1.25).tolist()
    [10.0, 2.5]
    """
    i, t = _segment_of(points, u)
    return points[i] + t[..., None] * (points[i + 1] - points[i])


def direction_at_parameter(points: Array, u: ArrayLike) -> Array:
    """The unit direction of the segment at parameter ``u`` (zero for a segment
    of zero length).

    >>> direction_at_parameter(np.array([[0.0, 0], [10, 0], [10, 10]]), 1.5).tolist()
    [0.0, 1.0]
    """
    i, _ = _segment_of(points, u)
    d = points[i + 1] - points[i]
    return d / np.maximum(np.linalg.norm(d, axis=-1, keepdims=True), 1e-12)


def nearest_on_polyline(points: Array, p: Array) -> tuple[int, float]:
    """The segment ``i`` of the polyline nearest the point ``p`` and the fraction
    ``t`` along it of the nearest point (the first such segment on a tie).

    >>> nearest_on_polyline(np.array([[0.0, 0], [10, 0], [10, 10]]), np.array([12.0, 4.0]))
    (1, 0.4)
    """
    a, d = points[:-1], np.diff(points, axis=0)
    rel = p - a
    t = np.clip(
        np.einsum("ij,ij->i", rel, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0, 1
    )
    i = int(np.argmin(np.linalg.norm(rel - t[:, None] * d, axis=1)))
    return i, float(t[i])


def nearest_arc(points: Array, arcs: Array, p: Array) -> float:
    """The arc length of the point of the polyline nearest ``p``, given
    ``arcs = arc_lengths(points)``.

    >>> pts = np.array([[0.0, 0], [10, 0], [10, 10]])
    >>> nearest_arc(pts, arc_lengths(pts), np.array([12.0, 4.0]))
    14.0
    """
    i, t = nearest_on_polyline(points, p)
    return float(arcs[i] + t * (arcs[i + 1] - arcs[i]))


# ---------------------------------------------------------------------------
# Resampling


def densify(points: Array, step: float) -> Array:
    """The polyline with every segment cut into the fewest equal pieces no longer
    than ``step``: all its points kept, in order, none more than ``step`` apart.

    >>> densify(np.array([[0.0, 0], [3, 0], [3, 1]]), 1.0)[:, 0].tolist()
    [0.0, 1.0, 2.0, 3.0, 3.0]
    """
    a, b = points[:-1], points[1:]
    seg = b - a
    pieces = np.maximum(1, np.ceil(np.linalg.norm(seg, axis=1) / step).astype(np.intp))
    owner = np.repeat(np.arange(len(seg)), pieces)
    k = np.arange(int(pieces.sum())) - np.repeat(np.cumsum(pieces) - pieces, pieces) + 1
    t = k * (1.0 / pieces[owner])  # as np.linspace(0, 1, n + 1)[1:] computes it
    t[k == pieces[owner]] = 1.0
    return np.vstack([points[:1], a[owner] + t[:, None] * seg[owner]])


def chord_resample(poly: ArrayLike, spacing: float, count: int | None = None) -> Array:
    """``count`` points along ``poly`` from its first point, each exactly
    ``spacing`` from the one before (continuing straight past the end), or
    without ``count`` as many as the polyline holds.

    Equal chords, not equal arcs: arcs cut corners short, and the simulated
    rod's inextensible edges would snap open at the start.

    >>> chord_resample(np.array([[0.0, 0, 0], [10, 0, 0]]), 4.0, 4)[:, 0].tolist()
    [0.0, 4.0, 8.0, 12.0]
    >>> len(chord_resample(np.array([[0.0, 0, 0], [10, 0, 0]]), 4.0))
    3
    """
    poly = np.asarray(poly, dtype=float)
    out = [poly[0]]
    seg = 0
    while count is None or len(out) < count:
        p = out[-1]
        found = None
        while seg < len(poly) - 1:
            a, d = poly[seg], poly[seg + 1] - poly[seg]
            f = a - p
            qa, qb, qc = d @ d, 2 * f @ d, f @ f - spacing**2
            disc = qb * qb - 4 * qa * qc
            if qa > 1e-18 and disc >= 0:
                t = (-qb + math.sqrt(disc)) / (2 * qa)
                if 0 <= t <= 1:
                    found = a + t * d
                    break
            seg += 1
        if found is None:
            if count is None:
                break
            d = poly[-1] - poly[-2]
            found = p + spacing * d / np.linalg.norm(d)
        out.append(found)
    return np.array(out)


# ---------------------------------------------------------------------------
# Distances


def point_segment_distances(x: Array, a: Array, b: Array) -> Array:
    """Distances from points x to segments ab, broadcast over leading axes (any
    dimension): ``min over 0 <= t <= 1 of |x - (a + t (b - a))|``.

    >>> float(point_segment_distances(np.array([1.0, 1.0]), np.zeros(2), np.array([2.0, 0.0])))
    1.0
    """
    ab = b - a
    t = np.clip(np.sum((x - a) * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-300), 0, 1)
    dist: Array = np.linalg.norm(x - (a + t[..., None] * ab), axis=-1)
    return dist


def segment_distances(p0: Array, p1: Array, q0: Array, q1: Array) -> Array:
    """Least distances between segments p0p1 and q0q1 (any dimension, broadcast
    over leading axes; one pair gives a 0-d array):
    ``min over 0 <= s, t <= 1 of |p0 + s (p1 - p0) - q0 - t (q1 - q0)|``.

    By the closest parameters (Ericson, Real-Time Collision Detection 5.1.9),
    which give a pair of points, one on each segment; where they are
    ill-conditioned (nearly parallel segments, or a segment of zero length) the
    least of that distance and the four from an end to the other segment. To
    rounding, but for segments within 1e-7 radians of parallel: there it may be
    above the least distance by up to 1e-7 of their length.

    >>> a = np.array([[0.0, 0, 0]]); b = np.array([[1.0, 0, 0]])
    >>> segment_distances(a, b, np.array([[0.5, 1, 1]]), np.array([[0.5, -1, 1]])).tolist()
    [1.0]
    """
    d1, d2, w = p1 - p0, q1 - q0, p0 - q0
    a = np.einsum("...j,...j->...", d1, d1)
    e = np.einsum("...j,...j->...", d2, d2)
    b = np.einsum("...j,...j->...", d1, d2)
    c = np.einsum("...j,...j->...", d1, w)
    f = np.einsum("...j,...j->...", d2, w)
    den = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):  # points: the ends below
        s = np.where(den > 1e-12, np.clip((b * f - c * e) / np.where(den > 1e-12, den, 1), 0, 1), 0)
        t = (b * s + f) / e
        s = np.where(t < 0, np.clip(-c / a, 0, 1), np.where(t > 1, np.clip((b - c) / a, 0, 1), s))
        t = np.clip(t, 0, 1)
        dist: Array = np.linalg.norm(p0 + d1 * s[..., None] - q0 - d2 * t[..., None], axis=-1)
    # The closest parameters are ill-conditioned for nearly parallel segments, and
    # s = 0 above is a guess, right for parallel ones: where sin^2 of the angle
    # is at most 1e-14 (collinear ones in rounding) it stands, off by at most
    # 1e-7 of their length; on the rest, and on points, an end does better.
    hard = ((den > 1e-14 * a * e) & (den <= np.maximum(1e-6 * a * e, 1e-12))) | (a == 0) | (e == 0)
    if not hard.any():
        return dist
    shape = np.broadcast_shapes(p0.shape, p1.shape, q0.shape, q1.shape)
    rows = np.flatnonzero(np.broadcast_to(hard, shape[:-1]))
    h0, h1, k0, k1 = (
        np.broadcast_to(v, shape).reshape(-1, shape[-1])[rows] for v in (p0, p1, q0, q1)
    )
    # each end against the other segment, in one call
    ends = point_segment_distances(
        np.stack([h0, h1, k0, k1]), np.stack([k0, k0, h0, h0]), np.stack([k1, k1, h1, h1])
    ).min(axis=0)
    out = np.array(dist, dtype=float).reshape(-1)
    out[rows] = np.fmin(out[rows], ends)  # NaN, not a distance, where a segment is a point
    return out.reshape(shape[:-1])


def segment_distances_2d(p: Array, q: Array, r: Array, s: Array) -> Array:
    """Distances in the plane from segment pq to each segment r[i]s[i]: the least
    of the four end-to-segment distances, and exactly 0 where the two cross
    properly (each one's ends strictly on either side of the other's line).

    Exact zeros are what :func:`min_clearance` and the layout check test for;
    :func:`segment_distances` is the one for space.

    >>> segment_distances_2d(np.zeros(2), np.array([2.0, 2.0]),
    ...     np.array([[0.0, 2.0], [3.0, 2.0]]), np.array([[2.0, 0.0], [4.0, 2.0]])).tolist()
    [0.0, 1.0]
    """

    def orient(a: Array, b: Array, c: Array) -> Array:
        return np.sign(
            (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1])
            - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])
        )

    pp, qq = np.broadcast_to(p, r.shape), np.broadcast_to(q, r.shape)
    d = np.minimum.reduce(
        [
            point_segment_distances(pp, r, s),
            point_segment_distances(qq, r, s),
            point_segment_distances(r, pp, qq),
            point_segment_distances(s, pp, qq),
        ]
    )
    proper = (orient(pp, qq, r) * orient(pp, qq, s) < 0) & (orient(r, s, pp) * orient(r, s, qq) < 0)
    out: Array = np.where(proper, 0.0, d)
    return out


__all__ = ["min_clearance", "point_segment_distances"]


def min_clearance(
    points: Array, crossings: set[tuple[float, float]], along_mm: float = 0.0
) -> float:
    """Least distance between non-adjacent segments of a plane polyline that do not
    cross each other at one of ``crossings`` (0 where two such segments touch).

    Segments less than ``along_mm`` apart along the string count as adjacent
    (an arc round a rod is many short segments of one piece of string).

    >>> square = np.array([[0.0, 0], [10, 0], [10, 10], [0, 10], [0, 3]])
    >>> min_clearance(square, set())
    3.0
    """
    a, b = points[:-1], points[1:]
    m = len(a)
    run = arc_lengths(points)
    best = np.inf
    for i in range(m - 2):
        j = np.arange(i + 2, m)
        j = j[run[j] - run[i + 1] >= along_mm]
        d = segment_distances_2d(a[i], b[i], a[j], b[j])
        touching = d < 1e-9
        if touching.any():
            for jj in j[touching]:
                shared = {tuple(a[i]), tuple(b[i])} & {tuple(a[jj]), tuple(b[jj])}
                meet = _meeting_point(a[i], b[i], a[jj], b[jj])
                if not shared and meet not in crossings:
                    return 0.0
            d = d[~touching]
        if d.size:
            best = min(best, float(d.min()))
    return float(best)


def _meeting_point(p: Array, q: Array, r: Array, s: Array) -> tuple[float, float] | None:
    """Where the lines through pq and rs meet (rounded to 1e-6 mm), or ``None``
    when they are parallel."""
    d1, d2 = q - p, s - r
    den = d1[0] * d2[1] - d1[1] * d2[0]
    if abs(den) < 1e-12:
        return None
    t = ((r[0] - p[0]) * d2[1] - (r[1] - p[1]) * d2[0]) / den
    x = p + t * d1
    return (float(round(x[0], 6)), float(round(x[1], 6)))


def staple_legs(
    x: float, y: float, radius: float, heading_deg: float, wire: float
) -> tuple[Array, Array]:
    """Where a hold-down's two legs stand (any length unit): either side of
    its centre ``(x, y)`` along ``heading_deg``, ``radius`` reaching to the
    legs' outsides, so each leg's axis is ``radius - wire / 2`` out.

    >>> [leg.round(3).tolist() for leg in staple_legs(0.0, 0.0, 3.8, 90.0, 1.5)]
    [[-0.0, -3.05], [0.0, 3.05]]
    """
    t = math.radians(heading_deg)
    off = (radius - wire / 2) * np.array([math.cos(t), math.sin(t)])
    centre = np.array([x, y], dtype=float)
    return centre - off, centre + off
