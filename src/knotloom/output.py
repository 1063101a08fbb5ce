"""What a plan directory holds and how it is written.

``knotloom plan KNOT --out DIR`` writes :data:`PLAN_FILES`, ``knotloom
untangle`` :data:`UNTANGLE_FILES`, ``knotloom simulate DIR`` :func:`sim_files`
beside them, named by what it simulated, so a tie and an untangling keep
their own results, and ``knotloom trajectory DIR`` :data:`TRAJECTORY_FILES`,
the reach map ``reach.png`` among them (with ``--rosbag`` also
:data:`ROSBAG_FILES`).
Every file is written atomically: a reader sees the old file or the whole new
one, never half; ``simulate --render``'s ``frames-MODE/`` is swapped in whole,
in place of a folder knotloom made alone (:func:`claim_frames`). A directory
knotloom writes lists what it wrote in :data:`MANIFEST`; :func:`claim` lets a
plan into a new or empty directory or one with that list (whose old files the
new plan replaces, and removes where it writes none), and refuses any other
unless forced.

>>> PLAN_FILES["svg"]
('plan.json', 'untangle.json', 'layout.svg', 'steps/')
"""

from __future__ import annotations

import contextlib
import json
import re
import shutil
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, get_args

from knotloom import schema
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
MANIFEST = "knotloom-files.json"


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
    in place of what knotloom wrote there before."""
    written = [directory / "plan.json", directory / "untangle.json"]
    _write_text(written[0], json_text(result.to_json()) + "\n")
    _write_text(written[1], json_text(undo.to_json()) + "\n")
    if pictures != "none":
        written.append(directory / "layout.svg")
        _write_text(written[-1], layout_svg(result.layout, title=title))
        fix, moves = result.fixtures, result.motion
        panels = step_panels(fix, moves, undo)
        written += write_steps(directory / "steps", panels, png=pictures == "all")
    if pictures == "all":
        written += _write_3d(directory, result, undo, title)
    _record(directory, written, replace=True)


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
    """Write :data:`UNTANGLE_FILES`: the pulls and two panels for each."""
    written = [directory / "untangle.json"]
    _write_text(written[0], json_text(undo.to_json()) + "\n")
    if pictures != "none":
        written += write_steps(directory / "steps", untangle_panels(undo), png=pictures == "all")
    _record(directory, written, replace=True)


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
    listed = set(_listed(folder))
    # before frames folders had a manifest of their own, DIR's listed the folder
    older = MANIFEST not in entries and folder.name in _listed(directory)
    if not listed and not older:
        raise KnotInputError(f"{folder}: a folder knotloom did not make: move it away to render")

    def ours(name: str) -> bool:
        return name in listed or name == MANIFEST or (older and bool(_FRAME.fullmatch(name)))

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
    _write_text(staged / MANIFEST, _manifest_text(frames.names))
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


def claim(directory: Path, force: bool = False) -> bool:
    """Check, before any work, that knotloom may write into ``directory`` and
    can; returns whether it made the directory (so a run that fails can take
    it away again). Refused in one line: a directory holding files knotloom
    did not write (no :data:`MANIFEST`), unless ``force``, and one that cannot
    be made or written."""
    if directory.exists() and not directory.is_dir():
        raise KnotInputError(f"{directory} is a file, not a directory")
    existed = directory.exists()
    if existed and not force and not (directory / MANIFEST).exists() and any(directory.iterdir()):
        raise KnotInputError(
            f"{directory} holds files knotloom did not write: give a new or empty directory, "
            "or --force to write beside them"
        )
    try:
        directory.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=directory):
            pass
    except OSError as error:
        raise KnotInputError(f"{directory} cannot be written: {error.strerror}") from None
    return not existed


def _record(directory: Path, written: list[Path], replace: bool = False) -> None:
    """List ``written`` in the directory's manifest: with ``replace``, in place
    of the files listed before, which are removed where not written again (a
    previous plan's step panels); otherwise beside them."""
    manifest = directory / MANIFEST
    old = _listed(directory)
    new = [p.relative_to(directory).as_posix() for p in written]
    if replace:
        for name in set(old) - set(new):
            stale = directory / str(name)
            if not stale.parent.resolve().is_relative_to(directory.resolve()):
                continue  # a list that names files elsewhere is not followed
            if stale.is_dir() and not stale.is_symlink():
                shutil.rmtree(stale, ignore_errors=True)
            else:
                stale.unlink(missing_ok=True)
        steps = directory / "steps"
        if steps.is_dir() and not any(steps.iterdir()):
            steps.rmdir()
    files = new if replace else sorted(set(old) | set(new))
    _write_text(manifest, _manifest_text(files))


def _listed(directory: Path) -> list[str]:
    """What ``directory``'s :data:`MANIFEST` lists (nothing, when it has none
    or one knotloom cannot read)."""
    try:
        files = json.loads((directory / MANIFEST).read_text()).get("files", [])
    except (OSError, ValueError, AttributeError):
        return []
    return [str(f) for f in files] if isinstance(files, list) else []


def _manifest_text(files: list[str]) -> str:
    return json_text({"schema": "knotloom.files/1", "files": files}) + "\n"


def _write_text(path: Path, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text)
