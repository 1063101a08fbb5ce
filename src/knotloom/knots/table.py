"""The embedded knot tables: KnotInfo's 12,965 prime knots up to 13 crossings,
and the Hoste-Thistlethwaite tables' 300,265 of 14 and 15.

The data come from installed packages (``database-knotinfo``, read through
:mod:`knotloom.knots.index`, and ``snappy-15-knots``, read by
:mod:`knotloom.knots.ht`), so nothing is fetched at run time. Knots are found by
KnotInfo name (``3_1``, ``13n_5110``), by Dowker-Thistlethwaite name (``8a_12``,
also written ``K8a12``; beyond 13 crossings the only names, ``K14a1``,
``K15n81556``) and by a few common aliases.

>>> lookup("K15n81556").crossings, len(knots(3))
(15, 1)
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from functools import cache

from knotloom.errors import KnotInputError
from knotloom.files import clipped
from knotloom.knots import ht, index
from knotloom.knots.dt import signed_gauss

__all__ = [
    "ALIASES",
    "Alias",
    "TableKnot",
    "crossings_run",
    "knot",
    "knots",
    "looks_like_name",
    "lookup",
    "with_determinant",
    "with_invariants",
]


@dataclass(frozen=True)
class TableKnot:
    """One row of the table, with its codes as KnotInfo writes them.

    Beyond 13 crossings ``gauss`` and ``dt`` come from the tables' DT code, and
    ``pd`` is filled by :func:`lookup` alone (``""`` from :func:`knots`, which
    reads 300,265 of them for WEAVE's census, where the Gauss code is enough).
    """

    name: str
    crossings: int
    gauss: str
    pd: str
    dt: str
    dt_name: str


@dataclass(frozen=True)
class Alias:
    """A common name for a knot, with the Gauss code the paper draws it with."""

    name: str
    knot: str
    gauss: str


ALIASES: dict[str, Alias] = {
    a.name: a
    for a in (
        Alias("double-coin", "8_18", "1+ 2- 3+ 4- 5+ 6- 2+ 7- 4+ 8- 6+ 1- 7+ 3- 8+ 5-"),
        Alias("figure-eight", "4_1", "1+ 2- 3+ 4- 2+ 1- 4+ 3-"),
        Alias("overhand", "3_1", "1+ 2- 3+ 1- 2+ 3-"),
        Alias("trefoil", "3_1", "1+ 2- 3+ 1- 2+ 3-"),
    )
}


_FIELDS = "name, crossings, gauss, pd, dt, dt_name"


def knots(max_crossings: int = 13) -> tuple[TableKnot, ...]:
    """Every knot of the tables with 1 to ``max_crossings`` crossings, KnotInfo's
    first, in the tables' order."""
    found = _knotinfo()
    if max_crossings < 13:
        return tuple(k for k in found if k.crossings <= max_crossings)
    for crossings in ht.installed():
        if crossings <= max_crossings:
            found += _beyond(crossings)
    return found


@cache
def _knotinfo() -> tuple[TableKnot, ...]:
    rows = index.connect().execute(f"SELECT {_FIELDS} FROM knots ORDER BY rowid")
    return tuple(TableKnot(*row) for row in rows)


@cache
def _beyond(crossings: int) -> tuple[TableKnot, ...]:
    return tuple(_ht_knot(name, text, with_pd=False) for name, text in ht.rows(crossings))


def _ht_knot(name: str, text: str, with_pd: bool = True) -> TableKnot:
    dt, _ = ht.decode(text)
    pd = str([list(x) for x in ht.pd(text)]) if with_pd else ""
    return TableKnot(name, len(dt), str(signed_gauss(dt)), pd, str(dt), name)


def with_invariants(genus: int, tau: int, det: int, alexander: str) -> list[TableKnot]:
    """The knots with this genus, |tau|, determinant and Alexander polynomial
    (as :func:`~knotloom.knots.index.alexander_key` writes it)."""
    rows = index.connect().execute(
        f"SELECT {_FIELDS} FROM knots WHERE genus = ? AND tau = ? AND det = ? "
        "AND alexander = ? ORDER BY rowid",
        (genus, tau, det, alexander),
    )
    return [TableKnot(*row) for row in rows]


def with_determinant(crossings: int, det: int) -> list[TableKnot]:
    """The knots of this crossing number and determinant, in table order."""
    rows = index.connect().execute(
        f"SELECT {_FIELDS} FROM knots WHERE crossings = ? AND det = ? ORDER BY rowid",
        (crossings, det),
    )
    return [TableKnot(*row) for row in rows]


def _find(name: str) -> TableKnot | None:
    """The knot with this KnotInfo name, else with this DT name."""
    key = index.fold(name)
    db = index.connect()
    for column in ("key", "dt_key"):
        row = db.execute(f"SELECT {_FIELDS} FROM knots WHERE {column} = ?", (key,)).fetchone()
        if row is not None:
            return TableKnot(*row)
    return None


def looks_like_name(text: str) -> bool:
    """True for text meant as a name: one word that is not a run of crossings.

    >>> looks_like_name("8_18"), looks_like_name("K8a12"), looks_like_name("1+ 2- 1- 2+")
    (True, True, False)
    >>> looks_like_name("1+2-O3+U1-2^+3-"), looks_like_name("1+2-3+1-2+3")
    (False, True)
    """
    words = text.split(maxsplit=1)
    if len(words) != 1 or any(c in words[0] for c in ",[]{}()"):
        return False
    return not crossings_run(words[0])


_ONE_SIGN = str.maketrans({"-": "+", "\u2212": "+"})


def crossings_run(word: str) -> bool:
    """True when ``word`` is crossings written without spaces: labels (letters,
    digits, _), each followed by an optional ``^`` and a sign. Split at the
    signs rather than matched by a pattern, in time linear in the word.

    >>> crossings_run("O1+U2-"), crossings_run("O1+U2"), crossings_run("double-coin")
    (True, False, False)
    """
    pieces = word.translate(_ONE_SIGN).split("+")
    if len(pieces) < 2 or pieces[-1]:
        return False
    for piece in pieces[:-1]:
        label = piece[:-1] if piece.endswith("^") else piece
        if not label.replace("_", "a").isalnum():
            return False
    return True


def lookup(name: str) -> TableKnot | Alias:
    """The table knot or alias with this name.

    >>> lookup("K3a1").name
    '3_1'
    >>> lookup("double-coin").knot
    '8_18'
    """
    text = name.strip()
    alias = ALIASES.get(text.lower())
    if alias is not None:
        return alias
    if index.fold(text) in ("01", "unknot"):
        raise KnotInputError("0_1 is the unknot: it has no crossings to weave")
    knot = _find(text)
    if knot is not None:
        return knot
    found = ht.find(text)
    if found is not None:
        return _ht_knot(*found)
    raise KnotInputError(
        f"unknown knot name {clipped(text)!r}: the tables searched are KnotInfo's, "
        "3 to 13 crossings (3_1, 13n_5110, or by DT name, 8a_12), and "
        f"Hoste-Thistlethwaite's, 14 and 15 (K14a1, K15n81556){_suggest(text)}"
    )


def knot(name: str) -> TableKnot:
    """The table knot with this name, an alias taken to the knot it names.

    >>> knot("double-coin").name
    '8_18'
    """
    entry = lookup(name)
    if isinstance(entry, Alias):
        entry = lookup(entry.knot)
    assert isinstance(entry, TableKnot)  # every alias names a table knot
    return entry


def _suggest(text: str) -> str:
    candidates = list(ALIASES) + [k.name for k in _knotinfo()]
    near = difflib.get_close_matches(text.lower(), candidates, n=3, cutoff=0.6)
    return f"; did you mean {', '.join(near)}?" if near else ""
