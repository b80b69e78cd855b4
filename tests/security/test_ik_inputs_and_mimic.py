"""IK inputs out of range are refused (not "NOT solved", not a numba error); mimic joints follow."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import one_line_error, run

from robokin import limits
from robokin.errors import TargetError
from robokin.robot import Robot


@pytest.mark.slow
def test_ik_refuses_a_target_beyond_the_coordinate_bound(capsys):
    code, out, err = run(capsys, "ik", "planar_2r", "--xyz", "1e308,0,0")
    one_line_error(code, out, err)
    assert "target position beyond" in err
    robot = Robot.load("planar_2r")
    T = np.eye(4)
    T[1, 3] = -2 * limits.MAX_TARGET_COORDINATE
    with pytest.raises(TargetError, match="beyond"):
        robot.ik(T)


@pytest.mark.parametrize(
    "options",
    [
        {"restarts": 10**30},
        {"restarts": -5},
        {"restarts": 2.5},
        {"restarts": True},
        {"max_iterations": 0},
        {"max_iterations": 10**30},
        {"seed": -1},
        {"seed": 2**64},
    ],
)
def test_ik_counts_out_of_range_are_target_errors(options):
    robot = Robot.load("planar_2r")
    T = robot.fk(np.array([0.3, 0.4]))
    with pytest.raises(TargetError, match="whole number") as caught:
        robot.ik(T, **options)
    assert caught.value.where == next(iter(options))


@pytest.mark.slow
def test_ik_counts_at_their_bounds_are_accepted():
    robot = Robot.load("planar_2r")
    T = robot.fk(np.array([0.3, 0.4]))
    assert robot.ik(T, restarts=0, max_iterations=limits.MAX_IK_ITERATIONS, seed=0).success
    assert robot.ik(T, restarts=np.int64(3), seed=limits.MAX_SEED).success


MIMIC_URDF = """<robot name="m">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-7" upper="7" effort="1" velocity="1"/>
    <mimic joint="j1" multiplier="2" offset="0.1"/></joint>
  <joint name="jt" type="fixed"><parent link="l2"/><child link="tip"/>
    <origin xyz="0.5 0 0"/></joint>
</robot>"""


def test_a_mimic_joint_follows_the_joint_it_mimics():
    robot = Robot(MIMIC_URDF, source="mimic.urdf")
    assert robot.nq == 1 and robot.joint_names == ["j1"]
    for t1 in (0.0, 0.4, -1.2):
        t2 = 2 * t1 + 0.1  # the mimic: multiplier 2, offset 0.1
        expected = [math.cos(t1) + 0.5 * math.cos(t1 + t2), math.sin(t1) + 0.5 * math.sin(t1 + t2)]
        p = robot.fk(np.array([t1]), frame="tip")[:2, 3]
        np.testing.assert_allclose(p, expected, atol=1e-12)


def _erd_panda() -> Path | None:
    import importlib.metadata

    try:
        files = importlib.metadata.distribution("example-robot-data").files or []
    except importlib.metadata.PackageNotFoundError:
        return None
    found = [f for f in files if str(f).endswith("panda_description/urdf/panda.urdf")]
    return Path(found[0].locate()) if found else None


@pytest.mark.slow
def test_the_published_panda_fingers_match_yourdfpy():
    yourdfpy = pytest.importorskip("yourdfpy")
    path = _erd_panda()
    if path is None:
        pytest.skip("example-robot-data is not installed")
    robot = Robot.from_urdf(path)
    assert "panda_finger_joint2" not in robot.joint_names  # it mimics panda_finger_joint1
    reference = yourdfpy.URDF.load(str(path), load_meshes=False)
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = rng.uniform(robot.lower, robot.upper)
        reference.update_cfg(dict(zip(robot.joint_names, q, strict=True)))
        for frame in ("panda_leftfinger", "panda_rightfinger"):
            T_ref = reference.get_transform(frame, reference.base_link)
            np.testing.assert_allclose(robot.fk(q, frame=frame), T_ref, atol=1e-12)
