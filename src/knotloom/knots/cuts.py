"""WEAVE at every cut of a closed code at once: the measures that rank the cuts.

A closed code of k crossings can be cut at any of its n = 2k passages and
pulled from either end; choosing the best cut ran WEAVE 2n times, O(k^2).
Turning the cut by one passage changes little (the rotation argument): from
the right end, the crossing of the passage that moves from the front of the
code to its back is removed first instead of where it was, and every other
crossing keeps its place in the removal order. So one sweep over the cuts
keeps the removal order as a linked list and updates only the weaving
sequences next to the crossing that moved and to the front; the left end is
the right end of the reversed code.

Read on the code written twice over (positions 0..2n-1), the cut r shows the
window r..r+n-1, in which a passage is where WEAVE removes its crossing when its
partner comes earlier in the window. A weaving sequence spans the window from
its last crossing's passage b up to its first's; it pulls a stretch that
crosses itself exactly when some passage in that span has its partner above b,
a range maximum over a fixed table (passages outside the removal order have
their partner before the window). The later of the two passages is the one
nearer the tip, so the tip meets its own trail there: it passes *over* the
trail when that passage is an over-passage, *under* it otherwise (a polyline
pass makes both, the latter under a stretch of its trail laid high on a
support); a second table, of the under-passages alone, finds the latter. Each
cut costs a few bitset scans, so the sweep is quadratic only in machine words:
:data:`ALL_CUTS_BUDGET` bounds it.

>>> from knotloom.knots.notation import read_knot
>>> best = min(cut_ranks(read_knot("8_19")), key=lambda c: c.fewest_key)
>>> best.cut, best.end, best.regrasps, best.first, best.self_crossing, best.under_trail
(3, 'right', 1, 7, True, True)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from itertools import pairwise
from typing import Literal

from knotloom.knots.code import Code

__all__ = ["ALL_CUTS_BUDGET", "CutRank", "End", "cut_ranks"]

End = Literal["left", "right"]
"""The end of the code WEAVE removes crossings from (:mod:`knotloom.knots.weave`
names it too)."""

#: The most crossings whose every cut is searched: measured here, the sweep of
#: both ends took 0.8 s at 10^4 crossings, and its bitset scans make it grow
#: as k^2 beyond that. A larger closed code is searched at its own cut only,
#: and says so.
ALL_CUTS_BUDGET = 30_000


@dataclass(frozen=True)
class CutRank:
    """WEAVE's measures at one cut and end, as :func:`~knotloom.knots.weave.weave`
    would give them: m, the length of the first weaving sequence, whether some
    sequence pulls a stretch that crosses itself, the number of crossings a
    plan passes the tip under (:func:`~knotloom.knots.realisable.passes_under`),
    and whether some such self-crossing has the tip pass under its own trail
    (the polyline pass then needs a support under that stretch of its trail)."""

    cut: int
    end: End
    regrasps: int
    first: int
    self_crossing: bool
    passes_under: int
    under_trail: bool = False

    @property
    def fewest_key(self) -> tuple[int, int, int, int]:
        """The order :func:`~knotloom.knots.weave.best_weave` takes the least of."""
        return (self.regrasps, -self.first, self.cut, self._end)

    @property
    def plan_key(self) -> tuple[int, bool, bool, int, int, int, int]:
        """The order :func:`~knotloom.knots.realisable.candidates` sorts by:
        fewer weaving sequences, then straight passes before polyline ones, a
        polyline pass over its own trail before one under it, fewer strands
        the warp raises to pass under."""
        return (
            self.regrasps,
            self.self_crossing,
            self.under_trail,
            self.passes_under,
            -self.first,
            self.cut,
            self._end,
        )

    @property
    def _end(self) -> int:
        return 0 if self.end == "right" else 1  # the order of weave.ENDS


def cut_ranks(code: Code) -> tuple[CutRank, ...]:
    """The measures of every cut from both ends, right end first.

    The last code's are kept: ``weave --end best`` asks for them twice.
    """
    return _cut_ranks(code)


@lru_cache(maxsize=1)
def _cut_ranks(code: Code) -> tuple[CutRank, ...]:
    n = len(code.labels)
    right = _sweep(code.labels, code.over)
    # cut r read from the left is cut n - r of the reversed code read from the right
    left = _sweep(code.labels[::-1], code.over[::-1])
    out = [CutRank(r, "right", *right[r]) for r in range(n)]
    return tuple(out + [CutRank(r, "left", *left[(n - r) % n]) for r in range(n)])


def _sweep(labels: Sequence[int], over: Sequence[bool]) -> list[tuple[int, int, bool, int, bool]]:
    """(m, first, self-crossing, passes under, under its trail) from the right
    end at every cut."""
    n = len(labels)
    k = n // 2
    seen = [-1] * (k + 1)
    partner = [0] * n
    for p, label in enumerate(labels):
        q = seen[label]
        if q < 0:
            seen[label] = p
        else:
            partner[p], partner[q] = q, p
    size = 2 * n
    sign = [bool(over[u % n]) for u in range(size)]
    # the partner of the passage at u, in the window that holds u as a removal
    back = [u - (u % n - partner[u % n]) % n for u in range(size)]
    highest = _RangeMax(back)
    # the same, where the later passage (the tip's) goes under: -1 never counts
    highest_under = _RangeMax([-1 if sign[u] else b for u, b in enumerate(back)])

    active = [p for p in range(n) if partner[p] < p]
    up = [-1] * size  # the next crossing removed before, after: a linked list
    down = [-1] * size
    for a, b in pairwise(active):
        up[a], down[b] = b, a
    top = active[-1]
    weft = [False] * size
    for a in active:
        weft[a] = down[a] >= 0 and sign[a] != sign[down[a]]
    act = _bits(active, size)
    plain = _bits([a for a in active if not weft[a]], size)  # non-weft: warp or kink
    under = _bits([a for a in active if not weft[a] and not sign[a]], size)

    def run(e: int) -> tuple[int, int]:
        """(first, last) passage of the weaving sequence holding weft passage e."""
        above = plain >> (e + 1)
        t = down[e + (above & -above).bit_length()] if above else top
        h = (plain & ((1 << e) - 1)).bit_length() - 1  # the kink is below e
        return t, up[h]

    def crosses_itself(span: tuple[int, int]) -> bool:
        t, b = span
        return highest(b, t) > b

    def under_itself(span: tuple[int, int]) -> bool:
        t, b = span
        return highest_under(b, t) > b

    def runs_at(es: tuple[int, ...]) -> set[tuple[int, int]]:
        return {run(e) for e in es if e >= 0 and weft[e]}

    def set_weft(e: int, value: bool) -> None:
        nonlocal plain, under
        if weft[e] != value:
            weft[e] = value
            plain ^= 1 << e
            if not sign[e]:
                under ^= 1 << e

    spans: set[tuple[int, int]] = set()
    e = top
    while e >= 0:
        if weft[e]:
            spans.add(run(e))
        e = down[e]
    m = len(spans)
    bad = sum(map(crosses_itself, spans))
    worse = sum(map(under_itself, spans))
    out = []
    for r in range(n):
        flagged = act ^ plain
        if flagged:
            t0, b0 = run(flagged.bit_length() - 1)
            first = ((act >> b0) & ((1 << (t0 - b0 + 1)) - 1)).bit_count()
            passes = (under & ((1 << b0) - 1)).bit_count()
        else:
            first, passes = 0, under.bit_count()
        out.append((m, first, bad > 0, passes, worse > 0))
        if r == n - 1:
            break
        # cut r + 1: passage r leaves the window's front and comes back at its end,
        # where its crossing is now removed first; its partner x is no longer removed
        x = partner[r] if partner[r] > r else partner[r] + n
        y = r + n
        p, q = up[x], down[x]
        pp = up[p] if p >= 0 else -1
        before = runs_at((pp, p, x, q, top))
        act ^= 1 << x
        if not weft[x]:
            plain ^= 1 << x
            if not sign[x]:
                under ^= 1 << x
        weft[x] = False
        if p >= 0:
            down[p] = q
        if q >= 0:
            up[q] = p
        if x == top:
            top = q
        if p >= 0:
            set_weft(p, q >= 0 and sign[p] != sign[q])
        old_top = top  # none when the code has one crossing
        if old_top >= 0:
            up[old_top] = y
        down[y], up[y] = old_top, -1
        top = y
        act |= 1 << y
        weft[y] = old_top >= 0 and sign[y] != sign[old_top]
        if not weft[y]:
            plain |= 1 << y
            if not sign[y]:
                under |= 1 << y
        after = runs_at((pp, p, q, old_top, y))
        m += len(after) - len(before)
        bad += sum(map(crosses_itself, after)) - sum(map(crosses_itself, before))
        worse += sum(map(under_itself, after)) - sum(map(under_itself, before))
    return out


def _bits(positions: Sequence[int], size: int) -> int:
    """The set of positions as an int's bits, built in one pass."""
    buf = bytearray(size // 8 + 1)
    for p in positions:
        buf[p >> 3] |= 1 << (p & 7)
    return int.from_bytes(buf, "little")


class _RangeMax:
    """Maxima over ranges of a fixed list: a sparse table, O(1) a query."""

    def __init__(self, values: list[int]) -> None:
        self.levels = [values]
        width = 1
        while 2 * width <= len(values):
            prev = self.levels[-1]
            self.levels.append(list(map(max, prev[: len(prev) - width], prev[width:])))
            width *= 2

    def __call__(self, lo: int, hi: int) -> int:
        j = (hi - lo + 1).bit_length() - 1
        level = self.levels[j]
        return max(level[lo], level[hi - (1 << j) + 1])
