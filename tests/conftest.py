"""Shared fixtures: a deterministic sample of the table for the default suite,
and plan directories written by ``knotloom plan``."""

from __future__ import annotations

import os
import random
from collections.abc import Callable
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before any test module imports mujoco

import pytest

from knotloom.knots import table


def table_sample(size: int, seed: int = 2026) -> list[table.TableKnot]:
    """Every knot up to 9 crossings plus a seeded random sample of the rest."""
    knots = table.knots()
    small = [k for k in knots if k.crossings <= 9]
    rest = [k for k in knots if k.crossings > 9]
    return small + random.Random(seed).sample(rest, size)


@pytest.fixture(scope="session")
def sample() -> list[table.TableKnot]:
    return table_sample(250)


@pytest.fixture(scope="session")
def plan_dir(tmp_path_factory: pytest.TempPathFactory) -> Callable[..., Path]:
    """``plan_dir(knot, *args)``: a fresh directory written by ``knotloom plan
    knot *args`` (each call its own, so a test may write beside the plan)."""
    from knotloom.cli import main

    def make(knot: str, *args: str) -> Path:
        d = tmp_path_factory.mktemp("plan")
        assert main(["plan", knot, *args, "--out", str(d)]) == 0
        return d

    return make
