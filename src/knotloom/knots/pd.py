"""PD codes: the four ends at a crossing, and a signed code's PD code.

Both :mod:`knotloom.knots.notation` (reading PD codes) and
:mod:`knotloom.knots.diagram` (the rotation at each crossing) need these; they
depend on neither.

>>> from knotloom.knots.notation import read_knot
>>> sorted(pd_of(read_knot("PD[X[1,5,2,4], X[3,1,4,6], X[5,3,6,2]]")))
[(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)]
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from knotloom.errors import KnotInputError
from knotloom.knots.code import Code

__all__ = ["PD", "CrossingEnds", "PieceEnd", "crossing_ends", "joined", "passage_ends", "pd_of"]

PD = list[tuple[int, int, int, int]]
"""A PD code in the KnotTheory convention: one ``X[a, b, c, d]`` per crossing."""

PieceEnd = tuple[int, int]
"""(piece, 0) is where a piece of string starts, (piece, 1) where it stops."""

CrossingEnds = tuple[PieceEnd, PieceEnd, PieceEnd, PieceEnd]
"""The four ends at a crossing, counter-clockwise from the incoming under-strand."""


def joined(pairs: Iterable[tuple[int, int]]) -> Callable[[int], int]:
    """The classes of strand labels that ``pairs`` join (union-find): a function
    from a label to its class's representative.

    >>> find = joined([(1, 2), (3, 4), (2, 3)])
    >>> find(1) == find(4), find(1) == find(5)
    (True, False)
    """
    parent: dict[int, int] = {}

    def find(x: int) -> int:
        parent.setdefault(x, x)
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b in pairs:
        parent[find(a)] = find(b)
    return find


def passage_ends(p: int) -> tuple[PieceEnd, PieceEnd]:
    """The in and out ends of passage p."""
    return (p, 1), (p + 1, 0)


def crossing_ends(under: int, over: int, sign: int) -> CrossingEnds:
    """The four ends at a crossing of these passages, counter-clockwise from the
    incoming under-strand, for a crossing of this sign."""
    u_in, u_out = passage_ends(under)
    o_in, o_out = passage_ends(over)
    # PD convention: X[a, b, c, d] from the incoming under-strand; positive runs d -> b
    return (u_in, o_out, u_out, o_in) if sign > 0 else (u_in, o_in, u_out, o_out)


def pd_of(code: Code) -> PD:
    """The PD code of a closed code with crossing signs; the inverse of
    :func:`knotloom.knots.notation.from_pd`.

    Strand i + 1 runs into passage i (strand 1 carries the cut).
    """
    if code.handedness is None:
        raise KnotInputError("a PD code needs the crossing signs")
    n = len(code.labels)
    out: PD = []
    # piece i runs into passage i; pieces 0 and n are the two halves of strand 1
    for (u, o), sign in zip(code.crossing_passages(), code.handedness, strict=True):
        a, b, c, d = (piece % n + 1 for piece, _ in crossing_ends(u, o, sign))
        out.append((a, b, c, d))
    return out
