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
>>> from knotloom.sim.run import _Planned
>>> c = _Planned(1, 0.0, 0.0, True, 12.0, (0.0, 0.0))
>>> w = PassWatch([c], diameter_mm=4.0)
>>> warp = [[-20.0, 0, 12], [20.0, 0, 12]]
>>> for y in (-10.0, -3.0, 3.0):  # the weft comes up from below, under the warp
...     w.observe(np.array(warp + [[0.0, -40, 2], [0.0, y, 2]]))
>>> w.at_pass
{1: 10.0}
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from knotloom.sim.run import _Planned

__all__ = ["PassWatch"]


class PassWatch:
    """Watches the tip (the string's last point) and records, for each planned
    crossing, the separation when the tip first passes it."""

    def __init__(self, planned: Sequence[_Planned], diameter_mm: float) -> None:
        self.planned = list(planned)
        self.diameter = diameter_mm
        self.at_pass: dict[int | str, float] = {}
        self._last: np.ndarray | None = None  # where the tip was at the last move seen

    def observe(self, points_mm: np.ndarray) -> None:
        """Look at the string now (points in mm, the tip last)."""
        from knotloom.sim.run import vertical_gaps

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
                self.at_pass[c.label] = g[4] if c.over_first else -g[4]
