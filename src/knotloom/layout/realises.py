"""Whether a polyline draws a diagram: an independent check of any layout method."""

from __future__ import annotations

import numpy as np

from knotloom.geometry import segment_distances_2d
from knotloom.knots.diagram import Diagram

__all__ = ["drawing_realises"]


def drawing_realises(
    diagram: Diagram, points: np.ndarray, passage_index: tuple[int, ...], tol: float = 1e-9
) -> bool:
    """True when a polyline draws ``diagram``: no segment has zero length, the two
    passages of each crossing are one point, segments meet only there, and the
    four ends leave each crossing in the diagram's counter-clockwise order."""
    pts = np.asarray(points, dtype=float)
    if np.any(np.linalg.norm(np.diff(pts, axis=0), axis=1) < tol):
        return False
    code = diagram.code
    where: dict[int, list[int]] = {}
    for p, label in enumerate(code.labels):
        where.setdefault(label, []).append(p)
    allowed: set[tuple[int, int]] = set()
    for j, (p, q) in where.items():
        a, b = passage_index[p], passage_index[q]
        if np.linalg.norm(pts[a] - pts[b]) > tol:
            return False
        allowed |= {(min(s, t), max(s, t)) for s in (a - 1, a) for t in (b - 1, b)}
        if not _order_matches(diagram, j, pts, passage_index):
            return False
    a_, b_ = pts[:-1], pts[1:]
    for i in range(len(a_) - 2):
        k = np.arange(i + 2, len(a_))
        near = k[segment_distances_2d(a_[i], b_[i], a_[k], b_[k]) < tol]
        if any((i, int(kk)) not in allowed for kk in near):
            return False
    return True


def _order_matches(diagram: Diagram, j: int, pts: np.ndarray, index: tuple[int, ...]) -> bool:
    ends = diagram.rotation[j - 1]
    angle = {}
    for piece, side in ends:
        p = piece if side == 1 else piece - 1  # the passage this end belongs to
        x = index[p]
        d = pts[x - 1] - pts[x] if side == 1 else pts[x + 1] - pts[x]
        angle[(piece, side)] = np.arctan2(d[1], d[0])
    order = sorted(ends, key=lambda e: angle[e])
    k = order.index(ends[0])
    return tuple(order[k:] + order[:k]) == tuple(ends)
