"""Name a knot: the table knot whose knot Floer homology a PD code has.

Knot Floer homology detects the unknot and the genus. A knot is named by
narrowing the table to the knots with its genus, |tau|, determinant and
Alexander polynomial (the homology's graded Euler characteristic; the
determinant is its value at t = -1, up to sign), then comparing the full
ranks with those of each candidate and of its mirror image. Knot Floer
homology is not a complete invariant, so two table knots can share it; the
name then lists both.

>>> identify([(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)])
'3_1'
>>> identify([(4, 1, 5, 2), (2, 5, 3, 6), (6, 3, 1, 4)])
'3_1 (mirror)'
>>> identify([])
'0_1'
"""

from __future__ import annotations

import ast
from collections.abc import Mapping, Sequence
from functools import cache

from knotloom.errors import OverBudget
from knotloom.knots import table
from knotloom.knots.floer import knot_floer_homology, mirror_ranks
from knotloom.knots.index import alexander_key

__all__ = ["UNKNOT", "alexander", "determinant", "identify"]

UNKNOT = "0_1"


def determinant(ranks: Mapping[tuple[int, int], int]) -> int:
    """|Alexander(-1)| from the knot Floer ranks, graded (Alexander a, Maslov m).

    >>> determinant({(-1, -2): 1, (0, -1): 1, (1, 0): 1})
    3
    """
    return abs(sum(c * (-1) ** (a % 2) for a, c in alexander(ranks).items()))


def identify(pd: Sequence[Sequence[int]]) -> str:
    """The table name of the knot of ``pd`` (``0_1`` for the unknot), with
    ``(mirror)`` when it is the mirror image of the table's knot; ``unknown``
    with the reason when no table knot, or no homology within the budget, fits."""
    try:
        hfk = knot_floer_homology(pd)
    except OverBudget as skipped:
        return f"unknown ({skipped})"
    ranks = hfk["ranks"]
    if ranks == {(0, 0): 1}:
        return UNKNOT
    genus, tau, det = hfk["seifert_genus"], hfk["tau"], determinant(ranks)
    found = []
    for knot in table.with_invariants(genus, abs(tau), det, alexander_key(alexander(ranks))):
        theirs = _ranks(knot.name)
        if theirs == ranks:
            found.append(knot.name)
        elif mirror_ranks(theirs) == ranks:
            found.append(f"{knot.name} (mirror)")
    if not found:
        return f"unknown (genus {genus}, tau {tau}, determinant {det})"
    return " or ".join(found)


def alexander(ranks: Mapping[tuple[int, int], int]) -> dict[int, int]:
    """The Alexander polynomial, the graded Euler characteristic of knot Floer
    homology: powers of t to coefficients.

    >>> alexander({(-1, -2): 1, (0, -1): 1, (1, 0): 1})
    {-1: 1, 0: -1, 1: 1}
    """
    out: dict[int, int] = {}
    for (a, m), r in sorted(ranks.items()):
        out[a] = out.get(a, 0) + (-1) ** (m % 2) * r
    return {a: c for a, c in out.items() if c}


@cache
def _ranks(name: str) -> dict[tuple[int, int], int]:
    pd = ast.literal_eval(table.knot(name).pd)
    return dict(knot_floer_homology(pd)["ranks"])
