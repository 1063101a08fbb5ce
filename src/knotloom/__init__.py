"""knotloom: plan how a robot, or a person, ties and untangles knots in a string.

The public API, by stage (each a function over frozen dataclasses):

- knots: :func:`read_knot` -> :class:`Code`; :func:`weave`, :func:`best_weave`
  -> :class:`Weave`; :func:`realise` -> :class:`Diagram`; :func:`identify`;
- layout: :func:`lay_out` -> :class:`Layout`;
- planning: :func:`plan` -> :class:`Plan`; :func:`untangle` -> :class:`Untangle`;
- verification: :func:`read_curve`, :func:`verify_curve` -> :class:`Verification`;
- errors: :class:`KnotloomError` and the errors derived from it.

Names are loaded on first use, so ``import knotloom`` stays light (it imports
no mujoco, matplotlib or plotly, and the planner only when it is asked for).

>>> import knotloom
>>> knotloom.weave(knotloom.read_knot("trefoil")).regrasps
1
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from knotloom.errors import (
    KnotInputError,
    KnotloomError,
    RenderError,
    ShapeInfeasible,
    StraightnessInfeasible,
    StrandsTouch,
)
from knotloom.lazy import lazy

if TYPE_CHECKING:
    # identify, weave and untangle come from their own modules: each shares its
    # name with that module, and mypy takes the package's name for the module
    from knotloom.knots import Code, Diagram, Weave, best_weave, read_knot, realise
    from knotloom.knots.identify import identify
    from knotloom.knots.weave import weave
    from knotloom.layout import Layout, lay_out
    from knotloom.planning import Plan, Untangle, plan
    from knotloom.planning.untangle import untangle
    from knotloom.verify import Verification, read_curve, verify_curve

    __version__: str

_HOME = {
    "Code": "knotloom.knots",
    "Diagram": "knotloom.knots",
    "Weave": "knotloom.knots",
    "best_weave": "knotloom.knots",
    "identify": "knotloom.knots",
    "read_knot": "knotloom.knots",
    "realise": "knotloom.knots",
    "weave": "knotloom.knots",
    "Layout": "knotloom.layout",
    "lay_out": "knotloom.layout",
    "Plan": "knotloom.planning",
    "Untangle": "knotloom.planning",
    "plan": "knotloom.planning",
    "untangle": "knotloom.planning",
    "Verification": "knotloom.verify",
    "read_curve": "knotloom.verify",
    "verify_curve": "knotloom.verify",
}

__all__ = [
    "Code",
    "Diagram",
    "KnotInputError",
    "KnotloomError",
    "Layout",
    "Plan",
    "RenderError",
    "ShapeInfeasible",
    "StraightnessInfeasible",
    "StrandsTouch",
    "Untangle",
    "Verification",
    "Weave",
    "__version__",
    "best_weave",
    "identify",
    "lay_out",
    "plan",
    "read_curve",
    "read_knot",
    "realise",
    "untangle",
    "verify_curve",
    "weave",
]


_stage = lazy(__name__, _HOME, globals())


def __getattr__(name: str) -> Any:
    # PEP 562: import a stage's subpackage only when one of its names is used
    if name == "__version__":  # importlib.metadata costs 20 ms: only when asked
        from importlib.metadata import version

        globals()[name] = version("knotloom")
        return globals()[name]
    return _stage(name)


def __dir__() -> list[str]:
    return sorted(__all__)
