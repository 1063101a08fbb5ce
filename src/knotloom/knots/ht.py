"""The Hoste-Thistlethwaite tables beyond KnotInfo's: 46,972 prime knots of 14
crossings and 253,293 of 15, named ``K14a1`` to ``K15n168030``.

They come from the ``snappy-15-knots`` package, one SQLite file read directly
(snappy itself is not needed). Each knot is stored as its DT code in the
alphabetical form of the tables: letters ``a``-``z`` are 1-26 and ``A``-``Z``
are -1 to -26; the first letter is the number of crossings, the second the
number of components, then each component's length, then the DT entries
halved, an upper-case letter marking a negative entry; after a ``.``, one flip
bit per crossing fixes the planar embedding, and with it the mirror image.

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

__all__ = ["CROSSINGS", "decode", "find", "pd", "rows", "spelling"]

#: The crossing numbers these tables add to KnotInfo's.
CROSSINGS = (14, 15)
_NAME = re.compile(r"^k?(1[4-9]|[2-9]\d)([an])_?(\d+)$", re.IGNORECASE)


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
def _db() -> sqlite3.Connection | None:
    from importlib import resources

    try:
        path = resources.files("snappy_15_knots") / "sqlite_files" / "15_knots.sqlite"
    except ModuleNotFoundError:
        return None
    return sqlite3.connect(f"file:{path}?mode=ro", uri=True, check_same_thread=False)


def find(name: str) -> tuple[str, str] | None:
    """The tables' name and DT text of a 14- or 15-crossing knot, or None if
    the name is not of that form.

    Raises :class:`KnotInputError` for a name of the form that the tables do
    not hold, or when ``snappy-15-knots`` is not installed.
    """
    spelt = spelling(name)
    if spelt is None:
        return None
    if int(spelt[1:3]) > max(CROSSINGS):
        raise KnotInputError(f"{spelt}: knotloom's tables stop at {max(CROSSINGS)} crossings")
    db = _db()
    if db is None:
        raise KnotInputError(f"{spelt} needs the 15-crossing tables: pip install snappy-15-knots")
    row = db.execute("SELECT DT FROM HT_links WHERE name = ? AND cusps = 1", (spelt,)).fetchone()
    if row is None:
        raise KnotInputError(f"unknown knot name {name.strip()!r}: the tables have no {spelt}")
    return spelt, str(row[0])


def rows(crossings: int) -> Iterator[tuple[str, str]]:
    """The name and DT text of every knot of the tables with this many crossings."""
    db = _db()
    if db is None:
        raise KnotInputError("the 14- and 15-crossing tables need: pip install snappy-15-knots")
    yield from db.execute(
        "SELECT name, DT FROM HT_links WHERE cusps = 1 AND name GLOB ? ORDER BY id",
        (f"K{crossings}[an]*",),
    )


def pd(dt_text: str) -> list[tuple[int, int, int, int]]:
    """The PD code of the diagram the DT code and its flips draw, the mirror
    image the tables mean (built by spherogram's DT codec)."""
    from spherogram.codecs import DTcodec

    return [(a, b, c, d) for a, b, c, d in DTcodec(dt_text).PD_code()]
