"""Remake the README's pictures of simulated runs: the mocap hands tie and
untangle the double coin; the panda-pair ties it, seen close from the
pusher's side, and untangles 7_5. Frames at the moments that matter are put
side by side with what happens in each.

    PYTHONPATH=src python docs/arm_frames.py

Writes ``docs/sim/double-coin-tie.png``, ``docs/sim/double-coin-untangle.png``,
``docs/sim/double-coin-panda-pair-bodkin.png``,
``docs/sim/7_5-panda-pair-untangle.png`` (a minute or two each) and the
pair's reach map, ``docs/double-coin/reach-panda-pair.png``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from knotloom import plan, read_knot, untangle
from knotloom.sim.arms import arm_scene
from knotloom.sim.drive import simulate_arms
from knotloom.sim.run import simulate
from knotloom.sim.scene import scene

DOCS = Path(__file__).resolve().parent
VIEW = (0.55, 200.0, -35.0)  # from behind the run-up, above it
UNTANGLE_VIEW = (0.6, 20.0, -20.0)  # across the pull, low: the cord lifted over the strands
SIZE = (640, 480)


def main() -> None:
    p = plan(read_knot("double-coin"))
    plan_json = p.to_json()
    _mocap(plan_json, untangle(p.fixtures.array, diameter=p.layout.diameter).to_json())
    frames, result = _run(plan_json, None, VIEW)
    print("tie:", "success" if result.success else result.failure)
    _sheet(frames, _moments(result.events, frames[-1][0]), "double-coin-panda-pair-bodkin.png")
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "plan.json").write_text(json.dumps(plan_json))
        cmd = [sys.executable, "-m", "knotloom", "trajectory", tmp, "--robot", "panda-pair"]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        reach = DOCS / "double-coin" / "reach-panda-pair.png"
        reach.write_bytes((Path(tmp) / "reach.png").read_bytes())
        print("wrote", reach)
    p = plan(read_knot("7_5"))
    undo = untangle(p.fixtures.array, diameter=p.layout.diameter).to_json()
    frames, result = _run(p.to_json(), undo, UNTANGLE_VIEW)
    print("untangle:", "success" if result.success else result.failure)
    _sheet(frames, _pull_moments(result.events, frames[-1][0]), "7_5-panda-pair-untangle.png")


def _mocap(plan_json: dict[str, Any], undo: dict[str, Any]) -> None:
    """The mocap hands' tie and untangling, each at the ends of its moves."""
    said = {
        "tie": {
            "settle": "the warp on its fixtures, the weft part clear",
            "thread": "the tip threaded under the line's first crossing",
            "weave": "the straight weft pass",
        },
        "untangle": {
            "settle": "the fixtures taken away: a loose knot",
            "push": "pins in the cells, the rod's vectors",
            "pull": "the pull along the rod's direction",
        },
    }
    for mode, given in (("tie", None), ("untangle", undo)):
        s = scene(plan_json, mode, given)
        frames: list[tuple[float, np.ndarray]] = []
        keep = frames.append
        result = simulate(
            s, on_frame=lambda t, img, keep=keep: keep((t, img.copy())), fps=4.0, frame_size=SIZE
        )
        print(mode + ":", "success" if result.success else result.failure)
        ends = np.cumsum([m.duration_s for m in s.moves])
        moments = [  # a pass or a pull halfway, anything else as it ends
            (float(t - m.duration_s / 2 if m.kind in ("weave", "pull") else t), said[mode][m.kind])
            for t, m in zip(ends, s.moves, strict=True)
            if m.kind in said[mode]
        ]
        verdict = "the verdict: " + (result.final_knot.split(" or ")[0] + " verified"
                                     if result.success else "failed")  # fmt: skip
        _sheet(frames, [*moments[:3], (frames[-1][0], verdict)], f"double-coin-{mode}.png")


def _run(
    plan_json: dict[str, Any], undo: dict[str, Any] | None, view: tuple[float, float, float]
) -> tuple[list[tuple[float, np.ndarray]], Any]:
    frames: list[tuple[float, np.ndarray]] = []
    result = simulate_arms(
        arm_scene(plan_json, "panda-pair", undo=undo),
        on_frame=lambda t, img: frames.append((t, img.copy())),
        fps=4.0,
        frame_size=SIZE,
        view=view,
    )
    return frames, result


def _sheet(
    frames: list[tuple[float, np.ndarray]], moments: list[tuple[float, str]], name: str
) -> None:
    """The frames nearest the ``moments``, side by side, each under its words."""
    chosen = [min(frames, key=lambda f, t=t: abs(f[0] - t)) for t, _ in moments]
    sheet = Image.new("RGB", (SIZE[0] * len(chosen), SIZE[1] + 40), "white")
    draw = ImageDraw.Draw(sheet)
    font = ImageFont.load_default(size=17)
    for k, ((t, img), (_, words)) in enumerate(zip(chosen, moments, strict=True)):
        sheet.paste(Image.fromarray(img), (k * SIZE[0], 40))
        draw.text((k * SIZE[0] + 10, 10), f"t = {t:.1f} s: {words}", fill="black", font=font)
    out = DOCS / "sim" / name
    sheet.save(out)
    print("wrote", out)


def _when(events: tuple[str, ...] | list[str], words: str) -> float:
    """The time the first event saying ``words`` gives."""
    return next(float(e.split("t = ")[1].split(" s")[0]) for e in events if words in e)


def _pull_moments(events: tuple[str, ...] | list[str], end: float) -> list[tuple[float, str]]:
    """The rod in its last cell, the cord lifted at the grasp, the pull, the end."""
    rod, grasp = _when(events, "stands in its last cell"), _when(events, "fingers closed")
    return [
        (rod - 0.5, "the left arm pushes the rod into the cells"),
        (grasp + 1.0, "the right arm lifts the cord it grasped"),
        (grasp + 6.0, "and pulls, its fingers over the strands"),
        (end, "both home, the rod out: the verdict"),
    ]


def _moments(events: tuple[str, ...] | list[str], end: float) -> list[tuple[float, str]]:
    """During the push, when the cord's end is taken (from the run's events),
    and at the end: the string let go, the bodkin drawn out, the arms home."""
    taken = _when(events, "fingers closed")
    return [
        (2.0, "the left arm pushes the bodkin under the held strands"),
        (taken, "the right arm takes the cord's end beyond the last crossing"),
        (end, "let go, the bodkin drawn out: the verdict"),
    ]


if __name__ == "__main__":
    main()
