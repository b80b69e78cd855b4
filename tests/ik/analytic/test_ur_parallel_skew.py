"""Axes 2-4 parallel with axes 5, 6 skew (and the class reversed: axes 3-5 parallel with
axes 1, 2 skew), on random tables of the class: every solution from the degree-4
trigonometric polynomial in q6.

Reference: the union of a 256-start numerical search (``robot.ik_batch`` from seeded
random q0 inside the limits), deduplicated modulo 2 pi, and Pinocchio's FK (1e-10).
"""

import numpy as np
import pytest
from ik_reference import _len, _rev, check_against_the_references, serial_table

import robokin
from robokin.ik.all_solutions import solver_of


def skew_alpha(rng):
    return float(rng.uniform(0.4, 1.3) * rng.choice([-1, 1]))


def skew_table(rng, reverse: bool = False):
    """Rows 2, 3 flat (axes 2-4 parallel), a5 != 0 and a skew alpha5 (axes 5, 6 skew)."""
    R = lambda alpha, a, d: _rev(rng, alpha, a, d)  # noqa: E731
    off = lambda: float(rng.uniform(-0.3, 0.3))  # noqa: E731
    flat = lambda: float(rng.choice([0.0, np.pi]))  # noqa: E731
    rows = [
        R(skew_alpha(rng), _len(rng, 0, 0.1), off()),
        R(flat(), _len(rng, 0.2, 0.6), off()),
        R(flat(), _len(rng, 0.2, 0.6), off()),
        R(skew_alpha(rng), _len(rng, 0, 0.1), _len(rng, 0.05, 0.2)),
        R(skew_alpha(rng), _len(rng, 0.05, 0.2), _len(rng, 0.05, 0.2)),
        R(float(rng.uniform(-3, 3)), _len(rng, 0, 0.1), off()),
    ]
    if reverse:  # axes 1, 2 skew, axes 3, 4, 5 parallel
        rows = [
            R(skew_alpha(rng), _len(rng, 0.05, 0.2), off()),
            R(skew_alpha(rng), _len(rng, 0, 0.1), off()),
            R(flat(), _len(rng, 0.2, 0.6), off()),
            R(flat(), _len(rng, 0.2, 0.6), off()),
            R(skew_alpha(rng), _len(rng, 0, 0.1), off()),
            R(float(rng.uniform(-3, 3)), _len(rng, 0, 0.1), off()),
        ]
    return serial_table(rng, rows, "random_ur_skew")


@pytest.mark.parametrize(
    ("reverse", "structure"),
    [(False, "ur_parallel_skew"), (True, "reversed_ur_parallel_skew")],
)
def test_parallel_axes_with_a_skew_wrist_get_every_solution(reverse, structure):
    rng = np.random.default_rng(2024 + reverse)
    for k in range(4):
        robot = robokin.load(skew_table(rng, reverse))
        solver = solver_of(robot)
        assert solver is not None and solver.structure == structure
        for q in robot.lower + rng.random((2, 6)) * (robot.upper - robot.lower):
            check_against_the_references(robot, q, rng, union=k < 2)
