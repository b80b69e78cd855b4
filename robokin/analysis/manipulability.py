"""Yoshikawa's manipulability measure w = sqrt(det(J J^T)) of a task Jacobian."""

from __future__ import annotations

import numpy as np


def manipulability(J: np.ndarray) -> float:
    """Yoshikawa w = sqrt(det(J J^T)) = product of the singular values of J (m x n, m <= n).

    Zero exactly at a singular configuration; for m > n (more task rows than
    joints) J J^T is rank deficient and w = 0. Units: those of J's rows
    multiplied (m/rad per position row, 1 per angular row).
    """
    J = np.atleast_2d(np.asarray(J, dtype=float))
    m, n = J.shape
    if m > n:
        return 0.0
    s = np.linalg.svd(J, compute_uv=False)
    return float(np.prod(s))


def condition_number(J: np.ndarray) -> float:
    """sigma_max / sigma_min of J (inf at a singularity)."""
    s = np.linalg.svd(np.atleast_2d(J), compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


__all__ = ["condition_number", "manipulability"]
