"""The README's simulation-batch figures, from the batches' own rows.

``--run`` ties and untangles every table knot up to ``--max-crossings`` (8 by
default) with each holder (the mocap hands, the SCARA, the panda-pair),
through ``knotloom census --simulate --robot R``, and keeps each batch's rows
in ``benchmarks/results/sim-R.csv``. Without ``--run`` it only reads those
files. Either way it prints the tables and rewrites the README between
``<!-- figures: sim-batch -->`` and ``<!-- /figures -->`` (with
:mod:`readme`), so the figures there are the rows' and cannot go stale; the
same for ``sim-at-pass``: over the mocap batch's weft crossings, the
simulated separation when the tip went through each (``tie_at_pass``) as a
share of the planned one, and the same over ``sim-none-hold-downs.csv``, the
mocap batch of plans with hold-downs (``--run --hold-downs``; with
``--robot R`` a holder's, into ``sim-R-hold-downs.csv``).

    PYTHONPATH=src python benchmarks/sim_batch_figures.py [--run [--hold-downs]] [--jobs 2]
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from readme import rewrite

RESULTS = Path(__file__).resolve().parent / "results"
SHORT = {"none": "mocap hands", "scara": "scara", "panda-pair": "panda-pair"}
HOLDERS = SHORT | {"none": "mocap hands (`--robot none`)"}
NAMED = HOLDERS | {
    "none-hold-downs": "mocap hands, plans with hold-downs (`plan --hold-downs`)",
    "panda-pair-hold-downs": "panda-pair, plans with hold-downs",
}
FOUR = {"3_1": "3_1", "4_1": "4_1", "7_1": "7_1", "8_18": "double coin"}
HELD = "-hold-downs"  # the rows of plans with hold-downs (``plan --hold-downs``)


def run(robot: str, max_crossings: int, jobs: int, hold_downs: bool = False) -> None:
    out = RESULTS / f"sim-{robot}{HELD if hold_downs else ''}.csv"
    cmd = [sys.executable, "-m", "knotloom", "census", "--simulate", "--robot", robot]
    cmd += ["--max-crossings", str(max_crossings), "--jobs", str(jobs), "--out", str(out)]
    cmd += ["--hold-downs"] if hold_downs else []
    print("+", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True, env=os.environ | {"MUJOCO_GL": "egl"})


def run_knots(
    robot: str, names: list[str], keep_others: bool = False, hold_downs: bool = False
) -> None:
    """Only these knots (a batch too long for the time at hand), in this
    process; with ``keep_others`` their rows replace theirs in the batch's
    file and every other row stays (only for a change that leaves the other
    knots' plans and bases as they were: check that first). ``hold_downs``
    plans them as ``plan --hold-downs`` and keeps the rows in
    ``sim-R-hold-downs.csv``."""
    import dataclasses

    from knotloom import census
    from knotloom.files import write_rows
    from knotloom.knots import table

    os.environ.setdefault("MUJOCO_GL", "egl")
    print(f"+ census.sim_rows({names}, robot={robot!r})", flush=True)
    got = census.sim_rows([table.knot(n) for n in names], robot=robot, hold_downs=hold_downs)
    out = RESULTS / f"sim-{robot}{HELD if hold_downs else ''}.csv"
    if not keep_others:
        write_rows(out, census.SIM_COLUMNS, [dataclasses.astuple(r) for r in got])
        return
    new = {r.name: {k: str(v) for k, v in dataclasses.asdict(r).items()} for r in got}
    old = rows(out.stem.removeprefix("sim-"))  # the batch's own columns, the census's too
    kept = [r | new.get(r["name"], {}) for r in old]
    write_rows(out, list(old[0]), [list(r.values()) for r in kept])


def rows(robot: str) -> list[dict[str, str]]:
    with open(RESULTS / f"sim-{robot}.csv", newline="") as f:
        return list(csv.DictReader(f))


def tables(batches: dict[str, list[dict[str, str]]]) -> str:
    lines = ["| who holds the string | tied | untangled |", "| --- | --- | --- |"]
    for robot, got in batches.items():
        tied = sum(r["tie_success"] == "True" for r in got)
        untangled = sum(r["untangle_success"] == "True" for r in got)
        n = len(got)
        scope = _scope([r["name"] for r in got], len(batches.get("none", got)))
        lines.append(f"| {NAMED[robot]}{scope} | {tied} of {n} | {untangled} of {n} |")
    failed = [
        f"| {robot.replace(HELD, ', plans with hold-downs')} | {r['name']} | {run} | "
        + f"{r[f'{run}_grasps']} | "
        + r[f"{run}_failure"].replace("|", "/")
        + " |"
        for robot, got in batches.items()
        for r in got
        for run in ("tie", "untangle")
        if r[f"{run}_success"] != "True"
    ]
    if failed:
        lines += ["", "Each failure as its run reported it:", ""]
        lines += ["| holder | knot | run | grasps executed / planned | what failed |"]
        lines += ["| --- | --- | --- | --- | --- |", *failed]
    return "\n".join(lines) + "\n"


def _scope(names: list[str], whole: int) -> str:
    """What part of the batch these rows are, when not all of it."""
    if len(names) >= whole:
        return ""
    if set(names) <= set(FOUR):
        return " (only the four knots above)"
    most = max(int(n.split("_")[0]) for n in names)
    return f" (only the {len(names)} knots up to {most} crossings)"


def four(batches: dict[str, list[dict[str, str]]]) -> str:
    """The issue's four knots: each run's verdict, with its grasps for the arms."""
    shown = {robot: "mocap" if robot == "none" else robot for robot in batches}
    head = " | ".join(f"{who} tie / untangle" for who in shown.values())
    lines = [f"| knot | {head} |", "|" + " --- |" * (len(batches) + 1)]
    for name, label in FOUR.items():
        cells = []
        for robot, got in batches.items():
            row = next((r for r in got if r["name"] == name), None)
            if row is None:
                cells.append("not run")
                continue
            runs = []
            for run in ("tie", "untangle"):
                verdict = "yes" if row[f"{run}_success"] == "True" else "no"
                grasps = row[f"{run}_grasps"] if robot != "none" else ""
                runs.append(f"{verdict}, {grasps.replace('/', ' of ')}" if grasps else verdict)
            cells.append(" / ".join(runs))
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def at_pass(batches: dict[str, list[dict[str, str]]]) -> str:
    """The shed as the tip went through it: over every weft crossing of each
    batch (named by its key: the holder and its plans), the simulated
    separation at the pass over the planned one, its distribution where the
    weft goes under a held strand and where it goes over a laid one; then, for
    each batch, the ten lowest below 50 % of it and how many more are below
    50 % and 80 %, and the crossings never passed."""
    lines = [
        "| holder, plans | the weft goes | crossings passed | knots | min | lower quartile "
        "| median | upper quartile | max | at least 80 % |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    tails: list[str] = []
    for plans, got in batches.items():
        shares, missed = _shares(got)
        for side, what in (("under", "under a held strand"), ("over", "over a laid strand")):
            values = sorted(v for v, _, _ in shares[side])
            if not values:
                continue
            knots = len({name for _, name, _ in shares[side]})
            lines.append(
                f"| {plans} | {what} | {len(values)} | {knots} | "
                + " | ".join(
                    f"{100 * q:.0f} %" for q in np.quantile(values, (0, 0.25, 0.5, 0.75, 1))
                )
                + f" | {sum(v >= 0.8 for v in values)} of {len(values)} |"
            )
        low = sorted((v, name, label, side) for side in shares for v, name, label in shares[side])
        half = [
            f"{name} {label} ({side}): {100 * v:.0f} %" for v, name, label, side in low if v < 0.5
        ]
        between = sum(0.5 <= v < 0.8 for v, *_ in low)
        who = plans
        if half:
            more = f"; {len(half) - 10} more below 50 %" if len(half) > 10 else ""
            tails.append(
                f"Lowest, {who}: " + "; ".join(half[:10]) + f"{more}; {between} more below 80 %."
            )
        else:
            under = [
                f"{name} {label} ({side}): {100 * v:.0f} %"
                for v, name, label, side in low
                if v < 0.8
            ]
            tails.append(f"Lowest, {who}: none below 50 %; below 80 %: " + "; ".join(under) + ".")
        if missed:
            tails.append(
                f"Never seen passed, {who} (the tie stopped first, or the tip went by unseen): "
                + "; ".join(missed)
                + "."
            )
    if len(lines) == 2:
        return "no `tie_at_pass` in the rows: run the batch with `--run`\n"
    return "\n".join([*lines, "", *"\n\n".join(tails).split("\n")]) + "\n"


def _shares(got: list[dict[str, str]]) -> tuple[dict[str, list[tuple[float, str, str]]], list[str]]:
    """Each weft crossing's simulated share of its planned gap as the tip passed,
    by the side the weft goes, and the crossings the tip never passed."""
    shares: dict[str, list[tuple[float, str, str]]] = {"under": [], "over": []}
    missed: list[str] = []
    for r in got:
        for cell in r.get("tie_at_pass", "").split():
            label, value = cell.split("=")
            at, planned, side = value.split("/")
            if at == "-":
                missed.append(f"{r['name']} crossing {label}")
            else:
                shares[side].append((float(at) / float(planned), r["name"], label))
    return shares, missed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", action="store_true", help="run the batches first (hours)")
    parser.add_argument("--robot", action="append", choices=list(HOLDERS), help="only these")
    parser.add_argument("--max-crossings", type=int, default=8)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--knots", help="with --run: only these knots, comma-separated")
    parser.add_argument(
        "--keep-others", action="store_true", help="with --knots: replace only their rows"
    )
    parser.add_argument(
        "--hold-downs", action="store_true", help="with --run: plan with hold-downs"
    )
    args = parser.parse_args()
    if args.run:
        RESULTS.mkdir(exist_ok=True)
        for robot in args.robot or (["none"] if args.hold_downs else HOLDERS):
            if args.knots:
                run_knots(robot, args.knots.split(","), args.keep_others, args.hold_downs)
            else:
                run(robot, args.max_crossings, args.jobs, args.hold_downs)
    batches = {robot: rows(robot) for robot in HOLDERS if (RESULTS / f"sim-{robot}.csv").exists()}
    if not batches:
        sys.exit("no batch rows in benchmarks/results: run with --run first")
    held = {
        f"{robot}{HELD}": rows(f"{robot}{HELD}")
        for robot in HOLDERS
        if (RESULTS / f"sim-{robot}{HELD}.csv").exists()
    }
    texts = [("sim-four", four(batches)), ("sim-batch", tables(batches | held))]
    shed = {
        f"{SHORT[robot]}, {plans}": got
        for robot in ("none", "panda-pair")
        for plans, got in (
            ("default plans", batches.get(robot)),
            ("plans with hold-downs", held.get(f"{robot}{HELD}")),
        )
        if got
    }
    if shed:
        texts.append(("sim-at-pass", at_pass(shed)))
    for name, text in texts:
        print(text)
        rewrite(name, text, "sim_batch_figures.py")


if __name__ == "__main__":
    main()
