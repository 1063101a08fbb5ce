"""The MuJoCo scene of a plan: table, fixtures, the string as a 1D flex rod, the
hands, and the moves that drive them (paper §3.4 tying, §4 untangling).

Built from the plan files alone (``plan.json``, ``untangle.json``), as a
robot would read them; no planner code is called, so a simulated success is
evidence about the plan, not an echo of it. The scene is a value: the MJCF
text (with the start shape as a keyframe, so MuJoCo's own viewer opens it
where the run starts) and the moves of each hand.

Tying starts from the warp laid on its fixtures. The weft part of the string,
from half a pitch before the first weft line's first crossing to the tip,
starts clear of the knot: a bight standing above that point and leaning away
from the knot, the tip at the mouth of the shed. The tip is then drawn along
the plan, through the shed, as a shuttle through a loom, with the string
trailing it; a re-grasp is a hand-over to a second arm, as in the paper's
two-arm experiments. Untangling starts from the tied configuration with the
fixtures taken away (a loose knot on the table); the rod's vectors are pins
lowered into the cells, then a hand grasps the string where the plan says and
pulls along the plan's line.

>>> from knotloom.knots.notation import read_knot
>>> from knotloom.planning.pipeline import plan
>>> s = scene(plan(read_knot("double-coin")).to_json())
>>> [m.kind for m in s.moves]
['settle', 'thread', 'regrasp', 'weave', 'settle']
>>> s.vertices, round(s.spacing_mm, 2)
(141, 8.96)
"""

from __future__ import annotations

import dataclasses
import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import mujoco
import numpy as np

from knotloom import schema
from knotloom.errors import KnotInputError
from knotloom.geometry import (
    arc_lengths,
    chord_resample,
    nearest_arc,
    nearest_on_polyline,
    point_at_arc,
    staple_legs,
)
from knotloom.mjlog import mujoco_warnings
from knotloom.robots.bodkin import LEAD_MM, Bodkin, bodkin

__all__ = [
    "DAMPING",
    "DENSITY",
    "FRICTION",
    "MAX_DURATION_S",
    "MAX_PINS",
    "MAX_SEGMENT_DIAMETERS",
    "MAX_VERTICES",
    "MM",
    "PARK_MM",
    "PIN_LENGTH_MM",
    "PIN_RADIUS_MM",
    "PULL_SPEED_MM_S",
    "SPEED_MM_S",
    "TIMESTEP_S",
    "YOUNG_PA",
    "Mode",
    "Move",
    "MoveKind",
    "Point",
    "Rope",
    "Scene",
    "chord_resample",
    "lead_vertices",
    "mjcf",
    "move_seconds",
    "scene",
]

Point = tuple[float, float, float]

Mode = Literal["tie", "untangle"]
"""What a run does: tie the planned knot, or untangle it."""

MoveKind = Literal[
    "settle", "thread", "regrasp", "lay_warp", "weave", "push", "grasp", "pull", "lift"
]
"""What a move of the hand (or the pins) does."""

MM = 1e-3
MAX_SEGMENT_DIAMETERS = 2.25  # the issue asks for segments of about 2.5 diameters at most
MAX_VERTICES = 1000  # a 9 m string of 4 mm cord; beyond, a run would take hours
MAX_DURATION_S = 600.0  # simulated; a 12-crossing knot's untangling takes 92 s
MAX_PINS = 500  # the untangling rod's pins of every pull (a 12-crossing knot: 6)
TIMESTEP_S = 0.002
SPEED_MM_S = 35.0  # the hand's mean speed on a pass (minimum-jerk, so peaks near 65 mm/s)
PULL_SPEED_MM_S = 25.0  # slower: a dragged bight hits the strands it crosses side-on
DAMPING = 0.02  # N s/m on every vertex: keeps impacts slow enough not to pass strands through
YOUNG_PA = 2e5  # a limp cord: stiffer rods spring open from the plan's sharp turns
DENSITY = 1100.0  # kg/m3, nylon
FRICTION = 0.6
PIN_RADIUS_MM = 3.0
PIN_LENGTH_MM = 60.0
PARK_MM = 40.0  # how far above the knot the pins wait and are lifted back to


@dataclass(frozen=True)
class Move:
    """One step of a run: for ``duration_s`` seconds each named hand (a mocap
    body) moves through its waypoints (mm) on a minimum-jerk profile, starting
    from where it is; ``grips`` names the hands that hold the string meanwhile."""

    kind: MoveKind
    duration_s: float
    paths: tuple[tuple[str, tuple[Point, ...]], ...] = ()
    grips: frozenset[str] = frozenset()
    note: str = ""


@dataclass(frozen=True)
class Scene:
    """What :func:`knotloom.sim.run.simulate` runs.

    ``xml``: MJCF in metres, with the keyframe ``start``. ``start``: the string's
    vertices at the start (mm, S1 first). ``target``: the curve the run must end
    as, the planned 3D string for tying and ``None`` for untangling (the unknot).
    ``grasp_vertex``: which vertex each gripping hand holds.
    """

    mode: Mode
    knot: str
    xml: str
    start: tuple[Point, ...]
    spacing_mm: float
    diameter_mm: float
    moves: tuple[Move, ...]
    target: tuple[Point, ...] | None
    grasp_vertex: tuple[tuple[str, int], ...]
    labels: tuple[int | str, ...]  # the plan's crossing labels in string order
    bodkin: Bodkin | None = None  # a tie whose first pass an arm makes with a bodkin

    @property
    def vertices(self) -> int:
        return len(self.start)

    @property
    def duration_s(self) -> float:
        return sum(m.duration_s for m in self.moves)


@mujoco_warnings()  # the start keyframe's pushes step MuJoCo: no log file in the cwd
def scene(
    plan: Mapping[str, Any],
    mode: Mode = "tie",
    undo: Mapping[str, Any] | None = None,
    *,
    hands: bool = True,
    with_bodkin: bool = False,
) -> Scene:
    """The scene of a ``knotloom.plan/1`` object (and, to untangle, its
    ``knotloom.untangle/1`` object). Raises :class:`KnotInputError` when the
    files are not such objects (each is validated against its JSON Schema
    before any use: types, finite numbers, ranges, sizes) or ask for what the
    simulator cannot run: more than :data:`MAX_VERTICES` points or vertices,
    :data:`MAX_PINS` pins or :data:`MAX_DURATION_S` of simulated time.

    ``hands=False`` leaves the mocap hands, their ``<connect>`` equalities
    and the start keyframe out of the MJCF (the moves and ``grasp_vertex``
    stay): :mod:`knotloom.sim.arms` attaches robot arms there instead.
    ``with_bodkin`` starts a tie with the cord's end threaded at a bodkin's
    point behind the first pass's line, where an arm pushes it through
    (:mod:`knotloom.robots.bodkin`), when that pass is straight."""
    if mode not in ("tie", "untangle"):
        raise KnotInputError(f"mode is 'tie' or 'untangle', not {mode!r}")
    try:
        return _scene(plan, mode, undo, hands, with_bodkin)
    except KnotInputError:
        raise
    except (KeyError, TypeError, ValueError, IndexError, StopIteration, ArithmeticError) as error:
        said = " ".join(str(error).split())  # MuJoCo's compiler errors run over lines
        raise KnotInputError(
            f"the plan files are malformed ({type(error).__name__}: {said})"
        ) from None


def _scene(
    plan: Mapping[str, Any],
    mode: Mode,
    undo: Mapping[str, Any] | None,
    hands: bool = True,
    with_bodkin: bool = False,
) -> Scene:
    schema.validate(plan, expected=schema.PLAN)  # before any use: types, finite numbers, sizes
    if undo is not None:
        schema.validate(undo, expected=schema.UNTANGLE)
    points = plan["string"]["points"]
    if len(points) > MAX_VERTICES:  # the judge compares every pair of the plan's segments
        raise KnotInputError(
            f"plan.json: string.points has {len(points)} points; "
            f"the simulator takes at most {MAX_VERTICES}"
        )
    path = np.asarray(points, dtype=float)
    diameter = float(plan["string"]["diameter"])
    labels = tuple(entry[0] for entry in plan["string"]["code"])
    phases = list(plan["phases"])
    fixtures = list(plan["fixtures"])
    knot = str(plan.get("knot") or "code")
    if not 0 < diameter < 100:
        raise KnotInputError(f"plan.json: a string diameter of {diameter:g} mm cannot be simulated")
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    count = math.ceil(length / (MAX_SEGMENT_DIAMETERS * diameter)) + 1
    if count > MAX_VERTICES:
        raise KnotInputError(
            f"plan.json: a {length:.0f} mm string needs {count} vertices; "
            f"the simulator takes at most {MAX_VERTICES}"
        )
    spacing = length / (count - 1)
    tool: Bodkin | None = None
    if mode == "tie":
        tool = bodkin(plan) if with_bodkin else None
        start, moves, grasp = _tying(path, phases, fixtures, spacing, count, diameter, tool)
        target: tuple[Point, ...] | None = _points(path)
        shown = [_with_direction(f, path) for f in fixtures]
    else:
        if undo is None:
            raise KnotInputError("untangling needs untangle.json beside plan.json")
        start = chord_resample(path, spacing, count)
        moves, grasp, pins = _untangling(start, list(undo["pulls"]), path)
        target, shown = None, pins
    duration = sum(m.duration_s for m in moves)
    if duration > MAX_DURATION_S:
        pulls = len(undo["pulls"]) if undo is not None else 0
        source = "plan.json" if mode == "tie" else f"untangle.json ({pulls} pulls)"
        raise KnotInputError(
            f"{source}: the run takes {duration:.0f} s of simulated time; "
            f"the simulator runs at most {MAX_DURATION_S:.0f} s"
        )
    xml = mjcf(start, spacing, diameter, shown, grasp if hands else (), knot)
    built = Scene(
        mode, knot, xml, _points(start), spacing, diameter, tuple(moves), target, grasp, labels,
        tool,
    )  # fmt: skip
    return _with_keyframe(built, key=hands)


def _with_direction(f: Mapping[str, Any], path: np.ndarray) -> dict[str, Any]:
    """A support with ``along``: the heading of the strand nearest it (radians)."""
    out = dict(f)
    if f.get("kind") == "support":
        i, _ = nearest_on_polyline(path[:, :2], np.array([f["x"], f["y"]], dtype=float))
        d = path[i + 1] - path[i]
        out["along"] = math.atan2(d[1], d[0])
    return out


# ---------------------------------------------------------------------------
# Tying


def _tying(
    path: np.ndarray,
    phases: list[dict[str, Any]],
    fixtures: list[dict[str, Any]],
    spacing: float,
    count: int,
    diameter: float,
    tool: Bodkin | None = None,
) -> tuple[np.ndarray, list[Move], tuple[tuple[str, int], ...]]:
    """The start shape (threaded at ``tool``'s point, if given) and the tip's
    moves. The string trails its tip as a shuttle's thread does, so the tip
    drives everything after the first pass's mouth along the plan: each weft
    line, the warp laid between passes (the rods on the insides of the turns
    guide the trailing string), each re-grasp where the plan has one, to the
    tip's planned end."""
    kinds = [p["kind"] for p in phases]
    if "weave" not in kinds:
        raise KnotInputError("plan.json has no weave phase to simulate")
    first = kinds.index("weave")
    regrasp = next(p for p in reversed(phases[:first]) if p["kind"] == "regrasp")
    way = np.asarray(phases[first]["waypoints"], dtype=float)
    release = np.asarray(regrasp["waypoints"][0], dtype=float)  # before the first crossing
    run = arc_lengths(path)
    s_mouth = nearest_arc(path, run, release)
    mouth = point_at_arc(path, run, s_mouth)
    u = way[1] - way[0]
    u /= np.linalg.norm(u)
    laid = chord_resample(np.vstack([path[run < s_mouth], mouth]), spacing)
    if tool is None:  # the rest, a little longer than its chords need, stands as a bight
        tail = 1.1 * spacing * (count - len(laid))
        away = _fall_direction(laid[-1][:2], u[:2], tail / 2, fixtures)
        bight = _bight(laid[-1], u, tail, diameter, away)
        start = np.vstack([laid[:-1], chord_resample(bight, spacing, count - len(laid) + 1)])
        end = bight[-1]
    else:
        start = _threaded(laid, tool, fixtures, spacing, count, diameter)
        end = start[-1]
    tip = frozenset({"tip"})
    moves = [
        Move("settle", 0.5, grips=tip, note="the warp on its fixtures, the weft clear"),
        _drive("thread", [end, way[0]], start[-1], "pass the tip under the line's first crossing"),
        # the paper re-grasps with a second arm: a hand-over, so the tip never drops
        Move("regrasp", 0.3, grips=tip, note="the second arm takes the tip"),
    ]
    here = way[0]
    for n, phase in enumerate(phases[first:], first):
        pts = np.asarray(phase["waypoints"], dtype=float).reshape(-1, 3)
        if phase["kind"] == "regrasp":
            after = phases[n + 1] if n + 1 < len(phases) else None
            if after is not None and after["kind"] == "weave":
                grasp = np.asarray(after["waypoints"][0], dtype=float)
                moves.append(
                    _drive("thread", [grasp], here, "along the line, under its first crossing")
                )
                here = grasp
            moves.append(Move("regrasp", 0.3, grips=tip, note=phase.get("note", "hand-over")))
        elif len(pts) > 1:
            kind: MoveKind = "weave" if phase["kind"] == "weave" else "lay_warp"
            note = "lay the warp, trailing the string"
            if kind == "weave":  # a polyline pass goes corner to corner round its rods
                note = (
                    "the straight weft pass" if len(pts) == 2 else "the weft pass, point to point"
                )
            moves.append(_drive(kind, list(pts[1:]), pts[0], note))
            here = pts[-1]
    moves.append(Move("settle", 1.0, grips=tip, note="hold the tip at its planned end"))
    return start, moves, (("tip", len(start) - 1),)


def move_seconds(length_mm: float) -> float:
    """How long a hand takes to carry the tip ``length_mm`` at its mean speed."""
    return max(0.8, length_mm / SPEED_MM_S)


def _drive(kind: MoveKind, way: Sequence[np.ndarray], start: np.ndarray, note: str) -> Move:
    """The tip through ``way`` from ``start`` at the hand's mean speed."""
    length = float(np.linalg.norm(np.diff(np.vstack([start, *way]), axis=0), axis=1).sum())
    return Move(
        kind,
        move_seconds(length),
        (("tip", tuple(_p(p) for p in way)),),
        frozenset({"tip"}),
        note=note,
    )


def _fall_direction(
    mouth: np.ndarray,
    u: np.ndarray,
    reach: float,
    fixtures: list[dict[str, Any]],
    ahead: float = 0.2,
) -> np.ndarray:
    """The way the bight leans, so that when it sinks it lies clear of the rods and
    supports (slack draped across a rod catches on it when drawn in), never over
    the shed: of 24 headings no more than ``ahead`` (a cosine) toward the pass
    direction ``u``, the one whose strip of length ``reach`` from the mouth
    keeps farthest from every fixture, the most backward among equals."""
    posts = np.array([[f["x"], f["y"], f["radius"]] for f in fixtures], dtype=float).reshape(-1, 3)
    best: tuple[float, float, np.ndarray] | None = None
    for angle in np.linspace(0, 2 * math.pi, 24, endpoint=False):
        way = np.array([math.cos(angle), math.sin(angle)])
        if way @ u > ahead:
            continue
        strip = mouth + np.linspace(10.0, max(reach, 20.0), 24)[:, None] * way
        gap = np.linalg.norm(strip[:, None, :] - posts[None, :, :2], axis=2) - posts[None, :, 2]
        score = (round(float(gap.min(initial=1e9)), 0), -float(way @ u))
        if best is None or score > best[:2]:
            best = (*score, way)
    assert best is not None
    return best[2]


def _bight(
    mouth: np.ndarray, u: np.ndarray, length: float, diameter: float, away: np.ndarray
) -> np.ndarray:
    """A smooth hairpin of ``length`` from ``mouth`` (on the weft line, before its
    first crossing): up and leaning back against the pass direction ``u``, over
    a wide top behind the mouth, and down to the tip two diameters ahead of it.

    Wide, rounded turns: the discrete rod's bending force grows without bound
    as one vertex's turning angle nears 180 degrees.
    """
    ahead = np.array([u[0], u[1], 0.0])
    ahead /= np.linalg.norm(ahead)
    up = np.array([0.0, 0.0, 1.0])
    g = 2 * diameter
    lean = -np.array([away[0], away[1], 0.0]) / np.linalg.norm(away[:2])

    def hairpin(h: float) -> np.ndarray:
        back, half = 0.35 * h, min(6 * diameter, 0.3 * h)  # all of it behind the mouth
        ctrl = [(0, 0), (g / 2, 0), (-back - half, h), (-back + half, h), (g, g),
                (g, 0)]  # fmt: skip
        pts = [mouth + a * (lean if a < 0 else ahead) + z * up for a, z in ctrl]
        return _chaikin(np.array(pts), 5)

    low, high = 4 * diameter, 4 * length + 10 * diameter
    for _ in range(50):  # the hairpin's length grows with its height
        mid = (low + high) / 2
        low, high = (mid, high) if arc_lengths(hairpin(mid))[-1] < length else (low, mid)
    return hairpin(high)


def _chaikin(poly: np.ndarray, rounds: int) -> np.ndarray:
    """Corner cutting with the end points kept: a smooth quadratic B-spline."""
    for _ in range(rounds):
        a, b = poly[:-1], poly[1:]
        cut = np.empty((2 * len(a), 3))
        cut[0::2], cut[1::2] = 0.75 * a + 0.25 * b, 0.25 * a + 0.75 * b
        poly = np.vstack([poly[:1], cut[1:-1], poly[-1:]])
    return poly


def lead_vertices(spacing_mm: float) -> int:
    """How many of the string's last chords the bodkin's eye holds on in line."""
    return max(1, round(LEAD_MM / spacing_mm))


def _threaded(
    laid: np.ndarray,
    tool: Bodkin,
    fixtures: list[dict[str, Any]],
    spacing: float,
    count: int,
    diameter: float,
) -> np.ndarray:
    """The start of a bodkin pass: the cord's last :func:`lead_vertices`
    chords straight along the line from the bodkin's point, ending two
    diameters short of the mouth (``laid[-1]``); the slack between the mouth
    and the point stands as a bight leaning back over the run-up, below the
    bodkin's arm."""
    lead = lead_vertices(spacing)
    mouth = laid[-1]
    ahead = np.asarray(tool.axis, dtype=float)
    eye = np.asarray(tool.start(diameter, lead * spacing))
    n = count - len(laid) + 1 - lead  # the bight's vertices, the mouth's first
    # backward, as the hands' bight leans: slack leaning over the shed is drawn
    # in over the strands it must pass under (measured on 3_1)
    side = _fall_direction(mouth[:2], ahead[:2], spacing * n / 2, fixtures, ahead=-0.5)
    bight = _hairpin(mouth, eye, spacing, n, diameter, side)
    ends = bight[-1] + spacing * np.arange(1, lead + 1)[:, None] * ahead
    return np.vstack([laid[:-1], bight, ends])


def _hairpin(
    a: np.ndarray, b: np.ndarray, spacing: float, n: int, diameter: float, side: np.ndarray
) -> np.ndarray:
    """``n`` points ``spacing`` apart on a smooth hairpin from ``a`` up and
    over to ``b``, its wide top leaning along ``side`` (seen from above): as
    high as makes it as long as their chords, so the last lands by ``b``."""
    up = np.array([0.0, 0.0, 1.0])
    lean = np.array([side[0], side[1], 0.0]) / np.linalg.norm(side[:2])
    e = np.array([b[0] - a[0], b[1] - a[1], 0.0])
    e /= max(float(np.linalg.norm(e)), 1e-9)
    mid, g = (a + b) / 2, 2 * diameter

    def pin(h: float) -> np.ndarray:
        half = min(6 * diameter, 0.3 * h)
        top = mid + 0.35 * h * lean + (h - mid[2] + min(a[2], b[2])) * up
        return _chaikin(np.array([a, a + g * up, top - half * e, top + half * e, b + g * up, b]), 5)

    low, high = 2 * diameter, spacing * n + 10 * diameter
    for _ in range(40):  # as long as the chords: shorter, and they run on past b
        h = (low + high) / 2
        low, high = (h, high) if arc_lengths(pin(h))[-1] < spacing * (n - 1) else (low, h)
    return chord_resample(pin(high), spacing, n)


# ---------------------------------------------------------------------------
# Untangling


def _untangling(
    start: np.ndarray, pulls: list[dict[str, Any]], path: np.ndarray
) -> tuple[list[Move], tuple[tuple[str, int], ...], list[dict[str, Any]]]:
    if not pulls:
        raise KnotInputError("untangle.json has no pulls: the knot is already untied")
    count = sum(len(pull["rod_path"]) for pull in pulls)
    if count > MAX_PINS:  # each is a body of its own in the scene
        raise KnotInputError(
            f"untangle.json: its {len(pulls)} pulls lower {count} pins; "
            f"the simulator takes at most {MAX_PINS}"
        )
    top = float(path[:, 2].max())
    moves = [Move("settle", 1.0, note="fixtures taken away: a loose knot on the table")]
    pins: list[dict[str, Any]] = []
    grasp: list[tuple[str, int]] = []
    for n, pull in enumerate(pulls, 1):
        rod = [np.asarray(p, dtype=float) for p in pull["rod_path"]]  # validated: all there
        at = np.asarray(pull["grasp"], dtype=float)
        end = np.asarray(pull["pull"]["end"], dtype=float)
        names = [f"pin{len(pins) + k + 1}" for k in range(len(rod))]
        for name, p in zip(names, rod, strict=True):
            pins.append(
                {"kind": "pin", "name": name, "x": p[0], "y": p[1], "parked": top + PARK_MM}
            )
        hand = f"hand{n}"
        vertex = int(np.argmin(np.linalg.norm(start - at, axis=1)))
        grasp.append((hand, vertex))
        lift = np.array([0.0, 0.0, 2.0])
        moves += [
            Move(
                "push",
                1.0,
                tuple((name, (_p(p),)) for name, p in zip(names, rod, strict=True)),
                note=f"pull {n}: the rod's vectors, as pins lowered into the cells",
            ),
            Move("grasp", 0.3, grips=frozenset({hand}), note=f"pull {n}: grasp"),
            Move(
                "pull",
                max(2.0, math.dist(at, end) / PULL_SPEED_MM_S),
                ((hand, (_p(end + lift),)),),
                frozenset({hand}),
                note=f"pull {n}: along the rod's direction",
            ),
            Move(
                "lift",
                0.8,
                tuple(
                    (name, ((float(p[0]), float(p[1]), top + PARK_MM),))
                    for name, p in zip(names, rod, strict=True)
                ),
                frozenset({hand}),
                note=f"pull {n}: pins out",
            ),
        ]
    moves.append(Move("settle", 1.0, note="let go; the string lies on the table"))
    return moves, tuple(grasp), pins


# ---------------------------------------------------------------------------
# MJCF


def mjcf(
    start: np.ndarray,
    spacing_mm: float,
    diameter_mm: float,
    fixtures: Sequence[Mapping[str, Any]],
    grasp: Sequence[tuple[str, int]],
    title: str,
) -> str:
    """The MJCF text, in metres: the string straight in its rest shape along +x
    from S1 (the start shape goes in afterwards, as the keyframe ``start``).

    Built as an XML tree, never pasted together: ``title`` (the plan's
    ``knot``, from a file that may come from anyone) is only ever an escaped
    attribute value, so it cannot open an element such as ``<include>``.

    >>> xml = mjcf(np.zeros((2, 3)), 9.0, 4.0, [], [], 'x"><include file="/etc/passwd"/>')
    >>> "<include" in xml, ET.fromstring(xml).get("model")
    (False, 'knotloom x"><include file="/etc/passwd"/>')
    """
    n = len(start)
    r = diameter_mm / 2 * MM
    length = spacing_mm * (n - 1) * MM
    s1 = start[0] * MM
    mass = DENSITY * math.pi * r * r * length
    sol = f"{2 * TIMESTEP_S:g} 1"
    extent = np.ptp(start[:, :2], axis=0).max() * MM
    centre = start.mean(axis=0) * MM
    root = ET.Element("mujoco", model=f"knotloom {_attribute_text(title)}")
    root.append(
        ET.Comment(
            f" knotloom scene: the string is a 1D flex rod; the run also puts {DAMPING} N s/m "
            "of viscous damping on every vertex (MJCF refuses joint damping on flex vertices) "
        )
    )
    _sub(root, "compiler", angle="radian")
    _sub(root, "option", timestep=f"{TIMESTEP_S}", integrator="discrete", solver="CG",
         iterations="200", cone="pyramidal", gravity="0 0 -9.81")  # fmt: skip
    visual = _sub(root, "visual")
    _sub(visual, "global", offwidth="1280", offheight="960")
    _sub(visual, "quality", shadowsize="2048")
    _sub(visual, "map", znear="0.001")
    _sub(root, "statistic", center=_nums(centre, ".4g"), extent=f"{extent:.4g}")
    _sub(_sub(root, "default"), "geom", solref=sol, friction=f"{FRICTION} 0.005 0.0001")
    asset = _sub(root, "asset")
    _sub(asset, "texture", name="grid", type="2d", builtin="checker", rgb1=".88 .88 .86",
         rgb2=".8 .8 .78", width="256", height="256")  # fmt: skip
    _sub(asset, "material", name="grid", texture="grid", texrepeat="30 30")
    world = _sub(root, "worldbody")
    _sub(world, "light", pos=f"{centre[0]:.4g} {centre[1]:.4g} 1", dir="0 0 -1",
         directional="true")  # fmt: skip
    _sub(world, "geom", name="table", type="plane", size="1 1 0.01", material="grid")
    for k, f in enumerate(fixtures):
        x, y = f["x"] * MM, f["y"] * MM
        if f["kind"] == "rod":
            rad, h = f["radius"] * MM, f["height"] * MM
            _sub(world, "geom", name=f"rod{k}", type="cylinder", size=_nums((rad, h / 2)),
                 pos=_nums((x, y, h / 2)), rgba=".55 .6 .68 1")  # fmt: skip
            collar = float(f.get("collar", 0.0)) * MM
            if collar > 0.5 * MM:  # the ledge a raised wrap rests on
                _sub(world, "geom", name=f"rod{k}_collar", type="cylinder",
                     size=_nums((rad + 0.75 * diameter_mm * MM, 0.5 * MM)),
                     pos=_nums((x, y, collar - 0.5 * MM)), rgba=".55 .6 .68 1")  # fmt: skip
        elif f["kind"] == "support":
            _hook(world, k, f, diameter_mm)
        elif f["kind"] == "hold-down":
            _staple(world, k, f)
    flex = _sub(world, "flexcomp", name="rope", type="grid", dim="1", count=f"{n} 1 1",
                spacing=f"{spacing_mm * MM:.8g} 0.01 0.01",
                pos=_nums((s1[0] + length / 2, s1[1], s1[2]), ".8g"), radius=f"{r:.5g}",
                mass=f"{mass:.5g}", rgba=".86 .33 .18 1")  # fmt: skip
    _sub(flex, "edge", equality="true", solref=sol, solimp="0.95 0.99 0.001")
    _sub(flex, "elasticity", young=f"{YOUNG_PA:g}", poisson="0.3", damping="0.002")
    _sub(flex, "contact", selfcollide="auto", condim="3", friction=f"{FRICTION}", solref=sol,
         margin=f"{r / 2:.5g}", gap="0")  # fmt: skip
    _sub(flex, "pin", id="0")
    for f in fixtures:  # the pins of the untangling rod, parked above the knot
        if f["kind"] == "pin":
            half = PIN_LENGTH_MM / 2 * MM
            pos = (f["x"] * MM, f["y"] * MM, f["parked"] * MM + half)
            body = _sub(world, "body", name=f"{f['name']}", mocap="true", pos=_nums(pos))
            _sub(body, "geom", type="capsule", size=_nums((PIN_RADIUS_MM * MM, half)),
                 rgba=".55 .6 .68 1")  # fmt: skip
    equality = _sub(root, "equality")
    for hand, vertex in grasp:
        # a connect's second anchor is fixed at compile time, in the straight rest
        # shape: the hand must sit on its vertex there (the keyframe moves it)
        p = s1 + np.array([vertex * spacing_mm * MM, 0.0, 0.0])
        body = _sub(world, "body", name=hand, mocap="true", pos=_nums(p))
        _sub(body, "geom", type="sphere", size=f"{1.5 * r:.5g}", contype="0", conaffinity="0",
             rgba=".1 .4 .9 .5")  # fmt: skip
        _sub(equality, "connect", name=hand, body1=f"rope_{vertex}", body2=hand,
             anchor="0 0 0", solref=sol)  # fmt: skip
    return _text(root)


def _hook(world: ET.Element, k: int, f: Mapping[str, Any], diameter_mm: float) -> None:
    """A support as the paper's hook: a post whose top, at the planned height,
    is a notch along the strand (``f["along"]``, radians) with a wall one
    diameter high on either side, so the strand cannot slide off sideways
    (none where the plan says ``walls: false``)."""
    x, y, rad, h = (f[key] * MM for key in ("x", "y", "radius", "height"))
    d = diameter_mm * MM
    along = float(f.get("along", 0.0))
    turn = f"0 0 {along:.5g}"
    wall = 0.15 * d
    _sub(world, "geom", name=f"support{k}", type="box", size=_nums((rad, rad, h / 2)),
         pos=_nums((x, y, h / 2)), euler=turn, rgba=".16 .62 .56 1")  # fmt: skip
    for side in (-1, 1) if f.get("walls", True) else ():
        off = side * (0.5 * d + 0.2 * d + wall)
        c, s = math.cos(along), math.sin(along)
        _sub(world, "geom", name=f"support{k}_wall{(side + 1) // 2}", type="box",
             size=_nums((rad, wall, d / 2)), pos=_nums((x - s * off, y + c * off, h + d / 2)),
             euler=turn, rgba=".16 .62 .56 1")  # fmt: skip


def _staple(world: ET.Element, k: int, f: Mapping[str, Any]) -> None:
    """A hold-down as a staple: two legs from the table, ``f["wire"]`` thick,
    either side of the strand, and the bar between their tops along
    ``f["heading"]`` (degrees), its top at the planned height."""
    x, y, reach, top, wire = (f[key] * MM for key in ("x", "y", "radius", "height", "wire"))
    legs = staple_legs(x, y, reach, float(f["heading"]), wire)
    bar = top - wire / 2
    if bar <= wire / 2:
        raise KnotInputError(f"plan.json: fixture {k}, a hold-down, is no taller than its wire")
    _sub(world, "geom", name=f"holddown{k}", type="capsule", size=f"{wire / 2:.5g}",
         fromto=_nums((*legs[0], bar, *legs[1], bar)), rgba=".78 .63 .2 1")  # fmt: skip
    for n, leg in enumerate(legs):
        _sub(world, "geom", name=f"holddown{k}_leg{n}", type="cylinder", size=f"{wire / 2:.5g}",
             fromto=_nums((*leg, 0.0, *leg, bar)), rgba=".78 .63 .2 1")  # fmt: skip


def _sub(parent: ET.Element, tag: str, **attributes: str) -> ET.Element:
    return ET.SubElement(parent, tag, attributes)


def _nums(values: Sequence[float] | np.ndarray, spec: str = ".5g") -> str:
    return " ".join(format(float(v), spec) for v in values)


_NOT_XML = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def _attribute_text(text: str, limit: int = 200) -> str:
    """``text`` as an attribute value can hold it: characters XML cannot
    carry (controls, lone surrogates) as ``?``, cut to ``limit`` characters
    (the value is a label; a code as typed can be thousands of characters)."""
    text = _NOT_XML.sub("?", text)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _text(root: ET.Element) -> str:
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


# ---------------------------------------------------------------------------
# The start keyframe


class Rope:
    """Where the string's vertices live in a compiled model (mjModel/mjData)."""

    def __init__(self, m: Any, mujoco: Any) -> None:
        self.flex = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_FLEX, "rope")
        self.adr = int(m.flex_vertadr[self.flex])
        self.count = int(m.flex_vertnum[self.flex])
        self.eadr = int(m.flex_elemdataadr[self.flex])
        self.bodies = m.flex_vertbodyid[self.adr : self.adr + self.count]
        self.qadr = np.array(
            [m.jnt_qposadr[m.body_jntadr[b]] if m.body_jntnum[b] == 3 else -1 for b in self.bodies]
        )

    def points(self, d: Any) -> np.ndarray:
        return np.array(d.flexvert_xpos[self.adr : self.adr + self.count])

    def set_points(self, m: Any, d: Any, x: np.ndarray) -> None:
        for i, b in enumerate(self.bodies):
            a = self.qadr[i]
            if a >= 0:
                d.qpos[a : a + 3] = x[i] - m.body_pos[b]


def _with_keyframe(scene: Scene, clearance_mm: float = 0.2, key: bool = True) -> Scene:
    """The scene with its start shape pushed clear of fixtures, table and itself
    (the plan's string touches its rods exactly and its chords cut into them)
    and, with ``key``, written into the MJCF as the keyframe ``start``."""
    m = mujoco.MjModel.from_xml_string(scene.xml)
    d = mujoco.MjData(m)
    rope = Rope(m, mujoco)
    x = np.asarray(scene.start) * MM
    rest = scene.spacing_mm * MM
    for _ in range(60):
        rope.set_points(m, d, x)
        mujoco.mj_forward(m, d)
        push = np.zeros_like(x)
        hits = np.zeros(len(x))
        for c in d.contact[: d.ncon] if d.ncon else []:
            depth = clearance_mm * MM - c.dist
            if depth <= 0:
                continue
            for side, sign in ((0, -1.0), (1, 1.0)):  # the normal points from side 0 to side 1
                if c.flex[side] == rope.flex and c.elem[side] >= 0:
                    share = 0.5 if c.flex[0] == c.flex[1] else 1.0
                    e = rope.eadr + 2 * c.elem[side]
                    for v in m.flex_elem[e : e + 2]:
                        push[v] += sign * share * depth * c.frame[:3]
                        hits[v] += 1
        if not hits.any():
            break
        push[0] = 0  # S1 is pinned
        x = _keep_lengths(x + push / np.maximum(hits, 1)[:, None], rest)
    rope.set_points(m, d, x)
    start = tuple((float(a), float(b), float(c)) for a, b, c in x / MM)
    if not key:
        return dataclasses.replace(scene, start=start)
    for hand, vertex in scene.grasp_vertex:
        d.mocap_pos[m.body(hand).mocapid[0]] = x[vertex]
    mujoco.mj_forward(m, d)
    # the MJCF is knotloom's own text, parsed back to add the keyframe as an element
    root = ET.fromstring(scene.xml, ET.XMLParser(target=ET.TreeBuilder(insert_comments=True)))
    keyframe = _sub(root, "keyframe")
    _sub(keyframe, "key", name="start", qpos=_nums(d.qpos, ".8g"),
         mpos=_nums(d.mocap_pos.ravel(), ".8g"))  # fmt: skip
    return dataclasses.replace(scene, xml=_text(root), start=start)


def _keep_lengths(x: np.ndarray, rest: float, sweeps: int = 30) -> np.ndarray:
    """Project every edge back to its rest length, S1 fixed."""
    x = x.copy()
    w = np.ones(len(x))
    w[0] = 0
    for _ in range(sweeps):
        for i in range(len(x) - 1):
            d = x[i + 1] - x[i]
            length = float(np.linalg.norm(d))
            if length < 1e-12:
                continue
            c = (length - rest) / length / (w[i] + w[i + 1])
            x[i] += w[i] * c * d
            x[i + 1] -= w[i + 1] * c * d
    return x


# ---------------------------------------------------------------------------
# Points


def _p(v: Sequence[float] | np.ndarray) -> Point:
    return (float(v[0]), float(v[1]), float(v[2]))


def _points(arr: np.ndarray) -> tuple[Point, ...]:
    return tuple(_p(p) for p in np.asarray(arr))
