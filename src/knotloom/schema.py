"""The schema names of the JSON files knotloom writes, and their JSON Schemas.

Each file carries its name in ``"schema"``; the JSON Schema (draft 2020-12)
that describes it lies in ``knotloom/schemas/`` (package data): ``plan.json``,
``untangle.json``, ``weave.json``, ``sim.json`` and ``trajectory.json``. :func:`document` loads one,
:func:`validate` checks an object against the schema its ``"schema"`` names.
The schemas refer to each other by ``$id`` (``https://knotloom.invalid/...``,
never fetched): all are registered together.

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
from collections.abc import Mapping
from functools import cache
from importlib import resources
from typing import TYPE_CHECKING, Any

from knotloom.errors import KnotInputError

if TYPE_CHECKING:
    from jsonschema import Draft202012Validator
    from referencing import Registry

__all__ = ["PLAN", "SIM", "TRAJECTORY", "UNTANGLE", "WEAVE", "document", "validate"]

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
def _validator(name: str) -> Draft202012Validator:
    from jsonschema import Draft202012Validator

    return Draft202012Validator(_load(name), registry=_registry())


def validate(obj: object) -> None:
    """Check ``obj`` against the schema its ``"schema"`` member names.

    Raises :class:`~knotloom.errors.KnotInputError` with one line: the file
    kind, the JSON path of the most relevant error and its message.
    """
    name = obj.get("schema") if isinstance(obj, Mapping) else None
    if not isinstance(name, str) or name not in _FILES:
        known = ", ".join(sorted(_FILES))
        raise KnotInputError(
            f'not a knotloom file: "schema" is {_short(repr(name), 60)}, not one of {known}'
        )
    from jsonschema.exceptions import best_match

    error = best_match(_validator(name).iter_errors(obj))
    if error is not None:
        raise KnotInputError(
            f"{_KINDS[name]} file ({name}): at {error.json_path}: {_short(error.message, 200)}"
        )


def _short(text: str, limit: int) -> str:
    """``text`` on one line, cut in the middle to ``limit`` characters."""
    text = " ".join(text.split())
    half = (limit - 5) // 2
    return text if len(text) <= limit else f"{text[:half]} ... {text[-half:]}"
