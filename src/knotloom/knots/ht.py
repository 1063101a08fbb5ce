"""The Hoste-Thistlethwaite tables beyond KnotInfo's: 46,972 prime knots of 14
crossings and 253,293 of 15, named ``K14a1`` to ``K15n168030``, and those of
16 crossings where ``snappy-16-knots`` is installed.

They come from the ``snappy-15-knots`` package (and ``snappy-16-knots``), one
SQLite file each, read directly (snappy itself is not needed).
``snappy-16-knots`` downloads its data while it installs, so it is not a
dependency: a machine with no network cannot install it.

Each knot is stored as its DT code in the alphabetical form of the tables:
letters ``a``-``z`` are 1-26 and ``A``-``Z`` are -1 to -26; the first letter is
the number of crossings, the second the number of components, then each
component's length, then the DT entries halved, an upper-case letter marking a
negative entry; after a ``.``, one flip bit per crossing fixes the planar
embedding, and with it the mirror image.

>>> decode("cacbca.001")
([4, 6, 2], [0, 0, 1])
>>> name, text = find("k14n_1")
>>> name, decode(text)[0][:5]
('K14n1', [4, 8, 10, -14, 2])
"""

from __future__ import annotations

import re
import sqlite3
from collections.abc import Iterator
from functools import cache

from knotloom.errors import KnotInputError

__all__ = ["SOURCES", "decode", "find", "installed", "pd", "rows", "spelling"]

#: Where each crossing number's knots are: the package and its SQLite file.
SOURCES = {
    14: ("snappy_15_knots", "15_knots.sqlite"),
    15: ("snappy_15_knots", "15_knots.sqlite"),
    16: ("snappy_16_knots", "16_knots.sqlite"),
}
# ASCII digits only, and a number short enough for int(): the names are K14a1 to K99n...
_NAME = re.compile(r"^k?(1[4-9]|[2-9][0-9])([an])_?([0-9]{1,9})$", re.IGNORECASE)


def spelling(name: str) -> str | None:
    """The tables' spelling of a name of 14 crossings or more, else None.

    >>> spelling("k14A_1"), spelling("15n81556"), spelling("8_18")
    ('K14a1', 'K15n81556', None)
    """
    match = _NAME.match(name.strip())
    if match is None:
        return None
    crossings, kind, number = match.groups()
    return f"K{crossings}{kind.lower()}{int(number)}"


def decode(text: str) -> tuple[list[int], list[int]]:
    """A knot's DT code and flips from the tables' alphabetical form."""
    word, _, flips = text.partition(".")
    values = [ord(c) - 96 if c.islower() else 64 - ord(c) for c in word]
    dt = [2 * v for v in values[3:]]
    n = len(dt)
    if (
        len(values) < 3
        or values[1] != 1
        or values[2] != values[0] != n
        or sorted(abs(v) for v in dt) != list(range(2, 2 * n + 1, 2))
        or len(flips) not in (0, n)
        or set(flips) - {"0", "1"}
    ):
        raise KnotInputError(f"not a knot's DT code in the tables' form: {text!r}")
    return dt, [int(f) for f in flips]


@cache
def _db(package: str, file: str) -> sqlite3.Connection | None:
    from importlib import resources

    try:
        path = resources.files(package) / "sqlite_files" / file
    except ModuleNotFoundError:
        return None
    if not path.is_file():
        return None
    return sqlite3.connect(f"file:{path}?mode=ro", uri=True, check_same_thread=False)


def installed() -> tuple[int, ...]:
    """The crossing numbers whose tables are installed here."""
    return tuple(n for n, source in SOURCES.items() if _db(*source) is not None)


def _table(crossings: int, spelt: str) -> sqlite3.Connection:
    if crossings not in SOURCES:
        raise KnotInputError(f"{spelt}: knotloom's tables stop at {max(SOURCES)} crossings")
    db = _db(*SOURCES[crossings])
    if db is None:
        package = SOURCES[crossings][0].replace("_", "-")
        raise KnotInputError(
            f"{spelt} needs the {crossings}-crossing tables: pip install {package}"
        )
    return db


def find(name: str) -> tuple[str, str] | None:
    """The tables' name and DT text of a knot of 14 crossings or more, or None
    if the name is not of that form.

    Raises :class:`KnotInputError` for a name of the form that the tables do
    not hold, or whose table is not installed.
    """
    spelt = spelling(name)
    if spelt is None:
        return None
    db = _table(int(spelt[1:3]), spelt)
    row = db.execute("SELECT DT FROM HT_links WHERE name = ?", (spelt,)).fetchone()
    if row is None:
        raise KnotInputError(f"unknown knot name {name.strip()!r}: the tables have no {spelt}")
    return spelt, str(row[0])


def rows(crossings: int) -> Iterator[tuple[str, str]]:
    """The name and DT text of every knot of the tables with this many crossings
    (``K`` names: the tables' links are named ``L``)."""
    db = _table(crossings, f"K{crossings}")
    yield from db.execute(
        "SELECT name, DT FROM HT_links WHERE name GLOB ? ORDER BY id", (f"K{crossings}[an]*",)
    )


def pd(dt_text: str) -> list[tuple[int, int, int, int]]:
    """The PD code of the diagram the DT code and its flips draw, the mirror
    image the tables mean (built by spherogram's DT codec)."""
    from spherogram.codecs import DTcodec

    return [(a, b, c, d) for a, b, c, d in DTcodec(dt_text).PD_code()]
