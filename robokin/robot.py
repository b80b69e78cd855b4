"""The :class:`Robot` facade: the kinematic model with the algorithms bound as methods.

Layers: :class:`~robokin.kinematics.robot.RobotModel` (FK, Jacobians, batch
FK over Pinocchio) is at the bottom; the algorithms built on it are free
functions of their packages (:func:`robokin.ik.solve.ik`,
:func:`robokin.ik.all_solutions.ik_all`,
:func:`robokin.analysis.workspace.workspace`,
:func:`robokin.viewer.notebook.show`). :class:`Robot` binds them, so
``robokin.load("puma560").ik(T)`` is ``robokin.ik.ik(robot, T)``. Nothing
below this module imports it.
"""

from __future__ import annotations

from robokin.kinematics.robot import RobotModel


class Robot(RobotModel):
    """A robot: :class:`~robokin.kinematics.robot.RobotModel` plus IK, workspace and viewer.

    Build one with :func:`robokin.load` (or :meth:`Robot.load`); the
    arguments are those of :class:`~robokin.kinematics.robot.RobotModel`.
    """

    def ik(self, T, frame: str | None = None, q0=None, task: str = "pose", **options):
        """Numerical IK of ``frame`` for one target T (4, 4): :func:`robokin.ik.ik`."""
        from robokin.ik.solve import ik

        return ik(self, T, frame, q0, task, **options)

    def ik_batch(self, Ts, frame: str | None = None, q0=None, task: str = "pose", **options):
        """Numerical IK for targets Ts (N, 4, 4): :func:`robokin.ik.ik_batch`."""
        from robokin.ik.solve import ik_batch

        return ik_batch(self, Ts, frame, q0, task, **options)

    def ik_all(
        self,
        T,
        frame: str | None = None,
        task: str = "pose",
        *,
        q0=None,
        copies: bool = False,
        free: dict | None = None,
    ):
        """Every closed-form solution inside the limits: :func:`robokin.ik.ik_all`.

        One q per configuration (``copies=True``: every 2 pi copy inside the
        limits), with ``.labels``; sorted by distance to ``q0`` when given;
        ``free={j: value}`` holds joint j (a 7-axis arm's free joint).
        """
        if q0 is None and free is None and not copies and task == "pose":
            try:  # the per-robot compiled entry (kept once built)
                one = self._ik_all_one
            except AttributeError:
                from robokin.ik.all_solutions import single_call

                one = single_call(self)  # None: numba's cache is cold (asked again)
                if one is not None:
                    self._ik_all_one = one
            if one and (frame is None or frame == self.default_frame):
                found = one(T)
                if found is not None:
                    return found
        from robokin.ik.all_solutions import ik_all

        return ik_all(self, T, frame, task, q0=q0, copies=copies, free=free)

    def __getstate__(self) -> dict:
        state = super().__getstate__()
        state.pop("_ik_all_one", None)  # a closure over the compiled kernel: rebuilt on use
        return state

    def workspace(self, **options):
        """The reachable workspace (options as there): :func:`robokin.analysis.workspace`."""
        from robokin.analysis.workspace import workspace

        return workspace(self, **options)

    def show(self, q=None, **kwargs):
        """Show the arm inline in a Jupyter notebook: the viewer page with its teach panel.

        Args:
            q: Joint values (nq,), SI (default: zero clipped into the limits).
            **kwargs: For :func:`robokin.viewer.notebook.show` (``height`` [px],
                ``frames``, ``labels``, ...).

        Returns:
            A :class:`robokin.viewer.notebook.NotebookView` (Jupyter shows it).

        """
        from robokin.viewer.notebook import show

        return show(self, q=q, **kwargs)


__all__ = ["Robot"]
