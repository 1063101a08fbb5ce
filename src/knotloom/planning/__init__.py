"""Planning: from a knot to a verified plan a robot or a person can carry out.

:func:`plan` (:mod:`~knotloom.planning.pipeline`) runs the stages: the cut and
end, the layout, the heights (:mod:`~knotloom.planning.shape`), the rods,
supports and hold-downs (:mod:`~knotloom.planning.fixtures`), the gripper's phases
(:mod:`~knotloom.planning.motion`) and the verification. :func:`untangle`
(:mod:`~knotloom.planning.untangle`) plans the pulls that undo a loose knot.
"""

from knotloom.planning.fixtures import Fixture, Fixtures, fixtures
from knotloom.planning.motion import MotionPlan, Phase, motion
from knotloom.planning.pipeline import Configuration, Plan, candidates, expected_pd, plan
from knotloom.planning.shape import Shape, heights
from knotloom.planning.untangle import Pull, Untangle, untangle

__all__ = [
    "Configuration",
    "Fixture",
    "Fixtures",
    "MotionPlan",
    "Phase",
    "Plan",
    "Pull",
    "Shape",
    "Untangle",
    "candidates",
    "expected_pd",
    "fixtures",
    "heights",
    "motion",
    "plan",
    "untangle",
]
