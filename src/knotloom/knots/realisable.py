"""What a plan can realise of WEAVE's m: every weave, by one pass a sequence.

Each weaving sequence is one pull of the tip: a straight line where its
stretch does not cross itself, else a polyline round rods whose tip passes
over its own trail, or under a stretch of it laid high on a support. Each
crossing laid over first whose under-passage is laid with the warp (Lemma 2
fails there) has its strand laid first raised on a support, and the warp
passes the tip under it (:func:`passes_under`); the re-grasp every stretch
of warp ends with frees the arm, so it costs none. So *m_plan*, the m of the
weave a plan starts from (:func:`candidates`), is WEAVE's *best m*; where
cuts tie on m, the plan takes straight passes before polyline ones, the tip
over its trail before under it, and fewer raised warp strands. A plan takes
the first candidate whose layout makes every weaving sequence by one pass,
so its m is m_plan unless no layout of that candidate does.

>>> from knotloom.knots.notation import read_knot
>>> r = realisable(read_knot("10_57"))  # its one sequence: the tip under its trail
>>> r.best.regrasps, r.plan.regrasps, r.plan.weft_under_trail
(1, 1, ((2,),))
>>> realisable(read_knot("9_40")).to_json()["raised_warp"]
[3]
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import overload

import numpy as np

from knotloom.knots import cuts
from knotloom.knots.canonical import diagram_key
from knotloom.knots.code import Code
from knotloom.knots.weave import ENDS, End, Weave, fewest, weave

__all__ = ["Candidates", "Realisable", "candidates", "passes_under", "realisable"]


def passes_under(w: Weave) -> tuple[int, ...]:
    """The crossings the warp makes by passing the tip under a laid strand, which
    a plan raises on a support (the raised warp): laid over first, their
    under-passage laid with the warp, not drawn by a weft pass (as
    :func:`knotloom.planning.motion.motion` lays them).

    Each pass draws the string from its line's first crossing on, and the last
    pass (of the first sequence removed) on to the tip: in removal order, the
    passages drawn are the weaving sequences' and all before the first one
    ends. A crossing laid over first is removed at its under-passage. So these
    are the crossings removed under, after the first sequence, and warp (or the
    kink), from the fixed end on.

    >>> from knotloom.knots.notation import read_knot
    >>> from knotloom.knots.weave import weave
    >>> passes_under(weave(read_knot("1+ 2+ 1- 3- 2- 3+")))
    (1, 2)
    """
    drawn = 0  # removal steps up to the end of the first weaving sequence
    if w.weaving_sequences:
        drawn = w.removed.index(w.weaving_sequences[0][-1]) + 1
    removed = np.array(w.removed[drawn:], dtype=np.int64)
    under = ~np.array(w.removed_over[drawn:], dtype=bool)
    found = removed[under & ~np.isin(removed, np.array(w.weft, dtype=np.int64))]
    return tuple(found[::-1].tolist())  # the string is laid from the fixed end


@dataclass(frozen=True)
class Candidates(Sequence[Weave]):
    """The weaves a plan tries, in order: the cuts and ends are ranked in one
    sweep, and WEAVE runs at each only when it is first read. A plan lays out
    the first few of a knot's 4k, so the rest are never woven."""

    code: Code
    order: tuple[tuple[int, End], ...]  # (cut, end) of each candidate in turn
    fewest_at: tuple[int, End]  # (cut, end) with the fewest weaving sequences
    _made: dict[int, Weave] = field(default_factory=dict, compare=False, repr=False)

    def __len__(self) -> int:
        return len(self.order)

    @overload
    def __getitem__(self, i: int) -> Weave: ...

    @overload
    def __getitem__(self, i: slice) -> list[Weave]: ...

    def __getitem__(self, i: int | slice) -> Weave | list[Weave]:
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        i = range(len(self.order))[i]  # a negative index counts from the end; IndexError
        if i not in self._made:
            cut, end = self.order[i]
            self._made[i] = weave(self.code, end, cut)
        return self._made[i]

    def fewest(self) -> Weave:
        """:func:`~knotloom.knots.weave.fewest` of every candidate, without
        weaving them all."""
        return self.at(*self.fewest_at)

    def at(self, cut: int, end: End) -> Weave:
        """The candidate at this cut and end."""
        return self[self.order.index((cut, end))]


def candidates(
    code: Code, open_string: bool = False, end: End | None = None, by_diagram: bool = False
) -> Candidates:
    """Cuts and ends in the order a plan tries them.

    Fewer weaving sequences first; then a weave whose sequences are all
    straight before one with a polyline pass (a pull that crosses itself), and
    one whose tip passes over its own trail before one that passes under it;
    then fewer warp crossings (or kink) whose laying passes the tip under a
    raised strand, the longest first sequence, the smallest cut, the right end.
    With ``by_diagram`` the cut is ranked by the cut code's
    :func:`~knotloom.knots.canonical.diagram_key` instead, so the order does
    not depend on where the code started or how it is numbered.
    Every cut is ranked in one sweep (:func:`~knotloom.knots.cuts.cut_ranks`)
    and woven when read (:class:`Candidates`); a code of more than
    :data:`~knotloom.knots.cuts.ALL_CUTS_BUDGET` crossings keeps its cut, as an
    open string does, and its ends are woven to rank them.
    """
    if _own_cut_only(code, open_string) or end is not None:
        ends = (end,) if end is not None else ENDS
        woven = sorted((weave(code, e) for e in ends), key=lambda w: _weave_rank(w, by_diagram))
        least = fewest(woven)
        return Candidates(
            code,
            tuple((w.cut, w.end) for w in woven),
            (least.cut, least.end),
            dict(enumerate(woven)),
        )
    ranks = cuts.cut_ranks(code)
    ranked = sorted(ranks, key=lambda c: c.plan_key)
    if by_diagram:  # the sort is stable: equal keys keep the smaller cut first
        drawn = {cut: diagram_key(code.rotated(cut)) for cut in {c.cut for c in ranked}}
        ranked.sort(key=lambda c: (*c.plan_key[:5], drawn[c.cut], ENDS.index(c.end)))
    fewest_rank = min(ranks, key=lambda c: c.fewest_key)
    return Candidates(
        code, tuple((c.cut, c.end) for c in ranked), (fewest_rank.cut, fewest_rank.end)
    )


def _own_cut_only(code: Code, open_string: bool) -> bool:
    return open_string or code.crossings > cuts.ALL_CUTS_BUDGET


def _weave_rank(w: Weave, by_diagram: bool = False) -> tuple[object, ...]:
    """A woven candidate's :attr:`~knotloom.knots.cuts.CutRank.plan_key`, so
    the order is written once for the sweep and for the woven ends."""
    first = len(w.weaving_sequences[0]) if w.weaving_sequences else 0
    key = cuts.CutRank(
        w.cut,
        w.end,
        w.regrasps,
        first,
        any(w.weft_self_crossings),
        len(passes_under(w)),
        any(w.weft_under_trail),
    ).plan_key
    return (*key[:5], diagram_key(w.code), key[6]) if by_diagram else key


@dataclass(frozen=True)
class Realisable:
    """WEAVE's best weave and the weave a plan starts from."""

    best: Weave
    plan: Weave
    # what may keep m_plan from best m: the cuts left unsearched over the budget
    searched: str = ""

    @cached_property
    def raised(self) -> tuple[int, ...]:
        """The warp crossings laid over first whose strand the plan raises."""
        return passes_under(self.plan)

    def to_json(self) -> dict[str, object]:
        return {
            "m_best": self.best.regrasps,
            "m_plan": self.plan.regrasps,
            "raised_warp": [self.plan.code.user_json(c) for c in self.raised],
            "plan_cut": self.plan.cut,
            "plan_end": self.plan.end,
            "why": self.searched,
        }


def realisable(
    code: Code, open_string: bool = False, ranked: Candidates | None = None
) -> Realisable:
    """WEAVE's best m against what a plan of ``code`` can realise; ``ranked``
    is :func:`candidates` of ``code`` (every cut and end) when already made."""
    searched = ""
    if not open_string and code.crossings > cuts.ALL_CUTS_BUDGET:
        searched = (
            f"only the code's own cut searched: {code.crossings} crossings are over "
            f"the budget of {cuts.ALL_CUTS_BUDGET} for searching every cut"
        )
    if ranked is None and not _own_cut_only(code, open_string):
        ranks = cuts.cut_ranks(code)
        at = min(ranks, key=lambda c: c.plan_key)
        fewer = min(ranks, key=lambda c: c.fewest_key)
        plan = weave(code, at.end, at.cut)
        # a tie on m keeps the weave the plan makes
        same = at.regrasps == fewer.regrasps
        return Realisable(plan if same else weave(code, fewer.end, fewer.cut), plan)
    ranked = candidates(code, open_string) if ranked is None else ranked
    first, best = ranked[0], ranked.fewest()
    return Realisable(first if first.regrasps == best.regrasps else best, first, searched)
