"""The MuJoCo scene built from plan files."""

from __future__ import annotations

import copy
import json
import math
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from knotloom import KnotInputError, plan, read_knot, untangle
from knotloom.cli import main
from knotloom.sim.arms import arm_scene
from knotloom.sim.scene import (
    MAX_DURATION_S,
    MAX_PINS,
    MAX_SEGMENT_DIAMETERS,
    MAX_VERTICES,
    chord_resample,
    scene,
)

INJECTION = 'x"><include file="/tmp/evil.xml"/><!--'  # the issue's, in plan.json's knot
Check = Callable[[str], mujoco.MjModel]


@pytest.fixture(scope="module")
def trefoil() -> tuple[dict, dict]:
    p = plan(read_knot("3_1"))
    return p.to_json(), untangle(p.fixtures.array).to_json()


def test_tying_scene_compiles_with_the_planned_fixtures(trefoil: tuple[dict, dict]) -> None:
    plan_json, _ = trefoil
    s = scene(plan_json)
    m = mujoco.MjModel.from_xml_string(s.xml)
    names = [m.geom(i).name for i in range(m.ngeom)]
    rods = [f for f in plan_json["fixtures"] if f["kind"] == "rod"]
    supports = [f for f in plan_json["fixtures"] if f["kind"] == "support"]
    assert sum(n.startswith("rod") and "collar" not in n for n in names) == len(rods)
    assert sum(n.startswith("support") and "wall" not in n for n in names) == len(supports)
    assert [mv.kind for mv in s.moves] == ["settle", "thread", "regrasp", "weave", "settle"]
    # segments of about 2.5 string diameters at most, the whole string's length kept
    assert s.spacing_mm <= MAX_SEGMENT_DIAMETERS * s.diameter_mm + 1e-9
    pts = np.asarray(s.start)
    edges = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert np.allclose(edges, s.spacing_mm, rtol=1e-3)  # after pushing clear of the rods
    assert np.allclose(pts[0], plan_json["string"]["points"][0])
    # the weft part starts clear of the knot: the tail stands above everything laid
    assert pts[len(pts) // 2 :, 2].max() > max(f["height"] for f in plan_json["fixtures"])


def test_untangling_scene_has_pins_and_no_fixtures(trefoil: tuple[dict, dict]) -> None:
    plan_json, undo_json = trefoil
    s = scene(plan_json, "untangle", undo_json)
    m = mujoco.MjModel.from_xml_string(s.xml)
    pins = sum(len(p["rod_path"]) for p in undo_json["pulls"])
    assert m.nmocap == pins + len(undo_json["pulls"])
    assert not any(m.geom(i).name.startswith(("rod", "support")) for i in range(m.ngeom))
    assert s.target is None and "pull" in [mv.kind for mv in s.moves]


def test_bad_plan_files_are_one_clear_error(trefoil: tuple[dict, dict]) -> None:
    plan_json, _ = trefoil
    with pytest.raises(KnotInputError, match=r"knotloom\.plan/1"):
        scene({"schema": "other"})
    with pytest.raises(KnotInputError, match=r"untangle\.json"):
        scene(plan_json, "untangle")
    broken = copy.deepcopy(plan_json)
    broken["string"]["points"][3] = [1.0, math.nan, 0.0]
    with pytest.raises(KnotInputError, match="points"):
        scene(broken)
    broken = copy.deepcopy(plan_json)
    del broken["fixtures"][0]["x"]
    with pytest.raises(KnotInputError, match=r"at \$\.fixtures\[0\]: 'x' is a required"):
        scene(broken)
    none = copy.deepcopy(plan_json)
    none["phases"] = [ph for ph in plan_json["phases"] if ph["kind"] != "weave"]
    with pytest.raises(KnotInputError, match="no weave phase"):
        scene(none)


def test_a_polyline_pass_drives_the_tip_through_its_corners() -> None:
    p = plan(read_knot("8_20"))
    (line,) = p.layout.weft_lines
    assert line.kind == "polyline"
    s = scene(p.to_json())
    (weave,) = (mv for mv in s.moves if mv.kind == "weave")
    way = np.asarray(weave.paths[0][1])
    planned = np.asarray(p.to_json()["weft_lines"][0]["pass"]["waypoints"])  # type: ignore[index]
    assert len(way) == len(planned) - 1 > 2  # from the grasp on, corner to corner
    assert np.allclose(way, planned[1:], atol=1e-3)


def test_with_two_passes_the_tip_drives_the_plan_between_them() -> None:
    p = plan(read_knot("9_49"))  # two straight passes (8_19's is now one polyline)
    assert p.motion.phases[-1].kind == "weave" and p.weave.regrasps == 2
    s = scene(p.to_json())
    kinds = [mv.kind for mv in s.moves]
    assert kinds.count("weave") == 2 and "lay_warp" in kinds
    # the tip ends where the plan's string ends
    last = [mv for mv in s.moves if mv.paths][-1]
    assert np.allclose(last.paths[0][1][-1], p.to_json()["string"]["points"][-1], atol=1e-3)


def test_chord_resample_keeps_every_chord() -> None:
    square = np.array([[0.0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 0]])
    pts = chord_resample(square, 3.0, 12)
    assert np.allclose(np.linalg.norm(np.diff(pts, axis=0), axis=1), 3.0)


def test_without_hands_the_scene_has_no_mocap_body_and_no_keyframe(
    trefoil: tuple[dict, dict],
) -> None:
    with_hands, bare = scene(trefoil[0]), scene(trefoil[0], hands=False)
    m = mujoco.MjModel.from_xml_string(bare.xml)
    assert m.nmocap == 0 and m.nkey == 0
    assert not (m.eq_type == mujoco.mjtEq.mjEQ_CONNECT).any()  # the rope's edges are equalities
    assert mujoco.MjModel.from_xml_string(with_hands.xml).nmocap == 1
    assert bare.moves == with_hands.moves and bare.grasp_vertex == with_hands.grasp_vertex
    assert bare.start == with_hands.start


# --- files from elsewhere are data, never markup (issue 14)


def _fresh(trefoil: tuple[dict, dict]) -> tuple[dict[str, Any], dict[str, Any]]:
    plan_json, undo_json = (json.loads(json.dumps(v)) for v in trefoil)
    return plan_json, undo_json


def _strings(value: object, where: tuple[str | int, ...] = ()) -> Iterator[tuple[str | int, ...]]:
    """Where ``value`` holds a string, as key paths."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _strings(v, (*where, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _strings(v, (*where, i))
    elif isinstance(value, str):
        yield where


def _set(obj: Any, where: tuple[str | int, ...], value: object) -> None:
    for key in where[:-1]:
        obj = obj[key]
    obj[where[-1]] = value


def test_scene_xml_injection_in_knot_field(
    tmp_path: Path, trefoil: tuple[dict, dict], checked_mjcf: Check
) -> None:
    evil = tmp_path / "evil.xml"
    evil.write_text('<mujoco><worldbody><geom name="evil" size="1"/></worldbody></mujoco>')
    plan_json, undo_json = _fresh(trefoil)
    plan_json["knot"] = INJECTION.replace("/tmp/evil.xml", str(evil))
    for s in (scene(plan_json), scene(plan_json, "untangle", undo_json)):
        m = checked_mjcf(s.xml)
        assert ET.fromstring(s.xml).get("model") == f"knotloom {plan_json['knot']}"
        assert "evil" not in [m.geom(i).name for i in range(m.ngeom)]
    # and through the command line: the scene.xml written keeps no include
    d = tmp_path / "plan"
    d.mkdir()
    (d / "plan.json").write_text(json.dumps(plan_json))
    main(["simulate", str(d)])
    m = checked_mjcf((d / "scene-tie.xml").read_text())
    assert "evil" not in [m.geom(i).name for i in range(m.ngeom)]


HOSTILE = st.one_of(
    st.just(INJECTION),
    st.builds(
        lambda a, f, b: f'{a}"><include file="{f}"/><!--{b}',
        st.text(max_size=6),
        st.sampled_from(["/tmp/evil.xml", "../../etc/passwd", "evil.xml", "file:///etc/hosts"]),
        st.text(max_size=6),
    ),
    st.builds(
        lambda a: f"{a}'/></worldbody><include file='/etc/passwd'/><worldbody a='", st.text()
    ),
    st.sampled_from(["\ud800", "\x00", "]]>", "&evil;", "<!DOCTYPE m [<!ENTITY e SYSTEM 'x'>]>"]),
    st.text(st.characters(exclude_categories=()), max_size=40),
)


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(data=st.data())
def test_scene_xml_injection_in_every_string_field(
    trefoil: tuple[dict, dict], checked_mjcf: Check, data: st.DataObject
) -> None:
    plan_json, undo_json = _fresh(trefoil)
    fields = [(plan_json, w) for w in _strings(plan_json)]
    fields += [(undo_json, w) for w in _strings(undo_json)]
    obj, where = data.draw(st.sampled_from(fields), label="field")
    _set(obj, where, data.draw(HOSTILE, label="text"))
    mode = "untangle" if obj is undo_json else data.draw(st.sampled_from(["tie", "untangle"]))
    try:
        s = scene(plan_json, mode, undo_json if mode == "untangle" else None)
    except KnotInputError as error:  # refused: one line, as bad input is
        assert "\n" not in str(error)
        return
    checked_mjcf(s.xml)


@pytest.mark.parametrize("robot", ["scara", "panda"])
def test_arm_scene_xml_injection_in_knot_field(
    trefoil: tuple[dict, dict], checked_mjcf: Check, robot: str
) -> None:
    plan_json, _ = _fresh(trefoil)
    plan_json["knot"] = INJECTION
    a = arm_scene(plan_json, robot)
    checked_mjcf(a.xml)  # the Panda's meshes are files, all inside its model package
    assert ET.fromstring(a.xml).get("model") == f"knotloom {INJECTION} {robot}"


# --- no schema before use: the simulator's own limits, said (issue 14)


def test_a_plan_string_of_10_5_points_is_refused_at_once(trefoil: tuple[dict, dict]) -> None:
    plan_json, _ = _fresh(trefoil)
    a, b = np.array(plan_json["string"]["points"][:2])
    many = a + np.linspace(0, 1, 100_000)[:, None] * (b - a)
    plan_json["string"]["points"] = many.tolist()
    with pytest.raises(KnotInputError, match="100000 items, more than the 10000 allowed"):
        scene(plan_json)
    plan_json["string"]["points"] = many[:: 100_000 // (MAX_VERTICES + 10)].tolist()
    with pytest.raises(KnotInputError, match=f"the simulator takes at most {MAX_VERTICES}"):
        scene(plan_json)


def test_1000_pulls_are_refused_saying_the_limit(trefoil: tuple[dict, dict]) -> None:
    plan_json, undo_json = _fresh(trefoil)
    undo_json["pulls"] = undo_json["pulls"][:1] * 1000
    with pytest.raises(
        KnotInputError, match=r"at \$\.pulls: 1000 items, more than the 100 allowed"
    ):
        scene(plan_json, "untangle", undo_json)


def test_more_pins_than_the_simulator_takes_are_refused(trefoil: tuple[dict, dict]) -> None:
    plan_json, undo_json = _fresh(trefoil)
    pull = undo_json["pulls"][0]
    pull["rod_path"] = [pull["rod_path"][0]] * 6
    undo_json["pulls"] = [pull] * 100
    with pytest.raises(KnotInputError, match=f"100 pulls lower 600 pins; .* at most {MAX_PINS}"):
        scene(plan_json, "untangle", undo_json)


def test_a_run_longer_than_the_simulator_runs_is_refused(trefoil: tuple[dict, dict]) -> None:
    plan_json, undo_json = _fresh(trefoil)
    undo_json["pulls"][0]["pull"]["end"] = [9999.0] * 3  # within 10 m a side, 17 m away
    with pytest.raises(KnotInputError, match=f"at most {MAX_DURATION_S:.0f} s"):
        scene(plan_json, "untangle", undo_json)
