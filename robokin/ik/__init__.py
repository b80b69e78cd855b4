"""Inverse kinematics: numerical (every robot) and closed form (where the geometry allows).

>>> import robokin
>>> robot = robokin.load("panda")                      # doctest: +SKIP
>>> r = robot.ik(robot.fk([0.1] * 7))                  # doctest: +SKIP
>>> r.success, r.q, r.position_error, r.orientation_error, r.iterations  # doctest: +SKIP

- :func:`ik_batch` / :func:`ik`: Levenberg-Marquardt on the SE(3) task error
  with joint limits, random restarts, masked tasks and an optional null-space
  goal (:mod:`robokin.ik.solve`, :mod:`robokin.ik.lm`, :mod:`robokin.ik._lm_numba`).
- :func:`ik_all`: every solution inside the limits from the closed-form
  solvers of :mod:`robokin.ik.analytic` (:mod:`robokin.ik.all_solutions`).
"""

from robokin.ik.all_solutions import ik_all
from robokin.ik.demo import demo_section
from robokin.ik.lm import Options
from robokin.ik.result import IKBatchResult, IKResult
from robokin.ik.solve import ENGINES, ik, ik_batch
from robokin.ik.target import TargetError

__all__ = [
    "ENGINES",
    "IKBatchResult",
    "IKResult",
    "Options",
    "TargetError",
    "demo_section",
    "ik",
    "ik_all",
    "ik_batch",
]
