"""Cartesian jog: move the tool a step along or about a base or tool axis.

:func:`jog` is what the live viewer's jog buttons and keys call. The target is
the current tool pose moved by ``step`` (translation [m] along x/y/z, or
rotation [rad] about x/y/z through the tool origin), with the axes of
``base_link`` or of the tool. The joints come from the robot's inverse
kinematics (``robot.ik``) when it has one, else from a damped least-squares
step on ``robot.jacobian``; either way Newton polishes the result to 1e-9.
The jog stops (the joints stay where they were, and a message says why)
instead of jumping: at a joint limit, near a singularity (smallest singular
value of the task Jacobian below :data:`SINGULAR_TOL`), when the step would
move a joint by more than :data:`MAX_JOINT_STEP`, or when the arm cannot make
that motion at all (a planar arm asked to move out of its plane).
"""

from __future__ import annotations

import warnings
import weakref

import numpy as np
import pinocchio as pin

from robokin.errors import RobokinError
from robokin.kinematics.opspace import ChoiceError
from robokin.kinematics.robot import JointLimitWarning

AXES = ("x", "y", "z", "rx", "ry", "rz")
FRAMES = ("base", "tool")
SINGULAR_TOL = 1e-3  # smallest singular value [m/rad or rad/rad] of the task Jacobian
MAX_JOINT_STEP = 0.35  # [rad] or [m]: largest joint motion one jog may make
TOL = 1e-9  # [m] and [rad]: pose error the jog must reach
DAMPING = 1e-2  # damping of the first least-squares step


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


def _rows(task: str) -> np.ndarray:
    return np.arange(3) if task == "position" else np.arange(6)


def pose_error(T: np.ndarray, target: np.ndarray) -> np.ndarray:
    """[p_target - p; log3(R_target R^T)] (6,), base_link axes [m, rad]."""
    return np.concatenate([target[:3, 3] - T[:3, 3], pin.log3(target[:3, :3] @ T[:3, :3].T)])


def newton(robot, q, target, frame=None, task="pose", damping=0.0, max_iter=30):
    """Gauss-Newton (optionally damped) on the task rows of the pose error.

    Returns:
        (q, error norm on the task rows).
    """
    rows = _rows(task)
    q = np.array(q, dtype=float)
    err = pose_error(robot.fk(q, frame=frame), target)[rows]
    for _ in range(max_iter):
        if np.linalg.norm(err) <= 1e-13:
            break
        J = robot.jacobian(q, frame=frame, reference="local_world_aligned")[rows]
        if damping > 0:
            dq = J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(len(rows)), err)
            damping = 0.0  # only the first step is damped
        else:
            dq = np.linalg.lstsq(J, err, rcond=1e-12)[0]
        trial = q + dq
        e_trial = pose_error(robot.fk(trial, frame=frame), target)[rows]
        if np.linalg.norm(e_trial) >= np.linalg.norm(err):
            break
        q, err = trial, e_trial
    return q, float(np.linalg.norm(err))


def _solve(robot, q, target, frame, task):
    """Joints for the target: ``robot.ik`` if the robot has it, else damped least squares."""
    if hasattr(robot, "ik"):
        result = robot.ik(target, frame=frame, q0=q, task=task)
        q_new = np.asarray(result.q, dtype=float)
        return newton(robot, q_new, target, frame=frame, task=task)
    return newton(robot, q, target, frame=frame, task=task, damping=DAMPING)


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


def jog(robot, q, axis: str, step: float, frame: str = "base", tool=None, task=None):
    """One Cartesian jog of the tool, or a message saying why it stopped.

    Args:
        robot: A :class:`robokin.kinematics.Robot`.
        q: Current joints (nq,), SI.
        axis: ``x``, ``y``, ``z`` (translation [m]) or ``rx``, ``ry``, ``rz`` (rotation [rad]).
        step: Signed step [m] or [rad].
        frame: ``base`` or ``tool``: whose axes the step is along.
        tool: The moving frame (default: the robot's default frame, tool0).
        task: ``pose`` or ``position``. Default: ``pose`` (the orientation is
            held), and for a translation the arm cannot make with its
            orientation held (a planar 2R), ``position`` (the orientation follows).

    Returns:
        (q_new, message): message is None when the tool moved; otherwise
        q_new is q unchanged and message says what stopped it.

    Raises:
        ChoiceError: Unknown axis or frame.
        JointError: q is not a valid joint vector.
    """
    source = getattr(robot, "source", None)
    if axis not in AXES:
        raise ChoiceError(f"unknown jog axis {axis!r}; valid: {', '.join(AXES)}", source=source)
    if frame not in FRAMES:
        raise ChoiceError(f"unknown jog frame {frame!r}; valid: {', '.join(FRAMES)}", source=source)
    q = robot.check_q(q)
    tasks = [task] if task else (["pose", "position"] if len(axis) == 1 else ["pose"])
    what = f"{'+' if step >= 0 else '-'}{axis} ({frame})"
    try:
        with warnings.catch_warnings():  # trial joints may pass a limit: checked below
            warnings.simplefilter("ignore", JointLimitWarning)
            target = jog_target(robot.fk(q, frame=tool), axis, float(step), frame)
            for task in tasks:
                q_new, residual = _solve(robot, q, target, tool, task)
                if residual <= TOL:
                    break
        if residual > TOL:
            sigma = smallest_singular_value(robot, q, frame=tool, task=task)
            if sigma < SINGULAR_TOL:
                return q, _singular(what, sigma)
            return q, (
                f"jog {what} stopped: the arm cannot make that motion here "
                f"(pose error {residual:.2e} left)"
            )
        sigma = smallest_singular_value(robot, q_new, frame=tool, task=task)
    except RobokinError as err:  # a loop that cannot close, a singular assembly...
        return q, f"jog {what} stopped: {err}"
    lower, upper = robot.lower, robot.upper
    outside = [
        f"{robot.joint_names[k]} = {q_new[k]:.4g} outside [{lower[k]:.4g}, {upper[k]:.4g}]"
        for k in np.flatnonzero((q_new < lower) | (q_new > upper))
    ]
    if outside:
        return q, f"jog {what} stopped at a joint limit: {'; '.join(outside)}"
    if sigma < SINGULAR_TOL:
        return q, _singular(what, sigma)
    jump = float(np.max(np.abs(q_new - q)))
    if jump > MAX_JOINT_STEP:
        k = int(np.argmax(np.abs(q_new - q)))
        return q, (
            f"jog {what} stopped: {robot.joint_names[k]} would jump by {jump:.3g} "
            f"(> {MAX_JOINT_STEP:g}; near a singularity? take a smaller step)"
        )
    return q_new, None


def _singular(what: str, sigma: float) -> str:
    return (
        f"jog {what} stopped at a singularity (smallest singular value {sigma:.2e} "
        f"< {SINGULAR_TOL:g})"
    )
