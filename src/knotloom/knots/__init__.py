"""Knots as codes: reading names and codes, the table, WEAVE, diagrams, naming.

The bottom layer of knotloom: it imports nothing from the layers above.

>>> w = weave(read_knot("double-coin"))
>>> w.weaving_sequences, w.regrasps
(((5, 8, 3, 7, 1),), 1)
"""

from knotloom.knots.code import Code
from knotloom.knots.diagram import Cell, Diagram, extreme_segments, realise
from knotloom.knots.floer import knot_floer, knot_floer_homology, mirror_ranks
from knotloom.knots.identify import UNKNOT, identify
from knotloom.knots.notation import read_knot
from knotloom.knots.pd import PD, pd_of
from knotloom.knots.weave import End, Weave, best_weave, removal_order, weave

__all__ = [
    "PD",
    "UNKNOT",
    "Cell",
    "Code",
    "Diagram",
    "End",
    "Weave",
    "best_weave",
    "extreme_segments",
    "identify",
    "knot_floer",
    "knot_floer_homology",
    "mirror_ranks",
    "pd_of",
    "read_knot",
    "realise",
    "removal_order",
    "weave",
]
