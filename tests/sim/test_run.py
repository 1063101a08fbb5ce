"""Runs in MuJoCo, judged by knotloom.verify (small knots: the full batch is slow)."""

from __future__ import annotations

import dataclasses
import json
import math
import time
from pathlib import Path

import mujoco
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from knotloom import plan, read_knot, schema, untangle
from knotloom.cli import main
from knotloom.sim.passes import vertical_gaps
from knotloom.sim.run import segment_distances, simulate
from knotloom.sim.scene import TIMESTEP_S, Scene, scene


def _files(name: str) -> tuple[dict, dict]:
    p = plan(read_knot(name))
    return p.to_json(), untangle(p.fixtures.array).to_json()


@pytest.fixture(scope="module")
def trefoil() -> tuple[dict, dict]:
    return _files("3_1")


def test_trefoil_ties_in_simulation(trefoil: tuple[dict, dict]) -> None:
    s = scene(trefoil[0])
    r = simulate(s)
    assert r.success, r.failure
    assert r.final_knot.startswith("3_1") and r.verification.chirality == "exact"
    assert 0 <= r.max_overlap_mm < s.diameter_mm / 2
    assert all(c.simulated_mm is not None and c.simulated_mm > 0 for c in r.crossings)
    # the tip passes the weft line's crossings, under or over as planned; the warp
    # and the kink stand laid from the start
    weft = {c for line in trefoil[0]["weft_lines"] for c in line["crossings"]}
    passed = {c.label for c in r.crossings if c.at_pass_mm is not None}
    assert passed == weft and all(c.at_pass_mm > 0 for c in r.crossings if c.label in weft)
    # where the weft goes under, the strand is held up on its two hooks (one hook
    # set back on its lower side let it sag to 80 % of the planned gap here)
    under = {lab for lab, sign in trefoil[0]["weave"]["removal_order"] if sign == "-"} & weft
    assert under
    for c in r.crossings:
        if c.label in under:
            assert c.at_pass_mm >= 0.9 * c.planned_mm, (c.label, c.at_pass_mm, c.planned_mm)
    assert r.sim_time_s == pytest.approx(s.duration_s, abs=0.01)
    j = r.to_json()
    assert j["schema"] == "knotloom.sim/1" and j["mode"] == "tie"
    assert len(j["final_points"]) == s.vertices
    assert {"success", "final_knot", "max_overlap_mm", "sim_time_s", "wall_time_s"} <= set(j)
    schema.validate(json.loads(json.dumps(j)))


def test_trefoil_untangles_in_simulation(trefoil: tuple[dict, dict]) -> None:
    r = simulate(scene(trefoil[0], "untangle", trefoil[1]))
    assert r.success, r.failure
    assert r.final_knot == "0_1" and r.mode == "untangle"
    schema.validate(json.loads(json.dumps(r.to_json())))


def test_the_judge_fails_a_run_that_ends_as_another_knot(trefoil: tuple[dict, dict]) -> None:
    s = scene(trefoil[0])
    other = plan(read_knot("4_1")).fixtures.array
    r = simulate(dataclasses.replace(s, target=tuple(map(tuple, other)), knot="4_1"))
    assert not r.success and "not 4_1" in (r.failure or "")
    schema.validate(json.loads(json.dumps(r.to_json())))


def test_ctrl_c_stops_cleanly_with_what_was_reached(
    trefoil: tuple[dict, dict], monkeypatch: pytest.MonkeyPatch
) -> None:
    s = scene(trefoil[0])
    step, calls = mujoco.mj_step, [0]

    def interrupted(m: object, d: object) -> None:
        calls[0] += 1
        if calls[0] > 100:
            raise KeyboardInterrupt
        step(m, d)

    monkeypatch.setattr(mujoco, "mj_step", interrupted)
    r = simulate(s)
    assert r.interrupted and not r.success and "interrupted" in (r.failure or "")
    assert r.sim_time_s == pytest.approx(100 * TIMESTEP_S, abs=1e-6)
    assert len(r.final_points) == s.vertices
    schema.validate(json.loads(json.dumps(r.to_json())))


def test_cli_simulate_writes_scene_and_result(tmp_path: Path) -> None:
    out = tmp_path / "k"
    assert main(["plan", "3_1", "--out", str(out)]) == 0
    assert main(["simulate", str(out), "--render", "--fps", "2"]) == 0
    data = json.loads((out / "sim-tie.json").read_text())
    assert data["success"] and data["mode"] == "tie"
    schema.validate(data)
    assert mujoco.MjModel.from_xml_string((out / "scene-tie.xml").read_text()).nkey == 1
    assert (out / "centreline-tie.png").stat().st_size > 0
    assert len(list((out / "frames-tie").glob("*.png"))) >= 8
    assert (out / "sim-tie.gif").read_bytes()[:3] == b"GIF"
    assert main(["simulate", str(out), "--untangle"]) == 0
    assert json.loads((out / "sim-tie.json").read_text())["mode"] == "tie", "the tie's result stays"
    assert (out / "sim-tie.gif").exists() and not (out / "sim-untangle.gif").exists()
    data = json.loads((out / "sim-untangle.json").read_text())
    assert data["final_knot"] == "0_1"
    schema.validate(data)
    assert data["mode"] == "untangle"


@settings(
    max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    st.recursive(
        st.none() | st.booleans() | st.floats() | st.integers() | st.text(max_size=5),
        lambda inner: (
            st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4)
        ),
        max_leaves=12,
    )
)
def test_corrupted_plan_files_exit_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], value: object
) -> None:
    d = tmp_path / "bad"
    d.mkdir(exist_ok=True)
    (d / "plan.json").write_text(json.dumps(value))
    assert main(["simulate", str(d)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("knotloom: error:")
    assert not list(d.glob("sim-*")) and not list(d.glob("scene-*"))


def test_corrupted_real_plan_exits_2(tmp_path: Path, trefoil: tuple[dict, dict]) -> None:
    plan_json = json.loads(json.dumps(trefoil[0]))
    plan_json["phases"] = [{"kind": "weave", "waypoints": "nowhere"}]
    (tmp_path / "plan.json").write_text(json.dumps(plan_json))
    assert main(["simulate", str(tmp_path)]) == 2
    assert main(["simulate", str(tmp_path / "missing")]) == 2


def test_segment_distances_and_vertical_gaps() -> None:
    a, b = np.array([[0.0, 0, 0]]), np.array([[10.0, 0, 0]])
    c, e = np.array([[5.0, -5, 3]]), np.array([[5.0, 5, 3]])
    assert segment_distances(a, b, c, e).tolist() == [3.0]
    curve = np.array([[0.0, 0, 0], [10, 0, 0], [10, 10, 0], [5, 10, 0], [5, -5, 6]])
    ((x, y, _, _, gap),) = vertical_gaps(curve)
    assert (x, y) == (5.0, 0.0) and gap == pytest.approx(-4.0)


@pytest.mark.parametrize("name", ["double-coin", "7_1", "4_1"])
def test_the_issues_knots_tie_and_untangle(name: str) -> None:
    plan_json, undo_json = _files(name)
    for mode, wanted in (("tie", None), ("untangle", "0_1")):
        r = simulate(scene(plan_json, mode, undo_json))
        assert r.success, f"{name} {mode}: {r.failure}"
        assert r.max_overlap_mm < 2.0
        if wanted:
            assert r.final_knot == wanted
            assert all(c.at_pass_mm is None for c in r.crossings)
        else:
            assert r.verification.knot_match and not r.verification.mirror
        schema.validate(json.loads(json.dumps(r.to_json())))


def test_hold_downs_keep_the_shed_where_the_weft_goes_over(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The double coin's weft goes over two strands laid on the table between
    raised ones; unheld, the taut string lifts the first into its chord and
    the tip passes it at a third of the planned gap, and ``simulate`` says
    what would hold it. Stapled down, both keep 80 % of it as the tip
    passes, and the knot still ties."""
    shares = {}
    for held in (False, True):
        out = tmp_path / f"held-{held}"
        assert main(["plan", "double-coin", *(["--hold-downs"] * held), "--out", str(out)]) == 0
        capsys.readouterr()
        assert main(["simulate", str(out)]) == 0
        said = capsys.readouterr().out
        assert ("plan --hold-downs staples" in said) != held
        assert ('name="holddown' in (out / "scene-tie.xml").read_text()) == held
        plan_json = json.loads((out / "plan.json").read_text())
        r = json.loads((out / "sim-tie.json").read_text())
        assert r["success"], r["failure"]
        removed = plan_json["weave"]["removal_order"]
        over = {str(label) for label, sign in removed if sign == "+"}
        shares[held] = [
            c["at_pass_mm"] / c["planned_mm"]
            for c in r["crossings"]
            if str(c["label"]) in over and c["at_pass_mm"] is not None
        ]
        assert len(shares[held]) == 2
    assert min(shares[False]) < 0.5
    assert min(shares[True]) >= 0.8


@pytest.mark.slow
def test_a_pull_that_stops_taut_pulls_on_once_the_pins_are_out() -> None:
    # 8_19's one pull wraps the string taut round its five pins with the tail
    # still through the cells: it ended as 3_1 until the hand pulled on
    plan_json, undo_json = _files("8_19")
    r = simulate(scene(plan_json, "untangle", undo_json))
    assert r.success and r.final_knot == "0_1", r.failure
    assert any("direction stopped" in e for e in r.events)
    assert any("pulled on" in e and "the pins out" in e for e in r.events)


# --- issue 14: no schema before use, and nothing written outside DIR


def _hostile(plan_json: dict, undo_json: dict, case: str) -> tuple[str, str, list[str]]:
    """The plan.json and untangle.json texts of one of the issue's cases, and
    the simulate options that read them."""
    p, u = json.loads(json.dumps(plan_json)), json.loads(json.dumps(undo_json))
    rod = next(f for f in p["fixtures"] if f["kind"] == "rod")
    args: list[str] = []
    if case == "nan_rod_position":
        rod["x"] = math.nan  # json.dumps writes NaN, as Python's json reads it
    elif case == "infinite_rod_height":
        rod["height"] = math.inf
    elif case == "rod_height_1e999":
        rod["height"] = 1e999
    elif case == "rod_radius_1e300":
        rod["radius"] = 1e300
    elif case == "hold_down_no_taller_than_its_wire":  # MuJoCo's error ran over two lines
        staple = {"kind": "hold-down", "radius": 4.0, "height": 0.75, "heading": 0.0, "wire": 1.5}
        p["fixtures"].append(staple | {"x": rod["x"], "y": rod["y"]})
    elif case == "diameter_as_a_string":
        p["string"]["diameter"] = "4"
    elif case == "waypoint_at_1e12_mm":
        p["phases"][-1]["waypoints"][-1] = [1e12, 0.0, 5.0]
    elif case == "plan_string_of_10_5_points":
        a, b = np.array(p["string"]["points"][:2])
        p["string"]["points"] = (a + np.linspace(0, 1, 100_000)[:, None] * (b - a)).tolist()
    elif case == "1000_pulls":
        u["pulls"] = u["pulls"][:1] * 1000
        args = ["--untangle"]
    elif case == "rod_path_of_10_000_points":
        u["pulls"][0]["rod_path"] = [u["pulls"][0]["rod_path"][0]] * 10_000
        args = ["--untangle"]
    plan_text, undo_text = json.dumps(p), json.dumps(u)
    if case == "json_nested_100_000_deep":
        undo_text = "[" * 100_000 + "]" * 100_000
        args = ["--untangle"]
    return plan_text, undo_text, args


CASES = [
    "nan_rod_position",
    "infinite_rod_height",
    "rod_height_1e999",
    "rod_radius_1e300",
    "hold_down_no_taller_than_its_wire",
    "diameter_as_a_string",
    "waypoint_at_1e12_mm",
    "plan_string_of_10_5_points",
    "1000_pulls",
    "rod_path_of_10_000_points",
    "json_nested_100_000_deep",
]


@pytest.mark.parametrize("case", CASES)
def test_hostile_plan_files_exit_2_at_once_with_nothing_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], trefoil: tuple[dict, dict], case: str
) -> None:
    schema.validate(json.loads(json.dumps(trefoil[0])))  # jsonschema imported: not timed
    plan_text, undo_text, args = _hostile(*trefoil, case)
    (tmp_path / "plan.json").write_text(plan_text)
    (tmp_path / "untangle.json").write_text(undo_text)
    before = sorted(tmp_path.iterdir())
    start = time.process_time()  # this process's own time: the shared machine's load aside
    assert main(["simulate", str(tmp_path), *args]) == 2
    seconds = time.process_time() - start
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("knotloom: error:"), err
    # a guard against the hangs (past 120 s), not a speed figure: the 10^5-point
    # case took 1.3 s of CPU beside a census on the 2 cores
    assert seconds < 10.0, f"{case}: {seconds:.2f} s"
    assert sorted(tmp_path.iterdir()) == before


@pytest.mark.parametrize("case", ["nan_rod_position", "rod_radius_1e300", "waypoint_at_1e12_mm"])
def test_hostile_plan_files_for_trajectory_exit_2_with_nothing_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], trefoil: tuple[dict, dict], case: str
) -> None:
    plan_text, _, _ = _hostile(*trefoil, case)
    (tmp_path / "plan.json").write_text(plan_text)
    assert main(["trajectory", str(tmp_path), "--robot", "scara"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "plan.json" in err
    assert [p.name for p in tmp_path.iterdir()] == ["plan.json"]


def _unstable(s: Scene) -> Scene:
    """``s`` a few steps long, with a gravity MuJoCo warns about at its first step."""
    xml = s.xml.replace('gravity="0 0 -9.81"', 'gravity="0 0 -1e30"')
    assert xml != s.xml
    return dataclasses.replace(s, xml=xml, moves=s.moves[:1])


def test_mujoco_log_is_not_written_outside_dir_by_simulate(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    trefoil: tuple[dict, dict],
) -> None:
    d, cwd = tmp_path / "plan", tmp_path / "cwd"
    d.mkdir()
    cwd.mkdir()
    (d / "plan.json").write_text(json.dumps(trefoil[0]))
    monkeypatch.chdir(cwd)
    import knotloom.sim as sim

    real = sim.simulate
    monkeypatch.setattr(sim, "simulate", lambda s, **kw: real(_unstable(s), **kw))
    main(["simulate", str(d)])
    capsys.readouterr()
    assert list(cwd.iterdir()) == []
    events = json.loads((d / "sim-tie.json").read_text())["events"]
    assert any(e.startswith("MuJoCo warned") for e in events)  # into DIR, where it belongs


def test_a_knot_name_with_mathtext_is_drawn_as_text(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    trefoil: tuple[dict, dict],
) -> None:
    plan_json = json.loads(json.dumps(trefoil[0]))
    plan_json["knot"] = "$\\frac{$"  # matplotlib's mathtext raised on it, after the run
    (tmp_path / "plan.json").write_text(json.dumps(plan_json))
    import knotloom.sim as sim

    real = sim.simulate
    monkeypatch.setattr(
        sim, "simulate", lambda s, **kw: real(dataclasses.replace(s, moves=s.moves[:1]), **kw)
    )
    assert main(["simulate", str(tmp_path)]) == 1  # the string is not tied in half a second
    assert "knotloom: error" not in capsys.readouterr().err
    assert (tmp_path / "centreline-tie.png").stat().st_size > 0
    assert json.loads((tmp_path / "sim-tie.json").read_text())["knot"] == plan_json["knot"]
