"""The shed as the tip passes: each planned crossing's vertical separation at
the moment the tip goes through it.

The plan holds each over-strand high where the weft passes under it; what
counts is the height there when the tip passes, not after the string has
settled. The tip *passes* a crossing the first time it is half a diameter
to four diameters beyond it along its travel (the strand it passes may have
slid that far) and within two diameters of it across; the
separation is then read from the string seen from above, at the crossing the
tip's last segments make there, as the final verdict reads it (over minus
under, negative when swapped).

>>> import numpy as np
>>> c = Planned(1, 0.0, 0.0, True, 12.0, (0.0, 0.0))
>>> w = PassWatch([c], diameter_mm=4.0)
>>> warp = [[-20.0, 0, 12], [20.0, 0, 12]]
>>> for y in (-10.0, -3.0, 3.0):  # the weft comes up from below, under the warp
...     w.observe(np.array(warp + [[0.0, -40, 2], [0.0, y, 2]]))
>>> w.at_pass
{1: 10.0}
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["PassWatch", "Planned", "vertical_gaps"]


def vertical_gaps(points: np.ndarray) -> list[tuple[float, float, float, float, float]]:
    """The crossings of the string seen from straight above: for each, its
    (x, y), the arc positions (in segments) of the earlier and the later
    strand along the string, and the height of the earlier strand above the
    later one.

    >>> z = vertical_gaps(np.array([[0.0, 0, 0], [10, 0, 0], [10, 10, 0], [5, 10, 0], [5, -5, 6]]))
    >>> [round(v, 2) for v in z[0]]
    [5.0, 0.0, 0.5, 3.67, -4.0]
    """
    x = np.asarray(points, dtype=float)
    i, j = np.triu_indices(len(x) - 1, k=2)
    a, b, c, e = x[i], x[i + 1], x[j], x[j + 1]
    d1, d2, w = (b - a)[:, :2], (e - c)[:, :2], (c - a)[:, :2]
    den = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    ok = np.abs(den) > 1e-12
    safe = np.where(ok, den, 1)
    s = (w[:, 0] * d2[:, 1] - w[:, 1] * d2[:, 0]) / safe
    t = (w[:, 0] * d1[:, 1] - w[:, 1] * d1[:, 0]) / safe
    hit = ok & (s >= 0) & (s < 1) & (t >= 0) & (t < 1)
    out = []
    for k in np.flatnonzero(hit):
        p = a[k] + s[k] * (b[k] - a[k])
        q = c[k] + t[k] * (e[k] - c[k])
        out.append(
            (float(p[0]), float(p[1]), float(i[k] + s[k]), float(j[k] + t[k]), float(p[2] - q[2]))
        )
    return out


@dataclass(frozen=True)
class Planned:
    """A planned crossing as the simulation judges it: where it lies, which
    strand is over, the planned gap, and both passages' places along the string."""

    label: int | str
    x: float
    y: float
    over_first: bool  # the earlier strand along the string is the over one
    gap_mm: float
    arcs_mm: tuple[float, float]

    def separation(self, gap: tuple[float, float, float, float, float]) -> float:
        """Over minus under at a crossing ``gap`` of :func:`vertical_gaps` found
        here (negative when the strands swapped)."""
        return gap[4] if self.over_first else -gap[4]


class PassWatch:
    """Watches the tip (the string's last point) and records, for each planned
    crossing, the separation when the tip first passes it."""

    def __init__(self, planned: Sequence[Planned], diameter_mm: float) -> None:
        self.planned = list(planned)
        self.diameter = diameter_mm
        self.at_pass: dict[int | str, float] = {}
        self._last: np.ndarray | None = None  # where the tip was at the last move seen

    def observe(self, points_mm: np.ndarray) -> None:
        """Look at the string now (points in mm, the tip last)."""
        tip = points_mm[-1, :2]
        if self._last is None:
            self._last = tip
            return
        travel = tip - self._last
        if np.linalg.norm(travel) < self.diameter / 4:
            return  # too little motion to tell its direction
        self._last = tip
        u = travel / np.linalg.norm(travel)
        due = []
        for c in self.planned:
            if c.label in self.at_pass:
                continue
            off = tip - (c.x, c.y)
            along, across = float(off @ u), abs(float(off[0] * u[1] - off[1] * u[0]))
            if self.diameter / 2 <= along <= 4 * self.diameter and across <= 2 * self.diameter:
                due.append(c)
        if not due:
            return
        # the crossings the tip's own last segments make (the warp may have slid a
        # little from where it was planned)
        found = [g for g in vertical_gaps(points_mm) if g[3] >= len(points_mm) - 4]
        for c in due:
            near = [g for g in found if np.hypot(g[0] - c.x, g[1] - c.y) <= 4 * self.diameter]
            if near:
                g = min(near, key=lambda g: np.hypot(g[0] - c.x, g[1] - c.y))
                self.at_pass[c.label] = c.separation(g)
