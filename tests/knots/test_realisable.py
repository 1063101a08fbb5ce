from __future__ import annotations

import pytest
from hypothesis import given, settings

from knotloom import Code
from knotloom.knots import best_weave, read_knot, table
from knotloom.knots.realisable import candidates, passes_under, realisable
from knotloom.knots.weave import ENDS, Weave, laid_over_first, weave
from knotloom.planning.pipeline import plan

from .test_cuts import any_codes

SMALL = [k.name for k in table.knots() if k.crossings <= 9]


@pytest.mark.parametrize("name", SMALL)
def test_the_plan_starts_from_best_m_straight_first_and_raises_the_fewest(name: str) -> None:
    r = realisable(read_knot(name))
    assert r.best.regrasps == r.plan.regrasps == best_weave(read_knot(name)).regrasps
    assert r.searched == ""
    every = candidates(read_knot(name))
    # at best m: straight passes, then the tip over its own trail, then fewer raised strands
    tied = [w for w in every if w.regrasps == r.plan.regrasps]
    assert not any(r.plan.weft_self_crossings) or all(any(w.weft_self_crossings) for w in tied)
    tied = [w for w in tied if any(w.weft_self_crossings) == any(r.plan.weft_self_crossings)]
    assert not any(r.plan.weft_under_trail) or all(any(w.weft_under_trail) for w in tied)
    tied = [w for w in tied if any(w.weft_under_trail) == any(r.plan.weft_under_trail)]
    assert len(r.raised) == min(len(passes_under(w)) for w in tied)


def test_a_pull_under_its_own_trail_reaches_best_m() -> None:
    # 10_57: every cut with m = 1 pulls a stretch whose tip passes under its trail
    r = realisable(read_knot("10_57"))
    assert (r.best.regrasps, r.plan.regrasps) == (1, 1)
    assert any(r.plan.weft_under_trail)
    assert all(any(w.weft_under_trail) for w in candidates(read_knot("10_57")) if w.regrasps == 1)


def test_a_pull_over_its_own_trail_reaches_best_m() -> None:
    # 8_19: every cut with m = 1 crosses itself; some only with the tip over its trail
    r = realisable(read_knot("8_19"))
    assert (r.best.regrasps, r.plan.regrasps) == (1, 1)
    assert any(r.plan.weft_self_crossings) and not any(r.plan.weft_under_trail)
    over = dict(zip(r.plan.removed, r.plan.removed_over, strict=True))
    assert all(over[c] for s in r.plan.weft_self_crossings for c in s)
    assert r.searched == ""


# knots whose plan raises warp strands (9_40), or none, or has two sequences
@pytest.mark.parametrize("name", ["3_1", "5_2", "7_4", "8_19", "9_26", "9_40", "9_46"])
def test_the_plan_makes_the_re_grasps_counted_from_the_code_alone(name: str) -> None:
    p = plan(read_knot(name))
    assert p.chosen_by.startswith("candidate 1:")  # the first candidate's layout was straight
    r = realisable(read_knot(name))
    assert (p.weave.cut, p.weave.end) == (r.plan.cut, r.plan.end)
    assert p.motion.regrasps == r.plan.regrasps
    assert p.realisable.to_json() == r.to_json()  # from the plan's own candidates
    # each raised strand rests on a support, and the warp passes under it unregrasped
    code, at = p.layout.weave.code, p.layout.passage_index
    held = {f.vertex for f in p.fixtures.items if f.kind == "support"}
    over = {label: at[q] for q, (label, o) in enumerate(code.entries()) if o}
    assert all(over[c] in held for c in r.raised)
    noted = " ".join(ph.note for ph in p.motion.phases if ph.kind in ("lay_warp", "kink"))
    assert all(f" {code.user(c)}" in noted for c in r.raised)
    assert all(not ph.crossings for ph in p.motion.phases if ph.kind == "regrasp")


def test_weave_says_what_a_plan_reaches(capsys: pytest.CaptureFixture[str]) -> None:
    from knotloom.cli import main

    main(["weave", "9_40"])
    out = capsys.readouterr().out.splitlines()
    assert out[-2] == "a plan: m_plan = 2 re-grasps (cut 0, right end), against WEAVE's best m = 2"
    assert out[-1].startswith(
        "its warp passes the tip under the strand laid over first at crossing 3"
    )


def _passes_under_by_definition(w: Weave) -> tuple[int, ...]:
    """Laid from the fixed end: under-passages of crossings laid over first that
    no weft pass draws (each pass from its line's first crossing on, the last
    pass on to the tip)."""
    code, n = w.code, len(w.code.labels)
    along = range(n) if w.end == "right" else range(n - 1, -1, -1)
    string = [(code.labels[p], code.over[p]) for p in along]
    over_first = set(laid_over_first(code, w.end))
    last = {label: i for i, (label, _) in enumerate(string)}
    passes = [
        (last[s[-1]], n - 1 if i == 0 else last[s[0]]) for i, s in enumerate(w.weaving_sequences)
    ]
    return tuple(
        label
        for i, (label, over) in enumerate(string)
        if not over and label in over_first and not any(a <= i <= b for a, b in passes)
    )


@settings(max_examples=100, deadline=None)
@given(any_codes())
def test_passes_under_read_off_the_removal_order_is_its_definition(code: Code) -> None:
    for cut in range(len(code.labels)):
        for end in ENDS:
            w = weave(code, end, cut)
            assert passes_under(w) == _passes_under_by_definition(w)
