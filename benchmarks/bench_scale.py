"""Cost that grows with the input: WEAVE of one 10^6-crossing code, ``weave --end
best`` of 10^4 crossings, verification of a measured curve of 10^5 points.

Each figure is the median wall time of ``--repeat`` runs, with the machine's
load average when the run started (other work on a shared machine slows it):

- WEAVE of T(2, 10^6 + 1)'s Gauss code, a Code built from its entries (the
  library call; reading the 14 MB text is the reader's business), then the
  same code read from its text with ``read_knot`` too;
- the planarity test that refuses a virtual code (:func:`knotloom.knots.planar.planar`);
- ``knotloom weave @FILE`` of the 10^6-crossing code (a code that long does
  not fit one command-line argument), whose every cut is over the budget;
- ``knotloom weave CODE`` and ``knotloom weave CODE --end best`` as commands,
  for T(2, 10^4 + 1): the largest that fits one command-line argument;
- ``verify_curve`` and the ``knotloom verify`` command of a smooth trefoil
  sampled at 10^5 points, and of the same with 0.02 mm of noise (read at the
  string's 4 mm diameter).

    python benchmarks/bench_scale.py [--crossings 1000001] [--best 10001] [--repeat 3]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np


def torus_text(k: int) -> str:
    """The Gauss code of T(2, k), k odd: 1+ 2- 3+ ... then each with the other sign."""
    return " ".join(f"{i}{'+' if (i + r) % 2 else '-'}" for r in range(2) for i in range(1, k + 1))


def trefoil(n: int, noise: float = 0.0) -> np.ndarray:
    """KnotInfo's 3_1 sampled at n points and cut open on its outside (mm)."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    closed = np.c_[np.sin(t) + 2 * np.sin(2 * t), np.cos(t) - 2 * np.cos(2 * t), np.sin(3 * t)]
    closed *= 30.0
    i = int(np.argmax(np.hypot(*(closed[:, :2] - closed[:, :2].mean(axis=0)).T)))
    curve = np.roll(closed, -i - 2, axis=0)[: n - 3]
    return curve + np.random.default_rng(0).normal(0, noise, curve.shape) if noise else curve


def timed(run: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def command(*argv: str) -> Callable[[], object]:
    def run() -> object:
        done = subprocess.run(
            [sys.executable, "-m", "knotloom", *argv], check=False, capture_output=True
        )
        if done.returncode not in (0, 1):  # 1: the knot is not the one named
            raise SystemExit(f"knotloom {argv[0]} failed: {done.stderr.decode()[-300:]}")
        return done

    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--crossings", type=int, default=1_000_001)
    parser.add_argument("--best", type=int, default=10_001)
    parser.add_argument("--points", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--readme", action="store_true", help="rewrite the README's block")
    args = parser.parse_args()
    lines: list[str] = []

    from knotloom.knots import Code, best_weave, read_knot, weave
    from knotloom.knots.planar import planar
    from knotloom.knots.table import lookup
    from knotloom.verify import verify_curve

    def row(what: str, seconds: float) -> None:
        lines.append(f"| {what} | {seconds:.2f} s | {os.getloadavg()[0]:.1f} |")
        print(lines[-1], flush=True)

    lines.append(f"| what | median of {args.repeat} | load average (1 min) |\n|---|---|---|")
    print(lines[-1])
    k = args.crossings
    code = Code.from_entries([(i, (i + r) % 2 == 1) for r in range(2) for i in range(1, k + 1)])
    row(f"WEAVE of T(2,{k:,}), one code", timed(lambda: weave(code), args.repeat))
    row(f"planarity of T(2,{k:,})", timed(lambda: planar(code), args.repeat))
    text = torus_text(k)
    row(
        f"read_knot + WEAVE of T(2,{k:,}) from its text",
        timed(lambda: weave(read_knot(text)), 1),
    )
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "code.txt"
        path.write_text(text)
        row(f"knotloom weave @FILE, T(2,{k:,})", timed(command("weave", f"@{path}"), 1))
    small = read_knot(torus_text(args.best))
    row(f"best_weave of T(2,{args.best:,}), library", timed(lambda: best_weave(small), 1))
    arg = torus_text(args.best)
    row(f"knotloom weave T(2,{args.best:,})", timed(command("weave", arg), args.repeat))
    row(
        f"knotloom weave T(2,{args.best:,}) --end best",
        timed(command("weave", arg, "--end", "best"), args.repeat),
    )

    import ast

    pd = [tuple(x) for x in ast.literal_eval(lookup("3_1").pd)]
    n = args.points
    smooth, noisy = trefoil(n), trefoil(n, noise=0.02)
    row(
        f"verify_curve, smooth trefoil of {n:,} points",
        timed(lambda: verify_curve(smooth, pd), args.repeat),
    )
    row(
        "verify_curve, the same with 0.02 mm noise, read as given",
        timed(lambda: verify_curve(noisy, pd), 1),
    )
    row(
        "verify_curve, noisy, read at the 4 mm diameter",
        timed(lambda: verify_curve(noisy, pd, diameter=4.0), args.repeat),
    )
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "noisy.json"
        path.write_text(json.dumps(noisy.tolist()))
        row(
            f"knotloom verify, noisy trefoil of {n:,} points",
            timed(command("verify", str(path), "--knot", "3_1"), args.repeat),
        )
        row(
            f"knotloom untangle --from, noisy trefoil of {n:,} points",
            timed(
                command("untangle", "--from", str(path), "--out", str(Path(tmp) / "u"), "--force"),
                args.repeat,
            ),
        )
    if args.readme:
        from readme import rewrite

        rewrite("scale", "\n".join(lines), "bench_scale.py")


if __name__ == "__main__":
    main()
