"""Curves in: reading, cleaning and closing a 3D string over the top."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from knotloom.errors import KnotInputError
from knotloom.files import parse_json, read_text
from knotloom.verify.primitives import FloatArray, _segments_apart

__all__ = ["MAX_COORDINATE_MM", "clean_curve", "close_over_the_top", "read_curve"]

MAX_COORDINATE_MM = 1e7
"""Coordinates beyond 10 km are taken as a mistake, not a knot."""


# ---------------------------------------------------------------------------
# Input


def _clean(points: ArrayLike, closed: bool = False) -> FloatArray:
    """An (N, 3) float array without consecutive duplicates, or a ValueError."""
    arr = np.asarray(points, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise KnotInputError(f"a curve is an (N, 3) array of points, not shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise KnotInputError("a curve's coordinates must be finite numbers")
    if np.abs(arr).max(initial=0.0) > MAX_COORDINATE_MM:
        raise KnotInputError(f"a curve's coordinates must lie within {MAX_COORDINATE_MM:g} mm")
    if len(arr):
        # drop points that repeat the one before, up to a tolerance relative to the size
        extent = float(np.ptp(arr, axis=0).max()) if len(arr) > 1 else 0.0
        close = 1e-9 * max(extent, 1e-3)
        steps = np.linalg.norm(np.diff(arr, axis=0), axis=1)
        if not np.all(steps > close):  # else every point is kept, as the loop would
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
        raise KnotInputError(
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
    is a :class:`~knotloom.errors.KnotInputError` with a one-line message: a
    device or FIFO, a file over :data:`~knotloom.files.MAX_FILE_BYTES`, text
    that is not UTF-8, JSON nested too deep, numbers beyond float range.
    """
    p = Path(path)
    text = read_text(p, "curve file")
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
    data = parse_json(text, p.name)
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
    try:
        sample = [r for r in csv.reader(io.StringIO(text)) if any(c.strip() for c in r)]
    except csv.Error as error:  # a field over the csv module's size limit, a NUL
        raise KnotInputError(f"{p.name}: not a CSV file of points ({error})") from None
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
            if not all(c.isascii() for c in cells):  # float() reads Arabic-Indic digits
                raise ValueError(cells)
            rows.append([float(c) for c in cells])
        except ValueError:
            if i == 1 and not any(_is_number(c) for c in cells):
                continue  # a header
            raise KnotInputError(f"{p.name}: line {i} has a value that is not a number") from None
    if len(rows) < 2:
        raise KnotInputError(f"{p.name}: a string needs at least 2 points, found {len(rows)}")
    return rows


def _is_number(text: str) -> bool:
    if not text.isascii():
        return False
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
