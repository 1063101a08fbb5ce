"""``knotloom plan`` of random 100- and 200-crossing diagrams: wall time, peak
memory, and what the plan did and skipped.

The diagrams are made as in ``bench_verify.py`` (spherogram's ``random_link``
with a seeded ``random``, exactly n crossings, given as a PD code; at 200
crossings most random maps are links, so seed s tries 1000 s, 1000 s + 1, ...
until one is a knot), and each
plan runs as its own process, whose peak resident memory is its
``ru_maxrss``; the load average is the machine's when the run started.

    python benchmarks/bench_big_plan.py [--sizes 100,200] [--seeds 1,2,3]
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

from bench_verify import diagram, run


def knot_diagram(n: int, seed: int) -> list[list[int]]:
    """The first of the seeds 1000 seed, 1000 seed + 1, ... whose diagram is a knot."""
    from spherogram.links.random_links import LinkGenerationError

    for attempt in range(1000):
        try:
            return diagram(n, 1000 * seed + attempt)
        except LinkGenerationError:
            continue
    raise SystemExit(f"no {n}-crossing knot from seed {seed}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="100,200")
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--readme", action="store_true", help="rewrite the README's block")
    args = parser.parse_args()
    lines = [
        "| crossings | seed | wall | peak memory | load | verified | how | layout | re-grasps |\n"
        "|---|---|---|---|---|---|---|---|---|"
    ]
    print(lines[0], flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        for n in (int(v) for v in args.sizes.split(",")):
            for seed in (int(v) for v in args.seeds.split(",")):
                load = os.getloadavg()[0]
                wall, mb, plan = run(knot_diagram(n, seed), Path(tmp) / f"{n}-{seed}")
                v = plan["verification"]
                how = "HFK skipped, signed code" if "skipped" in v["invariant"] else "HFK"
                verified = "yes" if v["knot_match"] and v["gauss_match"] else "no"
                lines.append(
                    f"| {n} | {seed} | {wall:.1f} s | {mb:.0f} MB | {load:.1f} | {verified} "
                    f"| {how} | {plan['chosen_by']} | {plan['regrasp_counts']['plan']} |"
                )
                print(lines[-1], flush=True)
    if args.readme:
        from readme import rewrite

        rewrite("big-plans", "\n".join(lines), "bench_big_plan.py")


if __name__ == "__main__":
    main()
