"""The 3D view, simulation frames and the simulated centreline (matplotlib).

The step panels are SVG (:mod:`knotloom.pictures.steps`); what is here draws
in 3D or records frames, where matplotlib and PIL earn their import.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from knotloom.files import atomic_path
from knotloom.pictures.svg import HOLD_DOWN, ROD, STRING, SUPPORT, WEFT
from knotloom.planning.fixtures import Fixtures

__all__ = ["FrameWriter", "draw_fixtures", "view3d", "write_centreline"]

if TYPE_CHECKING:
    from PIL import Image

    from knotloom.sim.run import Simulation
    from knotloom.sim.scene import Scene


def draw_fixtures(ax: plt.Axes, fix: Fixtures) -> None:
    """Rods and supports beneath the string, hold-downs (a staple's bar) over it."""
    for f in fix.items:
        if f.kind == "rod":
            ax.add_patch(plt.Circle((f.x, f.y), f.radius, color=ROD, zorder=1.5))
        elif f.kind == "hold-down":
            (ax_, ay), (bx, by) = f.legs()
            width = 2 * f.wire * 72 / 25.4  # points, at the 1:1 scale of the pinboard
            ax.plot([ax_, bx], [ay, by], color=HOLD_DOWN, lw=width, solid_capstyle="round",
                    zorder=3)  # fmt: skip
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


def view3d(fix: Fixtures, title: str = "") -> Figure:
    """The string, rods and supports in 3D."""
    pts = fix.array
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], color=STRING, lw=2.5)
    for line in fix.shape.layout.weft_lines:  # a polyline line bends round its corner rods
        span = fix.between(line.first, line.last)
        ax.plot(span[:, 0], span[:, 1], span[:, 2], color=WEFT, lw=5, alpha=0.6)
    colors = {"rod": (ROD, 4), "support": (SUPPORT, 3), "hold-down": (HOLD_DOWN, 2)}
    for f in fix.items:
        color, width = colors[f.kind]
        ax.plot(*np.transpose(f.outline()), color=color, lw=width)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    span = np.ptp(pts[:, :2], axis=0).max()
    ax.set_box_aspect((1, 1, max(0.15, float(np.ptp(pts[:, 2])) / span * 2)))
    ax.set_title(title or "string, rods and supports", parse_math=False)
    return fig


class FrameWriter:
    """Receives simulation frames: PNGs (``0000.png`` on) into a private
    folder beside ``directory`` (``.frames-MODE.*``), which
    :func:`knotloom.output.write_simulation` swaps in for ``directory`` so a
    reader never sees half a set, and an animated GIF (:meth:`write_gif`).
    :meth:`discard` takes the folder away, once swapped in a no-op."""

    def __init__(self, directory: Path) -> None:
        self.directory = directory
        directory.parent.mkdir(parents=True, exist_ok=True)
        self.staged = Path(tempfile.mkdtemp(prefix=f".{directory.name}.", dir=directory.parent))
        self.names: list[str] = []
        self._gif: list[Image.Image] = []

    @property
    def count(self) -> int:
        return len(self.names)

    def __call__(self, time_s: float, rgb: np.ndarray) -> None:
        from PIL import Image

        image = Image.fromarray(rgb)
        name = f"{self.count:04d}.png"
        image.save(self.staged / name)
        self.names.append(name)
        self._gif.append(image.resize((rgb.shape[1] // 2, rgb.shape[0] // 2)))

    def discard(self) -> None:
        shutil.rmtree(self.staged, ignore_errors=True)

    def write_gif(self, gif: Path, fps: float) -> None:
        """The frames, at half size, as the animated GIF ``gif`` (written atomically)."""
        if self._gif:
            with atomic_path(gif) as tmp:
                first, *rest = self._gif
                first.save(
                    tmp, format="GIF", save_all=True, append_images=rest,
                    duration=round(1000 / fps), loop=0,
                )  # fmt: skip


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
    title = f"{result.knot} {result.mode}: {verdict}, ends as {result.final_knot}"
    ax.set_title(title, fontsize=9, parse_math=False)  # the knot's name, from plan.json, is text
    ax.legend(loc="upper left", fontsize=8)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
