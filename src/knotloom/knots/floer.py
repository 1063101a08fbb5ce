"""Knot Floer homology of a PD code (spherogram, no Sage), cached, and its summaries.

Its cost grows steeply with the crossings left after simplification, and it
cannot be interrupted once started, so it runs only within a budget of
:data:`HFK_BUDGET` simplified crossings; beyond it :class:`OverBudget` says so,
and the caller says what it skipped.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import Any

from knotloom.errors import KnotInputError, OverBudget
from knotloom.knots.pd import joined

__all__ = [
    "HFK_BUDGET",
    "HFK_DETERMINANT_BUDGET",
    "OverBudget",
    "floer_summary",
    "knot_floer",
    "knot_floer_homology",
    "mirror_ranks",
    "pd_determinant",
]

#: The most crossings, after simplification, and the largest determinant of a
#: knot whose knot Floer homology is computed. Its cost follows its total rank,
#: which the determinant bounds from below: measured here, every diagram within
#: both took under 2 s and 60 MB, while alternating 25-crossing knots of
#: determinant 6e4 took 9 to 14 s and 30 crossings over 60 s and 1 GB
#: (benchmarks/bench_verify.py). A deterministic gate, not a timer, so a
#: verdict does not depend on how busy the machine is.
HFK_BUDGET = 30
HFK_DETERMINANT_BUDGET = 20_000

_UNKNOT_HFK: dict[str, Any] = {
    "L_space_knot": True,
    "epsilon": 0,
    "fibered": True,
    "modulus": 2,
    "nu": 0,
    "ranks": {(0, 0): 1},
    "seifert_genus": 0,
    "tau": 0,
    "total_rank": 1,
}


def _pd_key(pd: Sequence[Sequence[int]]) -> tuple[tuple[int, int, int, int], ...]:
    key = []
    for x in pd:
        if len(x) != 4:
            raise KnotInputError(f"malformed PD code: {list(x)} is not a crossing X[a,b,c,d]")
        a, b, c, d = (int(v) for v in x)
        key.append((a, b, c, d))
    return tuple(key)


@lru_cache(maxsize=4096)
def _hfk(key: tuple[tuple[int, int, int, int], ...]) -> dict[str, Any]:
    if not key:
        return _UNKNOT_HFK
    import spherogram

    link = spherogram.Link([list(x) for x in key])
    if len(link.link_components) != 1:
        raise KnotInputError("the PD code is a link of several components, not a knot")
    link.simplify("global")  # the HFK program refuses diagrams with a reducible kink
    if not link.crossings:
        return _UNKNOT_HFK
    if len(link.crossings) > HFK_BUDGET:  # read when called, so a test can lower it
        raise OverBudget(f"{len(link.crossings)} crossings after simplification, over {HFK_BUDGET}")
    det = pd_determinant(link.PD_code())
    if det > HFK_DETERMINANT_BUDGET:
        raise OverBudget(f"determinant {det}, over {HFK_DETERMINANT_BUDGET}")
    return dict(link.knot_floer_homology())


def pd_determinant(pd: Sequence[Sequence[int]]) -> int:
    """The knot's determinant, |Alexander(-1)|: the absolute value of any
    first minor of its colouring matrix, one row per crossing (twice the
    over-arc less the two under-arcs), one column per arc.

    >>> pd_determinant([(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)])
    3
    >>> pd_determinant([(4, 2, 5, 1), (8, 6, 1, 5), (6, 3, 7, 4), (2, 7, 3, 8)])
    5
    """
    import numpy as np

    if len(pd) < 2:
        return 1
    arc = joined((b, d) for _, b, _, d in pd)  # the arcs: edges joined through over-passes
    arcs = sorted({arc(e) for x in pd for e in x})
    column = {a: i for i, a in enumerate(arcs)}
    matrix = np.zeros((len(pd), len(arcs)))
    for row, (a, b, c, _) in enumerate(pd):
        matrix[row, column[arc(b)]] += 2
        matrix[row, column[arc(a)]] -= 1
        matrix[row, column[arc(c)]] -= 1
    return round(abs(float(np.linalg.det(matrix[1:, 1:]))))


def knot_floer_homology(pd: Sequence[Sequence[int]]) -> dict[str, Any]:
    """Knot Floer homology of the knot of a PD code, as spherogram computes it.

    The keys include ``ranks`` (see :func:`knot_floer`), ``total_rank``,
    ``seifert_genus``, ``tau`` and ``fibered``. The diagram is simplified first;
    the empty PD code is the unknot. Raises :class:`OverBudget` for more than
    :data:`HFK_BUDGET` crossings left or a determinant over
    :data:`HFK_DETERMINANT_BUDGET`.
    """
    hfk = _hfk(_pd_key(pd))
    return {**hfk, "ranks": dict(hfk["ranks"])}


def knot_floer(pd: Sequence[Sequence[int]]) -> dict[tuple[int, int], int]:
    """The ranks of knot Floer homology: ``(Alexander grading a, Maslov grading m)``
    -> rank of HFK-hat in that bigrading. They detect the genus (the largest
    ``a`` with a nonzero rank) and distinguish a chiral knot from its mirror.

    >>> knot_floer([])
    {(0, 0): 1}
    """
    return dict(_hfk(_pd_key(pd))["ranks"])


def mirror_ranks(ranks: Mapping[tuple[int, int], int]) -> dict[tuple[int, int], int]:
    """The knot Floer ranks of the mirror image: ``(a, m) -> (-a, -m)``.

    >>> mirror_ranks({(-1, -2): 1, (0, -1): 1, (1, 0): 1})
    {(1, 2): 1, (0, 1): 1, (-1, 0): 1}
    """
    return {(-a, -m): r for (a, m), r in ranks.items()}


def floer_summary(hfk: Mapping[str, Any]) -> str:
    """A short summary of a :func:`knot_floer_homology` result.

    >>> floer_summary(knot_floer_homology([]))
    'rank 1, genus 0, tau 0'
    """
    return f"rank {hfk['total_rank']}, genus {hfk['seifert_genus']}, tau {hfk['tau']}"
