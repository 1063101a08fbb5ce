"""Remake the README's plan pictures from the plans themselves.

    python docs/make_figures.py

Plans the double coin and 7_1 with ``--pictures all`` into a temporary
directory, as a user would, and copies the pictures the README shows into
``docs/double-coin/``, ``docs/7_1/`` and ``docs/*-layout.svg``.
"""

from __future__ import annotations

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
}  # fmt: skip


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        for knot, files in SHOWN.items():
            out = Path(tmp) / knot
            subprocess.run(
                [sys.executable, "-m", "knotloom", "plan", knot, "--out", str(out),
                 "--pictures", "all"],
                check=True, capture_output=True,
            )  # fmt: skip
            target = DOCS / knot
            target.mkdir(exist_ok=True)
            for old in target.glob("0*.png"):  # panels are SVG now
                old.unlink()
            for name in files:
                source = out / ("steps" if name[0].isdigit() else "") / name
                shutil.copyfile(source, target / name)
            shutil.copyfile(out / "layout.svg", DOCS / f"{knot}-layout.svg")
            print(f"{knot}: {', '.join(files)} and {knot}-layout.svg")


if __name__ == "__main__":
    main()
