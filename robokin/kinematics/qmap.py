"""q-maps: from the robot's q to Pinocchio's configuration, and back for Jacobians.

A :class:`QMap` is what makes a :class:`~robokin.kinematics.robot.RobotModel` an open
chain or a closed one. Two implementations: :class:`OpenChain` (here:
continuous joints become (cos, sin), nothing else) and
:class:`~robokin.kinematics.loops.LoopClosure` (solves the passive joints of
a closed chain). A new kind of robot (e.g. coupled or mimic joints) is a new
q-map chosen in :mod:`robokin.kinematics.factory`.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
import pinocchio as pin

from robokin.kinematics.joints import JointMap
from robokin.kinematics.tree import Tree


@runtime_checkable
class QMap(Protocol):
    """The q-map protocol.

    Attributes:
        identity: ``expand`` returns q itself and ``reduce`` J itself (the
            per-call fast paths then skip both).
        closed: Whether this is a closed chain (loop closure).
        tree_is_q: :meth:`tree_batch` returns Q itself.
        tree: The kinematic tree, its columns indexing :meth:`tree_batch`'s output.

    """

    identity: bool
    closed: bool
    tree_is_q: bool
    tree: Tree

    def expand(self, q: np.ndarray) -> np.ndarray:
        """Checked q (nq,) -> Pinocchio's configuration (model.nq,)."""

    def expand_batch(self, Q: np.ndarray) -> np.ndarray:
        """Checked Q (N, nq) -> Pinocchio's configurations (N, model.nq)."""

    def reduce(self, J_full: np.ndarray, q_full: np.ndarray) -> np.ndarray:
        """A frame Jacobian over every velocity (6, model.nv) -> over q (6, nq)."""

    def tree_batch(self, Q: np.ndarray, continuous: bool = False) -> np.ndarray:
        """Checked Q (N, nq) -> the tree's batch input (one value per tree column)."""


class OpenChain:
    """The q-map of an open chain (serial or tree): q is Pinocchio's q up to cos/sin joints.

    Args:
        model: The Pinocchio model.
        joints: The joint map.

    """

    closed = False
    tree_is_q = True

    def __init__(self, model: pin.Model, joints: JointMap):
        self.model = model
        self.joints = joints
        n = joints.n
        scalar = ~joints.continuous
        self._iq_scalar, self._col_scalar = joints.idx_q[scalar], np.flatnonzero(scalar)
        self._iq_circle, self._col_circle = joints.idx_q[~scalar], np.flatnonzero(~scalar)
        self._iv = joints.idx_v
        self._neutral = pin.neutral(model)
        self.identity_q = (
            model.nq == n
            and not joints.continuous.any()
            and np.array_equal(joints.idx_q, np.arange(n))
        )
        self.identity_v = model.nv == n and np.array_equal(joints.idx_v, np.arange(n))
        self.identity = self.identity_q and self.identity_v
        # the tree takes q itself: every driven joint reads its angle or displacement column
        self.tree = Tree(model, {j: k for k, j in enumerate(joints.ids)})

    def expand(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio's configuration (model.nq,): continuous joints as (cos, sin)."""
        if self.identity_q:
            return q
        full = self._neutral.copy()
        full[self._iq_scalar] = q[self._col_scalar]
        if len(self._iq_circle):
            angles = q[self._col_circle]
            full[self._iq_circle] = np.cos(angles)
            full[self._iq_circle + 1] = np.sin(angles)
        return full

    def expand_batch(self, Q: np.ndarray) -> np.ndarray:
        """Pinocchio's configurations (N, model.nq)."""
        if self.identity_q:
            return Q
        full = np.tile(self._neutral, (len(Q), 1))
        full[:, self._iq_scalar] = Q[:, self._col_scalar]
        if len(self._iq_circle):
            angles = Q[:, self._col_circle]
            full[:, self._iq_circle] = np.cos(angles)
            full[:, self._iq_circle + 1] = np.sin(angles)
        return full

    def reduce(self, J_full: np.ndarray, q_full: np.ndarray) -> np.ndarray:
        """Columns of the entries of q."""
        return J_full if self.identity_v else J_full[:, self._iv]

    def tree_batch(self, Q: np.ndarray, continuous: bool = False) -> np.ndarray:
        """Q itself (the tree reads angles, not cos/sin)."""
        return Q


__all__ = ["OpenChain", "QMap"]
