"""A long fuzzing run over knotloom's entry points, with hypothesis.

Each input goes to one entry point: ``read_knot`` and the ``from_*`` readers,
the JSON loader, the curve reader, and the command line in-process
(``weave CODE``, ``weave @FILE``, ``verify CURVE --knot K``, ``untangle --from
CURVE --out DIR``). The inputs are tests/strategies.py's: random and corrupted
codes in every notation, words of thousands of characters, brackets and JSON
nested deep, Unicode digits, labels of thousands of digits, curve files with
wrong types, missing keys, text, UTF-16, NaN and numbers beyond float range.

The only outcomes allowed are a result or knotloom's own error (one line, exit
status 2 on the command line). Printed: inputs tried, outcomes by entry point,
errors by kind, tracebacks (anything else raised, or a command's exit status
or stderr out of line), hangs (an input taking over ``--hang`` seconds) and
wrong files (a command that failed but left files, or succeeded with a file
that does not load).

    python benchmarks/fuzz.py [--count 100000] [--seed 0] [--hang 30] [--readme]

With ``--readme`` the figures also go into the README's ``fuzz`` block.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import shutil
import signal
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

from hypothesis import HealthCheck, Phase, given, seed, settings
from hypothesis import strategies as st
from hypothesis.errors import FlakyStrategyDefinition

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from knotloom.cli import main
from knotloom.errors import KnotloomError
from knotloom.files import clipped, parse_json
from knotloom.knots import notation
from knotloom.verify import read_curve
from strategies import curve_files, hostile_texts, json_texts, trees

TARGETS = {  # entry point: share of the inputs
    "read_knot": 30,
    "from_*": 10,
    "parse_json": 10,
    "read_curve": 15,
    "cli weave": 15,
    "cli weave @file": 5,
    "cli verify": 10,
    "cli untangle": 5,
}

KINDS = [  # the phrase that names an error's kind, first match wins
    "unknown knot name",
    "no knot name, nor a code",
    "is not a crossing",
    "not a digit 0-9",
    "cannot be in a",
    "labels have at most",
    "a label has at most",
    "would be one crossing",
    "brackets nested more than",
    "nested more than",
    "beyond float range",
    "more than 4300 digits",
    "is not a finite number",
    "not finite",
    "not valid JSON",
    "UTF-16",
    "not UTF-8",
    "not a CSV file",
    "several components",
    "malformed PD code",
    "malformed DT code",
    "unbalanced brackets",
    "empty",
    "appears once",
    "appears",
    "both times",
    "both signs",
    "no sign",
    "not an integer",
    "is text or a list",
    "is text, not",
    "columns",
    "not a number",
    "three numbers",
    "distinct points",
    "at least 2 points",
    "no points found",
    '"points"',
    "must lie within",
    "unknot",
    "virtual",
    "no planar realisation",
    "strands touch",
    "generic projection",
]


class Hang(BaseException):
    """An input ran past the hang limit (raised by SIGALRM)."""


def _kind(message: str) -> str:
    for phrase in KINDS:
        if phrase in message:
            return phrase
    return "other: " + " ".join(message.split()[:6])


class Tally:
    def __init__(self) -> None:
        self.tried = 0
        self.outcomes: Counter[tuple[str, str]] = Counter()
        self.kinds: Counter[str] = Counter()
        self.tracebacks: list[str] = []
        self.hangs: list[str] = []
        self.wrong_files: list[str] = []
        self.slowest = (0.0, "")
        self.restarts = 0  # rounds hypothesis ended on its own replay check

    def error(self, target: str, message: str) -> None:
        self.outcomes[target, "error"] += 1
        self.kinds[_kind(message)] += 1


def _library(target: str, data: st.DataObject, tally: Tally, where: Path) -> str:
    """Run one library entry point; returns a description of the input."""
    call: Callable[[], object]
    if target == "read_knot":
        text = data.draw(hostile_texts())
        call, shown = (lambda: notation.read_knot(text)), text
    elif target == "from_*":
        name = data.draw(st.sampled_from(["from_gauss", "from_pd", "from_dt", "from_name"]))
        tree = data.draw(trees())
        call, shown = (lambda: getattr(notation, name)(tree)), f"{name}({_safe(tree)})"
    elif target == "parse_json":
        text = data.draw(json_texts())
        call, shown = (lambda: parse_json(text, "f.json")), text
    else:
        name, raw = data.draw(curve_files())
        (where / name).write_bytes(raw)
        call, shown = (lambda: read_curve(where / name)), f"{name}: {raw[:60]!r}"
    try:
        call()
    except KnotloomError as error:
        message = str(error)
        if len(message.splitlines()) != 1:
            tally.tracebacks.append(f"{target}: message not one line: {clipped(shown, 80)!r}")
        tally.error(target, message)
    else:
        tally.outcomes[target, "result"] += 1
    return shown


def _cli(target: str, data: st.DataObject, tally: Tally, where: Path) -> str:
    """Run one command in-process inside ``where``; returns its argv."""
    inputs: list[str] = []
    if target == "cli weave":
        argv = ["weave", data.draw(hostile_texts().filter(lambda t: "\0" not in t))]
    elif target == "cli weave @file":
        (where / "code.txt").write_text(data.draw(hostile_texts()), errors="surrogatepass")
        argv, inputs = ["weave", "@code.txt"], ["code.txt"]
    else:
        name, raw = data.draw(curve_files())
        (where / name).write_bytes(raw)
        inputs = [name]
        if target == "cli verify":
            argv = ["verify", name, "--knot", data.draw(st.sampled_from(["3_1", "4_1", "0_1"]))]
        else:
            argv = ["untangle", "--from", name, "--out", "out", "--pictures", "none"]
    out, err = io.StringIO(), io.StringIO()
    before = os.getcwd()
    os.chdir(where)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                status = main(argv)
            except SystemExit as exit_:
                status = exit_.code if isinstance(exit_.code, int) else 2
    finally:
        os.chdir(before)
    shown = " ".join(clipped(a, 60) for a in argv)
    lines = err.getvalue().strip().splitlines()
    if status not in (0, 1, 2) or (status == 2 and len(lines) != 1):
        tally.tracebacks.append(f"{shown}: exit {status}, stderr {clipped(err.getvalue(), 200)!r}")
    left = sorted(p.name for p in where.iterdir())
    if status == 2:
        tally.error(target, lines[-1] if lines else "")
        if left != sorted(inputs):
            tally.wrong_files.append(f"{shown}: exit 2 left {left}")
    else:
        tally.outcomes[target, f"exit {status}"] += 1
        if target == "cli untangle" and not _loads(where / "out" / "untangle.json"):
            tally.wrong_files.append(f"{shown}: exit {status} without a loadable untangle.json")
        elif target != "cli untangle" and left != sorted(inputs):
            tally.wrong_files.append(f"{shown}: wrote {left}")
    return shown


def _loads(path: Path) -> bool:
    try:
        return json.loads(path.read_text()).get("schema") == "knotloom.untangle/1"
    except (OSError, ValueError, AttributeError):
        return False


def _safe(value: object) -> str:
    try:
        return clipped(repr(value), 60)
    except ValueError:  # an int too long for repr
        return "<unprintable>"


def fuzz(count: int, hang_s: float, seed_value: int) -> Tally:
    tally = Tally()
    names = [name for name, share in TARGETS.items() for _ in range(share)]

    def alarm(*_: object) -> None:
        raise Hang

    signal.signal(signal.SIGALRM, alarm)

    def one(data: st.DataObject) -> None:
        target = data.draw(st.sampled_from(names))
        where = Path(tempfile.mkdtemp(prefix="knotloom-fuzz-"))
        shown = target
        start = time.perf_counter()
        signal.setitimer(signal.ITIMER_REAL, hang_s)
        try:
            run = _cli if target.startswith("cli") else _library
            shown = run(target, data, tally, where)
        except Hang:
            tally.hangs.append(f"{target}: {clipped(shown, 80)!r}")
        except Exception as error:  # the failures this run counts
            tally.tracebacks.append(f"{target}: {type(error).__name__}: {clipped(str(error), 80)}")
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
            seconds = time.perf_counter() - start
            if seconds > tally.slowest[0]:
                tally.slowest = (seconds, f"{target}: {clipped(shown, 60)!r}")
            if seconds > hang_s:
                tally.hangs.append(f"{target} took {seconds:.1f} s: {clipped(shown, 80)!r}")
            shutil.rmtree(where, ignore_errors=True)
            tally.tried += 1
            if tally.tried % 1000 == 0:
                print(f"  {tally.tried} inputs...", file=sys.stderr, flush=True)

    rounds = 0
    while tally.tried < count:
        examples = settings(
            max_examples=count - tally.tried,
            deadline=None,
            database=None,
            phases=[Phase.generate],
            suppress_health_check=list(HealthCheck),
        )
        try:
            seed(seed_value + rounds)(examples(given(st.data())(one)))()
        except FlakyStrategyDefinition:
            # hypothesis's check of its own replay (an input that draws less
            # the second time), not knotloom's: go on with the next seed
            tally.restarts += 1
        rounds += 1
    return tally


def report(tally: Tally, seconds: float, hang_s: float) -> str:
    lines = [
        f"inputs tried: {tally.tried} in {seconds:.0f} s ({tally.tried / seconds:.0f} per second)",
        "outcomes by entry point:",
    ]
    for target in TARGETS:
        found = {o: n for (t, o), n in sorted(tally.outcomes.items()) if t == target}
        lines.append(f"  {target:16} " + ", ".join(f"{o} {n}" for o, n in found.items()))
    lines.append(f"errors by kind ({sum(tally.kinds.values())}):")
    lines += [f"  {n:7}  {kind}" for kind, n in tally.kinds.most_common()]
    lines += [
        f"tracebacks: {len(tally.tracebacks)}",
        *(f"  {t}" for t in tally.tracebacks[:20]),
        f"hangs over {hang_s:g} s: {len(tally.hangs)}",
        *(f"  {h}" for h in tally.hangs[:20]),
        f"wrong files: {len(tally.wrong_files)}",
        *(f"  {w}" for w in tally.wrong_files[:20]),
        f"slowest input: {tally.slowest[0]:.2f} s ({tally.slowest[1]})",
        f"hypothesis restarted with a new seed: {tally.restarts} times",
    ]
    return "\n".join(lines)


def _args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=100_000, help="inputs to try")
    parser.add_argument("--seed", type=int, default=0, help="hypothesis's seed")
    parser.add_argument("--hang", type=float, default=30.0, help="seconds that make a hang")
    parser.add_argument("--readme", action="store_true", help="rewrite the README's block")
    return parser.parse_args(argv)


if __name__ == "__main__":
    args = _args()
    began = time.perf_counter()
    result: Any = fuzz(args.count, args.hang, args.seed)
    text = report(result, time.perf_counter() - began, args.hang)
    print(text)
    if args.readme:
        from readme import rewrite

        rewrite("fuzz", f"```text\n{text}\n```", "fuzz.py")
    sys.exit(1 if result.tracebacks or result.hangs or result.wrong_files else 0)
