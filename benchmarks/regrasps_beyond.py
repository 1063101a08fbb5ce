"""Re-grasps beyond the table: WEAVE's best m against what a plan realises.

Issue 11 asks for the re-grasp counts by crossing number over every input
beyond the table that is tested. For each input this prints WEAVE's best m,
m_plan and the warp strands it raises, as the code allows them
(:func:`knotloom.knots.realisable.realisable`, of the code as the plan
orients it), the plan's own re-grasps
(:func:`knotloom.planning.plan`, its motion plan; verified or not), and the
naive count at the best cut:

- torus knots T(2, k) and T(3, k) (closed braids, through spherogram);
- random diagrams of 20 to 50 crossings, made as ``bench_big_plan.py`` makes
  them (spherogram's ``random_link``, seeded);
- a seeded sample of the 14- and 15-crossing knots (the rows of ``knotloom
  census --max-crossings 15`` cover all of them, WEAVE's counts only).

    python benchmarks/regrasps_beyond.py [--seeds 1,2,3] [--sample 20] [--readme]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from bench_big_plan import knot_diagram


def torus_pd(p: int, q: int) -> list[list[int]]:
    """T(p, q) as the closure of the braid (s1 ... s_{p-1})^q."""
    import spherogram

    word = list(range(1, p)) * q
    return [list(x) for x in spherogram.ClosedBraid(word).PD_code()]


def inputs(seeds: list[int], sample: int) -> list[tuple[str, str, object]]:
    """(group, name, knot): a PD code as text or a table name."""
    from knotloom.census import sample as table_sample

    found: list[tuple[str, str, object]] = []
    for p, qs in ((2, (15, 21, 31, 41, 51)), (3, (7, 10, 14, 17))):
        for q in qs:
            found.append((f"T({p}, k)", f"T({p},{q})", f"pd: {torus_pd(p, q)}"))
    for n in (20, 30, 40, 50):
        for seed in seeds:
            found.append((f"random {n}", f"random {n}/{seed}", f"pd: {knot_diagram(n, seed)}"))
    for k in (14, 15):
        for knot in table_sample(k, k, size=sample, seed=k):
            found.append((f"{k} crossings", knot.name, knot.name))
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--sample", type=int, default=20, help="knots of 14 and of 15 crossings")
    parser.add_argument("--readme", action="store_true", help="rewrite the README's block")
    args = parser.parse_args()

    from knotloom.knots import read_knot
    from knotloom.planning import plan

    load = os.getloadavg()[0]
    start = time.perf_counter()
    groups: dict[str, list[tuple[int, int, int, int, int, int, bool]]] = {}
    for group, name, text in inputs([int(s) for s in args.seeds.split(",")], args.sample):
        code = read_knot(str(text))
        p = plan(code)
        r = p.realisable  # of the code as the plan orients it
        row = (
            code.crossings,
            r.best.regrasps,
            r.plan.regrasps,
            len(r.raised),
            p.motion.regrasps,
            r.best.naive_regrasps,
            p.verification.knot_match and p.verification.gauss_match,
        )
        groups.setdefault(group, []).append(row)
        print(name, *row, flush=True)
    wall = time.perf_counter() - start

    def mean(rows: list[tuple[int, ...]], i: int) -> str:
        return f"{statistics.mean(r[i] for r in rows):.2f}"

    lines = [
        "| inputs | n | crossings | best m | m_plan | raised warp strands "
        "| plan re-grasps | naive | planned at best m | verified |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for group, rows in groups.items():
        span = sorted({r[0] for r in rows})
        crossings = str(span[0]) if len(span) == 1 else f"{span[0]}-{span[-1]}"
        at_best = sum(1 for r in rows if r[4] == r[1])
        lines.append(
            f"| {group} | {len(rows)} | {crossings} | {mean(rows, 1)} | {mean(rows, 2)} "
            f"| {mean(rows, 3)} | {mean(rows, 4)} | {mean(rows, 5)} | {at_best} "
            f"| {sum(1 for r in rows if r[6])} |"
        )
    lines.append(
        f"\nAll {sum(map(len, groups.values()))} inputs planned in {wall:.0f} s "
        f"(load average {load:.1f} when it started)."
    )
    text = "\n".join(lines)
    print(text)
    if args.readme:
        from readme import rewrite

        rewrite("regrasps-beyond", text, "regrasps_beyond.py")


if __name__ == "__main__":
    main()
