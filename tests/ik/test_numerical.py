"""Numerical IK: FK of every solution hits the target, limits hold, failures are clean.

References: Pinocchio's FK (``robot.fk``, independent of the IK's own chain
evaluation) for every returned q; the known q that generated each target.
"""

import warnings

import numpy as np
import pinocchio as pin
import pytest

import robokin
from robokin.ik import TargetError

ARMS = ["planar_3r", "anthropomorphic_3r", "stanford", "puma560", "ur5", "panda"]


def random_q(robot, n, rng):
    return robot.lower + rng.random((n, robot.nq)) * (robot.upper - robot.lower)


def pose_error(robot, q, T, frame="tool0"):
    """(position, orientation) error of fk(q) from T, with Pinocchio's FK and log3."""
    import pinocchio as pin

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an out-of-limit q would warn: make it fail
        A = robot.fk(q, frame)
    return np.linalg.norm(A[:3, 3] - T[:3, 3]), np.linalg.norm(pin.log3(A[:3, :3] @ T[:3, :3].T))


def inside(robot, Q):
    return bool(np.all((Q >= robot.lower) & (Q <= robot.upper)))


@pytest.mark.parametrize("engine", ["numba", "numpy"])
@pytest.mark.parametrize("name", ARMS)
@pytest.mark.slow
def test_batch_solutions_reach_the_targets(name, engine):
    robot = robokin.load(name)
    rng = np.random.default_rng(12)
    Q = random_q(robot, 40, rng)
    Ts = robot.fk_batch(Q)
    task = {"planar_3r": "planar_pose", "anthropomorphic_3r": "position"}.get(name, "pose")
    R = robot.ik_batch(Ts, task=task, engine=engine)
    assert R.success.all()
    assert inside(robot, R.q)
    rows = {"pose": [0, 1, 2, 3, 4, 5], "planar_pose": [0, 1, 5], "position": [0, 1, 2]}[task]
    for k in range(len(Ts)):
        pe, oe = pose_error(robot, R.q[k], Ts[k])
        if task == "pose":
            assert pe <= 1e-6 and oe <= 1e-6
            assert abs(pe - R.position_error[k]) < 1e-9 and abs(oe - R.orientation_error[k]) < 1e-9
        A = robot.fk(R.q[k])
        e = np.concatenate([A[:3, 3] - Ts[k][:3, 3], pin.log3(A[:3, :3] @ Ts[k][:3, :3].T)])
        assert np.linalg.norm(e[rows][: 3 if task != "planar_pose" else 2]) <= 1e-6


def test_single_is_batch_with_one_target():
    robot = robokin.load("panda")
    rng = np.random.default_rng(3)
    Ts = robot.fk_batch(random_q(robot, 5, rng))
    R = robot.ik_batch(Ts)
    for k, T in enumerate(Ts):
        r = robot.ik(T)
        assert r.success == R.success[k]
        np.testing.assert_array_equal(r.q, R.q[k])
        assert r.iterations == R.iterations[k]
        assert set(vars(r)) >= {"success", "q", "position_error", "orientation_error", "iterations"}


@pytest.mark.slow
def test_engines_agree_on_success():
    robot = robokin.load("ur5")
    rng = np.random.default_rng(4)
    Ts = robot.fk_batch(random_q(robot, 30, rng))
    a = robot.ik_batch(Ts, engine="numba")
    b = robot.ik_batch(Ts, engine="numpy")
    assert a.success.all() and b.success.all()
    # the same algorithm: the first attempt from the same seed takes the same steps
    same = (a.iterations < 30) & (b.iterations < 30)
    assert same.sum() > 10
    np.testing.assert_allclose(a.q[same], b.q[same], atol=1e-6)


@pytest.mark.slow
def test_tight_limits_are_never_violated():
    table = robokin.load("puma560").table
    rng = np.random.default_rng(5)
    from dataclasses import replace

    center = rng.uniform(-1, 1, 6)
    rows = [
        replace(r, lower=float(c - 0.15), upper=float(c + 0.15))
        for r, c in zip(table.rows, center, strict=True)
    ]
    robot = robokin.load(replace(table, rows=tuple(rows)))
    assert np.allclose(robot.upper - robot.lower, 0.3)
    Q = random_q(robot, 50, rng)
    Ts = robot.fk_batch(Q)
    # targets from inside the box, and targets from outside it (unreachable within the limits)
    outside = robot.lower + (rng.random((50, 6)) * 3 - 1) * 0.3
    Ts_out = robokin.load(table).fk_batch(outside)
    for engine in ("numba", "numpy"):
        R = robot.ik_batch(np.concatenate([Ts, Ts_out]), engine=engine, restarts=5)
        assert inside(robot, R.q)
        assert R.success[:50].mean() >= 0.98
        for k in np.flatnonzero(R.success):
            pe, oe = pose_error(robot, R.q[k], np.concatenate([Ts, Ts_out])[k])
            assert pe <= 1e-6 and oe <= 1e-6


def test_unreachable_target_fails_cleanly():
    robot = robokin.load("ur5")
    T = np.eye(4)
    T[:3, 3] = [3.0, 0.0, 0.0]  # the UR5 reaches about 1 m
    r = robot.ik(T, restarts=3)
    assert not r.success
    assert inside(robot, r.q[None])
    pe, oe = pose_error(robot, r.q, T)
    assert r.position_error == pytest.approx(pe, abs=1e-9)
    assert r.orientation_error == pytest.approx(oe, abs=1e-9)
    assert pe > 1.5  # honest: the best reach is still ~2 m short
    assert r.iterations >= 4  # the seed's attempt and 3 restarts, each at least one step


def test_masked_tasks_solve_only_their_coordinates():
    robot = robokin.load("panda")
    rng = np.random.default_rng(6)
    q_true = random_q(robot, 1, rng)[0]
    T = robot.fk(q_true)
    far = T.copy()
    far[:3, :3] = np.diag([1.0, -1.0, -1.0]) @ T[:3, :3]  # some other orientation
    r = robot.ik(far, task="position")
    assert r.success and r.orientation_error == 0.0
    assert np.linalg.norm(robot.fk(r.q)[:3, 3] - T[:3, 3]) <= 1e-6
    r = robot.ik(T, task="x,z,wz")
    A = robot.fk(r.q)
    e = np.concatenate([A[:3, 3] - T[:3, 3], pin.log3(A[:3, :3] @ T[:3, :3].T)])
    assert r.success and abs(e[0]) <= 1e-6 and abs(e[2]) <= 1e-6 and abs(e[5]) <= 1e-6
    # planar arm, planar task
    planar = robokin.load("planar_3r")
    T = planar.fk(np.array([0.3, -0.5, 0.9]))
    r = planar.ik(T, task="planar")
    assert r.success and np.linalg.norm(planar.fk(r.q)[:2, 3] - T[:2, 3]) <= 1e-6


def test_bad_task_frame_or_target_raise_robokin_errors():
    robot = robokin.load("ur5")
    T = robot.fk(np.zeros(6))
    with pytest.raises(robokin.RobokinError, match="unknown task") as err:
        robot.ik(T, task="x,q")
    assert str(err.value).startswith("task: ")  # the API's argument, not the command's option
    with pytest.raises(robokin.FrameNotFound):
        robot.ik(T, frame="nope")
    with pytest.raises(TargetError):
        robot.ik(np.eye(3))
    bad = T.copy()
    bad[0, 0] = 2.0
    with pytest.raises(TargetError, match="not a rotation"):
        robot.ik(bad)
    with pytest.raises(TargetError):
        robot.ik(T, q0=[0.0, 1.0])
    with pytest.raises(robokin.ChoiceError, match="valid: auto, numba, numpy"):
        robot.ik(T, engine="fast")


def test_tolerances_are_honoured():
    robot = robokin.load("stanford")
    rng = np.random.default_rng(7)
    Ts = robot.fk_batch(random_q(robot, 20, rng))
    R = robot.ik_batch(Ts, tol_position=1e-10, tol_orientation=1e-10)
    assert R.success.all()
    assert R.position_error.max() <= 1e-10 and R.orientation_error.max() <= 1e-10
    R = robot.ik_batch(Ts, tol_position=1e-3, tol_orientation=1e-3)
    assert R.success.all() and R.position_error.max() <= 1e-3


def test_other_frames_and_seeds():
    robot = robokin.load("puma560")
    q = np.array([0.2, 0.3, -0.4, 0.5, 0.6, 0.7])
    T = robot.fk(q, "link_3")
    r = robot.ik(T, frame="link_3", task="position")
    assert r.success and np.linalg.norm(robot.fk(r.q, "link_3")[:3, 3] - T[:3, 3]) <= 1e-6
    # a seed next to the solution converges to it
    r = robot.ik(robot.fk(q), q0=q + 0.01)
    assert r.success and np.abs(r.q - q).max() < 1e-5


def test_null_space_goal_moves_toward_preferred_q_without_moving_the_task():
    robot = robokin.load("panda")
    rng = np.random.default_rng(8)
    Q = random_q(robot, 10, rng)
    Ts = robot.fk_batch(Q)
    q_pref = 0.5 * (robot.lower + robot.upper) + 0.3
    plain = robot.ik_batch(Ts, task="position")
    pref = robot.ik_batch(Ts, task="position", q_preferred=q_pref)
    assert plain.success.all() and pref.success.all()
    d_plain = np.linalg.norm(plain.q - q_pref, axis=1)
    d_pref = np.linalg.norm(pref.q - q_pref, axis=1)
    assert np.all(d_pref <= d_plain + 1e-12)
    assert np.all(d_pref < d_plain - 1e-3)
    # first-order optimality on the self-motion manifold: q_pref - q has (almost) no
    # component left in the null space of the task Jacobian (Pinocchio's J, SVD basis)
    from robokin.analysis.redundancy import rank_and_null_space

    left = []
    for k in range(len(Ts)):
        _, N, _ = rank_and_null_space(robot.jacobian(pref.q[k])[:3])
        _, N0, _ = rank_and_null_space(robot.jacobian(plain.q[k])[:3])
        left.append(np.linalg.norm(N.T @ (q_pref - pref.q[k])))
        assert np.linalg.norm(N0.T @ (q_pref - plain.q[k])) > 0.3  # there was a lot to gain
    assert np.median(left) < 1e-6 and max(left) < 0.1
    assert inside(robot, pref.q)
    for k in range(len(Ts)):
        assert np.linalg.norm(robot.fk(pref.q[k])[:3, 3] - Ts[k][:3, 3]) <= 1e-6
    # numpy engine, same guarantees
    pref_np = robot.ik_batch(Ts[:3], task="position", q_preferred=q_pref, engine="numpy")
    assert pref_np.success.all()
    assert np.all(np.linalg.norm(pref_np.q - q_pref, axis=1) <= d_plain[:3] + 1e-12)


def test_null_space_goal_does_nothing_without_redundancy():
    robot = robokin.load("ur5")
    T = robot.fk(np.array([0.1, -1.0, 1.2, 0.3, 0.4, 0.5]))
    a = robot.ik(T)
    b = robot.ik(T, q_preferred=np.zeros(6))
    np.testing.assert_array_equal(a.q, b.q)


def test_restarts_are_reproducible():
    robot = robokin.load("panda")
    rng = np.random.default_rng(9)
    Ts = robot.fk_batch(random_q(robot, 30, rng))
    a = robot.ik_batch(Ts, seed=1)
    b = robot.ik_batch(Ts[::-1], seed=1)  # restart draws are keyed on the target itself
    assert a.success.all() and a.iterations.max() > 30  # some targets needed restarts
    np.testing.assert_array_equal(a.q, b.q[::-1])
    c = robot.ik_batch(Ts, seed=2)
    restarted = a.iterations > 30
    assert np.abs(a.q[restarted] - c.q[restarted]).max() > 1e-3  # another seed, other draws


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_no_targets_give_empty_results(engine):
    # as fk_batch((0, nq)) -> (0, 4, 4); it raised numpy's ValueError (a max of nothing)
    robot = robokin.load("puma560")
    R = robot.ik_batch(np.zeros((0, 4, 4)), engine=engine)
    assert len(R) == 0 and list(R) == []
    assert R.success.shape == R.position_error.shape == R.orientation_error.shape == (0,)
    assert R.q.shape == (0, 6) and R.iterations.shape == (0,)
    with pytest.raises(TargetError):
        robot.ik_batch(np.zeros((0, 4, 4)), q0=np.zeros((3, 6)))
