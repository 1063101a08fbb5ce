"""Verification: a 3D curve is the input knot, checked independently of the planner.

It reads nothing but the curve's points: :mod:`~knotloom.verify.curves` reads
and closes the string over the top, :mod:`~knotloom.verify.projection` projects
it and reads its crossings, :mod:`~knotloom.verify.verdict` compares a
chirality-sensitive invariant with the expected knot's. It imports neither
:mod:`knotloom.layout` nor :mod:`knotloom.planning` (a contract CI checks).
"""

from knotloom.verify.curves import clean_curve, close_over_the_top, read_curve
from knotloom.verify.projection import Crossing, Projection, curve_code, curve_pd, project_curve
from knotloom.verify.verdict import Verification, verify_curve

__all__ = [
    "Crossing",
    "Projection",
    "Verification",
    "clean_curve",
    "close_over_the_top",
    "curve_code",
    "curve_pd",
    "project_curve",
    "read_curve",
    "verify_curve",
]
