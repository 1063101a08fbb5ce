"""How each step of a plan is said to a person, in the pictures and the report.

>>> SAYS["weave"]
'pull the tip through'
"""

from __future__ import annotations

__all__ = ["SAYS"]

#: A phase's kind (:data:`knotloom.planning.motion.PhaseKind`) in plain words.
SAYS = {
    "lay_warp": "lay the warp",
    "kink": "make the kink",
    "regrasp": "re-grasp",
    "weave": "pull the tip through",
}
