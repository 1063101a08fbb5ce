from __future__ import annotations

import ast
import time

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from knotloom import verify_curve
from knotloom.knots import table
from knotloom.verify import projection
from knotloom.verify.projection import _candidates, _indexed_candidates


def _trefoil(n: int, scale: float = 30.0) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    closed = np.c_[np.sin(t) + 2 * np.sin(2 * t), np.cos(t) - 2 * np.cos(2 * t), -np.sin(3 * t)]
    closed *= scale
    # cut open on the outside of the projection
    i = int(np.argmax(np.hypot(*(closed[:, :2] - closed[:, :2].mean(axis=0)).T)))
    return np.roll(closed, -i - 2, axis=0)[: n - 3]


@settings(max_examples=60, deadline=None)
@given(
    st.integers(3, 400),
    st.integers(0, 2**32 - 1),
    st.booleans(),
    st.floats(0.01, 3.0),
)
def test_spatial_index_finds_the_segment_pairs_all_pairs_find(
    m: int, seed: int, closed: bool, reach: float
) -> None:
    rng = np.random.default_rng(seed)
    walk = np.cumsum(rng.normal(0, reach, (m + 1, 2)), axis=0)
    a, b = walk[:-1], walk[1:]
    lo, hi = np.minimum(a, b) - 1e-9, np.maximum(a, b) + 1e-9
    slow = _candidates(lo, hi, closed)  # under the index's threshold: every pair tested
    fast = _indexed_candidates(lo, hi, closed)
    assert np.array_equal(slow[0], fast[0]) and np.array_equal(slow[1], fast[1])


def test_verify_of_a_curve_of_100000_points_under_10_s() -> None:
    pd = [tuple(x) for x in ast.literal_eval(table.lookup("3_1").pd)]
    curve = _trefoil(100_000)
    assert len(curve) - 1 >= projection._INDEXED
    start = time.perf_counter()
    v = verify_curve(curve, pd, exact=False)
    assert time.perf_counter() - start < 10
    assert v.knot_match and v.crossings == 3
