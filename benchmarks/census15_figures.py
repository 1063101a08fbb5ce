"""WEAVE's census over every knot up to 15 crossings (313,230), timed, with the
distribution of best m per crossing number as the README's table and plot.

    python benchmarks/census15_figures.py [--jobs 2]

Runs ``knotloom census --max-crossings 15`` as a user would, keeps its rows in
``benchmarks/results/census-15.parquet``, draws
``docs/census-15-m.svg`` and rewrites the README's census-15 block.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

from knotloom.files import atomic_path
from knotloom.pictures.canvas import Canvas
from readme import rewrite

HERE = Path(__file__).resolve().parent
ROWS = HERE / "results" / "census-15.parquet"
PLOT = HERE.parent / "docs" / "census-15-m.svg"
SHADES = ("#2a9d8f", "#e9c46a", "#f4a261", "#e4572e", "#8d99ae")


def plot(counts: dict[int, Counter[int]]) -> str:
    """Stacked bars: per crossing number, the share of knots by best m."""
    ks = sorted(counts)
    c = Canvas((-14.0, -12.0), (len(ks) * 10 + 34.0, 108.0), "best m by crossing number")
    for share in (0, 25, 50, 75, 100):
        c.polyline([(0, share), (len(ks) * 10, share)], "#d0d0d0", 0.2)
        c.text((-2, share - 1), f"{share}%", 3, anchor="end")
    for i, k in enumerate(ks):
        total, low = sum(counts[k].values()), 0.0
        for m in sorted(counts[k]):
            high = low + 100 * counts[k][m] / total
            x = i * 10 + 1
            c.polygon([(x, low), (x + 8, low), (x + 8, high), (x, high)], SHADES[min(m, 5) - 1])
            low = high
        c.text((i * 10 + 5, -5), str(k), 3, anchor="middle")
    c.text((len(ks) * 5, -10.5), "crossings", 3, anchor="middle")
    for m in range(1, 1 + max(max(v) for v in counts.values())):
        y = 100 - 8 * m
        c.polygon([(len(ks) * 10 + 4, y), (len(ks) * 10 + 8, y), (len(ks) * 10 + 8, y + 4),
                   (len(ks) * 10 + 4, y + 4)], SHADES[min(m, 5) - 1])  # fmt: skip
        c.text((len(ks) * 10 + 10, y + 0.8), f"m = {m}", 3)
    return c.svg()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    ROWS.parent.mkdir(exist_ok=True)
    command = ["census", "--max-crossings", "15", "--jobs", str(args.jobs), "--out", str(ROWS)]
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "knotloom", *command], check=True, capture_output=True, text=True
    )
    wall = time.perf_counter() - start
    import pyarrow.parquet as pq

    table = pq.read_table(ROWS, columns=["crossings", "m_best"]).to_pydict()
    counts: dict[int, Counter[int]] = {}
    for k, m in zip(table["crossings"], table["m_best"], strict=True):
        counts.setdefault(k, Counter())[m] += 1
    with atomic_path(PLOT) as tmp:
        tmp.write_text(plot(counts))
    summary = done.stdout.split("\n\n")[0].rstrip()
    text = (
        f"`knotloom {' '.join(command[:-2])}`: {len(table['crossings']):,} knots in "
        f"{wall:.0f} s wall on {args.jobs} workers.\n\n```\n{summary}\n```\n\n"
        "![best m by crossing number](docs/census-15-m.svg)"
    )
    print(text)
    rewrite("census-15", text, "census15_figures.py")


if __name__ == "__main__":
    main()
