"""The JSON Schemas in knotloom/schemas/ describe every file the commands write.

The files come from the real command line (``knotloom.cli.main``); sim.json is
checked in tests/sim/test_run.py, where the simulations already run, and
trajectory.json in tests/robots/test_robots.py.
"""

from __future__ import annotations

import copy
import json
import math
import time
from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import Any

import pytest
from jsonschema import Draft202012Validator

from knotloom import KnotInputError, plan, read_knot, schema
from knotloom.cli import main
from knotloom.files import load_json
from knotloom.output import read_json
from knotloom.planning.pipeline import Configuration

OPEN = "1+ 2- 3+ 1- 2+ 3-"
PLANS = {"double-coin": [], "3_1": [], "8_19": [], "9_49": [], "open": [OPEN, "--open"]}
NAMES = {
    "plan.json": schema.PLAN,
    "untangle.json": schema.UNTANGLE,
    "weave.json": schema.WEAVE,
    "sim.json": schema.SIM,
    "trajectory.json": schema.TRAJECTORY,
}


@pytest.fixture(scope="module")
def planned(plan_dir: Callable[..., Path]) -> dict[str, Path]:
    """``knotloom plan`` run once per knot: the directory it wrote."""
    return {name: plan_dir(*(args or [name])) for name, args in PLANS.items()}


def _read(path: Path) -> dict[str, Any]:
    value: dict[str, Any] = json.loads(path.read_text())
    return value


@pytest.fixture(scope="module")
def trefoil_plan(planned: dict[str, Path]) -> dict[str, Any]:
    return _read(planned["3_1"] / "plan.json")


def _fails(obj: object) -> str:
    with pytest.raises(KnotInputError) as caught:
        schema.validate(obj)
    message = str(caught.value)
    assert "\n" not in message and message
    return message


# --- the schemas themselves


def test_every_schema_file_is_a_valid_draft_2020_12_schema() -> None:
    folder = resources.files("knotloom").joinpath("schemas")
    files = sorted(p.name for p in folder.iterdir() if p.name.endswith(".json"))
    assert files == sorted(NAMES)
    for file, name in NAMES.items():
        doc = json.loads(folder.joinpath(file).read_text("utf-8"))
        Draft202012Validator.check_schema(doc)
        assert doc["$schema"] == "https://json-schema.org/draft/2020-12/schema"
        assert doc["$id"].endswith(f"/schemas/{file}") and doc["title"] == name
        assert doc["properties"]["schema"] == {
            "const": name,
            "description": "The name of this kind of file.",
        }
        assert doc["additionalProperties"] is False
        assert set(doc["required"]) == set(doc["properties"])
        assert schema.document(name) == doc


def test_document_gives_a_copy_and_refuses_unknown_names() -> None:
    doc = schema.document(schema.PLAN)
    doc["title"] = "changed"
    assert schema.document(schema.PLAN)["title"] == schema.PLAN
    with pytest.raises(KnotInputError, match=r"knotloom\.plan/2"):
        schema.document("knotloom.plan/2")


def test_every_field_is_described() -> None:
    def walk(node: object, where: str) -> None:
        if isinstance(node, dict):
            if node.get("type") == "object":  # an object's own fields, not an if/then part
                for key, sub in node["properties"].items():
                    assert "description" in sub, f"{where}.{key}"
            for value in node.values():
                walk(value, where)
        elif isinstance(node, list):
            for value in node:
                walk(value, where)

    for name in NAMES.values():
        walk(schema.document(name), name)


# --- what the commands write


@pytest.mark.parametrize("name", list(PLANS))
def test_plan_writes_a_valid_plan_and_untangle(planned: dict[str, Path], name: str) -> None:
    plan_json = _read(planned[name] / "plan.json")
    undo_json = _read(planned[name] / "untangle.json")
    schema.validate(plan_json)
    schema.validate(undo_json)
    schema.validate(plan_json["weave"])
    assert plan_json["schema"] == schema.PLAN and undo_json["schema"] == schema.UNTANGLE


def test_9_49_plans_two_straight_weft_passes(planned: dict[str, Path]) -> None:
    plan_json = _read(planned["9_49"] / "plan.json")
    kinds = [p["kind"] for p in plan_json["phases"]]
    assert kinds.count("weave") == 2 and kinds.count("regrasp") == 2
    assert len(plan_json["weave"]["weaving_sequences"]) == 2
    passes = [x["pass"] for x in plan_json["weft_lines"]]
    assert [x["kind"] for x in passes] == ["straight", "straight"]
    assert all(len(x["waypoints"]) == 2 for x in passes)


def test_8_19_plans_one_polyline_weft_pass(planned: dict[str, Path]) -> None:
    plan_json = _read(planned["8_19"] / "plan.json")
    kinds = [p["kind"] for p in plan_json["phases"]]
    assert kinds.count("weave") == 1 and kinds.count("regrasp") == 1
    (line,) = plan_json["weft_lines"]
    assert line["pass"]["kind"] == "polyline" and len(line["pass"]["waypoints"]) > 2
    assert plan_json["layout"]["passable"] == [True] and plan_json["layout"]["straight"] == [False]
    bad = copy.deepcopy(plan_json)
    bad["weft_lines"][0]["pass"]["kind"] = "curved"
    assert "$.weft_lines[0].pass.kind" in _fails(bad)


def test_open_string_plan_has_no_table_name(planned: dict[str, Path]) -> None:
    plan_json = _read(planned["open"] / "plan.json")
    assert plan_json["weave"]["name"] is None and plan_json["knot"] == OPEN


def test_a_configuration_of_its_own_is_described(trefoil_plan: dict[str, Any]) -> None:
    # no knot in the tests needs one, so make one from a real plan's pieces
    p = plan(read_knot("3_1"))
    extra = copy.deepcopy(trefoil_plan)
    extra["configurations"] = [Configuration(1, p.fixtures, p.verification).to_json()]
    extra["one_layout"] = False
    schema.validate(json.loads(json.dumps(extra)))
    del extra["configurations"][0]["weft_line"]["end"]
    assert "$.configurations[0].weft_line" in _fails(extra)


@pytest.mark.parametrize("knot", ["4_1", "7_4"])
def test_untangle_writes_a_valid_file(tmp_path: Path, knot: str) -> None:
    assert main(["untangle", knot, "--out", str(tmp_path)]) == 0
    undo_json = _read(tmp_path / "untangle.json")
    schema.validate(undo_json)
    assert undo_json["untied"] and undo_json["pulls"]


@pytest.mark.parametrize(
    "args",
    [["double-coin"], ["8_19"], ["3_1", "--end", "left"], [OPEN, "--open"], ["a+ b- c+ a- b+ c-"]],
)
def test_weave_json_is_valid(capsys: pytest.CaptureFixture[str], args: list[str]) -> None:
    main(["weave", *args, "--json"])
    out = json.loads(capsys.readouterr().out)
    schema.validate(out)
    assert out["schema"] == schema.WEAVE


def test_letter_labels_are_strings(capsys: pytest.CaptureFixture[str]) -> None:
    main(["weave", "a+ b- c+ a- b+ c-", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert out["code"][0] == ["a", "+"] and isinstance(out["kink"], str)


# --- what they must not accept


def test_a_missing_field_fails(trefoil_plan: dict[str, Any]) -> None:
    bad = copy.deepcopy(trefoil_plan)
    del bad["gripper_clear"]
    message = _fails(bad)
    assert message.startswith("plan file (knotloom.plan/1): at $:") and "gripper_clear" in message


def test_a_renamed_field_fails(trefoil_plan: dict[str, Any]) -> None:
    bad = copy.deepcopy(trefoil_plan)
    bad["layout"]["pitch"] = bad["layout"].pop("pitch_mm")
    message = _fails(bad)
    assert "at $.layout:" in message and "pitch" in message


def test_a_point_with_two_numbers_fails(trefoil_plan: dict[str, Any]) -> None:
    bad = copy.deepcopy(trefoil_plan)
    bad["string"]["points"][3] = bad["string"]["points"][3][:2]
    assert "at $.string.points[3]:" in _fails(bad)
    bad = copy.deepcopy(trefoil_plan)
    bad["phases"][0]["waypoints"][0].append(1.0)
    assert "at $.phases[0].waypoints[0]:" in _fails(bad)


def test_a_string_for_a_number_fails(trefoil_plan: dict[str, Any]) -> None:
    bad = copy.deepcopy(trefoil_plan)
    bad["string"]["diameter"] = "4"
    message = _fails(bad)
    assert "at $.string.diameter:" in message and "'4' is not of type 'number'" in message


def test_an_unknown_phase_kind_fails(trefoil_plan: dict[str, Any]) -> None:
    bad = copy.deepcopy(trefoil_plan)
    bad["phases"][1]["kind"] = "tie_bow"
    assert "at $.phases[1].kind: 'tie_bow' is not one of" in _fails(bad)


def test_keys_of_another_phase_kind_fail(trefoil_plan: dict[str, Any]) -> None:
    bad = copy.deepcopy(trefoil_plan)
    weave_phase = next(p for p in bad["phases"] if p["kind"] == "weave")
    weave_phase["kind"] = "regrasp"
    assert "at $.phases[" in _fails(bad)
    bad = copy.deepcopy(trefoil_plan)
    weave_phase = next(p for p in bad["phases"] if p["kind"] == "weave")
    del weave_phase["direction"]
    assert "'direction' is a required property" in _fails(bad)


def test_a_support_with_a_collar_and_a_rod_without_fail(trefoil_plan: dict[str, Any]) -> None:
    bad = copy.deepcopy(trefoil_plan)
    rod = next(f for f in bad["fixtures"] if f["kind"] == "rod")
    del rod["collar"]
    assert "'collar' is a required property" in _fails(bad)
    bad = copy.deepcopy(trefoil_plan)
    support = next(f for f in bad["fixtures"] if f["kind"] == "support")
    support["collar"] = 0.0
    assert "at $.fixtures[" in _fails(bad)


def test_a_broken_nested_weave_fails_through_its_reference(trefoil_plan: dict[str, Any]) -> None:
    bad = copy.deepcopy(trefoil_plan)
    bad["weave"]["end"] = "middle"
    assert "at $.weave.end: 'middle' is not one of ['left', 'right']" in _fails(bad)
    bad = copy.deepcopy(trefoil_plan)
    bad["weave"]["schema"] = schema.PLAN
    assert "at $.weave.schema:" in _fails(bad)


def test_a_wrong_sign_and_a_bad_verdict_fail(trefoil_plan: dict[str, Any]) -> None:
    bad = copy.deepcopy(trefoil_plan)
    bad["string"]["code"][0][1] = "o"
    assert "at $.string.code[0][1]:" in _fails(bad)
    bad = copy.deepcopy(trefoil_plan)
    bad["verification"]["chirality"] = "mirror"
    assert "at $.verification.chirality:" in _fails(bad)


def test_untangle_and_weave_catch_errors_too(planned: dict[str, Path]) -> None:
    undo = _read(planned["3_1"] / "untangle.json")
    undo["pulls"][0]["vectors"][0]["direction"] = 0
    assert _fails(undo).startswith("untangle file (knotloom.untangle/1): at $.pulls[0].vectors[0]")
    w = _read(planned["3_1"] / "plan.json")["weave"]
    w["warp"] = [1.5]
    assert _fails(w).startswith("weave file (knotloom.weave/1): at $.warp[0]:")


@pytest.mark.parametrize(
    "value", [None, [], "plan", {}, {"schema": "knotloom.plan/2"}, {"schema": ["x"] * 100}]
)
def test_something_that_is_no_knotloom_file_fails(value: object) -> None:
    message = _fails(value)
    assert message.startswith("not a knotloom file:") and len(message) < 200


def test_a_huge_wrong_value_gives_a_short_line(trefoil_plan: dict[str, Any]) -> None:
    bad = copy.deepcopy(trefoil_plan)
    bad["phases"] = {"not": "a list", "points": bad["string"]["points"]}
    message = _fails(bad)
    assert message.startswith("plan file (knotloom.plan/1): at $.phases:") and len(message) < 300


# --- numbers, ranges and sizes (issue 14: no schema before use)


def test_a_nan_or_infinite_number_in_memory_fails(trefoil_plan: dict[str, Any]) -> None:
    for value in (math.nan, math.inf, -math.inf):
        bad = copy.deepcopy(trefoil_plan)
        bad["fixtures"][0]["x"] = value
        assert "at $.fixtures[0].x:" in _fails(bad) and "not a finite number" in _fails(bad)


@pytest.mark.parametrize(
    ("where", "value", "said"),
    [
        (("fixtures", 0, "radius"), 1e300, "greater than the maximum of 1000"),
        (("fixtures", 0, "height"), 1e300, "greater than the maximum of 10000"),
        (("string", "diameter"), "4", "'4' is not of type 'number'"),
        (("string", "diameter"), 0.0, "less than the minimum of 0.1"),
        (("phases", 0, "waypoints", 0, 0), 1e12, "greater than the maximum of 10000"),
    ],
)
def test_a_value_out_of_its_range_fails_saying_the_limit(
    trefoil_plan: dict[str, Any], where: tuple[str | int, ...], value: object, said: str
) -> None:
    bad = copy.deepcopy(trefoil_plan)
    node: Any = bad
    for key in where[:-1]:
        node = node[key]
    node[where[-1]] = value
    assert said in _fails(bad)


def test_a_string_of_10_5_points_fails_at_once_saying_the_limit(
    trefoil_plan: dict[str, Any],
) -> None:
    bad = copy.deepcopy(trefoil_plan)
    bad["string"]["points"] = [[0.01 * i, 0.0, 1.0] for i in range(100_000)]
    start = time.perf_counter()
    message = _fails(bad)
    assert time.perf_counter() - start < 2.0  # the items are not each looked at
    assert "at $.string.points: 100000 items, more than the 10000 allowed" in message


def test_a_rod_path_of_10_000_points_fails(planned: dict[str, Path]) -> None:
    undo = _read(planned["3_1"] / "untangle.json")
    undo["pulls"][0]["rod_path"] = [[1.0, 2.0, 3.0]] * 10_000
    assert "at $.pulls[0].rod_path: 10000 items, more than the 1000 allowed" in _fails(undo)


def test_the_expected_kind_is_checked(trefoil_plan: dict[str, Any]) -> None:
    with pytest.raises(KnotInputError, match=r"expected a knotloom\.untangle/1 file, not "):
        schema.validate(trefoil_plan, expected=schema.UNTANGLE)
    schema.validate(trefoil_plan, expected=schema.PLAN)


# --- reading a file from elsewhere (the loader itself: tests/test_files.py)


def test_a_lone_surrogate_is_refused_so_it_cannot_break_a_write(tmp_path: Path) -> None:
    path = tmp_path / "x.json"
    path.write_text('{"knot": "\\ud800"}')
    with pytest.raises(KnotInputError, match="is not Unicode text"):
        load_json(path, "plan file")


def test_read_names_the_file_and_checks_its_kind(tmp_path: Path, planned: dict[str, Path]) -> None:
    assert read_json(planned["3_1"] / "plan.json", schema.PLAN)["schema"] == schema.PLAN
    with pytest.raises(KnotInputError, match=r"untangle\.json: expected a knotloom\.plan/1"):
        read_json(planned["3_1"] / "untangle.json", schema.PLAN)
