"""The planning pipeline: code -> weave -> diagram -> layout -> shape -> verification.

:func:`plan` picks the cut and end, lays the string out with its weaving
sequences straight, lifts it into 3D and verifies the 3D curve independently
(:mod:`knotloom.verify`): the curve's own crossings give a PD code whose knot
Floer homology is compared with the input knot's.

>>> from knotloom.knots.notation import read_knot
>>> p = plan(read_knot("double-coin"))
>>> p.weave.weaving_sequences, p.layout.straight, p.verification.knot_match
(((5, 8, 3, 7, 1),), (True,), True)
"""

from __future__ import annotations

import ast
import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import islice

import numpy as np

from knotloom import schema
from knotloom.knots import table
from knotloom.knots.canonical import oriented, table_diagram
from knotloom.knots.code import Code
from knotloom.knots.diagram import realise
from knotloom.knots.notation import read_knot
from knotloom.knots.realisable import Realisable, candidates, realisable
from knotloom.knots.weave import End, Weave
from knotloom.layout.lead import LEAD_OUT_SHARE, lead_out
from knotloom.layout.methods import lay_out
from knotloom.layout.types import DIAMETER_MM, PITCH_MM, Layout, Method, WeftLine
from knotloom.planning.fixtures import Fixtures, fixtures
from knotloom.planning.motion import MotionPlan, motion
from knotloom.planning.shape import MAX_SLOPE, Shape, heights
from knotloom.robots.bodkin import blocked_run_up, no_bodkin
from knotloom.verify.verdict import Verification, verify_curve

__all__ = [
    "BODKIN_TRIES",
    "LAYOUT_BUDGET",
    "Configuration",
    "Plan",
    "candidates",
    "choose_layout",
    "expected_pd",
    "fixes_chirality",
    "plan",
    "with_chirality",
]


#: The most candidates laid out while none keeps every weaving sequence
#: straight. A knot of the tables has at most 4 k = 52 candidates (60 at 15
#: crossings), all tried; a random 200-crossing diagram laid out all 800 in
#: 2 minutes without finding one. A count, not a timer, so a plan does not
#: depend on how busy the machine is; the plan's chosen_by says what was skipped.
LAYOUT_BUDGET = 64

#: The most candidates after the chosen one looked at when the chosen one's
#: first weft pass would be one for a bodkin but for what stands in its run-up
#: (:func:`~knotloom.robots.bodkin.blocked_run_up`): the first as good (as
#: many re-grasps, as many sequences straight and weft lines straight in 3D)
#: whose run-up is clear is planned instead (7_3, 8_5 and 8_9 find one
#: within two).
BODKIN_TRIES = 8


@dataclass(frozen=True)
class Configuration:
    """The string as one weaving sequence's pass needs it, when the main layout
    cannot keep that sequence straight (paper §4: each grasp its own geometry)."""

    sequence: int
    fixtures: Fixtures
    verification: Verification

    def to_json(self) -> dict[str, object]:
        lay = self.fixtures.shape.layout
        line = next(x for x in lay.weft_lines if x.sequence == self.sequence - 1)
        pts = self.fixtures.array
        return {
            "sequence": self.sequence,
            "points": _points(pts),
            "fixtures": [f.to_json() for f in self.fixtures.items],
            "weft_line": {
                "start": _points(pts[[self.fixtures.path_index[line.first]]])[0],
                "end": _points(pts[[self.fixtures.path_index[line.last]]])[0],
            },
            "verification": self.verification.to_json(),
        }


@dataclass(frozen=True)
class Plan:
    """Everything planned for one knot.

    ``weave`` is WEAVE at the chosen cut and end; ``layout.weave`` is the same
    with the string listed from S1 to the tip. ``verification`` checks the
    string wrapped round its fixtures, ``layout_verification`` the polyline.
    """

    knot: Code
    weave: Weave
    layout: Layout
    shape: Shape
    fixtures: Fixtures
    motion: MotionPlan
    verification: Verification
    layout_verification: Verification
    configurations: tuple[Configuration, ...]
    chosen_by: str
    realisable: Realisable  # WEAVE's best m against what a plan starts from

    @property
    def verified(self) -> bool:
        """Both curves are the input knot and draw the planned code; the wrapped
        one keeps every weft line straight and every alternative configuration
        verifies, and keeps its own weft lines straight, too."""
        checks = [self.verification, self.layout_verification]
        checks += [c.verification for c in self.configurations]
        return (
            all(v.knot_match and bool(v.gauss_match) for v in checks)
            and self.fixtures.weft_straight
            and all(c.fixtures.weft_straight for c in self.configurations)
        )

    @property
    def one_layout(self) -> bool:
        """One configuration serves every weaving sequence's pass."""
        return all(self.layout.passable)

    def to_json(self) -> dict[str, object]:
        lay, shp, fix = self.layout, self.shape, self.fixtures
        board = self.board_json()
        return {
            "schema": schema.PLAN,
            "knot": self.knot.name or str(self.knot),
            "chosen_by": self.chosen_by,
            "weave": self.weave.to_json() | {"realisable": self.realisable.to_json()},
            "string": board["string"],
            "weft_lines": board["weft_lines"],
            "layout": lay.to_json(),
            "shape": {
                "clearance_mm": shp.clearance_mm,
                "separation_mm": shp.separation_mm,
                "vertical_gap_mm": round(shp.vertical_gap_mm, 3),
                "max_slope": shp.max_slope,
                "height_mm": round(shp.height_mm, 3),
            },
            "fixtures": board["fixtures"],
            "fixture_summary": {
                "rods": fix.rods,
                "supports": fix.supports,
                "hold_downs": fix.hold_downs,
                "table_mm": [round(v, 1) for v in fix.table_area],
                "min_clearance_mm": round(fix.min_clearance_mm, 3),
                "weft_straight": fix.weft_straight,
            },
            "phases": board["phases"],
            "regrasps": self.motion.regrasps,
            "regrasp_counts": {
                "plan": self.motion.regrasps,
                "weaving_sequences": self.weave.regrasps,
                "naive": self.motion.naive_regrasps,
                "one_by_one": self.motion.one_by_one_regrasps,
            },
            "gripper_clear": self.motion.clear,
            "one_layout": self.one_layout,
            "configurations": [c.to_json() for c in self.configurations],
            "verification": self.verification.to_json(),
            "layout_verification": self.layout_verification.to_json(),
        }

    def board_json(self) -> dict[str, object]:
        """The part of :meth:`to_json` that says what lies on the board and how
        the hands go: ``string``, ``weft_lines``, ``fixtures`` and ``phases``
        (cheap: no clearances measured)."""
        lay, shp, fix = self.layout, self.shape, self.fixtures
        pts = fix.array
        string_code = lay.weave.code
        user = string_code.user_json
        return {
            "string": {
                "code": [[user(c), "+" if o else "-"] for c, o in string_code.entries()],
                "points": _points(pts),
                "diameter": lay.diameter,
            },
            "weft_lines": [
                {
                    "sequence": line.sequence + 1,
                    "crossings": [user(c) for c in line.crossings],
                    "complete": line.complete,
                    "level": k in shp.level_lines,
                    "straight_3d": k in shp.straight_lines,
                    **({"why_not": shp.why_not_straight(k)} if k not in shp.straight_lines else {}),
                    "start": _points(pts[[fix.path_index[line.first]]])[0],
                    "end": _points(pts[[fix.path_index[line.last]]])[0],
                    "pass": self._pass(line),
                }
                for k, line in enumerate(lay.weft_lines)
            ],
            "fixtures": [f.to_json() for f in fix.items],
            "phases": [ph.to_json(user) for ph in self.motion.phases],
        }

    def _pass(self, line: WeftLine) -> dict[str, object]:
        """The hand's path along the line: its kind and the weave phase's waypoints."""
        phase = next(
            ph
            for ph in self.motion.phases
            if ph.kind == "weave" and ph.sequence == line.sequence + 1
        )
        return {"kind": line.kind, "waypoints": _points(np.asarray(phase.waypoints))}


def _points(pts: np.ndarray) -> list[list[float]]:
    return [[round(float(v), 4) for v in p] for p in pts]


def expected_pd(code: Code, closed: bool = True) -> tuple[list[tuple[int, int, int, int]], bool]:
    """The input knot's PD code, and whether it fixes the chirality.

    A table knot is taken with KnotInfo's PD code; any other code is realised
    (closed over the top if it is an open string). Without crossing signs the
    code fixes the knot only up to mirror image.
    """
    if code.notation == "table" and code.name:
        return [tuple(x) for x in ast.literal_eval(table.knot(code.name).pd)], True
    return realise(code, closed=closed).pd_code(), fixes_chirality(code)


def fixes_chirality(code: Code) -> bool:
    """A table knot (taken with its PD code) or a code with crossing signs."""
    return bool(code.notation == "table" and code.name) or code.handedness is not None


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
    method: Method = "orthogonal",
    end: End | None = None,
    pitch: float = PITCH_MM,
    diameter: float = DIAMETER_MM,
    clearance_mm: float | None = None,
    max_slope: float = MAX_SLOPE,
    lead_out_share: float = LEAD_OUT_SHARE,
    hold_downs: bool = False,
) -> Plan:
    """Plan the knot: the cut and end are searched unless ``end`` is given
    (then the code is cut as written); the tip is led on past its last
    crossing, to ``lead_out_share`` of the string (0: one pitch, as the grid
    ends it; :func:`~knotloom.layout.lead.lead_out`); with ``hold_downs``, a
    staple holds on the table each strand laid before the first weft pass
    that a pass goes over (:mod:`~knotloom.planning.fixtures`). Where
    the string laid before the first weft pass, or a fixture, stands in the
    way of a bodkin pushed along that line, the next candidate as good whose
    run-up is clear is planned instead (:data:`BODKIN_TRIES`).

    A closed knot's code, searched, is planned by the diagram it draws: as the
    table's knot when it draws that knot's diagram, else run and turned as
    :func:`~knotloom.knots.canonical.oriented` says and with its cuts ranked
    by the diagram. So one diagram gets one plan, whether given by name, PD or
    DT code, from whichever start, in whichever direction, however numbered."""
    exact = fixes_chirality(code)
    signed = with_chirality(code, closed=not open_string)
    by_diagram = code.name is None and end is None and not open_string
    if by_diagram:  # a code, not a name: planned by the diagram it draws
        drawn = table_diagram(code)
        signed = read_knot(drawn) if drawn else oriented(signed)
        by_diagram = drawn is None  # a table knot's diagram is planned as its name
    pd, _ = expected_pd(signed, closed=not open_string)
    # every cut and end: the layout's and WEAVE's
    ranked = candidates(signed, open_string, by_diagram=by_diagram)
    tried, chosen, layout, chosen_by = choose_layout(
        signed, open_string, method, end, pitch, diameter, found=ranked if end is None else None
    )
    real = realisable(signed, open_string, ranked)

    def planned(w: Weave, lay: Layout, why: str) -> Plan:
        if lead_out_share:
            lay = lead_out(lay, lead_out_share)
        shape = heights(lay, clearance_mm, max_slope, hold_downs)
        fix = fixtures(shape)

        def check(curve: np.ndarray) -> Verification:
            return verify_curve(curve, pd, code=lay.weave.code, exact=exact)

        configurations = []
        for i, made in enumerate(lay.passable):
            if not made and method == "orthogonal":
                alt = lay_out(w, method, pitch, diameter, closed=not open_string, priority=i)
                alt = lead_out(alt, lead_out_share) if lead_out_share else alt
                if alt.straight[i]:
                    alt_fix = fixtures(heights(alt, clearance_mm, max_slope, hold_downs))
                    configurations.append(Configuration(i + 1, alt_fix, check(alt_fix.array)))
        return Plan(
            code, w, lay, shape, fix, motion(fix), check(fix.array), check(shape.array),
            tuple(configurations), why, real,
        )  # fmt: skip

    first = planned(chosen, layout, chosen_by)
    if end is not None or not all(layout.passable):
        return first
    why_not = blocked_run_up(first.board_json())
    if not why_not:
        return first
    # a candidate as good whose first pass's run-up is clear for a bodkin (issue
    # 10: an arm's fingers cannot take the tip under a held strand)
    for n, w in islice(enumerate(ranked[tried:], start=tried + 1), BODKIN_TRIES):
        if w.regrasps != chosen.regrasps:
            continue
        lay = lay_out(w, method, pitch, diameter, closed=not open_string)
        if not all(lay.passable) or _over_bound(signed, lay):
            continue
        if sum(lay.straight) < sum(layout.straight):
            continue  # as good: no sequence a polyline that was straight
        alt = planned(w, lay, "")
        kept = alt.motion.regrasps == first.motion.regrasps and alt.verified
        kept &= len(alt.shape.straight_lines) >= len(first.shape.straight_lines)
        if kept and not no_bodkin(alt.board_json()):
            why = f"candidate {n}: {chosen_by.split(': ', 1)[1]}, and its first pass one a "
            why += f"bodkin can make (candidate {tried}'s not: {why_not})"
            return dataclasses.replace(alt, chosen_by=why)
    return first


def choose_layout(
    code: Code,
    open_string: bool,
    method: Method,
    end: End | None,
    pitch: float,
    diameter: float,
    found: Sequence[Weave] | None = None,
) -> tuple[int, Weave, Layout, str]:
    """The first candidate with every weaving sequence made by one pass
    (straight, or a polyline past its own trail) in at most 3k - 2 segments
    (the paper's bound, for k >= 3), else the candidate that keeps the bound
    with the most sequences made (``found``: the candidates, when already
    made): its rank among them (from 1), it, its layout and why."""
    best: tuple[tuple[bool, int, int, int], Weave, Layout] | None = None
    found = candidates(code, open_string, end) if found is None else found
    budget = LAYOUT_BUDGET  # read when called, so a test can lower it
    for tried, w in enumerate(islice(found, budget), start=1):  # woven as tried
        layout = lay_out(w, method, pitch, diameter, closed=not open_string)
        over = _over_bound(code, layout)
        if all(layout.passable) and not over:
            bent = sum(x.kind == "polyline" for x in layout.weft_lines)
            how = f"one pass, {bent} of them a polyline" if bent else "straight"
            return tried, w, layout, f"candidate {tried}: every weaving sequence {how}"
        score = (over, -sum(layout.passable), w.regrasps, tried)
        if best is None or score < best[0]:
            best = (score, w, layout)
    assert best is not None
    why = f"most weaving sequences made by one pass of {min(len(found), budget)} candidates"
    if len(found) > budget:
        why += f", {len(found) - budget} more not laid out (the budget of {budget} layouts)"
    return best[0][3], best[1], best[2], why


def _over_bound(code: Code, layout: Layout) -> bool:
    """More segments than the paper's 3k - 2 (which holds from k = 3)."""
    return code.crossings >= 3 and layout.segments > layout.bound
