"""Redundancy, null space, singularities, manipulability, self-motion."""

import numpy as np
import pytest

import robokin
from robokin.analysis.manipulability import manipulability
from robokin.analysis.redundancy import TaskError, redundancy, self_motion, task_rows


@pytest.fixture(scope="module")
def p3r():
    return robokin.load("planar_3r")


def test_planar_3r_planar_task_null_space_keeps_tool_still(p3r):
    res = redundancy(p3r, "planar")
    assert (res.joints, res.task_dimension, res.degree_of_redundancy, res.rank) == (3, 2, 1, 2)
    assert not res.singular and res.null_space.shape == (3, 1)
    n = res.null_space[:, 0]
    assert np.linalg.norm(n) == pytest.approx(1.0)
    eps = 1e-6
    dp = (p3r.fk(res.q + eps * n)[:2, 3] - p3r.fk(res.q - eps * n)[:2, 3]) / (2 * eps)
    assert np.linalg.norm(dp) < 1e-8
    # a non-null direction does move the tool
    e = np.array([1.0, 0, 0])
    dp = (p3r.fk(res.q + eps * e)[:2, 3] - p3r.fk(res.q - eps * e)[:2, 3]) / (2 * eps)
    assert np.linalg.norm(dp) > 1e-2


def test_stretched_planar_arm_is_singular(p3r):
    res = redundancy(p3r, "planar", [0.3, 0.0, 0.0])
    assert res.singular and res.rank == 1 and res.null_space.shape == (3, 2)
    assert res.manipulability == 0.0


def test_stanford_pose_degree_zero_and_wrist_singularity():
    robot = robokin.load("stanford")
    res = redundancy(robot, "pose")
    assert res.degree_of_redundancy == 0 and not res.singular and res.null_space.shape == (6, 0)
    assert redundancy(robot, "pose", [0.1, 0.2, 0.5, 0.3, 0.0, 0.2]).singular


def test_anthropomorphic_6r_wrist_and_elbow_singular():
    robot = robokin.load("anthropomorphic_6r")
    assert not redundancy(robot, "pose", [0.1, 0.5, 0.7, 0.3, 0.6, 0.2]).singular
    assert redundancy(robot, "pose", [0.1, 0.5, 0.7, 0.3, 0.0, 0.2]).singular


def test_manipulability_is_yoshikawa(p3r):
    res = redundancy(p3r, "planar_pose")
    J = res.jacobian
    assert res.manipulability == pytest.approx(np.sqrt(np.linalg.det(J @ J.T)))
    assert manipulability(np.array([[1.0, 0.0], [2.0, 0.0]])) == pytest.approx(0.0)


def test_task_parsing():
    assert task_rows("planar_pose") == [0, 1, 5]
    assert task_rows("x,z,wy") == [0, 2, 4]
    for bad in ("bogus", "x,x", "x,q"):
        with pytest.raises(TaskError):
            task_rows(bad)


def test_self_motion_holds_the_tool_point(p3r):
    res = redundancy(p3r, "planar")
    sm = self_motion(p3r, res.q, "planar", step=0.05, steps=60)
    assert len(sm.Q) > 30
    assert np.ptp(sm.Q[:, 0]) > 0.2  # the joints really move
    tips = np.array([p3r.fk(q)[:2, 3] for q in sm.Q])
    assert np.max(np.linalg.norm(tips - tips[0], axis=1)) < 1e-9


def test_a_q_outside_the_limits_is_reported_once():
    import warnings

    from robokin.kinematics import JointLimitWarning

    ur5 = robokin.load("ur5")
    q = np.zeros(6)
    q[5] = 10.0  # beyond UR5's +-2 pi
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = redundancy(ur5, "pose", q)
    limit_warnings = [w for w in caught if issubclass(w.category, JointLimitWarning)]
    assert len(limit_warnings) == 1 and "joint_6" in str(limit_warnings[0].message)
    assert res.q[5] == 10.0
