"""Big diagrams: ``knotloom plan`` of random 50- and 80-crossing knots, with
wall time, peak memory and what verification ran or skipped.

Each diagram is ``spherogram.random_link(n, num_components=1,
initial_map_gives_link=True, simplify=None, prime_decomposition=False)`` with a
seeded ``random``, so it has exactly n crossings and the same ones on every
run; it is given to the command as its PD code. Each run is its own process,
and its peak resident memory is the child's ``ru_maxrss``.

    python benchmarks/bench_verify.py [--sizes 50,80] [--seeds 1,2,3] [--readme]
"""

from __future__ import annotations

import argparse
import json
import os
import random
import sys
import tempfile
import time
from pathlib import Path

from readme import rewrite


def diagram(n: int, seed: int) -> list[list[int]]:
    import spherogram

    random.seed(seed)
    link = spherogram.random_link(
        n,
        num_components=1,
        alternating=False,
        initial_map_gives_link=True,
        simplify=None,
        prime_decomposition=False,
    )
    return [list(x) for x in link.PD_code()]


def run(pd: list[list[int]], out: Path) -> tuple[float, float, dict[str, object]]:
    """Wall seconds, peak MB and plan.json of one ``knotloom plan``."""
    start = time.perf_counter()
    pid = os.fork()
    if pid == 0:  # the child becomes the command, so its rusage is the command's alone
        os.dup2(os.open(os.devnull, os.O_WRONLY), 1)
        os.execv(
            sys.executable,
            [sys.executable, "-m", "knotloom", "plan", f"pd:{pd}", "--out", str(out)],
        )
    _, status, usage = os.wait4(pid, 0)
    wall = time.perf_counter() - start
    if os.waitstatus_to_exitcode(status) not in (0, 1):
        raise SystemExit(f"knotloom plan failed on a {len(pd)}-crossing diagram")
    return wall, usage.ru_maxrss / 1024, json.loads((out / "plan.json").read_text())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="50,80")
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--readme", action="store_true", help="rewrite the README's block")
    args = parser.parse_args()
    lines = [
        "| crossings | seed | wall | peak memory | verified | m_plan | re-grasps | how |",
        "|---|---|---|---|---|---|---|---|",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        for n in (int(v) for v in args.sizes.split(",")):
            for seed in (int(v) for v in args.seeds.split(",")):
                out = Path(tmp) / f"{n}-{seed}"
                wall, mb, plan = run(diagram(n, seed), out)
                v = plan["verification"]
                how = "HFK skipped, signed code" if "skipped" in v["invariant"] else "HFK"
                verified = "yes" if v["knot_match"] and v["gauss_match"] else "no"
                lines.append(
                    f"| {n} | {seed} | {wall:.1f} s | {mb:.0f} MB | {verified} ({v['chirality']}) "
                    f"| {plan['weave']['regrasps']} | {plan['regrasp_counts']['plan']} | {how} |"
                )
                print(lines[-1], flush=True)
    text = "\n".join(lines)
    print(text)
    if args.readme:
        rewrite("big-diagrams", text, "bench_verify.py")


if __name__ == "__main__":
    main()
