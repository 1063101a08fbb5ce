"""3D target shape: a height for every vertex of the layout (a small linear program).

At every crossing the over-strand's centreline clears the under-strand's by
one string diameter plus a clearance (at least 3 string radii: a simulated
rope ploughs through thinner gaps), measured in 3D, slopes included; each
straight weaving sequence, the first (made last) first, lies at one height
where it can, else on one sloping line, so its line is straight in 3D, and
where neither can be, the shape says what slope it would need; no piece
climbs steeper than ``max_slope``; the fixed end rests on the table. A
polyline weft line (one that crosses itself) is kept straight in 3D piece by
piece between its corners, so the hand moves in straight lines from rod to
rod; its tip clears its own trail, over or under it, as any over-strand
clears its under-strand. Then each over-strand off the weft lines that a
weft line passes under is kept level on its two hooks, half a pitch either side of the crossing,
climbing only beyond them, where the lines kept allow it and where that
lifts no strand the weft passes over above the chord it had (raised
neighbours draw such a strand up, and in simulation it rode over the weft),
unless that strand is stapled to the table (``hold_downs``: the strands a
weft line passes over that lie on the table, laid before any pass, off the
weft lines, which a hold-down then holds there).
Subject to that, the string is as low as it can be: the highest point
first, then the sum of heights.

>>> from knotloom.knots.notation import read_knot
>>> from knotloom.knots.weave import weave
>>> from knotloom.layout.methods import lay_out
>>> s = heights(lay_out(weave(read_knot("3_1"))))
>>> s.separation_mm, round(s.vertical_gap_mm, 3), round(s.height_mm, 3)
(10.0, 12.247, 26.495)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from knotloom.errors import ShapeInfeasible
from knotloom.geometry import arc_lengths, segment_distances
from knotloom.layout.defaults import MAX_SLOPE
from knotloom.layout.types import Layout
from knotloom.planning.lp import INF, Row, minimise

__all__ = ["MAX_SLOPE", "Shape", "heights"]


@dataclass(frozen=True)
class Shape:
    """The layout with heights: ``points`` in mm, from S1 to the tip."""

    layout: Layout
    points: tuple[tuple[float, float, float], ...]
    clearance_mm: float
    max_slope: float
    level_lines: tuple[int, ...]  # the weft lines (indices into layout.weft_lines) kept level
    straight_lines: tuple[int, ...] = ()  # the weft lines straight in 3D (level or sloping)
    # the weft lines not straight in 3D, each with the least slope (to 0.05) at which
    # it would be, beside the lines kept (None: not even at 1 in 0.25)
    slope_needed: tuple[tuple[int, float | None], ...] = ()
    # the polyline weft lines straight in 3D from corner to corner
    polyline_lines: tuple[int, ...] = ()
    # the held over-strands (layout vertices, Layout.held) level between their hooks
    level_holds: tuple[int, ...] = ()
    # the strands a weft line passes over that a hold-down keeps on the table
    stapled: tuple[int, ...] = ()

    def why_not_straight(self, line: int) -> str:
        """Why weft line ``line`` is not straight in 3D ("" when it is)."""
        if self.layout.weft_lines[line].kind == "polyline":
            pieces = (
                "each piece straight in 3D"
                if line in self.polyline_lines
                else "its pieces not straight in 3D at these slopes"
            )
            return f"a polyline pass: it bends at rods and crosses itself, {pieces}"
        needed = dict(self.slope_needed)
        if line not in needed:
            return ""
        slope = needed[line]
        if slope is None:
            return "no heights make it straight, at any slope up to 4"
        return f"it would need slopes up to {slope:g}, where the plan allows {self.max_slope:g}"

    @property
    def array(self) -> np.ndarray:
        return np.asarray(self.points, dtype=float)

    @property
    def separation_mm(self) -> float:
        """Least distance of the centrelines at a crossing: diameter plus clearance."""
        return self.layout.diameter + self.clearance_mm

    @property
    def vertical_gap_mm(self) -> float:
        """The over-strand's height above the under-strand at a crossing.

        Both strands may slope there; two lines crossing at right angles in plan
        with slopes s1, s2 and a vertical gap h are h / sqrt(1 + s1^2 + s2^2)
        apart, so the gap is the separation times sqrt(1 + 2 max_slope^2)."""
        return self.separation_mm * float(np.sqrt(1 + 2 * self.max_slope**2))

    def crossing_distances(self) -> dict[int, float]:
        """The true 3D distance between the two strands at each crossing: the
        least distance between the segments that meet at its two passages."""
        pts = self.array
        code, index = self.layout.weave.code, self.layout.passage_index
        where: dict[int, list[int]] = {}
        for p, label in enumerate(code.labels):
            where.setdefault(label, []).append(index[p])
        out = {}
        for label, (a, b) in where.items():
            i, j = np.array([a - 1, a - 1, a, a]), np.array([b - 1, b, b - 1, b])
            out[label] = float(segment_distances(pts[i], pts[i + 1], pts[j], pts[j + 1]).min())
        return out

    @property
    def height_mm(self) -> float:
        return float(self.array[:, 2].max())

    def crossing_gaps(self) -> dict[int, float]:
        """Over minus under height at each crossing."""
        z = self.array[:, 2]
        code, index = self.layout.weave.code, self.layout.passage_index
        gaps: dict[int, float] = {}
        for p, (label, over) in enumerate(code.entries()):
            gaps[label] = gaps.get(label, 0.0) + (z[index[p]] if over else -z[index[p]])
        return gaps


def heights(
    layout: Layout,
    clearance_mm: float | None = None,
    max_slope: float = MAX_SLOPE,
    hold_downs: bool = False,
) -> Shape:
    """Solve for the heights. Each weft line, the first (made last) first, is
    kept level if it can be, else straight and sloping, else given up; then,
    with ``hold_downs``, the lowered strands are stapled where they lie, and
    each held over-strand kept level on its hooks where it can be."""
    clearance = 1.5 * layout.diameter if clearance_mm is None else clearance_mm
    gap = (layout.diameter + clearance) * float(np.sqrt(1 + 2 * max_slope**2))
    level: list[int] = []
    lines: list[int] = []
    bent: list[int] = []
    z = None
    for k, line in enumerate(layout.weft_lines):
        if line.kind == "polyline":
            tried = _solve(layout, gap, max_slope, level, lines, [*bent, k])
            if tried is not None:
                z = tried
                bent.append(k)
            continue
        for keep_level in (True, False):
            flat = [*level, k] if keep_level else level
            tried = _solve(layout, gap, max_slope, flat, [*lines, k], bent)
            if tried is not None:
                z = tried
                level += [k] if keep_level else []
                lines.append(k)
                break
    if z is None:  # no line can be straight: heights for the crossings alone
        z = _solve(layout, gap, max_slope, [], [])
    holds: list[int] = []
    stapled = _lowered(layout, z) if hold_downs and z is not None else []
    # raising a strand's neighbours lifts it where the weft passes over it, as
    # its chord (in simulation those strands rode up over the weft), unless it
    # is stapled down
    low = {} if z is None else _chords(layout, z)
    low = {u: chord for u, chord in low.items() if u not in stapled}
    for v, on_line in layout.held.items():
        if z is not None and not on_line:
            tried = _solve(layout, gap, max_slope, level, lines, bent, [*holds, v], low, stapled)
            if tried is not None:
                z = tried
                holds.append(v)
    if z is None:
        raise ShapeInfeasible(
            f"no heights keep {clearance:g} mm of clearance with slopes up to {max_slope:g}: "
            "try a larger pitch or a steeper slope (--pitch, --max-slope)"
        )
    needed = tuple(
        (k, _slope_needed(layout, clearance, max_slope, lines, k))
        for k, line in enumerate(layout.weft_lines)
        if k not in lines and line.kind == "straight"
    )
    xy = layout.array
    points = tuple((float(x), float(y), float(h)) for (x, y), h in zip(xy, z, strict=True))
    return Shape(
        layout,
        points,
        clearance,
        max_slope,
        tuple(level),
        tuple(lines),
        needed,
        tuple(bent),
        tuple(holds),
        tuple(stapled),
    )


def _lowered(layout: Layout, z: np.ndarray) -> list[int]:
    """The strands a weft line passes over (their layout vertices) that lie on
    the table at heights ``z``, laid before any weft pass and off the weft
    lines: a pass must go over a hold-down's bar, never under it."""
    first = min((line.first for line in layout.weft_lines), default=0)
    radius = layout.diameter / 2
    return [u for u in layout.passed_over if 0 < u < first and z[u] <= radius + 1e-6]


def _chords(layout: Layout, z: np.ndarray) -> dict[int, tuple[float, float]]:
    """For each strand a weft line passes over (its layout vertex u), the
    weight w of its neighbour u - 1 in the chord between them, and the chord's
    height there at heights ``z``."""
    lengths = np.linalg.norm(np.diff(layout.array, axis=0), axis=1)
    out = {}
    for u in layout.passed_over:
        if 0 < u < len(z) - 1:
            w = float(lengths[u] / (lengths[u - 1] + lengths[u]))
            out[u] = (w, float(w * z[u - 1] + (1 - w) * z[u + 1]))
    return out


def _slope_needed(
    layout: Layout, clearance: float, max_slope: float, lines: list[int], k: int
) -> float | None:
    """The least slope, to 0.05, at which weft line ``k`` is straight in 3D beside
    ``lines`` (None if not even at 4), by bisection on the linear program."""

    def straight_at(slope: float) -> bool:
        gap = (layout.diameter + clearance) * float(np.sqrt(1 + 2 * slope**2))
        return _solve(layout, gap, slope, [], [*lines, k]) is not None

    low, high = max_slope, 4.0
    if not straight_at(high):
        return None
    while high - low > 0.05:
        mid = (low + high) / 2
        low, high = (low, mid) if straight_at(mid) else (mid, high)
    return round(high, 2)


def _solve(
    layout: Layout,
    separation: float,
    max_slope: float,
    level: list[int],
    lines: list[int],
    bent: Sequence[int] = (),
    holds: Sequence[int] = (),
    low: Mapping[int, tuple[float, float]] | None = None,
    stapled: Sequence[int] = (),
) -> np.ndarray | None:
    xy = layout.array
    m = len(xy)
    radius = layout.diameter / 2
    top = m  # the variable bounding every height from above
    rows: list[Row] = []
    code, index = layout.weave.code, layout.passage_index
    over_at: dict[int, int] = {}
    under_at: dict[int, int] = {}
    for p, (label, over) in enumerate(code.entries()):
        (over_at if over else under_at)[label] = index[p]
    for label, a in over_at.items():
        rows.append(({under_at[label]: 1.0, a: -1.0}, -INF, -separation))
    lengths = np.linalg.norm(np.diff(xy, axis=0), axis=1)
    runs = lengths.copy()
    for v in holds:  # level on its hooks: it climbs only beyond them
        for i in (v - 1, v):
            runs[i] -= layout.hook_setback(float(lengths[i]))
    for i, run_ in enumerate(runs):
        rows.append(({i + 1: 1.0, i: -1.0}, -max_slope * run_, max_slope * run_))
    for u, (w, chord) in (low or {}).items():  # its chord no higher than this
        rows.append(({u - 1: w, u + 1: 1.0 - w}, -INF, chord + 1e-6))
    rows.extend(({u: 1.0}, -INF, radius) for u in stapled)  # on the table, under its staple
    rows.extend(({i: 1.0, top: -1.0}, -INF, 0.0) for i in range(m))
    rows.append(({0: 1.0}, radius, radius))  # the fixed end lies on the table
    run = arc_lengths(xy)
    spans = [(k, layout.weft_lines[k].first, layout.weft_lines[k].last) for k in lines]
    for k in bent:  # a polyline line: straight from each corner to the next
        ends = layout.corners(layout.weft_lines[k])
        spans += [(k, a, b) for a, b in pairwise(ends)]
    for k, a, b in spans:
        for i in range(a + 1, b + 1):
            if k in level:
                rows.append(({a: 1.0, i: -1.0}, 0.0, 0.0))
            elif i < b:  # on the line through the heights at its ends
                t = (run[i] - run[a]) / (run[b] - run[a])
                rows.append(({i: 1.0, a: t - 1.0, b: -t}, 0.0, 0.0))
    cost = np.ones(m + 1)
    cost[top] = 10.0 * m  # the highest point matters most
    x = minimise(cost.tolist(), rows, [radius] * m + [0.0])
    return None if x is None else x[:m]
