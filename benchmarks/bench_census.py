"""Full-table census: linear-time WEAVE against the naive reference, in one run.

Every knot of the embedded table (12,965), every cut point and both ends.
Prints the time of each method on one core and the speed-up. The naive
reference computes the same census rows by rebuilding the code after every
removal (``remove_naively``); both must agree on every row.

    python benchmarks/bench_census.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from itertools import groupby, pairwise

from knotloom import Code, census
from knotloom.knots import table
from knotloom.knots.weave import ENDS, remove_naively


def _measures(signs: list[bool]) -> tuple[int, int, int]:
    """m, length of the first weaving sequence, naive count, from removal signs."""
    weft = [a != b for a, b in pairwise(signs)]
    runs = [(kind, len(list(group))) for kind, group in groupby(weft)]
    m = sum(1 for kind, _ in runs if kind)
    first = next((n for kind, n in runs if kind), 0)
    return m, first, sum(weft) + sum(1 for kind, _ in runs if not kind)


def naive_row(knot: table.TableKnot, signed: list[int]) -> census.CensusRow:
    """A census row computed with the naive O(k^2) removal for every cut and end."""
    code = Code.from_entries([(abs(x), x > 0) for x in signed])
    found = {}
    for cut in range(len(code.labels)):
        rotated = code.rotated(cut)
        for e, end in enumerate(ENDS):
            found[cut, e] = _measures([o for _, o in remove_naively(rotated, end)])
    cut, e = min(found, key=lambda c: (found[c][0], -found[c][1], *c))
    return census.CensusRow(
        knot.name,
        knot.crossings,
        found[0, 0][0],
        found[0, 1][0],
        found[cut, e][0],
        cut,
        ENDS[e],
        found[cut, e][2],
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="best of this many census runs")
    args = parser.parse_args()
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core

    t = time.perf_counter()
    knots = table.knots()
    load = time.perf_counter() - t

    times = []
    for _ in range(args.repeat):
        t = time.perf_counter()
        rows = census.census()
        times.append(time.perf_counter() - t)
    fast = min(times)

    t = time.perf_counter()
    naive = [naive_row(k, s) for k, s in zip(knots, census.signed_codes(knots), strict=True)]
    slow = time.perf_counter() - t
    assert naive == rows, "the naive reference and the census disagree"
    pairs = sum(4 * k.crossings for k in knots)
    print(
        f"machine: {platform.machine()}, {platform.python_implementation()} "
        f"{platform.python_version()}, pinned to one core"
    )
    print(f"knots: {len(knots)}, (cut, end) pairs: {pairs}, rows agree: yes")
    print(f"table load (database-knotinfo):           {load:8.3f} s")
    print(f"census, vectorised linear WEAVE (best of {args.repeat}): {fast:8.3f} s")
    print(f"census, naive reference:                  {slow:8.3f} s")
    print(f"speed-up of the census over the naive reference: {slow / fast:6.1f}x")
    print(f"census rows: {len(rows)}, mean best m: {sum(r.m_best for r in rows) / len(rows):.3f}")


if __name__ == "__main__":
    main()
