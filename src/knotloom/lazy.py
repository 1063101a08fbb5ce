"""Names a package loads on first use (PEP 562), so importing it stays light.

>>> getattr_ = lazy("knotloom", {"read_knot": "knotloom.knots"}, {})
>>> getattr_("read_knot").__name__
'read_knot'
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, MutableMapping
from typing import Any

__all__ = ["lazy"]


def lazy(
    package: str, homes: dict[str, str], namespace: MutableMapping[str, Any]
) -> Callable[[str], Any]:
    """A module ``__getattr__`` for ``package``: each name of ``homes`` is
    imported from its module when first asked for, and kept in ``namespace``
    (the package's ``globals()``) so it is asked for once."""

    def getattr_(name: str) -> Any:
        home = homes.get(name)
        if home is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(home), name)
        namespace[name] = value
        return value

    return getattr_
