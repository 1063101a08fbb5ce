"""The bodkin: the straight tool an arm pushes through the shed from behind.

An arm that holds the tip from above cannot pass it under a strand held up
across the weft line: the strand and the table close a tunnel round the
line, and the arm, a path from the tip up to its base, would have to cross
the strand (the fingers did, 3 to 6 mm deep, before the arm check). The
tunnel is open only along the line. So the tip is threaded through the eye
at a bodkin's point, :data:`LEAD_VERTICES` of cord beyond it, and the arm
holds the bodkin :data:`CLEAR_MM` behind the line's first crossing and
pushes it along the line until the point is past the last: the bodkin is
as long as that push needs, and the line's extension behind the knot is its
run-up. The one re-grasp of the weaving sequence (Lemma 3) takes the cord's
end where it comes out beyond the last crossing; the eye lets it go, and
the bodkin is drawn back out of the shed the way it came.

A bodkin pass is built for a first weft pass that is straight and level (a
polyline pass bends round rods, which a rigid tool cannot follow).

>>> b = Bodkin(eye=40, axis=(0.0, 1.0, 0.0), first=(90.0, 60.0, 14.0), end=(90.0, 120.0, 14.0))
>>> p = b.push((90.0, 35.0, 14.0), spacing_mm=9.0)
>>> [round(v, 1) for v in p.grip_start], [round(v, 1) for v in p.grip_end]
([90.0, -47.0, 14.0], [90.0, 20.0, 14.0])
>>> round(p.reach_mm, 1), round(p.length_mm, 1)
(82.0, 92.0)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["CLEAR_MM", "LEAD_VERTICES", "RADIUS_MM", "STUB_MM", "Bodkin", "Push"]

Point = tuple[float, float, float]

RADIUS_MM = 1.0  # a 2 mm steel bodkin: it and the cord it draws fit the shed's tunnel together
LEAD_VERTICES = 2  # the cord's end beyond the eye (18 mm at 9 mm spacing): where a hand takes it
CLEAR_MM = 40.0  # the holding hand stops this far behind the line's first crossing
STUB_MM = 10.0  # the bodkin behind the fingers


@dataclass(frozen=True)
class Push:
    """One push of the bodkin: the grip (the tool point of the hand holding
    it) from ``grip_start`` to ``grip_end`` (mm), the point ``reach_mm``
    ahead of the grip, the bodkin ``length_mm`` long in all."""

    grip_start: Point
    grip_end: Point
    reach_mm: float
    length_mm: float


@dataclass(frozen=True)
class Bodkin:
    """The bodkin pass of a tying scene: the string's vertex ``eye`` is
    threaded at the point, which travels along the unit, level ``axis``; the
    line's first crossing is at ``first`` and the cord's end must come out at
    ``end`` (the first weft pass's end)."""

    eye: int
    axis: Point
    first: Point
    end: Point

    def push(self, point: Point, spacing_mm: float) -> Push:
        """The push that takes the point from ``point`` (where it starts, on
        the line behind its first crossing) to :data:`LEAD_VERTICES` of cord
        short of ``end``, the hand stopping :data:`CLEAR_MM` behind the first
        crossing."""
        u = np.asarray(self.axis, dtype=float)
        p0 = np.asarray(point, dtype=float)
        tip_end = np.asarray(self.end, dtype=float) - LEAD_VERTICES * spacing_mm * u
        grip_end = np.asarray(self.first, dtype=float) - CLEAR_MM * u
        grip_end[2] = p0[2]
        reach = float((tip_end - grip_end) @ u)
        grip_start = p0 - reach * u
        return Push(_p(grip_start), _p(grip_end), reach, reach + STUB_MM)


def _p(v: np.ndarray) -> Point:
    return (float(v[0]), float(v[1]), float(v[2]))
