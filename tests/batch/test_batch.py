from __future__ import annotations

import dataclasses
import functools
import importlib.util
import json
import tempfile
from collections.abc import Sequence
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from knotloom import census
from knotloom.batch import Parts, run
from knotloom.errors import KnotInputError


@dataclasses.dataclass(frozen=True)
class Row:
    name: str
    value: float


def _square(chunk: Sequence[int]) -> list[Row]:
    return [Row(str(x), x * x / 2) for x in chunk]


def _power(chunk: Sequence[int], exponent: int) -> list[Row]:
    return [Row(str(x), float(x**exponent)) for x in chunk]


def test_a_run_reads_finished_parts_back_and_runs_only_the_rest(tmp_path: Path) -> None:
    chunks = [[1, 2], [3], [4, 5]]
    parts = Parts(tmp_path, {"squares": 1}, Row)
    parts.write(1, [Row("kept", -1.0)])  # a chunk finished before a kill
    ran: list[Sequence[int]] = []

    def work(chunk: Sequence[int]) -> list[Row]:
        ran.append(chunk)
        return _square(chunk)

    heard: list[int] = []
    rows = run(work, chunks, parts=parts, progress=heard.append)
    assert ran == [[1, 2], [4, 5]], "the finished chunk is not run again"
    assert [r.name for r in rows] == ["1", "2", "kept", "4", "5"]
    assert sorted(heard) == [1, 2, 2] and parts.finished() == [0, 1, 2]
    assert run(work, chunks, parts=parts) == rows and len(ran) == 2


def test_an_empty_chunk_is_a_part_too(tmp_path: Path) -> None:
    parts = Parts(tmp_path, {}, Row)
    parts.write(0, [])
    assert parts.read(0) == []


def test_the_process_pool_gives_the_rows_in_chunk_order() -> None:
    chunks = [[i, i + 1] for i in range(0, 12, 2)]
    assert run(_square, chunks, jobs=2) == run(_square, chunks)


@pytest.mark.parametrize("engine", ["ray", "dask"])
def test_an_engine_gives_the_process_pools_rows_or_says_what_it_needs(engine: str) -> None:
    module = {"ray": "ray", "dask": "distributed"}[engine]
    if importlib.util.find_spec(module) is None:
        with pytest.raises(KnotInputError, match=r"pip install 'knotloom\[engines\]'"):
            census.census(max_crossings=6, engine=engine)
        return
    rows = census.census(max_crossings=9, chunk=20, jobs=2, engine=engine)
    assert rows == census.census(max_crossings=9, chunk=20)
    # the census gives its plan and simulation work as functools.partial
    # objects, which ray.remote refused until each task applied them
    chunks = [[i, i + 1] for i in range(0, 6, 2)]
    work = functools.partial(_power, exponent=3)
    assert run(work, chunks, jobs=2, engine=engine) == run(work, chunks)


@settings(max_examples=40, deadline=None)
@given(st.binary(max_size=200))
def test_a_corrupt_part_is_run_again_not_trusted(junk: bytes) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        parts = Parts(Path(tmp), {"squares": 1}, Row)
        (Path(tmp) / "part-000000.jsonl").write_bytes(junk)
        assert run(_square, [[1, 2]], parts=parts) == _square([1, 2])
        assert parts.read(0) == _square([1, 2])


@settings(max_examples=60, deadline=None)
@given(
    st.dictionaries(
        st.sampled_from(["name", "value", "extra"]),
        st.none() | st.booleans() | st.integers() | st.text(max_size=5) | st.lists(st.integers()),
    )
)
def test_a_part_whose_rows_are_not_this_batchs_is_run_again(values: dict[str, object]) -> None:
    ok = set(values) == {"name", "value"} and isinstance(values["name"], str)
    ok = ok and type(values["value"]) is int  # JSON's number for a float field
    with tempfile.TemporaryDirectory() as tmp:
        parts = Parts(Path(tmp), {"squares": 1}, Row)
        lines = [json.dumps({"rows": 1}), json.dumps(values)]
        (Path(tmp) / "part-000000.jsonl").write_text("\n".join(lines) + "\n")
        assert (parts.read(0) is not None) == ok


@settings(max_examples=40, deadline=None)
@given(st.text(max_size=80))
def test_a_corrupt_manifest_is_refused_in_one_line(text: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "batch.json").write_text(text)
        try:
            Parts(Path(tmp), {"squares": 1}, Row)
        except KnotInputError as error:
            assert "\n" not in str(error)
        else:
            assert json.loads(text) == {"squares": 1}
