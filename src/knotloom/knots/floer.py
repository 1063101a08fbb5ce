"""Knot Floer homology of a PD code (spherogram, no Sage), cached, and its summaries."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import Any

from knotloom.errors import KnotInputError

__all__ = ["floer_summary", "knot_floer", "knot_floer_homology", "mirror_ranks"]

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
    return dict(link.knot_floer_homology())


def knot_floer_homology(pd: Sequence[Sequence[int]]) -> dict[str, Any]:
    """Knot Floer homology of the knot of a PD code, as spherogram computes it.

    The keys include ``ranks`` (see :func:`knot_floer`), ``total_rank``,
    ``seifert_genus``, ``tau`` and ``fibered``. The diagram is simplified first;
    the empty PD code is the unknot.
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
