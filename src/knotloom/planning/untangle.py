"""Untangling a loose knot by re-configuring it with a rod, then one pull (paper §4).

For the string as it lies (a 3D centreline from its fixed end to its tip), each
pull does, step by step:

1. take the Gauss code of the curve's own projection and run WEAVE from the
   tip: the first weaving sequence, and everything before it from the tip, is
   what this pull removes;
2. choose the side of the string closer to the boundary (the side whose cells
   along that stretch reach the exterior most often, then the smaller cells);
3. take the cells on that side in order from the tip up to the last weft
   crossing, and the largest inscribed circle of each (shapely);
4. put a vertical vector at each centre: up where the string, going in from
   the tip, changes from under to over, down otherwise; the rod traces the
   vectors' ends, which aligns the weft crossings;
5. grasp the string between the last weft crossing and the next crossing, and
   pull along the rod's direction.

After a pull the stretch from the grasp to the tip is out of the knot; what
is left is the string up to the grasp, whose knot type (closed over the top)
is computed and named. Pulls go on until that is the unknot.

>>> from knotloom.knots.notation import read_knot
>>> from knotloom.planning.pipeline import plan
>>> u = untangle(plan(read_knot("double-coin")).shape.array)
>>> [p.remaining_knot for p in u.pulls]
['0_1']
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import shapely

from knotloom import schema
from knotloom.geometry import direction_at_parameter, point_at_parameter
from knotloom.knots.code import Code
from knotloom.knots.identify import UNKNOT, identify
from knotloom.knots.weave import weave
from knotloom.verify.curves import clean_curve
from knotloom.verify.projection import curve_pd, project_curve

__all__ = ["CellPolygon", "Circle", "Pull", "Untangle", "Vector", "untangle"]


@dataclass(frozen=True)
class CellPolygon:
    label: str
    polygon: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class Circle:
    cell: str
    centre: tuple[float, float]
    radius: float


@dataclass(frozen=True)
class Vector:
    point: tuple[float, float, float]
    direction: int  # +1 up, -1 down


@dataclass(frozen=True)
class Pull:
    """One re-configuration and pull; ``points`` is the string before it."""

    points: tuple[tuple[float, float, float], ...]
    code: Code
    crossings: tuple[int, ...]  # removed by this pull (the code's labels)
    side: str
    cells: tuple[CellPolygon, ...]
    circles: tuple[Circle, ...]
    vectors: tuple[Vector, ...]
    rod_path: tuple[tuple[float, float, float], ...]
    grasp: tuple[float, float, float]
    pull_start: tuple[float, float, float]
    pull_end: tuple[float, float, float]
    remaining: tuple[tuple[float, float, float], ...]
    remaining_code: Code | None
    remaining_knot: str

    def to_json(self) -> dict[str, object]:
        def r(p: tuple[float, ...]) -> list[float]:
            return [round(float(v), 3) for v in p]

        def code_json(code: Code | None) -> list[list[object]]:
            if code is None:
                return []
            return [[lab, "+" if over else "-"] for lab, over in code.entries()]

        return {
            "crossings": list(self.crossings),
            "side": self.side,
            "cells": [{"label": c.label, "polygon": [r(p) for p in c.polygon]} for c in self.cells],
            "circles": [
                {"cell": c.cell, "centre": r(c.centre), "radius": round(c.radius, 3)}
                for c in self.circles
            ],
            "vectors": [{"point": r(v.point), "direction": v.direction} for v in self.vectors],
            "rod_path": [r(p) for p in self.rod_path],
            "grasp": r(self.grasp),
            "pull": {"start": r(self.pull_start), "end": r(self.pull_end)},
            "code": code_json(self.code),
            "remaining_code": code_json(self.remaining_code),
            "remaining_knot": self.remaining_knot,
        }


@dataclass(frozen=True)
class Untangle:
    """The pulls that untie a string, in order; the last leaves the unknot."""

    start_knot: str
    pulls: tuple[Pull, ...]

    @property
    def untied(self) -> bool:
        return not self.pulls or self.pulls[-1].remaining_knot == UNKNOT

    def to_json(self) -> dict[str, object]:
        return {
            "schema": schema.UNTANGLE,
            "start_knot": self.start_knot,
            "untied": self.untied,
            "pulls": [p.to_json() for p in self.pulls],
        }


def untangle(points: np.ndarray, diameter: float = 4.0, max_pulls: int = 32) -> Untangle:
    """Plan the pulls that untie the open string ``points`` (S1 first, mm)."""
    pts = clean_curve(points)
    start = identify(curve_pd(pts))
    pulls: list[Pull] = []
    knot = start
    while knot != UNKNOT and len(pulls) < max_pulls:
        pull = _pull(pts, diameter)
        if pull is None:
            break
        pulls.append(pull)
        pts, knot = np.asarray(pull.remaining), pull.remaining_knot
    return Untangle(start, tuple(pulls))


def _pull(pts: np.ndarray, diameter: float) -> Pull | None:
    proj = project_curve(pts, closed=False)
    code = proj.code()
    if code is None:
        return None
    # the curve parameter (segment + t) of every passage, in order along the string
    where = [
        proj.crossings[label - 1].over if over else proj.crossings[label - 1].under
        for label, over in proj.passages
    ]
    param = [seg + t for seg, t in where]
    w = weave(code, "right")
    last_removal = {label: i for i, label in enumerate(code.labels)}
    removed = list(w.weaving_sequences[0]) if w.weaving_sequences else [w.kink]
    far = min(last_removal[c] for c in removed)  # the passage where the pull's stretch ends
    # every crossing met from the tip back to there goes with this pull
    gone = tuple(
        dict.fromkeys(
            code.labels[i]
            for i in range(len(code.labels) - 1, far - 1, -1)
            if last_removal[code.labels[i]] >= far
        )
    )
    u_far = param[far]
    u_prev = param[far - 1] if far > 0 else 0.0
    u_grasp = (u_prev + u_far) / 2
    grasp = point_at_parameter(pts, u_grasp)

    xy = pts[:, :2]
    polygons = _cells(xy)
    labels = [chr(ord("A") + i) if i < 26 else f"C{i}" for i in range(len(polygons))]
    stops = [len(pts) - 1.0] + [param[i] for i in range(len(param) - 1, far - 1, -1)]
    over_at = {param[i]: code.over[i] for i in range(len(param))}
    extent = float(np.ptp(xy, axis=0).max())
    chosen = None
    for side in ("left", "right"):
        hits = []
        for a, b in itertools.pairwise(stops):
            mid = (a + b) / 2
            p, d = point_at_parameter(pts, mid)[:2], direction_at_parameter(pts[:, :2], mid)
            normal = np.array([-d[1], d[0]]) * (1 if side == "left" else -1)
            probe = shapely.Point(*(np.asarray(p) + 0.01 * extent * normal))
            cell = next((i for i, poly in enumerate(polygons) if poly.contains(probe)), None)
            near, away = over_at.get(a), over_at[b]
            up = away and not near  # going in from the tip: under (or the tip) to over
            hits.append((cell, 1 if up else -1, mid))
        outside = sum(1 for c, _, _ in hits if c is None)
        area = sum(polygons[c].area for c, _, _ in hits if c is not None)
        if chosen is None or (outside, -area) > (chosen[0], -chosen[1]):
            chosen = (outside, area, side, hits)
    assert chosen is not None
    _, _, side, hits = chosen

    cells: list[CellPolygon] = []
    circles: list[Circle] = []
    vectors: list[Vector] = []
    rod: list[tuple[float, float, float]] = []
    lift = 3 * diameter
    for cell, direction, mid in hits:
        if cell is None or any(c.label == labels[cell] for c in cells):
            continue
        poly = polygons[cell]
        corners = tuple((float(x), float(y)) for x, y in poly.exterior.coords[:-1])
        cells.append(CellPolygon(labels[cell], corners))
        radius_line = shapely.maximum_inscribed_circle(poly)
        (cx, cy), edge = radius_line.coords[0], radius_line.coords[1]
        circles.append(Circle(labels[cell], (cx, cy), float(np.hypot(edge[0] - cx, edge[1] - cy))))
        z = float(point_at_parameter(pts, mid)[2])
        vectors.append(Vector((cx, cy, z), direction))
        rod.append((cx, cy, z + direction * lift))
    tail = pts[int(np.floor(u_grasp)) + 1 :]
    tail_length = float(np.linalg.norm(np.diff(np.vstack([grasp, tail]), axis=0), axis=1).sum())
    # away from the tip: the pull draws the tail back out of its cells the way it
    # went in (pulling toward the tip drags the grasped loop across the knot)
    if len(rod) >= 2:
        along = np.array(rod[-1][:2]) - np.array(rod[0][:2])
    else:
        along = np.asarray(grasp[:2]) - pts[-1][:2]
    along = along / max(np.linalg.norm(along), 1e-12)
    # the grasp pulls a bight: each of its two legs gives about half the hand's
    # travel, so the tail comes out only after twice its own length
    pull_end = np.asarray(grasp) + 2 * tail_length * np.array([along[0], along[1], 0.0])
    remaining = np.vstack([pts[: int(np.floor(u_grasp)) + 1], grasp])
    rem_proj = project_curve(remaining, closed=False)
    return Pull(
        points=tuple(_point(p) for p in pts),
        code=code,
        crossings=gone,
        side=side,
        cells=tuple(cells),
        circles=tuple(circles),
        vectors=tuple(vectors),
        rod_path=tuple(rod),
        grasp=_point(grasp),
        pull_start=_point(grasp),
        pull_end=_point(pull_end),
        remaining=tuple(_point(p) for p in remaining),
        remaining_code=rem_proj.code(),
        remaining_knot=identify(curve_pd(remaining)),
    )


def _cells(xy: np.ndarray) -> list[shapely.Polygon]:
    """The bounded faces of the projected string (its interior cells)."""
    noded = shapely.node(shapely.LineString(xy))
    faces = shapely.polygonize(list(noded.geoms)).geoms
    return [f for f in faces if isinstance(f, shapely.Polygon)]  # all are; the stubs say less


def _point(p: np.ndarray) -> tuple[float, float, float]:
    return (float(p[0]), float(p[1]), float(p[2]))
