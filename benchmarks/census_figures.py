"""The README's whole-table planning figures, from the census's own rows.

``--run`` plans and verifies every table knot (``knotloom census --plan``,
about 12 minutes on 2 cores) and keeps its printout and rows in
``benchmarks/results/`` (the rows, 2 MB, are not committed). Without it the
script reads them. Either way it rewrites the README's ``census-plan`` block:
the command's table by crossing number, and the counts the text cites.

    PYTHONPATH=src python benchmarks/census_figures.py [--run] [--jobs 2]
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

from readme import rewrite

RESULTS = Path(__file__).resolve().parent / "results"
ROWS = RESULTS / "census-plan.csv"
PRINTED = RESULTS / "census-plan.txt"


def run(jobs: int, max_crossings: int) -> None:
    RESULTS.mkdir(exist_ok=True)
    cmd = [sys.executable, "-m", "knotloom", "census", "--plan", "--jobs", str(jobs)]
    cmd += ["--max-crossings", str(max_crossings), "--out", str(ROWS)]
    print("+", " ".join(cmd), flush=True)
    start = time.perf_counter()
    done = subprocess.run(cmd, check=True, capture_output=True, text=True, env=os.environ)
    PRINTED.write_text(f"wall {time.perf_counter() - start:.0f} s, --jobs {jobs}\n{done.stdout}")


def _names(names: list[str]) -> str:
    return ", ".join(names[:12]) + (f" and {len(names) - 12} more" if len(names) > 12 else "")


def _all(fraction: str) -> bool:
    done, total = fraction.split("/")
    return done == total


def figures() -> str:
    with open(ROWS, newline="") as f:
        rows = list(csv.DictReader(f))
    printed = PRINTED.read_text()
    wall = printed.splitlines()[0]
    table = printed[printed.index("plans by crossing number") :].split("\n\n")[0]
    n = len(rows)
    ok = [r for r in rows if not r["error"]]
    verified = sum(r["verified"] == "True" for r in ok)
    exact = sum(r["chirality"] == "exact" for r in ok)
    straight = sum(_all(r["straight"]) for r in ok)
    bent = [r["name"] for r in ok if not _all(r["straight"])]
    crooked = [r["name"] for r in ok if not _all(r["straight_3d"])]
    clear = sum(r["gripper_clear"] == "True" for r in ok)
    regrasps = [(int(r["m_best"]), int(r["m_plan"]), int(r["regrasps"])) for r in ok]
    at_best = sum(g == b for b, _, g in regrasps)
    m_over = Counter((b, m) for b, m, _ in regrasps if m > b)
    extra = sum(g > m for _, m, g in regrasps)
    raised = sum(int(r["raised_warp"]) > 0 for r in ok)
    bodkin = sum(not r["no_bodkin"] for r in ok)
    blocked = sum("run-up" in r["no_bodkin"] for r in ok)
    over = ", ".join(f"{count:,} from {b} to {m}" for (b, m), count in m_over.most_common(3))
    over = f" ({over})" if over else ""
    lines = [
        "```console",
        table.rstrip(),
        "```",
        "",
        f"- {n:,} knots planned, {len(ok):,} without error; {verified:,} verified, "
        f"{exact:,} with exact chirality; {clear:,} with every gripper path clear; "
        f"{straight:,} with every weaving sequence on a straight line"
        + (f" (not {_names(bent)})" if bent else "")
        + ".",
        f"- {len(crooked):,} with a weft line that is not straight in 3D"
        + (f" ({_names(crooked)})" if crooked else "")
        + ": `plan.json` says why in the line's `why_not`.",
        f"- The plan's re-grasps equal WEAVE's best m for {at_best:,} of {len(ok):,} "
        f"({100 * at_best / max(len(ok), 1):.1f}%; issue 11 aims at 99%). The plan's m "
        f"exceeds the best m for {sum(m_over.values()):,}{over}: no layout of their "
        f"best-m candidates made every sequence by one pass. {extra:,} plans re-grasp "
        f"more than their m; {raised:,} raise warp strands laid over first (Lemma 2 "
        "failing), which costs no re-grasp.",
        f"- {bodkin:,} with a first weft pass an arm's bodkin can make; of the other "
        f"{len(ok) - bodkin:,}, {blocked:,} because something stands in its run-up, the "
        "rest because that pass is a polyline or not level (`no_bodkin`).",
        f"- `knotloom census --plan` took {wall}.",
    ]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", action="store_true", help="plan the table first (minutes)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--max-crossings", type=int, default=13)
    args = parser.parse_args()
    if args.run:
        run(args.jobs, args.max_crossings)
    if not ROWS.exists() or not PRINTED.exists():
        sys.exit("no census rows in benchmarks/results: run with --run first")
    text = figures()
    print(text)
    rewrite("census-plan", text, "census_figures.py")


if __name__ == "__main__":
    main()
