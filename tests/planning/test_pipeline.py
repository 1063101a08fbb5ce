from __future__ import annotations

import pytest
import spherogram
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from knotloom import KnotInputError, plan, read_knot
from knotloom.knots import table
from knotloom.planning.pipeline import Plan, with_chirality


def test_double_coin_plan() -> None:
    p = plan(read_knot("double-coin"))
    j = p.to_json()
    assert j["schema"] == "knotloom.plan/1"
    assert j["weft_lines"][0]["crossings"] == [5, 8, 3, 7, 1]
    assert j["verification"] == p.verification.to_json()
    assert p.verification.knot_match and p.verification.gauss_match
    assert p.verification.chirality == "exact"
    assert len(j["string"]["points"]) == len(p.fixtures.path) > len(p.layout.points)


def test_sample_plans_verify(sample: list[table.TableKnot]) -> None:
    for knot in sample[::6]:
        p = plan(read_knot(knot.name))
        assert p.verification.knot_match and p.verification.gauss_match, knot.name
        assert p.verification.chirality == "exact"


def test_plain_gauss_codes_verify_up_to_mirror() -> None:
    p = plan(read_knot("1+ 2- 3+ 1- 2+ 3-"))
    assert p.verification.knot_match and p.verification.chirality == "up to mirror"


def test_open_strings_verify_with_their_closure() -> None:
    p = plan(read_knot("1+ 2- 1- 2+"), open_string=True)
    assert p.verification.knot_match


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(3, 14), st.integers(0, 2**31))
def test_random_planar_diagrams_plan_and_verify(crossings: int, seed: int) -> None:
    import random

    random.seed(seed)
    try:
        link = spherogram.random_link(
            crossings, num_components=1, simplify=None, initial_map_gives_link=True
        )
    except spherogram.links.random_links.LinkGenerationError:
        assume(False)
    pd = [list(x) for x in link.PD_code()]
    if not pd:
        return
    p = plan(read_knot(f"pd:{pd}"))
    assert p.verification.knot_match and p.verification.gauss_match


@settings(max_examples=40, deadline=None)
@given(st.sampled_from([k.name for k in table.knots()[:200]]), st.data())
def test_corrupted_codes_fail_cleanly_or_verify(name: str, data: st.DataObject) -> None:
    code = read_knot(name)
    entries = code.entries()
    i = data.draw(st.integers(0, len(entries) - 1))
    j = data.draw(st.integers(0, len(entries) - 1))
    entries[i], entries[j] = entries[j], entries[i]
    text = " ".join(f"{lab}{'+' if o else '-'}" for lab, o in entries)
    try:
        p = plan(read_knot(text))
    except KnotInputError as error:
        assert "\n" not in str(error)
    else:
        assert p.verification.knot_match and p.verification.gauss_match


def test_align_layouts_draw_the_diagram_and_verify(sample: list[table.TableKnot]) -> None:
    from knotloom.layout.realises import drawing_realises

    for knot in sample[::12]:
        p = plan(read_knot(knot.name), method="align")
        lay = p.layout
        assert lay.method == "align"
        assert drawing_realises(lay.diagram, lay.array / lay.pitch, lay.passage_index)
        assert p.verification.knot_match and p.verification.gauss_match, knot.name
    assert plan(read_knot("7_1"), method="align").layout.straight == (True,)


@pytest.mark.slow
def test_every_table_knot_plans_and_verifies_within_the_bound() -> None:
    from knotloom import census

    rows = census.census(jobs=2, chunk=50, work=census.plan_rows)
    assert len(rows) == 12965
    assert all(r.knot_match and r.gauss_match and not r.error for r in rows)
    assert all(r.segments <= r.bound for r in rows)


def test_a_mirrored_curve_of_a_chiral_knot_is_not_called_exact() -> None:
    # 6_1 is chiral, but its knot Floer ranks are those of its mirror image:
    # only the crossing signs of the matching code can fix the chirality
    from knotloom.planning.pipeline import expected_pd
    from knotloom.verify.verdict import verify_curve

    p = plan(read_knot("6_1"))
    assert p.verification.chirality == "exact" and p.verified
    pd, exact = expected_pd(p.knot)
    mirrored = p.shape.array * [1, 1, -1]
    v = verify_curve(mirrored, pd, code=p.layout.weave.code, exact=exact)
    assert v.chirality == "up to mirror" and not v.gauss_match


def test_composite_plain_codes_keep_one_chirality() -> None:
    # a square or granny knot: the summands' chiralities are fixed once, for every cut
    for code in ("1+ 2- 3+ 1- 2+ 3- 4- 5+ 6- 4+ 5- 6+", "1+ 2- 3+ 1- 2+ 3- 4+ 5- 6+ 4- 5+ 6-"):
        for end in ("left", "right", None):
            p = plan(read_knot(code), end=end)
            assert p.verified, (code, end)


def test_a_pass_the_main_layout_cannot_straighten_gets_its_own_configuration() -> None:
    # 10_24 cut as written, removed from the right: the second weaving
    # sequence is straight only in a layout of its own
    p = plan(read_knot("10_24"), end="right")
    assert not p.one_layout
    wanted = [i + 1 for i, s in enumerate(p.layout.straight) if not s]
    assert [c.sequence for c in p.configurations] == wanted
    for c in p.configurations:
        lay = c.fixtures.shape.layout
        assert lay.straight[c.sequence - 1] and lay.points != p.layout.points
        assert c.verification.knot_match and c.verification.gauss_match
        assert c.verification.chirality == "exact"
        assert c.fixtures.weft_straight
    assert p.verified
    j = p.to_json()
    assert [c["sequence"] for c in j["configurations"]] == wanted
    for c, cj in zip(p.configurations, j["configurations"], strict=True):
        assert cj["verification"] == c.verification.to_json()
        assert len(cj["points"]) == len(c.fixtures.path)
        assert cj["weft_line"]["start"] != cj["weft_line"]["end"]


def test_a_pull_under_its_own_trail_is_one_polyline_pass_under_a_held_stretch() -> None:
    # 8_17 as written, from the right: its one sequence's tip passes under its trail at 7
    p = plan(read_knot("8_17"), end="right")
    assert p.weave.weft_under_trail == ((7,),)
    assert p.layout.passable == (True,) and p.layout.weft_lines[0].kind == "polyline"
    assert p.verified and p.motion.clear and p.motion.regrasps == 1
    # the trail's stretch over 7 rests on a support, walls off: the pass draws it along
    code, at = p.layout.weave.code, p.layout.passage_index
    over = next(at[q] for q, (label, o) in enumerate(code.entries()) if label == 7 and o)
    held = [f for f in p.fixtures.items if f.kind == "support" and f.vertex == over]
    assert len(held) == 1 and not held[0].walls
    (line,) = p.layout.weft_lines
    hooks = [f for f in p.fixtures.items if f.kind == "support"]
    walls = {(f.walls, line.first <= f.vertex <= line.last) for f in hooks}
    assert walls == {(True, False), (False, True)}  # walls where the warp rests, none on the pass


def test_a_pull_over_its_own_trail_is_one_polyline_pass() -> None:
    # 12n_844: the first sequence crosses itself at 5, the tip over its trail
    p = plan(read_knot("12n_844"))
    assert p.weave.weft_self_crossings[0] == (5,) and p.weave.weft_under_trail == ((), ())
    assert p.layout.straight == (False, True) and p.layout.passable == (True, True)
    assert [x.kind for x in p.layout.weft_lines] == ["polyline", "straight"]
    assert p.configurations == () and p.one_layout and p.verified and p.motion.clear
    assert p.motion.regrasps == p.realisable.best.regrasps == 2
    j = p.to_json()
    passes = [x["pass"] for x in j["weft_lines"]]
    assert [x["kind"] for x in passes] == ["polyline", "straight"]
    assert len(passes[1]["waypoints"]) == 2 and len(passes[0]["waypoints"]) > 2


def _figures(p: Plan) -> tuple[object, ...]:
    return (p.layout.weave.cut, p.fixtures.table_area, p.fixtures.array.round(3).tobytes())


@pytest.mark.parametrize("name", ["5_2", "6_3", "7_6"])
def test_5_2_by_name_by_pd_code_and_by_dt_code_gets_one_plan(name: str) -> None:
    knot = table.knot(name)
    by_name = plan(read_knot(name))
    for code in ("pd:" + knot.pd, "dt:" + knot.dt):
        again = plan(read_knot(code))
        assert _figures(again) == _figures(by_name), code
        assert again.verified


def test_a_code_beyond_the_table_gets_one_plan_from_any_start_or_direction() -> None:
    # the granny knot, 3_1 # 3_1: the table holds prime knots only
    code = read_knot("1+ 2- 3+ 1- 2+ 3- 4+ 5- 6+ 4- 5+ 6-")
    signed = with_chirality(code)
    one = plan(signed)
    for other in (signed.rotated(5), signed.reversed().rotated(3), signed.turned_over()):
        again = plan(other)
        assert again.fixtures.array.round(3).tobytes() == one.fixtures.array.round(3).tobytes()
        assert again.verified


def test_plan_of_a_big_diagram_lays_out_at_most_the_budget_and_says_what_it_skipped(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from knotloom.planning import pipeline

    assert pipeline.LAYOUT_BUDGET >= 4 * 15  # every candidate of a 15-crossing knot
    # 9_48: the first two candidates' layouts do not make every sequence by one pass
    full = plan(read_knot("9_48"))
    assert full.chosen_by == "candidate 3: every weaving sequence one pass, 1 of them a polyline"
    monkeypatch.setattr(pipeline, "LAYOUT_BUDGET", 2)
    cut = plan(read_knot("9_48"))
    assert cut.chosen_by == (
        "most weaving sequences made by one pass of 2 candidates, "
        "34 more not laid out (the budget of 2 layouts)"
    )
    assert cut.verified


@pytest.mark.parametrize(("knot", "n"), [("7_3", 2), ("8_5", 2), ("8_9", 3)])
def test_a_run_up_blocked_for_a_bodkin_is_planned_from_the_next_candidate_as_good(
    knot: str, n: int
) -> None:
    from knotloom.robots.bodkin import no_bodkin

    p = plan(read_knot(knot))
    assert p.chosen_by.startswith(f"candidate {n}: every weaving sequence straight, and its")
    assert "(candidate 1's not: the string laid before the mouth lies" in p.chosen_by
    assert no_bodkin(p.to_json()) == "" and p.verified and p.motion.regrasps == 1
