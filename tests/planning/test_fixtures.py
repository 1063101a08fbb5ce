from __future__ import annotations

import itertools

import numpy as np
import pytest

from knotloom import plan, read_knot
from knotloom.knots import table
from knotloom.planning.fixtures import fixtures


@pytest.fixture(scope="module")
def double_coin():  # type: ignore[no-untyped-def]
    return plan(read_knot("double-coin"))


def test_a_rod_inside_every_turn(double_coin) -> None:  # type: ignore[no-untyped-def]
    fix = double_coin.fixtures
    lay = double_coin.layout
    assert fix.rods == lay.bends  # the orthogonal layout turns only at its bends
    path = fix.array
    wrap = 5.0 + lay.diameter / 2
    for f in fix.items:
        if f.kind != "rod":
            continue
        d = np.linalg.norm(path[:, :2] - [f.x, f.y], axis=1)
        # the string touches the rod (at one rod radius plus one string radius)
        # and nowhere comes closer to its axis
        assert d.min() == pytest.approx(wrap, abs=0.05)
        assert d.min() >= wrap - 0.05


def test_supports_hold_the_strands_the_weft_passes_under(double_coin) -> None:  # type: ignore[no-untyped-def]
    fix = double_coin.fixtures
    w = double_coin.layout.weave
    unders = sum(1 for lab, over in w.removal_order if lab in w.weaving_sequences[0] and not over)
    assert fix.supports == 2 * unders == 6  # one hook on either side of each
    pts = fix.array
    for f in fix.items:
        if f.kind == "support":
            # the hook is right under the string: find the string above (x, y)
            a, b = pts[:-1], pts[1:]
            ab = (b - a)[:, :2]
            t = np.clip(((np.array([f.x, f.y]) - a[:, :2]) * ab).sum(1) / (ab * ab).sum(1), 0, 1)
            near = a + t[:, None] * (b - a)
            i = np.argmin(np.linalg.norm(near[:, :2] - [f.x, f.y], axis=1))
            assert np.linalg.norm(near[i, :2] - [f.x, f.y]) < 1e-6
            assert near[i, 2] - f.height == pytest.approx(double_coin.layout.diameter / 2)


def test_a_polyline_pass_corner_rod_stands_above_the_trail_drawn_past_it() -> None:
    # 6_1 as written: the trail runs straight from one corner to the hand, so a
    # corner's rod must top the line's highest point from the corner before on
    p = plan(read_knot("6_1"), end="right")
    lay, fix = p.layout, p.fixtures
    (line,) = lay.weft_lines
    corners = lay.corners(line)
    z = p.shape.array[:, 2]
    rods = {f.vertex: f for f in fix.items if f.kind == "rod"}
    for before, corner in itertools.pairwise(corners[:-1]):
        drawn = z[before : line.last + 1].max()
        assert rods[corner].height >= drawn + 3 * lay.diameter - 1e-9


def test_supports_hold_the_strands_the_warp_passes_under() -> None:
    # 9_46: laid over first at 3 (the kink) and 9; each strand laid first is raised
    p = plan(read_knot("9_46"))
    raised = p.realisable.raised
    code, at = p.layout.weave.code, p.layout.passage_index
    over = {label: at[q] for q, (label, o) in enumerate(code.entries()) if o}
    held = [f for f in p.fixtures.items if f.kind == "support" and f.vertex in
            {over[c] for c in raised}]  # fmt: skip
    assert len(held) == len(raised) == 2 and all(f.walls for f in held)


@pytest.mark.parametrize("name", ["9_42", "9_44", "9_46", "10_133"])
def test_a_raised_warp_hook_stands_away_from_where_its_strand_passes_under(name: str) -> None:
    # 9_44: the strand over 3 passes under 4 one pitch away; a hook set back toward
    # 4 held the strand up there and the tip went under 4 instead of over it
    p = plan(read_knot(name))
    lay, pts = p.layout, p.shape.array
    code, at = lay.weave.code, lay.passage_index
    over = {label: at[q] for q, (label, o) in enumerate(code.entries()) if o}
    unders = {at[q] for q, (_, o) in enumerate(code.entries()) if not o}
    for f in p.fixtures.items:
        if f.kind != "support" or f.vertex not in {over[c] for c in p.realisable.raised}:
            continue
        v = f.vertex
        near = min((v - 1, v + 1), key=lambda u: np.hypot(*(pts[u, :2] - (f.x, f.y))))
        assert near not in unders or all(u in unders for u in (v - 1, v + 1))


def test_a_held_strand_rests_at_its_planned_height_across_the_crossing() -> None:
    """A strand off the weft lines that a weft line passes under rests on two
    hooks, both at the crossing's height where the shape keeps it level, so the
    string between them, where the weft passes under it, is where the shape
    puts it, and beyond them it climbs no steeper than its bound; one on a weft
    line of its own keeps one hook on its line's slope."""
    seen = {"level": 0, "on a line": 0}
    for name in ("double-coin", "7_1", "9_44"):
        p = plan(read_knot(name))
        fix, pts = p.fixtures, p.shape.array
        for v, on_line in p.layout.held.items():
            hooks = [f for f in fix.items if f.kind == "support" and f.vertex == v]
            assert len(hooks) == (1 if on_line else 2)
            seen["on a line"] += on_line
            seen["level"] += v in p.shape.level_holds
            if v in p.shape.level_holds:
                assert not on_line
                for f in hooks:
                    assert f.height + p.layout.diameter / 2 == pytest.approx(pts[v][2])
                # beyond each hook the wrapped string climbs no steeper than the bound
                path, at = fix.array, fix.path_index[v]
                for hook, beyond in ((at - 1, at - 2), (at + 1, at + 2)):
                    rise = abs(path[beyond, 2] - path[hook, 2])
                    run = np.linalg.norm(path[beyond, :2] - path[hook, :2])
                    assert rise <= p.shape.max_slope * run + 1e-6
    assert seen["level"] and seen["on a line"]


def test_the_wrapped_string_is_verified_again(sample: list[table.TableKnot]) -> None:
    for knot in sample[::20]:
        p = plan(read_knot(knot.name))
        assert p.verification.knot_match and p.verification.gauss_match, knot.name
        assert p.fixtures.weft_straight
        assert p.fixtures.min_clearance_mm > 2 * p.layout.diameter
        width, depth = p.fixtures.table_area
        assert width > 0 and depth > 0


def test_a_turn_too_tight_for_the_rod_is_refused() -> None:
    p = plan(read_knot("3_1"))
    with pytest.raises(ValueError, match="too sharp or too short"):
        fixtures(p.shape, rod_diameter=40.0)


@pytest.mark.parametrize("name", ["double-coin", "6_1", "8_4", "9_42"])
def test_a_hold_down_staples_each_lowered_strand_under_its_weft(name: str) -> None:
    """With hold-downs, each strand a weft line passes over that lies on the
    table and is laid before any pass gets one staple: at the crossing, its
    bar across the strand and one play above it, below the weft by more than
    a diameter. A stapled strand cannot ride up, so its neighbours may rise
    and every held strand the bare plan kept level on its hooks stays level;
    the gripper paths still clear everything."""
    held, bare = plan(read_knot(name), hold_downs=True), plan(read_knot(name))
    assert not bare.shape.stapled and not bare.fixtures.hold_downs
    assert set(held.shape.level_holds) >= set(bare.shape.level_holds)
    staples = [f for f in held.fixtures.items if f.kind == "hold-down"]
    lay, pts = held.layout, held.shape.array
    first = min(line.first for line in lay.weft_lines)
    lowered = [u for u in lay.passed_over if u < first and pts[u][2] <= lay.diameter / 2 + 1e-6]
    assert sorted(f.vertex for f in staples) == sorted(lowered) == sorted(held.shape.stapled)
    assert staples
    code, index = lay.weave.code, lay.passage_index
    over = {label: index[p] for p, (label, o) in enumerate(code.entries()) if o}
    under = {index[p]: label for p, (label, o) in enumerate(code.entries()) if not o}
    for f in staples:
        u = f.vertex
        assert (f.x, f.y) == pytest.approx(tuple(pts[u][:2]))
        strand = pts[u + 1][:2] - pts[u - 1][:2]
        bar = np.subtract(*f.legs()[::-1])
        assert abs(float(bar @ strand)) < 1e-6 * np.linalg.norm(strand)  # across it
        # both legs clear the strand; the bar's underside clears its top
        assert np.linalg.norm(bar) / 2 - f.wire / 2 > lay.diameter / 2
        assert f.height - f.wire > lay.diameter
        assert pts[over[under[u]]][2] - lay.diameter / 2 > f.height + lay.diameter
    assert held.motion.clear and held.verified
    assert held.to_json()["fixture_summary"]["hold_downs"] == len(staples)
