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
  ``auto`` when numba is installed (``pip install 'robokin[fast]'``).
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
    if numba_available():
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


def _rotations(axis: np.ndarray, kind: int, angle: np.ndarray) -> np.ndarray:
    """(C, 3, 3) rotations about a unit axis by angles (C,)."""
    c, s = np.cos(angle), np.sin(angle)
    M = np.zeros((len(angle), 3, 3))
    if kind == REV_Z:
        M[:, 0, 0], M[:, 0, 1], M[:, 1, 0], M[:, 1, 1], M[:, 2, 2] = c, -s, s, c, 1.0
        return M
    if kind == REV_X:
        M[:, 0, 0], M[:, 1, 1], M[:, 1, 2], M[:, 2, 1], M[:, 2, 2] = 1.0, c, -s, s, c
        return M
    if kind == REV_Y:
        M[:, 0, 0], M[:, 0, 2], M[:, 1, 1], M[:, 2, 0], M[:, 2, 2] = c, s, 1.0, -s, c
        return M
    u = axis
    K = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    M[:] = np.eye(3)
    M += s[:, None, None] * K + (1.0 - c)[:, None, None] * (K @ K)
    return M


def fk_numpy(Q: np.ndarray, chain: Chain, out: np.ndarray, chunk: int = CHUNK) -> np.ndarray:
    """Fill ``out`` (N, 4, 4) with the chain's poses, vectorised per chunk."""
    for start in range(0, len(Q), chunk):
        Qc = Q[start : start + chunk]
        C = len(Qc)
        R = np.broadcast_to(np.eye(3), (C, 3, 3)).copy()
        p = np.zeros((C, 3))
        for k in range(len(chain.kind)):
            p = p + R @ chain.p[k]
            R = R @ chain.R[k]
            q = Qc[:, chain.column[k]]
            if chain.kind[k] == PRISMATIC:
                p = p + (R @ chain.axis[k]) * q[:, None]
            else:
                R = R @ _rotations(chain.axis[k], chain.kind[k], q)
        block = out[start : start + C]
        block[:, :3, 3] = p + R @ chain.p_frame
        block[:, :3, :3] = R @ chain.R_frame
        block[:, 3, :3] = 0.0
        block[:, 3, 3] = 1.0
    return out
