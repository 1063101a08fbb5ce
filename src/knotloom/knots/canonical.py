"""One diagram however its code is written.

A code's *diagram key* reads its passages from the start: for each, how many
passages later the string comes back through the same crossing, whether it
passes over, and the crossing's sign (0 without signs). The key forgets how
the crossings are numbered, and cutting the code later rotates it. Running the
code backwards, or turning the knot over (over and under swap, every sign
kept: the same knot seen from below), gives other keys of the same diagram.
The *canonical key* is the least of them all, so two codes draw one diagram,
up to where they start, which way they run, their numbering and which side is
up, exactly when their canonical keys agree.

>>> from knotloom.knots.notation import read_knot
>>> one, two = read_knot("1+ 2- 3+ 1- 2+ 3-"), read_knot("c- a+ b- c+ a- b+")
>>> canonical(one) == canonical(two)
True
>>> table_diagram(read_knot("dt: 4 8 10 2 6"))
'5_2'
"""

from __future__ import annotations

from knotloom.knots import table
from knotloom.knots.code import Code
from knotloom.knots.diagram import realise
from knotloom.knots.floer import pd_determinant
from knotloom.knots.notation import read_knot

__all__ = ["Key", "canonical", "diagram_key", "oriented", "table_diagram"]

Key = tuple[tuple[int, bool, int], ...]

#: Codes of more crossings are not looked for in the table (it stops at 13).
TABLE_CROSSINGS = 13


def diagram_key(code: Code, signs: bool = True) -> Key:
    """The code's passages from its start: (passages to the same crossing's
    other passage, over, sign); the sign is 0 without signs or ``signs=False``.

    >>> diagram_key(read_knot("1+ 2- 1- 2+"), signs=False)
    ((2, True, 0), (2, False, 0), (2, False, 0), (2, True, 0))
    """
    n = len(code.labels)
    seen: dict[int, int] = {}
    partner = [0] * n
    for i, label in enumerate(code.labels):
        if label in seen:
            partner[i], partner[seen[label]] = seen[label], i
        else:
            seen[label] = i
    hand = code.handedness if signs else None
    return tuple(
        ((partner[i] - i) % n, over, hand[label - 1] if hand else 0)
        for i, (label, over) in enumerate(zip(code.labels, code.over, strict=True))
    )


def _least_cut(key: Key) -> Key:
    return min(key[i:] + key[:i] for i in range(len(key)))


def _ways(code: Code) -> list[Code]:
    """The code, run backwards, and both turned over."""
    ways = [code, code.reversed()]
    return ways + [w.turned_over() for w in ways]


def canonical(code: Code, signs: bool | None = None) -> Key:
    """The least diagram key over every cut, both directions and both sides
    (``signs``: whether signs count, by default when the code has them)."""
    signs = code.handedness is not None if signs is None else signs
    return min(_least_cut(diagram_key(w, signs)) for w in _ways(code))


def oriented(code: Code) -> Code:
    """The code run and turned the way its canonical key reads, so one diagram
    given from either direction or side is planned one way.

    >>> k = read_knot("5_2")
    >>> cuts = {diagram_key(oriented(k).rotated(i)) for i in range(10)}
    >>> diagram_key(oriented(k.reversed())) in cuts
    True
    """
    return min(_ways(code), key=lambda w: _least_cut(diagram_key(w)))


def table_diagram(code: Code) -> str | None:
    """The table knot whose own diagram the closed code draws, else None.

    A code without signs is a knot up to mirror image, so it matches the
    table's diagram of either chirality. Only knots of the code's crossing
    number and determinant are compared.
    """
    if code.crossings > TABLE_CROSSINGS:
        return None
    signs = code.handedness is not None
    key = canonical(code, signs)
    det = pd_determinant(realise(code).pd_code())
    for knot in table.with_determinant(code.crossings, det):
        if canonical(read_knot(knot.name), signs) == key:
            return knot.name
    return None
