from __future__ import annotations

import spherogram
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from knotloom import table
from knotloom.errors import KnotInputError
from knotloom.notation import read_knot
from knotloom.plan import plan


def test_double_coin_plan() -> None:
    p = plan(read_knot("double-coin"))
    j = p.to_json()
    assert j["schema"] == "knotloom.plan/1"
    assert j["weft_lines"][0]["crossings"] == [5, 8, 3, 7, 1]
    assert j["verification"] == p.verification.to_json()
    assert p.verification.knot_match and p.verification.gauss_match
    assert p.verification.chirality == "exact"
    assert len(j["string"]["points"]) == len(p.layout.points)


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
