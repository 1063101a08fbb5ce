"""Rewrite one block of figures in the README: the text between
``<!-- figures: NAME -->`` and ``<!-- /figures -->``, so that a benchmark's
figures there are the ones it last printed, with the machine they came from."""

from __future__ import annotations

import os
import platform
import re
import sys
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"


def machine() -> str:
    return f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"


def rewrite(name: str, text: str, script: str) -> None:
    """Put ``text`` and the line naming ``script`` and this machine in block ``name``."""
    block = re.compile(rf"(<!-- figures: {re.escape(name)} -->\n).*?(<!-- /figures -->)", re.S)
    readme = README.read_text()
    if not block.search(readme):
        sys.exit(f"README.md has no <!-- figures: {name} --> block")
    body = f"{text.rstrip()}\n\n(rendered by `benchmarks/{script}` on {machine()})\n"
    README.write_text(block.sub(lambda m: m.group(1) + body + m.group(2), readme))
    print(f"rewrote the {name} figures in {README}")
