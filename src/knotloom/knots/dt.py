"""Dowker-Thistlethwaite codes: crossing i joins passage 2i - 1 and passage |a_i|.

A positive entry means the odd passage is the over-crossing, a negative one
that the even passage is. Read by :func:`knotloom.knots.notation.from_dt` and
by the tables beyond 13 crossings (:mod:`knotloom.knots.ht`), which store DT
codes alone.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["dt_passages", "signed_gauss"]


def dt_passages(values: Sequence[int]) -> list[tuple[int, bool]]:
    """The passages of a valid DT code in order, as (crossing, over) pairs.

    >>> dt_passages([4, 6, 2])
    [(1, True), (3, False), (2, True), (1, False), (3, True), (2, False)]
    """
    passage: list[tuple[int, bool]] = [(0, False)] * (2 * len(values))
    for i, value in enumerate(values, start=1):
        odd_over = value > 0
        passage[2 * i - 2] = (i, odd_over)
        passage[abs(value) - 1] = (i, not odd_over)
    return passage


def signed_gauss(values: Sequence[int]) -> list[int]:
    """The Gauss code of a valid DT code, each passage's crossing signed
    positive where it is over, as KnotInfo writes Gauss codes.

    >>> signed_gauss([4, 6, 2])
    [1, -3, 2, -1, 3, -2]
    """
    return [label if over else -label for label, over in dt_passages(values)]
