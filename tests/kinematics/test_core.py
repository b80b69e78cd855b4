"""The kinematics core's pieces through the public API: q-maps, the engine registry,
the joint map and its bound, Robot.chain, frame=None on a URDF without tool0."""

from __future__ import annotations

import dataclasses
import json
import math
import time
from pathlib import Path

import numpy as np
import pytest

import robokin
from robokin.cli.main import main as cli_main
from robokin.errors import ChoiceError, ConvergenceError, EngineNotFound, JointError
from robokin.kinematics import (
    ENGINE_NAMES,
    MAX_ABS_Q,
    PRISMATIC,
    REV_X,
    REV_Y,
    REV_Z,
    REVOLUTE,
    JointMap,
    LoopClosure,
    LoopSettings,
    OpenChain,
    QMap,
)

ROOT = Path(__file__).resolve().parents[2]
FOURBAR = ROOT / "tests" / "data" / "fourbar.yaml"

# a planar 2R arm with a continuous second joint and no tool0: links named freely
TWO_R = """<?xml version="1.0"?>
<robot name="two_r">
  <link name="ground"/>
  <link name="upper"/>
  <link name="fore"/>
  <link name="hand"/>
  <joint name="shoulder" type="revolute">
    <parent link="ground"/><child link="upper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="{elbow}">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="{a1} 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>{elbow_limit}
  </joint>
  <joint name="wrist" type="fixed">
    <parent link="fore"/><child link="hand"/>
    <origin xyz="{a2} 0 0" rpy="0 0 0"/>
  </joint>
</robot>
"""
A1, A2 = 0.7, 0.4


def planar_2r(q):
    """Independent reference: the tip (x, y) of a planar 2R arm."""
    t1, t12 = q[0], q[0] + q[1]
    return np.array(
        [A1 * math.cos(t1) + A2 * math.cos(t12), A1 * math.sin(t1) + A2 * math.sin(t12)]
    )


@pytest.fixture
def two_r(tmp_path):
    path = tmp_path / "two_r.urdf"
    path.write_text(TWO_R.format(a1=A1, a2=A2, elbow="continuous", elbow_limit=""))
    return path


@pytest.fixture
def two_r_limited(tmp_path):
    """The same arm with a revolute elbow in [-3, 3] (the workspace samples the joint box)."""
    path = tmp_path / "two_r_limited.urdf"
    limit = '\n    <limit lower="-3" upper="3" effort="1" velocity="1"/>'
    path.write_text(TWO_R.format(a1=A1, a2=A2, elbow="revolute", elbow_limit=limit))
    return path


def run_cli(capsys, *argv):
    code = cli_main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# ----------------------------------------------------------------- q-maps


def test_qmaps_follow_the_protocol(two_r):
    rng = np.random.default_rng(1)
    open_robot, closed = robokin.load(two_r), robokin.load("parallelogram")
    assert isinstance(open_robot.qmap, OpenChain) and isinstance(closed.qmap, LoopClosure)
    for robot in (open_robot, closed):
        assert isinstance(robot.qmap, QMap)
        Q = rng.uniform(np.maximum(robot.lower, -3), np.minimum(robot.upper, 3), (20, robot.nq))
        full = robot.qmap.expand_batch(Q)
        assert full.shape == (20, robot.model.nq)
        for q, f in zip(Q, full, strict=True):
            np.testing.assert_allclose(robot.qmap.expand(q), f, rtol=0, atol=1e-12)
    # open chain: the continuous elbow is stored as (cos, sin); reduce keeps q's columns
    q = np.array([0.3, 2.5])
    f = open_robot.qmap.expand(q)
    np.testing.assert_allclose(f, [0.3, math.cos(2.5), math.sin(2.5)], atol=1e-15)
    J_full = np.arange(12.0).reshape(6, 2)
    np.testing.assert_array_equal(open_robot.qmap.reduce(J_full, f), J_full)
    # closed chain: expanded rows close the loop; reduce eliminates the passive velocities
    for q_full in closed.qmap.expand_batch(Q):
        assert np.linalg.norm(closed.closure_error(q_full)) < 1e-12
    q = np.array([0.2, -0.3])
    h, J_fd = 1e-6, np.zeros((3, 2))
    for k in range(2):
        dq = np.zeros(2)
        dq[k] = h
        J_fd[:, k] = (closed.fk(q + dq)[:3, 3] - closed.fk(q - dq)[:3, 3]) / (2 * h)
    np.testing.assert_allclose(closed.jacobian(q)[:3], J_fd, atol=1e-8)


def test_open_chain_fk_matches_an_independent_2r(two_r):
    robot = robokin.load(two_r)
    assert robot.joint_names == ["shoulder", "elbow"] and robot.default_frame == "hand"
    for q in np.random.default_rng(2).uniform(-3, 3, (10, 2)):
        np.testing.assert_allclose(robot.fk(q)[:2, 3], planar_2r(q), atol=1e-12)
        np.testing.assert_allclose(robot.fk_batch(q[None])[0, :2, 3], planar_2r(q), atol=1e-12)


def test_loop_settings_are_frozen_and_used():
    settings = robokin.load("parallelogram").closure.settings
    assert isinstance(settings, LoopSettings) and settings.tol == 1e-10
    with pytest.raises(dataclasses.FrozenInstanceError):
        settings.tol = 1.0


# ----------------------------------------------------------------- engines


def test_engine_registry_names_the_valid_engines():
    robot = robokin.load("planar_2r")
    assert ENGINE_NAMES == ("auto", "numba", "numpy", "pinocchio")
    with pytest.raises(EngineNotFound) as info:
        robot.fk_batch(np.zeros((2, 2)), engine="cuda")
    assert isinstance(info.value, ChoiceError)
    assert "'cuda'" in str(info.value) and "auto, numba, numpy, pinocchio" in str(info.value)


def test_chain_is_the_frame_product():
    """Robot.chain: multiplying its arrays out by hand gives fk (an independent evaluation)."""
    rng = np.random.default_rng(3)
    for name in ("stanford", "anthropomorphic_6r", "planar_3r_mdh"):
        robot = robokin.load(name)
        c = robot.chain()
        K = len(c.kind)
        assert c.R.shape == (K, 3, 3) and c.p.shape == (K, 3) and c.axis.shape == (K, 3)
        assert c.column.shape == (K,) and c.R_frame.shape == (3, 3) and c.p_frame.shape == (3,)
        assert set(c.kind.tolist()) <= {REVOLUTE, PRISMATIC, REV_X, REV_Y, REV_Z}
        q = rng.uniform(robot.lower, robot.upper)
        T = np.eye(4)
        for k in range(K):
            P = np.eye(4)
            P[:3, :3], P[:3, 3] = c.R[k], c.p[k]
            M, u, v = np.eye(4), c.axis[k], q[c.column[k]]
            if c.kind[k] == PRISMATIC:
                M[:3, 3] = u * v
            else:
                K_ = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
                M[:3, :3] = np.eye(3) + math.sin(v) * K_ + (1 - math.cos(v)) * K_ @ K_
            T = T @ P @ M
        F = np.eye(4)
        F[:3, :3], F[:3, 3] = c.R_frame, c.p_frame
        np.testing.assert_allclose(T @ F, robot.fk(q), atol=1e-12)


# ----------------------------------------------------------------- joint map and bound


def test_joint_map_is_frozen():
    joints = robokin.load("stanford").joints
    assert isinstance(joints, JointMap) and joints.names[2] == "joint_3"
    with pytest.raises(dataclasses.FrozenInstanceError):
        joints.names = ()
    with pytest.raises(ValueError):  # numpy's read-only array error
        joints.lower[0] = 0.0


def test_joint_error_carries_joints_and_values():
    robot = robokin.load("stanford")
    q = np.array([0.1, 0.2, 0.1, 0.3, 0.4, 0.5])  # joint_3 below its 0.3 m
    with pytest.raises(JointError) as info:
        robot.fk(q, strict=True)
    err = info.value
    assert err.joints == ("joint_3",) and err.values == (0.1,)
    assert err.lower == (0.3,) and err.upper == (1.0,)
    assert str(err).count("\n") == 0
    with pytest.raises(JointError) as info:
        robot.jacobian(np.r_[q[:4], np.nan, 0.0])
    assert info.value.joints == ("joint_5",)


@pytest.mark.parametrize("source", ["stanford", "parallelogram", "two_r"])
def test_values_beyond_the_bound_raise(source, two_r):
    robot = robokin.load(two_r if source == "two_r" else source)
    k = robot.nq - 1  # for two_r: the continuous elbow, which has no limits
    for value in (1e100, -2 * MAX_ABS_Q, np.finfo(float).max):
        q = np.zeros(robot.nq)
        if robot.table is not None:
            q = 0.5 * (robot.lower + robot.upper)
        q[k] = value
        for call in (robot.fk, robot.jacobian, robot.check_q):
            with pytest.raises(JointError, match="beyond") as info:
                call(q)
            assert info.value.joints == (robot.joint_names[k],) and info.value.values == (value,)
        with pytest.raises(JointError, match=r"beyond .*row 1"):
            robot.fk_batch(np.vstack([_mid(robot), q]))


def _mid(robot):
    finite = np.isfinite(robot.lower) & np.isfinite(robot.upper)
    return np.where(
        finite, 0.5 * (np.where(finite, robot.lower, 0) + np.where(finite, robot.upper, 0)), 0
    )


def test_huge_q_of_a_closed_chain_returns_promptly(capsys):
    t0 = time.perf_counter()
    code, out, err = run_cli(capsys, "fk", "parallelogram", "--q", "1e100,0")
    assert code == 2 and out == "" and "beyond" in err and err.count("\n") == 1
    robot = robokin.load("parallelogram")
    robot.fk([0.1, 0.2])
    with pytest.warns(UserWarning):  # below the bound but far outside the limits
        try:
            T = robot.fk([1e12, 0.0])
            assert np.all(np.isfinite(T))
        except ConvergenceError:
            pass
    assert time.perf_counter() - t0 < 30.0  # the continuation is capped (max_steps rounds)


# ----------------------------------------------------------------- frame=None


@pytest.mark.slow
def test_commands_take_the_default_frame_of_a_urdf_without_tool0(two_r, two_r_limited, capsys):
    robot = robokin.load(two_r)
    assert "tool0" not in robot.frame_names
    q = np.array([0.4, -1.1])
    code, out, err = run_cli(capsys, "fk", str(two_r), "--q", "0.4,-1.1", "--json")
    assert code == 0 and err == ""
    obj = json.loads(out)
    assert obj["frame"] == "hand"
    np.testing.assert_allclose(np.array(obj["T"])[:2, 3], planar_2r(q), atol=1e-12)
    code, out, _ = run_cli(capsys, "jacobian", str(two_r), "--q", "0.4,-1.1", "--json")
    obj = json.loads(out)
    assert code == 0 and obj["frame"] == "hand"
    np.testing.assert_allclose(obj["J"], robot.jacobian(q, "hand"), atol=1e-15)
    code, out, err = run_cli(capsys, "workspace", str(two_r_limited), "--samples", "256", "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert obj["dimension"] == 2
    reach = A1 + A2  # the 2R annulus reaches radius a1 + a2 at most
    bounds = np.array(obj["bounds"])
    assert np.all(np.abs(bounds) <= reach + 1e-9) and bounds[1][0] > 0.9 * reach
    for call in (robot.fk, robot.jacobian, robot.operational):
        np.testing.assert_allclose(call(q), call(q, "hand"), atol=0)


# ----------------------------------------------------------------- per-call paths


def test_per_call_paths_agree_on_every_kind_of_input():
    """The per-robot fast path and the full path give the same result for any valid q."""
    import pickle

    robot = robokin.load("anthropomorphic_6r")
    q = np.array([1.0, 0.0, -1.0, 0.5, 1.0, -0.5])
    T, J = robot.fk(q), robot.jacobian(q)
    inputs = [
        q.tolist(),
        tuple(q),
        q.astype(np.float32).astype(float),
        np.array([1, 0, -1, 0, 1, 0]),
        np.c_[q, q].ravel()[::2],  # a strided view of the same values
        q.reshape(6, 1),
    ]
    for value in inputs:
        ref = np.asarray(value, dtype=float).reshape(-1)
        np.testing.assert_allclose(robot.fk(value), robot.fk(ref, strict=False), atol=0)
        np.testing.assert_allclose(robot.jacobian(value), robot.jacobian(ref, strict=False), atol=0)
    np.testing.assert_allclose(robot.fk(q, strict=False), T, atol=0)  # the full path
    again = pickle.loads(pickle.dumps(robot))
    np.testing.assert_allclose(again.fk(q), T, atol=0)
    np.testing.assert_allclose(again.jacobian(q), J, atol=0)
    with pytest.raises(JointError):
        again.fk(q[:5])


def test_closure_evaluations_agree():
    """The loop closure's two evaluations of e and de/dq: Pinocchio row by row, numpy tree."""
    rng = np.random.default_rng(5)
    for source in ("parallelogram", str(FOURBAR)):
        robot = robokin.load(source)
        c = robot.closure
        by_row, by_tree = (
            LoopClosure(
                c.model,
                robot.joints,
                c.passive_names,
                c.loops,
                settings=dataclasses.replace(c.settings, pinocchio_rows=rows),
            )
            for rows in (100, 0)
        )
        Q = rng.uniform(-math.pi, math.pi, (12, c.model.nq))  # any configuration, closed or not
        e_pin, J_pin = by_row.residual_and_jacobian(Q)
        e_tree, J_tree = by_tree.residual_and_jacobian(Q)
        np.testing.assert_allclose(e_tree, e_pin, rtol=0, atol=1e-14)
        np.testing.assert_allclose(J_tree, J_pin, rtol=0, atol=1e-14)
        q = np.array([0.2] * robot.nq)
        np.testing.assert_allclose(by_row.expand(q), by_tree.expand(q), rtol=0, atol=1e-12)


def test_fk_batch_fills_a_given_out():
    robot = robokin.load("anthropomorphic_6r")
    Q = np.random.default_rng(4).uniform(robot.lower, robot.upper, (3000, robot.nq))
    ref = robot.fk_batch(Q, engine="pinocchio")
    for engine in ("numpy", "numba", "pinocchio"):
        out = np.full((3000, 4, 4), np.nan)
        got = robot.fk_batch(Q, engine=engine, out=out)
        assert got is out
        np.testing.assert_allclose(out, ref, atol=1e-12)
    for bad in (np.empty((2999, 4, 4)), np.empty((3000, 4, 4), dtype=np.float32), [[0.0]]):
        with pytest.raises(robokin.RobokinError, match="out must be"):
            robot.fk_batch(Q, out=bad)
