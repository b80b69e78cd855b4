"""Former home of batch FK, kept so that old imports work: see engines.py and tree.py."""

from __future__ import annotations

import numpy as np

from robokin.kinematics.engines import AUTO_NUMBA_MIN, CHUNK, numba_available, numba_kernels
from robokin.kinematics.engines import ENGINE_NAMES as ENGINES
from robokin.kinematics.tree import PRISMATIC, REV_X, REV_Y, REV_Z, REVOLUTE, Chain, Tree
from robokin.kinematics.tree import fk_chain as _fk_chain


def chain_from_model(model, frame_id: int, column_of_joint: dict[int, int]) -> Chain:
    """The :class:`Chain` of a frame (``Tree(model, column_of_joint).chain(frame_id)``)."""
    return Tree(model, column_of_joint).chain(frame_id)


def fk_numpy(Q: np.ndarray, chain: Chain, out: np.ndarray, chunk: int = CHUNK) -> np.ndarray:
    """Fill ``out`` (N, 4, 4) with the chain's poses (the numpy engine's product)."""
    return _fk_chain(Q, chain, out, chunk)


def fk_numba(Q, chain: Chain, out, lower, upper) -> tuple[int, int]:
    """Fill ``out`` with the compiled kernel; returns (rows with NaN/inf, rows outside)."""
    c = chain
    bad = numba_kernels().fk_chain(
        Q, c.R, c.p, c.kind, c.axis, c.column, c.R_frame, c.p_frame, lower, upper, out
    )
    return int(bad[0]), int(bad[1])


__all__ = [
    "AUTO_NUMBA_MIN",
    "CHUNK",
    "ENGINES",
    "PRISMATIC",
    "REVOLUTE",
    "REV_X",
    "REV_Y",
    "REV_Z",
    "Chain",
    "chain_from_model",
    "fk_numba",
    "fk_numpy",
    "numba_available",
]
