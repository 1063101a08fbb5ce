"""Shared fixtures: a deterministic sample of the table for the default suite."""

from __future__ import annotations

import os
import random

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
