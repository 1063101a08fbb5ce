"""The tip's lead-out: string left past the last crossing, straight on.

A hand draws the string taut through the shed, and a cord in tension is
longer than at rest: let go, it springs back, and the tip with it. A grid
layout ends the tip one pitch past its last crossing, so a spring-back of
more than a pitch pulls the tip back through that crossing and undoes the
weaving sequence. The lead-out is ``share`` of the string's length (never
less than the layout gives), straight on along the tip's last segment, as
far as that stays a pitch (or the lead-out's own length, if shorter) clear
of the rest of the string. (In MuJoCo a panda-pair's pass left 6_3's 1.85 m
string 3.6% long, and it drew the tip back 66 mm once let go.)

Plans lead out by default (``knotloom plan --lead-out SHARE``; 0 keeps the
grid's pitch). Over the 35 knots up to 8 crossings, with the bodkin and the
lifted pull, a panda-pair tied 32 of 35 with a lead-out of 6% against 27
without (6_3, 7_3, 7_4, 7_6 and 8_15 more), and the mocap hands 33 against
32 (7_3); they untangled 33 and 34, against 34 and 34 (until placement
stood the puller beside 8_19's longer pull; both untangle 35 now). Measured
first, before the bodkin, it had cost
the pair 7 ties (the farther end left the arm behind its target, or the
longer tail passed the rope through itself while threading).

>>> from knotloom.knots import read_knot, weave
>>> from knotloom.layout.methods import lay_out
>>> lay = lay_out(weave(read_knot("6_3")))
>>> round(lay.length_mm), round(lay.lead_out_mm), round(lead_out(lay).lead_out_mm)
(990, 30, 59)
"""

from __future__ import annotations

import dataclasses

import numpy as np

from knotloom.geometry import point_segment_distances
from knotloom.layout.defaults import LEAD_OUT_SHARE
from knotloom.layout.types import Layout

__all__ = ["LEAD_OUT_SHARE", "lead_out"]


def lead_out(lay: Layout, share: float = LEAD_OUT_SHARE) -> Layout:
    """``lay`` with its tip led on straight, to ``share`` of the string's length
    past the last crossing, or as far as it stays clear of the rest."""
    pts = lay.array
    tail = lay.lead_out_mm
    wanted = share * lay.length_mm - tail
    if tail == 0 or wanted <= 0:
        return lay
    end = pts[-1]
    heading = end - pts[-2]
    heading /= np.linalg.norm(heading)
    step = lay.diameter / 2
    ahead = end + np.arange(step, wanted + step / 2, step)[:, None] * heading
    others = pts[:-1]  # the segments before the tip's own
    near = point_segment_distances(ahead[:, None, :], others[None, :-1], others[None, 1:])
    # as clear as the tip is now: the strand through its last crossing is ``tail`` away
    blocked = np.flatnonzero(near.min(axis=1) < min(lay.pitch, tail) - 1e-6)
    run = wanted if not len(blocked) else float(blocked[0]) * step
    if run <= 0:
        return lay
    tip = end + run * heading
    points = (*lay.points[:-1], (float(tip[0]), float(tip[1])))
    return dataclasses.replace(lay, points=points)
