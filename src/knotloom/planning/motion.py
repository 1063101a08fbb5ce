"""The tying motion plan: lay the warp, re-grasp, one weft pass per
weaving sequence (paper §3.3-3.4), in millimetres, for an arm with no vision.

Tying runs WEAVE backwards: the string is laid from the fixed end S1, and the
weaving sequence removed last is made first. Each weaving sequence is made by
one pass of the tip along its weft line, after one re-grasp (Lemma 3 says one
is needed): straight, or, where the line is a polyline, from corner to corner
round the rods there (the trailing string wraps them under the hand's
tension), the tip passing over its own trail where the line crosses itself,
or under a stretch of it that the pass laid high on a support.
Laying the warp needs no re-grasp when every warp crossing is laid under
first (Lemma 2). Where it is laid over first, the strand laid first rests on a
support at its planned height, and the warp passes the tip under it as a weft
pass goes under the shed: the arm, linked with the string from then on, is
freed by the re-grasp every stretch of warp ends with (before the next pass),
so Lemma 3's argument holds and no re-grasp is added. Every gripper path is
checked against the rods, the supports and the strands already laid.

>>> from knotloom.knots.notation import read_knot
>>> from knotloom.planning.pipeline import plan
>>> from knotloom.planning.fixtures import fixtures
>>> m = motion(fixtures(plan(read_knot("double-coin")).shape))
>>> [p.kind for p in m.phases], m.regrasps, m.clear
(['lay_warp', 'kink', 'lay_warp', 'regrasp', 'weave'], 1, True)
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from knotloom.geometry import arc_lengths, densify, point_along, point_segment_distances
from knotloom.knots.realisable import passes_under
from knotloom.knots.weave import laid_over_first
from knotloom.planning.fixtures import Fixtures

__all__ = ["SAFE_MM", "MotionPlan", "Phase", "PhaseKind", "motion", "one_by_one_regrasps"]

PhaseKind = Literal["lay_warp", "kink", "regrasp", "weave"]
"""What a phase of the motion plan does."""

SAFE_MM = 30.0  # how far above everything the arm travels between grasps


@dataclass(frozen=True)
class Phase:
    """One step of the motion: the gripper's waypoints and what the step needs."""

    kind: PhaseKind
    waypoints: tuple[tuple[float, float, float], ...]
    crossings: tuple[int, ...] = ()  # crossings made in this step
    rods: tuple[int, ...] = ()  # fixtures the string goes round, in order
    sequence: int | None = None  # the weaving sequence (1 the first removed)
    straight: bool = True
    note: str = ""
    span: tuple[int, int] = (0, 0)  # the stretch of the wrapped path it lays or pulls
    polyline: bool = False  # a weft pass from corner to corner of a polyline line
    # a polyline pass: how far the wrapped path is laid when the hand is at each waypoint
    trail: tuple[int, ...] = ()

    def to_json(self, user: Callable[[int], int | str]) -> dict[str, object]:
        out: dict[str, object] = {
            "kind": self.kind,
            "waypoints": [[round(v, 3) for v in p] for p in self.waypoints],
        }
        if self.crossings:
            out["crossings"] = [user(c) for c in self.crossings]
        if self.kind in ("lay_warp", "kink"):
            out["rods"] = list(self.rods)
            out["heights"] = [
                round(p[2], 3) for p in self.waypoints[:: max(1, len(self.waypoints) // 8)]
            ]
        if self.kind == "weave":
            start, end = np.array(self.waypoints[0]), np.array(self.waypoints[-1])
            d = end - start
            out |= {
                "sequence": self.sequence,
                "start": [round(v, 3) for v in start],
                "end": [round(v, 3) for v in end],
                "direction": [round(v, 6) for v in d / np.linalg.norm(d)],
                "height": round(float(start[2]), 3),
                "straight": self.straight,
            }
        if self.note:
            out["note"] = self.note
        return out


@dataclass(frozen=True)
class MotionPlan:
    """The phases in order, and the re-grasp counts to compare."""

    phases: tuple[Phase, ...]
    naive_regrasps: int
    one_by_one_regrasps: int
    collisions: tuple[str, ...]

    @property
    def regrasps(self) -> int:
        return sum(1 for p in self.phases if p.kind == "regrasp")

    @property
    def clear(self) -> bool:
        """True when no gripper path passes through a rod, a support or a laid strand."""
        return not self.collisions


def one_by_one_regrasps(fix: Fixtures) -> int:
    """Re-grasps of a plan that lays the string from S1 and arranges crossings one
    by one: one each time the tip must pass under a strand already laid."""
    return len(laid_over_first(fix.shape.layout.weave.code))


def motion(fix: Fixtures) -> MotionPlan:
    """The tying phases for the wrapped string of ``fix``."""
    lay = fix.shape.layout
    w = lay.weave
    path = fix.array
    at = fix.passage_points()  # path index of each passage
    last = {label: p for p, label in enumerate(w.code.labels)}
    top = max([float(path[:, 2].max())] + [f.height for f in fix.items]) + SAFE_MM
    lines = {line.sequence: (k, line) for k, line in enumerate(lay.weft_lines)}
    phases: list[Phase] = []
    cursor = 0
    for i in reversed(range(len(w.weaving_sequences))):
        seq = w.weaving_sequences[i]
        start = at[last[seq[-1]]]
        stop = len(path) - 1 if i == 0 else at[last[seq[0]]]
        phases += _lay(fix, cursor, start, at)
        k, line = lines.get(i, (-1, None))
        # straight in 3D: one segment for the hand; otherwise it follows the string
        straight = line is not None and line.complete and k in fix.shape.straight_lines
        polyline = line is not None and line.complete and line.kind == "polyline"
        if line is not None:
            start = fix.path_index[line.first]
            stop = fix.path_index[line.last]
        # the tip is passed under the line's first crossing and grasped again in the open,
        # half a pitch on, where no strand lies above it (Lemma 3's re-grasp)
        grasp, after = _clear_point(fix, start, len(path) - 1)
        if after > stop:  # a line of one crossing: the pass draws the tip a pitch on
            stop = _along(path, start, len(path) - 1, lay.pitch)[1]
            straight = polyline = False
        phases.append(
            Phase(
                "regrasp",
                _over_the_top(_clear_point(fix, start, 0)[0], grasp, top),
                sequence=i + 1,
                note="pass the tip under the line's first crossing, travel above everything, "
                "grasp it again half a pitch on",
                span=(start, start),
            )
        )
        trail: tuple[int, ...] = ()
        if polyline:
            assert line is not None
            # the hand turns at the layout's corners, outside the rods; where the pieces
            # between them are not straight in 3D it also passes each crossing at its height
            if k in fix.shape.polyline_lines:
                inner: tuple[int, ...] = lay.corners(line)[1:-1]
            else:
                inner = tuple(range(line.first + 1, line.last))
            bends = [c for c in inner if fix.path_index[c] >= after]
            shape = fix.shape.array
            waypoints = (
                tuple(grasp),
                *(tuple(shape[c]) for c in bends),
                tuple(path[stop]),
            )
            trail = (after - 1, *(fix.path_index[c] for c in bends), stop)
        elif straight:
            waypoints = (tuple(grasp), tuple(path[stop]))
        else:
            waypoints = (tuple(grasp), *(tuple(p) for p in path[after : stop + 1]))
        phases.append(
            Phase(
                "weave",
                waypoints,
                crossings=seq,
                sequence=i + 1,
                straight=straight,
                span=(start, stop),
                polyline=polyline,
                trail=trail,
            )
        )
        cursor = stop
    phases += _lay(fix, cursor, len(path) - 1, at)
    phases = _mark_kink(phases, fix, at)
    return MotionPlan(
        tuple(p for p in phases if len(p.waypoints) > 1 or p.kind != "lay_warp"),
        w.naive_regrasps,
        one_by_one_regrasps(fix),
        tuple(_collisions(fix, phases)),
    )


def _lay(fix: Fixtures, begin: int, end: int, at: list[int]) -> list[Phase]:
    """Lay the string from path index ``begin`` to ``end``."""
    return [_lay_phase(fix, begin, end, at)] if end > begin else []


def _lay_phase(fix: Fixtures, a: int, b: int, at: list[int]) -> Phase:
    """The warp from path index ``a`` to ``b``, the tip passed under each strand
    laid over first there, raised on its support."""
    code = fix.shape.layout.weave.code
    rods = tuple(
        k for k, f in enumerate(fix.items) if f.kind == "rod" and a <= fix.path_index[f.vertex] <= b
    )
    made = tuple(
        code.labels[p]
        for p in range(len(code.labels))
        if a < at[p] < b and code.labels.index(code.labels[p]) != p
    )
    raised = set(passes_under(fix.shape.layout.weave))
    under = [
        code.user(label)
        for p, (label, over) in sorted(enumerate(code.entries()), key=lambda e: at[e[0]])
        if not over and label in raised and a < at[p] <= b
    ]
    many = "s" if len(under) > 1 else ""
    note = (
        f"pass the tip under the raised strand{many} at crossing{many} "
        f"{' '.join(under)}, laid over first"
        if under
        else ""
    )
    return Phase(
        "lay_warp",
        tuple(tuple(p) for p in fix.array[a : b + 1]),
        crossings=made,
        rods=rods,
        span=(a, b),
        note=note,
    )


def _mark_kink(phases: list[Phase], fix: Fixtures, at: list[int]) -> list[Phase]:
    """Split out the laying of the kink, the loop the last removed crossing closes."""
    code = fix.shape.layout.weave.code
    kink = fix.shape.layout.weave.kink
    first, second = (at[p] for p, label in enumerate(code.labels) if label == kink)
    out = []
    for ph in phases:
        begin, end = ph.span
        if ph.kind == "lay_warp" and begin <= first and second <= end:
            pieces: tuple[tuple[int, int, PhaseKind], ...] = (
                (begin, first, "lay_warp"),
                (first, second, "kink"),
                (second, end, "lay_warp"),
            )
            for a, b, kind in pieces:
                if b > a:
                    piece = _lay_phase(fix, a, b, at)
                    made = (kink,) if kind == "kink" else piece.crossings
                    out.append(dataclasses.replace(piece, kind=kind, crossings=made))
        else:
            out.append(ph)
    return out


def _collisions(fix: Fixtures, phases: list[Phase]) -> list[str]:
    """Where a gripper path would pass through a rod, a support or a laid strand.

    A polyline pass goes round the rods of its own corners, so they are
    checked too, and so is the trail it lays itself: each of its pieces
    against the string laid up to where that piece begins."""
    lay = fix.shape.layout
    r = lay.diameter / 2
    found = []
    for n, ph in enumerate(phases, 1):
        pts = np.asarray(ph.waypoints, dtype=float)
        if len(pts) < 2:
            continue
        dense = densify(pts, step=r)
        a, b = ph.span
        for f in fix.items:
            if a <= fix.path_index[f.vertex] <= b and not ph.polyline:
                continue  # this stretch wraps the rod or rests on the hook: the point of it
            near = np.linalg.norm(dense[:, :2] - [f.x, f.y], axis=1) < f.radius + r - 1e-6
            # a string resting on a flat hook, sloping, dips below its top toward the edge
            dip = fix.shape.max_slope * (f.radius + r) if f.kind == "support" else 1e-6
            if np.any(near & (dense[:, 2] < f.height + r - dip)):
                found.append(
                    f"phase {n} ({ph.kind}) passes through the {f.kind} at ({f.x:.0f}, {f.y:.0f})"
                )
        if ph.kind == "regrasp":  # the hand lets go of the string where it starts
            dense = dense[np.linalg.norm(dense - pts[0], axis=1) > lay.diameter]
        gap = _gap_to_laid(fix, dense, a)
        for k, laid in enumerate(ph.trail[:-1]):  # a polyline pass past its own trail
            piece = densify(pts[k : k + 2], step=r)
            gap = min(gap, _gap_to_laid(fix, piece, laid))
        if gap < lay.diameter - 1e-6:
            found.append(f"phase {n} ({ph.kind}) comes within {gap:.1f} mm of a laid strand")
    return found


def _gap_to_laid(fix: Fixtures, dense: np.ndarray, laid_up_to: int) -> float:
    """Least 3D distance from the samples to the string already laid, leaving out
    the last pitch of it, which the gripper is still drawing out; ``inf`` when
    no laid segment comes within a diameter of them (all a caller asks)."""
    path = fix.array
    run = arc_lengths(path)
    keep = run[: laid_up_to + 1] < run[laid_up_to] - fix.shape.layout.pitch
    end = int(np.count_nonzero(keep))
    if end < 2:
        return float("inf")
    a, b = path[: end - 1], path[1:end]
    if not len(dense):
        return float("inf")
    # only segments whose boxes come within a diameter of a chunk's box can be
    # nearer than that: a plan of 200 crossings spent most of its time here
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    reach = fix.shape.layout.diameter
    gap = float("inf")
    for chunk in np.array_split(dense, max(1, len(dense) // 64)):
        near = np.all((lo <= chunk.max(axis=0) + reach) & (hi >= chunk.min(axis=0) - reach), axis=1)
        if np.any(near):
            d = point_segment_distances(chunk[:, None, :], a[near][None], b[near][None])
            gap = min(gap, float(d.min()))
    return gap


def _clear_point(fix: Fixtures, start: int, toward: int) -> tuple[np.ndarray, int]:
    """A point on the string near ``start`` (half a pitch toward index ``toward``,
    or a quarter or three quarters where that one stands over a fixture) that the
    hand can reach from straight above."""
    pitch = fix.shape.layout.pitch
    r = fix.shape.layout.diameter / 2
    for share in (0.5, 0.25, 0.75):
        point, after = _along(fix.array, start, toward, share * pitch)
        if all(np.hypot(point[0] - f.x, point[1] - f.y) >= f.radius + 2 * r for f in fix.items):
            return point, after
    return _along(fix.array, start, toward, pitch / 2)


def _along(path: np.ndarray, start: int, stop: int, distance: float) -> tuple[np.ndarray, int]:
    """The point ``distance`` along the path from index ``start`` toward index
    ``stop`` (either way, not beyond it), and the index of the next path point."""
    way = 1 if stop >= start else -1
    index = np.arange(start, stop + way, way)
    point, k = point_along(path[index], distance)
    return point, int(index[k])


def _over_the_top(release: np.ndarray, grasp: np.ndarray, top: float) -> tuple:
    """Up from where the hand lets go, across above everything, down to the grasp."""
    return (tuple(release), (release[0], release[1], top), (grasp[0], grasp[1], top), tuple(grasp))
