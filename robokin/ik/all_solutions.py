"""``ik_all``: every solution inside the limits, from a closed-form solver.

The solver comes from :func:`robokin.ik.analytic.solver_for` (detected from the
DH table, not from the name). It solves its arm's natural task ``s.task``
(``pose``, ``position``, ``planar``, ``planar_pose`` or an orientation-only
list). For a requested task:

- every coordinate of ``s.task`` is requested (the same task or a larger
  one): solve on ``s.task`` and keep the solutions whose pose matches the
  target on the requested task's coordinates within MATCH_TOL;
- the request leaves a coordinate of ``s.task`` free (e.g. ``position`` on a
  6R arm whose closed form is for ``pose``): the solutions form a continuum,
  and :class:`robokin.NotSupported` is raised (use :func:`robokin.ik.ik`).
"""

from __future__ import annotations

import warnings

import numpy as np

from robokin.errors import NotSupported
from robokin.ik.target import check_targets, error_norms
from robokin.kinematics.task import task_error_from_poses, task_mask, task_rows

#: Largest position [m] / orientation [rad] error of a kept closed-form solution.
MATCH_TOL = 1e-9


def solver_of(robot):
    """The closed-form solver of ``robot`` (None: no closed form)."""
    if robot.table is None or robot.is_closed_chain:
        return None
    try:
        from robokin.ik.analytic import solver_for
    except ModuleNotFoundError as err:  # the closed-form package is not installed
        if err.name != "robokin.ik.analytic":
            raise
        return None
    return solver_for(robot.table)


def ik_all(robot, T, frame: str | None = None, task: str = "pose") -> list[np.ndarray]:
    """Every solution q (nq,) inside the limits that puts ``frame`` at T on ``task``.

    Args:
        robot: A :class:`robokin.kinematics.Robot`.
        T: Target (4, 4) pose of ``frame`` in base_link [m].
        frame: None or the robot's default frame (tool0).
        task: As for :func:`robokin.ik.ik`.

    Returns:
        The solutions (possibly none: unreachable); a continuum (an aligned
        wrist) gives one representative per branch.

    Raises:
        NotSupported: No closed form for this robot, another frame, or a task
            that leaves a continuum of solutions.
        TargetError: Malformed T.
        TaskError: Unknown task.

    """
    mask = task_mask(task)
    Ts = check_targets(T, source=robot.source)
    if np.ndim(T) != 2:
        raise NotSupported("ik_all takes one (4, 4) target", source=robot.source)
    if frame is not None and frame != robot.default_frame:
        robot.frame_id(frame)
        raise NotSupported(
            f"closed-form IK is for the default frame {robot.default_frame!r}, not {frame!r}",
            source=robot.source,
        )
    solver = solver_of(robot)
    if solver is None:
        raise NotSupported(
            "no closed-form inverse kinematics for this arm's geometry; use robot.ik",
            source=robot.source,
        )
    free = set(task_rows(solver.task)) - set(task_rows(task))
    if free:
        raise NotSupported(
            f"task {task!r} leaves coordinates of the closed form's task {solver.task!r} free "
            "(a continuum of solutions); use robot.ik",
            source=robot.source,
        )
    solutions = [np.asarray(q, dtype=float) for q in solver.solve(Ts[0])]
    if not solutions:
        return []
    Q = np.array(solutions)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        poses = robot.fk_batch(Q, robot.default_frame, engine="numpy")
    pe, oe = error_norms(task_error_from_poses(poses, np.broadcast_to(Ts[0], poses.shape)), mask)
    inside = np.all((Q >= robot.lower - 1e-12) & (Q <= robot.upper + 1e-12), axis=1)
    keep = (pe <= MATCH_TOL) & (oe <= MATCH_TOL) & inside
    return [Q[k].copy() for k in np.flatnonzero(keep)]
