"""IK time per waypoint and trajectory time per plan, for the SCARA and the Panda
on the double coin, the panda-pair's trajectory with its hand-over and how close
its arms come, the reach map's time for each, and, in the same run, the
simulated seconds per wall second of tying and untangling the double coin with
the arms against the mocap hands (with the IK's time per solve in the run).

    PYTHONPATH=src python benchmarks/bench_robots.py [--no-sim] [--readme]

``--readme`` also puts the figures in the README's ``robots-trajectory`` and
``robots-sim`` blocks.
"""

from __future__ import annotations

import os
import platform
import sys
import time
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

from knotloom import plan, read_knot, untangle
from knotloom.pictures.reach import reach_map
from knotloom.robots import robot
from knotloom.robots.clearance import NEAR_MM, arm_gap
from knotloom.robots.ik import Solver
from knotloom.robots.placement import place
from knotloom.robots.trajectory import trajectory
from knotloom.robots.workcell import workcell
from readme import rewrite


def main() -> None:
    plan_json = plan(read_knot("double-coin")).to_json()
    points = np.array([w for ph in plan_json["phases"] for w in ph["waypoints"]], dtype=float)
    print(f"double coin: {len(plan_json['phases'])} phases, {len(points)} plan waypoints")
    table = [
        "| double coin | IK per plan waypoint | IK per dense target | trajectory | least margin |",
        "| --- | --- | --- | --- | --- |",
    ]
    for name in ("scara", "panda"):
        r = robot(name)
        start = time.perf_counter()
        bases, _ = place(plan_json, r)
        placing = time.perf_counter() - start
        cell = workcell(plan_json, r, bases)
        q0 = np.zeros(cell.model.nq)
        q0[cell.qpos_index(0)] = r.home
        solver = Solver(cell, 0)
        sol = solver.solve(points, q0)
        runs = [trajectory(plan_json, r, bases) for _ in range(3)]
        best = min(runs, key=lambda t: t.seconds)
        print(
            f"{name:6s} base {bases[0].text()}: placement {placing * 1e3:.0f} ms; IK "
            f"{sol.seconds / len(points) * 1e3:.2f} ms per plan waypoint (worst "
            f"{sol.error_mm.max():.3f} mm), {best.ik_seconds / best.ik_points * 1e3:.2f} ms per "
            f"dense target; trajectory {best.seconds * 1e3:.0f} ms per plan "
            f"({best.ik_points} targets, {best.samples} samples, {best.duration_s:.1f} s); "
            f"least margins {np.round(best.margins(), 1).tolist()}; "
            f"reach map {reach_map(plan_json, best).seconds * 1e3:.0f} ms"
        )
        table.append(
            f"| {name} | {sol.seconds / len(points) * 1e3:.2f} ms | "
            f"{best.ik_seconds / best.ik_points * 1e3:.2f} ms | {best.seconds * 1e3:.0f} ms | "
            f"{least(best)} |"
        )
    r = robot("panda-pair")
    bases, _ = place(plan_json, r)
    runs = [trajectory(plan_json, r, bases) for _ in range(3)]
    best = min(runs, key=lambda t: t.seconds)
    q = np.vstack([p.positions for p in best.phases])
    gap = arm_gap(workcell(plan_json, r, bases), q)
    apart = (
        f"arms {gap.mm:.1f} mm apart ({gap.geoms[0]}, {gap.geoms[1]})"
        if np.isfinite(gap.mm)
        else f"arms never within {NEAR_MM:.0f} mm"
    )
    print(
        f"panda-pair bases {', '.join(b.text() for b in bases)}: trajectory "
        f"{best.seconds * 1e3:.0f} ms ({best.ik_points} targets, worst {best.error_mm:.3f} mm); "
        f"least margin {best.margins().min():.1f} deg; {apart}; "
        f"reach map {reach_map(plan_json, best).seconds * 1e3:.0f} ms"
    )
    table.append(
        f"| panda-pair | | {best.ik_seconds / best.ik_points * 1e3:.2f} ms | "
        f"{best.seconds * 1e3:.0f} ms | {least(best)}; {apart.split(' (')[0]} |"
    )
    if "--readme" in sys.argv:
        rewrite("robots-trajectory", "\n".join(table), "bench_robots.py")
    if "--no-sim" not in sys.argv:
        undo_json = untangle(plan(read_knot("double-coin")).fixtures.array).to_json()
        sim = simulations(plan_json, undo_json)
        if "--readme" in sys.argv:
            rewrite("robots-sim", sim, "bench_robots.py")


def least(t: Any) -> str:
    """The trajectory's least joint margin, with its joint and unit."""
    m = t.to_json()["min_margin"]
    return f"{m['value']:.1f} {m['unit']} ({m['joint']})"


def simulations(plan_json: dict, undo_json: dict) -> str:  # type: ignore[type-arg]
    """Tie and untangle with each robot, in one process on one machine."""
    from knotloom.sim import scene, simulate
    from knotloom.sim.arms import arm_scene
    from knotloom.sim.drive import simulate_arms

    print(f"simulation ({platform.machine()}, {os.cpu_count()} cores): double coin")
    table = [
        "| double coin | tie | untangle | simulated s per wall s | IK per solve |",
        "| --- | --- | --- | --- | --- |",
    ]
    for name in ("none", "scara", "panda-pair"):
        cells = []
        for mode in ("tie", "untangle"):
            undo = undo_json if mode == "untangle" else None
            if name == "none":
                result = simulate(scene(plan_json, mode, undo))
                ik = ""
            else:
                result = simulate_arms(arm_scene(plan_json, name, None, undo))
                ik = next((e for e in result.events if e.startswith("IK:")), "")
            print(
                f"  {name:10s} {mode:8s} {'ok' if result.success else 'FAILED'}: "
                f"{result.sim_time_s:.1f} s simulated in {result.wall_time_s:.1f} s wall, "
                f"{result.real_time_factor:.2f} sim s per wall s" + (f"; {ik}" if ik else "")
            )
            cells.append((result, ik.split(", ")[-1].removesuffix(" each") if ik else ""))
        (tie, tie_ik), (undo, undo_ik) = cells
        table.append(
            f"| {'mocap hands' if name == 'none' else name} "
            + "".join(
                f"| {'ok' if r.success else 'FAILED'}, {r.sim_time_s:.1f} s simulated "
                for r in (tie, undo)
            )
            + f"| {tie.real_time_factor:.2f} / {undo.real_time_factor:.2f} "
            + (f"| {tie_ik} / {undo_ik} |" if tie_ik else "| |")
        )
    return "\n".join(table)


if __name__ == "__main__":
    main()
