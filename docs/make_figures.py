"""Remake the README's plan pictures from the plans themselves.

    python docs/make_figures.py [--check]

Plans the double coin (bare and ``--hold-downs``), 7_1, 8_19 and 6_1 as
KnotInfo writes it (``--end right``) with ``--pictures all`` into a temporary
directory, as a user would, and copies the pictures the README shows into
``docs/double-coin/``, ``docs/double-coin-hold-downs/``, ``docs/7_1/``,
``docs/8_19/``, ``docs/6_1-right/`` and ``docs/*-layout.svg``. With
``--check`` it copies nothing and fails if an SVG there differs from what the
plans draw now (the PNGs, matplotlib's, differ from one version to the next).
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

DOCS = Path(__file__).resolve().parent
SHOWN = {
    "double-coin": ["02-warp-1.svg", "03-weft-1.svg", "04-untangle-1-rod.svg",
                    "05-untangle-1-pull.svg", "view3d.png"],
    "7_1": ["03-weft-1.svg", "04-untangle-1-rod.svg", "view3d.png"],
    "8_19": ["03-weft-1.svg"],
    "6_1-right": ["03-weft-1.svg"],
    "double-coin-hold-downs": ["02-warp-1.svg", "view3d.png"],
}  # fmt: skip
PLAN = {  # what to plan, where not the name alone
    "6_1-right": ["6_1", "--end", "right"],
    "double-coin-hold-downs": ["double-coin", "--hold-downs"],
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare, do not copy")
    check = parser.parse_args().check
    stale = []
    with tempfile.TemporaryDirectory() as tmp:
        for knot, files in SHOWN.items():
            out = Path(tmp) / knot
            subprocess.run(
                [sys.executable, "-m", "knotloom", "plan", *PLAN.get(knot, [knot]),
                 "--out", str(out), "--pictures", "all"],
                check=True, capture_output=True,
            )  # fmt: skip
            target = DOCS / knot
            pairs = [(out / ("steps" if n[0].isdigit() else "") / n, target / n) for n in files]
            pairs.append((out / "layout.svg", DOCS / f"{knot}-layout.svg"))
            if check:
                stale += [str(d) for s, d in pairs if d.suffix == ".svg" and
                          (not d.exists() or d.read_bytes() != s.read_bytes())]  # fmt: skip
                continue
            target.mkdir(exist_ok=True)
            for source, destination in pairs:
                shutil.copyfile(source, destination)
            print(f"{knot}: {', '.join(d.name for _, d in pairs)}")
    if stale:
        sys.exit(f"stale, remake them with python docs/make_figures.py: {', '.join(stale)}")


if __name__ == "__main__":
    main()
