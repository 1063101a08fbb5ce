"""Closed-loop untangling: observe the string, plan one pull, pull, observe again.

A plan of several pulls made from the knot as it was (``untangle.json``)
plans each later pull on the string as if the earlier tails had vanished;
they have not, they lie where the pull left them. Here each pull is planned
(:func:`knotloom.planning.untangle.untangle`, its first pull only) from the
string as it lies after the pull before: the simulated centreline, with
Gaussian noise added as a camera would see it. The loop stops when the
simulated string, judged by the simulation's own check, is the unknot, when
the observed string shows no crossing to pull out, or after ``max_pulls``.

>>> from knotloom.knots.notation import read_knot
>>> from knotloom.planning.pipeline import plan
>>> r = untangle_closed_loop(plan(read_knot("3_1")).to_json())
>>> r.success, len(r.pulls), r.pulls[0].planned_from
(True, 1, '3_1')
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from knotloom.errors import KnotInputError
from knotloom.planning.untangle import untangle
from knotloom.sim.run import Simulation, simulate
from knotloom.sim.scene import scene

Run = Callable[[Mapping[str, Any], Mapping[str, Any]], Simulation]
"""Simulates one untangling (``plan.json``, ``untangle.json``) and judges it."""


def mocap(plan_json: Mapping[str, Any], undo_json: Mapping[str, Any]) -> Simulation:
    """The untangling run with the mocap hands."""
    return simulate(scene(plan_json, "untangle", undo_json))


__all__ = ["NOISE_MM", "ClosedLoop", "LoopPull", "Run", "mocap", "untangle_closed_loop"]

NOISE_MM = 0.5
"""The camera's error on each observed point (standard deviation, each axis)."""


@dataclass(frozen=True)
class LoopPull:
    """One turn of the loop: the knot the observation showed, and the run of
    the one pull planned from it."""

    planned_from: str
    run: Simulation


@dataclass(frozen=True)
class ClosedLoop:
    """Every pull of the loop, what the loop saw and did (``notes``), and the last
    run's outcome, with the notes before its own events."""

    pulls: tuple[LoopPull, ...]
    result: Simulation
    notes: tuple[str, ...]

    @property
    def success(self) -> bool:
        return self.result.success


def untangle_closed_loop(
    plan_json: Mapping[str, Any],
    *,
    noise_mm: float = NOISE_MM,
    seed: int = 0,
    max_pulls: int = 8,
    run: Run = mocap,
) -> ClosedLoop:
    """Untangle ``plan_json``'s configuration in simulation, one observed pull at
    a time (``run`` simulates each pull: the mocap hands by default)."""
    rng = np.random.default_rng(seed)
    string = plan_json["string"]
    state = np.asarray(string["points"], dtype=float)
    pulls: list[LoopPull] = []
    events: list[str] = []
    wall = time.perf_counter()
    last: Simulation | None = None
    for n in range(1, max_pulls + 1):
        seen = state + rng.normal(0.0, noise_mm, state.shape)
        undo = untangle(seen, diameter=float(string["diameter"]), max_pulls=1)
        if not undo.pulls:
            events.append(f"observation {n} shows {undo.start_knot}: no crossing to pull out")
            break
        now = {**plan_json, "string": {**string, "points": state.tolist()}}
        last = run(now, undo.to_json())
        pulls.append(LoopPull(undo.start_knot, last))
        gone = len(undo.pulls[0].crossings)
        events.append(
            f"pull {n}: planned from an observation of {undo.start_knot} (noise {noise_mm:g} mm), "
            f"to take out {gone} crossing{'s' if gone != 1 else ''}; the string is then "
            f"{last.final_knot}"
        )
        state = np.asarray(last.final_points)
        left = (last.failure or "").startswith("the string ended as")
        if last.success or last.interrupted or not left:
            break  # untied, or a failure no further pull mends (the rope through itself)
    if last is None:
        raise KnotInputError("the string as observed shows no crossing: nothing to untangle")
    result = dataclasses.replace(
        last,
        events=tuple(events) + last.events,
        sim_time_s=sum(p.run.sim_time_s for p in pulls),
        wall_time_s=time.perf_counter() - wall,
        regrasps_planned=len(pulls),
        regrasps_executed=sum(p.run.regrasps_executed for p in pulls),
    )
    return ClosedLoop(tuple(pulls), result, tuple(events))
