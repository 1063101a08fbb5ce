from __future__ import annotations

import json
import os
import threading
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

from knotloom import files
from knotloom.errors import KnotInputError, KnotloomError
from knotloom.files import load_json, parse_json, read_bounded, read_text
from strategies import json_texts


def _refused(read: object, *args: object, match: str) -> str:
    with pytest.raises(KnotInputError, match=match) as error:
        read(*args)  # type: ignore[operator]
    message = str(error.value)
    assert "\n" not in message
    return message


def test_special_files_dev_zero_is_refused_not_read_without_bound() -> None:
    _refused(read_bounded, "/dev/zero", "curve file", match="/dev/zero: it is a device")


def test_special_files_a_fifo_is_refused_without_blocking(tmp_path: Path) -> None:
    fifo = tmp_path / "curve.json"
    os.mkfifo(fifo)
    outcome: list[BaseException] = []

    def read() -> None:
        try:
            load_json(fifo, "curve file")
        except BaseException as error:  # reported to the test's own thread
            outcome.append(error)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    reader.join(timeout=10)
    if reader.is_alive():  # blocked in open(): let it go before failing
        os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
        pytest.fail("reading a FIFO blocked")
    assert isinstance(outcome[0], KnotInputError)
    assert "a FIFO (named pipe), not a regular file" in str(outcome[0])


def test_special_files_a_fifo_swapped_in_after_the_check_does_not_block(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    fifo = tmp_path / "plan.json"
    os.mkfifo(fifo)
    regular = os.stat(__file__)
    real_stat = os.stat
    monkeypatch.setattr(os, "stat", lambda p, *a, **k: regular if p == fifo else real_stat(p))
    # the open is non-blocking, so with no writer it returns at once, and fstat refuses
    _refused(read_bounded, fifo, "plan file", match="a FIFO")


def test_special_files_a_directory_and_a_missing_file(tmp_path: Path) -> None:
    _refused(read_bounded, tmp_path, "curve file", match="it is a directory")
    _refused(read_bounded, tmp_path / "nope", "curve file", match="no such file")


def test_any_file_read_is_bounded_in_size(tmp_path: Path) -> None:
    path = tmp_path / "big.json"
    path.write_bytes(b"[" + b"0," * 600 + b"0]")
    assert len(read_bounded(path, "curve file", limit=2000)) == path.stat().st_size
    message = _refused(read_bounded, path, "curve file", 1000, match="larger than 1000 bytes")
    assert "big.json" in message
    assert f"{files.MAX_FILE_BYTES // 2**20} MiB" in files._size(files.MAX_FILE_BYTES)


def test_a_file_that_grows_while_read_is_still_bounded(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "grows.csv"
    path.write_bytes(b"0,0,0\n" * 10)
    real_read = os.read
    monkeypatch.setattr(os, "read", lambda fd, n: real_read(fd, n) or b"1" * n)  # never ends
    _refused(read_bounded, path, "curve file", 4096, match="larger than 4096 bytes")


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ("[0, 1]".encode("utf-16"), "UTF-16 text; save it as UTF-8"),
        (b"[0, \xff]", "not UTF-8 text"),
    ],
)
def test_text_that_is_not_utf8(tmp_path: Path, data: bytes, match: str) -> None:
    path = tmp_path / "curve.json"
    path.write_bytes(data)
    _refused(read_text, path, "curve file", match=match)


def test_a_byte_order_mark_is_dropped(tmp_path: Path) -> None:
    path = tmp_path / "curve.json"
    path.write_bytes(b"\xef\xbb\xbf[1, 2]")
    assert load_json(path, "curve file") == [1, 2]


@pytest.mark.parametrize("depth", [files.MAX_JSON_DEPTH + 1, 1000, 100_000])
def test_json_nested_100000_deep(depth: int) -> None:
    for text in ("[" * depth + "]" * depth, '{"a":' * depth + "1" + "}" * depth):
        _refused(parse_json, text, "plan.json", match=f"nested more than {files.MAX_JSON_DEPTH}")


def test_json_nested_up_to_the_limit_is_read() -> None:
    depth = files.MAX_JSON_DEPTH
    assert parse_json("[" * depth + "]" * depth, "f") is not None


@pytest.mark.parametrize(
    ("number", "match"),
    [
        (str(10**400), r"a number at points\[1\]\[2\] is beyond float range"),
        ("-1e400", r"a number at points\[1\]\[2\] is beyond float range"),
        ("9" * 5000, "a number has more than 4300 digits"),
        ("NaN", "NaN is not a finite number"),
        ("Infinity", "Infinity is not a finite number"),
        ("-Infinity", "-Infinity is not a finite number"),
    ],
)
def test_json_numbers_beyond_float_range(number: str, match: str) -> None:
    text = '{"points": [[0, 0, 0], [1, 2, ' + number + "]]}"
    _refused(parse_json, text, "curve.json", match=match)


def test_json_numbers_at_the_edge_of_float_range_are_read() -> None:
    assert parse_json("[1.7976931348623157e308, -1e-400]", "f") == [1.7976931348623157e308, -0.0]
    assert parse_json(str(int(1.7976931348623157e308)), "f") == int(1.7976931348623157e308)


def test_clipped_keeps_a_message_one_readable_line() -> None:
    assert files.clipped("x" * 10_000) == "x" * 39 + "…"
    assert files.clipped("short") == "short"


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(json_texts())
def test_every_json_text_gives_a_value_or_one_clear_line(text: str) -> None:
    try:
        value = parse_json(text, "f.json")
    except KnotloomError as error:
        assert str(error).startswith("f.json: ") and "\n" not in str(error)
    else:
        assert value == json.loads(text)


def test_a_file_name_with_control_characters_is_named_on_one_line(tmp_path: Path) -> None:
    # found by benchmarks/fuzz.py: "weave @<RS>..." quoted the name raw, and
    # a record separator (\x1e) is a line break to str.splitlines
    with pytest.raises(KnotInputError) as caught:
        read_bounded(tmp_path / "\x1ecode\x14.txt", "code file")
    assert len(str(caught.value).splitlines()) == 1 and "\\x1e" in str(caught.value)
