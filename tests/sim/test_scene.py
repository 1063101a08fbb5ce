"""The MuJoCo scene built from plan files."""

from __future__ import annotations

import copy
import math

import mujoco
import numpy as np
import pytest

from knotloom import KnotInputError, plan, read_knot, untangle
from knotloom.sim.scene import MAX_SEGMENT_DIAMETERS, chord_resample, scene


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
    with pytest.raises(KnotInputError, match="malformed"):
        scene(broken)
    none = copy.deepcopy(plan_json)
    none["phases"] = [ph for ph in plan_json["phases"] if ph["kind"] != "weave"]
    with pytest.raises(KnotInputError, match="no weave phase"):
        scene(none)


def test_with_two_passes_the_tip_drives_the_plan_between_them() -> None:
    p = plan(read_knot("8_19"))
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
