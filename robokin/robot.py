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

    def ik_all(self, T, frame: str | None = None, task: str = "pose"):
        """Every closed-form solution inside the limits: :func:`robokin.ik.ik_all`."""
        from robokin.ik.all_solutions import ik_all

        return ik_all(self, T, frame, task)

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
