from __future__ import annotations

import numpy as np
import pytest

from knotloom import plan, read_knot
from knotloom.knots import table
from knotloom.planning.fixtures import ARM_THICKNESS, fixtures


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


def _above(pts: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """The point of the polyline ``pts`` nearest ``xy`` seen from above."""
    a, b = pts[:-1], pts[1:]
    ab = (b - a)[:, :2]
    t = np.clip(((xy - a[:, :2]) * ab).sum(1) / (ab * ab).sum(1), 0, 1)
    near = a + t[:, None] * (b - a)
    return near[np.argmin(np.linalg.norm(near[:, :2] - xy, axis=1))]


def test_supports_hold_the_strands_the_weft_passes_under(double_coin) -> None:  # type: ignore[no-untyped-def]
    fix = double_coin.fixtures
    w = double_coin.layout.weave
    r = double_coin.layout.diameter / 2
    unders = sum(1 for lab, over in w.removal_order if lab in w.weaving_sequences[0] and not over)
    up = [f for f in fix.items if f.kind == "support" and f.holds == "up"]
    assert len(up) == unders == 3
    pts = fix.array
    z = double_coin.shape.array[:, 2]
    for f in up:
        assert f.arm is not None
        top = np.asarray(f.arm.top)
        # the post is right under the string, and the string rests on the whole arm,
        # the crossing included, at the shape's heights
        assert np.allclose(top[0], (f.x, f.y, f.height))
        for q in top:
            assert _above(pts, q[:2])[2] - q[2] == pytest.approx(r, abs=1e-6)
        crossing = double_coin.shape.array[f.vertex]
        assert np.allclose(top[1], crossing - (0, 0, r))
        # the weft passes under the arm with room for the tip: its top clears the
        # arm's underside by the planned gap less a diameter and the arm's thickness
        weft = min(
            z[i]
            for i in double_coin.layout.passage_index
            if np.allclose(double_coin.shape.array[i][:2], crossing[:2])
        )
        room = top[1][2] - f.arm.thickness - (weft + r)
        gap = double_coin.shape.vertical_gap_mm
        assert room == pytest.approx(gap - 2 * r - ARM_THICKNESS * 2 * r)
        assert room > 2 * r


def test_supports_hold_down_the_strands_the_weft_passes_over(double_coin) -> None:  # type: ignore[no-untyped-def]
    fix = double_coin.fixtures
    lay = double_coin.layout
    r = lay.diameter / 2
    down = [f for f in fix.items if f.kind == "support" and f.holds == "down"]
    assert len(down) == fix.hold_downs == 2  # the weft passes over 7 and 8
    pts = double_coin.shape.array
    for f in down:
        assert f.arm is not None
        top = np.asarray(f.arm.top)
        under = pts[f.vertex]
        # the arm's lower face lies on the strand, the centreline one radius higher,
        # from half a pitch back to past the crossing; the post stands beside the
        # strand, clear of it and its walls, and level with the arm's first piece
        assert np.allclose(top[-2], under + np.array([0, 0, r + f.arm.thickness]))
        for q in top[1:]:
            assert _above(fix.array, q[:2])[2] + r == pytest.approx(q[2] - f.arm.thickness)
        assert np.allclose(top[0], (f.x, f.y, f.height)) and top[0][2] == top[1][2]
        assert np.linalg.norm(_above(fix.array, top[0][:2])[:2] - top[0][:2]) >= (
            f.radius + f.arm.width / 2
        )
        # off the weft line, and the weft passes over the arm with the gap less a
        # diameter and the arm's thickness to spare
        weft = max(pts[i][2] for i in lay.passage_index if np.allclose(pts[i][:2], under[:2]))
        assert np.hypot(f.x - under[0], f.y - under[1]) > lay.pitch / 2
        room = weft - r - top[-2][2]
        assert room == pytest.approx(double_coin.shape.vertical_gap_mm - 2 * r - f.arm.thickness)


def test_without_hold_downs_only_the_supports_holding_up_stay(double_coin) -> None:  # type: ignore[no-untyped-def]
    fix = fixtures(double_coin.shape, hold_down=False)
    assert fix.hold_downs == 0 and fix.supports == double_coin.fixtures.supports - 2
    assert fix.path == double_coin.fixtures.path


def test_every_sample_plan_keeps_its_passes_clear_of_the_arms(
    sample: list[table.TableKnot],
) -> None:
    for knot in sample[::10]:
        p = plan(read_knot(knot.name))
        assert p.motion.clear, (knot.name, p.motion.collisions)
        pts = p.shape.array
        for f in p.fixtures.items:
            if f.kind != "support":
                continue
            assert f.arm is not None
            # each arm reaches over the crossing it serves, seen from above
            top = np.asarray(f.arm.top)
            a, b = top[:-1, :2], top[1:, :2]
            c = pts[f.vertex][:2]
            t = np.clip(((c - a) * (b - a)).sum(1) / ((b - a) ** 2).sum(1), 0, 1)
            assert np.linalg.norm(a + t[:, None] * (b - a) - c, axis=1).min() < 1e-6, knot.name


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
