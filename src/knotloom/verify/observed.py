"""An observed curve, read at the scale of the string before its crossings are.

A curve measured by a camera can hold 10^5 points, each off by some noise. A
string of diameter d cannot bend or cross itself on a scale much below d, but
the noise's zigzags can: read as they are, 0.02 mm of noise on a 4 mm cord
makes tens of thousands of crossings that are not there. So an observed curve
is first walked from S1, taking the next point once it is d / 2 from the last
one taken (which the noise cannot fool: it moves a point by far less than
d / 2), and each point taken is replaced by the mean of the raw points nearest
to it along the curve, a moving average over about d / 2. The ends stay where
they were measured: the string's fixed end and tip. A curve whose points are
on average d / 2 apart or more (a plan's own string) is read as given.

>>> import numpy as np
>>> t = np.linspace(0, 1, 20_001)
>>> line = np.c_[100 * t, np.zeros_like(t), 0.01 * np.sin(9_000 * t)]
>>> seen = observe(line, diameter=4.0)
>>> len(seen.points), seen.note
(51, 'resampled 20,001 points to 51 at 2 mm, each the mean of the points about it')
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from knotloom.errors import KnotInputError
from knotloom.verify.curves import clean_curve
from knotloom.verify.primitives import FloatArray

__all__ = ["Observed", "observe"]


@dataclass(frozen=True)
class Observed:
    """The curve whose crossings are read, and what was done to get it from the
    points measured (``""`` when they are read as given)."""

    points: FloatArray
    note: str


def observe(points: ArrayLike, diameter: float) -> Observed:
    """The open curve ``points`` (S1 first, mm) at the scale of a string of this
    diameter: resampled at ``diameter / 2`` when it is denser than that."""
    if not np.isfinite(diameter) or diameter <= 0:
        raise KnotInputError(f"the string's diameter must be a positive number, not {diameter}")
    pts = clean_curve(points)
    spacing = diameter / 2
    length = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
    if length >= spacing * (len(pts) - 1):
        return Observed(pts, "")
    picked = _walk(pts, spacing)
    # each raw point belongs to the nearest point taken before or after it, by index
    bounds = np.r_[0, (picked[:-1] + picked[1:] + 1) // 2, len(pts)]
    sums = np.vstack([np.zeros(3), np.cumsum(pts, axis=0)])
    counts = np.diff(bounds)[:, None]
    means = (sums[bounds[1:]] - sums[bounds[:-1]]) / counts
    means[0], means[-1] = pts[0], pts[-1]  # the ends are where they were measured
    out = clean_curve(means)
    note = (
        f"resampled {len(pts):,} points to {len(out):,} at {spacing:g} mm, "
        "each the mean of the points about it"
    )
    return Observed(out, note)


def _walk(pts: FloatArray, spacing: float) -> np.ndarray:
    """Indices of the points taken walking from the first: each the first point at
    least ``spacing`` from the one taken before; the last point is always taken."""
    xs, ys, zs = (pts[:, c].tolist() for c in range(3))
    far = spacing * spacing
    taken = [0]
    x0, y0, z0 = xs[0], ys[0], zs[0]
    for i in range(1, len(xs)):
        dx, dy, dz = xs[i] - x0, ys[i] - y0, zs[i] - z0
        if dx * dx + dy * dy + dz * dz >= far:
            taken.append(i)
            x0, y0, z0 = xs[i], ys[i], zs[i]
    last = len(xs) - 1
    if taken[-1] != last:
        if len(taken) > 1 and _gap(pts, taken[-1], last) < spacing / 2:
            taken[-1] = last  # too close to the tip: the tip replaces it
        else:
            taken.append(last)
    return np.asarray(taken)


def _gap(pts: FloatArray, i: int, j: int) -> float:
    return float(np.linalg.norm(pts[i] - pts[j]))
