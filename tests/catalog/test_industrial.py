"""The industrial catalog arms against the vendors' URDFs in example-robot-data.

robokin builds its own URDF from each DH table; the published URDF is loaded
with Pinocchio directly. The two must give the same tool pose, with the same
joint vector q, to 1e-9, at seeded random configurations.
"""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import robokin
from robokin import catalog
from robokin.dh import Pose
from robokin.extract.example_robots import urdf_path

ROOT = Path(__file__).resolve().parents[2]
TOL = 1e-9
CASES = {
    # catalog arm: (published URDF, its frame, robokin frame, number of arm joints)
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "tool0", "tool0"),
    "panda": ("panda_description/urdf/panda.urdf", "panda_link8", "link_8"),
}


def _published(relative):
    model = pin.buildModelFromUrdf(str(urdf_path(relative)))
    return model, model.createData()


def _published_pose(model, data, frame, q_arm, rng):
    q = np.zeros(model.nq)
    q[: len(q_arm)] = q_arm  # the arm joints come first (chain order), then fingers
    q[len(q_arm) :] = rng.uniform(
        model.lowerPositionLimit[len(q_arm) :], model.upperPositionLimit[len(q_arm) :]
    )
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId(frame)].homogeneous.copy()


def _samples(robot, model, n, rng):
    lo = np.maximum(robot.lower, model.lowerPositionLimit[: robot.nq])
    hi = np.minimum(robot.upper, model.upperPositionLimit[: robot.nq])
    assert np.all(lo < hi)
    return rng.uniform(lo, hi, size=(n, robot.nq))


@pytest.mark.parametrize("name", sorted(CASES))
def test_tool_pose_matches_published_urdf(name):
    relative, frame, ours = CASES[name]
    model, data = _published(relative)
    robot = robokin.load(name)
    # the same joints, in the same order, with the same names' order in the URDF
    assert robot.nq <= model.nq
    rng = np.random.default_rng(8)
    worst = 0.0
    for q in _samples(robot, model, 200, rng):
        T_ours = robot.fk(q, frame=ours)
        T_pub = _published_pose(model, data, frame, q, rng)
        worst = max(worst, np.abs(T_ours - T_pub).max())
    assert worst < TOL, worst


@pytest.mark.parametrize("name", sorted(CASES))
def test_committed_urdf_matches_published_urdf(name):
    relative, frame, ours = CASES[name]
    model, data = _published(relative)
    robot = robokin.load(str(ROOT / "urdf" / f"{name}.urdf"))
    rng = np.random.default_rng(80)
    for q in _samples(robot, model, 50, rng):
        np.testing.assert_allclose(
            robot.fk(q, frame=ours), _published_pose(model, data, frame, q, rng), atol=TOL
        )


def test_ur5_needs_the_pi_rotation_of_its_base():
    """Without base rpy [0, 0, pi] the UR5 check fails: the test can see a wrong frame."""
    table = catalog.load_table("ur5")
    wrong = robokin.load(
        type(table)(name="ur5", convention="dh", rows=table.rows, base=Pose(), tool=table.tool)
    )
    model, data = _published(CASES["ur5"][0])
    rng = np.random.default_rng(3)
    q = _samples(wrong, model, 1, rng)[0]
    diff = np.abs(wrong.fk(q) - _published_pose(model, data, "tool0", q, rng)).max()
    assert diff > 0.1


def test_ur5_and_panda_joint_order_is_the_urdf_order():
    """q(DH) = q(URDF): moving one joint at a time moves the same frames in both."""
    for name, (relative, frame, ours) in CASES.items():
        model, data = _published(relative)
        robot = robokin.load(name)
        rng = np.random.default_rng(5)
        q0 = _samples(robot, model, 1, rng)[0]
        for k in range(robot.nq):
            q = q0.copy()
            q[k] += 0.3
            np.testing.assert_allclose(
                robot.fk(q, frame=ours), _published_pose(model, data, frame, q, rng), atol=TOL
            )


def test_puma560_matches_corke_published_poses():
    """Corke's toolbox: fkine(qz) = transl(0.4521, -0.15005, 0.4318), fkine(qr) =
    transl(0.0203, -0.15005, 0.8636), both with identity rotation, in frame 0 (the
    shoulder), which sits 0.672 m above base_link here."""
    robot = robokin.load("puma560")
    T_base_0 = robot.fk(np.zeros(6), frame="link_0")
    np.testing.assert_allclose(T_base_0[:3, 3], [0, 0, 0.672], atol=1e-12)
    for q, p in [
        ([0, 0, 0, 0, 0, 0], [0.4521, -0.15005, 0.4318]),
        ([0, np.pi / 2, -np.pi / 2, 0, 0, 0], [0.0203, -0.15005, 0.8636]),
    ]:
        T = np.linalg.inv(T_base_0) @ robot.fk(np.array(q, dtype=float))
        np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-12)
        np.testing.assert_allclose(T[:3, 3], p, atol=1e-12)


def test_industrial_limits_are_within_published_ranges():
    """The table limits are the vendors' published ranges (checked against the URDFs
    where those carry the same numbers: all of Panda's; UR5's +-2 pi except the elbow)."""
    model, _ = _published(CASES["panda"][0])
    panda = robokin.load("panda")
    np.testing.assert_allclose(panda.lower, model.lowerPositionLimit[:7], atol=1e-12)
    np.testing.assert_allclose(panda.upper, model.upperPositionLimit[:7], atol=1e-12)
    model, _ = _published(CASES["ur5"][0])
    ur5 = robokin.load("ur5")
    for k in (0, 1, 3, 4, 5):
        assert abs(ur5.upper[k] - model.upperPositionLimit[k]) < 1e-10
        assert abs(ur5.lower[k] - model.lowerPositionLimit[k]) < 1e-10
