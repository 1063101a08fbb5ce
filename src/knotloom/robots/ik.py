"""Inverse kinematics of the tool along a path, with mink (differential IK,
``daqp`` as the QP solver).

Each target is the tool site's pose: the point, and the tool's z axis
pointing straight down with the gripper's x axis along the base's x axis
(for the SCARA that fixes only the wrist roll, the one rotation it has). A
path is solved point after point, each from the previous solution, under the
joint position and velocity limits and a collision-avoidance limit that
keeps the arm's links :data:`CLEARANCE_MM` from the table, the rods, the
supports and the other arm. The other arm and the fingers are frozen.

>>> round(CLEARANCE_MM, 1)
5.0
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass

import mink
import mujoco
import numpy as np
from numpy.typing import NDArray

from knotloom.robots.workcell import MM, Workcell

__all__ = [
    "CLEARANCE_MM",
    "DT",
    "HANDOVER_TILTS_DEG",
    "MAX_ITERATIONS",
    "TOLERANCE_MM",
    "PathSolution",
    "Solver",
    "handover_options",
    "handover_rotations",
    "rotation_angle",
    "slerp",
    "tool_rotation",
]

Array = NDArray[np.float64]

CLEARANCE_MM = 5.0
DETECT_MM = 40.0
DT = 0.01  # mink's integration step (s) of one IK iteration
MAX_ITERATIONS = 200
TOLERANCE_MM = 0.05
_ROT_TOL = 1e-3  # rad
HANDOVER_TILTS_DEG = (40.0, 35.0, 45.0, 30.0)  # tried in turn; the first is the default
_FLIPS = ((False, False), (True, False), (False, True), (True, True))


def tool_rotation(yaw_deg: float) -> Array:
    """The tool's orientation: z down, x along the direction ``yaw_deg``.

    >>> tool_rotation(0.0)[:, 2].tolist()
    [0.0, 0.0, -1.0]
    """
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return rz @ np.diag([1.0, -1.0, -1.0])


def rotation_angle(a: Array, b: Array) -> float:
    """The angle (rad) of the rotation from ``a`` to ``b``.

    >>> round(rotation_angle(tool_rotation(0.0), tool_rotation(90.0)), 6) == round(math.pi / 2, 6)
    True
    """
    c = (float(np.trace(a.T @ b)) - 1.0) / 2.0
    return math.acos(max(-1.0, min(1.0, c)))


def slerp(a: Array, b: Array, u: float) -> Array:
    """The rotation ``u`` of the way from ``a`` to ``b`` (0 ≤ u ≤ 1)."""
    ra, rb = mink.SO3.from_matrix(a), mink.SO3.from_matrix(b)
    return np.asarray(ra.interpolate(rb, u).as_matrix(), dtype=float)


def _axis_rotation(axis: Array, angle: float) -> Array:
    k = axis / np.linalg.norm(axis)
    cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * cross + (1 - math.cos(angle)) * cross @ cross


def handover_rotations(
    release_mm: Array,
    grasp_mm: Array,
    holder_yaw_deg: float,
    taker_yaw_deg: float,
    tilt_deg: float = HANDOVER_TILTS_DEG[0],
    flips: tuple[bool, bool] = (False, False),
) -> tuple[Array, Array]:
    """The two tools' orientations for a hand-over: the holder's fingertips
    at ``release_mm``, the taker's at ``grasp_mm``, a few cm apart along the
    string. Each hand turns its narrow side (its x axis, 64 mm on the Panda
    against 204 mm across the fingers) along the string, so its fingers
    close across the cord, and leans ``tilt_deg`` away from the other about
    the horizontal axis across the string: the fingertips stay where the
    plan puts them and the hands above them part like a V. Of the two ways
    to lay its x along the string, each takes the nearer its base's x, or
    the other where ``flips`` says so (joint 7 may need it).

    >>> h, t = handover_rotations(np.zeros(3), np.array([0.0, 30.0, 0.0]), 0.0, 180.0, 30.0)
    >>> (h[:, 2].round(3) + 0.0).tolist(), (t[:, 2].round(3) + 0.0).tolist()
    ([0.0, 0.5, -0.866], [0.0, -0.5, -0.866])
    """
    d = np.asarray(grasp_mm, dtype=float)[:2] - np.asarray(release_mm, dtype=float)[:2]
    n = float(np.linalg.norm(d))
    u = np.array([d[0] / n, d[1] / n, 0.0]) if n > 1e-9 else np.array([1.0, 0.0, 0.0])
    across = np.cross([0.0, 0.0, 1.0], u)
    along = math.degrees(math.atan2(u[1], u[0]))
    out = []
    for yaw, sign, flip in ((holder_yaw_deg, -1.0, flips[0]), (taker_yaw_deg, 1.0, flips[1])):
        turn = (along - yaw + 90.0) % 180.0 - 90.0  # the nearer of along, along + 180
        base = tool_rotation(yaw + turn + (180.0 if flip else 0.0))
        out.append(_axis_rotation(across, sign * math.radians(tilt_deg)) @ base)
    return out[0], out[1]


def handover_options(
    release_mm: Array, grasp_mm: Array, holder_yaw_deg: float, taker_yaw_deg: float
) -> list[tuple[Array, Array]]:
    """The hand-over orientations to try, in turn (the holder's, the taker's):
    each tilt of :data:`HANDOVER_TILTS_DEG`, each way round of each hand, the
    default first. The placement tries them as the trajectory does, so a
    hand-over one tilt blocks (a tall rod beside the grasp) is not given up."""
    return [
        handover_rotations(release_mm, grasp_mm, holder_yaw_deg, taker_yaw_deg, tilt, flips)
        for tilt, flips in itertools.product(HANDOVER_TILTS_DEG, _FLIPS)
    ]


@dataclass(frozen=True, eq=False)
class PathSolution:
    """``qpos``: one row of the whole scene's ``qpos`` per point; ``error_mm``:
    how far the tool ended from each point; ``seconds``: the solve's wall time."""

    qpos: Array
    error_mm: Array
    seconds: float


class Solver:
    """The IK of arm ``arm`` of a workcell; :meth:`solve` runs it along a path."""

    def __init__(self, cell: Workcell, arm: int, collisions: bool = True) -> None:
        m = cell.model
        r = cell.robot
        self.cell, self.arm = cell, arm
        self.site = cell.site(arm)
        self.rotation = mink.SO3.from_matrix(tool_rotation(cell.bases[arm].yaw_deg))
        self.task = mink.FrameTask(self.site, "site", position_cost=1.0, orientation_cost=0.5)
        cost = np.zeros(m.nv)
        own = [m.jnt_dofadr[m.joint(j).id] for j in cell.joint_names(arm)]
        cost[own] = 1e-3
        self.posture = mink.PostureTask(m, cost=cost)
        home = np.zeros(m.nq)
        home[cell.qpos_index(arm)] = r.home
        self.posture.set_target(home)
        frozen = sorted(set(range(m.nv)) - set(own))
        self.constraints = [mink.DofFreezingTask(m, dof_indices=frozen)] if frozen else []
        names = cell.joint_names(arm)
        self.limits: list[mink.Limit] = [
            mink.ConfigurationLimit(m),
            mink.VelocityLimit(m, dict(zip(names, r.velocity, strict=True))),
        ]
        if collisions:
            others = list(cell.obstacles)
            for k in range(len(cell.bases)):
                if k != arm:
                    others += cell.arm_geoms(k)
            # mink 1.3.0's collision bound is gain * (distance - minimum) / dt on a
            # displacement, 1/dt too loose (it lets links penetrate): gain = 0.85 * dt
            self.limits.append(
                mink.CollisionAvoidanceLimit(
                    m,
                    geom_pairs=[(list(cell.arm_geoms(arm)), others)],
                    gain=0.85 * DT,
                    minimum_distance_from_collisions=CLEARANCE_MM * MM,
                    collision_detection_distance=DETECT_MM * MM,
                )
            )

    def tool_mm(self, qpos: Array) -> Array:
        """Where the tool is (mm) with the scene at ``qpos``."""
        d = mujoco.MjData(self.cell.model)
        d.qpos[:] = qpos
        mujoco.mj_kinematics(self.cell.model, d)
        return np.asarray(d.site(self.site).xpos, dtype=float) / MM

    def solve(
        self,
        points_mm: Array,
        qpos: Array,
        max_iterations: int = MAX_ITERATIONS,
        rotations: Array | None = None,
        give_up_mm: float | None = None,
        settle: bool = False,
    ) -> PathSolution:
        """Reach each point of ``points_mm`` in turn, starting from ``qpos``;
        ``rotations`` (one 3x3 per point) replaces the tool-down orientation.
        With ``give_up_mm``, stop at the first point missed by more: the
        solution then ends there. ``settle`` runs every iteration, not only
        until the tool is there: the arm's redundant joints come to the
        posture's optimum too (else the first later iteration swings them
        there at full speed, the tool held but the arm's links sweeping)."""
        conf = mink.Configuration(self.cell.model, qpos.copy())
        rows, errors = [], []
        tol = TOLERANCE_MM * MM
        start = time.perf_counter()
        for n, p in enumerate(np.asarray(points_mm, dtype=float)):
            rot = self.rotation if rotations is None else mink.SO3.from_matrix(rotations[n])
            self.task.set_target(mink.SE3.from_rotation_and_translation(rot, p * MM))
            for _ in range(max_iterations):
                err = self.task.compute_error(conf)
                there = np.linalg.norm(err[:3]) < tol and np.linalg.norm(err[3:]) < _ROT_TOL
                if there and not settle:
                    break
                v = mink.solve_ik(
                    conf,
                    [self.task, self.posture],
                    DT,
                    solver="daqp",
                    damping=1e-6,
                    limits=self.limits,
                    constraints=self.constraints,
                )
                conf.integrate_inplace(v, DT)
            rows.append(conf.q.copy())
            tool = conf.data.site(self.site).xpos
            errors.append(float(np.linalg.norm(tool - p * MM)) / MM)
            if give_up_mm is not None and errors[-1] > give_up_mm:
                break
        return PathSolution(np.array(rows), np.array(errors), time.perf_counter() - start)
