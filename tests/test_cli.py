from __future__ import annotations

import csv
import importlib.util
import io
import json
import os
import sys
from collections.abc import Iterator
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from knotloom.cli import main
from knotloom.errors import KnotInputError
from strategies import curve_files, hostile_texts


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    """Exit status, stdout and stderr of ``knotloom ARGV`` (argparse exits on its own)."""
    try:
        code = main(list(argv))
    except SystemExit as exit_:
        code = int(exit_.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def test_weave_table(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "weave", "double-coin")
    assert code == 0 and not err
    assert "weaving sequence 1: 5 8 3 7 1" in out
    assert "m = 1, against 6" in out


def test_weave_json_schema(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "weave", "7+ 8- 9+ 7- 8+ 9-", "--json")
    data = json.loads(out)
    assert code == 0 and data["schema"] == "knotloom.weave/1"
    for key in (
        "code",
        "end",
        "cut",
        "removal_order",
        "weft",
        "warp",
        "kink",
        "weaving_sequences",
        "regrasps",
        "naive_regrasps",
        "lemma2",
        "loops_through_loops",
    ):
        assert key in data
    assert data["code"][0] == [7, "+"]
    assert data["weaving_sequences"] == [[9, 8]]


def test_weave_best_reports_its_cut(capsys: pytest.CaptureFixture[str]) -> None:
    _, out, _ = run(capsys, "weave", "8_19", "--end", "best", "--json")
    data = json.loads(out)
    assert (data["cut"], data["end"], data["regrasps"]) == (3, "right", 1)


@pytest.mark.parametrize(
    "argv",
    [
        ["weave", "1+ 2- 1-"],
        ["weave", "8_99"],
        ["weave", "[[1,-2],[2,-1]]"],
        ["weave", "1+ 2- 3+ 1- 2+ 3-", "--end", "middle"],
        ["census", "--out", "rows.txt"],
        ["census", "--max-crossings", "2"],
        ["census", "--jobs", "0"],
        ["census", "--max-crossings", "many"],
        ["frobnicate"],
        ["plan", "1+ 2- 1- 2+", "--out", "p"],
        ["plan", "8_99", "--out", "p"],
        ["plan", "3_1", "--out", "p", "--pitch", "-3"],
        ["plan", "3_1", "--out", "p", "--pitch", "10", "--diameter", "4"],
        ["plan", "3_1"],
        ["verify", "missing.json", "--knot", "3_1"],
        ["untangle", "--out", "x"],
        ["untangle", "3_1", "--from", "c.json", "--out", "x"],
    ],
)
def test_bad_input_exits_2_with_one_line(
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    argv: list[str],
) -> None:
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert not out
    assert len(err.strip().splitlines()) == 1 and "error" in err
    assert list(tmp_path.iterdir()) == []


def test_census_writes_csv_atomically(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / "census.csv"
    code, text, _ = run(capsys, "census", "--max-crossings", "9", "--out", str(out))
    assert code == 0
    assert "crossings" in text and "84 rows written" in text
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 84
    assert list(rows[0]) == [
        "name",
        "crossings",
        "m_right",
        "m_left",
        "m_best",
        "best_cut",
        "best_end",
        "naive_regrasps",
        "realisable_m",
        "raised_warp",
    ]
    assert [p.name for p in tmp_path.iterdir()] == ["census.csv"]


def test_census_writes_parquet(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / "c.parquet"
    assert run(capsys, "census", "--max-crossings", "8", "--jobs", "2", "--out", str(out))[0] == 0
    t = pq.read_table(out)
    assert t.num_rows == 35 and t.column("name")[0].as_py() == "3_1"


def test_census_parquet_without_the_extra_is_refused_before_work(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "pyarrow" else real(name, *a)
    )
    out = tmp_path / "c.parquet"
    code, _, err = run(capsys, "census", "--max-crossings", "8", "--out", str(out))
    assert code == 2 and "pip install 'knotloom[parquet]'" in err and len(err.splitlines()) == 1
    assert not list(tmp_path.iterdir())


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(st.text(alphabet="0123456789+-^ ,[](){}OUXDTPabx_:", max_size=40))
def test_random_text_never_crashes_the_cli(capsys: pytest.CaptureFixture[str], text: str) -> None:
    code, out, err = run(capsys, "weave", text, "--json")
    if code == 0:
        assert json.loads(out)["schema"] == "knotloom.weave/1"
    else:
        assert code == 2 and not out and len(err.strip().splitlines()) == 1


def test_plan_writes_plan_and_svg(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / "dc"
    code, text, err = run(capsys, "plan", "double-coin", "--out", str(out))
    assert code == 0 and not err
    assert "verified" in text and "12 segments against 3k-2 = 22" in text
    assert sorted(p.name for p in out.iterdir()) == [
        "knotloom-files.json",
        "layout.svg",
        "plan.json",
        "steps",
        "untangle.json",
    ]
    assert "wrote plan.json, untangle.json, layout.svg and steps/ in" in text
    assert all(p.suffix == ".svg" for p in (out / "steps").iterdir())
    data = json.loads((out / "plan.json").read_text())
    assert data["schema"] == "knotloom.plan/1"
    assert data["weave"]["schema"] == "knotloom.weave/1"
    assert set(data["layout"]) >= {
        "method",
        "segments",
        "bends",
        "grid",
        "length_mm",
        "min_clearance_mm",
    }
    assert set(data["verification"]) >= {"knot_match", "invariant", "chirality", "gauss_match"}
    assert data["regrasps"] == 1 and data["one_layout"]
    kinds = [ph["kind"] for ph in data["phases"]]
    assert kinds[-2:] == ["regrasp", "weave"] and "lay_warp" in kinds and "kink" in kinds
    assert all(ph["waypoints"] for ph in data["phases"])
    assert {f["kind"] for f in data["fixtures"]} == {"rod", "support"}
    for f in data["fixtures"]:
        extra = {"collar"} if f["kind"] == "rod" else set()
        assert set(f) == {"kind", "x", "y", "radius", "height"} | extra
    line = data["weft_lines"][0]
    assert line["crossings"] == [5, 8, 3, 7, 1]
    assert line["end"] == data["string"]["points"][-1]


def test_plan_with_hold_downs_writes_them_and_draws_them(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from knotloom import schema

    code, text, err = run(
        capsys, "plan", "double-coin", "--hold-downs", "--pictures", "all", "--out", str(tmp_path)
    )
    assert code == 0 and not err
    assert "11 rods, 6 supports, 2 hold-downs on" in text
    data = json.loads((tmp_path / "plan.json").read_text())
    staples = [f for f in data["fixtures"] if f["kind"] == "hold-down"]
    assert len(staples) == data["fixture_summary"]["hold_downs"] == 2
    assert all(set(f) == {"kind", "x", "y", "radius", "height", "heading", "wire"} for f in staples)
    del staples[0]["heading"]  # a hold-down must say which way its bar runs
    with pytest.raises(KnotInputError):
        schema.validate(data, expected=schema.PLAN)
    # drawn brass in the step panels, and keyed on the pinboard template
    assert "#b8860b" in (tmp_path / "steps" / "02-warp-1.svg").read_text()
    assert "hold-down" in (tmp_path / "steps" / "01-layout.svg").read_text()


def test_census_hold_downs_without_plan_or_simulate_is_one_line_and_exit_2(
    capsys: pytest.CaptureFixture[str],
) -> None:
    code, _, err = run(capsys, "census", "--hold-downs")
    assert code == 2 and err.strip() == "knotloom: error: --hold-downs needs --plan or --simulate"


def test_verify_a_plan_and_a_wrong_knot(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert run(capsys, "plan", "7_1", "--out", str(tmp_path))[0] == 0
    code, text, _ = run(capsys, "verify", str(tmp_path / "plan.json"), "--knot", "7_1")
    assert code == 0 and "is 7_1" in text
    code, text, _ = run(capsys, "verify", str(tmp_path / "plan.json"), "--knot", "7_2")
    assert code == 1 and "is NOT 7_2" in text


def test_out_that_is_a_file_is_refused_before_any_work(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    taken = tmp_path / "taken"
    taken.write_text("mine")
    code, out, err = run(capsys, "plan", "3_1", "--out", str(taken))
    assert code == 2 and not out and "is a file" in err
    code, out, err = run(capsys, "census", "--out", str(taken / "rows.csv"))
    assert code == 2 and not out and "is a file" in err
    assert taken.read_text() == "mine"


def test_verify_an_open_plan(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert run(capsys, "plan", "O1+ U2+ U1+ O2+", "--open", "--out", str(tmp_path))[0] == 0
    code, text, _ = run(
        capsys, "verify", str(tmp_path / "plan.json"), "--knot", "O1+ U2+ U1+ O2+", "--open"
    )
    assert code == 0, text


def test_untangle_a_knot_and_an_observed_curve(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, text, _ = run(capsys, "untangle", "7_1", "--out", str(tmp_path / "u"))
    assert code == 0 and "what is left is 0_1" in text
    data = json.loads((tmp_path / "u" / "untangle.json").read_text())
    assert data["schema"] == "knotloom.untangle/1" and data["untied"]
    assert data["pulls"][-1]["remaining_knot"] == "0_1"
    assert any(p.suffix == ".svg" for p in (tmp_path / "u" / "steps").iterdir())
    assert run(capsys, "plan", "3_1", "--out", str(tmp_path / "p"))[0] == 0
    code, text, _ = run(
        capsys,
        "untangle",
        "--from",
        str(tmp_path / "p" / "plan.json"),
        "--out",
        str(tmp_path / "v"),
    )
    assert code == 0 and text.startswith("3_1")


def test_census_plan_rows_carry_every_plan_column(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from knotloom.census import COLUMNS, PLAN_COLUMNS

    out = tmp_path / "plans.csv"
    code, text, _ = run(capsys, "census", "--plan", "--max-crossings", "6", "--out", str(out))
    assert code == 0 and "rods/k" in text
    rows = list(csv.DictReader(out.open()))
    assert list(rows[0]) == list(COLUMNS + PLAN_COLUMNS)
    assert {"rods", "regrasps", "gripper_clear", "verified"} <= set(rows[0])
    assert all(r["verified"] == "True" and r["gripper_clear"] == "True" for r in rows)


def test_python_dash_m_is_the_same_command() -> None:
    import subprocess
    import sys

    ok = subprocess.run([sys.executable, "-m", "knotloom", "weave", "3_1"], capture_output=True)
    bad = subprocess.run([sys.executable, "-m", "knotloom", "weave", "1+ 1+"], capture_output=True)
    assert ok.returncode == 0 and b"weaving sequence 1" in ok.stdout
    assert bad.returncode == 2 and len(bad.stderr.decode().strip().splitlines()) == 1


def test_pictures_none_writes_the_plan_alone(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, text, _ = run(capsys, "plan", "3_1", "--out", str(tmp_path), "--pictures", "none")
    assert code == 0 and "wrote plan.json and untangle.json in" in text
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "knotloom-files.json",
        "plan.json",
        "untangle.json",
    ]


def test_the_pictures_choices_are_the_writers() -> None:
    from knotloom import output
    from knotloom.cli import _build_parser

    plan = next(
        a
        for a in _build_parser()._subparsers._group_actions[0].choices["plan"]._actions
        if a.dest == "pictures"
    )
    assert tuple(plan.choices) == output.PICTURES == tuple(output.PLAN_FILES)


def test_files_take_the_users_umask(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    import os

    old = os.umask(0o027)
    try:
        assert run(capsys, "plan", "3_1", "--out", str(tmp_path))[0] == 0
    finally:
        os.umask(old)
    for name in ("plan.json", "untangle.json", "layout.svg"):
        assert (tmp_path / name).stat().st_mode & 0o777 == 0o640, name


@pytest.mark.parametrize(
    ("argv", "needs"),
    [
        (["weave", "13n_5000"], set()),
        (["plan", "3_1", "--out", "{tmp}"], {"highspy", "spherogram"}),
    ],
)
def test_a_command_imports_only_what_it_needs(
    tmp_path: Path, argv: list[str], needs: set[str]
) -> None:
    import subprocess
    import sys

    args = [a.format(tmp=tmp_path / "p") for a in argv]
    script = (
        "import sys; from knotloom.cli import main; main(sys.argv[1:]); "
        "print(' '.join(sorted({m.split('.')[0] for m in sys.modules})))"
    )
    done = subprocess.run(
        [sys.executable, "-c", script, *args], check=True, capture_output=True, text=True
    )
    loaded = set(done.stdout.splitlines()[-1].split())
    assert not loaded & {"matplotlib", "plotly", "mujoco", "scipy", "jsonschema"}
    assert needs <= loaded


def test_help_is_plain_words_and_a_plans_json_names_its_directory(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from knotloom.cli import _plan_dir

    with pytest.raises(SystemExit):
        main(["--help"])
    assert "``" not in capsys.readouterr().out
    assert _plan_dir(str(tmp_path / "plan.json")) == _plan_dir(str(tmp_path)) == tmp_path


def test_plan_keeps_out_of_a_directory_it_did_not_write(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    mine = tmp_path / "notes.txt"
    mine.write_text("the user's own")
    code, out, err = run(capsys, "plan", "3_1", "--out", str(tmp_path))
    assert code == 2 and not out and "did not write" in err and len(err.splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]
    assert run(capsys, "plan", "3_1", "--out", str(tmp_path), "--force")[0] == 0
    assert mine.read_text() == "the user's own" and (tmp_path / "plan.json").exists()


def test_a_second_plan_replaces_exactly_the_first_ones_files(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert run(capsys, "plan", "3_1", "--out", str(tmp_path / "fresh"))[0] == 0
    fresh = {p.name for p in (tmp_path / "fresh" / "steps").iterdir()}
    again = tmp_path / "again"
    assert run(capsys, "plan", "13n_5000", "--out", str(again))[0] == 0
    assert len(list((again / "steps").iterdir())) > len(fresh)
    assert run(capsys, "plan", "3_1", "--out", str(again))[0] == 0
    assert {p.name for p in (again / "steps").iterdir()} == fresh, "no panel of 13n_5000 left"
    listed = json.loads((again / "knotloom-files.json").read_text())["files"]
    assert {f"steps/{n}" for n in fresh} <= set(listed)
    assert run(capsys, "plan", "3_1", "--out", str(again), "--pictures", "none")[0] == 0
    assert not (again / "steps").exists() and not (again / "layout.svg").exists()


@pytest.mark.parametrize("where", ["/proc/knotloom-test", "{file}/sub"])
def test_an_unwritable_out_is_one_line_before_any_planning(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, where: str
) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    code, out, err = run(capsys, "plan", "3_1", "--out", where.format(file=blocker))
    assert code == 2 and not out and len(err.strip().splitlines()) == 1


def test_a_code_of_a_table_knot_is_named(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, text, _ = run(capsys, "plan", "[4, 8, 10, 2, 6]", "--out", str(tmp_path / "dt"))
    assert code == 0 and text.startswith("code (5_2): 5 crossings")
    code, text, _ = run(capsys, "plan", "O1- U2- O3- U1- O2- U3-", "--out", str(tmp_path / "l"))
    assert code == 0 and text.startswith("code (3_1, its mirror image): 3 crossings")


def test_on_a_terminal_plan_says_its_stages_and_clears_the_line(tmp_path: Path) -> None:
    import os
    import pty
    import subprocess
    import sys

    leader, follower = pty.openpty()
    done = subprocess.run(
        [sys.executable, "-m", "knotloom", "plan", "3_1", "--out", str(tmp_path)],
        stdout=subprocess.PIPE,
        stderr=follower,
        check=True,
    )
    os.close(follower)
    said = os.read(leader, 4096).decode()
    os.close(leader)
    assert "laying out" in said and "writing the plan" in said and said.endswith("\x1b[K")
    assert b"laying out" not in done.stdout, "the stages go to the terminal, not the output"


def test_the_segment_bound_is_claimed_from_3_crossings(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, text, _ = run(capsys, "plan", "1+ 2- 1- 2+", "--open", "--out", str(tmp_path))
    assert code == 0 and "(3k-2 bounds 3 crossings or more)" in text and "against 3k-2" not in text


def test_the_engine_choices_are_the_batchs() -> None:
    from knotloom.batch import ENGINES
    from knotloom.cli import _build_parser

    census = _build_parser()._subparsers._group_actions[0].choices["census"]
    engine = next(a for a in census._actions if a.dest == "engine")
    assert tuple(engine.choices) == ENGINES


# --- issue 14: a code too long for a command line; hostile input at every command -------


def _torus(n: int) -> str:
    """T(2, n)'s Gauss code, ``n`` odd."""
    return " ".join(f"{i % n + 1}{'+-'[i % 2]}" for i in range(2 * n))


def test_a_code_too_long_for_a_command_line_from_a_file(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    small = tmp_path / "trefoil.txt"
    small.write_text("1+ 2- 3+\n1- 2+ 3-\n")
    assert run(capsys, "weave", f"@{small}")[1] == run(capsys, "weave", "1+ 2- 3+ 1- 2+ 3-")[1]
    # over Linux's 128 KiB for one argument; the last passage dropped, so the
    # whole file must be read and parsed for the error to name crossing 12001
    big = tmp_path / "code.txt"
    big.write_text(_torus(12_001).rsplit(" ", 1)[0])
    assert big.stat().st_size > 128 * 1024
    for argv in (
        ["weave", f"@{big}"],
        ["plan", f"@{big}", "--out", str(tmp_path / "p")],
        ["untangle", f"@{big}", "--out", str(tmp_path / "u")],
        ["verify", str(small), "--knot", f"@{big}"],
    ):
        code, out, err = run(capsys, *argv)
        assert code == 2 and not out, argv
        assert err.strip() == (
            "knotloom: error: crossing 12001 appears once; every crossing appears twice"
        )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["code.txt", "trefoil.txt"]


def test_a_code_too_long_for_a_command_line_from_standard_input(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"[4, 6, 2]\n")))
    code, out, _ = run(capsys, "weave", "-", "--json")
    assert code == 0 and json.loads(out)["code"][0] == [1, "+"]
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO("1+ 1-".encode("utf-16"))))
    code, out, err = run(capsys, "weave", "-")
    assert code == 2 and "standard input: UTF-16 text" in err
    monkeypatch.setattr(sys, "stdin", None)
    code, out, err = run(capsys, "weave", "-")
    assert code == 2 and "no standard input" in err


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("missing.txt", "no such file"),
        ("/dev/zero", "it is a device, not a regular file"),
        (".", "it is a directory"),
    ],
)
def test_a_code_file_that_cannot_be_read_is_one_line(
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    name: str,
    message: str,
) -> None:
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, "weave", f"@{name}")
    assert code == 2 and not out
    assert len(err.strip().splitlines()) == 1 and message in err


@st.composite
def _commands(draw: st.DrawFn) -> tuple[list[str], str, bytes]:
    """A command line with hostile input, the name of the file it reads (or
    ""), and that file's bytes."""
    kind = draw(st.sampled_from(["weave", "weave-file", "verify", "untangle"]))
    if kind == "weave":
        return ["weave", draw(hostile_texts().filter(lambda t: "\0" not in t))], "", b""
    if kind == "weave-file":
        return ["weave", "@code.txt"], "code.txt", draw(hostile_texts()).encode()
    name, data = draw(curve_files())
    if kind == "verify":
        return ["verify", name, "--knot", draw(st.sampled_from(["3_1", "0_1", "4_1"]))], name, data
    return ["untangle", "--from", name, "--out", "out"], name, data


@settings(
    max_examples=80,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(_commands())
def test_every_command_answers_hostile_input_with_0_1_or_2_and_one_line(
    capsys: pytest.CaptureFixture[str],
    tmp_path_factory: pytest.TempPathFactory,
    command: tuple[list[str], str, bytes],
) -> None:
    argv, name, data = command
    where = tmp_path_factory.mktemp("cli")
    if name:
        (where / name).write_bytes(data)
    before = os.getcwd()
    os.chdir(where)
    try:
        code, out, err = run(capsys, *argv)
    finally:
        os.chdir(before)
    assert code in (0, 1, 2), err
    if code == 2:
        assert not out and len(err.strip().splitlines()) == 1 and "error" in err
        assert sorted(p.name for p in where.iterdir()) == ([name] if name else [])
    else:
        assert "Traceback" not in err


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[" * 100_000 + "]" * 100_000, "nested more than 64 deep"),
        ('{"schema": "knotloom.plan/1", "rods": [' + str(10**400) + "]}", "beyond float range"),
        ('{"schema": "knotloom.plan/1", "rods": [NaN]}', "NaN is not a finite number"),
    ],
)
def test_a_tampered_plan_json_nested_100000_deep(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, text: str, message: str
) -> None:
    (tmp_path / "plan.json").write_text(text)
    for argv in (["simulate", str(tmp_path)], ["trajectory", str(tmp_path), "--robot", "scara"]):
        code, out, err = run(capsys, *argv)
        assert code == 2 and not out
        assert len(err.strip().splitlines()) == 1 and message in err


def test_a_plan_json_that_is_a_fifo_does_not_block(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    os.mkfifo(tmp_path / "plan.json")
    code, _, err = run(capsys, "simulate", str(tmp_path))
    assert code == 2 and "a FIFO (named pipe), not a regular file" in err


def _signalled(how: str) -> int:
    """What ``main`` returns after ``how``, Ctrl-C or SIGTERM."""
    return {"SIGINT": 130, "SIGTERM": 143}[how]


@pytest.fixture(autouse=True)
def _ctrl_c_reaches_us() -> Iterator[None]:
    """Ctrl-C raises here as in a terminal, even when the test run was started
    in the background (which starts it with SIGINT ignored, and so its
    children too)."""
    import signal

    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


def _ctrl_c_default() -> None:  # for a child: SIGINT as a terminal gives it
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("how", ["SIGINT", "SIGTERM"])
def test_ctrl_c_and_sigterm_during_plan_leave_the_old_plan_whole(
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    how: str,
) -> None:
    import os
    import signal
    import time

    from knotloom import output

    out = tmp_path / "p"
    assert run(capsys, "plan", "4_1", "--out", str(out))[0] == 0
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    real = output.write_steps

    def stopped(*args: object, **kwargs: object) -> object:
        real(*args, **kwargs)  # type: ignore[arg-type]
        os.kill(os.getpid(), getattr(signal, how))
        time.sleep(5)  # the handler raises before this ends
        raise AssertionError("not stopped")

    monkeypatch.setattr(output, "write_steps", stopped)
    code, text, err = run(capsys, "plan", "3_1", "--out", str(out))
    assert code == _signalled(how) and not text
    assert err == ("knotloom: interrupted\n" if how == "SIGINT" else "knotloom: terminated\n")
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    assert os.listdir(tmp_path) == ["p"], "nothing half-written beside it"
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL, "the handler is put back"


def test_a_command_that_handles_ctrl_c_itself_exits_143_on_sigterm(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import os
    import signal
    import time

    from knotloom import cli

    def handles_it(args: object) -> int:  # as simulate does: the result says "interrupted"
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(5)
        except KeyboardInterrupt:
            return 130
        return 0

    monkeypatch.setattr(cli, "_weave", handles_it)
    assert run(capsys, "weave", "3_1") == (143, "", "")


@pytest.mark.parametrize("how", ["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("command", ["plan", "census"])
def test_ctrl_c_and_sigterm_stop_plan_and_census_without_a_traceback(
    tmp_path: Path, command: str, how: str
) -> None:
    import os
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / ("p" if command == "plan" else "X.csv")
    argv = {
        "plan": ["plan", "13n_5000", "--pictures", "all", "--out", str(out)],
        "census": ["census", "--plan", "--max-crossings", "10", "--jobs", "2", "--out", str(out)],
    }[command]
    if command == "plan":
        assert main(["plan", "4_1", "--out", str(out)]) == 0
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    started = tmp_path / (".p.knotloom-lock" if command == "plan" else "X.csv.parts")
    run_ = subprocess.Popen(
        [sys.executable, "-m", "knotloom", *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=_ctrl_c_default,
    )
    deadline = time.monotonic() + 30
    while not started.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(1.0)  # well into the work
    if how == "SIGINT":  # a terminal's Ctrl-C goes to the whole process group
        os.killpg(run_.pid, signal.SIGINT)
    else:
        os.kill(run_.pid, signal.SIGTERM)
    _, err = run_.communicate(timeout=30)
    assert run_.returncode == _signalled(how), err
    assert err.splitlines() == [f"knotloom: {'interrupted' if how == 'SIGINT' else 'terminated'}"]
    if command == "plan":
        assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before
        assert json.loads((out / "plan.json").read_text())["knot"] == "4_1"
    else:
        assert not out.exists() and (tmp_path / "X.csv.parts").is_dir()


def test_jobs_beyond_the_cpus_is_one_warning(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from knotloom.batch.engines import cpus

    code, _, err = run(capsys, "census", "--max-crossings", "6", "--jobs", str(cpus() + 62))
    assert code == 0
    assert err.splitlines() == [
        f"knotloom: warning: --jobs {cpus() + 62} is more than the {cpus()} CPU"
        f"{'s' if cpus() > 1 else ''} this process may use: running at most {cpus()} worker"
        f"{'s' if cpus() > 1 else ''}"
    ]


@pytest.mark.parametrize("how", ["SIGINT", "SIGTERM"])
def test_a_stop_that_lands_where_python_only_reports_it_still_stops(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, how: str
) -> None:
    import os
    import signal
    import time

    from knotloom import cli

    class Finalised:
        def __del__(self) -> None:  # as a hook run at a fork: an exception here is only printed
            os.kill(os.getpid(), getattr(signal, how))
            time.sleep(0.2)

    def works_on(args: object) -> int:
        Finalised()
        time.sleep(5)
        return 0

    monkeypatch.setattr(cli, "_weave", works_on)
    code, _, err = run(capsys, "weave", "3_1")
    assert code == _signalled(how) and err.count("\n") == 1 and "Traceback" not in err
