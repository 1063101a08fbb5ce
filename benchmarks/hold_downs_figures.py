"""What hold-downs change in the plans: every table knot up to
``--max-crossings`` (10 by default) planned bare and with ``--hold-downs``.

    PYTHONPATH=src python benchmarks/hold_downs_figures.py [--max-crossings 10] [--readme]

For each crossing number: the knots, those whose plan with hold-downs is
verified (exact chirality) with every gripper path clear and the same
re-grasps and straight weft lines as the bare plan, the staples per knot, the
held strands kept level on their hooks (bare, then with hold-downs) and how
much taller the shape stands (mean and most). With ``--readme`` it rewrites
the README's ``hold-downs`` block.
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict

import numpy as np

from readme import rewrite


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-crossings", type=int, default=10)
    parser.add_argument("--readme", action="store_true", help="rewrite the README's block")
    args = parser.parse_args()
    from knotloom.knots import read_knot, table
    from knotloom.planning import plan

    by: dict[int, list[tuple[bool, int, int, int, int, float]]] = defaultdict(list)
    start = time.perf_counter()
    for knot in table.knots(args.max_crossings):
        bare, held = plan(read_knot(knot.name)), plan(read_knot(knot.name), hold_downs=True)
        same = (
            held.verified
            and held.verification.chirality == "exact"
            and held.motion.clear
            and held.motion.regrasps == bare.motion.regrasps
            and held.shape.straight_lines == bare.shape.straight_lines
        )
        by[knot.crossings].append(
            (
                same,
                held.fixtures.hold_downs,
                len(bare.layout.held),
                len(bare.shape.level_holds),
                len(held.shape.level_holds),
                held.shape.height_mm - bare.shape.height_mm,
            )
        )
    wall = time.perf_counter() - start
    lines = [
        "| crossings | knots | with hold-downs: verified, clear, as many re-grasps and "
        "straight lines | staples a knot | held strands | level on their hooks, bare | "
        "with hold-downs | taller by, mean | most |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for k in sorted(by):
        rows = by[k]
        taller = [r[5] for r in rows]
        lines.append(
            f"| {k} | {len(rows)} | {sum(r[0] for r in rows)} | "
            f"{np.mean([r[1] for r in rows]):.2f} | {sum(r[2] for r in rows)} | "
            f"{sum(r[3] for r in rows)} | {sum(r[4] for r in rows)} | "
            f"{np.mean(taller):.1f} mm | {max(taller):.1f} mm |"
        )
    n = sum(len(r) for r in by.values())
    lines += ["", f"{n} knots planned twice in {wall:.0f} s."]
    text = "\n".join(lines)
    print(text)
    if args.readme:
        rewrite("hold-downs", text, "hold_downs_figures.py")


if __name__ == "__main__":
    main()
