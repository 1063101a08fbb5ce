"""The bodkin: the straight tool an arm pushes through the shed from behind.

An arm that holds the tip from above cannot pass it under a strand held up
across the weft line: the strand and the table close a tunnel round the
line, and the arm, a path from the tip up to its base, would have to cross
the strand (the simulated fingers did, 3 to 6 mm deep). The tunnel is open
only along the line. So the cord's end is threaded through the eye at a
bodkin's point, :data:`LEAD_MM` of it held on beyond the point in line (as a
lace's aglet is stiff), and the arm holds the bodkin :data:`CLEAR_MM` behind
the line's first crossing and pushes it along the line until the cord's end
is at the pass's end: the bodkin is as long as that push needs, and the
line's extension behind the knot is its run-up. The one re-grasp of the
weaving sequence (Lemma 3) takes the cord's end there, beyond the last
crossing; the eye lets it go, and the bodkin is drawn back out of the shed
the way it came.

A bodkin pass is made for a plan's first weft pass when it is straight and
level (a polyline pass bends round rods, which a rigid tool cannot follow):
:func:`bodkin`. Both ``knotloom simulate --robot`` and ``knotloom
trajectory`` make it.

>>> b = Bodkin(axis=(0.0, 1.0, 0.0), first=(90.0, 60.0, 14.0), end=(90.0, 120.0, 14.0),
...            mouth=(90.0, 46.0, 9.0))
>>> b.start(diameter_mm=4.0)
(90.0, 20.0, 14.0)
>>> p = b.push(b.start(4.0))
>>> p.grip_start, p.grip_end, p.reach_mm, p.length_mm
((90.0, -62.0, 14.0), (90.0, 20.0, 14.0), 82.0, 92.0)
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from knotloom.geometry import densify, point_segment_distances

__all__ = [
    "CLEAR_MM",
    "LEAD_MM",
    "RADIUS_MM",
    "STUB_MM",
    "TIPS_MM",
    "Bodkin",
    "Push",
    "across_yaw",
    "blocked_run_up",
    "bodkin",
    "holding_height",
    "no_bodkin",
]

Point = tuple[float, float, float]

RADIUS_MM = 1.0  # a 2 mm steel bodkin: it and the cord it draws fit the shed's tunnel together
LEAD_MM = 18.0  # the cord's end held on in line beyond the eye: where a hand takes it
CLEAR_MM = 40.0  # the holding hand stops this far behind the line's first crossing
STUB_MM = 10.0  # the bodkin behind the fingers
TIPS_MM = 2.0  # the bodkin held between the fingertips this far from their ends


def across_yaw(axis: Any, fingers_deg: float, base_yaw_deg: float) -> float:
    """The tool yaw (degrees) whose fingers close across ``axis`` seen from
    above, ``fingers_deg`` being their closing axis against the tool's x: of
    the two ways round (and their turns), the nearest the base's yaw.

    >>> across_yaw((0.0, 1.0, 0.0), 0.0, 170.0)  # fingers along x, the line along y
    180.0
    """
    heading = math.degrees(math.atan2(axis[1], axis[0]))
    yaw = heading + 90.0 - fingers_deg
    return min((yaw + k * 180.0 for k in range(-3, 4)), key=lambda y: abs(y - base_yaw_deg))


def holding_height(fingertips_mm: float) -> float:
    """How far above the bodkin's axis the tool holds it, the fingertips
    reaching ``fingertips_mm`` past the tool: :data:`TIPS_MM` from their ends
    (the fingers kept off the table and the strands on it)."""
    return max(0.0, fingertips_mm - TIPS_MM)


@dataclass(frozen=True)
class Push:
    """One push of the bodkin: its grip (where the hand holds it, on its
    axis) from ``grip_start`` to ``grip_end`` (mm), the point ``reach_mm``
    ahead of the grip, the bodkin ``length_mm`` long in all."""

    grip_start: Point
    grip_end: Point
    reach_mm: float
    length_mm: float


@dataclass(frozen=True)
class Bodkin:
    """The bodkin pass of a plan's first weft pass: the point travels along
    the unit, level ``axis``; the line's first crossing is at ``first``, the
    cord's end must come out at ``end`` (the pass's end), and the plan lets
    go of the tip at ``mouth``, before the first crossing."""

    axis: Point
    first: Point
    end: Point
    mouth: Point

    def start(self, diameter_mm: float, lead_mm: float = LEAD_MM) -> Point:
        """Where the point waits: on the line at its height, far enough behind
        the mouth that the cord's end held beyond it stops two diameters short."""
        u = np.asarray(self.axis, dtype=float)
        at = np.array([self.mouth[0], self.mouth[1], self.end[2]])
        return _p(at - (lead_mm + 2 * diameter_mm) * u)

    def push(self, point: Point, lead_mm: float = LEAD_MM) -> Push:
        """The push that takes the point from ``point`` (behind the line's first
        crossing) to ``lead_mm`` short of ``end``, the hand stopping
        :data:`CLEAR_MM` behind the first crossing."""
        u = np.asarray(self.axis, dtype=float)
        p0 = np.asarray(point, dtype=float)
        tip_end = np.asarray(self.end, dtype=float) - lead_mm * u
        grip_end = np.asarray(self.first, dtype=float) - CLEAR_MM * u
        grip_end[2] = p0[2]
        reach = float((tip_end - grip_end) @ u)
        return Push(_p(p0 - reach * u), _p(grip_end), reach, reach + STUB_MM)


def bodkin(plan: Mapping[str, Any]) -> Bodkin | None:
    """The bodkin pass of ``plan`` (a ``knotloom.plan/1`` object), or ``None``
    when :func:`no_bodkin` says why there is none."""
    return _made(plan)[0]


def no_bodkin(plan: Mapping[str, Any]) -> str:
    """Why ``plan``'s first pass has no bodkin pass (empty when it has one):
    it must be one straight, level translation along a weft line after a
    re-grasp, and its run-up clear: no stretch of the string laid before the
    mouth and no fixture within touch of the bodkin (or the cord's end held
    beyond its point) where it waits."""
    return _made(plan)[1]


def blocked_run_up(plan: Mapping[str, Any]) -> str:
    """What stands in the run-up of ``plan``'s first pass when that pass is
    otherwise one for a bodkin (empty when it is not, or nothing does): the
    one reason another layout of the same cut may mend."""
    b, _ = _made(plan, run_up=False)
    return "" if b is None else _run_up(plan, b)


def _made(plan: Mapping[str, Any], run_up: bool = True) -> tuple[Bodkin | None, str]:
    phases = list(plan["phases"])
    kinds = [p["kind"] for p in phases]
    if "weave" not in kinds or kinds.index("weave") == 0:
        return None, "the plan has no weft pass after a re-grasp"
    weave, before = phases[kinds.index("weave")], phases[kinds.index("weave") - 1]
    way = np.asarray(weave["waypoints"], dtype=float)
    line = next((w for w in plan["weft_lines"] if w.get("sequence") == weave.get("sequence")), None)
    if before["kind"] != "regrasp" or line is None:
        return None, "the first weft pass follows no re-grasp on a weft line"
    if len(way) != 2 or way[1][2] != way[0][2]:
        return None, "the first weft pass is no straight, level line (a rigid bodkin cannot bend)"
    d = way[1] - way[0]
    u = d / np.linalg.norm(d)
    b = Bodkin(_p(u), _p(line["start"]), _p(way[-1]), _p(before["waypoints"][0]))
    blocked = _run_up(plan, b) if run_up else ""
    return (None, blocked) if blocked else (b, "")


def _run_up(plan: Mapping[str, Any], b: Bodkin) -> str:
    """What stands where the bodkin waits: from its grip to the cord's end held
    beyond its point (the string laid before the mouth, a fixture), or ''."""
    diameter = float(plan["string"]["diameter"])
    u = np.asarray(b.axis, dtype=float)
    point = np.asarray(b.start(diameter))
    push = b.push(_p(point))
    a, e = np.asarray(push.grip_start) - STUB_MM * u, point + LEAD_MM * u
    path = np.asarray(plan["string"]["points"], dtype=float)
    mouth = int(np.argmin(np.linalg.norm(path - np.asarray(b.mouth), axis=1)))
    laid = densify(path[: mouth + 1], diameter / 2)
    near = diameter / 2 + RADIUS_MM + 1.0
    gaps = point_segment_distances(laid, a, e)
    if len(gaps) and gaps.min() < near:
        at = laid[int(np.argmin(gaps))]
        return (
            f"the string laid before the mouth lies {gaps.min():.1f} mm from the bodkin's "
            f"run-up at ({at[0]:.0f}, {at[1]:.0f}, {at[2]:.0f}) mm"
        )
    for f in plan["fixtures"]:
        c = np.array([f["x"], f["y"], 0.0])
        flat = float(point_segment_distances(c, a * [1, 1, 0], e * [1, 1, 0]))
        if flat < float(f["radius"]) + RADIUS_MM and float(f["height"]) > a[2] - RADIUS_MM:
            return f"a {f['kind']} at ({f['x']:.0f}, {f['y']:.0f}) mm stands in the bodkin's run-up"
    return ""


def _p(v: Any) -> Point:
    return (float(v[0]), float(v[1]), float(v[2]))
