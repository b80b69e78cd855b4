"""dh-from-urdf on the arms shipped in example-robot-data: the extracted table's
FK equals the URDF's (Pinocchio) at seeded random configurations, same q."""

import numpy as np
import pytest
from fk_compare import max_fk_error

from robokin.extract import table_from_urdf
from robokin.extract.example_robots import robots_dir, urdf_files

ARMS = [
    # (URDF relative to robots/, base link, tip link)
    ("ur_description/urdf/ur3_robot.urdf", "world", "tool0"),
    ("ur_description/urdf/ur5_robot.urdf", "world", "tool0"),
    ("ur_description/urdf/ur5_robot.urdf", "base_link", "ee_link"),
    ("ur_description/urdf/ur10_robot.urdf", "world", "tool0"),
    ("ur_description/urdf/ur5_joint_limited_robot.urdf", "base_link", "wrist_3_link"),
    ("panda_description/urdf/panda.urdf", "panda_link0", "panda_link8"),
    ("panda_description/urdf/panda.urdf", "panda_link0", "panda_hand_tcp"),
    ("panda_description/urdf/panda.urdf", "panda_link0", "panda_leftfinger"),  # prismatic end
    ("xarm_description/urdf/xarm7.urdf", "world", "link_eef"),
    ("z1_description/urdf/z1.urdf", "world", "gripperMover"),
    ("so_arm_description/urdf/so100.urdf", "base", "jaw"),
    ("so_arm_description/urdf/so101.urdf", "base_link", "gripper_frame_link"),
    ("kinova_description/robots/kinova.urdf", "base", "j2s6s200_end_effector"),  # continuous
    ("b1_description/urdf/b1-z1.urdf", "base", "gripperMover"),  # arm on a quadruped
    ("talos_data/robots/talos_left_arm.urdf", "arm_left_1_link", "gripper_left_motor_double_link"),
    ("baxter_description/urdf/baxter.urdf", "base", "l_gripper_l_finger_tip"),
    ("double_pendulum_description/urdf/double_pendulum_continuous.urdf", "base_link", "link2"),
    ("finger_edu_description/robots/finger_edu.urdf", "base_link", "finger_tip_link"),
    ("anymal_b_simple_description/robots/anymal-kinova.urdf", "base", "j2s6s200_end_effector"),
]


def test_the_listed_urdfs_are_shipped():
    shipped = set(urdf_files())
    missing = sorted({rel for rel, _, _ in ARMS} - shipped)
    assert not missing, missing


@pytest.mark.parametrize("convention", ["dh", "mdh"])
@pytest.mark.parametrize(
    ("relative", "base", "tip"), ARMS, ids=[f"{r.split('/')[-1]}:{t}" for r, _, t in ARMS]
)
@pytest.mark.slow
def test_extracted_table_has_the_urdf_fk(relative, base, tip, convention):
    path = robots_dir() / relative
    table = table_from_urdf(path, base=base, tip=tip, convention=convention)
    assert table.convention == convention
    assert all(r.is_moving for r in table.rows)  # fixed joints are folded
    rng = np.random.default_rng(2024)
    assert max_fk_error(path.read_text(), table, base, tip, rng) < 1e-9


def test_kinova_continuous_joints_get_a_full_turn():
    table = table_from_urdf(
        robots_dir() / "kinova_description/robots/kinova.urdf",
        base="base",
        tip="j2s6s200_end_effector",
    )
    assert table.rows[0].lower == -np.pi and table.rows[0].upper == np.pi
    assert "Continuous joints given limits [-pi, pi]" in table.description


def test_panda_mdh_extraction_recovers_frankas_table():
    """Extraction is not told Franka's table, yet finds it: all offsets 0, flange in tool."""
    table = table_from_urdf(
        robots_dir() / "panda_description/urdf/panda.urdf", tip="panda_link8", convention="mdh"
    )
    got = np.array([[r.alpha, r.a, r.d, r.theta] for r in table.rows])
    franka = np.array(
        [
            [0, 0, 0.333, 0],
            [-np.pi / 2, 0, 0, 0],
            [np.pi / 2, 0, 0.316, 0],
            [np.pi / 2, 0.0825, 0, 0],
            [-np.pi / 2, -0.0825, 0.384, 0],
            [np.pi / 2, 0, 0, 0],
            [np.pi / 2, 0.088, 0, 0],
        ]
    )
    np.testing.assert_allclose(got, franka, atol=1e-12)
    np.testing.assert_allclose(table.tool.xyz, [0, 0, 0.107], atol=1e-12)
