"""Every error knotloom raises derives from :class:`KnotloomError`.

>>> from knotloom.knots.notation import read_knot
>>> try:
...     read_knot("1+ 2-")
... except KnotloomError as error:
...     print(type(error).__name__)
KnotInputError
"""

from __future__ import annotations

__all__ = [
    "KnotInputError",
    "KnotloomError",
    "OverBudget",
    "RenderError",
    "ShapeInfeasible",
    "StraightnessInfeasible",
    "StrandsTouch",
    "Unreachable",
]


class KnotloomError(Exception):
    """The root of knotloom's errors: ``except KnotloomError`` catches them all."""


class KnotInputError(KnotloomError, ValueError):
    """A knot name, code, curve or plan file that cannot be used; its message is
    one line for the user."""


class ShapeInfeasible(KnotInputError):
    """No heights give every crossing its clearance within the slope allowed."""


class StrandsTouch(KnotInputError):
    """Two strands of a curve touch (or nearly): over/under cannot be decided there."""

    def __init__(self, point: tuple[float, float, float], gap_mm: float) -> None:
        self.point = point
        self.gap_mm = gap_mm
        x, y, z = point
        super().__init__(
            f"strands touch near ({x:.3f}, {y:.3f}, {z:.3f}) mm (gap {gap_mm:.2e} mm): "
            "over/under is undecided there"
        )


class StraightnessInfeasible(KnotloomError, ValueError):
    """No orthogonal drawing keeps the asked-for pieces straight (within the bound)."""


class OverBudget(KnotloomError):
    """Work whose cost explodes with the size of its input was skipped: a
    diagram too big for knot Floer homology within the budget."""

    def __init__(self, why: str) -> None:
        super().__init__(f"knot Floer homology skipped: {why}, the budget")


class RenderError(KnotloomError, RuntimeError):
    """Offscreen rendering is not available on this machine."""


class Unreachable(KnotloomError):
    """A robot cannot reach a point of the plan from its base (or none of the
    bases tried): the input is valid, the placement is not workable. The
    message is one line naming the phase (number and kind) and the point."""
