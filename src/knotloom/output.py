"""What a plan directory holds and how it is written.

``knotloom plan KNOT --out DIR`` writes :data:`PLAN_FILES`, ``knotloom
untangle`` :data:`UNTANGLE_FILES`, ``knotloom simulate DIR`` :func:`sim_files`
beside them, named by what it simulated, so a tie and an untangling keep
their own results, and ``knotloom trajectory DIR`` :data:`TRAJECTORY_FILES`,
the reach map ``reach.png`` among them (with ``--rosbag`` also
:data:`ROSBAG_FILES`).
Every file is written atomically: a reader sees the old file or the whole new
one, never half; and a plan (or an untangling) is written as one unit, by
:func:`knotloom.directory.replacing`: a reader, or a run killed at any moment,
finds the old plan or the whole new one, never a mix. A directory knotloom
writes lists what it wrote in :data:`MANIFEST`; :func:`claim` lets a plan into
a new or empty directory or one with that list (whose old files, the results
of ``simulate`` and ``trajectory`` among them, the new plan replaces), and
refuses any other unless forced; the user's own files are kept.

>>> PLAN_FILES["svg"]
('plan.json', 'untangle.json', 'layout.svg', 'steps/')
"""

from __future__ import annotations

import json
import shutil
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, get_args

from knotloom.directory import MANIFEST, claim, replacing
from knotloom.directory import record as _record
from knotloom.errors import KnotInputError
from knotloom.files import atomic_path, json_text, plural
from knotloom.pictures.canvas import to_png
from knotloom.pictures.steps import StepPanel, step_panels, untangle_panels
from knotloom.pictures.svg import layout_svg

if TYPE_CHECKING:  # plan writing must not load MuJoCo, nor matplotlib unless asked
    from knotloom.pictures import FrameWriter
    from knotloom.planning import Plan, Untangle
    from knotloom.robots.trajectory import Trajectory
    from knotloom.sim import Scene, Simulation

__all__ = [
    "MANIFEST",
    "PICTURES",
    "PLAN_FILES",
    "ROSBAG_FILES",
    "TRAJECTORY_FILES",
    "UNTANGLE_FILES",
    "Pictures",
    "claim",
    "read_json",
    "remaining_knot",
    "sim_files",
    "write_plan",
    "write_simulation",
    "write_steps",
    "write_trajectory",
    "write_untangle",
]

#: What a plan draws: nothing, its SVG pictures (fast), or every picture.
Pictures = Literal["none", "svg", "all"]
PICTURES: tuple[Pictures, ...] = get_args(Pictures)
#: The files a plan writes for each choice of pictures (``steps/`` holds SVG,
#: and with ``all`` also PNG, panels).
_JSON = ("plan.json", "untangle.json")
_SVG = ("layout.svg", "steps/")
_DRAWN = ("view3d.png", "report.html", "pinboard.pdf")  # matplotlib's and plotly's
PLAN_FILES: dict[Pictures, tuple[str, ...]] = {
    "none": _JSON,
    "svg": _JSON + _SVG,
    "all": _JSON + _SVG + _DRAWN,
}
UNTANGLE_FILES = ("untangle.json", "steps/")


def sim_files(mode: str, render: bool = False) -> tuple[str, ...]:
    """What ``simulate`` writes for a ``tie`` or ``untangle`` run.

    >>> sim_files("tie", render=True)
    ('scene-tie.xml', 'sim-tie.json', 'centreline-tie.png', 'frames-tie/', 'sim-tie.gif')
    """
    files = (f"scene-{mode}.xml", f"sim-{mode}.json", f"centreline-{mode}.png")
    return files + ((f"frames-{mode}/", f"sim-{mode}.gif") if render else ())


TRAJECTORY_FILES = ("trajectory.json", "trajectory.csv", "reach.png")
ROSBAG_FILES = ("trajectory.bag/",)


def remaining_knot(undo: Untangle) -> str:
    """What the last pull leaves: the unknot when there was nothing to pull."""
    return undo.pulls[-1].remaining_knot if undo.pulls else "0_1"


def write_plan(
    directory: Path, result: Plan, undo: Untangle, title: str, pictures: Pictures = "svg"
) -> None:
    """Write :data:`PLAN_FILES` for ``result`` and its untangling into ``directory``,
    in place of what knotloom wrote there before, as one unit."""
    with replacing(directory) as staged:
        _write_text(staged / "plan.json", json_text(result.to_json()) + "\n")
        _write_text(staged / "untangle.json", json_text(undo.to_json()) + "\n")
        if pictures != "none":
            _write_text(staged / "layout.svg", layout_svg(result.layout, title=title))
            panels = step_panels(result.fixtures, result.motion, undo)
            write_steps(staged / "steps", panels, png=pictures == "all")
        if pictures == "all":
            _write_3d(staged, result, undo, title)


def _write_3d(directory: Path, result: Plan, undo: Untangle, title: str) -> list[Path]:
    """The 3D view, the report and the pinboard: matplotlib's and plotly's."""
    import matplotlib.pyplot as plt  # half a second to import: for "all" alone

    from knotloom.pictures import report_html, view3d, write_pinboard

    fix, moves = result.fixtures, result.motion
    fig = view3d(fix, title)
    with atomic_path(directory / "view3d.png") as tmp:
        fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    _write_text(directory / "report.html", report_html(fix, moves, title, _facts(result, undo)))
    write_pinboard(directory / "pinboard.pdf", fix, moves, title)
    return [directory / n for n in _DRAWN]


def write_steps(directory: Path, panels: list[StepPanel], png: bool = False) -> list[Path]:
    """Each panel as ``NN-name.svg`` (and with ``png`` also ``NN-name.png``,
    rasterised from it), written atomically."""
    written = []
    for panel in panels:
        target = directory / f"{panel.name}.svg"
        _write_text(target, panel.svg)
        written.append(target)
        if png:
            target = directory / f"{panel.name}.png"
            with atomic_path(target) as tmp:
                tmp.write_bytes(to_png(panel.svg))
            written.append(target)
    return written


def _facts(result: Plan, undo: Untangle) -> dict[str, object]:
    lay, fix, moves = result.layout, result.fixtures, result.motion
    return {
        "re-grasps": f"{moves.regrasps} (naive {moves.naive_regrasps}, "
        f"one by one {moves.one_by_one_regrasps})",
        "weaving sequences straight": f"{sum(lay.straight)} of {len(lay.straight)}",
        "segments": f"{lay.segments} (3k-2 = {lay.bound})",
        "fixtures": f"{plural(fix.rods, 'rod')}, {plural(fix.supports, 'support')}",
        "verified": f"{'yes' if result.verified else 'no'}: {result.verification.invariant}",
        "untangling": f"{plural(len(undo.pulls), 'pull')}, left: {remaining_knot(undo)}",
    }


def write_untangle(directory: Path, undo: Untangle, pictures: Pictures = "svg") -> None:
    """Write :data:`UNTANGLE_FILES`, the pulls and two panels for each, in
    place of what knotloom wrote there before, as one unit."""
    with replacing(directory) as staged:
        _write_text(staged / "untangle.json", json_text(undo.to_json()) + "\n")
        if pictures != "none":
            write_steps(staged / "steps", untangle_panels(undo), png=pictures == "all")


def write_simulation(
    directory: Path, run: Scene, result: Simulation, frames: FrameWriter | None, fps: float
) -> tuple[str, ...]:
    """Write :func:`sim_files` for the run (with ``frames``, the rendered ones
    too, which ``frames`` holds as ``frames-MODE/``); returns their names."""
    from knotloom.pictures import write_centreline

    names = sim_files(result.mode, render=frames is not None)
    scene_file, sim_file, centreline, *rendered = names
    _write_text(directory / scene_file, run.xml)
    _write_text(directory / sim_file, json_text(result.to_json()) + "\n")
    write_centreline(directory / centreline, result, run)
    if frames is not None:
        frames.finish(directory / rendered[1], fps=fps)
    _record(directory, [directory / n.rstrip("/") for n in names])
    return names


def write_trajectory(
    directory: Path, plan: Mapping[str, Any], result: Trajectory, rosbag: bool = False
) -> float:
    """Write :data:`TRAJECTORY_FILES` for ``result``, the trajectory of ``plan``
    (its ``plan.json`` object), and, with ``rosbag``, :data:`ROSBAG_FILES`: a
    ROS 2 bag directory, replaced whole. Returns the reach map's seconds."""
    import matplotlib.pyplot as plt

    from knotloom.pictures.reach import reach_map  # loads MuJoCo: not for plan writing
    from knotloom.robots.trajectory import csv_text

    names = TRAJECTORY_FILES + (ROSBAG_FILES if rosbag else ())
    _record(directory, [directory / n.rstrip("/") for n in names])
    _write_text(directory / "trajectory.json", json_text(result.to_json()) + "\n")
    _write_text(directory / "trajectory.csv", csv_text(result))
    picture = reach_map(plan, result)
    with atomic_path(directory / "reach.png") as tmp:
        picture.figure.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
    plt.close(picture.figure)
    if rosbag:
        from knotloom.robots.rosbag import write_rosbag

        final = directory / "trajectory.bag"
        with tempfile.TemporaryDirectory(dir=directory, prefix=".trajectory.bag.") as tmp:
            staged = Path(tmp) / "bag"
            write_rosbag(staged, result)  # the writer refuses an existing path
            old = Path(tmp) / "old"
            if final.exists():
                final.rename(old)
            staged.rename(final)
            shutil.rmtree(old, ignore_errors=True)
    return picture.seconds


def read_json(path: Path) -> dict[str, Any]:
    """A JSON object from a plan directory; anything else is one line for the user."""
    try:
        value = json.loads(path.read_text())
    except FileNotFoundError:
        raise KnotInputError(f"{path}: no such file (run knotloom plan first)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise KnotInputError(f"{path}: not a JSON file ({error})") from None
    if not isinstance(value, dict):
        raise KnotInputError(f"{path}: expected a JSON object")
    return value


def _write_text(path: Path, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text)
