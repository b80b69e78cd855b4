"""Vectorised closed-chain fk_batch: the same assembly and poses as per-row fk."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from test_closed_chain import fourbar_analytic

import robokin
from robokin.dh import table_from_dict
from robokin.errors import ConvergenceError
from robokin.kinematics.loops import pinv_solve

ROOT = Path(__file__).resolve().parents[2]
FOURBAR = ROOT / "tests" / "data" / "fourbar.yaml"


def per_row(robot, Q, frame="tool0"):
    return np.array([robot.fk(q, frame) for q in Q])


def circle_tip(crank, r1=0.6, r2=0.2, r3=0.7, r4=0.5):
    """Upper-branch coupler tip of a four-bar (circle intersection)."""
    return fourbar_analytic(crank, r1, r2, r3, r4, upper=True)[0]


def fourbar_table(r1, r2, r3, r4, crank0, source="inline"):
    """A four-bar whose reference (q = 0) is the upper assembly at crank angle crank0."""
    B = np.array([r2 * math.cos(crank0), r2 * math.sin(crank0)])
    P = circle_tip(crank0, r1, r2, r3, r4)
    coupler = math.atan2(*(P - B)[::-1])
    rocker = math.atan2(*(P - np.array([r1, 0.0]))[::-1])
    row = {"alpha": 0, "d": 0}
    data = {
        "name": "fourbar_inline",
        "convention": "dh",
        "links": [
            {"name": "crank", "a": r2, "theta": crank0, "limits": [-math.pi, math.pi], **row},
            {"name": "coupler", "a": r3, "theta": coupler - crank0, "passive": True, **row},
            {"name": "ground", "parent": "base", "a": r1, "theta": 0, "joint": "fixed", **row},
            {
                "name": "rocker",
                "parent": "ground",
                "a": r4,
                "theta": rocker,
                "passive": True,
                **row,
            },
        ],
        "loops": [{"frames": ["coupler", "rocker"]}],
    }
    return table_from_dict(data, source=source)


def corners(robot):
    lo, hi = robot.lower, robot.upper
    grid = np.meshgrid(*[[a, b] for a, b in zip(lo, hi)], indexing="ij")  # noqa: B905
    return np.stack([g.ravel() for g in grid], axis=1)


@pytest.mark.parametrize("source", ["parallelogram", str(FOURBAR)])
@pytest.mark.slow
def test_batch_equals_per_row_fk(source):
    robot = robokin.load(source)
    rng = np.random.default_rng(20240611)
    Q = np.vstack([rng.uniform(robot.lower, robot.upper, (400, robot.nq)), corners(robot)])
    batch = robot.fk_batch(Q)
    assert batch.shape == (len(Q), 4, 4)
    assert np.max(np.abs(batch - per_row(robot, Q))) <= 1e-12
    # the stacked solver closes every row, as the single-row one (N = 1) does
    full = robot.qmap.expand_batch(Q)
    for k in range(0, len(Q), 37):
        assert np.linalg.norm(robot.closure_error(full[k])) < 1e-12
        np.testing.assert_allclose(full[k], robot.full_q(Q[k]), rtol=0, atol=1e-12)


@pytest.mark.slow
def test_fourbar_far_from_reference_keeps_the_upper_branch():
    robot = robokin.load(str(FOURBAR))
    Q = np.linspace(-math.pi, math.pi, 361)[:, None]
    # |q| up to pi from the reference: up to four continuation steps of 1 rad
    assert np.max(np.abs(Q) / robot.closure.active_step) > 3
    batch = robot.fk_batch(Q)
    upper = np.array([[*circle_tip(q), 0.0] for q in Q[:, 0]])
    np.testing.assert_allclose(batch[:, :3, 3], upper, rtol=0, atol=1e-12)
    assert np.max(np.abs(batch - per_row(robot, Q))) <= 1e-12


def test_other_frames_and_chunks():
    robot = robokin.load("parallelogram")
    rng = np.random.default_rng(7)
    Q = rng.uniform(robot.lower, robot.upper, (50, robot.nq))
    for frame in ("link_2", "link_3", "link_4", "tool0"):
        whole = robot.fk_batch(Q, frame)
        assert np.max(np.abs(whole - per_row(robot, Q, frame))) <= 1e-12
        np.testing.assert_array_equal(robot.fk_batch(Q, frame, chunk=7), whole)
    assert robot.fk_batch(np.zeros((0, robot.nq))).shape == (0, 4, 4)


@pytest.mark.slow
def test_inline_fourbar_random_reference():
    rng = np.random.default_rng(3)
    dims = (1.0, 0.3, 1.1, 0.8)  # crank-rocker
    crank0 = float(rng.uniform(-math.pi, math.pi))
    robot = robokin.load(fourbar_table(*dims, crank0))
    Q = rng.uniform(-math.pi, math.pi, (300, 1))
    batch = robot.fk_batch(Q)
    assert np.max(np.abs(batch - per_row(robot, Q))) <= 1e-12
    tips = np.array([[*circle_tip(crank0 + q, *dims), 0.0] for q in Q[:, 0]])
    np.testing.assert_allclose(batch[:, :3, 3], tips, rtol=0, atol=1e-12)


@pytest.mark.slow
def test_impossible_loop_raises_as_per_row():
    # non-Grashof: closes only while |crank| <= acos(0.2) = 1.369 rad; reference at pi/3
    robot = robokin.load(fourbar_table(0.6, 0.5, 0.4, 0.3, math.pi / 3, source="nongrashof"))
    cranks = np.array([0.5, 1.0, 1.3, 1.36, -0.5, -1.2])  # -1.2: the path passes the fold at 0
    Q = (cranks - math.pi / 3)[:, None]
    assert np.max(np.abs(robot.fk_batch(Q) - per_row(robot, Q))) <= 1e-12
    # at the fold itself (crank 0: |O4 - B| = r3 - r4, a double root) a closure residual
    # of ~1e-15 m leaves the assembly determined only to ~1e-11: both agree to that
    fold = np.array([[-math.pi / 3]])
    assert np.max(np.abs(robot.fk_batch(fold) - per_row(robot, fold))) <= 1e-9
    bad = np.array([[1.4 - math.pi / 3], [math.pi - math.pi / 3]])
    with pytest.raises(ConvergenceError) as per_row_error:
        robot.fk(bad[0])
    with pytest.raises(ConvergenceError) as batch_error:
        robot.fk_batch(np.vstack([Q, bad]))
    message = str(batch_error.value)
    assert message == str(per_row_error.value)
    assert message.startswith("nongrashof: loop 1 (frames coupler and rocker")
    assert "cannot close" in message and "closure residual" in message


def test_reference_that_cannot_close_raises():
    data = robokin.load("parallelogram").table
    from robokin.dh import dict_from_table

    d = dict_from_table(data)
    d["links"][2]["a"] = 0.01  # a3' far too short to reach o_1''
    robot = robokin.load(table_from_dict(d, source="short.yaml"))
    with pytest.raises(ConvergenceError, match=r"^short.yaml: loop 1 \(frames 3' and 1''"):
        robot.fk_batch(np.zeros((3, 2)))


def test_continuous_path_is_the_warm_started_loop():
    import pinocchio as pin

    robot = robokin.load(str(FOURBAR))
    fid = robot.frame_id("tool0")
    Q = np.linspace(-3.0, 3.0, 25)[:, None]
    previous, expect = None, []
    for q in Q:
        previous = robot.full_q(q, start=previous)
        pin.forwardKinematics(robot.model, robot.data, previous)
        expect.append(pin.updateFramePlacement(robot.model, robot.data, fid).homogeneous)
    np.testing.assert_array_equal(robot.fk_batch(Q, continuous=True), expect)


def test_pinv_solve_matches_lstsq():
    rng = np.random.default_rng(11)
    A = rng.normal(size=(200, 3, 2))
    A[:, 2] = 0.0  # a planar loop: zero z row
    A[:50, :, 1] = A[:50, :, 0] * 2.0  # rank one
    A[50:60, :, 1] = A[50:60, :, 0] + 1e-6 * rng.normal(size=(10, 3))  # ill-conditioned
    A[60] = 0.0
    b = rng.normal(size=(200, 3))
    x = pinv_solve(A, b, 1e-9)
    for k in range(len(A)):
        ref = np.linalg.lstsq(A[k], b[k], rcond=1e-9)[0]
        np.testing.assert_allclose(x[k], ref, rtol=1e-9, atol=1e-9)
