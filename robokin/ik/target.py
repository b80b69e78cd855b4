"""Inputs of the IK solvers: targets and seeds.

The task error and the task masks are those of :mod:`robokin.kinematics.task`
(:func:`~robokin.kinematics.task.task_error_from_poses`,
:func:`~robokin.kinematics.task.task_mask`).
"""

from __future__ import annotations

import numpy as np

from robokin.errors import RobokinError, TargetError  # noqa: F401 (re-exported)
from robokin.limits import MAX_IK_ITERATIONS, MAX_IK_RESTARTS, MAX_SEED, MAX_TARGET_COORDINATE

#: Largest deviation of R^T R from I [-] accepted in a target.
ORTHONORMAL_TOL = 1e-6


def check_targets(Ts, source: str | None = None) -> np.ndarray:
    """Targets as a C-contiguous float (N, 4, 4) array of rigid transforms.

    Raises:
        TargetError: Not (4, 4) or (N, 4, 4), NaN/inf, a last row other than
            [0 0 0 1], or a rotation block that is not orthonormal with det +1.

    """
    try:
        Ts = np.array(Ts, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise TargetError(f"target must be numbers: {err}", source=source) from err
    if Ts.ndim == 2:
        Ts = Ts[None]
    if Ts.ndim != 3 or Ts.shape[1:] != (4, 4):
        raise TargetError(
            f"a target is a (4, 4) matrix (or (N, 4, 4)), got shape {Ts.shape}", source=source
        )
    if not np.all(np.isfinite(Ts)):
        raise TargetError("target has NaN/inf", source=source)
    if len(Ts) == 0:  # no targets: nothing to check (nor to solve)
        return np.ascontiguousarray(Ts)
    if np.abs(Ts[:, :3, 3]).max() > MAX_TARGET_COORDINATE:
        raise TargetError(
            f"target position beyond {MAX_TARGET_COORDINATE:g} m from the base", source=source
        )
    if np.any(np.abs(Ts[:, 3] - [0.0, 0.0, 0.0, 1.0]) > 1e-12):
        raise TargetError("target's last row must be [0, 0, 0, 1]", source=source)
    R = Ts[:, :3, :3]
    off = np.abs(np.einsum("nji,njk->nik", R, R) - np.eye(3)).max(axis=(1, 2))
    bad = np.flatnonzero((off > ORTHONORMAL_TOL) | (np.linalg.det(R) < 0))
    if bad.size:
        raise TargetError(
            f"target {int(bad[0])}: rotation block is not a rotation (R^T R = I, det R = +1)",
            source=source,
        )
    return np.ascontiguousarray(Ts)


def as_one_target(T) -> np.ndarray | None:
    """T as a writeable C-order float64 (4, 4) array (T itself when it is one), or None.

    The cheap first step of the single-call paths: a None (not numbers, another
    shape) sends the call to the full checks of :func:`check_targets`.
    """
    if not (
        type(T) is np.ndarray and T.dtype == np.float64 and T.shape == (4, 4) and T.flags.carray
    ):  # carray: C-contiguous, aligned and writeable
        try:
            T = np.array(T, dtype=np.float64)
        except (TypeError, ValueError):
            return None
        if T.shape != (4, 4):
            return None
    return T


def check_solver_counts(source=None, **counts) -> None:
    """``restarts``, ``max_iterations`` and ``seed``: whole numbers inside their bounds.

    Raises:
        TargetError: Not a whole number, or outside [0, MAX_IK_RESTARTS],
            [1, MAX_IK_ITERATIONS], [0, MAX_SEED] (``where`` names the option).
    """
    bounds = {
        "restarts": (0, MAX_IK_RESTARTS),
        "max_iterations": (1, MAX_IK_ITERATIONS),
        "seed": (0, MAX_SEED),
    }
    for name, value in counts.items():
        low, high = bounds[name]
        whole = isinstance(value, int | np.integer) and not isinstance(value, bool)
        if not (whole and low <= value <= high):
            raise TargetError(
                f"must be a whole number in [{low}, {high}], got {str(value)[:40]}",
                source=source,
                where=name,
            )


def check_seeds(q0, N: int, lower: np.ndarray, upper: np.ndarray, source=None) -> np.ndarray:
    """Seeds (N, nq) from q0 (None: mid-limits; (nq,): the same for all; (N, nq)).

    Values outside the limits are moved onto them (the solver never leaves
    them). A continuous joint (infinite limits) seeds at 0.

    Raises:
        TargetError: Wrong shape or NaN/inf.

    """
    n = len(lower)
    if q0 is None:
        finite = np.isfinite(lower) & np.isfinite(upper)
        mid = np.where(
            finite, 0.5 * (np.where(finite, lower, 0.0) + np.where(finite, upper, 0.0)), 0.0
        )
        return np.ascontiguousarray(np.broadcast_to(mid, (N, n)))
    try:
        q0 = np.array(q0, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise TargetError(f"q0 must be numbers: {err}", source=source, where="q0") from err
    if q0.shape == (n,):
        q0 = np.broadcast_to(q0, (N, n))
    if q0.shape != (N, n):
        raise TargetError(
            f"q0 must be ({n},) or ({N}, {n}), got shape {q0.shape}", source=source, where="q0"
        )
    if not np.all(np.isfinite(q0)):
        raise TargetError("q0 has NaN/inf", source=source, where="q0")
    return np.ascontiguousarray(np.clip(q0, lower, upper))


def error_norms(e: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(position error [m], orientation error [rad]) norms of e (N, 6) on the mask's rows.

    NaN (a pose that could not be evaluated) becomes inf.
    """
    em = e * mask
    pe, oe = np.linalg.norm(em[:, :3], axis=1), np.linalg.norm(em[:, 3:], axis=1)
    return np.where(np.isnan(pe), np.inf, pe), np.where(np.isnan(oe), np.inf, oe)
