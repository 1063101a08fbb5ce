"""The schema names of the JSON files knotloom writes.

Each file carries its name in ``"schema"``; the JSON Schema (draft 2020-12)
that describes it lies in ``knotloom/schemas/`` under the same name.

>>> PLAN
'knotloom.plan/1'
"""

from __future__ import annotations

__all__ = ["PLAN", "SIM", "UNTANGLE", "WEAVE"]

PLAN = "knotloom.plan/1"
"""``plan.json``: the weave, the 3D string, fixtures, phases and verification."""

UNTANGLE = "knotloom.untangle/1"
"""``untangle.json``: the pulls that undo a loose knot."""

WEAVE = "knotloom.weave/1"
"""``knotloom weave --json``: WEAVE at one cut and end."""

SIM = "knotloom.sim/1"
"""``sim.json``: a simulated tie or untangle and its verdict."""
