"""Cartesian jog: the tool moves by the step along/about the axis, or the jog stops."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import robokin
from robokin.errors import ChoiceError
from robokin.viewer.jog import MAX_JOINT_STEP, SOLVERS, jog

E = {"x": np.array([1.0, 0, 0]), "y": np.array([0, 1.0, 0]), "z": np.array([0, 0, 1.0])}


def _mid(robot, seed):
    """A seeded mid-range q well away from singularities (sigma_min > 0.05)."""
    rng = np.random.default_rng(seed)
    lo, hi = robot.lower, robot.upper
    for _ in range(50):
        q = lo + (hi - lo) * rng.uniform(0.3, 0.7, robot.nq)
        if np.linalg.svd(robot.jacobian(q), compute_uv=False).min() > 0.05:
            return q
    raise AssertionError("no well-conditioned configuration found")


def _solvers(robot):
    return ["ik", "dls"] if hasattr(robot, "ik") else ["dls"]


def _expected(T, axis, step, frame):
    """The target pose, built with scipy's rotations (not the module's pin.exp3)."""
    out = T.copy()
    e = E[axis[-1]]
    if len(axis) == 1:
        out[:3, 3] += step * (e if frame == "base" else T[:3, :3] @ e)
    else:
        dR = Rotation.from_rotvec(e * step).as_matrix()
        out[:3, :3] = dR @ T[:3, :3] if frame == "base" else T[:3, :3] @ dR
    return out


@pytest.mark.parametrize("name", ["anthropomorphic_6r", "stanford", "panda", "puma560"])
@pytest.mark.parametrize("frame", ["base", "tool"])
@pytest.mark.slow
def test_jog_moves_the_tool_by_the_step(name, frame):
    robot = robokin.load(name)
    q = _mid(robot, 3)
    for solver in _solvers(robot):
        for axis, step in (("x", 0.01), ("y", -0.004), ("z", 0.02), ("rx", 0.05), ("rz", -0.03)):
            q_new, message = jog(robot, q, axis, step, frame=frame, solver=solver)
            assert message is None, message
            want = _expected(robot.fk(q), axis, step, frame)
            np.testing.assert_allclose(robot.fk(q_new), want, atol=1e-9)
            assert np.all(q_new >= robot.lower) and np.all(q_new <= robot.upper)


@pytest.mark.slow
def test_planar_arms_hold_orientation_when_they_can():
    p3 = robokin.load("planar_3r")
    q = np.array([0.3, 0.8, 0.2])
    q_new, message = jog(p3, q, "x", 0.01)
    assert message is None
    np.testing.assert_allclose(p3.fk(q_new), _expected(p3.fk(q), "x", 0.01, "base"), atol=1e-9)
    # a 2R arm cannot hold the orientation: the position moves exactly, the orientation follows
    p2 = robokin.load("planar_2r")
    q = np.array([0.3, 0.8])
    q_new, message = jog(p2, q, "y", -0.01)
    assert message is None
    np.testing.assert_allclose(p2.fk(q_new)[:3, 3], p2.fk(q)[:3, 3] + [0, -0.01, 0], atol=1e-9)
    # out of the plane: no motion, and a message
    q_same, message = jog(p2, q, "z", 0.01)
    assert message and "cannot make that motion" in message
    np.testing.assert_array_equal(q_same, q)


@pytest.mark.slow
def test_closed_chain_jog_keeps_the_loop_closed():
    robot = robokin.load("parallelogram")
    q = np.array([0.1, 0.2])
    q_new, message = jog(robot, q, "x", 0.01)
    assert message is None
    np.testing.assert_allclose(robot.fk(q_new)[:3, 3], robot.fk(q)[:3, 3] + [0.01, 0, 0], atol=1e-9)
    assert np.abs(robot.closure_error(robot.full_q(q_new))).max() < 1e-9


@pytest.mark.slow
def test_stops_at_a_joint_limit():
    robot = robokin.load("planar_2r")
    q = np.array([robot.upper[0] - 1e-4, 0.8])
    J = robot.jacobian(q)[:2]
    # the jog whose exact first-order joint motion pushes joint 1 furthest past its limit
    moves = [(a, s, np.linalg.solve(J, s * E[a][:2])[0]) for a in "xy" for s in (0.01, -0.01)]
    axis, step, dq1 = max(moves, key=lambda m: m[2])
    assert dq1 > 1e-3
    q_new, message = jog(robot, q, axis, step)
    assert message and "joint limit" in message and robot.joint_names[0] in message
    np.testing.assert_array_equal(q_new, q)


@pytest.mark.slow
def test_stops_at_a_singularity():
    robot = robokin.load("planar_2r")
    q = np.array([0.3, 0.0])  # stretched: the tool cannot move along the arm
    along = robot.fk(q)[:3, 3] / np.linalg.norm(robot.fk(q)[:3, 3])
    axis = "x" if abs(along[0]) > abs(along[1]) else "y"
    for step in (0.005, -0.005):
        q_new, message = jog(robot, q, axis, step)
        assert message and "singular" in message, message
        np.testing.assert_array_equal(q_new, q)
    # near (not at) the singularity, a step inward would swing the elbow: it stops too
    q = np.array([0.3, 1e-4])
    q_new, message = jog(robot, q, axis, -0.005 * np.sign(along["xy".index(axis)]))
    assert message is not None
    np.testing.assert_array_equal(q_new, q)
    assert MAX_JOINT_STEP < 1.0


def test_bad_axis_frame_solver_are_errors():
    robot = robokin.load("planar_2r")
    with pytest.raises(ChoiceError, match="valid: x, y, z, rx, ry, rz"):
        jog(robot, [0.1, 0.2], "w", 0.01)
    with pytest.raises(ChoiceError, match="valid: base, tool"):
        jog(robot, [0.1, 0.2], "x", 0.01, frame="world")
    with pytest.raises(ChoiceError, match="valid: auto"):
        jog(robot, [0.1, 0.2], "x", 0.01, solver="magic")
    assert set(SOLVERS) == {"ik", "dls"}
