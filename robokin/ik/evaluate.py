"""Pose and Jacobian evaluators for the numpy engine: (Q (M, nq)) -> (T (M, 4, 4), J (M, 6, nq)).

J is the LOCAL_WORLD_ALIGNED frame Jacobian, rows [vx vy vz wx wy wz]
(Pinocchio's order). Two sources:

- :func:`chain_evaluator`: the chain arrays of ``robot.chain(frame)`` (the
  same product Pinocchio computes), vectorised over the M configurations;
  the Jacobian column of joint k is [z_k x (p - o_k); z_k] (revolute) or
  [z_k; 0] (prismatic), z_k and o_k its world axis and origin.
- :func:`robot_evaluator`: ``robot.fk`` / ``robot.jacobian`` per configuration
  (closed chains: these include the loop closure); a configuration where the
  loop cannot close gives NaN, which the solver treats as an infinite error.
"""

from __future__ import annotations

import warnings

import numpy as np

from robokin.errors import RobokinError
from robokin.kinematics import PRISMATIC


def chain_evaluator(chain, n: int):
    """Vectorised FK + Jacobian of a :class:`robokin.kinematics.tree.Chain`."""

    def evaluate(Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        M = len(Q)
        R = np.broadcast_to(np.eye(3), (M, 3, 3)).copy()
        p = np.zeros((M, 3))
        Z, Org, kinds, cols = [], [], [], []
        for k in range(len(chain.kind)):
            p = p + R @ chain.p[k]
            R = R @ chain.R[k]
            u = chain.axis[k]
            z = R @ u
            Z.append(z)
            Org.append(p)
            kinds.append(int(chain.kind[k]))
            cols.append(int(chain.column[k]))
            q = Q[:, chain.column[k]]
            if chain.kind[k] == PRISMATIC:
                p = p + z * q[:, None]
                continue
            K = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
            c, s = np.cos(q)[:, None, None], np.sin(q)[:, None, None]
            R = R @ (np.eye(3) + s * K + (1.0 - c) * (K @ K))
        T = np.zeros((M, 4, 4))
        T[:, :3, 3] = p + R @ chain.p_frame
        T[:, :3, :3] = R @ chain.R_frame
        T[:, 3, 3] = 1.0
        J = np.zeros((M, 6, n))
        for z, o, kind, col in zip(Z, Org, kinds, cols, strict=True):
            if kind == PRISMATIC:
                J[:, :3, col] += z
            else:
                J[:, :3, col] += np.cross(z, T[:, :3, 3] - o)
                J[:, 3:, col] += z
        return T, J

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
    """FK + Jacobian through ``robot.fk`` / ``robot.jacobian``, one configuration at a time."""

    def evaluate(Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        M = len(Q)
        T = np.full((M, 4, 4), np.nan)
        J = np.full((M, 6, robot.nq), np.nan)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # q is inside the limits by construction
            for i, q in enumerate(Q):
                try:
                    T[i] = robot.fk(q, frame, strict=False)
                    J[i] = robot.jacobian(q, frame, "local_world_aligned", strict=False)
                except RobokinError:  # the loop cannot close here (or closes singularly)
                    pass
        return T, J

    return evaluate
