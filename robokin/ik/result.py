"""Result objects of the inverse-kinematics solvers (contract section 7)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _number(value) -> float | None:
    """A float for JSON, None where it is not finite (a loop that never closed)."""
    value = float(value)
    return value if np.isfinite(value) else None


@dataclass
class IKResult:
    """One solve: ``robot.ik(T)``.

    Attributes:
        success: q is inside the limits and the frame's pose is within the
            tolerances of the target on the task's coordinates.
        q: The solution, or the best q found when not solved (nq,), SI.
        position_error: Norm of the position rows of the task error [m]
            (0 when the task has no position row).
        orientation_error: Norm of the orientation rows of the task error
            (rows of log3(R R_target^T), world axes) [rad] (0 when none).
        iterations: Levenberg-Marquardt iterations used, restarts included.
        frame: The solved frame.
        task: The task, as given.

    """

    success: bool
    q: np.ndarray
    position_error: float
    orientation_error: float
    iterations: int
    frame: str
    task: str

    def to_dict(self) -> dict:
        """The contract's JSON object of ``robokin ik`` (a non-finite error becomes null)."""
        return {
            "frame": self.frame,
            "success": bool(self.success),
            "q": np.asarray(self.q, float).tolist(),
            "position_error": _number(self.position_error),
            "orientation_error": _number(self.orientation_error),
            "iterations": int(self.iterations),
        }


@dataclass
class IKBatchResult:
    """Many solves: ``robot.ik_batch(Ts)``; arrays with one entry per target.

    Attributes:
        success: (N,) bool.
        q: (N, nq) solutions (best q found where not solved), SI.
        position_error: (N,) [m].
        orientation_error: (N,) [rad].
        iterations: (N,) int.
        frame: The solved frame.
        task: The task, as given.

    """

    success: np.ndarray
    q: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    iterations: np.ndarray
    frame: str
    task: str

    def __len__(self) -> int:
        return len(self.success)

    def __getitem__(self, i: int) -> IKResult:
        """Target ``i`` as an :class:`IKResult`."""
        return IKResult(
            bool(self.success[i]),
            self.q[i].copy(),
            float(self.position_error[i]),
            float(self.orientation_error[i]),
            int(self.iterations[i]),
            self.frame,
            self.task,
        )

    @property
    def success_rate(self) -> float:
        """Fraction of targets solved."""
        return float(np.mean(self.success)) if len(self.success) else 1.0
