"""Step panels, a 3D view and simulation frames (matplotlib).

The panels follow the paper's figures 4, 6 and 12: the layout with its
fixtures, the warp laid with the weft part still free, the straight weft
pass, and each untangling pull (the cells, their largest inscribed circles,
the rod's vectors, the grasp and the pull).
"""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from knotloom.files import atomic_path
from knotloom.planning.fixtures import Fixtures
from knotloom.planning.motion import MotionPlan
from knotloom.planning.untangle import Untangle

__all__ = [
    "FrameWriter",
    "Panel",
    "panels",
    "untangle_panels",
    "view3d",
    "write_centreline",
    "write_panels",
]

if TYPE_CHECKING:
    from PIL import Image

    from knotloom.sim.run import Simulation
    from knotloom.sim.scene import Scene

STRING, WEFT, ROD, SUPPORT, CELL = "#1b2a41", "#e4572e", "#8d99ae", "#2a9d8f", "#5c7c8a"


@dataclass(frozen=True)
class Panel:
    """One step picture: its file stem (``NN-name``) and its figure."""

    name: str
    figure: Figure


def _plan_axes(title: str) -> tuple[Figure, plt.Axes]:
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=11)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    return fig, ax


def _draw_string(
    ax: plt.Axes, pts: np.ndarray, upto: int | None = None, fix: Fixtures | None = None
) -> None:
    """The string seen from above (the part after ``upto`` dashed, not laid yet);
    with ``fix``, each under-passage broken by a halo round the over-strand."""
    laid = pts if upto is None else pts[: upto + 1]
    ax.plot(laid[:, 0], laid[:, 1], color=STRING, lw=2.5, solid_capstyle="round", zorder=2)
    if fix is not None:
        code = fix.shape.layout.weave.code
        gap = fix.shape.layout.pitch / 5
        for i, (_, over) in zip(fix.passage_points(), code.entries(), strict=True):
            if not over or (upto is not None and i > upto):
                continue
            piece = [pts[i] + gap * _unit(pts[j] - pts[i]) for j in (i - 1, i + 1)]
            xy = np.array([piece[0], pts[i], piece[1]])[:, :2]
            ax.plot(xy[:, 0], xy[:, 1], color="white", lw=7, zorder=2.4)
            ax.plot(xy[:, 0], xy[:, 1], color=STRING, lw=2.5, zorder=2.5)
    if upto is not None:
        ax.plot(pts[upto:, 0], pts[upto:, 1], color=STRING, lw=1.2, ls=(0, (2, 2)), zorder=1)
    ax.plot(*pts[0, :2], "o", color=STRING, ms=6, zorder=3)
    ax.annotate("S1", _xy(pts[0]), textcoords="offset points", xytext=(6, 6), fontsize=9)
    ax.plot(*pts[-1, :2], "o", color=WEFT, ms=6, zorder=3)
    ax.annotate("tip", _xy(pts[-1]), textcoords="offset points", xytext=(6, 6), fontsize=9)


def _xy(p: np.ndarray) -> tuple[float, float]:
    """A point's x and y as the pair matplotlib's annotate takes."""
    return (float(p[0]), float(p[1]))


def _unit(v: np.ndarray) -> np.ndarray:
    return v / max(float(np.linalg.norm(v)), 1e-12)


def _draw_fixtures(ax: plt.Axes, fix: Fixtures) -> None:
    for f in fix.items:
        if f.kind == "rod":
            ax.add_patch(plt.Circle((f.x, f.y), f.radius, color=ROD, zorder=1.5))
        else:
            ax.add_patch(
                plt.Rectangle(
                    (f.x - f.radius, f.y - f.radius),
                    2 * f.radius,
                    2 * f.radius,
                    color=SUPPORT,
                    zorder=1.5,
                )
            )


def _label_crossings(ax: plt.Axes, fix: Fixtures) -> None:
    code = fix.shape.layout.weave.code
    pts = fix.array
    seen = set()
    for p, i in enumerate(fix.passage_points()):
        label = code.labels[p]
        if label not in seen:
            seen.add(label)
            ax.annotate(
                code.user(label),
                _xy(pts[i]),
                textcoords="offset points",
                xytext=(5, -11),
                fontsize=8,
                weight="bold",
                color=STRING,
            )


def panels(fix: Fixtures, moves: MotionPlan, undo: Untangle | None = None) -> list[Panel]:
    """The step panels, in the order a person follows them."""
    pts = fix.array
    lay = fix.shape.layout
    out = []

    fig, ax = _plan_axes(f"1. Layout and fixtures: {fix.rods} rods, {fix.supports} supports")
    _draw_fixtures(ax, fix)
    _draw_string(ax, pts, fix=fix)
    _label_crossings(ax, fix)
    for line in lay.weft_lines:
        a, b = pts[fix.path_index[line.first]], pts[fix.path_index[line.last]]
        ax.plot([a[0], b[0]], [a[1], b[1]], color=WEFT, lw=8, alpha=0.3, zorder=0)
    out.append(Panel("01-layout", fig))

    weaves = [p for p in moves.phases if p.kind == "weave"]
    for n, ph in enumerate(weaves, 1):
        start = ph.span[0]
        fig, ax = _plan_axes(f"{2 * n}. Lay the warp up to weaving sequence {ph.sequence}")
        _draw_fixtures(ax, fix)
        _draw_string(ax, pts, upto=start, fix=fix)
        _label_crossings(ax, fix)
        out.append(Panel(f"{2 * n:02d}-warp-{ph.sequence}", fig))

        fig, ax = _plan_axes(f"{2 * n + 1}. Re-grasp, then one straight weft pass")
        _draw_fixtures(ax, fix)
        _draw_string(ax, pts, fix=fix)
        a, b = np.asarray(ph.waypoints[0]), np.asarray(ph.waypoints[-1])
        ax.annotate("", _xy(b), _xy(a), arrowprops={"arrowstyle": "-|>", "color": WEFT, "lw": 3})
        _label_crossings(ax, fix)
        out.append(Panel(f"{2 * n + 1:02d}-weft-{ph.sequence}", fig))

    if undo is not None:
        out += untangle_panels(undo, first=len(out) + 1)
    return out


def untangle_panels(undo: Untangle, first: int = 1) -> list[Panel]:
    """Two panels per pull: the rod aligning the cells, then the grasp and pull."""
    out = []
    step = first
    if undo is not None:
        for n, pull in enumerate(undo.pulls, 1):
            fig, ax = _plan_axes(f"{step}. Untangle, pull {n}: align with the rod")
            before = np.asarray(pull.points)
            _draw_string(ax, before)
            for cell in pull.cells:
                poly = np.asarray(cell.polygon)
                ax.fill(poly[:, 0], poly[:, 1], color=CELL, alpha=0.15)
            for c in pull.circles:
                ax.add_patch(plt.Circle(c.centre, c.radius, fill=False, color=CELL, lw=1.2))
                ax.annotate(c.cell, c.centre, fontsize=9, ha="center", color=CELL)
            for v in pull.vectors:
                ax.plot(*v.point[:2], marker="^" if v.direction > 0 else "v", color=WEFT, ms=10)
            rod = np.asarray(pull.rod_path)
            if len(rod):
                ax.plot(rod[:, 0], rod[:, 1], color=ROD, lw=4, alpha=0.8)
            out.append(Panel(f"{step:02d}-untangle-{n}-rod", fig))
            step += 1
            fig, ax = _plan_axes(
                f"{step}. Untangle, pull {n}: grasp and pull (left: {pull.remaining_knot})"
            )
            _draw_string(ax, np.asarray(pull.remaining))
            g, e = np.asarray(pull.pull_start), np.asarray(pull.pull_end)
            ax.plot(*g[:2], "s", color=WEFT, ms=8)
            arrow = {"arrowstyle": "-|>", "color": WEFT, "lw": 3}
            ax.annotate("", _xy(e), _xy(g), arrowprops=arrow)
            out.append(Panel(f"{step:02d}-untangle-{n}-pull", fig))
            step += 1
    return out


def write_panels(directory: Path, items: list[Panel]) -> list[Path]:
    """Each panel as NN-name.svg and NN-name.png, written atomically."""
    written = []
    for panel in items:
        for ext in ("svg", "png"):
            target = directory / f"{panel.name}.{ext}"
            with atomic_path(target) as tmp:
                panel.figure.savefig(tmp, format=ext, dpi=110, bbox_inches="tight")
            written.append(target)
        plt.close(panel.figure)
    return written


def view3d(fix: Fixtures, title: str = "") -> Figure:
    """The string, rods and supports in 3D."""
    pts = fix.array
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], color=STRING, lw=2.5)
    for line in fix.shape.layout.weft_lines:
        a, b = pts[fix.path_index[line.first]], pts[fix.path_index[line.last]]
        ax.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], color=WEFT, lw=5, alpha=0.6)
    for f in fix.items:
        color = ROD if f.kind == "rod" else SUPPORT
        ax.plot([f.x, f.x], [f.y, f.y], [0, f.height], color=color, lw=4 if f.kind == "rod" else 3)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    span = np.ptp(pts[:, :2], axis=0).max()
    ax.set_box_aspect((1, 1, max(0.15, float(np.ptp(pts[:, 2])) / span * 2)))
    ax.set_title(title or "string, rods and supports")
    return fig


class FrameWriter:
    """Receives simulation frames: PNGs into ``directory`` (swapped in whole by
    :meth:`finish`, so a reader never sees half a set) and an animated GIF."""

    def __init__(self, directory: Path) -> None:
        self.directory = directory
        directory.parent.mkdir(parents=True, exist_ok=True)
        self._tmp = Path(tempfile.mkdtemp(prefix=f".{directory.name}.", dir=directory.parent))
        self._gif: list[Image.Image] = []
        self.count = 0

    def __call__(self, time_s: float, rgb: np.ndarray) -> None:
        from PIL import Image

        image = Image.fromarray(rgb)
        image.save(self._tmp / f"{self.count:04d}.png")
        self._gif.append(image.resize((rgb.shape[1] // 2, rgb.shape[0] // 2)))
        self.count += 1

    def discard(self) -> None:
        shutil.rmtree(self._tmp, ignore_errors=True)

    def finish(self, gif: Path, fps: float) -> None:
        if self._gif:
            with atomic_path(gif) as tmp:
                first, *rest = self._gif
                first.save(
                    tmp, format="GIF", save_all=True, append_images=rest,
                    duration=round(1000 / fps), loop=0,
                )  # fmt: skip
        if self.directory.exists():
            shutil.rmtree(self.directory)
        self._tmp.rename(self.directory)


def write_centreline(path: Path, result: Simulation, scene: Scene) -> None:
    """The final simulated centreline in 3D over the planned string (tying) or
    the start (untangling), with the verdict in the title."""
    final = np.asarray(result.final_points)
    target = scene.target
    ref = np.asarray(target if target is not None else scene.start)
    fig = plt.figure(figsize=(6.4, 5.2))
    ax = fig.add_subplot(projection="3d")
    ax.plot(*ref.T, color=ROD, lw=1.2, ls="--", label="planned" if target is not None else "start")
    ax.plot(*final.T, color=WEFT, lw=2.4, label="simulated")
    ax.scatter(*final[0], color=STRING, s=18)
    ax.text(*final[0], "S1")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    ax.set_box_aspect((np.ptp(ref[:, 0]), np.ptp(ref[:, 1]), max(np.ptp(final[:, 2]), 20) * 2))
    verdict = "success" if result.success else "failed"
    ax.set_title(f"{result.knot} {result.mode}: {verdict}, ends as {result.final_knot}", fontsize=9)
    ax.legend(loc="upper left", fontsize=8)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
