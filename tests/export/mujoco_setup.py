"""Helpers of the export tests: robots set in MuJoCo from robokin's q."""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="MuJoCo is in robokin[mujoco]")


def set_qpos(model, data, robot, q) -> None:
    """MuJoCo's qpos from robokin's q (by joint name; passive joints from the loop solution)."""
    data.qpos[:] = 0.0
    for name, value in zip(robot.active_joints, q, strict=True):
        data.qpos[model.joint(name).qposadr[0]] = value
    if robot.is_closed_chain:
        for name, value in zip(robot.passive_joints, robot.q_passive(q), strict=True):
            data.qpos[model.joint(name).qposadr[0]] = value


def random_q(robot, rng, n):
    """n random q inside the limits (a continuous joint's range clipped to [-pi, pi])."""
    lower = np.maximum(robot.lower, -np.pi)
    upper = np.minimum(robot.upper, np.pi)
    return rng.uniform(lower, upper, size=(n, robot.nq))
