"""The knot table as a compact index: one SQLite file, built once from KnotInfo.

Parsing KnotInfo's CSV of 12,965 knots and 248 columns takes about 1.5 s; a row
read from the index takes well under a millisecond. The index keeps, per knot,
the codes knotloom reads and the invariants :func:`~knotloom.knots.identify`
narrows by. It is built on first use under the user's cache directory
(``platformdirs``; ``XDG_CACHE_HOME`` moves it), named by the
``database-knotinfo`` version so an upgrade builds a new one. Where no cache
directory is writable, the index is built in memory for the process.

>>> row = connect().execute("SELECT name, crossings, genus FROM knots WHERE key = '31'")
>>> row.fetchone()
('3_1', 3, 1)
"""

from __future__ import annotations

import contextlib
import re
import sqlite3
from collections.abc import Iterator, Mapping
from functools import cache
from pathlib import Path

from knotloom.files import atomic_path

__all__ = ["COLUMNS", "alexander_key", "build", "connect", "fold", "index_path"]

#: The columns of the ``knots`` table, in order.
COLUMNS = (
    "name",  # KnotInfo's name, 3_1 or 13n_5110
    "key",  # the name folded by fold()
    "dt_key",  # the Dowker-Thistlethwaite name folded, 8a_12 -> 8a12
    "crossings",
    "gauss",
    "pd",
    "dt",
    "dt_name",
    "genus",
    "tau",  # |tau|: a mirror image has the opposite sign
    "det",
    "alexander",  # alexander_key() of the Alexander polynomial
)
_SCHEMA = 1  # bump when COLUMNS change, so old cache files are not read


def fold(name: str) -> str:
    """Fold the spellings of one name together: 8a_12, K8a12 and 8A12 agree.

    >>> fold("K8a12"), fold("8a_12"), fold("13n-5110")
    ('8a12', '8a12', '13n5110')
    """
    key = name.strip().lower().replace("-", "_")
    key = re.sub(r"^k(?=[0-9])", "", key)
    return key.replace("_", "")


def alexander_key(coefficients: Mapping[int, int]) -> str:
    """The Alexander polynomial up to units ``±t^k``, as text: the coefficients
    from the lowest power, the first made positive.

    >>> alexander_key({-1: 1, 0: -1, 1: 1}), alexander_key({3: -2, 4: 3, 5: -2})
    ('1,-1,1', '2,-3,2')
    """
    powers = [p for p, c in coefficients.items() if c]
    if not powers:
        return "0"
    low, high = min(powers), max(powers)
    values = [coefficients.get(p, 0) for p in range(low, high + 1)]
    sign = 1 if values[0] > 0 else -1
    return ",".join(str(sign * v) for v in values)


def _parse_alexander(text: str) -> dict[int, int]:
    """KnotInfo's ``2-3*t+ 2*t^2`` as powers to coefficients."""
    out: dict[int, int] = {}
    for sign, number, t, power in re.findall(
        r"([+-]?)\s*(\d*)\s*\*?\s*(t?)(?:\^\(?(-?\d+)\)?)?", text.replace(" ", "")
    ):
        if not number and not t:
            continue
        p = (int(power) if power else 1) if t else 0
        c = int(number) if number else 1
        out[p] = out.get(p, 0) + (-c if sign == "-" else c)
    return out


def _rows() -> Iterator[tuple[object, ...]]:
    import database_knotinfo  # the 1.5 s parse this module exists to do once

    for row in database_knotinfo.link_list():
        crossings = row.get("crossing_number", "")
        if not crossings.isdigit() or int(crossings) == 0:
            continue  # the header rows and the unknot
        dt_name = row.get("dt_name") or ""

        def number(column: str, row: dict[str, str] = row) -> int | None:
            with contextlib.suppress(TypeError, ValueError):
                return int(row[column])
            return None

        tau = number("ozsvath_szabo_tau_invariant")
        yield (
            row["name"],
            fold(row["name"]),
            fold(dt_name) if dt_name else None,
            int(crossings),
            row["gauss_notation"],
            row["pd_notation"],
            row["dt_notation"],
            dt_name,
            number("three_genus"),
            None if tau is None else abs(tau),
            number("determinant"),
            alexander_key(_parse_alexander(row.get("alexander_polynomial") or "")),
        )


def _fill(db: sqlite3.Connection) -> None:
    db.execute(f"CREATE TABLE knots ({', '.join(COLUMNS)})")
    db.executemany(f"INSERT INTO knots VALUES ({', '.join('?' * len(COLUMNS))})", _rows())
    db.execute("CREATE INDEX by_key ON knots (key)")
    db.execute("CREATE INDEX by_dt_key ON knots (dt_key)")
    db.execute("CREATE INDEX by_invariants ON knots (genus, tau, det)")
    db.execute(f"PRAGMA user_version = {_SCHEMA}")
    db.commit()


def build(path: Path) -> None:
    """Write the index to ``path`` atomically: a reader sees no file or all of it."""
    with atomic_path(path) as tmp:
        tmp.unlink()  # sqlite makes its own file; atomic_path renames it into place
        db = sqlite3.connect(tmp)
        try:
            _fill(db)
        finally:
            db.close()


def index_path() -> Path:
    """Where the index is cached: ``knotinfo-<version>-<schema>.sqlite`` in the
    user's cache directory."""
    import database_knotinfo  # cheap: its data are read by link_list() alone
    import platformdirs

    name = f"knotinfo-{database_knotinfo.version()}-{_SCHEMA}.sqlite"
    return platformdirs.user_cache_path("knotloom") / name


def _open(path: Path) -> sqlite3.Connection | None:
    """The index at ``path`` read-only, or None if it is missing, corrupt or old."""
    if not path.is_file():
        return None
    try:
        db = sqlite3.connect(f"{path.as_uri()}?mode=ro", uri=True, check_same_thread=False)
        if db.execute("PRAGMA user_version").fetchone()[0] == _SCHEMA:
            db.execute("SELECT count(*) FROM knots").fetchone()
            return db
        db.close()
    except sqlite3.DatabaseError:
        pass
    return None


@cache
def connect() -> sqlite3.Connection:
    """The index, built first if the cache has none (or a corrupt one)."""
    path = index_path()
    db = _open(path)
    if db is not None:
        return db
    try:
        build(path)
    except OSError:  # no writable cache directory: keep the index for this process
        db = sqlite3.connect(":memory:", check_same_thread=False)
        _fill(db)
        return db
    db = _open(path)
    if db is None:  # pragma: no cover - a file just built and unreadable
        raise OSError(f"the knot index at {path} cannot be read back")
    return db
