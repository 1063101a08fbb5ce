"""The values every layout method returns: :class:`Layout` and its :class:`WeftLine` s."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from knotloom.geometry import min_clearance
from knotloom.knots.diagram import Diagram
from knotloom.knots.weave import Weave
from knotloom.layout.defaults import DIAMETER_MM, PITCH_MM, ROD_DIAMETER_MM

__all__ = [
    "DIAMETER_MM",
    "PITCH_MM",
    "ROD_DIAMETER_MM",
    "Layout",
    "Method",
    "PassKind",
    "WeftLine",
]

Method = Literal["orthogonal", "align"]
"""The layout methods :func:`~knotloom.layout.methods.lay_out` offers."""

PassKind = Literal["straight", "polyline"]
"""How the tip is pulled along a weft line: one straight segment, or a polyline
whose corners are rods the trailing string wraps (where the pulled stretch
crosses itself, the tip passing over its own trail or under it)."""


@dataclass(frozen=True)
class WeftLine:
    """A weaving sequence's pass: the polyline from ``first`` to ``last``
    (indices into the layout's points) is one segment when ``kind`` is
    ``"straight"``; a ``"polyline"`` line may bend (at rods) and crosses
    itself. ``crossings`` are the sequence's crossings on it, in removal order."""

    sequence: int
    crossings: tuple[int, ...]
    first: int
    last: int
    complete: bool
    kind: PassKind = "straight"


@dataclass(frozen=True)
class Layout:
    """A 2D polyline of the string in millimetres, from S1 to the tip.

    ``points`` holds every vertex (ends, bends, passages); ``passage_index[p]``
    is where passage p of ``weave.code`` lies.
    """

    method: Method
    weave: Weave
    diagram: Diagram
    points: tuple[tuple[float, float], ...]
    passage_index: tuple[int, ...]
    weft_lines: tuple[WeftLine, ...]
    straight: tuple[bool, ...]
    pitch: float
    diameter: float

    @property
    def array(self) -> np.ndarray:
        return np.asarray(self.points, dtype=float)

    @property
    def passable(self) -> tuple[bool, ...]:
        """Each weaving sequence made by one pass: straight, or a complete
        polyline line."""
        poly = {x.sequence for x in self.weft_lines if x.kind == "polyline" and x.complete}
        return tuple(ok or i in poly for i, ok in enumerate(self.straight))

    def corners(self, line: WeftLine) -> tuple[int, ...]:
        """The line's ends and the vertices between where it bends, in order:
        a straight line's are its two ends.

        >>> from knotloom.knots import read_knot, weave
        >>> from knotloom.layout.methods import lay_out
        >>> lay = lay_out(weave(read_knot("double-coin")))
        >>> line = lay.weft_lines[0]
        >>> lay.corners(line) == (line.first, line.last)
        True
        """
        bends = line.first + 1 + np.flatnonzero(_turns(self.array[line.first : line.last + 1]))
        return (line.first, *bends.tolist(), line.last)

    @property
    def held(self) -> dict[int, bool]:
        """The over-strands a weft line passes under, by layout vertex, each
        with whether it lies on a weft line itself.

        >>> from knotloom.knots import read_knot, weave
        >>> from knotloom.layout.methods import lay_out
        >>> sorted(lay_out(weave(read_knot("double-coin"))).held.items())
        [(1, False), (5, False), (9, False)]
        """
        on_line = self._on_weft_lines()
        return {v: v in on_line for v in self._other_passages(over=False)}

    @property
    def passed_over(self) -> tuple[int, ...]:
        """The strands a weft line passes over, by layout vertex (the crossing's
        under-passage)."""
        return tuple(self._other_passages(over=True))

    def _on_weft_lines(self) -> set[int]:
        return {i for x in self.weft_lines for i in range(x.first, x.last + 1)}

    def _other_passages(self, over: bool) -> list[int]:
        """Where a weft line makes a crossing's passage that is ``over``, the
        vertex of the crossing's other passage."""
        on_line = self._on_weft_lines()
        code, index = self.weave.code, self.passage_index
        entries = list(code.entries())
        other = {label: index[p] for p, (label, o) in enumerate(entries) if o != over}
        woven = [(label, index[p]) for p, (label, o) in enumerate(entries) if o == over]
        return [other[label] for label, at in woven if at in on_line]

    def hook_setback(self, length: float) -> float:
        """How far back from its crossing a hook stands on a segment of this
        length: half a pitch, clear of the weft, or half the segment when that
        is shorter."""
        return min(self.pitch / 2, length / 2)

    @property
    def segments(self) -> int:
        """Maximal straight pieces of the whole string."""
        return self.bends + 1

    @property
    def bends(self) -> int:
        return int(np.sum(_turns(self.array)))

    @property
    def grid(self) -> tuple[int, int]:
        """Width and height in pitches."""
        span = self.array.max(axis=0) - self.array.min(axis=0)
        return round(span[0] / self.pitch), round(span[1] / self.pitch)

    @property
    def length_mm(self) -> float:
        return float(np.linalg.norm(np.diff(self.array, axis=0), axis=1).sum())

    @property
    def lead_out_mm(self) -> float:
        """The string past the last crossing, to the tip."""
        tail = self.array[max(self.passage_index) :]
        return float(np.linalg.norm(np.diff(tail, axis=0), axis=1).sum())

    @property
    def min_clearance_mm(self) -> float:
        """The least distance between two pieces of string that neither meet at a
        vertex nor cross at a crossing."""
        return min_clearance(self.array, {self.points[i] for i in self.passage_index})

    @property
    def bound(self) -> int:
        """The paper's 3k - 2 segments."""
        return 3 * self.weave.code.crossings - 2

    def to_json(self) -> dict[str, object]:
        return {
            "method": self.method,
            "segments": self.segments,
            "bends": self.bends,
            "bound_3k_minus_2": self.bound,
            "grid": list(self.grid),
            "pitch_mm": self.pitch,
            "length_mm": round(self.length_mm, 3),
            "lead_out_mm": round(self.lead_out_mm, 3),
            "min_clearance_mm": round(self.min_clearance_mm, 3),
            "straight": list(self.straight),
            "passable": list(self.passable),
        }


def _turns(points: np.ndarray) -> np.ndarray:
    """For each inner vertex of a 2D polyline, whether the string turns there."""
    d = np.diff(points, axis=0)
    cross = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
    scale = np.linalg.norm(d[:-1], axis=1) * np.linalg.norm(d[1:], axis=1)
    return np.abs(cross) > 1e-9 * scale
