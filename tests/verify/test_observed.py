from __future__ import annotations

import ast
import json
import time
from pathlib import Path

import numpy as np
import pytest

from knotloom import KnotInputError, verify_curve
from knotloom.cli import main
from knotloom.knots import table
from knotloom.verify.observed import observe

PD_3_1 = [tuple(x) for x in ast.literal_eval(table.lookup("3_1").pd)]


def _noisy_trefoil(n: int = 100_000, noise: float = 0.02) -> np.ndarray:
    """KnotInfo's 3_1 (not its mirror), 0.02 mm of noise on each coordinate."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    closed = np.c_[np.sin(t) + 2 * np.sin(2 * t), np.cos(t) - 2 * np.cos(2 * t), np.sin(3 * t)]
    closed *= 30.0
    i = int(np.argmax(np.hypot(*(closed[:, :2] - closed[:, :2].mean(axis=0)).T)))
    curve = np.roll(closed, -i - 2, axis=0)[: n - 3]
    return curve + np.random.default_rng(0).normal(0, noise, curve.shape)


def test_smooth_trefoil_with_noise_is_resampled_at_the_diameter_and_is_3_1() -> None:
    curve = _noisy_trefoil()
    raw = verify_curve(curve, PD_3_1, exact=False)
    assert not raw.knot_match and raw.crossings > 1000  # the noise's zigzags
    start = time.perf_counter()
    seen = verify_curve(curve, PD_3_1, exact=False, diameter=4.0)
    assert time.perf_counter() - start < 10
    assert seen.knot_match and seen.crossings == 3
    assert seen.observed.startswith("resampled 99,997 points to ")
    assert " at 2 mm" in seen.observed and seen.to_json()["observed"] == seen.observed


def test_observed_curve_keeps_its_ends_and_spacing() -> None:
    curve = _noisy_trefoil(20_000)
    seen = observe(curve, 4.0)
    assert np.array_equal(seen.points[0], curve[0]) and np.array_equal(seen.points[-1], curve[-1])
    steps = np.linalg.norm(np.diff(seen.points, axis=0), axis=1)
    assert 1.5 < np.median(steps) < 2.5  # about diameter / 2


def test_a_curve_no_denser_than_the_diameter_is_read_as_given() -> None:
    square = np.array([[0, 0, 0], [50, 0, 1], [50, 50, 0], [0, 50, 1]], dtype=float)
    seen = observe(square, 4.0)
    assert seen.note == "" and np.array_equal(seen.points, square)
    v = verify_curve(square, [], diameter=4.0)
    assert v.observed == "" and "observed" not in v.to_json()


def test_observed_curve_needs_a_positive_diameter() -> None:
    with pytest.raises(KnotInputError, match="diameter"):
        observe(np.zeros((3, 3)) + np.arange(3)[:, None], 0.0)


def test_verify_cli_says_how_it_read_a_noisy_curve_of_100000_points(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "seen.json"
    path.write_text(json.dumps(_noisy_trefoil().tolist()))
    start = time.perf_counter()
    assert main(["verify", str(path), "--knot", "3_1"]) == 0
    assert time.perf_counter() - start < 10
    out = capsys.readouterr().out
    assert " is 3_1" in out and "3 crossings seen (resampled 99,997 points to" in out


def test_untangle_from_a_noisy_curve_of_100000_points_reads_it_at_the_diameter(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "seen.json"
    path.write_text(json.dumps(_noisy_trefoil().tolist()))
    start = time.perf_counter()
    assert main(["untangle", "--from", str(path), "--out", str(tmp_path / "out")]) == 0
    assert time.perf_counter() - start < 10
    out = capsys.readouterr().out
    assert "resampled 99,997 points to" in out and out.count("\n3_1: 1 pull") == 1


def test_the_planners_own_string_is_read_as_given() -> None:
    from knotloom import read_knot
    from knotloom.planning import plan

    for name in ("3_1", "8_19"):
        p = plan(read_knot(name))
        for curve in (p.fixtures.array, p.shape.array):
            seen = observe(curve, 4.0)
            assert seen.note == "" and np.array_equal(seen.points, curve)
