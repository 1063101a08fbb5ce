"""The planning pipeline: code -> weave -> diagram -> layout -> shape -> verification.

:func:`plan` picks the cut and end, lays the string out with its weaving
sequences straight, lifts it into 3D and verifies the 3D curve independently
(:mod:`knotloom.verify`): the curve's own crossings give a PD code whose knot
Floer homology is compared with the input knot's.

>>> from knotloom.notation import read_knot
>>> p = plan(read_knot("double-coin"))
>>> p.weave.weaving_sequences, p.layout.straight, p.verification.knot_match
(((5, 8, 3, 7, 1),), (True,), True)
"""

from __future__ import annotations

import ast
import dataclasses
from dataclasses import dataclass

from knotloom import table
from knotloom.code import Code
from knotloom.diagram import realise
from knotloom.layout import DIAMETER_MM, PITCH_MM, Layout, lay_out
from knotloom.shape import MAX_SLOPE, Shape, heights
from knotloom.verify import Verification, verify_curve
from knotloom.weave import ENDS, End, Weave, laid_over_first, weave

SCHEMA = "knotloom.plan/1"


@dataclass(frozen=True)
class Plan:
    """Everything planned for one knot.

    ``weave`` is WEAVE at the chosen cut and end; ``layout.weave`` is the same
    with the string listed from S1 to the tip.
    """

    knot: Code
    weave: Weave
    layout: Layout
    shape: Shape
    verification: Verification
    chosen_by: str

    @property
    def verified(self) -> bool:
        """The 3D curve is the input knot and draws the planned code."""
        return self.verification.knot_match and bool(self.verification.gauss_match)

    def to_json(self) -> dict[str, object]:
        lay, shp = self.layout, self.shape
        pts = shp.array
        string_code = lay.weave.code
        return {
            "schema": SCHEMA,
            "knot": self.knot.name or str(self.knot),
            "chosen_by": self.chosen_by,
            "weave": self.weave.to_json(),
            "string": {
                "code": [
                    [_user(string_code, c), "+" if o else "-"] for c, o in string_code.entries()
                ],
                "points": [[round(float(v), 4) for v in p] for p in pts],
                "diameter": lay.diameter,
            },
            "weft_lines": [
                {
                    "sequence": line.sequence + 1,
                    "crossings": [_user(string_code, c) for c in line.crossings],
                    "complete": line.complete,
                    "level": line.sequence in [lay.weft_lines[k].sequence for k in shp.level_lines],
                    "start": [round(float(v), 4) for v in pts[line.first]],
                    "end": [round(float(v), 4) for v in pts[line.last]],
                }
                for line in lay.weft_lines
            ],
            "layout": lay.to_json(),
            "shape": {
                "clearance_mm": shp.clearance_mm,
                "separation_mm": shp.separation_mm,
                "max_slope": shp.max_slope,
                "height_mm": round(shp.height_mm, 3),
            },
            "verification": self.verification.to_json(),
        }


def _user(code: Code, label: int) -> int | str:
    text = code.user(label)
    return int(text) if text.isdigit() else text


def expected_pd(code: Code, closed: bool = True) -> tuple[list[tuple[int, int, int, int]], bool]:
    """The input knot's PD code, and whether it fixes the chirality.

    A table knot is taken with KnotInfo's PD code; any other code is realised
    (closed over the top if it is an open string). Without crossing signs the
    code fixes the knot only up to mirror image.
    """
    if code.notation == "table" and code.name:
        return [tuple(x) for x in ast.literal_eval(table.lookup(code.name).pd)], True
    return realise(code, closed=closed).pd_code(), code.handedness is not None


def with_chirality(code: Code, closed: bool = True) -> Code:
    """The code with crossing signs: its own, or those of one planar realisation.

    Realising a plain code once and carrying its signs through every cut and
    end keeps one chirality for every summand of a composite knot, so the
    layout and the expected knot are one and the same.
    """
    if code.handedness is not None:
        return code
    return dataclasses.replace(code, handedness=realise(code, closed=closed).handedness)


def plan(
    code: Code,
    open_string: bool = False,
    method: str = "orthogonal",
    end: End | None = None,
    pitch: float = PITCH_MM,
    diameter: float = DIAMETER_MM,
    clearance_mm: float | None = None,
    max_slope: float = MAX_SLOPE,
) -> Plan:
    """Plan the knot: the cut and end are searched unless ``end`` is given
    (then the code is cut as written)."""
    _, exact = expected_pd(code, closed=not open_string)
    signed = with_chirality(code, closed=not open_string)
    pd, _ = expected_pd(signed, closed=not open_string)
    chosen, layout, chosen_by = choose_layout(signed, open_string, method, end, pitch, diameter)
    shape = heights(layout, clearance_mm, max_slope)
    verification = verify_curve(shape.array, pd, code=layout.weave.code, exact=exact)
    return Plan(code, chosen, layout, shape, verification, chosen_by)


def candidates(code: Code, open_string: bool = False, end: End | None = None) -> list[Weave]:
    """Cuts and ends in the order a plan tries them.

    A weaving sequence whose pull would cross itself cannot be one straight
    line, so weaves without such a sequence come first; then fewer weaving
    sequences, fewer warp crossings (or kink) whose laying passes the tip under
    a laid strand (each costs a re-grasp), the longest first sequence, the
    smallest cut, the right end.
    """
    cuts = [0] if open_string or end is not None else range(len(code.labels))
    ends = (end,) if end is not None else ENDS
    found = [weave(code, e, cut) for cut in cuts for e in ends]

    def rank(w: Weave) -> tuple[bool, int, int, int, int, int]:
        first = len(w.weaving_sequences[0]) if w.weaving_sequences else 0
        weft = set(w.weft)
        passes = sum(1 for c in laid_over_first(w.code, w.end) if c not in weft)
        return (any(w.weft_self_crossings), w.regrasps, passes, -first, w.cut, ENDS.index(w.end))

    return sorted(found, key=rank)


def choose_layout(
    code: Code,
    open_string: bool,
    method: str,
    end: End | None,
    pitch: float,
    diameter: float,
) -> tuple[Weave, Layout, str]:
    """The first candidate with every weaving sequence straight in at most
    3k - 2 segments (the paper's bound, for k >= 3), else the candidate that
    keeps the bound with the most sequences straight."""
    best: tuple[tuple[bool, int, int, int], Weave, Layout] | None = None
    found = candidates(code, open_string, end)
    for tried, w in enumerate(found, start=1):
        layout = lay_out(w, method, pitch, diameter, closed=not open_string)
        over = code.crossings >= 3 and layout.segments > layout.bound
        if all(layout.straight) and not over:
            return w, layout, f"candidate {tried}: every weaving sequence straight"
        score = (over, -sum(layout.straight), w.regrasps, tried)
        if best is None or score < best[0]:
            best = (score, w, layout)
    assert best is not None
    return best[1], best[2], f"most weaving sequences straight of {len(found)} candidates"
