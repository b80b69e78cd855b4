"""DHChain: a DH table's FK with its numbers varied, against Pinocchio's model of the table."""

from __future__ import annotations

import numpy as np
import pytest

from robokin.catalog import load_table, names
from robokin.errors import TableError
from robokin.kinematics.dh_chain import DHChain, DHParams
from robokin.kinematics.robot import RobotModel

OPEN = [n for n in names() if not load_table(n).is_closed_chain]


@pytest.mark.parametrize("name", OPEN)
def test_every_frame_matches_pinocchio_of_the_shifted_table(name):
    rng = np.random.default_rng(3)
    table = load_table(name)
    n = table.n_rows
    params = DHParams.from_table(table).shifted(
        a=rng.normal(0, 0.02, n), alpha=rng.normal(0, 0.05, n), beta=rng.normal(0, 0.05, n)
    )
    shifted = params.table(table)
    Q = rng.uniform(table.lower_limits(), table.upper_limits(), (7, table.nq))
    T, T_tool = DHChain(table).frames(params, Q)
    robot = RobotModel.from_table(shifted)
    frames = [f"link_{i}" for i in range(n + 1)] + ["tool0"]
    for k, q in enumerate(Q):
        want = robot.frames(q, frames)
        for i in range(n + 1):
            np.testing.assert_allclose(T[i, k], want[f"link_{i}"], atol=1e-12)
        np.testing.assert_allclose(T_tool[k], want["tool0"], atol=1e-12)
    assert DHParams.from_table(shifted).beta == pytest.approx(params.beta, abs=0)


def test_a_closed_chain_is_refused():
    with pytest.raises(TableError, match="closed chain"):
        DHChain(load_table("parallelogram"))
