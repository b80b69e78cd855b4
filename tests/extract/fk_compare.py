"""Helpers for the extraction tests: URDF FK by Pinocchio with q set by joint name."""

from functools import lru_cache

import numpy as np
import pinocchio as pin

from robokin.description import urdf_from_table
from robokin.robot import Robot


@lru_cache(maxsize=256)
def urdf_of(table):
    """robokin's URDF of a table (cached: xacro takes a quarter of a second)."""
    return urdf_from_table(table)


def robot_of(table):
    """robokin's Robot of a table, from the cached URDF."""
    return Robot(urdf_of(table), table=table, source=table.name)


def set_joint(model, q, name, value):
    """Write one joint value into Pinocchio's q (continuous joints use cos/sin)."""
    joint = model.joints[model.getJointId(name)]
    if joint.nq == 1:
        q[joint.idx_q] = value
    elif joint.nq == 2:  # continuous: (cos, sin)
        q[joint.idx_q : joint.idx_q + 2] = np.cos(value), np.sin(value)
    else:
        raise AssertionError(f"joint {name} has nq {joint.nq}")


def random_other_joints(model, rng):
    """A configuration with every 1-dof joint at a random value."""
    q = pin.neutral(model)
    for k in range(1, model.njoints):
        if model.joints[k].nq in (1, 2):
            set_joint(model, q, model.names[k], rng.uniform(-1.5, 1.5))
    return q


def relative_pose(model, data, q, base, tip):
    """Pose of link ``tip`` in link ``base`` (Pinocchio body frames)."""
    pin.framesForwardKinematics(model, data, q)
    T_base = data.oMf[model.getFrameId(base, pin.BODY)].homogeneous
    T_tip = data.oMf[model.getFrameId(tip, pin.BODY)].homogeneous
    return np.linalg.solve(T_base, T_tip)


def max_fk_error(urdf_text, table, base, tip, rng, samples=50):
    """Largest |T_urdf - T_table| over random q (the table's rows name the URDF joints).

    Every joint of the URDF off the chain is also set at random: it must not
    change the pose of tip in base.
    """
    model = pin.buildModelFromXML(urdf_text)
    data = model.createData()
    robot = robot_of(table)
    names = [table.rows[i - 1].label for i in table.active_rows]
    assert all(names), "every extracted row carries its URDF joint name"
    worst = 0.0
    for _ in range(samples):
        q_table = rng.uniform(table.lower_limits(), table.upper_limits())
        q = random_other_joints(model, rng)
        for name, value in zip(names, q_table, strict=True):
            set_joint(model, q, name, value)
        T_urdf = relative_pose(model, data, q, base, tip)
        worst = max(worst, float(np.abs(T_urdf - robot.fk(q_table, frame="tool0")).max()))
    return worst
