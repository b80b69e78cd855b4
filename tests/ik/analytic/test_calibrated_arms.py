"""Calibrated arms: catalog arms with every DH parameter moved by up to 1e-3 (no exact
spherical wrist, no exact parallel axes) get every solution from the nearby structure's
closed form, polished on the arm.

Reference: the union of a 256-start numerical search (``robot.ik_batch``), deduplicated
modulo 2 pi, and Pinocchio's FK (within 1e-10).
"""

from dataclasses import replace

import numpy as np
import pytest
from ik_reference import check_against_the_references

import robokin
from robokin.catalog import load_table
from robokin.ik.all_solutions import solver_of


def perturbed(name, rng, size=1e-3):
    table = load_table(name)
    moved = lambda v: float(v + rng.uniform(-size, size))  # noqa: E731
    rows = tuple(
        replace(r, alpha=moved(r.alpha), a=moved(r.a), d=moved(r.d), theta=moved(r.theta))
        for r in table.rows
    )
    return robokin.load(replace(table, rows=rows))


@pytest.mark.parametrize("name", ["puma560", "ur5", "anthropomorphic_6r"])
@pytest.mark.slow
def test_perturbed_catalog_arms_get_every_solution(name):
    rng = np.random.default_rng(sum(map(ord, name)))
    for k in range(2):
        robot = perturbed(name, rng)
        assert solver_of(robot).structure.startswith("near_")
        for q in robot.lower + rng.random((3, 6)) * (robot.upper - robot.lower):
            check_against_the_references(robot, q, rng, union=k == 0)


@pytest.mark.parametrize("name", ["puma560", "ur5", "anthropomorphic_6r"])
def test_calibrated_arms_keep_their_branch_labels(name):
    rng = np.random.default_rng(sum(map(ord, name)) + 1)
    robot = perturbed(name, rng)
    for q in robot.lower + rng.random((10, 6)) * (robot.upper - robot.lower):
        sols = robot.ik_all(robot.fk(q))
        assert None not in sols.labels and len(set(sols.labels)) == len(sols)
