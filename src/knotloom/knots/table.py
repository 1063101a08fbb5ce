"""The embedded knot table: KnotInfo's 12,965 prime knots up to 13 crossings.

The data come from the ``database-knotinfo`` package, so nothing is fetched at
run time. Knots are found by KnotInfo name (``3_1``, ``13n_5110``), by
Dowker-Thistlethwaite name (``8a_12``, also written ``K8a12``) and by a few
common aliases.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from functools import cache

from knotloom.errors import KnotInputError

__all__ = ["ALIASES", "Alias", "TableKnot", "knots", "looks_like_name", "lookup"]


@dataclass(frozen=True)
class TableKnot:
    """One row of the table, with its codes as KnotInfo writes them."""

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


@cache
def knots() -> tuple[TableKnot, ...]:
    """Every knot of the table with at least one crossing, in KnotInfo's order."""
    import database_knotinfo

    rows = database_knotinfo.link_list()
    out = []
    for row in rows:
        crossings = row.get("crossing_number", "")
        if not crossings.isdigit() or int(crossings) == 0:
            continue  # the header row and the unknot
        out.append(
            TableKnot(
                name=row["name"],
                crossings=int(crossings),
                gauss=row["gauss_notation"],
                pd=row["pd_notation"],
                dt=row["dt_notation"],
                dt_name=row.get("dt_name") or "",
            )
        )
    return tuple(out)


@cache
def _index() -> dict[str, TableKnot]:
    index: dict[str, TableKnot] = {}
    for knot in knots():
        index[_key(knot.name)] = knot
        if knot.dt_name:
            index.setdefault(_key(knot.dt_name), knot)
    return index


def _key(name: str) -> str:
    """Fold the spellings of one name together: 8a_12, K8a12 and 8A12 agree."""
    key = name.strip().lower().replace("-", "_")
    key = re.sub(r"^k(?=\d)", "", key)
    return key.replace("_", "")


def looks_like_name(text: str) -> bool:
    """True for text meant as a name: one word that is not a run of crossings.

    >>> looks_like_name("8_18"), looks_like_name("K8a12"), looks_like_name("1+ 2- 1- 2+")
    (True, True, False)
    """
    text = text.strip()
    if re.search(r"[\s,\[\]{}()]", text):
        return False
    return not re.fullmatch(r"([OUou]?\w+?\^?[+\-\u2212])+", text)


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
    if _key(text) in ("01", "unknot"):
        raise KnotInputError("0_1 is the unknot: it has no crossings to weave")
    knot = _index().get(_key(text))
    if knot is not None:
        return knot
    raise KnotInputError(f"unknown knot name {text!r}{_suggest(text)}")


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
    candidates = list(ALIASES) + [k.name for k in knots()]
    near = difflib.get_close_matches(text.lower(), candidates, n=3, cutoff=0.6)
    return f"; did you mean {', '.join(near)}?" if near else ""
