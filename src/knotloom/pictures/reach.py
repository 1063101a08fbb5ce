"""The reach map: the board seen from above with the arms that work it.

Two panels. The work cell: each arm's base (a square, with an arrow along
its x axis), the area it reaches at the waypoints' height with the tool
pointing down (:func:`knotloom.robots.reach.reach_area`; shaded darker
where every joint keeps the placement's margin), the board's fixtures and
the string. The board: the same, closer, with every plan waypoint coloured
by the least joint margin of the arm at it in the trajectory (degrees, or
mm for a sliding joint, as :meth:`Robot.margins` gives), the least marked,
and each re-grasp's two ends (a pair's hand-over) ringed.

Imported on its own (not from :mod:`knotloom.pictures`): it loads MuJoCo.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Rectangle

from knotloom.geometry import staple_legs
from knotloom.pictures.svg import HOLD_DOWN
from knotloom.robots.placement import MARGIN_DEG, MARGIN_MM
from knotloom.robots.reach import ReachArea, reach_area, waypoint_margins
from knotloom.robots.workcell import workcell

if TYPE_CHECKING:
    from knotloom.robots.trajectory import Trajectory

__all__ = ["ReachMap", "reach_map"]

_ARM_COLOURS = ("#3a7ca5", "#d1495b")
_STRING, _FIXTURE = "#1b2a41", "#8d99ae"
_BODKIN = "#c9a227"  # the brass of the simulated bodkin


@dataclass(frozen=True, eq=False)
class ReachMap:
    """The figure and what it took: ``seconds`` (areas, margins and drawing)
    and the least waypoint margin (``least``, in ``least_unit``)."""

    figure: Figure
    seconds: float
    least: float
    least_unit: str


def _draw_cell(
    ax: Axes, plan: Mapping[str, Any], areas: list[ReachArea], names: list[str], need: float
) -> None:
    for area, colour in zip(areas, _ARM_COLOURS, strict=False):
        ax.contourf(area.x, area.y, area.margin, [0.0, need], colors=[colour], alpha=0.15)
        ax.contourf(area.x, area.y, area.margin, [need, 1e9], colors=[colour], alpha=0.35)
        ax.contour(area.x, area.y, area.margin, [0.0], colors=[colour], linewidths=1.0)
    for f in plan.get("fixtures", []):
        x, y, rad = float(f["x"]), float(f["y"]), float(f["radius"])
        if f.get("kind") == "rod":
            ax.add_patch(Circle((x, y), rad, color=_FIXTURE, zorder=3))
        elif f.get("kind") == "hold-down":  # a staple's bar, over the string it holds
            legs = np.array(staple_legs(x, y, rad, float(f["heading"]), float(f["wire"])))
            ax.plot(legs[:, 0], legs[:, 1], color=HOLD_DOWN, lw=2.0, zorder=4.5)
        else:
            ax.add_patch(Rectangle((x - rad, y - rad), 2 * rad, 2 * rad, color=_FIXTURE, zorder=3))
    pts = np.asarray(plan.get("string", {}).get("points", []), dtype=float).reshape(-1, 3)
    if len(pts):
        ax.plot(pts[:, 0], pts[:, 1], color=_STRING, lw=1.2, zorder=4)
    for area, name, colour in zip(areas, names, _ARM_COLOURS, strict=False):
        b = area.base
        t = math.radians(b.yaw_deg)
        ax.plot(b.x_mm, b.y_mm, "s", ms=9, color=colour, mec="black", zorder=5)
        ax.annotate(
            "", xy=(b.x_mm + 120 * math.cos(t), b.y_mm + 120 * math.sin(t)),
            xytext=(b.x_mm, b.y_mm), arrowprops={"arrowstyle": "->", "color": colour, "lw": 1.5},
            zorder=5,
        )  # fmt: skip
        label = "base" if len(areas) == 1 else f"{name} base"
        ax.annotate(
            f"{label}\n{b.text()}", (b.x_mm, b.y_mm), xytext=(0, -14),
            textcoords="offset points", ha="center", va="top", fontsize=8,
        )  # fmt: skip


def reach_map(plan: Mapping[str, Any], t: Trajectory) -> ReachMap:
    """The reach map of trajectory ``t`` for ``plan`` (a ``plan.json`` object)."""
    start = time.perf_counter()
    r = t.robot
    wp = t.waypoints
    z = float(np.median(wp[:, 2])) if len(wp) else 0.0
    areas = [reach_area(r, b, z) for b in t.bases]
    cell = workcell(plan, r, t.bases)
    q = np.vstack([p.positions for p in t.phases]) if t.phases else np.zeros((0, len(t.lower)))
    joints, arm_of, _ = waypoint_margins(cell, q, wp)
    margin = joints.min(axis=1) if len(joints) else np.zeros(0)
    names = [p.rstrip("/") for p in t.prefixes]
    need = MARGIN_DEG  # = MARGIN_MM for a sliding joint
    sliding = [j for j, p in zip(r.joints, r.prismatic, strict=True) if p]
    unit = "deg" + (f"; mm for the sliding {', '.join(sliding)}" if sliding else "")
    need_text = f"{need:g} deg" + (f" ({MARGIN_MM:g} mm)" if sliding else "")

    def arm_text(name: str) -> str:
        return "the arm" if r.arms == 1 else f"the {name} arm"

    # the cell panel holds every arm's whole area, the bases and the board
    inside = [a.margin >= 0 for a in areas]
    xs = np.concatenate([wp[:, 0], *(a.x[k] for a, k in zip(areas, inside, strict=True))])
    ys = np.concatenate([wp[:, 1], *(a.y[k] for a, k in zip(areas, inside, strict=True))])
    xs = np.concatenate([xs, [b.x_mm for b in t.bases]])
    ys = np.concatenate([ys, [b.y_mm for b in t.bases]])
    pad = 60.0
    cell_lo = np.array([xs.min(), ys.min()]) - pad
    cell_hi = np.array([xs.max(), ys.max()]) + pad
    lo, hi = wp[:, :2].min(axis=0) - 25.0, wp[:, :2].max(axis=0) + 25.0
    cell_w = float((cell_hi - cell_lo)[0] / (cell_hi - cell_lo)[1])
    board_w = float((hi - lo)[0] / (hi - lo)[1]) * 1.25  # and its colour bar
    fig, (whole, board) = plt.subplots(
        1, 2, figsize=(4.6 * (cell_w + board_w) + 1.2, 5.8),
        gridspec_kw={"width_ratios": [cell_w, board_w]},
    )  # fmt: skip
    fig.suptitle(
        f"{t.knot}: reach map of the {r.name} "
        f"(tool pointing down at z = {z:.0f} mm, the waypoints' median height)",
        fontsize=12,
        parse_math=False,  # the knot's name comes from plan.json: a $ in it is text
    )
    for ax in (whole, board):
        _draw_cell(ax, plan, areas, names, need)
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.grid(True, lw=0.3, alpha=0.5)
    whole.set_xlim(cell_lo[0], cell_hi[0])
    whole.set_ylim(cell_lo[1], cell_hi[1])
    whole.set_title("the work cell: bases and reach", fontsize=10)
    whole.add_patch(
        Rectangle(tuple(lo), *(hi - lo), fill=False, ls="--", lw=0.8, color="black", zorder=6)
    )
    board.set_xlim(lo[0], hi[0])
    board.set_ylim(lo[1], hi[1])
    board.set_title("the board (dashed box): waypoints by joint margin", fontsize=10)
    vmax = max(float(margin.max()) if len(margin) else 1.0, need * 2)
    sc = board.scatter(
        wp[:, 0], wp[:, 1], c=margin, cmap="viridis", vmin=0.0, vmax=vmax, s=22,
        edgecolors="black", linewidths=0.3, zorder=7,
    )  # fmt: skip
    if t.bodkin is not None:  # the bodkin as its push starts, in its run-up
        a, e = np.asarray(t.bodkin.grip_start), np.asarray(t.bodkin.grip_end)
        point = a + t.bodkin.reach_mm * (e - a) / np.linalg.norm(e - a)
        board.plot([a[0], point[0]], [a[1], point[1]], color=_BODKIN, lw=2.2, zorder=6)
    ends = t.regrasps
    if len(ends):  # where the string is let go and grasped again (handed over, for a pair)
        board.scatter(
            ends[:, 0], ends[:, 1], s=150, facecolors="none", edgecolors="#e4572e",
            linewidths=1.4, zorder=6,
        )  # fmt: skip
    bar = fig.colorbar(sc, ax=board, shrink=0.85, pad=0.02)
    bar.set_label(f"least joint margin at the waypoint ({unit})")
    least, least_unit = math.inf, "deg"
    if len(margin):
        k = int(np.argmin(margin))
        least = float(margin[k])
        j = int(np.argmin(joints[k]))
        least_unit = r.unit(j)
        board.plot(wp[k, 0], wp[k, 1], "o", ms=14, mfc="none", mec="black", mew=1.4, zorder=8)
        board.set_title(
            "the board (dashed box): waypoints by joint margin\n"
            f"least {least:.1f} {least_unit} (black ring: {arm_text(names[int(arm_of[k])])}, "
            f"{r.joints[j]} at ({wp[k, 0]:.0f}, {wp[k, 1]:.0f}, {wp[k, 2]:.0f}) mm)",
            fontsize=10,
        )
    handles: list[Any] = []
    for name, colour in zip(names, _ARM_COLOURS, strict=False):
        handles += [
            Patch(color=colour, alpha=0.15, label=f"{arm_text(name)} reaches, tool down"),
            Patch(color=colour, alpha=0.4, label=f"... every joint {need_text} from its limits"),
        ]
    handles += [
        Line2D([], [], color=_STRING, lw=1.2, label="the string's planned path"),
        *(
            [Line2D([], [], color=_BODKIN, lw=2.2, label="the bodkin as its push starts")]
            if t.bodkin is not None
            else []
        ),
        Line2D([], [], ls="", marker="o", color=_FIXTURE, label="rods and supports"),
        *(
            [Line2D([], [], color=HOLD_DOWN, lw=2.0, label="hold-downs")]
            if any(f.get("kind") == "hold-down" for f in plan.get("fixtures", []))
            else []
        ),
        Line2D([], [], ls="", marker="s", color="grey", mec="black", label="base (arrow: its x)"),
        Line2D(
            [], [], ls="", marker="o", ms=10, mfc="none", mec="#e4572e",
            label="re-grasp: let go, grasp again"
            + (" (hand-over)" if r.arms > 1 and t.bodkin is None else ""),
        ),
    ]  # fmt: skip
    fig.legend(handles=handles, loc="lower center", ncol=5, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.11, 1, 0.95))
    return ReachMap(fig, time.perf_counter() - start, least, least_unit)
