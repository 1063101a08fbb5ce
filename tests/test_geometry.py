"""The polyline primitives against plain scalar references and brute-force sampling."""

from __future__ import annotations

import itertools
import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from numpy.typing import NDArray

from knotloom.geometry import (
    arc_lengths,
    chord_resample,
    densify,
    direction_at_parameter,
    min_clearance,
    nearest_arc,
    nearest_on_polyline,
    point_along,
    point_at_arc,
    point_at_parameter,
    point_segment_distances,
    segment_distances,
    segment_distances_2d,
)

Array = NDArray[np.float64]
coord = st.floats(-100.0, 100.0, allow_nan=False, allow_infinity=False)


def polylines(dim: int, min_points: int = 2, max_points: int = 8) -> st.SearchStrategy[Array]:
    return st.integers(min_points, max_points).flatmap(
        lambda n: arrays(np.float64, (n, dim), elements=coord)
    )


def points(dim: int) -> st.SearchStrategy[Array]:
    return arrays(np.float64, (dim,), elements=coord)


def _sample(a: Array, b: Array, n: int) -> Array:
    return a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)


def _walk(path: Array, distance: float) -> tuple[Array, int]:
    """The planner's original loop: ``distance`` along ``path``, and the next index."""
    run = 0.0
    for i in range(len(path) - 1):
        step = float(np.linalg.norm(path[i + 1] - path[i]))
        if run + step >= distance:
            return path[i] + (distance - run) / step * (path[i + 1] - path[i]), i + 1
        run += step
    return path[-1], len(path) - 1


@given(polylines(3, min_points=1))
def test_arc_lengths_are_running_sums(pts: Array) -> None:
    s = arc_lengths(pts)
    want = [0.0]
    for a, b in itertools.pairwise(pts):
        want.append(want[-1] + math.dist(a, b))
    assert s.shape == (len(pts),)
    assert np.allclose(s, want, rtol=1e-12, atol=1e-9)


@given(polylines(3), st.floats(-10.0, 1000.0))
def test_point_at_arc_lies_at_that_arc_length(pts: Array, s: float) -> None:
    run = arc_lengths(pts)
    p = point_at_arc(pts, run, s)
    assert p.shape == (3,)
    i = int(np.clip(np.searchsorted(run, s, side="right") - 1, 0, len(pts) - 2))
    if s <= 0:
        assert np.allclose(p, pts[0], atol=1e-9)
    elif s >= run[-1]:
        assert np.allclose(p, pts[-1], atol=1e-9)
    elif run[i + 1] > run[i]:
        t = (s - run[i]) / (run[i + 1] - run[i])
        assert np.allclose(p, pts[i] + t * (pts[i + 1] - pts[i]), atol=1e-9)
    many = point_at_arc(pts, run, np.array([s, s]))
    assert many.shape == (2, 3) and np.array_equal(many[0], p)


@given(polylines(3), st.floats(-10.0, 1000.0))
def test_point_along_matches_the_walk(pts: Array, distance: float) -> None:
    assume(np.all(np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-6))
    p, k = point_along(pts, distance)
    q, j = _walk(pts, distance)
    assert k == j
    assert np.allclose(p, q, atol=1e-9)


@given(polylines(2), st.floats(0.0, 1.0))
def test_point_and_direction_at_a_parameter(pts: Array, share: float) -> None:
    u = share * (len(pts) - 1)
    i = min(math.floor(u), len(pts) - 2)
    t = u - i
    assert np.allclose(point_at_parameter(pts, u), pts[i] + t * (pts[i + 1] - pts[i]), atol=1e-12)
    d = direction_at_parameter(pts, u)
    seg = pts[i + 1] - pts[i]
    length = float(np.linalg.norm(seg))
    if length > 1e-9:
        assert math.isclose(float(np.linalg.norm(d)), 1.0, rel_tol=1e-9)
        assert np.allclose(d * length, seg, atol=1e-9)
    us = np.array([0.0, u, len(pts) - 1.0])
    assert np.allclose(point_at_parameter(pts, us), [pts[0], point_at_parameter(pts, u), pts[-1]])


@given(polylines(2), points(2))
def test_nearest_on_polyline_is_the_nearest_point(pts: Array, p: Array) -> None:
    i, t = nearest_on_polyline(pts, p)
    assert 0 <= i < len(pts) - 1 and 0.0 <= t <= 1.0
    near = pts[i] + t * (pts[i + 1] - pts[i])
    best = float(point_segment_distances(p, pts[:-1], pts[1:]).min())
    assert math.isclose(float(np.linalg.norm(near - p)), best, rel_tol=1e-9, abs_tol=1e-9)
    run = arc_lengths(pts)
    assert math.isclose(nearest_arc(pts, run, p), run[i] + t * (run[i + 1] - run[i]), rel_tol=1e-12)


@given(polylines(3), st.floats(0.5, 50.0))
def test_densify_keeps_every_point_and_cuts_evenly(pts: Array, step: float) -> None:
    dense = densify(pts, step)
    want = [pts[:1]]
    for a, b in itertools.pairwise(pts):  # the planner's original loop
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        want.append(a + np.linspace(0, 1, n + 1)[1:, None] * (b - a))
    assert np.allclose(dense, np.vstack(want), rtol=0, atol=1e-12)
    assert np.all(np.linalg.norm(np.diff(dense, axis=0), axis=1) <= step * (1 + 1e-9))


def test_chord_resample_makes_equal_chords() -> None:
    corner = np.array([[0.0, 0, 0], [10, 0, 0], [10, 10, 0]])
    out = chord_resample(corner, 3.0)
    assert np.allclose(np.linalg.norm(np.diff(out, axis=0), axis=1), 3.0)


@settings(max_examples=200)
@given(points(3), points(3), points(3))
def test_point_segment_distance_against_sampling(x: Array, a: Array, b: Array) -> None:
    d = float(point_segment_distances(x, a, b))
    n = 513
    sampled = float(np.linalg.norm(_sample(a, b, n) - x, axis=1).min())
    assert d <= sampled + 1e-9
    assert sampled - d <= np.linalg.norm(b - a) / (2 * (n - 1)) + 1e-9


@settings(max_examples=200)
@given(points(3), points(3), points(3), points(3))
def test_segment_distance_against_sampling(p0: Array, p1: Array, q0: Array, q1: Array) -> None:
    d = float(segment_distances(p0, p1, q0, q1))
    n = 257
    a, b = _sample(p0, p1, n), _sample(q0, q1, n)
    sampled = float(np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2).min())
    lengths = float(np.linalg.norm(p1 - p0) + np.linalg.norm(q1 - q0))
    slack = 1e-9 + 1e-7 * lengths  # within 1e-7 radians of parallel: 1e-7 of the length
    assert d <= sampled + slack
    assert sampled - d <= lengths / (2 * (n - 1)) + 1e-9
    assert abs(d - float(segment_distances(q1, q0, p1, p0))) <= slack


@given(st.lists(st.tuples(points(3), points(3), points(3), points(3)), min_size=1, max_size=6))
def test_segment_distances_row_by_row(rows: list[tuple[Array, Array, Array, Array]]) -> None:
    p0, p1, q0, q1 = (np.array(c) for c in zip(*rows, strict=True))
    d = segment_distances(p0, p1, q0, q1)
    assert d.shape == (len(rows),)
    one = [float(segment_distances(*r)) for r in rows]
    assert np.allclose(d, one, rtol=1e-12, atol=1e-12)
    assert np.allclose(segment_distances(p0[0], p1[0], q0, q1)[0], d[0])


@given(points(2), points(2), arrays(np.float64, (5, 2, 2), elements=coord))
def test_plane_segment_distances_agree_with_space(p: Array, q: Array, rs: Array) -> None:
    r, s = rs[:, 0], rs[:, 1]
    flat = segment_distances_2d(p, q, r, s)
    slack = 1e-9 + 1e-7 * (np.linalg.norm(q - p) + np.linalg.norm(s - r, axis=1))
    assert np.all(np.abs(flat - segment_distances(p, q, r, s)) <= slack)


def test_plane_segment_distance_is_exactly_zero_at_a_proper_crossing() -> None:
    d = segment_distances_2d(
        np.array([0.1, 0.0]), np.array([0.1, 3.3]), np.array([[-1.7, 1.1]]), np.array([[2.9, 1.3]])
    )
    assert d.tolist() == [0.0]


@given(polylines(2, min_points=4, max_points=7))
def test_min_clearance_against_all_pairs(pts: Array) -> None:
    pairs = [(i, j) for i in range(len(pts) - 1) for j in range(i + 2, len(pts) - 1)]
    assume(len({tuple(p) for p in pts}) == len(pts))  # no vertex twice
    want = min(float(segment_distances(pts[i], pts[i + 1], pts[j], pts[j + 1])) for i, j in pairs)
    got = min_clearance(pts, set())
    assert abs(got - want) <= 1e-9 + 1e-7 * arc_lengths(pts)[-1]
