"""Plane and space geometry of polylines: the one place for its primitives.

The planner (layout, shape, fixtures, motion) and the simulator measure with
these. :mod:`knotloom.verify` keeps its own, written differently on purpose:
an independent check must not share code with what it checks.
"""

from __future__ import annotations

import numpy as np

__all__ = ["min_clearance", "point_segment_distances"]


def min_clearance(
    points: np.ndarray, crossings: set[tuple[float, float]], along_mm: float = 0.0
) -> float:
    """Least distance between non-adjacent segments of a polyline that do not
    cross each other at one of ``crossings``.

    Segments less than ``along_mm`` apart along the string count as adjacent
    (an arc round a rod is many short segments of one piece of string).
    """
    a, b = points[:-1], points[1:]
    m = len(a)
    run = np.concatenate([[0.0], np.cumsum(np.linalg.norm(b - a, axis=1))])
    best = np.inf
    for i in range(m - 2):
        j = np.arange(i + 2, m)
        j = j[run[j] - run[i + 1] >= along_mm]
        d = _segment_distances(a[i], b[i], a[j], b[j])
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
    return best


def _meeting_point(p: np.ndarray, q: np.ndarray, r: np.ndarray, s: np.ndarray) -> tuple | None:
    d1, d2 = q - p, s - r
    den = d1[0] * d2[1] - d1[1] * d2[0]
    if abs(den) < 1e-12:
        return None
    t = ((r[0] - p[0]) * d2[1] - (r[1] - p[1]) * d2[0]) / den
    x = p + t * d1
    return (float(round(x[0], 6)), float(round(x[1], 6)))


def point_segment_distances(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances from points x to segments ab, broadcast over leading axes (any dimension).

    >>> float(point_segment_distances(np.array([1.0, 1.0]), np.zeros(2), np.array([2.0, 0.0])))
    1.0
    """
    ab = b - a
    t = np.clip(np.sum((x - a) * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-300), 0, 1)
    return np.linalg.norm(x - (a + t[..., None] * ab), axis=-1)


def _segment_distances(p: np.ndarray, q: np.ndarray, r: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Distances from segment pq to each segment r[i]s[i] (2D)."""
    point_segment = point_segment_distances

    def orient(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
        return np.sign(
            (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1])
            - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])
        )

    pp, qq = np.broadcast_to(p, r.shape), np.broadcast_to(q, r.shape)
    d = np.minimum.reduce(
        [
            point_segment(pp, r, s),
            point_segment(qq, r, s),
            point_segment(r, pp, qq),
            point_segment(s, pp, qq),
        ]
    )
    proper = (orient(pp, qq, r) * orient(pp, qq, s) < 0) & (orient(r, s, pp) * orient(r, s, qq) < 0)
    return np.where(proper, 0.0, d)
