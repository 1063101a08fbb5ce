from __future__ import annotations

import ast
import itertools
import json
import math
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import spherogram
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from knotloom import (
    Code,
    KnotInputError,
    StrandsTouch,
    Verification,
    read_curve,
    read_knot,
    verify_curve,
)
from knotloom.errors import KnotloomError
from knotloom.knots import table
from knotloom.knots.code import canonical
from knotloom.knots.floer import knot_floer, knot_floer_homology, mirror_ranks
from knotloom.verify.curves import close_over_the_top
from knotloom.verify.projection import TILTS, curve_code, curve_pd, project_curve
from strategies import curve_files


def pd_of(name: str) -> list[tuple[int, int, int, int]]:
    return [tuple(x) for x in ast.literal_eval(table.lookup(name).pd)]


PD_3_1 = pd_of("3_1")
PD_4_1 = pd_of("4_1")
MIRROR_Z = np.array([1.0, 1.0, -1.0])


def cut_open(closed: np.ndarray, drop: int = 2) -> np.ndarray:
    """Cut a closed sampled curve open at the point farthest from the axis (on the
    outside of the projection), dropping a small arc there."""
    r = np.hypot(*(closed[:, :2] - closed[:, :2].mean(axis=0)).T)
    i = int(np.argmax(r))
    return np.roll(closed, -i - drop, axis=0)[: len(closed) - 2 * drop + 1]


def trefoil(n: int = 240, scale: float = 30.0) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    x = np.sin(t) + 2 * np.sin(2 * t)
    y = np.cos(t) - 2 * np.cos(2 * t)
    return np.c_[x, y, -np.sin(3 * t)] * scale


def figure_eight(n: int = 300, scale: float = 30.0) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = 2 + np.cos(2 * t)
    return np.c_[r * np.cos(3 * t), r * np.sin(3 * t), np.sin(4 * t)] * scale


def torus(p: int, q: int, n: int, scale: float = 40.0) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = 2 + np.cos(q * t)
    return np.c_[r * np.cos(p * t), r * np.sin(p * t), -np.sin(q * t)] * scale


def spiral() -> np.ndarray:
    """An unknotted conical helix: S1 at the bottom centre, the tip at the top rim."""
    s = np.linspace(0, 6 * np.pi, 400)
    return np.c_[(10 + 5 * s) * np.cos(s), (10 + 5 * s) * np.sin(s), 3 * s]


def coil() -> np.ndarray:
    """A helix lying along x whose loops cross in projection: an unknotted string."""
    s = np.linspace(0, 8 * np.pi, 400)
    return np.c_[3 * s - 20 * np.sin(s), 20 * np.cos(s), 20 * np.sin(s)]


def curl() -> np.ndarray:
    """One loop (a kink): a single crossing, still the unknot."""
    s = np.linspace(0, 2 * np.pi, 80)
    return np.c_[10 * s - 30 * np.sin(s), 30 * np.cos(s), 5 * np.sin(s)]


def grid_string(cols: list[int], rows: list[int], scale: int = 10, h: int = 3) -> np.ndarray:
    """The orthogonal drawing of a grid diagram as an integer 3D polyline.

    Column ``cols[k]`` has a vertical from row ``rows[k-1]`` to ``rows[k]``, then a
    horizontal runs along row ``rows[k]``. Verticals pass over horizontals; at each
    crossing both strands have a vertex at exactly the same (x, y): the vertical
    at height ``h``, the horizontal at 0. The string is cut open by removing the
    vertical in the last column (on the outside, with no crossing).
    """
    n = len(cols)
    corners = []
    for k in range(n):
        corners += [(cols[k], rows[k - 1]), (cols[k], rows[k])]
    k0 = 2 * cols.index(n - 1)
    corners = corners[k0 + 1 :] + corners[: k0 + 1]
    segs = list(itertools.pairwise(corners))

    def between(v: int, a: int, b: int) -> bool:
        return min(a, b) < v < max(a, b)

    pts = []
    for a, b in segs:
        vertical = a[0] == b[0]
        if vertical:
            inner = [
                (a[0], p[1])
                for p, q in segs
                if p[1] == q[1] and between(a[0], p[0], q[0]) and between(p[1], a[1], b[1])
            ]
        else:
            inner = [
                (p[0], a[1])
                for p, q in segs
                if p[0] == q[0] and between(a[1], p[1], q[1]) and between(p[0], a[0], b[0])
            ]
        inner.sort(key=lambda c: abs(c[0] - a[0]) + abs(c[1] - a[1]))
        pts.append((a[0] * scale, a[1] * scale, 0))
        pts += [(x * scale, y * scale, h if vertical else 0) for x, y in inner]
    pts.append((corners[-1][0] * scale, corners[-1][1] * scale, 0))
    return np.array(pts, dtype=np.int64)


def grid_code(pts: np.ndarray) -> Code:
    """The signed Gauss code of a grid string, read combinatorially: a crossing is a
    pair of vertices at the same (x, y), the higher one over; the sign comes from
    the directions of the two strands through it."""
    entries = []
    hand = {}
    for i in range(1, len(pts) - 1):
        x, y, z = pts[i]
        same = [j for j in range(1, len(pts) - 1) if j != i and tuple(pts[j][:2]) == (x, y)]
        if not same:
            continue
        j = same[0]
        entries.append(((min(i, j), max(i, j)), bool(z > pts[j][2])))
        if z > pts[j][2]:
            d_over = pts[i + 1][:2] - pts[i - 1][:2]
            d_under = pts[j + 1][:2] - pts[j - 1][:2]
            hand[(min(i, j), max(i, j))] = int(
                np.sign(d_over[0] * d_under[1] - d_over[1] * d_under[0])
            )
    return Code.from_entries(entries, handedness=hand)


GRID_TREFOIL = ([0, 3, 1, 4, 2], [2, 0, 3, 1, 4])


def rotation(angle: float, tilt: float, axis_angle: float) -> np.ndarray:
    """A rotation about z by ``angle`` followed by ``tilt`` about a horizontal axis."""
    c, s = math.cos(angle), math.sin(angle)
    rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    k = np.array([math.cos(axis_angle), math.sin(axis_angle), 0.0])
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    rk = np.eye(3) + math.sin(tilt) * kx + (1 - math.cos(tilt)) * kx @ kx
    return rk @ rz


def same_signed_code(a: Code | None, b: Code | None) -> bool:
    if a is None or b is None:
        return a is b
    return (a.labels, a.over, a.handedness) == (b.labels, b.over, b.handedness)


# --- closure ----------------------------------------------------------------


@pytest.mark.parametrize("make", [lambda: cut_open(trefoil()), spiral, coil, curl])
def test_closure_rises_above_everything(make: Callable[[], np.ndarray]) -> None:
    pts = make()
    closed = close_over_the_top(pts)
    assert np.array_equal(closed[: len(pts)], pts)
    assert not np.array_equal(closed[-1], closed[0])
    extra = closed[len(pts) :]
    assert extra[:, 2].min() > pts[:, 2].max()  # every closure vertex is above the curve
    centre = pts[:, :2].mean(axis=0)
    extent = np.ptp(pts, axis=0).max()
    far = np.hypot(*(extra[1:-1, :2] - centre).T)
    assert far.min() > 3 * extent  # the circle is far away
    # the two rising pieces lean outward: their projections are not points
    assert np.hypot(*(extra[0, :2] - pts[-1, :2])) > 0
    assert np.hypot(*(extra[-1, :2] - pts[0, :2])) > 0


def test_closure_when_both_ends_leave_in_the_same_direction() -> None:
    pts = np.array([[50.0, 0, 0], [0, 0, 5], [0, 20, 0], [50, 1e-9, 2]])
    v = verify_curve(pts, [])
    assert v.knot_match


# --- projection and codes -----------------------------------------------------


def test_the_parametrised_trefoil_is_left_handed() -> None:
    # (sin t + 2 sin 2t, cos t - 2 cos 2t, -sin 3t): every crossing is negative
    code = curve_code(trefoil(), closed=True)
    assert code is not None
    assert code.crossings == 3
    assert code.handedness == (-1, -1, -1)
    mirrored = curve_code(trefoil() * MIRROR_Z, closed=True)
    assert mirrored is not None and mirrored.handedness == (1, 1, 1)


def test_open_trefoil_code() -> None:
    pts = cut_open(trefoil())
    code = curve_code(pts, closed=False)
    assert code is not None
    assert canonical(code) == canonical(read_knot("1+ 2- 3+ 1- 2+ 3-"))


@pytest.mark.parametrize(
    "make",
    [
        lambda: cut_open(trefoil()),
        lambda: cut_open(trefoil()) * MIRROR_Z,
        lambda: cut_open(figure_eight()),
        lambda: cut_open(torus(2, 5, 200)),
        lambda: cut_open(torus(3, 4, 300)),
        spiral,
        coil,
        curl,
        lambda: grid_string(*GRID_TREFOIL),
    ],
)
def test_pd_reads_back_to_the_same_signed_code(make: Callable[[], np.ndarray]) -> None:
    pts = make()
    pd = curve_pd(pts)
    expected = curve_code(close_over_the_top(pts), closed=True)
    if not pd:
        assert expected is None
        return
    assert all(len(x) == 4 for x in pd)
    back = read_knot(f"pd: {pd}")  # knotloom.knots.notation.from_pd
    assert same_signed_code(back, expected)
    link = spherogram.Link([list(x) for x in pd])
    assert len(link.crossings) == len(pd)
    assert sorted(c.sign for c in link.crossings) == sorted(expected.handedness)


def test_a_closed_curve_without_crossings_is_the_unknot() -> None:
    t = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    circle = np.c_[np.cos(t), np.sin(t), 0 * t] * 20
    assert curve_code(circle, closed=True) is None
    assert curve_code(np.vstack([circle, circle[:1]]), closed=True) is None  # repeated end
    assert project_curve(circle, closed=True).pd() == []
    assert knot_floer([]) == {(0, 0): 1}


def test_an_open_pd_is_refused() -> None:
    with pytest.raises(ValueError, match="closed"):
        project_curve(cut_open(trefoil()), closed=False).pd()


# --- invariants -----------------------------------------------------------------


def test_knot_floer_of_the_table() -> None:
    assert knot_floer(PD_3_1) == {(-1, -2): 1, (0, -1): 1, (1, 0): 1}
    assert mirror_ranks(knot_floer(PD_3_1)) == knot_floer(
        [list(x) for x in spherogram.Link(PD_3_1).mirror().PD_code()]
    )
    assert mirror_ranks(knot_floer(PD_4_1)) == knot_floer(PD_4_1)
    hfk = knot_floer_homology(PD_3_1)
    assert (hfk["total_rank"], hfk["seifert_genus"], hfk["tau"]) == (3, 1, 1)


def test_knot_floer_simplifies_kinks() -> None:
    assert knot_floer([(1, 1, 2, 2)]) == {(0, 0): 1}
    assert knot_floer([(1, 2, 2, 1)]) == {(0, 0): 1}


# --- verification ---------------------------------------------------------------


def test_trefoil_matches_the_mirror_of_knotinfo_3_1() -> None:
    # KnotInfo's 3_1 PD code has three positive crossings (tau = 1); the curve has
    # three negative ones, so it is 3_1's mirror, and its mirror curve is 3_1.
    pts = cut_open(trefoil())
    v = verify_curve(pts, PD_3_1)
    assert not v.knot_match and v.mirror and v.chirality == "exact"
    assert v.crossings == 3 and v.gauss_match is None
    assert v.min_separation_mm > 40
    assert "tau -1" in v.invariant
    loose = verify_curve(pts, PD_3_1, exact=False)
    assert loose.knot_match and loose.mirror and loose.chirality == "up to mirror"
    m = verify_curve(pts * MIRROR_Z, PD_3_1)
    assert m.knot_match and not m.mirror
    assert m.invariant == "knot Floer homology: rank 3, genus 1, tau 1"


def test_figure_eight_is_amphicheiral() -> None:
    pts = cut_open(figure_eight())
    for curve in (pts, pts * MIRROR_Z):
        v = verify_curve(curve, PD_4_1)
        assert v.knot_match and not v.mirror
        assert v.crossings == 4
        assert verify_curve(curve, PD_4_1, exact=False).knot_match


def test_trefoil_is_not_the_figure_eight() -> None:
    pts = cut_open(trefoil())
    for exact in (True, False):
        v = verify_curve(pts, PD_4_1, exact=exact)
        assert not v.knot_match and not v.mirror
        assert "expected rank 5, genus 1, tau 0" in v.invariant
    assert not verify_curve(pts, []).knot_match


@pytest.mark.parametrize("make", [spiral, coil, curl])
def test_unknots(make: Callable[[], np.ndarray]) -> None:
    v = verify_curve(make(), [])
    assert v.knot_match and not v.mirror
    assert v.invariant == "knot Floer homology: rank 1, genus 0, tau 0"
    assert not verify_curve(make(), PD_3_1, exact=False).knot_match


def test_spiral_sees_no_crossing() -> None:
    v = verify_curve(spiral(), [])
    assert v.crossings == 0 and math.isinf(v.min_separation_mm)
    assert v.to_json()["min_separation_mm"] is None
    assert v.gauss_match is None
    assert verify_curve(spiral(), [], code=read_knot("1+ 1-")).gauss_match is False


def test_torus_knots() -> None:
    pd = pd_of("5_1")  # T(2, 5)
    v = verify_curve(cut_open(torus(2, 5, 200)), pd, exact=False)
    assert v.knot_match and v.crossings == 5
    v = verify_curve(cut_open(torus(3, 4, 300)), pd_of("8_19"), exact=False)
    assert v.knot_match


def test_gauss_match_up_to_relabelling_only() -> None:
    pts = cut_open(trefoil())
    own = curve_code(pts, closed=False)
    assert own is not None
    relabelled = Code.from_entries([(10 * lab, over) for lab, over in own.entries()])
    assert verify_curve(pts, PD_3_1, code=relabelled, exact=False).gauss_match is True
    rotated = own.rotated(1)
    assert canonical(rotated) != canonical(own)
    assert verify_curve(pts, PD_3_1, code=rotated, exact=False).gauss_match is False
    # handedness is ignored in the comparison
    flipped = Code(own.labels, own.over, own.user_labels, (1, 1, 1))
    assert verify_curve(pts, PD_3_1, code=flipped, exact=False).gauss_match is True
    assert verify_curve(pts, PD_4_1, code=read_knot("4_1")).gauss_match is False


def test_to_json() -> None:
    v = verify_curve(cut_open(trefoil()) * MIRROR_Z, PD_3_1, code=read_knot("3_1"))
    data = v.to_json()
    assert set(data) >= {"knot_match", "invariant", "chirality", "gauss_match"}
    assert data["knot_match"] is True and data["chirality"] == "exact"
    assert isinstance(data["gauss_match"], bool)
    json.dumps(data)
    assert isinstance(v, Verification)
    with pytest.raises(AttributeError):
        v.knot_match = False  # type: ignore[misc]


# --- degenerate input -----------------------------------------------------------


def test_grid_string_with_shared_vertices() -> None:
    pts = grid_string(*GRID_TREFOIL)
    assert pts.dtype.kind == "i"
    expected = grid_code(pts)
    assert expected.crossings == 4
    own = curve_code(pts, closed=False)
    assert same_signed_code(own, expected)
    v = verify_curve(pts, PD_3_1, code=expected, exact=False)
    assert v.knot_match and v.gauss_match is True and v.crossings == 4
    assert v.min_separation_mm == pytest.approx(3.0, rel=1e-2)  # along the tilted view
    # all four crossings are negative: a negative diagram, the left-handed trefoil
    assert expected.handedness == (-1, -1, -1, -1)
    assert v.mirror
    assert verify_curve(pts * MIRROR_Z, PD_3_1).knot_match


@settings(max_examples=25, deadline=None)
@given(
    cols=st.permutations(range(7)),
    rows=st.permutations(range(7)),
    seed=st.integers(0, 2**32 - 1),
)
def test_random_grid_strings(cols: list[int], rows: list[int], seed: int) -> None:
    pts = grid_string(list(cols), list(rows))
    expected = grid_code(pts) if len(pts) > 2 * len(cols) else None
    own = curve_code(pts, closed=False)
    assert same_signed_code(own, expected)
    # a generic perturbation of the same string is the same knot
    noisy = pts + np.random.default_rng(seed).uniform(-1e-3, 1e-3, pts.shape)
    v = verify_curve(pts, curve_pd(noisy), code=expected)
    assert v.knot_match and not v.mirror
    assert v.gauss_match is (None if expected is None else True)


def test_a_vertex_on_a_segment_makes_the_next_tilt_be_tried() -> None:
    pts = cut_open(trefoil())
    first = project_curve(pts, closed=False)
    assert first.direction == TILTS[0]
    c = first.crossings[0]
    seg, t = c.over
    point = pts[seg] + t * (pts[seg + 1] - pts[seg])  # a vertex exactly at the crossing
    bent = np.insert(pts, seg + 1, point, axis=0)
    again = project_curve(bent, closed=False)
    assert again.direction != TILTS[0]
    assert same_signed_code(again.code(), first.code())
    assert verify_curve(bent, PD_3_1, exact=False).knot_match


def frame(direction: tuple[float, float, float]) -> np.ndarray:
    v = np.array(direction) / np.linalg.norm(direction)
    e1 = np.array([1.0, 0, 0]) - v[0] * v
    e1 /= np.linalg.norm(e1)
    return np.vstack([e1, np.cross(v, e1), v])


def test_collinear_overlap_in_the_first_projection() -> None:
    # in the first view, segments 0 and 4 lie on one line at different depths
    seen = np.array(
        [[0, 0, 0], [10, 0, 0], [10, 5, 2], [-5, 5, 3], [-5, 0, 4], [15, 0, 4], [15, -5, 4]]
    )
    pts = seen @ frame(TILTS[0])
    proj = project_curve(pts, closed=False)
    assert proj.direction != TILTS[0]
    assert not proj.touching


def test_a_segment_seen_end_on() -> None:
    v = np.array(TILTS[0]) / np.linalg.norm(TILTS[0])
    pts = np.array([[0, 0, 0], [10, 0, 0], *(np.array([10, 0, 0]) + 5 * v)[None], [20, 5, 5]])
    assert project_curve(pts, closed=False).direction != TILTS[0]


def test_touching_strands_are_reported() -> None:
    pts = np.array([[0, 0, 0], [10, 0, 0], [10, 10, 0], [5, 10, 0], [5, -5, 0], [-5, -5, 3]])
    with pytest.raises(StrandsTouch, match="touch") as info:
        curve_code(pts + 100, closed=False)
    assert info.value.point == pytest.approx((105, 100, 100))
    assert info.value.gap_mm < 1e-9
    with pytest.raises(StrandsTouch):
        curve_pd(pts)
    v = verify_curve(pts, [], code=read_knot("1+ 1-"))
    assert not v.knot_match
    assert "undecided" in v.invariant and "touch" in v.invariant
    assert v.min_separation_mm < 1e-6
    assert v.gauss_match is False


def test_flat_grid_touches_at_every_crossing() -> None:
    v = verify_curve(grid_string(*GRID_TREFOIL, h=0), PD_3_1, exact=False)
    assert not v.knot_match and "undecided" in v.invariant
    assert v.min_separation_mm == 0.0


def test_self_overlapping_curve() -> None:
    pts = np.array([[0, 0, 0], [10, 0, 0], [10, 10, 0], [5, 10, 0], [5, 0, 0], [15, 0, 0]])
    v = verify_curve(pts, [])
    assert not v.knot_match and "touch" in v.invariant


def test_bad_points() -> None:
    for bad in ([[0, 0, 0]], [[0, 0], [1, 1]], [[0, 0, 0], [0, 0, 0]], [[0, 0, math.nan]] * 2):
        with pytest.raises(ValueError):
            verify_curve(np.array(bad, dtype=float), [])
    with pytest.raises(ValueError, match="malformed PD"):
        verify_curve(cut_open(trefoil()), [(1, 2, 3)])


# --- invariance -----------------------------------------------------------------


@settings(max_examples=20, deadline=None)
@given(
    angle=st.floats(0, 2 * math.pi),
    tilt=st.floats(0, math.radians(15)),
    axis=st.floats(0, 2 * math.pi),
    shift=st.tuples(*[st.floats(-1000, 1000)] * 3),
    reflect=st.booleans(),
)
def test_rigid_motions(
    angle: float, tilt: float, axis: float, shift: tuple[float, float, float], reflect: bool
) -> None:
    pts = cut_open(trefoil())
    moved = pts @ rotation(angle, tilt, axis).T + np.array(shift)
    if reflect:
        moved = moved * np.array([-1.0, 1.0, 1.0])
    v = verify_curve(moved, PD_3_1)
    assert v.knot_match is reflect and v.mirror is not reflect
    assert verify_curve(moved, PD_3_1, exact=False).knot_match
    if tilt == 0:
        assert v.crossings == 3
        gap = verify_curve(pts, PD_3_1).min_separation_mm
        assert v.min_separation_mm == pytest.approx(gap, rel=1e-2)  # the view is tilted


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), size=st.floats(1e-9, 0.5))
def test_tiny_perturbations(seed: int, size: float) -> None:
    rng = np.random.default_rng(seed)
    for pts, pd, mirror in (
        (cut_open(trefoil()), PD_3_1, True),
        (cut_open(figure_eight()), PD_4_1, False),
    ):
        noisy = pts + rng.uniform(-size, size, pts.shape)
        v = verify_curve(noisy, pd, code=curve_code(pts, closed=False), exact=False)
        assert v.knot_match and v.mirror is mirror and v.gauss_match


# --- reading curves -------------------------------------------------------------

POINTS = [[0, 0, 0], [10, 0, 1], [10, 10, 0.5]]


@pytest.mark.parametrize(
    ("name", "text"),
    [
        ("a.json", json.dumps(POINTS)),
        ("b.json", json.dumps({"points": POINTS})),
        ("plan.json", json.dumps({"schema": 1, "string": {"points": POINTS, "radius_mm": 2}})),
        ("c.csv", "x,y,z\n0,0,0\n10,0,1\n10,10,0.5\n"),
        ("d.csv", "0, 0, 0\n10, 0, 1\n\n10, 10, 0.5\n"),
        ("e.txt", "0 0 0\n10 0 1\n10 10 0.5\n"),
        ("f.csv", "x,y,z\n0,0,0\n10,0,1\n10,0,1\n10,10,0.5\n"),  # a duplicate is dropped
        ("g", json.dumps(POINTS)),
    ],
)
def test_read_curve(tmp_path: Path, name: str, text: str) -> None:
    path = tmp_path / name
    path.write_text(text)
    pts = read_curve(path)
    assert pts.dtype == np.float64
    assert np.array_equal(pts, np.array(POINTS, dtype=float))


def test_read_a_real_curve(tmp_path: Path) -> None:
    pts = cut_open(trefoil()) * MIRROR_Z
    path = tmp_path / "curve.json"
    path.write_text(json.dumps({"points": pts.tolist()}))
    assert verify_curve(read_curve(path), PD_3_1).knot_match


@pytest.mark.parametrize(
    ("name", "text", "message"),
    [
        ("one.json", "[[0, 0, 0]]", "at least 2"),
        ("same.json", "[[1, 2, 3], [1, 2, 3]]", "distinct"),
        ("text.json", '[[0, 0, 0], [1, "a", 2]]', "not a number"),
        ("bool.json", "[[0, 0, 0], [1, true, 2]]", "not a number"),
        ("two.json", "[[0, 0], [1, 1]]", "three numbers"),
        ("nan.json", "[[0, 0, 0], [1, NaN, 2]]", "NaN is not a finite number"),
        ("broken.json", "[[0, 0, 0], [1, 1", "not valid JSON"),
        ("keys.json", '{"curve": []}', '"points"'),
        ("scalar.json", '{"points": 3}', "list"),
        ("cols.csv", "0,0,0\n1,1\n", "line 2 has 2 columns"),
        ("word.csv", "0,0,0\n1,x,1\n", "line 2 has a value that is not a number"),
        ("nan.csv", "0,0,0\n1,nan,1\n", "not finite"),
        ("empty.csv", "\n\n", "no points"),
        ("header.csv", "x,y,z\n0,0,0\n", "at least 2"),
    ],
)
def test_read_curve_errors(tmp_path: Path, name: str, text: str, message: str) -> None:
    _refused_in_one_line(tmp_path / name, text, message)


def _refused_in_one_line(path: Path, text: str, message: str) -> None:
    path.write_text(text)
    with pytest.raises(KnotInputError, match=message) as info:
        read_curve(path)
    assert "\n" not in str(info.value)


def test_read_curve_missing_file(tmp_path: Path) -> None:
    with pytest.raises(KnotInputError, match="cannot read"):
        read_curve(tmp_path / "nope.json")


@pytest.mark.parametrize(
    ("name", "text", "message"),
    [
        ("big.json", f"[[0, 0, 0], [1, {10**400}, 2]]", r"a number at \[1\]\[1\] is beyond float"),
        ("big.json", "[[0, 0, 0], [1, 1e400, 2]]", "beyond float range"),
        ("digits.json", f"[[0, 0, 0], [1, {'9' * 5000}, 2]]", "more than 4300 digits"),
        ("big.csv", f"0,0,0\n1,{10**400},2\n", "point 2 is not finite"),
        ("deep.json", "[" * 100_000 + "]" * 100_000, "nested more than 64 deep"),
        ("deep.json", '{"points": ' * 100_000, "nested more than 64 deep"),
        ("wide.csv", "0,0,0\n1," + "1" * 200_000 + ",2\n", "not a CSV file of points"),
        ("digits.csv", "0,0,0\n\u0661,2,3\n", "line 2 has a value that is not a number"),
    ],
)
def test_a_curve_file_with_a_coordinate_of_10_to_the_400_or_nested_100000_deep(
    tmp_path: Path, name: str, text: str, message: str
) -> None:
    _refused_in_one_line(tmp_path / name, text, message)


def test_special_files_as_a_curve_file(tmp_path: Path) -> None:
    with pytest.raises(KnotInputError, match="/dev/zero: it is a device, not a regular file"):
        read_curve("/dev/zero")
    fifo = tmp_path / "curve.csv"
    os.mkfifo(fifo)
    with pytest.raises(KnotInputError, match="a FIFO"):
        read_curve(fifo)  # no writer: a blocking open would never return
    with pytest.raises(KnotInputError, match="UTF-16"):
        (tmp_path / "u.csv").write_text("0,0,0\n1,1,1\n", encoding="utf-16")
        read_curve(tmp_path / "u.csv")


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(curve_files())
def test_every_corrupted_curve_file_gives_points_or_one_clear_line(
    tmp_path_factory: pytest.TempPathFactory, file: tuple[str, bytes]
) -> None:
    name, data = file
    path = tmp_path_factory.mktemp("curve") / name
    path.write_bytes(data)
    try:
        points = read_curve(path)
    except KnotloomError as error:
        assert str(error) and "\n" not in str(error) and len(str(error)) < 400
    else:
        assert points.ndim == 2 and points.shape[1] == 3 and len(points) >= 2
        assert np.isfinite(points).all()


def test_over_the_hfk_budget_the_signed_code_is_the_verdict(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from knotloom.knots import floer
    from knotloom.planning import plan
    from knotloom.planning.pipeline import expected_pd

    p = plan(read_knot("5_2"))
    pd, _ = expected_pd(p.knot)
    monkeypatch.setattr(floer, "HFK_BUDGET", 2)
    floer._hfk.cache_clear()
    try:
        v = verify_curve(p.fixtures.array, pd, code=p.layout.weave.code)
        wrong = verify_curve(p.fixtures.array, pd, code=read_knot("4_1"))
        mirror = verify_curve(p.fixtures.array * [1, 1, -1], pd, code=p.layout.weave.code)
    finally:
        floer._hfk.cache_clear()
    assert v.knot_match and v.chirality == "exact"
    assert "skipped: 5 crossings" in v.invariant and "crossing for crossing" in v.invariant
    assert not wrong.knot_match and "undecided" in wrong.invariant
    assert not mirror.knot_match, "every crossing flipped is not the plan's signed code"
