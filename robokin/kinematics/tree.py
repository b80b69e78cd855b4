"""The kinematic tree of a Pinocchio model as flat arrays, and its numpy evaluation.

:class:`Tree` is read once from the model: for every joint its parent, its
fixed placement (R, p) in the parent joint's frame, its kind (a rotation about
a unit axis, with codes for +x, +y, +z, or a translation along one) and the
column of the batch input that drives it. Every batch path uses it: the path
of one frame (:class:`Chain`, what the numpy and numba FK engines and the IK
kernels evaluate) and the poses of every joint (what the loop closure needs).
:func:`apply_joint` is the one numpy joint-application helper; the numba side
has its own in :mod:`robokin.kinematics._numba_kernels`. Evaluating these
products is the arithmetic Pinocchio does, so results agree with
``pin.forwardKinematics`` to rounding.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robokin.errors import RobokinError
from robokin.spatial import PRISMATIC_MOTION, joint_motion_from_twist, skew

#: Joint kinds (codes shared with the numba kernels and the IK kernels).
REVOLUTE, PRISMATIC, REV_X, REV_Y, REV_Z = 0, 1, 2, 3, 4
#: A joint batch FK cannot evaluate (not a one-DoF revolute or prismatic joint).
UNSUPPORTED = -1
#: Revolute about a coordinate axis: the two columns of R that R @ Rot(q) mixes.
_PLANES = {REV_X: (1, 2), REV_Y: (2, 0), REV_Z: (0, 1)}


@dataclass(frozen=True)
class Chain:
    """The world-to-frame product of one frame, as flat arrays (K joints on its path).

    Attributes:
        R: (K, 3, 3) rotations of the joints' fixed placements (parent joint frame).
        p: (K, 3) translations of those placements [m].
        kind: (K,) joint kind (REVOLUTE, PRISMATIC, REV_X, REV_Y, REV_Z).
        axis: (K, 3) unit joint axis in the joint frame.
        column: (K,) column of the batch input Q that drives each joint.
        R_frame: (3, 3) rotation of the frame in its parent joint.
        p_frame: (3,) translation of the frame in its parent joint [m].

    """

    R: np.ndarray
    p: np.ndarray
    kind: np.ndarray
    axis: np.ndarray
    column: np.ndarray
    R_frame: np.ndarray
    p_frame: np.ndarray


class Tree:
    """Every joint of a Pinocchio model, as arrays indexed by joint id (0: the universe).

    Args:
        model: The Pinocchio model.
        column_of_joint: Pinocchio joint id -> column of the batch input that
            gives its value (an angle [rad] or a displacement [m]); joints
            without a column cannot be evaluated.

    Attributes:
        parent: (njoints,) parent joint id.
        R, p: (njoints, 3, 3), (njoints, 3) fixed placements in the parent joint.
        kind: (njoints,) joint kind (UNSUPPORTED for other joints).
        axis: (njoints, 3) unit axis in the joint frame.
        column: (njoints,) input column (-1: none).

    """

    def __init__(self, model: pin.Model, column_of_joint: dict[int, int]):
        self.model = model
        n = model.njoints
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        self.parent = np.array(model.parents, dtype=np.int64)
        self.R = np.zeros((n, 3, 3))
        self.p = np.zeros((n, 3))
        self.kind = np.full(n, UNSUPPORTED, dtype=np.int64)
        self.axis = np.zeros((n, 3))
        self.column = np.full(n, -1, dtype=np.int64)
        self.R[0] = np.eye(3)
        for j in range(1, n):
            M = model.jointPlacements[j]
            self.R[j], self.p[j] = M.rotation, M.translation
            self.column[j] = column_of_joint.get(j, -1)
            motion = joint_motion_from_twist(data.joints[j].S) if model.nvs[j] == 1 else None
            if motion is None:
                continue
            what, self.axis[j] = motion
            if what == PRISMATIC_MOTION:
                self.kind[j] = PRISMATIC
                continue
            self.kind[j] = REVOLUTE
            for code, e in ((REV_X, 0), (REV_Y, 1), (REV_Z, 2)):
                if self.axis[j, e] == 1.0:
                    self.kind[j] = code
        self.support = {}  # joint id -> joints from the root to it (inclusive)
        for j in range(1, n):
            path, k = [], j
            while k > 0:
                path.append(k)
                k = int(self.parent[k])
            self.support[j] = path[::-1]
        self._chains: dict[int, Chain] = {}

    def check(self, joints, what: str) -> None:
        """Raise RobokinError if a joint of ``joints`` cannot be evaluated."""
        for j in joints:
            name = self.model.names[j]
            if self.kind[j] == UNSUPPORTED:
                raise RobokinError(
                    f"{what}: joint {name!r} ({self.model.joints[j].shortname()}) is not a "
                    "one-DoF revolute or prismatic joint"
                )
            if self.column[j] < 0:
                raise RobokinError(f"{what}: joint {name!r} is not driven by q")

    def chain(self, frame_id: int) -> Chain:
        """The :class:`Chain` of a frame (cached).

        Raises:
            RobokinError: A joint on the path cannot be evaluated.

        """
        chain = self._chains.get(frame_id)
        if chain is None:
            frame = self.model.frames[frame_id]
            path = self.support.get(frame.parentJoint, [])
            self.check(path, f"batch FK of {frame.name!r}")
            path = np.array(path, dtype=np.int64)
            chain = Chain(
                np.ascontiguousarray(self.R[path]),
                np.ascontiguousarray(self.p[path]),
                np.ascontiguousarray(self.kind[path]),
                np.ascontiguousarray(self.axis[path]),
                np.ascontiguousarray(self.column[path]),
                np.ascontiguousarray(frame.placement.rotation, dtype=float),
                np.ascontiguousarray(frame.placement.translation, dtype=float),
            )
            for value in chain.__dict__.values():
                value.setflags(write=False)
            self._chains[frame_id] = chain
        return chain

    def joint_poses(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World rotations (njoints, N, 3, 3) and origins (njoints, N, 3) of every joint.

        Args:
            Q: Batch input (N, ncols) [rad or m].

        """
        N, n = len(Q), self.model.njoints
        R = np.empty((n, N, 3, 3))
        o = np.empty((n, N, 3))
        R[0], o[0] = np.eye(3), 0.0
        for j in range(1, n):
            i = self.parent[j]
            R[j], o[j] = apply_joint(
                R[i],
                o[i].copy(),
                self.R[j],
                self.p[j],
                self.kind[j],
                self.axis[j],
                Q[:, self.column[j]],
            )
        return R, o


def apply_joint(
    R: np.ndarray,
    p: np.ndarray,
    R_place: np.ndarray,
    p_place: np.ndarray,
    kind: int,
    axis: np.ndarray,
    q: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """One joint for C configurations: (R, p) <- (R, p) * placement * motion(q).

    Args:
        R: (C, 3, 3) world rotations of the parent frame (not modified).
        p: (C, 3) world origins of the parent frame (updated in place).
        R_place: (3, 3) rotation of the joint's fixed placement in its parent.
        p_place: (3,) translation of that placement [m].
        kind: Joint kind.
        axis: (3,) unit axis in the joint frame.
        q: (C,) joint values [rad or m].

    Returns:
        (R, p) of the joint frame: rotations (C, 3, 3) (a new array), origins (C, 3).

    """
    C = len(q)
    flat = R.reshape(3 * C, 3)
    p += (flat @ p_place).reshape(C, 3)
    R = (flat @ R_place).reshape(C, 3, 3)
    if kind == PRISMATIC:
        p += (R.reshape(3 * C, 3) @ axis).reshape(C, 3) * q[:, None]
        return R, p
    c, s = np.cos(q)[:, None], np.sin(q)[:, None]
    if kind in _PLANES:
        # R Rz: (col0, col1) <- (c col0 + s col1, c col1 - s col0); likewise (1, 2)
        # for Rx and (2, 0) for Ry
        i, j = _PLANES[int(kind)]
        ci, cj = R[:, :, i].copy(), R[:, :, j]
        R[:, :, i] = c * ci + s * cj
        R[:, :, j] = c * cj - s * ci
        return R, p
    K = skew(axis)
    c3, s3 = c[:, :, None], s[:, :, None]
    return np.matmul(R, np.eye(3) + s3 * K + (1.0 - c3) * (K @ K)), p


def fk_chain(Q: np.ndarray, chain: Chain, out: np.ndarray, chunk: int) -> np.ndarray:
    """Fill ``out`` (N, 4, 4) with the chain's poses for Q (N, ncols), ``chunk`` rows at a time.

    Fixed placements are one matrix product over the whole chunk (the (C, 3, 3)
    rotations seen as a (3C, 3) matrix); temporaries: a few (C, 3, 3) arrays.
    """
    for start in range(0, len(Q), chunk):
        Qc = Q[start : start + chunk]
        C = len(Qc)
        R = np.broadcast_to(np.eye(3), (C, 3, 3)).copy()
        p = np.zeros((C, 3))
        for k in range(len(chain.kind)):
            R, p = apply_joint(
                R, p, chain.R[k], chain.p[k], chain.kind[k], chain.axis[k], Qc[:, chain.column[k]]
            )
        block = out[start : start + C]
        flat = R.reshape(3 * C, 3)
        block[:, :3, 3] = p + (flat @ chain.p_frame).reshape(C, 3)
        block[:, :3, :3] = (flat @ chain.R_frame).reshape(C, 3, 3)
        block[:, 3, :3] = 0.0
        block[:, 3, 3] = 1.0
    return out


def linear_column(z: np.ndarray, r: np.ndarray, prismatic: bool) -> np.ndarray:
    """Linear rows (C, 3) of a joint's Jacobian column at a point: z x r, or z if prismatic.

    Args:
        z: (C, 3) world joint axes.
        r: (C, 3) point minus joint origin, world axes [m].
        prismatic: Whether the joint translates along z.

    """
    if prismatic:
        return z
    column = np.empty_like(z)
    column[:, 0] = z[:, 1] * r[:, 2] - z[:, 2] * r[:, 1]
    column[:, 1] = z[:, 2] * r[:, 0] - z[:, 0] * r[:, 2]
    column[:, 2] = z[:, 0] * r[:, 1] - z[:, 1] * r[:, 0]
    return column


def fk_jacobian_chain(Q: np.ndarray, chain: Chain, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Poses (M, 4, 4) and LOCAL_WORLD_ALIGNED Jacobians (M, 6, n) of the chain at Q (M, ncols).

    The numpy engine's FK + frame Jacobian (rows [vx vy vz wx wy wz],
    Pinocchio's order; n columns, indexed by ``chain.column``): the joints are
    applied by :func:`apply_joint` as in :func:`fk_chain`, and the column of
    joint k is [z_k x (p - o_k); z_k] (revolute) or [z_k; 0] (prismatic),
    z_k and o_k its world axis and origin. The compiled twin is
    :func:`robokin.kinematics._numba_chain.fk_jacobian`.
    """
    M = len(Q)
    R = np.broadcast_to(np.eye(3), (M, 3, 3)).copy()
    p = np.zeros((M, 3))
    axes, origins = [], []
    for k in range(len(chain.kind)):
        R, p = apply_joint(
            R, p, chain.R[k], chain.p[k], chain.kind[k], chain.axis[k], Q[:, chain.column[k]]
        )
        axes.append((R.reshape(3 * M, 3) @ chain.axis[k]).reshape(M, 3))
        origins.append(p.copy())
    flat = R.reshape(3 * M, 3)
    T = np.zeros((M, 4, 4))
    T[:, :3, 3] = p + (flat @ chain.p_frame).reshape(M, 3)
    T[:, :3, :3] = (flat @ chain.R_frame).reshape(M, 3, 3)
    T[:, 3, 3] = 1.0
    J = np.zeros((M, 6, n))
    for k, (z, o) in enumerate(zip(axes, origins, strict=True)):
        col, prismatic = chain.column[k], chain.kind[k] == PRISMATIC
        J[:, :3, col] += linear_column(z, T[:, :3, 3] - o, prismatic)
        if not prismatic:
            J[:, 3:, col] += z
    return T, J


__all__ = [
    "PRISMATIC",
    "REVOLUTE",
    "REV_X",
    "REV_Y",
    "REV_Z",
    "Chain",
    "Tree",
    "apply_joint",
    "fk_chain",
    "fk_jacobian_chain",
    "linear_column",
]
