from __future__ import annotations

import dataclasses
import json
import time

import networkx as nx
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from knotloom import Code
from knotloom.errors import KnotInputError
from knotloom.knots import table
from knotloom.knots.diagram import check_planar, realise
from knotloom.knots.planar import _two_sides, _without_twins, planar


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


@st.composite
def chord_diagrams(draw: st.DrawFn) -> tuple[list[int], list[int]]:
    """Random chords on 2m points, with nests of twins (as twist regions draw)."""
    m = draw(st.integers(0, 12))
    order = draw(st.permutations([c for c in range(m) for _ in (0, 1)]))
    for _ in range(draw(st.integers(0, 3))):  # nest a twin inside a chord
        if order:
            c = draw(st.sampled_from(order))
            a, b = (i for i, x in enumerate(order) if x == c)
            order = [*order[: a + 1], m, *order[a + 1 : b], m, *order[b:]]
            m += 1
    ends: dict[int, list[int]] = {}
    for position, c in enumerate(order):
        ends.setdefault(c, []).append(position)
    pairs = sorted(ends.values())
    return [a for a, _ in pairs], [b for _, b in pairs]


def _bipartite(opens: list[int], closes: list[int]) -> bool:
    g: nx.Graph[int] = nx.Graph()
    g.add_nodes_from(range(len(opens)))
    for c, (a, b) in enumerate(zip(opens, closes, strict=True)):
        for d, (x, y) in enumerate(zip(opens, closes, strict=True)):
            if a < x < b < y:
                g.add_edge(c, d)
    return nx.is_bipartite(g)


@settings(max_examples=300, deadline=None)
@given(chord_diagrams())
def test_chords_without_twins_split_in_two_exactly_when_all_of_them_do(
    chords: tuple[list[int], list[int]],
) -> None:
    opens, closes = chords
    o, c = _without_twins(np.array(opens, dtype=np.int64), np.array(closes, dtype=np.int64))
    assert sorted(np.concatenate((o, c)).tolist()) == list(range(2 * len(o)))
    assert _two_sides(o.tolist(), c.tolist(), 2 * len(o)) == _bipartite(opens, closes)
    assert _two_sides(opens, closes, 2 * len(opens)) == _bipartite(opens, closes)
