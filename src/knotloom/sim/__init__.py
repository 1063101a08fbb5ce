"""Simulation in MuJoCo, built from plan files alone.

:func:`scene` (:mod:`~knotloom.sim.scene`) turns ``plan.json`` (and
``untangle.json``) into a MuJoCo scene and its moves; :func:`simulate`
(:mod:`~knotloom.sim.run`) runs it and judges the final string with
:mod:`knotloom.verify`. With robot arms instead of the mocap hands,
:func:`knotloom.sim.arms.arm_scene` builds the scene and
:func:`knotloom.sim.drive.simulate_arms` runs it with the controller of
:mod:`knotloom.sim.control` (loaded on use: they pull in
:mod:`knotloom.robots` and mink). It imports neither :mod:`knotloom.layout` nor
:mod:`knotloom.planning` (a contract CI checks).
"""

from knotloom.sim.run import Simulation, simulate
from knotloom.sim.scene import Scene, scene

__all__ = ["Scene", "Simulation", "scene", "simulate"]
