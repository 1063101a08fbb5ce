"""Run a :class:`~knotloom.sim.scene.Scene` in MuJoCo and judge the result
independently: the final centreline goes through :mod:`knotloom.verify`
(closed over the top, projected, knot Floer homology), against the planned
3D string after tying and against the unknot after untangling.

A run fails when the final knot is wrong, when the rope passes through itself
(two strands overlapping by more than half a diameter at any moment), when the
solver diverges, or when it is interrupted; the result says where.
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
import time
from collections import Counter
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from tqdm import tqdm

from knotloom import schema
from knotloom.errors import RenderError, StrandsTouch
from knotloom.geometry import arc_lengths, point_at_arc, segment_distances
from knotloom.knots.identify import identify
from knotloom.mjlog import mujoco_warnings
from knotloom.sim.passes import PassWatch, Planned, vertical_gaps
from knotloom.sim.scene import DAMPING, MM, PULL_SPEED_MM_S, Mode, Move, Point, Rope, Scene
from knotloom.verify.projection import curve_code, curve_pd
from knotloom.verify.verdict import verify_curve

__all__ = [
    "STALL_STRETCH",
    "Contact",
    "CrossingGap",
    "FrameSink",
    "Overlap",
    "Simulation",
    "load",
    "planned_regrasps",
    "renderer_for",
    "segment_distances",
    "simulate",
    "warned",
]

FrameSink = Callable[[float, np.ndarray], None]
STALL_STRETCH = 1.10  # the edge stretch at which a hand holding the string stops (a force limit)


@dataclass(frozen=True)
class CrossingGap:
    """A planned crossing after the run: where it is, the planned vertical
    distance of the over-strand's centreline above the under-strand's, and the
    simulated one (negative when the strands swapped; ``None`` when the
    crossing is gone)."""

    label: int | str
    x: float
    y: float
    planned_mm: float
    simulated_mm: float | None
    at_pass_mm: float | None = None  # when the tip passed it (tying; None: it never did)


@dataclass(frozen=True)
class Contact:
    """The hardest an arm's geom ``geom`` pressed on ``other`` (``string`` or a
    fixture's geom) during a run: the peak normal force, when, in which move;
    and how deep the two ever overlapped (for the string, leaving out the cord
    held between the fingers, which the grasp squeezes), when and in which move."""

    geom: str
    other: str
    max_force_n: float
    time_s: float
    move: str
    depth_mm: float = 0.0
    depth_time_s: float = 0.0
    depth_move: str = ""

    def to_json(self) -> dict[str, object]:
        return {
            "geom": self.geom,
            "other": self.other,
            "max_force_n": round(self.max_force_n, 3),
            "time_s": round(self.time_s, 3),
            "move": self.move,
            "depth_mm": round(self.depth_mm, 3),
            "depth_time_s": round(self.depth_time_s, 3),
            "depth_move": self.depth_move,
        }


@dataclass(frozen=True)
class Overlap:
    """The deepest rope-rope overlap of a run (2 radii minus the distance of the
    two centrelines), when and where it happened."""

    depth_mm: float
    time_s: float
    point: Point
    move: str
    near: int | str | None  # the nearest planned crossing


@dataclass(frozen=True)
class Simulation:
    """The outcome of a run (the ``knotloom.sim/1`` object)."""

    mode: Mode
    knot: str
    success: bool
    failure: str | None
    final_points: tuple[Point, ...]
    final_knot: str
    verification: Any  # knotloom.verify.Verification
    overlap: Overlap
    crossings: tuple[CrossingGap, ...]
    max_stretch: float
    sim_time_s: float
    wall_time_s: float
    interrupted: bool
    events: tuple[str, ...]  # what the run did that the moves did not say, such as a stalled pull
    vertices: int
    spacing_mm: float
    robot: str = "none"  # "none": the mocap hands
    regrasps_planned: int = 0
    regrasps_executed: int = 0
    arm_contacts: tuple[Contact, ...] = ()  # arm geoms against the string
    fixture_contacts: tuple[Contact, ...] = ()  # arm geoms against rods, supports, table

    @property
    def max_overlap_mm(self) -> float:
        return self.overlap.depth_mm

    @property
    def real_time_factor(self) -> float:
        return self.sim_time_s / self.wall_time_s if self.wall_time_s else math.inf

    def to_json(self) -> dict[str, object]:
        o = self.overlap
        return {
            "schema": schema.SIM,
            "knot": self.knot,
            "mode": self.mode,
            "success": self.success,
            "failure": self.failure,
            "final_knot": self.final_knot,
            "verification": self.verification.to_json(),
            "max_overlap_mm": round(o.depth_mm, 3),
            "max_overlap": {
                "time_s": round(o.time_s, 3),
                "point": [round(v, 2) for v in o.point],
                "move": o.move,
                "near_crossing": o.near,
            },
            "crossings": [
                {
                    "label": c.label,
                    "x": round(c.x, 2),
                    "y": round(c.y, 2),
                    "planned_mm": round(c.planned_mm, 3),
                    "simulated_mm": None if c.simulated_mm is None else round(c.simulated_mm, 3),
                    "at_pass_mm": None if c.at_pass_mm is None else round(c.at_pass_mm, 3),
                }
                for c in self.crossings
            ],
            "max_stretch": round(self.max_stretch, 4),
            "sim_time_s": round(self.sim_time_s, 3),
            "wall_time_s": round(self.wall_time_s, 3),
            "real_time_factor": round(self.real_time_factor, 3),
            "interrupted": self.interrupted,
            "events": list(self.events),
            "robot": self.robot,
            "regrasps_planned": self.regrasps_planned,
            "regrasps_executed": self.regrasps_executed,
            "arm_contacts": [c.to_json() for c in self.arm_contacts],
            "fixture_contacts": [c.to_json() for c in self.fixture_contacts],
            "vertices": self.vertices,
            "spacing_mm": round(self.spacing_mm, 3),
            "final_points": [[round(v, 3) for v in p] for p in self.final_points],
        }


def load(scene: Scene) -> tuple[Any, Any, Rope]:
    """The compiled model at the start keyframe, with the vertex damping set."""
    m = mujoco.MjModel.from_xml_string(scene.xml)
    d = mujoco.MjData(m)
    key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "start")
    if key >= 0:
        mujoco.mj_resetDataKeyframe(m, d, key)
    slide = np.flatnonzero(m.jnt_type == mujoco.mjtJoint.mjJNT_SLIDE)
    m.dof_damping[m.jnt_dofadr[slide]] = DAMPING
    mujoco.mj_forward(m, d)
    return m, d, Rope(m, mujoco)


def simulate(
    scene: Scene,
    *,
    progress: bool = False,
    on_frame: FrameSink | None = None,
    fps: float = 10.0,
    frame_size: tuple[int, int] = (640, 480),
) -> Simulation:
    """Run every move of ``scene`` and judge the final centreline.

    ``on_frame(t, rgb)`` receives an offscreen frame every ``1/fps`` simulated
    seconds. Ctrl-C stops the run between steps; the result then records what
    was reached, with ``interrupted`` set. MuJoCo's warnings go among the
    result's events (:func:`knotloom.mjlog.mujoco_warnings`), never into a
    log file in the current directory.
    """
    with mujoco_warnings() as said:
        result = _simulate(scene, progress, on_frame, fps, frame_size)
    return warned(result, said)


def warned(result: Simulation, said: Counter[str]) -> Simulation:
    """``result`` with MuJoCo's warnings ``said`` during the run among its events."""
    lines = (f"MuJoCo warned{f' {n} times' if n > 1 else ''}: {w}" for w, n in said.items())
    return dataclasses.replace(result, events=(*result.events, *lines))


def _simulate(
    scene: Scene,
    progress: bool,
    on_frame: FrameSink | None,
    fps: float,
    frame_size: tuple[int, int],
) -> Simulation:
    if on_frame is not None and "mujoco" not in sys.modules:
        os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen frames; osmesa works as well
    m, d, rope = load(scene)
    dt = float(m.opt.timestep)
    r = scene.diameter_mm / 2
    rest = scene.spacing_mm
    hands = {name: int(m.body(name).mocapid[0]) for name in _hand_names(scene)}
    eq = {
        name: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, name)
        for name, _ in scene.grasp_vertex
    }
    vertex_of = dict(scene.grasp_vertex)
    planned = _planned_crossings(scene)
    watch = PassWatch(planned, scene.diameter_mm)  # untangling plans no crossing: it sees none
    pairs = np.triu_indices(scene.vertices - 1, k=2)  # segments sharing no vertex
    worst = Overlap(0.0, 0.0, (0.0, 0.0, 0.0), "start", None)
    stretch = 1.0
    stalls: list[str] = []
    failure = None
    interrupted = False
    renderer = camera = None
    if on_frame is not None:
        renderer = renderer_for(m, frame_size)
        camera = _camera(mujoco, scene)
    next_frame = 0.0
    handovers = 0  # regrasp (grasp) moves run to their end: the mocap hands' re-grasps
    total = sum(max(1, round(mv.duration_s / dt)) for mv in scene.moves)
    bar = tqdm(total=total, unit="step", disable=not progress, leave=False, file=sys.stderr)
    wall = time.perf_counter()
    moves = list(scene.moves)
    stalled_pull: Move | None = None
    try:
        while moves:
            move = moves.pop(0)
            bar.set_description(move.kind)
            for name, e in eq.items():
                on = name in move.grips
                if on and not d.eq_active[e]:  # take hold where the string is now
                    d.mocap_pos[hands[name]] = rope.points(d)[vertex_of[name]]
                d.eq_active[e] = on
            routes = {
                name: _route(np.array(d.mocap_pos[hands[name]]), np.asarray(way) * MM)
                for name, way in move.paths
            }
            steps = max(1, round(move.duration_s / dt))
            stalled = False
            for k in range(1, steps + 1):
                u = _min_jerk(k / steps)
                for name, route in routes.items():
                    if not (stalled and name in move.grips):
                        d.mocap_pos[hands[name]] = route(u)
                mujoco.mj_step(m, d)
                if not np.isfinite(d.qpos).all():
                    failure = f"the solver diverged at t = {d.time:.2f} s ({move.kind})"
                    break
                depth, where = _self_contact(d, rope.flex)
                if k % 10 == 0:
                    x = rope.points(d) / MM
                    g_depth, g_where = _geometric_overlap(x, r, pairs)
                    if g_depth > depth:
                        depth, where = g_depth, g_where * MM
                    now = float(np.linalg.norm(np.diff(x, axis=0), axis=1).max() / rest)
                    stretch = max(stretch, now)
                    watch.observe(x)
                    # an arm pulls up to a force limit: a taut string stops the hand
                    if move.paths and move.grips and now > STALL_STRETCH and not stalled:
                        stalled = True
                        stalls.append(f"{move.note} stopped at t = {d.time:.2f} s: string taut")
                if depth > worst.depth_mm:
                    where_mm = np.asarray(where) / MM
                    p = (float(where_mm[0]), float(where_mm[1]), float(where_mm[2]))
                    worst = Overlap(depth, float(d.time), p, move.kind, _nearest(planned, p))
                # renderer is set only with on_frame; testing both narrows on_frame too
                if renderer is not None and on_frame is not None and d.time >= next_frame - 1e-9:
                    renderer.update_scene(d, camera=camera)
                    on_frame(float(d.time), renderer.render())
                    next_frame += 1.0 / fps
                if k % 25 == 0:
                    bar.update(25)
                    bar.set_postfix_str(f"t = {d.time:.1f} s", refresh=False)
            if failure:
                break
            handovers += move.kind in ("regrasp", "grasp")
            if move.kind == "pull" and stalled:
                stalled_pull = move
            elif move.kind == "lift" and stalled_pull is not None:
                # the pins held the pulled string taut; with them out, pull on
                moves.insert(0, _pull_on(stalled_pull, d, hands))
                stalls.append(f"{stalled_pull.note}: pulled on at t = {d.time:.2f} s, the pins out")
                total += round(moves[0].duration_s / dt)
                bar.total = total
                stalled_pull = None
    except KeyboardInterrupt:
        interrupted = True
        failure = f"interrupted at t = {d.time:.2f} s"
    finally:
        bar.close()
        if renderer is not None:
            renderer.close()
    wall = time.perf_counter() - wall
    final = rope.points(d) / MM
    result = _judge(
        scene, final, worst, stretch, float(d.time), wall, failure, interrupted, planned, stalls,
        at_pass=watch.at_pass,
    )  # fmt: skip
    return dataclasses.replace(
        result, regrasps_planned=planned_regrasps(scene), regrasps_executed=handovers
    )


def _pull_on(pull: Move, d: Any, hands: Mapping[str, int]) -> Move:
    """The rest of a pull that stopped taut, from where its hand stands."""
    ((name, way),) = pull.paths
    here = np.asarray(d.mocap_pos[hands[name]]) / MM
    left = float(np.linalg.norm(np.asarray(way[-1]) - here))
    return dataclasses.replace(
        pull, duration_s=max(2.0, left / PULL_SPEED_MM_S), note=f"{pull.note}, again"
    )


def renderer_for(m: Any, frame_size: tuple[int, int]) -> Any:
    """An offscreen renderer of ``m``; without GL, a :class:`RenderError` that
    says which backend failed and what it needs."""
    try:
        return mujoco.Renderer(m, height=frame_size[1], width=frame_size[0])
    except Exception as error:
        backend = os.environ.get("MUJOCO_GL", "glfw")
        raise RenderError(
            f"offscreen rendering failed with MUJOCO_GL={backend} ({error}); "
            "EGL needs libegl1 and libegl-mesa0, MUJOCO_GL=osmesa needs libosmesa6"
        ) from None


def planned_regrasps(scene: Scene) -> int:
    """The re-grasps the plan orders in this run: its ``regrasp`` moves when
    tying, its grasps of the string (one per pull) when untangling."""
    return sum(move.kind in ("regrasp", "grasp") for move in scene.moves)


def _hand_names(scene: Scene) -> list[str]:
    names = {name for name, _ in scene.grasp_vertex}
    for move in scene.moves:
        names |= {name for name, _ in move.paths}
    return sorted(names)


def _route(start: np.ndarray, way: np.ndarray) -> Callable[[float], np.ndarray]:
    """The point at fraction u of the polyline from ``start`` through ``way``."""
    pts = np.vstack([start, way])
    run = arc_lengths(pts)
    if run[-1] == 0:
        return lambda u: pts[0]

    def at(u: float) -> np.ndarray:
        return point_at_arc(pts, run, u * run[-1])

    return at


def _min_jerk(u: float) -> float:
    """0 to 1 with zero velocity and acceleration at both ends."""
    u = min(max(u, 0.0), 1.0)
    return u**3 * (10 - 15 * u + 6 * u * u)


def _self_contact(d: Any, flex: int) -> tuple[float, np.ndarray]:
    """The deepest rope-rope contact the collider reports (mm of overlap)."""
    n = d.ncon
    if not n:
        return 0.0, np.zeros(3)
    pair = d.contact.flex[:n]
    mine = np.flatnonzero((pair[:, 0] == flex) & (pair[:, 1] == flex))
    if not len(mine):
        return 0.0, np.zeros(3)
    dist = d.contact.dist[:n][mine]
    k = int(np.argmin(dist))
    return float(-dist[k] / MM), np.array(d.contact.pos[:n][mine[k]])


def _geometric_overlap(
    x: np.ndarray, radius: float, pairs: tuple[np.ndarray, np.ndarray]
) -> tuple[float, np.ndarray]:
    """The deepest overlap between the segment pairs ``pairs`` (those that share
    no vertex), and where."""
    i, j = pairs
    dist = segment_distances(x[i], x[i + 1], x[j], x[j + 1])
    k = int(np.argmin(dist))
    return float(2 * radius - dist[k]), (x[i[k]] + x[i[k] + 1] + x[j[k]] + x[j[k] + 1]) / 4


def _planned_crossings(scene: Scene) -> list[Planned]:
    """The planned crossings with the plan's labels (passages in string order)."""
    if scene.target is None:
        return []
    target = np.asarray(scene.target)
    run = arc_lengths(target)
    gaps = vertical_gaps(target)

    def arc(s: float) -> float:
        return float(np.interp(s, np.arange(len(run)), run))

    passages = sorted((arc(s), n) for n, g in enumerate(gaps) for s in g[2:4])
    label: dict[int, int | str] = {}
    if len(passages) == len(scene.labels):
        for (_, n), lab in zip(passages, scene.labels, strict=True):
            label.setdefault(n, lab)
    return [
        Planned(label.get(n, n + 1), g[0], g[1], g[4] > 0, abs(g[4]), (arc(g[2]), arc(g[3])))
        for n, g in enumerate(gaps)
    ]


def _nearest(planned: list[Planned], p: Point) -> int | str | None:
    if not planned:
        return None
    c = min(planned, key=lambda c: math.hypot(c.x - p[0], c.y - p[1]))
    return c.label


def _crossing_gaps(
    scene: Scene,
    final: np.ndarray,
    planned: list[Planned],
    at_pass: Mapping[int | str, float] | None = None,
) -> tuple[CrossingGap, ...]:
    """Each planned crossing in the final centreline: the crossing seen from
    above whose two strands lie nearest the planned places along the string
    (the string slides round its fixtures, so places, not positions, are kept)."""
    found = vertical_gaps(final)
    spacing, near = scene.spacing_mm, 8 * scene.diameter_mm
    out = []
    for c in planned:
        best = None
        for g in found:
            off = max(abs(g[2] * spacing - c.arcs_mm[0]), abs(g[3] * spacing - c.arcs_mm[1]))
            if off < near and (best is None or off < best[0]):
                best = (off, c.separation(g))
        sim = None if best is None else best[1]
        passed = None if at_pass is None else at_pass.get(c.label)
        out.append(CrossingGap(c.label, c.x, c.y, c.gap_mm, sim, passed))
    return tuple(out)


def _judge(
    scene: Scene,
    final: np.ndarray,
    worst: Overlap,
    stretch: float,
    sim_time: float,
    wall: float,
    failure: str | None,
    interrupted: bool,
    planned: list[Planned],
    events: list[str],
    at_pass: Mapping[int | str, float] | None = None,
) -> Simulation:
    if scene.target is None:
        verdict = verify_curve(final, [])
    else:
        target = np.asarray(scene.target)
        verdict = verify_curve(final, curve_pd(target), curve_code(target, closed=False))
    try:
        name = identify(curve_pd(final))
    except (StrandsTouch, ValueError) as error:
        name = f"undecided ({error})"
    r = scene.diameter_mm / 2
    if failure is None and worst.depth_mm > r:
        where = f" near crossing {worst.near}" if worst.near is not None else ""
        failure = (
            f"the rope passed through itself{where}: strands overlapped by "
            f"{worst.depth_mm:.1f} mm at t = {worst.time_s:.2f} s during {worst.move}"
        )
    gaps = _crossing_gaps(scene, final, planned, at_pass)
    swapped = [c for c in gaps if c.simulated_mm is not None and c.simulated_mm < 0]
    lost = [c for c in gaps if c.simulated_mm is None]
    where = "".join(
        [
            "; over and under swapped at "
            + ", ".join(f"crossing {c.label} ({c.simulated_mm:+.1f} mm)" for c in swapped)
            if swapped
            else "",
            "; gone: " + ", ".join(f"crossing {c.label}" for c in lost) if lost else "",
        ]
    )
    if failure is None and not verdict.knot_match:
        wanted = "the unknot" if scene.target is None else scene.knot
        failure = f"the string ended as {name}, not {wanted}{where}"
    if failure is None and verdict.mirror:
        failure = f"the string ended as the mirror image of {scene.knot}{where}"
    if failure is None and swapped:
        failure = f"the knot is right but {where[2:]}"
    return Simulation(
        mode=scene.mode,
        knot=scene.knot,
        success=failure is None,
        failure=failure,
        final_points=tuple((float(a), float(b), float(c)) for a, b, c in final),
        final_knot=name,
        verification=verdict,
        overlap=worst,
        crossings=gaps,
        max_stretch=stretch,
        sim_time_s=sim_time,
        wall_time_s=wall,
        interrupted=interrupted,
        events=tuple(events),
        vertices=scene.vertices,
        spacing_mm=scene.spacing_mm,
    )


def _camera(mujoco: Any, scene: Scene) -> Any:
    pts = np.asarray(scene.start)
    cam = mujoco.MjvCamera()
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    cam.lookat[:] = (lo + hi) / 2 * MM
    cam.lookat[2] = 0.01
    cam.distance = float(np.ptp(pts[:, :2], axis=0).max()) * MM * 1.9
    cam.azimuth, cam.elevation = 120.0, -55.0
    return cam
