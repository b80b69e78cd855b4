"""Foreign URDFs (example-robot-data): the arm's tool frame by default, only the arm's joints in q.

The reference is Pinocchio on the whole URDF (every joint, fingers and wheels
included), with the joints outside q at their neutral values.
"""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest

import robokin
from robokin.cli.main import main
from robokin.errors import DescriptionError, FrameNotFound
from robokin.extract.example_robots import urdf_path
from robokin.kinematics.robot import RobotModel

ARM7 = [f"arm_{i}_joint" for i in range(1, 8)]
CASES = {
    "ur10": (
        "ur_description/urdf/ur10_robot.urdf",
        "tool0",
        [
            "shoulder_pan_joint",
            "shoulder_lift_joint",
            "elbow_joint",
            "wrist_1_joint",
            "wrist_2_joint",
            "wrist_3_joint",
        ],
    ),
    "jaco2": (
        "kinova_description/robots/kinova.urdf",
        "j2s6s200_end_effector",
        [f"j2s6s200_joint_{i}" for i in range(1, 7)],
    ),
    "panda": (
        "panda_description/urdf/panda.urdf",
        "panda_hand_tcp",
        [f"panda_joint{i}" for i in range(1, 8)],
    ),
    "tiago": ("tiago_description/robots/tiago.urdf", "hand_tool_link", ["torso_lift_joint", *ARM7]),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", "link_eef", [f"joint{i}" for i in range(1, 8)]),
}


def reference_pose(path, joint_values: dict[str, float], frame: str, base: str | None = None):
    """Pose of ``frame`` (in ``base``, default the root) from Pinocchio on the whole URDF."""
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    q = pin.neutral(model)
    for name, value in joint_values.items():
        j = model.getJointId(name)
        i = model.idx_qs[j]
        if model.nqs[j] == 2:
            q[i : i + 2] = np.cos(value), np.sin(value)
        else:
            q[i] = value
    pin.framesForwardKinematics(model, data, q)
    T = data.oMf[model.getFrameId(frame)].homogeneous
    if base is not None:
        T = np.linalg.inv(data.oMf[model.getFrameId(base)].homogeneous) @ T
    return T


def random_inside(robot, rng):
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    return rng.uniform(lo, hi)


@pytest.mark.parametrize("name", sorted(CASES))
def test_default_frame_and_joints(name):
    relative, frame, joints = CASES[name]
    robot = robokin.load(urdf_path(relative))
    assert robot.default_frame == frame
    assert robot.joint_names == joints
    assert robot.nq == len(joints)


@pytest.mark.parametrize("name", sorted(CASES))
def test_fk_matches_pinocchio_on_the_whole_model(name):
    relative, frame, joints = CASES[name]
    path = urdf_path(relative)
    robot = robokin.load(path)
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = random_inside(robot, rng)
        expected = reference_pose(path, dict(zip(joints, q, strict=True)), frame)
        np.testing.assert_allclose(robot.fk(q), expected, atol=1e-12)
        J = robot.jacobian(q)
        assert J.shape == (6, len(joints))
    Q = np.array([random_inside(robot, rng) for _ in range(20)])
    expected = [reference_pose(path, dict(zip(joints, q, strict=True)), frame) for q in Q]
    np.testing.assert_allclose(robot.fk_batch(Q, engine="numpy"), expected, atol=1e-12)


def test_tiago_base_and_tip_give_the_torso_and_arm_in_the_base_frame():
    path = urdf_path(CASES["tiago"][0])
    robot = robokin.load(path, base="base_link", tip="wrist_ft_tool_link")
    assert robot.joint_names == ["torso_lift_joint", *ARM7]
    assert robot.default_frame == "wrist_ft_tool_link"
    assert "base_footprint" not in robot.frame_names
    q = random_inside(robot, np.random.default_rng(3))
    expected = reference_pose(
        path, dict(zip(robot.joint_names, q, strict=True)), "wrist_ft_tool_link", "base_link"
    )
    np.testing.assert_allclose(robot.fk(q), expected, atol=1e-12)


def test_explicit_tip_past_a_gripper_joint_takes_it_into_q():
    path = urdf_path(CASES["panda"][0])
    robot = robokin.load(path, tip="panda_leftfinger")
    assert robot.joint_names == [*CASES["panda"][2], "panda_finger_joint1"]


def test_bad_base_or_tip_is_a_clean_error():
    path = urdf_path(CASES["panda"][0])
    with pytest.raises(FrameNotFound, match="no link 'nope'"):
        robokin.load(path, tip="nope")
    with pytest.raises(DescriptionError, match="not below"):
        robokin.load(path, base="panda_hand", tip="panda_link3")
    with pytest.raises(DescriptionError, match="base_link"):
        robokin.load("puma560", base="link_2")


def test_a_table_keeps_tool0_and_takes_another_tip():
    robot = robokin.load("puma560")
    assert robot.default_frame == "tool0"
    assert robokin.load("puma560", tip="link_3").default_frame == "link_3"


def test_cli_base_and_tip(capsys):
    path = str(urdf_path(CASES["tiago"][0]))
    q = ",".join(["0.1"] * 8)
    code = main(
        ["fk", path, "--base", "base_link", "--tip", "wrist_ft_tool_link", "--q", q, "--json"]
    )
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    robot = robokin.load(path, base="base_link", tip="wrist_ft_tool_link")
    np.testing.assert_allclose(out["T"], robot.fk(np.full(8, 0.1)), atol=1e-12)
    assert main(["fk", path, "--tip", "nope", "--q", q]) == 2
    assert "no link 'nope'" in capsys.readouterr().err


@pytest.mark.slow
def test_teach_spec_of_a_foreign_urdf_keeps_its_other_joints_at_zero():
    pytest.importorskip("meshcat")
    from robokin import viewer
    from robokin.viewer.teach import teach_spec

    robot = robokin.load(urdf_path(CASES["panda"][0]))
    _, arm = viewer.scene_for(robot)
    spec = teach_spec(arm)
    assert [a["name"] for a in spec["active"]] == robot.joint_names
    assert spec["frames"][spec["tool"]]["name"] == "panda_hand_tcp"
    fingers = [j for j in spec["joints"] if "finger" in j["name"]]
    assert fingers and all(j["active"] is None for j in fingers)


def test_a_floating_joint_on_the_arm_is_refused_and_off_it_ignored():
    def urdf(kind_a, kind_b):
        return (
            '<robot name="r"><link name="a"/><link name="b"/><link name="c"/><link name="d"/>'
            f'<joint name="ja" type="{kind_a}"><parent link="a"/><child link="b"/></joint>'
            '<joint name="jb" type="revolute"><parent link="b"/><child link="c"/>'
            '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
            f'<joint name="jc" type="{kind_b}"><parent link="a"/><child link="d"/></joint>'
            "</robot>"
        )

    with pytest.raises(DescriptionError, match="'ja' \\(floating\\)"):
        RobotModel(urdf("floating", "fixed"), source="r.urdf")
    robot = RobotModel(urdf("fixed", "floating"), source="r.urdf")
    assert robot.joint_names == ["jb"] and robot.default_frame == "c"
    T = robot.fk([0.5])
    np.testing.assert_allclose(T[:2, :2], [[np.cos(0.5), -np.sin(0.5)], [np.sin(0.5), np.cos(0.5)]])
