from __future__ import annotations

import dataclasses
import json
import time

from hypothesis import given, settings
from hypothesis import strategies as st

from knotloom import Code
from knotloom.errors import KnotInputError
from knotloom.knots import table
from knotloom.knots.diagram import check_planar, realise
from knotloom.knots.planar import planar


def _networkx_says(code: Code) -> bool:
    """The crossing-wheel graph's planarity test, which realise runs."""
    try:
        realise(dataclasses.replace(code, handedness=None), closed=True)
    except KnotInputError:
        return False
    return True


def _code(signed: list[int]) -> Code:
    return Code.from_entries([(abs(v), v > 0) for v in signed])


@st.composite
def words(draw: st.DrawFn) -> Code:
    """Random double-occurrence words: mostly virtual, some planar."""
    k = draw(st.integers(1, 10))
    order = draw(st.permutations([lab for lab in range(1, k + 1) for _ in (0, 1)]))
    seen: set[int] = set()
    entries = []
    for lab in order:
        entries.append((lab, lab not in seen))
        seen.add(lab)
    return Code.from_entries(entries)


@st.composite
def mutated_table_codes(draw: st.DrawFn) -> Code:
    """A table knot's code with two passages swapped: near-planar words."""
    knot = draw(st.sampled_from(table.knots()))
    signed = json.loads(knot.gauss)
    i = draw(st.integers(0, len(signed) - 1))
    j = draw(st.integers(0, len(signed) - 1))
    signed[i], signed[j] = signed[j], signed[i]
    try:
        return _code(signed)
    except KnotInputError:
        return _code(json.loads(knot.gauss))


@settings(max_examples=200, deadline=None)
@given(st.one_of(words(), mutated_table_codes()))
def test_virtual_knot_refused_in_linear_time_agrees_with_the_graph_test(code: Code) -> None:
    assert planar(code) == _networkx_says(code)


def test_every_table_knot_is_planar() -> None:
    assert all(planar(_code(json.loads(k.gauss))) for k in table.knots())


def test_virtual_knot_of_10000_crossings_refused_in_linear_time() -> None:
    k = 10_001
    torus = [i if (i + r) % 2 else -i for r in range(2) for i in range(1, k + 1)]
    # the smallest virtual word that passes Gauss's evenness, summed on: virtual
    virtual = [1, 2, 3, -1, -2, 4, 5, -3, -4, -5]
    assert not _networkx_says(_code(virtual))
    code = _code(torus + [v + k if v > 0 else v - k for v in virtual])
    start = time.perf_counter()
    assert planar(_code(torus))
    assert not planar(code)
    try:
        check_planar(code)
    except KnotInputError as error:
        assert "no planar realisation (a virtual knot)" in str(error)
    else:
        raise AssertionError("a virtual code was not refused")
    assert time.perf_counter() - start < 10
