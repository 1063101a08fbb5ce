"""The README's closed-loop untangling figures, from the runs' own files.

Issue 11 asks that every knot up to 10 crossings whose planned untangling
needs two or more pulls untangles in simulation, closed-loop: observe the
simulated string (with a camera's noise), plan one pull from it, pull,
observe again. ``--run`` finds those knots (it plans every table knot up to
``--max-crossings`` and counts the pulls in its untangling), then for each
runs ``knotloom plan`` and ``knotloom simulate --untangle --closed-loop``
(mocap hands) into ``--work DIR/<knot>``; a knot whose run is already there
is not run again, so a long run resumes. Without ``--run`` it only reads
those directories. Either way it keeps the rows in
``benchmarks/results/closed-loop.csv``, prints them and rewrites the README
between ``<!-- figures: closed-loop -->`` and ``<!-- /figures -->``.

    PYTHONPATH=src python benchmarks/closed_loop_figures.py [--run] --work DIR
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
from pathlib import Path

from readme import rewrite

RESULTS = Path(__file__).resolve().parent / "results"
OUT = RESULTS / "closed-loop.csv"
COLUMNS = ("name", "planned_pulls", "success", "pulls", "failure", "sim_seconds", "wall_seconds")


def several_pulls(max_crossings: int) -> list[str]:
    """The table knots whose planned untangling takes two pulls or more."""
    from knotloom.knots import read_knot, table
    from knotloom.planning.pipeline import plan
    from knotloom.planning.untangle import untangle

    found = []
    for knot in table.knots(max_crossings):
        if len(untangle(plan(read_knot(knot.name)).fixtures.array).pulls) >= 2:
            found.append(knot.name)
            print(f"  {knot.name} needs several pulls", flush=True)
    return found


def run(names: list[str], work: Path) -> None:
    env = os.environ | {"MUJOCO_GL": "egl"}
    for name in names:
        d = work / name
        if (d / "sim-untangle.json").exists():
            continue
        plan = ["plan", name, "--out", str(d)]
        for cmd in (plan, ["simulate", str(d), "--untangle", "--closed-loop"]):
            print("+ knotloom", " ".join(cmd), flush=True)
            subprocess.run([sys.executable, "-m", "knotloom", *cmd], env=env, check=False)


def row(d: Path) -> dict[str, str]:
    """One run's row, from its ``untangle.json`` and ``sim-untangle.json``."""
    undo = json.loads((d / "untangle.json").read_text())
    sim = json.loads((d / "sim-untangle.json").read_text())
    return {
        "name": d.name,
        "planned_pulls": str(len(undo["pulls"])),
        "success": str(sim["success"]),
        "pulls": str(sim["regrasps_planned"]),  # knotloom.loop: one grasp per pull it planned
        "failure": sim["failure"] or "",
        "sim_seconds": f"{sim['sim_time_s']:.1f}",
        "wall_seconds": f"{sim['wall_time_s']:.1f}",
    }


def table(rows: list[dict[str, str]]) -> str:
    head = ("knot", "pulls in its plan", "untangled", "pulls made, each planned as observed")
    lines = ["| " + " | ".join(head) + " | what failed |", "| --- " * 5 + "|"]
    for r in rows:
        ok = "yes" if r["success"] == "True" else "no"
        cells = (r["name"], r["planned_pulls"], ok, r["pulls"], r["failure"].replace("|", "/"))
        lines.append("| " + " | ".join(cells) + " |")
    from knotloom.loop import NOISE_MM

    done = sum(r["success"] == "True" for r in rows)
    lines.append("")
    lines.append(f"{done} of {len(rows)} untangled, each run once (seed 0, {NOISE_MM:g} mm noise).")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", action="store_true", help="find the knots and run them (hours)")
    ap.add_argument("--work", type=Path, required=True, help="where the runs' directories are")
    ap.add_argument("--max-crossings", type=int, default=10)
    ap.add_argument("--knots", help="with --run: these knots, not the ones found")
    args = ap.parse_args()
    if args.run:
        names = args.knots.split(",") if args.knots else several_pulls(args.max_crossings)
        run(names, args.work)
    runs = args.work.iterdir() if args.work.is_dir() else iter(())
    dirs = sorted(
        (d for d in runs if (d / "sim-untangle.json").exists()),
        key=lambda d: [int(x) if x.isdigit() else x for x in re.split(r"(\d+)", d.name)],
    )
    if not dirs:
        sys.exit(f"no closed-loop runs in {args.work}: run with --run first")
    rows = [row(d) for d in dirs]
    from knotloom.files import write_rows

    write_rows(OUT, COLUMNS, [tuple(r[c] for c in COLUMNS) for r in rows])
    text = table(rows)
    print(text)
    rewrite("closed-loop", text, "closed_loop_figures.py")


if __name__ == "__main__":
    main()
