"""Layout: the string on the table, each weaving sequence on one straight line.

The default method draws the diagram orthogonally (:mod:`knotloom.orthogonal`)
with the c-paths between consecutive crossings of every weaving sequence
forbidden to bend, so each sequence lies on one straight line; the first
sequence's line runs on to the tip. When the constraints cannot all hold,
the first weaving sequence (made last in tying, first in untying) is kept
straight and the others are said not to be; if even that is impossible (its
pull would cross itself), the longest straight run from the tip is kept.
``method="align"`` uses the paper's ALIGN instead (:mod:`knotloom.align`).

>>> from knotloom.notation import read_knot
>>> from knotloom.weave import weave
>>> lay = lay_out(weave(read_knot("double-coin")))
>>> lay.weft_lines[0].crossings, lay.straight
((5, 8, 3, 7, 1), (True,))
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from knotloom.diagram import Diagram, realise
from knotloom.orthogonal import StraightnessInfeasible, draw
from knotloom.weave import Weave, weave

DIAMETER_MM = 4.0
ROD_DIAMETER_MM = 10.0
# room for a rod between two strands, with a string's width to spare on each side
PITCH_MM = ROD_DIAMETER_MM + 4 * DIAMETER_MM + 4.0


@dataclass(frozen=True)
class WeftLine:
    """A weaving sequence laid straight: the polyline from ``first`` to ``last``
    (indices into the layout's points) is one segment; ``crossings`` are the
    sequence's crossings on it, in removal order."""

    sequence: int
    crossings: tuple[int, ...]
    first: int
    last: int
    complete: bool


@dataclass(frozen=True)
class Layout:
    """A 2D polyline of the string in millimetres, from S1 to the tip.

    ``points`` holds every vertex (ends, bends, passages); ``passage_index[p]``
    is where passage p of ``weave.code`` lies.
    """

    method: str
    weave: Weave
    diagram: Diagram
    points: tuple[tuple[float, float], ...]
    passage_index: tuple[int, ...]
    weft_lines: tuple[WeftLine, ...]
    straight: tuple[bool, ...]
    pitch: float
    diameter: float

    @property
    def array(self) -> np.ndarray:
        return np.asarray(self.points, dtype=float)

    @property
    def segments(self) -> int:
        """Maximal straight pieces of the whole string."""
        return self.bends + 1

    @property
    def bends(self) -> int:
        d = np.diff(self.array, axis=0)
        cross = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
        scale = np.linalg.norm(d[:-1], axis=1) * np.linalg.norm(d[1:], axis=1)
        return int(np.sum(np.abs(cross) > 1e-9 * scale))

    @property
    def grid(self) -> tuple[int, int]:
        """Width and height in pitches."""
        span = self.array.max(axis=0) - self.array.min(axis=0)
        return round(span[0] / self.pitch), round(span[1] / self.pitch)

    @property
    def length_mm(self) -> float:
        return float(np.linalg.norm(np.diff(self.array, axis=0), axis=1).sum())

    @property
    def min_clearance_mm(self) -> float:
        """The least distance between two pieces of string that neither meet at a
        vertex nor cross at a crossing."""
        return min_clearance(self.array, {self.points[i] for i in self.passage_index})

    @property
    def bound(self) -> int:
        """The paper's 3k - 2 segments."""
        return 3 * self.weave.code.crossings - 2

    def to_json(self) -> dict[str, object]:
        return {
            "method": self.method,
            "segments": self.segments,
            "bends": self.bends,
            "bound_3k_minus_2": self.bound,
            "grid": list(self.grid),
            "pitch_mm": self.pitch,
            "length_mm": round(self.length_mm, 3),
            "min_clearance_mm": round(self.min_clearance_mm, 3),
            "straight": list(self.straight),
        }


def min_clearance(
    points: np.ndarray, crossings: set[tuple[float, float]], along_mm: float = 0.0
) -> float:
    """Least distance between non-adjacent segments of a polyline that do not
    cross each other at one of ``crossings``.

    Segments less than ``along_mm`` apart along the string count as adjacent
    (an arc round a rod is many short segments of one piece of string).
    """
    a, b = points[:-1], points[1:]
    m = len(a)
    run = np.concatenate([[0.0], np.cumsum(np.linalg.norm(b - a, axis=1))])
    best = np.inf
    for i in range(m - 2):
        j = np.arange(i + 2, m)
        j = j[run[j] - run[i + 1] >= along_mm]
        d = _segment_distances(a[i], b[i], a[j], b[j])
        touching = d < 1e-9
        if touching.any():
            for jj in j[touching]:
                shared = {tuple(a[i]), tuple(b[i])} & {tuple(a[jj]), tuple(b[jj])}
                meet = _meeting_point(a[i], b[i], a[jj], b[jj])
                if not shared and meet not in crossings:
                    return 0.0
            d = d[~touching]
        if d.size:
            best = min(best, float(d.min()))
    return best


def _meeting_point(p: np.ndarray, q: np.ndarray, r: np.ndarray, s: np.ndarray) -> tuple | None:
    d1, d2 = q - p, s - r
    den = d1[0] * d2[1] - d1[1] * d2[0]
    if abs(den) < 1e-12:
        return None
    t = ((r[0] - p[0]) * d2[1] - (r[1] - p[1]) * d2[0]) / den
    x = p + t * d1
    return (float(round(x[0], 6)), float(round(x[1], 6)))


def point_segment_distances(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances from points x to segments ab, broadcast over leading axes (any dimension).

    >>> float(point_segment_distances(np.array([1.0, 1.0]), np.zeros(2), np.array([2.0, 0.0])))
    1.0
    """
    ab = b - a
    t = np.clip(np.sum((x - a) * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-300), 0, 1)
    return np.linalg.norm(x - (a + t[..., None] * ab), axis=-1)


def _segment_distances(p: np.ndarray, q: np.ndarray, r: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Distances from segment pq to each segment r[i]s[i] (2D)."""
    point_segment = point_segment_distances

    def orient(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
        return np.sign(
            (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1])
            - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])
        )

    pp, qq = np.broadcast_to(p, r.shape), np.broadcast_to(q, r.shape)
    d = np.minimum.reduce(
        [
            point_segment(pp, r, s),
            point_segment(qq, r, s),
            point_segment(r, pp, qq),
            point_segment(s, pp, qq),
        ]
    )
    proper = (orient(pp, qq, r) * orient(pp, qq, s) < 0) & (orient(r, s, pp) * orient(r, s, qq) < 0)
    return np.where(proper, 0.0, d)


def drawing_realises(
    diagram: Diagram, points: np.ndarray, passage_index: tuple[int, ...], tol: float = 1e-9
) -> bool:
    """True when a polyline draws ``diagram``: no segment has zero length, the two
    passages of each crossing are one point, segments meet only there, and the
    four ends leave each crossing in the diagram's counter-clockwise order."""
    pts = np.asarray(points, dtype=float)
    if np.any(np.linalg.norm(np.diff(pts, axis=0), axis=1) < tol):
        return False
    code = diagram.code
    where: dict[int, list[int]] = {}
    for p, label in enumerate(code.labels):
        where.setdefault(label, []).append(p)
    allowed: set[tuple[int, int]] = set()
    for j, (p, q) in where.items():
        a, b = passage_index[p], passage_index[q]
        if np.linalg.norm(pts[a] - pts[b]) > tol:
            return False
        allowed |= {(min(s, t), max(s, t)) for s in (a - 1, a) for t in (b - 1, b)}
        if not _order_matches(diagram, j, pts, passage_index):
            return False
    a_, b_ = pts[:-1], pts[1:]
    for i in range(len(a_) - 2):
        k = np.arange(i + 2, len(a_))
        near = k[_segment_distances(a_[i], b_[i], a_[k], b_[k]) < tol]
        if any((i, int(kk)) not in allowed for kk in near):
            return False
    return True


def _order_matches(diagram: Diagram, j: int, pts: np.ndarray, index: tuple[int, ...]) -> bool:
    ends = diagram.rotation[j - 1]
    angle = {}
    for piece, side in ends:
        p = piece if side == 1 else piece - 1  # the passage this end belongs to
        x = index[p]
        d = pts[x - 1] - pts[x] if side == 1 else pts[x + 1] - pts[x]
        angle[(piece, side)] = np.arctan2(d[1], d[0])
    order = sorted(ends, key=lambda e: angle[e])
    k = order.index(ends[0])
    return tuple(order[k:] + order[:k]) == tuple(ends)


def straight_pieces(w: Weave, sequence: int, upto: int | None = None) -> set[int]:
    """Pieces that must not bend for sequence ``sequence`` (0 the first) to be one line.

    The string runs from S1 to the tip at the code's right end. The pieces
    between consecutive crossings of the sequence, and for the first sequence
    those on to the tip; ``upto`` keeps only its first crossings.
    """
    last = _removal_positions(w)
    crossings = w.weaving_sequences[sequence][:upto]
    positions = [last[c] for c in crossings]
    stop = len(w.code.labels) if sequence == 0 else max(positions)
    return set(range(min(positions) + 1, stop + 1))


def _removal_positions(w: Weave) -> dict[int, int]:
    """Where each crossing is removed: its last passage (the tip is on the right)."""
    return {label: p for p, label in enumerate(w.code.labels)}


def toward_tip(w: Weave) -> Weave:
    """The same weave with the string listed from the fixed end to the tip.

    Removing from the left end means the tip is the code's first passage:
    list the code backwards (labels and crossing signs are unchanged).
    """
    if w.end == "right":
        return w
    code = w.code
    reverse = type(code)(
        code.labels[::-1],
        code.over[::-1],
        code.user_labels,
        code.handedness,
        code.name,
        code.notation,
    )
    flipped = weave(reverse, "right")
    assert flipped.removal_order == w.removal_order
    return flipped


def lay_out(
    w: Weave,
    method: str = "orthogonal",
    pitch: float = PITCH_MM,
    diameter: float = DIAMETER_MM,
    closed: bool = True,
    diagram: Diagram | None = None,
    priority: int = 0,
) -> Layout:
    """Lay the string out so that its weaving sequences are straight lines.

    When they cannot all be, sequence ``priority`` (the first by default) is
    the one kept straight."""
    w = toward_tip(w)
    if diagram is None:
        diagram = realise(w.code, closed=closed)
    if method == "align":
        from knotloom.align import align_layout

        return align_layout(w, diagram, pitch=pitch, diameter=diameter)
    if method != "orthogonal":
        raise ValueError(f"unknown layout method {method!r}: orthogonal or align")
    limit = 3 * w.code.crossings - 2 if w.code.crossings >= 3 else None
    drawing, straight, lines = _straightest(w, diagram, limit, priority)
    origin = np.array(drawing.points).min(axis=0) - 1
    points = tuple(
        (float((x - origin[0]) * pitch), float((y - origin[1]) * pitch)) for x, y in drawing.points
    )
    weft = tuple(
        WeftLine(
            i,
            crossings,
            _line_start(w, drawing.passage_index, crossings),
            len(points) - 1
            if i == 0
            else drawing.passage_index[_removal_positions(w)[crossings[0]]],
            complete,
        )
        for i, crossings, complete in lines
    )
    return Layout(
        "orthogonal", w, diagram, points, drawing.passage_index, weft, straight, pitch, diameter
    )


def _line_start(w: Weave, passage_index: tuple[int, ...], crossings: tuple[int, ...]) -> int:
    return passage_index[_removal_positions(w)[crossings[-1]]]


def _straightest(w: Weave, diagram: Diagram, limit: int | None = None, priority: int = 0):  # type: ignore[no-untyped-def]
    """The drawing with the most weaving sequences straight, and which they are.

    A drawing of more than ``limit`` segments (the paper's 3k - 2) counts as
    infeasible, so straightness never costs the bound.
    """

    def within(pieces: set[int]):  # type: ignore[no-untyped-def]
        drawing = draw(diagram, pieces)
        if limit is not None and drawing.bends + 1 > limit:
            raise StraightnessInfeasible(f"more than {limit} segments")
        return drawing

    sequences = w.weaving_sequences
    if not sequences:
        return draw(diagram), (), ()
    everything = set().union(*(straight_pieces(w, i) for i in range(len(sequences))))
    try:
        drawing = within(everything)
        return (
            drawing,
            (True,) * len(sequences),
            tuple((i, s, True) for i, s in enumerate(sequences)),
        )
    except StraightnessInfeasible:
        pass
    first = sequences[0]
    for upto in range(len(first), 0, -1):
        try:
            drawing = within(straight_pieces(w, 0, upto))
        except StraightnessInfeasible:
            continue
        complete = upto == len(first)
        return (
            drawing,
            (complete,) + (False,) * (len(sequences) - 1),
            ((0, first[:upto], complete),),
        )
    return draw(diagram), (False,) * len(sequences), ()
