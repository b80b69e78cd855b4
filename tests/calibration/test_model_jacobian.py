"""The parameterised FK and the identification Jacobian (analytic vs FD-rebuild)."""

from __future__ import annotations

import numpy as np
import pytest

from robokin.calibration import ParamModel, phi_analytic, phi_rebuild
from robokin.calibration.model import parallel_axes
from robokin.catalog import load_table
from robokin.errors import TableError
from robokin.robot import Robot


def _perturbed(name, rng, scale=0.05):
    table = load_table(name)
    model = ParamModel(table)
    return model, model.gamma0 + rng.normal(0.0, scale, model.size)


@pytest.mark.parametrize("name", ["stanford", "planar_3r_mdh", "puma560"])
def test_fk_matches_pinocchio_of_rebuilt_urdf(name):
    rng = np.random.default_rng(1)
    model, gamma = _perturbed(name, rng)  # base and tool perturbed too
    table = model.table_from_gamma(gamma)
    Q = rng.uniform(table.lower_limits(), table.upper_limits(), (20, table.nq))
    expected = Robot.from_table(table).fk_batch(Q, frame="tool0")
    assert np.allclose(model.tool_poses(gamma, Q), expected, atol=1e-12)
    assert np.allclose(ParamModel(table).gamma0, gamma, atol=0)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["planar_3r_mdh", "stanford"])
def test_analytic_phi_equals_fd_rebuild(name):
    rng = np.random.default_rng(2)
    model, gamma = _perturbed(name, rng)
    table = model.table
    Q = rng.uniform(table.lower_limits(), table.upper_limits(), (4, table.nq))
    if name == "stanford":  # 48 rebuilds are slow: a seeded sample of every kind of column
        cols = sorted(
            set(rng.choice(5 * table.n_rows, 10, replace=False).tolist())
            | {model.index("d", 3), model.index("theta", 6), model.index("beta", 2)}
            | {model.index(k, group=g) for g in ("base", "tool") for k in ("x", "pitch", "yaw")}
        )
    else:  # every DH column, and base/tool columns of each kind
        cols = list(range(5 * table.n_rows)) + [
            model.index(k, group=g)
            for g, k in (("base", "y"), ("base", "roll"), ("tool", "z"), ("tool", "pitch"))
        ]
    Ja, _ = phi_analytic(model, gamma, Q, orientation=True)
    Jf = phi_rebuild(model, gamma, Q, orientation=True, columns=cols)
    assert np.abs(Ja[:, :, cols]).max(axis=(0, 1)).min() > 1e-3  # columns are not all zero
    np.testing.assert_allclose(Ja[:, :, cols], Jf[:, :, cols], atol=1e-7)
    Jp, _ = phi_analytic(model, gamma, Q, orientation=False)
    assert np.array_equal(Jp, Ja[:, :3])


def test_closed_chain_is_refused():
    with pytest.raises(TableError, match="closed chains"):
        ParamModel(load_table("parallelogram"))


def test_parallel_axes():
    assert [(i, j) for i, j, _ in parallel_axes(load_table("planar_3r"))] == [(1, 2), (2, 3)]
    assert [(i, j) for i, j, _ in parallel_axes(load_table("stanford"))] == [(3, 4)]
    assert parallel_axes(load_table("spherical_wrist")) == []
