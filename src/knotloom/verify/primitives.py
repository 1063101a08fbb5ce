"""The verifier's own geometry, independent of :mod:`knotloom.geometry` on purpose.

An independent check must not share code with the planner it checks, so these
primitives are written here a second time, scalar and direct, for the
projection and the closure.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

__all__ = ["FloatArray"]

FloatArray = NDArray[np.float64]


def _segments_apart(a: FloatArray, b: FloatArray, c: FloatArray, d: FloatArray) -> float:
    """The distance between plane segments ab and cd."""
    o1, o2 = _cross2(b - a, c - a), _cross2(b - a, d - a)
    o3, o4 = _cross2(d - c, a - c), _cross2(d - c, b - c)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return 0.0
    p = np.array([a, b, c, d])
    s = np.array([c, c, a, a])
    e = np.array([d, d, b, b])
    return float(_point_segment(p, s, e).min())


# ---------------------------------------------------------------------------
# Projection


def _frame(direction: Sequence[float]) -> FloatArray:
    """Rows e1, e2, v: orthonormal, right-handed (e1 x e2 = v), e1 close to x."""
    v = np.asarray(direction, dtype=np.float64)
    v = v / np.linalg.norm(v)
    e1 = np.array([1.0, 0.0, 0.0]) - v[0] * v
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(v, e1)
    return np.vstack([e1, e2, v])


def _cross2(a: FloatArray, b: FloatArray) -> FloatArray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _point_segment(p: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """Distances from points p to segments ab (row-wise, any dimension)."""
    d = b - a
    dd = np.einsum("ij,ij->i", d, d)
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * d), axis=1)


def _segment_distance(
    p1: FloatArray, q1: FloatArray, p2: FloatArray, q2: FloatArray
) -> tuple[float, FloatArray]:
    """The distance between 3D segments p1q1 and p2q2, and the midpoint of the
    closest pair of points."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = d1 @ d1, d2 @ d2, d2 @ r
    c, b = d1 @ r, d1 @ d2
    denom = a * e - b * b
    s = float(np.clip((b * f - c * e) / denom, 0.0, 1.0)) if denom > 1e-12 * a * e else 0.0
    t = (b * s + f) / e if e > 0 else 0.0
    if t < 0.0:
        t, s = 0.0, float(np.clip(-c / a, 0.0, 1.0)) if a > 0 else 0.0
    elif t > 1.0:
        t, s = 1.0, float(np.clip((b - c) / a, 0.0, 1.0)) if a > 0 else 0.0
    x1, x2 = p1 + s * d1, p2 + t * d2
    return float(np.linalg.norm(x1 - x2)), (x1 + x2) / 2
