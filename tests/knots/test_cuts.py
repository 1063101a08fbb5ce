from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from knotloom import Code, best_weave, read_knot, weave
from knotloom.knots import cuts, table
from knotloom.knots.cuts import ALL_CUTS_BUDGET, cut_ranks
from knotloom.knots.realisable import candidates, passes_under, realisable
from knotloom.knots.weave import ENDS, fewest


def _brute_force(code: Code) -> dict[tuple[int, str], tuple[int, int, bool, int, bool]]:
    """The five measures of every cut and end, WEAVE run from scratch at each."""
    out = {}
    for cut in range(len(code.labels)):
        for end in ENDS:
            w = weave(code, end, cut)
            first = len(w.weaving_sequences[0]) if w.weaving_sequences else 0
            out[(cut, end)] = (
                w.regrasps,
                first,
                any(w.weft_self_crossings),
                len(passes_under(w)),
                any(w.weft_under_trail),
            )
    return out


def _swept(code: Code) -> dict[tuple[int, str], tuple[int, int, bool, int, bool]]:
    return {
        (c.cut, c.end): (c.regrasps, c.first, c.self_crossing, c.passes_under, c.under_trail)
        for c in cut_ranks(code)
    }


@st.composite
def any_codes(draw: st.DrawFn) -> Code:
    """Gauss codes of 1 to 16 crossings, planar or not: the sweep needs neither."""
    k = draw(st.integers(1, 16))
    order = draw(st.permutations([lab for lab in range(1, k + 1) for _ in (0, 1)]))
    first = {lab: draw(st.booleans()) for lab in range(1, k + 1)}
    seen: set[int] = set()
    entries = []
    for lab in order:
        entries.append((lab, first[lab] if lab not in seen else not first[lab]))
        seen.add(lab)
    return Code.from_entries(entries)


@settings(max_examples=150, deadline=None)
@given(any_codes())
def test_best_cut_without_rerunning_weave_equals_the_brute_force(code: Code) -> None:
    assert _swept(code) == _brute_force(code)


def test_best_cut_without_rerunning_weave_on_a_sample_of_the_table() -> None:
    for knot in table.knots()[::40]:
        code = read_knot(knot.name)
        assert _swept(code) == _brute_force(code), knot.name


@pytest.mark.slow
def test_best_cut_without_rerunning_weave_on_every_table_knot() -> None:
    for knot in table.knots():
        code = read_knot(knot.name)
        assert _swept(code) == _brute_force(code), knot.name


def test_best_weave_and_the_plans_candidates_are_the_brute_forces() -> None:
    for name in ("8_19", "double-coin", "10_132", "12n_242"):
        code = read_knot(name)
        every = [weave(code, end, cut) for cut in range(len(code.labels)) for end in ENDS]
        assert best_weave(code) == fewest(every)
        assert [(w.cut, w.end) for w in candidates(code)] == [
            (w.cut, w.end) for w in sorted(every, key=_plan_rank)
        ]
        r = realisable(code)
        ranked = candidates(code)
        assert r == realisable(code, ranked=ranked)


def _plan_rank(w: object) -> tuple[object, ...]:
    from knotloom.knots.realisable import _weave_rank

    return _weave_rank(w)  # type: ignore[arg-type]


def _torus_2(k: int) -> Code:
    return Code.from_entries([(i, (i + r) % 2 == 1) for r in range(2) for i in range(1, k + 1)])


def test_weave_end_best_of_10000_crossings_ranks_every_cut() -> None:
    code = _torus_2(10_001)
    ranks = cut_ranks(code)
    assert len(ranks) == 2 * len(code.labels)
    # T(2, k) alternates: one weaving sequence at every cut, the kink excepted
    assert {c.regrasps for c in ranks} == {1}
    assert best_weave(code).regrasps == 1


def test_a_code_over_the_all_cuts_budget_keeps_its_cut_and_says_so(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    code = read_knot("8_19")
    monkeypatch.setattr(cuts, "ALL_CUTS_BUDGET", 3)  # read when called
    assert best_weave(code).cut == 0
    r = realisable(code)
    assert r.plan.cut == 0 and r.best.cut == 0
    assert "only the code's own cut searched" in r.searched
    assert "over the budget of 3" in json.dumps(r.to_json())
    assert ALL_CUTS_BUDGET >= 10_000  # weave --end best of 10^4 crossings is in it


def test_weave_end_best_of_10000_crossings_under_10_s_as_a_command(
    capsys: pytest.CaptureFixture[str],
) -> None:
    import time

    from knotloom.cli import main

    text = " ".join(f"{i}{'+' if (i + r) % 2 else '-'}" for r in range(2) for i in range(1, 10_002))
    start = time.perf_counter()
    assert main(["weave", text, "--end", "best"]) == 0
    assert time.perf_counter() - start < 10
    assert "against WEAVE's best m = 1" in capsys.readouterr().out
