"""Hypothesis strategies for hostile input: knot codes (paper, Gauss, signed,
PD, DT, names), random and corrupted; parsed trees for the ``from_*``
readers; curve files and JSON documents, corrupted.

Shared by the property tests (small budgets) and ``benchmarks/fuzz.py`` (a
long run), so that both throw the same inputs at knotloom's entry points.
"""

from __future__ import annotations

import json

from hypothesis import strategies as st

from knotloom.knots import table

__all__ = [
    "JUNK",
    "UNICODE_DIGITS",
    "curve_files",
    "gauss_codes",
    "hostile_texts",
    "json_texts",
    "knot_texts",
    "trees",
]

UNICODE_DIGITS = (
    "\u00b9\u00b2\u00b3\u2074\u2075\u2076\u2077\u2078\u2079\u2070",  # superscripts 1-9, 0
    "".join(chr(0x0661 + i) for i in range(9)) + "\u0660",  # Arabic-Indic, which int() reads
    "".join(chr(0xFF11 + i) for i in range(9)) + "\uff10",  # fullwidth
)
"""Digits 1 to 9 and 0 that are not ASCII."""

JUNK = ["x", "+", "--", "1^^+", "0", "[", "]", "é", "2.5", "²", "\u0661", "01", "0" * 12, ":"]
"""Tokens a corrupted code is given in place of one of its own."""


@st.composite
def gauss_codes(draw: st.DrawFn, max_crossings: int = 14) -> list[int]:
    """A valid Gauss code as KnotInfo writes it: signed integers, over positive."""
    k = draw(st.integers(1, max_crossings))
    entries = [(lab, sign) for lab in range(1, k + 1) for sign in (1, -1)]
    order = draw(st.permutations(entries))
    return [lab * sign for lab, sign in order]


def _corrupt(draw: st.DrawFn, tokens: list[str]) -> list[str]:
    tokens = list(tokens)
    for _ in range(draw(st.integers(0, 3))):
        action = draw(st.sampled_from(["drop", "dup", "swap", "junk", "flip", "zero", "huge"]))
        if not tokens:
            break
        i = draw(st.integers(0, len(tokens) - 1))
        if action == "drop":
            del tokens[i]
        elif action == "dup":
            tokens.insert(i, tokens[i])
        elif action == "swap":
            j = draw(st.integers(0, len(tokens) - 1))
            tokens[i], tokens[j] = tokens[j], tokens[i]
        elif action == "junk":
            tokens[i] = draw(st.sampled_from(JUNK))
        elif action == "zero":  # 3+ -> 03+: a second spelling of a label
            tokens[i] = _zero(tokens[i])
        elif action == "huge":
            tokens[i] = "9" * draw(st.sampled_from([10, 400, 5000])) + tokens[i][-1:]
        else:
            tokens[i] = tokens[i].translate(str.maketrans("+-", "-+"))
    return tokens


def _zero(token: str) -> str:
    first = next((k for k, c in enumerate(token) if c.isdigit()), None)
    return token if first is None else token[:first] + "0" + token[first:]


@st.composite
def knot_texts(draw: st.DrawFn) -> str:
    """A knot's code or name in one of the notations, maybe corrupted."""
    signed = draw(gauss_codes())
    style = draw(st.sampled_from(["paper", "packed", "list", "signed", "dt", "pd", "name"]))
    if style in ("paper", "packed"):
        tokens = [f"{abs(x)}{'+' if x > 0 else '-'}" for x in signed]
        return ("" if style == "packed" else " ").join(_corrupt(draw, tokens))
    if style == "list":
        return "[" + ", ".join(_corrupt(draw, [str(x) for x in signed])) + "]"
    if style == "signed":
        hand = {abs(x): draw(st.sampled_from("+-")) for x in signed}
        tokens = [f"{'O' if x > 0 else 'U'}{abs(x)}{hand[abs(x)]}" for x in signed]
        return draw(st.sampled_from(["", " "])).join(_corrupt(draw, tokens))
    knot = draw(st.sampled_from(table.knots()[:400]))
    if style == "name":
        return draw(st.sampled_from([knot.name, knot.name + "x", "K" + knot.dt_name, knot.dt_name]))
    text = knot.dt if style == "dt" else knot.pd
    return style + ":" + ",".join(_corrupt(draw, text.split(",")))


@st.composite
def hostile_texts(draw: st.DrawFn) -> str:
    """What a hostile user types: a long word (the backtracking cases), brackets
    nested deep, Unicode digits, labels of thousands of digits, runs of spaces
    after a prefix, random text; or a corrupted code."""
    kind = draw(
        st.sampled_from(["code", "word", "deep", "unicode", "long-label", "spaces", "random"])
    )
    if kind == "word":
        piece = draw(st.sampled_from(["O1+", "1+", "1^+", "a", "1", "+", "^", "O", "X["]))
        tail = draw(st.sampled_from(["", "x", "1", "+", "-"]))
        return piece * draw(st.integers(1, 3400)) + tail
    if kind == "deep":
        depth = draw(st.integers(1, 2000))
        inner = draw(st.sampled_from(["1", "1,5,2,4", "1+ 1-", ""]))
        close = depth - draw(st.integers(0, 1))
        return draw(st.sampled_from(["", "pd: ", "dt: "])) + "[" * depth + inner + "]" * close
    if kind == "unicode":
        code = draw(knot_texts())
        digits = draw(st.sampled_from(UNICODE_DIGITS))
        pick = draw(st.randoms(use_true_random=False))
        return "".join(
            digits[int(c) - 1] if c in "0123456789" and pick.random() < 0.3 else c for c in code
        )
    if kind == "long-label":
        n = draw(st.sampled_from([10, 4300, 5000]))
        return draw(
            st.sampled_from(
                [
                    f"{'1' * n}+ 2- {'1' * n}- 2+",
                    f"[{'1' * n}, -2, -{'1' * n}, 2]",
                    f"pd: [[1,5,2,4],[3,1,4,6],[5,3,6,{'2' * n}]]",
                    f"dt: [4, 6, {'2' * n}]",
                    f"O{'1' * n}+ U{'1' * n}+",
                    f"K14a{'1' * n}",
                ]
            )
        )
    if kind == "spaces":
        prefix = draw(st.sampled_from(["pd", "dt", "gauss", "X", "PD"]))
        return prefix + " " * draw(st.integers(0, 20000)) + draw(st.sampled_from(["!", ":", "["]))
    if kind == "random":
        return draw(st.text(max_size=200))
    return draw(knot_texts())


def trees() -> st.SearchStrategy[object]:
    """What a caller might hand ``from_gauss``, ``from_pd`` or ``from_dt``
    instead of parsed text: nested lists and tuples of tokens of any type."""
    leaf = st.one_of(
        st.text(max_size=12),
        st.integers(-20, 20),
        st.sampled_from([10**9, -(10**400), 2**64, True, None, 2.5, float("nan"), b"1"]),
    )
    nested = st.recursive(
        leaf, lambda inner: st.lists(inner, max_size=6) | st.tuples(inner, inner), max_leaves=30
    )
    return st.one_of(nested, st.lists(st.lists(st.integers(-3, 12), min_size=4, max_size=4)))


_NUMBERS = [
    "1e400",
    "-1e400",
    str(10**400),
    "9" * 5000,
    "NaN",
    "Infinity",
    "-Infinity",
    "nan",
    "inf",
    "1e7",
    "12345678901",
    "true",
    "null",
    '"4"',
    "0x10",
    "\uff11",
    "",
]


@st.composite
def curve_files(draw: st.DrawFn) -> tuple[str, bytes]:
    """A curve file's name and bytes: a valid string of 2 to 12 points as JSON
    (a list, ``{"points"}``, a plan) or CSV (with or without a header, or
    whitespace-separated), often corrupted: wrong types, missing keys, text,
    UTF-16, deep nesting, numbers beyond float range, NaN, junk bytes."""
    n = draw(st.integers(2, 12))
    coords = st.floats(-500, 500, allow_nan=False, allow_infinity=False).map(lambda v: round(v, 3))
    points = [[draw(coords) for _ in range(3)] for _ in range(n)]
    form = draw(st.sampled_from(["list", "points", "plan", "csv", "header", "spaces"]))
    cells = [[json.dumps(v) for v in p] for p in points]
    for _ in range(draw(st.integers(0, 2))):  # a cell replaced by something else
        i, j = draw(st.integers(0, n - 1)), draw(st.integers(0, 2))
        cells[i][j] = draw(st.sampled_from(_NUMBERS))
    if form in ("csv", "header", "spaces"):
        sep = " " if form == "spaces" else ","
        lines = [sep.join(row) for row in cells]
        if form == "header":
            lines.insert(0, "x,y,z")
        text = "\n".join(lines) + "\n"
        name = draw(st.sampled_from(["curve.csv", "curve.txt", "curve"]))
    else:
        body = "[" + ", ".join("[" + ", ".join(row) + "]" for row in cells) + "]"
        if form == "points":
            body = '{"points": ' + body + "}"
        elif form == "plan":
            body = '{"schema": "knotloom.plan/1", "string": {"points": ' + body + "}}"
        text = body
        name = draw(st.sampled_from(["curve.json", "curve"]))
    damage = draw(
        st.sampled_from(
            ["none", "none", "truncate", "deep", "key", "utf16", "bytes", "text", "empty", "nul"]
        )
    )
    if damage == "truncate":
        text = text[: draw(st.integers(0, max(0, len(text) - 1)))]
    elif damage == "deep":
        depth = draw(st.sampled_from([65, 1000, 100_000]))
        text = "[" * depth + "]" * depth
    elif damage == "key":
        text = text.replace('"points"', '"pts"').replace('"string"', '"strand"')
    elif damage == "text":
        text = draw(st.text(max_size=100))
    elif damage == "empty":
        text = ""
    elif damage == "nul":
        text = text.replace(",", "\0", 1)
    data = text.encode("utf-16" if damage == "utf16" else "utf-8")
    if damage == "bytes":
        data = draw(st.binary(max_size=64)) + data
    return name, data


@st.composite
def json_texts(draw: st.DrawFn) -> str:
    """JSON documents, valid or not: random values, deep nesting, numbers
    beyond float range, constants JSON does not allow, truncation."""
    value = st.recursive(
        st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=8),
        lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=4), inner),
        max_leaves=20,
    )
    text = json.dumps(draw(value))  # NaN and Infinity, which json writes and JSON forbids
    kind = draw(st.sampled_from(["value", "deep", "number", "truncate", "random"]))
    if kind == "deep":
        depth = draw(st.integers(1, 100_000))
        opener, closer = draw(st.sampled_from([("[", "]"), ('{"a":', "}")]))
        text = opener * depth + ("1" + closer * depth if draw(st.booleans()) else "")
    elif kind == "number":
        text = f"[{draw(st.sampled_from(_NUMBERS))}]"
    elif kind == "truncate":
        text = text[: draw(st.integers(0, len(text)))]
    elif kind == "random":
        text = draw(st.text(max_size=60))
    return text
