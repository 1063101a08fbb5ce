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


def test_a_laid_strand_passed_under_is_raised_and_costs_no_regrasp() -> None:
    p = plan(read_knot("13n_5110"))
    raised = p.realisable.raised
    assert not p.weave.lemma2 and raised
    assert p.motion.regrasps == p.weave.regrasps and p.motion.clear
    code, at = p.layout.weave.code, p.layout.passage_index
    over = {label: at[q] for q, (label, o) in enumerate(code.entries()) if o}
    held = {f.vertex: f for f in p.fixtures.items if f.kind == "support"}
    # each strand laid first rests on a hook with walls, at its planned height
    for c in raised:
        hook = held[over[c]]
        assert hook.walls and 0 < hook.height < p.shape.array[over[c], 2]


def test_up_to_ten_crossings_fixtures_and_motion_verify(sample: list[table.TableKnot]) -> None:
    for knot in [k for k in sample if k.crossings <= 10][::5]:
        p = plan(read_knot(knot.name))
        assert p.verified, knot.name
        assert p.motion.clear, (knot.name, p.motion.collisions)
        assert p.motion.regrasps >= p.weave.regrasps
        assert sum(1 for ph in p.motion.phases if ph.kind == "weave") == p.weave.regrasps


def test_a_polyline_pass_goes_corner_to_corner_over_its_own_trail() -> None:
    import dataclasses

    from knotloom.planning.motion import _collisions

    p = plan(read_knot("11n_15"))  # one polyline line, straight from corner to corner
    (line,) = p.layout.weft_lines
    assert line.kind == "polyline" and p.shape.polyline_lines == (0,)
    (weave,) = (ph for ph in p.motion.phases if ph.kind == "weave")
    assert weave.polyline and not weave.straight
    way = np.asarray(weave.waypoints)
    corners = p.layout.corners(line)
    # from the grasp, through the layout's corners (outside the rods), to the line's end
    assert np.allclose(way[1:-1], p.shape.array[list(corners[1:-1])])
    assert np.allclose(way[-1], p.fixtures.array[p.fixtures.path_index[line.last]])
    assert len(weave.trail) == len(way) and list(weave.trail) == sorted(weave.trail)
    assert p.motion.clear and p.verified
    assert p.weave.regrasps == p.realisable.best.regrasps == 1  # (Lemma 2 adds two here)
    # the same corners with the hand sunk to the table would run into its own trail
    low = dataclasses.replace(weave, waypoints=tuple((x, y, 0.0) for x, y, _ in weave.waypoints))
    found = _collisions(p.fixtures, [low])
    assert any("of a laid strand" in f for f in found)
    j = p.to_json()["weft_lines"][0]["pass"]  # type: ignore[index]
    assert j["kind"] == "polyline" and len(j["waypoints"]) == len(way)
