"""How long the commands a user types take, from process start, stage by stage.

The total is the real command (``knotloom plan KNOT --out DIR`` and
``knotloom weave KNOT``), run ``--repeat`` times, median wall time. The stages
come from a child process that runs the same stage functions in the command's
order, timed from the child's interpreter start (Python's own start-up is the
difference to ``python -c pass``). The knot index is built before timing, as it
is once per machine.

    python benchmarks/bench_cli.py [--knots 8_18,13n_5000] [--repeat 5] [--readme]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from readme import rewrite

CHILD = r"""
import json, sys, time
from pathlib import Path
t0 = time.perf_counter()
marks = []
def mark(stage):
    marks.append((stage, time.perf_counter() - t0))
import knotloom.cli  # the parser, as every command builds it
from knotloom.knots import read_knot, realise, weave
if sys.argv[2] == "weave":
    from knotloom.knots.realisable import realisable
else:
    from knotloom import output
    from knotloom.planning import plan, untangle
mark("imports")
code = read_knot(sys.argv[1]); mark("read the knot (table index)")
if sys.argv[2] == "weave":
    realise(code); weave(code, "right"); realisable(code, open_string=False)
    mark("weave, and what a plan realises")
else:
    result = plan(code); mark("plan (layout, shape, fixtures, motion, verification)")
    undo = untangle(result.fixtures.array); mark("untangle (and name what is left)")
    output.write_plan(Path(sys.argv[3]), result, undo, "bench"); mark("write JSON and SVG")
print(json.dumps(marks))
"""


def _wall(args: list[str], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run(args, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--knots", default="8_18,13n_5000")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--readme", action="store_true", help="rewrite the README's block")
    args = parser.parse_args()
    knotloom = [sys.executable, "-m", "knotloom"]
    subprocess.run([*knotloom, "weave", "3_1"], check=True, capture_output=True)  # the index
    startup = _wall([sys.executable, "-c", "pass"], args.repeat)
    lines = [
        f"Python start-up alone: {startup * 1000:.0f} ms (median of {args.repeat}).",
        "",
        "| command | knot | wall, median | stages from process start (ms, cumulative) |",
        "|---|---|---|---|",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        for knot in args.knots.split(","):
            for command in ("weave", "plan"):
                out = str(Path(tmp) / knot)
                cli = [*knotloom, command, knot] + (["--out", out] if command == "plan" else [])
                wall = _wall(cli, args.repeat)
                child = subprocess.run(
                    [sys.executable, "-c", CHILD, knot, command, out],
                    check=True,
                    capture_output=True,
                    text=True,
                )
                marks = json.loads(child.stdout)
                stages = "; ".join(f"{s}: {(t + startup) * 1000:.0f}" for s, t in marks)
                lines.append(f"| `{command}` | {knot} | {wall:.2f} s | {stages} |")
    text = "\n".join(lines)
    print(text)
    if args.readme:
        rewrite("cli", text, "bench_cli.py")


if __name__ == "__main__":
    main()
