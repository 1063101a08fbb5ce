"""What a plan directory holds and how it is written.

``knotloom plan KNOT --out DIR`` writes :data:`PLAN_FILES`, ``knotloom
untangle`` :data:`UNTANGLE_FILES`, ``knotloom simulate DIR`` :func:`sim_files`
beside them, named by what it simulated, so a tie and an untangling keep
their own results, and ``knotloom trajectory DIR`` :data:`TRAJECTORY_FILES`,
the reach map ``reach.png`` among them (with ``--rosbag`` also
:data:`ROSBAG_FILES`).
Every file is written atomically: a reader sees the old file or the whole new
one, never half; a plan (or an untangling) is written as one unit, by
:func:`knotloom.directory.replacing`: a reader, or a run killed at any moment,
finds the old plan or the whole new one, never a mix; and ``simulate
--render``'s ``frames-MODE/`` is swapped in whole, in place of a folder
knotloom made alone (:func:`claim_frames`). A directory knotloom writes lists
what it wrote in :data:`MANIFEST`; :func:`claim` lets a plan into a new or
empty directory or one with that list (whose old files, the results of
``simulate`` and ``trajectory`` among them, the new plan replaces), and
refuses any other unless forced; the user's own files are kept.

>>> PLAN_FILES["svg"]
('plan.json', 'untangle.json', 'layout.svg', 'steps/')
"""

from __future__ import annotations

import contextlib
import re
import shutil
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, get_args

from knotloom import schema
from knotloom.directory import MANIFEST, claim, listed, replacing, write_manifest
from knotloom.directory import record as _record
from knotloom.errors import KnotInputError
from knotloom.files import atomic_path, json_text, load_json, plural, user_umask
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
    "claim_frames",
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
    if frames is not None:  # first: a frames folder that changed during the run stops it all
        _swap_frames(directory, frames)
        frames.write_gif(directory / rendered[1], fps=fps)
    _write_text(directory / scene_file, run.xml)
    _write_text(directory / sim_file, json_text(result.to_json()) + "\n")
    write_centreline(directory / centreline, result, run)
    _record(directory, [directory / n.rstrip("/") for n in names])
    return names


def claim_frames(directory: Path, mode: str) -> Path:
    """``DIR/frames-MODE/``, checked before a rendered run as :func:`claim`
    checks a plan directory: knotloom may replace it when it is absent,
    empty, or a folder of knotloom's own frames (what its :data:`MANIFEST`
    lists, or the frames an older knotloom listed the folder for). Refused in
    one line: a symbolic link or a file there, a folder knotloom did not
    make, and one holding anything else (the user's files).

    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> claim_frames(d, "tie").name
    'frames-tie'
    >>> _ = (d / "frames-tie").mkdir(), (d / "frames-tie" / "mine.txt").write_text("x")
    >>> try:
    ...     claim_frames(d, "tie")
    ... except KnotInputError as error:
    ...     print(str(error).split(": ", 1)[1])
    a folder knotloom did not make: move it away to render
    """
    folder = directory / f"frames-{mode}"
    _own_frames(directory, folder)
    return folder


_FRAME = re.compile(r"[0-9]{4,}\.png")


def _own_frames(directory: Path, folder: Path) -> set[str]:
    """The names in ``folder`` that knotloom wrote there, all of its entries;
    :class:`KnotInputError` when it is not knotloom's frames folder to replace."""
    if folder.is_symlink():
        raise KnotInputError(f"{folder}: a symbolic link, not a frames folder knotloom made")
    if not folder.exists():
        return set()
    if not folder.is_dir():
        raise KnotInputError(f"{folder}: a file, not a frames folder")
    entries = {p.name: p for p in folder.iterdir()}
    if not entries:
        return set()
    mine = set(listed(folder))
    # before frames folders had a manifest of their own, DIR's listed the folder
    older = MANIFEST not in entries and folder.name in listed(directory)
    if not mine and not older:
        raise KnotInputError(f"{folder}: a folder knotloom did not make: move it away to render")

    def ours(name: str) -> bool:
        return name in mine or name == MANIFEST or (older and bool(_FRAME.fullmatch(name)))

    theirs = sorted(name for name, p in entries.items() if p.is_dir() or not ours(name))
    if theirs:
        shown = ", ".join(theirs[:3]) + (f" and {len(theirs) - 3} more" if len(theirs) > 3 else "")
        raise KnotInputError(
            f"{folder}: holds files knotloom did not write ({shown}): move them away to render"
        )
    return set(entries)


def _swap_frames(directory: Path, frames: FrameWriter) -> None:
    """Put the staged frames in place of ``frames.directory``, whose own
    files (checked again: the folder may have changed during the run) are
    the only ones removed. On a refusal the staged frames are discarded."""
    folder, staged = frames.directory, frames.staged
    try:
        owned = _own_frames(directory, folder)
    except KnotInputError:
        frames.discard()
        raise
    write_manifest(staged, frames.names)
    staged.chmod(0o777 & ~user_umask())  # mkdtemp made it private
    if not folder.exists():
        staged.rename(folder)
        return
    aside = Path(tempfile.mkdtemp(prefix=f".{folder.name}.old.", dir=directory))
    folder.rename(aside / folder.name)
    staged.rename(folder)
    for name in owned:
        (aside / folder.name / name).unlink(missing_ok=True)
    with contextlib.suppress(OSError):  # not empty: what came in meanwhile is kept, not deleted
        (aside / folder.name).rmdir()
        aside.rmdir()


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


def read_json(path: Path, name: str) -> dict[str, Any]:
    """The knotloom file ``name`` (such as :data:`knotloom.schema.PLAN`) in a
    plan directory, read as data (:func:`~knotloom.files.load_json`: bounded,
    no device, FIFO, deep nesting or 1e400) and validated before any use;
    anything else is one line for the user that starts with the path."""
    if not path.exists() and not path.is_symlink():
        raise KnotInputError(f"{path}: no such file (run knotloom plan first)")
    value = load_json(path, f"{schema.KINDS[name]} file")
    try:
        schema.validate(value, expected=name)
    except KnotInputError as error:
        raise KnotInputError(f"{path}: {error}") from None
    out: dict[str, Any] = value
    return out


def _write_text(path: Path, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text)
