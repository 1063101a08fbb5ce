from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from knotloom import best_weave, census, read_knot, weave
from knotloom.errors import KnotInputError
from knotloom.knots import table
from knotloom.knots.realisable import realisable


def _expected(knot: table.TableKnot) -> census.CensusRow:
    code = read_knot(knot.name)
    best = best_weave(code)
    can = realisable(code)  # the plan's m and re-grasps, from the weaves themselves
    return census.CensusRow(
        name=knot.name,
        crossings=knot.crossings,
        m_right=weave(code, "right").regrasps,
        m_left=weave(code, "left").regrasps,
        m_best=best.regrasps,
        best_cut=best.cut,
        best_end=best.end,
        naive_regrasps=best.naive_regrasps,
        realisable_m=can.plan.regrasps,
        raised_warp=len(can.raised),
    )


def test_vectorised_kernel_agrees_with_weave(sample: list[table.TableKnot]) -> None:
    assert census.census_rows(sample) == [_expected(k) for k in sample]


@pytest.mark.slow
def test_vectorised_kernel_agrees_with_weave_on_the_whole_table() -> None:
    knots = table.knots()
    assert census.census_rows(knots) == [_expected(k) for k in knots]


def test_census_covers_the_table_in_order_with_any_chunking() -> None:
    rows = census.census(max_crossings=10, chunk=37)
    names = [k.name for k in table.knots() if k.crossings <= 10]
    assert [r.name for r in rows] == names
    assert rows == census.census(max_crossings=10, chunk=1000)


def test_process_pool_gives_the_same_rows() -> None:
    assert census.census(max_crossings=11, jobs=2, chunk=100) == census.census(max_crossings=11)


def test_progress_is_reported_per_chunk() -> None:
    seen: list[int] = []
    rows = census.census(max_crossings=9, chunk=20, progress=seen.append)
    assert sum(seen) == len(rows) == 84
    assert max(seen) == 20


def test_summary_counts_every_knot() -> None:
    rows = census.census(max_crossings=10)
    summary = census.summary(rows)
    assert [s["crossings"] for s in summary] == list(range(3, 11))
    assert sum(s["knots"] for s in summary) == len(rows)
    for s in summary:
        assert sum(s["m_best_counts"].values()) == s["knots"]
        assert s["mean_m_best"] <= s["mean_m_right"] <= s["mean_naive"]


def test_plan_summary_sets_the_plans_re_grasps_against_best_m() -> None:
    names = ("3_1", "8_19", "8_20", "9_40", "10_57", "11n_21")
    knots = [table.lookup(name) for name in names]
    weaves = census.census_rows(knots)
    plans = census.plan_rows(knots)
    (_, eight, nine, ten, eleven) = census.plan_summary(plans, weaves)
    # 8_19 and 8_20: best m 1 by a polyline pass over its own trail
    assert (eight["knots"], eight["mean_m_best"], eight["mean_m_plan"]) == (2, 1.0, 1.0)
    assert eight["at_best_m"] == 2 and eight["mean_regrasps"] == 1.0
    # 9_40: m 2; Lemma 2 fails at 3, whose strand the warp raises instead of a re-grasp
    assert (nine["mean_m_best"], nine["mean_m_plan"], nine["mean_regrasps"]) == (2.0, 2.0, 2.0)
    assert nine["at_best_m"] == 1
    # 10_57 and 11n_21: best m 1 by a polyline pass under a stretch of its own trail
    for s in (ten, eleven):
        assert (s["mean_m_best"], s["mean_m_plan"], s["at_best_m"]) == (1.0, 1.0, 1)
    (three,) = census.plan_summary(plans[:1], weaves[:1])
    assert three["at_best_m"] == 1


def test_a_plan_that_raises_is_a_row_and_the_census_goes_on(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    real = census.plan

    def flaky(code, *args, **kwargs):  # type: ignore[no-untyped-def]
        if code.name == "4_1":
            raise RuntimeError("no plan today")
        return real(code, *args, **kwargs)

    monkeypatch.setattr(census, "plan", flaky)
    knots = [table.lookup(name) for name in ("3_1", "4_1", "5_1")]
    rows = census.plan_rows(knots)
    assert [r.name for r in rows] == ["3_1", "4_1", "5_1"]
    failed = rows[1]
    assert failed.error == "RuntimeError: no plan today"
    assert not failed.verified and failed.bound == 3 * 4 - 2
    assert failed.plan_naive_regrasps == failed.m_plan == 0
    assert len(failed.as_tuple()) == len(census.PLAN_COLUMNS)
    for row in (rows[0], rows[2]):
        assert not row.error and row.verified and row.m_plan >= 1


def test_a_plan_row_says_why_a_bodkin_cannot_make_the_first_pass() -> None:
    rows = census.plan_rows([table.lookup(name) for name in ("3_1", "8_19")])
    assert rows[0].no_bodkin == ""
    assert "no straight, level line" in rows[1].no_bodkin  # 8_19's first pass is a polyline


def test_the_simulation_batch_runs_with_arms_and_counts_their_grasps(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from knotloom.cli import main

    assert main(["census", "--max-crossings", "3", "--simulate", "--robot", "scara"]) == 0
    out = capsys.readouterr().out
    assert "simulation with robot scara: tied 1 of 1 (100.0 %), untangled 1 of 1" in out
    (row,) = census.sim_rows([table.knots()[0]], robot="none")
    assert row.robot == "none" and row.tie_grasps == "1/1" and row.untangle_grasps == "1/1"
    # the trefoil's one pass goes over crossing 1 and under the held strand of 2
    cells = dict(cell.split("=") for cell in row.tie_at_pass.split())
    assert {label: value.split("/")[2] for label, value in cells.items()} == {
        "1": "over",
        "2": "under",
    }
    assert all(float(value.split("/")[0]) > 0 for value in cells.values())


def test_robot_without_simulate_is_one_line_and_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    from knotloom.cli import main

    assert main(["census", "--robot", "panda"]) == 2
    assert capsys.readouterr().err.strip() == "knotloom: error: --robot needs --simulate"


def _table_without_timings(path: Path) -> list[dict[str, object]]:
    import pyarrow.parquet as pq

    rows = pq.read_table(path).to_pylist()
    return [{k: v for k, v in r.items() if k != "plan_seconds"} for r in rows]


def test_a_census_killed_halfway_resumes_to_the_same_table(tmp_path: Path) -> None:
    command = [sys.executable, "-m", "knotloom", "census", "--max-crossings", "10", "--plan"]
    whole = tmp_path / "whole.parquet"
    subprocess.run([*command, "--out", str(whole)], check=True, capture_output=True)
    out = tmp_path / "killed.parquet"
    parts = tmp_path / "killed.parquet.parts" / "plan"
    child = subprocess.Popen([*command, "--out", str(out)], stdout=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while len(list(parts.glob("part-*.jsonl"))) < 4 and time.monotonic() < deadline:
        time.sleep(0.05)
    child.send_signal(signal.SIGKILL)
    child.wait()
    kept = sorted(p.name for p in parts.glob("part-*.jsonl"))
    assert 4 <= len(kept) < 10 and not out.exists(), "killed between the first and last chunk"
    resumed = subprocess.run([*command, "--out", str(out)], check=True, capture_output=True)
    assert resumed.returncode == 0
    assert _table_without_timings(out) == _table_without_timings(whole)
    assert not (tmp_path / "killed.parquet.parts").exists(), "gone once the table is written"


def test_parts_of_another_census_are_refused(tmp_path: Path) -> None:
    census.census(max_crossings=8, parts=tmp_path / "p")
    with pytest.raises(KnotInputError, match="holds the parts of another batch"):
        census.census(max_crossings=9, parts=tmp_path / "p")


def test_a_sample_is_seeded_and_in_table_order() -> None:
    a = census.sample(15, 14, size=50, seed=3)
    assert a == census.sample(15, 14, size=50, seed=3) != census.sample(15, 14, size=50, seed=4)
    order = {k.name: i for i, k in enumerate(table.knots(15))}
    assert [order[k.name] for k in a] == sorted(order[k.name] for k in a)
    assert {k.crossings for k in a} <= {14, 15}
