"""The validated Gauss code of a knot: the value every later stage starts from.

A *Gauss code* lists the crossings met walking along the string from its fixed
end S1 to its tip S2, each with ``+`` (the string passes over) or ``-`` (under).
Every crossing appears exactly twice, once over and once under. A closed knot
becomes a string by cutting it just before the code's first entry; other cut
points are rotations of the code.
"""

from __future__ import annotations

import dataclasses
from collections import Counter
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from itertools import compress
from typing import TypeVar

import numpy as np

from knotloom.errors import KnotInputError

__all__ = ["Code", "Entry", "canonical", "match", "same_diagram", "with_signs_of"]

Entry = tuple[int, bool]
"""One passage through a crossing: (label, True if the string passes over)."""

Label = TypeVar("Label", bound=Hashable)
"""A user's crossing label: an int, a name, anything a dict can key."""


@dataclass(frozen=True)
class Code:
    """A Gauss code with labels normalised to 1..k in order of first appearance.

    ``labels[i]`` and ``over[i]`` describe the i-th passage. ``handedness``, when
    known, holds the sign (+1 right-handed, -1 left-handed) of crossing ``j`` at
    index ``j - 1``; it fixes the knot's chirality. ``user_labels[j - 1]`` is the
    label the user wrote for crossing ``j``.

    >>> c = Code.from_entries([(7, True), (9, False), (7, False), (9, True)])
    >>> c.labels, c.user_labels, c.crossings
    ((1, 2, 1, 2), ('7', '9'), 2)
    >>> str(c)
    '1+ 2- 1- 2+'
    """

    labels: tuple[int, ...]
    over: tuple[bool, ...]
    user_labels: tuple[str, ...]
    handedness: tuple[int, ...] | None = None
    name: str | None = None
    notation: str = "gauss"

    def __post_init__(self) -> None:
        _check(self)

    @classmethod
    def from_entries(
        cls,
        entries: Sequence[tuple[Label, bool]],
        handedness: Mapping[Label, int] | None = None,
        name: str | None = None,
        notation: str = "gauss",
    ) -> Code:
        """Build a code from (user label, over) passages, relabelling to 1..k.

        ``handedness`` maps user labels to crossing signs (+1 or -1).
        """
        if not entries:
            raise KnotInputError("empty code: a knot needs at least one crossing")
        index: dict[Label, int] = {}
        for label, _ in entries:
            index.setdefault(label, len(index) + 1)
        labels = tuple(index[label] for label, _ in entries)
        over = tuple(bool(o) for _, o in entries)
        if not _passages_ok(labels, over, len(index)):
            _check_passages(entries)  # says which crossing, in the user's labels
        user = tuple(str(label) for label in index)
        hand = None
        if handedness is not None:
            hand = tuple(int(handedness[label]) for label in index)
        return cls(
            labels=labels,
            over=over,
            user_labels=user,
            handedness=hand,
            name=name,
            notation=notation,
        )

    @classmethod
    def from_numbers(
        cls,
        labels: Sequence[int] | np.ndarray,
        over: Sequence[bool] | np.ndarray,
        name: str | None = None,
        notation: str = "gauss",
    ) -> Code:
        """:meth:`from_entries` for integer labels, relabelled at numpy speed
        (a code may have 10^6 crossings).

        >>> Code.from_numbers([7, 9, 7, 9], [True, False, False, True]).user_labels
        ('7', '9')
        """
        lab = np.asarray(labels, dtype=np.int64)
        up = np.asarray(over, dtype=bool)
        if lab.size == 0:
            raise KnotInputError("empty code: a knot needs at least one crossing")
        if lab.shape != up.shape:
            raise KnotInputError("a code of k crossings has 2k passages, each over or under")
        values, first, inverse = np.unique(lab, return_index=True, return_inverse=True)
        by_first = np.argsort(first)
        rank = np.empty(len(values), dtype=np.int64)
        rank[by_first] = np.arange(1, len(values) + 1)
        normal = rank[inverse.ravel()]
        over_t = tuple(up.tolist())
        if not _counts_ok(normal, up, len(values)):
            _check_passages(list(zip(lab.tolist(), over_t, strict=True)))
        code = cls(
            labels=tuple(normal.tolist()),
            over=over_t,
            user_labels=tuple(map(str, values[by_first].tolist())),
            name=name,
            notation=notation,
        )
        code.__dict__.update(label_array=_frozen(normal), over_array=_frozen(up.copy()))
        return code

    @cached_property
    def label_array(self) -> np.ndarray:
        """``labels`` as a read-only numpy array, made once: reading a tuple of
        10^6 ints into numpy is what the array stages of a large code cost."""
        return _frozen(np.asarray(self.labels, dtype=np.int64))

    @cached_property
    def over_array(self) -> np.ndarray:
        """``over`` as a read-only numpy array, made once."""
        return _frozen(np.asarray(self.over, dtype=bool))

    @property
    def crossings(self) -> int:
        """The number of crossings k."""
        return len(self.labels) // 2

    @property
    def chirality_fixed(self) -> bool:
        """True when crossing signs are known, so the code fixes the mirror image."""
        return self.handedness is not None

    def entries(self) -> list[Entry]:
        """The passages as (label, over) pairs."""
        return list(zip(self.labels, self.over, strict=True))

    def rotated(self, cut: int) -> Code:
        """The same closed knot cut ``cut`` passages later (labels are kept)."""
        n = len(self.labels)
        cut %= n
        return Code(
            labels=self.labels[cut:] + self.labels[:cut],
            over=self.over[cut:] + self.over[:cut],
            user_labels=self.user_labels,
            handedness=self.handedness,
            name=self.name,
            notation=self.notation,
        )

    def reversed(self) -> Code:
        """The same closed knot traversed the other way from the same start.
        Labels and signs are kept: reversing both strands of a crossing leaves
        its sign.

        >>> str(Code.from_entries([(1, True), (2, False), (1, False), (2, True)]).reversed())
        '2+ 1- 2- 1+'
        """
        return dataclasses.replace(self, labels=self.labels[::-1], over=self.over[::-1])

    def turned_over(self) -> Code:
        """The same knot seen from below: every passage's over and under swap
        and every crossing keeps its sign (the knot is turned over, not mirrored).

        >>> str(Code.from_entries([(1, True), (2, False), (1, False), (2, True)]).turned_over())
        '1- 2+ 1+ 2-'
        """
        return dataclasses.replace(self, over=tuple(not o for o in self.over))

    def crossing_passages(self) -> list[tuple[int, int]]:
        """(under position, over position) of each crossing 1..k."""
        found: dict[int, list[int]] = {}
        for p, label in enumerate(self.labels):
            found.setdefault(label, []).append(p)
        return [
            (q, p) if self.over[p] else (p, q)
            for p, q in (found[j] for j in range(1, self.crossings + 1))
        ]

    def user(self, label: int) -> str:
        """The user's label for normalised crossing ``label``."""
        return self.user_labels[label - 1]

    def user_json(self, label: int) -> int | str:
        """The user's label as the JSON files write it: a number where it is
        all digits."""
        text = self.user(label)
        return int(text) if text.isdigit() else text

    def describe(self) -> str:
        """The code as typed: O/U with the crossing signs when they are known.

        >>> Code.from_entries([(1, True), (1, False)], handedness={1: -1}).describe()
        'O1- U1-'
        """
        if self.handedness is None:
            return str(self)
        sign = {j: "+" if h > 0 else "-" for j, h in enumerate(self.handedness, start=1)}
        return " ".join(f"{'O' if o else 'U'}{lab}{sign[lab]}" for lab, o in self.entries())

    def __str__(self) -> str:
        return " ".join(f"{lab}{'+' if o else '-'}" for lab, o in self.entries())


def _frozen(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def _check_passages(entries: Sequence[tuple[Hashable, bool]]) -> None:
    """Each label twice, once over and once under; the first problem is reported."""
    seen: dict[Hashable, list[bool]] = {}
    for label, over in entries:
        seen.setdefault(label, []).append(bool(over))
    for label, signs in seen.items():
        if len(signs) == 1:
            raise KnotInputError(f"crossing {label} appears once; every crossing appears twice")
        if len(signs) > 2:
            raise KnotInputError(
                f"crossing {label} appears {len(signs)} times; every crossing appears twice"
            )
        if signs[0] == signs[1]:
            side = "over" if signs[0] else "under"
            raise KnotInputError(
                f"crossing {label} is {side} both times; it must be once over (+), once under (-)"
            )


_NUMPY_FROM = 2048
"""Passages above which numpy counts faster than :class:`~collections.Counter`
(its fixed cost is about 20 us)."""


def _passages_ok(labels: tuple[int, ...], over: tuple[bool, ...], k: int) -> bool:
    """Labels 1..k each twice, once over: counted at C speed, since a code may
    have 10^6 crossings; :func:`_check_passages` then names the first problem."""
    if len(labels) > _NUMPY_FROM:
        if len(over) != len(labels):
            return False
        lab = np.fromiter(labels, dtype=np.int64, count=len(labels))
        return _counts_ok(lab, np.fromiter(over, dtype=bool, count=len(over)), k)
    twice = Counter(labels)
    once_over = Counter(compress(labels, over))
    return (
        len(twice) == k == len(once_over)
        and set(twice.values()) == {2}
        and set(once_over.values()) == {1}
    )


def _counts_ok(labels: np.ndarray, over: np.ndarray, k: int) -> bool:
    """:func:`_passages_ok` of arrays."""
    if labels.min() < 1 or labels.max() > k:
        return False
    return bool(
        (np.bincount(labels, minlength=k + 1)[1:] == 2).all()
        and (np.bincount(labels[over], minlength=k + 1)[1:] == 1).all()
    )


def _check(code: Code) -> None:
    k = len(code.user_labels)
    if len(code.labels) != 2 * k or len(code.over) != 2 * k or k == 0:
        raise KnotInputError("a code of k crossings has 2k passages")
    if not 1 <= min(code.labels) <= max(code.labels) <= k:
        label = next(lab for lab in code.labels if not 1 <= lab <= k)
        raise KnotInputError(f"label {label} is outside 1..{k}")
    if not _passages_ok(code.labels, code.over, k):
        _check_passages(code.entries())
    if code.handedness is not None and (
        len(code.handedness) != k or any(h not in (1, -1) for h in code.handedness)
    ):
        raise KnotInputError("handedness must give +1 or -1 for every crossing")


def canonical(code: Code) -> tuple[Entry, ...]:
    """The code relabelled 1..k in order of first appearance, as a tuple of entries."""
    index: dict[int, int] = {}
    return tuple((index.setdefault(lab, len(index) + 1), over) for lab, over in code.entries())


def match(
    a: Code, b: Code, rotations: bool = True, mirror: bool = False
) -> tuple[int, bool] | None:
    """A cut and a flip that turn ``a`` into ``b`` up to relabelling, or None.

    ``a.rotated(cut)``, with every over/under swapped when ``flip``, relabels
    to ``b`` passage by passage.
    """
    if len(a.labels) != len(b.labels):
        return None
    target = canonical(b)
    flips = (False, True) if mirror else (False,)
    cuts = range(len(a.labels)) if rotations else (0,)
    for cut in cuts:
        rotated = canonical(a.rotated(cut))
        for flip in flips:
            if tuple((lab, over ^ flip) for lab, over in rotated) == target:
                return cut, flip
    return None


def same_diagram(a: Code, b: Code, rotations: bool = True, mirror: bool = False) -> bool:
    """True when ``b`` is ``a`` up to relabelling, and optionally up to a change of
    cut point (rotation) and of every over/under (mirror).

    >>> from knotloom.knots.notation import read_knot
    >>> same_diagram(read_knot("1+ 2- 3+ 1- 2+ 3-"), read_knot("2- 3+ 1- 2+ 3- 1+"))
    True
    >>> same_diagram(read_knot("1+ 2- 3+ 1- 2+ 3-"), read_knot("1- 2+ 3- 1+ 2- 3+"), False)
    False
    """
    return match(a, b, rotations, mirror) is not None


def with_signs_of(code: Code, signed: Code) -> Code | None:
    """``code`` with the crossing signs of ``signed``, when both draw one diagram.

    Swapping every over/under and reflecting the plane leaves every crossing's
    sign as it was, so a match up to mirror transfers the signs too.
    """
    if signed.handedness is None:
        return None
    found = match(signed, code, mirror=True)
    if found is None:
        return None
    cut, _ = found
    n = len(code.labels)
    hand = [0] * code.crossings
    for i, label in enumerate(code.labels):
        hand[label - 1] = signed.handedness[signed.labels[(i + cut) % n] - 1]
    return dataclasses.replace(code, handedness=tuple(hand))
