from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from knotloom.errors import KnotInputError
from knotloom.knots import ht, read_knot, table
from knotloom.knots.code import with_signs_of


def test_beyond_13_crossings_every_name_resolves_with_its_chirality() -> None:
    for name in ("K14a1", "k14n_27312", "K15n81556", "K15a85263"):
        code = read_knot(name)
        assert code.crossings == int(ht.spelling(name)[1:3])  # type: ignore[index]
        assert code.handedness is not None, "the tables' flips fix the mirror image"


def test_the_pd_code_is_the_dt_codes_diagram() -> None:
    knot = table.lookup("K14n1")
    assert isinstance(knot, table.TableKnot)
    from_pd = read_knot(f"pd:{knot.pd}")
    from_dt = read_knot(f"dt:{knot.dt}")
    assert from_pd.crossings == from_dt.crossings == 14
    assert with_signs_of(from_dt, from_pd) is not None, "one diagram, read two ways"


def test_names_outside_the_tables_say_why() -> None:
    with pytest.raises(KnotInputError, match="stop at 16 crossings"):
        table.lookup("K17a1")
    with pytest.raises(KnotInputError, match="the tables have no K14a46973"):
        table.lookup("K14a46973")
    assert ht.spelling("8_18") is None


@pytest.mark.slow
def test_the_tables_hold_every_knot_of_14_and_15_crossings() -> None:
    knots = table.knots(15)
    assert len(knots) == 313230
    assert sum(1 for k in knots if k.crossings == 14) == 46972


@settings(max_examples=80, deadline=None)
@given(st.from_regex(r"\A[Kk]?1[3-7][anAN]_?[0-9]{1,7}\Z"))
def test_any_name_of_the_tables_form_resolves_or_says_why_in_one_line(name: str) -> None:
    try:
        code = read_knot(name)
    except KnotInputError as error:
        assert "\n" not in str(error)
    else:
        assert code.crossings in (13, 14, 15)


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet="abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ.01", max_size=40))
def test_a_corrupt_dt_text_is_refused_in_one_line(text: str) -> None:
    try:
        dt, flips = ht.decode(text)
    except KnotInputError as error:
        assert "\n" not in str(error)
    else:
        assert sorted(abs(v) for v in dt) == list(range(2, 2 * len(dt) + 1, 2))
        assert len(flips) in (0, len(dt)) and set(flips) <= {0, 1}


@pytest.fixture
def sixteen(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[str]:
    """snappy-16-knots as it installs, with one knot: its file layout and table."""
    import random
    import sqlite3
    import sys

    import spherogram

    random.seed(5)
    link = spherogram.random_link(16, num_components=1, alternating=True,
                                  initial_map_gives_link=True, simplify=None,
                                  prime_decomposition=False)  # fmt: skip
    text = link.DT_code(DT_alpha=True, flips=True).removeprefix("DT[").removesuffix("]")
    files = tmp_path / "snappy_16_knots" / "sqlite_files"
    files.mkdir(parents=True)
    (files.parent / "__init__.py").write_text("")
    (files / "__init__.py").write_text("")
    db = sqlite3.connect(files / "16_knots.sqlite")
    db.execute("CREATE TABLE HT_links (id integer primary key, name text, DT text)")
    db.execute("INSERT INTO HT_links (name, DT) VALUES ('K16a1', ?)", (text,))
    db.commit()
    db.close()
    monkeypatch.syspath_prepend(str(tmp_path))
    ht._db.cache_clear()
    try:
        yield text
    finally:
        sys.modules.pop("snappy_16_knots", None)
        sys.modules.pop("snappy_16_knots.sqlite_files", None)
        ht._db.cache_clear()


def test_16_crossings_where_snappy_16_knots_is_installed(sixteen: str) -> None:
    assert 16 in ht.installed()
    code = read_knot("K16a1")
    assert code.crossings == 16 and code.handedness is not None
    assert [k.name for k in table.knots(16) if k.crossings == 16] == ["K16a1"]
    with pytest.raises(KnotInputError, match="the tables have no K16n1"):
        read_knot("K16n1")


def test_16_crossings_need_their_package_said_in_one_line() -> None:
    if 16 in ht.installed():
        pytest.skip("snappy-16-knots is installed here")
    with pytest.raises(KnotInputError, match="pip install snappy-16-knots"):
        read_knot("K16a1")
