"""Layouts against spherogram's own orthogonal drawing, and plan times.

For the table's knots (every knot up to 10 crossings and a seeded sample of
``--per`` knots of each larger crossing number, or ``--full``), in one run:

- knotloom's layout as planned (every weaving sequence straight where the
  flow allows): segments of the string, against the paper's 3k - 2;
- knotloom's minimum-bend drawing of the same string with nothing forced
  straight;
- spherogram's ``OrthogonalLinkDiagram`` of the same knot (the closed
  diagram, outer face chosen as spherogram chooses, the largest): its bends,
  which are its segments, since a closed orthogonal curve has as many
  segments as bends;
- ALIGN (``--method align``) against the orthogonal layout: how often the
  first weaving sequence ends on one straight line;
- the median time to plan (layout, heights, verification) by crossing number.

    python benchmarks/bench_layout.py [--per 100] [--full]
"""

from __future__ import annotations

import argparse
import ast
import platform
import random
import statistics
import time

import networkx as nx
import spherogram
from spherogram.links.orthogonal import OrthogonalLinkDiagram
from tqdm import tqdm

from knotloom import lay_out, plan, read_knot, realise
from knotloom.knots import table
from knotloom.layout.orthogonal import draw
from knotloom.layout.sequences import toward_tip


def spherogram_bends(pd: str) -> int:
    """Bends of spherogram's minimum-bend orthogonal drawing of the closed knot."""
    diagram = OrthogonalLinkDiagram(spherogram.Link(ast.literal_eval(pd)))
    flow = nx.min_cost_flow(diagram.face_network)
    return sum(
        w for a, out in flow.items() for b, w in out.items() if {"s", "t"}.isdisjoint({a, b})
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per", type=int, default=100, help="knots sampled per crossing number")
    parser.add_argument("--full", action="store_true", help="every knot of the table")
    args = parser.parse_args()
    rng = random.Random(2026)
    knots = []
    for k in range(3, 14):
        group = [x for x in table.knots() if x.crossings == k]
        knots += group if args.full or k <= 10 else rng.sample(group, min(args.per, len(group)))

    rows: dict[int, list[dict[str, float]]] = {}
    for knot in tqdm(knots, unit="knot"):
        start = time.perf_counter()
        p = plan(read_knot(knot.name))
        seconds = time.perf_counter() - start
        w = toward_tip(p.weave)
        free = draw(realise(w.code))
        aligned = lay_out(p.weave, method="align")
        rows.setdefault(knot.crossings, []).append(
            {
                "segments": p.layout.segments,
                "free": free.bends + 1,
                "spherogram": spherogram_bends(knot.pd),
                "verified": p.verification.knot_match and bool(p.verification.gauss_match),
                "straight": p.layout.straight[0] if p.layout.straight else True,
                "align": aligned.straight[0] if aligned.straight else True,
                "seconds": seconds,
            }
        )

    print(
        f"machine: {platform.machine()}, CPython {platform.python_version()}; "
        f"{len(knots)} knots ({'full table' if args.full else 'sampled'})"
    )
    print(
        f"{'k':>3} {'knots':>6} {'3k-2':>5} {'planned':>8} {'free':>6} {'spherogram':>10} "
        f"{'verified':>8} {'straight':>8} {'ALIGN':>6} {'median ms':>9}"
    )
    for k, group in sorted(rows.items()):

        def mean(key: str, g: list[dict[str, float]] = group) -> float:
            return statistics.fmean(r[key] for r in g)

        print(
            f"{k:>3} {len(group):>6} {3 * k - 2:>5} {mean('segments'):>8.2f} "
            f"{mean('free'):>6.2f} {mean('spherogram'):>10.2f} "
            f"{sum(r['verified'] for r in group):>8} {sum(r['straight'] for r in group):>8} "
            f"{sum(r['align'] for r in group):>6} "
            f"{statistics.median(r['seconds'] for r in group) * 1000:>9.1f}"
        )
    print("planned/free: segments of knotloom's string (weft lines straight / nothing forced);")
    print("spherogram: segments (= bends) of its closed orthogonal drawing; straight/ALIGN:")
    print("knots whose first weaving sequence is one straight line, orthogonal vs ALIGN.")


if __name__ == "__main__":
    main()
