"""The solver's rules: full-turn joints wrap at a limit, stalled attempts restart early,
restarts start from the nearest of several draws, and both engines take the same steps.

References: Pinocchio's FK (``robot.fk``) for every returned q, the known q that
generated each target, and the numpy engine as the numba kernel's reference.
"""

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

import robokin
from robokin.ik import lm
from robokin.ik.evaluate import joint_periods


def random_q(robot, n, rng):
    return robot.lower + rng.random((n, robot.nq)) * (robot.upper - robot.lower)


def reaches(robot, q, T, tol=1e-6):
    A = robot.fk(q)
    angle = np.linalg.norm(pin.log3(A[:3, :3] @ T[:3, :3].T))
    return np.linalg.norm(A[:3, 3] - T[:3, 3]) <= tol and angle <= tol


def test_joint_periods_are_a_full_turn_for_revolute_joints_only():
    stanford = robokin.load("stanford")  # joint 3 is prismatic
    period = joint_periods(stanford.chain("tool0"), stanford.nq)
    np.testing.assert_array_equal(period, 2 * np.pi * np.array([1, 1, 0, 1, 1, 1]))


@pytest.mark.parametrize("engine", ["numba", "numpy"])
@pytest.mark.slow
def test_a_full_turn_joint_wraps_at_its_limit(engine):
    """Seed at q1 = -3.0, solution at q1 = +3.0 (0.28 rad away across the +-pi limit)."""
    robot = robokin.load("anthropomorphic_6r")  # every joint in [-pi, pi]
    tab = robot.table
    narrow = robokin.load(
        replace(tab, rows=tuple(replace(r, lower=-3.1, upper=3.1) for r in tab.rows))
    )
    rng = np.random.default_rng(21)
    for _ in range(10):
        q = rng.uniform(-2.5, 2.5, 6)
        q[0] = 3.0
        T = robot.fk(q)
        q0 = q.copy()
        q0[0] = -3.0
        r = robot.ik(T, q0=q0, restarts=0, engine=engine)
        assert r.success and r.iterations < lm.Options().max_iterations
        assert r.q[0] == pytest.approx(3.0, abs=1e-3)  # went across, not the long way round
        assert reaches(robot, r.q, T)
        assert np.all((r.q >= robot.lower) & (r.q <= robot.upper))
        # limits 0.08 rad short of a full turn: no wrap, the seed's attempt is blocked
        q[0] = 3.05
        q0[0] = -3.05
        b = narrow.ik(narrow.fk(q), q0=q0, restarts=0, engine=engine)
        assert not b.success
        assert b.q[0] == pytest.approx(-3.1)  # held on its limit, never beyond it


def test_stalled_attempts_restart_before_their_iteration_budget():
    robot = robokin.load("ur5")
    T = np.eye(4)
    T[:3, 3] = [3.0, 0.0, 0.0]  # out of reach: every attempt stalls at its nearest pose
    for restarts in (0, 3, 10):
        r = robot.ik(T, restarts=restarts)
        assert not r.success
        attempts = restarts + 1
        assert attempts * lm.STALL_WINDOW <= r.iterations < attempts * lm.Options().max_iterations


@pytest.mark.slow
def test_engines_take_the_same_steps_through_restarts():
    """Wraps, stalls and the restart draws (nearest of CANDIDATES) in both engines."""
    for name in ("anthropomorphic_6r", "puma560"):
        robot = robokin.load(name)
        rng = np.random.default_rng(22)
        Ts = robot.fk_batch(random_q(robot, 60, rng))
        a = robot.ik_batch(Ts, engine="numba")
        b = robot.ik_batch(Ts, engine="numpy")
        assert a.success.all() and b.success.all()
        assert (a.iterations > lm.Options().max_iterations).sum() >= 3  # some restarted
        assert (a.iterations == b.iterations).mean() >= 0.95
        same = a.iterations == b.iterations
        np.testing.assert_allclose(a.q[same], b.q[same], atol=1e-9)


@pytest.mark.slow
def test_batch_results_do_not_depend_on_the_batch_around_a_target():
    """Work items of the parallel kernel reuse scratch arrays: no state leaks between targets."""
    robot = robokin.load("puma560")
    rng = np.random.default_rng(23)
    Ts = robot.fk_batch(random_q(robot, 300, rng))
    # the compiled kernel throughout (auto runs numpy for a single target)
    a = robot.ik_batch(Ts, engine="numba")
    perm = rng.permutation(len(Ts))
    b = robot.ik_batch(Ts[perm], engine="numba")
    np.testing.assert_array_equal(a.q[perm], b.q)
    np.testing.assert_array_equal(a.iterations[perm], b.iterations)
    for k in (0, 17, 150, 299):  # and a single solve is row k of the batch
        r = robot.ik(Ts[k], engine="numba")
        np.testing.assert_array_equal(r.q, a.q[k])
        assert r.iterations == a.iterations[k]
    assert a.success.all()
    for k in range(0, 300, 10):
        assert reaches(robot, a.q[k], Ts[k])


def test_restart_seeds_are_the_nearest_draws():
    """More candidate draws per restart: the restarted targets need fewer iterations."""
    robot = robokin.load("puma560")
    rng = np.random.default_rng(24)
    Ts = robot.fk_batch(random_q(robot, 400, rng))
    saved = lm.CANDIDATES
    try:
        lm.CANDIDATES = 1
        one = robot.ik_batch(Ts)
    finally:
        lm.CANDIDATES = saved
    many = robot.ik_batch(Ts)
    assert one.success.all() and many.success.all()
    assert many.iterations.sum() < one.iterations.sum()
