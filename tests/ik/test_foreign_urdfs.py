"""Numerical IK on foreign URDFs (continuous joints) and without numba."""

import numpy as np
import pytest

import robokin
from robokin.extract.example_robots import robots_dir
from robokin.kinematics import engines as _engines
from robokin.robot import Robot


def test_foreign_urdf_with_continuous_joints():
    robot = Robot.from_urdf(robots_dir() / "kinova_description/robots/kinova.urdf")
    frame = "j2s6s200_end_effector"
    assert np.isinf(robot.upper).any()  # continuous joints: no limits
    rng = np.random.default_rng(31)
    box_lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    box_hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    Q = box_lo + rng.random((10, robot.nq)) * (box_hi - box_lo)
    Ts = np.array([robot.fk(q, frame) for q in Q])
    R = robot.ik_batch(Ts, frame=frame)
    assert R.success.all()
    for k in range(len(Ts)):
        A = robot.fk(R.q[k], frame)
        assert np.linalg.norm(A[:3, 3] - Ts[k][:3, 3]) <= 1e-6
        assert np.abs(A[:3, :3] - Ts[k][:3, :3]).max() <= 2e-6


def test_foreign_urdf_ur5():
    robot = Robot.from_urdf(robots_dir() / "ur_description/urdf/ur5_robot.urdf")
    q = np.array([0.4, -1.1, 1.3, -0.2, 0.9, 0.1])
    T = robot.fk(q, "tool0")
    r = robot.ik(T)
    assert r.success and r.frame == "tool0"
    assert np.linalg.norm(robot.fk(r.q, "tool0")[:3, 3] - T[:3, 3]) <= 1e-6


def test_numpy_fallback_without_numba(monkeypatch):
    robot = robokin.load("stanford")
    rng = np.random.default_rng(32)
    Q = robot.lower + rng.random((6, robot.nq)) * (robot.upper - robot.lower)
    Ts = robot.fk_batch(Q)
    monkeypatch.setattr(_engines, "numba_available", lambda: False)
    R = robot.ik_batch(Ts)  # auto -> numpy
    assert R.success.all()
    with pytest.raises(robokin.RobokinError, match="numba"):
        robot.ik_batch(Ts, engine="numba")
