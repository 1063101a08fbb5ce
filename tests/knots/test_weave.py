from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from knotloom import Code, best_weave, read_knot, weave
from knotloom.knots import table
from knotloom.knots.weave import ENDS, removal_order, remove_naively

DOUBLE_COIN = "1+ 2- 3+ 4- 5+ 6- 2+ 7- 4+ 8- 6+ 1- 7+ 3- 8+ 5-"


@pytest.mark.parametrize(
    ("code", "sequences", "warp", "kink"),
    [
        (DOUBLE_COIN, [[5, 8, 3, 7, 1]], [6, 4], 2),
        ("1+ 2- 3+ 1- 2+ 3-", [[3, 2]], [], 1),
        ("1+ 2- 3+ 4- 2+ 1- 4+ 3-", [[3, 4, 1]], [], 2),
        ("1+ 2- 3+ 4- 4+ 3- 2+ 1-", [[1, 2, 3]], [], 4),
    ],
)
def test_paper_vectors_from_the_right(
    code: str, sequences: list[list[int]], warp: list[int], kink: int
) -> None:
    w = weave(read_knot(code), "right")
    assert w.to_json()["weaving_sequences"] == sequences
    assert w.to_json()["warp"] == warp
    assert w.to_json()["kink"] == kink
    assert w.regrasps == len(sequences) == 1


def test_double_coin_details() -> None:
    w = weave(read_knot(DOUBLE_COIN))
    j = w.to_json()
    assert j["removal_order"] == [
        [5, "-"],
        [8, "+"],
        [3, "-"],
        [7, "+"],
        [1, "-"],
        [6, "+"],
        [4, "+"],
        [2, "+"],
    ]
    assert j["weft"] == [5, 8, 3, 7, 1]
    assert w.naive_regrasps == 6  # five weft crossings and one run of warp
    assert w.lemma2 and w.theorem1
    assert j["weft_self_crossings"] == [[]]


def test_left_end_is_the_right_end_of_the_reversed_code() -> None:
    code = read_knot("8_19")
    reverse = Code.from_entries(list(reversed(code.entries())))
    left, right_of_reverse = weave(code, "left"), weave(reverse, "right")
    relabel = dict(
        zip(
            reverse.labels, (int(u) for u in (reverse.user(x) for x in reverse.labels)), strict=True
        )
    )
    assert [lab for lab, _ in left.removal_order] == [
        relabel[lab] for lab, _ in right_of_reverse.removal_order
    ]
    assert left.regrasps == right_of_reverse.regrasps


def test_user_labels_appear_in_json() -> None:
    j = weave(read_knot("10+ 20- 30+ 10- 20+ 30-")).to_json()
    assert j["weaving_sequences"] == [[30, 20]] and j["kink"] == 10
    assert j["code"][0] == [10, "+"]


def test_a_clasp_at_the_tip_is_reported() -> None:
    # 6_1 as KnotInfo gives it: the weft pass of 5 6 3 4 1 pulls the clasp 5+ 6- ... 6+ 5-
    w = weave(read_knot("6_1"))
    assert w.to_json()["weaving_sequences"] == [[5, 6, 3, 4, 1]]
    assert w.to_json()["weft_self_crossings"] == [[5, 6]]


def test_lemma2_can_fail() -> None:
    # laid from S1, the warp crossing 2 is made over first, then under: a re-grasp
    w = weave(read_knot("1+ 2+ 1- 3- 2- 3+"), "right")
    assert w.warp == (2,) and w.weaving_sequences == ((3,),)
    assert not w.lemma2
    assert weave(read_knot("1+ 2+ 1- 3- 2- 3+"), "left").lemma2


def test_loops_through_loops() -> None:
    w = weave(read_knot("1+ 2- 3- 4+ 1- 2+ 3+ 4-"))
    assert w.loops_through_loops == ((2, 3), (2, 3))


def test_best_weave_searches_cuts_and_ends() -> None:
    code = read_knot("8_19")
    assert weave(code).regrasps == 3
    best = best_weave(code)
    assert best.regrasps == 1 and (best.cut, best.end) == (3, "right")
    assert best.code == code.rotated(3)
    opened = best_weave(code, open_string=True)
    assert opened.cut == 0 and opened.regrasps == min(weave(code, e).regrasps for e in ENDS)


def _descending(entries: list[tuple[int, bool]]) -> bool:
    """Every crossing first met as over (or every first met as under) from S1."""
    first: dict[int, bool] = {}
    for label, over in entries:
        first.setdefault(label, over)
    return len(set(first.values())) <= 1


def _check_theorems(code: Code, end: str, cut: int) -> None:
    w = weave(code, end, cut)  # type: ignore[arg-type]
    assert w.theorem1
    assert [e for e, _ in w.removal_order] == [e for e, _ in remove_naively(w.code, w.end)]
    assert sorted(w.weft + w.warp + (w.kink,)) == list(range(1, code.crossings + 1))
    # Lemma 1: one weaving sequence, made last (removed first): the rest is descending
    if w.regrasps == 1 and w.weft[0] == w.removal_order[0][0]:
        weft = set(w.weft)
        assert _descending([e for e in w.code.entries() if e[0] not in weft])


def test_theorem1_and_lemma1_on_every_table_knot() -> None:
    for knot in table.knots():
        code = read_knot(knot.name)
        for end in ENDS:
            _check_theorems(code, end, 0)


@pytest.mark.slow
def test_theorem1_and_lemma1_on_every_cut_of_every_table_knot() -> None:
    for knot in table.knots():
        code = read_knot(knot.name)
        for cut in range(len(code.labels)):
            for end in ENDS:
                _check_theorems(code, end, cut)


def test_lemma1_needs_the_sequence_at_the_end() -> None:
    # warp crossing 3 is removed before the odd weaving sequence (2): not descending
    code = read_knot("1+ 2- 1- 3- 2+ 3+")
    w = weave(code)
    assert w.removal_order[0] == (3, True) and w.weaving_sequences == ((2,),)
    weft = set(w.weft)
    assert not _descending([e for e in code.entries() if e[0] not in weft])


@settings(max_examples=300, deadline=None)
@given(
    st.integers(1, 16).flatmap(
        lambda k: st.permutations([(lab, o) for lab in range(1, k + 1) for o in (True, False)])
    )
)
def test_linear_removal_matches_the_naive_reference(entries: list[tuple[int, bool]]) -> None:
    code = Code.from_entries(entries)
    for end in ENDS:
        assert [(lab, o) for lab, o, _ in removal_order(code, end)] == remove_naively(code, end)
        _check_theorems(code, end, 0)


def test_weave_of_one_code_of_a_million_crossings_under_10_s() -> None:
    import time

    k = 1_000_001  # T(2, k): 1+ 2- 3+ ... then each with the other sign
    code = Code.from_entries([(i, (i + r) % 2 == 1) for r in range(2) for i in range(1, k + 1)])
    start = time.perf_counter()
    w = weave(code)
    assert time.perf_counter() - start < 10
    assert w.regrasps == 1 and len(w.removal_order) == k and w.kink == 1
