"""Cartesian jog: move the tool a step along or about a base or tool axis.

:func:`jog` is what the live viewer's jog buttons and keys call. The target is
the current tool pose moved by ``step`` (translation [m] along x/y/z, or
rotation [rad] about x/y/z through the tool origin), with the axes of
``base_link`` or of the tool. The joints come from the inverse kinematics
(:func:`robokin.ik.solve.ik`, seeded at the current joints, no restarts,
tolerance :data:`TOL`); ``solver=`` picks its engine (:data:`SOLVERS`).
The work per jog is bounded: at most :data:`MAX_SUBSTEPS` substeps (a longer
step is refused with a message), each one IK call of at most
:data:`MAX_ITERATIONS` iterations.
The jog stops (the joints stay where they were, and a message says why)
instead of jumping: at a joint limit, near a singularity (smallest singular
value of the task Jacobian below :data:`SINGULAR_TOL`), when a substep would
move a joint by more than :data:`MAX_JOINT_STEP`, or when the arm cannot make
that motion at all (a planar arm asked to move out of its plane).
"""

from __future__ import annotations

import warnings
import weakref

import numpy as np
import pinocchio as pin

from robokin.errors import RobokinError
from robokin.ik.solve import ik
from robokin.kinematics.opspace import ChoiceError
from robokin.kinematics.robot import JointLimitWarning
from robokin.kinematics.task import task_error_from_poses, task_rows
from robokin.registry import Registry

AXES = ("x", "y", "z", "rx", "ry", "rz")
FRAMES = ("base", "tool")
SINGULAR_TOL = 1e-3  # smallest singular value [m/rad or rad/rad] of the task Jacobian
MAX_JOINT_STEP = 0.1  # [rad] or [m]: largest joint motion of one substep
SUBSTEP_LENGTH = 0.002  # [m]: longest substep of a translation
SUBSTEP_ANGLE = 0.02  # [rad]: largest substep of a rotation
TOL = 1e-9  # [m] and [rad]: pose error the jog must reach
LIMIT_GAP = 1e-12  # [rad or m]: a joint this close to a limit is on it
MAX_SUBSTEPS = 100  # substeps of one jog: steps up to 0.2 m or 2 rad
MAX_ITERATIONS = 50  # IK iterations per substep


def jog_target(T: np.ndarray, axis: str, step: float, frame: str = "base") -> np.ndarray:
    """The tool pose (4, 4) after one jog from pose T.

    Args:
        T: Current tool pose in base_link.
        axis: ``x``, ``y``, ``z`` (translate by ``step`` [m]) or ``rx``, ``ry``,
            ``rz`` (rotate by ``step`` [rad] about that axis through the tool origin).
        step: Signed step [m] or [rad].
        frame: ``base`` (base_link's axes) or ``tool`` (the tool's own axes).
    """
    e = np.zeros(3)
    e["xyz".index(axis[-1])] = 1.0
    out = np.array(T, dtype=float)
    R = out[:3, :3]
    if len(axis) == 1:
        out[:3, 3] += step * (e if frame == "base" else R @ e)
    else:
        dR = pin.exp3(e * step)
        out[:3, :3] = dR @ R if frame == "base" else R @ dR
    return out


def _rows(task: str) -> list[int]:
    return task_rows("position" if task == "position" else "pose")


def _residual(robot, q, target, frame, task) -> float:
    """Norm of the task rows of the task error of fk(q) from target [m and rad]."""
    return float(np.linalg.norm(task_error_from_poses(robot.fk(q, frame), target)[_rows(task)]))


def _solve(robot, q, target, frame, task, engine):
    """The IK seeded at q (no restarts): (q, task-error norm)."""
    result = ik(
        robot,
        target,
        frame,
        q0=q,
        task="position" if task == "position" else "pose",
        engine=engine,
        restarts=0,
        max_iterations=MAX_ITERATIONS,
        tol_position=TOL / 10,
        tol_orientation=TOL / 10,
    )
    q_new = np.asarray(result.q, dtype=float)
    return q_new, _residual(robot, q_new, target, frame, task)


def solve_ik(robot, q, target, frame=None, task="pose"):
    """The IK's default engine (compiled when numba is installed): (q, error norm)."""
    return _solve(robot, q, target, frame, task, "auto")


def solve_dls(robot, q, target, frame=None, task="pose"):
    """The IK's numpy engine (damped least squares, no compilation): (q, error norm)."""
    return _solve(robot, q, target, frame, task, "numpy")


#: How a jog finds the joints: ``solve(robot, q, target, frame, task) -> (q, error norm)``
#: (``auto``: ``ik``).
JOG_SOLVERS: Registry = Registry("jog solver", auto=lambda: "ik")
JOG_SOLVERS.register("ik", solve_ik)
JOG_SOLVERS.register("dls", solve_dls)
SOLVERS: tuple[str, ...] = JOG_SOLVERS.registered()


_GENERIC_RANK: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def generic_rank(robot, frame=None, task="pose") -> int:
    """Rank of the task rows of the tool Jacobian at seeded random configurations.

    A planar arm's Jacobian has rows that vanish everywhere (z, wx, wy): they
    are not a singularity, so :func:`smallest_singular_value` skips them.
    """
    ranks = _GENERIC_RANK.setdefault(robot, {})
    key = (frame, task)
    if key not in ranks:
        lower = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
        upper = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
        rng = np.random.default_rng(0)
        found = 0
        for _ in range(4):
            q = rng.uniform(lower, upper)
            try:
                J = robot.jacobian(q, frame=frame, reference="local_world_aligned")[_rows(task)]
            except RobokinError:  # a closed chain that cannot close there
                continue
            found = max(found, int(np.linalg.matrix_rank(J, tol=1e-8)))
        ranks[key] = found or min(len(_rows(task)), robot.nq)
    return ranks[key]


def smallest_singular_value(robot, q, frame=None, task="pose") -> float:
    """Smallest singular value of the task Jacobian at q, among its generic rank's [m or rad]."""
    J = robot.jacobian(q, frame=frame, reference="local_world_aligned")[_rows(task)]
    S = np.linalg.svd(J, compute_uv=False)
    return float(S[generic_rank(robot, frame, task) - 1])


def jog(robot, q, axis: str, step: float, frame: str = "base", tool=None, task=None, solver="auto"):
    """One Cartesian jog of the tool, or a message saying why it stopped.

    The tool follows the straight path (or the rotation) in substeps of at
    most :data:`SUBSTEP_LENGTH` / :data:`SUBSTEP_ANGLE`, each solved from the
    last, and every substep is checked; the jog is all or nothing.

    Args:
        robot: A :class:`robokin.kinematics.robot.RobotModel`.
        q: Current joints (nq,), SI.
        axis: ``x``, ``y``, ``z`` (translation [m]) or ``rx``, ``ry``, ``rz`` (rotation [rad]).
        step: Signed step [m] or [rad].
        frame: ``base`` or ``tool``: whose axes the step is along.
        tool: The moving frame (default: the robot's default frame, tool0).
        task: ``pose`` or ``position``. Default: ``pose`` (the orientation is
            held); for a translation of an arm with fewer than 6 joints that
            cannot hold its orientation (a planar 2R), ``position`` (the
            orientation follows).
        solver: ``auto`` (``ik``), ``ik`` (the IK's default engine) or
            ``dls`` (its numpy engine); see :data:`SOLVERS`.

    Returns:
        (q_new, message): message is None when the tool moved; otherwise
        q_new is q unchanged and message says what stopped it.

    Raises:
        ChoiceError: Unknown axis or frame.
        JointError: q is not a valid joint vector.
    """
    source = robot.source
    if axis not in AXES:
        raise ChoiceError(f"unknown jog axis {axis!r}; valid: {', '.join(AXES)}", source=source)
    if frame not in FRAMES:
        raise ChoiceError(f"unknown jog frame {frame!r}; valid: {', '.join(FRAMES)}", source=source)
    solve = JOG_SOLVERS.get(solver, source=source)
    q = robot.check_q(q)
    step = float(step)
    what = f"{'+' if step >= 0 else '-'}{axis} ({frame})"
    few = robot.nq < 6 and len(axis) == 1  # too few joints to hold the orientation, maybe
    tasks = [task] if task else (["pose", "position"] if few else ["pose"])
    size = SUBSTEP_LENGTH if len(axis) == 1 else SUBSTEP_ANGLE
    if not np.isfinite(step):
        raise ChoiceError(f"jog step must be finite, got {step!r}", source=source)
    n = max(1, int(np.ceil(abs(step) / size)))
    if n > MAX_SUBSTEPS:
        unit = "m" if len(axis) == 1 else "rad"
        return q, (
            f"jog {what} refused: step {abs(step):.3g} {unit} is longer than "
            f"{MAX_SUBSTEPS * size:g} {unit}"
        )
    message = None
    with warnings.catch_warnings():  # trial joints may pass a limit: checked below
        warnings.simplefilter("ignore", JointLimitWarning)
        try:
            T0 = robot.fk(q, frame=tool)
            for task in tasks:
                q_new, message = _follow(robot, q, T0, axis, step, frame, tool, task, n, solve)
                if message is None or not message.startswith("cannot"):
                    break
        except RobokinError as err:  # a loop that cannot close, a singular assembly...
            return q, f"jog {what} stopped: {err}"
    if message is not None:
        return q, f"jog {what} stopped{' ' if message.startswith('at') else ': '}{message}"
    return q_new, None


def _follow(robot, q, T0, axis, step, frame, tool, task, n, solve):
    """The jog in n substeps: (q at the end, None) or (q, why it stopped)."""
    lower, upper = robot.lower, robot.upper
    for k in range(1, n + 1):
        target = jog_target(T0, axis, step * k / n, frame)
        q_new, residual = solve(robot, q, target, tool, task)
        if residual > TOL:
            at = np.flatnonzero(
                ((q_new <= lower + LIMIT_GAP) & (q > lower + LIMIT_GAP))
                | ((q_new >= upper - LIMIT_GAP) & (q < upper - LIMIT_GAP))
            )
            if at.size:  # the IK keeps to the limits: it stopped on one
                parts = [
                    f"{robot.joint_names[i]} = {q_new[i]:.4g} reaches [{lower[i]:.4g}, "
                    f"{upper[i]:.4g}]"
                    for i in at
                ]
                return q, f"at a joint limit: {'; '.join(parts)}"
            sigma = smallest_singular_value(robot, q, frame=tool, task=task)
            if sigma < SINGULAR_TOL:
                return q, _singular(sigma)
            if _unreachable_direction(robot, q, target, tool, task):
                return q, "cannot make that motion: no joint motion moves the tool that way"
            return q, (
                f"cannot make that motion here (pose error {residual:.2e} left: too few "
                "joints for it, or the edge of the workspace)"
            )
        outside = np.flatnonzero((q_new < lower) | (q_new > upper))
        if outside.size:
            parts = [
                f"{robot.joint_names[i]} = {q_new[i]:.4g} outside [{lower[i]:.4g}, {upper[i]:.4g}]"
                for i in outside
            ]
            return q, f"at a joint limit: {'; '.join(parts)}"
        sigma = smallest_singular_value(robot, q_new, frame=tool, task=task)
        if sigma < SINGULAR_TOL:
            return q, _singular(sigma)
        jump = np.abs(q_new - q)
        wrapped = np.abs((q_new - q + np.pi) % (2 * np.pi) - np.pi)
        crossed = np.flatnonzero((jump > MAX_JOINT_STEP) & (wrapped <= MAX_JOINT_STEP))
        if crossed.size:  # the IK wrapped a joint whose limits span 2 pi: it passed a limit
            parts = [
                f"{robot.joint_names[i]} = {q[i]:.4g} would pass [{lower[i]:.4g}, {upper[i]:.4g}]"
                for i in crossed
            ]
            return q, f"at a joint limit: {'; '.join(parts)}"
        if jump.max() > MAX_JOINT_STEP:
            i = int(np.argmax(jump))
            return q, (
                f"{robot.joint_names[i]} would jump by {jump[i]:.3g} in a substep of "
                f"{abs(step) / n:.3g} (> {MAX_JOINT_STEP:g}: near a singularity)"
            )
        q = q_new
    return q, None


def _unreachable_direction(robot, q, target, tool, task) -> bool:
    """Whether the motion towards target is (nearly) outside the span of the Jacobian at q."""
    rows = _rows(task)
    dx = -task_error_from_poses(robot.fk(q, frame=tool), target)[rows]
    J = robot.jacobian(q, frame=tool, reference="local_world_aligned")[rows]
    dq = np.linalg.lstsq(J, dx, rcond=1e-12)[0]
    return bool(np.linalg.norm(dx - J @ dq) > 0.5 * np.linalg.norm(dx))


def _singular(sigma: float) -> str:
    return f"at a singularity (smallest singular value {sigma:.2e} < {SINGULAR_TOL:g})"
