"""Fixtures: rods inside the turns of the string, supports under raised strands.

A string under tension takes the shortest path in its homotopy class. With a
vertical rod on the inside of every turn, that path is made of straight
tangent lines and arcs around the rods: the centreline wraps each rod at one
rod radius plus one string radius from its axis. A *support* (the paper's
upside-down L) holds a strand up wherever a weft line must pass under it: a
post under the strand half a pitch back from the crossing, beside the weft
line, and an arm from the post's top along the strand to one string diameter
past the crossing, whose upper face is the shape's centreline less one string
radius. The strand rests on the arm at the shape's heights, at the crossing
too, and the weft passes under the arm. Where the weft passes *over* a
strand laid before it, the same L holds that strand down: a post beside the
strand half a pitch back from the crossing, and an arm reaching across over
the strand and along it over the crossing, whose lower face is the shape's
centreline plus one string radius, with walls down its edges, so the pull on
the string cannot lift the strand toward the weft. Nothing stands on the weft
line but the arms' ends at the crossings.

>>> from knotloom.knots.notation import read_knot
>>> from knotloom.planning.pipeline import plan
>>> f = fixtures(plan(read_knot("double-coin")).shape)
>>> f.rods, f.supports, f.hold_downs
(11, 5, 2)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from knotloom.errors import KnotInputError
from knotloom.geometry import min_clearance
from knotloom.layout.types import ROD_DIAMETER_MM
from knotloom.planning.shape import Shape

__all__ = [
    "ARC_STEPS",
    "ARM_THICKNESS",
    "ROD_HEADROOM",
    "Arm",
    "Fixture",
    "FixtureKind",
    "Fixtures",
    "Holds",
    "fixtures",
]

FixtureKind = Literal["rod", "support"]
"""A rod inside a turn, or a support holding a strand at a crossing."""

Holds = Literal["up", "down"]
"""Which way a support holds its strand: up from below (the weft passes under
it), or down from above (the weft passes over it)."""

ARC_STEPS = 8  # points per quarter turn of an arc
ROD_HEADROOM = 3.0  # a rod's top stands this many string diameters above the string
ARM_THICKNESS = 0.5  # a support's arm, in string diameters: the weft keeps the rest of the gap
ARM_WIDTH = 2.0  # a support's arm, in string diameters: a channel 1.4 wide between its walls


@dataclass(frozen=True)
class Arm:
    """The arm of a support (the upside-down L's top stroke): ``top`` is the
    centre line of its upper face, from the post to its free end past the
    crossing; the arm is ``width`` across and ``thickness`` deep below that
    face. Holding up, the arm runs along the strand, its upper face the
    shape's centreline one string radius lower, with a wall one string
    diameter high along each edge so the strand cannot slide off. Holding
    down, a first piece reaches level from the post across to the strand and
    the rest runs along it, its lower face the centreline one radius higher,
    with a wall half a diameter deep down each edge."""

    top: tuple[tuple[float, float, float], ...]
    width: float
    thickness: float

    def to_json(self) -> dict[str, object]:
        return {
            "top": [[round(v, 3) for v in p] for p in self.top],
            "width": round(self.width, 3),
            "thickness": round(self.thickness, 3),
        }


@dataclass(frozen=True)
class Fixture:
    """A rod or a support standing on the table: centre (x, y), radius, and the
    height of its top (a rod) or of its arm's upper face over the post (a
    support). ``collar``: the height of the ledge a rod carries for a string
    wrapped above the table to rest on (0 when it wraps on the table): a
    smooth rod alone lets a raised wrap slide down it. ``arm``: a support's
    arm, reaching from the post over the crossing it serves; ``holds``: which
    way it holds the strand of layout vertex ``vertex``."""

    kind: FixtureKind
    x: float
    y: float
    radius: float
    height: float
    vertex: int  # the layout vertex it serves
    collar: float = 0.0
    arm: Arm | None = None
    holds: Holds = "up"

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
        if self.arm is not None:
            out["holds"] = self.holds
            out["arm"] = self.arm.to_json()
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
        """The supports that hold a strand down where the weft passes over it."""
        return sum(1 for f in self.items if f.kind == "support" and f.holds == "down")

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

    @property
    def weft_straight(self) -> bool:
        """Every weft line straight in 3D is still one straight segment of the
        wrapped path."""
        pts = self.array
        lines = self.shape.layout.weft_lines
        for line in (lines[k] for k in self.shape.straight_lines):
            span = pts[self.path_index[line.first] : self.path_index[line.last] + 1]
            d = span - span[0]
            if np.linalg.norm(np.cross(d, d[-1]), axis=1).max() > 1e-6 * np.linalg.norm(d[-1]) ** 2:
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


def fixtures(
    shape: Shape, rod_diameter: float = ROD_DIAMETER_MM, hold_down: bool = True
) -> Fixtures:
    """Rods in every turn, supports at the weft lines' crossings (without
    ``hold_down``, only those holding strands up), and the wrapped path."""
    lay = shape.layout
    pts = shape.array
    rod_r = rod_diameter / 2
    wrap = rod_r + lay.diameter / 2
    crossing_vertices = set(lay.passage_index)
    items: list[Fixture] = []
    path: list[np.ndarray] = [pts[0]]
    index = [0]
    for i in range(1, len(pts) - 1):
        arc = None if i in crossing_vertices else _arc(pts[i - 1], pts[i], pts[i + 1], wrap)
        if arc is None:
            index.append(len(path))
            path.append(pts[i])
            continue
        centre, points = arc
        index.append(len(path) + len(points) // 2)
        path.extend(points)
        # tall enough that a string pulled taut and sloping cannot ride over the top
        # (one diameter let the simulated warp slip off its rods)
        top = float(max(p[2] for p in points)) + ROD_HEADROOM * lay.diameter
        collar = float(min(p[2] for p in points)) - lay.diameter / 2
        items.append(
            Fixture("rod", float(centre[0]), float(centre[1]), rod_r, top, i, max(collar, 0.0))
        )
    index.append(len(path))
    path.append(pts[-1])
    items += [f for f in _supports(shape, rod_r) if hold_down or f.holds == "up"]
    return Fixtures(
        shape,
        tuple(items),
        tuple((float(p[0]), float(p[1]), float(p[2])) for p in path),
        tuple(index),
    )


def _arc(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, radius: float
) -> tuple[np.ndarray, list[np.ndarray]] | None:
    """The rod centre and the arc of the string round it at the turn a-b-c."""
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
    z0 = b[2] + (a[2] - b[2]) * reach / np.linalg.norm((b - a)[:2])
    z1 = b[2] + (c[2] - b[2]) * reach / np.linalg.norm((c - b)[:2])
    phi0 = np.arctan2(*(start - centre)[::-1])
    points: list[np.ndarray] = []
    for s in np.linspace(0, 1, steps + 1):
        phi = phi0 + s * turn
        xy = centre + radius * np.array([np.cos(phi), np.sin(phi)])
        points.append(np.array([xy[0], xy[1], z0 + s * (z1 - z0)]))
    return centre, points


def _supports(shape: Shape, rod_r: float) -> list[Fixture]:
    """An upside-down L at the crossings of the weft lines: under the over-strand
    where a weft line passes under it (unless that strand is itself a weft line
    laid later, which its own pass holds), and over the under-strand where a
    weft line passes over a strand laid before it that is on no weft line."""
    lay = shape.layout
    pts = shape.array
    d = lay.diameter
    code, index = lay.weave.code, lay.passage_index
    on_line = set()
    # and the vertices either side of a line: its re-grasp lets go and takes the
    # tip half a pitch from its ends, and a line of one crossing draws the next on
    drawn = set()
    for line in lay.weft_lines:
        on_line |= set(range(line.first, line.last + 1))
        drawn |= {line.first - 1, line.last + 1}
    at: dict[int, dict[bool, int]] = {}
    for p, (label, over) in enumerate(code.entries()):
        at.setdefault(label, {})[over] = index[p]
    out = []
    for p, (label, over) in enumerate(code.entries()):
        w, v = index[p], at[label][not over]  # the passage on a line, the strand it meets
        if w not in on_line:
            continue
        if not over and not (v in on_line and v > w):
            out.append(_holding_up(pts, v, lay.pitch, d, rod_r, v in on_line))
        elif over and v not in on_line | drawn and v < w:
            out.append(_holding_down(pts, v, lay.pitch, d, rod_r))
    return out


def _holding_up(
    pts: np.ndarray, v: int, pitch: float, d: float, rod_r: float, woven: bool = False
) -> Fixture:
    # the post half a pitch back along the raised strand, toward its lower side,
    # beside the weft line; the arm over the crossing and a diameter past it. A
    # strand on a weft line of its own (``woven``) has the post ahead of it, where
    # its pass has already gone by: behind, its re-grasp would land on the arm
    back, ahead = sorted((pts[v - 1], pts[v + 1]), key=lambda e: e[2])
    if woven:
        back, ahead = pts[v + 1], pts[v - 1]
    post = _toward(pts[v], back, pitch / 2)
    tip = _toward(pts[v], ahead, d)
    top = tuple((float(q[0]), float(q[1]), float(q[2] - d / 2)) for q in (post, pts[v], tip))
    x, y, z = top[0]
    return Fixture("support", x, y, rod_r, z, v, arm=Arm(top, ARM_WIDTH * d, ARM_THICKNESS * d))


def _holding_down(pts: np.ndarray, v: int, pitch: float, d: float, rod_r: float) -> Fixture:
    # the mirror of holding up: the arm over the strand from half a pitch back to a
    # diameter past the crossing, its lower face the centreline a radius higher;
    # the post beside the strand there (it cannot stand under it), off the weft
    # line, and the arm's first piece reaching across to the strand from it
    back, ahead = sorted((pts[v - 1], pts[v + 1]), key=lambda e: e[2])
    corner = _toward(pts[v], back, pitch / 2)
    tip = _toward(pts[v], ahead, d)
    t = ARM_THICKNESS * d
    on = [(float(q[0]), float(q[1]), float(q[2] + d / 2 + t)) for q in (corner, pts[v], tip)]
    run = (pts[v] - corner)[:2]
    n = np.array([-run[1], run[0]]) / np.linalg.norm(run)
    x, y = corner[:2] + n * (ARM_WIDTH * d / 2 + rod_r)  # clear of the arm's walls
    top = ((float(x), float(y), on[0][2]), *on)
    arm = Arm(top, ARM_WIDTH * d, t)
    return Fixture("support", float(x), float(y), rod_r, on[0][2], v, arm=arm, holds="down")


def _toward(a: np.ndarray, b: np.ndarray, distance: float) -> np.ndarray:
    """The point ``distance`` from ``a`` toward ``b`` in plan (at most half way),
    on the straight line from ``a`` to ``b`` in 3D."""
    run = float(np.linalg.norm((b - a)[:2]))
    return a + (b - a) * min(distance, run / 2) / run
