"""``python -m knotloom``: the same command line as ``knotloom``."""

from knotloom.cli import main

__all__: list[str] = []

raise SystemExit(main())
