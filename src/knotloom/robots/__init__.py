"""Real robot arms: models, their placement by the board, inverse kinematics
and jerk-limited joint trajectories of a plan (``knotloom trajectory``).

Built from the plan files alone, as the simulator is: nothing here imports
the planner or the layout.
"""

from __future__ import annotations

from knotloom.robots.arms import ROBOTS, arm_spec, robot
from knotloom.robots.model import Robot

__all__ = ["ROBOTS", "Robot", "arm_spec", "robot"]
