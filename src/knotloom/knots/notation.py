"""Read a knot from a name or a code: the one entry point of knotloom's input.

Accepted, with the notation detected from the text (or forced by a prefix
``gauss:``, ``pd:`` or ``dt:``):

- a name from the table or an alias: ``8_18``, ``K8a12``, ``double-coin``;
- a Gauss code in the paper's notation, ``1+ 2- 3+ 1- 2+ 3-`` or
  ``1^+, 2^-, ...``, or as KnotInfo writes it, ``[1, -2, 3, -1, 2, -3]``
  (positive means over);
- a Gauss code that also carries each crossing's sign, so the chirality is
  fixed: ``O1- U2- O3- U1- O2- U3-`` (O/U for over/under, then the label, then
  the crossing's handedness);
- a PD code in the KnotTheory/KnotInfo convention, ``[[1,5,2,4],[3,1,4,6],[5,3,6,2]]``
  or ``PD[X[1,5,2,4], ...]``;
- a DT code, ``[4, 6, 2]`` or ``DT: [(4, 6, 2)]``.

Every problem is a :class:`~knotloom.errors.KnotInputError` with a one-line message.

>>> print(read_knot("[4, 6, 2]"))
1+ 2- 3+ 1- 2+ 3-
>>> read_knot("PD[X[1,5,2,4], X[3,1,4,6], X[5,3,6,2]]").handedness
(1, 1, 1)
>>> read_knot("1+ 2- 3+ 1- 2+").labels
Traceback (most recent call last):
...
knotloom.errors.KnotInputError: crossing 3 appears once; every crossing appears twice
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Sequence

from knotloom.errors import KnotInputError
from knotloom.knots import table
from knotloom.knots.code import Code, with_signs_of
from knotloom.knots.dt import dt_passages
from knotloom.knots.pd import joined

__all__ = ["from_dt", "from_gauss", "from_name", "from_pd", "read_knot"]

_PREFIX = re.compile(r"^\s*(gauss|pd|dt)\s*:?\s*(?=[\[\({\dXOUou+-])", re.IGNORECASE)
_NORMALISE = str.maketrans(
    {
        "\u2212": "-",
        "\u2013": "-",
        "\u207a": "+",
        "\u207b": "-",  # minus, en dash, superscripts
        "{": "[",
        "}": "]",
        "(": "[",
        ")": "]",
        ";": ",",
    }
)
_PAPER_TOKEN = re.compile(r"(?P<label>\w+?)\^?(?P<sign>[+-])")
_SIGNED_TOKEN = re.compile(r"(?P<ou>[OU])(?P<label>\w+?)(?P<sign>[+-])", re.IGNORECASE)
_INT = re.compile(r"[+-]?\d+")

Tree = list["Tree | str"]


def read_knot(text: str) -> Code:
    """Turn a knot name or any supported code into a validated :class:`Code`."""
    if not isinstance(text, str) or not text.strip():
        raise KnotInputError("empty code: give a knot name or a Gauss, PD or DT code")
    prefix = _PREFIX.match(text)
    if prefix is None and table.looks_like_name(text):
        return from_name(text)
    body = text[prefix.end() :] if prefix else text
    kind = prefix.group(1).lower() if prefix else None
    tree = _parse_brackets(body)
    if kind is None:
        kind = _detect(tree)
    if kind == "pd":
        return from_pd(tree)
    if kind == "dt":
        return from_dt(tree)
    return from_gauss(tree)


def from_name(name: str) -> Code:
    """The Gauss code the table (or the alias) gives for this name.

    The crossing signs come from the table's PD code when both codes draw the
    same diagram, so the chirality is KnotInfo's PD's: its Gauss code and PD
    code can be mirror images of each other, and the PD is taken as the knot.
    """
    entry = table.lookup(name)
    knot = entry if isinstance(entry, table.TableKnot) else table.knot(entry.knot)
    code = from_gauss(_parse_brackets(entry.gauss))
    code = with_signs_of(code, from_pd(_parse_brackets(knot.pd))) or code
    return dataclasses.replace(code, name=knot.name, notation="table")


def _parse_brackets(text: str) -> Tree:
    """Nested lists of tokens; every kind of bracket counts, as do X[...] and PD[...]."""
    text = text.translate(_NORMALISE)
    text = re.sub(r"\^\[([+-])\]", r"^\1", text)  # 1^{+} -> 1^+
    text = re.sub(r"(?<=[\w^])([+-])(?=[OUou]?\d)", r"\1 ", text)  # 1+2-... -> 1+ 2- ...
    text = re.sub(r"\b(PD|X|DT)\s*:?\s*(?=\[)", "", text, flags=re.IGNORECASE)
    root: Tree = []
    stack = [root]
    for token in re.findall(r"\[|\]|[^\s,\[\]]+", text):
        if token == "[":
            child: Tree = []
            stack[-1].append(child)
            stack.append(child)
        elif token == "]":
            if len(stack) == 1:
                raise KnotInputError("unbalanced brackets: a ']' has no '['")
            stack.pop()
        else:
            stack[-1].append(token)
    if len(stack) != 1:
        raise KnotInputError("unbalanced brackets: a '[' is not closed")
    while len(root) == 1 and isinstance(root[0], list):
        root = root[0]
    return root


def _detect(tree: Tree) -> str:
    if any(isinstance(t, list) for t in tree):
        return "pd" if all(isinstance(t, list) and len(t) == 4 for t in tree) else "gauss"
    tokens = [t for t in tree if isinstance(t, str)]
    if tree and len(tokens) == len(tree) and all(_INT.fullmatch(t) for t in tokens):
        values = [int(t) for t in tokens]
        if all(v % 2 == 0 and v != 0 for v in values) and len({abs(v) for v in values}) == len(
            values
        ):
            return "dt"
    return "gauss"


def _flat(tree: Tree, what: str) -> list[str]:
    if any(isinstance(t, list) for t in tree):
        raise KnotInputError(
            f"this {what} has several components: links are not supported, give one knot"
        )
    if not tree:
        raise KnotInputError(f"empty {what}: a knot needs at least one crossing")
    return [t for t in tree if isinstance(t, str)]


def from_gauss(tree: Tree) -> Code:
    """A Gauss code: paper notation, KnotInfo's signed integers, or O/U with handedness."""
    tokens = _flat(tree, "Gauss code")
    if all(_INT.fullmatch(t) for t in tokens):
        if any(int(t) == 0 for t in tokens):
            raise KnotInputError("crossing label 0 in a signed-integer Gauss code has no sign")
        return Code.from_entries([(abs(int(t)), int(t) > 0) for t in tokens])
    if _SIGNED_TOKEN.fullmatch(tokens[0]):
        return _from_signed_gauss(tokens)
    entries: list[tuple[int | str, bool]] = []
    for token in tokens:
        match = _PAPER_TOKEN.fullmatch(token)
        if match is None:
            raise KnotInputError(
                f"{token!r} is not a crossing: write a label then + or -, as in 3+ or 3^-"
            )
        entries.append((_label(match["label"]), match["sign"] == "+"))
    return Code.from_entries(entries)


def _from_signed_gauss(tokens: list[str]) -> Code:
    entries: list[tuple[int | str, bool]] = []
    hand: dict[int | str, int] = {}
    for token in tokens:
        match = _SIGNED_TOKEN.fullmatch(token)
        if match is None:
            raise KnotInputError(
                f"{token!r} is not a crossing: in a signed Gauss code write O or U, the label, "
                "then the crossing's sign, as in O3-"
            )
        label = _label(match["label"])
        sign = 1 if match["sign"] == "+" else -1
        if hand.setdefault(label, sign) != sign:
            raise KnotInputError(f"crossing {label} is given both signs (+ and -)")
        entries.append((label, match["ou"].upper() == "O"))
    return Code.from_entries(entries, handedness=hand, notation="signed-gauss")


def _label(text: str) -> int | str:
    return int(text) if text.isdigit() else text


def _ints(tokens: Sequence[object], what: str) -> list[int]:
    out = []
    for token in tokens:
        if isinstance(token, int) and not isinstance(token, bool):
            out.append(token)
            continue
        if not isinstance(token, str) or not _INT.fullmatch(token):
            raise KnotInputError(f"{token!r} in the {what} is not an integer")
        out.append(int(token))
    return out


def from_dt(tree: Tree) -> Code:
    """A DT code: crossing i joins passage 2i-1 and passage |a_i|.

    A positive entry means the odd passage is the over-crossing, a negative one
    that the even passage is.
    """
    values = _ints(_flat(tree, "DT code"), "DT code")
    k = len(values)
    evens = sorted(abs(v) for v in values)
    if evens != list(range(2, 2 * k + 1, 2)):
        raise KnotInputError(
            f"malformed DT code: a DT code of {k} crossings lists each of 2, 4, ..., {2 * k} "
            "once (with a sign)"
        )
    return Code.from_entries(dt_passages(values), notation="dt")


def from_pd(tree: Tree | list[tuple[int, int, int, int]]) -> Code:
    """A PD code, parsed text or a list of 4-tuples of ints.

    X[a, b, c, d] lists the strand labels counter-clockwise from the incoming
    under-strand a; the under-strand runs a -> c, and labels increase along the
    knot. The over-strand runs d -> b for a positive crossing."""
    items: list[object] = [list(t) if isinstance(t, tuple) else t for t in tree]
    if items and all(isinstance(t, str | int) for t in items):
        items = [items]  # a single crossing lost its outer bracket
    crossings = []
    for item in items:
        if not isinstance(item, list) or len(item) != 4:
            raise KnotInputError(f"malformed PD code: {_show(item)} is not a crossing X[a,b,c,d]")
        crossings.append(_ints(item, "PD code"))
    if not crossings:
        raise KnotInputError("empty PD code: a knot needs at least one crossing")
    n = 2 * len(crossings)
    counts: dict[int, int] = {}
    for x in crossings:
        for label in x:
            counts[label] = counts.get(label, 0) + 1
    low = min(counts)
    if sorted(counts) != list(range(low, low + n)) or set(counts.values()) != {2}:
        raise KnotInputError(
            f"malformed PD code: {len(crossings)} crossings need strand labels "
            f"{low}..{low + n - 1}, each used exactly twice"
        )
    if _components(crossings) > 1:
        raise KnotInputError(
            "this PD code has several components: links are not supported, give one knot"
        )

    def succ(label: int) -> int:
        return low + (label - low + 1) % n

    head: dict[int, tuple[int, bool]] = {}  # strand label -> (crossing, over) where it ends
    hand: dict[int, int] = {}
    for i, (a, b, c, d) in enumerate(crossings, start=1):
        if c != succ(a):
            raise KnotInputError(
                f"malformed PD code: in X{[a, b, c, d]} the under-strand {a} -> {c} "
                "does not follow the knot's labels"
            )
        if a == b or c == d or (b == succ(d) and not (a == d or b == c)):
            over_in, sign = d, 1
        elif a == d or b == c or d == succ(b):
            over_in, sign = b, -1
        else:
            raise KnotInputError(
                f"malformed PD code: in X{[a, b, c, d]} the over-strand labels are not consecutive"
            )
        hand[i] = sign
        head[a] = (i, False)
        head[over_in] = (i, True)
    if len(head) != n:
        raise KnotInputError("malformed PD code: some strand enters two crossings")
    entries = [head[low + j] for j in range(n)]
    return Code.from_entries(list(entries), handedness=hand, notation="pd")


def _components(crossings: list[list[int]]) -> int:
    """Count link components: strands are joined through each crossing."""
    find = joined(pair for a, b, c, d in crossings for pair in ((a, c), (b, d)))
    return len({find(label) for x in crossings for label in x})


def _show(item: object) -> str:
    if isinstance(item, list):
        return "[" + ",".join(_show(t) for t in item) + "]"
    return str(item)
