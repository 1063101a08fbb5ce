"""Fixtures: rods inside the turns of the string, supports under raised strands,
and hold-downs over lowered ones.

A string under tension takes the shortest path in its homotopy class. With a
vertical rod on the inside of every turn, that path is made of straight
tangent lines and arcs around the rods: the centreline wraps each rod at one
rod radius plus one string radius from its axis. A *support* (the paper's
upside-down L: a hook on a rod) holds a strand up wherever a weft line must
pass under it, and wherever the warp must (a crossing laid over first: the
raised warp), at the height the shape gives, set back along the strand so
that the tip passes clear of it. A strand off the weft lines that a weft
line passes under rests on two, one on either side of the crossing, both at
the crossing's height where the shape keeps it level between them
(``Shape.level_holds``), so it is held where the weft passes under it: one
hook on its lower side let it sag on a chord to the next rod, to one
diameter above the weft in simulation (4 of 12 mm planned).

A *hold-down* (a staple, as a pinboard's U-pin) holds a strand on the table
where a weft line passes over it, its bar across the strand at the crossing:
the shed's lowered strand, as a loom's heddles pull theirs down. Nothing
else holds such a strand down, and between two raised neighbours a taut
string rides on their chord: the double coin's, planned on the table, stood
10 mm up in simulation, and the weft planned 12.25 mm above it passed 3.9 mm
above it. The shape says which strands are stapled (``Shape.stapled``, when
asked for: :func:`~knotloom.planning.shape.heights`).

>>> from knotloom.knots.notation import read_knot
>>> from knotloom.planning.pipeline import plan
>>> f = fixtures(plan(read_knot("double-coin")).shape)
>>> f.rods, f.supports, f.hold_downs
(11, 6, 0)
>>> f = plan(read_knot("double-coin"), hold_downs=True).fixtures
>>> [(h.x, h.y, h.heading, h.height) for h in f.items if h.kind == "hold-down"]
[(120.0, 90.0, 90.0, 5.8), (120.0, 150.0, 90.0, 5.8)]
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Literal

import numpy as np

from knotloom.errors import KnotInputError
from knotloom.geometry import min_clearance, staple_legs
from knotloom.knots.realisable import passes_under
from knotloom.layout.types import ROD_DIAMETER_MM
from knotloom.planning.shape import Shape

__all__ = [
    "ARC_STEPS",
    "HOLD_DOWN_WIRE_MM",
    "ROD_HEADROOM",
    "Fixture",
    "FixtureKind",
    "Fixtures",
    "fixtures",
]

FixtureKind = Literal["rod", "support", "hold-down"]
"""A rod inside a turn, a support holding a raised strand, or a hold-down
holding a lowered one on the table."""

ARC_STEPS = 8  # points per quarter turn of an arc
ROD_HEADROOM = 3.0  # a rod's top stands this many string diameters above the string
HOLD_DOWN_WIRE_MM = 1.5  # a hold-down's wire: its two legs and the bar across the strand
_HOLD_DOWN_PLAY_MM = 0.3  # between the strand on the table and the bar, either side of the legs


@dataclass(frozen=True)
class Fixture:
    """A rod or a support standing on the table: centre (x, y), radius, and the
    height of its top (a rod) or of its hook (a support). ``collar``: the
    height of the ledge a rod carries for a string wrapped above the table to
    rest on (0 when it wraps on the table): a smooth rod alone lets a raised
    wrap slide down it. ``walls``: a support's hook has a wall either side of
    its notch, so the strand laid on it cannot slide off sideways; a support
    under a polyline pass's own stretch has none, since the hand draws that
    stretch along it, in line under its tension, and walls would catch it.
    A hold-down's ``radius`` reaches to the outsides of its legs, its
    ``height`` is the top of its bar, its bar runs along ``heading``
    (degrees from +x, across the strand it holds), and ``wire`` is the
    thickness of its legs and bar."""

    kind: FixtureKind
    x: float
    y: float
    radius: float
    height: float
    vertex: int  # the layout vertex it serves
    collar: float = 0.0
    walls: bool = True
    heading: float = 0.0
    wire: float = 0.0

    def legs(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Where a hold-down's two legs stand, either side of its strand (its bar
        runs between them)."""
        a, b = staple_legs(self.x, self.y, self.radius, self.heading, self.wire)
        return (float(a[0]), float(a[1])), (float(b[0]), float(b[1]))

    def outline(self) -> list[tuple[float, float, float]]:
        """The fixture drawn as a line in 3D: a post from the table to its top,
        or a hold-down's legs and bar."""
        if self.kind != "hold-down":
            return [(self.x, self.y, 0.0), (self.x, self.y, self.height)]
        (ax, ay), (bx, by) = self.legs()
        return [(ax, ay, 0.0), (ax, ay, self.height), (bx, by, self.height), (bx, by, 0.0)]

    def to_json(self) -> dict[str, object]:
        out: dict[str, object] = {
            "kind": self.kind,
            "x": round(self.x, 3),
            "y": round(self.y, 3),
            "radius": self.radius,
            "height": round(self.height, 3),
        }
        if self.kind == "rod":
            out["collar"] = round(self.collar, 3)
        elif self.kind == "hold-down":
            out["heading"] = round(self.heading, 3)
            out["wire"] = self.wire
        elif not self.walls:
            out["walls"] = False
        return out


@dataclass(frozen=True)
class Fixtures:
    """The fixtures of a shape and the string wrapped round them.

    ``path`` is the wrapped centreline from S1 to the tip; ``path_index[i]`` is
    where layout vertex i lies on it (the middle of its arc for a turn).
    """

    shape: Shape
    items: tuple[Fixture, ...]
    path: tuple[tuple[float, float, float], ...]
    path_index: tuple[int, ...]

    @property
    def rods(self) -> int:
        return sum(1 for f in self.items if f.kind == "rod")

    @property
    def supports(self) -> int:
        return sum(1 for f in self.items if f.kind == "support")

    @property
    def hold_downs(self) -> int:
        return sum(1 for f in self.items if f.kind == "hold-down")

    @property
    def array(self) -> np.ndarray:
        return np.asarray(self.path, dtype=float)

    @property
    def table_area(self) -> tuple[float, float]:
        """Width and depth (mm) of the table the string and fixtures cover."""
        pts = self.array[:, :2]
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        for f in self.items:
            lo = np.minimum(lo, (f.x - f.radius, f.y - f.radius))
            hi = np.maximum(hi, (f.x + f.radius, f.y + f.radius))
        return float(hi[0] - lo[0]), float(hi[1] - lo[1])

    def between(self, a: int, b: int) -> np.ndarray:
        """The wrapped path from layout vertex ``a`` to ``b``, both included: a
        weft line's own, arcs round its corner rods and all."""
        return self.array[self.path_index[a] : self.path_index[b] + 1]

    @property
    def weft_straight(self) -> bool:
        """Every weft line straight in 3D is still one straight segment of the
        wrapped path, and every polyline line kept straight piece by piece is
        straight from the arc round one corner's rod to the next's."""
        lay = self.shape.layout
        lines = lay.weft_lines
        for line in (lines[k] for k in self.shape.straight_lines):
            if not _collinear(self.between(line.first, line.last)):
                return False
        for line in (lines[k] for k in self.shape.polyline_lines):
            for a, b in itertools.pairwise(lay.corners(line)):
                span = self.between(a, b)
                # leave out the arcs round the rods: the points off the piece in plan
                ends = lay.array[[a, b]]
                d, rel = ends[1] - ends[0], span[:, :2] - ends[0]
                off = np.abs(d[0] * rel[:, 1] - d[1] * rel[:, 0])
                if not _collinear(span[off <= 1e-6 * np.linalg.norm(ends[1] - ends[0])]):
                    return False
        return True

    @property
    def min_clearance_mm(self) -> float:
        """Least distance between pieces of the wrapped path that do not cross."""
        crossings = {(self.path[i][0], self.path[i][1]) for i in self.passage_points()}
        return min_clearance(self.array[:, :2], crossings, along_mm=self.shape.layout.pitch)

    def passage_points(self) -> list[int]:
        """Path index of each passage of the layout's code."""
        return [self.path_index[i] for i in self.shape.layout.passage_index]


def fixtures(shape: Shape, rod_diameter: float = ROD_DIAMETER_MM) -> Fixtures:
    """Rods in every turn, supports under raised strands, a hold-down over each
    strand the shape staples (``Shape.stapled``), and the wrapped path."""
    lay = shape.layout
    pts = shape.array
    rod_r = rod_diameter / 2
    wrap = rod_r + lay.diameter / 2
    crossing_vertices = set(lay.passage_index)
    drawn_over = _drawn_corner_heights(shape)
    items: list[Fixture] = []
    path: list[np.ndarray] = [pts[0]]
    index = [0]
    held = _two_hooks(shape)
    level = set(shape.level_holds)
    for i in range(1, len(pts) - 1):
        if i in held:  # the strand rests on its two hooks either side of the crossing
            a, b = held[i]
            index.append(len(path) + 1)
            path += [a, pts[i], b]
            continue
        # next to a strand level on its hooks, the string climbs from the hook
        before = held[i - 1][1] if i - 1 in level else None
        after = held[i + 1][0] if i + 1 in level else None
        arc = (
            None
            if i in crossing_vertices
            else _arc(pts[i - 1], pts[i], pts[i + 1], wrap, before, after)
        )
        if arc is None:
            index.append(len(path))
            path.append(pts[i])
            continue
        centre, points = arc
        index.append(len(path) + len(points) // 2)
        path.extend(points)
        # tall enough that a string pulled taut and sloping cannot ride over the top
        # (one diameter let the simulated warp slip off its rods)
        top = max(float(max(p[2] for p in points)), drawn_over.get(i, 0.0))
        top += ROD_HEADROOM * lay.diameter
        collar = float(min(p[2] for p in points)) - lay.diameter / 2
        items.append(
            Fixture("rod", float(centre[0]), float(centre[1]), rod_r, top, i, max(collar, 0.0))
        )
    index.append(len(path))
    path.append(pts[-1])
    items += [
        Fixture("support", float(x), float(y), rod_r, float(z - lay.diameter / 2), v)
        for v, hooks in held.items()
        for x, y, z in hooks
    ]
    items += _supports(shape, rod_r, skip=set(held))
    items += _hold_downs(shape)
    return Fixtures(
        shape,
        tuple(items),
        tuple((float(p[0]), float(p[1]), float(p[2])) for p in path),
        tuple(index),
    )


def _drawn_corner_heights(shape: Shape) -> dict[int, float]:
    """For each corner of a polyline weft line, the highest its trail can ride
    there: while the hand draws it on, the trail runs straight from the corner
    before to the hand, anywhere later on the line, so it may cross the rod as
    high as the highest point of the line from that corner on (a rod only as
    tall as its own wrap let the simulated trail of 6_1 slip over its top)."""
    lay = shape.layout
    z = shape.array[:, 2]
    out: dict[int, float] = {}
    for line in lay.weft_lines:
        if line.kind != "polyline":
            continue
        corners = lay.corners(line)
        for before, corner in itertools.pairwise(corners[:-1]):
            out[corner] = float(z[before : line.last + 1].max())
    return out


def _collinear(span: np.ndarray) -> bool:
    """The points lie on one straight line in 3D (fewer than three always do)."""
    if len(span) < 3:
        return True
    d = span - span[0]
    return bool(
        np.linalg.norm(np.cross(d, d[-1]), axis=1).max() <= 1e-6 * np.linalg.norm(d[-1]) ** 2
    )


def _arc(
    a: np.ndarray,
    b: np.ndarray,
    c: np.ndarray,
    radius: float,
    before: np.ndarray | None = None,
    after: np.ndarray | None = None,
) -> tuple[np.ndarray, list[np.ndarray]] | None:
    """The rod centre and the arc of the string round it at the turn a-b-c;
    its ends' heights are on the straight pieces from ``before`` and to
    ``after`` (a and c unless a hook holds the strand level nearer b)."""
    d1 = (b - a)[:2] / np.linalg.norm((b - a)[:2])
    d2 = (c - b)[:2] / np.linalg.norm((c - b)[:2])
    turn = float(np.arctan2(d1[0] * d2[1] - d1[1] * d2[0], d1 @ d2))
    if abs(turn) < 1e-9:
        return None
    reach = radius * np.tan(abs(turn) / 2)  # from the turn to each tangent point
    if reach >= 0.5 * min(np.linalg.norm((b - a)[:2]), np.linalg.norm((c - b)[:2])):
        raise KnotInputError(f"a turn is too sharp or too short for a rod of radius {radius:g} mm")
    inward = np.array([-d1[1], d1[0]]) * np.sign(turn)  # the inside of the turn
    start = b[:2] - reach * d1
    centre = start + radius * inward
    steps = max(2, int(np.ceil(ARC_STEPS * abs(turn) / (np.pi / 2))))
    a = a if before is None else before
    c = c if after is None else after
    z0 = b[2] + (a[2] - b[2]) * reach / np.linalg.norm((b - a)[:2])
    z1 = b[2] + (c[2] - b[2]) * reach / np.linalg.norm((c - b)[:2])
    phi0 = np.arctan2(*(start - centre)[::-1])
    points: list[np.ndarray] = []
    for s in np.linspace(0, 1, steps + 1):
        phi = phi0 + s * turn
        xy = centre + radius * np.array([np.cos(phi), np.sin(phi)])
        points.append(np.array([xy[0], xy[1], z0 + s * (z1 - z0)]))
    return centre, points


def _two_hooks(shape: Shape) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Where the two hooks of each strand off the weft lines that a weft line
    passes under stand (by layout vertex): a point (x, y, z) on either side of
    the crossing along the strand, at the crossing's height where the shape
    keeps it level between them, else on the shape's own slopes."""
    lay = shape.layout
    pts = shape.array
    out = {}
    for v, on_line in lay.held.items():
        if on_line:
            continue
        hooks = []
        for end in (pts[v - 1], pts[v + 1]):
            step = end - pts[v]
            length = float(np.linalg.norm(step[:2]))
            hook = pts[v] + lay.hook_setback(length) / length * step
            if v in shape.level_holds:
                hook[2] = pts[v][2]
            hooks.append(hook)
        out[v] = (hooks[0], hooks[1])
    return out


def _supports(shape: Shape, rod_r: float, skip: set[int]) -> list[Fixture]:
    """A hook under the over-strand wherever a weft line, or the warp, passes
    under it, but for the strands in ``skip`` (on two hooks)."""
    lay = shape.layout
    pts = shape.array
    code, index = lay.weave.code, lay.passage_index
    raised = set(passes_under(lay.weave))
    on_line: set[int] = set()
    drawn: set[int] = set()  # stretches a polyline pass draws over its own supports
    for line in lay.weft_lines:
        on_line |= set(range(line.first, line.last + 1))
        if line.kind == "polyline":
            drawn |= set(range(line.first, line.last + 1))
    over_vertex = {label: index[p] for p, (label, over) in enumerate(code.entries()) if over}
    under_vertices = {index[p] for p, (_, over) in enumerate(code.entries()) if not over}
    out = []
    for p, (label, over) in enumerate(code.entries()):
        on_weft = index[p] in on_line
        if over or (not on_weft and label not in raised):
            continue
        v = over_vertex[label]
        if v in skip:
            continue
        # set back along the raised strand by half a pitch, toward its lower side; a
        # raised warp strand's hook never toward a neighbour where the strand passes
        # under, which it would hold up (9_44's tip then went under its crossing 4)
        sides = [v - 1, v + 1]
        if not on_weft and sum(u in under_vertices for u in sides) == 1:
            sides = [u for u in sides if u not in under_vertices]
        ends = [pts[u] for u in sides]
        low = min(ends, key=lambda e: e[2])
        step = (low - pts[v])[:2]
        step *= lay.hook_setback(float(np.linalg.norm(step))) / np.linalg.norm(step)
        x, y = pts[v][:2] + step
        t = np.linalg.norm(step) / np.linalg.norm((low - pts[v])[:2])
        z = pts[v][2] + t * (low[2] - pts[v][2])
        hook = float(z - lay.diameter / 2)
        out.append(Fixture("support", float(x), float(y), rod_r, hook, v, walls=v not in drawn))
    return out


def _hold_downs(shape: Shape) -> list[Fixture]:
    """A hold-down across each strand the shape staples to the table: its bar
    across the strand at the crossing, one wire's play above the strand."""
    lay = shape.layout
    pts = shape.array
    wire = HOLD_DOWN_WIRE_MM
    reach = lay.diameter / 2 + _HOLD_DOWN_PLAY_MM + wire
    top = round(lay.diameter + _HOLD_DOWN_PLAY_MM + wire, 3)
    out = []
    for u in shape.stapled:
        d = pts[u + 1][:2] - pts[u - 1][:2]  # the strand's heading; the bar across it
        heading = float(np.degrees(np.arctan2(d[1], d[0])) + 90.0) % 180.0
        x, y = pts[u][:2]
        out.append(
            Fixture("hold-down", float(x), float(y), reach, top, u, heading=heading, wire=wire)
        )
    return out
