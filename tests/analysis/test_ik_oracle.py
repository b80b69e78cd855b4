"""The IK oracle: its later starts spend one attempt each, with the same answers."""

import numpy as np
import pytest

import robokin
from robokin.analysis.ik_oracle import IKOracle, query_cost


def _target(x, y):
    T = np.eye(4)
    T[:3, 3] = [x, y, 0.0]
    return T[None]


def test_unreachable_closed_chain_target_costs_one_solve_plus_one_attempt_per_start():
    robot = robokin.load("parallelogram")
    far = _target(1.5, 0.0)  # 1.5 m from the base: beyond the 1.1 m reach
    single = robot.ik_batch(far, task="planar")  # mid-limits and every restart of the solver
    assert not single.success[0] and single.iterations[0] > 100
    oracle = IKOracle(robot, "planar", "numerical", restarts=4)
    assert not oracle.reachable(far, np.random.default_rng(0))[0]
    assert oracle.queries == 4
    # the three random starts add one attempt each (the solver's restart draws depend on
    # the target only: repeating them would retry what failed); four full solves before
    extra = oracle.iterations - int(single.iterations[0])
    assert 0 < extra <= 3 * 30 * 41  # max_iterations x (1 + MAX_WINDOWS) per attempt
    assert oracle.iterations < 1.5 * single.iterations[0]


@pytest.mark.slow
def test_later_starts_answer_as_full_solves_would():
    """Each later start's one attempt gives the answer its full solve gave (the old cost)."""
    robot = robokin.load("planar_2r")
    rng = np.random.default_rng(3)
    Q = rng.uniform(robot.lower, robot.upper, (24, robot.nq))
    Ts = robot.fk_batch(Q)
    Ts[::3, :3, 3] += 2.0  # a third out of reach
    oracle = IKOracle(robot, "planar", "numerical", restarts=3)
    got = oracle.reachable(Ts, np.random.default_rng(1))
    assert got.tolist() == [k % 3 != 0 for k in range(24)]
    # the same random starts, each with the solver's full restarts (the old cost)
    rng = np.random.default_rng(1)
    full = robot.ik_batch(Ts, task="planar").success
    for _ in range(2):
        todo = np.flatnonzero(~full)
        q0 = robot.lower + rng.random((len(todo), robot.nq)) * (robot.upper - robot.lower)
        full[todo] = robot.ik_batch(Ts[todo], q0=q0, task="planar").success
    assert np.array_equal(got, full)


def test_closed_chains_cost_more_per_target():
    serial = query_cost("numerical", 4)
    assert query_cost("analytic", 4) == 1.0 < serial < query_cost("numerical", 4, True)
    assert IKOracle(robokin.load("parallelogram"), "planar").cost == query_cost(
        "numerical", 4, True
    )
