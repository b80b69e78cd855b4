"""The frozen kinematic model: axis lines at q = 0 against Pinocchio's Jacobian and FK."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import robokin
from robokin.extract.example_robots import urdf_path

SOURCES = ["puma560", "stanford", "panda", "tiago_description/robots/tiago.urdf"]


def load(source):
    return robokin.load(urdf_path(source) if source.endswith(".urdf") else source)


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.slow
def test_axis_lines_give_the_jacobian_at_zero(source):
    robot = load(source)
    m = robot.kinematic_model
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # q = 0 may lie outside a joint's limits
        J = robot.jacobian(np.zeros(robot.nq))
        T0 = robot.fk(np.zeros(robot.nq))
    assert list(m.joint_names) == robot.joint_names
    for k, col in enumerate(m.columns):
        d = m.axis_directions[k]
        assert np.linalg.norm(d) == pytest.approx(1.0)
        if m.kinds[k] == "prismatic":
            np.testing.assert_allclose(J[:3, col], d, atol=1e-12)
            np.testing.assert_allclose(J[3:, col], 0.0, atol=1e-12)
        else:
            v = np.cross(d, T0[:3, 3] - m.axis_points[k])
            np.testing.assert_allclose(J[:3, col], v, atol=1e-12)
            np.testing.assert_allclose(J[3:, col], d, atol=1e-12)
    product = np.eye(4)
    for M in m.placements:
        product = product @ M
    np.testing.assert_allclose(product @ m.T_joint_tool, T0, atol=1e-12)
    assert m.tool == robot.default_frame
    np.testing.assert_array_equal(m.lower, robot.lower)


def test_frozen_and_keeps_the_table():
    robot = robokin.load("puma560")
    m = robot.kinematic_model
    assert m.table is robot.table and m.base == "base_link"
    with pytest.raises(ValueError):
        m.axis_points[0, 0] = 1.0
    with pytest.raises(AttributeError):
        m.tool = "x"
