"""Tasks and the task error: which rows of a pose error a task keeps, and the error itself.

The task error of a pose T (frame in the world) from a target T* is the
6-vector, world axes,

    e = [p - p*; log3(R R*^T)]        ([m], [rad])

(pose minus target: the sign every solver, the membership tests and the jog
use). The rows of the LOCAL_WORLD_ALIGNED frame Jacobian are its derivative
at e = 0 (exactly for the position rows; the angular rows to first order in
|e|), so a Newton step solves J dq = -e. A task keeps some rows:
:func:`task_rows` parses ``pose``, ``position``, ``planar``, ``planar_pose``
or a comma list of x,y,z,wx,wy,wz. This is the numpy engine's task error;
the compiled one is :func:`robokin.kinematics._numba_kernels.task_error_from_poses`.
"""

from __future__ import annotations

import numpy as np

from robokin.errors import TaskError
from robokin.spatial import log3

COORDINATES: tuple[str, ...] = ("x", "y", "z", "wx", "wy", "wz")
TASKS: dict[str, tuple[str, ...]] = {
    "position": ("x", "y", "z"),
    "pose": COORDINATES,
    "planar": ("x", "y"),
    "planar_pose": ("x", "y", "wz"),
}


def task_rows(task: str, where: str = "task") -> list[int]:
    """Row indices into [vx vy vz wx wy wz] for a task name or a comma list.

    ``where`` names the input in the error (the API's ``task`` argument; the
    commands pass ``--task``).

    Raises:
        TaskError: Unknown task or coordinate, or a repeated coordinate.

    """
    text = str(task).strip()
    names = TASKS.get(text)
    if names is None:
        names = tuple(p.strip() for p in text.split(",") if p.strip())
        bad = [p for p in names if p not in COORDINATES]
        if not names or bad:
            raise TaskError(
                f"unknown task {task!r}; valid: {', '.join(TASKS)} or a comma list of "
                f"{','.join(COORDINATES)}",
                where=where,
            )
        if len(set(names)) != len(names):
            raise TaskError(f"task {task!r} repeats a coordinate", where=where)
    return [COORDINATES.index(n) for n in names]


def task_mask(task: str) -> np.ndarray:
    """(6,) int64 0/1 mask over [x y z wx wy wz] for a task."""
    mask = np.zeros(6, dtype=np.int64)
    mask[task_rows(task)] = 1
    return mask


def task_error_from_poses(T_world_frame: np.ndarray, T_world_target: np.ndarray) -> np.ndarray:
    """Task errors (..., 6) [p - p*; log3(R R*^T)] [m, rad] of poses from targets (..., 4, 4)."""
    T = np.asarray(T_world_frame, dtype=float)
    Tt = np.asarray(T_world_target, dtype=float)
    e = np.empty(np.broadcast_shapes(T.shape, Tt.shape)[:-2] + (6,))
    e[..., :3] = T[..., :3, 3] - Tt[..., :3, 3]
    e[..., 3:] = log3(np.einsum("...ij,...kj->...ik", T[..., :3, :3], Tt[..., :3, :3]))
    return e


__all__ = ["COORDINATES", "TASKS", "task_error_from_poses", "task_mask", "task_rows"]
