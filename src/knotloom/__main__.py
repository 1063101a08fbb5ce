"""``python -m knotloom``: the same command line as ``knotloom``."""

from knotloom.cli import main

__all__: list[str] = []

if __name__ == "__main__":  # not when a tool imports every module
    raise SystemExit(main())
