"""Closed-form inverse kinematics: every solution, for the arms whose geometry allows it.

>>> from robokin.catalog import load_table
>>> s = solver_for(load_table("puma560"))
>>> s.structure, s.task
('elbow_spherical_wrist', 'pose')

:func:`solver_for` recognises the structure from the table's geometry (joint
kinds and which axes are parallel or meet, computed from the DH parameters at
q = 0), never from its name; see :mod:`robokin.ik.analytic.detect`.
"""

from robokin.ik.analytic.base import AnalyticSolver, TargetError
from robokin.ik.analytic.detect import solver_for

__all__ = ["AnalyticSolver", "TargetError", "solver_for"]
