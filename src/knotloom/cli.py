"""knotloom plans how a robot, or a person, ties and untangles a knot in a string.

The command line is a thin shell around the library's stages.

Bad input is one line on stderr and exit status 2; nothing is written then.
Each command imports the stages it runs when it runs, so that ``weave`` never
loads the planner, MuJoCo or matplotlib.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import functools
import importlib.util
import os
import shutil
import signal
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from knotloom.errors import KnotInputError
from knotloom.files import MAX_FILE_BYTES, json_text, plural, read_text, text_of
from knotloom.knots.weave import Weave

__all__ = ["main"]

if TYPE_CHECKING:
    from knotloom import census
    from knotloom.census import SimRow
    from knotloom.knots.realisable import Realisable
    from knotloom.planning import Plan
    from knotloom.sim import Simulation
    from knotloom.sim.run import FrameSink
    from knotloom.sim.scene import Scene


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; its exit status. Ctrl-C stops it with 130 and SIGTERM
    with 143 (128 and the signal's number, as a shell reports them), in one
    line, after the command has left its files complete or untouched."""
    parser = _build_parser()
    args = parser.parse_args(argv)
    with _sigterm_interrupts() as terminated:
        try:
            status = int(args.run(args) or 0)
        except KnotInputError as error:
            print(f"knotloom: error: {error}", file=sys.stderr)
            return 2
        except BrokenPipeError:
            return 0
        except KeyboardInterrupt:
            _stage("")
            print(f"knotloom: {'terminated' if terminated else 'interrupted'}", file=sys.stderr)
            return 143 if terminated else 130
    # a command that handles an interruption itself (simulate) says 130 for both
    return 143 if terminated else status


@contextlib.contextmanager
def _sigterm_interrupts() -> Iterator[list[KeyboardInterrupt]]:
    """While in the block, SIGTERM raises a KeyboardInterrupt in the main
    thread, as Ctrl-C does, so that everything that cleans up after Ctrl-C
    does after SIGTERM too (not an error class of knotloom's: those derive
    from Exception, which handlers of a failing knot catch); the list yielded
    holds those raised. An interruption raised where Python cannot pass it on
    and only reports it (a hook run at a fork, ``__del__``) is raised again a
    moment later, or it would be lost. The handler and hook before are put
    back."""
    terminated: list[KeyboardInterrupt] = []
    if threading.current_thread() is not threading.main_thread():
        yield terminated  # only the main thread may set a handler
        return
    owner, armed = os.getpid(), [True]

    def stop(signum: int, frame: object) -> None:
        if os.getpid() != owner:  # a forked child that has not set its own yet
            signal.signal(signum, signal.SIG_DFL)
            os.kill(os.getpid(), signum)
            return
        if armed:  # a second SIGTERM during the clean-up is not a second traceback
            armed.clear()
            terminated.append(KeyboardInterrupt("SIGTERM"))
            raise terminated[-1]

    def lost(unraisable: Any) -> None:
        stopped = unraisable.exc_value
        if os.getpid() != owner or not isinstance(stopped, KeyboardInterrupt):
            hook(unraisable)
            return
        term = any(stopped is raised for raised in terminated)
        if term:
            armed.append(True)
        # sent again from a thread a moment later: sent from here, its handler
        # would run here, in the hook, and be swallowed again
        timer = threading.Timer(0.05, resend, (term,))
        timer.daemon = True
        timer.start()

    def resend(term: bool) -> None:
        if inside:
            os.kill(owner, signal.SIGTERM if term else signal.SIGINT)

    before, hook = signal.signal(signal.SIGTERM, stop), sys.unraisablehook
    sys.unraisablehook, inside = lost, [True]
    try:
        yield terminated
    finally:
        inside.clear()
        signal.signal(signal.SIGTERM, before)
        sys.unraisablehook = hook


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="knotloom", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action=_Version, help="print knotloom's version and exit")
    sub = parser.add_subparsers(required=True, metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser("weave", help="warp and weft crossings, weaving sequences, re-grasps")
    p.add_argument(
        "knot",
        type=_code,
        help=f"a table name (8_18, K8a12, double-coin) or a Gauss, PD or DT code; {_FROM_FILE}",
    )
    _end_options(p, default="right")
    p.add_argument("--json", action="store_true", help="print the knotloom.weave/1 object")
    p.set_defaults(run=_weave)

    p = sub.add_parser("plan", help="lay the knot out, lift it into 3D and verify it")
    p.add_argument("knot", type=_code, help=f"a table name or a Gauss, PD or DT code; {_FROM_FILE}")
    p.add_argument(
        "--out",
        type=Path,
        required=True,
        metavar="DIR",
        help="write DIR/plan.json, DIR/untangle.json and the pictures --pictures asks for "
        "(a new or empty DIR, or one knotloom wrote, whose old files are replaced)",
    )
    _out_options(p)
    _plan_options(p)
    from knotloom.layout.defaults import LEAD_OUT_SHARE

    p.add_argument(
        "--lead-out",
        type=_share,
        default=LEAD_OUT_SHARE,
        metavar="SHARE",
        help="lead the tip on past its last crossing, to SHARE of the string's length, for a "
        f"cord that springs back when let go (default {LEAD_OUT_SHARE:g}, measured in the "
        "README; 0: one pitch)",
    )
    p.add_argument(
        "--hold-downs",
        action="store_true",
        help="staple to the table each strand laid before the first weft pass that a pass "
        "goes over, so that it lies where the plan says when the tip goes over it (measured "
        "with the mocap hands; the arms avoid them, not yet measured)",
    )
    p.set_defaults(run=_plan)

    p = sub.add_parser("untangle", help="plan the pulls that untie a loose knot")
    p.add_argument(
        "knot",
        nargs="?",
        type=_code,
        help=f"a knot: untangle its planned configuration; {_FROM_FILE}",
    )
    p.add_argument(
        "--from",
        dest="curve",
        type=Path,
        metavar="CURVE",
        help="an observed string: JSON or CSV of [x, y, z] points from one end",
    )
    p.add_argument(
        "--out",
        type=Path,
        required=True,
        metavar="DIR",
        help="write DIR/untangle.json and DIR/steps/",
    )
    _out_options(p)
    p.add_argument(
        "--diameter", type=_positive, default=4.0, metavar="MM", help="string diameter (default 4)"
    )
    p.set_defaults(run=_untangle)

    p = sub.add_parser("verify", help="check that a 3D curve is a given knot")
    p.add_argument("curve", type=Path, help="JSON or CSV of [x, y, z] points from one end")
    p.add_argument("--knot", required=True, type=_code, help=f"the knot it should be; {_FROM_FILE}")
    p.add_argument("--json", action="store_true", help="print the verification as JSON")
    p.add_argument(
        "--open",
        action="store_true",
        help="the knot's code is one open string (as planned with --open)",
    )
    p.add_argument(
        "--diameter",
        type=_positive,
        default=4.0,
        metavar="MM",
        help="string diameter (default 4): a denser curve is read at half of it",
    )
    p.set_defaults(run=_verify)

    p = sub.add_parser("simulate", help="tie (or untangle) a plan in MuJoCo and verify the result")
    p.add_argument(
        "dir",
        type=_plan_dir,
        metavar="DIR",
        help="a directory written by knotloom plan, or its plan.json",
    )
    p.add_argument("--untangle", action="store_true", help="run untangle.json from the tied knot")
    p.add_argument(
        "--closed-loop",
        action="store_true",
        help="with --untangle: plan each pull from the simulated string as it lies after the "
        "one before, observed with --noise, instead of running untangle.json",
    )
    p.add_argument(
        "--noise",
        type=_non_negative,
        default=0.5,
        metavar="MM",
        help="with --closed-loop: the camera's error on each observed point (default 0.5 mm)",
    )
    p.add_argument("--seed", type=int, default=0, help="with --closed-loop: the noise's seed")
    p.add_argument("--render", action="store_true", help="also write frames-MODE/ and sim-MODE.gif")
    p.add_argument("--fps", type=_rate, default=10.0, help="frames per simulated second")
    p.add_argument(
        "--robot",
        choices=("none", "scara", "panda", "panda-pair"),
        default="none",
        help="tie or untangle with robot arms instead of the mocap hands (none, the default)",
    )
    p.add_argument(
        "--tool-yaw",
        choices=("auto", "base", "travel"),
        default="auto",
        help="with --robot: the gripper's yaw along the base's x axis, along each move, "
        "or what ties most for the arm (auto: travel for both)",
    )
    p.add_argument(
        "--ghost",
        action="store_true",
        help="with --robot, a diagnosis: the hand and fingers collide with nothing",
    )
    p.add_argument(
        "--base",
        type=_base,
        action="append",
        metavar="X,Y,YAW",
        help="with --robot: an arm's base (mm, mm, degrees; once per arm), checked as "
        "trajectory does",
    )
    p.set_defaults(run=_simulate)

    p = sub.add_parser("trajectory", help="joint trajectories of real robot arms for a plan")
    p.add_argument(
        "dir",
        type=_plan_dir,
        metavar="DIR",
        help="a directory written by knotloom plan, or its plan.json",
    )
    p.add_argument(
        "--robot", required=True, choices=("scara", "panda", "panda-pair"), help="the arm(s)"
    )
    p.add_argument(
        "--base",
        type=_base,
        action="append",
        metavar="X,Y,YAW",
        help="check this base (mm, mm, degrees) instead of placing one; twice for panda-pair",
    )
    p.add_argument(
        "--regrasp",
        choices=("handover", "relay"),
        default="handover",
        help="how panda-pair re-grasps: a hand-over, both hands on the string for a moment "
        "(default), or a relay, the holder home before the other grasps, as simulate does",
    )
    p.add_argument("--rosbag", action="store_true", help="also write DIR/trajectory.bag/ (ROS 2)")
    p.set_defaults(run=_trajectory)

    p = sub.add_parser("census", help="re-grasp measures for every knot of the table")
    p.add_argument(
        "--max-crossings",
        type=int,
        default=13,
        metavar="N",
        help="up to N crossings (3 to 15; 16 with snappy-16-knots installed)",
    )
    p.add_argument("--min-crossings", type=int, default=3, metavar="N", help="from N crossings")
    p.add_argument(
        "--sample", type=int, metavar="K", help="a seeded random K of those knots, not all"
    )
    p.add_argument("--seed", type=int, default=0, help="the sample's seed (default 0)")
    p.add_argument("--jobs", type=int, default=1, metavar="J", help="workers")
    p.add_argument(
        "--engine",
        choices=("process", "ray", "dask"),
        default="process",
        help="where the workers run: the built-in process pool (default), or Ray or Dask "
        "(pip install 'knotloom[engines]')",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="with --engine ray or dask: the cluster to join, not a local one",
    )
    p.add_argument(
        "--plan",
        action="store_true",
        help="also plan and verify every knot (segments, bends, grid, verified)",
    )
    p.add_argument(
        "--simulate",
        action="store_true",
        help="also tie and untangle every plan in MuJoCo (success rates, failures)",
    )
    p.add_argument(
        "--robot",
        default="none",
        choices=("none", "scara", "panda", "panda-pair"),
        help="with --simulate: the mocap hands (none) or these arms hold the string",
    )
    p.add_argument(
        "--hold-downs",
        action="store_true",
        help="with --plan or --simulate: plan as plan --hold-downs does",
    )
    p.add_argument(
        "--out",
        type=Path,
        metavar="FILE",
        help="write the rows to FILE.csv or FILE.parquet (with knotloom[parquet]); finished "
        "chunks are kept in "
        "FILE.parts/ meanwhile, and a census killed halfway resumes from them",
    )
    p.set_defaults(run=_census)
    return parser


_FROM_FILE = (
    "@FILE reads it from FILE, - from standard input (for codes too long for a command line)"
)


def _code(text: str) -> str:
    """A knot argument as given, or the text of FILE for ``@FILE`` and of
    standard input for ``-``: Linux caps one argument at 128 KiB, about 10,000
    crossings. Both reads are bounded (:data:`~knotloom.files.MAX_FILE_BYTES`)."""
    try:
        if text == "-":
            stdin = getattr(sys.stdin, "buffer", None)
            if stdin is None:
                raise KnotInputError("no standard input to read the code from")
            return text_of(stdin.read(MAX_FILE_BYTES + 1), "the code on standard input")
        if text.startswith("@"):
            return read_text(text[1:], "code file")
    except (KnotInputError, OSError) as error:  # argparse shows its one line, exit 2
        raise argparse.ArgumentTypeError(str(error)) from None
    return text


def _plan_dir(text: str) -> Path:
    """A plan's directory, given as itself or as the path of its plan.json."""
    path = Path(text)
    return path.parent if path.name == "plan.json" or path.suffix == ".json" else path


def _out_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--force",
        action="store_true",
        help="write into --out even when it holds files knotloom did not write",
    )
    _pictures_option(p)


def _pictures_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--pictures",
        choices=("none", "svg", "all"),
        default="svg",
        help="none; svg: the layout and the step panels as SVG (the default, fast); "
        "all: also PNG panels, a 3D view, the pinboard PDF and the interactive report",
    )


class _Version(argparse.Action):
    """--version, read from the package metadata only when it is asked for."""

    def __init__(self, option_strings: Sequence[str], dest: str, help: str) -> None:
        super().__init__(option_strings, dest, nargs=0, help=help)

    def __call__(self, parser: argparse.ArgumentParser, *_: object) -> NoReturn:
        from importlib.metadata import version

        print(f"knotloom {version('knotloom')}")
        parser.exit()


def _plan_options(p: argparse.ArgumentParser) -> None:
    from knotloom.layout.defaults import DIAMETER_MM, MAX_SLOPE, PITCH_MM

    p.add_argument(
        "--method",
        choices=("orthogonal", "align"),
        default="orthogonal",
        help="orthogonal drawing (default) or the paper's ALIGN",
    )
    _end_options(p, default="best")
    p.add_argument(
        "--pitch",
        type=_positive,
        default=PITCH_MM,
        metavar="MM",
        help=f"grid pitch in mm (default {PITCH_MM:g}: 10 mm rods, 4 mm string)",
    )
    p.add_argument(
        "--diameter",
        type=_positive,
        default=DIAMETER_MM,
        metavar="MM",
        help=f"string diameter in mm (default {DIAMETER_MM:g})",
    )
    p.add_argument(
        "--max-slope",
        type=_number(0.05, 4.0),
        default=MAX_SLOPE,
        metavar="S",
        help=f"the steepest the string may climb, rise over run (default {MAX_SLOPE:g})",
    )


def _end_options(p: argparse.ArgumentParser, default: str) -> None:
    p.add_argument(
        "--end",
        choices=("right", "left", "best"),
        default=default,
        help="the end the tip is pulled from, crossings removed first "
        "(best: search every cut point and both ends)",
    )
    p.add_argument(
        "--open",
        action="store_true",
        help="the code is one open string: keep its cut point; its ends may lie in any cell",
    )


def _number(low: float, high: float, unit: str = "") -> Callable[[str], float]:
    """An argparse type: a number from ``low`` to ``high`` (NaN and infinity fail)."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{text!r} must be between {low:g} and {high:g}{unit}")
        return value

    return parse


_positive = _number(0.1, 1000, " mm")
_share = _number(0, 0.5)
_non_negative = _number(0, 100, " mm")
_rate = _number(0.1, 1000)


def _base(text: str) -> tuple[float, float, float]:
    parts = text.split(",")
    try:
        x, y, yaw = (float(v) for v in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not x,y,yaw (mm, mm, degrees)") from None
    if not all(abs(v) < 1e6 for v in (x, y, yaw)):
        raise argparse.ArgumentTypeError(f"{text!r}: out of range")
    return x, y, yaw


def _trajectory(args: argparse.Namespace) -> int:
    from knotloom import output, schema
    from knotloom.mjlog import mujoco_warnings

    with _plan_dir_locked(args.dir):  # no plan swapped in beneath the run
        plan_json = output.read_json(args.dir / "plan.json", schema.PLAN)  # before MuJoCo
        with mujoco_warnings():  # nothing written outside DIR, MuJoCo's log included
            return _robot_trajectory(args, plan_json)


def _plan_dir_locked(directory: Path) -> contextlib.AbstractContextManager[None]:
    """The plan directory's lock (:func:`knotloom.directory.locked`), or
    nothing to hold when there is no directory: reading its plan says so."""
    from knotloom.directory import locked

    return locked(directory) if directory.is_dir() else contextlib.nullcontext()


def _robot_trajectory(args: argparse.Namespace, plan_json: Any) -> int:
    from knotloom import output
    from knotloom.errors import Unreachable
    from knotloom.robots import robot
    from knotloom.robots.trajectory import placed_trajectory
    from knotloom.robots.workcell import Base

    directory: Path = args.dir
    r = robot(args.robot)
    given = None if args.base is None else [Base(*b) for b in args.base]
    try:
        result = placed_trajectory(plan_json, r, given, regrasp=args.regrasp)
    except Unreachable as error:
        print(f"knotloom: error: {error}", file=sys.stderr)
        return 1
    reach_s = output.write_trajectory(directory, plan_json, result, rosbag=args.rosbag)
    files = output.TRAJECTORY_FILES + (output.ROSBAG_FILES if args.rosbag else ())
    doc = result.to_json()
    margin, ik = doc["min_margin"], doc["ik"]
    gap = []
    if r.arms > 1:
        import numpy as np

        from knotloom.robots.clearance import NEAR_MM, arm_gap
        from knotloom.robots.workcell import workcell

        q = np.vstack([p.positions for p in result.phases])
        g = arm_gap(workcell(plan_json, r, result.bases), q)
        gap = [
            f"the arms come no closer than {g.mm:.1f} mm ({g.geoms[0]}, {g.geoms[1]})"
            if np.isfinite(g.mm)
            else f"the arms never come within {NEAR_MM:.0f} mm of each other"
        ]
    print(
        "\n".join(
            [
                f"{result.knot}: {r.name}, bases {', '.join(b.text() for b in result.bases)}",
                f"{len(result.phases)} arm phases, {result.samples} samples, "
                f"{result.duration_s:.1f} s",
                f"least joint margin {margin['value']:.1f} {margin['unit']} ({margin['joint']})",
                f"IK {ik['points']} targets, {ik['ms_per_point']:.2f} ms each, "
                f"worst {ik['max_error_mm']:.3f} mm; computed in {result.seconds:.2f} s",
                *gap,
                f"reach map in {reach_s:.2f} s",
                f"wrote {_listing(files)} in {directory}",
            ]
        )
    )
    return 0


def _stage(doing: str) -> None:
    """What a long command is doing now, on one line of a terminal (nothing when
    stderr is a file or a pipe); an empty ``doing`` clears the line."""
    if sys.stderr.isatty():
        print(f"\r\033[K{doing + '...' if doing else ''}", end="", file=sys.stderr, flush=True)


@contextlib.contextmanager
def _claimed(out: Path, force: bool) -> Iterator[None]:
    """``out`` checked before any work and locked while it runs
    (:func:`knotloom.output.claim`), and taken away again if the run made it
    and fails before writing into it."""
    from knotloom import output

    with output.claim(out, force):
        yield


def _writable_dir(out: Path) -> None:
    """Refuse an --out that cannot be a directory, before any work is done."""
    for parent in (out, *out.parents):
        if parent.exists():
            if not parent.is_dir():
                raise KnotInputError(f"--out {out}: {parent} is a file, not a directory")
            return


def _plan(args: argparse.Namespace) -> int:
    from knotloom import output
    from knotloom.knots import read_knot
    from knotloom.planning import plan, untangle

    code = read_knot(args.knot)
    if args.pitch < 3 * args.diameter * (1 - 1e-9):
        raise KnotInputError(
            f"--pitch {args.pitch:g} leaves no room for a "
            f"{args.diameter:g} mm string: use at least 3 diameters"
        )
    with _claimed(args.out, args.force):
        _stage("laying out, lifting into 3D and verifying")
        result = plan(
            code,
            open_string=args.open,
            method=args.method,
            end=None if args.end == "best" else args.end,
            pitch=args.pitch,
            diameter=args.diameter,
            max_slope=args.max_slope,
            lead_out_share=args.lead_out,
            hold_downs=args.hold_downs,
        )
        _stage("planning the untangling")
        undo = untangle(result.fixtures.array, diameter=args.diameter)
        title = result.knot.name or _recognised(result, closed=not args.open)
        _stage("writing the plan and its pictures")
        output.write_plan(args.out, result, undo, title=title, pictures=args.pictures)
        _stage("")
    print(_plan_text(result, args.out, output.PLAN_FILES[args.pictures], title))
    print(f"untangling: {plural(len(undo.pulls), 'pull')}, ends in {output.remaining_knot(undo)}")
    return 0 if result.verified and undo.untied else 1


def _recognised(result: Plan, closed: bool) -> str:
    """A code given without a name, named when the table has its knot: "code (5_2)"."""
    from knotloom.knots import identify
    from knotloom.planning import expected_pd

    pd, exact = expected_pd(result.knot, closed=closed)
    name = identify(pd)
    if name.startswith("unknown") or name == "0_1":
        return "code"
    # a code without crossing signs is its knot or the mirror image alike
    return f"code ({name.replace(' (mirror)', ', its mirror image' if exact else '')})"


def _plan_text(result: Plan, out: Path, files: Sequence[str], title: str) -> str:
    lay, w, v = result.layout, result.weave, result.verification
    straight = sum(lay.straight)
    verdict = "verified" if result.verified else "NOT VERIFIED"
    return "\n".join(
        [
            f"{title}: {w.code.crossings} crossings, cut {w.cut}, "
            f"tip at the {w.end} end ({result.chosen_by})",
            f"re-grasps m = {w.regrasps} (naive {w.naive_regrasps}); "
            f"{straight} of {len(lay.straight)} weaving sequences on one straight line"
            + "".join(f"; sequence {i} is not" for i, ok in enumerate(lay.straight, 1) if not ok),
            f"layout ({lay.method}): {lay.segments} segments "
            + (  # the paper's bound is for knots of 3 crossings or more, which a layout keeps
                f"against 3k-2 = {lay.bound}, "
                if w.code.crossings >= 3
                else "(3k-2 bounds 3 crossings or more), "
            )
            + f"{lay.bends} bends, grid {lay.grid[0]} x {lay.grid[1]} at {lay.pitch:g} mm, "
            f"string {lay.length_mm:.0f} mm (lead-out {lay.lead_out_mm:.0f}), "
            f"clearance {lay.min_clearance_mm:.0f} mm",
            f"shape: {result.shape.height_mm:.1f} mm high; at every crossing the centrelines "
            f"are {result.shape.separation_mm:g} mm apart or more"
            + "".join(
                f"; weft line {k + 1} is not straight in 3D: {result.shape.why_not_straight(k)}"
                for k, _ in result.shape.slope_needed
            ),
            f"{verdict}: {v.invariant} ({v.chirality}), Gauss code "
            f"{'matches' if v.gauss_match else 'differs'}",
            f"fixtures: {plural(result.fixtures.rods, 'rod')}, "
            f"{plural(result.fixtures.supports, 'support')}"
            + (
                f", {plural(result.fixtures.hold_downs, 'hold-down')}"
                if result.fixtures.hold_downs
                else ""
            )
            + " on "
            f"{result.fixtures.table_area[0]:.0f} x {result.fixtures.table_area[1]:.0f} mm; "
            f"re-grasps {result.motion.regrasps} (naive {result.motion.naive_regrasps}, "
            f"one crossing at a time {result.motion.one_by_one_regrasps}); "
            + (
                "one layout serves every pass"
                if result.one_layout
                else f"{len(result.configurations)} passes have a configuration of their own"
            ),
            f"wrote {_listing(files)} in {out}",
        ]
    )


def _untangle(args: argparse.Namespace) -> int:
    from knotloom import output
    from knotloom.knots import read_knot
    from knotloom.planning import plan, untangle
    from knotloom.verify import read_curve
    from knotloom.verify.observed import observe

    if (args.knot is None) == (args.curve is None):
        raise KnotInputError("give a knot or --from CURVE, not both and not neither")
    seen = ""
    with _claimed(args.out, args.force):
        if args.curve is not None:
            observed = observe(read_curve(args.curve), args.diameter)
            points, seen = observed.points, observed.note
        else:
            points = plan(read_knot(args.knot), diameter=args.diameter).fixtures.array
        try:
            undo = untangle(points, diameter=args.diameter)
        except ValueError as error:  # a curve with no generic projection
            raise KnotInputError(f"{args.curve}: {error}") from None
        output.write_untangle(args.out, undo, pictures=args.pictures)
    left = output.remaining_knot(undo)
    if seen:
        print(f"{args.curve}: {seen}")
    print(f"{undo.start_knot}: {plural(len(undo.pulls), 'pull')}; what is left is {left}")
    for n, pull in enumerate(undo.pulls, 1):
        print(
            f"  pull {n}: {len(pull.cells)} cells on the {pull.side}, grasp at "
            f"({pull.grasp[0]:.0f}, {pull.grasp[1]:.0f}, {pull.grasp[2]:.0f}) mm, "
            f"then {pull.remaining_knot}"
        )
    return 0 if undo.untied else 1


def _verify(args: argparse.Namespace) -> int:
    from knotloom.knots import read_knot
    from knotloom.planning import expected_pd
    from knotloom.verify import read_curve, verify_curve

    code = read_knot(args.knot)
    points = read_curve(args.curve)
    pd, exact = expected_pd(code, closed=not args.open)
    try:
        result = verify_curve(points, pd, exact=exact, diameter=args.diameter)
    except ValueError as error:  # no generic projection of a degenerate curve
        raise KnotInputError(f"{args.curve}: {error}") from None
    if args.json:
        print(json_text(result.to_json()))
    else:
        verdict = "is" if result.knot_match else "is NOT"
        seen = f" ({result.observed})" if result.observed else ""
        print(
            f"{args.curve} {verdict} {code.name or args.knot}: {result.invariant} "
            f"({result.chirality}); {result.crossings} crossings seen{seen}"
        )
    return 0 if result.knot_match else 1


def _weave(args: argparse.Namespace) -> None:
    from knotloom.knots import read_knot
    from knotloom.knots.diagram import check_planar
    from knotloom.knots.realisable import candidates, realisable

    code = read_knot(args.knot)
    check_planar(code, closed=not args.open)  # a virtual knot is refused here too
    ranked = candidates(code, open_string=args.open)  # every cut, whatever --end says
    r = realisable(code, open_string=args.open, ranked=ranked)
    w = ranked.fewest() if args.end == "best" else ranked.at(0, args.end)  # woven once
    if args.json:
        print(json_text(w.to_json() | {"realisable": r.to_json()}))
    else:
        print(_weave_text(w, r))


def _weave_text(w: Weave, r: Realisable) -> str:
    import numpy as np

    # numpy str arrays indexed by label, joined by _text_rows: a code may have
    # 10^6 crossings, and a Python string a cell took seconds
    code, u = w.code, w.code.user
    users = np.array(("", *code.user_labels), dtype=bytes)  # labels are ASCII
    role = np.full(len(users), b"w")  # warp, unless weft or the kink
    role[list(w.weft)] = b"W"
    role[w.kink] = b"k"
    seq_of = np.full(len(users), b"", dtype=f"S{len(str(w.regrasps))}")
    if w.weaving_sequences:
        seq_of[np.concatenate(w.weaving_sequences)] = np.repeat(
            np.arange(1, w.regrasps + 1).astype(bytes), list(map(len, w.weaving_sequences))
        )
    width = int(np.char.str_len(users).max()) + 1
    # each passage's token: label + sign, at label + k * over
    signed = np.concatenate((np.char.add(users, b"-"), np.char.add(users, b"+")))
    tokens = np.char.rjust(signed, width)[code.label_array + len(users) * code.over_array]
    title = code.name or "code"
    chirality = "chirality fixed" if code.chirality_fixed else "up to mirror image"
    lines = [
        f"{title}: {code.crossings} crossings ({chirality}), cut {w.cut}, "
        f"removed from the {w.end} end",
        "",
        "code  " + _text_rows([tokens], "", " "),
        "role  " + _text_rows([np.char.rjust(role, width)[code.label_array]], "", " "),
        "      (W weft, w warp, k kink)",
        "",
        "step  crossing  sign  role  sequence",
    ]
    names = np.array([b"warp", b"weft", b"kink"])[(role == b"W") + 2 * (role == b"k")]
    at = np.array(w.removed)
    steps = [
        np.char.rjust(np.arange(1, len(at) + 1).astype(bytes), 4),
        np.char.rjust(users[at], 8),
        np.where(np.array(w.removed_over), b"   +", b"   -"),
        names[at],
        np.char.rjust(seq_of[at], 8),
    ]
    lines.append(_text_rows(steps, "  ", "\n"))
    lines.append("")
    for i, s in enumerate(w.weaving_sequences, 1):
        lines.append(f"weaving sequence {i}: {_text_rows([users[list(s)]], '', ' ')}")
    if not w.weaving_sequences:
        lines.append("no weaving sequence: every crossing is warp")
    lines += [
        f"re-grasps: m = {w.regrasps}, against {w.naive_regrasps} for the naive count "
        "(one per weft crossing and per run of warp crossings, paper §3.3)",
        f"Lemma 2 (warp laid from the fixed end without re-grasp): "
        f"{'holds' if w.lemma2 else 'fails'}",
        f"Theorem 1 (no label twice in a weaving sequence): {'holds' if w.theorem1 else 'fails'}",
    ]
    pairs = zip(w.weft_self_crossings, w.weft_under_trail, strict=True)
    for i, (crossings, under) in enumerate(pairs, 1):
        if crossings:
            over = [x for x in crossings if x not in under]
            ways = [f"over its own trail at {' '.join(u(x) for x in over)}"] if over else []
            if under:
                held = " ".join(u(x) for x in under)
                ways.append(f"under a stretch of it laid high on a support at {held}")
            how = f"a polyline pass round rods makes it, the tip {' and '.join(ways)}"
            lines.append(
                f"sequence {i} pulls a stretch that crosses itself at "
                f"{' '.join(u(x) for x in crossings)}: one straight line cannot make it; {how}"
            )
    loops = ", ".join(f"{u(a)}-{u(b)}" for a, b in w.loops_through_loops) or "none"
    lines.append(f"loops through loops (paper §5): {loops}")
    lines.append(
        f"a plan: m_plan = {r.plan.regrasps} re-grasp{'s' if r.plan.regrasps != 1 else ''} "
        f"(cut {r.plan.cut}, {r.plan.end} end), against WEAVE's best m = {r.best.regrasps}"
    )
    if r.raised:
        many = "s" if len(r.raised) > 1 else ""
        lines.append(
            f"its warp passes the tip under the strand{many} laid over first at crossing{many} "
            f"{' '.join(map(r.plan.code.user, r.raised))}, raised on "
            f"{'supports' if many else 'a support'} (Lemma 2 fails there): no re-grasp of "
            "its own, the next pass's frees the arm"
        )
    if r.searched:
        lines.append(r.searched)
    return "\n".join(lines)


def _text_rows(columns: list[Any], sep: str, end: str) -> str:
    """Rows of cells, one cell from each column (numpy bytes arrays of one
    length, ASCII) joined by ``sep``, each row ended by ``end`` but the last:
    made as one array of characters, dropping the NULs numpy pads shorter
    cells with (no label holds one)."""
    import numpy as np

    n = len(columns[0])

    def filler(text: str) -> Any:
        return np.tile(np.frombuffer(text.encode("ascii"), dtype=np.uint8), (n, 1))

    parts = []
    for i, column in enumerate(columns):
        if i and sep:
            parts.append(filler(sep))
        parts.append(np.ascontiguousarray(column).view(np.uint8).reshape(n, -1))
    parts.append(filler(end))
    text = np.concatenate(parts, axis=1).tobytes().replace(b"\0", b"").decode("ascii")
    return text[: len(text) - len(end)]


def _census(args: argparse.Namespace) -> None:
    from tqdm import tqdm

    from knotloom import census
    from knotloom.files import write_rows

    out: Path | None = args.out
    if out is not None and out.suffix not in (".csv", ".parquet"):
        raise KnotInputError(f"--out {out}: the file must end in .csv or .parquet")
    if out is not None and out.suffix == ".parquet" and importlib.util.find_spec("pyarrow") is None:
        raise KnotInputError(
            f"--out {out}: Parquet needs pyarrow: pip install 'knotloom[parquet]', "
            "or write .csv, which needs nothing"
        )
    from knotloom.knots import ht

    top = max((13, *ht.installed()))
    if not 3 <= args.max_crossings <= top:
        raise KnotInputError(
            f"--max-crossings must be 3 to {top}: the tables installed start at 3_1 "
            f"and stop at {top} crossings"
        )
    if not 3 <= args.min_crossings <= args.max_crossings:
        raise KnotInputError("--min-crossings must be 3 to --max-crossings")
    if args.sample is not None and args.sample < 1:
        raise KnotInputError("--sample must be at least 1")
    if args.jobs < 1:
        raise KnotInputError("--jobs must be at least 1")
    if args.robot != "none" and not args.simulate:
        raise KnotInputError("--robot needs --simulate")
    if args.hold_downs and not (args.plan or args.simulate):
        raise KnotInputError("--hold-downs needs --plan or --simulate")
    if args.scheduler and args.engine == "process":
        raise KnotInputError("--scheduler needs --engine ray or dask")
    from knotloom.batch.engines import cpus

    if args.jobs > cpus() and not args.scheduler:  # a cluster has CPUs of its own
        print(
            f"knotloom: warning: --jobs {args.jobs} is more than the {plural(cpus(), 'CPU')} "
            f"this process may use: running at most {plural(cpus(), 'worker')}",
            file=sys.stderr,
        )
    if out is not None:
        from knotloom.directory import claim_file

        out = claim_file(out)
    knots = census.sample(args.max_crossings, args.min_crossings, args.sample, args.seed)
    kept = None if out is None else out.with_name(out.name + ".parts")
    quiet = not sys.stderr.isatty()

    def batch(name: str, chunk: int, work: Any = census.census_rows) -> list[Any]:
        with tqdm(total=len(knots), unit="knot", disable=quiet, file=sys.stderr, desc=name) as bar:
            return census.census(
                chunk=chunk,
                progress=bar.update,
                work=work,
                knots=knots,
                jobs=args.jobs,
                engine=args.engine,
                scheduler=args.scheduler,
                parts=None if kept is None else kept / name,
            )

    rows: list[census.CensusRow] = batch("weave", 1000)
    columns: tuple[str, ...] = census.COLUMNS
    tuples = [r.as_tuple() for r in rows]
    plans: list[census.PlanRow] = []
    if args.plan:
        plans = batch("plan", 25, functools.partial(census.plan_rows, hold_downs=args.hold_downs))
        columns += census.PLAN_COLUMNS
        tuples = [t + p.as_tuple() for t, p in zip(tuples, plans, strict=True)]
    sims: list[SimRow] = []
    if args.simulate:
        sims = batch(
            "simulate",
            4,
            functools.partial(census.sim_rows, robot=args.robot, hold_downs=args.hold_downs),
        )
        columns += census.SIM_COLUMNS[1:]
        tuples = [t + dataclasses.astuple(s)[1:] for t, s in zip(tuples, sims, strict=True)]
    if out is not None:
        try:
            write_rows(out, columns, tuples)
        except OSError as error:  # a full disk: the parts are kept, to write them again
            raise KnotInputError(
                f"{out} cannot be written: {error.strerror or error}; "
                f"the rows are kept in {kept}, and the same command writes them"
            ) from None
        if kept is not None:  # the whole table is written: its parts are done with
            shutil.rmtree(kept, ignore_errors=True)
    print(_summary_text(census.summary(rows)))
    if sims:
        print()
        print(_sim_summary_text(sims))
    if plans:
        print()
        print(_plan_summary_text(census.plan_summary(plans, rows)))
        for p in plans:
            if p.error or not p.verified:
                print(f"  {p.name}: {p.error or 'not verified'}")
    if out is not None:
        print(f"\n{len(rows)} rows written to {out}")


def _sim_summary_text(sims: list[SimRow]) -> str:
    n = len(sims)
    tied = sum(s.tie_success for s in sims)
    untied = sum(s.untangle_success for s in sims)
    sim, wall = sum(s.sim_seconds for s in sims), sum(s.wall_seconds for s in sims)
    lines = [
        f"simulation with robot {sims[0].robot}: tied {tied} of {n} ({100 * tied / n:.1f} %), "
        f"untangled {untied} of {n} "
        f"({100 * untied / n:.1f} %); {sim:.0f} s simulated in {wall:.0f} s "
        f"({sim / max(wall, 1e-9):.2f}x real time)"
    ]
    for s in sims:
        if not s.tie_success:
            lines.append(f"  {s.name} tie: {s.tie_failure}")
        if not s.untangle_success:
            lines.append(f"  {s.name} untangle: {s.untangle_failure}")
    return "\n".join(lines)


def _simulate(args: argparse.Namespace) -> int:
    if args.render:
        os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is first imported
    from knotloom import output, schema

    directory: Path = args.dir
    if args.robot == "none" and (args.ghost or args.tool_yaw != "auto" or args.base):
        raise KnotInputError("--ghost, --tool-yaw and --base need --robot")
    if args.closed_loop and not args.untangle:
        raise KnotInputError("--closed-loop needs --untangle")
    from knotloom.mjlog import mujoco_warnings

    # the whole run under DIR's lock, so no plan is swapped in beneath it
    with _plan_dir_locked(directory):
        # the files first, validated before MuJoCo or matplotlib is even imported
        plan_json = output.read_json(directory / "plan.json", schema.PLAN)
        undo_json = None
        if args.untangle and not args.closed_loop:
            undo_json = output.read_json(directory / "untangle.json", schema.UNTANGLE)
        mode = "untangle" if args.untangle else "tie"
        if args.render:  # a frames folder knotloom may not replace is refused before any run
            output.claim_frames(directory, mode)
        with mujoco_warnings():  # nothing written outside DIR, MuJoCo's log included
            return _simulation(args, plan_json, undo_json, mode)


def _simulation(args: argparse.Namespace, plan_json: Any, undo_json: Any, mode: str) -> int:
    from knotloom import output
    from knotloom.errors import RenderError, Unreachable
    from knotloom.pictures import FrameWriter

    directory: Path = args.dir
    notes: tuple[str, ...] = ()
    try:
        if args.closed_loop:
            _writable_dir(directory)
        else:
            shown, go = _prepared(args, plan_json, undo_json)
            _writable_dir(directory)
        frames = FrameWriter(directory / f"frames-{mode}") if args.render else None
        try:
            if args.closed_loop:
                shown, result, notes = _closed_loop(args, plan_json, frames)
            else:
                result = go(frames)
            files = output.write_simulation(directory, shown, result, frames, fps=args.fps)
        except RenderError as error:
            raise KnotInputError(str(error)) from None
        finally:
            if frames is not None:  # no .frames-MODE.* folder is left behind, whatever happened
                frames.discard()
    except Unreachable as error:
        print(f"knotloom: error: {error}", file=sys.stderr)
        return 1
    print(_sim_text(result, directory, files))
    short = _shed_short(result)
    if mode == "tie" and short and not any(f["kind"] == "hold-down" for f in plan_json["fixtures"]):
        print(
            f"under 80 % of the plan as the tip went through: crossing {', '.join(short)}; "
            "knotloom plan --hold-downs staples the strands a pass goes over to the table"
        )
    for line in notes:
        print(line)
    if result.interrupted:
        return 130
    return 0 if result.success else 1


def _prepared(
    args: argparse.Namespace, plan_json: Any, undo_json: Any
) -> tuple[Scene, Callable[[FrameSink | None], Simulation]]:
    """The scene ``simulate`` writes, and its run with the mocap hands or with
    ``--robot``'s arms (raises :class:`~knotloom.errors.Unreachable`)."""
    from knotloom.sim import scene, simulate

    progress = sys.stderr.isatty()
    if args.robot == "none":
        s = scene(plan_json, "tie" if undo_json is None else "untangle", undo_json)
        return s, lambda frames: simulate(s, progress=progress, on_frame=frames, fps=args.fps)
    from knotloom.robots.workcell import Base
    from knotloom.sim.arms import arm_scene
    from knotloom.sim.drive import simulate_arms

    given = None if args.base is None else [Base(*b) for b in args.base]
    arms = arm_scene(plan_json, args.robot, given, undo_json)

    def go(frames: FrameSink | None) -> Simulation:
        return simulate_arms(
            arms, progress=progress, on_frame=frames, fps=args.fps,
            yaw=args.tool_yaw, ghost=args.ghost,
        )  # fmt: skip

    return dataclasses.replace(arms.scene, xml=arms.xml), go


def _closed_loop(
    args: argparse.Namespace, plan_json: Any, frames: FrameSink | None
) -> tuple[Scene, Simulation, tuple[str, ...]]:
    """``simulate --untangle --closed-loop``: observe, plan one pull, pull, again.
    The last pull's scene, the loop's outcome and what it saw and did."""
    from knotloom.loop import untangle_closed_loop

    shown: list[Scene] = []

    def run(now: Any, undo: Any) -> Simulation:
        s, go = _prepared(args, now, undo)
        shown.append(s)
        return go(frames)

    loop = untangle_closed_loop(plan_json, noise_mm=args.noise, seed=args.seed, run=run)
    return shown[-1], loop.result, loop.notes


def _shed_short(result: Simulation) -> list[str]:
    """The crossings that kept less than 80 % of their planned gap as the tip
    passed, each with what it kept."""
    return [
        f"{c.label} ({c.at_pass_mm:.1f} mm)"
        for c in result.crossings
        if c.at_pass_mm is not None and c.at_pass_mm < 0.8 * c.planned_mm
    ]


def _sim_text(result: Simulation, directory: Path, files: Sequence[str]) -> str:
    verdict = "success" if result.success else f"FAILED: {result.failure}"
    gaps = [c.simulated_mm for c in result.crossings if c.simulated_mm is not None]
    lines = [
        f"{result.knot} {result.mode}: {verdict}",
        f"final knot {result.final_knot} ({result.verification.invariant})",
        f"deepest rope-rope overlap {result.max_overlap_mm:.2f} mm "
        f"(at t = {result.overlap.time_s:.2f} s, {result.overlap.move}); "
        f"{result.vertices} vertices {result.spacing_mm:.1f} mm apart",
    ]
    if gaps:
        lines.append(
            f"crossings: over-strand {min(gaps):.1f} to {max(gaps):.1f} mm above the under-strand "
            f"({len(gaps)} of {len(result.crossings)} found)"
        )
    passed = [c.at_pass_mm for c in result.crossings if c.at_pass_mm is not None]
    if passed:
        planned = min(c.planned_mm for c in result.crossings)
        lines.append(
            f"as the tip went through: {min(passed):.1f} to {max(passed):.1f} mm at "
            f"{len(passed)} crossings, planned {planned:.1f} mm"
        )
    lines.append(
        f"simulated {result.sim_time_s:.2f} s in {result.wall_time_s:.2f} s wall "
        f"({result.real_time_factor:.2f}x real time)"
    )
    if result.robot != "none":
        on_string = max((c.max_force_n for c in result.arm_contacts), default=0.0)
        bodkin = any(c.geom == "bodkin" for c in result.arm_contacts)
        deep = max(result.arm_contacts, key=lambda c: c.depth_mm, default=None)
        into = (
            f"{deep.depth_mm:.1f} mm ({deep.geom}, {deep.depth_move})"
            if deep is not None and deep.depth_mm > 0
            else "0 mm"
        )
        fixture = max(result.fixture_contacts, key=lambda c: c.max_force_n, default=None)
        hit = (
            f"{fixture.max_force_n:.1f} N ({fixture.geom} on {fixture.other}, {fixture.move})"
            if fixture is not None
            else "none"
        )
        lines.append(
            f"robot {result.robot}: {result.regrasps_executed} of {result.regrasps_planned} "
            f"{'re-grasps' if result.mode == 'tie' else 'grasps'}; "
            f"{'arm or bodkin' if bodkin else 'arm'} on string at most "
            f"{on_string:.2f} N, and into it, away from the grasp, {into}; "
            f"arm on fixtures at most {hit}"
        )
    lines.append(f"wrote {', '.join(files)} in {directory}")
    return "\n".join(lines)


def _plan_summary_text(summary: list[dict[str, object]]) -> str:
    lines = [
        "plans by crossing number: means of segments, rods per crossing, WEAVE's best m, the\n"
        "plan's m, re-grasps of the motion plan, of paper 3.3's naive count and of laying\n"
        "crossings one by one; counts of knots verified, over 3k-2, with every weaving sequence\n"
        "straight, whose plan re-grasps best m times, gripper clear",
        f"{'crossings':>9} {'knots':>6} {'verified':>8} {'segments':>8} {'3k-2':>5} "
        f"{'over':>5} {'straight':>8} {'rods/k':>6} {'best m':>6} {'m_plan':>6} "
        f"{'regrasps':>8} {'naive':>6} {'1-by-1':>6} {'at best':>7} {'clear':>6} {'median ms':>9}",
    ]
    for s in summary:
        lines.append(
            f"{s['crossings']:>9} {s['knots']:>6} {s['verified']:>8} {s['mean_segments']:>8.2f} "
            f"{s['bound']:>5} {s['over_bound']:>5} {s['all_straight']:>8} "
            f"{s['rods_per_crossing']:>6.2f} {s['mean_m_best']:>6.2f} {s['mean_m_plan']:>6.2f} "
            f"{s['mean_regrasps']:>8.2f} {s['mean_naive']:>6.2f} {s['mean_one_by_one']:>6.2f} "
            f"{s['at_best_m']:>7} {s['gripper_clear']:>6} {s['median_ms']:>9.1f}"
        )
    return "\n".join(lines)


def _summary_text(summary: Sequence[census.Summary]) -> str:
    ms = sorted({m for s in summary for m in s["m_best_counts"]})
    head = (
        f"{'crossings':>9} {'knots':>6} {'m right':>8} {'m best':>7} {'m_plan':>7} "
        f"{'raised':>6} {'naive':>6} {'at best':>8}"
    )
    head += "".join(f" {'m=' + str(m):>6}" for m in ms)
    lines = [
        "re-grasps by crossing number: means of m (right end, best, a plan's), of the warp\n"
        "strands a plan raises and the naive count; knots whose plan re-grasps best m times;\n"
        "knots by best m",
        head,
    ]
    for s in summary:
        counts = s["m_best_counts"]
        line = (
            f"{s['crossings']:>9} {s['knots']:>6} {s['mean_m_right']:>8.2f} "
            f"{s['mean_m_best']:>7.2f} {s['mean_m_plan']:>7.2f} {s['mean_raised_warp']:>6.2f} "
            f"{s['mean_naive']:>6.2f} {s['at_best_m']:>8}"
        )
        line += "".join(f" {counts.get(m, 0):>6}" for m in ms)
        lines.append(line)
    return "\n".join(lines)


def _listing(files: Sequence[str]) -> str:
    return ", ".join(files[:-1]) + " and " + files[-1]


if __name__ == "__main__":
    raise SystemExit(main())
