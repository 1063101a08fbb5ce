"""Check, independently of any layout code, that a 3D curve is a given knot.

The open string (from its fixed end S1 to its tip, millimetres, z up) is
closed *over the top*: both ends rise above everything and are joined far away
along a wide circle, which is the same long knot as closing the string through
the exterior cell. The closed polyline is projected along a slightly tilted,
generic direction; the crossings of the projection give a signed Gauss code and
a PD code in the KnotTheory convention, and a chirality-sensitive invariant,
the ranks of knot Floer homology (spherogram, no Sage needed), is compared with
that of the expected knot.

Conventions
-----------
- The projection plane has a right-handed frame (e1, e2) with e1 x e2 = v, the
  view direction, which is within one degree of +z: the drawing is the curve
  seen from above. Depth is the coordinate along v; the passage with the larger
  depth passes over.
- A crossing is positive (+1) when, looking along the over-strand, the
  under-strand passes from right to left: ``cross(over_dir, under_dir) > 0`` in
  the (e1, e2) frame. This is the usual right-handed crossing, and the sign
  ``knotloom.notation.from_pd`` and spherogram give to a KnotTheory PD code.
- PD codes follow KnotTheory: ``(a, b, c, d)`` lists strand labels
  counter-clockwise from the incoming under-strand ``a``; the under-strand runs
  ``a -> c``; the over-strand runs ``d -> b`` at a positive crossing and
  ``b -> d`` at a negative one. Strand ``j`` (1-based) is the piece of the
  closed curve entering its ``j``-th passage, so labels increase along the
  curve from S1, and strand 1 is the one that comes back to S1 through the
  closure.

The unknot has no crossings: its PD code is the empty list, its code is
``None`` (a :class:`~knotloom.code.Code` has at least one crossing) and its knot
Floer ranks are ``{(0, 0): 1}``.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from knotloom.code import Code, canonical
from knotloom.errors import KnotInputError

FloatArray = NDArray[np.float64]
PD = list[tuple[int, int, int, int]]

MAX_COORDINATE_MM = 1e7
"""Coordinates beyond 10 km are taken as a mistake, not a knot."""

TOUCH_MM = 1e-6
"""Two strands closer than this (mm) at a crossing touch: over/under is undecided."""

TILTS: tuple[tuple[float, float, float], ...] = (
    (0.0123, 0.0071, 1.0),
    (-0.0089, 0.0137, 1.0),
    (0.0157, -0.0043, 1.0),
    (-0.0061, -0.0113, 1.0),
    (0.0211, 0.0167, 1.0),
    (0.0033, -0.0191, 1.0),
    (-0.0173, 0.0029, 1.0),
    (0.0097, 0.0233, 1.0),
)
"""View directions tried in turn until one gives a generic projection."""

_REL_TOL = 1e-9  # geometric tolerance in the projection plane, relative to the curve's size
_CHUNK = 2_000_000  # pairs of segments tested at once


class StrandsTouch(ValueError):
    """Two strands of the curve touch (or nearly): over/under cannot be decided there."""

    def __init__(self, point: tuple[float, float, float], gap_mm: float) -> None:
        self.point = point
        self.gap_mm = gap_mm
        x, y, z = point
        super().__init__(
            f"strands touch near ({x:.3f}, {y:.3f}, {z:.3f}) mm (gap {gap_mm:.2e} mm): "
            "over/under is undecided there"
        )


# ---------------------------------------------------------------------------
# Values


@dataclass(frozen=True)
class Crossing:
    """One crossing of a projection.

    ``over`` and ``under`` are ``(segment, t)``: the crossing lies at ``t`` in
    ``[0, 1)`` along segment ``segment`` (from vertex ``segment`` to the next).
    ``sign`` is +1 for a right-handed crossing (see the module's conventions),
    ``gap_mm`` the depth by which the over-strand passes above the under-strand
    and ``point`` the midpoint of the two passages in 3D.
    """

    label: int
    over: tuple[int, float]
    under: tuple[int, float]
    sign: int
    gap_mm: float
    point: tuple[float, float, float]


@dataclass(frozen=True)
class Projection:
    """The crossings of a polyline seen along ``direction``.

    ``passages`` lists ``(label, over)`` in order along the curve from its first
    vertex; labels are numbered 1..k in order of first appearance and
    ``crossings[label - 1]`` describes crossing ``label``. ``touching`` holds
    the places where two strands touch (then the diagram is not a knot
    diagram and ``crossings`` may be incomplete).
    """

    direction: tuple[float, float, float]
    closed: bool
    segments: int
    crossings: tuple[Crossing, ...]
    passages: tuple[tuple[int, bool], ...]
    touching: tuple[tuple[tuple[float, float, float], float], ...] = ()

    @property
    def min_gap_mm(self) -> float:
        """The smallest depth gap at any crossing (``inf`` without crossings)."""
        gaps = [c.gap_mm for c in self.crossings] + [g for _, g in self.touching]
        return min(gaps, default=math.inf)

    def code(self) -> Code | None:
        """The signed Gauss code of the passages, or ``None`` without crossings."""
        if not self.passages:
            return None
        hand = {c.label: c.sign for c in self.crossings}
        return Code.from_entries(list(self.passages), handedness=hand, notation="curve")

    def pd(self) -> PD:
        """The PD code (KnotTheory convention) of the closed polyline."""
        if not self.closed:
            raise ValueError("a PD code needs a closed curve: close the string first")
        n2 = len(self.passages)
        where: dict[tuple[int, bool], int] = {p: i for i, p in enumerate(self.passages)}

        def enter(i: int) -> int:
            return i + 1

        def leave(i: int) -> int:
            return (i + 1) % n2 + 1

        out: PD = []
        for c in self.crossings:
            u = where[(c.label, False)]
            o = where[(c.label, True)]
            if c.sign > 0:
                out.append((enter(u), leave(o), leave(u), enter(o)))
            else:
                out.append((enter(u), enter(o), leave(u), leave(o)))
        return out


@dataclass(frozen=True)
class Verification:
    """The verdict of :func:`verify_curve`.

    ``knot_match``: the curve's invariant equals the expected knot's (or its
    mirror's, when ``chirality`` is ``"up to mirror"``). ``invariant``: which
    invariant was compared, with a short summary. ``gauss_match``: whether the
    projected Gauss code of the open string equals the given code up to
    relabelling (``None`` when no code was given). ``crossings``: crossings in
    the projection of the open string, closure excluded. ``min_separation_mm``:
    the smallest depth gap between the two strands at any of those crossings
    (``inf`` without crossings). ``mirror``: the curve matched only as the
    mirror image of the expected knot.
    """

    knot_match: bool
    invariant: str
    chirality: str
    gauss_match: bool | None
    crossings: int
    min_separation_mm: float
    mirror: bool

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (an infinite separation becomes ``None``)."""
        sep = self.min_separation_mm
        return {
            "knot_match": self.knot_match,
            "invariant": self.invariant,
            "chirality": self.chirality,
            "gauss_match": self.gauss_match,
            "crossings": self.crossings,
            "min_separation_mm": None if math.isinf(sep) else round(sep, 6),
            "mirror": self.mirror,
        }


# ---------------------------------------------------------------------------
# Input


def _clean(points: ArrayLike, closed: bool = False) -> FloatArray:
    """An (N, 3) float array without consecutive duplicates, or a ValueError."""
    arr = np.asarray(points, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"a curve is an (N, 3) array of points, not shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("a curve's coordinates must be finite numbers")
    if np.abs(arr).max(initial=0.0) > MAX_COORDINATE_MM:
        raise ValueError(f"a curve's coordinates must lie within {MAX_COORDINATE_MM:g} mm")
    if len(arr):
        # drop points that repeat the one before, up to a tolerance relative to the size
        extent = float(np.ptp(arr, axis=0).max()) if len(arr) > 1 else 0.0
        close = 1e-9 * max(extent, 1e-3)
        keep = [0]
        for i in range(1, len(arr)):
            if np.linalg.norm(arr[i] - arr[keep[-1]]) > close:
                keep.append(i)
        arr = arr[keep]
    if closed and len(arr) > 1 and np.array_equal(arr[0], arr[-1]):
        arr = arr[:-1]
    need = 3 if closed else 2
    if len(arr) < need:
        kind = "closed" if closed else "open"
        raise ValueError(
            f"a string needs at least {need} distinct points"
            if not closed
            else f"an {kind} curve needs at least {need} distinct points"
        )
    return arr


def clean_curve(points: ArrayLike) -> FloatArray:
    """An open curve as an (N, 3) array, points repeating the one before dropped."""
    return _clean(points)


def read_curve(path: str | Path) -> FloatArray:
    """Read an open string (S1 first) from a JSON or CSV file as an (N, 3) array.

    JSON: a list of ``[x, y, z]``, an object with ``"points"``, or a knotloom
    plan whose ``"string"`` object has ``"points"``. CSV: columns x, y, z, with
    an optional header. Consecutive duplicate points are dropped. Anything else
    is a :class:`~knotloom.errors.KnotInputError` with a one-line message.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise KnotInputError(f"cannot read curve file {p}: {exc}") from None
    stripped = text.lstrip()
    if p.suffix.lower() == ".json" or (p.suffix.lower() != ".csv" and stripped[:1] in "[{"):
        rows = _json_rows(text, p)
    else:
        rows = _csv_rows(text, p)
    try:
        arr = np.array(rows, dtype=np.float64)
    except (TypeError, ValueError):
        raise KnotInputError(f"{p.name}: every point must be three numbers x, y, z") from None
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise KnotInputError(f"{p.name}: every point must be three numbers x, y, z")
    if not np.all(np.isfinite(arr)):
        bad = int(np.nonzero(~np.all(np.isfinite(arr), axis=1))[0][0]) + 1
        raise KnotInputError(f"{p.name}: point {bad} is not finite (NaN or infinity)")
    try:
        return _clean(arr)
    except ValueError as error:
        raise KnotInputError(f"{p.name}: {error}") from None


def _json_rows(text: str, p: Path) -> list[Any]:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise KnotInputError(f"{p.name}: not valid JSON ({exc.msg}, line {exc.lineno})") from None
    if isinstance(data, dict):
        if isinstance(data.get("string"), dict) and "points" in data["string"]:
            data = data["string"]["points"]
        elif "points" in data:
            data = data["points"]
        else:
            raise KnotInputError(
                f'{p.name}: expected a list of [x, y, z], an object with "points", '
                'or a plan whose "string" has "points"'
            )
    if not isinstance(data, list):
        raise KnotInputError(f'{p.name}: "points" must be a list of [x, y, z]')
    for i, row in enumerate(data, start=1):
        if not isinstance(row, list) or len(row) != 3:
            raise KnotInputError(f"{p.name}: point {i} is not a list of three numbers [x, y, z]")
        if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in row):
            raise KnotInputError(f"{p.name}: point {i} has a coordinate that is not a number")
    if len(data) < 2:
        raise KnotInputError(f"{p.name}: a string needs at least 2 points, found {len(data)}")
    return data


def _csv_rows(text: str, p: Path) -> list[list[float]]:
    sample = [r for r in csv.reader(io.StringIO(text)) if any(c.strip() for c in r)]
    if not sample:
        raise KnotInputError(f"{p.name}: no points found")
    if len(sample[0]) == 1 and len(sample[0][0].split()) == 3:
        sample = [r[0].split() for r in sample]  # whitespace-separated
    rows: list[list[float]] = []
    for i, row in enumerate(sample, start=1):
        cells = [c.strip() for c in row]
        if len(cells) != 3:
            raise KnotInputError(f"{p.name}: line {i} has {len(cells)} columns, expected x, y, z")
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            if i == 1 and not any(_is_number(c) for c in cells):
                continue  # a header
            raise KnotInputError(f"{p.name}: line {i} has a value that is not a number") from None
    if len(rows) < 2:
        raise KnotInputError(f"{p.name}: a string needs at least 2 points, found {len(rows)}")
    return rows


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


# ---------------------------------------------------------------------------
# Closure


def close_over_the_top(points: ArrayLike) -> FloatArray:
    """Close an open string over the top; the first point is not repeated at the end.

    Each end rises steeply (50 to 1) and slightly outward to above everything:
    the tip to a level one extent above the highest point, S1 to half an extent
    higher still. (The rises lean away from the centroid, or away from each
    other when the two ends are close, so they never meet.) From the top of
    the tip's rise the closure runs out to a circle of radius four times the
    curve's extent (in a direction that keeps clear of S1's rise), climbs
    counter-clockwise along that circle to S1's level, and runs back in
    radially to the top of S1's rise. Every closure segment lies strictly above
    the curve except where it leaves the tip or arrives at S1: this is the long
    knot of the string, the same knot as closing it through the exterior cell.

    >>> curve = [[0, 0, 0], [10, 0, 1], [10, 10, 0]]
    >>> closed = close_over_the_top(curve)
    >>> closed.shape[1], bool(closed[3:, 2].min() > 1)
    (3, True)
    """
    pts = _clean(points)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    extent = float(np.max(hi - lo))
    centre = pts[:, :2].mean(axis=0)
    top, high = float(hi[2]) + extent, float(hi[2]) + 1.5 * extent
    radius = 4.0 * extent
    lean = 0.02 * extent
    s1, tip = pts[0, :2], pts[-1, :2]

    def outward(p: FloatArray) -> FloatArray:
        r = p - centre
        n = float(np.hypot(*r))
        return np.array([1.0, 0.0]) if n < 1e-9 * extent else r / n

    def to_circle(q: FloatArray, u: FloatArray) -> FloatArray:
        r = q - centre
        b = float(r @ u)
        return q + (-b + math.sqrt(b * b - float(r @ r) + radius * radius)) * u

    apart = tip - s1
    distance = float(np.hypot(*apart))
    if distance < 4 * lean:  # close ends lean away from each other
        if distance > 1e-9 * extent:
            w = apart / distance
        else:  # one end above the other: turn off the centroid's direction, which
            # a segment to the middle of a short string often shares
            w = np.array([[0.54030231, -0.84147098], [0.84147098, 0.54030231]]) @ outward(tip)
        u_tip, u_s1 = w, -w
    else:
        u_tip, u_s1 = outward(tip), outward(s1)
    q_tip, q_s1 = tip + lean * u_tip, s1 + lean * u_s1
    # the tip's run out, at the tip's level, must keep clear of S1's rise through that level
    heading = outward(q_tip)
    for k in sorted(range(-11, 13), key=abs):  # 15 degree turns, nearest first
        a = k * math.pi / 12
        u = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]) @ outward(q_tip)
        if _segments_apart(q_tip, to_circle(q_tip, u), s1, q_s1) > lean / 2:
            heading = u
            break
    far_tip = to_circle(q_tip, heading)
    far_s1 = to_circle(q_s1, outward(q_s1))
    a_tip = math.atan2(*(far_tip - centre)[::-1])
    span = (math.atan2(*(far_s1 - centre)[::-1]) - a_tip) % (2 * math.pi)
    steps = max(2, math.ceil(span / (math.pi / 16)))
    out = [np.r_[q_tip, top], np.r_[far_tip, top]]
    for k in range(1, steps):
        a = a_tip + span * k / steps
        ring = centre + radius * np.array([math.cos(a), math.sin(a)])
        out.append(np.r_[ring, top + (high - top) * k / steps])
    out += [np.r_[far_s1, high], np.r_[q_s1, high]]
    return np.vstack([pts, *out])


def _segments_apart(a: FloatArray, b: FloatArray, c: FloatArray, d: FloatArray) -> float:
    """The distance between plane segments ab and cd."""
    o1, o2 = _cross2(b - a, c - a), _cross2(b - a, d - a)
    o3, o4 = _cross2(d - c, a - c), _cross2(d - c, b - c)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return 0.0
    p = np.array([a, b, c, d])
    s = np.array([c, c, a, a])
    e = np.array([d, d, b, b])
    return float(_point_segment(p, s, e).min())


# ---------------------------------------------------------------------------
# Projection


def _frame(direction: Sequence[float]) -> FloatArray:
    """Rows e1, e2, v: orthonormal, right-handed (e1 x e2 = v), e1 close to x."""
    v = np.asarray(direction, dtype=np.float64)
    v = v / np.linalg.norm(v)
    e1 = np.array([1.0, 0.0, 0.0]) - v[0] * v
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(v, e1)
    return np.vstack([e1, e2, v])


def _cross2(a: FloatArray, b: FloatArray) -> FloatArray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _point_segment(p: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """Distances from points p to segments ab (row-wise, any dimension)."""
    d = b - a
    dd = np.einsum("ij,ij->i", d, d)
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * d), axis=1)


def _segment_distance(
    p1: FloatArray, q1: FloatArray, p2: FloatArray, q2: FloatArray
) -> tuple[float, FloatArray]:
    """The distance between 3D segments p1q1 and p2q2, and the midpoint of the
    closest pair of points."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = d1 @ d1, d2 @ d2, d2 @ r
    c, b = d1 @ r, d1 @ d2
    denom = a * e - b * b
    s = float(np.clip((b * f - c * e) / denom, 0.0, 1.0)) if denom > 1e-12 * a * e else 0.0
    t = (b * s + f) / e if e > 0 else 0.0
    if t < 0.0:
        t, s = 0.0, float(np.clip(-c / a, 0.0, 1.0)) if a > 0 else 0.0
    elif t > 1.0:
        t, s = 1.0, float(np.clip((b - c) / a, 0.0, 1.0)) if a > 0 else 0.0
    x1, x2 = p1 + s * d1, p2 + t * d2
    return float(np.linalg.norm(x1 - x2)), (x1 + x2) / 2


def _candidates(lo: FloatArray, hi: FloatArray, closed: bool) -> tuple[NDArray[Any], NDArray[Any]]:
    """Pairs i < j of non-adjacent segments whose bounding boxes overlap."""
    m = len(lo)
    step = max(1, _CHUNK // max(m, 1))
    found_i, found_j = [], []
    for s in range(0, m - 2, step):
        e = min(m - 2, s + step)
        cols = slice(s + 2, m)
        ov = (lo[s:e, None, 0] <= hi[None, cols, 0]) & (hi[s:e, None, 0] >= lo[None, cols, 0])
        ov &= (lo[s:e, None, 1] <= hi[None, cols, 1]) & (hi[s:e, None, 1] >= lo[None, cols, 1])
        i = np.arange(s, e)[:, None]
        j = np.arange(s + 2, m)[None, :]
        ov &= j >= i + 2
        if closed and s == 0:
            ov[0, m - 1 - (s + 2)] = False  # the last segment is adjacent to the first
        ii, jj = np.nonzero(ov)
        found_i.append(ii + s)
        found_j.append(jj + s + 2)
    if not found_i:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    return np.concatenate(found_i), np.concatenate(found_j)


def _try_projection(
    pts: FloatArray, closed: bool, direction: tuple[float, float, float], offset: FloatArray
) -> Projection | str:
    """The projection along ``direction``, or a string saying why it is degenerate."""
    frame = _frame(direction)
    q = pts @ frame.T  # columns: e1, e2, depth
    scale = max(1.0, float(np.max(np.abs(pts))))
    tol = _REL_TOL * scale
    touch = max(TOUCH_MM, 1e-12 * scale)
    end = np.roll(np.arange(len(pts)), -1) if closed else np.arange(1, len(pts))
    start = np.arange(len(end))
    a2, b2 = q[start, :2], q[end, :2]
    a3, b3 = pts[start], pts[end]
    d2 = b2 - a2
    m = len(start)
    length = np.hypot(d2[:, 0], d2[:, 1])
    if np.any(length < tol):
        return "a segment is seen end-on"

    touching: list[tuple[tuple[float, float, float], float]] = []

    def touched(i: int, j: int) -> bool:
        gap, mid = _segment_distance(a3[i], b3[i], a3[j], b3[j])
        if gap < touch:
            mid = mid + offset
            touching.append(((float(mid[0]), float(mid[1]), float(mid[2])), gap))
            return True
        return False

    # neighbours folding back onto each other
    k = np.arange(m - 1) if not closed else np.arange(m)
    nxt = (k + 1) % m
    fold = (_point_segment(a2[k], a2[nxt], b2[nxt]) < tol) | (
        _point_segment(b2[nxt], a2[k], b2[k]) < tol
    )
    degenerate = ""
    for i in np.nonzero(fold)[0]:
        if not touched(int(k[i]), int(nxt[i])):
            degenerate = "two consecutive segments overlap in the projection"

    lo = np.minimum(a2, b2) - tol
    hi = np.maximum(a2, b2) + tol
    ci, cj = _candidates(lo, hi, closed)
    p1, q1, p2, q2 = a2[ci], b2[ci], a2[cj], b2[cj]
    near = np.minimum.reduce(
        [
            _point_segment(p2, p1, q1),
            _point_segment(q2, p1, q1),
            _point_segment(p1, p2, q2),
            _point_segment(q1, p2, q2),
        ]
    )
    for i, j in zip(ci[near < tol], cj[near < tol], strict=True):
        if not touched(int(i), int(j)):
            degenerate = "a crossing is at a vertex or two segments overlap"
    if degenerate and not touching:
        return degenerate
    r1, r2 = q1 - p1, q2 - p2
    o1, o2 = _cross2(r1, p2 - p1), _cross2(r1, q2 - p1)
    o3, o4 = _cross2(r2, p1 - p2), _cross2(r2, q1 - p2)
    len1, len2 = length[ci], length[cj]
    on_line = np.minimum(np.minimum(abs(o1), abs(o2)) / len1, np.minimum(abs(o3), abs(o4)) / len2)
    hit = (near >= tol) & (on_line >= tol) & (o1 * o2 < 0) & (o3 * o4 < 0)
    ci, cj, r1, r2 = ci[hit], cj[hit], r1[hit], r2[hit]
    w = p2[hit] - p1[hit]
    denom = _cross2(r1, r2)
    t = _cross2(w, r2) / denom
    u = _cross2(w, r1) / denom
    x1 = a3[ci] + t[:, None] * (b3[ci] - a3[ci])
    x2 = a3[cj] + u[:, None] * (b3[cj] - a3[cj])
    gap = (x1 - x2) @ frame[2]

    mids = (x1 + x2) / 2 + offset
    for n in np.nonzero(np.abs(gap) < touch)[0]:
        touching.append(
            ((float(mids[n, 0]), float(mids[n, 1]), float(mids[n, 2])), float(abs(gap[n])))
        )

    # two crossings at one place along a segment: their order is undecided
    seg = np.concatenate([ci, cj])
    par = np.concatenate([t, u])
    order = np.lexsort((par, seg))
    seg, par = seg[order], par[order]
    same = (seg[1:] == seg[:-1]) & ((par[1:] - par[:-1]) * length[seg[1:]] < tol)
    if np.any(same) and not touching:
        return "two crossings at the same place of a segment"

    crossings: list[tuple[tuple[int, float], tuple[int, float], int, float, FloatArray]] = []
    for n in range(len(ci)):
        g = float(gap[n])
        one, two = (int(ci[n]), float(t[n])), (int(cj[n]), float(u[n]))
        over, under, d_over, d_under = (
            (one, two, r1[n], r2[n]) if g > 0 else (two, one, r2[n], r1[n])
        )
        sign = 1 if _cross2(d_over, d_under) > 0 else -1
        crossings.append((over, under, sign, abs(g), mids[n]))
    return _assemble(crossings, tuple(touching), closed, m, direction)


def _assemble(
    raw: list[tuple[tuple[int, float], tuple[int, float], int, float, FloatArray]],
    touching: tuple[tuple[tuple[float, float, float], float], ...],
    closed: bool,
    segments: int,
    direction: tuple[float, float, float],
) -> Projection:
    walk = sorted(
        [(raw[n][0], n, True) for n in range(len(raw))]
        + [(raw[n][1], n, False) for n in range(len(raw))]
    )
    label: dict[int, int] = {}
    for _, n, _ in walk:
        label.setdefault(n, len(label) + 1)
    crossings = sorted(
        (
            Crossing(
                label=label[n],
                over=over,
                under=under,
                sign=sign,
                gap_mm=gap,
                point=(float(mid[0]), float(mid[1]), float(mid[2])),
            )
            for n, (over, under, sign, gap, mid) in enumerate(raw)
        ),
        key=lambda c: c.label,
    )
    return Projection(
        direction=direction,
        closed=closed,
        segments=segments,
        crossings=tuple(crossings),
        passages=tuple((label[n], over) for _, n, over in walk),
        touching=touching,
    )


def project_curve(points: ArrayLike, closed: bool) -> Projection:
    """The crossings of the curve seen along the first generic view direction in
    :data:`TILTS` (each within one degree of straight down).

    A direction is rejected, and the next one tried, when a crossing falls at
    or extremely near a vertex, two segments overlap, two crossings share a
    place on a segment, or a segment is seen end-on. Strands that touch in 3D
    (closer than :data:`TOUCH_MM`) are recorded in ``touching`` whatever the
    direction. A ``ValueError`` is raised only when every direction fails.

    >>> square = [[0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 0]]
    >>> project_curve(square, closed=True).crossings
    ()
    """
    pts = _clean(points, closed)
    offset = pts.mean(axis=0)  # work near the origin, report in the curve's coordinates
    pts = pts - offset
    reasons = []
    for direction in TILTS:
        result = _try_projection(pts, closed, direction, offset)
        if isinstance(result, Projection):
            return result
        reasons.append(result)
    raise ValueError(
        f"no generic projection among {len(TILTS)} view directions ({reasons[0]}); "
        "the curve may overlap itself"
    )


def curve_code(points: ArrayLike, closed: bool) -> Code | None:
    """The signed Gauss code of the curve's projection, from its first point.

    Labels are 1..k in order of first appearance; ``handedness`` holds each
    crossing's sign (+1 when, looking along the over-strand, the under-strand
    passes from right to left). ``None`` when the projection has no crossings.
    Raises :class:`StrandsTouch` when two strands touch at a crossing.

    >>> print(curve_code([[0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 0]], closed=True))
    None
    """
    proj = project_curve(points, closed)
    _raise_touching(proj)
    return proj.code()


def curve_pd(points: ArrayLike) -> PD:
    """The PD code (KnotTheory convention) of the open string closed over the top.

    ``knotloom.notation.from_pd`` reads it back to
    ``curve_code(close_over_the_top(points), closed=True)`` and
    ``spherogram.Link`` accepts it; the unknot's PD code may be empty.
    """
    proj = project_curve(close_over_the_top(points), closed=True)
    _raise_touching(proj)
    return proj.pd()


def _raise_touching(proj: Projection) -> None:
    if proj.touching:
        point, gap = min(proj.touching, key=lambda item: item[1])
        raise StrandsTouch(point, gap)


# ---------------------------------------------------------------------------
# Invariants

_UNKNOT_HFK: dict[str, Any] = {
    "L_space_knot": True,
    "epsilon": 0,
    "fibered": True,
    "modulus": 2,
    "nu": 0,
    "ranks": {(0, 0): 1},
    "seifert_genus": 0,
    "tau": 0,
    "total_rank": 1,
}


def _pd_key(pd: Sequence[Sequence[int]]) -> tuple[tuple[int, int, int, int], ...]:
    key = []
    for x in pd:
        if len(x) != 4:
            raise ValueError(f"malformed PD code: {list(x)} is not a crossing X[a,b,c,d]")
        a, b, c, d = (int(v) for v in x)
        key.append((a, b, c, d))
    return tuple(key)


@lru_cache(maxsize=4096)
def _hfk(key: tuple[tuple[int, int, int, int], ...]) -> dict[str, Any]:
    if not key:
        return _UNKNOT_HFK
    import spherogram

    link = spherogram.Link([list(x) for x in key])
    if len(link.link_components) != 1:
        raise ValueError("the PD code is a link of several components, not a knot")
    link.simplify("global")  # the HFK program refuses diagrams with a reducible kink
    if not link.crossings:
        return _UNKNOT_HFK
    return dict(link.knot_floer_homology())


def knot_floer_homology(pd: Sequence[Sequence[int]]) -> dict[str, Any]:
    """Knot Floer homology of the knot of a PD code, as spherogram computes it.

    The keys include ``ranks`` (see :func:`knot_floer`), ``total_rank``,
    ``seifert_genus``, ``tau`` and ``fibered``. The diagram is simplified first;
    the empty PD code is the unknot.
    """
    hfk = _hfk(_pd_key(pd))
    return {**hfk, "ranks": dict(hfk["ranks"])}


def knot_floer(pd: Sequence[Sequence[int]]) -> dict[tuple[int, int], int]:
    """The ranks of knot Floer homology: ``(Alexander grading a, Maslov grading m)``
    -> rank of HFK-hat in that bigrading. They detect the genus (the largest
    ``a`` with a nonzero rank) and distinguish a chiral knot from its mirror.

    >>> knot_floer([])
    {(0, 0): 1}
    """
    return dict(_hfk(_pd_key(pd))["ranks"])


def mirror_ranks(ranks: Mapping[tuple[int, int], int]) -> dict[tuple[int, int], int]:
    """The knot Floer ranks of the mirror image: ``(a, m) -> (-a, -m)``.

    >>> mirror_ranks({(-1, -2): 1, (0, -1): 1, (1, 0): 1})
    {(1, 2): 1, (0, 1): 1, (-1, 0): 1}
    """
    return {(-a, -m): r for (a, m), r in ranks.items()}


def floer_summary(hfk: Mapping[str, Any]) -> str:
    """A short summary of a :func:`knot_floer_homology` result.

    >>> floer_summary(knot_floer_homology([]))
    'rank 1, genus 0, tau 0'
    """
    return f"rank {hfk['total_rank']}, genus {hfk['seifert_genus']}, tau {hfk['tau']}"


# ---------------------------------------------------------------------------
# Verification


def _signs_in_order(passages: Sequence[tuple[int, bool]], sign: Mapping[int, int]) -> list[int]:
    """Crossing signs in order of each crossing's first passage."""
    seen: list[int] = []
    for label, _ in passages:
        if label not in seen:
            seen.append(label)
    return [sign[label] for label in seen]


def verify_curve(
    points: ArrayLike,
    pd: Sequence[Sequence[int]],
    code: Code | None = None,
    exact: bool = True,
) -> Verification:
    """Check that the open string ``points`` (S1 first, shape (N, 3), mm) is the
    knot of the PD code ``pd`` (KnotTheory convention, empty for the unknot).

    The string is closed over the top and its knot Floer ranks are compared with
    the expected knot's: equal when ``exact``, otherwise equal or equal to the
    mirror's. Equal ranks are strong evidence, not a proof (knot Floer homology
    is not a complete invariant). When ``code`` is given, the Gauss code of the
    open string's own projection (closure excluded) is compared with it up to
    relabelling of the crossings, over/under only (no rotation, no mirror,
    handedness ignored). Strands that touch make the verdict negative and are
    reported in ``invariant``, not decided.
    """
    pts = _clean(points)
    key = _pd_key(pd)
    chirality = "exact" if exact else "up to mirror"
    proj = project_curve(close_over_the_top(pts), closed=True)
    open_segments = len(pts) - 1
    own = [c for c in proj.crossings if c.over[0] < open_segments and c.under[0] < open_segments]
    own_labels = {c.label for c in own}
    min_sep = min((c.gap_mm for c in own), default=math.inf)
    if proj.touching:
        point, gap = min(proj.touching, key=lambda item: item[1])
        return Verification(
            knot_match=False,
            invariant=f"knot Floer homology: undecided, {StrandsTouch(point, gap)}",
            chirality=chirality,
            gauss_match=None if code is None else False,
            crossings=len(own),
            min_separation_mm=min(min_sep, gap),
            mirror=False,
        )
    gauss_match = None
    signs_match = False
    if code is not None:
        passages = [(lab, over) for lab, over in proj.passages if lab in own_labels]
        mine = canonical(Code.from_entries(passages)) if passages else ()
        gauss_match = mine == canonical(code)
        if gauss_match and code.handedness is not None:
            sign = {c.label: c.sign for c in own}
            found_signs = _signs_in_order(passages, sign)
            wanted = _signs_in_order(code.entries(), dict(enumerate(code.handedness, start=1)))
            signs_match = found_signs == wanted
    expected = _hfk(key)
    found = _hfk(_pd_key(proj.pd()))
    same = found["ranks"] == expected["ranks"]
    mirrored = not same and found["ranks"] == mirror_ranks(expected["ranks"])
    summary = f"knot Floer homology: {floer_summary(found)}"
    if not same and not mirrored:
        summary += f" (expected {floer_summary(expected)})"
    elif mirrored:
        summary += " (the mirror image of the expected knot)"
    if exact and key and expected["ranks"] == mirror_ranks(expected["ranks"]):
        # these ranks cannot tell the knot from its mirror: only the signed code can
        if signs_match:
            summary += "; chirality from the crossing signs of the matching code"
        else:
            chirality = "up to mirror"
            summary += "; it cannot tell this knot from its mirror image"
    return Verification(
        knot_match=same or (mirrored and not exact),
        invariant=summary,
        chirality=chirality,
        gauss_match=gauss_match,
        crossings=len(own),
        min_separation_mm=min_sep,
        mirror=mirrored,
    )
