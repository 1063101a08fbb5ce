"""The schema names of the JSON files knotloom writes, their JSON Schemas, and
how a file from elsewhere is read: as data, checked before use.

Each file carries its name in ``"schema"``; the JSON Schema (draft 2020-12)
that describes it lies in ``knotloom/schemas/`` (package data): ``plan.json``,
``untangle.json``, ``weave.json``, ``sim.json`` and ``trajectory.json``. :func:`document` loads one,
:func:`validate` checks an object against the schema its ``"schema"`` names.
The schemas refer to each other by ``$id`` (``https://knotloom.invalid/...``,
never fetched): all are registered together. A number is a finite one (JSON
has no NaN, but Python objects do), and an array over its ``maxItems`` is
refused by its size alone, without a look at every item.

:func:`load_json` reads a JSON file bounded in size and depth, refusing what
Python's json would let through (``NaN``, ``Infinity``, ``1e999``);
:func:`read` loads and validates a knotloom file in one step.

>>> PLAN
'knotloom.plan/1'
>>> document(WEAVE)["title"]
'knotloom.weave/1'
>>> try:
...     validate({"schema": WEAVE, "name": "3_1"})
... except KnotInputError as error:
...     print(error)
weave file (knotloom.weave/1): at $: 'crossings' is a required property
"""

from __future__ import annotations

import json
import math
import numbers
import os
import re
import stat
from collections.abc import Iterator, Mapping
from functools import cache
from importlib import resources
from typing import TYPE_CHECKING, Any

from knotloom.errors import KnotInputError

if TYPE_CHECKING:
    from jsonschema.protocols import Validator
    from referencing import Registry

__all__ = [
    "MAX_BYTES",
    "MAX_DEPTH",
    "PLAN",
    "SIM",
    "TRAJECTORY",
    "UNTANGLE",
    "WEAVE",
    "document",
    "load_json",
    "read",
    "validate",
]

PLAN = "knotloom.plan/1"
"""``plan.json``: the weave, the 3D string, fixtures, phases and verification."""

UNTANGLE = "knotloom.untangle/1"
"""``untangle.json``: the pulls that undo a loose knot."""

WEAVE = "knotloom.weave/1"
"""``knotloom weave --json``: WEAVE at one cut and end."""

SIM = "knotloom.sim/1"
"""``sim.json``: a simulated tie or untangle and its verdict."""

TRAJECTORY = "knotloom.trajectory/1"
"""``trajectory.json``: a robot's timed joint trajectory for a plan."""

_FILES = {
    PLAN: "plan.json",
    UNTANGLE: "untangle.json",
    WEAVE: "weave.json",
    SIM: "sim.json",
    TRAJECTORY: "trajectory.json",
}
_KINDS = {PLAN: "plan", UNTANGLE: "untangle", WEAVE: "weave", SIM: "sim", TRAJECTORY: "trajectory"}

MAX_BYTES = 32 * 2**20
"""The largest JSON file :func:`load_json` reads (a 25-crossing plan is 35 kB)."""

MAX_DEPTH = 32
"""How deep :func:`load_json` lets arrays and objects nest (knotloom's files: 7)."""

_MAX_DIGITS = 30  # an integer with more digits is no count or label knotloom writes


@cache
def _load(name: str) -> Mapping[str, Any]:
    text = resources.files("knotloom").joinpath("schemas", _FILES[name]).read_text("utf-8")
    loaded: dict[str, Any] = json.loads(text)
    return loaded


def document(name: str) -> dict[str, Any]:
    """The JSON Schema of the file kind ``name`` (such as :data:`PLAN`), a fresh copy.

    An unknown name raises :class:`~knotloom.errors.KnotInputError`.
    """
    if name not in _FILES:
        known = ", ".join(sorted(_FILES))
        raise KnotInputError(f"no JSON Schema for {name!r}: known are {known}")
    copied: dict[str, Any] = json.loads(json.dumps(_load(name)))
    return copied


@cache
def _registry() -> Registry[Any]:
    # jsonschema is imported only when a file is validated: knots/ imports this
    # module for the names, and the import costs ~70 ms
    from referencing import Registry, Resource

    docs = [_load(name) for name in _FILES]
    return Registry().with_resources((d["$id"], Resource.from_contents(d)) for d in docs)


@cache
def _validator(name: str) -> Validator:
    from jsonschema import Draft202012Validator, validators

    base = Draft202012Validator

    def finite(_: object, value: object) -> bool:
        real = isinstance(value, numbers.Real) and not isinstance(value, bool)
        return real and math.isfinite(value)  # type: ignore[arg-type]

    def capped(keyword: str) -> Any:
        check = base.VALIDATORS[keyword]

        def run(v: Validator, value: Any, instance: Any, where: Mapping[str, Any]) -> Iterator[Any]:
            if isinstance(instance, list | tuple) and len(instance) > where.get("maxItems", 1e300):
                return  # maxItems says what is wrong, at once: 10^5 items are not each checked
            yield from check(v, value, instance, where)

        return run

    checker = base.TYPE_CHECKER.redefine_many(
        {"number": finite, "array": lambda _, value: isinstance(value, list | tuple)}
    )
    kind = validators.extend(
        base,
        validators={"items": capped("items"), "prefixItems": capped("prefixItems")},
        type_checker=checker,
    )
    made: Validator = kind(_load(name), registry=_registry())
    return made


def validate(obj: object, expected: str | None = None) -> None:
    """Check ``obj`` against the schema its ``"schema"`` member names (which
    must be ``expected`` when given).

    Raises :class:`~knotloom.errors.KnotInputError` with one line: the file
    kind, the JSON path of the most relevant error and its message, which
    names the limit a number or a size is beyond.

    >>> try:
    ...     validate({"schema": PLAN}, expected=UNTANGLE)
    ... except KnotInputError as error:
    ...     print(error)
    expected a knotloom.untangle/1 file, not knotloom.plan/1
    """
    name = obj.get("schema") if isinstance(obj, Mapping) else None
    if expected is not None and name != expected and isinstance(name, str) and name in _FILES:
        raise KnotInputError(f"expected a {expected} file, not {name}")
    if not isinstance(name, str) or name not in _FILES:
        known = ", ".join(sorted(_FILES))
        want = f"expected a {expected} file: " if expected else "not a knotloom file: "
        raise KnotInputError(f'{want}"schema" is {_short(repr(name), 60)}, not one of {known}')
    from jsonschema.exceptions import best_match

    error = best_match(_validator(name).iter_errors(obj))  # type: ignore[arg-type]
    if error is not None:
        raise KnotInputError(
            f"{_KINDS[name]} file ({name}): at {error.json_path}: {_short(_said(error), 200)}"
        )


def _said(error: Any) -> str:
    """The error's message, with the limit a size is over (jsonschema's own
    says only "[...] is too long") and a non-finite number called so."""
    value, limit = error.instance, error.validator_value
    if error.validator == "maxItems":
        return f"{len(value)} items, more than the {limit} allowed"
    if error.validator == "maxLength":
        return f"{len(value)} characters, more than the {limit} allowed"
    if error.validator == "type" and isinstance(value, float) and not math.isfinite(value):
        return f"{value} is not a finite number"
    return str(error.message)


def read(path: str | os.PathLike[str], name: str) -> dict[str, Any]:
    """The knotloom file ``name`` (such as :data:`PLAN`) at ``path``, loaded
    by :func:`load_json` and validated before any use; anything else is one
    :class:`KnotInputError` line that starts with the path."""
    value = load_json(path, f"{_KINDS[name]} file")
    try:
        validate(value, expected=name)
    except KnotInputError as error:
        raise KnotInputError(f"{path}: {error}") from None
    out: dict[str, Any] = value
    return out


class _Refused(KnotInputError):
    """A JSON value knotloom does not read, found while parsing or walking it."""


def _constant(text: str) -> Any:
    raise _Refused(f"{text} is not a finite number")


def _float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise _Refused(f"{_short(text, 40)} is beyond the range of a float")
    return value


def _int(text: str) -> int:
    if len(text.lstrip("-")) > _MAX_DIGITS:
        raise _Refused(f"an integer of {len(text.lstrip('-'))} digits (at most {_MAX_DIGITS})")
    return int(text)


def load_json(path: str | os.PathLike[str], what: str, *, limit: int = MAX_BYTES) -> Any:
    """The JSON value in the file ``path`` (``what`` names it in errors),
    read as data: a regular file (no FIFO or device, which could block or
    never end) of at most ``limit`` bytes, nested at most :data:`MAX_DEPTH`
    deep, its numbers finite. Anything else raises one
    :class:`~knotloom.errors.KnotInputError` line that starts with the path.

    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "x.json"
    >>> _ = p.write_text('{"z": [1, 2.5]}')
    >>> load_json(p, "test file")
    {'z': [1, 2.5]}
    >>> _ = p.write_text('{"z": NaN}')
    >>> try:
    ...     load_json(p, "test file")
    ... except KnotInputError as error:
    ...     print(str(error).split(": ", 1)[1])
    not a test file: NaN is not a finite number
    """
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise KnotInputError(f"{path}: no such file") from None
    except OSError as error:
        raise KnotInputError(f"{path}: cannot be read ({error.strerror})") from None
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise KnotInputError(f"{path}: not a regular file, so not a {what}")
    with os.fdopen(fd, "rb") as f:
        try:
            data = f.read(limit + 1)
        except OSError as error:
            raise KnotInputError(f"{path}: cannot be read ({error.strerror})") from None
    if len(data) > limit:
        raise KnotInputError(f"{path}: larger than {limit} bytes, the most a {what} may be")
    try:
        text = data.decode("utf-8")  # JSON's own encoding (RFC 8259): UTF-16 is refused
        value = json.loads(text, parse_constant=_constant, parse_float=_float, parse_int=_int)
        depth = _depth(value, texts=_SURROGATE.search(text) is not None)
    except _Refused as error:
        raise KnotInputError(f"{path}: not a {what}: {error}") from None
    except RecursionError:
        value, depth = None, math.inf  # deeper than Python's stack: refused below
    except (UnicodeDecodeError, ValueError) as error:
        raise KnotInputError(f"{path}: not a {what} ({_short(str(error), 120)})") from None
    if depth > MAX_DEPTH:
        raise KnotInputError(f"{path}: nested deeper than {MAX_DEPTH} levels, not a {what}")
    return value


_SURROGATE = re.compile(r"\\u[dD][89a-fA-F]")  # how JSON text can make a lone surrogate


def _depth(value: object, texts: bool = True) -> float:
    """How deep arrays and objects nest in ``value`` (stops past
    :data:`MAX_DEPTH`); with ``texts``, a string that is no Unicode text (a
    lone surrogate, which JSON's ``\\ud800`` escapes can make) raises
    :class:`_Refused`."""
    if not isinstance(value, dict | list):
        return 0
    deepest, stack = 0, [(value, 1)]
    while stack:
        node, depth = stack.pop()
        deepest = max(deepest, depth)
        if depth > MAX_DEPTH:
            break
        children: Any = [*node, *node.values()] if isinstance(node, dict) else node
        stack += [(c, depth + 1) for c in children if type(c) is list or type(c) is dict]
        for c in children if texts else ():
            if isinstance(c, str) and not c.isascii():
                try:
                    c.encode("utf-8")
                except UnicodeEncodeError:
                    raise _Refused(f"{_short(ascii(c), 40)} is not Unicode text") from None
    return deepest


def _short(text: str, limit: int) -> str:
    """``text`` on one line, cut in the middle to ``limit`` characters."""
    text = " ".join(text.split())
    half = (limit - 5) // 2
    return text if len(text) <= limit else f"{text[:half]} ... {text[-half:]}"
