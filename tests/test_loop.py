from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from knotloom.cli import main
from knotloom.errors import KnotInputError
from knotloom.loop import untangle_closed_loop


def _plan_json(plan_dir: Callable[..., Path], knot: str) -> dict:  # type: ignore[type-arg]
    import json

    out: dict = json.loads((plan_dir(knot) / "plan.json").read_text())  # type: ignore[type-arg]
    return out


def test_a_string_that_shows_no_crossing_is_refused(plan_dir: Callable[..., Path]) -> None:
    plan_json = _plan_json(plan_dir, "3_1")
    straight = [[float(x), 0.0, 2.0] for x in range(0, 400, 10)]
    flat = {**plan_json, "string": {**plan_json["string"], "points": straight}}
    with pytest.raises(KnotInputError, match="no crossing"):
        untangle_closed_loop(flat)


@pytest.mark.parametrize(
    "args",
    [["--closed-loop"], ["--untangle", "--closed-loop", "--noise", "-1"]],
)
def test_bad_closed_loop_options_exit_2_with_one_line(
    args: list[str], plan_dir: Callable[..., Path], capsys: pytest.CaptureFixture[str]
) -> None:
    try:
        code = main(["simulate", str(plan_dir("3_1")), *args])
    except SystemExit as exit_:
        code = int(exit_.code or 0)
    assert code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


@pytest.mark.slow
def test_each_pull_is_planned_from_the_string_as_the_last_pull_left_it(
    plan_dir: Callable[..., Path],
) -> None:
    loop = untangle_closed_loop(_plan_json(plan_dir, "9_49"), seed=0)
    assert len(loop.pulls) >= 2 and loop.pulls[0].planned_from.startswith("9_49")
    for before, after in zip(loop.pulls, loop.pulls[1:], strict=False):
        # what the camera saw, through 0.5 mm of noise, is what the last pull left
        assert after.planned_from == before.run.final_knot
    assert loop.result.regrasps_planned == len(loop.pulls) == len(loop.notes)
