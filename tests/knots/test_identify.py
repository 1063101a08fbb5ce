from __future__ import annotations

import ast

from knotloom import identify, read_knot
from knotloom.knots import table
from knotloom.knots.identify import determinant
from knotloom.knots.pd import pd_of


def test_names_the_table_knots_and_their_mirrors() -> None:
    for name in ("3_1", "5_2", "7_1", "9_42", "10_132"):
        pd = ast.literal_eval(table.lookup(name).pd)
        assert name in identify(pd).split(" or ")
    mirror = read_knot("O1- U2- O3- U1- O2- U3-")  # the left-handed trefoil
    assert identify(pd_of(mirror)) == "3_1 (mirror)"


def test_determinant_from_the_ranks() -> None:
    # the figure-eight knot: Alexander polynomial -t + 3 - 1/t, determinant 5
    ranks = {(-1, -1): 1, (0, 0): 3, (1, 1): 1}
    assert determinant(ranks) == 5
