"""The verdict: a 3D curve is the expected knot, checked independently of any layout code.

The open string (from its fixed end S1 to its tip, millimetres, z up) is
closed *over the top*: both ends rise above everything and are joined far away
along a wide circle, which is the same long knot as closing the string through
the exterior cell. The closed polyline is projected along a slightly tilted,
generic direction; the crossings of the projection give a signed Gauss code and
a PD code in the KnotTheory convention, and a chirality-sensitive invariant,
the ranks of knot Floer homology (spherogram, no Sage needed), is compared with
that of the expected knot.

The projection's conventions are in :mod:`knotloom.verify.projection`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from numpy.typing import ArrayLike

from knotloom.errors import OverBudget, StrandsTouch
from knotloom.knots.code import Code, canonical
from knotloom.knots.floer import _hfk, _pd_key, floer_summary, mirror_ranks
from knotloom.verify.curves import _clean, close_over_the_top
from knotloom.verify.observed import observe
from knotloom.verify.projection import project_curve

__all__ = ["Verification", "verify_curve"]


@dataclass(frozen=True)
class Verification:
    """The verdict of :func:`verify_curve`.

    ``knot_match``: the curve's invariant equals the expected knot's (or its
    mirror's, when ``chirality`` is ``"up to mirror"``). ``invariant``: which
    invariant was compared, with a short summary. ``gauss_match``: whether the
    projected Gauss code of the open string equals the given code up to
    relabelling (``None`` when no code was given). ``crossings``: crossings in
    the projection of the open string, closure excluded. ``min_separation_mm``:
    the smallest depth gap between the two strands at any of those crossings
    (``inf`` without crossings). ``mirror``: the curve matched only as the
    mirror image of the expected knot. ``observed``: what was done to an
    observed curve before its crossings were read
    (:func:`~knotloom.verify.observed.observe`), ``""`` when read as given.
    """

    knot_match: bool
    invariant: str
    chirality: str
    gauss_match: bool | None
    crossings: int
    min_separation_mm: float
    mirror: bool
    observed: str = ""

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (an infinite separation becomes ``None``)."""
        sep = self.min_separation_mm
        out: dict[str, Any] = {
            "knot_match": self.knot_match,
            "invariant": self.invariant,
            "chirality": self.chirality,
            "gauss_match": self.gauss_match,
            "crossings": self.crossings,
            "min_separation_mm": None if math.isinf(sep) else round(sep, 6),
            "mirror": self.mirror,
        }
        if self.observed:  # a plan's own curves are read as given and say nothing
            out["observed"] = self.observed
        return out


# ---------------------------------------------------------------------------
# Verification


def _signs_in_order(passages: Sequence[tuple[int, bool]], sign: Mapping[int, int]) -> list[int]:
    """Crossing signs in order of each crossing's first passage."""
    seen: list[int] = []
    for label, _ in passages:
        if label not in seen:
            seen.append(label)
    return [sign[label] for label in seen]


def verify_curve(
    points: ArrayLike,
    pd: Sequence[Sequence[int]],
    code: Code | None = None,
    exact: bool = True,
    diameter: float | None = None,
) -> Verification:
    """Check that the open string ``points`` (S1 first, shape (N, 3), mm) is the
    knot of the PD code ``pd`` (KnotTheory convention, empty for the unknot).

    The string is closed over the top and its knot Floer ranks are compared with
    the expected knot's: equal when ``exact``, otherwise equal or equal to the
    mirror's. Equal ranks are strong evidence, not a proof (knot Floer homology
    is not a complete invariant). When ``code`` is given, the Gauss code of the
    open string's own projection (closure excluded) is compared with it first,
    up to relabelling of the crossings (no rotation, no mirror), with its
    crossing signs when ``code`` has them. Knot Floer homology runs only within
    :data:`~knotloom.knots.floer.HFK_BUDGET`; beyond it the matching code is
    the verdict (it proves the curve is ``code``'s diagram), and ``invariant``
    says that the homology was skipped. Strands that touch make the verdict
    negative and are reported in ``invariant``, not decided. With the string's
    ``diameter`` the curve is taken as observed (measured, maybe noisy, maybe
    dense) and read at that scale first (:func:`~knotloom.verify.observed.observe`);
    ``observed`` says how.
    """
    if diameter is not None:
        seen = observe(points, diameter)
        verdict = verify_curve(seen.points, pd, code, exact)
        return dataclasses.replace(verdict, observed=seen.note)
    pts = _clean(points)
    key = _pd_key(pd)
    chirality = "exact" if exact else "up to mirror"
    proj = project_curve(close_over_the_top(pts), closed=True)
    open_segments = len(pts) - 1
    own = [c for c in proj.crossings if c.over[0] < open_segments and c.under[0] < open_segments]
    own_labels = {c.label for c in own}
    min_sep = min((c.gap_mm for c in own), default=math.inf)
    if proj.touching:
        point, gap = min(proj.touching, key=lambda item: item[1])
        return Verification(
            knot_match=False,
            invariant=f"knot Floer homology: undecided, {StrandsTouch(point, gap)}",
            chirality=chirality,
            gauss_match=None if code is None else False,
            crossings=len(own),
            min_separation_mm=min(min_sep, gap),
            mirror=False,
        )
    gauss_match = None
    signs_match = False
    if code is not None:  # linear in the crossings, so it runs first and always
        passages = [(lab, over) for lab, over in proj.passages if lab in own_labels]
        mine = canonical(Code.from_entries(passages)) if passages else ()
        gauss_match = mine == canonical(code)
        if gauss_match and code.handedness is not None:
            sign = {c.label: c.sign for c in own}
            found_signs = _signs_in_order(passages, sign)
            wanted = _signs_in_order(code.entries(), dict(enumerate(code.handedness, start=1)))
            signs_match = found_signs == wanted
    try:
        expected = _hfk(key)
        found = _hfk(_pd_key(proj.pd()))
    except OverBudget as skipped:
        # the code, matched crossing for crossing, is itself the proof: the
        # curve is the planned diagram, and with the signs its mirror image too
        proved = bool(gauss_match) and (signs_match or not exact)
        why = (
            "the signed Gauss code matches the plan's, crossing for crossing"
            if signs_match
            else "the Gauss code matches the plan's (up to mirror)"
            if gauss_match
            else "and no matching code proves the knot: undecided"
        )
        return Verification(
            knot_match=proved,
            invariant=f"{skipped}; {why}",
            chirality="exact" if signs_match else "up to mirror",
            gauss_match=gauss_match,
            crossings=len(own),
            min_separation_mm=min_sep,
            mirror=False,
        )
    same = found["ranks"] == expected["ranks"]
    mirrored = not same and found["ranks"] == mirror_ranks(expected["ranks"])
    summary = f"knot Floer homology: {floer_summary(found)}"
    if not same and not mirrored:
        summary += f" (expected {floer_summary(expected)})"
    elif mirrored:
        summary += " (the mirror image of the expected knot)"
    if exact and key and expected["ranks"] == mirror_ranks(expected["ranks"]):
        # these ranks cannot tell the knot from its mirror: only the signed code can
        if signs_match:
            summary += "; chirality from the crossing signs of the matching code"
        else:
            chirality = "up to mirror"
            summary += "; it cannot tell this knot from its mirror image"
    return Verification(
        knot_match=same or (mirrored and not exact),
        invariant=summary,
        chirality=chirality,
        gauss_match=gauss_match,
        crossings=len(own),
        min_separation_mm=min_sep,
        mirror=mirrored,
    )
