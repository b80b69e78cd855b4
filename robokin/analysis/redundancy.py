"""Kinematic redundancy (notes 2.10.2): m < N for a task of dimension m.

The task Jacobian J_T is a selection of rows of the tool Jacobian
``robot.jacobian(q, "tool0", "local_world_aligned")`` (rows vx vy vz wx wy wz:
the time derivative of the tool position and the world angular velocity; for a
planar task phi' = wz). Then

- degree of redundancy: N - m (a property of arm + task, not of q);
- rank: number of singular values of J_T above ``RTOL * sigma_max``;
- singular: rank < m;
- null space: an orthonormal basis (n x k, k = N - rank) of ker J_T from the
  SVD: joint velocities that leave the task coordinates still (self-motion);
- manipulability: sqrt(det(J_T J_T^T)).

Default configuration: a seeded random point of the joint box
(``numpy.random.default_rng(0)``), re-drawn (same generator) until J_T has
full rank, so the default is reproducible and non-singular.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from robokin.analysis.manipulability import manipulability
from robokin.errors import RobokinError, SingularityError, TaskError  # noqa: F401 (re-exported)
from robokin.kinematics import JointLimitWarning
from robokin.kinematics.task import (  # noqa: F401 (re-exported)
    COORDINATES,
    TASKS,
    task_error_from_poses,
    task_rows,
)

RTOL = 1e-9


def task_jacobian(robot, q, task: str, frame: str | None = None) -> np.ndarray:
    """(m, n) rows of the LOCAL_WORLD_ALIGNED tool Jacobian selected by ``task``."""
    return robot.jacobian(q, frame, "local_world_aligned")[task_rows(task)]


def task_error(robot, q, q_ref_pose: np.ndarray, task: str, frame: str | None = None) -> np.ndarray:
    """Task-coordinate error of pose fk(q) from a reference pose (4, 4).

    Position rows: p - p_ref [m]; angular rows: log3(R R_ref^T) [rad] (world);
    :func:`robokin.kinematics.task.task_error_from_poses`.
    """
    return task_error_from_poses(robot.fk(q, frame), q_ref_pose)[task_rows(task)]


@dataclass
class RedundancyResult:
    """Redundancy analysis of an arm for a task at a configuration."""

    task: str
    q: np.ndarray
    joints: int
    task_dimension: int
    degree_of_redundancy: int
    rank: int
    singular: bool
    null_space: np.ndarray
    singular_values: np.ndarray
    manipulability: float
    jacobian: np.ndarray

    def to_dict(self) -> dict:
        """The contract's JSON object plus q, singular values and manipulability."""
        return {
            "joints": self.joints,
            "task": self.task,
            "task_dimension": self.task_dimension,
            "degree_of_redundancy": self.degree_of_redundancy,
            "rank": self.rank,
            "singular": self.singular,
            "null_space": self.null_space.tolist(),
            "q": self.q.tolist(),
            "singular_values": self.singular_values.tolist(),
            "manipulability": self.manipulability,
        }


def rank_and_null_space(J: np.ndarray, rtol: float = RTOL) -> tuple[int, np.ndarray, np.ndarray]:
    """(rank, orthonormal null-space basis n x k, singular values) of J by SVD."""
    m, n = J.shape
    U, s, Vt = np.linalg.svd(J, full_matrices=True)
    tol = rtol * (s[0] if s.size and s[0] > 0 else 1.0)
    rank = int(np.sum(s > tol))
    return rank, Vt[rank:].T.copy(), s


def default_q(robot, task: str, seed: int = 0, tries: int = 100) -> np.ndarray:
    """The documented default: a seeded random, non-singular configuration."""
    rng = np.random.default_rng(seed)
    rows = task_rows(task)
    q = None
    for _ in range(tries):
        q = robot.lower + rng.random(robot.nq) * (robot.upper - robot.lower)
        J = robot.jacobian(q, None, "local_world_aligned")[rows]
        rank, _, _ = rank_and_null_space(J)
        if rank == min(len(rows), robot.nq):
            return q
    return q


def redundancy(robot, task: str, q=None, frame: str | None = None) -> RedundancyResult:
    """Degree of redundancy, rank, singularity, null space and manipulability.

    Args:
        robot: A :class:`robokin.kinematics.robot.RobotModel`.
        task: ``position`` | ``pose`` | ``planar`` | ``planar_pose`` | comma list.
        q: Joint configuration (SI); default :func:`default_q`.
        frame: Tool frame.
    """
    rows = task_rows(task)
    q = default_q(robot, task) if q is None else robot.check_q(q)
    with warnings.catch_warnings():  # check_q has reported a q outside the limits
        warnings.simplefilter("ignore", JointLimitWarning)
        J = robot.jacobian(q, frame, "local_world_aligned")[rows]
    m, n = J.shape
    rank, N, s = rank_and_null_space(J)
    return RedundancyResult(
        task=str(task),
        q=np.asarray(q, float),
        joints=n,
        task_dimension=m,
        degree_of_redundancy=n - m,
        rank=rank,
        singular=rank < m,
        null_space=N,
        singular_values=s,
        manipulability=manipulability(J) if rank == m else 0.0,
        jacobian=J,
    )


@dataclass
class SelfMotion:
    """A self-motion path: joints move, the task coordinates stay.

    Attributes:
        Q: (k, n) configurations along the path.
        drift: (k,) norm of the task error from the start [m or rad].
        task: The task.
    """

    Q: np.ndarray
    drift: np.ndarray
    task: str


def self_motion(
    robot,
    q0,
    task: str = "planar",
    step: float = 0.02,
    steps: int = 300,
    frame: str | None = None,
    corrections: int = 3,
    direction: int = 1,
) -> SelfMotion:
    """Integrate q' = N(q) z (|z| = 1) with re-projection onto the task.

    Each step moves ``step`` [rad] along the first null-space vector (its sign
    kept continuous), then ``corrections`` Gauss-Newton steps
    q <- q - J_T^+ e(q) pull the task coordinates back to their start value.
    Stops at a singularity (rank < m) or when a joint leaves its limits.

    Raises:
        SingularityError: No null space at q0 (degree of redundancy <= 0 or singular).
    """
    q = robot.check_q(q0).copy()
    T0 = robot.fk(q, frame)
    J = task_jacobian(robot, q, task, frame)
    rank, N, _ = rank_and_null_space(J)
    if N.shape[1] == 0:
        raise SingularityError(f"no self-motion: task {task!r} leaves no null space at q0")
    v = direction * N[:, 0]
    path, drift = [q.copy()], [0.0]
    for _ in range(steps):
        J = task_jacobian(robot, q, task, frame)
        rank, N, _ = rank_and_null_space(J)
        if rank < J.shape[0] or N.shape[1] == 0:
            break
        n = N[:, 0] if N.shape[1] == 1 else N @ (N.T @ v)
        n = n / np.linalg.norm(n)
        v = n if np.dot(n, v) >= 0 else -n
        q_new = q + step * v
        for _ in range(corrections):
            e = task_error(robot, q_new, T0, task, frame)
            q_new = q_new - np.linalg.pinv(task_jacobian(robot, q_new, task, frame)) @ e
        if np.any(q_new < robot.lower) or np.any(q_new > robot.upper):
            break
        q = q_new
        path.append(q.copy())
        drift.append(float(np.linalg.norm(task_error(robot, q, T0, task, frame))))
    return SelfMotion(np.array(path), np.array(drift), str(task))


__all__ = [
    "COORDINATES",
    "TASKS",
    "RedundancyResult",
    "SelfMotion",
    "TaskError",
    "default_q",
    "rank_and_null_space",
    "redundancy",
    "self_motion",
    "task_error",
    "task_jacobian",
    "task_rows",
]
