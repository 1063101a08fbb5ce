from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest

from knotloom.knots import index, table


def test_the_index_holds_every_table_knot_with_its_invariants() -> None:
    db = index.connect()
    count, genus, tau, det = db.execute(
        "SELECT count(*), count(genus), count(tau), count(det) FROM knots"
    ).fetchone()
    assert count == genus == tau == det == 12965
    assert db.execute("SELECT alexander FROM knots WHERE name = '4_1'").fetchone() == ("1,-3,1",)


def test_a_built_index_is_read_back_and_a_corrupt_one_is_not(tmp_path: Path) -> None:
    path = tmp_path / "index.sqlite"
    index.build(path)
    assert index._open(path) is not None
    path.write_bytes(b"not a database")
    assert index._open(path) is None
    old = sqlite3.connect(tmp_path / "old.sqlite")
    old.execute("CREATE TABLE knots (name)")
    old.commit()
    old.close()
    assert index._open(tmp_path / "old.sqlite") is None, "another schema is rebuilt"


def test_the_index_is_built_once_in_the_cache(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    index.connect.cache_clear()
    try:
        assert index.connect().execute("SELECT count(*) FROM knots").fetchone() == (12965,)
        built = index.index_path()
        assert built.is_relative_to(tmp_path) and built.is_file()
        assert not list(built.parent.glob("*.tmp"))
    finally:
        index.connect.cache_clear()


def test_no_writable_cache_keeps_the_index_in_memory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    blocked = tmp_path / "file"
    blocked.write_text("")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocked))  # a file: no directory under it
    index.connect.cache_clear()
    try:
        assert index.connect().execute("SELECT count(*) FROM knots").fetchone() == (12965,)
    finally:
        index.connect.cache_clear()


def test_names_fold_as_before() -> None:
    assert table.lookup("K8a12").name == table.lookup("8a_12").name
    assert table.lookup("13N_5110").name == "13n_5110"
