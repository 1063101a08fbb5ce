"""Simulated seconds per wall second: the double coin tied and untangled in MuJoCo.

For each run: the whole ``simulate`` call (stepping, the per-step rope-rope
contact scan, the geometric overlap check every ten steps) and, on the same
model from the same start, bare ``mj_step`` with nothing else, so the cost of
the checks shows. Frames are not rendered.

    python benchmarks/bench_sim.py [--knot double-coin] [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco

from knotloom import plan, read_knot, untangle
from knotloom.sim.run import load, simulate
from knotloom.sim.scene import scene


def bare_steps(run: object, seconds: float) -> float:
    """Simulated seconds per wall second of bare mj_step from the start keyframe."""
    m, d, _ = load(run)  # type: ignore[arg-type]
    steps = round(seconds / m.opt.timestep)
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(m, d)
    return steps * m.opt.timestep / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--knot", default="double-coin")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    p = plan(read_knot(args.knot))
    plan_json = p.to_json()
    undo_json = untangle(p.fixtures.array).to_json()
    print(
        f"{args.knot}: mujoco {mujoco.__version__}, {platform.machine()}, "
        f"{os.cpu_count()} cores, Python {platform.python_version()}"
    )
    for mode in ("tie", "untangle"):
        run = scene(plan_json, mode, undo_json)
        factors, ok = [], []
        for _ in range(args.repeat):
            r = simulate(run)
            factors.append(r.real_time_factor)
            ok.append(r.success)
        bare = bare_steps(run, run.duration_s)
        print(
            f"  {mode:8} {run.vertices} vertices, {run.duration_s:.2f} s simulated: "
            f"{statistics.median(factors):.2f} sim s per wall s (median of {args.repeat}; "
            f"bare mj_step {bare:.2f}); success {sum(ok)}/{len(ok)}, "
            f"overlap {r.max_overlap_mm:.2f} mm"
        )


if __name__ == "__main__":
    main()
