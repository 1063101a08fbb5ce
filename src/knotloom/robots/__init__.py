"""Real robot arms: models, their placement by the board, inverse kinematics
and jerk-limited joint trajectories of a plan (``knotloom trajectory``).

Built from the plan files alone, as the simulator is: nothing here imports
the planner or the layout. Names load on first use (PEP 562), so the planner
can read :mod:`~knotloom.robots.bodkin` without loading MuJoCo.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from knotloom.lazy import lazy

if TYPE_CHECKING:
    from knotloom.robots.arms import ROBOTS, arm_spec, robot
    from knotloom.robots.model import Robot

__all__ = ["ROBOTS", "Robot", "arm_spec", "robot"]

_HOME = {"ROBOTS": "arms", "arm_spec": "arms", "robot": "arms", "Robot": "model"}

__getattr__ = lazy(__name__, {n: f"knotloom.robots.{m}" for n, m in _HOME.items()}, globals())
