"""Closed forms of the 6R classes by decomposition: a spherical wrist at the base and axes
1-2 meeting with axes 3-5 parallel (chain reversal), axes 1-3 parallel with axes 5, 6
meeting, on random tables of each class.

Reference: the union of a 256-start numerical search (``robot.ik_batch`` from
seeded random q0 inside the limits), deduplicated modulo 2 pi, and Pinocchio's FK.
"""

import numpy as np
import pytest
from ik_reference import _len, _rev, _sign90, check_against_the_references, serial_table

import robokin
from robokin.dh.table import DHTable  # noqa: TC001


def skew_alpha(rng):
    return float(rng.uniform(0.4, 1.3) * rng.choice([-1, 1]))


def table_of(rng, kind: str) -> DHTable:
    R = lambda alpha, a, d: _rev(rng, alpha, a, d)  # noqa: E731
    off = lambda: float(rng.uniform(-0.3, 0.3))  # noqa: E731
    flat = lambda: float(rng.choice([0.0, np.pi]))  # noqa: E731
    if kind == "wrist_at_base":  # a1 = a2 = d2 = 0: axes 1, 2, 3 through one point
        rows = [R(_sign90(rng), 0.0, off()), R(_sign90(rng), 0.0, 0.0)]
        rows += [R(skew_alpha(rng), _len(rng, 0.2, 0.5), off()) for _ in range(3)]
        rows.append(R(float(rng.uniform(-3, 3)), _len(rng, 0, 0.1), off()))
    elif kind == "base_parallel":  # alpha1 = alpha2 in {0, pi}; a5 = 0: axes 5, 6 meet
        rows = [
            R(flat(), _len(rng, 0.2, 0.6), off()),
            R(flat(), _len(rng, 0.2, 0.6), off()),
            R(skew_alpha(rng), _len(rng, 0, 0.1), off()),
            R(skew_alpha(rng), _len(rng, 0.05, 0.2), off()),
            R(skew_alpha(rng), 0.0, _len(rng, 0.05, 0.2)),
            R(float(rng.uniform(-3, 3)), _len(rng, 0, 0.1), off()),
        ]
    else:  # "meeting_then_parallel": a1 = 0; alpha3 = alpha4 in {0, pi}
        rows = [
            R(skew_alpha(rng), 0.0, off()),
            R(skew_alpha(rng), _len(rng, 0, 0.1), off()),
            R(flat(), _len(rng, 0.2, 0.6), off()),
            R(flat(), _len(rng, 0.2, 0.6), off()),
            R(skew_alpha(rng), _len(rng, 0.05, 0.2), off()),
            R(float(rng.uniform(-3, 3)), _len(rng, 0, 0.1), off()),
        ]
    return serial_table(rng, rows, f"random_{kind}")


@pytest.mark.parametrize(
    ("kind", "structure"),
    [
        ("wrist_at_base", "reversed_general_spherical_wrist"),
        ("meeting_then_parallel", "reversed_ur_parallel"),
        ("base_parallel", "base_parallel"),
    ],
)
@pytest.mark.slow
def test_decomposed_classes_get_every_solution(kind, structure):
    rng = np.random.default_rng(sum(map(ord, kind)))
    for k in range(4):
        robot = robokin.load(table_of(rng, kind))
        solver = robokin.ik.all_solutions.solver_of(robot)
        assert solver is not None and solver.structure == structure, kind
        for q in robot.lower + rng.random((2, 6)) * (robot.upper - robot.lower):
            check_against_the_references(robot, q, rng, union=k < 2)
