"""WEAVE (paper §3.1, Algorithm 1): warp and weft crossings, weaving sequences, m.

Remove crossings one at a time from the chosen end of the Gauss code: the
entry at that end names the crossing, and removing it deletes both of its
entries. The removal order lists (label, over at removal). A crossing is
*weft* when its sign at removal differs from that of the next crossing
removed, otherwise *warp*; the last crossing left is a kink (a type I
Reidemeister loop) and is neither. Maximal runs of weft crossings, in removal
order, are the *weaving sequences*; their number m is a sufficient number of
re-grasps for a fixed-base arm to tie the knot.

Removing from the right takes each label at its rightmost remaining entry, so
the removal order is the labels sorted by the position of their last entry,
descending: one pass from the end, linear in the code's length.

>>> from knotloom.knots.notation import read_knot
>>> w = weave(read_knot("1+ 2- 3+ 4- 5+ 6- 2+ 7- 4+ 8- 6+ 1- 7+ 3- 8+ 5-"))
>>> w.weaving_sequences, w.warp, w.kink, w.regrasps, w.naive_regrasps
(((5, 8, 3, 7, 1),), (6, 4), 2, 1, 6)
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from knotloom import schema
from knotloom.errors import KnotInputError
from knotloom.knots import cuts
from knotloom.knots.code import Code, Entry
from knotloom.knots.cuts import End

__all__ = [
    "ENDS",
    "End",
    "Weave",
    "best_weave",
    "fewest",
    "laid_over_first",
    "loops_through_loops",
    "removal_order",
    "remove_naively",
    "weave",
]

ENDS: tuple[End, End] = ("right", "left")


@dataclass(frozen=True)
class Weave:
    """The result of WEAVE on one cut of a code, from one end.

    ``code`` is the code as cut (``cut`` passages after the code as given);
    labels are the code's normalised labels, in removal order where a list is
    ordered.
    """

    code: Code
    end: End
    cut: int
    removed: tuple[int, ...]  # the labels in removal order
    removed_over: tuple[bool, ...]  # whether each passes over where it is removed
    weft: tuple[int, ...]
    warp: tuple[int, ...]
    kink: int
    weaving_sequences: tuple[tuple[int, ...], ...]
    naive_regrasps: int
    lemma2: bool
    theorem1: bool
    weft_self_crossings: tuple[tuple[int, ...], ...]
    loops_through_loops: tuple[tuple[int, int], ...]

    @property
    def removal_order(self) -> tuple[Entry, ...]:
        """(label, over at removal) of each crossing, in removal order."""
        return tuple(zip(self.removed, self.removed_over, strict=True))

    @property
    def regrasps(self) -> int:
        """m, the number of weaving sequences: a sufficient number of re-grasps."""
        return len(self.weaving_sequences)

    @property
    def weft_under_trail(self) -> tuple[tuple[int, ...], ...]:
        """Of each sequence's :attr:`weft_self_crossings`, those where the tip
        passes *under* its own trail: the crossing's later passage (removed
        there, so nearer the tip) goes under. A polyline pass makes either:
        over the trail where it goes over; here under a stretch of the trail
        that it laid high on a support placed in advance.

        >>> from knotloom.knots.notation import read_knot
        >>> w = weave(read_knot("8_19"), "right", 3)
        >>> w.weft_self_crossings, w.weft_under_trail
        (((3, 2, 1),), ((3, 1),))
        """
        over = dict(zip(self.removed, self.removed_over, strict=True))
        return tuple(tuple(c for c in s if not over[c]) for s in self.weft_self_crossings)

    def to_json(self) -> dict[str, object]:
        """The ``knotloom.weave/1`` object, with the user's own labels."""

        # each user label converted once: a code may have 10^6 crossings
        users: list[int | str] = [
            "",
            *(int(t) if t.isdigit() else t for t in self.code.user_labels),
        ]

        def u(label: int) -> int | str:
            return users[label]

        def labels(xs: tuple[int, ...]) -> list[int | str]:
            return [users[x] for x in xs]

        sign = ("-", "+")
        return {
            "schema": schema.WEAVE,
            "name": self.code.name,
            "crossings": self.code.crossings,
            "code": [[users[lab], sign[over]] for lab, over in self.code.entries()],
            "end": self.end,
            "cut": self.cut,
            "removal_order": [
                [users[lab], sign[over]]
                for lab, over in zip(self.removed, self.removed_over, strict=True)
            ],
            "weft": labels(self.weft),
            "warp": labels(self.warp),
            "kink": u(self.kink),
            "weaving_sequences": [labels(s) for s in self.weaving_sequences],
            "regrasps": self.regrasps,
            "naive_regrasps": self.naive_regrasps,
            "lemma2": self.lemma2,
            "theorem1": self.theorem1,
            "weft_self_crossings": [labels(s) for s in self.weft_self_crossings],
            "loops_through_loops": [labels(p) for p in self.loops_through_loops],
        }


def removal_order(code: Code, end: End = "right") -> list[tuple[int, bool, int]]:
    """(label, over, position) of each crossing as WEAVE removes it from ``end``.

    One pass from that end: a crossing is removed at the first of its two
    entries met from there.

    >>> from knotloom.knots.notation import read_knot
    >>> [(lab, over) for lab, over, _ in removal_order(read_knot("1+ 2- 3+ 1- 2+ 3-"))]
    [(3, False), (2, True), (1, False)]
    """
    labels = code.label_array
    at = _removed_at(_partners(labels), end)
    over = code.over_array
    return list(zip(labels[at].tolist(), over[at].tolist(), at.tolist(), strict=True))


def _partners(labels: np.ndarray) -> np.ndarray:
    """The position of the other passage of each passage's crossing."""
    by_label = np.argsort(labels, kind="stable")
    other = np.empty_like(by_label)
    other[by_label[0::2]], other[by_label[1::2]] = by_label[1::2], by_label[0::2]
    return other


def _removed_at(other: np.ndarray, end: End) -> np.ndarray:
    """The position each crossing is removed at, in removal order: met first from
    ``end``, it is the passage whose partner lies farther from that end."""
    position = np.arange(len(other))
    if end == "right":
        return np.flatnonzero(other < position)[::-1]
    return np.flatnonzero(other > position)


def weave(code: Code, end: End = "right", cut: int = 0) -> Weave:
    """Run WEAVE on ``code`` cut ``cut`` passages later, removing from ``end``.

    Every step is an array operation over the passages, so one code of 10^6
    crossings weaves in well under a second.

    >>> from knotloom.knots.notation import read_knot
    >>> weave(read_knot("1+ 2- 3+ 4- 2+ 1- 4+ 3-")).weaving_sequences
    ((3, 4, 1),)
    """
    if end not in ENDS:
        raise KnotInputError(f"end must be 'left' or 'right', not {end!r}")
    cut_code = code.rotated(cut) if cut else code
    labels = cut_code.label_array
    other = _partners(labels)
    at = _removed_at(other, end)
    removed, signs = labels[at], cut_code.over_array[at]
    is_weft = signs[1:] != signs[:-1]  # against the next crossing removed
    # the weaving sequences: maximal runs of weft crossings, [starts, stops)
    edges = np.diff(np.concatenate(([0], is_weft.astype(np.int8), [0])))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    warp = ~is_weft
    warp_runs = int(warp[0]) + int((warp[1:] & is_weft[:-1]).sum()) if len(warp) else 0
    # laid over first: the first passage met from the fixed end goes over, so the
    # passage WEAVE removes it at goes under
    over_first_warp = warp & ~signs[:-1]
    # Theorem 1: within a sequence each label once and the signs alternating
    inner = np.ones(len(is_weft), dtype=bool)
    inner[stops - 1] = False  # pairs (i, i + 1) inside one sequence
    alternate = bool((signs[:-1] != signs[1:])[is_weft & inner].all())
    once = bool((np.bincount(removed) <= 1).all())
    # a sequence's crossing whose other passage lies in the stretch its pass
    # pulls (from the tip to the passage of its last crossing) is a crossing of
    # that stretch with itself: one straight line cannot make it
    in_seq = np.flatnonzero(is_weft)
    last = np.repeat(at[stops - 1], stops - starts)
    partner = other[at[in_seq]]
    crossed = (partner > last) if end == "right" else (partner < last)
    removed_list = removed.tolist()
    crossed_labels = removed[in_seq[crossed]].tolist()
    bounds = np.searchsorted(in_seq[crossed], np.concatenate((starts, [len(removed)])))
    return Weave(
        code=cut_code,
        end=end,
        cut=cut % len(code.labels),
        removed=tuple(removed_list),
        removed_over=tuple(signs.tolist()),
        weft=tuple(removed[:-1][is_weft].tolist()),
        warp=tuple(removed[:-1][warp].tolist()),
        kink=removed_list[-1],
        weaving_sequences=tuple(
            tuple(removed_list[a:b]) for a, b in zip(starts.tolist(), stops.tolist(), strict=True)
        ),
        naive_regrasps=int(is_weft.sum()) + warp_runs,
        lemma2=not over_first_warp.any(),
        theorem1=alternate and once,
        weft_self_crossings=tuple(tuple(crossed_labels[a:b]) for a, b in pairwise(bounds.tolist())),
        loops_through_loops=loops_through_loops(cut_code),
    )


def laid_over_first(code: Code, end: End = "right") -> tuple[int, ...]:
    """Crossings whose over-passage is laid before their under-passage.

    The string is laid from the fixed end, the one opposite ``end``: the
    crossings removed first from ``end`` are made last. Making such a crossing
    means passing the tip under a strand already laid.

    >>> from knotloom.knots.notation import read_knot
    >>> laid_over_first(read_knot("1+ 2+ 1- 3- 2- 3+"))
    (1, 2)
    """
    first: dict[int, bool] = {}
    n = len(code.labels)
    for p in range(n) if end == "right" else range(n - 1, -1, -1):
        first.setdefault(code.labels[p], code.over[p])
    return tuple(label for label, over in first.items() if over)


def loops_through_loops(code: Code) -> tuple[tuple[int, int], ...]:
    """Type II Reidemeister structures (paper §5) in a cut code.

    Adjacent passages of two crossings i, j with the same sign whose neighbours
    on both sides have the other sign: a loop pulled through a loop.

    >>> from knotloom.knots.notation import read_knot
    >>> loops_through_loops(read_knot("1+ 2- 3- 4+ 1- 2+ 3+ 4-"))
    ((2, 3), (2, 3))
    """
    lab, over = code.label_array, code.over_array
    mid = over[1:-2]  # passage p = 1 .. n - 3 against p - 1, p + 1 and p + 2
    found = 1 + np.flatnonzero(
        (lab[1:-2] != lab[2:-1]) & (mid == over[2:-1]) & (over[:-3] != mid) & (over[3:] != mid)
    )
    return tuple(zip(lab[found].tolist(), lab[found + 1].tolist(), strict=True))


def best_weave(code: Code, open_string: bool = False) -> Weave:
    """The cut and end with the fewest weaving sequences.

    A closed knot may be cut at any of its 2k passages and pulled from either
    end. Ties go to the longest first weaving sequence, then the smallest
    cut, then the right end. An open string (``open_string=True``) keeps its
    cut; only the end is chosen. Mirroring flips every sign and so never
    changes m: it is not searched. The cuts are ranked in one sweep
    (:func:`~knotloom.knots.cuts.cut_ranks`) and WEAVE runs once, at the best;
    a code of more than :data:`~knotloom.knots.cuts.ALL_CUTS_BUDGET` crossings
    keeps its cut, as an open string does.

    >>> from knotloom.knots.notation import read_knot
    >>> w = best_weave(read_knot("8_19"))
    >>> w.regrasps, w.cut, w.end, weave(read_knot("8_19")).regrasps
    (1, 3, 'right', 3)
    """
    if open_string or code.crossings > cuts.ALL_CUTS_BUDGET:
        return fewest(weave(code, end) for end in ENDS)
    best = min(cuts.cut_ranks(code), key=lambda c: c.fewest_key)
    return weave(code, best.end, best.cut)


def fewest(weaves: Iterable[Weave]) -> Weave:
    """The weave with the fewest weaving sequences, ties broken as
    :func:`best_weave` breaks them (cut and end make the order total)."""
    return min(weaves, key=_rank)


def _rank(w: Weave) -> tuple[int, int, int, int]:
    first = len(w.weaving_sequences[0]) if w.weaving_sequences else 0
    return (w.regrasps, -first, w.cut, ENDS.index(w.end))


def remove_naively(code: Code, end: End = "right") -> list[Entry]:
    """Reference WEAVE that rebuilds the list after every removal: O(k^2).

    Kept to check :func:`removal_order` and to measure it against.

    >>> from knotloom.knots.notation import read_knot
    >>> remove_naively(read_knot("1+ 2- 3+ 1- 2+ 3-"))
    [(3, False), (2, True), (1, False)]
    """
    remaining = code.entries()
    order = []
    while remaining:
        label, over = remaining[-1] if end == "right" else remaining[0]
        order.append((label, over))
        remaining = [e for e in remaining if e[0] != label]
    return order
