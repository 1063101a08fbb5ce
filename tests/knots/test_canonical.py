from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from knotloom.knots import read_knot, table
from knotloom.knots.canonical import canonical, diagram_key, oriented, table_diagram
from knotloom.knots.code import Code


def _rewritten(code: Code, rng: random.Random) -> Code:
    """The same diagram written another way: another start, maybe backwards,
    maybe turned over, the crossings renamed."""
    out = code.rotated(rng.randrange(len(code.labels)))
    out = out.reversed() if rng.random() < 0.5 else out
    out = out.turned_over() if rng.random() < 0.5 else out
    names = rng.sample(range(100, 999), code.crossings)
    hand = out.handedness
    return Code.from_entries(
        [(names[label - 1], over) for label, over in out.entries()],
        handedness={names[j]: h for j, h in enumerate(hand)} if hand else None,
    )


@settings(max_examples=60, deadline=None)
@given(st.sampled_from([k.name for k in table.knots(9)]), st.integers(0, 2**32))
def test_one_diagram_written_any_way_has_one_canonical_key(name: str, seed: int) -> None:
    code = read_knot(name)
    other = _rewritten(code, random.Random(seed))
    assert canonical(other) == canonical(code)
    assert table_diagram(other) == name


def test_a_mirror_image_is_another_diagram_unless_signs_are_unknown() -> None:
    code = read_knot("3_1")
    assert code.handedness is not None
    mirror = Code.from_entries(
        [(label, not over) for label, over in code.entries()],
        handedness={j + 1: -h for j, h in enumerate(code.handedness)},
    )
    assert canonical(mirror) != canonical(code)
    assert table_diagram(mirror) is None  # the table's 3_1 is its own chirality
    assert canonical(mirror, signs=False) == canonical(code, signs=False)


def test_the_key_forgets_numbering_but_not_the_crossings() -> None:
    assert diagram_key(read_knot("7+ 8- 9+ 7- 8+ 9-")) == diagram_key(
        read_knot("1+ 2- 3+ 1- 2+ 3-")
    )
    assert canonical(read_knot("1+ 2- 3+ 1- 2+ 3-")) != canonical(read_knot("1+ 2- 1- 2+"))


def test_oriented_picks_one_way_for_both_directions() -> None:
    code = read_knot("7_6")
    forward, backward = oriented(code), oriented(code.reversed().turned_over())
    cuts = {diagram_key(forward.rotated(i)) for i in range(len(code.labels))}
    assert diagram_key(backward) in cuts


def test_dt_and_pd_codes_of_the_table_draw_its_diagrams() -> None:
    for name in ("5_2", "6_3", "7_6", "8_19"):
        knot = table.knot(name)
        assert table_diagram(read_knot("pd:" + knot.pd)) == name
        assert table_diagram(read_knot("dt:" + knot.dt)) == name
