from __future__ import annotations

import ast

import pytest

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


def test_the_determinant_of_a_pd_code_is_knotinfos() -> None:
    import ast

    from knotloom.knots import index, table
    from knotloom.knots.floer import pd_determinant

    db = index.connect()
    for knot in table.knots()[::25]:
        pd = [tuple(x) for x in ast.literal_eval(knot.pd)]
        (det,) = db.execute("SELECT det FROM knots WHERE name = ?", (knot.name,)).fetchone()
        assert pd_determinant(pd) == det, knot.name


def test_a_knot_over_the_budget_is_named_unknown_with_the_reason(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from knotloom.knots import floer

    monkeypatch.setattr(floer, "HFK_BUDGET", 2)
    floer._hfk.cache_clear()
    try:
        name = identify([(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)])
    finally:
        floer._hfk.cache_clear()
    assert name.startswith("unknown (knot Floer homology skipped: 3 crossings")
