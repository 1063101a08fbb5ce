"""Where the arms stand: base poses from which every waypoint of the plan is
reached with a margin from the joint limits.

A point is *reached* when the IK (with collision avoidance) brings the tool
within :data:`REACH_MM` of it, and *with margin* when every joint then stays
:data:`MARGIN_DEG` degrees (or :data:`MARGIN_MM` mm for a sliding joint) from
its limits. Placement tries bases facing the board's centre from each side
at the robot's distances (``Robot.reach_mm``), then from the corners, and
keeps the first that works;
a pair of arms stands on opposite sides of the board. Where a pair's arms
work apart (the untangling rod on the board, a pull longer than one arm's
reach), each then also faces the middle of its own points, from either side
of the longest line they make. A user's bases are checked the same way.
Which arm works which phase: :func:`assignments`.

>>> assignments([{"kind": "weave"}, {"kind": "regrasp"}, {"kind": "weave"}], 2)
[(0,), (0, 1), (1,)]
>>> assignments([{"kind": "regrasp", "waypoints": [[0, 0, 0]]}, {"kind": "weave"}], 2)
[(0,), (0,)]
>>> assignments([{"kind": "push", "arm": 0}, {"kind": "pull", "arm": 1}], 2)
[(0,), (1,)]
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from knotloom.errors import Unreachable
from knotloom.geometry import densify
from knotloom.robots.ik import PathSolution, Solver, handover_options
from knotloom.robots.model import Robot
from knotloom.robots.workcell import Base, Workcell, workcell

__all__ = [
    "CHECK_STEP_MM",
    "MARGIN_DEG",
    "MARGIN_MM",
    "REACH_MM",
    "Check",
    "assignments",
    "check",
    "phase_label",
    "place",
]

Array = NDArray[np.float64]

MARGIN_DEG = 5.0
MARGIN_MM = 5.0
REACH_MM = 1.0
CHECK_STEP_MM = 20.0


def phase_label(index: int, phase: Mapping[str, Any]) -> str:
    """How a message names plan phase ``index`` (from 0): ``phase 4 (weave)``."""
    return f"phase {index + 1} ({phase.get('kind', '?')})"


def assignments(phases: Sequence[Mapping[str, Any]], arms: int) -> list[tuple[int, ...]]:
    """The arms that work each phase: a lone arm works them all; a pair
    starts with arm 0 and hands the string over at each ``regrasp``, where
    the holding arm and then the other take part. A ``regrasp`` of one point
    (let go and grasp the same point again) is no hand-over: the holding arm
    does it alone, as a lone arm would. A phase that names its ``arm`` is
    that arm's (the untangling's rod and pulls)."""
    arm, out = 0, list[tuple[int, ...]]()
    for ph in phases:
        if "arm" in ph:
            out.append((int(ph["arm"]) % arms,))
            continue
        one_point = len(ph.get("waypoints") or [[], []]) == 1
        if ph.get("kind") == "regrasp" and arms == 2 and not one_point:
            out.append((arm, 1 - arm))
            arm = 1 - arm
        else:
            out.append((arm,))
    return out


_Path = tuple[int, Array, list[tuple[Array, Array | None]]]


def _arm_points(phases: Sequence[Mapping[str, Any]], cell: Workcell) -> list[list[_Path]]:
    """For each arm, (phase index, the plan's points, and the ways to work
    them in turn: tool points and tool orientations, None for straight down)
    of the paths it must reach."""
    bases = cell.bases
    arms = len(bases)
    out: list[list[_Path]] = [[] for _ in range(arms)]
    for k, (ph, who) in enumerate(zip(phases, assignments(phases, arms), strict=True)):
        pts = np.asarray(ph["waypoints"], dtype=float).reshape(-1, 3)
        if len(who) == 2:  # a hand-over: the holder at the first point, the taker at the last,
            # their hands leaning apart as the trajectory has them
            yaws = bases[who[0]].yaw_deg, bases[who[1]].yaw_deg
            ways = handover_options(pts[0], pts[-1], *yaws)
            for arm, at, hand in ((who[0], pts[:1], 0), (who[1], pts[-1:], 1)):
                rots: list[Array] = []
                for w in ways:  # each hand's own orientations, once each
                    if not any(np.allclose(w[hand], rot) for rot in rots):
                        rots.append(w[hand])
                opts: list[tuple[Array, Array | None]] = [
                    (cell.tool_points(at, [rot]), rot[None]) for rot in rots
                ]
                out[arm].append((k, at, opts))
        else:
            dense = densify(pts, CHECK_STEP_MM) if len(pts) > 1 else pts
            out[who[0]].append((k, dense, [(cell.tool_points(dense), None)]))
    return out


@dataclass(frozen=True)
class Check:
    """The outcome of checking bases: ``ok``; the least joint margin, in units
    of the margin (1.0 = exactly :data:`MARGIN_DEG`/:data:`MARGIN_MM`);
    ``problem``: the one-line message for the first point that failed."""

    ok: bool
    margin: float
    problem: str


def _margin_ratio(r: Robot, q: Array) -> tuple[Array, Array]:
    m = r.margins(q)
    need = np.where(r.prismatic, MARGIN_MM, MARGIN_DEG)
    return m, m / need


def check(plan: Mapping[str, Any], r: Robot, bases: Sequence[Base]) -> Check:
    """Whether ``r``'s arms at ``bases`` reach every waypoint of ``plan`` with margin."""
    phases = plan.get("phases", [])
    cell = workcell(plan, r, bases)
    worst = math.inf
    for arm, paths in enumerate(_arm_points(phases, cell)):
        problem = _check_arm(cell, arm, paths, phases)
        if isinstance(problem, str):
            return Check(False, -math.inf, problem)
        worst = min(worst, problem)
    return Check(True, worst, "")


def _check_arm(
    cell: Workcell, arm: int, paths: list[_Path], phases: Sequence[Mapping[str, Any]]
) -> str | float:
    r = cell.robot
    solver = Solver(cell, arm)
    qpos = np.zeros(cell.model.nq)
    for k in range(len(cell.bases)):
        qpos[cell.qpos_index(k)] = r.home
    idx = cell.qpos_index(arm)
    worst = math.inf
    base = cell.bases[arm]
    side = "the" if r.arms == 1 else f"the {cell.prefixes[arm].rstrip('/')}"
    arm_text = f"{side} {r.arm} arm at {base.text()}"
    for k, asked, options in paths:
        first = ""
        for pts, rots in options:  # the first orientation that works
            sol = solver.solve(pts, qpos, rotations=rots)
            problem = _problem(r, sol, asked, idx, f"{phase_label(k, phases[k])}", arm_text)
            if not problem:
                break
            first = first or problem
        else:
            return first
        worst = min(worst, float(_margin_ratio(r, sol.qpos[:, idx])[1].min()))
        qpos = sol.qpos[-1]
    return worst


def _problem(
    r: Robot, sol: PathSolution, pts: Array, idx: NDArray[np.intp], phase: str, arm: str
) -> str:
    """The message for the first of the plan's points ``pts`` whose tool
    point ``sol`` misses, or ''."""
    margins, ratio = _margin_ratio(r, sol.qpos[:, idx])
    for i, p in enumerate(pts):
        x, y, z = p
        where = f"{phase}: the point ({x:.1f}, {y:.1f}, {z:.1f}) mm"
        if sol.error_mm[i] > REACH_MM:
            return (
                f"{where} is out of reach of {arm}: the tool stops {sol.error_mm[i]:.1f} mm short"
            )
        j = int(np.argmin(ratio[i]))
        if ratio[i, j] < 1.0:
            need = MARGIN_MM if r.prismatic[j] else MARGIN_DEG
            return (
                f"{where} is reached by {arm} only {margins[i, j]:.1f} {r.unit(j)} from "
                f"the limit of {r.joints[j]} (margin {need:g} {r.unit(j)})"
            )
    return ""


def _candidates(plan: Mapping[str, Any], r: Robot) -> list[tuple[Base, ...]]:
    phases = plan.get("phases", [])
    # the four sides first, then the diagonals between them (a long pull's
    # line); a pair stands on opposite sides, so half the yaws make its pairs
    sides = ((0.0, 90.0, 180.0, 270.0), (45.0, 135.0, 225.0, 315.0))
    pair = 2 if r.arms == 2 else 4
    out = [b for yaws in sides for b in _around(r, [_centre(phases)] * r.arms, yaws[:pair])]
    own = [_arm_xy(phases, arm, r.arms) for arm in range(r.arms)]
    if r.arms != 2 or not all(len(xy) for xy in own):
        return out
    centres = [(xy.min(0) + xy.max(0)) / 2 for xy in own]
    if np.linalg.norm(centres[1] - centres[0]) > 1.0:
        # arms with phases of their own (the rod's pushes, a pull longer than
        # one arm's reach): each faces the middle of its own points, from
        # either side of the longest line they make (the pull's)
        xy = max(own, key=lambda p: float(np.ptp(p, axis=0).max()))
        axis = np.linalg.svd(xy - xy.mean(0))[2][0]
        along = math.degrees(math.atan2(axis[1], axis[0]))
        out += _around(r, centres, (along - 90.0, along + 90.0))
    return out


def _centre(phases: Sequence[Mapping[str, Any]]) -> Array:
    """The middle of the box round every waypoint of ``phases``."""
    xy = _arm_xy(phases, 0, 1)
    return (xy.min(0) + xy.max(0)) / 2 if len(xy) else np.zeros(2)


def _arm_xy(phases: Sequence[Mapping[str, Any]], arm: int, arms: int) -> Array:
    """The waypoints (x, y) of the phases ``arm`` of ``arms`` works."""
    who = assignments(phases, arms)
    pts = [w for ph, by in zip(phases, who, strict=True) if arm in by for w in ph["waypoints"]]
    return np.asarray(pts, dtype=float).reshape(-1, 3)[:, :2]


def _around(r: Robot, centres: Sequence[Array], yaws: Sequence[float]) -> list[tuple[Base, ...]]:
    """Bases at ``r``'s distances from ``centres`` (one per arm), the first
    arm facing its centre along each of ``yaws`` (degrees), a pair's second
    facing its own from the opposite side."""
    out: list[tuple[Base, ...]] = []
    (ax, ay), (bx, by) = (map(float, c) for c in (centres[0], centres[-1]))
    for d, yaw in itertools.product(r.reach_mm, yaws):
        t = math.radians(yaw)
        dx, dy = d * math.cos(t), d * math.sin(t)
        one = Base(ax - dx, ay - dy, yaw % 360.0)
        other = Base(bx + dx, by + dy, (yaw + 180.0) % 360.0)
        out.append((one,) if r.arms == 1 else (one, other))
    return out


def place(
    plan: Mapping[str, Any],
    r: Robot,
    bases: Sequence[Base] | None = None,
    accept: Callable[[tuple[Base, ...]], str] | None = None,
) -> tuple[tuple[Base, ...], float]:
    """Bases for ``r`` by ``plan``'s board (or ``bases``, checked) and the
    least joint margin there (in units of the margin asked for). ``accept``,
    when given, has the last word on bases that pass: it returns the one-line
    problem with them, or ``''`` (the trajectory uses it: a hand-over may
    fail where each arm alone reaches its points).

    Raises :class:`~knotloom.errors.Unreachable` (one line: phase and point)
    when the bases given, or all those tried, miss a point.
    """
    if bases is not None:
        if len(bases) != r.arms:
            from knotloom.errors import KnotInputError

            raise KnotInputError(f"{r.name} needs {r.arms} --base, not {len(bases)}")
        result = check(plan, r, bases)
        problem = result.problem if not result.ok else accept(tuple(bases)) if accept else ""
        if problem:
            raise Unreachable(problem)
        return tuple(bases), result.margin
    first = ""
    for cand in _candidates(plan, r):
        result = check(plan, r, cand)
        problem = result.problem if not result.ok else accept(cand) if accept else ""
        if not problem:
            return cand, result.margin
        first = first or problem
    raise Unreachable(f"no base placement tried works; at the first, {first}")
