"""Pose and Jacobian evaluators for the numpy engine: (Q (M, nq)) -> (T (M, 4, 4), J (M, 6, nq)).

J is the LOCAL_WORLD_ALIGNED frame Jacobian, rows [vx vy vz wx wy wz]
(Pinocchio's order). Two sources:

- :func:`chain_evaluator`: the chain arrays of ``robot.chain(frame)`` (the
  same product Pinocchio computes), vectorised over the M configurations by
  :func:`robokin.kinematics.tree.fk_jacobian_chain`.
- :func:`robot_evaluator`: ``robot.fk_jacobian`` per configuration
  (closed chains: these include the loop closure); a configuration where the
  loop cannot close gives NaN, which the solver treats as an infinite error.
"""

from __future__ import annotations

import warnings

import numpy as np

from robokin.errors import RobokinError
from robokin.kinematics import PRISMATIC
from robokin.kinematics.tree import fk_jacobian_chain


def chain_evaluator(chain, n: int):
    """Vectorised FK + Jacobian of a :class:`robokin.kinematics.tree.Chain`.

    :func:`robokin.kinematics.tree.fk_jacobian_chain` over the rows of Q.
    """

    def evaluate(Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return fk_jacobian_chain(Q, chain, n)

    return evaluate


def joint_periods(chain, n: int) -> np.ndarray:
    """(n,) 2 pi for each joint that only rotates on ``chain`` (q, q +- 2 pi: one pose), else 0.

    The solver wraps such a joint from one limit to the other when its limits
    span 2 pi or more (a joint off the chain, or prismatic, never wraps).
    """
    revolute = np.zeros(n, dtype=bool)
    prismatic = np.zeros(n, dtype=bool)
    for kind, col in zip(chain.kind, chain.column, strict=True):
        (prismatic if kind == PRISMATIC else revolute)[col] = True
    return np.where(revolute & ~prismatic, 2.0 * np.pi, 0.0)


def robot_evaluator(robot, frame: str):
    """FK + Jacobian through ``robot.fk_jacobian``, one configuration at a time.

    (One loop closure per configuration: ``robot.fk`` and ``robot.jacobian``
    would each solve it.)
    """

    def evaluate(Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        M = len(Q)
        T = np.full((M, 4, 4), np.nan)
        J = np.full((M, 6, robot.nq), np.nan)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # q is inside the limits by construction
            for i, q in enumerate(Q):
                try:
                    T[i], J[i] = robot.fk_jacobian(q, frame, "local_world_aligned", strict=False)
                except RobokinError:  # the loop cannot close here (or closes singularly)
                    pass
        return T, J

    return evaluate
