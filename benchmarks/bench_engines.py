"""``census --plan`` over a seeded sample of 14- and 15-crossing knots on each
engine, side by side: wall time, knots per second, plans verified.

    python benchmarks/bench_engines.py [--sample 5000] [--engines process,ray] [--readme]

Each engine runs the same command a user would, ``knotloom census
--min-crossings 14 --max-crossings 15 --sample N --plan --jobs 2 --engine E``,
in its own process, one after the other; Ray's and Dask's times include
starting their local clusters.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from readme import rewrite


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", type=int, default=5000)
    parser.add_argument("--engines", default="process,ray")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--readme", action="store_true", help="rewrite the README's block")
    args = parser.parse_args()
    lines = [
        f"`census --plan` over {args.sample:,} knots of 14 and 15 crossings (seed 0), "
        f"{args.jobs} workers:",
        "",
        "| engine | wall | knots per second | plans verified | mean re-grasps | at best m |",
        "|---|---|---|---|---|---|",
    ]
    import pyarrow.parquet as pq

    printed = ""
    with tempfile.TemporaryDirectory() as tmp:
        for engine in args.engines.split(","):
            out = Path(tmp) / f"{engine}.parquet"
            command = [sys.executable, "-m", "knotloom", "census", "--min-crossings", "14",
                       "--max-crossings", "15", "--sample", str(args.sample), "--plan",
                       "--jobs", str(args.jobs), "--engine", engine, "--out", str(out)]  # fmt: skip
            start = time.perf_counter()
            done = subprocess.run(command, check=True, capture_output=True, text=True)
            printed = printed or done.stdout  # the first engine's tables, for the README
            wall = time.perf_counter() - start
            rows = pq.read_table(out).to_pylist()
            verified = sum(1 for r in rows if r["verified"])
            at_best = sum(1 for r in rows if not r["error"] and r["regrasps"] == r["m_best"])
            mean = sum(r["regrasps"] for r in rows) / len(rows)
            lines.append(
                f"| {engine} | {wall:.0f} s | {len(rows) / wall:.1f} | {verified:,} of "
                f"{len(rows):,} | {mean:.2f} | {at_best / len(rows):.1%} |"
            )
            print(lines[-1], flush=True)
    plans = [part for part in printed.split("\n\n") if part.startswith("plans by crossing")]
    text = "\n".join(lines) + "".join(f"\n\n```\n{part.strip()}\n```" for part in plans[:1])
    print(text)
    if args.readme:
        rewrite("engines", text, "bench_engines.py")


if __name__ == "__main__":
    main()
