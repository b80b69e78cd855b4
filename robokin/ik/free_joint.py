"""``ik_all(T, free={j: value})``: the solver of an arm with one joint held, kept per robot.

Holding joint j of an n-joint arm at v leaves an (n - 1)-joint arm
(:meth:`AxisLines.with_joint_fixed <robokin.ik.analytic.chain.AxisLines.with_joint_fixed>`),
solved by its closed form (a 7-axis arm such as the Panda becomes a 6-axis
one: IKFast's free joint). A sweep over v asks for many such arms, so:

- j the first joint: T = e_j(v) e_2 ... e_n M, so the arm held at v is the
  arm held at 0 moved by e_j(v); its solutions for T are those of the arm
  held at 0 for e_j(v)^-1 T;
- j the last joint: T = e_1 ... e_(n-1) e_j(v) M, the arm held at 0 with the
  tool moved; its solutions for T are those for T M^-1 e_j(v)^-1 M.

For these two the solver (detection, fits, self-checks) is built once per
robot and joint, and v only moves the target. A middle joint changes the
arm's shape with v (the axes after it turn about it): its solver is built
per value (the last few kept), but on the structure found for the first
value (:func:`robokin.ik.analytic.detect.solver_like`: the detection's failed
attempts skipped; a full detection where that structure does not fit).
Every solution is checked on the robot itself by ``ik_all``.
"""

from __future__ import annotations

import weakref

import numpy as np

from robokin.errors import JointError, NotSupported

#: middle joints: this many (j, value) solvers kept per robot
KEEP_VALUES = 8

#: per robot: {"lines": AxisLines or None, j: first/last-joint solver or structure, (j, v): solver}
_HELD: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def held_solver(robot, free) -> tuple:
    """(solver, (j, value), (L, R)): the held arm's solver solves L T R for target T.

    solver is None when the arm with joint j held has no closed form (or the
    robot is a closed chain); L and R are (4, 4) rigid motions.

    Raises:
        NotSupported: Not exactly one held joint.
        JointError: Its index is not a joint, or its value not finite.
    """
    if not isinstance(free, dict) or len(free) != 1:
        raise NotSupported("free takes one {joint_index: value}", source=robot.source)
    ((j, value),) = free.items()
    if not isinstance(j, (int, np.integer)) or not 0 <= j < robot.nq:
        raise JointError(f"free joint index {j!r} is not in 0..{robot.nq - 1}", source=robot.source)
    j, value = int(j), float(value)
    if not np.isfinite(value):
        raise JointError(f"free joint value {value!r} is not finite", source=robot.source)
    kept = _kept(robot)
    lines = kept["lines"]
    eye = np.eye(4)
    if lines is None:
        return None, None, (eye, eye)
    from robokin.ik.analytic.detect import solver_for_lines, solver_like

    if j in (0, lines.n - 1):
        if j not in kept:
            kept[j] = solver_for_lines(robot.name, lines.with_joint_fixed(j, 0.0))
        E = lines.motion(j, value)
        if j == 0:
            move = (np.linalg.inv(E), eye)
        else:
            move = (eye, np.linalg.inv(lines.M) @ np.linalg.inv(E) @ lines.M)
        return kept[j], (j, value), move
    key = (j, value)
    if key not in kept:
        held = lines.with_joint_fixed(j, value)
        first = kept.get(j)
        solver = (
            solver_for_lines(robot.name, held)
            if first is None
            else solver_like(robot.name, held, first)
        )
        kept.setdefault(j, None if solver is None else solver.structure)
        values = [k for k in kept if isinstance(k, tuple)]
        for old in values[: max(0, len(values) - KEEP_VALUES + 1)]:
            del kept[old]
        kept[key] = solver
    return kept[key], (j, value), (eye, eye)


def _kept(robot) -> dict:
    """The robot's held-joint solvers (its axis lines under "lines"), kept while it lives."""
    try:
        return _HELD[robot]
    except (KeyError, TypeError):
        pass
    from robokin.ik.analytic.detect import lines_of_robot

    kept = {"lines": None if robot.is_closed_chain else lines_of_robot(robot)}
    try:
        _HELD[robot] = kept
    except TypeError:  # not weak-referenceable: built per call
        pass
    return kept
