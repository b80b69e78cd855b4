"""IK of the closed-chain parallelogram: through fk/jacobian, which close the loop."""

import numpy as np

import robokin


def test_parallelogram_ik_satisfies_the_loop_closure():
    robot = robokin.load("parallelogram")
    rng = np.random.default_rng(11)
    Q = robot.lower + rng.random((8, robot.nq)) * (robot.upper - robot.lower)
    Ts = robot.fk_batch(Q)
    R = robot.ik_batch(Ts, task="planar_pose")
    assert R.success.all()
    assert np.all((R.q >= robot.lower) & (R.q <= robot.upper))
    for k in range(len(Ts)):
        full = robot.full_q(R.q[k])
        assert np.linalg.norm(robot.closure_error(full)) < 1e-9
        A = robot.fk(R.q[k])
        assert np.linalg.norm(A[:2, 3] - Ts[k][:2, 3]) <= 1e-6
        # the notes' parallelogram: q_2' = q_1'' - q_1' on the solution's assembly
        q1p, q1pp = R.q[k]
        np.testing.assert_allclose(robot.q_passive(R.q[k]), [q1pp - q1p, q1p - q1pp], atol=1e-8)
    # the planar pose determines this 2-DoF arm: the solution is the generating q
    np.testing.assert_allclose(R.q, Q, atol=1e-5)


def test_parallelogram_unreachable_target_fails_cleanly():
    robot = robokin.load("parallelogram")
    T = np.eye(4)
    T[:3, 3] = [5.0, 0.0, 0.0]
    r = robot.ik(T, task="planar", restarts=2)
    assert not r.success and r.position_error > 3.0
    assert np.all((r.q >= robot.lower) & (r.q <= robot.upper))
