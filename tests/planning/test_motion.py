from __future__ import annotations

import itertools

import numpy as np

from knotloom import plan, read_knot
from knotloom.knots import table


def test_double_coin_phases() -> None:
    p = plan(read_knot("double-coin"))
    m = p.motion
    kinds = [ph.kind for ph in m.phases]
    assert kinds == ["lay_warp", "kink", "lay_warp", "regrasp", "weave"]
    assert m.regrasps == p.weave.regrasps == 1
    assert (m.naive_regrasps, m.one_by_one_regrasps) == (6, 3)
    weave = m.phases[-1]
    a, b = np.asarray(weave.waypoints[0]), np.asarray(weave.waypoints[-1])
    line = p.layout.weft_lines[0]
    assert np.allclose(b, p.fixtures.array[-1])  # the pass ends at the tip
    assert a[2] == b[2]  # level
    assert m.clear
    # the laying phases run along the string from S1, in order, without a gap
    laid = [ph for ph in m.phases if ph.kind in ("lay_warp", "kink")]
    assert laid[0].span[0] == 0
    assert all(x.span[1] == y.span[0] for x, y in itertools.pairwise(laid))
    assert laid[-1].span[1] == p.fixtures.path_index[line.first]


def test_a_laid_strand_passed_under_costs_a_regrasp() -> None:
    p = plan(read_knot("13n_5110"))
    extra = [ph for ph in p.motion.phases if ph.kind == "regrasp" and ph.crossings]
    assert not p.weave.lemma2 and extra
    assert p.motion.regrasps == p.weave.regrasps + len(extra)


def test_up_to_ten_crossings_fixtures_and_motion_verify(sample: list[table.TableKnot]) -> None:
    for knot in [k for k in sample if k.crossings <= 10][::5]:
        p = plan(read_knot(knot.name))
        assert p.verified, knot.name
        assert p.motion.clear, (knot.name, p.motion.collisions)
        assert p.motion.regrasps >= p.weave.regrasps
        assert sum(1 for ph in p.motion.phases if ph.kind == "weave") == p.weave.regrasps
