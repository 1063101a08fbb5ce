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

Labels are ASCII: digits 0-9 (a number below 10^9) or letters, digits and
``_``, at most :data:`MAX_LABEL` characters; one crossing is spelt one way
(``1`` and ``01`` together are refused, not merged). Brackets nest at most
:data:`MAX_NESTING` deep. Every problem is a
:class:`~knotloom.errors.KnotInputError` with a one-line message, found in time
linear in the text: the few regular expressions here repeat one character
class followed by characters it cannot match, so none can backtrack.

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
from typing import TypeAlias

import numpy as np

from knotloom.errors import KnotInputError
from knotloom.files import clipped
from knotloom.knots import table
from knotloom.knots.code import Code, with_signs_of
from knotloom.knots.dt import dt_passages
from knotloom.knots.pd import joined

__all__ = ["MAX_LABEL", "MAX_NESTING", "from_dt", "from_gauss", "from_name", "from_pd", "read_knot"]

MAX_LABEL = 9
"""The longest label, in characters: numbers stay below 10^9."""

MAX_NESTING = 16
"""The deepest brackets may nest: a PD code written ``PD[X[...], ...]`` needs 2."""

_TOO_BIG = 10**MAX_LABEL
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
# 1+2- -> 1+ 2-: a sign between a label and the next label's digit (or O/U and digit)
_RUN_ON = re.compile(r"(?<=[A-Za-z0-9_^])([+-])(?=[OUou]?[0-9])")
_BEFORE_SIGN = np.zeros(256, dtype=bool)
_BEFORE_SIGN[list(b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_^")] = True
_AFTER_SIGN = np.zeros(256, dtype=bool)
_AFTER_SIGN[list(b"OUou0123456789")] = True
_SEPARATOR = np.zeros(256, dtype=bool)  # what str.split and the commas split on
_SEPARATOR[list(b" \t\n\r\x0b\x0c\x1c\x1d\x1e\x1f,;")] = True
_POWERS = 10 ** np.arange(MAX_LABEL, dtype=np.int32)
_PAPER = re.compile(r"([A-Za-z0-9_]+)\^?([+-])")
_SIGNED = re.compile(r"([OUou])([A-Za-z0-9_]+)([+-])")
_INTEGER = re.compile(r"[+-]?[0-9]+")
_HEAD_WORDS = ("pd", "pD", "Pd", "PD", "x", "X", "dt", "dT", "Dt", "DT")
_HEADS = frozenset(_HEAD_WORDS)  # PD[...], X[...], DT[...]: the bracket is the element
_HEADS_COLON = _HEADS | {w + ":" for w in _HEAD_WORDS}
_PREFIXES = ("gauss", "pd", "dt")
_AFTER_PREFIX = frozenset("[({XOUou+-")
_DIGITS = frozenset("0123456789")
_NOT_WORD = str.maketrans(
    dict.fromkeys("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_")
)
_LEADING_ZERO = re.compile(r"(?<![0-9])0[0-9]")

Tree: TypeAlias = list["Tree | str | int"]
"""Parsed text: tokens and nested lists of them, one list per bracket."""


def read_knot(text: str) -> Code:
    """Turn a knot name or any supported code into a validated :class:`Code`."""
    if not isinstance(text, str) or not text.strip():
        raise KnotInputError("empty code: give a knot name or a Gauss, PD or DT code")
    kind, body = _prefix(text)
    if kind is None and table.looks_like_name(text):
        try:
            return from_name(text)
        except KnotInputError:
            _unsigned_end(text.strip())
            raise
    if kind in (None, "gauss") and (numbered := _numbered(body)) is not None:
        return numbered
    tree = _parse_brackets(body)
    if kind is None:
        kind = _detect(tree)
    if kind == "pd":
        return from_pd(tree)
    if kind == "dt":
        return from_dt(tree)
    return from_gauss(tree)


def _prefix(text: str) -> tuple[str | None, str]:
    """The notation a ``gauss:``, ``pd:`` or ``dt:`` prefix forces, and the text after it."""
    start = text.lstrip()
    for kind in _PREFIXES:
        if start[: len(kind)].lower() == kind:
            rest = start[len(kind) :].lstrip()
            if rest[:1] == ":":
                rest = rest[1:].lstrip()
            if rest[:1] and (rest[0] in _AFTER_PREFIX or rest[0].isdigit()):
                return kind, rest
    return None, text


def _unsigned_end(word: str) -> None:
    """Refuse a word that is no name but crossings written without spaces
    whose last sign is missing, ``1+2-3+1-2+3``, saying so."""
    last = word[max(word.rfind("+"), word.rfind("-"), word.rfind("\u2212")) + 1 :]
    if last != word and any(c in _DIGITS for c in last) and table.crossings_run(word + "+"):
        raise KnotInputError(
            f"{clipped(word)!r} is no knot name, nor a code: its last crossing "
            f"{clipped(last)!r} has no sign (+ or -)"
        )


def from_name(name: str) -> Code:
    """The Gauss code the table (or the alias) gives for this name.

    The crossing signs come from the table's PD code when both codes draw the
    same diagram, so the chirality is KnotInfo's PD's: its Gauss code and PD
    code can be mirror images of each other, and the PD is taken as the knot.
    """
    if not isinstance(name, str):
        raise KnotInputError(f"a knot name is text, not {type(name).__name__}")
    entry = table.lookup(name)
    knot = entry if isinstance(entry, table.TableKnot) else table.knot(entry.knot)
    code = from_gauss(_parse_brackets(entry.gauss))
    code = with_signs_of(code, from_pd(_parse_brackets(knot.pd))) or code
    return dataclasses.replace(code, name=knot.name, notation="table")


def _parse_brackets(text: str) -> Tree:
    """Nested lists of tokens; every kind of bracket counts, as do X[...] and PD[...]."""
    text = text.translate(_NORMALISE).replace("^[+]", "^+").replace("^[-]", "^-")  # 1^{+}
    if _runs_on(text):
        text = _RUN_ON.sub(r"\1 ", text)
    if "[" not in text and "]" not in text:
        return list(text.replace(",", " ").split())  # a flat code: no bracket to nest
    words = text.replace(",", " ").replace("[", " [ ").replace("]", " ] ").split()
    root: Tree = []
    stack = [root]
    for token in words:
        if token == "[":
            if len(stack) > MAX_NESTING:
                raise KnotInputError(
                    f"brackets nested more than {MAX_NESTING} deep: a PD code needs 2"
                )
            top = stack[-1]
            last = top[-1] if top and isinstance(top[-1], str) else None
            if last in _HEADS_COLON:
                top.pop()
            elif last == ":" and len(top) > 1 and isinstance(top[-2], str) and top[-2] in _HEADS:
                del top[-2:]
            child: Tree = []
            top.append(child)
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


def _runs_on(text: str) -> bool:
    """Whether a sign may sit between a label and the next label (``1+2-``), the
    one case :data:`_RUN_ON` rewrites: a test at numpy speed, since a code of
    10^6 crossings is 14 MB of text that the regular expression takes a second on."""
    if not text.isascii():
        return _RUN_ON.search(text) is not None
    b = np.frombuffer(text.encode("ascii"), dtype=np.uint8)
    sign = np.flatnonzero((b[1:-1] == ord("+")) | (b[1:-1] == ord("-"))) + 1
    return bool((_BEFORE_SIGN[b[sign - 1]] & _AFTER_SIGN[b[sign + 1]]).any())


def _detect(tree: Tree) -> str:
    if list in set(map(type, tree)):
        return "pd" if all(isinstance(t, list) and len(t) == 4 for t in tree) else "gauss"
    if tree and _all_integers(tree):
        values = _integers(tree, "code")
        if all(v % 2 == 0 and v != 0 for v in values) and len({abs(v) for v in values}) == len(
            values
        ):
            return "dt"
    return "gauss"


def _all_integers(tokens: Sequence[object]) -> bool:
    if set(map(type, tokens)) == {str}:
        return all(map(_INTEGER.fullmatch, tokens))  # type: ignore[arg-type]
    return all(_INTEGER.fullmatch(t) if isinstance(t, str) else type(t) is int for t in tokens)


def _tree(value: object, what: str) -> list[object]:
    """Text parsed, or a list or tuple taken as it is; anything else refused."""
    if isinstance(value, str):
        return list(_parse_brackets(value))
    if isinstance(value, list | tuple):
        return list(value)
    raise KnotInputError(f"a {what} is text or a list of tokens, not {type(value).__name__}")


def _flat(tree: Sequence[object], what: str) -> list[str | int]:
    kinds = set(map(type, tree))  # at C speed: one code may have 10^6 tokens
    if any(issubclass(t, list | tuple) for t in kinds):
        raise KnotInputError(
            f"this {what} has several components: links are not supported, give one knot"
        )
    if not tree:
        raise KnotInputError(f"empty {what}: a knot needs at least one crossing")
    if not kinds <= {str, int}:
        for t in tree:
            if not isinstance(t, str | int) or isinstance(t, bool):
                raise KnotInputError(f"{_show(t)} in the {what} is not a crossing")
    return list(tree)  # type: ignore[arg-type]  # every item was checked just above


def from_gauss(tree: Tree | str) -> Code:
    """A Gauss code: paper notation, KnotInfo's signed integers, or O/U with handedness.

    >>> print(from_gauss("1^+, 2^-, 1^-, 2^+"))
    1+ 2- 1- 2+
    """
    tokens = _flat(_tree(tree, "Gauss code"), "Gauss code")
    if _all_integers(tokens):
        values = np.array(_integers(tokens, "Gauss code"), dtype=np.int64)
        if not values.all():
            raise KnotInputError("crossing label 0 in a signed-integer Gauss code has no sign")
        return Code.from_numbers(np.abs(values), values > 0)
    words = _words(tokens, "Gauss code")
    if _SIGNED.fullmatch(words[0]):
        return _from_signed_gauss(words)
    signs = [w[-1:] for w in words]
    labels = [w[:-1] for w in words]
    if any("^" in w for w in labels):
        labels = [w[:-1] if w[-1:] == "^" else w for w in labels]
    if set(signs) - {"+", "-"} or not _are_labels(labels):
        bad = next(w for w in words if not _PAPER.fullmatch(w))
        _check_label(bad.rstrip("+-").rstrip("^"))
        raise KnotInputError(
            f"{clipped(bad)!r} is not a crossing: write a label then + or -, as in 3+ or 3^-"
        )
    over = [sign == "+" for sign in signs]
    return Code.from_entries(list(zip(_labels(labels), over, strict=True)))


def _numbered(text: str) -> Code | None:
    """A Gauss code written as numbers each followed by its sign, ``1+ 2- 3+``,
    read at numpy speed (a code of 10^6 crossings is 14 MB of text); None for
    any other text (a bracket, a name, a caret, a leading zero, a label too
    long), left to the general reading and its messages."""
    if not text.isascii():
        return None
    b = np.frombuffer(text.encode("ascii"), dtype=np.uint8)
    gap = _SEPARATOR[b]
    word = ~gap
    starts = np.flatnonzero(word & np.concatenate(([True], gap[:-1])))
    ends = np.flatnonzero(word & np.concatenate((gap[1:], [True])))  # each word's sign
    digits = ends - starts
    if len(starts) == 0 or digits.min() < 1 or digits.max() > MAX_LABEL:
        return None
    sign = b[ends]
    body = word.copy()
    body[ends] = False
    d = (b[body] - ord("0")).astype(np.int32)  # uint8: anything below '0' wraps past 9
    if ((sign != ord("+")) & (sign != ord("-"))).any() or (d > 9).any():
        return None
    if ((b[starts] == ord("0")) & (digits > 1)).any():
        return None  # 01: _spelt_once may have to refuse it
    offsets = np.concatenate(([0], np.cumsum(digits)[:-1]))
    place = np.repeat((offsets + digits).astype(np.int32), digits)
    place -= 1 + np.arange(len(d), dtype=np.int32)
    labels = np.add.reduceat(d * _POWERS[place], offsets)
    return Code.from_numbers(labels, sign == ord("+"))


def _from_signed_gauss(words: list[str]) -> Code:
    """O/U, the label, the crossing's sign: ``O1- U2- O3- U1- O2- U3-``."""
    labels = [w[1:-1] for w in words]
    if set(w[:1] for w in words) - set("OUou") or (
        set(w[-1:] for w in words) - {"+", "-"} or not _are_labels(labels)
    ):
        bad = next(w for w in words if not _SIGNED.fullmatch(w))
        _check_label(bad[1:-1])
        raise KnotInputError(
            f"{clipped(bad)!r} is not a crossing: in a signed Gauss code write O or U, "
            "the label, then the crossing's sign, as in O3-"
        )
    hand: dict[int | str, int] = {}
    entries = []
    for label, word in zip(_labels(labels), words, strict=True):
        sign = 1 if word[-1] == "+" else -1
        if hand.setdefault(label, sign) != sign:
            raise KnotInputError(f"crossing {label} is given both signs (+ and -)")
        entries.append((label, word[0] in "Oo"))
    return Code.from_entries(entries, handedness=hand, notation="signed-gauss")


def _are_labels(texts: list[str]) -> bool:
    """Every text a label's characters, ASCII letters, digits and _, none empty."""
    return min(map(len, texts), default=1) > 0 and not "".join(texts).translate(_NOT_WORD)


def _words(tokens: list[str | int], what: str) -> list[str]:
    """The tokens as ASCII text: a Unicode digit (``²``, Arabic-Indic digits)
    would otherwise pass for 0-9 in a label."""
    if set(map(type, tokens)) == {str}:
        words: list[str] = tokens  # type: ignore[assignment]
    else:
        words = [t if isinstance(t, str) else _text(t, what) for t in tokens]
    if not "".join(words).isascii():
        _ascii(next(w for w in words if not w.isascii()), what)
    return words


def _text(token: object, what: str) -> str:
    """An int token as text, checked for size first (``str()`` of a 5,000-digit
    int is itself an error); anything else refused."""
    if type(token) is int:
        if abs(token) >= _TOO_BIG:
            raise KnotInputError(
                f"a label in the {what} is {abs(token).bit_length()} bits long: "
                f"labels have at most {MAX_LABEL} digits"
            )
        return str(token)
    if isinstance(token, str):
        return token
    raise KnotInputError(f"{_show(token)} in the {what} is not an integer")


def _ascii(text: str, what: str) -> None:
    """Refuse text holding a character beyond ASCII, naming it."""
    if text.isascii():
        return
    c = next(c for c in text if not c.isascii())
    if c.isdigit() or c.isnumeric():
        raise KnotInputError(
            f"{c!r} in {clipped(text)!r} is not a digit 0-9: labels are written in ASCII"
        )
    raise KnotInputError(
        f"{c!r} in {clipped(text)!r} cannot be in a {what}: labels are ASCII letters, digits and _"
    )


def _check_label(text: str) -> None:
    if len(text) > MAX_LABEL:
        raise KnotInputError(
            f"label {clipped(text)!r} has {len(text)} characters: a label has at most {MAX_LABEL}"
        )


def _labels(texts: list[str]) -> list[int | str]:
    """Crossing labels: numbers where all digits, else names; at most
    :data:`MAX_LABEL` characters, and one number spelt one way."""
    if max(map(len, texts), default=0) > MAX_LABEL:
        _check_label(next(t for t in texts if len(t) > MAX_LABEL))
    _spelt_once(texts)
    return [int(t) if t.isdigit() else t for t in texts]


def _spelt_once(texts: Sequence[str]) -> None:
    """Refuse two spellings of one number, ``1`` and ``01`` (or ``-01`` and
    ``1``): they would be one crossing. Names are not numbers."""
    if _LEADING_ZERO.search(" ".join(texts)) is None:
        return  # without a leading zero, each number has one spelling
    spelt: dict[int, str] = {}
    for text in texts:
        digits = text.lstrip("+-")
        if digits.isdigit():
            first = spelt.setdefault(int(digits), digits)
            if first != digits:
                raise KnotInputError(
                    f"labels {first} and {digits} would be one crossing: write each label one way"
                )


def _integers(tokens: Sequence[object], what: str) -> list[int]:
    """Integer tokens (text or int) of at most :data:`MAX_LABEL` digits, each
    number spelt one way."""
    texts = [t if type(t) is str else _text(t, what) for t in tokens]
    if not all(map(_INTEGER.fullmatch, texts)):
        bad = next(t for t in texts if not _INTEGER.fullmatch(t))
        _ascii(bad, what)
        raise KnotInputError(f"{_show(bad)!r} in the {what} is not an integer")
    if max(map(len, texts), default=0) > MAX_LABEL:
        for t in texts:
            number = t.lstrip("+-")
            if len(number) > MAX_LABEL:
                raise KnotInputError(
                    f"label {clipped(t)!r} in the {what} has {len(number)} digits: "
                    f"labels have at most {MAX_LABEL}"
                )
    _spelt_once(texts)
    return list(map(int, texts))


def from_dt(tree: Tree | str) -> Code:
    """A DT code: crossing i joins passage 2i-1 and passage |a_i|.

    A positive entry means the odd passage is the over-crossing, a negative one
    that the even passage is.

    >>> from_dt([4, 6, 2]).crossings
    3
    """
    values = _integers(_flat(_tree(tree, "DT code"), "DT code"), "DT code")
    k = len(values)
    evens = sorted(abs(v) for v in values)
    if evens != list(range(2, 2 * k + 1, 2)):
        raise KnotInputError(
            f"malformed DT code: a DT code of {k} crossings lists each of 2, 4, ..., {2 * k} "
            "once (with a sign)"
        )
    return Code.from_entries(dt_passages(values), notation="dt")


def from_pd(tree: Tree | Sequence[Sequence[int]] | str) -> Code:
    """A PD code, as text, parsed text or a list of 4-tuples of ints.

    X[a, b, c, d] lists the strand labels counter-clockwise from the incoming
    under-strand a; the under-strand runs a -> c, and labels increase along the
    knot. The over-strand runs d -> b for a positive crossing.

    >>> from_pd([(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)]).handedness
    (1, 1, 1)
    """
    items: list[object] = [list(t) if isinstance(t, tuple) else t for t in _tree(tree, "PD code")]
    if items and all(isinstance(t, str | int) for t in items):
        items = [items]  # a single crossing lost its outer bracket
    crossings = []
    for item in items:
        if not isinstance(item, list) or len(item) != 4:
            raise KnotInputError(f"malformed PD code: {_show(item)} is not a crossing X[a,b,c,d]")
        crossings.append(item)
    flat = _integers([label for x in crossings for label in x], "PD code")
    crossings = [flat[i : i + 4] for i in range(0, len(flat), 4)]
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


def _show(item: object, depth: int = 0) -> str:
    """A token or element for a message: short, whatever its size or nesting."""
    if isinstance(item, list | tuple):
        if depth >= 2:
            return "[...]"
        shown = [_show(t, depth + 1) for t in item[:5]] + (["..."] if len(item) > 5 else [])
        return "[" + ",".join(shown) + "]"
    if isinstance(item, int) and not isinstance(item, bool) and abs(item) >= _TOO_BIG:
        return "<a long integer>"
    if isinstance(item, str | int | float):
        return clipped(str(item), 20)
    return f"<{type(item).__name__}>"
