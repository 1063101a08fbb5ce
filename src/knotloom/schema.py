"""The schema names of the JSON files knotloom writes and their JSON Schemas,
against which a file from elsewhere is checked before use.

Each file carries its name in ``"schema"``; the JSON Schema (draft 2020-12)
that describes it lies in ``knotloom/schemas/`` (package data): ``plan.json``,
``untangle.json``, ``weave.json``, ``sim.json`` and ``trajectory.json``. :func:`document` loads one,
:func:`validate` checks an object against the schema its ``"schema"`` names.
The schemas refer to each other by ``$id`` (``https://knotloom.invalid/...``,
never fetched): all are registered together. A number is a finite one (JSON
has no NaN, but Python objects do), and an array over its ``maxItems`` is
refused by its size alone, without a look at every item.

A file is read as data first by :func:`knotloom.files.load_json` (bounded in
size and depth, refusing ``NaN``, ``Infinity`` and ``1e999``).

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
from collections.abc import Iterator, Mapping
from functools import cache
from importlib import resources
from typing import TYPE_CHECKING, Any

from knotloom.errors import KnotInputError

if TYPE_CHECKING:
    from jsonschema.protocols import Validator
    from referencing import Registry

__all__ = [
    "KINDS",
    "PLAN",
    "SIM",
    "TRAJECTORY",
    "UNTANGLE",
    "WEAVE",
    "document",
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
KINDS = {PLAN: "plan", UNTANGLE: "untangle", WEAVE: "weave", SIM: "sim", TRAJECTORY: "trajectory"}
"""What each file is called in messages."""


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
            f"{KINDS[name]} file ({name}): at {error.json_path}: {_short(_said(error), 200)}"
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


def _short(text: str, limit: int) -> str:
    """``text`` on one line, cut in the middle to ``limit`` characters."""
    text = " ".join(text.split())
    half = (limit - 5) // 2
    return text if len(text) <= limit else f"{text[:half]} ... {text[-half:]}"
