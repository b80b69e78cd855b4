"""Closed-form inverse kinematics: every solution, for the arms whose geometry allows it.

>>> from robokin.catalog import load_table
>>> s = solver_for(load_table("puma560"))
>>> s.structure, s.task
('elbow_spherical_wrist', 'pose')

:func:`solver_for` recognises the structure from the geometry of a table or
of a robot's kinematic model (joint kinds and which axes are parallel or meet,
at q = 0: :class:`~robokin.ik.analytic.chain.AxisLines`), never from its name;
so a URDF gets the closed form of its arm; see :mod:`robokin.ik.analytic.detect`.
"""

from robokin.ik.analytic.base import AnalyticSolver, TargetError
from robokin.ik.analytic.detect import solver_for

__all__ = ["AnalyticSolver", "TargetError", "solver_for"]
