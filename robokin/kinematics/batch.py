"""Batch forward kinematics: many configurations of one frame at once.

The chain from the world to a frame is read from the Pinocchio model itself
(so it works for robokin's URDFs and for foreign ones alike): for every joint
on the path, its fixed placement in the parent joint's frame and its motion (a
rotation about, or a translation along, a unit axis), then the frame's
placement in its parent joint. Evaluating this product is the same arithmetic
Pinocchio does, so results agree with ``pin.forwardKinematics`` to rounding.

Engines (``fk_batch(engine=...)``):

- ``numba``: a compiled kernel, parallel over configurations (``prange``),
  cached on disk (``cache=True``); no temporaries per configuration. Chosen by
  ``auto`` when numba is installed (``pip install 'robokin[fast]'``) and the
  batch has at least AUTO_NUMBA_MIN configurations.
- ``numpy``: the same product vectorised over chunks of configurations, so
  temporaries stay bounded (``chunk`` rows at a time).
- ``pinocchio``: a Python loop over ``pin.forwardKinematics`` (reference).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robokin.errors import OptionalDependencyError

ENGINES: tuple[str, ...] = ("auto", "numba", "numpy", "pinocchio")
#: ``auto`` uses numba from this many configurations on (below, numpy is as quick
#: and a process need not import numba at all).
AUTO_NUMBA_MIN = 2048
#: Configurations per chunk for the numpy engine and for input checks.
CHUNK = 32768

# joint kinds in a Chain
REVOLUTE, PRISMATIC, REV_X, REV_Y, REV_Z = 0, 1, 2, 3, 4


@dataclass(frozen=True)
class Chain:
    """The world-to-frame product of one frame, as flat arrays.

    Attributes:
        R: (K, 3, 3) rotations of the joints' fixed placements (parent joint frame).
        p: (K, 3) translations of those placements [m].
        kind: (K,) joint kind (REVOLUTE, PRISMATIC, REV_X, REV_Y, REV_Z).
        axis: (K, 3) unit joint axis in the joint frame.
        column: (K,) column of Q that drives each joint.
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


def chain_from_model(model: pin.Model, frame_id: int, column_of_joint: dict[int, int]) -> Chain:
    """Extract the chain of ``frame_id`` from a Pinocchio model.

    Args:
        model: The Pinocchio model.
        frame_id: The frame.
        column_of_joint: Pinocchio joint id -> column of Q giving its value
            (an angle [rad] or a displacement [m]).

    Raises:
        KeyError: A joint on the path has no column (e.g. a passive joint of
            a closed chain: such robots must override batch FK).
        ValueError: A joint on the path is not a one-DoF revolute/prismatic joint.

    """
    frame = model.frames[frame_id]
    path = []
    j = frame.parentJoint
    while j > 0:
        path.append(j)
        j = model.parents[j]
    path.reverse()
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    K = len(path)
    R = np.zeros((K, 3, 3))
    p = np.zeros((K, 3))
    kind = np.zeros(K, dtype=np.int64)
    axis = np.zeros((K, 3))
    column = np.zeros(K, dtype=np.int64)
    for k, j in enumerate(path):
        if model.nvs[j] != 1:
            raise ValueError(f"joint {model.names[j]!r} has {model.nvs[j]} DoF; only 1-DoF joints")
        M = model.jointPlacements[j]
        R[k], p[k] = M.rotation, M.translation
        S = np.asarray(data.joints[j].S).reshape(6)
        v, w = S[:3], S[3:]
        if np.linalg.norm(w) > 0.5 and np.linalg.norm(v) < 1e-12:
            axis[k] = w / np.linalg.norm(w)
            kind[k] = REVOLUTE
            for code, e in ((REV_X, 0), (REV_Y, 1), (REV_Z, 2)):
                if axis[k, e] == 1.0:
                    kind[k] = code
        elif np.linalg.norm(w) < 1e-12 and np.linalg.norm(v) > 0.5:
            axis[k] = v / np.linalg.norm(v)
            kind[k] = PRISMATIC
        else:
            raise ValueError(f"joint {model.names[j]!r} is neither revolute nor prismatic")
        column[k] = column_of_joint[j]
    F = frame.placement
    return Chain(
        R,
        p,
        kind,
        axis,
        column,
        np.ascontiguousarray(F.rotation, dtype=float),
        np.ascontiguousarray(F.translation, dtype=float),
    )


# --------------------------------------------------------------------------- numba

_NUMBA = {}


def numba_available() -> bool:
    """Whether numba can be imported (the ``fast`` extra)."""
    if "ok" not in _NUMBA:
        try:
            import numba  # noqa: F401

            _NUMBA["ok"] = True
        except ImportError:
            _NUMBA["ok"] = False
    return _NUMBA["ok"]


def _kernels():
    """Compile (or load from the cache) the numba kernels, once per process."""
    if "fk" in _NUMBA:
        return _NUMBA["fk"], _NUMBA["count"]
    if not numba_available():
        raise OptionalDependencyError("numba", "fast", "compiled batch forward kinematics")
    from robokin.kinematics import _numba_kernels as kn

    _NUMBA["fk"], _NUMBA["count"] = kn.fk_chain, kn.count_bad
    return _NUMBA["fk"], _NUMBA["count"]


def fk_numba(
    Q: np.ndarray, chain: Chain, out: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[int, int]:
    """Fill ``out`` (N, 4, 4) with the chain's poses for Q (N, ncols), compiled.

    The input check runs in the same pass: returns (rows with NaN/inf, finite
    rows outside [lower, upper]); ``out`` is meaningless for rows with NaN/inf.
    """
    fk, _ = _kernels()
    nonfinite, outside = fk(
        Q,
        chain.R,
        chain.p,
        chain.kind,
        chain.axis,
        chain.column,
        chain.R_frame,
        chain.p_frame,
        lower,
        upper,
        out,
    )
    return int(nonfinite), int(outside)


def count_bad(Q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> tuple[int, int]:
    """(non-finite rows, out-of-limit rows) of Q, compiled if numba is there."""
    if len(Q) >= AUTO_NUMBA_MIN and numba_available():
        _, count = _kernels()
        nonfinite, outside = count(Q, lower, upper)
        return int(nonfinite), int(outside)
    nonfinite = outside = 0
    for start in range(0, len(Q), CHUNK):
        Qc = Q[start : start + CHUNK]
        finite = np.isfinite(Qc).all(axis=1)
        nonfinite += int((~finite).sum())
        inside = ((Qc >= lower) & (Qc <= upper)).all(axis=1)
        outside += int((finite & ~inside).sum())
    return nonfinite, outside


# --------------------------------------------------------------------------- numpy


def fk_numpy(Q: np.ndarray, chain: Chain, out: np.ndarray, chunk: int = CHUNK) -> np.ndarray:
    """Fill ``out`` (N, 4, 4) with the chain's poses, vectorised per chunk.

    Fixed placements are one matrix product over the whole chunk (the (C, 3, 3)
    rotations seen as a (3C, 3) matrix); the joint rotations mix two columns
    elementwise (axis x, y, z) or use Rodrigues' formula (any other axis).
    Temporaries: a few (C, 3, 3) arrays.
    """
    for start in range(0, len(Q), chunk):
        Qc = Q[start : start + chunk]
        C = len(Qc)
        R = np.broadcast_to(np.eye(3), (C, 3, 3)).copy()
        p = np.zeros((C, 3))
        for k in range(len(chain.kind)):
            flat = R.reshape(3 * C, 3)
            p += (flat @ chain.p[k]).reshape(C, 3)
            R = (flat @ chain.R[k]).reshape(C, 3, 3)
            q = Qc[:, chain.column[k]]
            kind = chain.kind[k]
            if kind == PRISMATIC:
                p += (R.reshape(3 * C, 3) @ chain.axis[k]).reshape(C, 3) * q[:, None]
                continue
            c, s = np.cos(q)[:, None], np.sin(q)[:, None]
            if kind in (REV_X, REV_Y, REV_Z):
                # R Rz: (col0, col1) <- (c col0 + s col1, c col1 - s col0); likewise (1, 2)
                # for Rx and (2, 0) for Ry
                i, j = {REV_Z: (0, 1), REV_X: (1, 2), REV_Y: (2, 0)}[int(kind)]
                ci, cj = R[:, :, i].copy(), R[:, :, j]
                R[:, :, i] = c * ci + s * cj
                R[:, :, j] = c * cj - s * ci
            else:
                u = chain.axis[k]
                K = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
                c3, s3 = c[:, :, None], s[:, :, None]
                M = np.eye(3) + s3 * K + (1.0 - c3) * (K @ K)
                R = np.matmul(R, M)
        block = out[start : start + C]
        flat = R.reshape(3 * C, 3)
        block[:, :3, 3] = p + (flat @ chain.p_frame).reshape(C, 3)
        block[:, :3, :3] = (flat @ chain.R_frame).reshape(C, 3, 3)
        block[:, 3, :3] = 0.0
        block[:, 3, 3] = 1.0
    return out
