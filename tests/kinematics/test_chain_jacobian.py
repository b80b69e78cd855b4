"""The one FK + Jacobian and the one task error per engine, against Pinocchio and each other."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import robokin
from robokin.kinematics.task import task_error_from_poses
from robokin.kinematics.tree import fk_jacobian_chain

ROBOTS = ["puma560", "stanford", "panda", "ur5"]


def configurations(robot, rng, n):
    lo = np.maximum(robot.lower, -3.0)
    hi = np.minimum(robot.upper, 3.0)
    return rng.uniform(lo, hi, (n, robot.nq))


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.slow
def test_numpy_fk_jacobian_is_pinocchios(name):
    robot = robokin.load(name)
    Q = configurations(robot, np.random.default_rng(5), 8)
    T, J = fk_jacobian_chain(Q, robot.chain(), robot.nq)
    model, data = robot.model, robot.model.createData()
    fid = robot.frame_id()
    for k, q in enumerate(Q):
        pin.framesForwardKinematics(model, data, q)
        np.testing.assert_allclose(T[k], data.oMf[fid].homogeneous, atol=1e-13)
        J_ref = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(J[k], J_ref, atol=1e-13)


def rotations_near_pi(rng, n):
    axes = rng.normal(size=(n, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.concatenate([rng.uniform(0, np.pi, n - 3), [np.pi - 1e-9, 1e-7, np.pi]])
    return np.array([pin.exp3(a * u) for a, u in zip(angles, axes, strict=True)])


def test_numpy_task_error_sign_and_log():
    rng = np.random.default_rng(2)
    R = rotations_near_pi(rng, 20)
    T, Tt = np.tile(np.eye(4), (20, 1, 1)), np.tile(np.eye(4), (20, 1, 1))
    T[:, :3, :3] = R
    T[:, :3, 3] = rng.normal(size=(20, 3))
    Tt[:, :3, 3] = rng.normal(size=(20, 3))
    e = task_error_from_poses(T, Tt)
    np.testing.assert_allclose(e[:, :3], T[:, :3, 3] - Tt[:, :3, 3])
    for k in range(20):  # exp3 of the angular rows gives back R R*^T (the axis sign at pi aside)
        np.testing.assert_allclose(pin.exp3(e[k, 3:]), R[k], atol=1e-8)
    np.testing.assert_allclose(task_error_from_poses(T[0], Tt[0]), e[0])


@pytest.mark.slow
def test_compiled_twins_agree_with_numpy():
    pytest.importorskip("numba")
    from robokin.kinematics._numba_chain import fk_jacobian
    from robokin.kinematics._numba_chain import task_error_from_poses as compiled

    rng = np.random.default_rng(9)
    for name in ("stanford", "panda"):
        robot = robokin.load(name)
        chain, n = robot.chain(), robot.nq
        K = len(chain.kind)
        Q = configurations(robot, rng, 4)
        T_ref, J_ref = fk_jacobian_chain(Q, chain, n)
        for k, q in enumerate(Q):
            T, J = np.empty((4, 4)), np.empty((6, n))
            args = (chain.R, chain.p, chain.kind, chain.axis, chain.column)
            scratch = (np.empty((K, 3)), np.empty((K, 3)), T, J)
            fk_jacobian(q, *args, chain.R_frame, chain.p_frame, *scratch, *_small())
            np.testing.assert_allclose(T, T_ref[k], atol=1e-13)
            np.testing.assert_allclose(J, J_ref[k], atol=1e-13)
    R = rotations_near_pi(rng, 12)
    mask = np.array([1, 1, 1, 1, 1, 1], dtype=np.int64)
    for Rk in R:
        T, Tt = np.eye(4), np.eye(4)
        T[:3, :3], T[:3, 3], Tt[:3, 3] = Rk, rng.normal(size=3), rng.normal(size=3)
        e = np.empty(6)
        total, pe, oe = compiled(T, Tt, mask, e, np.empty((3, 3)))
        ref = task_error_from_poses(T, Tt)
        np.testing.assert_allclose(e[:3], ref[:3], atol=1e-14)
        np.testing.assert_allclose(pin.exp3(e[3:]), pin.exp3(ref[3:]), atol=1e-8)
        assert total == pytest.approx(float(e @ e))


def _small():
    return np.empty((3, 3)), np.empty(3), np.empty((3, 3))
