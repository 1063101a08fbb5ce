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
@pytest.mark.parametrize("knot", ["8_19", "8_20"])
def test_knots_of_two_pulls_untangle_when_each_pull_is_planned_from_the_string_as_it_lies(
    knot: str, plan_dir: Callable[..., Path]
) -> None:
    loop = untangle_closed_loop(_plan_json(plan_dir, knot))
    assert loop.success, loop.result.failure
    assert len(loop.pulls) >= 2 and loop.result.final_knot == "0_1"
    assert loop.pulls[0].planned_from.startswith(knot)
